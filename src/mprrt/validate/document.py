"""validate_document(): the check of a ``mprrt-path/1`` path-file dict, read as plain data."""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .clearance import _clearance_problems
from .footprint import _footprint_problems, _reach, _read_vertices
from .geometry import _compose, _pose_error, _wrap
from .motions import _bin_problem, _Motion, _motion, _path_cost, _Prim, _prim_from_entry
from .path_check import _goal_problems
from .report import (
    DOC_TOL,
    FORMAT,
    MAX_HEADING_STEP,
    MAX_SPACING,
    SLACK,
    SPACING,
    START_HEADINGS,
    TERMINATIONS,
    ValidationReport,
    _fmt,
    _short,
    allowance,
)

if TYPE_CHECKING:
    from ..world import World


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


def _scale(poses: np.ndarray) -> float:
    """The size of the coordinates in ``poses`` (..., 3), for :func:`allowance`."""
    return float(np.abs(poses[..., :2]).max()) if poses.size else 0.0


def _check_gaps(poses: np.ndarray, what: str, problems: list[str], spacing: float) -> None:
    """Consecutive poses at most ``spacing`` apart, and turning by at most MAX_HEADING_STEP."""
    with np.errstate(over="ignore", invalid="ignore"):
        gaps = np.hypot(*np.diff(poses[:, :2], axis=0).T)
        turns = np.abs(_wrap(np.diff(poses[:, 2])))
    slack = allowance(SLACK, _scale(poses))
    if len(gaps) and not gaps.max() <= spacing + slack:
        j = int(np.argmax(np.where(np.isnan(gaps), np.inf, gaps)))
        problems.append(f"{what}: poses {j} and {j + 1} are {gaps[j]:.6g} apart (more than {spacing:g})")
    if len(turns) and not turns.max() <= MAX_HEADING_STEP + SLACK:
        j = int(np.argmax(np.where(np.isnan(turns), np.inf, turns)))
        problems.append(
            f"{what}: poses {j} and {j + 1} are {turns[j]:.6g} rad apart in heading (more than "
            f"{MAX_HEADING_STEP:g})"
        )


def _off(a: np.ndarray, b: np.ndarray, tol: float, tol_yaw: float = DOC_TOL) -> tuple[bool, float, float]:
    """Whether poses ``a`` and ``b`` differ by more than ``tol`` in position or ``tol_yaw`` in
    heading (NaN counts as more), and by how much."""
    dpos, dyaw = _pose_error(a, b)
    return not (dpos <= tol and dyaw <= tol_yaw), dpos, dyaw


def _track_poses(tracks: list[tuple[str, np.ndarray, _Prim | None]], start: np.ndarray):
    """The poses a path's controller follows: the start, then each segment's primitive samples
    placed at the segment's start, in order; and a function naming the sample pose ``j`` is."""
    parts, firsts, labels = [start[None, :]], [1], []
    for where, seg_start, prim in tracks:
        if prim is None:
            continue
        assert prim.samples is not None
        parts.append(_compose(seg_start, prim.samples))
        labels.append(where)
        firsts.append(firsts[-1] + len(prim.samples))

    def owner(j: int) -> str:
        if j == 0:
            return "the start"
        k = int(np.searchsorted(firsts, j, side="right")) - 1
        return f"{labels[k]} sample {j - firsts[k]}"

    return np.vstack(parts), owner


def _pose_problems(
    poses: np.ndarray,
    start: np.ndarray | None,
    final: np.ndarray | None,
    tracks: list[tuple[str, np.ndarray, _Prim | None]] | None,
    spacing: float,
    problems: list[str],
) -> None:
    """Check ``poses`` against the path: every pose on the motion of its segment, in order.

    With every segment known (``tracks``), the poses must be exactly the start and then each
    segment's samples placed at its start, one for one (within DOC_TOL and rounding): so a pose
    moved off the motion, dropped, repeated, reordered or added is found, and the poses cover
    every segment from its start to its end. Otherwise only the ends are checked. Either way,
    consecutive poses are at most ``spacing`` and MAX_HEADING_STEP apart.
    """
    what = "field 'poses'"
    tol = allowance(DOC_TOL, _scale(poses))
    if tracks is not None and start is not None:
        expected, owner = _track_poses(tracks, start)
        n = min(len(poses), len(expected))
        with np.errstate(over="ignore", invalid="ignore"):
            dpos = np.hypot(poses[:n, 0] - expected[:n, 0], poses[:n, 1] - expected[:n, 1])
            dyaw = np.abs(_wrap(poses[:n, 2] - expected[:n, 2]))
        bad = ~((dpos <= tol) & (dyaw <= DOC_TOL))
        if bad.any():
            j = int(np.argmax(bad))
            problems.append(
                f"{what}: pose {j} {_fmt(poses[j])} is off the path's motion: it should be {owner(j)}, "
                f"{_fmt(expected[j])} (off by {dpos[j]:.3g} in position, {dyaw[j]:.3g} rad in heading; "
                f"{int(bad.sum())} of the first {n} poses are off)"
            )
        if len(poses) != len(expected):
            problems.append(
                f"{what} has {len(poses)} poses, but the path's motion has {len(expected)} (the start, then "
                "each segment's primitive samples in order): "
                + ("poses are missing" if len(poses) < len(expected) else "there are poses beyond its end")
            )
    else:
        if start is not None:
            off, _, _ = _off(poses[0], start, tol)
            if off:
                problems.append(f"{what} starts at {_fmt(poses[0])}, not at the start {_fmt(start)}")
        if final is not None:
            off, _, _ = _off(poses[-1], final, tol)
            if off:
                problems.append(f"{what} ends at {_fmt(poses[-1])}, not at the path's end {_fmt(final)}")
    _check_gaps(poses, what, problems, spacing)


