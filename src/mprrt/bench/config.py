"""A benchmark sweep's configuration: which maps, sets, planners, seeds and budgets to run.

A config is a YAML file (or the same mapping in Python)::

    name: paper-mazes            # optional; the file's stem by default
    seeds: 5                     # 0..4; or a list such as [0, 7, 42]
    budget: {time_limit: 1.0}    # and/or max_iterations, for every planner unless it has its own
    timeout: 60                  # optional: wall seconds after which a run counts as a timeout
    robot: {radius: 0.5}         # or {footprint: "x,y;x,y;..."}, a vertex list, or a footprint file
    goal_tolerance: 0.5          # optional, as are heading_tolerance (degrees) and costs
    report: {times: [0.1, 0.5, 1.0]}   # cost quantiles at these seconds
    outputs: {paths: true, figures: true}   # optional: DIR/paths/<key>.json and .png per run
    maps:
      - maze_small               # a built-in map: its own start and goal
      - map: depot.yaml          # a file (paths are relative to the config file)
        start: [1.5, 1.5, 0]     # [x, y] leaves the start heading to the planner
        goal: [28.5, 13.5]
      - map: maze512-32-9.map
        resolution: 0.25
        scenario: maze512-32-9.map.scen
        buckets: [10, 20]        # or {min: 10, max: 20}; per_bucket: N keeps the first N of each
    primitives: [CAR1, {file: ackermann.json, label: nav2-ackermann}]
    # (a lattice file must have each grid map's cell size, or say rescale: true to be scaled)
    planners:
      - rrt
      - {planner: sst, label: sst-fine, options: {delta_s: 0.1}, budget: {time_limit: 2}}
      - oc.KPIECE1               # OMPL's control planners and og.* Dubins planners, with [ompl]

:func:`load_config` checks all of it before anything runs, and every mistake is one line that
names the file and the field. :meth:`BenchConfig.specs` expands it into :class:`RunSpec`\\ s, one
per map problem, set, planner, seed, as they are asked for: a config of :data:`MAX_RUNS` runs
takes the memory of its lists of maps, sets, planners and seeds, not of its runs.
"""

from __future__ import annotations

import bisect
import hashlib
import json
import math
import operator
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

from .._inputs import open_input
from .._yamlfile import input_path, read_yaml, short_repr
from ..errors import InvalidInputError

__all__ = ["MAX_RUNS", "MAX_TIMEOUT", "BenchConfig", "RunGrid", "RunSpec", "load_config", "spec_key"]

#: Most runs one config may expand to: a typo such as ``seeds: 1e9`` fails at once.
MAX_RUNS = 1_000_000
#: Longest timeout of a run, seconds (116 days): the watchdog's interval timer takes no more.
MAX_TIMEOUT = 1e7
#: Most seeds, problems of a scenario file, planners, sets or maps one config may list.
_MAX_ITEMS = 100_000

_TOP_KEYS = {
    "name", "seeds", "budget", "timeout", "robot", "goal_tolerance", "heading_tolerance", "costs",
    "report", "maps", "primitives", "planners", "outputs",
}  # fmt: skip
_MAP_KEYS = {
    "map", "label", "start", "goal", "resolution", "half_width", "unknown", "scenario", "buckets",
    "per_bucket", "indices",
}  # fmt: skip
_SET_KEYS = {"file", "set", "label", "rescale"}
_PLANNER_KEYS = {"planner", "label", "options", "budget", "seeds", "keep_going"}


