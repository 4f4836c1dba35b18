"""Motion-Primitives-RRT (Paudel, "Motion Primitives based Path Planning with Rapidly-exploring
Random Tree", arXiv 2210.15784, Algorithm 1), and the improved default variant.

Each iteration samples a point, takes the tree node nearest to it in (x, y), keeps the
primitives that are collision-free from that node, and adds the free end pose closest to the
sample. Every edge of the tree is a whole, certified collision-free primitive, so every path
read back from the tree is drivable as it is.
"""

from __future__ import annotations

import numbers
import time
from dataclasses import dataclass

import numpy as np

from .._checks import finite_float
from ..errors import InvalidInputError
from ..se2 import compose, wrap_angle
from .problem import Problem
from .result import Path, PlanResult, PlanStats, Status, Tree

__all__ = ["MotionPrimitiveRRT"]

# Poses closer than this (metres and radians) count as the same pose for duplicate pruning.
_POSE_RESOLUTION = 1e-4


@dataclass(frozen=True)
class MotionPrimitiveRRT:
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

    def solve(
        self,
        problem: Problem,
        *,
        max_iterations: int,
        time_limit: float | None = None,
        seed: int | None = 0,
        keep_going: bool = False,
    ) -> PlanResult:
        """Grow the tree until a node reaches the goal or the budget runs out.

        Parameters
        ----------
        problem : Problem
        max_iterations : int
            Iteration budget (samples drawn), >= 1.
        time_limit : float, optional
            Wall-clock budget in seconds.
        seed : int, optional
            Seed of the random stream; the same seed gives the same tree.
        keep_going : bool
            Use the whole budget and return the cheapest path into the goal region.

        Returns
        -------
        PlanResult
        """
        if time_limit is not None and finite_float(time_limit, "time limit") <= 0:
            raise InvalidInputError(f"time limit must be greater than 0, got {time_limit!r}")
        if seed is not None and (not isinstance(seed, numbers.Integral) or seed < 0):
            raise InvalidInputError(f"seed must be a non-negative integer, got {seed!r}")
        t0 = time.perf_counter()
        stats = PlanStats(planner=self.name, seed=seed)
        tree = _GrowingTree(problem.start, len(problem.primitives))
        status, message = problem.check()
        if status is not None:
            stats.nodes = 1
            stats.time_s = time.perf_counter() - t0
            return PlanResult(
                Status(status), None, tree.freeze(), stats, problem.goal, problem.primitives, message
            )

        rng = np.random.default_rng(seed)
        world, pset, goal = problem.world, problem.primitives, problem.goal
        margin = problem.margin
        xmin, xmax, ymin, ymax = world.bounds
        goal_xy = goal.position
        use_heading = goal.yaw is not None and self.heading_weight > 0
        seen = {_pose_key(problem.start)} if self.prune_duplicates else None
        best = 0 if goal.contains(problem.start[None])[0] else -1
        deadline = None if time_limit is None else t0 + float(time_limit)

        iteration = 0
        exhausted = False
        while iteration < max_iterations and (best < 0 or keep_going):
            if deadline is not None and time.perf_counter() > deadline:
                break
            iteration += 1
            # q_rand <- RandomPoint(C), with probability goal_bias the goal itself.
            to_goal = self.goal_bias > 0 and rng.random() < self.goal_bias
            if to_goal:
                qx, qy = goal_xy
            else:
                qx, qy = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
            # q_near <- NearestNode(q_rand, G), in (x, y), skipping retired nodes.
            near = tree.nearest(qx, qy)
            if near < 0:
                exhausted = True  # every node is spent: no chain of primitives can grow further
                break
            # feasible_prim <- CollisionCheck(q_near, prim, obs), once per node.
            free = tree.free_mask(near)
            if free is None:
                free = self._check(world, pset, tree.poses[near], margin)
                tree.set_free(near, free)
                stats.collision_checks += len(pset)
            candidates = free & ~tree.used[near] if self.no_repeat else free
            if not np.any(candidates):
                if self.retire_exhausted:
                    tree.retire(near)
                continue
            # poses <- Transform(q_near, feasible_prim); q_new <- ClosestPose(poses, q_rand).
            idx = np.flatnonzero(candidates)
            ends = compose(tree.poses[near], pset.ends[idx])
            dist = np.hypot(ends[:, 0] - qx, ends[:, 1] - qy)
            if to_goal and use_heading:
                dist = dist + self.heading_weight * np.abs(wrap_angle(ends[:, 2] - goal.yaw))
            order = np.argsort(dist, kind="stable")
            new = -1
            for j in order:
                p = int(idx[j])
                if self.no_repeat:
                    tree.used[near, p] = True
                if seen is not None:
                    key = _pose_key(ends[j])
                    if key in seen:
                        continue  # another branch already reached this pose
                    seen.add(key)
                # Extend(G, q_near, q_new).
                new = tree.add(ends[j], near, p, pset.costs[p])
                break
            if self.retire_exhausted and self.no_repeat and not np.any(free & ~tree.used[near]):
                tree.retire(near)
            if new >= 0 and goal.contains(ends[j][None])[0]:
                if best < 0 or tree.costs[new] < tree.costs[best]:
                    best = new

        frozen = tree.freeze()
        stats.iterations = iteration
        stats.nodes = len(frozen)
        stats.time_s = time.perf_counter() - t0
        if best < 0:
            why = "no node reached the goal region within the budget"
            if exhausted:
                why = "every chain of primitives from the start is blocked before the goal (tree exhausted)"
            return PlanResult(Status.NOT_FOUND, None, frozen, stats, goal, pset, why)
        chain = frozen.branch(best)
        path = Path(problem.start.copy(), pset, frozen.primitives[chain[1:]], frozen.poses[chain])
        return PlanResult(Status.FOUND, path, frozen, stats, goal, pset)

    @staticmethod
    def _check(world, pset, pose: np.ndarray, margin: float) -> np.ndarray:
        """Which primitives are certified collision-free from ``pose``, shape (P,) bool."""
        samples = compose(pose, pset.samples)
        clear = world.is_clear(samples[..., :2].reshape(-1, 2), margin, near=(pose[0], pose[1], pset.reach))
        return clear.reshape(len(pset), -1).all(axis=1)


