"""OMPL's planners as rows of a sweep, with mprrt's map, validity checker, goal and budget.

With the ``[ompl]`` extra (the ``ompl`` PyPI package, 2.x nanobind bindings) a config may name
the planners of :data:`OMPL_PLANNERS`: OMPL's control planners (``oc.*``), whose controls are
the set's own primitives, and OMPL's geometric planners (``og.*``) in a forward-only Dubins
state space of the set's turning radius. Without OMPL this module imports all the same; only
:func:`check_ompl_planner` and :func:`solve_ompl` refuse, naming the extra.

The same validity checker
-------------------------
A state is valid when mprrt's certified pose test passes for the problem's robot, disc or
polygon: :func:`mprrt._core.collision.pose_clear` on ``problem.checker.body`` (a disc's centre
clear by its radius plus half the set's sample spacing; a footprint by the checker's margins).
The compiled test is called through a small compiled wrapper
(:mod:`mprrt._core.packed_checker`, packed by :mod:`mprrt.bench.ompl_checker`) that takes the
body packed into three flat arrays: numba unpacks each array of an argument on every call from
Python, and the body's thirty-odd arrays would cost some 15 microseconds a call, where the
wrapper takes 2.

Control planners (``oc.*``)
---------------------------
The control is one number ``u`` in [0, 1]. At a state whose heading falls in bin ``b`` of the
set (every state, for a fixed set) it selects row ``bin_starts[b] + floor(u * n_b)``: one of
the primitives that apply at that heading. The propagator applies the whole primitive and tests
every one of its samples with mprrt's ``primitive_free``, exactly as mprrt's planners do; a
motion that fails ends outside the bounds, where the validity checker rejects it. So the tree
holds only motions mprrt certifies, and the path is rebuilt with :meth:`Path.from_indices`
from the rows. Control durations are one step. Iterations are propagations.

Geometric Dubins planners (``og.*``)
------------------------------------
They need a set of forward arcs (straights included) only, whose tightest radius is the Dubins
car's turning radius. OMPL checks states along each Dubins curve at most ``l`` apart, ``l`` the
set's sample spacing for a disc, or ``motion_bound / (1 + reach / radius)`` for a footprint:
between two checked states no point of the body then moves farther than between two samples
of a primitive, so the pose rule certifies the continuous motion just as it does for mprrt.

The path OMPL returns is its tree states joined by Dubins curves. Each curve is rebuilt
**exactly**: this module solves the Dubins problem between the two states itself (the six
words, both solutions of the three-arc ones), keeps a word whose length is OMPL's and whose
poses agree with OMPL's own interpolation at eight points along it (within 1e-6), and makes
each of its pieces an ``arc`` primitive of curvature ``+-1/radius`` or 0. The path's
primitive set is those pieces, so the independent validator checks the very curves OMPL's
planner claimed clear, continuously and in closed form (arcs and straights are exact there).
A curve no word matches would be an error of the run, never a guess; none was met in
20,000 random pairs.

Every path is validated by the sweep, and it matters: ``og.BKPIECE1`` and ``og.LBKPIECE1``
return paths through walls here (every one of 5 seeds on ``maze_small``, and OMPL's own
``PathGeometric.check`` agrees; the record's ``valid`` is False). Their goal tree checks each
motion from the child to the parent, which in the asymmetric Dubins space is another curve
than the one the path drives: each offending curve was clear driven backwards.

Budget, iterations and time
---------------------------
``time_limit`` and ``max_iterations`` are both honoured, through a termination condition (a
Python function) that OMPL's planners evaluate once per loop of their main iteration: for
``og.*`` those evaluations are the iterations. An iteration budget alone gets the run's
timeout as its clock, and a run stopped by that clock is a ``timeout``, as for mprrt's
planners. ``time_s`` is the wall time of ``solve``; building the spaces, the planner and
``setup()`` come before the clock starts. OMPL's seed is ``seed + 1`` (OMPL refuses 0). The
planners here are single-threaded, so under an iteration budget a seed repeats its result.

The goal is the problem's: the disc and, when set, the heading window (see
``_goal_region``). The bidirectional planners and BIT* draw goal states from it, at most
100 in all.

Anytime planners
----------------
OMPL's optimizing planners (:attr:`OMPLPlanner.anytime`) hand over their best path when
``solve`` returns, so they solve in chunks, each going on with the same tree: a twentieth of
the time so far (of the iterations so far, under an iteration budget, so that runs repeat).
After each chunk a better path joins the cost trace with its cost (the length of the Dubins
path, which is the mprrt cost of the rebuilt path; for a control planner the mprrt
:attr:`Path.cost`) and the seconds since solving began, at most 5 % later than it was found.

Options
-------
A planner's options are OMPL's parameters (``range``, ``goal_bias``, ``rewire_factor``, ...)
as ``printSettings`` declares them. OMPL's ``ParamSet`` is not reachable from the bindings, so
each is set through its setter; a parameter whose setter the bindings do not expose (all of
``oc.KPIECE1``'s, say) is refused with the list of those that can be set.
"""

