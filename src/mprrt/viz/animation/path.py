"""The robot driving a path, drawn over its world, as frames in memory or a GIF or MP4."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import TYPE_CHECKING

import numpy as np

from ...errors import InvalidInputError
from ..figures import (
    PATH_COLOR,
    TREE_COLOR,
    _arrow_length,
    _draw_goal,
    _draw_start,
    _tree_segments,
    tree_artist,
)
from .canvas import map_axes, pixel_mapper, rgb
from .checks import Subject, check_output, check_size, integer, non_negative, positive, resolve_subject
from .encoders import progress_bar, write_frames
from .label import FrameLabel
from .robot import RobotSprite
from .timing import FramePlan, frame_plan

if TYPE_CHECKING:  # pragma: no cover - typing only
    from ...planning.result import PlanResult, Tree
    from ...primitives import PrimitiveSet

__all__ = ["PathAnimation", "animate_path", "render_path_animation"]


@dataclass(frozen=True, eq=False)
class PathAnimation:
    """Frames of a path animation (see :func:`render_path_animation`).

    Attributes
    ----------
    frames : list of numpy.ndarray
        One (H, W, 3) uint8 RGB image per frame.
    poses : numpy.ndarray, shape (N, 3)
        The robot's pose drawn in each frame (:func:`~mprrt.viz.path_frame_poses`).
    times : numpy.ndarray, shape (N,)
        The motion's time shown in each frame, seconds at ``speed`` and ``turn_speed``.
    fps : float
    speedup : float
        Motion seconds per playback second: about 1, more when ``max_frames`` forced a faster
        playback.
    to_pixel : callable
        ``to_pixel(x, y) -> (col, row)``: world coordinates to image coordinates (column from
        the left, row from the top, pixel ``(c, r)`` centred at ``(c, r)``); takes scalars or
        arrays.
    """

    frames: list[np.ndarray]
    poses: np.ndarray
    times: np.ndarray
    fps: float
    speedup: float
    to_pixel: Callable


class _PathScene:
    """One Agg canvas with the static picture drawn once and the moving artists blitted."""

    def __init__(
        self,
        shown: Subject,
        plan: FramePlan,
        *,
        tree: Tree | None,
        primitives: PrimitiveSet | None,
        size: tuple[float, float],
        dpi: float,
        title: str | None,
        full_path: bool,
    ) -> None:
        world, path, robot = shown.world, shown.path, shown.robot
        self.plan = plan
        dense = path.poses()
        fig, ax = map_axes(world, size, dpi)
        arrow_len = _arrow_length(world, robot)
        if tree is not None and len(tree) > 1:
            segs = _tree_segments(tree, primitives if primitives is not None else path.primitive_set)
            ax.add_collection(tree_artist(segs, TREE_COLOR, 0.5, zorder=1), autolim=False)
        if full_path:
            ax.plot(
                dense[:, 0],
                dense[:, 1],
                color=PATH_COLOR,
                alpha=0.22,
                linewidth=2.0,
                solid_capstyle="round",
                solid_joinstyle="round",
                zorder=3.8,
            )
        if shown.goal is not None:
            _draw_goal(ax, shown.goal, arrow_len)
        _draw_start(ax, path.start, robot, arrow_len)
        if title is None:
            title = f"{world.name} · {path.primitive_set.name} · cost {path.cost:.2f}"
        ax.set_title(title, loc="left", fontsize=9)
        (self.trail,) = ax.plot(
            [],
            [],
            color=PATH_COLOR,
            linewidth=2.4,
            solid_capstyle="round",
            solid_joinstyle="round",
            zorder=4,
            animated=True,
        )
        self.robot = RobotSprite(ax, robot, animated=True)
        # Laid out by matplotlib (a sample of its text places it), drawn by FrameLabel.
        clock = ax.set_title("t = 0.0 s", loc="right", fontsize=9, color="#333333")
        self.clock_suffix = f"  (\u00d7{plan.speedup:.1f} speed)" if plan.speedup > 1.05 else ""
        self.fig, self.ax, self.canvas = fig, ax, fig.canvas
        clock.set_animated(True)  # not in the static picture
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(fig.bbox)
        self.height, self.width = np.asarray(self.canvas.buffer_rgba()).shape[:2]
        self.clock = FrameLabel(clock)
        self.to_pixel = pixel_mapper(ax, self.height)
        self._dynamic = [self.trail, *self.robot.artists]

    def palette(self) -> np.ndarray:
        """The first and last frames: they hold every colour the animation shows."""
        return np.vstack([rgb(self.render(0)), rgb(self.render(len(self.plan.poses) - 1))])

    def render(self, k: int) -> np.ndarray:
        """Draw frame ``k``; return it as a new RGBA array."""
        pose = self.plan.poses[k]
        n = int(self.plan.trail[k])
        trail = np.vstack([self.plan.xy[:n], pose[None, :2]])
        self.trail.set_data(trail[:, 0], trail[:, 1])
        self.robot.place(pose)
        self.canvas.restore_region(self.background)
        for artist in self._dynamic:
            self.ax.draw_artist(artist)
        frame = np.array(self.canvas.buffer_rgba())
        return self.clock.draw(frame, f"t = {self.plan.times[k]:.1f} s{self.clock_suffix}")


def _scene(
    result, show_tree, fps, speed, turn_speed, size, dpi, max_frames, title, full_path
) -> tuple[_PathScene, FramePlan, float]:
    """Check the result and the timing and size options; return the scene, its frame plan and
    the checked fps."""
    shown = resolve_subject(result)
    if show_tree and result.tree is None:
        raise InvalidInputError(
            "show_tree: the result has no tree (one read from a path file has none): give show_tree=False"
        )
    fps = positive(fps, "fps")
    speed = positive(speed, "speed")
    turn_speed = positive(turn_speed, "turn_speed")
    dpi = positive(dpi, "dpi")
    size = check_size(size, dpi)
    max_frames = integer(max_frames, "max_frames", 2)
    plan = frame_plan(shown.path, fps, speed, turn_speed, max_frames)
    tree = result.tree if show_tree else None
    scene = _PathScene(shown, plan, tree=tree, primitives=result.primitives, size=size, dpi=dpi, title=title,
                       full_path=full_path)  # fmt: skip
    return scene, plan, fps


def render_path_animation(
    result: PlanResult,
    *,
    show_tree: bool = False,
    fps: float = 25,
    speed: float = 2.0,
    turn_speed: float = math.radians(180),
    size: tuple[float, float] = (6, 6),
    dpi: float = 100,
    max_frames: int = 600,
    progress: bool = False,
    title: str | None = None,
    full_path: bool = True,
) -> PathAnimation:
    """Render the frames of :func:`animate_path` into memory, without encoding them.

    Parameters are those of :func:`animate_path`. Every frame is kept as an RGB array
    (``size * dpi`` pixels: 600 frames of 600 x 600 take 650 MB), so prefer
    :func:`animate_path` for long animations: it streams frames into the encoder.

    Returns
    -------
    PathAnimation
        The frames, the robot's pose and time in each, and the world-to-pixel mapping.

    Raises
    ------
    InvalidInputError
        As :func:`animate_path`.

    Examples
    --------
    >>> import mprrt
    >>> world = mprrt.load_map("maze_small")
    >>> problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    >>> result = mprrt.plan(problem, seed=0)
    >>> anim = render_path_animation(result, size=(2, 2), dpi=40, max_frames=3)
    >>> len(anim.frames), anim.frames[0].shape
    (3, (80, 80, 3))
    """
    scene, plan, fps = _scene(
        result, show_tree, fps, speed, turn_speed, size, dpi, max_frames, title, full_path
    )
    bar = progress_bar(len(plan.poses), "rendering", progress)
    frames = []
    try:
        for k in range(len(plan.poses)):
            frames.append(rgb(scene.render(k)))
            bar.update(1)
    finally:
        bar.close()
    return PathAnimation(frames, plan.poses, plan.times, fps, plan.speedup, scene.to_pixel)


def animate_path(
    result: PlanResult,
    out: str | os.PathLike,
    *,
    show_tree: bool = False,
    fps: float = 25,
    speed: float = 2.0,
    turn_speed: float = math.radians(180),
    size: tuple[float, float] = (6, 6),
    dpi: float = 100,
    max_frames: int = 600,
    progress: bool = False,
    title: str | None = None,
    full_path: bool = True,
    hold: float = 1.0,
) -> FilePath:
    """Animate the robot driving a planned path and write it as a GIF or an MP4.

    The robot's real body (:meth:`mprrt.Robot.outline`, orange) drives the path at a steady
    pace, ``speed`` along translations and ``turn_speed`` through in-place turns (the timing:
    :func:`~mprrt.viz.path_frame_poses`), over the walls, the path (faint; driven so far in
    blue), the start (green), the goal region (red) and, with ``show_tree``, the tree.

    Parameters
    ----------
    result : PlanResult
        A result that holds a path, fresh (:func:`mprrt.plan`) or read from a path file
        (:func:`mprrt.load_plan`): the world, robot and goal are its own.
    out : str or os.PathLike
        ``.gif`` (Pillow) or ``.mp4`` (ffmpeg, which must be on the ``PATH``). Written
        atomically; parent directories are created.
    show_tree : bool
        Draw the result's search tree faintly behind (a fresh plan's only).
    fps, speed, turn_speed : float
        Frames per second; translation speed, map units per second; in-place rotation speed,
        radians per second; each > 0.
    size, dpi : (float, float), float
        Frame size in inches, and dots per inch: frames are ``size * dpi`` pixels.
    max_frames : int
        Largest number of frames rendered, >= 2 (the final hold adds display time, not frames,
        to a GIF; an MP4 repeats the last frame).
    progress : bool
        Show tqdm progress bars on stderr while rendering and encoding.
    title : str, optional
        Defaults to ``"map · set · cost C"``.
    full_path : bool
        Draw the whole path faintly under the growing one.
    hold : float
        Seconds the last frame stays on before the animation loops, >= 0.

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    InvalidInputError
        For an unsupported suffix, ``.mp4`` without ffmpeg, an output whose directory is a file,
        something other than a result, a result without a path (or without a tree, with
        ``show_tree``), or a parameter out of range; all before anything is rendered or written.

    Examples
    --------
    >>> import mprrt, tempfile, pathlib
    >>> world = mprrt.load_map("maze_small")
    >>> problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    >>> result = mprrt.plan(problem, seed=0)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = animate_path(result, pathlib.Path(tmp) / "robot.gif", size=(2, 2), dpi=40, max_frames=4)
    ...     out.name, out.stat().st_size > 0
    ('robot.gif', True)
    """
    target, ffmpeg = check_output(out)
    hold = non_negative(hold, "hold")
    scene, plan, fps = _scene(
        result, show_tree, fps, speed, turn_speed, size, dpi, max_frames, title, full_path
    )
    n = len(plan.poses)
    write_frames(target, ffmpeg, ((scene.render(k), 1) for k in range(n)), n, fps=fps, width=scene.width,
                 height=scene.height, palette=scene.palette, hold=hold, progress=progress)  # fmt: skip
    return target
