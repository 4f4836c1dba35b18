"""``mprrt reproduce``: the paper's whole experiment in one command.

For both mazes and all eight built-in sets it plans once with the paper's settings
(``rrt-faithful``, 6000 iterations, seed 42, the whole budget) and once per seed with the default
``rrt``; writes every path file, figure and one animation per configuration; checks every path
file with :func:`mprrt.validate_document`; and writes ``report.json`` and ``REPORT.md``.

Runs are independent and seeded, so the results do not depend on how many processes share the
work; only the timings do.
"""

from __future__ import annotations

import functools
import json
import math
import multiprocessing
import multiprocessing.connection
import os
import platform
import signal
import statistics
import sys
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path as FilePath

from .._atomic import atomic_write_text, remove_temporaries
from ..errors import InvalidInputError
from .paper import PAPER_ITERATIONS, PAPER_MAPS, PAPER_SEED, PAPER_SETS, paper_figure_number

__all__ = ["RunSpec", "reproduce"]

ROBOT_RADIUS = 0.5
GOAL_TOLERANCE = 0.5


@dataclass(frozen=True)
class RunSpec:
    """One planning run of the grid."""

    map_name: str
    set_name: str
    kind: str  # "paper" or "default"
    seed: int

    @property
    def folder(self) -> str:
        leaf = "paper" if self.kind == "paper" else f"seed-{self.seed}"
        return f"{self.map_name}/{self.set_name}/{leaf}"


@functools.cache
def _world(map_name: str):
    from ..world import load_map

    return load_map(map_name)


def _problem(map_name: str, set_name: str):
    from ..planning import Goal, Problem
    from ..primitives import builtin_set
    from ..robot import Robot

    world = _world(map_name)
    goal = Goal(world.goal[:2], GOAL_TOLERANCE)
    return world, Problem(world, builtin_set(set_name), world.start, goal, robot=Robot.disc(ROBOT_RADIUS))


def _run(spec: RunSpec, out: str, figure: bool) -> dict:
    """Plan one run, write its path file (and figure), check the file; never raises."""
    record = {**asdict(spec), "folder": spec.folder, "error": None}
    try:
        from ..pathfile import path_document, write_path_file
        from ..planning import plan
        from ..validate import validate_document

        world, problem = _problem(spec.map_name, spec.set_name)
        if spec.kind == "paper":
            result = plan(
                problem, "rrt-faithful", max_iterations=PAPER_ITERATIONS, seed=spec.seed, keep_going=True
            )
        else:
            result = plan(problem, "rrt", seed=spec.seed)
        folder = FilePath(out) / spec.folder
        doc = path_document(result, map_label=spec.map_name)
        write_path_file(doc, folder / "path.json")
        record.update(
            status=result.status.value,
            found=result.found,
            cost=doc["cost"],
            length=doc["length"],
            nodes=result.stats.nodes,
            iterations=result.stats.iterations,
            time_s=result.stats.time_s,
            path_file=f"{spec.folder}/path.json",
            valid=None,
            min_clearance=None,
            problems=[],
            figure=None,
        )
        if result.found:
            report = validate_document(doc, world)
            clearance = report.min_clearance if math.isfinite(report.min_clearance) else None
            record.update(valid=report.ok, min_clearance=clearance, problems=list(report.problems))
        if figure:
            from ..viz import plot_plan

            plot_plan(result, folder / "plan.png")
            record["figure"] = f"{spec.folder}/plan.png"
    except Exception as exc:  # a failed configuration is reported, not fatal
        record.update(error=f"{type(exc).__name__}: {exc}", found=False, status="error")
    return record


def _animate(record: dict, out: str) -> dict:
    """Render the animation of one configuration from its path file; never raises."""
    try:
        from ..pathfile import path_from_document, read_path_file
        from ..viz import animate_path

        world, problem = _problem(record["map_name"], record["set_name"])
        path = path_from_document(read_path_file(FilePath(out) / record["path_file"]))
        name = f"{record['map_name']}/{record['set_name']}/robot.gif"
        animate_path(path, FilePath(out) / name, world=world, robot=problem.robot, goal=problem.goal)
        return {"animation": name, "animation_error": None}
    except Exception as exc:
        return {"animation": None, "animation_error": f"{type(exc).__name__}: {exc}"}


def _progress(total: int, enabled: bool, what: str):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=what, unit="run", file=sys.stderr, leave=True)


# --- worker processes ---------------------------------------------------------------------------
#
# Ctrl-C reaches the whole process group, workers included; only the parent acts on it. It stops
# the pool and then each worker with SIGTERM, on which a worker removes the temporary files of the
# writes under way and exits at once.

_STOP_GRACE_S = 2.0  # how long a worker may take to see its SIGTERM before it is killed


def _on_sigterm(signum: int, frame) -> None:
    # Exit here and now: an exception raised from a signal handler can land anywhere, in a
    # weakref callback that swallows it, say, or in the pool's worker loop, which reports it and
    # takes the next run.
    remove_temporaries()
    os._exit(128 + signum)


def _worker_init() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _on_sigterm)


class _TrackingContext:
    """A multiprocessing context that keeps the processes it starts: the pool's workers.

    ProcessPoolExecutor starts its workers through ``mp_context.Process`` and has no public way
    to stop them (before Python 3.14); this records them so that :func:`_stop_workers` can.
    """

    def __init__(self) -> None:
        self._base = multiprocessing.get_context()
        self.processes: list = []

    def __getattr__(self, name: str):
        return getattr(self._base, name)

    def Process(self, *args, **kwargs):  # multiprocessing's name
        process = self._base.Process(*args, **kwargs)
        self.processes.append(process)
        return process


