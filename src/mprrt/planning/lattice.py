"""A resolution-complete search over the primitives: Hybrid A* (Dolgov, Thrun, Montemerlo and
Diebel, "Practical search techniques in path planning for autonomous driving", 2008).

The search expands the real primitives from continuous states, in order of cost so far plus an
admissible cost-to-go, and keeps one continuous state per (x, y, heading) cell: the cheapest to
arrive while the cell is open. It is deterministic: no seed changes it.

The loop runs compiled (:func:`mprrt._core.kernels.lattice_expand`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import InvalidInputError
from . import shared_options as shared
from ._common import NodeArrays, goal_array
from .anytime import UNREACHABLE, run_anytime, setup_search
from .base import Planner
from .options import Integer, Interval, option
from .problem import Problem, free_start_poses
from .result import PlanResult, Tree
from .run import Run

__all__ = ["HybridAStar"]

# The largest (x, y, heading) grid the search indexes, in cells: a cell takes memory only once a
# state reaches it, but a grid this fine is a mistake (far finer than any primitive).
_MAX_CELLS = 2**40
# The most nodes a search makes: its node indices are int32.
_MAX_NODES = 2**31 - 1
# The cell size for sets with no lattice resolution of their own.
_DEFAULT_CELL = 0.2


@dataclass(frozen=True)
class HybridAStar(Planner):
    """Hybrid A* over the primitive set: deterministic and resolution complete.

    Parameters
    ----------
    cell_size : float
        Side of the (x, y) cells, in metres; 0 (the default) takes the primitive set's lattice
        resolution when it has one (a nav2, SBPL or generated set), else 0.2. The grid is
        aligned so that the start is a cell centre.
    heading_bins : int
        Number of heading cells over a full turn; bin 0 is centred on the start heading (on
        heading 0 for a free start heading, which seeds the search with one root per bin). A
        heading-dependent primitive set brings its own bins, which are used instead.
    heuristic_cell : float
        Largest cell of the obstacle-aware distance heuristic
        (:class:`~mprrt.planning.heuristic.DistanceHeuristic`; a quarter of the robot's
        inscribed radius when that is smaller).

    Notes
    -----
    What it guarantees:

    - Every path it returns is a chain of the set's primitives from the start, each certified
      collision-free along its continuous motion, ending inside the goal region.
    - It is deterministic, and complete over the cell-pruned graph: if any chain of primitives
      in which no two states share a cell reaches the goal, it finds one (resolution
      completeness), and reports exhaustion otherwise. Exhaustion proves that no chain of
      primitives reaches the goal only when no arrival was dropped for another state in its
      cell; the result's ``stats.details["pruned"]`` counts those, and its message says which
      case it is.
    - The heuristic is a lower bound of the cost to go (the obstacle-aware 2-D distance on a
      conservatively inflated grid, stretched out and shrunk by a cell, times the least cost per
      unit length), and a cheaper arrival at an expanded cell is expanded again, so the path is
      the cheapest over the cell-pruned graph.
    - Whenever no two reachable states share a cell, nothing is pruned and the path is the
      cheapest chain of primitives there is. With a gear-change penalty a state's cost to go
      depends on the direction that reached it, so cells are keyed by direction too. Lattice-aligned sets are the common case: every
      primitive ends on a cell centre and a heading bin centre, from a cell centre (TURTLE3 at
      the default cell size). Tests check this against an exhaustive search.

    What it does not guarantee: on other sets the continuous states reaching one cell differ,
    and only the first cheapest is kept, so a cheaper chain through a discarded state can be
    missed; the cost is then an upper bound of the optimum, typically close to it, and finer
    cells and more heading bins bring it closer at a higher cost in time and memory. A path
    that needs two states in one cell (a tight turn-around) can be missed entirely.
    """

    cell_size: float = option(
        0.0,
        Interval.at_least(0.0),
        "side of the (x, y) cells in metres, the start a cell centre (0: the primitive "
        "set's lattice resolution, else 0.2)",
        label="cell size",
    )
    heading_bins: int = option(
        72,
        Integer(1),
        "heading cells per full turn; bin 0 is centred on the start heading",
        label="heading bins",
    )
    heuristic_cell: float = shared.heuristic_cell()
    epsilon: float = option(
        1.0,
        Interval.at_least(1.0),
        "inflate the heuristic by this much for a fast first path within epsilon of the "
        "cheapest, then lower it to 1 as the budget allows (ARA*); 1: the cheapest path at once",
    )
    name: str = "lattice"
    kernels: ClassVar[str] = "lattice"

    def first_round(self, problem: Problem, run: Run) -> PlanResult:
        """The search's first round only: with ``epsilon > 1``, its first path, within
        ``epsilon`` of the optimum, and the bound that round proved (the seed of
        :mod:`~mprrt.planning.seeding`). ``problem``'s start and goal must have been checked."""
        return self._search(problem, run, first_round=True)

    def _search(self, problem: Problem, run: Run, *, first_round: bool = False) -> PlanResult:
        from .._core import kernels

        s = setup_search(problem, self.heuristic_cell, run.stats)
        grid = self._grid(problem, s.bounds)
        search = _Search(problem, s, grid, float(self.epsilon), run.t0, first_round)
        search.push_roots(self._roots(problem, grid.n_bins))
        counters = search.counters
        if search.epsilon == 1.0:
            termination = run.loop(search.step, counters, stop_at_goal=True)
            trace = None
            if counters[kernels.C_BEST] >= 0:
                search.rounds.append({"epsilon": 1.0, "bound": 1.0, "time_s": time.perf_counter() - run.t0})
        else:
            trace, termination = run_anytime(
                search.step, counters, lambda: search.nodes.g, run, on_exhausted=search.next_round
            )
        n = int(counters[kernels.C_NODES])
        nodes = search.nodes
        # Views, not copies: copies, made while the heap and the cell table still live, would add
        # 48 bytes a node to the peak. The rows past n were never touched (zero fills).
        tree = Tree(nodes.poses[:n], nodes.parents[:n], nodes.prims[:n], nodes.g[:n])
        pruned = int(counters[kernels.C_PRUNED])
        _record(run.stats.details, pruned, search.rounds)
        why = UNREACHABLE if s.start_unreachable else _exhausted_why(pruned, grid)
        return run.finish(problem, tree, int(counters[kernels.C_BEST]), counters, termination,
                          exhausted_why=why, trace=trace, converges=search.epsilon > 1.0)  # fmt: skip

    def _grid(self, problem: Problem, bounds: np.ndarray) -> _Grid:
        """The (x, y, heading) cells of the search over ``bounds``, the start a cell centre."""
        from .._core import kernels

        pset = problem.primitives
        start = problem.start
        cell = float(self.cell_size) or (pset.resolution or _DEFAULT_CELL)
        xmin, xmax, ymin, ymax = (float(b) for b in bounds)
        ix0 = math.floor((xmin - start[0]) / cell + 0.5)
        iy0 = math.floor((ymin - start[1]) / cell + 0.5)
        nx = math.floor((xmax - start[0]) / cell + 0.5) - ix0 + 1
        ny = math.floor((ymax - start[1]) / cell + 0.5) - iy0 + 1
        n_bins = pset.n_bins if pset.heading_dependent else int(self.heading_bins)
        n_dirs = 2 if problem.cost_model.keys_direction(pset) else 1
        if nx * ny * n_bins * n_dirs > _MAX_CELLS:
            raise InvalidInputError(
                f"lattice grid of {nx} x {ny} x {n_bins} cells is too fine (at most "
                f"{_MAX_CELLS:,}): raise cell_size or lower heading_bins"
            )
        lmeta = np.zeros(kernels.LAT_META_SIZE)
        lmeta[kernels.GRID_X0], lmeta[kernels.GRID_Y0] = start[0] + ix0 * cell, start[1] + iy0 * cell
        lmeta[kernels.GRID_CELL] = cell
        lmeta[[kernels.GRID_NX, kernels.GRID_NY, kernels.LAT_BINS]] = nx, ny, n_bins
        lmeta[kernels.LAT_YAW0], lmeta[kernels.LAT_DIRECTIONS] = start[2], n_dirs
        # A heading-dependent set's bins, not evenly spaced (nav2's): nearest-heading binning.
        lyaws = np.array(
            pset.bin_headings if pset.heading_dependent else np.zeros(n_bins + 1), dtype=np.float64
        )
        return _Grid(cell, n_bins, lmeta, lyaws)

    @staticmethod
    def _roots(problem: Problem, n_bins: int) -> np.ndarray:
        """The roots: the start, or with a free start heading one state per heading bin, at the
        bin's centre (bin 0 on heading 0), so that every root is a cell centre of its own."""
        pset = problem.primitives
        if not problem.start_heading_free:
            return problem.start[None, :]
        if pset.heading_dependent:
            return problem.clear_roots()
        return problem.clear_roots(free_start_poses(problem.start[:2], n_bins))


