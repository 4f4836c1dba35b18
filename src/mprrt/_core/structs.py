"""The kernels' arguments, grouped by meaning: named tuples of arrays (and a few numbers).

numba passes a named tuple to a compiled function as one flat struct and reads a field by name
at no cost, so a kernel takes a handful of these instead of dozens of positional arrays, and a
new field (a footprint, a per-heading primitive table) touches the struct and the code that
reads it, not every call site. The arrays are shared, not copied: a kernel that writes
``tree.poses[n]`` writes the caller's array. Numbers in a struct are read-only in a kernel;
whatever a kernel must change lives in an array (the counters, the random state).

Field types must stay the same from call to call (float64 arrays stay float64, Python floats
stay floats), or numba compiles the kernel again for the new types.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "AORRTSettings",
    "AORRTTree",
    "Body",
    "CostTable",
    "CostToGo",
    "Heap",
    "LatticeNodes",
    "LatticeSettings",
    "OctreeArrays",
    "PackedIndex",
    "PrimitiveTable",
    "QuadtreeArrays",
    "RRTSettings",
    "RRTTree",
    "SSTSettings",
    "SSTTree",
    "Witnesses",
]


class PrimitiveTable(NamedTuple):
    """The primitive set in the robot's frame: (P, 3) end poses, (P, S, 3) samples with their
    (P,) int64 counts, and the reach (farthest sample from the start pose).

    Which primitives apply at a node is looked up by its heading bin: the bin whose heading in
    ``bin_yaws`` (B,) is nearest the node's, and its rows ``bin_starts[b]`` to
    ``bin_starts[b + 1]`` (int64, (B + 1,)); a fixed set has one bin holding every row.
    ``directions`` (P,) int64 are +1 or -1. What a primitive costs is the :class:`CostTable`'s."""

    ends: np.ndarray
    samples: np.ndarray
    counts: np.ndarray
    reach: float
    bin_starts: np.ndarray
    bin_yaws: np.ndarray
    directions: np.ndarray


class CostTable(NamedTuple):
    """The problem's cost model as the kernels add it up
    (:meth:`mprrt.planning.cost.CostModel.table`): ``steps`` (P,) float64, each primitive's cost
    under the model (its reverse penalty applied); ``directions`` (P,) int64, +1 or -1; and
    ``gear``, the cost added when a primitive's direction differs from that of the primitive
    that reached its node (:func:`mprrt._core.steps.step_cost`)."""

    steps: np.ndarray
    directions: np.ndarray
    gear: float


# A world without an occupancy grid: no columns, so no cell is ever looked up. Writable, like
# every grid's arrays: numba types a read-only array apart, and would compile every kernel twice.
_NO_GRID_META = np.zeros(5)
_NO_GRID_ROWS = np.zeros(1, dtype=np.int32)


class PackedIndex(NamedTuple):
    """The world's collision index packed into one float64 (``cf``) and one int64 (``ci``)
    array (their slots in :mod:`mprrt._core.layout`), answering "clear by ``margin``?"; with the
    occupancy grid's ``gmeta`` ``[x0, y0, resolution, nx, ny]`` (nx = 0: no grid) and ``rows``,
    its occupied cells counted along each row: ``rows[r * (nx + 1) + c]`` is the number of
    occupied cells of row ``r`` left of column ``c`` (int32, shape (ny * (nx + 1),))."""

    cf: np.ndarray
    ci: np.ndarray
    margin: float
    gmeta: np.ndarray = _NO_GRID_META
    rows: np.ndarray = _NO_GRID_ROWS


class Body(NamedTuple):
    """The robot's body as the collision test takes it (see :func:`mprrt._core.collision.pose_clear`).

    ``outer`` answers for the circumscribed disc (the reference point clear by the body's reach
    plus the motion margin: every body point is then clear); a disc robot needs nothing else.
    A polygon adds ``inner`` (the reference point clear by the inscribed radius, else an
    obstacle is inside the body; used when ``use_inner``), a few discs that cover the body
    (their centres ``discs`` (D, 2), tested against ``cover``) and its boundary, cut into
    pieces: piece ``g`` has its midpoint ``centres[g]``, tested against ``coarse``, and its
    points ``points[starts[g]:starts[g + 1]]``, tested against ``edge`` when the midpoint
    fails; all in the robot's frame, (G, 2), (G + 1,) int64 and (K, 2). A disc has no pieces
    (shapes (0, 2), (1,), (0, 2)), no covering discs, and shares ``outer`` everywhere."""

    outer: PackedIndex
    inner: PackedIndex
    cover: PackedIndex
    discs: np.ndarray
    coarse: PackedIndex
    edge: PackedIndex
    centres: np.ndarray
    starts: np.ndarray
    points: np.ndarray
    use_inner: bool


class CostToGo(NamedTuple):
    """A lower bound of the cost to the goal per grid cell, computed as far as it is asked for.

    ``meta`` is ``[x0, y0, cell, nx, ny, stretch, offset, cost_per_length]``: the grid's
    lower-left corner, cell size and shape, and how a corner's distance ``d`` becomes the bound,
    ``cost_per_length * max(0, d / stretch - offset)``. ``cval`` (ny, nx) holds each cell's
    least corner distance once known (-1 before). The Dijkstra from the goal over the grid's
    corners runs on demand (:func:`mprrt._core.cost_to_go.ctg_advance`): ``dist`` (the corners'
    tentative distances), ``cstate`` (0 unseen, 1 settled, 2 + bucket slot while open), the
    bucket lists' links ``heap`` (next) and ``hpos`` (previous), and ``counters`` (slots
    ``CTG_*`` of :mod:`mprrt._core.layout`). ``moves``
    (M, 6) int64 are the corner moves ``[dx, dy, cell1 dx, cell1 dy, cell2 dx, cell2 dy]`` with
    the cells each must cross, of lengths ``mcost``; a cell passes when its centre is clear in
    ``grid`` (``ctest``: 0 not yet asked, 1 passes, 2 fails)."""

    meta: np.ndarray
    cval: np.ndarray
    ctest: np.ndarray
    grid: PackedIndex
    moves: np.ndarray
    mcost: np.ndarray
    dist: np.ndarray
    cstate: np.ndarray
    heap: np.ndarray
    hpos: np.ndarray
    counters: np.ndarray


