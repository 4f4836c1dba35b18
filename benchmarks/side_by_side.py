"""Two mprrt source trees timed side by side in one run: planning, collision indexes, animations.

Each round runs one process per tree, alternating, so that both see the same machine load; the
table keeps each tree's best over the rounds, and the ratio new / old. Use it to check that a
change costs no speed, e.g. against a git worktree of the commit before it::

    git worktree add /tmp/old <commit>
    python benchmarks/side_by_side.py /tmp/old/src src --rounds 3
    python benchmarks/side_by_side.py /tmp/old/src src --cases index

``--cases planning`` (the default): microseconds per iteration on maze_large with CAR1 and seed
0, ``rrt`` with ``keep_going`` at 10^4, 10^5 and 10^6 iterations, ``sst`` and ``ao-rrt`` at
10^5 iterations, ``lattice`` for 3000 expansions (each the best of several runs in its
process). ``--cases index``: milliseconds to build one collision index of maze_large at three
margins and of the depot (an occupancy grid), and a 1.2 x 0.6 m rectangle's five. ``--cases
animation``: milliseconds per frame of the robot GIF and the growth GIF of a TURTLE3 plan on
maze_small, with their default settings, encoding included.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

# Each child times with whichever mprrt is first on sys.path and prints {label: figure}.
_PLANNING = r"""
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

_INDEX = r"""
import json, sys, time
import mprrt
from mprrt.world.index import build_index
maze, depot = mprrt.load_map("maze_large"), mprrt.load_map(sys.argv[1])
rect = mprrt.Robot.polygon([[-0.6, -0.3], [0.6, -0.3], [0.6, 0.3], [-0.6, 0.3]])

def footprint():  # a new world each time: its index cache would answer the second call
    world = mprrt.load_map("maze_large")
    mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal, robot=rect).checker.body

cases = [(f"maze_large, margin {m}", lambda m=m: build_index(maze, m)) for m in (0.05, 0.3, 0.55)]
cases += [("depot, margin 0.3", lambda: build_index(depot, 0.3)), ("maze_large, a rectangle's 5", footprint)]
out = {}
for label, build in cases:
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        build()
        best = min(best, time.perf_counter() - t0)
    out[label] = best * 1e3
print(json.dumps(out))
"""

_ANIMATION = r"""
import json, sys, tempfile, time
from pathlib import Path
import mprrt
from mprrt.viz import animate_growth, animate_path
from PIL import Image
world = mprrt.load_map("maze_small")
result = mprrt.plan(mprrt.Problem(world, mprrt.builtin_set("TURTLE3"), world.start, world.goal), seed=0)
out = {}
with tempfile.TemporaryDirectory() as folder:
    for label, draw in (("robot GIF", animate_path), ("growth GIF", animate_growth)):
        best = float("inf")
        for k in range(3):
            gif = Path(folder) / f"{k}.gif"
            t0 = time.perf_counter()
            draw(result, gif)
            best = min(best, time.perf_counter() - t0)
        with Image.open(gif) as img:
            out[label] = best / img.n_frames * 1e3
print(json.dumps(out))
"""

ROOT = Path(__file__).resolve().parents[1]
CASES = {
    "planning": (_PLANNING, [], "µs per iteration (expansion)"),
    "index": (_INDEX, [str(ROOT / "tests" / "data" / "maps" / "depot.yaml")], "ms per build"),
    "animation": (_ANIMATION, [], "ms per frame, encoding included"),
}


def measure(src: Path, cases: str = "planning") -> dict[str, float]:
    child, argv, _ = CASES[cases]
    env = {**os.environ, "PYTHONPATH": str(src)}
    done = subprocess.run(
        [sys.executable, "-c", child, *argv], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path, help="the old tree's src folder (the one holding mprrt/)")
    parser.add_argument("new", type=Path, help="the new tree's src folder")
    parser.add_argument("--rounds", type=int, default=3, help="processes per tree, alternating (default 3)")
    parser.add_argument(
        "--cases", choices=sorted(CASES), default="planning", help="what to time (default planning)"
    )
    args = parser.parse_args()
    for src in (args.old, args.new):
        if not (src / "mprrt" / "__init__.py").is_file():
            parser.error(f"{src} holds no mprrt package")
    best: dict[str, dict[str, float]] = {"old": {}, "new": {}}
    for round_ in range(args.rounds):
        for which, src in (("old", args.old), ("new", args.new)):
            for label, figure in measure(src, args.cases).items():
                best[which][label] = min(figure, best[which].get(label, float("inf")))
            print(f"round {round_ + 1}: {which} done", file=sys.stderr, flush=True)
    print(f"Best of {args.rounds} alternating processes per tree, {CASES[args.cases][2]}.\n")
    print("| case | old | new | new / old |")
    print("|---|---|---|---|")
    for label, old in best["old"].items():
        new = best["new"][label]
        print(f"| {label} | {old:.3f} | {new:.3f} | {new / old:.3f} |")


if __name__ == "__main__":
    main()
