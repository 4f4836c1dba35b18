"""The collision test: a point against the collision index and the occupancy grid, a pose of
the robot's body, and a motion (a primitive's samples), certified as argued in
:func:`pose_clear`.

The index travels as two flat arrays, ``cf`` and ``ci`` (their slots are named in
:mod:`mprrt._core.layout`; built by :mod:`mprrt.world.index`), the occupancy grid as its
``gmeta`` and per-row counts, grouped in a :class:`~mprrt._core.structs.PackedIndex`; the
body is a :class:`~mprrt._core.structs.Body`. Every test fails closed: a NaN fails it.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .geometry import point_segment_distance
from .layout import (
    CF_EDGES,
    CF_GRID,
    CF_XMAX,
    CF_XMIN,
    CF_YMAX,
    CF_YMIN,
    CI_CELL_CLEARANCE,
    CI_CELL_EDGES,
    CI_CELL_POLY_START,
    CI_CELL_POLYS,
    CI_CELL_START,
    CI_CELL_STATE,
    CI_NEDGES,
    CI_POLY_START,
    GRID_CELL,
    GRID_NX,
    GRID_NY,
    GRID_X0,
    GRID_Y0,
)


@njit(cache=True)
def point_in_polygon(px, py, cf, base, first, last):
    """Even-odd test of (px, py) against the closed boundary edges ``first:last`` at ``cf[base:]``.

    True (blocked) as well when a crossing cannot be computed (an overflow)."""
    inside = False
    for e in range(first, last):
        j = base + 4 * e
        ay = cf[j + 1]
        by = cf[j + 3]
        if (ay > py) != (by > py):
            ax = cf[j]
            bx = cf[j + 2]
            x_cross = ax + (py - ay) * (bx - ax) / (by - ay)
            if not abs(x_cross) < math.inf:
                return True
            if px < x_cross:
                inside = not inside
    return inside


# What :func:`index_clear` answers.
BLOCKED = 0
CLEAR = 1
ASK_GRID = 2  # clear of the edges and polygons; the occupancy grid has the last word


@njit(cache=True, inline="always")
def point_clear(px, py, grid):
    """True when the clearance at (px, py) is at least ``margin`` (exact, like World.is_clear):
    the collision index's answer (:func:`index_clear`), then the occupancy grid's where the
    index defers to it (:func:`grid_clear`).

    Fails closed: every test is written so that a NaN fails it.
    """
    answer = index_clear(px, py, grid.cf, grid.ci, grid.margin)
    if answer == ASK_GRID:
        return grid_clear(px, py, grid.margin, grid.gmeta, grid.rows)
    return answer == CLEAR


@njit(cache=True, inline="always")
def index_clear(px, py, cf, ci, margin):
    """The collision index's part of :func:`point_clear`: BLOCKED, CLEAR, or ASK_GRID.

    A cell's state is 0 when it is clear everywhere (most of a map: one lookup), 1 when it is
    blocked everywhere, 2 when points in it need the exact tests below against its listed edges
    and polygons, 3 when they need those and the occupancy grid's (ASK_GRID when they pass).

    Fails closed: every test is written so that a NaN fails it. The bounds come first, so that a
    NaN or infinite point (or margin) is blocked before ``int()`` would make a cell of it.
    """
    # Bitwise, not short-circuit: one branch instead of four hard-to-predict ones.
    if not (
        (px - cf[CF_XMIN] >= margin)
        & (cf[CF_XMAX] - px >= margin)
        & (py - cf[CF_YMIN] >= margin)
        & (cf[CF_YMAX] - py >= margin)
    ):
        return BLOCKED
    cell = _index_cell(px, py, cf)
    state = ci[ci[CI_CELL_STATE] + cell]
    if state == 0:
        return CLEAR
    if state == 1:
        return BLOCKED
    n_edges = ci[CI_NEDGES]
    offsets = CF_EDGES + 4 * n_edges
    starts = ci[CI_CELL_START]
    listed = ci[CI_CELL_EDGES]
    for k in range(ci[starts + cell], ci[starts + cell + 1]):
        e = ci[listed + k]
        j = CF_EDGES + 4 * e
        d = point_segment_distance(px, py, cf[j], cf[j + 1], cf[j + 2], cf[j + 3]) - cf[offsets + e]
        if not d >= margin:  # a NaN distance is a collision
            return BLOCKED
    starts = ci[CI_CELL_POLY_START]
    listed = ci[CI_CELL_POLYS]
    poly_start = ci[CI_POLY_START]
    for k in range(ci[starts + cell], ci[starts + cell + 1]):
        p = ci[listed + k]
        if point_in_polygon(px, py, cf, offsets + n_edges, ci[poly_start + p], ci[poly_start + p + 1]):
            return BLOCKED
    return ASK_GRID if state == 3 else CLEAR


@njit(cache=True, inline="always")
def grid_clear(px, py, margin, gmeta, rows):
    """True when no occupied cell of the occupancy grid (a closed square) is nearer than ``margin``
    to (px, py): exact, not rounded to cells.

    Works in cell units. Row ``r`` covers [r, r + 1]; when the point is ``dy`` from it vertically,
    a cell of that row is nearer than ``margin`` exactly when its column interval meets the open
    interval of half-width ``w = sqrt(margin^2 - dy^2)`` around the point, and the row's running
    count of occupied cells says in two lookups whether any such cell is occupied. The interval is
    widened by a relative 1e-12, so that rounding can only ever block a point, never clear it.
    ``(px, py)`` must be finite (point_clear tests the bounds first).
    """
    nx = gmeta[GRID_NX]
    if nx == 0.0:  # no grid
        return True
    res = gmeta[GRID_CELL]
    u = (px - gmeta[GRID_X0]) / res
    v = (py - gmeta[GRID_Y0]) / res
    m = margin / res * (1.0 + 1e-12)
    r_lo = max(math.floor(v - m), 0.0)
    r_hi = min(math.floor(v + m), gmeta[GRID_NY] - 1.0)
    stride = int(nx) + 1
    r = r_lo
    while r <= r_hi:
        if v < r:
            dy = r - v
        elif v > r + 1.0:
            dy = v - (r + 1.0)
        else:
            dy = 0.0
        if dy < m:
            w = math.sqrt(m * m - dy * dy) * (1.0 + 1e-12)
            c_lo = max(math.floor(u - w), 0.0)
            c_hi = min(math.floor(u + w), nx - 1.0)
            if c_lo <= c_hi:
                base = int(r) * stride
                if rows[base + int(c_hi) + 1] - rows[base + int(c_lo)] > 0:
                    return False
        r += 1.0
    return True


@njit(cache=True, inline="always")
def _index_cell(x, y, cf):
    """The collision index's cell holding (x, y), clamped to the grid."""
    nx = int(cf[CF_GRID + GRID_NX])
    ix = min(max(int((x - cf[CF_GRID + GRID_X0]) / cf[CF_GRID + GRID_CELL]), 0), nx - 1)
    iy = min(max(int((y - cf[CF_GRID + GRID_Y0]) / cf[CF_GRID + GRID_CELL]), 0), int(cf[CF_GRID + GRID_NY]) - 1)
    return iy * nx + ix


