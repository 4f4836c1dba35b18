"""The independent validator against occupancy grids: exact distances to closed square cells."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import helpers
import mprrt
from mprrt import Robot, validate_path
from mprrt.planning import Path
from mprrt.primitives import MotionPrimitive, PrimitiveSet
from mprrt.validate import occupancy as validator_grid
from mprrt.validate.clearance import _Obstacles
from mprrt.validate.motions import _Motion
from mprrt.world import Wall, World
from mprrt.world.occupancy import OccupancyGrid

R = 0.5
TOL = 1e-9


def one_cell_grid(
    shape: tuple[int, int], cell: tuple[int, int], res: float, origin=(0.0, 0.0)
) -> OccupancyGrid:
    """A grid of ``shape`` (ny, nx) with only cell ``(ix, iy)`` occupied."""
    occ = np.zeros(shape, dtype=bool)
    occ[cell[1], cell[0]] = True
    return OccupancyGrid(occ, res, origin)


def squares(grid: OccupancyGrid) -> list[np.ndarray]:
    """Each occupied cell as a square polygon, with the grid's own corner arithmetic."""
    res, (ox, oy) = grid.resolution, grid.origin
    out = []
    for iy, ix in zip(*np.nonzero(grid.occupied), strict=True):
        x0, x1, y0, y1 = ox + ix * res, ox + (ix + 1) * res, oy + iy * res, oy + (iy + 1) * res
        out.append(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]))
    return out


def straight(length: float, *, coarse: bool = False) -> PrimitiveSet:
    """A set of one straight; ``coarse``: sampled only at its end."""
    prim = MotionPrimitive.arc("straight", 0.0, length)
    return PrimitiveSet([helpers.coarse(prim) if coarse else prim], name="S")


def text(report) -> str:
    return " | ".join(report.problems)


# --- hand-made grids with known answers -----------------------------------------------------


def test_line_past_a_cell_corner_has_the_euclidean_distance():
    # Cell (1, 1) is the square [1, 2] x [1, 2]. A line heading -45 deg passes its corner (2, 2)
    # at 0.3 along the diagonal: the nearest point of the square is the corner itself.
    world = World([-10, 10, -10, 10], grid=one_cell_grid((4, 4), (1, 1), 1.0))
    d, half = 0.3, 1.0
    normal, along = np.array([1.0, 1.0]) / math.sqrt(2), np.array([1.0, -1.0]) / math.sqrt(2)
    x, y = np.array([2.0, 2.0]) + d * normal - half * along
    path = Path.from_indices([x, y, -math.pi / 4], straight(2 * half), [0])
    report = validate_path(path, world, Robot.disc(1e-12))
    assert report.ok
    assert report.min_clearance == pytest.approx(d, abs=1e-12)
    assert validate_path(path, world, Robot.disc(d - 0.01)).ok
    tight = validate_path(path, world, Robot.disc(d + 0.01))
    assert not tight.ok and "occupied cell (1, 1)" in text(tight) and "segment 0" in text(tight)


def test_arc_passing_a_cell_measures_to_the_arc_not_its_chord():
    # A left half circle of radius 1 from (5, 1) heading 0: centre (5, 2), rightmost point
    # (6, 2) mid-arc. Cell (25, 7) of a 0.25 grid is [6.25, 6.5] x [1.75, 2]: 0.25 from the arc,
    # 1.25 from its chord x = 5.
    pset = PrimitiveSet([MotionPrimitive.arc("u", 1.0, math.pi)])
    path = Path.from_indices([5.0, 1.0, 0.0], pset, [0])
    world = World([-10, 20, -10, 20], grid=one_cell_grid((40, 40), (25, 7), 0.25))
    report = validate_path(path, world, Robot.disc(1e-12))
    assert report.min_clearance == pytest.approx(0.25, abs=1e-12)
    tight = validate_path(path, world, Robot.disc(0.3))
    assert not tight.ok and "occupied cell (25, 7)" in text(tight)
    # A cell [3.5, 3.75] x [1.75, 2] on the other side: the circle passes 0.25 from it at its
    # leftmost point (4, 2), which is not on this half of it, so the nearest arc point is an end.
    world = World([-10, 20, -10, 20], grid=one_cell_grid((40, 40), (14, 7), 0.25))
    assert validate_path(path, world, Robot.disc(1e-12)).min_clearance == pytest.approx(
        math.hypot(1.25, 0.75), abs=1e-12
    )


