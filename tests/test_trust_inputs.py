"""Hostile and tricky inputs a new user's bad day brings, one row each (issue 24).

Each row runs the command line as a user would (``main([...])``) and checks the promise: one line
on stderr naming the file, field or value, exit 2, and nothing written; no command writes over one
of its inputs (a symlink or a hard link to an input is the input) nor over a file the command line
does not name, unless ``--force``; no reader blocks on a FIFO or reads a device.
"""

from __future__ import annotations

import errno
import hashlib
import os
import threading
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from mprrt.cli import main

ROS_YAML = "image: {image}\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"


def ros_map(folder: Path, stem: str = "m", image_suffix: str = ".pgm") -> Path:
    """A 20 x 20 ROS map with grey levels and unknown cells (what a conversion would lose)."""
    from PIL import Image

    grey = np.full((20, 20), 254, dtype=np.uint8)
    grey[5:8, 3:17] = 0  # a wall
    grey[12:15, 2:6] = 205  # unknown
    grey[15:18, 10:14] = 100  # a grey level
    image = folder / f"{stem}{image_suffix}"
    Image.fromarray(grey).save(image)
    yaml = folder / f"{stem}.yaml"
    yaml.write_text(ROS_YAML.format(image=image.name))
    return yaml


def digest(*paths: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in paths}


def one_line_error(capsys, *parts: str) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("mprrt: error: "), err
    for part in parts:
        assert part in err, (part, err)
    return err


# --- no command writes over its inputs, nor over a file it was not told to write ---------------


def test_convert_onto_its_own_input_is_refused(tmp_path, capsys):
    yaml = ros_map(tmp_path)
    before = digest(yaml, tmp_path / "m.pgm")
    assert main(["maps", "convert", str(yaml), "--out", str(yaml)]) == 2
    one_line_error(capsys, str(yaml), "one of this command's inputs", "--force")
    assert digest(yaml, tmp_path / "m.pgm") == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.pgm", "m.yaml"]


def test_convert_onto_the_ros_maps_own_image_is_refused(tmp_path, capsys):
    # A ROS map whose image is m.png: converting to m.yml would write m.png, the ROS image.
    yaml = ros_map(tmp_path, image_suffix=".png")
    before = digest(yaml, tmp_path / "m.png")
    assert main(["maps", "convert", str(yaml), "--out", str(tmp_path / "m.yml")]) == 2
    one_line_error(capsys, "m.png", "one of this command's inputs")
    assert digest(yaml, tmp_path / "m.png") == before
    assert not (tmp_path / "m.yml").exists()


