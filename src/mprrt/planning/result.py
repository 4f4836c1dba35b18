"""What planners return: a status, the path, the tree as arrays, and statistics."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidInputError
from ..primitives import PrimitiveSet
from ..robot import Robot
from ..se2 import compose
from ..world import World
from .cost import CostModel
from .problem import Goal, Problem

__all__ = ["CostTrace", "Path", "PlanResult", "PlanStats", "Status", "Termination", "Tree"]


class _Word(str, enum.Enum):
    """A string enum that prints as its value (``found``, not ``Status.FOUND``)."""

    def __str__(self) -> str:
        return self.value


class Status(_Word):
    """Outcome of a planning run. Failing to find a path is a status, never an exception."""

    FOUND = "found"
    NOT_FOUND = "not_found"
    INVALID_START = "invalid_start"
    INVALID_GOAL = "invalid_goal"


class Termination(_Word):
    """Why a planning run ended.

    - ``GOAL``: a planner that stops at its first path (``rrt``, ``rrt-faithful``, ``lattice``)
      reached the goal region.
    - ``TIME``: the time limit ran out.
    - ``ITERATIONS``: the iteration budget ran out.
    - ``EXHAUSTED``: the search had nothing left to try. What that proves depends on the planner;
      the result's ``message`` says.
    - ``CONVERGED``: an anytime planner holds a path and has nothing left to try that could
      improve it (``sst`` at its smallest radii, ``ao-rrt`` when its cost bound prunes every
      node).
    """

    GOAL = "goal"
    TIME = "time"
    ITERATIONS = "iterations"
    EXHAUSTED = "exhausted"
    CONVERGED = "converged"


@dataclass(frozen=True, eq=False)
class Tree:
    """A search tree as flat arrays. The roots are the nodes whose parent is -1: node 0 alone
    (the start) for a start with a heading; with a free start heading the first K nodes, one
    per candidate heading (:attr:`Problem.start_poses`; for ``lattice``, one per heading bin).

    Attributes
    ----------
    poses : numpy.ndarray, shape (N, 3)
    parents : numpy.ndarray of int, shape (N,)
    primitives : numpy.ndarray of int, shape (N,)
        Index of the primitive that reached each node from its parent (-1 for the root).
    costs : numpy.ndarray, shape (N,)
        Cost from the node's root.
    """

    poses: np.ndarray
    parents: np.ndarray
    primitives: np.ndarray
    costs: np.ndarray

    def __len__(self) -> int:
        return len(self.poses)

    def branch(self, node: int) -> list[int]:
        """Node indices from ``node``'s root to ``node``, inclusive."""
        chain = []
        while node >= 0:
            chain.append(int(node))
            node = int(self.parents[node])
        return chain[::-1]

    def edge_samples(self, primitives: PrimitiveSet) -> list[np.ndarray]:
        """World-frame sample polylines of every edge (parent pose first), for drawing: one per
        node that is not a root, in node order."""
        nodes = np.flatnonzero(self.parents >= 0)
        used = self.primitives[nodes]
        out: list[np.ndarray] = [None] * len(nodes)  # type: ignore[list-item]
        # One composition per primitive for all the edges it made (a tree may have a million).
        for p in np.unique(used):
            rows = np.flatnonzero(used == p)
            parents = self.poses[self.parents[nodes[rows]]]
            local = primitives.samples[p, : primitives.counts[p]]
            edges = np.concatenate([parents[:, None], compose(parents[:, None], local[None])], axis=1)
            for row, edge in zip(rows.tolist(), edges, strict=True):
                out[row] = edge
        return out


