"""A polygon footprint as the validator reads it: its vertices, checked rather than trusted, and
its reach (the farthest body point's distance from the reference point)."""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely

#: Most vertices of a footprint (as :data:`mprrt.robot.MAX_FOOTPRINT_VERTICES`).
MAX_VERTICES = 256


def _read_vertices(value: Any, what: str) -> tuple[np.ndarray | None, str | None]:
    """A footprint's vertices as a (V, 2) array, or the problem with them.

    Checked here rather than trusted: 3 to :data:`MAX_VERTICES` finite ``[x, y]`` pairs, no
    vertex repeated, a simple polygon with an area.
    """
    try:
        if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
            raise TypeError
        if not 3 <= len(value) <= MAX_VERTICES:
            return None, f"{what} must have 3 to {MAX_VERTICES} vertices, got {len(value)}"
        if any(isinstance(v, (bool, np.bool_)) for row in value for v in row):
            raise TypeError
        verts = np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        return None, f"{what} must be a list of [x, y] vertices, got {_short(value)}"
    if verts.shape != (len(value), 2):
        return None, f"{what} must be a list of [x, y] vertices, got {_short(value)}"
    if not np.all(np.isfinite(verts)):
        return None, f"{what} must be finite numbers, got {_short(value)}"
    if np.abs(verts).max() > 1e16:
        return None, f"{what} must be within 1e16 of the reference point"
    step = np.hypot(*(np.roll(verts, -1, axis=0) - verts).T)
    if (step == 0.0).any():
        i = int(np.argmax(step == 0.0))
        return None, f"{what}: vertex {i} {verts[i].tolist()} is repeated"
    poly = shapely.Polygon(verts)
    if not poly.is_valid:
        return None, (
            f"{what} {_short(verts.tolist())} is not a simple polygon ({shapely.is_valid_reason(poly)})"
        )
    if not poly.area > 1e-12 * max(1.0, float(np.abs(verts).max())) ** 2:
        return None, f"{what} {_short(verts.tolist())} has no area"
    return verts, None


def _reach(verts: np.ndarray) -> float:
    """Distance of the farthest vertex, hence of the farthest body point, from the origin."""
    return float(np.hypot(verts[:, 0], verts[:, 1]).max())


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."
