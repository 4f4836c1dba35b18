"""Path quality against time: the lattice search, first-solution RRT, and the anytime planners.

For every paper maze and built-in set it measures
- the lattice search (Hybrid A*, default resolution): its cost, and its time (median of 3 runs,
  the cost-to-go bound rebuilt each time; the collision index is built once per map, as for
  every planner);
- the default `rrt`: the median cost of its first solution over the seeds;
- `sst` and `ao-rrt`: the median cost of the best path after each time budget, over the seeds,
  read off one run per seed of the largest budget (the cost trace records every improvement
  with its time, so the cost "after t seconds" is the last entry at or before t).

Every final path goes through `mprrt.validate`. The script prints markdown tables, and writes
`optimality.json` and `optimality.png` (median cost against time per configuration) to --out.

Usage: python benchmarks/optimality.py [--seeds 10] [--budgets 0.5,1,2,5] [--jobs 1]
                                       [--maps maze_small,maze_large] [--sets CAR1,...] [--out DIR]

With --jobs above 1 runs go in parallel processes; on a machine with fewer free cores than
jobs the anytime planners get less CPU per second and their costs at a budget suffer.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import mprrt
from mprrt.bench import PAPER_MAPS, PAPER_SETS
from mprrt.planning import CostTrace

ANYTIME = ("sst", "ao-rrt")


def _problem(map_name: str, set_name: str) -> mprrt.Problem:
    world = mprrt.load_map(map_name)
    return mprrt.Problem(world, mprrt.builtin_set(set_name), world.start, world.goal)


def _check(problem: mprrt.Problem, result) -> bool:
    """True when the result has no path, or its path passes the independent check."""
    if result.path is None:
        return True
    return mprrt.validate(result).ok


def run_lattice(map_name: str, set_name: str, repeats: int = 3) -> dict:
    problem = _problem(map_name, set_name)
    mprrt.warmup()
    problem.prepare(
        heuristic_cell=None
    )  # the collision index is shared by every planner: built before timing
    times, result = [], None
    for _ in range(repeats):
        problem.world.heuristics.clear()  # the cost-to-go bound is the lattice's own work: time it
        t0 = time.perf_counter()
        result = mprrt.plan(problem, "lattice")
        times.append(time.perf_counter() - t0)
    return {
        "cost": result.path.cost if result.path else None,
        "time_s": statistics.median(times),
        "expansions": result.stats.iterations,
        "valid": _check(problem, result),
    }


def run_seed(map_name: str, set_name: str, planner: str, seed: int, budget: float) -> dict:
    problem = _problem(map_name, set_name)
    mprrt.warmup()
    problem.prepare(heuristic_cell=None)  # the collision index only: the bound is the planner's work
    if planner == "rrt":
        result = mprrt.plan(problem, "rrt", seed=seed)
        trace = CostTrace(
            np.array([result.stats.time_s] if result.path else []),
            np.array([result.stats.iterations] if result.path else [], dtype=np.int64),
            np.array([result.path.cost] if result.path else []),
        )
    else:
        result = mprrt.plan(problem, planner, seed=seed, max_iterations=10**9, time_limit=budget)
        trace = result.trace
    return {"trace": trace.to_dict(), "valid": _check(problem, result), "iterations": result.stats.iterations}


def _median(values: list[float]) -> float:
    return float(statistics.median(values)) if values else math.inf


def summarise(raw: dict, budgets: list[float]) -> list[dict]:
    rows = []
    for (map_name, set_name), conf in raw.items():
        row = {"map": map_name, "set": set_name, "lattice": conf["lattice"]}
        first = [CostTrace(**_trace_arrays(r["trace"])).cost_at(math.inf) for r in conf["rrt"]]
        row["rrt_first"] = _median(first)
        row["rrt_found"] = sum(math.isfinite(c) for c in first)
        for planner in ANYTIME:
            traces = [CostTrace(**_trace_arrays(r["trace"])) for r in conf[planner]]
            row[planner] = {str(b): _median([t.cost_at(b) for t in traces]) for b in budgets}
            row[f"{planner}_iterations"] = _median([r["iterations"] for r in conf[planner]])
        row["valid"] = (
            all(r["valid"] for p in ("rrt", *ANYTIME) for r in conf[p]) and conf["lattice"]["valid"]
        )
        rows.append(row)
    return rows


def _trace_arrays(d: dict) -> dict:
    return {
        "times": np.array(d["time_s"], dtype=float),
        "iterations": np.array(d["iteration"], dtype=np.int64),
        "costs": np.array(d["cost"], dtype=float),
    }


def _fmt(c: float | None) -> str:
    return "-" if c is None or not math.isfinite(c) else f"{c:.2f}"


def tables(rows: list[dict], budgets: list[float], check_at: float) -> str:
    out = []
    for map_name in dict.fromkeys(r["map"] for r in rows):
        out.append(f"\n**{map_name}**\n")
        head = ["set", "lattice cost", "lattice ms", "rrt first"]
        for planner in ANYTIME:
            head += [f"{planner} {b:g} s" for b in budgets]
        head += [f"sst {check_at:g} s / lattice", f"sst {check_at:g} s / rrt first"]
        out.append("| " + " | ".join(head) + " |")
        out.append("|" + "---|" * len(head))
        for r in (r for r in rows if r["map"] == map_name):
            lat = r["lattice"]["cost"]
            cells = [r["set"], _fmt(lat), f"{1000 * r['lattice']['time_s']:.0f}", _fmt(r["rrt_first"])]
            for planner in ANYTIME:
                cells += [_fmt(r[planner][str(b)]) for b in budgets]
            sst = r["sst"][str(check_at)]
            ok = lat is not None and math.isfinite(sst)
            cells.append(f"{sst / lat:.3f}" if ok else "-")
            cells.append(
                f"{sst / r['rrt_first']:.3f}" if math.isfinite(sst) and math.isfinite(r["rrt_first"]) else "-"
            )
            out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def _median_trace(traces: list[CostTrace], grid: np.ndarray) -> CostTrace:
    """The median over seeds of the best cost at each time of ``grid``, as a trace of its drops."""
    med = np.array([statistics.median([t.cost_at(x) for t in traces]) for x in grid])
    keep = [k for k in range(len(grid)) if math.isfinite(med[k]) and (k == 0 or med[k] < med[k - 1])]
    return CostTrace(grid[keep], np.zeros(len(keep), dtype=np.int64), med[keep])


def plot(rows: list[dict], raw: dict, out: Path) -> Path:
    from matplotlib.figure import Figure

    from mprrt.viz import render_cost_traces

    n = len(rows)
    cols = min(4, n)
    nrows = math.ceil(n / cols)
    fig = Figure(figsize=(4.0 * cols, 3.0 * nrows))
    end = max(float(b) for b in rows[0]["sst"])
    grid = np.geomspace(1e-3, end, 200)
    for k, row in enumerate(rows):
        ax = fig.add_subplot(nrows, cols, k + 1)
        conf = raw[(row["map"], row["set"])]
        title = f"{row['map']} / {row['set']}"
        if row["lattice"]["cost"] is None and not math.isfinite(row["rrt_first"]):
            ax.text(0.5, 0.5, "no planner finds a path", ha="center", va="center", transform=ax.transAxes)
            ax.set(xticks=[], yticks=[], title=title)
            continue
        medians = {
            p: _median_trace([CostTrace(**_trace_arrays(r["trace"])) for r in conf[p]], grid) for p in ANYTIME
        }
        references = {}
        if row["lattice"]["cost"] is not None:
            references["lattice"] = row["lattice"]["cost"]
        if math.isfinite(row["rrt_first"]):
            references["rrt first"] = row["rrt_first"]
        render_cost_traces(medians, references=references, end_time=end, title=title, ax=ax)
        ax.tick_params(labelsize=7)
        ax.set_ylabel("median best cost" if k % cols == 0 else "")
    fig.tight_layout()
    fig.savefig(out, dpi=80, facecolor="white")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--budgets", default="0.5,1,2,5", help="seconds, comma-separated")
    ap.add_argument("--check-at", type=float, default=2.0, help="budget compared with the lattice cost")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--maps", default=",".join(PAPER_MAPS))
    ap.add_argument("--sets", default=",".join(PAPER_SETS))
    ap.add_argument("--out", default="results/optimality")
    args = ap.parse_args()
    budgets = [float(b) for b in args.budgets.split(",")]
    check_at = args.check_at if args.check_at in budgets else budgets[-1]
    configs = [(m, s) for m in args.maps.split(",") for s in args.sets.split(",")]
    mprrt.warmup()
    t0 = time.perf_counter()
    raw: dict = {c: {"lattice": None, "rrt": [], "sst": [], "ao-rrt": []} for c in configs}
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        lattice = {c: pool.submit(run_lattice, *c) for c in configs}
        runs = {
            (c, p, seed): pool.submit(run_seed, *c, p, seed, max(budgets))
            for c in configs
            for p in ("rrt", *ANYTIME)
            for seed in range(args.seeds)
        }
        for c, fut in lattice.items():
            raw[c]["lattice"] = fut.result()
        for (c, p, _seed), fut in runs.items():
            raw[c][p].append(fut.result())
    rows = summarise(raw, budgets)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    text = tables(rows, budgets, check_at)
    n_invalid = sum(not r["valid"] for r in rows)
    print(f"# optimality: {args.seeds} seeds, budgets {args.budgets} s, {args.jobs} job(s), "
          f"{time.perf_counter() - t0:.0f} s; configurations with an invalid path: {n_invalid}")  # fmt: skip
    print(text)
    report = {"seeds": args.seeds, "budgets": budgets, "jobs": args.jobs, "rows": rows,
              "raw": [{"map": m, "set": s, **v} for (m, s), v in raw.items()]}  # fmt: skip
    (out / "optimality.json").write_text(json.dumps(report, indent=1, default=float))
    (out / "optimality.md").write_text(text + "\n")
    print(f"\n-> {plot(rows, raw, out / 'optimality.png')}, {out / 'optimality.json'}")


if __name__ == "__main__":
    main()
