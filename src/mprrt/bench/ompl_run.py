"""The clock of an OMPL run: the termination condition OMPL's planners evaluate (the budget,
and the end of an anytime run's chunk), the trace of the best path's improvements, and solving
in chunks so that the trace's times are those of the improvements.
"""

from __future__ import annotations

import math
import time

import numpy as np

__all__ = ["Trace", "Watch", "solve_in_chunks"]

#: An anytime run solves in chunks of this fraction of the time so far, and at least this long.
_CHUNK_FRACTION = 0.05
_MIN_CHUNK = 0.002
_MIN_CHUNK_ITERATIONS = 20


class Watch:
    """The termination condition OMPL's planners evaluate: the budget (clock and iterations),
    and the end of the current chunk of an anytime run (:attr:`until`)."""

    def __init__(
        self, clock: float, max_iterations: int | None, counter: list[int], count_calls: bool
    ) -> None:
        self.clock = clock
        self.max_iterations = max_iterations
        self.counter = counter
        self.count_calls = count_calls  # the evaluations are the iterations (og.*)
        self.t0 = time.perf_counter()
        self.until = math.inf  # the current chunk's end: a time, and an iteration count
        self.until_iteration = math.inf
        self.stopped: str | None = None  # the budget that ran out
        self.fired = False  # the last evaluation said stop

    def __call__(self) -> bool:
        if self.count_calls:
            self.counter[0] += 1
        now = time.perf_counter()
        if self.stopped is None:
            if self.max_iterations is not None and self.counter[0] >= self.max_iterations:
                self.stopped = "iterations"
            elif now - self.t0 >= self.clock:
                self.stopped = "time"
        self.fired = self.stopped is not None or now >= self.until or self.counter[0] >= self.until_iteration
        return self.fired


class Trace:
    """Each improvement of the best exact solution: time, iteration and cost, and the best
    solution (OMPL's path object, rebuilt as an mprrt path once, at the end)."""

    def __init__(self, pdef, counter: list[int], cost_of, t0: float) -> None:
        self.pdef = pdef
        self.counter = counter
        self.cost_of = cost_of  # OMPL solution path -> its mprrt cost
        self.seen = 0
        self.t0 = t0
        self.times: list[float] = []
        self.iterations: list[int] = []
        self.costs: list[float] = []
        self.best = None

    def __call__(self) -> None:
        count = self.pdef.getSolutionCount()
        if count == self.seen:
            return
        self.seen = count
        if not self.pdef.hasExactSolution():
            return
        solution = self.pdef.getSolutionPath()
        cost = self.cost_of(solution)
        if not self.costs or cost < self.costs[-1]:
            self.times.append(time.perf_counter() - self.t0)
            self.iterations.append(self.counter[0])
            self.costs.append(cost)
            self.best = solution

    def cost_trace(self):
        from ..planning.result import CostTrace

        if not self.costs:
            return None
        return CostTrace(
            np.array(self.times), np.array(self.iterations, dtype=np.int64), np.array(self.costs)
        )


def solve_in_chunks(
    ss, condition, watch: Watch, trace: Trace, max_iterations: int | None, counter: list[int], t0: float
):
    """Solve with an optimizing planner, which publishes its best path when solve returns: in
    chunks (each goes on with the same tree), each a twentieth of the time so far, so that the
    trace's times are within 5 % of when each improvement was found. Under an iteration budget
    the chunks are of iterations instead, so that the run repeats. ``condition`` is OMPL's
    ``PlannerTerminationCondition``; returns the last status."""
    while True:
        if max_iterations is not None:
            watch.until_iteration = counter[0] + max(
                _MIN_CHUNK_ITERATIONS, math.ceil(_CHUNK_FRACTION * counter[0])
            )
        else:
            now = time.perf_counter()
            watch.until = now + max(_MIN_CHUNK, _CHUNK_FRACTION * (now - t0))
        watch.fired = False
        # A new condition each time: one that has said stop says so for ever.
        status = ss.solve(condition(watch))
        trace()
        if watch.stopped is not None or not watch.fired:  # the budget, or the planner, ended
            return status
