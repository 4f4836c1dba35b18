"""The search tree growing node by node, then the path it found, as frames or a GIF or MP4."""

from __future__ import annotations

import itertools
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import TYPE_CHECKING

import numpy as np

from ...errors import InvalidInputError
from ..figures import (
    PATH_COLOR,
    _arrow_length,
    _draw_goal,
    _draw_start,
    _robot_outline,
    _start_of,
    _tree_segments,
)
from .canvas import GROWTH_TREE_COLOR, map_axes, pixel_mapper, rgb
from .checks import check_output, check_result, check_size, integer, positive
from .encoders import progress_bar, write_frames
from .label import FrameLabel

if TYPE_CHECKING:  # pragma: no cover - typing only
    from ...planning.result import PlanResult

__all__ = ["GrowthAnimation", "animate_growth", "render_growth_animation"]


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
        World to image coordinates, as :attr:`~mprrt.viz.PathAnimation.to_pixel`.
    """

    frames: list[np.ndarray]
    nodes: np.ndarray
    path_shown: np.ndarray
    fps: float
    to_pixel: Callable


class _GrowthScene:
    """The tree drawn onto the canvas batch by batch, without restoring what is already there."""

    def __init__(
        self, result: PlanResult, *, size: tuple[float, float], dpi: float, title: str | None
    ) -> None:
        from matplotlib.collections import LineCollection

        world, robot, tree = result.world, result.robot, result.tree
        self.segments = _tree_segments(tree, result.primitives)
        self.n_nodes = len(tree)
        fig, ax = map_axes(world, size, dpi)
        arrow_len = _arrow_length(world, robot)
        marks = _draw_goal(ax, result.goal, arrow_len)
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
        # Laid out by matplotlib (a sample of its text places it), drawn by FrameLabel.
        counter = ax.set_title("1 / 1 nodes", loc="right", fontsize=9, color="#333333")
        counter.set_animated(True)  # not in the static picture
        # Drawn over the finished tree: the start and goal marks, the path, the robot's body at its end.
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
            end_outline = _robot_outline(ax, robot, result.path.end, PATH_COLOR, zorder=5, animated=True)
            self.overlay += [line, end_outline]
        start, heading = _start_of(result)
        marks += _draw_start(ax, start, robot, arrow_len, heading=heading)
        # drawn in the background, and again over the finished tree, under the path
        self.overlay = marks + self.overlay
        self.fig, self.ax, self.canvas = fig, ax, fig.canvas
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(fig.bbox)
        self.height, self.width = np.asarray(self.canvas.buffer_rgba()).shape[:2]
        self.counter = FrameLabel(counter)
        self.to_pixel = pixel_mapper(ax, self.height)

    def reset(self) -> None:
        self.canvas.restore_region(self.background)

    def _count(self, nodes: int, done: bool) -> np.ndarray:
        """The canvas as a new RGBA array, with the node count over it."""
        label = f"{nodes} / {self.n_nodes} nodes"
        if done and self.path is not None:
            label += f" · path cost {self.path.cost:.2f}"
        return self.counter.draw(np.array(self.canvas.buffer_rgba()), label)

    def add_edges(self, lo: int, hi: int, nodes: int) -> np.ndarray:
        """Draw edges ``lo:hi`` (0-based over non-root nodes) over the canvas; return the frame."""
        if hi > lo:
            self.edges.set_segments(self.segments[lo:hi])
            self.ax.draw_artist(self.edges)
        return self._count(nodes, False)

    def finish(self, drawn: int) -> np.ndarray:
        """Draw the edges after ``drawn``, then the start and goal marks and the path over them."""
        if drawn < len(self.segments):
            self.edges.set_segments(self.segments[drawn:])
            self.ax.draw_artist(self.edges)
        for artist in self.overlay:
            self.ax.draw_artist(artist)
        return self._count(self.n_nodes, True)

    def palette(self) -> np.ndarray:
        """The finished tree alone, then with the path over it: every colour the animation shows."""
        self.reset()
        tree_only = rgb(self.add_edges(0, len(self.segments), self.n_nodes))
        return np.vstack([tree_only, rgb(self.finish(len(self.segments)))])


def _setup(result, fps, size, dpi, max_frames, hold_frames):
    result = check_result(result)
    if result.tree is None:
        raise InvalidInputError(
            "the result has no tree to grow (one read from a path file has none): animate a fresh plan"
        )
    fps = positive(fps, "fps")
    dpi = positive(dpi, "dpi")
    size = check_size(size, dpi)
    max_frames = integer(max_frames, "max_frames", 2)
    if hold_frames is None:
        hold = min(round(1.5 * fps), max_frames - 2)
    else:
        hold = integer(hold_frames, "hold_frames", 0)
        if hold > max_frames - 2:
            raise InvalidInputError(
                f"hold_frames must leave at least 2 frames of max_frames={max_frames}, got {hold_frames!r}"
            )
    hold = max(hold, 1)
    edges = max(len(result.tree) - 1, 0)
    growth = min(edges, max_frames - 1 - hold)
    bounds = np.linspace(0, edges, growth + 1).round().astype(int) if growth > 0 else np.zeros(1, int)
    return result, fps, size, dpi, hold, bounds


def _frames(
    scene: _GrowthScene, bounds: np.ndarray, hold: int
) -> Iterator[tuple[np.ndarray, int, int, bool]]:
    """Yield ``(rgba, repeat, nodes, path_shown)``: frame 0 the root only, the batches, the hold."""
    scene.reset()
    yield scene.add_edges(0, 0, 1), 1, 1, False
    for lo, hi in itertools.pairwise(bounds):
        yield scene.add_edges(int(lo), int(hi), int(hi) + 1), 1, int(hi) + 1, False
    yield scene.finish(int(bounds[-1])), hold, scene.n_nodes, scene.path is not None


def render_growth_animation(
    result: PlanResult,
    *,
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

    Raises
    ------
    InvalidInputError
        As :func:`animate_growth`.

    Examples
    --------
    >>> import mprrt
    >>> world = mprrt.load_map("maze_small")
    >>> problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    >>> result = mprrt.plan(problem, seed=0)
    >>> g = render_growth_animation(result, size=(2, 2), dpi=40, max_frames=4)
    >>> len(g.frames), int(g.nodes[0]), int(g.nodes[-1]) == len(result.tree), bool(g.path_shown[-1])
    (4, 1, True, True)
    """
    result, fps, size, dpi, hold, bounds = _setup(result, fps, size, dpi, max_frames, hold_frames)
    scene = _GrowthScene(result, size=size, dpi=dpi, title=title)
    frames, nodes, shown = [], [], []
    bar = progress_bar(len(bounds) + hold, "rendering", progress)
    try:
        for rgba, repeat, n, path_shown in _frames(scene, bounds, hold):
            frame = rgb(rgba)
            for _ in range(repeat):
                frames.append(frame)
                nodes.append(n)
                shown.append(path_shown)
            bar.update(repeat)
    finally:
        bar.close()
    return GrowthAnimation(frames, np.array(nodes), np.array(shown), fps, scene.to_pixel)


