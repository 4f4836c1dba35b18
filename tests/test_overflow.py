"""Checks fail closed on overflow: a NaN or overflowing distance is a collision, never a pass.

Coordinates far enough out to overflow are refused on input (issue 9, item 5); every check
below them also counts a NaN as blocked, which these tests prove by building the geometry
directly or tampering with it past the input checks.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import mprrt
from mprrt import validate_path
from mprrt._core import kernels
from mprrt._core.structs import Body, PackedIndex
from mprrt.cli import main
from mprrt.errors import InvalidInputError, MapFormatError
from mprrt.planning import Goal, Path, Problem
from mprrt.planning._common import primitive_table
from mprrt.primitives import MotionPrimitive, PrimitiveSet, builtin_set, car_set
from mprrt.robot import Robot
from mprrt.validate import _arc_segment, _point_segment
from mprrt.world import Wall, World, map_from_dict
from mprrt.world import index as index_module
from mprrt.world.geometry import point_segment_distance, points_in_polygons, segment_box_distance
from mprrt.world.world import BOUNDS_LIMIT, COORDINATE_LIMIT

HUGE = 1e154  # squares overflow to inf, inf / inf is NaN
BASE = {"bounds": [0, 10, 0, 10], "start": [5, 2, math.pi / 2], "goal": [5, 8]}
UP = [5.0, 1.5, math.pi / 2]  # a start heading straight up through y = 5


def straight_set() -> PrimitiveSet:
    return PrimitiveSet([MotionPrimitive.arc("straight", 0.0, 1.0)], name="S")


def fake_world(walls=(), polygons=()) -> SimpleNamespace:
    """What validate() reads of a world, without World's input checks."""
    return SimpleNamespace(
        bounds=np.array([0.0, 10.0, 0.0, 10.0]), walls=list(walls), polygons=list(polygons)
    )


# --- input limits: refused with the field named --------------------------------------------------

BAD_MAPS = [
    ({"walls": [{"points": [[-HUGE, 5], [HUGE, 5]], "half_width": 0.1}]}, r"walls\[0\].*1e\+16"),
    (
        {"walls": [{"points": [[-2e4, 5], [2e4, 5]], "half_width": 0.1}]},
        r"walls\[0\] point \[-20000, 5\] is more than 1000 times",
    ),
    ({"walls": [{"points": [[0, 5], [1, 5]], "half_width": 1e8}]}, r"walls\[0\] half_width 1e\+08"),
    ({"walls": [{"points": [[0, 5], [1, 5]], "half_width": 1e300}]}, r"walls\[0\].*half_width"),
    ({"polygons": [[[-HUGE, 4], [HUGE, 4], [HUGE, 6], [-HUGE, 6]]]}, r"polygons\[0\] vertex"),
    ({"bounds": [-1e308, 1e308, -1e308, 1e308]}, r"bounds value -1e\+308 .*1e\+09"),
    ({"bounds": [0, 1e200, 0, 1e200]}, r"bounds value 1e\+200 .*1e\+09"),
    ({"start": [1e5, 2, 0]}, r"start position \[100000, 2\]"),
    ({"goal": [5, -1e5]}, r"goal position \[5, -100000\]"),
]


@pytest.mark.parametrize(("fields", "match"), BAD_MAPS)
def test_far_coordinates_are_refused_naming_the_field(fields, match):
    with pytest.raises(MapFormatError, match=match):
        map_from_dict({**BASE, **fields}, "f.yaml")


def test_wall_and_world_limits_through_the_api():
    with pytest.raises(MapFormatError, match="wall point"):
        Wall([[0, 0], [2e16, 0]], 0.1)
    with pytest.raises(MapFormatError, match="wall half_width"):
        Wall([[0, 0], [1, 0]], 1e17)
    with pytest.raises(MapFormatError, match="bounds"):
        World([0, 2 * BOUNDS_LIMIT, 0, 1])
    # At the limits, everything is accepted: 1e3 times the extent out, bounds at 1e9.
    World(
        [0, 10, 0, 10], walls=[Wall([[-1e4, 5], [1e4 + 10, 5]], 1e4)], polygons=[[[0, 0], [1e4, 0], [0, 1]]]
    )
    World([-BOUNDS_LIMIT, BOUNDS_LIMIT, -BOUNDS_LIMIT, BOUNDS_LIMIT], walls=[Wall([[0, 0], [1e12, 0]], 1.0)])
    with pytest.raises(MapFormatError, match="walls"):
        World([0, 10, 0, 10], walls=[Wall([[0, 5], [1.0001e4 + 10, 5]], 0.1)])


