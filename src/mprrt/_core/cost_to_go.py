"""The obstacle-aware 2-D distance to the goal, computed as far as it is asked for: the
optimising planners' and the lattice's lower bound of the cost to go (:func:`heuristic_at`).

A bucket queue (Dial's) from the goal over the grid's corners: bucket ``b`` holds the open
corners whose distance is in [b h, (b+1) h), ``h`` the cell, the shortest move. A corner of the
current bucket cannot be improved by another of it (that would add a move of at least ``h``),
so the bucket's corners are settled in any order, and a move (at most sqrt(5) h) lands at most
three buckets on: four in a ring. Each bucket is a doubly linked list through ``ctg.heap``
(next) and ``ctg.hpos`` (previous); ``cstate`` is 0 for a corner not yet seen, 1 once settled,
2 + slot while open. The struct is a :class:`~mprrt._core.structs.CostToGo`; the slots of its
``meta`` and ``counters`` (``GRID_*``, ``CTG_*``) are in :mod:`mprrt._core.layout`.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit
from .collision import point_clear
from .layout import (
    CTG_BUCKET,
    CTG_COST_PER_LENGTH,
    CTG_DONE,
    CTG_HEAD,
    CTG_OFFSET,
    CTG_OPEN,
    CTG_SETTLED,
    CTG_STRETCH,
    GRID_CELL,
    GRID_NX,
    GRID_NY,
    GRID_X0,
    GRID_Y0,
)


@njit(cache=True, inline="always")
def ctg_cell(x, y, hmeta):
    """The cost-to-go grid's cell (ix, iy) holding (x, y), clamped to the grid."""
    ix = min(max(int((x - hmeta[GRID_X0]) / hmeta[GRID_CELL]), 0), int(hmeta[GRID_NX]) - 1)
    iy = min(max(int((y - hmeta[GRID_Y0]) / hmeta[GRID_CELL]), 0), int(hmeta[GRID_NY]) - 1)
    return ix, iy


@njit(cache=True, inline="always")
def ctg_bound(d, hmeta):
    """The bound of a cell whose least corner distance is ``d`` (inf: unreachable)."""
    if d == np.inf:
        return np.inf
    return hmeta[CTG_COST_PER_LENGTH] * max(0.0, d / hmeta[CTG_STRETCH] - hmeta[CTG_OFFSET])


@njit(cache=True, inline="always")
def heuristic_at(x, y, cost_to_go):
    """The cost-to-go lower bound of the cell holding (x, y) (clamped to the grid), running the
    Dijkstra from the goal further when the cell has no value yet (:func:`ctg_advance`)."""
    hmeta = cost_to_go.meta
    ix, iy = ctg_cell(x, y, hmeta)
    d = cost_to_go.cval[iy, ix]
    if d < 0.0:
        d = ctg_advance(cost_to_go, ix, iy)
    return ctg_bound(d, hmeta)


@njit(cache=True, inline="always")
def _ctg_unlink(nxt, prv, cnt, u, slot):
    a = nxt[u]
    p = prv[u]
    if p >= 0:
        nxt[p] = a
    else:
        cnt[CTG_HEAD + slot] = a
    if a >= 0:
        prv[a] = p


@njit(cache=True, inline="always")
def _ctg_link(nxt, prv, cnt, cstate, u, slot):
    head = cnt[CTG_HEAD + slot]
    nxt[u] = head
    prv[u] = -1
    if head >= 0:
        prv[head] = u
    cnt[CTG_HEAD + slot] = u
    cstate[u] = 2 + slot


@njit(cache=True)
def _ctg_test_cell(ci, cj, meta, ctest, grid):
    """1 when cell (ci, cj)'s centre is clear in ``grid``, else 2, remembered in ``ctest`` (not
    inlined: it runs once a cell)."""
    cell = meta[GRID_CELL]
    t = 1 if point_clear(meta[GRID_X0] + (ci + 0.5) * cell, meta[GRID_Y0] + (cj + 0.5) * cell, grid) else 2
    ctest[cj, ci] = t
    return t


