"""World.clearance with an occupancy grid against the same cells given as square polygons.

Each occupied cell is a closed square, so outside every occupied cell the clearance of a grid
world must be the polygon world's, exactly (both are Euclidean distances to the same squares).
Inside an occupied cell the two differ by design: the grid's value is minus the distance to the
nearest free point, a polygon world's minus the distance to that one polygon's boundary (adjacent
squares are not merged). There only the sign is compared with the polygon world, and the depth
with a brute-force twin (the nearest free cell's square, or the grid's edge).
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mprrt.world import World
from mprrt.world.occupancy import OccupancyGrid

TOL = 1e-9
# Below this many points World.clearance measures each point in a window around it; above it,
# through the grid's k-d tree (mprrt.world.occupancy._DIRECT_POINTS). Both paths are tested.
DIRECT = 64


def squares(occupied: np.ndarray, res: float, origin: np.ndarray) -> list[np.ndarray]:
    """Each occupied cell as its square, with the grid's own corner arithmetic."""
    out = []
    for iy, ix in zip(*np.nonzero(occupied), strict=True):
        x0, x1 = origin[0] + ix * res, origin[0] + (ix + 1) * res
        y0, y1 = origin[1] + iy * res, origin[1] + (iy + 1) * res
        out.append(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]))
    return out


def cell_boxes(mask: np.ndarray, res: float, origin: np.ndarray) -> np.ndarray:
    """Rows ``[x0, x1, y0, y1]`` of the cells where ``mask`` is set."""
    iy, ix = np.nonzero(mask)
    return np.stack(
        [origin[0] + ix * res, origin[0] + (ix + 1) * res, origin[1] + iy * res, origin[1] + (iy + 1) * res],
        axis=1,
    ).reshape(-1, 4)