def test_an_unrelated_image_beside_the_output_is_not_overwritten(tmp_path, capsys):
    yaml = ros_map(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    (out / "m.png").write_bytes(b"the user's own picture")
    assert main(["maps", "convert", str(yaml), "--out", str(out / "m.yaml")]) == 2
    one_line_error(capsys, str(out / "m.png"), "exists and the command line does not name it", "--force")
    assert (out / "m.png").read_bytes() == b"the user's own picture"
    assert not (out / "m.yaml").exists()
    # With --force it is replaced, as asked.
    assert main(["maps", "convert", str(yaml), "--out", str(out / "m.yaml"), "--force"]) == 0
    assert (out / "m.png").read_bytes().startswith(b"\x89PNG")


def test_converting_again_replaces_the_earlier_conversion(tmp_path, capsys):
    yaml = ros_map(tmp_path)
    out = tmp_path / "out" / "m.yaml"
    assert main(["maps", "convert", str(yaml), "--out", str(out)]) == 0
    (out.parent / "m.png").write_bytes(b"stale")  # the image the earlier output names
    assert main(["maps", "convert", str(yaml), "--out", str(out)]) == 0
    assert (out.parent / "m.png").read_bytes().startswith(b"\x89PNG")
    assert main(["maps", "show", str(out), "--out", str(tmp_path / "shown.png")]) == 0


@pytest.mark.parametrize("link", ["symlink", "hardlink"])
def test_a_link_to_an_input_is_the_input(tmp_path, capsys, link):
    yaml = ros_map(tmp_path)
    alias = tmp_path / "alias.yaml"
    (os.symlink if link == "symlink" else os.link)(yaml, alias)
    before = digest(yaml, tmp_path / "m.pgm")
    assert main(["maps", "convert", str(yaml), "--out", str(alias)]) == 2
    one_line_error(capsys, str(alias), "the same file as the input")
    assert digest(yaml, tmp_path / "m.pgm") == before


def test_drawing_a_map_over_its_own_image_is_refused(tmp_path, capsys):
    yaml = ros_map(tmp_path, image_suffix=".png")
    before = digest(tmp_path / "m.png")
    assert main(["maps", "show", str(yaml), "--out", str(tmp_path / "m.png")]) == 2
    one_line_error(capsys, "m.png", "one of this command's inputs")
    assert digest(tmp_path / "m.png") == before


def test_force_writes_over_an_input_when_asked(tmp_path, capsys):
    yaml = ros_map(tmp_path)
    assert main(["maps", "convert", str(yaml), "--out", str(yaml), "--force"]) == 0
    assert "bounds:" in yaml.read_text() and (tmp_path / "m.png").exists()


def test_plan_does_not_write_over_a_map_in_its_output_folder(tmp_path, capsys):
    # The map is read from the output folder under the name of one of plan's outputs.
    folder = tmp_path / "run"
    folder.mkdir()
    yaml = ros_map(folder)
    os.rename(yaml, folder / "path.json")
    args = ["plan", "--map", str(folder / "path.json"), "--primitives", "CAR1", "--robot-radius", "0.2"]
    args += ["--start", "0.5,0.5,0", "--goal", "1.5,1.8", "--max-iterations", "2000", "--out", str(folder)]
    assert main(args) == 2
    one_line_error(capsys, "path.json", "one of this command's inputs")
    assert "negate" in (folder / "path.json").read_text()
    assert sorted(p.name for p in folder.iterdir()) == ["m.pgm", "path.json"]


# --- readers open regular files only, and never block ------------------------------------------


class FifoFeeder:
    """Feeds a FIFO if anybody opens it for reading, so that a reader that blocks on it (as the
    code before this fix did) gets data and finishes, rather than hanging the test for ever."""

    def __init__(self, fifo: Path, data: bytes) -> None:
        self.fifo, self.data = fifo, data
        self.done = threading.Event()
        self.fed = False
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        while not self.done.is_set():
            try:
                fd = os.open(self.fifo, os.O_WRONLY | os.O_NONBLOCK)
            except OSError as exc:
                if exc.errno != errno.ENXIO:  # ENXIO: no reader yet
                    raise
                time.sleep(0.01)
                continue
            os.set_blocking(fd, True)
            with os.fdopen(fd, "wb") as stream:
                stream.write(self.data)
            self.fed = True
            return

    def __enter__(self) -> FifoFeeder:
        self.thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.done.set()
        self.thread.join()


def test_a_fifo_map_image_is_refused_without_reading_it(tmp_path, capsys):
    yaml = ros_map(tmp_path)
    image = (tmp_path / "m.pgm").read_bytes()
    (tmp_path / "m.pgm").unlink()
    os.mkfifo(tmp_path / "m.pgm")
    args = ["plan", "--map", str(yaml), "--primitives", "CAR1", "--start", "0.5,0.5,0", "--goal", "1.5,1.8"]
    with FifoFeeder(tmp_path / "m.pgm", image) as feeder:
        code = main([*args, "--robot-radius", "0.2", "--out", str(tmp_path / "out")])
    assert not feeder.fed, "the reader opened the FIFO"
    assert code == 2
    one_line_error(capsys, str(tmp_path / "m.pgm"), "map image is a FIFO (named pipe), not a regular file")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("make", "what"),
    [
        (lambda d: os.mkfifo(d / "x.yaml") or d / "x.yaml", "a FIFO (named pipe)"),
        (lambda d: Path("/dev/zero"), "a character device"),
        (lambda d: (d / "x.yaml").mkdir() or d / "x.yaml", "a directory"),
    ],
    ids=["fifo", "dev-zero", "directory"],
)
@pytest.mark.parametrize("option", ["--map", "--primitives", "--footprint", "--scenario"])
def test_no_reader_opens_what_is_not_a_regular_file(tmp_path, capsys, make, what, option):
    path = make(tmp_path)
    values = {"--map": "maze_small", "--primitives": "CAR1", option: str(path)}
    args = ["plan", *(x for kv in values.items() for x in kv)]
    if option == "--scenario":
        args += ["--index", "0"]
    with FifoFeeder(path, b"") if what.startswith("a FIFO") else open(os.devnull) as feeder:
        assert main([*args, "--out", str(tmp_path / "out")]) == 2
    assert not getattr(feeder, "fed", False)
    one_line_error(capsys, str(path), what)
    assert not (tmp_path / "out").exists()


