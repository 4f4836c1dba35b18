"""Stable Sparse RRT over motion primitives (Li, Littlefield and Bekris, "Asymptotically optimal
sampling-based kinodynamic planning", IJRR 2016).

SST needs no steering function, only forward propagation, which is what a primitive set gives.
Each iteration samples a state, selects the cheapest active node within ``delta_bn`` of it
(the nearest one if none is that close), and applies a random primitive there. The new node is
kept only if it is the cheapest in its witness's region: the witness set is a sparse set of
states at least ``delta_s`` apart, each represented by the cheapest node reaching its region.
The node it displaces turns inactive, and inactive leaves are removed, so the tree stays sparse
while its paths keep getting cheaper.

The loop runs compiled (:func:`mprrt._core.kernels.sst_iterate`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from . import shared_options as shared
from ._common import QUADTREE_NODE_SPEC, NodeArrays, Quadtree, goal_array, rng_state
from .anytime import UNREACHABLE, run_anytime, setup_search
from .base import Planner
from .options import Interval, option
from .problem import Problem
from .result import PlanResult, Tree
from .run import Run
from .seeding import plant, warmup_planners

__all__ = ["StableSparseRRT"]


@dataclass(frozen=True)
class StableSparseRRT(Planner):
    """SST with the primitive set as its controls: asymptotically near-optimal and anytime.

    Parameters
    ----------
    delta_bn : float
        Best-near radius: the node to expand is the cheapest active node within this distance
        of the sample.
    delta_s : float
        Witness radius: of the nodes within this distance of a witness, only the cheapest
        survives. Smaller values keep more nodes and approach the optimum more closely, slower.
    heading_weight : float
        Metres per radian of heading difference in the distance ``|dxy| + w |dθ|`` used for
        both radii. With the default 0.2, states 45 degrees apart in heading are 0.16 apart,
        within one witness radius: a heading weight much above the radii over-splits the
        witness regions by heading and slows convergence (measured on the paper's mazes).
    goal_bias : float
        Probability, in [0, 1), of sampling at the goal.
    heuristic_cell : float
        Largest cell of the cost-to-go lower bound
        (:class:`~mprrt.planning.heuristic.DistanceHeuristic`; a quarter of the robot's
        inscribed radius when that is smaller) used to prune: a node whose cost plus the bound
        is no better than the best path is never expanded or added. Pruning so removes only
        nodes that cannot improve the path.
    shrink : float
        When the search at the current radii has nothing left to try (every selectable node has
        tried every primitive), both radii are multiplied by this, in (0, 1), and the search
        goes on: SST*'s shrinking schedule, run as each epoch converges.
    min_delta_s : float
        Radii stop shrinking below this witness radius; the run then ends early: ``converged``
        with a path, ``exhausted`` without one.
    lattice_seed : bool
        Start the tree with the anytime lattice's first path (:mod:`~mprrt.planning.seeding`),
        found within at most half the time left (and the iteration budget in expansions): on a
        large map a first path by sampling takes long, and until there is one nothing is
        pruned. ``stats.details["seed"]`` says what the lattice did. Off by default.

    Notes
    -----
    Guarantees (from the paper, for primitives as the control set): SST is probabilistically
    complete and asymptotically delta-robust near-optimal: with probability approaching one,
    the best path's cost approaches within a factor that shrinks with ``delta_s`` and
    ``delta_bn`` of the best cost over paths with clearance. It gives no bound at a finite
    time. Applying the same primitive twice from one node gives the same state, so each
    (node, primitive) pair is tried once; a node whose every primitive has been tried stops
    being selectable. The search reports exhaustion when no node is left to select.
    The anytime trace records (time, iteration, cost) at every improvement. With a free start
    heading the tree has one root per candidate heading (:attr:`Problem.start_poses`), each
    the representative of its own witness: they all cost 0, so none is dominated.
    """

    delta_bn: float = option(
        1.0,
        Interval.positive(),
        "best-near radius: expand the cheapest active node this close to the sample",
        label="best-near radius",
    )
    delta_s: float = option(
        0.2,
        Interval.positive(),
        "witness radius: of the nodes this close to a witness only the cheapest survives; "
        "smaller is closer to the optimum, and slower",
        label="witness radius",
    )
    heading_weight: float = shared.state_heading_weight()
    goal_bias: float = shared.goal_bias(0.05)
    heuristic_cell: float = shared.heuristic_cell()
    shrink: float = option(
        0.5,
        Interval(0.0, 1.0, closed="neither"),
        "factor the radii shrink by when nothing is left to try at the current ones",
        label="shrink factor",
    )
    min_delta_s: float = option(
        0.01,
        Interval.positive(),
        "smallest witness radius: the radii stop shrinking there and the run ends",
        label="smallest witness radius",
    )
    lattice_seed: bool = shared.lattice_seed()
    name: str = "sst"
    kernels: ClassVar[str] = "sst"

    def _warmup_planners(self) -> tuple[Planner, ...]:
        return warmup_planners(self)

    def _search(self, problem: Problem, run: Run) -> PlanResult:
        from .._core import kernels
        from .._core.structs import SSTSettings, SSTTree

        stats = run.stats
        s = setup_search(problem, self.heuristic_cell, stats)
        bounds = s.bounds
        nodes, witnesses = _tree_arrays(
            problem.primitives.max_bin_size, run.capacity() + len(problem.start_poses) - 1
        )
        epochs = _Epochs(self, bounds)
        wmeta, grid = epochs.wmeta, epochs.grid  # the witness grid's list heads, remade per epoch
        quad = Quadtree(bounds, Quadtree.depth_for(bounds, self.delta_bn))

        # The roots (the start, or one per candidate heading of a free start heading): active,
        # each the representative of its own witness. They all cost 0, so none dominates
        # another, however close their headings; a witness list is newest first, as the kernel
        # links them.
        roots = s.roots
        wnx, wny = int(wmeta[kernels.GRID_NX]), int(wmeta[kernels.GRID_NY])

        def add_node(k: int, pose: np.ndarray, parent: int = -1, prim: int = -1, cost: float = 0.0) -> None:
            """Node ``k``, active, the representative of a witness of its own (witness ``k``)."""
            nodes.poses[k] = pose
            nodes.parents[k] = parent
            nodes.prims[k] = prim
            nodes.costs[k] = cost
            nodes.alive[k] = 1
            if parent >= 0:
                nodes.children[parent] += 1
            nodes.free_node[k] = kernels.surely_clear_within(pose[0], pose[1], s.prims.reach, s.body.outer)
            quad.insert(k, pose[0], pose[1], nodes)
            witnesses.wpos[k] = pose
            witnesses.wrep[k] = k
            wcell = wmeta[kernels.GRID_CELL]
            wx = min(max(int((pose[0] - wmeta[kernels.GRID_X0]) / wcell), 0), wnx - 1)
            wy = min(max(int((pose[1] - wmeta[kernels.GRID_Y0]) / wcell), 0), wny - 1)
            witnesses.wnext[k] = grid[0][wy * wnx + wx]
            grid[0][wy * wnx + wx] = k

        def reserve(rows: int) -> None:
            nodes.reserve(rows)
            witnesses.reserve(rows)

        # The seed's chain, if asked for, goes in as nodes, each the representative of its own
        # witness, as a new node far from every other is; its end is the best path so far.
        n_nodes, best, seed = plant(problem, run, self, roots, add_node, reserve)
        if seed is not None:
            nodes.pinned[best] = True  # the best path's end is never pruned away
        counters = np.zeros(kernels.N_COUNTERS, dtype=np.int64)
        counters[kernels.C_NODES] = n_nodes
        counters[kernels.C_WITNESSES] = n_nodes
        counters[kernels.C_BEST] = best
        goal = goal_array(problem.goal)
        rng = rng_state(run.seed)
        radii = epochs.radii  # the current epoch's delta_BN and delta_s

        def step(target: int) -> None:
            room = target - int(counters[kernels.C_ITER])
            nodes.reserve(int(counters[kernels.C_NODES]) + room)
            witnesses.reserve(int(counters[kernels.C_WITNESSES]) + room)
            settings = SSTSettings(
                goal, float(self.goal_bias), float(self.heading_weight), radii[0], radii[1]
            )
            kernels.sst_iterate(target, settings, s.prims, s.costs, s.body, s.cost_to_go, nodes.struct(SSTTree),
                                quad.struct(nodes), epochs.witness_set(witnesses), rng, counters)  # fmt: skip

        stats.details["epochs"] = 1
        refine = functools.partial(epochs.refine, counters, nodes, witnesses, quad, stats)
        seeded_at = None if seed is None else seed.details["time_s"]
        trace, termination = run_anytime(step, counters, lambda: nodes.costs, run, on_exhausted=refine,
                                         seeded_at=seeded_at)  # fmt: skip
        tree, best = _alive_tree(nodes, int(counters[kernels.C_NODES]), int(counters[kernels.C_BEST]))
        return run.finish(problem, tree, best, counters, termination, trace=trace,
                          exhausted_why=self._exhausted_why(s.start_unreachable), converges=True)  # fmt: skip

    def _exhausted_why(self, start_unreachable: bool) -> str:
        """What running out of things to try without a path proves."""
        if start_unreachable:
            return UNREACHABLE
        return (
            f"sst has nothing left to try at its smallest witness radius ({self.min_delta_s:g}); it "
            "discards dominated states, so this does not prove that no path exists"
        )


def _tree_arrays(n_prims: int, cap: int) -> tuple[NodeArrays, NodeArrays]:
    """The tree's per-node arrays and the witnesses' (``n_prims``: the most primitives a node has)."""
    nodes = NodeArrays(
        {
            "poses": ((3,), np.float64, 0.0),
            "parents": ((), np.int64, -1),
            "prims": ((), np.int64, -1),
            "costs": ((), np.float64, 0.0),
            "children": ((), np.int32, 0),
            "alive": ((), np.int8, 0),
            "pinned": ((), np.bool_, False),
            "tried": ((n_prims,), np.bool_, False),
            "free_node": ((), np.bool_, False),
            "free_rows": ((), np.int64, -1),
            **QUADTREE_NODE_SPEC,
        },
        cap,
    )
    witnesses = NodeArrays({"wpos": ((3,), np.float64, 0.0), "wrep": ((), np.int64, -1),
                            "wnext": ((), np.int64, -1)}, cap)  # fmt: skip
    return nodes, witnesses


class _Epochs:
    """SST*'s schedule, driven by convergence: the current epoch's radii and witness grid.

    When the search at these radii has nothing left to try, both radii shrink and every live
    node may grow again (:meth:`refine`); the grid's arrays are refilled in place.
    """

    def __init__(self, planner: StableSparseRRT, bounds: np.ndarray) -> None:
        self.planner, self.bounds = planner, bounds
        self.wmeta, head = _witness_grid(bounds, float(planner.delta_s))
        self.grid = [head]
        self.radii = [float(planner.delta_bn), float(planner.delta_s)]

    def witness_set(self, witnesses: NodeArrays):
        """The witnesses as the kernels take them (:class:`mprrt._core.structs.Witnesses`)."""
        from .._core.structs import Witnesses

        return Witnesses(self.wmeta, self.grid[0], witnesses.wnext, witnesses.wpos, witnesses.wrep)

    def refine(
        self, counters: np.ndarray, nodes: NodeArrays, witnesses: NodeArrays, quad: Quadtree, stats
    ) -> bool:
        """Shrink the radii for the next epoch; False when they would pass ``min_delta_s``."""
        from .._core import kernels
        from .._core.structs import SSTTree

        radii, shrink = self.radii, self.planner.shrink
        if radii[1] * shrink < self.planner.min_delta_s:
            return False
        radii[0] *= shrink
        radii[1] *= shrink
        self.wmeta[:], self.grid[0] = _witness_grid(self.bounds, radii[1])
        kernels.sst_refine(int(counters[kernels.C_NODES]), int(counters[kernels.C_WITNESSES]),
                           self.witness_set(witnesses), nodes.struct(SSTTree), quad.struct(nodes))  # fmt: skip
        stats.details["epochs"] += 1
        return True


# The witness grid's cells are at least the witness radius across (so that every witness within
# the radius of a state is in the 3 x 3 cells around it), and at most this many.
_MAX_WITNESS_CELLS = 1 << 22


def _witness_grid(bounds: np.ndarray, delta_s: float) -> tuple[np.ndarray, np.ndarray]:
    """The witness grid's ``[x0, y0, cell, nx, ny]`` for radius ``delta_s``, and empty list heads."""
    from .._core import layout as L

    width, height = bounds[1] - bounds[0], bounds[3] - bounds[2]
    cell = max(delta_s, math.sqrt(width * height / _MAX_WITNESS_CELLS))
    nx, ny = max(1, math.ceil(width / cell)), max(1, math.ceil(height / cell))
    wmeta = np.zeros(L.GRID_SIZE)
    wmeta[[L.GRID_X0, L.GRID_Y0, L.GRID_CELL, L.GRID_NX, L.GRID_NY]] = bounds[0], bounds[2], cell, nx, ny
    return wmeta, np.full(nx * ny, -1, dtype=np.int64)


def _alive_tree(nodes: NodeArrays, n_rows: int, best: int) -> tuple[Tree, int]:
    """The live nodes as a :class:`Tree` (parents renumbered), and the best node's new index."""
    keep = np.flatnonzero(nodes.alive[:n_rows] != 0)
    renumber = np.full(n_rows, -1, dtype=np.int64)
    renumber[keep] = np.arange(len(keep))
    parents = nodes.parents[keep]
    parents = np.where(parents >= 0, renumber[np.maximum(parents, 0)], -1)
    tree = Tree(nodes.poses[keep].copy(), parents, nodes.prims[keep].copy(), nodes.costs[keep].copy())
    return tree, (int(renumber[best]) if best >= 0 else -1)
