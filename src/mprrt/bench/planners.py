"""The planners a sweep may name: mprrt's own (the registry) and, with the ``[ompl]`` extra,
OMPL's control planners (``oc.RRT``, ``oc.KPIECE1``, ...) and geometric Dubins planners
(``og.RRT``, ...), run by :mod:`mprrt.bench.ompl_planners`."""

from __future__ import annotations

import json
import math
import typing
from typing import Any

from .._yamlfile import short_repr
from ..errors import InvalidInputError

__all__ = ["OptionError", "check_planner", "is_ompl"]


class OptionError(InvalidInputError):
    """A planner option that cannot run; :attr:`option` names it (a config says where it is).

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


#: What a value of each option type must be, in words (the planners' options are these).
_EXPECTED = {float: "a number", int: "an integer", bool: "true or false"}


def is_ompl(name: str) -> bool:
    """True for an OMPL planner's name (``oc.*`` or ``og.*``)."""
    return name.startswith(("oc.", "og."))


def _plain(options: dict, name: str) -> dict:
    """Options as JSON data: what a run's key and record hold."""
    for key, value in options.items():
        if isinstance(value, float) and not math.isfinite(value):
            raise OptionError(key, f"{name} option {key!r} must be finite, got {value!r}")
    try:
        return json.loads(json.dumps(options, allow_nan=False, sort_keys=True))
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"{name} options must be numbers, strings or booleans, got {options!r}"
        ) from None


def check_planner(name: str, options: dict, *, keep_going: bool = False) -> dict:
    """Check that ``name`` runs with ``options``; return the options as JSON data.

    Raises
    ------
    mprrt.errors.InvalidInputError
        An unknown planner or option, a bad option value, ``keep_going`` for a planner it
        means nothing to, or an OMPL planner without OMPL installed.
    """
    options = _plain(options, name)
    if is_ompl(name):
        from .ompl_planners import check_ompl_planner

        if keep_going:
            raise InvalidInputError(f"keep_going is for mprrt's rrt; {name} runs as OMPL runs it")
        return check_ompl_planner(name, options)
    from ..planning import make_planner
    from ..planning.registry import REGISTRY

    if name not in REGISTRY:
        raise InvalidInputError(
            f"unknown planner {name!r}: mprrt's are {', '.join(REGISTRY)}; OMPL's are named oc.* or og.* "
            "(oc.RRT, og.RRTstar, ...) and need the [ompl] extra"
        )
    entry = REGISTRY[name]
    if keep_going and (entry.anytime or entry.kernels != "rrt"):
        raise InvalidInputError(
            f"keep_going is for rrt and rrt-faithful, which stop at their first path, not {name}"
        )
    _check_types(entry, options)
    try:
        make_planner(name, **options)
    except InvalidInputError:
        # The planner's own message says what is wrong but not always under which name: the
        # option that fails alone is the one (several may only fail together: then none is named).
        for key, value in options.items():
            try:
                make_planner(name, **{key: value})
            except InvalidInputError as exc:
                raise OptionError(key, str(exc)) from None
        raise
    return options


def _fits(value: Any, kind: type) -> bool:
    if kind is bool:
        return isinstance(value, bool)
    if isinstance(value, bool):  # (True is an int to Python, not to a config)
        return False
    return isinstance(value, int) if kind is int else isinstance(value, (int, float))


def _check_types(entry, options: dict) -> None:
    """Refuse an option whose value is not of its field's type, naming the option."""
    hints = typing.get_type_hints(entry.cls)
    for f in entry.fields():
        kind = hints.get(f.name)
        if f.name in options and kind in _EXPECTED and not _fits(options[f.name], kind):
            raise OptionError(
                f.name,
                f"{entry.name} option {f.name!r} expects {_EXPECTED[kind]}, got {short_repr(options[f.name])}",
            )
