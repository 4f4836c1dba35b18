"""validate() of a planning result, and validate_path() of a path without a problem."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InvalidInputError
from ..robot import Robot
from .clearance import _clearance_problems
from .footprint import _footprint_problems, _read_vertices
from .geometry import _compose, _pose_error, _wrap
from .motions import _bin_problem, _Motion, _motion, _path_cost, _Prim, _prim_from_object
from .report import DEFAULT_HEADING_TOLERANCE, SLACK, ValidationReport, _fmt

if TYPE_CHECKING:
    from ..planning import Goal, Path, PlanResult
    from ..world import World


def _goal_problems(
    final: np.ndarray,
    position: np.ndarray,
    tolerance: float,
    yaw: float | None,
    yaw_tolerance: float | None,
    problems: list[str],
) -> bool:
    """Append a problem if ``final`` is outside the goal region; return whether it is inside."""
    reached = True
    dist = math.hypot(final[0] - position[0], final[1] - position[1])
    if not dist <= tolerance + SLACK:
        problems.append(
            f"goal not reached: final pose {_fmt(final)} is {dist:.6g} from the goal "
            f"{_fmt(position)} (tolerance {tolerance:g})"
        )
        reached = False
    if yaw is not None:
        tol = DEFAULT_HEADING_TOLERANCE if yaw_tolerance is None else yaw_tolerance
        err = float(abs(_wrap(final[2] - yaw)))
        if not err <= tol + SLACK:
            problems.append(
                f"goal heading not reached: final heading {final[2]:.6g} is {err:.6g} rad from "
                f"{yaw:.6g} (tolerance {tol:.6g})"
            )
            reached = False
    return reached


def _finite_pose(value: Any) -> np.ndarray | None:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        return None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        return None
    return arr


def _finite_position(value: Any) -> np.ndarray | None:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        return None
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        return None
    return arr


def validate(result: PlanResult, *, atol: float = 1e-6) -> ValidationReport:
    """Check a planned path against the problem it solves, independently of the planner.

    The path's chain, its continuous clearance for the problem's robot in the problem's world,
    its start (the problem's, at any heading when the start heading is free,
    :attr:`mprrt.Problem.start_heading_free`), its goal, and its cost under the problem's cost
    model: ``reverse_penalty`` times the cost of each reverse primitive, plus
    ``gear_change_penalty`` at each change of direction. A polygon robot's footprint is
    certified clear along every motion by :mod:`mprrt.validate.footprint`. A heading-dependent
    set's segments must each use a primitive of the bin of their start heading (the nearest of
    the set's ``bin_headings``). For a path without a problem, see :func:`validate_path`.

    Parameters
    ----------
    result : mprrt.PlanResult
        A fresh plan (:func:`mprrt.plan`) or one read from a path file
        (:func:`mprrt.load_plan`); read through ``problem`` and ``path`` (and ``status``).
    atol : float
        Tolerance of the pose comparisons, in map units for positions and radians for headings.

    Returns
    -------
    ValidationReport
        Problems name the segment and what failed; malformed input gives problems, not
        exceptions. A result without a path gives a report that is not ok and names its status.

    Raises
    ------
    mprrt.errors.InvalidInputError
        For a ``result`` that is not a planning result (it has no ``problem`` and ``path``).

    Examples
    --------
    >>> import mprrt
    >>> from mprrt.primitives import car_set
    >>> from mprrt.world import Wall, World
    >>> world = World([0, 10, 0, 10], walls=[Wall([[5, 0], [5, 6]], 0.1)])
    >>> problem = mprrt.Problem(world, car_set([(45, 1.0)], 1.0), [1.0, 8.0, 0.0], [8.0, 8.0])
    >>> report = validate(mprrt.plan(problem, seed=0))
    >>> report.ok, report.reached_goal
    (True, True)
    """
    if not (hasattr(result, "problem") and hasattr(result, "path")):
        raise InvalidInputError(
            f"validate() takes a planning result (mprrt.plan, mprrt.load_plan), got {type(result).__name__}: "
            "for a path alone, use validate_path(path, world, robot)"
        )
    problem = result.problem
    if result.path is None:
        status = getattr(result, "status", None)
        status = getattr(status, "value", status)
        return ValidationReport(False, (f"the result has no path (status {status})",), -math.inf, False)
    # A free start heading leaves the path its own start heading: check the position only.
    start = problem.start[:2] if problem.start_heading_free else problem.start
    model = (getattr(problem, "reverse_penalty", 1.0), getattr(problem, "gear_change_penalty", 0.0))
    return _check_path(result.path, problem.world, problem.robot, problem.goal, start, atol, model)


def validate_path(
    path: Path,
    world: World,
    robot: Robot,
    *,
    goal: Goal | None = None,
    start: Sequence[float] | np.ndarray | None = None,
    atol: float = 1e-6,
) -> ValidationReport:
    """Check a path that has no problem of its own: its chain and its continuous clearance for
    ``robot`` in ``world`` and, when given, its goal and start. The checks are those of
    :func:`validate`, but for the cost model, which a bare path's problem would give.

    Parameters
    ----------
    path : mprrt.planning.Path
        Read through ``start``, ``primitive_set``, ``indices`` and ``nodes`` only.
    world : mprrt.world.World
        Read through ``bounds``, ``walls``, ``polygons`` and ``grid`` (its cells, resolution
        and origin) only.
    robot : mprrt.Robot
        A disc (``Robot.disc(radius)``) or a polygon robot.
    goal : mprrt.planning.Goal, optional
        When given, the final pose must lie in it.
    start : array_like, shape (3,) or (2,), optional
        When given, the path must start there; a position ``[x, y]`` alone means a free start
        heading, any heading.
    atol : float
        Tolerance of the pose comparisons, in map units for positions and radians for headings.

    Returns
    -------
    ValidationReport
        As :func:`validate`.

    Raises
    ------
    mprrt.errors.InvalidInputError
        For a ``robot`` that is not a :class:`mprrt.Robot` (a number is not a disc here: give
        ``Robot.disc(radius)``), or a planning result given as ``path``.

    Examples
    --------
    >>> import mprrt
    >>> from mprrt.planning import Path
    >>> from mprrt.primitives import car_set
    >>> from mprrt.world import Wall, World
    >>> world = World([0, 10, 0, 10], walls=[Wall([[5, 0], [5, 6]], 0.1)])
    >>> path = Path.from_indices([1.0, 8.0, 0.0], car_set([(45, 1.0)], 1.0), [0, 0, 0])
    >>> report = validate_path(path, world, mprrt.Robot.disc(0.5))
    >>> report.ok, round(report.min_clearance, 6)
    (True, 1.0)

    A polygon footprint is swept along each motion (its rear corners are 0.7 from the left bound):

    >>> car = mprrt.Robot.polygon([[-0.3, -0.3], [0.9, -0.3], [0.9, 0.3], [-0.3, 0.3]])
    >>> report = validate_path(path, world, car)
    >>> report.ok, round(report.min_clearance, 6)
    (True, 0.7)
    """
    if hasattr(path, "problem"):
        raise InvalidInputError(
            "validate_path() takes a path: a planning result is checked by validate(result), "
            "with the world, robot, start and goal it carries"
        )
    if not isinstance(robot, Robot):
        raise InvalidInputError(
            f"validate_path(path, world, robot): robot must be a mprrt.Robot (for a disc: "
            f"Robot.disc(radius)), got {robot!r}"
        )
    return _check_path(path, world, robot, goal, start, atol)


def _body(robot: Robot, problems: list[str]) -> tuple[float, np.ndarray | None]:
    """The disc radius to keep clear by, or a polygon footprint's vertices (read again and
    checked, not trusted)."""
    if not isinstance(robot, Robot):  # fail closed: a result's problem is read, not trusted
        problems.append(f"the robot must be a mprrt.Robot, got {robot!r}")
        return 0.0, None
    if robot.shape == "polygon":
        verts, problem = _read_vertices(robot.vertices, "robot footprint")
        if problem:
            problems.append(problem)
            return 0.0, None
        return 0.0, verts
    if robot.shape != "disc":  # fail closed: an unknown shape is not certified as a disc
        problems.append(f"the validator checks disc and polygon robots, got a {robot.shape!r} robot")
    return float(robot.reach), None  # a disc's reach is its radius


def _check_path(
    path: Path,
    world: World,
    robot: Robot,
    goal: Goal | None,
    start: Sequence[float] | np.ndarray | None,
    atol: float,
    cost_model: tuple[Any, Any] | None = None,
) -> ValidationReport:
    """:func:`validate` of a path, once the world, robot, goal and start are known; with a
    ``cost_model`` ``(reverse_penalty, gear_change_penalty)``, ``path.cost`` is checked too."""
    problems: list[str] = []
    radius, footprint = _body(robot, problems)
    pset = getattr(path, "primitive_set", None)
    prims = _primitives(pset, problems)
    try:
        indices = np.asarray(getattr(path, "indices", [])).reshape(-1)
        nodes = np.asarray(getattr(path, "nodes", np.zeros((0, 3))), dtype=np.float64)
    except (TypeError, ValueError) as exc:
        problems.append(f"path indices or nodes are malformed ({exc})")
        return ValidationReport(False, tuple(problems), -math.inf, None)
    path_start = _finite_pose(getattr(path, "start", None))
    if path_start is None:
        problems.append("path start must be 3 finite numbers [x, y, yaw]")
    if nodes.ndim != 2 or nodes.shape[1:] != (3,) or len(nodes) != len(indices) + 1:
        problems.append(
            f"path nodes must have shape ({len(indices) + 1}, 3) for {len(indices)} segments, got {nodes.shape}"
        )
        return ValidationReport(False, tuple(problems), -math.inf, None if goal is None else False)
    if not np.all(np.isfinite(nodes)):
        bad = sorted({int(i) for i in np.nonzero(~np.isfinite(nodes))[0]})
        problems.append(f"path nodes {bad} are not finite")
    _start_problems(nodes[0], path_start, start, atol, problems)
    chain = _Chain.build(indices, prims, nodes, _set_bins(pset, len(prims), problems), atol, problems)
    if footprint is not None:
        min_clear = _footprint_problems(chain.tracks, world, footprint, problems)
    else:
        min_clear = _clearance_problems(chain.motions, world, radius, problems)
        if not isinstance(robot, Robot) or robot.shape == "polygon":
            min_clear = -math.inf  # the robot or its footprint was refused: nothing is certified
    if chain.unbuilt:
        min_clear = -math.inf
    if cost_model is not None and not chain.unbuilt and len(chain.prims) == len(indices):
        _cost_problems(path, chain.prims, cost_model, problems)
    reached = None if goal is None else _goal_reached(nodes[-1], goal, problems)
    return ValidationReport(not problems, tuple(problems), min_clear, reached)


def _primitives(pset: Any, problems: list[str]) -> list[_Prim | None]:
    """Each primitive of ``pset`` as the validator reads it (None for one it cannot read)."""
    try:
        prims_src = list(pset) if pset is not None else []
    except TypeError:
        prims_src = []
    prims: list[_Prim | None] = []
    for i, p in enumerate(prims_src):
        prim, problem = _prim_from_object(p, i)
        prims.append(prim)
        if problem:
            problems.append(problem)
    return prims


def _start_problems(
    first: np.ndarray, path_start: np.ndarray | None, start: Any, atol: float, problems: list[str]
) -> None:
    """The first node must be the path's own start, and the given ``start`` (if any)."""
    finite = bool(np.all(np.isfinite(first)))
    if path_start is not None and finite:
        dpos, dyaw = _pose_error(first, path_start)
        if dpos > atol or dyaw > atol:
            problems.append(f"path nodes[0] {_fmt(first)} differs from path.start {_fmt(path_start)}")
    if start is None:
        return
    given = _finite_position(start)
    if given is None:
        given = _finite_pose(start)
    if given is None:
        problems.append(
            f"start must be 3 finite numbers [x, y, yaw], or [x, y] for a free heading, got {start!r}"
        )
        return
    if not finite:
        return
    if len(given) == 2:  # a free start heading: any heading will do
        dpos, dyaw = math.hypot(first[0] - given[0], first[1] - given[1]), 0.0
    else:
        dpos, dyaw = _pose_error(first, given)
    if dpos > atol or dyaw > atol:
        where = "given start position" if len(given) == 2 else "given start"
        problems.append(f"path starts at {_fmt(first)}, not at the {where} {_fmt(given)}")


