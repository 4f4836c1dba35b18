"""SST and AO-RRT against their slow, obvious twins (tests/naive.py), tree for tree.

The twins scan every node where the planners search a quadtree, an octree and a witness grid,
and check every sample against the world's exact clearance where the planners use their
collision index and its node-level shortcut. SST returns only its live nodes, in row order;
the twins' rows are reduced the same way, and the trees must agree bit for bit, with the same
best path, cost trace and iteration count. Each case also states what it must exercise (a path,
improvements, removed nodes, a second epoch, ...), so that no case can pass vacuously.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from helpers import plan_and_validate
from mprrt import Goal, Problem, Termination, Wall, World, builtin_set
from naive import naive_aorrt, naive_sst


@functools.cache
def room() -> World:
    """12 x 12, three walls (one with a corner) and a quadrilateral."""
    walls = [
        Wall([[3, 0], [3, 7]], 0.1),
        Wall([[6, 12], [6, 5], [8, 5]], 0.15),
        Wall([[9, 2], [11, 2]], 0.05),
    ]
    return World([0, 12, 0, 12], walls, [np.array([[7.5, 7.5], [10, 7.0], [10.5, 9.5], [8.0, 10.0]])])


@functools.cache
def maze() -> World:
    """A tiny maze: three corridors joined at alternate ends."""
    walls = [Wall([[0, 2.6], [5.0, 2.6]], 0.1), Wall([[2.5, 5.3], [7.5, 5.3]], 0.1)]
    return World([0, 7.5, 0, 8], walls, [])


# name -> (world, primitive set, start, goal)
PROBLEMS = {
    "room-car1": (room, "CAR1", [1.5, 1.5, math.pi / 2], Goal([10.5, 10.5], 0.6)),
    "room-turtle1-heading": (
        room,
        "TURTLE1",
        [1.5, 1.5, math.pi / 2],
        Goal([10.5, 10.5], 0.6, yaw=math.pi / 2),
    ),
    "room-turtle3-heading": (room, "TURTLE3", [1.5, 1.5, math.pi / 2], Goal([10.5, 3.5], 0.6, yaw=0.0)),
    "maze-car1-heading": (maze, "CAR1", [1.0, 1.0, 0.0], Goal([1.0, 7.0], 0.6, yaw=math.pi)),
    "maze-turtle3": (maze, "TURTLE3", [1.0, 1.0, 0.0], Goal([1.0, 7.0], 0.6)),
    "maze-turtle1-heading": (maze, "TURTLE1", [1.0, 1.0, 0.0], Goal([1.0, 7.0], 0.6, yaw=math.pi)),
}


@functools.cache
def problem(name: str) -> Problem:
    world, pset, start, goal = PROBLEMS[name]
    return Problem(world(), builtin_set(pset), start, goal)


COARSE = {"delta_s": 1.0, "delta_bn": 1.5}  # few witnesses: epochs end within a few thousand iterations

# (problem, seed, iterations, options, what the run must show). "found": a path; "improved": at
# least two; "freed": nodes removed and their rows reused; "epochs": the radii shrank at least
# once; "converged": the radii reached their smallest and the run ended early; "ties": exact
# ties between witnesses, which the witness grid's scan order decides; "pruned": nodes dropped
# by the cost-to-go bound.
SST_CASES = [
    ("room-car1", 0, 3000, COARSE, {"found", "improved", "freed", "epochs", "ties", "pruned"}),
    ("room-car1", 1, 3000, COARSE, {"found", "freed", "epochs", "ties", "pruned"}),
    ("room-car1", 0, 3000, {}, {"found", "improved", "freed", "pruned"}),
    ("room-turtle1-heading", 0, 3000, COARSE, {"found", "freed", "epochs", "ties"}),
    ("room-turtle3-heading", 0, 3000, COARSE, {"found", "improved", "freed", "epochs", "converged", "ties"}),
    ("room-turtle3-heading", 1, 3000, COARSE, {"found", "improved", "freed", "epochs", "converged", "ties"}),
    ("maze-car1-heading", 0, 3000, {"delta_s": 0.6, "delta_bn": 1.0}, {"found", "freed", "epochs", "pruned"}),
    ("maze-turtle1-heading", 1, 3000, COARSE, {"freed", "epochs"}),
    (
        "maze-turtle3",
        2,
        3000,
        {"delta_s": 0.8, "delta_bn": 1.2, "goal_bias": 0.1},
        {"found", "epochs", "converged"},
    ),
]

# "cut": nodes left out of the search when a cheaper path came.
AORRT_CASES = [
    ("room-car1", 1, 3000, {}, {"found", "improved", "cut"}),
    ("room-car1", 2, 3000, {"cost_weight": 0.5, "heading_weight": 0.5}, {"found"}),
    ("room-turtle3-heading", 0, 3000, {}, {"found", "improved", "converged", "cut"}),
    ("room-turtle1-heading", 1, 3000, {}, set()),
    ("maze-car1-heading", 3, 3000, {}, {"found", "cut"}),
    ("maze-turtle3", 3, 3000, {"goal_bias": 0.2}, {"found", "converged"}),
    ("maze-turtle1-heading", 0, 3000, {}, set()),
]


def _case_id(case) -> str:
    name, seed, iterations, options, _ = case
    opts = ",".join(f"{k}={v}" for k, v in options.items())
    return f"{name}-seed{seed}-{iterations}" + (f"-{opts}" if opts else "")


def assert_same_tree(result, twin, pset) -> None:
    """The planner's tree, best path, trace and iteration count are the twin's, exactly."""
    poses, parents, prims, costs, best = twin.live()
    tree = result.tree
    n = min(len(tree), len(poses))
    same = (
        np.all(tree.poses[:n] == poses[:n], axis=1)
        & (tree.parents[:n] == parents[:n])
        & (tree.primitives[:n] == prims[:n])
        & (tree.costs[:n] == costs[:n])
    )
    first = int(np.argmin(same)) if not same.all() else (None if len(tree) == len(poses) else n)
    assert first is None, (
        f"first differing node {first} of {len(tree)} (planner) / {len(poses)} (twin): planner "
        f"{tree.poses[first] if first < len(tree) else None}, twin {poses[first] if first < len(poses) else None}"
    )
    np.testing.assert_array_equal(tree.poses, poses)
    np.testing.assert_array_equal(tree.costs, costs)
    assert tree.parents.tolist() == parents.tolist()
    assert tree.primitives.tolist() == prims.tolist()
    assert result.stats.iterations == twin.iterations
    assert result.found == (best >= 0)
    if best >= 0:
        chain = tree.branch(best)
        np.testing.assert_array_equal(result.path.nodes, poses[chain])
        assert result.path.indices.tolist() == prims[chain[1:]].tolist()
        assert result.path.cost == float(pset.costs[prims[chain[1:]]].sum())
        assert tree.costs[best] == twin.costs[twin.best]
    assert result.trace.iterations.tolist() == [i for i, _ in twin.trace]
    assert result.trace.costs.tolist() == [c for _, c in twin.trace]


def assert_shows(expected: set, result, twin, iterations: int) -> None:
    """The run exercised what its case says it does."""
    seen = {
        "found": result.found,
        "improved": len(result.trace) >= 2,
        "converged": result.termination is Termination.CONVERGED and twin.iterations < iterations,
    }
    d = twin.details
    if "epochs" in d:
        seen.update(
            freed=d["freed"] > 0 and d["reused"] > 0,
            epochs=result.stats.details["epochs"] >= 2,
            ties=d["witness_ties"] > 0,
            pruned=d["bound_pruned"] > 0,
        )
    else:
        seen["cut"] = d["cut"] > 0
    missing = {what for what in expected if not seen[what]}
    assert not missing, f"the case no longer shows {sorted(missing)}: {d}"


@pytest.mark.parametrize("case", SST_CASES, ids=_case_id)
def test_sst_matches_its_twin(case):
    name, seed, iterations, options, expected = case
    prob = problem(name)
    result = plan_and_validate(prob, "sst", max_iterations=iterations, seed=seed, **options)
    twin = naive_sst(prob, seed, iterations, **options)
    assert_same_tree(result, twin, prob.primitives)
    assert result.stats.details["epochs"] == twin.details["epochs"]
    assert_shows(expected, result, twin, iterations)


@pytest.mark.parametrize("case", AORRT_CASES, ids=_case_id)
def test_aorrt_matches_its_twin(case):
    name, seed, iterations, options, expected = case
    prob = problem(name)
    result = plan_and_validate(prob, "ao-rrt", max_iterations=iterations, seed=seed, **options)
    twin = naive_aorrt(prob, seed, iterations, **options)
    assert_same_tree(result, twin, prob.primitives)
    assert_shows(expected, result, twin, iterations)


def test_the_cases_cover_what_the_twins_are_for():
    """Most runs find a path; SST frees nodes everywhere, starts a second epoch and converges
    somewhere; AO-RRT finds a path and improves it somewhere."""
    sst = [case[4] for case in SST_CASES]
    aorrt = [case[4] for case in AORRT_CASES]
    assert sum("found" in e for e in sst + aorrt) > 0.7 * len(sst + aorrt)
    assert sum("freed" in e for e in sst) >= len(sst) - 1
    for what in ("epochs", "converged", "ties", "improved"):
        assert any(what in e for e in sst)
    assert any({"found", "improved"} <= e for e in aorrt)
    assert {name for name, *_ in SST_CASES + AORRT_CASES} == set(PROBLEMS)
