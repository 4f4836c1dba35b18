"""OMPL's planners as rows of a sweep, with mprrt's map, validity checker, goal and budget.

With the ``[ompl]`` extra (the ``ompl`` PyPI package, 2.x nanobind bindings) a config may name
the planners of :data:`OMPL_PLANNERS`: OMPL's control planners (``oc.*``), whose controls are
the set's own primitives, and OMPL's geometric planners (``og.*``) in a forward-only Dubins
state space of the set's turning radius. Without OMPL this module imports all the same; only
:func:`check_ompl_planner` and :func:`solve_ompl` refuse, naming the extra.

The same validity checker
-------------------------
A state is valid when mprrt's certified pose test passes for the problem's robot, disc or
polygon: :func:`mprrt._core.kernels.pose_clear` on ``problem.checker.body`` (a disc's centre
clear by its radius plus half the set's sample spacing; a footprint by the checker's margins).
The compiled test is called through a small compiled wrapper that takes the body packed into
three flat arrays: numba unpacks each array of an argument on every call from Python, and the
body's thirty-odd arrays would cost some 15 microseconds a call, where the wrapper takes 2.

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
import itertools
import math
import re
import time
import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from .._core import kernels
from .._core.structs import Body, CollisionGrid, PrimitiveTable
from ..errors import InvalidInputError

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

# Setters whose names are not the parameter's in camel case.
_SETTERS = {
    "delay_collision_checking": "setDelayCC",
    "use_admissible_heuristic": "setAdmissibleCostToCome",
    "number_sampling_attempts": "setNumSamplingAttempts",
    "ordering_batch_size": "setBatchSize",
    "use_k_nearest": ("setKNearest", "setUseKNearest"),
    "failed_expansion_score_factor": "setFailedExpansionCellScoreFactor",
    "delay_rewiring_to_first_solution": "setDelayRewiringUntilInitialSolution",
    "drop_unconnected_samples_on_prune": "setDropSamplesOnPrune",
    "find_approximate_solutions": "setConsiderApproximateSolutions",
    "prune_threshold_as_fractional_cost_change": "setPruneThresholdFraction",
    "stop_on_each_solution_improvement": "setStopOnSolnImprovement",
    "use_graph_pruning": "setPruning",
    "use_just_in_time_sampling": "setJustInTimeSampling",
    "use_strict_queue_ordering": "setStrictQueueOrdering",
}
# Parameters whose values OMPL takes without complaint but which make no sense outside these.
_RANGES = {
    "goal_bias": (0.0, 1.0),
    "border_fraction": (0.0, 1.0),
    "min_valid_path_fraction": (0.0, 1.0),
    "range": (0.0, math.inf),
    "rewire_factor": (0.0, math.inf),
    "radius_multiplier": (0.0, math.inf),
}
#: An anytime run solves in chunks of this fraction of the time so far, and at least this long.
_CHUNK_FRACTION = 0.05
_MIN_CHUNK = 0.002
_MIN_CHUNK_ITERATIONS = 20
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


def _declared(planner) -> dict[str, str]:
    """The planner's parameters as ``printSettings`` lists them: ``{name: current value}``."""
    return dict(re.findall(r"^(\w+) = (.*)$", planner.printSettings(), re.M))


def _setter(planner, param: str):
    names = _SETTERS.get(param, ())
    names = (names,) if isinstance(names, str) else names
    for attr in (*names, "set" + "".join(w.capitalize() for w in param.split("_"))):
        if hasattr(planner, attr):
            return getattr(planner, attr)
    return None


def _settable(planner) -> list[str]:
    return sorted(p for p in _declared(planner) if _setter(planner, p) is not None)


