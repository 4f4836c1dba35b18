"""A path's motions as the footprint check sweeps them: chains of pieces (arcs, and straights
turning at a constant rate) along which travel and heading are linear in the parameter."""

from __future__ import annotations

import math

import numpy as np

from .geometry import _compose, _wrap
from .motions import _Prim

#: The kind of a piece, its row's first column.
_ARC, _LINE = 0.0, 1.0


def _pieces(node: np.ndarray, prim: _Prim | None) -> np.ndarray:
    """The pieces of ``prim`` applied at ``node`` (``None``: staying at ``node``), shape (K, 7).

    Rows ``[_ARC, x0, y0, th0, curvature, signed length, 0]`` or
    ``[_LINE, x0, y0, th0, x1, y1, turn]`` (a straight move turning at a constant rate).
    """
    x0, y0, th0 = (float(v) for v in node)
    if prim is None:
        return np.array([[_LINE, x0, y0, th0, x0, y0, 0.0]])
    d = prim.direction * prim.length
    if prim.kind == "arc":
        return np.array([[_ARC, x0, y0, th0, prim.curvature, d, 0.0]])
    if prim.kind == "turn_then_straight":
        rows = []
        if prim.turn != 0.0 or prim.length == 0.0:
            rows.append([_LINE, x0, y0, th0, x0, y0, prim.turn])  # the turn is not wrapped
        if prim.length > 0.0:
            h = th0 + prim.turn
            rows.append([_LINE, x0, y0, h, x0 + d * math.cos(h), y0 + d * math.sin(h), 0.0])
        return np.array(rows)
    assert prim.samples is not None
    local = np.vstack([np.zeros((1, 3)), prim.samples])
    world = _compose(np.asarray(node, dtype=np.float64), local)
    n = len(local) - 1
    return np.column_stack(
        [
            np.full(n, _LINE),
            world[:-1, 0],
            world[:-1, 1],
            th0 + local[:-1, 2],
            world[1:, 0],
            world[1:, 1],
            _wrap(np.diff(local[:, 2])),  # the shorter way round
        ]
    )


def _lengths(rows: np.ndarray, reach: float) -> np.ndarray:
    """Each piece's ``L``: the reference point's travel plus ``reach`` times the turn."""
    with np.errstate(over="ignore", invalid="ignore"):
        arc = np.abs(rows[:, 5]) * (1.0 + reach * np.abs(rows[:, 4]))
        line = np.hypot(rows[:, 4] - rows[:, 1], rows[:, 5] - rows[:, 2]) + reach * np.abs(rows[:, 6])
    return np.where(rows[:, 0] == _ARC, arc, line)


def _poses_at(rows: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Poses at parameters ``u`` (N,) of the pieces ``rows`` (N, 7), shape (N, 3), heading unwrapped."""
    out = np.empty((len(u), 3))
    x0, y0, th0 = rows[:, 1], rows[:, 2], rows[:, 3]
    line = rows[:, 0] == _LINE
    if line.any():
        t = u[line]
        r = rows[line]
        out[line, 0] = r[:, 1] + t * (r[:, 4] - r[:, 1])
        out[line, 1] = r[:, 2] + t * (r[:, 5] - r[:, 2])
        out[line, 2] = r[:, 3] + t * r[:, 6]
    arc = ~line
    if arc.any():
        k, s = rows[arc, 4], u[arc] * rows[arc, 5]
        phi = k * s
        straight = k == 0.0
        safe = np.where(straight, 1.0, k)
        # 1 - cos(phi) = 2 sin^2(phi / 2), without cancellation for small phi.
        lx = np.where(straight, s, np.sin(phi) / safe)
        ly = np.where(straight, 0.0, 2.0 * np.sin(0.5 * phi) ** 2 / safe)
        c, sn = np.cos(th0[arc]), np.sin(th0[arc])
        out[arc, 0] = x0[arc] + c * lx - sn * ly
        out[arc, 1] = y0[arc] + sn * lx + c * ly
        out[arc, 2] = th0[arc] + phi
    return out
