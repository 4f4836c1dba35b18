"""The API the command line is built on: a lattice set on a map, a scenario's problem, a plan
built from a planner object, and a path file read back into the plan it records."""

from __future__ import annotations

import json

import numpy as np
import pytest

import mprrt
from helpers import DATA
from mprrt.planning import Status, make_planner

MAPS = DATA / "maps"
MAZE = MAPS / "maze512-32-9.map"
MAZE_SCEN = MAPS / "maze512-32-9.map.scen"
LATTICE = DATA / "primitives" / "ackermann_0.5m_5cm.json"


def grid_world(resolution: float) -> mprrt.World:
    return mprrt.World(None, grid=mprrt.OccupancyGrid(np.zeros((40, 40), bool), resolution, [0.0, 0.0]))


# --- fit_to_map -----------------------------------------------------------------------------


def test_a_lattice_set_must_meet_the_maps_resolution_or_be_rescaled():
    lattice = mprrt.load_primitive_set(LATTICE)
    assert lattice.resolution == pytest.approx(0.05)
    assert mprrt.fit_to_map(lattice, grid_world(0.05)) is lattice
    with pytest.raises(mprrt.PrimitiveError, match=r"primitives my\.json: lattice resolution 0\.05 .* 0\.1"):
        mprrt.fit_to_map(lattice, grid_world(0.1), source="my.json")
    scaled = mprrt.fit_to_map(lattice, grid_world(0.1), rescale=True)
    assert scaled.resolution == pytest.approx(0.1) and len(scaled) == len(lattice)
    np.testing.assert_allclose(scaled.lengths, 2 * lattice.lengths)


def test_a_set_without_a_resolution_or_a_map_without_a_grid_is_left_alone():
    car = mprrt.builtin_set("CAR1")
    assert mprrt.fit_to_map(car, grid_world(0.1)) is car
    lattice = mprrt.load_primitive_set(LATTICE)
    assert mprrt.fit_to_map(lattice, mprrt.load_map("maze_small"), rescale=True) is lattice


# --- pick_scenario ----------------------------------------------------------------------------


def test_pick_scenario_gives_the_problem_at_its_index():
    world = mprrt.load_map(MAZE, resolution=0.25)
    picked = mprrt.pick_scenario(MAZE_SCEN, 17, world)
    assert picked == mprrt.load_scenarios(MAZE_SCEN)[17]
    assert picked.start_point(world).shape == (2,)


def test_pick_scenario_refuses_a_missing_or_out_of_range_index(tmp_path):
    world = mprrt.load_map(MAZE, resolution=0.25)
    n = len(mprrt.load_scenarios(MAZE_SCEN))
    choices = f"{MAZE_SCEN} has {n} problems, 0 to {n - 1}"
    with pytest.raises(
        mprrt.InvalidInputError, match=f"^scenario needs index N, the problem to plan: {choices}$"
    ):
        mprrt.pick_scenario(MAZE_SCEN, None, world)
    with pytest.raises(mprrt.InvalidInputError, match=f"^index {n} is out of range: {choices}$"):
        mprrt.pick_scenario(MAZE_SCEN, n, world)
    with pytest.raises(mprrt.InvalidInputError, match=f"^--index -1 is out of range: {choices}$"):
        mprrt.pick_scenario(MAZE_SCEN, -1, world, names=("--scenario", "--index"))
    empty = tmp_path / "empty.scen"
    empty.write_text("version 1\n")
    with pytest.raises(
        mprrt.InvalidInputError, match=r"^scenario .*empty\.scen: the file holds no problems$"
    ):
        mprrt.pick_scenario(empty, 0, world)


def test_pick_scenario_checks_the_map():
    with pytest.raises(mprrt.MapFormatError, match="is not a grid map"):
        mprrt.pick_scenario(MAZE_SCEN, 0, mprrt.load_map("maze_small"))


# --- plan: one planner, one compile, the status as a value -----------------------------------


def small_problem(start=None) -> mprrt.Problem:
    world = mprrt.load_map("maze_small")
    return mprrt.Problem(
        world, mprrt.builtin_set("CAR1"), world.start if start is None else start, world.goal
    )


def test_plan_takes_a_planner_object_with_the_same_result_as_its_name():
    problem = small_problem()
    by_name = mprrt.plan(problem, "rrt", seed=3, goal_bias=0.2)
    by_object = mprrt.plan(problem, make_planner("rrt", goal_bias=0.2), seed=3)
    assert by_object.found and mprrt.validate(by_object).ok
    np.testing.assert_array_equal(by_object.path.indices, by_name.path.indices)
    assert by_object.stats.max_iterations == by_name.stats.max_iterations  # the same default budget
    faithful = mprrt.plan(problem, make_planner("rrt-faithful"), seed=0)
    assert faithful.stats.max_iterations == mprrt.planning.DEFAULT_BUDGETS["rrt-faithful"][0]


