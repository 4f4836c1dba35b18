"""Animations: the robot drives real, validated plans; checked on the decoded frames themselves."""

from __future__ import annotations

import itertools
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image, ImageSequence

import mprrt
from mprrt import Robot, viz
from mprrt.viz import animation
from mprrt.viz.animation import encoders, timing
from mprrt.viz.animation import growth as growth_animation
from mprrt.viz.animation import path as path_animation

# On one xdist worker: its module fixtures plan the paths they draw once, not once a worker.
pytestmark = pytest.mark.xdist_group("test_animation")

FPS = 25
SIZE = (4, 4)  # 400 x 400 frames keep the tests quick
DPI = 100


def _hex_rgb(color: str) -> np.ndarray:
    c = color.lstrip("#")
    return np.array([int(c[i : i + 2], 16) for i in (0, 2, 4)], dtype=float)


def _near(rgb: np.ndarray, color: str, tol: float = 40.0) -> np.ndarray:
    """Mask of the pixels within ``tol`` (Euclidean, RGB) of ``color``."""
    return np.linalg.norm(np.asarray(rgb, dtype=float) - _hex_rgb(color), axis=-1) < tol


def _robot_centroid(rgb: np.ndarray) -> tuple[float, float, int]:
    """Centroid (col, row) of the robot's outline pixels, and how many there are."""
    rows, cols = np.nonzero(_near(rgb, animation.ROBOT_EDGE_COLOR))
    if len(rows) == 0:
        return math.nan, math.nan, 0
    return float(cols.mean()), float(rows.mean()), len(rows)


def _decode(path) -> tuple[list[np.ndarray], list[int]]:
    """Every frame of a GIF as RGB (composited as a viewer shows it), and the delays in ms."""
    frames, delays = [], []
    with Image.open(path) as img:
        assert img.format == "GIF"
        for frame in ImageSequence.Iterator(img):
            frames.append(np.asarray(frame.convert("RGB"), dtype=float))
            delays.append(frame.info.get("duration"))
    return frames, delays


def _without_tree(result: mprrt.PlanResult) -> mprrt.PlanResult:
    """The result's path with its problem and nothing else, as a path file reads back."""
    return mprrt.PlanResult.from_path(result.path, result.problem)


def _plan(set_name: str, seed: int, radius: float = 0.5):
    world = mprrt.load_map("maze_small")
    robot = mprrt.Robot.disc(radius)
    problem = mprrt.Problem(world, mprrt.builtin_set(set_name), world.start, world.goal, robot=robot)
    result = mprrt.plan(problem, seed=seed)
    assert result.found
    assert mprrt.validate_path(result.path, world, Robot.disc(radius), goal=problem.goal).ok
    return world, problem, result


@pytest.fixture(scope="module")
def car1():
    return _plan("CAR1", 0)


@pytest.fixture(scope="module")
def turtle3():
    # seed 4: the path turns in place by 90 degrees both ways and once by 180 degrees
    world, problem, result = _plan("TURTLE3", 4)
    turns = {round(math.degrees(problem.primitives[int(i)].turn)) for i in result.path.indices}
    assert {90, -90, 180} <= turns
    return world, problem, result


@pytest.fixture(scope="module")
def car1_gif(car1, tmp_path_factory):
    """The same CAR1 animation rendered in memory and written as a GIF."""
    _, _, result = car1
    kwargs = dict(show_tree=True, fps=FPS, size=SIZE, dpi=DPI, max_frames=150)
    anim = viz.render_path_animation(result, **kwargs)
    out = tmp_path_factory.mktemp("anim") / "car1.gif"
    assert viz.animate_path(result, out, **kwargs) == out
    frames, delays = _decode(out)
    return anim, frames, delays, out


# --- timing -----------------------------------------------------------------------------------


def test_plans_are_valid(car1, turtle3):
    for world, problem, result in (car1, turtle3):
        assert mprrt.validate_path(result.path, world, Robot.disc(0.5), goal=problem.goal).ok


