"""Regenerate the README's images under docs/ (run from the repository root)."""

from __future__ import annotations

import mprrt
from mprrt.viz import plot_plan, plot_primitive_sets


def main() -> None:
    world = mprrt.load_map("maze_small")
    problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    plot_plan(world, mprrt.plan(problem, seed=0), "docs/plan_maze_small_CAR1.png", size=(6, 6), dpi=100)
    sets = [mprrt.builtin_set(name) for name in mprrt.BUILTIN_SETS]
    plot_primitive_sets(sets, "docs/primitive_sets.png", ncols=4, dpi=80)


if __name__ == "__main__":
    main()
