"""The optimising planners: sst, ao-rrt and lattice. Every path found goes through validate."""

import itertools
import math

import numpy as np
import pytest

import mprrt
from helpers import PAPER_SETS, plan_and_validate, problem_for, random_world
from mprrt.errors import InvalidInputError
from mprrt.pathfile import path_document
from mprrt.planning import DistanceHeuristic, HybridAStar, Status, Termination
from mprrt.primitives import MotionPrimitive, PrimitiveSet
from mprrt.se2 import compose
from mprrt.world import World
from naive import naive_cheapest_chain

ANYTIME = ["sst", "ao-rrt"]
OPTIMISING = [*ANYTIME, "lattice"]


def _check_tree(result):
    """Every tree edge is a whole primitive from its parent, and costs add up along it."""
    tree, pset = result.tree, result.primitives
    kids = np.flatnonzero(tree.parents >= 0)
    assert tree.parents[0] == -1 and np.all(tree.parents[kids] < len(tree))
    ends = compose(tree.poses[tree.parents[kids]], pset.ends[tree.primitives[kids]])
    assert np.allclose(ends[:, :2], tree.poses[kids, :2], atol=1e-9)
    assert np.allclose(np.cos(ends[:, 2] - tree.poses[kids, 2]), 1.0, atol=1e-9)
    assert np.allclose(tree.costs[kids], tree.costs[tree.parents[kids]] + pset.costs[tree.primitives[kids]])


@pytest.mark.parametrize("set_name", PAPER_SETS)
@pytest.mark.parametrize("map_name", ["maze_small", "maze_large"])
def test_lattice_solves_every_paper_configuration(map_name, set_name, request):
    problem = problem_for(request.getfixturevalue(map_name), set_name)
    # An expansion budget (the searches expand at most 96,375 states), not the default clock,
    # part of which building the cost-to-go bound of a large maze takes.
    result = plan_and_validate(problem, "lattice", max_iterations=1_000_000)
    if (map_name, set_name) == ("maze_large", "FIG1"):  # geometrically impossible (see test_planner)
        assert result.status is Status.NOT_FOUND and result.termination is Termination.EXHAUSTED
        return
    assert result.found
    _check_tree(result)
    # No path is cheaper than the cost-to-go bound at the start.
    assert DistanceHeuristic.of(problem).at(problem.start[None, :2])[0] <= result.path.cost + 1e-9


@pytest.mark.parametrize("planner", ANYTIME)
@pytest.mark.parametrize("set_name", ["CAR1", "CAR4", "TURTLE2", "TURTLE3"])
def test_anytime_planners_solve_paper_mazes_over_seeds(planner, set_name, maze_large):
    problem = problem_for(maze_large, set_name)
    # First paths come within 4,400 iterations (sst and ao-rrt, every set and seed here)
    results = [plan_and_validate(problem, planner, seed=s, max_iterations=20_000) for s in range(4)]
    assert sum(r.found for r in results) == 4
    for r in results:
        _check_tree(r)
        t = r.trace
        assert len(t) >= 1 and t.costs[-1] == pytest.approx(r.path.cost)
        assert (
            np.all(np.diff(t.costs) < 0)
            and np.all(np.diff(t.iterations) > 0)
            and np.all(np.diff(t.times) >= 0)
        )
        assert t.iterations[-1] <= r.stats.iterations


def test_sst_improves_on_rrt_and_approaches_the_lattice_cost(maze_small):
    problem = problem_for(maze_small, "CAR1")
    lattice = plan_and_validate(problem, "lattice").path.cost
    rrt = [plan_and_validate(problem, "rrt", seed=s).path.cost for s in range(5)]
    # By 50,000 iterations four seeds of five reach the lattice's cost and the fifth is 2.6% above.
    sst = [plan_and_validate(problem, "sst", seed=s, max_iterations=50_000).path.cost for s in range(5)]
    assert np.median(sst) < np.median(rrt)
    assert np.median(sst) <= 1.10 * lattice


def test_ao_rrt_improves_on_its_first_solution(maze_small):
    problem = problem_for(maze_small, "TURTLE2")
    results = [plan_and_validate(problem, "ao-rrt", seed=s, max_iterations=50_000) for s in range(4)]
    assert all(r.trace.costs[-1] < r.trace.costs[0] for r in results)


def _free_point(world, rng, clearance):
    while True:
        p = rng.uniform(1, 11, 2)
        if world.clearance(p[None])[0] >= clearance:
            return p


