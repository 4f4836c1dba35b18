"""Worlds (bounds, walls, polygons, occupancy grids), map files and the built-in mazes."""

from .maps import BUILTIN_MAPS, load_map, load_vertex_file, map_from_dict, save_map, save_vertex_file
from .movingai import Scenario, cell_centre, load_movingai_map, load_scenarios
from .occupancy import MAX_GRID_CELLS, OccupancyGrid
from .ros_map import classify_pixels, load_ros_map
from .world import Wall, World

__all__ = [
    "BUILTIN_MAPS",
    "MAX_GRID_CELLS",
    "OccupancyGrid",
    "Scenario",
    "Wall",
    "World",
    "cell_centre",
    "classify_pixels",
    "load_map",
    "load_movingai_map",
    "load_ros_map",
    "load_scenarios",
    "load_vertex_file",
    "map_from_dict",
    "save_map",
    "save_vertex_file",
]
