"""OMPL baselines (the ``ompl`` PyPI package, 2.x nanobind bindings): ``oc.RRT`` with the same
motion primitives as controls, and ``og.RRT`` in a Dubins state space.

Both use the same state validity checker, a Python callback on the robot's disc that answers
``world.clearance([[x, y]]) >= robot_radius`` (``World.clearance`` already subtracts the walls'
half-widths, and is negative outside the bounds or inside a polygon), computed by mprrt's own
compiled clearance test so that OMPL gets the fastest checker we have. Motions are checked at
states at most 0.05 apart, OMPL-style, with no extra margin between checks (mprrt certifies the
continuous motion with ``robot_radius + max_step / 2`` at its samples instead; OMPL's rule is the
less strict of the two).

The goal is a disc of ``goal_tolerance`` around ``goal_xy`` with any heading: a Python
``ob.GoalSampleableRegion`` whose ``distanceGoal`` is the (x, y) distance, so OMPL's goal bias
(``goal_bias``, OMPL's default 0.05) samples the goal position with a uniform heading. Only exact
solutions count; both RRTs stop at their first one, so ``time_s`` is the wall time of
``SimpleSetup.solve`` to the first exact solution (``setup()`` is done before the clock starts).

Import this module freely: without OMPL, :func:`available` is False, :data:`OMPL_STATUS` says
"OMPL not installed" and the planners raise :class:`OMPLNotInstalled`.
"""

from __future__ import annotations

import contextlib
import math
import time

import numpy as np

try:
    from ompl import base as ob
    from ompl import control as oc
    from ompl import geometric as og
    from ompl import util as ou
except ImportError as exc:  # ompl missing, or its compiled part failed to load
    ob = oc = og = ou = None
    OMPL_STATUS = f"OMPL not installed ({exc}); pip install 'mprrt[ompl]'"
else:
    OMPL_STATUS = "ok"

__all__ = [
    "CHECK_SPACING",
    "OMPL_STATUS",
    "OMPLNotInstalled",
    "available",
    "dubins_turning_radius",
    "ompl_control_rrt",
    "ompl_geometric_dubins",
]

#: Largest distance between the states OMPL checks along a motion, map units.
CHECK_SPACING = 0.05


class OMPLNotInstalled(RuntimeError):
    """Raised by the planners when ``import ompl`` failed."""


def available() -> bool:
    """True when OMPL's Python bindings imported."""
    return ob is not None


def _require() -> None:
    if ob is None:
        raise OMPLNotInstalled(OMPL_STATUS)


def dubins_turning_radius(pset) -> float | None:
    """The set's tightest arc radius, ``1 / max |curvature|``, or None without arcs.

    None for sets with in-place turns (turtle sets) or reverse motions, which a Dubins car
    cannot drive, and for sets with only straights.
    """
    curvatures = []
    for prim in pset:
        if prim.kind != "arc" or prim.direction != 1:
            return None
        if prim.curvature:
            curvatures.append(abs(prim.curvature))
    return 1.0 / max(curvatures) if curvatures else None


@contextlib.contextmanager
def _quiet_and_seeded(seed: int):
    """Silence OMPL's console below errors, and seed its global RNG for this run.

    OMPL rejects a seed of 0, so the seed given to OMPL is ``seed + 1``. Re-seeding after the
    first run makes OMPL print "Random number generation already started" at error level, yet
    every RNG created afterwards (samplers of a new SpaceInformation and planner) is seeded
    from the new value, so runs are reproducible; the message is silenced here.
    """
    previous = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(int(seed) + 1)
        ou.setLogLevel(ou.LOG_ERROR)
        yield
    finally:
        ou.setLogLevel(previous)


def _se2_bounds(space, world) -> None:
    xmin, xmax, ymin, ymax = (float(v) for v in world.bounds)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, xmin)
    bounds.setHigh(0, xmax)
    bounds.setLow(1, ymin)
    bounds.setHigh(1, ymax)
    space.setBounds(bounds)


def _fast_clear(world, robot_radius: float):
    """The fastest check we can hand OMPL: mprrt's own compiled clearance test at the radius.

    It answers exactly ``world.clearance(points) >= robot_radius``, in about a microsecond a
    call instead of the tens that numpy takes for one point, so the comparison measures the
    planners rather than the checkers.
    """
    from mprrt._core.kernels import clear_points

    grid = world.collision_index(float(robot_radius)).struct
    return lambda points: clear_points(points, grid)


def _validity_checker(world, robot_radius: float, counter: list[int]):
    clear = _fast_clear(world, robot_radius)
    point = np.zeros((1, 2))

    def is_valid(state) -> bool:
        counter[0] += 1
        point[0, 0] = state.getX()
        point[0, 1] = state.getY()
        return bool(clear(point)[0])

    return is_valid


