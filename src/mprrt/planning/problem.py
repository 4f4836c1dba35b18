"""A planning problem: world, primitives, start pose, goal region and robot."""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass

import numpy as np

from .._checks import finite_array, finite_float, positive_float
from ..errors import InvalidInputError
from ..primitives import PrimitiveSet
from ..robot import DEFAULT_ROBOT_RADIUS, Robot
from ..se2 import wrap_angle
from ..world import World
from ..world.world import COORDINATE_LIMIT, REACH_FACTOR
from .cost import CostModel
from .heuristic import DEFAULT_HEURISTIC_CELL, DistanceHeuristic
from .validity import ValidityChecker

__all__ = ["DEFAULT_HEADING_TOLERANCE", "FREE_START_HEADINGS", "MAX_START_HEADINGS", "Goal", "Problem"]

#: Heading tolerance used when a goal heading is given without one, radians (15 degrees).
DEFAULT_HEADING_TOLERANCE = math.radians(15.0)

#: How many candidate headings a free start heading (a start given as ``[x, y]``) offers the
#: sampling planners (``rrt``, ``rrt-faithful``, ``sst``, ``ao-rrt``): evenly spaced from 0, one
#: root of the tree each. 16 headings, 22.5 degrees apart, are what SBPL's lattice primitive
#: files commonly use; every wanted heading is within 11.25 degrees of one, and 16 roots cost
#: the search next to nothing. ``Problem(..., start_headings=K)`` changes it for one problem;
#: the ``lattice`` search seeds one root per heading bin of its own grid instead.
FREE_START_HEADINGS = 16

#: The most candidate headings :class:`Problem` takes (one a degree): more roots only slow the
#: search down, and finer headings than that mean nothing to a primitive set.
MAX_START_HEADINGS = 360


@dataclass(frozen=True, eq=False)
class Goal:
    """A goal region: a disc around a position, optionally with a heading window.

    Parameters
    ----------
    position : array_like, shape (2,)
    tolerance : float
        Radius of the goal disc, > 0 and at most 1e16 (so that its square is finite).
    yaw : float, optional
        Goal heading in radians.
    yaw_tolerance : float, optional
        Largest heading error in radians, in (0, pi]; defaults to 15 degrees when ``yaw`` is set.

    Examples
    --------
    >>> g = Goal([1.0, 0.0], tolerance=0.5, yaw=0.0)
    >>> g.contains(np.array([[1.2, 0.0, 0.1], [1.2, 0.0, 1.0]])).tolist()
    [True, False]
    """

    position: np.ndarray
    tolerance: float = 0.5
    yaw: float | None = None
    yaw_tolerance: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", finite_array(self.position, "goal position", (2,)))
        tolerance = positive_float(self.tolerance, "goal tolerance")
        if tolerance > COORDINATE_LIMIT:
            raise InvalidInputError(f"goal tolerance must be at most {COORDINATE_LIMIT:g}, got {tolerance:g}")
        object.__setattr__(self, "tolerance", tolerance)
        if self.yaw is None:
            if self.yaw_tolerance is not None:
                raise InvalidInputError("a heading tolerance needs a goal heading (give the goal as x,y,yaw)")
            return
        object.__setattr__(self, "yaw", float(wrap_angle(finite_float(self.yaw, "goal heading"))))
        tol = DEFAULT_HEADING_TOLERANCE if self.yaw_tolerance is None else self.yaw_tolerance
        tol = positive_float(tol, "heading tolerance")
        if tol > math.pi:
            raise InvalidInputError(
                f"heading tolerance must be at most 180 degrees, got {math.degrees(tol):g}"
            )
        object.__setattr__(self, "yaw_tolerance", tol)

    @classmethod
    def from_array(cls, goal: object, tolerance: float = 0.5, yaw_tolerance: float | None = None) -> Goal:
        """From ``[x, y]`` or ``[x, y, yaw]``."""
        g = finite_array(goal, "goal", (None,))
        if len(g) not in (2, 3):
            raise InvalidInputError(f"goal must be [x, y] or [x, y, yaw], got {goal!r}")
        return cls(g[:2], tolerance, float(g[2]) if len(g) == 3 else None, yaw_tolerance)

    def contains(self, poses: np.ndarray) -> np.ndarray:
        """True for each pose inside the goal region.

        Parameters
        ----------
        poses : numpy.ndarray, shape (N, 3)

        Returns
        -------
        numpy.ndarray of bool, shape (N,)
        """
        poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
        dx = poses[:, 0] - self.position[0]
        dy = poses[:, 1] - self.position[1]
        inside = dx * dx + dy * dy <= self.tolerance * self.tolerance
        if self.yaw is not None:
            inside &= np.abs(wrap_angle(poses[:, 2] - self.yaw)) <= self.yaw_tolerance
        return inside

    def to_dict(self) -> dict:
        """The goal in the path-file field names."""
        return {
            "position": self.position.tolist(),
            "tolerance": self.tolerance,
            "yaw": self.yaw,
            "yaw_tolerance": self.yaw_tolerance,
        }


