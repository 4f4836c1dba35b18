"""The planning world: rectangular bounds, thick walls, solid polygons and an occupancy grid."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from .._checks import finite_array, positive_float
from .._lru import LRUCache
from ..errors import MapFormatError
from .geometry import point_segment_distance, points_in_polygons
from .occupancy import BOUNDS_LIMIT, OccupancyGrid

__all__ = ["BOUNDS_LIMIT", "COORDINATE_LIMIT", "REACH_FACTOR", "Wall", "World"]

#: Wall and polygon vertices, wall half-widths and the default start and goal must lie within
#: this many times the map's extent (its larger side) of the bounds.
REACH_FACTOR = 1e3
#: Largest absolute value of any wall coordinate or half-width, whatever the map.
COORDINATE_LIMIT = 1e16

# Why these limits make every distance finite: |bounds| <= 1e9 gives an extent E <= 2e9, so
# every coordinate is within 1e9 + 1e3 E <= 2.001e12 of 0 (and under 1e16 in any case) and
# every half-width is under 1e16. Differences of coordinates are then under 2e16, their
# squares (the squared lengths of the distance formulas) under 4e32 and the quartic terms of
# the validator's arc-crossing test under 1e66: all far below float64's largest, 1.8e308, so
# nothing overflows to inf, and no inf - inf or inf / inf can make a NaN that every comparison
# would fail. (The checks count a NaN as a collision anyway.) Rounding grows with the
# coordinates: a distance measured to an edge whose ends are 1e3 E away is off by a few
# 1e-13 E at most, far below the 1e-9 slack of the checks for any map up to kilometres across
# (at 1e6 E it would be a few 1e-10 E, as much as that slack on a small map).

#: How many collision indexes (and cost-to-go bounds) a world keeps: one per robot and
#: primitive spacing in use, and a few more for sweeps.
INDEX_CACHE_SIZE = 8


@dataclass(frozen=True, eq=False)
class Wall:
    """A polyline thickened by ``half_width`` on each side (round ends and joints).

    Attributes
    ----------
    points : numpy.ndarray, shape (N, 2)
        At least two vertices; repeated vertices (zero-length segments) are allowed.
    half_width : float
    """

    points: np.ndarray
    half_width: float

    def __post_init__(self) -> None:
        pts = finite_array(self.points, "wall points", (None, 2), error=MapFormatError)
        if len(pts) < 2:
            raise MapFormatError(f"a wall needs at least 2 points, got {len(pts)}")
        big = np.abs(pts) > COORDINATE_LIMIT
        if big.any():
            i = int(np.argwhere(big)[0, 0])
            raise MapFormatError(
                f"wall point {_xy(pts[i])} is too far out: coordinates must be at most "
                f"{COORDINATE_LIMIT:g} in absolute value"
            )
        pts.setflags(write=False)
        object.__setattr__(self, "points", pts)
        hw = positive_float(self.half_width, "wall half_width", error=MapFormatError)
        if hw > COORDINATE_LIMIT:
            raise MapFormatError(f"wall half_width must be at most {COORDINATE_LIMIT:g}, got {hw:g}")
        object.__setattr__(self, "half_width", hw)

    @property
    def segments(self) -> np.ndarray:
        """Rows ``[ax, ay, bx, by]``, shape (N - 1, 4)."""
        return np.hstack([self.points[:-1], self.points[1:]])


def _xy(point: np.ndarray) -> str:
    return "[" + ", ".join(f"{float(v):g}" for v in point) + "]"


class World:
    """Bounds plus obstacles. The robot's disc must stay clear of every obstacle and inside the bounds.

    Parameters
    ----------
    bounds : sequence of 4 floats
        ``[xmin, xmax, ymin, ymax]``; also the region the planners sample.
    walls : iterable of Wall
    polygons : iterable of array_like, shape (N, 2)
        Solid obstacles, vertices in order (either orientation), at least 3, not self-intersecting.
    name : str
    start : array_like, shape (3,), optional
        Default start pose.
    goal : array_like, shape (2,) or (3,), optional
        Default goal position, optionally with a heading.
    grid : OccupancyGrid, optional
        Occupied cells, each a closed square obstacle. With a grid, ``bounds`` may be None: the
        area the grid covers. Where the bounds reach past the grid, there is no obstacle there.

    Raises
    ------
    MapFormatError
        Naming the field and value at fault, for a malformed or out-of-range value. Numbers
        have limits, so that no distance overflows (which would make the checks meaningless):
        bounds at most ``BOUNDS_LIMIT`` (1e9) map units in absolute value; wall and polygon
        vertices, wall half-widths, the start and the goal no more than ``REACH_FACTOR`` (1e3)
        times the map's extent (its larger side) outside the bounds; wall coordinates and
        half-widths at most ``COORDINATE_LIMIT`` (1e16) in absolute value.

    Examples
    --------
    >>> w = World([0, 10, 0, 10], walls=[Wall([[5, 0], [5, 6]], 0.1)])
    >>> w.clearance(np.array([[2.0, 5.0], [5.0, 8.0]])).round(3).tolist()
    [2.0, 1.9]
    """

    def __init__(
        self,
        bounds: Sequence[float] | None,
        walls: Iterable[Wall] = (),
        polygons: Iterable[object] = (),
        *,
        name: str = "world",
        start: Sequence[float] | None = None,
        goal: Sequence[float] | None = None,
        grid: OccupancyGrid | None = None,
    ) -> None:
        if grid is not None and not isinstance(grid, OccupancyGrid):
            raise MapFormatError(f"grid must be an OccupancyGrid, got {type(grid).__name__}")
        if bounds is None:
            if grid is None:
                raise MapFormatError("bounds are required for a world without an occupancy grid")
            bounds = grid.extent
        b = finite_array(bounds, "bounds", (4,), error=MapFormatError)
        big = np.abs(b) > BOUNDS_LIMIT
        if big.any():
            raise MapFormatError(
                f"bounds value {b[big][0]:g} is out of range: bounds must be at most {BOUNDS_LIMIT:g} "
                f"map units in absolute value, got {_xy(b)}"
            )
        if not (b[0] < b[1] and b[2] < b[3]):
            raise MapFormatError(f"bounds must be [xmin, xmax, ymin, ymax] with min < max, got {b.tolist()}")
        self.bounds = b
        self.name = str(name)
        self.walls = tuple(walls)
        for i, w in enumerate(self.walls):
            if not isinstance(w, Wall):
                raise MapFormatError(f"walls must be Wall objects, got {w!r}")
            self._check_reach(w.points, f"walls[{i}] point")
            if w.half_width > self._reach:
                raise MapFormatError(
                    f"walls[{i}] half_width {w.half_width:g} is more than {REACH_FACTOR:g} times "
                    f"the map's extent ({self._reach / REACH_FACTOR:g})"
                )
        polys = []
        for i, poly in enumerate(polygons):
            pts = finite_array(poly, f"polygons[{i}]", (None, 2), error=MapFormatError)
            self._check_reach(pts, f"polygons[{i}] vertex")
            if len(pts) > 1 and np.all(pts[0] == pts[-1]):
                pts = pts[:-1]  # an explicitly closed ring
            if len(pts) < 3:
                raise MapFormatError(f"polygons[{i}] needs at least 3 vertices, got {len(pts)}")
            shape = shapely.Polygon(pts)
            if not shape.is_valid or shape.area <= 0:
                reason = shapely.is_valid_reason(shape)
                raise MapFormatError(f"polygons[{i}] is not a simple polygon with area ({reason})")
            pts.setflags(write=False)
            polys.append(pts)
        self.polygons = tuple(polys)
        self.grid = grid
        if grid is not None:
            x0, x1, y0, y1 = grid.extent
            self._check_reach(np.array([[x0, y0], [x1, y1]]), "grid corner")
        self.start = None if start is None else finite_array(start, "start", (3,), error=MapFormatError)
        if self.start is not None:
            self._check_reach(self.start[None, :2], "start position")
        self.goal = None
        if goal is not None:
            g = finite_array(goal, "goal", (None,), error=MapFormatError)
            if len(g) not in (2, 3):
                raise MapFormatError(f"goal must be [x, y] or [x, y, heading], got {goal!r}")
            self._check_reach(g[None, :2], "goal position")
            self.goal = g
        self._build_arrays()
        #: What planning builds from this world and reuses across runs, a few of each (by
        #: margin; by robot, goal and primitive costs), the least recently used dropped first:
        #: the collision indexes and the cost-to-go bounds. ``Problem.prepare`` fills them.
        self.indexes: LRUCache = LRUCache(INDEX_CACHE_SIZE)
        self.heuristics: LRUCache = LRUCache(INDEX_CACHE_SIZE)

    @property
    def _reach(self) -> float:
        """How far outside the bounds coordinates may lie: ``REACH_FACTOR`` times the extent."""
        b = self.bounds
        return REACH_FACTOR * float(max(b[1] - b[0], b[3] - b[2]))

    def _check_reach(self, pts: np.ndarray, what: str) -> None:
        """Raise naming ``what`` if a point of ``pts`` (N, 2) lies too far outside the bounds."""
        b, reach = self.bounds, self._reach
        lo_x, hi_x, lo_y, hi_y = b[0] - reach, b[1] + reach, b[2] - reach, b[3] + reach
        # Written so that a NaN would fail too (finite_array has already refused it).
        ok = (pts[:, 0] >= lo_x) & (pts[:, 0] <= hi_x) & (pts[:, 1] >= lo_y) & (pts[:, 1] <= hi_y)
        if not ok.all():
            i = int(np.argmin(ok))
            raise MapFormatError(
                f"{what} {_xy(pts[i])} is more than {REACH_FACTOR:g} times the map's extent "
                f"({reach / REACH_FACTOR:g}) outside the bounds: coordinates must lie within "
                f"x [{lo_x:g}, {hi_x:g}], y [{lo_y:g}, {hi_y:g}]"
            )

    def _build_arrays(self) -> None:
        segs = [w.segments for w in self.walls]
        hws = [np.full(len(w.points) - 1, w.half_width) for w in self.walls]
        self.wall_segments = np.vstack(segs) if segs else np.zeros((0, 4))
        self.wall_half_widths = np.concatenate(hws) if hws else np.zeros(0)
        edges, starts = [], []
        for poly in self.polygons:
            starts.append(sum(len(e) for e in edges))
            edges.append(np.hstack([poly, np.roll(poly, -1, axis=0)]))
        self.polygon_edges = np.vstack(edges) if edges else np.zeros((0, 4))
        self.polygon_starts = np.array(starts, dtype=np.int64)
        # Every obstacle edge with the distance to subtract from it, for one distance pass.
        self._edges = np.vstack([self.wall_segments, self.polygon_edges])
        self._offsets = np.concatenate([self.wall_half_widths, np.zeros(len(self.polygon_edges))])
        for arr in (
            self.wall_segments,
            self.wall_half_widths,
            self.polygon_edges,
            self._edges,
            self._offsets,
        ):
            arr.setflags(write=False)

    def __repr__(self) -> str:
        grid = "" if self.grid is None else f", grid={self.grid.shape[1]}x{self.grid.shape[0]}"
        return (
            f"World({self.name!r}, bounds={self.bounds.tolist()}, walls={len(self.walls)}, "
            f"polygons={len(self.polygons)}{grid})"
        )

    @property
    def extent(self) -> tuple[float, float]:
        """Width and height of the bounds."""
        return float(self.bounds[1] - self.bounds[0]), float(self.bounds[3] - self.bounds[2])

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Distance from each point to the nearest obstacle or bound; negative inside one.

        Parameters
        ----------
        points : numpy.ndarray, shape (M, 2)

        Returns
        -------
        numpy.ndarray, shape (M,)
            ``-inf`` where the distance cannot be computed (a NaN point): a collision.
        """
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        return self._clearance(pts, self._edges, self._offsets)

    def is_clear(self, points: np.ndarray, margin: float) -> np.ndarray:
        """True where the clearance at each point is at least ``margin``.

        The planner asks the same question of :meth:`collision_index`, compiled and faster;
        this is the plain numpy version it is tested against.

        Parameters
        ----------
        points : numpy.ndarray, shape (M, 2)
        margin : float

        Returns
        -------
        numpy.ndarray of bool, shape (M,)
        """
        # Fails closed: a NaN margin is never met (and clearance() gives no NaN).
        return self.clearance(points) >= margin

    def _clearance(self, pts: np.ndarray, edges: np.ndarray, offsets: np.ndarray) -> np.ndarray:
        b = self.bounds
        clear = np.minimum.reduce([pts[:, 0] - b[0], b[1] - pts[:, 0], pts[:, 1] - b[2], b[3] - pts[:, 1]])
        if len(edges):
            # NaN where a distance overflows; np.minimum and min keep a NaN, so it reaches the end.
            d = point_segment_distance(pts, edges) - offsets[None, :]
            clear = np.minimum(clear, d.min(axis=1))
        if len(self.polygon_starts):
            # The inside test needs every edge of a polygon, culled or not; it says inside when
            # it cannot tell.
            inside = points_in_polygons(pts, self.polygon_edges, self.polygon_starts)
            clear = np.where(inside, -np.abs(clear), clear)
        if self.grid is not None:
            clear = np.minimum(clear, self.grid.clearance(pts))
        # A clearance that could not be computed (a NaN point, an overflow) is a collision.
        return np.where(np.isnan(clear), -np.inf, clear)

    def collision_index(self, margin: float, min_cell: float = 0.0):
        """The planner's edge grid for clearance queries at ``margin`` (built once, then kept in
        :attr:`indexes`, a cache of the few most recently used), of cells at least
        ``min_cell`` wide (see :func:`mprrt.world.index.build_index`).

        Returns
        -------
        mprrt.world.index.CollisionIndex
        """
        from .index import build_index

        key = float(margin) if not min_cell else (float(margin), float(min_cell))
        return self.indexes.get_or_build(key, lambda: build_index(self, float(margin), float(min_cell)))

    def to_dict(self) -> dict:
        """The world in the map-file field names (see :func:`mprrt.world.load_map`)."""
        doc: dict = {"name": self.name, "bounds": self.bounds.tolist()}
        if self.walls:
            doc["walls"] = [{"points": w.points.tolist(), "half_width": w.half_width} for w in self.walls]
        if self.polygons:
            doc["polygons"] = [p.tolist() for p in self.polygons]
        if self.start is not None:
            doc["start"] = self.start.tolist()
        if self.goal is not None:
            doc["goal"] = self.goal.tolist()
        return doc
