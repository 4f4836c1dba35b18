"""Regenerate the README's images under docs/ (run from the repository root)."""

from __future__ import annotations

import mprrt
from mprrt.viz import animate_growth, animate_path, plot_plan, plot_primitive_sets


def main() -> None:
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


if __name__ == "__main__":
    main()