def test_arc_bulging_through_a_cell_between_its_samples_is_caught():
    # A half circle sampled only at its end: the start (2, 2) and end (2, 4) are clear, but the
    # continuous arc passes through (3, 3), inside cell (12, 12) = [2.9, 3.15]^2.
    coarse = helpers.coarse(MotionPrimitive.arc("u", 1.0, math.pi))
    assert len(coarse.samples) == 1
    grid = one_cell_grid((40, 40), (12, 12), 0.25, origin=(-0.1, -0.1))
    world = World([-10, 20, -10, 20], grid=grid)
    path = Path.from_indices([2.0, 2.0, 0.0], PrimitiveSet([coarse]), [0])
    sample_points = np.vstack([path.start[:2], path.poses()[:, :2]])
    assert np.all(world.clearance(sample_points) > R)  # what a sample check would see
    report = validate_path(path, world, Robot.disc(R))
    assert not report.ok
    assert report.min_clearance == 0.0
    assert "segment 0" in text(report) and "occupied cell (12, 12)" in text(report)


def test_line_crossing_a_single_cell_has_clearance_zero():
    world = World([-10, 10, -10, 10], grid=one_cell_grid((8, 8), (3, 5), 0.5))  # [1.5, 2] x [2.5, 3]
    path = Path.from_indices([0.0, 2.75, 0.0], straight(4.0, coarse=True), [0])
    report = validate_path(path, world, Robot.disc(R))
    assert not report.ok
    assert report.min_clearance == 0.0
    assert "occupied cell (3, 5)" in text(report)
    assert validate_path(path, world, Robot.disc(1e-12)).ok  # a point-like robot may touch


def test_arc_wholly_inside_an_occupied_block_has_clearance_zero():
    # No side of the block meets the small circle inside it; its start tells it is inside.
    occ = np.zeros((20, 20), dtype=bool)
    occ[5:15, 5:15] = True
    world = World([-5, 25, -5, 25], grid=OccupancyGrid(occ, 1.0, [0.0, 0.0]))
    motion = _Motion("m", arcs=[np.array([10.0, 10.0, 1.0, 0.3, 2 * math.pi])])
    [(value, label)] = _Obstacles(world).clearance([motion])
    assert value == 0.0 and label == "occupied cell (10, 10)"  # where the arc starts, (10.96, 10.30)


def test_path_ending_inside_an_occupied_cell_fails_at_its_last_segment():
    # Straights of 1 from (0.5, 0.5): the third ends at (3.5, 0.5), inside cell (3, 0) = [3, 4] x [0, 1].
    world = World([-10, 10, -10, 10], grid=one_cell_grid((4, 8), (3, 0), 1.0))
    path = Path.from_indices([0.5, 0.5, 0.0], straight(1.0), [0, 0, 0])
    assert (
        validate_path(path, world, Robot.disc(1e-12)).min_clearance == 0.0
    )  # as for a polygon: entering is touching
    report = validate_path(path, world, Robot.disc(0.1))
    assert not report.ok
    assert "segment 2" in text(report) and "occupied cell (3, 0)" in text(report)
    assert "segment 0" not in text(report) and "segment 1" not in text(report)


def test_a_nearer_cell_just_outside_the_first_window_is_found():
    # From (20.5, 20.5) the first window (4 cells and a spare around the point's cell) holds cell
    # (25, 25), hypot(4.5, 4.5) away; cell (26, 20), just outside it, is nearer at 5.5.
    occ = np.zeros((40, 40), dtype=bool)
    occ[25, 25] = occ[20, 26] = True
    world = World([-100, 100, -100, 100], grid=OccupancyGrid(occ, 1.0, [0.0, 0.0]))
    motions = [_Motion("point", lines=[np.array([[20.5, 20.5]])])]
    motions.append(_Motion("arc", arcs=[np.array([20.5, 20.0, 0.5, 0.0, math.pi])]))  # through (21, 20)
    [(point, point_label), (arc, arc_label)] = _Obstacles(world).clearance(motions)
    assert point == pytest.approx(5.5, abs=1e-12) and point_label == "occupied cell (26, 20)"
    assert arc == pytest.approx(5.0, abs=1e-12) and arc_label == "occupied cell (26, 20)"


