"""``mprrt bench``: sweeps that resume, survive Ctrl-C and kill -9, and record crashes and timeouts.

The timeouts are hang guards, not speed assertions.
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import Future
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import pytest

from mprrt.bench import executors as executors_module
from mprrt.bench.config import config_from_dict, load_config
from mprrt.bench.executors import LocalPool, Serial
from mprrt.bench.runner import deterministic_view
from mprrt.bench.store import read_runs
from mprrt.bench.sweep import run_bench
from mprrt.cli import main

runner_module = importlib.import_module("mprrt.bench.runner")

MPRRT = str(Path(sys.executable).with_name("mprrt"))
HANG_GUARD_S = 120
ROOT = Path(__file__).resolve().parents[1]

# 16 runs of about a tenth of a second each: long enough to interrupt half way.
SLOW = """\
seeds: 8
budget: {max_iterations: 60000}
maps: [maze_small]
primitives: [CAR1]
planners: [sst, {planner: rrt, budget: {max_iterations: 3000}, label: rrt}]
"""


def tiny(seeds: int = 3, **extra) -> dict:
    return {
        "seeds": seeds,
        "budget": {"max_iterations": 3000},
        "maps": ["maze_small"],
        "primitives": ["CAR1"],
        "planners": ["rrt"],
        **extra,
    }


@pytest.fixture(scope="module", autouse=True)
def warm_cache():
    """Compile the kernels used below once, into this session's cache, which subprocesses share."""
    warm = "import mprrt; mprrt.warmup('rrt', 'sst')"
    subprocess.run([sys.executable, "-c", warm], check=True, capture_output=True, timeout=600)


