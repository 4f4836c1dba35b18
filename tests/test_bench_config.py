"""``mprrt bench`` configs: expansion into runs, run keys, files, scenarios, and every refusal."""

from __future__ import annotations

import itertools
import json
import math
import shutil
import signal
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import yaml

from helpers import DATA
from mprrt.bench import config as config_module
from mprrt.bench import config_fields
from mprrt.bench.config import MAX_RUNS, MAX_TIMEOUT, RunGrid, config_from_dict, load_config, spec_key
from mprrt.bench.runner import run_spec
from mprrt.errors import InvalidInputError
from mprrt.world import load_map, load_scenarios

MAPS = DATA / "maps"
PRIMS = DATA / "primitives"


def doc(**over) -> dict:
    """A small valid config mapping, with ``over`` replacing its entries."""
    base = {
        "seeds": 2,
        "budget": {"max_iterations": 100},
        "maps": ["maze_small"],
        "primitives": ["CAR1"],
        "planners": ["rrt"],
    }
    base.update(over)
    return base


def write(path: Path, document: object) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def refused(call, *parts: str) -> str:
    """Run ``call``; it must raise InvalidInputError with a one-line message holding ``parts``."""
    with pytest.raises(InvalidInputError) as info:
        call()
    message = str(info.value)
    assert "\n" not in message and "\r" not in message, message
    for part in parts:
        assert part in message, (part, message)
    return message


def keys(cfg) -> list[str]:
    return [run.key for run in cfg.runs]


@pytest.fixture
def folder(tmp_path) -> Path:
    """A config folder holding copies of the repository's small map, scenario and primitive files."""
    out = tmp_path / "cfg"
    (out / "maps").mkdir(parents=True)
    (out / "prims").mkdir()
    for name in ("arena.map", "arena.map.scen", "depot.yaml", "depot.pgm"):
        shutil.copy(MAPS / name, out / "maps" / name)
    for name in ("ackermann_0.5m_5cm.json", "pr2.mprim"):
        shutil.copy(PRIMS / name, out / "prims" / name)
    return out


# --- expansion --------------------------------------------------------------------------------


def test_expansion_is_maps_by_sets_by_planners_by_seeds_in_that_order():
    cfg = config_from_dict(
        doc(
            seeds=3,
            maps=["maze_small", "maze_large"],
            primitives=["CAR1", "TURTLE1"],
            planners=["rrt", "sst"],
        )
    )
    got = [
        (r.data["map"]["label"], r.data["primitives"]["label"], r.data["planner"]["label"], r.data["seed"])
        for r in cfg.runs
    ]
    want = list(
        itertools.product(["maze_small", "maze_large"], ["CAR1", "TURTLE1"], ["rrt", "sst"], range(3))
    )
    assert got == want and len(got) == 24
    for run in cfg.runs:
        d = run.data
        assert d["experiment"] == f"{d['map']['label']}/{d['primitives']['label']}"
        assert d["problem"] == d["map"]["label"]
        assert d["budget"] == {"time_limit": None, "max_iterations": 100}
    assert cfg.planners == ["rrt", "sst"]
    # The runs are made as asked for: iterated, indexed or sliced, the same runs in the same order.
    made = list(cfg.specs())
    assert made == list(cfg.runs) == [cfg.runs[k] for k in range(len(cfg.runs))] == cfg.runs[:]
    assert cfg.runs == made and cfg.runs[-1] == made[-1] and cfg.runs[5:9:2] == made[5:9:2]
    assert isinstance(cfg.runs, RunGrid) and next(cfg.specs()) == made[0]
    with pytest.raises(IndexError):
        cfg.runs[len(made)]
    small = cfg.runs[0].data
    assert small["start"] == [-8.0, -8.0, 0.0] and small["goal"]["xy"] == [8.0, -8.0]
    assert small["goal"]["tolerance"] == 0.5 and small["robot"] == {"shape": "disc", "radius": 0.5}


def test_per_planner_seeds_budgets_and_default_timeouts():
    planners = [
        "rrt",
        {"planner": "sst", "seeds": [7, 9], "budget": {"time_limit": 2}},
        {"planner": "ao-rrt", "seeds": 1, "budget": {"time_limit": 30, "max_iterations": 50}},
    ]
    cfg = config_from_dict(doc(seeds=2, planners=planners))
    rows = [(r.data["planner"]["name"], r.data["seed"], r.data["budget"], r.timeout) for r in cfg.runs]
    assert rows == [
        ("rrt", 0, {"time_limit": None, "max_iterations": 100}, 600.0),
        ("rrt", 1, {"time_limit": None, "max_iterations": 100}, 600.0),
        # A planner's own budget replaces the config's (it is not merged into it).
        ("sst", 7, {"time_limit": 2.0, "max_iterations": None}, 60.0),
        ("sst", 9, {"time_limit": 2.0, "max_iterations": None}, 60.0),
        ("ao-rrt", 0, {"time_limit": 30.0, "max_iterations": 50}, 300.0),
    ]
    assert {r.timeout for r in config_from_dict(doc(planners=planners, timeout=5)).runs} == {5.0}
    # Without any budget a run gets one second.
    assert config_from_dict({k: v for k, v in doc().items() if k != "budget"}).runs[0].data["budget"] == {
        "time_limit": 1.0,
        "max_iterations": None,
    }