def test_frame_poses_real_time(car1):
    _, problem, result = car1
    path = result.path
    poses = viz.path_frame_poses(path, fps=FPS, speed=2.0, max_frames=10_000)
    # CAR1's arcs (radius 1) turn at 2 rad/s at speed 2, below 180 deg/s: translation sets the pace
    assert len(poses) == math.ceil(path.length / 2.0 * FPS) + 1
    np.testing.assert_allclose(poses[0], path.start)
    np.testing.assert_array_equal(poses[-1], path.end)
    assert problem.goal.contains(poses[-1:])[0]
    steps = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    assert steps.max() <= 2.0 / FPS + 1e-9  # never faster than the speed
    assert steps.min() > 0.5 * 2.0 / FPS  # a steady pace: no stalls on a car path


def test_frame_poses_in_place_turns_take_time(turtle3):
    _, problem, result = turtle3
    path = result.path
    turn_speed = math.radians(180)
    poses = viz.path_frame_poses(path, fps=FPS, speed=2.0, turn_speed=turn_speed, max_frames=10_000)
    total_turn = sum(abs(problem.primitives[int(i)].turn) for i in path.indices)
    duration = path.length / 2.0 + total_turn / turn_speed
    assert len(poses) == math.ceil(duration * FPS - 1e-9) + 1
    np.testing.assert_array_equal(poses[-1], path.end)
    dyaw = np.abs(mprrt.se2.wrap_angle(np.diff(poses[:, 2])))
    assert dyaw.max() <= turn_speed / FPS + 1e-9
    # in place: same position, new heading; the 180 degree turn takes a whole second
    still = np.hypot(*np.diff(poses[:, :2], axis=0).T) < 1e-9
    assert np.count_nonzero(still & (dyaw > 1e-6)) > 0
    runs, run = [], 0
    for s in still:
        run = run + 1 if s else 0
        runs.append(run)
    assert max(runs) >= FPS - 2


def test_frame_poses_speed_up_to_fit_max_frames(turtle3):
    path = turtle3[2].path
    full = viz.path_frame_poses(path, fps=FPS, max_frames=10_000)
    poses = viz.path_frame_poses(path, fps=FPS, max_frames=60)
    assert len(full) > 60 and len(poses) == 60
    np.testing.assert_allclose(poses[0], path.start)
    np.testing.assert_array_equal(poses[-1], path.end)
    # uniformly faster: every frame is the same time step apart along the motion
    tl = timing.timeline(path, 2.0, math.radians(180))
    plan = timing.frame_plan(path, FPS, 2.0, math.radians(180), 60)
    np.testing.assert_allclose(np.diff(plan.times), tl.duration / 59)
    assert plan.speedup == pytest.approx(tl.duration * FPS / 59)


def test_path_without_segments_is_one_frame(car1, tmp_path):
    _, _, result = car1
    still = mprrt.Path.from_indices(result.path.start, result.path.primitive_set, [])
    assert viz.path_frame_poses(still).shape == (1, 3)
    planned = mprrt.PlanResult.from_path(still, result.problem)
    out = viz.animate_path(planned, tmp_path / "still.gif", size=SIZE, dpi=DPI)
    frames, _ = _decode(out)
    assert len(frames) == 1


# --- the path animation, on its frames ----------------------------------------------------------


def test_gif_plays(car1_gif):
    anim, frames, delays, _ = car1_gif
    assert len(frames) == len(anim.frames) == len(anim.poses) > 10
    assert frames[0].shape == (SIZE[1] * DPI, SIZE[0] * DPI, 3)
    assert all(abs(d - 1000 / FPS) <= 10 for d in delays[:-1])
    assert delays[-1] >= 1000  # the end is held before looping
    for a, b in itertools.pairwise(frames):
        assert np.abs(a - b).max() > 30  # every frame shows something new


