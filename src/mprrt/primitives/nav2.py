"""Reading and writing nav2 Smac State Lattice primitive files (JSON).

The format is the one ``nav2_smac_planner``'s generator (``lattice_primitives/``) writes and its
lattice node (``node_lattice.cpp``, ``utils.hpp``) reads::

    {"version": 1.0, "date_generated": "...",
     "lattice_metadata": {"motion_model": "diff", "turning_radius": 0.5, "grid_resolution": 0.05,
                          "num_of_headings": 16, "heading_angles": [0.0, 0.4636, ...],
                          "number_of_trajectories": 88, ...},
     "primitives": [{"trajectory_id": 0, "start_angle_index": 0, "end_angle_index": 13,
                     "left_turn": false, "trajectory_radius": 0.52586, "trajectory_length": 0.64852,
                     "arc_length": 0.58221, "straight_length": 0.06631,
                     "poses": [[0.04981, -0.00236, 6.18832], ...]}, ...]}

``heading_angles`` (radians in [0, 2 pi), not evenly spaced: chosen so that straight moves land
on cells) become the set's headings, ``grid_resolution`` its resolution and
``start_angle_index`` each primitive's bin. A pose ``[x, y, yaw]`` is relative to the start cell
with an absolute yaw; the first is the first step, except in-place turns, which start with the
start pose itself (dropped here). Primitives are stored in the robot's frame: turned by minus
their start heading. Each is named ``h<start_angle_index>_t<trajectory_id>``.

Costs are nav2's (``NodeLattice::getTraversalCost``), in map units: a move costs its
``trajectory_length``; a motion nav2 takes for a turn in place (``trajectory_length`` under
1e-4) costs nav2's ``rotation_penalty`` (5 cells by default) times ``grid_resolution``, whatever
the angle. nav2's other penalties (turning, changing turn direction, cost of the cells) are
planner settings, not the file's. Every primitive of a file drives forward, and nav2 adds reverse
motion itself; a primitive whose motion goes backwards along its start heading (one written from
a set with reverse primitives) reads as direction -1.

The file is checked the way nav2 relies on it and more: the metadata fields exist with the
right types, ``num_of_headings`` equals the number of ``heading_angles`` and
``number_of_trajectories`` the number of primitives, the primitives are listed by start heading
(nav2 groups consecutive ones) and every heading has some, the angle indices are in range, and
each primitive's last pose lies on a cell (within :data:`~mprrt.primitives.lattice.POSITION_TOLERANCE`)
at the heading of its ``end_angle_index`` (within :data:`~mprrt.primitives.lattice.HEADING_TOLERANCE`).
That last pose is then set exactly on the cell and the heading (the generator rounds poses to 5
decimals), so that the set is an exact lattice.
"""

from __future__ import annotations

import datetime
import json
import math
import numbers
import os
import re

import numpy as np

from .._atomic import atomic_write_text
from .._jsonfile import parse_json
from .._yamlfile import short_repr
from ..errors import PrimitiveError
from .lattice_checks import (
    HEADING_TOLERANCE,
    MAX_COORDINATE,
    POSITION_TOLERANCE,
    drop_leading_origin,
    heading_gap,
    lattice_end,
    lattice_set,
    off_grid,
    read_lattice_text,
    require_lattice,
    sampled_primitive,
    tidy,
    to_absolute,
    to_local,
    turning_parts,
    yaw_0_2pi,
)
from .primitive import DEFAULT_SPACING, MAX_COST, MAX_SAMPLES_PER_PRIMITIVE, MAX_TURN, MotionPrimitive
from .primitive_set import MAX_BINS, PrimitiveSet

__all__ = ["NAV2_ROTATION_PENALTY", "load_nav2_lattice", "save_nav2_lattice"]

#: nav2's default ``rotation_penalty``: the cost of a turn in place, in cells.
NAV2_ROTATION_PENALTY = 5.0

#: Largest trajectory_id and number_of_trajectories (nav2 reads them as unsigned int).
_MAX_ID = 2**32 - 1

