"""The documentation's examples work as written: the README and every page of the docs site.

Every fenced shell block's commands run, each distinct command once (in the order a reader
meets them: the README, then the site's pages in the order of ``mkdocs.yml``'s nav), in-process
through :func:`mprrt.cli.main`; each page's Python blocks run in order, one namespace a page;
the YAML examples load. A block that cannot run in a test (``make``, ``pip install``, a Dask
cluster, a sweep of minutes) says so in an HTML comment on the line before its fence, which the
reader does not see: ``<!-- docs-test: skip (why) -->``. A YAML block that a command reads is
preceded by ``<!-- docs-test: file NAME -->`` and written to ``NAME`` before the commands run.
"""

import contextlib
import io
import re
import shlex
import shutil
from pathlib import Path as FilePath

import pytest
import yaml

import mprrt
from helpers import stepping_clock
from mprrt.cli import main

# On one xdist worker: its module fixture runs the documentation's commands once, not once a worker.
pytestmark = pytest.mark.xdist_group("test_docs")

ROOT = FilePath(__file__).resolve().parents[1]
SHELLS = ("bash", "sh", "shell", "console")
MARKER = re.compile(r"<!-- docs-test: (skip|file) (.*?) -->\s*$")
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", flags=re.S | re.M)


def nav_pages(nav) -> list[str]:
    """The Markdown files of ``mkdocs.yml``'s nav, in order."""
    if isinstance(nav, str):
        return [nav] if nav.endswith(".md") else []
    if isinstance(nav, dict):
        return [page for value in nav.values() for page in nav_pages(value)]
    return [page for item in nav for page in nav_pages(item)]


MKDOCS = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
PAGES = ["README.md", *(f"docs/{page}" for page in nav_pages(MKDOCS["nav"]))]


class Block:
    """One fenced block: its page, language, text and the marker before it (if any)."""

    def __init__(self, page: str, lang: str, text: str, marker: tuple[str, str] | None) -> None:
        self.page, self.lang, self.text, self.marker = page, lang, text, marker

    @property
    def skipped(self) -> bool:
        return self.marker is not None and self.marker[0] == "skip"


def page_blocks(page: str) -> list[Block]:
    text = (ROOT / page).read_text()
    found = []
    for match in FENCE.finditer(text):
        before = text[: match.start()].rstrip("\n").rsplit("\n", 1)[-1]
        marker = MARKER.match(before)
        found.append(Block(page, match.group(1), match.group(2), marker.groups() if marker else None))
    return found


BLOCKS = [block for page in PAGES for block in page_blocks(page)]


def blocks(lang: str) -> list[Block]:
    return [b for b in BLOCKS if b.lang == lang and not b.skipped]


def shell_lines(block: Block) -> list[str]:
    """A shell block's commands: comments dropped, a console block's ``$`` prompts taken off."""
    lines = []
    for line in block.text.splitlines():
        if block.lang == "console":
            if not line.startswith("$ "):
                continue  # the output a console block shows
            line = line[2:]
        line = line.split(" #")[0].strip()
        if line and not line.startswith("#"):
            lines.append(line)
    return lines


def collect_commands() -> list[str]:
    commands: list[str] = []
    for block in BLOCKS:
        if block.lang in SHELLS and not block.skipped:
            commands += [c for c in shell_lines(block) if c not in commands]
    return commands


COMMANDS = collect_commands()


