"""Small validators shared by the public constructors; each names the value at fault."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .errors import InvalidInputError


def finite_float(value: object, what: str, *, error: type[Exception] = InvalidInputError) -> float:
    """Return ``value`` as a finite float, or raise naming ``what``."""
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int beyond the float range
        raise error(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(number):
        raise error(f"{what} must be finite, got {value!r}")
    return number


def no_bools(value: object, what: str, *, error: type[Exception] = InvalidInputError) -> None:
    """Refuse ``true``/``false`` anywhere in nested lists where numbers belong: Python and numpy
    would read them as 1 and 0. Iterative, so any depth is fine."""
    stack = [value]
    while stack:
        v = stack.pop()
        if isinstance(v, (bool, np.bool_)):
            raise error(f"{what} must be numbers, got the boolean {v!r}")
        if isinstance(v, (list, tuple)):
            stack.extend(v)


def positive_float(value: object, what: str, *, error: type[Exception] = InvalidInputError) -> float:
    """Return ``value`` as a finite float greater than zero."""
    number = finite_float(value, what, error=error)
    if number <= 0.0:
        raise error(f"{what} must be greater than 0, got {value!r}")
    return number


def finite_array(
    value: object,
    what: str,
    shape: Sequence[int | None],
    *,
    error: type[Exception] = InvalidInputError,
) -> np.ndarray:
    """Return ``value`` as a finite float64 array whose shape matches ``shape``.

    ``None`` in ``shape`` accepts any length along that axis.
    """
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{what} must be numbers, got {value!r}") from None
    expected = "(" + ", ".join("N" if n is None else str(n) for n in shape) + ")"
    if arr.ndim != len(shape) or any(
        n is not None and n != m for n, m in zip(shape, arr.shape, strict=False)
    ):
        raise error(f"{what} must have shape {expected}, got {value!r}")
    if not np.all(np.isfinite(arr)):
        raise error(f"{what} must be finite numbers, got {value!r}")
    return arr
