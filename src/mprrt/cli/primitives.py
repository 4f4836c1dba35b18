"""``mprrt primitives``: list the built-in sets, draw a set, or generate a lattice set."""

from __future__ import annotations

import argparse
from pathlib import Path as FilePath

from ..errors import InvalidInputError
from .args import ArgumentParser, add_force_option

_PRIMITIVE_SUFFIXES = {".json": "nav2 JSON", ".mprim": "SBPL .mprim", ".yaml": "YAML", ".yml": "YAML"}


def add_parser(sub) -> None:
    prims = sub.add_parser("primitives", help="list, generate or draw primitive sets")
    psub = prims.add_subparsers(dest="action", required=True, parser_class=ArgumentParser)
    psub.add_parser("list", help="list the built-in sets")
    show = psub.add_parser("show", help="draw a set to a PNG, one panel per start heading")
    show.add_argument(
        "spec", metavar="NAME|FILE", help="built-in set name or a .yaml, nav2 .json or SBPL .mprim file"
    )
    show.add_argument("--out", required=True, help="output PNG")
    add_force_option(show)
    _generate_parser(psub)


def _generate_parser(psub) -> None:
    from ..primitives.lattice_generator import MAX_HEADINGS, MODELS

    gen = psub.add_parser(
        "generate", help="generate lattice primitives for a robot (every motion ends on a cell)"
    )
    gen.add_argument(
        "--model",
        required=True,
        choices=list(MODELS),
        help="ackermann: forward straights and arcs; diff: also turns in place; omni: also slides",
    )
    gen.add_argument("--turning-radius", required=True, type=float, help="smallest arc radius, map units")
    gen.add_argument("--resolution", required=True, type=float, help="lattice cell size (the costmap's)")
    gen.add_argument(
        "--headings",
        type=int,
        default=16,
        help=f"number of start headings, a multiple of 4 up to {MAX_HEADINGS} (default 16)",
    )
    gen.add_argument("--reverse", action="store_true", help="also drive every moving primitive in reverse")
    gen.add_argument(
        "--in-place",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="turns in place to the neighbouring headings (default: diff and omni yes, ackermann no)",
    )
    gen.add_argument(
        "--straight-length", type=float, help="least length of a straight (default: radius * 2 pi / headings)"
    )
    gen.add_argument("--name", help="the set's name (default from the model and its numbers)")
    gen.add_argument(
        "--out", required=True, help="output file: .json (nav2), .mprim (SBPL) or .yaml (mprrt's own)"
    )
    add_force_option(gen)


def run(args: argparse.Namespace) -> int:
    from ..primitives import BUILTIN_SETS, resolve_primitive_set

    if args.action == "list":
        for name, (description, factory) in BUILTIN_SETS.items():
            print(f"{name:8s} {len(factory()):2d} primitives  {description}")
        return 0
    if args.action == "generate":
        return _generate(args)
    pset = resolve_primitive_set(args.spec)
    from ..viz.primitives_figure import plot_primitives_by_heading

    written = plot_primitives_by_heading(pset, args.out)
    print(f"{pset.name}: {len(pset)} primitives, {_per_heading(pset)} -> {written}")
    return 0


def _per_heading(pset) -> str:
    """How many primitives each start heading has, in a few words."""
    if not pset.heading_dependent:
        return "a fixed set (all at every heading)"
    sizes = (pset.bin_starts[1:] - pset.bin_starts[:-1]).tolist()
    if len(set(sizes)) == 1:
        return f"{pset.n_bins} headings, {sizes[0]} each"
    return f"{pset.n_bins} headings, per heading {' '.join(str(n) for n in sizes)}"


def _generate(args: argparse.Namespace) -> int:
    from ..outputs import check_writable
    from ..primitives import generate_lattice, save_primitive_set, turning_radii

    fmt = _PRIMITIVE_SUFFIXES.get(FilePath(args.out).suffix.lower())
    if fmt is None:
        raise InvalidInputError(
            f"--out {args.out!r}: cannot tell the format from the suffix: end the file in .json (nav2), "
            ".mprim (SBPL) or .yaml (mprrt's own)"
        )
    check_writable(args.out)  # before the work: a bad output fails at once
    pset = generate_lattice(
        args.model,
        args.turning_radius,
        args.resolution,
        args.headings,
        reverse=args.reverse,
        in_place=args.in_place,
        name=args.name,
        straight_length=args.straight_length,
    )
    save_primitive_set(pset, args.out)
    radii = turning_radii(pset)
    arcs = radii[(radii > 0) & (radii < float("inf"))]
    tightest = f"min radius {float(arcs.min()):.4g}" if len(arcs) else "no arcs"
    print(f"{pset.name}: {len(pset)} primitives, {_per_heading(pset)}, {tightest} ({fmt}) -> {args.out}")
    return 0