def test_absurd_robot_radius_and_goal_tolerance_are_refused():
    world = World([0, 10, 0, 10])
    with pytest.raises(InvalidInputError, match=r"goal tolerance must be at most 1e\+16"):
        Goal([5, 5], tolerance=1e308)
    with pytest.raises(InvalidInputError, match=r"robot radius must be at most 1e\+16, got 1e\+308"):
        Robot.disc(1e308)
    with pytest.raises(InvalidInputError, match=r"robot radius 1e\+15 .*at most 10000"):
        Problem(world, builtin_set("CAR1"), [1, 1, 0], [5, 5], robot=Robot.disc(1e15))
    with pytest.raises(InvalidInputError, match=r"goal tolerance 1e\+15 .*at most 10000"):
        Problem(world, builtin_set("CAR1"), [1, 1, 0], Goal([5, 5], tolerance=1e15))
    assert COORDINATE_LIMIT**2 < 1e308  # squares of the largest accepted sizes are finite


CLI_BAD = [
    ({"walls": [{"points": [[-HUGE, 5], [HUGE, 5]], "half_width": 0.1}]}, [], "walls[0]"),
    ({"polygons": [[[-HUGE, 4], [HUGE, 4], [HUGE, 6], [-HUGE, 6]]]}, [], "polygons[0]"),
    ({"bounds": [-1e308, 1e308, -1e308, 1e308]}, [], "bounds"),
    ({"bounds": [0, 1e200, 0, 1e200]}, [], "bounds"),
    ({}, ["--robot-radius", "1e308"], "robot radius"),
    ({}, ["--goal-tolerance", "1e308"], "goal tolerance"),
    ({}, ["--goal-tolerance", "1e12"], "goal tolerance"),
]


@pytest.mark.parametrize(("fields", "extra", "field"), CLI_BAD)
def test_cli_refuses_with_one_line_and_exit_2(tmp_path, capsys, fields, extra, field):
    import yaml

    f = tmp_path / "f.yaml"
    f.write_text(yaml.safe_dump({**BASE, **fields}), encoding="utf-8")
    out = tmp_path / "out"
    code = main(["plan", "--map", str(f), "--primitives", "CAR1", "--out", str(out), *extra])
    _, err = capsys.readouterr()
    assert code == 2
    assert len(err.strip().splitlines()) == 1, err
    assert field in err and "Traceback" not in err
    assert not out.exists()


# --- NaN and overflow are collisions -------------------------------------------------------------


def test_geometry_gives_nan_not_a_wrong_distance():
    # (5, 5) lies on both segments; the second only overflows its squared length, which made
    # t = x / inf = 0 and the distance that to one end (7.07): a pass.
    segs = np.array([[-HUGE, 5.0, HUGE, 5.0], [0.0, 0.0, 1e200, 1e200], [0.0, 4.0, 10.0, 4.0]])
    d = point_segment_distance(np.array([[5.0, 5.0]]), segs)
    assert np.isnan(d[0, :2]).all() and d[0, 2] == pytest.approx(1.0)
    ax, ay, bx, by = segs.T
    with np.errstate(over="ignore", invalid="ignore"):  # as validate() calls it
        dv = _point_segment(5.0, 5.0, ax, ay, bx, by)
    assert np.isnan(dv[:2]).all() and dv[2] == pytest.approx(1.0)
    # The same segments against a box around (5, 5): they meet it, or cannot be told; never apart.
    box = segment_box_distance(segs, np.full((3, 2), 4.9), np.full((3, 2), 5.1))
    assert all(v == 0.0 or np.isnan(v) for v in box[:2]) and box[2] == pytest.approx(0.9)
    # An overflowing crossing cannot be told: inside (blocked).
    edges = np.array([[-1e308, 0.0, 1e308, 10.0], [1e308, 10.0, -1e308, 0.0]])
    inside = points_in_polygons(np.array([[0.0, 5.0], [np.nan, 5.0]]), edges, np.array([0]))
    assert inside.tolist() == [True, True]


def test_world_clearance_nan_is_a_collision():
    world = World([0, 10, 0, 10], walls=[Wall([[0, 5], [10, 5]], 0.1)])
    pts = np.array([[5.0, 2.0], [5.0, 8.0], [np.nan, 2.0]])
    assert world.is_clear(pts, 0.5).tolist() == [True, True, False]
    assert world.clearance(pts)[2] == -np.inf
    # Past the input checks: an overflowing wall.
    world._edges = np.array([[-HUGE, 5.0, HUGE, 5.0]])
    assert (world.clearance(pts) == -np.inf).all()
    assert not world.is_clear(pts, 0.5).any()