#: nav2 takes a primitive shorter than this (metres, ``trajectory_length``) for a turn in place.
_IN_PLACE_LENGTH = 1e-4

_METADATA = ("motion_model", "turning_radius", "grid_resolution", "num_of_headings", "heading_angles",
             "number_of_trajectories")  # fmt: skip
_PRIMITIVE = ("trajectory_id", "start_angle_index", "end_angle_index", "left_turn", "trajectory_radius",
              "trajectory_length", "arc_length", "straight_length", "poses")  # fmt: skip
_NAME = re.compile(r"h(\d{1,9})_t(\d{1,9})")


# --- reading ------------------------------------------------------------------------------------


def load_nav2_lattice(
    path: str | os.PathLike,
    *,
    rotation_penalty: float = NAV2_ROTATION_PENALTY,
    spacing: float = DEFAULT_SPACING,
) -> PrimitiveSet:
    """Load a nav2 Smac State Lattice primitive file as a heading-dependent set.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.json`` file.
    rotation_penalty : float
        The cost of a turn in place, in cells (nav2's planner parameter of that name, default 5).
    spacing : float
        Gaps between a file's poses wider than this (or turning more than 5 degrees) are filled
        in, as :meth:`MotionPrimitive.sampled` does.

    Returns
    -------
    PrimitiveSet
        Named after the file's stem, with the file's ``heading_angles`` as headings and its
        ``grid_resolution`` as resolution.

    Raises
    ------
    PrimitiveError
        If the file is missing, not strict JSON (NaN, numbers beyond the float range, repeated
        keys, nesting deeper than 100) or not a valid lattice file; one line naming the file and
        the field or primitive.

    Examples
    --------
    >>> import pathlib
    >>> here = pathlib.Path(__file__).parents[3] / "tests" / "data" / "primitives"
    >>> s = load_nav2_lattice(here / "ackermann_0.5m_5cm.json")
    >>> len(s), s.n_bins, s.resolution, s.names[:2]
    (72, 16, 0.05, ['h0_t0', 'h0_t1'])
    """
    p, text = read_lattice_text(path, "nav2 lattice file")
    src = str(p)
    doc = parse_json(text, src, PrimitiveError)
    if not isinstance(doc, dict):
        raise PrimitiveError(f"{src}: expected a JSON object with lattice_metadata and primitives")
    meta, res, headings = _metadata(doc, src)
    entries = doc.get("primitives")
    if not isinstance(entries, list):
        raise PrimitiveError(f"{src}: field 'primitives' must be a list, got {short_repr(entries)}")
    if not entries:
        raise PrimitiveError(f"{src}: field 'primitives' is empty")
    where = f"{src}: lattice_metadata"
    declared = _integer(
        meta["number_of_trajectories"], f"{where}: field 'number_of_trajectories'", 0, _MAX_ID
    )
    if declared != len(entries):
        raise PrimitiveError(
            f"{where}: number_of_trajectories is {declared} but the file lists {len(entries)} primitives"
        )
    penalty = _number(rotation_penalty, "rotation_penalty", low=0.0, high=MAX_COST, exclusive_low=True)
    prims, bins = _primitives(entries, src, headings, res, penalty * res, spacing)
    return lattice_set(prims, p.stem, headings, bins, res, src)


