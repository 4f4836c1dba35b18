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

import math
import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._checks import finite_float
from ..errors import InvalidInputError
from ._common import PsetArrays, goal_array, rng_state
from .base import Planner, Run
from .problem import Problem
from .result import PlanResult, Tree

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
    """

    goal_bias: float = 0.1
    no_repeat: bool = True
    retire_exhausted: bool = True
    prune_duplicates: bool = True
    heading_weight: float = 0.5
    name: str = "rrt"
    kernels: ClassVar[str] = "rrt"

    def __post_init__(self) -> None:
        bias = finite_float(self.goal_bias, "goal bias")
        if not 0.0 <= bias < 1.0:
            raise InvalidInputError(f"goal bias must be in [0, 1), got {self.goal_bias!r}")
        if finite_float(self.heading_weight, "heading weight") < 0:
            raise InvalidInputError(f"heading weight must be >= 0, got {self.heading_weight!r}")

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

        max_iterations, keep_going = run.max_iterations, run.keep_going
        pset, goal = problem.primitives, problem.goal
        state = _TreeState(problem.start, len(pset), max_iterations)
        index = problem.world.collision_index(problem.margin)
        arrays = PsetArrays.of(pset)
        state.place(index.bounds)
        goal_arr = goal_array(goal)
        counters = np.zeros(kernels.N_COUNTERS, dtype=np.int64)
        counters[kernels.C_NODES] = 1
        counters[kernels.C_BEST] = 0 if goal.contains(problem.start[None])[0] else -1
        rng = rng_state(run.seed)
        deadline = run.deadline
        chunk = 1024
        while counters[kernels.C_ITER] < max_iterations:
            target = min(max_iterations, int(counters[kernels.C_ITER]) + chunk)
            n_nodes = int(counters[kernels.C_NODES])
            state.reserve(n_nodes + target - int(counters[kernels.C_ITER]), n_nodes)
            kernels.rrt_iterate(
                target, keep_going,
                goal_arr, float(self.goal_bias), float(self.heading_weight),
                self.no_repeat, self.retire_exhausted, self.prune_duplicates,
                arrays.ends, arrays.samples, arrays.counts, arrays.costs, pset.reach, index.margin,
                *index.packed(),
                rng, counters, *state.arrays(),
            )  # fmt: skip
            stopped = counters[kernels.C_EXHAUSTED] or (counters[kernels.C_BEST] >= 0 and not keep_going)
            if stopped or (deadline is not None and time.perf_counter() > deadline):
                break
            chunk = min(2 * chunk, 65536)  # Python sees the clock between chunks, not per iteration

        frozen = state.freeze(int(counters[kernels.C_NODES]))
        return run.finish(problem, frozen, int(counters[kernels.C_BEST]), counters, exhausted_what="tree")


class _TreeState:
    """The tree, the nearest-node quadtree and the duplicate table, as growable flat arrays."""

    def __init__(self, root: np.ndarray, n_primitives: int, max_iterations: int) -> None:
        from .._core import kernels

        cap = min(max_iterations + 1, 4096)
        self.poses = np.zeros((cap, 3))
        self.parents = np.full(cap, -1, dtype=np.int64)
        self.prims = np.full(cap, -1, dtype=np.int64)
        self.costs = np.zeros(cap)
        self.used = np.zeros((cap, n_primitives), dtype=np.bool_)
        self.free = np.zeros((cap, n_primitives), dtype=np.bool_)
        self.checked = np.zeros(cap, dtype=np.bool_)
        # int32 halves the memory the nearest-node search walks through at a million nodes.
        self.qt_next = np.full(cap, -1, dtype=np.int32)
        self.qt_prev = np.full(cap, -1, dtype=np.int32)
        self.qt_leaf = np.full(cap, -1, dtype=np.int32)
        self.table = np.full(_table_size(cap), -1, dtype=np.int64)
        # Quadtree depth from the budget: about 4 nodes a leaf when the budget is spent. The
        # depth changes speed only, never the answer (the search is exact).
        depth = int(min(10, max(2, math.ceil(math.log(max(max_iterations, 16) / 4.0, 4)))))
        self.qt = np.zeros(kernels.QT_SIZE)
        self.qt_counts = np.zeros(((1 << (2 * (depth + 1))) - 1) // 3, dtype=np.int32)
        self.qt_head = np.full(1 << (2 * depth), -1, dtype=np.int32)
        self.qt_stack = np.zeros((4 * depth + 8, 3), dtype=np.int64)
        self.qt_stack_d = np.zeros(4 * depth + 8)
        self._depth = depth
        self.poses[0] = root

    def place(self, bounds: np.ndarray) -> None:
        """Set the quadtree over ``bounds`` and insert the root."""
        from .._core import kernels

        width, height = bounds[1] - bounds[0], bounds[3] - bounds[2]
        levels = 2.0 ** -np.arange(kernels.QT_LEVELS)
        self.qt[:] = [bounds[0], bounds[2], width, height, self._depth, *(width * levels), *(height * levels)]
        kernels.qt_insert(0, self.poses[0, 0], self.poses[0, 1], self.qt, self.qt_counts, self.qt_head,
                          self.qt_next, self.qt_prev, self.qt_leaf)  # fmt: skip
        kernels.hash_find_or_add(
            self.poses[0, 0], self.poses[0, 1], self.poses[0, 2], 0, self.table, self.poses
        )

    def reserve(self, n: int, n_nodes: int) -> None:
        """Make room for ``n`` nodes in every per-node array; ``n_nodes`` are in use."""
        from .._core import kernels

        cap = len(self.poses)
        if n <= cap:
            return
        new_cap = max(n, 2 * cap)
        for name, fill in (("poses", 0.0), ("parents", -1), ("prims", -1), ("costs", 0.0), ("used", False),
                           ("free", False), ("checked", False), ("qt_next", -1), ("qt_prev", -1),
                           ("qt_leaf", -1)):  # fmt: skip
            old = getattr(self, name)
            grown = np.full((new_cap, *old.shape[1:]), fill, dtype=old.dtype)
            grown[:cap] = old
            setattr(self, name, grown)
        if len(self.table) < _table_size(new_cap):
            self.table = np.full(_table_size(new_cap), -1, dtype=np.int64)
            kernels.hash_rebuild(self.table, self.poses, n_nodes)

    def arrays(self) -> tuple:
        return (
            self.poses, self.parents, self.prims, self.costs, self.used, self.free, self.checked,
            self.qt, self.qt_counts, self.qt_head, self.qt_next, self.qt_prev, self.qt_leaf, self.qt_stack,
            self.qt_stack_d, self.table,
        )  # fmt: skip

    def freeze(self, n: int = 1) -> Tree:
        return Tree(
            self.poses[:n].copy(), self.parents[:n].copy(), self.prims[:n].copy(), self.costs[:n].copy()
        )


def _table_size(capacity: int) -> int:
    """A power of two at least twice ``capacity``: open addressing stays short."""
    return 1 << max(4, (2 * capacity - 1).bit_length())