@pytest.mark.parametrize("planner", OPTIMISING)
def test_every_path_validates_on_random_worlds(planner):
    found = 0
    for seed in range(16):
        rng = np.random.default_rng(seed)
        world = random_world(rng)
        set_name = ["CAR1", "CAR2", "TURTLE1", "TURTLE3"][seed % 4]
        start = [*_free_point(world, rng, 0.6), rng.uniform(-np.pi, np.pi)]
        goal = _free_point(world, rng, 0.6)
        problem = mprrt.Problem(world, mprrt.builtin_set(set_name), start, goal, robot=mprrt.Robot.disc(0.3))
        result = plan_and_validate(problem, planner, seed=seed, max_iterations=20_000)
        _check_tree(result)
        found += result.found
        if result.found:
            bound = DistanceHeuristic.of(problem).at(result.path.nodes[:, :2])
            to_go = result.path.cost - np.concatenate(
                [[0], np.cumsum(result.path.primitive_set.costs[result.path.indices])]
            )
            assert np.all(bound <= to_go + 1e-9)  # admissible along the whole path
    assert found >= 10


def _aligned_world(rng):
    """Random square blocks on a 12 x 12 room, for lattice-aligned sets."""
    blocks = []
    for _ in range(6):
        x, y = rng.integers(1, 10, 2) + 0.5
        blocks.append([[x, y], [x + 1.0, y], [x + 1.0, y + 1.0], [x, y + 1.0]])
    return World([0, 12, 0, 12], [], blocks)


@pytest.mark.parametrize("seed", range(6))
def test_lattice_is_exact_on_a_lattice_aligned_set(seed):
    rng = np.random.default_rng(seed)
    world = _aligned_world(rng)
    pset = mprrt.builtin_set("TURTLE3") if seed % 2 else mprrt.turtle_set([0, 90, 180, -90], 0.5, name="grid")
    start = [float(rng.integers(1, 11)), float(rng.integers(1, 11)), float(rng.choice([0, np.pi / 2]))]
    goal = [float(rng.integers(1, 11)), float(rng.integers(1, 11))]
    problem = mprrt.Problem(world, pset, start, mprrt.Goal(goal, 0.3), robot=mprrt.Robot.disc(0.3))
    if problem.check()[0] is not None:
        pytest.skip("start or goal in a block")
    result = plan_and_validate(problem, "lattice", max_iterations=10**6)
    best = naive_cheapest_chain(problem)
    if math.isinf(best):
        assert result.status is Status.NOT_FOUND
    else:
        assert result.found and result.path.cost == pytest.approx(best, abs=1e-9)


def test_lattice_is_deterministic_and_ignores_the_seed(maze_small):
    problem = problem_for(maze_small, "CAR3")
    a, b = plan_and_validate(problem, "lattice", seed=1), plan_and_validate(problem, "lattice", seed=99)
    assert np.array_equal(a.tree.poses, b.tree.poses) and np.array_equal(a.path.indices, b.path.indices)


@pytest.mark.parametrize("planner", ANYTIME)
def test_same_seed_same_result_in_iterations(planner, maze_small):
    problem = problem_for(maze_small, "CAR2")
    a, b = (plan_and_validate(problem, planner, seed=7, max_iterations=20_000) for _ in range(2))
    c = plan_and_validate(problem, planner, seed=8, max_iterations=20_000)
    assert np.array_equal(a.tree.poses, b.tree.poses) and np.array_equal(a.trace.costs, b.trace.costs)
    assert not np.array_equal(a.tree.poses[: len(c.tree)], c.tree.poses[: len(a.tree)])


def test_lattice_heading_goal_is_met_exactly(maze_small):
    problem = problem_for(
        maze_small, "CAR1", goal=mprrt.Goal([8.0, -8.0], 0.5, yaw=math.pi / 2, yaw_tolerance=0.01)
    )
    for planner in OPTIMISING:  # sst's first path comes at 13,753 iterations, ao-rrt's at 9,625
        result = plan_and_validate(problem, planner, max_iterations=50_000)
        assert result.found
        assert abs(math.remainder(result.path.end[2] - math.pi / 2, 2 * math.pi)) <= 0.01


def test_sst_prunes_its_tree_and_refines_its_radii(maze_small):
    problem = problem_for(maze_small, "CAR1")
    result = plan_and_validate(problem, "sst", seed=0, max_iterations=200_000)
    # Pruning keeps far fewer nodes than an RRT adds (about one per iteration).
    assert len(result.tree) < result.stats.iterations / 4
    assert result.stats.details["epochs"] >= 2  # converged at least once and shrank its radii


def test_unreachable_goal_exhausts_every_optimising_planner():
    box = [[5, 5], [7, 5], [7, 7], [5, 7]]
    walls = [mprrt.Wall([box[i], box[(i + 1) % 4]], 0.05) for i in range(4)]
    problem = mprrt.Problem(
        World([0, 12, 0, 12], walls),
        mprrt.builtin_set("TURTLE3"),
        [2, 2, 0],
        [6, 6],
        robot=mprrt.Robot.disc(0.3),
    )
    for planner in OPTIMISING:
        result = plan_and_validate(problem, planner, max_iterations=10**6)
        assert result.status is Status.NOT_FOUND and result.termination is Termination.EXHAUSTED