def test_labels_name_experiments_problems_and_planners():
    cfg = config_from_dict(
        doc(
            maps=[{"map": "maze_small", "label": "small"}],
            primitives=[{"set": "car1", "label": "car"}, "turtle1"],
            planners=[{"planner": "rrt", "label": "rrt-biased", "options": {"goal_bias": 0.3}}],
            seeds=[4],
        )
    )
    assert [r.data["experiment"] for r in cfg.runs] == ["small/car", "small/TURTLE1"]
    d = cfg.runs[0].data
    assert d["problem"] == "small" and d["map"]["source"] == "maze_small"
    assert d["primitives"]["source"] == "CAR1" and d["primitives"]["path"] is None
    assert d["planner"] == {
        "label": "rrt-biased",
        "name": "rrt",
        "options": {"goal_bias": 0.3},
        "keep_going": False,
    }
    assert d["seed"] == 4


def test_name_defaults_to_the_file_stem(tmp_path):
    assert load_config(write(tmp_path / "paper-mazes.yaml", doc())).name == "paper-mazes"
    assert load_config(write(tmp_path / "x.yaml", doc(name="mine"))).name == "mine"


# --- keys -------------------------------------------------------------------------------------


def _reversed(value):
    if isinstance(value, dict):
        return {k: _reversed(value[k]) for k in reversed(list(value))}
    if isinstance(value, list):
        return [_reversed(v) for v in value]
    return value


def test_keys_are_unique_stable_and_ignore_mapping_order():
    big = doc(
        seeds=3,
        maps=["maze_small", {"map": "maze_small", "label": "other", "start": [-8.0, -7.0]}],
        primitives=["CAR1", "TURTLE1"],
        planners=["rrt", {"planner": "sst", "options": {"delta_s": 0.2, "delta_bn": 0.5}}],
        robot={"footprint": [[-0.3, -0.2], [0.4, -0.2], [0.4, 0.2], [-0.3, 0.2]]},
        costs={"reverse_penalty": 2.0, "gear_change_penalty": 1.0},
    )
    first = keys(config_from_dict(big))
    assert len(first) == 2 * 2 * 2 * 3 == len(set(first))
    assert all(len(k) == 16 and int(k, 16) >= 0 for k in first)
    assert keys(config_from_dict(big)) == first
    assert list(_reversed(big)) != list(big)  # the reordering is real
    assert keys(config_from_dict(_reversed(big))) == first
    run = config_from_dict(big).runs[5]
    assert run.key == spec_key(run.data) == spec_key(json.loads(json.dumps(run.data)))


def test_keys_change_with_everything_that_decides_a_result():
    base = doc(seeds=[0], planners=[{"planner": "rrt", "options": {"goal_bias": 0.1}}])
    variants = {
        "seed": {"seeds": [1]},
        "budget": {"budget": {"max_iterations": 101}},
        "clock": {"budget": {"max_iterations": 100, "time_limit": 5}},
        "option": {"planners": [{"planner": "rrt", "options": {"goal_bias": 0.2}}]},
        "planner": {"planners": [{"planner": "rrt-faithful", "label": "rrt"}]},
        "keep_going": {"planners": [{"planner": "rrt", "options": {"goal_bias": 0.1}, "keep_going": True}]},
        "set": {"primitives": ["CAR2"]},
        "robot": {"robot": {"radius": 0.4}},
        "tolerance": {"goal_tolerance": 0.6},
        "heading": {"heading_tolerance": 10, "maps": [{"map": "maze_small", "goal": [8.0, -8.0, 0.0]}]},
        "start": {"maps": [{"map": "maze_small", "start": [-8.0, -8.0, 0.5]}]},
        "costs": {"costs": {"reverse_penalty": 3.0}},
    }
    reference = keys(config_from_dict(base))[0]
    changed = {name: keys(config_from_dict({**base, **v}))[0] for name, v in variants.items()}
    assert reference not in changed.values()
    assert len(set(changed.values())) == len(changed)
    # The timeout only says when to give up: a result that finishes is the same.
    assert keys(config_from_dict({**base, "timeout": 7})) == [reference]