def test_problem_check_nan_clearance_is_invalid_start():
    world = World([0, 10, 0, 10])
    problem = Problem(world, builtin_set("CAR1"), [5, 2, 0], [5, 8])
    assert problem.check() == (None, "")
    world.clearance = lambda pts: np.full(len(pts), np.nan)
    status, message = problem.check()
    assert status == "invalid_start" and "nan" in message


@pytest.mark.parametrize("compiled", [True, False])
def test_point_clear_kernel_fails_closed(compiled):
    world = World([0, 10, 0, 10], walls=[Wall([[-1e4, 5], [1e4, 5]], 0.1)])
    margin = 0.55
    cf, ci = (a.copy() for a in world.collision_index(margin).packed())
    point_clear = kernels.point_clear if compiled else kernels.point_clear.py_func
    pts = [(5.0, 5.7), (5.0, 5.6), (np.nan, 2.0), (2.0, np.nan), (np.inf, 2.0), (2.0, -np.inf), (5.0, 2.0)]
    assert [point_clear(x, y, PackedIndex(cf, ci, margin)) for x, y in pts] == [
        True,
        False,
        False,
        False,
        False,
        False,
        True,
    ]
    assert not point_clear(5.0, 2.0, PackedIndex(cf, ci, math.nan))
    # The wall's ends pushed to 1e154: (5, 5.7) is still 0.6 away, but that overflows.
    cf[kernels.CF_EDGES : kernels.CF_EDGES + 4] = [-HUGE, 5.0, HUGE, 5.0]
    assert not point_clear(5.0, 5.7, PackedIndex(cf, ci, margin))
    assert point_clear(5.0, 2.0, PackedIndex(cf, ci, margin))  # a cell listing nothing needs no distance
    seg = kernels.point_segment_distance if compiled else kernels.point_segment_distance.py_func
    assert math.isnan(seg(5.0, 5.0, 0.0, 0.0, 1e200, 1e200))
    assert seg(5.0, 5.0, 0.0, 4.0, 10.0, 4.0) == pytest.approx(1.0)
    clear_points = kernels.clear_points if compiled else kernels.clear_points.py_func
    assert clear_points(np.array([[5.0, 5.7], [5.0, 2.0]]), PackedIndex(cf, ci, margin)).tolist() == [
        False,
        True,
    ]


@pytest.mark.parametrize("compiled", [True, False])
def test_polygon_and_reach_kernels_fail_closed(compiled):
    def k(f):
        return f if compiled else f.py_func

    cf = np.array([-1e308, 0.0, 1e308, 10.0, 1e308, 10.0, -1e308, 0.0])
    with np.errstate(over="ignore", invalid="ignore"):  # interpreted, numpy warns
        assert k(kernels.point_in_polygon)(0.0, 5.0, cf, 0, 0, 2)
    world = World([0, 10, 0, 10])
    cf, ci = (a.copy() for a in world.collision_index(0.55).packed())
    surely = k(kernels.surely_clear_within)
    grid = PackedIndex(cf, ci, 0.55)
    assert surely(5.0, 5.0, 1.0, grid)
    assert not surely(math.nan, 5.0, 1.0, grid)
    assert not surely(5.0, 5.0, 1.0, PackedIndex(cf, ci, math.nan))
    cf[ci[kernels.CI_CELL_CLEARANCE] :] = math.nan
    assert not surely(5.0, 5.0, 1.0, grid)
    prims = primitive_table(Problem(world, builtin_set("CAR1"), [5, 5, 0], [6, 6]))
    free = k(kernels.primitive_free)
    none = np.zeros((0, 2))
    body = Body(grid, grid, grid, none, grid, grid, none, np.zeros(1, dtype=np.int64), none, False)
    assert free(5.0, 5.0, 0.0, 0, prims, body)
    assert not free(5.0, 5.0, math.nan, 0, prims, body)