@dataclass(frozen=True, eq=False)
class Path:
    """A chain of primitives from a start pose.

    Attributes
    ----------
    start : numpy.ndarray, shape (3,)
        Where the chain starts. A planned path starts at its tree root: the problem's start,
        or with a free start heading the candidate heading its chain goes back to.
    primitive_set : PrimitiveSet
    indices : numpy.ndarray of int, shape (K,)
        Primitive index of each segment, in order.
    nodes : numpy.ndarray, shape (K + 1, 3)
        Poses at the segment boundaries: the start, then each segment's end.
    cost_model : CostModel
        How the problem the path solves prices it (:attr:`mprrt.Problem.cost_model`).
    """

    start: np.ndarray
    primitive_set: PrimitiveSet
    indices: np.ndarray
    nodes: np.ndarray
    cost_model: CostModel = field(default_factory=CostModel)

    @classmethod
    def from_indices(
        cls,
        start: np.ndarray,
        primitive_set: PrimitiveSet,
        indices,
        *,
        cost_model: CostModel | None = None,
    ) -> Path:
        """Chain ``indices`` from ``start`` by composing each primitive's end pose."""
        start = np.asarray(start, dtype=np.float64)
        idx = np.asarray(indices, dtype=np.int64).reshape(-1)
        nodes = [start]
        for i in idx:
            nodes.append(compose(nodes[-1], primitive_set.ends[i]))
        return cls(start, primitive_set, idx, np.array(nodes).reshape(-1, 3), cost_model or CostModel())

    def __len__(self) -> int:
        return len(self.indices)

    @property
    def end(self) -> np.ndarray:
        """Final pose, shape (3,)."""
        return self.nodes[-1]

    @property
    def cost(self) -> float:
        """What the chain costs under its :attr:`cost_model` (:meth:`CostModel.chain_cost`):
        the primitives' costs, those driven in reverse times ``reverse_penalty``, plus
        ``gear_change_penalty`` for each change of direction between consecutive primitives."""
        return self.cost_model.chain_cost(self.primitive_set, self.indices, self.nodes)

    @property
    def reverse_penalty(self) -> float:
        """The cost model's ``reverse_penalty``."""
        return self.cost_model.reverse_penalty

    @property
    def gear_change_penalty(self) -> float:
        """The cost model's ``gear_change_penalty``."""
        return self.cost_model.gear_change_penalty

    @property
    def length(self) -> float:
        """Distance travelled by the robot's centre."""
        return float(self.primitive_set.lengths[self.indices].sum())

    def segments(self) -> list[dict]:
        """Segments as ``{"primitive", "start", "end"}`` dicts, in the path-file layout."""
        return [
            {
                "primitive": int(p),
                "start": self.nodes[k].tolist(),
                "end": self.nodes[k + 1].tolist(),
            }
            for k, p in enumerate(self.indices)
        ]

    def poses(self) -> np.ndarray:
        """The whole motion from the start, samples at most the set's spacing apart, shape (M, 3)."""
        ps = self.primitive_set
        parts = [self.start[None, :]]
        for k, p in enumerate(self.indices):
            parts.append(compose(self.nodes[k], ps.samples[p, : ps.counts[p]]))
        return np.vstack(parts)


@dataclass
class PlanStats:
    """Counters of a planning run; ``details`` holds a planner's own (e.g. SST's epochs).

    ``termination`` says why the run ended (see :class:`Termination`); it is ``None`` only
    when the run never started because the start or goal is invalid. ``max_iterations`` and
    ``time_limit`` are the budget the run had (``None``: unbounded).
    """

    planner: str
    seed: int | None
    iterations: int = 0
    nodes: int = 0
    collision_checks: int = 0
    time_s: float = 0.0
    termination: Termination | None = None
    max_iterations: int | None = None
    time_limit: float | None = None
    details: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {
            "planner": self.planner,
            "seed": self.seed,
            "iterations": self.iterations,
            "nodes": self.nodes,
            "collision_checks": self.collision_checks,
            "time_s": self.time_s,
            "termination": None if self.termination is None else self.termination.value,
            "max_iterations": self.max_iterations,
            "time_limit": self.time_limit,
            **self.details,
        }


@dataclass(frozen=True, eq=False)
class CostTrace:
    """How the best path's cost fell during an anytime run: one entry per improvement.

    Attributes
    ----------
    times : numpy.ndarray, shape (K,)
        Seconds from the start of planning (compiling excluded).
    iterations : numpy.ndarray of int, shape (K,)
    costs : numpy.ndarray, shape (K,)
        Strictly decreasing.

    Examples
    --------
    >>> t = CostTrace(np.array([0.1, 0.5]), np.array([10, 90]), np.array([40.0, 31.5]))
    >>> t.cost_at(0.05), t.cost_at(0.2), t.cost_at(9.0)
    (inf, 40.0, 31.5)
    """

    times: np.ndarray
    iterations: np.ndarray
    costs: np.ndarray

    def __len__(self) -> int:
        return len(self.costs)

    def cost_at(self, seconds: float) -> float:
        """Cost of the best path known after ``seconds`` (``inf`` before the first)."""
        k = int(np.searchsorted(self.times, seconds, side="right"))
        return float(self.costs[k - 1]) if k else float("inf")

    def to_dict(self) -> dict:
        return {
            "time_s": self.times.tolist(),
            "iteration": self.iterations.tolist(),
            "cost": self.costs.tolist(),
        }