def box_distance(pts: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Brute force: distance from each point to the nearest closed box (inf when none)."""
    if not len(boxes):
        return np.full(len(pts), np.inf)
    x, y = pts[:, None, 0], pts[:, None, 1]
    dx = np.maximum(np.maximum(boxes[None, :, 0] - x, x - boxes[None, :, 1]), 0.0)
    dy = np.maximum(np.maximum(boxes[None, :, 2] - y, y - boxes[None, :, 3]), 0.0)
    return np.hypot(dx, dy).min(axis=1)


@st.composite
def grids(draw):
    nx = draw(st.integers(1, 30))
    ny = draw(st.integers(1, 30))
    res = draw(st.floats(0.05, 2.0))
    origin = np.array([draw(st.floats(-20.0, 20.0)), draw(st.floats(-20.0, 20.0))])
    density = draw(st.sampled_from([0.0, 0.02, 0.1, 0.3, 0.6, 0.95]))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    occupied = rng.random((ny, nx)) < density
    if density > 0 and not occupied.any():
        occupied[rng.integers(ny), rng.integers(nx)] = True
    pad = draw(st.sampled_from([0.0, 0.0, 0.5, 3.0]))  # 0: the world's bounds are the grid's extent
    return OccupancyGrid(occupied, res, origin), pad, rng


def points(grid: OccupancyGrid, bounds: np.ndarray, rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` points of every kind: anywhere in the bounds, near cell corners and edges, inside
    occupied cells, on cell sides exactly, and (when the bounds are larger) outside the grid."""
    res, origin = grid.resolution, grid.origin
    ny, nx = grid.shape
    kinds = rng.integers(0, 5, n)
    out = np.empty((n, 2))
    occ = np.argwhere(grid.occupied)
    for i, kind in enumerate(kinds):
        if kind == 0 or not len(occ):  # anywhere in the bounds
            out[i] = rng.uniform(bounds[[0, 2]], bounds[[1, 3]])
        elif kind == 1:  # near an occupied cell's corner
            iy, ix = occ[rng.integers(len(occ))]
            corner = origin + res * (np.array([ix, iy]) + rng.integers(0, 2, 2))
            out[i] = corner + rng.normal(0.0, 0.3 * res, 2)
        elif kind == 2:  # inside an occupied cell
            iy, ix = occ[rng.integers(len(occ))]
            out[i] = origin + res * (np.array([ix, iy]) + rng.uniform(0.0, 1.0, 2))
        elif kind == 3:  # on a cell side exactly
            ix, iy = rng.integers(0, nx + 1), rng.integers(0, ny + 1)
            t = rng.uniform(0.0, 1.0)
            out[i] = origin + res * (np.array([ix, iy + t]) if rng.random() < 0.5 else np.array([ix + t, iy]))
        else:  # outside the grid (within the bounds where they reach past it)
            x0, x1, y0, y1 = grid.extent
            side = rng.integers(4)
            lo = [bounds[0], x1, bounds[2], y1][side]
            hi = [x0, bounds[1], y0, bounds[3]][side]
            along = rng.uniform(bounds[2], bounds[3]) if side < 2 else rng.uniform(bounds[0], bounds[1])
            across = rng.uniform(lo, hi) if hi > lo else lo
            out[i] = [across, along] if side < 2 else [along, across]
    return np.clip(out, bounds[[0, 2]], bounds[[1, 3]])


def check(grid: OccupancyGrid, pad: float, pts: np.ndarray, stats: dict) -> None:
    x0, x1, y0, y1 = grid.extent
    grid_world = World(None if pad == 0 else [x0 - pad, x1 + pad, y0 - pad, y1 + pad], grid=grid)
    bounds = grid_world.bounds
    poly_world = World(bounds, polygons=squares(grid.occupied, grid.resolution, grid.origin))
    got = grid_world.clearance(pts)
    want = poly_world.clearance(pts)
    occupied = cell_boxes(grid.occupied, grid.resolution, grid.origin)
    inside = box_distance(pts, occupied) == 0.0  # in (or on) a closed occupied square
    assert np.all(np.isfinite(got))
    out = ~inside
    np.testing.assert_allclose(got[out], want[out], rtol=0, atol=TOL)
    # Also against the brute-force distance to the squares (the polygon world could share a bug).
    edge = np.minimum.reduce(
        [pts[:, 0] - bounds[0], bounds[1] - pts[:, 0], pts[:, 1] - bounds[2], bounds[3] - pts[:, 1]]
    )
    brute = np.minimum(edge, box_distance(pts, occupied))
    np.testing.assert_allclose(got[out], brute[out], rtol=0, atol=TOL)
    assert np.all(got[inside] <= TOL) and np.all(want[inside] <= TOL)
    # Inside: minus the distance to the nearest free point, a free cell's square or the grid's edge.
    if inside.any():
        q = pts[inside]
        free = box_distance(q, cell_boxes(~grid.occupied, grid.resolution, grid.origin))
        to_edge = np.minimum.reduce([q[:, 0] - x0, x1 - q[:, 0], q[:, 1] - y0, y1 - q[:, 1]])
        depth = np.minimum(free, np.maximum(to_edge, 0.0))
        np.testing.assert_allclose(got[inside], np.minimum(edge[inside], -depth), rtol=0, atol=TOL)
    stats["inside"] += int(inside.sum())
    stats["near"] += int(np.sum(out & (brute < grid.resolution) & (brute > 0)))
    stats["outside_grid"] += int(
        np.sum((pts[:, 0] < x0) | (pts[:, 0] > x1) | (pts[:, 1] < y0) | (pts[:, 1] > y1))
    )
    stats["examples"] += 1


def run(batch: tuple[int, int]) -> dict:
    stats = dict.fromkeys(["inside", "near", "outside_grid", "examples"], 0)

    @settings(max_examples=50, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(grids(), st.integers(*batch))
    def prop(scene, n):
        grid, pad, rng = scene
        x0, x1, y0, y1 = grid.extent
        bounds = np.array([x0 - pad, x1 + pad, y0 - pad, y1 + pad])
        pts = points(grid, bounds, rng, n)
        if batch[0] > DIRECT:
            # Enough free points and enough points inside cells for the k-d tree of each.
            occ = np.argwhere(grid.occupied)
            if len(occ):
                cells = occ[rng.integers(len(occ), size=DIRECT + 1)]
                inner = grid.origin + grid.resolution * (
                    cells[:, ::-1] + rng.uniform(0.05, 0.95, (DIRECT + 1, 2))
                )
                pts = np.vstack([pts, inner])
            pts = np.vstack([pts, rng.uniform(bounds[[0, 2]], bounds[[1, 3]], (DIRECT + 1, 2))])
        check(grid, pad, pts, stats)

    prop()
    return stats


def test_small_batches_match_the_polygon_world():
    stats = run((1, DIRECT))
    assert stats["examples"] == 50
    # The examples were not all far from every cell.
    assert stats["inside"] > 50 and stats["near"] > 50 and stats["outside_grid"] > 20


def test_large_batches_match_the_polygon_world():
    stats = run((DIRECT + 1, 300))
    assert stats["examples"] == 50
    assert stats["inside"] > 500 and stats["near"] > 500 and stats["outside_grid"] > 100


def test_points_around_one_cell():
    # One occupied cell [1, 2] x [1, 2] in a 3 x 3 grid of unit cells.
    occ = np.zeros((3, 3), dtype=bool)
    occ[1, 1] = True
    world = World(None, grid=OccupancyGrid(occ, 1.0, [0.0, 0.0]))
    pts = np.array([[2.3, 2.4], [1.5, 0.5], [1.5, 1.5], [1.9, 1.5], [2.0, 1.5]])
    # Corner (2, 2) at (0.3, 0.4); the cell's bottom side; 0.5 deep (the nearest free point is
    # 0.5 away); 0.1 deep; on the side.
    np.testing.assert_allclose(world.clearance(pts), [0.5, 0.5, -0.5, -0.1, 0.0], atol=1e-12)
    # The same points in a batch above DIRECT take the k-d tree path.
    many = np.vstack([pts] * 20)
    np.testing.assert_allclose(world.clearance(many), np.tile([0.5, 0.5, -0.5, -0.1, 0.0], 20), atol=1e-12)
