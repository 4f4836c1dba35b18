"""Benchmark sweeps and experiment suites.

``mprrt bench CONFIG --out DIR``: :func:`load_config` reads a sweep's config (maps, primitive
sets, planners, seeds, budgets), :func:`run_bench` runs what ``DIR/runs.jsonl`` does not hold
yet on a local process pool or a Dask cluster, and :func:`write_reports` writes ``REPORT.md``,
its figures and OMPL benchmark logs from the records alone. :func:`reproduce` is the paper's
grid, a built-in config of the same runner.
"""

from .config import BenchConfig, RunSpec, config_from_dict, load_config
from .paper import PAPER_MAPS, PAPER_SEED, PAPER_SETS, paper_figure_number
from .reporting import write_reports
from .reproduce import reproduce, reproduce_config
from .store import read_run_file, read_runs
from .sweep import SweepSummary, run_bench

__all__ = [
    "PAPER_MAPS",
    "PAPER_SEED",
    "PAPER_SETS",
    "BenchConfig",
    "RunSpec",
    "SweepSummary",
    "config_from_dict",
    "load_config",
    "paper_figure_number",
    "read_run_file",
    "read_runs",
    "reproduce",
    "reproduce_config",
    "run_bench",
    "write_reports",
]
