"""``mprrt reproduce``: the paper's whole experiment in one command.

For both mazes and all eight built-in sets it plans once with the paper's settings
(``rrt-faithful``, 6000 iterations, seed 42, the whole budget) and once per seed with the default
``rrt``; writes every path file, figure and one animation per configuration; checks every path
with :func:`mprrt.validate`; and writes ``report.json`` and ``REPORT.md``.

The grid is a built-in config of ``mprrt bench`` (:func:`reproduce_config`, ``mprrt bench
reproduce``), run by its sweep runner: every run is a line of ``runs.jsonl``, so an interrupted
reproduction resumes where it stopped. Runs are independent and seeded, so the results do not
depend on how many processes share the work; only the timings do.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path as FilePath
from typing import Any

from .._atomic import atomic_write_text
from ..errors import InvalidInputError
from ..planning.registry import DEFAULT_TIME_LIMIT
from .config import BenchConfig, config_from_dict
from .executors import LocalPool, Serial, check_jobs
from .paper import PAPER_ITERATIONS, PAPER_MAPS, PAPER_SEED, PAPER_SETS, paper_figure_number
from .store import RUNS_FILE, read_runs
from .sweep import run_bench

__all__ = ["reproduce", "reproduce_config", "run_folder"]

ROBOT_RADIUS = 0.5
GOAL_TOLERANCE = 0.5


#: The label of the paper-settings configuration in the sweep's records.
PAPER_LABEL = "paper settings"
DEFAULT_LABEL = "rrt"


def reproduce_config(
    maps: Sequence[str] = PAPER_MAPS,
    sets: Sequence[str] = PAPER_SETS,
    seeds: int = 5,
    *,
    figures: bool = True,
) -> BenchConfig:
    """The paper's grid as a :mod:`mprrt.bench` config: the built-in config ``reproduce``.

    Per map and set: ``rrt-faithful`` with the paper's settings (6000 iterations, seed 42, the
    whole budget) and the default ``rrt`` (its 10 s default budget) with seeds 0 to
    ``seeds - 1``; a disc robot of radius 0.5 and a goal disc of 0.5 around the map's goal.
    Every run writes its path file, and with ``figures`` its plan, under
    ``<map>/<set>/{paper,seed-K}/``.
    """
    doc = {
        "name": "reproduce",
        "robot": {"radius": ROBOT_RADIUS},
        "goal_tolerance": GOAL_TOLERANCE,
        "maps": list(maps),
        "primitives": [s.upper() for s in sets],
        "planners": [
            {"planner": "rrt-faithful", "label": PAPER_LABEL, "budget": {"max_iterations": PAPER_ITERATIONS},
             "keep_going": True, "seeds": [PAPER_SEED]},
            {"planner": "rrt", "label": DEFAULT_LABEL, "budget": {"time_limit": DEFAULT_TIME_LIMIT},
             "seeds": seeds},
        ],
        "outputs": {"paths": True, "figures": figures},
    }  # fmt: skip
    return config_from_dict(doc, "reproduce")


def run_folder(data: Mapping[str, Any], key: str) -> str:
    """Where a run of the ``reproduce`` config writes its path file: ``<map>/<set>/<leaf>/path.json``."""
    leaf = "paper" if data["planner"]["label"] == PAPER_LABEL else f"seed-{data['seed']}"
    return f"{data['map']['label']}/{data['primitives']['label']}/{leaf}/path.json"


def _legacy(record: dict) -> dict:
    """A sweep record in the layout of ``report.json``'s runs (as before the sweep runner)."""
    spec = record["spec"]
    kind = "paper" if spec["planner"]["label"] == PAPER_LABEL else "default"
    folder = run_folder(spec, record["key"]).rsplit("/", 1)[0]
    failed = record["status"] in ("error", "timeout", "crashed")
    return {
        "map_name": spec["map"]["label"],
        "set_name": spec["primitives"]["label"],
        "kind": kind,
        "seed": spec["seed"],
        "folder": folder,
        "error": record["error"] if failed else None,
        "status": record["status"],
        "found": record["found"],
        "cost": record["cost"],
        "length": record["length"],
        "nodes": record["nodes"],
        "iterations": record["iterations"],
        "time_s": record["timing"]["time_s"],
        "path_file": record["path_file"],
        "valid": record["valid"],
        "min_clearance": record["min_clearance"],
        "problems": record["problems"],
        "figure": record.get("figure"),
    }


