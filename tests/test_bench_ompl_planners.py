"""OMPL's planners as rows of a sweep (mprrt.bench.ompl_planners); skipped without OMPL, but
for the check that a config naming one says it needs the [ompl] extra."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mprrt
from mprrt.bench import dubins, ompl_checker, ompl_options, ompl_planners
from mprrt.bench.config import config_from_dict
from mprrt.bench.planners import check_planner
from mprrt.bench.runner import deterministic_view, run_spec
from mprrt.bench.store import read_runs
from mprrt.bench.sweep import run_bench
from mprrt.errors import InvalidInputError

needs_ompl = pytest.mark.skipif(not ompl_planners.OMPL_AVAILABLE, reason="needs the [ompl] extra")

BOX = [[-0.3, -0.25], [0.6, -0.25], [0.6, 0.25], [-0.3, 0.25]]


def config(planners, *, seeds=3, budget=None, robot=None, maps=None, primitives=("CAR1",)):
    doc = {
        "seeds": seeds,
        "budget": budget or {"max_iterations": 2000},
        "maps": maps or ["maze_small"],
        "primitives": list(primitives),
        "planners": planners,
    }
    if robot is not None:
        doc["robot"] = robot
    return config_from_dict(doc, "test.yaml", None)


def sweep(tmp_path, cfg):
    run_bench(cfg, tmp_path, jobs=1, report=False, progress=False)
    return list(read_runs(tmp_path / "runs.jsonl").values())


def by_planner(records):
    out: dict[str, list[dict]] = {}
    for rec in records:
        out.setdefault(rec["spec"]["planner"]["name"], []).append(rec)
    return out


def test_without_ompl_a_config_naming_an_ompl_planner_asks_for_the_extra(monkeypatch):
    monkeypatch.setattr(ompl_planners, "OMPL_AVAILABLE", False)
    # The message names the planner asked for: a config's error says which row needs OMPL.
    with pytest.raises(InvalidInputError, match=r"OMPL planner oc\.KPIECE1 needs the \[ompl\] extra"):
        check_planner("oc.KPIECE1", {})
    with pytest.raises(InvalidInputError, match=r"og\.RRT needs .*pip install 'mprrt\[ompl\]'"):
        ompl_planners.solve_ompl(None, {"planner": {"name": "og.RRT"}}, 1.0)
    # A typo is a typo, installed or not: the supported names are listed.
    with pytest.raises(InvalidInputError, match=r"oc\.RRTT.*oc\.RRT, oc\.KPIECE1"):
        check_planner("oc.RRTT", {})


def test_dubins_words_find_the_straight_and_the_u_turn():
    words = ompl_planners.dubins_words((0.0, 0.0, 0.0), (5.0, 0.0, 0.0), 1.0)
    best = min(words, key=lambda w: sum(p[1] for p in w))
    assert [(t, round(length, 12)) for t, length in best] == [(1, 0.0), (0, 5.0), (1, 0.0)]
    # Back where it came from, two radii to the left: a half turn of length pi.
    words = ompl_planners.dubins_words((0.0, 0.0, 0.0), (0.0, 2.0, math.pi), 1.0)
    best = min(words, key=lambda w: sum(p[1] for p in w))
    assert sum(p[1] for p in best) == pytest.approx(math.pi)
    assert [t for t, length in best if length > 1e-9] == [1]


def test_dubins_radius_refuses_sets_a_dubins_car_cannot_drive():
    assert ompl_planners.dubins_radius(mprrt.builtin_set("CAR2")) == pytest.approx(0.5)
    with pytest.raises(InvalidInputError, match=r"'TURTLE1'.*oc\.\* planner"):
        ompl_planners.dubins_radius(mprrt.builtin_set("TURTLE1"))


@needs_ompl
def test_rebuilt_dubins_curves_are_ompls_own():
    from ompl import base as ob

    space = ob.DubinsStateSpace(1.3)
    a, b, probe = space.allocState(), space.allocState(), space.allocState()
    rng = np.random.default_rng(7)
    for k in range(300):
        p = rng.uniform(-4, 4, 3)
        q = p + rng.normal(0, 0.4, 3) if k % 3 == 0 else rng.uniform(-4, 4, 3)  # near pairs too
        ompl_planners._set_pose(a, p)
        ompl_planners._set_pose(b, q)
        pieces = dubins.dubins_pieces(space, a, b, 1.3)
        word = [(t, length) for t, length in pieces]
        total = sum(length for _, length in word)
        assert total == pytest.approx(space.distance(a, b), abs=1e-9)
        for t in (0.3, 0.6, 1.0):
            space.interpolate(a, b, t, probe)
            x, y, th = dubins.point_along(dubins.state_pose(a), word, 1.3, t * total)
            assert math.hypot(x - probe.getX(), y - probe.getY()) < 1e-6
            assert abs(math.remainder(th - probe.getYaw(), 2 * math.pi)) < 1e-6


@needs_ompl
def test_check_ompl_planner_names_unknown_planners_and_parameters():
    assert check_planner("og.RRT", {"range": 2.0, "goal_bias": 0.1}) == {"range": 2.0, "goal_bias": 0.1}
    with pytest.raises(InvalidInputError, match=r"'og\.Nope'.*og\.RRTConnect"):
        ompl_planners.check_ompl_planner("og.Nope", {})
    with pytest.raises(InvalidInputError, match=r"'rnage'.*goal_bias, intermediate_states, range"):
        check_planner("og.RRT", {"rnage": 2.0})
    with pytest.raises(InvalidInputError, match=r"'goal_bias' cannot be set.*none"):
        check_planner("oc.KPIECE1", {"goal_bias": 0.1})
    with pytest.raises(InvalidInputError, match=r"'goal_bias' must be a finite number from 0 to 1"):
        check_planner("og.RRT", {"goal_bias": 1.5})
    with pytest.raises(InvalidInputError, match=r"'intermediate_states' must be true or false"):
        check_planner("og.RRTConnect", {"intermediate_states": 3})
    # In a config the message names the file, the entry and the option.
    with pytest.raises(
        InvalidInputError, match=r"test\.yaml: planners\[1\]\.options\.x: og\.RRTstar has no parameter 'x'"
    ):
        config(["rrt", {"planner": "og.RRTstar", "options": {"x": 1}}])


@needs_ompl
def test_options_reach_the_planner():
    info = ompl_planners.OMPL_PLANNERS["og.RRTstar"]
    with ompl_planners._quiet():
        planner = ompl_planners._new_planner(info, ompl_planners._probe_space_information("geometric"))
        ompl_options.apply_options(planner, "og.RRTstar", {"range": 1.5, "rewire_factor": 2.0})
        settings = ompl_options.declared(planner)
    assert float(settings["range"]) == 1.5 and float(settings["rewire_factor"]) == 2.0


@needs_ompl
def test_a_sweep_runs_ompl_planners_beside_mprrts_and_validates_every_path(tmp_path):
    # Iteration budgets, so that what is found is the same on any machine: the first paths take
    # 1,079-1,724 (oc.RRT), 977-1,086 (oc.KPIECE1, which misses at seed 2), 390-679 (og.RRT) and
    # 104-430 (og.BKPIECE1) iterations; og.RRTstar finds at seeds 0 and 1 within its 700.
    names = ["rrt", "oc.RRT", "oc.KPIECE1", "og.RRT", "og.BKPIECE1"]
    star = {"planner": "og.RRTstar", "budget": {"max_iterations": 700}}
    runs = by_planner(sweep(tmp_path, config([*names, star], budget={"max_iterations": 5000})))
    assert sorted(runs) == sorted([*names, "og.RRTstar"])
    for name, records in runs.items():
        assert len(records) == 3
        for rec in records:
            assert rec["status"] in ("found", "not_found"), (name, rec["error"])
            assert 0 < rec["iterations"] <= rec["spec"]["budget"]["max_iterations"] and rec["nodes"] > 0
            assert rec["found"] == (rec["status"] == "found")
            if rec["found"]:
                assert rec["valid"] is not None and rec["cost"] > 0  # every path is validated
                if not rec["valid"]:
                    assert rec["problems"]
            else:
                assert rec["valid"] is None and rec["termination"] == "iterations"
    for name in ("oc.RRT", "oc.KPIECE1"):  # the propagator certifies every motion
        assert all(rec["valid"] for rec in runs[name] if rec["found"])
    assert sum(rec["found"] for rec in runs["oc.RRT"]) >= 2
    assert sum(rec["found"] and rec["valid"] for rec in runs["og.RRT"]) >= 2
    for rec in runs["oc.RRT"] + runs["og.RRT"]:
        assert rec["anytime"] is False and rec["trace"] is None
        assert rec["termination"] == ("goal" if rec["found"] else "iterations")
    found = [rec for rec in runs["og.RRTstar"] if rec["found"]]
    assert found and all(rec["anytime"] for rec in runs["og.RRTstar"])
    for rec in found:
        costs, times = rec["trace"]["cost"], rec["timing"]["trace_time_s"]
        assert costs == sorted(costs, reverse=True) and len(set(costs)) == len(costs)
        assert costs[-1] == pytest.approx(rec["cost"]) and rec["valid"]
        assert 0 < times[0] == rec["timing"]["first_time_s"] and times[-1] <= rec["timing"]["time_s"] + 1e-9
        assert rec["termination"] == "iterations" and rec["iterations"] == 700


@needs_ompl
def test_a_time_budget_ends_ompl_runs_on_the_clock(tmp_path):
    """Under a time limit alone an anytime planner runs until the clock says stop, and the run
    says so; nothing here depends on what a machine of some speed finds in the time."""
    runs = by_planner(sweep(tmp_path, config(["og.RRTstar", "oc.RRT"], seeds=1, budget={"time_limit": 0.2})))
    (star,), (control,) = runs["og.RRTstar"], runs["oc.RRT"]
    assert star["termination"] == "time" and star["timing"]["time_s"] >= 0.2 and star["iterations"] > 0
    assert control["termination"] == ("goal" if control["found"] else "time")
    for rec in (star, control):
        assert rec["status"] in ("found", "not_found"), rec["error"]
        assert rec["valid"] is (True if rec["found"] else None), rec["problems"]


@needs_ompl
def test_control_planners_keep_a_polygon_robot_clear(tmp_path):
    # (the first paths take 957 and 1,964 iterations)
    runs = sweep(
        tmp_path, config(["oc.RRT"], seeds=2, budget={"max_iterations": 10_000}, robot={"footprint": BOX})
    )
    assert sum(rec["found"] for rec in runs) >= 1
    for rec in runs:
        assert rec["status"] in ("found", "not_found")
        assert rec["valid"] is (True if rec["found"] else None), rec["problems"]


@needs_ompl
def test_runner_catches_an_ompl_path_through_a_wall(tmp_path, monkeypatch):
    # Tampered: every pose passes, so og.RRT drives through the maze's walls; the runner's
    # independent validation must say so.
    monkeypatch.setattr(ompl_checker.PackedChecker, "pose_ok", lambda self, x, y, yaw: True)
    runs = sweep(tmp_path, config(["og.RRT"], seeds=1, budget={"max_iterations": 2000}))
    (rec,) = runs
    assert rec["found"] and rec["valid"] is False
    assert any("wall" in p for p in rec["problems"])


@needs_ompl
def test_iteration_budgets_repeat_and_are_honoured():
    cfg = config(["oc.RRT", "og.RRTstar"], seeds=1, budget={"max_iterations": 300})
    first = [run_spec(spec.data, spec.timeout) for spec in cfg.runs]
    again = [run_spec(spec.data, spec.timeout) for spec in cfg.runs]
    assert [deterministic_view(r) for r in first] == [deterministic_view(r) for r in again]
    control, star = first
    assert control["iterations"] == 300 or control["termination"] == "goal"
    assert star["iterations"] == 300 and star["termination"] == "iterations"


@needs_ompl
def test_heading_bins_goal_headings_and_bad_starts():
    from mprrt.primitives.lattice_generator import generate_lattice

    world = mprrt.load_map("maze_small")
    lattice = generate_lattice("ackermann", 1.0, 0.25, 16)
    # An iteration budget (the path takes 12,202 at seed 3); the timeouts below are hang guards.
    data = {"planner": {"name": "oc.RRT", "options": {}}, "budget": {"time_limit": None, "max_iterations": 30_000},
            "seed": 3}  # fmt: skip
    # A lattice's primitives apply at their own headings only: the validator checks the bins.
    problem = mprrt.Problem(world, lattice, [-8, -8, 0], mprrt.Goal([8, -8], 0.5, yaw=math.pi / 2))
    out = ompl_planners.solve_ompl(problem, data, 600.0)
    assert set(out) == {"result", "path", "status", "termination", "message", "iterations", "nodes", "anytime",
                        "time_s", "trace"}  # fmt: skip
    assert out["status"] == "found" and out["result"] is None
    report = mprrt.validate_path(out["path"], world, problem.robot, goal=problem.goal)
    assert report.ok and report.reached_goal, report.problems
    assert abs(math.remainder(out["path"].end[2] - math.pi / 2, 2 * math.pi)) <= math.radians(15) + 1e-9
    # A set a Dubins car cannot drive is refused before anything runs.
    turtle = mprrt.Problem(world, mprrt.builtin_set("TURTLE1"), [-8, -8, 0], [8, -8])
    with pytest.raises(InvalidInputError, match="Dubins"):
        ompl_planners.solve_ompl(turtle, {**data, "planner": {"name": "og.RRT", "options": {}}}, 10.0)
    # A start in a wall is a status, as for mprrt's planners.
    walled = mprrt.Problem(world, mprrt.builtin_set("CAR1"), [0, 0, 0], [8, -8])
    if walled.check()[0] is None:  # pragma: no cover - the maze's centre is a wall
        pytest.skip("the maze's centre is free")
    out = ompl_planners.solve_ompl(walled, data, 10.0)
    assert out["status"] == "invalid_start" and out["path"] is None and out["message"]
