"""Reading and writing SBPL lattice primitive files (``.mprim``).

The format is the one SBPL's ``EnvironmentNAVXYTHETALATTICE::ReadMotionPrimitives`` reads
(``environment_navxythetalat.cpp``): whitespace-separated tokens, in this order::

    resolution_m: 0.025000
    min_turning_radius_m: 1.0        # optional: the headings are listed, one angle:<i> each
    numberofangles: 16
    angle:0 0.0                      # only with min_turning_radius_m, for i = 0 .. N-1, ascending
    totalnumberofprimitives: 112
    primID: 0                        # then per primitive:
    startangle_c: 0                  # its start heading's index
    endpose_c: 8 0 0                 # end cell dx dy (cells) and end heading index
    additionalactioncostmult: 1
    turning_radius: 0.0              # only with min_turning_radius_m
    intermediateposes: 10
    0.0000 0.0000 0.0000             # N lines x y theta: metres relative to the start cell,
    0.0222 0.0000 0.0000             # absolute radians; the first is the start pose itself
    ...

Without ``min_turning_radius_m`` the headings are uniform, ``2 pi i / numberofangles``. The set
takes the headings, ``resolution_m`` as its resolution and ``startangle_c`` as each primitive's
bin; a primitive is named ``h<startangle_c>_p<primID>`` and stored in the robot's frame (its
poses turned by minus its start heading, the start pose dropped).

**Cost.** SBPL costs a primitive ``ceil(1000 max(d / v, a / w)) * additionalactioncostmult``:
``d`` the length of the poses' polyline, ``a`` the turn between its start and end headings,
``v`` the nominal speed and ``w = (pi / 4) / timetoturn45degsinplace``. Divided by ``1000 / v``
to be in map units, as the project's costs are, it is ``max(d, r a) * mult`` with
``r = v / w`` (:data:`SBPL_TURN_COST_RADIUS`, 0.306 m from the ROS ``sbpl_lattice_planner``
defaults ``v = 0.4`` m/s, ``timetoturn45degsinplace = 0.6`` s): a move costs its length times
the multiplier (on every move of the two real files the length is the larger), and a turn in
place costs the angle turned times ``r``, times the multiplier. Pass ``turn_cost_radius`` for
other speeds. **Direction** is -1 for a primitive whose motion goes backwards along its start
heading (``pr2.mprim``'s, with multiplier 5), +1 otherwise.

**End pose.** SBPL's search moves the robot from its cell to ``endpose_c`` (the intermediate
poses only sweep the cells it checks), so a primitive's last pose is set to ``endpose_c``
exactly: the cell's centre at the end angle. The files round their poses to 4 decimals, and
SBPL's ``genmprim.m`` ends its turn to the next angle from an odd start angle 6.9 degrees short
of that angle (primitive 3 of every odd angle in ``pr2.mprim`` and
``unicycle_noturninplace.mprim``), which SBPL's rounding to the nearest angle accepts. So the
set is an exact lattice: each primitive, started on a cell at its start angle, ends on a cell
at its end angle.

The file is checked as SBPL checks it, and more, each problem one line naming the file, the
line and the field: the header's order and values (``numberofangles`` at most 360; listed angles
ascending in [0, 2 pi)); each primitive's ``startangle_c`` in range; its first pose at the origin
at the start heading; its last pose, discretised as SBPL does (``x / resolution`` and
``y / resolution`` rounded, the heading to the nearest angle), equal to ``endpose_c``; the
primitives' count the same at every start angle (SBPL's table has one width) and equal to
``totalnumberofprimitives``; no text after the last primitive. Counts are checked against their
limits before anything is read, so ``intermediateposes: 999999999999`` fails at once.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterator

import numpy as np

from .._atomic import atomic_write_text
from ..errors import PrimitiveError
from ..se2 import wrap_angle
from .lattice_checks import (
    HEADING_TOLERANCE,
    MAX_COORDINATE,
    POSITION_TOLERANCE,
    check_pose_numbers,
    drop_leading_origin,
    file_number,
    lattice_end,
    lattice_set,
    read_lattice_text,
    require_lattice,
    sampled_primitive,
    tidy,
    to_absolute,
    to_local,
    turning_parts,
    yaw_0_2pi,
)
from .primitive import DEFAULT_SPACING, MAX_COST, MAX_SAMPLES_PER_PRIMITIVE
from .primitive_set import MAX_BINS, MAX_SET_SAMPLES, PrimitiveSet

__all__ = ["SBPL_TURN_COST_RADIUS", "load_sbpl_mprim", "save_sbpl_mprim"]

#: ``nominalvel_mpersecs * timetoturn45degsinplace_secs / (pi / 4)`` with the ROS
#: sbpl_lattice_planner defaults (0.4 m/s, 0.6 s): the radius at which turning costs as much as
#: driving, in metres.
SBPL_TURN_COST_RADIUS = 0.4 * 0.6 / (math.pi / 4)

_TWO_PI = 2.0 * math.pi
_INT = re.compile(r"[+-]?\d{1,18}")
_TOKEN = re.compile(r"\S+")


class _Tokens:
    """The file's whitespace-separated tokens, read lazily (as SBPL's ``fscanf("%s")`` does), with
    the line of each for messages."""

    def __init__(self, text: str, src: str) -> None:
        self._text = text
        self._src = src
        self._iter: Iterator[re.Match[str]] = _TOKEN.finditer(text)
        self._pos = 0
        self._line = 1
        self._peeked: re.Match[str] | None = None

    def _advance(self) -> re.Match[str] | None:
        if self._peeked is not None:
            m, self._peeked = self._peeked, None
            return m
        m = next(self._iter, None)
        if m is not None:
            self._line += self._text.count("\n", self._pos, m.start())
            self._pos = m.start()
        return m

    def peek(self) -> str | None:
        if self._peeked is None:
            self._peeked = self._advance()
        return None if self._peeked is None else self._peeked.group()

    def where(self) -> str:
        return f"{self._src}: line {self._line}"

    def take(self, what: str) -> str:
        m = self._advance()
        if m is None:
            raise PrimitiveError(f"{self._src}: the file ends where {what} was expected (truncated?)")
        return m.group()

    def keyword(self, word: str) -> None:
        got = self.take(repr(word))
        if got != word:
            raise PrimitiveError(f"{self.where()}: expected {word!r}, got {_short(got)}")

    def integer(self, what: str, low: int, high: int) -> int:
        got = self.take(what)
        if not _INT.fullmatch(got):
            raise PrimitiveError(f"{self.where()}: {what} must be an integer, got {_short(got)}")
        value = int(got)
        if not low <= value <= high:
            raise PrimitiveError(f"{self.where()}: {what} must be from {low} to {high}, got {value}")
        return value

    def number(self, what: str) -> float:
        got = self.take(what)
        value = file_number(got)
        if value is None or not math.isfinite(value):
            raise PrimitiveError(f"{self.where()}: {what} must be a finite number, got {_short(got)}")
        return value


def _short(token: str) -> str:
    return repr(token if len(token) <= 40 else token[:37] + "...")


# --- reading ------------------------------------------------------------------------------------


def load_sbpl_mprim(
    path: str | os.PathLike,
    *,
    turn_cost_radius: float = SBPL_TURN_COST_RADIUS,
    spacing: float = DEFAULT_SPACING,
) -> PrimitiveSet:
    """Load an SBPL ``.mprim`` file as a heading-dependent set.

    Parameters
    ----------
    path : str or os.PathLike
    turn_cost_radius : float
        Metres of driving that turning one radian costs as much as (see the module docstring).
    spacing : float
        Gaps between a file's poses wider than this (or turning more than 5 degrees) are filled
        in, as :meth:`MotionPrimitive.sampled` does.

    Returns
    -------
    PrimitiveSet
        Named after the file's stem.

    Raises
    ------
    PrimitiveError
        If the file is missing or malformed; one line naming the file, the line and the field.

    Examples
    --------
    >>> import pathlib
    >>> here = pathlib.Path(__file__).parents[3] / "tests" / "data" / "primitives"
    >>> s = load_sbpl_mprim(here / "pr2.mprim")
    >>> len(s), s.n_bins, s.max_bin_size, s.resolution, s.names[:3]
    (112, 16, 7, 0.025, ['h0_p0', 'h0_p1', 'h0_p2'])
    """
    p, text = read_lattice_text(path, "SBPL primitive file")
    src = str(p)
    r_turn = float(turn_cost_radius)
    if not (math.isfinite(r_turn) and r_turn >= 0):
        raise PrimitiveError(f"turn_cost_radius must be a finite number >= 0, got {turn_cost_radius!r}")
    tok = _Tokens(text, src)
    res, headings, listed = _header(tok)
    tok.keyword("totalnumberofprimitives:")
    total = tok.integer("totalnumberofprimitives", 1, MAX_SET_SAMPLES)
    heading_array = np.array(headings)

    prims, bins, first_at = [], [], {}
    for k in range(total):
        prim, start, pid, line = _primitive(tok, k, total, heading_array, res, r_turn, listed, spacing)
        if (start, pid) in first_at:
            raise PrimitiveError(
                f"{line}: primID {pid} appears twice at startangle_c {start} (first at "
                f"{first_at[start, pid]})"
            )
        first_at[start, pid] = line.rsplit(": ", 1)[-1]
        prims.append(prim)
        bins.append(start)
    extra = tok.peek()
    if extra is not None:
        raise PrimitiveError(
            f"{tok.where()}: {_short(extra)} after the last of the {total} primitives that "
            "totalnumberofprimitives declares"
        )
    counts = np.bincount(np.array(bins), minlength=len(headings))
    if (counts != counts[0]).any():
        odd = int(np.argmax(counts != counts[0]))
        raise PrimitiveError(
            f"{src}: startangle_c {odd} has {counts[odd]} primitives but startangle_c 0 has "
            f"{counts[0]}: SBPL needs the same number at every start angle "
            f"(totalnumberofprimitives = numberofangles x primitives per angle)"
        )
    return lattice_set(prims, p.stem, headings, bins, res, src)


def _header(tok: _Tokens) -> tuple[float, list[float], bool]:
    """The file's resolution, its headings, and whether it lists them (else they are uniform)."""
    tok.keyword("resolution_m:")
    res = tok.number("resolution_m")
    if not 1e-6 <= res <= 1e6:
        raise PrimitiveError(f"{tok.where()}: resolution_m must be from 1e-6 to 1e6, got {res:g}")
    listed = tok.peek() == "min_turning_radius_m:"
    if listed:  # SBPL's sign that the file lists its (non-uniform) angles
        tok.keyword("min_turning_radius_m:")
        radius = tok.number("min_turning_radius_m")
        if not 0 <= radius <= MAX_COORDINATE:
            raise PrimitiveError(f"{tok.where()}: min_turning_radius_m must be >= 0, got {radius:g}")
    tok.keyword("numberofangles:")
    n = tok.integer("numberofangles", 1, MAX_BINS)
    if not listed:
        return res, [_TWO_PI * i / n for i in range(n)], listed
    headings: list[float] = []
    for i in range(n):
        tok.keyword(f"angle:{i}")
        a = tok.number(f"angle:{i}")
        if not 0.0 <= a < _TWO_PI + 1e-9 or (headings and a <= headings[-1]):
            raise PrimitiveError(
                f"{tok.where()}: angle:{i} is {a:g}: SBPL needs the angles ascending in [0, 2 pi)"
            )
        headings.append(a)
    return res, headings, listed


