"""Vectorised exact distances in numpy, behind :meth:`mprrt.World.clearance`.

The planner's compiled checker (:mod:`mprrt._core.kernels` with :mod:`mprrt.world.index`) is
tested against these; :mod:`mprrt.validate` re-checks paths with shapely, independently of both.
"""

from __future__ import annotations

import numpy as np


def point_segment_distance(points: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distance from every point to every segment.

    Parameters
    ----------
    points : numpy.ndarray, shape (M, 2)
    segments : numpy.ndarray, shape (K, 4)
        Rows ``[ax, ay, bx, by]``.

    Returns
    -------
    numpy.ndarray, shape (M, K)
        NaN where the computation overflows (coordinates near 1e154 and beyond, which
        :class:`mprrt.World` refuses) or an input is NaN, never a wrong finite distance or inf:
        callers count a NaN as a collision.
    """
    ax, ay = segments[None, :, 0], segments[None, :, 1]
    with np.errstate(over="ignore", invalid="ignore"):
        return _offset_segment_distance(
            points[:, None, 0] - ax,
            points[:, None, 1] - ay,
            segments[None, :, 2] - ax,
            segments[None, :, 3] - ay,
        )


def _offset_segment_distance(px, py, dx, dy) -> np.ndarray:
    """Distance from the points ``(px, py)`` to the segments from the origin to ``(dx, dy)``
    (arrays broadcast together); NaN where it overflows, as :func:`point_segment_distance`."""
    dd = dx * dx + dy * dy
    # Zero-length segments are points: avoid 0/0 by treating their projection as 0.
    t = np.clip((px * dx + py * dy) / np.where(dd > 0.0, dd, 1.0), 0.0, 1.0)
    dist = np.hypot(px - t * dx, py - t * dy)
    # An overflowing squared length makes t = x / inf = 0 (a wrong distance to one end, which
    # could pass a point on the segment) or inf / inf = NaN: both are unknowns, so NaN.
    return np.where(np.isfinite(dd) & np.isfinite(dist), dist, np.nan)


def segment_box_distance(segments: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Distance between each segment and the closed axis-aligned box of the same row.

    Two disjoint convex shapes are nearest at a vertex of one and a side of the other, so the
    distance is the least of the segment's ends to the box and the box's corners to the
    segment; whether they meet (distance 0), Liang and Barsky's clipping of the segment to the
    box tells.

    Parameters
    ----------
    segments : numpy.ndarray, shape (N, 4)
        Rows ``[ax, ay, bx, by]``.
    lo, hi : numpy.ndarray, shape (N, 2)
        Each box's lower-left and upper-right corners.

    Returns
    -------
    numpy.ndarray, shape (N,)
        NaN where the computation overflows or an input is NaN, as :func:`point_segment_distance`.
    """
    # Columns as contiguous arrays: numpy is about twice as fast on them as on strided views.
    ax, ay, bx, by = (np.ascontiguousarray(c) for c in np.asarray(segments, dtype=np.float64).T)
    x0, y0 = (np.ascontiguousarray(c) for c in np.asarray(lo, dtype=np.float64).T)
    x1, y1 = (np.ascontiguousarray(c) for c in np.asarray(hi, dtype=np.float64).T)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        dx, dy = bx - ax, by - ay
        ends = [
            np.hypot(
                np.maximum(np.maximum(x0 - px, px - x1), 0.0), np.maximum(np.maximum(y0 - py, py - y1), 0.0)
            )
            for px, py in ((ax, ay), (bx, by))
        ]
        corners = [_offset_segment_distance(cx - ax, cy - ay, dx, dy) for cx in (x0, x1) for cy in (y0, y1)]
        dist = np.minimum.reduce([*ends, *corners])
        t0, t1 = np.zeros(len(ax)), np.ones(len(ax))
        for a, step, low, high in ((ax, dx, x0, x1), (ay, dy, y0, y1)):  # the part inside each slab
            moving = step != 0.0
            enter, leave = (low - a) / step, (high - a) / step
            inside = (a >= low) & (a <= high)
            t0 = np.where(moving, np.maximum(t0, np.minimum(enter, leave)), np.where(inside, t0, np.inf))
            t1 = np.where(moving, np.minimum(t1, np.maximum(enter, leave)), t1)
    dist = np.where(t0 <= t1, 0.0, dist)
    return np.where(np.isfinite(dist), dist, np.nan)


def points_in_polygons(points: np.ndarray, edges: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Even-odd test of every point against every polygon.

    Parameters
    ----------
    points : numpy.ndarray, shape (M, 2)
    edges : numpy.ndarray, shape (E, 4)
        Every polygon's closed boundary as segments.
    starts : numpy.ndarray of int, shape (N,)
        Index of each polygon's first edge; a polygon's edges are contiguous.

    Returns
    -------
    numpy.ndarray of bool, shape (M,)
        True where a point lies inside some polygon, and where the test cannot tell (an
        overflow or a NaN point): failing closed, such a point counts as blocked.
    """
    if len(starts) == 0:
        return np.zeros(len(points), dtype=bool)
    px, py = points[:, 0:1], points[:, 1:2]
    ax, ay, bx, by = (edges[None, :, i] for i in range(4))
    straddles = (ay > py) != (by > py)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        x_cross = ax + (py - ay) * (bx - ax) / (by - ay)
    crossings = straddles & (px < x_cross)
    counts = np.add.reduceat(crossings.astype(np.int64), starts, axis=1)
    unknown = np.any(straddles & ~np.isfinite(x_cross), axis=1) | np.isnan(points).any(axis=1)
    return np.any(counts % 2 == 1, axis=1) | unknown
