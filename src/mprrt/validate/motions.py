"""What the validator knows of a primitive, and the continuous motion it makes.

A primitive is read from its analytic description only: from a :class:`mprrt.MotionPrimitive`
by attribute access (:func:`_prim_from_object`), or from a path-file entry, whose ``end`` and
``samples`` are then checked against that description (:func:`_prim_from_entry`).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .geometry import _TWO_PI, _compose, _pose_error, _wrap
from .report import DOC_TOL, MAX_HEADING_STEP, NEAR_STRAIGHT, SLACK, SPACING, _fmt, _short

if TYPE_CHECKING:
    from .document_fields import _Fields

_KINDS = ("arc", "turn_then_straight", "sampled")


@dataclass(frozen=True)
class _Prim:
    """What the validator knows of a primitive: its analytic description.

    ``samples`` is only the description for ``kind == "sampled"``; ``cost`` may be unknown.
    ``start_bin`` is the heading bin of a path file's heading-dependent set, if it has one.
    """

    name: str
    kind: str
    length: float
    direction: int = 1
    curvature: float = 0.0
    turn: float = 0.0
    samples: np.ndarray | None = None
    cost: float | None = None
    start_bin: int | None = None

    def local_end(self) -> np.ndarray:
        """End pose in the primitive's frame, from the description alone."""
        d = self.direction * self.length
        if self.kind == "arc":
            k = self.curvature
            if k == 0.0:
                return np.array([d, 0.0, 0.0])
            phi = k * d
            # 1 - cos(phi) = 2 sin^2(phi / 2), without cancellation for small phi.
            return np.array([math.sin(phi) / k, 2.0 * math.sin(0.5 * phi) ** 2 / k, float(_wrap(phi))])
        if self.kind == "turn_then_straight":
            t = self.turn
            return np.array([d * math.cos(t), d * math.sin(t), float(_wrap(t))])
        assert self.samples is not None
        return self.samples[-1].copy()


@dataclass
class _Motion:
    """The robot centre's world-frame motion over one segment.

    ``lines`` are polylines (one row is a stationary point), ``arcs`` rows
    ``[cx, cy, r, a0, da]`` (centre, radius, start polar angle, signed swept angle), and
    ``slack`` a distance to subtract for pieces checked by an approximation.
    """

    label: str
    lines: list[np.ndarray] = field(default_factory=list)
    arcs: list[np.ndarray] = field(default_factory=list)
    slack: float = 0.0


def _motion(label: str, node: np.ndarray, prim: _Prim) -> _Motion:
    """Build the continuous motion of ``prim`` applied at ``node``."""
    x0, y0, th0 = (float(v) for v in node)
    here = np.array([[x0, y0]])
    d = prim.direction * prim.length
    if prim.kind == "arc":
        k = prim.curvature
        phi = k * d
        if abs(phi) < NEAR_STRAIGHT:
            end = _compose(node, prim.local_end())[:2]
            # Every point of an arc lies within its sagitta R (1 - cos(phi/2)) <= |d| |phi| / 8
            # of its chord.
            return _Motion(label, lines=[np.vstack([here, end[None, :]])], slack=abs(d) * abs(phi) / 8.0)
        cx, cy = x0 - math.sin(th0) / k, y0 + math.cos(th0) / k
        a0 = th0 - math.copysign(0.5 * math.pi, k)
        return _Motion(label, arcs=[np.array([cx, cy, 1.0 / abs(k), a0, phi])])
    if prim.kind == "turn_then_straight":
        if prim.length == 0.0:
            return _Motion(label, lines=[here])  # the in-place turn does not move the centre
        h = th0 + prim.turn
        end = np.array([[x0 + d * math.cos(h), y0 + d * math.sin(h)]])
        return _Motion(label, lines=[np.vstack([here, end])])
    assert prim.samples is not None
    world = _compose(node, prim.samples)[:, :2]
    return _Motion(label, lines=[np.vstack([here, world])])


