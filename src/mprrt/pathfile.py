"""Path files: the ``mprrt-path/1`` JSON format that other tools read.

Layout (see the README for every field)::

    {"format": "mprrt-path/1", "map": ..., "robot_radius": 0.5, "start": [x, y, yaw],
     "goal": {"position": [x, y], "tolerance": 0.5, "yaw": null, "yaw_tolerance": null},
     "status": "found", "reached_goal": true, "cost": c, "length": l,
     "primitive_set": {"name": ..., "primitives": [{"name", "kind", ..., "end", "cost", "samples"}]},
     "segments": [{"primitive": i, "start": [...], "end": [...]}], "poses": [[x, y, yaw], ...],
     "stats": {"planner": "rrt", "seed": 0, "iterations": n, "nodes": n, "time_s": t, ...}}
"""

from __future__ import annotations

import json
import os
from pathlib import Path as FilePath

import numpy as np

from ._atomic import atomic_write_text
from .errors import InvalidInputError
from .planning import Path, PlanResult
from .primitives import PrimitiveSet
from .primitives.files import primitive_set_from_dict

__all__ = ["FORMAT", "path_document", "path_from_document", "read_path_file", "write_path_file"]

FORMAT = "mprrt-path/1"


def primitive_set_document(pset: PrimitiveSet) -> dict:
    """The ``primitive_set`` entry: every primitive's description, end pose and samples."""
    entries = []
    for p in pset:
        d = p.describe()
        d["end"] = p.end.tolist()
        d["samples"] = p.samples.tolist()
        entries.append(d)
    return {"name": pset.name, "primitives": entries}


def path_document(result: PlanResult, *, map_label: str, robot_radius: float, start: np.ndarray) -> dict:
    """Build the path-file dict for ``result``.

    Parameters
    ----------
    result : PlanResult
    map_label : str
        The map's name or the path the user gave.
    robot_radius : float
    start : numpy.ndarray, shape (3,)

    Returns
    -------
    dict
        JSON-ready; a result without a path has no segments and ``reached_goal`` false. An
        anytime planner's result also has ``cost_trace``: lists ``time_s``, ``iteration`` and
        ``cost``, one entry per improvement of the best path.
    """
    path = result.path
    pset = path.primitive_set if path is not None else None
    return {
        "format": FORMAT,
        "map": map_label,
        "robot_radius": float(robot_radius),
        "start": np.asarray(start, dtype=float).tolist(),
        "goal": result.goal.to_dict(),
        "status": result.status.value,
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

    Raises
    ------
    InvalidInputError
        If the file is missing, not JSON, or not ``mprrt-path/1``.
    """
    p = FilePath(path)
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InvalidInputError(f"{p}: cannot read path file ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise InvalidInputError(f"{p}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        got = doc.get("format") if isinstance(doc, dict) else type(doc).__name__
        raise InvalidInputError(f"{p}: field 'format' must be {FORMAT!r}, got {got!r}")
    return doc


def path_from_document(doc: dict, source: str = "path file") -> Path | None:
    """Rebuild a :class:`Path` from a path document (``None`` if it holds no path).

    Analytic primitives are rebuilt from their descriptions; sampled ones from their samples.
    """
    if not doc.get("segments"):
        return None
    pset = primitive_set_from_dict(doc.get("primitive_set"), f"{source}: primitive_set")
    try:
        indices = [int(s["primitive"]) for s in doc["segments"]]
        start = np.array(doc["start"], dtype=float)
    except (KeyError, TypeError, ValueError) as exc:
        raise InvalidInputError(f"{source}: malformed field 'segments' or 'start' ({exc})") from None
    if start.shape != (3,) or not np.all(np.isfinite(start)):
        raise InvalidInputError(f"{source}: field 'start' must be [x, y, yaw]")
    bad = [i for i in indices if not 0 <= i < len(pset)]
    if bad:
        raise InvalidInputError(f"{source}: segments use primitive indices {bad} outside 0..{len(pset) - 1}")
    return Path.from_indices(start, pset, indices)
