"""Planner tests: fixed seeds, success rates over several seeds, every path validated."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mprrt
from helpers import PAPER_SETS, plan_and_validate, problem_for, random_world
from mprrt import Robot, validate_path
from mprrt.planning import Status, Termination

SEEDS = range(5)


@pytest.mark.parametrize("set_name", PAPER_SETS)
@pytest.mark.parametrize("map_name", ["maze_small", "maze_large"])
def test_default_rrt_solves_every_paper_configuration(map_name, set_name, request):
    world = request.getfixturevalue(map_name)
    results = [plan_and_validate(problem_for(world, set_name), seed=s) for s in SEEDS]
    found = sum(r.found for r in results)
    if (map_name, set_name) == ("maze_large", "FIG1"):
        # Radius-2 arcs cannot turn round in the start's corridor: the whole tree is exhausted,
        # which proves no chain of these primitives reaches the goal.
        assert found == 0
        assert all(r.termination is Termination.EXHAUSTED for r in results)
        assert all("blocked" in r.message for r in results)
        assert all(r.stats.iterations < 1000 for r in results)
    else:
        assert found == len(SEEDS)


@pytest.mark.parametrize("set_name", ["CAR2", "CAR4", "TURTLE2", "TURTLE3"])
def test_faithful_rrt_finds_paths_in_the_paper_budget(maze_large, set_name):
    results = [plan_and_validate(problem_for(maze_large, set_name), "rrt-faithful", seed=s) for s in SEEDS]
    assert sum(r.found for r in results) >= 4
    assert all(r.stats.iterations <= 6000 for r in results)


def test_same_seed_same_path_and_different_seeds_differ(maze_small):
    p = problem_for(maze_small, "CAR1")
    a, b, c = (plan_and_validate(p, seed=s) for s in (7, 7, 8))
    assert np.array_equal(a.path.indices, b.path.indices) and np.array_equal(a.tree.poses, b.tree.poses)
    assert not np.array_equal(a.tree.poses[: len(c.tree)], c.tree.poses[: len(a.tree)])


def test_keep_going_returns_a_path_no_worse_than_the_first(maze_small):
    p = problem_for(maze_small, "CAR2")
    for seed in range(3):
        first = plan_and_validate(p, seed=seed)
        best = plan_and_validate(p, seed=seed, keep_going=True, max_iterations=6000)
        assert best.stats.iterations == 6000 and best.path.cost <= first.path.cost + 1e-9
        assert len(best.tree) > len(first.tree)


def test_no_repeated_expansions_and_no_duplicate_poses(maze_small):
    res = plan_and_validate(problem_for(maze_small, "TURTLE3"), seed=0, keep_going=True, max_iterations=3000)
    pairs = set(zip(res.tree.parents[1:].tolist(), res.tree.primitives[1:].tolist(), strict=True))
    assert len(pairs) == len(res.tree) - 1
    keys = {tuple(np.round(p, 6)) for p in res.tree.poses}
    assert len(keys) == len(res.tree)


def test_faithful_repeats_expansions_like_the_paper(maze_small):
    res = plan_and_validate(problem_for(maze_small, "TURTLE3"), "rrt-faithful", seed=0, keep_going=True)
    assert res.stats.iterations == 6000
    pairs = set(zip(res.tree.parents[1:].tolist(), res.tree.primitives[1:].tolist(), strict=True))
    assert len(pairs) < len(res.tree) - 1


def test_every_tree_edge_is_collision_free(maze_small):
    res = plan_and_validate(problem_for(maze_small, "CAR3"), seed=2)
    pset = res.path.primitive_set
    for node in range(1, len(res.tree)):
        edge = mprrt.Path.from_indices(
            res.tree.poses[res.tree.parents[node]], pset, [res.tree.primitives[node]]
        )
        assert validate_path(edge, maze_small, Robot.disc(0.5)).ok


def test_goal_with_heading(maze_small):
    goal = mprrt.Goal([8.0, -8.0], 0.5, yaw=-math.pi / 2, yaw_tolerance=math.radians(20))
    p = mprrt.Problem(maze_small, mprrt.builtin_set("CAR1"), maze_small.start, goal)
    results = [plan_and_validate(p, seed=s) for s in SEEDS]
    assert sum(r.found for r in results) >= 4
    for r in results:
        if r.found:
            assert abs(mprrt.se2.wrap_angle(r.path.end[2] + math.pi / 2)) <= math.radians(20)


def test_start_and_goal_problems_are_statuses(maze_small):
    pset = mprrt.builtin_set("CAR1")
    in_wall = mprrt.Problem(maze_small, pset, [0.0, 5.0, 0.0], maze_small.goal)
    assert mprrt.plan(in_wall).status is Status.INVALID_START
    outside = mprrt.Problem(maze_small, pset, maze_small.start, [30.0, 0.0])
    res = mprrt.plan(outside)
    assert res.status is Status.INVALID_GOAL and "outside the map bounds" in res.message
    near_wall = mprrt.Problem(maze_small, pset, maze_small.start, [4.7, -5.0])  # clearance 0.2 < 0.5
    assert mprrt.plan(near_wall).status is Status.INVALID_GOAL


def test_budgets_are_respected(maze_large):
    p = problem_for(maze_large, "CAR1")
    short = mprrt.plan(p, max_iterations=5)
    assert short.status is Status.NOT_FOUND and short.termination is Termination.ITERATIONS
    assert short.stats.iterations == 5
    res = plan_and_validate(p, time_limit=1e-4, max_iterations=10**6, keep_going=True)
    assert res.termination is Termination.TIME and res.stats.iterations < 10**6


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"max_iterations": 0}, "at least 1"),
        ({"max_iterations": 2.5}, "integer"),
        ({"max_iterations": True}, "integer"),
        ({"time_limit": "2"}, "number of seconds"),
        ({"time_limit": True}, "number of seconds"),
        ({"seed": True}, "non-negative integer"),
        ({"time_limit": -1}, "greater than 0"),
        ({"goal_bias": 1.0}, r"\[0, 1\)"),
        ({"goal_bias": float("nan")}, "finite"),
        ({"seed": -1}, "non-negative integer"),
        ({"seed": 1.5}, "non-negative integer"),
        ({"planner": "rrt*"}, "rrt, rrt-faithful"),
        ({"planner": "rrt-faithful", "goal_bias": 0.2}, "takes no options"),
    ],
)
def test_impossible_parameters_are_clear_errors(maze_small, kwargs, match):
    p = problem_for(maze_small, "CAR1")
    planner = kwargs.pop("planner", "rrt")
    with pytest.raises(mprrt.InvalidInputError, match=match):
        mprrt.plan(p, planner, **kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"robot": 0.5}, "robot must be a mprrt.Robot"),
        ({"robot": mprrt.Robot.disc(1e9)}, "robot radius 1e\\+09 is more than 1000 times the map's extent"),
        ({"start": [0.0, float("nan"), 0.0]}, "start"),
        ({"goal": [1.0]}, "goal must be"),
    ],
)
def test_bad_problem_values(maze_small, kwargs, match):
    args = {"start": maze_small.start, "goal": maze_small.goal, **kwargs}
    with pytest.raises(mprrt.InvalidInputError, match=match):
        mprrt.Problem(maze_small, mprrt.builtin_set("CAR1"), args.pop("start"), args.pop("goal"), **args)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"tolerance": 0.0}, "tolerance"),
        ({"tolerance": -1.0}, "tolerance"),
        ({"yaw": 0.0, "yaw_tolerance": 4.0}, "180 degrees"),
        ({"yaw_tolerance": 0.1}, "needs a goal heading"),
        ({"yaw": float("nan")}, "finite"),
    ],
)
def test_bad_goals(kwargs, match):
    with pytest.raises(mprrt.InvalidInputError, match=match):
        mprrt.Goal([1.0, 1.0], **kwargs)


@pytest.mark.parametrize("set_name", ["CAR1", "CAR2", "CAR3", "TURTLE1", "TURTLE3"])
def test_every_returned_path_validates_in_random_worlds(set_name):
    rng = np.random.default_rng(1234)
    found = 0
    for trial in range(12):
        p = free_problem(rng, random_world(rng), set_name, (0.2, 0.5))
        res = plan_and_validate(p, seed=trial, max_iterations=3000)
        found += res.found
        if res.status is Status.FOUND:
            assert p.goal.contains(res.path.end[None])[0]
    assert found >= 6  # the assertions above ran on real paths


ALL_PLANNERS = ["rrt", "rrt-faithful", "sst", "ao-rrt", "lattice"]


def free_problem(rng, world, set_name, radius_range) -> mprrt.Problem:
    """A problem on ``world`` whose random start and goal are free, so the planner really plans."""
    while True:
        start = np.array([*rng.uniform(1, 11, 2), rng.uniform(-np.pi, np.pi)])
        goal = rng.uniform(1, 11, 2)
        radius = rng.uniform(*radius_range)
        p = mprrt.Problem(world, mprrt.builtin_set(set_name), start, goal, robot=mprrt.Robot.disc(radius))
        if p.check()[0] is None:
            return p


@pytest.mark.parametrize("planner", ALL_PLANNERS)
def test_every_planner_finds_and_validates_paths_in_random_worlds(planner):
    # The property test below checks whatever each example returns, so it would pass if nothing
    # were ever found. Here the worlds and seeds are fixed, every start and goal is free, and at
    # least half the runs must return a path (each validated): 10 to 12 of 16 do, and about 4 of
    # the 16 have no path at all (the lattice exhausts them even with a large budget).
    found = 0
    for trial in range(16):
        rng = np.random.default_rng(1000 + trial)
        p = free_problem(rng, random_world(rng), PAPER_SETS[trial % len(PAPER_SETS)], (0.1, 0.5))
        budget = 20_000 if planner == "lattice" else 3000  # lattice counts expansions, not samples
        res = plan_and_validate(p, planner, seed=trial, max_iterations=budget, keep_going=bool(trial % 2))
        assert res.found == (res.path is not None)
        found += res.found
    assert found >= 8, f"{planner} found a path in only {found} of 16 random worlds"


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    world_seed=st.integers(0, 2**32 - 1),
    set_name=st.sampled_from(PAPER_SETS),
    planner=st.sampled_from(ALL_PLANNERS),
    keep_going=st.booleans(),
)
def test_property_every_returned_path_validates(world_seed, set_name, planner, keep_going):
    # Any world, start and goal (often in collision): whatever comes back is consistent, and any
    # path is valid. That enough paths come back is the fixed-seed test above.
    rng = np.random.default_rng(world_seed)
    world = random_world(rng)
    start = np.array([*rng.uniform(1, 11, 2), rng.uniform(-np.pi, np.pi)])
    goal = rng.uniform(1, 11, 2)
    p = mprrt.Problem(
        world, mprrt.builtin_set(set_name), start, goal, robot=mprrt.Robot.disc(rng.uniform(0.1, 0.5))
    )
    res = plan_and_validate(p, planner, seed=world_seed % 1000, max_iterations=1500, keep_going=keep_going)
    assert res.found == (res.path is not None)
    if p.check()[0] is not None:
        assert res.status.value == p.check()[0]
