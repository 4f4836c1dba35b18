"""Tests of the independent path validator, mprrt.validate."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import shapely

import helpers
import mprrt
from mprrt.errors import InvalidInputError
from mprrt.planning import Goal, Path, Problem
from mprrt.primitives import MotionPrimitive, PrimitiveSet, car_set, turtle_set
from mprrt.robot import Robot
from mprrt.se2 import compose
from mprrt.validate import FORMAT, ValidationReport, _arc_segment, validate, validate_document, validate_path
from mprrt.world import Wall, World

R = 0.5


def straight_set(length: float = 1.0) -> PrimitiveSet:
    return PrimitiveSet([MotionPrimitive.arc("straight", 0.0, length)], name="S")


def open_world() -> World:
    return World([-10, 20, -10, 20])


def problems_text(report: ValidationReport) -> str:
    return " | ".join(report.problems)


# --- validate(): clearance ------------------------------------------------------------------


def test_clear_path_passes_with_exact_clearance():
    world = World([0, 10, 0, 10], walls=[Wall([[5, 0], [5, 6]], 0.1)])
    path = Path.from_indices([1.0, 8.0, 0.0], car_set([(45, 1.0)], 1.0), [0, 0, 0])
    report = validate_path(path, world, Robot.disc(R), start=[1.0, 8.0, 0.0])
    assert report.ok, report.problems
    assert report.problems == ()
    assert report.reached_goal is None
    # The nearest thing is the left bound, at the start (x = 1).
    assert report.min_clearance == pytest.approx(1.0, abs=1e-12)
    report.raise_if_invalid()


def test_straight_parallel_to_wall_has_the_analytic_clearance():
    world = World([-10, 20, -10, 20], walls=[Wall([[0, 5], [8, 5]], 0.1)])
    path = Path.from_indices([1.0, 3.0, 0.0], straight_set(), [0, 0, 0])
    report = validate_path(path, world, Robot.disc(R))
    assert report.ok
    assert abs(report.min_clearance - 1.9) < 1e-6


def test_clearance_to_a_round_wall_cap_is_exact():
    # Passing above the wall's end: the distance is to the cap's centre minus the half-width,
    # which a buffered polygon would only approximate.
    world = World([-10, 20, -10, 20], walls=[Wall([[5, 0], [5, 6]], 0.1)])
    path = Path.from_indices([3.0, 6.7, 0.0], straight_set(), [0, 0, 0, 0])
    report = validate_path(path, world, Robot.disc(R))
    assert report.min_clearance == pytest.approx(0.6, abs=1e-12)
    # Heading 45 deg on the line 0.9 up-left of the cap point (5, 6), closest at mid-segment.
    n, u = np.array([-1.0, 1.0]) / math.sqrt(2), np.array([1.0, 1.0]) / math.sqrt(2)
    x, y = np.array([5.0, 6.0]) + 0.9 * n - u
    diagonal = Path.from_indices([x, y, math.pi / 4], straight_set(2.0), [0])
    report = validate_path(diagonal, world, Robot.disc(R))
    assert report.min_clearance == pytest.approx(0.8, abs=1e-9)


def test_arc_grazing_a_wall_fails_and_names_the_segment():
    # Straight, then a left half circle of radius 1 around (3, 3): its rightmost point (4, 3)
    # is interior to the arc. The wall's centreline is 0.55 to the right of it.
    pset = PrimitiveSet(
        [MotionPrimitive.arc("straight", 0.0, 1.0), MotionPrimitive.arc("u", 1.0, math.pi)], name="U"
    )
    world = World([-10, 20, -10, 20], walls=[Wall([[4.55, 2.8], [4.55, 3.2]], 0.1)])
    path = Path.from_indices([2.0, 2.0, 0.0], pset, [0, 1])
    report = validate_path(path, world, Robot.disc(R))
    assert not report.ok
    assert report.min_clearance == pytest.approx(0.45, abs=1e-9)
    assert len(report.problems) == 1
    assert "segment 1" in report.problems[0] and "'u'" in report.problems[0]
    assert "wall 0" in report.problems[0]
    assert validate_path(path, world, Robot.disc(0.44)).ok
    with pytest.raises(InvalidInputError, match="segment 1"):
        report.raise_if_invalid()


def test_coarse_arc_bulging_into_a_wall_is_caught_between_samples():
    # A half circle sampled only at its end: the start (2, 2) and the end (2, 4) are clear,
    # but the continuous arc passes through (3, 3), where a thin wall stands.
    coarse = helpers.coarse(MotionPrimitive.arc("u", 1.0, math.pi))
    assert len(coarse.samples) == 1
    pset = PrimitiveSet([coarse])
    world = World([-10, 20, -10, 20], walls=[Wall([[3.0, 2.9], [3.0, 3.1]], 0.01)])
    path = Path.from_indices([2.0, 2.0, 0.0], pset, [0])
    sample_points = np.vstack([path.start[:2], path.poses()[:, :2]])
    assert np.all(world.clearance(sample_points) > 0.5)  # what a sample check would see
    report = validate_path(path, world, Robot.disc(R))
    assert not report.ok
    assert report.min_clearance < 0
    assert "segment 0" in problems_text(report)


def test_coarse_sampled_chord_crossing_a_thin_wall_is_caught():
    # Two far-apart samples either side of a thin wall; the straight chord between them crosses it.
    hop = [[1.5, 0.5, 0.0], [3.0, 0.0, 0.0]]
    coarse = helpers.coarse(MotionPrimitive.sampled("hop", hop), hop)
    assert len(coarse.samples) == 2
    pset = PrimitiveSet([MotionPrimitive.arc("straight", 0.0, 1.0), coarse])
    world = World([-10, 20, -10, 20], walls=[Wall([[4.25, -3.0], [4.25, 3.0]], 0.01)])
    path = Path.from_indices([1.0, 0.0, 0.0], pset, [0, 1])
    sample_points = np.vstack([path.start[:2], path.poses()[:, :2]])
    assert np.all(world.clearance(sample_points) >= 0.5)
    report = validate_path(path, world, Robot.disc(R))
    assert not report.ok
    assert report.min_clearance < 0
    text = problems_text(report)
    assert "segment 1" in text and "segment 0" not in text


def test_leaving_the_bounds_fails():
    world = World([0, 10, 0, 10])
    path = Path.from_indices([2.0, 5.0, math.pi], straight_set(), [0, 0, 0])
    report = validate_path(path, world, Robot.disc(R))
    assert not report.ok
    assert report.min_clearance == pytest.approx(-1.0, abs=1e-12)
    assert "segment 1" in problems_text(report) and "x min" in problems_text(report)
    assert "segment 0" not in problems_text(report)


def test_arc_extent_against_the_bounds_is_analytic():
    # A left half circle of radius 1 from (5, 1) heading 0 peaks at x = 6 mid-arc.
    pset = PrimitiveSet([MotionPrimitive.arc("u", 1.0, math.pi)])
    path = Path.from_indices([5.0, 1.0, 0.0], pset, [0])
    report = validate_path(path, World([0, 6.7, 0.5, 10]), Robot.disc(R))
    assert report.min_clearance == pytest.approx(0.5, abs=1e-12)  # y min at the start
    report = validate_path(path, World([0, 6.4, -5, 10]), Robot.disc(R))
    assert report.min_clearance == pytest.approx(0.4, abs=1e-12)
    assert not report.ok and "x max" in problems_text(report)


def test_polygon_entered_fails():
    square = [[4, 4], [6, 4], [6, 6], [4, 6]]
    world = World([-10, 20, -10, 20], polygons=[square])
    path = Path.from_indices([1.0, 5.0, 0.0], straight_set(), [0, 0, 0, 0])
    report = validate_path(path, world, Robot.disc(R))
    assert not report.ok
    assert report.min_clearance == 0.0
    text = problems_text(report)
    assert "polygon 0" in text and "segment 2" in text and "segment 1" not in text


def test_motion_wholly_inside_a_polygon_fails():
    big = [[0, 0], [10, 0], [10, 10], [0, 10]]
    world = World([-10, 20, -10, 20], polygons=[big])
    for pset in (car_set([(90, 1.0)], 1.0), straight_set(0.5)):
        path = Path.from_indices([5.0, 5.0, 0.0], pset, [len(pset) - 1])
        report = validate_path(path, world, Robot.disc(R))
        assert not report.ok
        assert report.min_clearance == 0.0


def test_polygon_near_an_arc_uses_exact_distance():
    # A square whose left edge is 0.6 to the right of the half circle's rightmost point (4, 3).
    square = [[4.6, 2.0], [6.0, 2.0], [6.0, 4.0], [4.6, 4.0]]
    world = World([-10, 20, -10, 20], polygons=[square])
    path = Path.from_indices([3.0, 2.0, 0.0], PrimitiveSet([MotionPrimitive.arc("u", 1.0, math.pi)]), [0])
    report = validate_path(path, world, Robot.disc(R))
    assert report.ok
    assert report.min_clearance == pytest.approx(0.6, abs=1e-9)


def test_in_place_turn_near_a_wall_is_fine_when_the_centre_is_clear():
    spin = MotionPrimitive.turn_then_straight("spin", math.pi / 2, 0.0)
    forward = MotionPrimitive.turn_then_straight("fwd", 0.0, 0.5)
    pset = PrimitiveSet([spin, forward])
    world = World([-10, 20, -10, 20], walls=[Wall([[5, 0], [5, 6]], 0.1)])
    # Centre 0.55 from the wall's surface: any heading is fine while turning in place.
    path = Path.from_indices([4.35, 3.0, 0.0], pset, [0, 0, 0])
    report = validate_path(path, world, Robot.disc(R))
    assert report.ok, report.problems
    assert report.min_clearance == pytest.approx(0.55, abs=1e-12)
    # Turning back to face the wall and driving 0.5 towards it is not.
    path = Path.from_indices([4.35, 3.0, 0.0], pset, [0, 0, 0, 0, 1])
    report = validate_path(path, world, Robot.disc(R))
    assert not report.ok
    assert "segment 4" in problems_text(report) and "segment 3" not in problems_text(report)


def test_turtle_set_path_passes():
    pset = turtle_set([0, 90, -90], 1.0)
    path = Path.from_indices([2.0, 2.0, 0.0], pset, [0, 1, 0, 2, 0])
    report = validate_path(path, open_world(), Robot.disc(R), start=[2.0, 2.0, 0.0])
    assert report.ok, report.problems


def test_reverse_and_nearly_straight_arcs_chain():
    pset = PrimitiveSet(
        [
            MotionPrimitive.arc("back_left", 1.0, 1.0, direction=-1),
            MotionPrimitive.arc("almost", 1e-9, 2.0),
            MotionPrimitive.arc("back_right", -0.5, 2.0, direction=-1),
        ]
    )
    path = Path.from_indices([5.0, 5.0, 0.3], pset, [0, 1, 2, 1, 0])
    report = validate_path(path, open_world(), Robot.disc(R))
    assert report.ok, report.problems
    assert np.isfinite(report.min_clearance)


def test_reverse_arc_bulge_is_caught():
    # Reverse half circle of radius 1 from (4, 2) heading 0: it swings back through (3, 3).
    pset = PrimitiveSet([helpers.coarse(MotionPrimitive.arc("back_u", 1.0, math.pi, direction=-1))])
    path = Path.from_indices([4.0, 2.0, 0.0], pset, [0])
    assert path.end[:2] == pytest.approx([4.0, 4.0])
    world = World([-10, 20, -10, 20], walls=[Wall([[2.7, 2.9], [2.7, 3.1]], 0.1)])
    report = validate_path(path, world, Robot.disc(R))
    assert report.min_clearance == pytest.approx(0.2, abs=1e-9)
    assert not report.ok


# --- validate(): chain, input, goal ---------------------------------------------------------


def test_broken_chain_fails_and_names_the_segment():
    pset = car_set([(45, 1.0)], 1.0)
    path = Path.from_indices([1.0, 1.0, 0.0], pset, [0, 1, 2, 0])
    nodes = path.nodes.copy()
    nodes[2, 1] += 1e-3
    tampered = Path(path.start, pset, path.indices, nodes)
    report = validate_path(tampered, open_world(), Robot.disc(R))
    assert not report.ok
    text = problems_text(report)
    assert "segment 1" in text and "chain broken" in text and "segment 2" in text
    assert "segment 0" not in text and "segment 3" not in text
    nodes = path.nodes.copy()
    nodes[3, 2] += 0.01
    report = validate_path(Path(path.start, pset, path.indices, nodes), open_world(), Robot.disc(R))
    assert "heading" in problems_text(report)
    assert validate_path(path, open_world(), Robot.disc(R)).ok


def test_start_mismatch_is_reported():
    path = Path.from_indices([1.0, 1.0, 0.0], straight_set(), [0])
    report = validate_path(path, open_world(), Robot.disc(R), start=[1.0, 1.5, 0.0])
    assert not report.ok and "start" in problems_text(report)
    shifted = Path(np.array([0.0, 1.0, 0.0]), path.primitive_set, path.indices, path.nodes)
    assert "path.start" in problems_text(validate_path(shifted, open_world(), Robot.disc(R)))


def test_bad_indices_and_numbers_are_problems_not_exceptions():
    pset = straight_set()
    path = Path(
        np.array([1.0, 1.0, 0.0]), pset, np.array([0, 3]), np.array([[1, 1, 0], [2, 1, 0], [3, 1, 0.0]])
    )
    report = validate_path(path, open_world(), Robot.disc(R))
    assert not report.ok and "outside 0..0" in problems_text(report)
    assert report.min_clearance == -math.inf
    nan_path = Path(np.array([1.0, 1.0, 0.0]), pset, np.array([0]), np.array([[1, 1, 0], [np.nan, 1, 0.0]]))
    report = validate_path(nan_path, open_world(), Robot.disc(R))
    assert not report.ok and "not finite" in problems_text(report)
    bad_shape = Path(np.array([1.0, 1.0, 0.0]), pset, np.array([0, 0]), np.zeros((2, 3)))
    assert not validate_path(bad_shape, open_world(), Robot.disc(R)).ok
    for number in (-1, 0.5):  # a robot is a Robot: a number is refused, not taken for a disc
        with pytest.raises(InvalidInputError, match=r"robot must be a mprrt\.Robot"):
            validate_path(Path.from_indices([1, 1, 0], pset, [0]), open_world(), number)


def test_goal_reached_and_not_reached():
    path = Path.from_indices([1.0, 1.0, 0.0], straight_set(), [0, 0, 0])
    world = open_world()
    report = validate_path(path, world, Robot.disc(R), goal=Goal([4.2, 1.0], 0.5))
    assert report.ok and report.reached_goal is True
    report = validate_path(path, world, Robot.disc(R), goal=Goal([9.0, 9.0], 0.5))
    assert not report.ok and report.reached_goal is False
    assert "goal not reached" in problems_text(report)
    report = validate_path(path, world, Robot.disc(R), goal=Goal([4.0, 1.0], 0.5, yaw=math.pi / 2))
    assert not report.ok and report.reached_goal is False
    assert "heading" in problems_text(report)
    report = validate_path(
        path, world, Robot.disc(R), goal=Goal([4.0, 1.0], 0.5, yaw=0.2, yaw_tolerance=0.25)
    )
    assert report.ok and report.reached_goal is True


# --- validate(): a planning result, and the robot ----------------------------------------------


def walled_problem(**kw) -> Problem:
    world = World([0, 10, 0, 10], walls=[Wall([[5, 0], [5, 6]], 0.1)])
    return Problem(world, car_set([(45, 1.0)], 1.0), [1.0, 2.0, 0.0], Goal([8.0, 2.0], 0.5), **kw)


def test_a_result_validates_as_its_path_in_its_problem():
    problem = walled_problem(robot=Robot.disc(0.4))
    result = mprrt.plan(problem, seed=0)
    assert result.found
    report = validate(result)
    assert report.ok, report.problems
    assert report.reached_goal is True
    explicit = validate_path(
        result.path, problem.world, problem.robot, goal=problem.goal, start=problem.start
    )
    assert report == explicit
    assert report.min_clearance >= 0.4  # the result's own robot, not the default disc
    assert report == validate_path(
        result.path, problem.world, Robot.disc(0.4), goal=problem.goal, start=problem.start
    )


def test_a_result_without_a_path_is_not_ok_and_names_its_status():
    result = mprrt.plan(walled_problem(), max_iterations=1, seed=0)
    assert not result.found
    report = validate(result)
    assert not report.ok and report.reached_goal is False
    assert report.problems == (f"the result has no path (status {result.status.value})",)
    assert "not_found" in report.problems[0]
    with pytest.raises(InvalidInputError, match="no path"):
        report.raise_if_invalid()


@pytest.mark.parametrize("extra", ["world", "robot", "goal", "start"])
def test_a_result_carries_what_validate_would_be_given(extra):
    problem = walled_problem()
    result = mprrt.plan(problem, seed=0)
    given = {"world": problem.world, "robot": problem.robot, "goal": problem.goal, "start": problem.start}
    with pytest.raises(TypeError, match=f"unexpected keyword argument '{extra}'"):
        validate(result, **{extra: given[extra]})
    with pytest.raises(InvalidInputError, match="a planning result is checked by validate"):
        validate_path(result, problem.world, problem.robot)


def test_a_path_alone_is_checked_by_validate_path():
    path = Path.from_indices([1.0, 1.0, 0.0], straight_set(), [0])
    with pytest.raises(InvalidInputError, match=r"takes a planning result .* use validate_path"):
        validate(path)
    with pytest.raises(TypeError, match="robot"):
        validate_path(path, open_world())  # type: ignore[call-arg]
    assert validate_path(path, open_world(), Robot.disc(R)).ok


def test_a_disc_keeps_clear_by_its_radius():
    world = World([0, 10, 0, 10], walls=[Wall([[5, 0], [5, 6]], 0.1)])
    path = Path.from_indices([1.0, 7.0, 0.0], straight_set(), [0] * 6)  # passes 0.9 above the cap
    for radius, ok in ((0.5, True), (0.95, False)):
        report = validate_path(path, world, Robot.disc(radius))
        assert report == validate_path(path, world, robot=Robot.disc(radius))
        assert report.ok is ok
        with pytest.raises(InvalidInputError, match=r"robot must be a mprrt\.Robot"):
            validate_path(path, world, radius)  # a number is not taken for a disc
    assert "less than the robot radius 0.95" in problems_text(validate_path(path, world, Robot.disc(0.95)))


# --- the arc geometry against shapely -------------------------------------------------------


def test_arc_segment_distance_matches_a_dense_polyline():
    rng = np.random.default_rng(7)
    for _ in range(300):
        cx, cy = rng.uniform(-2, 2, 2)
        r = rng.uniform(0.2, 2.0)
        a0 = rng.uniform(-math.pi, math.pi)
        da = rng.uniform(-1.9, 1.9) * math.pi
        edge = rng.uniform(-4, 4, 4)
        if rng.random() < 0.1:
            edge[2:] = edge[:2]  # a degenerate edge
        exact = _arc_segment(np.array([[cx, cy, r, a0, da]]), edge[None, :])[0, 0]
        n = 20000
        ang = a0 + da * np.linspace(0.0, 1.0, n + 1)
        pts = np.column_stack([cx + r * np.cos(ang), cy + r * np.sin(ang)])
        sagitta = r * (1.0 - math.cos(abs(da) / n / 2.0))
        seg = (
            shapely.LineString([edge[:2], edge[2:]])
            if np.any(edge[:2] != edge[2:])
            else shapely.Point(edge[:2])
        )
        poly = shapely.distance(shapely.LineString(pts), seg)
        # Each vertex's distance to the segment, projected and clamped (20,000 shapely points
        # cost this test most of its time).
        a, d = edge[:2], edge[2:] - edge[:2]
        t = np.clip((pts - a) @ d / (d @ d), 0.0, 1.0) if d @ d > 0 else np.zeros(len(pts))
        vertex = np.hypot(*(pts - (a + t[:, None] * d)).T).min()
        assert poly - sagitta - 1e-9 <= exact <= vertex + 1e-9


# --- validate_document() --------------------------------------------------------------------


def describe(p: MotionPrimitive) -> dict:
    entry: dict = {"name": p.name, "kind": p.kind}
    if p.kind == "arc":
        entry.update(curvature=p.curvature, length=p.length)
    elif p.kind == "turn_then_straight":
        entry.update(turn=p.turn, length=p.length)
    entry.update(direction=p.direction, end=p.end.tolist(), cost=p.cost, samples=p.samples.tolist())
    return entry


def make_doc(path: Path, goal: dict, radius: float = R) -> dict:
    pset = path.primitive_set
    poses = [path.start[None, :]]
    for k, i in enumerate(path.indices):
        poses.append(compose(path.nodes[k], pset[int(i)].samples))
    return {
        "format": FORMAT,
        "map": "hand-built",
        "robot_radius": radius,
        "start": path.start.tolist(),
        "goal": goal,
        "reached_goal": True,
        "cost": float(sum(pset[int(i)].cost for i in path.indices)),
        "length": float(sum(pset[int(i)].length for i in path.indices)),
        "primitive_set": {"name": pset.name, "primitives": [describe(p) for p in pset]},
        "segments": [
            {"primitive": int(i), "start": path.nodes[k].tolist(), "end": path.nodes[k + 1].tolist()}
            for k, i in enumerate(path.indices)
        ],
        "poses": np.vstack(poses).tolist(),
        "stats": {"planner": "rrt", "seed": 0, "iterations": 1, "nodes": 1, "time_s": 0.0},
    }


def doc_world() -> World:
    return World([0, 10, 0, 10], walls=[Wall([[5, 0], [5, 6]], 0.1)])


@pytest.fixture
def doc() -> dict:
    pset = PrimitiveSet(
        [
            MotionPrimitive.arc("straight", 0.0, 0.8),
            MotionPrimitive.arc("left", 1.0, math.pi / 4),
            MotionPrimitive.arc("right", -1.0, math.pi / 4),
            MotionPrimitive.arc("back", 0.5, 0.6, direction=-1),
            MotionPrimitive.turn_then_straight("spin", math.pi, 0.5),
            MotionPrimitive.sampled("wiggle", [[0.3, 0.1, 0.2], [0.6, 0.0, 0.0]]),
        ],
        name="mixed",
    )
    path = Path.from_indices([1.0, 8.0, 0.0], pset, [0, 1, 2, 0, 5, 0, 3, 4, 4, 0])
    goal = {"position": path.end[:2].tolist(), "tolerance": 0.5, "yaw": None, "yaw_tolerance": None}
    return make_doc(path, goal)


def test_hand_built_document_passes(doc):
    report = validate_document(doc, doc_world())
    assert report.ok, report.problems
    assert report.reached_goal is True
    assert 0.5 < report.min_clearance < 10
    assert validate_document(doc, doc_world(), check_goal=False).reached_goal is None


def test_document_and_path_give_the_same_clearance():
    pset = car_set([(45, 1.0)], 1.0)
    path = Path.from_indices([1.0, 8.0, 0.0], pset, [0, 1, 2, 2, 1, 0])
    world = doc_world()
    d = make_doc(
        path, {"position": path.end[:2].tolist(), "tolerance": 0.5, "yaw": None, "yaw_tolerance": None}
    )
    assert validate_document(d, world).min_clearance == pytest.approx(
        validate_path(path, world, Robot.disc(R)).min_clearance
    )


def tamper(doc: dict, edit) -> dict:
    out = copy.deepcopy(doc)
    edit(out)
    return out


@pytest.mark.parametrize(
    ("edit", "expect"),
    [
        (
            lambda d: d["segments"][3]["start"].__setitem__(0, d["segments"][3]["start"][0] + 0.01),
            "segment 3",
        ),
        (lambda d: d["primitive_set"]["primitives"][1].__setitem__("curvature", 1.1), "primitive 1 'left'"),
        (lambda d: d.__setitem__("cost", d["cost"] + 0.1), "'cost'"),
        (lambda d: d.__setitem__("length", d["length"] * 1.01), "'length'"),
        (lambda d: d["poses"].pop(5), "poses 4 and 5"),
        (lambda d: d.__setitem__("reached_goal", False), "reached_goal"),
        (lambda d: d["goal"].__setitem__("position", [9.0, 1.0]), "goal not reached"),
        (lambda d: d["goal"].update(yaw=1.0, yaw_tolerance=0.1), "goal heading"),
        (lambda d: d.__setitem__("format", "mprrt-path/2"), "format"),
        (lambda d: d["segments"][2].__setitem__("end", [0.0, 0.0, 0.0]), "segment 2"),
        (lambda d: d["segments"][0].__setitem__("primitive", 17), "segment 0: primitive index 17"),
        (lambda d: d["primitive_set"]["primitives"][0]["samples"][3].__setitem__(1, 0.01), "sample 3"),
        (lambda d: d["primitive_set"]["primitives"][1]["samples"][2].__setitem__(2, 0.5), "sample 2 heading"),
        (
            lambda d: d["primitive_set"]["primitives"][2].__setitem__("end", [0, 0, 0]),
            "primitive 2 'right': end",
        ),
        (lambda d: d["primitive_set"]["primitives"][0]["samples"].pop(4), "samples 3 and 4"),
        (
            lambda d: d["primitive_set"]["primitives"][4].__setitem__("turn", -math.pi / 2),
            "primitive 4 'spin'",
        ),
        (
            lambda d: d["poses"].__setitem__(0, [1.0, 8.01, 0.0]),
            "pose 0 [1, 8.01, 0] is off the path's motion",
        ),
        (lambda d: d["poses"].pop(), "poses are missing"),
        (lambda d: d.__setitem__("start", [1.0, 7.9, 0.0]), "document start"),
        (lambda d: d.__setitem__("robot_radius", 3.0), "robot radius 3"),
    ],
)
def test_tampered_document_fails_naming_the_issue(doc, edit, expect):
    report = validate_document(tamper(doc, edit), doc_world())
    assert not report.ok
    assert expect in problems_text(report), report.problems


def test_document_samples_must_progress_along_the_motion(doc):
    def swap(d):
        s = d["primitive_set"]["primitives"][0]["samples"]
        s[2], s[3] = s[3], s[2]

    report = validate_document(tamper(doc, swap), doc_world())
    assert not report.ok and "backwards" in problems_text(report)


def test_document_clearance_failure_names_the_segment(doc):
    world = World([0, 10, 0, 10], walls=[Wall([[0, 8.6], [2.2, 8.6]], 0.05)])
    report = validate_document(doc, world)
    assert not report.ok
    assert "clearance" in problems_text(report) and "wall 0" in problems_text(report)
    assert report.min_clearance < R


@pytest.mark.parametrize(
    "edit",
    [
        lambda d: d.pop("segments"),
        lambda d: d.pop("primitive_set"),
        lambda d: d.__setitem__("start", "here"),
        lambda d: d.__setitem__("robot_radius", "big"),
        lambda d: d["segments"].__setitem__(1, 7),
        lambda d: d["segments"][1].__setitem__("start", [1, 2]),
        lambda d: d["segments"][1].__setitem__("primitive", "left"),
        lambda d: d["primitive_set"]["primitives"].__setitem__(1, None),
        lambda d: d["primitive_set"]["primitives"][1].pop("curvature"),
        lambda d: d["primitive_set"]["primitives"][1].__setitem__("kind", "spline"),
        lambda d: d["primitive_set"]["primitives"][1].__setitem__("samples", [[0, "a", 1]]),
        lambda d: d["primitive_set"]["primitives"][1].__setitem__("length", math.nan),
        lambda d: d["primitive_set"]["primitives"][1].__setitem__("direction", 2),
        lambda d: d.__setitem__("poses", []),
        lambda d: d.__setitem__("goal", None),
        lambda d: d["goal"].__setitem__("tolerance", -1),
        lambda d: d.__setitem__("cost", None),
    ],
)
def test_malformed_documents_give_problems_not_exceptions(doc, edit):
    report = validate_document(tamper(doc, edit), doc_world())
    assert not report.ok
    assert report.problems


def test_non_mapping_document():
    report = validate_document([1, 2, 3], doc_world())  # type: ignore[arg-type]
    assert not report.ok and "mapping" in report.problems[0]


def test_empty_document_path_is_the_start_only():
    d = {
        "format": FORMAT,
        "robot_radius": R,
        "start": [2.0, 2.0, 0.0],
        "goal": {"position": [2.2, 2.0], "tolerance": 0.5, "yaw": None, "yaw_tolerance": None},
        "reached_goal": True,
        "cost": None,
        "length": None,
        "primitive_set": None,
        "segments": [],
        "poses": [[2.0, 2.0, 0.0]],
    }
    report = validate_document(d, doc_world())
    assert report.ok, report.problems
    assert report.min_clearance == pytest.approx(2.0)


def test_summary_names_the_first_problems_and_counts_the_rest():
    many = ValidationReport(False, tuple(f"segment {i}: bad" for i in range(110_000)), -1.0, None)
    text = many.summary()
    assert text.startswith("segment 0: bad; segment 1: bad;") and "segment 5:" not in text
    assert text.endswith("; ... and 109995 more problems") and "\n" not in text
    assert many.summary(limit=0) == "... and 110000 more problems"
    assert ValidationReport(False, ("a", "b"), -1.0, None).summary(limit=1) == "a; ... and 1 more problem"
    assert ValidationReport(False, ("a", "b"), -1.0, None).summary() == "a; b"
    assert ValidationReport(True, (), 1.0, True).summary() == "no problems"
    with pytest.raises(InvalidInputError, match="limit"):
        many.summary(limit=-1)


# --- planned paths --------------------------------------------------------------------------


@pytest.mark.parametrize("set_name", ["CAR1", "TURTLE2"])
def test_planned_path_on_a_builtin_maze_is_valid(set_name):
    # How long validation takes is measured by benchmarks/validate_speed.py, not asserted here:
    # a wall-clock bound fails on a busy machine and proves nothing on a fast one.
    import mprrt
    from mprrt.pathfile import path_document

    world = mprrt.load_map("maze_large")
    problem = mprrt.Problem(world, mprrt.builtin_set(set_name), world.start, world.goal)
    result = mprrt.plan(problem, seed=0)
    assert result.found
    report = validate(result)
    assert report.ok, report.problems
    assert report.reached_goal is True
    # The continuous clearance can only be below the clearance at the samples.
    sampled = world.clearance(result.path.poses()[:, :2]).min()
    assert report.min_clearance <= sampled + 1e-9
    doc = path_document(result, map_label="maze_large")
    doc_report = validate_document(doc, world)
    assert doc_report.ok, doc_report.problems
    assert doc_report.min_clearance == pytest.approx(report.min_clearance)


def test_a_results_robot_that_is_not_a_robot_fails_closed():
    from types import SimpleNamespace

    path = Path.from_indices([1.0, 1.0, 0.0], straight_set(), [0])
    problem = SimpleNamespace(
        world=open_world(), robot=0.5, goal=None, start=path.start, start_heading_free=False
    )
    report = validate(SimpleNamespace(problem=problem, path=path))
    assert not report.ok and report.min_clearance == -math.inf
    assert "the robot must be a mprrt.Robot, got 0.5" in problems_text(report)
