"""The planners grow the trees recorded in tests/data/trees.json, bit for bit.

The fixture was recorded with scripts/record_trees.py before the kernels' arguments were
regrouped into named tuples (issue 10); a refactor of the planners or kernels must not change a
single node. Re-record only for a change meant to change the trees, and say so in the commit.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

import mprrt

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("record_trees", ROOT / "scripts" / "record_trees.py")
record_trees = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(record_trees)

FIXTURE = json.loads((Path(__file__).parent / "data" / "trees.json").read_text())


def test_the_fixture_covers_every_planner_and_both_outcomes():
    planners = {case[2] for case in record_trees.CASES.values()}
    assert planners == {"rrt", "rrt-faithful", "sst", "ao-rrt", "lattice"}
    assert set(FIXTURE) == set(record_trees.CASES)
    statuses = {entry["status"] for entry in FIXTURE.values()}
    assert statuses == {"found", "not_found"}
    assert all(entry["nodes"] > 1 for entry in FIXTURE.values())


@pytest.mark.parametrize("name", sorted(record_trees.CASES))
def test_same_tree_as_recorded(name):
    entry = record_trees.record(name)
    assert entry == FIXTURE[name]


def test_recorded_paths_validate():
    for name in ("rrt-mixed-car1", "sst-mixed-car1", "lattice-mixed-fig1"):
        map_name, set_name, planner, seed, iterations, options = record_trees.CASES[name]
        problem = record_trees.problem_for(map_name, set_name)
        result = mprrt.plan(problem, planner, max_iterations=iterations, seed=seed, **options)
        assert result.found
        report = mprrt.validate(result)
        assert report.ok, report.problems
        assert report.min_clearance >= 0.2