@dataclass(frozen=True)
class _Grid:
    """The search's cells: their size, the heading bins, and the grid as the kernels take it."""

    cell: float
    n_bins: int
    lmeta: np.ndarray
    lyaws: np.ndarray


class _Search:
    """One lattice search's arrays (nodes, open list, cell table, counters) and its steps: a
    chunk of expansions (:meth:`step`), and ARA*'s next round (:meth:`next_round`)."""

    def __init__(
        self, problem: Problem, s, grid: _Grid, epsilon: float, t0: float, first_round: bool
    ) -> None:
        from .._core import kernels
        from .._core.structs import LatticeSettings

        self.s, self.grid, self.epsilon, self.t0, self.first_round = s, grid, epsilon, t0, first_round
        lmeta, lyaws = grid.lmeta, grid.lyaws
        search = np.zeros(kernels.SEARCH_SIZE)
        search[kernels.SEARCH_EPSILON], search[kernels.SEARCH_INCUMBENT] = epsilon, np.inf
        search[kernels.SEARCH_ROUND] = 1.0
        self.search = search
        self.n_prims = problem.primitives.max_bin_size
        cap = 4096
        # Every row is written when its node is made (the roots below, the others in the kernel)
        # and every heap entry when it is pushed, so the fills are zeros: room reserved but not
        # yet used costs no memory (see NodeArrays), which on a 384 m maze is hundreds of MB.
        # Node indices are int32 (the search stops short of _MAX_NODES): on a 384 m maze the peak,
        # at the cell table's doubling (12.6 M nodes), went from 1991 to 1771 MiB.
        self.nodes = NodeArrays({"poses": ((3,), np.float64, 0.0), "parents": ((), np.int32, 0),
                                 "prims": ((), np.int32, 0), "g": ((), np.float64, 0.0),
                                 "closed": ((), np.int32, 0), "h": ((), np.float64, 0.0),
                                 "incons": ((), np.bool_, False)}, cap)  # fmt: skip
        self.heap = NodeArrays({"keys": ((), np.float64, 0.0), "ties": ((), np.float64, 0.0),
                                "values": ((), np.int32, 0)}, cap)  # fmt: skip
        self.table = _CellTable(2 * cap)
        self.h0 = float(s.heuristic.at(problem.start[None, :2])[0])
        self.counters = np.zeros(kernels.N_COUNTERS, dtype=np.int64)
        self.settings = LatticeSettings(goal_array(problem.goal), lmeta, lyaws, search)
        self.rounds: list[dict] = []

    def push_roots(self, roots: np.ndarray) -> None:
        """Put ``roots`` on the open list in order; the kernel checks the goal as it pops each."""
        from .._core import kernels
        from .._core.structs import Heap

        nodes, heap, table = self.nodes, self.heap, self.table
        lmeta, lyaws, epsilon, h0 = self.grid.lmeta, self.grid.lyaws, self.epsilon, self.h0
        nodes.reserve(len(roots))
        heap.reserve(len(roots))
        table.reserve(len(roots))
        size = 0
        for k, root in enumerate(roots):
            nodes.poses[k] = root
            nodes.parents[k] = -1
            nodes.prims[k] = -1
            nodes.g[k] = 0.0
            nodes.h[k] = h0
            kernels.cell_insert(
                table.keys, table.values, kernels.lattice_cell(root[0], root[1], root[2], 1, lmeta, lyaws), k
            )
            size = kernels.heap_push(heap.struct(Heap), size, epsilon * h0, 0.0, k)
        counters = self.counters
        counters[kernels.C_NODES] = len(roots)
        counters[kernels.C_BEST] = -1
        counters[kernels.C_HEAP] = size

    def step(self, target: int) -> None:
        """Expand nodes until ``target`` expansions in all (or the kernel stops)."""
        from .._core import kernels
        from .._core.structs import Heap, LatticeNodes

        counters, nodes, heap, table, s = self.counters, self.nodes, self.heap, self.table, self.s
        room = (target - int(counters[kernels.C_ITER])) * self.n_prims
        if int(counters[kernels.C_NODES]) + room > _MAX_NODES:
            raise InvalidInputError(
                f"the lattice search would pass {_MAX_NODES:,} nodes (about 200 GB): raise "
                f"cell_size (now {self.grid.cell:g}) or lower heading_bins (now {self.grid.n_bins}), or give it a "
                "time limit"
            )
        nodes.reserve(int(counters[kernels.C_NODES]) + room)
        heap.reserve(int(counters[kernels.C_HEAP]) + room)
        table.reserve(int(counters[kernels.C_NODES]) + room)
        kernels.lattice_expand(target, self.settings, s.prims, s.costs, s.body, s.cost_to_go,
                               nodes.struct(LatticeNodes, ckeys=table.keys, cvals=table.values),
                               heap.struct(Heap), counters)  # fmt: skip

    def next_round(self) -> bool:
        """ARA*'s next round: the suboptimality bound the round proved, then a smaller
        epsilon over the open and waiting nodes, re-keyed; False when done."""
        from .._core import kernels

        search, counters, nodes, heap, rounds = self.search, self.counters, self.nodes, self.heap, self.rounds
        incumbent = float(search[kernels.SEARCH_INCUMBENT])
        if not math.isfinite(incumbent):
            return False  # the open list ran out: no path at all
        n = int(counters[kernels.C_NODES])
        open_ = nodes.closed[:n] == 0
        f = nodes.g[:n] + nodes.h[:n]
        least = float(f[open_].min()) if open_.any() else np.inf
        eps_now = float(search[kernels.SEARCH_EPSILON])
        bound = min(eps_now, incumbent / least) if least > 0 else eps_now
        bound = max(1.0, bound)
        rounds.append({"epsilon": eps_now, "bound": bound, "time_s": time.perf_counter() - self.t0})
        if eps_now <= 1.0 or bound <= 1.0 + 1e-12:
            rounds[-1]["bound"] = 1.0
            return False
        if self.first_round:
            return False
        search[kernels.SEARCH_EPSILON] = _next_epsilon(eps_now, bound)
        search[kernels.SEARCH_ROUND] += 1.0
        keep = np.flatnonzero(open_ & (f < incumbent))
        keys = nodes.g[keep] + search[kernels.SEARCH_EPSILON] * nodes.h[keep]
        order = np.lexsort((keep, -nodes.g[keep], keys))  # sorted: already a heap
        heap.reserve(len(keep) + 1)
        heap.keys[: len(keep)] = keys[order]
        heap.ties[: len(keep)] = -nodes.g[keep][order]
        heap.values[: len(keep)] = keep[order]
        counters[kernels.C_HEAP] = len(keep)
        nodes.incons[:n] = False
        return True


