"""AO-RRT: RRT in state-cost space (Hauser and Zhou, IEEE T-RO 2016): its loop
(:func:`aorrt_iterate`) and the octree's rebuild at each improvement.

Until a path is known, nodes live in the (x, y) quadtree; after, in the octree over
(x, y, cost) of :mod:`mprrt._core.nearest`, rebuilt with only the nodes that may still lead to
a cheaper path.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit
from .collision import edge_free, surely_clear_within
from .cost_to_go import heuristic_at
from .layout import C_BEST, C_CHECKS, C_EXHAUSTED, C_IMPROVED, C_ITER, C_NODES
from .nearest import ot_insert, ot_nearest, ot_remove, qt_insert, qt_nearest_se2, qt_remove
from .rng import rng_uniform
from .steps import bin_rows, in_goal, pick_untried, sample_state, step_cost, step_end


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
def aorrt_iterate(max_iteration, settings, prims, costs, body, cost_to_go, tree, quad, octree, rng, counters):
    """Run AO-RRT iterations until ``counters[C_ITER] == max_iteration``, the best path improves
    or no node can grow. Nodes are in the (x, y) quadtree until a path is known, then in the
    octree (rebuilt by :func:`ot_rebuild` at each improvement); both share the per-node links
    (``next``, ``prev``, ``leaf``), which link whichever is in use. The arrays must have room
    for the remaining iterations' nodes."""
    goal, goal_bias = settings.goal, settings.goal_bias
    heading_weight, cost_weight = settings.heading_weight, settings.cost_weight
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
            near = ot_nearest(qx, qy, qth, qc, heading_weight, cost_weight, poses, node_costs, octree, order, dists)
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
        nx_, ny_, nt = step_end(x, y, th, p, ends)
        new_cost = node_costs[near] + step_cost(node_prims[near], p, costs)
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
