"""A free start heading (issue 11): a start given as ``[x, y]`` seeds the search with one root per
candidate heading, and the path starts at the root its chain goes back to.

MovingAI scenarios give start positions without headings. Every planner takes such a start: the
sampling planners seed their tree with :attr:`Problem.start_poses` (16 headings by default), the
lattice search its open list with one state per heading bin. A start with a heading must grow
exactly the trees it grew before (tests/test_trees.py); here the free heading itself is checked:
success over seeds on the paper's small maze, a dead end that only another heading leaves, a
start already in the goal, determinism, the twins of tests/naive.py, validation, the path file
and the command line.
"""

from __future__ import annotations

import functools
import json
import math

import numpy as np
import pytest

import mprrt
from helpers import plan_and_validate
from mprrt import Goal, Problem, World, builtin_set
from mprrt.cli import main
from mprrt.pathfile import path_document, path_from_document
from mprrt.planning import FREE_START_HEADINGS, MAX_START_HEADINGS, HybridAStar, MotionPrimitiveRRT
from mprrt.planning._common import rng_state
from mprrt.planning.problem import free_start_poses
from mprrt.validate import validate_document
from naive import naive_aorrt, naive_rrt, naive_sst
from test_anytime_twins import assert_same_tree, room

PLANNERS = ["rrt", "rrt-faithful", "sst", "ao-rrt", "lattice"]
SAMPLING = ["rrt", "rrt-faithful", "sst", "ao-rrt"]
# The lattice stops at its cheapest path and needs no budget; the others get the paper's 6000
# (rrt-faithful) or more.
BUDGETS = {
    "rrt": {"max_iterations": 20_000},
    "rrt-faithful": {"max_iterations": 6_000},
    "sst": {"max_iterations": 20_000},
    "ao-rrt": {"max_iterations": 20_000},
    "lattice": {"max_iterations": 1_000_000},  # at most 74,278 expansions here
}
SEEDS = range(4)


def free_problem(world: World, set_name: str, **kw) -> Problem:
    """The map's default problem with its start heading left free."""
    goal = kw.pop("goal", world.goal)
    return Problem(world, builtin_set(set_name), world.start[:2], goal, **kw)


def candidates(problem: Problem, planner: str) -> np.ndarray:
    """The roots the planner seeds its search with (K, 3)."""
    if planner == "lattice":
        return free_start_poses(problem.start[:2], HybridAStar().heading_bins)
    return problem.start_poses


def assert_starts_at_a_root(result: mprrt.PlanResult, planner: str) -> None:
    """The tree's roots are the candidates, in order, and the path starts at one of them."""
    roots = candidates(result.problem, planner)
    tree = result.tree
    assert np.array_equal(np.flatnonzero(tree.parents < 0), np.arange(len(roots)))
    assert np.array_equal(tree.poses[: len(roots)], roots)
    assert np.all(tree.costs[: len(roots)] == 0.0)
    if result.found:
        start = result.path.start
        assert np.array_equal(start[:2], result.problem.start[:2])  # the position exactly
        assert any(np.array_equal(start, root) for root in roots)
        assert np.array_equal(result.path.nodes[0], start)


@functools.cache
def dead_end() -> World:
    """A corridor 2 m wide, closed at both ends; see :func:`dead_end_problem`."""
    return World([0, 10, 0, 2])


def dead_end_problem(start) -> Problem:
    """CAR1 at the east end of the corridor, 0.7 m from the end wall: facing east (heading 0)
    every primitive hits the wall, and a car cannot turn on the spot, so only a start facing
    west (or nearly) gets out, to the goal at the other end."""
    return Problem(dead_end(), builtin_set("CAR1"), start, Goal([1.0, 1.0], 0.5))


# --- the Problem -----------------------------------------------------------------------------------


def test_a_two_number_start_leaves_the_heading_free(maze_small):
    p = free_problem(maze_small, "CAR1")
    assert p.start_heading_free and p.start.shape == (3,)
    assert p.start.tolist() == [-8.0, -8.0, 0.0]  # the first candidate: heading 0
    assert p.start_poses.shape == (FREE_START_HEADINGS, 3) == (16, 3)
    assert np.all(p.start_poses[:, :2] == [-8.0, -8.0])
    headings = p.start_poses[:, 2]
    assert np.all((-math.pi <= headings) & (headings < math.pi))
    steps = np.mod(np.diff(headings), 2 * math.pi)
    assert np.allclose(steps, 2 * math.pi / 16)
    assert p.check() == (None, "")


