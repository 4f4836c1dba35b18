"""Numba kernels of the planning core: plain functions over flat float64/int64 arrays.

Everything lives in this one module on purpose: numba's on-disk cache invalidates a function
when *its* source file changes, not when a callee in another file does, so keeping callers and
callees together means a stale cache can never mix old and new code.

The same code runs interpreted under ``NUMBA_DISABLE_JIT=1`` and gives bit-identical results:
the random stream is a xoshiro128** generator on 32-bit words held in uint64 (no overflow in
either mode), math uses ``math.sin``/``math.cos``/``math.sqrt`` (the same libm calls in both), and
rounding uses ``math.floor``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_MASK32 = np.uint64(0xFFFFFFFF)
_U1 = np.uint64(1)
_U5 = np.uint64(5)
_U6 = np.uint64(6)
_U7 = np.uint64(7)
_U9 = np.uint64(9)
_U11 = np.uint64(11)
_U25 = np.uint64(25)
_U32 = np.uint64(32)
_TWO_PI = 2.0 * math.pi
_POSE_QUANTUM = 1e-4  # poses closer than this count as one for duplicate pruning
_HALF_TURN_Q = int(math.floor(math.pi / _POSE_QUANTUM + 0.5))

# The quadtree's parameters: x0, y0, width, height, depth, then the cell sizes of each level.
QT_LEVELS = 11
QT_SIZE = 5 + 2 * QT_LEVELS

# Indices into the int64 ``counters`` array shared between Python and the kernels. C_NODES is
# the number of node rows in use; C_IMPROVED is set when the best path improved (the anytime
# planners return then, so that Python can read the clock); C_WITNESSES, C_FREE_TOP and
# C_HEAP size SST's witness set, its list of free node rows and the lattice search's heap;
# C_PRUNED counts the lattice arrivals dropped for a different state already in their cell.
(C_NODES, C_ITER, C_BEST, C_EXHAUSTED, C_CHECKS,
 C_IMPROVED, C_WITNESSES, C_FREE_TOP, C_HEAP, C_PRUNED) = range(10)  # fmt: skip
N_COUNTERS = 10


# --- random numbers: xoshiro128** (Blackman and Vigna), 32-bit words ---------------------------


@njit(cache=True, inline="always")
def _rotl32(x, k):
    return ((x << k) | (x >> (_U32 - k))) & _MASK32


@njit(cache=True, inline="always")
def rng_next32(s):
    """Next 32-bit output of the xoshiro128** state ``s`` (uint64[4] holding 32-bit words)."""
    result = (_rotl32((s[1] * _U5) & _MASK32, _U7) * _U9) & _MASK32
    t = (s[1] << _U9) & _MASK32
    s[2] ^= s[0]
    s[3] ^= s[1]
    s[1] ^= s[2]
    s[0] ^= s[3]
    s[2] ^= t
    s[3] = _rotl32(s[3], _U11)
    return result


@njit(cache=True, inline="always")
def rng_uniform(s):
    """A double in [0, 1) with 53 random bits."""
    a = float(rng_next32(s) >> _U5)  # 27 bits
    b = float(rng_next32(s) >> _U6)  # 26 bits
    return (a * 67108864.0 + b) / 9007199254740992.0


# --- SE(2) ---------------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def wrap(a):
    w = (a + math.pi) % _TWO_PI - math.pi
    if w >= math.pi:
        w -= _TWO_PI
    return w


# --- collision checking against an edge grid -----------------------------------------------------


@njit(cache=True, inline="always")
def point_segment_distance(px, py, ax, ay, bx, by):
    """NaN when the squared length overflows (x / inf = 0 would give a wrong, larger distance)
    or the result does: callers count NaN as blocked. World's coordinate limits rule both out."""
    dx = bx - ax
    dy = by - ay
    qx = px - ax
    qy = py - ay
    dd = dx * dx + dy * dy
    if not dd < math.inf:
        return math.nan
    t = 0.0
    if dd > 0.0:
        t = (qx * dx + qy * dy) / dd
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    rx = qx - t * dx
    ry = qy - t * dy
    rr = rx * rx + ry * ry
    if not rr < math.inf:
        return math.nan
    return math.sqrt(rr)


# The collision index travels as two flat arrays (see mprrt.world.index.CollisionIndex.packed):
# passing a dozen arrays to a function costs a reference-count update on each, per call, which
# is per sample here. ``cf`` (float64): bounds [0:4], grid [4:9] = x0, y0, cell, nx, ny, then the
# edges (E x 4), their offsets (E), the polygon edges and the cells' clearance lower bounds.
# ``ci`` (int64): a header of E, the start of each int section and of the clearances in cf,
# then cell_start, cell_edges, cell_state, cell_poly_start, cell_polys and poly_start.
F_EDGES = 9
I_NEDGES, I_CELL_START, I_CELL_EDGES, I_CELL_STATE, I_CELL_POLY_START, I_CELL_POLYS, I_POLY_START = range(7)
I_CELL_CLEARANCE = 7  # where in cf the per-cell clearance lower bounds start
I_HEADER = 8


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
        (px - cf[0] >= margin) & (cf[1] - px >= margin) & (py - cf[2] >= margin) & (cf[3] - py >= margin)
    ):
        return BLOCKED
    nx = int(cf[7])
    ix = min(max(int((px - cf[4]) / cf[6]), 0), nx - 1)
    iy = min(max(int((py - cf[5]) / cf[6]), 0), int(cf[8]) - 1)
    cell = iy * nx + ix
    state = ci[ci[I_CELL_STATE] + cell]
    if state == 0:
        return CLEAR
    if state == 1:
        return BLOCKED
    n_edges = ci[I_NEDGES]
    offsets = F_EDGES + 4 * n_edges
    starts = ci[I_CELL_START]
    listed = ci[I_CELL_EDGES]
    for k in range(ci[starts + cell], ci[starts + cell + 1]):
        e = ci[listed + k]
        j = F_EDGES + 4 * e
        d = point_segment_distance(px, py, cf[j], cf[j + 1], cf[j + 2], cf[j + 3]) - cf[offsets + e]
        if not d >= margin:  # a NaN distance is a collision
            return BLOCKED
    starts = ci[I_CELL_POLY_START]
    listed = ci[I_CELL_POLYS]
    poly_start = ci[I_POLY_START]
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
    nx = gmeta[3]
    if nx == 0.0:  # no grid
        return True
    res = gmeta[2]
    u = (px - gmeta[0]) / res
    v = (py - gmeta[1]) / res
    m = margin / res * (1.0 + 1e-12)
    r_lo = max(math.floor(v - m), 0.0)
    r_hi = min(math.floor(v + m), gmeta[4] - 1.0)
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
def surely_clear_within(x, y, reach, grid):
    """True when every point within ``reach`` of (x, y) is clear by ``margin``, from the cell bound.

    Clearance is 1-Lipschitz: a point within ``reach`` of the node has at least the node's
    clearance minus ``reach``, and the node has at least its cell's lower bound. False for a
    point outside the bounds (or NaN) and for a NaN bound: then every sample gets checked.
    """
    cf = grid.cf
    if not ((x >= cf[0]) & (x <= cf[1]) & (y >= cf[2]) & (y <= cf[3])):
        return False
    nx = int(cf[7])
    ix = min(max(int((x - cf[4]) / cf[6]), 0), nx - 1)
    iy = min(max(int((y - cf[5]) / cf[6]), 0), int(cf[8]) - 1)
    return cf[grid.ci[I_CELL_CLEARANCE] + iy * nx + ix] - reach >= grid.margin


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
    if body.centres.shape[0] == 0 and outer.gmeta[3] == 0.0:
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
def bin_rows(th, prims):
    """The rows ``(first, stop)`` of the primitives that apply at heading ``th``: those of the
    bin whose heading is nearest (the lowest on a tie); every row for a fixed set."""
    yaws = prims.bin_yaws
    b = 0
    if yaws.shape[0] > 1:
        best = np.inf
        for k in range(yaws.shape[0]):
            d = abs(wrap(th - yaws[k]))
            if d < best:
                best = d
                b = k
    return prims.bin_starts[b], prims.bin_starts[b + 1]


@njit(cache=True, inline="always")
def step_cost(parent_prim, p, prims):
    """Cost of primitive ``p`` from a node reached by ``parent_prim`` (-1 at a root): its cost,
    plus the gear-change penalty when the two drive in different directions."""
    cost = prims.costs[p]
    if parent_prim >= 0 and prims.directions[parent_prim] != prims.directions[p]:
        cost += prims.gear
    return cost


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


