"""Dubins curves for the OMPL comparison: the turning radius of a primitive set, the six words
between two poses, and OMPL's curves rebuilt **exactly** as mprrt paths of arcs and straights
(see "Geometric Dubins planners" in :mod:`mprrt.bench.ompl_planners`).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from ..errors import InvalidInputError

__all__ = [
    "check_spacing",
    "dubins_path",
    "dubins_pieces",
    "dubins_radius",
    "dubins_words",
    "point_along",
    "state_pose",
]

#: Relative error within which a rebuilt Dubins curve must agree with OMPL's.
_DUBINS_TOL = 1e-6
_TWO_PI = 2.0 * math.pi


def state_pose(state) -> tuple[float, float, float]:
    """An OMPL SE(2) state's ``(x, y, yaw)``."""
    return state.getX(), state.getY(), state.getYaw()


def dubins_radius(pset) -> float:
    """The Dubins car's turning radius for ``pset``: its tightest arc's, ``1 / max |curvature|``.

    Raises
    ------
    mprrt.errors.InvalidInputError
        For a set that a forward-only Dubins car does not drive: a primitive that is not an
        ``arc`` (an in-place turn, a sampled one), one that reverses, or no curved arc at all.
    """
    curvatures = []
    for prim in pset:
        if prim.kind != "arc" or prim.direction != 1:
            what = "reverses" if prim.kind == "arc" else f"is a {prim.kind} primitive"
            raise InvalidInputError(
                f"og.* planners drive a forward-only Dubins car, made of the set's arcs: primitive "
                f"{prim.name!r} of set {pset.name!r} {what}; plan this set with an oc.* planner"
            )
        curvatures.append(abs(float(prim.curvature)))
    if max(curvatures) <= 0.0:
        raise InvalidInputError(
            f"og.* planners drive a Dubins car of the set's tightest turning radius: set {pset.name!r} "
            "has straights only; plan it with an oc.* planner"
        )
    return 1.0 / max(curvatures)


def check_spacing(problem, radius: float) -> float:
    """Longest stretch of a Dubins curve between the states OMPL checks, so that the pose rule
    certifies it: the set's sample spacing for a disc; for a footprint, the motion bound over
    ``1 + reach / radius``, as a body point moves that much more than the centre on an arc."""
    checker = problem.checker
    if problem.robot.shape == "polygon":
        return checker.motion / (1.0 + problem.robot.reach / radius)
    return checker.spacing


def _angle(a: float) -> float:
    """``a`` in [0, 2 pi), with values a hair under 2 pi (rounding of a zero turn) taken as 0."""
    a = math.fmod(a, _TWO_PI)
    if a < 0.0:
        a += _TWO_PI
    return 0.0 if a > _TWO_PI - 1e-9 else a


def _centre(pose, turn: int, radius: float) -> tuple[float, float]:
    """Centre of the turning circle of ``pose`` to the left (+1) or right (-1)."""
    x, y, th = pose
    return x - turn * radius * math.sin(th), y + turn * radius * math.cos(th)


def dubins_words(a, b, radius: float) -> list[list[tuple[int, float]]]:
    """Every Dubins curve from pose ``a`` to pose ``b``: pieces ``(turn, length)``, turn +1 left,
    -1 right, 0 straight.

    The four words of two arcs and a tangent (LSL, RSR, LSR, RSL, where they exist) and the
    three-arc words (LRL, RLR), with both positions of the middle circle. The shortest is the
    Dubins path; which of equals OMPL took is settled by :func:`dubins_pieces`.
    """
    out = []
    for t1, t2 in ((1, 1), (-1, -1), (1, -1), (-1, 1)):
        c1, c2 = _centre(a, t1, radius), _centre(b, t2, radius)
        vx, vy = c2[0] - c1[0], c2[1] - c1[1]
        dist = math.hypot(vx, vy)
        if t1 == t2:  # outer tangent, as long as the centres are apart
            straight = dist
            heading = math.atan2(vy, vx) if dist > 0.0 else a[2]
        else:  # inner tangent: (c2 - c1) is the straight plus 2 radius across it
            if dist < 2.0 * radius:
                continue
            straight = math.sqrt(max(dist * dist - 4.0 * radius * radius, 0.0))
            heading = math.atan2(vy, vx) + t1 * math.atan2(2.0 * radius, straight)
        first = _angle(t1 * (heading - a[2]))
        last = _angle(t2 * (b[2] - heading))
        out.append([(t1, radius * first), (0, straight), (t2, radius * last)])
    for turn in (1, -1):
        c1, c3 = _centre(a, turn, radius), _centre(b, turn, radius)
        vx, vy = c3[0] - c1[0], c3[1] - c1[1]
        dist = math.hypot(vx, vy)
        if not 0.0 < dist <= 4.0 * radius:
            continue
        h = math.sqrt(max(4.0 * radius * radius - 0.25 * dist * dist, 0.0))
        for side in (1.0, -1.0):
            c2 = (c1[0] + 0.5 * vx - side * h * vy / dist, c1[1] + 0.5 * vy + side * h * vx / dist)
            # Headings where the middle circle touches the first and the last.
            h1 = math.atan2(c2[1] - c1[1], c2[0] - c1[0]) + turn * 0.5 * math.pi
            h2 = math.atan2(c2[1] - c3[1], c2[0] - c3[0]) + turn * 0.5 * math.pi
            out.append([
                (turn, radius * _angle(turn * (h1 - a[2]))),
                (-turn, radius * _angle(turn * (h1 - h2))),
                (turn, radius * _angle(turn * (b[2] - h2))),
            ])  # fmt: skip
    return out