def _converted(name: str, param: str, value: Any, setter) -> Any:
    """``value`` as the setter's argument type (read from its signature), checked."""
    match = re.search(r"\(self, \w+: (\w+)\)", setter.__doc__ or "")
    kind = match.group(1) if match else "float"
    where = f"{name} option {param!r}"
    if kind == "bool":
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.lower() in ("true", "false", "1", "0"):
            return value.lower() in ("true", "1")
        raise InvalidInputError(f"{where} must be true or false, got {value!r}")
    if isinstance(value, bool):
        raise InvalidInputError(f"{where} must be a number, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{where} must be a number, got {value!r}") from None
    low, high = _RANGES.get(param, (-math.inf, math.inf))
    if not (math.isfinite(number) and low <= number <= high):
        span = f"from {low:g} to {high:g}" if math.isfinite(high) else f"at least {low:g}"
        raise InvalidInputError(f"{where} must be a finite number {span}, got {value!r}")
    if kind == "int":
        if number != int(number) or number < 0:
            raise InvalidInputError(f"{where} must be a whole number >= 0, got {value!r}")
        return int(number)
    return number


def _apply_options(planner, name: str, options: dict) -> None:
    from ..planning.options import OptionError  # (names its parameter, for a config to say where)

    declared = _declared(planner)
    for param, value in options.items():
        if param not in declared:
            listed = ", ".join(sorted(declared)) or "none"
            raise OptionError(param, f"{name} has no parameter {param!r}: its parameters are {listed}")
        setter = _setter(planner, param)
        if setter is None:
            settable = ", ".join(_settable(planner)) or "none"
            raise OptionError(
                param,
                f"{name} parameter {param!r} cannot be set: OMPL's Python bindings do not expose its "
                f"setter (those that can be set: {settable})",
            )
        try:
            converted = _converted(name, param, value, setter)
        except InvalidInputError as exc:
            raise OptionError(param, str(exc)) from None
        setter(converted)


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
        _apply_options(planner, name, options)
    return options


# --- mprrt's validity checker, packed for cheap calls --------------------------------------------

_BODY_FIELDS = (
    "outer",
    "inner",
    "cover",
    "discs",
    "coarse",
    "edge",
    "centres",
    "starts",
    "points",
    "use_inner",
)
_TABLE_FIELDS = (
    "ends",
    "samples",
    "counts",
    "costs",
    "reach",
    "bin_starts",
    "bin_yaws",
    "directions",
    "gear",
)
# Slots of the span table: five per collision grid (cf, ci, margin, gmeta, rows) for the body's
# five grids, then the body's arrays, then the primitive table's.
_S_DISCS, _S_CENTRES, _S_STARTS, _S_POINTS, _S_INNER = range(25, 30)
_S_ENDS, _S_SAMPLES, _S_COUNTS, _S_COSTS, _S_REACH, _S_BIN_STARTS, _S_BIN_YAWS, _S_DIRS, _S_GEAR = range(
    30, 39
)
_N_SLOTS = 39


