"""The robot as the animations draw it: its body, from :meth:`mprrt.Robot.outline`, and a heading arrow.

Nothing here knows the robot's shape: the body is whatever outline the robot gives at each
frame's pose, so a polygon footprint draws as well as a disc.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...robot import Robot
from ...se2 import compose

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.axes import Axes

__all__ = ["ROBOT_COLOR", "ROBOT_EDGE_COLOR", "ROBOT_HEADING_COLOR", "RobotSprite"]

#: Fill of the robot's body (drawn semi-transparent): a saturated orange used nowhere else.
ROBOT_COLOR = "#ff8f00"
#: Outline of the robot's body (opaque).
ROBOT_EDGE_COLOR = "#e65100"
#: The robot's heading arrow.
ROBOT_HEADING_COLOR = "#6d2800"

_ROBOT_ALPHA = 0.45


def _arrow_outline(reach: float) -> np.ndarray:
    """The heading arrow in the robot's frame: from the reference point to past the body."""
    r = reach
    length, shaft, head_len, head_half = 1.5 * r, 0.1 * r, 0.55 * r, 0.36 * r
    return np.array(
        [
            [0.0, -shaft],
            [length - head_len, -shaft],
            [length - head_len, -head_half],
            [length, 0.0],
            [length - head_len, head_half],
            [length - head_len, shaft],
            [0.0, shaft],
        ]
    )


def _local(xy: np.ndarray) -> np.ndarray:
    """(K, 2) points as (K, 3) poses with zero heading, for :func:`mprrt.se2.compose`."""
    return np.column_stack([xy, np.zeros(len(xy))])


class RobotSprite:
    """The robot's body (filled, outlined) and its heading arrow, placed at a pose per frame."""

    def __init__(self, ax: Axes, robot: Robot, *, animated: bool) -> None:
        from matplotlib.colors import to_rgb
        from matplotlib.patches import Polygon

        self._robot = robot
        self._arrow = _local(_arrow_outline(robot.reach))
        self.body = Polygon(
            robot.outline(np.zeros(3)),
            closed=True,
            facecolor=(*to_rgb(ROBOT_COLOR), _ROBOT_ALPHA),
            edgecolor=ROBOT_EDGE_COLOR,
            linewidth=1.6,
            zorder=10,
            animated=animated,
        )
        self.arrow = Polygon(
            self._arrow[:, :2],
            closed=True,
            facecolor=ROBOT_HEADING_COLOR,
            edgecolor=ROBOT_HEADING_COLOR,
            linewidth=0.6,
            joinstyle="miter",
            zorder=11,
            animated=animated,
        )
        ax.add_patch(self.body)
        ax.add_patch(self.arrow)

    def place(self, pose: np.ndarray) -> None:
        """Move the body and the arrow to ``pose`` ``[x, y, yaw]``."""
        self.body.set_xy(self._robot.outline(pose))
        self.arrow.set_xy(compose(pose, self._arrow)[:, :2])

    @property
    def artists(self) -> list:
        return [self.body, self.arrow]
