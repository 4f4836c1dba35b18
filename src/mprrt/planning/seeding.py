"""A first path from the anytime lattice, to seed the tree of an optimising planner.

On a large map ``sst`` and ``ao-rrt`` spend most of their budget finding a first path by
sampling, and then improve it slowly: every node whose cost plus the cost-to-go bound cannot
beat the best path is pruned, but until a good path exists almost nothing is. The anytime
lattice's first round (ARA* at ``epsilon = 3``) finds a path within 3 of the lattice optimum,
and in practice within a few per cent of it, in a small part of that time. Its chain of
primitives goes into the planner's tree as ordinary nodes, so the planner starts with a good
incumbent, prunes hard from the first iteration, and improves on the chain as it would on one
of its own.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ._common import first_in_goal
from .lattice import HybridAStar
from .problem import Problem
from .result import PlanStats
from .run import Run

__all__ = [
    "SEED_EPSILON",
    "SEED_SHARE",
    "Seed",
    "graft",
    "lattice_seed",
    "plant",
    "warmup_planners",
]

#: The anytime lattice's inflation for the seed: a first path fast, within this of its optimum.
SEED_EPSILON = 3.0
#: The most of the remaining time limit the seed may take; the planner keeps the rest.
SEED_SHARE = 0.5


@dataclass(frozen=True, eq=False)
class Seed:
    """A lattice path to put into a tree.

    Attributes
    ----------
    poses : numpy.ndarray, shape (K + 1, 3)
        The root the chain starts at, then each primitive's end.
    prims : numpy.ndarray of int, shape (K,)
        The primitive of each step.
    costs : numpy.ndarray, shape (K + 1,)
        The cost from the root to each pose (the problem's costs, gear changes included).
    details : dict
        What the seed's search did, for the run's ``stats.details["seed"]``.
    """

    poses: np.ndarray
    prims: np.ndarray
    costs: np.ndarray
    details: dict


def lattice_seed(problem: Problem, run: Run, heuristic_cell: float) -> Seed | None:
    """The anytime lattice's first path for ``problem``, searched inside ``run``'s budget.

    The search gets at most :data:`SEED_SHARE` of the time left and at most the run's iteration
    budget in expansions, and shares the planner's cost-to-go bound (the same cell, so the same
    cached bound). The chain's costs are the problem's cost model's running sums, as the
    kernels add them.

    Returns
    -------
    Seed or None
        None when the lattice found no path within that budget, or refused the map (a grid
        too fine for it: then ``"error"`` says why); ``run.stats.details["seed"]`` says what
        the search did either way.
    """
    now = time.perf_counter()
    limit = None if run.deadline is None else max(0.0, SEED_SHARE * (run.deadline - now))
    stats = PlanStats("lattice", None, max_iterations=run.max_iterations, time_limit=limit)
    sub = Run(run.max_iterations, limit, False, run.seed, now, stats)
    details = {"planner": "lattice", "epsilon": SEED_EPSILON, "found": False}
    run.stats.details["seed"] = details
    try:
        result = HybridAStar(heuristic_cell=heuristic_cell, epsilon=SEED_EPSILON).first_round(problem, sub)
    except InvalidInputError as exc:  # a map too large for the lattice's grid: plan unseeded
        details.update(error=str(exc), time_s=time.perf_counter() - run.t0)
        return None
    details.update(found=result.found, expansions=stats.iterations, time_s=time.perf_counter() - run.t0)
    if not result.found:
        return None
    path = result.path
    prims_idx = np.asarray(path.indices, dtype=np.int64)
    costs = problem.cost_model.cumulative_costs(problem.primitives, prims_idx, path.nodes)
    details["cost"] = float(costs[-1])
    details["bound"] = float(stats.details.get("epsilon", SEED_EPSILON))
    return Seed(np.asarray(path.nodes, dtype=np.float64), prims_idx, costs, details)


def graft(seed: Seed, roots: np.ndarray, n_rows: int, add_node) -> tuple[int, int]:
    """Put ``seed``'s chain into a tree of ``n_rows`` rows whose first rows are ``roots``.

    The chain hangs from the root it starts at, or, with a free start heading whose candidate
    headings miss the lattice's heading bin, from a root of its own added first. Each pose
    goes in through ``add_node(row, pose, parent, primitive, cost)``, the planner's own.

    Returns
    -------
    (int, int)
        The rows in use after it, and the chain's end: the best node, in the goal.
    """
    at_root = np.flatnonzero(np.all(np.abs(roots - seed.poses[0]) <= 1e-12, axis=1))
    if len(at_root):
        parent = int(at_root[0])
    else:
        parent = n_rows
        add_node(parent, seed.poses[0], -1, -1, 0.0)
        n_rows += 1
    for j, prim in enumerate(seed.prims):
        add_node(n_rows, seed.poses[j + 1], parent, int(prim), float(seed.costs[j + 1]))
        parent = n_rows
        n_rows += 1
    return n_rows, parent


def warmup_planners(planner) -> tuple:
    """What compiles the kernels of an optimising planner that may be seeded: a default planner
    of its class, and with ``lattice_seed`` the lattice search that seeds it."""
    own = (type(planner)(),)
    return (*own, HybridAStar()) if planner.lattice_seed else own


def plant(
    problem: Problem, run: Run, planner, roots: np.ndarray, add_node, reserve
) -> tuple[int, int, Seed | None]:
    """The first rows of an optimising planner's tree: its ``roots``, then, when the planner
    asks for it (``planner.lattice_seed``) and no root is in the goal already, the lattice's
    seed chain (:func:`lattice_seed`, :func:`graft`).

    ``add_node(row, pose, parent, primitive, cost)`` puts a node in, the planner's own way;
    ``reserve(rows)`` makes room for that many rows.

    Returns
    -------
    (int, int, Seed or None)
        The rows in use, the best node (-1 for none) and the seed.
    """
    for k, root in enumerate(roots):
        add_node(k, root, -1, -1, 0.0)
    best = first_in_goal(problem.goal, roots)
    seed = None
    if planner.lattice_seed and best < 0:
        seed = lattice_seed(problem, run, planner.heuristic_cell)
    if seed is None:
        return len(roots), best, None
    reserve(len(roots) + len(seed.prims) + 2)
    n_rows, best = graft(seed, roots, len(roots), add_node)
    return n_rows, best, seed
