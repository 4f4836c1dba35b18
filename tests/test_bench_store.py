"""``runs.jsonl``: records in and out, interrupted lines, corrupt files, and resuming a sweep."""

from __future__ import annotations

import json
import math
import warnings

import pytest

from mprrt.bench.config import config_from_dict
from mprrt.bench.runner import blank_record, deterministic_view
from mprrt.bench.store import (
    RUNS_FILE,
    MalformedRecord,
    MalformedRecordWarning,
    RunStore,
    read_run_file,
    read_runs,
)
from mprrt.bench.sweep import run_bench
from mprrt.errors import InvalidInputError

SPEC = config_from_dict({"maps": ["maze_small"], "primitives": ["CAR1"], "planners": ["rrt"]}).runs[0].data


def rec(key: str, **fields) -> dict:
    """A valid record (as JSON reads it back) under ``key``, with ``fields`` changed."""
    record = json.loads(json.dumps(blank_record(SPEC)))
    record.update({"key": key, "status": "found", "found": True, "valid": True, "cost": 1.5, **fields})
    return record


def line(record: dict) -> bytes:
    return (json.dumps(record, separators=(",", ":")) + "\n").encode()


def lines(path) -> list[bytes]:
    return path.read_bytes().splitlines(keepends=True)


def test_round_trip_and_reopen(tmp_path):
    with RunStore(tmp_path / "out") as store:  # the folder is made on the first append
        assert store.records == {} and not store.path.exists()
        for k in ("a", "b", "c"):
            store.append(rec(k, trace={"iteration": [1, 2], "cost": [3.0, 2.5]}, note={"seed": 1}))
        assert "b" in store and "z" not in store
    path = tmp_path / "out" / RUNS_FILE
    assert store.path == path
    got = read_runs(path)
    assert list(got) == ["a", "b", "c"]
    assert got["b"] == rec("b", trace={"iteration": [1, 2], "cost": [3.0, 2.5]}, note={"seed": 1})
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
    [b'{"key":"c","status":"fo', line(rec("c"))[:-1], b"{", b"\xe2\x82"],
    ids=["half", "no-newline", "brace", "half-utf8"],
)
def test_a_last_line_cut_short_is_dropped_then_cut_off(tmp_path, tail):
    path = tmp_path / RUNS_FILE
    good = line(rec("a")) + line(rec("b", status="error"))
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
    "middle",
    [b"not json\n", b"\n", b"\xff\xfe\n", b'{"key":"b","cost":NaN,\n', b'{"key":"b","cost":NaN}\n',
     b'{"key":"b","key":"b"}\n', b'{"key":' + b"[" * 150 + b"]" * 150 + b"}\n"],
    ids=["text", "blank", "not-utf8", "cut", "nan", "key-twice", "deep"],
)  # fmt: skip
def test_a_line_that_is_not_json_is_an_error_naming_it(tmp_path, middle):
    path = tmp_path / RUNS_FILE
    content = line(rec("a")) + middle + line(rec("c"))
    path.write_bytes(content)
    for call in (lambda: read_runs(path), lambda: RunStore(tmp_path)):
        with pytest.raises(InvalidInputError) as info:
            call()
        message = str(info.value)
        assert "\n" not in message
        assert message.startswith(f"{path}: line 2 ") and "is not a JSON record" in message
    assert path.read_bytes() == content  # a file it cannot read is left alone


@pytest.mark.parametrize(
    ("middle", "what"),
    [
        (b"[1, 2]\n", "expected a JSON object (a run record), got [1, 2]"),
        (b'{"status":"found"}\n', "key: missing"),
        (b'{"key":7}\n', "key: expected a non-empty string"),
        (line({k: v for k, v in rec("b").items() if k != "spec"}), "spec: missing"),
        (line(rec("b", spec="x")), "spec: expected a mapping, got 'x'"),
        (line(rec("b", spec={**SPEC, "planner": {**SPEC["planner"], "name": 3}})), "spec.planner.name: expected a string, got 3"),
        (line(rec("b", spec={**SPEC, "budget": {"time_limit": 0, "max_iterations": None}})), "spec.budget.time_limit"),
        (line(rec("b", timing=[])), "timing: expected a mapping, got []"),
        (line(rec("b", cost="cheap")), "cost: expected a finite number or null, got 'cheap'"),
        (line(rec("b", cost=12345.5)).replace(b"12345.5", b"1e400"), "cost: expected a finite number or null, got inf"),
        (line(rec("b", trace={"iteration": [1], "cost": ["x"]})), "trace.cost[0]"),
        (line(rec("b", format="mprrt-bench-run/2")), "format: expected 'mprrt-bench-run/1'"),
    ],
)  # fmt: skip
def test_a_line_that_is_no_valid_record_is_skipped_with_a_warning_and_kept(tmp_path, middle, what):
    path = tmp_path / RUNS_FILE
    content = line(rec("a")) + middle + line(rec("c"))
    path.write_bytes(content)
    with pytest.warns(MalformedRecordWarning) as caught:
        found = read_run_file(path)
    assert list(found.records) == ["a", "c"]
    assert len(found.malformed) == 1 and found.malformed[0].line == 2 and what in found.malformed[0].problem
    (warning,) = caught
    message = str(warning.message)
    assert message.startswith(f"{path}: line 2 is not a valid run record (") and what in message
    assert "\n" not in message and "left in the file" in message
    with pytest.warns(MalformedRecordWarning):
        with RunStore(tmp_path) as store:
            assert list(store.records) == ["a", "c"] and store.malformed == found.malformed
            store.append(rec("d"))
    assert path.read_bytes() == content + line(rec("d"))  # the line stays where it was


def test_many_malformed_lines_warn_ten_times_then_once(tmp_path):
    path = tmp_path / RUNS_FILE
    path.write_bytes(line(rec("a")) + b'{"key":7}\n' * 25 + line(rec("b")))
    with pytest.warns(MalformedRecordWarning) as caught:
        found = read_run_file(path)
    assert list(found.records) == ["a", "b"] and len(found.malformed) == 25
    assert found.malformed[-1] == MalformedRecord(26, found.malformed[0].problem)
    assert len(caught) == 11 and "from line 12 on" in str(caught[-1].message)


def test_an_overlong_line_is_skipped_without_holding_it(tmp_path, monkeypatch):
    import mprrt.bench.store as store_module

    limit = 2 * len(line(rec("a")))
    monkeypatch.setattr(store_module, "MAX_RECORD_BYTES", limit)
    path = tmp_path / RUNS_FILE
    long = line(rec("b", message="x" * 5 * limit))
    path.write_bytes(line(rec("a")) + long + line(rec("c")) + b"x" * 3 * limit)  # and a long tail cut short
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        found = read_run_file(path)
    assert list(found.records) == ["a", "c"] and f"longer than {limit} bytes" in found.malformed[0].problem
    assert len(caught) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with RunStore(tmp_path) as store:
            store.append(rec("d"))
    assert path.read_bytes() == line(rec("a")) + long + line(rec("c")) + line(rec("d"))


def test_non_finite_numbers_are_written_as_null(tmp_path):
    nan, inf = float("nan"), float("inf")
    with RunStore(tmp_path) as store:
        store.append(rec("a", cost=nan, length=-inf, trace={"iteration": [1, 2, 3], "cost": [3.0, inf, nan]},
                         spans=(1.0, nan)))  # fmt: skip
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