def test_a_config_map_of_dev_zero_says_what_it_is(tmp_path, capsys):
    config = tmp_path / "bench.yaml"
    config.write_text("maps: [/dev/zero]\nprimitives: [CAR1]\nplanners: [rrt]\nseeds: 1\n")
    assert main(["bench", str(config), "--out", str(tmp_path / "out")]) == 2
    err = one_line_error(capsys, "/dev/zero", "is a character device, not a regular file")
    assert "not found" not in err
    assert not (tmp_path / "out").exists()


# --- resource caps ------------------------------------------------------------------------------


def test_a_huge_footprint_file_is_refused_before_parsing(tmp_path, capsys):
    from mprrt.errors import InvalidInputError
    from mprrt.footprint import MAX_FOOTPRINT_FILE_BYTES, read_footprint

    f = tmp_path / "robot.yaml"
    row = "  - [0.123456, -0.654321]\n"
    f.write_text("footprint:\n" + row * (2 * MAX_FOOTPRINT_FILE_BYTES // len(row)))
    tracemalloc.start()
    try:
        with pytest.raises(InvalidInputError, match="MAX_FOOTPRINT_FILE_BYTES"):
            read_footprint(f)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 8 * MAX_FOOTPRINT_FILE_BYTES  # the file was never parsed
    assert main(["plan", "--map", "maze_small", "--primitives", "CAR1", "--footprint", str(f)]) == 2
    one_line_error(capsys, str(f), "footprint file is larger than the limit")


# --- one line instead of a traceback ---------------------------------------------------------


def _write(text: str | bytes, name: str):
    def make(d: Path) -> Path:
        path = d / name
        (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)
        return path

    return make


MOVINGAI = "type octile\nheight {h}\nwidth 3\nmap\n...\n...\n"
SCEN = "version 1\n0\tm.map\t3\t2\t{sx}\t0\t2\t1\t1.41421356\n"


@pytest.mark.parametrize(
    ("make", "command", "parts"),
    [
        (
            _write(ROS_YAML.format(image='"m\\0.pgm"'), "m.yaml"),
            "maps show",
            ["m.yaml", "field 'image'", "NUL character"],
        ),
        (
            _write(MOVINGAI.format(h="²"), "m.map"),
            "maps show",
            ["m.map", "line 2", "height must be a positive integer", "'²'"],
        ),
        (
            _write(MOVINGAI.format(h="\u0661"), "m.map"),
            "maps show",
            ["line 2", "height must be a positive integer"],
        ),
        (
            _write(MOVINGAI.format(h="9" * 5000), "m.map"),
            "maps show",
            ["line 2", "height must be a positive integer"],
        ),
        (_write(SCEN.format(sx="--5"), "m.map.scen"), "scenario", ["m.map.scen line 2", "start x", "'--5'"]),
        (_write(SCEN.format(sx="²"), "m.map.scen"), "scenario", ["m.map.scen line 2", "start x", "'²'"]),
        (
            _write(SCEN.format(sx="1").replace("1.41421356", "1.4²"), "m.map.scen"),
            "scenario",
            ["optimal length"],
        ),
    ],
    ids=[
        "ros-image-nul",
        "movingai-superscript",
        "movingai-arabic-digit",
        "movingai-5000-digits",
        "scen-double-minus",
        "scen-superscript",
        "scen-optimal-superscript",
    ],
)
def test_malformed_fields_are_one_line_naming_the_file_and_field(tmp_path, capsys, make, command, parts):
    path = make(tmp_path)
    out = tmp_path / "out.png"
    if command == "maps show":
        args = ["maps", "show", str(path), "--out", str(out)]
    else:
        (tmp_path / "m.map").write_text(MOVINGAI.format(h=2))
        args = ["plan", "--map", str(tmp_path / "m.map"), "--primitives", "CAR1", "--scenario", str(path)]
        args += ["--index", "0", "--out", str(tmp_path / "run")]
    assert main(args) == 2
    one_line_error(capsys, *parts)
    assert not out.exists() and not (tmp_path / "run").exists()


# --- messages that say what is wrong -------------------------------------------------------------


def test_a_huge_resolution_names_the_option_not_a_field_of_the_file(tmp_path, capsys):
    (tmp_path / "m.map").write_text(MOVINGAI.format(h=2))
    assert main(["maps", "show", str(tmp_path / "m.map"), "--resolution", "1e308", "--out", "x.png"]) == 2
    err = one_line_error(capsys, "m.map", "--resolution", "1e+308")
    assert "field 'resolution'" not in err


@pytest.mark.parametrize(
    ("vertices", "part"),
    [
        ("0,0;1,0;2,0", "has no area: its vertices lie on one line"),
        ("0,0;1,1e-15;2,0;3,0", "has no area: its vertices lie on one line"),
        ("0,0;2,0;1,0;1,1", "turns back on itself at vertex 1"),
        ("0,0;2,0;2,2;1,-1", "edges 0 (vertex 0 to 1) and 2 (vertex 2 to 3) cross at"),
    ],
)
def test_a_degenerate_footprint_says_what_is_wrong(capsys, vertices, part):
    assert main(["plan", "--map", "maze_small", "--primitives", "CAR1", "--footprint", vertices]) == 2
    err = one_line_error(capsys, part)
    if "cross" not in part:
        assert "Self-intersection" not in err and "self-intersection" not in err


@pytest.mark.parametrize(
    ("args", "part"),
    [
        (
            ["plan", "--map", "maze_small", "--primitives", "CAR1", "--footprint", ""],
            "footprint file is empty",
        ),
        (["maps", "show", "", "--out", "x.png"], "map is empty"),
        (["plan", "--map", "", "--primitives", "CAR1"], "map is empty"),
        (["plan", "--map", "maze_small", "--primitives", ""], "unknown primitive set ''"),
    ],
    ids=["footprint", "maps-show", "plan-map", "plan-primitives"],
)
def test_an_empty_path_is_not_the_current_folder(capsys, args, part):
    assert main(args) == 2
    err = one_line_error(capsys, part)
    assert "directory" not in err and "'.'" not in err


def test_a_grid_origin_far_out_names_the_grid(tmp_path, capsys):
    from mprrt.world.grid_image import write_grid_png

    write_grid_png(np.zeros((4, 4), dtype=bool), tmp_path / "g.png")
    (tmp_path / "g.yaml").write_text("grid:\n  image: g.png\n  resolution: 0.1\n  origin: [1.0e+300, 0]\n")
    assert main(["maps", "show", str(tmp_path / "g.yaml"), "--out", str(tmp_path / "x.png")]) == 2
    err = one_line_error(capsys, "g.yaml", "field 'grid'", "grid origin")
    assert "bounds value" not in err
