"""Compiling the planning core ahead of time, planner by planner.

:func:`warmup` compiles (or loads from numba's on-disk cache) the kernels a planner runs, by
planning a tiny problem with it, so that planners and benchmarks report compile time apart from
planning time. Which kernels a planner runs is its registry entry's ``kernels`` group. Importing
this module loads nothing heavy; calling :func:`warmup` loads numba.
"""

from __future__ import annotations

import itertools
import time
import warnings

from ..errors import InvalidInputError
from .registry import REGISTRY, entry_for

__all__ = ["CacheWarning", "warmup", "warmup_for"]


class CacheWarning(UserWarning):
    """The compiled-code cache could not be read; its files were deleted and the kernels
    compiled afresh."""


#: The kernel groups, in registry order ("rrt" serves both rrt and rrt-faithful).
GROUPS: tuple[str, ...] = tuple(dict.fromkeys(e.kernels for e in REGISTRY.values()))

_ready: set[str] = set()


def _run_kernels(groups: set[str]) -> None:
    """Plan a tiny problem with every kind of obstacle with each planner in ``groups``, with
    the argument types planning uses."""
    import numpy as np

    from .._core.collision import primitive_free, surely_clear_within
    from .._core.rrt import hash_rebuild
    from .._core.steps import bin_rows
    from ..primitives import MotionPrimitive, PrimitiveSet
    from ..robot import Robot
    from ..world import Wall, World
    from ._common import primitive_table
    from .problem import Problem

    world = World([0, 4, 0, 4], [Wall([[2, 0.5], [2, 1.5]], 0.05)], [[[3, 3], [3.5, 3], [3.5, 3.5]]])
    pset = PrimitiveSet([MotionPrimitive.arc("s", 0.0, 0.3), MotionPrimitive.arc("l", 2.0, 0.3)], "warmup")
    problem = Problem(world, pset, [1, 1, 0], [3, 1], robot=Robot.disc(0.2))
    for entry in REGISTRY.values():
        if entry.kernels in groups:  # rrt with keep_going: its kernel runs past the first path too
            entry.make().solve(problem, max_iterations=3000, seed=0, keep_going=entry.kernels == "rrt")
    if "rrt" in groups:
        index = problem.world.collision_index(problem.margin)
        index.is_clear([[1.0, 1.0]])
        hash_rebuild(np.full(8, -1, dtype=np.int64), np.zeros((2, 3)), 2)
        # A free start heading has its roots' primitives checked from Python (rrt.py).
        prims, body = primitive_table(problem), problem.checker.body
        surely_clear_within(1.0, 1.0, prims.reach, body.outer)
        primitive_free(1.0, 1.0, 0.0, 0, prims, body)
        bin_rows(0.0, prims)
    if groups & {"rrt", "ao-rrt"}:  # a run without an iteration cap deepens its quadtree
        from ._common import QUADTREE_NODE_SPEC, NodeArrays, Quadtree

        links = NodeArrays({"poses": ((3,), np.float64, 0.0), **QUADTREE_NODE_SPEC}, 1 << 7)
        Quadtree(world.bounds, 2).deepened(links, len(links.poses), world.bounds)


def warmup(*planners: str) -> float:
    """Compile (or load from the cache) the kernels of ``planners`` (default: every planner);
    returns the seconds it took.

    Later calls for the same planners return at once. Each planner calls it for itself before
    starting its clock. A cache that cannot be read (a damaged file) has the files of the kernel
    that could not be read deleted and that kernel compiled again, with a :class:`CacheWarning`;
    if the cache fails again, all its files are deleted and every kernel compiled again (another
    warning). Any other error, or the cache failing after that, is raised.

    Raises
    ------
    InvalidInputError
        For a name that is not a planner's.

    Examples
    --------
    >>> seconds = warmup("rrt")
    >>> warmup("rrt", "rrt-faithful") == 0.0
    True
    """
    unknown = sorted(set(planners) - set(REGISTRY))
    if unknown:
        raise InvalidInputError(
            f"no kernels for planner {', '.join(map(repr, unknown))}; planners are {', '.join(REGISTRY)}"
        )
    wanted = {REGISTRY[p].kernels for p in planners} if planners else set(GROUPS)
    return _compile(wanted - _ready)


def warmup_for(planner) -> float:
    """:func:`warmup` for a planner object, by its registry entry (nothing for a planner class
    the registry does not know); with the lattice's too for one seeded by the lattice
    (``lattice_seed``)."""
    entry = entry_for(planner)
    if entry is None:
        return 0.0
    groups = {entry.kernels} | (
        {REGISTRY["lattice"].kernels} if getattr(planner, "lattice_seed", False) else set()
    )
    return _compile(groups - _ready)


def _compile(groups: set[str]) -> float:
    if not groups:
        return 0.0
    t0 = time.perf_counter()
    _ready.update(groups)  # the planners call warmup() themselves: do not recurse
    try:
        _run_recovering(groups)
    except BaseException:
        _ready.difference_update(groups)
        raise
    return time.perf_counter() - t0


def _run_recovering(groups: set[str]) -> None:
    """:func:`_run_kernels`, recovering from a damaged cache in two steps: first the files of the
    kernel numba could not read are deleted (that kernel alone compiles again, seconds rather
    than the minute or two of every kernel), then, if the cache fails again, all of its files."""
    from .._core import clear_cache, damaged_files, is_cache_error

    cleared_all = False
    for attempt in itertools.count():
        try:
            _run_kernels(groups)
            return
        except Exception as exc:
            if not is_cache_error(exc) or cleared_all:
                raise  # a bug, not the cache, or a cache that fails with nothing left to delete
            files = damaged_files(exc) if attempt == 0 else None
            if files and all(f.exists() for f in files):
                for f in files:
                    f.unlink(missing_ok=True)
                removed, what = files, "that kernel's"
            else:  # the kernel is not known, or the cache failed again: start from nothing
                removed, what, cleared_all = clear_cache(), "its", True
            folders = sorted({str(p.parent) for p in removed})
            warnings.warn(
                f"mprrt: the compiled-code cache could not be read ({type(exc).__name__}: {exc}); "
                f"deleted {what} {len(removed)} files in {', '.join(folders) or 'the cache folder'} "
                "and compiling afresh",
                CacheWarning,
                stacklevel=4,
            )
