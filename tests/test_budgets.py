"""Budgets mean what they say, every run says why it ended, and path files record both."""

import json
import re

import numpy as np
import pytest

import mprrt
from helpers import plan_and_validate, problem_for, stepping_clock
from mprrt.cli import main
from mprrt.errors import InvalidInputError
from mprrt.pathfile import path_document, read_path_file
from mprrt.planning import DEFAULT_BUDGETS, Status, Termination, default_budget
from mprrt.planning._common import QUADTREE_NODE_SPEC, NodeArrays, Quadtree
from mprrt.validate import TERMINATIONS, validate_document
from mprrt.world import Wall, World

PLANNERS = ["rrt", "rrt-faithful", "sst", "ao-rrt", "lattice"]


def boxed_goal(primitives: str = "CAR1") -> mprrt.Problem:
    """An open 12 x 12 room whose goal is sealed in a box: no path, and (for CAR1) a tree that
    never runs out, so only a budget can end a run."""
    box = [[5, 5], [7, 5], [7, 7], [5, 7]]
    walls = [Wall([box[i], box[(i + 1) % 4]], 0.05) for i in range(4)]
    return mprrt.Problem(
        World([0, 12, 0, 12], walls),
        mprrt.builtin_set(primitives),
        [2, 2, 0],
        [6, 6],
        robot=mprrt.Robot.disc(0.3),
    )


def off_lattice_goal() -> mprrt.Problem:
    """TURTLE3 moves on a unit lattice of positions; this goal lies between its points, out of
    reach of every chain of primitives though not of the robot's disc."""
    turtle = mprrt.builtin_set("TURTLE3")
    return mprrt.Problem(
        World([0, 12, 0, 12]), turtle, [2, 2, 0], mprrt.Goal([6.5, 6.5], 0.3), robot=mprrt.Robot.disc(0.3)
    )


def tiny_open() -> mprrt.Problem:
    """A 4 x 4 room with a goal two straights away: the optimising planners converge quickly."""
    return mprrt.Problem(
        World([0, 4, 0, 4]), mprrt.builtin_set("TURTLE3"), [1, 1, 0], [3, 1], robot=mprrt.Robot.disc(0.3)
    )


# --- which budget a run gets ------------------------------------------------------------------


def test_default_budgets():
    assert default_budget("rrt") == (None, 10.0)
    assert default_budget("lattice") == (None, 10.0)
    assert default_budget("rrt-faithful") == (6000, None)
    assert default_budget("sst") == (300_000, None)
    assert default_budget("ao-rrt") == (100_000, None)
    assert default_budget("rrt", keep_going=True) == (50_000, None)
    # A time limit alone is the whole budget; an iteration cap alone has no clock.
    for planner in PLANNERS:
        assert default_budget(planner, time_limit=60.0) == (None, 60.0)
        assert default_budget(planner, max_iterations=7) == (7, None)
        assert default_budget(planner, 7, 2.0) == (7, 2.0)
    assert set(DEFAULT_BUDGETS) == set(PLANNERS)


def test_the_validator_knows_every_termination_reason():
    # validate.py keeps its own list, being independent of the planners on purpose.
    assert set(TERMINATIONS) == {t.value for t in Termination}


def test_a_time_limit_alone_is_the_only_budget(monkeypatch):
    # Before, the default 50,000 iterations ended this run long before its time limit. The
    # clock counts 25,600 iterations a second, so the 2.5 s are the same on any machine.
    stepping_clock(monkeypatch)
    result = mprrt.plan(boxed_goal(), "rrt", time_limit=2.5, seed=0)
    assert "disc" not in result.message  # rrt has no cost-to-go bound to prove it
    assert result.status is Status.NOT_FOUND
    assert result.termination is Termination.TIME
    assert result.stats.max_iterations is None and result.stats.time_limit == 2.5
    assert result.stats.iterations > 50_000  # no iteration cap stopped it
    assert "time limit" in result.message


