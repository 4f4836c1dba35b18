"""The one-call planning API and the registry of planners by name."""

from __future__ import annotations

import operator
from collections.abc import Callable

from ..errors import InvalidInputError
from .problem import Problem
from .result import PlanResult
from .rrt import MotionPrimitiveRRT

__all__ = ["DEFAULT_ITERATIONS", "PLANNERS", "make_planner", "plan"]

#: Planner name -> factory taking the planner's options as keywords.
PLANNERS: dict[str, Callable[..., MotionPrimitiveRRT]] = {
    "rrt": MotionPrimitiveRRT,
    "rrt-faithful": lambda **kw: MotionPrimitiveRRT.faithful() if not kw else _no_options("rrt-faithful", kw),
}

#: Default iteration budget per planner: the paper's K = 6000 for the faithful one.
DEFAULT_ITERATIONS = {"rrt": 50_000, "rrt-faithful": 6000}


def _no_options(name: str, options: dict):
    raise InvalidInputError(
        f"planner {name!r} takes no options (it is the paper's algorithm), got {sorted(options)}"
    )


def make_planner(name: str, **options) -> MotionPrimitiveRRT:
    """Build the planner called ``name`` with ``options``.

    Raises
    ------
    InvalidInputError
        For an unknown name (the message lists the known ones) or option.
    """
    if name not in PLANNERS:
        raise InvalidInputError(f"unknown planner {name!r}; planners are {', '.join(PLANNERS)}")
    try:
        return PLANNERS[name](**options)
    except TypeError as exc:
        raise InvalidInputError(f"planner {name!r}: {exc}") from None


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
    planner : {"rrt", "rrt-faithful"}
    max_iterations : int, optional
        Defaults to 50000 for ``rrt`` and the paper's 6000 for ``rrt-faithful``.
    time_limit : float, optional
        Seconds of wall time.
    seed : int, optional
    keep_going : bool
        Use the whole budget and return the cheapest path found.
    **options
        Planner options, e.g. ``goal_bias=0.2`` (see :class:`MotionPrimitiveRRT`).

    Returns
    -------
    PlanResult
        Check ``result.status``; ``result.path`` is set when a path was found.

    Examples
    --------
    >>> import mprrt
    >>> world = mprrt.load_map("maze_small")
    >>> problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    >>> result = mprrt.plan(problem, seed=1)
    >>> result.status
    <Status.FOUND: 'found'>
    >>> mprrt.validate(result.path, world, 0.5, goal=problem.goal).ok
    True
    """
    planner_obj = make_planner(planner, **options)
    if max_iterations is None:
        max_iterations = DEFAULT_ITERATIONS.get(planner, 50_000)
    try:
        iterations = operator.index(max_iterations)
    except TypeError:
        raise InvalidInputError(f"max iterations must be an integer, got {max_iterations!r}") from None
    if iterations < 1:
        raise InvalidInputError(f"max iterations must be at least 1, got {max_iterations!r}")
    return planner_obj.solve(
        problem, max_iterations=iterations, time_limit=time_limit, seed=seed, keep_going=keep_going
    )
