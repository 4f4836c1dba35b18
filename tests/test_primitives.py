import math

import numpy as np
import pytest

import mprrt
from mprrt.primitives import (
    MotionPrimitive,
    builtin_set,
    car_set,
    load_primitive_set,
    save_primitive_set,
    turtle_set,
)
from mprrt.se2 import compose

# The paper's sets (shared/paper/FACTS.md): arcs as (angle deg, radius), turns in degrees, straight length.
PAPER = {
    "FIG1": ([(30, 2.0)], None, 2.0 * math.pi / 6),
    "CAR1": ([(45, 1.0)], None, math.pi / 4),
    "CAR2": ([(90, 0.5)], None, 0.5 * math.pi / 2),
    "CAR3": ([(30, 1.8), (60, 1.0)], None, 1.8 * math.pi / 6),
    "CAR4": ([(180, 0.5)], None, 0.5 * math.pi),
    "TURTLE1": (None, [0, 10, -10, 20, -20, 30, -30], 0.75),
    "TURTLE2": (None, [0, 15, -15, 30, -30, 45, -45, 60, -60], 1.0),
    "TURTLE3": (None, [0, 90, 180, -90], 1.0),
}


@pytest.mark.parametrize("name", list(PAPER))
def test_builtin_sets_match_the_paper(name):
    arcs, turns, straight = PAPER[name]
    s = builtin_set(name)
    assert s.name == name
    if arcs is not None:
        assert len(s) == 1 + 2 * len(arcs)
        assert s[0].kind == "arc" and s[0].curvature == 0 and math.isclose(s[0].length, straight)
        got = sorted(
            (round(math.degrees(abs(p.curvature) * p.length), 6), round(1 / abs(p.curvature), 6))
            for p in s[1:]
        )
        want = sorted((float(a), r) for a, r in arcs for _ in (0, 1))
        assert got == want
        assert np.allclose(s.costs, s.lengths)
    else:
        assert sorted(round(math.degrees(p.turn), 6) for p in s) == sorted(float(t) for t in turns)
        assert all(p.kind == "turn_then_straight" and math.isclose(p.length, straight) for p in s)
        assert np.allclose(s.costs, [straight + abs(p.turn) / math.pi for p in s])
    # Every sample lies at most 0.05 after the previous one.
    assert s.max_step <= 0.05 + 1e-12


def test_arc_end_pose_and_samples_on_the_circle():
    p = MotionPrimitive.arc("l", 1.0, math.pi / 2)
    assert np.allclose(p.end, [1.0, 1.0, math.pi / 2])
    assert np.allclose(np.hypot(p.samples[:, 0], p.samples[:, 1] - 1.0), 1.0)
    assert p.step <= 0.05


def test_reverse_arc_goes_backwards():
    p = MotionPrimitive.arc("back", 0.0, 1.0, direction=-1)
    assert np.allclose(p.end, [-1.0, 0.0, 0.0]) and p.length == 1.0 and p.direction == -1


def test_turn_then_straight_samples_turn_first():
    p = MotionPrimitive.turn_then_straight("t", math.pi / 2, 1.0)
    assert np.allclose(p.end, [0.0, 1.0, math.pi / 2])
    turning = p.samples[np.hypot(p.samples[:, 0], p.samples[:, 1]) == 0]
    assert len(turning) >= 18 and np.all(np.diff(turning[:, 2]) > 0)  # 5 degree steps
    assert math.isclose(p.cost, 1.5)


def test_spacing_is_configurable():
    coarse = car_set([(45, 1.0)], 0.785, spacing=0.1)
    fine = car_set([(45, 1.0)], 0.785, spacing=0.01)
    assert coarse.max_step <= 0.1 and fine.max_step <= 0.01
    assert fine.samples.shape[1] > coarse.samples.shape[1]


def test_apply_is_vectorised_compose():
    s = builtin_set("CAR3")
    pose = np.array([1.0, -2.0, 0.7])
    assert np.allclose(s.apply(pose), compose(pose, s.ends))
    assert s.apply_samples(pose).shape == s.samples.shape


