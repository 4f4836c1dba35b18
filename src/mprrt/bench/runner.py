"""One run of a sweep: build its problem, plan, validate the path, and return a record.

:func:`run_spec` never raises (Ctrl-C aside): a planner that fails, or a run past its timeout,
is a record with a ``status`` that says so, and the sweep goes on. A record is JSON data, one
line of ``runs.jsonl``::

    key, format, spec                      what was run (spec as in :class:`~mprrt.bench.config.RunSpec`)
    status                                 found | not_found | invalid_start | invalid_goal | timeout | error
    termination                            why the planner stopped (goal, time, iterations, ...)
    found, valid, problems                 a path, and the independent validator's verdict on it
    cost, length, segments, min_clearance  of the path (None without one)
    iterations, nodes, anytime             the planner's counters
    trace                                  {iteration: [...], cost: [...]}: each improvement of an anytime run
    error                                  the exception, for status "error", "timeout" or "crashed"
    message                                the planner's own word on the outcome (why a start is invalid, ...)
    path_file, figure                      with outputs.paths / outputs.figures: the files written
    timing                                 {time_s, first_time_s, trace_time_s, wall_s, prepare_s, overran,
                                            host, pid, finished}

Everything outside ``timing`` depends only on the spec when the budget is iterations (the
seeded planners are deterministic), whichever machine, process or executor runs it: that is
what :func:`deterministic_view` keeps. Times exclude building the problem's collision index and
heuristic, which a worker does once per problem (as OMPL's benchmarks exclude ``setup()``);
``timing.prepare_s`` says what that took.
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import signal
import socket
import threading
import time
from collections.abc import Callable, Mapping
from pathlib import Path as FilePath
from typing import Any

__all__ = ["RECORD_FORMAT", "RunTimeout", "deterministic_view", "run_spec"]

RECORD_FORMAT = "mprrt-bench-run/1"
#: Statuses of runs that did not plan to the end: a sweep can retry them (``--retry-failed``).
FAILED_STATUSES = ("error", "timeout", "crashed")
#: Validator problems kept in a record (the first few say what is wrong).
_MAX_PROBLEMS = 5


class RunTimeout(Exception):
    """Raised inside a run that passed its timeout (by the watchdog's alarm)."""


def deterministic_view(record: Mapping[str, Any]) -> dict:
    """A record without its ``timing``: equal for equal specs under an iteration budget."""
    return {k: v for k, v in record.items() if k != "timing"}


# --- problems, built once per worker -----------------------------------------------------------


@functools.lru_cache(maxsize=2)
def _world(map_json: str):
    from ..world import load_map

    desc = json.loads(map_json)
    return load_map(desc["path"] or desc["source"], **desc["options"])


@functools.lru_cache(maxsize=16)
def _primitives(set_json: str, grid_resolution: float | None):
    from ..primitives import check_resolution, rescaled, resolve_primitive_set

    desc = json.loads(set_json)
    pset = resolve_primitive_set(desc["path"] or desc["source"])
    if pset.resolution is not None and grid_resolution is not None:
        if desc["rescale"]:
            return rescaled(pset, grid_resolution)
        check_resolution(pset, grid_resolution, source=desc["source"])
    return pset


@functools.lru_cache(maxsize=4)
def _problem(problem_json: str):
    """The problem and the seconds its one-off index and heuristic took (outside any run's time)."""
    from ..planning import Goal, Problem
    from ..robot import Robot

    d = json.loads(problem_json)
    world = _world(json.dumps(d["map"], sort_keys=True))
    grid_res = None if world.grid is None else world.grid.resolution
    pset = _primitives(json.dumps(d["primitives"], sort_keys=True), grid_res)
    g = d["goal"]
    goal = Goal(g["xy"], g["tolerance"], g["yaw"], g["yaw_tolerance"])
    problem = Problem(
        world, pset, d["start"], goal, robot=Robot.from_dict(d["robot"]),
        reverse_penalty=d["costs"]["reverse_penalty"], gear_change_penalty=d["costs"]["gear_change_penalty"],
    )  # fmt: skip
    t0 = time.perf_counter()
    try:
        problem.prepare()
    except Exception:  # an invalid start, say: the run reports it as its status
        pass
    return problem, time.perf_counter() - t0


def problem_for(data: Mapping[str, Any]):
    """The :class:`~mprrt.Problem` of a run's spec (cached: a worker builds each once)."""
    keys = ("map", "primitives", "start", "goal", "robot", "costs")
    return _problem(json.dumps({k: data[k] for k in keys}, sort_keys=True))


# --- the watchdog ------------------------------------------------------------------------------


@contextlib.contextmanager
def _watchdog(timeout: float, seconds: float):
    """Raise :class:`RunTimeout` (of ``timeout``) in this thread after ``seconds``, where a
    signal can reach it.

    Only the main thread of a process gets signals; elsewhere (a Dask worker's thread) the
    planners' own clock, given the timeout as a time limit, is what stops a run.
    """
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        yield
        return

    def on_alarm(signum, frame):
        raise RunTimeout(f"the run passed its timeout of {timeout:g} s")

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


# --- one run -----------------------------------------------------------------------------------


def _number(value: Any) -> float | None:
    return float(value) if value is not None and math.isfinite(value) else None


def _mprrt_plan(problem, data: Mapping[str, Any], timeout: float) -> dict:
    from ..planning import plan
    from ..planning.registry import REGISTRY

    planner = data["planner"]
    budget = data["budget"]
    time_limit = budget["time_limit"]
    # An iteration budget alone gets the timeout as its clock, so a run cannot go on for ever;
    # when that clock binds, the run is a timeout, not a result.
    clock = time_limit if time_limit is not None else timeout
    result = plan(
        problem, planner["name"], max_iterations=budget["max_iterations"], time_limit=clock,
        seed=data["seed"], keep_going=planner["keep_going"], **planner["options"],
    )  # fmt: skip
    stats = result.stats
    timed_out = time_limit is None and stats.termination is not None and stats.termination.value == "time"
    trace = result.trace
    return {
        "result": result,
        "path": result.path,
        "status": "timeout" if timed_out else result.status.value,
        "termination": None if stats.termination is None else stats.termination.value,
        "message": result.message,
        "iterations": int(stats.iterations),
        "nodes": int(stats.nodes),
        "anytime": REGISTRY[planner["name"]].anytime,
        "time_s": float(stats.time_s),
        "trace": None if trace is None or len(trace) == 0 else trace,
    }


def _path_numbers(path) -> dict:
    return {
        "cost": _number(path.cost),
        "length": _number(path.length),
        "segments": len(path.indices),
    }


def run_spec(data: Mapping[str, Any], timeout: float, paths_dir: str | None = None,
             path_file: Callable[[Mapping[str, Any], str], str] | None = None, figures: bool = False) -> dict:  # fmt: skip
    """Run one spec and return its record (see the module's docstring); never raises.

    Parameters
    ----------
    data : mapping
        A :class:`~mprrt.bench.config.RunSpec`'s ``data``.
    timeout : float
        Wall seconds after which the run stops and is recorded as a timeout.
    paths_dir : str, optional
        Write each run's path file (a run without a path gets one too: it records the status)
        under this folder.
    path_file : callable, optional
        ``path_file(data, key)`` names that file relative to ``paths_dir``; default
        ``paths/<key>.json``.
    figures : bool
        With ``paths_dir``: also draw the plan (map, tree, path) beside each path file, as
        ``plan.png`` or ``<key>.png``.
    """
    record = blank_record(data)
    key = record["key"]
    timing = record["timing"]
    t0 = time.perf_counter()
    try:
        # The planner's own clock stops it at the timeout; the alarm is for one that does not look.
        with _watchdog(timeout, 1.5 * timeout + 0.5):
            problem, prepare_s = problem_for(data)
            timing["prepare_s"] = prepare_s
            from .planners import is_ompl

            if is_ompl(data["planner"]["name"]):
                from .ompl_planners import solve_ompl

                outcome = solve_ompl(problem, data, timeout)
            else:
                outcome = _mprrt_plan(problem, data, timeout)
            record.update(
                status=outcome["status"], termination=outcome["termination"],
                iterations=outcome["iterations"], nodes=outcome["nodes"], anytime=outcome["anytime"],
            )  # fmt: skip
            record["message"] = outcome.get("message") or None
            timing["time_s"] = outcome["time_s"]
            path = outcome["path"]
            trace = outcome["trace"]
            if path is not None:
                record.update(found=True, **_path_numbers(path))
                timing["first_time_s"] = float(trace.times[0]) if trace is not None else outcome["time_s"]
                _validate(record, problem, path, outcome.get("result"))
            if paths_dir is not None and outcome.get("result") is not None:
                record["path_file"], record["figure"] = _write_path(
                    outcome["result"], data, key, paths_dir, path_file, figures)  # fmt: skip
            if trace is not None:
                record["trace"] = {"iteration": [int(i) for i in trace.iterations],
                                   "cost": [float(c) for c in trace.costs]}  # fmt: skip
                timing["trace_time_s"] = [float(t) for t in trace.times]
    except RunTimeout as exc:
        record.update(status="timeout", found=False, error=str(exc), cost=None, length=None, segments=None)
    except Exception as exc:  # a failed run is a record, not the sweep's end
        record.update(
            status="error", found=False, error=error_text(exc), cost=None, length=None, segments=None
        )
    wall = time.perf_counter() - t0
    limit = data["budget"]["time_limit"]
    timing.update(
        wall_s=wall,
        # Far past its budget: a planner that does not honour its clock, or a validation that
        # takes longer than the planning.
        overran=bool(limit is not None and timing["time_s"] is not None and timing["time_s"] > 1.5 * limit + 1.0),
        host=socket.gethostname(), pid=os.getpid(), finished=time.strftime("%Y-%m-%dT%H:%M:%S"),
    )  # fmt: skip
    return record


def error_text(exc: BaseException) -> str:
    """An exception as a record's ``error``: its type and message, at most 2000 characters."""
    return f"{type(exc).__name__}: {exc}"[:2000]


def blank_record(data: Mapping[str, Any]) -> dict:
    """The record of a run of ``data`` before it runs: status ``error``, nothing measured yet."""
    from .config import spec_key

    return {
        "key": spec_key(data), "format": RECORD_FORMAT, "spec": dict(data), "status": "error",
        "termination": None, "found": False, "valid": None, "problems": [], "cost": None, "length": None,
        "segments": None, "min_clearance": None, "iterations": None, "nodes": None, "anytime": None,
        "trace": None, "error": None, "message": None, "path_file": None, "figure": None,
        "timing": {"time_s": None, "first_time_s": None, "trace_time_s": None, "prepare_s": None,
                   "wall_s": None, "overran": False, "host": None, "pid": None, "finished": None},
    }  # fmt: skip


def _validate(record: dict, problem, path, result) -> None:
    from ..validate import validate, validate_path

    if result is not None:
        report = validate(result)
    else:  # another library's path: it must start where the problem does, and reach its goal
        start = problem.start[:2] if problem.start_heading_free else problem.start
        report = validate_path(path, problem.world, problem.robot, goal=problem.goal, start=start)
    record["valid"] = bool(report.ok)
    record["problems"] = list(report.problems[:_MAX_PROBLEMS])
    record["min_clearance"] = _number(report.min_clearance)


def _write_path(result, data: Mapping[str, Any], key: str, paths_dir: str, path_file, figure: bool):
    """Write the run's path file (and its figure): their names relative to ``paths_dir``."""
    from ..pathfile import path_document, write_path_file

    name = path_file(data, key) if path_file is not None else f"paths/{key}.json"
    doc = path_document(result, map_label=data["map"]["source"], map_options=data["map"]["options"] or None)
    target = FilePath(paths_dir) / name
    figure_name = None
    if figure:
        from ..viz import plot_plan

        png = target.with_name("plan.png") if target.name == "path.json" else target.with_suffix(".png")
        plot_plan(result, png)
        figure_name = str(png.relative_to(paths_dir))
    write_path_file(doc, target)
    return name, figure_name
