"""What the robot is: the one place that knows its shape.

Today a robot is a disc around its reference point (the pose's ``x, y``). Everything else asks
the robot for what it needs (its reach, its outline for drawing, its path-file fields) rather
than assuming a disc, so that a polygon footprint can be added here without touching callers.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ._checks import positive_float
from .errors import InvalidInputError
from .world.world import COORDINATE_LIMIT

__all__ = ["DEFAULT_ROBOT_RADIUS", "Robot"]

#: Radius of the robot when a problem names none: the paper's disc of 0.5 m.
DEFAULT_ROBOT_RADIUS = 0.5


@dataclass(frozen=True)
class Robot:
    """A robot's body, relative to its reference point.

    Build one with :meth:`disc`. Attributes other code may rely on whatever the shape:
    :attr:`reach`, :attr:`inscribed_radius`, :meth:`outline` and :meth:`to_dict`. Robots are
    equal (and hash alike) when their shape and size are, so caches can be keyed by them.

    Attributes
    ----------
    shape : str
        ``"disc"``.
    radius : float
        The disc's radius, > 0.

    Examples
    --------
    >>> robot = Robot.disc(0.3)
    >>> robot.reach, robot.inscribed_radius, robot.to_dict()
    (0.3, 0.3, {'shape': 'disc', 'radius': 0.3})
    >>> robot.outline([1.0, 2.0, 0.0], points=4).round(3).tolist()
    [[1.3, 2.0], [1.0, 2.3], [0.7, 2.0], [1.0, 1.7]]
    """

    shape: str
    radius: float

    def __post_init__(self) -> None:
        if self.shape != "disc":
            raise InvalidInputError(f"robot shape must be 'disc', got {self.shape!r}")
        if isinstance(self.radius, (bool, np.bool_)) or not isinstance(self.radius, numbers.Real):
            raise InvalidInputError(f"robot radius must be a number, got {self.radius!r}")
        radius = positive_float(self.radius, "robot radius")
        if radius > COORDINATE_LIMIT:
            raise InvalidInputError(f"robot radius must be at most {COORDINATE_LIMIT:g}, got {radius:g}")
        object.__setattr__(self, "radius", radius)

    @classmethod
    def disc(cls, radius: float) -> Robot:
        """A disc of ``radius`` (> 0, finite) centred on the reference point."""
        return cls("disc", radius)

    @property
    def reach(self) -> float:
        """Distance from the reference point to the body's farthest point."""
        return self.radius

    @property
    def inscribed_radius(self) -> float:
        """Radius of the largest disc around the reference point inside the body."""
        return self.radius

    def outline(self, pose: object, points: int = 64) -> np.ndarray:
        """The body's boundary at ``pose`` ``[x, y, yaw]``, counter-clockwise, shape (points, 2)."""
        x, y, yaw = (float(v) for v in np.asarray(pose, dtype=np.float64).reshape(3))
        angles = yaw + np.linspace(0.0, 2.0 * math.pi, points, endpoint=False)
        return np.column_stack([x + self.radius * np.cos(angles), y + self.radius * np.sin(angles)])

    def to_dict(self) -> dict:
        """The robot in the path-file field names."""
        return {"shape": self.shape, "radius": self.radius}

    def __repr__(self) -> str:
        return f"Robot.disc({self.radius:g})"