def test_a_three_number_start_has_one_root(maze_small):
    p = Problem(maze_small, builtin_set("CAR1"), [-8, -8, 7.0], maze_small.goal)
    assert not p.start_heading_free
    assert p.start_poses.shape == (1, 3) and np.array_equal(p.start_poses[0], p.start)
    assert p.start[2] == pytest.approx(7.0 - 2 * math.pi)  # wrapped, as before


@pytest.mark.parametrize("count", [1, 3, 8, MAX_START_HEADINGS])
def test_start_headings_sets_the_candidates(maze_small, count):
    p = free_problem(maze_small, "CAR1", start_headings=count)
    assert p.start_heading_free and len(p.start_poses) == count
    assert p.start_poses[0, 2] == 0.0 and np.array_equal(p.start, p.start_poses[0])


@pytest.mark.parametrize(
    "start, match",
    [
        ([1.0], r"start must be \[x, y, yaw\], or \[x, y\] for a free start heading; got 1 numbers"),
        ([1.0, 2.0, 0.0, 4.0], r"start must be \[x, y, yaw\], or \[x, y\] .*got 4 numbers"),
        ([], "got 0 numbers"),
        ([1.0, float("nan")], "finite"),
        ([[1.0, 2.0]], "start must have shape"),
        ("here", "start must be numbers"),
    ],
)
def test_bad_start_shapes_are_refused(maze_small, start, match):
    with pytest.raises(mprrt.InvalidInputError, match=match):
        Problem(maze_small, builtin_set("CAR1"), start, maze_small.goal)


@pytest.mark.parametrize("count", [0, -1, MAX_START_HEADINGS + 1, 2.5, True, "16", np.float64(4.0)])
def test_bad_start_headings_are_refused(maze_small, count):
    with pytest.raises(mprrt.InvalidInputError, match="start_headings must be an integer from 1 to 360"):
        free_problem(maze_small, "CAR1", start_headings=count)


def test_start_headings_needs_a_free_heading(maze_small):
    with pytest.raises(mprrt.InvalidInputError, match="needs a free start heading"):
        Problem(maze_small, builtin_set("CAR1"), maze_small.start, maze_small.goal, start_headings=8)


# --- planning --------------------------------------------------------------------------------------


@pytest.mark.parametrize("set_name", ["CAR1", "TURTLE2"])
@pytest.mark.parametrize("planner", PLANNERS)
def test_every_planner_plans_from_a_free_heading_on_maze_small(maze_small, planner, set_name):
    problem = free_problem(maze_small, set_name)
    found = 0
    for seed in SEEDS:
        result = plan_and_validate(problem, planner, seed=seed, **BUDGETS[planner])
        assert_starts_at_a_root(result, planner)
        found += result.found
    assert found >= len(SEEDS) - 1, f"{planner} found {found} of {len(SEEDS)} paths"


@pytest.mark.parametrize("planner", ["sst", "ao-rrt", "lattice"])
def test_the_optimising_planners_use_other_headings_than_zero(maze_small, planner):
    """They weigh every root: over the seeds, some path starts at a heading other than 0 (on
    maze_small the cheapest CAR1 paths leave the start turning north-east)."""
    problem = free_problem(maze_small, "CAR1")
    headings = set()
    for seed in SEEDS[:2]:
        result = plan_and_validate(problem, planner, seed=seed, **BUDGETS[planner])
        assert result.found
        headings.add(float(result.path.start[2]))
    assert headings - {0.0}


@pytest.mark.parametrize("planner", ["rrt", "rrt-faithful"])
def test_the_rrts_grow_from_several_roots(maze_small, planner):
    """The roots tie on position, so the RRTs draw one of them at random when the nearest node
    is the start: the tree grows children of many roots, not only of the first."""
    problem = Problem(World([0, 20, 0, 20]), builtin_set("CAR1"), [10.0, 10.0], Goal([19.0, 19.0], 0.5))
    k = len(problem.start_poses)
    for seed in range(3):
        result = plan_and_validate(problem, planner, seed=seed, max_iterations=400, keep_going=True)
        grown = {int(p) for p in result.tree.parents[k:] if 0 <= p < k}
        assert len(grown) >= 3, (seed, sorted(grown))  # the lowest-index root alone, before