def _primitive(
    tok: _Tokens,
    k: int,
    total: int,
    headings: np.ndarray,
    res: float,
    r_turn: float,
    listed: bool,
    spacing: float,
) -> tuple:
    n = len(headings)
    tok.keyword("primID:")
    line = tok.where()
    pid = tok.integer("primID", 0, 10**9)
    tok.keyword("startangle_c:")
    start = tok.integer("startangle_c", 0, n - 1)
    what = f"primitive {k + 1} of {total} (primID {pid}, startangle_c {start})"
    tok.keyword("endpose_c:")
    cell = (tok.integer("endpose_c dx", -(10**9), 10**9), tok.integer("endpose_c dy", -(10**9), 10**9))
    end_index = tok.integer("endpose_c theta", -(10**9), 10**9) % n  # SBPL normalises it
    tok.keyword("additionalactioncostmult:")
    mult = tok.integer("additionalactioncostmult", 1, 10**9)
    if listed:
        tok.keyword("turning_radius:")
        radius = tok.number("turning_radius")
        if not 0 <= radius <= MAX_COORDINATE:
            raise PrimitiveError(f"{tok.where()}: {what}: turning_radius must be >= 0, got {radius:g}")
    tok.keyword("intermediateposes:")
    count = tok.integer("intermediateposes", 1, MAX_SAMPLES_PER_PRIMITIVE + 1)
    poses = np.empty((count, 3))
    for i in range(count):
        x, y, theta = (tok.number(f"{what}: intermediate pose {i} {c}") for c in ("x", "y", "theta"))
        check_pose_numbers(x, y, theta, f"{tok.where()}: {what}: intermediate pose {i}")
        poses[i] = x, y, theta
    where = f"{line}: {what}"
    h = float(headings[start])
    x0, y0, t0 = poses[0]
    if max(abs(x0), abs(y0)) > POSITION_TOLERANCE * res or abs(wrap_angle(t0 - h)) > HEADING_TOLERANCE:
        raise PrimitiveError(
            f"{where}: the first intermediate pose ({x0:g}, {y0:g}, {t0:g}) is not the start pose "
            f"(0, 0, {h:.6g}) of startangle_c {start}"
        )
    x, y, theta = poses[-1]
    # SBPL's check: the start cell's centre plus the last pose, in cells (CONTXY2DISC), and the
    # angle nearest its heading (ContTheta2Disc), must be endpose_c.
    got = (math.floor((x + res / 2) / res), math.floor((y + res / 2) / res))
    got_theta = int(np.argmin(np.abs(wrap_angle(theta - headings))))
    if got != cell or got_theta != end_index:
        raise PrimitiveError(
            f"{where}: the last intermediate pose ({x:g}, {y:g}, {theta:g}) is at cell "
            f"{got[0]} {got[1]} {got_theta}, not endpose_c {cell[0]} {cell[1]} {end_index}"
        )
    # SBPL moves the robot to endpose_c (the poses only sweep the cells it checks): end there.
    poses[-1] = cell[0] * res, cell[1] * res, headings[end_index]
    local = drop_leading_origin(to_local(poses, h))
    if len(local) == 0:
        raise PrimitiveError(f"{where}: the intermediate poses never leave the start pose")
    length = float(np.hypot(*np.diff(poses[:, :2], axis=0).T).sum())
    turned = abs(float(wrap_angle(headings[end_index] - h)))
    cost = max(length, r_turn * turned) * mult
    if not cost > 0:
        raise PrimitiveError(f"{where}: it costs nothing (no length, and turn_cost_radius is 0)")
    if cost > MAX_COST:
        raise PrimitiveError(f"{where}: its cost {cost:g} is more than the limit of {MAX_COST:g}")
    return sampled_primitive(f"h{start}_p{pid}", local, cost, where, spacing=spacing), start, pid, line


