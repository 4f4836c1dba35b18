"""The independent validator with polygon footprints, heading-dependent sets and the cost model.

The footprint check is compared with dense sampling: footprints placed by shapely at many poses
along each motion, the poses built here from the primitives' public descriptions (not the
validator's own motion code).
"""

from __future__ import annotations

import copy
import itertools
import json
import math
import warnings
from types import SimpleNamespace

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import helpers
import mprrt
from mprrt import validate_path
from mprrt.pathfile import path_document, primitive_set_document, read_path_file, write_path_file
from mprrt.planning import Goal, Path, Problem
from mprrt.primitives import MotionPrimitive, PrimitiveSet
from mprrt.primitives.primitive import arc_poses
from mprrt.robot import FootprintWarning, Robot
from mprrt.se2 import compose, wrap_angle
from mprrt.validate import FORMAT, footprint, validate, validate_document
from mprrt.validate.footprint import _footprint_problems, _read_vertices
from mprrt.validate.motions import _Prim, _prim_from_object
from mprrt.world import Wall, World
from mprrt.world.occupancy import OccupancyGrid

CAR = [[-0.3, -0.3], [0.9, -0.3], [0.9, 0.3], [-0.3, 0.3]]
STEP = 2e-3  # dense sampling: largest body-point travel between consecutive dense poses


def polygon_robot(vertices) -> Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FootprintWarning)
        return Robot.polygon(vertices)


def text(report) -> str:
    return " | ".join(report.problems)


def one_set(prim: MotionPrimitive) -> PrimitiveSet:
    return PrimitiveSet([prim], name=prim.name)


# --- dense sampling, independent of the validator ------------------------------------------


def dense_local(p: MotionPrimitive, reach: float) -> np.ndarray:
    """Local poses along ``p``, body points moving at most STEP between consecutive ones."""
    if p.kind == "arc":
        n = max(2, math.ceil(p.length * (1.0 + reach * abs(p.curvature)) / STEP))
        return arc_poses(p.curvature, p.direction * p.length * np.linspace(0.0, 1.0, n + 1))
    if p.kind == "turn_then_straight":
        m = max(2, math.ceil(reach * abs(p.turn) / STEP))
        turn = np.column_stack([np.zeros(m + 1), np.zeros(m + 1), p.turn * np.linspace(0.0, 1.0, m + 1)])
        n = max(2, math.ceil(p.length / STEP))
        d = p.direction * p.length * np.linspace(0.0, 1.0, n + 1)
        ahead = np.column_stack([d * math.cos(p.turn), d * math.sin(p.turn), np.full(n + 1, p.turn)])
        return np.vstack([turn, ahead])
    full = np.vstack([np.zeros((1, 3)), p.samples])
    parts = []
    for a, b in itertools.pairwise(full):
        dyaw = float(wrap_angle(b[2] - a[2]))
        n = max(2, math.ceil((math.hypot(*(b[:2] - a[:2])) + reach * abs(dyaw)) / STEP))
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        parts.append(np.column_stack([a[:2] + t * (b[:2] - a[:2]), a[2] + t[:, 0] * dyaw]))
    return np.vstack(parts)


def dense_poses(path: Path, reach: float) -> list[np.ndarray]:
    """World poses along each segment of ``path``."""
    return [
        compose(path.nodes[k], dense_local(path.primitive_set[int(i)], reach))
        for k, i in enumerate(path.indices)
    ]


def dense_clearance(world: World, vertices, poses: np.ndarray) -> tuple[float, float]:
    """Least footprint clearance over ``poses`` and the largest area it overlaps a polygon or
    cell by (walls and bounds overlap as a negative clearance)."""
    verts = np.asarray(vertices, dtype=float)
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    vx = poses[:, :1] + c * verts[:, 0] - s * verts[:, 1]
    vy = poses[:, 1:2] + s * verts[:, 0] + c * verts[:, 1]
    feet = shapely.polygons(np.stack([vx, vy], axis=-1))
    b = world.bounds
    least = np.minimum.reduce([vx.min(1) - b[0], b[1] - vx.max(1), vy.min(1) - b[2], b[3] - vy.max(1)])
    for wall in world.walls:
        least = np.minimum(least, shapely.distance(feet, shapely.LineString(wall.points)) - wall.half_width)
    solids = [shapely.Polygon(p) for p in world.polygons]
    if world.grid is not None:
        g = world.grid
        iy, ix = np.nonzero(g.occupied)
        x0, y0 = g.origin[0] + ix * g.resolution, g.origin[1] + iy * g.resolution
        if len(ix):
            solids.append(shapely.union_all(shapely.box(x0, y0, x0 + g.resolution, y0 + g.resolution)))
    overlap = 0.0
    for solid in solids:
        least = np.minimum(least, shapely.distance(feet, solid))
        overlap = max(overlap, float(shapely.area(shapely.intersection(feet, solid)).max()))
    return float(least.min()), overlap


# --- random scenes --------------------------------------------------------------------------