def test_gif_frames_match_rendered_frames(car1_gif):
    anim, frames, _, _ = car1_gif
    for k in (0, len(frames) // 2, len(frames) - 1):
        diff = np.abs(frames[k] - anim.frames[k].astype(float))
        assert diff.mean() < 4.0  # only the 255-colour palette in between


def test_robot_follows_the_path(car1_gif):
    anim, frames, _, _ = car1_gif
    n = len(frames)
    for k in sorted({0, 1, n // 5, n // 3, n // 2, 2 * n // 3, n - 2, n - 1}):
        col, row, count = _robot_centroid(frames[k])
        assert count > 20, k
        want = anim.to_pixel(anim.poses[k, 0], anim.poses[k, 1])
        assert math.hypot(col - want[0], row - want[1]) < 2.5, (k, (col, row), want)


def test_robot_starts_at_start_and_ends_in_goal(car1, car1_gif):
    _, problem, result = car1
    anim, frames, _, _ = car1_gif
    np.testing.assert_allclose(anim.poses[0], result.path.start)
    np.testing.assert_array_equal(anim.poses[-1], result.path.end)
    scale = anim.to_pixel(1.0, 0.0)[0] - anim.to_pixel(0.0, 0.0)[0]
    first = _robot_centroid(frames[0])
    start = anim.to_pixel(*result.path.start[:2])
    assert math.hypot(first[0] - start[0], first[1] - start[1]) < 2.5
    last = _robot_centroid(frames[-1])
    goal = anim.to_pixel(*problem.goal.position)
    assert math.hypot(last[0] - goal[0], last[1] - goal[1]) <= problem.goal.tolerance * scale + 2.0
    assert problem.goal.contains(anim.poses[-1:])[0]


def test_path_grows_frame_by_frame(car1_gif):
    _, frames, _, _ = car1_gif
    blue = [np.count_nonzero(_near(f, viz.PATH_COLOR, 25)) for f in frames]
    assert blue[-1] > blue[len(blue) // 2] > blue[0]
    assert all(b >= a - 15 for a, b in itertools.pairwise(blue))  # the robot hides a little


def test_in_place_turns_show_as_turns(turtle3, tmp_path):
    _, _, result = turtle3
    kwargs = dict(fps=8, size=SIZE, dpi=DPI, max_frames=2000)
    out = viz.animate_path(result, tmp_path / "turtle.gif", **kwargs)
    frames, _ = _decode(out)
    poses = viz.path_frame_poses(result.path, fps=8, max_frames=2000)  # what each frame shows
    assert len(frames) == len(poses)
    anim = viz.render_path_animation(result, **{**kwargs, "max_frames": 2})  # its pixel mapping
    still = np.hypot(*np.diff(poses[:, :2], axis=0).T) < 1e-9
    turning = np.flatnonzero(still & (np.abs(mprrt.se2.wrap_angle(np.diff(poses[:, 2]))) > 0.1))
    assert len(turning) >= 5
    scale = anim.to_pixel(1.0, 0.0)[0] - anim.to_pixel(0.0, 0.0)[0]
    r = 0.5 * scale
    for k in turning[:: max(1, len(turning) // 6)]:
        a, b = frames[k], frames[k + 1]
        ca, cb = _robot_centroid(a), _robot_centroid(b)
        assert math.hypot(ca[0] - cb[0], ca[1] - cb[1]) < 1.5  # the disc stays put
        col, row = anim.to_pixel(poses[k, 0], poses[k, 1])
        box = (slice(int(row - 2 * r), int(row + 2 * r) + 1), slice(int(col - 2 * r), int(col + 2 * r) + 1))
        arrow_a = _near(a[box], animation.ROBOT_HEADING_COLOR, 60)
        arrow_b = _near(b[box], animation.ROBOT_HEADING_COLOR, 60)
        assert arrow_a.sum() > 10 and arrow_b.sum() > 10
        assert np.count_nonzero(arrow_a != arrow_b) > 5  # ... and the arrow turns


def test_max_frames_is_respected(turtle3, tmp_path):
    _, _, result = turtle3
    out = viz.animate_path(result, tmp_path / "short.gif", size=SIZE, max_frames=40)
    frames, _ = _decode(out)
    assert 10 < len(frames) <= 40


def test_gif_delays_average_to_fps(car1, tmp_path):
    _, _, result = car1
    out = viz.animate_path(result, tmp_path / "30.gif", fps=30, size=SIZE, max_frames=90, hold=0)
    frames, delays = _decode(out)
    assert len(frames) == 90
    assert abs(sum(delays) - 90 * 1000 / 30) <= 10
    assert set(delays) <= {30, 40}


def test_goal_heading_and_no_tree(car1, tmp_path):
    world, _, result = car1
    goal = mprrt.Goal(result.goal.position, 0.8, yaw=-math.pi / 2, yaw_tolerance=math.radians(30))
    problem = mprrt.Problem(world, result.primitives, result.start, goal, robot=result.robot)
    planned = mprrt.PlanResult.from_path(result.path, problem)
    anim = viz.render_path_animation(planned, size=SIZE, max_frames=3, full_path=False)
    assert len(anim.frames) == 3
    wedge = anim.frames[0].astype(float)
    assert np.count_nonzero(_near(wedge, mprrt.viz.figures.GOAL_COLOR, 60)) > 30


def _ring_radius(rgb: np.ndarray, color: str, centre, yaw: float, tol: float = 40.0) -> float:
    """Median distance (pixels) from ``centre`` of the ``color`` pixels behind the heading ``yaw``.

    Behind: away from the heading arrow, which shares the outline's colour.
    """
    rows, cols = np.nonzero(_near(rgb, color, tol))
    dc, dr = cols - centre[0], rows - centre[1]
    behind = dc * math.cos(yaw) - dr * math.sin(yaw) < -1.0  # rows grow downwards
    d = np.hypot(dc, dr)[behind]
    return float(np.median(d[d < 60])) if np.any(d < 60) else math.nan


@pytest.fixture(scope="module")
def small_and_large_robots():
    return _plan("CAR1", 0, radius=0.3), _plan("CAR1", 0, radius=0.6)


def test_the_results_robot_is_drawn(small_and_large_robots):
    radii = []
    for _, problem, result in small_and_large_robots:
        anim = viz.render_path_animation(result, size=(6, 6), dpi=DPI, max_frames=2)
        scale = anim.to_pixel(1.0, 0.0)[0] - anim.to_pixel(0.0, 0.0)[0]
        centre = anim.to_pixel(*result.start[:2])
        drawn = _ring_radius(anim.frames[0], animation.ROBOT_EDGE_COLOR, centre, result.start[2])
        assert drawn == pytest.approx(problem.robot.radius * scale, abs=1.5)
        radii.append(drawn)
        g = viz.render_growth_animation(result, size=(6, 6), dpi=DPI, max_frames=3)
        start = _ring_radius(g.frames[0], mprrt.viz.figures.START_COLOR, centre, result.start[2])
        assert start == pytest.approx(problem.robot.radius * scale, abs=1.5)
    assert radii[1] > 1.7 * radii[0]


def test_a_path_is_driven_by_its_problems_robot(small_and_large_robots):
    world, problem, result = small_and_large_robots[1]
    kwargs = dict(size=SIZE, dpi=DPI, max_frames=3)

    def driven_by(robot: mprrt.Robot):
        again = mprrt.Problem(world, problem.primitives, problem.start, problem.goal, robot=robot)
        return viz.render_path_animation(mprrt.PlanResult.from_path(result.path, again), **kwargs)

    by_robot = driven_by(mprrt.Robot.disc(0.6))
    from_result = viz.render_path_animation(result, **kwargs)
    smaller = driven_by(mprrt.Robot.disc(0.3))
    for k in range(3):
        np.testing.assert_array_equal(by_robot.frames[k], from_result.frames[k])
    assert np.any(smaller.frames[0] != by_robot.frames[0])


def _ink_box(frame: np.ndarray, rows: slice) -> tuple[int, int, int, int, float]:
    """The box (top, bottom, left, right) of the non-white pixels in ``rows``, and their ink."""
    ink = 255.0 - np.asarray(frame[rows, :, :3], dtype=float).mean(axis=2)
    r, c = np.nonzero(ink > 40)
    return r.min(), r.max(), c.min(), c.max(), float(ink.sum())


@pytest.mark.parametrize("text", ["t = 12.3 s  (\u00d72.7 speed)", "363 / 363 nodes \u00b7 path cost 55.50"])
def test_the_frame_label_sits_where_matplotlib_draws_the_title(text):
    """The clock and the node count are drawn by Pillow in place of the title matplotlib lays
    out: the same text inks the same box (within a pixel or two) with about the same ink."""
    fig, ax = animation.canvas.map_axes(mprrt.World([0, 10, 0, 10]), SIZE, DPI)
    title = ax.set_title(text, loc="right", fontsize=9, color="#333333")
    fig.canvas.draw()
    by_matplotlib = np.array(fig.canvas.buffer_rgba())
    label = animation.label.FrameLabel(title)
    fig.canvas.draw()  # the title is empty now
    blank = np.array(fig.canvas.buffer_rgba())
    by_pillow = label.draw(blank.copy(), text)
    above = slice(0, int(by_matplotlib.shape[0] - ax.bbox.y1) - 1)  # the band over the axes
    assert not (255 - blank[above, :, :3] > 40).any()  # nothing there but the label
    want, got = _ink_box(by_matplotlib, above), _ink_box(by_pillow, above)
    # Right-aligned on the same baseline; hinting and kerning make Pillow's line a few pixels
    # narrower over its 150 to 200 (the left end moves), with the same ink to 1 %.
    top, bottom, left, right, ink = got
    assert abs(top - want[0]) <= 1 and abs(bottom - want[1]) <= 1 and abs(right - want[3]) <= 1, (got, want)
    assert abs(left - want[2]) <= 0.04 * (want[3] - want[2]), (got, want)
    assert ink == pytest.approx(want[4], rel=0.01)
    assert label.draw(blank.copy(), "") is not None and (label.draw(blank.copy(), "") == blank).all()


def test_the_frame_label_draws_with_pillows_font_when_it_cannot_open_matplotlibs(monkeypatch):
    # Pillow refuses every font file (its own font, which load_default reads from memory, stays).
    # matplotlib is left alone: its caches would keep a font it was handed here for later tests.
    from PIL import ImageFont

    real, refused = ImageFont.truetype, []

    def refuse_files(font, *args, **kwargs):
        if isinstance(font, (str, os.PathLike)):
            refused.append(font)
            raise OSError("cannot open resource")
        return real(font, *args, **kwargs)

    monkeypatch.setattr(ImageFont, "truetype", refuse_files)
    fig, ax = animation.canvas.map_axes(mprrt.World([0, 10, 0, 10]), SIZE, DPI)
    title = ax.set_title("t = 0.0 s", loc="right", fontsize=9)
    fig.canvas.draw()
    label = animation.label.FrameLabel(title)
    fig.canvas.draw()  # without the title's text
    blank = np.array(fig.canvas.buffer_rgba())
    drawn = label.draw(blank.copy(), "t = 1.0 s")
    above = slice(0, int(blank.shape[0] - ax.bbox.y1) - 1)
    assert refused  # matplotlib's font file was tried first
    assert (drawn[above] != blank[above]).any() and (drawn[above.stop :] == blank[above.stop :]).all()


# --- encoders, through their one protocol -------------------------------------------------------


def _frames_through(sink: encoders.FrameSink, frames: list[np.ndarray]) -> None:
    sink.add(frames[0])
    sink.add(frames[1], repeat=3)
    sink.extend_last(0.5)
    sink.finish()
    sink.abort()


def _test_frames() -> list[np.ndarray]:
    a = np.full((20, 30, 4), 255, dtype=np.uint8)
    b = a.copy()
    b[5:15, 5:15, :3] = _hex_rgb(animation.ROBOT_EDGE_COLOR).astype(np.uint8)
    return [a, b]


def test_gif_sink(tmp_path):
    frames = _test_frames()
    out = tmp_path / "sink.gif"
    sink = encoders.GifSink(out, np.vstack([f[..., :3] for f in frames]), fps=10)
    _frames_through(sink, frames)
    decoded, delays = _decode(out)
    assert len(decoded) == 2 and decoded[0].shape == (20, 30, 3)
    np.testing.assert_array_equal(decoded[1], frames[1][..., :3])
    assert delays == [100, 800]  # three frame times, then half a second more


def test_mp4_sink(tmp_path):
    # A stand-in for ffmpeg that stores the raw frames it is sent: what the sink pipes is checked.
    fake = tmp_path / "ffmpeg"
    fake.write_text('#!/bin/sh\nfor last; do :; done\ncat > "$last"\n')
    fake.chmod(0o755)
    frames = _test_frames()
    out = tmp_path / "sink.mp4"
    _frames_through(encoders.Mp4Sink(str(fake), out, 30, 20, fps=10), frames)
    raw = np.frombuffer(out.read_bytes(), dtype=np.uint8).reshape(-1, 20, 30, 3)
    assert len(raw) == 1 + 3 + 5  # the hold repeats the last frame: 0.5 s at 10 fps
    np.testing.assert_array_equal(raw[0], frames[0][..., :3])
    assert all(np.array_equal(f, frames[1][..., :3]) for f in raw[1:])


# --- growth -------------------------------------------------------------------------------------


def test_growth_frames(car1):
    _, _, result = car1
    g = viz.render_growth_animation(result, fps=FPS, size=SIZE, dpi=DPI, max_frames=120)
    assert len(g.frames) <= 120
    assert g.nodes[0] == 1 and g.nodes[-1] == len(result.tree)
    assert np.all(np.diff(g.nodes) >= 0)
    growing = np.flatnonzero(~g.path_shown)
    held = np.flatnonzero(g.path_shown)
    assert len(held) == round(1.5 * FPS) and held[0] == growing[-1] + 1
    tree_px = [np.count_nonzero(_near(g.frames[k], animation.GROWTH_TREE_COLOR, 30)) for k in growing]
    assert all(b >= a for a, b in itertools.pairwise(tree_px))
    assert tree_px[-1] - tree_px[0] > 10 * max(tree_px[1] - tree_px[0], 1)  # grey text counts too
    for k in growing[:-1]:
        assert np.any(g.frames[k] != g.frames[k + 1])
    blue = _near(g.frames[-1], viz.PATH_COLOR, 25)
    assert np.count_nonzero(blue) > 300
    assert np.count_nonzero(_near(g.frames[growing[-1]], viz.PATH_COLOR, 25)) < 20


def test_growth_gif(car1, tmp_path):
    _, _, result = car1
    out = viz.animate_growth(result, tmp_path / "grow.gif", size=SIZE, dpi=DPI, max_frames=80)
    frames, delays = _decode(out)
    assert 10 < len(frames) <= 80
    for a, b in itertools.pairwise(frames):
        assert np.any(a != b)
    assert np.count_nonzero(_near(frames[-1], viz.PATH_COLOR, 25)) > 300
    assert np.count_nonzero(_near(frames[-2], viz.PATH_COLOR, 25)) < 20
    assert delays[-1] == pytest.approx(1000 * round(1.5 * FPS) / FPS, abs=10)  # the hold, as one frame
    tree_px = [np.count_nonzero(_near(f, animation.GROWTH_TREE_COLOR, 30)) for f in frames[:-1]]
    assert all(b >= a for a, b in itertools.pairwise(tree_px))


def test_growth_fits_tiny_max_frames(car1):
    _, _, result = car1
    g = viz.render_growth_animation(result, size=SIZE, max_frames=2)
    assert len(g.frames) == 2 and g.nodes.tolist() == [1, len(result.tree)]
    full = viz.render_growth_animation(result, size=SIZE, max_frames=60, hold_frames=0)
    assert len(full.frames) <= 60
    # the whole tree is drawn in the end however few frames there are
    tree_small = np.count_nonzero(_near(g.frames[-1], animation.GROWTH_TREE_COLOR, 30))
    tree_full = np.count_nonzero(_near(full.frames[-1], animation.GROWTH_TREE_COLOR, 30))
    assert tree_small == pytest.approx(tree_full, rel=0.05)


def test_growth_without_path(car1, tmp_path):
    _, problem, _ = car1
    failed = mprrt.plan(problem, max_iterations=30, seed=0)
    assert failed.path is None
    out = viz.animate_growth(failed, tmp_path / "nopath.gif", size=SIZE, max_frames=30)
    frames, _ = _decode(out)
    assert len(frames) > 2
    assert np.count_nonzero(_near(frames[-1], viz.PATH_COLOR, 25)) == 0


# --- output formats, validation and atomic writes -----------------------------------------------


def test_mp4_without_ffmpeg(car1, tmp_path, monkeypatch):
    _, _, result = car1
    monkeypatch.setattr(shutil, "which", lambda *a, **k: None)

    def no_rendering(*a, **k):
        raise AssertionError("rendered before checking for ffmpeg")

    monkeypatch.setattr(path_animation, "_PathScene", no_rendering)
    monkeypatch.setattr(growth_animation, "_GrowthScene", no_rendering)
    with pytest.raises(mprrt.InvalidInputError, match=r"ffmpeg is not on the PATH: write a \.gif"):
        viz.animate_path(result, tmp_path / "a.mp4")
    with pytest.raises(mprrt.InvalidInputError, match="ffmpeg"):
        viz.animate_path(_without_tree(result), tmp_path / "a.mp4")
    with pytest.raises(mprrt.InvalidInputError, match="ffmpeg"):
        viz.animate_growth(result, tmp_path / "sub" / "g.mp4")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not installed")
def test_mp4_with_ffmpeg(car1, tmp_path):
    _, _, result = car1
    out = viz.animate_path(result, tmp_path / "a.mp4", size=SIZE, max_frames=30)
    data = out.read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 1000
    grow = viz.animate_growth(result, tmp_path / "g.mp4", size=(4.05, 4.05), max_frames=30)
    assert grow.read_bytes()[4:8] == b"ftyp"  # odd sizes are padded to even ones
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.mp4", "g.mp4"]


def test_failing_ffmpeg_leaves_nothing(car1, tmp_path, monkeypatch):
    _, _, result = car1
    fake = tmp_path / "bin" / "ffmpeg"
    fake.parent.mkdir()
    fake.write_text("#!/bin/sh\necho 'no encoder for you' >&2\nexit 3\n")
    fake.chmod(0o755)
    monkeypatch.setattr(shutil, "which", lambda *a, **k: str(fake))
    out = tmp_path / "out" / "a.mp4"
    with pytest.raises(mprrt.MprrtError, match="ffmpeg failed"):
        viz.animate_path(result, out, size=SIZE, max_frames=5)
    with pytest.raises(mprrt.MprrtError, match="ffmpeg failed"):
        viz.animate_growth(result, out, size=SIZE, max_frames=5)
    assert list((tmp_path / "out").iterdir()) == []


@pytest.mark.parametrize("name", ["anim.png", "anim", "anim.gif.txt"])
def test_unknown_suffix(car1, tmp_path, name):
    _, _, result = car1
    suffix = name.rpartition(".")[2] if "." in name else "no suffix"
    with pytest.raises(mprrt.InvalidInputError, match=suffix):
        viz.animate_path(result, tmp_path / name)
    with pytest.raises(mprrt.InvalidInputError, match=suffix):
        viz.animate_path(_without_tree(result), tmp_path / name)
    with pytest.raises(mprrt.InvalidInputError, match=suffix):
        viz.animate_growth(result, tmp_path / name)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("param", "value"),
    [
        ("fps", 0),
        ("fps", math.nan),
        ("speed", -1.0),
        ("speed", "fast"),
        ("turn_speed", math.inf),
        ("turn_speed", 0.0),
        ("dpi", 0),
        ("size", (0, 4)),
        ("size", "big"),
        ("size", (4, math.nan)),
        ("max_frames", 0),
        ("max_frames", 2.5),
        ("max_frames", True),
        ("hold", -1.0),
    ],
)
def test_bad_path_parameters(car1, tmp_path, param, value):
    _, _, result = car1
    for planned in (result, _without_tree(result)):
        with pytest.raises(mprrt.InvalidInputError, match=param):
            viz.animate_path(planned, tmp_path / "a.gif", **{param: value})
        if param != "hold":
            with pytest.raises(mprrt.InvalidInputError, match=param):
                viz.render_path_animation(planned, **{param: value})
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("param", "value"),
    [
        ("fps", -3),
        ("dpi", math.inf),
        ("size", (4,)),
        ("max_frames", 1),
        ("hold_frames", -1),
        ("hold_frames", 99),
    ],
)
def test_bad_growth_parameters(car1, tmp_path, param, value):
    _, _, result = car1
    kwargs = {"max_frames": 50, param: value}
    with pytest.raises(mprrt.InvalidInputError, match=param):
        viz.animate_growth(result, tmp_path / "g.gif", **kwargs)
    assert list(tmp_path.iterdir()) == []


def test_not_a_path(car1, tmp_path):
    world, _, result = car1
    with pytest.raises(
        mprrt.InvalidInputError, match=r"PlanResult \(from mprrt.plan or mprrt.load_plan\), got Tree"
    ):
        viz.animate_path(result.tree, tmp_path / "a.gif")
    with pytest.raises(mprrt.InvalidInputError, match="path must be an mprrt Path"):
        viz.path_frame_poses(result)
    with pytest.raises(mprrt.InvalidInputError, match="result must be an mprrt PlanResult, got Path"):
        viz.animate_growth(result.path, tmp_path / "g.gif")
    with pytest.raises(mprrt.InvalidInputError, match="result must be an mprrt PlanResult"):
        viz.render_growth_animation(world)
    assert list(tmp_path.iterdir()) == []


def test_a_path_alone_is_refused(car1, tmp_path):
    """A path is drawn with the problem it solves: PlanResult.from_path(path, problem)."""
    _, _, result = car1
    with pytest.raises(mprrt.InvalidInputError, match=r"result must be an mprrt PlanResult .*, got Path"):
        viz.animate_path(result.path, tmp_path / "a.gif")
    with pytest.raises(mprrt.InvalidInputError, match=r"result must be an mprrt PlanResult .*, got Path"):
        viz.render_path_animation(result.path)
    assert list(tmp_path.iterdir()) == []


def test_a_result_without_a_tree_has_none_to_show_or_grow(car1, tmp_path):
    _, _, result = car1
    bare = _without_tree(result)
    with pytest.raises(mprrt.InvalidInputError, match="show_tree: the result has no tree"):
        viz.animate_path(bare, tmp_path / "a.gif", show_tree=True)
    with pytest.raises(mprrt.InvalidInputError, match="the result has no tree to grow"):
        viz.animate_growth(bare, tmp_path / "g.gif")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("given", ["world", "robot", "goal"])
def test_a_result_carries_its_world_robot_and_goal(car1, tmp_path, given):
    world, problem, result = car1
    value = {"world": world, "robot": problem.robot, "goal": problem.goal}[given]
    with pytest.raises(TypeError, match=f"unexpected keyword argument '{given}'"):
        viz.animate_path(result, tmp_path / "a.gif", **{given: value})
    with pytest.raises(TypeError, match=f"unexpected keyword argument '{given}'"):
        viz.render_path_animation(result, **{given: value})
    assert list(tmp_path.iterdir()) == []


def test_a_result_without_a_path_is_refused(car1, tmp_path):
    _, problem, _ = car1
    failed = mprrt.plan(problem, max_iterations=5, seed=0)
    assert failed.path is None
    with pytest.raises(mprrt.InvalidInputError, match="no path to animate \\(status not_found\\)"):
        viz.animate_path(failed, tmp_path / "a.gif")
    assert list(tmp_path.iterdir()) == []


def test_directory_that_is_a_file(car1, tmp_path):
    _, _, result = car1
    blocker = tmp_path / "blocker"
    blocker.write_text("not a directory")
    for out in (blocker / "a.gif", blocker / "deeper" / "a.gif"):
        with pytest.raises(mprrt.InvalidInputError, match="not a directory"):
            viz.animate_path(result, out, size=SIZE, max_frames=5)
        with pytest.raises(mprrt.InvalidInputError, match="not a directory"):
            viz.animate_growth(result, out, size=SIZE, max_frames=5)
    (tmp_path / "dir.gif").mkdir()
    with pytest.raises(mprrt.InvalidInputError, match="directory"):
        viz.animate_path(result, tmp_path / "dir.gif", size=SIZE, max_frames=5)
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["blocker", "dir.gif"]


def test_failed_encoding_leaves_nothing(car1, tmp_path, monkeypatch):
    _, _, result = car1
    target = tmp_path / "out" / "a.gif"
    viz.animate_path(result, target, size=SIZE, max_frames=5)
    before = target.read_bytes()

    def broken(self, *a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(encoders.GifSink, "finish", broken)
    with pytest.raises(OSError, match="disk full"):
        viz.animate_path(result, target, size=SIZE, max_frames=8)
    with pytest.raises(OSError, match="disk full"):
        viz.animate_growth(result, tmp_path / "out" / "g.gif", size=SIZE, max_frames=8)
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["a.gif"]
    assert target.read_bytes() == before  # the old file is untouched


def test_progress_bars(car1, tmp_path, capsys):
    _, _, result = car1
    viz.animate_path(result, tmp_path / "quiet.gif", size=SIZE, max_frames=6)
    viz.animate_growth(result, tmp_path / "quietg.gif", size=SIZE, max_frames=6)
    quiet = capsys.readouterr()
    assert quiet.out == "" and quiet.err == ""
    viz.animate_path(result, tmp_path / "loud.gif", size=SIZE, max_frames=6, progress=True)
    loud = capsys.readouterr()
    assert loud.out == ""
    assert "rendering" in loud.err and "encoding GIF" in loud.err and "6/6" in loud.err
    viz.animate_growth(result, tmp_path / "loudg.gif", size=SIZE, max_frames=6, progress=True)
    assert "rendering" in capsys.readouterr().err


def test_import_does_not_load_matplotlib():
    code = (
        "import sys, mprrt.viz\n"
        "from mprrt.viz import animate_path, animate_growth, path_frame_poses\n"
        "bad = [m for m in ('matplotlib', 'PIL', 'tqdm') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
