"""The sweep report (REPORT.md and its figures) from run records: the numbers, the tables, the files."""

from __future__ import annotations

import json
import math
import os
import random
import struct
import subprocess
import sys

import pytest

from mprrt.bench.config import config_from_dict, spec_key
from mprrt.bench.report import (
    FIGURE_DPI,
    FIGURE_SIZE,
    cost_at,
    default_times,
    first_path_time,
    outcome,
    quantile,
    safe_name,
    summarise,
    write_report,
)
from mprrt.bench.store import read_runs
from mprrt.errors import InvalidInputError

WIDTH, HEIGHT = (round(FIGURE_SIZE[0] * FIGURE_DPI), round(FIGURE_SIZE[1] * FIGURE_DPI))


def record(seed=0, *, planner="rrt", label=None, experiment="maze_small/CAR1", problem="maze_small",
           status="found", valid=True, cost=10.0, time_s=0.1, first=None, trace=None, time_limit=1.0,
           max_iterations=None, iterations=100, anytime=None, error=None, host="h1",
           finished="2026-01-01T00:00:00", problems=()):  # fmt: skip
    """A record shaped as :func:`mprrt.bench.runner.run_spec` writes one; ``trace`` is [(t, cost), ...]."""
    found = status == "found"
    spec = {
        "experiment": experiment, "problem": problem,
        "map": {"label": experiment.split("/")[0], "source": experiment.split("/")[0]},
        "primitives": {"label": experiment.split("/")[1]},
        "planner": {"label": label or planner, "name": planner, "options": {}, "keep_going": False},
        "budget": {"time_limit": time_limit, "max_iterations": max_iterations}, "seed": seed,
    }  # fmt: skip
    if anytime is None:
        anytime = trace is not None
    # As the runner records it: the first improvement's time, or the time a one-shot run returned.
    first_time = None if not found else first if first is not None else trace[0][0] if trace else time_s
    return {
        "key": spec_key(spec), "format": "mprrt-bench-run/1", "spec": spec, "status": status,
        "termination": None, "found": found, "valid": valid if found else None,
        "problems": list(problems), "cost": cost if found else None, "length": None, "segments": None,
        "min_clearance": None, "iterations": iterations, "nodes": None, "anytime": anytime,
        "trace": None if trace is None else {"iteration": list(range(len(trace))),
                                             "cost": [c for _, c in trace]},
        "error": error, "path_file": None,
        "timing": {
            "time_s": time_s, "first_time_s": first_time,
            "trace_time_s": None if trace is None else [t for t, _ in trace], "prepare_s": 0.0,
            "wall_s": time_s, "overran": False, "host": host, "pid": 1, "finished": finished,
        },
    }  # fmt: skip


