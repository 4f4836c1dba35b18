"""The planner registry: one entry per planner, and the views of it the API keeps."""

import dataclasses

import pytest

import mprrt
from mprrt.planning import (
    ANYTIME_PLANNERS,
    AORRT,
    DEFAULT_BUDGETS,
    DEFAULT_TIME_LIMIT,
    KEEP_GOING_ITERATIONS,
    PLANNERS,
    REGISTRY,
    HybridAStar,
    MotionPrimitiveRRT,
    PlannerEntry,
    StableSparseRRT,
    default_budget,
    make_planner,
)
from mprrt.planning.base import Planner
from mprrt.planning.registry import entry_for, planner_entry
from mprrt.planning.warmup import GROUPS


def test_one_entry_per_planner_in_order():
    assert list(REGISTRY) == ["rrt", "rrt-faithful", "sst", "ao-rrt", "lattice"]
    assert [e.cls for e in REGISTRY.values()] == [
        MotionPrimitiveRRT,
        MotionPrimitiveRRT,
        StableSparseRRT,
        AORRT,
        HybridAStar,
    ]
    for name, entry in REGISTRY.items():
        assert isinstance(entry, PlannerEntry) and entry.name == name
        planner = make_planner(name)
        assert isinstance(planner, entry.cls) and planner.name == name
    with pytest.raises(dataclasses.FrozenInstanceError):
        REGISTRY["rrt"].budget = (1, None)
    with pytest.raises(TypeError):
        REGISTRY["astar"] = REGISTRY["rrt"]  # read-only


def test_views_are_derived_from_the_registry():
    assert PLANNERS is REGISTRY
    assert dict(DEFAULT_BUDGETS) == {name: e.budget for name, e in REGISTRY.items()}
    assert dict(DEFAULT_BUDGETS) == {
        "rrt": (None, 10.0),
        "rrt-faithful": (6000, None),
        "sst": (300_000, None),
        "ao-rrt": (100_000, None),
        "lattice": (None, 10.0),
    }
    assert ANYTIME_PLANNERS == ("sst", "ao-rrt") and DEFAULT_TIME_LIMIT == 10.0
    assert KEEP_GOING_ITERATIONS == 50_000 == default_budget("rrt", keep_going=True)[0]
    assert default_budget("rrt-faithful", keep_going=True) == (6000, None)  # only rrt has one


def test_rrt_faithful_is_the_papers_settings_and_takes_no_options():
    assert make_planner("rrt-faithful") == MotionPrimitiveRRT.faithful()
    assert REGISTRY["rrt-faithful"].options == ()
    with pytest.raises(mprrt.InvalidInputError, match=r"'rrt-faithful' takes no options .*'goal_bias'"):
        make_planner("rrt-faithful", goal_bias=0.2)


def test_options_are_the_dataclass_fields_each_with_help():
    for entry in REGISTRY.values():
        fixed = set(entry.fixed)
        names = [f.name for f in dataclasses.fields(entry.cls) if f.name != "name" and f.name not in fixed]
        assert list(entry.options) == names
        for f in entry.fields():
            assert f.metadata.get("help"), f"{entry.cls.__name__}.{f.name} has no help text"
            assert f.default is not dataclasses.MISSING  # every option has a default
    assert REGISTRY["sst"].options[:2] == ("delta_bn", "delta_s")
    assert make_planner("lattice", cell_size=0.1, heading_bins=36) == HybridAStar(
        cell_size=0.1, heading_bins=36
    )


@pytest.mark.parametrize(
    ("name", "options", "match"),
    [
        ("astar", {}, "unknown planner 'astar'; planners are rrt, rrt-faithful, sst, ao-rrt, lattice"),
        ("lattice", {"delta_s": 0.1}, "planner 'lattice' has no option 'delta_s'; its options are cell_size"),
        (
            "sst",
            {"cell_size": 1, "foo": 2},
            "no option 'cell_size', 'foo'; its options are delta_bn, delta_s",
        ),
        ("sst", {"delta_s": 0}, "witness radius"),
        (
            "rrt",
            {"goal_bias": 1.5},
            r"rrt option goal_bias \(goal bias\) must be a finite number in \[0, 1\), got 1.5",
        ),
    ],
)
def test_bad_planner_or_option_is_named(name, options, match):
    with pytest.raises(mprrt.InvalidInputError, match=match):
        make_planner(name, **options)


def test_unknown_planner_budget_is_refused():
    with pytest.raises(mprrt.InvalidInputError, match="unknown planner 'prm'"):
        default_budget("prm")
    with pytest.raises(mprrt.InvalidInputError, match="unknown planner 'prm'"):
        planner_entry("prm")


def test_kernel_groups_are_said_once_and_the_registry_reports_them():
    assert GROUPS == ("rrt", "sst", "ao-rrt", "lattice")
    assert {e.kernels for e in REGISTRY.values()} == set(GROUPS)
    assert REGISTRY["rrt-faithful"].kernels == REGISTRY["rrt"].kernels
    # The planner class is the one place that says it: a planner compiles its own kernels before
    # its clock starts, without reaching up to the registry, which reads them from the class.
    assert "kernels" not in {f.name for f in dataclasses.fields(PlannerEntry)}
    for entry in REGISTRY.values():
        assert entry.kernels == vars(entry.cls)["kernels"]


def test_entry_for_a_planner_object():
    assert entry_for(MotionPrimitiveRRT()) is REGISTRY["rrt"]
    assert entry_for(MotionPrimitiveRRT.faithful()) is REGISTRY["rrt-faithful"]
    assert entry_for(HybridAStar(cell_size=0.5)) is REGISTRY["lattice"]

    @dataclasses.dataclass(frozen=True)
    class Tuned(StableSparseRRT):
        name: str = "tuned"

    class Unknown(Planner):
        name = "unknown"

    assert entry_for(Tuned()) is REGISTRY["sst"]  # by its nearest registered base class
    assert entry_for(Unknown()) is None
