"""Fuzzing the bench's readers: bench configs and ``runs.jsonl``; only the project's errors come out.

As ``tests/test_fuzz.py`` does for the map, primitive and path readers: random bytes, random
YAML/JSON structures, and structure-aware mutations of a valid document (one to three fields
replaced, deleted, nudged, or given a neighbour). A config that loads must expand to at most
``MAX_RUNS`` runs whose first and last specs can be made and keyed. A runs file is read by
``read_run_file`` and by ``RunStore`` (a resumed sweep), and what it accepts goes through every
reader of records: the report's numbers and Markdown, the OMPL logs and ``mprrt reproduce``'s
summary. An exception that is not an :class:`mprrt.errors.MprrtError`, or an example whose
Python allocations peak above 100 MB, fails the test.

Deterministic (``derandomize=True``, no example database) and bounded by the example count
(``deadline=None``): ``MPRRT_FUZZ_EXAMPLES=5000`` runs each fuzzer that many times, to hunt for
crashes locally. Warnings about skipped records are the readers' answer, not a failure.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from collections.abc import Callable
from pathlib import Path as FilePath

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from mprrt.bench.config import MAX_RUNS, config_from_dict, load_config
from mprrt.bench.ompl_log import STATUSES, _log_text
from mprrt.bench.report import _markdown, summarise
from mprrt.bench.reproduce import _legacy, _summary
from mprrt.bench.runner import blank_record
from mprrt.bench.store import RUNS_FILE, RunStore, read_run_file
from test_fuzz import FUZZ
from test_fuzz import only_project_errors as _only_project_errors

# test_fuzz's settings and memory bound, with fewer examples a fuzzer (a config builds its runs).
BENCH = settings(FUZZ, max_examples=max(1, int(os.environ.get("MPRRT_FUZZ_EXAMPLES", "60"))))


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> FilePath:
    return tmp_path_factory.mktemp("fuzz-bench")


def only_project_errors(read: Callable[[], object]) -> object:
    """:func:`test_fuzz.only_project_errors` of ``read``, its warnings silenced: a skipped record
    warns, and that is an answer too."""

    def quietly() -> object:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return read()

    return _only_project_errors(quietly)


# --- random structures ---------------------------------------------------------------------------

EXTREME = [1e308, -1e308, 5e-324, -0.0, 0.0, 1e-12, 1e12, math.pi, 2**63, -1, 10**30]
FIELD_NAMES = [
    # config fields
    *("name", "seeds", "budget", "time_limit", "max_iterations", "timeout", "robot", "radius", "footprint"),
    *("goal_tolerance", "heading_tolerance", "costs", "report", "times", "maps", "map", "label", "start"),
    *("goal", "primitives", "set", "file", "planners", "planner", "options", "keep_going", "outputs"),
    *("paths", "figures", "scenario", "buckets", "per_bucket", "indices", "resolution", "delta_s"),
    # record fields
    *("key", "format", "spec", "status", "found", "valid", "cost", "trace", "iteration", "timing"),
    *("time_s", "first_time_s", "trace_time_s", "overran", "experiment", "problem", "seed"),
]
scalars = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-3, max_value=3)
    | st.integers(min_value=-(2**70), max_value=2**70)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.sampled_from(EXTREME)
    | st.text(max_size=12)
    | st.sampled_from(
        [*FIELD_NAMES, "maze_small", "CAR1", "rrt", "sst", "found", "error", "mprrt-bench-run/1"]
    )
)
structures = st.recursive(
    scalars,
    lambda children: (
        st.lists(children, max_size=5)
        | st.dictionaries(st.sampled_from(FIELD_NAMES) | st.text(max_size=6), children, max_size=5)
    ),
    max_leaves=30,
)


def locations(doc: object, here: tuple = ()) -> list[tuple]:
    """Every place in a document (the document itself included) as a key/index path."""
    out = [here]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += locations(v, (*here, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += locations(v, (*here, i))
    return out


def nudge(value: object, how: int) -> object:
    """A number moved a little or a lot (or, for other values, something of another type)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool) and abs(value) < 1e300:
        return [value + 1, -value, value * 1e6, 0, value / 3.0, 10**6, 1e308, round(value) - 1][how % 8]
    return [None, 0, [], {}, "x", True, 1e308, [value]][how % 8]


@st.composite
def mutated(draw, base: dict) -> dict:
    """``base`` with one to three places replaced, deleted, nudged, or given a neighbour."""
    doc = json.loads(json.dumps(base))
    for _ in range(draw(st.integers(1, 3))):
        where = draw(st.sampled_from(locations(doc)))
        if not where:
            continue
        parent = doc
        for key in where[:-1]:
            parent = parent[key]
        key = where[-1]
        action = draw(st.integers(0, 3))
        if action == 0:
            parent[key] = draw(structures)
        elif action == 1:
            parent[key] = nudge(parent[key], draw(st.integers(0, 7)))
        elif action == 2:
            del parent[key]
        elif isinstance(parent[key], dict):
            parent[key][draw(st.sampled_from(FIELD_NAMES) | st.text(max_size=4))] = draw(scalars)
        elif isinstance(parent[key], list):
            parent[key].insert(draw(st.integers(0, len(parent[key]))), draw(structures))
        else:
            parent[key] = draw(scalars)
    return doc


# --- valid documents -----------------------------------------------------------------------------

