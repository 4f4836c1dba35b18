import json

import numpy as np
import pytest

import mprrt
from helpers import problem_for
from mprrt import Robot, validate_path
from mprrt.pathfile import FORMAT, path_document, path_from_document, read_path_file, write_path_file
from mprrt.validate import validate_document


@pytest.fixture(scope="module")
def planned(maze_small):
    problem = problem_for(maze_small, "TURTLE2")
    result = mprrt.plan(problem, seed=3)
    assert result.found
    return problem, result


def test_document_has_the_documented_fields(planned, tmp_path):
    problem, result = planned
    doc = path_document(result, map_label="maze_small")
    f = write_path_file(doc, tmp_path / "p.json")
    back = json.loads(f.read_text())
    assert back["format"] == FORMAT == "mprrt-path/1"
    for key in [
        "map",
        "robot_radius",
        "start",
        "goal",
        "reached_goal",
        "cost",
        "length",
        "primitive_set",
        "segments",
        "poses",
        "stats",
    ]:
        assert key in back
    assert back["goal"] == {"position": [8.0, -8.0], "tolerance": 0.5, "yaw": None, "yaw_tolerance": None}
    prim = back["primitive_set"]["primitives"][1]
    assert prim["kind"] == "turn_then_straight" and {"turn", "length", "end", "cost", "samples"} <= set(prim)
    assert back["stats"]["planner"] == "rrt" and back["stats"]["seed"] == 3
    poses = np.array(back["poses"])
    assert np.allclose(poses[0], problem.start) and np.allclose(poses[-1], back["segments"][-1]["end"])
    assert np.hypot(*np.diff(poses[:, :2], axis=0).T).max() <= 0.05 + 1e-9
    assert np.isclose(
        back["cost"],
        sum(back["primitive_set"]["primitives"][s["primitive"]]["cost"] for s in back["segments"]),
    )
    assert validate_document(back, problem.world).ok


def test_round_trip_rebuilds_the_same_path(planned, tmp_path):
    problem, result = planned
    doc = path_document(result, map_label="maze_small")
    write_path_file(doc, tmp_path / "p.json")
    path = path_from_document(read_path_file(tmp_path / "p.json"))
    assert np.array_equal(path.indices, result.path.indices)
    assert np.allclose(path.nodes, result.path.nodes, atol=1e-9)
    assert validate_path(path, problem.world, Robot.disc(0.5), goal=problem.goal).ok


def test_tampered_file_fails_the_check(planned):
    problem, result = planned
    doc = path_document(result, map_label="maze_small")
    doc["segments"][2]["end"][0] += 0.3
    assert not validate_document(doc, problem.world).ok


def test_no_path_document(maze_small):
    problem = problem_for(maze_small, "CAR1")
    result = mprrt.plan(problem, max_iterations=3)
    doc = path_document(result, map_label="maze_small")
    assert doc["reached_goal"] is False and doc["segments"] == [] and doc["status"] == "not_found"
    assert path_from_document(doc) is None


def test_bad_path_files(tmp_path):
    (tmp_path / "a.json").write_text("{not json")
    with pytest.raises(mprrt.InvalidInputError, match=r"a\.json: not valid JSON"):
        read_path_file(tmp_path / "a.json")
    (tmp_path / "b.json").write_text('{"format": "other/2"}')
    with pytest.raises(mprrt.InvalidInputError, match="field 'format'"):
        read_path_file(tmp_path / "b.json")
    with pytest.raises(mprrt.InvalidInputError, match="cannot read"):
        read_path_file(tmp_path / "missing.json")


def test_write_is_atomic(tmp_path, planned, monkeypatch):
    _, result = planned
    doc = path_document(result, map_label="maze_small")
    target = tmp_path / "p.json"
    target.write_text("old")
    doc["cost"] = float("nan")  # refused by the JSON encoder midway
    with pytest.raises(ValueError):
        write_path_file(doc, target)
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["p.json"]
