"""What the optimising planners share: the search set-up (checker, primitive arrays, cost-to-go
bound) and the anytime run, which goes through the one run loop (:meth:`Run.loop`) and keeps
the cost trace."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ._common import primitive_table
from .heuristic import DistanceHeuristic
from .result import CostTrace, PlanStats, Termination
from .run import Run

if TYPE_CHECKING:
    from .._core.structs import Body, CostTable, CostToGo, PrimitiveTable

__all__ = ["UNREACHABLE", "SearchSetup", "run_anytime", "setup_search"]

#: Why a search whose cost-to-go bound is infinite at the start ran out: proven, since the bound
#: is infinite only where no free motion of the robot's disc joins the goal at all.
UNREACHABLE = (
    "every chain of primitives from the start is blocked before the goal: not even the robot's "
    "disc moving freely can reach the goal region from the start"
)


@dataclass(frozen=True, eq=False)
class SearchSetup:
    """What a search kernel needs of the problem, as the kernels take it: the body of the
    validity checker, the primitive table, the cost model's table, the cost-to-go bound and
    the usable roots."""

    bounds: np.ndarray
    body: Body
    prims: PrimitiveTable
    costs: CostTable
    heuristic: DistanceHeuristic
    start_unreachable: bool
    roots: np.ndarray

    @property
    def cost_to_go(self) -> CostToGo:
        """The cost-to-go bound as the kernels take it."""
        return self.heuristic.struct


def setup_search(problem, heuristic_cell: float, stats: PlanStats) -> SearchSetup:
    """The collision index, primitive table and cost-to-go bound for ``problem``, through
    :meth:`Problem.prepare`; the seconds that took go in ``stats.details["prepare_s"]`` (near 0
    when they were prepared before), those of the bound alone in ``"heuristic_s"``."""
    index, heuristic, seconds = problem._prepare(heuristic_cell)
    stats.details["prepare_s"] = seconds["index_s"] + seconds["heuristic_s"]
    stats.details["heuristic_s"] = seconds["heuristic_s"]
    # The bound depends on the position alone, which every root of a free start heading shares.
    unreachable = not np.isfinite(heuristic.at(problem.start[None, :2])[0])
    costs = problem.cost_model.table(problem.primitives)
    return SearchSetup(index.bounds, problem.checker.body, primitive_table(problem), costs, heuristic,
                       bool(unreachable), problem.clear_roots())  # fmt: skip


def run_anytime(
    step: Callable[[int], None],
    counters: np.ndarray,
    node_costs: Callable[[], np.ndarray],
    run: Run,
    *,
    on_exhausted: Callable[[], bool] | None = None,
    seeded_at: float | None = None,
) -> tuple[CostTrace, Termination]:
    """Run an anytime search through :meth:`Run.loop`, recording the cost trace.

    ``step`` runs the kernel up to the target iteration; the kernel returns early, with
    ``C_IMPROVED`` set, whenever the best path improves, so that the trace's times are exact.
    When the kernel reports exhaustion, ``on_exhausted()`` may refine the search and return True
    to go on. A tree seeded with a path before the run (``counters[C_BEST]`` set; see
    :mod:`~mprrt.planning.seeding`) starts the trace with it, at ``seeded_at`` seconds.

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

    if seeded_at is not None and counters[kernels.C_BEST] >= 0:
        times.append(seeded_at)
        iterations.append(int(counters[kernels.C_ITER]))
        costs.append(float(node_costs()[counters[kernels.C_BEST]]))
    termination = run.loop(
        step, counters, stop_at_goal=False, on_improved=improved, on_exhausted=on_exhausted
    )
    trace = CostTrace(np.array(times), np.array(iterations, dtype=np.int64), np.array(costs))
    return trace, termination
