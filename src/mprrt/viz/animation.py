"""Animations: the robot driving a path, and the search tree growing, as GIF or MP4.

Matplotlib, Pillow and tqdm are imported inside the functions only, so importing this module
never loads them. Frames are rendered by blitting on one Agg canvas: the static picture
(walls, goal, tree) is drawn once, then each frame restores it and draws only the few moving
artists (:func:`animate_path`), or draws only the new tree edges over what is already there
(:func:`animate_growth`). ``canvas.draw()`` runs once per animation, never per frame.

Files are written through :func:`mprrt._atomic.atomic_path`: a failure leaves nothing behind.
``.gif`` is encoded with Pillow, every frame mapped onto one shared 256-colour palette (so
encoding costs about a millisecond a frame and only the changed part of a frame is stored);
``.mp4`` is encoded by piping raw RGB frames into ``ffmpeg``, which must be on the ``PATH``.

Examples
--------
>>> import mprrt
>>> world = mprrt.load_map("maze_small")
>>> problem = mprrt.Problem(world, mprrt.builtin_set("TURTLE3"), world.start, world.goal)
>>> path = mprrt.plan(problem, seed=0).path
>>> poses = path_frame_poses(path, fps=25, speed=2.0)
>>> bool(np.allclose(poses[0], path.start)), bool(np.allclose(poses[-1], path.end))
(True, True)
"""

from __future__ import annotations

import itertools
import math
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import TYPE_CHECKING

import numpy as np

from .._atomic import atomic_path
from ..errors import InvalidInputError, MprrtError
from ..se2 import compose, wrap_angle
from .figures import (
    GOAL_COLOR,
    OBSTACLE_COLOR,
    PATH_COLOR,
    START_COLOR,
    TREE_COLOR,
    _draw_goal,
    _draw_start,
    _new_figure,
    draw_world,
)

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.axes import Axes

    from ..planning.problem import Goal
    from ..planning.result import Path, PlanResult, Tree
    from ..primitives import PrimitiveSet
    from ..world import World

__all__ = [
    "GROWTH_TREE_COLOR",
    "ROBOT_COLOR",
    "ROBOT_EDGE_COLOR",
    "ROBOT_HEADING_COLOR",
    "GrowthAnimation",
    "PathAnimation",
    "animate_growth",
    "animate_path",
    "path_frame_poses",
    "render_growth_animation",
    "render_path_animation",
]

#: Fill of the robot's disc (drawn semi-transparent): a saturated orange used nowhere else.
ROBOT_COLOR = "#ff8f00"
#: Outline of the robot's disc (opaque).
ROBOT_EDGE_COLOR = "#e65100"
#: The robot's heading arrow.
ROBOT_HEADING_COLOR = "#6d2800"
#: Tree edges in growth animations (darker than :data:`TREE_COLOR`: the tree is the subject).
GROWTH_TREE_COLOR = "#7f8fa6"

_ROBOT_ALPHA = 0.45
#: Colours every GIF palette holds exactly.
_KEY_COLOURS = (
    "#ffffff",
    "#000000",
    OBSTACLE_COLOR,
    PATH_COLOR,
    START_COLOR,
    GOAL_COLOR,
    TREE_COLOR,
    GROWTH_TREE_COLOR,
    ROBOT_EDGE_COLOR,
    ROBOT_HEADING_COLOR,
    "#333333",
)
_SUFFIXES = (".gif", ".mp4")
_AXES_RECT = (0.08, 0.06, 0.88, 0.86)
#: Largest image side accepted, pixels.
_MAX_SIDE = 8192


# --- validation -------------------------------------------------------------------------------


def _positive(value: object, name: str) -> float:
    """``value`` as a finite float > 0, or InvalidInputError naming ``name``."""
    if isinstance(value, bool):
        raise InvalidInputError(f"{name} must be a number, got {value!r}")
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(number) or number <= 0.0:
        raise InvalidInputError(f"{name} must be a finite number greater than 0, got {value!r}")
    return number


def _non_negative(value: object, name: str) -> float:
    if isinstance(value, bool):
        raise InvalidInputError(f"{name} must be a number, got {value!r}")
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(number) or number < 0.0:
        raise InvalidInputError(f"{name} must be a finite number >= 0, got {value!r}")
    return number


def _integer(value: object, name: str, minimum: int) -> int:
    """``value`` as an int >= ``minimum`` (floats only when integral), naming ``name``."""
    if isinstance(value, bool):
        raise InvalidInputError(f"{name} must be an integer, got {value!r}")
    if isinstance(value, (int, np.integer)):
        number = int(value)
    elif isinstance(value, (float, np.floating)) and math.isfinite(value) and float(value).is_integer():
        number = int(value)
    else:
        raise InvalidInputError(f"{name} must be an integer, got {value!r}")
    if number < minimum:
        raise InvalidInputError(f"{name} must be at least {minimum}, got {value!r}")
    return number


