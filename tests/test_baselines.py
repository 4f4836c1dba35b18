"""The benchmark baselines: naive pure-Python RRT and the OMPL planners (skipped without OMPL)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mprrt
from mprrt import Robot
from mprrt.se2 import compose

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.baselines import naive, ompl_rrt  # noqa: E402

ROBOT_RADIUS = 0.5
TOLERANCE = 0.5


@pytest.fixture(scope="module")
def maze_small():
    return mprrt.load_map("maze_small")


@pytest.fixture(scope="module")
def car1():
    return mprrt.builtin_set("CAR1")


def test_naive_finds_valid_paths_on_maze_small(maze_small, car1):
    goal = mprrt.Goal(maze_small.goal, TOLERANCE)
    found = 0
    for seed in range(3):
        out = naive.naive_rrt(
            maze_small, car1, maze_small.start, maze_small.goal, max_iterations=6000, seed=seed
        )
        assert set(out) >= {"found", "iterations", "nodes", "time_s", "path_nodes", "indices"}
        assert 1 <= out["iterations"] <= 6000 and out["nodes"] >= 1 and out["time_s"] > 0
        if not out["found"]:
            assert out["path_nodes"] is None and out["indices"] is None
            continue
        found += 1
        path = mprrt.Path.from_indices(maze_small.start, car1, out["indices"])
        report = mprrt.validate_path(path, maze_small, Robot.disc(ROBOT_RADIUS), goal=goal)
        assert report.ok, report.problems
        nodes = np.array(out["path_nodes"])
        assert len(nodes) == len(out["indices"]) + 1
        np.testing.assert_allclose(nodes[:, :2], path.nodes[:, :2], atol=1e-9)
    assert found >= 2


def test_naive_keep_going_uses_the_whole_budget(maze_small, car1):
    out = naive.naive_rrt(
        maze_small, car1, maze_small.start, maze_small.goal, max_iterations=300, seed=0, stop_at_goal=False
    )
    assert out["iterations"] == 300
    # Every iteration from the start has a free primitive in this open corner, so the tree grows.
    assert out["nodes"] > 1


def test_naive_collision_rule_is_mprrts(maze_small, car1):
    """Per-call shapely clearance agrees with World.is_clear at mprrt's margin."""
    obstacles = naive._Obstacles(maze_small)
    margin = ROBOT_RADIUS + car1.max_step / 2
    rng = np.random.default_rng(7)
    poses = np.column_stack(
        [rng.uniform(-10, 10, 60), rng.uniform(-10, 10, 60), rng.uniform(-np.pi, np.pi, 60)]
    )
    for pose in poses:
        pts = compose(pose, car1.samples)[..., :2].reshape(-1, 2)
        want = maze_small.is_clear(pts, margin)
        got = [obstacles.point_is_clear(float(x), float(y), margin) for x, y in pts]
        assert got == want.tolist()


def test_ompl_module_reports_missing_ompl():
    code = (
        "import sys; sys.modules['ompl'] = None; "
        "from benchmarks.baselines import ompl_rrt as m; "
        "assert not m.available(); print(m.OMPL_STATUS)"
    )
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert "OMPL not installed" in run.stdout


def test_dubins_radius(car1):
    assert ompl_rrt.dubins_turning_radius(car1) == pytest.approx(1.0)
    assert ompl_rrt.dubins_turning_radius(mprrt.builtin_set("CAR2")) == pytest.approx(0.5)
    assert ompl_rrt.dubins_turning_radius(mprrt.builtin_set("TURTLE2")) is None


def test_ompl_control_rrt_solves_maze_small(maze_small, car1):
    pytest.importorskip("ompl")
    # An iteration budget (the path takes 1,147 propagations), so that the run is the same on any
    # machine; the clock is a hang guard.
    budget = {"time_limit": 600.0, "max_iterations": 10_000}
    out = ompl_rrt.ompl_control_rrt(maze_small, car1, maze_small.start, maze_small.goal, seed=0, **budget)
    assert out["solved"] and out["found"]
    assert out["time_s"] > 0 and out["iterations"] <= 10_000
    states = np.array(out["path_nodes"])
    assert np.all(maze_small.clearance(states[:, :2]) >= ROBOT_RADIUS)
    np.testing.assert_allclose(states[0], maze_small.start, atol=1e-9)
    assert np.hypot(*(states[-1, :2] - maze_small.goal)) <= TOLERANCE
    # The controls are the primitives: chaining them rebuilds the path's states.
    path = mprrt.Path.from_indices(maze_small.start, car1, out["indices"])
    np.testing.assert_allclose(path.nodes[:, :2], states[:, :2], atol=1e-9)
    samples = np.vstack([compose(path.nodes[k], car1.samples[i]) for k, i in enumerate(out["indices"])])
    assert np.all(maze_small.clearance(samples[:, :2]) >= ROBOT_RADIUS)
    # Same seed, same run.
    again = ompl_rrt.ompl_control_rrt(maze_small, car1, maze_small.start, maze_small.goal, seed=0, **budget)
    assert again["indices"] == out["indices"]


def test_ompl_geometric_dubins_solves_maze_small(maze_small, car1):
    pytest.importorskip("ompl")
    out = ompl_rrt.ompl_geometric_dubins(  # found within 500 iterations at this seed
        maze_small, car1, maze_small.start, maze_small.goal, time_limit=600.0, max_iterations=5000, seed=1
    )
    assert out["solved"] and out["turning_radius"] == pytest.approx(1.0)
    dense = np.array(out["dense_path"])
    assert np.all(maze_small.clearance(dense[:, :2]) >= ROBOT_RADIUS)
    assert np.hypot(*np.diff(dense[:, :2], axis=0).T).max() <= 0.05 + 1e-9
    assert np.hypot(*(dense[-1, :2] - maze_small.goal)) <= TOLERANCE
    turtle = mprrt.builtin_set("TURTLE2")
    assert ompl_rrt.ompl_geometric_dubins(maze_small, turtle, maze_small.start, maze_small.goal) is None


def test_ompl_validity_check_is_mprrts_clearance_without_ompl(maze_small):
    # The check handed to OMPL runs without OMPL installed, so CI (which has no OMPL) catches a
    # change in the kernels' arguments here rather than `make bench`.
    clear = ompl_rrt._fast_clear(maze_small, ROBOT_RADIUS)
    rng = np.random.default_rng(0)
    points = rng.uniform(-10, 10, (500, 2))
    want = maze_small.clearance(points) >= ROBOT_RADIUS
    got = np.array([bool(clear(p[None])[0]) for p in points])
    assert np.array_equal(got, want) and 0 < want.sum() < len(want)
