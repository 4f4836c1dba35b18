"""Animations: the robot driving a path, and the search tree growing, as GIF or MP4.

Matplotlib, Pillow and tqdm are imported inside the functions only, so importing this package
never loads them. The world, robot, start and goal come from the planning result
(``result.problem``); a bare :class:`~mprrt.Path` read from a path file is animated with an
explicit ``world`` and ``robot``.

Modules:

- :mod:`.path`: the robot driving a path (:func:`animate_path`, :func:`render_path_animation`).
- :mod:`.growth`: the tree growing (:func:`animate_growth`, :func:`render_growth_animation`).
- :mod:`.timing`: where the robot is in each frame (:func:`path_frame_poses`).
- :mod:`.robot`: the robot's body and heading arrow, drawn from :meth:`mprrt.Robot.outline`.
- :mod:`.canvas`: the layout, colours and pixel mapping both animations share.
- :mod:`.encoders`: the GIF and MP4 sinks behind one protocol, and the loop that feeds them.
- :mod:`.checks`: argument checks, all made before anything is rendered or written.
"""

from .canvas import GROWTH_TREE_COLOR
from .growth import GrowthAnimation, animate_growth, render_growth_animation
from .path import PathAnimation, animate_path, render_path_animation
from .robot import ROBOT_COLOR, ROBOT_EDGE_COLOR, ROBOT_HEADING_COLOR
from .timing import path_frame_poses

__all__ = [
    "GROWTH_TREE_COLOR",
    "ROBOT_COLOR",
    "ROBOT_EDGE_COLOR",
    "ROBOT_HEADING_COLOR",
    "GrowthAnimation",
    "PathAnimation",
    "animate_growth",
    "animate_path",
    "path_frame_poses",
    "render_growth_animation",
    "render_path_animation",
]
