"""State-lattice primitives generated from a kinematic model: every motion ends on a lattice cell.

:func:`generate_lattice` builds a heading-dependent :class:`~mprrt.primitives.PrimitiveSet` for a
car (``"ackermann"``), a differential drive (``"diff"``) or an omnidirectional base (``"omni"``),
the kind of set nav2's Smac State Lattice planner and SBPL read from files, but made here from
the robot's turning radius and the map's resolution, so that no external generator is needed.

How the lattice is made exact
-----------------------------
*Headings* are the directions of small integer vectors (:func:`lattice_directions`), so that a
straight move along a heading, a whole number of times its vector, ends on a cell centre.

*Turns* from heading ``h_s`` to ``h_e`` (``delta = h_e - h_s``) are an arc of radius
``R >= turning_radius`` and a straight of length ``L >= 0``, in either order. For an end point
``P`` both shapes are linear in ``(R, L)``: ``P = R * A + L * d`` with ``A`` the end of a unit
radius arc turning by ``delta`` and ``d`` the end heading (arc first) or the start heading
(straight first), a 2x2 linear system. The end points that some ``R >= turning_radius`` and
``L >= 0`` reach form a wedge with its apex at the end of the tightest arc and opening
``|delta|``, between the start and end headings. The generator takes the lattice point of that
wedge with the shortest motion (``R |delta| + L``). A wedge of opening ``|delta|`` holds a cell
centre within ``sqrt(2) / 2 / sin(|delta| / 2) + sqrt(2) / 2`` cells of its apex, and the length
grows at least as fast as the distance from the apex, so the search is a disc of a few dozen
cells around the apex, whatever the turning radius: it never hangs (nav2's generator searches
outwards from the origin and, for a large radius, runs for hours).

*Rotated bins*: the headings are symmetric under a quarter turn, which maps cells to cells, so
the bins a quarter turn apart share the same primitives in the robot's frame; they are made
once, for the first quadrant's bins.

What a bin holds
----------------
Per start heading (bin) ``i``, :func:`generate_lattice` makes:

- ``straight``: along the heading's integer vector (:func:`lattice_directions`), the
  smallest whole number of times it that is at least ``straight_length`` long;
- ``left{s}_r{R}`` / ``right{s}_r{R}``: turns to heading ``i + s`` / ``i - s`` for each
  ``s`` of ``turn_steps``, an arc of radius ``R >= turning_radius`` then a straight, or a
  straight then the arc, ending on the shortest lattice point such a motion reaches (see
  *How the lattice is made exact* above);
- with ``in_place``: ``spin_left1`` / ``spin_right1``, turns in place to the neighbouring
  headings. They cost ``turning_radius * |angle|``, what driving the same heading change on
  the tightest arc costs: a planner then prefers neither spinning nor arcing for its own
  sake, and a robot with a small turning radius spins cheaply;
- for ``"omni"``: ``slide_left`` / ``slide_right`` (sideways, 90 degrees off the heading,
  along the vector ``(-y, x)``) and ``slide_front_left`` / ``slide_front_right`` (at
  exactly 45 degrees: ``(x - y, x + y)``), keeping the heading, each the smallest whole
  number of its vector at least ``straight_length`` long;
- with ``reverse``: each moving primitive of the opposite bin (heading ``h_i + pi``), negated
  in the robot's frame (``(x, y, yaw) -> (-x, -y, yaw)``, direction -1): driving backwards
  along the same curve, which ends on the lattice too. Its name is the forward one's with
  ``rev_``; ``left``/``right`` still say which way the heading turns. Sideways slides have
  no reverse (it is the other slide), front diagonals reverse to ``rev_slide_back_*``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .._checks import finite_float
from ..errors import InvalidInputError
from ..se2 import wrap_angle
from .lattice_moves import _bin_moves, _Move
from .primitive import (
    DEFAULT_SPACING,
    MAX_LENGTH,
    MAX_SAMPLES_PER_PRIMITIVE,
    MotionPrimitive,
)
from .primitive_set import MAX_SET_SAMPLES, PrimitiveSet

__all__ = ["MAX_HEADINGS", "MODELS", "generate_lattice", "lattice_directions", "turning_radii"]

#: The motion models and what they add to forward straights and arcs: turns in place to the
#: neighbouring headings (the default of ``in_place``), and sideways and diagonal slides.
MODELS = {
    "ackermann": {"in_place": False, "slides": False},
    "diff": {"in_place": True, "slides": False},
    "omni": {"in_place": True, "slides": True},
}

#: Most headings :func:`lattice_directions` makes (5 degrees apart). Beyond it the integer vectors
#: that come within a fifth of a bin of uniform angles grow long, and so do the straight moves.
MAX_HEADINGS = 72

#: Largest component of a heading's integer direction vector that is searched.
_MAX_VECTOR = 64

#: Largest turning radius in cells: beyond it cell coordinates lose the digits that make the
#: search exact (the sample limits refuse far smaller radii anyway).
_MAX_RADIUS_CELLS = 1e6


def lattice_directions(count: int) -> np.ndarray:
    """The integer direction vectors of ``count`` lattice headings, in counter-clockwise order.

    Heading ``i`` is ``atan2(y_i, x_i)``; heading 0 is ``(1, 0)``. The first quadrant's headings
    aim at the uniform angles ``2 pi k / count`` up to 45 degrees: each takes the shortest
    integer vector (smallest ``x``) whose angle is within a fifth of a bin
    (``0.2 * 2 pi / count``) of it; those beyond 45 degrees mirror them (``(x, y) -> (y, x)``),
    and the other quadrants are quarter turns of the first (``(x, y) -> (-y, x)``). So straight
    moves end on cells, and the set is symmetric like the grid. For 4, 8 and 16 headings these
    are nav2's: ``(1, 0), (2, 1), (1, 1), (1, 2), (0, 1), ...`` for 16.

    Parameters
    ----------
    count : int
        A multiple of 4 from 4 to :data:`MAX_HEADINGS` (the quarter-turn symmetry needs the 4).

    Returns
    -------
    numpy.ndarray of int64, shape (count, 2)

    Raises
    ------
    InvalidInputError
        If ``count`` is not such a number.

    Examples
    --------
    >>> lattice_directions(16)[:5].tolist()
    [[1, 0], [2, 1], [1, 1], [1, 2], [0, 1]]
    >>> np.arctan2(*lattice_directions(16)[:4, ::-1].T).round(4).tolist()
    [0.0, 0.4636, 0.7854, 1.1071]
    """
    n = _heading_count(count)
    quarter = n // 4
    width = 2.0 * math.pi / n
    first: list[tuple[int, int]] = []
    for k in range(quarter):
        if 2 * k > quarter:  # beyond 45 degrees: the mirror of the heading as far below it
            x, y = first[quarter - k]
            first.append((y, x))
            continue
        first.append(_nearest_vector(k * width, 0.2 * width, n))
    vectors = []
    for turn in range(4):
        for x, y in first:
            for _ in range(turn):
                x, y = -y, x
            vectors.append((x, y))
    return np.array(vectors, dtype=np.int64)


def _heading_count(count: object) -> int:
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)):
        raise InvalidInputError(f"headings must be an integer count (4, 8, 16, ...), got {count!r}")
    n = int(count)
    if not (4 <= n <= MAX_HEADINGS and n % 4 == 0):
        raise InvalidInputError(
            f"headings must be a multiple of 4 from 4 to {MAX_HEADINGS} (e.g. 4, 8, 16, 32), got {n}: "
            "lattice headings are directions of integer vectors, symmetric under a quarter turn"
        )
    return n


def _nearest_vector(angle: float, tolerance: float, count: int) -> tuple[int, int]:
    """The integer vector with the smallest ``x`` whose angle is within ``tolerance`` of ``angle``."""
    for x in range(1, _MAX_VECTOR + 1):
        y = round(x * math.tan(angle))
        if abs(math.atan2(y, x) - angle) <= tolerance + 1e-12:
            return x, y
    raise InvalidInputError(  # not reached for the supported counts (tests try them all)
        f"headings {count}: no integer direction within {math.degrees(tolerance):.2g} deg of "
        f"{math.degrees(angle):.4g} deg with components up to {_MAX_VECTOR}"
    )


def generate_lattice(
    model: str,
    turning_radius: float,
    resolution: float,
    headings: int = 16,
    *,
    reverse: bool = False,
    in_place: bool | None = None,
    name: str | None = None,
    max_length: float | None = None,
    turn_steps: Sequence[int] | None = None,
    straight_length: float | None = None,
) -> PrimitiveSet:
    """A heading-dependent lattice primitive set for a robot of the given kinematic model.

    Every primitive, started at a cell centre with its bin's heading, ends exactly on a cell
    centre (its end offset a whole number of ``resolution`` steps) with its end heading one of
    the set's headings, so a lattice search never drifts off the grid.

    Per start heading (bin) ``i``: a ``straight`` along the heading's integer vector
    (:func:`lattice_directions`); turns ``left{s}_r{R}`` / ``right{s}_r{R}`` to heading
    ``i + s`` / ``i - s`` for each ``s`` of ``turn_steps``; with ``in_place``, turns in place
    ``spin_left1`` / ``spin_right1``; for ``"omni"``, slides; with ``reverse``, each moving
    primitive driven backwards (``rev_``). The module's notes, *What a bin holds*, say how each
    is made and what it costs.

    Names start with the bin, ``h03_left1_r0.6354``. Costs are driven lengths (the
    :class:`~mprrt.Problem` weighs reverse driving by its ``reverse_penalty``). Samples are
    analytic, at most ``min(0.05, resolution)`` apart and 5 degrees of heading apart.

    Parameters
    ----------
    model : {"ackermann", "diff", "omni"}
        Car (forward straights and arcs), differential drive (adds turns in place) or
        omnidirectional (adds turns in place and slides).
    turning_radius : float
        Smallest arc radius, > 0, map units.
    resolution : float
        Cell size of the lattice (the costmap's), from 1e-6 to 1e6.
    headings : int
        Number of headings, a multiple of 4 from 4 to :data:`MAX_HEADINGS`.
    reverse : bool
        Add the reverse primitives.
    in_place : bool, optional
        Turns in place; default the model's (``diff`` and ``omni`` yes, ``ackermann`` no).
    name : str, optional
        Default ``"{model}_r{turning_radius}_res{resolution}_h{headings}"``.
    max_length : float, optional
        Longest primitive allowed; a turn or straight that cannot end on the lattice within it
        is refused. Default: only the sample limits bound the set.
    turn_steps : sequence of int, optional
        Heading steps of the arcs, each from 1 to ``headings / 4`` (at most a quarter turn);
        default ``(1, 2)``, ``(1,)`` for 4 headings.
    straight_length : float, optional
        Least length of the straights and slides; default ``turning_radius * 2 pi / headings``,
        the tightest arc's length through one heading step.

    Returns
    -------
    PrimitiveSet
        Heading-dependent (``headings`` bins, bin 0 at heading 0), with ``resolution`` set.

    Raises
    ------
    InvalidInputError
        Naming the parameter at fault: an unknown model, a radius or resolution not positive
        and finite, or absurd (a radius over 1e6 cells), an unsupported heading count or turn
        step, a primitive longer than ``max_length``, or a set beyond the sample limits
        (:data:`~mprrt.primitives.primitive_set.MAX_SET_SAMPLES`: a turning radius too large
        for the resolution).

    Examples
    --------
    >>> s = generate_lattice("ackermann", 0.5, 0.05, 16)
    >>> s.n_bins, s.max_bin_size, s.names[:3]
    (16, 5, ['h00_straight', 'h00_left1_r0.6354', 'h00_right1_r0.6354'])
    >>> s.ends[1].round(4).tolist()  # 7 cells ahead, 2 to the left, heading 1 (26.57 deg)
    [0.35, 0.1, 0.4636]
    """
    opts = _model(model)
    radius, res = _scales(turning_radius, resolution)
    vectors = lattice_directions(headings)
    n = len(vectors)
    angles = np.arctan2(vectors[:, 1], vectors[:, 0])
    steps = _turn_steps(turn_steps, n)
    spin = opts["in_place"] if in_place is None else _flag(in_place, "in_place")
    reverse = _flag(reverse, "reverse")
    if straight_length is None:
        straight = radius * 2.0 * math.pi / n
    else:
        straight = _positive(straight_length, "straight_length")
    limit = math.inf if max_length is None else _positive(max_length, "max_length")
    spacing = min(DEFAULT_SPACING, res)

    quarter = n // 4
    moves = [
        _bin_moves(q, vectors, angles, steps, radius, res, straight, spin, opts["slides"], limit)
        for q in range(quarter)
    ]
    _check_size(moves, n, reverse, spacing, radius, res)
    prims, bins = _set_primitives(moves, n, reverse, spacing)
    if name is None:
        name = f"{model.lower()}_r{radius:g}_res{res:g}_h{n}" + ("_rev" if reverse else "")
    return PrimitiveSet(prims, name=str(name), headings=angles.tolist(), start_bins=bins, resolution=res)


def _set_primitives(
    moves: list[list[_Move]], n: int, reverse: bool, spacing: float
) -> tuple[list[MotionPrimitive], list[int]]:
    """Every bin's primitives and their bins: the first quadrant's moves turned to each bin."""
    quarter = n // 4
    prims, bins = [], []
    for i in range(n):
        # The opposite bin's moves are this bin's (both are quarter turns of bin i % quarter).
        for move in moves[i % quarter]:
            prims.append(_primitive(f"h{i:02d}_{move.label}", move, 1, spacing))
            bins.append(i)
        if reverse:
            for move in moves[((i + n // 2) % n) % quarter]:
                if move.reverse_label is not None:
                    prims.append(_primitive(f"h{i:02d}_{move.reverse_label}", move, -1, spacing))
                    bins.append(i)
    return prims, bins


def _model(model: object) -> dict:
    if not isinstance(model, str) or model.lower() not in MODELS:
        raise InvalidInputError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    return MODELS[model.lower()]


def _flag(value: object, what: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidInputError(f"{what} must be True or False, got {value!r}")
    return bool(value)


def _positive(value: object, what: str) -> float:
    if isinstance(value, (bool, np.bool_)):
        raise InvalidInputError(f"{what} must be a number, got {value!r}")
    number = finite_float(value, what)
    if number <= 0.0:
        raise InvalidInputError(f"{what} must be greater than 0, got {value!r}")
    if number > MAX_LENGTH:
        raise InvalidInputError(f"{what} {number:g} is more than the limit of {MAX_LENGTH:g} map units")
    return number


def _scales(turning_radius: object, resolution: object) -> tuple[float, float]:
    radius = _positive(turning_radius, "turning_radius")
    res = _positive(resolution, "resolution")
    if not 1e-6 <= res <= 1e6:
        raise InvalidInputError(f"resolution must be from 1e-6 to 1e6 map units, got {res:g}")
    if radius / res > _MAX_RADIUS_CELLS:
        raise InvalidInputError(
            f"turning_radius {radius:g} is {radius / res:.3g} cells of resolution {res:g}, more than "
            f"the limit of {_MAX_RADIUS_CELLS:g} cells: use a coarser resolution"
        )
    return radius, res


def _turn_steps(turn_steps: object, n: int) -> tuple[int, ...]:
    if turn_steps is None:
        return (1,) if n == 4 else (1, 2)
    try:
        steps = list(turn_steps)  # type: ignore[call-overload]
    except TypeError:
        raise InvalidInputError(f"turn_steps must be a list of integers, got {turn_steps!r}") from None
    ok = bool(steps) and all(
        isinstance(s, (int, np.integer)) and not isinstance(s, bool) and 1 <= s <= n // 4 for s in steps
    )
    if not ok:
        raise InvalidInputError(
            f"turn_steps must be integers from 1 to {n // 4} (a quarter turn at {n} headings), "
            f"got {turn_steps!r}"
        )
    return tuple(sorted({int(s) for s in steps}))


def _check_size(moves: list[list[_Move]], n: int, reverse: bool, spacing: float, radius: float, res: float):
    """Refuse, before any sample is made, a set beyond the limits of samples."""
    per_bin = [len(m) + (sum(x.reverse_label is not None for x in m) if reverse else 0) for m in moves]
    total = sum(per_bin) * (n // len(moves))
    longest = max((x for m in moves for x in m), key=lambda x: x.sample_count(spacing))
    count = longest.sample_count(spacing)
    hint = "use a coarser resolution, fewer headings or turn_steps, or a smaller turning radius"
    if count > MAX_SAMPLES_PER_PRIMITIVE:
        raise InvalidInputError(
            f"turning_radius {radius:g} at resolution {res:g}: primitive {longest.label!r} is "
            f"{longest.length:.4g} long and needs {count} samples at spacing {spacing:g}, more than "
            f"the limit of {MAX_SAMPLES_PER_PRIMITIVE} (MAX_SAMPLES_PER_PRIMITIVE): {hint}"
        )
    if total * count > MAX_SET_SAMPLES:
        raise InvalidInputError(
            f"turning_radius {radius:g} at resolution {res:g}: {total} primitives padded to the "
            f"{count} samples of {longest.label!r} ({longest.length:.4g} long, spacing {spacing:g}) "
            f"make {total * count} sample rows, more than the limit of {MAX_SET_SAMPLES} "
            f"(MAX_SET_SAMPLES): {hint}"
        )


def _primitive(name: str, move: _Move, direction: int, spacing: float) -> MotionPrimitive:
    """The move as a primitive, forward, or backwards along the same curve (``direction`` -1)."""
    if move.kind == "spin":
        return MotionPrimitive.turn_then_straight(name, move.turn, 0.0, cost=move.cost)
    if move.kind == "straight":
        return MotionPrimitive.arc(name, 0.0, move.length, direction=direction, spacing=spacing)
    samples = move.samples(spacing)
    if direction < 0:
        samples[:, :2] *= -1.0  # (x, y, yaw) -> (-x, -y, yaw): the same curve, driven backwards
    return MotionPrimitive.sampled(name, samples, cost=move.cost, direction=direction, spacing=spacing)


def turning_radii(pset: PrimitiveSet) -> np.ndarray:
    """The tightest radius of curvature along each primitive's path, shape (P,).

    From the circle through each three consecutive positions (the origin included), which is
    the arc's own for samples of an arc: ``inf`` for a straight (or slide), 0 for a primitive
    that turns in place.

    Examples
    --------
    >>> from mprrt.primitives import car_set
    >>> turning_radii(car_set([(45.0, 1.0)], straight_length=0.785)).round(6).tolist()
    [inf, 1.0, 1.0]
    """
    out = np.full(len(pset), np.inf)
    for k, prim in enumerate(pset):
        pts = np.vstack([np.zeros((1, 3)), prim.samples])
        gaps = np.diff(pts, axis=0)
        chord = np.hypot(gaps[:, 0], gaps[:, 1])
        if np.any((chord <= 1e-12) & (np.abs(wrap_angle(gaps[:, 2])) > 1e-12)):
            out[k] = 0.0
            continue
        if len(pts) < 3:
            continue
        a, b = gaps[:-1, :2], gaps[1:, :2]
        c = np.hypot(*(a + b).T)
        cross = np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
        la, lb = chord[:-1], chord[1:]
        bent = cross > 1e-12 * la * lb
        if bent.any():
            out[k] = float(np.min(la[bent] * lb[bent] * c[bent] / (2.0 * cross[bent])))
    return out