def _check_size(size: object, dpi: float) -> tuple[float, float]:
    try:
        w, h = size  # type: ignore[misc]
    except (TypeError, ValueError):
        raise InvalidInputError(f"size must be (width, height) in inches, got {size!r}") from None
    w, h = _positive(w, "size"), _positive(h, "size")
    for side in (w * dpi, h * dpi):
        if not 16 <= side <= _MAX_SIDE:
            raise InvalidInputError(
                f"size * dpi must give 16 to {_MAX_SIDE} pixels a side, got size={size!r}, dpi={dpi!r}"
            )
    return w, h


def _check_path(path: object) -> Path:
    from ..planning.result import Path

    if not isinstance(path, Path):
        raise InvalidInputError(f"path must be an mprrt Path, got {type(path).__name__}")
    return path


def _check_output(out: str | os.PathLike) -> tuple[FilePath, str | None]:
    """Check the output path before anything is rendered; return it and ffmpeg's location."""
    target = FilePath(out)
    suffix = target.suffix.lower()
    if suffix not in _SUFFIXES:
        shown = repr(target.suffix) if target.suffix else "no suffix"
        raise InvalidInputError(
            f"cannot write an animation to {str(target)!r}: {shown} is not a supported format "
            "(use .gif or .mp4)"
        )
    ffmpeg = None
    if suffix == ".mp4":
        ffmpeg = shutil.which("ffmpeg")
        if ffmpeg is None:
            raise InvalidInputError(
                f"cannot write {str(target)!r}: MP4 needs ffmpeg, and ffmpeg is not on the PATH: "
                "write a .gif instead (or install ffmpeg)"
            )
    if target.is_dir():
        raise InvalidInputError(f"cannot write {str(target)!r}: it is a directory")
    parent = target.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if parent.exists() and not parent.is_dir():
        raise InvalidInputError(f"cannot write {str(target)!r}: {str(parent)!r} is not a directory")
    return target, ffmpeg


# --- timing -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Timeline:
    """The path's dense poses with the time the robot reaches each one."""

    xy: np.ndarray  # (M, 2)
    yaw: np.ndarray  # (M,) unwrapped
    times: np.ndarray  # (M,) strictly increasing, from 0

    @property
    def duration(self) -> float:
        return float(self.times[-1])


def _timeline(path: Path, speed: float, turn_speed: float) -> _Timeline:
    dense = np.asarray(path.poses(), dtype=np.float64)
    steps = np.diff(dense, axis=0)
    dyaw = wrap_angle(steps[:, 2])
    dxy = np.hypot(steps[:, 0], steps[:, 1])
    # Translation at `speed`, rotation at `turn_speed`; an arc takes the slower of the two.
    dt = np.maximum(dxy / speed, np.abs(dyaw) / turn_speed)
    yaw = dense[0, 2] + np.concatenate([[0.0], np.cumsum(dyaw)])
    times = np.concatenate([[0.0], np.cumsum(dt)])
    keep = np.concatenate([[True], dt > 0.0])  # drop repeated poses: times strictly increase
    return _Timeline(dense[keep, :2], yaw[keep], times[keep])


@dataclass(frozen=True)
class _FramePlan:
    poses: np.ndarray  # (N, 3), yaw wrapped
    times: np.ndarray  # (N,) path time shown in each frame, s
    xy: np.ndarray  # (M, 2) the path's dense positions (repeats dropped)
    trail: np.ndarray  # (N,) number of those reached by each frame
    speedup: float  # path seconds per playback second (about 1 unless max_frames forced more)


def _frame_plan(path: Path, fps: float, speed: float, turn_speed: float, max_frames: int) -> _FramePlan:
    tl = _timeline(path, speed, turn_speed)
    duration = tl.duration
    if duration <= 0.0:
        n = 1
    else:
        n = min(max_frames, max(2, math.ceil(duration * fps - 1e-9) + 1))
    t = np.linspace(0.0, duration, n)
    poses = np.column_stack(
        [
            np.interp(t, tl.times, tl.xy[:, 0]),
            np.interp(t, tl.times, tl.xy[:, 1]),
            np.interp(t, tl.times, tl.yaw),
        ]
    )
    poses[:, 2] = wrap_angle(poses[:, 2])
    poses[0] = path.start
    poses[-1] = path.end
    trail = np.searchsorted(tl.times, t, side="right")
    trail[-1] = len(tl.times)
    speedup = duration * fps / (n - 1) if n > 1 else 1.0
    return _FramePlan(poses, t, tl.xy, trail, float(speedup))


def path_frame_poses(
    path: Path,
    fps: float = 25,
    speed: float = 2.0,
    turn_speed: float = math.radians(180),
    max_frames: int = 600,
) -> np.ndarray:
    """The robot's pose in each frame of :func:`animate_path`, shape (N, 3).

    The robot drives ``path.poses()`` at a steady pace: between consecutive poses it takes
    ``distance / speed`` seconds, or ``|heading change| / turn_speed`` if that is longer (an
    in-place turn takes ``|turn| / turn_speed``; an arc whose heading changes faster than
    ``turn_speed`` allows is slowed down). Frames sample that motion at ``fps``, evenly from the
    start (frame 0 is ``path.start``) to the end (the last frame is exactly ``path.end``), so
    the playback runs at real time to within one frame. If that takes more than
    ``max_frames`` frames, the playback is sped up uniformly: ``max_frames`` frames, evenly
    spaced in time over the whole motion. Positions and the (unwrapped) heading are
    interpolated linearly between the dense poses; headings are returned wrapped to
    ``[-pi, pi)``.

    Parameters
    ----------
    path : Path
    fps : float
        Frames per second, > 0.
    speed : float
        Translation speed, map units per second, > 0.
    turn_speed : float
        Rotation speed, radians per second, > 0 (180 degrees a second by default).
    max_frames : int
        Largest number of frames, >= 2.

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        One pose per frame; a path that does not move gives one frame.
    """
    path = _check_path(path)
    fps = _positive(fps, "fps")
    speed = _positive(speed, "speed")
    turn_speed = _positive(turn_speed, "turn_speed")
    max_frames = _integer(max_frames, "max_frames", 2)
    return _frame_plan(path, fps, speed, turn_speed, max_frames).poses


