"""Shared fixtures. Figures render on the Agg backend; nothing needs a display."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest

import mprrt


@pytest.fixture(scope="session")
def maze_small() -> mprrt.World:
    return mprrt.load_map("maze_small")


@pytest.fixture(scope="session")
def maze_large() -> mprrt.World:
    return mprrt.load_map("maze_large")
