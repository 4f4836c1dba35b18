"""What every planner's ``solve`` shares: argument checks, the arrays the kernels take, growth."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .._checks import finite_float
from ..errors import InvalidInputError
from .problem import Goal

__all__ = [
    "NodeArrays",
    "Quadtree",
    "check_run",
    "first_in_goal",
    "goal_array",
    "primitive_table",
    "rng_state",
]


def check_run(
    max_iterations: int | None, time_limit: float | None, seed: int | None
) -> tuple[int | None, float | None, int]:
    """Check a run's budget and seed; return them as ``(int or None, float or None, int)``.

    Booleans and strings are refused although Python would turn them into numbers: ``True``
    iterations or a ``"2"`` second limit is a mistake, not a budget. A ``None`` seed draws
    fresh entropy, recorded so that the run can be repeated.
    """
    if max_iterations is not None:
        if isinstance(max_iterations, bool) or not isinstance(max_iterations, numbers.Integral):
            raise InvalidInputError(f"max iterations must be an integer, got {max_iterations!r}")
        if max_iterations < 1:
            raise InvalidInputError(f"max iterations must be at least 1, got {max_iterations!r}")
        max_iterations = int(max_iterations)
    if time_limit is not None:
        if isinstance(time_limit, bool) or not isinstance(time_limit, numbers.Real):
            raise InvalidInputError(f"time limit must be a number of seconds, got {time_limit!r}")
        if finite_float(time_limit, "time limit") <= 0:
            raise InvalidInputError(f"time limit must be greater than 0, got {time_limit!r}")
        time_limit = float(time_limit)
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0):
        raise InvalidInputError(f"seed must be a non-negative integer, got {seed!r}")
    if seed is None:
        seed = int(np.random.SeedSequence().entropy)  # recorded, so the run can be repeated
    return max_iterations, time_limit, int(seed)


def goal_array(goal: Goal) -> np.ndarray:
    """The goal as the kernels take it: ``[x, y, tolerance, has_yaw, yaw, yaw_tolerance]`` (slots
    ``GOAL_*`` of :mod:`mprrt._core.layout`)."""
    from .._core import layout as L

    out = np.zeros(L.GOAL_SIZE)
    out[L.GOAL_X], out[L.GOAL_Y] = goal.position[0], goal.position[1]
    out[L.GOAL_TOLERANCE] = goal.tolerance
    if goal.yaw is not None:
        out[L.GOAL_HAS_YAW] = 1.0
        out[L.GOAL_YAW] = goal.yaw
        out[L.GOAL_YAW_TOLERANCE] = goal.yaw_tolerance
    return out


def first_in_goal(goal: Goal, roots: np.ndarray) -> int:
    """The first of the tree's ``roots`` (K, 3) inside the goal region, -1 for none: the best goal
    node before the search starts. With a free start heading and a goal heading, only some of
    the roots at the start position may be inside."""
    inside = goal.contains(roots)
    return int(np.argmax(inside)) if inside.any() else -1


def rng_state(seed: int) -> np.ndarray:
    """The xoshiro128** state for ``seed``: four 32-bit words from numpy's SeedSequence."""
    words = np.random.SeedSequence(seed).generate_state(4, dtype=np.uint32).astype(np.uint64)
    if not words.any():
        words[0] = 1  # the all-zero state is a fixed point
    return words


def primitive_table(problem):
    """The problem's primitive set as the kernels take it
    (:class:`mprrt._core.structs.PrimitiveTable`): its arrays. What the primitives cost is
    the problem's cost model's (:meth:`~mprrt.planning.cost.CostModel.table`).

    The set's arrays are already contiguous and typed (see :class:`PrimitiveSet`), so this
    copies nothing. Read-only arrays are passed as they are: numba types them
    apart from writable ones, so every table has the same types (all read-only, from the set).
    """
    from .._core.structs import PrimitiveTable

    pset = problem.primitives
    return PrimitiveTable(
        np.ascontiguousarray(pset.ends, dtype=np.float64),
        np.ascontiguousarray(pset.samples, dtype=np.float64),
        np.ascontiguousarray(pset.counts, dtype=np.int64),
        float(pset.reach),
        np.ascontiguousarray(pset.bin_starts, dtype=np.int64),
        np.ascontiguousarray(pset.bin_headings, dtype=np.float64),
        np.ascontiguousarray(pset.directions, dtype=np.int64),
    )


