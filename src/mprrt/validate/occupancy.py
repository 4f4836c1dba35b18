"""Certified clearance of motions to an occupancy grid, each occupied cell a closed square.

Independent of the planner's grid code: the grid is read through ``occupied``, ``resolution``
and ``origin`` only, and nothing of :class:`mprrt.world.occupancy.OccupancyGrid`'s own distances, the
collision index or the compiled core is used.

How a motion is measured
------------------------
A grid can hold 16 million cells and more, so nothing is built for the whole grid. Each motion
is cut into pieces (halving it) until the part of a piece's bounding box over the grid spans at
most ``_SPLIT_CELLS`` cells. For each piece, the occupied cells in its bounding box grown by a
search distance ``D`` are sliced out of the grid (a *window*), merged into rectangles (runs along
a row, then equal runs of consecutive rows), and the exact distance from the piece to each
rectangle is measured: GEOS for lines and points; for arcs,
:func:`~mprrt.validate.geometry._arc_segment` on the cell sides along each rectangle's boundary
(together exactly that boundary, and each side names its cell for the label), plus a
containment test of the arc's start (an arc that meets no side of a rectangle is wholly inside
or outside it). The label names the nearest cell, ``"occupied cell (ix, iy)"``.

Why the answer is exact: every cell outside the window is more than ``D`` from the piece's
bounding box along an axis, so more than ``D`` from the piece. If the nearest rectangle in the
window is at most ``D`` away, it is the nearest occupied cell of the whole grid. Otherwise (or
when the window holds no occupied cell) ``D`` grows, and meanwhile ``D`` itself is a certified
lower bound. The search stops once ``D`` reaches the motion's clearance to everything else
(bounds, walls, polygons), which is then its exact clearance, or when the window would exceed
``_MAX_WINDOW_CELLS`` (about 500 cells each way): the motion's clearance is then the lower
bound reached, and its label says so. Last, if such a lower bound is the least clearance of all the motions, the motions
that stopped there are searched *together*, through windows around all of them at once and
without that cap, until the least clearance is exact: a path far from every occupied cell costs
a few scans of the grid, not one per motion.

A piece that touches or enters an occupied cell has clearance 0, as for a polygon. Anything not
a number (an overflow, a malformed grid) fails closed, as a collision.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import shapely

from .geometry import _arc_extent, _arc_segment
from .motions import _Motion

#: A piece whose bounding box covers more grid cells than this is halved first: a long motion
#: is searched through a chain of small windows instead of one window of its whole box.
_SPLIT_CELLS = 64 * 64
#: No window larger than this is scanned for one motion (1M cells, a fraction of a millisecond);
#: beyond it the motion's clearance is the certified lower bound reached so far.
_MAX_WINDOW_CELLS = 1 << 20
#: The first search distance, in cells; it doubles while the window holds no occupied cell.
_FIRST_REACH = 4
#: Halving stops at this many pieces per motion, however large they still are (correct
#: either way: a larger piece only searches a larger window).
_MAX_PIECES = 512
_CHUNK = 200_000  # most arc-edge pairs evaluated at once

Box = tuple[float, float, float, float]  # xmin, xmax, ymin, ymax
Piece = tuple[str, np.ndarray, Box]  # ("line", (n, 2) points, box) or ("arc", [cx, cy, r, a0, da], box)

_GRID = "the occupancy grid"
_NAN = f"{_GRID} (distance not computable: overflow or NaN, counted as a collision)"


class _Found(NamedTuple):
    """A certified lower bound of a distance to the grid, what is nearest, and whether the
    bound is the distance itself."""

    value: float
    label: str
    exact: bool


class _Rects(NamedTuple):
    """Rectangles of whole occupied cells: grid rows and columns (inclusive) and their sides."""

    row_lo: np.ndarray
    row_hi: np.ndarray
    col_lo: np.ndarray
    col_hi: np.ndarray
    x0: np.ndarray
    x1: np.ndarray
    y0: np.ndarray
    y1: np.ndarray

    def take(self, keep: np.ndarray) -> _Rects:
        return _Rects(*(a[keep] for a in self))


def _better(found: _Found | None, best: _Found | None) -> bool:
    """Whether ``found`` lowers ``best`` (a NaN always does; at a tie, an exact value wins)."""
    if found is None:
        return False
    if best is None or math.isnan(found.value):
        return True
    return found.value < best.value or (found.value == best.value and found.exact and not best.exact)


class _Grid:
    """An occupancy grid as the validator reads it: the cells, their size and the origin."""

    def __init__(self, grid: object) -> None:
        self.error: str | None = None
        try:
            occ = np.asarray(grid.occupied)  # type: ignore[attr-defined]
            res = float(grid.resolution)  # type: ignore[attr-defined]
            origin = np.asarray(grid.origin, dtype=np.float64).reshape(2)  # type: ignore[attr-defined]
        except (AttributeError, TypeError, ValueError) as exc:
            occ, res, origin = np.zeros((1, 1), dtype=bool), 1.0, np.zeros(2)
            self.error = f"malformed ({exc})"
        if self.error is None:
            if occ.ndim != 2 or occ.size == 0 or occ.dtype != np.bool_:
                self.error = f"malformed (cells of shape {occ.shape} and dtype {occ.dtype})"
                occ = np.zeros((1, 1), dtype=bool)
            elif not (math.isfinite(res) and res > 0.0 and np.all(np.isfinite(origin))):
                self.error = f"malformed (resolution {res!r}, origin {origin.tolist()})"
                res, origin = 1.0, np.zeros(2)
        self.occupied = occ
        self.res = res
        self.ox, self.oy = float(origin[0]), float(origin[1])
        self.ny, self.nx = occ.shape
        self.extent = (self.ox, self.ox + self.nx * res, self.oy, self.oy + self.ny * res)

    # --- the entry ----------------------------------------------------------------------------

    def clearances(
        self, motions: Sequence[_Motion], limits: Sequence[float]
    ) -> list[tuple[float, str] | None]:
        """Certified distance from each motion to the nearest occupied cell.

        Parameters
        ----------
        motions : sequence of _Motion
        limits : sequence of float
            Each motion's clearance to everything else: the grid is searched no farther, and
            not at all for a motion whose limit is not above 0.

        Returns
        -------
        list of (float, str) or None
            Per motion: the distance (0 if the motion touches or enters a cell) and what is
            nearest; NaN when it cannot be computed (the caller counts it as a collision); None
            when no occupied cell is nearer than its limit. Exact, except for a motion that is
            not the nearest of all to the grid and lies more than about 500 cells from every
            occupied cell and obstacle: a certified lower bound, and the label says so.
        """
        if self.error is not None:
            return [(math.nan, f"{_GRID} ({self.error}, counted as a collision)")] * len(motions)
        found: list[_Found | None] = []
        pieces: list[list[Piece] | None] = []
        for mo, limit in zip(motions, limits, strict=True):
            split = self._split(mo) if limit > 0.0 else []
            pieces.append(split)
            if split is None:
                found.append(_Found(math.nan, _NAN, True))
            else:
                found.append(self._search(split, limit))
        self._settle_least(found, pieces, limits)
        return [None if f is None else (f.value, f.label) for f in found]

    # --- pieces -------------------------------------------------------------------------------

    def _split(self, motion: _Motion) -> list[Piece] | None:
        """The motion's lines and arcs, halved until each box is small; None if not finite."""
        todo = [("line", ln) for ln in motion.lines] + [("arc", _one_turn(a)) for a in motion.arcs]
        out: list[Piece] = []
        while todo:
            kind, geom = todo.pop()
            box = _arc_extent(geom) if kind == "arc" else _line_box(geom)
            if not all(math.isfinite(v) for v in box):
                return None
            if len(out) + len(todo) < _MAX_PIECES and self._cells_over(box) > _SPLIT_CELLS:
                todo += _halves(kind, geom)
            else:
                out.append((kind, geom, box))
        return out

    def _cells_over(self, box: Box) -> float:
        """How many cells the part of ``box`` over the grid spans (0 when it misses the grid)."""
        gx0, gx1, gy0, gy1 = self.extent
        w = (min(box[1], gx1) - max(box[0], gx0)) / self.res
        h = (min(box[3], gy1) - max(box[2], gy0)) / self.res
        return (w + 1.0) * (h + 1.0) if w >= 0.0 and h >= 0.0 else 0.0

    def _window(self, box: Box, reach: float) -> tuple[int, int, int, int]:
        """Rows ``r0:r1`` and columns ``c0:c1`` of every cell within ``reach`` of ``box`` along
        both axes, with one spare cell each side so that rounding cannot leave one out."""
        res = self.res

        def span(lo: float, hi: float, origin: float, n: int) -> tuple[int, int]:
            a = math.floor(max(min((lo - reach - origin) / res, n + 1.0), -1.0)) - 1
            b = math.floor(max(min((hi + reach - origin) / res, n + 1.0), -1.0)) + 2
            return max(a, 0), max(min(b, n), 0)

        c0, c1 = span(box[0], box[1], self.ox, self.nx)
        r0, r1 = span(box[2], box[3], self.oy, self.ny)
        return r0, max(r1, r0), c0, max(c1, c0)

    def _gaps(self, box: Box) -> tuple[float, float]:
        """How far ``box`` lies from the grid's extent along x and along y."""
        gx0, gx1, gy0, gy1 = self.extent
        return max(gx0 - box[1], box[0] - gx1, 0.0), max(gy0 - box[3], box[2] - gy1, 0.0)

    # --- one motion ---------------------------------------------------------------------------

    def _search(self, pieces: list[Piece], limit: float) -> _Found | None:
        """The least over the pieces of :meth:`_piece`, each searched no farther than the best yet."""
        best: _Found | None = None
        for piece in pieces:
            found = self._piece(piece, limit if best is None else min(limit, best.value))
            if _better(found, best):
                best = found
                if math.isnan(best.value) or (best.exact and best.value <= 0.0):
                    break  # nothing is nearer than touching, and a NaN is a collision already
        return best

    def _piece(self, piece: Piece, limit: float) -> _Found | None:
        """One piece's distance to the grid by growing windows; None if more than ``limit``."""
        box = piece[2]
        gap_x, gap_y = self._gaps(box)
        lower = math.hypot(gap_x, gap_y)  # no cell is nearer than the grid's own extent
        if not lower < limit:
            return None
        reach = max(_FIRST_REACH * self.res, gap_x, gap_y)
        while True:
            r0, r1, c0, c1 = self._window(box, reach)
            whole = r0 == 0 and c0 == 0 and r1 == self.ny and c1 == self.nx
            if (r1 - r0) * (c1 - c0) > _MAX_WINDOW_CELLS:
                return _Found(lower, _beyond(lower), False)
            block = self.occupied[r0:r1, c0:c1]
            if not block.any():
                if whole:
                    return None  # no cell is occupied: the grid is no obstacle
                lower = max(lower, reach)
                if not lower < limit:
                    return None
                reach *= 2.0
                continue
            found = self._measure(piece, self._rectangles(block, r0, c0), limit)
            if not found.value > reach or whole:  # a NaN stops here too
                return found
            lower = max(lower, reach)
            if not lower < limit:
                return None
            reach = found.value  # a window that far holds the nearest cell seen

    # --- the least clearance, made exact ------------------------------------------------------

    def _settle_least(
        self, found: list[_Found | None], pieces: list[list[Piece] | None], limits: Sequence[float]
    ) -> None:
        """If the least clearance of all motions is a capped lower bound, search the capped
        motions together, without the cap, until it is exact (``found`` is updated in place)."""
        low: dict[int, _Found | None] = {
            m: f for m, f in enumerate(found) if f is not None and not f.exact and f.value < limits[m]
        }
        if not low:
            return
        settled = math.inf  # the least clearance of the other motions, each exact
        for m, f in enumerate(found):
            if m not in low:
                v = limits[m] if f is None else min(limits[m], f.value)
                settled = min(settled, -math.inf if math.isnan(v) else v)
        values = {m: f.value for m, f in low.items() if f is not None}
        if min(values.values()) >= settled:
            return  # the least clearance is exact already
        ceiling = min(settled, *(limits[m] for m in low))
        group = {m: pieces[m] or [] for m in low}
        boxes = np.array([p[2] for ps in group.values() for p in ps])
        box = (boxes[:, 0].min(), boxes[:, 1].max(), boxes[:, 2].min(), boxes[:, 3].max())
        first = _first_point(next(p for ps in group.values() for p in ps))
        reach = max(min(values.values()), _FIRST_REACH * self.res)
        while True:
            r0, r1, c0, c1 = self._window(box, reach)
            whole = r0 == 0 and c0 == 0 and r1 == self.ny and c1 == self.nx
            block = self.occupied[r0:r1, c0:c1]
            if not block.any():
                if whole:  # no cell is occupied
                    low = dict.fromkeys(low)
                    break
                if not reach < ceiling:  # no cell within ``reach`` of any of them
                    low = {
                        m: _Found(max(reach, values[m]), _beyond(max(reach, values[m])), False) for m in low
                    }
                    break
                reach *= 2.0
                continue
            rects = self._rectangles(block, r0, c0)
            # Only rectangles that can hold the least matter: none farther from the group's box
            # than some piece is from some rectangle (its first point, say) or than the ceiling.
            cut = min(ceiling, float(_rect_distance(rects, first[0], first[0], first[1], first[1]).min()))
            gap = _rect_distance(rects, *box)
            near = ~(gap > cut + 1e-9 * (1.0 + abs(cut)))
            skipped = float(gap[~near].min()) if not near.all() else math.inf
            rects = rects.take(np.flatnonzero(near))
            bound = skipped if whole else min(skipped, reach)  # what the cells not measured promise
            for m, ps in group.items():
                best: _Found | None = None
                for piece in ps:
                    f = self._measure(piece, rects, cut)
                    if _better(f, best):
                        best = f
                if best is None or not best.value <= bound:
                    best = _Found(bound, _beyond(bound), False)
                if best.exact or best.value > values[m]:
                    low[m], values[m] = best, best.value
            least = min(values.values())
            exact_least = any(f is not None and f.exact and f.value == least for f in low.values())
            if math.isnan(least) or exact_least:
                break
            if not reach < ceiling or whole:
                break  # the least is at least ``ceiling``: another motion or obstacle is nearer
            reach = max(2.0 * reach, least)
        for m, f in low.items():
            found[m] = f

    # --- rectangles and their distances -------------------------------------------------------

    def _rectangles(self, block: np.ndarray, r0: int, c0: int) -> _Rects:
        """The occupied cells of ``block`` (whose first cell is row ``r0``, column ``c0``) as
        rectangles: runs along each row, then runs with the same columns in consecutive rows."""
        h, w = block.shape
        pad = np.zeros((h, w + 2), dtype=np.int8)
        pad[:, 1:-1] = block
        step = np.diff(pad, axis=1)
        rows, starts = np.nonzero(step == 1)
        _, stops = np.nonzero(step == -1)  # the same rows in the same order: one stop per start
        order = np.lexsort((rows, stops, starts))
        rows, starts, stops = rows[order], starts[order], stops[order]
        new = np.ones(len(rows), dtype=bool)
        new[1:] = (starts[1:] != starts[:-1]) | (stops[1:] != stops[:-1]) | (rows[1:] != rows[:-1] + 1)
        first = np.flatnonzero(new)
        last = np.append(first[1:], len(rows)) - 1
        row_lo, row_hi = rows[first] + r0, rows[last] + r0
        col_lo, col_hi = starts[first] + c0, stops[first] - 1 + c0
        res = self.res
        # The same arithmetic as a cell's own sides, origin + index * resolution.
        return _Rects(
            row_lo,
            row_hi,
            col_lo,
            col_hi,
            self.ox + col_lo * res,
            self.ox + (col_hi + 1) * res,
            self.oy + row_lo * res,
            self.oy + (row_hi + 1) * res,
        )

    def _measure(self, piece: Piece, rects: _Rects, cut: float) -> _Found:
        """Distance from ``piece`` to the union of ``rects``: exact when it is at most ``cut``,
        otherwise a certified lower bound above ``cut``."""
        kind, geom, box = piece
        if not len(rects.x0):
            return _Found(math.inf, _beyond(math.inf), False)
        # Cheap bounds to skip far rectangles: the gap to the piece's box is at most the true
        # distance, and the distance from the piece's first point at least the piece's.
        gap = _rect_distance(rects, *box)
        px, py = _first_point(piece)
        cut = min(float(_rect_distance(rects, px, px, py, py).min()), cut)
        near = ~(gap > cut + 1e-9 * (1.0 + abs(cut)))  # a NaN is kept: fails closed
        skipped = float(gap[~near].min()) if not near.all() else math.inf
        keep = np.flatnonzero(near)
        if not len(keep):
            return _Found(skipped, _beyond(skipped), False)
        r = rects.take(keep)
        dist, cell = _line_nearest(geom, r, self) if kind == "line" else _arc_nearest(geom, r, self)
        if math.isnan(dist):
            return _Found(math.nan, _NAN, True)
        if not dist <= skipped:  # only when both are above ``cut``: a lower bound will do
            return _Found(skipped, _beyond(skipped), False)
        return _Found(dist, f"occupied cell ({cell[0]}, {cell[1]})", True)

    def _cell_of(self, x: float, y: float, rects: _Rects, k: int) -> tuple[int, int]:
        """The cell of rectangle ``k`` that holds the point ``(x, y)`` of it (or is next to it)."""

        def clamp(v: float, o: float, lo: int, hi: int) -> int:
            f = math.floor((v - o) / self.res) if math.isfinite(v) else lo
            return int(min(max(f, lo), hi))

        return (
            clamp(x, self.ox, int(rects.col_lo[k]), int(rects.col_hi[k])),
            clamp(y, self.oy, int(rects.row_lo[k]), int(rects.row_hi[k])),
        )


