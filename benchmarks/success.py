"""Success rate of `mprrt plan` with its defaults on every paper maze and built-in set.

Each run goes through the command line exactly as a user types it, writes its path file, and
that file is then checked independently of the planner: `validate_document` (chain of the
declared primitives, clearance along the continuous motion, goal reached) plus a comparison of
the file's primitives with the paper's parameters.

Usage: python benchmarks/success.py [--seeds 10] [--planner rrt|rrt-faithful] [--figures DIR]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import statistics
import tempfile
import time
from pathlib import Path

from mprrt import BUILTIN_SETS, builtin_set, load_map
from mprrt.cli import main
from mprrt.validate import validate_document

MAPS = ["maze_small", "maze_large"]


def paper_parameters_match(doc: dict, set_name: str) -> bool:
    """True when the file's primitives are the built-in (paper) set's, field by field."""
    want = builtin_set(set_name)
    got = doc["primitive_set"]["primitives"]
    if doc["primitive_set"]["name"] != set_name or len(got) != len(want):
        return False
    for entry, prim in zip(got, want, strict=True):
        for key, value in prim.describe().items():
            other = entry.get(key)
            if isinstance(value, float):
                if other is None or not math.isclose(other, value, rel_tol=1e-12, abs_tol=1e-12):
                    return False
            elif other != value:
                return False
    return True


def run(seeds: int, figures: Path | None, planner: str = "rrt") -> list[dict]:
    rows = []
    for map_name in MAPS:
        world = load_map(map_name)
        for set_name in BUILTIN_SETS:
            found = valid = 0
            costs, iters, times, clearances = [], [], [], []
            for seed in range(seeds):
                with tempfile.TemporaryDirectory() as tmp:
                    out = Path(tmp)
                    argv = ["plan", "--map", map_name, "--primitives", set_name, "--seed", str(seed)]
                    argv += ["--planner", planner, "--out", str(out)]
                    keep_figure = figures is not None and seed == 0
                    if not keep_figure:
                        argv.append("--no-figure")
                    t0 = time.perf_counter()
                    with contextlib.redirect_stdout(io.StringIO()):
                        code = main(argv)
                    times.append(time.perf_counter() - t0)
                    doc = json.loads((out / "path.json").read_text())
                    iters.append(doc["stats"]["iterations"])
                    if keep_figure:
                        figures.mkdir(parents=True, exist_ok=True)
                        (out / "plan.png").replace(figures / f"{map_name}_{set_name}.png")
                if code == 0:
                    found += 1
                    report = validate_document(doc, world)
                    if report.ok and paper_parameters_match(doc, set_name):
                        valid += 1
                        clearances.append(report.min_clearance)
                    costs.append(doc["cost"])
            rows.append(
                {
                    "map": map_name,
                    "set": set_name,
                    "found": found,
                    "valid": valid,
                    "runs": seeds,
                    "median_cost": statistics.median(costs) if costs else float("nan"),
                    "median_iterations": statistics.median(iters),
                    "median_time_s": statistics.median(times),
                    "min_clearance": min(clearances) if clearances else float("nan"),
                }
            )
            print(format_row(rows[-1]), flush=True)
    return rows


HEADER = "| map | set | found | valid | median cost | median iterations | median time (s) | min clearance |"


def format_row(r: dict) -> str:
    return (
        f"| {r['map']} | {r['set']} | {r['found']}/{r['runs']} | {r['valid']}/{r['found']} | "
        f"{r['median_cost']:.2f} | {r['median_iterations']:.0f} | {r['median_time_s']:.3f} | "
        f"{r['min_clearance']:.3f} |"
    )


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--planner", default="rrt", choices=["rrt", "rrt-faithful"])
    ap.add_argument("--figures", type=Path, help="keep seed 0's figure of each configuration here")
    args = ap.parse_args()
    print(HEADER)
    print("|" + "---|" * 8)
    run(args.seeds, args.figures, args.planner)
