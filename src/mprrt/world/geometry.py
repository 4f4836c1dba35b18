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
    a = segments[None, :, 0:2]
    with np.errstate(over="ignore", invalid="ignore"):
        d = segments[None, :, 2:4] - a
        p = points[:, None, :] - a
        dd = np.sum(d * d, axis=-1)
        # Zero-length segments are points: avoid 0/0 by treating their projection as 0.
        t = np.clip(np.sum(p * d, axis=-1) / np.where(dd > 0.0, dd, 1.0), 0.0, 1.0)
        q = p - t[..., None] * d
        dist = np.hypot(q[..., 0], q[..., 1])
    # An overflowing squared length makes t = x / inf = 0 (a wrong distance to one end, which
    # could pass a point on the segment) or inf / inf = NaN: both are unknowns, so NaN.
    return np.where(np.isfinite(dd) & np.isfinite(dist), dist, np.nan)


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