def png_size(path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def the(summaries, experiment, label):
    exp = next(e for e in summaries if e.experiment == experiment)
    return next(p for p in exp.planners if p.label == label)


# --- single runs --------------------------------------------------------------------------------


def test_outcome_of_each_kind_of_run():
    assert outcome(record()) == "success"
    assert outcome(record(valid=False)) == "invalid"
    assert outcome(record(status="not_found")) == "no_path"
    assert outcome(record(status="invalid_start")) == "no_path"
    for status in ("error", "timeout", "crashed"):
        assert outcome(record(status=status)) == "failed"
    assert first_path_time(record(time_s=0.5, first=0.2)) == 0.2
    assert first_path_time(record(valid=False)) == math.inf
    assert first_path_time(record(status="error")) == math.inf


def test_cost_at_follows_the_trace_then_the_final_cost():
    r = record(planner="sst", trace=[(0.1, 50.0), (0.3, 40.0), (0.6, 35.0)], time_s=1.0, first=0.1, cost=34.9)
    got = [cost_at(r, t) for t in (0.05, 0.1, 0.29, 0.3, 0.99, 1.0, 5.0)]
    assert got == [None, 50.0, 50.0, 40.0, 35.0, 34.9, 34.9]
    # A one-shot run's path counts from the time it returned.
    one = record(time_s=0.2, cost=30.0)
    assert [cost_at(one, t) for t in (0.1, 0.2, 1.0)] == [None, 30.0, 30.0]
    # An anytime run whose trace is missing (or broken): its final cost, once it stopped.
    lost = record(planner="sst", time_s=0.5, first=0.1, cost=33.0, anytime=True)
    assert [cost_at(lost, t) for t in (0.2, 0.5)] == [None, 33.0]
    broken = record(planner="sst", trace=[(0.1, 50.0)], time_s=0.5, first=0.1, cost=33.0)
    broken["timing"]["trace_time_s"] = [0.1, 0.2]
    assert [cost_at(broken, t) for t in (0.2, 0.5)] == [None, 33.0]
    # No valid path, no cost at any time.
    assert cost_at(record(valid=False, cost=5.0), 10.0) is None
    assert cost_at(record(status="timeout"), 10.0) is None


def test_quantile_methods():
    assert quantile([4.0, 1.0, 3.0, 2.0], 0.5) == 2.5
    assert quantile([1.0, 2.0, 3.0, 5.0], 0.75) == pytest.approx(3.5)
    assert quantile([1.0, 2.0, math.inf], 0.25) == 1.5
    assert quantile([1.0, 2.0, math.inf], 0.75) == math.inf
    assert quantile([7.0], 0.25) == 7.0 and quantile([], 0.5) is None
    inv = [quantile([0.4, 0.1, math.inf, 0.2], q, method="inverted_cdf") for q in (0.25, 0.5, 0.75, 1.0)]
    assert inv == [0.1, 0.2, 0.4, math.inf]
    with pytest.raises(ValueError):
        quantile([1.0], 0.5, method="nearest-ish")


def test_default_times():
    assert default_times([record(time_limit=2.0), record(time_limit=0.5, planner="sst")]) == [0.2, 1.0, 2.0]
    # Iterations only: quartiles and the largest of the runs' times, rounded up.
    runs = [
        record(seed=s, time_limit=None, max_iterations=100, time_s=t)
        for s, t in enumerate([0.01, 0.02, 0.03, 0.04])
    ]
    assert default_times(runs) == [0.0175, 0.025, 0.04]
    assert default_times([record(time_limit=None, max_iterations=10, status="error", time_s=None)]) == []
    assert default_times([]) == []


# --- summaries ----------------------------------------------------------------------------------


def sweep_records():
    """rrt: 3 of 4 succeed; sst: a success (an improving trace), an invalid path, an error, a timeout."""
    rrt = [
        record(0, time_s=0.1, cost=10.0, iterations=100),
        record(1, time_s=0.4, cost=40.0, iterations=400),
        record(2, time_s=0.2, cost=20.0, iterations=200),
        record(3, status="not_found", time_s=1.0, iterations=900),
    ]
    sst = [
        record(0, planner="sst", trace=[(0.05, 30.0), (0.5, 12.0)], time_s=1.0, first=0.05, cost=12.0,
               iterations=5000),
        record(1, planner="sst", valid=False, time_s=1.0, cost=9.0, problems=["collision at pose 12"],
               iterations=5000),
        record(2, planner="sst", status="error", time_s=None, iterations=None, error="ValueError: boom"),
        record(3, planner="sst", status="timeout", time_s=None, iterations=None,
               error="the run passed its timeout"),
    ]  # fmt: skip
    return rrt + sst


def test_summary_numbers():
    (exp,) = summarise(sweep_records(), times=[0.15, 0.5, 1.0])
    assert (
        exp.experiment == "maze_small/CAR1"
        and exp.runs == 8
        and exp.seeds == 4
        and exp.problems == ("maze_small",)
    )
    rrt, sst = exp.planners
    assert (rrt.label, rrt.runs, rrt.successes, rrt.invalid, rrt.failed, rrt.no_path) == (
        "rrt",
        4,
        3,
        0,
        0,
        1,
    )
    assert rrt.success_rate == 0.75
    # When a quarter, half, three quarters of all runs had a path; the failed one counts as never.
    assert rrt.first_time == (0.1, 0.2, 0.4)
    assert rrt.success_times == (0.1, 0.2, 0.4)
    assert rrt.final_cost == (15.0, 20.0, 30.0)
    assert rrt.iterations == 300.0  # median of 100, 200, 400, 900
    assert not rrt.anytime and rrt.budgets == ("1 s",)
    at = {c.time: c for c in rrt.cost_at}
    assert (at[0.15].n, at[0.15].median) == (1, 10.0)
    assert (at[0.5].n, at[0.5].p25, at[0.5].median, at[0.5].p75) == (3, 15.0, 20.0, 30.0)

    assert (sst.successes, sst.invalid, sst.failed, sst.no_path) == (1, 1, 2, 0)
    assert sst.anytime and sst.statuses == {"error": 1, "found": 2, "timeout": 1}
    assert sst.first_time == (0.05, math.inf, math.inf)
    assert [(c.n, c.median) for c in sst.cost_at] == [(1, 30.0), (1, 12.0), (1, 12.0)]
    assert sst.final_cost == (12.0, 12.0, 12.0)  # the invalid path's 9.0 does not count


def test_planners_in_registry_order_then_ompl():
    runs = [record(planner=p) for p in ("oc.RRT", "lattice", "sst", "rrt")]
    runs.append(record(planner="rrt", label="a-rrt"))
    (exp,) = summarise(runs)
    assert [p.label for p in exp.planners] == ["a-rrt", "rrt", "sst", "lattice", "oc.RRT"]


# --- REPORT.md and figures ----------------------------------------------------------------------


def test_report_tables_and_figures(tmp_path):
    runs = sweep_records()
    written = write_report(tmp_path, runs, times=[0.15, 0.5, 1.0])
    report = tmp_path / "REPORT.md"
    assert written[0] == str(report)
    figures = [
        tmp_path / "figures" / f"maze_small-CAR1-{k}.png" for k in ("time_to_first_path", "success", "cost")
    ]
    assert written[1:] == [str(f) for f in figures]
    for f in figures:
        assert png_size(f) == (WIDTH, HEIGHT) and f.stat().st_size > 5000
    text = report.read_text()
    assert "mprrt " in text and "8 run records" in text and "2 planners" in text and "4 seeds" in text
    assert "Hosts (runs): h1 (8)." in text and "Runs finished 2026-01-01T00:00:00." in text
    rows = {line.split(" | ")[0].lstrip("| "): line for line in text.splitlines() if line.startswith("| ")}
    assert "| 4 | 3/4 (75 %) | 0 | 0 | 0.2 [0.1, 0.4] | 10 [10, 10] n=1 | 20 [15, 30] n=3 |" in rows["rrt"]
    assert "| 4 | 1/4 (25 %) | **⚠ 1** | 2 | ∞ [0.05, ∞] | 30 [30, 30] n=1 | 12 [12, 12] n=1 |" in rows["sst"]
    assert "cost @ 0.15 s" in text and "cost @ 1 s" in text
    # The invalid path is loud: at the top, and listed with the validator's reason.
    assert "⚠ 1 run found a path that the validator rejects" in text
    assert "**invalid path**: sst, maze_small, seed 1" in text and "`collision at pose 12`" in text
    assert "- sst: 1 error: `ValueError: boom`" in text and "- sst: 1 timeout:" in text
    for f in figures:
        assert f"](figures/{f.name})" in text
    assert "Per problem" not in text  # one problem: no per-problem table
    assert "nan" not in text.lower()


def test_report_is_deterministic(tmp_path):
    runs = sweep_records()
    write_report(tmp_path / "a", runs)
    shuffled = list(runs)
    random.Random(3).shuffle(shuffled)
    write_report(tmp_path / "b", shuffled)
    for name in ("REPORT.md", "figures/maze_small-CAR1-cost.png", "figures/maze_small-CAR1-success.png"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name


def test_per_problem_table_in_natural_order(tmp_path):
    runs = []
    for problem, cost in (("maze#10", 30.0), ("maze#2", 20.0)):
        for seed in range(2):
            runs.append(record(seed, problem=problem, experiment="maze512/CAR1", cost=cost + seed))
            status = "not_found" if problem == "maze#2" else "found"
            runs.append(
                record(
                    seed, planner="sst", problem=problem, experiment="maze512/CAR1", status=status, cost=cost
                )
            )
    runs.append(record(experiment="other/CAR1"))
    exps = summarise(runs)
    assert [e.experiment for e in exps] == ["maze512/CAR1", "other/CAR1"]
    assert exps[0].problems == ("maze#2", "maze#10")
    problem, planners = exps[0].per_problem[0]
    assert problem == "maze#2" and [(p.label, p.successes, p.final_cost[1] if p.final_cost else None)
                                    for p in planners] == [("rrt", 2, 20.5), ("sst", 0, None)]  # fmt: skip
    write_report(tmp_path, runs)
    text = tmp_path.joinpath("REPORT.md").read_text()
    section = text.split("## maze512/CAR1")[1].split("## other/CAR1")[0]
    assert "2 problems, 2 seeds, 8 runs." in section
    assert "| problem | rrt | sst |" in section
    assert section.index("| maze#2 | 2/2 · 20.5 | 0/2 · — |") < section.index(
        "| maze#10 | 2/2 · 30.5 | 2/2 · 30 |"
    )
    assert "| rrt | 4 | 4/4 (100 %) |" in section  # the main table aggregates both problems
    assert "Per problem" not in text.split("## other/CAR1")[1]


def test_report_copes_with_failures_and_nothing(tmp_path):
    # Every run an error, in one experiment; a single run in another; zero successes in a third.
    runs = [record(s, status="error", time_s=None, iterations=None, error="Boom") for s in range(3)]
    runs.append(record(experiment="one/CAR1", planner="sst", time_s=0.3, cost=7.0, anytime=True))
    runs += [record(s, experiment="none/CAR1", status="not_found", time_s=1.0) for s in range(2)]
    written = write_report(tmp_path, runs)
    assert len(written) == 1 + 3 * 3
    text = (tmp_path / "REPORT.md").read_text()
    assert "| rrt | 3 | 0/3 (0 %) | 0 | 3 | ∞ [∞, ∞] | — n=0 |" in text and "- rrt: 3 error: `Boom`" in text
    assert "| sst | 1 | 1/1 (100 %) | 0 | 0 | 0.3 [0.3, 0.3] |" in text
    assert "| rrt | 2 | 0/2 (0 %) | 0 | 0 | ∞ [∞, ∞] |" in text
    assert "nan" not in text.lower()
    for path in written[1:]:
        assert png_size(tmp_path / path) == (WIDTH, HEIGHT)
    # No records at all: a report that says so, and no figures.
    assert write_report(tmp_path / "empty", []) == [str(tmp_path / "empty" / "REPORT.md")]
    empty = (tmp_path / "empty" / "REPORT.md").read_text()
    assert "No run is recorded yet." in empty and "Costs are given at no time (no run recorded one)." in empty


def test_figure_names_are_safe_and_distinct(tmp_path):
    assert safe_name("maze512-32-9/nav2 ackermann") == "maze512-32-9-nav2-ackermann"
    assert safe_name("../..//") == "experiment"
    written = write_report(
        tmp_path, [record(experiment="a/b"), record(experiment="a /b")]
    )  # both clean to a-b
    names = [p.rsplit("/", 1)[1] for p in written[1:]]
    assert len(set(names)) == 6 and all(p.startswith(str(tmp_path / "figures")) for p in written[1:])


def test_bad_times():
    with pytest.raises(InvalidInputError, match=r"times\[1\]"):
        summarise([record()], times=[0.5, -1.0])
    with pytest.raises(InvalidInputError, match=r"times\[0\]"):
        summarise([record()], times=[math.nan])


_TINY_SWEEP = {
    "seeds": 2, "budget": {"max_iterations": 1500}, "maps": ["maze_small"], "primitives": ["CAR1"],
    "planners": ["rrt", {"planner": "sst", "budget": {"max_iterations": 2500}}],
}  # fmt: skip


def tiny_sweep(out) -> list[dict]:
    """Run the tiny sweep into ``out`` (serially) and return its records."""
    from mprrt.bench.sweep import run_bench
    from mprrt.planning.registry import REGISTRY
    from mprrt.planning.warmup import _ready

    if {REGISTRY["rrt"].kernels, REGISTRY["sst"].kernels} <= _ready:  # compiled by an earlier test
        run_bench(config_from_dict(_TINY_SWEEP, "tiny.yaml", out), out, jobs=1, report=False, progress=False)
    else:
        # A session that has not compiled these kernels: running them interpreted in a fresh
        # process takes a few seconds, compiling them here most of a minute.
        script = (
            "import json, sys\n"
            "from mprrt.bench.config import config_from_dict\n"
            "from mprrt.bench.sweep import run_bench\n"
            "run_bench(config_from_dict(json.loads(sys.argv[1]), 'tiny.yaml', sys.argv[2]), sys.argv[2],\n"
            "          jobs=1, report=False, progress=False)\n"
        )
        env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
        subprocess.run([sys.executable, "-c", script, json.dumps(_TINY_SWEEP), str(out)], env=env, check=True)
    return list(read_runs(out / "runs.jsonl").values())


def test_report_of_a_real_sweep(tmp_path):
    records = tiny_sweep(tmp_path)
    assert len(records) == 4
    written = write_report(tmp_path, records)
    text = (tmp_path / "REPORT.md").read_text()
    assert "## maze_small/CAR1" in text and "| rrt | 2 |" in text and "| sst | 2 |" in text
    assert "1500 iterations" in text and "2500 iterations" in text
    assert "every budget is iterations" in text
    for path in written[1:]:
        assert png_size(tmp_path / path) == (WIDTH, HEIGHT)
    (exp,) = summarise(records)
    rrt, sst = exp.planners
    assert (rrt.label, sst.label) == ("rrt", "sst") and sst.anytime and not rrt.anytime
    assert sst.successes == sum(
        outcome(r) == "success" for r in records if r["spec"]["planner"]["name"] == "sst"
    )
    assert (
        rrt.successes == 2
        and rrt.iterations
        == sum(r["iterations"] for r in records if r["spec"]["planner"]["name"] == "rrt") / 2
    )


def test_runs_far_past_their_time_limit_are_called_out(tmp_path):
    slow = record(1, time_s=4.0)
    slow["timing"]["overran"] = True
    write_report(tmp_path, [record(0), slow])
    text = (tmp_path / "REPORT.md").read_text()
    assert "1 run planned far past the time limit" in text and slow["key"] in text and "4 s of 1" in text
    write_report(tmp_path, [record(0), record(1)])
    assert "far past" not in (tmp_path / "REPORT.md").read_text()
