"""Record (or check) the trees the planners grow for a fixed set of (map, set, planner, seed) cases.

The fixture ``tests/data/trees.json`` holds, per case, SHA-256 digests of the tree's arrays and
of the path's primitive chain, with the node and iteration counts. ``tests/test_trees.py``
asserts that today's code grows the same trees, bit for bit: a refactor must not change a
single node.

Usage: python scripts/record_trees.py [--check] [--out tests/data/trees.json]

Record only on purpose (after a change that is meant to change the trees), and say so in the
commit.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

import mprrt
from mprrt.world import Wall, World

FIXTURE = Path(__file__).resolve().parents[1] / "tests" / "data" / "trees.json"

#: name -> (map, primitive set, planner, seed, max_iterations, options); map "mixed" is a small
#: world with walls and polygons (every kind of obstacle), a robot of radius 0.2 and a goal
#: with a heading.
CASES: dict[str, tuple] = {
    "rrt-small-car1-s0": ("maze_small", "CAR1", "rrt", 0, 20_000, {}),
    "rrt-small-car1-s1": ("maze_small", "CAR1", "rrt", 1, 20_000, {}),
    "rrt-keep-going-small-turtle1": ("maze_small", "TURTLE1", "rrt", 2, 3_000, {"keep_going": True}),
    "rrt-faithful-large-turtle2": ("maze_large", "TURTLE2", "rrt-faithful", 3, 6_000, {}),
    "sst-small-car2": ("maze_small", "CAR2", "sst", 0, 20_000, {}),
    "sst-mixed-car1": ("mixed", "CAR1", "sst", 4, 8_000, {}),
    "ao-rrt-large-car1": ("maze_large", "CAR1", "ao-rrt", 1, 20_000, {}),
    "ao-rrt-mixed-turtle3": ("mixed", "TURTLE3", "ao-rrt", 5, 8_000, {}),
    "lattice-small-car3": ("maze_small", "CAR3", "lattice", 0, 200_000, {}),
    "lattice-mixed-fig1": ("mixed", "FIG1", "lattice", 0, 200_000, {"cell_size": 0.25}),
    "rrt-mixed-car4": ("mixed", "CAR4", "rrt", 6, 20_000, {}),
    "rrt-mixed-car1": ("mixed", "CAR1", "rrt", 7, 20_000, {}),
    "ao-rrt-mixed-car2": ("mixed", "CAR2", "ao-rrt", 8, 8_000, {}),
}


def mixed_world() -> World:
    walls = [Wall([[4, 0], [4, 5]], 0.1), Wall([[8, 12], [8, 6], [10, 6]], 0.05)]
    polygons = [[[5.5, 7], [7, 7.5], [6, 9]], [[1, 8], [3, 8], [3, 9.5], [1, 9.5]]]
    return World([0, 12, 0, 12], walls, polygons)


def problem_for(map_name: str, set_name: str) -> mprrt.Problem:
    pset = mprrt.builtin_set(set_name)
    if map_name == "mixed":
        goal = mprrt.Goal([10.5, 10.5], tolerance=0.6, yaw=np.pi / 2, yaw_tolerance=0.5)
        return mprrt.Problem(mixed_world(), pset, [1, 1, 0], goal, robot=mprrt.Robot.disc(0.2))
    world = mprrt.load_map(map_name)
    return mprrt.Problem(world, pset, world.start, world.goal)


def digest(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def plan_case(name: str) -> mprrt.PlanResult:
    """Plan the case called ``name``."""
    map_name, set_name, planner, seed, iterations, options = CASES[name]
    options = dict(options)
    keep_going = options.pop("keep_going", False)
    problem = problem_for(map_name, set_name)
    return mprrt.plan(
        problem, planner, max_iterations=iterations, seed=seed, keep_going=keep_going, **options
    )


def record(name: str) -> dict:
    """The fixture entry of the case called ``name``."""
    return entry_of(plan_case(name))


def entry_of(result: mprrt.PlanResult) -> dict:
    """The fixture entry of a result: counts, and digests of its tree and path."""
    tree = result.tree
    entry = {
        "status": str(result.status),
        "termination": str(result.termination),
        "nodes": len(tree),
        "iterations": result.stats.iterations,
        "collision_checks": result.stats.collision_checks,
        "tree": digest(
            tree.poses, tree.parents.astype(np.int64), tree.primitives.astype(np.int64), tree.costs
        ),
        "path": None,
        "cost": None,
    }
    if result.path is not None:
        entry["path"] = digest(result.path.indices.astype(np.int64), result.path.nodes)
        entry["cost"] = float(result.path.cost)
    return entry


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare with the fixture instead of writing it")
    parser.add_argument("--out", type=Path, default=FIXTURE)
    args = parser.parse_args(argv)
    entries = {name: record(name) for name in CASES}
    if args.check:
        old = json.loads(args.out.read_text())
        bad = [name for name in CASES if old.get(name) != entries[name]]
        for name in bad:
            print(f"{name}: recorded {old.get(name)}\n{'':>{len(name)}}  now {entries[name]}")
        print("same trees" if not bad else f"{len(bad)} of {len(CASES)} cases differ")
        return 1 if bad else 0
    args.out.write_text(json.dumps(entries, indent=1, sort_keys=True) + "\n")
    print(f"wrote {len(entries)} cases to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
