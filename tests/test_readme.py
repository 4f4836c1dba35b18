"""The README's examples work as written: its Python block, its map example and its commands."""

import contextlib
import io
import re
import shlex
import shutil
from pathlib import Path

import pytest

import mprrt
from helpers import stepping_clock
from mprrt.cli import main

# On one xdist worker: its module fixture runs the README's commands once, not once a worker.
pytestmark = pytest.mark.xdist_group("test_readme")

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README, flags=re.S)


def test_python_examples_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    stepping_clock(monkeypatch)  # its sst's 2 s are 51,200 iterations on any machine
    namespace: dict = {}
    for code in blocks("python"):  # in order, each going on from the one before
        exec(compile(code, "README.md", "exec"), namespace)
    assert (tmp_path / "path.json").exists() and (tmp_path / "plan.png").exists()
    assert (tmp_path / "cost.png").exists()
    best, lattice = namespace["best"], namespace["lattice"]
    for result in (best, lattice):
        assert mprrt.validate(result).ok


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


def test_lattice_primitive_example_loads(tmp_path):
    example = next(b for b in blocks("yaml") if "headings:" in b)
    (tmp_path / "lattice.yaml").write_text(example)
    pset = mprrt.load_primitive_set(tmp_path / "lattice.yaml")
    assert pset.n_bins == 4 and pset.resolution == 0.5 and pset.bin_of(3.1) == 2
    assert [p.name for p in pset.primitives_at(-1.6)] == ["south"]


COMMANDS = [
    line.split("#")[0].strip()
    for block in blocks("bash")
    for line in block.splitlines()
    # The full reproduction takes minutes; tests/test_reproduce.py runs it on part of the grid.
    # So does the paper sweep; tests/test_bench_sweep.py checks its config.
    if line.startswith(".venv/bin/mprrt ")
    and not line.startswith((".venv/bin/mprrt reproduce", ".venv/bin/mprrt bench reproduce"))
    and "bench_paper" not in line
]


@pytest.fixture(scope="module")
def command_outcomes(tmp_path_factory) -> list[tuple[int, str, bool | None]]:
    """Run the README's commands as a reader would: in order, in one fresh folder.

    Commands use what earlier ones wrote (``maps export`` writes the map a plan reads, ``animate``
    reads a plan's path file), so they share the folder and run once, whichever test asks first.
    Each outcome is (exit code, stderr, whether the path file the command wrote validates).
    The planners' clock counts iterations (``helpers.stepping_clock``, 100,000 a second), so
    that what a command's time limit lets it find is the same on any machine.
    """
    folder = tmp_path_factory.mktemp("readme")
    # The commands that read real maps name them as a reader at the repository's root does.
    for data in ("maps", "primitives"):
        shutil.copytree(ROOT / "tests" / "data" / data, folder / "tests" / "data" / data)
    shutil.copytree(ROOT / "examples", folder / "examples")
    outcomes = []
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(folder)
        # The maze512 lattice command needs 515,496 expansions: its default 10 s are 10^6.
        stepping_clock(mp, rate=100_000)
        for command in COMMANDS:
            argv = shlex.split(command)[1:]
            err = io.StringIO()
            try:
                with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
                    code = main(argv)
            except Exception as exc:  # recorded, so that the commands after it still run
                code = -1
                err.write(f"{type(exc).__name__}: {exc}")
            valid = None
            if code == 0 and argv[0] == "plan":  # checked now: a later plan may write the same file
                doc = mprrt.pathfile.read_path_file(Path(option(argv, "--out", "results")) / "path.json")
                # Read as the command read it: the file records the map options it was given.
                world = mprrt.load_map(option(argv, "--map"), **doc.get("map_options", {}))
                valid = mprrt.validate_document(doc, world).ok
            outcomes.append((code, err.getvalue(), valid))
    return outcomes


def option(argv: list[str], name: str, default: object = None) -> object:
    return argv[argv.index(name) + 1] if name in argv else default


@pytest.mark.parametrize("index", range(len(COMMANDS)), ids=COMMANDS)
def test_cli_commands_work(index, command_outcomes):
    code, err, valid = command_outcomes[index]
    assert code == 0, err
    assert valid in (None, True)  # what each plan command writes passes the independent check


def test_commands_were_found():
    assert len(COMMANDS) >= 8
    # They run from a fresh clone, which has nothing beside the repository.
    assert not [c for c in COMMANDS if "../" in c]


def test_bench_config_example_loads():
    import importlib.util

    from mprrt.bench import config_from_dict

    example = next(b for b in blocks("yaml") if "planners:" in b)
    doc = mprrt._yamlfile.parse_yaml(example, "README.md", ValueError)
    if importlib.util.find_spec("ompl") is None:  # its OMPL row needs the [ompl] extra, and says so
        with pytest.raises(mprrt.errors.InvalidInputError, match=r"planners\[3\].*oc.KPIECE1.*\[ompl\]"):
            config_from_dict(doc, "README.md", base=ROOT)
        doc["planners"] = doc["planners"][:3]
    config = config_from_dict(doc, "README.md", base=ROOT)
    # 3 maps, one of them a scenario's problems in buckets 100-120, one each: 2 + 21 problems.
    problems = {r.data["problem"] for r in config.runs}
    assert len(problems) == 2 + 21 and "depot" in problems
    assert len(config.runs) == len(problems) * 2 * len(doc["planners"]) * 5
