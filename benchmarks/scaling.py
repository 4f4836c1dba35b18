"""How planning time and memory grow with the map: perfect mazes whose side doubles, and a real maze.

Maps: perfect mazes (:func:`mazes.perfect_maze`) of 6 m cells, 24 to 384 m across (the side
doubling each step), corner cell to opposite corner cell, CAR1 and the default robot; one
maze per seed 0..N-1. Then ``maze512-32-9.map`` (MovingAI) at 0.25 m a cell, a 128 m maze, over
its first N scenarios of bucket 80 and above that hold the robot, with the start heading free,
and again, for the lattice planners, from a start heading drawn for each scenario (uniform, seeded
by its index), as Smac is always given one. Planners:

- ``rrt``: time to its first path (the wall time of :func:`mprrt.plan`) and success rate;
- ``lattice``: its wall time, the cost-to-go bound built inside it (a fresh bound per instance:
  a new maze or a new goal), with that bound's seconds apart. Its cost is each instance's
  reference optimum, computed (in a run of its own) whenever an anytime planner is asked for;
- ``lattice-eps3``: the lattice with ``epsilon=3``, anytime (ARA*-style), skipped with a note
  when the planner does not take the option; time to its first path, cost after each
  ``--at`` time, the ε it reached and when it reached ε = 1;
- ``sst``, ``ao-rrt``: time to the first path and cost after each ``--at`` time, read off the
  cost trace of one run of the largest ``--at`` per instance;
- ``sst-seed``, ``ao-rrt-seed``: the same with ``lattice_seed=True``, the tree started from the
  anytime lattice's first path (:mod:`mprrt.planning.seeding`), its time inside the run's.

Costs are divided by the instance's lattice cost (the lattice on CAR1, not lattice aligned, is
an upper bound of the optimum: a ratio a little below 1 is possible). Stochastic planners use
the instance index as seed. Compiling is excluded (:func:`mprrt.warmup` first) and so is the
collision index (built by ``Problem.prepare(heuristic_cell=None)`` before the clock, its
seconds in the per-map table); the anytime planners' traces, like the lattice's time, include
building the cost-to-go bound. Every path found goes through :func:`mprrt.validate`: one that
fails counts as a failure and is reported. Times are medians over the instances that found a
path; costs, medians over all (infinite before a path: "-" when most have none yet). Each (map,
planner) runs in a fresh process, so that its peak resident memory is its own. Last, for each
planner, the least-squares exponent k of time ∝ area^k over the perfect mazes.

Usage: python benchmarks/scaling.py [--sizes 24,48,96,192,384] [--seeds 10] [--scenarios 10]
                                    [--planners rrt,lattice,lattice-eps3,sst,ao-rrt,sst-seed,ao-rrt-seed]
                                    [--at 1,5,20] [--time-limit 60] [--json PATH]
                                    [--figure PATH] [--quick]

``--quick`` is sizes 24,48, 2 seeds and 2 scenarios, ``--at 0.5,1``: about a minute. The full
run is over an hour, most of it the anytime planners' 20 s per instance. ``--scenarios 0`` leaves
the MovingAI maze out.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import statistics
import subprocess
import sys
import time
import traceback

import numpy as np

import mprrt
from mazes import MAZE_CELL, load_movingai_maze, movingai_maze_problems, perfect_maze

CELL = 6.0  # maze corridor width, metres: CAR1 turns round with room to spare
SET = "CAR1"
EPSILON = 3.0
PLANNERS = ("rrt", "lattice", "lattice-eps3", "sst", "ao-rrt", "sst-seed", "ao-rrt-seed")
ANYTIME = ("lattice-eps3", "sst", "ao-rrt", "sst-seed", "ao-rrt-seed")  # costs against the lattice's
# The planner each benchmark name runs (the warmup name too), and the options it adds.
RUNS = {"lattice-eps3": ("lattice", {"epsilon": EPSILON}), "sst-seed": ("sst", {"lattice_seed": True}),
        "ao-rrt-seed": ("ao-rrt", {"lattice_seed": True})}  # fmt: skip
MOVINGAI_SIDE = 512 * MAZE_CELL


# ---------------------------------------------------------------- the worker: one (map, planner)


def _instances(group: dict):
    """``(label, problem, index seconds)`` of a map group, each built when its turn comes (one
    maze at a time in memory), its collision index ready; the seconds are None for a world whose
    index was built for an earlier instance."""
    pset = mprrt.builtin_set(SET)
    if group["kind"] == "perfect":
        for seed in range(group["count"]):
            world = perfect_maze(group["size"], seed, cell=CELL)
            problem = mprrt.Problem(world, pset, world.start, world.goal)
            yield f"seed {seed}", problem, problem.prepare(heuristic_cell=None)["index_s"]
        return
    # Checking the scenarios' starts and goals builds the index: build it first, timed, on a
    # problem with the same robot and set (hence margin) anywhere in the map.
    world = load_movingai_maze()
    robot = mprrt.Robot.disc(mprrt.robot.DEFAULT_ROBOT_RADIUS)
    centre = [0.5 * MOVINGAI_SIDE, 0.5 * MOVINGAI_SIDE]
    index_s = mprrt.Problem(world, pset, [*centre, 0.0], centre, robot=robot).prepare(heuristic_cell=None)
    for n, (label, problem) in enumerate(movingai_maze_problems(group["count"], pset, robot, world)):
        if group.get("heading") is not None:  # the scenario's start, at a given heading
            # MovingAI scenarios have no heading: each gets one of its own, drawn from its index,
            # so that no heading the maze's axis-aligned corridors favour is chosen for it.
            start = [*problem.start[:2], float(np.random.default_rng(n).uniform(0.0, 2.0 * math.pi))]
            problem = mprrt.Problem(world, pset, start, problem.goal, robot=robot)
        problem.prepare(heuristic_cell=None)  # finds the index built
        yield label, problem, index_s["index_s"] if n == 0 else None


def _run_one(problem: mprrt.Problem, planner: str, k: int, job: dict) -> dict:
    """One timed plan; the collision index and the compiled kernels are ready before it."""
    name, extra = RUNS.get(planner, (planner, {}))
    if planner == "rrt":
        call = {"seed": k, "time_limit": job["time_limit"]}
    elif planner == "lattice":
        call = {"time_limit": job["time_limit"]}
    elif name == "lattice":
        call = {"time_limit": job["t_any"]}
    else:
        call = {"seed": k, "time_limit": job["t_any"]}
    call.update(extra)
    # The bound is per goal and the MovingAI scenarios share a world: drop any left from the last
    # instance, so that every run builds its own inside its time.
    problem.world.heuristics.clear()
    t0 = time.perf_counter()
    result = mprrt.plan(problem, name, **call)
    wall = time.perf_counter() - t0
    out = {"wall_s": wall, "status": result.status.value, "iterations": result.stats.iterations,
           "termination": None if result.termination is None else result.termination.value}  # fmt: skip
    details = result.stats.details
    for key in ("heuristic_s", "epsilon", "optimal_s"):
        if key in details:
            out[key] = float(details[key])
    out["found"] = result.found
    out["valid"] = False
    out["problems"] = []
    if result.found:
        report = mprrt.validate(result)
        out["valid"] = bool(report.ok)
        out["problems"] = list(report.problems[:3])
        out["cost"] = result.path.cost
    trace = result.trace
    if trace is not None and len(trace):
        out["trace"] = {"time_s": trace.times.tolist(), "cost": trace.costs.tolist()}
    elif result.found:  # a planner without a trace: its one path, at the end of the run
        out["trace"] = {"time_s": [result.stats.time_s], "cost": [result.path.cost]}
    return out


def worker(job: dict) -> dict:
    """Plan every instance of ``job["group"]`` with ``job["planner"]``; the raw numbers and the
    process's peak resident memory."""
    planner = job["planner"]
    name, extra = RUNS.get(planner, (planner, {}))
    warmup_s = mprrt.warmup(name, *(["lattice"] if extra.get("lattice_seed") else []))
    baseline = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    runs = []
    for k, (label, problem, index_s) in enumerate(_instances(job["group"])):
        row = {"instance": label, "k": k, "index_s": index_s, "walls": len(problem.world.walls)}
        try:
            row.update(_run_one(problem, planner, k, job))
        except mprrt.InvalidInputError as exc:  # e.g. a lattice grid too fine for the map
            row.update(found=False, valid=False, error=str(exc))
        runs.append(row)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux
    return {"warmup_s": warmup_s, "baseline_mib": baseline, "peak_mib": peak, "runs": runs}