def _prim_from_object(p: Any, i: int) -> tuple[_Prim | None, str | None]:
    """Read a :class:`mprrt.MotionPrimitive`'s description (attribute access only)."""
    name = str(getattr(p, "name", f"#{i}"))
    where = f"primitive {i} {name!r}"
    kind = getattr(p, "kind", None)
    if kind not in _KINDS:
        return None, f"{where}: unknown kind {kind!r}"
    try:
        direction = int(getattr(p, "direction", 1))
        length = float(getattr(p, "length", 0.0))
        curvature = getattr(p, "curvature", None)
        turn = getattr(p, "turn", None)
        curvature = 0.0 if curvature is None and kind != "arc" else curvature
        turn = 0.0 if turn is None and kind != "turn_then_straight" else turn
        if curvature is None or turn is None:
            return (
                None,
                f"{where}: {kind} primitive without its {'curvature' if curvature is None else 'turn'}",
            )
        samples = np.array(getattr(p, "samples", np.zeros((0, 3))), dtype=np.float64)
        cost = float(getattr(p, "cost", math.nan))
        prim = _Prim(name, kind, length, direction, float(curvature), float(turn), samples, cost)
    except (TypeError, ValueError) as exc:
        return None, f"{where}: malformed description ({exc})"
    return _check_prim(prim, where)


def _check_prim(prim: _Prim, where: str) -> tuple[_Prim | None, str | None]:
    """Reject descriptions that are not finite or not a valid motion."""
    if prim.direction not in (1, -1):
        return None, f"{where}: direction must be 1 or -1, got {prim.direction}"
    values = (prim.length, prim.curvature, prim.turn)
    if not all(math.isfinite(v) for v in values):
        return None, f"{where}: non-finite description (length, curvature, turn) = {values}"
    if prim.length < 0 or (prim.kind == "arc" and prim.length == 0):
        return None, f"{where}: bad length {prim.length}"
    if prim.kind == "sampled":
        s = prim.samples
        if s is None or s.ndim != 2 or s.shape[1] != 3 or len(s) == 0:
            return None, f"{where}: sampled primitive needs samples of shape (S, 3)"
        if not np.all(np.isfinite(s)):
            return None, f"{where}: non-finite samples"
    return prim, None


def _prim_from_entry(entry: Any, i: int, fields: _Fields, spacing: float = SPACING) -> _Prim | None:
    """Parse and check one path-file primitive against its own ``end`` and ``samples``."""
    problems = fields.problems
    if not isinstance(entry, Mapping):
        problems.append(f"primitive_set.primitives[{i}] must be a mapping, got {_short(entry)}")
        return None
    name = str(entry.get("name", f"#{i}"))
    where = f"primitive {i} {name!r}"
    before = len(problems)
    kind = entry.get("kind")
    if kind not in _KINDS:
        problems.append(f"{where}: kind must be one of {_KINDS}, got {kind!r}")
        return None
    direction = entry.get("direction", 1)
    if direction is None:
        direction = 1
    if isinstance(direction, bool) or direction not in (1, -1):
        problems.append(f"{where}: direction must be 1 or -1, got {direction!r}")
        direction = 1
    cost = fields.number(entry.get("cost"), f"{where} cost")
    if cost is not None and cost <= 0:
        problems.append(f"{where}: cost must be > 0, got {cost}")
    samples = fields.poses(entry.get("samples"), f"{where} samples")
    end = fields.pose(entry.get("end"), f"{where} end")
    curvature = turn = 0.0
    length = 0.0
    if kind == "arc":
        curvature = fields.number(entry.get("curvature"), f"{where} curvature")
        length = fields.number(entry.get("length"), f"{where} length")
        if length is not None and length <= 0:
            problems.append(f"{where}: arc length must be > 0, got {length}")
    elif kind == "turn_then_straight":
        turn = fields.number(entry.get("turn"), f"{where} turn")
        length = fields.number(entry.get("length"), f"{where} length")
        if length is not None and length < 0:
            problems.append(f"{where}: length must be >= 0, got {length}")
    elif samples is not None:
        full = np.vstack([np.zeros((1, 3)), samples])
        length = float(np.sum(np.hypot(*np.diff(full[:, :2], axis=0).T)))
    if len(problems) > before or samples is None or end is None:
        return None
    assert curvature is not None and turn is not None and length is not None
    start_bin = entry.get("start_bin")
    if start_bin is not None and (
        not isinstance(start_bin, numbers.Integral) or isinstance(start_bin, bool) or start_bin < 0
    ):
        problems.append(f"{where}: start_bin must be an integer >= 0, got {_short(start_bin)}")
        return None
    prim = _Prim(
        name,
        kind,
        length,
        int(direction),
        curvature,
        turn,
        samples,
        cost,
        None if start_bin is None else int(start_bin),
    )
    _sample_problems(prim, samples, end, where, problems, spacing)
    return prim


