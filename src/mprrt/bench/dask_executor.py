"""Running a sweep's runs on a Dask cluster: a scheduler's address, or a local cluster.

This needs the ``distributed`` package (``pip install 'mprrt[dask]'``); the module itself imports
without it. Runs go through the client's :mod:`concurrent.futures` executor
(``Client.get_executor``), so a sweep sees a Dask cluster as it sees the local process pool:
``(item, result)`` pairs as runs finish. A run whose workers kept dying (Dask gives up on it with
:class:`distributed.KilledWorker`) comes back as that exception, which the sweep records as a crash.

Before the first run, a worker plugin prepares every worker, and every worker that joins later:
it points numba's cache at the worker's local disk (unless the worker's environment names one
already), then compiles, or loads from that cache, the kernels of the sweep's planners, once per
worker process. Workers need mprrt installed, and the config's map and primitive files at the
same absolute paths as on the machine that runs the sweep (a shared file system).

Dask runs tasks in worker threads, where no signal reaches: the runner's alarm watchdog does
not run there, and a run is stopped by the planner's own clock, which the runner sets to the
run's timeout when the budget has no time limit.

Ctrl-C cancels every run not finished yet and closes the client (and the local cluster, whose
workers are stopped). A remote worker cannot stop a task under way: it finishes that run and
throws the result away.
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import gc
import logging
import os
import signal
import sys
import tempfile
import threading
import time
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from typing import Any

from ..errors import InvalidInputError
from .executors import SweepExecutor, check_jobs

__all__ = ["PLUGIN_NAME", "DaskExecutor", "local_cache_dir", "worker_report"]

#: The name the worker plugin is registered under (registering it again replaces it).
PLUGIN_NAME = "mprrt-worker-setup"
_INSTALL_HINT = "pip install 'mprrt[dask]'"

#: Fewest runs submitted to the cluster at a time (more with more worker threads), and how often
#: (seconds) the number of threads is looked at again.
_MIN_WINDOW = 16
_WINDOW_EVERY_S = 5.0

#: What the plugin did in this worker process (read by :func:`worker_report`).
_worker_state: dict[str, Any] = {}


def _distributed():
    try:
        import distributed
    except ImportError:
        raise InvalidInputError(
            f"running a sweep on Dask needs the 'distributed' package: {_INSTALL_HINT}"
        ) from None
    return distributed


def local_cache_dir() -> str:
    """The folder on this machine's local disk that a worker's numba cache goes to by default."""
    # One per user: another user's folder in a shared /tmp would not be writable.
    suffix = f"-{os.getuid()}" if hasattr(os, "getuid") else ""
    return os.path.join(tempfile.gettempdir(), f"mprrt-numba-cache{suffix}")


def _use_local_cache() -> None:
    """Point numba's cache at local disk, unless this worker's environment already says where."""
    if not os.environ.get("NUMBA_CACHE_DIR"):
        # A worker's default cache is __pycache__ next to mprrt's sources: on a cluster, often a
        # shared file system that every worker would write to at once.
        os.environ["NUMBA_CACHE_DIR"] = local_cache_dir()
    if "numba" in sys.modules:
        # numba reads NUMBA_CACHE_DIR into numba.core.config.CACHE_DIR when it is imported, and
        # again only when it next compiles; each kernel picks its cache folder from that value
        # when it is defined, that is when mprrt._core.kernels is imported. Reloading the config
        # now serves kernels not defined yet. Kernels defined before (a task that planned before
        # this plugin was registered) keep the folder they found, which setup() records.
        import numba.core.config

        numba.core.config.reload_config()


def _setup_worker(planners: tuple[str, ...], ignore_sigint: bool) -> dict[str, Any]:
    """Runs on the worker's event loop, before the warm-up."""
    if ignore_sigint and threading.current_thread() is threading.main_thread():
        # A local cluster's workers share the terminal's process group: Ctrl-C reaches them too,
        # and only the sweep's process should act on it (it stops them).
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    kernels_defined = "mprrt._core.kernels" in sys.modules
    _use_local_cache()
    _worker_state.update(
        numba_cache_dir=os.environ["NUMBA_CACHE_DIR"], kernels_defined_before=kernels_defined,
        planners=list(planners), warmup_s=None, pid=os.getpid(),
    )  # fmt: skip
    return _worker_state


