"""The compiled kernels against their naive twins (tests/naive.py), and JIT against no JIT."""

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mprrt
from helpers import private_cache, problem_for, random_world
from mprrt._core import kernels
from mprrt._core.structs import QuadtreeArrays
from mprrt.planning._common import primitive_table
from mprrt.planning._common import rng_state as _rng_state
from mprrt.planning.warmup import warmup
from mprrt.world import index as index_module
from mprrt.world.geometry import segment_box_distance
from naive import Xoshiro128, naive_rrt


def test_rng_matches_the_reference_definition():
    words = _rng_state(12345)
    ref = Xoshiro128(words)
    state = words.copy()
    got = [kernels.rng_next32(state) for _ in range(1000)]
    assert got == [ref.next32() for _ in range(1000)]
    u = np.array([kernels.rng_uniform(state) for _ in range(20000)])
    assert u.min() >= 0 and u.max() < 1 and abs(u.mean() - 0.5) < 0.01
    assert not np.array_equal(_rng_state(1), _rng_state(2))


def cluttered_world(seed):
    rng = np.random.default_rng(seed)
    return random_world(rng, wall_points=(3, 4), half_width=(0.01, 0.3), vertices=5, size=(0.5, 2.0))


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("margin", [0.05, 0.3, 0.7])
def test_edge_grid_check_matches_exact_clearance(seed, margin):
    world = cluttered_world(seed)
    pts = np.random.default_rng(seed + 100).uniform(-0.5, 12.5, (20000, 2))
    fast = world.collision_index(margin).is_clear(pts)
    assert np.array_equal(fast, world.clearance(pts) >= margin)
    assert 0.05 < fast.mean() < 0.95


def test_edge_grid_on_the_paper_mazes(maze_small, maze_large):
    for world in (maze_small, maze_large):
        lo, hi = world.bounds[[0, 2]], world.bounds[[1, 3]]
        pts = np.random.default_rng(0).uniform(lo, hi, (50000, 2))
        assert np.array_equal(world.collision_index(0.525).is_clear(pts), world.clearance(pts) >= 0.525)


def test_segment_box_distances_match_shapely():
    """The index measures each edge against the cells near it in numpy: the distances are
    shapely's (GEOS's) for segments crossing, inside, touching, beside and far from a box, and
    for segments of no length (a wall of one point)."""
    import shapely

    rng = np.random.default_rng(3)
    n = 4000
    ends = rng.uniform(-2, 3, (n, 4))
    ends[::7, 2:] = ends[::7, :2]  # points
    ends[1::7, 3] = ends[1::7, 1]  # horizontal
    ends[2::7, 2] = ends[2::7, 0]  # vertical
    ends[3::7] = np.round(ends[3::7])  # through box corners and along box sides
    lo = np.round(rng.uniform(-1, 1, (n, 2)) * 2) / 2
    hi = lo + rng.choice([0.5, 1.0], (n, 1))
    got = segment_box_distance(ends, lo, hi)
    lines = [
        shapely.Point(e[:2]) if (e[:2] == e[2:]).all() else shapely.LineString(e.reshape(2, 2)) for e in ends
    ]
    want = shapely.distance(shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1]), lines)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    assert (want == 0).sum() > 500 and (want > 0.5).sum() > 500  # both kinds occur


def test_the_index_is_the_same_measured_in_parts(monkeypatch):
    """A map of many long edges is measured a bounded number of pairs at a time: in parts of
    a handful of pairs, the index is the same."""
    world = cluttered_world(1)
    whole = index_module.build_index(world, 0.3)
    monkeypatch.setattr(index_module, "_PAIRS_AT_ONCE", 5)
    parts = index_module.build_index(world, 0.3)
    for name in ("cell_start", "cell_edges", "cell_state", "cell_clearance"):
        assert np.array_equal(getattr(whole, name), getattr(parts, name)), name
    assert len(whole.cell_edges) > 100


