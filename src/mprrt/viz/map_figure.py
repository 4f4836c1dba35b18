"""The figure of a map alone: its obstacles, grid, bounds, and default start and goal."""

from __future__ import annotations

import os
from pathlib import Path as FilePath
from typing import TYPE_CHECKING

import numpy as np  # noqa: F401  (the doctests use it)

from .figures import GOAL_COLOR, START_COLOR, _arrow, _new_figure, _save_png, draw_world

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.figure import Figure

    from ..world import World

__all__ = ["plot_map", "render_map"]


def _check_world(world: object) -> World:
    from ..errors import InvalidInputError
    from ..world import World

    if not isinstance(world, World):
        raise InvalidInputError(f"world must be an mprrt World, got {type(world).__name__}")
    return world


def _map_title(world: World) -> str:
    """``"name · W x H m"``, and the grid's cells when the map has one."""
    width, height = world.extent
    parts = [world.name, f"{width:g} x {height:g} m"]
    if world.grid is not None:
        ny, nx = world.grid.shape
        parts.append(f"{nx} x {ny} cells of {world.grid.resolution:g} m")
    return " · ".join(parts)


def render_map(
    world: World,
    *,
    title: str | None = None,
    size: tuple[float, float] = (7, 7),
    dpi: float = 120,
) -> Figure:
    """Build the figure of a map alone, without saving it (see :func:`plot_map`).

    Parameters
    ----------
    world : World
    title : str, optional
        Defaults to ``"name · W x H m"``, with ``" · NX x NY cells of R m"`` for a grid map.
    size : (float, float)
        Figure size, inches.
    dpi : float

    Returns
    -------
    matplotlib.figure.Figure
        A figure with an Agg canvas; ``fig.axes[0]`` is the map, in metres.

    Raises
    ------
    InvalidInputError
        If ``world`` is not a :class:`~mprrt.World`.

    Examples
    --------
    >>> import mprrt
    >>> from mprrt.world.occupancy import OccupancyGrid
    >>> cells = np.zeros((40, 60), dtype=bool)
    >>> cells[10:30, 28:31] = True
    >>> world = mprrt.World(None, grid=OccupancyGrid(cells, 0.5, [0.0, 0.0]), name="room")
    >>> fig = render_map(world, size=(3, 2), dpi=50)
    >>> fig.axes[0].get_title()
    'room · 30 x 20 m · 60 x 40 cells of 0.5 m'
    >>> len(fig.axes[0].images)  # the grid is one image, not a patch per cell
    1
    """
    world = _check_world(world)
    fig = _new_figure(size, dpi)
    ax = fig.add_axes((0.1, 0.08, 0.86, 0.84))
    draw_world(ax, world)
    ax.tick_params(labelsize=8)
    ax.set_xlabel("x (m)", fontsize=9)
    ax.set_ylabel("y (m)", fontsize=9)
    # A map has no robot: the start and goal are drawn as marks, their headings as arrows.
    arrow_len = 0.045 * max(world.extent)
    for pose, color, marker, size in ((world.start, START_COLOR, "o", 6), (world.goal, GOAL_COLOR, "X", 8)):
        if pose is None:
            continue
        if len(pose) == 3:  # a goal may have no heading
            _arrow(ax, pose, arrow_len, color, zorder=6)
        ax.plot([pose[0]], [pose[1]], marker=marker, markersize=size, color=color, markeredgecolor="white",
                zorder=6)  # fmt: skip
    ax.set_title(title if title is not None else _map_title(world), fontsize=10)
    return fig


def plot_map(
    world: World,
    out: str | os.PathLike,
    *,
    title: str | None = None,
    size: tuple[float, float] = (7, 7),
    dpi: float = 120,
) -> FilePath:
    """Draw a map alone and write it as a PNG.

    The walls and polygons filled, the occupancy grid's occupied cells in the same colour (one
    image, downsampled without losing a cell: see :func:`draw_world`), the bounds as a frame, the
    map's default start (green, with its heading) and goal (red, with its heading if it has one)
    when it has them, axes in metres, titled with the map's name and size.

    Parameters
    ----------
    world : World
    out : str or os.PathLike
        PNG file to write; parent directories are created. Written atomically, as
        :func:`plot_plan`: a failed save leaves nothing behind, and an ``out`` that cannot be
        written (a directory, or under a file) raises OSError naming it.
    title, size, dpi
        See :func:`render_map`. The image is ``size * dpi`` pixels.

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    InvalidInputError
        If ``world`` is not a :class:`~mprrt.World`.

    Examples
    --------
    >>> import mprrt, tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = plot_map(mprrt.load_map("maze_small"), pathlib.Path(tmp) / "map.png", dpi=40)
    ...     out.name, out.stat().st_size > 0
    ('map.png', True)
    """
    fig = render_map(world, title=title, size=size, dpi=dpi)
    return _save_png(fig, out, dpi)
