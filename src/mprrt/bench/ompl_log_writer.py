"""Writing a sweep's OMPL benchmark logs (``DIR/ompl/*.log``), one per experiment, from its run
records (the format is in :mod:`mprrt.bench.ompl_log`)."""

from __future__ import annotations

import contextlib
import datetime
import hashlib
import json
import math
import os
import re
from collections.abc import Iterable, Mapping
from pathlib import Path as FilePath
from typing import Any

from .. import _guard
from .._atomic import atomic_write_text
from .._inputs import open_input
from ..errors import InvalidInputError
from .ompl_log_format import _PROGRESS_PROPERTIES, _RUN_PROPERTIES, _VERSION_PREFIX, STATUSES


def write_ompl_logs(records: Iterable[Mapping[str, Any]], folder: str | os.PathLike) -> list[str]:
    """Write one OMPL benchmark log per experiment (a map and a primitive set) into ``folder``.

    Parameters
    ----------
    records : iterable of mapping
        Run records (:mod:`mprrt.bench.runner`).
    folder : path-like
        Where the logs go (created if needed). Logs of experiments no longer among ``records``
        that mprrt wrote earlier are removed, so that ``folder/*.log`` is this set of records.

    Returns
    -------
    list of str
        The paths written, in the order of the experiments' names. Each log is written
        atomically; its name is the experiment's, made safe (``maze_small/CAR1`` is
        ``maze_small__CAR1.log``).

    Notes
    -----
    The format, and what each property means, is in the module's docstring. Load the logs into
    a Planner Arena database with ``ompl_benchmark_statistics.py folder/*.log -d benchmark.db``.
    """
    experiments: dict[str, list[Mapping[str, Any]]] = {}
    for record in records:
        experiments.setdefault(str(record["spec"]["experiment"]), []).append(record)
    folder = FilePath(folder)
    names = _file_names(sorted(experiments))
    # One status enum for every log: OMPL's loader keeps the first enum of a name it reads, so
    # a status beyond mprrt's (appended) must have the same index in each log.
    found = {str(r["status"]) for runs in experiments.values() for r in runs if r.get("status")}
    statuses = [*STATUSES, *sorted(found - set(STATUSES))]
    written = []
    for experiment in sorted(experiments):
        target = folder / names[experiment]
        atomic_write_text(target, _log_text(experiment, experiments[experiment], statuses))
        written.append(str(target))
    _remove_stale_logs(folder, {FilePath(w).name for w in written})
    return written


def _file_names(experiments: list[str]) -> dict[str, str]:
    """A file name for each experiment; names that would clash get a hash of the experiment."""

    def safe(name: str) -> str:
        stem = re.sub(r"[^A-Za-z0-9._-]+", "_", name.replace("/", "__")).lstrip(".")
        return stem[:120] or "experiment"

    def digest(name: str) -> str:
        return hashlib.sha256(name.encode()).hexdigest()[:8]

    stems = {e: safe(e) for e in experiments}
    # (case-insensitive: two names that differ in case are one file on macOS and Windows)
    counts: dict[str, int] = {}
    for stem in stems.values():
        counts[stem.lower()] = counts.get(stem.lower(), 0) + 1
    return {
        e: f"{stem}-{digest(e)}.log"
        if counts[stem.lower()] > 1 or stem != e.replace("/", "__")
        else f"{stem}.log"
        for e, stem in stems.items()
    }


def _remove_stale_logs(folder: FilePath, keep: set[str]) -> None:
    if not folder.is_dir():
        return
    for path in folder.glob("*.log"):
        if path.name in keep:
            continue
        try:
            # Outputs of an earlier report, looked at to be replaced: not the command's inputs. A
            # FIFO or a device named *.log is not opened (a FIFO would block), and stays.
            with _guard.not_inputs(), open_input(path, "OMPL log", InvalidInputError) as f:
                first = f.readline(len(_VERSION_PREFIX)).decode("utf-8", errors="replace")
        except (InvalidInputError, OSError):
            continue
        if first.startswith(_VERSION_PREFIX):  # only logs mprrt wrote; a user's own files stay
            with contextlib.suppress(OSError):
                path.unlink()