def test_index_lists_edges_whose_distance_overflows(monkeypatch):
    world = World([0, 10, 0, 10], walls=[Wall([[0, 5], [10, 5]], 0.1)])

    def distance(segments, lo, hi):  # every edge's distance to every cell overflows
        return np.full(len(segments), np.nan)

    honest = index_module.build_index(world, 0.55)
    monkeypatch.setattr(index_module, "segment_box_distance", distance)
    index = index_module.build_index(world, 0.55)
    # Every cell near the wall lists it (the exact test decides there) and has no bound.
    listing = np.diff(index.cell_start) > 0
    assert listing.sum() > (np.diff(honest.cell_start) > 0).sum()
    assert (index.cell_clearance[listing] == -np.inf).all()
    assert (index.cell_state[listing] == 2).all()
    assert index.is_clear(np.array([[5.0, 5.7], [5.0, 5.3]])).tolist() == [True, False]


def test_validator_counts_nan_as_collision():
    wall = SimpleNamespace(points=np.array([[-HUGE, 5.0], [HUGE, 5.0]]), half_width=0.1)
    world = fake_world(walls=[wall])
    # Straight pieces (GEOS distances, inf here) and arcs (closed-form, NaN here).
    arcs = car_set([(45, 1.0)], 1.0)
    for path in (
        Path.from_indices(UP, straight_set(), [0] * 6),
        Path.from_indices([5.0, 4.0, 1.6], arcs, [1, 1]),
    ):
        report = validate_path(path, world, Robot.disc(0.5))
        assert not report.ok and report.min_clearance == -math.inf
        assert "wall 0 (distance not computable" in report.problems[0]
    # A path that keeps far from it too: the distance is unknown, so it fails.
    along = Path.from_indices([1.0, 2.0, 0.0], straight_set(), [0] * 3)
    assert not validate_path(along, world, Robot.disc(0.5)).ok
    edges = np.array([[-HUGE, 5.0, HUGE, 5.0], [0.0, 0.0, 1e200, 1e200]])
    with np.errstate(over="ignore", invalid="ignore"):  # as validate() calls it
        assert np.isnan(_arc_segment(np.array([[5.0, 4.0, 1.0, 0.0, 1.0]]), edges)).all()


# --- a wall at a large but allowed coordinate is respected ---------------------------------------


def test_wall_out_at_1e4_is_respected_by_planner_and_validator():
    world = World([0, 10, 0, 10], walls=[Wall([[-1e4, 5.0], [6.0, 5.0]], 0.1)])
    problem = Problem(world, builtin_set("CAR1"), [2.0, 2.0, math.pi / 2], [2.0, 8.0], robot=Robot.disc(0.3))
    for planner in ("rrt", "lattice"):
        result = mprrt.plan(problem, planner, max_iterations=20_000, seed=0)
        assert result.found, planner
        report = validate_path(result.path, world, Robot.disc(0.3), goal=problem.goal, start=problem.start)
        assert report.ok, report.problems
        assert report.min_clearance >= 0.3
        assert result.path.nodes[:, 0].max() > 6.1  # it went round the wall's end
    through = Path.from_indices([2.0, 2.0, math.pi / 2], straight_set(), [0] * 6)
    report = validate_path(through, world, Robot.disc(0.3))
    assert not report.ok and "wall 0" in report.problems[0]
    assert not world.is_clear(np.array([[2.0, 5.0]]), 0.3).any()
    assert not world.collision_index(problem.margin).is_clear(np.array([[2.0, 5.0]])).any()
    # A wall across the whole map: no path, as a status.
    closed = World([0, 10, 0, 10], walls=[Wall([[-1e4, 5.0], [1e4, 5.0]], 0.1)])
    problem = Problem(closed, builtin_set("CAR1"), [2.0, 2.0, math.pi / 2], [2.0, 8.0], robot=Robot.disc(0.3))
    result = mprrt.plan(problem, "rrt", max_iterations=3000, seed=0)
    assert not result.found


def test_a_path_file_sample_out_at_1e307_is_a_problem_not_a_crash():
    # Found by the fuzzer: the validator's motion fit overflowed (a RuntimeWarning, an error under
    # the test settings) on a turn-then-straight sample 4e307 out.
    world = mprrt.load_map("maze_small")
    problem = Problem(world, builtin_set("TURTLE3"), world.start, world.goal)
    result = mprrt.plan(problem, seed=0)
    assert result.found and validate_path(result.path, world, Robot.disc(0.5), goal=problem.goal).ok
    from mprrt.pathfile import path_document
    from mprrt.validate import validate_document

    doc = path_document(result, map_label="maze_small")
    entry = next(p for p in doc["primitive_set"]["primitives"] if p["kind"] == "turn_then_straight")
    entry["samples"][-3][0] = 4.0969208207372814e307
    report = validate_document(doc, world)
    assert not report.ok
    assert any("off its turn_then_straight motion" in p for p in report.problems)