def test_sampled_primitive_is_densified():
    p = MotionPrimitive.sampled("w", [[0.5, 0.0, 0.0], [1.0, 0.5, 0.5]])
    gaps = np.hypot(*np.diff(np.vstack([[0, 0, 0], p.samples])[:, :2], axis=0).T)
    assert gaps.max() <= 0.05 + 1e-12 and np.allclose(p.end, [1.0, 0.5, 0.5])
    assert math.isclose(p.length, 0.5 + math.hypot(0.5, 0.5))


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: mprrt.PrimitiveSet([]), "empty"),
        (lambda: MotionPrimitive.arc("z", 1.0, 0.0), "length must be greater than 0"),
        (lambda: MotionPrimitive.turn_then_straight("z", 0.0, 0.0), "does not move"),
        (lambda: MotionPrimitive.arc("n", float("nan"), 1.0), "finite"),
        (lambda: MotionPrimitive.sampled("s", [[0, 0, 0]]), "does not move"),
        (lambda: MotionPrimitive.arc("c", 0.0, 1.0, cost=-1), "cost must be greater than 0"),
        (lambda: car_set([(45, -1.0)], 1.0), "positive angle and radius"),
        (lambda: builtin_set("CAR9"), "CAR1, CAR2"),
        (
            lambda: mprrt.PrimitiveSet([MotionPrimitive.arc("a", 0, 1), MotionPrimitive.arc("a", 1, 1)]),
            "repeats",
        ),
    ],
)
def test_bad_primitives_are_clear_errors(make, match):
    with pytest.raises(mprrt.InvalidInputError, match=match):  # PrimitiveError is one too
        make()


def test_yaml_round_trip(tmp_path):
    s = mprrt.PrimitiveSet(
        [
            *builtin_set("CAR1"),
            *turtle_set([90], 0.5, name="x"),
            MotionPrimitive.sampled("w", [[0.3, 0.1, 0.2]]),
        ],
        name="mixed",
    )
    f = tmp_path / "mixed.yaml"
    save_primitive_set(s, f)
    back = load_primitive_set(f)
    assert back.names == s.names and back.name == "mixed"
    assert np.allclose(back.ends, s.ends) and np.allclose(back.costs, s.costs)
    assert np.allclose(back.samples, s.samples)


def test_yaml_accepts_radius_and_degrees(tmp_path):
    f = tmp_path / "car.yaml"
    f.write_text(
        "name: car\nprimitives:\n"
        "  - {name: s, kind: arc, curvature: 0, length: 1}\n"
        "  - {name: r, kind: arc, radius: 2, angle_deg: -30}\n"
        "  - {name: t, kind: turn_then_straight, turn_deg: 45, length: 0.5, cost: 3}\n"
    )
    s = load_primitive_set(f)
    assert math.isclose(s[1].curvature, -0.5) and math.isclose(s[1].length, 2 * math.pi / 6)
    assert math.isclose(s[2].turn, math.pi / 4) and s[2].cost == 3


@pytest.mark.parametrize(
    "text, match",
    [
        ("primitives: []\n", "field 'primitives' is empty"),
        ("name: x\n", "field 'primitives' must be a list"),
        ("primitives:\n  - {name: a, kind: spiral}\n", r"primitives\[0\]: field 'kind'"),
        ("primitives:\n  - {name: a, kind: arc, length: 1}\n", r"primitives\[0\]: missing field 'curvature'"),
        ("primitives:\n  - {name: a, kind: arc, curvature: .nan, length: 1}\n", "finite"),
        ("primitives:\n  - {name: a, kind: arc, curvature: 0, length: 1, colour: red}\n", "unknown field"),
        ("primitives: [\n", "not valid YAML"),
    ],
)
def test_malformed_primitive_files_name_file_and_field(tmp_path, text, match):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(mprrt.PrimitiveError, match=match) as info:
        load_primitive_set(f)
    assert "bad.yaml" in str(info.value)


def test_missing_primitive_file(tmp_path):
    with pytest.raises(mprrt.PrimitiveError, match="cannot read"):
        load_primitive_set(tmp_path / "nope.yaml")
