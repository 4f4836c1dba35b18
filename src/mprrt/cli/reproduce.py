"""``mprrt reproduce``: run the paper's experiment grid and write a report."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path as FilePath

from ..errors import InvalidInputError
from .args import add_force_option, warnings_as_lines


def add_parser(sub) -> None:
    rep = sub.add_parser("reproduce", help="run the paper's experiment grid and write a report")
    rep.add_argument("--out", required=True, help="output directory")
    rep.add_argument(
        "--seeds", type=int, default=5, help="default-planner runs per configuration (default 5)"
    )
    rep.add_argument("--jobs", type=int, help="worker processes (default: every core; at most 4 per core)")
    rep.add_argument("--maps", help="comma-separated subset of maze_small,maze_large")
    rep.add_argument("--sets", help="comma-separated subset of the built-in sets")
    rep.add_argument("--no-animations", action="store_true", help="skip the animations")
    add_force_option(rep)


def run(args: argparse.Namespace) -> int:
    with warnings_as_lines():
        return _reproduce(args)


def _names(text: str | None, default: tuple[str, ...], option: str) -> tuple[str, ...]:
    if text is None:
        return default
    chosen = tuple(n.strip() for n in text.split(",") if n.strip())
    if not chosen:
        raise InvalidInputError(
            f"{option} {text!r} names nothing: give comma-separated names, e.g. {default[0]}"
        )
    return chosen


def _reproduce(args: argparse.Namespace) -> int:
    from ..bench import PAPER_MAPS, PAPER_SETS, reproduce

    report = reproduce(
        args.out,
        seeds=args.seeds,
        jobs=args.jobs,
        maps=_names(args.maps, PAPER_MAPS, "--maps"),
        sets=_names(args.sets, PAPER_SETS, "--sets"),
        animations=not args.no_animations,
        progress=sys.stderr.isatty(),
        command="mprrt " + shlex.join(args.argv),
    )
    n_conf = len(report["configurations"])
    failed = sum(bool(c["paper"]["errors"] or c["default"]["errors"]) for c in report["configurations"])
    print(
        f"reproduced {n_conf} configurations in {report['wall_time_s']:.0f} s"
        f"{f', {failed} with errors' if failed else ''} -> {FilePath(args.out) / 'REPORT.md'}"
    )
    return 0
