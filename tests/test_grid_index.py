"""The compiled collision index on occupancy grids, against the plain numpy clearance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mprrt import Problem, Robot, builtin_set
from mprrt._core import kernels
from mprrt.errors import MapFormatError
from mprrt.world import Wall, World
from mprrt.world.occupancy import OccupancyGrid


def _random_grid(rng, ny=None, nx=None, density=None):
    ny = ny or int(rng.integers(3, 40))
    nx = nx or int(rng.integers(3, 40))
    density = rng.uniform(0.02, 0.4) if density is None else density
    occ = rng.random((ny, nx)) < density
    res = float(rng.choice([0.05, 0.1, 0.25, 0.37, 1.0]))
    origin = rng.uniform(-5, 5, 2)
    return OccupancyGrid(occ, res, origin)


def _points_near(rng, world, n):
    b = world.bounds
    pts = rng.uniform([b[0], b[2]], [b[1], b[3]], (n, 2))
    g = world.grid
    # Half of them close to occupied cells' corners and sides, where the exact test decides.
    rows, cols = np.nonzero(g.occupied)
    if len(rows):
        k = rng.integers(0, len(rows), n // 2)
        corner = g.origin + g.resolution * np.stack([cols[k], rows[k]], 1)
        pts[: n // 2] = corner + rng.normal(0, g.resolution, (n // 2, 2))
    return pts


@pytest.mark.parametrize("seed", range(12))
def test_compiled_grid_check_equals_numpy(seed):
    rng = np.random.default_rng(seed)
    grid = _random_grid(rng)
    x0, x1, y0, y1 = grid.extent
    pad = float(rng.choice([0.0, 1.0]))  # bounds larger than the grid: no obstacle out there
    world = World([x0 - pad, x1 + pad, y0 - pad, y1 + pad], grid=grid)
    pts = _points_near(rng, world, 3000)
    for margin in (0.5 * grid.resolution, 1.3 * grid.resolution, 4.1 * grid.resolution):
        index = world.collision_index(margin)
        expected = world.is_clear(pts, margin)
        assert index.is_clear(pts).tolist() == expected.tolist()
        if margin < grid.resolution:
            assert 0.02 < expected.mean() < 0.98  # both answers occur
        interpreted = kernels.clear_points.py_func(pts[:300], index.struct)
        assert interpreted.tolist() == expected[:300].tolist()


@pytest.mark.parametrize("seed", range(6))
def test_grid_with_walls_and_polygons(seed):
    rng = np.random.default_rng(100 + seed)
    grid = _random_grid(rng, density=0.08)
    x0, x1, y0, y1 = grid.extent
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    wall = Wall([[x0, cy], [x1, cy]], 0.3 * grid.resolution)
    poly = [[cx, cy], [cx + 2 * grid.resolution, cy], [cx, cy + 3 * grid.resolution]]
    world = World(None, [wall], [poly], grid=grid)
    pts = _points_near(rng, world, 3000)
    margin = 1.7 * grid.resolution
    assert world.collision_index(margin).is_clear(pts).tolist() == world.is_clear(pts, margin).tolist()


@pytest.mark.parametrize("seed", range(6))
def test_cell_bounds_are_lower_bounds(seed):
    """Each index cell's clearance bound is at most the clearance anywhere in it, and a cell
    marked clear (state 0) or blocked (state 1) is so at every point."""
    rng = np.random.default_rng(200 + seed)
    grid = _random_grid(rng, ny=30, nx=30, density=0.02)
    world = World(None, grid=grid)
    margin = 1.5 * grid.resolution
    index = world.collision_index(margin)
    x0, y0, cell, nx, ny = index.grid
    nx, ny = int(nx), int(ny)
    pts = rng.uniform(world.bounds[[0, 2]], world.bounds[[1, 3]], (20000, 2))
    ix = np.clip(((pts[:, 0] - x0) / cell).astype(int), 0, nx - 1)
    iy = np.clip(((pts[:, 1] - y0) / cell).astype(int), 0, ny - 1)
    c = iy * nx + ix
    true = world.clearance(pts)
    assert np.all(index.cell_clearance[c] <= true + 1e-9)
    state = index.cell_state[c]
    assert np.all(true[state == 0] >= margin)
    assert np.all(true[state == 1] < margin)
    assert {0, 3} <= set(np.unique(index.cell_state).tolist())


def test_fully_occupied_cells_are_blocked_and_empty_grid_is_clear():
    occ = np.zeros((40, 40), bool)
    occ[10:30, 10:30] = True
    world = World(None, grid=OccupancyGrid(occ, 0.1, [0, 0]))
    index = world.collision_index(0.15)
    assert 1 in index.cell_state  # the index cells deep inside the block
    # The block covers [1, 3] x [1, 3]: 0.1 from it is too near, 0.16 is clear.
    assert index.is_clear(np.array([[2.0, 2.0], [0.9, 2.0], [0.84, 2.0], [3.5, 3.5]])).tolist() == [
        False,
        False,
        True,
        True,
    ]
    empty = World(None, grid=OccupancyGrid(np.zeros((20, 20), bool), 0.1, [0, 0]))
    assert empty.collision_index(0.15).is_clear(np.array([[1.0, 1.0]])).tolist() == [True]
    assert empty.clearance(np.array([[1.0, 1.0]])).tolist() == [pytest.approx(1.0)]  # the bounds


def test_exact_at_a_cell_corner():
    """Clearance to a closed square's corner is Euclidean: no rounding to cells."""
    occ = np.zeros((10, 10), bool)
    occ[5, 5] = True  # the square [0.5, 0.6] x [0.5, 0.6]
    world = World(None, grid=OccupancyGrid(occ, 0.1, [0, 0]))
    d = 0.2
    p = np.array([[0.6 + d / math.sqrt(2), 0.6 + d / math.sqrt(2)]])
    assert world.clearance(p)[0] == pytest.approx(d, abs=1e-12)
    assert world.collision_index(d - 1e-6).is_clear(p).tolist() == [True]
    assert world.collision_index(d + 1e-6).is_clear(p).tolist() == [False]