def _close(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-9)


def validate_document(doc: dict, world: World, *, check_goal: bool = True) -> ValidationReport:
    """Check a ``mprrt-path/1`` path-file dict against ``world``.

    Besides what :func:`validate` checks (chain, continuous clearance of the document's robot,
    heading bins, goal), the document must be self-consistent: the format tag; the robot, its
    ``robot`` field (``{"shape": "disc", "radius": r}`` or ``{"shape": "polygon", "vertices":
    [[x, y], ...]}``, a simple polygon) or, in older files, ``robot_radius`` alone, which must
    otherwise agree with it (a disc's radius, a footprint's reach); a heading-dependent set's
    ``primitive_set.headings`` and each primitive's ``start_bin``, the bin each segment's start
    heading is nearest to; every primitive's ``end`` and ``samples`` on its analytic motion
    (within 1e-6, last sample equal to the end, samples at most ``primitive_set.spacing``
    apart, 0.05 when the document gives none, starting within that of the origin); segments
    chained from ``start``; ``length`` equal to the sum over the segments and ``cost`` to their
    cost under ``cost_model`` (each reverse primitive's cost times ``reverse_penalty``, plus
    ``gear_change_penalty`` at each change of direction; 1.0 and 0.0 when absent), within a
    relative 1e-6; ``poses``, what a controller follows, exactly the start and then each
    segment's primitive samples placed at the segment's start, in order, one for one (so every
    pose lies on its segment's motion at the arc length the spacing gives, and the poses cover
    every segment from its start to its end); the spacing at most 0.1 (``MAX_SPACING``) and
    consecutive poses and samples at most the spacing and 0.1 rad (``MAX_HEADING_STEP``) apart.
    Position tolerances are 1e-6 (1e-9 for the spacing) plus 16 ulps of the coordinates'
    size, so rounding near a far origin (1e9) is never a failure; headings are to 1e-6 rad.
    ``termination``, when
    present, one of ``goal``, ``time``, ``iterations``, ``exhausted`` and ``converged``;
    ``start_heading``, when present, ``given`` or ``free`` (a free start heading: ``start``
    holds the heading the planner chose, and is checked like any other).

    Parameters
    ----------
    doc : dict
        The parsed JSON document. Only the world is taken from mprrt; the document is read as
        plain data.
    world : mprrt.world.World
    check_goal : bool
        Also require the final pose in ``doc["goal"]`` and ``doc["reached_goal"]`` true.

    Returns
    -------
    ValidationReport
        Malformed documents (missing fields, wrong types) give problems, never exceptions.
        ``reached_goal`` is ``None`` when ``check_goal`` is false.
    """
    problems: list[str] = []
    fields = _Fields(problems)
    if not isinstance(doc, Mapping):
        problems.append(f"path document must be a mapping, got {type(doc).__name__}")
        return ValidationReport(False, tuple(problems), -math.inf, None if not check_goal else False)
    if doc.get("format") != FORMAT:
        problems.append(f"field 'format' must be {FORMAT!r}, got {doc.get('format')!r}")
    footprint = None
    if doc.get("robot") is None:
        radius = fields.number(doc.get("robot_radius"), "field 'robot_radius'")
        if radius is not None and radius < 0:
            problems.append(f"field 'robot_radius' must be >= 0, got {radius}")
            radius = None
    else:
        radius, footprint = _document_robot(doc, fields)
    reverse_penalty, gear_change_penalty = _cost_model(doc.get("cost_model"), fields)
    start = fields.pose(doc.get("start"), "field 'start'")
    # "free": the problem gave no start heading, and "start" holds the one the planner chose,
    # which the segments chain from like any other; absent (older files) means "given".
    heading = doc.get("start_heading", "given")
    if heading not in START_HEADINGS:
        problems.append(
            f"field 'start_heading' must be one of {', '.join(START_HEADINGS)}, got {_short(heading)}"
        )

    segments = doc.get("segments")
    if not isinstance(segments, list):
        problems.append(f"field 'segments' must be a list, got {_short(segments)}")
        segments = []
    pset = doc.get("primitive_set")
    entries: Iterable[Any] = []
    if isinstance(pset, Mapping) and isinstance(pset.get("primitives"), list):
        entries = pset["primitives"]
    elif pset is not None or segments:
        problems.append("field 'primitive_set' must be a mapping with a list 'primitives'")
    spacing = SPACING
    if isinstance(pset, Mapping) and "spacing" in pset:
        declared = fields.number(pset.get("spacing"), "field 'primitive_set.spacing'")
        if declared is not None and 0 < declared <= MAX_SPACING:
            spacing = declared
        elif declared is not None:
            problems.append(
                f"field 'primitive_set.spacing' must be > 0 and at most {MAX_SPACING:g} (the poses a "
                f"controller follows are at most that far apart), got {declared:g}"
            )
            spacing = MAX_SPACING if declared > 0 else SPACING
    prims = [_prim_from_entry(e, i, fields, spacing) for i, e in enumerate(entries)]
    headings = _headings(pset, prims, fields) if isinstance(pset, Mapping) else None

    motions: list[_Motion] = []
    tracks: list[tuple[str, np.ndarray, _Prim | None]] = []
    chain: list[_Prim] = []
    unbuilt = radius is None
    length_sum, sums_known = 0.0, True
    previous_end = start
    for k, seg in enumerate(segments):
        where = f"segment {k}"
        if not isinstance(seg, Mapping):
            problems.append(f"{where} must be a mapping, got {_short(seg)}")
            unbuilt, sums_known = True, False
            previous_end = None
            continue
        index = seg.get("primitive")
        seg_start = fields.pose(seg.get("start"), f"{where} start")
        seg_end = fields.pose(seg.get("end"), f"{where} end")
        if not isinstance(index, numbers.Integral) or isinstance(index, bool) or not 0 <= index < len(prims):
            problems.append(f"{where}: primitive index {index!r} is outside 0..{len(prims) - 1}")
            prim = None
        else:
            prim = prims[index]
            where = f"segment {k} (primitive {index} {prim.name if prim else '?'!r})"
        if seg_start is not None and previous_end is not None:
            off, _, _ = _off(seg_start, previous_end, allowance(DOC_TOL, _scale(seg_start)))
            if off:
                what = "the document start" if k == 0 else f"segment {k - 1} end"
                problems.append(f"{where}: start {_fmt(seg_start)} is not {what} {_fmt(previous_end)}")
        previous_end = seg_end
        if prim is None or prim.cost is None:
            sums_known = False
        else:
            chain.append(prim)
            length_sum += prim.length
        if prim is not None and seg_start is not None and headings is not None and prim.start_bin is not None:
            problem = _bin_problem(where, float(seg_start[2]), prim.start_bin, headings)
            if problem:
                problems.append(problem)
        if prim is None or seg_start is None:
            unbuilt = True
            continue
        end = _compose(seg_start, prim.local_end())
        if seg_end is not None:
            off, dpos, dyaw = _off(seg_end, end, allowance(DOC_TOL, _scale(seg_start)))
            if off:
                problems.append(
                    f"{where}: end {_fmt(seg_end)} is not where the primitive ends from its start, "
                    f"{_fmt(end)} (off by {dpos:.3g} in position, {dyaw:.3g} rad in heading)"
                )
        motions.append(_motion(where, seg_start, prim))
        tracks.append((where, seg_start, prim))
    if not segments and start is not None:
        motions.append(_Motion("start", lines=[start[None, :2].copy()]))
        tracks.append(("start", start, None))
    final = previous_end

    if sums_known:
        cost_sum = _path_cost(chain, reverse_penalty, gear_change_penalty)
        for key, total in (("cost", cost_sum), ("length", length_sum)):
            value = doc.get(key)
            if value is None and not segments:
                continue
            number = fields.number(value, f"field {key!r}")
            if number is not None and not _close(number, total):
                model = ""
                if key == "cost" and (reverse_penalty, gear_change_penalty) != (1.0, 0.0):
                    model = (
                        f" (with reverse_penalty {reverse_penalty:g} and gear_change_penalty "
                        f"{gear_change_penalty:g})"
                    )
                problems.append(
                    f"field {key!r} is {number:.9g} but the segments' primitives sum to {total:.9g}{model}"
                )

    poses = fields.poses(doc.get("poses"), "field 'poses'")
    if poses is not None:
        built = [t for t in tracks if t[2] is not None]
        known = built if len(built) == len(segments) else None  # every segment's motion known
        _pose_problems(poses, start, final, known, spacing, problems)

    termination = doc.get("termination")
    if "termination" in doc and termination not in TERMINATIONS:
        problems.append(
            f"field 'termination' must be one of {', '.join(TERMINATIONS)}, got {_short(termination)}"
        )

    if footprint is not None:
        min_clear = _footprint_problems(tracks, world, footprint, problems)
    else:
        min_clear = _clearance_problems(motions, world, 0.0 if radius is None else radius, problems)
    if unbuilt:
        min_clear = -math.inf

    reached: bool | None = None
    if check_goal:
        reached = _document_goal(doc, final, fields)
    return ValidationReport(not problems, tuple(problems), min_clear, reached)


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
