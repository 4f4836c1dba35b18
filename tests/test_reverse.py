"""Heading-dependent primitive sets and the cost of reversing: a parking manoeuvre the lattice
search finds at an exhaustive search's cost, costs that agree everywhere, and bad penalties."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mprrt
from helpers import plan_and_validate
from mprrt import MotionPrimitive, PrimitiveSet
from mprrt.world import World
from naive import naive_cheapest_chain

HEADINGS = [0.0, math.pi / 2, math.pi, -math.pi / 2]


def _grid_car(cell: float = 0.5, radius: float = 1.0) -> PrimitiveSet:
    """A 4-heading lattice car: forward and reverse straights of one cell and quarter arcs of
    ``radius``, the same in the robot's frame at every heading; every end on the lattice."""
    prims, bins = [], []
    for b, _h in enumerate(HEADINGS):
        tag = f"h{b}"
        for direction, way in ((1, "fwd"), (-1, "rev")):
            prims.append(MotionPrimitive.arc(f"{tag}_{way}_straight", 0.0, cell, direction=direction))
            for k, side in ((1.0, "left"), (-1.0, "right")):
                prims.append(
                    MotionPrimitive.arc(
                        f"{tag}_{way}_{side}", k / radius, radius * math.pi / 2, direction=direction
                    )
                )
            bins += [b] * 3
    return PrimitiveSet(prims, "grid_car", headings=HEADINGS, start_bins=bins, resolution=cell)


def _parking_world() -> World:
    """A room with a dead-end bay 1 m wide at the bottom: entering it forwards leaves the car
    facing the wall with no room to turn, so facing out of it means backing in."""
    left = [[0, 0], [5.5, 0], [5.5, 2.5], [0, 2.5]]
    right = [[6.5, 0], [12, 0], [12, 2.5], [6.5, 2.5]]
    return World([0, 12, 0, 8], [], [left, right], name="parking")


def _parking_problem(pset, **kw) -> mprrt.Problem:
    goal = mprrt.Goal([6.0, 1.0], tolerance=0.3, yaw=math.pi / 2, yaw_tolerance=math.radians(10))
    return mprrt.Problem(_parking_world(), pset, [3.0, 5.0, 0.0], goal, robot=mprrt.Robot.disc(0.3), **kw)


@pytest.mark.parametrize("penalties", [(1.0, 0.0), (2.0, 0.0), (2.0, 3.0), (1.0, 5.0)])
def test_lattice_parks_in_reverse_at_the_exhaustive_search_cost(penalties):
    reverse, gear = penalties
    problem = _parking_problem(_grid_car(), reverse_penalty=reverse, gear_change_penalty=gear)
    result = plan_and_validate(problem, "lattice", max_iterations=10**6)
    assert result.found
    best = naive_cheapest_chain(problem)
    assert result.path.cost == pytest.approx(best, abs=1e-9)
    dirs = result.path.primitive_set.directions[result.path.indices]
    assert dirs[-1] == -1  # it backs into the bay
    changes = int(np.count_nonzero(dirs[1:] != dirs[:-1]))
    raw = result.path.primitive_set.costs[result.path.indices]
    expected = float(np.where(dirs < 0, raw * reverse, raw).sum() + gear * changes)
    assert result.path.cost == pytest.approx(expected, abs=1e-9)
    assert mprrt.validate(result).ok
    # The search keys its cells by direction only when gear changes cost something.
    assert result.stats.details["pruned"] == 0


def test_without_reverse_primitives_the_bay_cannot_be_entered_facing_out():
    full = _grid_car()
    forward = [p for p in full if p.direction > 0]
    bins = [int(full.start_bins[i]) for i, p in enumerate(full) if p.direction > 0]
    pset = PrimitiveSet(forward, "forward_only", headings=HEADINGS, start_bins=bins, resolution=0.5)
    result = mprrt.plan(_parking_problem(pset), "lattice", max_iterations=10**6)
    assert result.status is mprrt.Status.NOT_FOUND
    assert math.isinf(naive_cheapest_chain(_parking_problem(pset)))


