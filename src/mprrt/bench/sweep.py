"""``mprrt bench``: run a config's sweep into a folder, resumably, and write its reports.

Every finished run is one line of ``DIR/runs.jsonl`` (:mod:`mprrt.bench.store`), keyed by the
hash of its spec. Running the same config into the same folder again runs only the runs that
have no record: an interrupted sweep resumes where it stopped, a finished one does nothing but
rebuild the reports. A run that failed (an error, a timeout, a crashed worker) keeps its record
unless ``retry_failed`` asks to run it again.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import Any

from ..errors import InvalidInputError
from .config import BenchConfig, RunSpec
from .executors import LocalPool, Serial, SweepExecutor
from .runner import FAILED_STATUSES, blank_record, error_text, run_spec
from .store import RunStore

__all__ = ["SweepSummary", "run_bench"]


@dataclass
class SweepSummary:
    """What a call of :func:`run_bench` did."""

    total: int  #: runs in the config
    skipped: int  #: already recorded, not run again
    ran: int  #: run now
    failed: int  #: of those, recorded as error, timeout or crashed
    wall_s: float
    out: FilePath
    reports: list[str]


def _crash_record(spec: RunSpec, error: BaseException) -> dict:
    """The record of a run whose worker died: nothing of it came back but the error."""
    record = blank_record(spec.data)
    record.update(status="crashed", error=error_text(error))
    record["timing"]["finished"] = time.strftime("%Y-%m-%dT%H:%M:%S")
    return record


def _execute(spec: RunSpec, paths_dir: str | None, path_file: Callable | None, figures: bool) -> dict:
    """What a worker runs: one spec (module level, so that any executor can pickle it)."""
    return run_spec(spec.data, spec.timeout, paths_dir, path_file, figures)


def _progress_bar(total: int, enabled: bool | None):
    enabled = sys.stderr.isatty() if enabled is None else enabled
    if not enabled or total == 0:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc="bench", unit="run", file=sys.stderr, dynamic_ncols=True)


def warm_planners(config: BenchConfig) -> float:
    """Compile (or load) the kernels of the config's mprrt planners; returns the seconds."""
    from ..planning.registry import REGISTRY
    from ..planning.warmup import warmup

    names = [p for p in config.planners if p in REGISTRY]
    return warmup(*names) if names else 0.0


def default_executor(jobs: int | None) -> SweepExecutor:
    """Serial for one job, else a local pool of ``jobs`` processes (every core by default)."""
    if jobs is None:
        jobs = os.cpu_count() or 1
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise InvalidInputError(f"jobs must be a positive integer, got {jobs!r}")
    return Serial() if jobs == 1 else LocalPool(jobs)


def run_bench(
    config: BenchConfig,
    out: str | os.PathLike,
    *,
    executor: SweepExecutor | None = None,
    jobs: int | None = None,
    retry_failed: bool = False,
    progress: bool | None = None,
    report: bool = True,
    path_file: Callable[[Mapping[str, Any], str], str] | None = None,
) -> SweepSummary:
    """Run the runs of ``config`` that ``out/runs.jsonl`` does not hold yet, then the reports.

    Parameters
    ----------
    config : BenchConfig
        From :func:`~mprrt.bench.config.load_config`.
    out : path-like
        The output folder: ``runs.jsonl``, ``REPORT.md``, ``figures/``, ``ompl/``.
    executor : SweepExecutor, optional
        Where runs execute; default :func:`default_executor` of ``jobs``. Closed on return.
    jobs : int, optional
        Local worker processes when no executor is given (default: every core).
    retry_failed : bool
        Run again the runs recorded as an error, a timeout or a crash.
    progress : bool, optional
        A progress bar on stderr (runs done, failed, time left); default when stderr is a
        terminal.
    report : bool
        Write ``REPORT.md``, the figures and the OMPL logs from every record in the folder.
    path_file : callable, optional
        With ``config.write_paths``: ``path_file(spec data, key)`` names each path file,
        relative to ``out``.

    Returns
    -------
    SweepSummary

    Raises
    ------
    KeyboardInterrupt
        After stopping every worker; ``runs.jsonl`` holds every run finished before it.
    """
    t0 = time.perf_counter()
    out_dir = FilePath(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    executor = default_executor(jobs) if executor is None else executor
    specs = config.specs()
    failed = 0
    ran = 0
    with RunStore(out_dir) as store, executor:
        todo: dict[str, RunSpec] = {}
        for spec in specs:
            key = spec.key
            done = store.records.get(key)
            if done is not None and not (retry_failed and done.get("status") in FAILED_STATUSES):
                continue
            todo.setdefault(key, spec)
        skipped = len(specs) - len(todo)
        if todo and executor.inherits_core:
            warm_planners(config)  # once here: forked workers inherit the compiled core
        bar = _progress_bar(len(todo), progress)
        try:
            paths_dir = str(out_dir) if config.write_paths else None
            items = list(todo.values())
            for spec, record in executor.imap_unordered(
                _execute, items, paths_dir, path_file, config.write_figures
            ):
                if isinstance(record, BaseException):
                    record = _crash_record(spec, record)
                store.append(record)
                ran += 1
                if record["status"] in FAILED_STATUSES:
                    failed += 1
                if bar is not None:
                    bar.set_postfix(failed=failed, refresh=False)
                    bar.update()
        finally:
            if bar is not None:
                bar.close()
        records = list(store.records.values())
    reports: list[str] = []
    if report:
        from .reporting import write_reports

        reports = write_reports(out_dir, records=records, times=config.report_times)
    return SweepSummary(len(specs), skipped, ran, failed, time.perf_counter() - t0, out_dir, reports)
