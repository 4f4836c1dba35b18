"""The steps every planner's loop shares: which primitives apply at a heading, what a step
costs and where it ends, whether a state is in the goal, drawing a state to grow towards, and
drawing a primitive not yet tried from a node.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .geometry import TWO_PI, wrap
from .layout import (
    CF_XMAX,
    CF_XMIN,
    CF_YMAX,
    CF_YMIN,
    GOAL_HAS_YAW,
    GOAL_TOLERANCE,
    GOAL_X,
    GOAL_Y,
    GOAL_YAW,
    GOAL_YAW_TOLERANCE,
)
from .rng import rng_uniform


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
def step_cost(parent_prim, p, costs):
    """Cost of primitive ``p`` from a node reached by ``parent_prim`` (-1 at a root), under the
    cost model ``costs`` (a :class:`~mprrt._core.structs.CostTable`): its cost, plus the
    gear-change penalty when the two drive in different directions. The same sum as
    :meth:`mprrt.planning.cost.CostModel.segment_costs`, one segment at a time."""
    cost = costs.steps[p]
    if parent_prim >= 0 and costs.directions[parent_prim] != costs.directions[p]:
        cost += costs.gear
    return cost


@njit(cache=True, inline="always")
def in_goal(x, y, th, goal):
    """Is (x, y, th) in the goal region ``goal`` (slots ``GOAL_*`` of :mod:`~mprrt._core.layout`)?"""
    dx = x - goal[GOAL_X]
    dy = y - goal[GOAL_Y]
    if dx * dx + dy * dy > goal[GOAL_TOLERANCE] * goal[GOAL_TOLERANCE]:
        return False
    return goal[GOAL_HAS_YAW] <= 0.0 or abs(wrap(th - goal[GOAL_YAW])) <= goal[GOAL_YAW_TOLERANCE]


@njit(cache=True, inline="always")
def sample_state(goal, goal_bias, grid, rng):
    """A uniform state over the bounds, or with probability ``goal_bias`` one at the goal."""
    if goal_bias > 0.0 and rng_uniform(rng) < goal_bias:
        th = goal[GOAL_YAW]
        if goal[GOAL_HAS_YAW] <= 0.0:
            th = TWO_PI * rng_uniform(rng) - math.pi
        return goal[GOAL_X], goal[GOAL_Y], th
    cf = grid.cf
    x = cf[CF_XMIN] + (cf[CF_XMAX] - cf[CF_XMIN]) * rng_uniform(rng)
    y = cf[CF_YMIN] + (cf[CF_YMAX] - cf[CF_YMIN]) * rng_uniform(rng)
    return x, y, TWO_PI * rng_uniform(rng) - math.pi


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


@njit(cache=True, inline="always")
def step_end(x, y, th, p, ends):
    """Where primitive ``p`` (its local end pose ``ends[p]``) ends when applied at (x, y, th)."""
    c = math.cos(th)
    s = math.sin(th)
    return x + c * ends[p, 0] - s * ends[p, 1], y + s * ends[p, 0] + c * ends[p, 1], wrap(th + ends[p, 2])
