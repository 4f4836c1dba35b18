"""Time the baselines on the paper's mazes: ``python -m benchmarks.baselines [--seeds 5]``.

Columns: the naive pure-Python RRT for the full iteration budget (seed 0, no stop at the goal),
mprrt's faithful planner on the same budget for reference, then the median time to a first
path over the seeds for mprrt's default planner, OMPL oc.RRT over the primitives and OMPL
og.RRT with Dubins curves (runs without a path count as the time limit; the solved count is
given). Times in seconds.
"""

from __future__ import annotations

import argparse
import statistics

import mprrt

from . import ompl_rrt
from .naive import naive_rrt

MAPS = ["maze_small", "maze_large"]
SETS = ["CAR1", "CAR2", "CAR4"]


def _median(runs: list[dict | None], time_limit: float) -> str:
    if not runs or runs[0] is None:
        return "n/a"
    times = [r["time_s"] if r["found"] else time_limit for r in runs]
    solved = sum(bool(r["found"]) for r in runs)
    return f"{statistics.median(times):.3f} ({solved}/{len(runs)})"


def _mprrt_first_path(world, pset, seed: int, time_limit: float) -> dict:
    problem = mprrt.Problem(world, pset, world.start, mprrt.Goal(world.goal, 0.5))
    result = mprrt.plan(problem, "rrt", seed=seed, time_limit=time_limit)
    return {"found": result.found, "time_s": result.stats.time_s}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.baselines", description=__doc__)
    parser.add_argument("--seeds", type=int, default=5, help="seeds for the first-path medians")
    parser.add_argument("--time-limit", type=float, default=10.0, help="seconds per first-path run")
    parser.add_argument("--iterations", type=int, default=6000, help="naive / faithful budget")
    parser.add_argument("--maps", nargs="+", default=MAPS)
    parser.add_argument("--sets", nargs="+", default=SETS)
    args = parser.parse_args(argv)

    if not ompl_rrt.available():
        print(ompl_rrt.OMPL_STATUS)
    header = (
        f"{'map':<11} {'set':<5} {'naive ' + str(args.iterations) + ' it':>14} "
        f"{'mprrt-faithful':>15} {'mprrt rrt':>15} {'OMPL oc.RRT':>15} {'OMPL og.RRT-Dubins':>19}"
    )
    print(header)
    print("-" * len(header))
    seeds = range(args.seeds)
    for map_name in args.maps:
        world = mprrt.load_map(map_name)
        for set_name in args.sets:
            pset = mprrt.builtin_set(set_name)
            common = {"goal_tolerance": 0.5, "robot_radius": 0.5}
            naive = naive_rrt(
                world,
                pset,
                world.start,
                world.goal,
                max_iterations=args.iterations,
                seed=0,
                stop_at_goal=False,
                **common,
            )
            problem = mprrt.Problem(world, pset, world.start, mprrt.Goal(world.goal, 0.5))
            faithful = mprrt.plan(
                problem, "rrt-faithful", max_iterations=args.iterations, seed=0, keep_going=True
            )
            ours = [_mprrt_first_path(world, pset, s, args.time_limit) for s in seeds]
            control: list[dict | None] = [None]
            dubins: list[dict | None] = [None]
            if ompl_rrt.available():
                limit = {"time_limit": args.time_limit}
                control = [
                    ompl_rrt.ompl_control_rrt(world, pset, world.start, world.goal, seed=s, **common, **limit)
                    for s in seeds
                ]
                dubins = [
                    ompl_rrt.ompl_geometric_dubins(
                        world, pset, world.start, world.goal, seed=s, **common, **limit
                    )
                    for s in seeds
                ]
            naive_cell = f"{naive['time_s']:.2f}" + ("" if naive["found"] else " (no path)")
            faithful_cell = f"{faithful.stats.time_s:.3f}" + ("" if faithful.found else " (no path)")
            print(
                f"{map_name:<11} {set_name:<5} {naive_cell:>14} {faithful_cell:>15} "
                f"{_median(ours, args.time_limit):>15} {_median(control, args.time_limit):>15} "
                f"{_median(dubins, args.time_limit):>19}"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
