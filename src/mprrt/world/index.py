"""A uniform grid over the world listing, per cell, the obstacle edges that matter there.

The planner's compiled checker asks one question: is the clearance at a point at least the
margin? Only edges closer than the margin (plus their half-width) to a point's cell can say
no, so each cell lists exactly those, found once by measuring each edge against the cells
near it. An occupancy grid needs no list: a summed-area table of its occupied cells bounds each
index cell's clearance to it, and a point in a cell that bound cannot clear is tested exactly
against the grid's rows (:func:`mprrt._core.collision.grid_clear`). The check stays exact (the
same answer as :meth:`World.is_clear`), with no grid error to add to the margin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely

from ..errors import InvalidInputError
from .geometry import segment_box_distance

__all__ = ["CollisionIndex", "build_index"]

# Keep the grid below this many cells; finer cells list fewer edges each.
_MAX_CELLS = 250_000
# How far past the margin each cell's clearance bound is known: enough for the node-level
# shortcut of any primitive set whose samples stay within this of their start.
_LOOKAHEAD = 2.0
# Slack on the listing test: an extra edge costs a little time, a missing one a wrong answer.
_SLACK = 1e-9


@dataclass(frozen=True, eq=False)
class CollisionIndex:
    """Flat arrays for :func:`mprrt._core.collision.point_clear`; see :func:`build_index`.

    Attributes
    ----------
    margin : float
        The clearance the index answers for.
    grid : numpy.ndarray, shape (5,)
        ``[x0, y0, cell, nx, ny]`` (slots ``GRID_*`` of :mod:`mprrt._core.layout`).
    cell_start, cell_edges : numpy.ndarray of int
        CSR lists of edge indices per cell.
    edges, offsets : numpy.ndarray
        All obstacle edges ``[ax, ay, bx, by]`` (walls, then polygon boundaries) and the
        distance to subtract from each (a wall's half-width, 0 for polygons).
    cell_state : numpy.ndarray of int8
        0 for a cell clear by the margin everywhere (nothing listed, inside the bounds by the
        margin, no occupied grid cell that near), 1 for a cell wholly inside a polygon or the
        grid's occupied cells, 2 for a cell needing the exact test against its listed edges and
        polygons, 3 for one needing that and the exact test against the grid.
    cell_poly_start, cell_polys : numpy.ndarray of int
        CSR lists of polygons whose inside test a cell needs.
    poly_start, poly_edges : numpy.ndarray
        Each polygon's boundary edges, contiguous.
    cell_clearance : numpy.ndarray
        A lower bound of the clearance anywhere in each cell: a node whose cell's bound exceeds
        the margin by the primitives' reach needs no per-sample check at all.
    gmeta, grid_rows : numpy.ndarray
        The occupancy grid as :func:`mprrt._core.collision.grid_clear` reads it (see
        :class:`mprrt._core.structs.PackedIndex`); its ``nx`` is 0 when there is none.
    cf, ci : numpy.ndarray
        All of the above but the grid packed into one float64 and one int64 array, as the kernels take it
        (slots ``CF_*`` and ``CI_*`` of :mod:`mprrt._core.layout`); built with the index.
    """

    margin: float
    bounds: np.ndarray
    grid: np.ndarray
    cell_start: np.ndarray
    cell_edges: np.ndarray
    edges: np.ndarray
    offsets: np.ndarray
    cell_state: np.ndarray
    cell_poly_start: np.ndarray
    cell_polys: np.ndarray
    poly_start: np.ndarray
    poly_edges: np.ndarray
    cell_clearance: np.ndarray
    gmeta: np.ndarray
    grid_rows: np.ndarray

    cf: np.ndarray = field(init=False, repr=False)
    ci: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        from .._core import layout as L

        head = np.zeros(L.CF_EDGES)
        head[[L.CF_XMIN, L.CF_XMAX, L.CF_YMIN, L.CF_YMAX]] = self.bounds
        head[L.CF_GRID : L.CF_GRID + L.GRID_SIZE] = self.grid
        cf = np.concatenate(
            [head, self.edges.ravel(), self.offsets, self.poly_edges.ravel(), self.cell_clearance]
        ).astype(np.float64)
        sections = {  # in the order they are laid out
            L.CI_CELL_START: self.cell_start,
            L.CI_CELL_EDGES: self.cell_edges,
            L.CI_CELL_STATE: self.cell_state.astype(np.int64),
            L.CI_CELL_POLY_START: self.cell_poly_start,
            L.CI_CELL_POLYS: self.cell_polys,
            L.CI_POLY_START: self.poly_start,
        }
        header = np.zeros(L.CI_HEADER, dtype=np.int64)
        header[L.CI_NEDGES] = len(self.edges)
        header[list(sections)] = L.CI_HEADER + np.cumsum([0, *(len(a) for a in sections.values())][:-1])
        header[L.CI_CELL_CLEARANCE] = len(cf) - len(self.cell_clearance)
        ci = np.concatenate([header, *sections.values()]).astype(np.int64)
        object.__setattr__(self, "cf", np.ascontiguousarray(cf))
        object.__setattr__(self, "ci", np.ascontiguousarray(ci))

    @property
    def cell(self) -> float:
        """The index's cell size."""
        from .._core.layout import GRID_CELL

        return float(self.grid[GRID_CELL])

    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """The packed arrays ``(cf, ci)``."""
        return self.cf, self.ci

    @property
    def struct(self):
        """The index as the kernels take it: a :class:`mprrt._core.structs.PackedIndex`."""
        from .._core.structs import PackedIndex

        return PackedIndex(self.cf, self.ci, self.margin, self.gmeta, self.grid_rows)

    def is_clear(self, points: np.ndarray) -> np.ndarray:
        """Compiled check of ``points`` (M, 2): True where the clearance is at least ``margin``."""
        from .._core.collision import clear_points

        pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
        return clear_points(pts, self.struct)


def _csr(rows: np.ndarray, cols: np.ndarray, n_rows: int) -> tuple[np.ndarray, np.ndarray]:
    order = np.lexsort((cols, rows))
    start = np.zeros(n_rows + 1, dtype=np.int64)
    np.add.at(start, rows + 1, 1)
    return np.cumsum(start), cols[order].astype(np.int64)


# The most (cell, edge) candidate pairs measured at once (a few hundred bytes each): a map of
# many long edges is measured in parts. One edge has at most _MAX_CELLS.
_PAIRS_AT_ONCE = 1 << 21


def _cell_edge_pairs(edges, x0, y0, cell, nx, ny, reach) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every (cell, edge) pair of the grid's cells and ``edges`` at most ``reach`` apart (or
    not known not to be: a distance that is NaN is kept), with the distance.

    The candidates are the cells that the edge's bounding box, widened by ``reach``, overlaps;
    each is measured exactly (:func:`~mprrt.world.geometry.segment_box_distance`).
    """
    lo_x, hi_x = np.minimum(edges[:, 0], edges[:, 2]) - reach, np.maximum(edges[:, 0], edges[:, 2]) + reach
    lo_y, hi_y = np.minimum(edges[:, 1], edges[:, 3]) - reach, np.maximum(edges[:, 1], edges[:, 3]) + reach
    with np.errstate(invalid="ignore"):
        i0 = np.clip(np.floor((lo_x - x0) / cell), 0, nx - 1)
        i1 = np.clip(np.floor((hi_x - x0) / cell), 0, nx - 1)
        j0 = np.clip(np.floor((lo_y - y0) / cell), 0, ny - 1)
        j1 = np.clip(np.floor((hi_y - y0) / cell), 0, ny - 1)
    # A NaN end (ruled out by World, kept safe here) spans the whole grid: every cell lists it.
    i0, j0 = np.nan_to_num(i0, nan=0).astype(np.int64), np.nan_to_num(j0, nan=0).astype(np.int64)
    i1, j1 = np.nan_to_num(i1, nan=nx - 1).astype(np.int64), np.nan_to_num(j1, nan=ny - 1).astype(np.int64)
    width = i1 - i0 + 1
    counts = width * (j1 - j0 + 1)
    rows, cols, dists = [], [], []
    first = 0
    while first < len(edges):  # edges in groups of at most _PAIRS_AT_ONCE candidates
        ends = np.cumsum(counts[first:])
        last = first + max(1, int(np.searchsorted(ends, _PAIRS_AT_ONCE, side="right")))
        e = np.repeat(np.arange(first, last), counts[first:last])
        k = np.arange(len(e)) - np.repeat(
            np.cumsum(counts[first:last]) - counts[first:last], counts[first:last]
        )
        ix, iy = i0[e] + k % width[e], j0[e] + k // width[e]
        lo = np.column_stack([x0 + ix * cell, y0 + iy * cell])
        hi = np.column_stack([x0 + (ix + 1) * cell, y0 + (iy + 1) * cell])
        d = segment_box_distance(edges[e], lo, hi)
        near = ~(d > reach)  # NaN is kept
        rows.append(iy[near] * nx + ix[near])
        cols.append(e[near])
        dists.append(d[near])
        first = last
    if not rows:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty, np.zeros(0)
    return np.concatenate(rows), np.concatenate(cols), np.concatenate(dists)


def _grid_bounds(grid, lo_x: np.ndarray, lo_y: np.ndarray, cell: float, limit: float):
    """For square cells of side ``cell`` with lower-left corners ``(lo_x, lo_y)``: a lower bound
    of the clearance to ``grid``'s occupied cells anywhere in each (exact to a grid cell, and
    at least ``limit`` where nothing is that near), and whether occupied cells cover it wholly.

    A summed-area table counts the occupied cells in any rectangle of grid cells in four lookups.
    If the grid cells overlapping a cell, widened by ``k`` on every side, hold none occupied, each
    occupied cell lies at least ``k`` grid cells beyond the cell along x or y, so at least ``k``
    resolutions away; a binary search finds the largest such ``k`` for all cells at once.
    """
    res = grid.resolution
    gx0, gy0 = float(grid.origin[0]), float(grid.origin[1])
    ny, nx = grid.shape
    # int32 holds every count: a grid has at most MAX_GRID_CELLS (64M) cells.
    table = np.zeros((ny + 1, nx + 1), dtype=np.int32)
    np.cumsum(grid.row_counts.reshape(ny, nx + 1), axis=0, out=table[1:])
    # The grid cells a cell overlaps, rounded outwards (so that rounding can only lower a bound).
    c0 = np.floor((lo_x - gx0) / res - 1e-9).astype(np.int64)
    c1 = np.floor((lo_x + cell - gx0) / res + 1e-9).astype(np.int64)
    r0 = np.floor((lo_y - gy0) / res - 1e-9).astype(np.int64)
    r1 = np.floor((lo_y + cell - gy0) / res + 1e-9).astype(np.int64)

    def occupied_within(k: np.ndarray) -> np.ndarray:
        a, b = np.clip(c0 - k, 0, nx), np.clip(c1 + k + 1, 0, nx)
        ra, rb = np.clip(r0 - k, 0, ny), np.clip(r1 + k + 1, 0, ny)
        return table[rb, b] - table[ra, b] - table[rb, a] + table[ra, a]

    top = math.ceil(limit / res) + 1
    lo = np.full(len(lo_x), -1, dtype=np.int64)  # largest k known to hold no occupied cell
    hi = np.full(len(lo_x), top + 1, dtype=np.int64)  # smallest k known to hold one (or past the top)
    while True:
        open_ = hi - lo > 1
        if not open_.any():
            break
        mid = (lo + hi) // 2
        empty = occupied_within(mid) == 0
        lo = np.where(open_ & empty, mid, lo)
        hi = np.where(open_ & ~empty, mid, hi)
    bound = np.where(lo >= 0, lo * res, -np.inf)
    inside = (c0 >= 0) & (c1 < nx) & (r0 >= 0) & (r1 < ny)
    area = (c1 - c0 + 1) * (r1 - r0 + 1)
    covered = inside & (occupied_within(np.zeros_like(lo)) == area)
    return bound, covered


def build_index(world, margin: float, min_cell: float = 0.0) -> CollisionIndex:
    """Build the edge grid of ``world`` for clearance queries at ``margin``.

    Parameters
    ----------
    world : World
    margin : float
        Clearance the planner requires at every sample (robot radius + half the sample step).
    min_cell : float
        The least cell size (by default the margin): coarser cells build faster and answer a
        little slower, for an index asked once a point (the cost-to-go bound's).

    Returns
    -------
    CollisionIndex

    Raises
    ------
    mprrt.errors.InvalidInputError
        If ``margin`` is NaN or infinite.

    Notes
    -----
    One function, not split into steps: split (edges, polygons, cell states) it built the
    index of maze_large at margin 0.05 some 5 % slower (about 190 against 180 ms).
    """
    margin = float(margin)
    if not math.isfinite(margin):
        raise InvalidInputError(f"collision index margin must be finite, got {margin!r}")
    x0, x1, y0, y1 = (float(v) for v in world.bounds)
    width, height = x1 - x0, y1 - y0
    # Cells as wide as the margin: a thin band of them near walls needs exact tests, and the
    # index builds in milliseconds (finer cells plan a little faster, build slower).
    cell = max(margin, float(min_cell), math.sqrt(width * height / _MAX_CELLS))
    nx, ny = max(1, math.ceil(width / cell)), max(1, math.ceil(height / cell))
    n_cells = nx * ny
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny))
    ix, iy = ix.ravel(), iy.ravel()  # cell index = iy * nx + ix

    n_wall = len(world.wall_segments)
    edges = np.ascontiguousarray(np.vstack([world.wall_segments, world.polygon_edges]), dtype=np.float64)
    offsets = np.concatenate([world.wall_half_widths, np.zeros(len(world.polygon_edges))])
    owner = np.full(len(edges), -1, dtype=np.int64)  # polygon of each edge, -1 for walls
    for k, first in enumerate(world.polygon_starts):
        last = world.polygon_starts[k + 1] if k + 1 < len(world.polygon_starts) else len(world.polygon_edges)
        owner[n_wall + first : n_wall + last] = k

    # One query finds every edge near each cell, far enough out for both uses: the listing
    # (edges closer than the margin) and each cell's clearance lower bound, known up to
    # margin + _LOOKAHEAD (a cell with nothing that near is at least that clear).
    rows = cols = np.zeros(0, dtype=np.int64)
    edge_bound = np.full(n_cells, margin + _LOOKAHEAD)
    if len(edges):
        look = margin + _LOOKAHEAD + float(offsets.max()) + _SLACK
        rows, cols, distance = _cell_edge_pairs(edges, x0, y0, cell, nx, ny, look)
        exact = distance - offsets[cols]
        # Fail closed: a distance that is NaN or inf (an overflow; World's limits rule it out)
        # lists the edge and drops the cell's bound, rather than passing the cell as clear.
        exact = np.where(np.isfinite(exact), exact, -np.inf)
        np.minimum.at(edge_bound, rows, exact)
        keep = ~(exact >= margin + _SLACK)
        rows, cols = rows[keep], cols[keep]
    cell_start, cell_edges = _csr(rows, cols, n_cells)

    # Polygons: a cell listing one of a polygon's edges tests points against it; a cell that
    # lists none of them lies wholly inside or wholly outside, which its centre tells.
    is_poly = owner[cols] >= 0
    pairs = np.unique(np.stack([rows[is_poly], owner[cols[is_poly]]], axis=1), axis=0).reshape(-1, 2)
    cell_poly_start, cell_polys = _csr(pairs[:, 0], pairs[:, 1], n_cells)
    blocked = np.zeros(n_cells, dtype=bool)
    cx, cy = x0 + (ix + 0.5) * cell, y0 + (iy + 0.5) * cell
    for k, poly in enumerate(world.polygons):
        inside = shapely.contains_xy(shapely.Polygon(poly), cx, cy)
        tested = np.zeros(n_cells, dtype=bool)
        tested[pairs[pairs[:, 1] == k, 0]] = True
        blocked |= inside & ~tested
    # A cell is clear everywhere when it lists nothing and lies inside the bounds by the margin.
    lo_x, lo_y = x0 + ix * cell, y0 + iy * cell
    inner = (
        (lo_x - x0 >= margin + _SLACK)
        & (x1 - (lo_x + cell) >= margin + _SLACK)
        & (lo_y - y0 >= margin + _SLACK)
        & (y1 - (lo_y + cell) >= margin + _SLACK)
    )
    listed = (np.diff(cell_start) > 0) | (np.diff(cell_poly_start) > 0)
    # The occupancy grid: a bound on each cell's clearance to it, and whether the grid covers
    # the whole cell (then it is blocked); a cell nearer to it than the margin tests points.
    grid_bound = np.full(n_cells, np.inf)
    if world.grid is not None:
        grid_bound, covered = _grid_bounds(world.grid, lo_x, lo_y, cell, margin + _LOOKAHEAD)
        blocked |= covered
    near_grid = ~(grid_bound >= margin + _SLACK)
    state = np.full(n_cells, 2, dtype=np.int8)
    state[inner & ~listed & ~near_grid] = 0
    state[near_grid] = 3
    state[blocked] = 1
    poly_start = np.append(world.polygon_starts, len(world.polygon_edges)).astype(np.int64)

    # Clearance lower bound per cell: the nearer of the bounds, the edges found above and the grid.
    hi_x, hi_y = lo_x + cell, lo_y + cell
    clearance = np.minimum.reduce([lo_x - x0, x1 - hi_x, lo_y - y0, y1 - hi_y, edge_bound, grid_bound])
    clearance[blocked | np.isnan(clearance)] = -np.inf

    gmeta, rows = _occupancy(world)
    return CollisionIndex(
        margin=float(margin),
        gmeta=gmeta,
        grid_rows=rows,
        bounds=np.ascontiguousarray(world.bounds, dtype=np.float64),
        grid=np.array([x0, y0, cell, nx, ny], dtype=np.float64),
        cell_start=cell_start,
        cell_edges=cell_edges,
        edges=edges,
        offsets=np.ascontiguousarray(offsets, dtype=np.float64),
        cell_state=state,
        cell_poly_start=cell_poly_start,
        cell_polys=cell_polys,
        poly_start=poly_start,
        poly_edges=np.ascontiguousarray(world.polygon_edges, dtype=np.float64),
        cell_clearance=clearance,
    )


def _occupancy(world) -> tuple[np.ndarray, np.ndarray]:
    """The occupancy grid as the kernels read it: ``gmeta`` (a grid, slots ``GRID_*`` of
    :mod:`mprrt._core.layout`; no columns when the world has no grid) and its row counts."""
    from .._core import layout as L

    gmeta = np.zeros(L.GRID_SIZE)
    if world.grid is None:
        return gmeta, np.zeros(1, dtype=np.int32)
    g = world.grid
    gmeta[L.GRID_X0], gmeta[L.GRID_Y0] = g.origin[0], g.origin[1]
    gmeta[L.GRID_CELL] = g.resolution
    gmeta[L.GRID_NX], gmeta[L.GRID_NY] = g.shape[1], g.shape[0]
    return gmeta, g.row_counts
