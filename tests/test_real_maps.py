"""Every planner on the real maps users bring: nav2's ROS maps and MovingAI's benchmark grids.

Each map is read from tests/data/maps as a user would (``mprrt.load_map``), every path found goes
through the independent validator, and each planner must find paths over several seeds.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

import mprrt
from helpers import DATA, plan_and_validate
from mprrt import Problem, Robot, builtin_set

MAPS = DATA / "maps"
PLANNERS = ["rrt", "rrt-faithful", "sst", "ao-rrt", "lattice"]
# Seeds per planner (the lattice is deterministic) and each run's iteration budget, so that a run
# does the same on any machine. The sampling planners' first paths here take at most 231 (rrt),
# 19,864 (rrt-faithful, which misses maze512 at seed 0), about 750 (sst) and 372 (ao-rrt, seed 0
# on maze512; seed 1 takes 32,341) iterations; the lattice expands 82,801 states on maze512.
SEEDS = {"rrt": 3, "rrt-faithful": 3, "sst": 2, "ao-rrt": 2, "lattice": 1}
BUDGETS = {
    "rrt": {"max_iterations": 5000},
    "rrt-faithful": {"max_iterations": 20000},
    "sst": {"max_iterations": 3000},
    "ao-rrt": {"max_iterations": 3000},
    "lattice": {"max_iterations": 500_000},
}


@functools.cache
def problem(name: str) -> Problem:
    """One problem per map, built once and prepared (its collision index and cost-to-go bound
    built before any run, shared by every planner and seed)."""
    p = _problem(name)
    p.prepare()
    return p


def _problem(name: str) -> Problem:
    if name == "depot":
        world = mprrt.load_map(MAPS / "depot.yaml")
        return Problem(world, builtin_set("TURTLE2"), [1.0, 1.2, 0.0], [28.9, 14.0], robot=Robot.disc(0.3))
    if name == "tb3_sandbox":  # unknown cells are obstacles: only the arena inside the walls is free
        world = mprrt.load_map(MAPS / "tb3_sandbox.yaml")
        return Problem(world, builtin_set("TURTLE2"), [-2.0, -0.5, 0.0], [1.8, 0.5], robot=Robot.disc(0.1))
    if name == "arena":
        world = mprrt.load_map(MAPS / "arena.map")
        return Problem(world, builtin_set("TURTLE2"), [20.5, 20.5], [40.5, 35.5], robot=Robot.disc(0.4))
    world = mprrt.load_map(MAPS / "maze512-32-9.map", resolution=0.25)
    scenario = mprrt.load_scenarios(MAPS / "maze512-32-9.map.scen")[320]  # bucket 32, 32.6 m
    return Problem(world, builtin_set("CAR1"), scenario.start_point(world), scenario.goal_point(world))


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("name", ["depot", "tb3_sandbox", "arena", "maze512"])
def test_every_planner_plans_on_every_real_map(name, planner):
    p = problem(name)
    assert p.check() == (None, "")
    found = 0
    for seed in range(SEEDS[planner]):
        result = plan_and_validate(p, planner=planner, seed=seed, **BUDGETS[planner])
        found += result.found
        if result.found:  # on the map's grid: the path really is among its cells
            assert p.world.grid is not None and mprrt.validate(result).min_clearance >= p.robot.radius
    assert found >= max(1, SEEDS[planner] - 1), f"{planner} on {name}: {found} of {SEEDS[planner]}"


def test_the_sandbox_with_unknown_free_opens_the_outside():
    """With unknown cells free, the grey outside of the sandbox becomes free space too."""
    occupied = mprrt.load_map(MAPS / "tb3_sandbox.yaml").grid.occupied
    free = mprrt.load_map(MAPS / "tb3_sandbox.yaml", unknown="free").grid.occupied
    assert free.sum() < 0.05 * occupied.sum()
    assert np.all(free <= occupied)  # only unknown cells changed