from __future__ import annotations

import contextlib
import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInputError
from .dubins import check_spacing, dubins_path, dubins_radius, dubins_words, state_pose
from .ompl_checker import PackedChecker, checker_of
from .ompl_options import apply_options
from .ompl_run import Trace, Watch, solve_in_chunks

try:
    from ompl import base as ob
    from ompl import control as oc
    from ompl import geometric as og
    from ompl import util as ou
except ImportError as _exc:  # not installed, or its compiled part failed to load
    ob = oc = og = ou = None
    _MISSING = f"{type(_exc).__name__}: {_exc}"
else:
    _MISSING = ""

__all__ = [
    "OMPL_AVAILABLE",
    "OMPL_PLANNERS",
    "OMPLPlanner",
    "check_ompl_planner",
    "dubins_radius",
    "dubins_words",
    "solve_ompl",
]

#: True when OMPL's Python bindings imported (the ``[ompl]`` extra).
OMPL_AVAILABLE = ob is not None


@dataclass(frozen=True)
class OMPLPlanner:
    """One OMPL planner a sweep may name.

    Attributes
    ----------
    name : str
        ``oc.<Class>`` or ``og.<Class>``, the bindings' class.
    kind : {"control", "geometric"}
    anytime : bool
        It keeps improving its path until the budget ends (an optimizing planner).
    summary : str
    """

    name: str
    kind: str
    anytime: bool
    summary: str


def _planners(*rows: tuple[str, bool, str]) -> dict[str, OMPLPlanner]:
    return {n: OMPLPlanner(n, "control" if n.startswith("oc.") else "geometric", a, s) for n, a, s in rows}


#: The planners that construct and solve with these bindings (each run by hand on a maze).
#: Left out: ``oc.SST`` and ``oc.PDST`` (the bindings define no constructor), ``oc.Syclop*``
#: (they need a decomposition written in Python), ``og.AORRTC`` and ``og.BFMT`` (they crash
#: the interpreter), ``og.PRM`` and ``og.PRMstar`` (the Python callbacks of their second
#: thread deadlock on the interpreter lock), ``og.FMT`` (no path on ``maze_small`` with up to
#: 5000 samples, and its inner loops overran a 3 s budget by 4 s), and ``og.EST``, ``og.SST``
#: (not in the bindings).
OMPL_PLANNERS: dict[str, OMPLPlanner] = _planners(
    ("oc.RRT", False, "RRT over the set's primitives"),
    ("oc.KPIECE1", False, "KPIECE over the set's primitives"),
    ("oc.EST", False, "EST over the set's primitives"),
    ("og.RRT", False, "RRT, Dubins car"),
    ("og.RRTConnect", False, "bidirectional RRT, Dubins car"),
    ("og.KPIECE1", False, "KPIECE, Dubins car"),
    ("og.BKPIECE1", False, "bidirectional KPIECE, Dubins car"),
    ("og.LBKPIECE1", False, "lazy bidirectional KPIECE, Dubins car"),
    ("og.RRTstar", True, "RRT*, Dubins car"),
    ("og.InformedRRTstar", True, "informed RRT*, Dubins car"),
    ("og.SORRTstar", True, "sorted informed RRT*, Dubins car"),
    ("og.BITstar", True, "batch informed trees, Dubins car"),
)

#: Goal states a planner may draw from the goal region in all (see ``_goal_region``).
_GOAL_SAMPLES = 100
#: Relative error within which a rebuilt Dubins curve must agree with OMPL's.
_DUBINS_TOL = 1e-6
_TWO_PI = 2.0 * math.pi


