"""``mprrt bench``: run a config's sweep into a folder, resumably, and write its reports.

Every finished run is one line of ``DIR/runs.jsonl`` (:mod:`mprrt.bench.store`), keyed by the
hash of its spec. Running the same config into the same folder again runs only the runs that
have no record: an interrupted sweep resumes where it stopped, a finished one does nothing but
rebuild the reports. A run that failed (an error, a timeout, a crashed worker) keeps its record
unless ``retry_failed`` asks to run it again.

The runs are streamed: each spec is made, looked up in the records and handed to the executor
as a worker needs one, so a sweep of a million runs starts its first run as soon as one of ten
would, and holds only the records of the runs that ran (which the report reads).
"""

from __future__ import annotations

import itertools
import os
import sys
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import Any

from ..errors import InvalidInputError
from .config import BenchConfig, RunGrid, RunSpec
from .executors import LocalPool, Serial, SweepExecutor, check_jobs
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
    malformed: int = 0  #: lines of runs.jsonl skipped as no valid run record (left in the file)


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
    """Serial for one job, else a local pool of ``jobs`` processes (every core by default).

    The pool starts no more workers than there are runs to do.

    Raises
    ------
    mprrt.errors.InvalidInputError
        For ``jobs`` other than an integer from 1 to :func:`~mprrt.bench.executors.max_jobs`.
    """
    if jobs is None:
        jobs = os.cpu_count() or 1
    check_jobs(jobs)
    return Serial() if jobs == 1 else LocalPool(jobs)


class _Todo(Iterator[RunSpec]):
    """The runs of ``config`` that ``store`` holds no record of (or only a failed one, with
    ``retry_failed``), made one at a time; counts those it passes over."""

    def __init__(self, config: BenchConfig, store: RunStore, retry_failed: bool) -> None:
        self._specs = config.specs()
        self._store = store
        self._retry = retry_failed
        self.skipped = 0
        self.on_skip: Callable[[], None] | None = None
        # A run listed twice runs once. A grid's runs differ by construction (labels, seeds), so
        # it needs no set of every key; any other sequence of specs gets one.
        self._seen: set[str] | None = None if isinstance(config.runs, RunGrid) else set()

    def __next__(self) -> RunSpec:
        while True:
            spec = next(self._specs)  # (StopIteration ends the runs)
            key = spec.key
            done = self._store.records.get(key)
            again = done is None or (self._retry and done.get("status") in FAILED_STATUSES)
            if again and (self._seen is None or key not in self._seen):
                if self._seen is not None:
                    self._seen.add(key)
                return spec
            self.skipped += 1
            if self.on_skip is not None:
                self.on_skip()


def _executor_options(executor, jobs, dask, dask_local) -> None:
    given = [name for name, value in (("executor", executor), ("jobs", jobs), ("dask", dask),
                                      ("dask_local", dask_local)) if value is not None]  # fmt: skip
    if len(given) > 1:
        raise InvalidInputError(
            f"run_bench: give one of executor, jobs, dask and dask_local, not {' and '.join(given)}"
        )
    if jobs is not None:
        check_jobs(jobs)
    if dask_local is not None:
        check_jobs(dask_local, "local Dask workers (--dask-local)")


def run_bench(
    config: BenchConfig,
    out: str | os.PathLike,
    *,
    executor: SweepExecutor | None = None,
    jobs: int | None = None,
    dask: str | None = None,
    dask_local: int | None = None,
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
        Where runs execute; closed on return. By default, :func:`default_executor` of ``jobs``,
        or a Dask cluster as ``dask`` or ``dask_local`` say (give at most one of the four).
    jobs : int, optional
        Local worker processes (default: every core), at most
        :func:`~mprrt.bench.executors.max_jobs`, and never more than there are runs to do.
    dask : str, optional
        Run on the Dask scheduler at this address (needs the ``[dask]`` extra).
    dask_local : int, optional
        Run on a local Dask cluster of this many worker processes (at most
        :func:`~mprrt.bench.executors.max_jobs`, and no more than there are runs to do).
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
    mprrt.errors.InvalidInputError
        For more than one of ``executor``, ``jobs``, ``dask`` and ``dask_local``, a number of
        workers out of range, a Dask scheduler that does not answer, or a ``runs.jsonl`` that
        cannot be read or appended to (checked before anything is written).
    KeyboardInterrupt
        After stopping every worker; ``runs.jsonl`` holds every run finished before it.
    """
    t0 = time.perf_counter()
    try:
        executor = _given_executor(executor, jobs, dask, dask_local)
        out_dir = FilePath(out)
        out_dir.mkdir(parents=True, exist_ok=True)
        failed = ran = 0
        with RunStore(out_dir) as store:
            todo = _Todo(config, store, retry_failed)
            # The first runs to do, before any worker starts: a local cluster gets no more
            # workers than there are runs (a pool sees to that itself).
            first = list(itertools.islice(todo, dask_local or 1))
            if first:
                executor = _start_executor(executor, jobs, dask_local, len(first))
                if executor.inherits_core:
                    warm_planners(config)  # once here: forked workers inherit the compiled core
                executor.prepare(config.planners)
                ran, failed = _run_todo(executor, first, todo, store, config, out_dir, path_file, progress)
            records = list(store.records.values())
            malformed = len(store.malformed)
    finally:
        if executor is not None:
            executor.close()
    reports: list[str] = []
    if report:
        from .reporting import write_reports

        reports = write_reports(out_dir, records=records, times=config.report_times, malformed=malformed)
    total = len(config.runs)
    return SweepSummary(
        total, todo.skipped, ran, failed, time.perf_counter() - t0, out_dir, reports, malformed
    )


def _given_executor(
    executor: SweepExecutor | None, jobs: int | None, dask: str | None, dask_local: int | None
) -> SweepExecutor | None:
    """The executor given, once the options are checked; a Dask scheduler's, connected now: one
    that does not answer is reported before anything is written."""
    _executor_options(executor, jobs, dask, dask_local)
    if dask is not None:
        from .dask_executor import DaskExecutor

        return DaskExecutor(address=dask)
    return executor


def _start_executor(
    executor: SweepExecutor | None, jobs: int | None, dask_local: int | None, first: int
) -> SweepExecutor:
    """The executor given, or the one ``jobs`` or ``dask_local`` say (a local Dask cluster of no
    more workers than the ``first`` runs to do)."""
    if executor is None and dask_local is not None:
        from .dask_executor import DaskExecutor

        return DaskExecutor(local_workers=first)
    if executor is None:
        return default_executor(jobs)
    return executor


def _run_todo(executor: SweepExecutor, first: list, todo: _Todo, store: RunStore, config: BenchConfig,
              out_dir: FilePath, path_file: Callable[[Mapping[str, Any], str], str] | None,
              progress: bool | None) -> tuple[int, int]:  # fmt: skip
    """Run ``first``, then the rest of ``todo``, appending each record to ``store`` as it comes;
    return how many ran and how many of those failed."""
    ran = failed = 0
    bar = _progress_bar(len(config.runs) - todo.skipped, progress)
    if bar is not None:

        def one_less() -> None:  # a run found recorded after the bar was made
            bar.total -= 1

        todo.on_skip = one_less
    try:
        paths_dir = str(out_dir) if config.write_paths else None
        for spec, record in executor.imap_unordered(
            _execute, itertools.chain(first, todo), paths_dir, path_file, config.write_figures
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
    return ran, failed