def mixed_set() -> PrimitiveSet:
    return PrimitiveSet(
        [
            MotionPrimitive.arc("straight", 0.0, 1.0),
            MotionPrimitive.arc("left", 1.2, 0.8),
            MotionPrimitive.arc("right", -0.8, 1.0),
            MotionPrimitive.arc("back_left", 1.0, 0.6, direction=-1),
            MotionPrimitive.turn_then_straight("spin", 2.0, 0.0),
            MotionPrimitive.turn_then_straight("turn_go", -0.7, 0.6),
            # Given by two poses: the motion between them is straight, turning at a constant rate.
            MotionPrimitive.sampled("hop", [[0.5, 0.3, 0.6], [1.0, 0.2, -0.4]]),
        ],
        name="mixed",
    )


def random_footprint(rng: np.random.Generator) -> np.ndarray:
    kind = rng.integers(3)
    if kind == 0:  # a rectangle, the reference point anywhere near it (even outside)
        x0, y0 = rng.uniform(-0.8, 0.1), rng.uniform(-0.5, 0.0)
        return _rectangle(x0, y0, rng.uniform(0.2, 1.2), rng.uniform(0.1, 0.6))
    if kind == 1:  # an L
        a, b, t = rng.uniform(0.5, 1.0), rng.uniform(0.4, 0.9), rng.uniform(0.1, 0.3)
        return np.array([[0, 0], [a, 0], [a, t], [t, t], [t, b], [0, b]]) - rng.uniform(0.0, 0.3, 2)
    ang = np.sort(rng.uniform(0, 2 * np.pi, 3))
    return np.column_stack([np.cos(ang), np.sin(ang)]) * rng.uniform(0.2, 0.6)


def _rectangle(x0: float, y0: float, w: float, h: float) -> np.ndarray:
    return np.array([[x0, y0], [x0 + w, y0], [x0 + w, y0 + h], [x0, y0 + h]])


def random_scene(seed: int, grid: bool = False) -> tuple[World, np.ndarray, Path]:
    rng = np.random.default_rng(seed)
    walls = [Wall(rng.uniform(1, 7, (rng.integers(2, 4), 2)), rng.uniform(0.01, 0.1)) for _ in range(2)]
    polys = []
    for _ in range(2):
        ang = np.sort(rng.uniform(0, 2 * np.pi, 4))
        polys.append(
            rng.uniform(1.5, 6.5, 2) + rng.uniform(0.2, 0.6) * np.column_stack([np.cos(ang), np.sin(ang)])
        )
    occ = None
    if grid:
        cells = rng.random((40, 40)) < 0.02
        occ = OccupancyGrid(cells, 0.2, [0.0, 0.0])
        walls, polys = walls[:1], polys[:1]
    world = World([0, 8, 0, 8], walls, polys, grid=occ)
    pset = mixed_set()
    start = np.array([*rng.uniform(2.0, 6.0, 2), rng.uniform(-math.pi, math.pi)])
    path = Path.from_indices(start, pset, rng.integers(0, len(pset), rng.integers(2, 5)))
    return world, random_footprint(rng), path


def check_against_dense(world: World, verts: np.ndarray, path: Path) -> str:
    """Compare the verdict with dense sampling, segment by segment; return the outcome."""
    robot = polygon_robot(verts)
    report = validate_path(path, world, robot)
    reach = robot.reach
    least, overlap = math.inf, 0.0
    for k, poses in enumerate(dense_poses(path, reach)):
        d, area = dense_clearance(world, verts, poses)
        least, overlap = min(least, d), max(overlap, area)
        named = f"segment {k} " in text(report)
        if d > 0.01:
            assert not named, (k, d, report.problems)
        if d < -1e-3 or area > 1e-6:
            assert named, (k, d, area, report.problems)
    # The validator's clearance is measured at poses of the motion: never below its true least.
    assert report.min_clearance >= least - STEP / 2 - 1e-9
    if report.ok:
        # Certified: no dense pose collides, and the least found is within half an interval's
        # L (0.05 at most) of the true least.
        assert least >= -1e-9 and overlap <= 1e-9
        assert report.min_clearance <= least + 0.025 + 1e-9
        return "ok"
    return "clear" if least > 0.01 else "hit" if least < -1e-3 or overlap > 1e-6 else "close"


def test_the_verdict_agrees_with_dense_sampling_on_random_worlds():
    outcomes = [check_against_dense(*random_scene(seed)) for seed in range(100)]
    # Both verdicts occur, so the agreement is not vacuous.
    assert outcomes.count("ok") >= 5 and outcomes.count("hit") >= 5, outcomes
    assert "clear" not in outcomes  # a motion clearly clear is certified


def test_the_verdict_agrees_with_dense_sampling_on_random_grids():
    outcomes = [check_against_dense(*random_scene(seed, grid=True)) for seed in range(1000, 1040)]
    assert outcomes.count("ok") >= 3 and outcomes.count("hit") >= 3, outcomes