def _file_config(folder: Path) -> Path:
    return write(
        folder / "bench.yaml",
        {
            "seeds": 2,
            "budget": {"max_iterations": 100},
            "robot": {"footprint": "robot.yaml"},
            "maps": [
                {
                    "map": "maps/arena.map",
                    "resolution": 0.05,
                    "scenario": "maps/arena.map.scen",
                    "indices": [3, 12],
                },
                {"map": "maps/depot.yaml", "start": [2.0, 2.0, 0.0], "goal": [20.0, 10.0]},
            ],
            "primitives": [{"file": "prims/ackermann_0.5m_5cm.json", "label": "ack"}],
            "planners": ["rrt"],
        },
    )


def test_keys_follow_file_contents_not_the_folder(folder, tmp_path):
    (folder / "robot.yaml").write_text(
        "footprint: [[-0.2, -0.15], [0.3, -0.15], [0.3, 0.15], [-0.2, 0.15]]\n"
    )
    cfg = load_config(_file_config(folder))
    assert len(cfg.runs) == 3 * 2
    here = keys(cfg)
    moved = tmp_path / "elsewhere" / "deeper"
    shutil.copytree(folder, moved)
    there = load_config(moved / "bench.yaml")
    assert keys(there) == here
    assert there.runs[0].data["map"]["path"] == str((moved / "maps" / "arena.map").resolve())
    assert there.runs[0].data["primitives"]["path"] == str(
        (moved / "prims" / "ackermann_0.5m_5cm.json").resolve()
    )

    def arena_and_depot(cfg):
        return keys(cfg)[:4], keys(cfg)[4:]

    arena, depot = arena_and_depot(there)
    # A map file with other cells: every run on it gets a new key, the others keep theirs.
    text = (moved / "maps" / "arena.map").read_text()
    row = text.splitlines()[10]
    (moved / "maps" / "arena.map").write_text(text.replace(row, row[:20] + "@" + row[21:], 1))
    arena2, depot2 = arena_and_depot(load_config(moved / "bench.yaml"))
    assert set(arena2).isdisjoint(arena) and depot2 == depot
    # A ROS map's image is part of the map, though the YAML that names it is unchanged.
    pgm = bytearray((moved / "maps" / "depot.pgm").read_bytes())
    pgm[-1] ^= 0xFF
    (moved / "maps" / "depot.pgm").write_bytes(bytes(pgm))
    arena3, depot3 = arena_and_depot(load_config(moved / "bench.yaml"))
    assert arena3 == arena2 and set(depot3).isdisjoint(depot)
    # So are the primitive file and the footprint file.
    prim = moved / "prims" / "ackermann_0.5m_5cm.json"
    prim.write_text(json.dumps(json.loads(prim.read_text()), indent=1))
    after_prim = keys(load_config(moved / "bench.yaml"))
    assert set(after_prim).isdisjoint(arena3 + depot3)
    (moved / "robot.yaml").write_text(
        "footprint: [[-0.2, -0.15], [0.35, -0.15], [0.35, 0.15], [-0.2, 0.15]]\n"
    )
    assert set(keys(load_config(moved / "bench.yaml"))).isdisjoint(after_prim)
    # Nothing moved in the first folder.
    assert keys(load_config(folder / "bench.yaml")) == here


# --- files ------------------------------------------------------------------------------------


def test_files_are_read_from_the_config_folder(folder, tmp_path, monkeypatch):
    (folder / "robot.yaml").write_text("[[-0.2, -0.15], [0.3, -0.15], [0.3, 0.15], [-0.2, 0.15]]\n")
    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    cfg = load_config(_file_config(folder))
    d = cfg.runs[-1].data
    assert d["map"]["source"] == "maps/depot.yaml" and d["map"]["label"] == "depot"
    assert d["map"]["path"] == str((folder / "maps" / "depot.yaml").resolve())
    assert d["map"]["image"] == {
        "source": "depot.pgm",
        "sha256": config_fields._sha256(MAPS / "depot.pgm", "map image"),
    }
    assert d["primitives"]["sha256"] == config_fields._sha256(
        PRIMS / "ackermann_0.5m_5cm.json", "primitive set"
    )
    assert d["robot"]["vertices"][1] == [0.3, -0.15]
    # Without a folder, config_from_dict reads names from the working folder.
    refused(
        lambda: config_from_dict(doc(maps=["maps/depot.yaml"]), "c.yaml"), "c.yaml: maps[0].map", "not found"
    )
    monkeypatch.chdir(folder)
    assert config_from_dict(doc(maps=[{"map": "maps/depot.yaml", "start": [2, 2], "goal": [20, 10]}])).runs


def _arena(**entry):
    return doc(seeds=1, maps=[{"map": "arena.map", "scenario": "arena.map.scen", "label": "ar", **entry}])


def _chosen(cfg) -> list[int]:
    return [r.data["scenario"]["index"] for r in cfg.runs]


