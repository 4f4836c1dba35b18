"""benchmarks/optimality.py runs end to end on a small grid and its tables add up."""

import json
import math
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_optimality_benchmark_runs_and_reports(tmp_path):
    argv = ["--seeds", "2", "--budgets", "0.05,0.2", "--maps", "maze_small", "--sets", "CAR4,TURTLE3"]
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "optimality.py"), *argv, "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "configurations with an invalid path: 0" in proc.stdout
    assert "| CAR4 |" in proc.stdout and "| TURTLE3 |" in proc.stdout
    report = json.loads((tmp_path / "optimality.json").read_text())
    assert (tmp_path / "optimality.png").read_bytes()[:4] == b"\x89PNG"
    for row in report["rows"]:
        assert row["valid"] and row["rrt_found"] == 2
        # Both sets are exact for the lattice (see test_optimal): nothing can be cheaper.
        for planner in ("sst", "ao-rrt"):
            for cost in row[planner].values():
                assert math.isinf(cost) or cost >= row["lattice"]["cost"] - 1e-9
        assert row["rrt_first"] >= row["lattice"]["cost"] - 1e-9
        # Costs after a longer budget are never worse.
        assert row["sst"]["0.2"] <= row["sst"]["0.05"]
