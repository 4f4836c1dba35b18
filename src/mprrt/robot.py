"""What the robot is: the one place that knows its shape.

A robot is a disc around its reference point (the pose's ``x, y``), or a polygon footprint in
the robot's frame (x forward, y left), convex or not. Everything else asks the robot for what
it needs (its reach, its inscribed radius, its outline for drawing and checking, its path-file
fields) rather than assuming a shape.
"""

from __future__ import annotations

import math
import numbers
import warnings
from dataclasses import dataclass

import numpy as np

from ._checks import finite_array, no_bools, positive_float
from .errors import InvalidInputError
from .world.world import COORDINATE_LIMIT

__all__ = ["DEFAULT_ROBOT_RADIUS", "MAX_FOOTPRINT_VERTICES", "FootprintWarning", "Robot"]

#: Radius of the robot when a problem names none: the paper's disc of 0.5 m.
DEFAULT_ROBOT_RADIUS = 0.5

#: Most vertices a footprint may have: a robot's outline needs tens, and every one is checked
#: at every sample of every motion that comes near an obstacle.
MAX_FOOTPRINT_VERTICES = 256


class FootprintWarning(UserWarning):
    """A footprint that is allowed but probably a mistake (its reference point lies outside it)."""


@dataclass(frozen=True)
class Robot:
    """A robot's body, relative to its reference point.

    Build one with :meth:`disc` or :meth:`polygon`. Attributes other code may rely on whatever
    the shape: :attr:`reach`, :attr:`inscribed_radius`, :meth:`outline`, :meth:`contains` and
    :meth:`to_dict`. Robots are equal (and hash alike) when their shape and size are, so
    caches can be keyed by them.

    Attributes
    ----------
    shape : str
        ``"disc"`` or ``"polygon"``.
    radius : float
        The disc's radius, > 0; for a polygon, its :attr:`reach`.
    vertices : tuple of (x, y), optional
        A polygon's vertices in the robot's frame, counter-clockwise.

    Examples
    --------
    >>> robot = Robot.disc(0.3)
    >>> robot.reach, robot.inscribed_radius, robot.to_dict()
    (0.3, 0.3, {'shape': 'disc', 'radius': 0.3})
    >>> robot.outline([1.0, 2.0, 0.0], points=4).round(3).tolist()
    [[1.3, 2.0], [1.0, 2.3], [0.7, 2.0], [1.0, 1.7]]
    >>> car = Robot.polygon([[-0.3, -0.3], [0.9, -0.3], [0.9, 0.3], [-0.3, 0.3]])
    >>> round(car.reach, 4), round(car.inscribed_radius, 4)
    (0.9487, 0.3)
    """

    shape: str
    radius: float
    vertices: tuple | None = None

    def __post_init__(self) -> None:
        if self.shape not in ("disc", "polygon"):
            raise InvalidInputError(f"robot shape must be 'disc' or 'polygon', got {self.shape!r}")
        if self.shape == "polygon":
            verts = _polygon_vertices(self.vertices)
            object.__setattr__(self, "vertices", tuple((float(x), float(y)) for x, y in verts))
            object.__setattr__(self, "radius", float(np.max(np.hypot(verts[:, 0], verts[:, 1]))))
            return
        if self.vertices is not None:
            raise InvalidInputError("a disc robot has no vertices: use Robot.polygon(vertices)")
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

    @classmethod
    def polygon(cls, vertices: object) -> Robot:
        """A polygon footprint, convex or not, in the robot's frame (x forward, y left).

        Parameters
        ----------
        vertices : array_like, shape (V, 2)
            3 to :data:`MAX_FOOTPRINT_VERTICES` vertices, in either winding (stored
            counter-clockwise). The polygon must be simple (no edge crosses another) and have an
            area. The reference point (the pose's ``x, y``) may lie outside it, with a
            :class:`FootprintWarning`: then nothing of the body sits on the pose itself.

        Raises
        ------
        InvalidInputError
            For fewer than 3 or too many vertices, NaN or infinite numbers, repeated
            vertices, a self-intersecting or zero-area polygon; the message says which.

        Examples
        --------
        Clockwise vertices are stored counter-clockwise:

        >>> Robot.polygon([[0.6, 0.3], [0.6, -0.3], [-0.6, -0.3], [-0.6, 0.3]]).vertices[:2]
        ((-0.6, 0.3), (-0.6, -0.3))
        """
        robot = cls("polygon", 0.0, vertices)
        if robot.inscribed_radius == 0.0:
            warnings.warn(
                "footprint does not contain the reference point (0, 0): poses place the body away "
                "from the point they name",
                FootprintWarning,
                stacklevel=2,
            )
        return robot

    @property
    def reach(self) -> float:
        """Distance from the reference point to the body's farthest point."""
        return self.radius

    @property
    def inscribed_radius(self) -> float:
        """Radius of the largest disc around the reference point inside the body (0 when the
        reference point is not inside it)."""
        if self.shape == "disc":
            return self.radius
        verts = self.vertex_array
        if not _contains(verts, np.zeros((1, 2)))[0]:
            return 0.0
        a, b = verts, np.roll(verts, -1, axis=0)
        return float(np.min(_point_segment(np.zeros(2), a, b)))

    @property
    def vertex_array(self) -> np.ndarray:
        """A polygon's vertices, shape (V, 2), counter-clockwise (a fresh array)."""
        if self.vertices is None:
            raise InvalidInputError("a disc robot has no vertices")
        return np.array(self.vertices, dtype=np.float64)

    def outline(self, pose: object, points: int = 64) -> np.ndarray:
        """The body's boundary at ``pose`` ``[x, y, yaw]``, counter-clockwise, shape (N, 2): a
        disc as ``points`` points, a polygon as its vertices."""
        x, y, yaw = (float(v) for v in np.asarray(pose, dtype=np.float64).reshape(3))
        if self.shape == "polygon":
            return _place(self.vertex_array, x, y, yaw)
        angles = yaw + np.linspace(0.0, 2.0 * math.pi, points, endpoint=False)
        return np.column_stack([x + self.radius * np.cos(angles), y + self.radius * np.sin(angles)])

    def contains(self, points: np.ndarray) -> np.ndarray:
        """True for each of ``points`` (M, 2), in the robot's frame, inside the body or on its
        boundary's inner side (even-odd rule; a disc: within its radius), shape (M,)."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if self.shape == "disc":
            return np.hypot(pts[:, 0], pts[:, 1]) <= self.radius
        return _contains(self.vertex_array, pts)

    def to_dict(self) -> dict:
        """The robot in the path-file field names."""
        if self.shape == "polygon":
            return {"shape": "polygon", "vertices": [list(v) for v in self.vertices]}
        return {"shape": self.shape, "radius": self.radius}

    @classmethod
    def from_dict(cls, doc: object, where: str = "robot") -> Robot:
        """The robot :meth:`to_dict` wrote; ``where`` prefixes the error message."""
        if not isinstance(doc, dict) or doc.get("shape") not in ("disc", "polygon"):
            raise InvalidInputError(f"{where} must be a mapping with shape 'disc' or 'polygon'")
        try:
            if doc["shape"] == "disc":
                return cls.disc(doc.get("radius"))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", FootprintWarning)
                return cls.polygon(doc.get("vertices"))
        except InvalidInputError as exc:
            raise InvalidInputError(f"{where}: {exc}") from None

    def __repr__(self) -> str:
        if self.shape == "polygon":
            return f"Robot.polygon({[list(v) for v in self.vertices]})"
        return f"Robot.disc({self.radius:g})"


def _place(local: np.ndarray, x: float, y: float, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.column_stack([x + c * local[:, 0] - s * local[:, 1], y + s * local[:, 0] + c * local[:, 1]])


def _point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from the point ``p`` (2,) to each segment ``a[i] b[i]``, shape (V,)."""
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    d = a + t[:, None] * ab - p
    return np.hypot(d[:, 0], d[:, 1])


