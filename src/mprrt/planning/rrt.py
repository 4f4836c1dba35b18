"""Motion-Primitives-RRT (Paudel, "Motion Primitives based Path Planning with Rapidly-exploring
Random Tree", arXiv 2210.15784, Algorithm 1), and the improved default variant.

Each iteration samples a point, takes the tree node nearest to it in (x, y), keeps the
primitives that are collision-free from that node, and adds the free end pose closest to the
sample. Every edge of the tree is a whole, certified collision-free primitive, so every path
read back from the tree is drivable as it is.

The loop runs compiled (:func:`mprrt._core.kernels.rrt_iterate`); this module checks the input,
lays out the arrays, calls the kernel in chunks (reading the clock between them) and wraps up
the result.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import shared_options as shared
from ._common import (
    QUADTREE_NODE_SPEC,
    NodeArrays,
    Quadtree,
    first_in_goal,
    goal_array,
    primitive_table,
    rng_state,
)
from .base import Planner
from .options import Boolean, Interval, option
from .problem import Problem
from .result import PlanResult, Tree
from .run import Run

__all__ = ["MotionPrimitiveRRT"]


@dataclass(frozen=True)
class MotionPrimitiveRRT(Planner):
    """RRT that grows its tree with whole motion primitives.

    Parameters
    ----------
    goal_bias : float
        Probability, in [0, 1), of sampling the goal position instead of a uniform point.
    no_repeat : bool
        Never apply the same primitive twice from the same node: each (node, primitive)
        expansion happens at most once. The paper's public code repeats them, so many of its
        nodes duplicate each other.
    retire_exhausted : bool
        Stop choosing a node as nearest once all its primitives are used or blocked, so that
        samples pull on nodes that can still grow.
    prune_duplicates : bool
        Do not add a node whose pose (within 1e-4) is already in the tree, reached by another
        chain of primitives; try the next closest end pose instead.
    heading_weight : float
        Metres per radian of heading error when choosing the end pose closest to a goal sample
        with a heading; 0 ignores the heading.
    name : str
        Planner name reported in the statistics.

    Notes
    -----
    With ``goal_bias=0`` and every option off this is exactly the paper's Algorithm 1
    (``rrt-faithful``). The paper runs a fixed number of iterations; here the run stops at the
    first node inside the goal region unless ``keep_going`` is given to :meth:`solve`.

    With a free start heading (a start given as ``[x, y]``) the tree has one root per candidate
    heading (:attr:`Problem.start_poses`). The nearest node is chosen in (x, y) alone, where
    the roots tie: so a root none of whose primitives is free is left out of the search from
    the start, and whenever the nearest node is the start, one of the remaining roots is drawn
    at random (:func:`~mprrt._core.kernels.pick_root`), so that every heading grows.
    ``sst`` and ``ao-rrt``, whose distance counts the heading, and ``lattice``, which expands
    every root, use them all too.
    """

    goal_bias: float = shared.goal_bias(0.1)
    no_repeat: bool = option(
        True,
        Boolean(),
        "never apply the same primitive twice from one node",
    )
    retire_exhausted: bool = option(
        True,
        Boolean(),
        "stop choosing a node as nearest once all its primitives are used or blocked",
    )
    prune_duplicates: bool = option(
        True,
        Boolean(),
        "skip an end pose already in the tree (within 1e-4) for the next closest one",
    )
    heading_weight: float = option(
        0.5,
        Interval.at_least(0.0),
        "metres per radian of heading error when choosing the end pose closest to a goal "
        "sample with a heading; 0 ignores the heading",
        label="heading weight",
    )
    name: str = "rrt"
    kernels: ClassVar[str] = "rrt"

    @classmethod
    def faithful(cls) -> MotionPrimitiveRRT:
        """The paper's Algorithm 1 with none of the improvements."""
        return cls(
            goal_bias=0.0,
            no_repeat=False,
            retire_exhausted=False,
            prune_duplicates=False,
            heading_weight=0.0,
            name="rrt-faithful",
        )

    def _search(self, problem: Problem, run: Run) -> PlanResult:
        from .._core import kernels
        from .._core.structs import RRTSettings

        goal = problem.goal
        index, _, seconds = problem._prepare(heuristic_cell=None)
        run.stats.details["prepare_s"] = seconds["index_s"]
        roots = problem.clear_roots()
        prims, body = primitive_table(problem), problem.checker.body
        costs = problem.cost_model.table(problem.primitives)
        state = _TreeState(roots, prims, body, run, index.bounds, problem.primitives.max_bin_size)
        settings = RRTSettings(goal_array(goal), float(self.goal_bias), float(self.heading_weight),
                               bool(self.no_repeat), bool(self.retire_exhausted), bool(self.prune_duplicates),
                               bool(run.keep_going), len(roots))  # fmt: skip
        counters = np.zeros(kernels.N_COUNTERS, dtype=np.int64)
        counters[kernels.C_NODES] = len(roots)
        counters[kernels.C_CHECKS] = state.root_checks
        counters[kernels.C_BEST] = first_in_goal(goal, roots)
        rng = rng_state(run.seed)

        def step(target: int) -> None:
            n_nodes = int(counters[kernels.C_NODES])
            state.reserve(n_nodes + target - int(counters[kernels.C_ITER]), n_nodes)
            kernels.rrt_iterate(target, settings, prims, costs, body, state.tree(), state.quad.struct(state.nodes),
                                rng, counters)  # fmt: skip

        termination = run.loop(step, counters, stop_at_goal=not run.keep_going)
        frozen = state.freeze(int(counters[kernels.C_NODES]))
        why = (
            "every chain of primitives from the start is blocked before the goal (tree exhausted; "
            "poses within 1e-4 of one already in the tree count as the same)"
        )
        return run.finish(
            problem, frozen, int(counters[kernels.C_BEST]), counters, termination, exhausted_why=why
        )


