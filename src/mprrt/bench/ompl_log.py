"""A sweep's OMPL benchmark logs (``DIR/ompl/*.log``), and a strict reader of the format.

OMPL's ``ompl_benchmark_statistics.py`` loads these logs into the SQLite database that Planner
Arena (plannerarena.org) plots. The format is the EBNF of OMPL's "How to Benchmark Planners"
page (``doc/markdown/benchmark.md``, "The benchmark logfile format"); where that grammar and
OMPL's own writer (``Benchmark::saveResultsToStream``) and loader (``readBenchmarkLog``) differ,
the logs follow what the loader reads:

- One log per experiment, a map and a primitive set (``spec.experiment``, ``"map/set"``). The
  experiment's name has no whitespace (the loader keeps only the line's last word).
- The version line names mprrt, not OMPL (``mprrt version 0.1.0``): the database's ``version``
  column then says ``mprrt 0.1.0``.
- Planners are named as OMPL names its own, ``<kind>_<name>``, and Planner Arena shows them
  without ``geometric_``/``control_``: OMPL planners run through mprrt are ``control_SST``,
  ``geometric_RRT`` (shown as OMPL's own logs show them), mprrt's own are ``mprrt_<label>``
  (shown so, never confused with OMPL's RRT or SST in one plot).
- Common properties are written ``name TYPE = value`` (OMPL writes them untyped, ``name = value``;
  the loader keeps them as the planner's settings text either way), so that they read back typed.
- Run properties (one line per run, ``value; `` each): ``solved BOOLEAN`` is *found and valid*
  (the independent validator accepted the path); ``status ENUM`` indexes the ``status`` enum of
  mprrt's statuses; ``time REAL`` is the planning seconds (``timing.time_s``), without the
  one-off collision index and heuristic, as OMPL's times exclude ``setup()``. Planner Arena
  needs ``time`` (its default attribute) and plots an enum only if it is ``status``; the loader's
  views need ``solved`` and ``time``. There is no ``memory`` (not measured) nor
  ``simplification time`` (paths are not simplified): the columns would be empty.
- Anytime planners have progress properties ``time REAL``, ``best cost REAL`` and
  ``iterations INTEGER``: one point per improvement of the path (the run's trace). The
  progress table's key is (run, time), so points at equal times are merged (the last kept).
- A missing value (no path: no cost) is an empty field, which the loader stores as NULL. NaN
  and infinity are never written.
- The time limit is the largest of the experiment's budgets, ``inf`` when every budget counts
  iterations only; the memory limit is ``inf`` (none).

:func:`read_ompl_log` reads this format (and OMPL's own logs) back, rejecting any line that the
grammar does not allow.
"""

from __future__ import annotations

import contextlib
import datetime
import hashlib
import json
import math
import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

from .. import _guard
from .._atomic import atomic_write_text
from .._inputs import open_input, read_bytes
from ..errors import InvalidInputError

__all__ = ["STATUSES", "OmplLog", "OmplPlanner", "OmplProperty", "read_ompl_log", "write_ompl_logs"]

#: The values of the ``status`` enum, in the order their indices count.
STATUSES = ("found", "not_found", "invalid_start", "invalid_goal", "timeout", "error", "crashed")
#: Property types: the grammar's BOOLEAN, INTEGER, REAL; ENUM, which OMPL writes for ``status``;
#: STRING, which OMPL's page names as a convention for properties a user adds.
TYPES = ("BOOLEAN", "INTEGER", "REAL", "ENUM", "STRING")

_RUN_PROPERTIES = (
    ("solved", "BOOLEAN"),
    ("status", "ENUM"),
    ("time", "REAL"),
    ("first solution time", "REAL"),
    ("solution length", "REAL"),
    ("solution cost", "REAL"),
    ("solution segments", "INTEGER"),
    ("solution clearance", "REAL"),
    ("valid", "BOOLEAN"),
    ("iterations", "INTEGER"),
    ("nodes", "INTEGER"),
    ("seed", "INTEGER"),
    ("problem", "INTEGER"),
)
_PROGRESS_PROPERTIES = (("time", "REAL"), ("best cost", "REAL"), ("iterations", "INTEGER"))
#: The first line of every log mprrt writes: how stale ones are told from a user's own files.
_VERSION_PREFIX = "mprrt version "