@settings(max_examples=60, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1), st.booleans())
def test_a_certified_path_never_collides_under_dense_sampling(seed, grid):
    check_against_dense(*random_scene(seed, grid=grid))


def scaled(verts: np.ndarray, f: float) -> np.ndarray:
    return np.asarray(verts) * f


def near_contact(seed: int, target: float, walls_only: bool) -> tuple[World, np.ndarray, Path, float] | None:
    """A random scene with the footprint scaled (about the reference point) until the dense
    least clearance is ``target``, by bisection on the scale; None if it never crosses it."""
    world, verts, path = random_scene(seed)
    if walls_only:
        world = World(world.bounds, world.walls)
    poses = np.vstack(dense_poses(path, 3.0))  # dense enough for any scale up to a reach of 3
    lo, hi = 0.05, 3.0 / np.hypot(*verts.T).max()

    def least(f: float) -> float:
        return dense_clearance(world, scaled(verts, f), poses)[0]

    if not (least(lo) > target > least(hi)):
        return None
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        d = least(mid)
        if abs(d - target) < 1e-4:
            return world, scaled(verts, mid), path, d
        lo, hi = (mid, hi) if d > target else (lo, mid)
    return None


def test_near_contact_the_verdict_agrees_with_dense_sampling():
    found = {+1: 0, -1: 0}
    for seed in range(14):
        for sign in (+1, -1):
            scene = near_contact(seed, sign * 0.004, walls_only=sign < 0)
            if scene is None:
                continue
            world, verts, path, d = scene
            report = validate_path(path, world, polygon_robot(verts))
            # 0.004 clear is certified (the halving refines where it is close); 0.004 into a
            # wall is a collision; either way the least found is close to the dense least.
            assert report.ok is (sign > 0), (seed, d, report.problems)
            assert d - STEP / 2 - 1e-9 <= report.min_clearance <= d + 0.025
            found[sign] += 1
    assert found[+1] >= 4 and found[-1] >= 4, found


# --- hand-made cases --------------------------------------------------------------------------