def size_on_map(value: object, what: str, world: World) -> float:
    """``value`` as a robot radius or goal tolerance on ``world``: positive, finite and at most
    ``REACH_FACTOR`` times the map's extent (its larger side). Larger sizes mean nothing on the
    map, and a figure would try to draw them (a disc of 1e300 hangs the renderer).

    Raises
    ------
    InvalidInputError
        Naming ``what`` and the limit.
    """
    size = positive_float(value, what)
    extent = max(world.extent)
    if size > REACH_FACTOR * extent:
        raise InvalidInputError(
            f"{what} {size:g} is more than {REACH_FACTOR:g} times the map's extent "
            f"({extent:g}): at most {REACH_FACTOR * extent:g}"
        )
    return size


def _start_poses(start: object, headings: object) -> tuple[np.ndarray, bool]:
    """The roots of a start given as ``[x, y, yaw]`` or ``[x, y]``: ``(poses (K, 3), free)``."""
    arr = finite_array(start, "start", (None,))
    if len(arr) not in (2, 3):
        raise InvalidInputError(
            f"start must be [x, y, yaw], or [x, y] for a free start heading; got {len(arr)} "
            f"numbers: {start!r}"
        )
    if len(arr) == 3:
        if headings is not None:
            raise InvalidInputError(
                f"start_headings={headings!r} needs a free start heading: give the start as [x, y], "
                f"not [x, y, yaw]"
            )
        arr[2] = wrap_angle(arr[2])
        return arr[None, :], False
    if headings is None:
        headings = FREE_START_HEADINGS
    if (
        isinstance(headings, bool)
        or not isinstance(headings, numbers.Integral)
        or not 1 <= headings <= MAX_START_HEADINGS
    ):
        raise InvalidInputError(
            f"start_headings must be an integer from 1 to {MAX_START_HEADINGS}, got {headings!r}"
        )
    return free_start_poses(arr, int(headings)), True


def _penalty(value: object, what: str, limit: float, *, positive: bool) -> float:
    if isinstance(value, (bool, np.bool_)):
        raise InvalidInputError(f"{what} must be a number, got {value!r}")
    number = finite_float(value, what)
    if (number <= 0.0 if positive else number < 0.0) or number > limit:
        low = "greater than 0" if positive else "at least 0"
        raise InvalidInputError(f"{what} must be {low} and at most {limit:g}, got {value!r}")
    return number


def free_start_poses(position: np.ndarray, count: int) -> np.ndarray:
    """``count`` poses at ``position`` (2,), headings ``2 pi k / count`` from 0, wrapped to [-pi, pi).

    Examples
    --------
    >>> free_start_poses(np.array([1.0, 2.0]), 4)[:, 2].round(4).tolist()
    [0.0, 1.5708, -3.1416, -1.5708]
    """
    poses = np.empty((count, 3))
    poses[:, :2] = position[:2]
    poses[:, 2] = wrap_angle(2.0 * math.pi * np.arange(count) / count)
    return poses