def _one_line(text: Any) -> str:
    """``text`` without control characters (a line break would end the field)."""
    return re.sub(r"[\x00-\x1f\x7f]", " ", str(text))


def _one_word(text: Any) -> str:
    return re.sub(r"\s+", "_", _one_line(text).strip()) or "UNKNOWN"


def _real(value: Any) -> str:
    """A number as the log writes it: shortest round-trip text, empty when missing or not finite."""
    if value is None or isinstance(value, bool):
        return ""
    value = float(value)
    return repr(value) if math.isfinite(value) else ""


def _field(value: Any, kind: str) -> str:
    if value is None:
        return ""
    if kind == "BOOLEAN":
        return "1" if value else "0"
    if kind == "INTEGER":
        return str(int(value))
    if kind == "REAL":
        return _real(value)
    return _one_line(value)


def _planner_name(planner: Mapping[str, Any]) -> str:
    """OMPL's ``<kind>_<name>`` (see the module's docstring)."""
    name, label = str(planner["name"]), _one_line(planner["label"]).strip()
    for prefix, kind in (("oc.", "control_"), ("og.", "geometric_")):
        if name.startswith(prefix):
            return kind + (label[len(prefix) :] if label.startswith(prefix) else label)
    return "mprrt_" + label


def _timestamp(record: Mapping[str, Any]) -> datetime.datetime | None:
    """When a run started: its finishing time less its wall time."""
    timing = record.get("timing") or {}
    try:
        finished = datetime.datetime.fromisoformat(str(timing.get("finished")))
    except ValueError:
        return None
    wall = timing.get("wall_s")
    return finished - datetime.timedelta(seconds=wall) if isinstance(wall, (int, float)) else finished


def _distinct(values: Iterable[Any]) -> list[str]:
    out: dict[str, None] = {}
    for v in values:
        out.setdefault(json.dumps(v, sort_keys=True, default=str), None)
    return list(out)


def _setup_lines(experiment: str, records: list[Mapping[str, Any]], problems: list[str]) -> list[str]:
    from .. import __version__

    specs = [r["spec"] for r in records]
    map_descs = _distinct({k: v for k, v in s["map"].items() if k != "path"} for s in specs)
    set_descs = _distinct({k: v for k, v in s["primitives"].items() if k != "path"} for s in specs)
    by_problem: dict[str, Mapping[str, Any]] = {}
    for s in specs:
        by_problem.setdefault(s["problem"], s)
    lines = [
        f"mprrt {__version__} benchmark, experiment {experiment}: one map and one primitive set,",
        "written from the sweep's run records (runs.jsonl).",
        *(f"map: {d}" for d in map_descs),
        *(f"primitives: {d}" for d in set_descs),
        *(f"robot: {d}" for d in _distinct(s.get("robot") for s in specs)),
        *(f"costs: {d}" for d in _distinct(s.get("costs") for s in specs)),
    ]
    for i, label in enumerate(problems):
        s = by_problem[label]
        start, goal = json.dumps(s.get("start")), json.dumps(s.get("goal"), sort_keys=True)
        lines.append(f"problem {i}: {label}, start {start}, goal {goal}")
    lines += [
        "Run properties: solved = a path was found and the independent validator accepted it;",
        "time = planning seconds, without the problem's one-off collision index and heuristic;",
        "first solution time = seconds to the first path; solution cost = the planner's cost of",
        "the path (length with mprrt's reverse and gear-change penalties); problem = the index",
        "above; seed = the run's seed (the header's random seed is the smallest). Missing values",
        "(no path, a failed run) are empty. Progress (anytime planners): each improvement of the",
        "path, its time, cost and iteration.",
    ]
    # (a line must not close or open a block: nudge one that would)
    return [" " + ln if ln.startswith(("|>>>", "<<<|")) else ln for ln in map(_one_line, lines)]


