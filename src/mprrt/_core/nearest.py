"""Nearest-node searches: an implicit quadtree over (x, y) and, for AO-RRT, an octree over
(x, y, cost), both with per-cell counts.

Level l of the quadtree has 2^l x 2^l cells over the bounds; ``counts[off(l) + iy * 2^l + ix]``
is the number of active nodes in a cell. Leaves (level D) hold doubly linked lists of their
nodes. A query descends depth-first, nearest child first, pruning empty cells and cells
farther than the best node so far. Insertion and removal touch one cell per level: O(D).
Empty regions of the map cost nothing, unlike a uniform grid whose ring search must cross
them. The octree is the quadtree's twin one dimension up, so that the nearest node in the
state-cost metric is found without scanning nodes whose cost is far from the sample's. Every
search is exact: it returns what a linear scan's argmin returns, lowest index on ties.
(The parameters' slots, ``QT_*`` and ``OT_*``, are in :mod:`mprrt._core.layout`.)
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .geometry import se2_distance
from .layout import (
    OT_C0,
    OT_COST_EXTENT,
    OT_DEPTH,
    OT_HEIGHT,
    OT_SCALES,
    OT_WIDTH,
    OT_X0,
    OT_Y0,
    QT_CELL_HEIGHTS,
    QT_CELL_WIDTHS,
    QT_DEPTH,
    QT_HEIGHT,
    QT_WIDTH,
    QT_X0,
    QT_Y0,
)

# --- the quadtree ---------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def _level_offset(level):
    return ((1 << (2 * level)) - 1) // 3  # 1 + 4 + ... + 4^(level-1)


@njit(cache=True, inline="always")
def _leaf_of(x, y, qt):
    depth = int(qt[QT_DEPTH])
    side = 1 << depth
    ix = int((x - qt[QT_X0]) / qt[QT_WIDTH] * side)
    iy = int((y - qt[QT_Y0]) / qt[QT_HEIGHT] * side)
    ix = min(max(ix, 0), side - 1)
    iy = min(max(iy, 0), side - 1)
    return ix, iy


@njit(cache=True, inline="always")
def _link(node, leaf, tree):
    """Put ``node`` at the head of ``leaf``'s list (a quadtree's or an octree's: the same links)."""
    tree.leaf[node] = leaf
    tree.prev[node] = -1
    tree.next[node] = tree.head[leaf]
    if tree.head[leaf] >= 0:
        tree.prev[tree.head[leaf]] = node
    tree.head[leaf] = node


@njit(cache=True, inline="always")
def _unlink(node, leaf, tree):
    """Take ``node`` out of ``leaf``'s list and mark it out of the tree."""
    nxt, prv = tree.next, tree.prev
    if prv[node] >= 0:
        nxt[prv[node]] = nxt[node]
    else:
        tree.head[leaf] = nxt[node]
    if nxt[node] >= 0:
        prv[nxt[node]] = prv[node]
    tree.leaf[node] = -1


@njit(cache=True, inline="always")
def qt_insert(node, x, y, quad):
    qt = quad.params
    counts = quad.counts
    depth = int(qt[QT_DEPTH])
    ix, iy = _leaf_of(x, y, qt)
    for level in range(depth + 1):
        shift = depth - level
        counts[_level_offset(level) + (iy >> shift) * (1 << level) + (ix >> shift)] += 1
    _link(node, iy * (1 << depth) + ix, quad)


@njit(cache=True, inline="always")
def qt_remove(node, quad):
    counts = quad.counts
    depth = int(quad.params[QT_DEPTH])
    leaf = quad.leaf[node]
    if leaf < 0:
        return
    side = 1 << depth
    ix = leaf % side
    iy = leaf // side
    for level in range(depth + 1):
        shift = depth - level
        counts[_level_offset(level) + (iy >> shift) * (1 << level) + (ix >> shift)] -= 1
    _unlink(node, leaf, quad)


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
    # The parameters hold the cells' sizes at each level: no division.
    w = qt[QT_CELL_WIDTHS + level]
    h = qt[QT_CELL_HEIGHTS + level]
    x0 = qt[QT_X0] + w * ix
    y0 = qt[QT_Y0] + h * iy
    dx = max(x0 - qx, 0.0, qx - (x0 + w))
    dy = max(y0 - qy, 0.0, qy - (y0 + h))
    return dx * dx + dy * dy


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


# --- the search the three share -----------------------------------------------------------------
#
# One depth-first search, nearest cell first, for both trees and all three metrics. ``kind`` is a
# constant at each call site, and the search is inlined there, so the compiler drops the other
# kinds' branches: each query compiles to the loop it would be if written alone. The quadtree's
# queries have no node costs: they pass a float array the other kinds never read (``dists``),
# since numba types every branch.
_PLANAR = 0  # the quadtree, squared planar distance (the order of the planar distance)
_SE2 = 1  # the quadtree, |dxy| + heading_weight |dθ|; cells bound it by their planar distance
_STATE_COST = 2  # the octree, |dxy| + heading_weight |dθ| + cost_weight |dc|


