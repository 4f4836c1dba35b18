"""Certified clearance of motions: the world's obstacles, as shapely geometries and edge arrays.

Walls, polygons and bounds are measured here; an occupancy grid, too large to turn into
geometries, is searched around each motion by :mod:`mprrt.validate.occupancy`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import shapely

from .geometry import _arc_extent, _arc_segment
from .motions import _Motion
from .occupancy import _Grid
from .report import SLACK

if TYPE_CHECKING:
    from ..world import World

_CHUNK = 200_000  # largest arcs x edges block evaluated at once


def _closed(value: float, label: str) -> tuple[float, str]:
    """A clearance that is not a number (an overflow) is a collision, ``-inf``, and says so."""
    if math.isnan(value):
        return -math.inf, f"{label} (distance not computable: overflow or NaN, counted as a collision)"
    return float(value), label


class _Obstacles:
    """A world's walls, polygons and bounds, in the two forms the clearance needs, and its
    occupancy grid (``world.grid``, read through its cells, resolution and origin only)."""

    def __init__(self, world: World) -> None:
        self.bounds = [float(v) for v in np.asarray(world.bounds, dtype=np.float64).reshape(4)]
        # Read as the other fields are, by name: a world-like object without a grid has none.
        grid = getattr(world, "grid", None)
        self.grid = None if grid is None else _Grid(grid)
        geoms, offsets, labels, edges, owners = [], [], [], [], []
        self.polygon_ids: list[int] = []
        for i, wall in enumerate(world.walls):
            pts = np.asarray(wall.points, dtype=np.float64).reshape(-1, 2)
            if np.all(pts == pts[0]):
                geoms.append(shapely.Point(pts[0]))
            else:
                geoms.append(shapely.LineString(pts))
            offsets.append(float(wall.half_width))
            labels.append(f"wall {i}")
            edges.append(np.hstack([pts[:-1], pts[1:]]))
            owners.append(len(geoms) - 1)
        for j, poly in enumerate(world.polygons):
            pts = np.asarray(poly, dtype=np.float64).reshape(-1, 2)
            self.polygon_ids.append(len(geoms))
            geoms.append(shapely.Polygon(pts))
            offsets.append(0.0)
            labels.append(f"polygon {j}")
            edges.append(np.hstack([pts, np.roll(pts, -1, axis=0)]))
            owners.append(len(geoms) - 1)
        self.geoms = np.array(geoms, dtype=object)
        shapely.prepare(self.geoms)
        self.offsets = np.array(offsets, dtype=np.float64)
        self.labels = labels
        self.edges = np.vstack(edges) if edges else np.zeros((0, 4))
        counts = [len(e) for e in edges]
        self.edge_starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64) if edges else None

    def _bounds_term(self, xmin: float, xmax: float, ymin: float, ymax: float) -> tuple[float, str]:
        b = self.bounds
        terms = [
            _closed(xmin - b[0], "the bounds (x min)"),
            _closed(b[1] - xmax, "the bounds (x max)"),
            _closed(ymin - b[2], "the bounds (y min)"),
            _closed(b[3] - ymax, "the bounds (y max)"),
        ]
        return min(terms, key=lambda t: t[0])

    def clearance(self, motions: Sequence[_Motion]) -> list[tuple[float, str]]:
        """Certified clearance of each motion and the name of what is nearest.

        Fails closed: a distance that is NaN or infinite (an overflow) is ``-inf``, a collision,
        and its label says so.
        """
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            return self._clearance(motions)

    def _clearance(self, motions: Sequence[_Motion]) -> list[tuple[float, str]]:
        out: list[tuple[float, str]] = []
        n_obs = len(self.geoms)
        lines = [(m, ln) for m, mo in enumerate(motions) for ln in mo.lines]
        arcs = [(m, a) for m, mo in enumerate(motions) for a in mo.arcs]
        line_d = np.zeros((len(lines), n_obs))
        arc_d = np.zeros((len(arcs), n_obs))
        if n_obs and lines:
            pieces = np.array(
                [shapely.Point(ln[0]) if np.all(ln == ln[0]) else shapely.LineString(ln) for _, ln in lines],
                dtype=object,
            )
            line_d = shapely.distance(pieces[:, None], self.geoms[None, :]) - self.offsets[None, :]
        if n_obs and arcs:
            arr = np.array([a for _, a in arcs])
            step = max(1, _CHUNK // max(1, len(self.edges)))
            rows = []
            for lo in range(0, len(arr), step):
                d = _arc_segment(arr[lo : lo + step], self.edges)
                rows.append(np.minimum.reduceat(d, self.edge_starts, axis=1))
            arc_d = np.vstack(rows) - self.offsets[None, :]
            # An arc that does not meet a polygon's boundary is wholly inside or outside it.
            for j in self.polygon_ids:
                inside = shapely.intersects_xy(
                    self.geoms[j],
                    arr[:, 0] + arr[:, 2] * np.cos(arr[:, 3]),
                    arr[:, 1] + arr[:, 2] * np.sin(arr[:, 3]),
                )
                arc_d[inside, j] = 0.0
        # No true distance is infinite: make overflows NaN, which argmin below picks first.
        line_d = np.where(np.isfinite(line_d), line_d, np.nan)
        arc_d = np.where(np.isfinite(arc_d), arc_d, np.nan)
        best: list[tuple[float, str]] = [(math.inf, "nothing")] * len(motions)

        def consider(m: int, value: float, label: str) -> None:
            value, label = _closed(value, label)
            if value < best[m][0]:
                best[m] = (value, label)

        for row, (m, ln) in enumerate(lines):
            consider(m, *self._bounds_term(ln[:, 0].min(), ln[:, 0].max(), ln[:, 1].min(), ln[:, 1].max()))
            if n_obs:
                j = int(np.argmin(line_d[row]))
                consider(m, float(line_d[row, j]), self.labels[j])
        for row, (m, a) in enumerate(arcs):
            consider(m, *self._bounds_term(*_arc_extent(a)))
            if n_obs:
                j = int(np.argmin(arc_d[row]))
                consider(m, float(arc_d[row, j]), self.labels[j])
        if self.grid is not None:
            # Searched last, and no farther than what the rest already gives: a cell farther
            # away cannot change a motion's clearance.
            for m, found in enumerate(self.grid.clearances(motions, [v for v, _ in best])):
                if found is not None:
                    consider(m, *found)
        for m, mo in enumerate(motions):
            value, label = best[m]
            if not math.isfinite(value) and not mo.lines and not mo.arcs:
                value = -math.inf
            out.append((value - mo.slack, label))
        return out


def _clearance_problems(
    motions: Sequence[_Motion], world: World, radius: float, problems: list[str]
) -> float:
    """Append a problem for each motion closer than ``radius``; return the least clearance."""
    if not motions:
        return math.inf
    results = _Obstacles(world).clearance(motions)
    for motion, (value, label) in zip(motions, results, strict=True):
        if not value >= radius - SLACK:  # a NaN fails too
            problems.append(
                f"{motion.label}: clearance {value:.6g} to {label} is less than the robot radius {radius:g}"
            )
    return float(min(-math.inf if math.isnan(v) else v for v, _ in results))
