"""Argument checks of the animations: each names the value at fault, before anything is drawn."""

from __future__ import annotations

import math
import os
import shutil
from pathlib import Path as FilePath
from typing import NamedTuple

import numpy as np

from ...errors import InvalidInputError
from ...planning.problem import Goal, size_on_map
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


def _robot_on(robot: object, world: World) -> Robot:
    """``robot`` as a Robot (a positive number is a disc of that radius), sized for ``world``."""
    if isinstance(robot, Robot):
        size_on_map(robot.reach, "robot radius" if robot.shape == "disc" else "robot reach", world)
        return robot
    if isinstance(robot, bool) or not isinstance(robot, (int, float, np.integer, np.floating)):
        raise InvalidInputError(
            f"robot must be a mprrt.Robot or a number (the radius of a disc), got {robot!r}"
        )
    return Robot.disc(size_on_map(robot, "robot radius", world))


def resolve_subject(subject: object, world: object, robot: object, goal: object) -> Subject:
    """Resolve :func:`animate_path`'s ``subject``: a PlanResult carries the rest, a Path does not.

    Raises
    ------
    InvalidInputError
        For a result given with ``world``, ``robot`` or ``goal``, a result without a path, a Path
        without ``world`` or ``robot``, or a value of the wrong kind or size.
    """
    if isinstance(subject, PlanResult):
        given = [n for n, v in (("world", world), ("robot", robot), ("goal", goal)) if v is not None]
        if given:
            raise InvalidInputError(
                f"{', '.join(given)} given with a PlanResult: a result carries its world, robot and "
                "goal (result.problem); pass the result alone, or its path with them"
            )
        if subject.path is None:
            raise InvalidInputError(f"the result holds no path to animate (status {subject.status})")
        return Subject(subject.path, subject.world, subject.robot, subject.goal)
    if not isinstance(subject, Path):
        raise InvalidInputError(
            f"subject must be an mprrt PlanResult or an mprrt Path, got {type(subject).__name__}"
        )
    for name, value in (("world", world), ("robot", robot)):
        if value is None:
            raise InvalidInputError(
                f"animating a Path needs {name}=: a path does not carry its {name} (a PlanResult does)"
            )
    if not isinstance(world, World):
        raise InvalidInputError(f"world must be an mprrt World, got {type(world).__name__}")
    if goal is not None:
        if not isinstance(goal, Goal):
            raise InvalidInputError(f"goal must be an mprrt Goal, got {type(goal).__name__}")
        size_on_map(goal.tolerance, "goal tolerance", world)
    return Subject(subject, world, _robot_on(robot, world), goal)
