"""The small checks of a benchmark config's fields, each failing with one line that names the
file and the field (:class:`ConfigError`), and the parts of a config every run shares: seeds,
budgets, the robot, the costs, the goal."""

from __future__ import annotations

import hashlib
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path as FilePath
from typing import Any

from .._inputs import open_input
from .._yamlfile import short_repr
from ..errors import InvalidInputError
from ..planning.cost import CostModel

__all__ = ["ConfigError"]

#: Most seeds, problems of a scenario file, planners, sets or maps one config may list.
_MAX_ITEMS = 100_000


class ConfigError(InvalidInputError):
    """A benchmark config that cannot run; the message names the file and the field."""


class _Where:
    """Builds the one-line messages: ``<file>: <field>: <what was wrong>``."""

    def __init__(self, source: str) -> None:
        self.source = source

    def error(self, where: str, message: str) -> ConfigError:
        return ConfigError(f"{self.source}: {where}: {message}")

    def mapping(self, value: Any, where: str, allowed: set[str]) -> dict:
        if not isinstance(value, Mapping):
            raise self.error(where, f"expected a mapping, got {short_repr(value)}")
        unknown = sorted(str(k) for k in value if k not in allowed)
        if unknown:
            raise self.error(where, f"unknown key {unknown[0]!r}; expected {', '.join(sorted(allowed))}")
        return dict(value)

    def items(self, value: Any, where: str) -> list:
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
            value = [value]
        if not value:
            raise self.error(where, "the list is empty: name at least one")
        if len(value) > _MAX_ITEMS:
            raise self.error(where, f"{len(value)} entries: at most {_MAX_ITEMS}")
        return list(value)

    def number(self, value: Any, where: str, *, positive: bool = True, integer: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(where, f"expected a number, got {short_repr(value)}")
        if integer and (not isinstance(value, int) or isinstance(value, bool)):
            raise self.error(where, f"expected an integer, got {short_repr(value)}")
        if not _finite(value) or (positive and value <= 0) or (not positive and value < 0):
            bound = "above 0" if positive else "of at least 0"
            raise self.error(where, f"expected a finite number {bound}, got {short_repr(value)}")
        return value

    def text(self, value: Any, where: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.error(where, f"expected a non-empty string, got {short_repr(value)}")
        if len(value) > 200 or any(c in value for c in "\n\r\t"):
            raise self.error(
                where, f"expected a one-line label of at most 200 characters, got {short_repr(value)}"
            )
        return value.strip()

    def floats(self, value: Any, where: str, lengths: tuple[int, ...]) -> list[float]:
        if not isinstance(value, (list, tuple)) or len(value) not in lengths:
            shape = " or ".join(f"{n} numbers" for n in lengths)
            raise self.error(where, f"expected a list of {shape}, got {short_repr(value)}")
        return [self._any(v, f"{where}[{i}]") for i, v in enumerate(value)]

    def _any(self, value: Any, where: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value):
            raise self.error(where, f"expected a finite number, got {short_repr(value)}")
        return float(value)


def _finite(value: float) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:  # an int past a float's range (YAML refuses them; Python callers need not)
        return False


def _sha256(path: FilePath, kind: str = "input") -> str:
    digest = hashlib.sha256()
    with open_input(path, f"{kind} file", InvalidInputError) as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _repeated(values: Sequence) -> Any:
    """The first value listed twice, or None (in linear time: lists may hold 100,000 entries)."""
    seen = set()
    for v in values:
        if v in seen:
            return v
        seen.add(v)
    return None


def _file_entry(text: str, base: FilePath, where: str, w: _Where, kind: str) -> dict:
    if "\x00" in text:  # the system refuses such names with a ValueError, not an OSError
        raise w.error(where, f"{kind} file name {short_repr(text)} contains a NUL character")
    path = (base / text).resolve() if not os.path.isabs(text) else FilePath(text)
    if not os.path.lexists(path):
        raise w.error(where, f"{kind} file {text!r} not found (looked for {path})")
    try:
        digest = _sha256(path, kind)
    except InvalidInputError as exc:  # not a regular file (a FIFO, /dev/zero), or unreadable
        raise w.error(where, f"{kind} file {text!r}: {exc}") from None
    except OSError as exc:
        raise w.error(where, f"cannot read {kind} file {text!r} ({exc.strerror or exc})") from None
    return {"source": text, "path": str(path), "sha256": digest}


def _seeds(value: Any, where: str, w: _Where) -> Sequence[int]:
    if isinstance(value, int) and not isinstance(value, bool):
        if not 1 <= value <= _MAX_ITEMS:
            raise w.error(where, f"expected a count of 1 to {_MAX_ITEMS} seeds, got {value}")
        return range(value)  # (a sequence in constant memory)
    if not isinstance(value, (list, tuple)):  # 1.5, "5", true: not a count, not a list
        raise w.error(where, f"expected a count of seeds or a list of seeds, got {short_repr(value)}")
    seeds = w.items(value, where)
    out = []
    for i, s in enumerate(seeds):
        if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < 2**63:
            raise w.error(f"{where}[{i}]", f"expected a seed, an integer of at least 0, got {short_repr(s)}")
        out.append(s)
    twice = _repeated(out)
    if twice is not None:
        raise w.error(where, f"seed {twice} is listed twice")
    return out


def _budget(value: Any, where: str, w: _Where) -> dict:
    b = w.mapping(value, where, {"time_limit", "max_iterations"})
    out = {"time_limit": None, "max_iterations": None}
    if b.get("time_limit") is not None:
        out["time_limit"] = float(w.number(b["time_limit"], f"{where}.time_limit"))
    if b.get("max_iterations") is not None:
        out["max_iterations"] = int(w.number(b["max_iterations"], f"{where}.max_iterations", integer=True))
    return out


def _robot(value: Any, base: FilePath, w: _Where) -> dict:
    from ..footprint import footprint_robot
    from ..robot import Robot

    r = w.mapping(value, "robot", {"radius", "footprint"})
    if ("radius" in r) == ("footprint" in r):
        raise w.error("robot", "give radius (a disc) or footprint (a polygon), one of them")
    try:
        if "radius" in r:
            robot = Robot.disc(w.number(r["radius"], "robot.radius", positive=False))
        elif isinstance(r["footprint"], str):
            text = r["footprint"]
            candidate = base / text
            # (lexists: a FIFO of that name is read as the file it names, and refused as what it is)
            robot = footprint_robot(
                str(candidate) if "," not in text and os.path.lexists(candidate) else text
            )
        else:
            robot = Robot.polygon(r["footprint"])
    except InvalidInputError as exc:
        raise w.error("robot", str(exc)) from None
    return robot.to_dict()


def _costs(value: Any, w: _Where) -> dict:
    """The ``costs`` section: the penalties of the problems' cost model, each checked as
    :class:`~mprrt.planning.cost.CostModel` checks it (so a sweep refuses what a plan would)."""
    c = w.mapping(value, "costs", {"reverse_penalty", "gear_change_penalty"})
    for key, number in c.items():
        w.number(number, f"costs.{key}", positive=key == "reverse_penalty")
    try:
        return CostModel(**{key: float(number) for key, number in c.items()}).document()
    except InvalidInputError as exc:
        raise w.error("costs", str(exc)) from None


def _goal(xy: Sequence[float], tolerance: float, heading_tolerance: float | None) -> dict:
    return {
        "xy": [float(xy[0]), float(xy[1])],
        "yaw": float(xy[2]) if len(xy) == 3 else None,
        "tolerance": tolerance,
        "yaw_tolerance": None if heading_tolerance is None else math.radians(heading_tolerance),
    }
