"""generate_lattice: every primitive ends on the lattice, at a set heading, on arcs no tighter
than the turning radius; reverse primitives mirror forward ones; bad input fails fast, by name."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from mprrt.errors import InvalidInputError
from mprrt.primitives import (
    MotionPrimitive,
    PrimitiveSet,
    builtin_set,
    car_set,
    generate_lattice,
    lattice_directions,
    load_primitive_set,
    save_primitive_set,
    turning_radii,
)
from mprrt.se2 import wrap_angle

DATA = Path(__file__).parent / "data" / "primitives"

# (model, turning radius, resolution, headings)
CASES = [
    ("ackermann", 0.5, 0.05, 16),
    ("ackermann", 2.0, 0.1, 8),
    ("ackermann", 1.0, 0.05, 4),
    ("diff", 1.0, 0.05, 16),
    ("diff", 0.3, 0.025, 32),
    ("omni", 0.5, 0.05, 16),
    ("omni", 0.75, 0.05, 24),
    ("ackermann", 0.02, 0.05, 16),  # a radius under a cell: turns need wider arcs to end on cells
    ("diff", 0.4, 0.05, 72),
]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"{c[0]}-r{c[1]}-res{c[2]}-h{c[3]}")
def lattice(request):
    model, radius, res, n = request.param
    return generate_lattice(model, radius, res, n, reverse=True), request.param


def placed_ends(pset: PrimitiveSet) -> np.ndarray:
    """Each primitive's end, started at the origin with its bin's heading, (P, 3)."""
    h = pset.bin_headings[pset.start_bins]
    e = pset.ends
    c, s = np.cos(h), np.sin(h)
    return np.column_stack([c * e[:, 0] - s * e[:, 1], s * e[:, 0] + c * e[:, 1], wrap_angle(h + e[:, 2])])


# --- headings -------------------------------------------------------------------------------


def test_sixteen_headings_are_navs():
    angles = np.arctan2(*lattice_directions(16)[:, ::-1].T) % (2 * math.pi)
    nav2 = [0.0, 0.4636476, 0.7853982, 1.1071487, 1.5707963, 2.0344439, 2.3561945, 2.6779450]
    assert np.allclose(angles[:8], nav2, atol=1e-7)
    assert np.allclose(angles[8:], np.array(nav2) + math.pi, atol=1e-7)
    # and exactly those of nav2's own sample file
    meta = json.loads((DATA / "ackermann_0.5m_5cm.json").read_text())["lattice_metadata"]
    assert np.allclose(angles, meta["heading_angles"], atol=1e-12)


@pytest.mark.parametrize("n", range(4, 73, 4))
def test_headings_are_integer_directions_near_uniform_and_symmetric(n):
    v = lattice_directions(n)
    assert v.shape == (n, 2) and v.dtype == np.int64
    angles = np.arctan2(v[:, 1], v[:, 0]) % (2 * math.pi)
    assert np.all(np.diff(angles) > 0) and angles[0] == 0.0
    width = 2 * math.pi / n
    assert np.all(np.abs(wrap_angle(angles - width * np.arange(n))) <= 0.2 * width + 1e-12)
    quarter = n // 4
    assert np.array_equal(v[quarter:], np.column_stack([-v[:-quarter, 1], v[:-quarter, 0]]))
    if n in (4, 8):
        assert np.abs(v).max() == 1


@pytest.mark.parametrize("n", [0, 2, 3, 10, 18, 76, 360, -8, 16.0, True, "16", None])
def test_unsupported_heading_counts_are_refused(n):
    with pytest.raises(InvalidInputError, match="headings"):
        lattice_directions(n)
    with pytest.raises(InvalidInputError, match="headings"):
        generate_lattice("ackermann", 1.0, 0.05, n)


# --- the lattice promise ------------------------------------------------------------------------


def test_every_primitive_ends_on_a_cell_at_a_set_heading(lattice):
    pset, (_, _, res, n) = lattice
    assert pset.heading_dependent and pset.n_bins == n and pset.resolution == res
    ends = placed_ends(pset)
    cells = ends[:, :2] / res
    assert np.abs(cells - np.round(cells)).max() < 1e-9
    gap = np.abs(wrap_angle(ends[:, 2][:, None] - pset.bin_headings[None, :])).min(axis=1)
    assert gap.max() < 1e-9
    assert np.allclose(pset.bin_headings, wrap_angle(np.arctan2(*lattice_directions(n)[:, ::-1].T)))


def test_arcs_are_no_tighter_than_the_turning_radius(lattice):
    pset, (_, radius, res, _) = lattice
    spacing = min(0.05, res)
    for prim in pset:
        pts = np.vstack([np.zeros((1, 3)), prim.samples])
        gaps = np.diff(pts, axis=0)
        chord = np.hypot(gaps[:, 0], gaps[:, 1])
        dyaw = np.abs(wrap_angle(gaps[:, 2]))
        moving = chord > 1e-12
        if not moving.any():  # a turn in place
            assert prim.kind == "turn_then_straight" and prim.length == 0
            continue
        # dense: at most the spacing and 5 degrees apart
        assert chord.max() <= spacing * (1 + 1e-9) and dyaw.max() <= math.radians(5) + 1e-9
        # curvature |dyaw| / ds, with ds the arc (>= chord): a chord slightly undercounts ds
        assert np.all(dyaw[moving] / chord[moving] <= (1 + 1e-3) / radius), prim.name
        assert not np.any(~moving & (dyaw > 1e-12)), prim.name
        # no slip: a car moves along its heading (forwards or backwards), unless it slides
        if "slide" not in prim.name:
            mid = pts[:-1, 2] + 0.5 * wrap_angle(gaps[:, 2])
            along = np.arctan2(gaps[:, 1], gaps[:, 0]) - mid - (math.pi if prim.direction < 0 else 0.0)
            assert np.abs(wrap_angle(along[moving])).max() < 1e-6, prim.name
        else:
            assert np.abs(prim.samples[:, 2]).max() < 1e-12


def test_turning_radii_agree_with_the_names(lattice):
    pset, (_, radius, _, _) = lattice
    radii = turning_radii(pset)
    for prim, r in zip(pset, radii, strict=True):
        if "spin" in prim.name:
            assert r == 0.0
        elif "straight" in prim.name or "slide" in prim.name:
            assert r == math.inf
        else:
            named = float(prim.name.rsplit("_r", 1)[1])
            assert r >= radius * (1 - 1e-9) and r == pytest.approx(named, rel=1e-3), prim.name


def test_costs_are_driven_lengths(lattice):
    pset, (_, radius, _, _) = lattice
    for prim in pset:
        if "spin" in prim.name:
            assert prim.cost == pytest.approx(radius * abs(prim.turn))
        else:
            # the analytic length, a hair above the sum of the chords between dense samples
            assert prim.length * (1 - 1e-12) <= prim.cost <= prim.length * (1 + 1e-3) + 1e-12


# --- models ---------------------------------------------------------------------------------


def kinds(pset: PrimitiveSet, b: int) -> list[str]:
    return [p.name.split("_", 1)[1] for p in pset.primitives_at(pset.bin_headings[b])]


def test_ackermann_has_no_turns_in_place_and_diff_has_them_to_the_neighbours():
    car = generate_lattice("ackermann", 0.5, 0.05, 16)
    assert not any("spin" in n for n in car.names) and not any(p.kind == "turn_then_straight" for p in car)
    assert (car.directions == 1).all()
    diff = generate_lattice("diff", 0.5, 0.05, 16)
    for b in range(16):
        spins = [p for p in diff.primitives_at(diff.bin_headings[b]) if "spin" in p.name]
        assert sorted(p.name.split("_", 1)[1] for p in spins) == ["spin_left1", "spin_right1"]
        for p in spins:
            target = (b + (1 if p.turn > 0 else -1)) % 16
            assert abs(wrap_angle(diff.bin_headings[b] + p.end[2] - diff.bin_headings[target])) < 1e-12
            assert np.abs(p.samples[:, :2]).max() == 0.0
    # the override, both ways
    assert sum("spin" in n for n in generate_lattice("ackermann", 0.5, 0.05, 8, in_place=True).names) == 16
    assert not any("spin" in n for n in generate_lattice("diff", 0.5, 0.05, 8, in_place=False).names)


def test_omni_slides_sideways_and_diagonally_keeping_its_heading():
    omni = generate_lattice("omni", 0.5, 0.05, 16)
    for b in range(16):
        slides = {
            p.name.split("_", 1)[1]: p for p in omni.primitives_at(omni.bin_headings[b]) if "slide" in p.name
        }
        assert sorted(slides) == ["slide_front_left", "slide_front_right", "slide_left", "slide_right"]
        for name, want in [
            ("slide_left", 90),
            ("slide_right", -90),
            ("slide_front_left", 45),
            ("slide_front_right", -45),
        ]:
            x, y, yaw = slides[name].end
            assert yaw == 0.0 and math.degrees(math.atan2(y, x)) == pytest.approx(want, abs=1e-9)


def test_turn_steps_and_straight_length():
    s = generate_lattice("ackermann", 0.5, 0.05, 16, turn_steps=[1])
    assert kinds(s, 0) == ["straight", "left1_r0.6354", "right1_r0.6354"]
    s = generate_lattice("ackermann", 0.5, 0.05, 16, turn_steps=[1, 2, 3, 4])
    assert s.max_bin_size == 9
    s = generate_lattice("ackermann", 0.5, 0.05, 16, straight_length=1.0)
    straight = s.primitives_at(0.0)[0]
    assert straight.name == "h00_straight" and straight.end.tolist() == pytest.approx([1.0, 0.0, 0.0])
    # heading 1 goes along (2, 1) cells: the least multiple of it at least 1.0 long is 9 of them
    assert s.primitives_at(s.bin_headings[1])[0].length == pytest.approx(9 * math.hypot(0.1, 0.05))


def test_the_one_step_turns_are_those_of_navs_own_file():
    """nav2's generator finds the same shortest arc-and-straight for the neighbouring headings."""
    doc = json.loads((DATA / "ackermann_0.5m_5cm.json").read_text())
    ours = generate_lattice("ackermann", 0.5, 0.05, 16, turn_steps=[1])
    headings = np.array(doc["lattice_metadata"]["heading_angles"])
    for prim in doc["primitives"]:
        i, j = prim["start_angle_index"], prim["end_angle_index"]
        if (j - i) % 16 not in (1, 15):
            continue
        side = "left1" if (j - i) % 16 == 1 else "right1"
        (mine,) = [p for p in ours.primitives_at(headings[i]) if side in p.name]
        x, y, _ = prim["poses"][-1]
        h = headings[i]
        local = [math.cos(h) * x + math.sin(h) * y, -math.sin(h) * x + math.cos(h) * y]
        assert mine.end[:2].tolist() == pytest.approx(local, abs=1e-4)
        assert turning_radii(PrimitiveSet([mine]))[0] == pytest.approx(prim["trajectory_radius"], abs=1e-4)
        assert mine.cost == pytest.approx(prim["trajectory_length"], abs=1e-4)


