import json

import numpy as np
import pytest

import mprrt
from helpers import PAPER_DIR
from mprrt.cli import main
from mprrt.validate import validate_document


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_writes_path_and_figure(tmp_path, capsys, maze_small):
    code, out, err = run(
        capsys, "plan", "--map", "maze_small", "--primitives", "CAR1", "--out", str(tmp_path)
    )
    assert code == 0 and out.startswith("found: cost") and err == ""
    assert out.count("\n") == 1
    doc = json.loads((tmp_path / "path.json").read_text())
    assert doc["map"] == "maze_small" and doc["primitive_set"]["name"] == "CAR1"
    assert validate_document(doc, maze_small).ok
    assert (tmp_path / "plan.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plan_options_and_negative_coordinates(tmp_path, capsys, maze_small):
    code, out, _ = run(
        capsys,
        "plan",
        "--map",
        "maze_small",
        "--primitives",
        "TURTLE1",
        "--start",
        "-8,-7,90deg",
        "--goal",
        "-2,-8,-90deg",
        "--heading-tolerance",
        "30",
        "--goal-tolerance",
        "0.6",
        "--robot-radius",
        "0.4",
        "--seed",
        "4",
        "--goal-bias",
        "0.2",
        "--max-iterations",
        "20000",
        "--time-limit",
        "60",
        "--out",
        str(tmp_path),
        "--no-figure",
    )
    assert code == 0, out
    doc = json.loads((tmp_path / "path.json").read_text())
    assert doc["start"][2] == pytest.approx(1.5707963, abs=1e-6) and doc["robot_radius"] == 0.4
    assert doc["goal"]["yaw_tolerance"] == pytest.approx(0.5235988, abs=1e-6)
    assert validate_document(doc, maze_small).ok and not (tmp_path / "plan.png").exists()


def test_not_found_is_exit_1(tmp_path, capsys):
    code, out, _ = run(
        capsys,
        "plan",
        "--map",
        "maze_large",
        "--primitives",
        "CAR1",
        "--max-iterations",
        "10",
        "--out",
        str(tmp_path),
        "--no-figure",
    )
    assert code == 1 and out.startswith("not_found")
    assert json.loads((tmp_path / "path.json").read_text())["reached_goal"] is False


def test_vertex_map_and_custom_primitive_file(tmp_path, capsys):
    prims = tmp_path / "car.yaml"
    prims.write_text(
        "primitives:\n  - {name: s, kind: arc, curvature: 0, length: 0.8}\n"
        "  - {name: l, kind: arc, radius: 1, angle_deg: 45}\n"
        "  - {name: r, kind: arc, radius: 1, angle_deg: -45}\n"
    )
    code, out, err = run(
        capsys,
        "plan",
        "--map",
        str(PAPER_DIR / "maze_small.txt"),
        "--wall-half-width",
        "0.1",
        "--primitives",
        str(prims),
        "--start",
        "-8,-8,0",
        "--goal",
        "8,-8",
        "--out",
        str(tmp_path),
        "--no-figure",
    )
    assert code == 0, err
    doc = json.loads((tmp_path / "path.json").read_text())
    assert validate_document(doc, mprrt.load_map(str(PAPER_DIR / "maze_small.txt"), half_width=0.1)).ok
    code, out, _ = run(capsys, "validate", str(tmp_path / "path.json"), "--map", "maze_small")
    assert code == 0 and out.startswith("valid")


BAD = [
    (["plan", "--map", "maze_medium", "--primitives", "CAR1"], "maze_small, maze_large"),
    (["plan", "--map", "maze_small", "--primitives", "CAR9"], "FIG1, CAR1"),
    (
        ["plan", "--map", "maze_small", "--primitives", "CAR1", "--start", "0,5,0"],
        "start (0, 5) is in collision",
    ),
    (["plan", "--map", "maze_small", "--primitives", "CAR1", "--goal", "50,0"], "outside the map bounds"),
    (["plan", "--map", "maze_small", "--primitives", "CAR1", "--robot-radius", "-1"], "robot radius"),
    (["plan", "--map", "maze_small", "--primitives", "CAR1", "--goal-tolerance", "nan"], "finite"),
    # Two numbers are a free start heading (tests/test_free_start.py); four are a mistake.
    (["plan", "--map", "maze_small", "--primitives", "CAR1", "--start", "1,2,3,4"], "X,Y,YAW or X,Y"),
    (["plan", "--map", "maze_small", "--primitives", "CAR1", "--goal", "1,x"], "not a number"),
    (["plan", "--map", "maze_small", "--primitives", "CAR1", "--heading-tolerance", "10"], "goal heading"),
    (["plan", "--map", "maze_small", "--primitives", "CAR1", "--max-iterations", "0"], "at least 1"),
    (["plan", "--map", "maze_small", "--primitives", "CAR1", "--planner", "prm"], "invalid choice"),
    (["plan", "--map", "maze_small"], "required"),
    (["plan", "--map", "maze_small", "--primitives", "CAR1", "--seed", "-3"], "seed must be"),
    (["plan", "--map", "nowhere.yaml", "--primitives", "CAR1"], "nowhere.yaml: cannot read map file"),
    (
        ["plan", "--map", "maze_small", "--primitives", "nowhere.yaml"],
        "nowhere.yaml: cannot read primitive file",
    ),
    (["plan", "--map", str(PAPER_DIR / "maze_small.txt"), "--primitives", "CAR1"], "half-width"),
    (["maps", "export", "maze_small"], "cannot tell the format from the suffix"),
    (["maps", "export", "maze_medium", "--format", "txt"], "the built-in maps are maze_small, maze_large"),
    (["maps", "export", "maze_small", "--format", "svg"], "invalid choice: 'svg'"),
]


@pytest.mark.parametrize("argv, match", BAD)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, match):
    code, out, err = run(capsys, *argv, "--out", str(tmp_path / "out"))
    assert code == 2
    assert match in err and err.count("\n") == 1 and out == ""
    assert not (tmp_path / "out").exists()  # nothing written


