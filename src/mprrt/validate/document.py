"""validate_document(): the check of a ``mprrt-path/1`` path-file dict, read as plain data."""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .clearance import _clearance_problems
from .document_fields import _close, _Fields
from .document_sections import _cost_model, _document_goal, _document_primitives, _document_radius
from .footprint import _footprint_problems
from .geometry import _compose, _pose_error, _wrap
from .motions import _bin_problem, _Motion, _motion, _path_cost, _Prim
from .report import (
    DOC_TOL,
    FORMAT,
    MAX_HEADING_STEP,
    SLACK,
    START_HEADINGS,
    TERMINATIONS,
    ValidationReport,
    _fmt,
    _short,
    allowance,
)

if TYPE_CHECKING:
    from ..world import World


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
    radius, footprint = _document_radius(doc, fields)
    reverse_penalty, gear_change_penalty = _cost_model(doc.get("cost_model"), fields)
    start = fields.pose(doc.get("start"), "field 'start'")
    # "free": the problem gave no start heading, and "start" holds the one the planner chose,
    # which the segments chain from like any other; absent (older files) means "given".
    _choice_problem(doc, "start_heading", START_HEADINGS, problems)

    segments = _segment_list(doc, problems)
    prims, headings, spacing = _document_primitives(doc.get("primitive_set"), bool(segments), fields)
    chain = _chain_segments(segments, prims, headings, start, fields)
    if chain.sums_known:
        _sum_problems(doc, bool(segments), chain, reverse_penalty, gear_change_penalty, fields)

    poses = fields.poses(doc.get("poses"), "field 'poses'")
    if poses is not None:
        built = [t for t in chain.tracks if t[2] is not None]
        known = built if len(built) == len(segments) else None  # every segment's motion known
        _pose_problems(poses, start, chain.final, known, spacing, problems)

    _choice_problem(doc, "termination", TERMINATIONS, problems)

    if footprint is not None:
        min_clear = _footprint_problems(chain.tracks, world, footprint, problems)
    else:
        min_clear = _clearance_problems(chain.motions, world, 0.0 if radius is None else radius, problems)
    if chain.unbuilt or radius is None:
        min_clear = -math.inf

    reached = _document_goal(doc, chain.final, fields) if check_goal else None
    return ValidationReport(not problems, tuple(problems), min_clear, reached)


def _segment_list(doc: Mapping[str, Any], problems: list[str]) -> list:
    """The document's ``segments``; none when that is not a list."""
    segments = doc.get("segments")
    if not isinstance(segments, list):
        problems.append(f"field 'segments' must be a list, got {_short(segments)}")
        return []
    return segments


def _choice_problem(doc: Mapping[str, Any], key: str, choices: tuple[str, ...], problems: list[str]) -> None:
    """An optional field, when present, must be one of ``choices``."""
    if key in doc and doc[key] not in choices:
        problems.append(f"field {key!r} must be one of {', '.join(choices)}, got {_short(doc[key])}")


@dataclass
class _Chain:
    """The segments as read: each one's motion and track (label, start pose, primitive), the
    primitives whose costs sum to the path's, and what could not be built or summed."""

    motions: list[_Motion] = field(default_factory=list)
    tracks: list[tuple[str, np.ndarray, _Prim | None]] = field(default_factory=list)
    prims: list[_Prim] = field(default_factory=list)
    length_sum: float = 0.0
    sums_known: bool = True
    unbuilt: bool = False  # a segment's motion is unknown: the clearance cannot be certified
    final: np.ndarray | None = None  # the last segment's end (the start without segments)


def _chain_segments(segments: list, prims: list[_Prim | None], headings: np.ndarray | None,
                    start: np.ndarray | None, fields: _Fields) -> _Chain:  # fmt: skip
    """Read each segment: its primitive, chained from the previous end, in its heading bin,
    ending where its primitive ends."""
    chain = _Chain(final=start)
    for k, seg in enumerate(segments):
        where = f"segment {k}"
        if not isinstance(seg, Mapping):
            fields.problems.append(f"{where} must be a mapping, got {_short(seg)}")
            chain.unbuilt, chain.sums_known = True, False
            chain.final = None
            continue
        _read_segment(k, seg, prims, headings, chain, fields)
    if not segments and start is not None:
        chain.motions.append(_Motion("start", lines=[start[None, :2].copy()]))
        chain.tracks.append(("start", start, None))
    return chain


def _read_segment(k: int, seg: Mapping[str, Any], prims: list[_Prim | None], headings: np.ndarray | None,
                  chain: _Chain, fields: _Fields) -> None:  # fmt: skip
    """Read segment ``k`` into ``chain``, appending the problems with it."""
    problems = fields.problems
    where = f"segment {k}"
    index = seg.get("primitive")
    seg_start = fields.pose(seg.get("start"), f"{where} start")
    seg_end = fields.pose(seg.get("end"), f"{where} end")
    if not isinstance(index, numbers.Integral) or isinstance(index, bool) or not 0 <= index < len(prims):
        problems.append(f"{where}: primitive index {index!r} is outside 0..{len(prims) - 1}")
        prim = None
    else:
        prim = prims[index]
        where = f"segment {k} (primitive {index} {prim.name if prim else '?'!r})"
    previous_end = chain.final
    if seg_start is not None and previous_end is not None:
        off, _, _ = _off(seg_start, previous_end, allowance(DOC_TOL, _scale(seg_start)))
        if off:
            what = "the document start" if k == 0 else f"segment {k - 1} end"
            problems.append(f"{where}: start {_fmt(seg_start)} is not {what} {_fmt(previous_end)}")
    chain.final = seg_end
    if prim is None or prim.cost is None:
        chain.sums_known = False
    else:
        chain.prims.append(prim)
        chain.length_sum += prim.length
    if prim is not None and seg_start is not None and headings is not None and prim.start_bin is not None:
        problem = _bin_problem(where, float(seg_start[2]), prim.start_bin, headings)
        if problem:
            problems.append(problem)
    if prim is None or seg_start is None:
        chain.unbuilt = True
        return
    end = _compose(seg_start, prim.local_end())
    if seg_end is not None:
        off, dpos, dyaw = _off(seg_end, end, allowance(DOC_TOL, _scale(seg_start)))
        if off:
            problems.append(
                f"{where}: end {_fmt(seg_end)} is not where the primitive ends from its start, "
                f"{_fmt(end)} (off by {dpos:.3g} in position, {dyaw:.3g} rad in heading)"
            )
    chain.motions.append(_motion(where, seg_start, prim))
    chain.tracks.append((where, seg_start, prim))


def _sum_problems(doc: Mapping[str, Any], has_segments: bool, chain: _Chain, reverse_penalty: float,
                  gear_change_penalty: float, fields: _Fields) -> None:  # fmt: skip
    """The document's ``cost`` and ``length`` against the sums over its segments' primitives."""
    cost_sum = _path_cost(chain.prims, reverse_penalty, gear_change_penalty)
    for key, total in (("cost", cost_sum), ("length", chain.length_sum)):
        value = doc.get(key)
        if value is None and not has_segments:
            continue
        number = fields.number(value, f"field {key!r}")
        if number is not None and not _close(number, total):
            model = ""
            if key == "cost" and (reverse_penalty, gear_change_penalty) != (1.0, 0.0):
                model = (
                    f" (with reverse_penalty {reverse_penalty:g} and gear_change_penalty "
                    f"{gear_change_penalty:g})"
                )
            fields.problems.append(
                f"field {key!r} is {number:.9g} but the segments' primitives sum to {total:.9g}{model}"
            )
