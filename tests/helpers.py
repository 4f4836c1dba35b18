"""Helpers shared by the tests (importable because pytest puts tests/ on sys.path)."""

from __future__ import annotations

from pathlib import Path

import mprrt

PAPER_SETS = ["FIG1", "CAR1", "CAR2", "CAR3", "CAR4", "TURTLE1", "TURTLE2", "TURTLE3"]
SHARED = Path(__file__).resolve().parents[2] / "shared"
PAPER_DIR = SHARED / "paper"
FORMATS = SHARED / "formats"


def problem_for(world: mprrt.World, set_name: str, **kw) -> mprrt.Problem:
    """The map's default problem with a built-in set."""
    goal = kw.pop("goal", world.goal)
    return mprrt.Problem(world, mprrt.builtin_set(set_name), world.start, goal, **kw)