def test_malformed_map_file_names_file_and_field(tmp_path, capsys):
    f = tmp_path / "m.yaml"
    f.write_text("bounds: [0, 10, 0, 10]\nwalls:\n  - {points: [[1, 1], [2, 2]], half_width: 0}\n")
    code, _, err = run(
        capsys,
        "plan",
        "--map",
        str(f),
        "--primitives",
        "CAR1",
        "--start",
        "5,5,0",
        "--goal",
        "8,8",
        "--out",
        str(tmp_path / "o"),
    )
    assert code == 2 and "m.yaml" in err and "walls[0]" in err and "half_width" in err


def test_malformed_yaml_is_one_line(tmp_path, capsys):
    f = tmp_path / "m.yaml"
    f.write_text("bounds: [0, 10,\n  walls: {\n")
    code, _, err = run(capsys, "plan", "--map", str(f), "--primitives", "CAR1", "--out", str(tmp_path / "o"))
    assert code == 2 and "m.yaml: not valid YAML" in err and "line" in err and err.count("\n") == 1


def test_empty_primitive_file(tmp_path, capsys):
    f = tmp_path / "p.yaml"
    f.write_text("primitives: []\n")
    code, _, err = run(
        capsys, "plan", "--map", "maze_small", "--primitives", str(f), "--out", str(tmp_path / "o")
    )
    assert code == 2 and "p.yaml" in err and "empty" in err


def test_lists_and_show(tmp_path, capsys):
    code, out, _ = run(capsys, "primitives", "list")
    assert code == 0 and all(name in out for name in mprrt.BUILTIN_SETS)
    code, out, _ = run(capsys, "maps", "list")
    assert code == 0 and "maze_small" in out and "maze_large" in out
    code, out, _ = run(capsys, "primitives", "show", "TURTLE3", "--out", str(tmp_path / "t.png"))
    assert code == 0 and (tmp_path / "t.png").stat().st_size > 1000


def test_maps_export_writes_txt_and_yaml(tmp_path, capsys, maze_small):
    txt = tmp_path / "maze_small.txt"
    code, out, err = run(capsys, "maps", "export", "maze_small", "--out", str(txt))
    assert code == 0 and err == "" and "--wall-half-width 0.1" in out
    back = mprrt.load_map(txt, half_width=0.1)
    assert np.array_equal(back.walls[0].points, maze_small.walls[0].points)
    # The paper's own file, vertex for vertex: the README plans on this export.
    assert np.array_equal(np.loadtxt(txt), np.loadtxt(PAPER_DIR / "maze_small.txt"))
    for out_name, fmt in [("large.yml", None), ("large.map", "yaml")]:
        argv = ["maps", "export", "maze_large", "--out", str(tmp_path / out_name)]
        code, _, err = run(capsys, *argv, *(["--format", fmt] if fmt else []))
        assert code == 0 and err == ""
        large = mprrt.load_map(tmp_path / out_name)
        assert large.to_dict() == mprrt.load_map("maze_large").to_dict()