class ConfigError(InvalidInputError):
    """A benchmark config that cannot run; the message names the file and the field."""


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: everything that decides its result, as plain JSON data.

    Attributes
    ----------
    data : dict
        ``experiment`` and ``problem`` (labels), ``map``, ``scenario``, ``start``, ``goal``,
        ``primitives``, ``robot``, ``costs``, ``planner`` (``label``, ``name``, ``options``,
        ``keep_going``), ``budget`` (``time_limit``, ``max_iterations``) and ``seed``.
        File entries carry ``path`` (absolute, where a worker reads the file) and ``sha256``
        (of its bytes); the key counts the hash, not the path, so moving the folder keeps it.
    timeout : float
        Wall seconds after which the run is stopped and recorded as a timeout. Not part of
        the key: it does not change a result that finishes in time.
    """

    data: Mapping[str, Any]
    timeout: float

    @property
    def key(self) -> str:
        return spec_key(self.data)


def spec_key(data: Mapping[str, Any]) -> str:
    """A run's key: 16 hex digits of the SHA-256 of its spec, without the files' paths.

    Examples
    --------
    >>> a = {"seed": 1, "map": {"label": "m", "path": "/a/m.map", "sha256": "ab"}}
    >>> b = {"map": {"sha256": "ab", "label": "m", "path": "/elsewhere/m.map"}, "seed": 1}
    >>> spec_key(a) == spec_key(b), len(spec_key(a))
    (True, 16)
    """
    text = json.dumps(_without_paths(data), sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _without_paths(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _without_paths(v) for k, v in value.items() if k != "path"}
    if isinstance(value, (list, tuple)):
        return [_without_paths(v) for v in value]
    return value


class RunGrid(Sequence):
    """The runs of a config, every problem by every set by every planner and its seeds, in that
    order, each :class:`RunSpec` made when it is asked for.

    A sequence: ``len``, indexing (``grid[k]`` is computed, not looked up), slices (lists) and
    iteration; equal to a sequence of the same runs. It holds only the parts (problems, sets,
    planners, seeds as a ``range`` when counted), so a million runs take no more memory than
    ten; every run shares them (a run's ``data`` is read, never changed).

    Parameters
    ----------
    problems : list of dict
        ``{label, map, scenario, start, goal}`` each.
    sets : list of dict
        Primitive set descriptions.
    planners : list of dict
        ``{label, name, options, keep_going, budget, seeds, timeout}`` each; ``seeds`` a sequence
        of int, ``timeout`` the runs' timeout in seconds.
    robot, costs : dict
        As every run's spec holds them.

    Examples
    --------
    >>> doc = {"seeds": 100_000, "maps": ["maze_small"], "primitives": ["CAR1", "CAR2"], "planners": ["rrt"]}
    >>> runs = config_from_dict(doc).runs
    >>> len(runs), runs[-1].data["seed"], runs[-1].data["primitives"]["label"]
    (200000, 99999, 'CAR2')
    """

    def __init__(self, problems: Sequence[dict], sets: Sequence[dict], planners: Sequence[dict],
                 robot: dict, costs: dict) -> None:  # fmt: skip
        self._problems = list(problems)
        self._sets = list(sets)
        self._robot, self._costs = robot, costs
        # What each planner's runs share: made once, not once a run.
        self._planners = [
            ({k: p[k] for k in ("label", "name", "options", "keep_going")}, p["budget"], p["seeds"], p["timeout"])
            for p in planners
        ]  # fmt: skip
        self._offsets = [0]  # of each planner's first seed in a (problem, set) block of runs
        for _, _, seeds, _ in self._planners:
            self._offsets.append(self._offsets[-1] + len(seeds))
        self._block = self._offsets[-1]
        self._len = len(self._problems) * len(self._sets) * self._block

    def __len__(self) -> int:
        return self._len

    def _spec(self, problem: dict, pset: dict, experiment: str, k: int, seed: int) -> RunSpec:
        planner, budget, _, timeout = self._planners[k]
        data = {
            "experiment": experiment,
            "problem": problem["label"],
            "map": problem["map"],
            "scenario": problem["scenario"],
            "start": problem["start"],
            "goal": problem["goal"],
            "primitives": pset,
            "robot": self._robot,
            "costs": self._costs,
            "planner": planner,
            "budget": budget,
            "seed": seed,
        }
        return RunSpec(data, timeout)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(self._len))]
        i = operator.index(index)
        if i < 0:
            i += self._len
        if not 0 <= i < self._len:
            raise IndexError(f"run {index} of {self._len}")
        p, rest = divmod(i, len(self._sets) * self._block)
        s, rest = divmod(rest, self._block)
        k = bisect.bisect_right(self._offsets, rest) - 1
        problem, pset = self._problems[p], self._sets[s]
        seeds = self._planners[k][2]
        return self._spec(
            problem, pset, f"{problem['map']['label']}/{pset['label']}", k, seeds[rest - self._offsets[k]]
        )

    def __iter__(self) -> Iterator[RunSpec]:
        for problem in self._problems:
            for pset in self._sets:
                experiment = f"{problem['map']['label']}/{pset['label']}"
                for k, (_, _, seeds, _) in enumerate(self._planners):
                    for seed in seeds:
                        yield self._spec(problem, pset, experiment, k, seed)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Sequence) or isinstance(other, (str, bytes)):
            return NotImplemented
        return len(other) == self._len and all(a == b for a, b in zip(self, other, strict=True))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"RunGrid({self._len} runs)"

    def planner_names(self) -> list[str]:
        """The planner names the runs use, in first-use order."""
        return list(dict.fromkeys(planner["name"] for planner, _, _, _ in self._planners))


@dataclass
class BenchConfig:
    """A checked config (see the module's docstring); :meth:`specs` makes its runs.

    ``runs`` is a :class:`RunGrid` for a config that :func:`load_config` or
    :func:`config_from_dict` read; any sequence of :class:`RunSpec` will do.
    """

    name: str
    source: str
    runs: Sequence[RunSpec] = field(default_factory=list)
    report_times: list[float] | None = None
    write_paths: bool = False
    write_figures: bool = False

    def specs(self) -> Iterator[RunSpec]:
        """The runs, one at a time, in order: an iterator, made as it is read."""
        return iter(self.runs)

    @property
    def planners(self) -> list[str]:
        """The planner names the runs use, in first-use order."""
        names = getattr(self.runs, "planner_names", None)
        if names is not None:
            return names()
        seen: dict[str, None] = {}
        for run in self.runs:
            seen.setdefault(run.data["planner"]["name"], None)
        return list(seen)


# --- small checks --------------------------------------------------------------------------------


class _Where:
    """Builds the one-line messages: ``<file>: <field>: <what was wrong>``."""

    def __init__(self, source: str) -> None:
        self.source = source

    def error(self, where: str, message: str) -> ConfigError:
        return ConfigError(f"{self.source}: {where}: {message}")

    def mapping(self, value: Any, where: str, allowed: set[str]) -> dict:
        if not isinstance(value, Mapping):
            raise self.error(where, f"expected a mapping, got {short_repr(value)}")
        unknown = sorted(str(k) for k in value if k not in allowed)
        if unknown:
            raise self.error(where, f"unknown key {unknown[0]!r}; expected {', '.join(sorted(allowed))}")
        return dict(value)

    def items(self, value: Any, where: str) -> list:
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
            value = [value]
        if not value:
            raise self.error(where, "the list is empty: name at least one")
        if len(value) > _MAX_ITEMS:
            raise self.error(where, f"{len(value)} entries: at most {_MAX_ITEMS}")
        return list(value)

    def number(self, value: Any, where: str, *, positive: bool = True, integer: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(where, f"expected a number, got {short_repr(value)}")
        if integer and (not isinstance(value, int) or isinstance(value, bool)):
            raise self.error(where, f"expected an integer, got {short_repr(value)}")
        if not _finite(value) or (positive and value <= 0) or (not positive and value < 0):
            bound = "above 0" if positive else "of at least 0"
            raise self.error(where, f"expected a finite number {bound}, got {short_repr(value)}")
        return value

    def text(self, value: Any, where: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.error(where, f"expected a non-empty string, got {short_repr(value)}")
        if len(value) > 200 or any(c in value for c in "\n\r\t"):
            raise self.error(
                where, f"expected a one-line label of at most 200 characters, got {short_repr(value)}"
            )
        return value.strip()

    def floats(self, value: Any, where: str, lengths: tuple[int, ...]) -> list[float]:
        if not isinstance(value, (list, tuple)) or len(value) not in lengths:
            shape = " or ".join(f"{n} numbers" for n in lengths)
            raise self.error(where, f"expected a list of {shape}, got {short_repr(value)}")
        return [self._any(v, f"{where}[{i}]") for i, v in enumerate(value)]

    def _any(self, value: Any, where: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value):
            raise self.error(where, f"expected a finite number, got {short_repr(value)}")
        return float(value)


def _finite(value: float) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:  # an int past a float's range (YAML refuses them; Python callers need not)
        return False


def _sha256(path: FilePath, kind: str = "input") -> str:
    digest = hashlib.sha256()
    with open_input(path, f"{kind} file", InvalidInputError) as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _repeated(values: Sequence) -> Any:
    """The first value listed twice, or None (in linear time: lists may hold 100,000 entries)."""
    seen = set()
    for v in values:
        if v in seen:
            return v
        seen.add(v)
    return None


def _file_entry(text: str, base: FilePath, where: str, w: _Where, kind: str) -> dict:
    if "\x00" in text:  # the system refuses such names with a ValueError, not an OSError
        raise w.error(where, f"{kind} file name {short_repr(text)} contains a NUL character")
    path = (base / text).resolve() if not os.path.isabs(text) else FilePath(text)
    if not os.path.lexists(path):
        raise w.error(where, f"{kind} file {text!r} not found (looked for {path})")
    try:
        digest = _sha256(path, kind)
    except InvalidInputError as exc:  # not a regular file (a FIFO, /dev/zero), or unreadable
        raise w.error(where, f"{kind} file {text!r}: {exc}") from None
    except OSError as exc:
        raise w.error(where, f"cannot read {kind} file {text!r} ({exc.strerror or exc})") from None
    return {"source": text, "path": str(path), "sha256": digest}


def _seeds(value: Any, where: str, w: _Where) -> Sequence[int]:
    if isinstance(value, int) and not isinstance(value, bool):
        if not 1 <= value <= _MAX_ITEMS:
            raise w.error(where, f"expected a count of 1 to {_MAX_ITEMS} seeds, got {value}")
        return range(value)  # (a sequence in constant memory)
    if not isinstance(value, (list, tuple)):  # 1.5, "5", true: not a count, not a list
        raise w.error(where, f"expected a count of seeds or a list of seeds, got {short_repr(value)}")
    seeds = w.items(value, where)
    out = []
    for i, s in enumerate(seeds):
        if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < 2**63:
            raise w.error(f"{where}[{i}]", f"expected a seed, an integer of at least 0, got {short_repr(s)}")
        out.append(s)
    twice = _repeated(out)
    if twice is not None:
        raise w.error(where, f"seed {twice} is listed twice")
    return out


def _budget(value: Any, where: str, w: _Where) -> dict:
    b = w.mapping(value, where, {"time_limit", "max_iterations"})
    out = {"time_limit": None, "max_iterations": None}
    if b.get("time_limit") is not None:
        out["time_limit"] = float(w.number(b["time_limit"], f"{where}.time_limit"))
    if b.get("max_iterations") is not None:
        out["max_iterations"] = int(w.number(b["max_iterations"], f"{where}.max_iterations", integer=True))
    return out


# --- the parts of a config -----------------------------------------------------------------------


def _robot(value: Any, base: FilePath, w: _Where) -> dict:
    from ..footprint import footprint_robot
    from ..robot import Robot

    r = w.mapping(value, "robot", {"radius", "footprint"})
    if ("radius" in r) == ("footprint" in r):
        raise w.error("robot", "give radius (a disc) or footprint (a polygon), one of them")
    try:
        if "radius" in r:
            robot = Robot.disc(w.number(r["radius"], "robot.radius", positive=False))
        elif isinstance(r["footprint"], str):
            text = r["footprint"]
            candidate = base / text
            # (lexists: a FIFO of that name is read as the file it names, and refused as what it is)
            robot = footprint_robot(
                str(candidate) if "," not in text and os.path.lexists(candidate) else text
            )
        else:
            robot = Robot.polygon(r["footprint"])
    except InvalidInputError as exc:
        raise w.error("robot", str(exc)) from None
    return robot.to_dict()


def _costs(value: Any, w: _Where) -> dict:
    c = w.mapping(value, "costs", {"reverse_penalty", "gear_change_penalty"})
    out = {"reverse_penalty": 1.0, "gear_change_penalty": 0.0}
    if "reverse_penalty" in c:
        out["reverse_penalty"] = float(w.number(c["reverse_penalty"], "costs.reverse_penalty"))
    if "gear_change_penalty" in c:
        out["gear_change_penalty"] = float(
            w.number(c["gear_change_penalty"], "costs.gear_change_penalty", positive=False)
        )
    return out


def _goal(xy: Sequence[float], tolerance: float, heading_tolerance: float | None) -> dict:
    return {
        "xy": [float(xy[0]), float(xy[1])],
        "yaw": float(xy[2]) if len(xy) == 3 else None,
        "tolerance": tolerance,
        "yaw_tolerance": None if heading_tolerance is None else math.radians(heading_tolerance),
    }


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
    from ..world import BUILTIN_MAPS, load_map, load_scenarios

    where = f"maps[{i}]"
    e = {"map": entry} if isinstance(entry, str) else w.mapping(entry, where, _MAP_KEYS)
    source = w.text(e.get("map"), f"{where}.map")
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
    label = w.text(e["label"], f"{where}.label") if "label" in e else FilePath(source).stem
    desc["label"] = label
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
    return problems, grid_res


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


def _planners(value: Any, seeds: Sequence[int], budget: dict, timeout: float | None, w: _Where) -> list[dict]:
    from .planners import OptionError, check_planner

    out = []
    for i, entry in enumerate(w.items(value, "planners")):
        where = f"planners[{i}]"
        e = {"planner": entry} if isinstance(entry, str) else w.mapping(entry, where, _PLANNER_KEYS)
        name = w.text(e.get("planner"), f"{where}.planner")
        options = e.get("options") or {}
        if not isinstance(options, Mapping) or not all(isinstance(k, str) for k in options):
            raise w.error(
                f"{where}.options", f"expected a mapping of option names, got {short_repr(options)}"
            )
        keep_going = e.get("keep_going", False)
        if not isinstance(keep_going, bool):
            raise w.error(f"{where}.keep_going", f"expected true or false, got {short_repr(keep_going)}")
        own_budget = _budget(e["budget"], f"{where}.budget", w) if "budget" in e else budget
        if own_budget["time_limit"] is None and own_budget["max_iterations"] is None:
            raise w.error(f"{where}.budget" if "budget" in e else "budget",
                          f"the budget of planner {name!r} is empty: give time_limit and/or max_iterations")  # fmt: skip
        try:
            options = check_planner(name, dict(options), keep_going=keep_going)
        except OptionError as exc:
            raise w.error(f"{where}.options.{exc.option}", str(exc)) from None
        except InvalidInputError as exc:
            raise w.error(where, str(exc)) from None
        label = w.text(e["label"], f"{where}.label") if "label" in e else name
        out.append({
            "label": label, "name": name, "options": options, "keep_going": keep_going,
            "budget": own_budget,
            "seeds": _seeds(e["seeds"], f"{where}.seeds", w) if "seeds" in e else seeds,
            "timeout": timeout or _default_timeout(own_budget),
        })  # fmt: skip
    twice = _repeated([p["label"] for p in out])
    if twice is not None:
        raise w.error("planners", f"label {twice!r} is used twice: give each configuration its own label")
    return out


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


def _default_timeout(budget: dict) -> float:
    # Far beyond what a run honouring its budget takes, compile and validation included; capped,
    # as the system's interval timer takes no more (a time_limit of 1e308 s is finite, and fine).
    t = budget["time_limit"]
    return 600.0 if t is None else min(max(60.0, 10.0 * t), MAX_TIMEOUT)


def config_from_dict(doc: Any, source: str = "config", base: str | os.PathLike | None = None) -> BenchConfig:
    """Check a config mapping and expand it into its runs.

    Parameters
    ----------
    doc : mapping
        As the module's docstring describes.
    source : str
        Named in error messages (the file, for :func:`load_config`).
    base : path-like, optional
        The folder relative file names are read from (the config file's; default the working
        folder).

    Raises
    ------
    mprrt.errors.InvalidInputError
        A ``ConfigError`` naming ``source`` and the field at fault.
    """
    w = _Where(source)
    top = w.mapping(doc, "config", _TOP_KEYS)
    base_dir = FilePath(base) if base is not None else FilePath.cwd()
    for key in ("maps", "primitives", "planners"):
        if key not in top:
            raise w.error(key, f"missing: a config lists its maps, primitives and planners ({key} is absent)")
    name = w.text(top["name"], "name") if "name" in top else FilePath(source).stem
    seeds = _seeds(top.get("seeds", 1), "seeds", w)
    budget = _budget(top.get("budget", {"time_limit": 1.0}), "budget", w)
    tolerance = float(w.number(top.get("goal_tolerance", 0.5), "goal_tolerance"))
    heading_tol = top.get("heading_tolerance")
    if heading_tol is not None:
        heading_tol = float(w.number(heading_tol, "heading_tolerance"))
        if heading_tol > 180:
            raise w.error("heading_tolerance", f"degrees, at most 180, got {heading_tol:g}")
    robot = _robot(top.get("robot", {"radius": 0.5}), base_dir, w)
    costs = _costs(top.get("costs", {}), w)
    timeout = float(w.number(top["timeout"], "timeout")) if "timeout" in top else None
    if timeout is not None and timeout > MAX_TIMEOUT:
        raise w.error("timeout", f"expected at most {MAX_TIMEOUT:g} seconds, got {timeout:g}")
    report = w.mapping(top.get("report", {}), "report", {"times"})
    times = None
    if report.get("times") is not None:
        times = sorted(
            {
                float(w.number(t, f"report.times[{k}]"))
                for k, t in enumerate(w.items(report["times"], "report.times"))
            }
        )
    outputs = w.mapping(top.get("outputs", {}), "outputs", {"paths", "figures"})
    for key in ("paths", "figures"):
        if not isinstance(outputs.get(key, False), bool):
            raise w.error(f"outputs.{key}", f"expected true or false, got {short_repr(outputs[key])}")
    write_paths, write_figures = outputs.get("paths", False), outputs.get("figures", False)
    if write_figures and not write_paths:
        raise w.error("outputs.figures", "a figure is drawn beside its path file: set paths: true too")

    problems, grids = [], []
    for i, e in enumerate(w.items(top["maps"], "maps")):
        found, grid_res = _map_problems(e, i, base_dir, tolerance, heading_tol, w)
        problems += found
        grids.append((found[0]["map"]["label"], grid_res))
    loaded = [
        _primitive_set(e, i, base_dir, w) for i, e in enumerate(w.items(top["primitives"], "primitives"))
    ]
    sets = [desc for desc, _ in loaded]
    _check_resolutions(grids, loaded, w)
    for what, labels in (
        ("maps", [p["label"] for p in problems]),
        ("primitives", [s["label"] for s in sets]),
    ):
        twice = _repeated(labels)
        if twice is not None:
            raise w.error(what, f"label {twice!r} is used twice: give each entry its own label")
        slashed = next((lab for lab in labels if "/" in lab), None)
        if slashed is not None:  # "a/b" on "c" and "a" on "b/c" would be one experiment, "a/b/c"
            raise w.error(what, f"label {slashed!r} has a '/': experiments are named <map label>/<set label>")
    planners = _planners(top["planners"], seeds, budget, timeout, w)
    total = len(problems) * len(sets) * sum(len(p["seeds"]) for p in planners)
    if total > MAX_RUNS:
        raise w.error("config", f"expands to {total} runs: at most {MAX_RUNS}")
    return BenchConfig(name=name, source=source, runs=RunGrid(problems, sets, planners, robot, costs),
                       report_times=times, write_paths=write_paths, write_figures=write_figures)  # fmt: skip


def load_config(path: str | os.PathLike) -> BenchConfig:
    """Read and check a benchmark config file; relative file names are read from its folder.

    Parameters
    ----------
    path : path-like
        A YAML file (see the module's docstring), or the name of a built-in config
        (:data:`~mprrt.bench.builtin.BUILTIN_CONFIGS`).

    Returns
    -------
    BenchConfig

    Raises
    ------
    mprrt.errors.InvalidInputError
        One line naming the file and the field: a missing or malformed file, an unknown key, a
        map, set or planner that does not load, a budget that is not a positive number.
    """
    p = input_path(path, "benchmark config", ConfigError)
    doc = read_yaml(p, "benchmark config", ConfigError)
    return config_from_dict(doc, str(p), base=p.resolve().parent)
