"""A benchmark config's maps (each the problems it stands for: its own start and goal, or a
scenario file's) and primitive sets, checked and described as the runs' specs hold them."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path as FilePath
from typing import Any

from .._yamlfile import read_yaml, short_repr
from ..errors import InvalidInputError
from .config_fields import ConfigError, _file_entry, _goal, _Where

_MAP_KEYS = {
    "map", "label", "start", "goal", "resolution", "half_width", "unknown", "scenario", "buckets",
    "per_bucket", "indices",
}  # fmt: skip
_SET_KEYS = {"file", "set", "label", "rescale"}


def _bucket_filter(entry: dict, where: str, w: _Where):
    buckets = entry.get("buckets")
    if buckets is None:
        return lambda b: True
    if isinstance(buckets, Mapping):
        bm = w.mapping(buckets, f"{where}.buckets", {"min", "max"})
        lo = w.number(bm.get("min", 0), f"{where}.buckets.min", positive=False, integer=True)
        hi = w.number(bm.get("max", 2**62), f"{where}.buckets.max", positive=False, integer=True)
        return lambda b: lo <= b <= hi
    wanted = set()
    for i, b in enumerate(w.items(buckets, f"{where}.buckets")):
        wanted.add(int(w.number(b, f"{where}.buckets[{i}]", positive=False, integer=True)))
    return lambda b: b in wanted


def _map_image(path: FilePath) -> str | None:
    """The image a map YAML names (a ROS map's ``image``, an mprrt grid's ``grid.image``), or None.

    Called once :func:`~mprrt.world.load_map` has read the map, so the file is known to parse.
    """
    from ..world.maps import _starts_like_yaml

    suffix = path.suffix.lower()
    if suffix == ".txt" or (suffix == ".map" and not _starts_like_yaml(path)):
        return None
    doc = read_yaml(path, "map file", ConfigError)
    if not isinstance(doc, Mapping):
        return None
    grid = doc.get("grid")
    image = grid.get("image") if isinstance(grid, Mapping) else doc.get("image")
    return image if isinstance(image, str) else None


def _map_problems(
    entry: Any, i: int, base: FilePath, tolerance: float, heading_tol, w: _Where
) -> tuple[list[dict], float | None]:
    """The problems one ``maps`` entry stands for (``{label, map, scenario, start, goal}`` each),
    and the map's cell size (None for a map without a grid)."""
    where = f"maps[{i}]"
    e = {"map": entry} if isinstance(entry, str) else w.mapping(entry, where, _MAP_KEYS)
    source = w.text(e.get("map"), f"{where}.map")
    desc, world = _map(e, source, where, base, w)
    label = desc["label"]
    grid_res = None if world.grid is None else float(world.grid.resolution)

    if e.get("scenario") is None:
        for key in ("buckets", "per_bucket", "indices"):
            if key in e:
                raise w.error(f"{where}.{key}", "selects problems of a scenario file: give scenario too")
        start = w.floats(e["start"], f"{where}.start", (3, 2)) if "start" in e else world.start
        goal = w.floats(e["goal"], f"{where}.goal", (2, 3)) if "goal" in e else world.goal
        if start is None or goal is None:
            missing = "start" if start is None else "goal"
            raise w.error(where, f"map {source!r} has no default {missing}: give {missing}: [x, y, ...]")
        return [{"label": label, "map": desc, "scenario": None, "start": [float(v) for v in start],
                 "goal": _goal(list(goal), tolerance, heading_tol)}], grid_res  # fmt: skip
    return _scenario_problems(e, where, desc, world, base, tolerance, heading_tol, w), grid_res


def _map(e: dict, source: str, where: str, base: FilePath, w: _Where):
    """A ``maps`` entry's description (what a run's spec holds: the file and its hash, the
    image a map file names, the loader's options, the label) and the loaded world."""
    from ..world import BUILTIN_MAPS, load_map

    options = {}
    for key in ("resolution", "half_width"):
        if e.get(key) is not None:
            options[key] = float(w.number(e[key], f"{where}.{key}"))
    if e.get("unknown") is not None:
        options["unknown"] = w.text(e["unknown"], f"{where}.unknown")
    if source in BUILTIN_MAPS:
        desc = {"source": source, "path": None, "sha256": None, "options": options}
        load_from = source
    else:
        desc = {**_file_entry(source, base, f"{where}.map", w, "map"), "options": options}
        load_from = desc["path"]
    try:
        world = load_map(load_from, **options)
    except InvalidInputError as exc:
        raise w.error(f"{where}.map", str(exc)) from None
    if desc["path"] is not None:
        image = _map_image(FilePath(desc["path"]))
        if image is not None:  # its bytes are the map's cells: a new image is a new map
            found = _file_entry(image, FilePath(desc["path"]).parent, f"{where}.map", w, "map image")
            # No path: the loader finds the image from the YAML, and records stay folder-free.
            desc["image"] = {"source": found["source"], "sha256": found["sha256"]}
    desc["label"] = w.text(e["label"], f"{where}.label") if "label" in e else FilePath(source).stem
    return desc, world