@pytest.mark.parametrize("planner", PLANNERS)
def test_a_dead_end_is_left_at_another_heading(planner):
    budget = {} if planner == "lattice" else {"max_iterations": 5000}
    facing_the_wall = plan_and_validate(dead_end_problem([9.3, 1.0, 0.0]), planner, seed=0, **budget)
    assert not facing_the_wall.found
    for seed in SEEDS[:2]:
        result = plan_and_validate(dead_end_problem([9.3, 1.0]), planner, seed=seed, **budget)
        assert result.found, result.message
        assert_starts_at_a_root(result, planner)
        assert abs(result.path.start[2]) > math.pi / 2  # it leaves facing west, more or less


@pytest.mark.parametrize("planner", SAMPLING)
def test_every_root_blocked_exhausts_the_search(planner):
    """A start with no room to move at any heading: the sampling planners run out at once."""
    # A box 1.5 m across under a wall: the disc fits at its centre, and no primitive does.
    world = World([0, 1.5, 0, 4], [mprrt.Wall([[0, 1.5], [1.5, 1.5]], 0.05)])
    problem = Problem(world, builtin_set("CAR1"), [0.75, 0.75], Goal([0.75, 3.0], 0.3))
    result = plan_and_validate(problem, planner, seed=0, max_iterations=5000)
    assert not result.found and result.termination is mprrt.Termination.EXHAUSTED
    assert result.stats.iterations < 5000


@pytest.mark.parametrize("planner", PLANNERS)
def test_a_start_in_the_goal_picks_the_root_inside(maze_small, planner):
    """With a goal heading only the root with that heading is inside: the path is that root."""
    goal = Goal([-8.0, -8.0], 0.5, yaw=math.pi / 2, yaw_tolerance=0.05)  # lattice bins are 0.087 apart
    result = plan_and_validate(free_problem(maze_small, "CAR1", goal=goal), planner, seed=0,
                               **BUDGETS[planner])  # fmt: skip
    assert result.found and len(result.path) == 0 and result.path.cost == 0.0
    assert result.path.start[2] == pytest.approx(math.pi / 2)
    assert mprrt.validate(result).reached_goal
    assert_starts_at_a_root(result, planner)
    # Without a goal heading every root is inside, and the first is the path.
    inside = plan_and_validate(free_problem(maze_small, "CAR1", goal=Goal([-8.0, -8.0], 0.5)), planner,
                               seed=0, **BUDGETS[planner])  # fmt: skip
    assert inside.found and len(inside.path) == 0 and inside.path.start.tolist() == [-8.0, -8.0, 0.0]


@pytest.mark.parametrize("planner", PLANNERS)
def test_same_seed_same_path(maze_small, planner):
    problem = free_problem(maze_small, "TURTLE2")
    budget = {"max_iterations": 3000} if planner in ("sst", "ao-rrt") else BUDGETS[planner]
    a = mprrt.plan(problem, planner, seed=5, **budget)
    b = mprrt.plan(free_problem(maze_small, "TURTLE2"), planner, seed=5, **budget)
    assert a.found and b.found
    assert np.array_equal(a.path.start, b.path.start)
    assert np.array_equal(a.path.indices, b.path.indices) and np.array_equal(a.path.nodes, b.path.nodes)
    for name in ("poses", "parents", "primitives", "costs"):
        assert np.array_equal(getattr(a.tree, name), getattr(b.tree, name))


@pytest.mark.parametrize("planner", SAMPLING)
def test_one_candidate_heading_grows_the_tree_of_heading_zero(maze_small, planner):
    """``start_headings=1`` is the start at heading 0: the same tree, node for node."""
    given = Problem(maze_small, builtin_set("CAR1"), [-8, -8, 0], maze_small.goal)
    free = free_problem(maze_small, "CAR1", start_headings=1)
    budget = {"max_iterations": 2000}
    a, b = mprrt.plan(given, planner, seed=1, **budget), mprrt.plan(free, planner, seed=1, **budget)
    for name in ("poses", "parents", "primitives", "costs"):
        assert np.array_equal(getattr(a.tree, name), getattr(b.tree, name))
    assert a.stats.collision_checks == b.stats.collision_checks and a.found == b.found


def test_an_invalid_start_is_a_status(maze_small):
    problem = Problem(maze_small, builtin_set("CAR1"), [0.0, 5.0], maze_small.goal)  # on a wall
    result = mprrt.plan(problem, "rrt", seed=0)
    assert result.status is mprrt.Status.INVALID_START and "in collision" in result.message


