"""Figures of worlds, plans and primitive sets (matplotlib is imported only when drawing)."""

from .figures import (
    PATH_COLOR,
    draw_primitive_set,
    draw_world,
    plot_plan,
    plot_primitive_set,
    plot_primitive_sets,
    render_plan,
    render_primitive_sets,
)

__all__ = [
    "PATH_COLOR",
    "draw_primitive_set",
    "draw_world",
    "plot_plan",
    "plot_primitive_set",
    "plot_primitive_sets",
    "render_plan",
    "render_primitive_sets",
]