def test_nan_points_are_blocked():
    occ = np.zeros((10, 10), bool)
    world = World(None, grid=OccupancyGrid(occ, 0.1, [0, 0]))
    pts = np.array([[np.nan, 0.5], [0.5, np.inf]])
    assert world.collision_index(0.1).is_clear(pts).tolist() == [False, False]
    assert kernels.grid_clear.py_func(0.5, 0.5, 0.1, np.zeros(5), np.zeros(1, np.int32))
    assert (world.clearance(pts) == -np.inf).all()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (([1, 0], 0.1, [0, 0]), "2-D"),
        ((np.zeros((0, 3)), 0.1, [0, 0]), "non-empty"),
        ((np.zeros((2, 2), bool), -0.1, [0, 0]), "greater than 0"),
        ((np.zeros((2, 2), bool), float("nan"), [0, 0]), "finite"),
        ((np.zeros((2, 2), bool), 1e308, [0, 0]), "between"),
        ((np.zeros((2, 2), bool), 0.1, [0, float("inf")]), "origin"),
        ((np.array([["a", "b"]]), 0.1, [0, 0]), "booleans"),
    ],
)
def test_bad_grids_are_refused(args, message):
    with pytest.raises(MapFormatError, match=message):
        OccupancyGrid(*args)


def test_grid_world_plans_with_every_planner():
    from helpers import plan_and_validate

    occ = np.zeros((100, 100), bool)
    occ[45:55, 0:70] = True  # a wall with a gap on the right
    world = World(None, grid=OccupancyGrid(occ, 0.1, [0, 0]), name="gap")
    problem = Problem(world, builtin_set("TURTLE2"), [2.0, 2.0, 0.0], [2.0, 8.0], robot=Robot.disc(0.3))
    # First paths within 119 (rrt), 505 (rrt-faithful), 222 (sst), 413 (ao-rrt) iterations and
    # 2,024 expansions (lattice): the budgets leave room and are the same on any machine.
    budgets = {"rrt": 5000, "rrt-faithful": 6000, "sst": 2000, "ao-rrt": 2000, "lattice": 100_000}
    for planner, budget in budgets.items():
        found = 0
        for seed in range(3):
            result = plan_and_validate(problem, planner=planner, seed=seed, max_iterations=budget)
            found += result.found
        assert found >= 2, planner


def test_grid_worlds_reuse_the_compiled_kernels():
    """A grid world hands the kernels arrays of the same types as any world, so planning on it
    after planning on a world without a grid compiles nothing again."""
    import mprrt

    plain = Problem(World([0, 10, 0, 10]), builtin_set("TURTLE2"), [2.0, 2.0, 0.0], [8.0, 8.0])
    occ = np.zeros((100, 100), bool)
    occ[40:60, 40:60] = True
    gridded = Problem(World(None, grid=OccupancyGrid(occ, 0.1, [0, 0])), builtin_set("TURTLE2"),
                      [2.0, 2.0, 0.0], [8.0, 8.0])  # fmt: skip
    kernel_names = ("rrt_iterate", "sst_iterate", "aorrt_iterate", "lattice_expand", "clear_points")
    for planner in ("rrt", "sst", "ao-rrt", "lattice"):
        mprrt.plan(plain, planner, seed=0, max_iterations=50)
    before = {name: len(getattr(kernels, name).signatures) for name in kernel_names}
    for planner in ("rrt", "sst", "ao-rrt", "lattice"):
        mprrt.plan(gridded, planner, seed=0, max_iterations=50)
    assert {name: len(getattr(kernels, name).signatures) for name in kernel_names} == before