# --- nearest node: an implicit quadtree with per-cell counts ------------------------------------
#
# Level l has 2^l x 2^l cells over the bounds; counts[off(l) + iy * 2^l + ix] is the number of
# active nodes in a cell. Leaves (level D) hold doubly linked lists of their nodes. A query
# descends depth-first, nearest child first, pruning empty cells and cells farther than the best
# node so far. Insertion and removal touch one cell per level: O(D). Empty regions of the map
# cost nothing, unlike a uniform grid whose ring search must cross them.


@njit(cache=True, inline="always")
def _level_offset(level):
    return ((1 << (2 * level)) - 1) // 3  # 1 + 4 + ... + 4^(level-1)


@njit(cache=True, inline="always")
def _leaf_of(x, y, qt):
    depth = int(qt[4])
    side = 1 << depth
    ix = int((x - qt[0]) / qt[2] * side)
    iy = int((y - qt[1]) / qt[3] * side)
    ix = min(max(ix, 0), side - 1)
    iy = min(max(iy, 0), side - 1)
    return ix, iy


@njit(cache=True, inline="always")
def qt_insert(node, x, y, quad):
    qt = quad.params
    counts = quad.counts
    head = quad.head
    nxt = quad.next
    prv = quad.prev
    leaf_of = quad.leaf
    depth = int(qt[4])
    ix, iy = _leaf_of(x, y, qt)
    for level in range(depth + 1):
        shift = depth - level
        counts[_level_offset(level) + (iy >> shift) * (1 << level) + (ix >> shift)] += 1
    leaf = iy * (1 << depth) + ix
    leaf_of[node] = leaf
    prv[node] = -1
    nxt[node] = head[leaf]
    if head[leaf] >= 0:
        prv[head[leaf]] = node
    head[leaf] = node


@njit(cache=True, inline="always")
def qt_remove(node, quad):
    counts = quad.counts
    head = quad.head
    nxt = quad.next
    prv = quad.prev
    leaf_of = quad.leaf
    depth = int(quad.params[4])
    leaf = leaf_of[node]
    if leaf < 0:
        return
    side = 1 << depth
    ix = leaf % side
    iy = leaf // side
    for level in range(depth + 1):
        shift = depth - level
        counts[_level_offset(level) + (iy >> shift) * (1 << level) + (ix >> shift)] -= 1
    if prv[node] >= 0:
        nxt[prv[node]] = nxt[node]
    else:
        head[leaf] = nxt[node]
    if nxt[node] >= 0:
        prv[nxt[node]] = prv[node]
    leaf_of[node] = -1


@njit(cache=True)
def qt_rebuild(n_nodes, poses, quad):
    """Insert every node that is in a quadtree (``leaf_of >= 0``) into the empty one ``qt``,
    ``quad`` describes: a tree grown deeper for more nodes. The nearest-node
    searches are exact whatever the depth, so this changes speed only, never an answer."""
    for n in range(n_nodes):
        if quad.leaf[n] >= 0:
            qt_insert(n, poses[n, 0], poses[n, 1], quad)


@njit(cache=True, inline="always")
def _cell_dist2(qx, qy, level, ix, iy, qt):
    # qt[5 + level] and qt[5 + QT_LEVELS + level] hold the cell size at each level: no division.
    w = qt[5 + level]
    h = qt[5 + QT_LEVELS + level]
    x0 = qt[0] + w * ix
    y0 = qt[1] + h * iy
    dx = max(x0 - qx, 0.0, qx - (x0 + w))
    dy = max(y0 - qy, 0.0, qy - (y0 + h))
    return dx * dx + dy * dy


@njit(cache=True, inline="always")
def _scan_leaf(node, qx, qy, poses, nxt, best, best_i):
    """Fold a leaf's list of nodes, starting at ``node``, into the running nearest."""
    while node >= 0:
        dx = poses[node, 0] - qx
        dy = poses[node, 1] - qy
        d = dx * dx + dy * dy
        if d < best or (d == best and node < best_i):
            best = d
            best_i = node
        node = nxt[node]
    return best, best_i


@njit(cache=True, inline="always")
def _sort_far_first(order, dists, n):
    """Sort the first ``n`` children (``order``, with distances ``dists``) farthest first."""
    for a in range(n):
        far = a
        for b in range(a + 1, n):
            if dists[b] > dists[far]:
                far = b
        tmp_d = dists[a]
        dists[a] = dists[far]
        dists[far] = tmp_d
        tmp_o = order[a]
        order[a] = order[far]
        order[far] = tmp_o


@njit(cache=True, inline="always")
def qt_nearest(qx, qy, poses, quad, order, dists):
    """Index of the active node nearest to (qx, qy), lowest index on ties; -1 if none.

    Returns exactly what a linear scan's argmin over the active nodes returns. ``quad.stack``
    (4 * depth + 8, 3) int, ``quad.stack_d`` (4 * depth + 8,), ``order`` (4,) int and ``dists``
    (4,) are scratch space.
    """
    qt = quad.params
    counts = quad.counts
    head = quad.head
    nxt = quad.next
    stack = quad.stack
    stack_d = quad.stack_d
    if counts[0] == 0:
        return -1
    depth = int(qt[4])
    side = 1 << depth
    best = np.inf
    best_i = -1
    # First the leaves around the query, ring by ring: in a dense tree the answer is there, and
    # it is proven once no node outside the rings can be as near (strictly, so that ties still go
    # to the lowest index). Otherwise the search below starts with this bound.
    lx, ly = _leaf_of(qx, qy, qt)
    w = qt[5 + depth]
    h = qt[5 + QT_LEVELS + depth]
    for r in range(3):
        for jy in range(max(ly - r, 0), min(ly + r, side - 1) + 1):
            if jy == ly - r or jy == ly + r:  # the ring's top and bottom rows, whole
                for jx in range(max(lx - r, 0), min(lx + r, side - 1) + 1):
                    best, best_i = _scan_leaf(head[jy * side + jx], qx, qy, poses, nxt, best, best_i)
            else:  # the rows between: the ring's two ends
                if lx - r >= 0:
                    best, best_i = _scan_leaf(head[jy * side + lx - r], qx, qy, poses, nxt, best, best_i)
                if lx + r <= side - 1:
                    best, best_i = _scan_leaf(head[jy * side + lx + r], qx, qy, poses, nxt, best, best_i)
        if best_i >= 0:
            gap = np.inf  # distance from the query to the rings' outer edge, sides at the map's edge excepted
            if lx - r > 0:
                gap = min(gap, qx - (qt[0] + w * (lx - r)))
            if lx + r < side - 1:
                gap = min(gap, qt[0] + w * (lx + r + 1) - qx)
            if ly - r > 0:
                gap = min(gap, qy - (qt[1] + h * (ly - r)))
            if ly + r < side - 1:
                gap = min(gap, qt[1] + h * (ly + r + 1) - qy)
            if best + 1e-12 < gap * gap:
                return best_i
    # Stack rows: level, ix, iy, with the cell's distance in stack_d. A cell is searched while
    # it may hold a node at no more than the best distance so far; 1e-12 of slack keeps cells
    # whose computed bounds round a hair past a node.
    stack[0, 0] = 0
    stack[0, 1] = 0
    stack[0, 2] = 0
    stack_d[0] = 0.0
    top = 1
    while top > 0:
        top -= 1
        if stack_d[top] > best + 1e-12:
            continue
        level = stack[top, 0]
        ix = stack[top, 1]
        iy = stack[top, 2]
        if level == depth:
            best, best_i = _scan_leaf(head[iy * side + ix], qx, qy, poses, nxt, best, best_i)
            continue
        child = level + 1
        base = _level_offset(child)
        n = 0
        for k in range(4):
            cx = 2 * ix + (k & 1)
            cy = 2 * iy + (k >> 1)
            if counts[base + cy * (1 << child) + cx] > 0:
                d = _cell_dist2(qx, qy, child, cx, cy, qt)
                if d <= best + 1e-12:
                    order[n] = k
                    dists[n] = d
                    n += 1
        # Push the farthest first so that the nearest child is searched first.
        _sort_far_first(order, dists, n)
        for a in range(n):
            k = order[a]
            stack[top, 0] = child
            stack[top, 1] = 2 * ix + (k & 1)
            stack[top, 2] = 2 * iy + (k >> 1)
            stack_d[top] = dists[a]
            top += 1
    return best_i


