"""What the optimising planners share: the search set-up (checker, primitive arrays, cost-to-go
bound) and the anytime run loop, which calls a kernel in chunks, reads the clock between chunks
and at every improvement, and keeps the cost trace."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._common import PsetArrays
from .base import Run
from .heuristic import DistanceHeuristic
from .result import CostTrace, PlanStats

__all__ = ["SearchSetup", "run_anytime", "setup_search"]


@dataclass(frozen=True, eq=False)
class SearchSetup:
    """What a search kernel needs of the problem: the checker, the primitives, the heuristic."""

    bounds: np.ndarray
    margin: float
    cf: np.ndarray
    ci: np.ndarray
    arrays: PsetArrays
    reach: float
    heuristic: DistanceHeuristic

    def kernel_args(self) -> tuple:
        """``ends, samples, counts, costs, reach, margin, cf, ci, hg, hm``, in the kernels' order."""
        a, h = self.arrays, self.heuristic
        return (
            a.ends,
            a.samples,
            a.counts,
            a.costs,
            self.reach,
            self.margin,
            self.cf,
            self.ci,
            h.values,
            h.meta,
        )


def setup_search(problem, heuristic_cell: float, stats: PlanStats) -> SearchSetup:
    """The collision index, primitive arrays and cost-to-go bound for ``problem``; the seconds
    spent on the bound go in ``stats.details["heuristic_s"]`` (0 when it was cached)."""
    index = problem.world.collision_index(problem.margin)
    cf, ci = index.packed()
    t0 = time.perf_counter()
    heuristic = DistanceHeuristic.of(problem, heuristic_cell)
    stats.details["heuristic_s"] = time.perf_counter() - t0
    return SearchSetup(index.bounds, index.margin, cf, ci, PsetArrays.of(problem.primitives),
                       problem.primitives.reach, heuristic)  # fmt: skip


def run_anytime(
    step: Callable[[int], None],
    counters: np.ndarray,
    node_costs: Callable[[], np.ndarray],
    run: Run,
    *,
    on_exhausted: Callable[[], bool] | None = None,
) -> CostTrace:
    """Call ``step(target_iteration)`` until the budget is spent or the search is exhausted.

    ``step`` runs the kernel up to the target iteration; the kernel returns early, with
    ``C_IMPROVED`` set, whenever the best path improves, so that the trace's times are exact.
    When the kernel reports exhaustion, ``on_exhausted()`` may refine the search and return True
    to go on.
    """
    from .._core import kernels

    times: list[float] = []
    iterations: list[int] = []
    costs: list[float] = []
    deadline, t0 = run.deadline, run.t0
    chunk = 1024
    while counters[kernels.C_ITER] < run.max_iterations:
        done = int(counters[kernels.C_ITER])
        before = time.perf_counter()
        step(min(run.max_iterations, done + chunk))
        now = time.perf_counter()
        if counters[kernels.C_IMPROVED]:
            times.append(now - t0)
            iterations.append(int(counters[kernels.C_ITER]))
            costs.append(float(node_costs()[counters[kernels.C_BEST]]))
        if counters[kernels.C_EXHAUSTED]:
            if on_exhausted is None or not on_exhausted():
                break
            counters[kernels.C_EXHAUSTED] = 0
        if deadline is not None and now > deadline:
            break
        ran = int(counters[kernels.C_ITER]) - done
        if ran > 0 and now > before:
            # About 10 ms a chunk: Python reads the clock often enough to keep the time limit
            # closely, and seldom enough to cost nothing.
            chunk = int(min(65536, max(256, 0.01 * ran / (now - before))))
    return CostTrace(np.array(times), np.array(iterations, dtype=np.int64), np.array(costs))
