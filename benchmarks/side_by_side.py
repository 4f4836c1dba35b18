"""Microseconds per iteration of two mprrt source trees, measured side by side in one run.

Each round runs one process per tree, alternating, so that both see the same machine load; the
table keeps each tree's best over the rounds, and the ratio new / old. Use it to check that a
change to the core costs no speed, e.g. against a git worktree of the commit before it::

    git worktree add /tmp/old <commit>
    python benchmarks/side_by_side.py /tmp/old/src src --rounds 3

The measurements are maze_large with CAR1 and seed 0: ``rrt`` with ``keep_going`` at 10^4, 10^5
and 10^6 iterations, ``sst`` and ``ao-rrt`` at 10^5 iterations, ``lattice`` for 3000
expansions (each the best of several runs in its process).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

# The child: plan with whichever mprrt is first on sys.path, print {label: microseconds}.
_CHILD = r"""
import json, time
import mprrt
world = mprrt.load_map("maze_large")
problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
mprrt.warmup()
mprrt.plan(problem, seed=0, max_iterations=10)
cases = [
    ("rrt 10^4", "rrt", 10**4, 15, {"keep_going": True}),
    ("rrt 10^5", "rrt", 10**5, 7, {"keep_going": True}),
    ("rrt 10^6", "rrt", 10**6, 3, {"keep_going": True}),
    ("sst 10^5", "sst", 10**5, 3, {}),
    ("ao-rrt 10^5", "ao-rrt", 10**5, 3, {}),
    ("lattice 3000 expansions", "lattice", 3000, 5, {}),
]
out = {}
for label, planner, n, repeats, options in cases:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        mprrt.plan(problem, planner, seed=0, max_iterations=n, **options)
        best = min(best, time.perf_counter() - t0)
    out[label] = best / n * 1e6
print(json.dumps(out))
"""


def measure(src: Path) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": str(src)}
    done = subprocess.run([sys.executable, "-c", _CHILD], env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path, help="the old tree's src folder (the one holding mprrt/)")
    parser.add_argument("new", type=Path, help="the new tree's src folder")
    parser.add_argument("--rounds", type=int, default=3, help="processes per tree, alternating (default 3)")
    args = parser.parse_args()
    for src in (args.old, args.new):
        if not (src / "mprrt" / "__init__.py").is_file():
            parser.error(f"{src} holds no mprrt package")
    best: dict[str, dict[str, float]] = {"old": {}, "new": {}}
    for round_ in range(args.rounds):
        for which, src in (("old", args.old), ("new", args.new)):
            for label, us in measure(src).items():
                best[which][label] = min(us, best[which].get(label, float("inf")))
            print(f"round {round_ + 1}: {which} done", file=sys.stderr, flush=True)
    print(f"Best of {args.rounds} alternating processes per tree, µs per iteration (expansion).\n")
    print("| case | old | new | new / old |")
    print("|---|---|---|---|")
    for label, old in best["old"].items():
        new = best["new"][label]
        print(f"| {label} | {old:.3f} | {new:.3f} | {new / old:.3f} |")


if __name__ == "__main__":
    main()
