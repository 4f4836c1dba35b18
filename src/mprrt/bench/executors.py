"""Where a sweep's runs execute: this process, a local process pool, or a Dask cluster.

Each executor yields ``(item, result)`` pairs as runs finish, in whatever order they finish;
``result`` is an exception when the worker running it died. A run's record depends only on its
spec, so neither the order nor the executor changes what is recorded, only the timings.

A local pool has at most :func:`max_jobs` workers (:data:`MAX_JOBS_PER_CORE` per core), and
never more than there are runs to do: it takes its runs from an iterator, a few at a time, and
starts as many workers as the first of them need.

The local pool is :class:`concurrent.futures.ProcessPoolExecutor`. Ctrl-C reaches the whole
process group, workers included; only the parent acts on it: it stops the pool and each worker
(SIGTERM, then SIGKILL), and a worker removes the temporary files of the writes under way as it
goes. A worker that dies (a segfault, the OOM killer) breaks the pool: the few runs it held (the pool
is given twice as many runs as it has workers at a time) are run again one at a time, each in a
pool of its own, and a run that breaks that pool too is reported as a crash; the rest of the
sweep goes on in a new pool.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.connection
import os
import signal
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from .._atomic import remove_temporaries
from ..errors import InvalidInputError

__all__ = [
    "MAX_JOBS_PER_CORE",
    "LocalPool",
    "Serial",
    "SweepExecutor",
    "WorkerDied",
    "check_jobs",
    "max_jobs",
]

#: Most worker processes a sweep may start on this machine, per core (``os.cpu_count()``). Runs are
#: CPU-bound: more workers than cores only share them (and each run's clock counts the others'
#: time); a few per core leave room for a machine whose cores are undercounted, not for a typo
#: such as ``--jobs 1000000000``, which would fork until the system refuses.
MAX_JOBS_PER_CORE = 4


def max_jobs() -> int:
    """The most worker processes a sweep may start here: :data:`MAX_JOBS_PER_CORE` per core."""
    return MAX_JOBS_PER_CORE * (os.cpu_count() or 1)


def check_jobs(jobs: Any, what: str = "jobs (--jobs)") -> int:
    """``jobs`` if it is a number of worker processes a sweep may start here.

    Parameters
    ----------
    jobs : int
        From 1 to :func:`max_jobs`.
    what : str
        What the number is, for the message (``"jobs (--jobs)"``, ``"local Dask workers (--dask-local)"``).

    Returns
    -------
    int

    Raises
    ------
    mprrt.errors.InvalidInputError
        For anything but an integer from 1 to :func:`max_jobs`: one line giving the maximum.

    Examples
    --------
    >>> check_jobs(1)
    1
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise InvalidInputError(f"{what} must be a positive integer, got {jobs!r}")
    limit = max_jobs()
    if jobs > limit:
        cores = os.cpu_count() or 1
        raise InvalidInputError(
            f"{what} {jobs} is more than the maximum of {limit} worker processes "
            f"({MAX_JOBS_PER_CORE} per core, and this machine has {cores} {'core' if cores == 1 else 'cores'})"
        )
    return jobs


class WorkerDied(RuntimeError):
    """The process running a run died before returning its record."""


class SweepExecutor:
    """What :func:`~mprrt.bench.sweep.run_bench` needs of an executor."""

    name = "executor"
    workers = 1
    #: Its workers start from this process (forked): a core compiled here first is theirs too.
    #: An executor whose workers warm themselves (Dask's worker plugin) sets it False.
    inherits_core = True

    def imap_unordered(self, fn: Callable, items: Iterable, *args: Any) -> Iterator[tuple[Any, Any]]:
        """``(item, fn(item, *args))`` for each of ``items`` as it finishes; the result is an
        exception when the worker running it died. ``items`` may be an iterator: it is read only
        as workers need runs, so that it may be as long as a sweep is."""
        raise NotImplementedError

    def prepare(self, planners: Iterable[str]) -> None:
        """Get the workers ready to run ``planners`` (mprrt's names): before the first run."""

    def close(self) -> None:
        """Release the workers (after the sweep, or when Ctrl-C stops it)."""

    def __enter__(self) -> SweepExecutor:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Serial(SweepExecutor):
    """Every run in this process, one after another."""

    name = "serial"

    def imap_unordered(self, fn, items, *args):
        for item in items:
            yield item, fn(item, *args)


# --- the local process pool ---------------------------------------------------------------------

_STOP_GRACE_S = 2.0  # how long a worker may take to see its SIGTERM before it is killed


def _on_sigterm(signum: int, frame) -> None:
    # Exit here and now: an exception raised from a signal handler can land anywhere, in a
    # weakref callback that swallows it, say, or in the pool's worker loop, which reports it and
    # takes the next run.
    remove_temporaries()
    os._exit(128 + signum)


