"""mprrt's validity checker of a problem as Python callables for OMPL's callbacks: the body and
the primitive table packed into three flat buffers for the compiled calls of
:mod:`mprrt._core.packed_checker` (about 2 microseconds a call, where passing the body's
thirty-odd arrays would cost some 15).
"""

from __future__ import annotations

import weakref
from typing import Any

import numpy as np

from .._core import layout as L
from .._core.packed_checker import packed_control, packed_pose_clear
from .._core.structs import Body, PrimitiveTable

__all__ = ["PackedChecker", "checker_of"]

_BODY_FIELDS = (
    "outer",
    "inner",
    "cover",
    "discs",
    "coarse",
    "edge",
    "centres",
    "starts",
    "points",
    "use_inner",
)


_TABLE_FIELDS = (
    "ends",
    "samples",
    "counts",
    "reach",
    "bin_starts",
    "bin_yaws",
    "directions",
)


class _Packer:
    """Arrays laid end to end in one float64, one int64 and one int32 buffer, with a table of
    their spans; an array met twice (a disc's one grid, five times) is stored once."""

    def __init__(self) -> None:
        self.parts: dict[str, list[np.ndarray]] = {"f": [], "i": [], "r": []}
        self.size = {"f": 0, "i": 0, "r": 0}
        self.seen: dict[tuple[int, str], tuple[int, int]] = {}
        self.spans = np.zeros((L.PACK_SIZE, 2), dtype=np.int64)
        self.keep: list[Any] = []  # the arrays whose ids key ``seen`` stay alive

    def put(self, slot: int, array: Any, buffer: str) -> None:
        dtype = {"f": np.float64, "i": np.int64, "r": np.int32}[buffer]
        key = (id(array), buffer)
        if key not in self.seen:
            flat = np.ascontiguousarray(np.asarray(array, dtype=dtype).reshape(-1))
            lo = self.size[buffer]
            self.parts[buffer].append(flat)
            self.size[buffer] += len(flat)
            self.seen[key] = (lo, lo + len(flat))
            self.keep.append(array)
        self.spans[slot] = self.seen[key]

    def buffers(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        out = []
        for buffer, dtype in (("f", np.float64), ("i", np.int64), ("r", np.int32)):
            parts = self.parts[buffer]
            out.append(np.concatenate(parts) if parts else np.zeros(1, dtype=dtype))
        return (*out, self.spans)


def _pack(body, table) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The checker's body and the set's table as ``(floats, ints, int32s, spans)``."""
    if Body._fields != _BODY_FIELDS or PrimitiveTable._fields != _TABLE_FIELDS:  # pragma: no cover
        raise RuntimeError("mprrt's kernel structs changed: update mprrt.bench.ompl_planners._pack")
    packer = _Packer()
    grids = {L.PACK_OUTER: body.outer, L.PACK_INNER: body.inner, L.PACK_COVER: body.cover,
             L.PACK_COARSE: body.coarse, L.PACK_EDGE: body.edge}  # fmt: skip
    for g, grid in grids.items():
        k = L.PACK_PER_GRID * g
        packer.put(k + L.PACK_CF, grid.cf, "f")
        packer.put(k + L.PACK_CI, grid.ci, "i")
        packer.put(k + L.PACK_MARGIN, [grid.margin], "f")
        packer.put(k + L.PACK_GMETA, grid.gmeta, "f")
        packer.put(k + L.PACK_ROWS, grid.rows, "r")
    packer.put(L.PACK_DISCS, body.discs, "f")
    packer.put(L.PACK_CENTRES, body.centres, "f")
    packer.put(L.PACK_STARTS, body.starts, "i")
    packer.put(L.PACK_POINTS, body.points, "f")
    packer.put(L.PACK_USE_INNER, [int(body.use_inner)], "i")
    packer.put(L.PACK_ENDS, table.ends, "f")
    packer.put(L.PACK_SAMPLES, table.samples, "f")
    packer.put(L.PACK_COUNTS, table.counts, "i")
    packer.put(L.PACK_REACH, [table.reach], "f")
    packer.put(L.PACK_BIN_STARTS, table.bin_starts, "i")
    packer.put(L.PACK_BIN_YAWS, table.bin_yaws, "f")
    packer.put(L.PACK_DIRECTIONS, table.directions, "i")
    return packer.buffers()


class PackedChecker:
    """mprrt's validity checker of a problem, as Python callables for OMPL's callbacks."""

    def __init__(self, problem) -> None:
        from ..planning._common import primitive_table

        self.packed = _pack(problem.checker.body, primitive_table(problem))
        self._pose_ok, self._apply = packed_pose_clear, packed_control
        # Compile now (once a process), before any clock starts.
        x, y, yaw = (float(v) for v in problem.start)
        self.pose_ok(x, y, yaw)
        self.apply(x, y, yaw, 0.0)

    def pose_ok(self, x: float, y: float, yaw: float) -> bool:
        return bool(self._pose_ok(x, y, yaw, *self.packed))

    def apply(self, x: float, y: float, yaw: float, u: float) -> tuple[int, float, float, float]:
        return self._apply(x, y, yaw, u, *self.packed)


_CHECKERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def checker_of(problem) -> PackedChecker:
    """The problem's packed checker, made once (a sweep's worker keeps its problems)."""
    if problem not in _CHECKERS:
        _CHECKERS[problem] = PackedChecker(problem)
    return _CHECKERS[problem]
