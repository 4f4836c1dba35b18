"""The optimising planners' kernels against slow, obvious twins."""

import math

import numpy as np
import pytest

import mprrt
from mprrt._core import kernels
from mprrt._core.structs import Heap, Witnesses
from mprrt.planning._common import QUADTREE_NODE_SPEC, NodeArrays, Quadtree
from mprrt.planning.aorrt import _Octree
from naive import naive_corner_dijkstra, se2_metric

BOUNDS = np.array([-3.0, 7.0, 0.0, 5.0])


def _random_nodes(rng, n):
    poses = np.column_stack(
        [
            rng.uniform(BOUNDS[0], BOUNDS[1], n),
            rng.uniform(BOUNDS[2], BOUNDS[3], n),
            rng.uniform(-np.pi, np.pi, n),
        ]
    )
    # Clusters and exact duplicates: ties must go to the lowest index, as in a linear scan.
    poses[n // 2 :] = np.round(poses[n // 2 :], 1)
    costs = np.round(rng.uniform(0, 20, n), 1)
    return poses, costs


def _quadtree_of(poses, active, depth):
    links = NodeArrays(QUADTREE_NODE_SPEC, len(poses))
    quad = Quadtree(BOUNDS, depth)
    for i in np.flatnonzero(active):
        quad.insert(int(i), poses[i, 0], poses[i, 1], links)
    return quad, links


@pytest.mark.parametrize("seed", range(4))
def test_best_within_and_metric_nearest_match_a_linear_scan(seed):
    rng = np.random.default_rng(seed)
    poses, costs = _random_nodes(rng, 400)
    active = rng.random(400) < 0.7
    quad, links = _quadtree_of(poses, active, depth=int(rng.integers(2, 6)))
    order, dists = np.empty(4, dtype=np.int64), np.empty(4)
    for _ in range(300):
        q = [rng.uniform(BOUNDS[0] - 1, BOUNDS[1] + 1), rng.uniform(BOUNDS[2] - 1, BOUNDS[3] + 1)]
        q.append(rng.uniform(-np.pi, np.pi))
        w, radius = float(rng.choice([0.0, 0.2, 1.0])), float(rng.uniform(0.05, 1.5))
        d = np.array([se2_metric(p, q, w) if a else np.inf for p, a in zip(poses, active, strict=True)])
        inside = np.flatnonzero(d <= radius)
        want = inside[np.lexsort((inside, costs[inside]))][0] if len(inside) else -1
        got = kernels.qt_best_within(q[0], q[1], q[2], radius, w, poses, costs, quad.struct(links))
        assert got == want
        want_near = int(np.argmin(d))  # argmin: lowest index on ties
        got_near = kernels.qt_nearest_se2(q[0], q[1], q[2], w, poses, quad.struct(links), order, dists)
        assert got_near == want_near


@pytest.mark.parametrize("seed", range(4))
def test_octree_nearest_in_state_cost_space_matches_a_linear_scan(seed):
    rng = np.random.default_rng(10 + seed)
    n = 500
    poses, costs = _random_nodes(rng, n)
    costs[:20] = 25.0  # past the cost axis: clamped into the top layer, still found
    links = NodeArrays(QUADTREE_NODE_SPEC, n)
    octree = _Octree(BOUNDS, int(rng.integers(2, 5)))
    octree.ot[kernels.OT_COST_EXTENT] = 20.0
    active = rng.random(n) < 0.8
    tree = octree.struct(links)
    for i in np.flatnonzero(active):
        kernels.ot_insert(int(i), poses[i, 0], poses[i, 1], costs[i], tree)
    for i in np.flatnonzero(active)[::3]:  # removal keeps the counts and lists right
        kernels.ot_remove(int(i), tree)
        active[i] = False
    assert octree.counts[0] == active.sum()
    order, dists = np.empty(8, dtype=np.int64), np.empty(8)
    for _ in range(300):
        q = [rng.uniform(BOUNDS[0], BOUNDS[1]), rng.uniform(BOUNDS[2], BOUNDS[3]), rng.uniform(-np.pi, np.pi)]
        qc, w, cw = (
            float(rng.uniform(0, 30)),
            float(rng.choice([0.0, 0.2])),
            float(rng.choice([0.5, 1.0, 3.0])),
        )
        d = [
            se2_metric(p, q, w, c, qc, cw) if a else np.inf
            for p, c, a in zip(poses, costs, active, strict=True)
        ]
        got = kernels.ot_nearest(q[0], q[1], q[2], qc, w, cw, poses, costs, tree, order, dists)
        assert got == int(np.argmin(d))


def test_witness_nearest_finds_every_witness_within_a_cell():
    rng = np.random.default_rng(3)
    cell = 0.3
    nx, ny = math.ceil(10 / cell), math.ceil(5 / cell)
    wmeta = np.array([BOUNDS[0], BOUNDS[2], cell, nx, ny])
    wpos, _ = _random_nodes(rng, 300)
    whead = np.full(nx * ny, -1, dtype=np.int64)
    wnext = np.full(300, -1, dtype=np.int64)
    for w in range(300):
        ix = min(max(int((wpos[w, 0] - wmeta[kernels.GRID_X0]) / cell), 0), nx - 1)
        iy = min(max(int((wpos[w, 1] - wmeta[kernels.GRID_Y0]) / cell), 0), ny - 1)
        wnext[w], whead[iy * nx + ix] = whead[iy * nx + ix], w
    for _ in range(400):
        q = [rng.uniform(BOUNDS[0], BOUNDS[1]), rng.uniform(BOUNDS[2], BOUNDS[3]), rng.uniform(-np.pi, np.pi)]
        d = np.array([se2_metric(p, q, 0.2) for p in wpos])
        got, got_d = kernels.witness_nearest(
            q[0], q[1], q[2], 0.2, Witnesses(wmeta, whead, wnext, wpos, np.full(300, -1))
        )
        if d.min() <= cell:  # within the radius: the true nearest witness, always
            assert got == int(np.argmin(d)) and got_d == pytest.approx(d.min())
        else:  # none within the radius: whatever is returned is farther than it
            assert got < 0 or got_d > cell


def test_heap_pops_in_key_tie_value_order():
    rng = np.random.default_rng(0)
    n = 2000
    keys = np.round(rng.uniform(0, 10, n), 1)
    ties = rng.integers(0, 3, n).astype(float)
    heap = Heap(np.empty(n), np.empty(n), np.empty(n, dtype=np.int32))  # as the lattice has it
    size = 0
    for i in range(n):
        size = kernels.heap_push(heap, size, keys[i], ties[i], i)
    popped = []
    while size:
        k, t, v, size = kernels.heap_pop(heap, size)
        popped.append((k, t, v))
    assert popped == sorted(zip(keys.tolist(), ties.tolist(), range(n), strict=True))


def test_node_arrays_keep_their_rows_and_fills_as_they_grow():
    spec = {"a": ((3,), np.float64, 0.0), "b": ((), np.int64, -1), "c": ((), np.float64, np.inf),
            "d": ((), np.bool_, False)}  # fmt: skip
    arrays = NodeArrays(spec, 4)
    arrays.a[:4] = np.arange(12).reshape(4, 3)
    arrays.b[:4] = [7, 8, 9, 10]
    assert not arrays.reserve(4) and arrays.reserve(5) and arrays.capacity == 8
    assert arrays.reserve(100) and arrays.capacity == 100
    assert np.array_equal(arrays.a[:4], np.arange(12).reshape(4, 3)) and not arrays.a[4:].any()
    assert arrays.b[:4].tolist() == [7, 8, 9, 10] and (arrays.b[4:] == -1).all()
    assert np.isinf(arrays.c).all() and not arrays.d.any()
    assert [arrays.a.dtype, arrays.b.dtype, arrays.d.dtype] == [np.float64, np.int64, np.bool_]


def test_the_lattice_cell_table_finds_every_cell_and_stays_three_quarters_full_at_most():
    from mprrt.planning.lattice import _CellTable

    rng = np.random.default_rng(3)
    table = _CellTable(16)
    keys = rng.choice(10**9, size=5000, replace=False)
    for done, key in enumerate(keys.tolist()):
        table.reserve(done + 1)
        kernels.cell_insert(table.keys, table.values, key, done)
        assert 4 * (done + 1) <= 3 * len(table.keys)
    assert len(table.keys) == 8192  # the least power of two holding 5000 at three quarters full
    for node, key in enumerate(keys.tolist()):
        slot = kernels.cell_slot(table.keys, key)
        assert table.keys[slot] == key and table.values[slot] == node
    assert table.keys[kernels.cell_slot(table.keys, 10**9 + 1)] == -1


def test_a_lattice_search_stops_with_a_clear_error_before_its_node_indices_overflow(monkeypatch):
    """Node indices are int32: a search that would pass the limit (here lowered to 500) is
    refused with what to change, not left to wrap round."""
    import mprrt.planning.lattice as lattice

    world = mprrt.load_map("maze_small")
    problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
    result = mprrt.plan(problem, "lattice")
    assert result.found and mprrt.validate(result).ok and len(result.tree) > 500
    monkeypatch.setattr(lattice, "_MAX_NODES", 500)
    with pytest.raises(mprrt.InvalidInputError, match=r"would pass 500 nodes .* raise cell_size"):
        mprrt.plan(problem, "lattice")


def _corner_problem(seed):
    """A random field of boxes and a goal, for the cost-to-go kernel."""
    rng = np.random.default_rng(seed)
    boxes = []
    for _ in range(12):
        x, y = rng.uniform(0.5, 7.0), rng.uniform(0.5, 4.0)
        w, h = rng.uniform(0.1, 1.5), rng.uniform(0.1, 1.5)
        boxes.append([[x, y], [x + w, y], [x + w, y + h], [x, y + h]])
    world = mprrt.World([0, 8, 0, 5], polygons=boxes)
    goal = rng.uniform([0.5, 0.5], [7.5, 4.5])
    return mprrt.Problem(world, mprrt.builtin_set("CAR1"), [0.3, 0.3, 0.0], goal, robot=mprrt.Robot.disc(0.4))


@pytest.mark.parametrize("seed", range(3))
def test_cost_to_go_search_matches_heapq(seed):
    """The bucket-queue search from the goal over the grid's corners, against heapq Dijkstra
    over the same moves and cells; a cell's value is its least corner's distance."""
    from mprrt.planning.heuristic import DistanceHeuristic

    problem = _corner_problem(seed)
    h = DistanceHeuristic._build(problem, 0.1)
    struct = h.struct
    x0, y0, cell, nx, ny = (float(v) for v in struct.meta[:5])
    nx, ny = int(nx), int(ny)
    centres = np.stack(np.meshgrid(x0 + (np.arange(nx) + 0.5) * cell, y0 + (np.arange(ny) + 0.5) * cell), -1)
    passes = problem.world.collision_index(h.margin).is_clear(centres.reshape(-1, 2)).reshape(ny, nx)
    assert 0.05 < passes.mean() < 0.95
    want = naive_corner_dijkstra(passes, np.flatnonzero(struct.dist == 0.0), cell)
    h.complete()
    got = np.where(struct.cstate == 1, struct.dist, np.inf)  # settled corners hold final distances
    assert np.array_equal(np.isinf(got), np.isinf(want)) and np.isfinite(want).mean() > 0.5
    assert np.allclose(got[np.isfinite(want)], want[np.isfinite(want)], rtol=0, atol=1e-9)
    corners = want.reshape(ny + 1, nx + 1)
    least = np.minimum.reduce([corners[:-1, :-1], corners[:-1, 1:], corners[1:, :-1], corners[1:, 1:]])
    values = np.where(struct.cval < 0, np.inf, struct.cval)
    assert np.array_equal(np.isinf(values), np.isinf(least))
    assert np.allclose(values[np.isfinite(least)], least[np.isfinite(least)], rtol=0, atol=1e-9)


def test_cost_to_go_answers_do_not_depend_on_the_order_of_questions():
    """Asked lazily, in any order, a cell gets the value the completed search gives it."""
    from mprrt.planning.heuristic import DistanceHeuristic

    problem = _corner_problem(4)
    points = np.random.default_rng(1).uniform([0, 0], [8, 5], (300, 2))
    forward = DistanceHeuristic._build(problem, 0.1).at(points)
    backward = DistanceHeuristic._build(problem, 0.1).at(points[::-1])[::-1]
    full = DistanceHeuristic._build(problem, 0.1).complete().at(points)
    assert np.array_equal(forward, backward) and np.array_equal(forward, full)
    assert np.isfinite(full).sum() > 200