def _world(map_name: str):
    from ..world import load_map

    return load_map(map_name)


def _animate(record: dict, out: str) -> dict:
    """Render the animation of one configuration from its path file; never raises."""
    try:
        from ..pathfile import load_plan
        from ..viz import animate_path

        # The file records the robot and goal it was planned with (ROBOT_RADIUS, GOAL_TOLERANCE).
        result = load_plan(FilePath(out) / record["path_file"], _world(record["map_name"]))
        name = f"{record['map_name']}/{record['set_name']}/robot.gif"
        animate_path(result, FilePath(out) / name)
        return {"animation": name, "animation_error": None}
    except Exception as exc:
        return {"animation": None, "animation_error": f"{type(exc).__name__}: {exc}"}


def _progress(total: int, enabled: bool, what: str):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=what, unit="run", file=sys.stderr, leave=True)


def _map_jobs(fn: Callable, items: Sequence, jobs: int, progress, *args) -> list:
    """``[fn(item, *args) for item in items]``, in order, on ``jobs`` processes (stopped on any error)."""
    results: list = [None] * len(items)
    executor = Serial() if jobs <= 1 else LocalPool(jobs)
    order = {id(item): i for i, item in enumerate(items)}
    with executor:
        for item, result in executor.imap_unordered(fn, list(items), *args):
            if isinstance(result, BaseException):
                raise result
            results[order[id(item)]] = result
            if progress is not None:
                progress.update()
    return results


def _median(values: Iterable[float | None]) -> float | None:
    kept = [v for v in values if v is not None]
    return statistics.median(kept) if kept else None


def _summary(records: list[dict]) -> dict:
    found = [r for r in records if r.get("found")]
    valid = [r for r in found if r.get("valid")]
    return {
        "runs": len(records),
        "found": len(found),
        "valid": len(valid),
        "median_cost": _median(r["cost"] for r in found),
        "median_nodes": _median(r.get("nodes") for r in records),
        "median_time_s": _median(r.get("time_s") for r in records),
        # (a valid path's clearance is null when it was not finite: a map without obstacles)
        "min_clearance": min(
            (r["min_clearance"] for r in valid if r["min_clearance"] is not None), default=None
        ),
        "errors": [r["error"] for r in records if r.get("error")],
    }