def test_a_rectangle_sliding_past_a_wall_corner_between_samples_is_caught():
    box = polygon_robot([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    world = World([-5, 10, -5, 5], walls=[Wall([[2.0, 0.45], [2.0, 3.0]], 0.01)])
    for prim in (
        helpers.coarse(MotionPrimitive.arc("long", 0.0, 4.0)),
        helpers.coarse(MotionPrimitive.sampled("hop", [[4.0, 0.0, 0.0]])),
    ):
        path = Path.from_indices([0.0, 0.0, 0.0], one_set(prim), [0])
        # At the samples (start and end) the body is well clear of the wall.
        assert dense_clearance(world, box.vertex_array, np.vstack([path.start, path.poses()]))[0] > 1.0
        report = validate_path(path, world, box)
        assert not report.ok
        assert "segment 0" in text(report) and "collides with wall 0" in text(report)
        # The body crosses the wall's centreline: distance 0 less the half-width.
        assert report.min_clearance == pytest.approx(-0.01, abs=1e-9)
    # Passing 0.07 lower clears the wall's rounded end by 0.01: certified.
    path = Path.from_indices(
        [0.0, -0.07, 0.0], one_set(helpers.coarse(MotionPrimitive.arc("long", 0.0, 4.0))), [0]
    )
    report = validate_path(path, world, box)
    assert report.ok, report.problems
    assert report.min_clearance == pytest.approx(0.01, abs=1e-9)


def test_a_long_thin_robot_turning_in_place_into_a_wall_is_caught():
    stick = polygon_robot([[-0.05, -0.05], [2.0, -0.05], [2.0, 0.05], [-0.05, 0.05]])
    spin = one_set(helpers.coarse(MotionPrimitive.turn_then_straight("spin", math.pi / 2, 0.0)))
    assert len(spin[0].samples) == 1  # sampled at its end only
    world = World([-5, 5, -5, 5], walls=[Wall([[1.0, 0.5], [1.0, 1.0]], 0.01)])
    path = Path.from_indices([0.0, 0.0, 0.0], spin, [0])
    ends = np.vstack([path.start, path.poses()])
    assert dense_clearance(world, stick.vertex_array, ends)[0] > 0.3
    report = validate_path(path, world, stick)
    assert not report.ok and "collides with wall 0" in text(report)
    # Turning the other way sweeps the empty side: certified, the clearance is the tip's.
    back = one_set(helpers.coarse(MotionPrimitive.turn_then_straight("spin", -math.pi / 2, 0.0)))
    report = validate_path(Path.from_indices([0.0, 0.0, 0.0], back, [0]), world, stick)
    assert report.ok, report.problems
    least, _ = dense_clearance(
        world, stick.vertex_array, dense_poses(Path.from_indices([0, 0, 0.0], back, [0]), 2.0)[0]
    )
    assert report.min_clearance == pytest.approx(least, abs=0.03)


def test_a_disc_check_of_the_reach_would_refuse_what_the_footprint_passes():
    # A long thin robot driving along a corridor 0.4 wide: its reach (2) is far wider.
    stick = polygon_robot([[-0.05, -0.1], [2.0, -0.1], [2.0, 0.1], [-0.05, 0.1]])
    world = World(
        [-1, 10, -1, 1], walls=[Wall([[0, 0.25], [8, 0.25]], 0.05), Wall([[0, -0.25], [8, -0.25]], 0.05)]
    )
    path = Path.from_indices([0.0, 0.0, 0.0], one_set(MotionPrimitive.arc("s", 0.0, 1.0)), [0] * 5)
    report = validate_path(path, world, stick)
    assert report.ok, report.problems
    assert report.min_clearance == pytest.approx(0.1, abs=1e-9)
    assert not validate_path(path, world, Robot.disc(stick.reach)).ok


def test_an_l_shaped_footprint_wraps_an_obstacle_corner():
    # The L's notch is the square [0.3, 1] x [0.3, 1]; a solid block's corner sits in it, 0.05
    # from both arms, inside the L's convex hull.
    ell = polygon_robot([[0, 0], [1, 0], [1, 0.3], [0.3, 0.3], [0.3, 1], [0, 1]])
    block = [[0.35, 0.35], [1.5, 0.35], [1.5, 1.5], [0.35, 1.5]]
    world = World([-3, 3, -3, 3], polygons=[block])
    assert shapely.Polygon(block).intersects(shapely.Polygon(ell.vertex_array).convex_hull)
    nudge = one_set(MotionPrimitive.arc("nudge", 0.0, 0.04))
    report = validate_path(Path.from_indices([0.0, 0.0, 0.0], nudge, [0]), world, ell)
    assert report.ok, report.problems
    assert report.min_clearance == pytest.approx(0.01, abs=1e-9)  # the notch's inner edge, at the end
    # Turning a little in place swings the notch's arms into the block.
    wiggle = one_set(MotionPrimitive.turn_then_straight("wiggle", 0.3, 0.0))
    report = validate_path(Path.from_indices([0.0, 0.0, 0.0], wiggle, [0]), world, ell)
    assert not report.ok and "polygon 0" in text(report) and "enters it" in text(report)


def test_a_footprint_away_from_its_reference_point():
    # A body ahead of its reference point, as a trailer's hitch or a forklift's forks.
    ahead = polygon_robot([[1.0, -0.2], [2.0, -0.2], [2.0, 0.2], [1.0, 0.2]])
    assert ahead.inscribed_radius == 0.0
    world = World([-5, 5, -5, 5], polygons=[[[0.3, -0.1], [0.5, -0.1], [0.5, 0.1], [0.3, 0.1]]])
    # The reference point drives over the small square; the body never meets it.
    path = Path.from_indices([0.0, 0.0, 0.0], one_set(MotionPrimitive.arc("s", 0.0, 1.0)), [0])
    report = validate_path(path, world, ahead)
    assert report.ok, report.problems
    assert not validate_path(path, world, Robot.disc(0.3)).ok
    # Turning in place swings the body around a circle of radius 1 to 2 through the wall.
    walled = World([-5, 5, -5, 5], walls=[Wall([[-1.5, -0.5], [-1.5, 0.5]], 0.01)])
    spin = one_set(helpers.coarse(MotionPrimitive.turn_then_straight("spin", math.pi, 0.0)))
    report = validate_path(Path.from_indices([0.0, 0.0, 0.0], spin, [0]), walled, ahead)
    assert not report.ok and "collides with wall 0" in text(report)


def test_a_grid_world_names_the_cell():
    cells = np.zeros((50, 50), dtype=bool)
    cells[20, 30] = True  # the square [3.0, 3.1] x [2.0, 2.1]
    world = World([0, 5, 0, 5], grid=OccupancyGrid(cells, 0.1, [0.0, 0.0]))
    car = polygon_robot(CAR)
    straight = one_set(helpers.coarse(MotionPrimitive.arc("s", 0.0, 2.0)))
    hit = validate_path(Path.from_indices([1.5, 2.3, 0.0], straight, [0]), world, car)
    assert not hit.ok and "occupied cell (30, 20)" in text(hit) and "segment 0" in text(hit)
    clear = validate_path(Path.from_indices([1.5, 2.5, 0.0], straight, [0]), world, car)
    assert clear.ok, clear.problems
    assert clear.min_clearance == pytest.approx(0.1, abs=1e-9)


def test_touching_is_allowed_at_the_poses_and_entering_is_not():
    box = polygon_robot([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    world = World([-5, 15, -5, 5], polygons=[[[0, -1], [10, -1], [10, 0], [0, 0]]])
    step = one_set(MotionPrimitive.arc("s", 0.0, 1.0))
    # Driving straight away from the touching polygon: every point departs at the fastest rate.
    up = Path.from_indices([2.0, 0.5, math.pi / 2], step, [0])
    report = validate_path(up, world, box)
    assert report.ok, report.problems
    assert report.min_clearance == 0.0
    # Sliding along it, touching all the way, cannot be certified by the bound: fails closed.
    slide = validate_path(Path.from_indices([2.0, 0.5, 0.0], step, [0]), world, box)
    assert not slide.ok and "not certified" in text(slide) and "counted as a collision" in text(slide)
    assert slide.min_clearance == 0.0
    inside = validate_path(Path.from_indices([2.0, 0.49, 0.0], step, [0]), world, box)
    assert not inside.ok and "enters it" in text(inside)


def test_the_bounds_are_measured_at_the_vertices():
    car = polygon_robot(CAR)
    turn = one_set(MotionPrimitive.turn_then_straight("spin", math.pi, 0.0))
    world = World([0, 10, 0, 10])
    # Turning in place at (1, 5): the front corners (reach 0.9487) swing to x = 0.0513.
    report = validate_path(Path.from_indices([1.0, 5.0, 0.0], turn, [0]), world, car)
    assert report.ok, report.problems
    assert report.min_clearance == pytest.approx(1.0 - car.reach, abs=1e-3)
    report = validate_path(Path.from_indices([0.9, 5.0, 0.0], turn, [0]), world, car)
    assert not report.ok and "the bounds (x min)" in text(report)


def test_many_motions_and_the_empty_path():
    car = polygon_robot(CAR)
    pset = PrimitiveSet(
        [
            MotionPrimitive.arc("s", 0, 0.6),
            MotionPrimitive.arc("l", 0.3, 0.6),
            MotionPrimitive.arc("r", -0.3, 0.6),
        ]
    )
    world = World([0, 70, 0, 10], walls=[Wall([[0, 2.0], [70, 2.0]], 0.05)])
    path = Path.from_indices([1.0, 2.5, 0.0], pset, [1, 2, 2, 1] * 25)
    report = validate_path(path, world, car)
    assert report.ok, report.problems
    least = min(dense_clearance(world, CAR, p)[0] for p in dense_poses(path, car.reach))
    assert least - 1e-9 <= report.min_clearance <= least + 0.025
    empty = Path(np.array([1.0, 2.5, 0.0]), pset, np.zeros(0, dtype=np.int64), np.array([[1.0, 2.5, 0.0]]))
    report = validate_path(empty, world, car)
    assert report.ok and report.min_clearance == pytest.approx(0.15)


def test_a_planned_polygon_robot_result_validates():
    world = World([0, 10, 0, 10], walls=[Wall([[5, 0], [5, 6]], 0.1)])
    problem = Problem(world, mixed_set(), [1.0, 2.0, 0.0], Goal([8.0, 2.0], 0.6), robot=polygon_robot(CAR))
    result = mprrt.plan(problem, seed=0)
    assert result.found
    report = validate(result)
    assert report.ok, report.problems
    least = min(dense_clearance(world, CAR, p)[0] for p in dense_poses(result.path, problem.robot.reach))
    assert least - STEP <= report.min_clearance <= least + 0.025
    doc = path_document(result)
    assert doc["robot"]["shape"] == "polygon"
    assert validate_document(doc, world) == report


# --- heading-dependent sets -----------------------------------------------------------------


def grid4_set() -> PrimitiveSet:
    """Four bins (the axes), each with ahead, left, right and back; each primitive is in the
    robot's frame, so the bins differ only by name."""
    prims, bins = [], []
    for b in range(4):
        prims += [
            MotionPrimitive.arc(f"b{b}_ahead", 0.0, 1.0),
            MotionPrimitive.arc(f"b{b}_left", 1.0, math.pi / 2),
            MotionPrimitive.arc(f"b{b}_right", -1.0, math.pi / 2),
            MotionPrimitive.arc(f"b{b}_back", 0.0, 1.0, direction=-1, cost=2.0),
        ]
        bins += [b] * 4
    return PrimitiveSet(
        prims, "grid4", headings=[0, math.pi / 2, math.pi, -math.pi / 2], start_bins=bins, resolution=1.0
    )


def rows(pset: PrimitiveSet, names: str) -> list[int]:
    return [pset.names.index(name) for name in names.split()]


def test_a_motion_must_use_its_start_headings_bin():
    pset = grid4_set()
    world = World([0, 10, 0, 10])
    # From heading 0: bin 0's left turns to pi/2, then bin 1's primitives apply.
    good = Path.from_indices([3.0, 3.0, 0.0], pset, rows(pset, "b0_left b1_ahead b1_back b1_right b0_ahead"))
    report = validate_path(good, world, polygon_robot(CAR))
    assert report.ok, report.problems
    bad = Path.from_indices([3.0, 3.0, 0.0], pset, [1, 0])  # bin 0's ahead at heading pi/2
    report = validate_path(bad, world, polygon_robot(CAR))
    assert not report.ok
    assert report.problems == (
        "segment 1 (primitive 0 'b0_ahead'): a primitive of heading bin 0 (0 deg) used at heading "
        "90 deg, whose bin is 1 (90 deg)",
    )
    assert not validate_path(bad, world, Robot.disc(0.3)).ok  # a disc robot's path is checked the same


def test_the_nearest_bin_is_the_lowest_on_a_tie():
    two = PrimitiveSet(
        [MotionPrimitive.arc("a", 0.0, 1.0), MotionPrimitive.arc("b", 0.0, 1.0)],
        headings=[0.0, math.pi / 2],
        start_bins=[0, 1],
    )
    world = World([0, 10, 0, 10])
    assert validate_path(Path.from_indices([3, 3, math.pi / 4], two, [0]), world, Robot.disc(0.3)).ok
    assert validate_path(Path.from_indices([3, 3, math.pi / 4 + 1e-6], two, [1]), world, Robot.disc(0.3)).ok
    report = validate_path(Path.from_indices([3, 3, math.pi / 4 - 1e-6], two, [1]), world, Robot.disc(0.3))
    assert not report.ok and "whose bin is 0" in text(report)


def test_a_planned_heading_dependent_result_with_a_cost_model_validates():
    world = World([0, 10, 0, 10], walls=[Wall([[5, 0], [5, 6]], 0.1)])
    problem = Problem(
        world,
        grid4_set(),
        [1.0, 2.0, 0.0],
        Goal([8.0, 2.0], 0.6),
        robot=polygon_robot([[-0.3, -0.3], [0.6, -0.3], [0.6, 0.3], [-0.3, 0.3]]),
        reverse_penalty=2.0,
        gear_change_penalty=0.5,
    )
    for seed in range(10):  # a path that reverses, so that both penalties count
        result = mprrt.plan(problem, seed=seed)
        if result.found and len(set(result.path.primitive_set.directions[result.path.indices])) == 2:
            break
    else:
        pytest.fail("no planned path reverses")
    report = validate(result)
    assert report.ok, report.problems
    doc = path_document(result)
    assert doc["cost_model"] == {"reverse_penalty": 2.0, "gear_change_penalty": 0.5}
    assert validate_document(doc, world) == report
    doc["cost_model"]["gear_change_penalty"] = 0.0
    assert "field 'cost' is" in text(validate_document(doc, world))


# --- the cost model ---------------------------------------------------------------------------


def fake_result(path, world, robot, reverse_penalty=1.0, gear_change_penalty=0.0, **problem):
    """What validate(result) reads of a result: its problem and its path."""
    return SimpleNamespace(
        problem=SimpleNamespace(
            world=world,
            robot=robot,
            goal=None,
            start=path.start,
            start_heading_free=False,
            reverse_penalty=reverse_penalty,
            gear_change_penalty=gear_change_penalty,
            **problem,
        ),
        path=path,
    )


def test_a_results_cost_must_follow_its_problems_cost_model():
    pset = PrimitiveSet(
        [
            MotionPrimitive.arc("ahead", 0.0, 1.0),
            MotionPrimitive.arc("back", 0.0, 1.0, direction=-1, cost=1.5),
        ]
    )
    world = World([0, 20, 0, 10])
    indices = [0, 1, 1, 0, 0]  # two gear changes, two reverse motions
    plain = Path.from_indices([5.0, 5.0, 0.0], pset, indices)
    cost = 3 * 1.0 + 2 * 1.5 * 2.0 + 2 * 0.25
    weighted = SimpleNamespace(
        start=plain.start, primitive_set=pset, indices=plain.indices, nodes=plain.nodes, cost=cost
    )
    assert validate(fake_result(weighted, world, Robot.disc(0.3), 2.0, 0.25)).ok
    report = validate(fake_result(plain, world, Robot.disc(0.3), 2.0, 0.25))  # the plain sum, 6.0
    assert not report.ok
    assert (
        "path cost is 6 but its primitives cost 9.5 with reverse_penalty 2 and gear_change_penalty 0.25"
        in text(report)
    )
    assert validate(fake_result(plain, world, Robot.disc(0.3))).ok
    # A problem of an older kind, without a cost model: 1.0 and 0.0.
    old = SimpleNamespace(problem=SimpleNamespace(world=world, robot=Robot.disc(0.3), goal=None, start=plain.start,
                                                  start_heading_free=False), path=plain)  # fmt: skip
    assert validate(old).ok


# --- path files -----------------------------------------------------------------------------


def make_doc(path, robot: Robot, reverse_penalty=1.0, gear_change_penalty=0.0) -> dict:
    pset = path.primitive_set
    poses = [path.start[None, :]]
    for k, i in enumerate(path.indices):
        poses.append(compose(path.nodes[k], pset[int(i)].samples))
    flips = sum(pset[int(a)].direction != pset[int(b)].direction for a, b in itertools.pairwise(path.indices))
    cost = sum(
        pset[int(i)].cost * (reverse_penalty if pset[int(i)].direction < 0 else 1.0) for i in path.indices
    )
    return {
        "format": FORMAT,
        "map": "hand-built",
        "robot_radius": robot.reach,
        "robot": robot.to_dict(),
        "start": path.start.tolist(),
        "goal": {"position": path.end[:2].tolist(), "tolerance": 0.5, "yaw": None, "yaw_tolerance": None},
        "reached_goal": True,
        "cost": float(cost + flips * gear_change_penalty),
        "length": float(sum(pset[int(i)].length for i in path.indices)),
        "cost_model": {"reverse_penalty": reverse_penalty, "gear_change_penalty": gear_change_penalty},
        "primitive_set": primitive_set_document(pset),
        "segments": [
            {"primitive": int(i), "start": path.nodes[k].tolist(), "end": path.nodes[k + 1].tolist()}
            for k, i in enumerate(path.indices)
        ],
        "poses": np.vstack(poses).tolist(),
    }


def doc_world() -> World:
    return World([0, 10, 0, 10], walls=[Wall([[6, 0], [6, 2.5]], 0.1)])


@pytest.fixture
def doc() -> dict:
    pset = grid4_set()
    names = "b0_left b1_ahead b1_back b1_left b2_ahead b2_right b1_right b0_back"  # three gear changes
    path = Path.from_indices([3.0, 3.0, 0.0], pset, rows(pset, names))
    return make_doc(path, polygon_robot(CAR), reverse_penalty=2.0, gear_change_penalty=0.5)


def test_a_polygon_robot_document_round_trips_through_a_file(doc, tmp_path):
    report = validate_document(doc, doc_world())
    assert report.ok, report.problems
    again = read_path_file(write_path_file(doc, tmp_path / "path.json"))
    assert again == json.loads(json.dumps(doc))
    assert validate_document(again, doc_world()) == report
    assert 0.0 < report.min_clearance < 3.0


def test_a_disc_document_with_a_robot_field(doc):
    d = copy.deepcopy(doc)
    d["robot"], d["robot_radius"] = {"shape": "disc", "radius": 0.4}, 0.4
    assert validate_document(d, doc_world()).ok
    d.pop("robot_radius")
    assert validate_document(d, doc_world()).ok


def tamper(doc: dict, edit) -> dict:
    out = copy.deepcopy(doc)
    edit(out)
    return out


def set_robot(d: dict, robot) -> None:
    d["robot"] = robot


@pytest.mark.parametrize(
    ("edit", "expect"),
    [
        (lambda d: d.__setitem__("cost", d["cost"] - 0.5), "field 'cost' is"),
        (lambda d: d["cost_model"].__setitem__("gear_change_penalty", 0.0), "gear_change_penalty 0"),
        (
            lambda d: d["cost_model"].__setitem__("reverse_penalty", -1.0),
            "'cost_model.reverse_penalty' must be > 0",
        ),
        (lambda d: d["cost_model"].__setitem__("reverse_penalty", math.nan), "must be finite"),
        (lambda d: d.__setitem__("cost_model", [2.0]), "'cost_model' must be a mapping"),
        (lambda d: d.pop("cost_model"), "field 'cost' is"),
        (lambda d: d["primitive_set"]["primitives"][4].__setitem__("start_bin", 0), "heading bin 0"),
        (
            lambda d: d["primitive_set"]["primitives"][4].__setitem__("start_bin", 9),
            "start_bin 9 is outside 0..3",
        ),
        (
            lambda d: d["primitive_set"]["primitives"][4].__setitem__("start_bin", True),
            "start_bin must be an integer",
        ),
        (lambda d: d["primitive_set"]["primitives"][4].pop("start_bin"), "start_bin is missing"),
        (lambda d: d["primitive_set"].pop("headings"), "'primitive_set.headings' is missing"),
        (lambda d: d["primitive_set"].__setitem__("headings", [0.0, 0.0, 1.0, 2.0]), "the same angle"),
        (lambda d: d["primitive_set"].__setitem__("headings", [0.0] * 400), "1 to 360 angles"),
        (lambda d: d["primitive_set"]["headings"].__setitem__(1, "north"), "headings' [1] must be a number"),
        (lambda d: d.__setitem__("robot_radius", 0.5), "'robot_radius' 0.5 is not the reach"),
        (lambda d: set_robot(d, {"shape": "disc", "radius": 0.3}), "disagrees with the radius 0.3"),
        (
            lambda d: set_robot(d, {"shape": "polygon", "vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}),
            "is not a simple polygon (Self-intersection",
        ),
        (lambda d: set_robot(d, {"shape": "polygon", "vertices": [[0, 0], [1, 0]]}), "3 to 256 vertices"),
        (
            lambda d: set_robot(d, {"shape": "polygon", "vertices": [[0, 0], [1, 0], [1, 0], [0, 1]]}),
            "repeated",
        ),
        (
            lambda d: set_robot(d, {"shape": "polygon", "vertices": [[0, 0], [1, 0], [1e308, 1]]}),
            "within 1e16",
        ),
        (lambda d: set_robot(d, {"shape": "polygon", "vertices": [[0, 0], [1, 0], [2, 1e-13]]}), "no area"),
        (
            lambda d: set_robot(d, {"shape": "polygon", "vertices": [[0, 0], [1, "a"], [2, 1]]}),
            "list of [x, y]",
        ),
        (
            lambda d: set_robot(d, {"shape": "polygon", "vertices": [[[0, 0]], [1, 0], [2, 1]]}),
            "list of [x, y]",
        ),
        (lambda d: set_robot(d, {"shape": "polygon", "vertices": [[0, 0]] * 10**5}), "3 to 256 vertices"),
        (lambda d: set_robot(d, {"shape": "blob"}), "shape 'disc' or 'polygon'"),
        (lambda d: set_robot(d, "car"), "shape 'disc' or 'polygon'"),
        (lambda d: set_robot(d, {"shape": "disc", "radius": -1.0}), "radius must be >= 0"),
        # The robot is the footprint now, not a disc: a wall through it is a collision.
        (
            lambda d: d["segments"].clear() or d.update(start=[6.0, 2.0, 0.0], poses=[[6.0, 2.0, 0.0]]),
            "start",
        ),
    ],
)
def test_tampered_document_fails_naming_the_issue(doc, edit, expect):
    report = validate_document(tamper(doc, edit), doc_world(), check_goal=False)
    assert not report.ok
    assert expect in text(report), report.problems


def test_a_document_footprint_collision_names_the_segment(doc):
    # The first left turn swings the car's front right corner out to x = 3 + sqrt(1.3^2 + 0.9^2)
    # near y = 4, while its reference point stays at x <= 4.
    world = World([0, 10, 0, 10], walls=[Wall([[4.5, 3.7], [4.5, 4.3]], 0.01)])
    report = validate_document(doc, world, check_goal=False)
    assert not report.ok
    assert report.problems[0].startswith(
        "segment 0 (primitive 1 'b0_left'): the footprint collides with wall 0"
    )
    assert len(report.problems) == 1
    assert validate_document(
        tamper(doc, lambda d: d.__setitem__("robot", {"shape": "disc", "radius": 0.4}))
        | {"robot_radius": 0.4},
        world,
        check_goal=False,
    ).ok


# --- hostile input ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "vertices",
    [None, "abc", 7, [[0, 0], [1, 0], [math.nan, 1]], [[0, 0], [1, 0], [math.inf, 1]], [[True, 0], [1, 0], [0, 1]],
     [[0, 0], [1, 0], [0, 1, 2]], [[0, 0], [1, 0]], [[0, 0], [1, 0], [1e17, 1]]],
)  # fmt: skip
def test_bad_footprints_are_problems_not_exceptions(vertices):
    verts, problem = _read_vertices(vertices, "robot footprint")
    assert verts is None and problem.startswith("robot footprint")


def test_huge_motions_fail_fast_and_closed():
    car = _read_vertices(CAR, "footprint")[0]
    huge = [
        _Prim("far", "arc", 1e308, 1, 0.0),
        _Prim("spin", "arc", 1e6, 1, 1e6),
        _Prim("nan", "sampled", 1.0, samples=np.array([[1e308, 1e308, 0.0], [-1e308, 0.0, 1e308]])),
    ]
    cells = np.zeros((20, 20), dtype=bool)
    cells[3, 4] = True
    for world in (World([0, 10, 0, 10]), World([0, 10, 0, 10], grid=OccupancyGrid(cells, 0.5, [0.0, 0.0]))):
        problems: list[str] = []
        tracks = [(p.name, np.array([5.0, 5.0, 0.0]), p) for p in huge]
        assert _footprint_problems(tracks, world, car, problems) == -math.inf
        assert len(problems) == 3
        assert all(("collides" in p or "not computable" in p or "not certified" in p) for p in problems), (
            problems
        )


def test_a_motion_touching_all_along_stops_at_its_budget(monkeypatch):
    # A motion sliding along a polygon, touching it, stops at its budget; many such motions
    # stop at the path's (made smaller here): a hostile path costs seconds, not hours.
    box = _read_vertices([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]], "footprint")[0]
    world = World([-5, 25, -5, 5], polygons=[[[-1, -1], [21, -1], [21, 0], [-1, 0]]])
    prim = _prim_from_object(MotionPrimitive.arc("s", 0.0, 1.0), 0)[0]
    tracks = [(f"segment {k}", np.array([float(k), 0.5, 0.0]), prim) for k in range(8)]
    problems: list[str] = []
    assert _footprint_problems(tracks[:2], world, box, problems) == 0.0
    assert len(problems) == 2 and all("not certified" in p and "the motion's budget" in p for p in problems)
    monkeypatch.setattr(footprint, "_MAX_EXTRA_PATH", 30_000)
    problems = []
    assert _footprint_problems(tracks, world, box, problems) == 0.0
    assert len(problems) == 8 and all("not certified" in p for p in problems)
    assert any("the path's budget of 30000" in p for p in problems)
