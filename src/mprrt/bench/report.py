"""``REPORT.md`` and its figures: a sweep's results per experiment and planner, from its records alone.

An experiment is one map with one primitive set (``spec.experiment``, ``"map/set"``); its table
has a row per planner over every problem and seed of it, and an experiment with several
problems (a scenario file's) gets a second, compact table per problem. The numbers:

* a run **succeeds** when it found a path and the independent validator accepts it; a path the
  validator rejects is counted apart, loudly (it is a planner's bug, not bad luck);
* **failed** runs are errors, timeouts and crashed workers; the rest found no path;
* **time to first path**: the times by which a quarter, half and three quarters of *all* the
  runs had a valid path (quantiles of the inverted empirical distribution, a run without a
  valid path counting as never, ``+inf``): a planner that fails often cannot look fast, and
  the numbers are read off the success-against-time curve;
* **cost at t**: the best cost found by ``t`` seconds, quantiles over the runs that have a valid
  path by then (and how many those are). An anytime run's best cost comes from its trace of
  improvements; a one-shot run's path counts from the time it returned.

The default report times are 10 %, 50 % and 100 % of the largest time limit of the records;
when every budget is iterations, the 25 %, 50 % and 100 % quantiles of the runs' times.

Nothing here depends on anything but the records (no clock, no host), so the same records give
the same report, byte for byte.
"""

from __future__ import annotations

import hashlib
import math
import os
import re
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import Any

from .._atomic import atomic_write_text
from ..errors import InvalidInputError
from .runner import FAILED_STATUSES

__all__ = [
    "REPORT_FILE",
    "CostAt",
    "ExperimentSummary",
    "PlannerSummary",
    "cost_at",
    "default_times",
    "first_path_time",
    "outcome",
    "quantile",
    "safe_name",
    "summarise",
    "write_report",
]

REPORT_FILE = "REPORT.md"
FIGURES_DIR = "figures"
#: Figure size (inches) and resolution: 768 x 480 pixels.
FIGURE_SIZE = (6.4, 4.0)
FIGURE_DPI = 120
#: Most time points a cost-against-time curve is evaluated at (all its steps, up to this many).
_MAX_CURVE_POINTS = 600
#: Failed or invalid runs listed one by one under an experiment (the rest are counted).
_MAX_LISTED = 10


# --- one run ------------------------------------------------------------------------------------