@pytest.mark.parametrize("planner", OPTIMISING)
def test_start_in_collision_is_a_status(planner, maze_small):
    problem = mprrt.Problem(maze_small, mprrt.builtin_set("CAR1"), [-10, -10, 0], maze_small.goal)
    result = mprrt.plan(problem, planner)
    assert result.status is Status.INVALID_START and result.path is None


@pytest.mark.parametrize(
    ("planner", "options", "match"),
    [
        ("sst", {"delta_s": 0.0}, "witness radius"),
        ("sst", {"delta_bn": float("nan")}, "best-near radius"),
        ("sst", {"shrink": 1.5}, "shrink"),
        ("sst", {"cell_size": 0.1}, "has no option 'cell_size'"),
        ("ao-rrt", {"cost_weight": -1.0}, "cost weight"),
        ("ao-rrt", {"goal_bias": 1.0}, "goal bias"),
        ("sst", {"lattice_seed": "no"}, "lattice_seed"),
        ("ao-rrt", {"lattice_seed": 1}, "lattice_seed"),
        ("lattice", {"heading_bins": 0}, "heading bins"),
        ("lattice", {"cell_size": -0.2}, "cell size"),
        ("lattice", {"goal_bias": 0.1}, "its options are cell_size, heading_bins, heuristic_cell"),
        ("lattice", {"epsilon": 0.5}, "epsilon must be a finite number of at least 1"),
        ("lattice", {"epsilon": float("nan")}, "epsilon"),
    ],
)
def test_bad_options_name_the_option(planner, options, match, maze_small):
    with pytest.raises(InvalidInputError, match=match):
        mprrt.plan(problem_for(maze_small, "CAR1"), planner, **options)


def test_lattice_refuses_a_grid_too_fine_to_allocate(maze_large):
    with pytest.raises(InvalidInputError, match="too fine"):
        HybridAStar(cell_size=1e-6).solve(problem_for(maze_large, "CAR1"), max_iterations=10)


def test_in_place_turn_sets_have_a_heuristic():
    spin = PrimitiveSet([MotionPrimitive.turn_then_straight("spin", math.pi / 2, 0.0, cost=0.5),
                         MotionPrimitive.turn_then_straight("go", 0.0, 1.0)], "spin")  # fmt: skip
    world = World([0, 10, 0, 10])
    problem = mprrt.Problem(world, spin, [2, 2, 0], [8, 2], robot=mprrt.Robot.disc(0.3))
    result = plan_and_validate(problem, "lattice")
    assert result.found and result.path.cost == pytest.approx(6.0)


@pytest.mark.parametrize("world_name", ["maze_small", "maze_large"])
def test_anytime_lattice_ends_at_the_plain_lattice_optimum(world_name, request):
    """ARA* (``epsilon=3``): a first path within 3 of the optimum, costs that only fall, then
    the plain search's optimum, proven (epsilon 1) with the budget to spare. TURTLE3 is
    lattice-aligned at the default cell, so nothing is pruned and both are the true optimum."""
    problem = problem_for(request.getfixturevalue(world_name), "TURTLE3")
    plain = plan_and_validate(problem, "lattice")
    anytime = plan_and_validate(problem, "lattice", epsilon=3.0, max_iterations=1_000_000)  # uses 1,343
    assert plain.found and anytime.found and anytime.termination is Termination.CONVERGED
    trace, details = anytime.trace, anytime.stats.details
    assert len(trace) >= 1 and np.all(np.diff(trace.costs) < 0)
    assert trace.costs[0] <= 3.0 * plain.path.cost + 1e-9
    assert anytime.path.cost == pytest.approx(plain.path.cost, rel=1e-9)
    assert details["epsilon"] == 1.0 and details["optimal_s"] <= anytime.stats.time_s
    eps = [r["epsilon"] for r in details["rounds"]]
    assert eps[0] == 3.0 and eps[-1] == 1.0 and all(a > b for a, b in itertools.pairwise(eps))
    # Every round's proven bound holds: its path is within that factor of the optimum.
    assert all(1.0 <= r["bound"] <= r["epsilon"] for r in details["rounds"])
    assert details["pruned"] == 0 and plain.stats.details["epsilon"] == 1.0


