"""What every planner shares: ``solve`` checks the run, compiles the core, starts the clock and
screens the start and goal, then hands over to the planner's own search. The search runs its
kernel through :meth:`Run.loop` (:mod:`~mprrt.planning.run`), the one chunked run loop, and
ends with :meth:`Run.finish`."""

from __future__ import annotations

import time
from typing import ClassVar

import numpy as np

from ..errors import InvalidInputError
from ._common import check_run
from .compilation import compile_kernels
from .options import check_options
from .problem import Problem
from .result import PlanResult, PlanStats, Status, Tree
from .run import UNBOUNDED, Run

__all__ = ["UNBOUNDED", "Planner", "Run"]


class Planner:
    """Base of the planners. Subclasses set ``name`` and ``kernels`` and implement
    ``_search(problem, run)``.

    ``kernels`` names the group of compiled kernels the planner runs (what the planner registry,
    :mod:`mprrt.planning.registry`, reports as the entry's ``kernels``); a planner without one
    compiles nothing ahead of its clock.
    """

    name: str
    kernels: ClassVar[str] = ""

    def __post_init__(self) -> None:
        check_options(self)  # each option's declared constraint (:mod:`~mprrt.planning.options`)

    def solve(
        self,
        problem: Problem,
        *,
        max_iterations: int | None,
        time_limit: float | None = None,
        seed: int | None = 0,
        keep_going: bool = False,
    ) -> PlanResult:
        """Plan a path for ``problem`` within the budget.

        Parameters
        ----------
        problem : Problem
        max_iterations : int or None
            Iteration budget (samples drawn; node expansions for the lattice search), >= 1;
            ``None`` for no cap (then give a ``time_limit``, unless the search ends by itself).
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
        if not isinstance(problem, Problem):
            raise InvalidInputError(f"problem must be a mprrt.Problem, got {type(problem).__name__}")
        max_iterations, time_limit, seed = check_run(max_iterations, time_limit, seed)
        compile_kernels(self._warmup_planners())  # before the clock starts: planning never includes it
        return self._plan(problem, max_iterations, time_limit, seed, keep_going)

    def _warmup_planners(self) -> tuple[Planner, ...]:
        """The planners whose runs on a tiny problem compile every kernel this one runs: a
        default one of its class (none for a planner without ``kernels``)."""
        return (type(self)(),) if self.kernels else ()

    def _plan(
        self,
        problem: Problem,
        max_iterations: int | None,
        time_limit: float | None,
        seed: int,
        keep_going: bool,
    ) -> PlanResult:
        """:meth:`solve` once its arguments are checked and its kernels compiled: start the
        clock, screen the start and goal, search."""
        t0 = time.perf_counter()
        stats = PlanStats(planner=self.name, seed=seed, max_iterations=max_iterations, time_limit=time_limit)
        status, message = problem.check()
        if status is not None:
            stats.nodes = 1
            stats.time_s = time.perf_counter() - t0
            root = Tree(problem.start[None].copy(), np.array([-1]), np.array([-1]), np.zeros(1))
            return PlanResult(Status(status), None, root, stats, problem, message)
        return self._search(problem, Run(max_iterations, time_limit, keep_going, seed, t0, stats))

    def _search(self, problem: Problem, run: Run) -> PlanResult:
        raise NotImplementedError
