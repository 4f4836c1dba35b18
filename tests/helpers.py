"""Helpers shared by the tests (importable because pytest puts tests/ on sys.path)."""

from __future__ import annotations

import copy
import os
import shutil
from pathlib import Path

import numpy as np

import mprrt
from mprrt.world import Wall, World

PAPER_SETS = ["FIG1", "CAR1", "CAR2", "CAR3", "CAR4", "TURTLE1", "TURTLE2", "TURTLE3"]
# Every file a test reads is in tests/data (a fresh clone has nothing beside the repository).
DATA = Path(__file__).parent / "data"
PAPER_DIR = DATA / "paper"


def coarse(prim: mprrt.MotionPrimitive, samples=None) -> mprrt.MotionPrimitive:
    """``prim`` with far fewer samples than any constructor makes: only its end, or ``samples``
    (local poses, its end last, on its motion).

    No constructor makes samples more than 0.1 apart (they are a path file's poses); these are
    for tests that a check follows the continuous motion, not the samples, as a buggy planner's
    primitive would test it. The step is the whole length, so a margin built on it stays certain.
    """
    out = copy.copy(prim)
    kept = np.array(prim.samples[-1:] if samples is None else samples, dtype=np.float64)
    kept.setflags(write=False)
    object.__setattr__(out, "samples", kept)
    object.__setattr__(out, "step", float(prim.length))
    return out


def problem_for(world: mprrt.World, set_name: str, **kw) -> mprrt.Problem:
    """The map's default problem with a built-in set."""
    goal = kw.pop("goal", world.goal)
    return mprrt.Problem(world, mprrt.builtin_set(set_name), world.start, goal, **kw)


def random_world(
    rng: np.random.Generator,
    *,
    wall_points: tuple[int, int] = (2, 4),
    half_width: tuple[float, float] = (0.02, 0.2),
    vertices: int = 3,
    size: tuple[float, float] = (0.3, 1.0),
) -> World:
    """A 12 x 12 room with four random thin walls and three random convex polygons."""
    walls = [
        Wall(rng.uniform(1, 11, (rng.integers(*wall_points), 2)), rng.uniform(*half_width)) for _ in range(4)
    ]
    polys = []
    for _ in range(3):
        c = rng.uniform(2, 10, 2)
        ang = np.sort(rng.uniform(0, 2 * np.pi, vertices))
        polys.append(c + rng.uniform(*size) * np.stack([np.cos(ang), np.sin(ang)], axis=1))
    return World([0, 12, 0, 12], walls, polys)


def plan_and_validate(problem: mprrt.Problem, planner: str = "rrt", **kw) -> mprrt.PlanResult:
    """Plan, and check any path found with the independent :func:`mprrt.validate`."""
    result = mprrt.plan(problem, planner, **kw)
    if result.found:
        report = mprrt.validate(result)
        assert report.ok, report.problems
        # A disc's clearance is its centre's; a footprint's, the body's own distance.
        assert report.min_clearance >= (problem.robot.radius if problem.robot.shape == "disc" else 0.0)
    return result


def private_cache(folder: Path) -> Path:
    """A copy at ``folder`` of the session's compiled-code cache (conftest.py), for a test that
    damages or empties a cache: the shared one stays whole for every other test and process."""
    shutil.copytree(os.environ["NUMBA_CACHE_DIR"], folder)
    return folder


class SteppingClock:
    """A planning clock that moves ``step`` seconds at each reading and never by itself.

    See :func:`stepping_clock`.
    """

    def __init__(self, step: float) -> None:
        self.step = step
        self.now = 0.0
        self.readings = 0

    def perf_counter(self) -> float:
        self.now += self.step
        self.readings += 1
        return self.now


def stepping_clock(monkeypatch, rate: int = 25_600) -> SteppingClock:
    """Make the planners' clock count iterations: a machine doing ``rate`` iterations a second.

    A :class:`SteppingClock` of 10 ms a reading replaces ``time`` in the modules whose clock
    decides when a run stops (the run loop, the lattice's rounds and the lattice seed; they read
    only ``time.perf_counter``). The run loop reads the clock before its first kernel call and
    after each one, and sizes each call to 10 ms of work by the last one's rate: so every call
    runs ``rate / 100`` iterations (the first call's size, set here too), and a time limit of
    ``T`` seconds is about ``rate * T`` iterations on any machine, however slow or busy.
    """
    from mprrt.planning import run

    clock = SteppingClock(run._CHUNK_SECONDS)
    for module in ("base", "run", "lattice", "seeding"):
        monkeypatch.setattr(f"mprrt.planning.{module}.time", clock)
    monkeypatch.setattr(run, "_FIRST_CHUNK", int(rate * run._CHUNK_SECONDS))
    return clock