def _make_goal(si, goal_xy, goal_tolerance: float):
    gx, gy = float(goal_xy[0]), float(goal_xy[1])

    class _DiscGoal(ob.GoalSampleableRegion):
        """(x, y) within ``goal_tolerance`` of the goal, any heading."""

        def __init__(self) -> None:
            super().__init__(si)
            self.setThreshold(float(goal_tolerance))
            self._rng = ou.RNG()  # created after the global seed: reproducible

        def distanceGoal(self, state) -> float:
            return math.hypot(state.getX() - gx, state.getY() - gy)

        def sampleGoal(self, state) -> None:
            state.setX(gx)
            state.setY(gy)
            state.setYaw(self._rng.uniformReal(-math.pi, math.pi))

        def maxSampleCount(self) -> int:
            return 2**31 - 1

    return _DiscGoal()


def _start_state(si, start):
    state = si.allocState()
    state.setX(float(start[0]))
    state.setY(float(start[1]))
    state.setYaw(float(start[2]))
    return state


def _poses(states) -> list[list[float]]:
    return [[s.getX(), s.getY(), s.getYaw()] for s in states]


def _solve(ss, planner, si, time_limit: float, max_iterations: int | None = None,
           iterations: list[int] | None = None) -> tuple[bool, float, str, int]:  # fmt: skip
    """Solve within ``time_limit`` seconds and, when given, ``max_iterations``: counted in
    ``iterations[0]`` (the caller's propagations) or, without it, in the evaluations of the
    termination condition, which OMPL's geometric planners make once an iteration."""
    ss.setPlanner(planner)
    ss.setup()  # outside the clock
    t0 = time.perf_counter()
    if max_iterations is None:
        status = ss.solve(float(time_limit))
    else:
        deadline, evaluations = t0 + float(time_limit), [0]
        count = evaluations if iterations is None else iterations

        def stop() -> bool:
            evaluations[0] += 1
            return count[0] >= max_iterations or time.perf_counter() >= deadline

        status = ss.solve(ob.PlannerTerminationCondition(stop))
    elapsed = time.perf_counter() - t0
    data = ob.PlannerData(si)
    planner.getPlannerData(data)
    return bool(ss.haveExactSolutionPath()), elapsed, status.asString(), data.numVertices()


def ompl_control_rrt(
    world,
    pset,
    start,
    goal_xy,
    *,
    goal_tolerance: float = 0.5,
    robot_radius: float = 0.5,
    time_limit: float = 10.0,
    max_iterations: int | None = None,
    seed: int = 0,
    goal_bias: float = 0.05,
) -> dict:
    """``oc.RRT`` whose controls are the set's primitives: one control, one whole primitive.

    SE2 state space bounded by the world's bounds; a 1-D ``RealVectorControlSpace`` on
    ``[0, P)`` whose value, floored, is the primitive index; propagation step 1 and control
    duration fixed at 1 step (``setMinMaxControlDuration(1, 1)``), and the propagator composes
    the state with ``pset.ends[i]``. The propagator also checks every sample of the primitive
    (``pset.samples[i]``, at most 0.05 apart) with the validity rule in one vectorised call; when
    one is not clear it returns a state outside the bounds, which the validity checker then
    rejects, so only whole, clear primitives enter the tree. With ``max_iterations`` the run
    also stops after that many propagations, whichever budget runs out first.

    Returns
    -------
    dict
        ``solved`` / ``found`` (exact solution), ``time_s`` (wall time of ``solve``),
        ``iterations`` (propagations: oc.RRT propagates exactly once per iteration),
        ``nodes`` (tree vertices), ``path_nodes`` (``[x, y, yaw]`` per path state, or None),
        ``indices`` (primitive index per path control, so that
        ``mprrt.Path.from_indices(start, pset, indices)`` rebuilds the path), ``status``.
    """
    _require()
    n_prims = len(pset)
    ends = np.asarray(pset.ends, dtype=np.float64)
    local = [np.asarray(pset.samples[i, : int(pset.counts[i])], dtype=np.float64) for i in range(n_prims)]
    r = float(robot_radius)
    # A position every validity check rejects: far outside the bounds.
    outside_x, outside_y = float(world.bounds[1]) + 1.0e3, float(world.bounds[3]) + 1.0e3

    with _quiet_and_seeded(seed):
        space = ob.SE2StateSpace()
        _se2_bounds(space, world)
        cspace = oc.RealVectorControlSpace(space, 1)
        cbounds = ob.RealVectorBounds(1)
        cbounds.setLow(0.0)
        cbounds.setHigh(float(n_prims))
        cspace.setBounds(cbounds)
        si = oc.SpaceInformation(space, cspace)
        checks = [0]
        si.setStateValidityChecker(_validity_checker(world, r, checks))
        clear = _fast_clear(world, r)
        propagations = [0]

        def propagate(state, control, _duration, result) -> None:
            propagations[0] += 1
            i = min(int(control[0]), n_prims - 1)
            x, y, yaw = state.getX(), state.getY(), state.getYaw()
            c, s = math.cos(yaw), math.sin(yaw)
            pts = local[i]
            px = x + c * pts[:, 0] - s * pts[:, 1]
            py = y + s * pts[:, 0] + c * pts[:, 1]
            if not clear(np.column_stack([px, py])).all():
                result.setX(outside_x)
                result.setY(outside_y)
                result.setYaw(0.0)
                return
            ex, ey, eyaw = ends[i]
            result.setX(x + c * ex - s * ey)
            result.setY(y + s * ex + c * ey)
            result.setYaw((yaw + eyaw + math.pi) % (2.0 * math.pi) - math.pi)

        si.setStatePropagator(propagate)
        si.setPropagationStepSize(1.0)
        si.setMinMaxControlDuration(1, 1)
        ss = oc.SimpleSetup(si)
        ss.setStartState(_start_state(si, start))
        ss.setGoal(_make_goal(si, goal_xy, goal_tolerance))
        planner = oc.RRT(si)
        planner.setGoalBias(float(goal_bias))
        solved, elapsed, status, nodes = _solve(ss, planner, si, time_limit, max_iterations, propagations)
        path_nodes = indices = None
        if solved:
            path = ss.getSolutionPath()
            path_nodes = _poses(path.getStates())
            indices = [min(int(u[0]), n_prims - 1) for u in path.getControls()]
    return {
        "solved": solved,
        "found": solved,
        "time_s": elapsed,
        "iterations": propagations[0],
        "nodes": nodes,
        "path_nodes": path_nodes,
        "indices": indices,
        "validity_checks": checks[0],
        "status": status,
    }


