"""Primitive sets drawn from the origin: on an axes, in a grid of panels (paper Fig. 2), or alone."""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from pathlib import Path as FilePath
from typing import TYPE_CHECKING

import numpy as np

from .figures import PRIMITIVE_COLOR, TURN_COLOR, _new_figure, _save_png

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..primitives import PrimitiveSet

__all__ = ["draw_primitive_set", "plot_primitive_set", "plot_primitive_sets", "render_primitive_sets"]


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