def _line_box(pts: np.ndarray) -> Box:
    return float(pts[:, 0].min()), float(pts[:, 0].max()), float(pts[:, 1].min()), float(pts[:, 1].max())


def _line_geometry(pts: np.ndarray) -> shapely.Geometry:
    return shapely.Point(pts[0]) if np.all(pts == pts[0]) else shapely.LineString(pts)


def _rect_distance(rects: _Rects, xmin: float, xmax: float, ymin: float, ymax: float) -> np.ndarray:
    """Distance between the box ``[xmin, xmax] x [ymin, ymax]`` and each rectangle."""
    zero = np.zeros_like(rects.x0)
    dx = np.maximum(np.maximum(rects.x0 - xmax, xmin - rects.x1), zero)
    dy = np.maximum(np.maximum(rects.y0 - ymax, ymin - rects.y1), zero)
    return np.hypot(dx, dy)


def _line_nearest(pts: np.ndarray, rects: _Rects, grid: _Grid) -> tuple[float, tuple[int, int]]:
    """GEOS distance from a polyline (or point) to the nearest closed rectangle (0 where it
    touches one), and a cell of that rectangle at that distance."""
    line = _line_geometry(pts)
    boxes = shapely.box(rects.x0, rects.y0, rects.x1, rects.y1)
    d = shapely.distance(line, boxes)
    if not np.isfinite(d).all():
        return math.nan, (-1, -1)
    k = int(np.argmin(d))
    qx, qy = shapely.get_coordinates(shapely.shortest_line(line, boxes[k]))[-1]
    return float(d[k]), grid._cell_of(float(qx), float(qy), rects, k)


