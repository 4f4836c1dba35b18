"""The cost of a polygon footprint: a rectangle against discs, per iteration, on maze_large.

Each robot runs ``rrt`` with ``keep_going`` for a fixed number of iterations (so every run does
the same amount of work, whatever it finds) from the map's start, over several seeds, and the
table gives the time per iteration and the collision checks per iteration, as ratios to the
paper's disc of 0.5 m measured side by side in the same run. The rectangle is 0.6 x 1.2 m
(reach 0.67 m, inscribed radius 0.3 m); the disc of 0.67 m is its circumscribed disc, the one
a disc-only planner would have to use.

The target of the footprint check is at most 2x the disc's cost per iteration: the circumscribed
and inscribed discs decide most samples, and only samples near an obstacle test the
footprint's boundary points. Every path found is checked with :func:`mprrt.validate`.

Usage: python benchmarks/footprint.py [--iterations 20000] [--seeds 3] [--set CAR1]
"""

from __future__ import annotations

import argparse
import statistics
import time

import mprrt
from mprrt import Problem, Robot, builtin_set, load_map, plan, validate

RECT = [[-0.6, -0.3], [0.6, -0.3], [0.6, 0.3], [-0.6, 0.3]]


def robots() -> dict[str, Robot]:
    rect = Robot.polygon(RECT)
    return {
        "disc 0.5 m (paper)": Robot.disc(0.5),
        f"disc {rect.reach:.2f} m (circumscribed)": Robot.disc(rect.reach),
        "rectangle 0.6 x 1.2 m": rect,
    }


def run(robot: Robot, set_name: str, iterations: int, seeds: int) -> dict:
    world = load_map("maze_large")
    problem = Problem(world, builtin_set(set_name), world.start, world.goal, robot=robot)
    problem.prepare()
    per_iter, checks, found, valid = [], [], 0, 0
    for seed in range(seeds):
        t0 = time.perf_counter()
        result = plan(problem, "rrt", seed=seed, max_iterations=iterations, keep_going=True)
        seconds = time.perf_counter() - t0
        per_iter.append(seconds / max(result.stats.iterations, 1))
        checks.append(result.stats.collision_checks / max(result.stats.iterations, 1))
        if result.found:
            found += 1
            valid += validate(result).ok
    return {
        "us_per_iter": 1e6 * statistics.median(per_iter),
        "checks_per_iter": statistics.median(checks),
        "found": found,
        "valid": valid,
        "margin": problem.margin,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=20000)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--set", default="CAR1")
    args = parser.parse_args()
    mprrt.warmup("rrt")
    rows = {name: run(robot, args.set, args.iterations, args.seeds) for name, robot in robots().items()}
    base = rows["disc 0.5 m (paper)"]
    print(f"## maze_large, {args.set}, rrt --keep-going, {args.iterations} iterations x {args.seeds} seeds\n")
    print("| robot | reference margin (m) | us / iteration | ratio | checks / iteration | found | valid |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for name, r in rows.items():
        print(f"| {name} | {r['margin']:.3f} | {r['us_per_iter']:.2f} | {r['us_per_iter'] / base['us_per_iter']:.2f} "
              f"| {r['checks_per_iter']:.2f} | {r['found']}/{args.seeds} | {r['valid']}/{r['found']} |")  # fmt: skip


if __name__ == "__main__":
    main()
