"""Planning on real maps: occupancy grids against the same cells given as rectangles.

Three tables, measured side by side in one run:

1. **maze512-32-9.map** (MovingAI, 512 x 512 cells) at a cell size of 0.25 m: a 128 m maze,
   CAR1 and the default robot (a disc of 0.5 m), over scenarios of bucket 80 and above whose
   start and goal cells hold the robot. A scenario's start has no heading, so the planners start
   at any heading they choose. Per scenario: ``rrt``'s time to a first path and success rate
   over the seeds, ``lattice``'s time (the cost-to-go heuristic included), and each path's
   length against the scenario's optimal 8-connected grid length. The maze is planned twice:
   as a grid, and as the rectangles its occupied cells merge into (what users had to do before).
2. **depot.yaml** (ROS map_server, 30 x 15 m at 5 cm), TURTLE2 and a 0.3 m robot, between two
   far-apart free points: ``rrt``'s time to a first path with the map freshly loaded, so the
   collision index is built in the time, as a grid and as its row-merged rectangles.
3. **A 4000 x 4000 ROS map** (a 200 m building at 5 cm, random shelves, written as PGM + YAML):
   the time to load it and build the collision index, and the memory that takes (numpy's
   allocations, traced, and the process's peak), in a fresh process.

Every path found is checked with the independent :func:`mprrt.validate`; a path that fails is
counted as a failure and reported.

Usage: python benchmarks/maps.py [--seeds 5] [--scenarios 10] [--quick]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

import numpy as np

import mprrt
from mazes import MAZE, MAZE_CELL, movingai_maze_scenarios
from mprrt import Problem, Robot, builtin_set, load_map, plan, validate
from mprrt.world import World

DEPOT = MAZE.with_name("depot.yaml")
# Two free points near opposite corners of the depot floor (metres), found once by hand.
DEPOT_START, DEPOT_GOAL = (1.0, 1.2, 0.0), (28.9, 14.0)


def rectangles(world: World) -> World:
    """The world's occupied cells merged into rectangles: runs along each row, then runs of the
    same columns in consecutive rows joined. The same obstacles, as polygons."""
    grid = world.grid
    occ = grid.occupied
    res, (x0, y0) = grid.resolution, grid.origin
    open_runs: dict[tuple[int, int], int] = {}  # (first column, end column) -> first row
    boxes = []
    for r in range(occ.shape[0] + 1):
        runs = set()
        if r < occ.shape[0]:
            row = np.concatenate([[False], occ[r], [False]])
            edges = np.flatnonzero(row[1:] != row[:-1])
            runs = set(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))
        for run in list(open_runs):
            if run not in runs:
                boxes.append((run, open_runs.pop(run), r))
        for run in runs:
            open_runs.setdefault(run, r)
    polygons = [
        [[x0 + c0 * res, y0 + r0 * res], [x0 + c1 * res, y0 + r0 * res],
         [x0 + c1 * res, y0 + r1 * res], [x0 + c0 * res, y0 + r1 * res]]
        for (c0, c1), r0, r1 in boxes
    ]  # fmt: skip
    return World(world.bounds, polygons=polygons, name=f"{world.name} as rectangles")


def run(problem: Problem, planner: str, seed: int, **options) -> tuple[float, mprrt.PlanResult, bool]:
    """Wall seconds of one plan (compiling excluded: warmed up before), the result, and whether
    the path (if any) passed the independent validator."""
    t0 = time.perf_counter()
    result = plan(problem, planner, seed=seed, **options)
    seconds = time.perf_counter() - t0
    ok = result.found and validate(result).ok
    return seconds, result, ok


def median(values: list[float]) -> float:
    return statistics.median(values) if values else float("nan")


def fmt(value: float, digits: int = 3) -> str:
    return "-" if value != value else f"{value:.{digits}f}"


def maze_table(seeds: int, count: int) -> None:
    t0 = time.perf_counter()
    grid_world = load_map(MAZE, resolution=MAZE_CELL)
    load_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    rect_world = rectangles(grid_world)
    rect_s = time.perf_counter() - t0
    robot = Robot.disc(mprrt.robot.DEFAULT_ROBOT_RADIUS)
    pset = builtin_set("CAR1")
    margin = robot.reach + 0.5 * pset.max_step
    t0 = time.perf_counter()
    grid_world.collision_index(margin)
    index_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    rect_world.collision_index(margin)
    rect_index_s = time.perf_counter() - t0

    taken, skipped = movingai_maze_scenarios(grid_world, pset, robot, count)
    # A scenario's start is a point (its heading free): plan from it, not from the problem's pose.
    scenarios = [(k, sc, sc.start_point(grid_world), sc.goal_point(grid_world)) for k, sc, _ in taken]

    print(f"\n## {MAZE.name} at {MAZE_CELL} m a cell (128 x 128 m), CAR1, robot disc {robot.reach} m")
    print(
        f"load {load_s:.3f} s, collision index {index_s:.3f} s (grid); as {len(rect_world.polygons)} "
        f"rectangles: merged in {rect_s:.3f} s, index {rect_index_s:.3f} s"
    )
    print(f"{skipped} scenarios of bucket >= 80 skipped before these: start or goal cell too near a wall\n")
    head = (
        "| scen | bucket | grid optimum m | rrt s | rrt found | rrt length / opt | lattice s | "
        "lattice length / opt | rects: rrt s | rects: lattice s |"
    )
    print(head)
    print("|" + "---|" * 10)
    totals = {"rrt": [], "lattice": [], "rrt_rect": [], "lattice_rect": []}
    for k, sc, start, goal in scenarios:
        opt = sc.optimal_length_on(grid_world)
        cells = {}
        for label, world in (("grid", grid_world), ("rect", rect_world)):
            problem = Problem(world, pset, start, goal, robot=robot)
            times, lengths, found = [], [], 0
            for seed in range(seeds):
                seconds, result, ok = run(problem, "rrt", seed)
                if ok:
                    found += 1
                    times.append(seconds)
                    lengths.append(result.path.length / opt)
            # A new goal each scenario: the lattice builds its heuristic inside the time.
            l_seconds, l_result, l_ok = run(problem, "lattice", 0)
            cells[label] = (median(times), found, median(lengths), l_seconds if l_ok else float("nan"),
                            l_result.path.length / opt if l_ok else float("nan"))  # fmt: skip
        g, r = cells["grid"], cells["rect"]
        totals["rrt"].append(g[0])
        totals["lattice"].append(g[3])
        totals["rrt_rect"].append(r[0])
        totals["lattice_rect"].append(r[3])
        print(
            f"| {k} | {sc.bucket} | {opt:.1f} | {fmt(g[0])} | {g[1]}/{seeds} | {fmt(g[2], 2)} | "
            f"{fmt(g[3])} | {fmt(g[4], 2)} | {fmt(r[0])} | {fmt(r[3])} |"
        )
    ratio_rrt = median(totals["rrt_rect"]) / median(totals["rrt"])
    ratio_lat = median(totals["lattice_rect"]) / median(totals["lattice"])
    print(
        f"\nmedian over scenarios: rrt {fmt(median(totals['rrt']))} s on the grid, "
        f"{fmt(median(totals['rrt_rect']))} s on rectangles ({ratio_rrt:.1f}x); lattice "
        f"{fmt(median(totals['lattice']))} s and {fmt(median(totals['lattice_rect']))} s ({ratio_lat:.1f}x)"
    )


def depot_table(seeds: int) -> None:
    robot = Robot.disc(0.3)
    pset = builtin_set("TURTLE2")
    rows = []
    for label in ("grid", "rectangles"):
        times, found, loads, n_rect = [], 0, [], 0
        for seed in range(seeds):
            t0 = time.perf_counter()
            world = load_map(DEPOT)
            if label == "rectangles":
                world = rectangles(world)
                n_rect = len(world.polygons)
            loads.append(time.perf_counter() - t0)
            problem = Problem(world, pset, DEPOT_START, DEPOT_GOAL, robot=robot)
            seconds, _, ok = run(problem, "rrt", seed)  # a fresh world: the index is built inside
            found += ok
            if ok:
                times.append(seconds)
        rows.append((label, n_rect, median(loads), median(times), found))
    print(
        f"\n## {DEPOT.name} (30 x 15 m at 5 cm), TURTLE2, robot disc 0.3 m, {DEPOT_START[:2]} to {DEPOT_GOAL}"
    )
    print("first rrt path with the collision index built in the time; load or merge time apart\n")
    print("| map as | load s | rrt s (index included) | found |")
    print("|---|---|---|---|")
    for label, n_rect, load_s, plan_s, found in rows:
        name = label if label == "grid" else f"{n_rect} rectangles"
        print(f"| {name} | {load_s:.3f} | {fmt(plan_s, 4)} | {found}/{seeds} |")
    print(f"\nrectangles / grid: {rows[1][3] / rows[0][3]:.0f}x")


_BIG = """
import json, resource, sys, tempfile, time, tracemalloc
from pathlib import Path
import numpy as np
from PIL import Image
from mprrt import load_map
rng = np.random.default_rng(0)
n = 4000
occ = np.zeros((n, n), bool)
occ[:2] = occ[-2:] = True
occ[:, :2] = occ[:, -2:] = True
for _ in range(3000):
    x, y = rng.integers(0, n - 60, 2)
    w, h = rng.integers(4, 60, 2)
    occ[y:y + h, x:x + w] = True
