"""``runs.jsonl``: records in and out, interrupted lines, corrupt files, and resuming a sweep."""

from __future__ import annotations

import json
import math

import pytest

from mprrt.bench.config import config_from_dict
from mprrt.bench.runner import deterministic_view
from mprrt.bench.store import RUNS_FILE, RunStore, read_runs
from mprrt.bench.sweep import run_bench
from mprrt.errors import InvalidInputError


def rec(key: str, **fields) -> dict:
    return {"key": key, "status": "found", "cost": 1.5, **fields}


def lines(path) -> list[bytes]:
    return path.read_bytes().splitlines(keepends=True)


def test_round_trip_and_reopen(tmp_path):
    with RunStore(tmp_path / "out") as store:  # the folder is made on the first append
        assert store.records == {} and not store.path.exists()
        for k in ("a", "b", "c"):
            store.append(rec(k, trace={"iteration": [1, 2], "cost": [3.0, 2.5]}, spec={"seed": 1}))
        assert "b" in store and "z" not in store
    path = tmp_path / "out" / RUNS_FILE
    assert store.path == path
    got = read_runs(path)
    assert list(got) == ["a", "b", "c"]
    assert got["b"] == rec("b", trace={"iteration": [1, 2], "cost": [3.0, 2.5]}, spec={"seed": 1})
    # One compact JSON object a line, each ending in a newline.
    assert all(line.endswith(b"\n") and json.loads(line)["key"] for line in lines(path))
    assert len(lines(path)) == 3
    with RunStore(tmp_path / "out") as again:
        assert again.records == got
        again.append(rec("d"))
    assert list(read_runs(path)) == ["a", "b", "c", "d"]
    assert read_runs(path)["a"] == got["a"]


def test_last_record_of_a_key_wins_in_first_recorded_order(tmp_path):
    with RunStore(tmp_path) as store:
        store.append(rec("a", status="error"))
        store.append(rec("b"))
        store.append(rec("a", status="found", cost=0.5))
        assert store.records["a"]["status"] == "found"
    got = read_runs(tmp_path / RUNS_FILE)
    assert list(got) == ["a", "b"] and got["a"]["cost"] == 0.5 and got["a"]["status"] == "found"
    assert len(lines(tmp_path / RUNS_FILE)) == 3  # appended, never rewritten


@pytest.mark.parametrize(
    "tail",
    [b'{"key":"c","status":"fo', b'{"key":"c","status":"found"}', b"{", b"\xe2\x82"],
    ids=["half", "no-newline", "brace", "half-utf8"],
)
def test_a_last_line_cut_short_is_dropped_then_cut_off(tmp_path, tail):
    path = tmp_path / RUNS_FILE
    good = b'{"key":"a","status":"found"}\n{"key":"b","status":"error"}\n'
    path.write_bytes(good + tail)
    assert list(read_runs(path)) == ["a", "b"]
    assert path.read_bytes() == good + tail  # reading changes nothing
    with RunStore(tmp_path) as store:
        assert list(store.records) == ["a", "b"]
        store.append(rec("c"))
    assert path.read_bytes().startswith(good)
    assert [json.loads(line)["key"] for line in lines(path)] == ["a", "b", "c"]
    assert read_runs(path)["c"] == rec("c")


@pytest.mark.parametrize(
    ("middle", "what"),
    [
        (b"not json\n", "is not a JSON record"),
        (b"\n", "is not a JSON record"),
        (b"\xff\xfe\n", "is not a JSON record"),
        (b'{"key":"b","cost":NaN,\n', "is not a JSON record"),
        (b"[1, 2]\n", "is not a run record"),
        (b'{"status":"found"}\n', "is not a run record"),
        (b'{"key":7}\n', "is not a run record"),
    ],
)
def test_a_corrupt_line_inside_the_file_is_an_error_naming_it(tmp_path, middle, what):
    path = tmp_path / RUNS_FILE
    content = b'{"key":"a"}\n' + middle + b'{"key":"c"}\n'
    path.write_bytes(content)
    for call in (lambda: read_runs(path), lambda: RunStore(tmp_path)):
        with pytest.raises(InvalidInputError) as info:
            call()
        message = str(info.value)
        assert "\n" not in message
        assert message.startswith(f"{path}: line 2 ") and what in message
    assert path.read_bytes() == content  # a file it cannot read is left alone