# ---------------------------------------------------------------- the parent: run, sum up, print


def spawn(job: dict, timeout: float) -> dict:
    """Run one job in a fresh interpreter; its result, or ``{"error": ...}``."""
    try:
        out = subprocess.run([sys.executable, __file__, "--worker", json.dumps(job)], capture_output=True,
                             text=True, timeout=timeout)  # fmt: skip
    except subprocess.TimeoutExpired:
        return {"error": f"no answer in {timeout:.0f} s"}
    lines = out.stdout.strip().splitlines()
    if out.returncode != 0 or not lines:
        tail = (out.stderr.strip().splitlines() or ["(no output)"])[-1]
        return {"error": f"exit {out.returncode}: {tail}", "stderr": out.stderr}
    return json.loads(lines[-1])


def _median(values) -> float:
    values = list(values)
    return float(statistics.median(values)) if values else math.nan


def _cost_at(run: dict, t: float) -> float:
    trace = run.get("trace")
    if not run.get("valid") or not trace:
        return math.inf
    k = int(np.searchsorted(trace["time_s"], t, side="right"))
    return trace["cost"][k - 1] if k else math.inf


def summarise(planner: str, out: dict, reference: dict | None, at: list[float]) -> dict:
    """One row of the table from a worker's output; ``reference`` maps an instance to its lattice
    cost."""
    runs = out["runs"]
    ok = [r for r in runs if r.get("valid")]
    row = {
        "instances": len(runs),
        "found": len(ok),
        "invalid": [r["instance"] for r in runs if r.get("found") and not r.get("valid")],
        "errors": sorted({r["error"] for r in runs if "error" in r}),
        "n_errors": sum("error" in r for r in runs),
        "peak_mib": out["peak_mib"],
        "baseline_mib": out["baseline_mib"],
    }
    if planner in ("rrt", "lattice"):
        row["first_s"] = _median(r["wall_s"] for r in ok)
    else:
        row["first_s"] = _median(r["trace"]["time_s"][0] for r in ok)
    row["heuristic_s"] = _median(r["heuristic_s"] for r in runs if "heuristic_s" in r)
    row["ratios"] = {}
    if planner in ANYTIME and reference:
        for t in at:
            ratios = [_cost_at(r, t) / reference[r["instance"]] for r in runs if r["instance"] in reference]
            row["ratios"][str(t)] = _median(ratios)
    row["epsilon"] = _median(r["epsilon"] for r in ok if "epsilon" in r)
    row["optimal_s"] = _median(r["optimal_s"] for r in ok if "optimal_s" in r)
    return row


