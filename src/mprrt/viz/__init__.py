"""Figures and animations of worlds, plans and primitive sets (matplotlib is imported only when drawing).

Everything that draws a planning result takes it whole, a fresh plan (:func:`mprrt.plan`) or one
read from a path file (:func:`mprrt.load_plan`), and the world, the robot, the start and the goal
from it (``result.problem``): none of them can be given a different robot by mistake.

Modules: ``figures`` (what every drawing shares), ``plan_figure``, ``map_figure``,
``primitive_sets``, ``primitives_figure`` (a set per start heading), ``cost`` (cost over time),
``animation`` (the robot driving a path, the tree growing).
"""

from .animation import (
    GrowthAnimation,
    PathAnimation,
    animate_growth,
    animate_path,
    path_frame_poses,
    render_growth_animation,
    render_path_animation,
)
from .cost import plot_cost_traces, render_cost_traces
from .figures import PATH_COLOR, draw_world
from .map_figure import plot_map, render_map
from .plan_figure import plot_plan, render_plan
from .primitive_sets import draw_primitive_set, plot_primitive_set, plot_primitive_sets, render_primitive_sets

__all__ = [
    "PATH_COLOR",
    "GrowthAnimation",
    "PathAnimation",
    "animate_growth",
    "animate_path",
    "draw_primitive_set",
    "draw_world",
    "path_frame_poses",
    "plot_cost_traces",
    "plot_map",
    "plot_plan",
    "plot_primitive_set",
    "plot_primitive_sets",
    "render_cost_traces",
    "render_growth_animation",
    "render_map",
    "render_path_animation",
    "render_plan",
    "render_primitive_sets",
]