@pytest.mark.parametrize("planner", ["sst", "ao-rrt"])
def test_anytime_planners_run_on_the_clock_alone(planner, monkeypatch):
    problem = problem_for(mprrt.load_map("maze_small"), "CAR1")
    stepping_clock(monkeypatch)  # 0.3 s: about 7,700 iterations on any machine
    result = plan_and_validate(problem, planner, time_limit=0.3, seed=0)
    assert result.found
    assert result.termination is Termination.TIME
    assert result.stats.max_iterations is None and result.stats.iterations > 0
    # The planner's default budget is deterministic: the same seed gives the same path.
    a = plan_and_validate(problem, planner, max_iterations=3000, seed=4)
    b = plan_and_validate(problem, planner, max_iterations=3000, seed=4)
    assert a.termination is b.termination is Termination.ITERATIONS
    assert a.path.cost == b.path.cost and np.array_equal(a.path.indices, b.path.indices)


def test_without_a_budget_rrt_has_a_clock_and_no_cap():
    result = plan_and_validate(problem_for(mprrt.load_map("maze_small"), "CAR1"), seed=0)
    assert result.found and result.termination is Termination.GOAL
    assert (result.stats.max_iterations, result.stats.time_limit) == (None, 10.0)


@pytest.mark.parametrize("planner", PLANNERS)
def test_a_spent_time_limit_stops_before_the_first_iteration(planner, maze_large):
    result = mprrt.plan(problem_for(maze_large, "CAR1"), planner, time_limit=1e-9, seed=0)
    assert result.status is Status.NOT_FOUND
    assert result.termination is Termination.TIME
    assert result.stats.iterations == 0


