"""Generators for the two families of primitive sets in the paper."""

from __future__ import annotations

import math
from collections.abc import Iterable

from .._checks import finite_float
from ..errors import PrimitiveError
from .primitive import DEFAULT_SPACING, MotionPrimitive
from .primitive_set import PrimitiveSet

__all__ = ["car_set", "turtle_set"]


def _deg_label(angle_deg: float) -> str:
    return f"{angle_deg:g}".replace(".", "p")


def car_set(
    arcs: Iterable[tuple[float, float]],
    straight_length: float,
    *,
    name: str = "car",
    reverse: bool = False,
    spacing: float = DEFAULT_SPACING,
) -> PrimitiveSet:
    """Car-like set: a straight plus forward arcs to the left and right.

    Parameters
    ----------
    arcs : iterable of (angle_deg, radius)
        Each pair adds a left and a right arc turning by ``angle_deg`` on ``radius``.
    straight_length : float
        Length of the straight primitive.
    name : str
    reverse : bool
        Also add every primitive driven in reverse.
    spacing : float
        Largest distance between samples.

    Returns
    -------
    PrimitiveSet
        Costs are the driven lengths. With one arc pair, the arcs are named ``left`` and
        ``right``; with several, ``left30``, ``right30``, ...

    Examples
    --------
    >>> s = car_set([(90.0, 0.5)], straight_length=0.785)
    >>> s.names
    ['straight', 'left', 'right']
    """
    pairs = [(finite_float(a, "arc angle"), finite_float(r, "arc radius")) for a, r in arcs]
    for angle, radius in pairs:
        if angle <= 0 or radius <= 0:
            raise PrimitiveError(
                f"arc (angle {angle} deg, radius {radius}) needs a positive angle and radius"
            )
    prims = [MotionPrimitive.arc("straight", 0.0, straight_length, spacing=spacing)]
    for angle, radius in pairs:
        suffix = "" if len(pairs) == 1 else _deg_label(angle)
        length = radius * math.radians(angle)
        prims.append(MotionPrimitive.arc(f"left{suffix}", 1.0 / radius, length, spacing=spacing))
        prims.append(MotionPrimitive.arc(f"right{suffix}", -1.0 / radius, length, spacing=spacing))
    if reverse:
        prims += [
            MotionPrimitive.arc(f"reverse_{p.name}", p.curvature, p.length, direction=-1, spacing=spacing)
            for p in list(prims)
        ]
    return PrimitiveSet(prims, name=name)


def turtle_set(
    turns_deg: Iterable[float],
    straight_length: float,
    *,
    name: str = "turtle",
    spacing: float = DEFAULT_SPACING,
) -> PrimitiveSet:
    """Turtlebot-like set: turn in place by each angle, then drive straight.

    Parameters
    ----------
    turns_deg : iterable of float
        In-place turns in degrees, positive to the left; include 0 for plain straight.
    straight_length : float
        The straight driven after every turn.
    name : str
    spacing : float

    Returns
    -------
    PrimitiveSet
        Costs are ``straight_length + |turn| / pi`` (turn in radians), as in the paper's code.

    Examples
    --------
    >>> turtle_set([0, 90, -90], 1.0).names
    ['straight', 'left90', 'right90']
    """
    prims = []
    for t in turns_deg:
        t = finite_float(t, "turn angle")
        label = "straight" if t == 0 else ("left" if t > 0 else "right") + _deg_label(abs(t))
        prims.append(
            MotionPrimitive.turn_then_straight(label, math.radians(t), straight_length, spacing=spacing)
        )
    return PrimitiveSet(prims, name=name)