def test_generation_is_deterministic():
    a = generate_lattice("omni", 0.6, 0.05, 16, reverse=True)
    b = generate_lattice("omni", 0.6, 0.05, 16, reverse=True)
    assert a.names == b.names and np.array_equal(a.samples, b.samples) and np.array_equal(a.costs, b.costs)


# --- reverse --------------------------------------------------------------------------------


@pytest.mark.parametrize("model", ["ackermann", "diff", "omni"])
def test_reverse_mirrors_the_opposite_bins_forward_primitives(model):
    n = 16
    both = generate_lattice(model, 0.5, 0.05, n, reverse=True)
    forward = generate_lattice(model, 0.5, 0.05, n)
    assert set(forward.names) < set(both.names)
    for i in range(n):
        mine = {p.name: p for p in both.primitives_at(both.bin_headings[i])}
        backs = [p for p in mine.values() if p.direction < 0]
        assert backs, f"bin {i} has no reverse primitive"
        assert all("_rev_" in p.name for p in backs)
        assert all(p.direction == 1 for p in mine.values() if "_rev_" not in p.name)
        j = (i + n // 2) % n
        movers = [
            p
            for p in forward.primitives_at(forward.bin_headings[j])
            if p.length > 0 and p.name.split("_", 1)[1] not in ("slide_left", "slide_right")
        ]
        assert len(backs) == len(movers)
        for f in movers:
            label = f.name.split("_", 1)[1]
            label = {"slide_front_left": "slide_back_right", "slide_front_right": "slide_back_left"}.get(
                label, label
            )
            r = mine[f"h{i:02d}_rev_{label}"]
            assert r.cost == f.cost
            want = f.samples.copy()
            want[:, :2] *= -1
            assert np.allclose(r.samples, want, atol=1e-12)


def test_reverse_driving_is_the_same_curve_backwards():
    s = generate_lattice("ackermann", 0.5, 0.05, 16, reverse=True)
    back = next(p for p in s.primitives_at(0.0) if p.name == "h00_rev_left1_r0.6354")
    # heading turns left while the robot backs to its right: curvature -1/R driven in reverse
    arc = MotionPrimitive.arc("a", -1 / 0.6354102, 0.2946, direction=-1)
    assert back.end[2] > 0 and back.end[1] < 0 and back.end[0] < 0 and arc.end[2] > 0


# --- large radii and bad input --------------------------------------------------------------


def test_a_large_turning_radius_finishes():
    s = generate_lattice("ackermann", 50.0, 0.05, 16, reverse=True)
    radii = turning_radii(s)
    arcs = radii[np.isfinite(radii)]
    assert arcs.min() >= 50.0 and arcs.max() < 50.2
    ends = placed_ends(s)
    assert np.abs(ends[:, :2] / 0.05 - np.round(ends[:, :2] / 0.05)).max() < 1e-9


def test_a_turning_radius_too_large_for_the_sample_limits_is_refused_at_once():
    with pytest.raises(InvalidInputError, match=r"turning_radius 5000 at resolution 0.05.*MAX_"):
        generate_lattice("ackermann", 5000.0, 0.05, 16)
    with pytest.raises(InvalidInputError, match=r"turning_radius 1e\+06 is 1e\+09 cells"):
        generate_lattice("ackermann", 1e6, 1e-3, 16)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"model": "car"}, "model must be one of ackermann, diff, omni"),
        ({"model": None}, "model"),
        ({"turning_radius": 0}, "turning_radius must be greater than 0"),
        ({"turning_radius": -1}, "turning_radius must be greater than 0"),
        ({"turning_radius": float("nan")}, "turning_radius must be finite"),
        ({"turning_radius": float("inf")}, "turning_radius must be finite"),
        ({"turning_radius": 1e308}, "turning_radius 1e\\+308 is more than the limit"),
        ({"turning_radius": "wide"}, "turning_radius must be a number"),
        ({"turning_radius": True}, "turning_radius must be a number"),
        ({"resolution": 0}, "resolution must be greater than 0"),
        ({"resolution": float("nan")}, "resolution must be finite"),
        ({"resolution": 1e-9}, "resolution must be from 1e-6 to 1e6"),
        ({"resolution": 1e308}, "resolution"),
        ({"turn_steps": [0]}, "turn_steps must be integers from 1 to 4"),
        ({"turn_steps": [5]}, "turn_steps must be integers from 1 to 4"),
        ({"turn_steps": []}, "turn_steps"),
        ({"turn_steps": [1.5]}, "turn_steps"),
        ({"turn_steps": 3}, "turn_steps must be a list"),
        ({"reverse": 1}, "reverse must be True or False"),
        ({"in_place": "yes"}, "in_place must be True or False"),
        ({"max_length": 0.3}, "max_length 0.3: the shortest lattice turn from heading 0"),
        ({"max_length": -1}, "max_length must be greater than 0"),
        ({"straight_length": float("nan")}, "straight_length must be finite"),
        ({"straight_length": 1.0, "max_length": 0.5}, "max_length 0.5: the straight of heading 0"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, match):
    args = {"model": "ackermann", "turning_radius": 0.5, "resolution": 0.05, "headings": 16, **kwargs}
    with pytest.raises(InvalidInputError, match=match):
        generate_lattice(
            args.pop("model"),
            args.pop("turning_radius"),
            args.pop("resolution"),
            args.pop("headings"),
            **args,
        )


