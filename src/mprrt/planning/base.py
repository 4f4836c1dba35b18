"""What every planner shares: ``solve`` checks the run, compiles the core, starts the clock and
screens the start and goal, then hands over to the planner's own search; the search ends with
:meth:`Run.finish`."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ._common import check_run
from .problem import Problem
from .result import CostTrace, Path, PlanResult, PlanStats, Status, Tree

__all__ = ["Planner", "Run"]


@dataclass
class Run:
    """One call of :meth:`Planner.solve`: its budget, seed, clock and statistics."""

    max_iterations: int
    time_limit: float | None
    keep_going: bool
    seed: int
    t0: float
    stats: PlanStats

    @property
    def deadline(self) -> float | None:
        """The clock reading at which the time limit runs out (None without one)."""
        return None if self.time_limit is None else self.t0 + float(self.time_limit)

    def finish(self, problem: Problem, tree: Tree, best: int, counters: np.ndarray, *,
               trace: CostTrace | None = None, exhausted_what: str = "search") -> PlanResult:  # fmt: skip
        """The result of a search whose best goal node is ``best`` (-1 for none) in ``tree``."""
        from .._core import kernels

        stats = self.stats
        stats.iterations = int(counters[kernels.C_ITER])
        stats.nodes = len(tree)
        stats.collision_checks = int(counters[kernels.C_CHECKS])
        stats.time_s = time.perf_counter() - self.t0
        pset, goal = problem.primitives, problem.goal
        if best < 0:
            why = "no node reached the goal region within the budget"
            if counters[kernels.C_EXHAUSTED]:
                why = f"every chain of primitives from the start is blocked before the goal ({exhausted_what} exhausted)"
            return PlanResult(Status.NOT_FOUND, None, tree, stats, goal, pset, why, trace)
        chain = tree.branch(best)
        path = Path(problem.start.copy(), pset, tree.primitives[chain[1:]], tree.poses[chain])
        return PlanResult(Status.FOUND, path, tree, stats, goal, pset, "", trace)


class Planner:
    """Base of the planners. Subclasses set ``name`` and ``kernels`` (the :func:`mprrt.warmup`
    group to compile) and implement ``_search(problem, run)``."""

    name: str
    kernels: ClassVar[str]

    def solve(
        self,
        problem: Problem,
        *,
        max_iterations: int,
        time_limit: float | None = None,
        seed: int | None = 0,
        keep_going: bool = False,
    ) -> PlanResult:
        """Plan a path for ``problem`` within the budget.

        Parameters
        ----------
        problem : Problem
        max_iterations : int
            Iteration budget (samples drawn; node expansions for the lattice search), >= 1.
        time_limit : float, optional
            Wall-clock budget in seconds; whichever budget runs out first ends the run.
        seed : int, optional
            Seed of the random stream: the same seed and iteration budget give the same result.
            ``None`` draws fresh entropy and records it in the statistics.
        keep_going : bool
            For ``rrt``: use the whole budget and return the cheapest path into the goal
            region. The anytime planners always do; the lattice search stops at its cheapest.

        Returns
        -------
        PlanResult
            An invalid start or goal is a status, as is finding no path.
        """
        seed = check_run(time_limit, seed)
        from .._core import warmup

        warmup(self.kernels)  # compile before the clock starts: planning time never includes it
        t0 = time.perf_counter()
        stats = PlanStats(planner=self.name, seed=seed)
        status, message = problem.check()
        if status is not None:
            stats.nodes = 1
            stats.time_s = time.perf_counter() - t0
            root = Tree(problem.start[None].copy(), np.array([-1]), np.array([-1]), np.zeros(1))
            return PlanResult(Status(status), None, root, stats, problem.goal, problem.primitives, message)
        return self._search(problem, Run(max_iterations, time_limit, keep_going, seed, t0, stats))

    def _search(self, problem: Problem, run: Run) -> PlanResult:
        raise NotImplementedError
