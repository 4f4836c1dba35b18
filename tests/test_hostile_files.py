"""Hostile input files: every reader answers with the project's own error, naming the file.

Each case is checked at the API (exception type and message) and through the command line
(exit 2, exactly one line on stderr naming the file, nothing written). The files are made in
``tmp_path``; none is stored.
"""

from __future__ import annotations

import json
import re
import tracemalloc

import numpy as np
import pytest

import mprrt
import mprrt._inputs
import mprrt._yamlfile as yamlfile
from mprrt import Robot, validate_path
from mprrt._yamlfile import MAX_ALIAS_NODES, MAX_ALIASES, MAX_DEPTH, _PyParser, limited_loader
from mprrt.cli import main
from mprrt.errors import InvalidInputError, MapFormatError, PrimitiveError
from mprrt.pathfile import primitive_set_document, read_path_file
from mprrt.planning import Path
from mprrt.primitives import MotionPrimitive, PrimitiveSet, load_primitive_set, resolve_primitive_set
from mprrt.primitives.primitive import MAX_CURVATURE, MAX_SAMPLES_PER_PRIMITIVE, MAX_TURN
from mprrt.primitives.primitive_set import MAX_SET_SAMPLES
from mprrt.validate import validate_document
from mprrt.world import World, load_map, load_vertex_file

# Valid text, then a byte that no UTF-8 text holds (0xff) at offset 15.
NOT_UTF8 = b"bounds: [0, 1]\n\xff\xfe garbage \x80\x81\n"
CAR = (
    "primitives:\n"
    "  - {name: s, kind: arc, curvature: 0, length: 0.8}\n"
    "  - {name: l, kind: arc, radius: 1, angle_deg: 45}\n"
    "  - {name: r, kind: arc, radius: 1, angle_deg: -45}\n"
)
# 342 bytes that safe_load expands into 9^9 = 387 million strings (the "billion laughs").
BOMB = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
    f"{c}: &{c} [{','.join('*' + p for _ in range(9))}]\n"
    for p, c in zip("abcdefgh", "bcdefghi", strict=True)
)
DEEP = 100_000


@pytest.fixture(params=["libyaml", "python"])
def loader(request, monkeypatch):
    """Run a test with libyaml's parser (the default) and with PyYAML's pure-Python one."""
    if request.param == "python":
        monkeypatch.setattr(yamlfile, "LimitedLoader", limited_loader(_PyParser))
    return request.param


def write(tmp_path, name: str, content: str | bytes):
    f = tmp_path / name
    if isinstance(content, bytes):
        f.write_bytes(content)
    else:
        f.write_text(content)
    return f


def run_bad(capsys, tmp_path, argv, names):
    """Run the CLI on bad input: exit 2, one line on stderr naming ``names``, nothing written."""
    out_dir = tmp_path / "out"
    argv = [str(a).replace("OUT", str(out_dir)) for a in argv]
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, (out, err)
    assert err.count("\n") == 1 and err.startswith("mprrt: error: "), err
    for name in names:
        assert name in err, err
    assert out == ""
    assert not out_dir.exists()
    return err


# --- 1. not UTF-8 ----------------------------------------------------------------------------


NOT_UTF8_MESSAGE = "not UTF-8 text (byte 0xff at offset 15)"


@pytest.mark.parametrize(
    "name, read, error",
    [
        ("m.yaml", lambda f: load_map(f), MapFormatError),
        ("m.yaml", lambda f: load_map(str(f)), MapFormatError),
        ("p.yaml", lambda f: load_primitive_set(f), PrimitiveError),
        ("p.yaml", lambda f: resolve_primitive_set(str(f)), PrimitiveError),
        ("x.json", lambda f: read_path_file(f), InvalidInputError),
        ("v.txt", lambda f: load_vertex_file(f, 0.1), MapFormatError),
        ("v.txt", lambda f: load_map(f, half_width=0.1), MapFormatError),
    ],
)
def test_not_utf8_names_file_byte_and_offset(tmp_path, name, read, error):
    f = write(tmp_path, name, NOT_UTF8)
    with pytest.raises(error) as info:
        read(f)
    assert str(f) in str(info.value) and NOT_UTF8_MESSAGE in str(info.value)


