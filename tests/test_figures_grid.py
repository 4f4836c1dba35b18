"""Occupancy-grid maps in figures and animations: one image, any-pooled, no occupied cell lost."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image, ImageSequence

import mprrt
from mprrt import viz
from mprrt.planning.result import Path, PlanResult, PlanStats, Status, Tree
from mprrt.viz import figures
from mprrt.world.occupancy import OccupancyGrid

OBSTACLE = figures.OBSTACLE_COLOR


def _hex_rgb(color: str) -> np.ndarray:
    c = color.lstrip("#")
    return np.array([int(c[i : i + 2], 16) for i in (0, 2, 4)], dtype=float)


def _dark(rgb: np.ndarray, tol: float = 30.0) -> np.ndarray:
    """Mask of the pixels of the obstacle colour."""
    return np.linalg.norm(np.asarray(rgb, dtype=float)[..., :3] - _hex_rgb(OBSTACLE), axis=-1) < tol


def _pixels(path) -> np.ndarray:
    with Image.open(path) as img:
        img.load()
        return np.asarray(img.convert("RGB"), dtype=float)


def _drawn(fig) -> tuple[np.ndarray, object]:
    """Draw ``fig``; return its RGB pixels and ``to_pixel(x, y) -> (col, row)`` of its map axes."""
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(float)
    trans = fig.axes[0].transData
    height = rgb.shape[0]

    def to_pixel(x: float, y: float) -> tuple[int, int]:
        dx, dy = trans.transform([x, y])
        return int(np.floor(dx)), int(np.floor(height - dy))

    return rgb, to_pixel


def _block_world(**kwargs) -> mprrt.World:
    """A 10 x 10 m grid of 0.1 m cells, one block occupied: x 2 to 4, y 6 to 8 (rows 60 to 80)."""
    cells = np.zeros((100, 100), dtype=bool)
    cells[60:80, 20:40] = True
    return mprrt.World(None, grid=OccupancyGrid(cells, 0.1, [0.0, 0.0]), name="block", **kwargs)


def _wall_world(n: int = 4000) -> tuple[mprrt.World, int, int]:
    """``n`` x ``n`` cells of 0.05 m, a vertical and a horizontal wall each one cell thick."""
    cells = np.zeros((n, n), dtype=bool)
    col, row = 1234, 3210
    cells[200:3800, col] = True
    cells[row, 300:3700] = True
    return mprrt.World(None, grid=OccupancyGrid(cells, 0.05, [0.0, 0.0]), name="walls"), col, row


def _hand_result(world: mprrt.World, start, indices) -> PlanResult:
    """A PlanResult around a hand-made path, its tree the path's chain (no planning)."""
    pset = mprrt.builtin_set("CAR1")
    path = Path.from_indices(start, pset, indices)
    n = len(path.nodes)
    tree = Tree(
        path.nodes.copy(),
        np.arange(-1, n - 1, dtype=np.int64),
        np.concatenate([[-1], path.indices]).astype(np.int64),
        np.concatenate([[0.0], np.cumsum(pset.costs[path.indices])]),
    )
    problem = mprrt.Problem(world, pset, start, path.end[:2], robot=mprrt.Robot.disc(0.3))
    return PlanResult(Status.FOUND, path, tree, PlanStats("rrt", 0), problem)


# --- the pooling ------------------------------------------------------------------------------


