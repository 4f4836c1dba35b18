"""Sweeps on a Dask cluster record what the serial and local-pool sweeps record, run for run.

The Dask tests start a :class:`distributed.LocalCluster` (processes spawned afresh, not forked)
and are skipped without ``distributed``. Its workers inherit this session's NUMBA_CACHE_DIR
(tests/conftest.py), so they load the kernels this process compiled instead of compiling again.
"""

from __future__ import annotations

import os
import sys
import time

import pytest

from mprrt.bench.config import config_from_dict
from mprrt.bench.dask_executor import DaskExecutor, worker_report
from mprrt.bench.executors import LocalPool, Serial
from mprrt.bench.runner import deterministic_view
from mprrt.bench.store import read_runs
from mprrt.bench.sweep import run_bench
from mprrt.errors import InvalidInputError

PLANNERS = ["rrt", "sst", "lattice"]

# Iteration budgets only: every run's record (timings aside) depends on its spec alone.
CONFIG = {
    "seeds": 3,
    "maps": ["maze_small"],
    "primitives": ["CAR1", "TURTLE1"],
    "planners": [
        {"planner": "rrt", "budget": {"max_iterations": 3000}},
        {"planner": "sst", "budget": {"max_iterations": 5000}},
        {"planner": "lattice", "budget": {"max_iterations": 20000}},
    ],
}


@pytest.fixture(scope="module")
def distributed():
    return pytest.importorskip("distributed")


class _Probe(DaskExecutor):
    """Asks the workers what the plugin did, just before the sweep closes the executor."""

    def close(self) -> None:
        if self.client is not None:
            self.reports = self.client.run(worker_report)
        super().close()


def _sorted_views(folder) -> list[dict]:
    records = read_runs(folder / "runs.jsonl").values()
    return sorted((deterministic_view(r) for r in records), key=lambda r: r["key"])


def test_dask_records_equal_serial_and_local_pool(tmp_path, distributed):
    config = config_from_dict(CONFIG, "test", tmp_path)
    views, pids = {}, {}
    for name, make in [
        ("serial", Serial),
        ("local", lambda: LocalPool(2)),
        ("dask", lambda: _Probe(local_workers=2)),
    ]:
        executor = make()
        run_bench(config, tmp_path / name, executor=executor, report=False, progress=False)
        views[name] = _sorted_views(tmp_path / name)
        pids[name] = {r["timing"]["pid"] for r in read_runs(tmp_path / name / "runs.jsonl").values()}
    dask_views = views["dask"]
    assert len(dask_views) == 18 and len({v["key"] for v in dask_views}) == 18
    assert sum(v["found"] for v in dask_views) >= 15  # not a trivially equal set of failures
    assert all(v["valid"] for v in dask_views if v["found"])
    assert {v["status"] for v in dask_views} <= {"found", "not_found"}
    assert views["serial"] == views["local"] == dask_views

    # The runs ran on the Dask workers, each prepared by the plugin: this session's numba cache
    # (inherited, not replaced), and the sweep's planners warmed before any kernel was loaded.
    reports = executor.reports
    assert len(reports) == 2
    worker_pids = {r["pid"] for r in reports.values()}
    assert pids["dask"] <= worker_pids and os.getpid() not in worker_pids
    for report in reports.values():
        assert report["numba_cache_dir"] == report["env_numba_cache_dir"] == os.environ["NUMBA_CACHE_DIR"]
        assert report["planners"] == sorted(PLANNERS)
        assert report["warmup_s"] is not None and report["kernels_defined_before"] is False
        assert set(report["ready"]) >= {"rrt", "sst", "lattice"}
    assert executor.client is None  # the sweep closed it


def test_dask_crash_and_ctrl_c(distributed):
    import dask

    # Dask gives up on a task whose worker died once (by default only after three deaths).
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        executor = DaskExecutor(local_workers=2)
    try:
        assert executor.workers == 2
        [(item, result)] = list(executor.imap_unordered(os._exit, [3]))  # kills its worker
        assert item == 3 and isinstance(result, distributed.KilledWorker)
        assert sorted(executor.imap_unordered(abs, [-1, -2, 3])) == [(-2, 2), (-1, 1), (3, 3)]
        executor.client.wait_for_workers(2, timeout=30)  # the dead worker's replacement
        worker_pids = set(executor.client.run(os.getpid).values())
        assert len(worker_pids) == 2
        runs = executor.imap_unordered(time.sleep, [0, 3600, 3600, 3600])
        assert next(runs) == (0, None)
        t0 = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            runs.throw(KeyboardInterrupt)  # Ctrl-C while waiting for the next run
        # Not the hour of the runs under way (a hang guard, not a speed limit: it takes seconds).
        assert time.monotonic() - t0 < 600
        assert executor.client is None
    finally:
        executor.close()
    for pid in worker_pids:  # the local cluster's workers are gone
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


def test_dask_unreachable_or_malformed_address(distributed, monkeypatch):
    asked = []
    client = distributed.Client

    def spy(*args, **kwargs):  # the timeout the executor gives Dask, not how long it took here
        asked.append(kwargs.get("timeout"))
        return client(*args, **kwargs)

    monkeypatch.setattr(distributed, "Client", spy)
    t0 = time.monotonic()
    with pytest.raises(
        InvalidInputError, match=r"tcp://127\.0\.0\.1:1: no Dask scheduler answered within 1 s"
    ):
        DaskExecutor("tcp://127.0.0.1:1", connect_timeout=1)
    assert asked == [1] and time.monotonic() - t0 >= 1  # it waited its own second, not Dask's default
    for address in ("notanaddress", "foo://host:8786", "tcp://host:port"):
        with pytest.raises(InvalidInputError, match=r"not an address.*like tcp://host:8786"):
            DaskExecutor(address)


def test_dask_executor_arguments(distributed):
    with pytest.raises(InvalidInputError, match="exactly one"):
        DaskExecutor()
    with pytest.raises(InvalidInputError, match="exactly one"):
        DaskExecutor("tcp://127.0.0.1:8786", local_workers=2)
    with pytest.raises(InvalidInputError, match="positive integer, got 0"):
        DaskExecutor(local_workers=0)


def test_without_distributed_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed now fails
    with pytest.raises(InvalidInputError, match=r"pip install 'mprrt\[dask\]'"):
        DaskExecutor(local_workers=1)
