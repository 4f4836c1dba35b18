"""What every figure and animation draws alike: the colours, a figure with its own canvas, the
world, arrows, the robot's body, the tree, and the start and goal marks.

Matplotlib is imported inside the functions only, so importing this module stays cheap and
never loads it. Figures are built from :class:`matplotlib.figure.Figure` with an Agg canvas
attached directly: no pyplot, no global state, no display needed. Every file is written
through :func:`mprrt._atomic.atomic_path`, so a failed save leaves nothing behind. The whole
figures are in :mod:`.plan_figure`, :mod:`.map_figure` and :mod:`.primitive_sets`.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Sequence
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

__all__ = ["PATH_COLOR", "draw_world", "polylines_path", "tree_artist"]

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


# --- helpers ----------------------------------------------------------------------------------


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
    from matplotlib.path import Path as MplPath

    if not len(polylines):
        return MplPath(np.zeros((0, 2)))
    vertices = np.concatenate(polylines)
    codes = np.full(len(vertices), MplPath.LINETO, dtype=MplPath.code_type)
    starts = np.cumsum([0] + [len(line) for line in polylines[:-1]])
    codes[starts] = MplPath.MOVETO
    return MplPath(vertices, codes)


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
