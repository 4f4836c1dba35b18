"""Occupancy grids as obstacles: a boolean array of cells, each occupied cell a closed square.

Clearance against a grid is exact: the Euclidean distance from a point to the nearest occupied
cell, the cell taken as the closed square it covers, never a distance transform rounded to
cells. Inside an occupied cell the clearance is negative: minus the distance to the nearest
point that is in no occupied cell.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._checks import finite_array, positive_float
from ..errors import MapFormatError

#: Largest absolute value of a bound, map units: every map, its grid included, lies within it.
BOUNDS_LIMIT = 1e9

__all__ = ["MAX_GRID_CELLS", "MAX_RESOLUTION", "MIN_RESOLUTION", "OccupancyGrid"]

#: Smallest and largest cell side, map units: within them, cell indices of any point inside the
#: world's bounds stay far below 2**53, so the compiled checker's cell arithmetic is exact.
MIN_RESOLUTION, MAX_RESOLUTION = 1e-6, 1e6

#: Most cells a grid may have: 64 million (8000 x 8000, a 400 m building at 5 cm). The planner's
#: index takes about 5 bytes a cell, so the largest grid stays within a few hundred megabytes.
MAX_GRID_CELLS = 64_000_000

# Up to this many points, World.clearance searches each point's neighbourhood directly; beyond
# it, a k-d tree of the obstacles' boundary cells (built once per grid) answers them all.
_DIRECT_POINTS = 64


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """A grid of square cells, each occupied or free.

    Parameters
    ----------
    occupied : array_like of bool, shape (ny, nx)
        ``occupied[iy, ix]`` is the cell whose lower-left corner is
        ``origin + resolution * (ix, iy)``: row 0 is the bottom of the map (y grows with the
        row), unlike an image, whose row 0 is its top.
    resolution : float
        Side of a cell, map units (metres).
    origin : array_like, shape (2,)
        Lower-left corner of cell (0, 0).

    Raises
    ------
    MapFormatError
        For an array that is not two-dimensional, empty or larger than ``MAX_GRID_CELLS``, a
        resolution that is not positive and finite, or an origin that is not finite.

    Examples
    --------
    >>> g = OccupancyGrid([[False, True], [False, False]], 0.5, [0.0, 0.0])
    >>> g.extent
    (0.0, 1.0, 0.0, 1.0)
    >>> g.clearance(np.array([[0.25, 0.25], [0.75, 0.75]])).tolist()
    [0.25, 0.25]
    """

    occupied: np.ndarray
    resolution: float
    origin: np.ndarray

    def __post_init__(self) -> None:
        try:
            occ = np.asarray(self.occupied)
        except (TypeError, ValueError):
            raise MapFormatError("grid cells must be an array of booleans") from None
        if occ.ndim != 2 or occ.size == 0:
            raise MapFormatError(f"grid cells must be a non-empty 2-D array, got shape {occ.shape}")
        if occ.dtype != np.bool_:
            if occ.dtype.kind not in "biu":
                raise MapFormatError(f"grid cells must be booleans (or 0/1 integers), got dtype {occ.dtype}")
            occ = occ != 0
        if occ.size > MAX_GRID_CELLS:
            raise MapFormatError(
                f"grid of {occ.shape[1]} x {occ.shape[0]} cells is too large: at most "
                f"{MAX_GRID_CELLS:,} cells"
            )
        occ = np.ascontiguousarray(occ, dtype=np.bool_)
        if occ is self.occupied:
            occ = occ.copy()
        occ.setflags(write=False)
        object.__setattr__(self, "occupied", occ)
        res = positive_float(self.resolution, "grid resolution", error=MapFormatError)
        if not MIN_RESOLUTION <= res <= MAX_RESOLUTION:
            raise MapFormatError(
                f"grid resolution must be between {MIN_RESOLUTION:g} and {MAX_RESOLUTION:g} map units "
                f"a cell, got {res:g}"
            )
        object.__setattr__(self, "resolution", res)
        origin = finite_array(self.origin, "grid origin", (2,), error=MapFormatError)
        if not np.abs(origin).max() <= BOUNDS_LIMIT:
            raise MapFormatError(
                f"grid origin {origin.tolist()} is out of range: a grid must lie within {BOUNDS_LIMIT:g} "
                "map units of 0"
            )
        ny, nx = occ.shape
        far = max(abs(origin[0] + nx * res), abs(origin[1] + ny * res))
        if not far <= BOUNDS_LIMIT:
            raise MapFormatError(
                f"grid of {nx} x {ny} cells of {res:g} from origin {origin.tolist()} reaches {far:g}: a grid "
                f"must lie within {BOUNDS_LIMIT:g} map units of 0"
            )
        origin.setflags(write=False)
        object.__setattr__(self, "origin", origin)

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``: rows, then columns."""
        return self.occupied.shape  # type: ignore[return-value]

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(xmin, xmax, ymin, ymax)`` of the area the cells cover."""
        ny, nx = self.shape
        x0, y0 = float(self.origin[0]), float(self.origin[1])
        return x0, x0 + nx * self.resolution, y0, y0 + ny * self.resolution

    def __repr__(self) -> str:
        ny, nx = self.shape
        return (
            f"OccupancyGrid({nx} x {ny} cells of {self.resolution:g}, origin={self.origin.tolist()}, "
            f"occupied={int(self.occupied.sum())})"
        )

    @cached_property
    def row_counts(self) -> np.ndarray:
        """Occupied cells counted along each row, as the compiled checker reads them: entry
        ``r * (nx + 1) + c`` is the number of occupied cells of row ``r`` left of column ``c``.

        Returns
        -------
        numpy.ndarray of int32, shape (ny * (nx + 1),)
        """
        ny, nx = self.shape
        counts = np.zeros((ny, nx + 1), dtype=np.int32)
        np.cumsum(self.occupied, axis=1, dtype=np.int32, out=counts[:, 1:])
        # Writable: numba types a read-only array apart, and would compile every kernel again.
        return counts.reshape(-1)

    def cells_of(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Column and row of the cell holding each point, shape (M,) each; -1 outside the grid
        (and for a NaN point). A point on a shared edge belongs to the cell above or right."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        ny, nx = self.shape
        with np.errstate(invalid="ignore"):
            fx = np.floor((pts[:, 0] - self.origin[0]) / self.resolution)
            fy = np.floor((pts[:, 1] - self.origin[1]) / self.resolution)
        inside = (fx >= 0) & (fx < nx) & (fy >= 0) & (fy < ny)
        ix = np.where(inside, np.nan_to_num(fx), -1).astype(np.int64)
        iy = np.where(inside, np.nan_to_num(fy), -1).astype(np.int64)
        return ix, iy

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Exact distance from each point to the nearest occupied cell (a closed square).

        Parameters
        ----------
        points : numpy.ndarray, shape (M, 2)

        Returns
        -------
        numpy.ndarray, shape (M,)
            The distance; 0 on a cell's edge; inside an occupied cell, minus the distance to the
            nearest point outside every occupied cell. ``inf`` when no cell is occupied, and
            ``-inf`` for a NaN point: a collision.
        """
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        out = np.full(len(pts), -np.inf)
        ok = np.isfinite(pts).all(axis=1)
        if not ok.any():
            return out
        q = pts[ok]
        ix, iy = self.cells_of(q)
        inside = ix >= 0
        blocked = np.zeros(len(q), dtype=bool)
        blocked[inside] = self.occupied[iy[inside], ix[inside]]
        d = np.empty(len(q))
        if (~blocked).any():
            d[~blocked] = self._distance(q[~blocked], inside=False)
        if blocked.any():
            d[blocked] = -self._distance(q[blocked], inside=True)
        out[ok] = d
        return out

    # --- exact distances --------------------------------------------------------------------
    #
    # The nearest point of a union of cells lies on its boundary, on the side of a cell that
    # faces a cell of the other kind (or the grid's edge). So only "boundary" cells matter: the
    # occupied cells with a free 4-neighbour (to measure from free points) and the free cells
    # with an occupied 4-neighbour (to measure how deep a point lies inside).

    def _distance(self, pts: np.ndarray, inside: bool) -> np.ndarray:
        """Distance from each point to the nearest occupied cell or, with ``inside``, to the
        nearest free cell or the outside of the grid (which holds no occupied cell)."""
        if len(pts) <= _DIRECT_POINTS:
            d = np.array([self._window_distance(p, inside) for p in pts])
        else:
            d = self._tree_distance(pts, inside)
        if inside:
            x0, x1, y0, y1 = self.extent
            edge = np.minimum.reduce([pts[:, 0] - x0, x1 - pts[:, 0], pts[:, 1] - y0, y1 - pts[:, 1]])
            d = np.minimum(d, edge)
        return d

    def _centres(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        h = 0.5 * self.resolution
        x = self.origin[0] + cols * self.resolution + h
        y = self.origin[1] + rows * self.resolution + h
        return np.stack([x, y], axis=1)

    def _square_distance(self, pts: np.ndarray, centres: np.ndarray) -> np.ndarray:
        """Distance from each point to each cell's square, shape (M, K)."""
        h = 0.5 * self.resolution
        gap = np.maximum(np.abs(pts[:, None, :] - centres[None, :, :]) - h, 0.0)
        return np.hypot(gap[..., 0], gap[..., 1])

    def _window_distance(self, p: np.ndarray, inside: bool) -> float:
        """One point's distance, searching squares of cells around it that double in size until
        the answer is certain: a cell outside a window of half-side ``w`` cells around the
        point's cell is at least ``w`` cells away."""
        ny, nx = self.shape
        res = self.resolution
        cx = int(min(max(math.floor((p[0] - self.origin[0]) / res), -1), nx))
        cy = int(min(max(math.floor((p[1] - self.origin[1]) / res), -1), ny))
        w = 4
        while True:
            r0, r1 = max(cy - w, 0), min(cy + w + 1, ny)
            c0, c1 = max(cx - w, 0), min(cx + w + 1, nx)
            block = self.occupied[r0:r1, c0:c1]
            rows, cols = np.nonzero(~block if inside else block)
            covers_all = r0 == 0 and c0 == 0 and r1 == ny and c1 == nx
            if len(rows):
                best = float(self._square_distance(p[None], self._centres(rows + r0, cols + c0)).min())
                if best <= w * res or covers_all:
                    return best
            elif covers_all:
                return math.inf
            w *= 2

    @cached_property
    def _trees(self) -> dict:
        """k-d trees of the boundary cells' centres, built on first use: ``{inside: (tree, centres)}``."""
        from scipy.spatial import cKDTree

        occ = self.occupied
        pad = np.pad(occ, 1, constant_values=False)
        near_free = ~pad[:-2, 1:-1] | ~pad[2:, 1:-1] | ~pad[1:-1, :-2] | ~pad[1:-1, 2:]
        near_occupied = pad[:-2, 1:-1] | pad[2:, 1:-1] | pad[1:-1, :-2] | pad[1:-1, 2:]
        trees = {}
        for inside, cells in ((False, occ & near_free), (True, ~occ & near_occupied)):
            centres = self._centres(*np.nonzero(cells))
            trees[inside] = (cKDTree(centres) if len(centres) else None, centres)
        return trees

    def _tree_distance(self, pts: np.ndarray, inside: bool) -> np.ndarray:
        """Exact distances through a k-d tree of the boundary cells' centres. The distance to a
        square is between ``h`` and ``h * sqrt(2)`` less than the distance to its centre (``h``
        its half side), so every square that can be nearest has its centre within
        ``d0 + h (sqrt(2) - 1)`` of the point, ``d0`` the distance to the nearest centre."""
        kd, centres = self._trees[inside]
        if kd is None:
            return np.full(len(pts), np.inf)
        h = 0.5 * self.resolution
        d0, _ = kd.query(pts)
        reach = d0 + h * (math.sqrt(2.0) - 1.0) + 1e-9 * (1.0 + d0)
        out = np.empty(len(pts))
        for i, near in enumerate(kd.query_ball_point(pts, reach)):
            out[i] = self._square_distance(pts[i : i + 1], centres[near]).min()
        return out
