"""Reading and writing primitive sets: YAML files, and by extension nav2 and SBPL lattice files.

:func:`load_primitive_set` and :func:`save_primitive_set` choose the format by the file's
extension: ``.json`` is a nav2 lattice file (:mod:`mprrt.primitives.nav2`), ``.mprim`` an SBPL
one (:mod:`mprrt.primitives.sbpl`), anything else the project's YAML.

The format (see the README)::

    name: my_car                # optional, defaults to the file's stem
    spacing: 0.05               # optional: largest distance between samples
    primitives:
      - {name: straight, kind: arc, curvature: 0.0, length: 0.8}
      - {name: left, kind: arc, radius: 1.0, angle_deg: 45}      # or curvature + length
      - {name: back, kind: arc, curvature: 0.0, length: 0.5, direction: -1, cost: 1.0}
      - {name: spin, kind: turn_then_straight, turn_deg: 90, length: 1.0}  # or turn (radians)
      - {name: wiggle, kind: sampled, samples: [[0.5, 0.1, 0.2], [1.0, 0.0, 0.0]]}

A heading-dependent (lattice) set adds ``headings`` (the start heading of each bin, radians)
and optionally ``resolution`` (the lattice's cell size) at the top, and a ``start_bin`` (an
index into ``headings``) to every primitive, each given in the robot's frame::

    headings: [0.0, 1.5707963267948966]
    resolution: 0.05
    primitives:
      - {name: east, kind: arc, curvature: 0.0, length: 0.1, start_bin: 0}
      - {name: north, kind: arc, curvature: 0.0, length: 0.1, start_bin: 1}

``cost`` is optional everywhere (defaults: the length for arcs and sampled motions,
``length + |turn| / pi`` for turn-then-straight). Numbers must be numbers: ``true`` is not 1,
and ``direction`` is the integer 1 or -1. The limits of :mod:`mprrt.primitives.primitive`
apply (samples per primitive, curvature, turn), checked before anything is allocated.
"""

from __future__ import annotations

import math
import numbers
import os

import yaml

from .._atomic import atomic_write_text
from .._checks import finite_float, no_bools
from .._yamlfile import input_path, read_yaml, short_repr
from ..errors import PrimitiveError
from .nav2 import load_nav2_lattice, save_nav2_lattice
from .primitive import DEFAULT_SPACING, MAX_SPACING, MotionPrimitive
from .primitive_set import MAX_BINS, PrimitiveSet
from .sbpl import load_sbpl_mprim, save_sbpl_mprim

__all__ = [
    "load_primitive_set",
    "primitive_from_dict",
    "primitive_set_from_dict",
    "save_primitive_set",
]

_KNOWN = {
    "arc": {
        "name",
        "kind",
        "curvature",
        "length",
        "radius",
        "angle_deg",
        "direction",
        "cost",
        "end",
        "samples",
        "start_bin",
    },
    "turn_then_straight": {
        "name",
        "kind",
        "turn",
        "turn_deg",
        "length",
        "direction",
        "cost",
        "end",
        "samples",
        "start_bin",
    },
    "sampled": {
        "name",
        "kind",
        "samples",
        "direction",
        "cost",
        "end",
        "length",
        "curvature",
        "turn",
        "start_bin",
    },
}


def _number(value: object, what: str) -> float:
    """A finite number from a file; ``true`` is refused, though Python would take it for 1."""
    if not isinstance(value, numbers.Real) or isinstance(value, bool):
        raise PrimitiveError(f"{what} must be a number, got {short_repr(value)}")
    return finite_float(value, what, error=PrimitiveError)


