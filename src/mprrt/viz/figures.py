"""Paper-style figures: the world, the search tree, the path and the primitive sets.

Matplotlib is imported inside the functions only, so importing this module stays cheap and
never loads it. Figures are built from :class:`matplotlib.figure.Figure` with an Agg canvas
attached directly: no pyplot, no global state, no display needed. Every file is written
through :func:`mprrt._atomic.atomic_path`, so a failed save leaves nothing behind.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path as FilePath
from typing import TYPE_CHECKING

import numpy as np

from .._atomic import atomic_path

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..planning.problem import Goal
    from ..planning.result import PlanResult, Tree
    from ..primitives import PrimitiveSet
    from ..robot import Robot
    from ..world import World

__all__ = [
    "PATH_COLOR",
    "draw_primitive_set",
    "draw_world",
    "plot_map",
    "plot_plan",
    "plot_primitive_set",
    "plot_primitive_sets",
    "render_map",
    "render_plan",
    "render_primitive_sets",
]

#: Colour of planned paths (a saturated blue).
PATH_COLOR = "#1565c0"
#: Fill colour of walls and polygons.
OBSTACLE_COLOR = "#3c3c3c"
#: Colour of the search tree's edges.
TREE_COLOR = "#b9c2cf"
#: Start and goal colours.
START_COLOR = "#2e9e3f"
GOAL_COLOR = "#d32f2f"
#: Primitive colour in stand-alone primitive-set figures.
PRIMITIVE_COLOR = "#1f3b73"
#: Colour of in-place turn arcs in primitive-set drawings.
TURN_COLOR = "#e07b00"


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
    pts = [(result.tree.poses[:, :2], 1.0)]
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


def _new_figure(size: tuple[float, float], dpi: float) -> Figure:
    """A figure with its own Agg canvas (never pyplot)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def _save_png(fig: Figure, out: str | os.PathLike, dpi: float) -> FilePath:
    """Write ``fig`` as a PNG to ``out`` atomically; return ``out`` as a path."""
    target = FilePath(out)
    with atomic_path(target) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi, facecolor="white")
    return target


def _geometry_patches(geom, **style) -> list:
    """PathPatches of a shapely (multi)polygon, holes kept (rings oriented for any fill rule)."""
    import shapely
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath

    patches = []
    for poly in getattr(geom, "geoms", [geom]):
        if poly.is_empty or poly.geom_type != "Polygon":
            continue
        poly = shapely.geometry.polygon.orient(poly, 1.0)  # exterior CCW, holes CW
        verts, codes = [], []
        for ring in [poly.exterior, *poly.interiors]:
            xy = np.asarray(ring.coords)[:, :2]
            verts.append(xy)
            codes.append(
                np.concatenate([[MplPath.MOVETO], np.full(len(xy) - 2, MplPath.LINETO), [MplPath.CLOSEPOLY]])
            )
        patches.append(PathPatch(MplPath(np.vstack(verts), np.concatenate(codes)), **style))
    return patches


def _wall_shape(points: np.ndarray, half_width: float):
    """The thickened polyline as a shapely geometry (display only)."""
    import shapely

    pts = np.asarray(points, dtype=np.float64)
    if np.allclose(pts, pts[0]):
        return shapely.Point(pts[0]).buffer(half_width)
    return shapely.LineString(pts).buffer(half_width)


def _any_pool(occupied: np.ndarray, ky: int, kx: int) -> np.ndarray:
    """Pool ``occupied`` (ny, nx) into blocks of ``ky`` rows by ``kx`` columns, shape
    (ceil(ny / ky), ceil(nx / kx)): a block is occupied if any of its cells is, so that no
    occupied cell (a wall one cell thick) can vanish from a downsampled picture. The last
    block of a row or column may hold fewer cells."""
    out = occupied
    # Columns first: reduceat along the contiguous axis is the faster pass over the full grid.
    if kx > 1:
        out = np.logical_or.reduceat(out, np.arange(0, out.shape[1], kx), axis=1)
    if ky > 1:
        out = np.logical_or.reduceat(out, np.arange(0, out.shape[0], ky), axis=0)
    return out


#: A pooled block must cover at least this many display pixels a side: a block of one pixel
#: or more holds the centre of at least one pixel, so nearest-neighbour resampling shows it;
#: the 5 % spare absorbs rounding in matplotlib's transforms.
_MIN_BLOCK_PIXELS = 1.05