# --- drawing helpers --------------------------------------------------------------------------


def _pixel_mapper(ax: Axes, height: int) -> Callable:
    """``to_pixel(x, y) -> (col, row)``: world to image coordinates, pixel (c, r) centred at (c, r)."""
    trans = ax.transData.frozen()

    def to_pixel(x, y):
        x_arr, y_arr = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
        disp = trans.transform(np.column_stack([x_arr.ravel(), y_arr.ravel()]))
        col = (disp[:, 0] - 0.5).reshape(x_arr.shape)
        row = (height - disp[:, 1] - 0.5).reshape(x_arr.shape)
        if col.ndim == 0:
            return float(col), float(row)
        return col, row

    return to_pixel


def _arrow_outline(robot_radius: float) -> np.ndarray:
    """The heading arrow in the robot's frame: from the centre to just past the rim."""
    r = robot_radius
    length, shaft, head_len, head_half = 1.5 * r, 0.1 * r, 0.55 * r, 0.36 * r
    return np.array(
        [
            [0.0, -shaft],
            [length - head_len, -shaft],
            [length - head_len, -head_half],
            [length, 0.0],
            [length - head_len, head_half],
            [length - head_len, shaft],
            [0.0, shaft],
        ]
    )


class _Robot:
    """The robot as its real footprint (a disc of ``robot_radius``) with a heading arrow."""

    def __init__(self, ax: Axes, robot_radius: float, *, animated: bool) -> None:
        from matplotlib.patches import Circle, Polygon

        self.outline = _arrow_outline(robot_radius)
        self.disc = Circle(
            (0.0, 0.0),
            robot_radius,
            facecolor=(*_rgb01(ROBOT_COLOR), _ROBOT_ALPHA),
            edgecolor=ROBOT_EDGE_COLOR,
            linewidth=1.6,
            zorder=10,
            animated=animated,
        )
        self.arrow = Polygon(
            self.outline,
            closed=True,
            facecolor=ROBOT_HEADING_COLOR,
            edgecolor=ROBOT_HEADING_COLOR,
            linewidth=0.6,
            joinstyle="miter",
            zorder=11,
            animated=animated,
        )
        ax.add_patch(self.disc)
        ax.add_patch(self.arrow)

    def place(self, pose: np.ndarray) -> None:
        self.disc.set_center((float(pose[0]), float(pose[1])))
        self.arrow.set_xy(compose(pose, np.column_stack([self.outline, np.zeros(len(self.outline))]))[:, :2])

    @property
    def artists(self) -> list:
        return [self.disc, self.arrow]


def _rgb01(color: str) -> tuple[float, float, float]:
    c = color.lstrip("#")
    return tuple(int(c[i : i + 2], 16) / 255.0 for i in (0, 2, 4))  # type: ignore[return-value]


def _style_axes(ax: Axes) -> None:
    ax.tick_params(labelsize=7, length=2.5, pad=2)


def _arrow_length(world: World, robot_radius: float) -> float:
    return max(0.045 * max(world.extent), 2.2 * robot_radius)


def _tree_segments(tree: Tree, pset: PrimitiveSet | None) -> list[np.ndarray]:
    """Each non-root node's edge from its parent as an (S, 2) polyline, in insertion order."""
    if len(tree) <= 1:
        return []
    if pset is not None:
        return [edge[:, :2] for edge in tree.edge_samples(pset)]
    child = tree.poses[1:, :2]
    parent = tree.poses[tree.parents[1:], :2]
    return list(np.stack([parent, child], axis=1))


def _rgb(rgba: np.ndarray) -> np.ndarray:
    """An RGB copy of an (H, W, 4) canvas buffer."""
    return rgba[..., :3].copy()


# --- progress ---------------------------------------------------------------------------------


class _NoProgress:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def _progress(total: int, desc: str, enabled: bool):
    if not enabled:
        return _NoProgress()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="frame", file=sys.stderr, dynamic_ncols=True)


# --- encoders ---------------------------------------------------------------------------------


def _pil_enum(module, group: str, name: str):
    """``Image.Quantize.MAXCOVERAGE`` and the like, or the plain constants of Pillow < 9.1."""
    holder = getattr(module, group, None)
    return getattr(holder, name) if holder is not None else getattr(module, name)