# --- writing ------------------------------------------------------------------------------------


def save_sbpl_mprim(
    pset: PrimitiveSet, path: str | os.PathLike, *, turn_cost_radius: float = SBPL_TURN_COST_RADIUS
) -> None:
    """Write a lattice set as an SBPL ``.mprim`` file, atomically.

    Evenly spaced headings starting at 0 give the plain format; others are listed (SBPL's
    ``min_turning_radius_m`` and ``angle:<i>`` lines, ascending; each primitive then has a
    ``turning_radius``). Poses are every sample of each primitive after the start pose, relative
    to the start cell with absolute headings, to 12 decimals (SBPL's files have 4). ``primID`` numbers the
    primitives of each start angle in order, unless every name is ``h<bin>_p<id>`` with distinct
    ids (a set read from an SBPL file), which keep their ids. ``additionalactioncostmult`` is the
    primitive's cost over SBPL's base cost ``max(length, turn_cost_radius * turn)``, rounded to
    an integer >= 1 (exact for a set read from an SBPL file with the same ``turn_cost_radius``).

    Raises
    ------
    PrimitiveError
        If the set is not a lattice set, a primitive ends off the lattice, or the start headings
        have different numbers of primitives (SBPL needs the same number at each).
    """
    pset = require_lattice(pset, "SBPL")
    r_turn = float(turn_cost_radius)
    if not (math.isfinite(r_turn) and r_turn >= 0):
        raise PrimitiveError(f"turn_cost_radius must be a finite number >= 0, got {turn_cost_radius!r}")
    sizes = np.diff(pset.bin_starts)
    if (sizes != sizes[0]).any():
        b = int(np.argmax(sizes != sizes[0]))
        raise PrimitiveError(
            f"primitive set {pset.name!r}: heading bin {b} has {sizes[b]} primitives but bin 0 has "
            f"{sizes[0]}: SBPL needs the same number at every start heading"
        )
    n = pset.n_bins
    angles = yaw_0_2pi(pset.bin_headings)
    order = np.argsort(angles, kind="stable")  # SBPL's angle index of each bin: ascending
    index_of_bin = np.empty(n, dtype=np.int64)
    index_of_bin[order] = np.arange(n)
    uniform = bool(np.all(np.abs(angles[order] - _TWO_PI * np.arange(n) / n) < 1e-9))
    sbpl_headings = angles[order]
    ids = _prim_ids(pset)

    blocks, radii = [], []
    for row, p in enumerate(pset):
        start = int(index_of_bin[pset.start_bins[row]])
        h = float(sbpl_headings[start])
        dx, dy, end = lattice_end(pset, row, sbpl_headings, "SBPL")
        arc, _, turned = turning_parts(p)
        radius = arc / turned if arc > 0.0 and turned > 1e-9 else 0.0
        if radius > 0.0:
            radii.append(radius)
        base = max(p.length, r_turn * abs(float(wrap_angle(sbpl_headings[end] - h))))
        mult = max(1, round(p.cost / base)) if base > 0 else 1
        poses = tidy(to_absolute(np.vstack([np.zeros((1, 3)), p.samples]), h))
        block = [
            f"primID: {ids[row]}",
            f"startangle_c: {start}",
            f"endpose_c: {dx} {dy} {end}",
            f"additionalactioncostmult: {mult}",
        ]
        if not uniform:
            block.append(f"turning_radius: {radius!r}")
        block.append(f"intermediateposes: {len(poses)}")
        block.extend(f"{x!r} {y!r} {t!r}" for x, y, t in poses.tolist())
        blocks.append((start, row, block))
    lines = [f"resolution_m: {float(pset.resolution)!r}"]
    if not uniform:
        lines.append(f"min_turning_radius_m: {min(radii) if radii else 0.0!r}")
    lines.append(f"numberofangles: {n}")
    if not uniform:
        lines.extend(f"angle:{i} {a!r}" for i, a in enumerate(sbpl_headings.tolist()))
    lines.append(f"totalnumberofprimitives: {len(pset)}")
    # Listed by start angle, as SBPL's files are (a set's bins need not be in ascending order).
    for _, _, block in sorted(blocks, key=lambda item: item[:2]):
        lines.extend(block)
    atomic_write_text(path, "\n".join(lines) + "\n")


def _prim_ids(pset: PrimitiveSet) -> list[int]:
    """The names' ids when every name is ``h<bin>_p<id>`` and ids are distinct within each bin,
    else each primitive's rank within its bin."""
    ranks = (np.arange(len(pset)) - pset.bin_starts[pset.start_bins]).tolist()
    ids, seen = [], set()
    for name, b in zip(pset.names, pset.start_bins.tolist(), strict=True):
        m = re.fullmatch(r"h(\d{1,9})_p(\d{1,9})", name)
        if m is None or int(m.group(1)) != b or (b, int(m.group(2))) in seen:
            return ranks
        seen.add((b, int(m.group(2))))
        ids.append(int(m.group(2)))
    return ids