@njit(cache=True, inline="always")
def _fold_leaf(kind, node, qx, qy, qth, qc, heading_weight, cost_weight, poses, node_costs, nxt, best, best_i):
    """Fold a leaf's list of nodes, starting at ``node``, into the running nearest."""
    while node >= 0:
        if kind == _PLANAR:
            dx = poses[node, 0] - qx
            dy = poses[node, 1] - qy
            d = dx * dx + dy * dy
        else:
            d = se2_distance(poses[node, 0], poses[node, 1], poses[node, 2], qx, qy, qth, heading_weight)
            if kind == _STATE_COST:
                d += cost_weight * abs(node_costs[node] - qc)
        if d < best or (d == best and node < best_i):
            best = d
            best_i = node
        node = nxt[node]
    return best, best_i


@njit(cache=True, inline="always")
def _cell_bound(kind, qx, qy, qc, cost_weight, level, ix, iy, ic, params):
    """A lower bound of the metric from the query to any node in a cell."""
    if kind == _STATE_COST:
        return _ot_cell_bound(qx, qy, qc, cost_weight, level, ix, iy, ic, params)
    d2 = _cell_dist2(qx, qy, level, ix, iy, params)
    return d2 if kind == _PLANAR else math.sqrt(d2)


@njit(cache=True, inline="always")
def _tree_search(kind, qx, qy, qth, qc, heading_weight, cost_weight, poses, node_costs,
                 params, counts, head, nxt, stack, stack_d, order, dists, best, best_i):  # fmt: skip
    """The node of ``tree`` nearest to the query in ``kind``'s metric, lowest index on ties,
    starting from the bound ``(best, best_i)`` (``best_i`` itself when no node is nearer).

    The tree comes as its arrays (``params`` to ``stack_d``, the fields of a
    :class:`~mprrt._core.structs.QuadtreeArrays` or ``OctreeArrays``): an inlined helper that
    takes the struct counts references to its arrays at every call. Stack rows: level, ix, iy
    (and the cost layer ic in the octree), with the cell's bound in ``stack_d``. A cell is searched while it may hold a node at no more than the best
    distance so far; 1e-12 of slack keeps cells whose computed bounds round a hair past a node.
    ``order`` and ``dists`` (a child per cell: 4, or 8 in the octree) are scratch space.
    """
    octree = kind == _STATE_COST
    depth = int(params[OT_DEPTH]) if octree else int(params[QT_DEPTH])
    n_children = 8 if octree else 4
    side = 1 << depth
    stack[0, :] = 0
    stack_d[0] = 0.0
    top = 1
    while top > 0:
        top -= 1
        if stack_d[top] > best + 1e-12:
            continue
        level = stack[top, 0]
        ix = stack[top, 1]
        iy = stack[top, 2]
        ic = stack[top, 3] if octree else 0
        if level == depth:
            best, best_i = _fold_leaf(kind, head[(ic * side + iy) * side + ix], qx, qy, qth, qc, heading_weight,
                                      cost_weight, poses, node_costs, nxt, best, best_i)  # fmt: skip
            continue
        child = level + 1
        base = _ot_level_offset(child) if octree else _level_offset(child)
        cs = 1 << child
        n = 0
        for k in range(n_children):
            cx = 2 * ix + (k & 1)
            cy = 2 * iy + ((k >> 1) & 1)
            cc = 2 * ic + (k >> 2)
            if counts[base + (cc * cs + cy) * cs + cx] > 0:
                d = _cell_bound(kind, qx, qy, qc, cost_weight, child, cx, cy, cc, params)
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
            if octree:
                stack[top, 3] = 2 * ic + (k >> 2)
            stack_d[top] = dists[a]
            top += 1
    return best_i


@njit(cache=True, inline="always")
def _ring_gap(qx, qy, lx, ly, r, side, qt):
    """The distance from the query to the outer edge of the leaves within ``r`` rings of its
    leaf (lx, ly), the sides at the map's edge excepted (no node lies beyond them)."""
    depth = int(qt[QT_DEPTH])
    w = qt[QT_CELL_WIDTHS + depth]
    h = qt[QT_CELL_HEIGHTS + depth]
    gap = np.inf
    if lx - r > 0:
        gap = min(gap, qx - (qt[QT_X0] + w * (lx - r)))
    if lx + r < side - 1:
        gap = min(gap, qt[QT_X0] + w * (lx + r + 1) - qx)
    if ly - r > 0:
        gap = min(gap, qy - (qt[QT_Y0] + h * (ly - r)))
    if ly + r < side - 1:
        gap = min(gap, qt[QT_Y0] + h * (ly + r + 1) - qy)
    return gap