def _require(name: str) -> None:
    if not OMPL_AVAILABLE:
        why = _MISSING or "ompl not importable"
        raise InvalidInputError(
            f"OMPL planner {name} needs the [ompl] extra: pip install 'mprrt[ompl]' ({why})"
        )


def _info(name: str) -> OMPLPlanner:
    if name not in OMPL_PLANNERS:
        raise InvalidInputError(
            f"unknown OMPL planner {name!r}: the supported ones are {', '.join(OMPL_PLANNERS)}"
        )
    return OMPL_PLANNERS[name]


@contextlib.contextmanager
def _quiet():
    """OMPL's console silenced: a sweep's record says what happened, not its log lines."""
    previous = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        yield
    finally:
        ou.setLogLevel(previous)


def _new_planner(info: OMPLPlanner, si):
    module = oc if info.kind == "control" else og
    return getattr(module, info.name[3:])(si)


def _probe_space_information(kind: str):
    """A throwaway space of the planner's kind, to build a planner and read its parameters."""
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.0)
    bounds.setHigh(1.0)
    if kind == "control":
        space = ob.SE2StateSpace()
        space.setBounds(bounds)
        return oc.SpaceInformation(space, _control_space(space))
    space = ob.DubinsStateSpace(1.0)
    space.setBounds(bounds)
    return ob.SpaceInformation(space)


def check_ompl_planner(name: str, options: dict) -> dict:
    """Check that OMPL planner ``name`` exists here and takes ``options``; return the options.

    Parameters
    ----------
    name : str
        A key of :data:`OMPL_PLANNERS`.
    options : dict
        OMPL parameters (``{"range": 2.0, "goal_bias": 0.1}``), as JSON data.

    Raises
    ------
    mprrt.errors.InvalidInputError
        An unknown planner (the message lists the supported ones), OMPL not installed, an
        unknown parameter (the message lists the planner's), one the bindings cannot set, or a
        value of the wrong type or range.
    """
    info = _info(name)
    _require(name)
    with _quiet():
        planner = _new_planner(info, _probe_space_information(info.kind))
        apply_options(planner, name, options)
    return options


# --- mprrt's validity checker, packed for cheap calls --------------------------------------------


# --- OMPL's problem ---------------------------------------------------------------------------------


def _bounded(space, world) -> None:
    xmin, xmax, ymin, ymax = (float(v) for v in world.bounds)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, xmin)
    bounds.setHigh(0, xmax)
    bounds.setLow(1, ymin)
    bounds.setHigh(1, ymax)
    space.setBounds(bounds)


def _control_space(space):
    cspace = oc.RealVectorControlSpace(space, 1)
    bounds = ob.RealVectorBounds(1)
    bounds.setLow(0.0)
    bounds.setHigh(1.0)
    cspace.setBounds(bounds)
    return cspace


def _set_pose(state, pose) -> None:
    state.setX(float(pose[0]))
    state.setY(float(pose[1]))
    state.setYaw(float(pose[2]))


def _goal_region(si, goal):
    """The problem's goal as OMPL's sampleable region: the disc and, when set, the heading window.

    ``distanceGoal`` is ``max(d, tolerance * e / yaw_tolerance)`` (``d`` the distance to the
    centre, ``e`` the heading error), so that it is within the threshold, the tolerance,
    exactly when the pose is in the region. Goal samples are uniform over the disc and the
    heading window (any heading without one), a little inside both.
    """
    gx, gy = (float(v) for v in goal.position)
    tol = float(goal.tolerance)
    yaw = None if goal.yaw is None else float(goal.yaw)
    ytol = None if goal.yaw_tolerance is None else float(goal.yaw_tolerance)
    shrink = 1.0 - 1e-9

    class _Goal(ob.GoalSampleableRegion):
        def __init__(self) -> None:
            super().__init__(si)
            self.setThreshold(tol)
            self._rng = ou.RNG()  # made after the seed is set: its samples repeat with it

        def distanceGoal(self, state) -> float:
            d = math.hypot(state.getX() - gx, state.getY() - gy)
            if yaw is None:
                return d
            return max(d, tol * abs(math.remainder(state.getYaw() - yaw, _TWO_PI)) / ytol)

        def sampleGoal(self, state) -> None:
            radius = shrink * tol * math.sqrt(self._rng.uniform01())
            angle = self._rng.uniformReal(-math.pi, math.pi)
            state.setX(gx + radius * math.cos(angle))
            state.setY(gy + radius * math.sin(angle))
            if yaw is None:
                state.setYaw(self._rng.uniformReal(-math.pi, math.pi))
            else:
                state.setYaw(math.remainder(yaw + shrink * self._rng.uniformReal(-ytol, ytol), _TWO_PI))

        def maxSampleCount(self) -> int:
            # How many goal states the planners that collect them (the bidirectional ones,
            # BIT*) draw in all; some draw that many at once, so it is not "unbounded".
            return _GOAL_SAMPLES

    return _Goal()