def _contains(verts: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Even-odd point-in-polygon test of ``pts`` (M, 2) against the polygon ``verts`` (V, 2)."""
    inside = np.zeros(len(pts), dtype=bool)
    a, b = verts, np.roll(verts, -1, axis=0)
    for (ax, ay), (bx, by) in zip(a, b, strict=True):
        crosses = (ay > pts[:, 1]) != (by > pts[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = ax + (pts[:, 1] - ay) * (bx - ax) / (by - ay)
        inside ^= crosses & (pts[:, 0] < x_cross)
    return inside


def _fault(verts: np.ndarray) -> str:
    """What makes the outline ``verts`` (V, 2) not simple, in words: where it turns back on itself
    (two edges along one line), or which two edges cross or touch."""
    import shapely

    n = len(verts)
    before, after = verts - np.roll(verts, 1, axis=0), np.roll(verts, -1, axis=0) - verts
    cross = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
    dot = np.sum(before * after, axis=1)
    scale = np.hypot(*before.T) * np.hypot(*after.T)
    spikes = np.flatnonzero((np.abs(cross) <= 1e-12 * scale) & (dot < 0))
    if len(spikes):
        i = int(spikes[0])
        return (
            f"the outline turns back on itself at vertex {i} {verts[i].tolist()}: edges {(i - 1) % n} "
            f"and {i} run along one line, overlapping"
        )
    edges = shapely.linestrings(np.stack([verts, np.roll(verts, -1, axis=0)], axis=1))
    for i in range(n):
        others = np.arange(i + 2, n if i else n - 1)  # not itself, nor the edges sharing its ends
        hits = others[shapely.intersects(edges[i], edges[others])]
        if len(hits):
            j = int(hits[0])
            where = shapely.intersection(edges[i], edges[j])
            point = shapely.get_coordinates(where)[0].round(12).tolist()
            how = (
                "overlap"
                if where.geom_type != "Point"
                else "cross"
                if shapely.crosses(edges[i], edges[j])
                else "touch"
            )
            return (
                f"edges {i} (vertex {i} to {(i + 1) % n}) and {j} (vertex {j} to {(j + 1) % n}) {how} at "
                f"{point}: a footprint's edges must not meet except at their shared vertices"
            )
    return f"{shapely.is_valid_reason(shapely.Polygon(verts))}: a footprint's edges must not cross"


def _polygon_vertices(vertices: object) -> np.ndarray:
    """The vertices as a (V, 2) counter-clockwise array, or an error saying what is wrong."""
    if vertices is None:
        raise InvalidInputError("a polygon robot needs vertices [[x, y], ...]")
    no_bools(vertices, "footprint vertices")
    verts = finite_array(vertices, "footprint vertices", (None, 2))
    if not 3 <= len(verts) <= MAX_FOOTPRINT_VERTICES:
        raise InvalidInputError(f"a footprint needs 3 to {MAX_FOOTPRINT_VERTICES} vertices, got {len(verts)}")
    if np.abs(verts).max() > COORDINATE_LIMIT:
        raise InvalidInputError(f"footprint vertices must be within {COORDINATE_LIMIT:g} of the origin")
    step = np.roll(verts, -1, axis=0) - verts
    if (np.hypot(step[:, 0], step[:, 1]) == 0.0).any():
        i = int(np.argmax(np.hypot(step[:, 0], step[:, 1]) == 0.0))
        raise InvalidInputError(f"footprint vertex {i} {verts[i].tolist()} is repeated")
    import shapely

    size = max(1.0, float(np.abs(verts).max()))
    spread = np.linalg.svd(verts - verts.mean(axis=0), compute_uv=False)
    if spread[1] <= 1e-12 * size:  # (shapely would call the flat outline a self-intersection)
        raise InvalidInputError(f"footprint {verts.tolist()} has no area: its vertices lie on one line")
    poly = shapely.Polygon(verts)
    if not poly.is_valid:
        raise InvalidInputError(f"footprint {verts.tolist()} is not a simple polygon: {_fault(verts)}")
    if poly.area <= 1e-12 * size**2:
        raise InvalidInputError(f"footprint {verts.tolist()} has no area")
    signed = 0.5 * float(
        np.sum(verts[:, 0] * np.roll(verts[:, 1], -1) - np.roll(verts[:, 0], -1) * verts[:, 1])
    )
    return verts if signed > 0 else verts[::-1].copy()
