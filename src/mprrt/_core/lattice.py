"""Hybrid A* over (x, y, heading) cells (Dolgov, Thrun, Montemerlo and Diebel, 2008), anytime
as ARA*: the lattice planner's expansion loop (:func:`lattice_expand`) and its table of cells.

``lmeta`` (slots ``GRID_*`` and ``LAT_*`` of :mod:`mprrt._core.layout`) places cell (0, 0)
centred on (x0, y0) and heading bin 0 on yaw0, so that the start is a cell centre and
lattice-aligned sets stay exact. The cells are keys of an open-addressing hash table (linear
probing, a power-of-two size kept at most three quarters full), so that memory grows with the
states the search reaches, not with the map's area times its headings.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .collision import primitive_free, surely_clear_within
from .cost_to_go import ctg_advance, ctg_bound, ctg_cell
from .geometry import TWO_PI, wrap
from .heap import heap_pop_arrays, heap_push_arrays
from .layout import (
    C_BEST,
    C_CHECKS,
    C_EXHAUSTED,
    C_HEAP,
    C_IMPROVED,
    C_ITER,
    C_NODES,
    C_PRUNED,
    GRID_CELL,
    GRID_NX,
    GRID_NY,
    GRID_X0,
    GRID_Y0,
    LAT_BINS,
    LAT_DIRECTIONS,
    LAT_YAW0,
    SEARCH_EPSILON,
    SEARCH_INCUMBENT,
    SEARCH_ROUND,
)
from .steps import bin_rows, in_goal, step_cost

# 2**64 / golden ratio, as a signed 64-bit integer (an unsigned one would make numba's product a
# float).
_FIB_HASH = -7046029254386353131


@njit(cache=True, inline="always")
def lattice_cell(x, y, th, direction, lmeta, lyaws):
    """Index of the (x, y, heading, direction) cell holding a state; -1 outside the grid.

    ``lmeta`` is ``[x0, y0, cell, nx, ny, bins, yaw0, directions]`` (``GRID_*``, ``LAT_*``). Headings are binned
    uniformly from ``yaw0``, or, when ``lyaws`` holds the bins' headings (a heading-dependent
    primitive set's, not evenly spaced), to the nearest of them. With two directions (a
    gear-change penalty makes the cost to go depend on how a state was reached), a state
    reached in reverse (``direction`` < 0) has a cell of its own; the roots share the forward
    ones, which they dominate (cost 0, and no gear change to pay).
    """
    ix = int(math.floor((x - lmeta[GRID_X0]) / lmeta[GRID_CELL] + 0.5))
    iy = int(math.floor((y - lmeta[GRID_Y0]) / lmeta[GRID_CELL] + 0.5))
    nx = int(lmeta[GRID_NX])
    ny = int(lmeta[GRID_NY])
    if ix < 0 or iy < 0 or ix >= nx or iy >= ny:
        return -1
    nth = int(lmeta[LAT_BINS])
    if lyaws.shape[0] == nth:
        k = 0
        best = np.inf
        for b in range(nth):
            d = abs(wrap(th - lyaws[b]))
            if d < best:
                best = d
                k = b
    else:
        k = int(math.floor(wrap(th - lmeta[LAT_YAW0]) / (TWO_PI / nth) + 0.5)) % nth
    key = (iy * nx + ix) * nth + k
    if lmeta[LAT_DIRECTIONS] > 1.0 and direction < 0:
        key += nx * ny * nth
    return key


@njit(cache=True, inline="always")
def _same_pose(x, y, th, poses, m):
    """True when node ``m`` holds the state (x, y, th), to within rounding (1e-9)."""
    return (
        abs(x - poses[m, 0]) <= 1e-9 and abs(y - poses[m, 1]) <= 1e-9 and abs(wrap(th - poses[m, 2])) <= 1e-9
    )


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
def lattice_expand(max_iteration, settings, prims, costs, body, cost_to_go, nodes, heap, counters):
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

    One loop, not split into helpers: inlined helpers handed its arrays cost it a tenth of its
    speed (measured on maze_large), numba counting references to them at every successor.
    """
    goal, lmeta, lyaws, search = settings.goal, settings.lmeta, settings.lyaws, settings.search
    eps = search[SEARCH_EPSILON]
    incumbent = search[SEARCH_INCUMBENT]
    rnd = int(search[SEARCH_ROUND])
    ends, directions, grid = prims.ends, prims.directions, body.outer
    poses, parents, node_prims, g = nodes.poses, nodes.parents, nodes.prims, nodes.g
    closed, node_h, incons, ckeys, cvals = nodes.closed, nodes.h, nodes.incons, nodes.ckeys, nodes.cvals
    hk, ht, hv = heap.keys, heap.ties, heap.values
    hmeta, hval = cost_to_go.meta, cost_to_go.cval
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
                search[SEARCH_INCUMBENT] = g[node]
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
            gn = g[node] + step_cost(node_prims[node], p, costs)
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