def _finite(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


def _timing(record: Mapping[str, Any]) -> Mapping[str, Any]:
    return record.get("timing") or {}


def outcome(record: Mapping[str, Any]) -> str:
    """What a run came to: ``"success"``, ``"invalid"``, ``"failed"`` or ``"no_path"``.

    ``"invalid"`` is a path found that the validator did not accept; ``"failed"`` an error, a
    timeout or a crashed worker.
    """
    if record.get("status") in FAILED_STATUSES:
        return "failed"
    if record.get("found"):
        return "success" if record.get("valid") is True else "invalid"
    return "no_path"


def _steps(record: Mapping[str, Any]) -> tuple[list[float], list[float]]:
    """A successful run's best cost as a step function: ``(times, costs)``, the cost from each time.

    An anytime run's steps are its trace; its final cost holds from the time it stopped (the
    record's cost, which the trace's last cost matches up to rounding). A run without a trace
    has its one path from the time it returned. Empty for a run without a valid path.
    """
    if outcome(record) != "success":
        return [], []
    timing = _timing(record)
    final = _finite(record.get("cost"))
    end = _finite(timing.get("time_s"))
    trace = record.get("trace") or {}
    trace_times, trace_costs = timing.get("trace_time_s"), trace.get("cost")
    steps: list[tuple[float, float]] = []
    if (
        isinstance(trace_times, list)
        and isinstance(trace_costs, list)
        and len(trace_times) == len(trace_costs)
    ):
        for t, c in zip(trace_times, trace_costs, strict=True):
            t, c = _finite(t), _finite(c)
            if t is not None and c is not None:
                steps.append((t, c))
    if steps:
        if end is not None and final is not None:
            steps.append((max(end, max(t for t, _ in steps)), final))
    else:
        at = end if end is not None else _finite(timing.get("first_time_s"))
        if at is not None and final is not None:
            steps.append((at, final))
    steps.sort(key=lambda s: s[0])  # stable: equal times keep their order, the later cost wins
    return [t for t, _ in steps], [c for _, c in steps]


def cost_at(record: Mapping[str, Any], t: float) -> float | None:
    """The best cost a run had found by ``t`` seconds; None without a valid path by then.

    Examples
    --------
    >>> r = {"status": "found", "found": True, "valid": True, "cost": 30.0,
    ...      "trace": {"iteration": [5, 90], "cost": [40.0, 30.0]},
    ...      "timing": {"time_s": 1.0, "first_time_s": 0.1, "trace_time_s": [0.1, 0.5]}}
    >>> cost_at(r, 0.05), cost_at(r, 0.2), cost_at(r, 0.5), cost_at(r, 2.0)
    (None, 40.0, 30.0, 30.0)
    """
    times, costs = _steps(record)
    best = None
    for time_s, c in zip(times, costs, strict=True):
        if time_s > t:
            break
        best = c
    return best


def first_path_time(record: Mapping[str, Any]) -> float:
    """Seconds to a run's first valid path; ``inf`` for a run without one (or with no time recorded)."""
    if outcome(record) != "success":
        return math.inf
    first = _finite(_timing(record).get("first_time_s"))
    if first is not None:
        return first
    times, _ = _steps(record)
    return times[0] if times else math.inf


# --- numbers ------------------------------------------------------------------------------------


def quantile(values: Iterable[float], q: float, *, method: str = "linear") -> float | None:
    """The ``q`` quantile of ``values``, as numpy's ``method`` of the same name computes it.

    ``"linear"`` interpolates between order statistics (numpy's default; used for costs);
    ``"inverted_cdf"`` is the smallest value with at least a share ``q`` of the values at or
    below it (used for times to the first path: the time by which that share of the runs had
    one, as the success curve shows). Values may hold ``+inf`` (a run that never got there): a
    quantile that needs one is ``inf``. None for no values.

    Examples
    --------
    >>> quantile([4.0, 1.0, 3.0, 2.0], 0.5), quantile([1.0, 2.0, math.inf, math.inf], 0.25)
    (2.5, 1.75)
    >>> quantile([1.0, 2.0, math.inf, math.inf], 0.5), quantile([], 0.5) is None
    (inf, True)
    >>> [quantile(v, 0.5, method="inverted_cdf") for v in ([4.0, 1.0, 3.0, 2.0], [1.0, math.inf])]
    [2.0, 1.0]
    """
    v = sorted(values)
    if not v:
        return None
    if method == "inverted_cdf":
        return float(v[max(math.ceil(len(v) * q - 1e-9) - 1, 0)])
    if method != "linear":
        raise ValueError(f"unknown quantile method {method!r}: linear or inverted_cdf")
    h = (len(v) - 1) * q
    lo = math.floor(h)
    frac = h - lo
    if frac == 0 or lo + 1 >= len(v):
        return float(v[lo])
    a, b = v[lo], v[lo + 1]
    if math.isinf(b):
        return math.inf
    return float(a + (b - a) * frac)


def _quartiles(values: Sequence[float], method: str = "linear") -> tuple[float, float, float] | None:
    if not values:
        return None
    return tuple(quantile(values, q, method=method) for q in (0.25, 0.5, 0.75))  # type: ignore[return-value]


def _round_up(x: float) -> float:
    """``x`` rounded up to three significant digits (a tidy time that still covers ``x``)."""
    if x <= 0:
        return x
    step = 10.0 ** (math.floor(math.log10(x)) - 2)
    return float(f"{math.ceil(x / step - 1e-9) * step:.3g}")


def _budget(record: Mapping[str, Any]) -> Mapping[str, Any]:
    return (record.get("spec") or {}).get("budget") or {}


def default_times(records: Iterable[Mapping[str, Any]]) -> list[float]:
    """The report's times when none are given (see the module's docstring); ``[]`` if no run has a time."""
    records = list(records)
    limits = [t for t in (_finite(_budget(r).get("time_limit")) for r in records) if t is not None and t > 0]
    if limits:
        largest = max(limits)
        return sorted({_round_up(f * largest) for f in (0.1, 0.5, 1.0)})
    times = [t for t in (_finite(_timing(r).get("time_s")) for r in records) if t is not None and t > 0]
    if not times:
        return []
    return sorted({_round_up(quantile(times, q)) for q in (0.25, 0.5, 1.0)})  # type: ignore[arg-type]


def _times_note(
    records: Sequence[Mapping[str, Any]], times: Sequence[float] | None
) -> tuple[list[float], str]:
    if times is not None:
        checked = []
        for i, t in enumerate(times):
            if _finite(t) is None or t <= 0:
                raise InvalidInputError(
                    f"report times[{i}]: expected a finite number of seconds above 0, got {t!r}"
                )
            checked.append(float(t))
        return sorted(set(checked)), "as asked for" if checked else "none was asked for"
    limits = [t for t in (_finite(_budget(r).get("time_limit")) for r in records) if t is not None and t > 0]
    chosen = default_times(records)
    if limits:
        return chosen, f"10 %, 50 % and 100 % of the largest time limit, {_seconds(max(limits))} s"
    if chosen:
        return chosen, "the quartiles and the largest of the runs' times, as every budget is iterations"
    return chosen, ""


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


def _seconds(x: float) -> str:
    return f"{x:.3g}"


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


# --- Markdown -----------------------------------------------------------------------------------


def _md(text: Any) -> str:
    """Text for a Markdown table cell or line: no pipes breaking the table, no stray markup."""
    text = " ".join(str(text).split())
    return re.sub(r"([\\|*`<>\[\]])", r"\\\1", text)


def _code(text: Any, limit: int = 200) -> str:
    text = " ".join(str(text).split()).replace("`", "'")
    if len(text) > limit:
        text = text[: limit - 1] + "…"
    return f"`{text}`"


def _cost(x: float | None) -> str:
    if x is None:
        return "—"
    if math.isinf(x):
        return "∞"
    return f"{x:.0f}" if abs(x) >= 1000 else f"{x:.4g}"


def _time(x: float | None) -> str:
    if x is None:
        return "—"
    return "∞" if math.isinf(x) else _seconds(x)


def _spread(q: Sequence[float | None] | None, fmt) -> str:
    if q is None or q[1] is None:
        return "—"
    return f"{fmt(q[1])} [{fmt(q[0])}, {fmt(q[2])}]"


def _count(n: int, loud: bool = False) -> str:
    if n and loud:
        return f"**⚠ {n}**"
    return str(n)


def _success(p: PlannerSummary) -> str:
    return f"{p.successes}/{p.runs} ({100 * p.success_rate:.0f} %)"


def _main_table(exp: ExperimentSummary, times: Sequence[float]) -> list[str]:
    head = ["planner", "runs", "success", "invalid", "failed", "first path (s)"]
    head += [f"cost @ {_seconds(t)} s" for t in times]
    head += ["final cost", "iterations"]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(["---"] + ["--:"] * (len(head) - 1)) + "|"]
    for p in exp.planners:
        cells = [_md(p.label), str(p.runs), _success(p), _count(p.invalid, loud=True), _count(p.failed)]
        cells.append(_spread(p.first_time, _time))
        for c in p.cost_at:
            cells.append(f"{_spread((c.p25, c.median, c.p75), _cost)} n={c.n}" if c.n else "— n=0")
        cells.append(_spread(p.final_cost, _cost))
        cells.append("—" if p.iterations is None else f"{p.iterations:.6g}")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _problem_table(exp: ExperimentSummary) -> list[str]:
    labels = [p.label for p in exp.planners]
    lines = [
        "| problem | " + " | ".join(_md(label) for label in labels) + " |",
        "|---|" + "|".join(["--:"] * len(labels)) + "|",
    ]
    for problem, planners in exp.per_problem:
        by_label = {p.label: p for p in planners}
        cells = [_md(problem)]
        for label in labels:
            p = by_label.get(label)
            if p is None:
                cells.append("")
                continue
            median = None if p.final_cost is None else p.final_cost[1]
            cell = f"{p.successes}/{p.runs} · {_cost(median)}"
            cells.append(cell + (f" · **⚠ {p.invalid} invalid**" if p.invalid else ""))
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _problem_lines(runs: Sequence[Mapping[str, Any]]) -> list[str]:
    """The failed and invalid runs of an experiment: grouped failures, then each invalid path."""
    lines = []
    invalid = [r for r in runs if outcome(r) == "invalid"]
    failed = [r for r in runs if outcome(r) == "failed"]
    for r in invalid[:_MAX_LISTED]:
        label, _ = _planner(r)
        why = (r.get("problems") or ["the validator gave no reason"])[0]
        lines.append(
            f"- **invalid path**: {_md(label)}, {_md(_problem(r))}, seed {_md(_spec(r).get('seed'))} "
            f"(run {_code(r.get('key'))}): {_code(why)}"
        )
    if len(invalid) > _MAX_LISTED:
        lines.append(f"- … and {len(invalid) - _MAX_LISTED} more invalid paths")
    groups = Counter(
        (_planner(r)[0], str(r.get("status")), str(r.get("error") or "no message")) for r in failed
    )
    ordered = sorted(groups.items(), key=lambda kv: (-kv[1], kv[0]))
    for (label, status, error), n in ordered[:_MAX_LISTED]:
        lines.append(f"- {_md(label)}: {n} {status}: {_code(error)}")
    if len(ordered) > _MAX_LISTED:
        rest = sum(n for _, n in ordered[_MAX_LISTED:])
        lines.append(f"- … and {rest} more failed runs")
    return lines