class _GifSink:
    """Collect frames as palette images sharing one adaptive palette; save them as a GIF.

    The palette (255 colours) is computed once from ``palette_source``, an RGB image holding
    every colour the animation shows (its first and last frames, say); index 255 is kept free
    for transparency, so each frame stores only the pixels that changed, and every frame uses
    the one global colour table. Consecutive identical frames are merged into one longer frame.
    GIF delays are whole centiseconds: they are rounded so that their running total stays
    within 5 ms of the exact one, and never below 20 ms (browsers slow shorter delays down).
    """

    _TRANSPARENT = 255

    def __init__(self, palette_source: np.ndarray, fps: float) -> None:
        from PIL import Image

        self._image = Image
        # The drawing colours themselves, exactly, then an adaptive palette of the rest
        # (maximum coverage keeps rare colours, such as thin outlines, that median cut loses).
        colours: list[tuple[int, int, int]] = []
        for c in _KEY_COLOURS:
            rgb = tuple(round(255 * v) for v in _rgb01(c))
            if rgb not in colours:
                colours.append(rgb)  # type: ignore[arg-type]
        quantized = Image.fromarray(np.ascontiguousarray(palette_source)).quantize(
            colors=self._TRANSPARENT - len(colours),
            method=_pil_enum(Image, "Quantize", "MAXCOVERAGE"),
            dither=_pil_enum(Image, "Dither", "NONE"),
        )
        used = np.unique(np.asarray(quantized)).tolist()
        flat = quantized.getpalette() or [0, 0, 0]
        for i in used:
            c = tuple(flat[3 * i : 3 * i + 3])
            if len(c) == 3 and c not in colours:
                colours.append(c)  # type: ignore[arg-type]
        colours = colours[: self._TRANSPARENT]
        self._palette = Image.new("P", (1, 1))
        self._palette.putpalette([v for c in colours for v in c])
        spare = (255, 0, 255)
        while spare in colours:
            spare = (spare[0], spare[1] + 1, spare[2])
        padding = [(spare[0], spare[1], spare[2])] * (256 - len(colours))
        self._global = bytes(v for c in colours + padding for v in c)
        self._no_dither = _pil_enum(Image, "Dither", "NONE")
        self._frame_ms = 1000.0 / fps
        self.frames: list = []
        self.durations: list[float] = []
        self._last: bytes | None = None

    def add(self, rgba: np.ndarray, repeat: int = 1) -> None:
        """Add a frame (an (H, W, 4) or (H, W, 3) uint8 array) shown for ``repeat`` frame times."""
        Image = self._image
        if repeat <= 0:
            return
        h, w = rgba.shape[:2]
        if rgba.shape[2] == 4:
            img = Image.frombuffer("RGBA", (w, h), np.ascontiguousarray(rgba), "raw", "RGBA", 0, 1)
            img = img.convert("RGB")
        else:
            img = Image.fromarray(np.ascontiguousarray(rgba))
        q = img.quantize(palette=self._palette, dither=self._no_dither)
        data = q.tobytes()
        if data == self._last:
            self.durations[-1] += repeat * self._frame_ms
            return
        self._last = data
        self.frames.append(q)
        self.durations.append(repeat * self._frame_ms)

    def extend_last(self, seconds: float) -> None:
        """Show the last frame ``seconds`` longer."""
        if self.durations:
            self.durations[-1] += 1000.0 * seconds

    def delays_ms(self) -> list[int]:
        """Per-frame delays in whole centiseconds (as ms) whose running total tracks the exact one."""
        exact = np.cumsum(self.durations)
        ticks = np.round(exact / 10.0).astype(np.int64)
        delays = np.diff(np.concatenate([[0], ticks]))
        return [10 * max(2, int(d)) for d in delays]

    def save(self, target: FilePath, progress: bool) -> None:
        bar = _progress(len(self.frames), "encoding GIF", progress)
        first, rest = self.frames[0], self.frames[1:]
        bar.update(1)

        def counted() -> Iterator:
            for frame in rest:
                bar.update(1)
                yield frame

        try:
            first.save(
                target,
                format="GIF",
                save_all=True,
                append_images=counted(),
                duration=self.delays_ms(),
                loop=0,
                palette=self._global,
                optimize=True,
                transparency=self._TRANSPARENT,
                disposal=1,
            )
        finally:
            bar.close()