# --- duplicate poses: open addressing over quantised poses -----------------------------------------


@njit(cache=True, inline="always")
def _pose_keys(x, y, yaw):
    kx = int(math.floor(x / _POSE_QUANTUM + 0.5))
    ky = int(math.floor(y / _POSE_QUANTUM + 0.5))
    kt = int(math.floor(yaw / _POSE_QUANTUM + 0.5))
    if kt == _HALF_TURN_Q:  # -pi and pi are one heading
        kt = -_HALF_TURN_Q
    return kx, ky, kt


@njit(cache=True, inline="always")
def _slot(kx, ky, kt, mask):
    return ((kx * 73856093) ^ (ky * 19349663) ^ (kt * 83492791)) & mask


@njit(cache=True, inline="always")
def hash_find_or_add(x, y, yaw, node, table, poses):
    """If a node with the same quantised pose is in ``table`` return it; else add ``node``, return -1."""
    mask = table.shape[0] - 1
    kx, ky, kt = _pose_keys(x, y, yaw)
    i = _slot(kx, ky, kt, mask)
    while table[i] >= 0:
        other = table[i]
        ox, oy, ot = _pose_keys(poses[other, 0], poses[other, 1], poses[other, 2])
        if ox == kx and oy == ky and ot == kt:
            return other
        i = (i + 1) & mask
    table[i] = node
    return -1


@njit(cache=True)
def hash_rebuild(table, poses, n):
    table[:] = -1
    for node in range(n):
        hash_find_or_add(poses[node, 0], poses[node, 1], poses[node, 2], node, table, poses)


@njit(cache=True, inline="always")
def in_goal(x, y, th, goal):
    """Is (x, y, th) in the goal region ``[x, y, tolerance, has_yaw, yaw, yaw_tolerance]``?"""
    dx = x - goal[0]
    dy = y - goal[1]
    if dx * dx + dy * dy > goal[2] * goal[2]:
        return False
    return goal[3] <= 0.0 or abs(wrap(th - goal[4])) <= goal[5]


# --- the RRT loop ----------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def pick_root(n_roots, quad, rng):
    """One of the roots 0 .. n_roots - 1 still in the quadtree, uniformly (one random draw)."""
    leaf = quad.leaf
    active = 0
    for k in range(n_roots):
        if leaf[k] >= 0:
            active += 1
    pick = min(int(rng_uniform(rng) * active), active - 1)
    for k in range(n_roots):
        if leaf[k] >= 0:
            if pick == 0:
                return k
            pick -= 1
    return -1


@njit(cache=True)
def rrt_iterate(max_iteration, settings, prims, body, tree, quad, rng, counters):
    """Run Motion-Primitives-RRT iterations until ``counters[C_ITER] == max_iteration`` or a stop.

    ``settings`` is an :class:`~mprrt._core.structs.RRTSettings`, ``prims`` a
    :class:`~mprrt._core.structs.PrimitiveTable`, ``body`` a ``Body``, ``tree`` an
    ``RRTTree`` and ``quad`` the nearest-node ``Quadtree``. A node's ``free`` and ``used`` flags
    are by row within its heading bin. All state lives in the arrays, so a
    run can be continued by calling again with a larger ``max_iteration``; arrays must have room
    for ``max_iteration - counters[C_ITER]`` more nodes.
    """
    goal = settings.goal
    goal_bias = settings.goal_bias
    heading_weight = settings.heading_weight
    no_repeat = settings.no_repeat
    retire = settings.retire
    prune = settings.prune
    keep_going = settings.keep_going
    ends = prims.ends
    grid = body.outer
    cf = grid.cf
    poses = tree.poses
    parents = tree.parents
    node_prims = tree.prims
    node_costs = tree.costs
    used = tree.used
    free = tree.free
    checked = tree.checked
    table = tree.table
    n_prims = ends.shape[0]
    cand = np.empty(n_prims, dtype=np.int64)
    cand_d = np.empty(n_prims)
    cand_x = np.empty(n_prims)
    cand_y = np.empty(n_prims)
    cand_t = np.empty(n_prims)
    order = np.empty(4, dtype=np.int64)
    dists = np.empty(4)
    gx = goal[0]
    gy = goal[1]
    has_yaw = goal[3] > 0.0
    use_heading = has_yaw and heading_weight > 0.0
    while counters[C_ITER] < max_iteration:
        if counters[C_BEST] >= 0 and not keep_going:
            break
        counters[C_ITER] += 1
        # q_rand <- RandomPoint(C); with probability goal_bias the goal itself.
        to_goal = False
        if goal_bias > 0.0:
            to_goal = rng_uniform(rng) < goal_bias
        if to_goal:
            qx = gx
            qy = gy
        else:
            qx = cf[0] + (cf[1] - cf[0]) * rng_uniform(rng)
            qy = cf[2] + (cf[3] - cf[2]) * rng_uniform(rng)
        # q_near <- NearestNode(q_rand, G), over the nodes that can still grow.
        near = qt_nearest(qx, qy, poses, quad, order, dists)
        if near < 0:
            counters[C_EXHAUSTED] = 1
            break
        if near < settings.n_roots and settings.n_roots > 1:
            # The roots of a free start heading tie in (x, y), and the lowest index would win
            # every time: draw one of those still growing instead, so that every heading grows.
            near = pick_root(settings.n_roots, quad, rng)
        x = poses[near, 0]
        y = poses[near, 1]
        th = poses[near, 2]
        lo, hi = bin_rows(th, prims)  # the primitives of the node's heading bin
        # feasible_prim <- CollisionCheck(q_near, prim, obs), once per node.
        if not checked[near]:
            if surely_clear_within(x, y, prims.reach, grid):
                free[near, :] = True  # far from everything: no sample can collide
            else:
                for j in range(hi - lo):
                    free[near, j] = primitive_free(x, y, th, lo + j, prims, body)
            checked[near] = True
            counters[C_CHECKS] += hi - lo
        # poses <- Transform(q_near, feasible_prim), with their distances to q_rand.
        c = math.cos(th)
        s = math.sin(th)
        parent_prim = node_prims[near]
        n_cand = 0
        for j in range(hi - lo):
            p = lo + j
            if free[near, j] and not (no_repeat and used[near, j]):
                ex = x + c * ends[p, 0] - s * ends[p, 1]
                ey = y + s * ends[p, 0] + c * ends[p, 1]
                et = wrap(th + ends[p, 2])
                d = math.sqrt((ex - qx) * (ex - qx) + (ey - qy) * (ey - qy))
                if to_goal and use_heading:
                    d += heading_weight * abs(wrap(et - goal[4]))
                cand[n_cand] = j
                cand_d[n_cand] = d
                cand_x[n_cand] = ex
                cand_y[n_cand] = ey
                cand_t[n_cand] = et
                n_cand += 1
        if n_cand == 0:
            if retire:
                qt_remove(near, quad)
            continue
        # q_new <- ClosestPose(poses, q_rand); a pose already in the tree yields to the next.
        new = -1
        for _ in range(n_cand):
            j = -1
            for k in range(n_cand):
                if cand[k] >= 0 and (j < 0 or cand_d[k] < cand_d[j]):
                    j = k
            jp = cand[j]
            p = lo + jp
            cand[j] = -1
            repeat = used[near, jp]  # this expansion was made before: the same pose, bit for bit
            used[near, jp] = True
            # Extend(G, q_near, q_new): the pose goes into the next free row first, where the
            # duplicate table reads it; a duplicate leaves the row free for the next candidate.
            n = counters[C_NODES]
            poses[n, 0] = cand_x[j]
            poses[n, 1] = cand_y[j]
            poses[n, 2] = cand_t[j]
            if prune and hash_find_or_add(cand_x[j], cand_y[j], cand_t[j], n, table, poses) >= 0:
                continue
            parents[n] = near
            node_prims[n] = p
            node_costs[n] = node_costs[near] + step_cost(parent_prim, p, prims)
            counters[C_NODES] = n + 1
            # A repeat can never be the nearest node while its twin (lower index, same distance)
            # is searchable, and without retiring the twin always is: leave it out of the search.
            if not (repeat and not retire):
                qt_insert(n, cand_x[j], cand_y[j], quad)
            new = n
            break
        if retire and no_repeat:
            spent = True
            for jp in range(hi - lo):
                if free[near, jp] and not used[near, jp]:
                    spent = False
                    break
            if spent:
                qt_remove(near, quad)
        if new >= 0 and in_goal(poses[new, 0], poses[new, 1], poses[new, 2], goal):
            best = counters[C_BEST]
            if best < 0 or node_costs[new] < node_costs[best]:
                counters[C_BEST] = new