def _ranges(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every integer of each range ``lo[k]..hi[k]`` (inclusive), and its ``k``."""
    n = hi - lo + 1
    owner = np.repeat(np.arange(len(lo)), n)
    return np.repeat(lo - (np.cumsum(n) - n), n) + np.arange(int(n.sum())), owner


def _arc_nearest(arc: np.ndarray, rects: _Rects, grid: _Grid) -> tuple[float, tuple[int, int]]:
    """Exact distance from an arc to the nearest closed rectangle, and a cell at that distance.

    Measured to the cell sides along each rectangle's boundary (together exactly its
    boundary), so that the nearest side names its cell; an arc that meets no side of a
    rectangle lies wholly inside or outside it, which its start tells.
    """
    sx, sy = _arc_start(arc)
    inside = ~((sx < rects.x0) | (sx > rects.x1) | (sy < rects.y0) | (sy > rects.y1))
    if inside.any():
        k = int(np.argmax(inside))
        return 0.0, grid._cell_of(sx, sy, rects, k)
    res, ox, oy = grid.res, grid.ox, grid.oy
    cols, kc = _ranges(rects.col_lo, rects.col_hi)
    rows, kr = _ranges(rects.row_lo, rects.row_hi)
    xa, xb = ox + cols * res, ox + (cols + 1) * res
    ya, yb = oy + rows * res, oy + (rows + 1) * res
    y0, y1, x0, x1 = rects.y0[kc], rects.y1[kc], rects.x0[kr], rects.x1[kr]
    sides = np.vstack(
        [
            np.stack([xa, y0, xb, y0], axis=1),  # bottom
            np.stack([xa, y1, xb, y1], axis=1),  # top
            np.stack([x0, ya, x0, yb], axis=1),  # left
            np.stack([x1, ya, x1, yb], axis=1),  # right
        ]
    )
    owners = np.vstack(
        [
            np.stack([cols, rects.row_lo[kc]], axis=1),
            np.stack([cols, rects.row_hi[kc]], axis=1),
            np.stack([rects.col_lo[kr], rows], axis=1),
            np.stack([rects.col_hi[kr], rows], axis=1),
        ]
    )
    d = np.concatenate(
        [_arc_segment(arc[None, :], sides[lo : lo + _CHUNK])[0] for lo in range(0, len(sides), _CHUNK)]
    )
    if np.isnan(d).any():
        return math.nan, (-1, -1)
    j = int(np.argmin(d))
    return float(d[j]), (int(owners[j, 0]), int(owners[j, 1]))


def _arc_start(arc: np.ndarray) -> tuple[float, float]:
    cx, cy, r, a0, _ = (float(v) for v in arc)
    return cx + r * math.cos(a0), cy + r * math.sin(a0)


def _first_point(piece: Piece) -> tuple[float, float]:
    kind, geom, _ = piece
    return _arc_start(geom) if kind == "arc" else (float(geom[0, 0]), float(geom[0, 1]))


def _beyond(distance: float) -> str:
    """The label of a lower bound: no occupied cell was found nearer."""
    return f"{_GRID} (no occupied cell within {distance:.6g}: a lower bound, search capped)"


def _one_turn(arc: np.ndarray) -> np.ndarray:
    """An arc turning by a full turn or more is its whole circle: turning by exactly one."""
    arc = np.asarray(arc, dtype=np.float64)
    if not abs(arc[4]) >= 2.0 * math.pi:
        return arc
    return np.array([arc[0], arc[1], arc[2], arc[3], math.copysign(2.0 * math.pi, arc[4])])


def _halves(kind: str, geom: np.ndarray) -> list[tuple[str, np.ndarray]]:
    """Two pieces whose union is the piece (up to rounding in the point they share)."""
    if kind == "arc":
        cx, cy, r, a0, da = (float(v) for v in geom)
        half = 0.5 * da
        return [
            ("arc", np.array([cx, cy, r, a0, half])),
            ("arc", np.array([cx, cy, r, a0 + half, da - half])),
        ]
    if len(geom) > 2:
        mid = len(geom) // 2
        return [("line", geom[: mid + 1]), ("line", geom[mid:])]
    a, b = geom[0], geom[-1]
    m = a + 0.5 * (b - a)
    return [("line", np.vstack([a, m])), ("line", np.vstack([m, b]))]