@functools.cache
def _grid_image_type() -> type:
    """The image class of occupancy grids, made on first use so that matplotlib loads lazily."""
    from matplotlib.colors import to_rgba
    from matplotlib.image import AxesImage
    from matplotlib.transforms import Bbox, TransformedBbox

    class GridImage(AxesImage):
        """An occupancy grid drawn as one image, downsampled at draw time to the pixels it gets.

        Each draw crops the grid to the axes' view and any-pools it (:func:`_any_pool`) into
        blocks of at least one display pixel, at the renderer's resolution: so a 64M-cell
        grid costs one pass over its cells, and a figure saved at any dpi (or zoomed) keeps
        every occupied cell visible. Occupied cells are ``color``, free cells transparent.
        """

        def __init__(self, ax, grid, color: str, **kwargs) -> None:
            super().__init__(
                ax, interpolation="nearest", origin="lower", extent=grid.extent, resample=False, **kwargs
            )
            self.grid = grid
            self._rgba = np.round(np.array(to_rgba(color)) * 255).astype(np.uint8)
            self._key = None
            self.set_data(np.zeros((1, 1, 4), dtype=np.uint8))

        def draw(self, renderer) -> None:
            if self.get_visible() and self._update(renderer):
                super().draw(renderer)
            self.stale = False

        def _update(self, renderer) -> bool:
            """Crop and pool the grid for this draw; False when none of it is in view."""
            grid, ax = self.grid, self.axes
            ny, nx = grid.shape
            res = grid.resolution
            ox, oy = (float(v) for v in grid.origin)
            # Display pixels per cell, now that the axes have their final box (aspect applied).
            corner = ax.transData.transform([[ox, oy], [ox + res, oy + res]])
            scale = np.abs(corner[1] - corner[0]) * renderer.get_image_magnification()
            if not np.all(np.isfinite(scale)):
                return False
            kx, ky = (max(1, math.ceil(_MIN_BLOCK_PIXELS / s)) if s > 0 else max(nx, ny) for s in scale)
            vx0, vx1 = sorted(ax.get_xlim())
            vy0, vy1 = sorted(ax.get_ylim())
            # Only the cells in view, from a block boundary so that blocks stay put as the view moves.
            c0 = min(max(math.floor((vx0 - ox) / res), 0), nx) // kx * kx
            c1 = min(max(math.ceil((vx1 - ox) / res), 0), nx)
            r0 = min(max(math.floor((vy0 - oy) / res), 0), ny) // ky * ky
            r1 = min(max(math.ceil((vy1 - oy) / res), 0), ny)
            if c0 >= c1 or r0 >= r1:
                return False
            key = (r0, r1, c0, c1, ky, kx)
            if key != self._key:
                pooled = _any_pool(grid.occupied[r0:r1, c0:c1], ky, kx)
                rgba = np.zeros((*pooled.shape, 4), dtype=np.uint8)
                rgba[pooled] = self._rgba
                self.set_data(rgba)
                h, w = pooled.shape
                # The last block may hold fewer cells yet is drawn whole: the clip box below
                # keeps it inside the grid. (_extent is what AxesImage draws from; set_extent
                # would also move the axes' data limits.)
                self._extent = (
                    ox + c0 * res,
                    ox + (c0 + w * kx) * res,
                    oy + r0 * res,
                    oy + (r0 + h * ky) * res,
                )
                self._key = key
            inside = TransformedBbox(Bbox.from_extents(ox, oy, ox + nx * res, oy + ny * res), ax.transData)
            clip = Bbox.intersection(ax.bbox, inside)
            if clip is None:
                return False
            self.set_clip_box(clip)
            return True

    return GridImage


def _draw_grid(ax: Axes, grid, color: str, zorder: float) -> object:
    """Add ``grid`` to ``ax`` as one image (see :func:`_grid_image_type`); return the image."""
    image = _grid_image_type()(ax, grid, color, zorder=zorder)
    return ax.add_image(image)


def _arrow(ax: Axes, pose: Sequence[float], length: float, color: str, *, zorder: float, lw: float = 1.6):
    """An arrow from ``pose[:2]`` along ``pose[2]`` of ``length`` data units."""
    x, y, yaw = (float(v) for v in pose[:3])
    ax.annotate(
        "",
        xy=(x + length * math.cos(yaw), y + length * math.sin(yaw)),
        xytext=(x, y),
        arrowprops={
            "arrowstyle": "-|>",
            "color": color,
            "lw": lw,
            "mutation_scale": 11,
            "shrinkA": 0,
            "shrinkB": 0,
        },
        zorder=zorder,
    )


