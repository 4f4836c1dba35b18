"""Convert the paper's raw maze files to the package's YAML maps (run once; output is committed).

Usage: python scripts/convert_paper_mazes.py tests/data/paper src/mprrt/data/maps
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from mprrt.world import World, load_vertex_file, save_map

# From the paper's facts (FACTS.md beside its source): half-width, sampling region, start, goal.
MAZES = {
    "maze_small": (0.1, [-10.0, 10.0, -10.0, 10.0], [-8.0, -8.0, 0.0], [8.0, -8.0]),
    "maze_large": (0.01, [0.0, 30.0, 0.0, 30.0], [23.0, 27.5, math.pi / 2], [23.0, 3.5]),
}


def main(src: str, dst: str) -> None:
    for name, (half_width, bounds, start, goal) in MAZES.items():
        raw = load_vertex_file(Path(src) / f"{name}.txt", half_width)
        world = World(bounds, raw.walls, name=name, start=start, goal=goal)
        save_map(world, Path(dst) / f"{name}.yaml")
        print(f"wrote {name}: {len(raw.walls[0].points)} vertices")


if __name__ == "__main__":
    main(*sys.argv[1:3])
