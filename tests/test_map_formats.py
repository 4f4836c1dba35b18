"""Map formats users bring: ROS map_server YAML + image, MovingAI .map and .scen, and the own
YAML format's grid block (with save_map's round trip)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from PIL import Image

import mprrt
from helpers import DATA
from mprrt.errors import InvalidInputError, MapFormatError
from mprrt.world import (
    OccupancyGrid,
    World,
    cell_centre,
    classify_pixels,
    load_map,
    load_movingai_map,
    load_ros_map,
    load_scenarios,
    save_map,
)

MAPS = DATA / "maps"


# --- helpers: small images and YAMLs written by hand --------------------------------------------


def pgm_pixels(path) -> np.ndarray:
    """A binary 8-bit PGM's pixels, parsed without Pillow (an independent reading)."""
    data = path.read_bytes()
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos : pos + 1].isspace():
            pos += 1
        if data[pos : pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end : end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    assert fields[0] == b"P5" and fields[3] == b"255"
    width, height = int(fields[1]), int(fields[2])
    return np.frombuffer(data[pos + 1 : pos + 1 + width * height], dtype=np.uint8).reshape(height, width)


def write_pgm(path, pixels, *, maxval=255, ascii=False, comment="# written by a test") -> None:
    pixels = np.asarray(pixels)
    h, w = pixels.shape
    if ascii:
        rows = "\n".join(" ".join(str(int(v)) for v in row) + " # a row" for row in pixels)
        path.write_text(f"P2\n{comment}\n{w} {h}\n{comment}\n{maxval}\n{rows}\n")
        return
    dtype = ">u2" if maxval > 255 else np.uint8
    path.write_bytes(f"P5\n{comment}\n{w} {h}\n{maxval}\n".encode() + pixels.astype(dtype).tobytes())


def write_ros(tmp_path, image="m.pgm", *, name="m", **fields):
    meta = {
        "image": image,
        "resolution": 0.5,
        "origin": [0, 0, 0],
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.25,
        **fields,
    }
    text = "".join(f"{k}: {v}\n" for k, v in meta.items() if v is not None)
    f = tmp_path / f"{name}.yaml"
    f.write_text(text)
    return f


def ros_classes(tmp_path, pixels, mode=None, unknown=None, **fields) -> np.ndarray:
    """Occupied (1) or free (0) per pixel, in image order (row 0 the top), as loaded."""
    write_pgm(tmp_path / "m.pgm", np.array([pixels], dtype=np.uint8))
    f = write_ros(tmp_path, mode=mode, **fields)
    world = load_ros_map(f) if unknown is None else load_ros_map(f, unknown=unknown)
    return world.grid.occupied[::-1].astype(int)


# --- ROS map_server: the real files --------------------------------------------------------------


def test_depot_loads_as_nav2_reads_it():
    world = load_map(MAPS / "depot.yaml")
    img = pgm_pixels(MAPS / "depot.pgm")
    assert world.name == "depot" and world.grid.shape == img.shape == (307, 604)
    assert world.grid.resolution == 0.05 and world.grid.origin.tolist() == [0.0, 0.0]
    assert world.bounds.tolist() == [0.0, 604 * 0.05, 0.0, 307 * 0.05]
    # p = 1 - v/255: 0 is occupied; 205 (p 0.196) and 254 are free under free_thresh 0.25.
    assert np.array_equal(world.grid.occupied[::-1], img == 0)
    assert world.start is None and world.goal is None


def test_tb3_sandbox_without_mode_is_trinary_and_unknown_is_occupied(tmp_path):
    world = load_map(MAPS / "tb3_sandbox.yaml")
    img = pgm_pixels(MAPS / "tb3_sandbox.pgm")  # has a comment line in its header
    assert world.grid.shape == (384, 384) and world.grid.origin.tolist() == [-10.0, -10.0]
    # 205 gives p = 50/255 = 0.19608 > free_thresh 0.196: unknown, so an obstacle by default.
    assert np.array_equal(world.grid.occupied[::-1], (img == 0) | (img == 205))
    free = load_map(MAPS / "tb3_sandbox.yaml", unknown="free")
    assert np.array_equal(free.grid.occupied[::-1], img == 0)
    # The same file with the mode spelled out (in nav2's case-insensitive way) reads the same.
    (tmp_path / "tb3_sandbox.pgm").write_bytes((MAPS / "tb3_sandbox.pgm").read_bytes())
    text = (MAPS / "tb3_sandbox.yaml").read_text() + "mode: Trinary\n"
    (tmp_path / "tb3.yaml").write_text(text)
    assert np.array_equal(load_map(tmp_path / "tb3.yaml").grid.occupied, world.grid.occupied)


def test_image_row_zero_is_the_top_of_the_map(tmp_path):
    write_pgm(tmp_path / "m.pgm", np.array([[0, 0, 0], [255, 255, 255]], dtype=np.uint8))
    world = load_ros_map(write_ros(tmp_path, origin=[1, -2, 0]))
    assert world.bounds.tolist() == [1.0, 2.5, -2.0, -1.0]
    # The black top row is the high-y row.
    assert world.is_clear(np.array([[1.75, -1.75]]), 0.0).tolist() == [True]
    assert world.is_clear(np.array([[1.75, -1.25]]), 0.0).tolist() == [False]


# --- ROS thresholds at their boundaries (inclusive), each mode, negate, alpha ---------------------

#: Thresholds whose boundary pixels land exactly on them in nav2's float32 arithmetic:
#: p(51) = 1 - 51/255 = 0.8 and p(102) = 0.6.
EXACT = {"occupied_thresh": 0.8, "free_thresh": 0.6}


@pytest.mark.parametrize("mode", [None, "trinary", "scale"])
def test_trinary_and_scale_thresholds_are_inclusive(tmp_path, mode):
    pixels = [0, 51, 52, 101, 102, 255]
    # occupied p >= 0.8; unknown in between (scale too: its in-between values are not free);
    # free p <= 0.6.
    assert ros_classes(tmp_path, pixels, mode, **EXACT).tolist() == [[1, 1, 1, 1, 0, 0]]
    assert ros_classes(tmp_path, pixels, mode, unknown="free", **EXACT).tolist() == [[1, 1, 0, 0, 0, 0]]


def test_the_classes_match_nav2_float32_arithmetic():
    grey = np.arange(256, dtype=np.uint8)[None, :]
    classes = classify_pixels(grey, occupied_thresh=0.65, free_thresh=0.196)[0]
    p = (1.0 - grey[0] / 255.0).round(6)  # far from any threshold but at 0.65 and 0.196
    assert (classes[p >= 0.651] == 1).all() and (classes[p <= 0.195] == 0).all()
    assert classes[89] == 1 and classes[90] == -1  # p 0.65098 and 0.64706
    assert classes[205] == -1 and classes[206] == 0  # p 0.19608 and 0.19216
    # The extreme thresholds still hold their pixel: p = 1 >= 1 and p = 0 <= 0.
    ends = classify_pixels(np.array([[0, 1, 254, 255]], np.uint8), occupied_thresh=1.0, free_thresh=0.0)
    assert ends.tolist() == [[1, -1, -1, 0]]


def test_negate_reads_white_as_occupied(tmp_path):
    pixels = [0, 153, 154, 203, 204, 255]  # p = v / 255: 0.6 at 153, 0.8 at 204
    for negate in ("1", "true"):
        got = ros_classes(tmp_path, pixels, negate=negate, unknown="free", **EXACT)
        assert got.tolist() == [[0, 0, 0, 0, 1, 1]]
    got = ros_classes(tmp_path, pixels, negate="true", **EXACT)  # unknown stays an obstacle
    assert got.tolist() == [[0, 0, 1, 1, 1, 1]]


def test_raw_mode_reads_levels_as_percent_and_ignores_negate(tmp_path):
    pixels = [0, 25, 26, 64, 65, 100, 101, 255]
    expected = [[0, 0, 1, 1, 1, 1, 1, 1]]  # unknown (26..64, above 100) is an obstacle
    assert ros_classes(tmp_path, pixels, "raw").tolist() == expected
    assert ros_classes(tmp_path, pixels, "raw", negate=1).tolist() == expected
    free = ros_classes(tmp_path, pixels, "raw", unknown="free")
    assert free.tolist() == [[0, 0, 0, 0, 1, 1, 0, 0]]


def test_png_with_alpha_makes_translucent_pixels_unknown(tmp_path):
    # RGBA: black opaque, black translucent, white opaque, white fully transparent.
    rgba = np.array([[[0, 0, 0, 255], [0, 0, 0, 254], [255, 255, 255, 255], [255, 255, 255, 0]]], np.uint8)
    Image.fromarray(rgba).save(tmp_path / "m.png")
    f = write_ros(tmp_path, image="m.png")
    assert load_ros_map(f).grid.occupied[::-1].astype(int).tolist() == [[1, 1, 0, 1]]
    assert load_ros_map(f, unknown="free").grid.occupied[::-1].astype(int).tolist() == [[1, 0, 0, 0]]
    # Grey with alpha (LA) the same; scale mode too; raw mode ignores alpha.
    Image.fromarray(rgba[..., [0, 3]]).save(tmp_path / "m.png")
    assert load_ros_map(f, unknown="free").grid.occupied[::-1].astype(int).tolist() == [[1, 0, 0, 0]]
    f = write_ros(tmp_path, image="m.png", mode="scale")
    assert load_ros_map(f, unknown="free").grid.occupied[::-1].astype(int).tolist() == [[1, 0, 0, 0]]


def test_colour_is_made_grey_by_luma_not_the_channel_mean(tmp_path):
    # Rec. 601 luma: red 76, green 149, blue 29 (the mean would give 85 for all three).
    rgb = np.array([[[255, 0, 0], [0, 255, 0], [0, 0, 255], [128, 128, 128]]], np.uint8)
    Image.fromarray(rgb).save(tmp_path / "m.png")
    f = write_ros(tmp_path, image="m.png")
    # p: red 0.702 occupied, green 0.416 unknown, blue 0.886 occupied, grey 0.498 unknown.
    assert load_ros_map(f, unknown="free").grid.occupied[::-1].astype(int).tolist() == [[1, 0, 1, 0]]
    assert classify_pixels(np.array([[76, 149, 29]], np.uint8)).tolist() == [[1, -1, 1]]


def test_palette_and_grey_pngs_with_a_transparent_colour(tmp_path):
    pal = Image.new("P", (3, 1))
    pal.putpalette([0, 0, 0, 255, 255, 255, 255, 255, 255])
    pal.putdata([0, 1, 2])
    pal.save(tmp_path / "m.png", transparency=2)  # index 2: white, transparent
    f = write_ros(tmp_path, image="m.png")
    assert load_ros_map(f).grid.occupied[::-1].astype(int).tolist() == [[1, 0, 1]]
    pal.save(tmp_path / "m.png")  # no transparency: index 2 is plain white
    assert load_ros_map(f).grid.occupied[::-1].astype(int).tolist() == [[1, 0, 0]]
    grey = Image.fromarray(np.array([[0, 255, 254]], np.uint8))
    grey.save(tmp_path / "m.png", transparency=254)
    assert load_ros_map(f).grid.occupied[::-1].astype(int).tolist() == [[1, 0, 1]]


def test_pgm_ascii_with_comments_and_16_bit(tmp_path):
    pixels = np.array([[0, 51, 52, 101, 102, 255]])
    f = write_ros(tmp_path, **EXACT)
    expected = [[1, 1, 1, 1, 0, 0]]
    write_pgm(tmp_path / "m.pgm", pixels, ascii=True)
    assert load_ros_map(f).grid.occupied[::-1].astype(int).tolist() == expected
    # 16 bits: k * 257 is level k; nav2's GraphicsMagick truncates the rest (102 * 257 - 1 is 101).
    write_pgm(tmp_path / "m.pgm", pixels * 257, maxval=65535)
    assert load_ros_map(f).grid.occupied[::-1].astype(int).tolist() == expected
    write_pgm(tmp_path / "m.pgm", np.array([[0, 102 * 257 - 1, 102 * 257]]), maxval=65535)
    assert load_ros_map(f, unknown="free").grid.occupied[::-1].astype(int).tolist() == [[1, 0, 0]]
    assert load_ros_map(f).grid.occupied[::-1].astype(int).tolist() == [[1, 1, 0]]
    write_pgm(tmp_path / "m.pgm", pixels * 257, maxval=65535, ascii=True)
    assert load_ros_map(f).grid.occupied[::-1].astype(int).tolist() == expected


def test_image_path_is_relative_to_the_yaml_or_absolute(tmp_path, monkeypatch):
    sub = tmp_path / "maps"
    sub.mkdir()
    write_pgm(sub / "m.pgm", np.array([[0, 255]], np.uint8))
    monkeypatch.chdir(tmp_path)  # not the YAML's folder
    assert load_map(write_ros(sub)).grid.shape == (1, 2)
    assert load_map(write_ros(tmp_path, image=str(sub / "m.pgm"), name="abs")).grid.shape == (1, 2)


@pytest.mark.parametrize(
    "fields, match",
    [
        ({"occupied_thresh": 1.5}, "field 'occupied_thresh' must be in [0, 1], got 1.5"),
        ({"free_thresh": -0.1}, "field 'free_thresh' must be in [0, 1]"),
        ({"free_thresh": 0.7}, "free_thresh (0.7) must be less than occupied_thresh (0.65)"),
        ({"free_thresh": 0.65}, "must be less than"),
        ({"occupied_thresh": "high"}, "field 'occupied_thresh' must be a number"),
        ({"occupied_thresh": "true"}, "must be a number"),
        ({"resolution": -0.05}, "field 'resolution' must be greater than 0"),
        ({"resolution": 0}, "field 'resolution' must be greater than 0"),
        ({"resolution": ".nan"}, "field 'resolution' must be finite"),
        ({"resolution": "1e308"}, "field 'resolution': 1e+308 a cell makes the 2 x 1 grid reach inf"),
        ({"origin": "[0, 0, 0.5]"}, "a rotated map (yaw 0.5) is not supported"),
        ({"origin": "[0, 0]"}, "field 'origin' must be [x, y, yaw]"),
        ({"origin": "[1e300, 0, 0]"}, "field 'origin': [1e+300, 0] is out of range"),
        ({"negate": 2}, "field 'negate' must be 0, 1, false or true"),
        ({"mode": "fancy"}, "field 'mode' must be one of trinary, scale, raw"),
        ({"negate": None}, "missing field(s) ['negate']"),
        ({"image": "''"}, "field 'image' must be a file name"),
        ({"image": "nowhere.pgm"}, "nowhere.pgm: cannot read map image"),
    ],
)
def test_bad_ros_fields_are_refused_naming_file_and_field(tmp_path, fields, match):
    write_pgm(tmp_path / "m.pgm", np.array([[0, 255]], np.uint8))
    f = write_ros(tmp_path, **fields)
    with pytest.raises(MapFormatError) as info:
        load_map(f)
    assert match in str(info.value)
    assert "m.yaml" in str(info.value) or "nowhere.pgm" in str(info.value)


@pytest.mark.parametrize(
    "content, match",
    [
        (b"", "is an empty file"),
        (np.random.default_rng(0).bytes(3000), "not an image in a format Pillow reads"),
        (b"\x89PNG\r\n\x1a\n" + np.random.default_rng(1).bytes(3000), "not an image in a format"),
        (b"P5\n10 10\n255\n" + bytes(5), "cannot decode the image (image file is truncated"),
        (b"P2\n2 1\n255\n0 x\n", "cannot decode the image"),
        (b"P5\n100000 100000\n255\n" + bytes(100), "its header claims 10,000,000,000 pixels"),
        (b"P5\n9000 9000\n255\n", "map image of 9000 x 9000 pixels is too large"),
    ],
)
def test_hostile_images_are_refused_naming_the_file(tmp_path, content, match):
    (tmp_path / "m.pgm").write_bytes(content)
    with pytest.raises(MapFormatError) as info:
        load_map(write_ros(tmp_path))
    assert match in str(info.value) and "m.pgm" in str(info.value)


def test_a_truncated_png_is_refused(tmp_path):
    noise = np.random.default_rng(5).integers(0, 256, (40, 40), dtype=np.uint8)  # incompressible
    Image.fromarray(noise).save(tmp_path / "m.png")
    data = (tmp_path / "m.png").read_bytes()
    (tmp_path / "m.png").write_bytes(data[: len(data) // 2])
    with pytest.raises(MapFormatError, match=re.escape("m.png: cannot decode the image")):
        load_map(write_ros(tmp_path, image="m.png"))


def test_yaml_kinds_are_told_apart_by_their_keys(tmp_path):
    f = tmp_path / "other.yaml"
    f.write_text("colour: blue\n")
    with pytest.raises(MapFormatError) as info:
        load_map(f)
    msg = str(info.value)
    assert "'bounds' or 'grid'" in msg and "'image' and 'resolution'" in msg and "['colour']" in msg
    with pytest.raises(InvalidInputError, match="is an image: load the map YAML"):
        load_map(MAPS / "depot.pgm")
    # A ROS map short of a key is told which; an own-format map without bounds, likewise.
    f.write_text("image: m.pgm\norigin: [0, 0, 0]\n")
    with pytest.raises(MapFormatError, match=re.escape("missing field(s) ['resolution', 'negate'")):
        load_map(f)
    f.write_text("walls: []\n")
    with pytest.raises(MapFormatError, match="missing field 'bounds'"):
        load_map(f)


def test_a_yaml_map_under_a_map_name_is_still_yaml(tmp_path):
    # maps export writes any name it is given: a .map file whose first line is YAML's is YAML.
    (tmp_path / "ros.map").write_text(
        (MAPS / "depot.yaml").read_text().replace("depot.pgm", str(MAPS / "depot.pgm"))
    )
    assert load_map(tmp_path / "ros.map").grid.shape == (307, 604)
    save_map(load_map("maze_small"), tmp_path / "own.map")
    assert load_map(tmp_path / "own.map").walls[0].half_width == 0.1
    with pytest.raises(InvalidInputError, match="--resolution"):
        load_map(tmp_path / "own.map", resolution=2.0)


def test_map_options_are_refused_where_they_do_not_apply():
    with pytest.raises(InvalidInputError, match="--resolution"):
        load_map(MAPS / "depot.yaml", resolution=0.1)
    with pytest.raises(InvalidInputError, match="--resolution"):
        load_map("maze_small", resolution=0.1)
    with pytest.raises(InvalidInputError, match="--unknown"):
        load_map(MAPS / "arena.map", unknown="free")
    with pytest.raises(InvalidInputError, match="--unknown"):
        load_map("maze_small", unknown="occupied")
    with pytest.raises(InvalidInputError, match="'occupied' or 'free'"):
        load_map(MAPS / "depot.yaml", unknown="maybe")
    with pytest.raises(InvalidInputError, match="wall half-width"):
        load_map(MAPS / "arena.map", half_width=0.1)


def test_hostile_ros_yaml_is_refused(tmp_path):
    bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi", strict=True)
    )
    f = tmp_path / "bomb.yaml"
    f.write_text("image: m.pgm\nresolution: 0.05\n" + bomb)
    with pytest.raises(MapFormatError, match=re.escape("bomb.yaml: aliases expand to more than")):
        load_map(f)
    f.write_text("image: m.pgm\nresolution: " + "[" * 200 + "]" * 200 + "\n")
    with pytest.raises(MapFormatError, match="nested deeper than"):
        load_map(f)


# --- MovingAI .map --------------------------------------------------------------------------------


def test_real_movingai_maps_load():
    arena = load_map(MAPS / "arena.map")
    assert arena.name == "arena" and arena.grid.shape == (49, 49) and arena.grid.resolution == 1.0
    assert arena.bounds.tolist() == [0.0, 49.0, 0.0, 49.0] and arena.grid.origin.tolist() == [0.0, 0.0]
    rows = (MAPS / "arena.map").read_text().splitlines()[4:]
    expected = np.array([[c in "@OTW" for c in row] for row in rows])
    assert np.array_equal(arena.grid.occupied[::-1], expected)
    maze = load_map(MAPS / "maze512-32-9.map", resolution=0.25)
    assert maze.grid.shape == (512, 512) and maze.bounds.tolist() == [0.0, 128.0, 0.0, 128.0]
    rows = (MAPS / "maze512-32-9.map").read_text().splitlines()[4:]
    assert int(maze.grid.occupied.sum()) == sum(row.count("@") for row in rows)


def test_movingai_characters_and_row_orientation(tmp_path):
    f = tmp_path / "t.map"
    f.write_text("type octile\nheight 2\nwidth 7\nmap\n@OTW.GS\n.......\n")
    world = load_movingai_map(f, resolution=2.0)
    assert world.bounds.tolist() == [0.0, 14.0, 0.0, 4.0]
    # File row 0 is the top: the grid's last row, the highest y.
    assert world.grid.occupied.astype(int).tolist() == [[0] * 7, [1, 1, 1, 1, 0, 0, 0]]
    assert world.is_clear(np.array([[1.0, 3.0], [1.0, 1.0], [13.0, 3.0]]), 0.0).tolist() == [
        False,
        True,
        True,
    ]


@pytest.mark.parametrize(
    "text, match",
    [
        ("type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n", "line 6, column 2: 'x' is not a map cell"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n.é.\n", "line 6, column 2: 'é' is not a map cell"),
        ("type octile\nheight 3\nwidth 3\nmap\n...\n...\n", "line 7: the file ends after 2 of its 3 rows"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", "line 6: row 1 has 2 characters, the width is 3"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n...\n...\n", "line 7: more rows than the height (2)"),
        ("type octile\nheight 2\nwidth 3\n", "line 4: the file ends in its header"),
        ("type octile\nheight two\nwidth 3\nmap\n", "line 2: height must be a positive integer"),
        ("type octile\nheight 0\nwidth 3\nmap\n", "line 2: height must be a positive integer"),
        ("type tile\nheight 1\nwidth 3\nmap\n...\n", "line 1: map type must be octile"),
        ("type octile\nwidth 1\nwidth 3\nmap\n...\n", "line 3: expected 'type octile'"),
        ("type octile\nheight 1\nwidth 3\nmaps\n...\n", "line 4: expected 'map'"),
        ("type octile\nheight 9000\nwidth 9000\nmap\n", "9000 x 9000 cells is too large"),
    ],
)
def test_bad_movingai_maps_name_the_line(tmp_path, text, match):
    f = tmp_path / "bad.map"
    f.write_text(text)
    with pytest.raises(MapFormatError) as info:
        load_map(f)
    assert match in str(info.value) and "bad.map" in str(info.value)


def test_movingai_random_bytes_and_bad_resolution(tmp_path):
    f = tmp_path / "bad.map"
    f.write_bytes(np.random.default_rng(2).bytes(2000))
    with pytest.raises(MapFormatError, match=re.escape("bad.map: map file is not UTF-8")):
        load_map(f)
    for bad in (-1.0, 0.0, math.inf, math.nan):
        with pytest.raises(InvalidInputError, match="resolution"):
            load_map(MAPS / "arena.map", resolution=bad)
    with pytest.raises(MapFormatError, match=re.escape("resolution (--resolution): 1e+308 a cell")):
        load_map(MAPS / "arena.map", resolution=1e308)


# --- MovingAI .scen -------------------------------------------------------------------------------


def test_scenario_17_of_the_maze():
    problems = load_scenarios(MAPS / "maze512-32-9.map.scen")
    lines = (MAPS / "maze512-32-9.map.scen").read_text().splitlines()
    assert lines[0] == "version 1" and len(problems) == len(lines) - 1
    s = problems[17]
    assert lines[18].split("\t") == [
        "1",
        "maze512-32-9.map",
        "512",
        "512",
        "222",
        "444",
        "216",
        "440",
        "7.65685425",
    ]
    assert (s.bucket, s.map_name, s.width, s.height) == (1, "maze512-32-9.map", 512, 512)
    assert (s.start, s.goal, s.optimal_length) == ((222, 444), (216, 440), 7.65685425)
    world = load_map(MAPS / "maze512-32-9.map", resolution=0.25)
    # x = (col + 0.5) res; y = (H - 1 - row + 0.5) res: row 444 from the top is row 67 from the bottom.
    assert s.start_point(world).tolist() == [222.5 * 0.25, 67.5 * 0.25]
    assert s.goal_point(world).tolist() == [216.5 * 0.25, 71.5 * 0.25]
    assert s.optimal_length_on(world) == 7.65685425 * 0.25
    # Both ends are free cells of the map.
    assert world.is_clear(np.array([s.start_point(world), s.goal_point(world)]), 0.0).all()


def test_cell_centre_on_a_grid_with_an_origin():
    world = World(None, grid=OccupancyGrid(np.zeros((4, 6), bool), 0.5, [10.0, -3.0]))
    assert cell_centre(world, 0, 0).tolist() == [10.25, -1.25]  # top-left
    assert cell_centre(world, 5, 3).tolist() == [12.75, -2.75]  # bottom-right
    with pytest.raises(MapFormatError, match="not a grid map"):
        cell_centre(mprrt.load_map("maze_small"), 0, 0)


def test_version_0_scenarios(tmp_path):
    f = tmp_path / "old.scen"
    f.write_text("0 maps/a.map 1 2 3 4 5.5\n1\tmaps/a.map\t2\t3\t4\t5\t2.41421\n")
    a, b = load_scenarios(f)
    assert (a.bucket, a.map_name, a.width, a.height, a.start, a.goal) == (
        0,
        "maps/a.map",
        None,
        None,
        (1, 2),
        (3, 4),
    )
    assert a.optimal_length == 5.5 and b.start == (2, 3) and b.optimal_length == 2.41421
    f.write_text("version 0.0\n0 a.map 1 2 3 4 5.5\n")
    assert load_scenarios(f)[0].goal == (3, 4)
    f.write_text("version 1.0\n0\ta.map\t8\t8\t1\t2\t3\t4\t5.5\n")
    assert load_scenarios(f)[0].width == 8
    f.write_text("")
    assert load_scenarios(f) == []


@pytest.mark.parametrize(
    "text, match",
    [
        ("version 2\n", "line 1: unknown scenario version"),
        ("version 1\n0\ta.map\t8\t8\t1\t2\t3\t4\n", "line 2: expected 9 fields"),
        ("version 1\n0\ta.map\t8\t8\t1\t2\t3\t4\tfar\n", "line 2: optimal length must be a number"),
        ("version 1\n0\ta.map\t8\t8\t1\t-2\t3\t4\t1\n", "line 2: start y must be an integer of at least 0"),
        ("version 1\n0\ta.map\t0\t8\t1\t2\t3\t4\t1\n", "line 2: width must be an integer of at least 1"),
        ("0 a.map 1 2 3 4\n", "line 1: expected 7 fields"),
    ],
)
def test_bad_scenarios_name_the_line(tmp_path, text, match):
    f = tmp_path / "bad.scen"
    f.write_text(text)
    with pytest.raises(MapFormatError) as info:
        load_scenarios(f)
    assert match in str(info.value) and "bad.scen" in str(info.value)


def test_scenario_checked_against_the_map(tmp_path):
    arena = load_scenarios(MAPS / "arena.map.scen")[0]
    maze = load_map(MAPS / "maze512-32-9.map")
    with pytest.raises(MapFormatError) as info:
        arena.start_point(maze)
    msg = str(info.value)
    assert "49 x 49 map" in msg and "512 x 512 cells" in msg and "arena.map.scen line 2" in msg
    f = tmp_path / "far.scen"
    f.write_text("version 1\n0\tarena.map\t49\t49\t1\t2\t49\t4\t1\n")
    with pytest.raises(MapFormatError, match=re.escape("goal cell (49, 4) is outside the 49 x 49 map")):
        load_scenarios(f)[0].goal_point(load_map(MAPS / "arena.map"))
    f.write_bytes(np.random.default_rng(3).bytes(500))
    with pytest.raises(MapFormatError, match=re.escape("far.scen: scenario file is not UTF-8")):
        load_scenarios(f)


# --- the own format's grid block and the round trip -------------------------------------------------


@pytest.mark.parametrize("source", ["depot.yaml", "tb3_sandbox.yaml", "arena.map"])
def test_save_map_round_trip_is_exact(tmp_path, source):
    world = load_map(MAPS / source)
    out = save_map(world, tmp_path / "out" / "copy.yaml")
    assert sorted(p.name for p in out.parent.iterdir()) == ["copy.png", "copy.yaml"]
    with Image.open(out.with_suffix(".png")) as img:
        assert img.mode == "L" and img.size == world.grid.shape[::-1]
        pixels = np.asarray(img)
    assert set(np.unique(pixels).tolist()) <= {0, 255}
    assert np.array_equal(pixels == 0, world.grid.occupied[::-1])  # image row 0: the top
    back = load_map(out)
    assert np.array_equal(back.grid.occupied, world.grid.occupied)
    assert back.grid.resolution == world.grid.resolution
    assert np.array_equal(back.grid.origin, world.grid.origin)
    assert np.array_equal(back.bounds, world.bounds) and back.name == world.name


def test_round_trip_keeps_walls_polygons_start_and_goal_beside_a_grid(tmp_path):
    grid = OccupancyGrid(np.random.default_rng(4).random((30, 40)) < 0.2, 0.1 + 1e-12, [-1.5, 2.0 / 3.0])
    world = World(
        [-2, 4, 0, 4],
        [mprrt.Wall([[0, 0], [1, 1.5]], 0.05)],
        [[[3, 3], [3.5, 3], [3.2, 3.6]]],
        name="mixed",
        start=[-1.9, 0.1, 0.3],
        goal=[3.9, 0.2],
        grid=grid,
    )
    back = load_map(save_map(world, tmp_path / "mixed.yml"))
    assert (tmp_path / "mixed.png").exists()
    assert np.array_equal(back.grid.occupied, grid.occupied) and back.grid.resolution == grid.resolution
    assert np.array_equal(back.grid.origin, grid.origin) and np.array_equal(back.bounds, world.bounds)
    assert np.array_equal(back.walls[0].points, world.walls[0].points)
    assert np.array_equal(back.polygons[0], world.polygons[0])
    assert np.array_equal(back.start, world.start) and np.array_equal(back.goal, world.goal)


def test_grid_block_without_bounds_or_size(tmp_path):
    Image.fromarray(np.array([[0, 255, 255], [255, 255, 0]], np.uint8)).save(tmp_path / "g.png")
    (tmp_path / "g.yaml").write_text("grid: {image: g.png, resolution: 2, origin: [0, 1]}\n")
    world = load_map(tmp_path / "g.yaml")
    assert world.bounds.tolist() == [0.0, 6.0, 1.0, 5.0] and world.name == "g"
    assert world.grid.occupied.astype(int).tolist() == [[0, 0, 1], [1, 0, 0]]


@pytest.mark.parametrize(
    "block, match",
    [
        ("{image: nowhere.png, resolution: 1, origin: [0, 0]}", "nowhere.png: cannot read grid image"),
        ("{image: g.png, resolution: 1, origin: [0, 0], size: [3, 3]}", "g.png: grid image is 3 x 2 pixels"),
        (
            "{image: g.png, resolution: 1, origin: [0, 0], size: [3]}",
            "field 'grid.size' must be [width, height]",
        ),
        ("{image: g.png, resolution: one, origin: [0, 0]}", "field 'grid': grid resolution must be a number"),
        ("{image: g.png, resolution: -1, origin: [0, 0]}", "grid resolution must be greater than 0"),
        ("{image: g.png, resolution: true, origin: [0, 0]}", "field 'grid.resolution' must be numbers"),
        ("{image: g.png, resolution: 1, origin: [0]}", "grid origin must have shape (2)"),
        ("{image: 3, resolution: 1, origin: [0, 0]}", "field 'grid.image' must be a file name"),
        (
            "{image: g.png, resolution: 1}",
            "field 'grid' must be a mapping with 'image', 'resolution' and 'origin'",
        ),
        ("{image: g.png, resolution: 1, origin: [0, 0], colour: red}", "field 'grid' has unknown key(s)"),
        ("[g.png]", "field 'grid' must be a mapping"),
    ],
)
def test_bad_grid_blocks_name_file_and_field(tmp_path, block, match):
    Image.fromarray(np.array([[0, 255, 255], [255, 255, 0]], np.uint8)).save(tmp_path / "g.png")
    (tmp_path / "m.yaml").write_text(f"grid: {block}\n")
    with pytest.raises(MapFormatError) as info:
        load_map(tmp_path / "m.yaml")
    assert match in str(info.value)


def test_save_map_writes_nothing_on_failure(tmp_path, monkeypatch):
    world = load_map(MAPS / "arena.map")
    with pytest.raises(InvalidInputError, match=re.escape("must not end in .png")):
        save_map(world, tmp_path / "arena.png")
    assert list(tmp_path.iterdir()) == []

    # A YAML write that fails leaves neither file (and no temporary one).
    import pathlib

    real = pathlib.Path.write_text

    def failing(self, *args, **kwargs):
        if self.suffix == ".yaml":
            raise OSError(28, "No space left on device")
        return real(self, *args, **kwargs)

    monkeypatch.setattr(pathlib.Path, "write_text", failing)
    with pytest.raises(OSError, match="No space left"):
        save_map(world, tmp_path / "arena.yaml")
    assert list(tmp_path.iterdir()) == []
    monkeypatch.undo()

    # A YAML rename that fails after the image's takes the new image back out.
    import os

    real_replace = os.replace

    def failing_replace(src, dst):
        if str(dst).endswith(".yaml"):
            raise OSError(5, "Input/output error")
        return real_replace(src, dst)

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OSError, match="Input/output error"):
        save_map(world, tmp_path / "arena.yaml")
    assert list(tmp_path.iterdir()) == []
