"""The poses a controller follows: ``validate_document`` checks each one against its segment's motion.

A path file's ``poses`` are what a controller tracks and what every animation draws. They must be
the start and then every segment's primitive samples placed at the segment's start, in order, one
for one: the tamper table below moves, drops, reorders and adds poses in every way we could think
of, and each must fail naming the pose. Poses are never more than 0.1 apart (and 0.1 rad), and
rounding near a far origin (1e9) is never a failure while a real gap there always is.
"""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest

import helpers
import mprrt
from mprrt.cli import main
from mprrt.errors import PrimitiveError
from mprrt.pathfile import path_document, primitive_set_document, write_path_file
from mprrt.planning import Goal, Path, Problem
from mprrt.primitives import MotionPrimitive, PrimitiveSet, load_primitive_set
from mprrt.robot import Robot
from mprrt.validate import validate, validate_document
from mprrt.world import Wall, World, save_map

R = 0.5


def document(path: Path, radius: float = R) -> dict:
    """A path file's dict for ``path`` (as ``mprrt plan`` writes one), read back from JSON."""
    goal = {"position": path.end[:2].tolist(), "tolerance": 0.5, "yaw": None, "yaw_tolerance": None}
    doc = {
        "format": "mprrt-path/1",
        "robot_radius": radius,
        "start": path.start.tolist(),
        "goal": goal,
        "reached_goal": True,
        "cost": path.cost,
        "length": path.length,
        "primitive_set": primitive_set_document(path.primitive_set),
        "segments": path.segments(),
        "poses": path.poses().tolist(),
    }
    return json.loads(json.dumps(doc))


def mixed_path() -> Path:
    """Every kind of motion: straights, arcs both ways, a reverse arc, turns in place, a sampled hop."""
    pset = PrimitiveSet(
        [
            MotionPrimitive.arc("straight", 0.0, 0.8),
            MotionPrimitive.arc("left", 1.0, math.pi / 4),
            MotionPrimitive.arc("right", -1.0, math.pi / 4),
            MotionPrimitive.arc("back", 0.5, 0.6, direction=-1),
            MotionPrimitive.turn_then_straight("spin", math.pi / 2, 0.5),
            MotionPrimitive.sampled("hop", [[0.3, 0.1, 0.2], [0.6, 0.0, 0.0]]),
        ],
        name="mixed",
    )
    return Path.from_indices([1.0, 6.5, 0.0], pset, [0, 1, 2, 0, 5, 0, 3, 4, 4, 0])


OPEN = World([0, 10, 0, 10], walls=[Wall([[5, 0], [5, 5]], 0.1)])


@pytest.fixture(scope="module")
def mixed() -> dict:
    doc = document(mixed_path())
    report = validate_document(doc, OPEN)
    assert report.ok, report.problems
    return doc


def segment_range(doc: dict, k: int) -> tuple[int, int]:
    """The indices of ``poses`` that segment ``k``'s samples take: [first, end)."""
    prims = doc["primitive_set"]["primitives"]
    first = 1 + sum(len(prims[s["primitive"]]["samples"]) for s in doc["segments"][:k])
    return first, first + len(prims[doc["segments"][k]["primitive"]]["samples"])


def nudged(doc: dict, j: int, dx: float = 0.0, dy: float = 0.0, dyaw: float = 0.0) -> None:
    x, y, yaw = doc["poses"][j]
    doc["poses"][j] = [x + dx, y + dy, yaw + dyaw]


def middle(doc: dict, k: int) -> int:
    first, end = segment_range(doc, k)
    return (first + end) // 2


def _move_along(d: dict) -> None:
    # Slide a pose half a step along its own straight: on the motion, but not at its arc length.
    j = middle(d, 0)
    a, b = np.array(d["poses"][j]), np.array(d["poses"][j + 1])
    d["poses"][j] = ((a + b) / 2).tolist()


def _add_on_motion(d: dict) -> None:
    # An extra pose halfway between two, exactly on the straight: not a sample, so not a pose.
    j = middle(d, 3)
    a, b = np.array(d["poses"][j]), np.array(d["poses"][j + 1])
    d["poses"].insert(j + 1, ((a + b) / 2).tolist())


