"""Fuzzing the readers of the formats users bring: ROS map YAML and images (PGM and PNG headers),
MovingAI ``.map`` and ``.scen``, nav2 lattice JSON, SBPL ``.mprim`` and footprint files.

As in ``tests/test_fuzz.py`` (whose helpers this reuses): random bytes, and structure-aware
mutations of a valid file (a field replaced, deleted, nudged; a header token or a line changed).
Only an :class:`mprrt.errors.MprrtError` may come out, each example's Python allocations must
peak below 100 MB, and an accepted input must give what its reader promises. Deterministic
(``derandomize=True``); ``MPRRT_FUZZ_EXAMPLES`` sets the examples per fuzzer.
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path as FilePath

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import mprrt
from mprrt.footprint import read_footprint
from mprrt.primitives import generate_lattice, save_primitive_set
from mprrt.world import load_scenarios
from test_fuzz import EXTREME_FLOATS, FUZZ, mutated, noise, only_project_errors, put, structures

# Fewer than the general fuzzers: each example here reads a whole format (an image, a lattice).
FORMATS = settings(FUZZ, max_examples=max(1, int(os.environ.get("MPRRT_FUZZ_EXAMPLES", "120"))))

ROS = {
    "image": "m.pgm",
    "resolution": 0.05,
    "origin": [-1.0, -2.0, 0.0],
    "negate": 0,
    "occupied_thresh": 0.65,
    "free_thresh": 0.196,
    "mode": "trinary",
}
TOKENS = st.sampled_from(
    ["0", "1", "2", "3", "255", "256", "65535", "65536", "-1", "1e308", "99999999999999999999", "²", "\u0661",
     "--5", "0x10", "1_0", "nan", "", " ", "P5", "P2", "#", "\x00", "9" * 5000]
) | st.integers(-(10**6), 10**6).map(str)  # fmt: skip


def grey_pgm(width: int = 6, height: int = 4) -> bytes:
    pixels = np.arange(width * height, dtype=np.uint8) * 37
    return f"P5\n# a comment\n{width} {height}\n255\n".encode() + pixels.tobytes()


def png(mode: str = "LA") -> bytes:
    from PIL import Image

    image = Image.fromarray(np.arange(24, dtype=np.uint8).reshape(4, 6) * 10).convert(mode)
    out = io.BytesIO()
    image.save(out, format="PNG")
    return out.getvalue()


def read_map(f: FilePath) -> object:
    world = only_project_errors(lambda: mprrt.load_map(f))
    if world is not None:  # accepted: a grid within every documented limit
        assert world.grid is None or world.grid.occupied.size <= mprrt.world.MAX_GRID_CELLS
        assert np.all(np.isfinite(world.bounds))
    return world


@pytest.fixture(scope="module")
def ros_dir(tmp_path_factory) -> FilePath:
    return tmp_path_factory.mktemp("ros")


def test_the_valid_files_are_read(ros_dir, lattice_files):
    """The mutations start from files every reader accepts."""
    put(ros_dir, "m.pgm", grey_pgm())
    assert read_map(put(ros_dir, "m.yaml", yaml.safe_dump(ROS))).grid.shape == (4, 6)
    put(ros_dir, "m.pgm", png())
    assert read_map(put(ros_dir, "p.yaml", yaml.safe_dump(ROS))).grid.shape == (4, 6)
    assert read_map(put(ros_dir, "a.map", MOVINGAI)).grid.shape == (3, 4)
    assert len(load_scenarios(put(ros_dir, "a.map.scen", SCEN))) == 2
    for f in lattice_files.values():
        assert len(mprrt.load_primitive_set(f)) > 0
    assert read_footprint(put(ros_dir, "f.yaml", yaml.safe_dump(FOOTPRINT))).reach > 0
    assert read_footprint(put(ros_dir, "g.yaml", yaml.safe_dump({"footprint": str(FOOTPRINT)}))).reach > 0


# --- ROS maps: the YAML, and the image it names ---------------------------------------------


@FORMATS
@given(doc=mutated(ROS), image=st.sampled_from(["pgm", "png", "png-rgba", "png-p"]))
def test_mutated_ros_yaml(ros_dir, doc, image):
    data = {"pgm": grey_pgm(), "png": png("L"), "png-rgba": png("RGBA"), "png-p": png("P")}[image]
    put(ros_dir, "m.pgm", data)
    read_map(put(ros_dir, "m.yaml", yaml.safe_dump(doc, allow_unicode=True)))


@FORMATS
@given(
    magic=st.sampled_from(["P5", "P2", "P6", "P1", "P4", "P7", "P", ""]),
    width=TOKENS,
    height=TOKENS,
    maxval=TOKENS,
    comment=st.booleans(),
    body=st.binary(max_size=200),
)
def test_pgm_headers(ros_dir, magic, width, height, maxval, comment, body):
    header = f"{magic}\n{'# c' + chr(10) if comment else ''}{width} {height}\n{maxval}\n"
    put(ros_dir, "m.pgm", header.encode("utf-8", "surrogatepass") + body)
    read_map(put(ros_dir, "m.yaml", yaml.safe_dump(ROS)))


@FORMATS
@given(
    mode=st.sampled_from(["L", "LA", "RGB", "RGBA", "P", "1", "I;16"]),
    edits=st.lists(st.tuples(st.integers(0, 80), st.integers(0, 255)), max_size=6),
    cut=st.none() | st.integers(0, 120),
)
def test_png_headers(ros_dir, mode, edits, cut):
    data = bytearray(png(mode))
    for offset, byte in edits:  # the signature, IHDR (width, height, depth, colour type) and on
        if offset < len(data):
            data[offset] = byte
    put(ros_dir, "m.pgm", bytes(data[:cut] if cut is not None else data))
    read_map(put(ros_dir, "m.yaml", yaml.safe_dump(ROS)))


@FORMATS
@given(content=noise)
def test_random_image_bytes(ros_dir, content):
    put(ros_dir, "m.pgm", content)
    read_map(put(ros_dir, "m.yaml", yaml.safe_dump(ROS)))


# --- MovingAI maps and scenarios ---------------------------------------------------------------

MOVINGAI = "type octile\nheight 3\nwidth 4\nmap\n.@..\n..T.\n....\n"
SCEN = "version 1\n0\ta.map\t4\t3\t0\t0\t3\t2\t3.82842712\n1\ta.map\t4\t3\t3\t0\t0\t2\t3.82842712\n"
LINE_PIECES = (
    st.sampled_from(
        [".", "@", "T", "S", "W", "G", "O", "\t", " ", "map", "type", "octile", "height", "width", "version"]
    )
    | TOKENS
)


@st.composite
def edited_lines(draw, text: str) -> str:
    """``text`` with one to three lines replaced (by tokens), deleted, duplicated or cut."""
    lines = text.splitlines()
    for _ in range(draw(st.integers(1, 3))):
        if not lines:
            break
        i = draw(st.integers(0, len(lines) - 1))
        action = draw(st.integers(0, 4))
        if action == 0:
            lines[i] = draw(st.lists(LINE_PIECES, max_size=10).map(lambda p: "".join(p)))
        elif action == 1:
            del lines[i]
        elif action == 2:
            lines.insert(i, lines[i])
        elif action == 3:
            words = lines[i].split("\t") if "\t" in lines[i] else lines[i].split(" ")
            words[draw(st.integers(0, len(words) - 1))] = draw(TOKENS)
            lines[i] = ("\t" if "\t" in lines[i] else " ").join(words)
        else:
            lines[i] = lines[i][: draw(st.integers(0, len(lines[i])))]
    return "\n".join(lines) + draw(st.sampled_from(["\n", "", "\r\n"]))


@FORMATS
@given(text=edited_lines(MOVINGAI), resolution=st.sampled_from([1.0, 0.05, 1e-300, 1e308]))
def test_mutated_movingai_maps(ros_dir, text, resolution):
    f = put(ros_dir, "a.map", text)
    only_project_errors(lambda: mprrt.load_map(f, resolution=resolution))


@FORMATS
@given(text=edited_lines(SCEN) | edited_lines(SCEN.replace("version 1\n", "")) | noise)
def test_mutated_scenarios(ros_dir, text):
    f = put(ros_dir, "a.map.scen", text)
    scenarios = only_project_errors(lambda: load_scenarios(f))
    for s in scenarios or []:  # accepted: cells are integers, the optimum a finite number
        assert all(isinstance(v, int) for v in (*s.start, *s.goal)) and np.isfinite(s.optimal_length)


# --- lattice primitive files --------------------------------------------------------------------


@pytest.fixture(scope="module")
def lattice_files(tmp_path_factory) -> dict[str, FilePath]:
    folder = tmp_path_factory.mktemp("lattice")
    pset = generate_lattice("diff", 0.3, 0.1, 8, reverse=True)
    files = {}
    for suffix in ("json", "mprim"):
        files[suffix] = folder / f"small.{suffix}"
        save_primitive_set(pset, files[suffix])
    return files


@FORMATS
@given(data=st.data())
def test_mutated_nav2_files(ros_dir, lattice_files, data):
    doc = json.loads(lattice_files["json"].read_text())
    # Mutations of the metadata, and of one primitive (the whole list would make every
    # example a large copy).
    small = {**doc, "primitives": doc["primitives"][:3]}
    edited = data.draw(mutated(small))
    f = put(ros_dir, "n.json", json.dumps(edited, allow_nan=True))
    only_project_errors(lambda: mprrt.load_primitive_set(f))


@FORMATS
@given(data=st.data())
def test_mutated_sbpl_files(ros_dir, lattice_files, data):
    text = lattice_files["mprim"].read_text()
    lines = text.splitlines()
    head = "\n".join(lines[:40])  # the header and the first primitives
    f = put(ros_dir, "s.mprim", data.draw(edited_lines(head)))
    only_project_errors(lambda: mprrt.load_primitive_set(f))


@FORMATS
@given(content=noise)
def test_random_lattice_bytes(ros_dir, content):
    for name in ("n.json", "s.mprim"):
        f = put(ros_dir, name, content)
        only_project_errors(lambda f=f: mprrt.load_primitive_set(f))


# --- footprint files ----------------------------------------------------------------------------

FOOTPRINT = [[-0.3, -0.2], [0.5, -0.2], [0.5, 0.2], [-0.3, 0.2]]
numbers = st.sampled_from(EXTREME_FLOATS) | st.floats(-2, 2) | st.integers(-3, 3) | st.booleans()


@pytest.mark.filterwarnings("ignore::mprrt.robot.FootprintWarning")  # a warning is an answer too
@FORMATS
@given(
    value=mutated({"footprint": FOOTPRINT})
    | mutated({"v": FOOTPRINT}).map(lambda d: d.get("v"))
    | st.lists(st.lists(numbers, max_size=3), max_size=8)
    | structures,
    as_string=st.booleans(),
)
def test_mutated_footprint_files(ros_dir, value, as_string):
    if as_string and isinstance(value, dict) and "footprint" in value:
        value = {**value, "footprint": str(value["footprint"])}  # nav2's parameter style
    f = put(ros_dir, "f.yaml", yaml.safe_dump(value, allow_unicode=True))
    robot = only_project_errors(lambda: read_footprint(f))
    if robot is not None:  # accepted: a simple polygon of at most 256 finite vertices
        verts = robot.vertex_array
        assert 3 <= len(verts) <= 256 and np.all(np.isfinite(verts)) and robot.reach > 0


@FORMATS
@given(content=noise)
def test_random_footprint_bytes(ros_dir, content):
    f = put(ros_dir, "f.yaml", content)
    only_project_errors(lambda: read_footprint(f))
