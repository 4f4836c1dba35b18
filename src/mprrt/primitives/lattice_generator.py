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
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._checks import finite_float
from ..errors import InvalidInputError
from ..se2 import wrap_angle
from .primitive import (
    DEFAULT_SPACING,
    DEFAULT_TURN_SPACING,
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

#: Largest radius, in cells, of the disc of end points searched for one turn (a few dozen are
#: needed at 72 headings; the bound keeps the search small whatever the input).
_MAX_WINDOW_CELLS = 400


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


@dataclass(frozen=True)
class _Move:
    """One primitive shape in the robot's frame, shared by the bins a quarter turn apart.

    Kept analytic until the set is built, so that its sample count is known before any array
    is made.
    """

    label: str
    kind: str  # "straight", "turn", "spin" or "slide"
    length: float  # driven length (0 for a spin)
    cost: float  # the driven length, or for a spin turning_radius * |turn|
    turn: float = 0.0  # heading change, radians
    radius: float = math.inf  # of a turn's arc (map units); 0 for a spin
    straight: float = 0.0  # a turn's straight part
    arc_first: bool = True  # a turn's order: arc then straight, or straight then arc
    end: tuple[float, float] = (0.0, 0.0)  # local end position (exact lattice end)
    reverse_label: str | None = None  # its name driven in reverse; None if it has no reverse

    def sample_count(self, spacing: float) -> int:
        """How many samples :meth:`samples` makes (before any is made)."""
        if self.kind == "spin":
            return _count(abs(self.turn) / DEFAULT_TURN_SPACING)
        if self.kind == "turn":
            arc = _count(max(self.radius * abs(self.turn) / spacing, abs(self.turn) / DEFAULT_TURN_SPACING))
            return arc + (_count(self.straight / spacing) if self.straight > 0.0 else 0)
        return _count(self.length / spacing)

    def samples(self, spacing: float) -> np.ndarray:
        """Local samples after the origin, shape (S, 3); the last is the exact lattice end."""
        if self.kind == "slide":  # a translation keeping the heading
            t = np.arange(1, self.sample_count(spacing) + 1) / self.sample_count(spacing)
            return np.stack([t * self.end[0], t * self.end[1], np.zeros_like(t)], axis=-1)
        turn, sign = abs(self.turn), math.copysign(1.0, self.turn)
        n_arc = _count(max(self.radius * turn / spacing, turn / DEFAULT_TURN_SPACING))
        t = turn * np.arange(1, n_arc + 1) / n_arc
        r = self.radius
        arc = np.stack([r * np.sin(t), sign * r * (1.0 - np.cos(t)), sign * t], axis=-1)
        parts = [arc]
        if self.straight > 0.0:
            n_line = _count(self.straight / spacing)
            d = self.straight * np.arange(1, n_line + 1) / n_line
            if self.arc_first:
                c, s = math.cos(self.turn), math.sin(self.turn)
                line = np.stack([arc[-1, 0] + d * c, arc[-1, 1] + d * s, np.full(n_line, self.turn)], axis=-1)
                parts = [arc, line]
            else:
                line = np.stack([d, np.zeros(n_line), np.zeros(n_line)], axis=-1)
                parts = [line, arc + np.array([self.straight, 0.0, 0.0])]
        samples = np.concatenate(parts)
        # The analytic end differs from the lattice end by rounding only: make it exact.
        samples[-1] = [self.end[0], self.end[1], self.turn]
        return samples


def _count(x: float) -> int:
    """``ceil(x)``, at least 1, forgiving the rounding of an exact multiple."""
    return max(1, math.ceil(x - 1e-9))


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

    Per start heading (bin) ``i``:

    - ``straight``: along the heading's integer vector (:func:`lattice_directions`), the
      smallest whole number of times it that is at least ``straight_length`` long;
    - ``left{s}_r{R}`` / ``right{s}_r{R}``: turns to heading ``i + s`` / ``i - s`` for each
      ``s`` of ``turn_steps``, an arc of radius ``R >= turning_radius`` then a straight, or a
      straight then the arc, ending on the shortest lattice point such a motion reaches (see
      the module's notes);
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
    if name is None:
        name = f"{model.lower()}_r{radius:g}_res{res:g}_h{n}" + ("_rev" if reverse else "")
    return PrimitiveSet(prims, name=str(name), headings=angles.tolist(), start_bins=bins, resolution=res)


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


def _bin_moves(
    q: int,
    vectors: np.ndarray,
    angles: np.ndarray,
    steps: tuple[int, ...],
    radius: float,
    res: float,
    straight: float,
    spin: bool,
    slides: bool,
    limit: float,
) -> list[_Move]:
    """The moves of bin ``q`` (a first-quadrant bin), in the robot's frame."""
    n = len(vectors)
    h = float(angles[q])
    x, y = (int(v) for v in vectors[q])
    moves = [_straight("straight", (x, y), h, res, straight, limit, q, "rev_straight")]
    for s in steps:
        for sign, side in ((1, "left"), (-1, "right")):
            moves.append(_turn(q, (q + sign * s) % n, angles, radius, res, limit, f"{side}{s}"))
    if spin:
        for sign, side in ((1, "left"), (-1, "right")):
            delta = float(wrap_angle(angles[(q + sign) % n] - h))
            moves.append(_Move(f"spin_{side}1", "spin", 0.0, radius * abs(delta), turn=delta, radius=0.0))
    if slides:
        # Sideways exactly (the vector turned a quarter) and at exactly 45 degrees (the vector
        # plus its quarter turn): integer vectors, so the slides end on cells too.
        for label, vec, back in (
            ("slide_left", (-y, x), None),  # its reverse would be slide_right
            ("slide_right", (y, -x), None),
            ("slide_front_left", (x - y, x + y), "rev_slide_back_right"),
            ("slide_front_right", (x + y, y - x), "rev_slide_back_left"),
        ):
            moves.append(_straight(label, vec, h, res, straight, limit, q, back))
    return moves


def _straight(
    label: str,
    vec: tuple[int, int],
    heading: float,
    res: float,
    least: float,
    limit: float,
    q: int,
    reverse_label: str | None,
) -> _Move:
    """A move along the integer vector ``vec`` (absolute), repeated to at least ``least`` long,
    keeping the heading: a straight when ``vec`` is the heading's own, else a slide."""
    step = math.hypot(*vec) * res
    m = max(1, math.ceil(least / step - 1e-9))
    length = m * step
    if length > limit:
        raise InvalidInputError(
            f"max_length {limit:g}: the {label} of heading {q} is {length:.4g} long (the lattice "
            f"vector {vec} repeated to at least straight_length {least:g}): raise max_length"
        )
    end = _rotate(m * res * np.array(vec, dtype=np.float64), -heading)  # in the robot's frame
    kind = "straight" if label == "straight" else "slide"
    return _Move(label, kind, length, length, end=(float(end[0]), float(end[1])), reverse_label=reverse_label)


def _turn(i: int, j: int, angles: np.ndarray, radius: float, res: float, limit: float, label: str) -> _Move:
    """The shortest arc-and-straight from heading ``i`` to heading ``j`` ending on a cell."""
    hs, he = float(angles[i]), float(angles[j])
    delta = float(wrap_angle(he - hs))
    turn = abs(delta)
    sign = math.copysign(1.0, delta)
    rmin = radius / res  # the search is in cells
    # The end of a unit-radius arc turning by delta, in absolute terms, and the two headings.
    arc_end = _rotate(np.array([math.sin(turn), sign * (1.0 - math.cos(turn))]), hs)
    d_start = np.array([math.cos(hs), math.sin(hs)])
    d_end = np.array([math.cos(he), math.sin(he)])
    apex = rmin * arc_end
    # A cell centre of the wedge lies within this of its apex (module notes); a shorter end
    # than the best found lies no farther from the apex than the best's excess length.
    window = math.sqrt(0.5) / math.sin(turn / 2.0) + math.sqrt(0.5)
    best = _best_end(apex, window, arc_end, d_start, d_end, rmin, turn)
    if best is not None and best[0] > window:
        best = _best_end(apex, best[0] + 1.0, arc_end, d_start, d_end, rmin, turn)
    if best is None:  # not reached (the wedge holds a cell centre within the window): fail closed
        raise InvalidInputError(
            f"turning_radius {radius:g}: found no lattice end for the turn from heading {i} to {j} "
            f"at resolution {res:g}"
        )
    _, r_cells, l_cells, arc_first, p, q = best
    if l_cells < 1e-9 * max(1.0, rmin):  # a pure arc, but for rounding
        l_cells = 0.0
    length = (r_cells * turn + l_cells) * res
    if length > limit:
        raise InvalidInputError(
            f"max_length {limit:g}: the shortest lattice turn from heading {i} "
            f"({math.degrees(hs):.4g} deg) to {j} ({math.degrees(he):.4g} deg) with turning_radius "
            f"{radius:g} is {length:.4g} long: raise max_length"
        )
    end = _rotate(np.array([p, q], dtype=np.float64) * res, -hs)
    r = r_cells * res
    return _Move(
        f"{label}_r{r:.4g}",
        "turn",
        length,
        length,
        turn=delta,
        radius=r,
        straight=l_cells * res,
        arc_first=arc_first,
        end=(float(end[0]), float(end[1])),
        reverse_label=f"rev_{label}_r{r:.4g}",
    )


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


def _best_end(apex, window, arc_end, d_start, d_end, rmin, turn):
    """The shortest feasible lattice end within ``window`` cells of ``apex``.

    Returns ``(excess, R, L, arc_first, p, q)`` (lengths in cells; ``excess`` is the length
    beyond the tightest arc's), or None when no cell in the window is reachable.
    """
    if not window <= _MAX_WINDOW_CELLS:
        raise InvalidInputError(
            f"the turn's search window of {window:.3g} cells is more than the limit of "
            f"{_MAX_WINDOW_CELLS} cells"
        )
    w = math.ceil(window)
    cx, cy = round(float(apex[0])), round(float(apex[1]))
    gx, gy = np.meshgrid(np.arange(cx - w, cx + w + 1), np.arange(cy - w, cy + w + 1), indexing="ij")
    pts = np.stack([gx.ravel(), gy.ravel()], axis=-1).astype(np.float64)
    tol = 1e-9 * max(1.0, rmin)
    best = None
    # P = R * arc_end + L * d: arc then straight along the end heading, or straight along the
    # start heading then the arc (the arc's displacement does not depend on where it starts).
    for arc_first, d in ((True, d_end), (False, d_start)):
        basis = np.column_stack([arc_end, d])
        rl = np.linalg.solve(basis, pts.T).T  # (M, 2): R and L for every candidate end
        ok = (rl[:, 0] >= rmin - tol) & (rl[:, 1] >= -tol)
        if not ok.any():
            continue
        r_ok = np.maximum(rl[ok, 0], rmin)
        l_ok = np.maximum(rl[ok, 1], 0.0)
        length = r_ok * turn + l_ok
        # the shortest; ties go to the shorter straight, then the lower cell (deterministic)
        cand = pts[ok]
        k = np.lexsort((cand[:, 1], cand[:, 0], l_ok, np.round(length, 9)))[0]
        entry = (
            float(length[k] - rmin * turn),
            float(r_ok[k]),
            float(l_ok[k]),
            arc_first,
            int(cand[k, 0]),
            int(cand[k, 1]),
        )
        if best is None or (round(entry[0], 9), entry[2]) < (round(best[0], 9), best[2]):
            best = entry
    return best


def _rotate(xy: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * xy[0] - s * xy[1], s * xy[0] + c * xy[1]])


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