def test_the_tree_draws_one_edge_per_node_that_is_not_a_root(maze_small):
    result = mprrt.plan(free_problem(maze_small, "CAR1"), "ao-rrt", seed=0, max_iterations=2000)
    edges = result.tree.edge_samples(result.primitives)
    assert len(edges) == len(result.tree) - FREE_START_HEADINGS
    children = np.flatnonzero(result.tree.parents >= 0)
    for edge, node in zip(edges, children, strict=True):
        assert np.array_equal(edge[0], result.tree.poses[result.tree.parents[node]])
        assert np.allclose(edge[-1], result.tree.poses[node], atol=1e-9)


# --- the twins: the same multi-root seeding, node for node -----------------------------------------


@pytest.mark.parametrize(
    "options",
    [{}, {"no_repeat": False, "retire_exhausted": False, "prune_duplicates": False, "goal_bias": 0.0}],
    ids=["rrt", "faithful"],
)
@pytest.mark.parametrize("where", ["maze_small", "dead_end"])
def test_rrt_matches_its_twin_from_a_free_heading(maze_small, options, where):
    problem = free_problem(maze_small, "TURTLE2") if where == "maze_small" else dead_end_problem([9.3, 1.0])
    planner = MotionPrimitiveRRT(**options)
    res = planner.solve(problem, max_iterations=300, seed=3)
    poses, parents, prims, best = naive_rrt(
        problem, rng_state(3), 300, goal_bias=planner.goal_bias, no_repeat=planner.no_repeat,
        retire=planner.retire_exhausted, prune=planner.prune_duplicates,
    )  # fmt: skip
    assert len(res.tree) == len(poses) > 25
    assert np.array_equal(res.tree.parents, parents) and np.array_equal(res.tree.primitives, prims)
    assert np.array_equal(res.tree.poses, poses)
    assert (res.found and res.path is not None) == (best >= 0)
    assert len(set(parents[np.array(parents) >= 0]) & set(range(16))) >= 1  # roots did grow


def _free_room(set_name: str, goal: Goal) -> Problem:
    return Problem(room(), builtin_set(set_name), [1.5, 1.5], goal)


@pytest.mark.parametrize(
    "set_name, goal, options",
    [
        ("CAR1", Goal([10.5, 10.5], 0.6), {"delta_s": 1.0, "delta_bn": 1.5}),
        ("TURTLE1", Goal([10.5, 10.5], 0.6, yaw=math.pi / 2), {"delta_s": 1.0, "delta_bn": 1.5}),
        ("CAR2", Goal([10.5, 3.5], 0.6), {"delta_s": 1.0, "delta_bn": 1.5}),
        ("CAR1", Goal([10.5, 10.5], 0.6), {}),
    ],
)
def test_sst_matches_its_twin_from_a_free_heading(set_name, goal, options):
    problem = _free_room(set_name, goal)
    result = plan_and_validate(problem, "sst", max_iterations=3000, seed=0, **options)
    twin = naive_sst(problem, 0, 3000, **options)
    assert_same_tree(result, twin, problem.primitives)
    assert result.found
    roots_grown = {int(q) for q in result.tree.parents if 0 <= q < FREE_START_HEADINGS}
    assert len(roots_grown) > 1  # several headings were expanded


@pytest.mark.parametrize(
    "set_name, goal, seed",
    [("CAR1", Goal([10.5, 10.5], 0.6), 0), ("TURTLE1", Goal([10.5, 10.5], 0.6, yaw=math.pi / 2), 1)],
)
def test_aorrt_matches_its_twin_from_a_free_heading(set_name, goal, seed):
    problem = _free_room(set_name, goal)
    result = plan_and_validate(problem, "ao-rrt", max_iterations=3000, seed=seed)
    twin = naive_aorrt(problem, seed, 3000)
    assert_same_tree(result, twin, problem.primitives)
    assert result.found
    roots_grown = {int(q) for q in result.tree.parents if 0 <= q < FREE_START_HEADINGS}
    assert len(roots_grown) > 1


# --- validation and the path file ------------------------------------------------------------------


@pytest.fixture(scope="module")
def free_result(maze_small):
    result = mprrt.plan(free_problem(maze_small, "CAR1"), "sst", seed=0, max_iterations=5000)
    assert result.found and result.path.start[2] != 0.0  # a heading the problem did not give
    return result


