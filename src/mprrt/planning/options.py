"""Planner options, declared once: each dataclass field of a planner carries its constraint.

A planner's options are its dataclass fields; each field's ``metadata`` holds its help text
(``"help"``), a few words on what it is (``"label"``, optional) and its :class:`Constraint`
(``"constraint"``). Everything that checks or shows an option reads that declaration, in the
spirit of scikit-learn's ``_parameter_constraints``:

- the planner itself (:func:`check_options`, from ``__post_init__``), so the API's errors;
- the command line, which parses a flag's text with :func:`parse_text` and shows the
  constraint in the flag's help (:func:`describe`);
- a bench config, whose planner entries are built the same way, the error then placed at the
  option's key (:attr:`OptionError.option`).

So one bad value reads the same from all three: ``make_planner("sst", delta_s=-1)``,
``mprrt plan ... --planner sst --delta-s -1`` and ``{planner: sst, options: {delta_s: -1}}``.

Examples
--------
>>> Interval(0.0, 1.0, closed="left").describe()
'a finite number in [0, 1)'
>>> check_value("sst", "delta_s", -1, Interval.positive(), label="witness radius")
Traceback (most recent call last):
...
mprrt.planning.options.OptionError: sst option delta_s (witness radius) must be a finite number greater than 0, got -1
>>> Interval.positive().parse("0.5"), Integer(1).parse("3"), Integer(1).parse("1.5"), Interval().parse("fast")
(0.5, 3, 1.5, 'fast')
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._yamlfile import short_repr
from ..errors import InvalidInputError

__all__ = [
    "Boolean",
    "Choice",
    "Constraint",
    "Integer",
    "Interval",
    "NoneOr",
    "OptionError",
    "check_options",
    "check_value",
    "constraint_of",
    "describe",
    "option",
    "parse_text",
]


class OptionError(InvalidInputError):
    """A planner option whose value cannot be used; :attr:`option` names it, so that a config
    can say where it is.

    Parameters
    ----------
    option : str
        The option's name (``"delta_s"``).
    message : str
        What is wrong, and what was expected.
    """

    def __init__(self, option: str, message: str) -> None:
        super().__init__(message)
        self.option = option


class Constraint:
    """What values an option takes. :meth:`accepts` says whether a value is one of them and
    :meth:`describe` says what they are, in words that follow "must be"."""

    def accepts(self, value: Any) -> bool:
        raise NotImplementedError

    def describe(self) -> str:
        raise NotImplementedError

    def parse(self, text: str) -> Any:
        """A command-line value as the API would take it. It refuses nothing: what cannot be
        read as the option's type stays text, for :func:`check_value` to refuse in the same
        words as from the API."""
        return text


def _number(text: str) -> Any:
    """``text`` as an int (an integer literal), else a float, else itself."""
    for kind in (int, float):
        try:
            return kind(text.strip())
        except ValueError:
            pass
    return text


def _is_number(value: Any) -> bool:
    """A real number, not a bool: ``True`` is 1 to Python, but an option set to true is a mistake."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def _bound(x: float) -> str:
    return f"{x:g}"


@dataclass(frozen=True)
class Interval(Constraint):
    """A finite real number between ``low`` and ``high`` (``None``: no bound on that side).

    ``closed`` says which ends belong: ``"both"``, ``"left"``, ``"right"`` or ``"neither"``.
    NaN and the infinities never do, whatever the bounds; a bool is not a number here.
    """

    low: float | None = None
    high: float | None = None
    closed: str = "both"

    def __post_init__(self) -> None:
        if self.closed not in ("both", "left", "right", "neither"):
            raise ValueError(f"closed must be both, left, right or neither, not {self.closed!r}")

    @classmethod
    def positive(cls) -> Interval:
        """A finite number greater than 0."""
        return cls(0.0, None, closed="neither")

    @classmethod
    def at_least(cls, low: float) -> Interval:
        """A finite number of at least ``low``."""
        return cls(low, None, closed="left")

    def accepts(self, value: Any) -> bool:
        if not _is_number(value):
            return False
        try:
            x = float(value)
        except OverflowError:  # an int beyond the float range
            return False
        if not math.isfinite(x):
            return False
        if self.low is not None and not (x >= self.low if self.closed in ("both", "left") else x > self.low):
            return False
        return self.high is None or (x <= self.high if self.closed in ("both", "right") else x < self.high)

    def describe(self) -> str:
        low_in, high_in = self.closed in ("both", "left"), self.closed in ("both", "right")
        if self.low is not None and self.high is not None:
            text = f"a finite number in {'[' if low_in else '('}{_bound(self.low)}, {_bound(self.high)}{']' if high_in else ')'}"
        elif self.low is not None:
            text = f"a finite number {'of at least' if low_in else 'greater than'} {_bound(self.low)}"
        elif self.high is not None:
            text = f"a finite number {'of at most' if high_in else 'less than'} {_bound(self.high)}"
        else:
            text = "a finite number"
        return text

    def parse(self, text: str) -> Any:
        try:
            return float(text.strip())
        except ValueError:
            return text


