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

# Indices into the int64 ``counters`` array shared between Python and the kernel.
C_NODES, C_ITER, C_BEST, C_EXHAUSTED, C_CHECKS = 0, 1, 2, 3, 4
N_COUNTERS = 5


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
    dx = bx - ax
    dy = by - ay
    qx = px - ax
    qy = py - ay
    dd = dx * dx + dy * dy
    t = 0.0
    if dd > 0.0:
        t = (qx * dx + qy * dy) / dd
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    rx = qx - t * dx
    ry = qy - t * dy
    return math.sqrt(rx * rx + ry * ry)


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
    """Even-odd test of (px, py) against the closed boundary edges ``first:last`` at ``cf[base:]``."""
    inside = False
    for e in range(first, last):
        j = base + 4 * e
        ay = cf[j + 1]
        by = cf[j + 3]
        if (ay > py) != (by > py):
            ax = cf[j]
            bx = cf[j + 2]
            if px < ax + (py - ay) * (bx - ax) / (by - ay):
                inside = not inside
    return inside


@njit(cache=True, inline="always")
def point_clear(px, py, margin, cf, ci):
    """True when the clearance at (px, py) is at least ``margin`` (exact, like World.is_clear).

    A cell's state is 0 when it is clear everywhere (most of a map: one lookup), 1 when it is
    blocked everywhere, 2 when points in it need the exact test below.
    """
    nx = int(cf[7])
    ix = min(max(int((px - cf[4]) / cf[6]), 0), nx - 1)
    iy = min(max(int((py - cf[5]) / cf[6]), 0), int(cf[8]) - 1)
    cell = iy * nx + ix
    state = ci[ci[I_CELL_STATE] + cell]
    if state == 0:
        return True
    if state == 1:
        return False
    # Bitwise, not short-circuit: one branch instead of four hard-to-predict ones.
    if (px - cf[0] < margin) | (cf[1] - px < margin) | (py - cf[2] < margin) | (cf[3] - py < margin):
        return False
    n_edges = ci[I_NEDGES]
    offsets = F_EDGES + 4 * n_edges
    starts = ci[I_CELL_START]
    listed = ci[I_CELL_EDGES]
    for k in range(ci[starts + cell], ci[starts + cell + 1]):
        e = ci[listed + k]
        j = F_EDGES + 4 * e
        d = point_segment_distance(px, py, cf[j], cf[j + 1], cf[j + 2], cf[j + 3]) - cf[offsets + e]
        if d < margin:
            return False
    starts = ci[I_CELL_POLY_START]
    listed = ci[I_CELL_POLYS]
    poly_start = ci[I_POLY_START]
    for k in range(ci[starts + cell], ci[starts + cell + 1]):
        p = ci[listed + k]
        if point_in_polygon(px, py, cf, offsets + n_edges, ci[poly_start + p], ci[poly_start + p + 1]):
            return False
    return True


@njit(cache=True, inline="always")
def surely_clear_within(x, y, reach, margin, cf, ci):
    """True when every point within ``reach`` of (x, y) is clear by ``margin``, from the cell bound.

    Clearance is 1-Lipschitz: a point within ``reach`` of the node has at least the node's
    clearance minus ``reach``, and the node has at least its cell's lower bound.
    """
    nx = int(cf[7])
    ix = min(max(int((x - cf[4]) / cf[6]), 0), nx - 1)
    iy = min(max(int((y - cf[5]) / cf[6]), 0), int(cf[8]) - 1)
    return cf[ci[I_CELL_CLEARANCE] + iy * nx + ix] - reach >= margin


@njit(cache=True, inline="always")
def primitive_free(x, y, th, p, samples, counts, margin, cf, ci):
    """True when every sample of primitive ``p`` applied at (x, y, th) is clear by ``margin``."""
    c = math.cos(th)
    s = math.sin(th)
    # From the end backwards: the far end is where a motion usually meets a wall.
    for k in range(counts[p] - 1, -1, -1):
        lx = samples[p, k, 0]
        ly = samples[p, k, 1]
        if not point_clear(x + c * lx - s * ly, y + s * lx + c * ly, margin, cf, ci):
            return False
    return True


@njit(cache=True)
def clear_points(points, margin, cf, ci):
    """Vector form of :func:`point_clear`, for tests and the problem check."""
    out = np.zeros(points.shape[0], dtype=np.bool_)
    for i in range(points.shape[0]):
        out[i] = point_clear(points[i, 0], points[i, 1], margin, cf, ci)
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
def qt_insert(node, x, y, qt, counts, head, nxt, prv, leaf_of):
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
def qt_remove(node, qt, counts, head, nxt, prv, leaf_of):
    depth = int(qt[4])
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
def qt_nearest(qx, qy, poses, qt, counts, head, nxt, stack, stack_d, order, dists):
    """Index of the active node nearest to (qx, qy), lowest index on ties; -1 if none.

    Returns exactly what a linear scan's argmin over the active nodes returns. ``stack``
    (4 * depth + 8, 3) int, ``stack_d`` (4 * depth + 8,), ``order`` (4,) int and ``dists`` (4,)
    are scratch space.
    """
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
            k = order[a]
            stack[top, 0] = child
            stack[top, 1] = 2 * ix + (k & 1)
            stack[top, 2] = 2 * iy + (k >> 1)
            stack_d[top] = tmp_d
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


