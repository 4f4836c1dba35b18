"""Compiling the planning core ahead of time, planner by planner.

:func:`warmup` compiles (or loads from numba's on-disk cache) the kernels a planner runs, by
planning a tiny problem with it, so that planners and benchmarks report compile time apart from
planning time. Which kernels a planner runs is its registry entry's ``kernels`` group. Importing
this module loads nothing heavy; calling :func:`warmup` loads numba.
"""

from __future__ import annotations

from ..errors import InvalidInputError
from .compilation import CacheWarning, compile_kernels
from .compilation import _ready as _ready  # the groups compiled so far, for those who ask
from .registry import REGISTRY

__all__ = ["CacheWarning", "warmup", "warmup_for"]


#: The kernel groups, in registry order ("rrt" serves both rrt and rrt-faithful).
GROUPS: tuple[str, ...] = tuple(dict.fromkeys(e.kernels for e in REGISTRY.values()))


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
    # A planner of each group, in registry order: its run compiles the group.
    return compile_kernels([e.make() for e in REGISTRY.values() if e.kernels in wanted])


def warmup_for(planner) -> float:
    """:func:`warmup` for a planner object, by its class's ``kernels`` (nothing for a planner
    without them); with the lattice's too for one seeded by the lattice (``lattice_seed``)."""
    return compile_kernels(planner._warmup_planners())
