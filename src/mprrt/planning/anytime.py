"""What the optimising planners share: the search set-up (checker, primitive arrays, cost-to-go
bound) and the anytime run, which goes through the one run loop (:meth:`Run.loop`) and keeps
the cost trace."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._common import PsetArrays
from .base import Run
from .heuristic import DistanceHeuristic
from .result import CostTrace, PlanStats, Termination

__all__ = ["UNREACHABLE", "SearchSetup", "run_anytime", "setup_search"]

#: Why a search whose cost-to-go bound is infinite at the start ran out: proven, since the bound
#: is infinite only where no free motion of the robot's disc joins the goal at all.
UNREACHABLE = (
    "every chain of primitives from the start is blocked before the goal: not even the robot's "
    "disc moving freely can reach the goal region from the start"
)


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
    start_unreachable: bool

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
    unreachable = not np.isfinite(heuristic.at(problem.start[None, :2])[0])
    return SearchSetup(index.bounds, index.margin, cf, ci, PsetArrays.of(problem.primitives),
                       problem.primitives.reach, heuristic, bool(unreachable))  # fmt: skip


def run_anytime(
    step: Callable[[int], None],
    counters: np.ndarray,
    node_costs: Callable[[], np.ndarray],
    run: Run,
    *,
    on_exhausted: Callable[[], bool] | None = None,
) -> tuple[CostTrace, Termination]:
    """Run an anytime search through :meth:`Run.loop`, recording the cost trace.

    ``step`` runs the kernel up to the target iteration; the kernel returns early, with
    ``C_IMPROVED`` set, whenever the best path improves, so that the trace's times are exact.
    When the kernel reports exhaustion, ``on_exhausted()`` may refine the search and return True
    to go on.

    Returns
    -------
    (CostTrace, Termination)
        The best cost at every improvement, and why the run ended.
    """
    from .._core import kernels

    times: list[float] = []
    iterations: list[int] = []
    costs: list[float] = []

    def improved(now: float) -> None:
        times.append(now - run.t0)
        iterations.append(int(counters[kernels.C_ITER]))
        costs.append(float(node_costs()[counters[kernels.C_BEST]]))

    termination = run.loop(
        step, counters, stop_at_goal=False, on_improved=improved, on_exhausted=on_exhausted
    )
    trace = CostTrace(np.array(times), np.array(iterations, dtype=np.int64), np.array(costs))
    return trace, termination