def test_the_least_clearance_is_exact_far_from_every_cell():
    # One cell [0, 0.1]^2 in a 1500 x 1500 grid, the path 100 m (1000 cells) away: farther than
    # one motion's window may reach, so the motions are searched together, and exactly.
    grid = one_cell_grid((1500, 1500), (0, 0), 0.1)
    world = World([-1000, 1150, -1000, 1150], grid=grid)
    path = Path.from_indices([100.0, 100.0, 0.0], straight(1.0), [0, 0, 0])
    report = validate_path(path, world, Robot.disc(R))
    assert report.ok
    assert report.min_clearance == pytest.approx(math.hypot(99.9, 99.9), abs=TOL)
    labels = [label for _, label in _Obstacles(world).clearance([_Motion("m", lines=[path.nodes[:2, :2]])])]
    assert labels == ["occupied cell (0, 0)"]


def test_a_motion_far_from_the_least_keeps_a_certified_bound(monkeypatch):
    # With tiny windows both points stop at a lower bound of 1 and are searched together. The
    # joint window that finds (10, 14), 3.5 above A (the least), holds (35, 15), 6.36 from B,
    # but not (36, 10), 5.5 from B: B must come out at most 5.5, a lower bound, never 6.36.
    monkeypatch.setattr(validator_grid, "_MAX_WINDOW_CELLS", 30)
    monkeypatch.setattr(validator_grid, "_FIRST_REACH", 0.5)
    occ = np.zeros((40, 40), dtype=bool)
    for ix, iy in [(10, 14), (35, 15), (36, 10)]:
        occ[iy, ix] = True
    grid = OccupancyGrid(occ, 1.0, [0.0, 0.0])
    motions = [_Motion("A", lines=[np.array([[10.5, 10.5]])]), _Motion("B", lines=[np.array([[30.5, 10.5]])])]
    [(a, a_label), (b, b_label)] = _Obstacles(World([-100, 140, -100, 140], grid=grid)).clearance(motions)
    assert a == pytest.approx(3.5, abs=1e-12) and a_label == "occupied cell (10, 14)"
    assert b <= 5.5 + TOL and "lower bound" in b_label


def test_rectangles_are_exactly_the_occupied_cells():
    rng = np.random.default_rng(7)
    for density in (0.05, 0.3, 0.6, 0.9, 1.0):
        occ = rng.random((23, 31)) < density
        g = validator_grid._Grid(OccupancyGrid(occ, 0.5, [1.0, -2.0]))
        for r0, r1, c0, c1 in [(0, 23, 0, 31), (3, 17, 5, 29)]:
            rects = g._rectangles(occ[r0:r1, c0:c1], r0, c0)
            cover = np.zeros_like(occ, dtype=int)
            for lo, hi, left, right in zip(
                rects.row_lo, rects.row_hi, rects.col_lo, rects.col_hi, strict=True
            ):
                cover[lo : hi + 1, left : right + 1] += 1
            want = np.zeros_like(occ)
            want[r0:r1, c0:c1] = occ[r0:r1, c0:c1]
            assert np.array_equal(cover, want.astype(int))  # every cell once, no other cell
            np.testing.assert_array_equal(rects.x0, 1.0 + rects.col_lo * 0.5)
            np.testing.assert_array_equal(rects.y1, -2.0 + (rects.row_hi + 1) * 0.5)


def test_the_grid_and_other_obstacles_give_the_nearest_of_them():
    grid = one_cell_grid((20, 20), (10, 10), 0.5)  # [5, 5.5] x [5, 5.5]
    path = Path.from_indices([3.0, 4.5, 0.0], straight(2.0), [0])  # 0.5 below the cell
    far_wall = World([-10, 20, -10, 20], walls=[Wall([[0, 3.0], [8, 3.0]], 0.1)], grid=grid)
    report = validate_path(path, far_wall, Robot.disc(0.6))
    assert report.min_clearance == pytest.approx(0.5, abs=1e-12) and "occupied cell (10, 10)" in text(report)
    near_wall = World([-10, 20, -10, 20], walls=[Wall([[0, 4.2], [8, 4.2]], 0.1)], grid=grid)
    report = validate_path(path, near_wall, Robot.disc(0.6))
    assert report.min_clearance == pytest.approx(0.2, abs=1e-12) and "wall 0" in text(report)