def _nearest_bin(yaw: float, headings: np.ndarray) -> tuple[int, np.ndarray]:
    """The heading bin of ``yaw``: the nearest of ``headings`` (the lowest index on a tie), and
    every bin's angular distance from ``yaw``."""
    gaps = np.abs(_wrap(yaw - headings))
    return int(np.argmin(gaps)), gaps


def _bin_problem(label: str, yaw: float, used: int, headings: np.ndarray) -> str | None:
    """The problem, if any, with a motion at heading ``yaw`` using a primitive of bin ``used``.

    A bin no more than :data:`SLACK` rad farther than the nearest is accepted too: where two
    bins are equally near, the planner's rounding and the validator's may pick either.
    """
    if not 0 <= used < len(headings):
        return f"{label}: start_bin {used} is outside 0..{len(headings) - 1}"
    nearest, gaps = _nearest_bin(yaw, headings)
    if used == nearest or gaps[used] <= gaps[nearest] + SLACK:
        return None
    return (
        f"{label}: a primitive of heading bin {used} ({math.degrees(headings[used]):.6g} deg) used at "
        f"heading {math.degrees(float(_wrap(yaw))):.6g} deg, whose bin is {nearest} "
        f"({math.degrees(headings[nearest]):.6g} deg)"
    )


def _path_cost(prims: list[_Prim], reverse_penalty: float, gear_change_penalty: float) -> float:
    """A chain's cost under the cost model: each reverse primitive's cost times
    ``reverse_penalty``, plus ``gear_change_penalty`` each time the direction flips."""
    total = 0.0
    for k, p in enumerate(prims):
        assert p.cost is not None
        total += p.cost * (reverse_penalty if p.direction == -1 else 1.0)
        if k and p.direction != prims[k - 1].direction:
            total += gear_change_penalty
    return total


