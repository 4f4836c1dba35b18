"""Shared fixtures. Figures render on the Agg backend; nothing needs a display."""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile

os.environ.setdefault("MPLBACKEND", "Agg")
# A fresh numba cache for every test session (subprocesses inherit it): no test may depend on
# what an earlier run compiled.
os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="mprrt-numba-test-")
atexit.register(shutil.rmtree, os.environ["NUMBA_CACHE_DIR"], ignore_errors=True)

import pytest  # noqa: E402  (after the environment is set)

import mprrt  # noqa: E402


@pytest.fixture(scope="session")
def maze_small() -> mprrt.World:
    return mprrt.load_map("maze_small")


@pytest.fixture(scope="session")
def maze_large() -> mprrt.World:
    return mprrt.load_map("maze_large")