@pytest.mark.parametrize(
    "argv, bad",
    [
        (["plan", "--map", "{bad}", "--primitives", "CAR1", "--out", "OUT"], "m.yaml"),
        (["plan", "--map", "maze_small", "--primitives", "{bad}", "--out", "OUT"], "p.yaml"),
        (["validate", "{bad}", "--map", "maze_small"], "x.json"),
        (["animate", "{bad}", "--out", "OUT/a.gif"], "x.json"),
        (
            ["plan", "--map", "{bad}", "--wall-half-width", "0.1", "--primitives", "CAR1", "--out", "OUT"],
            "v.txt",
        ),
        (["validate", "{good}", "--map", "{bad}"], "m.yaml"),
        (["animate", "{good}", "--out", "OUT/a.gif"], "m.yaml"),  # the file's own 'map' field
    ],
)
def test_not_utf8_through_the_cli(tmp_path, capsys, argv, bad):
    f = write(tmp_path, bad, NOT_UTF8)
    # A path file that reads fine and points at the bad map: the map fails next.
    good = write(tmp_path, "good.json", json.dumps({"format": "mprrt-path/1", "map": str(f)}))
    argv = [a.format(bad=f, good=good) for a in argv]
    err = run_bad(capsys, tmp_path, argv, [str(f), NOT_UTF8_MESSAGE])
    assert "Traceback" not in err


# --- 2. deep nesting -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    [
        "- " * DEEP + "1\n",  # block sequences
        "bounds: " + "{a: " * DEEP + "1" + "}" * DEEP + "\n",  # flow mappings
    ],
    ids=["block", "flow"],
)
def test_deep_yaml_is_refused(tmp_path, loader, text):
    f = write(tmp_path, "deep.yaml", text)
    with pytest.raises(MapFormatError, match=f"deep.yaml: nested deeper than {MAX_DEPTH} levels at line 1"):
        load_map(f)
    with pytest.raises(PrimitiveError, match=f"nested deeper than {MAX_DEPTH} levels"):
        load_primitive_set(f)


def test_deep_flow_sequences_are_refused(tmp_path):
    # libyaml stops these itself (at 1000 levels): the message is the same.
    f = write(tmp_path, "deep.yaml", "[" * DEEP + "]" * DEEP)
    with pytest.raises(MapFormatError, match=f"deep.yaml: nested deeper than {MAX_DEPTH} levels"):
        load_map(f)