def _lines(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def _start(*argv: str) -> subprocess.Popen:
    return subprocess.Popen(
        [MPRRT, *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, so that a kill reaches its workers too
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def _wait_for_lines(proc: subprocess.Popen, runs: Path, at_least: int) -> None:
    deadline = time.monotonic() + HANG_GUARD_S
    while not (runs.exists() and runs.read_text().count("\n") >= at_least):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "timed out waiting for the sweep to record runs"
        time.sleep(0.02)


def _finish(proc: subprocess.Popen) -> str:
    try:
        _, err = proc.communicate(timeout=HANG_GUARD_S)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise AssertionError("mprrt bench did not stop") from None
    return err


@pytest.mark.parametrize("how", ["ctrl-c", "kill -9"])
def test_a_killed_sweep_resumes_with_only_the_missing_runs(tmp_path, how):
    config = tmp_path / "sweep.yaml"
    config.write_text(SLOW)
    out = tmp_path / "out"
    runs = out / "runs.jsonl"
    total = len(load_config(config).runs)
    proc = _start("bench", str(config), "--out", str(out), "--jobs", "2", "--no-progress")
    _wait_for_lines(proc, runs, 4)
    if how == "ctrl-c":
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole group
        err = _finish(proc)
        assert proc.returncode == 130, err
        assert err == "mprrt: interrupted\n"
    else:
        os.killpg(proc.pid, signal.SIGKILL)
        _finish(proc)
    text = runs.read_text()
    whole = text[: text.rfind("\n") + 1]  # after kill -9 a last line may be cut short
    before = [json.loads(line) for line in whole.splitlines()]
    assert 4 <= len(before) < total, "the sweep was not stopped half way"
    if how == "ctrl-c":
        assert text == whole  # Ctrl-C lands between records, never inside one

    summary = run_bench(load_config(config), out, jobs=2, progress=False, report=False)
    assert (summary.skipped, summary.ran, summary.failed) == (len(before), total - len(before), 0)
    after = _lines(runs)
    assert after[: len(before)] == before  # what was recorded stays as it was
    keys = [r["key"] for r in after]
    assert len(keys) == len(set(keys)) == total
    assert {r["key"] for r in after} == {s.key for s in load_config(config).runs}
    assert all(r["status"] == "found" and r["valid"] for r in after if r["spec"]["planner"]["name"] == "rrt")


def test_a_repeated_sweep_runs_nothing_and_records_equal_a_fresh_one(tmp_path):
    config = config_from_dict(tiny())
    first = run_bench(config, tmp_path / "a", executor=Serial(), report=False)
    again = run_bench(config, tmp_path / "a", executor=Serial(), report=False)
    assert (first.ran, again.ran, again.skipped) == (3, 0, 3)
    other = run_bench(config, tmp_path / "b", executor=LocalPool(2), report=False)
    assert other.ran == 3

    def view(folder):
        return sorted((deterministic_view(r) for r in read_runs(folder / "runs.jsonl").values()),
                      key=lambda r: r["key"])  # fmt: skip

    assert view(tmp_path / "a") == view(tmp_path / "b")
    assert all(r["found"] and r["valid"] for r in view(tmp_path / "a"))


def _dies_on_seed_1(real):
    def plan(problem, data, timeout):
        if data["seed"] == 1:
            os._exit(9)  # the worker process dies, as in a segfault or the OOM killer
        return real(problem, data, timeout)

    return plan


def test_a_run_that_kills_its_worker_is_recorded_as_crashed_and_the_sweep_goes_on(tmp_path, monkeypatch):
    # The pool's workers are forked from this process, so they see the patched planner. The
    # pool holds 4 runs at a time: the crash makes suspects of those, and the rest run in a new pool.
    monkeypatch.setattr(runner_module, "_mprrt_plan", _dies_on_seed_1(runner_module._mprrt_plan))
    summary = run_bench(config_from_dict(tiny(seeds=10)), tmp_path, executor=LocalPool(2), report=False)
    records = read_runs(tmp_path / "runs.jsonl")
    by_seed = {r["spec"]["seed"]: r for r in records.values()}
    assert summary.ran == 10 and summary.failed == 1 and len(records) == 10
    assert by_seed[1]["status"] == "crashed" and "died" in by_seed[1]["error"]
    assert all(by_seed[s]["status"] == "found" and by_seed[s]["valid"] for s in by_seed if s != 1)
    # A retry runs the crashed run again, and only it.
    monkeypatch.undo()
    again = run_bench(config_from_dict(tiny(seeds=10)), tmp_path, executor=LocalPool(2), report=False,
                      retry_failed=True)  # fmt: skip
    assert (again.ran, again.skipped) == (1, 9)
    assert read_runs(tmp_path / "runs.jsonl")[by_seed[1]["key"]]["status"] == "found"


class _PoolThatBreaksBeforeASubmit:
    """Stands in for the local pool: the first pool breaks just before its fourth run is handed over.

    This is the race in which a worker dies between the pool's last finished run and the next
    submission, which a real pool meets only by chance.
    """

    made = 0

    def __init__(self, workers):
        type(self).made += 1
        self.first = type(self).made == 1
        self.submitted = 0
        self.pool = self

    def submit(self, fn, item, *args):
        self.submitted += 1
        if self.first and self.submitted == 4:
            raise BrokenProcessPool("a child process terminated abruptly")
        future = Future()
        future.set_result(fn(item, *args))
        return future

    def shutdown(self, *args, **kwargs):
        pass

    def stop(self):
        pass


def test_a_pool_that_breaks_between_runs_loses_none_and_runs_none_twice(monkeypatch):
    monkeypatch.setattr(executors_module, "_Pool", _PoolThatBreaksBeforeASubmit)
    monkeypatch.setattr(_PoolThatBreaksBeforeASubmit, "made", 0)
    results = list(LocalPool(2).imap_unordered(lambda x: 10 * x, range(9)))
    assert sorted(results) == [(i, 10 * i) for i in range(9)]
    assert _PoolThatBreaksBeforeASubmit.made == 2  # the sweep went on in a new pool


@pytest.mark.parametrize("executor", ["serial", "pool"])
def test_a_run_past_its_timeout_is_recorded_as_such(tmp_path, monkeypatch, executor):
    real = runner_module._mprrt_plan

    def hangs(problem, data, timeout):
        if data["seed"] == 0:
            while True:  # a planner that never looks at its clock
                time.sleep(0.01)
        return real(problem, data, timeout)

    monkeypatch.setattr(runner_module, "_mprrt_plan", hangs)
    config = config_from_dict(tiny(seeds=2, timeout=1.0))
    chosen = Serial() if executor == "serial" else LocalPool(2)
    summary = run_bench(config, tmp_path, executor=chosen, report=False)
    by_seed = {r["spec"]["seed"]: r for r in read_runs(tmp_path / "runs.jsonl").values()}
    assert by_seed[0]["status"] == "timeout" and "timeout of 1 s" in by_seed[0]["error"]
    # The sweep went on to seed 1, which 3,000 iterations of rrt find in a small part of its
    # second; only on a machine too busy for that is it a timeout too, never an error.
    if by_seed[1]["status"] != "timeout":
        assert by_seed[1]["status"] == "found" and by_seed[1]["valid"]
    assert summary.failed == 1 + (by_seed[1]["status"] == "timeout")


def test_an_iteration_budget_gets_the_timeout_as_its_clock(tmp_path):
    # 10 million iterations cannot finish in a fifth of a second: the run is a timeout.
    config = config_from_dict(tiny(seeds=1, timeout=0.2, planners=[{"planner": "sst",
                                   "budget": {"max_iterations": 10_000_000}}]))  # fmt: skip
    run_bench(config, tmp_path, executor=Serial(), report=False)
    (record,) = read_runs(tmp_path / "runs.jsonl").values()
    assert record["status"] == "timeout" and record["termination"] == "time"


def test_progress_bar_counts_runs_and_failures(tmp_path, capsys):
    run_bench(config_from_dict(tiny(seeds=2)), tmp_path, executor=Serial(), report=False, progress=True)
    err = capsys.readouterr().err
    assert "bench" in err and "2/2" in err and "failed=0" in err


def test_path_files_and_figures_of_every_run(tmp_path):
    config = config_from_dict(tiny(seeds=2, outputs={"paths": True, "figures": True}))
    run_bench(config, tmp_path, executor=Serial(), report=False)
    from PIL import Image

    import mprrt

    world = mprrt.load_map("maze_small")
    for record in read_runs(tmp_path / "runs.jsonl").values():
        doc = json.loads((tmp_path / record["path_file"]).read_text())
        assert record["path_file"] == f"paths/{record['key']}.json"
        assert mprrt.validate_document(doc, world).ok
        assert doc["cost"] == pytest.approx(record["cost"])
        with Image.open(tmp_path / record["figure"]) as img:
            assert img.format == "PNG" and img.size[0] > 300


def test_the_example_config_loads_as_the_issue_asks():
    config = load_config(ROOT / "examples" / "bench_paper.yaml")
    runs = config.runs
    assert len(runs) == 2 * 4 * 3 * 5
    assert {r.data["map"]["label"] for r in runs} == {"maze_small", "maze_large"}
    assert {r.data["planner"]["name"] for r in runs} == {"rrt", "sst", "lattice"}
    assert len({r.key for r in runs}) == len(runs)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["bench", "missing.yaml", "--out", "{tmp}/o"], "No such file"),
        (["bench", "{cfg}"], "--out DIR"),
        (["bench", "{cfg}", "extra", "--out", "{tmp}/o"], "unexpected"),
        (["bench", "report"], "give the sweep's folder"),
        (["bench", "report", "{tmp}/nothing"], "no such runs file"),
        (["bench", "{cfg}", "--out", "{tmp}/o", "--jobs", "0"], "jobs"),
        (["bench", "{cfg}", "--out", "{tmp}/o", "--times", "1,x"], "--times"),
        (["bench", "{cfg}", "--out", "{tmp}/o", "--times", "nan"], "--times"),
        (["bench", "{cfg}", "--out", "{tmp}/o", "--jobs", "2", "--dask-local", "2"], "not allowed"),
        (["bench", "reproduce", "--out", "{tmp}/o", "--dask-local", "2"], "--jobs"),
    ],
)
def test_bad_command_lines_are_one_line_and_exit_2(tmp_path, capsys, argv, message):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(json.dumps(tiny(seeds=1)))
    argv = [a.format(tmp=tmp_path, cfg=cfg) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not (tmp_path / "o" / "runs.jsonl").exists()


def test_the_command_line_runs_a_sweep_on_a_local_dask_cluster(tmp_path, capsys):
    pytest.importorskip("distributed")
    cfg = tmp_path / "c.yaml"
    cfg.write_text(json.dumps(tiny(seeds=2)))
    assert (
        main(["bench", str(cfg), "--out", str(tmp_path / "dask"), "--dask-local", "1", "--no-progress"]) == 0
    )
    assert main(["bench", str(cfg), "--out", str(tmp_path / "pool"), "--jobs", "1", "--no-progress"]) == 0
    assert "2 runs in" in capsys.readouterr().out

    def view(folder):
        return sorted((deterministic_view(r) for r in read_runs(folder / "runs.jsonl").values()),
                      key=lambda r: r["key"])  # fmt: skip

    assert view(tmp_path / "dask") == view(tmp_path / "pool")
    assert {r["status"] for r in view(tmp_path / "dask")} == {"found"}
