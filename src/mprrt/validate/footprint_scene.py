"""A world's obstacles and a polygon footprint, as the footprint check measures them: the exact
clearance of the placed footprint at poses, what is nearest, and the occupied grid cells that can
be nearest along a stretch of motion."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import shapely

from .footprint_shape import _reach
from .geometry import _point_segment
from .occupancy import _FIRST_REACH, _MAX_WINDOW_CELLS, _Grid, _Rects
from .report import SLACK

if TYPE_CHECKING:
    from ..world import World

#: Most (pose, obstacle) bounds computed in one numpy block, and most poses measured at once.
_BLOCK = 1 << 20
_MEASURE_BLOCK = 1 << 15
# Codes of what is nearest at a pose, besides obstacle indexes (>= 0).
_SIDES = ("the bounds (x min)", "the bounds (x max)", "the bounds (y min)", "the bounds (y max)")
_CAP, _NAN = -5, -6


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
