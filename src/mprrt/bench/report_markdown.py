"""The Markdown of ``REPORT.md``: its header, the planners' table, each experiment's tables and
the list of failed runs and invalid paths."""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

from .report_numbers import _budget, _finite, _seconds, _timing, outcome
from .report_summary import (
    ExperimentSummary,
    PlannerSummary,
    _budget_text,
    _experiment,
    _planner,
    _planner_order,
    _problem,
    _spec,
)

#: Failed or invalid runs listed one by one under an experiment (the rest are counted).
_MAX_LISTED = 10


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
