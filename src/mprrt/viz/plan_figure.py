"""The figure of a planning result: the world, the tree, the path, the start and the goal, and
the primitive set in an inset."""

from __future__ import annotations

import os
from pathlib import Path as FilePath
from typing import TYPE_CHECKING

import numpy as np

from .figures import (
    PATH_COLOR,
    TREE_COLOR,
    _arrow,
    _arrow_length,
    _draw_goal,
    _draw_start,
    _new_figure,
    _robot_outline,
    _save_png,
    _start_of,
    _tree_segments,
    draw_world,
    tree_artist,
)
from .primitive_sets import draw_primitive_set

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..planning.result import Path, PlanResult
    from ..primitives import PrimitiveSet
    from ..robot import Robot

__all__ = ["plot_plan", "render_plan"]

#: Inset size (fraction of the map axes) and lower-left corner per location.
_INSET_SIZE = 0.22
_INSET_CORNERS = {
    "upper left": (0.012, 1 - 0.012 - _INSET_SIZE),
    "upper right": (1 - 0.012 - _INSET_SIZE, 1 - 0.012 - _INSET_SIZE),
    "lower left": (0.012, 0.012),
    "lower right": (1 - 0.012 - _INSET_SIZE, 0.012),
}


# --- helpers ----------------------------------------------------------------------------------


def _quietest_corner(ax, result: PlanResult) -> str:
    """The inset corner that hides the least: path poses count far more than tree nodes."""
    world = result.world
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    pts = [] if result.tree is None else [(result.tree.poses[:, :2], 1.0)]
    if result.path is not None:
        pts.append((result.path.poses()[:, :2], 50.0))
    pts.append((np.vstack([w.points for w in world.walls] or [np.zeros((0, 2))]), 0.2))
    best, best_score = "upper left", np.inf
    for name, (fx, fy) in _INSET_CORNERS.items():  # upper left first: it wins ties
        score = 0.0
        for xy, weight in pts:
            u = (xy[:, 0] - x0) / (x1 - x0)
            v = (xy[:, 1] - y0) / (y1 - y0)
            inside = (u >= fx) & (u <= fx + _INSET_SIZE) & (v >= fy) & (v <= fy + _INSET_SIZE)
            score += weight * np.count_nonzero(inside)
        if score < best_score:
            best, best_score = name, score
    return best


def _check_result(result: object) -> PlanResult:
    from ..errors import InvalidInputError
    from ..planning.result import PlanResult

    if not isinstance(result, PlanResult):
        raise InvalidInputError(f"result must be an mprrt PlanResult, got {type(result).__name__}")
    return result


def _plan_title(result: PlanResult, pset: PrimitiveSet | None) -> str:
    parts = [result.world.name]
    if pset is not None:
        parts.append(pset.name)
    parts.append(str(result.stats.planner))
    if result.path is not None:
        parts.append(f"cost {result.path.cost:.2f}")
    else:
        parts.append(f"no path ({result.status})")
    return " · ".join(parts)


def render_plan(
    result: PlanResult,
    *,
    primitives: PrimitiveSet | None = None,
    title: str | None = None,
    show_tree: bool = True,
    inset: bool | str = True,
    size: tuple[float, float] = (7, 7),
    dpi: float = 120,
) -> Figure:
    """Build the figure of a planning result, without saving it (see :func:`plot_plan`).

    The world, the robot, the start and the goal are the result's own (``result.problem``).

    Parameters
    ----------
    result : PlanResult
    primitives : PrimitiveSet, optional
        The set the tree's primitive indices refer to; defaults to ``result.primitives``.
    title : str, optional
        Defaults to ``"map · set · planner · cost C"`` or ``"... · no path (status)"``.
    show_tree : bool
        Draw every tree edge behind the path.
    inset : bool or str
        Draw the primitive set in a small inset: True for the corner that hides the least of the
        path and tree (top left on ties), or one of
        ``"upper left"``, ``"upper right"``, ``"lower left"``, ``"lower right"``; False for none.
    size : (float, float)
        Figure size, inches.
    dpi : float

    Returns
    -------
    matplotlib.figure.Figure
        A figure with an Agg canvas; ``fig.axes[0]`` is the map.

    Raises
    ------
    InvalidInputError
        If ``result`` is not a :class:`~mprrt.PlanResult`.
    ValueError
        For an unknown ``inset`` corner.

    Examples
    --------
    >>> import mprrt
    >>> world = mprrt.load_map("maze_small")
    >>> robot = mprrt.Robot.disc(0.3)
    >>> problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal, robot=robot)
    >>> fig = render_plan(mprrt.plan(problem, seed=0), size=(4, 4), dpi=50)
    >>> fig.axes[0].get_title().split(" · ")[:3]
    ['maze_small', 'CAR1', 'rrt']
    """
    result = _check_result(result)
    world, robot = result.world, result.robot
    pset = primitives if primitives is not None else result.primitives
    fig = _new_figure(size, dpi)
    ax = fig.add_axes((0.08, 0.06, 0.88, 0.86))
    draw_world(ax, world)
    ax.tick_params(labelsize=8)
    arrow_len = _arrow_length(world, robot)
    if show_tree and result.tree is not None and len(result.tree) > 1:
        segments = _tree_segments(result.tree, pset)
        ax.add_collection(tree_artist(segments, TREE_COLOR, 0.6, zorder=1), autolim=False)
    _draw_goal(ax, result.goal, arrow_len)
    if result.path is not None:
        _draw_path(ax, result.path, robot, arrow_len)
    start, heading = _start_of(result)
    _draw_start(ax, start, robot, arrow_len, heading=heading)
    if inset and pset is not None:
        where = _quietest_corner(ax, result) if inset is True else str(inset)
        if where not in _INSET_CORNERS:
            raise ValueError(f"inset must be a bool or one of {sorted(_INSET_CORNERS)}, got {inset!r}")
        _draw_inset(ax, pset, where)
    ax.set_title(title if title is not None else _plan_title(result, pset), fontsize=10)
    return fig


