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
:mod:`mprrt.validate.occupancy`; past about 1M cells the window stops, and its reach minus ``R``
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
from typing import TYPE_CHECKING

import numpy as np

from .footprint_pieces import _lengths, _pieces, _poses_at
from .footprint_scene import _Scene
from .footprint_shape import MAX_VERTICES as MAX_VERTICES  # re-exported: the footprint's limits
from .footprint_shape import _reach as _reach
from .footprint_shape import _read_vertices as _read_vertices
from .geometry import _wrap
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
#: An interval passes when d(a) + d(b) >= L - _PASS_SLACK.
_PASS_SLACK = 0.5 * SLACK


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
    chunk = None if scene.grid is None else _grid_chunks(scene, poses, piece, local, n, lengths)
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
            _stop_halving(rec, over, counts, used, depth, spent)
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


def _grid_chunks(scene: _Scene, poses: np.ndarray, piece: np.ndarray, local: np.ndarray,
                 n: np.ndarray, lengths: np.ndarray) -> np.ndarray:  # fmt: skip
    """The chunk of grid cells each pose of the first subdivision is measured against.

    Runs of _CHUNK_INTERVALS intervals of a piece share a window of cells; a pose joins the run
    of the interval that starts there (the piece's last, the last run).
    """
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
    return scene.add_chunks(boxes, pts, grow)[key]


def _stop_halving(rec: _Records, over: np.ndarray, counts: np.ndarray, used: np.ndarray, depth: int,
                  spent: bool) -> None:  # fmt: skip
    """Leave the motions ``over`` not certified, with their failing intervals and why."""
    for k in np.flatnonzero(over):
        rec.failing[k] = counts[k]
        if depth == _MAX_DEPTH:
            rec.reason[k] = f"after {depth} halvings"
        elif spent:
            rec.reason[k] = f"once the path's budget of {_MAX_EXTRA_PATH} poses added was spent"
        else:
            rec.reason[k] = f"with {used[k]} poses added (the motion's budget)"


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