@dataclass(frozen=True)
class Integer(Constraint):
    """An integer (not a bool, not a float such as 2.0) of at least ``low`` (``None``: any)."""

    low: int | None = None

    def accepts(self, value: Any) -> bool:
        if not isinstance(value, numbers.Integral) or isinstance(value, bool | np.bool_):
            return False
        return self.low is None or value >= self.low

    def describe(self) -> str:
        return "an integer" if self.low is None else f"an integer of at least {self.low}"

    def parse(self, text: str) -> Any:
        return _number(text)  # 1.5 stays 1.5, for the check to say it is no integer


@dataclass(frozen=True)
class Boolean(Constraint):
    """True or False (numpy's too); not 0 or 1, and not a string such as ``"no"``, which is true."""

    def accepts(self, value: Any) -> bool:
        return isinstance(value, bool | np.bool_)

    def describe(self) -> str:
        return "true or false"


@dataclass(frozen=True)
class Choice(Constraint):
    """One of ``values`` (compared by equality; a bool never matches a number)."""

    values: tuple

    def accepts(self, value: Any) -> bool:
        flag = isinstance(value, bool | np.bool_)
        try:
            return any(isinstance(v, bool) == flag and bool(value == v) for v in self.values)
        except (TypeError, ValueError):  # a value that does not compare to one (an array)
            return False

    def describe(self) -> str:
        return "one of " + ", ".join(map(repr, self.values))

    def parse(self, text: str) -> Any:
        return next((v for v in self.values if str(v) == text), text)


@dataclass(frozen=True)
class NoneOr(Constraint):
    """``None``, or a value ``inner`` accepts."""

    inner: Constraint

    def accepts(self, value: Any) -> bool:
        return value is None or self.inner.accepts(value)

    def describe(self) -> str:
        return f"None or {self.inner.describe()}"

    def parse(self, text: str) -> Any:
        return None if text.strip().lower() == "none" else self.inner.parse(text)


def option(default: Any, constraint: Constraint, text: str, label: str = "") -> Any:
    """A planner dataclass field: its default, its constraint, its help ``text`` and, optionally,
    what it is in a few words (named in error messages beside the field's name)."""
    metadata = {"help": text, "constraint": constraint}
    if label:
        metadata["label"] = label
    return dataclasses.field(default=default, metadata=metadata)


def constraint_of(f: dataclasses.Field) -> Constraint | None:
    """The constraint declared on field ``f`` (None for a field that declares none)."""
    return f.metadata.get("constraint")


def check_value(planner: str, name: str, value: Any, constraint: Constraint, label: str = "") -> None:
    """Raise :class:`OptionError` unless ``constraint`` accepts ``value``, naming the planner,
    the option (and its label) and what was expected:
    ``sst option delta_s (witness radius) must be a finite number greater than 0, got -1``."""
    if not constraint.accepts(value):
        what = f"{name} ({label})" if label else name
        raise OptionError(
            name, f"{planner} option {what} must be {constraint.describe()}, got {_shown(value)}"
        )


def _shown(value: Any) -> str:
    """A value as an error shows it: a whole float as an integer, so that ``-1`` from the API,
    ``--delta-s -1`` (read as -1.0) and ``delta_s: -1`` in a config read the same."""
    if isinstance(value, float | np.floating) and float(value).is_integer() and abs(value) < 2**53:
        return str(int(value))
    return short_repr(value)


def check_options(planner: Any) -> None:
    """Check every declared field of a planner dataclass instance (see :func:`check_value`);
    the planner is named by its ``name``."""
    for f in dataclasses.fields(planner):
        constraint = constraint_of(f)
        if constraint is not None:
            check_value(
                planner.name, f.name, getattr(planner, f.name), constraint, f.metadata.get("label", "")
            )


def parse_text(f: dataclasses.Field, text: str) -> Any:
    """The value of field ``f`` that a command-line ``text`` stands for, read by the field's
    constraint (:meth:`Constraint.parse`): ``"0.5"`` is 0.5 for a number, ``"3"`` is 3 for an
    integer; text that is no such value is passed on as it is, for the planner to refuse."""
    constraint = constraint_of(f)
    return text if constraint is None else constraint.parse(text)


def describe(fields: Sequence[dataclasses.Field]) -> str:
    """The constraints of ``fields`` (one option, as several planners declare it), for a help
    text: ``"a finite number in [0, 1)"``, or each different one once, joined by ``"; "``."""
    texts = [c.describe() for c in map(constraint_of, fields) if c is not None]
    return "; ".join(dict.fromkeys(texts))