def test_turning_radii_of_built_in_sets():
    assert turning_radii(car_set([(45.0, 1.0)], straight_length=0.785)).tolist() == pytest.approx(
        [math.inf, 1.0, 1.0]
    )
    radii = turning_radii(builtin_set("TURTLE3"))
    assert radii[0] == math.inf and (radii[1:] == 0).all()


# --- files ----------------------------------------------------------------------------------


def same_set(a: PrimitiveSet, b: PrimitiveSet, *, names: bool = True) -> None:
    """Same bins, headings, resolution and end poses (placed at the bins' headings), in order."""
    if names:
        assert b.names == a.names
    assert np.array_equal(b.start_bins, a.start_bins) and b.n_bins == a.n_bins
    assert np.allclose(wrap_angle(b.bin_headings - a.bin_headings), 0.0, atol=1e-9)
    assert np.allclose(placed_ends(b)[:, :2], placed_ends(a)[:, :2], atol=1e-6)
    assert np.allclose(wrap_angle(placed_ends(b)[:, 2] - placed_ends(a)[:, 2]), 0.0, atol=1e-6)
    assert np.array_equal(b.directions, a.directions)
    assert b.resolution == pytest.approx(a.resolution)


@pytest.mark.parametrize("model", ["ackermann", "diff", "omni"])
def test_yaml_round_trip(tmp_path, model):
    pset = generate_lattice(model, 0.5, 0.05, 16, reverse=True)
    save_primitive_set(pset, tmp_path / "set.yaml")
    back = load_primitive_set(tmp_path / "set.yaml")
    same_set(pset, back)
    assert np.allclose(back.costs, pset.costs)
    assert np.allclose(back.samples, pset.samples, atol=1e-12)


@pytest.mark.parametrize("suffix, label", [(".json", "t"), (".mprim", "p")])
@pytest.mark.parametrize("model", ["ackermann", "diff", "omni"])
def test_nav2_and_sbpl_round_trips(tmp_path, model, suffix, label):
    pset = generate_lattice(model, 0.5, 0.05, 16, reverse=True)
    save_primitive_set(pset, tmp_path / f"set{suffix}")
    back = load_primitive_set(tmp_path / f"set{suffix}")
    # Neither format has a name field: the readers name primitives by bin and id, in order.
    same_set(pset, back, names=False)
    assert all(n.startswith(f"h{b}_{label}") for n, b in zip(back.names, back.start_bins, strict=True))
    # a move costs its length in both; turns in place get the format's own cost
    moving = pset.lengths > 0
    if suffix == ".json":
        assert np.allclose(back.costs[moving], pset.costs[moving], atol=1e-5)
