"""``mprrt primitives generate`` and ``show``, and the heading-by-heading figure behind ``show``."""

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from mprrt.cli import main
from mprrt.errors import InvalidInputError
from mprrt.primitives import builtin_set, generate_lattice, load_primitive_set
from mprrt.viz.primitives_figure import plot_primitives_by_heading, render_primitives_by_heading

DATA = Path(__file__).parent / "data" / "primitives"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def png_size(path: Path) -> tuple[int, int]:
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with Image.open(path) as img:
        return img.size


# --- generate -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "suffix, fmt", [(".yaml", "YAML"), (".json", "nav2 JSON"), (".mprim", "SBPL .mprim")]
)
def test_generate_writes_each_format(tmp_path, capsys, suffix, fmt):
    out = tmp_path / "sets" / f"car{suffix}"
    argv = [
        "primitives",
        "generate",
        "--model",
        "ackermann",
        "--turning-radius",
        "0.5",
        "--resolution",
        "0.05",
    ]
    code, stdout, err = run(capsys, *argv, "--headings", "16", "--reverse", "--out", out)
    assert code == 0 and err == "" and stdout.count("\n") == 1
    assert "160 primitives, 16 headings, 10 each, min radius 0.5031" in stdout
    assert f"({fmt}) -> {out}" in stdout
    back = load_primitive_set(out)
    want = generate_lattice("ackermann", 0.5, 0.05, 16, reverse=True)
    assert back.n_bins == 16 and len(back) == len(want) and back.resolution == pytest.approx(0.05)
    assert np.allclose(back.ends, want.ends, atol=1e-9)
    assert (back.directions == -1).sum() == 80
    assert [p.name for p in out.parent.iterdir()] == [out.name]  # no temporary file left


def test_generate_options_reach_the_generator(tmp_path, capsys):
    out = tmp_path / "robot.yaml"
    argv = ["primitives", "generate", "--model", "diff", "--turning-radius", "1", "--resolution", "0.1"]
    code, stdout, _ = run(
        capsys,
        *argv,
        "--headings",
        "8",
        "--no-in-place",
        "--straight-length",
        "0.5",
        "--name",
        "bot",
        "--out",
        out,
    )
    assert code == 0 and stdout.startswith("bot: 40 primitives, 8 headings, 5 each")
    back = load_primitive_set(out)
    assert back.name == "bot" and not any("spin" in n for n in back.names)
    assert back[0].name == "h00_straight" and back[0].length == pytest.approx(0.5)
    code, stdout, _ = run(capsys, *argv, "--headings", "8", "--out", out)  # diff spins by default
    assert code == 0 and "8 headings, 7 each" in stdout
    assert sum("spin" in n for n in load_primitive_set(out).names) == 16


GENERATE = [
    "primitives",
    "generate",
    "--model",
    "ackermann",
    "--turning-radius",
    "0.5",
    "--resolution",
    "0.05",
]
BAD = [
    (["--headings", "10"], "headings must be a multiple of 4"),
    (["--headings", "sixteen"], "invalid int value"),
    (["--headings", "0"], "headings must be a multiple of 4"),
    (["--headings", "100000000000000000000"], "headings must be a multiple of 4"),
    (["--turning-radius", "nan"], "turning_radius must be finite"),
    (["--turning-radius", "-2"], "turning_radius must be greater than 0"),
    (["--turning-radius", "1e308"], "turning_radius 1e+308 is more than the limit"),
    (["--turning-radius", "5000"], "MAX_SET_SAMPLES"),
    (["--resolution", "0"], "resolution must be greater than 0"),
    (["--resolution", "inf"], "resolution must be finite"),
    (["--straight-length", "-1"], "straight_length must be greater than 0"),
    (["--model", "car"], "invalid choice: 'car'"),
]


@pytest.mark.parametrize("extra, match", BAD)
def test_generate_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, extra, match):
    out = tmp_path / "out" / "set.yaml"
    code, stdout, err = run(capsys, *GENERATE, *extra, "--out", out)
    assert code == 2 and stdout == ""
    assert match in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("name", ["set.txt", "set", "set.png"])
