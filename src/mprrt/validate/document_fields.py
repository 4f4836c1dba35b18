"""Defensive readers of a path document's JSON values (numbers, poses, rows of numbers): each
value that is not what it should be becomes a problem, never an exception."""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np

from .report import _short


class _Fields:
    """Defensive readers for a JSON document; each failure becomes a problem."""

    def __init__(self, problems: list[str]) -> None:
        self.problems = problems

    def number(self, value: Any, what: str) -> float | None:
        if not _is_number(value):
            self.problems.append(f"{what} must be a number, got {value!r}")
            return None
        if not math.isfinite(value):
            self.problems.append(f"{what} must be finite, got {value!r}")
            return None
        return float(value)

    def array(self, value: Any, what: str, width: int) -> np.ndarray | None:
        """One row of ``width`` finite numbers, or a list of such rows."""
        arr = None
        if isinstance(value, (list, tuple)):
            if value and all(isinstance(row, (list, tuple)) for row in value):
                if all(len(row) == width for row in value) and _all_numbers(
                    list(itertools.chain.from_iterable(value))
                ):
                    arr = np.array(value, dtype=np.float64)
            elif len(value) == width and _all_numbers(value):
                arr = np.array(value, dtype=np.float64)
        if arr is None:
            self.problems.append(f"{what} must be {width} numbers per row, got {_short(value)}")
            return None
        if not np.all(np.isfinite(arr)):
            self.problems.append(f"{what} must be finite numbers, got {_short(value)}")
            return None
        return arr

    def pose(self, value: Any, what: str) -> np.ndarray | None:
        arr = self.array(value, what, 3)
        if arr is not None and arr.ndim != 1:
            self.problems.append(f"{what} must be one pose [x, y, yaw]")
            return None
        return arr

    def poses(self, value: Any, what: str) -> np.ndarray | None:
        arr = self.array(value, what, 3)
        if arr is not None and (arr.ndim != 2 or len(arr) == 0):
            self.problems.append(f"{what} must be a non-empty list of poses [x, y, yaw]")
            return None
        return arr


def _all_numbers(values: Sequence[Any]) -> bool:
    """Whether every value passes :func:`_is_number`; a path file's poses (plain floats, as JSON
    gives them, some ints) are told apart by their types at once, not value by value."""
    kinds = set(map(type, values))
    if kinds <= {float}:
        return True
    if kinds <= {float, int}:
        return all(abs(v) < 2**1024 for v in values if type(v) is int)
    return all(_is_number(v) for v in values)


def _is_number(value: Any) -> bool:
    if isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_)):
        return abs(int(value)) < 2**1024  # a larger int has no float: isfinite() would raise
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _close(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-9)