@pytest.mark.parametrize(
    ("entry", "want"),
    [
        ({"buckets": [2, 5]}, [*range(20, 30), *range(50, 60)]),
        ({"buckets": 7}, list(range(70, 80))),
        ({"buckets": {"min": 3, "max": 4}}, list(range(30, 50))),
        ({"buckets": {"min": 14}}, list(range(140, 160))),
        ({"buckets": {"max": 0}}, list(range(10))),
        ({"buckets": [2, 5], "per_bucket": 2}, [20, 21, 50, 51]),
        ({"per_bucket": 1}, list(range(0, 160, 10))),
        ({"indices": [159, 3, 3]}, [3, 159]),
        ({"indices": [5, 25, 159], "buckets": [2]}, [25]),
        ({"indices": [20, 21, 22, 50], "per_bucket": 2}, [20, 21, 50]),
        ({}, list(range(160))),
    ],
)
def test_scenario_problems_selected(entry, want):
    cfg = config_from_dict(_arena(**entry), "c.yaml", base=MAPS)
    assert _chosen(cfg) == want


def test_scenario_problems_are_the_files_cells(tmp_path):
    world = load_map(MAPS / "arena.map", resolution=0.5)
    scenarios = load_scenarios(MAPS / "arena.map.scen")
    cfg = config_from_dict(_arena(buckets=[2], per_bucket=3, resolution=0.5), "c.yaml", base=MAPS)
    assert [r.data["problem"] for r in cfg.runs] == ["ar#20", "ar#21", "ar#22"]
    for run in cfg.runs:
        d = run.data
        k = d["scenario"]["index"]
        s = scenarios[k]
        assert d["experiment"] == "ar/CAR1" and d["map"]["options"] == {"resolution": 0.5}
        assert d["start"] == s.start_point(world).tolist() and len(d["start"]) == 2
        assert d["goal"]["xy"] == s.goal_point(world).tolist() and d["goal"]["yaw"] is None
        assert d["scenario"]["bucket"] == s.bucket == 2
        assert d["scenario"]["optimal_length"] == pytest.approx(s.optimal_length * 0.5)
        assert d["scenario"]["source"] == "arena.map.scen"
    # Scenario 21 by hand: cells (1, 12) -> (12, 14) on a 49-row grid of 0.5 m cells.
    assert cfg.runs[1].data["start"] == [0.75, 18.25] and cfg.runs[1].data["goal"]["xy"] == [6.25, 17.25]


def test_scenario_problems_times_sets_planners_seeds():
    cfg = config_from_dict(
        {**_arena(indices=[0, 1]), "seeds": 2, "primitives": ["CAR1", "CAR2"], "planners": ["rrt", "sst"]},
        base=MAPS,
    )
    assert len(cfg.runs) == 2 * 2 * 2 * 2 == len(set(keys(cfg)))
    assert [r.data["problem"] for r in cfg.runs[:9:8]] == ["ar#0", "ar#1"]


# --- lattice sets on grids ----------------------------------------------------------------------


def _depot(*sets) -> dict:
    return doc(
        maps=[{"map": "maps/depot.yaml", "start": [2.0, 2.0, 0.0], "goal": [20.0, 10.0]}],
        primitives=list(sets),
    )


def test_lattice_set_of_another_resolution_is_refused_up_front(folder):
    ok = config_from_dict(_depot({"file": "prims/ackermann_0.5m_5cm.json"}), "c.yaml", base=folder)
    assert ok.runs[0].data["primitives"]["label"] == "ackermann_0.5m_5cm"
    msg = refused(
        lambda: config_from_dict(
            _depot({"file": "prims/ackermann_0.5m_5cm.json"}, {"file": "prims/pr2.mprim"}),
            "c.yaml",
            base=folder,
        ),
        "c.yaml: primitives[1]",
        "'pr2'",
        "0.025",
        "'depot'",
        "0.05",
        "rescale: true",
    )
    assert "ackermann" not in msg
    scaled = config_from_dict(_depot({"file": "prims/pr2.mprim", "rescale": True}), "c.yaml", base=folder)
    assert scaled.runs[0].data["primitives"]["rescale"] is True
    # A set of the grid's own cell size, or a map without a grid, needs nothing.
    grid = {"map": "maps/arena.map", "resolution": 0.025, "start": [1, 1], "goal": [1.1, 1.1]}
    config_from_dict(doc(maps=[grid, "maze_small"], primitives=[{"file": "prims/pr2.mprim"}]), base=folder)
    refused(
        lambda: config_from_dict(
            doc(maps=["maze_small", {**grid, "resolution": 1.0}], primitives=[{"file": "prims/pr2.mprim"}]),
            base=folder,
        ),
        "primitives[0]",
        "'arena'",
    )


# --- robots -----------------------------------------------------------------------------------