folder = Path(tempfile.mkdtemp())
Image.fromarray(np.where(occ, 0, 254).astype(np.uint8)).save(folder / "big.pgm")
(folder / "big.yaml").write_text(
    "image: big.pgm\\nresolution: 0.05\\norigin: [0, 0, 0]\\nnegate: 0\\n"
    "occupied_thresh: 0.65\\nfree_thresh: 0.25\\n"
)
traced = sys.argv[1] == "traced"
if traced:
    tracemalloc.start()
t0 = time.perf_counter()
world = load_map(folder / "big.yaml")
t1 = time.perf_counter()
world.collision_index(0.325)
t2 = time.perf_counter()
out = {"load_s": t1 - t0, "index_s": t2 - t1}
if traced:
    out["peak_mb"] = tracemalloc.get_traced_memory()[1] / 2**20
out["rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps(out))
import shutil
shutil.rmtree(folder)
"""


def big_table() -> None:
    def child(mode: str) -> dict:
        out = subprocess.run([sys.executable, "-c", _BIG, mode], capture_output=True, text=True, check=True)
        return json.loads(out.stdout)

    timed, traced = child("timed"), child("traced")  # tracing slows allocation: time apart
    print("\n## A 4000 x 4000 ROS map (16M cells: a 200 m building at 5 cm), margin 0.325 m")
    print("| load s | collision index s | total s | peak allocated MB | process peak RSS MB |")
    print("|---|---|---|---|---|")
    total = timed["load_s"] + timed["index_s"]
    print(
        f"| {timed['load_s']:.3f} | {timed['index_s']:.3f} | {total:.3f} | {traced['peak_mb']:.0f} | "
        f"{timed['rss_mb']:.0f} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--scenarios", type=int, default=10)
    parser.add_argument("--quick", action="store_true", help="2 seeds, 3 scenarios")
    args = parser.parse_args()
    if args.quick:
        args.seeds, args.scenarios = 2, 3
    compile_s = mprrt.warmup("rrt", "lattice")
    print(f"compiling (or loading) the core: {compile_s:.1f} s, excluded from every time below")
    maze_table(args.seeds, args.scenarios)
    depot_table(args.seeds)
    big_table()


if __name__ == "__main__":
    main()