def _swap_segments(d: dict) -> None:
    # Segments 1 and 2 (left and right arcs) have as many samples: trade their poses.
    (a0, a1), (b0, b1) = segment_range(d, 1), segment_range(d, 2)
    assert a1 - a0 == b1 - b0
    d["poses"][a0:a1], d["poses"][b0:b1] = d["poses"][b0:b1], d["poses"][a0:a1]


def _every_other(d: dict) -> None:
    d["poses"] = d["poses"][::2] + ([d["poses"][-1]] if len(d["poses"]) % 2 == 0 else [])


def _samples_and_poses_together(d: dict) -> None:
    # Move a sample of 'straight' off its line, and every pose made from it: caught at the sample.
    d["primitive_set"]["primitives"][0]["samples"][5][1] += 0.2
    for k, seg in enumerate(d["segments"]):
        if seg["primitive"] == 0:
            nudged(d, segment_range(d, k)[0] + 5, dy=0.2)


# Each row: what is done to the poses, and what the report must say.
TAMPERED = [
    ("a pose moved 1e-4 sideways", lambda d: nudged(d, middle(d, 1), dy=1e-4), "off the path's motion"),
    ("a pose moved 1e-5 sideways", lambda d: nudged(d, middle(d, 6), dx=1e-5), "off the path's motion"),
    ("a pose's heading turned 1e-3", lambda d: nudged(d, middle(d, 2), dyaw=1e-3), "0.001 rad in heading"),
    ("a pose turned half a circle", lambda d: nudged(d, middle(d, 5), dyaw=math.pi), "rad in heading"),
    ("a pose slid along its motion", _move_along, "off the path's motion"),
    ("a pose in the middle dropped", lambda d: d["poses"].pop(middle(d, 4)), "poses are missing"),
    ("the first pose dropped", lambda d: d["poses"].pop(0), "pose 0"),
    ("the last pose dropped", lambda d: d["poses"].pop(), "poses are missing"),
    ("a turn in place dropped", lambda d: d["poses"].pop(segment_range(d, 7)[0]), "segment 7"),
    ("a pose repeated", lambda d: d["poses"].insert(9, d["poses"][9]), "poses beyond its end"),
    ("the last pose repeated", lambda d: d["poses"].append(d["poses"][-1]), "poses beyond its end"),
    ("a pose added on the motion", _add_on_motion, "off the path's motion"),
    (
        "a pose added past the end",
        lambda d: d["poses"].append(np.add(d["poses"][-1], [0.01, 0.0, 0.0]).tolist()),
        "poses beyond its end",
    ),
    ("two poses swapped", lambda d: d["poses"].__setitem__(slice(20, 22), d["poses"][21:19:-1]), "pose 20"),
    ("the poses reversed", lambda d: d["poses"].reverse(), "pose 0"),
    ("two segments' poses traded", _swap_segments, "segment 1 (primitive 1 'left') sample 0"),
    ("every other pose dropped", _every_other, "poses are missing"),
    ("a sample and its poses moved together", _samples_and_poses_together, "off its arc motion"),
    ("the poses of another path", lambda d: d.__setitem__("poses", d["poses"][:1] * 3), "poses are missing"),
    ("a NaN in a pose", lambda d: d["poses"][4].__setitem__(0, math.nan), "'poses' must be finite"),
    ("a pose of two numbers", lambda d: d["poses"].__setitem__(4, [1.0, 2.0]), "3 numbers per row"),
    ("no poses", lambda d: d.__setitem__("poses", []), "'poses'"),
]


@pytest.mark.parametrize(("what", "edit", "expect"), TAMPERED, ids=[row[0] for row in TAMPERED])
def test_tampered_poses_fail_naming_the_pose(mixed, what, edit, expect):
    doc = copy.deepcopy(mixed)
    edit(doc)
    report = validate_document(doc, OPEN)
    assert not report.ok, what
    assert any(expect in p for p in report.problems), report.problems