_READING = (
    "**How to read this.** A table has one row per planner, over every problem and seed of its experiment "
    "(a map with a primitive set). A run *succeeds* when it finds a path that the independent validator "
    "accepts; *invalid* counts paths found and rejected by the validator (a planner bug: look at those "
    "runs), *failed* counts errors, timeouts and crashed workers, and the other runs found no path. "
    "Spreads are median [p25, p75]. *First path* gives the times by which half [a quarter, three quarters] "
    "of all the runs had a valid path, as the success figure shows; ∞: that many never did. *Cost @ t* is "
    "the best cost found by t seconds (from an anytime planner's trace; a one-shot planner's path counts "
    "once it returned) over the n runs with a valid path by then; *final cost* is over the successful runs."
)


def _header(records: Sequence[Mapping[str, Any]], exps: Sequence[ExperimentSummary], note: str,
            times: Sequence[float], malformed: int = 0) -> list[str]:  # fmt: skip
    from .. import __version__

    planners = {_planner(r) for r in records}
    problems = {(_experiment(r).split("/")[0], _problem(r)) for r in records}
    seeds = {repr(_spec(r).get("seed")) for r in records}
    finished = sorted(str(f) for f in (_timing(r).get("finished") for r in records) if f)
    hosts = Counter(str(h) for h in (_timing(r).get("host") for r in records) if h)
    plural = lambda n, word: f"{n} {word}{'' if n == 1 else 's'}"  # noqa: E731
    lines = [
        "# Benchmark report",
        "",
        f"Written by mprrt {__version__} from {plural(len(records), 'run record')} (`runs.jsonl`): "
        f"{plural(len(exps), 'experiment')}, {plural(len(problems), 'problem')}, "
        f"{plural(len(planners), 'planner')}, {plural(len(seeds), 'seed')}.",
    ]
    if finished:
        span = finished[0] if finished[0] == finished[-1] else f"{finished[0]} to {finished[-1]}"
        lines.append(f"Runs finished {span}.")
    if hosts:
        shown = [f"{_md(h)} ({n})" for h, n in sorted(hosts.items())[:8]]
        more = f" and {len(hosts) - 8} more" if len(hosts) > 8 else ""
        lines.append(f"Hosts (runs): {', '.join(shown)}{more}.")
    statuses = Counter(str(r.get("status")) for r in records)
    lines.append("Statuses: " + ", ".join(f"{s} {n}" for s, n in sorted(statuses.items())) + ".")
    if times:
        lines.append(f"Costs are given at t = {', '.join(_seconds(t) for t in times)} s ({note}).")
    else:
        lines.append(f"Costs are given at no time ({note or 'no run recorded one'}).")
    if malformed:
        lines += [
            "",
            f"> **⚠ {plural(malformed, 'line')} of `runs.jsonl` {'was' if malformed == 1 else 'were'} skipped:** "
            f"{'it is' if malformed == 1 else 'they are'} not valid run records (the command's warnings name "
            "the lines and what is wrong). They are left in the file, and counted in no table.",
        ]
    invalid = sum(p.invalid for e in exps for p in e.planners)
    if invalid:
        lines += [
            "",
            f"> **⚠ {plural(invalid, 'run')} found a path that the validator rejects.** A planner returned a "
            "path that collides or misses the goal: see *Failed runs and invalid paths* under its experiment.",
        ]
    overran = [r for r in records if (r.get("timing") or {}).get("overran")]
    if overran:
        worst = max(overran, key=_overrun)
        took, limit = _finite(_timing(worst).get("time_s")), _finite(_budget(worst).get("time_limit"))
        which = f"run {_code(worst.get('key'))}"
        if took is not None and limit is not None:
            which += f", took {took:.3g} s of {limit:g}"
        lines += [
            "",
            f"> **⚠ {plural(len(overran), 'run')} planned far past the time limit** (more than 1.5 times it "
            f"plus 1 s; the worst, {which}): their times say more about the machine than the planner.",
        ]
    lines += ["", _READING, ""]
    return lines


