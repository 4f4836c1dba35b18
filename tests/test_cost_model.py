"""The cost model: one reckoning of a chain's cost, which the planners' trees, the paths, the
seeds and the path files all agree with to the last bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mprrt
from helpers import plan_and_validate
from mprrt import MotionPrimitive, PrimitiveSet
from mprrt.errors import InvalidInputError
from mprrt.planning.cost import CostModel
from mprrt.world import World


def _shuttle() -> PrimitiveSet:
    """Forward and reverse straights and arcs of different costs per metre."""
    prims = []
    for direction, way in ((1, "fwd"), (-1, "rev")):
        prims.append(MotionPrimitive.arc(f"{way}_straight", 0.0, 1.0, direction=direction))
        prims.append(MotionPrimitive.arc(f"{way}_left", 0.5, 1.5, direction=direction))
        prims.append(MotionPrimitive.arc(f"{way}_right", -0.5, 1.5, direction=direction))
    return PrimitiveSet(prims, "shuttle")


def _by_hand(pset, indices, reverse, gear):
    """The cost a reader computes with a pencil: one segment at a time."""
    total, before = 0.0, None
    for i in indices:
        d = int(pset.directions[i])
        total += float(pset.costs[i]) * (reverse if d < 0 else 1.0)
        if before is not None and d != before:
            total += gear
        before = d
    return total


@pytest.mark.parametrize("reverse, gear", [(1.0, 0.0), (2.5, 0.0), (1.0, 3.0), (4.0, 0.75)])
def test_a_chain_costs_what_a_pencil_says(reverse, gear):
    pset = _shuttle()
    model = CostModel(reverse, gear)
    rng = np.random.default_rng(7)
    for _ in range(20):
        chain = rng.integers(0, len(pset), size=int(rng.integers(0, 9))).tolist()
        expected = _by_hand(pset, chain, reverse, gear)
        assert model.chain_cost(pset, chain) == pytest.approx(expected, rel=1e-12, abs=1e-12)
        running = model.cumulative_costs(pset, chain)
        assert running.shape == (len(chain) + 1,) and running[0] == 0.0
        assert running[-1] == pytest.approx(expected, rel=1e-12, abs=1e-12)
        assert np.all(np.diff(running) > 0)  # every segment costs something


def test_primitive_costs_weigh_reverse_only_and_are_read_only():
    pset = _shuttle()
    costs = CostModel(reverse_penalty=3.0).primitive_costs(pset)
    forward = pset.directions > 0
    assert np.array_equal(costs[forward], pset.costs[forward])
    assert np.array_equal(costs[~forward], 3.0 * pset.costs[~forward])
    with pytest.raises(ValueError):
        costs[0] = 0.0


def test_direction_keys_only_when_changing_gear_costs_and_can_happen():
    shuttle, car = _shuttle(), mprrt.builtin_set("CAR1")
    assert CostModel(gear_change_penalty=1.0).keys_direction(shuttle)
    assert not CostModel().keys_direction(shuttle)
    assert not CostModel(gear_change_penalty=1.0).keys_direction(car)  # never reverses


def test_the_bound_slope_is_the_cheapest_cost_per_metre():
    pset = _shuttle()
    assert CostModel().cost_per_length(pset) == pytest.approx(1.0)
    assert CostModel(reverse_penalty=0.5).cost_per_length(pset) == pytest.approx(0.5)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"reverse_penalty": 0.0}, "reverse_penalty must be greater than 0"),
        ({"reverse_penalty": math.nan}, "reverse_penalty must be finite"),
        ({"reverse_penalty": True}, "reverse_penalty must be a number"),
        ({"reverse_penalty": 1e308}, r"at most 1e\+06"),
        ({"gear_change_penalty": -1.0}, "gear_change_penalty must be at least 0"),
        ({"gear_change_penalty": math.inf}, "gear_change_penalty must be finite"),
        ({"gear_change_penalty": "1"}, "gear_change_penalty"),
    ],
)
def test_a_bad_penalty_is_named(kwargs, message):
    with pytest.raises(InvalidInputError, match=message):
        CostModel(**kwargs)


@pytest.mark.parametrize(
    "field, message",
    [
        ([2.0], "'cost_model' must be a mapping"),
        ({"reverse_penalty": 1.0, "speed": 2.0}, "'cost_model' must be a mapping"),
        ({"reverse_penalty": 0.0}, "'cost_model.reverse_penalty' must be greater than 0"),
        ({"gear_change_penalty": -2.0}, "'cost_model.gear_change_penalty' must be a number >= 0"),
        ({"reverse_penalty": math.nan}, "'cost_model.reverse_penalty' must be a number >= 0"),
        ({"reverse_penalty": 1e300}, "p.json: field 'cost_model': reverse_penalty must be"),
    ],
)
def test_a_recorded_model_is_checked_naming_its_file(field, message):
    with pytest.raises(InvalidInputError, match=message):
        CostModel.from_document(field, "p.json")


def test_a_recorded_model_reads_back_and_absent_fields_take_their_defaults():
    model = CostModel(2.0, 0.5)
    assert CostModel.from_document(model.document(), "p.json") == model
    assert CostModel.from_document(None, "p.json") == CostModel()
    assert CostModel.from_document({"gear_change_penalty": 1.0}, "p.json") == CostModel(1.0, 1.0)


def _corridor_problem(reverse, gear):
    world = World([0, 20, 0, 6], [], [[[6, 0], [7, 0], [7, 4], [6, 4]]], name="corridor")
    return mprrt.Problem(
        world, _shuttle(), [1.0, 1.0, 0.0], mprrt.Goal([15.0, 1.0], tolerance=1.0),
        robot=mprrt.Robot.disc(0.3), reverse_penalty=reverse, gear_change_penalty=gear,
    )  # fmt: skip


@pytest.mark.parametrize("planner", ["rrt", "sst", "ao-rrt", "lattice"])
def test_the_kernels_add_costs_as_the_model_does(planner):
    """The tree's cost at the path's last node is the model's running sum, bit for bit: the
    kernels take the model's struct and add one segment at a time, as the model does."""
    found = 0
    for seed in range(3):
        problem = _corridor_problem(2.0, 1.5)
        result = plan_and_validate(problem, planner, seed=seed, max_iterations=4000)
        if not result.found:
            continue
        found += 1
        path, model = result.path, problem.cost_model
        running = model.cumulative_costs(path.primitive_set, path.indices, path.nodes)
        rows = np.flatnonzero(np.all(result.tree.poses == path.nodes[-1], axis=1))
        assert rows.size and running[-1] in result.tree.costs[rows].tolist()
        assert path.cost == pytest.approx(running[-1], rel=1e-12)
    assert found >= 2
