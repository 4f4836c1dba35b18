"""``mprrt maps``: list the built-in maps, draw a map, convert one to YAML, or export one."""

from __future__ import annotations

import argparse
import os
from pathlib import Path as FilePath

from ..errors import InvalidInputError
from .args import MAP_HELP, ArgumentParser, add_force_option, add_map_options, load_given_map

_MAP_SUFFIXES = {".txt": "txt", ".yaml": "yaml", ".yml": "yaml"}


def add_parser(sub) -> None:
    maps = sub.add_parser("maps", help="list, export, draw or convert maps")
    msub = maps.add_subparsers(dest="action", required=True, parser_class=ArgumentParser)
    msub.add_parser("list", help="list the built-in maps")
    mshow = msub.add_parser("show", help="draw any readable map to a PNG")
    mshow.add_argument("map", metavar="MAP", help=MAP_HELP)
    mshow.add_argument("--out", required=True, help="output PNG")
    add_map_options(mshow)
    add_force_option(mshow)
    convert = msub.add_parser(
        "convert", help="write any readable map in mprrt's YAML format (a grid as a PNG beside it)"
    )
    convert.add_argument("map", metavar="MAP", help=MAP_HELP)
    convert.add_argument("--out", required=True, help="output .yaml (a grid goes to a .png of the same name)")
    add_map_options(convert)
    add_force_option(convert)
    export = msub.add_parser("export", help="write a map to a file (a .txt vertex file or YAML)")
    export.add_argument("name", metavar="NAME", help="built-in map name (see maps list)")
    export.add_argument("--out", required=True, help="output file")
    export.add_argument(
        "--format",
        choices=["txt", "yaml"],
        help="txt: the paper's vertex list (one closed wall only); yaml: the full map "
        "(default: from the --out suffix, .txt, .yaml or .yml)",
    )
    add_force_option(export)


def run(args: argparse.Namespace) -> int:
    action = {"show": _show, "convert": _convert, "export": _export}.get(args.action, _list)
    return action(args)


def _describe_map(world) -> str:
    """What a map holds, in a few words: its grid, walls and polygons."""
    parts = []
    if world.grid is not None:
        ny, nx = world.grid.shape
        occupied = int(world.grid.occupied.sum())
        parts.append(f"grid {nx} x {ny} cells of {world.grid.resolution:g}, {occupied} occupied")
    if world.walls or world.grid is None:
        parts.append(f"{len(world.walls)} wall(s)")
    if world.polygons or world.grid is None:
        parts.append(f"{len(world.polygons)} polygon(s)")
    return ", ".join(parts)


def _show(args: argparse.Namespace) -> int:
    world = load_given_map(args.map, args)
    from ..viz import plot_map

    written = plot_map(world, args.out)
    print(f"{world.name}: {_describe_map(world)} -> {written}")
    return 0


def _convert(args: argparse.Namespace) -> int:
    from .. import save_map

    if _MAP_SUFFIXES.get(FilePath(args.out).suffix.lower()) != "yaml":
        raise InvalidInputError(
            f"--out {args.out!r}: maps convert writes YAML: end the file in .yaml or .yml"
        )
    world = load_given_map(args.map, args)
    if world.grid is not None:
        _claim_own_image(FilePath(args.out))
    written = save_map(world, args.out)
    image = f", {written.with_suffix('.png')}" if world.grid is not None else ""
    print(f"{world.name}: {_describe_map(world)} -> {written}{image}")
    return 0


def _export(args: argparse.Namespace) -> int:
    from ..world import BUILTIN_MAPS, load_map, save_map, save_vertex_file

    fmt = args.format or _MAP_SUFFIXES.get(FilePath(args.out).suffix.lower())
    if fmt is None:
        raise InvalidInputError(
            f"--out {args.out!r}: cannot tell the format from the suffix: "
            "give --format txt or --format yaml, or end the file in .txt, .yaml or .yml"
        )
    if args.name not in BUILTIN_MAPS:
        raise InvalidInputError(f"unknown map {args.name!r}: the built-in maps are {', '.join(BUILTIN_MAPS)}")
    world = load_map(args.name)
    if fmt == "txt":
        written = save_vertex_file(world, args.out)
        # The vertex format has no half-width, so say which one gives back the same map.
        hw = world.walls[0].half_width
        n = len(world.walls[0].points) - 1
        print(f"{world.name}: 1 wall, {n} vertices -> {written} (plan on it with --wall-half-width {hw!r})")
    else:
        save_map(world, args.out)
        print(f"{world.name}: {len(world.walls)} wall(s), {len(world.polygons)} polygon(s) -> {args.out}")
    return 0


def _list(args: argparse.Namespace) -> int:
    from ..world import BUILTIN_MAPS, load_map

    for name, description in BUILTIN_MAPS.items():
        w = load_map(name)
        print(
            f"{name:11s} bounds {w.bounds.tolist()}  start {w.start.round(3).tolist()}  goal "
            f"{w.goal.round(3).tolist()}  {description}"
        )
    return 0


def _claim_own_image(out: FilePath) -> None:
    """Let ``maps convert`` replace the image beside ``--out`` when it is the one the YAML being
    replaced names (a map converted there before); any other existing image is refused."""
    from ..outputs import name_output
    from ..world.maps import own_grid_image

    image = out.with_suffix(".png")
    own = own_grid_image(out)
    if own is not None and os.path.abspath(own) == os.path.abspath(image):
        name_output(image)
