"""Certified clearance of a polygon footprint swept continuously along a path's motions.

Independent of the planner's footprint check: the footprint is read as its vertices only, each
motion is rebuilt from its primitive's description (as :mod:`mprrt.validate.motions` does for a
disc's centre), and the distances are shapely's (GEOS) or written here.

What is measured
----------------
The footprint ``F`` is a simple polygon in the robot's frame; its reach ``R`` is its farthest
vertex's distance from the reference point (no body point is farther). Placed at a pose
``q = (x, y, theta)`` it is ``F(q)``, and its clearance is

``d(q) = min(`` the walls' ``dist(F(q), centreline) - half_width``, the polygons' and the
occupied cells' ``dist(F(q), obstacle)`` (0 when they meet), the vertices' signed distances to
the bounds' sides ``x - xmin``, ``xmax - x``, ``y - ymin``, ``ymax - y`` ``)``,

exact at a pose up to rounding (a linear function over a polygon is least at a vertex, so the
vertices give the footprint's distance to the bounds). Obstacles that cannot be nearest are
skipped with a cheap bound: no body point is farther than ``R`` from the reference point, so
``dist(F(q), o) >= dist(reference point, o) - R``. An occupancy grid is searched in a window of
cells around each stretch of motion grown until no cell outside it can be nearest, as in
:mod:`mprrt.validate.grid`; past about 1M cells the window stops, and its reach minus ``R``
(a lower bound) stands in for the farther cells.

The certificate
---------------
Every motion is a chain of pieces ``q(u)``, ``u`` in ``[0, 1]``, along which the reference
point's travel ``s(u)`` and the heading ``theta(u)`` are linear in ``u``: an arc, a turn in place,
a straight, or one gap of a sampled primitive (straight while turning at a constant rate, the
shorter way round). Between ``u = a`` and ``u = b`` a body point at ``rho <= R`` from the
reference point moves along a path no longer than ``ds + rho |dtheta|``, so at most

``L(a, b) = |s(b) - s(a)| + R |theta(b) - theta(a)|``,

which is additive: ``L(a, w) + L(w, b) = L(a, b)`` for ``a <= w <= b``. Every point of
``F(q(w))`` is then within ``L(a, w)`` of a point of ``F(q(a))`` and conversely, and each term of
``d`` (a distance from the placed footprint, or a vertex's distance to a side) changes by at most
that: ``|d(q(w)) - d(q(a))| <= L(a, w)``. Hence, for ``w`` in ``[a, b]``,

``d(q(w)) >= max(d(q(a)) - L(a, w), d(q(b)) - L(w, b)) >= (d(q(a)) + d(q(b)) - L(a, b)) / 2``,

and an interval with ``d(q(a)) + d(q(b)) >= L(a, b)`` is clear (touching allowed) all along.

Each motion starts as a uniform subdivision, intervals with ``L`` at most 0.05 (coarser for a
motion longer than 20,000 such steps); an interval that fails the test is halved, and so on, at
most 30 times and within a budget of 20,000 new poses per motion (and 1M per path). A pose where
the footprint overlaps an obstacle (``d < -1e-9``, or the footprint shrunk by 1e-9 still meeting
a polygon, a cell or a wall's centreline, which a distance of 0 cannot tell from touching) is a
collision; an interval still failing when the halving stops leaves the motion *not certified*,
which fails closed like a collision.

Rounding. As everywhere in the validator, 1e-9 absorbs rounding: an interval passes when
``d(q(a)) + d(q(b)) >= L(a, b) - 5e-10``, so ``d >= -2.5e-10`` along it. For a polygon or a
cell, whose distance is never negative, that says nothing, but the first bound above does: it is
at most 0 only on one stretch of the interval, over which body points move at most 5e-10; right
before it the body is clear (or the stretch starts at ``a``, which is checked), so it overlaps
the obstacle by no more than that.

The reported clearance of a path is the least ``d`` found at the poses evaluated. These are
poses of the motions and the values exact, so it is at least the true least clearance along
them (unless a capped grid window's lower bound stood in), and, for a certified path, at most
half an interval's ``L`` above it (0.025, or more for a motion whose ``L`` exceeds 1,000): the
interval holding the true least passed the test.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from .geometry import _compose, _point_segment, _wrap
from .grid import _FIRST_REACH, _MAX_WINDOW_CELLS, _Grid, _Rects
from .motions import _Prim
from .report import SLACK, _fmt

if TYPE_CHECKING:
    from ..world import World

#: Largest L (reference travel plus reach times turn) of an interval of the first subdivision.
_STEP = 0.05
#: Most intervals of a motion's first subdivision: a longer motion starts with coarser ones.
_MAX_INITIAL = 20_000
#: Most halvings of an interval, and most new poses the halving may add to one motion and to
#: the whole path (a path touching obstacles everywhere fails in seconds, not hours).
_MAX_DEPTH = 30
_MAX_EXTRA = 20_000
_MAX_EXTRA_PATH = 1_000_000
#: Most poses of the first subdivisions measured together (motions are taken in batches).
_BATCH_POSES = 100_000
#: Intervals of a piece that share one window of grid cells.
_CHUNK_INTERVALS = 16
#: Most (pose, obstacle) bounds computed in one numpy block, and most poses measured at once.
_BLOCK = 1 << 20
_MEASURE_BLOCK = 1 << 15
#: Most vertices of a footprint (as :data:`mprrt.robot.MAX_FOOTPRINT_VERTICES`).
MAX_VERTICES = 256
#: An interval passes when d(a) + d(b) >= L - _PASS_SLACK.
_PASS_SLACK = 0.5 * SLACK

_ARC, _LINE = 0.0, 1.0
# Codes of what is nearest at a pose, besides obstacle indexes (>= 0).
_SIDES = ("the bounds (x min)", "the bounds (x max)", "the bounds (y min)", "the bounds (y max)")
_CAP, _NAN = -5, -6


# --- the footprint --------------------------------------------------------------------------


def _read_vertices(value: Any, what: str) -> tuple[np.ndarray | None, str | None]:
    """A footprint's vertices as a (V, 2) array, or the problem with them.

    Checked here rather than trusted: 3 to :data:`MAX_VERTICES` finite ``[x, y]`` pairs, no
    vertex repeated, a simple polygon with an area.
    """
    try:
        if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
            raise TypeError
        if not 3 <= len(value) <= MAX_VERTICES:
            return None, f"{what} must have 3 to {MAX_VERTICES} vertices, got {len(value)}"
        if any(isinstance(v, (bool, np.bool_)) for row in value for v in row):
            raise TypeError
        verts = np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        return None, f"{what} must be a list of [x, y] vertices, got {_short(value)}"
    if verts.shape != (len(value), 2):
        return None, f"{what} must be a list of [x, y] vertices, got {_short(value)}"
    if not np.all(np.isfinite(verts)):
        return None, f"{what} must be finite numbers, got {_short(value)}"
    if np.abs(verts).max() > 1e16:
        return None, f"{what} must be within 1e16 of the reference point"
    step = np.hypot(*(np.roll(verts, -1, axis=0) - verts).T)
    if (step == 0.0).any():
        i = int(np.argmax(step == 0.0))
        return None, f"{what}: vertex {i} {verts[i].tolist()} is repeated"
    poly = shapely.Polygon(verts)
    if not poly.is_valid:
        return None, (
            f"{what} {_short(verts.tolist())} is not a simple polygon ({shapely.is_valid_reason(poly)})"
        )
    if not poly.area > 1e-12 * max(1.0, float(np.abs(verts).max())) ** 2:
        return None, f"{what} {_short(verts.tolist())} has no area"
    return verts, None


def _reach(verts: np.ndarray) -> float:
    """Distance of the farthest vertex, hence of the farthest body point, from the origin."""
    return float(np.hypot(verts[:, 0], verts[:, 1]).max())


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


# --- motions as pieces ----------------------------------------------------------------------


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


# --- the world, as the footprint check measures it ------------------------------------------


class _Scene:
    """A world's obstacles and a footprint: the exact clearance of the footprint at poses."""

    def __init__(self, world: World, verts: np.ndarray) -> None:
        self.verts = np.asarray(verts, dtype=np.float64)
        self.reach = _reach(self.verts)
        self.bounds = np.asarray(world.bounds, dtype=np.float64).reshape(4)
        segs, hws, owners = [], [], []
        for i, wall in enumerate(world.walls):
            pts = np.asarray(wall.points, dtype=np.float64).reshape(-1, 2)
            if len(pts) == 1:
                pts = np.vstack([pts, pts])
            segs.append(np.hstack([pts[:-1], pts[1:]]))
            hws.append(np.full(len(pts) - 1, float(wall.half_width)))
            owners.append(np.full(len(pts) - 1, i))
        self.seg = np.vstack(segs) if segs else np.zeros((0, 4))
        seg_hw = np.concatenate(hws) if hws else np.zeros(0)
        self.seg_wall = np.concatenate(owners) if owners else np.zeros(0, dtype=np.int64)
        point = (self.seg[:, 0] == self.seg[:, 2]) & (self.seg[:, 1] == self.seg[:, 3])
        seg_geoms = shapely.linestrings(self.seg.reshape(-1, 2, 2)) if len(self.seg) else np.zeros(0, object)
        if point.any():
            seg_geoms[point] = shapely.points(self.seg[point, :2])
        polys = [shapely.Polygon(np.asarray(p, dtype=np.float64).reshape(-1, 2)) for p in world.polygons]
        self.polys = np.array(polys, dtype=object)
        self.n_seg, self.n_poly = len(self.seg), len(self.polys)
        # Every obstacle by one index: wall segments, polygons, then rectangles of grid cells.
        self.cores = np.concatenate([seg_geoms, self.polys]).astype(object)
        self.offsets = np.concatenate([seg_hw, np.zeros(self.n_poly)])
        shapely.prepare(self.cores)
        grid = getattr(world, "grid", None)
        self.grid = None if grid is None else _Grid(grid)
        self._rect_parts: list[_Rects] = []
        self.rects: _Rects | None = None
        self.chunk_lo = np.zeros(0, dtype=np.int64)
        self.chunk_hi = np.zeros(0, dtype=np.int64)
        self.chunk_cap = np.zeros(0)

    # --- grid cells near stretches of motion ----------------------------------------------

    def add_chunks(self, boxes: np.ndarray, refs: Sequence[np.ndarray], grow: np.ndarray) -> np.ndarray:
        """Find the occupied cells that can be nearest to the footprint at any pose whose
        reference point lies in each box ``[xmin, xmax, ymin, ymax]`` (its motion's poses
        ``refs`` and everything within ``grow`` of them); return the chunks' ids."""
        first = len(self.chunk_cap)
        if self.grid is None or self.grid.error is not None:
            n = len(boxes)
            self.chunk_lo = np.concatenate([self.chunk_lo, np.zeros(n, dtype=np.int64)])
            self.chunk_hi = np.concatenate([self.chunk_hi, np.zeros(n, dtype=np.int64)])
            self.chunk_cap = np.concatenate([self.chunk_cap, np.full(n, math.inf)])
            return np.arange(first, first + n)
        count = 0 if self.rects is None else len(self.rects.x0)
        lo, hi, caps = [], [], []
        for box, ref, g in zip(boxes, refs, grow, strict=True):
            rects, cap = self._cells_near(box, ref, float(g))
            lo.append(count)
            count += len(rects.x0)
            hi.append(count)
            caps.append(cap)
            if len(rects.x0):
                self._rect_parts.append(rects)
        if self._rect_parts:
            self.rects = _Rects(*(np.concatenate(parts) for parts in zip(*self._rect_parts, strict=True)))
            boxes_geom = shapely.box(self.rects.x0, self.rects.y0, self.rects.x1, self.rects.y1)
            shapely.prepare(boxes_geom)
            self.cores = np.concatenate([self.cores[: self.n_seg + self.n_poly], boxes_geom]).astype(object)
            self.offsets = np.concatenate(
                [self.offsets[: self.n_seg + self.n_poly], np.zeros(len(boxes_geom))]
            )
        self.chunk_lo = np.concatenate([self.chunk_lo, np.array(lo, dtype=np.int64)])
        self.chunk_hi = np.concatenate([self.chunk_hi, np.array(hi, dtype=np.int64)])
        self.chunk_cap = np.concatenate([self.chunk_cap, np.array(caps)])
        return np.arange(first, first + len(boxes))

    def _cells_near(self, box: np.ndarray, ref: np.ndarray, grow: float) -> tuple[_Rects, float]:
        """The rectangles of occupied cells that can be nearest, and a lower bound of the
        footprint's distance to every other cell (``inf`` when none is left out).

        A pose of the box has its reference point within ``delta + grow`` of some cell, where
        ``delta`` is the largest distance from one of ``ref`` to its nearest cell; so the body
        is within ``delta + grow + R`` of it, and a cell more than ``delta + grow + 2 R`` from
        the reference point cannot be nearest. The window grows until it holds every cell that
        close, or stops at ``_MAX_WINDOW_CELLS``: cells outside a window of reach ``D`` are more
        than ``D`` from every reference point of the box, so more than ``D - R`` from the body.
        """
        grid = self.grid
        assert grid is not None
        empty = _Rects(*(np.zeros(0, dtype=np.int64) for _ in range(4)), *(np.zeros(0) for _ in range(4)))
        r = self.reach
        bx = (float(box[0]), float(box[1]), float(box[2]), float(box[3]))
        if not all(math.isfinite(v) for v in (*bx, grow)):
            return empty, -math.inf  # a motion that overflowed: a collision, whatever the grid
        # No cell is nearer than the grid's extent: start the search there.
        reach = max(_FIRST_REACH * grid.res, 2.0 * r + grow, *grid._gaps(bx))
        found: tuple[_Rects, float] | None = None
        while True:
            r0, r1, c0, c1 = grid._window(bx, reach)
            whole = r0 == 0 and c0 == 0 and r1 == grid.ny and c1 == grid.nx
            if (r1 - r0) * (c1 - c0) > _MAX_WINDOW_CELLS:
                if found is not None:
                    return found
                gap_x, gap_y = grid._gaps(bx)
                return empty, math.hypot(gap_x, gap_y) - r  # no cell is nearer than the grid's extent
            block = grid.occupied[r0:r1, c0:c1]
            if not block.any():
                if whole:
                    return empty, math.inf
                found = (empty, reach - r)
                reach *= 2.0
                continue
            rects = grid._rectangles(block, r0, c0)
            delta = float(_point_rects(ref[:, 0], ref[:, 1], rects).min(axis=1).max())
            need = delta + grow + 2.0 * r
            if whole:
                return rects, math.inf
            if need <= reach or not math.isfinite(need):
                return rects, reach - r
            found = (rects, reach - r)
            reach = need

    # --- the clearance at poses -------------------------------------------------------------

    def measure(
        self, poses: np.ndarray, chunk: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The footprint's clearance at each pose (N,), what is nearest (a code), and whether
        it collides there.

        Fails closed: a distance that is not a number is ``-inf``, a collision.
        """
        out = []
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            for lo in range(0, len(poses), _MEASURE_BLOCK):  # bounded memory: footprints are objects
                hi = lo + _MEASURE_BLOCK
                out.append(self._measure(poses[lo:hi], None if chunk is None else chunk[lo:hi]))
        if len(out) == 1:
            return out[0]
        d, code, hit = zip(*out, strict=True)
        return np.concatenate(d), np.concatenate(code), np.concatenate(hit)

    def _measure(
        self, poses: np.ndarray, chunk: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        n = len(poses)
        c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
        vx = poses[:, 0:1] + c * self.verts[None, :, 0] - s * self.verts[None, :, 1]
        vy = poses[:, 1:2] + s * self.verts[None, :, 0] + c * self.verts[None, :, 1]
        # A pose that overflowed is a collision; its footprint is measured as a stand-in.
        broken = ~(np.isfinite(vx).all(axis=1) & np.isfinite(vy).all(axis=1))
        vx[broken], vy[broken] = self.verts[:, 0], self.verts[:, 1]
        b = self.bounds
        sides = np.stack([vx.min(1) - b[0], b[1] - vx.max(1), vy.min(1) - b[2], b[3] - vy.max(1)], axis=1)
        side = np.argmin(np.where(np.isnan(sides), -np.inf, sides), axis=1)
        best = sides[np.arange(n), side]
        code = -1 - side
        hit = np.zeros(n, dtype=bool)
        if self.grid is not None and self.grid.error is not None:
            return np.full(n, -math.inf), np.full(n, _NAN), np.ones(n, dtype=bool)
        p, g, lb = self._candidates(poses[:, 0], poses[:, 1], chunk, best)
        if len(p):
            feet = shapely.polygons(np.stack([vx, vy], axis=-1))
            # The candidate nearest by its lower bound first: its exact distance prunes the rest.
            order = np.lexsort((lb, p))
            p, g, lb = p[order], g[order], lb[order]
            lead = np.ones(len(p), dtype=bool)
            lead[1:] = p[1:] != p[:-1]
            for stage in (lead, ~lead):
                keep = stage & ~(lb > np.maximum(best[p], 0.0))  # a NaN is kept: fails closed
                pk, gk = p[keep], g[keep]
                if not len(pk):
                    continue
                raw = shapely.distance(feet[pk], self.cores[gk])
                value = raw - self.offsets[gk]
                value = np.where(np.isnan(value), -np.inf, value)
                # A distance of 0 does not tell touching from entering: does the footprint,
                # shrunk by the slack, still meet the obstacle's core?
                touch = np.flatnonzero(~(raw > 0.0) & ~(value < -SLACK))
                if len(touch):
                    shrunk = shapely.buffer(feet[pk[touch]], -SLACK)
                    inside = shapely.intersects(shrunk, self.cores[gk[touch]])
                    hit[pk[touch[inside]]] = True
                sel = np.lexsort((value, pk))
                pk, gk, value = pk[sel], gk[sel], value[sel]
                first = np.ones(len(pk), dtype=bool)
                first[1:] = pk[1:] != pk[:-1]
                pk, gk, value = pk[first], gk[first], value[first]
                lower = ~(value >= best[pk])
                best[pk[lower]] = value[lower]
                code[pk[lower]] = gk[lower]
        if chunk is not None:
            cap = self.chunk_cap[chunk]
            capped = cap < best
            best[capped] = cap[capped]
            code[capped] = _CAP
        bad = np.isnan(best) | broken
        best[bad] = -math.inf
        code[bad] = _NAN
        hit |= ~(best >= -SLACK)
        return best, code, hit

    def _candidates(
        self, px: np.ndarray, py: np.ndarray, chunk: np.ndarray | None, best: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(pose, obstacle, lower bound) for every obstacle that may be nearer than ``best``."""
        r = self.reach
        ps, gs, lbs = [], [], []

        def take(rows: np.ndarray, ids: np.ndarray, lb: np.ndarray) -> None:
            # Kept up to 0 at least, so that every obstacle the footprint may enter is tested.
            keep = ~(lb > np.maximum(best[rows], 0.0)[:, None])  # a NaN is kept: fails closed
            i, j = np.nonzero(keep)
            ps.append(rows[i])
            gs.append(ids[j])
            lbs.append(lb[i, j])

        n = len(px)
        if self.n_seg:
            a = self.seg
            step = max(1, _BLOCK // self.n_seg)
            ids = np.arange(self.n_seg)
            for lo in range(0, n, step):
                rows = np.arange(lo, min(n, lo + step))
                d = _point_segment(
                    px[rows, None], py[rows, None], a[None, :, 0], a[None, :, 1], a[None, :, 2], a[None, :, 3]
                )
                take(rows, ids, d - self.offsets[None, : self.n_seg] - r)
        if self.n_poly:
            step = max(1, _BLOCK // self.n_poly)
            ids = self.n_seg + np.arange(self.n_poly)
            for lo in range(0, n, step):
                rows = np.arange(lo, min(n, lo + step))
                d = shapely.distance(shapely.points(px[rows], py[rows])[:, None], self.polys[None, :])
                take(rows, ids, d - r)
        if chunk is not None and self.rects is not None:
            order = np.argsort(chunk, kind="stable")
            chunks, starts = np.unique(chunk[order], return_index=True)
            stops = np.append(starts[1:], len(order))
            base = self.n_seg + self.n_poly
            for ch, i0, i1 in zip(chunks, starts, stops, strict=True):
                lo, hi = int(self.chunk_lo[ch]), int(self.chunk_hi[ch])
                if hi == lo:
                    continue
                rows = order[i0:i1]
                sub = _Rects(*(arr[lo:hi] for arr in self.rects))
                take(rows, base + np.arange(lo, hi), _point_rects(px[rows], py[rows], sub) - r)
        if not ps:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0)
        return np.concatenate(ps), np.concatenate(gs), np.concatenate(lbs)

    def label(self, code: int, pose: np.ndarray) -> str:
        """What a code names; a grid rectangle names the cell of it nearest the footprint there."""
        if code < 0:
            if code >= -4:
                return _SIDES[-1 - code]
            if code == _CAP:
                return "the occupancy grid (no occupied cell nearer: a lower bound, search capped)"
            if self.grid is not None and self.grid.error is not None:
                return f"the occupancy grid ({self.grid.error}, counted as a collision)"
            return "an obstacle (distance not computable: overflow or NaN, counted as a collision)"
        if code < self.n_seg:
            return f"wall {int(self.seg_wall[code])}"
        if code < self.n_seg + self.n_poly:
            return f"polygon {code - self.n_seg}"
        assert self.rects is not None and self.grid is not None
        k = code - self.n_seg - self.n_poly
        foot = shapely.Polygon(_place(self.verts, pose))
        qx, qy = shapely.get_coordinates(shapely.shortest_line(foot, self.cores[code]))[-1]
        ix, iy = self.grid._cell_of(float(qx), float(qy), self.rects, k)
        return f"occupied cell ({ix}, {iy})"


def _place(verts: np.ndarray, pose: np.ndarray) -> np.ndarray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.column_stack(
        [pose[0] + c * verts[:, 0] - s * verts[:, 1], pose[1] + s * verts[:, 0] + c * verts[:, 1]]
    )


def _point_rects(px: np.ndarray, py: np.ndarray, rects: _Rects) -> np.ndarray:
    """Distance from each point (N,) to each closed rectangle, shape (N, K)."""
    dx = np.maximum(np.maximum(rects.x0[None, :] - px[:, None], px[:, None] - rects.x1[None, :]), 0.0)
    dy = np.maximum(np.maximum(rects.y0[None, :] - py[:, None], py[:, None] - rects.y1[None, :]), 0.0)
    return np.hypot(dx, dy)


# --- the sweep ------------------------------------------------------------------------------


class _Records:
    """Per motion: the least clearance found (and where), the worst colliding pose, and why a
    motion is not certified."""

    def __init__(self, m: int) -> None:
        self.least = np.full(m, math.inf)
        self.least_pose = np.zeros((m, 3))
        self.least_code = np.full(m, -1)
        self.hit = np.full(m, math.inf)
        self.hit_pose = np.zeros((m, 3))
        self.hit_code = np.full(m, -1)
        self.collided = np.zeros(m, dtype=bool)
        self.failing = np.zeros(m, dtype=np.int64)  # intervals left failing when halving stopped
        self.reason = [""] * m

    def update(
        self, motion: np.ndarray, d: np.ndarray, code: np.ndarray, hit: np.ndarray, poses: np.ndarray
    ) -> None:
        for mask, value, where, what in (
            (np.ones(len(d), dtype=bool), self.least, self.least_pose, self.least_code),
            (hit, self.hit, self.hit_pose, self.hit_code),
        ):
            idx = np.flatnonzero(mask)
            if not len(idx):
                continue
            order = idx[np.lexsort((d[idx], motion[idx]))]
            first = np.ones(len(order), dtype=bool)
            first[1:] = motion[order[1:]] != motion[order[:-1]]
            j = order[first]
            m = motion[j]
            lower = d[j] < value[m]
            value[m[lower]] = d[j[lower]]
            where[m[lower]] = poses[j[lower]]
            what[m[lower]] = code[j[lower]]
        self.collided[motion[hit]] = True


def _sweep(
    rows: np.ndarray, owner: np.ndarray, m: int, scene: _Scene, budget: list[int]
) -> tuple[_Records, np.ndarray]:
    """Certify the pieces ``rows`` (P, 7) of ``m`` motions (``owner``: each piece's motion);
    ``budget[0]``, the poses the halving may still add over the path, is spent."""
    rec = _Records(m)
    lengths = _lengths(rows, scene.reach)
    total = np.bincount(owner, weights=lengths, minlength=m)
    computable = np.isfinite(total)
    h = np.maximum(_STEP, np.where(computable, total, 0.0) / _MAX_INITIAL)
    n = np.where(computable[owner], np.ceil(lengths / h[owner] - 1e-9), 1.0)
    n = np.maximum(n, 1.0).astype(np.int64)
    # The first subdivision: n + 1 poses per piece, n intervals.
    piece = np.repeat(np.arange(len(rows)), n + 1)
    local = np.arange(len(piece)) - np.repeat(np.cumsum(n + 1) - (n + 1), n + 1)
    u = local / n[piece]
    poses = _poses_at(rows[piece], u)
    chunk = None
    if scene.grid is not None:
        # Runs of _CHUNK_INTERVALS intervals of a piece share a window of cells; a pose joins
        # the run of the interval that starts there (the piece's last, the last run).
        block = np.minimum(local, n[piece] - 1) // _CHUNK_INTERVALS
        new = np.ones(len(piece), dtype=bool)
        new[1:] = (piece[1:] != piece[:-1]) | (block[1:] != block[:-1])
        key = np.cumsum(new) - 1
        starts = np.flatnonzero(new)
        stops = np.append(starts[1:], len(piece))
        pts = []
        for a, b in zip(starts.tolist(), stops.tolist(), strict=True):
            if b < len(piece) and piece[b] == piece[a]:
                b += 1  # the run's last interval ends at the next run's first pose
            pts.append(poses[a:b, :2])
        # Every reference point of a run's motion is within half an interval's L of its poses.
        grow = lengths[piece[starts]] / n[piece[starts]]
        boxes = np.array([[p[:, 0].min(), p[:, 0].max(), p[:, 1].min(), p[:, 1].max()] for p in pts])
        boxes += np.column_stack([-grow, grow, -grow, grow])
        chunk = scene.add_chunks(boxes, pts, grow)[key]
    d, code, hit = scene.measure(poses, chunk)
    rec.update(owner[piece], d, code, hit, poses)
    # Intervals: consecutive poses of a piece.
    inner = local < n[piece]
    ia = np.flatnonzero(inner)
    ipiece, ua, ub, da, db = piece[ia], u[ia], u[ia + 1], d[ia], d[ia + 1]
    ichunk = None if chunk is None else chunk[ia]
    used = np.zeros(m, dtype=np.int64)
    for depth in range(_MAX_DEPTH + 1):
        mo = owner[ipiece]
        span = (ub - ua) * lengths[ipiece]
        fail = ~(da + db >= span - _PASS_SLACK) & ~rec.collided[mo] & computable[mo]
        if not fail.any():
            break
        ipiece, ua, ub, da, db, mo = ipiece[fail], ua[fail], ub[fail], da[fail], db[fail], mo[fail]
        ichunk = None if ichunk is None else ichunk[fail]
        counts = np.bincount(mo, minlength=m)
        spent = counts.sum() > budget[0]
        over = (counts > 0) & ((used + counts > _MAX_EXTRA) | (depth == _MAX_DEPTH) | spent)
        if over.any():
            for k in np.flatnonzero(over):
                rec.failing[k] = counts[k]
                if depth == _MAX_DEPTH:
                    rec.reason[k] = f"after {depth} halvings"
                elif spent:
                    rec.reason[k] = f"once the path's budget of {_MAX_EXTRA_PATH} poses added was spent"
                else:
                    rec.reason[k] = f"with {used[k]} poses added (the motion's budget)"
            go = ~over[mo]
            ipiece, ua, ub, da, db, mo = ipiece[go], ua[go], ub[go], da[go], db[go], mo[go]
            ichunk = None if ichunk is None else ichunk[go]
            if not len(mo):
                break
        used += np.bincount(mo, minlength=m)
        budget[0] -= len(mo)
        mid = 0.5 * (ua + ub)
        mid_poses = _poses_at(rows[ipiece], mid)
        dm, cm, hm = scene.measure(mid_poses, ichunk)
        rec.update(mo, dm, cm, hm, mid_poses)
        ipiece = np.concatenate([ipiece, ipiece])
        ua, ub = np.concatenate([ua, mid]), np.concatenate([mid, ub])
        da, db = np.concatenate([da, dm]), np.concatenate([dm, db])
        ichunk = None if ichunk is None else np.concatenate([ichunk, ichunk])
    return rec, computable


def _footprint_problems(
    tracks: Sequence[tuple[str, np.ndarray, _Prim | None]],
    world: World,
    verts: np.ndarray,
    problems: list[str],
) -> float:
    """Append a problem for each motion the footprint ``verts`` cannot be certified clear
    along; return the least clearance found (``inf`` for no motion).

    ``tracks`` are ``(label, start pose, primitive)``; a primitive ``None`` stays at the pose.
    """
    if not tracks:
        return math.inf
    scene = _Scene(world, verts)
    least = math.inf
    budget = [_MAX_EXTRA_PATH]
    pieces = [_pieces(node, prim) for _, node, prim in tracks]
    lo = 0
    while lo < len(tracks):
        # A batch of motions whose first subdivisions hold about _BATCH_POSES poses.
        hi, poses = lo, 0
        while hi < len(tracks) and (hi == lo or poses < _BATCH_POSES):
            rows = pieces[hi]
            with np.errstate(over="ignore", invalid="ignore"):
                est = float(np.sum(_lengths(rows, scene.reach))) / _STEP
            poses += len(rows) + int(min(est, _MAX_INITIAL)) if math.isfinite(est) else len(rows)
            hi += 1
        batch = pieces[lo:hi]
        rows = np.vstack(batch)
        owner = np.repeat(np.arange(hi - lo), [len(b) for b in batch])
        # Overflows (a hostile 1e308) make a motion not computable, or NaN poses: collisions.
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            rec, computable = _sweep(rows, owner, hi - lo, scene, budget)
        for j in range(hi - lo):
            label = tracks[lo + j][0]
            if not computable[j]:
                problems.append(
                    f"{label}: footprint motion not computable (overflow or NaN), counted as a collision"
                )
                least = -math.inf
                continue
            least = min(least, float(rec.least[j]))
            if rec.collided[j]:
                pose = rec.hit_pose[j]
                what = scene.label(int(rec.hit_code[j]), pose)
                d = float(rec.hit[j])
                how = " (it enters it)" if d >= -SLACK else ""
                problems.append(
                    f"{label}: the footprint collides with {what} at pose {_fmt(_wrapped(pose))}: "
                    f"clearance {d:.6g}{how}"
                )
            elif rec.failing[j]:
                pose = rec.least_pose[j]
                what = scene.label(int(rec.least_code[j]), pose)
                problems.append(
                    f"{label}: footprint clearance not certified: {rec.failing[j]} intervals of the "
                    f"motion still fail d(a) + d(b) >= ds + R |dtheta| {rec.reason[j]} (least clearance "
                    f"found {float(rec.least[j]):.6g}, to {what} at pose {_fmt(_wrapped(pose))}); "
                    "counted as a collision"
                )
        lo = hi
    return least


def _wrapped(pose: np.ndarray) -> np.ndarray:
    return np.array([pose[0], pose[1], float(_wrap(pose[2]))])
