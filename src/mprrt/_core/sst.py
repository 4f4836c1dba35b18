"""SST: Stable Sparse RRT (Li, Littlefield and Bekris, IJRR 2016): its loop
(:func:`sst_iterate`), its witness set, and the start of a finer epoch (:func:`sst_refine`).

Witnesses live in a uniform grid of cell delta_s over (x, y) (a
:class:`~mprrt._core.structs.Witnesses`; its ``meta`` is a grid, ``GRID_*`` in
:mod:`mprrt._core.layout`): every witness within delta_s of a state (in the SE(2) metric,
never less than the planar distance) is in the 3 x 3 cells around it.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit
from .collision import edge_free, surely_clear_within
from .cost_to_go import heuristic_at
from .geometry import se2_distance
from .layout import (
    C_BEST,
    C_CHECKS,
    C_EXHAUSTED,
    C_FREE_TOP,
    C_IMPROVED,
    C_ITER,
    C_NODES,
    C_WITNESSES,
    GRID_CELL,
    GRID_NX,
    GRID_NY,
    GRID_X0,
    GRID_Y0,
)
from .nearest import qt_best_within, qt_insert, qt_nearest_se2, qt_remove
from .steps import bin_rows, in_goal, pick_untried, sample_state, step_cost, step_end


@njit(cache=True, inline="always")
def _witness_cell(x, y, wmeta):
    nx = int(wmeta[GRID_NX])
    ix = min(max(int((x - wmeta[GRID_X0]) / wmeta[GRID_CELL]), 0), nx - 1)
    iy = min(max(int((y - wmeta[GRID_Y0]) / wmeta[GRID_CELL]), 0), int(wmeta[GRID_NY]) - 1)
    return ix, iy


@njit(cache=True)
def witness_nearest(x, y, th, heading_weight, witnesses):
    """The witness nearest to (x, y, th) among those within one grid cell; (-1, inf) if none."""
    wmeta = witnesses.meta
    whead = witnesses.head
    wnext = witnesses.next
    wpos = witnesses.pos
    nx = int(wmeta[GRID_NX])
    ny = int(wmeta[GRID_NY])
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
def sst_refine(n_rows, n_witnesses, witnesses, tree, quad):
    """Start a finer epoch of SST: relink the witnesses into a grid of the new cell size
    (``witnesses.meta[GRID_CELL]``), make every primitive of every live node untried again, and make
    every active node selectable again."""
    wmeta = witnesses.meta
    whead = witnesses.head
    wnext = witnesses.next
    wpos = witnesses.pos
    alive = tree.alive
    tried = tree.tried
    poses = tree.poses
    whead[:] = -1
    nx = int(wmeta[GRID_NX])
    for w in range(n_witnesses):
        ix, iy = _witness_cell(wpos[w, 0], wpos[w, 1], wmeta)
        wnext[w] = whead[iy * nx + ix]
        whead[iy * nx + ix] = w
    for n in range(n_rows):
        if alive[n] != 0:
            tried[n, :] = False
        if alive[n] == 1 and quad.leaf[n] < 0:
            qt_insert(n, poses[n, 0], poses[n, 1], quad)


@njit(cache=True, inline="always")
def _new_witness(x, y, th, wmeta, whead, wnext, wpos, wrep, counters):
    """A new witness at state (x, y, th), linked into its cell; returns it."""
    w = counters[C_WITNESSES]
    counters[C_WITNESSES] = w + 1
    wpos[w, 0] = x
    wpos[w, 1] = y
    wpos[w, 2] = th
    wrep[w] = -1
    gx, gy = _witness_cell(x, y, wmeta)
    cell = gy * int(wmeta[GRID_NX]) + gx
    wnext[w] = whead[cell]
    whead[cell] = w
    return w


@njit(cache=True, inline="always")
def _prune_dominated(peer, alive, children, pinned, parents, free_rows, quad, counters):
    """PruneDominatedNodes: the witness's old representative ``peer`` turns inactive, and
    inactive leaves are removed up the branch (their rows freed)."""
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


@njit(cache=True, inline="always")
def _new_row(free_rows, counters):
    """A row for a new node: one freed by pruning if there is one, else the next unused."""
    if counters[C_FREE_TOP] > 0:
        counters[C_FREE_TOP] -= 1
        return free_rows[counters[C_FREE_TOP]]
    n = counters[C_NODES]
    counters[C_NODES] = n + 1
    return n


@njit(cache=True, inline="always")
def _set_node(n, x, y, th, parent, p, cost, poses, parents, node_prims, node_costs, children, alive, pinned, tried):
    """Row ``n`` as an active child of ``parent`` by primitive ``p``, with nothing tried yet.

    The helpers here take arrays, not structs: an inlined helper handed a struct, or reading its
    fields, counts a reference to each of its arrays at every call."""
    poses[n, 0] = x
    poses[n, 1] = y
    poses[n, 2] = th
    parents[n] = parent
    node_prims[n] = p
    node_costs[n] = cost
    children[n] = 0
    children[parent] += 1
    alive[n] = 1
    pinned[n] = False
    tried[n, :] = False


@njit(cache=True)
def sst_iterate(max_iteration, settings, prims, costs, body, cost_to_go, tree, quad, witnesses, rng, counters):
    """Run SST iterations until ``counters[C_ITER] == max_iteration``, the best path improves
    (``counters[C_IMPROVED]`` is set) or no node can grow.

    ``tree.alive`` is 0 for a free row, 1 for an active node, 2 for an inactive one (dominated
    in its witness region, kept while it has children). Rows freed by pruning are reused.
    The arrays must have room for ``max_iteration - counters[C_ITER]`` more nodes and witnesses.
    """
    goal, goal_bias, heading_weight = settings.goal, settings.goal_bias, settings.heading_weight
    delta_bn, delta_s = settings.delta_bn, settings.delta_s
    ends = prims.ends
    grid = body.outer
    poses, parents, node_prims, node_costs = tree.poses, tree.parents, tree.prims, tree.costs
    children, alive, pinned, tried = tree.children, tree.alive, tree.pinned, tree.tried
    free_node, free_rows = tree.free_node, tree.free_rows
    wmeta, whead, wnext, wpos, wrep = witnesses.meta, witnesses.head, witnesses.next, witnesses.pos, witnesses.rep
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
        nx_, ny_, nt = step_end(x, y, th, p, ends)
        new_cost = node_costs[sel] + step_cost(node_prims[sel], p, costs)
        if new_cost + heuristic_at(nx_, ny_, cost_to_go) >= best_cost:
            continue
        # IsNodeLocallyTheBest(x_new, S, delta_s): a witness farther than delta_s is created.
        w, wd = witness_nearest(nx_, ny_, nt, heading_weight, witnesses)
        if w < 0 or wd > delta_s:
            w = _new_witness(nx_, ny_, nt, wmeta, whead, wnext, wpos, wrep, counters)
        peer = wrep[w]
        if peer >= 0 and new_cost >= node_costs[peer]:
            continue
        # V_active <- V_active + x_new, E <- E + (x_selected -> x_new), in a free row if any.
        n = _new_row(free_rows, counters)
        _set_node(n, nx_, ny_, nt, sel, p, new_cost, poses, parents, node_prims, node_costs, children, alive, pinned,
                  tried)  # fmt: skip
        free_node[n] = surely_clear_within(nx_, ny_, prims.reach, grid)
        qt_insert(n, nx_, ny_, quad)
        if in_goal(nx_, ny_, nt, goal) and new_cost < best_cost:
            if best >= 0:
                pinned[best] = False
            pinned[n] = True  # the best path's end is never pruned away
            counters[C_BEST] = n
            counters[C_IMPROVED] = 1
        wrep[w] = n
        _prune_dominated(peer, alive, children, pinned, parents, free_rows, quad, counters)
        if counters[C_IMPROVED]:
            break
