"""The README's examples work as written: its Python block, its map example and its commands."""

import re
import shlex
from pathlib import Path

import pytest

import mprrt
from helpers import SHARED
from mprrt.cli import main

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README, flags=re.S)


def test_python_examples_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for code in blocks("python"):  # in order, each going on from the one before
        exec(compile(code, "README.md", "exec"), namespace)
    assert (tmp_path / "path.json").exists() and (tmp_path / "plan.png").exists()
    assert (tmp_path / "cost.png").exists()
    best, lattice, problem = namespace["best"], namespace["lattice"], namespace["problem"]
    for result in (best, lattice):
        assert mprrt.validate(result.path, problem.world, problem.robot_radius, goal=problem.goal).ok


def test_map_example_plans_without_changes(tmp_path, capsys):
    example = next(b for b in blocks("yaml") if "bounds:" in b)
    (tmp_path / "example.yaml").write_text(example)
    code = main(
        ["plan", "--map", str(tmp_path / "example.yaml"), "--primitives", "CAR1", "--out", str(tmp_path)]
    )
    assert code == 0, capsys.readouterr().err
    doc = mprrt.pathfile.read_path_file(tmp_path / "path.json")
    assert mprrt.validate_document(doc, mprrt.load_map(tmp_path / "example.yaml")).ok


def test_primitive_example_loads(tmp_path):
    example = next(b for b in blocks("yaml") if "primitives:" in b)
    (tmp_path / "set.yaml").write_text(example)
    pset = mprrt.load_primitive_set(tmp_path / "set.yaml")
    assert pset.name == "my_car" and len(pset) == 6


COMMANDS = [
    line.split("#")[0].strip()
    for block in blocks("bash")
    for line in block.splitlines()
    # The full reproduction takes minutes; tests/test_reproduce.py runs it on part of the grid.
    if line.startswith(".venv/bin/mprrt ") and not line.startswith(".venv/bin/mprrt reproduce")
]


@pytest.mark.parametrize("command", COMMANDS)
def test_cli_commands_work(command, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    argv = [a.replace("../shared/", f"{SHARED}/") for a in shlex.split(command)[1:]]
    if "results/car1/path.json" in argv:  # reads what the first plan command writes
        assert main(["plan", "--map", "maze_small", "--primitives", "CAR1", "--out", "results/car1"]) == 0
    assert main(argv) == 0, capsys.readouterr().err
    if argv[0] == "plan":  # and what each plan command writes passes the independent check

        def opt(name, default=None):
            return argv[argv.index(name) + 1] if name in argv else default

        doc = mprrt.pathfile.read_path_file(Path(opt("--out", "results")) / "path.json")
        world = mprrt.load_map(opt("--map"), half_width=float(opt("--wall-half-width", 0.1)))
        assert mprrt.validate_document(doc, world).ok


def test_commands_were_found():
    assert len(COMMANDS) >= 8