def test_non_finite_numbers_are_written_as_null(tmp_path):
    nan, inf = float("nan"), float("inf")
    with RunStore(tmp_path) as store:
        store.append(rec("a", cost=nan, length=-inf, trace={"cost": [3.0, inf, nan]}, spans=(1.0, nan)))
        # What the store holds is what the file says, for a sweep that reports without rereading.
        assert store.records["a"]["cost"] is None and store.records["a"]["trace"]["cost"] == [3.0, None, None]
    text = (tmp_path / RUNS_FILE).read_text()
    assert "NaN" not in text and "Infinity" not in text
    got = read_runs(tmp_path / RUNS_FILE)["a"]
    assert got["cost"] is None and got["length"] is None
    assert got["trace"]["cost"] == [3.0, None, None] and got["spans"] == [1.0, None]
    assert got["status"] == "found"


def test_read_runs_of_a_missing_file_or_folder(tmp_path):
    with pytest.raises(InvalidInputError) as info:
        read_runs(tmp_path / RUNS_FILE)
    assert str(tmp_path / RUNS_FILE) in str(info.value) and "no such runs file" in str(info.value)
    with pytest.raises(InvalidInputError, match="runs file is a directory, not a regular file"):
        read_runs(tmp_path)
    (tmp_path / RUNS_FILE).write_bytes(b"")
    assert read_runs(tmp_path / RUNS_FILE) == {}
    assert RunStore(tmp_path).records == {}


# --- resuming a real sweep ------------------------------------------------------------------------


def test_sweep_resumes_reruns_what_is_missing_and_retries_failures(tmp_path):
    cfg = config_from_dict(
        {
            "seeds": 3,
            "budget": {"max_iterations": 2000},
            "maps": ["maze_small"],
            "primitives": ["CAR1"],
            "planners": ["rrt"],
        }
    )
    out = tmp_path / "out"
    path = out / RUNS_FILE

    def bench(**kw):
        return run_bench(cfg, out, jobs=1, report=False, progress=False, **kw)

    first = bench()
    assert (first.total, first.ran, first.skipped, first.failed) == (3, 3, 0, 0)
    records = read_runs(path)
    assert list(records) == [run.key for run in cfg.runs]
    for run in cfg.runs:
        r = records[run.key]
        assert r["spec"]["seed"] == run.data["seed"] and r["status"] in ("found", "not_found")
        assert r["iterations"] <= 2000 and (r["valid"] is True) == (r["status"] == "found")
    assert any(r["found"] for r in records.values())

    second = bench()
    assert (second.ran, second.skipped, second.failed) == (0, 3, 0)
    assert read_runs(path) == records and len(lines(path)) == 3

    # A lost line: exactly that run again, and with an iteration budget, the same result.
    kept = lines(path)
    path.write_bytes(kept[0] + kept[2])
    third = bench()
    assert (third.ran, third.skipped) == (1, 2)
    redone = json.loads(lines(path)[-1])
    assert redone["key"] == json.loads(kept[1])["key"]
    assert deterministic_view(redone) == deterministic_view(json.loads(kept[1]))

    # A record marked failed is kept unless asked, then run again; the others are not.
    now = [json.loads(line) for line in lines(path)]
    victim = now[0]["key"]
    now[0]["status"] = "error"
    path.write_text("".join(json.dumps(r) + "\n" for r in now))
    assert bench().ran == 0
    retried = bench(retry_failed=True)
    assert (retried.ran, retried.skipped, retried.failed) == (1, 2, 0)
    after = lines(path)
    assert len(after) == 4 and json.loads(after[-1])["key"] == victim
    final = read_runs(path)
    assert final[victim]["status"] != "error"
    assert deterministic_view(final[victim]) == deterministic_view(records[victim])
    assert {k: v for k, v in final.items() if k != victim} == {r["key"]: r for r in now if r["key"] != victim}
    assert bench(retry_failed=True).ran == 0
    assert not math.isnan(retried.wall_s) and retried.out == out and retried.reports == []