@dataclass
class _Chain:
    """The path's segments rebuilt from their primitives: the motions of the robot's centre,
    the poses and primitives a footprint sweeps, and the primitives in order."""

    motions: list[_Motion] = field(default_factory=list)
    tracks: list[tuple[str, np.ndarray, _Prim | None]] = field(default_factory=list)
    prims: list[_Prim] = field(default_factory=list)
    unbuilt: bool = False  # a segment could not be rebuilt: nothing is certified

    @classmethod
    def build(cls, indices, prims, nodes, bins, atol: float, problems: list[str]) -> _Chain:
        """Rebuild every segment, appending a problem for each broken link of the chain."""
        chain = cls()
        for k, raw in enumerate(indices):
            try:
                i = int(raw)
            except (TypeError, ValueError):
                i = -1
            if not (0 <= i < len(prims)) or raw != i:
                problems.append(f"segment {k}: primitive index {raw!r} is outside 0..{len(prims) - 1}")
                chain.unbuilt = True
                continue
            prim = prims[i]
            label = f"segment {k} (primitive {i} {prim.name if prim else '?'!r})"
            if prim is not None:
                chain.prims.append(prim)
            if prim is None or not np.all(np.isfinite(nodes[k : k + 2])):
                chain.unbuilt = True
                continue
            if bins is not None:
                problem = _bin_problem(label, float(nodes[k, 2]), int(bins[1][i]), bins[0])
                if problem:
                    problems.append(problem)
            _link_problem(label, k, nodes, prim, atol, problems)
            chain.motions.append(_motion(label, nodes[k], prim))
            chain.tracks.append((label, nodes[k], prim))
        if not len(indices) and np.all(np.isfinite(nodes[0])):
            chain.motions.append(_Motion("start", lines=[nodes[:1, :2].copy()]))
            chain.tracks.append(("start", nodes[0], None))
        return chain


