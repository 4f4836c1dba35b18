"""``mprrt animate``: the robot driving a path file, as a GIF or an MP4."""

from __future__ import annotations

import argparse

from .args import (
    add_animation_options,
    add_force_option,
    add_map_options,
    animation_kwargs,
    given_map_options,
)


def add_parser(sub) -> None:
    an = sub.add_parser("animate", help="animate the robot driving a path file")
    an.add_argument("path_file", metavar="PATH.json")
    an.add_argument("--out", required=True, help="output .gif (or .mp4, with ffmpeg on the PATH)")
    an.add_argument("--map", help="the map the path was planned on (default: the file's 'map')")
    add_map_options(an)
    add_animation_options(an)
    add_force_option(an)


def run(args: argparse.Namespace) -> int:
    from ..pathfile import path_file_world, plan_from_document, read_path_file
    from ..viz import animate_path

    doc = read_path_file(args.path_file)
    world = path_file_world(doc, args.path_file, args.map, **given_map_options(args))
    result = plan_from_document(doc, world, args.path_file, hint="nothing to animate")
    written = animate_path(result, args.out, **animation_kwargs(args))
    print(f"animated {len(result.path)} primitives -> {written}")
    return 0