def _scenario_problems(
    e: dict, where: str, desc: dict, world, base: FilePath, tolerance: float, heading_tol, w: _Where
) -> list[dict]:
    """The problems of a ``maps`` entry's scenario file that pass its filters (``buckets``,
    ``indices``, ``per_bucket``)."""
    from ..world import load_scenarios

    label = desc["label"]
    for key in ("start", "goal"):
        if key in e:
            raise w.error(f"{where}.{key}", "the scenario file gives the start and the goal: leave it out")
    scen = _file_entry(w.text(e["scenario"], f"{where}.scenario"), base, f"{where}.scenario", w, "scenario")
    try:
        scenarios = load_scenarios(scen["path"])
    except InvalidInputError as exc:
        raise w.error(f"{where}.scenario", str(exc)) from None
    keep = _bucket_filter(e, where, w)
    chosen = [(k, s) for k, s in enumerate(scenarios) if keep(s.bucket)]
    if e.get("indices") is not None:
        idx = [int(w.number(v, f"{where}.indices[{j}]", positive=False, integer=True))
               for j, v in enumerate(w.items(e["indices"], f"{where}.indices"))]  # fmt: skip
        bad = [k for k in idx if not 0 <= k < len(scenarios)]
        if bad:
            raise w.error(
                f"{where}.indices", f"problem {bad[0]} is out of range: the file has {len(scenarios)}"
            )
        wanted = set(idx)
        chosen = [(k, s) for k, s in chosen if k in wanted]
    if e.get("per_bucket") is not None:
        n = int(w.number(e["per_bucket"], f"{where}.per_bucket", integer=True))
        counts: dict[int, int] = {}
        kept = []
        for k, s in chosen:
            counts[s.bucket] = counts.get(s.bucket, 0) + 1
            if counts[s.bucket] <= n:
                kept.append((k, s))
        chosen = kept
    if not chosen:
        raise w.error(where, f"no problem of {scen['source']} passes the filters (buckets, indices)")
    problems = []
    for k, s in chosen:
        try:
            start, goal = s.start_point(world), s.goal_point(world)
        except InvalidInputError as exc:
            raise w.error(f"{where}.scenario", str(exc)) from None
        problems.append({
            "label": f"{label}#{k}",
            "map": desc,
            "scenario": {**scen, "index": k, "bucket": s.bucket, "optimal_length": s.optimal_length_on(world)},
            "start": [float(v) for v in start],
            "goal": _goal(list(goal), tolerance, heading_tol),
        })  # fmt: skip
    return problems


def _primitive_set(entry: Any, i: int, base: FilePath, w: _Where):
    """A ``primitives`` entry's description (what a run's spec holds) and the loaded set."""
    from ..primitives import BUILTIN_SETS, resolve_primitive_set

    where = f"primitives[{i}]"
    e = {"set": entry} if isinstance(entry, str) else w.mapping(entry, where, _SET_KEYS)
    if ("set" in e) == ("file" in e):
        raise w.error(where, "give set (a built-in name) or file, one of them")
    rescale = e.get("rescale", False)
    if not isinstance(rescale, bool):
        raise w.error(f"{where}.rescale", f"expected true or false, got {short_repr(rescale)}")
    field_ = f"{where}.{'set' if 'set' in e else 'file'}"
    text = w.text(e.get("set", e.get("file")), field_)
    if "set" in e and text.upper() in BUILTIN_SETS:
        desc = {"source": text.upper(), "path": None, "sha256": None}
    # (a name that exists but is no regular file, a FIFO say, goes on to be refused as what it is)
    elif "set" in e and "\x00" not in text and not os.path.lexists(base / text) and not os.path.isabs(text):
        raise w.error(field_, f"unknown set {text!r}: not a file (looked for {(base / text).resolve()}), "
                              f"and the built-in sets are {', '.join(BUILTIN_SETS)}")  # fmt: skip
    else:
        desc = _file_entry(text, base, field_, w, "primitive set")
    try:
        pset = resolve_primitive_set(desc["path"] or desc["source"])
    except InvalidInputError as exc:
        raise w.error(where, str(exc)) from None
    label = w.text(e["label"], f"{where}.label") if "label" in e else (
        desc["source"] if desc["path"] is None else FilePath(text).stem)  # fmt: skip
    return {**desc, "label": label, "rescale": rescale, "name": pset.name}, pset


def _check_resolutions(
    grids: list[tuple[str, float | None]], sets: list[tuple[dict, Any]], w: _Where
) -> None:
    """Refuse a lattice set on a grid map of another cell size, unless the set says ``rescale``.

    The runs would refuse it one by one (as :func:`~mprrt.primitives.check_resolution` does for
    ``mprrt plan``); the config says it once, before anything runs.
    """
    from ..primitives import check_resolution

    for k, (desc, pset) in enumerate(sets):
        if pset.resolution is None or desc["rescale"]:
            continue
        for map_label, grid_res in grids:
            if grid_res is None:
                continue
            try:
                check_resolution(pset, grid_res)
            except InvalidInputError:
                raise w.error(
                    f"primitives[{k}]",
                    f"set {desc['label']!r} is a lattice of {pset.resolution:g} m cells, and map {map_label!r} "
                    f"has {grid_res:g} m cells: give the set rescale: true to scale it to each map",
                ) from None