class Problem:
    """Everything a planner needs: where, what the robot can do, from where, to where.

    Parameters
    ----------
    world : World
    primitives : PrimitiveSet
    start : array_like, shape (3,) or (2,)
        Start pose ``[x, y, yaw]``, or a position ``[x, y]`` for a free start heading (as
        MovingAI scenarios give it): the planner may start at any of the candidate headings
        :attr:`start_poses`, and the path it returns starts at the one its chain goes back to.
    goal : Goal or array_like, shape (2,) or (3,)
    robot : Robot, optional
        The robot's body (:meth:`Robot.disc`); by default the paper's disc of radius 0.5. Its
        reach must be at most 1e3 times the map's extent (its larger side), as for a wall's
        half-width; the goal's tolerance too. Every result of the problem carries it, so that
        figures, path files and :func:`mprrt.validate` use the same robot.
    start_headings : int, optional
        For a free start heading only: how many candidate headings, evenly spaced from 0, an
        integer from 1 to :data:`MAX_START_HEADINGS`; by default :data:`FREE_START_HEADINGS`,
        or for a heading-dependent primitive set the headings of its bins.
    reverse_penalty : float
        Multiplies the cost of every primitive that drives in reverse (direction -1); > 0, at
        most 1e6. 1 by default: reversing costs what its length does.
    gear_change_penalty : float
        Added to a path's cost each time two consecutive primitives drive in different
        directions (the first primitive never pays it); >= 0, at most 1e12. The cost of a
        primitive then depends on the direction of the one before it, and the searches key
        their states by that direction too.

    Attributes
    ----------
    start : numpy.ndarray, shape (3,)
        The start pose. For a free start heading its heading is the first candidate, 0.0: a
        placeholder, since the path may start at any of :attr:`start_poses`.
    start_heading_free : bool
        True when the start was given as ``[x, y]``.
    start_poses : numpy.ndarray, shape (K, 3)
        The roots the sampling planners seed their tree with: ``start`` alone (K = 1) for a
        given heading, else K candidate headings ``2 pi k / K`` (wrapped to [-pi, pi)) at the
        start position, in that order (a heading-dependent set's bin headings when
        ``start_headings`` is not given). The ``lattice`` search takes one root per heading
        bin of its own grid instead (see :class:`~mprrt.planning.HybridAStar`). Planners
        drop the candidates the body cannot start from (:meth:`clear_roots`).
    cost_model : CostModel
        How the problem prices a chain of primitives (:class:`~mprrt.planning.cost.CostModel`),
        made from ``reverse_penalty`` and ``gear_change_penalty``; every planner, path and
        path file of the problem asks it.
    costs : numpy.ndarray, shape (P,)
        Each primitive's cost in this problem (:meth:`CostModel.primitive_costs`): the set's,
        times ``reverse_penalty`` for those that reverse.

    Raises
    ------
    InvalidInputError
        For a start that is not 2 or 3 numbers, a NaN or infinite number, ``start_headings``
        that is not an integer from 1 to :data:`MAX_START_HEADINGS` (or given with a start
        heading), a robot that is not a :class:`Robot`, a tolerance that is not positive, or a
        robot or tolerance too large (see above). A start or goal in collision or outside the
        bounds is not an error: planners report it as a status.

    Examples
    --------
    >>> from mprrt.world import load_map
    >>> from mprrt.primitives import builtin_set
    >>> p = Problem(load_map("maze_small"), builtin_set("CAR1"), [-8, -8, 0], [8, -8])
    >>> p.check()
    (None, '')

    A start without a heading offers the planners 16 candidate headings:

    >>> free = Problem(load_map("maze_small"), builtin_set("CAR1"), [-8, -8], [8, -8])
    >>> free.start_heading_free, free.start.tolist(), free.start_poses.shape
    (True, [-8.0, -8.0, 0.0], (16, 3))
    """

    def __init__(
        self,
        world: World,
        primitives: PrimitiveSet,
        start: object,
        goal: Goal | object,
        robot: Robot | None = None,
        *,
        start_headings: int | None = None,
        reverse_penalty: float = 1.0,
        gear_change_penalty: float = 0.0,
    ) -> None:
        if not isinstance(world, World):
            raise InvalidInputError(f"world must be a World, got {type(world).__name__}")
        if not isinstance(primitives, PrimitiveSet):
            raise InvalidInputError(f"primitives must be a PrimitiveSet, got {type(primitives).__name__}")
        self.world = world
        self.primitives = primitives
        if (
            primitives.heading_dependent
            and start_headings is None
            and len(np.asarray(start).reshape(-1)) == 2
        ):
            self.start_poses, self.start_heading_free = _start_poses(start, primitives.n_bins)
            self.start_poses[:, 2] = primitives.bin_headings
        else:
            self.start_poses, self.start_heading_free = _start_poses(start, start_headings)
        self.start = self.start_poses[0].copy()
        self.cost_model = CostModel(reverse_penalty, gear_change_penalty)
        self.costs = self.cost_model.primitive_costs(primitives)
        self.goal = goal if isinstance(goal, Goal) else Goal.from_array(goal)
        if robot is None:
            robot = Robot.disc(DEFAULT_ROBOT_RADIUS)
        if not isinstance(robot, Robot):
            raise InvalidInputError(
                f"robot must be a mprrt.Robot (for a disc: Robot.disc(radius)), got {robot!r}"
            )
        size_on_map(robot.reach, "robot radius" if robot.shape == "disc" else "robot reach", world)
        self.robot = robot
        self.checker = ValidityChecker(world, robot, primitives)
        size_on_map(self.goal.tolerance, "goal tolerance", world)

    @property
    def margin(self) -> float:
        """The clearance of the reference point that clears the body at a sample: the validity
        checker's margin (:attr:`ValidityChecker.margin`; for a disc, its radius plus half the
        sample spacing)."""
        return self.checker.margin

    @property
    def reverse_penalty(self) -> float:
        """The cost model's ``reverse_penalty`` (:attr:`cost_model`)."""
        return self.cost_model.reverse_penalty

    @property
    def gear_change_penalty(self) -> float:
        """The cost model's ``gear_change_penalty`` (:attr:`cost_model`)."""
        return self.cost_model.gear_change_penalty

    def clear_roots(self, poses: np.ndarray | None = None) -> np.ndarray:
        """The poses of ``poses`` (K, 3; by default :attr:`start_poses`) a path may start from
        (:meth:`ValidityChecker.start_clear`), in order; all of them when none is (then
        :meth:`check` reports the start as invalid)."""
        poses = self.start_poses if poses is None else np.asarray(poses, dtype=np.float64)
        if len(poses) == 1:
            return poses
        clear = self.checker.start_clear(poses)
        return poses[clear] if clear.any() else poses

    def prepare(self, heuristic_cell: float | None = DEFAULT_HEURISTIC_CELL) -> dict[str, float]:
        """Build what planning reuses across runs now, rather than in the first run's time.

        That is the collision index at the checker's margin and, unless ``heuristic_cell`` is
        None, the cost-to-go bound on cells of that size (the one ``sst``, ``ao-rrt`` and
        ``lattice`` use with their default ``heuristic_cell``), computed over the whole map.
        Both are kept in the world's bounded caches (:attr:`World.indexes`,
        :attr:`World.heuristics`), so later runs on the same world, robot and goal find them
        ready. Planners set them up themselves, reporting the seconds in
        ``stats.details["prepare_s"]``, and compute the bound only as far as they need it.

        Returns
        -------
        dict
            ``{"index_s": seconds, "heuristic_s": seconds}``: near 0 for what was built before.

        Examples
        --------
        >>> from mprrt.world import load_map
        >>> from mprrt.primitives import builtin_set
        >>> p = Problem(load_map("maze_small"), builtin_set("CAR1"), [-8, -8, 0], [8, -8])
        >>> sorted(p.prepare())
        ['heuristic_s', 'index_s']
        """
        _, heuristic, seconds = self._prepare(heuristic_cell)
        if heuristic is not None:
            t0 = time.perf_counter()
            heuristic.complete()
            seconds["heuristic_s"] += time.perf_counter() - t0
        return seconds

    def _prepare(self, heuristic_cell: float | None):
        """:meth:`prepare`, returning also what it built: ``(index, heuristic or None, seconds)``,
        so that a planner fetches each once."""
        t0 = time.perf_counter()
        index = self.checker.index
        self.checker.body  # a footprint's other indexes  # noqa: B018
        t1 = time.perf_counter()
        heuristic = None
        if heuristic_cell is not None:
            heuristic = DistanceHeuristic.of(self, heuristic_cell)
        return index, heuristic, {"index_s": t1 - t0, "heuristic_s": time.perf_counter() - t1}

    def check(self) -> tuple[str | None, str]:
        """Return ``(status, message)`` if the start or goal is unusable, else ``(None, "")``.

        The status is ``"invalid_start"`` or ``"invalid_goal"``.
        """
        xmin, xmax, ymin, ymax = self.world.bounds
        problem = self._check_start()
        for status, what, xy in (
            ("invalid_start", "start", self.start[:2]),
            ("invalid_goal", "goal", self.goal.position),
        ):
            x, y = float(xy[0]), float(xy[1])
            if not (xmin <= x <= xmax and ymin <= y <= ymax):
                return (
                    status,
                    f"{what} ({x:g}, {y:g}) is outside the map bounds {self.world.bounds.tolist()}",
                )
            if not self.checker.poses_clear(np.array([[x, y]]))[0]:  # fails closed on NaN
                c = float(self.checker.clearance(np.array([[x, y]]))[0])
                size = "robot radius" if self.robot.shape == "disc" else "footprint's inscribed radius"
                return status, (
                    f"{what} ({x:g}, {y:g}) is in collision: clearance {c:.3f} is less than the "
                    f"{size} {self.robot.inscribed_radius:g}"
                )
            if status == "invalid_start" and problem:
                return status, problem
        return None, ""

    def _check_start(self) -> str:
        """Why no candidate start pose is usable ('' when one is): the body there must clear
        the margin that certifies the first motion, as every sample does."""
        poses = self.start_poses
        if self.checker.start_clear(poses).any():
            return ""
        x, y, yaw = (float(v) for v in poses[0])
        c = float(self.checker.clearance(poses[:1, :2])[0])
        where = f"({x:g}, {y:g})" if self.start_heading_free else f"({x:g}, {y:g}, {yaw:g})"
        if self.robot.shape == "disc":
            return (
                f"start {where} is too near an obstacle: clearance {c:.3f} is less than "
                f"{self.margin:.3f}, the robot radius {self.robot.radius:g} plus half the primitives' "
                f"sample spacing, which every pose of a path keeps"
            )
        headings = "at every candidate heading " if self.start_heading_free else ""
        return (
            f"start {where} is in collision or too near an obstacle: the footprint {headings}must "
            f"keep {self.checker.edge_margin:.3f} clear (half the most a body point moves between "
            f"samples, plus half the footprint's point spacing) and hold no obstacle inside"
        )