def _warm(planners: tuple[str, ...]) -> float:
    from ..planning.warmup import warmup

    seconds = warmup(*planners) if planners else 0.0
    _worker_state["warmup_s"] = seconds
    return seconds


async def _plugin_setup(plugin) -> None:
    _setup_worker(plugin.planners, plugin.ignore_sigint)
    # In a thread: compiling from scratch takes a minute, and the worker's event loop must keep
    # answering the scheduler meanwhile.
    await asyncio.get_running_loop().run_in_executor(None, _warm, plugin.planners)


@functools.cache
def _plugin_class() -> type:
    # Defined on first use so that this module imports without distributed. A class defined in
    # a function is pickled by value (cloudpickle), so workers need only mprrt importable.
    from distributed.diagnostics.plugin import WorkerPlugin

    class MprrtWorkerSetup(WorkerPlugin):
        """Local numba cache, then the planners' kernels compiled once per worker process."""

        name = PLUGIN_NAME

        def __init__(self, planners: Sequence[str], ignore_sigint: bool = False) -> None:
            self.planners = tuple(planners)
            self.ignore_sigint = ignore_sigint

        async def setup(self, worker) -> None:
            await _plugin_setup(self)

    return MprrtWorkerSetup


def worker_report() -> dict[str, Any]:
    """What the worker plugin did in this process: run it on the workers with ``client.run``.

    Returns
    -------
    dict
        ``numba_cache_dir`` (the environment's NUMBA_CACHE_DIR now), ``planners`` warmed,
        ``warmup_s`` (None before the warm-up ends), ``kernels_defined_before`` (the kernels had
        been loaded before the plugin ran, so they kept their cache folder), ``ready`` (the
        kernel groups compiled or loaded in this process), ``pid``; without the plugin's keys
        where it did not run.
    """
    from ..planning import warmup as warmup_module

    report = dict(_worker_state)
    report["env_numba_cache_dir"] = os.environ.get("NUMBA_CACHE_DIR")
    report["ready"] = sorted(warmup_module._ready)
    report["pid"] = os.getpid()
    return report


def _planner_names(items: Iterable) -> set[str]:
    """The sweep's mprrt planners (OMPL's need no warm-up), from its RunSpecs."""
    from ..planning.registry import REGISTRY

    names = set()
    for item in items:
        data = getattr(item, "data", None)
        if isinstance(data, dict):
            name = data.get("planner", {}).get("name")
            if name in REGISTRY:
                names.add(name)
    return names


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


