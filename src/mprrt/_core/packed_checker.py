"""mprrt's validity checker, packed for cheap calls from Python: the two compiled calls OMPL's
callbacks make (:mod:`mprrt.bench.ompl_planners`).

numba unpacks each array of an argument on every call from Python, and a ``Body``'s thirty-odd
arrays would cost some 15 microseconds a call, where these take 2: the body and the primitive
table come laid end to end in one float64 (``f``), one int64 (``i``) and one int32 (``r``)
buffer, with a table of their spans (``spans``, (PACK_SIZE, 2) int64, rows ``PACK_*`` of
:mod:`mprrt._core.layout`), and are rebuilt as structs inside the compiled call, at no cost.
"""

from __future__ import annotations

import math

from ._jit import njit
from .collision import pose_clear, primitive_free
from .geometry import wrap
from .layout import (
    PACK_BIN_STARTS,
    PACK_BIN_YAWS,
    PACK_CENTRES,
    PACK_CF,
    PACK_CI,
    PACK_COARSE,
    PACK_COUNTS,
    PACK_COVER,
    PACK_DIRECTIONS,
    PACK_DISCS,
    PACK_EDGE,
    PACK_ENDS,
    PACK_GMETA,
    PACK_INNER,
    PACK_MARGIN,
    PACK_OUTER,
    PACK_PER_GRID,
    PACK_POINTS,
    PACK_REACH,
    PACK_ROWS,
    PACK_SAMPLES,
    PACK_STARTS,
    PACK_USE_INNER,
)
from .steps import bin_rows
from .structs import Body, PackedIndex, PrimitiveTable


@njit(cache=True)
def _span(buffer, spans, slot):
    return buffer[spans[slot, 0] : spans[slot, 1]]


@njit(cache=True)
def _grid(f, i, r, spans, g):
    k = PACK_PER_GRID * g
    return PackedIndex(
        _span(f, spans, k + PACK_CF), _span(i, spans, k + PACK_CI), f[spans[k + PACK_MARGIN, 0]],
        _span(f, spans, k + PACK_GMETA), _span(r, spans, k + PACK_ROWS),
    )  # fmt: skip


@njit(cache=True)
def _rows_of(f, spans, slot, width):
    lo, hi = spans[slot, 0], spans[slot, 1]
    return f[lo:hi].reshape((hi - lo) // width, width)


@njit(cache=True)
def _unpack_body(f, i, r, spans):
    return Body(
        _grid(f, i, r, spans, PACK_OUTER), _grid(f, i, r, spans, PACK_INNER), _grid(f, i, r, spans, PACK_COVER),
        _rows_of(f, spans, PACK_DISCS, 2), _grid(f, i, r, spans, PACK_COARSE), _grid(f, i, r, spans, PACK_EDGE),
        _rows_of(f, spans, PACK_CENTRES, 2), _span(i, spans, PACK_STARTS),
        _rows_of(f, spans, PACK_POINTS, 2), i[spans[PACK_USE_INNER, 0]] != 0,
    )  # fmt: skip


@njit(cache=True)
def _unpack_table(f, i, spans):
    counts = _span(i, spans, PACK_COUNTS)
    n = counts.shape[0]
    lo, hi = spans[PACK_SAMPLES, 0], spans[PACK_SAMPLES, 1]
    return PrimitiveTable(
        _rows_of(f, spans, PACK_ENDS, 3), f[lo:hi].reshape(n, (hi - lo) // (3 * n), 3), counts,
        f[spans[PACK_REACH, 0]], _span(i, spans, PACK_BIN_STARTS),
        _span(f, spans, PACK_BIN_YAWS), _span(i, spans, PACK_DIRECTIONS),
    )  # fmt: skip


@njit(cache=True)
def packed_pose_clear(x, y, th, f, i, r, spans):
    """mprrt's certified pose test (:func:`mprrt._core.collision.pose_clear`) of the packed body."""
    return pose_clear(x, y, th, _unpack_body(f, i, r, spans))


@njit(cache=True)
def packed_control(x, y, th, u, f, i, r, spans):
    """The primitive that control ``u`` in [0, 1] selects at (x, y, th), and where it ends:
    ``(row, x, y, yaw)``, with row -1 when a sample of it is not clear (mprrt's test).

    At a heading of bin ``b`` it selects row ``bin_starts[b] + floor(u * n_b)``: one of the
    ``n_b`` primitives that apply there.
    """
    body = _unpack_body(f, i, r, spans)
    prims = _unpack_table(f, i, spans)
    first, stop = bin_rows(th, prims)
    n = stop - first
    p = first + min(max(int(u * n), 0), n - 1)
    if not primitive_free(x, y, th, p, prims, body):
        return -1, x, y, th
    c = math.cos(th)
    s = math.sin(th)
    ex = prims.ends[p, 0]
    ey = prims.ends[p, 1]
    return p, x + c * ex - s * ey, y + s * ex + c * ey, wrap(th + prims.ends[p, 2])