def _locate(prim: _Prim, samples: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """For each local sample: distance to the motion, heading error there, progress along it.

    The progress (arc length, or turned angle then distance) must not decrease along the
    samples; it is ``None`` when it is ambiguous (motions turning by a full circle or more).
    """
    x, y, yaw = samples[:, 0], samples[:, 1], samples[:, 2]
    d = prim.direction * prim.length
    n = len(samples)
    if prim.kind == "sampled":
        return np.zeros(n), np.zeros(n), None
    if prim.kind == "arc" and prim.curvature == 0.0:
        u = np.clip(x / d, 0.0, 1.0)
        return np.hypot(x - u * d, y), np.abs(_wrap(yaw)), u * prim.length
    if prim.kind == "arc":
        k = prim.curvature
        r = 1.0 / abs(k)
        phi = k * d
        a0 = -math.copysign(0.5 * math.pi, k)
        t = np.mod((np.arctan2(y - 1.0 / k, x) - a0) * math.copysign(1.0, phi), _TWO_PI)
        end = prim.local_end()
        d0, d1 = np.hypot(x, y), np.hypot(x - end[0], y - end[1])
        on = (t <= abs(phi)) | (abs(phi) >= _TWO_PI)
        pos = np.where(on, np.abs(np.hypot(x, y - 1.0 / k) - r), np.minimum(d0, d1))
        expect = np.where(on, math.copysign(1.0, phi) * t, np.where(d0 <= d1, 0.0, phi))
        progress = np.where(on, t * r, np.where(d0 <= d1, 0.0, prim.length))
        return pos, np.abs(_wrap(yaw - expect)), None if abs(phi) >= _TWO_PI else progress
    # turn_then_straight: a turn at the origin through [0, turn], then a straight at heading turn.
    tau = prim.turn
    ux, uy = math.cos(tau), math.sin(tau)
    along = x * ux + y * uy
    u = np.clip(along / d, 0.0, 1.0) if d != 0.0 else np.zeros(n)
    pos_s = np.hypot(x - u * d * ux, y - u * d * uy)
    yaw_s = np.abs(_wrap(yaw - tau))
    turned = np.mod(yaw * math.copysign(1.0, tau), _TWO_PI)
    swept = (turned <= abs(tau)) | (abs(tau) >= _TWO_PI)
    yaw_t = np.where(swept, 0.0, np.minimum(np.abs(_wrap(yaw)), yaw_s))
    prog_t = np.where(swept, turned, np.where(np.abs(_wrap(yaw)) <= yaw_s, 0.0, abs(tau)))
    pos_t = np.hypot(x, y)
    use_s = np.maximum(pos_s, yaw_s) <= np.maximum(pos_t, yaw_t)
    pos = np.where(use_s, pos_s, pos_t)
    err = np.where(use_s, yaw_s, yaw_t)
    progress = np.where(use_s, abs(tau) + u * prim.length, prog_t)
    return pos, err, None if abs(tau) >= _TWO_PI else progress


def _sample_problems(
    prim: _Prim, samples: np.ndarray, end: np.ndarray, where: str, problems: list[str], spacing: float
) -> None:
    """Check a path-file primitive's ``end`` and ``samples`` against its description."""
    analytic = prim.local_end()
    dpos, dyaw = _pose_error(end, analytic)
    if dpos > DOC_TOL or dyaw > DOC_TOL:
        problems.append(
            f"{where}: end {_fmt(end)} does not match its description, which ends at {_fmt(analytic)}"
        )
    dpos, dyaw = _pose_error(samples[-1], end)
    if dpos > DOC_TOL or dyaw > DOC_TOL:
        problems.append(f"{where}: last sample {_fmt(samples[-1])} is not its end {_fmt(end)}")
    first = math.hypot(samples[0, 0], samples[0, 1])
    if not first <= spacing + SLACK:
        problems.append(f"{where}: first sample is {first:.6g} from the origin (more than {spacing:g})")
    with np.errstate(over="ignore", invalid="ignore"):
        gaps = np.hypot(*np.diff(samples[:, :2], axis=0).T)
        turns = np.abs(_wrap(np.diff(np.concatenate([[0.0], samples[:, 2]]))))
    if len(gaps) and not gaps.max() <= spacing + SLACK:
        j = int(np.argmax(np.where(np.isnan(gaps), np.inf, gaps)))
        problems.append(f"{where}: samples {j} and {j + 1} are {gaps[j]:.6g} apart (more than {spacing:g})")
    if not turns.max() <= MAX_HEADING_STEP + SLACK:
        j = int(np.argmax(np.where(np.isnan(turns), np.inf, turns)))
        before = "the origin" if j == 0 else f"sample {j - 1}"
        problems.append(
            f"{where}: sample {j} turns {turns[j]:.6g} rad from {before} (more than {MAX_HEADING_STEP:g})"
        )
    # A sample far out (1e307) overflows here; the NaN or inf that results must fail the checks
    # below, never pass them, so each is written as "not (within tolerance)".
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        pos, err, progress = _locate(prim, samples)
    if not pos.max() <= DOC_TOL:
        j = int(np.argmax(np.where(np.isnan(pos), np.inf, pos)))
        problems.append(f"{where}: sample {j} {_fmt(samples[j])} is {pos[j]:.3g} off its {prim.kind} motion")
    if not err.max() <= DOC_TOL:
        j = int(np.argmax(np.where(np.isnan(err), np.inf, err)))
        problems.append(f"{where}: sample {j} heading is {err[j]:.3g} rad off its {prim.kind} motion")
    if progress is not None and len(progress) > 1 and not np.diff(progress).min() >= -DOC_TOL:
        j = int(np.argmin(np.diff(progress)))
        problems.append(f"{where}: sample {j + 1} goes backwards along the motion")
