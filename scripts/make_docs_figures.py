"""Regenerate the README's images under docs/ (run from the repository root).

Usage: python scripts/make_docs_figures.py [paper|maps|bench]   (all three without an argument)
"""

from __future__ import annotations

import sys

import mprrt
from mprrt.viz import animate_growth, animate_path, plot_plan, plot_primitive_sets

MAPS = "tests/data/maps"


def real_maps() -> None:
    """The gallery's real maps: the nav2 depot (ROS map_server) and a MovingAI maze scenario."""
    depot = mprrt.load_map(f"{MAPS}/depot.yaml")
    problem = mprrt.Problem(
        depot, mprrt.builtin_set("TURTLE2"), [1.0, 1.2], [28.9, 14.0], robot=mprrt.Robot.disc(0.3)
    )
    result = mprrt.plan(problem, "lattice", cell_size=0.1)
    assert result.found and mprrt.validate(result).ok
    plot_plan(result, "docs/depot_TURTLE2_lattice.png", size=(8, 4.6), dpi=100)
    maze = mprrt.load_map(f"{MAPS}/maze512-32-9.map", resolution=0.25)
    scenario = mprrt.load_scenarios(f"{MAPS}/maze512-32-9.map.scen")[801]
    problem = mprrt.Problem(
        maze, mprrt.builtin_set("CAR1"), scenario.start_point(maze), scenario.goal_point(maze)
    )
    result = mprrt.plan(problem, "lattice")
    assert result.found and mprrt.validate(result).ok
    plot_plan(result, "docs/maze512_CAR1_lattice.png", size=(5, 5), dpi=90)


def paper() -> None:
    world = mprrt.load_map("maze_small")
    problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    result = mprrt.plan(problem, seed=0)
    plot_plan(result, "docs/plan_maze_small_CAR1.png", size=(6, 6), dpi=100)
    small = {"size": (4, 4), "dpi": 75}
    animate_path(result, "docs/robot_maze_small_CAR1.gif", max_frames=150, **small)
    sets = [mprrt.builtin_set(name) for name in mprrt.BUILTIN_SETS]
    plot_primitive_sets(sets, "docs/primitive_sets.png", ncols=4, dpi=80)

    large = mprrt.load_map("maze_large")
    turtle = mprrt.Problem(large, mprrt.builtin_set("TURTLE3"), large.start, large.goal)
    turtle_result = mprrt.plan(turtle, seed=0)
    animate_growth(turtle_result, "docs/growth_maze_large_TURTLE3.gif", max_frames=120, **small)
    paper = mprrt.Problem(large, mprrt.builtin_set("CAR2"), large.start, large.goal)
    paper_result = mprrt.plan(paper, "rrt-faithful", seed=42, keep_going=True)
    plot_plan(paper_result, "docs/paper_maze_large_CAR2.png", size=(5, 5), dpi=90)


def bench() -> None:
    """The README's report figure: the example sweep's cost against time on maze_large, CAR1."""
    import shutil
    import tempfile

    from mprrt.bench import load_config, run_bench

    with tempfile.TemporaryDirectory() as out:
        run_bench(load_config("examples/bench_paper.yaml"), out, progress=True)
        shutil.copy(f"{out}/figures/maze_large-CAR1-cost.png", "docs/bench_maze_large_CAR1_cost.png")


def main() -> None:
    which = sys.argv[1:] or ["paper", "maps", "bench"]
    if "paper" in which:
        paper()
    if "maps" in which:
        real_maps()
    if "bench" in which:
        bench()


if __name__ == "__main__":
    main()