def _overrun(record: Mapping[str, Any]) -> float:
    """How many times its time limit a run planned (0 if it does not say both)."""
    took, limit = _finite(_timing(record).get("time_s")), _finite(_budget(record).get("time_limit"))
    return took / limit if took is not None and limit is not None and limit > 0 else 0.0


def _planners_table(records: Sequence[Mapping[str, Any]]) -> list[str]:
    rows: dict[tuple, set] = {}
    for r in records:
        p = _spec(r).get("planner") or {}
        label, name = _planner(r)
        options = ", ".join(f"{k}={v}" for k, v in sorted((p.get("options") or {}).items()))
        if p.get("keep_going"):
            options = ", ".join(filter(None, [options, "keep_going"]))
        rows.setdefault((label, name, options), set()).add(_budget_text(_budget(r)))
    lines = ["## Planners", "", "| planner | runs as | options | budget |", "|---|---|---|---|"]
    for (label, name, options), budgets in sorted(
        rows.items(), key=lambda kv: _planner_order(kv[0][0], kv[0][1])
    ):
        budget = "; ".join(sorted(budgets))
        lines.append(f"| {_md(label)} | {_md(name)} | {_md(options) or '—'} | {budget} |")
    return [*lines, ""]


def _markdown(
    records, exps, figures: Mapping[str, dict[str, str]], note: str, times, malformed: int = 0
) -> str:
    lines = _header(records, exps, note, times, malformed)
    if not records:
        lines.append("No run is recorded yet.")
        return "\n".join(lines) + "\n"
    lines += _planners_table(records)
    by_exp: dict[str, list] = {}
    for r in records:
        by_exp.setdefault(_experiment(r), []).append(r)
    for exp in exps:
        lines += [f"## {_md(exp.experiment)}", ""]
        problems = exp.problems
        what = _md(problems[0]) if len(problems) == 1 else f"{len(problems)} problems"
        lines += [f"{what}, {exp.seeds} seed{'' if exp.seeds == 1 else 's'}, {exp.runs} runs.", ""]
        lines += _main_table(exp, times)
        if len(problems) > 1:
            lines += [
                "",
                "Per problem: successes/runs · median final cost of the successful runs.",
                "",
                *_problem_table(exp),
            ]
        lines.append("")
        for kind, caption in (
            ("time_to_first_path", "time to first path"),
            ("success", "success against time"),
            ("cost", "cost against time"),
        ):
            lines.append(f"![{_md(exp.experiment)}: {caption}]({figures[exp.experiment][kind]})")
        lines.append("")
        problem_lines = _problem_lines(by_exp[exp.experiment])
        if problem_lines:
            lines += ["### Failed runs and invalid paths", "", *problem_lines, ""]
    return "\n".join(lines).rstrip("\n") + "\n"


