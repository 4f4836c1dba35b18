"""Compiling a planner's kernels (or loading them from numba's on-disk cache) before its clock
starts, by running the planner's search on a tiny problem.

:meth:`Planner.solve <mprrt.planning.base.Planner.solve>` calls :func:`compile_kernels` with
the planners its own runs need (:meth:`Planner._warmup_planners`); :func:`mprrt.warmup`
(:mod:`~mprrt.planning.warmup`) calls it for planners by name. Each group of kernels compiles
once a session. The runs go straight to each planner's search (``Planner._plan``), never back
through ``solve``. Importing this module loads nothing heavy; compiling loads numba.
"""

from __future__ import annotations

import itertools
import time
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .base import Planner

__all__ = ["CacheWarning", "compile_kernels"]


class CacheWarning(UserWarning):
    """The compiled-code cache could not be read; its files were deleted and the kernels
    compiled afresh."""


#: The kernel groups compiled (or loaded) in this session.
_ready: set[str] = set()


def compile_kernels(planners: Sequence[Planner]) -> float:
    """Compile the kernels of ``planners`` whose group is not ready yet, by planning a tiny
    problem with one planner of each such group; returns the seconds it took (0 when every
    group was ready).

    A cache that cannot be read (a damaged file) has the files of the kernel that could not be
    read deleted and that kernel compiled again, with a :class:`CacheWarning`; if the cache fails
    again, all its files are deleted and every kernel compiled again (another warning). Any
    other error, or the cache failing after that, is raised, and the groups stay unready.
    """
    todo = {}
    for planner in planners:
        if planner.kernels and planner.kernels not in _ready:
            todo.setdefault(planner.kernels, planner)
    if not todo:
        return 0.0
    groups = set(todo)
    t0 = time.perf_counter()
    _ready.update(groups)
    try:
        _run_recovering(list(todo.values()))
    except BaseException:
        _ready.difference_update(groups)
        raise
    return time.perf_counter() - t0


def _run_kernels(planners: Sequence[Planner]) -> None:
    """Plan a tiny problem with every kind of obstacle with each of ``planners``, with the
    argument types planning uses."""
    import numpy as np

    from .._core import kernels
    from ..primitives import MotionPrimitive, PrimitiveSet
    from ..robot import Robot
    from ..world import Wall, World
    from ._common import primitive_table
    from .problem import Problem

    world = World([0, 4, 0, 4], [Wall([[2, 0.5], [2, 1.5]], 0.05)], [[[3, 3], [3.5, 3], [3.5, 3.5]]])
    pset = PrimitiveSet([MotionPrimitive.arc("s", 0.0, 0.3), MotionPrimitive.arc("l", 2.0, 0.3)], "warmup")
    problem = Problem(world, pset, [1, 1, 0], [3, 1], robot=Robot.disc(0.2))
    groups = {planner.kernels for planner in planners}
    for planner in planners:  # rrt with keep_going: its kernel runs past the first path too
        planner._plan(problem, 3000, None, 0, planner.kernels == "rrt")
    if "rrt" in groups:
        index = problem.world.collision_index(problem.margin)
        index.is_clear([[1.0, 1.0]])
        kernels.hash_rebuild(np.full(8, -1, dtype=np.int64), np.zeros((2, 3)), 2)
        # A free start heading has its roots' primitives checked from Python (rrt.py).
        prims, body = primitive_table(problem), problem.checker.body
        kernels.surely_clear_within(1.0, 1.0, prims.reach, body.outer)
        kernels.primitive_free(1.0, 1.0, 0.0, 0, prims, body)
        kernels.bin_rows(0.0, prims)
    if groups & {"rrt", "ao-rrt"}:  # a run without an iteration cap deepens its quadtree
        from ._common import QUADTREE_NODE_SPEC, NodeArrays, Quadtree

        links = NodeArrays({"poses": ((3,), np.float64, 0.0), **QUADTREE_NODE_SPEC}, 1 << 7)
        Quadtree(world.bounds, 2).deepened(links, len(links.poses), world.bounds)


def _run_recovering(planners: Sequence[Planner]) -> None:
    """:func:`_run_kernels`, recovering from a damaged cache in two steps: first the files of the
    kernel numba could not read are deleted (that kernel alone compiles again, seconds rather
    than the minute or two of every kernel), then, if the cache fails again, all of its files."""
    from .._core import clear_cache, damaged_files, is_cache_error

    cleared_all = False
    for attempt in itertools.count():
        try:
            _run_kernels(planners)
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
