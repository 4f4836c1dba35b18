"""``mprrt validate``: check a path file against a map, independently of the planner."""

from __future__ import annotations

import argparse

from .args import add_map_options, given_map_options

EXIT_VALID, EXIT_INVALID = 0, 1


def add_parser(sub) -> None:
    val = sub.add_parser("validate", help="check a path file against a map, independently of the planner")
    val.add_argument("path_file", metavar="PATH.json")
    val.add_argument(
        "--map",
        required=True,
        help="the map the path was planned on (read with the options the file records, if it is the same)",
    )
    add_map_options(val)


def run(args: argparse.Namespace) -> int:
    from .. import validate_document
    from ..pathfile import path_file_world, read_path_file

    doc = read_path_file(args.path_file)
    world = path_file_world(doc, args.path_file, args.map, **given_map_options(args))
    report = validate_document(doc, world)
    if report.ok:
        print(f"valid: {args.path_file} reaches the goal, min clearance {report.min_clearance:.4f}")
        return EXIT_VALID
    # A path can fail at every sample: the first few problems locate it, the count does the rest.
    print(f"invalid: {args.path_file}: {report.summary(limit=5)}")
    return EXIT_INVALID
