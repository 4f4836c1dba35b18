"""Rigid motions of the plane, SE(2), on float64 arrays of shape ``(..., 3)``.

A pose is ``[x, y, yaw]`` with the yaw in radians, counter-clockwise, wrapped to ``[-pi, pi)``.
Every function broadcasts over leading dimensions.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["compose", "inverse", "relative", "wrap_angle"]


def wrap_angle(angle: ArrayLike) -> np.ndarray:
    """Wrap angles to ``[-pi, pi)``.

    Parameters
    ----------
    angle : array_like
        Angles in radians, any shape.

    Returns
    -------
    numpy.ndarray
        Float64 array of the same shape with values in ``[-pi, pi)``.

    Examples
    --------
    >>> float(wrap_angle(np.pi))
    -3.141592653589793
    >>> float(wrap_angle(3 * np.pi / 2))
    -1.5707963267948966
    """
    a = np.asarray(angle, dtype=np.float64)
    wrapped = np.mod(a + np.pi, 2.0 * np.pi) - np.pi
    # np.mod can round a value just below 2*pi up to exactly 2*pi; fold it back.
    return np.where(wrapped >= np.pi, wrapped - 2.0 * np.pi, wrapped)


def _as_poses(p: ArrayLike) -> np.ndarray:
    arr = np.asarray(p, dtype=np.float64)
    if arr.shape[-1:] != (3,):
        raise ValueError(f"poses must have shape (..., 3), got {arr.shape}")
    return arr


def compose(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """Compose poses: apply ``b``, expressed in the frame of ``a``.

    Parameters
    ----------
    a, b : array_like, shape (..., 3)
        Poses; leading dimensions broadcast.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        ``a * b``: the pose ``b`` mapped from ``a``'s frame to the world frame.

    Examples
    --------
    >>> compose([1.0, 0.0, np.pi / 2], [1.0, 0.0, 0.0]).round(12).tolist()
    [1.0, 1.0, 1.570796326795]
    """
    a = _as_poses(a)
    b = _as_poses(b)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    x = a[..., 0] + c * b[..., 0] - s * b[..., 1]
    y = a[..., 1] + s * b[..., 0] + c * b[..., 1]
    yaw = wrap_angle(a[..., 2] + b[..., 2])
    return np.stack(np.broadcast_arrays(x, y, yaw), axis=-1)


def inverse(a: ArrayLike) -> np.ndarray:
    """Invert poses, so that ``compose(a, inverse(a))`` is the identity.

    Parameters
    ----------
    a : array_like, shape (..., 3)

    Returns
    -------
    numpy.ndarray, shape (..., 3)

    Examples
    --------
    >>> inverse([1.0, 2.0, 0.0]).tolist()
    [-1.0, -2.0, 0.0]
    """
    a = _as_poses(a)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    x = -c * a[..., 0] - s * a[..., 1]
    y = s * a[..., 0] - c * a[..., 1]
    return np.stack([x, y, wrap_angle(-a[..., 2])], axis=-1)


def relative(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """Pose of ``b`` expressed in the frame of ``a``: ``inverse(a) * b``.

    Parameters
    ----------
    a, b : array_like, shape (..., 3)

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Satisfies ``compose(a, relative(a, b)) == b`` up to rounding.

    Examples
    --------
    >>> relative([1.0, 1.0, 0.0], [2.0, 1.0, 0.5]).tolist()
    [1.0, 0.0, 0.5]
    """
    return compose(inverse(a), b)
