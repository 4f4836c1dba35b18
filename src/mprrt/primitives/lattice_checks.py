"""State-lattice primitive sets: the resolution check, rescaling, and what the file formats share.

A lattice set (read from a nav2 or SBPL file, or generated) was made for one cell size: each of
its primitives, started on a cell centre at its bin's heading, ends on a cell centre at another
bin's heading. On a map of another resolution it would end between cells, so
:func:`check_resolution` refuses the pair unless the set is :func:`rescaled` first.

The readers in :mod:`~mprrt.primitives.nav2` and :mod:`~mprrt.primitives.sbpl` share the rest:
a bounded file read, the change between a file's absolute poses and the robot's frame, the
direction of a motion, and the tolerances a pose must meet to be "on the lattice".
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path as FilePath

import numpy as np

from .._checks import finite_float
from .._inputs import read_bytes
from .._yamlfile import input_path
from ..errors import InvalidInputError, PrimitiveError
from ..se2 import wrap_angle
from .primitive import DEFAULT_SPACING, MAX_LENGTH, MAX_TURN, MotionPrimitive
from .primitive_set import PrimitiveSet

__all__ = [
    "HEADING_TOLERANCE",
    "MAX_LATTICE_FILE_BYTES",
    "POSITION_TOLERANCE",
    "check_resolution",
    "rescaled",
]

#: Largest nav2 or SBPL file read, in bytes. Real files are tens of kilobytes; 16 MiB holds
#: several hundred thousand poses, more than a set may keep (``MAX_SET_SAMPLES``), while the
#: parsed form of a hostile file of that size stays within a few hundred megabytes.
MAX_LATTICE_FILE_BYTES = 16 * 2**20

#: How far from a cell centre, in cells, a pose that should be on one may lie. Files round their
#: poses (nav2's generator to 5 decimals, SBPL's to 4: 0.002 of a 2.5 cm cell, 0.005 of a 1 cm
#: cell); a primitive that really misses its cell misses it by far more.
POSITION_TOLERANCE = 0.01

#: How far from a bin's heading, in radians, a pose that should be at it may turn. SBPL files
#: round headings to 4 decimals (5e-5 rad); bins are at least 1 degree (0.017 rad) apart.
HEADING_TOLERANCE = 1e-3

#: Largest coordinate read from a file, in map units: a primitive longer than ``MAX_LENGTH`` is
#: refused anyway, and the bound keeps rotations of the poses from overflowing.
MAX_COORDINATE = MAX_LENGTH

_TWO_PI = 2.0 * math.pi


def read_lattice_text(path: str | os.PathLike, kind: str) -> tuple[FilePath, str]:
    """The path and the UTF-8 text of a lattice file, at most :data:`MAX_LATTICE_FILE_BYTES`.

    Raises
    ------
    PrimitiveError
        Naming the file: not a path, missing or unreadable, too large, not UTF-8.
    """
    p = input_path(path, kind, PrimitiveError)
    data = read_bytes(
        p, kind, PrimitiveError, limit=MAX_LATTICE_FILE_BYTES, limit_name="MAX_LATTICE_FILE_BYTES"
    )
    try:
        return p, data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise PrimitiveError(
            f"{p}: {kind} is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})"
        ) from None


def to_local(poses: np.ndarray, heading: float) -> np.ndarray:
    """Poses (N, 3) given relative to the start cell with absolute yaw, in the robot's frame.

    The robot starts at the origin facing ``heading``: positions turn by ``-heading`` and yaws
    lose it, ``local = (R(-h) (x, y), wrap(yaw - h))``.
    """
    c, s = math.cos(heading), math.sin(heading)
    x, y = poses[:, 0], poses[:, 1]
    return np.stack([c * x + s * y, -s * x + c * y, wrap_angle(poses[:, 2] - heading)], axis=-1)


def to_absolute(local: np.ndarray, heading: float) -> np.ndarray:
    """The inverse of :func:`to_local`; yaws unwrapped (``heading`` plus the local yaw)."""
    c, s = math.cos(heading), math.sin(heading)
    x, y = local[:, 0], local[:, 1]
    return np.stack([c * x - s * y, s * x + c * y, heading + local[:, 2]], axis=-1)


def yaw_0_2pi(yaw: np.ndarray) -> np.ndarray:
    """Angles in ``[0, 2 pi)``, as nav2 files write them (within 1e-12 of 2 pi is 0)."""
    out = np.mod(np.asarray(yaw, dtype=np.float64), _TWO_PI)
    return np.where(out >= _TWO_PI - 1e-12, 0.0, out)  # mod of -1e-17 is 2 pi - 1 ulp, or 2 pi


def tidy(values: np.ndarray) -> np.ndarray:
    """Numbers to write: rounded to 12 decimals, so that a pose computed as 0.3999999999999999
    is written 0.4 (a picometre, or a 1e-12 rad, is far below any file's precision)."""
    return np.round(np.asarray(values, dtype=np.float64), 12) + 0.0  # + 0.0: no "-0.0"


def drop_leading_origin(local: np.ndarray) -> np.ndarray:
    """``local`` without its leading poses at the origin, heading +x (nav2's in-place turns and
    SBPL's primitives start with the start pose itself, which a primitive's samples exclude)."""
    still = (np.hypot(local[:, 0], local[:, 1]) < 1e-9) & (np.abs(local[:, 2]) < 1e-9)
    first = int(np.argmin(still)) if not still.all() else len(local)
    return local[first:]


def motion_direction(local: np.ndarray, where: str = "primitive") -> int:
    """``-1`` if the motion through the local poses (N, 3) goes backwards, else ``+1``.

    Each step from the previous pose (the origin first) is projected on the heading midway
    through it: the sum is the progress along the robot's own axis. A reversing primitive makes
    negative progress; a forward one, a sideways slide and an in-place turn do not.

    Raises
    ------
    PrimitiveError
        For poses that drive forwards and then backwards (or the other way) within the one
        primitive: a cusp has no single direction, so no reverse penalty or gear change could
        be charged for it; ``where`` names the primitive.
    """
    full = np.vstack([np.zeros((1, 3)), local])
    step = np.diff(full, axis=0)
    mid = full[:-1, 2] + wrap_angle(step[:, 2]) / 2.0
    along = step[:, 0] * np.cos(mid) + step[:, 1] * np.sin(mid)
    dist = np.hypot(step[:, 0], step[:, 1])
    # A step counts as driving when most of it lies along the heading (a file's rounding makes
    # tiny sideways jitter, and slides move across the heading).
    ahead, back = along > 0.5 * dist + 1e-12, along < -0.5 * dist - 1e-12
    if ahead.any() and back.any():
        i, j = int(np.argmax(ahead)), int(np.argmax(back))
        raise PrimitiveError(
            f"{where}: its poses drive forwards (pose {i}) and backwards (pose {j}): one primitive "
            f"must keep one direction; split it at the cusp"
        )
    progress = float(np.sum(along))
    total = float(np.sum(dist))
    return -1 if progress < -1e-9 * max(total, 1.0) else 1


def turning_parts(p: MotionPrimitive) -> tuple[float, float, float]:
    """``(arc_length, straight_length, turned)`` of a primitive: the length driven while
    turning, the length driven straight, and the absolute heading change while driving.

    The writers describe primitives this way (nav2's ``arc_length``, ``straight_length``,
    ``trajectory_radius = arc_length / turned``); turning in place counts in neither length.
    """
    full = np.vstack([np.zeros((1, 3)), p.samples])
    step = np.diff(full, axis=0)
    dist = np.hypot(step[:, 0], step[:, 1])
    dyaw = np.abs(wrap_angle(step[:, 2]))
    moving = dist > 1e-12
    turning = moving & (dyaw > 1e-9)
    arc = float(dist[turning].sum())
    return arc, float(dist[moving & ~turning].sum()), float(dyaw[turning].sum())


def sampled_primitive(
    name: str, local: np.ndarray, cost: float, where: str, *, spacing: float = DEFAULT_SPACING
) -> MotionPrimitive:
    """:meth:`MotionPrimitive.sampled` of the local poses, its direction from the motion; an
    error names ``where`` (the file and the primitive)."""
    direction = motion_direction(local, where)
    try:
        return MotionPrimitive.sampled(name, local, cost=cost, direction=direction, spacing=spacing)
    except PrimitiveError as exc:
        raise PrimitiveError(f"{where}: {exc}") from None


def file_number(text: str) -> float | None:
    """A decimal number token (``-1.5``, ``2e-3``) as a float, or None for anything else
    (``nan``, ``inf``, ``0x1p3`` and ``1_000``, which :func:`float` would take)."""
    if len(text) > 400 or not _DECIMAL.fullmatch(text):
        return None
    return float(text)


_DECIMAL = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


def lattice_set(
    prims: list, name: str, headings, bins: list[int], resolution: float, src: str
) -> PrimitiveSet:
    """The set a lattice file describes; any problem the set finds is one line naming ``src``."""
    try:
        return PrimitiveSet(prims, name, headings=headings, start_bins=bins, resolution=resolution)
    except PrimitiveError as exc:
        raise PrimitiveError(f"{src}: {exc}") from None


def check_pose_numbers(x: float, y: float, yaw: float, what: str) -> None:
    """Refuse a pose with a non-finite or absurd number (``what`` names it)."""
    for label, value, limit in (("x", x, MAX_COORDINATE), ("y", y, MAX_COORDINATE), ("yaw", yaw, MAX_TURN)):
        if not math.isfinite(value):
            raise PrimitiveError(f"{what}: {label} must be a finite number, got {value!r}")
        if abs(value) > limit:
            raise PrimitiveError(f"{what}: {label} {value:g} is beyond +-{limit:g}")


def off_grid(x: float, y: float, resolution: float) -> float:
    """How far, in cells, the position is from the nearest cell centre (the larger of x and y)."""
    return max(abs(x / resolution - round(x / resolution)), abs(y / resolution - round(y / resolution)))


def heading_gap(yaw: float, heading: float) -> float:
    """``|yaw - heading|``, wrapped, radians."""
    return abs(float(wrap_angle(yaw - heading)))


def lattice_end(pset: PrimitiveSet, row: int, headings: np.ndarray, fmt: str) -> tuple[int, int, int]:
    """Where primitive ``row`` of a lattice set ends: cells ``(dx, dy)`` and its end heading's index
    into ``headings`` (the absolute headings the file will list), for a writer of format ``fmt``.

    Raises
    ------
    PrimitiveError
        If the end is off the lattice: not within :data:`POSITION_TOLERANCE` of a cell or not
        within :data:`HEADING_TOLERANCE` of a heading (``fmt`` files cannot hold such a motion).
    """
    p = pset[row]
    h = float(pset.bin_headings[pset.start_bins[row]])
    end = to_absolute(p.end[None, :], h)[0]
    res = float(pset.resolution)
    if off_grid(end[0], end[1], res) > POSITION_TOLERANCE:
        raise PrimitiveError(
            f"primitive {p.name!r} ends at ({end[0]:.6g}, {end[1]:.6g}), not on a cell of the set's "
            f"{res:g} lattice: a {fmt} file needs every primitive to end on one"
        )
    gaps = np.abs(wrap_angle(end[2] - headings))
    k = int(np.argmin(gaps))
    if gaps[k] > HEADING_TOLERANCE:
        raise PrimitiveError(
            f"primitive {p.name!r} ends at heading {math.degrees(end[2]):.6g} deg, none of the set's "
            f"headings: a {fmt} file needs every primitive to end on one"
        )
    return round(end[0] / res), round(end[1] / res), k


def require_lattice(pset: object, fmt: str) -> PrimitiveSet:
    """``pset`` if it is a heading-dependent set with a resolution, else a PrimitiveError."""
    if not isinstance(pset, PrimitiveSet):
        raise PrimitiveError(f"a {fmt} file is written from a PrimitiveSet, got {type(pset).__name__}")
    if not pset.heading_dependent or pset.resolution is None:
        raise PrimitiveError(
            f"primitive set {pset.name!r} is not a lattice set (it has "
            f"{'no resolution' if pset.heading_dependent else 'no headings'}): a {fmt} file holds "
            "primitives per start heading, for one cell size"
        )
    return pset


# --- the resolution check and rescaling --------------------------------------------------------

#: Relative difference under which two resolutions are the same (files print them to 6 digits).
RESOLUTION_RTOL = 1e-6


def check_resolution(
    pset: PrimitiveSet,
    map_resolution: float,
    *,
    source: str | None = None,
    hint: str = "pass --rescale-primitives to scale the set",
) -> None:
    """Refuse a lattice set made for another cell size than the map's.

    Parameters
    ----------
    pset : PrimitiveSet
        A set without a :attr:`~PrimitiveSet.resolution` (not a lattice's) always passes.
    map_resolution : float
        The map's cell size, map units, > 0.
    source : str, optional
        What the message calls the set (its file); defaults to the set's name.
    hint : str
        The way out the message suggests.

    Raises
    ------
    PrimitiveError
        If the resolutions differ by more than one part in a million, in one line such as
        ``primitives ackermann.json: lattice resolution 0.05 m does not match the map's 0.025 m;
        pass --rescale-primitives to scale the set``.
    InvalidInputError
        If ``map_resolution`` is not a positive number.

    Examples
    --------
    >>> arrows = [MotionPrimitive.arc("ahead", 0.0, 0.1)]
    >>> lattice = PrimitiveSet(arrows, "arrows", headings=[0.0], start_bins=[0], resolution=0.05)
    >>> check_resolution(lattice, 0.05)
    >>> check_resolution(lattice, 0.025)
    Traceback (most recent call last):
    ...
    mprrt.errors.PrimitiveError: primitives arrows: lattice resolution 0.05 m does not match the map's 0.025 m; pass --rescale-primitives to scale the set
    """
    res = finite_float(map_resolution, "map resolution", error=InvalidInputError)
    if res <= 0:
        raise InvalidInputError(f"map resolution must be greater than 0, got {map_resolution!r}")
    if pset.resolution is None:
        return
    if abs(pset.resolution - res) > RESOLUTION_RTOL * max(pset.resolution, res):
        raise PrimitiveError(
            f"primitives {source if source is not None else pset.name}: lattice resolution "
            f"{pset.resolution:g} m does not match the map's {res:g} m; {hint}"
        )


def rescaled(pset: PrimitiveSet, resolution: float) -> PrimitiveSet:
    """The lattice set scaled to another cell size: every position, length and cost times
    ``resolution / pset.resolution``; headings, bins, names and directions unchanged.

    Arcs stay arcs (curvature divided by the factor) and turn-then-straight motions keep their
    turn; sampled motions scale their samples exactly, then fill gaps wider than the default
    spacing as :meth:`MotionPrimitive.sampled` does (along the same straight pieces, so the
    motion is the same). Costs scale with the lengths, in-place turns' too: a lattice's cost is
    counted in cells.

    Parameters
    ----------
    pset : PrimitiveSet
        A set with a resolution.
    resolution : float
        The new cell size, map units, > 0.

    Returns
    -------
    PrimitiveSet
        With ``resolution`` as its resolution.

    Raises
    ------
    PrimitiveError
        If the set has no resolution, or ``resolution`` is not a positive number.

    Examples
    --------
    >>> arrows = [MotionPrimitive.arc("ahead", 0.0, 0.1)]
    >>> lattice = PrimitiveSet(arrows, "arrows", headings=[0.0], start_bins=[0], resolution=0.05)
    >>> half = rescaled(lattice, 0.025)
    >>> half.resolution, half[0].end.tolist(), half[0].cost
    (0.025, [0.05, 0.0, 0.0], 0.05)
    """
    if pset.resolution is None:
        raise PrimitiveError(
            f"primitive set {pset.name!r} has no resolution (it is not a lattice's): nothing to rescale"
        )
    res = finite_float(resolution, "resolution", error=PrimitiveError)
    if not 1e-6 <= res <= 1e6:
        raise PrimitiveError(f"resolution must be from 1e-6 to 1e6, got {resolution!r}")
    k = res / pset.resolution
    prims = []
    for p in pset:
        if p.kind == "arc":
            q = MotionPrimitive.arc(
                p.name, p.curvature / k, p.length * k, direction=p.direction, cost=p.cost * k
            )
        elif p.kind == "turn_then_straight":
            q = MotionPrimitive.turn_then_straight(
                p.name, p.turn, p.length * k, direction=p.direction, cost=p.cost * k
            )
        else:
            samples = p.samples * np.array([k, k, 1.0])
            q = MotionPrimitive.sampled(p.name, samples, cost=p.cost * k, direction=p.direction)
        prims.append(q)
    headings = pset.bin_headings.tolist() if pset.heading_dependent else None
    bins = pset.start_bins.tolist() if pset.heading_dependent else None
    return PrimitiveSet(prims, pset.name, headings=headings, start_bins=bins, resolution=res)