VALID_CONFIG = {
    "name": "fuzz",
    "seeds": 2,
    "budget": {"time_limit": 1.0},
    "timeout": 30,
    "robot": {"radius": 0.4},
    "goal_tolerance": 0.6,
    "heading_tolerance": 30,
    "costs": {"reverse_penalty": 2.0, "gear_change_penalty": 1.0},
    "report": {"times": [0.1, 0.5]},
    "outputs": {"paths": True, "figures": False},
    "maps": ["maze_small", {"map": "maze_large", "label": "big", "start": [-20, -20], "goal": [5, 5, 0]}],
    "primitives": ["CAR1", {"set": "TURTLE1", "label": "t"}],
    "planners": [
        "rrt",
        {"planner": "sst", "label": "s", "options": {"delta_s": 0.1}, "budget": {"max_iterations": 100},
         "seeds": [0, 3]},
        {"planner": "lattice", "options": {"heading_bins": 16}, "seeds": 1},
    ],
}  # fmt: skip


def valid_records() -> list[dict]:
    """Records of VALID_CONFIG's first runs as a sweep writes them: found, not found, error."""
    records = []
    for k, spec in enumerate(config_from_dict(VALID_CONFIG, "fuzz.yaml").runs[:3]):
        record = json.loads(json.dumps(blank_record(spec.data)))
        if k == 0:
            record.update(status="found", termination="goal", found=True, valid=True, cost=30.5, length=29.0,
                          segments=12, min_clearance=0.7, iterations=800, nodes=400, anytime=False)  # fmt: skip
            record["timing"].update(time_s=0.2, first_time_s=0.2, prepare_s=0.01, wall_s=0.3, host="h", pid=7,
                                    finished="2026-12-22T00:00:00")  # fmt: skip
        elif k == 1:
            record.update(status="found", found=True, valid=True, cost=20.0, anytime=True, iterations=5000,
                          trace={"iteration": [10, 90], "cost": [25.0, 20.0]})  # fmt: skip
            record["timing"].update(time_s=1.0, first_time_s=0.1, trace_time_s=[0.1, 0.6], overran=True)
        records.append(record)
    return records


def lines_of(records: list) -> str:
    return "".join(json.dumps(r, separators=(",", ":")) + "\n" for r in records)


# --- the readers ---------------------------------------------------------------------------------


def check_config(config) -> None:
    runs = config.runs
    assert 1 <= len(runs) <= MAX_RUNS
    for spec in (runs[0], runs[-1]):
        assert len(spec.key) == 16 and spec.timeout > 0
    assert config.planners


def read_config_doc(workdir: FilePath, doc: object) -> None:
    def go():
        check_config(config_from_dict(doc, "fuzz.yaml", base=workdir))

    only_project_errors(go)


def read_config_file(f: FilePath) -> None:
    only_project_errors(lambda: check_config(load_config(f)))


def digest(records: list[dict]) -> None:
    """Every reader of records, on what the store accepted (none may fail on a valid record)."""
    exps = summarise(records)
    figures = {e.experiment: {k: "f.png" for k in ("time_to_first_path", "success", "cost")} for e in exps}
    assert _markdown(records, exps, figures, "fuzz", [0.5], malformed=1).startswith("# Benchmark report")
    by_exp: dict[str, list] = {}
    for r in records:
        by_exp.setdefault(str(r["spec"]["experiment"]), []).append(r)
    for exp, runs in by_exp.items():
        _log_text(exp, runs, list(STATUSES) + sorted({str(r["status"]) for r in runs} - set(STATUSES)))
    _summary([_legacy(r) for r in records])


def read_runs_file(workdir: FilePath, content: str | bytes) -> None:
    folder = workdir / "sweep"
    folder.mkdir(exist_ok=True)
    path = folder / RUNS_FILE
    path.write_bytes(content if isinstance(content, bytes) else content.encode("utf-8", "surrogatepass"))

    def go():
        found = read_run_file(path)
        with RunStore(folder) as store:  # as a resumed sweep reads it (and cuts a last line short)
            assert store.records.keys() == found.records.keys() and store.malformed == found.malformed
        digest(list(found.records.values()))

    only_project_errors(go)


def test_valid_documents_are_valid(workdir):
    check_config(config_from_dict(VALID_CONFIG, "fuzz.yaml"))
    path = workdir / RUNS_FILE
    path.write_text(lines_of(valid_records()))
    found = read_run_file(path)
    assert len(found.records) == 3 and found.malformed == []
    digest(list(found.records.values()))


noise = st.binary(max_size=400) | st.text(max_size=200).map(lambda t: t.encode("utf-8", "surrogatepass"))
punctuation = st.lists(
    st.sampled_from(
        ["[", "]", "{", "}", ":", ",", "-", " ", "\n", '"key"', '"spec"', "1", "1e308", '"', "#"]
    ),
    max_size=80,
).map(lambda parts: "".join(parts).encode())


@BENCH
@given(content=noise | punctuation)
def test_random_bytes(workdir, content):
    f = workdir / "c.yaml"
    f.write_bytes(content)
    read_config_file(f)
    read_runs_file(workdir, content)


@BENCH
@given(value=structures)
def test_random_structures(workdir, value):
    read_config_doc(workdir, value)
    f = workdir / "c.yaml"
    f.write_text(yaml.safe_dump(value, allow_unicode=True))
    read_config_file(f)
    read_runs_file(workdir, json.dumps(value) + "\n")


@BENCH
@given(doc=mutated(VALID_CONFIG))
def test_mutated_configs(workdir, doc):
    read_config_doc(workdir, doc)


@BENCH
@given(
    which=st.integers(0, 2),
    record=st.integers(0, 2).flatmap(lambda k: mutated(valid_records()[k])),
    cut=st.booleans(),
)
def test_mutated_runs_files(workdir, which, record, cut):
    records = valid_records()
    records[which] = record
    text = lines_of(records)
    read_runs_file(workdir, text[:-7] if cut else text)  # (cut: the last line short, as after kill -9)