@pytest.mark.parametrize("planner", PLANNERS)
def test_an_iteration_cap_ends_the_run(planner, maze_large):
    result = mprrt.plan(problem_for(maze_large, "CAR1"), planner, max_iterations=40, seed=0)
    assert result.termination is Termination.ITERATIONS
    assert result.stats.iterations == 40
    assert "40 iterations" in result.message


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"max_iterations": True}, "integer"),
        ({"max_iterations": np.float64(3.0)}, "integer"),
        ({"time_limit": "2"}, "number of seconds"),
        ({"time_limit": float("nan")}, "finite"),
        ({"seed": False}, "non-negative integer"),
        ({"seed": "1"}, "non-negative integer"),
    ],
)
def test_budget_and_seed_types_are_checked(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        mprrt.plan(tiny_open(), **kwargs)


@pytest.mark.parametrize("problem", [None, "maze_small", 3])
def test_plan_needs_a_problem(problem):
    with pytest.raises(InvalidInputError, match=r"must be a mprrt\.Problem"):
        mprrt.plan(problem)
    with pytest.raises(InvalidInputError, match=r"must be a mprrt\.Problem"):
        mprrt.planning.MotionPrimitiveRRT().solve(problem, max_iterations=10)


# --- why a run ended ---------------------------------------------------------------------------


def test_first_path_planners_end_at_the_goal():
    problem = tiny_open()
    for planner in ("rrt", "rrt-faithful", "lattice"):
        result = plan_and_validate(problem, planner, seed=0)
        assert result.found and result.termination is Termination.GOAL, planner


@pytest.mark.parametrize("planner", ["sst", "ao-rrt"])
def test_optimising_planners_converge_on_a_small_problem(planner):
    results = [plan_and_validate(tiny_open(), planner, max_iterations=10**6, seed=s) for s in range(3)]
    for r in results:
        assert r.found and r.termination is Termination.CONVERGED
        assert r.stats.iterations < 10**6
        assert r.path.cost == pytest.approx(2.0)  # two straights of 1: the optimum


@pytest.mark.parametrize("planner", ["rrt", "lattice"])
def test_exhaustion_that_proves_no_path_says_so(planner):
    # TURTLE3 reaches a finite lattice of poses, all of which the search visits.
    result = mprrt.plan(off_lattice_goal(), planner, max_iterations=10**6, seed=0)
    assert result.status is Status.NOT_FOUND
    assert result.termination is Termination.EXHAUSTED
    assert "every chain of primitives from the start is blocked" in result.message
    assert "disc" not in result.message
    if planner == "lattice":
        assert result.stats.details["pruned"] == 0  # lattice-aligned: no state was dropped


@pytest.mark.parametrize("planner", ["sst", "ao-rrt", "lattice"])
def test_a_goal_no_disc_can_reach_is_proven_at_once(planner):
    result = mprrt.plan(boxed_goal(), planner, max_iterations=10**6, seed=0)
    assert result.status is Status.NOT_FOUND and result.termination is Termination.EXHAUSTED
    assert "not even the robot's disc" in result.message
    assert result.stats.iterations < 100


def test_sst_exhaustion_does_not_claim_a_proof():
    result = mprrt.plan(off_lattice_goal(), "sst", max_iterations=10**6, seed=0)
    assert result.status is Status.NOT_FOUND and result.termination is Termination.EXHAUSTED
    assert "does not prove" in result.message and "blocked" not in result.message


def test_lattice_does_not_claim_a_proof_when_its_cells_dropped_states(maze_small):
    problem = problem_for(maze_small, "CAR1")
    coarse = mprrt.plan(problem, "lattice", cell_size=1000.0)
    assert coarse.status is Status.NOT_FOUND and coarse.termination is Termination.EXHAUSTED
    assert coarse.stats.details["pruned"] > 0
    assert "blocked" not in coarse.message and "may still exist" in coarse.message
    assert "smaller cell size" in coarse.message
    # And there is a path, which is what the message warns of.
    assert plan_and_validate(problem, "rrt", seed=0).found


# --- the path file ------------------------------------------------------------------------------


def test_path_file_records_termination_and_budget(maze_small):
    result = plan_and_validate(problem_for(maze_small, "CAR1"), seed=0)
    doc = path_document(result, map_label="maze_small")
    assert doc["termination"] == "goal" and doc["stats"]["termination"] == "goal"
    assert doc["stats"]["max_iterations"] is None and doc["stats"]["time_limit"] == 10.0
    assert doc["primitive_set"]["spacing"] == 0.05
    assert validate_document(doc, maze_small).ok
    for bad in ("finished", None, 3):
        tampered = json.loads(json.dumps(doc))
        tampered["termination"] = bad
        report = validate_document(tampered, maze_small)
        assert not report.ok and any("termination" in p for p in report.problems)


COARSE_SET = """name: coarse
spacing: 0.1
primitives:
  - {name: straight, kind: arc, curvature: 0.0, length: 0.8}
  - {name: left, kind: arc, radius: 1.0, angle_deg: 45}
  - {name: right, kind: arc, radius: 1.0, angle_deg: -45}
"""


def test_a_coarser_spacing_gives_path_files_that_validate(tmp_path, capsys):
    (tmp_path / "coarse.yaml").write_text(COARSE_SET)
    out = tmp_path / "out"
    code = main(["plan", "--map", "maze_small", "--primitives", str(tmp_path / "coarse.yaml"),
                 "--no-figure", "--out", str(out)])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    doc = read_path_file(out / "path.json")
    assert doc["primitive_set"]["spacing"] == pytest.approx(0.1, abs=0.01)
    poses = np.array(doc["poses"])
    assert np.hypot(*np.diff(poses[:, :2], axis=0).T).max() > 0.05  # really coarser than the default
    assert validate_document(doc, mprrt.load_map("maze_small")).ok
    assert main(["validate", str(out / "path.json"), "--map", "maze_small"]) == 0
    # The spacing is checked, not merely read: claim a finer one and the samples are too far apart.
    doc["primitive_set"]["spacing"] = 0.05
    report = validate_document(doc, mprrt.load_map("maze_small"))
    assert not report.ok and any("more than 0.05" in p for p in report.problems)
    for bad in (0, -1, "0.1", float("nan")):
        doc["primitive_set"]["spacing"] = bad
        assert not validate_document(doc, mprrt.load_map("maze_small")).ok
    # The set rebuilt from the file has the file's samples.
    path = mprrt.pathfile.path_from_document(read_path_file(out / "path.json"))
    assert np.allclose(path.poses(), poses)


def test_cli_summary_says_why_the_run_ended(tmp_path, capsys):
    assert (
        main(["plan", "--map", "maze_small", "--primitives", "CAR1", "--no-figure", "--out", str(tmp_path)])
        == 0
    )
    assert "ended: goal" in capsys.readouterr().out
    assert validate_document(read_path_file(tmp_path / "path.json"), mprrt.load_map("maze_small")).ok
    code = main(["plan", "--map", "maze_small", "--primitives", "CAR1", "--no-figure", "--max-iterations", "3",
                 "--out", str(tmp_path)])  # fmt: skip
    assert code == 1
    assert "ended: iterations" in capsys.readouterr().out
    assert read_path_file(tmp_path / "path.json")["termination"] == "iterations"


# --- bad values the command line used to take ------------------------------------------------------


@pytest.mark.parametrize(
    "argv, match",
    [
        (["plan", "--map", "maze_small", "--primitives", "CAR1", "--start", ""], "--start must be X,Y,YAW"),
        (["plan", "--map", "maze_small", "--primitives", "CAR1", "--goal", ""], "--goal must be"),
        (["reproduce", "--maps", ","], "--maps ',' names nothing"),
        (["reproduce", "--sets", " , "], "--sets ' , ' names nothing"),
    ],
)
def test_empty_values_are_errors(argv, match, tmp_path, capsys):
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1
    assert not out.exists()


def test_reproduce_refuses_an_empty_grid(tmp_path):
    from mprrt.bench import reproduce

    with pytest.raises(InvalidInputError, match="nothing to reproduce"):
        reproduce(tmp_path, maps=(), sets=("CAR1",))
    with pytest.raises(InvalidInputError, match="seeds"):
        reproduce(tmp_path, seeds=True)
    assert not any(tmp_path.iterdir())


def test_a_path_of_no_primitives_animates(tmp_path, capsys):
    # The start is inside the goal: the path is found and holds no primitive.
    out = tmp_path / "run"
    argv = ["plan", "--map", "maze_small", "--primitives", "CAR1", "--start", "-8,-8,0", "--goal", "-8,-8"]
    assert main([*argv, "--no-figure", "--out", str(out)]) == 0
    doc = read_path_file(out / "path.json")
    assert doc["reached_goal"] is True and doc["segments"] == []
    assert validate_document(doc, mprrt.load_map("maze_small")).ok
    gif = tmp_path / "still.gif"
    assert main(["animate", str(out / "path.json"), "--out", str(gif), "--max-frames", "5"]) == 0
    assert gif.stat().st_size > 0
    assert "animated 0 primitives" in capsys.readouterr().out


# --- the quadtree an uncapped run deepens --------------------------------------------------------


def test_a_deepened_quadtree_finds_the_same_nearest_nodes():
    from mprrt._core import kernels

    rng = np.random.default_rng(3)
    bounds = np.array([0.0, 10.0, 0.0, 10.0])
    n = 400
    links = NodeArrays({"poses": ((3,), np.float64, 0.0), **QUADTREE_NODE_SPEC}, n)
    links.poses[:, :2] = rng.uniform(0, 10, (n, 2))
    quad = Quadtree(bounds, 2)
    for i in range(n):
        quad.insert(i, links.poses[i, 0], links.poses[i, 1], links)
    retired = rng.choice(n, 100, replace=False)
    for j in retired:
        kernels.qt_remove(j, quad.struct(links))
    deep = quad.deepened(links, n, bounds)
    assert deep.depth == 3 and deep.counts[0] == n - len(retired)
    assert deep.deepened(links, 10, bounds) is deep  # not crowded: unchanged
    active = np.ones(n, dtype=bool)
    active[retired] = False
    order, dists = np.zeros(4, dtype=np.int64), np.zeros(4)
    for q in rng.uniform(-1, 11, (300, 2)):
        d = np.where(active, np.sum((links.poses[:, :2] - q) ** 2, axis=1), np.inf)
        got = kernels.qt_nearest(q[0], q[1], links.poses, deep.struct(links), order, dists)
        assert got == int(np.argmin(d))


@pytest.mark.parametrize(
    "field, value, match",
    [
        ("robot_radius", 1e300, "field 'robot_radius' 1e\\+300 is more than 1000 times"),
        ("robot_radius", "abc", "field 'robot_radius' must be a number"),
        ("robot_radius", -1.0, "field 'robot_radius' must be greater than 0"),
        ("goal", {"position": [8, -8], "tolerance": 1e15}, "field 'goal.tolerance' 1e\\+15"),
    ],
)
def test_animate_refuses_sizes_it_cannot_draw(field, value, match, tmp_path, capsys):
    # A robot disc of 1e300 from a path file used to hang the drawing.
    assert (
        main(["plan", "--map", "maze_small", "--primitives", "CAR1", "--no-figure", "--out", str(tmp_path)])
        == 0
    )
    doc = read_path_file(tmp_path / "path.json")
    assert validate_document(doc, mprrt.load_map("maze_small")).ok
    doc[field] = value
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    capsys.readouterr()
    gif = tmp_path / "bad.gif"
    assert main(["animate", str(tmp_path / "bad.json"), "--out", str(gif), "--max-frames", "5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and re.search(match, err), err
    assert not gif.exists()