def _arrow_length(world: World, robot: Robot) -> float:
    """Length of the start and goal heading arrows: a fixed share of the map, past the robot's body."""
    return max(0.045 * max(world.extent), 2.2 * robot.reach)


def _tree_segments(tree: Tree, pset: PrimitiveSet | None) -> list[np.ndarray]:
    """Each non-root node's edge from its parent as an (S, 2) polyline, in insertion order.

    Along the primitive's samples with ``pset``; as a straight chord without.
    """
    if len(tree) <= 1:
        return []
    if pset is not None:
        return [edge[:, :2] for edge in tree.edge_samples(pset)]
    child = tree.poses[1:, :2]
    parent = tree.poses[tree.parents[1:], :2]
    return list(np.stack([parent, child], axis=1))


def polylines_path(polylines: Sequence[np.ndarray]):
    """The (S, 2) polylines as one compound :class:`matplotlib.path.Path`, each its own subpath.

    Agg strokes one path of a million vertices in a second or two, where a LineCollection of
    the same tree's 640,000 edges took ten: the collection pays for a Path object, a transform
    and a stroke a line. The colour is opaque, so where edges overlap the picture is the same.
    """
    from matplotlib.path import Path

    if not len(polylines):
        return Path(np.zeros((0, 2)))
    vertices = np.concatenate(polylines)
    codes = np.full(len(vertices), Path.LINETO, dtype=Path.code_type)
    starts = np.cumsum([0] + [len(line) for line in polylines[:-1]])
    codes[starts] = Path.MOVETO
    return Path(vertices, codes)


def tree_artist(polylines: Sequence[np.ndarray], color: str, linewidth: float, **style):
    """The tree's edges as one stroked compound path (see :func:`polylines_path`), unfilled.

    Add it with ``ax.add_collection(artist, autolim=False)``: the map's limits are set already.
    """
    from matplotlib.collections import PathCollection

    return PathCollection(
        [polylines_path(polylines)], facecolors="none", edgecolors=color, linewidths=linewidth, **style
    )


def _robot_outline(ax: Axes, robot: Robot, pose: np.ndarray, color: str, *, zorder: float, **style):
    """The robot's body at ``pose``, outlined dashed in ``color`` (drawn from ``robot.outline``)."""
    from matplotlib.patches import Polygon

    patch = Polygon(
        robot.outline(pose),
        closed=True,
        fill=False,
        edgecolor=color,
        linewidth=1.0,
        linestyle="--",
        zorder=zorder,
        **style,
    )
    return ax.add_patch(patch)


def _check_result(result: object) -> PlanResult:
    from ..errors import InvalidInputError
    from ..planning.result import PlanResult

    if not isinstance(result, PlanResult):
        raise InvalidInputError(f"result must be an mprrt PlanResult, got {type(result).__name__}")
    return result


def _primitive_polylines(pset: PrimitiveSet, reach: float) -> list[tuple[np.ndarray, np.ndarray | None]]:
    """Per primitive: the local polyline from the origin and its in-place turn arc (or None).

    Turn arcs are nested: the larger the turn, the larger the arc's radius, so that turns
    sharing a direction stay apart. A heading-dependent set shows its first heading's bin, as
    the robot's frame sees it (``mprrt primitives show`` draws every bin).
    """
    shown = _shown_primitives(pset)
    turns = sorted({round(abs(float(p.turn)), 9) for p in shown if p.kind == "turn_then_straight" and p.turn})
    out = []
    for prim in shown:
        xy = np.vstack([np.zeros((1, 2)), np.asarray(prim.samples)[:, :2]])
        arc = None
        if prim.kind == "turn_then_straight" and prim.turn:
            rank = turns.index(round(abs(float(prim.turn)), 9))
            radius = (0.13 + 0.07 * rank) * reach
            n = max(8, int(abs(prim.turn) / math.radians(3)) + 1)
            theta = np.linspace(0.0, float(prim.turn), n)
            arc = radius * np.column_stack([np.cos(theta), np.sin(theta)])
            # the in-place part sits at the origin: keep only the straight after it
            moving = np.hypot(xy[:, 0], xy[:, 1]) > 1e-12
            xy = np.vstack([np.zeros((1, 2)), xy[moving]])
        out.append((xy, arc))
    return out