# --- figures ------------------------------------------------------------------------------------


def safe_name(text: str) -> str:
    """A file name made of ``text``: letters, digits, ``.``, ``_`` and ``-`` only.

    >>> safe_name("maze512-32-9/nav2 ackermann")
    'maze512-32-9-nav2-ackermann'
    """
    name = re.sub(r"[^A-Za-z0-9._-]+", "-", text).strip("-.")[:80]
    return name or "experiment"


def _file_names(experiments: Sequence[str]) -> dict[str, str]:
    """A distinct safe name per experiment (two may clean up alike: ``a/b`` and ``a-b``)."""
    names: dict[str, str] = {}
    taken: set[str] = set()
    for exp in experiments:
        name = safe_name(exp)
        if name in taken:
            name = f"{name}-{hashlib.sha256(exp.encode()).hexdigest()[:8]}"
        taken.add(name)
        names[exp] = name
    return names


def _colors(n: int) -> list[str]:
    from ..viz.cost import _COLORS

    return [_COLORS[k % len(_COLORS)] for k in range(n)]


def _empty_note(ax, text: str) -> None:
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="0.4")


def _plot_first_times(exp: ExperimentSummary, out: FilePath) -> FilePath:
    from ..viz.figures import _new_figure, _save_png

    fig = _new_figure(FIGURE_SIZE, FIGURE_DPI)
    ax = fig.add_subplot(1, 1, 1)
    planners = exp.planners
    colors = _colors(len(planners))
    filled = [(k, p) for k, p in enumerate(planners) if p.success_times]
    # Few runs: each drawn as a dot (no separate outlier markers); many: the box's own outliers.
    dots = max([len(p.success_times) for _, p in filled] or [0]) <= 50
    if filled:
        boxes = ax.boxplot(
            [list(p.success_times) for _, p in filled], positions=[k + 1 for k, _ in filled],
            widths=0.6, patch_artist=True, showfliers=not dots,
        )  # fmt: skip
        for box, (k, _) in zip(boxes["boxes"], filled, strict=True):
            box.set_facecolor(colors[k])
            box.set_alpha(0.6)
        for median in boxes["medians"]:
            median.set_color("black")
        for k, p in filled if dots else ():  # the runs themselves: a box of two runs says little alone
            ax.plot([k + 1] * len(p.success_times), p.success_times, "o", color="0.2", ms=3, alpha=0.7)
        every = [t for _, p in filled for t in p.success_times]
        low, high = min(every), max(every)
        if low > 0 and high / low > 30:  # a wide spread: seconds on a log scale
            ax.set_yscale("log")
    else:
        _empty_note(ax, "no valid path in any run")
    ax.set_xticks(range(1, len(planners) + 1))
    ax.set_xticklabels([f"{p.label}\n{p.successes}/{p.runs}" for p in planners], fontsize=8)
    ax.set_xlim(0.4, len(planners) + 0.6)
    ax.set_ylabel("time to first valid path (s)")
    ax.grid(True, axis="y", which="both", alpha=0.3)
    ax.set_title(f"{exp.experiment}: time to first path (successful runs)", fontsize=10)
    fig.tight_layout()
    return _save_png(fig, out, FIGURE_DPI)


