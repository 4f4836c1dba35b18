"""Independent feasibility check of a planned path or a path file.

Why independent
---------------
The planner certifies a path by testing the clearance at its *samples* against an inflated
margin, with its own vectorised point-to-segment distances (:mod:`mprrt.world.geometry`,
:meth:`mprrt.world.World.clearance`). A bug there would let the planner approve its own
mistakes, so this module shares none of that code: it rebuilds every segment's motion from the
primitive's *analytic description* (arc formula, turn-then-straight, or the polyline through the
samples of a sampled primitive), composes poses with its own SE(2) arithmetic, and measures
distances with shapely (GEOS) for straight pieces and with closed-form arc geometry for arcs.
Nothing is read from the planner's samples except where the samples *are* the description
(``"sampled"`` primitives), and :func:`validate_document` uses nothing of mprrt but the world.

What is certified
-----------------
For every segment, the distance from the robot centre's **continuous** motion to

* every wall: distance to the wall's centre polyline minus its half-width (exact round caps
  and joints, no buffered polygon),
* every polygon: 0 if the motion touches or enters it,
* the bounds: ``x - xmin``, ``xmax - x``, ``y - ymin``, ``ymax - y`` along the motion,

is computed exactly (up to floating-point rounding, about 1e-12 for map-sized coordinates):
straight pieces and polylines by GEOS distances, arcs by enumerating every candidate for the
closest pair (arc endpoints, edge endpoints, the arc points whose radius is normal to the edge,
and arc-edge intersections), which contains the true minimum. Arcs turning by less than
``1e-7`` rad are checked as their chord with the sagitta (at most ``length * angle / 8``)
subtracted, which is again a lower bound. The reported ``min_clearance`` is the least of these
over the whole path; the path is feasible when it is at least ``robot_radius - 1e-9``.
An in-place turn does not move the centre, so it is checked as a point.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely

from .errors import InvalidInputError

if TYPE_CHECKING:
    from .planning import Goal, Path
    from .world import World

__all__ = ["FORMAT", "ValidationReport", "validate", "validate_document"]

#: The path-file format tag :func:`validate_document` accepts.
FORMAT = "mprrt-path/1"
#: Largest allowed gap between consecutive positions of samples and poses in a path file that
#: does not give its own ``primitive_set.spacing``.
SPACING = 0.05
#: Allowed values of a path file's ``termination``: why the planning run ended.
TERMINATIONS = ("goal", "time", "iterations", "exhausted", "converged")
#: Tolerance of the path-file consistency checks (poses, samples, ends), map units and radians.
DOC_TOL = 1e-6
#: Slack on the clearance, goal and spacing comparisons, for rounding.
SLACK = 1e-9
#: Arcs turning by less than this (radians) are checked as their chord minus the sagitta.
NEAR_STRAIGHT = 1e-7
#: Heading tolerance assumed for a goal heading given without one (as :class:`mprrt.Goal`).
DEFAULT_HEADING_TOLERANCE = math.radians(15.0)

_KINDS = ("arc", "turn_then_straight", "sampled")
_TWO_PI = 2.0 * math.pi
_CHUNK = 200_000  # largest arcs x edges block evaluated at once


# --------------------------------------------------------------------------------------------
# Report


@dataclass(frozen=True)
class ValidationReport:
    """The outcome of :func:`validate` or :func:`validate_document`.

    Attributes
    ----------
    ok : bool
        True when no problem was found.
    problems : tuple of str
        Human-readable findings; each names the segment (or field) and what failed.
    min_clearance : float
        Certified lower bound of the distance from the robot centre's continuous motion to the
        nearest obstacle or bound, over the whole path (negative outside the bounds or inside a
        wall; ``-inf`` when some segment's motion could not be built).
    reached_goal : bool or None
        Whether the final pose lies in the goal region; ``None`` when no goal was checked.
    """

    ok: bool
    problems: tuple[str, ...]
    min_clearance: float
    reached_goal: bool | None

    def raise_if_invalid(self) -> None:
        """Raise if the report holds any problem.

        Raises
        ------
        mprrt.errors.InvalidInputError
            With every problem in the message, separated by ``"; "``.
        """
        if not self.ok:
            raise InvalidInputError("invalid path: " + "; ".join(self.problems))

    def summary(self, limit: int = 5) -> str:
        """The first few problems on one line, and how many more there are.

        A path that misses everywhere can hold a problem per sample (100,000 and more), too many
        to print; the first ones name where it goes wrong, the count says how badly.

        Parameters
        ----------
        limit : int, default 5
            How many problems to spell out, at least 0.

        Returns
        -------
        str
            The first ``limit`` problems joined by ``"; "``, then ``"... and N more problems"``
            if there are more; ``"no problems"`` for a valid path.

        Raises
        ------
        mprrt.errors.InvalidInputError
            If ``limit`` is not an integer >= 0.

        Examples
        --------
        >>> report = ValidationReport(False, ("a", "b", "c"), 0.0, None)
        >>> report.summary(limit=2)
        'a; b; ... and 1 more problem'
        """
        if isinstance(limit, bool) or not isinstance(limit, int) or limit < 0:
            raise InvalidInputError(f"summary limit must be an integer >= 0, got {limit!r}")
        if not self.problems:
            return "no problems"
        shown = list(self.problems[:limit])
        rest = len(self.problems) - len(shown)
        if rest:
            shown.append(f"... and {rest} more problem{'s' if rest > 1 else ''}")
        return "; ".join(shown)


# --------------------------------------------------------------------------------------------
# SE(2) arithmetic, written here on purpose (see the module docstring)


def _wrap(angle: Any) -> np.ndarray:
    """Wrap angles to ``[-pi, pi)``."""
    a = np.mod(np.asarray(angle, dtype=np.float64) + math.pi, _TWO_PI) - math.pi
    return np.where(a >= math.pi, a - _TWO_PI, a)


def _compose(pose: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Map local poses ``(..., 3)`` from the frame of ``pose`` ``(3,)`` to the world frame."""
    local = np.asarray(local, dtype=np.float64)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    x = pose[0] + c * local[..., 0] - s * local[..., 1]
    y = pose[1] + s * local[..., 0] + c * local[..., 1]
    return np.stack([x, y, _wrap(pose[2] + local[..., 2])], axis=-1)


def _pose_error(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Position distance and absolute wrapped heading difference between two poses."""
    return float(math.hypot(a[0] - b[0], a[1] - b[1])), float(abs(_wrap(a[2] - b[2])))


def _fmt(pose: np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in pose) + "]"


# --------------------------------------------------------------------------------------------
# Primitive descriptions and their motions


@dataclass(frozen=True)
class _Prim:
    """What the validator knows of a primitive: its analytic description.

    ``samples`` is only the description for ``kind == "sampled"``; ``cost`` may be unknown.
    """

    name: str
    kind: str
    length: float
    direction: int = 1
    curvature: float = 0.0
    turn: float = 0.0
    samples: np.ndarray | None = None
    cost: float | None = None

    def local_end(self) -> np.ndarray:
        """End pose in the primitive's frame, from the description alone."""
        d = self.direction * self.length
        if self.kind == "arc":
            k = self.curvature
            if k == 0.0:
                return np.array([d, 0.0, 0.0])
            phi = k * d
            # 1 - cos(phi) = 2 sin^2(phi / 2), without cancellation for small phi.
            return np.array([math.sin(phi) / k, 2.0 * math.sin(0.5 * phi) ** 2 / k, float(_wrap(phi))])
        if self.kind == "turn_then_straight":
            t = self.turn
            return np.array([d * math.cos(t), d * math.sin(t), float(_wrap(t))])
        assert self.samples is not None
        return self.samples[-1].copy()


@dataclass
class _Motion:
    """The robot centre's world-frame motion over one segment.

    ``lines`` are polylines (one row is a stationary point), ``arcs`` rows
    ``[cx, cy, r, a0, da]`` (centre, radius, start polar angle, signed swept angle), and
    ``slack`` a distance to subtract for pieces checked by an approximation.
    """

    label: str
    lines: list[np.ndarray] = field(default_factory=list)
    arcs: list[np.ndarray] = field(default_factory=list)
    slack: float = 0.0


def _motion(label: str, node: np.ndarray, prim: _Prim) -> _Motion:
    """Build the continuous motion of ``prim`` applied at ``node``."""
    x0, y0, th0 = (float(v) for v in node)
    here = np.array([[x0, y0]])
    d = prim.direction * prim.length
    if prim.kind == "arc":
        k = prim.curvature
        phi = k * d
        if abs(phi) < NEAR_STRAIGHT:
            end = _compose(node, prim.local_end())[:2]
            # Every point of an arc lies within its sagitta R (1 - cos(phi/2)) <= |d| |phi| / 8
            # of its chord.
            return _Motion(label, lines=[np.vstack([here, end[None, :]])], slack=abs(d) * abs(phi) / 8.0)
        cx, cy = x0 - math.sin(th0) / k, y0 + math.cos(th0) / k
        a0 = th0 - math.copysign(0.5 * math.pi, k)
        return _Motion(label, arcs=[np.array([cx, cy, 1.0 / abs(k), a0, phi])])
    if prim.kind == "turn_then_straight":
        if prim.length == 0.0:
            return _Motion(label, lines=[here])  # the in-place turn does not move the centre
        h = th0 + prim.turn
        end = np.array([[x0 + d * math.cos(h), y0 + d * math.sin(h)]])
        return _Motion(label, lines=[np.vstack([here, end])])
    assert prim.samples is not None
    world = _compose(node, prim.samples)[:, :2]
    return _Motion(label, lines=[np.vstack([here, world])])


def _prim_from_object(p: Any, i: int) -> tuple[_Prim | None, str | None]:
    """Read a :class:`mprrt.MotionPrimitive`'s description (attribute access only)."""
    name = str(getattr(p, "name", f"#{i}"))
    where = f"primitive {i} {name!r}"
    kind = getattr(p, "kind", None)
    if kind not in _KINDS:
        return None, f"{where}: unknown kind {kind!r}"
    try:
        direction = int(getattr(p, "direction", 1))
        length = float(getattr(p, "length", 0.0))
        curvature = getattr(p, "curvature", None)
        turn = getattr(p, "turn", None)
        curvature = 0.0 if curvature is None and kind != "arc" else curvature
        turn = 0.0 if turn is None and kind != "turn_then_straight" else turn
        if curvature is None or turn is None:
            return (
                None,
                f"{where}: {kind} primitive without its {'curvature' if curvature is None else 'turn'}",
            )
        samples = np.array(getattr(p, "samples", np.zeros((0, 3))), dtype=np.float64)
        cost = float(getattr(p, "cost", math.nan))
        prim = _Prim(name, kind, length, direction, float(curvature), float(turn), samples, cost)
    except (TypeError, ValueError) as exc:
        return None, f"{where}: malformed description ({exc})"
    return _check_prim(prim, where)


def _check_prim(prim: _Prim, where: str) -> tuple[_Prim | None, str | None]:
    """Reject descriptions that are not finite or not a valid motion."""
    if prim.direction not in (1, -1):
        return None, f"{where}: direction must be 1 or -1, got {prim.direction}"
    values = (prim.length, prim.curvature, prim.turn)
    if not all(math.isfinite(v) for v in values):
        return None, f"{where}: non-finite description (length, curvature, turn) = {values}"
    if prim.length < 0 or (prim.kind == "arc" and prim.length == 0):
        return None, f"{where}: bad length {prim.length}"
    if prim.kind == "sampled":
        s = prim.samples
        if s is None or s.ndim != 2 or s.shape[1] != 3 or len(s) == 0:
            return None, f"{where}: sampled primitive needs samples of shape (S, 3)"
        if not np.all(np.isfinite(s)):
            return None, f"{where}: non-finite samples"
    return prim, None


# --------------------------------------------------------------------------------------------
# Exact geometry of arcs (vectorised over broadcast arrays)


def _in_span(beta: np.ndarray, a0: np.ndarray, da: np.ndarray) -> np.ndarray:
    """True where the polar angle ``beta`` lies on the arc swept from ``a0`` by ``da``.

    Also True where that cannot be told (a NaN): every caller then considers one more
    candidate for the closest point, which can only lower the clearance (fails closed).
    """
    sign = np.where(da < 0.0, -1.0, 1.0)
    t = np.mod((beta - a0) * sign, _TWO_PI)
    return ~(t > np.abs(da)) | (np.abs(da) >= _TWO_PI)


def _point_segment(px, py, ax, ay, bx, by) -> np.ndarray:
    """Distance from points to segments (zero-length segments are points).

    NaN where it overflows: an infinite squared length would make ``t`` 0 (the distance to one
    end, too large) or NaN, and the caller counts a NaN as a collision.
    """
    dx, dy = bx - ax, by - ay
    ll = dx * dx + dy * dy
    t = np.clip(((px - ax) * dx + (py - ay) * dy) / np.where(ll > 0.0, ll, 1.0), 0.0, 1.0)
    d = np.hypot(px - (ax + t * dx), py - (ay + t * dy))
    return np.where(np.isfinite(ll) & np.isfinite(d), d, np.nan)


def _arc_ends(cx, cy, r, a0, da) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    a1 = a0 + da
    return cx + r * np.cos(a0), cy + r * np.sin(a0), cx + r * np.cos(a1), cy + r * np.sin(a1)


def _point_arc(px, py, cx, cy, r, a0, da) -> np.ndarray:
    """Exact distance from points to arcs: an endpoint, or the radial projection if on the arc."""
    e0x, e0y, e1x, e1y = _arc_ends(cx, cy, r, a0, da)
    best = np.minimum(np.hypot(px - e0x, py - e0y), np.hypot(px - e1x, py - e1y))
    radial = np.abs(np.hypot(px - cx, py - cy) - r)
    on_arc = _in_span(np.arctan2(py - cy, px - cx), a0, da)
    return np.where(on_arc, np.minimum(best, radial), best)


def _arc_segment(arcs: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Exact distance from every arc ``[cx, cy, r, a0, da]`` to every segment ``[ax, ay, bx, by]``.

    The closest pair has an arc endpoint, or a segment endpoint, or is an interior pair: either
    a crossing (distance 0) or a pair joined along the segment's normal, which is then radial
    for the arc, so the arc point is ``c +- r n``. Every candidate is a true distance between a
    point of the arc and a point of the segment, and the minimum is among them.

    Returns
    -------
    numpy.ndarray, shape (len(arcs), len(edges))
    """
    cx, cy, r, a0, da = (arcs[:, j : j + 1] for j in range(5))
    ax, ay, bx, by = (edges[None, :, j] for j in range(4))
    e0x, e0y, e1x, e1y = _arc_ends(cx, cy, r, a0, da)
    best = np.minimum(_point_segment(e0x, e0y, ax, ay, bx, by), _point_segment(e1x, e1y, ax, ay, bx, by))
    best = np.minimum(best, _point_arc(ax, ay, cx, cy, r, a0, da))
    best = np.minimum(best, _point_arc(bx, by, cx, cy, r, a0, da))
    dx, dy = bx - ax, by - ay
    ll = np.hypot(dx, dy)
    proper = ll > 0.0
    safe = np.where(proper, ll, 1.0)
    nx, ny = -dy / safe, dx / safe
    for sign in (1.0, -1.0):
        qx, qy = cx + sign * r * nx, cy + sign * r * ny
        ok = proper & _in_span(np.arctan2(sign * ny, sign * nx), a0, da)
        best = np.where(ok, np.minimum(best, _point_segment(qx, qy, ax, ay, bx, by)), best)
    # Crossings of the segment with the circle, kept when they lie on the arc.
    fx, fy = ax - cx, ay - cy
    qa = np.where(proper, ll * ll, 1.0)
    qb = 2.0 * (fx * dx + fy * dy)
    qc = fx * fx + fy * fy - r * r
    disc = qb * qb - 4.0 * qa * qc
    root = np.sqrt(np.maximum(disc, 0.0))
    for sign in (1.0, -1.0):
        t = (-qb + sign * root) / (2.0 * qa)
        # Written so that a NaN (an overflow) counts as a crossing: fails closed.
        hit = proper & ~(disc < 0.0) & ~(t < 0.0) & ~(t > 1.0)
        hit &= _in_span(np.arctan2(ay + t * dy - cy, ax + t * dx - cx), a0, da)
        best = np.where(hit, 0.0, best)
    # An overflow anywhere above leaves the answer unknown: NaN, which the caller counts as a
    # collision (World's coordinate limits keep every term here below 1e66).
    return np.where(np.isfinite(best) & np.isfinite(qa) & np.isfinite(disc), best, np.nan)


def _arc_extent(arc: np.ndarray) -> tuple[float, float, float, float]:
    """``(xmin, xmax, ymin, ymax)`` of an arc: endpoints or the axis points inside the span."""
    cx, cy, r, a0, da = (float(v) for v in arc)
    e0x, e0y, e1x, e1y = (float(v) for v in _arc_ends(cx, cy, r, a0, da))
    xs, ys = [e0x, e1x], [e0y, e1y]
    for beta, px, py in (
        (0.0, cx + r, cy),
        (0.5 * math.pi, cx, cy + r),
        (math.pi, cx - r, cy),
        (1.5 * math.pi, cx, cy - r),
    ):
        if _in_span(np.float64(beta), np.float64(a0), np.float64(da)):
            xs.append(px)
            ys.append(py)
    return min(xs), max(xs), min(ys), max(ys)


# --------------------------------------------------------------------------------------------
# The obstacles, as shapely geometries and as edge arrays


def _closed(value: float, label: str) -> tuple[float, str]:
    """A clearance that is not a number (an overflow) is a collision, ``-inf``, and says so."""
    if math.isnan(value):
        return -math.inf, f"{label} (distance not computable: overflow or NaN, counted as a collision)"
    return float(value), label


class _Obstacles:
    """A world's walls, polygons and bounds, in the two forms the clearance needs."""

    def __init__(self, world: World) -> None:
        self.bounds = [float(v) for v in np.asarray(world.bounds, dtype=np.float64).reshape(4)]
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


# --------------------------------------------------------------------------------------------
# Goal


def _goal_problems(
    final: np.ndarray,
    position: np.ndarray,
    tolerance: float,
    yaw: float | None,
    yaw_tolerance: float | None,
    problems: list[str],
) -> bool:
    """Append a problem if ``final`` is outside the goal region; return whether it is inside."""
    reached = True
    dist = math.hypot(final[0] - position[0], final[1] - position[1])
    if not dist <= tolerance + SLACK:
        problems.append(
            f"goal not reached: final pose {_fmt(final)} is {dist:.6g} from the goal "
            f"{_fmt(position)} (tolerance {tolerance:g})"
        )
        reached = False
    if yaw is not None:
        tol = DEFAULT_HEADING_TOLERANCE if yaw_tolerance is None else yaw_tolerance
        err = float(abs(_wrap(final[2] - yaw)))
        if not err <= tol + SLACK:
            problems.append(
                f"goal heading not reached: final heading {final[2]:.6g} is {err:.6g} rad from "
                f"{yaw:.6g} (tolerance {tol:.6g})"
            )
            reached = False
    return reached


# --------------------------------------------------------------------------------------------
# validate(): a Path object


def _finite_pose(value: Any) -> np.ndarray | None:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        return None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        return None
    return arr


def validate(
    path: Path,
    world: World,
    robot_radius: float,
    *,
    goal: Goal | None = None,
    start: Sequence[float] | np.ndarray | None = None,
    atol: float = 1e-6,
) -> ValidationReport:
    """Check a path's chain, its continuous clearance and, optionally, its goal.

    Parameters
    ----------
    path : mprrt.planning.Path
        Read through ``start``, ``primitive_set``, ``indices`` and ``nodes`` only.
    world : mprrt.world.World
        Read through ``bounds``, ``walls`` and ``polygons`` only.
    robot_radius : float
        Radius of the robot's disc, >= 0.
    goal : mprrt.planning.Goal, optional
        When given, the final pose must lie in it.
    start : array_like, shape (3,), optional
        When given, the path must start there.
    atol : float
        Tolerance of the pose comparisons, in map units for positions and radians for headings.

    Returns
    -------
    ValidationReport
        Problems name the segment and what failed; malformed input gives problems, not
        exceptions.

    Examples
    --------
    >>> from mprrt.planning import Path
    >>> from mprrt.primitives import car_set
    >>> from mprrt.world import Wall, World
    >>> world = World([0, 10, 0, 10], walls=[Wall([[5, 0], [5, 6]], 0.1)])
    >>> path = Path.from_indices([1.0, 8.0, 0.0], car_set([(45, 1.0)], 1.0), [0, 0, 0])
    >>> report = validate(path, world, 0.5)
    >>> report.ok, round(report.min_clearance, 6)
    (True, 1.0)
    """
    problems: list[str] = []
    try:
        radius = float(robot_radius)
    except (TypeError, ValueError):
        radius = math.nan
    if not (math.isfinite(radius) and radius >= 0.0):
        problems.append(f"robot radius must be a finite number >= 0, got {robot_radius!r}")
        radius = 0.0
    pset = getattr(path, "primitive_set", None)
    try:
        prims_src = list(pset) if pset is not None else []
    except TypeError:
        prims_src = []
    prims: list[_Prim | None] = []
    for i, p in enumerate(prims_src):
        prim, problem = _prim_from_object(p, i)
        prims.append(prim)
        if problem:
            problems.append(problem)
    try:
        indices = np.asarray(getattr(path, "indices", [])).reshape(-1)
        nodes = np.asarray(getattr(path, "nodes", np.zeros((0, 3))), dtype=np.float64)
    except (TypeError, ValueError) as exc:
        problems.append(f"path indices or nodes are malformed ({exc})")
        return ValidationReport(False, tuple(problems), -math.inf, None)
    path_start = _finite_pose(getattr(path, "start", None))
    if path_start is None:
        problems.append("path start must be 3 finite numbers [x, y, yaw]")
    if nodes.ndim != 2 or nodes.shape[1:] != (3,) or len(nodes) != len(indices) + 1:
        problems.append(
            f"path nodes must have shape ({len(indices) + 1}, 3) for {len(indices)} segments, got {nodes.shape}"
        )
        return ValidationReport(False, tuple(problems), -math.inf, None if goal is None else False)
    if not np.all(np.isfinite(nodes)):
        bad = sorted({int(i) for i in np.nonzero(~np.isfinite(nodes))[0]})
        problems.append(f"path nodes {bad} are not finite")
    if path_start is not None and np.all(np.isfinite(nodes[0])):
        dpos, dyaw = _pose_error(nodes[0], path_start)
        if dpos > atol or dyaw > atol:
            problems.append(f"path nodes[0] {_fmt(nodes[0])} differs from path.start {_fmt(path_start)}")
    if start is not None:
        given = _finite_pose(start)
        if given is None:
            problems.append(f"start must be 3 finite numbers [x, y, yaw], got {start!r}")
        elif np.all(np.isfinite(nodes[0])):
            dpos, dyaw = _pose_error(nodes[0], given)
            if dpos > atol or dyaw > atol:
                problems.append(f"path starts at {_fmt(nodes[0])}, not at the given start {_fmt(given)}")

    motions: list[_Motion] = []
    unbuilt = False
    for k, raw in enumerate(indices):
        try:
            i = int(raw)
        except (TypeError, ValueError):
            i = -1
        if not (0 <= i < len(prims)) or raw != i:
            problems.append(f"segment {k}: primitive index {raw!r} is outside 0..{len(prims) - 1}")
            unbuilt = True
            continue
        prim = prims[i]
        label = f"segment {k} (primitive {i} {prim.name if prim else '?'!r})"
        if prim is None or not np.all(np.isfinite(nodes[k : k + 2])):
            unbuilt = True
            continue
        end = _compose(nodes[k], prim.local_end())
        dpos, dyaw = _pose_error(nodes[k + 1], end)
        if dpos > atol or dyaw > atol:
            problems.append(
                f"{label}: chain broken, node {k + 1} is {_fmt(nodes[k + 1])} but the primitive "
                f"applied at node {k} ends at {_fmt(end)} (off by {dpos:.3g} in position, "
                f"{dyaw:.3g} rad in heading)"
            )
        motions.append(_motion(label, nodes[k], prim))
    if not len(indices) and np.all(np.isfinite(nodes[0])):
        motions.append(_Motion("start", lines=[nodes[:1, :2].copy()]))
    min_clear = _clearance_problems(motions, world, radius, problems)
    if unbuilt:
        min_clear = -math.inf
    reached = None
    if goal is not None:
        final = nodes[-1]
        if not np.all(np.isfinite(final)):
            reached = False
        else:
            try:
                position = np.asarray(goal.position, dtype=np.float64).reshape(2)
                tol = float(goal.tolerance)
                yaw = None if goal.yaw is None else float(goal.yaw)
                ytol = None if goal.yaw_tolerance is None else float(goal.yaw_tolerance)
            except (AttributeError, TypeError, ValueError) as exc:
                problems.append(f"goal is malformed ({exc})")
                reached = False
            else:
                reached = _goal_problems(final, position, tol, yaw, ytol, problems)
    return ValidationReport(not problems, tuple(problems), min_clear, reached)


# --------------------------------------------------------------------------------------------
# validate_document(): a path-file dict


class _Fields:
    """Defensive readers for a JSON document; each failure becomes a problem."""

    def __init__(self, problems: list[str]) -> None:
        self.problems = problems

    def number(self, value: Any, what: str) -> float | None:
        if not _is_number(value):
            self.problems.append(f"{what} must be a number, got {value!r}")
            return None
        if not math.isfinite(value):
            self.problems.append(f"{what} must be finite, got {value!r}")
            return None
        return float(value)

    def array(self, value: Any, what: str, width: int) -> np.ndarray | None:
        """One row of ``width`` finite numbers, or a list of such rows."""
        arr = None
        if isinstance(value, (list, tuple)):
            if value and all(isinstance(row, (list, tuple)) for row in value):
                if all(len(row) == width and all(_is_number(v) for v in row) for row in value):
                    arr = np.array(value, dtype=np.float64)
            elif len(value) == width and all(_is_number(v) for v in value):
                arr = np.array(value, dtype=np.float64)
        if arr is None:
            self.problems.append(f"{what} must be {width} numbers per row, got {_short(value)}")
            return None
        if not np.all(np.isfinite(arr)):
            self.problems.append(f"{what} must be finite numbers, got {_short(value)}")
            return None
        return arr

    def pose(self, value: Any, what: str) -> np.ndarray | None:
        arr = self.array(value, what, 3)
        if arr is not None and arr.ndim != 1:
            self.problems.append(f"{what} must be one pose [x, y, yaw]")
            return None
        return arr

    def poses(self, value: Any, what: str) -> np.ndarray | None:
        arr = self.array(value, what, 3)
        if arr is not None and (arr.ndim != 2 or len(arr) == 0):
            self.problems.append(f"{what} must be a non-empty list of poses [x, y, yaw]")
            return None
        return arr


def _is_number(value: Any) -> bool:
    if isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_)):
        return abs(int(value)) < 2**1024  # a larger int has no float: isfinite() would raise
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _prim_from_entry(entry: Any, i: int, fields: _Fields, spacing: float = SPACING) -> _Prim | None:
    """Parse and check one path-file primitive against its own ``end`` and ``samples``."""
    problems = fields.problems
    if not isinstance(entry, Mapping):
        problems.append(f"primitive_set.primitives[{i}] must be a mapping, got {_short(entry)}")
        return None
    name = str(entry.get("name", f"#{i}"))
    where = f"primitive {i} {name!r}"
    before = len(problems)
    kind = entry.get("kind")
    if kind not in _KINDS:
        problems.append(f"{where}: kind must be one of {_KINDS}, got {kind!r}")
        return None
    direction = entry.get("direction", 1)
    if direction is None:
        direction = 1
    if isinstance(direction, bool) or direction not in (1, -1):
        problems.append(f"{where}: direction must be 1 or -1, got {direction!r}")
        direction = 1
    cost = fields.number(entry.get("cost"), f"{where} cost")
    if cost is not None and cost <= 0:
        problems.append(f"{where}: cost must be > 0, got {cost}")
    samples = fields.poses(entry.get("samples"), f"{where} samples")
    end = fields.pose(entry.get("end"), f"{where} end")
    curvature = turn = 0.0
    length = 0.0
    if kind == "arc":
        curvature = fields.number(entry.get("curvature"), f"{where} curvature")
        length = fields.number(entry.get("length"), f"{where} length")
        if length is not None and length <= 0:
            problems.append(f"{where}: arc length must be > 0, got {length}")
    elif kind == "turn_then_straight":
        turn = fields.number(entry.get("turn"), f"{where} turn")
        length = fields.number(entry.get("length"), f"{where} length")
        if length is not None and length < 0:
            problems.append(f"{where}: length must be >= 0, got {length}")
    elif samples is not None:
        full = np.vstack([np.zeros((1, 3)), samples])
        length = float(np.sum(np.hypot(*np.diff(full[:, :2], axis=0).T)))
    if len(problems) > before or samples is None or end is None:
        return None
    assert curvature is not None and turn is not None and length is not None
    prim = _Prim(name, kind, length, int(direction), curvature, turn, samples, cost)
    _sample_problems(prim, samples, end, where, problems, spacing)
    return prim


def _locate(prim: _Prim, samples: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """For each local sample: distance to the motion, heading error there, progress along it.

    The progress (arc length, or turned angle then distance) must not decrease along the
    samples; it is ``None`` when it is ambiguous (motions turning by a full circle or more).
    """
    x, y, yaw = samples[:, 0], samples[:, 1], samples[:, 2]
    d = prim.direction * prim.length
    n = len(samples)
    if prim.kind == "sampled":
        return np.zeros(n), np.zeros(n), None
    if prim.kind == "arc" and prim.curvature == 0.0:
        u = np.clip(x / d, 0.0, 1.0)
        return np.hypot(x - u * d, y), np.abs(_wrap(yaw)), u * prim.length
    if prim.kind == "arc":
        k = prim.curvature
        r = 1.0 / abs(k)
        phi = k * d
        a0 = -math.copysign(0.5 * math.pi, k)
        t = np.mod((np.arctan2(y - 1.0 / k, x) - a0) * math.copysign(1.0, phi), _TWO_PI)
        end = prim.local_end()
        d0, d1 = np.hypot(x, y), np.hypot(x - end[0], y - end[1])
        on = (t <= abs(phi)) | (abs(phi) >= _TWO_PI)
        pos = np.where(on, np.abs(np.hypot(x, y - 1.0 / k) - r), np.minimum(d0, d1))
        expect = np.where(on, math.copysign(1.0, phi) * t, np.where(d0 <= d1, 0.0, phi))
        progress = np.where(on, t * r, np.where(d0 <= d1, 0.0, prim.length))
        return pos, np.abs(_wrap(yaw - expect)), None if abs(phi) >= _TWO_PI else progress
    # turn_then_straight: a turn at the origin through [0, turn], then a straight at heading turn.
    tau = prim.turn
    ux, uy = math.cos(tau), math.sin(tau)
    along = x * ux + y * uy
    u = np.clip(along / d, 0.0, 1.0) if d != 0.0 else np.zeros(n)
    pos_s = np.hypot(x - u * d * ux, y - u * d * uy)
    yaw_s = np.abs(_wrap(yaw - tau))
    turned = np.mod(yaw * math.copysign(1.0, tau), _TWO_PI)
    swept = (turned <= abs(tau)) | (abs(tau) >= _TWO_PI)
    yaw_t = np.where(swept, 0.0, np.minimum(np.abs(_wrap(yaw)), yaw_s))
    prog_t = np.where(swept, turned, np.where(np.abs(_wrap(yaw)) <= yaw_s, 0.0, abs(tau)))
    pos_t = np.hypot(x, y)
    use_s = np.maximum(pos_s, yaw_s) <= np.maximum(pos_t, yaw_t)
    pos = np.where(use_s, pos_s, pos_t)
    err = np.where(use_s, yaw_s, yaw_t)
    progress = np.where(use_s, abs(tau) + u * prim.length, prog_t)
    return pos, err, None if abs(tau) >= _TWO_PI else progress


def _sample_problems(
    prim: _Prim, samples: np.ndarray, end: np.ndarray, where: str, problems: list[str], spacing: float
) -> None:
    """Check a path-file primitive's ``end`` and ``samples`` against its description."""
    analytic = prim.local_end()
    dpos, dyaw = _pose_error(end, analytic)
    if dpos > DOC_TOL or dyaw > DOC_TOL:
        problems.append(
            f"{where}: end {_fmt(end)} does not match its description, which ends at {_fmt(analytic)}"
        )
    dpos, dyaw = _pose_error(samples[-1], end)
    if dpos > DOC_TOL or dyaw > DOC_TOL:
        problems.append(f"{where}: last sample {_fmt(samples[-1])} is not its end {_fmt(end)}")
    first = math.hypot(samples[0, 0], samples[0, 1])
    if not first <= spacing + SLACK:
        problems.append(f"{where}: first sample is {first:.6g} from the origin (more than {spacing:g})")
    gaps = np.hypot(*np.diff(samples[:, :2], axis=0).T)
    if len(gaps) and not gaps.max() <= spacing + SLACK:
        j = int(np.argmax(gaps))
        problems.append(f"{where}: samples {j} and {j + 1} are {gaps[j]:.6g} apart (more than {spacing:g})")
    # A sample far out (1e307) overflows here; the NaN or inf that results must fail the checks
    # below, never pass them, so each is written as "not (within tolerance)".
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        pos, err, progress = _locate(prim, samples)
    if not pos.max() <= DOC_TOL:
        j = int(np.argmax(np.where(np.isnan(pos), np.inf, pos)))
        problems.append(f"{where}: sample {j} {_fmt(samples[j])} is {pos[j]:.3g} off its {prim.kind} motion")
    if not err.max() <= DOC_TOL:
        j = int(np.argmax(np.where(np.isnan(err), np.inf, err)))
        problems.append(f"{where}: sample {j} heading is {err[j]:.3g} rad off its {prim.kind} motion")
    if progress is not None and len(progress) > 1 and not np.diff(progress).min() >= -DOC_TOL:
        j = int(np.argmin(np.diff(progress)))
        problems.append(f"{where}: sample {j + 1} goes backwards along the motion")


def _check_gaps(poses: np.ndarray, what: str, problems: list[str], spacing: float) -> None:
    gaps = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    if len(gaps) and not gaps.max() <= spacing + SLACK:
        j = int(np.argmax(gaps))
        problems.append(f"{what}: poses {j} and {j + 1} are {gaps[j]:.6g} apart (more than {spacing:g})")


def _close(a: float, b: float) -> bool:
    return math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-9)


def validate_document(doc: dict, world: World, *, check_goal: bool = True) -> ValidationReport:
    """Check a ``mprrt-path/1`` path-file dict against ``world``.

    Besides what :func:`validate` checks (chain, continuous clearance with the document's
    ``robot_radius``, goal), the document must be self-consistent: the format tag; every
    primitive's ``end`` and ``samples`` on its analytic motion (within 1e-6, last sample equal to
    the end, samples at most ``primitive_set.spacing`` apart, 0.05 when the document gives
    none, starting within that of the origin); segments chained from ``start``; ``cost`` and
    ``length`` equal to the sums over the segments (relative tolerance 1e-6); ``poses`` from
    the start to the last segment's end, at most the spacing apart; ``termination``, when
    present, one of ``goal``, ``time``, ``iterations``, ``exhausted`` and ``converged``.

    Parameters
    ----------
    doc : dict
        The parsed JSON document. Only the world is taken from mprrt; the document is read as
        plain data.
    world : mprrt.world.World
    check_goal : bool
        Also require the final pose in ``doc["goal"]`` and ``doc["reached_goal"]`` true.

    Returns
    -------
    ValidationReport
        Malformed documents (missing fields, wrong types) give problems, never exceptions.
        ``reached_goal`` is ``None`` when ``check_goal`` is false.
    """
    problems: list[str] = []
    fields = _Fields(problems)
    if not isinstance(doc, Mapping):
        problems.append(f"path document must be a mapping, got {type(doc).__name__}")
        return ValidationReport(False, tuple(problems), -math.inf, None if not check_goal else False)
    if doc.get("format") != FORMAT:
        problems.append(f"field 'format' must be {FORMAT!r}, got {doc.get('format')!r}")
    radius = fields.number(doc.get("robot_radius"), "field 'robot_radius'")
    if radius is not None and radius < 0:
        problems.append(f"field 'robot_radius' must be >= 0, got {radius}")
        radius = None
    start = fields.pose(doc.get("start"), "field 'start'")

    segments = doc.get("segments")
    if not isinstance(segments, list):
        problems.append(f"field 'segments' must be a list, got {_short(segments)}")
        segments = []
    pset = doc.get("primitive_set")
    entries: Iterable[Any] = []
    if isinstance(pset, Mapping) and isinstance(pset.get("primitives"), list):
        entries = pset["primitives"]
    elif pset is not None or segments:
        problems.append("field 'primitive_set' must be a mapping with a list 'primitives'")
    spacing = SPACING
    if isinstance(pset, Mapping) and "spacing" in pset:
        declared = fields.number(pset.get("spacing"), "field 'primitive_set.spacing'")
        if declared is not None and declared > 0:
            spacing = declared
        elif declared is not None:
            problems.append(f"field 'primitive_set.spacing' must be > 0, got {declared}")
    prims = [_prim_from_entry(e, i, fields, spacing) for i, e in enumerate(entries)]

    motions: list[_Motion] = []
    unbuilt = radius is None
    cost_sum, length_sum, sums_known = 0.0, 0.0, True
    previous_end = start
    for k, seg in enumerate(segments):
        where = f"segment {k}"
        if not isinstance(seg, Mapping):
            problems.append(f"{where} must be a mapping, got {_short(seg)}")
            unbuilt, sums_known = True, False
            previous_end = None
            continue
        index = seg.get("primitive")
        seg_start = fields.pose(seg.get("start"), f"{where} start")
        seg_end = fields.pose(seg.get("end"), f"{where} end")
        if not isinstance(index, numbers.Integral) or isinstance(index, bool) or not 0 <= index < len(prims):
            problems.append(f"{where}: primitive index {index!r} is outside 0..{len(prims) - 1}")
            prim = None
        else:
            prim = prims[index]
            where = f"segment {k} (primitive {index} {prim.name if prim else '?'!r})"
        if seg_start is not None and previous_end is not None:
            dpos, dyaw = _pose_error(seg_start, previous_end)
            if dpos > DOC_TOL or dyaw > DOC_TOL:
                what = "the document start" if k == 0 else f"segment {k - 1} end"
                problems.append(f"{where}: start {_fmt(seg_start)} is not {what} {_fmt(previous_end)}")
        previous_end = seg_end
        if prim is None or prim.cost is None:
            sums_known = False
        else:
            cost_sum += prim.cost
            length_sum += prim.length
        if prim is None or seg_start is None:
            unbuilt = True
            continue
        end = _compose(seg_start, prim.local_end())
        if seg_end is not None:
            dpos, dyaw = _pose_error(seg_end, end)
            if dpos > DOC_TOL or dyaw > DOC_TOL:
                problems.append(
                    f"{where}: end {_fmt(seg_end)} is not where the primitive ends from its start, "
                    f"{_fmt(end)} (off by {dpos:.3g} in position, {dyaw:.3g} rad in heading)"
                )
        motions.append(_motion(where, seg_start, prim))
    if not segments and start is not None:
        motions.append(_Motion("start", lines=[start[None, :2].copy()]))
    final = previous_end

    if sums_known:
        for key, total in (("cost", cost_sum), ("length", length_sum)):
            value = doc.get(key)
            if value is None and not segments:
                continue
            number = fields.number(value, f"field {key!r}")
            if number is not None and not _close(number, total):
                problems.append(
                    f"field {key!r} is {number:.9g} but the segments' primitives sum to {total:.9g}"
                )

    poses = fields.poses(doc.get("poses"), "field 'poses'")
    if poses is not None:
        if start is not None:
            dpos, dyaw = _pose_error(poses[0], start)
            if dpos > DOC_TOL or dyaw > DOC_TOL:
                problems.append(f"field 'poses' starts at {_fmt(poses[0])}, not at the start {_fmt(start)}")
        if final is not None:
            dpos, dyaw = _pose_error(poses[-1], final)
            if dpos > DOC_TOL or dyaw > DOC_TOL:
                problems.append(
                    f"field 'poses' ends at {_fmt(poses[-1])}, not at the path's end {_fmt(final)}"
                )
        _check_gaps(poses, "field 'poses'", problems, spacing)

    termination = doc.get("termination")
    if "termination" in doc and termination not in TERMINATIONS:
        problems.append(
            f"field 'termination' must be one of {', '.join(TERMINATIONS)}, got {_short(termination)}"
        )

    min_clear = _clearance_problems(motions, world, 0.0 if radius is None else radius, problems)
    if unbuilt:
        min_clear = -math.inf

    reached: bool | None = None
    if check_goal:
        reached = _document_goal(doc, final, fields)
    return ValidationReport(not problems, tuple(problems), min_clear, reached)


def _document_goal(doc: Mapping[str, Any], final: np.ndarray | None, fields: _Fields) -> bool:
    """Check ``doc["goal"]`` against the final pose and the ``reached_goal`` claim."""
    problems = fields.problems
    claim = doc.get("reached_goal")
    if claim is not True:
        problems.append(f"field 'reached_goal' must be true, got {claim!r}")
    goal = doc.get("goal")
    if not isinstance(goal, Mapping):
        problems.append(f"field 'goal' must be a mapping, got {_short(goal)}")
        return False
    before = len(problems)
    position = fields.array(goal.get("position"), "goal position", 2)
    if position is not None and position.ndim != 1:
        problems.append("goal position must be [x, y]")
    tolerance = fields.number(goal.get("tolerance"), "goal tolerance")
    if tolerance is not None and tolerance <= 0:
        problems.append(f"goal tolerance must be > 0, got {tolerance}")
    yaw = yaw_tol = None
    if goal.get("yaw") is not None:
        yaw = fields.number(goal.get("yaw"), "goal yaw")
        if goal.get("yaw_tolerance") is not None:
            yaw_tol = fields.number(goal.get("yaw_tolerance"), "goal yaw_tolerance")
            if yaw_tol is not None and not 0 < yaw_tol <= math.pi:
                problems.append(f"goal yaw_tolerance must be in (0, pi], got {yaw_tol}")
    if len(problems) > before or final is None:
        return False
    assert position is not None and tolerance is not None
    return _goal_problems(final, position, tolerance, yaw, yaw_tol, problems)