def test_the_problem_says_which_segment_a_pose_belongs_to(mixed):
    doc = copy.deepcopy(mixed)
    first, _ = segment_range(doc, 4)
    nudged(doc, first + 1, dy=0.01)
    (problem,) = validate_document(doc, OPEN).problems
    assert f"pose {first + 1} " in problem
    assert "segment 4 (primitive 5 'hop') sample 1" in problem
    assert "off by 0.01 in position" in problem


# --- the case: a detour into a wall, in small steps ----------------------------------

CORRIDOR = World([0, 10, 0, 3], walls=[Wall([[0.0, 1.75], [10.0, 1.75]], 0.05)])


@pytest.fixture(scope="module")
def corridor_doc() -> dict:
    """A straight run along y = 1: the centre 0.7 from the wall, the disc 0.2 clear of it."""
    pset = PrimitiveSet([MotionPrimitive.arc("straight", 0.0, 0.5)], name="S")
    problem = Problem(CORRIDOR, pset, [1.0, 1.0, 0.0], Goal([9.0, 1.0], 0.3), robot=Robot.disc(R))
    result = mprrt.plan(problem, "rrt", seed=0, max_iterations=2000)
    assert result.found
    report = validate(result)
    assert report.ok and report.min_clearance == pytest.approx(0.7)
    return json.loads(json.dumps(path_document(result, map_label="corridor.yaml")))


def detoured(doc: dict) -> dict:
    """0.3 into the wall and back, in 0.01 steps, from a pose in the middle: every pose within the
    spacing of the last, the ends untouched."""
    out = copy.deepcopy(doc)
    j = len(out["poses"]) // 2
    x, y, yaw = out["poses"][j]
    up = [[x, y + 0.01 * k, yaw] for k in range(1, 31)]
    out["poses"][j + 1 : j + 1] = up + up[-2::-1] + [[x, y, yaw]]
    return out


def test_a_detour_into_a_wall_in_small_steps_is_invalid(corridor_doc, tmp_path, capsys):
    doc = detoured(corridor_doc)
    poses = np.array(doc["poses"])
    # The detour really drives the robot into the wall, and keeps every gap within the spacing.
    assert CORRIDOR.clearance(poses[:, :2]).min() < R
    assert np.hypot(*np.diff(poses[:, :2], axis=0).T).max() <= 0.05 + 1e-9
    report = validate_document(doc, CORRIDOR)
    assert not report.ok
    assert any("is off the path's motion" in p for p in report.problems), report.problems
    # As a user runs it: the file and the map it was planned on.
    save_map(CORRIDOR, tmp_path / "corridor.yaml")
    write_path_file(doc, tmp_path / "path.json")
    write_path_file(corridor_doc, tmp_path / "good.json")
    capsys.readouterr()
    assert main(["validate", str(tmp_path / "good.json"), "--map", str(tmp_path / "corridor.yaml")]) == 0
    assert capsys.readouterr().out.startswith("valid:")
    assert main(["validate", str(tmp_path / "path.json"), "--map", str(tmp_path / "corridor.yaml")]) == 1
    out = capsys.readouterr().out
    assert out.startswith("invalid:") and "is off the path's motion" in out and out.count("\n") == 1


# --- spacing: poses never more than 0.1 apart ----------------------------------------------------