def primitive_from_dict(entry: object, where: str, *, spacing: float = DEFAULT_SPACING) -> MotionPrimitive:
    """Build one primitive from its file description; ``where`` prefixes every error message."""
    if not isinstance(entry, dict):
        raise PrimitiveError(f"{where}: expected a mapping with name and kind, got {short_repr(entry)}")
    kind = entry.get("kind")
    if not isinstance(kind, str) or kind not in _KNOWN:
        raise PrimitiveError(f"{where}: field 'kind' must be one of {sorted(_KNOWN)}, got {short_repr(kind)}")
    unknown = sorted(k if isinstance(k, str) else repr(k) for k in set(entry) - _KNOWN[kind])
    if unknown:
        raise PrimitiveError(f"{where}: unknown field(s) {unknown} for kind {kind!r}")
    name = str(entry.get("name", where))

    def number(field: str) -> float:
        if field not in entry:
            raise PrimitiveError(f"{where}: missing field {field!r}")
        return _number(entry[field], f"{where}: field {field!r}")

    direction = entry.get("direction", 1)
    if isinstance(direction, bool) or direction not in (1, -1) or not isinstance(direction, int):
        raise PrimitiveError(
            f"{where}: field 'direction' must be the integer 1 or -1, got {short_repr(direction)}"
        )
    cost = number("cost") if "cost" in entry else None
    try:
        if kind == "arc":
            if "radius" in entry or "angle_deg" in entry:
                radius, angle = number("radius"), number("angle_deg")
                if radius <= 0:
                    raise PrimitiveError(f"{where}: field 'radius' must be greater than 0, got {radius}")
                curvature = math.copysign(1.0 / radius, angle)
                length = radius * math.radians(abs(angle))
            else:
                curvature, length = number("curvature"), number("length")
            return MotionPrimitive.arc(
                name, curvature, length, direction=int(direction), cost=cost, spacing=spacing
            )
        if kind == "turn_then_straight":
            turn = math.radians(number("turn_deg")) if "turn_deg" in entry else number("turn")
            return MotionPrimitive.turn_then_straight(
                name, turn, number("length"), direction=int(direction), cost=cost, spacing=spacing
            )
        if "samples" not in entry:
            raise PrimitiveError(f"{where}: missing field 'samples'")
        no_bools(entry["samples"], f"{where}: field 'samples'", error=PrimitiveError)
        return MotionPrimitive.sampled(
            name, entry["samples"], cost=cost, direction=int(direction), spacing=spacing
        )
    except PrimitiveError as exc:
        msg = str(exc)
        raise PrimitiveError(msg if msg.startswith(where) else f"{where}: {msg}") from None


def primitive_set_from_dict(doc: object, source: str, default_name: str = "custom") -> PrimitiveSet:
    """Build a set from a parsed primitive file (or a path file's ``primitive_set``)."""
    if not isinstance(doc, dict):
        raise PrimitiveError(f"{source}: expected a mapping with a 'primitives' list")
    entries = doc.get("primitives")
    if not isinstance(entries, list):
        raise PrimitiveError(f"{source}: field 'primitives' must be a list of primitives")
    if not entries:
        raise PrimitiveError(f"{source}: field 'primitives' is empty: give at least one primitive")
    spacing = _number(doc.get("spacing", DEFAULT_SPACING), f"{source}: field 'spacing'")
    if not 0 < spacing <= MAX_SPACING:
        raise PrimitiveError(
            f"{source}: field 'spacing' must be greater than 0 and at most {MAX_SPACING:g} (the samples are "
            f"the poses a controller follows), got {spacing:g}"
        )
    prims = [
        primitive_from_dict(e, f"{source}: primitives[{i}]", spacing=spacing) for i, e in enumerate(entries)
    ]
    headings, bins = _lattice_fields(doc, entries, source)
    resolution = None
    if doc.get("resolution") is not None:
        resolution = _number(doc["resolution"], f"{source}: field 'resolution'")
    try:
        return PrimitiveSet(
            prims,
            name=str(doc.get("name", default_name)),
            headings=headings,
            start_bins=bins,
            resolution=resolution,
        )
    except PrimitiveError as exc:
        raise PrimitiveError(f"{source}: {exc}") from None