def worker_init() -> None:
    """A pool worker ignores Ctrl-C (the parent stops it) and exits cleanly on SIGTERM."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _on_sigterm)


class TrackingContext:
    """A multiprocessing context that keeps the processes it starts: the pool's workers.

    ProcessPoolExecutor starts its workers through ``mp_context.Process`` and has no public way
    to stop them (before Python 3.14); this records them so that :func:`stop_workers` can.
    """

    def __init__(self) -> None:
        self._base = multiprocessing.get_context()
        self.processes: list = []

    def __getattr__(self, name: str):
        return getattr(self._base, name)

    def Process(self, *args, **kwargs):  # multiprocessing's name
        process = self._base.Process(*args, **kwargs)
        self.processes.append(process)
        return process


def stop_workers(pool: ProcessPoolExecutor, processes: list) -> None:
    """Cancel what has not started, stop the workers (SIGTERM, then SIGKILL), wait until gone."""
    # A second Ctrl-C must not cut this short and leave workers behind.
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if in_main else None
    try:
        pool.shutdown(wait=False, cancel_futures=True)
        alive = [p for p in processes if p.pid is not None]  # those started
        for process in alive:
            process.terminate()
        deadline = time.monotonic() + _STOP_GRACE_S
        while alive and time.monotonic() < deadline:
            ended = multiprocessing.connection.wait(
                [p.sentinel for p in alive], timeout=deadline - time.monotonic()
            )
            alive = [p for p in alive if p.sentinel not in ended]
        for process in alive:
            process.kill()
        if alive:  # (waiting on no sentinels would wait for ever)
            multiprocessing.connection.wait([p.sentinel for p in alive])
        pool.shutdown(wait=True)  # the pool's own thread sees its workers gone and ends
    finally:
        if in_main:
            signal.signal(signal.SIGINT, previous)


class _Pool:
    def __init__(self, workers: int) -> None:
        self.context = TrackingContext()
        self.pool = ProcessPoolExecutor(max_workers=workers, mp_context=self.context, initializer=worker_init)

    def stop(self) -> None:
        stop_workers(self.pool, self.context.processes)


class LocalPool(SweepExecutor):
    """A pool of ``workers`` processes on this machine.

    Workers are forked from the parent, so a core the parent compiled (or loaded) before the
    sweep is theirs from the start.
    """

    name = "local"

    def __init__(self, workers: int) -> None:
        self.workers = check_jobs(workers, "local pool workers")

    def imap_unordered(self, fn, items, *args):
        source = iter(items)
        # Taken from ``items`` but not handed to a pool yet: the few runs that decide how many
        # workers a pool needs, and a run a broken pool did not take.
        queue: deque = deque()

        def fill(n: int) -> None:
            while len(queue) < n:
                try:
                    queue.append(next(source))
                except StopIteration:
                    return

        # Only a few runs are handed to the pool at a time (enough to keep every worker busy):
        # when a worker dies, the runs the pool held are the suspects, and the rest of the sweep
        # goes on in a new pool of every worker rather than one run at a time.
        window = 2 * self.workers
        while True:
            fill(window)
            if not queue:
                return
            # Fewer runs than workers left: as many workers as runs (the source is exhausted).
            pool = _Pool(min(self.workers, len(queue)))
            suspects: list = []
            broken = False
            try:
                held: dict[Future, Any] = {}
                while True:
                    fill(window - len(held))
                    # Done only when nothing is left after the fill: the pool may be idle with
                    # runs still to come, which it takes rather than a new pool.
                    if not queue and not held:
                        break
                    while queue and len(held) < window:
                        item = queue.popleft()
                        try:
                            future = pool.pool.submit(fn, item, *args)
                        except BrokenProcessPool:
                            # A worker died after the last wait returned: this run never
                            # started, so it is no suspect; it waits for the next pool.
                            queue.appendleft(item)
                            broken = True
                            break
                        held[future] = item
                    done, _ = wait(held, return_when=FIRST_COMPLETED)
                    for future in done:
                        item = held.pop(future)
                        try:
                            result = future.result()
                        except BrokenProcessPool:
                            suspects.append(item)
                            continue
                        yield item, result
                    if suspects or broken:  # the pool is broken: what it still holds fails the same way
                        suspects.extend(held.values())
                        break
                if suspects or broken:
                    pool.stop()
                else:
                    pool.pool.shutdown()
            except BaseException:
                pool.stop()
                raise
            # One at a time, each alone: the run that breaks its own pool is the one that crashes.
            for item in suspects:
                yield item, self._alone(fn, item, args)

    def _alone(self, fn, item, args):
        pool = _Pool(1)
        try:
            result = pool.pool.submit(fn, item, *args).result()
            pool.pool.shutdown()
            return result
        except BrokenProcessPool:
            pool.stop()
            return WorkerDied("the worker process died during the run (a crash, or killed: out of memory?)")
        except BaseException:
            pool.stop()
            raise
