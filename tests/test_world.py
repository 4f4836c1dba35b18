import math

import numpy as np
import pytest

import mprrt
from helpers import PAPER_DIR
from mprrt.world import Wall, World, load_map, load_vertex_file, save_map, save_vertex_file


def test_clearance_against_walls_polygons_and_bounds():
    w = World(
        [0, 10, 0, 10], walls=[Wall([[5, 0], [5, 6]], 0.1)], polygons=[[[1, 8], [2, 8], [2, 9], [1, 9]]]
    )
    pts = np.array([[3.0, 3.0], [5.0, 7.0], [1.5, 8.5], [1.5, 7.5], [9.5, 5.0], [5.0, 3.0]])
    c = w.clearance(pts)
    assert np.allclose(c[:2], [1.9, 0.9])
    assert c[2] < 0  # inside the polygon
    assert math.isclose(c[3], 0.5)  # below the polygon
    assert math.isclose(c[4], 0.5)  # near the right bound
    assert c[5] < 0  # inside the wall


def test_builtin_mazes_match_the_paper_files():
    for name, hw, bounds, start, goal in [
        ("maze_small", 0.1, [-10, 10, -10, 10], [-8, -8, 0], [8, -8]),
        ("maze_large", 0.01, [0, 30, 0, 30], [23, 27.5, math.pi / 2], [23, 3.5]),
    ]:
        w = load_map(name)
        raw = np.loadtxt(PAPER_DIR / f"{name}.txt")
        assert np.array_equal(w.walls[0].points[:-1], raw) and np.array_equal(w.walls[0].points[-1], raw[0])
        assert w.walls[0].half_width == hw
        assert w.bounds.tolist() == bounds and np.allclose(w.start, start) and np.allclose(w.goal, goal)


def test_vertex_file_loads_with_half_width():
    w = load_vertex_file(PAPER_DIR / "maze_small.txt", 0.1)
    assert w.bounds.tolist() == [-10, 10, -10, 10] and len(w.wall_segments) == 20
    with pytest.raises(mprrt.InvalidInputError, match="half-width"):
        load_map(str(PAPER_DIR / "maze_small.txt"))


@pytest.mark.parametrize("name", ["maze_small", "maze_large"])
def test_vertex_file_round_trip(tmp_path, name):
    world = load_map(name)
    hw = world.walls[0].half_width
    written = save_vertex_file(world, tmp_path / "out" / f"{name}.txt")
    back = load_vertex_file(written, hw)
    assert np.array_equal(back.walls[0].points, world.walls[0].points) and back.walls[0].half_width == hw
    # And it is the paper's file again, vertex for vertex.
    assert np.array_equal(np.loadtxt(written), np.loadtxt(PAPER_DIR / f"{name}.txt"))
    # The other way round: a vertex file written back out loads as the same wall.
    raw = load_vertex_file(PAPER_DIR / f"{name}.txt", hw)
    again = load_vertex_file(save_vertex_file(raw, tmp_path / "again.txt"), hw)
    assert np.array_equal(again.walls[0].points, raw.walls[0].points)


@pytest.mark.parametrize(
    "walls, polygons, why",
    [
        ([Wall([[1, 1], [2, 1], [1, 1]], 0.1), Wall([[3, 3], [4, 3], [3, 3]], 0.1)], [], "2 walls"),
        ([], [], "0 walls"),
        ([Wall([[1, 1], [2, 1], [1, 1]], 0.1)], [[[5, 5], [6, 5], [6, 6]]], "1 polygon"),
        ([Wall([[1, 1], [2, 1], [2, 2]], 0.1)], [], "not a closed polyline"),
    ],
)
def test_vertex_file_refuses_what_it_cannot_hold(tmp_path, walls, polygons, why):
    world = World([0, 10, 0, 10], walls, polygons, name="room")
    with pytest.raises(mprrt.InvalidInputError, match=rf"map 'room' cannot be written .*{why}"):
        save_vertex_file(world, tmp_path / "room.txt")
    assert not list(tmp_path.iterdir())  # nothing half-written


def test_map_written_by_someone_else_loads(tmp_path):
    # The README's example, typed by hand: inline lists, ints, no name.
    f = tmp_path / "room.yml"
    f.write_text(
        "bounds: [-10, 10, -10, 10]\n"
        "walls:\n  - points: [[-10, -10], [-10, 10], [0, 10]]\n    half_width: 0.1\n"
        "polygons:\n  - [[1, 1], [2, 1], [2, 2]]\n"
        "start: [-8, -8, 0]\ngoal: [8, -8]\n"
    )
    w = load_map(f)
    assert w.name == "room" and len(w.polygons) == 1 and w.goal.tolist() == [8, -8]


def test_save_and_load_round_trip(tmp_path, maze_large):
    save_map(maze_large, tmp_path / "m.yaml")
    back = load_map(tmp_path / "m.yaml")
    assert np.array_equal(back.wall_segments, maze_large.wall_segments)
    assert np.array_equal(back.start, maze_large.start)


@pytest.mark.parametrize(
    "text, match",
    [
        ("walls: []\n", "missing field 'bounds'"),
        ("bounds: [0, 10, 0]\n", "bounds must have shape"),
        ("bounds: [10, 0, 0, 10]\n", "min < max"),
        ("bounds: [0, 10, 0, .nan]\n", "finite"),
        ("bounds: [0, 10, 0, 10]\nwalls:\n  - points: [[0, 0], [1, 1]]\n", r"walls\[0\]' must be a mapping"),
        (
            "bounds: [0, 10, 0, 10]\nwalls:\n  - {points: [[0, 0], [1, 1]], half_width: -1}\n",
            r"walls\[0\].*greater than 0",
        ),
        ("bounds: [0, 10, 0, 10]\nwalls:\n  - {points: [[0, 0]], half_width: 1}\n", "at least 2 points"),
        ("bounds: [0, 10, 0, 10]\npolygons:\n  - [[0, 0], [1, 1]]\n", r"polygons\[0\] needs at least 3"),
        ("bounds: [0, 10, 0, 10]\npolygons:\n  - [[0, 0], [1, 1], [1, 0], [0, 1]]\n", "not a simple polygon"),
        ("bounds: [0, 10, 0, 10]\ngoal: [1]\n", "goal must be"),
        ("bounds: [0, 10, 0, 10]\nstart: [1, 2]\n", "start must have shape"),
        ("bounds: [0, 10, 0, 10]\nobstacles: []\n", "unknown field"),
        ("bounds: [0, 10\n", "not valid YAML"),
    ],
)
def test_malformed_maps_name_file_and_field(tmp_path, text, match):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(mprrt.MapFormatError, match=match) as info:
        load_map(f)
    assert "bad.yaml" in str(info.value)


def test_unknown_map_lists_builtins():
    with pytest.raises(mprrt.InvalidInputError, match="maze_small, maze_large"):
        load_map("maze_medium")


def test_bad_vertex_file(tmp_path):
    f = tmp_path / "v.txt"
    f.write_text("0 0\n1 x\n")
    with pytest.raises(mprrt.MapFormatError, match="line 2"):
        load_vertex_file(f, 0.1)
