"""The command line on grid maps: ROS map_server and MovingAI files, scenarios, maps show/convert,
and their bad input (one line on stderr, exit 2, nothing written)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

import mprrt
from helpers import DATA
from mprrt.cli import main
from mprrt.validate import validate_document

MAPS = DATA / "maps"
MAZE = str(MAPS / "maze512-32-9.map")
MAZE_SCEN = str(MAPS / "maze512-32-9.map.scen")


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_a_movingai_scenario(tmp_path, capsys):
    out = tmp_path / "out"
    code, stdout, err = run(
        capsys,
        "plan",
        "--map",
        MAZE,
        "--resolution",
        "0.25",
        "--scenario",
        MAZE_SCEN,
        "--index",
        "17",
        "--primitives",
        "TURTLE3",
        "--planner",
        "rrt",
        "--robot-radius",
        "0.1",
        "--max-iterations",
        "5000",
        "--no-figure",
        "--out",
        out,
    )
    assert code == 0, err
    assert stdout.startswith("found: cost") and stdout.count("\n") == 1
    # The scenario's optimal 8-connected grid length (7.65685425 cells of 0.25 m) beside the path's.
    assert "length " in stdout and "scenario 17 optimal grid length 1.914 (8-connected)" in stdout
    doc = json.loads((out / "path.json").read_text())
    world = mprrt.load_map(MAZE, resolution=0.25)
    scenario = mprrt.load_scenarios(MAZE_SCEN)[17]
    assert doc["start"][:2] == scenario.start_point(world).tolist()  # the start cell's centre
    assert doc["goal"]["position"] == scenario.goal_point(world).tolist()
    # The path validates, independently of the planner, on the same map read the same way.
    assert validate_document(doc, world).ok
    code, stdout, _ = run(capsys, "validate", out / "path.json", "--map", MAZE, "--resolution", "0.25")
    assert code == 0 and stdout.startswith("valid")
    # The file records how its map was read, so the same map needs no --resolution again...
    assert doc["map_options"] == {"resolution": 0.25}
    code, stdout, _ = run(capsys, "validate", out / "path.json", "--map", MAZE)
    assert code == 0 and stdout.startswith("valid")
    # ...while the command line still overrides it (1 m cells: another world, the path fails).
    code, stdout, _ = run(capsys, "validate", out / "path.json", "--map", MAZE, "--resolution", "1")
    assert code == 1 and stdout.startswith("invalid")


def test_plan_on_a_ros_map(tmp_path, capsys):
    out = tmp_path / "out"
    code, _, err = run(
        capsys,
        *("plan", "--map", MAPS / "depot.yaml", "--primitives", "TURTLE3", "--robot-radius", "0.2"),
        *("--start", "2,2", "--goal", "4,2", "--max-iterations", "5000", "--no-figure", "--out", out),
    )
    assert code == 0, err
    doc = json.loads((out / "path.json").read_text())
    assert validate_document(doc, mprrt.load_map(MAPS / "depot.yaml")).ok


def test_maps_convert_round_trip(tmp_path, capsys):
    code, stdout, err = run(
        capsys, "maps", "convert", MAPS / "tb3_sandbox.yaml", "--out", tmp_path / "tb3.yaml"
    )
    assert code == 0, err
    assert stdout.count("\n") == 1 and "grid 384 x 384 cells of 0.05" in stdout and "tb3.png" in stdout
    original, back = mprrt.load_map(MAPS / "tb3_sandbox.yaml"), mprrt.load_map(tmp_path / "tb3.yaml")
    assert np.array_equal(back.grid.occupied, original.grid.occupied)
    assert back.grid.resolution == original.grid.resolution
    assert np.array_equal(back.grid.origin, original.grid.origin) and np.array_equal(
        back.bounds, original.bounds
    )
    # --unknown free frees the unknown cells, and the converted map keeps that choice.
    code, _, _ = run(
        capsys,
        "maps",
        "convert",
        MAPS / "tb3_sandbox.yaml",
        "--unknown",
        "free",
        "--out",
        tmp_path / "f.yaml",
    )
    assert code == 0
    freed = mprrt.load_map(tmp_path / "f.yaml")
    assert freed.grid.occupied.sum() < original.grid.occupied.sum()
    # A MovingAI map at its --resolution; a built-in map (no grid) as plain YAML.
    code, stdout, _ = run(
        capsys, "maps", "convert", MAPS / "arena.map", "--resolution", "0.5", "--out", tmp_path / "a.yml"
    )
    assert code == 0 and mprrt.load_map(tmp_path / "a.yml").bounds.tolist() == [0.0, 24.5, 0.0, 24.5]
    code, stdout, _ = run(capsys, "maps", "convert", "maze_small", "--out", tmp_path / "m.yaml")
    assert code == 0 and not (tmp_path / "m.png").exists()


@pytest.mark.parametrize("source", ["depot.yaml", "arena.map"])
def test_maps_show_draws_a_map(tmp_path, capsys, source):
    code, stdout, err = run(capsys, "maps", "show", MAPS / source, "--out", tmp_path / "map.png")
    assert code == 0, err
    assert stdout.count("\n") == 1 and "grid" in stdout
    with Image.open(tmp_path / "map.png") as img:
        assert img.format == "PNG" and img.size[0] > 100


# --- bad input -------------------------------------------------------------------------------------


def pgm(path, width=2, height=1, data=None):
    path.write_bytes(
        f"P5\n{width} {height}\n255\n".encode() + (bytes(width * height) if data is None else data)
    )


def ros(tmp_path, image="m.pgm", **fields):
    meta = {"image": image, "resolution": 0.5, "origin": [0, 0, 0], "negate": 0}
    meta |= {"occupied_thresh": 0.65, "free_thresh": 0.25, **fields}
    (tmp_path / "m.yaml").write_text("".join(f"{k}: {v}\n" for k, v in meta.items()))
    return tmp_path / "m.yaml"


def setup_missing_image(t):
    return ros(t, image="gone.pgm")


def setup_thresholds_outside(t):
    pgm(t / "m.pgm")
    return ros(t, occupied_thresh=1.2)


def setup_thresholds_unordered(t):
    pgm(t / "m.pgm")
    return ros(t, free_thresh=0.8)


def setup_negative_resolution(t):
    pgm(t / "m.pgm")
    return ros(t, resolution=-0.05)


def setup_huge_resolution(t):
    pgm(t / "m.pgm")
    return ros(t, resolution="1e308")


def setup_random_pgm(t):
    (t / "m.pgm").write_bytes(np.random.default_rng(10).bytes(4096))
    return ros(t)


def setup_random_png(t):
    (t / "m.png").write_bytes(b"\x89PNG\r\n\x1a\n" + np.random.default_rng(11).bytes(4096))
    return ros(t, image="m.png")


def setup_truncated_pgm(t):
    pgm(t / "m.pgm", 50, 50, bytes(100))
    return ros(t)


def setup_huge_pgm_header(t):
    pgm(t / "m.pgm", 100000, 100000, bytes(1000))
    return ros(t)


def setup_own_grid_missing_image(t):
    (t / "m.yaml").write_text("grid: {image: gone.png, resolution: 1, origin: [0, 0]}\n")
    return t / "m.yaml"


def setup_own_grid_wrong_size(t):
    Image.fromarray(np.zeros((3, 4), np.uint8)).save(t / "g.png")
    (t / "m.yaml").write_text("grid: {image: g.png, resolution: 1, origin: [0, 0], size: [4, 4]}\n")
    return t / "m.yaml"


def setup_own_grid_wrong_type(t):
    Image.fromarray(np.zeros((3, 4), np.uint8)).save(t / "g.png")
    (t / "m.yaml").write_text("grid: {image: g.png, resolution: [1], origin: [0, 0]}\n")
    return t / "m.yaml"


def setup_truncated_map(t):
    (t / "m.map").write_text("type octile\nheight 4\nwidth 3\nmap\n...\n...\n")
    return t / "m.map"


def setup_random_map(t):
    (t / "m.map").write_bytes(np.random.default_rng(12).bytes(4096))
    return t / "m.map"


def setup_neither_yaml(t):
    (t / "m.yaml").write_text("size: 3\n")
    return t / "m.yaml"


def setup_alias_bomb(t):
    lines = ["image: m.pgm", "resolution: 0.05", "a: &a [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"{c}: &{c} [{', '.join(['*' + p] * 10)}]" for p, c in zip("abcdef", "bcdefg", strict=True)]
    (t / "m.yaml").write_text("\n".join(lines) + "\n")
    return t / "m.yaml"


def random_scen(t):
    (t / "s.scen").write_bytes(np.random.default_rng(13).bytes(4096))
    return t / "s.scen"


def garbled_scen(t):
    (t / "s.scen").write_text("version 1\n0\tmaze512-32-9.map\t512\t512\t1\t2\n")
    return t / "s.scen"


PLAN = ("plan", "--primitives", "TURTLE3")
MAP_ERRORS = [
    (setup_missing_image, "gone.pgm: cannot read map image"),
    (setup_thresholds_outside, "field 'occupied_thresh' must be in [0, 1], got 1.2"),
    (setup_thresholds_unordered, "free_thresh (0.8) must be less than occupied_thresh (0.65)"),
    (setup_negative_resolution, "field 'resolution' must be greater than 0, got -0.05"),
    (setup_huge_resolution, "field 'resolution': 1e+308 a cell makes the 2 x 1 grid reach inf"),
    (setup_random_pgm, "m.pgm: map image is not an image in a format Pillow reads"),
    (setup_random_png, "m.png: map image is not an image in a format Pillow reads"),
    (setup_truncated_pgm, "m.pgm: cannot decode the image (image file is truncated"),
    (setup_huge_pgm_header, "m.pgm: map image is too large: its header claims 10,000,000,000 pixels"),
    (setup_own_grid_missing_image, "gone.png: cannot read grid image"),
    (setup_own_grid_wrong_size, "g.png: grid image is 4 x 3 pixels, but"),
    (setup_own_grid_wrong_type, "field 'grid': grid resolution must be a number"),
    (setup_truncated_map, "m.map: line 7: the file ends after 2 of its 4 rows"),
    (setup_random_map, "m.map: map file is not UTF-8"),
    (setup_neither_yaml, "not a map: an mprrt map has 'bounds' or 'grid'"),
    (setup_alias_bomb, "m.yaml: aliases expand to more than"),
]


def map_rows():
    """Each bad map through every command that reads a map."""
    for setup, match in MAP_ERRORS:
        name = setup.__name__.removeprefix("setup_")
        yield pytest.param(
            setup,
            lambda f, out, p: [*PLAN, "--map", f, "--start", "1,1", "--out", out],
            match,
            id=f"plan-{name}",
        )
        yield pytest.param(
            setup,
            lambda f, out, p: ["maps", "convert", f, "--out", out / "c.yaml"],
            match,
            id=f"convert-{name}",
        )
    setup, match = MAP_ERRORS[0]
    yield pytest.param(setup, lambda f, out, p: ["maps", "show", f, "--out", out / "s.png"], match, id="show")
    yield pytest.param(setup, lambda f, out, p: ["validate", p, "--map", f], match, id="validate")
    yield pytest.param(
        setup, lambda f, out, p: ["animate", p, "--map", f, "--out", out / "a.gif"], match, id="animate"
    )


@pytest.fixture(scope="module")
def path_file(tmp_path_factory):
    """A path file to give validate and animate (planned on a built-in map)."""
    out = tmp_path_factory.mktemp("path")
    assert (
        main(["plan", "--map", "maze_small", "--primitives", "CAR1", "--no-figure", "--out", str(out)]) == 0
    )
    return out / "path.json"


def scenario(index, *extra, scen=MAZE_SCEN):
    """``plan`` on the maze with problem ``index`` of ``scen`` (a file, or a function writing one)."""

    def command(t, out):
        scen_file = scen(t) if callable(scen) else scen
        return [*PLAN, "--map", MAZE, "--scenario", scen_file, "--index", index, *extra, "--out", out]

    return command


OTHER_ERRORS = [
    pytest.param(scenario("8010"), "--index 8010 is out of range: ", id="index-past-the-end"),
    pytest.param(scenario("-1"), "problems, 0 to 8009", id="negative-index"),
    pytest.param(
        scenario("17", "--start", "1,1"),
        "--scenario gives the start and the goal: leave out --start",
        id="with-start",
    ),
    pytest.param(scenario("17", "--goal", "1,1"), "leave out --goal", id="with-goal"),
    pytest.param(scenario("17", scen=random_scen), "s.scen: scenario file is not UTF-8", id="random-scen"),
    pytest.param(scenario("0", scen=garbled_scen), "s.scen line 2: expected 9 fields", id="garbled-scen"),
    pytest.param(
        scenario("0", scen=str(MAPS / "arena.map.scen")),
        "the scenario is for a 49 x 49 map (maps/dao/arena.map), but map 'maze512-32-9' is 512 x 512 cells",
        id="scenario-for-another-map",
    ),
    pytest.param(
        lambda t, out: [*PLAN, "--map", MAZE, "--scenario", MAZE_SCEN, "--out", out],
        "needs --index N",
        id="no-index",
    ),
    pytest.param(
        lambda t, out: [*PLAN, "--map", MAZE, "--index", "3", "--out", out],
        "give --scenario FILE",
        id="index-alone",
    ),
    pytest.param(
        lambda t, out: [*PLAN, "--map", MAPS / "depot.yaml", "--resolution", "0.1", "--out", out],
        "a cell size (--resolution) applies only to MovingAI .map grids",
        id="resolution-on-ros",
    ),
    pytest.param(
        lambda t, out: [*PLAN, "--map", MAZE, "--unknown", "free", "--out", out],
        "(--unknown) applies only to ROS map_server maps",
        id="unknown-on-movingai",
    ),
    pytest.param(
        lambda t, out: [*PLAN, "--map", MAPS / "depot.yaml", "--unknown", "maybe", "--out", out],
        "invalid choice: 'maybe'",
        id="unknown-choice",
    ),
    pytest.param(
        lambda t, out: [*PLAN, "--map", MAZE, "--resolution", "-0.25", "--out", out],
        "resolution (--resolution) must be a finite number above 0",
        id="negative-movingai-resolution",
    ),
    pytest.param(
        lambda t, out: [*PLAN, "--map", MAZE, "--resolution", "1e308", "--out", out],
        "resolution (--resolution): 1e+308 a cell makes the 512 x 512 grid reach inf",
        id="huge-movingai-resolution",
    ),
    pytest.param(
        lambda t, out: ["maps", "convert", MAPS / "arena.map", "--out", out / "a.png"],
        "maps convert writes YAML",
        id="convert-to-png",
    ),
    pytest.param(
        lambda t, out: ["maps", "show", MAPS / "depot.pgm", "--out", out / "s.png"],
        "is an image: load the map YAML that names it",
        id="show-an-image",
    ),
]


def check_bad(capsys, argv, match, out):
    code, stdout, err = run(capsys, *argv)
    assert code == 2, err
    assert match in err, err
    assert err.count("\n") == 1 and stdout == ""
    assert not out.exists()  # nothing written


@pytest.mark.parametrize("setup, command, match", list(map_rows()))
def test_bad_maps_are_one_line_and_exit_2(tmp_path, capsys, path_file, setup, command, match):
    out = tmp_path / "out"
    check_bad(capsys, command(setup(tmp_path), out, path_file), match, out)


@pytest.mark.parametrize("command, match", OTHER_ERRORS)
def test_bad_scenarios_and_map_options_are_one_line_and_exit_2(tmp_path, capsys, command, match):
    out = tmp_path / "out"
    check_bad(capsys, command(tmp_path, out), match, out)


@pytest.mark.parametrize("options", [[1, 2], {"colour": "red"}, {"resolution": -1.0}, {"resolution": "x"}])
def test_a_path_file_with_bad_map_options_is_one_line_and_exit_2(tmp_path, capsys, options):
    out = tmp_path / "out"
    code, _, err = run(
        capsys, "plan", "--map", "maze_small", "--primitives", "CAR1", "--no-figure", "--out", out
    )
    assert code == 0, err
    doc = json.loads((out / "path.json").read_text())
    doc["map_options"] = options
    (out / "path.json").write_text(json.dumps(doc))
    for command in (["validate", out / "path.json", "--map", "maze_small"],
                    ["animate", out / "path.json", "--out", tmp_path / "a.gif"]):  # fmt: skip
        code, _, err = run(capsys, *command)
        assert code == 2 and err.count("\n") == 1, err
        assert "map_options" in err or "resolution" in err
    assert not (tmp_path / "a.gif").exists()