def point_along(a, word, radius: float, s: float) -> tuple[float, float, float]:
    """The pose ``s`` along ``word`` from ``a``."""
    x, y, th = a
    for turn, length in word:
        d = min(s, length)
        s -= d
        if turn == 0:
            x, y = x + d * math.cos(th), y + d * math.sin(th)
        else:
            k = turn / radius
            end = th + k * d
            x, y, th = x + (math.sin(end) - math.sin(th)) / k, y - (math.cos(end) - math.cos(th)) / k, end
        if s <= 0.0:
            break
    return x, y, th


def dubins_pieces(space, s1, s2, radius: float) -> list[tuple[int, float]]:
    """OMPL's Dubins curve from state ``s1`` to ``s2``, as pieces ``(turn, length)``.

    Raises
    ------
    RuntimeError
        When no Dubins word has OMPL's length and agrees with OMPL's interpolation.
    """
    a, b = state_pose(s1), state_pose(s2)
    length = space.distance(s1, s2)
    scale = max(1.0, abs(a[0]), abs(a[1]), abs(b[0]), abs(b[1]), length)
    if length <= 1e-12 * scale:
        return []
    probe = space.allocState()
    checks = []
    for t in (0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0):
        space.interpolate(s1, s2, t, probe)
        checks.append((t, state_pose(probe)))
    words = sorted(dubins_words(a, b, radius), key=lambda w: abs(sum(p[1] for p in w) - length))
    for word in words:
        total = sum(p[1] for p in word)
        if abs(total - length) > _DUBINS_TOL * scale:
            break
        for t, (x, y, th) in checks:
            px, py, pth = point_along(a, word, radius, t * total)
            if (
                math.hypot(px - x, py - y) > _DUBINS_TOL * scale
                or abs(math.remainder(pth - th, _TWO_PI)) > 1e-6
            ):
                break
        else:
            return [(turn, piece) for turn, piece in word if piece > 1e-12 * scale]
    raise RuntimeError(
        f"could not rebuild OMPL's Dubins curve from {a} to {b} (length {length:.9g}) as arcs and a straight"
    )


def dubins_path(problem, space, states, radius: float):
    """The Dubins path through OMPL's ``states`` as an mprrt path of exact arcs and straights."""
    from ..planning import Path
    from ..primitives import MotionPrimitive, PrimitiveSet
    from ..primitives.primitive import DEFAULT_SPACING

    pieces = [p for s1, s2 in itertools.pairwise(states) for p in dubins_pieces(space, s1, s2, radius)]
    start = np.array(state_pose(states[0]))
    if not pieces:
        return Path.from_indices(start, problem.primitives, [])
    prims = [
        MotionPrimitive.arc(f"dubins{k}{'LSR'[1 - turn]}", turn / radius, length, spacing=DEFAULT_SPACING)
        for k, (turn, length) in enumerate(_dubins_chunks(pieces, radius))
    ]
    pset = PrimitiveSet(prims, name=f"{problem.primitives.name} Dubins r={radius:g}")
    return Path.from_indices(
        start, pset, np.arange(len(prims)), cost_model=problem.cost_model,
    )  # fmt: skip


def _dubins_chunks(pieces: list[tuple[int, float]], radius: float) -> list[tuple[int, float]]:
    """The Dubins pieces ``(turn, length)`` cut into equal parts short enough that the set they
    make fits :data:`MAX_SET_SAMPLES` at the default spacing (every primitive is padded to the
    longest one's samples, so one long straight would otherwise pad all the others).

    Raises
    ------
    mprrt.errors.InvalidInputError
        For a path too long to sample at the default spacing within that limit.
    """
    from ..primitives.primitive import DEFAULT_SPACING, MAX_HEADING_STEP
    from ..primitives.primitive_set import MAX_SET_SAMPLES

    step = min(DEFAULT_SPACING, radius * MAX_HEADING_STEP)  # an arc's samples: dense in heading too

    def rows(chunk: float) -> int:
        return sum(math.ceil(length / chunk) for _, length in pieces) * (math.ceil(chunk / step) + 1)

    chunk = max(length for _, length in pieces)
    while rows(chunk) > MAX_SET_SAMPLES and chunk > DEFAULT_SPACING:
        chunk /= 2.0
    if rows(chunk) > MAX_SET_SAMPLES:
        total = sum(length for _, length in pieces)
        raise InvalidInputError(
            f"OMPL's Dubins path is {total:.6g} long: more than {MAX_SET_SAMPLES} samples at the path "
            f"file's spacing of {DEFAULT_SPACING:g}"
        )
    out = []
    for turn, length in pieces:
        parts = math.ceil(length / chunk)
        out.extend([(turn, length / parts)] * parts)
    return out
