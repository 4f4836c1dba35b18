"""Maze problems the benchmarks share: seeded perfect mazes, and the MovingAI maze's scenarios.

- :func:`perfect_maze`: a square of square cells with one path between any two cells (a
  seeded depth-first carve), walls as thin segments, start and goal in opposite corner cells.
- :func:`movingai_maze_scenarios` and :func:`movingai_maze_problems`: ``maze512-32-9.map``
  (MovingAI, 512 x 512 cells) at 0.25 m a cell, a 128 m maze, with its scenarios of bucket 80
  and above whose start and goal hold the robot (a disc of 0.5 m by default).

Not a script: imported by the benchmarks as ``from mazes import ...`` (they run as
``python benchmarks/x.py``, which puts this folder on ``sys.path``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import mprrt
from mprrt import Problem, Robot, load_map
from mprrt.primitives import PrimitiveSet
from mprrt.world import Scenario, Wall, World
from mprrt.world.movingai import load_scenarios

ROOT = Path(__file__).resolve().parents[1]
MAZE = ROOT / "tests" / "data" / "maps" / "maze512-32-9.map"
MAZE_CELL = 0.25  # metres a grid cell: 512 cells make a 128 m maze
MAZE_BUCKET = 80  # the long scenarios only


def perfect_maze(size_m: float, seed: int = 0, cell: float = 4.0, half_width: float = 0.1) -> World:
    """A perfect maze of ``cell``-metre cells filling a square about ``size_m`` across.

    Parameters
    ----------
    size_m : float
        Side of the square, metres; rounded to a whole number of cells.
    seed : int
        Seeds the carve: each seed is a different maze.
    cell : float
        Corridor width, metres. 4 leaves CAR1 (turning radius 1, robot radius 0.5) room to turn
        round.
    half_width : float
        Half the thickness of the walls.

    Returns
    -------
    World
        Named ``maze<side>``, with ``start`` at the centre of the corner cell (0, 0), heading
        into its opening, and ``goal`` at the centre of the opposite corner cell.
    """
    n = round(size_m / cell)
    rng = np.random.default_rng(seed)
    # east[i, j]: wall between (i, j) and (i + 1, j); north[i, j]: between (i, j) and (i, j + 1).
    east = np.ones((n, n), dtype=bool)
    north = np.ones((n, n), dtype=bool)
    seen = np.zeros((n, n), dtype=bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    while stack:
        i, j = stack[-1]
        options = [(i + di, j + dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
                   if 0 <= i + di < n and 0 <= j + dj < n and not seen[i + di, j + dj]]  # fmt: skip
        if not options:
            stack.pop()
            continue
        a, b = options[rng.integers(len(options))]
        if a != i:
            east[min(a, i), j] = False
        else:
            north[i, min(b, j)] = False
        seen[a, b] = True
        stack.append((a, b))
    side = n * cell
    walls = [Wall([[0, 0], [side, 0], [side, side], [0, side], [0, 0]], half_width)]
    for i in range(n):
        for j in range(n):
            x, y = i * cell, j * cell
            if east[i, j] and i < n - 1:
                walls.append(Wall([[x + cell, y], [x + cell, y + cell]], half_width))
            if north[i, j] and j < n - 1:
                walls.append(Wall([[x, y + cell], [x + cell, y + cell]], half_width))
    centre = cell / 2
    heading = 0.0 if not east[0, 0] else np.pi / 2  # face the start cell's opening
    return World([0, side, 0, side], walls, name=f"maze{int(side)}", start=[centre, centre, heading],
                 goal=[side - centre, side - centre])  # fmt: skip


def movingai_maze_scenarios(
    world: World, pset: PrimitiveSet, robot: Robot, count: int
) -> tuple[list[tuple[int, Scenario, Problem]], int]:
    """The first ``count`` scenarios of bucket 80 and above on ``world`` (the MovingAI maze,
    loaded) whose start and goal cells hold ``robot``, in file order.

    Returns
    -------
    (list of (int, Scenario, Problem), int)
        Each scenario's line index in the ``.scen`` file, the scenario and its problem; and how
        many of bucket 80 and above were skipped before the last one taken (a cell by a wall).
        A scenario's start has no heading: the planners start at any heading they choose.
    """
    taken, skipped = [], 0
    for k, sc in enumerate(load_scenarios(MAZE.with_name(MAZE.name + ".scen"))):
        if len(taken) == count:
            break
        if sc.bucket < MAZE_BUCKET:
            continue
        problem = Problem(world, pset, sc.start_point(world), sc.goal_point(world), robot=robot)
        if problem.check()[0] is not None:  # a cell by a wall: the robot does not fit there
            skipped += 1
            continue
        taken.append((k, sc, problem))
    return taken, skipped


def load_movingai_maze() -> World:
    """The MovingAI maze at :data:`MAZE_CELL` metres a cell."""
    return load_map(MAZE, resolution=MAZE_CELL)


def movingai_maze_problems(
    count: int = 10,
    pset: PrimitiveSet | None = None,
    robot: Robot | None = None,
    world: World | None = None,
) -> list[tuple[str, Problem]]:
    """``count`` problems on the MovingAI maze (see :func:`movingai_maze_scenarios`), labelled
    ``scen <line>``; CAR1 and a disc of 0.5 m unless ``pset`` and ``robot`` are given. They share
    one world, ``world`` (from :func:`load_movingai_maze`) or one loaded afresh, so its collision
    index is built once for all of them: while checking their start and goal, unless built before."""
    world = load_movingai_maze() if world is None else world
    pset = mprrt.builtin_set("CAR1") if pset is None else pset
    robot = Robot.disc(mprrt.robot.DEFAULT_ROBOT_RADIUS) if robot is None else robot
    taken, _ = movingai_maze_scenarios(world, pset, robot, count)
    return [(f"scen {k}", problem) for k, _, problem in taken]