def test_generate_refuses_an_unknown_suffix(tmp_path, capsys, name):
    code, _, err = run(capsys, *GENERATE, "--out", tmp_path / name)
    assert code == 2 and "cannot tell the format from the suffix" in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_generate_refuses_a_directory_as_output(tmp_path, capsys):
    (tmp_path / "d.yaml").mkdir()
    code, _, err = run(capsys, *GENERATE, "--out", tmp_path / "d.yaml")
    assert code == 2 and "it is a directory" in err


def test_generate_needs_its_options(capsys):
    code, _, err = run(capsys, "primitives", "generate", "--model", "diff", "--out", "x.yaml")
    assert code == 2 and "required" in err and err.count("\n") == 1


# --- show -----------------------------------------------------------------------------------


def test_show_a_generated_file_one_panel_per_heading(tmp_path, capsys):
    src = tmp_path / "diff.yaml"
    argv = ["primitives", "generate", "--model", "diff", "--turning-radius", "0.5", "--resolution", "0.05"]
    assert run(capsys, *argv, "--reverse", "--out", src)[0] == 0
    out = tmp_path / "fig" / "diff.png"
    code, stdout, err = run(capsys, "primitives", "show", src, "--out", out)
    assert code == 0 and err == "" and stdout.count("\n") == 1
    assert "192 primitives, 16 headings, 12 each" in stdout and str(out) in stdout
    assert png_size(out) == (800, 800)  # 4 x 4 panels of 2 inches at 100 dpi


def test_show_a_built_in_fixed_set_is_one_panel(tmp_path, capsys):
    out = tmp_path / "car1.png"
    code, stdout, _ = run(capsys, "primitives", "show", "CAR1", "--out", out)
    assert code == 0 and stdout == f"CAR1: 3 primitives, a fixed set (all at every heading) -> {out}\n"
    assert png_size(out) == (400, 400)


@pytest.mark.parametrize("name", ["ackermann_0.5m_5cm.json", "unicycle_noturninplace.mprim"])
def test_show_real_lattice_files(tmp_path, capsys, name):
    out = tmp_path / "real.png"
    code, stdout, err = run(capsys, "primitives", "show", DATA / name, "--out", out)
    assert code == 0, err
    assert "16 headings" in stdout
    assert png_size(out) == (800, 800)


def test_show_bad_input_writes_nothing(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("primitives: []\n")
    for spec in (bad, "CAR9", tmp_path / "missing.json"):
        code, stdout, err = run(capsys, "primitives", "show", spec, "--out", tmp_path / "o" / "x.png")
        assert code == 2 and stdout == "" and err.count("\n") == 1
    assert not (tmp_path / "o").exists()


# --- the figure -----------------------------------------------------------------------------


def test_figure_layout_and_size(tmp_path):
    pset = generate_lattice("omni", 0.5, 0.05, 24, reverse=True)
    fig = render_primitives_by_heading(pset)
    assert sum(ax.axison for ax in fig.axes) == 24 and len(fig.axes) == 25  # 5 x 5, one blank
    out = plot_primitives_by_heading(pset, tmp_path / "omni.png", ncols=6, panel_size=1.5, dpi=80)
    assert out == tmp_path / "omni.png" and png_size(out) == (6 * 120, 4 * 120)


def test_figure_draws_reverse_dashed_and_the_grid():
    pset = generate_lattice("ackermann", 0.5, 0.05, 8, reverse=True)
    fig = render_primitives_by_heading(pset)
    ax = fig.axes[0]
    styles = [c.get_linestyle() for c in ax.collections]
    assert len(styles) == 2 and styles[0] != styles[1]  # forward solid, reverse dashed
    grid = [ln for ln in ax.lines if ln.get_color() == "#d9d9d9"]
    assert len(grid) > 10
    assert "0.0" in ax.get_title() and "(10)" in ax.get_title()


def test_figure_refuses_what_is_not_a_set(tmp_path):
    with pytest.raises(InvalidInputError, match="PrimitiveSet"):
        plot_primitives_by_heading("CAR1", tmp_path / "x.png")
    with pytest.raises(ValueError, match="ncols"):
        render_primitives_by_heading(builtin_set("CAR1"), ncols=0)
    assert list(tmp_path.iterdir()) == []