# --- shared by the optimising planners -------------------------------------------------------------


@njit(cache=True, inline="always")
def se2_distance(ax, ay, at, bx, by, bt, heading_weight):
    """Planar distance plus ``heading_weight`` metres per radian of heading difference."""
    dx = ax - bx
    dy = ay - by
    return math.sqrt(dx * dx + dy * dy) + heading_weight * abs(wrap(at - bt))


@njit(cache=True, inline="always")
def ctg_cell(x, y, hmeta):
    """The cost-to-go grid's cell (ix, iy) holding (x, y), clamped to the grid."""
    ix = min(max(int((x - hmeta[0]) / hmeta[2]), 0), int(hmeta[3]) - 1)
    iy = min(max(int((y - hmeta[1]) / hmeta[2]), 0), int(hmeta[4]) - 1)
    return ix, iy


@njit(cache=True, inline="always")
def ctg_bound(d, hmeta):
    """The bound of a cell whose least corner distance is ``d`` (inf: unreachable)."""
    if d == np.inf:
        return np.inf
    return hmeta[7] * max(0.0, d / hmeta[5] - hmeta[6])


@njit(cache=True, inline="always")
def heuristic_at(x, y, cost_to_go):
    """The cost-to-go lower bound of the cell holding (x, y) (clamped to the grid), running the
    Dijkstra from the goal further when the cell has no value yet (:func:`ctg_advance`)."""
    hmeta = cost_to_go.meta
    ix, iy = ctg_cell(x, y, hmeta)
    d = cost_to_go.cval[iy, ix]
    if d < 0.0:
        d = ctg_advance(cost_to_go, ix, iy)
    return ctg_bound(d, hmeta)


@njit(cache=True, inline="always")
def sample_state(goal, goal_bias, grid, rng):
    """A uniform state over the bounds, or with probability ``goal_bias`` one at the goal."""
    if goal_bias > 0.0 and rng_uniform(rng) < goal_bias:
        th = goal[4]
        if goal[3] <= 0.0:
            th = _TWO_PI * rng_uniform(rng) - math.pi
        return goal[0], goal[1], th
    cf = grid.cf
    x = cf[0] + (cf[1] - cf[0]) * rng_uniform(rng)
    y = cf[2] + (cf[3] - cf[2]) * rng_uniform(rng)
    return x, y, _TWO_PI * rng_uniform(rng) - math.pi


@njit(cache=True, inline="always")
def pick_untried(node, tried, n_prims, rng):
    """A uniformly chosen row (of the first ``n_prims``, the node's bin) not yet tried from
    ``node``, marked tried; -1 if none is left."""
    left = 0
    for p in range(n_prims):
        if not tried[node, p]:
            left += 1
    if left == 0:
        return -1
    k = int(rng_uniform(rng) * left)
    for p in range(n_prims):
        if not tried[node, p]:
            if k == 0:
                tried[node, p] = True
                return p
            k -= 1
    return -1


@njit(cache=True)
def qt_best_within(qx, qy, qth, radius, heading_weight, poses, node_costs, quad):
    """The searchable node of least cost within ``radius`` (SE(2) metric) of the query; -1 if none.

    Scans the leaves that overlap the square of side ``2 * radius`` around the query: the
    planar distance never exceeds the metric, so no node within the radius lies outside it.
    Ties go to the lowest index.
    """
    qt = quad.params
    head = quad.head
    nxt = quad.next
    side = 1 << int(qt[4])
    ix0, iy0 = _leaf_of(qx - radius, qy - radius, qt)
    ix1, iy1 = _leaf_of(qx + radius, qy + radius, qt)
    best = -1
    best_c = np.inf
    for iy in range(iy0, iy1 + 1):
        for ix in range(ix0, ix1 + 1):
            node = head[iy * side + ix]
            while node >= 0:
                c = node_costs[node]
                if c < best_c or (c == best_c and node < best):
                    d = se2_distance(
                        poses[node, 0], poses[node, 1], poses[node, 2], qx, qy, qth, heading_weight
                    )
                    if d <= radius:
                        best = node
                        best_c = c
                node = nxt[node]
    return best


@njit(cache=True)
def qt_nearest_se2(qx, qy, qth, heading_weight, poses, quad, order, dists):
    """The searchable node nearest to the query in the metric ``|dxy| + heading_weight |dθ|``;
    -1 if none; lowest index on ties.

    A depth-first search, nearest cell first, pruning cells whose planar distance (a lower
    bound of the metric) exceeds the best so far.
    """
    qt = quad.params
    counts = quad.counts
    head = quad.head
    nxt = quad.next
    stack = quad.stack
    stack_d = quad.stack_d
    if counts[0] == 0:
        return -1
    depth = int(qt[4])
    side = 1 << depth
    best = np.inf
    best_i = -1
    stack[0, 0] = 0
    stack[0, 1] = 0
    stack[0, 2] = 0
    stack_d[0] = 0.0
    top = 1
    while top > 0:
        top -= 1
        if stack_d[top] > best + 1e-12:
            continue
        level = stack[top, 0]
        ix = stack[top, 1]
        iy = stack[top, 2]
        if level == depth:
            node = head[iy * side + ix]
            while node >= 0:
                d = se2_distance(poses[node, 0], poses[node, 1], poses[node, 2], qx, qy, qth, heading_weight)
                if d < best or (d == best and node < best_i):
                    best = d
                    best_i = node
                node = nxt[node]
            continue
        child = level + 1
        base = _level_offset(child)
        n = 0
        for k in range(4):
            cx = 2 * ix + (k & 1)
            cy = 2 * iy + (k >> 1)
            if counts[base + cy * (1 << child) + cx] > 0:
                d = math.sqrt(_cell_dist2(qx, qy, child, cx, cy, qt))
                if d <= best + 1e-12:
                    order[n] = k
                    dists[n] = d
                    n += 1
        _sort_far_first(order, dists, n)  # farthest pushed first: the nearest child is searched first
        for a in range(n):
            k = order[a]
            stack[top, 0] = child
            stack[top, 1] = 2 * ix + (k & 1)
            stack[top, 2] = 2 * iy + (k >> 1)
            stack_d[top] = dists[a]
            top += 1
    return best_i


@njit(cache=True, inline="always")
def edge_free(near, p, x, y, th, free_node, prims, body):
    """Is primitive ``p`` from node ``near`` collision-free? ``free_node[near]`` caches that the
    node's cell is clear by more than the reach, so that no sample needs checking."""
    if free_node[near]:
        return True
    return primitive_free(x, y, th, p, prims, body)


# --- SST: Stable Sparse RRT (Li, Littlefield and Bekris, IJRR 2016) --------------------------------
#
# Witnesses live in a uniform grid of cell delta_s over (x, y): every witness within delta_s of a
# state (in the SE(2) metric, never less than the planar distance) is in the 3 x 3 cells around
# it. ``wmeta`` is [x0, y0, cell, nx, ny].


@njit(cache=True, inline="always")
def _witness_cell(x, y, wmeta):
    nx = int(wmeta[3])
    ix = min(max(int((x - wmeta[0]) / wmeta[2]), 0), nx - 1)
    iy = min(max(int((y - wmeta[1]) / wmeta[2]), 0), int(wmeta[4]) - 1)
    return ix, iy


@njit(cache=True)
def witness_nearest(x, y, th, heading_weight, witnesses):
    """The witness nearest to (x, y, th) among those within one grid cell; (-1, inf) if none."""
    wmeta = witnesses.meta
    whead = witnesses.head
    wnext = witnesses.next
    wpos = witnesses.pos
    nx = int(wmeta[3])
    ny = int(wmeta[4])
    ix, iy = _witness_cell(x, y, wmeta)
    best = -1
    best_d = np.inf
    for jy in range(max(iy - 1, 0), min(iy + 1, ny - 1) + 1):
        for jx in range(max(ix - 1, 0), min(ix + 1, nx - 1) + 1):
            w = whead[jy * nx + jx]
            while w >= 0:
                d = se2_distance(wpos[w, 0], wpos[w, 1], wpos[w, 2], x, y, th, heading_weight)
                if d < best_d:
                    best_d = d
                    best = w
                w = wnext[w]
    return best, best_d