def _metadata(doc: dict, src: str) -> tuple[dict, float, list[float]]:
    """The file's ``lattice_metadata``, checked: the object, its resolution and its headings."""
    meta = doc.get("lattice_metadata")
    if not isinstance(meta, dict):
        raise PrimitiveError(f"{src}: field 'lattice_metadata' must be an object, got {short_repr(meta)}")
    for key in _METADATA:
        if key not in meta:
            raise PrimitiveError(f"{src}: lattice_metadata: missing field {key!r}")
    where = f"{src}: lattice_metadata"
    if not isinstance(meta["motion_model"], str):
        raise PrimitiveError(
            f"{where}: field 'motion_model' must be a string, got {short_repr(meta['motion_model'])}"
        )
    _number(meta["turning_radius"], f"{where}: field 'turning_radius'", low=0.0, high=MAX_COORDINATE)
    res = _number(meta["grid_resolution"], f"{where}: field 'grid_resolution'", low=1e-6, high=1e6)
    n_headings = _integer(meta["num_of_headings"], f"{where}: field 'num_of_headings'", 1, MAX_BINS)
    angles = meta["heading_angles"]
    if not isinstance(angles, list):
        raise PrimitiveError(f"{where}: field 'heading_angles' must be a list, got {short_repr(angles)}")
    if len(angles) != n_headings:
        raise PrimitiveError(
            f"{where}: num_of_headings is {n_headings} but heading_angles lists {len(angles)} angles"
        )
    headings = [
        _number(a, f"{where}: heading_angles[{i}]", low=-2 * math.pi, high=2 * math.pi)
        for i, a in enumerate(angles)
    ]
    return meta, res, headings


def _primitives(entries: list, src: str, headings: list[float], res: float, rotation_cost: float,
                spacing: float) -> tuple[list, list[int]]:  # fmt: skip
    """Every entry's primitive and start bin: listed by start heading, no two alike, every
    heading with at least one."""
    prims, bins, names = [], [], {}
    previous_start = 0
    for i, entry in enumerate(entries):
        prim, start = _primitive(entry, i, src, headings, res, rotation_cost, spacing)
        if start < previous_start:
            raise PrimitiveError(
                f"{src}: primitives[{i}]: start_angle_index {start} after {previous_start}: nav2 "
                "needs the primitives listed by start heading"
            )
        previous_start = start
        if prim.name in names:
            raise PrimitiveError(
                f"{src}: primitives[{i}]: trajectory_id and start_angle_index repeat those of "
                f"primitives[{names[prim.name]}] ({prim.name})"
            )
        names[prim.name] = i
        prims.append(prim)
        bins.append(start)
    missing = sorted(set(range(len(headings))) - set(bins))
    if missing:
        raise PrimitiveError(
            f"{src}: no primitive starts at heading {missing[0]} "
            f"({math.degrees(headings[missing[0]]):.6g} deg): every heading needs at least one"
        )
    return prims, bins