def test_validate_accepts_any_heading_at_the_start_position(free_result):
    path, problem = free_result.path, free_result.problem
    assert mprrt.validate(free_result).ok
    assert mprrt.validate_path(path, problem.world, problem.robot, start=problem.start[:2]).ok
    # The position is still checked exactly, and a heading given is checked too.
    moved = mprrt.validate_path(
        path, problem.world, problem.robot, start=problem.start[:2] + np.array([1e-4, 0.0])
    )
    assert not moved.ok and "not at the given start position" in " ".join(moved.problems)
    heading = mprrt.validate_path(path, problem.world, problem.robot, start=problem.start)
    assert not heading.ok and "not at the given start" in " ".join(heading.problems)


def test_validate_of_a_result_still_checks_the_start_position(free_result):
    import dataclasses

    path = free_result.path
    shifted = mprrt.planning.Path.from_indices(
        path.start + np.array([0.01, 0, 0]), path.primitive_set, path.indices
    )
    report = mprrt.validate(dataclasses.replace(free_result, path=shifted))
    assert not report.ok and "not at the given start position" in " ".join(report.problems)


def test_the_path_file_says_the_heading_was_free(free_result, tmp_path):
    doc = json.loads(json.dumps(path_document(free_result)))
    assert doc["start_heading"] == "free"
    assert doc["start"] == free_result.path.start.tolist()  # the heading the planner chose
    assert doc["segments"][0]["start"] == doc["start"]
    world = free_result.world
    assert validate_document(doc, world).ok
    back = path_from_document(doc)
    assert np.array_equal(back.start, free_result.path.start)
    assert np.array_equal(back.indices, free_result.path.indices)


def test_path_files_without_the_field_and_with_a_given_heading(free_result, maze_small):
    doc = path_document(free_result)
    del doc["start_heading"]  # written before the field existed: read as "given"
    assert validate_document(doc, free_result.world).ok
    given = mprrt.plan(Problem(maze_small, builtin_set("CAR1"), maze_small.start, maze_small.goal), seed=0)
    assert path_document(given)["start_heading"] == "given"
    bad = dict(path_document(free_result), start_heading="maybe")
    report = validate_document(bad, free_result.world)
    assert not report.ok and "field 'start_heading' must be one of given, free" in " ".join(report.problems)


def test_a_free_heading_without_a_path_writes_the_placeholder(maze_small):
    problem = free_problem(maze_small, "CAR1")
    result = mprrt.plan(problem, "rrt", seed=0, max_iterations=5)
    assert not result.found
    doc = path_document(result)
    assert doc["start_heading"] == "free" and doc["start"] == [-8.0, -8.0, 0.0]
    assert validate_document(doc, maze_small, check_goal=False).ok


# --- the command line ------------------------------------------------------------------------------


def test_cli_start_with_two_numbers_leaves_the_heading_free(tmp_path, capsys, maze_small):
    code = main(["plan", "--map", "maze_small", "--primitives", "CAR1", "--start", "1,2", "--planner",
                 "lattice", "--out", str(tmp_path), "--no-figure"])  # fmt: skip
    out, err = capsys.readouterr()
    assert code == 0 and out.startswith("found"), err
    doc = json.loads((tmp_path / "path.json").read_text())
    assert doc["start_heading"] == "free" and doc["start"][:2] == [1.0, 2.0]
    assert validate_document(doc, maze_small).ok
    # Negative coordinates, and a given heading as before.
    code = main(["plan", "--map", "maze_small", "--primitives", "CAR1", "--start", "-8,-8,90deg", "--out",
                 str(tmp_path), "--no-figure"])  # fmt: skip
    capsys.readouterr()
    doc = json.loads((tmp_path / "path.json").read_text())
    assert code == 0 and doc["start_heading"] == "given" and doc["start"][2] == pytest.approx(math.pi / 2)


@pytest.mark.parametrize("value", ["1", "1,2,3,4", ""])
def test_cli_refuses_other_start_lengths(tmp_path, capsys, value):
    code = main(["plan", "--map", "maze_small", "--primitives", "CAR1", "--start", value, "--out",
                 str(tmp_path)])  # fmt: skip
    _, err = capsys.readouterr()
    assert code == 2 and "--start must be X,Y,YAW or X,Y" in err
    assert not (tmp_path / "path.json").exists()


def test_cli_help_explains_the_free_heading(capsys):
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    assert "X,Y for a free start heading" in " ".join(capsys.readouterr().out.split())