def _record(details: dict, pruned: int, rounds: list[dict]) -> None:
    """What the search did, in the run's ``stats.details``: the arrivals it dropped and, with
    rounds, the suboptimality bound reached (1: the cheapest over the cell-pruned graph) and
    when each round ended."""
    details["pruned"] = pruned
    if rounds:
        details["epsilon"] = rounds[-1]["bound"]
        details["rounds"] = rounds
        if rounds[-1]["bound"] <= 1.0:
            details["optimal_s"] = rounds[-1]["time_s"]


def _exhausted_why(pruned: int, grid: _Grid) -> str:
    """Why a search that expanded every open cell found no path: proof when it dropped nothing."""
    if pruned == 0:
        # No arrival was dropped for another state in its cell, so the search covered every
        # chain of primitives: running out of states proves that none reaches the goal.
        return "every chain of primitives from the start is blocked before the goal (search exhausted)"
    return (
        f"the lattice search expanded every open cell without reaching the goal, but it "
        f"dropped {pruned:,} arrivals at cells already holding another state, so a path "
        f"may still exist: try a smaller cell size (now {grid.cell:g}) or more heading bins "
        f"(now {grid.n_bins}), or --planner rrt"
    )


def _next_epsilon(epsilon: float, bound: float) -> float:
    """The next round's inflation: half the way to 1 from the smaller of this round's epsilon and
    the bound it proved, and 1 once that is within 0.1 of it (3, 2, 1.5, 1.25, 1.125, 1)."""
    e = 1.0 + 0.5 * (min(epsilon, bound) - 1.0)
    return 1.0 if e < 1.1 else e


class _CellTable:
    """The hash table from lattice cell to node (see :func:`mprrt._core.kernels.cell_slot`),
    kept at most three quarters full. Linear probing then reads about eight slots for a missing
    cell when the table is fullest (Knuth's estimate), in one or two cache lines; and on a 384 m
    maze the table is hundreds of MB smaller than at half full."""

    def __init__(self, size: int) -> None:
        size = 1 << max(4, int(size - 1).bit_length())
        self.keys = np.full(size, -1, dtype=np.int64)
        self.values = np.zeros(size, dtype=np.int32)  # read only where the key is set

    def reserve(self, n: int) -> None:
        """Make room for ``n`` cells."""
        from .._core import kernels

        if 4 * n <= 3 * len(self.keys):
            return
        grown = _CellTable(max(4 * n // 3 + 1, 2 * len(self.keys)))
        kernels.cells_rehash(self.keys, self.values, grown.keys, grown.values)
        self.keys, self.values = grown.keys, grown.values