def _turn_arrow(ax, arc: np.ndarray, color: str, linewidth: float, head: float) -> None:
    """An in-place turn drawn as the arc ``arc`` (N, 2) ending in an arrow head of size ``head``."""
    ax.plot(arc[:, 0], arc[:, 1], color=color, linewidth=0.8 * linewidth, zorder=3.5)
    ax.annotate(
        "",
        xy=tuple(arc[-1]),
        xytext=tuple(arc[-2]),
        arrowprops={
            "arrowstyle": "-|>",
            "color": color,
            "lw": 0.8 * linewidth,
            "mutation_scale": head,
            "shrinkA": 0,
            "shrinkB": 0,
        },
        zorder=3.5,
    )


def _shown_primitives(pset: PrimitiveSet) -> list:
    """The primitives a set's drawing shows: all, or a heading-dependent set's first bin."""
    return pset.primitives_at(pset.bin_headings[0]) if pset.heading_dependent else list(pset)


def _set_reach(pset: PrimitiveSet) -> float:
    return max(float(pset.reach), 1e-6)


def _set_box(pset: PrimitiveSet) -> tuple[float, float, float, float]:
    """Square view ``(xmin, xmax, ymin, ymax)`` fitting every primitive, its end tick and turn arc."""
    reach = _set_reach(pset)
    pts = [np.zeros((1, 2))]
    for prim, (xy, arc) in zip(_shown_primitives(pset), _primitive_polylines(pset, reach), strict=True):
        pts.append(xy)
        if arc is not None:
            pts.append(arc)
        end = prim.end
        pts.append(end[None, :2] + 0.14 * reach * np.array([[math.cos(end[2]), math.sin(end[2])]]))
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    centre = 0.5 * (lo + hi)
    half = 0.5 * float(np.max(hi - lo)) + 0.12 * reach
    return centre[0] - half, centre[0] + half, centre[1] - half, centre[1] + half


# --- drawing on an axes -----------------------------------------------------------------------


def draw_world(ax: Axes, world: World, *, color: str = OBSTACLE_COLOR, pad: float = 0.02) -> None:
    """Draw ``world`` on ``ax``: filled walls and polygons, its occupancy grid, the bounds as a thin frame.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    world : World
    color : str
        Fill colour of the obstacles (dark grey by default), occupied grid cells included.
    pad : float
        Margin around the bounds, as a fraction of the larger side of the map.

    Notes
    -----
    Walls are drawn as their polylines buffered by the half width, with shapely; this is for
    display only (collision checking never uses it). Sets equal aspect and limits at the bounds.

    The occupancy grid is one image (``ax.images``; nearest interpolation, occupied cells in
    ``color``, free cells transparent), never a patch per cell. When a display pixel spans
    several cells, the image is downsampled when drawn, to the pixels it gets at the
    renderer's dpi, by any-pooling: a pixel is dark if any cell in it is occupied, so a wall one
    cell thick stays visible on a 64M-cell grid (drawn at least a pixel thick).
    """
    import shapely
    from matplotlib.patches import Rectangle

    style = {"facecolor": color, "edgecolor": color, "linewidth": 0.3, "zorder": 2}
    shapes = [_wall_shape(w.points, w.half_width) for w in world.walls]
    if shapes:
        for patch in _geometry_patches(shapely.union_all(shapes), **style):
            ax.add_patch(patch)
    for poly in world.polygons:
        for patch in _geometry_patches(shapely.Polygon(poly), **style):
            ax.add_patch(patch)
    if world.grid is not None:
        _draw_grid(ax, world.grid, color, zorder=2)
    xmin, xmax, ymin, ymax = (float(v) for v in world.bounds)
    ax.add_patch(
        Rectangle(
            (xmin, ymin), xmax - xmin, ymax - ymin, fill=False, edgecolor="black", linewidth=0.6, zorder=2.5
        )
    )
    margin = pad * max(xmax - xmin, ymax - ymin)
    ax.set_xlim(xmin - margin, xmax + margin)
    ax.set_ylim(ymin - margin, ymax + margin)
    ax.set_aspect("equal", adjustable="box")