class _TreeState:
    """The tree (growable per-node arrays), the nearest-node quadtree and the duplicate table.

    The tree starts with its ``roots`` (K, 3), nodes 0 to K - 1, parent -1: the start, or one
    pose per candidate heading of a free start heading (:attr:`Problem.start_poses`).
    """

    def __init__(
        self, roots: np.ndarray, prims, body, run: Run, bounds: np.ndarray, n_primitives: int
    ) -> None:
        from .._core import kernels

        self.bounds = bounds
        self.nodes = NodeArrays(
            {
                "poses": ((3,), np.float64, 0.0),
                "parents": ((), np.int64, -1),
                "prims": ((), np.int64, -1),
                "costs": ((), np.float64, 0.0),
                "used": ((n_primitives,), np.bool_, False),
                "free": ((n_primitives,), np.bool_, False),
                "checked": ((), np.bool_, False),
                **QUADTREE_NODE_SPEC,
            },
            run.capacity() + len(roots) - 1,
        )
        # Without an iteration cap the tree starts sized for 65,536 nodes and deepens as it grows.
        self.quad = Quadtree(bounds, Quadtree.depth_for_budget(run.max_iterations or 65536))
        self.table = np.full(_table_size(self.nodes.capacity), -1, dtype=np.int64)
        nodes = self.nodes
        self.root_checks = 0
        for k, root in enumerate(roots):
            nodes.poses[k] = root
            # Several roots share the start position, so the kernel draws among those in the
            # quadtree when the start is the nearest node: a root that cannot grow would waste
            # its draws for ever under rrt-faithful, which retires nothing. So their primitives
            # are checked now, as the kernel would on first expanding them, and a root with none
            # free is left out of the search. A single root is left to the kernel as before, so
            # that a start with a heading grows the trees it always grew.
            if len(roots) == 1 or self._check_root(k, root, prims, body):
                self.quad.insert(k, root[0], root[1], nodes)
            # In the duplicate table too: a chain that turns in place onto another root's heading
            # is a duplicate of that root.
            kernels.hash_find_or_add(root[0], root[1], root[2], k, self.table, nodes.poses)

    def _check_root(self, k: int, root: np.ndarray, prims, body) -> bool:
        """Check root ``k``'s primitives (those of its heading bin, by row within the bin) as
        :func:`~mprrt._core.kernels.rrt_iterate` does at a node's first expansion; True when
        one of them is free."""
        from .._core import kernels

        nodes = self.nodes
        lo, hi = kernels.bin_rows(root[2], prims)
        if kernels.surely_clear_within(root[0], root[1], prims.reach, body.outer):
            nodes.free[k, :] = True  # far from everything: no sample can collide
        else:
            for j in range(hi - lo):
                nodes.free[k, j] = kernels.primitive_free(root[0], root[1], root[2], lo + j, prims, body)
        nodes.checked[k] = True
        self.root_checks += hi - lo
        return bool(nodes.free[k, : hi - lo].any())

    def reserve(self, n: int, n_nodes: int) -> None:
        """Make room for ``n`` nodes in every per-node array; ``n_nodes`` are in use."""
        from .._core import kernels

        if self.nodes.reserve(n) and len(self.table) < _table_size(self.nodes.capacity):
            self.table = np.full(_table_size(self.nodes.capacity), -1, dtype=np.int64)
            kernels.hash_rebuild(self.table, self.nodes.poses, n_nodes)
        self.quad = self.quad.deepened(self.nodes, n_nodes, self.bounds)

    def tree(self):
        """The tree as the kernel takes it (:class:`mprrt._core.structs.RRTTree`)."""
        from .._core.structs import RRTTree

        return self.nodes.struct(RRTTree, table=self.table)

    def freeze(self, n: int) -> Tree:
        nodes = self.nodes
        return Tree(
            nodes.poses[:n].copy(), nodes.parents[:n].copy(), nodes.prims[:n].copy(), nodes.costs[:n].copy()
        )


def _table_size(capacity: int) -> int:
    """A power of two at least twice ``capacity``: open addressing stays short."""
    return 1 << max(4, (2 * capacity - 1).bit_length())