class _Mp4Sink:
    """Pipe raw RGB frames into ffmpeg, which writes an H.264 (or its default) MP4."""

    def __init__(self, ffmpeg: str, target: FilePath, width: int, height: int, fps: float) -> None:
        self._stderr = tempfile.TemporaryFile()
        cmd = [
            ffmpeg,
            "-hide_banner",
            "-loglevel",
            "error",
            "-nostdin",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
            "-s",
            f"{width}x{height}",
            "-r",
            f"{fps:.6g}",
            "-i",
            "-",
            "-an",
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2:color=white",
            "-pix_fmt",
            "yuv420p",
            "-movflags",
            "+faststart",
            "-f",
            "mp4",
            str(target),
        ]
        self._proc = subprocess.Popen(
            cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=self._stderr
        )
        self._last: bytes | None = None

    def _stop(self) -> None:
        if self._proc.poll() is None:
            self._proc.kill()
            self._proc.wait()
        try:
            self._proc.stdin.close()  # type: ignore[union-attr]
        except (BrokenPipeError, OSError):
            pass

    def _fail(self) -> MprrtError:
        self._stop()
        self._stderr.seek(0)
        msg = self._stderr.read().decode("utf-8", "replace").strip().splitlines()
        detail = msg[-1] if msg else f"exit status {self._proc.returncode}"
        return MprrtError(f"ffmpeg failed to encode the MP4: {detail}")

    def add(self, rgba: np.ndarray, repeat: int = 1) -> None:
        data = np.ascontiguousarray(rgba[..., :3]).tobytes()
        self._last = data
        try:
            for _ in range(repeat):
                self._proc.stdin.write(data)  # type: ignore[union-attr]
        except (BrokenPipeError, OSError):
            raise self._fail() from None

    def extend_last(self, seconds: float, fps: float) -> None:
        if self._last is not None:
            n = round(seconds * fps)
            try:
                for _ in range(n):
                    self._proc.stdin.write(self._last)  # type: ignore[union-attr]
            except (BrokenPipeError, OSError):
                raise self._fail() from None

    def finish(self) -> None:
        try:
            self._proc.stdin.close()  # type: ignore[union-attr]
        except (BrokenPipeError, OSError):
            pass
        if self._proc.wait() != 0:
            raise self._fail()

    def abort(self) -> None:
        """Stop ffmpeg if it still runs (the partial file is removed by ``atomic_path``)."""
        self._stop()
        self._stderr.close()


# --- path animation ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class PathAnimation:
    """Frames of a path animation (see :func:`render_path_animation`).

    Attributes
    ----------
    frames : list of numpy.ndarray
        One (H, W, 3) uint8 RGB image per frame.
    poses : numpy.ndarray, shape (N, 3)
        The robot's pose drawn in each frame (:func:`path_frame_poses`).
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
        world: World,
        path: Path,
        plan: _FramePlan,
        *,
        goal: Goal | None,
        robot_radius: float,
        tree: Tree | None,
        primitives: PrimitiveSet | None,
        size: tuple[float, float],
        dpi: float,
        title: str | None,
        full_path: bool,
    ) -> None:
        from matplotlib.collections import LineCollection

        self.plan = plan
        dense = path.poses()
        fig = _new_figure(size, dpi)
        ax = fig.add_axes(_AXES_RECT)
        draw_world(ax, world)
        _style_axes(ax)
        arrow_len = _arrow_length(world, robot_radius)
        if tree is not None and len(tree) > 1:
            segs = _tree_segments(tree, primitives if primitives is not None else path.primitive_set)
            ax.add_collection(LineCollection(segs, colors=TREE_COLOR, linewidths=0.5, zorder=1))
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
        if goal is not None:
            _draw_goal(ax, goal, arrow_len)
        _draw_start(ax, path.start, robot_radius, arrow_len)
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
        self.robot = _Robot(ax, robot_radius, animated=True)
        self.clock = ax.set_title("", loc="right", fontsize=9, color="#333333")
        self.clock.set_animated(True)
        self.clock_suffix = f"  (\u00d7{plan.speedup:.1f} speed)" if plan.speedup > 1.05 else ""
        self.fig, self.ax, self.canvas = fig, ax, fig.canvas
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(fig.bbox)
        self.height, self.width = np.asarray(self.canvas.buffer_rgba()).shape[:2]
        self.to_pixel = _pixel_mapper(ax, self.height)
        self._dynamic = [self.trail, *self.robot.artists, self.clock]

    def render(self, k: int) -> np.ndarray:
        """Draw frame ``k``; return the canvas's RGBA buffer (valid until the next call)."""
        pose = self.plan.poses[k]
        n = int(self.plan.trail[k])
        trail = np.vstack([self.plan.xy[:n], pose[None, :2]])
        self.trail.set_data(trail[:, 0], trail[:, 1])
        self.robot.place(pose)
        self.clock.set_text(f"t = {self.plan.times[k]:.1f} s{self.clock_suffix}")
        self.canvas.restore_region(self.background)
        for artist in self._dynamic:
            self.ax.draw_artist(artist)
        return np.asarray(self.canvas.buffer_rgba())


def _path_setup(path, robot_radius, fps, speed, turn_speed, size, dpi, max_frames):
    path = _check_path(path)
    robot_radius = _positive(robot_radius, "robot_radius")
    fps = _positive(fps, "fps")
    speed = _positive(speed, "speed")
    turn_speed = _positive(turn_speed, "turn_speed")
    dpi = _positive(dpi, "dpi")
    size = _check_size(size, dpi)
    max_frames = _integer(max_frames, "max_frames", 2)
    plan = _frame_plan(path, fps, speed, turn_speed, max_frames)
    return path, robot_radius, fps, size, dpi, plan