@njit(cache=True)
def sst_iterate(max_iteration, settings, prims, body, cost_to_go, tree, quad, witnesses, rng, counters):
    """Run SST iterations until ``counters[C_ITER] == max_iteration``, the best path improves
    (``counters[C_IMPROVED]`` is set) or no node can grow.

    ``tree.alive`` is 0 for a free row, 1 for an active node, 2 for an inactive one (dominated
    in its witness region, kept while it has children). Rows freed by pruning are reused.
    The arrays must have room for ``max_iteration - counters[C_ITER]`` more nodes and witnesses.
    """
    goal = settings.goal
    goal_bias = settings.goal_bias
    heading_weight = settings.heading_weight
    delta_bn = settings.delta_bn
    delta_s = settings.delta_s
    ends = prims.ends
    grid = body.outer
    poses = tree.poses
    parents = tree.parents
    node_prims = tree.prims
    node_costs = tree.costs
    children = tree.children
    alive = tree.alive
    pinned = tree.pinned
    tried = tree.tried
    free_node = tree.free_node
    free_rows = tree.free_rows
    wmeta = witnesses.meta
    whead = witnesses.head
    wnext = witnesses.next
    wpos = witnesses.pos
    wrep = witnesses.rep
    order = np.empty(4, dtype=np.int64)
    dists = np.empty(4)
    counters[C_IMPROVED] = 0
    while counters[C_ITER] < max_iteration:
        counters[C_ITER] += 1
        best = counters[C_BEST]
        best_cost = np.inf if best < 0 else node_costs[best]
        # x_rand <- Sample(X); x_selected <- BestNear(V_active, x_rand, delta_BN).
        qx, qy, qth = sample_state(goal, goal_bias, grid, rng)
        sel = qt_best_within(qx, qy, qth, delta_bn, heading_weight, poses, node_costs, quad)
        if sel < 0:
            sel = qt_nearest_se2(qx, qy, qth, heading_weight, poses, quad, order, dists)
        if sel < 0:
            counters[C_EXHAUSTED] = 1
            break
        x = poses[sel, 0]
        y = poses[sel, 1]
        th = poses[sel, 2]
        # Branch and bound: a node that cannot beat the best path even in the best case, or whose
        # every primitive was tried, can add nothing; it stops being selectable.
        if node_costs[sel] + heuristic_at(x, y, cost_to_go) >= best_cost:
            qt_remove(sel, quad)
            continue
        # x_new <- MonteCarlo-Prop(x_selected): a random primitive not yet applied here (the
        # same primitive from the same node gives the same state, never locally better).
        lo, hi = bin_rows(th, prims)
        p = pick_untried(sel, tried, hi - lo, rng)
        if p < 0:
            qt_remove(sel, quad)
            continue
        p += lo
        counters[C_CHECKS] += 1
        if not edge_free(sel, p, x, y, th, free_node, prims, body):
            continue
        c = math.cos(th)
        s = math.sin(th)
        nx_ = x + c * ends[p, 0] - s * ends[p, 1]
        ny_ = y + s * ends[p, 0] + c * ends[p, 1]
        nt = wrap(th + ends[p, 2])
        new_cost = node_costs[sel] + step_cost(node_prims[sel], p, prims)
        if new_cost + heuristic_at(nx_, ny_, cost_to_go) >= best_cost:
            continue
        # IsNodeLocallyTheBest(x_new, S, delta_s): a witness farther than delta_s is created.
        w, wd = witness_nearest(nx_, ny_, nt, heading_weight, witnesses)
        if w < 0 or wd > delta_s:
            w = counters[C_WITNESSES]
            counters[C_WITNESSES] = w + 1
            wpos[w, 0] = nx_
            wpos[w, 1] = ny_
            wpos[w, 2] = nt
            wrep[w] = -1
            gx, gy = _witness_cell(nx_, ny_, wmeta)
            cell = gy * int(wmeta[3]) + gx
            wnext[w] = whead[cell]
            whead[cell] = w
        peer = wrep[w]
        if peer >= 0 and new_cost >= node_costs[peer]:
            continue
        # V_active <- V_active + x_new, E <- E + (x_selected -> x_new), in a free row if any.
        if counters[C_FREE_TOP] > 0:
            counters[C_FREE_TOP] -= 1
            n = free_rows[counters[C_FREE_TOP]]
        else:
            n = counters[C_NODES]
            counters[C_NODES] = n + 1
        poses[n, 0] = nx_
        poses[n, 1] = ny_
        poses[n, 2] = nt
        parents[n] = sel
        node_prims[n] = p
        node_costs[n] = new_cost
        children[n] = 0
        children[sel] += 1
        alive[n] = 1
        pinned[n] = False
        tried[n, :] = False
        free_node[n] = surely_clear_within(nx_, ny_, prims.reach, grid)
        qt_insert(n, nx_, ny_, quad)
        if in_goal(nx_, ny_, nt, goal) and new_cost < best_cost:
            if best >= 0:
                pinned[best] = False
            pinned[n] = True  # the best path's end is never pruned away
            counters[C_BEST] = n
            counters[C_IMPROVED] = 1
        # PruneDominatedNodes: the witness's old representative turns inactive, and inactive
        # leaves are removed up the branch.
        wrep[w] = n
        while peer >= 0 and alive[peer] != 0:
            if alive[peer] == 1:
                alive[peer] = 2
                qt_remove(peer, quad)
            if children[peer] > 0 or pinned[peer] or alive[peer] != 2:
                break
            parent = parents[peer]
            alive[peer] = 0
            free_rows[counters[C_FREE_TOP]] = peer
            counters[C_FREE_TOP] += 1
            children[parent] -= 1
            peer = parent
            if alive[peer] != 2:
                break
        if counters[C_IMPROVED]:
            break


@njit(cache=True)
def sst_refine(n_rows, n_witnesses, witnesses, tree, quad):
    """Start a finer epoch of SST: relink the witnesses into a grid of the new cell size
    ``witnesses.meta[2]``, make every primitive of every live node untried again, and make
    every active node selectable again."""
    wmeta = witnesses.meta
    whead = witnesses.head
    wnext = witnesses.next
    wpos = witnesses.pos
    alive = tree.alive
    tried = tree.tried
    poses = tree.poses
    whead[:] = -1
    nx = int(wmeta[3])
    for w in range(n_witnesses):
        ix, iy = _witness_cell(wpos[w, 0], wpos[w, 1], wmeta)
        wnext[w] = whead[iy * nx + ix]
        whead[iy * nx + ix] = w
    for n in range(n_rows):
        if alive[n] != 0:
            tried[n, :] = False
        if alive[n] == 1 and quad.leaf[n] < 0:
            qt_insert(n, poses[n, 0], poses[n, 1], quad)


# --- AO-RRT: RRT in state-cost space (Hauser and Zhou, IEEE T-RO 2016) --------------------------
#
# Once a path is known, nodes live in an implicit octree over (x, y, cost) with per-cell counts,
# the quadtree's twin one dimension up, so that the nearest node in the state-cost metric is
# found without scanning nodes whose cost is far from the sample's. ``ot`` is
# [x0, y0, c0, width, height, cost_extent, depth, then 2^-level for each level].
OT_SIZE = 7 + QT_LEVELS


@njit(cache=True, inline="always")
def _ot_level_offset(level):
    return ((1 << (3 * level)) - 1) // 7  # 1 + 8 + ... + 8^(level-1)


@njit(cache=True, inline="always")
def _ot_leaf_of(x, y, c, ot):
    side = 1 << int(ot[6])
    ix = min(max(int((x - ot[0]) / ot[3] * side), 0), side - 1)
    iy = min(max(int((y - ot[1]) / ot[4] * side), 0), side - 1)
    ic = min(max(int((c - ot[2]) / ot[5] * side), 0), side - 1)
    return ix, iy, ic


@njit(cache=True, inline="always")
def ot_insert(node, x, y, c, octree):
    ot = octree.params
    counts = octree.counts
    head = octree.head
    nxt = octree.next
    prv = octree.prev
    leaf_of = octree.leaf
    depth = int(ot[6])
    ix, iy, ic = _ot_leaf_of(x, y, c, ot)
    for level in range(depth + 1):
        sh = depth - level
        side = 1 << level
        counts[_ot_level_offset(level) + ((ic >> sh) * side + (iy >> sh)) * side + (ix >> sh)] += 1
    side = 1 << depth
    leaf = (ic * side + iy) * side + ix
    leaf_of[node] = leaf
    prv[node] = -1
    nxt[node] = head[leaf]
    if head[leaf] >= 0:
        prv[head[leaf]] = node
    head[leaf] = node