def test_yaml_at_the_depth_limit_still_parses():
    doc = yamlfile.parse_yaml("[" * MAX_DEPTH + "]" * MAX_DEPTH, "x", MapFormatError)
    depth = 0
    while isinstance(doc, list):
        doc = doc[0] if doc else None
        depth += 1
    assert depth == MAX_DEPTH
    with pytest.raises(MapFormatError, match="nested deeper"):
        yamlfile.parse_yaml("[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1), "x", MapFormatError)


@pytest.mark.parametrize(
    "text",
    [
        "[" * DEEP + "]" * DEEP,
        '{"format": "mprrt-path/1", "x": ' + '{"a": ' * DEEP + "1" + "}" * DEEP + "}",
        # Shallow enough for json, too deep for the format (and for code that recurses on it).
        '{"format": "mprrt-path/1", "start": ' + "[" * (MAX_DEPTH + 5) + "]" * (MAX_DEPTH + 5) + "}",
    ],
    ids=["lists", "objects", "just-too-deep"],
)
def test_deep_json_is_refused(tmp_path, capsys, text):
    f = write(tmp_path, "deep.json", text)
    with pytest.raises(InvalidInputError, match=f"deep.json: nested deeper than {MAX_DEPTH} levels"):
        read_path_file(f)
    run_bad(capsys, tmp_path, ["validate", f, "--map", "maze_small"], [str(f), "nested deeper"])


# --- 3. alias bombs --------------------------------------------------------------------------


def test_billion_laughs_fails_fast_in_little_memory(tmp_path, loader, capsys):
    f = write(tmp_path, "bomb.yaml", BOMB)
    tracemalloc.start()
    try:
        with pytest.raises(MapFormatError, match=f"aliases expand to more than {MAX_ALIAS_NODES} nodes"):
            load_map(f)
        with pytest.raises(PrimitiveError, match=r"bomb\.yaml: aliases expand"):
            load_primitive_set(f)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50e6
    run_bad(
        capsys, tmp_path, ["plan", "--map", f, "--primitives", "CAR1", "--out", "OUT"], [str(f), "aliases"]
    )


def test_many_small_aliases_and_recursive_aliases_are_refused(tmp_path, loader):
    many = "hw: &hw 0.1\nx: [" + ", ".join(["*hw"] * (MAX_ALIASES + 1)) + "]\n"
    with pytest.raises(MapFormatError, match=f"more than {MAX_ALIASES} aliases"):
        load_map(write(tmp_path, "many.yaml", many))
    with pytest.raises(MapFormatError, match="alias \\*a refers to a node that contains it"):
        load_map(write(tmp_path, "rec.yaml", "bounds: &a [0, 10, 0, *a]\n"))


def test_modest_aliases_and_merge_keys_still_load(tmp_path, loader):
    f = write(
        tmp_path,
        "m.yaml",
        "bounds: [0, 10, 0, 10]\n"
        "walls:\n"
        "  - &w {points: [[1, 1], [2, 2]], half_width: &hw 0.1}\n"
        "  - {points: [[5, 5], [6, 5]], half_width: *hw}\n"
        "  - {<<: *w, points: [[8, 1], [8, 2]]}\n",
    )
    world = load_map(f)
    assert [w.half_width for w in world.walls] == [0.1, 0.1, 0.1]
    assert world.walls[2].points.tolist() == [[8, 1], [8, 2]]


@pytest.mark.parametrize("name", sorted(mprrt.BUILTIN_MAPS))
def test_builtin_maps_load_through_the_limited_loader(loader, name):
    assert load_map(name).name == name


# --- 4. duplicate keys -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, key, line, first",
    [
        ("bounds: [0, 1, 0, 1]\nname: a\nbounds: [0, 9, 0, 9]\n", "'bounds'", 3, 1),
        (
            "bounds: [0, 9, 0, 9]\nwalls:\n  - {points: [[1, 1], [2, 2]], half_width: 0.1, half_width: 1}\n",
            "'half_width'",
            3,
            3,
        ),
        ("1: a\n0x1: b\n", "1", 2, 1),  # the same key once constructed
    ],
)
def test_duplicate_keys_are_refused_naming_key_and_line(tmp_path, loader, text, key, line, first):
    f = write(tmp_path, "dup.yaml", text)
    with pytest.raises(MapFormatError) as info:
        load_map(f)
    msg = str(info.value)
    assert f"dup.yaml: duplicate key {key} (first at line {first}) at line {line}" in msg


def test_duplicate_primitive_field_through_the_cli(tmp_path, capsys):
    f = write(tmp_path, "p.yaml", CAR + "  - {name: x, kind: arc, curvature: 0, length: 1, length: 100}\n")
    with pytest.raises(PrimitiveError, match="duplicate key 'length'"):
        load_primitive_set(f)
    run_bad(
        capsys,
        tmp_path,
        ["plan", "--map", "maze_small", "--primitives", f, "--out", "OUT"],
        [str(f), "'length'"],
    )


# --- 5. and 6. primitive limits --------------------------------------------------------------