@njit(cache=True, inline="always")
def surely_clear_within(x, y, reach, grid):
    """True when every point within ``reach`` of (x, y) is clear by ``margin``, from the cell bound.

    Clearance is 1-Lipschitz: a point within ``reach`` of the node has at least the node's
    clearance minus ``reach``, and the node has at least its cell's lower bound. False for a
    point outside the bounds (or NaN) and for a NaN bound: then every sample gets checked.
    """
    cf = grid.cf
    if not ((x >= cf[CF_XMIN]) & (x <= cf[CF_XMAX]) & (y >= cf[CF_YMIN]) & (y <= cf[CF_YMAX])):
        return False
    return cf[grid.ci[CI_CELL_CLEARANCE] + _index_cell(x, y, cf)] - reach >= grid.margin


@njit(cache=True, inline="always")
def pose_clear(x, y, th, body):
    """True when the robot's body at (x, y, th) is clear by the motion margin (certified).

    A disc: its reference point clear by ``body.outer.margin`` (the radius plus half the
    sample spacing). A polygon footprint of reach R, every point of which moves at most ``L``
    between consecutive samples (``L = ds + R |dtheta|``): every point of its boundary must be
    clear by more than ``L / 2``. The boundary is cut into pieces of length at most ``H``, each
    with points at most ``h`` apart. A piece is clear when its midpoint clears ``L / 2 + H / 2``
    (``body.coarse``: every point of the piece is within ``H / 2`` of it), or else when each of
    its points clears ``(L + h) / 2`` (``body.edge``); both margins are widened a little, so the
    inequalities are strict. Filters first: the reference point clear by ``R + L / 2 + h / 2``
    (``body.outer``) clears every boundary point at once; one nearer than the inscribed radius
    to an obstacle (``body.inner``) has the obstacle inside the body; and discs of radius at
    most ``r`` that together cover the body (a long body needs several, each much smaller than
    its circumscribed disc), each centre clear by ``r + L / 2`` (``body.cover``), clear every
    body point by more than ``L / 2`` too.

    Why that certifies the motion (the proof the validator re-checks independently): let
    ``p(t)`` be any boundary point of the body during the motion between samples ``k`` and
    ``k + 1``. Its path is at most ``L`` long, so it lies within ``L / 2`` of its place at the
    nearer sample, where its clearance is more than ``L / 2`` by the tests above (clearance is
    1-Lipschitz); so ``p(t)`` has a clearance above 0. The boundary never touches an obstacle,
    so no obstacle point can cross into the body either: what is inside the body stays inside
    along the whole chain, and the start pose is checked to hold none
    (:meth:`mprrt.planning.validity.ValidityChecker.start_clear`). So the body never overlaps
    an obstacle. Fails closed: a NaN pose is never clear.
    """
    if point_clear(x, y, body.outer):
        return True
    if body.centres.shape[0] == 0:
        return False  # a disc: the outer test is the whole test
    return footprint_clear(x, y, th, body)