def test_validate_summarises_many_problems(tmp_path, capsys):
    run(capsys, "plan", "--map", "maze_small", "--primitives", "CAR1", "--no-figure", "--out", str(tmp_path))
    # A path from one maze checked against the other fails nearly everywhere.
    doc = json.loads((tmp_path / "path.json").read_text())
    problems = validate_document(doc, mprrt.load_map("maze_large"))
    assert len(problems.problems) > 10
    code, out, _ = run(capsys, "validate", str(tmp_path / "path.json"), "--map", "maze_large")
    assert code == 1 and out.count("\n") == 1 and out.count("segment ") == 5
    assert out.rstrip().endswith(f"... and {len(problems.problems) - 5} more problems")


def test_closed_stdout_exits_quietly():
    import subprocess
    import sys

    # The reader closes the pipe before mprrt writes (``mprrt primitives list | head -0``).
    proc = subprocess.Popen(
        [sys.executable, "-m", "mprrt.cli", "primitives", "list"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.close()
    err = proc.stderr.read()
    proc.stderr.close()
    assert proc.wait(timeout=120) == 141 and err == b""


@pytest.mark.parametrize("module", ["mprrt", "mprrt.cli"])
def test_python_dash_m_runs_the_command_line(module):
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", module, "maps", "list"], capture_output=True, timeout=120)
    assert proc.returncode == 0 and proc.stdout.startswith(b"maze_small ") and proc.stderr == b""


def test_the_command_line_imports_only_the_public_api():
    """Every module of mprrt.cli imports mprrt's public modules only (no _private name; dunders are public)."""
    import ast
    from pathlib import Path

    import mprrt.cli

    folder = Path(mprrt.cli.__file__).parent
    modules = sorted(folder.glob("*.py"))
    assert len(modules) >= 10  # __init__, __main__, args, planner_options and a module per command
    for module in modules:
        for node in ast.walk(ast.parse(module.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level >= 2:  # from mprrt's own modules
                where = (node.module or "").split(".")
                names = [a.name for a in node.names] if node.module is None else []
                private = [part for part in where + names if part.startswith("_") and not part.endswith("__")]
                assert not private, f"{module.name}:{node.lineno} imports {private}"


def test_closed_stdout_in_process_exits_quietly(monkeypatch, capsys):
    class ClosedPipe:
        def write(self, text):
            raise BrokenPipeError(32, "Broken pipe")

        def flush(self):
            raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr("sys.stdout", ClosedPipe())
    assert main(["maps", "list"]) == 141
    assert capsys.readouterr().err == ""


def test_console_script_is_installed():
    import shutil
    import subprocess
    import sys

    exe = shutil.which("mprrt") or str(__import__("pathlib").Path(sys.executable).parent / "mprrt")
    proc = subprocess.run([exe, "maps", "list"], capture_output=True, text=True, check=False)
    assert proc.returncode == 0 and "maze_large" in proc.stdout


def test_warmup_command(capsys):
    code, out, _ = run(capsys, "warmup")
    assert code == 0 and out.startswith("planning core ready")


def test_import_loads_neither_numba_nor_matplotlib():
    import subprocess
    import sys

    code = "import mprrt, sys; assert 'numba' not in sys.modules and 'matplotlib' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_animate_a_planned_path(tmp_path, capsys, maze_small):
    from PIL import Image, ImageSequence

    planned = run(
        capsys,
        "plan",
        "--map",
        "maze_small",
        "--primitives",
        "TURTLE2",
        "--out",
        str(tmp_path),
        "--no-figure",
    )
    assert planned[0] == 0
    assert mprrt.validate_document(json.loads((tmp_path / "path.json").read_text()), maze_small).ok
    code, out, _ = run(
        capsys, "animate", str(tmp_path / "path.json"), "--out", str(tmp_path / "r.gif"), "--fps", "10"
    )
    assert code == 0 and out.startswith("animated")
    with Image.open(tmp_path / "r.gif") as gif:
        frames = [f.convert("RGB").copy() for f in ImageSequence.Iterator(gif)]
    assert len(frames) > 10 and frames[0].tobytes() != frames[-1].tobytes()
    code, _, err = run(capsys, "animate", str(tmp_path / "path.json"), "--out", str(tmp_path / "r.avi"))
    assert code == 2 and ".avi" in err and not (tmp_path / "r.avi").exists()
    # No robot size in the file: refused, never drawn with an assumed radius.
    doc = json.loads((tmp_path / "path.json").read_text())
    del doc["robot_radius"], doc["robot"]
    (tmp_path / "no_robot.json").write_text(json.dumps(doc))
    code, _, err = run(capsys, "animate", str(tmp_path / "no_robot.json"), "--out", str(tmp_path / "n.gif"))
    assert code == 2 and "no 'robot' or 'robot_radius' field" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "n.gif").exists()


def test_plan_animate_writes_gifs(tmp_path, capsys):
    code, out, _ = run(capsys, "plan", "--map", "maze_small", "--primitives", "CAR4", "--out", str(tmp_path),
                       "--animate", "--show-growth", "--show-tree")  # fmt: skip
    assert code == 0 and "robot.gif" in out and "growth.gif" in out
    assert (tmp_path / "robot.gif").stat().st_size > 10_000 and (
        tmp_path / "growth.gif"
    ).stat().st_size > 10_000


def test_mp4_without_ffmpeg_writes_nothing(tmp_path, capsys, monkeypatch):
    import shutil

    monkeypatch.setattr(shutil, "which", lambda name: None)
    code, _, err = run(capsys, "plan", "--map", "maze_small", "--primitives", "CAR1", "--out", str(tmp_path / "o"),
                       "--animate", "--mp4")  # fmt: skip
    assert code == 2 and "ffmpeg" in err and not (tmp_path / "o").exists()


def test_plan_with_sst_plots_the_cost_over_time(tmp_path, capsys, maze_small):
    argv = ["plan", "--map", "maze_small", "--primitives", "CAR2", "--planner", "sst", "--plot-cost"]
    code, out, err = run(capsys, *argv, "--max-iterations", "40000", "--seed", "3", "--out", str(tmp_path))
    assert code == 0 and out.startswith("found: cost") and "sst" in out and err == ""
    doc = json.loads((tmp_path / "path.json").read_text())
    assert validate_document(doc, maze_small).ok
    trace = doc["cost_trace"]
    assert trace["cost"][-1] == pytest.approx(doc["cost"]) and trace["cost"] == sorted(
        trace["cost"], reverse=True
    )
    assert len(trace["time_s"]) == len(trace["iteration"]) == len(trace["cost"]) >= 1
    assert (tmp_path / "cost.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("planner", ["ao-rrt", "lattice"])
def test_plan_with_the_other_optimising_planners(tmp_path, capsys, maze_small, planner):
    argv = ["plan", "--map", "maze_small", "--primitives", "TURTLE3", "--planner", planner, "--no-figure"]
    code, out, _ = run(capsys, *argv, "--max-iterations", "30000", "--out", str(tmp_path))
    assert code == 0 and planner in out
    doc = json.loads((tmp_path / "path.json").read_text())
    assert validate_document(doc, maze_small).ok and doc["stats"]["planner"] == planner
    assert ("cost_trace" in doc) == (planner == "ao-rrt")


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["--planner", "lattice", "--plot-cost"], "--plot-cost draws how the cost improves"),
        (["--planner", "rrt", "--plot-cost"], "use --planner sst or ao-rrt"),
        (["--planner", "lattice", "--delta-s", "0.1"], "planner 'lattice' has no option 'delta_s'"),
        (["--planner", "sst", "--delta-s", "0"], "witness radius"),
        (["--planner", "lattice", "--heading-bins", "0"], "heading bins"),
        (["--planner", "astar"], "invalid choice: 'astar'"),
        (["--planner", "sst", "--no-no-repeat"], "planner 'sst' has no option 'no_repeat'"),
        (["--planner", "rrt-faithful", "--goal-bias", "0.2"], "planner 'rrt-faithful' takes no options"),
        (
            ["--planner", "lattice", "--heading-bins", "1.5"],
            "heading_bins (heading bins) must be an integer of at least 1",
        ),
        (["--planner", "rrt", "--no-repeat", "yes"], "unrecognized arguments: yes"),
    ],
)
def test_optimising_planner_bad_options_write_nothing(tmp_path, capsys, extra, match):
    out_dir = tmp_path / "out"
    code, _, err = run(
        capsys, "plan", "--map", "maze_small", "--primitives", "CAR1", *extra, "--out", str(out_dir)
    )
    assert code == 2 and match in err and err.count("\n") == 1
    assert not out_dir.exists()


def planner_flags() -> dict[str, list[tuple[str, object]]]:
    """Every planner option's flag -> the (planner, default) pairs of the planners taking it."""
    from mprrt.planning import REGISTRY

    flags: dict[str, list[tuple[str, object]]] = {}
    for name, entry in REGISTRY.items():
        for f in entry.fields():
            flags.setdefault("--" + f.name.replace("_", "-"), []).append((name, f.default))
    return flags


def test_plan_help_lists_every_planner_option_with_its_defaults(capsys, monkeypatch):
    import dataclasses

    from mprrt.cli.planner_options import _shown
    from mprrt.planning import REGISTRY

    monkeypatch.setenv("COLUMNS", "2000")  # one line per option
    with pytest.raises(SystemExit) as exit_info:
        main(["plan", "--help"])
    assert exit_info.value.code == 0
    lines: list[str] = []  # one per option: its flags, then its help (argparse may start a new line)
    for line in capsys.readouterr().out.splitlines():
        if line.strip().startswith("-") or not lines:
            lines.append(line.strip())
        elif line.strip():
            lines[-1] += " " + line.strip()
    flags = planner_flags()
    fields = {f.name for e in REGISTRY.values() for f in dataclasses.fields(e.cls)} - {"name"}
    assert {"--" + f.replace("_", "-") for f in fields} == set(flags)  # every field has its flag
    for flag, uses in flags.items():
        line = next(line for line in lines if line.split(" ")[0].rstrip(",") == flag)
        for planner, default in uses:
            assert planner in line and _shown(default) in line, (flag, line)
    goal_bias = next(line for line in lines if line.startswith("--goal-bias"))
    assert goal_bias.endswith("(rrt 0.1; sst, ao-rrt 0.05)")
    assert any(line.startswith("--no-repeat, --no-no-repeat") for line in lines)
    assert any(line.startswith("--cell-size") and line.endswith("(lattice; default 0.0)") for line in lines)


def test_cli_reference_lists_every_planner_flag():
    from pathlib import Path

    reference = (Path(__file__).resolve().parents[1] / "docs" / "cli.md").read_text()
    for flag in planner_flags():
        assert f"`{flag} " in reference or f"`{flag}`" in reference, flag


def test_planner_options_are_passed_only_when_given(tmp_path, monkeypatch):
    import mprrt.planning

    built, passed = [], []
    real_make_planner = mprrt.planning.make_planner

    class Planned(Exception):
        pass

    def make_planner(name, **options):
        built.append((name, options))
        return real_make_planner(name, **options)

    def fake_plan(problem, planner, *, max_iterations, time_limit, seed, keep_going, **options):
        passed.append((planner, options))
        raise Planned

    monkeypatch.setattr(mprrt.planning, "make_planner", make_planner)
    monkeypatch.setattr(mprrt, "plan", fake_plan)
    base = ["plan", "--map", "maze_small", "--primitives", "CAR1", "--out", str(tmp_path), "--no-figure"]
    for extra in (
        [],
        ["--goal-bias", "0.2", "--no-no-repeat", "--retire-exhausted"],
        ["--planner", "lattice", "--heading-bins", "36", "--heuristic-cell", "0.2"],
        ["--planner", "sst", "--shrink", "0.25", "--min-delta-s", "0.05"],
    ):
        with pytest.raises(Planned):
            main(base + extra)
    assert built == [
        ("rrt", {}),
        ("rrt", {"goal_bias": 0.2, "no_repeat": False, "retire_exhausted": True}),
        ("lattice", {"heading_bins": 36, "heuristic_cell": 0.2}),
        ("sst", {"shrink": 0.25, "min_delta_s": 0.05}),
    ]
    # One planner per run, built once: plan() is given it, and no options of its own.
    assert passed == [(real_make_planner(name, **options), {}) for name, options in built]


def test_plan_with_an_improvement_turned_off(tmp_path, capsys, maze_small):
    argv = ["plan", "--map", "maze_small", "--primitives", "CAR1", "--no-figure", "--out", str(tmp_path)]
    code, out, _ = run(capsys, *argv, "--no-no-repeat", "--no-prune-duplicates", "--seed", "2")
    assert code == 0, out
    assert validate_document(json.loads((tmp_path / "path.json").read_text()), maze_small).ok
