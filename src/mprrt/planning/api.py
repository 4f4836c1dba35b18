"""The one-call planning API and the registry of planners by name."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from ..errors import InvalidInputError
from .aorrt import AORRT
from .lattice import HybridAStar
from .problem import Problem
from .result import PlanResult
from .rrt import MotionPrimitiveRRT
from .sst import StableSparseRRT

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

#: Planner name -> factory taking the planner's options as keywords.
PLANNERS: dict[str, Callable[..., object]] = {
    "rrt": MotionPrimitiveRRT,
    "rrt-faithful": lambda **kw: MotionPrimitiveRRT.faithful() if not kw else _no_options("rrt-faithful", kw),
    "sst": StableSparseRRT,
    "ao-rrt": AORRT,
    "lattice": HybridAStar,
}

#: Seconds a planner that stops at its first path (``rrt``, ``lattice``) may run when the caller
#: gives no budget at all: long enough for building-sized maps, short enough that an impossible
#: problem in a large open world does not seem to hang.
DEFAULT_TIME_LIMIT = 10.0

#: The budget ``(max_iterations, time_limit)`` each planner runs with when the caller gives
#: neither. ``rrt`` and ``lattice`` stop at their first path, so they have no iteration cap and
#: the default time limit; ``rrt-faithful`` runs the paper's K = 6000 iterations; the anytime
#: planners keep a deterministic iteration budget (about a second of refinement on the
#: paper's mazes), so that the same seed gives the same path.
DEFAULT_BUDGETS: dict[str, tuple[int | None, float | None]] = {
    "rrt": (None, DEFAULT_TIME_LIMIT),
    "rrt-faithful": (6000, None),
    "sst": (300_000, None),
    "ao-rrt": (100_000, None),
    "lattice": (None, DEFAULT_TIME_LIMIT),
}

#: ``rrt`` with ``keep_going`` uses its whole budget, like the anytime planners: without a
#: budget from the caller it runs this many iterations, deterministically.
KEEP_GOING_ITERATIONS = 50_000

#: The planners that keep improving until the budget is spent, with a cost trace.
ANYTIME_PLANNERS = ("sst", "ao-rrt")


def _no_options(name: str, options: dict):
    raise InvalidInputError(
        f"planner {name!r} takes no options (it is the paper's algorithm), got {sorted(options)}"
    )


def make_planner(name: str, **options):
    """Build the planner called ``name`` with ``options``.

    Raises
    ------
    InvalidInputError
        For an unknown name (the message lists the known ones) or option.
    """
    if name not in PLANNERS:
        raise InvalidInputError(f"unknown planner {name!r}; planners are {', '.join(PLANNERS)}")
    factory = PLANNERS[name]
    if dataclasses.is_dataclass(factory):
        known = [f.name for f in dataclasses.fields(factory) if f.name != "name"]
        unknown = sorted(set(options) - set(known))
        if unknown:
            raise InvalidInputError(
                f"planner {name!r} has no option {', '.join(map(repr, unknown))}; its options are {', '.join(known)}"
            )
    try:
        return factory(**options)
    except TypeError as exc:
        raise InvalidInputError(f"planner {name!r}: {exc}") from None


def default_budget(
    planner: str,
    max_iterations: int | None = None,
    time_limit: float | None = None,
    keep_going: bool = False,
) -> tuple[int | None, float | None]:
    """The budget a run gets: what the caller gave, or the planner's default when neither.

    A caller who gives a time limit and no iteration cap gets exactly that: only the clock
    binds. One who gives an iteration cap gets no time limit unless they give one too.

    Examples
    --------
    >>> default_budget("rrt"), default_budget("sst"), default_budget("sst", time_limit=2.0)
    ((None, 10.0), (300000, None), (None, 2.0))
    """
    if max_iterations is not None or time_limit is not None:
        return max_iterations, time_limit
    if planner == "rrt" and keep_going:
        return KEEP_GOING_ITERATIONS, None
    return DEFAULT_BUDGETS.get(planner, (None, DEFAULT_TIME_LIMIT))


def plan(
    problem: Problem,
    planner: str = "rrt",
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
    planner : {"rrt", "rrt-faithful", "sst", "ao-rrt", "lattice"}
        ``rrt`` (:class:`MotionPrimitiveRRT`) returns the first path it finds; ``rrt-faithful``
        is the paper's Algorithm 1; ``sst`` (:class:`StableSparseRRT`) and ``ao-rrt``
        (:class:`AORRT`) keep improving the path until the budget is spent; ``lattice``
        (:class:`HybridAStar`) is a deterministic search for the cheapest path at a resolution.
    max_iterations : int, optional
        Samples drawn (node expansions for ``lattice``).
    time_limit : float, optional
        Seconds of wall time. With only a time limit, only the clock binds; with both, whichever
        runs out first ends the run; with neither, the planner's :data:`DEFAULT_BUDGETS` apply
        (``rrt`` and ``lattice``: 10 s and no iteration cap; ``rrt-faithful`` 6000 iterations;
        ``sst`` 300,000; ``ao-rrt`` 100,000; ``rrt`` with ``keep_going``: 50,000).
    seed : int, optional
        The same seed and iteration budget give the same result (``lattice`` ignores it).
    keep_going : bool
        ``rrt``: use the whole budget and return the cheapest path found. The anytime planners
        always do; ``lattice`` stops at the cheapest path.
    **options
        Planner options, e.g. ``goal_bias=0.2`` for ``rrt``, ``delta_s=0.1`` for ``sst``,
        ``cell_size=0.1`` for ``lattice`` (see each planner's class).

    Returns
    -------
    PlanResult
        Check ``result.status``; ``result.path`` is set when a path was found, and
        ``result.termination`` says why the run ended.

    Raises
    ------
    InvalidInputError
        For a problem that is not a :class:`Problem`, an unknown planner or option, or a
        budget or seed that is not a positive integer or number (booleans and strings are
        refused).

    Examples
    --------
    >>> import mprrt
    >>> world = mprrt.load_map("maze_small")
    >>> problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    >>> result = mprrt.plan(problem, seed=1)
    >>> result.status, result.termination
    (<Status.FOUND: 'found'>, <Termination.GOAL: 'goal'>)
    >>> mprrt.validate(result.path, world, 0.5, goal=problem.goal).ok
    True
    >>> best = mprrt.plan(problem, "sst", max_iterations=100_000, seed=1)
    >>> best.path.cost < result.path.cost, len(best.trace) > 0
    (True, True)
    """
    planner_obj = make_planner(planner, **options)  # solve() checks the problem and the budget
    max_iterations, time_limit = default_budget(planner, max_iterations, time_limit, keep_going)
    return planner_obj.solve(
        problem, max_iterations=max_iterations, time_limit=time_limit, seed=seed, keep_going=keep_going
    )