LIMITS = [
    (
        "{name: x, kind: arc, curvature: 0, length: 1.0e+12}",
        ["primitives[3]", "'x'", "length 1e+12", "1e+09"],
    ),
    (
        "{name: x, kind: arc, curvature: 0, length: 1.0e+7}",
        ["primitives[3]", "'x'", "length 1e+07", "100000"],
    ),
    ("{name: x, kind: arc, curvature: 0, length: 1, cost: 1.0e+308}", ["primitives[3]", "cost", "1e+12"]),
    ("{name: x, kind: turn_then_straight, turn: 1.0e+300, length: 0}", ["'x'", "turn 1e+300", "10000 rad"]),
    (
        "{name: x, kind: turn_then_straight, turn_deg: 1.0e+6, length: 0}",
        ["'x'", "turn 17453.3 rad", "10000 rad"],
    ),
    (
        "{name: x, kind: turn_then_straight, turn_deg: 5.5e+5, length: 0}",
        ["'x'", "turn", "samples", "100000"],
    ),
    ("{name: x, kind: sampled, samples: [[1.0e+9, 0, 0]]}", ["'x'", "samples", "100000"]),
    ("{name: x, kind: sampled, samples: [[1.0e+308, 0, 0], [-1.0e+308, 0, 0]]}", ["'x'", "samples"]),
    ("{name: x, kind: arc, curvature: 1.0e+12, length: 0.3}", ["'x'", "curvature 1e+12", "1e+06"]),
    ("{name: x, kind: arc, radius: 1.0e-12, angle_deg: 45}", ["'x'", "curvature", "1e+06"]),
    ("{name: x, kind: arc, curvature: 1.0e+6, length: 2}", ["'x'", "2e+06 rad", "10000 rad"]),
    ("{name: x, kind: arc, curvature: 0, length: 1.0e+300}", ["'x'", "length", "1e+09"]),
]


@pytest.mark.parametrize("entry, words", LIMITS)
def test_absurd_primitives_fail_before_allocating(tmp_path, capsys, entry, words):
    f = write(tmp_path, "p.yaml", CAR + f"  - {entry}\n")
    tracemalloc.start()
    try:
        with pytest.raises(PrimitiveError) as info:
            load_primitive_set(f)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50e6
    for word in [str(f), *words]:
        assert word in str(info.value)
    run_bad(capsys, tmp_path, ["plan", "--map", "maze_small", "--primitives", f, "--out", "OUT"], [str(f)])


def test_tiny_spacing_names_the_spacing(tmp_path):
    f = write(tmp_path, "p.yaml", "spacing: 1.0e-12\n" + CAR)
    with pytest.raises(
        PrimitiveError, match=r"p.yaml: primitives\[0\]: .*spacing 1e-12 needs 8e\+11 samples"
    ):
        load_primitive_set(f)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: MotionPrimitive.arc("x", 0.0, 1e12), r"length 1e\+12 is more than the limit of 1e\+09"),
        (lambda: MotionPrimitive.arc("x", 0.0, 1e7), "more than the limit of 100000"),
        (lambda: MotionPrimitive.arc("x", 0.0, 1.0, spacing=1e-12), "needs 1e\\+12 samples"),
        (lambda: MotionPrimitive.arc("x", 0.0, 1e9, spacing=1e-300), "needs inf samples"),
        (lambda: MotionPrimitive.turn_then_straight("x", 1e300, 1.0), "beyond"),
        (lambda: MotionPrimitive.sampled("x", [[1e9, 0.0, 0.0]]), "more than the limit"),
        (lambda: MotionPrimitive.sampled("x", [[0.1, 0.0, 1e300]]), "headings"),
        (lambda: MotionPrimitive.arc("x", 1e12, 0.3), "curvature 1e\\+12 is beyond"),
        (lambda: MotionPrimitive.arc("x", 0.0, 1.0, cost=1e308), "cost 1e\\+308 is more than"),
        (lambda: MotionPrimitive.arc("x", 0.0, 1.0, direction=True), "the integer 1 or -1, got True"),
        (lambda: MotionPrimitive.sampled("x", [[0.1, 0.0, 0.0]], direction="1"), "the integer 1 or -1"),
        (
            lambda: PrimitiveSet(
                [MotionPrimitive.arc(f"p{i}", 0.0, 0.05 * MAX_SAMPLES_PER_PRIMITIVE) for i in range(11)]
            ),
            f"more than the limit of {MAX_SET_SAMPLES}",
        ),
    ],
)
def test_primitive_limits_at_the_api(make, match):
    with pytest.raises(PrimitiveError, match=match):
        make()


