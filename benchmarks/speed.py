"""Speed of mprrt's compiled core, side by side with a naive version and with OMPL, in one run.

Usage::

    python benchmarks/speed.py                 # the full table (about 10 minutes with OMPL)
    python benchmarks/speed.py --seeds 5 --quick

Prints Markdown: the machine, compile and command-line times, time to a first path on every
paper maze and built-in set (median over seeds) next to OMPL's control-based RRT over the same
primitives and its geometric RRT with Dubins curves, iteration rates up to a million iterations
with peak memory, the speed-up over a naive pure-Python version of the same algorithm, and the
issue's targets with the measured ratios. OMPL comes from ``pip install '.[ompl]'``; without it
those columns say so. Every figure is measured here, in this run, on this machine.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.baselines import naive, ompl_rrt  # noqa: E402

import mprrt  # noqa: E402

MAPS = ["maze_small", "maze_large"]
OMPL_SETS = ["CAR1", "CAR2", "CAR4"]
OMPL_TIME_LIMIT = 10.0


def machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        cpu = next(
            line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")
        )
    except (OSError, StopIteration):
        pass
    import numba
    import shapely

    ompl_version = "not installed"
    if ompl_rrt.available():
        from importlib.metadata import version

        ompl_version = version("ompl")
    return (
        f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}, "
        f"numba {numba.__version__}, shapely {shapely.__version__}, OMPL {ompl_version}"
    )


def run_python(code: str, env: dict) -> tuple[float, str]:
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return time.perf_counter() - t0, out.stdout.strip()


def compile_and_cli() -> list[str]:
    """Cold and warm compile, and the command line's wall time with a cold and a warm cache."""
    lines = ["## Compile time and the command line", ""]
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as out:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        code = "import mprrt; print(mprrt.warmup('rrt'))"
        _, cold_rrt = run_python(code, env)
        code = "import mprrt; print(mprrt.warmup())"
        _, cold = run_python(code, env)  # rrt's kernels are cached by now: this adds the others
        _, warm = run_python(code, env)
        with tempfile.TemporaryDirectory() as cache2:
            env2 = {**os.environ, "NUMBA_CACHE_DIR": cache2}
            argv = ["plan", "--map", "maze_large", "--primitives", "CAR1", "--no-figure", "--out", out]
            script = Path(sys.executable).with_name("mprrt")  # the console script users run
            cli = [str(script), *argv] if script.exists() else [sys.executable, "-m", "mprrt.cli", *argv]
            t0 = time.perf_counter()
            subprocess.run(cli, env=env2, capture_output=True, check=True)
            cli_cold = time.perf_counter() - t0
            warm_runs = []
            for _ in range(5):
                t0 = time.perf_counter()
                subprocess.run(cli, env=env2, capture_output=True, check=True)
                warm_runs.append(time.perf_counter() - t0)
    lines += [
        "| what | seconds |",
        "|---|---|",
        f"| `mprrt.warmup('rrt')`, empty cache (the default planner's kernels) | {float(cold_rrt):.2f} |",
        f"| `mprrt.warmup()` after that (the four other planners' kernels) | {float(cold):.2f} |",
        f"| `mprrt.warmup()`, warm cache (loads them) | {float(warm):.2f} |",
        f"| `mprrt plan --map maze_large --primitives CAR1 --no-figure`, cold cache, wall | {cli_cold:.2f} |",
        f"| the same, warm cache, wall, median of 5 (Python start-up included) | {statistics.median(warm_runs):.2f} |",
        "",
    ]
    return lines


