"""The planners a sweep may name: mprrt's own (the registry) and, with the ``[ompl]`` extra,
OMPL's control planners (``oc.RRT``, ``oc.KPIECE1``, ...) and geometric Dubins planners
(``og.RRT``, ...), run by :mod:`mprrt.bench.ompl_planners`."""

from __future__ import annotations

import json
import math

from ..errors import InvalidInputError
from ..planning.options import OptionError

__all__ = ["OptionError", "check_planner", "is_ompl"]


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
    if is_ompl(name):
        from .ompl_planners import check_ompl_planner

        options = _plain(options, name)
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
    # The planner checks each option against its declared constraint
    # (:mod:`mprrt.planning.options`), so a bad value reads as it does from the API and the
    # command line; the error names the option, for the config to say where it is.
    make_planner(name, **options)
    return _plain(options, name)