def test_a_malformed_grid_fails_closed():
    bad = SimpleNamespace(occupied=np.zeros((3, 3), dtype=bool), resolution=math.nan, origin=np.zeros(2))
    world = SimpleNamespace(bounds=np.array([-10.0, 10.0, -10.0, 10.0]), walls=(), polygons=(), grid=bad)
    path = Path.from_indices([0.0, 0.0, 0.0], straight(1.0), [0])
    report = validate_path(path, world, Robot.disc(R))  # type: ignore[arg-type]
    assert not report.ok
    assert report.min_clearance == -math.inf
    assert "occupancy grid" in text(report)


# --- a tampered path --------------------------------------------------------------------------


def test_tampered_path_clipping_a_cell_is_rejected_naming_the_grid():
    # A straight of 2 sampled only at its end passes 0.8 below cell (20, 12) = [5, 5.25] x [3, 3.25].
    grid = one_cell_grid((40, 40), (20, 12), 0.25)
    world = World([-10, 20, -10, 20], grid=grid)
    pset = straight(2.0, coarse=True)
    good = Path.from_indices([4.0, 2.2, 0.0], pset, [0, 0])
    report = validate_path(good, world, mprrt.Robot.disc(R))
    assert report.ok, report.problems
    assert report.min_clearance == pytest.approx(0.8, abs=1e-12)
    # Tampered: the same primitives from a start 0.4 higher, so the disc clips the cell's
    # bottom side mid-segment, while every sample stays clear of it.
    tampered = Path.from_indices([4.0, 2.6, 0.0], pset, [0, 0])
    samples = np.vstack([tampered.start[:2], tampered.poses()[:, :2]])
    assert np.all(world.clearance(samples) > R)
    report = validate_path(tampered, world, mprrt.Robot.disc(R))
    assert not report.ok
    assert report.min_clearance == pytest.approx(0.4, abs=1e-12)
    assert len(report.problems) == 1
    assert "segment 0" in text(report) and "occupied cell (20, 12)" in text(report)


# --- against the same cells as polygons -----------------------------------------------------


@st.composite
def scenes(draw, densities=(0.0, 0.05, 0.2, 0.5, 0.9), pads=(0.0, 1.0, 5.0), near=True):
    """A random grid, bounds ``pad`` beyond it, and 16 motions (some near cells if ``near``)."""
    nx, ny = draw(st.integers(1, 12)), draw(st.integers(1, 12))
    res = draw(st.sampled_from([0.1, 0.25, 0.37, 1.0, 1.3]))
    origin = (draw(st.floats(-5.0, 5.0)), draw(st.floats(-5.0, 5.0)))
    density = draw(st.sampled_from(densities))
    pad = draw(st.sampled_from(pads))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    occ = rng.random((ny, nx)) < density
    if density > 0 and not occ.any():
        occ[rng.integers(ny), rng.integers(nx)] = True
    grid = OccupancyGrid(occ, res, origin)
    x0, x1, y0, y1 = grid.extent
    bounds = [x0 - pad, x1 + pad, y0 - pad, y1 + pad]
    return grid, bounds, random_motions(grid, bounds, rng, 16, near)


def random_motions(
    grid: OccupancyGrid, bounds, rng: np.random.Generator, n: int, near_too: bool
) -> list[_Motion]:
    """Straights, polylines, points and arcs anywhere, and (with ``near_too``) straights and
    arcs passing close to (or through) an occupied cell's corner or side."""
    res = grid.resolution
    lo, hi = np.array([bounds[0], bounds[2]]), np.array([bounds[1], bounds[3]])
    occ = np.argwhere(grid.occupied)
    out = []
    for i in range(n):
        kind = rng.integers(6)
        near = None
        if near_too and len(occ) and kind >= 3:
            iy, ix = occ[rng.integers(len(occ))]
            # A point on the cell's boundary (a corner or a side), moved off it by a little.
            on = grid.origin + res * (np.array([ix, iy]) + rng.choice([0.0, 1.0, rng.uniform()], 2))
            near = on + rng.normal(0.0, 0.3 * res, 2)
        if kind == 0:
            out.append(_Motion(f"line {i}", lines=[rng.uniform(lo, hi, (2, 2))]))
        elif kind == 1:
            walk = np.cumsum(rng.normal(0.0, 2.0 * res, (rng.integers(2, 6), 2)), axis=0)
            out.append(_Motion(f"polyline {i}", lines=[rng.uniform(lo, hi) + walk]))
        elif kind == 2:
            out.append(_Motion(f"point {i}", lines=[rng.uniform(lo, hi, (1, 2))]))
        elif kind == 3 or near is None:
            r = rng.uniform(0.05, 3.0) * (res if rng.random() < 0.7 else 3.0)
            da = rng.uniform(-7.0, 7.0)
            centre = rng.uniform(lo, hi) if near is None else near + r * _unit(rng.uniform(-math.pi, math.pi))
            if near is None:
                a0 = rng.uniform(-math.pi, math.pi)
            else:  # the arc passes through ``near``, somewhere along it
                a0 = math.atan2(*(near - centre)[::-1]) - rng.uniform() * da
            out.append(_Motion(f"arc {i}", arcs=[np.array([centre[0], centre[1], r, a0, da])]))
        else:
            half = rng.uniform(0.05, 2.0) * res
            u = _unit(rng.uniform(-math.pi, math.pi))
            t = rng.uniform(-1.0, 1.0)
            out.append(
                _Motion(
                    f"near line {i}",
                    lines=[np.vstack([near - (1 + t) * half * u, near + (1 - t) * half * u])],
                )
            )
    return out


