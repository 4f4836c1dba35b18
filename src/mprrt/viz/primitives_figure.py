"""A primitive set drawn heading by heading: one small panel per start-heading bin.

A lattice set (nav2, SBPL, :func:`mprrt.primitives.generate_lattice`) has different primitives
at each start heading, so one drawing in the robot's frame would pile them up. Each panel here
draws one bin's primitives placed at the bin's heading from the origin, on the lattice grid when
the set has a resolution, so that it shows where every motion ends. A fixed set has one panel.

Matplotlib is imported inside the functions only; figures are written atomically.
"""

from __future__ import annotations

import math
import os
from pathlib import Path as FilePath
from typing import TYPE_CHECKING

import numpy as np

from .figures import PRIMITIVE_COLOR, TURN_COLOR, _arrow, _new_figure, _save_png
from .primitive_sets import _turn_arrow

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..primitives import PrimitiveSet

__all__ = ["plot_primitives_by_heading", "render_primitives_by_heading"]

#: Colour of the reverse primitives (dashed, too).
REVERSE_COLOR = "#8e3b9c"
#: Colour of the faint lattice grid.
GRID_COLOR = "#d9d9d9"
#: Most grid lines drawn across a panel; a finer lattice is drawn every few cells.
_MAX_GRID_LINES = 60


def _check_set(pset: object) -> PrimitiveSet:
    from ..errors import InvalidInputError
    from ..primitives import PrimitiveSet

    if not isinstance(pset, PrimitiveSet):
        raise InvalidInputError(f"pset must be an mprrt PrimitiveSet, got {type(pset).__name__}")
    return pset


def _placed(pset: PrimitiveSet) -> list[np.ndarray]:
    """Each primitive's positions from the origin, turned by its bin's heading, (S + 1, 2)."""
    out = []
    for k, prim in enumerate(pset):
        h = float(pset.bin_headings[pset.start_bins[k]])
        c, s = math.cos(h), math.sin(h)
        xy = np.vstack([np.zeros((1, 2)), prim.samples[:, :2]])
        out.append(np.column_stack([c * xy[:, 0] - s * xy[:, 1], s * xy[:, 0] + c * xy[:, 1]]))
    return out


def _limits(placed: list[np.ndarray]) -> tuple[float, float, float, float]:
    """One square view holding every bin's primitives and the origin."""
    pts = np.vstack([np.zeros((1, 2)), *placed])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = 0.5 * (lo + hi)
    half = 0.5 * float(np.max(hi - lo))
    half = max(1.12 * half, 0.25 * float(np.max(np.abs(pts))), 1e-6)
    return centre[0] - half, centre[0] + half, centre[1] - half, centre[1] + half


def _draw_grid(ax: Axes, resolution: float, limits: tuple[float, float, float, float]) -> None:
    """Faint lines through the cell centres (the lattice points), every ``k``-th when dense."""
    span = max(limits[1] - limits[0], limits[3] - limits[2])
    k = max(1, math.ceil(span / resolution / _MAX_GRID_LINES))
    step = k * resolution
    kw = {"color": GRID_COLOR, "linewidth": 0.4, "zorder": 0}
    for t in step * np.arange(math.ceil(limits[0] / step), math.floor(limits[1] / step) + 1):
        ax.axvline(t, **kw)
    for t in step * np.arange(math.ceil(limits[2] / step), math.floor(limits[3] / step) + 1):
        ax.axhline(t, **kw)


def _in_place_turn(prim, xy: np.ndarray) -> float:
    """The turn a primitive makes in place before it moves (radians, signed), or 0."""
    if prim.kind == "turn_then_straight":
        return float(prim.turn or 0.0)
    if float(np.max(np.abs(xy))) <= 1e-12:  # a sampled turn in place (a nav2 or SBPL file's)
        return float(np.unwrap(np.concatenate([[0.0], prim.samples[:, 2]]))[-1])
    return 0.0


def _draw_bin(ax: Axes, pset: PrimitiveSet, b: int, placed: list[np.ndarray], limits, linewidth: float):
    from matplotlib.collections import LineCollection

    h = float(pset.bin_headings[b])
    lo, hi = int(pset.bin_starts[b]), int(pset.bin_starts[b + 1])
    half = 0.5 * (limits[1] - limits[0])
    if pset.resolution is not None:
        _draw_grid(ax, float(pset.resolution), limits)
    turns = [_in_place_turn(pset[k], placed[k]) for k in range(lo, hi)]
    sizes = sorted({round(abs(t), 9) for t in turns if t})
    forward, backward, ends = [], [], []
    for k, turn in zip(range(lo, hi), turns, strict=True):
        prim, xy = pset[k], placed[k]
        if turn:
            # an arrowed arc around the origin from the start heading; larger turns, larger arcs
            radius = (0.16 + 0.05 * sizes.index(round(abs(turn), 9))) * half
            theta = np.linspace(h, h + turn, max(8, int(abs(turn) / math.radians(3)) + 1))
            arc = radius * np.column_stack([np.cos(theta), np.sin(theta)])
            _turn_arrow(ax, arc, TURN_COLOR, linewidth, 6)
        if float(np.max(np.abs(xy))) > 1e-12:
            (backward if prim.direction < 0 else forward).append(xy)
            ends.append(xy[-1])
    if forward:
        ax.add_collection(LineCollection(forward, colors=PRIMITIVE_COLOR, linewidths=linewidth, zorder=3))
    if backward:
        ax.add_collection(
            LineCollection(backward, colors=REVERSE_COLOR, linewidths=linewidth, linestyles="--", zorder=3)
        )
    if ends:
        e = np.array(ends)
        ax.plot(e[:, 0], e[:, 1], "o", markersize=1.8, color="black", zorder=4, linestyle="none")
    _arrow(ax, (0.0, 0.0, h), 0.3 * half, "black", zorder=5, lw=1.0)
    ax.plot([0.0], [0.0], marker="o", markersize=3, color="black", zorder=5)
    ax.set_xlim(limits[0], limits[1])
    ax.set_ylim(limits[2], limits[3])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xticks([])
    ax.set_yticks([])
    label = (
        f"{b}: {math.degrees(h):.1f}\N{DEGREE SIGN} ({hi - lo})" if pset.heading_dependent else "fixed set"
    )
    ax.set_title(label, fontsize=7, pad=2)


