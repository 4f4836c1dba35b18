"""Polygon footprints in the planners: the certified check against exact geometry, the corridor
only a rectangle's length fits, bad footprints and the start check."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import shapely

import mprrt
from helpers import plan_and_validate, random_world
from mprrt._core import kernels
from mprrt.planning.validity import boundary_pieces
from mprrt.robot import FootprintWarning
from mprrt.se2 import compose, wrap_angle
from mprrt.world import OccupancyGrid, World

RECT = [[-0.6, -0.3], [0.6, -0.3], [0.6, 0.3], [-0.6, 0.3]]  # 1.2 x 0.6, centred
L_SHAPE = [[-0.4, -0.4], [0.8, -0.4], [0.8, 0.0], [0.1, 0.0], [0.1, 0.6], [-0.4, 0.6]]
OFFSET = [[0.2, -0.2], [0.8, -0.2], [0.8, 0.2], [0.2, 0.2]]  # the reference point outside


def _polygon(vertices):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FootprintWarning)
        return mprrt.Robot.polygon(vertices)


def _obstacles(world: World):
    """The world's obstacles as shapely geometry, and the walls with their half-widths."""
    polys = [shapely.Polygon(p) for p in world.polygons]
    walls = [(shapely.LineString(w.points), w.half_width) for w in world.walls]
    return polys, walls


def _exact_distances(world: World, robot, poses) -> np.ndarray:
    """Distance from the footprint placed at each pose to the nearest obstacle or bound; 0 when
    they overlap."""
    outlines = np.stack([robot.outline(pose) for pose in poses])
    bodies = shapely.polygons(outlines)
    polys, walls = _obstacles(world)
    b = world.bounds
    x, y = outlines[..., 0], outlines[..., 1]
    d = np.minimum.reduce([(x - b[0]).min(1), (b[1] - x).min(1), (y - b[2]).min(1), (b[3] - y).min(1)])
    for poly in polys:
        d = np.minimum(d, shapely.distance(bodies, poly))
    for line, half in walls:
        d = np.minimum(d, shapely.distance(bodies, line) - half)
    return d


@pytest.mark.parametrize("vertices", [RECT, L_SHAPE, OFFSET], ids=["rect", "l-shape", "offset"])
def test_start_check_agrees_with_exact_footprint_distance(vertices):
    rng = np.random.default_rng(4)
    robot = _polygon(vertices)
    clear_seen = blocked_seen = 0
    for _ in range(6):
        world = random_world(rng)
        problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), [6, 6, 0], [7, 7], robot=robot)
        checker = problem.checker
        poses = np.column_stack([rng.uniform(0, 12, (300, 2)), rng.uniform(-np.pi, np.pi, 300)])
        got = checker.start_clear(poses)
        for pose, ok, d in zip(poses, got, _exact_distances(world, robot, poses), strict=True):
            if d >= checker.edge_margin + 1e-9:
                assert ok, (pose, d)  # clear by the margin: every boundary point is
                clear_seen += 1
            elif d <= 0.0:
                assert not ok, (pose, d)  # overlapping (or holding an obstacle inside)
                blocked_seen += 1
    assert clear_seen > 200 and blocked_seen > 100


def test_an_obstacle_wholly_inside_the_footprint_blocks_the_start():
    # A small block between the rectangle's boundary points: no boundary point comes near it.
    world = World([0, 10, 0, 10], [], [[[4.95, 4.95], [5.05, 4.95], [5.05, 5.05], [4.95, 5.05]]])
    robot = _polygon([[-2, -2], [2, -2], [2, 2], [-2, 2]])
    problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), [5, 5, 0], [8.5, 8.5], robot=robot)
    body = problem.checker.body
    assert kernels.clear_poses(np.array([[5.0, 5.0, 0.3]]), body)[0] == (robot.inscribed_radius == 0)
    assert not problem.checker.start_clear(np.array([[5.0, 5.0, 0.3]]))[0]
    status, message = problem.check()
    assert status == "invalid_start" and "in collision" in message and "inscribed radius" in message
    # An obstacle off the reference point but wholly inside: the footprint test says so.
    ahead = mprrt.Robot.polygon([[-0.2, -2], [2, -2], [2, 2], [-0.2, 2]])
    problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), [4, 5, 0], [8.5, 8.5], robot=ahead)
    status, message = problem.check()
    assert status == "invalid_start" and "footprint" in message and "hold no obstacle inside" in message


def _with_grid(world: World, rng: np.random.Generator) -> World:
    """The world with an occupancy grid added: 0.25 m cells, about one in 70 occupied."""
    occupied = rng.random((48, 48)) < 0.015
    grid = OccupancyGrid(occupied, 0.25, [0.0, 0.0])
    return World([0, 12, 0, 12], world.walls, world.polygons, grid=grid)


