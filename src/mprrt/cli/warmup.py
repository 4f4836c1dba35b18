"""``mprrt warmup``: compile the planning core now (it is cached for later runs)."""

from __future__ import annotations

import argparse


def add_parser(sub) -> None:
    sub.add_parser("warmup", help="compile the planning core now (it is cached for later runs)")


def run(args: argparse.Namespace) -> int:
    from .. import warmup

    seconds = warmup()
    print(f"planning core ready ({seconds:.1f} s to compile or load from the cache)")
    return 0