def test_anytime_lattice_is_deterministic_and_records_its_epsilon(maze_small):
    problem = problem_for(maze_small, "CAR1")
    a = plan_and_validate(problem, "lattice", epsilon=2.0, max_iterations=200_000)
    b = plan_and_validate(problem_for(maze_small, "CAR1"), "lattice", epsilon=2.0, max_iterations=200_000)
    assert a.found and np.array_equal(a.path.nodes, b.path.nodes)
    assert np.array_equal(a.trace.costs, b.trace.costs)
    doc = path_document(a)
    assert doc["stats"]["epsilon"] == a.stats.details["epsilon"] >= 1.0


@pytest.mark.parametrize("epsilon", [1.0, 3.0])
def test_lattice_asks_the_bound_only_as_far_as_its_search_goes(epsilon):
    """Motions along a solid block end inside it, in cells the search from the goal never
    reaches. The lattice checks such a motion before asking the bound there, so the bound is
    not run to its end: it settles a small part of the corners that reach the goal."""
    block = [[8.0, 5.0], [30.0, 5.0], [30.0, 35.0], [8.0, 35.0]]
    world = World([0, 40, 0, 40], [], [block])
    goal = mprrt.Goal([6.5, 30.0], 0.5)
    problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), [6.5, 20.0, math.pi / 2], goal)
    result = plan_and_validate(problem, "lattice", epsilon=epsilon)
    assert result.found
    bound = DistanceHeuristic.of(problem)
    asked = bound.settled
    reaching = bound.complete().settled
    assert asked < 0.3 * reaching


@pytest.mark.parametrize("planner", ["sst", "ao-rrt"])
def test_a_lattice_seed_starts_the_tree_at_a_near_optimal_path(planner, maze_large):
    """``lattice_seed``: the anytime lattice's first path goes into the tree as nodes, its cost
    is the trace's first point (within 3 of the lattice optimum, and in practice within a few
    per cent), and the planner only improves on it; over seeds, with an iteration budget."""
    problem = problem_for(maze_large, "CAR1")
    best = plan_and_validate(problem, "lattice").path.cost
    for seed in range(3):
        result = plan_and_validate(problem, planner, seed=seed, max_iterations=5000, lattice_seed=True)
        info = result.stats.details["seed"]
        assert result.found and info["found"] and info["planner"] == "lattice" and info["epsilon"] == 3.0
        trace = result.trace
        assert trace.costs[0] == pytest.approx(info["cost"], rel=1e-12) and trace.iterations[0] == 0
        assert info["cost"] <= 3.0 * best and info["cost"] <= info["bound"] * best * (1 + 1e-9)
        assert np.all(np.diff(trace.costs) < 0) and result.path.cost <= info["cost"] * (1 + 1e-12)
        assert result.path.cost <= 1.1 * best


@pytest.mark.parametrize("planner", ["sst", "ao-rrt"])
def test_a_lattice_seed_is_deterministic_and_works_from_a_free_start_heading(planner, maze_small):
    problem = mprrt.Problem(maze_small, mprrt.builtin_set("CAR1"), maze_small.start[:2], maze_small.goal)
    runs = [
        plan_and_validate(problem, planner, seed=4, max_iterations=5000, lattice_seed=True) for _ in range(2)
    ]
    assert all(r.found and r.stats.details["seed"]["found"] for r in runs)
    assert np.array_equal(runs[0].path.nodes, runs[1].path.nodes)
    assert np.array_equal(runs[0].trace.costs, runs[1].trace.costs)


def test_a_lattice_seed_that_finds_nothing_leaves_the_planner_to_its_own_search():
    box = [[5, 5], [7, 5], [7, 7], [5, 7]]
    walls = [mprrt.Wall([box[i], box[(i + 1) % 4]], 0.05) for i in range(4)]
    problem = mprrt.Problem(World([0, 12, 0, 12], walls), mprrt.builtin_set("TURTLE3"), [2, 2, 0], [6, 6],
                            robot=mprrt.Robot.disc(0.3))  # fmt: skip
    for planner in ("sst", "ao-rrt"):
        result = plan_and_validate(problem, planner, max_iterations=10**6, lattice_seed=True)
        assert result.status is Status.NOT_FOUND and result.termination is Termination.EXHAUSTED
        assert result.stats.details["seed"]["found"] is False and len(result.trace) == 0


def test_a_map_too_large_for_the_lattice_leaves_sst_unseeded(maze_small, monkeypatch):
    import mprrt.planning.lattice as lattice_module

    mprrt.warmup("sst", "lattice")  # compiling plans a small lattice problem of its own
    monkeypatch.setattr(lattice_module, "_MAX_CELLS", 10)
    result = plan_and_validate(problem_for(maze_small, "CAR1"), "sst", max_iterations=3000, lattice_seed=True)
    info = result.stats.details["seed"]
    assert info["found"] is False and "too fine" in info["error"]
    assert "the lattice found no seed path" in result.summary()