class NodeArrays:
    """Per-node arrays that grow together: ``spec`` maps a name to (trailing shape, dtype, fill).

    The arrays are attributes by name; :meth:`reserve` grows every one of them, keeping the
    rows in use. An array whose fill is zero comes from ``np.zeros``, whose pages the system
    hands out untouched: room reserved but not yet used then costs no memory.
    """

    def __init__(self, spec: dict[str, tuple[tuple, type, object]], capacity: int) -> None:
        self._spec = spec
        for name, (shape, dtype, fill) in spec.items():
            setattr(self, name, _filled((capacity, *shape), dtype, fill))

    def struct(self, kind, **others):
        """The arrays as the named tuple ``kind`` (fields by name), with ``others`` added."""
        return kind(
            **{name: others[name] if name in others else getattr(self, name) for name in kind._fields}
        )

    @property
    def capacity(self) -> int:
        return len(getattr(self, next(iter(self._spec))))

    def reserve(self, n: int) -> bool:
        """Make room for ``n`` rows; True when the arrays were reallocated."""
        cap = self.capacity
        if n <= cap:
            return False
        new_cap = max(n, 2 * cap)
        for name, (shape, dtype, fill) in self._spec.items():
            grown = _filled((new_cap, *shape), dtype, fill)
            grown[:cap] = getattr(self, name)
            setattr(self, name, grown)
        return True


def _filled(shape: tuple, dtype, fill) -> np.ndarray:
    """``np.full(shape, fill, dtype)``, lazily (``np.zeros``) when ``fill`` is zero."""
    return np.zeros(shape, dtype=dtype) if fill == 0 else np.full(shape, fill, dtype=dtype)


#: The per-node arrays of a quadtree over the nodes (see :class:`Quadtree`).
QUADTREE_NODE_SPEC = {
    "qt_next": ((), np.int32, -1),
    "qt_prev": ((), np.int32, -1),
    "qt_leaf": ((), np.int32, -1),
}


class Quadtree:
    """The fixed arrays of the kernels' counting quadtree over ``bounds``, ``depth`` levels deep.

    The per-node links live in a :class:`NodeArrays` built with :data:`QUADTREE_NODE_SPEC`.
    """

    def __init__(self, bounds: np.ndarray, depth: int) -> None:
        from .._core import layout as L

        depth = int(min(10, max(2, depth)))
        self.depth = depth
        width, height = bounds[1] - bounds[0], bounds[3] - bounds[2]
        levels = 2.0 ** -np.arange(L.QT_LEVELS)
        self.qt = np.zeros(L.QT_SIZE)
        self.qt[L.QT_X0], self.qt[L.QT_Y0] = bounds[0], bounds[2]
        self.qt[L.QT_WIDTH], self.qt[L.QT_HEIGHT] = width, height
        self.qt[L.QT_DEPTH] = depth
        self.qt[L.QT_CELL_WIDTHS : L.QT_CELL_WIDTHS + L.QT_LEVELS] = width * levels
        self.qt[L.QT_CELL_HEIGHTS : L.QT_CELL_HEIGHTS + L.QT_LEVELS] = height * levels
        self.counts = np.zeros(((1 << (2 * (depth + 1))) - 1) // 3, dtype=np.int32)
        self.head = np.full(1 << (2 * depth), -1, dtype=np.int32)
        self.stack = np.zeros((4 * depth + 8, 3), dtype=np.int64)
        self.stack_d = np.zeros(4 * depth + 8)

    @staticmethod
    def depth_for(bounds: np.ndarray, leaf_size: float) -> int:
        """The depth whose leaves are about ``leaf_size`` across (at least that, at most 10 levels)."""
        extent = max(bounds[1] - bounds[0], bounds[3] - bounds[2])
        return int(min(10, max(2, math.floor(math.log2(max(extent / leaf_size, 1.0))))))

    @staticmethod
    def depth_for_budget(max_nodes: int) -> int:
        """The depth that leaves about 4 nodes a leaf when ``max_nodes`` are in (2 to 10 levels).

        The depth changes speed only, never an answer: the searches are exact.
        """
        return int(min(10, max(2, math.ceil(math.log(max(max_nodes, 16) / 4.0, 4)))))

    def deepened(self, links: NodeArrays, n_nodes: int, bounds: np.ndarray) -> Quadtree:
        """This tree, or a deeper copy when its leaves hold more than 4 of ``n_nodes`` each.

        A run without an iteration cap cannot size its tree up front; growing it by a level
        each time the nodes quadruple keeps the nearest-node search fast, at an amortised cost
        of one re-insertion per node. The searches are exact at any depth.
        """
        from .._core.nearest import qt_rebuild

        if self.depth >= 10 or n_nodes <= 4 * (1 << (2 * self.depth)):
            return self
        grown = Quadtree(bounds, self.depth + 1)
        qt_rebuild(n_nodes, links.poses, grown.struct(links))
        return grown

    def insert(self, node: int, x: float, y: float, links: NodeArrays) -> None:
        from .._core.nearest import qt_insert

        qt_insert(node, x, y, self.struct(links))

    def struct(self, links: NodeArrays):
        """The quadtree as the kernels take it (:class:`mprrt._core.structs.QuadtreeArrays`), with
        the per-node links of ``links``."""
        from .._core.structs import QuadtreeArrays

        return QuadtreeArrays(self.qt, self.counts, self.head, links.qt_next, links.qt_prev, links.qt_leaf,
                              self.stack, self.stack_d)  # fmt: skip
