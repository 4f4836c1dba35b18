"""What a run record must be: the schema every reader of ``runs.jsonl`` may rely on.

A record is what :func:`mprrt.bench.runner.run_spec` returns (its fields are listed there),
one JSON object a line of ``runs.jsonl``. The resume logic reads ``key`` and ``status``; the
report, the OMPL logs and ``mprrt reproduce`` read the rest, indexing the fields they need.
:func:`record_problem` checks all of it, so that a record it accepts can be read without a
check at each use:

- ``key``, a non-empty string; ``format``, :data:`~mprrt.bench.runner.RECORD_FORMAT`;
  ``status``, a non-empty string;
- ``spec``, a mapping with ``experiment`` and ``problem`` (strings), ``map`` and
  ``primitives`` (mappings with a string ``label``), ``scenario`` (a mapping or null),
  ``start`` (a list of numbers), ``goal``, ``robot`` and ``costs`` (mappings), ``planner``
  (``label`` and ``name`` strings, ``options`` a mapping, ``keep_going`` a boolean), ``budget``
  (``time_limit`` a number above 0 or null, ``max_iterations`` an integer of at least 0 or
  null) and ``seed`` (an integer of at least 0);
- the outcome: ``found`` (boolean), ``valid`` and ``anytime`` (boolean or null), ``cost``,
  ``length`` and ``min_clearance`` (number or null), ``segments``, ``iterations`` and ``nodes``
  (integer or null), ``termination``, ``error``, ``message``, ``path_file`` and ``figure``
  (string or null), ``problems`` (a list of strings), ``trace`` (null, or ``iteration``, a list
  of integers, and ``cost``, a list of numbers or nulls);
- ``timing``, a mapping: ``time_s``, ``first_time_s``, ``prepare_s`` and ``wall_s`` (number or
  null), ``trace_time_s`` (null or a list of numbers or nulls), ``overran`` (boolean), ``host``
  and ``finished`` (string or null), ``pid`` (integer or null).

Numbers are finite (JSON has no NaN; a float too large is not one); other fields may be
present, and are kept. The key is taken as written (it is not recomputed from the spec).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from .._yamlfile import short_repr
from .runner import RECORD_FORMAT

__all__ = ["record_problem"]

#: Longest text of a key or a status: both appear in the report and the logs.
_MAX_NAME = 200


class _Bad(Exception):
    """A field that is not what the schema says: the message names it."""


def _is_number(value: Any) -> bool:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer past the float range
        return False


def _number_or_null(value: Any) -> bool:
    return value is None or _is_number(value)


def _count(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, int) and value >= 0 and _is_number(value)


def _field(doc: Mapping, name: str, where: str) -> Any:
    if name not in doc:
        raise _Bad(f"{where}{name}: missing")
    return doc[name]


def _mapping(value: Any, where: str) -> Mapping:
    if not isinstance(value, Mapping):
        raise _Bad(f"{where}: expected a mapping, got {short_repr(value)}")
    return value


def _text(value: Any, where: str, *, optional: bool = False, name: bool = False) -> None:
    if optional and value is None:
        return
    if not isinstance(value, str) or (name and not (0 < len(value) <= _MAX_NAME)):
        what = f"a non-empty string of at most {_MAX_NAME} characters" if name else "a string"
        raise _Bad(f"{where}: expected {what}{' or null' if optional else ''}, got {short_repr(value)}")


def _boolean(value: Any, where: str, *, optional: bool = False) -> None:
    if not (isinstance(value, bool) or (optional and value is None)):
        raise _Bad(
            f"{where}: expected true or false{' or null' if optional else ''}, got {short_repr(value)}"
        )


def _number(value: Any, where: str, *, optional: bool = True, positive: bool = False) -> None:
    if optional and value is None:
        return
    if not _is_number(value) or (positive and value <= 0):
        what = "a finite number above 0" if positive else "a finite number"
        raise _Bad(f"{where}: expected {what}{' or null' if optional else ''}, got {short_repr(value)}")


def _integer(value: Any, where: str, *, optional: bool = True) -> None:
    if optional and value is None:
        return
    if not _count(value):
        raise _Bad(
            f"{where}: expected an integer of at least 0{' or null' if optional else ''}, got {short_repr(value)}"
        )


def _list(value: Any, where: str, ok, expected: str, *, optional: bool = False) -> None:
    """A list whose items all pass ``ok`` (a list of a trace's numbers is long: only a failure
    builds a message)."""
    if optional and value is None:
        return
    if not isinstance(value, list):
        raise _Bad(f"{where}: expected a list{' or null' if optional else ''}, got {short_repr(value)}")
    if not all(map(ok, value)):
        i = next(i for i, item in enumerate(value) if not ok(item))
        raise _Bad(f"{where}[{i}]: expected {expected}, got {short_repr(value[i])}")


def _labelled(spec: Mapping, name: str) -> None:
    part = _mapping(_field(spec, name, "spec."), f"spec.{name}")
    _text(_field(part, "label", f"spec.{name}."), f"spec.{name}.label")


def _spec(value: Any) -> None:
    spec = _mapping(value, "spec")
    for name in ("experiment", "problem"):
        _text(_field(spec, name, "spec."), f"spec.{name}")
    _labelled(spec, "map")
    _labelled(spec, "primitives")
    scenario = _field(spec, "scenario", "spec.")
    if scenario is not None:
        _mapping(scenario, "spec.scenario")
    _list(_field(spec, "start", "spec."), "spec.start", _is_number, "a finite number")
    for name in ("goal", "robot", "costs"):
        _mapping(_field(spec, name, "spec."), f"spec.{name}")
    planner = _mapping(_field(spec, "planner", "spec."), "spec.planner")
    for name in ("label", "name"):
        _text(_field(planner, name, "spec.planner."), f"spec.planner.{name}")
    _mapping(_field(planner, "options", "spec.planner."), "spec.planner.options")
    _boolean(_field(planner, "keep_going", "spec.planner."), "spec.planner.keep_going")
    budget = _mapping(_field(spec, "budget", "spec."), "spec.budget")
    _number(_field(budget, "time_limit", "spec.budget."), "spec.budget.time_limit", positive=True)
    _integer(_field(budget, "max_iterations", "spec.budget."), "spec.budget.max_iterations")
    _integer(_field(spec, "seed", "spec."), "spec.seed", optional=False)


def _trace(value: Any) -> None:
    if value is None:
        return
    trace = _mapping(value, "trace")
    _list(_field(trace, "iteration", "trace."), "trace.iteration", _count, "an integer of at least 0")
    _list(_field(trace, "cost", "trace."), "trace.cost", _number_or_null, "a finite number or null")


def _timing(value: Any) -> None:
    timing = _mapping(value, "timing")
    for name in ("time_s", "first_time_s", "prepare_s", "wall_s"):
        _number(_field(timing, name, "timing."), f"timing.{name}")
    _list(_field(timing, "trace_time_s", "timing."), "timing.trace_time_s", _number_or_null,
          "a finite number or null", optional=True)  # fmt: skip
    _boolean(_field(timing, "overran", "timing."), "timing.overran")
    for name in ("host", "finished"):
        _text(_field(timing, name, "timing."), f"timing.{name}", optional=True)
    _integer(_field(timing, "pid", "timing."), "timing.pid")


def _record(value: Any) -> None:
    if not isinstance(value, Mapping):
        raise _Bad(f"expected a JSON object (a run record), got {short_repr(value)}")
    _text(_field(value, "key", ""), "key", name=True)
    fmt = _field(value, "format", "")
    if fmt != RECORD_FORMAT:
        raise _Bad(f"format: expected {RECORD_FORMAT!r}, got {short_repr(fmt)}")
    _spec(_field(value, "spec", ""))
    _text(_field(value, "status", ""), "status", name=True)
    _boolean(_field(value, "found", ""), "found")
    for name in ("valid", "anytime"):
        _boolean(_field(value, name, ""), name, optional=True)
    for name in ("cost", "length", "min_clearance"):
        _number(_field(value, name, ""), name)
    for name in ("segments", "iterations", "nodes"):
        _integer(_field(value, name, ""), name)
    for name in ("termination", "error", "message", "path_file", "figure"):
        _text(_field(value, name, ""), name, optional=True)
    _list(_field(value, "problems", ""), "problems", lambda v: isinstance(v, str), "a string")
    _trace(_field(value, "trace", ""))
    _timing(_field(value, "timing", ""))


def record_problem(record: Any) -> str | None:
    """What keeps ``record`` from being a run record (see the module's docstring), or None.

    Parameters
    ----------
    record : object
        A line of ``runs.jsonl``, parsed.

    Returns
    -------
    str or None
        The first field at fault and what it should be (``"spec.planner: expected a mapping,
        got 'x'"``); None for a valid record.

    Examples
    --------
    >>> record_problem({"key": "k", "format": RECORD_FORMAT})
    'spec: missing'
    >>> record_problem([1, 2])
    'expected a JSON object (a run record), got [1, 2]'
    """
    try:
        _record(record)
    except _Bad as exc:
        return str(exc)
    return None