@pytest.mark.parametrize("grid", [False, True], ids=["no-grid", "grid"])
@pytest.mark.parametrize("vertices", [None, RECT, L_SHAPE], ids=["disc", "rect", "l-shape"])
def test_a_motion_is_free_exactly_when_the_pose_test_passes_at_each_of_its_samples(vertices, grid):
    """primitive_free writes pose_clear out per sample (see its docstring), in a loop of its own
    for a disc without an occupancy grid: it must agree with pose_clear, motion by motion, on
    random maps, where the disc decides, where the footprint must, and where the grid does."""
    rng = np.random.default_rng(21)
    robot = mprrt.Robot.disc(0.35) if vertices is None else _polygon(vertices)
    agree = {True: 0, False: 0}
    for set_name in ("CAR1", "TURTLE2"):
        pset = mprrt.builtin_set(set_name)
        world = random_world(rng)
        if grid:
            world = _with_grid(world, rng)
        problem = mprrt.Problem(world, pset, [6, 6, 0], [7, 7], robot=robot)
        prims, body = mprrt.planning._common.primitive_table(problem), problem.checker.body
        for _ in range(150):
            start = np.array([*rng.uniform(0.5, 11.5, 2), rng.uniform(-np.pi, np.pi)])
            for p, prim in enumerate(pset):
                free = kernels.primitive_free(start[0], start[1], start[2], p, prims, body)
                each = kernels.clear_poses(compose(start, prim.samples), body)
                assert free == bool(each.all()), (set_name, start, p)
                agree[free] += 1
    assert agree[True] > 300 and agree[False] > 300


@pytest.mark.parametrize("vertices", [RECT, L_SHAPE, OFFSET], ids=["rect", "l-shape", "offset"])
def test_certified_motions_never_overlap_an_obstacle_between_samples(vertices):
    """Every primitive the compiled check passes, from a start it accepts, keeps the footprint
    clear of every obstacle at 30 poses between each pair of samples (exact distances)."""
    rng = np.random.default_rng(11)
    robot = _polygon(vertices)
    passed = refused = 0
    for set_name in ("CAR2", "TURTLE2"):
        pset = mprrt.builtin_set(set_name)
        for _ in range(3):
            world = random_world(rng)
            problem = mprrt.Problem(world, pset, [6, 6, 0], [7, 7], robot=robot)
            prims, body = mprrt.planning._common.primitive_table(problem), problem.checker.body
            polys, walls = _obstacles(world)
            shapely.prepare(polys)
            for _ in range(30):
                start = np.array([*rng.uniform(1, 11, 2), rng.uniform(-np.pi, np.pi)])
                if not problem.checker.start_clear(start[None])[0]:
                    continue
                for p, prim in enumerate(pset):
                    if not kernels.primitive_free(start[0], start[1], start[2], p, prims, body):
                        refused += 1
                        continue
                    passed += 1
                    local = np.vstack([np.zeros((1, 3)), prim.samples])
                    t = np.linspace(0, 1, 30, endpoint=False)[:, None]
                    a, b = local[:-1], local[1:]
                    dense = (a[:, None] + t * np.concatenate([b[:, :2] - a[:, :2],
                             wrap_angle(b[:, 2:] - a[:, 2:])], axis=1)[:, None]).reshape(-1, 3)  # fmt: skip
                    placed = compose(start, dense)
                    # The footprint at every dense pose, placed in one go (not one outline() a pose).
                    c, s, v = np.cos(placed[:, 2:]), np.sin(placed[:, 2:]), robot.vertex_array
                    bodies = shapely.polygons(np.stack([placed[:, :1] + c * v[:, 0] - s * v[:, 1],
                                                        placed[:, 1:2] + s * v[:, 0] + c * v[:, 1]], axis=-1))  # fmt: skip
                    # No dense pose meets a polygon (a distance would be 0, touching or inside)
                    # or comes nearer a wall's centreline than its half-width.
                    for poly in polys:
                        assert not shapely.intersects(bodies, poly).any(), (set_name, prim.name, start)
                    for line, half in walls:
                        least = float(shapely.distance(bodies, line).min()) - half
                        assert least >= -1e-9, (set_name, prim.name, start, least)
    assert passed > 250 and refused > 100