def _common_properties(planner: Mapping[str, Any], budget: Mapping[str, Any], spec: Mapping[str, Any],
                       anytime: bool) -> list[str]:  # fmt: skip
    props = {
        "planner STRING": planner["name"],
        "label STRING": planner["label"],
        "keep_going BOOLEAN": bool(planner.get("keep_going")),
        "anytime BOOLEAN": anytime,
        "time_limit REAL": budget.get("time_limit"),
        "max_iterations INTEGER": budget.get("max_iterations"),
        "map STRING": spec["map"]["label"],
        "primitive_set STRING": spec["primitives"]["label"],
    }
    for key, value in (planner.get("options") or {}).items():
        if isinstance(value, bool):
            kind = "BOOLEAN"
        elif isinstance(value, int):
            kind = "INTEGER"
        elif isinstance(value, float):
            kind = "REAL"
        else:
            kind = "STRING"
            value = value if isinstance(value, str) or value is None else json.dumps(value, sort_keys=True)
        props[f"options.{_one_word(key)} {kind}"] = value
    return [f"{name} = {_field(value, name.rsplit(' ', 1)[1])}" for name, value in sorted(props.items())]


def _progress_points(record: Mapping[str, Any]) -> list[tuple[float, float, int | None]]:
    trace = record.get("trace") or {}
    times = (record.get("timing") or {}).get("trace_time_s") or []
    costs, iterations = trace.get("cost") or [], trace.get("iteration") or []
    merged: dict[float, tuple[float, float, int | None]] = {}
    for i, (t, c) in enumerate(zip(times, costs, strict=False)):
        if t is None or not math.isfinite(t):
            continue
        # (equal times are one row of OMPL's progress table; the later point is the better path)
        merged[float(t)] = (float(t), c, iterations[i] if i < len(iterations) else None)
    return sorted(merged.values(), key=lambda p: p[0])


def _log_text(experiment: str, records: list[Mapping[str, Any]], statuses: list[str]) -> str:
    def order(r: Mapping[str, Any]):
        return (str(r["spec"]["problem"]), int(r["spec"]["seed"]), str(r["key"]))

    records = sorted(records, key=order)
    problems = sorted({str(r["spec"]["problem"]) for r in records})
    problem_index = {p: i for i, p in enumerate(problems)}
    status_index = {s: i for i, s in enumerate(statuses)}
    groups, names = _planner_groups(records)
    out = _header_lines(experiment, records, problems, statuses, groups)
    for k in sorted(groups):
        out += _planner_lines(names[k], groups[k], status_index, problem_index)
    return "\n".join(out) + "\n"


def _planner_groups(
    records: list[Mapping[str, Any]],
) -> tuple[dict[tuple[str, str], list[Mapping[str, Any]]], dict[tuple[str, str], str]]:
    """The runs of each planner, and its name in the log.

    One planner per label; a label whose runs differ in planner or budget (records of an edited
    config) is one planner per configuration, each with its own name.
    """
    groups: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for r in records:
        spec = r["spec"]
        config = json.dumps(
            {"planner": spec["planner"], "budget": spec["budget"]}, sort_keys=True, default=str
        )
        groups.setdefault((str(spec["planner"]["label"]), config), []).append(r)
    keys = sorted(groups)
    base = {k: _planner_name(groups[k][0]["spec"]["planner"]) for k in keys}
    names = {
        k: base[k] if list(base.values()).count(base[k]) == 1 else f"{base[k]}#{i}"
        for i, k in enumerate(keys, 1)
    }
    return groups, names