def test_limits_allow_what_they_promise():
    assert (
        len(MotionPrimitive.arc("x", 0.0, 0.05 * MAX_SAMPLES_PER_PRIMITIVE).samples)
        == MAX_SAMPLES_PER_PRIMITIVE
    )
    MotionPrimitive.arc("x", MAX_CURVATURE, MAX_TURN / MAX_CURVATURE)
    MotionPrimitive.arc("x", -MAX_CURVATURE, 1e-3, direction=-1)


@pytest.mark.parametrize(
    "curvature, length",
    [
        (MAX_CURVATURE, 1e-3),  # a thousand radians: 10,000 samples
        (-MAX_CURVATURE, 0.999e-3),
        (MAX_CURVATURE, 1e-4),
        (999_999.0, 0.00073),
        (3e5, 0.0033),
        (1e6, 1e-6),
    ],
)
def test_huge_accepted_curvatures_give_paths_that_validate(curvature, length):
    # The planner chains these same primitives; what the validator must agree with is their samples.
    world = World([-10, 20, -10, 20])
    pset = PrimitiveSet(
        [
            MotionPrimitive.arc("spin", curvature, length),
            MotionPrimitive.arc("back", -curvature, length, direction=-1),
            MotionPrimitive.arc("s", 0.0, 0.5),
            MotionPrimitive.arc("l", 1.0, 0.7),
        ]
    )
    rng = np.random.default_rng(7)
    for _ in range(4):
        start = [float(rng.uniform(0, 5)), float(rng.uniform(0, 5)), float(rng.uniform(-3, 3))]
        path = Path.from_indices(start, pset, [int(i) for i in rng.integers(0, len(pset), 10)])
        report = validate_path(path, world, Robot.disc(0.5))
        assert report.ok, report.problems
        doc = {
            "format": "mprrt-path/1",
            "robot_radius": 0.5,
            "start": start,
            "primitive_set": primitive_set_document(pset),
            "segments": path.segments(),
            "poses": path.poses().tolist(),
            "cost": path.cost,
            "length": path.length,
        }
        # As a path file holds it. The 100,000 poses are floats already (tolist), which JSON
        # gives back unchanged: encoding them took most of this test's time.
        poses = doc.pop("poses")
        doc = {**json.loads(json.dumps(doc)), "poses": poses}
        report = validate_document(doc, world, check_goal=False)
        assert report.ok, report.problems


# --- 7. booleans are not numbers -------------------------------------------------------------


@pytest.mark.parametrize(
    "entry, field",
    [
        ("{name: x, kind: arc, curvature: 0, length: 1, direction: true}", "direction"),
        ("{name: x, kind: arc, curvature: 0, length: 1, direction: 1.0}", "direction"),
        ("{name: x, kind: arc, curvature: 0, length: 1, cost: true}", "cost"),
        ("{name: x, kind: arc, curvature: 0, length: true}", "length"),
        ("{name: x, kind: arc, curvature: false, length: 1}", "curvature"),
        ("{name: x, kind: arc, radius: true, angle_deg: 45}", "radius"),
        ("{name: x, kind: turn_then_straight, turn: true, length: 1}", "turn"),
        ("{name: x, kind: sampled, samples: [[true, 0, 0]]}", "samples"),
    ],
)
def test_booleans_are_refused_in_primitive_files(tmp_path, entry, field):
    f = write(tmp_path, "p.yaml", CAR + f"  - {entry}\n")
    with pytest.raises(PrimitiveError, match=rf"p.yaml: primitives\[3\]: field '{field}' must be") as info:
        load_primitive_set(f)
    assert "True" in str(info.value) or "False" in str(info.value) or "1.0" in str(info.value)