def test_footprint_filters_cost_little_in_open_space():
    # Far from everything the circumscribed disc decides: one lookup, as for a disc.
    world = World([0, 100, 0, 100])
    problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), [50, 50, 0], [60, 60], robot=_polygon(RECT))
    checker = problem.checker
    assert checker.margin == pytest.approx(checker.robot.reach + checker.edge_margin)
    # The margin covers the corners' sweep: L = ds + R |dtheta| for CAR1's 1 m arcs.
    pset = problem.primitives
    assert checker.motion == pytest.approx(pset.motion_bound(checker.robot.reach))
    assert checker.edge_margin > 0.5 * (pset.max_step + mprrt.planning.validity.FOOTPRINT_SPACING)


def _corridor_world() -> World:
    """Two rooms joined by a corridor 0.9 m wide and 4 m long, running east."""
    top = [[5, 4.45], [9, 4.45], [9, 8], [5, 8]]
    bottom = [[5, 0], [9, 0], [9, 3.55], [5, 3.55]]
    return World([0, 12, 0, 8], [], [top, bottom], name="corridor")


def test_a_rectangle_passes_a_corridor_lengthwise_where_its_circumscribed_disc_cannot():
    world = _corridor_world()
    pset = mprrt.builtin_set("TURTLE2")
    rect = mprrt.Robot.polygon(RECT)
    start, goal = [2.5, 1.5, math.pi / 2], mprrt.Goal([10.5, 4.0], 0.5)  # facing across the corridor
    found = 0
    for seed in range(5):
        problem = mprrt.Problem(world, pset, start, goal, robot=rect)
        result = plan_and_validate(problem, "rrt", seed=seed, max_iterations=100_000)
        if not result.found:
            continue
        found += 1
        poses = result.path.poses()
        inside = poses[(poses[:, 0] > 5.2) & (poses[:, 0] < 8.8)]
        assert len(inside) > 10
        # In the corridor the body lies along it: within 30 degrees of east or west.
        along = np.minimum(np.abs(wrap_angle(inside[:, 2])), np.abs(wrap_angle(inside[:, 2] - np.pi)))
        assert along.max() < math.radians(30)
        assert abs(wrap_angle(poses[0, 2] - math.pi / 2)) < 1e-9  # it had to turn from north
    assert found >= 4
    # A disc as wide as the rectangle's corners reach (0.67 m) cannot enter a 0.9 m corridor.
    disc = mprrt.Robot.disc(rect.reach)
    for planner in ("rrt", "lattice"):
        result = mprrt.plan(
            mprrt.Problem(world, pset, start, goal, robot=disc), planner, max_iterations=200_000
        )
        assert result.status is mprrt.Status.NOT_FOUND


@pytest.mark.parametrize(
    "vertices, match",
    [
        ([[0, 0], [1, 1], [1, 0], [0, 1]], "not a simple polygon"),  # a bow tie
        ([[0, 0], [1, 0]], "3 to"),
        ([[0, 0], [1, 0], [math.nan, 1]], "finite"),
        ([[0, 0], [1, 0], [1, 0], [0, 1]], "repeated"),
        ([[0, 0], [1, 0], [2, 0]], "simple polygon|no area"),
        ([[0, 0], [1e300, 0], [0, 1]], "within"),
        ([[True, 0], [1, 0], [0, 1]], "boolean"),
        ("square", "numbers"),
    ],
)
def test_bad_footprints_name_the_problem(vertices, match):
    with pytest.raises(mprrt.InvalidInputError, match=match):
        mprrt.Robot.polygon(vertices)


def test_a_footprint_away_from_its_reference_point_warns_and_still_plans():
    with pytest.warns(FootprintWarning, match="does not contain the reference point"):
        robot = mprrt.Robot.polygon(OFFSET)
    assert robot.inscribed_radius == 0.0 and robot.reach == pytest.approx(math.hypot(0.8, 0.2))
    world = mprrt.load_map("maze_small")
    found = 0
    for seed in range(4):
        problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal, robot=robot)
        found += plan_and_validate(problem, "rrt", seed=seed, max_iterations=60_000).found
    assert found >= 3