def _unit(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


def compare(grid: OccupancyGrid, bounds, motions: list[_Motion]) -> tuple[list, list]:
    got = _Obstacles(World(bounds, grid=grid)).clearance(motions)
    want = _Obstacles(World(bounds, polygons=squares(grid))).clearance(motions)
    return got, want


def test_grid_clearance_equals_the_polygon_world():
    seen = {"touching": 0, "near": 0, "far": 0, "grid_nearest": 0}

    @settings(max_examples=40, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(scenes())
    def check(scene):
        grid, bounds, motions = scene
        got, want = compare(grid, bounds, motions)
        for motion, (g, gl), (w, wl) in zip(motions, got, want, strict=True):
            assert abs(g - w) <= TOL, (motion, g, gl, w, wl)
            assert gl.startswith("occupied cell (") == wl.startswith("polygon "), (motion, gl, wl)
            if gl.startswith("occupied cell ("):
                seen["grid_nearest"] += 1
                seen["touching" if g == 0.0 else "near" if g < grid.resolution else "far"] += 1

    check()
    # Some examples passed close to cells or through them, not only far from every cell.
    assert seen["touching"] >= 20 and seen["near"] >= 20 and seen["far"] >= 20, seen


def test_capped_searches_stay_certified_and_the_least_exact(monkeypatch):
    # Tiny pieces, windows and first reaches, so that halving, the window cap (lower bounds)
    # and the joint search of the least all run on small grids.
    monkeypatch.setattr(validator_grid, "_SPLIT_CELLS", 4)
    monkeypatch.setattr(validator_grid, "_MAX_WINDOW_CELLS", 30)
    monkeypatch.setattr(validator_grid, "_FIRST_REACH", 0.5)
    seen = {"capped": 0, "settled": 0, "lower_bounds": 0, "exact": 0}
    settle = validator_grid._Grid._settle_least

    def spy(self, found, pieces, limits):
        before = list(found)
        seen["capped"] += sum(f is not None and not f.exact for f in before)
        settle(self, found, pieces, limits)
        seen["settled"] += found != before

    monkeypatch.setattr(validator_grid._Grid, "_settle_least", spy)

    @settings(max_examples=40, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(scenes(densities=(0.0, 0.01, 0.05, 0.3), pads=(2.0, 10.0, 30.0), near=False))
    def check(scene):
        grid, bounds, motions = scene
        # Only motions inside the bounds: then the least clearance can be the grid's.
        _, want = compare(grid, bounds, motions)
        motions = [m for m, (w, _) in zip(motions, want, strict=True) if w > 0.0]
        if not motions:
            return
        got, want = compare(grid, bounds, motions)
        for (g, gl), (w, _) in zip(got, want, strict=True):
            assert g <= w + TOL  # certified: never above the true clearance
            if "lower bound" in gl:
                seen["lower_bounds"] += 1
            else:
                assert abs(g - w) <= TOL
                seen["exact"] += 1
        assert abs(min(g for g, _ in got) - min(w for w, _ in want)) <= TOL  # the least is exact

    check()
    # The caps were hit, the joint search changed answers, and some bounds stayed bounds.
    assert seen["capped"] >= 50 and seen["settled"] >= 1 and seen["lower_bounds"] >= 1, seen
    assert seen["exact"] >= 100, seen