def render_path_animation(
    world: World,
    path: Path,
    *,
    goal: Goal | None = None,
    robot_radius: float = 0.5,
    tree: Tree | None = None,
    primitives: PrimitiveSet | None = None,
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
    """
    path, robot_radius, fps, size, dpi, plan = _path_setup(
        path, robot_radius, fps, speed, turn_speed, size, dpi, max_frames
    )
    scene = _PathScene(
        world,
        path,
        plan,
        goal=goal,
        robot_radius=robot_radius,
        tree=tree,
        primitives=primitives,
        size=size,
        dpi=dpi,
        title=title,
        full_path=full_path,
    )
    bar = _progress(len(plan.poses), "rendering", progress)
    frames = []
    try:
        for k in range(len(plan.poses)):
            frames.append(scene.render(k)[..., :3].copy())
            bar.update(1)
    finally:
        bar.close()
    return PathAnimation(frames, plan.poses, plan.times, fps, plan.speedup, scene.to_pixel)


def animate_path(
    world: World,
    path: Path,
    out: str | os.PathLike,
    *,
    goal: Goal | None = None,
    robot_radius: float = 0.5,
    tree: Tree | None = None,
    primitives: PrimitiveSet | None = None,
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
    """Animate the robot driving ``path`` and write it as a GIF or an MP4.

    The robot is drawn as its real footprint, a disc of ``robot_radius`` (orange, filled
    semi-transparent, with an outline), with an arrow along its heading. It drives the path at
    a steady pace, ``speed`` along translations and ``turn_speed`` through in-place turns, so
    a turtle's turns show as turns that take time (see :func:`path_frame_poses` for the
    timing, and how ``max_frames`` speeds the playback up uniformly when the motion would need
    more frames; the clock then shows the factor). Behind it: the walls, the full path faint,
    the path driven so far in blue, the start (green) and the goal region (red, with its
    heading window), and the tree, faint, when given.

    Parameters
    ----------
    world : World
    path : Path
    out : str or os.PathLike
        ``.gif`` (Pillow) or ``.mp4`` (ffmpeg, which must be on the ``PATH``). Written
        atomically; parent directories are created.
    goal : Goal, optional
        The goal region to draw (``result.goal``); none by default.
    robot_radius : float
        Radius of the robot's disc, > 0.
    tree : Tree, optional
        A search tree to draw faintly behind (``result.tree``).
    primitives : PrimitiveSet, optional
        The set ``tree``'s primitive indices refer to; defaults to ``path.primitive_set``.
    fps : float
        Frames per second, > 0.
    speed : float
        Translation speed, map units per second, > 0.
    turn_speed : float
        In-place rotation speed, radians per second, > 0.
    size : (float, float)
        Frame size in inches; frames are ``size * dpi`` pixels.
    dpi : float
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
        or a parameter out of range; all before anything is rendered or written.
    """
    target, ffmpeg = _check_output(out)
    hold = _non_negative(hold, "hold")
    path, robot_radius, fps, size, dpi, plan = _path_setup(
        path, robot_radius, fps, speed, turn_speed, size, dpi, max_frames
    )
    scene = _PathScene(
        world,
        path,
        plan,
        goal=goal,
        robot_radius=robot_radius,
        tree=tree,
        primitives=primitives,
        size=size,
        dpi=dpi,
        title=title,
        full_path=full_path,
    )
    n = len(plan.poses)
    with atomic_path(target) as tmp:
        if ffmpeg is None:
            palette_source = np.vstack([_rgb(scene.render(0)), _rgb(scene.render(n - 1))])
            sink = _GifSink(palette_source, fps)
            bar = _progress(n, "rendering", progress)
            try:
                for k in range(n):
                    sink.add(scene.render(k))
                    bar.update(1)
            finally:
                bar.close()
            sink.extend_last(hold)
            sink.save(tmp, progress)
        else:
            mp4 = _Mp4Sink(ffmpeg, tmp, scene.width, scene.height, fps)
            bar = _progress(n, "rendering + encoding MP4", progress)
            try:
                for k in range(n):
                    mp4.add(scene.render(k))
                    bar.update(1)
                mp4.extend_last(hold, fps)
                mp4.finish()
            finally:
                bar.close()
                mp4.abort()
    return target


# --- tree growth ------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class GrowthAnimation:
    """Frames of a tree-growth animation (see :func:`render_growth_animation`).

    Attributes
    ----------
    frames : list of numpy.ndarray
        One (H, W, 3) uint8 RGB image per frame.
    nodes : numpy.ndarray of int, shape (N,)
        Number of tree nodes drawn in each frame (the root counts: frame 0 shows 1).
    path_shown : numpy.ndarray of bool, shape (N,)
        Whether the frame shows the path (the hold at the end, when a path was found).
    fps : float
    to_pixel : callable
        World to image coordinates, as :attr:`PathAnimation.to_pixel`.
    """

    frames: list[np.ndarray]
    nodes: np.ndarray
    path_shown: np.ndarray
    fps: float
    to_pixel: Callable


class _GrowthScene:
    """The tree drawn onto the canvas batch by batch, without restoring what is already there."""

    def __init__(
        self,
        world: World,
        result: PlanResult,
        *,
        robot_radius: float,
        size: tuple[float, float],
        dpi: float,
        title: str | None,
    ) -> None:
        from matplotlib.collections import LineCollection
        from matplotlib.patches import Circle
        from matplotlib.transforms import Bbox

        tree = result.tree
        self.segments = _tree_segments(tree, result.primitives)
        self.n_nodes = len(tree)
        fig = _new_figure(size, dpi)
        ax = fig.add_axes(_AXES_RECT)
        draw_world(ax, world)
        _style_axes(ax)
        arrow_len = _arrow_length(world, robot_radius)
        marks = _draw_goal(ax, result.goal, arrow_len)
        start = tree.poses[0] if len(tree) else (result.path.start if result.path is not None else None)
        if title is None:
            parts = [world.name]
            if result.primitives is not None:
                parts.append(result.primitives.name)
            parts.append(str(result.stats.planner))
            title = " · ".join(parts)
        ax.set_title(title, loc="left", fontsize=9)
        self.edges = LineCollection(
            [], colors=GROWTH_TREE_COLOR, linewidths=0.7, zorder=1, animated=True, capstyle="round"
        )
        ax.add_collection(self.edges)
        self.counter = ax.set_title("", loc="right", fontsize=9, color="#333333")
        self.counter.set_animated(True)
        # Drawn over the finished tree: the start and goal marks, the path, the robot's disc at its end.
        self.overlay = []
        self.path = result.path
        if result.path is not None:
            poses = result.path.poses()
            (line,) = ax.plot(
                poses[:, 0],
                poses[:, 1],
                color=PATH_COLOR,
                linewidth=2.4,
                solid_capstyle="round",
                solid_joinstyle="round",
                zorder=4,
                animated=True,
            )
            ex, ey = (float(v) for v in result.path.end[:2])
            end_disc = Circle(
                (ex, ey),
                robot_radius,
                fill=False,
                edgecolor=PATH_COLOR,
                linewidth=1.0,
                linestyle="--",
                zorder=5,
                animated=True,
            )
            ax.add_patch(end_disc)
            self.overlay += [line, end_disc]
        if start is not None:
            marks += _draw_start(ax, np.asarray(start, dtype=np.float64), robot_radius, arrow_len)
        # drawn in the background, and again over the finished tree, under the path
        self.overlay = marks + self.overlay
        self.fig, self.ax, self.canvas = fig, ax, fig.canvas
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(fig.bbox)
        # The counter sits above the axes, where tree edges (clipped to the axes) never draw.
        fb, ab = fig.bbox, ax.bbox
        self.counter_region = self.canvas.copy_from_bbox(
            Bbox([[ab.x0 + 0.45 * ab.width, ab.y1 + 1], [fb.x1, fb.y1]])
        )
        self.height, self.width = np.asarray(self.canvas.buffer_rgba()).shape[:2]
        self.to_pixel = _pixel_mapper(ax, self.height)

    def reset(self) -> None:
        self.canvas.restore_region(self.background)

    def _count(self, nodes: int, done: bool) -> None:
        self.canvas.restore_region(self.counter_region)
        label = f"{nodes} / {self.n_nodes} nodes"
        if done and self.path is not None:
            label += f" · path cost {self.path.cost:.2f}"
        self.counter.set_text(label)
        self.ax.draw_artist(self.counter)

    def add_edges(self, lo: int, hi: int, nodes: int) -> np.ndarray:
        """Draw edges ``lo:hi`` (0-based over non-root nodes) over the canvas; return its buffer."""
        if hi > lo:
            self.edges.set_segments(self.segments[lo:hi])
            self.ax.draw_artist(self.edges)
        self._count(nodes, False)
        return np.asarray(self.canvas.buffer_rgba())

    def finish(self, drawn: int) -> np.ndarray:
        """Draw the edges after ``drawn``, then the start and goal marks and the path over them."""
        if drawn < len(self.segments):
            self.edges.set_segments(self.segments[drawn:])
            self.ax.draw_artist(self.edges)
        for artist in self.overlay:
            self.ax.draw_artist(artist)
        self._count(self.n_nodes, True)
        return np.asarray(self.canvas.buffer_rgba())


def _growth_setup(result, robot_radius, fps, size, dpi, max_frames, hold_frames):
    from ..planning.result import PlanResult

    if not isinstance(result, PlanResult):
        raise InvalidInputError(f"result must be an mprrt PlanResult, got {type(result).__name__}")
    robot_radius = _positive(robot_radius, "robot_radius")
    fps = _positive(fps, "fps")
    dpi = _positive(dpi, "dpi")
    size = _check_size(size, dpi)
    max_frames = _integer(max_frames, "max_frames", 2)
    if hold_frames is None:
        hold = min(round(1.5 * fps), max_frames - 2)
    else:
        hold = _integer(hold_frames, "hold_frames", 0)
        if hold > max_frames - 2:
            raise InvalidInputError(
                f"hold_frames must leave at least 2 frames of max_frames={max_frames}, got {hold_frames!r}"
            )
    hold = max(hold, 1)
    edges = max(len(result.tree) - 1, 0)
    growth = min(edges, max_frames - 1 - hold)
    bounds = np.linspace(0, edges, growth + 1).round().astype(int) if growth > 0 else np.zeros(1, int)
    return robot_radius, fps, size, dpi, hold, bounds


def _growth_frames(
    scene: _GrowthScene, bounds: np.ndarray, hold: int
) -> Iterator[tuple[np.ndarray, int, int, bool]]:
    """Yield ``(rgba, repeat, nodes, path_shown)``: frame 0 the root only, the batches, the hold."""
    scene.reset()
    yield scene.add_edges(0, 0, 1), 1, 1, False
    for lo, hi in itertools.pairwise(bounds):
        yield scene.add_edges(int(lo), int(hi), int(hi) + 1), 1, int(hi) + 1, False
    yield scene.finish(int(bounds[-1])), hold, scene.n_nodes, scene.path is not None


def render_growth_animation(
    world: World,
    result: PlanResult,
    *,
    robot_radius: float = 0.5,
    fps: float = 25,
    size: tuple[float, float] = (6, 6),
    dpi: float = 100,
    max_frames: int = 300,
    hold_frames: int | None = None,
    progress: bool = False,
    title: str | None = None,
) -> GrowthAnimation:
    """Render the frames of :func:`animate_growth` into memory, without encoding them.

    Parameters are those of :func:`animate_growth`; the hold is rendered as repeated frames.

    Returns
    -------
    GrowthAnimation
    """
    robot_radius, fps, size, dpi, hold, bounds = _growth_setup(
        result, robot_radius, fps, size, dpi, max_frames, hold_frames
    )
    scene = _GrowthScene(world, result, robot_radius=robot_radius, size=size, dpi=dpi, title=title)
    frames, nodes, shown = [], [], []
    bar = _progress(len(bounds) + hold, "rendering", progress)
    try:
        for rgba, repeat, n, path_shown in _growth_frames(scene, bounds, hold):
            rgb = rgba[..., :3].copy()
            for _ in range(repeat):
                frames.append(rgb)
                nodes.append(n)
                shown.append(path_shown)
            bar.update(repeat)
    finally:
        bar.close()
    return GrowthAnimation(frames, np.array(nodes), np.array(shown), fps, scene.to_pixel)


def animate_growth(
    world: World,
    result: PlanResult,
    out: str | os.PathLike,
    *,
    robot_radius: float = 0.5,
    fps: float = 25,
    size: tuple[float, float] = (6, 6),
    dpi: float = 100,
    max_frames: int = 300,
    hold_frames: int | None = None,
    progress: bool = False,
    title: str | None = None,
) -> FilePath:
    """Animate the search tree growing, then the path it found, as a GIF or an MP4.

    Nodes appear in the order the planner added them, each with its edge (the primitive
    from its parent, drawn along its samples), in equal batches so that the growth fits in
    ``max_frames - hold_frames`` frames (one node a frame when the tree is small enough). Then
    the path (if ``result`` found one) appears in blue, the robot's disc outlined at its end, and
    stays for ``hold_frames`` frames. Each frame draws only its new edges over the previous
    one, so rendering costs in proportion to the tree, not to frames times tree.

    Parameters
    ----------
    world : World
    result : PlanResult
        Its ``tree``, ``primitives``, ``goal`` and ``path`` are drawn.
    out : str or os.PathLike
        ``.gif`` or ``.mp4`` (needs ffmpeg on the ``PATH``), written atomically.
    robot_radius : float
        Radius of the robot's disc outlined at the start and the path's end, > 0.
    fps : float
        Frames per second, > 0.
    size : (float, float)
        Frame size in inches; frames are ``size * dpi`` pixels.
    dpi : float
    max_frames : int
        Largest number of frames, hold included, >= 2. The first frame shows the root alone,
        the last ``hold_frames`` the finished tree and path; the growth gets the rest.
    hold_frames : int, optional
        Frames the final picture stays on (at least one, at most ``max_frames - 2``); defaults
        to 1.5 s worth, ``round(1.5 * fps)``, fewer if ``max_frames`` is small. A GIF stores
        them as one long frame.
    progress : bool
        Show tqdm progress bars on stderr.
    title : str, optional
        Defaults to ``"map · set · planner"``.

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    InvalidInputError
        As :func:`animate_path`, before anything is rendered or written.
    """
    target, ffmpeg = _check_output(out)
    robot_radius, fps, size, dpi, hold, bounds = _growth_setup(
        result, robot_radius, fps, size, dpi, max_frames, hold_frames
    )
    scene = _GrowthScene(world, result, robot_radius=robot_radius, size=size, dpi=dpi, title=title)
    total = len(bounds) + hold
    with atomic_path(target) as tmp:
        if ffmpeg is None:
            # The palette comes from the finished picture, which holds every colour shown.
            scene.reset()
            tree_only = _rgb(scene.add_edges(0, len(scene.segments), scene.n_nodes))
            sink = _GifSink(np.vstack([tree_only, _rgb(scene.finish(len(scene.segments)))]), fps)
            bar = _progress(total, "rendering", progress)
            try:
                for rgba, repeat, _, _ in _growth_frames(scene, bounds, hold):
                    sink.add(rgba, repeat)
                    bar.update(repeat)
            finally:
                bar.close()
            sink.save(tmp, progress)
        else:
            mp4 = _Mp4Sink(ffmpeg, tmp, scene.width, scene.height, fps)
            bar = _progress(total, "rendering + encoding MP4", progress)
            try:
                for rgba, repeat, _, _ in _growth_frames(scene, bounds, hold):
                    mp4.add(rgba, repeat)
                    bar.update(repeat)
                mp4.finish()
            finally:
                bar.close()
                mp4.abort()
    return target