def first_paths(seeds: int, with_ompl: bool) -> tuple[list[str], dict]:
    """Median time to a first path per maze and set: mprrt, OMPL oc.RRT and og.RRT (Dubins)."""
    lines = [
        f"## Time to a first path (median over {seeds} seeds, seconds)",
        "",
        "mprrt: `rrt` with its defaults, planning time as reported (compile and the map's one-off "
        "collision index excluded, like OMPL's `setup()`). OMPL: time limit "
        f"{OMPL_TIME_LIMIT:g} s, unsolved runs count as the limit; the ratio is OMPL's median "
        "over mprrt's.",
        "",
        "| map | set | mprrt | found | OMPL oc.RRT | found | ratio | OMPL og.RRT Dubins | found | ratio |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    results = {}
    for map_name in MAPS:
        world = mprrt.load_map(map_name)
        for set_name in mprrt.BUILTIN_SETS:
            pset = mprrt.builtin_set(set_name)
            problem = mprrt.Problem(world, pset, world.start, world.goal)
            mprrt.plan(problem, seed=0, max_iterations=10)  # builds the map's collision index
            runs = [mprrt.plan(problem, seed=s) for s in range(seeds)]
            ours = statistics.median(r.stats.time_s for r in runs)
            row = {"mprrt": ours, "found": sum(r.found for r in runs)}
            cells = [f"{ours:.4f}", f"{row['found']}/{seeds}"]
            for key, fn in (("oc", ompl_rrt.ompl_control_rrt), ("og", ompl_rrt.ompl_geometric_dubins)):
                if not (with_ompl and set_name in OMPL_SETS):
                    cells += ["-", "-", "-"]
                    continue
                out = [
                    fn(world, pset, world.start, world.goal, time_limit=OMPL_TIME_LIMIT, seed=s)
                    for s in range(seeds)
                ]
                times = [o["time_s"] if o["solved"] else OMPL_TIME_LIMIT for o in out]
                row[key] = statistics.median(times)
                cells += [
                    f"{row[key]:.3f}",
                    f"{sum(o['solved'] for o in out)}/{seeds}",
                    f"{row[key] / ours:.0f}x",
                ]
            results[(map_name, set_name)] = row
            lines.append(f"| {map_name} | {set_name} | " + " | ".join(cells) + " |")
            print(lines[-1], file=sys.stderr, flush=True)
    if not with_ompl:
        lines += ["", f"OMPL columns skipped: {ompl_rrt.OMPL_STATUS}."]
    return [*lines, ""], results


def iteration_rates(sizes: list[int]) -> tuple[list[str], dict]:
    """Iterations per second without stopping at the goal, maze_large with CAR1, and peak memory."""
    world = mprrt.load_map("maze_large")
    problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    mprrt.plan(problem, seed=0, max_iterations=10)
    lines = [
        "## Iteration rate on maze_large with CAR1 (`--keep-going`, seed 0)",
        "",
        "Peak memory is what numpy allocated during the run (tracemalloc), the whole tree included.",
        "",
        "| iterations | nodes | seconds | microseconds per iteration | iterations per second | peak memory (MB) |",
        "|---|---|---|---|---|---|",
    ]
    rates = {}
    for n in sizes:
        tracemalloc.start()
        t0 = time.perf_counter()
        result = mprrt.plan(problem, seed=0, max_iterations=n, keep_going=True)
        seconds = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1] / 1e6
        tracemalloc.stop()
        us = seconds / n * 1e6
        rates[n] = (us, peak)
        lines.append(
            f"| {n:,} | {result.stats.nodes:,} | {seconds:.3f} | {us:.2f} | {n / seconds:,.0f} | {peak:.0f} |"
        )
        print(lines[-1], file=sys.stderr, flush=True)
    return [*lines, ""], rates


