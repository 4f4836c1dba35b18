"""A strict reader of OMPL benchmark logs (mprrt's and OMPL's own): every line is checked against
the format's grammar, and an error names the file, the line and what was expected there."""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

from .._inputs import read_bytes
from ..errors import InvalidInputError
from .ompl_log_format import TYPES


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
    library, version, experiment = _read_experiment_line(lines)
    experiment_properties, line = _read_experiment_properties(lines)
    if not line.startswith("Running on "):
        raise lines.fail(f"expected 'Running on <host>', got {line!r}")
    hostname = line[len("Running on ") :]
    line = lines.next("'Starting at <date>'")
    if not line.startswith("Starting at "):
        raise lines.fail(f"expected 'Starting at <date>', got {line!r}")
    date = line[len("Starting at ") :]
    setup = _block(lines, "setup")
    cpuinfo = _block(lines, "CPU information") if lines.peek() == "<<<|" else None
    seed, time_limit, memory_limit, run_count, total_time = _read_limits(lines)
    enums, line = _read_enums(lines)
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


def _read_experiment_line(lines: _Lines) -> tuple[str | None, str | None, str]:
    """The optional version line and ``Experiment <name>``: (library, version, name)."""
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
    return library, version, line[len("Experiment ") :].strip()


def _read_experiment_properties(lines: _Lines) -> tuple[list[OmplProperty], str]:
    """The optional experiment properties, and the line after them (``Running on <host>``)."""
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
    return experiment_properties, line


def _read_limits(lines: _Lines) -> tuple[int, float, float, int | None, float]:
    """The seed, the time and memory limits, the optional runs per planner and the total time."""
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
    return seed, time_limit, memory_limit, run_count, _number(m.group(1), lines, "the total time")


def _read_enums(lines: _Lines) -> tuple[dict[str, list[str]], str]:
    """The optional enum types, and the line after them (``<count> planners``)."""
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
    return enums, line
