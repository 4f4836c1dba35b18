"""How budgets end runs on large mazes: the old fixed iteration default against a time limit.

Generates perfect mazes (one path between any two cells, by a seeded depth-first carve) from
30 m to 96 m across and plans corner to corner with ``rrt``:

- with ``max_iterations=50_000``, the iteration default ``rrt`` had before a time limit alone
  became the whole budget;
- with only ``time_limit`` (60 s by default), as ``mprrt plan --time-limit 60`` now runs.

Every path found passes :func:`mprrt.validate`. Prints a markdown table:

    python benchmarks/budgets.py [--sizes 30,48,96] [--seeds 3] [--time-limit 60]
"""

from __future__ import annotations

import argparse
import time

import mprrt
from mazes import perfect_maze
from mprrt.world import World

CELL = 4.0  # corridor width, metres: room for CAR1 (turning radius 1, robot radius 0.5) to turn round


def run(world: World, **budget) -> tuple[str, int, float, str]:
    problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    t0 = time.perf_counter()
    result = mprrt.plan(problem, "rrt", seed=budget.pop("seed"), **budget)
    elapsed = time.perf_counter() - t0
    if result.found:
        assert mprrt.validate(result).ok
    return result.status.value, result.stats.iterations, elapsed, result.termination.value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="30,48,96", help="maze sizes in metres, comma-separated")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--time-limit", type=float, default=60.0)
    args = parser.parse_args()
    mprrt.warmup("rrt")
    print("| maze | seed | budget | status | termination | iterations | seconds |")
    print("|---|---|---|---|---|---|---|")
    for size in (float(s) for s in args.sizes.split(",")):
        world = perfect_maze(size, cell=CELL)
        # The collision index is built once per map, as for every planner, and kept by the world.
        mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal).prepare(heuristic_cell=None)
        for seed in range(args.seeds):
            for label, budget in (
                ("50,000 iterations", {"max_iterations": 50_000}),
                (f"{args.time_limit:g} s", {"time_limit": args.time_limit}),
            ):
                status, iterations, seconds, why = run(world, seed=seed, **budget)
                print(
                    f"| {world.name} | {seed} | {label} | {status} | {why} | {iterations:,} | {seconds:.2f} |"
                )


if __name__ == "__main__":
    main()
