"""The one-call planning API and the registry of planners by name."""

from __future__ import annotations

import dataclasses
import operator
from collections.abc import Callable

from ..errors import InvalidInputError
from .aorrt import AORRT
from .lattice import HybridAStar
from .problem import Problem
from .result import PlanResult
from .rrt import MotionPrimitiveRRT
from .sst import StableSparseRRT

__all__ = ["ANYTIME_PLANNERS", "DEFAULT_ITERATIONS", "PLANNERS", "make_planner", "plan"]

#: Planner name -> factory taking the planner's options as keywords.
PLANNERS: dict[str, Callable[..., object]] = {
    "rrt": MotionPrimitiveRRT,
    "rrt-faithful": lambda **kw: MotionPrimitiveRRT.faithful() if not kw else _no_options("rrt-faithful", kw),
    "sst": StableSparseRRT,
    "ao-rrt": AORRT,
    "lattice": HybridAStar,
}

#: Default iteration budget per planner: the paper's K = 6000 for the faithful one; for the
#: anytime planners about a second of refinement on the paper's mazes; node expansions for the
#: lattice search, which stops at the goal long before.
DEFAULT_ITERATIONS = {
    "rrt": 50_000,
    "rrt-faithful": 6000,
    "sst": 300_000,
    "ao-rrt": 100_000,
    "lattice": 5_000_000,
}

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
        Samples drawn (node expansions for ``lattice``). Defaults: :data:`DEFAULT_ITERATIONS`.
    time_limit : float, optional
        Seconds of wall time; whichever budget runs out first ends the run.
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
    >>> best = mprrt.plan(problem, "sst", max_iterations=100_000, seed=1)
    >>> best.path.cost < result.path.cost, len(best.trace) > 0
    (True, True)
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
