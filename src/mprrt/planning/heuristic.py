"""A lower bound of the cost to go: the obstacle-aware 2-D distance to the goal, times the least
cost per unit length of the primitive set, computed from the goal only as far as it is asked for.

The lattice search uses it as its A* heuristic, and the anytime planners prune with it (a node
whose cost plus this bound is no better than the best path found cannot lead to a better one).

Why it is a lower bound, with ``h`` the grid's cell, ``hd = h / sqrt(2)`` its half-diagonal and
``r`` the robot's inscribed radius (a position of the robot has clearance at least ``r``):

1. Let ``Omega`` be the union of the closed cells whose centre has clearance at least
   ``r - hd``. Every position of the robot lies in such a cell, so the shortest path the robot
   could drive from ``x`` to the goal region, of length ``L``, lies in ``Omega``.
2. A shortest path in ``Omega`` (a union of grid squares) between two grid corners is a
   polyline whose bends are corners of ``Omega``, so each of its pieces joins two grid corners.
3. The search graph joins grid corners by 16 moves: the 8 neighbours and the 8 knight's moves
   (2, 1), each as long as it is. A piece ``w`` lies in the cone of two neighbouring moves
   ``m1, m2`` (their determinant is 1), so ``w = a m1 + b m2`` for whole ``a, b >= 0``, and
   the staircase of those moves that keeps ``0 <= b i - a j < a + b`` stays within
   ``RHO * h`` of the piece (``RHO = 1 / cos(atan(1/2))``, as ``|m| >= 1`` and the two moves
   are at most ``atan(1/2)`` apart). Its length is at most ``STRETCH * |w|``, with
   ``STRETCH = 1 / cos(atan(1/2) / 2)``, the most the move lengths overstate a direction
   between two neighbouring moves.
4. Points within ``RHO * h`` of ``Omega`` have clearance at least ``r - 2 hd - RHO h``, and the
   centres of their cells at least ``r - 3 hd - RHO h`` (the test margin). A move may be taken
   when every cell it crosses (both cells beside it, for a move along a cell edge) has its
   centre clear by that margin, so every move of every staircase above may be taken.
5. From ``x`` to a corner of its cell and from the path's end to a corner of the end's cell
   are each at most ``sqrt(2) h``, and every corner within the goal tolerance plus
   ``sqrt(2) h`` of the goal is a source. So the graph distance ``d`` of any corner of ``x``'s
   cell is at most ``STRETCH * (L + 2 sqrt(2) h)``, and ``L >= d / STRETCH - 2 sqrt(2) h``.

Where no corner of a cell is joined to a source, no free motion reaches the goal and the bound
is ``inf``. The distances are exact graph distances, whatever order the cells are asked for in,
so planning stays deterministic; the search is resumed, not restarted, by later questions and
later plans to the same goal.

Compared with an 8-connected grid (which must divide by ``1 / cos(22.5 deg)``, 8 % off along
the diagonals), the 16 moves are within 2.75 % in every direction. On the 128 m MovingAI maze
with CAR1 the bound at a start rose from 75.5 to 77.3 (the cheapest path costs 83.25) and the
lattice search expanded about 10 % fewer states.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .problem import Problem

__all__ = ["DEFAULT_HEURISTIC_CELL", "RHO", "STRETCH", "DistanceHeuristic"]

#: Cell size of the cost-to-go bound that :meth:`Problem.prepare` builds: the planners' default.
#: It is the largest cell: a robot of inscribed radius under 1 m gets a quarter of its radius
#: (:class:`DistanceHeuristic`), 0.125 m for the default robot.
DEFAULT_HEURISTIC_CELL = 0.25

#: The most the 16 corner moves overstate a straight distance: ``1 / cos(atan(1/2) / 2)``.
STRETCH = 1.0 / math.cos(math.atan(0.5) / 2.0)
#: How far, in cells, a staircase of two neighbouring moves strays from the straight piece it
#: follows: ``1 / cos(atan(1/2))``.
RHO = 1.0 / math.cos(math.atan(0.5))

# The most cells the grid may have (a coarser cell is used past it): about 26 bytes a cell, so
# at most 420 MB, for a 500 m square map at the default robot's 0.125 m.
_MAX_CELLS = 16_000_000
# The finest cell a small robot gets, in metres.
_MIN_CELL = 0.02


def _moves() -> tuple[np.ndarray, np.ndarray]:
    """The 16 corner moves ``[dx, dy, c1x, c1y, c2x, c2y]`` (the cells each crosses, as offsets
    from the move's start corner; the same cell twice when it crosses one) and their lengths in
    cells. Cell ``(i, j)`` has corners ``(i, j)`` and ``(i + 1, j + 1)``."""
    steps = [(1, 0), (2, 1), (1, 1), (1, 2), (0, 1), (-1, 2), (-1, 1), (-2, 1),
             (-1, 0), (-2, -1), (-1, -1), (-1, -2), (0, -1), (1, -2), (1, -1), (2, -1)]  # fmt: skip
    rows = []
    for dx, dy in steps:
        if dy == 0:  # along a cell edge: the cells on both sides
            c = min(dx, 0)
            cells = [(c, 0), (c, -1)]
        elif dx == 0:
            c = min(dy, 0)
            cells = [(0, c), (-1, c)]
        else:  # the cells holding the midpoints of the move's pieces between grid lines
            ts = sorted({0.0, 1.0, *(k / abs(dx) for k in range(1, abs(dx))),
                         *(k / abs(dy) for k in range(1, abs(dy)))})  # fmt: skip
            cells = []
            for t0, t1 in itertools.pairwise(ts):
                t = 0.5 * (t0 + t1)
                cell = (math.floor(t * dx), math.floor(t * dy))
                if cell not in cells:
                    cells.append(cell)
            cells = (cells * 2)[:2]
        rows.append([dx, dy, *cells[0], *cells[1]])
    moves = np.array(rows, dtype=np.int64)
    return moves, np.hypot(moves[:, 0], moves[:, 1]).astype(np.float64)


_MOVES, _MOVE_CELLS = _moves()


@dataclass(frozen=True, eq=False)
class DistanceHeuristic:
    """Cost-to-go lower bounds on a grid over the map, computed on demand (see the module).

    Built by :meth:`of`. The bound of a cell is

    ``least_cost_per_length * max(0, d / STRETCH - 2 sqrt(2) cell)``

    with ``d`` the least 16-move distance of the cell's corners from the goal's. A query for a
    cell not yet reached resumes the Dijkstra from the goal until it is; cells that nothing
    joins to the goal hold ``inf``: no motion from there can reach it.

    Attributes
    ----------
    struct : mprrt._core.structs.CostToGo
        The bound and the search's state, as the kernels take them.
    least_cost_per_length : float
    margin : float
        The clearance a crossed cell's centre needs (``r - 3 hd - RHO h``, above).
    """

    struct: object
    least_cost_per_length: float
    margin: float

    @property
    def meta(self) -> np.ndarray:
        """``[x0, y0, cell, nx, ny, stretch, offset, cost_per_length]`` (slots ``GRID_*`` and
        ``CTG_*`` of :mod:`mprrt._core.layout`)."""
        return self.struct.meta

    @property
    def cell(self) -> float:
        """The grid's cell size, in metres."""
        from .._core.layout import GRID_CELL

        return float(self.struct.meta[GRID_CELL])

    @property
    def settled(self) -> int:
        """Corners the search from the goal has settled so far."""
        from .._core.layout import CTG_SETTLED

        return int(self.struct.counters[CTG_SETTLED])

    @property
    def size(self) -> int:
        """Corners of the grid."""
        return int(self.struct.dist.shape[0])

    @classmethod
    def of(cls, problem: Problem, cell: float = DEFAULT_HEURISTIC_CELL) -> DistanceHeuristic:
        """The heuristic for ``problem`` on a grid of at most ``cell`` (a quarter of the robot's
        inscribed radius when that is smaller), kept in the world's bounded cache
        (:attr:`World.heuristics`) by cell, robot, goal and primitive costs, so that plans to
        the same goal reuse what earlier ones computed.

        On a map so large that the grid would pass 16 million cells, the cells are made larger.
        """
        goal, pset = problem.goal, problem.primitives
        key = (float(cell), problem.robot, tuple(goal.position), goal.tolerance, tuple(problem.costs),
               tuple(pset.lengths))  # fmt: skip
        return problem.world.heuristics.get_or_build(key, lambda: cls._build(problem, float(cell)))

    @classmethod
    def _build(cls, problem: Problem, cell: float) -> DistanceHeuristic:
        from .._core import layout as L
        from .._core.structs import CostToGo

        world, goal, pset = problem.world, problem.goal, problem.primitives
        xmin, xmax, ymin, ymax = (float(b) for b in world.bounds)
        # Any cell size gives a valid bound, but walls block it only when the test margin is
        # a good part of a cell: a robot whose inscribed radius is under 4 cells gets cells of
        # a quarter of it (leaving a margin of 0.76 cell; the default robot's 0.125 m), down
        # to _MIN_CELL (a robot smaller still keeps the cell asked for, and gets the free-space
        # distance), and a huge map coarser ones, not a huge grid.
        radius = problem.robot.inscribed_radius
        if _MIN_CELL <= radius / 4.0 < cell:
            cell = radius / 4.0
        cell = max(float(cell), math.sqrt((xmax - xmin) * (ymax - ymin) / _MAX_CELLS))
        nx = max(1, math.ceil((xmax - xmin) / cell))
        ny = max(1, math.ceil((ymax - ymin) / cell))
        half_diag = 0.5 * math.sqrt(2.0) * cell
        # The crossed cells' test, at the inscribed radius less 3 hd + RHO h, and 1e-9 less: the
        # clearance test rounds only ever towards blocking, and must not block a cell the proof
        # needs to pass. Each cell is asked once: an index of the planner's coarser cells builds
        # several times faster on a map of many walls than one of cells as small as this margin.
        slack = 3.0 * half_diag + RHO * cell + 1e-9
        index = problem.checker.inscribed_index(slack, min_cell=problem.checker.index.cell)
        ctest = np.zeros((ny, nx), dtype=np.int8)
        if index is not None:
            grid = index.struct
        else:  # every cell passes: the bound is the free-space distance
            ctest[:] = 1
            grid = problem.checker.body.outer
        # Sources: every corner within the goal tolerance plus a cell diagonal of the goal.
        reach = goal.tolerance + 2.0 * half_diag
        gx, gy = (float(v) for v in goal.position)
        i_lo, i_hi = (
            max(0, math.floor((gx - reach - xmin) / cell)),
            min(nx, math.ceil((gx + reach - xmin) / cell)),
        )
        j_lo, j_hi = (
            max(0, math.floor((gy - reach - ymin) / cell)),
            min(ny, math.ceil((gy + reach - ymin) / cell)),
        )
        ii, jj = np.meshgrid(np.arange(i_lo, i_hi + 1), np.arange(j_lo, j_hi + 1))
        near = np.hypot(xmin + ii * cell - gx, ymin + jj * cell - gy) <= reach
        sources = (jj[near] * (nx + 1) + ii[near]).astype(np.int64)
        n_corners = (nx + 1) * (ny + 1)
        dist = np.full(n_corners, np.inf)
        cstate = np.zeros(n_corners, dtype=np.int8)
        # The bucket lists (see the kernel): every source at distance 0, linked in index order
        # into bucket 0's list.
        nxt = np.full(n_corners, -1, dtype=np.int32)
        prv = np.full(n_corners, -1, dtype=np.int32)
        dist[sources] = 0.0
        cstate[sources] = 2
        nxt[sources[:-1]] = sources[1:]
        prv[sources[1:]] = sources[:-1]
        head = int(sources[0]) if len(sources) else -1
        counters = np.zeros(L.CTG_COUNTERS_SIZE, dtype=np.int64)
        counters[L.CTG_OPEN] = len(sources)
        counters[L.CTG_HEAD :] = [head, -1, -1, -1]
        lam = problem.cost_model.cost_per_length(pset)
        # The offset has 1e-9 more, for the rounding of the distances' sums.
        offset = 2.0 * math.sqrt(2.0) * cell + 1e-9
        meta = np.zeros(L.CTG_META_SIZE)
        meta[[L.GRID_X0, L.GRID_Y0, L.GRID_CELL, L.GRID_NX, L.GRID_NY]] = xmin, ymin, cell, nx, ny
        meta[[L.CTG_STRETCH, L.CTG_OFFSET, L.CTG_COST_PER_LENGTH]] = STRETCH, offset, lam
        struct = CostToGo(meta, np.full((ny, nx), -1.0), ctest, grid, _MOVES, _MOVE_CELLS * cell,
                          dist, cstate, nxt, prv, counters)  # fmt: skip
        return cls(struct, lam, problem.robot.inscribed_radius - slack)

    def at(self, points: np.ndarray) -> np.ndarray:
        """The bound at each of ``points`` (M, 2) (clamped to the grid), shape (M,)."""
        from .._core.cost_to_go import ctg_at_points

        pts = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
        return ctg_at_points(pts, self.struct)

    def complete(self) -> DistanceHeuristic:
        """Run the search from the goal to the end, so that every cell has its value; returns
        ``self``."""
        from .._core.cost_to_go import ctg_advance
        from .._core.layout import CTG_DONE

        if self.struct.counters[CTG_DONE] == 0:
            ctg_advance(self.struct, -1, -1)
        return self

    @property
    def values(self) -> np.ndarray:
        """Every cell's bound, shape (ny, nx), completing the search first (see
        :meth:`complete`): ``inf`` where nothing joins the cell to the goal."""
        self.complete()
        from .._core import layout as L

        x0, y0, cell, nx, ny = self.meta[[L.GRID_X0, L.GRID_Y0, L.GRID_CELL, L.GRID_NX, L.GRID_NY]]
        centres = np.stack(
            np.meshgrid(x0 + (np.arange(int(nx)) + 0.5) * cell, y0 + (np.arange(int(ny)) + 0.5) * cell), -1
        )
        return self.at(centres.reshape(-1, 2)).reshape(int(ny), int(nx))