def _link_problem(
    label: str, k: int, nodes: np.ndarray, prim: _Prim, atol: float, problems: list[str]
) -> None:
    """Node ``k + 1`` must be where the primitive applied at node ``k`` ends."""
    end = _compose(nodes[k], prim.local_end())
    dpos, dyaw = _pose_error(nodes[k + 1], end)
    if dpos > atol or dyaw > atol:
        problems.append(
            f"{label}: chain broken, node {k + 1} is {_fmt(nodes[k + 1])} but the primitive "
            f"applied at node {k} ends at {_fmt(end)} (off by {dpos:.3g} in position, "
            f"{dyaw:.3g} rad in heading)"
        )


def _goal_reached(final: np.ndarray, goal: Any, problems: list[str]) -> bool:
    """Whether the final pose lies in ``goal`` (read through its fields), with a problem if not."""
    if not np.all(np.isfinite(final)):
        return False
    try:
        position = np.asarray(goal.position, dtype=np.float64).reshape(2)
        tol = float(goal.tolerance)
        yaw = None if goal.yaw is None else float(goal.yaw)
        ytol = None if goal.yaw_tolerance is None else float(goal.yaw_tolerance)
    except (AttributeError, TypeError, ValueError) as exc:
        problems.append(f"goal is malformed ({exc})")
        return False
    return _goal_problems(final, position, tol, yaw, ytol, problems)


