"""The robot model, the validity checker that owns the certified margin, the bounded caches and
Problem.prepare."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mprrt
from mprrt._lru import LRUCache
from mprrt.planning.validity import ValidityChecker
from mprrt.world import Wall, World


@pytest.mark.parametrize("radius", [0.0, -1.0, float("nan"), float("inf"), True, "0.5", None, 1e17])
def test_a_disc_needs_a_positive_finite_radius(radius):
    with pytest.raises(mprrt.InvalidInputError, match="robot radius"):
        mprrt.Robot.disc(radius)


def test_a_disc_robot_describes_itself():
    robot = mprrt.Robot.disc(0.3)
    assert robot.reach == robot.inscribed_radius == robot.radius == 0.3
    assert robot.to_dict() == {"shape": "disc", "radius": 0.3}
    ring = robot.outline([1.0, 2.0, 0.5], points=32)
    assert ring.shape == (32, 2)
    np.testing.assert_allclose(np.hypot(ring[:, 0] - 1.0, ring[:, 1] - 2.0), 0.3)
    assert robot == mprrt.Robot.disc(0.3) and hash(robot) == hash(mprrt.Robot.disc(0.3))
    with pytest.raises(mprrt.InvalidInputError, match="shape"):
        mprrt.Robot("square", 1.0)


def test_problem_carries_its_robot_and_results_carry_their_problem():
    world = mprrt.load_map("maze_small")
    default = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    assert default.robot == mprrt.Robot.disc(0.5)
    small = mprrt.Problem(
        world, mprrt.builtin_set("CAR1"), world.start, world.goal, robot=mprrt.Robot.disc(0.2)
    )
    result = mprrt.plan(small, seed=0, max_iterations=20_000)
    assert result.problem is small and result.robot.radius == 0.2
    assert result.world is world and result.goal is small.goal and result.primitives is small.primitives
    assert mprrt.validate(result).ok


def test_the_checker_owns_the_margin():
    world = World([0, 10, 0, 10], [Wall([[5, 0], [5, 6]], 0.1)])
    pset = mprrt.builtin_set("CAR1")
    problem = mprrt.Problem(world, pset, [1, 1, 0], [9, 9], robot=mprrt.Robot.disc(0.4))
    checker = problem.checker
    assert isinstance(checker, ValidityChecker)
    assert checker.margin == pytest.approx(0.4 + pset.max_step / 2) == problem.margin
    assert checker.index is world.collision_index(checker.margin)
    # At a pose the body needs its radius of clearance, no more: 0.45 from the wall's face is clear.
    assert checker.poses_clear(np.array([[5.55, 8.0], [5.45, 3.0], [math.nan, 1.0]])).tolist() == [
        True,
        False,
        False,
    ]
    # The cost-to-go bound's test: clear by the inscribed radius less a slack (none when the
    # slack takes the whole radius).
    slack_index = checker.inscribed_index(0.1)
    assert slack_index.is_clear(np.array([[5.45, 3.0], [5.35, 3.0]])).tolist() == [True, False]
    assert checker.inscribed_index(checker.robot.inscribed_radius) is None


def test_prepare_builds_the_index_and_bound_once_and_reports_seconds(monkeypatch):
    from mprrt.planning.heuristic import DistanceHeuristic
    from mprrt.world import index as index_module

    mprrt.warmup("sst")  # its tiny warm-up problem builds an index and a bound of its own
    world = mprrt.load_map("maze_small")
    problem = mprrt.Problem(world, mprrt.builtin_set("CAR2"), world.start, world.goal)
    world.indexes.clear()
    world.heuristics.clear()
    built = []  # what is built, counted rather than timed
    real_index, real_bound = index_module.build_index, DistanceHeuristic._build
    monkeypatch.setattr(index_module, "build_index", lambda *a: built.append("index") or real_index(*a))
    monkeypatch.setattr(
        DistanceHeuristic, "_build", classmethod(lambda cls, *a: built.append("bound") or real_bound(*a))
    )
    first = problem.prepare()
    assert set(first) == {"index_s", "heuristic_s"} and min(first.values()) >= 0
    # Two indexes: the checker's, and the bound's (clearance of the radius less its slack).
    assert sorted(built) == ["bound", "index", "index"]
    assert len(world.indexes) == 2 and len(world.heuristics) == 1
    index = problem.checker.index
    problem.prepare()
    result = mprrt.plan(problem, "sst", max_iterations=2000, seed=0)
    assert len(built) == 3 and problem.checker.index is index  # the second call and the run built nothing
    assert result.stats.details["prepare_s"] >= 0


def test_world_caches_are_bounded():
    world = World([0, 10, 0, 10], [Wall([[5, 0], [5, 6]], 0.1)])
    for k in range(20):
        world.collision_index(0.1 + 0.01 * k)
    assert len(world.indexes) == world.indexes.size < 20


def test_lru_cache_drops_the_least_recently_used():
    cache = LRUCache(2)
    built = []
    for key in ("a", "b", "a", "c", "b"):
        cache.get_or_build(key, lambda key=key: built.append(key) or key.upper())
    assert built == ["a", "b", "c", "b"] and cache.keys() == ["c", "b"]