class QuadtreeArrays(NamedTuple):
    """The counting quadtree over (x, y) that finds the nearest node, as the kernels take it
    (built by :class:`mprrt.planning._common.Quadtree`).

    ``params`` is ``[x0, y0, width, height, depth, widths per level..., heights per level...]``;
    ``counts`` holds the nodes per cell at every level, ``head`` the first node of each leaf's
    list; ``next``, ``prev`` and ``leaf`` are per node (the doubly linked leaf lists, and the
    node's leaf, -1 when it is not in the tree); ``stack`` and ``stack_d`` are scratch space.
    """

    params: np.ndarray
    counts: np.ndarray
    head: np.ndarray
    next: np.ndarray
    prev: np.ndarray
    leaf: np.ndarray
    stack: np.ndarray
    stack_d: np.ndarray


class OctreeArrays(NamedTuple):
    """AO-RRT's counting octree over (x, y, cost); the per-node links are the quadtree's.

    ``params`` is ``[x0, y0, c0, width, height, cost_extent, depth, 2^-level per level...]``.
    """

    params: np.ndarray
    counts: np.ndarray
    head: np.ndarray
    next: np.ndarray
    prev: np.ndarray
    leaf: np.ndarray
    stack: np.ndarray
    stack_d: np.ndarray


class RRTSettings(NamedTuple):
    """Motion-Primitives-RRT's options; ``goal`` is ``[x, y, tolerance, has_yaw, yaw, yaw_tol]``;
    ``n_roots`` is how many roots the tree has (nodes 0 to n_roots - 1: one per candidate heading
    of a free start heading, else 1)."""

    goal: np.ndarray
    goal_bias: float
    heading_weight: float
    no_repeat: bool
    retire: bool
    prune: bool
    keep_going: bool
    n_roots: int = 1


class RRTTree(NamedTuple):
    """The RRT's per-node arrays: pose, parent, primitive, cost, which primitives were used and
    are free, whether the node's primitives were checked; ``table`` is the duplicate-pose hash."""

    poses: np.ndarray
    parents: np.ndarray
    prims: np.ndarray
    costs: np.ndarray
    used: np.ndarray
    free: np.ndarray
    checked: np.ndarray
    table: np.ndarray


class SSTSettings(NamedTuple):
    """SST's options at the current epoch: the goal array, goal bias, heading weight and radii."""

    goal: np.ndarray
    goal_bias: float
    heading_weight: float
    delta_bn: float
    delta_s: float


class SSTTree(NamedTuple):
    """SST's per-node arrays; ``alive`` is 0 (free row), 1 (active) or 2 (inactive), and
    ``free_rows`` is the stack of rows freed by pruning."""

    poses: np.ndarray
    parents: np.ndarray
    prims: np.ndarray
    costs: np.ndarray
    children: np.ndarray
    alive: np.ndarray
    pinned: np.ndarray
    tried: np.ndarray
    free_node: np.ndarray
    free_rows: np.ndarray


class Witnesses(NamedTuple):
    """SST's witness set in a uniform grid: ``meta`` ``[x0, y0, cell, nx, ny]``, the list head of
    each cell, and per witness the next in its cell, its pose and its representative node."""

    meta: np.ndarray
    head: np.ndarray
    next: np.ndarray
    pos: np.ndarray
    rep: np.ndarray


class AORRTSettings(NamedTuple):
    """AO-RRT's options: the goal array, goal bias, and the metric's heading and cost weights."""

    goal: np.ndarray
    goal_bias: float
    heading_weight: float
    cost_weight: float


class AORRTTree(NamedTuple):
    """AO-RRT's per-node arrays."""

    poses: np.ndarray
    parents: np.ndarray
    prims: np.ndarray
    costs: np.ndarray
    tried: np.ndarray
    free_node: np.ndarray


class LatticeSettings(NamedTuple):
    """The lattice search's goal array, grid ``lmeta`` ``[x0, y0, cell, nx, ny, bins, yaw0,
    directions]`` and ``lyaws``, the bins' headings when they are a primitive set's (else an
    array of another length: bins evenly spaced from ``yaw0``), and ``search`` ``[epsilon,
    incumbent cost, round]``: the heuristic's inflation, the cost of the best path found (inf
    before), and the anytime round (1 first), which marks the nodes expanded in it."""

    goal: np.ndarray
    lmeta: np.ndarray
    lyaws: np.ndarray
    search: np.ndarray


class LatticeNodes(NamedTuple):
    """The lattice search's nodes (pose, parent, primitive, cost so far ``g``, the round it was
    expanded in (0 while open), its cost-to-go bound ``h``, and whether it waits for the next
    round (``incons``)) and a hash table from (x, y, heading) cell to node: ``ckeys`` (-1 for
    an empty slot) and ``cvals``, of a power-of-two size."""

    poses: np.ndarray
    parents: np.ndarray
    prims: np.ndarray
    g: np.ndarray
    closed: np.ndarray
    h: np.ndarray
    incons: np.ndarray
    ckeys: np.ndarray
    cvals: np.ndarray


class Heap(NamedTuple):
    """A binary heap of (key, tie, value) entries, least first: three arrays of one length."""

    keys: np.ndarray
    ties: np.ndarray
    values: np.ndarray