def _set_bins(pset: Any, n: int, problems: list[str]) -> tuple[np.ndarray, np.ndarray] | None:
    """A heading-dependent set's bin headings (B,) and each primitive's bin (n,); None for a
    fixed set (read through ``heading_dependent``, ``bin_headings`` and ``start_bins``)."""
    if not getattr(pset, "heading_dependent", False):
        return None
    try:
        headings = np.asarray(pset.bin_headings, dtype=np.float64).reshape(-1)
        bins = np.asarray(pset.start_bins)
    except (AttributeError, TypeError, ValueError) as exc:
        problems.append(f"primitive set heading bins are malformed ({exc})")
        return None
    if not (len(headings) and np.all(np.isfinite(headings))) or bins.shape != (n,):
        problems.append(
            f"primitive set heading bins are malformed: {len(headings)} headings, start_bins of "
            f"shape {bins.shape} for {n} primitives"
        )
        return None
    if not np.issubdtype(bins.dtype, np.integer):
        problems.append(f"primitive set start_bins must be integers, got dtype {bins.dtype}")
        return None
    return headings, bins


def _cost_problems(path: Any, chain: list[_Prim], cost_model: tuple[Any, Any], problems: list[str]) -> None:
    """Check ``path.cost`` against the chain's cost under ``cost_model``."""
    try:
        reverse, gear = float(cost_model[0]), float(cost_model[1])
    except (TypeError, ValueError):
        reverse = gear = math.nan
    if not (math.isfinite(reverse) and reverse > 0 and math.isfinite(gear) and gear >= 0):
        problems.append(
            f"cost model must have reverse_penalty > 0 and gear_change_penalty >= 0, got {cost_model!r}"
        )
        return
    if any(p.cost is None or not math.isfinite(p.cost) for p in chain):
        return  # a primitive without a cost was reported already
    expected = _path_cost(chain, reverse, gear)
    try:
        claimed = float(path.cost)
    except (AttributeError, TypeError, ValueError):
        problems.append("path cost is missing or not a number")
        return
    if not math.isclose(claimed, expected, rel_tol=1e-6, abs_tol=1e-9):
        problems.append(
            f"path cost is {claimed:.9g} but its primitives cost {expected:.9g} with reverse_penalty "
            f"{reverse:g} and gear_change_penalty {gear:g}"
        )
