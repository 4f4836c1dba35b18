"""Where each number sits in the flat arrays the kernels share with Python.

The kernels take small float64 and int64 arrays whose slots mean something (a goal's tolerance,
a quadtree's depth, a counter): numba reads a module-level integer as a constant, so a named
slot costs nothing in a kernel, and Python that packs or reads these arrays uses the same
names. Each position is written here and nowhere else. Nothing here needs numba.
"""

from __future__ import annotations

# --- the counters: int64, shared by Python and a planner's kernel ------------------------------
# C_NODES is the number of node rows in use; C_IMPROVED is set when the best path improved (the
# anytime planners return then, so that Python can read the clock); C_WITNESSES, C_FREE_TOP and
# C_HEAP size SST's witness set, its list of free node rows and the lattice search's heap;
# C_PRUNED counts the lattice arrivals dropped for a different state already in their cell.
(C_NODES, C_ITER, C_BEST, C_EXHAUSTED, C_CHECKS,
 C_IMPROVED, C_WITNESSES, C_FREE_TOP, C_HEAP, C_PRUNED) = range(10)  # fmt: skip
N_COUNTERS = 10

# --- the goal region: [x, y, tolerance, has_yaw, yaw, yaw_tolerance] ----------------------------
GOAL_X, GOAL_Y, GOAL_TOLERANCE, GOAL_HAS_YAW, GOAL_YAW, GOAL_YAW_TOLERANCE = range(6)
GOAL_SIZE = 6

# --- a uniform grid: [x0, y0, cell, nx, ny], the first five numbers of the occupancy grid's
# ``gmeta`` (cell = resolution; nx = 0: no grid), SST's witness grid ``wmeta``, the cost-to-go's
# ``meta``, the lattice's ``lmeta``, and of the collision index's ``cf`` from CF_GRID on.
GRID_X0, GRID_Y0, GRID_CELL, GRID_NX, GRID_NY = range(5)
GRID_SIZE = 5

# --- the collision index (see mprrt.world.index.CollisionIndex.packed) ---------------------------
# It travels as two flat arrays: passing a dozen arrays to a function costs a reference-count
# update on each, per call, which is per sample here. ``cf`` (float64): the bounds, the grid
# (from CF_GRID), then from CF_EDGES the edges (E x 4), their offsets (E), the polygon edges and
# the cells' clearance lower bounds. ``ci`` (int64): a header of E, the start of each int section
# and of the clearances in cf, then cell_start, cell_edges, cell_state, cell_poly_start,
# cell_polys and poly_start.
CF_XMIN, CF_XMAX, CF_YMIN, CF_YMAX = range(4)
CF_GRID = 4
CF_EDGES = CF_GRID + GRID_SIZE
(CI_NEDGES, CI_CELL_START, CI_CELL_EDGES, CI_CELL_STATE, CI_CELL_POLY_START, CI_CELL_POLYS,
 CI_POLY_START, CI_CELL_CLEARANCE) = range(8)  # fmt: skip
CI_HEADER = 8  # the header's length: the sections start after it

# --- the quadtree's ``params``: x0, y0, width, height, depth, then the cell sizes of each level --
QT_LEVELS = 11  # the most levels either tree may have
QT_X0, QT_Y0, QT_WIDTH, QT_HEIGHT, QT_DEPTH = range(5)
QT_CELL_WIDTHS = 5  # QT_LEVELS cell widths, level 0 first
QT_CELL_HEIGHTS = QT_CELL_WIDTHS + QT_LEVELS
QT_SIZE = QT_CELL_HEIGHTS + QT_LEVELS

# --- AO-RRT's octree over (x, y, cost): x0, y0, c0, width, height, cost extent, depth, then
# 2^-level for each level -------------------------------------------------------------------------
OT_X0, OT_Y0, OT_C0, OT_WIDTH, OT_HEIGHT, OT_COST_EXTENT, OT_DEPTH = range(7)
OT_SCALES = 7
OT_SIZE = OT_SCALES + QT_LEVELS

# --- the cost-to-go's ``meta``: the grid, then how a corner's distance ``d`` becomes the bound,
# ``cost_per_length * max(0, d / stretch - offset)`` --------------------------------------------
CTG_STRETCH, CTG_OFFSET, CTG_COST_PER_LENGTH = range(GRID_SIZE, GRID_SIZE + 3)
CTG_META_SIZE = GRID_SIZE + 3
# Its search's ``counters``: the current bucket, the open and settled corners, whether the search
# is exhausted, then the head of each of the four buckets' lists.
CTG_BUCKET, CTG_OPEN, CTG_SETTLED, CTG_DONE = range(4)
CTG_HEAD = 4
CTG_COUNTERS_SIZE = CTG_HEAD + 4

# --- the lattice's ``lmeta``: the grid of cell centres, then the heading bins, the heading of
# bin 0, and the directions (2 when reverse arrivals have cells of their own) -------------------
LAT_BINS, LAT_YAW0, LAT_DIRECTIONS = range(GRID_SIZE, GRID_SIZE + 3)
LAT_META_SIZE = GRID_SIZE + 3
# Its ``search``: the heuristic's inflation epsilon, the incumbent's cost, the anytime round.
SEARCH_EPSILON, SEARCH_INCUMBENT, SEARCH_ROUND = range(3)
SEARCH_SIZE = 3

# --- the validity checker packed for OMPL's callbacks (mprrt._core.packed_checker) -------------
# Rows of the span table: five per collision grid (its cf, ci, margin, gmeta and rows) for the
# body's five grids (outer, inner, cover, coarse, edge), then the body's arrays, then the
# primitive table's.
PACK_CF, PACK_CI, PACK_MARGIN, PACK_GMETA, PACK_ROWS = range(5)
PACK_PER_GRID = 5
PACK_OUTER, PACK_INNER, PACK_COVER, PACK_COARSE, PACK_EDGE = range(5)  # the grids, in order
(PACK_DISCS, PACK_CENTRES, PACK_STARTS, PACK_POINTS, PACK_USE_INNER,
 PACK_ENDS, PACK_SAMPLES, PACK_COUNTS, PACK_REACH, PACK_BIN_STARTS, PACK_BIN_YAWS,
 PACK_DIRECTIONS) = range(5 * PACK_PER_GRID, 5 * PACK_PER_GRID + 12)  # fmt: skip
PACK_SIZE = 5 * PACK_PER_GRID + 12
