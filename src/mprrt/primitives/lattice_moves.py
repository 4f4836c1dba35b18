"""The shapes of lattice primitives in the robot's frame, kept analytic until the set is built:
straights and slides along integer vectors, turns in place, and arc-and-straight turns ending on
the shortest lattice point they reach (the search of :mod:`mprrt.primitives.lattice_generator`'s
notes)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from ..se2 import wrap_angle
from .primitive import DEFAULT_TURN_SPACING

#: Largest radius, in cells, of the disc of end points searched for one turn (a few dozen are
#: needed at 72 headings; the bound keeps the search small whatever the input).
_MAX_WINDOW_CELLS = 400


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