@dataclass(eq=False)
class PlanResult:
    """A planned path with the problem it solves: what :func:`mprrt.plan` returns, and what
    :func:`mprrt.load_plan` reads a path file back into.

    The result carries its :class:`~mprrt.Problem` (world, robot, start, goal, primitive set
    and cost model), so that everything that reads a result (:func:`mprrt.save_plan`,
    :func:`mprrt.validate`, the figures and animations) takes them from it, and none of them
    can be given a different robot by mistake. A fresh plan also has the planner's tree and,
    for an anytime planner, its cost trace; a result read from a file has no tree, and the
    statistics and trace the file recorded.

    Attributes
    ----------
    status : Status
    path : Path or None
        The path found (``None`` unless ``status`` is ``FOUND``).
    tree : Tree or None
        The search tree; ``None`` for a result read from a path file.
    stats : PlanStats
    problem : Problem
        The problem the planner was given (for a path file, rebuilt from its fields).
    message : str
        Why the start or goal is invalid, or a short summary.
    trace : CostTrace or None
        For the planners that keep improving (``sst`` and ``ao-rrt``): the best cost each
        time it fell.
    compile_s : float
        Seconds :func:`mprrt.plan` spent compiling the planning core (or loading it from the
        cache) before the planner's clock started; not part of ``stats.time_s``. 0.0 when
        nothing was compiled, and for a result read from a file.

    Examples
    --------
    >>> import mprrt
    >>> world = mprrt.load_map("maze_small")
    >>> result = mprrt.plan(mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal))
    >>> result.found, result.world is world, result.robot
    (True, True, Robot.disc(0.5))
    """

    status: Status
    path: Path | None
    tree: Tree | None
    stats: PlanStats
    problem: Problem
    message: str = ""
    trace: CostTrace | None = None
    compile_s: float = 0.0

    @classmethod
    def from_path(
        cls,
        path: Path,
        problem: Problem,
        *,
        stats: PlanStats | None = None,
        trace: CostTrace | None = None,
        status: Status = Status.FOUND,
    ) -> PlanResult:
        """A path found elsewhere (read from a file, planned by another library, or made by
        hand) with the problem it solves, so that it can be validated, saved and drawn as a
        plan is. It has no tree.

        Parameters
        ----------
        path : Path
        problem : Problem
            Its world, robot, start, goal and cost model are the path's.
        stats : PlanStats, optional
            Defaults to empty statistics of no planner.
        trace : CostTrace, optional
        status : Status
            ``FOUND`` unless given.

        Returns
        -------
        PlanResult

        Examples
        --------
        >>> import mprrt
        >>> world = mprrt.World([0, 10, 0, 10])
        >>> problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), [1.0, 5.0, 0.0], [3.3, 5.0])
        >>> path = mprrt.Path.from_indices(problem.start, problem.primitives, [0, 0, 0])
        >>> mprrt.validate(mprrt.PlanResult.from_path(path, problem)).ok
        True
        """
        if not isinstance(path, Path):
            raise InvalidInputError(f"path must be an mprrt Path, got {type(path).__name__}")
        if not isinstance(problem, Problem):
            raise InvalidInputError(f"problem must be an mprrt Problem, got {type(problem).__name__}")
        stats = PlanStats(planner="", seed=None) if stats is None else stats
        return cls(Status(status), path, None, stats, problem, trace=trace)

    @property
    def world(self) -> World:
        """The problem's world."""
        return self.problem.world

    @property
    def robot(self) -> Robot:
        """The problem's robot."""
        return self.problem.robot

    @property
    def start(self) -> np.ndarray:
        """The problem's start pose, shape (3,). With a free start heading its heading is a
        placeholder, 0.0 (:attr:`Problem.start`): the path's own ``path.start`` is where it
        starts."""
        return self.problem.start

    @property
    def goal(self) -> Goal:
        """The problem's goal region."""
        return self.problem.goal

    @property
    def primitives(self) -> PrimitiveSet:
        """The set the tree's primitive indices refer to."""
        return self.problem.primitives

    @property
    def found(self) -> bool:
        """True when a path reaching the goal was found."""
        return self.status is Status.FOUND

    @property
    def termination(self) -> Termination | None:
        """Why the run ended (``None`` when the start or goal is invalid)."""
        return self.stats.termination

    def summary(self) -> str:
        """One line: status, cost, segments, iterations, nodes, time and why the run ended."""
        s = self.stats
        head = f"{self.status.value}"
        if self.path is not None:
            head += f": cost {self.path.cost:.3f}, length {self.path.length:.3f}, {len(self.path)} primitives"
        elif self.message:
            head += f": {self.message}"
        ended = "" if s.termination is None else f"; ended: {s.termination.value}"
        rounds = s.details.get("rounds")
        if rounds and self.trace is not None and len(self.trace):
            # The anytime lattice: where it started, and the bound it proved.
            eps = s.details["epsilon"]
            proved = "optimal" if eps <= 1.0 else f"within {eps:.3g} of the optimum"
            ended += (f"; first path {self.trace.times[0]:.3f} s at epsilon {rounds[0]['epsilon']:g}, "
                      f"proven {proved}")  # fmt: skip
            if "optimal_s" in s.details:
                ended += f" at {s.details['optimal_s']:.3f} s"
        seed = s.details.get("seed")
        if seed is not None:  # sst or ao-rrt started from the anytime lattice's first path
            ended += (f"; seeded by the lattice's first path, cost {seed['cost']:.3f} at {seed['time_s']:.3f} s"
                      if seed["found"] else "; the lattice found no seed path")  # fmt: skip
        return f"{head}; {s.planner}, {s.iterations} iterations, {s.nodes} nodes, {s.time_s:.3f} s{ended}"
