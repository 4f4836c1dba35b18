"""The bench's hostile inputs (issue 24, "Trust, round two"): one row per case, none may hang,
fork without end, grow without bound or end in a traceback.

Command-line rows run ``main`` on files made in ``tmp_path``: a refused input is exit 2, one line
on stderr naming the file (and the field), nothing written; a malformed record of
``runs.jsonl`` is skipped: exit 0, one warning line naming the file and the line, the line left
as it was, and the report counting it. API rows check what the command line cannot show: how
many workers start, and what a 1,000,000-run config costs before its first run.

Every test runs under an alarm (:data:`HANG_GUARD_S`): a FIFO that blocks an open is a failure,
not a hung suite. Nothing here plans (the runs are recorded beforehand, or stand-ins run them),
and nothing depends on the machine's speed.
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import pytest

from mprrt._guard import OutputRefused, command_outputs
from mprrt.bench.config import config_from_dict, load_config
from mprrt.bench.executors import LocalPool, SweepExecutor
from mprrt.bench.runner import blank_record
from mprrt.bench.store import RUNS_FILE, RunStore
from mprrt.bench.sweep import run_bench
from mprrt.cli import main
from mprrt.errors import InvalidInputError

executors_module = importlib.import_module("mprrt.bench.executors")

HANG_GUARD_S = 60
#: The documented maximum of worker processes: 4 per core (README, "Benchmark sweeps").
MAX_JOBS = 4 * (os.cpu_count() or 1)
#: A config of two runs that every folder below has recorded (as errors: nothing plans).
CONFIG = {"seeds": 2, "budget": {"max_iterations": 50}, "maps": ["maze_small"], "primitives": ["CAR1"],
          "planners": ["rrt"]}  # fmt: skip
#: What a config of MAX_RUNS runs is: 2 maps x 5 sets x 100,000 seeds.
MILLION = {"seeds": 100_000, "budget": {"max_iterations": 200}, "maps": ["maze_small", "maze_large"],
           "primitives": ["CAR1", "CAR2", "CAR3", "CAR4", "TURTLE1"], "planners": ["rrt"]}  # fmt: skip


class Hung(Exception):
    pass


@pytest.fixture(autouse=True)
def hang_guard():
    def alarm(signum, frame):
        raise Hung(f"no answer within {HANG_GUARD_S} s: the call hung")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(HANG_GUARD_S)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


# --- the folders and files the rows start from -------------------------------------------------


def config_file(tmp_path: Path, doc: dict | str, name: str = "c.yaml") -> Path:
    f = tmp_path / name
    f.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return f


def record_line(record: dict) -> bytes:
    return (json.dumps(record, separators=(",", ":")) + "\n").encode()


def recorded_sweep(tmp_path: Path, *extra: bytes) -> Path:
    """``tmp_path/out`` with CONFIG's runs recorded (as errors, so nothing runs again) and
    ``extra`` lines after them."""
    out = tmp_path / "out"
    out.mkdir()
    lines = [record_line(blank_record(spec.data)) for spec in config_from_dict(CONFIG).runs]
    (out / RUNS_FILE).write_bytes(b"".join(lines[:1] + list(extra) + lines[1:]))
    return out


def a_record(**changed) -> dict:
    """A valid record of a run no config here has, with ``changed`` fields (None: removed)."""
    spec = dict(config_from_dict({**CONFIG, "seeds": [99]}).runs[0].data)
    record = json.loads(json.dumps(blank_record(spec)))
    for key, value in changed.items():
        if value is None:
            del record[key]
        else:
            record[key] = value
    return record


def fifo(path: Path) -> Path:
    os.mkfifo(path)
    return path


def snapshot(folder: Path) -> dict[str, bytes | None]:
    """Every file under ``folder`` and its bytes (None for what is not a regular file)."""
    if not folder.exists():
        return {}
    return {
        str(p.relative_to(folder)): p.read_bytes() if p.is_file() else None
        for p in sorted(folder.rglob("*"))
        if not p.is_dir() or p.is_symlink()
    }


# --- command-line rows ---------------------------------------------------------------------------


@dataclass
class Row:
    """A command line on files made by ``make(tmp_path) -> argv``, and its one-line answer."""

    make: Callable[[Path], list[str]]
    words: tuple[str, ...]  # what the line must say (besides the file's name, "{path}" in argv)
    skipped: int = 0  # > 0: exit 0, that many "skipped" warnings, and the report's count
    needs: tuple[str, ...] = field(default=())  # modules the row needs (extras)


def _fifo_config(t):
    return ["bench", str(fifo(t / "c.yaml")), "--out", str(t / "out")]


def _devzero_map(t):
    return ["bench", str(config_file(t, {**CONFIG, "maps": [{"map": "/dev/zero", "start": [0, 0], "goal": [1, 1]}]})),
            "--out", str(t / "out")]  # fmt: skip


def _fifo_map_image(t):
    (t / "m.yaml").write_text("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                              "occupied_thresh: 0.65\nfree_thresh: 0.2\n")  # fmt: skip
    fifo(t / "m.pgm")
    cfg = config_file(t, {**CONFIG, "maps": [{"map": "m.yaml", "start": [0.1, 0.1], "goal": [0.2, 0.2]}]})
    return ["bench", str(cfg), "--out", str(t / "out")]


def _fifo_set(t):
    fifo(t / "set.json")
    return ["bench", str(config_file(t, {**CONFIG, "primitives": ["set.json"]})), "--out", str(t / "out")]


def _resume(t, runs: Callable[[Path], object]):
    out = t / "out"
    out.mkdir()
    runs(out / RUNS_FILE)
    return ["bench", str(config_file(t, CONFIG)), "--out", str(out), "--jobs", "1", "--no-progress"]


def _report(t, runs: Callable[[Path], object]):
    out = t / "out"
    out.mkdir()
    runs(out / RUNS_FILE)
    return ["bench", "report", str(out)]


def _devzero(p: Path) -> None:
    p.symlink_to("/dev/zero")


def _jobs(*argv: str):
    def make(t):
        return [a.format(cfg=config_file(t, CONFIG), out=t / "out") for a in argv]

    return make


def _option(planner: dict):
    def make(t):
        return ["bench", str(config_file(t, {**CONFIG, "planners": [planner]})), "--out", str(t / "out")]

    return make


def _malformed_report(record: dict | list | int):
    return lambda t: ["bench", "report", str(recorded_sweep(t, record_line(record)))]


def _malformed_resume(record: dict):
    def make(t):
        out = recorded_sweep(t, record_line(record))
        return ["bench", str(config_file(t, CONFIG)), "--out", str(out), "--jobs", "1", "--no-progress"]

    return make


ROWS = {
    # 3. A file that is not a regular file: refused before it is opened, saying what it is.
    "config is a FIFO": Row(_fifo_config, ("c.yaml", "benchmark config is a FIFO")),
    "config map is /dev/zero": Row(_devzero_map, ("maps[0].map", "/dev/zero", "is a character device")),
    "config map's image is a FIFO": Row(_fifo_map_image, ("maps[0].map", "m.pgm", "is a FIFO")),
    "config set named by a FIFO": Row(_fifo_set, ("primitives[0].set", "set.json", "is a FIFO")),
    "runs.jsonl a FIFO, resumed sweep": Row(lambda t: _resume(t, fifo), ("runs.jsonl", "runs file is a FIFO")),
    "runs.jsonl a FIFO, bench report": Row(lambda t: _report(t, fifo), ("runs.jsonl", "runs file is a FIFO")),
    "runs.jsonl /dev/zero, resumed sweep": Row(lambda t: _resume(t, _devzero), ("runs.jsonl", "character device")),
    "runs.jsonl /dev/zero, bench report": Row(lambda t: _report(t, _devzero), ("runs.jsonl", "character device")),
    "runs.jsonl a folder, resumed sweep": Row(lambda t: _resume(t, Path.mkdir), ("runs.jsonl", "is a directory")),
    "runs.jsonl a folder, bench report": Row(lambda t: _report(t, Path.mkdir), ("runs.jsonl", "is a directory")),
    # 4. Resource caps: a job count past the maximum is one line, before any worker starts.
    "--jobs 1000000000": Row(_jobs("bench", "{cfg}", "--out", "{out}", "--jobs", "1000000000"),
                             ("jobs (--jobs) 1000000000", f"maximum of {MAX_JOBS}", "per core")),
    "--jobs -3": Row(_jobs("bench", "{cfg}", "--out", "{out}", "--jobs", "-3"), ("jobs", "positive", "-3")),
    "reproduce --jobs 1000000000": Row(_jobs("reproduce", "--out", "{out}", "--jobs", "1000000000"),
                                       ("jobs (--jobs) 1000000000", f"maximum of {MAX_JOBS}")),
    "bench reproduce --jobs 1000000000": Row(_jobs("bench", "reproduce", "--out", "{out}", "--jobs", "1000000000"),
                                             ("jobs (--jobs) 1000000000", f"maximum of {MAX_JOBS}")),
    "--dask-local 1000000000": Row(_jobs("bench", "{cfg}", "--out", "{out}", "--dask-local", "1000000000"),
                                   ("local Dask workers (--dask-local) 1000000000", f"maximum of {MAX_JOBS}")),
    # 5. A record of runs.jsonl that fails its schema: skipped, named by its line, left, counted.
    "record without spec, bench report": Row(_malformed_report(a_record(spec=None)), ("line 2", "spec: missing"), 1),
    "record with spec of the wrong type, bench report": Row(
        _malformed_report(a_record(spec=["maze_small"])), ("line 2", "spec: expected a mapping"), 1),
    "record with timing of the wrong type, bench report": Row(
        _malformed_report(a_record(timing="fast")), ("line 2", "timing: expected a mapping, got 'fast'"), 1),
    "record with a numeric key, bench report": Row(_malformed_report(a_record(key=7)), ("line 2", "key"), 1),
    "record that is a list, bench report": Row(_malformed_report([1, 2]), ("line 2", "JSON object"), 1),
    "record without spec, resumed sweep": Row(_malformed_resume(a_record(spec=None)), ("line 2", "spec: missing"), 1),
    "record with a planner of the wrong type, resumed sweep": Row(
        _malformed_resume(a_record(spec={**a_record()["spec"], "planner": "rrt"})),
        ("line 2", "spec.planner: expected a mapping, got 'rrt'"), 1),
    "record with a cost of the wrong type, resumed sweep": Row(
        _malformed_resume(a_record(cost="cheap")), ("line 2", "cost: expected a finite number"), 1),
    # 6. A planner option of the wrong type names the option and what it expects.
    "delta_s: fast": Row(_option({"planner": "sst", "options": {"delta_s": "fast"}}),
                         ("planners[0].options.delta_s", "must be a finite number", "'fast'")),
    "no_repeat: 'yes'": Row(_option({"planner": "rrt", "options": {"no_repeat": "yes"}}),
                            ("planners[0].options.no_repeat", "must be true or false")),
    "heading_bins: 2.5": Row(_option({"planner": "lattice", "options": {"heading_bins": 2.5}}),
                             ("planners[0].options.heading_bins", "must be an integer", "2.5")),
    "delta_s: -1": Row(_option({"planner": "sst", "options": {"delta_s": -1}}),
                       ("planners[0].options.delta_s", "greater than 0")),
    "oc.RRT goal_bias: fast": Row(_option({"planner": "oc.RRT", "options": {"goal_bias": "fast"}}),
                                  ("planners[0].options.goal_bias", "must be a number", "'fast'"), needs=("ompl",)),
}  # fmt: skip


@pytest.mark.parametrize("name", list(ROWS))
def test_command_line_row(name, tmp_path, capsys):
    row = ROWS[name]
    for module in row.needs:
        pytest.importorskip(module)
    argv = row.make(tmp_path)
    out_dir = tmp_path / "out"
    before = snapshot(out_dir)
    code = main(argv)
    out, err = capsys.readouterr()
    lines = err.splitlines()
    if not row.skipped:
        assert code == 2, (out, err)
        assert len(lines) == 1 and err.startswith("mprrt: error: "), err
        assert out == ""
        assert snapshot(out_dir) == before, "something was written"
    else:
        assert code == 0, (out, err)
        assert len(lines) == row.skipped and all(line.startswith("warning: ") for line in lines), err
        assert all("runs.jsonl" in line and "skipped, and left in the file" in line for line in lines), err
        runs = snapshot(out_dir)[RUNS_FILE]
        assert runs == before[RUNS_FILE], "runs.jsonl was changed"
        assert "malformed line of runs.jsonl skipped" in out, out
        report = (out_dir / "REPORT.md").read_text()
        assert f"{row.skipped} line of `runs.jsonl` was skipped" in report
    for word in row.words:
        assert word in err, (word, err)


# --- API rows ------------------------------------------------------------------------------------


def test_appending_refuses_a_fifo_that_replaced_runs_jsonl(tmp_path):
    store = RunStore(tmp_path)  # nothing recorded yet: the file is opened on the first append
    fifo(tmp_path / RUNS_FILE)
    with pytest.raises(
        InvalidInputError, match=r"runs\.jsonl: runs file is a FIFO \(named pipe\), not a regular file"
    ):
        store.append(a_record())
    store.close()


def test_appending_asks_whether_the_command_may_write_runs_jsonl(tmp_path):
    (tmp_path / RUNS_FILE).write_bytes(record_line(a_record()))
    with command_outputs():  # a command that names no output: an existing file is not its to change
        store = RunStore(tmp_path)
        with pytest.raises(OutputRefused, match=r"refusing to write .*runs\.jsonl: it exists"):
            store.append(a_record(key="0123456789abcdef"))
        store.close()
    assert (tmp_path / RUNS_FILE).read_bytes() == record_line(a_record())
    with command_outputs(named_dirs=[tmp_path]):  # --out DIR: the sweep's own file
        with RunStore(tmp_path) as store:
            store.append(a_record(key="0123456789abcdef"))
    assert (tmp_path / RUNS_FILE).read_bytes().count(b"\n") == 2


class _CountingPool(executors_module._Pool):
    made: ClassVar[list] = []

    def __init__(self, workers: int) -> None:
        super().__init__(workers)
        type(self).made.append(self)


def test_a_local_pool_starts_no_more_workers_than_runs(monkeypatch):
    monkeypatch.setattr(executors_module, "_Pool", _CountingPool)
    monkeypatch.setattr(_CountingPool, "made", [])
    with LocalPool(MAX_JOBS) as pool:
        assert sorted(pool.imap_unordered(abs, [-1, -2])) == [(-2, 2), (-1, 1)]
    assert [len(p.context.processes) for p in _CountingPool.made] == [2]
    assert list(LocalPool(2).imap_unordered(abs, iter([]))) == [] and len(_CountingPool.made) == 1


class _Recorder(SweepExecutor):
    """Stands in for an executor: runs nothing, records a blank record per run (an error)."""

    inherits_core = False
    made: ClassVar[list] = []

    def __init__(self, *args, local_workers=None, **kwargs) -> None:
        self.local_workers = local_workers
        self.taken = 0
        type(self).made.append(self)

    def imap_unordered(self, fn, items, *args):
        for spec in items:
            self.taken += 1
            yield spec, blank_record(spec.data)


def test_a_local_dask_cluster_gets_no_more_workers_than_runs(tmp_path, monkeypatch):
    dask_module = importlib.import_module("mprrt.bench.dask_executor")
    monkeypatch.setattr(dask_module, "DaskExecutor", _Recorder)
    monkeypatch.setattr(_Recorder, "made", [])
    summary = run_bench(config_from_dict(CONFIG), tmp_path, dask_local=MAX_JOBS, report=False, progress=False)
    assert summary.ran == 2 and [e.local_workers for e in _Recorder.made] == [2]
    # All recorded: no cluster at all.
    assert run_bench(config_from_dict(CONFIG), tmp_path, dask_local=2, report=False).ran == 0
    assert len(_Recorder.made) == 1


class _Stop(Exception):
    pass


class _FirstRunOnly(SweepExecutor):
    """Takes the sweep's first run, then stops the sweep: what the sweep did until then is what
    its first run waited for. ``made`` counts the specs made (by the counting grid below)."""

    inherits_core = False
    made: ClassVar[list[int]] = [0]

    def imap_unordered(self, fn, items, *args):
        spec = next(iter(items))
        self.first, self.made_before_first = spec, self.made[0]
        yield spec, blank_record(spec.data)
        raise _Stop


def test_a_million_runs_cost_no_memory_before_the_first_run(tmp_path, monkeypatch):
    from mprrt.bench.config import RunGrid

    real = RunGrid._spec

    def counted(self, *args):
        _FirstRunOnly.made[0] += 1
        return real(self, *args)

    monkeypatch.setattr(RunGrid, "_spec", counted)
    monkeypatch.setattr(_FirstRunOnly, "made", [0])
    cfg = config_file(tmp_path, MILLION)
    tracemalloc.start()
    try:
        config = load_config(cfg)
        assert len(config.runs) == 1_000_000
        executor = _FirstRunOnly()
        with pytest.raises(_Stop):
            run_bench(config, tmp_path / "out", executor=executor, report=False, progress=False)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # Before: every run's spec was made (1,000,000 of them, over 1 GB) before any ran.
    assert executor.made_before_first == 1 and executor.first == config.runs[0]
    assert peak < 50e6, f"{peak / 1e6:.0f} MB before the first run"
    assert (tmp_path / "out" / RUNS_FILE).read_bytes().count(b"\n") == 1
    # Resuming: the recorded run is passed over, and the next one is the first to run.
    _FirstRunOnly.made[0] = 0
    executor = _FirstRunOnly()
    with pytest.raises(_Stop):
        run_bench(config, tmp_path / "out", executor=executor, report=False, progress=False)
    assert executor.first == config.runs[1] and executor.made_before_first == 2


def test_the_sweep_streams_its_runs_and_counts_what_it_passed_over(tmp_path):
    config = config_from_dict({**CONFIG, "seeds": 50})
    executor = _Recorder()
    summary = run_bench(config, tmp_path, executor=executor, report=False, progress=False)
    assert (summary.total, summary.ran, summary.skipped, executor.taken) == (50, 50, 0, 50)
    again = run_bench(config, tmp_path, executor=_Recorder(), report=False)
    assert (again.total, again.ran, again.skipped) == (50, 0, 50)