def _plot_success(exp: ExperimentSummary, out: FilePath) -> FilePath:
    from ..viz.figures import _new_figure, _save_png

    fig = _new_figure(FIGURE_SIZE, FIGURE_DPI)
    ax = fig.add_subplot(1, 1, 1)
    end = max([exp.horizon] + [t for p in exp.planners for t in p.success_times])
    for p, color in zip(exp.planners, _colors(len(exp.planners)), strict=True):
        x = [0.0, *p.success_times, end]
        y = [0.0, *[(k + 1) / p.runs for k in range(len(p.success_times))]]
        y.append(y[-1])
        ax.step(x, y, where="post", color=color, lw=1.8, label=f"{p.label}: {p.successes}/{p.runs}")
    ax.set_xlim(0.0, end)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("fraction of runs with a valid path")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(f"{exp.experiment}: success against time", fontsize=10)
    fig.tight_layout()
    return _save_png(fig, out, FIGURE_DPI)


def _cost_curves(runs_by_planner, end: float):
    """Per planner: (grid, p25, median, p75, n) of best costs over all its runs at each time.

    A run without a valid path by then counts as an infinite cost, so each quantile is the cost
    that share of the runs had reached by then (infinite until enough runs have a path), and it
    never rises: a run finding its first, costly path cannot lift the median as it would over
    only the runs with a path.
    """
    import numpy as np

    steps = {label: [_steps(r) for r in runs] for label, runs in runs_by_planner}
    points = sorted({t for s in steps.values() for ts, _ in s for t in ts if t > 0} | {end})
    if len(points) > _MAX_CURVE_POINTS:
        points = sorted(set(np.geomspace(points[0], points[-1], _MAX_CURVE_POINTS).tolist()) | {end})
    grid = np.asarray(points, dtype=float)
    curves = {}
    for label, runs in steps.items():
        rows = []
        for ts, cs in runs:
            if not ts:
                rows.append(np.full(grid.size, np.inf))
                continue
            idx = np.searchsorted(np.asarray(ts), grid, side="right") - 1
            values = np.where(idx >= 0, np.asarray(cs)[np.maximum(idx, 0)], np.inf)
            rows.append(values)
        m = np.vstack(rows) if rows else np.full((0, grid.size), np.inf)
        n = np.isfinite(m).sum(axis=0)
        if not n.any():
            curves[label] = None
            continue
        # Order statistics, not interpolation: infinities take part without giving NaN.
        q = np.quantile(m, [0.25, 0.5, 0.75], axis=0, method="inverted_cdf")
        curves[label] = (grid, q[0], q[1], q[2], n)
    return curves


