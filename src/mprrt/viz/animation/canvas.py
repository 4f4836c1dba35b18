"""What both animations share on their one Agg canvas: the layout, the colours, the pixel mapping.

Frames are rendered by blitting: the static picture is drawn once, then each frame draws only
what moves (or what is new) over it, so ``canvas.draw()`` runs once per animation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ..figures import (
    GOAL_COLOR,
    OBSTACLE_COLOR,
    PATH_COLOR,
    START_COLOR,
    TREE_COLOR,
    _new_figure,
    draw_world,
)
from .robot import ROBOT_EDGE_COLOR, ROBOT_HEADING_COLOR

if TYPE_CHECKING:  # pragma: no cover - typing only
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ...world import World

__all__ = ["GROWTH_TREE_COLOR", "KEY_COLOURS", "map_axes", "pixel_mapper", "rgb"]

#: Tree edges in growth animations (darker than the figures' tree: the tree is the subject).
GROWTH_TREE_COLOR = "#7f8fa6"

#: Colours every GIF palette holds exactly.
KEY_COLOURS = (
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

_AXES_RECT = (0.08, 0.06, 0.88, 0.86)


def map_axes(world: World, size: tuple[float, float], dpi: float) -> tuple[Figure, Axes]:
    """A new figure of ``size`` inches at ``dpi`` with one axes showing ``world``."""
    fig = _new_figure(size, dpi)
    ax = fig.add_axes(_AXES_RECT)
    draw_world(ax, world)
    ax.tick_params(labelsize=7, length=2.5, pad=2)
    return fig, ax


def pixel_mapper(ax: Axes, height: int) -> Callable:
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


def rgb(rgba: np.ndarray) -> np.ndarray:
    """An RGB copy of an (H, W, 4) canvas buffer."""
    return rgba[..., :3].copy()
