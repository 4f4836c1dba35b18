"""Planar geometry the kernels share: wrapping an angle, the distance from a point to a
segment, and the SE(2) metric of the optimising planners.

Math uses ``math.sin``/``math.cos``/``math.sqrt`` and rounding ``math.floor``, the same libm
calls compiled or interpreted, so results are bit-identical in both modes.
"""

from __future__ import annotations

import math

from ._jit import njit

TWO_PI = 2.0 * math.pi


@njit(cache=True, inline="always")
def wrap(a):
    w = (a + math.pi) % TWO_PI - math.pi
    if w >= math.pi:
        w -= TWO_PI
    return w


@njit(cache=True, inline="always")
def point_segment_distance(px, py, ax, ay, bx, by):
    """NaN when the squared length overflows (x / inf = 0 would give a wrong, larger distance)
    or the result does: callers count NaN as blocked. World's coordinate limits rule both out."""
    dx = bx - ax
    dy = by - ay
    qx = px - ax
    qy = py - ay
    dd = dx * dx + dy * dy
    if not dd < math.inf:
        return math.nan
    t = 0.0
    if dd > 0.0:
        t = (qx * dx + qy * dy) / dd
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    rx = qx - t * dx
    ry = qy - t * dy
    rr = rx * rx + ry * ry
    if not rr < math.inf:
        return math.nan
    return math.sqrt(rr)


@njit(cache=True, inline="always")
def se2_distance(ax, ay, at, bx, by, bt, heading_weight):
    """Planar distance plus ``heading_weight`` metres per radian of heading difference."""
    dx = ax - bx
    dy = ay - by
    return math.sqrt(dx * dx + dy * dy) + heading_weight * abs(wrap(at - bt))
