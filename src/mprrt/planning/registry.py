"""The planner registry: one entry per planner, the one place that says what a planner is.

An entry holds the planner's name, its class, the options it fixes, its default budget, whether
it is anytime, and the group of compiled kernels it runs (its class's ``kernels``: a planner
compiles its own before its clock starts, below the registry). :func:`~mprrt.planning.make_planner`,
:func:`~mprrt.planning.default_budget`, :func:`mprrt.warmup` and the command line's planner flags
all read it; a planner's options are its class's dataclass fields, each declaring its help text
and its constraint (:mod:`~mprrt.planning.options`).

Examples
--------
>>> list(REGISTRY)
['rrt', 'rrt-faithful', 'sst', 'ao-rrt', 'lattice']
>>> REGISTRY["sst"].budget, REGISTRY["sst"].anytime, REGISTRY["rrt-faithful"].kernels
((300000, None), True, 'rrt')
>>> REGISTRY["lattice"].options
('cell_size', 'heading_bins', 'heuristic_cell', 'epsilon')
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from ..errors import InvalidInputError
from .aorrt import AORRT
from .base import Planner
from .lattice import HybridAStar
from .options import OptionError
from .rrt import MotionPrimitiveRRT
from .sst import StableSparseRRT

__all__ = ["DEFAULT_TIME_LIMIT", "REGISTRY", "PlannerEntry", "entry_for", "planner_entry"]

#: Seconds a planner that stops at its first path (``rrt``, ``lattice``) may run when the caller
#: gives no budget at all: long enough for building-sized maps, short enough that an impossible
#: problem in a large open world does not seem to hang.
DEFAULT_TIME_LIMIT = 10.0


@dataclass(frozen=True)
class PlannerEntry:
    """One planner: what :func:`~mprrt.planning.make_planner` builds and how it runs by default.

    Parameters
    ----------
    name : str
        The name the API and the command line know it by.
    cls : type
        Its :class:`~mprrt.planning.base.Planner` dataclass; the options are its fields.
    summary : str
        A few words on what it does, for help texts and error messages.
    budget : tuple of (int or None, float or None)
        ``(max_iterations, time_limit)`` when the caller gives neither.
    anytime : bool
        It keeps improving its path until the budget is spent, and records a cost trace.
    fixed : mapping
        Options the entry sets and the caller cannot change (``rrt-faithful``: the paper's).
    keep_going_budget : tuple, optional
        The budget with ``keep_going`` and no budget from the caller, for a planner that
        otherwise stops at its first path.
    """

    name: str
    cls: type[Planner]
    summary: str
    budget: tuple[int | None, float | None]
    anytime: bool
    fixed: Mapping[str, Any] = field(default_factory=dict)
    keep_going_budget: tuple[int | None, float | None] | None = None

    @property
    def kernels(self) -> str:
        """The group of compiled kernels it runs, its class's ``kernels`` (:func:`mprrt.warmup`
        compiles them by group)."""
        return self.cls.kernels

    @property
    def options(self) -> tuple[str, ...]:
        """The names of the options a caller may give, in the class's field order."""
        return tuple(f.name for f in self.fields())

    def fields(self) -> tuple[dataclasses.Field, ...]:
        """The dataclass fields behind :attr:`options` (every field but ``name`` and the fixed ones)."""
        return tuple(f for f in dataclasses.fields(self.cls) if f.name != "name" and f.name not in self.fixed)

    def make(self, **options) -> Planner:
        """Build the planner with ``options`` (keywords named as its class's fields).

        Raises
        ------
        InvalidInputError
            For an option the planner does not take, or a bad value.
        """
        unknown = sorted(set(options) - set(self.options))
        if unknown and not self.options:
            raise OptionError(
                unknown[0],
                f"planner {self.name!r} takes no options ({self.summary}), got {', '.join(map(repr, unknown))}",
            )
        if unknown:
            raise OptionError(
                unknown[0],
                f"planner {self.name!r} has no option {', '.join(map(repr, unknown))}; "
                f"its options are {', '.join(self.options)}",
            )
        try:
            return self.cls(**options, **self.fixed)
        except TypeError as exc:
            raise InvalidInputError(f"planner {self.name!r}: {exc}") from None


def _settings(planner: Planner) -> dict[str, Any]:
    """Every field of a planner instance, ``name`` included: the options that rebuild it."""
    return {f.name: getattr(planner, f.name) for f in dataclasses.fields(planner)}


_ENTRIES = (
    PlannerEntry(
        name="rrt",
        cls=MotionPrimitiveRRT,
        summary="improved RRT, first path",
        budget=(None, DEFAULT_TIME_LIMIT),
        anytime=False,
        # With keep_going it uses its whole budget, like the anytime planners: without a budget
        # from the caller it runs this many iterations, deterministically.
        keep_going_budget=(50_000, None),
    ),
    PlannerEntry(
        name="rrt-faithful",
        cls=MotionPrimitiveRRT,
        summary="the paper's Algorithm 1 exactly",
        budget=(6000, None),  # the paper's K = 6000 iterations
        anytime=False,
        fixed=MappingProxyType(_settings(MotionPrimitiveRRT.faithful())),
    ),
    # The anytime planners keep a deterministic iteration budget (about a second of refinement
    # on the paper's mazes), so that the same seed gives the same path.
    PlannerEntry(
        name="sst",
        cls=StableSparseRRT,
        summary="keeps improving until the budget is spent",
        budget=(300_000, None),
        anytime=True,
    ),
    PlannerEntry(
        name="ao-rrt",
        cls=AORRT,
        summary="keeps improving until the budget is spent",
        budget=(100_000, None),
        anytime=True,
    ),
    PlannerEntry(
        name="lattice",
        cls=HybridAStar,
        summary="Hybrid A*, deterministic",
        budget=(None, DEFAULT_TIME_LIMIT),
        anytime=False,
    ),
)

#: Planner name -> its entry, in the order help texts list them.
REGISTRY: Mapping[str, PlannerEntry] = MappingProxyType({e.name: e for e in _ENTRIES})


def planner_entry(name: str) -> PlannerEntry:
    """The entry of the planner called ``name``.

    Raises
    ------
    InvalidInputError
        For an unknown name; the message lists the known ones.
    """
    try:
        return REGISTRY[name]
    except (KeyError, TypeError):
        raise InvalidInputError(f"unknown planner {name!r}; planners are {', '.join(REGISTRY)}") from None


def entry_for(planner: Planner) -> PlannerEntry | None:
    """The entry of a planner instance, found by its class (or the nearest registered base
    class); ``None`` for a planner class the registry does not know."""
    named = REGISTRY.get(getattr(planner, "name", None))
    if named is not None and isinstance(planner, named.cls):
        return named
    by_class = {e.cls: e for e in reversed(REGISTRY.values())}  # the first entry of a class wins
    for cls in type(planner).__mro__:
        if cls in by_class:
            return by_class[cls]
    return None