class _Packer:
    """Arrays laid end to end in one float64, one int64 and one int32 buffer, with a table of
    their spans; an array met twice (a disc's one grid, five times) is stored once."""

    def __init__(self) -> None:
        self.parts: dict[str, list[np.ndarray]] = {"f": [], "i": [], "r": []}
        self.size = {"f": 0, "i": 0, "r": 0}
        self.seen: dict[tuple[int, str], tuple[int, int]] = {}
        self.spans = np.zeros((_N_SLOTS, 2), dtype=np.int64)
        self.keep: list[Any] = []  # the arrays whose ids key ``seen`` stay alive

    def put(self, slot: int, array: Any, buffer: str) -> None:
        dtype = {"f": np.float64, "i": np.int64, "r": np.int32}[buffer]
        key = (id(array), buffer)
        if key not in self.seen:
            flat = np.ascontiguousarray(np.asarray(array, dtype=dtype).reshape(-1))
            lo = self.size[buffer]
            self.parts[buffer].append(flat)
            self.size[buffer] += len(flat)
            self.seen[key] = (lo, lo + len(flat))
            self.keep.append(array)
        self.spans[slot] = self.seen[key]

    def buffers(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        out = []
        for buffer, dtype in (("f", np.float64), ("i", np.int64), ("r", np.int32)):
            parts = self.parts[buffer]
            out.append(np.concatenate(parts) if parts else np.zeros(1, dtype=dtype))
        return (*out, self.spans)


def _pack(body, table) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The checker's body and the set's table as ``(floats, ints, int32s, spans)``."""
    if Body._fields != _BODY_FIELDS or PrimitiveTable._fields != _TABLE_FIELDS:  # pragma: no cover
        raise RuntimeError("mprrt's kernel structs changed: update mprrt.bench.ompl_planners._pack")
    packer = _Packer()
    for g, grid in enumerate((body.outer, body.inner, body.cover, body.coarse, body.edge)):
        packer.put(5 * g, grid.cf, "f")
        packer.put(5 * g + 1, grid.ci, "i")
        packer.put(5 * g + 2, [grid.margin], "f")
        packer.put(5 * g + 3, grid.gmeta, "f")
        packer.put(5 * g + 4, grid.rows, "r")
    packer.put(_S_DISCS, body.discs, "f")
    packer.put(_S_CENTRES, body.centres, "f")
    packer.put(_S_STARTS, body.starts, "i")
    packer.put(_S_POINTS, body.points, "f")
    packer.put(_S_INNER, [int(body.use_inner)], "i")
    packer.put(_S_ENDS, table.ends, "f")
    packer.put(_S_SAMPLES, table.samples, "f")
    packer.put(_S_COUNTS, table.counts, "i")
    packer.put(_S_COSTS, table.costs, "f")
    packer.put(_S_REACH, [table.reach], "f")
    packer.put(_S_BIN_STARTS, table.bin_starts, "i")
    packer.put(_S_BIN_YAWS, table.bin_yaws, "f")
    packer.put(_S_DIRS, table.directions, "i")
    packer.put(_S_GEAR, [table.gear], "f")
    return packer.buffers()


def _kernels_stamp() -> int:
    """A number that changes with the source of the kernels and structs the wrappers inline."""
    import hashlib
    from pathlib import Path as FilePath

    from .._core import structs

    digest = hashlib.sha256()
    for module in (kernels, structs):
        digest.update(FilePath(module.__file__).read_bytes())
    return int(digest.hexdigest()[:15], 16)


@njit
def _grid(f, i, r, spans, g):
    k = 5 * g
    return CollisionGrid(
        f[spans[k, 0] : spans[k, 1]], i[spans[k + 1, 0] : spans[k + 1, 1]], f[spans[k + 2, 0]],
        f[spans[k + 3, 0] : spans[k + 3, 1]], r[spans[k + 4, 0] : spans[k + 4, 1]],
    )  # fmt: skip


@njit
def _rows_of(f, spans, slot, width):
    lo, hi = spans[slot, 0], spans[slot, 1]
    return f[lo:hi].reshape((hi - lo) // width, width)


@njit
def _unpack_body(f, i, r, spans):
    return Body(
        _grid(f, i, r, spans, 0), _grid(f, i, r, spans, 1), _grid(f, i, r, spans, 2),
        _rows_of(f, spans, _S_DISCS, 2), _grid(f, i, r, spans, 3), _grid(f, i, r, spans, 4),
        _rows_of(f, spans, _S_CENTRES, 2), i[spans[_S_STARTS, 0] : spans[_S_STARTS, 1]],
        _rows_of(f, spans, _S_POINTS, 2), i[spans[_S_INNER, 0]] != 0,
    )  # fmt: skip


@njit
def _unpack_table(f, i, spans):
    counts = i[spans[_S_COUNTS, 0] : spans[_S_COUNTS, 1]]
    n = counts.shape[0]
    lo, hi = spans[_S_SAMPLES, 0], spans[_S_SAMPLES, 1]
    return PrimitiveTable(
        _rows_of(f, spans, _S_ENDS, 3), f[lo:hi].reshape(n, (hi - lo) // (3 * n), 3), counts,
        f[spans[_S_COSTS, 0] : spans[_S_COSTS, 1]], f[spans[_S_REACH, 0]],
        i[spans[_S_BIN_STARTS, 0] : spans[_S_BIN_STARTS, 1]], f[spans[_S_BIN_YAWS, 0] : spans[_S_BIN_YAWS, 1]],
        i[spans[_S_DIRS, 0] : spans[_S_DIRS, 1]], f[spans[_S_GEAR, 0]],
    )  # fmt: skip


def _compile_entry_points():
    """The two compiled calls OMPL's callbacks make, cached on disk.

    They inline kernels from another file, and numba's cache checks only the file of the
    function it caches (see :mod:`mprrt._core.kernels`). Its key does hash a function's
    closure, though: each closes over a stamp of the kernels' source, so a change there
    compiles them afresh (some 8 s, once) instead of running stale code.
    """
    stamp = _kernels_stamp()

    @njit(cache=True)
    def pose_ok(x, y, th, f, i, r, spans):
        """mprrt's certified pose test (:func:`kernels.pose_clear`) of the packed body."""
        if stamp < 0:  # never: the stamp is read so that it belongs to the cache key
            return False
        return kernels.pose_clear(x, y, th, _unpack_body(f, i, r, spans))

    @njit(cache=True)
    def apply_control(x, y, th, u, f, i, r, spans):
        """The primitive that control ``u`` selects at (x, y, th), and where it ends:
        ``(row, x, y, yaw)``, with row -1 when a sample of it is not clear (mprrt's test)."""
        if stamp < 0:
            return -1, x, y, th
        body = _unpack_body(f, i, r, spans)
        prims = _unpack_table(f, i, spans)
        first, stop = kernels.bin_rows(th, prims)
        n = stop - first
        p = first + min(max(int(u * n), 0), n - 1)
        if not kernels.primitive_free(x, y, th, p, prims, body):
            return -1, x, y, th
        c = math.cos(th)
        s = math.sin(th)
        ex = prims.ends[p, 0]
        ey = prims.ends[p, 1]
        return p, x + c * ex - s * ey, y + s * ex + c * ey, kernels.wrap(th + prims.ends[p, 2])

    return pose_ok, apply_control


_ENTRY_POINTS: list = []


def _entry_points():
    if not _ENTRY_POINTS:
        _ENTRY_POINTS.extend(_compile_entry_points())
    return _ENTRY_POINTS


class _Checker:
    """mprrt's validity checker of a problem, as Python callables for OMPL's callbacks."""

    def __init__(self, problem) -> None:
        from ..planning._common import primitive_table

        self.packed = _pack(problem.checker.body, primitive_table(problem))
        self._pose_ok, self._apply = _entry_points()
        # Compile now (once a process), before any clock starts.
        x, y, yaw = (float(v) for v in problem.start)
        self.pose_ok(x, y, yaw)
        self.apply(x, y, yaw, 0.0)

    def pose_ok(self, x: float, y: float, yaw: float) -> bool:
        return bool(self._pose_ok(x, y, yaw, *self.packed))

    def apply(self, x: float, y: float, yaw: float, u: float) -> tuple[int, float, float, float]:
        return self._apply(x, y, yaw, u, *self.packed)


_CHECKERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _checker(problem) -> _Checker:
    """The problem's packed checker, made once (a sweep's worker keeps its problems)."""
    if problem not in _CHECKERS:
        _CHECKERS[problem] = _Checker(problem)
    return _CHECKERS[problem]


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


def _pose(state) -> tuple[float, float, float]:
    return state.getX(), state.getY(), state.getYaw()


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


def dubins_radius(pset) -> float:
    """The Dubins car's turning radius for ``pset``: its tightest arc's, ``1 / max |curvature|``.

    Raises
    ------
    mprrt.errors.InvalidInputError
        For a set that a forward-only Dubins car does not drive: a primitive that is not an
        ``arc`` (an in-place turn, a sampled one), one that reverses, or no curved arc at all.
    """
    curvatures = []
    for prim in pset:
        if prim.kind != "arc" or prim.direction != 1:
            what = "reverses" if prim.kind == "arc" else f"is a {prim.kind} primitive"
            raise InvalidInputError(
                f"og.* planners drive a forward-only Dubins car, made of the set's arcs: primitive "
                f"{prim.name!r} of set {pset.name!r} {what}; plan this set with an oc.* planner"
            )
        curvatures.append(abs(float(prim.curvature)))
    if max(curvatures) <= 0.0:
        raise InvalidInputError(
            f"og.* planners drive a Dubins car of the set's tightest turning radius: set {pset.name!r} "
            "has straights only; plan it with an oc.* planner"
        )
    return 1.0 / max(curvatures)


def _check_spacing(problem, radius: float) -> float:
    """Longest stretch of a Dubins curve between the states OMPL checks, so that the pose rule
    certifies it: the set's sample spacing for a disc; for a footprint, the motion bound over
    ``1 + reach / radius``, as a body point moves that much more than the centre on an arc."""
    checker = problem.checker
    if problem.robot.shape == "polygon":
        return checker.motion / (1.0 + problem.robot.reach / radius)
    return checker.spacing


# --- Dubins curves, rebuilt exactly -------------------------------------------------------------


def _angle(a: float) -> float:
    """``a`` in [0, 2 pi), with values a hair under 2 pi (rounding of a zero turn) taken as 0."""
    a = math.fmod(a, _TWO_PI)
    if a < 0.0:
        a += _TWO_PI
    return 0.0 if a > _TWO_PI - 1e-9 else a


def _centre(pose, turn: int, radius: float) -> tuple[float, float]:
    """Centre of the turning circle of ``pose`` to the left (+1) or right (-1)."""
    x, y, th = pose
    return x - turn * radius * math.sin(th), y + turn * radius * math.cos(th)


def dubins_words(a, b, radius: float) -> list[list[tuple[int, float]]]:
    """Every Dubins curve from pose ``a`` to pose ``b``: pieces ``(turn, length)``, turn +1 left,
    -1 right, 0 straight.

    The four words of two arcs and a tangent (LSL, RSR, LSR, RSL, where they exist) and the
    three-arc words (LRL, RLR), with both positions of the middle circle. The shortest is the
    Dubins path; which of equals OMPL took is settled by :func:`_dubins_pieces`.
    """
    out = []
    for t1, t2 in ((1, 1), (-1, -1), (1, -1), (-1, 1)):
        c1, c2 = _centre(a, t1, radius), _centre(b, t2, radius)
        vx, vy = c2[0] - c1[0], c2[1] - c1[1]
        dist = math.hypot(vx, vy)
        if t1 == t2:  # outer tangent, as long as the centres are apart
            straight = dist
            heading = math.atan2(vy, vx) if dist > 0.0 else a[2]
        else:  # inner tangent: (c2 - c1) is the straight plus 2 radius across it
            if dist < 2.0 * radius:
                continue
            straight = math.sqrt(max(dist * dist - 4.0 * radius * radius, 0.0))
            heading = math.atan2(vy, vx) + t1 * math.atan2(2.0 * radius, straight)
        first = _angle(t1 * (heading - a[2]))
        last = _angle(t2 * (b[2] - heading))
        out.append([(t1, radius * first), (0, straight), (t2, radius * last)])
    for turn in (1, -1):
        c1, c3 = _centre(a, turn, radius), _centre(b, turn, radius)
        vx, vy = c3[0] - c1[0], c3[1] - c1[1]
        dist = math.hypot(vx, vy)
        if not 0.0 < dist <= 4.0 * radius:
            continue
        h = math.sqrt(max(4.0 * radius * radius - 0.25 * dist * dist, 0.0))
        for side in (1.0, -1.0):
            c2 = (c1[0] + 0.5 * vx - side * h * vy / dist, c1[1] + 0.5 * vy + side * h * vx / dist)
            # Headings where the middle circle touches the first and the last.
            h1 = math.atan2(c2[1] - c1[1], c2[0] - c1[0]) + turn * 0.5 * math.pi
            h2 = math.atan2(c2[1] - c3[1], c2[0] - c3[0]) + turn * 0.5 * math.pi
            out.append([
                (turn, radius * _angle(turn * (h1 - a[2]))),
                (-turn, radius * _angle(turn * (h1 - h2))),
                (turn, radius * _angle(turn * (b[2] - h2))),
            ])  # fmt: skip
    return out


def _along(a, word, radius: float, s: float) -> tuple[float, float, float]:
    """The pose ``s`` along ``word`` from ``a``."""
    x, y, th = a
    for turn, length in word:
        d = min(s, length)
        s -= d
        if turn == 0:
            x, y = x + d * math.cos(th), y + d * math.sin(th)
        else:
            k = turn / radius
            end = th + k * d
            x, y, th = x + (math.sin(end) - math.sin(th)) / k, y - (math.cos(end) - math.cos(th)) / k, end
        if s <= 0.0:
            break
    return x, y, th


def _dubins_pieces(space, s1, s2, radius: float) -> list[tuple[int, float]]:
    """OMPL's Dubins curve from state ``s1`` to ``s2``, as pieces ``(turn, length)``.

    Raises
    ------
    RuntimeError
        When no Dubins word has OMPL's length and agrees with OMPL's interpolation.
    """
    a, b = _pose(s1), _pose(s2)
    length = space.distance(s1, s2)
    scale = max(1.0, abs(a[0]), abs(a[1]), abs(b[0]), abs(b[1]), length)
    if length <= 1e-12 * scale:
        return []
    probe = space.allocState()
    checks = []
    for t in (0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0):
        space.interpolate(s1, s2, t, probe)
        checks.append((t, _pose(probe)))
    words = sorted(dubins_words(a, b, radius), key=lambda w: abs(sum(p[1] for p in w) - length))
    for word in words:
        total = sum(p[1] for p in word)
        if abs(total - length) > _DUBINS_TOL * scale:
            break
        for t, (x, y, th) in checks:
            px, py, pth = _along(a, word, radius, t * total)
            if (
                math.hypot(px - x, py - y) > _DUBINS_TOL * scale
                or abs(math.remainder(pth - th, _TWO_PI)) > 1e-6
            ):
                break
        else:
            return [(turn, piece) for turn, piece in word if piece > 1e-12 * scale]
    raise RuntimeError(
        f"could not rebuild OMPL's Dubins curve from {a} to {b} (length {length:.9g}) as arcs and a straight"
    )


def _dubins_path(problem, space, states, radius: float):
    """The Dubins path through OMPL's ``states`` as an mprrt path of exact arcs and straights."""
    from ..planning import Path
    from ..primitives import MotionPrimitive, PrimitiveSet
    from ..primitives.primitive import DEFAULT_SPACING

    pieces = [p for s1, s2 in itertools.pairwise(states) for p in _dubins_pieces(space, s1, s2, radius)]
    start = np.array(_pose(states[0]))
    if not pieces:
        return Path.from_indices(start, problem.primitives, [])
    prims = [
        MotionPrimitive.arc(f"dubins{k}{'LSR'[1 - turn]}", turn / radius, length, spacing=DEFAULT_SPACING)
        for k, (turn, length) in enumerate(_dubins_chunks(pieces, radius))
    ]
    pset = PrimitiveSet(prims, name=f"{problem.primitives.name} Dubins r={radius:g}")
    return Path.from_indices(start, pset, np.arange(len(prims)), cost_model=problem.cost_model)


def _dubins_chunks(pieces: list[tuple[int, float]], radius: float) -> list[tuple[int, float]]:
    """The Dubins pieces ``(turn, length)`` cut into equal parts short enough that the set they
    make fits :data:`MAX_SET_SAMPLES` at the default spacing (every primitive is padded to the
    longest one's samples, so one long straight would otherwise pad all the others).

    Raises
    ------
    mprrt.errors.InvalidInputError
        For a path too long to sample at the default spacing within that limit.
    """
    from ..primitives.primitive import DEFAULT_SPACING, MAX_HEADING_STEP
    from ..primitives.primitive_set import MAX_SET_SAMPLES

    step = min(DEFAULT_SPACING, radius * MAX_HEADING_STEP)  # an arc's samples: dense in heading too

    def rows(chunk: float) -> int:
        return sum(math.ceil(length / chunk) for _, length in pieces) * (math.ceil(chunk / step) + 1)

    chunk = max(length for _, length in pieces)
    while rows(chunk) > MAX_SET_SAMPLES and chunk > DEFAULT_SPACING:
        chunk /= 2.0
    if rows(chunk) > MAX_SET_SAMPLES:
        total = sum(length for _, length in pieces)
        raise InvalidInputError(
            f"OMPL's Dubins path is {total:.6g} long: more than {MAX_SET_SAMPLES} samples at the path "
            f"file's spacing of {DEFAULT_SPACING:g}"
        )
    out = []
    for turn, length in pieces:
        parts = math.ceil(length / chunk)
        out.extend([(turn, length / parts)] * parts)
    return out


# --- solving ------------------------------------------------------------------------------------


class _Watch:
    """The termination condition OMPL's planners evaluate: the budget (clock and iterations),
    and the end of the current chunk of an anytime run (:attr:`until`)."""

    def __init__(
        self, clock: float, max_iterations: int | None, counter: list[int], count_calls: bool
    ) -> None:
        self.clock = clock
        self.max_iterations = max_iterations
        self.counter = counter
        self.count_calls = count_calls  # the evaluations are the iterations (og.*)
        self.t0 = time.perf_counter()
        self.until = math.inf  # the current chunk's end: a time, and an iteration count
        self.until_iteration = math.inf
        self.stopped: str | None = None  # the budget that ran out
        self.fired = False  # the last evaluation said stop

    def __call__(self) -> bool:
        if self.count_calls:
            self.counter[0] += 1
        now = time.perf_counter()
        if self.stopped is None:
            if self.max_iterations is not None and self.counter[0] >= self.max_iterations:
                self.stopped = "iterations"
            elif now - self.t0 >= self.clock:
                self.stopped = "time"
        self.fired = self.stopped is not None or now >= self.until or self.counter[0] >= self.until_iteration
        return self.fired


class _Trace:
    """Each improvement of the best exact solution: time, iteration and cost, and the best
    solution (OMPL's path object, rebuilt as an mprrt path once, at the end)."""

    def __init__(self, pdef, counter: list[int], cost_of, t0: float) -> None:
        self.pdef = pdef
        self.counter = counter
        self.cost_of = cost_of  # OMPL solution path -> its mprrt cost
        self.seen = 0
        self.t0 = t0
        self.times: list[float] = []
        self.iterations: list[int] = []
        self.costs: list[float] = []
        self.best = None

    def __call__(self) -> None:
        count = self.pdef.getSolutionCount()
        if count == self.seen:
            return
        self.seen = count
        if not self.pdef.hasExactSolution():
            return
        solution = self.pdef.getSolutionPath()
        cost = self.cost_of(solution)
        if not self.costs or cost < self.costs[-1]:
            self.times.append(time.perf_counter() - self.t0)
            self.iterations.append(self.counter[0])
            self.costs.append(cost)
            self.best = solution

    def cost_trace(self):
        from ..planning.result import CostTrace

        if not self.costs:
            return None
        return CostTrace(
            np.array(self.times), np.array(self.iterations, dtype=np.int64), np.array(self.costs)
        )


def _control_setup(problem, checker: _Checker, counter: list[int]):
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
        pose = _pose(state)
        if pose == last[0]:  # the end of the motion just applied, its samples just tested
            return last[1]
        return checker.pose_ok(*pose)

    si.setStatePropagator(propagate)
    si.setStateValidityChecker(is_valid)
    si.setPropagationStepSize(1.0)
    si.setMinMaxControlDuration(1, 1)
    return oc.SimpleSetup(si), si


def _control_path(problem, checker: _Checker, ompl_path):
    """The mprrt path of an OMPL control path: its rows, looked up again from its states."""
    from ..planning import Path

    states = ompl_path.getStates()
    controls = ompl_path.getControls()
    rows = []
    for state, control in zip(states[:-1], controls, strict=True):
        row = checker.apply(state.getX(), state.getY(), state.getYaw(), control[0])[0]
        if row < 0:  # the propagator accepted it; a mismatch is a bug, not a result
            raise RuntimeError(f"OMPL's path holds a motion from {_pose(state)} that mprrt's checker refuses")
        rows.append(row)
    return Path.from_indices(np.array(_pose(states[0])), problem.primitives, rows, cost_model=problem.cost_model)


def _geometric_setup(problem, checker: _Checker, radius: float):
    space = ob.DubinsStateSpace(radius)
    _bounded(space, problem.world)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    ss.setStateValidityChecker(lambda state: checker.pose_ok(state.getX(), state.getY(), state.getYaw()))
    si.setStateValidityCheckingResolution(_check_spacing(problem, radius) / space.getMaximumExtent())
    return ss, si, space


def _solve(problem, data: dict, timeout: float) -> dict:
    name = data["planner"]["name"]
    info = OMPL_PLANNERS[name]
    budget = data["budget"]
    time_limit, max_iterations = budget["time_limit"], budget["max_iterations"]
    clock = float(time_limit) if time_limit is not None else float(timeout)
    checker = _checker(problem)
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
            return _dubins_path(problem, space, ompl_path.getStates(), radius)

        def cost_of(ompl_path):
            # The Dubins length, which the rebuilt path's cost is (to rounding), without
            # rebuilding a path each time the planner hands one over.
            return ompl_path.length()

    for root in problem.clear_roots():
        state = si.allocState()
        _set_pose(state, root)
        ss.addStartState(state)
    ss.setGoal(_goal_region(si, problem.goal))
    planner = _new_planner(info, si)
    _apply_options(planner, name, data["planner"]["options"])
    ss.setPlanner(planner)
    ss.setup()  # before the clock, as OMPL's benchmarks do
    pdef = ss.getProblemDefinition()
    watch = _Watch(clock, max_iterations, counter, info.kind == "geometric")
    trace = None
    t0 = watch.t0 = time.perf_counter()
    if not info.anytime:
        status = ss.solve(ob.PlannerTerminationCondition(watch))
    else:
        # OMPL's optimizing planners publish their best path when solve returns, so solve in
        # chunks (each goes on with the same tree), each a twentieth of the time so far: the
        # trace's times are then within 5 % of when each improvement was found. Under an
        # iteration budget the chunks are of iterations instead, so that the run repeats.
        trace = _Trace(pdef, counter, cost_of, t0)
        while True:
            if max_iterations is not None:
                watch.until_iteration = counter[0] + max(
                    _MIN_CHUNK_ITERATIONS, math.ceil(_CHUNK_FRACTION * counter[0])
                )
            else:
                now = time.perf_counter()
                watch.until = now + max(_MIN_CHUNK, _CHUNK_FRACTION * (now - t0))
            watch.fired = False
            # A new condition each time: one that has said stop says so for ever.
            status = ss.solve(ob.PlannerTerminationCondition(watch))
            trace()
            if watch.stopped is not None or not watch.fired:  # the budget, or the planner, ended
                break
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
