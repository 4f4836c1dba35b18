"""How long figures and animations of occupancy-grid maps take, from 1000 x 1000 cells up.

A grid is drawn as one image, any-pooled down to the pixels it gets (see
:func:`mprrt.viz.draw_world`), so drawing costs about one pass over the cells, whatever the
figure. This prints what that costs; the tests check what is drawn, never how fast.

Usage::

    python benchmarks/figures_grid.py                        # 1000^2, 2000^2 and 4000^2 cells
    python benchmarks/figures_grid.py --sizes 4000,8000 --repeats 3

Prints Markdown: per grid side, the best of ``--repeats`` calls (after one untimed call, for
imports) of ``plot_map`` (a 7 x 7 in PNG at 120 dpi, the default), of the first frame of a path
animation (building the scene and drawing its static background, the world included: 6 x 6 in
at 100 dpi), of each further frame, and of a whole 25-frame GIF of a hand-made path.
"""

from __future__ import annotations

import argparse
import platform
import tempfile
from pathlib import Path as FilePath

import numpy as np

import mprrt
from mprrt import viz
from mprrt.planning.result import Path
from mprrt.world.occupancy import OccupancyGrid
from timing import best_of

SIZES = [1000, 2000, 4000]
#: Side of the map in metres, whatever the number of cells: finer grids of the same building.
SIDE_M = 200.0
#: The target the issue set: a figure of a 4000 x 4000 grid well under this.
TARGET_S = 2.0


def grid_world(n: int, seed: int = 0) -> mprrt.World:
    """An ``n`` x ``n`` grid of ``SIDE_M`` metres: random blocks, and walls one to three cells thick."""
    rng = np.random.default_rng(seed)
    cells = np.zeros((n, n), dtype=bool)
    for _ in range(300):
        y, x = rng.integers(0, n, 2)
        h, w = rng.integers(n // 200 + 1, n // 25 + 2, 2)
        cells[y : y + h, x : x + w] = True
    for _ in range(40):
        at, lo = rng.integers(0, n, 2)
        length, thick = int(rng.integers(n // 10, n // 2)), int(rng.integers(1, 4))
        if rng.random() < 0.5:
            cells[at : at + thick, lo : lo + length] = True
        else:
            cells[lo : lo + length, at : at + thick] = True
    cells[: n // 10, : n // 2] = False  # a clear strip for the path along the bottom
    grid = OccupancyGrid(cells, SIDE_M / n, [0.0, 0.0])
    return mprrt.World(None, grid=grid, name=f"grid{n}", start=[5.0, 5.0, 0.0], goal=[90.0, 8.0])


def measure(n: int, repeats: int, out: FilePath) -> dict:
    world = grid_world(n)
    pset = mprrt.builtin_set("CAR1")
    problem = mprrt.Problem(world, pset, world.start, world.goal, mprrt.Robot.disc(0.5))
    path = Path.from_indices(world.start, pset, [0] * 12)
    planned = mprrt.PlanResult.from_path(path, problem)

    def frames(k: int):
        return viz.render_path_animation(planned, max_frames=k)

    first = best_of(repeats, lambda: frames(2))
    more = best_of(repeats, lambda: frames(50))
    return {
        "n": n,
        "occupied": float(world.grid.occupied.mean()),
        "plot_map": best_of(repeats, lambda: viz.plot_map(world, out / "map.png")),
        "plot_map_hi": best_of(repeats, lambda: viz.plot_map(world, out / "map.png", dpi=300)),
        # Two frames: the scene with its background, and one more; the second costs a blit.
        "first_frame": first,
        "per_frame": (more - first) / 48,
        "gif": best_of(repeats, lambda: viz.animate_path(planned, out / "a.gif", max_frames=25)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default=",".join(map(str, SIZES)), help="comma-separated grid sides")
    parser.add_argument("--repeats", type=int, default=3, help="timed calls each (default 3)")
    args = parser.parse_args()
    print(
        f"Grid-map figures on {platform.processor() or platform.machine()}, "
        f"Python {platform.python_version()} (best of {args.repeats} calls, seconds)\n"
    )
    print(
        "| cells | occupied | `plot_map` 840 px | `plot_map` 2100 px | animation: first frame "
        f"| each further frame | 25-frame GIF | map under {TARGET_S:g} s |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for n in (int(s) for s in args.sizes.split(",")):
            row = measure(n, args.repeats, FilePath(tmp))
            print(
                f"| {n} x {n} | {row['occupied']:.1%} | {row['plot_map']:.3f} | {row['plot_map_hi']:.3f} | "
                f"{row['first_frame']:.3f} | {row['per_frame']:.4f} | {row['gif']:.3f} | "
                f"{'yes' if row['plot_map'] < TARGET_S else 'no'} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