def _pose_key(pose: np.ndarray) -> tuple[int, int, int]:
    q = np.rint(np.asarray(pose) / _POSE_RESOLUTION).astype(np.int64)
    # -pi and pi are the same heading.
    half_turn = round(np.pi / _POSE_RESOLUTION)
    yaw = int(q[2]) if int(q[2]) != half_turn else -half_turn
    return int(q[0]), int(q[1]), yaw


class _GrowingTree:
    """Growable flat arrays for the tree, plus per-node expansion bookkeeping."""

    def __init__(self, root: np.ndarray, n_primitives: int, capacity: int = 1024) -> None:
        self.n = 1
        self.poses = np.zeros((capacity, 3))
        self.parents = np.full(capacity, -1, dtype=np.int64)
        self.prims = np.full(capacity, -1, dtype=np.int64)
        self.costs = np.zeros(capacity)
        self.used = np.zeros((capacity, n_primitives), dtype=bool)
        self.free = np.zeros((capacity, n_primitives), dtype=bool)
        self.checked = np.zeros(capacity, dtype=bool)
        # Added to the squared distance in the nearest search: inf removes a node from it.
        self.penalty = np.zeros(capacity)
        self.poses[0] = root

    def _grow(self) -> None:
        for name in ("poses", "parents", "prims", "costs", "used", "free", "checked", "penalty"):
            arr = getattr(self, name)
            bigger = np.zeros((2 * len(arr), *arr.shape[1:]), dtype=arr.dtype)
            bigger[: len(arr)] = arr
            setattr(self, name, bigger)

    def add(self, pose: np.ndarray, parent: int, primitive: int, cost: float) -> int:
        if self.n == len(self.poses):
            self._grow()
        i = self.n
        self.poses[i] = pose
        self.parents[i] = parent
        self.prims[i] = primitive
        self.costs[i] = self.costs[parent] + cost
        self.n += 1
        return i

    def nearest(self, x: float, y: float) -> int:
        n = self.n
        d = (self.poses[:n, 0] - x) ** 2 + (self.poses[:n, 1] - y) ** 2 + self.penalty[:n]
        i = int(np.argmin(d))
        return i if np.isfinite(d[i]) else -1

    def free_mask(self, node: int) -> np.ndarray | None:
        return self.free[node] if self.checked[node] else None

    def set_free(self, node: int, free: np.ndarray) -> None:
        self.free[node] = free
        self.checked[node] = True

    def retire(self, node: int) -> None:
        self.penalty[node] = np.inf

    def freeze(self) -> Tree:
        n = self.n
        return Tree(
            self.poses[:n].copy(),
            self.parents[:n].copy(),
            self.prims[:n].copy(),
            self.costs[:n].copy(),
        )