def _naive_pool(occ: np.ndarray, ky: int, kx: int) -> np.ndarray:
    ny, nx = occ.shape
    out = np.zeros((-(-ny // ky), -(-nx // kx)), dtype=bool)
    for r in range(out.shape[0]):
        for c in range(out.shape[1]):
            out[r, c] = occ[r * ky : (r + 1) * ky, c * kx : (c + 1) * kx].any()
    return out


@pytest.mark.parametrize(
    ("shape", "ky", "kx"), [((7, 9), 1, 1), ((7, 9), 2, 3), ((30, 17), 4, 4), ((5, 5), 8, 2)]
)
def test_any_pool_matches_naive(shape, ky, kx):
    rng = np.random.default_rng(sum(shape) + ky + kx)
    for density in (0.0, 0.02, 0.3):
        occ = rng.random(shape) < density
        got = figures._any_pool(occ, ky, kx)
        assert got.dtype == np.bool_
        assert np.array_equal(got, _naive_pool(occ, ky, kx))


# --- figures ----------------------------------------------------------------------------------


def test_plot_map_png(tmp_path):
    world = _block_world(start=[1.0, 1.0, 0.0], goal=[9.0, 1.0, 1.5])
    out = tmp_path / "deep" / "map.png"
    got = viz.plot_map(world, out, size=(5, 4), dpi=100)
    assert got == out and out.is_file() and out.stat().st_size > 0
    with Image.open(out) as img:
        assert img.format == "PNG"
        assert img.size == (500, 400)
    rgb = _pixels(out)
    assert _dark(rgb).sum() > 200  # the block
    assert (np.linalg.norm(rgb - _hex_rgb(figures.START_COLOR), axis=-1) < 30).sum() > 10
    assert (np.linalg.norm(rgb - _hex_rgb(figures.GOAL_COLOR), axis=-1) < 30).sum() > 10
    assert list(tmp_path.rglob(".map.png.*")) == []  # no temporary left
    with Image.open(viz.plot_map(world, tmp_path / "default.png")) as img:
        assert img.size == (7 * 120, 7 * 120)


def test_render_map_title_axes_and_one_image():
    fig = viz.render_map(_block_world())
    ax = fig.axes[0]
    assert ax.get_title() == "block · 10 x 10 m · 100 x 100 cells of 0.1 m"
    assert ax.get_xlabel() == "x (m)" and ax.get_ylabel() == "y (m)"
    assert len(ax.images) == 1  # the whole grid, not a patch per cell
    assert len(ax.patches) == 1  # the bounds frame
    image = ax.images[0]
    assert image.get_interpolation() == "nearest" and image.origin == "lower"
    assert viz.render_map(_block_world(), title="mine").axes[0].get_title() == "mine"
    plain = viz.render_map(mprrt.load_map("maze_small"))
    assert len(plain.axes[0].images) == 0 and plain.axes[0].get_title().startswith("maze_small · ")


def test_map_with_walls_polygons_and_grid():
    cells = np.zeros((50, 50), dtype=bool)
    cells[40:45, 40:45] = True  # x 8 to 9, y 8 to 9
    world = mprrt.World(
        [0, 10, 0, 10],
        walls=[mprrt.Wall([[1, 1], [1, 4]], 0.2)],
        polygons=[[[5, 1], [7, 1], [6, 3]]],
        grid=OccupancyGrid(cells, 0.2, [0.0, 0.0]),
    )
    rgb, to_pixel = _drawn(viz.render_map(world, size=(4, 4), dpi=100))
    for x, y in [(1.0, 2.5), (6.0, 1.8), (8.5, 8.5)]:  # the wall, the polygon, the grid block
        c, r = to_pixel(x, y)
        assert _dark(rgb[r, c]), (x, y)
    c, r = to_pixel(4.0, 6.0)
    assert not _dark(rgb[r, c])


def test_the_block_is_where_the_grid_says():
    """Row 0 is the bottom: the block at y 6 to 8 is drawn there, not at its mirror image y 2 to 4."""
    fig = viz.render_map(_block_world(), size=(4, 4), dpi=100)
    rgb, to_pixel = _drawn(fig)
    inside = [(2.2, 6.2), (3.0, 7.0), (3.8, 7.8)]
    outside = [(3.0, 3.0), (8.0, 2.0), (7.0, 7.0), (3.0, 8.4), (1.6, 7.0), (3.0, 5.6), (4.4, 7.0)]
    for x, y in inside:
        c, r = to_pixel(x, y)
        assert _dark(rgb[r, c]), (x, y)
        assert np.allclose(rgb[r, c], _hex_rgb(OBSTACLE), atol=2)  # the obstacles' colour exactly
    for x, y in outside:
        c, r = to_pixel(x, y)
        assert not _dark(rgb[r, c]), (x, y)
    # Inside the map, the dark pixels are the block's, to within a pixel each side (the text
    # and the frame outside it are dark too).
    c0, r1 = to_pixel(2.0, 6.0)
    c1, r0 = to_pixel(4.0, 8.0)
    left, bottom = to_pixel(0.1, 0.1)
    right, top = to_pixel(9.9, 9.9)
    rows, cols = np.nonzero(_dark(rgb[top : bottom + 1, left : right + 1]))
    rows, cols = rows + top, cols + left
    assert abs(cols.min() - c0) <= 1 and abs(cols.max() - c1) <= 1
    assert abs(rows.min() - r0) <= 1 and abs(rows.max() - r1) <= 1


def test_grid_with_offset_origin_and_wider_bounds():
    cells = np.zeros((30, 40), dtype=bool)
    cells[:, -1] = True  # the grid's right column, at x 5.75 to 6
    cells[10:12, 0:2] = True
    grid = OccupancyGrid(cells, 0.25, [-4.0, 1.0])  # x -4 to 6, y 1 to 8.5
    world = mprrt.World([-6, 8, -1, 10], grid=grid)
    rgb, to_pixel = _drawn(viz.render_map(world, size=(4, 4), dpi=100))
    for x, y in [(5.9, 2.0), (5.9, 8.0), (-3.8, 3.7)]:
        c, r = to_pixel(x, y)
        assert _dark(rgb[r, c]), (x, y)
    for x, y in [(6.3, 4.0), (5.9, 0.6), (5.9, 8.9), (-3.8, 2.0)]:  # just past the grid
        c, r = to_pixel(x, y)
        assert not _dark(rgb[r, c]), (x, y)


def test_thin_walls_survive_downsampling(tmp_path):
    world, col, row = _wall_world()
    fig = viz.render_map(world, size=(4, 4), dpi=100)
    rgb, to_pixel = _drawn(fig)
    drawn = fig.axes[0].images[0].get_array()
    assert drawn.shape[0] * drawn.shape[1] < 500 * 500  # pooled to about the pixels it gets
    xw = (col + 0.5) * 0.05
    yw = (row + 0.5) * 0.05
    dark = _dark(rgb)
    # Every pixel row along the vertical wall, and every pixel column along the horizontal one,
    # has a dark pixel at the wall.
    cw, _ = to_pixel(xw, 0.0)
    _, r_top = to_pixel(xw, 3790 * 0.05)
    _, r_bottom = to_pixel(xw, 210 * 0.05)
    assert dark[r_top : r_bottom + 1, cw - 1 : cw + 2].any(axis=1).all()
    _, rw = to_pixel(0.0, yw)
    c_left, _ = to_pixel(310 * 0.05, yw)
    c_right, _ = to_pixel(3690 * 0.05, yw)
    assert dark[rw - 1 : rw + 2, c_left : c_right + 1].any(axis=0).all()
    # ... and nothing else is dark, apart from the walls' pixels.
    far_c, far_r = to_pixel(50.0, 50.0)
    assert not dark[far_r - 5 : far_r + 5, far_c - 5 : far_c + 5].any()
    # Saved at a lower dpi than drawn, the image is pooled again for the pixels it gets then.
    out = viz.plot_map(world, tmp_path / "low.png", size=(4, 4), dpi=40)
    low = _dark(_pixels(out))
    assert low.any(axis=0).sum() > 100 and low.any(axis=1).sum() > 100  # both walls, end to end


def test_isolated_cells_survive_downsampling():
    rng = np.random.default_rng(3)
    n = 4000
    cells = np.zeros((n, n), dtype=bool)
    picks = rng.integers(200, n - 200, (8, 2)) // 400 * 400  # 8 single cells, far apart
    cells[picks[:, 0], picks[:, 1]] = True
    world = mprrt.World(None, grid=OccupancyGrid(cells, 0.05, [0.0, 0.0]))
    rgb, to_pixel = _drawn(viz.render_map(world, size=(4, 4), dpi=100))
    dark = _dark(rgb)
    for iy, ix in picks:
        c, r = to_pixel((ix + 0.5) * 0.05, (iy + 0.5) * 0.05)
        assert dark[r - 1 : r + 2, c - 1 : c + 2].any(), (iy, ix)


def test_plot_plan_with_grid(tmp_path):
    result = _hand_result(_block_world(), [1.0, 1.0, 0.0], [0, 0, 0])
    out = viz.plot_plan(result, tmp_path / "plan.png", size=(5, 4), dpi=100)
    with Image.open(out) as img:
        assert img.format == "PNG" and img.size == (500, 400)
    fig = viz.render_plan(result, inset=False)
    assert len(fig.axes[0].images) == 1
    rgb, to_pixel = _drawn(fig)
    c, r = to_pixel(3.0, 7.0)
    assert _dark(rgb[r, c])
    c, r = to_pixel(3.0, 3.0)
    assert not _dark(rgb[r, c])


def test_plot_map_refuses_bad_input(tmp_path):
    with pytest.raises(mprrt.InvalidInputError, match="world must be an mprrt World, got str"):
        viz.plot_map("maze_small", tmp_path / "map.png")
    blocker = tmp_path / "blocker"
    blocker.write_text("not a directory")
    with pytest.raises(OSError):
        viz.plot_map(_block_world(), blocker / "map.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blocker"]


# --- animations -------------------------------------------------------------------------------


def test_animate_path_over_a_grid(tmp_path):
    world = _block_world()
    planned = _hand_result(world, [1.0, 1.0, 0.0], [0, 0, 0])
    out = viz.animate_path(planned, tmp_path / "robot.gif", size=(3, 3), dpi=60, max_frames=5)
    assert out.is_file() and out.stat().st_size > 0
    with Image.open(out) as img:
        assert img.format == "GIF" and img.size == (180, 180)
        frames = [np.asarray(f.convert("RGB"), dtype=float) for f in ImageSequence.Iterator(img)]
    assert len(frames) >= 2
    anim = viz.render_path_animation(planned, size=(3, 3), dpi=60, max_frames=5)
    c, r = (round(v) for v in anim.to_pixel(3.0, 7.0))
    c_far, r_far = (round(v) for v in anim.to_pixel(3.0, 3.0))
    for frame in [*frames, *anim.frames]:
        assert _dark(frame[r, c]) and not _dark(frame[r_far, c_far])


def test_animations_pool_the_grid_once(monkeypatch):
    """The world is static: drawn once into the blitted background, not once a frame."""
    world, _, _ = _wall_world()
    calls = []
    pool = figures._any_pool
    monkeypatch.setattr(figures, "_any_pool", lambda *a: calls.append(1) or pool(*a))
    result = _hand_result(world, [20.0, 20.0, 0.0], [0] * 6)
    anim = viz.render_path_animation(result, size=(3, 3), dpi=60, max_frames=12)
    assert len(anim.frames) == 12 and len(calls) == 1
    calls.clear()
    growth = viz.render_growth_animation(result, size=(3, 3), dpi=60, max_frames=8)
    assert len(growth.frames) == 8 and len(calls) == 1
    c, r = (round(v) for v in growth.to_pixel((1234 + 0.5) * 0.05, 100.0))
    assert _dark(growth.frames[-1][r, c - 1 : c + 2]).any()


def test_a_free_start_heading_is_drawn_at_the_heading_the_path_starts_at():
    """Without a path there is no heading to draw; with one, the arrow is the path's."""
    from mprrt.viz.figures import _start_of

    world = mprrt.load_map("maze_small")
    problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start[:2], world.goal)
    result = mprrt.plan(problem, seed=0)
    assert result.found and mprrt.validate(result).ok
    pose, heading = _start_of(result)
    assert heading and np.array_equal(pose, result.path.start)
    lost = mprrt.plan(problem, seed=0, max_iterations=1)
    assert not lost.found
    assert _start_of(lost)[1] is False
    viz.render_plan(lost)  # draws without a heading arrow