def test_a_polygon_robot_describes_itself_and_round_trips():
    robot = mprrt.Robot.polygon(L_SHAPE)
    assert robot.shape == "polygon" and robot.inscribed_radius == pytest.approx(0.1)
    assert robot.reach == pytest.approx(math.hypot(0.8, 0.4))
    assert mprrt.Robot.from_dict(robot.to_dict()) == robot and hash(robot) == hash(
        mprrt.Robot.polygon(L_SHAPE)
    )
    centres, starts, pts = boundary_pieces(robot.vertex_array, 0.3, 0.05)
    ring = shapely.LinearRing(robot.vertex_array)
    assert shapely.distance(shapely.points(pts), ring).max() < 1e-12  # all on the boundary
    assert shapely.distance(shapely.points(centres), ring).max() < 1e-12
    # Every boundary point lies within h / 2 of a point of its piece, and H / 2 of its midpoint.
    for g, centre in enumerate(centres):
        piece = pts[starts[g] : starts[g + 1]]
        a, b = piece[0], piece[-1]
        assert np.hypot(*(b - a)) <= 0.3 + 1e-12
        fine = a + np.linspace(0, 1, 200)[:, None] * (b - a)
        gaps = np.hypot(*(fine[:, None, :] - piece[None]).transpose(2, 0, 1)).min(axis=1)
        assert gaps.max() <= 0.025 + 1e-12
        assert np.hypot(*(fine - centre).T).max() <= 0.15 + 1e-12
    assert np.isclose(sum(np.hypot(*(pts[starts[g + 1] - 1] - pts[starts[g]])) for g in range(len(centres))),
                      ring.length)  # fmt: skip
    assert repr(robot).startswith("Robot.polygon(")
    with pytest.raises(mprrt.InvalidInputError, match="shape"):
        mprrt.Robot.from_dict({"shape": "star"})


def test_footprints_lattice_sets_and_penalties_reuse_the_compiled_kernels():
    """A polygon robot, a heading-dependent set and a gear-change penalty hand the kernels
    arguments of the same types as a disc with a fixed set: planning with them after planning
    with those compiles nothing again."""
    from test_reverse import _grid_car

    world = World([0, 12, 0, 12])
    plain = mprrt.Problem(world, mprrt.builtin_set("TURTLE2"), [2.0, 2.0, 0.0], [8.0, 8.0])
    rich = mprrt.Problem(world, _grid_car(), [2.0, 2.0, 0.0], [8.0, 8.0], robot=mprrt.Robot.polygon(RECT),
                         reverse_penalty=2.0, gear_change_penalty=1.0)  # fmt: skip
    names = ("rrt_iterate", "sst_iterate", "aorrt_iterate", "lattice_expand", "clear_poses", "primitive_free")
    for planner in ("rrt", "sst", "ao-rrt", "lattice"):
        plan_and_validate(plain, planner, seed=0, max_iterations=50)
    before = {name: len(getattr(kernels, name).signatures) for name in names}
    for planner in ("rrt", "sst", "ao-rrt", "lattice"):
        plan_and_validate(rich, planner, seed=0, max_iterations=50)
    assert {name: len(getattr(kernels, name).signatures) for name in names} == before


@pytest.mark.parametrize(
    "vertices, count",
    [(RECT, 2), (L_SHAPE, 1), (OFFSET, 2), ([[-2.0, -0.25], [2.0, -0.25], [2.0, 0.25], [-2.0, 0.25]], 4)],
)
def test_covering_discs_cover_the_footprint(vertices, count):
    from mprrt.planning.validity import covering_discs

    verts = np.array(vertices, dtype=float)
    centres, radius = covering_discs(verts)
    assert len(centres) == count
    if count == 2 and vertices is RECT:
        assert radius == pytest.approx(math.hypot(0.3, 0.3))  # against a circumscribed 0.67
    poly = shapely.Polygon(verts)
    rng = np.random.default_rng(0)
    lo, hi = verts.min(axis=0), verts.max(axis=0)
    pts = rng.uniform(lo, hi, (4000, 2))
    pts = np.vstack([pts[shapely.contains_xy(poly, pts[:, 0], pts[:, 1])], verts])
    nearest = np.hypot(*(pts[:, None, :] - centres[None]).transpose(2, 0, 1)).min(axis=1)
    assert nearest.max() <= radius + 1e-12


def test_a_disc_start_must_clear_the_margin_of_every_sample():
    """The first motion is certified only if its first point is: a start between the radius and
    the margin (radius plus half the sample spacing) from a wall is refused, saying why."""
    from mprrt.world import Wall

    world = World([0, 10, 0, 10], [Wall([[5, 0], [5, 10]], 1e-3)])
    pset = mprrt.builtin_set("CAR1")
    robot = mprrt.Robot.disc(0.5)
    margin = mprrt.Problem(world, pset, [2, 2, 0], [8, 8], robot=robot).margin
    near = mprrt.Problem(world, pset, [5 - 1e-3 - 0.51, 5, 0], [2, 8], robot=robot)
    status, message = near.check()
    assert status == "invalid_start" and "too near an obstacle" in message and f"{margin:.3f}" in message
    assert mprrt.plan(near, "rrt", max_iterations=100).status is mprrt.Status.INVALID_START
    clear = mprrt.Problem(world, pset, [5 - 1e-3 - margin - 1e-6, 5, 0], [2, 8], robot=robot)
    assert clear.check() == (None, "")