def _fmt(value: float | None, digits: int) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def _markdown(report: dict) -> str:
    s = report["settings"]
    lines = [
        "# The paper's experiments, reproduced",
        "",
        f"`{report['command']}`, mprrt {report['version']}, {report['date']}, {report['machine']}.",
        "",
        f"- **paper settings**: `rrt-faithful` (the paper's Algorithm 1), {s['paper_iterations']} iterations, "
        f"seed {s['paper_seed']}, the whole budget, then the cheapest path into the goal region;",
        f"- **rrt**: the default planner with its defaults, seeds 0 to {s['seeds'] - 1}, stopping at the first path;",
        f"- goal: a disc of radius {s['goal_tolerance']} around the map's goal, which the path must reach; "
        f"robot: a disc of radius {s['robot_radius']}.",
        "",
        "Cost and clearance are medians and minima over the runs that found a path; nodes and time "
        "over all runs. Min clearance is the least distance from the robot's centre to an obstacle "
        "along the continuous motion, as `validate` measures it (it must be at least the radius).",
        "",
    ]
    if report.get("figure_2"):
        lines += [f"Fig. 2, the primitive sets: [{report['figure_2']}]({report['figure_2']})", ""]
    for map_name in report["maps"]:
        lines += [
            f"## {map_name}",
            "",
            "| set | planner | success | median cost | median nodes | median time (s) | min clearance | figure | animation |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for conf in report["configurations"]:
            if conf["map"] != map_name:
                continue
            fig = paper_figure_number(conf["set"])
            label = f"{conf['set']} (Fig. {fig})" if fig else conf["set"]
            for planner, key in (("paper settings", "paper"), (f"rrt, {s['seeds']} seeds", "default")):
                summ = conf[key]
                if summ["errors"]:
                    success = f"error: {summ['errors'][0]}"
                else:
                    success = f"{summ['found']}/{summ['runs']}"
                    if summ["valid"] != summ["found"]:
                        success += f" ({summ['found'] - summ['valid']} invalid)"
                figure = conf.get(f"{key}_figure")
                anim = conf.get("animation") if key == conf.get("animated") else None
                lines.append(
                    f"| {label} | {planner} | {success} | {_fmt(summ['median_cost'], 2)} | "
                    f"{_fmt(summ['median_nodes'], 0)} | {_fmt(summ['median_time_s'], 4)} | "
                    f"{_fmt(summ['min_clearance'], 3)} | {f'[plan]({figure})' if figure else '-'} | "
                    f"{f'[gif]({anim})' if anim else '-'} |"
                )
                label = ""
        lines.append("")
    return "\n".join(lines)


def reproduce(
    out: str | os.PathLike,
    *,
    seeds: int = 5,
    jobs: int | None = None,
    maps: Sequence[str] = PAPER_MAPS,
    sets: Sequence[str] = PAPER_SETS,
    animations: bool = True,
    figures: bool = True,
    progress: bool = False,
    command: str = "mprrt reproduce",
) -> dict:
    """Run the paper's experiment grid and write its figures, animations and report.

    Parameters
    ----------
    out : path-like
        Output folder; ``out/<map>/<set>/{paper,seed-K}/`` get ``path.json`` and ``plan.png``,
        ``out/<map>/<set>/robot.gif`` the configuration's animation (of the paper-settings run
        when it found a path, else of the first default run that did).
    seeds : int
        Default-planner runs per configuration (seeds 0 to ``seeds - 1``).
    jobs : int, optional
        Worker processes; defaults to every core, at most
        :func:`~mprrt.bench.executors.max_jobs`. Results do not depend on it.
    maps, sets : sequence of str
        A subset of the grid.
    animations, figures : bool
        Render them (``False`` only writes path files and the report).
    progress : bool
        Show progress bars on stderr.
    command : str
        The command line recorded in the report.

    Returns
    -------
    dict
        The report (also written to ``out/report.json``; ``out/REPORT.md`` has the tables).
    """
    jobs = _check_arguments(seeds, jobs, maps, sets)
    from .. import __version__

    t0 = time.perf_counter()
    out_dir = FilePath(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    config = reproduce_config(maps, sets, seeds, figures=figures)
    # The sweep runner: runs.jsonl beside the report, so that an interrupted reproduction resumes.
    run_bench(config, out_dir, jobs=jobs, progress=progress, report=False, path_file=run_folder)
    wanted = {spec.key for spec in config.specs()}
    records = [_legacy(r) for k, r in read_runs(out_dir / RUNS_FILE).items() if k in wanted]
    order = {(m, s.upper()): i for i, (m, s) in enumerate((m, s) for m in maps for s in sets)}
    records.sort(key=lambda r: (order[(r["map_name"], r["set_name"])], r["kind"] != "paper", r["seed"]))
    configurations = _configurations(records, maps, sets)
    if animations:
        _animate_configurations(configurations, jobs, progress, out_dir)
    figure_2 = _plot_figure_2(out_dir) if figures else None

    report = {
        "format": "mprrt-reproduce/1",
        "command": command,
        "version": __version__,
        "date": time.strftime("%Y-%m-%d"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}",
        "settings": {
            "paper_planner": "rrt-faithful",
            "paper_iterations": PAPER_ITERATIONS,
            "paper_seed": PAPER_SEED,
            "default_planner": "rrt",
            "seeds": seeds,
            "goal_tolerance": GOAL_TOLERANCE,
            "robot_radius": ROBOT_RADIUS,
            "jobs": jobs,
        },
        "maps": list(maps),
        "sets": [s.upper() for s in sets],
        "figure_2": figure_2,
        "configurations": configurations,
        "wall_time_s": time.perf_counter() - t0,
    }
    atomic_write_text(out_dir / "report.json", json.dumps(report, indent=1, allow_nan=False) + "\n")
    atomic_write_text(out_dir / "REPORT.md", _markdown(report) + "\n")
    return report


def _check_arguments(seeds: int, jobs: int | None, maps: Sequence[str], sets: Sequence[str]) -> int:
    """Refuse a bad seed count, worker count or grid; return the worker count (default every core)."""
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise InvalidInputError(f"seeds must be a positive integer, got {seeds!r}")
    if jobs is None:
        jobs = os.cpu_count() or 1
    check_jobs(jobs)  # at most max_jobs(); the pools start no more workers than they have runs
    if isinstance(maps, str) or isinstance(sets, str):
        raise InvalidInputError("maps and sets must be sequences of names, not one string")
    if not maps or not sets:
        raise InvalidInputError(
            f"nothing to reproduce: {'maps' if not maps else 'sets'} is empty; name at least one "
            f"(maps: {', '.join(PAPER_MAPS)}; sets: {', '.join(PAPER_SETS)})"
        )
    from ..primitives import BUILTIN_SETS
    from ..world import BUILTIN_MAPS

    for name in maps:
        if name not in BUILTIN_MAPS:
            raise InvalidInputError(f"unknown map {name!r}; the paper's maps are {', '.join(PAPER_MAPS)}")
    for name in sets:
        if name.upper() not in BUILTIN_SETS:
            raise InvalidInputError(
                f"unknown primitive set {name!r}; built-in sets are {', '.join(BUILTIN_SETS)}"
            )
    return jobs


def _configurations(records: list[dict], maps: Sequence[str], sets: Sequence[str]) -> list[dict]:
    """Per map and set: the paper-settings and default runs, their summaries, and the run to animate."""
    configurations = []
    for m in maps:
        for s in sets:
            s = s.upper()
            mine = [r for r in records if r["map_name"] == m and r["set_name"] == s]
            paper = [r for r in mine if r["kind"] == "paper"]
            default = [r for r in mine if r["kind"] == "default"]
            conf = {
                "map": m,
                "set": s,
                "paper": _summary(paper),
                "default": _summary(default),
                "paper_figure": paper[0].get("figure"),
                "default_figure": default[0].get("figure"),
                "runs": mine,
            }
            chosen = next((r for r in paper + default if r.get("found")), None)
            conf["animated"] = None if chosen is None else chosen["kind"]
            conf["animated_run"] = None if chosen is None else chosen["folder"]
            configurations.append(conf)
    return configurations


def _animate_configurations(configurations: list[dict], jobs: int, progress: bool, out_dir: FilePath) -> None:
    """Render each configuration's animation (of its chosen run), adding what was written to it."""
    todo = [c for c in configurations if c["animated_run"]]
    chosen_records = [next(r for r in c["runs"] if r["folder"] == c["animated_run"]) for c in todo]
    bar = _progress(len(todo), progress, "animating")
    rendered = _map_jobs(_animate, chosen_records, jobs, bar, str(out_dir))
    if bar is not None:
        bar.close()
    for conf, anim in zip(todo, rendered, strict=True):
        conf.update(anim)


def _plot_figure_2(out_dir: FilePath) -> str:
    """The paper's Fig. 2: the car-like sets on top, the turtlebot-like ones below (FIG1 is Fig. 1's)."""
    from ..primitives import builtin_set
    from ..viz import plot_primitive_sets

    fig2 = [builtin_set(s) for s in PAPER_SETS if s != "FIG1"]
    plot_primitive_sets(fig2, out_dir / "fig2_primitive_sets.png", ncols=4)
    return "fig2_primitive_sets.png"
