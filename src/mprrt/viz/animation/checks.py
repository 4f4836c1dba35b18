"""Argument checks of the animations: each names the value at fault, before anything is drawn."""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path as FilePath
from typing import NamedTuple

import numpy as np

from ...errors import InvalidInputError
from ...planning.problem import Goal
from ...planning.result import Path, PlanResult
from ...robot import Robot
from ...world import World

__all__ = [
    "Subject",
    "check_output",
    "check_path",
    "check_result",
    "check_size",
    "integer",
    "non_negative",
    "positive",
    "resolve_subject",
]

_SUFFIXES = (".gif", ".mp4")
#: Largest image side accepted, pixels.
_MAX_SIDE = 8192


def _number(value: object, name: str) -> float:
    if isinstance(value, bool):
        raise InvalidInputError(f"{name} must be a number, got {value!r}")
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}") from None


def positive(value: object, name: str) -> float:
    """``value`` as a finite float > 0, or InvalidInputError naming ``name``."""
    number = _number(value, name)
    if not math.isfinite(number) or number <= 0.0:
        raise InvalidInputError(f"{name} must be a finite number greater than 0, got {value!r}")
    return number


def non_negative(value: object, name: str) -> float:
    """``value`` as a finite float >= 0, or InvalidInputError naming ``name``."""
    number = _number(value, name)
    if not math.isfinite(number) or number < 0.0:
        raise InvalidInputError(f"{name} must be a finite number >= 0, got {value!r}")
    return number


def integer(value: object, name: str, minimum: int) -> int:
    """``value`` as an int >= ``minimum`` (floats only when integral), naming ``name``."""
    if isinstance(value, bool):
        raise InvalidInputError(f"{name} must be an integer, got {value!r}")
    if isinstance(value, (int, np.integer)):
        number = int(value)
    elif isinstance(value, (float, np.floating)) and math.isfinite(value) and float(value).is_integer():
        number = int(value)
    else:
        raise InvalidInputError(f"{name} must be an integer, got {value!r}")
    if number < minimum:
        raise InvalidInputError(f"{name} must be at least {minimum}, got {value!r}")
    return number


def check_size(size: object, dpi: float) -> tuple[float, float]:
    """``size`` as (width, height) inches giving 16 to 8192 pixels a side at ``dpi``."""
    try:
        w, h = size  # type: ignore[misc]
    except (TypeError, ValueError):
        raise InvalidInputError(f"size must be (width, height) in inches, got {size!r}") from None
    w, h = positive(w, "size"), positive(h, "size")
    for side in (w * dpi, h * dpi):
        if not 16 <= side <= _MAX_SIDE:
            raise InvalidInputError(
                f"size * dpi must give 16 to {_MAX_SIDE} pixels a side, got size={size!r}, dpi={dpi!r}"
            )
    return w, h


def check_path(path: object) -> Path:
    if not isinstance(path, Path):
        raise InvalidInputError(f"path must be an mprrt Path, got {type(path).__name__}")
    return path


def check_result(result: object) -> PlanResult:
    if not isinstance(result, PlanResult):
        raise InvalidInputError(f"result must be an mprrt PlanResult, got {type(result).__name__}")
    return result


def check_output(out: str | os.PathLike) -> tuple[FilePath, str | None]:
    """Check the output path before anything is rendered; return it and ffmpeg's location.

    ffmpeg's location is ``None`` for a ``.gif``, which needs none.
    """
    target = FilePath(out)
    suffix = target.suffix.lower()
    if suffix not in _SUFFIXES:
        shown = repr(target.suffix) if target.suffix else "no suffix"
        raise InvalidInputError(
            f"cannot write an animation to {str(target)!r}: {shown} is not a supported format "
            "(use .gif or .mp4)"
        )
    ffmpeg = None
    if suffix == ".mp4":
        ffmpeg = shutil.which("ffmpeg")
        if ffmpeg is None:
            raise InvalidInputError(
                f"cannot write {str(target)!r}: MP4 needs ffmpeg, and ffmpeg is not on the PATH: "
                "write a .gif instead (or install ffmpeg)"
            )
    if target.is_dir():
        raise InvalidInputError(f"cannot write {str(target)!r}: it is a directory")
    parent = target.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if parent.exists() and not parent.is_dir():
        raise InvalidInputError(f"cannot write {str(target)!r}: {str(parent)!r} is not a directory")
    return target, ffmpeg


class Subject(NamedTuple):
    """What a path animation shows: the path, and the world, robot and goal it is drawn with."""

    path: Path
    world: World
    robot: Robot
    goal: Goal | None


def resolve_subject(result: object) -> Subject:
    """What a path animation of ``result`` shows: its path, and its world, robot and goal.

    Raises
    ------
    InvalidInputError
        For something other than a PlanResult, or a result without a path.
    """
    if not isinstance(result, PlanResult):
        raise InvalidInputError(
            f"result must be an mprrt PlanResult (from mprrt.plan or mprrt.load_plan), got {type(result).__name__}"
        )
    if result.path is None:
        raise InvalidInputError(f"the result holds no path to animate (status {result.status})")
    return Subject(result.path, result.world, result.robot, result.goal)