def _stop_workers(pool: ProcessPoolExecutor, processes: list) -> None:
    """Cancel what has not started, stop the workers (SIGTERM, then SIGKILL), wait until gone."""
    # A second Ctrl-C must not cut this short and leave workers behind.
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if in_main else None
    try:
        pool.shutdown(wait=False, cancel_futures=True)
        alive = [p for p in processes if p.pid is not None]  # those started
        for process in alive:
            process.terminate()
        deadline = time.monotonic() + _STOP_GRACE_S
        while alive and time.monotonic() < deadline:
            ended = multiprocessing.connection.wait(
                [p.sentinel for p in alive], timeout=deadline - time.monotonic()
            )
            alive = [p for p in alive if p.sentinel not in ended]
        for process in alive:
            process.kill()
        if alive:  # (waiting on no sentinels would wait for ever)
            multiprocessing.connection.wait([p.sentinel for p in alive])
        pool.shutdown(wait=True)  # the pool's own thread sees its workers gone and ends
    finally:
        if in_main:
            signal.signal(signal.SIGINT, previous)


def _map_jobs(fn: Callable, items: Sequence, jobs: int, progress, *args) -> list:
    """``[fn(item, *args) for item in items]``, in order, on ``jobs`` processes.

    If anything goes wrong here, Ctrl-C included, the workers are stopped before it propagates:
    none is left running, and none leaves a temporary file behind.
    """
    results: list = [None] * len(items)
    if jobs <= 1:
        for i, item in enumerate(items):
            results[i] = fn(item, *args)
            if progress is not None:
                progress.update()
        return results
    context = _TrackingContext()
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=_worker_init)
    try:
        futures = {pool.submit(fn, item, *args): i for i, item in enumerate(items)}
        for future in as_completed(futures):
            results[futures[future]] = future.result()
            if progress is not None:
                progress.update()
        pool.shutdown()
    except BaseException:
        _stop_workers(pool, context.processes)
        raise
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
        "min_clearance": min((r["min_clearance"] for r in valid), default=None),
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
        Worker processes; defaults to every core. Results do not depend on it.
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
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise InvalidInputError(f"seeds must be a positive integer, got {seeds!r}")
    if jobs is None:
        jobs = os.cpu_count() or 1
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise InvalidInputError(f"jobs must be a positive integer, got {jobs!r}")
    if isinstance(maps, str) or isinstance(sets, str):
        raise InvalidInputError("maps and sets must be sequences of names, not one string")
    if not maps or not sets:
        raise InvalidInputError(
            f"nothing to reproduce: {'maps' if not maps else 'sets'} is empty; name at least one "
            f"(maps: {', '.join(PAPER_MAPS)}; sets: {', '.join(PAPER_SETS)})"
        )
    from ..primitives import BUILTIN_SETS, builtin_set
    from ..world import BUILTIN_MAPS

    for name in maps:
        if name not in BUILTIN_MAPS:
            raise InvalidInputError(f"unknown map {name!r}; the paper's maps are {', '.join(PAPER_MAPS)}")
    for name in sets:
        if name.upper() not in BUILTIN_SETS:
            raise InvalidInputError(
                f"unknown primitive set {name!r}; built-in sets are {', '.join(BUILTIN_SETS)}"
            )
    from .. import __version__, warmup

    # Once here, not in every worker: forked workers inherit the compiled core. Only the kernels of
    # the two planners the grid runs (rrt-faithful shares rrt's).
    warmup("rrt-faithful", "rrt")
    for m in maps:  # and the maps' collision indexes, so that no run's time includes building one
        for s in sets:
            try:
                _, problem = _problem(m, s.upper())
                problem.prepare(heuristic_cell=None)
            except Exception:  # the run itself reports it, in its table row
                pass
    t0 = time.perf_counter()
    out_dir = FilePath(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    specs = [
        RunSpec(m, s.upper(), kind, seed)
        for m in maps
        for s in sets
        for kind, seed in [("paper", PAPER_SEED), *(("default", k) for k in range(seeds))]
    ]
    bar = _progress(len(specs), progress, "planning")
    records = _map_jobs(_run, specs, jobs, bar, str(out_dir), figures)
    if bar is not None:
        bar.close()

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

    if animations:
        todo = [c for c in configurations if c["animated_run"]]
        chosen_records = [next(r for r in c["runs"] if r["folder"] == c["animated_run"]) for c in todo]
        bar = _progress(len(todo), progress, "animating")
        rendered = _map_jobs(_animate, chosen_records, jobs, bar, str(out_dir))
        if bar is not None:
            bar.close()
        for conf, anim in zip(todo, rendered, strict=True):
            conf.update(anim)

    figure_2 = None
    if figures:
        from ..viz import plot_primitive_sets

        # Fig. 2: the car-like sets on top, the turtlebot-like ones below (FIG1 is Fig. 1's).
        fig2 = [builtin_set(s) for s in PAPER_SETS if s != "FIG1"]
        plot_primitive_sets(fig2, out_dir / "fig2_primitive_sets.png", ncols=4)
        figure_2 = "fig2_primitive_sets.png"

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