def test_a_primitive_file_with_a_coarse_spacing_is_refused(tmp_path, capsys):
    f = tmp_path / "coarse.yaml"
    f.write_text("spacing: 10\nprimitives:\n  - {name: s, kind: arc, curvature: 0.0, length: 1.0}\n")
    with pytest.raises(PrimitiveError, match=r"coarse\.yaml: field 'spacing' must be .* at most 0\.1"):
        load_primitive_set(f)
    out = tmp_path / "out"
    assert main(["plan", "--map", "maze_small", "--primitives", str(f), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "field 'spacing'" in err and str(f) in err
    assert not out.exists()
    f.write_text("spacing: 0.1\nprimitives:\n  - {name: s, kind: arc, curvature: 0.0, length: 1.0}\n")
    assert load_primitive_set(f).max_step == pytest.approx(0.1)


@pytest.mark.parametrize(
    "make",
    [
        lambda: MotionPrimitive.arc("s", 0.0, 1.0, spacing=0.2),
        lambda: MotionPrimitive.turn_then_straight("t", 1.0, 1.0, spacing=10.0),
        lambda: MotionPrimitive.turn_then_straight("t", 1.0, 0.0, turn_spacing=0.5),
        lambda: MotionPrimitive.sampled("h", [[1.0, 0.0, 0.0]], spacing=1.0),
    ],
)
def test_no_constructor_makes_samples_coarser_than_the_bound(make):
    with pytest.raises(PrimitiveError, match=r"at most 0\.1"):
        make()


def test_tight_arcs_are_sampled_densely_in_heading():
    tight = MotionPrimitive.arc("tight", 1 / 0.2, math.pi * 0.2)  # a half circle of radius 0.2
    full = np.vstack([np.zeros((1, 3)), tight.samples])
    assert np.abs(np.diff(np.unwrap(full[:, 2]))).max() <= 0.1 + 1e-12
    assert len(tight.samples) == math.ceil(math.pi / 0.1)


def test_a_document_declaring_a_coarse_spacing_is_invalid(mixed):
    doc = copy.deepcopy(mixed)
    doc["primitive_set"]["spacing"] = 10
    report = validate_document(doc, OPEN)
    assert not report.ok
    assert any("'primitive_set.spacing' must be > 0 and at most 0.1" in p for p in report.problems)


def test_a_document_with_coarse_headings_is_invalid():
    # A primitive no constructor would make: a quarter turn in one sample (a buggy writer's).
    spin = helpers.coarse(MotionPrimitive.turn_then_straight("spin", math.pi / 2, 0.0))
    pset = PrimitiveSet([MotionPrimitive.arc("straight", 0.0, 0.5), spin], name="coarse")
    doc = document(Path.from_indices([2.0, 2.0, 0.0], pset, [0, 1, 0]))
    problems = " | ".join(validate_document(doc, OPEN).problems)
    assert "'spin': sample 0 turns 1.5708 rad from the origin (more than 0.1)" in problems
    assert "rad apart in heading (more than 0.1)" in problems


# --- rounding near a far origin ---------------------------------------------------------------

FAR = 1e9 - 20


@pytest.fixture(scope="module")
def far_docs() -> list[tuple[World, dict]]:
    world = World([FAR - 10, FAR + 10, FAR - 10, FAR + 10])
    problem = Problem(
        world, mprrt.builtin_set("TURTLE1"), [FAR - 8, FAR - 8, 0.0], Goal([FAR + 8, FAR + 8], 0.5)
    )
    docs = []
    for seed in range(3):
        result = mprrt.plan(problem, "rrt", seed=seed, max_iterations=20_000)
        assert result.found
        assert validate(result).ok
        docs.append((world, json.loads(json.dumps(path_document(result)))))
    return docs


def test_the_planners_own_paths_near_1e9_are_valid(far_docs):
    # TURTLE1's straights are sampled exactly 0.05 apart; at 1e9 a difference of two positions
    # is only known to about 2e-7, which was once reported as a gap of 0.0500002.
    for world, doc in far_docs:
        report = validate_document(doc, world)
        assert report.ok, report.problems


def test_a_real_gap_near_1e9_is_still_found(far_docs):
    world, doc = far_docs[0]
    poses = np.array(doc["poses"])
    j = int(np.argmax(np.hypot(*np.diff(poses[:, :2], axis=0).T)))  # a full 0.05 step
    dropped = copy.deepcopy(doc)
    dropped["poses"].pop(j + 1)
    problems = " | ".join(validate_document(dropped, world).problems)
    assert "more than 0.05" in problems and "poses are missing" in problems
    moved = copy.deepcopy(doc)
    nudged(moved, j, dy=1e-5)
    assert any("off the path's motion" in p for p in validate_document(moved, world).problems)
    # A change of an ulp or two is rounding, not a failure.
    ulps = copy.deepcopy(doc)
    ulps["poses"] = [[np.nextafter(x, np.inf), np.nextafter(y, -np.inf), t] for x, y, t in ulps["poses"]]
    assert validate_document(ulps, world).ok
