"""A real robot on a real map: a 0.6 x 1.2 m rectangle with nav2's Ackermann lattice on the
depot, with every planner; lattice files against the map's resolution on the command line."""

from __future__ import annotations

import functools
import json

import pytest

import mprrt
from helpers import DATA, plan_and_validate
from mprrt.cli import main
from mprrt.primitives import load_primitive_set

RECT = [[-0.6, -0.3], [0.6, -0.3], [0.6, 0.3], [-0.6, 0.3]]
ACKERMANN = DATA / "primitives" / "ackermann_0.5m_5cm.json"
DEPOT = DATA / "maps" / "depot.yaml"
# Iteration budgets: the first paths take at most 443 (rrt), 2,254 (rrt-faithful), 1,201 (sst) and
# 1,190 (ao-rrt) iterations; the lattice expands 355,915 states.
SEEDS = {"rrt": 3, "rrt-faithful": 3, "sst": 2, "ao-rrt": 2, "lattice": 1}
BUDGETS = {
    "rrt": {"max_iterations": 5000},
    "rrt-faithful": {"max_iterations": 20000},
    "sst": {"max_iterations": 5000},
    "ao-rrt": {"max_iterations": 5000},
    "lattice": {"max_iterations": 1_000_000},
}


@functools.cache
def depot_problem() -> mprrt.Problem:
    world = mprrt.load_map(DEPOT)
    pset = load_primitive_set(ACKERMANN)
    problem = mprrt.Problem(world, pset, [1.5, 1.5, 0.0], [28.5, 13.5], robot=mprrt.Robot.polygon(RECT))
    problem.prepare()  # once, for every planner and seed
    return problem


@pytest.mark.parametrize("planner", list(SEEDS))
def test_a_rectangle_with_nav2_ackermann_primitives_plans_across_the_depot(planner):
    problem = depot_problem()
    assert problem.primitives.n_bins == 16 and problem.primitives.resolution == 0.05
    assert problem.check() == (None, "")
    found = 0
    for seed in range(SEEDS[planner]):
        result = plan_and_validate(problem, planner, seed=seed, **BUDGETS[planner])
        if result.found:
            found += 1
            path = result.path
            # Each motion is one of nav2's primitives for the heading it starts at.
            for node, p in zip(path.nodes[:-1], path.indices, strict=True):
                assert path.primitive_set.start_bins[p] == path.primitive_set.bin_of(node[2])
    assert found >= max(1, SEEDS[planner] - 1), f"{planner}: {found} of {SEEDS[planner]}"


def test_the_command_line_plans_the_rectangle_and_validates_the_file(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["plan", "--map", str(DEPOT), "--primitives", str(ACKERMANN), "--start", "1.5,1.5,0",
            "--goal", "12,5", "--footprint", "-0.6,-0.3;0.6,-0.3;0.6,0.3;-0.6,0.3", "--out", str(out),
            "--no-figure"]  # fmt: skip
    assert main(argv) == 0
    doc = json.loads((out / "path.json").read_text())
    assert doc["robot"] == {"shape": "polygon", "vertices": RECT}
    assert len(doc["primitive_set"]["headings"]) == 16
    capsys.readouterr()
    assert main(["validate", str(out / "path.json"), "--map", str(DEPOT)]) == 0
    assert capsys.readouterr().out.startswith("valid:")


def test_a_lattice_file_of_another_resolution_is_refused_or_rescaled(tmp_path, capsys):
    pr2 = DATA / "primitives" / "pr2.mprim"  # 2.5 cm cells; the depot has 5 cm
    out = tmp_path / "run"
    argv = ["plan", "--map", str(DEPOT), "--primitives", str(pr2), "--start", "1.5,1.5,0", "--goal", "6,3",
            "--robot-radius", "0.3", "--out", str(out), "--no-figure"]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "pr2.mprim" in err and "0.025" in err and "0.05" in err
    assert "--rescale-primitives" in err and not out.exists()
    assert main([*argv, "--rescale-primitives"]) == 0
    doc = json.loads((out / "path.json").read_text())
    assert doc["primitive_set"]["resolution"] == 0.05


@pytest.mark.parametrize(
    "extra, match",
    [
        (["--footprint", "0,0;1,1;1,0;0,1"], "not a simple polygon"),
        (["--footprint", "0,0;1,0"], "3 to"),
        (["--footprint", "0,0;1,x;0,1"], "vertex 1"),
        (["--footprint", "-0.3,-0.3;0.3,-0.3;0.3,0.3", "--robot-radius", "0.3"], "not both"),
        (["--reverse-penalty", "0"], "reverse_penalty"),
        (["--gear-change-penalty", "-1"], "gear_change_penalty"),
        (["--footprint", "missing_footprint.yaml"], "missing_footprint.yaml"),
    ],
)
def test_bad_robots_and_penalties_exit_2_with_one_line(extra, match, tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["plan", "--map", "maze_small", "--primitives", "CAR1", "--out", str(out), *extra]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and match in err, err
    assert not out.exists()


def test_footprint_files_in_the_formats_users_have(tmp_path):
    from mprrt.footprint import read_footprint

    (tmp_path / "list.yaml").write_text("[[-0.6, -0.3], [0.6, -0.3], [0.6, 0.3], [-0.6, 0.3]]\n")
    (tmp_path / "nav2.yaml").write_text('footprint: "[[-0.6, -0.3], [0.6, -0.3], [0.6, 0.3], [-0.6, 0.3]]"\n')
    (tmp_path / "map.json").write_text(json.dumps({"footprint": RECT}))
    for name in ("list.yaml", "nav2.yaml", "map.json"):
        assert read_footprint(tmp_path / name) == mprrt.Robot.polygon(RECT)
    (tmp_path / "bomb.yaml").write_text(
        "a: &a [1, 2]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a]\nfootprint: *b\n"
    )
    (tmp_path / "bad.yaml").write_text("footprint: {x: 1}\n")
    (tmp_path / "none.yaml").write_text("radius: 1\n")
    for name, match in (("bad.yaml", "list of"), ("none.yaml", "footprint"), ("bomb.yaml", "bomb.yaml")):
        with pytest.raises(mprrt.InvalidInputError, match=match):
            read_footprint(tmp_path / name)
