"""The numbers of one run record (its outcome, its best cost over time, its first path) and the
quantiles the report takes over runs, with the report's default times."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from ..errors import InvalidInputError
from .runner import FAILED_STATUSES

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


def _seconds(x: float) -> str:
    return f"{x:.3g}"
