"""The one chunked run loop every planner's search goes through (:meth:`Run.loop`), and the
wrap-up of a search into a :class:`~mprrt.planning.result.PlanResult` (:meth:`Run.finish`)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .problem import Problem
from .result import CostTrace, Path, PlanResult, PlanStats, Status, Termination, Tree

__all__ = ["UNBOUNDED", "Run"]

#: The iteration count a run without an iteration cap stops at: more than any run can reach
#: (at a billion iterations a second it is 146 years), and still an int64 for the kernels.
UNBOUNDED = 1 << 62

# Python reads the clock between calls of the compiled kernel; each call runs as many
# iterations as take about this long, so a time limit is kept within about this much.
_CHUNK_SECONDS = 0.01
_FIRST_CHUNK = 256
_MAX_CHUNK = 65536


@dataclass
class Run:
    """One call of :meth:`Planner.solve`: its budget, seed, clock and statistics.

    ``max_iterations`` is ``None`` for a run that only the clock (or the search itself) ends.
    """

    max_iterations: int | None
    time_limit: float | None
    keep_going: bool
    seed: int
    t0: float
    stats: PlanStats

    @property
    def deadline(self) -> float | None:
        """The clock reading at which the time limit runs out (None without one)."""
        return None if self.time_limit is None else self.t0 + float(self.time_limit)

    @property
    def iteration_cap(self) -> int:
        """The iteration count the run stops at (:data:`UNBOUNDED` without a cap)."""
        return UNBOUNDED if self.max_iterations is None else self.max_iterations

    def capacity(self, rows: int = 4096) -> int:
        """How many node rows to allocate at first: ``rows``, or fewer for a tiny budget."""
        return min(self.iteration_cap + 1, rows)

    def loop(
        self,
        step: Callable[[int], None],
        counters: np.ndarray,
        *,
        stop_at_goal: bool,
        on_improved: Callable[[float], None] | None = None,
        on_exhausted: Callable[[], bool] | None = None,
    ) -> Termination:
        """Call ``step(target_iteration)`` until the run ends; return why it ended.

        ``step`` runs the kernel until ``counters[C_ITER]`` reaches the target, or earlier when
        the kernel stops (a goal, an improvement, exhaustion). The loop reads the clock before
        the first call and after every call, and sizes each call to about 10 ms of work, so a
        time limit is kept within about 10 ms, and a limit already spent (by the set-up, or
        a tiny one) stops the run before its first iteration.

        Parameters
        ----------
        step : callable
            Runs the kernel up to the given iteration count.
        counters : numpy.ndarray of int64
            The kernels' counters (``C_ITER``, ``C_BEST``, ``C_EXHAUSTED``, ``C_IMPROVED``).
        stop_at_goal : bool
            End the run as soon as a path into the goal is known.
        on_improved : callable, optional
            Called with the clock reading whenever the kernel reports a better path.
        on_exhausted : callable, optional
            Called when the kernel has nothing left to try; returning True means the search
            was refined and goes on.

        Returns
        -------
        Termination
            ``GOAL``, ``TIME``, ``ITERATIONS`` or ``EXHAUSTED`` (planners that hold a path
            they cannot improve report ``EXHAUSTED`` as ``CONVERGED`` in :meth:`finish`).
        """
        from .._core import kernels

        cap, deadline = self.iteration_cap, self.deadline
        chunk = _FIRST_CHUNK
        now = time.perf_counter()
        while True:
            if stop_at_goal and counters[kernels.C_BEST] >= 0:
                return Termination.GOAL
            if counters[kernels.C_ITER] >= cap:
                return Termination.ITERATIONS
            if deadline is not None and now >= deadline:
                return Termination.TIME
            done = int(counters[kernels.C_ITER])
            before = now
            step(min(cap, done + chunk))
            now = time.perf_counter()
            if counters[kernels.C_IMPROVED] and on_improved is not None:
                on_improved(now)
            if stop_at_goal and counters[kernels.C_BEST] >= 0:
                return Termination.GOAL
            if counters[kernels.C_EXHAUSTED]:
                if on_exhausted is None or not on_exhausted():
                    return Termination.EXHAUSTED
                counters[kernels.C_EXHAUSTED] = 0
            ran = int(counters[kernels.C_ITER]) - done
            if ran > 0 and now > before:
                chunk = int(min(_MAX_CHUNK, max(_FIRST_CHUNK, _CHUNK_SECONDS * ran / (now - before))))

    def finish(self, problem: Problem, tree: Tree, best: int, counters: np.ndarray,
               termination: Termination, *, trace: CostTrace | None = None,
               exhausted_why: str = "", converges: bool = False) -> PlanResult:  # fmt: skip
        """The result of a search whose best goal node is ``best`` (-1 for none) in ``tree``.

        Parameters
        ----------
        termination : Termination
            Why the search ended, as :meth:`loop` returned it.
        exhausted_why : str
            For a search that ran out of things to try without a path: what that proves.
        converges : bool
            The planner is an optimising one: running out of things to try while holding a
            path means it has converged (``CONVERGED`` rather than ``EXHAUSTED``).
        """
        from .._core import kernels

        stats = self.stats
        stats.iterations = int(counters[kernels.C_ITER])
        stats.nodes = len(tree)
        stats.collision_checks = int(counters[kernels.C_CHECKS])
        stats.time_s = time.perf_counter() - self.t0
        if termination is Termination.EXHAUSTED and converges and best >= 0:
            termination = Termination.CONVERGED
        stats.termination = termination
        pset = problem.primitives
        if best < 0:
            if termination is Termination.TIME:
                why = f"no node reached the goal region within the time limit of {self.time_limit:g} s"
            elif termination is Termination.ITERATIONS:
                why = f"no node reached the goal region within {self.max_iterations:,} iterations"
            else:
                why = exhausted_why or "the search ran out of states to expand before the goal"
            return PlanResult(Status.NOT_FOUND, None, tree, stats, problem, why, trace)
        # The chain goes back to its root: the start, or with a free start heading the root of
        # the candidate heading the path starts at.
        chain = tree.branch(best)
        path = Path(tree.poses[chain[0]].copy(), pset, tree.primitives[chain[1:]], tree.poses[chain],
                    problem.cost_model)  # fmt: skip
        return PlanResult(Status.FOUND, path, tree, stats, problem, "", trace)
