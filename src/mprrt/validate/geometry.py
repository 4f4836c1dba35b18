"""SE(2) arithmetic and the exact distance geometry of arcs and segments.

Written here on purpose, sharing nothing with the planner's :mod:`mprrt.se2` and
:mod:`mprrt.world.geometry` (see :mod:`mprrt.validate`). The distance functions are vectorised
over broadcast arrays and fail closed: where a value overflows they answer NaN, which every
caller counts as a collision.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

_TWO_PI = 2.0 * math.pi


def _wrap(angle: Any) -> np.ndarray:
    """Wrap angles to ``[-pi, pi)``."""
    a = np.mod(np.asarray(angle, dtype=np.float64) + math.pi, _TWO_PI) - math.pi
    return np.where(a >= math.pi, a - _TWO_PI, a)


def _compose(pose: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Map local poses ``(..., 3)`` from the frame of ``pose`` ``(3,)`` to the world frame."""
    local = np.asarray(local, dtype=np.float64)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    x = pose[0] + c * local[..., 0] - s * local[..., 1]
    y = pose[1] + s * local[..., 0] + c * local[..., 1]
    return np.stack([x, y, _wrap(pose[2] + local[..., 2])], axis=-1)


def _pose_error(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Position distance and absolute wrapped heading difference between two poses."""
    return float(math.hypot(a[0] - b[0], a[1] - b[1])), float(abs(_wrap(a[2] - b[2])))


def _in_span(beta: np.ndarray, a0: np.ndarray, da: np.ndarray) -> np.ndarray:
    """True where the polar angle ``beta`` lies on the arc swept from ``a0`` by ``da``.

    Also True where that cannot be told (a NaN): every caller then considers one more
    candidate for the closest point, which can only lower the clearance (fails closed).
    """
    sign = np.where(da < 0.0, -1.0, 1.0)
    t = np.mod((beta - a0) * sign, _TWO_PI)
    return ~(t > np.abs(da)) | (np.abs(da) >= _TWO_PI)


def _point_segment(px, py, ax, ay, bx, by) -> np.ndarray:
    """Distance from points to segments (zero-length segments are points).

    NaN where it overflows: an infinite squared length would make ``t`` 0 (the distance to one
    end, too large) or NaN, and the caller counts a NaN as a collision.
    """
    dx, dy = bx - ax, by - ay
    ll = dx * dx + dy * dy
    t = np.clip(((px - ax) * dx + (py - ay) * dy) / np.where(ll > 0.0, ll, 1.0), 0.0, 1.0)
    d = np.hypot(px - (ax + t * dx), py - (ay + t * dy))
    return np.where(np.isfinite(ll) & np.isfinite(d), d, np.nan)


def _arc_ends(cx, cy, r, a0, da) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    a1 = a0 + da
    return cx + r * np.cos(a0), cy + r * np.sin(a0), cx + r * np.cos(a1), cy + r * np.sin(a1)


def _point_arc(px, py, cx, cy, r, a0, da) -> np.ndarray:
    """Exact distance from points to arcs: an endpoint, or the radial projection if on the arc."""
    e0x, e0y, e1x, e1y = _arc_ends(cx, cy, r, a0, da)
    best = np.minimum(np.hypot(px - e0x, py - e0y), np.hypot(px - e1x, py - e1y))
    radial = np.abs(np.hypot(px - cx, py - cy) - r)
    on_arc = _in_span(np.arctan2(py - cy, px - cx), a0, da)
    return np.where(on_arc, np.minimum(best, radial), best)


def _arc_segment(arcs: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Exact distance from every arc ``[cx, cy, r, a0, da]`` to every segment ``[ax, ay, bx, by]``.

    The closest pair has an arc endpoint, or a segment endpoint, or is an interior pair: either
    a crossing (distance 0) or a pair joined along the segment's normal, which is then radial
    for the arc, so the arc point is ``c +- r n``. Every candidate is a true distance between a
    point of the arc and a point of the segment, and the minimum is among them.

    Returns
    -------
    numpy.ndarray, shape (len(arcs), len(edges))
    """
    cx, cy, r, a0, da = (arcs[:, j : j + 1] for j in range(5))
    ax, ay, bx, by = (edges[None, :, j] for j in range(4))
    e0x, e0y, e1x, e1y = _arc_ends(cx, cy, r, a0, da)
    best = np.minimum(_point_segment(e0x, e0y, ax, ay, bx, by), _point_segment(e1x, e1y, ax, ay, bx, by))
    best = np.minimum(best, _point_arc(ax, ay, cx, cy, r, a0, da))
    best = np.minimum(best, _point_arc(bx, by, cx, cy, r, a0, da))
    dx, dy = bx - ax, by - ay
    ll = np.hypot(dx, dy)
    proper = ll > 0.0
    safe = np.where(proper, ll, 1.0)
    nx, ny = -dy / safe, dx / safe
    for sign in (1.0, -1.0):
        qx, qy = cx + sign * r * nx, cy + sign * r * ny
        ok = proper & _in_span(np.arctan2(sign * ny, sign * nx), a0, da)
        best = np.where(ok, np.minimum(best, _point_segment(qx, qy, ax, ay, bx, by)), best)
    # Crossings of the segment with the circle, kept when they lie on the arc.
    fx, fy = ax - cx, ay - cy
    qa = np.where(proper, ll * ll, 1.0)
    qb = 2.0 * (fx * dx + fy * dy)
    qc = fx * fx + fy * fy - r * r
    disc = qb * qb - 4.0 * qa * qc
    root = np.sqrt(np.maximum(disc, 0.0))
    for sign in (1.0, -1.0):
        t = (-qb + sign * root) / (2.0 * qa)
        # Written so that a NaN (an overflow) counts as a crossing: fails closed.
        hit = proper & ~(disc < 0.0) & ~(t < 0.0) & ~(t > 1.0)
        hit &= _in_span(np.arctan2(ay + t * dy - cy, ax + t * dx - cx), a0, da)
        best = np.where(hit, 0.0, best)
    # An overflow anywhere above leaves the answer unknown: NaN, which the caller counts as a
    # collision (World's coordinate limits keep every term here below 1e66).
    return np.where(np.isfinite(best) & np.isfinite(qa) & np.isfinite(disc), best, np.nan)


def _arc_extent(arc: np.ndarray) -> tuple[float, float, float, float]:
    """``(xmin, xmax, ymin, ymax)`` of an arc: endpoints or the axis points inside the span."""
    cx, cy, r, a0, da = (float(v) for v in arc)
    e0x, e0y, e1x, e1y = (float(v) for v in _arc_ends(cx, cy, r, a0, da))
    xs, ys = [e0x, e1x], [e0y, e1y]
    for beta, px, py in (
        (0.0, cx + r, cy),
        (0.5 * math.pi, cx, cy + r),
        (math.pi, cx - r, cy),
        (1.5 * math.pi, cx, cy - r),
    ):
        if _in_span(np.float64(beta), np.float64(a0), np.float64(da)):
            xs.append(px)
            ys.append(py)
    return min(xs), max(xs), min(ys), max(ys)
