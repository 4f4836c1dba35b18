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

import numpy as np

import mprrt
from mprrt.world import Wall, World

CELL = 4.0  # corridor width, metres: room for CAR1 (turning radius 1, robot radius 0.5) to turn round
HALF_WIDTH = 0.1


def perfect_maze(size_m: float, seed: int = 0) -> World:
    """A perfect maze of ``CELL``-metre cells filling a square ``size_m`` across."""
    n = round(size_m / CELL)
    rng = np.random.default_rng(seed)
    # east[i, j]: wall between (i, j) and (i + 1, j); north[i, j]: between (i, j) and (i, j + 1).
    east = np.ones((n, n), dtype=bool)
    north = np.ones((n, n), dtype=bool)
    seen = np.zeros((n, n), dtype=bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    while stack:
        i, j = stack[-1]
        options = [(i + di, j + dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
                   if 0 <= i + di < n and 0 <= j + dj < n and not seen[i + di, j + dj]]  # fmt: skip
        if not options:
            stack.pop()
            continue
        a, b = options[rng.integers(len(options))]
        if a != i:
            east[min(a, i), j] = False
        else:
            north[i, min(b, j)] = False
        seen[a, b] = True
        stack.append((a, b))
    side = n * CELL
    walls = [Wall([[0, 0], [side, 0], [side, side], [0, side], [0, 0]], HALF_WIDTH)]
    for i in range(n):
        for j in range(n):
            x, y = i * CELL, j * CELL
            if east[i, j] and i < n - 1:
                walls.append(Wall([[x + CELL, y], [x + CELL, y + CELL]], HALF_WIDTH))
            if north[i, j] and j < n - 1:
                walls.append(Wall([[x, y + CELL], [x + CELL, y + CELL]], HALF_WIDTH))
    centre = CELL / 2
    heading = 0.0 if not east[0, 0] else np.pi / 2  # face the start cell's opening
    return World([0, side, 0, side], walls, name=f"maze{int(side)}", start=[centre, centre, heading],
                 goal=[side - centre, side - centre])  # fmt: skip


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
        world = perfect_maze(size)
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