def _fmt(value: float, digits: int = 3) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}f}"


def exponent(points: list[tuple[float, float]]) -> float:
    """Least-squares slope of log(time) against log(area)."""
    if len(points) < 2:
        return math.nan
    area, seconds = np.log(np.array(points)).T
    return float(np.polyfit(area, seconds, 1)[0])


def _marker(group: dict) -> str:
    """A star for the MovingAI maze with a free start heading, a diamond from a given one."""
    return "*" if group.get("heading") is None else "D"


def figure(groups: list[dict], rows: dict, planners: list[str], path: str) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.5, 4.5))
    ax = fig.add_subplot()
    for n, planner in enumerate(planners):
        colour = f"C{n}"
        pts = [(g["area"], rows[g["name"], planner]["first_s"]) for g in groups
               if g["kind"] == "perfect" and (g["name"], planner) in rows]  # fmt: skip
        pts = [(a, s) for a, s in pts if math.isfinite(s)]
        if pts:
            ax.plot(*zip(*pts, strict=True), "o-", color=colour, label=planner)
        for g in groups:
            if g["kind"] == "movingai" and (g["name"], planner) in rows:
                s = rows[g["name"], planner]["first_s"]
                if math.isfinite(s):
                    ax.plot(
                        [g["area"]], [s], _marker(g), color=colour, markersize=10, markeredgecolor="black"
                    )
    for g in groups:
        if g["kind"] == "movingai":  # one legend entry for each group's markers
            ax.plot(
                [], [], _marker(g), color="white", markersize=10, markeredgecolor="black", label=g["name"]
            )
    ax.set(xscale="log", yscale="log", xlabel="map area, m²", ylabel="median time to first path, s",
           title=f"Time to a first path ({SET}): perfect mazes of {CELL:g} m cells (lines)")  # fmt: skip
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100, facecolor="white")