def test_plan_refuses_options_beside_a_planner_object():
    with pytest.raises(mprrt.InvalidInputError, match=r"not its object: \['goal_bias'\]"):
        mprrt.plan(small_problem(), make_planner("rrt"), goal_bias=0.3)


def test_plan_reports_its_compile_time_apart_from_planning():
    result = mprrt.plan(small_problem(), seed=0)
    assert result.compile_s >= 0.0
    again = mprrt.plan(small_problem(), seed=0)
    assert again.compile_s == 0.0  # compiled once per process


def test_an_invalid_start_is_a_status_not_an_exception():
    result = mprrt.plan(small_problem(start=[0.0, -10.0, 0.0]), seed=0)
    assert result.status is Status.INVALID_START and result.path is None and result.message


# --- save_plan / load_plan ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    problem = small_problem()
    result = mprrt.plan(problem, "sst", max_iterations=3000, seed=1)
    assert result.found
    out = mprrt.save_plan(result, tmp_path_factory.mktemp("plan") / "path.json", map_label="maze_small")
    return result, out


def test_a_saved_plan_reads_back_into_the_plan_it_records(saved):
    result, out = saved
    again = mprrt.load_plan(out)
    assert again.status is Status.FOUND and again.tree is None and again.compile_s == 0.0
    np.testing.assert_array_equal(again.path.indices, result.path.indices)
    np.testing.assert_allclose(again.path.nodes, result.path.nodes, atol=1e-12)
    assert again.path.cost == pytest.approx(result.path.cost)
    assert again.robot == result.robot and again.goal.to_dict() == result.goal.to_dict()
    np.testing.assert_array_equal(again.start, result.start)
    assert again.problem.cost_model == result.problem.cost_model
    assert again.stats.planner == "sst" and again.stats.iterations == result.stats.iterations
    assert again.termination is result.termination
    np.testing.assert_allclose(again.trace.costs, result.trace.costs)
    assert mprrt.validate(again).ok
    # Written again, it is the same file.
    assert mprrt.pathfile.path_document(again, map_label="maze_small") == json.loads(out.read_text())


def test_load_plan_on_a_world_given(saved):
    _, out = saved
    world = mprrt.load_map("maze_small")
    assert mprrt.load_plan(out, world).world is world
    with pytest.raises(mprrt.InvalidInputError, match="map options are for a map file"):
        mprrt.load_plan(out, world, resolution=0.5)


def test_load_plan_refuses_a_file_without_a_path_or_robot(saved, tmp_path):
    _, out = saved
    doc = json.loads(out.read_text())
    no_path = {**doc, "segments": [], "reached_goal": False, "primitive_set": None}
    (tmp_path / "none.json").write_text(json.dumps(no_path))
    with pytest.raises(mprrt.InvalidInputError, match=r"none.json: holds no path \(reached_goal is false\)"):
        mprrt.load_plan(tmp_path / "none.json")
    no_robot = {k: v for k, v in doc.items() if k not in ("robot", "robot_radius")}
    (tmp_path / "robotless.json").write_text(json.dumps(no_robot))
    with pytest.raises(mprrt.InvalidInputError, match="no 'robot' or 'robot_radius' field"):
        mprrt.load_plan(tmp_path / "robotless.json")


def test_a_radius_alone_reads_back_as_a_disc(saved, tmp_path):
    _, out = saved
    doc = {k: v for k, v in json.loads(out.read_text()).items() if k != "robot"}
    (tmp_path / "old.json").write_text(json.dumps(doc))
    assert mprrt.load_plan(tmp_path / "old.json").robot == mprrt.Robot.disc(doc["robot_radius"])


def test_malformed_statistics_are_left_out_not_refused(saved, tmp_path):
    _, out = saved
    doc = json.loads(out.read_text())
    doc["stats"] = {**doc["stats"], "iterations": "many", "termination": "bored"}
    doc["cost_trace"] = {"time_s": [0.1], "iteration": [], "cost": [1.0]}
    (tmp_path / "odd.json").write_text(json.dumps(doc))
    again = mprrt.load_plan(tmp_path / "odd.json")
    assert again.stats.iterations == 0 and again.stats.termination is None and again.trace is None
    assert mprrt.validate(again).ok