def _plot_cost(exp: ExperimentSummary, runs: Sequence[Mapping[str, Any]], out: FilePath) -> FilePath:
    import numpy as np

    from ..viz.figures import _new_figure, _save_png

    fig = _new_figure(FIGURE_SIZE, FIGURE_DPI)
    ax = fig.add_subplot(1, 1, 1)
    groups = {label: rs for label, _, rs in _by_planner(runs)}
    end = max([exp.horizon] + [t for r in runs for t in _steps(r)[0]])
    curves = _cost_curves([(p.label, groups[p.label]) for p in exp.planners], end)
    drawn = False
    first = end
    top = 0.0
    bands = []
    for p, color in zip(exp.planners, _colors(len(exp.planners)), strict=True):
        curve = curves.get(p.label)
        if curve is None:
            ax.plot([], [], color=color, label=f"{p.label} (no valid path)")
            continue
        grid, lo, mid, hi, _ = curve
        ok = np.isfinite(mid)
        if not ok.any():  # fewer than half of its runs ever had a path
            ax.plot([], [], color=color, label=f"{p.label} (most runs: no valid path)")
            continue
        first = min(first, float(grid[ok][0]))
        top = max(top, float(np.max(np.where(np.isfinite(hi), hi, mid)[ok])))
        if p.anytime:
            ax.step(grid[ok], mid[ok], where="post", color=color, lw=1.8, label=p.label)
            bands.append((grid[ok], lo[ok], hi[ok], color))
        else:
            ax.step(
                grid[ok], mid[ok], where="post", color=color, lw=1.4, ls="--", label=f"{p.label} (one-shot)"
            )
        drawn = True
    for grid_ok, lo, hi, color in bands:
        # Until three runs in four have a path the band's top is infinite: it reaches the frame.
        hi = np.where(np.isfinite(hi), hi, top * 1.05)
        ax.fill_between(grid_ok, lo, hi, step="post", color=color, alpha=0.2, lw=0)
    if drawn:
        ax.set_ylim(top=top * 1.05)
        ax.set_xscale("log")
        ax.set_xlim(max(first * 0.8, 1e-6), end * 1.05)
        ax.legend(fontsize=8, loc="upper right")
    else:
        _empty_note(ax, "no valid path in any run")
        ax.set_xlim(0.0, end)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("best path cost: median and p25 to p75")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(f"{exp.experiment}: best cost against time, over all runs (none yet: infinite)", fontsize=10)
    fig.tight_layout()
    return _save_png(fig, out, FIGURE_DPI)


