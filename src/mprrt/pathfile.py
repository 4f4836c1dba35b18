"""Path files: the ``mprrt-path/1`` JSON format that other tools read.

Layout (see the README for every field)::

    {"format": "mprrt-path/1", "map": ..., "robot_radius": 0.5, "start": [x, y, yaw],
     "start_heading": "given" or "free", "goal": {"position": [x, y], "tolerance": 0.5, "yaw": null, "yaw_tolerance": null},
     "status": "found", "termination": "goal", "reached_goal": true, "cost": c, "length": l,
     "primitive_set": {"name": ..., "spacing": 0.05,
                       "primitives": [{"name", "kind", ..., "end", "cost", "samples"}]},
     "segments": [{"primitive": i, "start": [...], "end": [...]}], "poses": [[x, y, yaw], ...],
     "stats": {"planner": "rrt", "seed": 0, "iterations": n, "nodes": n, "time_s": t, ...}}
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path as FilePath

import numpy as np

from ._atomic import atomic_write_text
from ._jsonfile import parse_json
from ._yamlfile import input_path, read_text
from .errors import InvalidInputError
from .planning import Path, PlanResult
from .primitives import PrimitiveSet
from .primitives.files import primitive_set_from_dict
from .primitives.primitive import DEFAULT_SPACING

__all__ = ["FORMAT", "path_document", "path_from_document", "read_path_file", "write_path_file"]

FORMAT = "mprrt-path/1"


def primitive_set_document(pset: PrimitiveSet) -> dict:
    """The ``primitive_set`` entry: the sample spacing, and every primitive's description, end
    pose and samples.

    ``spacing`` bounds the distance between consecutive samples (and so between the path's
    poses): the default 0.05, or the set's longest step when it is sampled more coarsely. A
    validator checks the samples against it, and rebuilding the set from its descriptions with
    it gives the same samples.
    """
    entries = []
    for i, p in enumerate(pset):
        d = p.describe()
        if pset.heading_dependent:
            d["start_bin"] = int(pset.start_bins[i])
        d["end"] = p.end.tolist()
        d["samples"] = p.samples.tolist()
        entries.append(d)
    doc: dict = {"name": pset.name, "spacing": max(DEFAULT_SPACING, float(pset.max_step))}
    if pset.heading_dependent:
        # The bins' start headings; each primitive's start_bin indexes them.
        doc["headings"] = pset.bin_headings.tolist()
    if pset.resolution is not None:
        doc["resolution"] = pset.resolution
    doc["primitives"] = entries
    return doc


#: The options of :func:`mprrt.load_map` a path file may record, so that the same map file read
#: again (by ``mprrt validate`` or ``mprrt animate``) gives the same world.
MAP_OPTIONS = ("half_width", "resolution", "unknown")


def path_document(
    result: PlanResult, *, map_label: str | None = None, map_options: dict | None = None
) -> dict:
    """Build the path-file dict for ``result``, with the robot, start and goal of the problem
    the result carries.

    Parameters
    ----------
    result : PlanResult
    map_label : str, optional
        The map's name or the path the user gave; by default the world's name.
    map_options : dict, optional
        The :func:`mprrt.load_map` options the map was read with (``half_width``,
        ``resolution``, ``unknown``), recorded as ``map_options`` so that reading ``map`` again
        with them gives the same world; None values are left out.

    Returns
    -------
    dict
        JSON-ready; a result without a path has no segments and ``reached_goal`` false.
        ``termination`` says why the run ended (``goal``, ``time``, ``iterations``,
        ``exhausted`` or ``converged``). An anytime planner's result also has ``cost_trace``:
        lists ``time_s``, ``iteration`` and ``cost``, one entry per improvement of the best path.
        ``start`` is where the path starts; ``start_heading`` is ``"free"`` when the problem
        gave the start without a heading (the planner chose the heading in ``start``; without
        a path it is the placeholder 0.0) and ``"given"`` otherwise. Files written before the
        field existed have no ``start_heading``, which means ``"given"``.
    """
    if not isinstance(result, PlanResult):
        raise InvalidInputError(f"path_document takes a PlanResult, got {type(result).__name__}")
    path, robot = result.path, result.robot
    # With a free start heading the path's start has the heading the planner chose.
    start = result.start if path is None else path.start
    pset = path.primitive_set if path is not None else None
    return {
        "format": FORMAT,
        "map": result.world.name if map_label is None else str(map_label),
        **_map_options(map_options),
        "robot_radius": float(robot.reach),
        "robot": robot.to_dict(),
        "cost_model": result.problem.cost_model,
        "start": np.asarray(start, dtype=float).tolist(),
        "start_heading": "free" if result.problem.start_heading_free else "given",
        "goal": result.goal.to_dict(),
        "status": result.status.value,
        "termination": None if result.termination is None else result.termination.value,
        "reached_goal": path is not None,
        "cost": path.cost if path is not None else None,
        "length": path.length if path is not None else None,
        "primitive_set": primitive_set_document(pset) if pset is not None else None,
        "segments": path.segments() if path is not None else [],
        "poses": path.poses().tolist() if path is not None else [np.asarray(start, float).tolist()],
        "stats": result.stats.to_dict(),
        **({"cost_trace": result.trace.to_dict()} if result.trace is not None else {}),
    }


def write_path_file(doc: dict, out: str | os.PathLike) -> FilePath:
    """Write a path document as JSON, atomically (the file appears whole or not at all)."""
    target = FilePath(out)
    atomic_write_text(target, json.dumps(doc, indent=1, allow_nan=False) + "\n")
    return target


def read_path_file(path: str | os.PathLike) -> dict:
    """Read a path file and check its format tag.

    The file must be UTF-8 JSON in the strict sense: no ``NaN`` or ``Infinity``, every number
    representable as a float, no key twice in an object, lists and objects nested at most
    :data:`mprrt._yamlfile.MAX_DEPTH` deep (a valid file nests 6).

    Raises
    ------
    InvalidInputError
        If ``path`` is not a path, or the file is missing, not UTF-8, not such JSON, or not
        ``mprrt-path/1``; the message names the file.
    """
    p = input_path(path, "path file", InvalidInputError)
    text = read_text(p, "path file", InvalidInputError)
    doc = parse_json(text, str(p), InvalidInputError)
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        got = doc.get("format") if isinstance(doc, dict) else type(doc).__name__
        raise InvalidInputError(f"{p}: field 'format' must be {FORMAT!r}, got {got!r}")
    return doc


def path_from_document(doc: dict, source: str = "path file") -> Path | None:
    """Rebuild a :class:`Path` from a path document (``None`` if it holds no path).

    Analytic primitives are rebuilt from their descriptions; sampled ones from their samples.
    A document that reached the goal with no segments (the start was in the goal) gives a
    path of no primitives.
    """
    if not doc.get("segments"):
        if doc.get("reached_goal") is not True or not isinstance(doc.get("primitive_set"), dict):
            return None
    pset = primitive_set_from_dict(doc.get("primitive_set"), f"{source}: primitive_set")
    try:
        indices = [int(s["primitive"]) for s in doc.get("segments") or []]
        start = np.array(doc["start"], dtype=float)
    except (KeyError, TypeError, ValueError, OverflowError) as exc:  # OverflowError: int(inf)
        raise InvalidInputError(f"{source}: malformed field 'segments' or 'start' ({exc})") from None
    if start.shape != (3,) or not np.all(np.isfinite(start)):
        raise InvalidInputError(f"{source}: field 'start' must be [x, y, yaw]")
    bad = [i for i in indices if not 0 <= i < len(pset)]
    if bad:
        raise InvalidInputError(f"{source}: segments use primitive indices {bad} outside 0..{len(pset) - 1}")
    return Path.from_indices(start, pset, indices, **recorded_cost_model(doc, source))


def recorded_cost_model(doc: dict, source: object) -> dict[str, float]:
    """The ``cost_model`` a path file recorded (``reverse_penalty``, ``gear_change_penalty``;
    1.0 and 0.0 when absent, as in files written before the field existed), checked."""
    model = doc.get("cost_model", {})
    known = {"reverse_penalty": 1.0, "gear_change_penalty": 0.0}
    if not isinstance(model, dict) or not set(model) <= set(known):
        raise InvalidInputError(
            f"{source}: field 'cost_model' must be a mapping of reverse_penalty and gear_change_penalty"
        )
    out = {}
    for name, default in known.items():
        value = model.get(name, default)
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
            or value < 0
        ):
            raise InvalidInputError(
                f"{source}: field 'cost_model.{name}' must be a number >= 0, got {value!r}"
            )
        out[name] = float(value)
    if out["reverse_penalty"] <= 0:
        raise InvalidInputError(f"{source}: field 'cost_model.reverse_penalty' must be greater than 0")
    return out


def _map_options(options: dict | None) -> dict:
    given = {k: v for k, v in (options or {}).items() if v is not None}
    unknown = sorted(set(given) - set(MAP_OPTIONS))
    if unknown:
        raise InvalidInputError(f"map_options: unknown option(s) {unknown}; known: {', '.join(MAP_OPTIONS)}")
    return {"map_options": given} if given else {}


def recorded_map_options(doc: dict, source: object) -> dict:
    """The ``map_options`` a path file recorded (see :func:`path_document`), checked: a mapping
    of known option names; the values are checked by :func:`mprrt.load_map` when used.

    Raises
    ------
    InvalidInputError
        Naming ``source`` and the field, for a value that is not such a mapping.
    """
    options = doc.get("map_options", {})
    if not isinstance(options, dict) or not set(options) <= set(MAP_OPTIONS):
        raise InvalidInputError(
            f"{source}: field 'map_options' must be a mapping of {', '.join(MAP_OPTIONS)}, got "
            f"{str(options)[:80]}"
        )
    return dict(options)