def ompl_geometric_dubins(
    world,
    pset,
    start,
    goal_xy,
    *,
    goal_tolerance: float = 0.5,
    robot_radius: float = 0.5,
    time_limit: float = 10.0,
    max_iterations: int | None = None,
    seed: int = 0,
    goal_bias: float = 0.05,
) -> dict | None:
    """``og.RRT`` in ``ob.DubinsStateSpace(turning_radius)``, forward-only Dubins car.

    The turning radius is the set's tightest arc radius (:func:`dubins_turning_radius`); for
    sets without one (turtle sets) this returns None. Motions are Dubins curves checked at
    states at most 0.05 apart along them: ``setStateValidityCheckingResolution(0.05 / extent)``
    with ``extent = space.getMaximumExtent()`` (OMPL's resolution is a fraction of it). OMPL's
    default RRT range (0.2 * extent) and goal bias 0.05. With ``max_iterations`` the run also
    stops after that many iterations (evaluations of the termination condition).

    Returns
    -------
    dict or None
        ``solved`` / ``found``, ``time_s``, ``iterations`` (None: og.RRT does not report
        them), ``nodes``, ``path_nodes`` (the tree states along the path, joined by Dubins
        curves), ``dense_path`` (the path interpolated every <= 0.05 along those curves),
        ``turning_radius``, ``status``.
    """
    _require()
    radius = dubins_turning_radius(pset)
    if radius is None:
        return None
    with _quiet_and_seeded(seed):
        space = ob.DubinsStateSpace(float(radius))
        _se2_bounds(space, world)
        ss = og.SimpleSetup(space)
        si = ss.getSpaceInformation()
        checks = [0]
        ss.setStateValidityChecker(_validity_checker(world, robot_radius, checks))
        si.setStateValidityCheckingResolution(CHECK_SPACING / space.getMaximumExtent())
        ss.setStartState(_start_state(si, start))
        ss.setGoal(_make_goal(si, goal_xy, goal_tolerance))
        planner = og.RRT(si)
        planner.setGoalBias(float(goal_bias))
        solved, elapsed, status, nodes = _solve(ss, planner, si, time_limit, max_iterations)
        path_nodes = dense = None
        if solved:
            path = ss.getSolutionPath()
            path_nodes = _poses(path.getStates())
            dense_path = og.PathGeometric(path)
            dense_path.interpolate()  # as many states as motion checking used
            dense = _poses(dense_path.getStates())
    return {
        "solved": solved,
        "found": solved,
        "time_s": elapsed,
        "iterations": None,
        "nodes": nodes,
        "path_nodes": path_nodes,
        "dense_path": dense,
        "turning_radius": radius,
        "validity_checks": checks[0],
        "status": status,
    }