@njit(cache=True, inline="always")
def ot_remove(node, octree):
    counts = octree.counts
    head = octree.head
    nxt = octree.next
    prv = octree.prev
    leaf_of = octree.leaf
    leaf = leaf_of[node]
    if leaf < 0:
        return
    depth = int(octree.params[6])
    side = 1 << depth
    ix = leaf % side
    iy = (leaf // side) % side
    ic = leaf // (side * side)
    for level in range(depth + 1):
        sh = depth - level
        s = 1 << level
        counts[_ot_level_offset(level) + ((ic >> sh) * s + (iy >> sh)) * s + (ix >> sh)] -= 1
    if prv[node] >= 0:
        nxt[prv[node]] = nxt[node]
    else:
        head[leaf] = nxt[node]
    if nxt[node] >= 0:
        prv[nxt[node]] = prv[node]
    leaf_of[node] = -1


@njit(cache=True, inline="always")
def _ot_cell_bound(qx, qy, qc, cost_weight, level, ix, iy, ic, ot):
    """A lower bound of the state-cost metric from the query to any node in a cell."""
    f = ot[7 + level]
    w = ot[3] * f
    h = ot[4] * f
    d = ot[5] * f
    x0 = ot[0] + w * ix
    y0 = ot[1] + h * iy
    c0 = ot[2] + d * ic
    dx = max(x0 - qx, 0.0, qx - (x0 + w))
    dy = max(y0 - qy, 0.0, qy - (y0 + h))
    dc = max(c0 - qc, 0.0, qc - (c0 + d))
    if ic == (1 << level) - 1:
        dc = max(c0 - qc, 0.0)  # the top layer also holds the costs clamped into it
    return math.sqrt(dx * dx + dy * dy) + cost_weight * dc


@njit(cache=True)
def ot_nearest(qx, qy, qth, qc, heading_weight, cost_weight, poses, node_costs, octree, order, dists):
    """The octree node nearest to the query in ``|dxy| + heading_weight |dθ| + cost_weight |dc|``;
    -1 if none; lowest index on ties. ``octree.stack`` (8 * depth + 8, 4) int, ``order`` and
    ``dists`` (8,) are scratch space."""
    ot = octree.params
    counts = octree.counts
    head = octree.head
    nxt = octree.next
    stack = octree.stack
    stack_d = octree.stack_d
    if counts[0] == 0:
        return -1
    depth = int(ot[6])
    side = 1 << depth
    best = np.inf
    best_i = -1
    stack[0, 0] = 0
    stack[0, 1] = 0
    stack[0, 2] = 0
    stack[0, 3] = 0
    stack_d[0] = 0.0
    top = 1
    while top > 0:
        top -= 1
        if stack_d[top] > best + 1e-12:
            continue
        level = stack[top, 0]
        ix = stack[top, 1]
        iy = stack[top, 2]
        ic = stack[top, 3]
        if level == depth:
            node = head[(ic * side + iy) * side + ix]
            while node >= 0:
                d = se2_distance(poses[node, 0], poses[node, 1], poses[node, 2], qx, qy, qth, heading_weight)
                d += cost_weight * abs(node_costs[node] - qc)
                if d < best or (d == best and node < best_i):
                    best = d
                    best_i = node
                node = nxt[node]
            continue
        child = level + 1
        base = _ot_level_offset(child)
        cs = 1 << child
        n = 0
        for k in range(8):
            cx = 2 * ix + (k & 1)
            cy = 2 * iy + ((k >> 1) & 1)
            cc = 2 * ic + (k >> 2)
            if counts[base + (cc * cs + cy) * cs + cx] > 0:
                d = _ot_cell_bound(qx, qy, qc, cost_weight, child, cx, cy, cc, ot)
                if d <= best + 1e-12:
                    order[n] = k
                    dists[n] = d
                    n += 1
        _sort_far_first(order, dists, n)  # farthest pushed first: the nearest child is searched first
        for a in range(n):
            k = order[a]
            stack[top, 0] = child
            stack[top, 1] = 2 * ix + (k & 1)
            stack[top, 2] = 2 * iy + ((k >> 1) & 1)
            stack[top, 3] = 2 * ic + (k >> 2)
            stack_d[top] = dists[a]
            top += 1
    return best_i


@njit(cache=True)
def ot_rebuild(n_nodes, best_cost, poses, node_costs, cost_to_go, octree):
    """Put every node that may still lead to a path cheaper than ``best_cost`` into the octree
    (whose cost axis spans [0, best_cost]); the rest are pruned for good."""
    octree.counts[:] = 0
    octree.head[:] = -1
    for n in range(n_nodes):
        octree.leaf[n] = -1
        if node_costs[n] + heuristic_at(poses[n, 0], poses[n, 1], cost_to_go) < best_cost:
            ot_insert(n, poses[n, 0], poses[n, 1], node_costs[n], octree)


@njit(cache=True)
def aorrt_iterate(max_iteration, settings, prims, body, cost_to_go, tree, quad, octree, rng, counters):
    """Run AO-RRT iterations until ``counters[C_ITER] == max_iteration``, the best path improves
    or no node can grow. Nodes are in the (x, y) quadtree until a path is known, then in the
    octree (rebuilt by :func:`ot_rebuild` at each improvement); both share the per-node links
    (``next``, ``prev``, ``leaf``), which link whichever is in use. The arrays must have room
    for the remaining iterations' nodes."""
    goal = settings.goal
    goal_bias = settings.goal_bias
    heading_weight = settings.heading_weight
    cost_weight = settings.cost_weight
    ends = prims.ends
    grid = body.outer
    poses = tree.poses
    parents = tree.parents
    node_prims = tree.prims
    node_costs = tree.costs
    tried = tree.tried
    free_node = tree.free_node
    order = np.empty(8, dtype=np.int64)
    dists = np.empty(8)
    counters[C_IMPROVED] = 0
    while counters[C_ITER] < max_iteration:
        counters[C_ITER] += 1
        best = counters[C_BEST]
        solved = best >= 0
        best_cost = node_costs[best] if solved else np.inf
        # (x_rand, c_rand): a state, and a cost below the best so far (none before a solution).
        qx, qy, qth = sample_state(goal, goal_bias, grid, rng)
        if solved:
            qc = best_cost * rng_uniform(rng)
            near = ot_nearest(
                qx, qy, qth, qc, heading_weight, cost_weight, poses, node_costs, octree, order, dists
            )
        else:
            near = qt_nearest_se2(qx, qy, qth, heading_weight, poses, quad, order, dists)
        if near < 0:
            counters[C_EXHAUSTED] = 1
            break
        x = poses[near, 0]
        y = poses[near, 1]
        th = poses[near, 2]
        # Nodes that cannot lead to a better path, or have tried every primitive, are dropped.
        p = -1
        lo, hi = bin_rows(th, prims)
        if node_costs[near] + heuristic_at(x, y, cost_to_go) < best_cost:
            p = pick_untried(near, tried, hi - lo, rng)  # Extend with a random control, each once
        if p < 0:
            if solved:
                ot_remove(near, octree)
            else:
                qt_remove(near, quad)
            continue
        p += lo
        counters[C_CHECKS] += 1
        if not edge_free(near, p, x, y, th, free_node, prims, body):
            continue
        c = math.cos(th)
        s = math.sin(th)
        nx_ = x + c * ends[p, 0] - s * ends[p, 1]
        ny_ = y + s * ends[p, 0] + c * ends[p, 1]
        nt = wrap(th + ends[p, 2])
        new_cost = node_costs[near] + step_cost(node_prims[near], p, prims)
        if new_cost + heuristic_at(nx_, ny_, cost_to_go) >= best_cost:
            continue
        n = counters[C_NODES]
        counters[C_NODES] = n + 1
        poses[n, 0] = nx_
        poses[n, 1] = ny_
        poses[n, 2] = nt
        parents[n] = near
        node_prims[n] = p
        node_costs[n] = new_cost
        free_node[n] = surely_clear_within(nx_, ny_, prims.reach, grid)
        if solved:
            ot_insert(n, nx_, ny_, new_cost, octree)
        else:
            qt_insert(n, nx_, ny_, quad)
        if in_goal(nx_, ny_, nt, goal):
            counters[C_BEST] = n
            counters[C_IMPROVED] = 1
            break


# --- binary heap on (key, tie, value): least key first, then least tie, then least value -----------


@njit(cache=True, inline="always")
def _hless(hk, ht, hv, a, b):
    if hk[a] != hk[b]:
        return hk[a] < hk[b]
    if ht[a] != ht[b]:
        return ht[a] < ht[b]
    return hv[a] < hv[b]


@njit(cache=True, inline="always")
def _hswap(hk, ht, hv, a, b):
    k = hk[a]
    hk[a] = hk[b]
    hk[b] = k
    t = ht[a]
    ht[a] = ht[b]
    ht[b] = t
    v = hv[a]
    hv[a] = hv[b]
    hv[b] = v


@njit(cache=True, inline="always")
def heap_push_arrays(hk, ht, hv, size, key, tie, value):
    """:func:`heap_push` on the heap's arrays (a kernel's hot loop passes arrays, not the
    struct, whose every call would count references to its arrays)."""
    i = size
    hk[i] = key
    ht[i] = tie
    hv[i] = value
    while i > 0:
        up = (i - 1) >> 1
        if not _hless(hk, ht, hv, i, up):
            break
        _hswap(hk, ht, hv, i, up)
        i = up
    return size + 1


@njit(cache=True, inline="always")
def heap_pop_arrays(hk, ht, hv, size):
    """:func:`heap_pop` on the heap's arrays."""
    key = hk[0]
    tie = ht[0]
    value = hv[0]
    size -= 1
    if size > 0:
        hk[0] = hk[size]
        ht[0] = ht[size]
        hv[0] = hv[size]
        i = 0
        while True:
            a = 2 * i + 1
            if a >= size:
                break
            b = a + 1
            if b < size and _hless(hk, ht, hv, b, a):
                a = b
            if not _hless(hk, ht, hv, a, i):
                break
            _hswap(hk, ht, hv, i, a)
            i = a
    return key, tie, value, size


@njit(cache=True)
def heap_push(heap, size, key, tie, value):
    """Push onto a heap of ``size`` entries; returns the new size."""
    return heap_push_arrays(heap.keys, heap.ties, heap.values, size, key, tie, value)


@njit(cache=True)
def heap_pop(heap, size):
    """Remove the least entry; returns (key, tie, value, new size). ``size`` must be > 0."""
    return heap_pop_arrays(heap.keys, heap.ties, heap.values, size)


# --- the obstacle-aware 2-D distance to the goal, computed as far as it is asked for ---------------
#
# A bucket queue (Dial's): bucket ``b`` holds the open corners whose distance is in [b h, (b+1) h),
# ``h`` the cell, the shortest move. A corner of the current bucket cannot be improved by
# another of it (that would add a move of at least ``h``), so the bucket's corners are settled
# in any order, and a move (at most sqrt(5) h) lands at most three buckets on: four in a ring.
# Each bucket is a doubly linked list through ``ctg.heap`` (next) and ``ctg.hpos`` (previous);
# ``cstate`` is 0 for a corner not yet seen, 1 once settled, 2 + slot while open.
# ``counters`` is [current bucket, open corners, settled corners, exhausted, head of slot 0..3].

_CTG_HEAD = 4


@njit(cache=True, inline="always")
def _ctg_unlink(nxt, prv, cnt, u, slot):
    a = nxt[u]
    p = prv[u]
    if p >= 0:
        nxt[p] = a
    else:
        cnt[_CTG_HEAD + slot] = a
    if a >= 0:
        prv[a] = p


@njit(cache=True, inline="always")
def _ctg_link(nxt, prv, cnt, cstate, u, slot):
    head = cnt[_CTG_HEAD + slot]
    nxt[u] = head
    prv[u] = -1
    if head >= 0:
        prv[head] = u
    cnt[_CTG_HEAD + slot] = u
    cstate[u] = 2 + slot


@njit(cache=True)
def _ctg_test_cell(ci, cj, meta, ctest, grid):
    """1 when cell (ci, cj)'s centre is clear in ``grid``, else 2, remembered in ``ctest`` (not
    inlined: it runs once a cell)."""
    t = 1 if point_clear(meta[0] + (ci + 0.5) * meta[2], meta[1] + (cj + 0.5) * meta[2], grid) else 2
    ctest[cj, ci] = t
    return t


@njit(cache=True)
def ctg_advance(ctg, ix, iy):
    """Settle grid corners in order of distance from the goal until cell (ix, iy) has a value;
    returns it (inf when the search is exhausted first: no corner of the cell is reachable).
    ``ix < 0`` runs the search to the end.

    A cell's value is the least distance of its four corners. It is known once a corner is
    settled and the bucket holding it is finished (every corner nearer than the bucket's end is
    then settled), so the search always stops between buckets, and what it returns does not
    depend on the order questions come in. Each settled corner relaxes its moves
    (``ctg.moves``) whose crossed cells pass. Resumable: its state lives in ``ctg``'s arrays.
    """
    meta = ctg.meta
    cval = ctg.cval
    ctest = ctg.ctest
    grid = ctg.grid
    dist = ctg.dist
    cstate = ctg.cstate
    nxt = ctg.heap
    prv = ctg.hpos
    cnt = ctg.counters
    moves = ctg.moves
    mcost = ctg.mcost
    n_moves = moves.shape[0]
    width = meta[2]
    ny, nx = cval.shape
    ncx = nx + 1
    b = cnt[0]
    n_open = cnt[1]
    settled = cnt[2]
    while True:
        slot = b & 3
        u = cnt[_CTG_HEAD + slot]
        if u < 0:  # the bucket is finished
            if ix >= 0 and cval[iy, ix] >= 0.0:
                break
            if n_open == 0:
                cnt[3] = 1
                break
            b += 1
            continue
        _ctg_unlink(nxt, prv, cnt, u, slot)
        cstate[u] = 1
        n_open -= 1
        settled += 1
        du = dist[u]
        i = u % ncx
        j = u // ncx
        for cj in range(max(j - 1, 0), min(j + 1, ny)):
            for ci in range(max(i - 1, 0), min(i + 1, nx)):
                if cval[cj, ci] < 0.0 or du < cval[cj, ci]:
                    cval[cj, ci] = du
        for k in range(n_moves):
            vi = i + moves[k, 0]
            vj = j + moves[k, 1]
            if vi < 0 or vj < 0 or vi > nx or vj > ny:
                continue
            v = vj * ncx + vi
            state = cstate[v]
            if state == 1:
                continue
            nd = du + mcost[k]
            if not nd < dist[v]:
                continue
            # The crossed cells must pass; a cell outside the grid passes (a lower bound may only
            # be too permissive), and a cell not yet asked is asked once. Written out here, not
            # in a helper taking ``grid``: passing the struct on costs reference counting.
            blocked = False
            for c in range(2):
                ci = i + moves[k, 2 + 2 * c]
                cj = j + moves[k, 3 + 2 * c]
                if ci < 0 or cj < 0 or ci >= nx or cj >= ny:
                    continue
                t = ctest[cj, ci]
                if t == 0:
                    t = _ctg_test_cell(ci, cj, meta, ctest, grid)
                if t != 1:
                    blocked = True
                    break
            if blocked:
                continue
            dist[v] = nd
            if state >= 2:
                _ctg_unlink(nxt, prv, cnt, v, state - 2)
            else:
                n_open += 1
            # At least one bucket on (rounding can never put it back in this one), at most three.
            nb = min(max(b + 1, int(nd / width)), b + 3)
            _ctg_link(nxt, prv, cnt, cstate, v, nb & 3)
    cnt[0] = b
    cnt[1] = n_open
    cnt[2] = settled
    if ix < 0:
        return np.inf
    d = cval[iy, ix]
    return d if d >= 0.0 else np.inf


@njit(cache=True)
def ctg_at_points(points, ctg):
    """:func:`heuristic_at` at each of ``points`` (M, 2)."""
    out = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        out[k] = heuristic_at(points[k, 0], points[k, 1], ctg)
    return out


# --- Hybrid A* over (x, y, heading) cells (Dolgov, Thrun, Montemerlo and Diebel, 2008) -------------
#
# ``lmeta`` is [x0, y0, cell, nx, ny, n_headings, yaw0]: cell (0, 0) is centred on (x0, y0) and
# heading bin 0 on yaw0, so that the start is a cell centre and lattice-aligned sets stay exact.


@njit(cache=True, inline="always")
def lattice_cell(x, y, th, direction, lmeta, lyaws):
    """Index of the (x, y, heading, direction) cell holding a state; -1 outside the grid.

    ``lmeta`` is ``[x0, y0, cell, nx, ny, bins, yaw0, directions]``. Headings are binned
    uniformly from ``yaw0``, or, when ``lyaws`` holds the bins' headings (a heading-dependent
    primitive set's, not evenly spaced), to the nearest of them. With two directions (a
    gear-change penalty makes the cost to go depend on how a state was reached), a state
    reached in reverse (``direction`` < 0) has a cell of its own; the roots share the forward
    ones, which they dominate (cost 0, and no gear change to pay).
    """
    ix = int(math.floor((x - lmeta[0]) / lmeta[2] + 0.5))
    iy = int(math.floor((y - lmeta[1]) / lmeta[2] + 0.5))
    nx = int(lmeta[3])
    ny = int(lmeta[4])
    if ix < 0 or iy < 0 or ix >= nx or iy >= ny:
        return -1
    nth = int(lmeta[5])
    if lyaws.shape[0] == nth:
        k = 0
        best = np.inf
        for b in range(nth):
            d = abs(wrap(th - lyaws[b]))
            if d < best:
                best = d
                k = b
    else:
        k = int(math.floor(wrap(th - lmeta[6]) / (_TWO_PI / nth) + 0.5)) % nth
    key = (iy * nx + ix) * nth + k
    if lmeta[7] > 1.0 and direction < 0:
        key += nx * ny * nth
    return key


@njit(cache=True, inline="always")
def _same_pose(x, y, th, poses, m):
    """True when node ``m`` holds the state (x, y, th), to within rounding (1e-9)."""
    return (
        abs(x - poses[m, 0]) <= 1e-9 and abs(y - poses[m, 1]) <= 1e-9 and abs(wrap(th - poses[m, 2])) <= 1e-9
    )


# The lattice's (x, y, heading) cells are keys of an open-addressing hash table (linear probing,
# a power-of-two size kept at most three quarters full), so that memory grows with the states the
# search reaches, not with the map's area times its headings.


# 2**64 / golden ratio, as a signed 64-bit integer (an unsigned one would make numba's product a
# float).
_FIB_HASH = -7046029254386353131


@njit(cache=True, inline="always")
def cell_slot(ckeys, key):
    """The slot of ``key`` in the table, or of the empty slot where it would go."""
    mask = ckeys.shape[0] - 1
    i = (key * _FIB_HASH) & mask  # Fibonacci hashing; int64 products wrap
    while ckeys[i] != -1 and ckeys[i] != key:
        i = (i + 1) & mask
    return i


@njit(cache=True)
def cell_insert(ckeys, cvals, key, node):
    """Map cell ``key`` to ``node``."""
    i = cell_slot(ckeys, key)
    ckeys[i] = key
    cvals[i] = node


@njit(cache=True)
def cells_rehash(ckeys, cvals, new_keys, new_vals):
    """Copy a table into a larger, empty one."""
    for i in range(ckeys.shape[0]):
        if ckeys[i] != -1:
            cell_insert(new_keys, new_vals, ckeys[i], cvals[i])


@njit(cache=True)
def lattice_expand(max_iteration, settings, prims, body, cost_to_go, nodes, heap, counters):
    """Expand Hybrid A* nodes until ``counters[C_ITER] == max_iteration``, or the round ends
    (``counters[C_EXHAUSTED]``): a node in the goal is expanded (``counters[C_BEST]``,
    ``C_IMPROVED``), the open list empties, or its least key is no less than the incumbent.

    Keys are ``g + epsilon * h`` (``settings.search``). A cell keeps one continuous state, the
    cheapest to arrive while it is open; a cheaper arrival at an expanded cell opens a new node
    there (the old one keeps its children), so with ``epsilon = 1`` an admissible heuristic
    finds the cheapest chain over the cell-pruned graph. With ``epsilon > 1`` (ARA*: Likhachev,
    Gordon and Thrun, 2003) a cell expanded in this round is not expanded again in it: its
    cheaper arrival waits for the next round (``nodes.incons``), so the round's path costs at
    most ``epsilon`` times the optimum. A successor whose cost plus bound reaches the incumbent
    cannot lead to a cheaper path and is dropped. The arrays must have room for the remaining
    expansions' nodes, heap entries and table slots (``n_primitives`` per expansion).
    """
    goal = settings.goal
    lmeta = settings.lmeta
    lyaws = settings.lyaws
    search = settings.search
    eps = search[0]
    incumbent = search[1]
    rnd = int(search[2])
    ends = prims.ends
    directions = prims.directions
    grid = body.outer
    poses = nodes.poses
    parents = nodes.parents
    node_prims = nodes.prims
    g = nodes.g
    closed = nodes.closed
    node_h = nodes.h
    incons = nodes.incons
    ckeys = nodes.ckeys
    cvals = nodes.cvals
    hk = heap.keys
    ht = heap.ties
    hv = heap.values
    hmeta = cost_to_go.meta
    hval = cost_to_go.cval
    size = counters[C_HEAP]
    counters[C_IMPROVED] = 0
    while counters[C_ITER] < max_iteration:
        if size == 0 or hk[0] >= incumbent:
            counters[C_EXHAUSTED] = 1
            break
        _, neg_g, node, size = heap_pop_arrays(hk, ht, hv, size)
        if closed[node] > 0 or -neg_g > g[node]:
            continue  # expanded already, or replaced in its cell by a cheaper state
        closed[node] = rnd
        counters[C_ITER] += 1
        x = poses[node, 0]
        y = poses[node, 1]
        th = poses[node, 2]
        if in_goal(x, y, th, goal):
            # Every other key is at least this node's (g, its bound being 0): the round is over.
            if g[node] < incumbent:
                search[1] = g[node]
                counters[C_BEST] = node
                counters[C_IMPROVED] = 1
            counters[C_EXHAUSTED] = 1
            break
        clear = surely_clear_within(x, y, prims.reach, grid)
        c = math.cos(th)
        s = math.sin(th)
        lo, hi = bin_rows(th, prims)
        for p in range(lo, hi):
            ex = x + c * ends[p, 0] - s * ends[p, 1]
            ey = y + s * ends[p, 0] + c * ends[p, 1]
            et = wrap(th + ends[p, 2])
            key = lattice_cell(ex, ey, et, directions[p], lmeta, lyaws)
            if key < 0:
                continue
            gn = g[node] + step_cost(node_prims[node], p, prims)
            slot = cell_slot(ckeys, key)
            m = cvals[slot] if ckeys[slot] == key else -1
            if m >= 0 and gn >= g[m] - 1e-9:
                if not _same_pose(ex, ey, et, poses, m):
                    counters[C_PRUNED] += 1  # a different state: a chain through it may be lost
                continue
            # The cost-to-go bound (heuristic_at, its struct passed on only when the cell has no
            # value yet: passing it on counts references to its arrays). A known bound prunes
            # before the collision check; an unknown one is asked only after it, since a motion
            # into a wall can end in a cell the search from the goal never reaches, and asking
            # there runs that search to its end.
            ix, iy = ctg_cell(ex, ey, hmeta)
            d = hval[iy, ix]
            if d >= 0.0 and not gn + ctg_bound(d, hmeta) < incumbent:
                continue
            counters[C_CHECKS] += 1
            if not clear and not primitive_free(x, y, th, p, prims, body):
                continue
            if d < 0.0:
                d = ctg_advance(cost_to_go, ix, iy)
            h = ctg_bound(d, hmeta)
            if not gn + h < incumbent:  # inf: nothing joins the cell to the goal
                continue
            if m >= 0 and closed[m] == 0 and not _same_pose(ex, ey, et, poses, m):
                counters[C_PRUNED] += 1  # the open state it replaces is dropped
            # ARA*: an arrival at a cell expanded in this round waits for the next.
            waits = eps > 1.0 and m >= 0 and (closed[m] == rnd or (closed[m] == 0 and incons[m]))
            if m < 0 or closed[m] > 0:
                m = counters[C_NODES]
                counters[C_NODES] = m + 1
                ckeys[slot] = key
                cvals[slot] = m
                closed[m] = 0
            poses[m, 0] = ex
            poses[m, 1] = ey
            poses[m, 2] = et
            parents[m] = node
            node_prims[m] = p
            g[m] = gn
            node_h[m] = h
            if waits:
                incons[m] = True
            else:
                # Ties on f go to the deeper node (larger g): it is nearer the goal.
                size = heap_push_arrays(hk, ht, hv, size, gn + eps * h, -gn, m)
    counters[C_HEAP] = size
