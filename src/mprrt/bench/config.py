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

The runs live in :mod:`~mprrt.bench.runs`, the field checks in :mod:`~mprrt.bench.config_fields`,
the maps and sets in :mod:`~mprrt.bench.config_maps`. A planner's options are checked by the
planner itself, against its fields' declared constraints (:mod:`mprrt.planning.options`), so a
bad value reads as it does from the API and the command line, placed at its key.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path as FilePath
from typing import Any

from .._yamlfile import input_path, read_yaml, short_repr
from ..errors import InvalidInputError
from .config_fields import ConfigError, _budget, _costs, _repeated, _robot, _seeds, _Where
from .config_maps import _check_resolutions, _map_problems, _primitive_set
from .runs import BenchConfig, RunGrid, RunSpec, spec_key

__all__ = [
    "MAX_RUNS",
    "MAX_TIMEOUT",
    "BenchConfig",
    "ConfigError",
    "RunGrid",
    "RunSpec",
    "config_from_dict",
    "load_config",
    "spec_key",
]

#: Most runs one config may expand to: a typo such as ``seeds: 1e9`` fails at once.
MAX_RUNS = 1_000_000
#: Longest timeout of a run, seconds (116 days): the watchdog's interval timer takes no more.
MAX_TIMEOUT = 1e7

_TOP_KEYS = {
    "name", "seeds", "budget", "timeout", "robot", "goal_tolerance", "heading_tolerance", "costs",
    "report", "maps", "primitives", "planners", "outputs",
}  # fmt: skip
_PLANNER_KEYS = {"planner", "label", "options", "budget", "seeds", "keep_going"}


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
    times = _report_times(top, w)
    write_paths, write_figures = _outputs(top, w)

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
    _check_labels(problems, sets, w)
    planners = _planners(top["planners"], seeds, budget, timeout, w)
    total = len(problems) * len(sets) * sum(len(p["seeds"]) for p in planners)
    if total > MAX_RUNS:
        raise w.error("config", f"expands to {total} runs: at most {MAX_RUNS}")
    return BenchConfig(name=name, source=source, runs=RunGrid(problems, sets, planners, robot, costs),
                       report_times=times, write_paths=write_paths, write_figures=write_figures)  # fmt: skip


def _report_times(top: dict, w: _Where) -> list[float] | None:
    """The ``report.times`` the cost quantiles are read at, sorted (None without them)."""
    report = w.mapping(top.get("report", {}), "report", {"times"})
    if report.get("times") is None:
        return None
    return sorted(
        {
            float(w.number(t, f"report.times[{k}]"))
            for k, t in enumerate(w.items(report["times"], "report.times"))
        }
    )


def _outputs(top: dict, w: _Where) -> tuple[bool, bool]:
    """Whether the runs write their path files and their figures (``outputs``)."""
    outputs = w.mapping(top.get("outputs", {}), "outputs", {"paths", "figures"})
    for key in ("paths", "figures"):
        if not isinstance(outputs.get(key, False), bool):
            raise w.error(f"outputs.{key}", f"expected true or false, got {short_repr(outputs[key])}")
    write_paths, write_figures = outputs.get("paths", False), outputs.get("figures", False)
    if write_figures and not write_paths:
        raise w.error("outputs.figures", "a figure is drawn beside its path file: set paths: true too")
    return write_paths, write_figures


def _check_labels(problems: list[dict], sets: list[dict], w: _Where) -> None:
    """Refuse a map or set label used twice, or one with a ``/`` (experiments are named
    ``<map label>/<set label>``)."""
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
