"""The parts of a path document checked on their own: its robot, its cost model, its goal, and
its primitive set's spacing and heading bins."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from .document_fields import _close, _Fields
from .footprint import _reach, _read_vertices
from .geometry import _wrap
from .motions import _Prim, _prim_from_entry
from .path_check import _goal_problems
from .report import MAX_SPACING, SPACING, _short


def _document_goal(doc: Mapping[str, Any], final: np.ndarray | None, fields: _Fields) -> bool:
    """Check ``doc["goal"]`` against the final pose and the ``reached_goal`` claim."""
    problems = fields.problems
    claim = doc.get("reached_goal")
    if claim is not True:
        problems.append(f"field 'reached_goal' must be true, got {claim!r}")
    goal = doc.get("goal")
    if not isinstance(goal, Mapping):
        problems.append(f"field 'goal' must be a mapping, got {_short(goal)}")
        return False
    before = len(problems)
    position = fields.array(goal.get("position"), "goal position", 2)
    if position is not None and position.ndim != 1:
        problems.append("goal position must be [x, y]")
    tolerance = fields.number(goal.get("tolerance"), "goal tolerance")
    if tolerance is not None and tolerance <= 0:
        problems.append(f"goal tolerance must be > 0, got {tolerance}")
    yaw = yaw_tol = None
    if goal.get("yaw") is not None:
        yaw = fields.number(goal.get("yaw"), "goal yaw")
        if goal.get("yaw_tolerance") is not None:
            yaw_tol = fields.number(goal.get("yaw_tolerance"), "goal yaw_tolerance")
            if yaw_tol is not None and not 0 < yaw_tol <= math.pi:
                problems.append(f"goal yaw_tolerance must be in (0, pi], got {yaw_tol}")
    if len(problems) > before or final is None:
        return False
    assert position is not None and tolerance is not None
    return _goal_problems(final, position, tolerance, yaw, yaw_tol, problems)


def _document_robot(doc: Mapping[str, Any], fields: _Fields) -> tuple[float | None, np.ndarray | None]:
    """The document's ``robot`` field: a disc's radius, or a footprint's reach and vertices;
    ``robot_radius``, when given too, must agree (a disc's radius, a footprint's reach)."""
    problems = fields.problems
    robot = doc["robot"]
    if not isinstance(robot, Mapping) or robot.get("shape") not in ("disc", "polygon"):
        problems.append(
            f"field 'robot' must be a mapping with shape 'disc' or 'polygon', got {_short(robot)}"
        )
        return None, None
    declared = None
    if doc.get("robot_radius") is not None:
        declared = fields.number(doc.get("robot_radius"), "field 'robot_radius'")
    if robot["shape"] == "disc":
        radius = fields.number(robot.get("radius"), "field 'robot' radius")
        if radius is None or radius < 0:
            if radius is not None:
                problems.append(f"field 'robot' radius must be >= 0, got {radius}")
            return None, None
        if declared is not None and not _close(declared, radius):
            problems.append(
                f"field 'robot_radius' {declared:.9g} disagrees with the radius {radius:.9g} of field 'robot'"
            )
        return radius, None
    verts, problem = _read_vertices(robot.get("vertices"), "field 'robot' vertices")
    if verts is None:
        problems.append(str(problem))
        return None, None
    reach = _reach(verts)
    if declared is not None and not _close(declared, reach):
        problems.append(
            f"field 'robot_radius' {declared:.9g} is not the reach {reach:.9g} of the footprint in field 'robot'"
        )
    return reach, verts


def _cost_model(value: Any, fields: _Fields) -> tuple[float, float]:
    """``cost_model``'s ``reverse_penalty`` (> 0) and ``gear_change_penalty`` (>= 0); absent
    means 1.0 and 0.0 (a bad value is a problem, and the defaults are used)."""
    if value is None:
        return 1.0, 0.0
    if not isinstance(value, Mapping):
        fields.problems.append(f"field 'cost_model' must be a mapping, got {_short(value)}")
        return 1.0, 0.0
    out = []
    for key, default, positive in (("reverse_penalty", 1.0, True), ("gear_change_penalty", 0.0, False)):
        number = (
            default if value.get(key) is None else fields.number(value.get(key), f"field 'cost_model.{key}'")
        )
        if number is not None and not (number > 0 if positive else number >= 0):
            fields.problems.append(
                f"field 'cost_model.{key}' must be {'> 0' if positive else '>= 0'}, got {number}"
            )
            number = None
        out.append(default if number is None else number)
    return out[0], out[1]


#: Most heading bins a path file's set may have (one per degree, as a PrimitiveSet).
_MAX_BINS = 360


def _headings(pset: Mapping[str, Any], prims: list[_Prim | None], fields: _Fields) -> np.ndarray | None:
    """A heading-dependent set's bin headings, checked with every primitive's ``start_bin``;
    None for a fixed set (no ``headings``: then no primitive may have a ``start_bin``)."""
    problems = fields.problems
    value = pset.get("headings")
    if "resolution" in pset and pset.get("resolution") is not None:
        resolution = fields.number(pset.get("resolution"), "field 'primitive_set.resolution'")
        if resolution is not None and not resolution > 0:
            problems.append(f"field 'primitive_set.resolution' must be > 0, got {resolution}")
    if value is None:
        binned = [i for i, p in enumerate(prims) if p is not None and p.start_bin is not None]
        if binned:
            problems.append(
                f"primitive {binned[0]} has a start_bin but field 'primitive_set.headings' is missing"
            )
        return None
    if not isinstance(value, list) or not 1 <= len(value) <= _MAX_BINS:
        problems.append(
            f"field 'primitive_set.headings' must be a list of 1 to {_MAX_BINS} angles, got {_short(value)}"
        )
        return None
    numbers_ = [fields.number(v, f"field 'primitive_set.headings' [{i}]") for i, v in enumerate(value)]
    if any(v is None for v in numbers_):
        return None
    headings = np.array(numbers_, dtype=np.float64)
    gaps = np.abs(_wrap(headings[:, None] - headings[None, :])) + np.eye(len(headings))
    if (gaps < 1e-9).any():
        i, j = (int(v) for v in np.argwhere(gaps < 1e-9)[0])
        problems.append(f"field 'primitive_set.headings': headings {i} and {j} are the same angle")
        return None
    for i, p in enumerate(prims):
        if p is None:
            continue
        if p.start_bin is None:
            problems.append(f"primitive {i} {p.name!r}: start_bin is missing (the set has headings)")
        elif not p.start_bin < len(headings):
            problems.append(
                f"primitive {i} {p.name!r}: start_bin {p.start_bin} is outside 0..{len(headings) - 1}"
            )
    return headings


def _document_radius(doc: Mapping[str, Any], fields: _Fields) -> tuple[float | None, np.ndarray | None]:
    """The robot's radius (a disc's, a footprint's reach) and footprint vertices (None for a
    disc): from ``robot`` or, in older files, ``robot_radius`` alone."""
    if doc.get("robot") is not None:
        return _document_robot(doc, fields)
    radius = fields.number(doc.get("robot_radius"), "field 'robot_radius'")
    if radius is not None and radius < 0:
        fields.problems.append(f"field 'robot_radius' must be >= 0, got {radius}")
        radius = None
    return radius, None


def _document_primitives(
    pset: Any, has_segments: bool, fields: _Fields
) -> tuple[list[_Prim | None], np.ndarray | None, float]:
    """The primitive set's primitives (None for a malformed entry), its heading bins (None for a
    fixed set) and the spacing its samples and the document's poses keep."""
    entries: Iterable[Any] = []
    if isinstance(pset, Mapping) and isinstance(pset.get("primitives"), list):
        entries = pset["primitives"]
    elif pset is not None or has_segments:
        fields.problems.append("field 'primitive_set' must be a mapping with a list 'primitives'")
    spacing = SPACING
    if isinstance(pset, Mapping) and "spacing" in pset:
        declared = fields.number(pset.get("spacing"), "field 'primitive_set.spacing'")
        if declared is not None and 0 < declared <= MAX_SPACING:
            spacing = declared
        elif declared is not None:
            fields.problems.append(
                f"field 'primitive_set.spacing' must be > 0 and at most {MAX_SPACING:g} (the poses a "
                f"controller follows are at most that far apart), got {declared:g}"
            )
            spacing = MAX_SPACING if declared > 0 else SPACING
    prims = [_prim_from_entry(e, i, fields, spacing) for i, e in enumerate(entries)]
    headings = _headings(pset, prims, fields) if isinstance(pset, Mapping) else None
    return prims, headings, spacing