def test_robot_forms(folder):
    def robot(value, base=None):
        return config_from_dict(doc(robot=value), base=base).runs[0].data["robot"]

    square = [[-0.3, -0.2], [0.5, -0.2], [0.5, 0.2], [-0.3, 0.2]]
    assert robot({"radius": 0.3}) == {"shape": "disc", "radius": 0.3}
    assert robot({"footprint": "-0.3,-0.2; 0.5,-0.2; 0.5,0.2; -0.3,0.2"}) == {
        "shape": "polygon",
        "vertices": square,
    }
    assert robot({"footprint": square}) == {"shape": "polygon", "vertices": square}
    (folder / "robot.yaml").write_text(f'footprint: "{square}"\n')  # nav2's parameter style
    assert robot({"footprint": "robot.yaml"}, base=folder) == {"shape": "polygon", "vertices": square}
    for bad, part in [
        ({"radius": 0.3, "footprint": square}, "one of them"),
        ({}, "one of them"),
        ({"radius": -1}, "robot.radius"),
        ({"radius": "big"}, "robot.radius"),
        ({"footprint": [[0, 0], [1, 0]]}, "robot"),
        ({"footprint": "0,0;1,0;x"}, "vertex 2"),
        ({"size": 1}, "'size'"),
        ([0.3], "expected a mapping"),
    ]:
        refused(lambda bad=bad: config_from_dict(doc(robot=bad), "c.yaml"), "c.yaml: robot", part)


# --- refusals -----------------------------------------------------------------------------------