def _lattice_fields(doc: dict, entries: list, source: str) -> tuple[list[float] | None, list[int] | None]:
    """The set's ``headings`` and each entry's ``start_bin``, checked; ``(None, None)`` for a
    fixed set (no ``headings``, and then no ``start_bin`` anywhere)."""
    headings = doc.get("headings")
    if headings is None:
        for i, e in enumerate(entries):
            if "start_bin" in e:
                raise PrimitiveError(
                    f"{source}: primitives[{i}]: field 'start_bin' needs the set's 'headings' list"
                )
        return None, None
    if not isinstance(headings, list) or not 1 <= len(headings) <= MAX_BINS:
        raise PrimitiveError(
            f"{source}: field 'headings' must be a list of 1 to {MAX_BINS} angles (radians), got "
            f"{short_repr(headings)}"
        )
    yaws = [_number(h, f"{source}: headings[{i}]") for i, h in enumerate(headings)]
    bins = []
    for i, e in enumerate(entries):
        where = f"{source}: primitives[{i}]"
        if "start_bin" not in e:
            raise PrimitiveError(f"{where}: missing field 'start_bin' (the set has headings)")
        b = e["start_bin"]
        if not isinstance(b, int) or isinstance(b, bool) or not 0 <= b < len(yaws):
            raise PrimitiveError(
                f"{where}: field 'start_bin' must be an index into headings, 0 to {len(yaws) - 1}, got "
                f"{short_repr(b)}"
            )
        bins.append(b)
    return yaws, bins


def load_primitive_set(path: str | os.PathLike) -> PrimitiveSet:
    """Load a primitive set from a file: nav2 lattice JSON (``.json``), SBPL (``.mprim``) or YAML.

    Raises
    ------
    PrimitiveError
        If ``path`` is not a path, or the file is missing or malformed (not UTF-8, not YAML, a
        limit of :mod:`mprrt._yamlfile` or :mod:`mprrt.primitives.primitive` exceeded, a
        field wrong); the message names the file and the field.
    """
    p = input_path(path, "primitive file", PrimitiveError)
    suffix = p.suffix.lower()
    if suffix == ".json":
        return load_nav2_lattice(p)
    if suffix == ".mprim":
        return load_sbpl_mprim(p)
    doc = read_yaml(p, "primitive file", PrimitiveError)
    return primitive_set_from_dict(doc, str(p), default_name=p.stem)


def save_primitive_set(pset: PrimitiveSet, path: str | os.PathLike) -> None:
    """Write ``pset`` atomically, in the format of the extension (``.json`` nav2, ``.mprim``
    SBPL, else YAML); :func:`load_primitive_set` reads it back.

    The YAML of a heading-dependent set has its ``headings``, ``resolution`` and each
    primitive's ``start_bin``; that of a fixed set has none of them.
    """
    suffix = os.path.splitext(os.fspath(path))[1] if isinstance(path, (str, os.PathLike)) else ""
    if isinstance(suffix, str) and suffix.lower() == ".json":
        return save_nav2_lattice(pset, path)
    if isinstance(suffix, str) and suffix.lower() == ".mprim":
        return save_sbpl_mprim(pset, path)
    entries = []
    for row, p in enumerate(pset):
        d = p.describe()
        if p.kind == "sampled":
            d["samples"] = p.samples.tolist()
        if pset.heading_dependent:
            d["start_bin"] = int(pset.start_bins[row])
        entries.append(d)
    doc: dict = {"name": pset.name}
    if pset.max_step > DEFAULT_SPACING + 1e-12:
        doc["spacing"] = pset.max_step  # only sets sampled more coarsely than the default
    if pset.heading_dependent:
        doc["headings"] = pset.bin_headings.tolist()
    if pset.resolution is not None:
        doc["resolution"] = float(pset.resolution)
    doc["primitives"] = entries
    atomic_write_text(path, yaml.safe_dump(doc, sort_keys=False))