def naive_speedup(sets: list[str]) -> tuple[list[str], dict]:
    """6000 iterations without stopping: the naive pure-Python version against the compiled one."""
    lines = [
        "## Against a naive pure-Python version (6000 iterations, no stop at the goal, seed 0)",
        "",
        "Naive: the paper's Algorithm 1 in plain Python, a linear nearest-node scan and a shapely "
        "distance call per sample per obstacle, every wall segment an obstacle as in the paper's "
        "code (`benchmarks/baselines/naive.py`); also with each wall polyline as one shapely "
        "geometry, a faster naive variant. mprrt: `rrt-faithful`, the same algorithm.",
        "",
        "| map | set | naive (s) | naive, one geometry per wall (s) | mprrt rrt-faithful (s) | speed-up | speed-up over the faster naive |",
        "|---|---|---|---|---|---|---|",
    ]
    ratios = {}
    for map_name in MAPS:
        world = mprrt.load_map(map_name)
        for set_name in sets:
            pset = mprrt.builtin_set(set_name)
            problem = mprrt.Problem(world, pset, world.start, world.goal)
            mprrt.plan(problem, "rrt-faithful", seed=0, max_iterations=10)
            ours = statistics.median(
                mprrt.plan(problem, "rrt-faithful", seed=0, keep_going=True).stats.time_s for _ in range(5)
            )
            slow = naive.naive_rrt(
                world, pset, world.start, world.goal, max_iterations=6000, seed=0, stop_at_goal=False
            )
            fast = naive.naive_rrt(
                world,
                pset,
                world.start,
                world.goal,
                max_iterations=6000,
                seed=0,
                stop_at_goal=False,
                per_segment=False,
            )
            ratios[(map_name, set_name)] = (slow["time_s"] / ours, fast["time_s"] / ours)
            lines.append(
                f"| {map_name} | {set_name} | {slow['time_s']:.2f} | {fast['time_s']:.2f} | {ours:.4f} | "
                f"{slow['time_s'] / ours:,.0f}x | {fast['time_s'] / ours:,.0f}x |"
            )
            print(lines[-1], file=sys.stderr, flush=True)
    return [*lines, ""], ratios


def targets(first: dict, rates: dict, speedups: dict, with_ompl: bool) -> list[str]:
    lines = ["## Targets", "", "| target | measured | met |", "|---|---|---|"]

    def add(what: str, measured: str, ok: bool) -> None:
        lines.append(f"| {what} | {measured} | {'yes' if ok else 'no'} |")

    if with_ompl:
        for (map_name, set_name), row in first.items():
            if "oc" in row:
                add(f"{map_name} {set_name}: at most 1/10 of OMPL oc.RRT", f"{row['oc'] / row['mprrt']:.0f}x faster",
                    row["mprrt"] <= row["oc"] / 10)  # fmt: skip
                add(f"{map_name} {set_name}: below og.RRT Dubins", f"{row['og'] / row['mprrt']:.0f}x faster",
                    row["mprrt"] < row["og"])  # fmt: skip
    worst = min(r[0] for r in speedups.values())
    add(
        "6000 iterations at least 1000x faster than the naive version",
        f"{worst:,.0f}x at the least",
        worst >= 1000,
    )
    if 100_000 in rates:
        add(
            "at most 2 microseconds per iteration at 10^5", f"{rates[100_000][0]:.2f}", rates[100_000][0] <= 2
        )
    if 1_000_000 in rates:
        add(
            "at most 3 microseconds per iteration at 10^6",
            f"{rates[1_000_000][0]:.2f}",
            rates[1_000_000][0] <= 3,
        )
        add(
            "peak memory of a 10^6-node run under 300 MB",
            f"{rates[1_000_000][1]:.0f} MB",
            rates[1_000_000][1] < 300,
        )
    return [*lines, ""]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20, help="seeds for the first-path medians (default 20)")
    ap.add_argument("--quick", action="store_true", help="up to 10^5 iterations, CAR1 only against naive")
    ap.add_argument("--no-ompl", action="store_true", help="skip OMPL even when installed")
    args = ap.parse_args()
    with_ompl = ompl_rrt.available() and not args.no_ompl
    compile_s = mprrt.warmup()
    out = ["# mprrt speed", "", f"Machine: {machine()}. Run on {time.strftime('%Y-%m-%d')}.", ""]
    out += [f"Compiling in this process took {compile_s:.1f} s before anything was timed.", ""]
    out += compile_and_cli()
    first_lines, first = first_paths(args.seeds, with_ompl)
    rate_lines, rates = iteration_rates([10**4, 10**5] if args.quick else [10**4, 10**5, 10**6])
    naive_lines, speedups = naive_speedup(["CAR1"] if args.quick else OMPL_SETS)
    out += first_lines + rate_lines + naive_lines + targets(first, rates, speedups, with_ompl)
    print("\n".join(out))


if __name__ == "__main__":
    main()