NAN, INF = float("nan"), float("inf")
BAD = [
    # (replace these top-level entries, parts the message must hold)
    ({"colour": 1}, ["config", "unknown key 'colour'"]),
    ({"maps": [{"map": "maze_small", "colour": 1}]}, ["maps[0]", "unknown key 'colour'"]),
    ({"primitives": [{"set": "CAR1", "colour": 1}]}, ["primitives[0]", "unknown key 'colour'"]),
    ({"planners": [{"planner": "rrt", "colour": 1}]}, ["planners[0]", "unknown key 'colour'"]),
    ({"maps": []}, ["maps", "empty"]),
    ({"primitives": []}, ["primitives", "empty"]),
    ({"planners": []}, ["planners", "empty"]),
    ({"seeds": 0}, ["seeds", "got 0"]),
    ({"seeds": -1}, ["seeds", "got -1"]),
    ({"seeds": 1.5}, ["seeds", "1.5"]),
    ({"seeds": True}, ["seeds", "True"]),
    ({"seeds": 1e308}, ["seeds", "1e+308"]),
    ({"seeds": "5"}, ["seeds", "'5'"]),
    ({"seeds": [3, 1, 3]}, ["seeds", "seed 3 is listed twice"]),
    ({"seeds": [0, -3]}, ["seeds[1]", "-3"]),
    ({"seeds": [0, 2.0]}, ["seeds[1]", "2.0"]),
    ({"seeds": []}, ["seeds", "empty"]),
    ({"seeds": 10**12}, ["seeds", "1000000000000"]),
    ({"budget": {"time_limit": NAN}}, ["budget.time_limit", "nan"]),
    ({"budget": {"time_limit": INF}}, ["budget.time_limit", "inf"]),
    ({"budget": {"time_limit": 0}}, ["budget.time_limit", "got 0"]),
    ({"budget": {"time_limit": -1}}, ["budget.time_limit", "got -1"]),
    ({"budget": {"time_limit": "1"}}, ["budget.time_limit", "'1'"]),
    ({"budget": {"time_limit": True}}, ["budget.time_limit", "True"]),
    ({"budget": {"max_iterations": 1.5}}, ["budget.max_iterations", "integer"]),
    ({"budget": {"max_iterations": 1e308}}, ["budget.max_iterations", "integer"]),
    ({"budget": {"max_iterations": 0}}, ["budget.max_iterations", "got 0"]),
    ({"budget": {"seconds": 1}}, ["budget", "unknown key 'seconds'"]),
    ({"budget": {}}, ["budget", "empty", "'rrt'"]),
    ({"budget": 5}, ["budget", "expected a mapping"]),
    ({"planners": [{"planner": "rrt", "budget": {}}]}, ["planners[0].budget", "empty"]),
    (
        {"planners": [{"planner": "rrt", "budget": {"time_limit": -2}}]},
        ["planners[0].budget.time_limit", "-2"],
    ),
    ({"planners": [{"planner": "rrt", "seeds": 0}]}, ["planners[0].seeds", "got 0"]),
    ({"timeout": 0}, ["timeout", "got 0"]),
    ({"timeout": -5}, ["timeout", "-5"]),
    ({"timeout": "60"}, ["timeout", "'60'"]),
    ({"timeout": INF}, ["timeout", "inf"]),
    ({"timeout": NAN}, ["timeout", "nan"]),
    ({"timeout": True}, ["timeout", "True"]),
    ({"timeout": 1e308}, ["timeout", "at most"]),
    ({"planners": ["astar"]}, ["planners[0]", "unknown planner 'astar'", "rrt"]),
    ({"planners": [{"planner": "rrt", "options": {"colour": 1}}]}, ["planners[0]", "'colour'"]),
    ({"planners": [{"planner": "rrt", "options": {"goal_bias": 2}}]}, ["planners[0]", "goal bias", "2"]),
    ({"planners": [{"planner": "rrt", "options": {"goal_bias": NAN}}]}, ["planners[0]", "goal_bias"]),
    ({"planners": [{"planner": "rrt", "options": [1]}]}, ["planners[0].options", "mapping"]),
    ({"planners": [{"planner": "sst", "keep_going": True}]}, ["planners[0]", "keep_going", "sst"]),
    ({"planners": [{"planner": "rrt", "keep_going": "yes"}]}, ["planners[0].keep_going", "'yes'"]),
    ({"planners": [{"label": "x"}]}, ["planners[0].planner", "None"]),
    ({"planners": ["rrt", {"planner": "sst", "label": "rrt"}]}, ["planners", "label 'rrt' is used twice"]),
    ({"planners": ["rrt", "rrt"]}, ["planners", "label 'rrt' is used twice"]),
    ({"maps": ["maze_small", "maze_small"]}, ["maps", "label 'maze_small' is used twice"]),
    ({"primitives": ["CAR1", {"set": "car1"}]}, ["primitives", "label 'CAR1' is used twice"]),
    ({"maps": [{"map": "maze_small", "label": "a/b"}]}, ["maps", "'a/b'", "'/'"]),
    ({"primitives": [{"set": "CAR1", "label": "b/c"}]}, ["primitives", "'b/c'", "'/'"]),
    ({"primitives": ["NOPE"]}, ["primitives[0].set", "unknown set 'NOPE'", "CAR1"]),
    ({"primitives": [{"set": "CAR1", "file": "x.json"}]}, ["primitives[0]", "one of them"]),
    ({"primitives": [{"set": "CAR1", "rescale": "yes"}]}, ["primitives[0].rescale", "'yes'"]),
    ({"primitives": [{"file": "nope.json"}]}, ["primitives[0].file", "'nope.json' not found"]),
    ({"maps": ["nope.yaml"]}, ["maps[0].map", "'nope.yaml' not found"]),
    ({"maps": [{"label": "x"}]}, ["maps[0].map", "None"]),
    ({"maps": [{"map": "maze_small", "resolution": 0.5}]}, ["maps[0].map", "resolution"]),
    ({"maps": [{"map": "maze_small", "start": [1]}]}, ["maps[0].start", "[1]"]),
    ({"maps": [{"map": "maze_small", "start": [1, NAN]}]}, ["maps[0].start[1]", "nan"]),
    ({"maps": [{"map": "maze_small", "goal": "far"}]}, ["maps[0].goal", "'far'"]),
    ({"maps": [{"map": "maze_small", "buckets": [1]}]}, ["maps[0].buckets", "scenario"]),
    ({"maps": [{"map": "maze_small", "label": "a\nb"}]}, ["maps[0].label", "one-line"]),
    ({"heading_tolerance": 200}, ["heading_tolerance", "180", "200"]),
    ({"heading_tolerance": -5}, ["heading_tolerance", "-5"]),
    ({"goal_tolerance": 0}, ["goal_tolerance", "got 0"]),
    ({"costs": {"reverse_penalty": 0}}, ["costs.reverse_penalty", "got 0"]),
    ({"costs": {"gear": 1}}, ["costs", "'gear'"]),
    (
        {"costs": {"reverse_penalty": 1e7}},
        ["costs", "reverse_penalty must be greater than 0 and at most 1e+06"],
    ),
    ({"costs": {"gear_change_penalty": 1e300}}, ["costs", "gear_change_penalty", "at most 1e+12"]),
    ({"report": {"times": [0.1, -1]}}, ["report.times[1]", "-1"]),
    ({"outputs": {"paths": 1}}, ["outputs.paths", "1"]),
    ({"name": ""}, ["name", "non-empty"]),
]


@pytest.mark.parametrize(("over", "parts"), BAD, ids=[str(i) for i in range(len(BAD))])
def test_bad_config_is_one_line_naming_the_file_and_field(tmp_path, over, parts):
    path = write(tmp_path / "bad.yaml", doc(**over))
    refused(lambda: load_config(path), f"{path}: ", *parts)


def test_numbers_past_a_float_are_refused_in_short():
    # YAML refuses such integers; a Python caller may still pass one.
    for over, where in [
        ({"budget": {"time_limit": 10**400}}, "budget.time_limit"),
        ({"maps": [{"map": "maze_small", "start": [10**400, 0]}]}, "maps[0].start[0]"),
        ({"goal_tolerance": 10**400}, "goal_tolerance"),
    ]:
        msg = refused(lambda over=over: config_from_dict(doc(**over), "c.yaml"), f"c.yaml: {where}: ", "...")
        assert len(msg) < 200


