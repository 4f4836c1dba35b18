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
import os
from pathlib import Path as FilePath

import numpy as np

from ._atomic import atomic_write_text
from ._jsonfile import parse_json
from ._yamlfile import input_path, read_text
from .errors import InvalidInputError
from .planning import Path, PlanResult
from .planning.cost import CostModel
from .planning.problem import Goal, Problem, size_on_map
from .planning.result import CostTrace, PlanStats, Status, Termination
from .primitives import PrimitiveSet
from .primitives.files import primitive_set_from_dict
from .primitives.primitive import DEFAULT_SPACING
from .robot import Robot
from .world import World

__all__ = [
    "FORMAT",
    "load_plan",
    "path_document",
    "path_file_world",
    "path_from_document",
    "plan_from_document",
    "read_path_file",
    "save_plan",
    "write_path_file",
]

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
        "cost_model": result.problem.cost_model.document(),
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
    return Path.from_indices(
        start, pset, indices, cost_model=CostModel.from_document(doc.get("cost_model"), source)
    )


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


def save_plan(
    result: PlanResult,
    out: str | os.PathLike,
    *,
    map_label: str | None = None,
    map_options: dict | None = None,
) -> FilePath:
    """Write ``result`` as an ``mprrt-path/1`` file (:func:`path_document`), atomically.

    Parameters
    ----------
    result : PlanResult
    out : str or os.PathLike
        The ``.json`` file; it appears whole or not at all.
    map_label, map_options
        As :func:`path_document`: the map's name or file as the reader should find it again,
        and the :func:`mprrt.load_map` options it was read with.

    Returns
    -------
    pathlib.Path
        ``out``.

    Examples
    --------
    >>> import mprrt, tempfile, pathlib
    >>> world = mprrt.load_map("maze_small")
    >>> result = mprrt.plan(mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     written = mprrt.save_plan(result, pathlib.Path(tmp) / "path.json")
    ...     again = mprrt.load_plan(written)
    >>> again.path.cost == result.path.cost, again.robot == result.robot, again.tree is None
    (True, True, True)
    """
    return write_path_file(path_document(result, map_label=map_label, map_options=map_options), out)


def load_plan(
    path_file: str | os.PathLike,
    map_spec: str | os.PathLike | World | None = None,
    *,
    half_width: float | None = None,
    resolution: float | None = None,
    unknown: str | None = None,
) -> PlanResult:
    """Read a path file back into the :class:`PlanResult` it was written from.

    The result has the file's path, and the problem it solves rebuilt from the file: the
    world (:func:`path_file_world`), the robot, start, goal, primitive set and cost model;
    the status, statistics and cost trace the file recorded; no tree. Check it with
    :func:`mprrt.validate`, draw it with :func:`mprrt.viz.animate_path` or
    :func:`mprrt.viz.plot_plan`.

    Parameters
    ----------
    path_file : str or os.PathLike
        An ``mprrt-path/1`` file that holds a path (``reached_goal`` true).
    map_spec : str, os.PathLike or World, optional
        The map the path was planned on; by default the file's ``map``, read with the
        ``map_options`` the file recorded.
    half_width, resolution, unknown : optional
        :func:`mprrt.load_map` options, over those the file recorded (which apply only when
        ``map_spec`` is the file's own ``map``).

    Returns
    -------
    PlanResult

    Raises
    ------
    InvalidInputError
        For a file that cannot be read, holds no path, or has a malformed field (the message
        names the file and the field), or a robot or goal too large for the map.

    Examples
    --------
    >>> import mprrt, tempfile, pathlib
    >>> world = mprrt.load_map("maze_small")
    >>> result = mprrt.plan(mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     written = mprrt.save_plan(result, pathlib.Path(tmp) / "path.json")
    ...     again = mprrt.load_plan(written, world)  # on a world at hand; by default the file's map
    >>> again.world is world, again.status, mprrt.validate(again).ok
    (True, <Status.FOUND: 'found'>, True)
    """
    doc = read_path_file(path_file)
    options = {"half_width": half_width, "resolution": resolution, "unknown": unknown}
    if isinstance(map_spec, World):
        if any(v is not None for v in options.values()):
            raise InvalidInputError("load_plan: map options are for a map file, not for a World")
        world = map_spec
    else:
        world = path_file_world(doc, path_file, map_spec, **options)
    return plan_from_document(doc, world, str(path_file))


def path_file_world(
    doc: dict, source: object, map_spec: str | os.PathLike | None = None, **map_options
) -> World:
    """The world a path document was planned on: ``map_spec``, else the document's ``map``.

    The document's own map is read with the ``map_options`` it recorded, those given here
    winning; another map only with those given here (``None`` values are not given).

    Raises
    ------
    InvalidInputError
        Naming ``source``, for a document without a ``map`` and no ``map_spec``, or recorded
        map options that are not a mapping of known names.
    """
    from .world import load_map

    spec = map_spec or doc.get("map")
    if not spec:
        raise InvalidInputError(f"{source}: no 'map' field: give --map")
    same = str(spec) == str(doc.get("map"))
    recorded = recorded_map_options(doc, source) if same else {}
    return load_map(spec, **{**recorded, **{k: v for k, v in map_options.items() if v is not None}})