# --- writing -----------------------------------------------------------------------------------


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
    from .. import __version__

    def order(r: Mapping[str, Any]):
        return (str(r["spec"]["problem"]), int(r["spec"]["seed"]), str(r["key"]))

    records = sorted(records, key=order)
    problems = sorted({str(r["spec"]["problem"]) for r in records})
    problem_index = {p: i for i, p in enumerate(problems)}
    status_index = {s: i for i, s in enumerate(statuses)}

    # planners: one per label; a label whose runs differ in planner or budget (records of an
    # edited config) is one planner per configuration, each with its own name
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
        f"{len(keys)} planners",
    ]
    kinds = dict(_RUN_PROPERTIES, status="INTEGER")  # (an enum's value is written as its index)
    for k in keys:
        runs = groups[k]
        spec = runs[0]["spec"]
        anytime = any(r.get("anytime") for r in runs)
        common = _common_properties(spec["planner"], spec["budget"], spec, anytime)
        out += [names[k], f"{len(common)} common properties", *common]
        out += [f"{len(_RUN_PROPERTIES)} properties for each run", *(f"{n} {t}" for n, t in _RUN_PROPERTIES)]
        out.append(f"{len(runs)} runs")
        for r in runs:
            timing = r.get("timing") or {}
            values = {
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
            out.append("".join(f"{_field(values[n], kinds[n])}; " for n, _ in _RUN_PROPERTIES))
        if anytime:
            out.append(f"{len(_PROGRESS_PROPERTIES)} progress properties for each run")
            out += [f"{n} {t}" for n, t in _PROGRESS_PROPERTIES]
            out.append(f"{len(runs)} runs")
            for r in runs:
                points = _progress_points(r)
                out.append("".join(f"{_real(t)},{_real(c)},{_field(i, 'INTEGER')},;" for t, c, i in points))
        out.append(".")
    return "\n".join(out) + "\n"


# --- reading -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class OmplProperty:
    """A named value: an experiment property or a planner's common property.

    ``type`` is one of :data:`TYPES`, or None for a common property written untyped
    (``name = value``, as OMPL writes planner parameters), whose value is then its text.
    """

    name: str
    type: str | None
    value: Any


@dataclass
class OmplPlanner:
    """One planner (configuration) of an experiment.

    ``runs`` holds a dict per run, property name to value: bool, int, float, the enum's string
    for an ENUM, str for a STRING, or None for a missing value (an empty field; ``inf`` and
    ``nan`` too, which OMPL's loader stores as NULL). ``progress`` holds, per run, its time
    points, each a dict like a run's; it is None without progress properties.
    """

    name: str
    common: list[OmplProperty]
    run_properties: list[tuple[str, str]]
    runs: list[dict[str, Any]]
    progress_properties: list[tuple[str, str]] = field(default_factory=list)
    progress: list[list[dict[str, Any]]] | None = None

    def values(self, name: str) -> list[Any]:
        """The run property ``name`` of every run, in order."""
        return [run[name] for run in self.runs]

    def setting(self, name: str) -> Any:
        """The value of the common property ``name`` (KeyError without one)."""
        for prop in self.common:
            if prop.name == name:
                return prop.value
        raise KeyError(name)


@dataclass
class OmplLog:
    """An OMPL benchmark log: one experiment, the header's fields and each planner's runs."""

    path: str
    library: str | None  #: of the version line (``OMPL``, ``mprrt``); None without one
    version: str | None
    experiment: str
    experiment_properties: list[OmplProperty]
    hostname: str
    date: str
    setup: str
    cpuinfo: str | None
    seed: int
    time_limit: float  #: seconds per run (may be inf)
    memory_limit: float  #: MB per run (may be inf)
    run_count: int | None  #: runs per planner, when the log says
    total_time: float
    enums: dict[str, list[str]]
    planners: list[OmplPlanner]

    def planner(self, name: str) -> OmplPlanner:
        """The planner called ``name`` (KeyError without one)."""
        for planner in self.planners:
            if planner.name == name:
                return planner
        raise KeyError(name)


_INT = re.compile(r"[+-]?[0-9]+")
_FLOAT = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_NUM = r"([+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[+-]?inf)"


class _Lines:
    """The log's lines, read one at a time, with errors that name the file and the line."""

    def __init__(self, path: FilePath) -> None:
        self.path = path
        # A regular file only (a FIFO or a device is refused, saying which), of at most MAX_FILE_BYTES.
        data = read_bytes(path, "OMPL benchmark log", InvalidInputError)
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            raise InvalidInputError(f"{path}: not an OMPL benchmark log (not UTF-8 text)") from None
        self.lines = text.split("\n")
        if self.lines and self.lines[-1] == "":
            self.lines.pop()  # (the last line's EOL)
        self.number = 0  # of the last line read

    def fail(self, message: str, number: int | None = None) -> InvalidInputError:
        return InvalidInputError(f"{self.path}: line {self.number if number is None else number}: {message}")

    def next(self, what: str) -> str:
        if self.number >= len(self.lines):
            raise InvalidInputError(
                f"{self.path}: line {self.number + 1}: the file ends where {what} was expected (is it cut short?)"
            )
        self.number += 1
        return self.lines[self.number - 1]

    def peek(self) -> str | None:
        return self.lines[self.number] if self.number < len(self.lines) else None

    def match(self, pattern: str, what: str) -> re.Match:
        line = self.next(what)
        m = re.fullmatch(pattern, line)
        if m is None:
            raise self.fail(f"expected {what}, got {line!r}")
        return m

    def count(self, phrase: str) -> int:
        return int(self.match(rf"([0-9]+) {phrase}", f"'<count> {phrase}'").group(1))


def _number(text: str, lines: _Lines, what: str) -> float:
    if re.fullmatch(_NUM, text) is None:
        raise lines.fail(f"expected a number for {what}, got {text!r}")
    return float(text)


def _typed(text: str, kind: str, name: str, enums: Mapping[str, list[str]], lines: _Lines) -> Any:
    """A field's value (see :class:`OmplPlanner`)."""
    if text in ("", "inf", "nan"):
        return None
    if kind == "STRING":
        return text
    if kind == "BOOLEAN":
        if text not in ("0", "1"):
            raise lines.fail(f"{name!r} is BOOLEAN: expected 0 or 1, got {text!r}")
        return text == "1"
    if kind == "INTEGER":
        if _INT.fullmatch(text) is None:
            raise lines.fail(f"{name!r} is INTEGER: expected an integer, got {text!r}")
        return int(text)
    if kind == "REAL":
        if _FLOAT.fullmatch(text) is None:
            raise lines.fail(f"{name!r} is REAL: expected a number, got {text!r}")
        return float(text)
    # ENUM: the index of a value of the enum type of the same name
    if name not in enums:
        raise lines.fail(f"{name!r} is ENUM, but the header declares no enum type {name!r}")
    if _INT.fullmatch(text) is None or not 0 <= int(text) < len(enums[name]):
        raise lines.fail(
            f"{name!r} is ENUM: expected an index from 0 to {len(enums[name]) - 1}, got {text!r}"
        )
    return enums[name][int(text)]


def _property_type(name_and_type: str, lines: _Lines, what: str) -> tuple[str, str]:
    name, _, kind = name_and_type.rpartition(" ")
    if not name.strip() or kind not in TYPES:
        raise lines.fail(
            f"expected {what} as '<name> <TYPE>' with TYPE one of {', '.join(TYPES)}, got {name_and_type!r}"
        )
    return name, kind


def _block(lines: _Lines, what: str) -> str:
    opening = lines.number + 1
    line = lines.next(f"the {what} block ('<<<|')")
    if line != "<<<|":
        raise lines.fail(f"expected the {what} block to open with '<<<|', got {line!r}")
    body = []
    while True:
        if lines.peek() is None:
            raise lines.fail(
                f"the {what} block opened at line {opening} is not closed with '|>>>'", lines.number + 1
            )
        line = lines.next("'|>>>'")
        if line == "|>>>":
            return "".join(b + "\n" for b in body)
        body.append(line)


def _measurements(line: str, props: list[tuple[str, str]], enums, lines: _Lines, what: str) -> dict[str, Any]:
    """A run's line: each value followed by ``'; '``."""
    if not props:
        if line != "":
            raise lines.fail(f"expected an empty line for {what} (no properties), got {line!r}")
        return {}
    if not line.endswith("; "):
        raise lines.fail(f"expected {what}: {len(props)} values, each followed by '; ', got {line!r}")
    fields = line[:-2].split("; ")
    if len(fields) != len(props):
        raise lines.fail(f"expected {what}: {len(props)} values, each followed by '; ', found {len(fields)}")
    return {
        name: _typed(text, kind, name, enums, lines) for (name, kind), text in zip(props, fields, strict=True)
    }


def _progress_series(line: str, props: list[tuple[str, str]], enums, lines: _Lines, what: str) -> list[dict]:
    """A run's progress line: time points, each its values followed by ``','``, then ``';'``.

    (The grammar puts ``';'`` between points; OMPL writes one after each, and its loader reads
    a point only when one follows it, so that is what is accepted.)
    """
    if line == "":
        return []
    if not line.endswith(";"):
        raise lines.fail(f"expected {what}: time points, each followed by ';', got {line!r}")
    points = []
    for k, chunk in enumerate(line[:-1].split(";"), 1):
        fields = chunk[:-1].split(",") if chunk.endswith(",") else None
        if fields is None or len(fields) != len(props):
            raise lines.fail(
                f"expected time point {k} of {what} as {len(props)} values, each followed by ',', got {chunk!r}"
            )
        points.append(
            {n: _typed(text, kind, n, enums, lines) for (n, kind), text in zip(props, fields, strict=True)}
        )
    return points


def _planner(lines: _Lines, enums: Mapping[str, list[str]], index: int, total: int) -> OmplPlanner:
    name = lines.next(f"the name of planner {index} of {total}")
    if not name.strip():
        raise lines.fail(f"expected the name of planner {index} of {total}, got an empty line")
    common = []
    for _ in range(lines.count("common properties")):
        line = lines.next(f"a common property of {name}")
        key, sep, value = line.partition(" = ")
        if not sep or not key.strip():
            raise lines.fail(f"expected a common property of {name} as '<name> = <value>', got {line!r}")
        prop_name, _, kind = key.rpartition(" ")
        if prop_name.strip() and kind in TYPES:
            common.append(OmplProperty(prop_name, kind, _typed(value, kind, prop_name, enums, lines)))
        else:
            common.append(OmplProperty(key, None, value))
    props = []
    for _ in range(lines.count("properties for each run")):
        props.append(
            _property_type(lines.next(f"a run property of {name}"), lines, f"a run property of {name}")
        )
    seen = [p for p, _ in props]
    if len(set(seen)) != len(seen):
        raise lines.fail(f"planner {name} lists a run property twice: {seen}")
    n_runs = lines.count("runs")
    runs = []
    for k in range(1, n_runs + 1):
        runs.append(_measurements(lines.next(f"run {k} of {n_runs} of {name}"), props, enums, lines,
                                  f"run {k} of {n_runs} of {name}"))  # fmt: skip
    line = lines.next(f"'.' or the progress properties of {name}")
    if line == ".":
        return OmplPlanner(name, common, props, runs)
    m = re.fullmatch(r"([0-9]+) progress properties for each run", line)
    if m is None:
        raise lines.fail(
            f"expected '.' (the end of planner {name}) or '<count> progress properties for each run', got {line!r}"
        )
    progress_props = []
    for _ in range(int(m.group(1))):
        what = f"a progress property of {name}"
        progress_props.append(_property_type(lines.next(what), lines, what))
    n_series = lines.count("runs")
    if n_series != n_runs:
        raise lines.fail(f"planner {name} has {n_runs} runs but progress data for {n_series}")
    series = []
    for k in range(1, n_series + 1):
        what = f"the progress of run {k} of {n_series} of {name}"
        series.append(_progress_series(lines.next(what), progress_props, enums, lines, what))
    line = lines.next(f"'.' (the end of planner {name})")
    if line != ".":
        raise lines.fail(f"expected '.' (the end of planner {name}), got {line!r}")
    return OmplPlanner(name, common, props, runs, progress_props, series)


def read_ompl_log(path: str | os.PathLike) -> OmplLog:
    """Read an OMPL benchmark log, checking every line against the format's grammar.

    Parameters
    ----------
    path : path-like
        A log :func:`write_ompl_logs` wrote, or one of OMPL's own.

    Returns
    -------
    OmplLog

    Raises
    ------
    mprrt.errors.InvalidInputError
        Naming the file and the line, and what was expected there: a file cut short, a count
        that does not match the lines that follow, a number that is not one, an unknown type.
    """
    lines = _Lines(FilePath(path))
    library = version = None
    line = lines.next("the version line or 'Experiment <name>'")
    tokens = line.split(" ")
    if len(tokens) >= 2 and tokens[1] == "version":
        if len(tokens) != 3 or not tokens[0] or not tokens[2]:
            raise lines.fail(f"expected '<library> version <number>', got {line!r}")
        library, version = tokens[0], tokens[2]
        line = lines.next("'Experiment <name>'")
    # (a name with spaces is read whole; OMPL's loader would keep only its last word)
    if not line.startswith("Experiment ") or not line[len("Experiment ") :].strip():
        raise lines.fail(f"expected 'Experiment <name>', got {line!r}")
    experiment = line[len("Experiment ") :].strip()

    experiment_properties = []
    line = lines.next("'Running on <host>'")
    m = re.fullmatch(r"([0-9]+) experiment properties", line)
    if m is not None:
        for _ in range(int(m.group(1))):
            line = lines.next("an experiment property")
            key, sep, value = line.partition(" = ")
            if not sep:
                raise lines.fail(
                    f"expected an experiment property as '<name> <TYPE> = <value>', got {line!r}"
                )
            prop_name, kind = _property_type(key, lines, "an experiment property")
            experiment_properties.append(
                OmplProperty(prop_name, kind, _typed(value, kind, prop_name, {}, lines))
            )
        line = lines.next("'Running on <host>'")
    if not line.startswith("Running on "):
        raise lines.fail(f"expected 'Running on <host>', got {line!r}")
    hostname = line[len("Running on ") :]
    line = lines.next("'Starting at <date>'")
    if not line.startswith("Starting at "):
        raise lines.fail(f"expected 'Starting at <date>', got {line!r}")
    date = line[len("Starting at ") :]
    setup = _block(lines, "setup")
    cpuinfo = _block(lines, "CPU information") if lines.peek() == "<<<|" else None

    seed = int(lines.match(r"([+-]?[0-9]+) is the random seed", "'<seed> is the random seed'").group(1))
    time_limit = _number(
        lines.match(r"(\S*) seconds per run", "'<seconds> seconds per run'").group(1), lines, "the time limit"
    )
    memory_limit = _number(
        lines.match(r"(\S*) MB per run", "'<MB> MB per run'").group(1), lines, "the memory limit"
    )
    run_count = None
    line = lines.next("'<seconds> seconds spent to collect the data'")
    m = re.fullmatch(r"([0-9]+) runs per planner", line)
    if m is not None:
        run_count = int(m.group(1))
        line = lines.next("'<seconds> seconds spent to collect the data'")
    m = re.fullmatch(r"(\S*) seconds spent to collect the data", line)
    if m is None:
        raise lines.fail(f"expected '<seconds> seconds spent to collect the data', got {line!r}")
    total_time = _number(m.group(1), lines, "the total time")

    enums: dict[str, list[str]] = {}
    line = lines.next("'<count> planners'")
    m = re.fullmatch(r"([0-9]+) enum types?", line)
    if m is not None:
        for _ in range(int(m.group(1))):
            line = lines.next("an enum type ('<name>|<value>|<value>...')")
            enum_name, *values = line.split("|")
            if not enum_name or " " in enum_name or not values or "" in values:
                raise lines.fail(f"expected an enum type as '<name>|<value>|<value>...', got {line!r}")
            if enum_name in enums:
                raise lines.fail(f"the enum type {enum_name!r} is declared twice")
            enums[enum_name] = values
        line = lines.next("'<count> planners'")
    m = re.fullmatch(r"([0-9]+) planners", line)
    if m is None:
        raise lines.fail(f"expected '<count> planners', got {line!r}")
    n_planners = int(m.group(1))
    planners = [_planner(lines, enums, k, n_planners) for k in range(1, n_planners + 1)]
    while lines.peek() is not None:
        line = lines.next("the end of the file")
        if line.strip():
            raise lines.fail(f"expected the end of the file after {n_planners} planners, got {line!r}")
    return OmplLog(
        path=str(path), library=library, version=version, experiment=experiment,
        experiment_properties=experiment_properties, hostname=hostname, date=date, setup=setup,
        cpuinfo=cpuinfo, seed=seed, time_limit=time_limit, memory_limit=memory_limit, run_count=run_count,
        total_time=total_time, enums=enums, planners=planners,
    )  # fmt: skip