def test_boolean_spacing_is_refused_and_exponents_are_numbers(tmp_path):
    with pytest.raises(PrimitiveError, match="field 'spacing' must be a number, got True"):
        load_primitive_set(write(tmp_path, "p.yaml", "spacing: true\n" + CAR))
    # YAML 1.1 reads 1e3 and 2.0e2 as text; the loader reads them as numbers, as YAML 1.2 does.
    f = write(tmp_path, "q.yaml", CAR + "  - {name: x, kind: arc, curvature: 0, length: 2.0e0}\n"
              "  - {name: y, kind: arc, curvature: 1e-1, length: 1e0}\n")  # fmt: skip
    pset = load_primitive_set(f)
    assert pset[-2].length == 2.0 and pset[-1].curvature == 0.1
    # And 1e+12 is then a number too, which the limits refuse with their own message.
    f = write(tmp_path, "r.yaml", CAR + "  - {name: z, kind: arc, curvature: 0, length: 1e+12}\n")
    with pytest.raises(PrimitiveError, match="length 1e\\+12"):
        load_primitive_set(f)


@pytest.mark.parametrize(
    "text, field",
    [
        ("bounds: [0, 10, true, 10]\n", "bounds"),
        ("bounds: [0, 10, 0, 10]\nstart: [true, 1, 0]\n", "start"),
        ("bounds: [0, 10, 0, 10]\ngoal: [1, false]\n", "goal"),
        (
            "bounds: [0, 10, 0, 10]\nwalls: [{points: [[1, 1], [2, true]], half_width: 0.1}]\n",
            "walls[0].points",
        ),
        (
            "bounds: [0, 10, 0, 10]\nwalls: [{points: [[1, 1], [2, 2]], half_width: true}]\n",
            "walls[0].half_width",
        ),
        ("bounds: [0, 10, 0, 10]\npolygons: [[[1, 1], [2, 1], [true, 2]]]\n", "polygons"),
    ],
)
def test_booleans_are_refused_in_map_files(tmp_path, text, field):
    f = write(tmp_path, "m.yaml", text)
    match = re.escape(f"m.yaml: field '{field}' must be numbers, got the boolean")
    with pytest.raises(MapFormatError, match=match):
        load_map(f)


def test_keys_of_mixed_types_are_reported(tmp_path):
    with pytest.raises(MapFormatError, match=r"unknown field\(s\) \['1', 'x'\]"):
        load_map(write(tmp_path, "m.yaml", "bounds: [0, 1, 0, 1]\n1: a\nx: b\n"))
    with pytest.raises(PrimitiveError, match=r"unknown field\(s\) \['2', 'y'\]"):
        load_primitive_set(write(tmp_path, "p.yaml", CAR + "  - {name: x, kind: arc, 2: a, y: b}\n"))
    with pytest.raises(PrimitiveError, match="field 'kind' must be one of"):
        load_primitive_set(write(tmp_path, "q.yaml", "primitives: [{name: x, kind: [arc]}]\n"))


# --- 8. arguments that are not paths ---------------------------------------------------------


@pytest.mark.parametrize("value", [None, 3, 2.5, b"maze_small", ["maze_small"], {"a": 1}])
@pytest.mark.parametrize(
    "read, error",
    [
        (load_map, InvalidInputError),
        (load_primitive_set, PrimitiveError),
        (resolve_primitive_set, PrimitiveError),
        (read_path_file, InvalidInputError),
        (lambda v: load_vertex_file(v, 0.1), InvalidInputError),
    ],
)
def test_non_path_arguments_are_invalid_input(read, error, value):
    with pytest.raises(error, match=r"must be .*(path|name)"):
        read(value)


def test_nul_in_a_path_is_invalid_input():
    with pytest.raises(InvalidInputError, match="NUL"):
        load_map("a\x00b.yaml")


# --- 9. --wall-half-width only for .txt maps -------------------------------------------------


def test_wall_half_width_with_a_yaml_map_is_refused(tmp_path, capsys):
    f = write(tmp_path, "m.yaml", "bounds: [0, 10, 0, 10]\n")
    for spec in ("maze_small", f, str(f)):
        with pytest.raises(InvalidInputError, match=r"applies only to \.txt vertex maps"):
            load_map(spec, half_width=0.1)
    assert load_map(f, half_width=None).name == "m"
    run_bad(
        capsys,
        tmp_path,
        ["plan", "--map", "maze_small", "--wall-half-width", "0.1", "--primitives", "CAR1", "--out", "OUT"],
        ["maze_small", "--wall-half-width", ".txt"],
    )