# --- the report ---------------------------------------------------------------------------------


def write_report(
    out_dir: str | os.PathLike,
    records: Iterable[Mapping[str, Any]],
    *,
    times: Sequence[float] | None = None,
    malformed: int = 0,
) -> list[str]:
    """Write ``out_dir/REPORT.md`` and its figures in ``out_dir/figures/``, each atomically.

    Per experiment the figures are ``<name>-time_to_first_path.png`` (box plots of the
    successful runs' times), ``<name>-success.png`` (the fraction of runs with a valid path
    against time) and ``<name>-cost.png`` (the median best cost against time, with the
    interquartile band for anytime planners), ``<name>`` the experiment made a safe file name.

    Parameters
    ----------
    out_dir : path-like
        A sweep's folder.
    records : iterable of dict
        Its run records, in any order.
    times : sequence of float, optional
        Seconds at which to give costs; default :func:`default_times`.
    malformed : int
        Lines of ``runs.jsonl`` skipped as no valid run record: the report says how many.

    Returns
    -------
    list of str
        The files written, absolute: ``REPORT.md`` first, then the figures.

    Raises
    ------
    mprrt.errors.InvalidInputError
        For a time that is not a positive number of seconds.
    """
    out = FilePath(out_dir)
    records = _sorted_records(records)
    chosen, note = _times_note(records, times)
    exps = summarise(records, chosen)
    names = _file_names([e.experiment for e in exps])
    by_exp: dict[str, list] = {}
    for r in records:
        by_exp.setdefault(_experiment(r), []).append(r)
    figures: dict[str, dict[str, str]] = {}
    written: list[str] = []
    # The figures first: when REPORT.md appears, the files it links are there.
    for exp in exps:
        base = out / FIGURES_DIR
        files = {
            kind: base / f"{names[exp.experiment]}-{kind}.png"
            for kind in ("time_to_first_path", "success", "cost")
        }
        _plot_first_times(exp, files["time_to_first_path"])
        _plot_success(exp, files["success"])
        _plot_cost(exp, by_exp[exp.experiment], files["cost"])
        figures[exp.experiment] = {kind: f"{FIGURES_DIR}/{path.name}" for kind, path in files.items()}
        written += [str(path) for path in files.values()]
    report = out / REPORT_FILE
    atomic_write_text(report, _markdown(records, exps, figures, note, chosen, malformed))
    return [str(report), *written]