def test_every_page_is_in_the_nav():
    pages = {p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs").rglob("*.md")}
    assert pages == set(nav_pages(MKDOCS["nav"]))


def test_shell_blocks_run_or_say_why_not():
    """Each shell line runs in-process (``.venv/bin/mprrt ...``) or sits in a marked block."""
    strays = [c for c in COMMANDS if not c.startswith(".venv/bin/mprrt ")]
    assert not strays, "mark these blocks <!-- docs-test: skip (why) -->"
    skipped = [b for b in BLOCKS if b.skipped]
    assert all(b.marker[1].startswith("(") and b.marker[1].endswith(")") for b in skipped)
    # Few, each saying why: the two make targets, the installs, a Dask cluster, the minutes-long runs.
    assert len(skipped) <= 12, [(b.page, b.marker[1]) for b in skipped]
    assert len(COMMANDS) >= 30
    # They run from a fresh clone, which has nothing beside the repository.
    assert not [c for c in COMMANDS if "../" in c]


def test_readme_links_exist():
    readme = (ROOT / "README.md").read_text()
    targets = re.findall(r"\]\(((?!https?:|#)[^)#\s]+)", readme)
    assert targets
    assert [t for t in targets if not (ROOT / t).exists()] == []


def test_python_examples_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    stepping_clock(monkeypatch)  # the sst's 2 s are 51,200 iterations on any machine
    namespaces: dict[str, dict] = {}
    for block in blocks("python"):  # in order, each going on from the one before on its page
        namespace = namespaces.setdefault(block.page, {})
        exec(compile(block.text, block.page, "exec"), namespace)
    assert len(namespaces) >= 2
    api = namespaces["docs/python.md"]
    assert (tmp_path / "path.json").exists() and (tmp_path / "plan.png").exists()
    assert (tmp_path / "cost.png").exists()
    for result in (api["best"], api["lattice"]):
        assert mprrt.validate(result).ok


def yaml_example(key: str) -> str:
    return next(b.text for b in blocks("yaml") if key in b.text)


def test_map_example_plans_without_changes(tmp_path, capsys):
    (tmp_path / "example.yaml").write_text(yaml_example("bounds:"))
    code = main(
        ["plan", "--map", str(tmp_path / "example.yaml"), "--primitives", "CAR1", "--out", str(tmp_path)]
    )
    assert code == 0, capsys.readouterr().err
    doc = mprrt.pathfile.read_path_file(tmp_path / "path.json")
    assert mprrt.validate_document(doc, mprrt.load_map(tmp_path / "example.yaml")).ok


def test_primitive_example_loads(tmp_path):
    (tmp_path / "set.yaml").write_text(yaml_example("name: my_car"))
    pset = mprrt.load_primitive_set(tmp_path / "set.yaml")
    assert pset.name == "my_car" and len(pset) == 6


def test_lattice_primitive_example_loads(tmp_path):
    (tmp_path / "lattice.yaml").write_text(yaml_example("headings:"))
    pset = mprrt.load_primitive_set(tmp_path / "lattice.yaml")
    assert pset.n_bins == 4 and pset.resolution == 0.5 and pset.bin_of(3.1) == 2
    assert [p.name for p in pset.primitives_at(-1.6)] == ["south"]


@pytest.fixture(scope="module")
def command_outcomes(tmp_path_factory) -> list[tuple[int, str, bool | None]]:
    """Run the documentation's commands as a reader would: in order, in one fresh folder.

    Commands use what earlier ones wrote (``maps export`` writes the map a plan reads, ``animate``
    reads a plan's path file), so they share the folder and run once, whichever test asks first.
    Each outcome is (exit code, stderr, whether the path file the command wrote validates).
    The planners' clock counts iterations (``helpers.stepping_clock``, 100,000 a second), so
    that what a command's time limit lets it find is the same on any machine.
    """
    folder = tmp_path_factory.mktemp("docs")
    # The commands that read real maps name them as a reader at the repository's root does.
    for data in ("maps", "primitives"):
        shutil.copytree(ROOT / "tests" / "data" / data, folder / "tests" / "data" / data)
    shutil.copytree(ROOT / "examples", folder / "examples")
    for block in BLOCKS:  # the files the reader is asked to save
        if block.marker and block.marker[0] == "file":
            (folder / block.marker[1]).write_text(block.text)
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
                doc = mprrt.pathfile.read_path_file(FilePath(option(argv, "--out", "results")) / "path.json")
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


def test_bench_config_example_loads():
    import importlib.util

    from mprrt.bench import config_from_dict

    example = yaml_example("name: depot-and-maze")
    doc = mprrt._yamlfile.parse_yaml(example, "docs", ValueError)
    if importlib.util.find_spec("ompl") is None:  # its OMPL row needs the [ompl] extra, and says so
        with pytest.raises(mprrt.errors.InvalidInputError, match=r"planners\[3\].*oc.KPIECE1.*\[ompl\]"):
            config_from_dict(doc, "docs", base=ROOT)
        doc["planners"] = doc["planners"][:3]
    config = config_from_dict(doc, "docs", base=ROOT)
    # 3 maps, one of them a scenario's problems in buckets 100-120, one each: 2 + 21 problems.
    problems = {r.data["problem"] for r in config.runs}
    assert len(problems) == 2 + 21 and "depot" in problems
    assert len(config.runs) == len(problems) * 2 * len(doc["planners"]) * 5
