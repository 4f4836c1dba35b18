"""Worlds (bounds, walls, polygons), map files and the built-in mazes."""

from .maps import BUILTIN_MAPS, load_map, load_vertex_file, map_from_dict, save_map, save_vertex_file
from .world import Wall, World

__all__ = [
    "BUILTIN_MAPS",
    "Wall",
    "World",
    "load_map",
    "load_vertex_file",
    "map_from_dict",
    "save_map",
    "save_vertex_file",
]
