"""A resolution-complete search over the primitives: Hybrid A* (Dolgov, Thrun, Montemerlo and
Diebel, "Practical search techniques in path planning for autonomous driving", 2008).

The search expands the real primitives from continuous states, in order of cost so far plus an
admissible cost-to-go, and keeps one continuous state per (x, y, heading) cell: the cheapest to
arrive while the cell is open. It is deterministic: no seed changes it.

The loop runs compiled (:func:`mprrt._core.kernels.lattice_expand`).
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass, field

import numpy as np

from .._checks import finite_float
from ..errors import InvalidInputError
from ._common import NodeArrays, goal_array
from .anytime import UNREACHABLE, run_anytime, setup_search
from .base import Planner, Run
from .problem import DEFAULT_HEURISTIC_CELL, Problem, free_start_poses
from .result import PlanResult, Tree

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

    cell_size: float = field(
        default=0.0,
        metadata={
            "help": "side of the (x, y) cells in metres, the start a cell centre (0: the primitive "
            "set's lattice resolution, else 0.2)"
        },
    )
    heading_bins: int = field(
        default=72, metadata={"help": "heading cells per full turn; bin 0 is centred on the start heading"}
    )
    heuristic_cell: float = field(
        default=DEFAULT_HEURISTIC_CELL,
        metadata={
            "help": "largest cell of the obstacle-aware cost-to-go lower bound (smaller: a quarter of the "
            "robot's inscribed radius)"
        },
    )
    epsilon: float = field(
        default=1.0,
        metadata={
            "help": "inflate the heuristic by this much for a fast first path within epsilon of the "
            "cheapest, then lower it to 1 as the budget allows (ARA*); 1: the cheapest path at once"
        },
    )
    name: str = "lattice"

    def __post_init__(self) -> None:
        if finite_float(self.cell_size, "cell size") < 0:
            raise InvalidInputError(
                f"cell size must be greater than 0 (or 0 for the default), got {self.cell_size!r}"
            )
        if finite_float(self.heuristic_cell, "heuristic cell") <= 0:
            raise InvalidInputError(f"heuristic cell must be greater than 0, got {self.heuristic_cell!r}")
        if not finite_float(self.epsilon, "epsilon") >= 1.0:
            raise InvalidInputError(f"epsilon must be at least 1, got {self.epsilon!r}")
        if (
            not isinstance(self.heading_bins, numbers.Integral)
            or isinstance(self.heading_bins, bool)
            or self.heading_bins < 1
        ):
            raise InvalidInputError(f"heading bins must be a positive integer, got {self.heading_bins!r}")

    def first_round(self, problem: Problem, run: Run) -> PlanResult:
        """The search's first round only: with ``epsilon > 1``, its first path, within
        ``epsilon`` of the optimum, and the bound that round proved (the seed of
        :mod:`~mprrt.planning.seeding`). ``problem``'s start and goal must have been checked."""
        return self._search(problem, run, first_round=True)

    def _search(self, problem: Problem, run: Run, *, first_round: bool = False) -> PlanResult:
        from .._core import kernels
        from .._core.structs import Heap, LatticeNodes, LatticeSettings

        pset = problem.primitives
        s = setup_search(problem, self.heuristic_cell, run.stats)
        start = problem.start
        cell = float(self.cell_size) or (pset.resolution or _DEFAULT_CELL)
        xmin, xmax, ymin, ymax = (float(b) for b in s.bounds)
        ix0 = math.floor((xmin - start[0]) / cell + 0.5)
        iy0 = math.floor((ymin - start[1]) / cell + 0.5)
        nx = math.floor((xmax - start[0]) / cell + 0.5) - ix0 + 1
        ny = math.floor((ymax - start[1]) / cell + 0.5) - iy0 + 1
        n_bins = pset.n_bins if pset.heading_dependent else int(self.heading_bins)
        n_dirs = 2 if problem.gear_change_penalty > 0 and (pset.directions < 0).any() else 1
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
        epsilon = float(self.epsilon)
        search = np.zeros(kernels.SEARCH_SIZE)
        search[kernels.SEARCH_EPSILON], search[kernels.SEARCH_INCUMBENT] = epsilon, np.inf
        search[kernels.SEARCH_ROUND] = 1.0
        n_prims = pset.max_bin_size
        cap = 4096
        # Every row is written when its node is made (the roots below, the others in the kernel)
        # and every heap entry when it is pushed, so the fills are zeros: room reserved but not
        # yet used costs no memory (see NodeArrays), which on a 384 m maze is hundreds of MB.
        # Node indices are int32 (the search stops short of _MAX_NODES): on a 384 m maze the peak,
        # at the cell table's doubling (12.6 M nodes), went from 1991 to 1771 MiB.
        nodes = NodeArrays({"poses": ((3,), np.float64, 0.0), "parents": ((), np.int32, 0),
                            "prims": ((), np.int32, 0), "g": ((), np.float64, 0.0),
                            "closed": ((), np.int32, 0), "h": ((), np.float64, 0.0),
                            "incons": ((), np.bool_, False)}, cap)  # fmt: skip
        heap = NodeArrays({"keys": ((), np.float64, 0.0), "ties": ((), np.float64, 0.0),
                           "values": ((), np.int32, 0)}, cap)  # fmt: skip
        table = _CellTable(2 * cap)
        # The roots: the start, or with a free start heading one state per heading bin, at the
        # bin's centre (bin 0 on heading 0), so that every root is a cell centre of its own. They
        # go on the open list in bin order; the kernel checks the goal as it pops each.
        if not problem.start_heading_free:
            roots = start[None, :]
        elif pset.heading_dependent:
            roots = problem.clear_roots()
        else:
            roots = problem.clear_roots(free_start_poses(start[:2], n_bins))
        nodes.reserve(len(roots))
        heap.reserve(len(roots))
        table.reserve(len(roots))
        h0 = float(s.heuristic.at(start[None, :2])[0])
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
        counters = np.zeros(kernels.N_COUNTERS, dtype=np.int64)
        counters[kernels.C_NODES] = len(roots)
        counters[kernels.C_BEST] = -1
        counters[kernels.C_HEAP] = size
        settings = LatticeSettings(goal_array(problem.goal), lmeta, lyaws, search)

        def step(target: int) -> None:
            room = (target - int(counters[kernels.C_ITER])) * n_prims
            if int(counters[kernels.C_NODES]) + room > _MAX_NODES:
                raise InvalidInputError(
                    f"the lattice search would pass {_MAX_NODES:,} nodes (about 200 GB): raise "
                    f"cell_size (now {cell:g}) or lower heading_bins (now {n_bins}), or give it a "
                    "time limit"
                )
            nodes.reserve(int(counters[kernels.C_NODES]) + room)
            heap.reserve(int(counters[kernels.C_HEAP]) + room)
            table.reserve(int(counters[kernels.C_NODES]) + room)
            kernels.lattice_expand(target, settings, s.prims, s.body, s.cost_to_go,
                                   nodes.struct(LatticeNodes, ckeys=table.keys, cvals=table.values),
                                   heap.struct(Heap), counters)  # fmt: skip

        rounds: list[dict] = []
        if epsilon == 1.0:
            termination = run.loop(step, counters, stop_at_goal=True)
            trace = None
            if counters[kernels.C_BEST] >= 0:
                rounds.append({"epsilon": 1.0, "bound": 1.0, "time_s": time.perf_counter() - run.t0})
        else:

            def next_round() -> bool:
                """ARA*'s next round: the suboptimality bound the round proved, then a smaller
                epsilon over the open and waiting nodes, re-keyed; False when done."""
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
                rounds.append({"epsilon": eps_now, "bound": bound, "time_s": time.perf_counter() - run.t0})
                if eps_now <= 1.0 or bound <= 1.0 + 1e-12:
                    rounds[-1]["bound"] = 1.0
                    return False
                if first_round:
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

            trace, termination = run_anytime(step, counters, lambda: nodes.g, run, on_exhausted=next_round)
        n = int(counters[kernels.C_NODES])
        # Views, not copies: copies, made while the heap and the cell table still live, would add
        # 48 bytes a node to the peak. The rows past n were never touched (zero fills).
        tree = Tree(nodes.poses[:n], nodes.parents[:n], nodes.prims[:n], nodes.g[:n])
        pruned = int(counters[kernels.C_PRUNED])
        run.stats.details["pruned"] = pruned
        if rounds:
            # The suboptimality bound reached (1: the cheapest over the cell-pruned graph), and
            # when each round ended.
            run.stats.details["epsilon"] = rounds[-1]["bound"]
            run.stats.details["rounds"] = rounds
            if rounds[-1]["bound"] <= 1.0:
                run.stats.details["optimal_s"] = rounds[-1]["time_s"]
        if s.start_unreachable:
            why = UNREACHABLE
        elif pruned == 0:
            # No arrival was dropped for another state in its cell, so the search covered every
            # chain of primitives: running out of states proves that none reaches the goal.
            why = "every chain of primitives from the start is blocked before the goal (search exhausted)"
        else:
            why = (
                f"the lattice search expanded every open cell without reaching the goal, but it "
                f"dropped {pruned:,} arrivals at cells already holding another state, so a path "
                f"may still exist: try a smaller cell size (now {cell:g}) or more heading bins "
                f"(now {n_bins}), or --planner rrt"
            )
        return run.finish(problem, tree, int(counters[kernels.C_BEST]), counters, termination,
                          exhausted_why=why, trace=trace, converges=epsilon > 1.0)  # fmt: skip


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