# --- JSON numbers outside the float range ----------------------------------------------------


@pytest.mark.parametrize(
    "value, match",
    [
        ("NaN", "NaN is not a JSON number"),
        ("-Infinity", "-Infinity is not a JSON number"),
        ("1e400", "out of the float range"),
        ("1" + "0" * 400, "out of the float range"),
        ("1" + "0" * 5000, "not valid JSON"),
    ],
)
def test_path_file_numbers_must_be_floats(tmp_path, value, match):
    f = write(tmp_path, "p.json", '{"format": "mprrt-path/1", "robot_radius": ' + value + "}")
    with pytest.raises(InvalidInputError, match=match) as info:
        read_path_file(f)
    assert str(f) in str(info.value)


# --- crashes the fuzzer found (tests/test_fuzz.py), pinned ------------------------------------


def test_sample_gaps_summing_past_the_float_range(tmp_path):
    f = write(
        tmp_path,
        "p.yaml",
        "spacing: 1.0e+308\nprimitives:\n"
        "  - {name: x, kind: sampled, samples: [[7.0e+307, 7.0e+307, 0], [0, 0, 0], [1.0e+308, 0, 0]]}\n",
    )
    with pytest.raises(PrimitiveError, match=r"field 'spacing' must be greater than 0 and at most 0\.1"):
        load_primitive_set(f)
    # At the default spacing the gaps still sum past the float range: refused, not a crash.
    f.write_text(f.read_text().replace("spacing: 1.0e+308\n", ""))
    with pytest.raises(PrimitiveError, match=r"'x'.* inf "):
        load_primitive_set(f)


def test_integers_past_the_float_range_in_documents():
    from mprrt.pathfile import path_from_document
    from mprrt.primitives.files import primitive_set_from_dict

    huge = 10**400
    entry = {"name": "x", "kind": "sampled", "samples": [[huge, 0, 0]]}
    with pytest.raises(PrimitiveError, match="samples must be numbers"):
        primitive_set_from_dict({"primitives": [entry]}, "doc")
    with pytest.raises(PrimitiveError, match="field 'length' must be a number"):
        primitive_set_from_dict(
            {"primitives": [{"name": "x", "kind": "arc", "curvature": 0, "length": huge}]}, "doc"
        )
    pset = {"primitives": [{"name": "s", "kind": "arc", "curvature": 0, "length": 1}]}
    doc = {
        "format": "mprrt-path/1",
        "start": [huge, 0, 0],
        "segments": [{"primitive": 0}],
        "primitive_set": pset,
    }
    with pytest.raises(InvalidInputError, match="malformed field 'segments' or 'start'"):
        path_from_document(doc)
    doc["start"], doc["segments"] = [0, 0, 0], [{"primitive": float("inf")}]
    with pytest.raises(InvalidInputError, match="malformed field 'segments' or 'start'"):
        path_from_document(doc)
    doc = {"format": "mprrt-path/1", "robot_radius": huge, "start": [huge, 0, 0], "segments": []}
    report = validate_document(doc, World([0, 1, 0, 1]))
    assert not report.ok and any("robot_radius" in p for p in report.problems)


def test_endless_input_is_cut_at_the_file_limit(monkeypatch, tmp_path):
    monkeypatch.setattr(mprrt._inputs, "MAX_FILE_BYTES", 1000)
    f = write(tmp_path, "big.yaml", "bounds: [0, 1, 0, 1]\n" + "# padding\n" * 200)
    with pytest.raises(MapFormatError, match=r"big\.yaml: map file is larger than the limit of 1000 bytes"):
        load_map(f)


def test_duplicate_keys_in_a_path_file(tmp_path):
    f = write(tmp_path, "p.json", '{"format": "mprrt-path/1", "cost": 1, "cost": 2}')
    with pytest.raises(InvalidInputError, match=r"p\.json: not valid JSON \(duplicate key 'cost'\)"):
        read_path_file(f)
