"""The validity checker: whether the robot, at a pose or along a primitive, keeps clear of the world.

It owns the certified rule of the design: the planners test the clearance at a primitive's
samples only, so each sample must be clear by the robot's reach plus half the sample spacing.
Clearance (the distance to the nearest obstacle) is 1-Lipschitz, and every point of a motion
lies within ``s/2`` (along the motion) of a sample when samples are at most ``s`` apart, so a
clearance of ``r + s/2`` at the samples keeps a disc of radius ``r`` clear everywhere between
them. The planners, the cost-to-go bound and the problem's start and goal check all ask this
object; nothing else computes the margin.
"""

from __future__ import annotations

import numpy as np

from ..robot import Robot
from ..world import World

__all__ = ["ValidityChecker"]


class ValidityChecker:
    """Clearance checks for ``robot`` in ``world``, along motions sampled at most ``spacing`` apart.

    Parameters
    ----------
    world : World
    robot : Robot
    spacing : float
        The largest gap between consecutive samples of any primitive
        (:attr:`PrimitiveSet.max_step`).

    Examples
    --------
    >>> from mprrt.world import World
    >>> checker = ValidityChecker(World([0, 10, 0, 10]), Robot.disc(0.5), 0.05)
    >>> round(checker.margin, 3)
    0.525
    >>> checker.poses_clear(np.array([[5.0, 5.0], [0.2, 5.0]])).tolist()
    [True, False]
    """

    def __init__(self, world: World, robot: Robot, spacing: float) -> None:
        self.world = world
        self.robot = robot
        self.spacing = float(spacing)

    @property
    def margin(self) -> float:
        """Clearance required at every sample of a motion: ``reach + spacing / 2``."""
        return self.robot.reach + 0.5 * self.spacing

    @property
    def index(self):
        """The world's compiled collision index at :attr:`margin` (built once per world and margin).

        Returns
        -------
        mprrt.world.index.CollisionIndex
        """
        return self.world.collision_index(self.margin)

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Distance from each of ``points`` (M, 2) to the nearest obstacle (negative inside one,
        ``-inf`` where it cannot be computed), shape (M,)."""
        return self.world.clearance(points)

    def poses_clear(self, points: np.ndarray) -> np.ndarray:
        """True where the robot's body at each position of ``points`` (M, 2) is clear, shape (M,).

        Fails closed: a clearance that is NaN is a collision.
        """
        return self.clearance(points) >= self.robot.inscribed_radius

    def cells_free(self, centres: np.ndarray, half_diagonal: float) -> np.ndarray:
        """For the cost-to-go bound: True for each cell (centre, shape (M, 2)) where some
        position within ``half_diagonal`` of its centre might hold the robot clear.

        A cell is free when its centre's clearance is at least the robot's radius less the
        half-diagonal, so no cell the robot can be in is ever marked blocked. Fails closed on
        NaN (a clearance that cannot be computed blocks the cell).
        """
        need = self.robot.inscribed_radius - float(half_diagonal)
        if need > 0:  # the compiled edge grid answers exactly what numpy would, much faster
            return np.asarray(self.world.collision_index(need).is_clear(centres), dtype=np.bool_)
        return np.asarray(self.clearance(centres) >= need, dtype=np.bool_)