def _seeded(seed: int) -> None:
    """Seed OMPL's generators for this run (``seed + 1``: OMPL refuses 0).

    After the first run of a process OMPL says "random number generation already started",
    yet every generator made afterwards (the samplers of a new space information and planner,
    the goal's) is seeded from the new value: runs repeat. :func:`solve_ompl` silences the log.
    """
    ou.RNG.setSeed(int(seed) + 1)


# --- Dubins curves, rebuilt exactly -------------------------------------------------------------


# --- solving ------------------------------------------------------------------------------------


def _control_setup(problem, checker: PackedChecker, counter: list[int]):
    space = ob.SE2StateSpace()
    _bounded(space, problem.world)
    si = oc.SpaceInformation(space, _control_space(space))
    # A blocked motion ends here, where no pose is clear: the planner drops it.
    far = (float(problem.world.bounds[1]) + 1e3, float(problem.world.bounds[3]) + 1e3)
    last = [None, False]  # the propagator's last end pose and its verdict

    def propagate(state, control, _duration, result) -> None:
        counter[0] += 1
        row, x, y, yaw = checker.apply(state.getX(), state.getY(), state.getYaw(), control[0])
        if row < 0:
            x, y, yaw = far[0], far[1], 0.0
        result.setX(x)
        result.setY(y)
        result.setYaw(yaw)
        last[0] = (x, y, yaw)
        last[1] = row >= 0

    def is_valid(state) -> bool:
        pose = state_pose(state)
        if pose == last[0]:  # the end of the motion just applied, its samples just tested
            return last[1]
        return checker.pose_ok(*pose)

    si.setStatePropagator(propagate)
    si.setStateValidityChecker(is_valid)
    si.setPropagationStepSize(1.0)
    si.setMinMaxControlDuration(1, 1)
    return oc.SimpleSetup(si), si


def _control_path(problem, checker: PackedChecker, ompl_path):
    """The mprrt path of an OMPL control path: its rows, looked up again from its states."""
    from ..planning import Path

    states = ompl_path.getStates()
    controls = ompl_path.getControls()
    rows = []
    for state, control in zip(states[:-1], controls, strict=True):
        row = checker.apply(state.getX(), state.getY(), state.getYaw(), control[0])[0]
        if row < 0:  # the propagator accepted it; a mismatch is a bug, not a result
            raise RuntimeError(
                f"OMPL's path holds a motion from {state_pose(state)} that mprrt's checker refuses"
            )
        rows.append(row)
    return Path.from_indices(
        np.array(state_pose(states[0])), problem.primitives, rows, cost_model=problem.cost_model,
    )  # fmt: skip


def _geometric_setup(problem, checker: PackedChecker, radius: float):
    space = ob.DubinsStateSpace(radius)
    _bounded(space, problem.world)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    ss.setStateValidityChecker(lambda state: checker.pose_ok(state.getX(), state.getY(), state.getYaw()))
    si.setStateValidityCheckingResolution(check_spacing(problem, radius) / space.getMaximumExtent())
    return ss, si, space


def _ready(problem, info: OMPLPlanner, data: dict, ss, si):
    """Give the simple setup ``ss`` the problem's start states and goal and the planner with its
    options, and set it up (before the clock, as OMPL's benchmarks do); returns the planner."""
    for root in problem.clear_roots():
        state = si.allocState()
        _set_pose(state, root)
        ss.addStartState(state)
    ss.setGoal(_goal_region(si, problem.goal))
    planner = _new_planner(info, si)
    apply_options(planner, info.name, data["planner"]["options"])
    ss.setPlanner(planner)
    ss.setup()
    return planner