def plan_from_document(
    doc: dict,
    world: World,
    source: str = "path file",
    *,
    hint: str = "only a file that found a path reads back into a plan",
) -> PlanResult:
    """The :class:`PlanResult` a path document (:func:`read_path_file`) records, on ``world``.

    Raises
    ------
    InvalidInputError
        Naming ``source``: for a document without a path (the message ends in ``hint``), a
        malformed or missing goal or robot, or a robot or goal tolerance too large for
        ``world``.
    """
    path = path_from_document(doc, source)
    if path is None:
        raise InvalidInputError(f"{source}: holds no path (reached_goal is false): {hint}")
    goal = _recorded_goal(doc, source)
    robot = _recorded_robot(doc, source, world)
    size_on_map(goal.tolerance, f"{source}: field 'goal.tolerance'", world)
    # A free start heading was the planner's to choose: the problem had the position only.
    start = path.start[:2] if doc.get("start_heading") == "free" else path.start
    model = path.cost_model
    problem = Problem(world, path.primitive_set, start, goal, robot,
                      reverse_penalty=model.reverse_penalty, gear_change_penalty=model.gear_change_penalty)  # fmt: skip
    status = doc.get("status")
    status = Status(status) if status in {s.value for s in Status} else Status.FOUND
    return PlanResult.from_path(
        path, problem, stats=_recorded_stats(doc), trace=_recorded_trace(doc), status=status
    )


def _recorded_goal(doc: dict, source: object) -> Goal:
    g = doc.get("goal") or {}
    try:
        return Goal(g["position"], g.get("tolerance", 0.5), g.get("yaw"), g.get("yaw_tolerance"))
    except (KeyError, TypeError, AttributeError) as exc:
        raise InvalidInputError(f"{source}: malformed field 'goal' ({exc})") from None


def _recorded_robot(doc: dict, source: object, world: World) -> Robot:
    """The file's ``robot`` (or a disc of its ``robot_radius``), checked as a Problem checks its
    own: a disc of 1e300 from a file would hang a drawing."""
    if "robot" not in doc and "robot_radius" not in doc:  # no default: a wrong robot, drawn silently
        raise InvalidInputError(f"{source}: no 'robot' or 'robot_radius' field: the robot's size is needed")
    radius = None
    if "robot_radius" in doc:
        radius = size_on_map(doc["robot_radius"], f"{source}: field 'robot_radius'", world)
    if "robot" not in doc:
        return Robot.disc(radius)
    robot = Robot.from_dict(doc["robot"], f"{source}: field 'robot'")
    size_on_map(robot.reach, f"{source}: field 'robot' (its reach)", world)
    if radius is not None and abs(robot.reach - radius) > 1e-9 * max(1.0, radius):
        raise InvalidInputError(
            f"{source}: field 'robot_radius' {radius:g} is not the reach of field 'robot' "
            f"({robot.reach:g}): which robot is it?"
        )
    return robot


_STAT_KINDS = {
    "planner": str,
    "seed": int,
    "iterations": int,
    "nodes": int,
    "collision_checks": int,
    "time_s": (int, float),
    "max_iterations": int,
    "time_limit": (int, float),
}


def _recorded_stats(doc: dict) -> PlanStats:
    """The statistics a file recorded, as far as they are well formed: they describe the run
    that wrote the file and no check depends on them, so a value of the wrong kind is left
    out rather than refused."""
    raw = doc.get("stats") if isinstance(doc.get("stats"), dict) else {}
    known = {k: v for k, v in raw.items() if k in _STAT_KINDS}
    given = {k: v for k, v in known.items() if isinstance(v, _STAT_KINDS[k]) and not isinstance(v, bool)}
    ended = raw.get("termination", doc.get("termination"))
    termination = Termination(ended) if ended in {t.value for t in Termination} else None
    details = {k: v for k, v in raw.items() if k not in _STAT_KINDS and k != "termination"}
    stats = PlanStats(planner=str(given.pop("planner", "")), seed=given.pop("seed", None),
                      termination=termination, details=details)  # fmt: skip
    for name, value in given.items():
        setattr(stats, name, value)
    return stats


def _recorded_trace(doc: dict) -> CostTrace | None:
    """The cost trace a file recorded, or None when it has none (or a malformed one)."""
    raw = doc.get("cost_trace")
    if not isinstance(raw, dict):
        return None
    try:
        times, iters, costs = (np.asarray(raw[k], dtype=t) for k, t in
                               (("time_s", float), ("iteration", np.int64), ("cost", float)))  # fmt: skip
    except (KeyError, TypeError, ValueError, OverflowError):
        return None
    if not (times.ndim == iters.ndim == costs.ndim == 1 and len(times) == len(iters) == len(costs)):
        return None
    return CostTrace(times, iters, costs)
