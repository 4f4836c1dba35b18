"""AO-RRT over motion primitives (Hauser and Zhou, "Asymptotically optimal planning by feasible
kinodynamic planning in a state-cost space", IEEE T-RO 2016).

AO-RRT runs a plain kinodynamic RRT in the space of (state, cost): each sample is a state and a
cost below the best path's, and the nearest node is chosen in a metric that counts the cost
difference too. Nodes that cannot beat the best path are pruned. Only forward propagation is
needed, so primitives serve as the controls directly.

The loop runs compiled (:func:`mprrt._core.kernels.aorrt_iterate`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import shared_options as shared
from ._common import QUADTREE_NODE_SPEC, NodeArrays, Quadtree, goal_array, rng_state
from .anytime import UNREACHABLE, run_anytime, setup_search
from .base import Planner
from .options import Interval, option
from .problem import Problem
from .result import PlanResult, Tree
from .run import Run
from .seeding import plant, warmup_planners

__all__ = ["AORRT"]


@dataclass(frozen=True)
class AORRT(Planner):
    """AO-RRT with the primitive set as its controls: asymptotically optimal and anytime.

    Parameters
    ----------
    heading_weight : float
        Metres per radian of heading difference in the state distance ``|dxy| + w |dθ|``.
    cost_weight : float
        Metres of state distance per unit of cost difference in the state-cost metric
        ``|dxy| + w |dθ| + cost_weight |dc|``.
    goal_bias : float
        Probability, in [0, 1), of sampling at the goal.
    heuristic_cell : float
        Largest cell of the cost-to-go lower bound used to prune nodes that cannot beat the best
        path (:class:`~mprrt.planning.heuristic.DistanceHeuristic`; a quarter of the robot's
        inscribed radius when that is smaller).
    lattice_seed : bool
        Start the tree with the anytime lattice's first path (:mod:`~mprrt.planning.seeding`),
        found within at most half the time left (and the iteration budget in expansions): on a
        large map a first path by sampling takes long, and until there is one nothing is
        pruned. ``stats.details["seed"]`` says what the lattice did. Off by default.

    Notes
    -----
    Before the first solution the cost coordinate is left out (there is no bound to sample
    below) and the planner is an RRT over states. The paper proves asymptotic optimality when
    the underlying RRT is probabilistically complete in state-cost space; the extension here
    applies a uniformly random primitive not yet tried from the node, as the paper's random
    control does, rather than the one closest to the sample, which can make a kinodynamic RRT
    incomplete. Each (node, primitive) pair is applied once (twice would give the same state
    at the same cost). No finite-time bound is given. The anytime trace records
    (time, iteration, cost) at every improvement. With a free start heading the tree has one
    root per candidate heading (:attr:`Problem.start_poses`).

    Why AO-RRT rather than another forward-propagation method: it is a thin layer over the RRT
    this package already compiles (same sampling, nearest-node search and extension), with the
    cost as one more coordinate, so it inherits the speed of that core; and it needs no
    tuning radii, which makes it a fair, parameter-light contrast to SST.
    """

    heading_weight: float = shared.state_heading_weight()
    cost_weight: float = option(
        1.0,
        Interval.at_least(0.0),
        "metres of state distance per unit of cost difference in the state-cost metric",
        label="cost weight",
    )
    goal_bias: float = shared.goal_bias(0.05)
    heuristic_cell: float = shared.heuristic_cell()
    lattice_seed: bool = shared.lattice_seed()
    name: str = "ao-rrt"
    kernels: ClassVar[str] = "ao-rrt"

    def _warmup_planners(self) -> tuple[Planner, ...]:
        return warmup_planners(self)

    def _search(self, problem: Problem, run: Run) -> PlanResult:
        from .._core import kernels
        from .._core.structs import AORRTSettings, AORRTTree

        s = setup_search(problem, self.heuristic_cell, run.stats)
        pset = problem.primitives
        nodes = NodeArrays(
            {
                "poses": ((3,), np.float64, 0.0),
                "parents": ((), np.int64, -1),
                "prims": ((), np.int64, -1),
                "costs": ((), np.float64, 0.0),
                "tried": ((pset.max_bin_size,), np.bool_, False),
                "free_node": ((), np.bool_, False),
                **QUADTREE_NODE_SPEC,
            },
            run.capacity() + len(problem.start_poses) - 1,
        )
        quad = Quadtree(s.bounds, Quadtree.depth_for_budget(run.max_iterations or 65536))
        trees = [quad]  # the (x, y) quadtree, deepened as an uncapped run grows
        # The roots: the start, or one per candidate heading of a free start heading. Their
        # headings differ, so the state metric spreads the samples over them.
        roots = s.roots

        def add_node(k: int, pose: np.ndarray, parent: int = -1, prim: int = -1, cost: float = 0.0) -> None:
            nodes.poses[k] = pose
            nodes.parents[k] = parent
            nodes.prims[k] = prim
            nodes.costs[k] = cost
            nodes.free_node[k] = kernels.surely_clear_within(pose[0], pose[1], s.prims.reach, s.body.outer)
            quad.insert(k, pose[0], pose[1], nodes)

        # The seed's chain, if asked for, goes in as nodes; its end is the best path so far.
        n_nodes, best, seed = plant(problem, run, self, roots, add_node, nodes.reserve)
        counters = np.zeros(kernels.N_COUNTERS, dtype=np.int64)
        counters[kernels.C_NODES] = n_nodes
        counters[kernels.C_BEST] = best
        settings = AORRTSettings(goal_array(problem.goal), float(self.goal_bias), float(self.heading_weight),
                                 float(self.cost_weight))  # fmt: skip
        rng = rng_state(run.seed)
        octree = _Octree(s.bounds, quad.depth)
        if seed is not None:  # a path from the start: the search goes on in (x, y, cost) space
            octree.rebuild(nodes, n_nodes, float(nodes.costs[best]), s)

        def step(target: int) -> None:
            n_nodes = int(counters[kernels.C_NODES])
            nodes.reserve(n_nodes + target - int(counters[kernels.C_ITER]))
            if counters[kernels.C_BEST] < 0:  # after a solution the links serve the octree
                trees[0] = trees[0].deepened(nodes, n_nodes, s.bounds)
            quad = trees[0]
            kernels.aorrt_iterate(target, settings, s.prims, s.costs, s.body, s.cost_to_go, nodes.struct(AORRTTree),
                                  quad.struct(nodes), octree.struct(nodes), rng, counters)  # fmt: skip
            if counters[kernels.C_IMPROVED]:
                # A cheaper path bounds the cost axis anew: nodes that cannot beat it leave.
                octree.rebuild(
                    nodes, int(counters[kernels.C_NODES]), float(nodes.costs[counters[kernels.C_BEST]]), s
                )

        seeded_at = None if seed is None else seed.details["time_s"]
        trace, termination = run_anytime(step, counters, lambda: nodes.costs, run, seeded_at=seeded_at)
        n = int(counters[kernels.C_NODES])
        tree = Tree(
            nodes.poses[:n].copy(), nodes.parents[:n].copy(), nodes.prims[:n].copy(), nodes.costs[:n].copy()
        )
        # Without a path nothing is pruned by cost and no state is merged with another, so
        # running out of nodes proves that every chain is blocked; with one, it proves that no
        # chain can be cheaper (the cost-to-go bound is a lower bound): the search converged.
        why = (
            UNREACHABLE
            if s.start_unreachable
            else ("every chain of primitives from the start is blocked before the goal (search exhausted)")
        )
        return run.finish(problem, tree, int(counters[kernels.C_BEST]), counters, termination, trace=trace,
                          exhausted_why=why, converges=True)  # fmt: skip


class _Octree:
    """The kernels' counting octree over (x, y, cost), for the nearest node in state-cost space."""

    def __init__(self, bounds: np.ndarray, depth: int) -> None:
        from .._core import layout as L

        self.depth = int(min(6, max(2, depth)))
        self.ot = np.zeros(L.OT_SIZE)
        self.ot[[L.OT_X0, L.OT_Y0, L.OT_C0]] = bounds[0], bounds[2], 0.0
        self.ot[L.OT_WIDTH], self.ot[L.OT_HEIGHT] = bounds[1] - bounds[0], bounds[3] - bounds[2]
        self.ot[L.OT_COST_EXTENT] = 1.0
        self.ot[L.OT_DEPTH] = self.depth
        self.ot[L.OT_SCALES :] = 2.0 ** -np.arange(L.QT_LEVELS)
        self.counts = np.zeros(((1 << (3 * (self.depth + 1))) - 1) // 7, dtype=np.int32)
        self.head = np.full(1 << (3 * self.depth), -1, dtype=np.int32)
        self.stack = np.zeros((8 * self.depth + 8, 4), dtype=np.int64)
        self.stack_d = np.zeros(8 * self.depth + 8)

    def rebuild(self, nodes: NodeArrays, n: int, best_cost: float, s) -> None:
        from .._core import kernels

        self.ot[kernels.OT_COST_EXTENT] = max(best_cost, 1e-9)
        kernels.ot_rebuild(n, best_cost, nodes.poses, nodes.costs, s.cost_to_go, self.struct(nodes))

    def struct(self, links: NodeArrays):
        """The octree as the kernels take it (:class:`mprrt._core.structs.OctreeArrays`), linked
        through the quadtree's per-node arrays of ``links``."""
        from .._core.structs import OctreeArrays

        return OctreeArrays(self.ot, self.counts, self.head, links.qt_next, links.qt_prev, links.qt_leaf, self.stack,
                      self.stack_d)  # fmt: skip
