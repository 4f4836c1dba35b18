"""Fuzzing every reader: whatever a file holds, only the project's own errors come out.

Each reader gets random bytes, random YAML/JSON structures (extreme floats, huge integers,
booleans, strings, nesting) and structure-aware mutations of a valid document (one field replaced,
deleted or nudged). An exception that is not an :class:`mprrt.errors.MprrtError` fails the test,
and so does an example that needs 100 MB more memory (:func:`memory_bound`). ``validate_document``
returning a report with problems is fine: that is its answer, not an exception.

Deterministic (``derandomize=True``, no example database). ``MPRRT_FUZZ_EXAMPLES=5000`` runs
every fuzzer that many times instead of the default, to hunt for crashes locally.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tracemalloc
from collections.abc import Callable
from contextlib import contextmanager
from importlib import resources
from pathlib import Path as FilePath

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import mprrt
from mprrt.errors import MprrtError
from mprrt.pathfile import path_from_document, primitive_set_document, read_path_file
from mprrt.planning import Path
from mprrt.primitives import MotionPrimitive, PrimitiveSet
from mprrt.validate import validate_document
from mprrt.world import Wall, World, load_vertex_file

EXAMPLES = int(os.environ.get("MPRRT_FUZZ_EXAMPLES", "300"))
PEAK_BYTES = 100e6

FUZZ = settings(
    max_examples=EXAMPLES,
    derandomize=True,
    database=None,
    deadline=None,  # memory is bounded below; time by the example count
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> FilePath:
    return tmp_path_factory.mktemp("fuzz")


def _address_space() -> int | None:
    """The bytes of address space this process has mapped (Linux), or None where unknown."""
    try:
        with open("/proc/self/statm", "rb") as statm:
            return int(statm.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return None


@contextmanager
def memory_bound(extra: float):
    """Fail the test when the process's memory grows by more than ``extra`` bytes inside.

    On Linux the process's address space is capped at what it holds now plus ``extra``
    (RLIMIT_AS), so that an allocation past it raises MemoryError at once, before it could fill
    the machine; the cap is lifted afterwards. Memory the process already holds (an earlier
    test's, freed but kept by the allocator) may be used again inside without counting: the
    bound is on how far the process grows. Elsewhere (no /proc, or a cap the system will not
    set) tracemalloc measures Python's allocations instead: stricter, but it makes every
    allocation several times slower, which cost the fuzz tests a third of their time.
    """
    import resource

    held = _address_space()
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = None if held is None else held + int(extra)
    if cap is not None and (hard == resource.RLIM_INFINITY or cap <= hard):
        try:
            resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
        except (ValueError, OSError):
            cap = None
    else:
        cap = None
    if cap is None:
        tracemalloc.start()
    peak = 0
    try:
        yield
    except MemoryError:
        pytest.fail(f"an example needed more than {extra / 1e6:.0f} MB of memory")
    finally:
        if cap is None:
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
        else:
            resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
    if peak >= extra:
        pytest.fail(f"an example needed more than {extra / 1e6:.0f} MB of memory ({peak / 1e6:.0f} MB)")


def only_project_errors(read: Callable[[], object]) -> object:
    """Run ``read``; an MprrtError is an answer, anything else (or 100 MB) fails the test."""
    with memory_bound(PEAK_BYTES):
        try:
            return read()
        except MprrtError:
            return None


# --- random structures -----------------------------------------------------------------------

EXTREME_FLOATS = [
    1e308,
    -1e308,
    5e-324,
    -0.0,
    0.0,
    1e-12,
    1e12,
    1e154,
    math.pi,
    math.inf,
    -math.inf,
    math.nan,
]
FIELD_NAMES = [
    # map, primitive file and path file fields, so random mappings hit the readers' branches
    *("name", "bounds", "walls", "polygons", "start", "goal", "points", "half_width"),
    *("spacing", "primitives", "kind", "curvature", "length", "radius", "angle_deg", "direction"),
    *("cost", "end", "samples", "turn", "turn_deg", "arc", "sampled", "turn_then_straight"),
    *("format", "map", "robot_radius", "segments", "primitive", "poses", "reached_goal", "position"),
    *("tolerance", "yaw", "yaw_tolerance", "primitive_set", "status", "stats"),
]
scalars = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-3, max_value=3)
    | st.integers()
    | st.integers(min_value=-(10**400), max_value=10**400)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.sampled_from(EXTREME_FLOATS)
    | st.text(max_size=12)
    | st.sampled_from([*FIELD_NAMES, "mprrt-path/1", "maze_small", "found"])
)
structures = st.recursive(
    scalars,
    lambda children: (
        st.lists(children, max_size=6)
        | st.dictionaries(st.sampled_from(FIELD_NAMES) | st.text(max_size=6), children, max_size=6)
    ),
    max_leaves=40,
)
mappings = st.dictionaries(st.sampled_from(FIELD_NAMES), structures, max_size=8)


def yaml_text(value: object) -> str:
    return yaml.safe_dump(value, allow_unicode=True)


def json_text(value: object) -> str:
    return json.dumps(value, allow_nan=True)


# --- valid documents and their mutations -----------------------------------------------------


def valid_map() -> dict:
    text = resources.files("mprrt").joinpath("data", "maps", "maze_small.yaml").read_text("utf-8")
    doc = yaml.safe_load(text)
    doc["polygons"] = [[[3, 3], [4, 3], [4, 4], [3, 4]]]
    doc["walls"].append({"points": [[-5, 5], [-4, 6]], "half_width": 0.05})
    return doc


def valid_primitive_file() -> dict:
    return {
        "name": "fuzz",
        "spacing": 0.1,
        "primitives": [
            {"name": "s", "kind": "arc", "curvature": 0.0, "length": 0.8},
            {"name": "l", "kind": "arc", "radius": 1.0, "angle_deg": 45},
            {"name": "b", "kind": "arc", "curvature": -1.0, "length": 0.5, "direction": -1, "cost": 1.0},
            {"name": "t", "kind": "turn_then_straight", "turn_deg": 90, "length": 0.4},
            {"name": "w", "kind": "sampled", "samples": [[0.3, 0.1, 0.2], [0.6, 0.0, 0.0]]},
        ],
    }


WORLD = World([-10, 20, -10, 20], walls=[Wall([[5, -5], [5, 0]], 0.1)], polygons=[[[8, 8], [9, 8], [9, 9]]])


def valid_path_document() -> dict:
    pset = PrimitiveSet(
        [
            MotionPrimitive.arc("s", 0.0, 0.3),
            MotionPrimitive.arc("l", 2.0, 0.3),
            MotionPrimitive.turn_then_straight("t", 0.5, 0.2),
            MotionPrimitive.sampled("w", [[0.2, 0.05, 0.1]]),
        ],
        name="fuzz",
    )
    start = [0.0, 0.0, 0.0]
    path = Path.from_indices(start, pset, [0, 1, 2, 3, 0])
    end = path.poses()[-1]
    doc = {
        "format": "mprrt-path/1",
        "map": "fuzz",
        "robot_radius": 0.5,
        "start": start,
        "goal": {"position": end[:2].tolist(), "tolerance": 0.5, "yaw": None, "yaw_tolerance": None},
        "status": "found",
        "reached_goal": True,
        "cost": path.cost,
        "length": path.length,
        "primitive_set": primitive_set_document(pset),
        "segments": path.segments(),
        "poses": path.poses().tolist(),
        "stats": {"planner": "rrt", "seed": 0},
    }
    return json.loads(json.dumps(doc))  # plain JSON types, as read from a file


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
        v = float(value)
        return [v * (1 + 1e-9), v + 1e-3, -v, v * 1e6, v * 1e300, v + 1e-7, v / 3.0, round(v) + 1][how % 8]
    return [None, 0, [], {}, "x", True, 1e308, [value]][how % 8]


@st.composite
def mutated(draw, base: dict) -> dict:
    """``base`` with one to three places replaced, deleted, nudged, or given an extra key."""
    doc = json.loads(json.dumps(base))
    for _ in range(draw(st.integers(1, 3))):
        places = locations(doc)
        where = draw(st.sampled_from(places))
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


def _runaway_is_stopped() -> None:
    """400 MB more fails the test, 20 MB does not, and the bound is lifted afterwards."""
    with pytest.raises(pytest.fail.Exception, match="more than 100 MB"):
        only_project_errors(lambda: bytearray(400_000_000))
    assert len(only_project_errors(lambda: bytearray(20_000_000))) == 20_000_000
    assert len(bytearray(400_000_000)) == 400_000_000


def test_the_memory_bound_stops_a_runaway_reader(monkeypatch):
    """The bound the fuzzers rely on, both ways. The address-space cap is tried in a new
    process: in this one, memory an earlier test freed may be free to use again (see
    :func:`memory_bound`)."""
    script = "import sys; sys.path[:0] = sys.argv[1:]; import test_fuzz; test_fuzz._runaway_is_stopped()"
    here = FilePath(__file__).parent
    subprocess.run([sys.executable, "-c", script, str(here)], check=True, timeout=120)
    monkeypatch.setitem(globals(), "_address_space", lambda: None)  # as where /proc cannot tell
    _runaway_is_stopped()


def test_valid_documents_are_valid():
    """The mutations start from documents every reader accepts."""
    assert isinstance(mprrt.world.map_from_dict(valid_map(), "map"), World)
    assert len(mprrt.primitives.files.primitive_set_from_dict(valid_primitive_file(), "p")) == 5
    doc = valid_path_document()
    assert path_from_document(doc) is not None
    report = validate_document(doc, WORLD)
    assert report.ok, report.problems


# --- the readers -----------------------------------------------------------------------------


def read_map(f: FilePath) -> object:
    return only_project_errors(lambda: mprrt.load_map(f))


def read_primitives(f: FilePath) -> object:
    return only_project_errors(lambda: mprrt.load_primitive_set(f))


def read_vertices(f: FilePath, half_width: object = 0.1) -> object:
    return only_project_errors(lambda: load_vertex_file(f, half_width))  # type: ignore[arg-type]


def read_path(f: FilePath) -> object:
    def go() -> object:
        doc = read_path_file(f)
        path_from_document(doc, str(f))
        report = validate_document(doc, WORLD)
        assert isinstance(report.ok, bool) and isinstance(report.problems, tuple)
        return doc

    return only_project_errors(go)


def put(workdir: FilePath, name: str, content: str | bytes) -> FilePath:
    f = workdir / name
    if isinstance(content, bytes):
        f.write_bytes(content)
    else:
        f.write_text(content, encoding="utf-8")
    return f


# Random bytes, with some valid UTF-8 and some YAML/JSON punctuation mixed in.
noise = st.binary(max_size=400) | st.text(max_size=200).map(lambda t: t.encode("utf-8", "surrogatepass"))
punctuation = st.lists(
    st.sampled_from(
        ["[", "]", "{", "}", ":", ",", "-", " ", "\n", "&a", "*a", "!!", "1", "1e308", '"', "#", "?"]
    ),
    max_size=80,
).map(lambda parts: "".join(parts).encode())


@FUZZ
@given(content=noise | punctuation)
def test_random_bytes(workdir, content):
    read_map(put(workdir, "m.yaml", content))
    read_primitives(put(workdir, "p.yaml", content))
    read_vertices(put(workdir, "v.txt", content))
    read_path(put(workdir, "x.json", content))


@FUZZ
@given(value=structures | mappings)
def test_random_structures(workdir, value):
    text = yaml_text(value)
    read_map(put(workdir, "m.yaml", text))
    read_primitives(put(workdir, "p.yaml", text))
    read_path(put(workdir, "x.json", json_text(value)))
    if isinstance(value, dict):
        read_path(put(workdir, "y.json", json_text({**value, "format": "mprrt-path/1"})))


@FUZZ
@given(doc=mutated(valid_map()))
def test_mutated_maps(workdir, doc):
    read_map(put(workdir, "m.yaml", yaml_text(doc)))


@FUZZ
@given(doc=mutated(valid_primitive_file()))
def test_mutated_primitive_files(workdir, doc):
    read_primitives(put(workdir, "p.yaml", yaml_text(doc)))


@FUZZ
@given(doc=mutated(valid_path_document()))
def test_mutated_path_files(workdir, doc):
    read_path(put(workdir, "x.json", json_text(doc)))
    # The document functions directly too, with what JSON cannot hold (NaN kept as NaN).
    only_project_errors(lambda: path_from_document(doc, "doc"))
    validate_document(doc, WORLD)


numbers_as_text = st.sampled_from(
    ["0", "-0", "1e308", "-1e308", "1e309", "nan", "inf", "-inf", "0x10", "1_0", "1e-320", "10", "-10", "3.5"]
) | st.floats(allow_nan=True, allow_infinity=True).map(repr)
vertex_lines = st.lists(
    st.lists(numbers_as_text, min_size=0, max_size=4).map(" ".join)
    | st.sampled_from(["# comment", "", "1, 2", "1 2 # c", "\t1\t2", "x y"]),
    max_size=30,
).map("\n".join)


@FUZZ
@given(
    text=vertex_lines,
    half_width=st.sampled_from([0.1, 1e-300, 1e308, -1.0, 0.0, math.nan, math.inf, True, "0.1", None]),
)
def test_vertex_files(workdir, text, half_width):
    read_vertices(put(workdir, "v.txt", text), half_width)


@FUZZ
@given(
    bounds=st.lists(st.sampled_from(EXTREME_FLOATS) | st.floats(-20, 20), min_size=4, max_size=4),
    points=st.lists(
        st.lists(st.sampled_from(EXTREME_FLOATS) | st.floats(-20, 20), min_size=2, max_size=2), max_size=6
    ),
)
def test_maps_with_extreme_numbers(workdir, bounds, points):
    doc = {"bounds": bounds, "walls": [{"points": points, "half_width": 0.1}], "polygons": [points]}
    read_map(put(workdir, "m.yaml", yaml_text(doc)))


@FUZZ
@given(
    entry=st.fixed_dictionaries(
        {
            "name": st.text(max_size=4),
            "kind": st.sampled_from(["arc", "turn_then_straight", "sampled"]),
        },
        optional={
            "curvature": st.sampled_from(EXTREME_FLOATS) | st.floats(),
            "length": st.sampled_from(EXTREME_FLOATS) | st.floats(),
            "radius": st.sampled_from(EXTREME_FLOATS) | st.floats(),
            "angle_deg": st.sampled_from(EXTREME_FLOATS) | st.floats(),
            "turn": st.sampled_from(EXTREME_FLOATS) | st.floats(),
            "turn_deg": st.sampled_from(EXTREME_FLOATS) | st.floats(),
            "cost": st.sampled_from(EXTREME_FLOATS) | st.floats(),
            "direction": st.sampled_from([1, -1, 0, 2, True, False, 1.0, None]),
            "samples": st.lists(
                st.lists(st.sampled_from(EXTREME_FLOATS) | st.floats(-2, 2), min_size=3, max_size=3),
                max_size=4,
            ),
        },
    ),
    spacing=st.sampled_from([0.05, 1e-300, 1e-12, 1e308, 5e-324, 1.0]),
)
def test_primitives_with_extreme_numbers(workdir, entry, spacing):
    doc = {"spacing": spacing, "primitives": [entry]}
    pset = read_primitives(put(workdir, "p.yaml", yaml_text(doc)))
    if pset is not None:  # accepted: then within every documented limit
        assert np.all(np.isfinite(pset.samples)) and np.all(np.isfinite(pset.costs))