def _jsonable(value):
    """NaN and infinity as null: strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="24,48,96,192,384", help="perfect maze sides, metres")
    ap.add_argument("--seeds", type=int, default=10, help="mazes per size (maze and planner seeds 0..N-1)")
    ap.add_argument("--scenarios", type=int, help="MovingAI maze scenarios (default: --seeds; 0: none)")
    ap.add_argument("--planners", default=",".join(PLANNERS))
    ap.add_argument("--at", default="1,5,20", help="seconds at which the anytime planners' costs are read")
    ap.add_argument("--time-limit", type=float, default=60.0, help="seconds for rrt and lattice")
    ap.add_argument("--json", help="write the raw per-run numbers here")
    ap.add_argument("--figure", help="write a log-log PNG of time against area here")
    ap.add_argument("--quick", action="store_true", help="sizes 24,48, 2 seeds, --at 0.5,1")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        try:
            print(json.dumps(worker(json.loads(args.worker))))
        except Exception:
            traceback.print_exc()
            sys.exit(1)
        return
    if args.quick:
        args.sizes, args.seeds, args.at, args.scenarios = "24,48", 2, "0.5,1", 2
    scenarios = args.seeds if args.scenarios is None else args.scenarios
    at = [float(t) for t in args.at.split(",")]
    t_any = max(at)
    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    unknown = sorted(set(planners) - set(PLANNERS))
    if unknown:
        ap.error(f"unknown planner(s) {', '.join(unknown)}; choose from {', '.join(PLANNERS)}")
    notes = []
    if "lattice-eps3" in planners:
        try:
            mprrt.planning.make_planner("lattice", epsilon=EPSILON)
        except mprrt.InvalidInputError as exc:
            planners.remove("lattice-eps3")
            notes.append(f"lattice-eps3 skipped: {exc}")
            print(f"note: {notes[-1]}", file=sys.stderr)
    # The lattice's cost is every anytime planner's yardstick: run it even when not asked for.
    reference_only = "lattice" not in planners and any(p in ANYTIME for p in planners)
    jobs = (["lattice"] if reference_only else []) + planners

    groups = []
    for size in (float(s) for s in args.sizes.split(",")):
        side = round(size / CELL) * CELL
        groups.append({"kind": "perfect", "size": size, "count": args.seeds, "name": f"maze{side:g}",
                       "side": side, "area": side * side, "cells": f"{round(size / CELL)}²"})  # fmt: skip
    if scenarios > 0:
        groups.append({"kind": "movingai", "count": scenarios, "name": f"maze512 ({MOVINGAI_SIDE:g} m)",
                       "side": MOVINGAI_SIDE, "area": MOVINGAI_SIDE**2, "cells": "512² grid"})  # fmt: skip
        # The same scenarios from a given start heading, as Smac is asked: one root, not one per
        # heading bin (the lattices only).
        given = [p for p in planners if p.startswith("lattice")]
        if given:
            groups.append({**groups[-1], "name": f"maze512 ({MOVINGAI_SIDE:g} m), given heading",
                           "heading": "drawn", "planners": given})  # fmt: skip

    t_start = time.perf_counter()
    raw, rows = [], {}
    for g in groups:
        reference = None
        for planner in [p for p in jobs if p in g.get("planners", jobs)]:
            budget = t_any if planner in ANYTIME else args.time_limit
            job = {"group": {k: g[k] for k in ("kind", "size", "count", "heading") if k in g}, "planner": planner,
                   "time_limit": args.time_limit, "t_any": t_any}  # fmt: skip
            t0 = time.perf_counter()
            out = spawn(job, timeout=g["count"] * (1.5 * budget + 120) + 300)
            print(f"{g['name']} {planner}: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
            raw.append({"map": g["name"], "planner": planner, **out})
            if "error" in out:
                notes.append(f"{g['name']} {planner}: worker failed: {out['error']}")
                tail = "\n".join(out.get("stderr", "").strip().splitlines()[-8:])  # the traceback's end
                print(f"!! {notes[-1]}\n{tail}", file=sys.stderr)
                continue
            if out["warmup_s"] > 2.0:  # compiled, not loaded from the cache: numba's memory counts
                notes.append(f"{g['name']} {planner}: the worker compiled the core ({out['warmup_s']:.0f} s): "
                             "its peak MiB includes compiling")  # fmt: skip
            if planner == "lattice":
                reference = {r["instance"]: r["cost"] for r in out["runs"] if r.get("valid")}
            for r in out["runs"]:
                if r.get("found") and not r.get("valid"):
                    notes.append(f"!! INVALID PATH: {g['name']} {r['instance']} {planner}: {r['problems']}")
                    print(notes[-1], file=sys.stderr)
            g.setdefault("index_s", []).extend(r["index_s"] for r in out["runs"] if r["index_s"] is not None)
            g["walls"] = out["runs"][0]["walls"] if out["runs"] else 0
            if planner in planners:
                rows[g["name"], planner] = summarise(planner, out, reference, at)
        if reference_only and reference is not None:
            g["lattice_found"] = len(reference)

    # The maps.
    print(f"# scaling: {SET}, default robot; {args.seeds} seeds a size, {scenarios} MovingAI scenarios; "
          f"rrt and lattice limit {args.time_limit:g} s, anytime {t_any:g} s; "
          f"{time.perf_counter() - t_start:.0f} s in all\n")  # fmt: skip
    print("| map | side m | area m² | cells | walls | instances | collision index s (median) |")
    print("|---|---|---|---|---|---|---|")
    for g in groups:
        print(f"| {g['name']} | {g['side']:g} | {g['area']:,.0f} | {g['cells']} | {g.get('walls', '-')} | "
              f"{g['count']} | {_fmt(_median(g.get('index_s', [])))} |")  # fmt: skip

    # The runs.
    head = ["map", "side m", "area m²", "planner", "instances", "found", "first path s (median)",
            "heuristic s", *(f"cost / lattice @{t:g} s" for t in at), "ε reached", "ε = 1 at s",
            "peak MiB"]  # fmt: skip
    print("\n| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for g in groups:
        for planner in g.get("planners", planners):
            row = rows.get((g["name"], planner))
            if row is None:
                print(f"| {g['name']} | {g['side']:g} | {g['area']:,.0f} | {planner} | worker failed |")
                continue
            found = f"{row['found']}/{row['instances']}"
            if row["invalid"]:
                found += f" ({len(row['invalid'])} INVALID)"
            if row["errors"]:
                found += f" ({row['n_errors']} refused)"
            ratios = [_fmt(row["ratios"].get(str(t), math.nan), 2) for t in at]
            eps = _fmt(row["epsilon"], 2) if planner == "lattice-eps3" else "-"
            opt = _fmt(row["optimal_s"], 2) if planner == "lattice-eps3" else "-"
            cells = [g["name"], f"{g['side']:g}", f"{g['area']:,.0f}", planner, str(row["instances"]), found,
                     _fmt(row["first_s"]), _fmt(row["heuristic_s"]), *ratios, eps, opt,
                     f"{row['peak_mib']:.0f}"]  # fmt: skip
            print("| " + " | ".join(cells) + " |")

    # The exponents, over the perfect mazes.
    perfect = [g for g in groups if g["kind"] == "perfect"]
    print("\ntime ∝ area^k, least squares over the perfect mazes with a success:\n")
    print("| quantity | k | sizes used |")
    print("|---|---|---|")
    series = {
        f"{p}: first path" if p != "lattice" else "lattice: whole search": ("first_s", p) for p in planners
    }
    if "lattice" in planners:
        series["lattice: heuristic alone"] = ("heuristic_s", "lattice")
    exponents = {}
    for label, (key, planner) in series.items():
        pts = [(g["area"], rows[g["name"], planner][key]) for g in perfect if (g["name"], planner) in rows]
        pts = [(a, s) for a, s in pts if math.isfinite(s) and s > 0]
        exponents[label] = exponent(pts)
        used = ", ".join(f"{math.sqrt(a):g}" for a, _ in pts) or "-"
        print(f"| {label} | {_fmt(exponents[label], 2)} | {used} |")
    index_pts = [(g["area"], _median(g["index_s"])) for g in perfect if g.get("index_s")]
    exponents["collision index"] = exponent(index_pts)
    print(f"| collision index | {_fmt(exponents['collision index'], 2)} | "
          f"{', '.join(f'{math.sqrt(a):g}' for a, _ in index_pts) or '-'} |")  # fmt: skip

    baselines = [r["baseline_mib"] for r in rows.values()]
    if baselines:
        print(f"\npeak MiB is the worker's whole process; after imports and warmup, before any map, it "
              f"was {min(baselines):.0f} to {max(baselines):.0f} MiB")  # fmt: skip
    if reference_only:
        print("lattice (not asked for) was run for the reference costs only")
    for g in groups:
        for planner in g.get("planners", planners):
            row = rows.get((g["name"], planner))
            for err in row["errors"] if row else []:
                notes.append(f"{g['name']} {planner}: {err}")
    if notes:
        print("\n" + "\n".join(f"- {n}" for n in notes))

    if args.figure:
        figure(groups, rows, planners, args.figure)
        print(f"\n-> {args.figure}")
    if args.json:
        report = {"args": vars(args), "at": at, "planners": planners, "maps": groups, "raw": raw,
                  "rows": [{"map": m, "planner": p, **r} for (m, p), r in rows.items()],
                  "exponents": exponents, "notes": notes}  # fmt: skip
        with open(args.json, "w") as f:
            json.dump(_jsonable(report), f, indent=1)
        print(f"-> {args.json}")


if __name__ == "__main__":
    main()