def _primitive(
    entry: object,
    i: int,
    src: str,
    headings: list[float],
    res: float,
    rotation_cost: float,
    spacing: float,
) -> tuple:
    where = f"{src}: primitives[{i}]"
    if not isinstance(entry, dict):
        raise PrimitiveError(f"{where}: expected an object, got {short_repr(entry)}")
    for key in _PRIMITIVE:
        if key not in entry:
            raise PrimitiveError(f"{where}: missing field {key!r}")
    tid = _integer(entry["trajectory_id"], f"{where}: field 'trajectory_id'", 0, _MAX_ID)
    where = f"{src}: primitives[{i}] (trajectory_id {tid})"
    b = len(headings)
    start = _integer(entry["start_angle_index"], f"{where}: field 'start_angle_index'", 0, b - 1)
    end = _integer(entry["end_angle_index"], f"{where}: field 'end_angle_index'", 0, b - 1)
    if not isinstance(entry["left_turn"], bool):
        raise PrimitiveError(
            f"{where}: field 'left_turn' must be true or false, got {short_repr(entry['left_turn'])}"
        )
    for key in ("trajectory_radius", "arc_length", "straight_length"):
        _number(entry[key], f"{where}: field {key!r}", low=0.0, high=MAX_COORDINATE)
    length = _number(
        entry["trajectory_length"], f"{where}: field 'trajectory_length'", low=0.0, high=MAX_COST
    )
    poses = entry["poses"]
    if not isinstance(poses, list):
        raise PrimitiveError(f"{where}: field 'poses' must be a list of [x, y, yaw], got {short_repr(poses)}")
    if not poses:
        raise PrimitiveError(f"{where}: field 'poses' is empty")
    if len(poses) > MAX_SAMPLES_PER_PRIMITIVE:
        raise PrimitiveError(
            f"{where}: {len(poses)} poses, more than the limit of {MAX_SAMPLES_PER_PRIMITIVE} "
            "(MAX_SAMPLES_PER_PRIMITIVE)"
        )
    arr = np.empty((len(poses), 3))
    for k, pose in enumerate(poses):
        if not isinstance(pose, list) or len(pose) != 3:
            raise PrimitiveError(f"{where}: poses[{k}] must be [x, y, yaw], got {short_repr(pose)}")
        for j, (label, limit) in enumerate((("x", MAX_COORDINATE), ("y", MAX_COORDINATE), ("yaw", MAX_TURN))):
            arr[k, j] = _number(pose[j], f"{where}: poses[{k}] {label}", low=-limit, high=limit)
    x, y, yaw = arr[-1]
    if off_grid(x, y, res) > POSITION_TOLERANCE:
        raise PrimitiveError(
            f"{where}: the last pose ({x:g}, {y:g}) is not on a cell of the {res:g} grid "
            f"(grid_resolution): it is {off_grid(x, y, res):.3g} cells off"
        )
    if heading_gap(yaw, headings[end]) > HEADING_TOLERANCE:
        raise PrimitiveError(
            f"{where}: the last pose's yaw {yaw:.6g} is not heading_angles[{end}] = {headings[end]:.6g} "
            "(end_angle_index)"
        )
    # On the lattice exactly: the file rounds its poses to 5 decimals.
    arr[-1] = round(x / res) * res, round(y / res) * res, headings[end]
    local = drop_leading_origin(to_local(arr, headings[start]))
    if len(local) == 0:
        raise PrimitiveError(f"{where}: field 'poses' never leaves the start pose")
    cost = rotation_cost if length < _IN_PLACE_LENGTH else length
    return sampled_primitive(f"h{start}_t{tid}", local, cost, where, spacing=spacing), start


def _number(
    value: object, what: str, *, low: float, high: float | None, exclusive_low: bool = False
) -> float:
    if not isinstance(value, numbers.Real) or isinstance(value, bool):
        raise PrimitiveError(f"{what} must be a number, got {short_repr(value)}")
    number = float(value)
    if not math.isfinite(number):
        raise PrimitiveError(f"{what} must be finite, got {short_repr(value)}")
    if number < low or (exclusive_low and number == low) or (high is not None and number > high):
        bound = f"greater than {low:g}" if exclusive_low else f"at least {low:g}"
        upto = f" and at most {high:g}" if high is not None else ""
        raise PrimitiveError(f"{what} must be {bound}{upto}, got {number:g}")
    return number


def _integer(value: object, what: str, low: int, high: int) -> int:
    # JSON writers may print an index as 3.0; nav2 reads it as 3. A boolean is no number.
    number = int(value) if isinstance(value, float) and value.is_integer() else value
    if not isinstance(number, int) or isinstance(number, bool):
        raise PrimitiveError(f"{what} must be an integer, got {short_repr(value)}")
    if not low <= number <= high:
        raise PrimitiveError(f"{what} must be from {low} to {high}, got {short_repr(value)}")
    return number


# --- writing ------------------------------------------------------------------------------------