@njit(cache=True)
def ctg_advance(ctg, ix, iy):
    """Settle grid corners in order of distance from the goal until cell (ix, iy) has a value;
    returns it (inf when the search is exhausted first: no corner of the cell is reachable).
    ``ix < 0`` runs the search to the end.

    A cell's value is the least distance of its four corners. It is known once a corner is
    settled and the bucket holding it is finished (every corner nearer than the bucket's end is
    then settled), so the search always stops between buckets, and what it returns does not
    depend on the order questions come in. Each settled corner relaxes its moves
    (``ctg.moves``) whose crossed cells pass. Resumable: its state lives in ``ctg``'s arrays.
    """
    meta, cval, ctest, grid = ctg.meta, ctg.cval, ctg.ctest, ctg.grid
    dist, cstate, nxt, prv, cnt = ctg.dist, ctg.cstate, ctg.heap, ctg.hpos, ctg.counters
    moves, mcost = ctg.moves, ctg.mcost
    n_moves = moves.shape[0]
    width = meta[GRID_CELL]
    ny, nx = cval.shape
    ncx = nx + 1
    b, n_open, settled = cnt[CTG_BUCKET], cnt[CTG_OPEN], cnt[CTG_SETTLED]
    while True:
        slot = b & 3
        u = cnt[CTG_HEAD + slot]
        if u < 0:  # the bucket is finished
            if ix >= 0 and cval[iy, ix] >= 0.0:
                break
            if n_open == 0:
                cnt[CTG_DONE] = 1
                break
            b += 1
            continue
        _ctg_unlink(nxt, prv, cnt, u, slot)
        cstate[u] = 1
        n_open -= 1
        settled += 1
        du = dist[u]
        i = u % ncx
        j = u // ncx
        for cj in range(max(j - 1, 0), min(j + 1, ny)):
            for ci in range(max(i - 1, 0), min(i + 1, nx)):
                if cval[cj, ci] < 0.0 or du < cval[cj, ci]:
                    cval[cj, ci] = du
        for k in range(n_moves):
            vi = i + moves[k, 0]
            vj = j + moves[k, 1]
            if vi < 0 or vj < 0 or vi > nx or vj > ny:
                continue
            v = vj * ncx + vi
            state = cstate[v]
            if state == 1:
                continue
            nd = du + mcost[k]
            if not nd < dist[v]:
                continue
            # The crossed cells must pass; a cell outside the grid passes (a lower bound may only
            # be too permissive), and a cell not yet asked is asked once. Written out here, not
            # in a helper taking ``grid``: passing the struct on costs reference counting.
            blocked = False
            for c in range(2):
                ci = i + moves[k, 2 + 2 * c]
                cj = j + moves[k, 3 + 2 * c]
                if ci < 0 or cj < 0 or ci >= nx or cj >= ny:
                    continue
                t = ctest[cj, ci]
                if t == 0:
                    t = _ctg_test_cell(ci, cj, meta, ctest, grid)
                if t != 1:
                    blocked = True
                    break
            if blocked:
                continue
            dist[v] = nd
            if state >= 2:
                _ctg_unlink(nxt, prv, cnt, v, state - 2)
            else:
                n_open += 1
            # At least one bucket on (rounding can never put it back in this one), at most three.
            nb = min(max(b + 1, int(nd / width)), b + 3)
            _ctg_link(nxt, prv, cnt, cstate, v, nb & 3)
    cnt[CTG_BUCKET] = b
    cnt[CTG_OPEN] = n_open
    cnt[CTG_SETTLED] = settled
    if ix < 0:
        return np.inf
    d = cval[iy, ix]
    return d if d >= 0.0 else np.inf


@njit(cache=True)
def ctg_at_points(points, ctg):
    """:func:`heuristic_at` at each of ``points`` (M, 2)."""
    out = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        out[k] = heuristic_at(points[k, 0], points[k, 1], ctg)
    return out