@pytest.mark.parametrize("missing", ["maps", "primitives", "planners"])
def test_missing_section(tmp_path, missing):
    path = write(tmp_path / "bad.yaml", {k: v for k, v in doc().items() if k != missing})
    refused(lambda: load_config(path), f"{path}: {missing}: missing")


SCEN_BAD = [
    ({"buckets": [99]}, ["maps[0]", "no problem of arena.map.scen passes"]),
    ({"buckets": {"min": 9, "max": 3}}, ["maps[0]", "no problem"]),
    ({"indices": [5], "buckets": [1]}, ["maps[0]", "no problem"]),
    ({"indices": [160]}, ["maps[0].indices", "problem 160 is out of range", "160"]),
    ({"indices": [-1]}, ["maps[0].indices[0]", "-1"]),
    ({"indices": []}, ["maps[0].indices", "empty"]),
    ({"per_bucket": 0}, ["maps[0].per_bucket", "got 0"]),
    ({"per_bucket": 1.5}, ["maps[0].per_bucket", "integer"]),
    ({"buckets": {"min": 3, "lo": 1}}, ["maps[0].buckets", "unknown key 'lo'"]),
    ({"buckets": [1.5]}, ["maps[0].buckets[0]", "integer"]),
    ({"start": [1, 1]}, ["maps[0].start", "scenario file gives"]),
    ({"scenario": "nope.scen"}, ["maps[0].scenario", "'nope.scen' not found"]),
    ({"scenario": "arena.map"}, ["maps[0].scenario", "arena.map"]),
    ({"map": "depot.yaml"}, ["maps[0].scenario", "49 x 49 map", "604 x 307"]),
    ({"map": "maze_small"}, ["maps[0].scenario", "not a grid map"]),
]


@pytest.mark.parametrize(("entry", "parts"), SCEN_BAD, ids=[str(i) for i in range(len(SCEN_BAD))])
def test_bad_scenario_selection(tmp_path, entry, parts):
    for name in ("arena.map", "arena.map.scen", "depot.yaml", "depot.pgm"):
        shutil.copy(MAPS / name, tmp_path / name)
    path = write(tmp_path / "bad.yaml", _arena(**entry))
    refused(lambda: load_config(path), f"{path}: ", *parts)


def test_unreadable_and_hostile_map_files(tmp_path):
    rng = np.random.default_rng(13)
    for name in ("noise.map", "noise.yaml", "noise.pgm", "noise"):
        (tmp_path / name).write_bytes(rng.integers(0, 256, 4000, dtype=np.uint8).tobytes())
        path = write(tmp_path / "bad.yaml", doc(maps=[name]))
        refused(lambda path=path: load_config(path), f"{path}: maps[0].map", name)
    (tmp_path / "noise.json").write_bytes(rng.integers(0, 256, 4000, dtype=np.uint8).tobytes())
    path = write(tmp_path / "bad.yaml", doc(primitives=[{"file": "noise.json"}]))
    refused(lambda: load_config(path), f"{path}: primitives[0]", "noise.json")
    (tmp_path / "folder.map").mkdir()
    path = write(tmp_path / "bad.yaml", doc(maps=["folder.map"]))
    refused(lambda: load_config(path), "maps[0].map", "folder.map", "is a directory, not a regular file")
    refused(lambda: config_from_dict(doc(maps=["a\x00.map"]), "c.yaml"), "c.yaml: maps[0].map", "NUL")
    refused(
        lambda: config_from_dict(doc(primitives=["a\x00.json"]), "c.yaml"), "c.yaml: primitives[0]", "NUL"
    )
    # A ROS map whose image is missing names it.
    (tmp_path / "m.yaml").write_text(
        "image: gone.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n"
    )
    path = write(tmp_path / "bad.yaml", doc(maps=[{"map": "m.yaml", "start": [1, 1], "goal": [2, 2]}]))
    refused(lambda: load_config(path), f"{path}: maps[0].map", "gone.pgm")


