"""The one-call planning API, and views of the planner registry (:mod:`.registry`) by name."""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from ..errors import InvalidInputError
from .base import Planner
from .problem import Problem
from .registry import DEFAULT_TIME_LIMIT, REGISTRY, PlannerEntry, entry_for, planner_entry
from .result import PlanResult
from .warmup import warmup_for

__all__ = [
    "ANYTIME_PLANNERS",
    "DEFAULT_BUDGETS",
    "DEFAULT_TIME_LIMIT",
    "KEEP_GOING_ITERATIONS",
    "PLANNERS",
    "default_budget",
    "make_planner",
    "plan",
]

#: Planner name -> its :class:`~mprrt.planning.registry.PlannerEntry` (the registry itself);
#: ``PLANNERS[name].make(**options)`` builds one.
PLANNERS: Mapping[str, PlannerEntry] = REGISTRY

#: The budget ``(max_iterations, time_limit)`` each planner runs with when the caller gives
#: neither (from the registry). ``rrt`` and ``lattice`` stop at their first path, so they have no
#: iteration cap and the default time limit; ``rrt-faithful`` runs the paper's K = 6000
#: iterations; the anytime planners keep a deterministic iteration budget, so that the same
#: seed gives the same path.
DEFAULT_BUDGETS: Mapping[str, tuple[int | None, float | None]] = MappingProxyType(
    {name: entry.budget for name, entry in REGISTRY.items()}
)

#: ``rrt`` with ``keep_going`` uses its whole budget, like the anytime planners: without a
#: budget from the caller it runs this many iterations, deterministically.
KEEP_GOING_ITERATIONS: int = REGISTRY["rrt"].keep_going_budget[0]

#: The planners that keep improving until the budget is spent, with a cost trace.
ANYTIME_PLANNERS: tuple[str, ...] = tuple(name for name, entry in REGISTRY.items() if entry.anytime)


def make_planner(name: str, **options):
    """Build the planner called ``name`` with ``options``.

    Raises
    ------
    InvalidInputError
        For an unknown name (the message lists the known ones) or option (the message lists
        the planner's options), or a bad value.

    Examples
    --------
    >>> make_planner("sst", delta_s=0.1).delta_s
    0.1
    >>> from mprrt.planning import MotionPrimitiveRRT
    >>> make_planner("rrt-faithful") == MotionPrimitiveRRT.faithful()
    True
    """
    return planner_entry(name).make(**options)


def default_budget(
    planner: str,
    max_iterations: int | None = None,
    time_limit: float | None = None,
    keep_going: bool = False,
) -> tuple[int | None, float | None]:
    """The budget a run gets: what the caller gave, or the planner's default when neither.

    A caller who gives a time limit and no iteration cap gets exactly that: only the clock
    binds. One who gives an iteration cap gets no time limit unless they give one too.

    Raises
    ------
    InvalidInputError
        For an unknown planner.

    Examples
    --------
    >>> default_budget("rrt"), default_budget("sst"), default_budget("sst", time_limit=2.0)
    ((None, 10.0), (300000, None), (None, 2.0))
    """
    entry = planner_entry(planner)
    if max_iterations is not None or time_limit is not None:
        return max_iterations, time_limit
    if keep_going and entry.keep_going_budget is not None:
        return entry.keep_going_budget
    return entry.budget


def plan(
    problem: Problem,
    planner: str | Planner = "rrt",
    *,
    max_iterations: int | None = None,
    time_limit: float | None = None,
    seed: int | None = 0,
    keep_going: bool = False,
    **options,
) -> PlanResult:
    """Plan a path for ``problem``.

    Parameters
    ----------
    problem : Problem
    planner : {"rrt", "rrt-faithful", "sst", "ao-rrt", "lattice"} or Planner
        A planner's name, or a planner built by :func:`make_planner` (then give no
        ``options``: the planner has them). ``rrt`` (:class:`MotionPrimitiveRRT`) returns the first path it finds; ``rrt-faithful``
        is the paper's Algorithm 1; ``sst`` (:class:`StableSparseRRT`) and ``ao-rrt``
        (:class:`AORRT`) keep improving the path until the budget is spent; ``lattice``
        (:class:`HybridAStar`) is a deterministic search for the cheapest path at a resolution.
    max_iterations : int, optional
        Samples drawn (node expansions for ``lattice``).
    time_limit : float, optional
        Seconds of wall time. With only a time limit, only the clock binds; with both, whichever
        runs out first ends the run; with neither, the planner's :data:`DEFAULT_BUDGETS` apply
        (:func:`default_budget`).
    seed : int, optional
        The same seed and iteration budget give the same result (``lattice`` ignores it).
    keep_going : bool
        ``rrt``: use the whole budget, return the cheapest path (the anytime planners always do).
    **options
        Planner options, e.g. ``goal_bias=0.2`` for ``rrt``, ``delta_s=0.1`` for ``sst``,
        ``cell_size=0.1`` for ``lattice`` (see each planner's class).

    Returns
    -------
    PlanResult
        ``result.status`` is ``found``, ``not_found``, ``invalid_start`` or ``invalid_goal``
        (``result.message`` says why), never an exception; ``result.termination`` says why the
        run ended, ``result.compile_s`` how long compiling the core took before the clock.

    Raises
    ------
    InvalidInputError
        For a problem that is not a :class:`Problem`, an unknown planner or option (or options
        given with a planner object), or a budget or seed that is not a positive integer or number (booleans and strings are
        refused).

    Examples
    --------
    >>> import mprrt
    >>> world = mprrt.load_map("maze_small")
    >>> problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    >>> result = mprrt.plan(problem, seed=1)
    >>> result.status, result.termination
    (<Status.FOUND: 'found'>, <Termination.GOAL: 'goal'>)
    >>> mprrt.validate(result).ok
    True
    >>> sst = mprrt.planning.make_planner("sst")  # built once, e.g. to check its options first
    >>> best = mprrt.plan(problem, sst, max_iterations=100_000, seed=1)
    >>> best.path.cost < result.path.cost, len(best.trace) > 0
    (True, True)
    """
    if isinstance(planner, Planner):
        if options:
            raise InvalidInputError(
                f"plan() takes options with a planner's name, not its object: {sorted(options)}"
            )
        entry = entry_for(planner)
        planner_obj, name = planner, entry.name if entry is not None else planner.name
    else:
        planner_obj, name = make_planner(planner, **options), planner
    max_iterations, time_limit = default_budget(name, max_iterations, time_limit, keep_going)
    # Compiled here, timed apart from the run: planning time never includes compiling (solve()
    # asks again, and finds it done).
    compile_s = warmup_for(planner_obj)
    result = planner_obj.solve(
        problem, max_iterations=max_iterations, time_limit=time_limit, seed=seed, keep_going=keep_going
    )
    result.compile_s = compile_s
    return result