def animate_growth(
    result: PlanResult,
    out: str | os.PathLike,
    *,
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
    the path (if ``result`` found one) appears in blue, the robot's body outlined at its end, and
    stays for ``hold_frames`` frames. Each frame draws only its new edges over the previous
    one, so rendering costs in proportion to the tree, not to frames times tree.

    Parameters
    ----------
    result : PlanResult
        Its ``tree``, ``primitives``, ``path`` and problem (world, robot, start, goal) are drawn.
    out : str or os.PathLike
        ``.gif`` or ``.mp4`` (needs ffmpeg on the ``PATH``), written atomically.
    fps : float
        Frames per second, > 0.
    size, dpi : (float, float), float
        Frame size in inches, and dots per inch: frames are ``size * dpi`` pixels.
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
        If ``result`` is not a :class:`~mprrt.PlanResult` with a tree (one read from a path
        file has none), or as :func:`~mprrt.viz.animate_path` for the output and the other
        parameters; before anything is rendered or written.

    Examples
    --------
    >>> import mprrt, tempfile, pathlib
    >>> world = mprrt.load_map("maze_small")
    >>> problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = animate_growth(mprrt.plan(problem, seed=0), pathlib.Path(tmp) / "g.gif", dpi=40, max_frames=5)
    ...     out.name, out.stat().st_size > 0
    ('g.gif', True)
    """
    target, ffmpeg = check_output(out)
    result, fps, size, dpi, hold, bounds = _setup(result, fps, size, dpi, max_frames, hold_frames)
    scene = _GrowthScene(result, size=size, dpi=dpi, title=title)
    write_frames(
        target,
        ffmpeg,
        ((rgba, repeat) for rgba, repeat, _, _ in _frames(scene, bounds, hold)),
        len(bounds) + hold,
        fps=fps,
        width=scene.width,
        height=scene.height,
        palette=scene.palette,
        progress=progress,
    )
    return target
