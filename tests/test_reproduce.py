"""`mprrt reproduce`: the report's tables agree with the path files it wrote."""

import importlib
import json
import statistics

import pytest
from PIL import Image

import mprrt
from mprrt.bench import reproduce
from mprrt.cli import main

# On one xdist worker: its module fixture runs a reproduction once, not once a worker.
pytestmark = pytest.mark.xdist_group("test_reproduce")

SETS = ["CAR1", "TURTLE3"]
runner_module = importlib.import_module("mprrt.bench.runner")


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    reproduce(out, seeds=2, jobs=2, maps=["maze_small"], sets=SETS)
    return out


def table_rows(markdown: str) -> dict:
    """(set, "paper" | "default") -> the row's cells, from the report's tables."""
    rows, current = {}, None
    for line in markdown.splitlines():
        if not line.startswith("| ") or line.startswith("| set ") or line.startswith("|---"):
            continue
        cells = [c.strip() for c in line.strip("|").split("|")]
        current = cells[0].split(" ")[0] or current
        rows[(current, "paper" if cells[1] == "paper settings" else "default")] = cells
    return rows


def test_tables_agree_with_the_path_files(report_dir):
    report = json.loads((report_dir / "report.json").read_text())
    rows = table_rows((report_dir / "REPORT.md").read_text())
    world = mprrt.load_map("maze_small")
    assert [c["set"] for c in report["configurations"]] == SETS
    for conf in report["configurations"]:
        for key, folders in (("paper", ["paper"]), ("default", ["seed-0", "seed-1"])):
            docs = [
                json.loads((report_dir / "maze_small" / conf["set"] / f / "path.json").read_text())
                for f in folders
            ]
            found = [d for d in docs if d["reached_goal"]]
            checks = [mprrt.validate_document(d, world) for d in found]
            assert found and all(r.ok for r in checks)
            cells = rows[(conf["set"], key)]
            assert cells[2] == f"{len(found)}/{len(docs)}"
            assert float(cells[3]) == pytest.approx(statistics.median(d["cost"] for d in found), abs=0.005)
            assert float(cells[4]) == pytest.approx(
                statistics.median(d["stats"]["nodes"] for d in docs), abs=0.5
            )
            assert float(cells[6]) == pytest.approx(min(r.min_clearance for r in checks), abs=0.0005)
            assert conf[key]["found"] == conf[key]["valid"] == len(found)


def test_figures_and_animations_are_written(report_dir):
    report = json.loads((report_dir / "report.json").read_text())
    with Image.open(report_dir / report["figure_2"]) as img:
        assert img.format == "PNG"
    for conf in report["configurations"]:
        for key in ("paper_figure", "default_figure"):
            with Image.open(report_dir / conf[key]) as img:
                assert img.format == "PNG" and img.size[0] > 300
        with Image.open(report_dir / conf["animation"]) as gif:
            assert gif.format == "GIF" and gif.n_frames > 10
        assert f"]({conf['animation']})" in (report_dir / "REPORT.md").read_text()


def test_results_do_not_depend_on_the_job_count(report_dir, tmp_path):
    one = reproduce(
        tmp_path, seeds=2, jobs=1, maps=["maze_small"], sets=SETS, animations=False, figures=False
    )
    two = json.loads((report_dir / "report.json").read_text())

    def strip(report):
        keep = []
        for conf in report["configurations"]:
            for run in conf["runs"]:
                keep.append({k: v for k, v in run.items() if k not in ("time_s", "figure")})
        return keep

    assert strip(one) == strip(two)


def test_a_failed_configuration_is_reported_not_fatal(tmp_path, monkeypatch):
    real = runner_module._problem

    def broken(problem_json):
        if json.loads(problem_json)["primitives"]["label"] == "TURTLE3":
            raise RuntimeError("deliberately broken")
        return real(problem_json)

    # The sweep runner builds every run's problem (jobs=1: in this process).
    monkeypatch.setattr(runner_module, "_problem", broken)
    report = reproduce(
        tmp_path, seeds=1, jobs=1, maps=["maze_small"], sets=SETS, animations=False, figures=False
    )
    by_set = {c["set"]: c for c in report["configurations"]}
    assert by_set["CAR1"]["default"]["found"] == 1 and not by_set["CAR1"]["default"]["errors"]
    assert "deliberately broken" in by_set["TURTLE3"]["paper"]["errors"][0]
    assert "error: RuntimeError: deliberately broken" in (tmp_path / "REPORT.md").read_text()


def test_cli(tmp_path, capsys):
    code = main(["reproduce", "--out", str(tmp_path), "--seeds", "1", "--maps", "maze_small", "--sets", "CAR4",
                 "--no-animations", "--jobs", "1"])  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0 and "reproduced 1 configurations" in out and (tmp_path / "REPORT.md").exists()
    assert main(["reproduce", "--out", str(tmp_path), "--sets", "CAR9"]) == 2
    assert main(["reproduce", "--out", str(tmp_path), "--seeds", "0"]) == 2