@pytest.mark.parametrize("planner", ["rrt", "sst", "ao-rrt"])
def test_sampling_planners_park_and_their_costs_include_the_penalties(planner):
    found = 0
    for seed in range(4):
        problem = _parking_problem(_grid_car(), reverse_penalty=1.5, gear_change_penalty=2.0)
        # Their first paths take at most 1,910 (sst) and 5,359 (ao-rrt) iterations at these seeds.
        budget = {"max_iterations": 10_000} if planner in ("sst", "ao-rrt") else {"max_iterations": 200_000}
        problem.prepare()
        result = plan_and_validate(problem, planner, seed=seed, **budget)
        if not result.found:
            continue
        found += 1
        path, tree = result.path, result.tree
        # The tree's cost of the goal node is the path's cost with the penalties (AO-RRT may
        # hold the pose more than once, at other costs).
        at_end = tree.costs[np.all(tree.poses == path.end, axis=1)]
        assert np.abs(at_end - path.cost).min() <= 1e-9
        assert path.primitive_set.directions[path.indices][-1] == -1
    assert found >= 3


def _one_sided_set() -> PrimitiveSet:
    """At each heading, a different pair: straight plus only a left turn at headings 0 and pi,
    only a right turn at the others, so that a path's turns say which bins it used."""
    prims, bins = [], []
    for b in range(4):
        k = 1.0 if b % 2 == 0 else -1.0
        prims += [
            MotionPrimitive.arc(f"h{b}_straight", 0.0, 0.5),
            MotionPrimitive.arc(f"h{b}_turn", k, math.pi / 2),
        ]
        bins += [b, b]
    return PrimitiveSet(prims, "one_sided", headings=HEADINGS, start_bins=bins, resolution=0.5)


@pytest.mark.parametrize("planner", ["rrt", "rrt-faithful", "sst", "ao-rrt", "lattice"])
def test_every_planner_uses_the_primitives_of_each_node_heading(planner):
    pset = _one_sided_set()
    world = World([0, 12, 0, 12])
    found = 0
    for seed in range(3):
        problem = mprrt.Problem(
            world, pset, [2.0, 2.0, 0.0], mprrt.Goal([9.0, 9.0], 0.5), robot=mprrt.Robot.disc(0.3)
        )
        # (the anytime planners' first paths take at most 157 iterations at these seeds)
        budget = {"max_iterations": 2000} if planner in ("sst", "ao-rrt") else {"max_iterations": 100_000}
        result = plan_and_validate(problem, planner, seed=seed, **budget)
        if not result.found:
            continue
        found += 1
        path = result.path
        for node, p in zip(path.nodes[:-1], path.indices, strict=True):
            assert pset.start_bins[p] == pset.bin_of(node[2])
    assert found >= 2


def test_a_free_start_takes_the_set_headings_as_candidates():
    pset = _grid_car()
    problem = mprrt.Problem(World([0, 12, 0, 12]), pset, [2.0, 2.0], mprrt.Goal([9.0, 9.0], 0.5))
    assert np.allclose(problem.start_poses[:, 2], pset.bin_headings)
    result = plan_and_validate(problem, "lattice", max_iterations=10**6)
    assert result.found and abs(result.path.start[2] - pset.bin_headings).min() < 1e-12


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"reverse_penalty": 0.0}, "reverse_penalty must be greater than 0"),
        ({"reverse_penalty": math.nan}, "reverse_penalty must be finite"),
        ({"reverse_penalty": True}, "reverse_penalty must be a number"),
        ({"reverse_penalty": 1e308}, "at most"),
        ({"gear_change_penalty": -1.0}, "gear_change_penalty must be at least 0"),
        ({"gear_change_penalty": math.inf}, "gear_change_penalty must be finite"),
    ],
)
def test_bad_penalties_name_the_parameter(kw, match):
    with pytest.raises(mprrt.InvalidInputError, match=match):
        _parking_problem(_grid_car(), **kw)


def test_path_file_records_the_cost_model_and_bins(tmp_path):
    from mprrt.pathfile import path_document, path_from_document, read_path_file, write_path_file

    problem = _parking_problem(_grid_car(), reverse_penalty=2.0, gear_change_penalty=3.0)
    result = plan_and_validate(problem, "lattice", max_iterations=10**6)
    doc = path_document(result)
    assert doc["cost_model"] == {"reverse_penalty": 2.0, "gear_change_penalty": 3.0}
    assert doc["primitive_set"]["headings"] == pytest.approx([*HEADINGS[:2], -math.pi, -math.pi / 2])
    write_path_file(doc, tmp_path / "path.json")
    again = path_from_document(read_path_file(tmp_path / "path.json"))
    assert again.cost == pytest.approx(result.path.cost, abs=1e-9)
    assert list(again.primitive_set.start_bins) == list(result.path.primitive_set.start_bins)