def test_hostile_config_files(tmp_path):
    bomb = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    bomb += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 9)]
    cases = {
        "bomb.yaml": ("\n".join(bomb) + "\nmaps: *a8\n", "alias"),
        "deep.yaml": ("maps: " + "[" * 10_000 + "]" * 10_000 + "\n", "nested deeper"),
        "deep-map.yaml": ("maps: " + "{a: " * 10_000 + "1" + "}" * 10_000 + "\n", "nested deeper"),
        "list.yaml": ("- maps\n- planners\n", "config: expected a mapping"),
        "empty.yaml": ("", "config: expected a mapping, got None"),
        "binary.yaml": (None, "not UTF-8"),
        "twice.yaml": ("seeds: 1\nseeds: 2\nmaps: [maze_small]\n", "duplicate key 'seeds'"),
        "broken.yaml": ("maps: [maze_small\n", "not valid YAML"),
    }
    for name, (text, part) in cases.items():
        path = tmp_path / name
        if text is None:
            path.write_bytes(b"\xff\xfe\x00maps" * 100)
        else:
            path.write_text(text)
        # Refused before anything grows: the bomb expands to 9^9 strings, the nesting is 10,000 deep.
        tracemalloc.start()
        try:
            refused(lambda path=path: load_config(path), str(path), part)
            _, peak = tracemalloc.get_traced_memory()
        finally:
            tracemalloc.stop()
        assert peak < 64 * 2**20, (name, peak)
    refused(lambda: load_config(tmp_path / "absent.yaml"), str(tmp_path / "absent.yaml"), "cannot read")
    refused(lambda: load_config(tmp_path), str(tmp_path), "is a directory, not a regular file")
    refused(lambda: load_config(3), "benchmark config", "3")


class Counted(int):
    """An int that counts the comparisons and hashes made of it (in ``Counted.calls``)."""

    calls = 0

    def __eq__(self, other):
        Counted.calls += 1
        return int(self) == other

    def __hash__(self):
        Counted.calls += 1
        return int.__hash__(self)


def test_max_runs_refused_without_building_them(monkeypatch):
    planners = [{"planner": "rrt", "label": f"rrt-{i}"} for i in range(MAX_RUNS // 100_000 + 1)]
    config_from_dict(doc(seeds=2))  # imports and caches outside the measurement
    tracemalloc.start()
    try:
        refused(
            lambda: config_from_dict(doc(seeds=100_000, planners=planners), "c.yaml"),
            "c.yaml: config",
            f"expands to {len(planners) * 100_000} runs",
            str(MAX_RUNS),
        )
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 64 * 2**20  # counted, not built: the runs would take gigabytes
    refused(
        lambda: config_from_dict({**_arena(), "seeds": 10_000}, "c.yaml", base=MAPS),
        "expands to 1600000 runs",
    )
    # A repeated seed at the end of a long list is found in linear time: counted in the seeds'
    # own comparisons and hashes (a search of the list for each seed would make 5 * 10^9).
    seeds = [Counted(s) for s in [*range(99_999), 5]]
    refused(lambda: config_from_dict(doc(seeds=seeds)), "seed 5 is listed twice")
    assert len(seeds) <= Counted.calls <= 10 * len(seeds)
    refused(lambda: config_from_dict(doc(seeds=list(range(100_001)))), "at most 100000")
    # The bound itself: exactly MAX_RUNS runs is fine, one more is not.
    monkeypatch.setattr(config_module, "MAX_RUNS", 6)
    assert len(config_from_dict(doc(seeds=3, primitives=["CAR1", "CAR2"])).runs) == 6
    refused(lambda: config_from_dict(doc(seeds=7)), "expands to 7 runs: at most 6")


# --- what the config lets through, and what the run then says ----------------------------------


def test_huge_time_limit_is_a_usable_timeout():
    cfg = config_from_dict(doc(budget={"time_limit": 1e308, "max_iterations": 50}, seeds=1))
    run = cfg.runs[0]
    assert run.data["budget"]["time_limit"] == 1e308
    assert math.isfinite(run.timeout) and 60 <= run.timeout <= MAX_TIMEOUT
    # The watchdog's interval timer accepts it (it refuses 1e12 s and up).
    signal.setitimer(signal.ITIMER_REAL, run.timeout)
    signal.setitimer(signal.ITIMER_REAL, 0)
    # A run under that watchdog: an invalid start keeps it short (and compiles nothing), but the
    # watchdog is armed all the same; an overflowing timer would make it an "error".
    walled = config_from_dict(
        doc(budget={"time_limit": 1e308}, seeds=1, maps=[{"map": "maze_small", "start": [0.0, 5.0, 0.0]}])
    ).runs[0]
    assert walled.timeout == run.timeout
    record = run_spec(walled.data, walled.timeout)
    assert record["status"] == "invalid_start", record["error"]
    assert config_from_dict(doc(budget={"time_limit": 50.0})).runs[0].timeout == 500.0


def test_start_inside_a_wall_is_accepted_and_recorded_as_invalid_start():
    # maze_small has a wall along x = 0 from y = 0 to 10.
    cfg = config_from_dict(doc(seeds=1, maps=[{"map": "maze_small", "start": [0.0, 5.0, 0.0]}]))
    run = cfg.runs[0]
    record = run_spec(run.data, run.timeout)
    assert record["key"] == run.key
    assert record["status"] == "invalid_start" and record["found"] is False and record["cost"] is None
    assert "start (0, 5) is in collision" in record["message"]
    assert record["error"] is None