def draw_primitive_set(
    ax: Axes,
    pset: PrimitiveSet,
    *,
    color: str = PRIMITIVE_COLOR,
    turn_color: str = TURN_COLOR,
    linewidth: float = 1.4,
    title: bool = True,
    limits: tuple[float, float, float, float] | None = None,
    fontsize: float = 10,
) -> None:
    """Draw every primitive of ``pset`` from the origin, in the robot's frame.

    Each primitive is its motion from the origin (a black dot, heading along +x), with a dot
    at its end and a tick along the end heading. An in-place turn (kind
    ``"turn_then_straight"``) shows as an arrowed arc around the origin
    (larger turns on larger arcs), then the straight.
    Reverse primitives are dashed.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    pset : PrimitiveSet
    color : str
        Colour of the motions.
    turn_color : str
        Colour of the in-place turn arcs.
    linewidth : float
    title : bool
        Title the axes with the set's name.
    limits : (xmin, xmax, ymin, ymax), optional
        View; defaults to a square fitting the set.
    fontsize : float
        Title font size.
    """
    reach = _set_reach(pset)
    tick = 0.14 * reach
    for prim, (xy, arc) in zip(_shown_primitives(pset), _primitive_polylines(pset, reach), strict=True):
        style = "--" if prim.direction < 0 else "-"
        if arc is not None:
            _turn_arrow(ax, arc, turn_color, linewidth, 4 + 3 * linewidth)
        if len(xy) > 1:
            ax.plot(
                xy[:, 0],
                xy[:, 1],
                color=color,
                linewidth=linewidth,
                linestyle=style,
                solid_capstyle="round",
                zorder=3,
            )
        ex, ey, eyaw = (float(v) for v in prim.end)
        ax.plot(
            [ex, ex + tick * math.cos(eyaw)],
            [ey, ey + tick * math.sin(eyaw)],
            color=color,
            linewidth=0.8 * linewidth,
            zorder=4,
        )
        ax.plot([ex], [ey], marker="o", markersize=2.5 + linewidth, color=color, zorder=4)
    ax.plot([0.0], [0.0], marker="o", markersize=4.5, color="black", zorder=5)
    xmin, xmax, ymin, ymax = limits if limits is not None else _set_box(pset)
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_aspect("equal", adjustable="box")
    if title:
        ax.set_title(pset.name, fontsize=fontsize)


def _draw_goal(ax: Axes, goal: Goal, arrow_len: float) -> list:
    """The goal region: its disc, outline and centre, and its heading window; return the marks.

    Shared by :func:`render_plan` and the animations, so that both show the goal alike.
    """
    from matplotlib.patches import Circle, Wedge

    gx, gy = (float(v) for v in goal.position)
    tol = float(goal.tolerance)
    ax.add_patch(Circle((gx, gy), tol, facecolor=GOAL_COLOR, alpha=0.22, edgecolor="none", zorder=3))
    marks = [ax.add_patch(Circle((gx, gy), tol, fill=False, edgecolor=GOAL_COLOR, linewidth=1.2, zorder=5))]
    if goal.yaw is not None:
        window = math.degrees(goal.yaw_tolerance or 0.0)
        yaw = math.degrees(goal.yaw)
        ax.add_patch(
            Wedge(
                (gx, gy),
                tol,
                yaw - window,
                yaw + window,
                facecolor=GOAL_COLOR,
                alpha=0.45,
                edgecolor="none",
                zorder=3.5,
            )
        )
        _arrow(ax, (gx, gy, goal.yaw), arrow_len, GOAL_COLOR, zorder=6)
        marks.append(ax.texts[-1])
    marks += ax.plot(
        [gx], [gy], marker="X", markersize=7, color=GOAL_COLOR, markeredgecolor="white", zorder=6
    )
    return marks


def _draw_start(ax: Axes, start: np.ndarray, robot: Robot, arrow_len: float, *, heading: bool = True) -> list:
    """The start: the robot's body outlined, its heading (unless ``heading`` is False) and a
    dot; return the artists drawn."""
    sx, sy = float(start[0]), float(start[1])
    outline = _robot_outline(ax, robot, start, START_COLOR, zorder=5)
    marks = [outline]
    if heading:
        _arrow(ax, start, arrow_len, START_COLOR, zorder=6)
        marks.append(ax.texts[-1])
    (dot,) = ax.plot(
        [sx], [sy], marker="o", markersize=5, color=START_COLOR, markeredgecolor="white", zorder=6
    )
    return [*marks, dot]


def _start_of(result: PlanResult) -> tuple[np.ndarray, bool]:
    """Where to draw ``result``'s start, and whether it has a heading to draw: with a free start
    heading, the heading the path starts at, and none when there is no path."""
    if result.path is not None:
        return result.path.start, True
    return result.start, not result.problem.start_heading_free


