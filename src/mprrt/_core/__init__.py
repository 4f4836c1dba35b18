"""The compiled planning core (numba). Import it only when planning: it loads numba.

:func:`warmup` compiles every kernel ahead of time, so that planners and benchmarks report
compile time apart from planning time. Compiled code is cached on disk; when the package's own
folder cannot take the cache, a user cache folder (or a temporary one) is used instead.
"""

from __future__ import annotations

import os
import tempfile
import time
import warnings
from pathlib import Path

__all__ = ["CacheWarning", "warmup"]


class CacheWarning(UserWarning):
    """The compiled-code cache could not be used; the kernels were compiled afresh."""


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / f".mprrt-probe-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
        return True
    except OSError:
        return False


def _choose_cache_dir() -> None:
    """Point numba at a cache folder it can write, unless the user chose one."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        if _writable(Path(os.environ["NUMBA_CACHE_DIR"])):
            return
    elif _writable(Path(__file__).parent / "__pycache__"):
        return
    for candidate in (
        Path.home() / ".cache" / "mprrt" / "numba",
        Path(tempfile.gettempdir()) / "mprrt-numba",
    ):
        if _writable(candidate):
            os.environ["NUMBA_CACHE_DIR"] = str(candidate)
            return


_choose_cache_dir()

from . import kernels  # noqa: E402  (after the cache folder is chosen)


def _dispatchers() -> list:
    from numba.core.registry import CPUDispatcher

    return [obj for obj in vars(kernels).values() if isinstance(obj, CPUDispatcher)]


#: The kernel groups :func:`warmup` compiles, by the planner whose kernels they are.
GROUPS = ("rrt", "sst", "ao-rrt", "lattice")


def _run_kernels(groups: set[str]) -> None:
    """Plan a tiny problem with every kind of obstacle with each planner in ``groups``, with
    the argument types planning uses."""
    import numpy as np

    from ..planning.aorrt import AORRT
    from ..planning.lattice import HybridAStar
    from ..planning.problem import Problem
    from ..planning.rrt import MotionPrimitiveRRT
    from ..planning.sst import StableSparseRRT
    from ..primitives import MotionPrimitive, PrimitiveSet
    from ..world import Wall, World

    world = World([0, 4, 0, 4], [Wall([[2, 0.5], [2, 1.5]], 0.05)], [[[3, 3], [3.5, 3], [3.5, 3.5]]])
    pset = PrimitiveSet([MotionPrimitive.arc("s", 0.0, 0.3), MotionPrimitive.arc("l", 2.0, 0.3)], "warmup")
    problem = Problem(world, pset, [1, 1, 0], [3, 1], robot_radius=0.2)
    if "rrt" in groups:
        for planner in (MotionPrimitiveRRT(), MotionPrimitiveRRT.faithful()):
            planner.solve(problem, max_iterations=3000, seed=0, keep_going=True)
        problem.world.collision_index(problem.margin).is_clear([[1.0, 1.0]])
        kernels.hash_rebuild(np.full(8, -1, dtype=np.int64), np.zeros((2, 3)), 2)
    if groups & {"rrt", "ao-rrt"}:  # a run without an iteration cap deepens its quadtree
        from ..planning._common import QUADTREE_NODE_SPEC, NodeArrays, Quadtree

        links = NodeArrays({"poses": ((3,), np.float64, 0.0), **QUADTREE_NODE_SPEC}, 1 << 7)
        Quadtree(world.bounds, 2).deepened(links, len(links.poses), world.bounds)
    others = {"sst": StableSparseRRT(), "ao-rrt": AORRT(), "lattice": HybridAStar()}
    for name in sorted(groups & set(others)):
        others[name].solve(problem, max_iterations=3000, seed=0)


_ready: set[str] = set()


def warmup(*planners: str) -> float:
    """Compile (or load from the cache) the kernels of ``planners`` (default: every planner);
    returns the seconds it took.

    Later calls for the same planners return at once. Each planner calls it for itself before
    starting its clock. A cache that cannot be read (damaged, or left by another numba) is
    emptied and the kernels compiled again, with a :class:`CacheWarning`; if even that fails,
    they compile without a cache.

    Examples
    --------
    >>> seconds = warmup("rrt")
    >>> warmup("rrt") == 0.0
    True
    """
    unknown = set(planners) - set(GROUPS) - {"rrt-faithful"}
    if unknown:
        from ..errors import InvalidInputError

        raise InvalidInputError(f"no kernels for planner {sorted(unknown)}; planners are {', '.join(GROUPS)}")
    wanted = {"rrt" if p == "rrt-faithful" else p for p in (planners or GROUPS)} - _ready
    if not wanted:
        return 0.0
    t0 = time.perf_counter()
    _ready.update(wanted)  # the planners call warmup() themselves: do not recurse
    try:
        try:
            _run_kernels(wanted)
        except Exception as exc:
            warnings.warn(
                f"mprrt: the compiled-code cache could not be read ({type(exc).__name__}: {exc}); "
                "compiling afresh",
                CacheWarning,
                stacklevel=2,
            )
            for dispatcher in _dispatchers():
                dispatcher._cache.flush()  # an empty index: every kernel is compiled and saved anew
            try:
                _run_kernels(wanted)
            except Exception:
                from numba.core.caching import NullCache

                for dispatcher in _dispatchers():
                    dispatcher._cache = NullCache()
                _run_kernels(wanted)
    except BaseException:
        _ready.difference_update(wanted)
        raise
    return time.perf_counter() - t0