@njit(cache=True)
def footprint_clear(x, y, th, body):
    """The footprint part of :func:`pose_clear`, once the circumscribed disc could not decide.

    Not inlined, unlike the tests around it: it holds three more copies of :func:`point_clear`,
    which inlined into every planner kernel would multiply their compile time, and it runs
    only near obstacles, where one call more costs nothing next to the tests it makes.
    """
    centres = body.centres
    n = centres.shape[0]
    if body.use_inner and not point_clear(x, y, body.inner):
        return False
    c = math.cos(th)
    s = math.sin(th)
    discs = body.discs
    covered = discs.shape[0] > 0  # no covering discs: they prove nothing
    for d in range(discs.shape[0]):
        lx = discs[d, 0]
        ly = discs[d, 1]
        if not point_clear(x + c * lx - s * ly, y + s * lx + c * ly, body.cover):
            covered = False
            break
    if covered:
        return True
    coarse = body.coarse
    edge = body.edge
    points = body.points
    starts = body.starts
    for g in range(n):
        lx = centres[g, 0]
        ly = centres[g, 1]
        if point_clear(x + c * lx - s * ly, y + s * lx + c * ly, coarse):
            continue
        for k in range(starts[g], starts[g + 1]):
            lx = points[k, 0]
            ly = points[k, 1]
            if not point_clear(x + c * lx - s * ly, y + s * lx + c * ly, edge):
                return False
    return True


@njit(cache=True, inline="always")
def primitive_free(x, y, th, p, prims, body):
    """True when the body at every sample of primitive ``p`` applied at (x, y, th) is clear.

    The test of each sample is :func:`pose_clear`'s, written out: the circumscribed disc, then
    the footprint (a polygon's only). Calling ``pose_clear`` once a sample made numba count
    references to every array of ``body`` at each call: a motion's test took four times as long
    (5.3 against 1.35 microseconds on the 128 m MovingAI maze).
    """
    samples = prims.samples
    outer = body.outer
    c = math.cos(th)
    s = math.sin(th)
    if body.centres.shape[0] == 0 and outer.gmeta[GRID_NX] == 0.0:
        # A disc in a world without an occupancy grid, the common case, in a loop of its own:
        # the grid's and the footprint's tests, present in the loop though never run, made the
        # rrt loop 1.5 times as long (0.24 against 0.15 s for 10^5 iterations on maze_large);
        # with this loop it takes 0.18 s, the footprint's call in the loop below the rest.
        cf = outer.cf
        ci = outer.ci
        margin = outer.margin
        for k in range(prims.counts[p] - 1, -1, -1):
            lx = samples[p, k, 0]
            ly = samples[p, k, 1]
            # Without a grid no cell defers to one: ASK_GRID cannot come, and would block.
            if index_clear(x + c * lx - s * ly, y + s * lx + c * ly, cf, ci, margin) != CLEAR:
                return False
        return True
    disc = body.centres.shape[0] == 0
    # From the end backwards: the far end is where a motion usually meets a wall.
    for k in range(prims.counts[p] - 1, -1, -1):
        lx = samples[p, k, 0]
        ly = samples[p, k, 1]
        px = x + c * lx - s * ly
        py = y + s * lx + c * ly
        if point_clear(px, py, outer):
            continue
        if disc or not footprint_clear(px, py, th + samples[p, k, 2], body):
            return False
    return True


@njit(cache=True, inline="always")
def edge_free(near, p, x, y, th, free_node, prims, body):
    """Is primitive ``p`` from node ``near`` collision-free? ``free_node[near]`` caches that the
    node's cell is clear by more than the reach, so that no sample needs checking."""
    if free_node[near]:
        return True
    return primitive_free(x, y, th, p, prims, body)


@njit(cache=True)
def clear_poses(poses, body):
    """Vector form of :func:`pose_clear` over ``poses`` (M, 3), for the start check and tests."""
    out = np.zeros(poses.shape[0], dtype=np.bool_)
    for i in range(poses.shape[0]):
        out[i] = pose_clear(poses[i, 0], poses[i, 1], poses[i, 2], body)
    return out


@njit(cache=True)
def clear_points(points, grid):
    """Vector form of :func:`point_clear`, for tests and the problem check."""
    out = np.zeros(points.shape[0], dtype=np.bool_)
    for i in range(points.shape[0]):
        out[i] = point_clear(points[i, 0], points[i, 1], grid)
    return out