# --- whole figures ----------------------------------------------------------------------------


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

    tree = result.tree
    if show_tree and len(tree) > 1:
        segments = _tree_segments(tree, pset)
        ax.add_collection(tree_artist(segments, TREE_COLOR, 0.6, zorder=1), autolim=False)

    _draw_goal(ax, result.goal, arrow_len)

    path = result.path
    if path is not None:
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
    start, heading = _start_of(result)
    _draw_start(ax, start, robot, arrow_len, heading=heading)

    if inset and pset is not None:
        where = _quietest_corner(ax, result) if inset is True else str(inset)
        if where not in _INSET_CORNERS:
            raise ValueError(f"inset must be a bool or one of {sorted(_INSET_CORNERS)}, got {inset!r}")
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

    ax.set_title(title if title is not None else _plan_title(result, pset), fontsize=10)
    return fig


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
    >>> from mprrt.world.grid import OccupancyGrid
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


def plot_primitive_set(
    pset: PrimitiveSet, out: str | os.PathLike, *, size: tuple[float, float] = (4, 4), dpi: float = 120
) -> FilePath:
    """Draw one primitive set on its own axes and write it as a PNG, atomically.

    Parameters
    ----------
    pset : PrimitiveSet
    out : str or os.PathLike
    size : (float, float)
        Figure size, inches.
    dpi : float

    Returns
    -------
    pathlib.Path
        ``out``.
    """
    fig = render_primitive_sets([pset], ncols=1, panel_size=size, dpi=dpi)
    return _save_png(fig, out, dpi)


def render_primitive_sets(
    sets: Iterable[PrimitiveSet | str],
    *,
    ncols: int = 4,
    panel_size: tuple[float, float] = (3.0, 3.0),
    dpi: float = 120,
    share_scale: bool = False,
) -> Figure:
    """Build a grid of primitive sets (paper Fig. 2 style), without saving it.

    Parameters
    ----------
    sets : iterable of PrimitiveSet or str
        Sets, or built-in set names / primitive files (see
        :func:`mprrt.primitives.resolve_primitive_set`).
    ncols : int
        Panels per row, >= 1.
    panel_size : (float, float)
        Size of one panel, inches.
    dpi : float
    share_scale : bool
        Draw every panel with the same view so that sets compare directly; by default each
        panel fits its set (the axes ticks give the scale).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from ..primitives import resolve_primitive_set

    psets = [resolve_primitive_set(s) for s in sets]
    if not psets:
        raise ValueError("no primitive sets to draw")
    if int(ncols) < 1:
        raise ValueError(f"ncols must be at least 1, got {ncols!r}")
    ncols = min(int(ncols), len(psets))
    nrows = math.ceil(len(psets) / ncols)
    fig = _new_figure((panel_size[0] * ncols, panel_size[1] * nrows), dpi)
    fig.set_layout_engine("constrained", h_pad=0.06, w_pad=0.06)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    lim = None
    if share_scale:
        boxes = np.array([_set_box(p) for p in psets])
        lo = boxes[:, [0, 2]].min(axis=0)
        hi = boxes[:, [1, 3]].max(axis=0)
        centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo))
        lim = (centre[0] - half, centre[0] + half, centre[1] - half, centre[1] + half)
    for k, ax in enumerate(axes.flat):
        if k >= len(psets):
            ax.set_axis_off()
            continue
        draw_primitive_set(ax, psets[k], limits=lim)
        ax.grid(True, color="#e6e6e6", linewidth=0.6, zorder=0)
        ax.set_axisbelow(True)
        ax.tick_params(labelsize=7)
    return fig


def plot_primitive_sets(
    sets: Iterable[PrimitiveSet | str],
    out: str | os.PathLike,
    *,
    ncols: int = 4,
    dpi: float = 120,
    panel_size: tuple[float, float] = (3.0, 3.0),
) -> FilePath:
    """Draw several primitive sets side by side in a grid (paper Fig. 2 style), as a PNG.

    Parameters
    ----------
    sets : iterable of PrimitiveSet or str
    out : str or os.PathLike
        Written atomically; parent directories are created.
    ncols : int
        Panels per row.
    dpi : float
    panel_size : (float, float)
        Size of one panel, inches; the image is ``panel_size * (ncols, rows) * dpi`` pixels.

    Returns
    -------
    pathlib.Path
        ``out``.
    """
    fig = render_primitive_sets(sets, ncols=ncols, panel_size=panel_size, dpi=dpi)
    return _save_png(fig, out, dpi)