def _layout(n_bins: int, ncols: int | None, panel_size: float | None) -> tuple[int, int, float]:
    if ncols is None:
        ncols = math.ceil(math.sqrt(n_bins))
    if int(ncols) < 1:
        raise ValueError(f"ncols must be at least 1, got {ncols!r}")
    ncols = min(int(ncols), n_bins)
    nrows = math.ceil(n_bins / ncols)
    if panel_size is None:
        panel_size = 4.0 if n_bins == 1 else 2.0
    if not (0.5 <= float(panel_size) <= 20.0):
        raise ValueError(f"panel_size must be from 0.5 to 20 inches, got {panel_size!r}")
    return ncols, nrows, float(panel_size)


def render_primitives_by_heading(
    pset: PrimitiveSet,
    *,
    ncols: int | None = None,
    panel_size: float | None = None,
    dpi: float = 100,
    title: str | None = None,
) -> Figure:
    """Build the heading-by-heading figure of ``pset``, without saving it.

    Each panel is one start-heading bin: its primitives drawn from the origin, placed at the
    bin's heading (the black arrow), forward ones solid, reverse ones dashed, turns in place as
    orange arcs, each end a dot; behind them the lattice grid, faint, when the set has a
    resolution. Every panel has the same scale. A fixed set is one panel in the robot's frame.

    Parameters
    ----------
    pset : PrimitiveSet
    ncols : int, optional
        Panels per row; default about the square root of the number of bins.
    panel_size : float, optional
        Side of one panel, inches (default 2, or 4 for a fixed set); the image is
        ``ncols * panel_size * dpi`` by ``rows * panel_size * dpi`` pixels.
    dpi : float
    title : str, optional
        Default: the set's name and its primitive count.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from mprrt.primitives import generate_lattice
    >>> fig = render_primitives_by_heading(generate_lattice("diff", 0.5, 0.05, 8))
    >>> sum(ax.axison for ax in fig.axes), fig.get_size_inches().tolist()  # 8 panels on a 3 x 3 grid
    (8, [6.0, 6.0])
    """
    pset = _check_set(pset)
    n_bins = pset.n_bins
    ncols, nrows, panel = _layout(n_bins, ncols, panel_size)
    fig = _new_figure((panel * ncols, panel * nrows), dpi)
    fig.set_layout_engine("constrained", h_pad=0.02, w_pad=0.02)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    placed = _placed(pset)
    limits = _limits(placed)
    linewidth = 1.1 if n_bins > 1 else 1.5
    for b, ax in enumerate(axes.flat):
        if b >= n_bins:
            ax.set_axis_off()
            continue
        _draw_bin(ax, pset, b, placed, limits, linewidth)
    if title is None:
        res = f", {pset.resolution:g} cells" if pset.resolution is not None else ""
        title = f"{pset.name}: {len(pset)} primitives, {n_bins} heading{'s' if n_bins > 1 else ''}{res}"
    fig.suptitle(title, fontsize=9 if n_bins > 1 else 10)
    return fig


def plot_primitives_by_heading(
    pset: PrimitiveSet,
    out: str | os.PathLike,
    *,
    ncols: int | None = None,
    panel_size: float | None = None,
    dpi: float = 100,
    title: str | None = None,
) -> FilePath:
    """Draw ``pset`` heading by heading (:func:`render_primitives_by_heading`) as a PNG.

    Parameters
    ----------
    pset : PrimitiveSet
    out : str or os.PathLike
        PNG file to write, atomically (a failed write leaves nothing); parent directories are
        created.
    ncols, panel_size, dpi, title
        As for :func:`render_primitives_by_heading`.

    Returns
    -------
    pathlib.Path
        ``out``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from mprrt.primitives import builtin_set
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "car1.png"
    >>> plot_primitives_by_heading(builtin_set("CAR1"), out).stat().st_size > 0
    True
    """
    fig = render_primitives_by_heading(pset, ncols=ncols, panel_size=panel_size, dpi=dpi, title=title)
    return _save_png(fig, out, dpi)