@pytest.mark.parametrize("spread", ["lattice", "cluster", "fine"])
def test_quadtree_nearest_matches_a_linear_scan(spread):
    rng = np.random.default_rng(7)
    n = 3000
    poses = np.zeros((n, 3))
    if spread == "lattice":  # exact ties, which must go to the lowest index
        poses[:, :2] = np.round(rng.uniform(0, 10, (n, 2)) * 2) / 2
    elif spread == "cluster":  # far queries must leave the ring search for the tree search
        poses[:, :2] = rng.uniform(7.5, 8.5, (n, 2))
    else:  # points near cell borders
        poses[:, :2] = np.round(rng.uniform(0, 10, (n, 2)) * 32) / 32 + rng.normal(0, 1e-9, (n, 2))
    depth = 5
    levels = 2.0 ** -np.arange(kernels.QT_LEVELS)
    qt = np.array([0.0, 0.0, 10.0, 10.0, depth, *(10.0 * levels), *(10.0 * levels)])
    counts = np.zeros(((1 << (2 * (depth + 1))) - 1) // 3, dtype=np.int64)
    head = np.full(1 << (2 * depth), -1, dtype=np.int64)
    nxt, prv, leaf = (np.full(n, -1, dtype=np.int64) for _ in range(3))
    stack, stack_d = np.zeros((4 * depth + 8, 3), dtype=np.int64), np.zeros(4 * depth + 8)
    order, dists = np.zeros(4, dtype=np.int64), np.zeros(4)
    active = np.zeros(n, dtype=bool)
    quad = QuadtreeArrays(qt, counts, head, nxt, prv, leaf, stack, stack_d)
    for i in range(n):
        kernels.qt_insert(i, poses[i, 0], poses[i, 1], quad)
        active[i] = True
        if i % 3 == 2:  # retire some nodes as the planner does
            j = int(rng.integers(0, i + 1))
            if active[j]:
                kernels.qt_remove(j, quad)
                active[j] = False
        q = rng.uniform(-1, 11, 2)
        d = np.where(active[: i + 1], np.sum((poses[: i + 1, :2] - q) ** 2, axis=1), np.inf)
        want = int(np.argmin(d)) if np.isfinite(d.min()) else -1
        assert kernels.qt_nearest(q[0], q[1], poses, quad, order, dists) == want
    assert counts[0] == active.sum()


@pytest.mark.parametrize(
    "set_name, map_name, options",
    [
        ("CAR1", "maze_small", {}),
        ("TURTLE3", "maze_small", {}),
        ("CAR3", "maze_large", {"goal_bias": 0.3}),
        (
            "TURTLE1",
            "maze_small",
            {"no_repeat": False, "retire_exhausted": False, "prune_duplicates": False, "goal_bias": 0.0},
        ),
    ],
)
def test_compiled_planner_matches_the_naive_planner(set_name, map_name, options, request):
    world = request.getfixturevalue(map_name)
    problem = problem_for(world, set_name)
    planner = mprrt.planning.MotionPrimitiveRRT(**options)
    res = planner.solve(problem, max_iterations=400, seed=3)
    poses, parents, prims, best = naive_rrt(
        problem, _rng_state(3), 400, goal_bias=planner.goal_bias, no_repeat=planner.no_repeat,
        retire=planner.retire_exhausted, prune=planner.prune_duplicates,
    )  # fmt: skip
    assert len(res.tree) == len(poses) > 50
    assert np.array_equal(res.tree.parents, parents) and np.array_equal(res.tree.primitives, prims)
    assert np.array_equal(res.tree.poses, poses)
    assert (res.found and res.path is not None) == (best >= 0)


def test_collision_check_of_primitives_matches_naive_loop(maze_small):
    pset = mprrt.builtin_set("CAR3")
    problem = mprrt.Problem(maze_small, pset, maze_small.start, maze_small.goal)
    assert math.isclose(problem.margin, 0.5 + pset.max_step / 2) and pset.max_step <= 0.05
    index = problem.checker.index
    assert index.margin == problem.margin
    rng = np.random.default_rng(5)
    refused = 0
    for _ in range(200):
        x, y, th = *rng.uniform(-9.5, 9.5, 2), rng.uniform(-np.pi, np.pi)
        for p, prim in enumerate(pset):
            fast = kernels.primitive_free(x, y, th, p, primitive_table(problem), problem.checker.body)
            pts = mprrt.se2.compose([x, y, th], prim.samples)[:, :2]
            naive = bool(np.all(maze_small.clearance(pts) >= problem.margin))
            assert fast == naive
            refused += not naive
    assert 0 < refused < 200 * len(pset)


_SCRIPT = """
import json, sys, mprrt
w = mprrt.load_map(sys.argv[1])
p = mprrt.Problem(w, mprrt.builtin_set(sys.argv[2]), w.start, w.goal)
planner = sys.argv[4] if len(sys.argv) > 4 else "rrt"
r = mprrt.plan(p, planner, seed=11, max_iterations=int(sys.argv[3]), keep_going=planner == "rrt")
print(json.dumps({"poses": r.tree.poses.tolist(), "parents": r.tree.parents.tolist(),
                  "path": None if r.path is None else r.path.indices.tolist(), "checks": r.stats.collision_checks}))
"""


def _run(env_extra, *args):
    env = {**os.environ, **env_extra}
    out = subprocess.run(
        [sys.executable, "-c", _SCRIPT, *args], capture_output=True, text=True, env=env, check=True
    )
    return json.loads(out.stdout)


@pytest.mark.parametrize("map_name, set_name", [("maze_small", "CAR1"), ("maze_large", "TURTLE2")])
def test_no_jit_gives_bit_identical_trees(map_name, set_name):
    jit = _run({}, map_name, set_name, "1500")
    interpreted = _run({"NUMBA_DISABLE_JIT": "1"}, map_name, set_name, "1500")
    assert jit == interpreted  # floats compared exactly, through their shortest repr
    assert len(jit["poses"]) > 500


def test_warmup_compiles_once():
    warmup()
    assert warmup() == 0.0


def test_unwritable_cache_falls_back(tmp_path):
    """A cache folder that cannot be made: numba falls back to its own choice, the __pycache__
    beside the kernels, and planning goes on. The package is copied (file times kept, which
    numba's cache index checks) so that the fallback is this test's own folder, never the
    repository's, and that folder is given the session's compiled code, so nothing compiles."""
    package = tmp_path / "site" / "mprrt"
    shutil.copytree(Path(mprrt.__file__).parent, package, ignore=shutil.ignore_patterns("__pycache__"))
    fallback = package / "_core" / "__pycache__"
    for compiled in Path(os.environ["NUMBA_CACHE_DIR"]).glob("_core_*"):  # the session's kernels
        shutil.copytree(compiled, fallback, dirs_exist_ok=True)
    blocker = tmp_path / "file"
    blocker.write_text("")
    env = {"NUMBA_CACHE_DIR": str(blocker / "cache"), "PYTHONPATH": str(package.parent)}  # cannot exist
    where = "import mprrt._core as core\nprint(json.dumps([mprrt.__file__, [str(f) for f in core.cache_folders()]]))\n"
    out = subprocess.run(
        [sys.executable, "-c", _SCRIPT + where, "maze_small", "CAR1", "200"], capture_output=True, text=True,
        env={**os.environ, **env}, check=False,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    tree, (module, folders) = (json.loads(line) for line in out.stdout.splitlines())
    assert len(tree["poses"]) > 10
    assert module == str(package / "__init__.py") and folders == [str(fallback)]


def test_damaged_cache_is_rebuilt(tmp_path):
    # A copy of the session's cache, damaged: the shared one stays whole. One kernel the lattice
    # runs has its index and data overwritten; that kernel alone is compiled again.
    env = {"NUMBA_CACHE_DIR": str(private_cache(tmp_path / "cache"))}
    first = _run(env, "maze_small", "CAR1", "300", "lattice")
    files = sorted((tmp_path / "cache").rglob("*.nb[ci]"))
    damaged = [f for f in files if f.name.startswith("lattice.cell_insert-")]
    # The session filled the cache: the kernel's index, and a data file for each compiled version.
    assert sorted(f.suffix for f in damaged)[-1:] == [".nbi"] and len(damaged) >= 2
    for f in damaged:
        f.write_text("garbage\n")
    others = {f: (f.stat().st_mtime_ns, f.read_bytes()) for f in files if f not in damaged}
    full_env = {**os.environ, **env}
    proc = subprocess.run(
        [sys.executable, "-c", _SCRIPT, "maze_small", "CAR1", "300", "lattice"],
        capture_output=True,
        text=True,
        env=full_env,
    )
    assert proc.returncode == 0, proc.stderr
    assert "CacheWarning" in proc.stderr and f"deleted that kernel's {len(damaged)} files" in proc.stderr
    assert proc.stderr.count("CacheWarning") == 1
    assert json.loads(proc.stdout) == first  # and the answer is the same
    rebuilt = sorted((tmp_path / "cache").rglob("lattice.cell_insert-*.nb[ci]"))
    assert rebuilt and all(f.read_bytes() != b"garbage\n" for f in rebuilt)  # saved anew
    assert {f: (f.stat().st_mtime_ns, f.read_bytes()) for f in others} == others  # the rest untouched
    again = subprocess.run(  # and the next run loads the new cache without a word
        [sys.executable, "-c", _SCRIPT, "maze_small", "CAR1", "300", "lattice"],
        capture_output=True,
        text=True,
        env=full_env,
    )
    assert again.returncode == 0 and "CacheWarning" not in again.stderr
    assert json.loads(again.stdout) == first


def test_warmup_by_planner():
    warmup("lattice", "sst")
    assert warmup("sst") == 0.0 and warmup("lattice") == 0.0  # compiled once, then ready
    with pytest.raises(mprrt.InvalidInputError, match="no kernels for planner"):
        warmup("astar")
