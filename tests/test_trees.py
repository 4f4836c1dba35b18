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
    result = record_trees.plan_case(name)
    assert record_trees.entry_of(result) == FIXTURE[name]
    if result.found:  # every path planned here is checked independently too
        report = mprrt.validate(result)
        assert report.ok, report.problems
        assert report.min_clearance >= result.robot.radius
