"""The report's summaries: per experiment, per planner and per problem, grouped from run records."""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .report_numbers import (
    _budget,
    _finite,
    _quartiles,
    _seconds,
    _times_note,
    _timing,
    cost_at,
    first_path_time,
    outcome,
    quantile,
)

# --- summaries ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class CostAt:
    """Best costs at one time: quantiles over the ``n`` runs with a valid path by then."""

    time: float
    n: int
    p25: float | None
    median: float | None
    p75: float | None


@dataclass(frozen=True)
class PlannerSummary:
    """One planner's runs in one experiment (or one problem of it).

    Attributes
    ----------
    label, name : str
        The config's label and the planner run.
    anytime : bool
        Its runs improve their path (a record says anytime, or has a trace).
    budgets : tuple of str
        Its budgets, as text (``"1 s"``, ``"3000 iterations"``).
    runs, successes, invalid, failed, no_path : int
        Runs, and what they came to (see :func:`outcome`); the last four add up to ``runs``.
    statuses : dict
        Runs per record status.
    first_time : tuple of float
        p25, median and p75 of the time to the first valid path over all runs (``inverted_cdf``
        quantiles, a run without one counting as ``inf``): when a quarter, half, three quarters
        of the runs had a valid path.
    success_times : tuple of float
        The successful runs' times to their first path, sorted.
    cost_at : tuple of CostAt
        At each report time.
    final_cost : tuple of float, or None
        p25, median and p75 of the successful runs' final costs.
    iterations : float or None
        Median iterations over the runs that report them.
    """

    label: str
    name: str
    anytime: bool
    budgets: tuple[str, ...]
    runs: int
    successes: int
    invalid: int
    failed: int
    no_path: int
    statuses: dict[str, int]
    first_time: tuple[float, float, float]
    success_times: tuple[float, ...]
    cost_at: tuple[CostAt, ...]
    final_cost: tuple[float, float, float] | None
    iterations: float | None

    @property
    def success_rate(self) -> float:
        return self.successes / self.runs if self.runs else 0.0


@dataclass(frozen=True)
class ExperimentSummary:
    """One experiment: its planners over every problem and seed, and per problem.

    Attributes
    ----------
    experiment : str
        ``"map/set"``.
    problems : tuple of str
        Its problems, in natural order (``maze#2`` before ``maze#10``).
    seeds : int
        Distinct seeds among its runs.
    runs : int
    horizon : float
        Seconds its figures span: the largest time limit, or the longest run without one.
    planners : tuple of PlannerSummary
        Over all its problems.
    per_problem : tuple of (str, tuple of PlannerSummary)
        The same per problem (the report shows them when there are several problems).
    """

    experiment: str
    problems: tuple[str, ...]
    seeds: int
    runs: int
    horizon: float
    planners: tuple[PlannerSummary, ...]
    per_problem: tuple[tuple[str, tuple[PlannerSummary, ...]], ...]


def _natural(text: str) -> tuple:
    """Sort key putting ``maze#2`` before ``maze#10``."""
    parts = re.split(r"(\d+)", text)
    return tuple(int(p) if k % 2 else p.lower() for k, p in enumerate(parts)), text


def _spec(record: Mapping[str, Any]) -> Mapping[str, Any]:
    return record.get("spec") or {}


def _experiment(record: Mapping[str, Any]) -> str:
    spec = _spec(record)
    if spec.get("experiment"):
        return str(spec["experiment"])
    m = (spec.get("map") or {}).get("label", "?")
    s = (spec.get("primitives") or {}).get("label", "?")
    return f"{m}/{s}"


def _problem(record: Mapping[str, Any]) -> str:
    spec = _spec(record)
    return str(spec.get("problem") or (spec.get("map") or {}).get("label") or "?")


def _planner(record: Mapping[str, Any]) -> tuple[str, str]:
    p = _spec(record).get("planner") or {}
    name = str(p.get("name") or p.get("label") or "?")
    return str(p.get("label") or name), name


def _planner_order(label: str, name: str) -> tuple:
    """mprrt's planners in registry order, then the others (OMPL's) by name; then by label."""
    from ..planning.registry import REGISTRY

    names = list(REGISTRY)
    if name in names:
        return 0, names.index(name), "", _natural(label)
    return 1, 0, name, _natural(label)