@njit(cache=True, inline="always")
def _ring_search(qx, qy, poses, qt, head, nxt, dists):
    """The leaves around the query, ring by ring: ``(best, best_i, proven)``.

    In a dense tree the answer is there, and it is proven once no node outside the rings can be
    as near (strictly, so that ties still go to the lowest index); otherwise the tree search
    starts with this bound.
    """
    side = 1 << int(qt[QT_DEPTH])
    best = np.inf
    best_i = -1
    lx, ly = _leaf_of(qx, qy, qt)
    for r in range(3):
        for jy in range(max(ly - r, 0), min(ly + r, side - 1) + 1):
            if jy == ly - r or jy == ly + r:  # the ring's top and bottom rows, whole
                for jx in range(max(lx - r, 0), min(lx + r, side - 1) + 1):
                    best, best_i = _fold_leaf(_PLANAR, head[jy * side + jx], qx, qy, 0.0, 0.0, 0.0, 0.0, poses, dists, nxt, best, best_i)
            else:  # the rows between: the ring's two ends
                if lx - r >= 0:
                    best, best_i = _fold_leaf(_PLANAR, head[jy * side + lx - r], qx, qy, 0.0, 0.0, 0.0, 0.0, poses, dists, nxt, best, best_i)
                if lx + r <= side - 1:
                    best, best_i = _fold_leaf(_PLANAR, head[jy * side + lx + r], qx, qy, 0.0, 0.0, 0.0, 0.0, poses, dists, nxt, best, best_i)
        if best_i >= 0:
            gap = _ring_gap(qx, qy, lx, ly, r, side, qt)
            if best + 1e-12 < gap * gap:
                return best, best_i, True
    return best, best_i, False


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
    if counts[0] == 0:
        return -1
    best, best_i, proven = _ring_search(qx, qy, poses, qt, head, nxt, dists)
    if proven:
        return best_i
    return _tree_search(_PLANAR, qx, qy, 0.0, 0.0, 0.0, 0.0, poses, dists,
                        qt, counts, head, nxt, quad.stack, quad.stack_d, order, dists, best, best_i)  # fmt: skip


@njit(cache=True)
def qt_nearest_se2(qx, qy, qth, heading_weight, poses, quad, order, dists):
    """The searchable node nearest to the query in the metric ``|dxy| + heading_weight |dθ|``;
    -1 if none; lowest index on ties.

    A depth-first search, nearest cell first, pruning cells whose planar distance (a lower
    bound of the metric) exceeds the best so far.
    """
    if quad.counts[0] == 0:
        return -1
    return _tree_search(_SE2, qx, qy, qth, 0.0, heading_weight, 0.0, poses, dists, quad.params, quad.counts,
                        quad.head, quad.next, quad.stack, quad.stack_d, order, dists, np.inf, -1)  # fmt: skip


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
    side = 1 << int(qt[QT_DEPTH])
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


# --- the octree over (x, y, cost) ----------------------------------------------------------------


@njit(cache=True, inline="always")
def _ot_level_offset(level):
    return ((1 << (3 * level)) - 1) // 7  # 1 + 8 + ... + 8^(level-1)


@njit(cache=True, inline="always")
def _ot_leaf_of(x, y, c, ot):
    side = 1 << int(ot[OT_DEPTH])
    ix = min(max(int((x - ot[OT_X0]) / ot[OT_WIDTH] * side), 0), side - 1)
    iy = min(max(int((y - ot[OT_Y0]) / ot[OT_HEIGHT] * side), 0), side - 1)
    ic = min(max(int((c - ot[OT_C0]) / ot[OT_COST_EXTENT] * side), 0), side - 1)
    return ix, iy, ic


@njit(cache=True, inline="always")
def ot_insert(node, x, y, c, octree):
    ot = octree.params
    counts = octree.counts
    depth = int(ot[OT_DEPTH])
    ix, iy, ic = _ot_leaf_of(x, y, c, ot)
    for level in range(depth + 1):
        sh = depth - level
        side = 1 << level
        counts[_ot_level_offset(level) + ((ic >> sh) * side + (iy >> sh)) * side + (ix >> sh)] += 1
    side = 1 << depth
    _link(node, (ic * side + iy) * side + ix, octree)


@njit(cache=True, inline="always")
def ot_remove(node, octree):
    counts = octree.counts
    leaf = octree.leaf[node]
    if leaf < 0:
        return
    depth = int(octree.params[OT_DEPTH])
    side = 1 << depth
    ix = leaf % side
    iy = (leaf // side) % side
    ic = leaf // (side * side)
    for level in range(depth + 1):
        sh = depth - level
        s = 1 << level
        counts[_ot_level_offset(level) + ((ic >> sh) * s + (iy >> sh)) * s + (ix >> sh)] -= 1
    _unlink(node, leaf, octree)


@njit(cache=True, inline="always")
def _ot_cell_bound(qx, qy, qc, cost_weight, level, ix, iy, ic, ot):
    """A lower bound of the state-cost metric from the query to any node in a cell."""
    f = ot[OT_SCALES + level]
    w = ot[OT_WIDTH] * f
    h = ot[OT_HEIGHT] * f
    d = ot[OT_COST_EXTENT] * f
    x0 = ot[OT_X0] + w * ix
    y0 = ot[OT_Y0] + h * iy
    c0 = ot[OT_C0] + d * ic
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
    if octree.counts[0] == 0:
        return -1
    return _tree_search(_STATE_COST, qx, qy, qth, qc, heading_weight, cost_weight, poses, node_costs, octree.params,
                        octree.counts, octree.head, octree.next, octree.stack, octree.stack_d, order, dists, np.inf,
                        -1)  # fmt: skip

