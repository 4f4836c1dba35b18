"""Motion-Primitives-RRT's loop (:func:`rrt_iterate`) and its duplicate-pose table.

The loop reads like the paper's Algorithm 1, one comment per step.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .collision import primitive_free, surely_clear_within
from .geometry import wrap
from .layout import (
    C_BEST,
    C_CHECKS,
    C_EXHAUSTED,
    C_ITER,
    C_NODES,
    CF_XMAX,
    CF_XMIN,
    CF_YMAX,
    CF_YMIN,
    GOAL_HAS_YAW,
    GOAL_X,
    GOAL_Y,
    GOAL_YAW,
)
from .nearest import qt_insert, qt_nearest, qt_remove
from .rng import rng_uniform
from .steps import bin_rows, in_goal, step_cost

_POSE_QUANTUM = 1e-4  # poses closer than this count as one for duplicate pruning
_HALF_TURN_Q = int(math.floor(math.pi / _POSE_QUANTUM + 0.5))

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
def rrt_iterate(max_iteration, settings, prims, costs, body, tree, quad, rng, counters):
    """Run Motion-Primitives-RRT iterations until ``counters[C_ITER] == max_iteration`` or a stop.

    ``settings`` is an :class:`~mprrt._core.structs.RRTSettings`, ``prims`` a
    :class:`~mprrt._core.structs.PrimitiveTable`, ``costs`` the problem's ``CostTable`` (what
    each step costs), ``body`` a ``Body``, ``tree`` an
    ``RRTTree`` and ``quad`` the nearest-node ``QuadtreeArrays``. A node's ``free`` and
    ``used`` flags are by row within its heading bin. All state lives in the arrays, so a run
    can be continued by calling again with a larger ``max_iteration``; arrays must have room
    for ``max_iteration - counters[C_ITER]`` more nodes.

    One loop, not split into helpers: inlined helpers cost this loop a fifth of its speed
    (measured: 1.50 against 1.24 microseconds an iteration on maze_large), numba counting
    references to the arrays and structs handed to them at every iteration.
    """
    goal, goal_bias, heading_weight = settings.goal, settings.goal_bias, settings.heading_weight
    no_repeat, retire, prune, keep_going = settings.no_repeat, settings.retire, settings.prune, settings.keep_going
    ends = prims.ends
    grid = body.outer
    cf = grid.cf
    poses, parents, node_prims, node_costs = tree.poses, tree.parents, tree.prims, tree.costs
    used, free, checked, table = tree.used, tree.free, tree.checked, tree.table
    n_prims = ends.shape[0]
    cand = np.empty(n_prims, dtype=np.int64)
    cand_d = np.empty(n_prims)
    cand_x = np.empty(n_prims)
    cand_y = np.empty(n_prims)
    cand_t = np.empty(n_prims)
    order = np.empty(4, dtype=np.int64)
    dists = np.empty(4)
    gx = goal[GOAL_X]
    gy = goal[GOAL_Y]
    has_yaw = goal[GOAL_HAS_YAW] > 0.0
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
            qx = cf[CF_XMIN] + (cf[CF_XMAX] - cf[CF_XMIN]) * rng_uniform(rng)
            qy = cf[CF_YMIN] + (cf[CF_YMAX] - cf[CF_YMIN]) * rng_uniform(rng)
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
                    d += heading_weight * abs(wrap(et - goal[GOAL_YAW]))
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
            node_costs[n] = node_costs[near] + step_cost(parent_prim, p, costs)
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