def _header_lines(experiment: str, records: list[Mapping[str, Any]], problems: list[str],
                  statuses: list[str], groups: Mapping[tuple[str, str], list]) -> list[str]:  # fmt: skip
    """The log's lines up to and including ``<count> planners``."""
    from .. import __version__

    hosts = sorted({_one_word(h) for r in records if (h := (r.get("timing") or {}).get("host"))})
    starts = [t for t in map(_timestamp, records) if t is not None]
    limits = [r["spec"]["budget"].get("time_limit") for r in records]
    limits = [float(t) for t in limits if t is not None and math.isfinite(t)]
    walls = [(r.get("timing") or {}).get("wall_s") for r in records]
    counts = {len(v) for v in groups.values()}
    seeds = [int(r["spec"]["seed"]) for r in records]

    out = [
        f"{_VERSION_PREFIX}{__version__}",
        f"Experiment {_one_word(experiment)}",
        "0 experiment properties",
        f"Running on {','.join(hosts) or 'UNKNOWN'}",
        f"Starting at {min(starts).strftime('%Y-%m-%d %H:%M:%S') if starts else 'UNKNOWN'}",
        "<<<|",
        *_setup_lines(experiment, records, problems),
        "|>>>",
        f"{min(seeds)} is the random seed",
        f"{_real(max(limits)) if limits else 'inf'} seconds per run",
        "inf MB per run",
    ]
    if len(counts) == 1:  # (optional in the grammar: left out when the planners' counts differ)
        out.append(f"{counts.pop()} runs per planner")
    out += [
        f"{_real(sum(w for w in walls if isinstance(w, (int, float))))} seconds spent to collect the data",
        "1 enum type",
        "status|" + "|".join(_one_word(s).replace("|", "_") for s in statuses),
        f"{len(groups)} planners",
    ]
    return out


def _planner_lines(name: str, runs: list[Mapping[str, Any]], status_index: Mapping[str, int],
                   problem_index: Mapping[str, int]) -> list[str]:  # fmt: skip
    """One planner's lines: its name, common properties, runs, progress (if anytime) and ``.``."""
    spec = runs[0]["spec"]
    anytime = any(r.get("anytime") for r in runs)
    common = _common_properties(spec["planner"], spec["budget"], spec, anytime)
    out = [name, f"{len(common)} common properties", *common]
    out += [f"{len(_RUN_PROPERTIES)} properties for each run", *(f"{n} {t}" for n, t in _RUN_PROPERTIES)]
    out.append(f"{len(runs)} runs")
    kinds = dict(_RUN_PROPERTIES, status="INTEGER")  # (an enum's value is written as its index)
    for r in runs:
        values = _run_values(r, status_index, problem_index)
        out.append("".join(f"{_field(values[n], kinds[n])}; " for n, _ in _RUN_PROPERTIES))
    if anytime:
        out.append(f"{len(_PROGRESS_PROPERTIES)} progress properties for each run")
        out += [f"{n} {t}" for n, t in _PROGRESS_PROPERTIES]
        out.append(f"{len(runs)} runs")
        for r in runs:
            points = _progress_points(r)
            out.append("".join(f"{_real(t)},{_real(c)},{_field(i, 'INTEGER')},;" for t, c, i in points))
    out.append(".")
    return out


def _run_values(r: Mapping[str, Any], status_index: Mapping[str, int],
                problem_index: Mapping[str, int]) -> dict[str, Any]:  # fmt: skip
    """A run's value of each run property (their meanings: :mod:`mprrt.bench.ompl_log`)."""
    timing = r.get("timing") or {}
    return {
        "solved": bool(r.get("found") and r.get("valid") is True),
        "status": status_index.get(str(r.get("status"))) if r.get("status") else None,
        "time": timing.get("time_s"),
        "first solution time": timing.get("first_time_s"),
        "solution length": r.get("length"),
        "solution cost": r.get("cost"),
        "solution segments": r.get("segments"),
        "solution clearance": r.get("min_clearance"),
        "valid": r.get("valid"),
        "iterations": r.get("iterations"),
        "nodes": r.get("nodes"),
        "seed": r["spec"]["seed"],
        "problem": problem_index[str(r["spec"]["problem"])],
    }
