"""The built-in primitive sets: the paper's CAR1-4, TURTLE1-3 and its Fig. 1 set.

Straight lengths and costs follow the paper's public code (see ``shared/paper/FACTS.md``): a car
set's straight is as long as its arcs (for CAR3, its 30 degree arc), car primitives cost their
length, turtle primitives cost ``length + |turn| / pi``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from ..errors import InvalidInputError
from .generators import car_set, turtle_set
from .primitive_set import PrimitiveSet

__all__ = ["BUILTIN_SETS", "builtin_set"]


def _car(name: str, arcs: list[tuple[float, float]], straight_arc: tuple[float, float]):
    angle, radius = straight_arc
    return lambda: car_set(arcs, straight_length=radius * math.radians(angle), name=name)


def _turtle(name: str, turns: list[float], length: float):
    return lambda: turtle_set(turns, straight_length=length, name=name)


#: Name -> (description, factory). Names are exactly the paper's.
BUILTIN_SETS: dict[str, tuple[str, Callable[[], PrimitiveSet]]] = {
    "FIG1": (
        "straight, 30 deg arcs of radius 2 (paper Fig. 1)",
        _car("FIG1", [(30, 2.0)], (30, 2.0)),
    ),
    "CAR1": ("straight, 45 deg arcs of radius 1", _car("CAR1", [(45, 1.0)], (45, 1.0))),
    "CAR2": ("straight, 90 deg arcs of radius 0.5", _car("CAR2", [(90, 0.5)], (90, 0.5))),
    "CAR3": (
        "straight, 30 deg arcs of radius 1.8 and 60 deg arcs of radius 1",
        _car("CAR3", [(30, 1.8), (60, 1.0)], (30, 1.8)),
    ),
    "CAR4": ("straight, 180 deg arcs of radius 0.5", _car("CAR4", [(180, 0.5)], (180, 0.5))),
    "TURTLE1": (
        "turn 0, +-10, +-20, +-30 deg in place, then 0.75 straight",
        _turtle("TURTLE1", [0, 10, -10, 20, -20, 30, -30], 0.75),
    ),
    "TURTLE2": (
        "turn 0, +-15, +-30, +-45, +-60 deg in place, then 1.0 straight",
        _turtle("TURTLE2", [0, 15, -15, 30, -30, 45, -45, 60, -60], 1.0),
    ),
    "TURTLE3": (
        "turn 0, +90, 180, -90 deg in place, then 1.0 straight",
        _turtle("TURTLE3", [0, 90, 180, -90], 1.0),
    ),
}


def builtin_set(name: str) -> PrimitiveSet:
    """Build the built-in set called ``name`` (case-insensitive).

    Raises
    ------
    InvalidInputError
        If there is no such set; the message lists the known names.

    Examples
    --------
    >>> builtin_set("CAR1").names
    ['straight', 'left', 'right']
    """
    key = str(name).upper()
    if key not in BUILTIN_SETS:
        raise InvalidInputError(
            f"unknown primitive set {name!r}; built-in sets are {', '.join(BUILTIN_SETS)}"
        )
    return BUILTIN_SETS[key][1]()