def _draw_path(ax: Axes, path: Path, robot: Robot, arrow_len: float) -> None:
    """The path in blue, with the robot's body and heading at its end."""
    poses = path.poses()
    ax.plot(
        poses[:, 0],
        poses[:, 1],
        color=PATH_COLOR,
        linewidth=2.4,
        solid_capstyle="round",
        solid_joinstyle="round",
        zorder=4,
    )
    _robot_outline(ax, robot, path.end, PATH_COLOR, zorder=5)
    _arrow(ax, path.end, arrow_len, PATH_COLOR, zorder=6, lw=1.2)


def _draw_inset(ax: Axes, pset: PrimitiveSet, where: str) -> None:
    """The primitive set in a small framed inset at the corner ``where``, named."""
    sub = ax.inset_axes((*_INSET_CORNERS[where], _INSET_SIZE, _INSET_SIZE), zorder=10)
    sub.set_facecolor("white")
    draw_primitive_set(sub, pset, linewidth=1.0, title=False)
    sub.set_xticks([])
    sub.set_yticks([])
    for spine in sub.spines.values():
        spine.set_linewidth(0.6)
        spine.set_edgecolor("#555555")
    sub.text(
        0.04,
        0.96,
        pset.name,
        transform=sub.transAxes,
        fontsize=7,
        va="top",
        ha="left",
        color="#333333",
        bbox={"facecolor": "white", "edgecolor": "none", "pad": 0.5, "alpha": 0.8},
        zorder=6,
    )


def plot_plan(
    result: PlanResult,
    out: str | os.PathLike,
    *,
    primitives: PrimitiveSet | None = None,
    title: str | None = None,
    show_tree: bool = True,
    inset: bool | str = True,
    size: tuple[float, float] = (7, 7),
    dpi: float = 120,
) -> FilePath:
    """Draw a planning result like the paper's figures and write it as a PNG.

    Walls filled, the tree in a light colour behind, the path in blue, the robot's body outlined
    at the start and end, the start (green, with its heading) and the goal region (red, with the
    heading window if the goal has one), and the primitive set in an inset in the corner that
    hides the least of the path and tree. A failed plan still shows the tree, start and goal,
    titled ``"no path (status)"``. The world, robot, start and goal are the result's own.

    Parameters
    ----------
    result : PlanResult
    out : str or os.PathLike
        PNG file to write; parent directories are created. Written atomically.
    primitives, title, show_tree, inset, size, dpi
        See :func:`render_plan`. The image is ``size * dpi`` pixels.

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    InvalidInputError
        If ``result`` is not a :class:`~mprrt.PlanResult`.

    Examples
    --------
    >>> import mprrt, tempfile, pathlib
    >>> world = mprrt.load_map("maze_small")
    >>> problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = plot_plan(mprrt.plan(problem, seed=0), pathlib.Path(tmp) / "plan.png", dpi=40)
    ...     out.name, out.stat().st_size > 0
    ('plan.png', True)
    """
    fig = render_plan(
        result,
        primitives=primitives,
        title=title,
        show_tree=show_tree,
        inset=inset,
        size=size,
        dpi=dpi,
    )
    return _save_png(fig, out, dpi)