class DaskExecutor(SweepExecutor):
    """Runs on a Dask cluster: the scheduler at ``address``, or ``local_workers`` processes here.

    Parameters
    ----------
    address : str, optional
        A running scheduler, e.g. ``"tcp://scheduler:8786"``.
    local_workers : int, optional
        Instead, start a :class:`distributed.LocalCluster` of this many worker processes, one
        thread each (no dashboard), closed with the executor. Its workers are started afresh
        (not forked), so a script that makes one needs the ``if __name__ == "__main__":`` guard.
    planners : sequence of str, optional
        mprrt planners to warm on every worker now; the planners of the runs given to
        :meth:`imap_unordered` are warmed before they run in any case.
    connect_timeout : float
        Seconds to wait for the scheduler at ``address``.

    Raises
    ------
    InvalidInputError
        Without ``distributed`` installed; for both or neither of ``address`` and
        ``local_workers``, a malformed address, a scheduler that does not answer, or workers
        that cannot load mprrt.
    """

    name = "dask"
    inherits_core = False  # its worker plugin warms each worker

    def __init__(
        self,
        address: str | None = None,
        *,
        local_workers: int | None = None,
        planners: Sequence[str] = (),
        connect_timeout: float = 10.0,
    ) -> None:
        if (address is None) == (local_workers is None):
            raise InvalidInputError(
                "DaskExecutor: give a scheduler address or local_workers, exactly one of them"
            )
        distributed = _distributed()
        self._client = None
        self._cluster = None
        self._warmed: set[str] = set()
        try:
            self._start(distributed, address, local_workers, connect_timeout)
            threads = self._client.nthreads()
            self.workers = max(1, sum(threads.values()))
            if any(n > 1 for n in threads.values()):
                # Runs are CPU-bound Python and numba code holding the GIL: two in one process
                # take turns, and each one's clock counts the other's time.
                warnings.warn(
                    f"Dask workers at {self.address} run several threads each; a sweep's times are "
                    "only comparable with one thread a worker (dask worker ... --nthreads 1)",
                    stacklevel=2,
                )
            if planners:
                self._warm_workers(set(planners))
        except BaseException:
            self.close()  # a local cluster started before the error must not outlive it
            raise

    def _start(self, distributed, address, local_workers, connect_timeout) -> None:
        if local_workers is not None:
            check_jobs(
                local_workers, "local Dask workers (--dask-local)"
            )  # local processes: as many as a pool may have
            self.address = "local"
            self._cluster = distributed.LocalCluster(
                n_workers=local_workers, threads_per_worker=1, processes=True,
                dashboard_address=None, silence_logs=logging.ERROR,
                # No dashboard, but the scheduler serves its health checks over HTTP all the same,
                # on port 8787 unless told: take any free port, not a running scheduler's.
                scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
            )  # fmt: skip
            self._client = distributed.Client(self._cluster, set_as_default=False)
        else:
            self.address = address
            self._client = self._connect(distributed, address, connect_timeout)

    @property
    def client(self):
        """The :class:`distributed.Client` the runs go through (None once closed)."""
        return self._client

    @staticmethod
    def _connect(distributed, address, timeout: float):
        expected = "expected a scheduler's address, like tcp://host:8786"
        if not isinstance(address, str) or not address.strip():
            raise InvalidInputError(f"--dask: {expected}, got {address!r}")
        # Checked before the client is made: a client that fails on a malformed address hangs
        # for seconds when it is garbage-collected, and prints a traceback.
        from distributed.comm.addressing import parse_address, parse_host_port
        from distributed.comm.registry import get_backend

        try:
            scheme, location = parse_address(address)
            get_backend(scheme)
            if scheme in ("tcp", "tls", "ws", "wss"):
                parse_host_port(location)
        except (ValueError, TypeError, ImportError) as exc:
            raise InvalidInputError(
                f"--dask {address}: not an address ({_first_line(exc)}); {expected}"
            ) from None
        failure = None
        try:
            return distributed.Client(address, timeout=timeout, set_as_default=False)
        except Exception as exc:  # refused, timed out, unresolvable, or not a Dask scheduler there
            failure = _first_line(exc)
        # Raised outside the handler, and after a collection: the traceback holds the client
        # that failed, which closes itself when collected, and would take seconds to do so (and
        # print a traceback) if that happened only at exit, after its event loop has stopped.
        gc.collect()
        raise InvalidInputError(
            f"--dask {address}: no Dask scheduler answered within {timeout:g} s ({failure}); "
            "is a scheduler running there (the address dask scheduler prints, like tcp://host:8786)?"
        )

    def _warm_workers(self, planners: set[str]) -> None:
        """Register the worker plugin for ``planners`` (with those warmed before) if any is new."""
        from ..planning.registry import REGISTRY

        unknown = sorted(set(planners) - set(REGISTRY))
        if unknown:
            raise InvalidInputError(f"DaskExecutor: no planner {', '.join(map(repr, unknown))} to warm up")
        if planners <= self._warmed:
            return
        wanted = self._warmed | planners
        plugin = _plugin_class()(sorted(wanted), ignore_sigint=self._cluster is not None)
        try:
            self._client.register_plugin(plugin)  # waits for setup() on every worker
        except Exception as exc:  # a worker without mprrt, say: its error comes back here
            raise InvalidInputError(
                f"Dask workers at {self.address} could not prepare for mprrt ({_first_line(exc)}); "
                "every worker needs mprrt installed"
            ) from None
        self._warmed = wanted

    def prepare(self, planners: Iterable[str]) -> None:
        """Warm mprrt's ``planners`` on every worker (OMPL's need nothing) before the first run."""
        from ..planning.registry import REGISTRY

        if self._client is None:
            raise RuntimeError("DaskExecutor: closed")
        self._warm_workers({name for name in planners if name in REGISTRY})

    def _window(self) -> int:
        """How many runs the cluster is given at a time: a few per worker thread it has now."""
        try:
            threads = sum(self._client.nthreads().values())
        except Exception:  # (a scheduler gone: the next submission says so)
            threads = self.workers
        return max(_MIN_WINDOW, 4 * threads)

    def imap_unordered(self, fn: Callable, items: Iterable, *args: Any) -> Iterator[tuple[Any, Any]]:
        """``fn(item, *args)`` for each item on the cluster, as ``(item, result)`` when done.

        ``items`` is read as the cluster takes runs: a few per worker thread are submitted at a
        time (the count is looked at again every few seconds, as workers may join), so a sweep
        of a million runs does not put a million tasks on the scheduler. A run whose worker died
        (or any error Dask reports instead of its result) yields that exception as its result.
        """
        if self._client is None:
            raise RuntimeError("DaskExecutor: closed")
        source = iter(items)
        executor = None
        try:
            held: dict[Future, Any] = {}
            window, looked = self._window(), time.monotonic()
            exhausted = False
            while True:
                while not exhausted and len(held) < window:
                    try:
                        item = next(source)
                    except StopIteration:
                        exhausted = True
                        break
                    self._warm_workers(_planner_names([item]))  # (a set lookup, once warmed)
                    if executor is None:
                        # pure=False: every submission is a run of its own, never a cached result.
                        executor = self._client.get_executor(pure=False)
                    held[executor.submit(fn, item, *args)] = item
                if not held:
                    return
                done, _ = wait(held, return_when=FIRST_COMPLETED)
                for future in done:
                    item = held.pop(future)
                    try:
                        result = future.result()
                    except Exception as exc:  # KilledWorker, a lost scheduler, ...
                        result = exc
                    yield item, result
                if time.monotonic() - looked > _WINDOW_EVERY_S:
                    window, looked = self._window(), time.monotonic()
        except BaseException:  # Ctrl-C, or the sweep stopped taking results
            if executor is not None:
                # One message cancels every run not finished; closing the client would release
                # them too, but only once the scheduler notices the client has gone.
                with contextlib.suppress(Exception):
                    executor.shutdown(wait=False)
            self.close()
            raise

    def close(self) -> None:
        """Close the client, and the local cluster with its workers (at once, idempotent)."""
        client, cluster = self._client, self._cluster
        self._client = self._cluster = None
        if client is None and cluster is None:
            return
        # A second Ctrl-C must not cut this short and leave a local cluster's workers behind.
        in_main = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if in_main else None
        t0 = time.monotonic()
        try:
            # Closing is best effort: a scheduler already gone must not turn a finished sweep,
            # or a Ctrl-C, into an error about the connection.
            if client is not None:
                with contextlib.suppress(Exception):
                    client.close(timeout=5)
            if cluster is not None:
                with contextlib.suppress(Exception):
                    cluster.close(timeout=max(1.0, 10 - (time.monotonic() - t0)))
        finally:
            if in_main:
                signal.signal(signal.SIGINT, previous)
