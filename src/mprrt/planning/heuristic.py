"""A lower bound of the cost to go: the obstacle-aware 2-D distance to the goal, times the least
cost per unit length of the primitive set.

The lattice search uses it as its A* heuristic, and the anytime planners prune with it (a node
whose cost plus this bound is no better than the best path found cannot lead to a better one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .problem import Problem

__all__ = ["OCTILE_STRETCH", "DistanceHeuristic"]

#: The most an 8-connected grid path overstates the straight distance between two cell centres
#: it joins: ``1 / cos(22.5 deg)``.
OCTILE_STRETCH = 1.0 / math.cos(math.pi / 8.0)

# The most cells the grid may have (a coarser cell is used past it).
_MAX_CELLS = 4_000_000


@dataclass(frozen=True, eq=False)
class DistanceHeuristic:
    """Cost-to-go lower bounds on a grid over the map.

    Built by :meth:`of`. A cell is free when the clearance at its centre is at least the robot
    radius less half the cell's diagonal, so every cell the robot's centre can pass through is
    free (clearance is 1-Lipschitz). Distances are 8-connected shortest paths between cell
    centres, from the cells that touch the goal disc, found by Dijkstra. The bound in a cell is

    ``least_cost_per_length * max(0, distance / OCTILE_STRETCH - cell_diagonal)``

    dividing out the octile grid's stretch of straight lines and one cell diagonal for where the
    motion starts and ends in its cells. Cells that no free path joins to the goal hold
    ``inf``: no motion from there can reach it.

    Attributes
    ----------
    values : numpy.ndarray, shape (ny, nx)
    meta : numpy.ndarray, shape (5,)
        ``[x0, y0, cell, nx, ny]``, the grid's lower-left corner, cell size and shape.
    least_cost_per_length : float
    """

    values: np.ndarray
    meta: np.ndarray
    least_cost_per_length: float

    @classmethod
    def of(cls, problem: Problem, cell: float = 0.1) -> DistanceHeuristic:
        """The heuristic for ``problem`` on a grid of ``cell``, kept in the world's bounded cache
        (:attr:`World.heuristics`) by cell, robot, goal and primitive costs.

        On a map so large that the grid would pass 4 million cells, the cells are made larger.
        """
        goal, pset = problem.goal, problem.primitives
        key = (float(cell), problem.robot, tuple(goal.position), goal.tolerance, tuple(problem.costs),
               tuple(pset.lengths))  # fmt: skip
        return problem.world.heuristics.get_or_build(key, lambda: cls._build(problem, float(cell)))

    @classmethod
    def _build(cls, problem: Problem, cell: float) -> DistanceHeuristic:
        from .._core import kernels

        world, goal, pset = problem.world, problem.goal, problem.primitives
        xmin, xmax, ymin, ymax = (float(b) for b in world.bounds)
        # Any cell size gives a valid bound; a huge map gets coarser cells, not a huge grid.
        cell = max(float(cell), math.sqrt((xmax - xmin) * (ymax - ymin) / _MAX_CELLS))
        nx = max(1, math.ceil((xmax - xmin) / cell))
        ny = max(1, math.ceil((ymax - ymin) / cell))
        cx = xmin + (np.arange(nx) + 0.5) * cell
        cy = ymin + (np.arange(ny) + 0.5) * cell
        gx, gy = np.meshgrid(cx, cy)
        centres = np.column_stack([gx.ravel(), gy.ravel()])
        half_diag = 0.5 * math.sqrt(2.0) * cell
        # Fails closed: a clearance that cannot be computed makes a cell blocked, never free.
        free = problem.checker.cells_free(centres, half_diag).reshape(ny, nx)
        to_goal = np.hypot(centres[:, 0] - goal.position[0], centres[:, 1] - goal.position[1])
        sources = (to_goal <= goal.tolerance + half_diag).reshape(ny, nx)
        dist = kernels.grid_dijkstra(free, sources, float(cell))
        moving = pset.lengths > 0
        lam = float(np.min(problem.costs[moving] / pset.lengths[moving])) if moving.any() else 0.0
        with np.errstate(invalid="ignore"):
            bound = np.maximum(0.0, dist / OCTILE_STRETCH - 2.0 * half_diag) * lam
        bound[~np.isfinite(dist)] = np.inf
        meta = np.array([xmin, ymin, float(cell), float(nx), float(ny)])
        return cls(np.ascontiguousarray(bound), meta, lam)

    @property
    def struct(self):
        """The bound as the kernels take it: a :class:`mprrt._core.structs.CostToGo`."""
        from .._core.structs import CostToGo

        return CostToGo(self.values, self.meta)

    def at(self, points: np.ndarray) -> np.ndarray:
        """The bound at each of ``points`` (M, 2) (clamped to the grid), shape (M,)."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        x0, y0, cell, nx, ny = self.meta
        ix = np.clip(((pts[:, 0] - x0) / cell).astype(np.int64), 0, int(nx) - 1)
        iy = np.clip(((pts[:, 1] - y0) / cell).astype(np.int64), 0, int(ny) - 1)
        return self.values[iy, ix]