def save_nav2_lattice(
    pset: PrimitiveSet,
    path: str | os.PathLike,
    *,
    motion_model: str | None = None,
    turning_radius: float | None = None,
) -> None:
    """Write a lattice set as a nav2 Smac State Lattice file, atomically.

    Poses are written relative to the start cell with absolute yaws in [0, 2 pi), to 12
    decimals (the generator's files have 5), every sample
    of each primitive (so a file read and written again holds the samples filled in between the
    original poses, on the same motion). ``trajectory_length`` is the primitive's cost (nav2's
    cost of a move) and 0 for a turn in place (which nav2 costs by its ``rotation_penalty``);
    ``arc_length``, ``straight_length``, ``trajectory_radius`` and ``left_turn`` describe the
    samples. ``trajectory_id`` numbers the primitives in order, unless every name is
    ``h<bin>_t<id>`` with distinct ids (a set read from a nav2 file), which keep their ids.

    Parameters
    ----------
    pset : PrimitiveSet
        A heading-dependent set with a resolution whose primitives all end on a cell at one of
        its headings.
    path : str or os.PathLike
    motion_model : str, optional
        Defaults to ``"diff"`` if the set turns in place, else ``"ackermann"``.
    turning_radius : float, optional
        The ``turning_radius`` of the metadata (nav2's analytic expansion uses it); defaults to
        the tightest ``trajectory_radius`` of the set's turning moves, or one cell if none turns
        while moving.

    Raises
    ------
    PrimitiveError
        If the set is not a lattice set, a primitive ends off the lattice, or a move costs less
        than nav2's in-place threshold (1e-4).
    """
    pset = require_lattice(pset, "nav2")
    angles = yaw_0_2pi(pset.bin_headings)
    ids = _trajectory_ids(pset)
    entries, radii, turns_in_place = [], [], False
    for row, p in enumerate(pset):
        entry, in_place = _entry(pset, row, p, ids[row])
        turns_in_place |= in_place
        if entry["trajectory_radius"] > 0.0:
            radii.append(entry["trajectory_radius"])
        entries.append(entry)
    if turning_radius is None:
        turning_radius = min(radii) if radii else float(pset.resolution)
    radius = _number(turning_radius, "turning_radius", low=0.0, high=MAX_COORDINATE)
    if motion_model is None:
        motion_model = "diff" if turns_in_place else "ackermann"
    doc = {
        "version": 1.0,
        "date_generated": datetime.date.today().isoformat(),
        "lattice_metadata": {
            "motion_model": str(motion_model),
            "turning_radius": radius,
            "grid_resolution": float(pset.resolution),
            "num_of_headings": pset.n_bins,
            "heading_angles": angles.tolist(),
            "number_of_trajectories": len(pset),
        },
        "primitives": entries,
    }
    atomic_write_text(path, json.dumps(doc, indent="\t", allow_nan=False) + "\n")


def _entry(pset: PrimitiveSet, row: int, p: MotionPrimitive, trajectory_id: int) -> tuple[dict, bool]:
    """Primitive ``p`` (row ``row`` of ``pset``) as an entry of the file's ``primitives``, and
    whether it turns in place."""
    b = int(pset.start_bins[row])
    h = float(pset.bin_headings[b])
    _, _, end = lattice_end(pset, row, pset.bin_headings, "nav2")
    arc, straight, turned = turning_parts(p)
    in_place = p.length < _IN_PLACE_LENGTH
    if not in_place and p.cost < _IN_PLACE_LENGTH:
        raise PrimitiveError(
            f"primitive {p.name!r} costs {p.cost:g}, under nav2's {_IN_PLACE_LENGTH:g}, which would "
            "take it for a turn in place (trajectory_length is the cost)"
        )
    radius = arc / turned if arc > 0.0 and turned > 1e-9 else 0.0
    poses = tidy(to_absolute(p.samples, h))
    poses[:, 2] = yaw_0_2pi(poses[:, 2])
    entry = {
        "trajectory_id": trajectory_id,
        "start_angle_index": b,
        "end_angle_index": end,
        "left_turn": bool(p.end[2] >= -1e-12),  # nav2's generator: straights are left turns
        "trajectory_radius": radius,
        "trajectory_length": 0.0 if in_place else p.cost,
        "arc_length": arc,
        "straight_length": straight,
        "poses": poses.tolist(),
    }
    return entry, in_place


def _trajectory_ids(pset: PrimitiveSet) -> list[int]:
    """The names' ids when every name is ``h<its bin>_t<id>`` and the ids are distinct, else 0..P-1."""
    ids = []
    for name, b in zip(pset.names, pset.start_bins.tolist(), strict=True):
        m = _NAME.fullmatch(name)
        if m is None or int(m.group(1)) != b:
            return list(range(len(pset)))
        ids.append(int(m.group(2)))
    return ids if len(set(ids)) == len(ids) else list(range(len(pset)))