def _solve(problem, data: dict, timeout: float) -> dict:
    name = data["planner"]["name"]
    info = OMPL_PLANNERS[name]
    budget = data["budget"]
    time_limit, max_iterations = budget["time_limit"], budget["max_iterations"]
    clock = float(time_limit) if time_limit is not None else float(timeout)
    checker = checker_of(problem)
    counter = [0]
    if info.kind == "control":
        ss, si = _control_setup(problem, checker, counter)

        def build(ompl_path):
            return _control_path(problem, checker, ompl_path)

        def cost_of(ompl_path):
            return build(ompl_path).cost
    else:
        radius = dubins_radius(problem.primitives)
        ss, si, space = _geometric_setup(problem, checker, radius)

        def build(ompl_path):
            return dubins_path(problem, space, ompl_path.getStates(), radius)

        def cost_of(ompl_path):
            # The Dubins length, which the rebuilt path's cost is (to rounding), without
            # rebuilding a path each time the planner hands one over.
            return ompl_path.length()

    planner = _ready(problem, info, data, ss, si)
    pdef = ss.getProblemDefinition()
    watch = Watch(clock, max_iterations, counter, info.kind == "geometric")
    trace = None
    t0 = watch.t0 = time.perf_counter()
    if not info.anytime:
        status = ss.solve(ob.PlannerTerminationCondition(watch))
    else:
        trace = Trace(pdef, counter, cost_of, t0)
        status = solve_in_chunks(
            ss, ob.PlannerTerminationCondition, watch, trace, max_iterations, counter, t0
        )
    elapsed = time.perf_counter() - t0
    found = bool(pdef.hasExactSolution())
    path = None
    message = f"OMPL {name}: {status.asString()}"
    if found:
        solution = trace.best if trace is not None and trace.best is not None else ss.getSolutionPath()
        path = build(solution)
        if info.kind == "geometric" and not solution.check():
            message += "; OMPL's own check of its path fails (a motion it did not check)"
    data_out = ob.PlannerData(si)
    planner.getPlannerData(data_out)
    nodes = int(data_out.numVertices())
    if watch.stopped is not None:
        termination = watch.stopped
    else:
        termination = ("converged" if info.anytime else "goal") if found else "exhausted"
    timed_out = time_limit is None and termination == "time"
    return {
        "result": None,
        "path": path,
        "status": "timeout" if timed_out else ("found" if found else "not_found"),
        "termination": termination,
        "message": message,
        "iterations": int(counter[0]),
        "nodes": nodes,
        "anytime": info.anytime,
        "time_s": float(elapsed),
        "trace": None if trace is None else trace.cost_trace(),
    }


def solve_ompl(problem, data: dict, timeout: float) -> dict:
    """Run the OMPL planner of a sweep's run on its problem; the outcome as the runner takes it.

    Parameters
    ----------
    problem : mprrt.Problem
        The run's problem (its world, set, robot, start, goal and costs).
    data : dict
        The run's :class:`~mprrt.bench.config.RunSpec` data: ``planner`` (``name``, ``options``),
        ``budget`` (``time_limit``, ``max_iterations``) and ``seed`` are read.
    timeout : float
        The run's timeout: the clock of a run with an iteration budget alone.

    Returns
    -------
    dict
        ``result`` (None), ``path`` (a :class:`~mprrt.planning.Path` or None), ``status``
        (found, not_found, timeout, invalid_start, invalid_goal), ``termination`` (goal, time,
        iterations, converged, exhausted), ``message``, ``iterations``, ``nodes``, ``anytime``,
        ``time_s`` and ``trace`` (a :class:`~mprrt.planning.result.CostTrace` or None).

    Raises
    ------
    mprrt.errors.InvalidInputError
        OMPL not installed, an unknown planner or option, or an ``og.*`` planner with a set a
        Dubins car does not drive.
    """
    info = _info(data["planner"]["name"])
    _require(info.name)
    if info.kind == "geometric":
        dubins_radius(problem.primitives)  # refuse the set before anything runs
    status, message = problem.check()
    if status is not None:
        return {
            "result": None, "path": None, "status": status, "termination": None, "message": message,
            "iterations": 0, "nodes": 0, "anytime": info.anytime, "time_s": 0.0, "trace": None,
        }  # fmt: skip
    with _quiet():
        _seeded(data["seed"])
        return _solve(problem, data, timeout)