# --- the RRT loop ----------------------------------------------------------------------------------


@njit(cache=True)
def rrt_iterate(
    max_iteration, keep_going, goal, goal_bias, heading_weight, no_repeat, retire, prune,
    ends, samples, counts, costs, reach, margin, cf, ci,
    rng, counters, poses, parents, prims, node_costs, used, free, checked,
    qt, qt_counts, qt_head, qt_next, qt_prev, qt_leaf, qt_stack, qt_stack_d, table,
):
    """Run Motion-Primitives-RRT iterations until ``counters[C_ITER] == max_iteration`` or a stop.

    ``goal`` is ``[x, y, tolerance, has_yaw, yaw, yaw_tolerance]``. All state lives in the
    arrays, so a run can be continued by calling again with a larger ``max_iteration``; arrays
    must have room for ``max_iteration - counters[C_ITER]`` more nodes.
    """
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
    tol2 = goal[2] * goal[2]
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
        near = qt_nearest(qx, qy, poses, qt, qt_counts, qt_head, qt_next, qt_stack, qt_stack_d, order, dists)
        if near < 0:
            counters[C_EXHAUSTED] = 1
            break
        x = poses[near, 0]
        y = poses[near, 1]
        th = poses[near, 2]
        # feasible_prim <- CollisionCheck(q_near, prim, obs), once per node.
        if not checked[near]:
            if surely_clear_within(x, y, reach, margin, cf, ci):
                free[near, :] = True  # far from everything: no sample can collide
            else:
                for p in range(n_prims):
                    free[near, p] = primitive_free(x, y, th, p, samples, counts, margin, cf, ci)
            checked[near] = True
            counters[C_CHECKS] += n_prims
        # poses <- Transform(q_near, feasible_prim), with their distances to q_rand.
        c = math.cos(th)
        s = math.sin(th)
        n_cand = 0
        for p in range(n_prims):
            if free[near, p] and not (no_repeat and used[near, p]):
                ex = x + c * ends[p, 0] - s * ends[p, 1]
                ey = y + s * ends[p, 0] + c * ends[p, 1]
                et = wrap(th + ends[p, 2])
                d = math.sqrt((ex - qx) * (ex - qx) + (ey - qy) * (ey - qy))
                if to_goal and use_heading:
                    d += heading_weight * abs(wrap(et - goal[4]))
                cand[n_cand] = p
                cand_d[n_cand] = d
                cand_x[n_cand] = ex
                cand_y[n_cand] = ey
                cand_t[n_cand] = et
                n_cand += 1
        if n_cand == 0:
            if retire:
                qt_remove(near, qt, qt_counts, qt_head, qt_next, qt_prev, qt_leaf)
            continue
        # q_new <- ClosestPose(poses, q_rand); a pose already in the tree yields to the next.
        new = -1
        for _ in range(n_cand):
            j = -1
            for k in range(n_cand):
                if cand[k] >= 0 and (j < 0 or cand_d[k] < cand_d[j]):
                    j = k
            p = cand[j]
            cand[j] = -1
            repeat = used[near, p]  # this expansion was made before: the same pose, bit for bit
            used[near, p] = True
            # Extend(G, q_near, q_new): the pose goes into the next free row first, where the
            # duplicate table reads it; a duplicate leaves the row free for the next candidate.
            n = counters[C_NODES]
            poses[n, 0] = cand_x[j]
            poses[n, 1] = cand_y[j]
            poses[n, 2] = cand_t[j]
            if prune and hash_find_or_add(cand_x[j], cand_y[j], cand_t[j], n, table, poses) >= 0:
                continue
            parents[n] = near
            prims[n] = p
            node_costs[n] = node_costs[near] + costs[p]
            counters[C_NODES] = n + 1
            # A repeat can never be the nearest node while its twin (lower index, same distance)
            # is searchable, and without retiring the twin always is: leave it out of the search.
            if not (repeat and not retire):
                qt_insert(n, cand_x[j], cand_y[j], qt, qt_counts, qt_head, qt_next, qt_prev, qt_leaf)
            new = n
            break
        if retire and no_repeat:
            spent = True
            for p in range(n_prims):
                if free[near, p] and not used[near, p]:
                    spent = False
                    break
            if spent:
                qt_remove(near, qt, qt_counts, qt_head, qt_next, qt_prev, qt_leaf)
        if new >= 0:
            dx = poses[new, 0] - gx
            dy = poses[new, 1] - gy
            inside = dx * dx + dy * dy <= tol2
            if inside and has_yaw:
                inside = abs(wrap(poses[new, 2] - goal[4])) <= goal[5]
            if inside:
                best = counters[C_BEST]
                if best < 0 or node_costs[new] < node_costs[best]:
                    counters[C_BEST] = new