def _budget_text(budget: Mapping[str, Any]) -> str:
    parts = []
    if _finite(budget.get("time_limit")) is not None:
        parts.append(f"{_seconds(budget['time_limit'])} s")
    if budget.get("max_iterations") is not None:
        parts.append(f"{budget['max_iterations']} iterations")
    return " and ".join(parts) or "none"


def _summarise_planner(label: str, name: str, runs: Sequence[Mapping[str, Any]], times: Sequence[float]):
    kinds = Counter(outcome(r) for r in runs)
    firsts = [first_path_time(r) for r in runs]
    successes = [r for r in runs if outcome(r) == "success"]
    costs = [c for c in (_finite(r.get("cost")) for r in successes) if c is not None]
    iterations = [i for i in (_finite(r.get("iterations")) for r in runs) if i is not None]
    at = []
    for t in times:
        found = [c for c in (cost_at(r, t) for r in successes) if c is not None]
        q = _quartiles(found) or (None, None, None)
        at.append(CostAt(float(t), len(found), *q))
    budgets = sorted({_budget_text(_budget(r)) for r in runs})
    anytime = any(r.get("anytime") is True or (r.get("trace") or {}).get("cost") for r in runs)
    return PlannerSummary(
        label=label, name=name, anytime=bool(anytime), budgets=tuple(budgets), runs=len(runs),
        successes=kinds["success"], invalid=kinds["invalid"], failed=kinds["failed"],
        no_path=kinds["no_path"],
        statuses=dict(sorted(Counter(str(r.get("status")) for r in runs).items())),
        first_time=_quartiles(firsts, "inverted_cdf"),  # type: ignore[arg-type]
        success_times=tuple(sorted(t for t in firsts if math.isfinite(t))),
        cost_at=tuple(at), final_cost=_quartiles(costs),
        iterations=quantile(iterations, 0.5),
    )  # fmt: skip


def _by_planner(records: Sequence[Mapping[str, Any]]) -> list[tuple[str, str, list]]:
    groups: dict[str, list] = {}
    names: dict[str, str] = {}
    for r in records:
        label, name = _planner(r)
        groups.setdefault(label, []).append(r)
        names.setdefault(label, name)
    order = sorted(groups, key=lambda label: _planner_order(label, names[label]))
    return [(label, names[label], groups[label]) for label in order]


def _horizon(records: Sequence[Mapping[str, Any]]) -> float:
    ends = []
    for r in records:
        limit = _finite(_budget(r).get("time_limit"))
        if limit is not None:
            ends.append(limit)
        else:
            t = _finite(_timing(r).get("time_s"))
            if t is not None:
                ends.append(t)
    return max([e for e in ends if e > 0] or [1.0])


def _sorted_records(records: Iterable[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    # The caller's order (a sweep's completion order) must not change the report.
    return sorted(records, key=lambda r: str(r.get("key", "")))


def summarise(
    records: Iterable[Mapping[str, Any]], times: Sequence[float] | None = None
) -> list[ExperimentSummary]:
    """The report's numbers: one summary per experiment, in natural order of their names.

    Parameters
    ----------
    records : iterable of dict
        Run records (:mod:`mprrt.bench.runner`).
    times : sequence of float, optional
        Seconds at which to give costs; default :func:`default_times` of all the records.

    Returns
    -------
    list of ExperimentSummary
    """
    records = _sorted_records(records)
    times = _times_note(records, times)[0]
    experiments: dict[str, list] = {}
    for r in records:
        experiments.setdefault(_experiment(r), []).append(r)
    out = []
    for exp in sorted(experiments, key=_natural):
        runs = experiments[exp]
        planners = tuple(_summarise_planner(label, name, rs, times) for label, name, rs in _by_planner(runs))
        problems: dict[str, list] = {}
        for r in runs:
            problems.setdefault(_problem(r), []).append(r)
        names = sorted(problems, key=_natural)
        per_problem = tuple(
            (
                p,
                tuple(
                    _summarise_planner(label, name, rs, times) for label, name, rs in _by_planner(problems[p])
                ),
            )
            for p in names
        )
        seeds = {repr(_spec(r).get("seed")) for r in runs}
        out.append(
            ExperimentSummary(exp, tuple(names), len(seeds), len(runs), _horizon(runs), planners, per_problem)
        )
    return out
