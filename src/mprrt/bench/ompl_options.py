"""OMPL planners' options: a planner's parameters as ``printSettings`` declares them, each set
through its setter with its value converted and checked (OMPL's ``ParamSet`` is not reachable
from the bindings). Used by :mod:`mprrt.bench.ompl_planners`.
"""

from __future__ import annotations

import math
import re
from typing import Any

from ..errors import InvalidInputError

__all__ = ["apply_options", "declared"]

# Setters whose names are not the parameter's in camel case.
_SETTERS = {
    "delay_collision_checking": "setDelayCC",
    "use_admissible_heuristic": "setAdmissibleCostToCome",
    "number_sampling_attempts": "setNumSamplingAttempts",
    "ordering_batch_size": "setBatchSize",
    "use_k_nearest": ("setKNearest", "setUseKNearest"),
    "failed_expansion_score_factor": "setFailedExpansionCellScoreFactor",
    "delay_rewiring_to_first_solution": "setDelayRewiringUntilInitialSolution",
    "drop_unconnected_samples_on_prune": "setDropSamplesOnPrune",
    "find_approximate_solutions": "setConsiderApproximateSolutions",
    "prune_threshold_as_fractional_cost_change": "setPruneThresholdFraction",
    "stop_on_each_solution_improvement": "setStopOnSolnImprovement",
    "use_graph_pruning": "setPruning",
    "use_just_in_time_sampling": "setJustInTimeSampling",
    "use_strict_queue_ordering": "setStrictQueueOrdering",
}


# Parameters whose values OMPL takes without complaint but which make no sense outside these.
_RANGES = {
    "goal_bias": (0.0, 1.0),
    "border_fraction": (0.0, 1.0),
    "min_valid_path_fraction": (0.0, 1.0),
    "range": (0.0, math.inf),
    "rewire_factor": (0.0, math.inf),
    "radius_multiplier": (0.0, math.inf),
}


def declared(planner) -> dict[str, str]:
    """The planner's parameters as ``printSettings`` lists them: ``{name: current value}``."""
    return dict(re.findall(r"^(\w+) = (.*)$", planner.printSettings(), re.M))


def _setter(planner, param: str):
    names = _SETTERS.get(param, ())
    names = (names,) if isinstance(names, str) else names
    for attr in (*names, "set" + "".join(w.capitalize() for w in param.split("_"))):
        if hasattr(planner, attr):
            return getattr(planner, attr)
    return None


def _settable(planner) -> list[str]:
    return sorted(p for p in declared(planner) if _setter(planner, p) is not None)


def _converted(name: str, param: str, value: Any, setter) -> Any:
    """``value`` as the setter's argument type (read from its signature), checked."""
    match = re.search(r"\(self, \w+: (\w+)\)", setter.__doc__ or "")
    kind = match.group(1) if match else "float"
    where = f"{name} option {param!r}"
    if kind == "bool":
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.lower() in ("true", "false", "1", "0"):
            return value.lower() in ("true", "1")
        raise InvalidInputError(f"{where} must be true or false, got {value!r}")
    if isinstance(value, bool):
        raise InvalidInputError(f"{where} must be a number, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{where} must be a number, got {value!r}") from None
    low, high = _RANGES.get(param, (-math.inf, math.inf))
    if not (math.isfinite(number) and low <= number <= high):
        span = f"from {low:g} to {high:g}" if math.isfinite(high) else f"at least {low:g}"
        raise InvalidInputError(f"{where} must be a finite number {span}, got {value!r}")
    if kind == "int":
        if number != int(number) or number < 0:
            raise InvalidInputError(f"{where} must be a whole number >= 0, got {value!r}")
        return int(number)
    return number


def apply_options(planner, name: str, options: dict) -> None:
    """Set each of ``options`` on ``planner`` (OMPL planner ``name``) through its setter, refusing
    an unknown parameter, one whose setter the bindings lack, or a value of the wrong kind."""
    from ..planning.options import OptionError  # (names its parameter, for a config to say where)

    params = declared(planner)
    for param, value in options.items():
        if param not in params:
            listed = ", ".join(sorted(params)) or "none"
            raise OptionError(param, f"{name} has no parameter {param!r}: its parameters are {listed}")
        setter = _setter(planner, param)
        if setter is None:
            settable = ", ".join(_settable(planner)) or "none"
            raise OptionError(
                param,
                f"{name} parameter {param!r} cannot be set: OMPL's Python bindings do not expose its "
                f"setter (those that can be set: {settable})",
            )
        try:
            converted = _converted(name, param, value, setter)
        except InvalidInputError as exc:
            raise OptionError(param, str(exc)) from None
        setter(converted)
