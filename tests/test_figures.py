"""Figures: PNGs of plans and primitive sets, written atomically, matplotlib loaded lazily."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from matplotlib.path import Path as MplPath
from PIL import Image

import mprrt
from mprrt import Robot, validate_path, viz


def _hex_rgb(color: str) -> np.ndarray:
    c = color.lstrip("#")
    return np.array([int(c[i : i + 2], 16) for i in (0, 2, 4)], dtype=float)


def _pixels(path) -> np.ndarray:
    with Image.open(path) as img:
        img.load()
        return np.asarray(img.convert("RGB"), dtype=float)


def _n_colours(rgb: np.ndarray) -> int:
    return len(np.unique(rgb.reshape(-1, 3), axis=0))


def _near(rgb: np.ndarray, color: str, tol: float = 30.0) -> int:
    """Number of pixels within ``tol`` (Euclidean, RGB) of ``color``."""
    return int((np.linalg.norm(rgb - _hex_rgb(color), axis=-1) < tol).sum())


@pytest.fixture(scope="module")
def solved():
    world = mprrt.load_map("maze_small")
    prob = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    res = mprrt.plan(prob, seed=0)
    return world, prob, res


@pytest.fixture(scope="module")
def failed():
    world = mprrt.load_map("maze_small")
    prob = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    res = mprrt.plan(prob, max_iterations=1, seed=0)
    return world, prob, res


def test_plan_is_valid(solved):

    world, prob, res = solved
    assert res.status is mprrt.Status.FOUND
    assert validate_path(res.path, world, Robot.disc(0.5), goal=prob.goal).ok


def test_plot_plan_png(solved, tmp_path):
    _, _, res = solved
    out = tmp_path / "deep" / "er" / "plan.png"
    got = viz.plot_plan(res, out, size=(5, 4), dpi=100)
    assert got == out and out.is_file()
    with Image.open(out) as img:
        assert img.format == "PNG"
        assert img.size == (500, 400)
    rgb = _pixels(out)
    assert _n_colours(rgb) > 20
    assert _near(rgb, viz.PATH_COLOR) > 200  # the blue path is drawn
    assert _near(rgb, "#3c3c3c") > 200  # the walls are filled
    assert list(tmp_path.rglob(".plan.png.*")) == []  # no temporary left


def test_plot_plan_default_size(solved, tmp_path):
    _, _, res = solved
    out = viz.plot_plan(res, tmp_path / "plan.png")
    with Image.open(out) as img:
        assert img.size == (7 * 120, 7 * 120)


def test_render_plan_title_and_content(solved):
    _, _, res = solved
    fig = viz.render_plan(res)
    ax = fig.axes[0]
    title = ax.get_title()
    for part in ("maze_small", "CAR1", res.stats.planner, f"cost {res.path.cost:.2f}"):
        assert part in title
    assert len(fig.axes) == 1 and len(ax.child_axes) == 1  # the map and its primitive-set inset
    # The whole tree is one compound path: a subpath (one MOVETO) for each edge.
    assert len(ax.collections) == 1 and len(ax.collections[0].get_paths()) == 1
    tree_path = ax.collections[0].get_paths()[0]
    assert (tree_path.codes == MplPath.MOVETO).sum() == len(res.tree) - 1
    xmin, xmax, ymin, ymax = res.world.bounds
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    assert x0 < xmin < xmax < x1 and y0 < ymin < ymax < y1
    assert x1 - x0 < 1.1 * (xmax - xmin)
    assert viz.render_plan(res, title="mine").axes[0].get_title() == "mine"
    bare = viz.render_plan(res, show_tree=False, inset=False)
    assert bare.axes[0].child_axes == [] and len(bare.axes[0].collections) == 0
    with pytest.raises(ValueError, match="inset"):
        viz.render_plan(res, inset="middle")


def test_failed_plan_still_drawn(failed, tmp_path):
    _, prob, res = failed
    assert res.status is mprrt.Status.NOT_FOUND and res.path is None
    fig = viz.render_plan(res, primitives=prob.primitives)
    title = fig.axes[0].get_title()
    assert "no path (not_found)" in title and "cost" not in title
    assert "CAR1" in title
    # By default the set is the result's own.
    fig = viz.render_plan(res)
    assert "no path (not_found)" in fig.axes[0].get_title() and "CAR1" in fig.axes[0].get_title()
    out = viz.plot_plan(res, tmp_path / "fail.png", size=(4, 4), dpi=80)
    with Image.open(out) as img:
        assert img.size == (320, 320)
    rgb = _pixels(out)
    assert _n_colours(rgb) > 10
    assert _near(rgb, viz.PATH_COLOR, tol=20) == 0  # no path drawn
    assert _near(rgb, "#d32f2f") > 20  # but the goal is


def test_goal_heading_drawn(solved):
    world, prob, res = solved
    goal = mprrt.Goal(prob.goal.position, 0.5, yaw=np.pi / 2)
    other = mprrt.Problem(world, prob.primitives, prob.start, goal, robot=prob.robot)
    res2 = mprrt.PlanResult(res.status, res.path, res.tree, res.stats, other)
    fig = viz.render_plan(res2)
    from matplotlib.patches import Wedge

    assert any(isinstance(p, Wedge) for p in fig.axes[0].patches)


def _start_ring(fig, start: np.ndarray) -> float:
    """Median distance (pixels) from the start of the green pixels behind its heading arrow."""
    ax = fig.axes[0]
    fig.canvas.draw()
    rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(float)
    h = rgb.shape[0]
    cx, cy = ax.transData.transform(start[:2])
    rows, cols = np.nonzero(np.linalg.norm(rgb - _hex_rgb("#2e9e3f"), axis=-1) < 40)
    dc, dr = cols + 0.5 - cx, rows + 0.5 - (h - cy)
    behind = dc * np.cos(start[2]) - dr * np.sin(start[2]) < -1.0  # rows grow downwards
    d = np.hypot(dc, dr)[behind]
    return float(np.median(d[(d > 6) & (d < 80)]))


def test_the_results_robot_is_drawn():
    world = mprrt.load_map("maze_small")
    drawn = []
    for radius in (0.3, 0.6):
        robot = mprrt.Robot.disc(radius)
        prob = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal, robot=robot)
        res = mprrt.plan(prob, seed=0)
        assert res.found and mprrt.validate(res).ok
        fig = viz.render_plan(res, size=(6, 6), dpi=100, inset=False)
        ax = fig.axes[0]
        scale = ax.transData.transform((1.0, 0.0))[0] - ax.transData.transform((0.0, 0.0))[0]
        ring = _start_ring(fig, res.start)
        assert ring == pytest.approx(radius * scale, abs=1.5)
        drawn.append(ring)
    assert drawn[1] > 1.7 * drawn[0]


def test_plot_plan_needs_a_result(solved, tmp_path):
    _, _, res = solved
    with pytest.raises(mprrt.InvalidInputError, match="result must be an mprrt PlanResult, got World"):
        viz.plot_plan(res.world, tmp_path / "plan.png")
    with pytest.raises(mprrt.InvalidInputError, match="result must be an mprrt PlanResult, got Path"):
        viz.render_plan(res.path)
    assert list(tmp_path.iterdir()) == []


def test_output_dir_is_a_file(solved, tmp_path):
    _, _, res = solved
    blocker = tmp_path / "blocker"
    blocker.write_text("not a directory")
    with pytest.raises(OSError):
        viz.plot_plan(res, blocker / "plan.png")
    with pytest.raises(OSError):
        viz.plot_primitive_set(mprrt.builtin_set("CAR1"), blocker / "set.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blocker"]
    assert blocker.read_text() == "not a directory"


def test_failed_save_leaves_nothing(solved, tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    _, _, res = solved
    out = tmp_path / "plan.png"
    out.write_bytes(b"old")

    def broken_savefig(self, fname, **kw):
        with open(fname, "wb") as fh:
            fh.write(b"\x89PNG half")
        raise RuntimeError("disk full")

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    with pytest.raises(RuntimeError, match="disk full"):
        viz.plot_plan(res, out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.png"]
    assert out.read_bytes() == b"old"


@pytest.mark.parametrize("name", list(mprrt.BUILTIN_SETS))
def test_plot_primitive_set(name, tmp_path):
    pset = mprrt.builtin_set(name)
    out = viz.plot_primitive_set(pset, tmp_path / f"{name}.png", size=(3, 2), dpi=100)
    with Image.open(out) as img:
        assert img.size == (300, 200)
    rgb = _pixels(out)
    assert _n_colours(rgb) > 10
    assert _near(rgb, "#1f3b73") > 50


def test_draw_primitive_set_axes():
    fig = viz.render_primitive_sets(["TURTLE3"], ncols=1)
    ax = fig.axes[0]
    assert ax.get_title() == "TURTLE3"
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    # every primitive end is in view, the 180 degree turn's straight included
    for end in mprrt.builtin_set("TURTLE3").ends:
        assert x0 < end[0] < x1 and y0 < end[1] < y1


def test_plot_primitive_sets_grid(tmp_path):
    names = list(mprrt.BUILTIN_SETS)
    out = viz.plot_primitive_sets([mprrt.builtin_set(n) for n in names], tmp_path / "sets.png", dpi=50)
    rows = -(-len(names) // 4)
    with Image.open(out) as img:
        assert img.size == (4 * 3 * 50, rows * 3 * 50)
    assert _n_colours(_pixels(out)) > 10
    fig = viz.render_primitive_sets(names, ncols=3)
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titles == names
    assert len(fig.axes) == 3 * -(-len(names) // 3)
    shared = viz.render_primitive_sets(names[:2], share_scale=True)
    assert shared.axes[0].get_xlim() == shared.axes[1].get_xlim()
    with pytest.raises(ValueError):
        viz.render_primitive_sets([])


def test_import_viz_does_not_import_matplotlib():
    code = "import mprrt, mprrt.viz, sys; assert 'matplotlib' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)
