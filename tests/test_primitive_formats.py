"""nav2 lattice JSON and SBPL .mprim files, read and written; the YAML of lattice sets; the
resolution check and rescaling.

The real files are in tests/data/primitives (see tests/data/README.md). Each fact below is
checked against the file's own text, parsed here independently of the readers.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from helpers import DATA
from mprrt.errors import InvalidInputError, PrimitiveError
from mprrt.primitives import (
    MotionPrimitive,
    PrimitiveSet,
    car_set,
    check_resolution,
    load_nav2_lattice,
    load_primitive_set,
    load_sbpl_mprim,
    rescaled,
    resolve_primitive_set,
    save_nav2_lattice,
    save_primitive_set,
    save_sbpl_mprim,
)
from mprrt.primitives.sbpl import SBPL_TURN_COST_RADIUS
from mprrt.se2 import compose, wrap_angle

PRIMS = DATA / "primitives"
ACKERMANN = PRIMS / "ackermann_0.5m_5cm.json"
DIFF = PRIMS / "diff_1m_5cm.json"
PR2 = PRIMS / "pr2.mprim"
UNICYCLE = PRIMS / "unicycle_noturninplace.mprim"


def raw_sbpl(path):
    """The primitives of an SBPL file as dicts, by a parser of its own (uniform files only)."""
    lines = path.read_text().split("\n")
    out, i = [], 3
    while i < len(lines) and lines[i].startswith("primID:"):
        n = int(lines[i + 4].split()[1])
        out.append(
            {
                "id": int(lines[i].split()[1]),
                "start": int(lines[i + 1].split()[1]),
                "end": [int(v) for v in lines[i + 2].split()[1:]],
                "mult": int(lines[i + 3].split()[1]),
                "poses": np.array([[float(v) for v in ln.split()] for ln in lines[i + 5 : i + 5 + n]]),
            }
        )
        i += 5 + n
    return out


def placed_ends(pset):
    """Each primitive's end placed at the origin at its bin's heading, shape (P, 3)."""
    starts = np.zeros((len(pset), 3))
    starts[:, 2] = pset.bin_headings[pset.start_bins]
    return compose(starts, pset.ends)


def assert_same_set(a, b, tol=1e-9):
    assert a.names == b.names
    assert a.start_bins.tolist() == b.start_bins.tolist()
    assert np.allclose(wrap_angle(a.bin_headings - b.bin_headings), 0, atol=tol)
    assert a.resolution == pytest.approx(b.resolution, rel=1e-12)
    assert a.samples.shape == b.samples.shape
    assert np.abs(a.samples - b.samples).max() <= tol
    assert np.allclose(a.costs, b.costs, rtol=1e-12, atol=tol)
    assert a.directions.tolist() == b.directions.tolist()


# --- nav2 --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "path, total, per_bin",
    [
        (ACKERMANN, 72, [5, 4] * 8),
        (DIFF, 88, [7 if b % 4 == 0 else 5 for b in range(16)]),
    ],
)
def test_nav2_files_load_with_their_counts_headings_and_grid(path, total, per_bin):
    doc = json.loads(path.read_text())
    s = load_nav2_lattice(path)
    assert len(s) == total and s.n_bins == 16 and s.heading_dependent
    assert np.diff(s.bin_starts).tolist() == per_bin
    assert s.resolution == 0.05 and s.name == path.stem
    assert np.allclose(wrap_angle(s.bin_headings - doc["lattice_metadata"]["heading_angles"]), 0, atol=1e-15)
    assert (s.directions == 1).all()
    by_name = {f"h{p['start_angle_index']}_t{p['trajectory_id']}": p for p in doc["primitives"]}
    assert sorted(by_name) == sorted(s.names)
    ends = placed_ends(s)
    for row, prim in enumerate(s):
        raw = by_name[prim.name]
        assert s.start_bins[row] == raw["start_angle_index"]
        # The end, placed at its start heading, lands exactly on a cell and on its end heading,
        # within the file's rounding of its last pose.
        cells = ends[row, :2] / 0.05
        assert np.abs(cells - np.round(cells)).max() < 1e-9
        want = doc["lattice_metadata"]["heading_angles"][raw["end_angle_index"]]
        assert abs(wrap_angle(ends[row, 2] - want)) < 1e-12
        assert np.abs(ends[row, :2] - raw["poses"][-1][:2]).max() <= 5e-6 + 1e-12
        # Every pose of the file is a sample of the primitive (the others fill gaps in between).
        h = s.bin_headings[s.start_bins[row]]
        placed = compose(np.array([0.0, 0.0, h]), prim.samples)
        for pose in raw["poses"][:-1]:
            if pose[0] == pose[1] == 0.0 and abs(wrap_angle(pose[2] - h)) < 1e-12:
                continue  # an in-place turn's first pose is the start pose itself
            d = np.abs(placed[:, :2] - pose[:2]).max(axis=1) + np.abs(wrap_angle(placed[:, 2] - pose[2]))
            assert d.min() < 1e-9
        # nav2's trajectory_length is the polyline's length up to the chords' shortfall and rounding.
        full = np.vstack([[0.0, 0.0, 0.0], raw["poses"]])
        polyline = np.hypot(*np.diff(full[:, :2], axis=0).T).sum()
        assert raw["trajectory_length"] == pytest.approx(polyline, rel=1e-3, abs=1e-5)
        assert prim.length == pytest.approx(polyline, abs=1e-5)
        if raw["trajectory_length"] > 0:
            assert prim.cost == raw["trajectory_length"]  # nav2's cost of a move
        assert prim.step <= 0.05 + 1e-12


def test_nav2_in_place_turns_turn_towards_their_end_heading():
    doc = json.loads(DIFF.read_text())
    angles = doc["lattice_metadata"]["heading_angles"]
    s = load_nav2_lattice(DIFF)
    spins = [p for p in s if p.length == 0.0]
    assert len(spins) == 32  # a left and a right turn at each heading
    by_name = {f"h{p['start_angle_index']}_t{p['trajectory_id']}": p for p in doc["primitives"]}
    lefts = 0
    for p in spins:
        raw = by_name[p.name]
        assert raw["left_turn"] is True  # the generator marks every in-place turn a left turn...
        turn = float(wrap_angle(angles[raw["end_angle_index"]] - angles[raw["start_angle_index"]]))
        assert p.end[2] == pytest.approx(turn, abs=1e-12)  # ...but the geometry follows the end heading
        assert np.all(np.sign(wrap_angle(p.samples[:, 2])) == np.sign(turn))
        lefts += turn > 0
        assert p.cost == pytest.approx(5 * 0.05)  # nav2's rotation_penalty, 5 cells
        assert p.direction == 1
    assert lefts == 16
    cheap = load_nav2_lattice(DIFF, rotation_penalty=2.0)
    assert {round(p.cost, 12) for p in cheap if p.length == 0} == {0.1}


@pytest.mark.parametrize("path", [ACKERMANN, DIFF])
def test_nav2_round_trip(tmp_path, path):
    s = load_nav2_lattice(path)
    out = tmp_path / "again.json"
    save_nav2_lattice(s, out)
    doc = json.loads(out.read_text())
    meta, orig = doc["lattice_metadata"], json.loads(path.read_text())["lattice_metadata"]
    assert meta["num_of_headings"] == 16 and meta["number_of_trajectories"] == len(s)
    assert meta["grid_resolution"] == 0.05 and meta["motion_model"] == orig["motion_model"]
    assert np.allclose(meta["heading_angles"], orig["heading_angles"], atol=1e-15)
    old = {
        (p["start_angle_index"], p["trajectory_id"]): p for p in json.loads(path.read_text())["primitives"]
    }
    for p in doc["primitives"]:
        assert all(0 <= pose[2] < 2 * math.pi for pose in p["poses"])
        was = old[p["start_angle_index"], p["trajectory_id"]]
        assert p["end_angle_index"] == was["end_angle_index"]
        assert p["trajectory_length"] == was["trajectory_length"]
        assert np.allclose(p["poses"][-1], was["poses"][-1], atol=1e-5)
        assert p["arc_length"] + p["straight_length"] == pytest.approx(
            0.0 if was["trajectory_length"] == 0 else was["trajectory_length"], abs=3e-4
        )
    assert_same_set(load_nav2_lattice(out), s)


def test_nav2_writes_reverse_primitives_that_read_back_as_reverse(tmp_path):
    s = PrimitiveSet(
        [MotionPrimitive.arc(f"{d}{b}", 0.0, 0.1, direction=d) for b in range(4) for d in (1, -1)],
        headings=[0, math.pi / 2, math.pi, -math.pi / 2],
        start_bins=[b for b in range(4) for _ in (1, -1)],
        resolution=0.05,
    )
    save_nav2_lattice(s, tmp_path / "rev.json")
    back = load_nav2_lattice(tmp_path / "rev.json")
    assert back.directions.tolist() == s.directions.tolist()
    assert np.allclose(back.ends, s.ends, atol=1e-12)
    assert json.loads((tmp_path / "rev.json").read_text())["lattice_metadata"]["motion_model"] == "ackermann"


# --- SBPL --------------------------------------------------------------------------------------


@pytest.mark.parametrize("path, per_angle", [(PR2, 7), (UNICYCLE, 5)])
def test_sbpl_files_load_with_their_counts_ends_and_costs(path, per_angle):
    raw = raw_sbpl(path)
    assert len(raw) == 16 * per_angle
    s = load_sbpl_mprim(path)
    assert len(s) == 16 * per_angle and s.n_bins == 16
    assert np.diff(s.bin_starts).tolist() == [per_angle] * 16
    assert s.resolution == 0.025
    assert np.allclose(wrap_angle(s.bin_headings - 2 * np.pi * np.arange(16) / 16), 0, atol=1e-15)
    ends = placed_ends(s)
    short = []
    for row, (prim, r) in enumerate(zip(s, raw, strict=True)):
        assert prim.name == f"h{r['start']}_p{r['id']}" and s.start_bins[row] == r["start"]
        dx, dy, theta = r["end"]
        # On endpose_c exactly, and the file's last pose on it within its 4 decimals...
        assert np.allclose(ends[row, :2], [dx * 0.025, dy * 0.025], atol=1e-15)
        assert abs(wrap_angle(ends[row, 2] - 2 * np.pi * theta / 16)) < 1e-12
        assert np.abs(r["poses"][-1, :2] - [dx * 0.025, dy * 0.025]).max() <= 5e-5
        gap = abs(wrap_angle(r["poses"][-1, 2] - 2 * np.pi * theta / 16))
        if gap > 1e-4:  # ...but for genmprim.m's turns from odd angles, which end 6.9 deg short
            short.append(prim.name)
            assert math.degrees(gap) == pytest.approx(6.875, abs=0.01)
        # The first pose is the start pose.
        assert np.allclose(r["poses"][0], [0, 0, 2 * np.pi * r["start"] / 16], atol=1e-4)
        # Backwards along the start heading is reverse (pr2's, with multiplier 5).
        h = 2 * np.pi * r["start"] / 16
        assert prim.direction == (-1 if dx * math.cos(h) + dy * math.sin(h) < 0 else 1)
        # Cost: SBPL's max(length, r * turn) times additionalactioncostmult.
        turn = abs(wrap_angle(2 * np.pi * (theta - r["start"]) / 16))
        assert prim.cost == pytest.approx(
            r["mult"] * max(prim.length, SBPL_TURN_COST_RADIUS * turn), rel=1e-12
        )
        if prim.length > 0:
            assert prim.cost == pytest.approx(r["mult"] * prim.length, rel=1e-12)
            polyline = np.hypot(*np.diff(r["poses"][:, :2], axis=0).T).sum()
            assert prim.length == pytest.approx(polyline, abs=1e-4)
        else:
            assert prim.cost == pytest.approx(r["mult"] * SBPL_TURN_COST_RADIUS * math.pi / 8)
            assert np.sign(prim.end[2]) == np.sign(wrap_angle(2 * np.pi * (theta - r["start"]) / 16))
    assert short == [f"h{a}_p3" for a in range(1, 16, 2)]
    if path == PR2:
        assert [r["mult"] for row, r in enumerate(raw) if s.directions[row] == -1] == [5] * 16
        assert sum(p.length == 0 for p in s) == 32
    else:
        assert not any(p.length == 0 for p in s)


@pytest.mark.parametrize("path", [PR2, UNICYCLE])
def test_sbpl_round_trip(tmp_path, path):
    s = load_sbpl_mprim(path)
    out = tmp_path / "again.mprim"
    save_sbpl_mprim(s, out)
    text = out.read_text()
    assert text.startswith("resolution_m: 0.025\nnumberofangles: 16\ntotalnumberofprimitives: ")
    written = raw_sbpl(out)
    assert [(r["id"], r["start"], r["end"], r["mult"]) for r in written] == [
        (r["id"], r["start"], [*r["end"][:2], r["end"][2] % 16], r["mult"]) for r in raw_sbpl(path)
    ]
    assert_same_set(load_sbpl_mprim(out), s)


def test_sbpl_writes_listed_angles_for_uneven_headings(tmp_path):
    nav2 = load_nav2_lattice(ACKERMANN)
    # SBPL needs as many primitives at every angle: keep four of each bin.
    keep = [row for b in range(16) for row in range(nav2.bin_starts[b], nav2.bin_starts[b] + 4)]
    s = PrimitiveSet(
        [nav2[r] for r in keep],
        "four",
        headings=nav2.bin_headings.tolist(),
        start_bins=[int(nav2.start_bins[r]) for r in keep],
        resolution=0.05,
    )
    save_sbpl_mprim(s, tmp_path / "four.mprim")
    lines = (tmp_path / "four.mprim").read_text().split("\n")
    assert lines[0] == "resolution_m: 0.05" and lines[1].startswith("min_turning_radius_m: ")
    assert (
        lines[2] == "numberofangles: 16"
        and lines[3] == "angle:0 0.0"
        and lines[4].startswith("angle:1 0.4636")
    )
    assert "turning_radius:" in lines[24]
    back = load_sbpl_mprim(tmp_path / "four.mprim")
    assert np.allclose(back.ends, s.ends, atol=1e-12) and np.allclose(back.samples, s.samples, atol=1e-12)
    assert back.start_bins.tolist() == s.start_bins.tolist()
    assert np.allclose(wrap_angle(back.bin_headings - s.bin_headings), 0, atol=1e-15)
    assert back.names == [f"h{b}_p{k}" for b in range(16) for k in range(4)]
    # nav2's costs are not SBPL's: each becomes the nearest whole multiple of SBPL's base cost.
    assert np.allclose(back.costs, back.lengths, rtol=1e-12)


def test_sbpl_refuses_sets_it_cannot_hold(tmp_path):
    with pytest.raises(PrimitiveError, match=r"heading bin 1 has 4 primitives but bin 0 has 5: SBPL needs"):
        save_sbpl_mprim(load_nav2_lattice(ACKERMANN), tmp_path / "x.mprim")
    with pytest.raises(PrimitiveError, match=r"'CAR1' is not a lattice set \(it has no headings\)"):
        save_sbpl_mprim(resolve_primitive_set("CAR1"), tmp_path / "x.mprim")
    assert not (tmp_path / "x.mprim").exists()


# --- YAML, dispatch, interchange ----------------------------------------------------------------


@pytest.mark.parametrize("path", [DIFF, PR2])
def test_yaml_round_trip_of_lattice_sets(tmp_path, path):
    s = load_primitive_set(path)
    save_primitive_set(s, tmp_path / "set.yaml")
    text = (tmp_path / "set.yaml").read_text()
    assert "headings:" in text and "resolution:" in text and "start_bin:" in text
    assert_same_set(load_primitive_set(tmp_path / "set.yaml"), s, tol=0.0)


def test_yaml_lattice_of_analytic_primitives(tmp_path):
    text = """
name: arrows
headings: [0.0, 1.5707963267948966, 3.141592653589793, -1.5707963267948966]
resolution: 0.5
primitives:
  - {name: e, kind: arc, curvature: 0.0, length: 1.0, start_bin: 0}
  - {name: n, kind: arc, curvature: 0.0, length: 1.0, start_bin: 1}
  - {name: w, kind: arc, curvature: 0.0, length: 1.0, start_bin: 2}
  - {name: s, kind: arc, curvature: 0.0, length: 1.0, start_bin: 3}
  - {name: left, kind: arc, radius: 0.5, angle_deg: 90, start_bin: 0}
"""
    (tmp_path / "a.yaml").write_text(text)
    s = load_primitive_set(tmp_path / "a.yaml")
    assert s.heading_dependent and s.resolution == 0.5 and np.diff(s.bin_starts).tolist() == [2, 1, 1, 1]
    save_primitive_set(s, tmp_path / "b.yaml")
    assert_same_set(load_primitive_set(tmp_path / "b.yaml"), s, tol=0.0)
    # ... and as a nav2 file: the arcs come back sampled, on the same motion.
    save_primitive_set(s, tmp_path / "a.json")
    nav2 = load_primitive_set(tmp_path / "a.json")
    assert nav2.names == ["h0_t0", "h0_t1", "h1_t2", "h2_t3", "h3_t4"]
    assert np.allclose(nav2.ends, s.ends, atol=1e-12) and np.allclose(nav2.costs, s.costs)
    doc = json.loads((tmp_path / "a.json").read_text())
    assert doc["lattice_metadata"]["turning_radius"] == pytest.approx(0.5, rel=1e-3)
    assert doc["primitives"][1]["left_turn"] is True and doc["primitives"][1]["end_angle_index"] == 1


def test_fixed_yaml_sets_stay_as_they_were(tmp_path):
    s = car_set([(45.0, 1.0)], straight_length=0.785)
    save_primitive_set(s, tmp_path / "car.yaml")
    text = (tmp_path / "car.yaml").read_text()
    assert "headings" not in text and "start_bin" not in text and "resolution" not in text
    assert not load_primitive_set(tmp_path / "car.yaml").heading_dependent


def test_nav2_to_yaml_to_nav2(tmp_path):
    s = load_primitive_set(ACKERMANN)
    save_primitive_set(s, tmp_path / "a.yaml")
    save_primitive_set(load_primitive_set(tmp_path / "a.yaml"), tmp_path / "a.json")
    assert_same_set(load_primitive_set(tmp_path / "a.json"), s)


def test_files_are_chosen_by_extension(tmp_path):
    assert resolve_primitive_set(str(DIFF)).name == "diff_1m_5cm"
    assert len(resolve_primitive_set(PR2)) == 112
    (tmp_path / "U.MPRIM").write_bytes(UNICYCLE.read_bytes())
    assert len(load_primitive_set(tmp_path / "U.MPRIM")) == 80
    save_primitive_set(load_primitive_set(tmp_path / "U.MPRIM"), tmp_path / "U.JSON")
    assert len(resolve_primitive_set(str(tmp_path / "U.JSON"))) == 80


def test_writers_refuse_sets_that_are_no_lattice(tmp_path):
    fixed = resolve_primitive_set("TURTLE1")
    for name in ("x.json", "x.mprim"):
        with pytest.raises(PrimitiveError, match="is not a lattice set"):
            save_primitive_set(fixed, tmp_path / name)
    unaligned = PrimitiveSet(
        [MotionPrimitive.arc("e", 0.0, 0.07)], headings=[0.0], start_bins=[0], resolution=0.05
    )
    with pytest.raises(PrimitiveError, match=r"'e' ends at \(0.07, 0\), not on a cell of the set's 0.05"):
        save_nav2_lattice(unaligned, tmp_path / "x.json")
    skewed = PrimitiveSet(
        [MotionPrimitive.arc("l", 2.0, 0.3)], headings=[0.0], start_bins=[0], resolution=0.05
    )
    with pytest.raises(PrimitiveError, match=r"'l' ends at .* not on a cell"):
        save_sbpl_mprim(skewed, tmp_path / "x.mprim")
    curved = PrimitiveSet(
        [MotionPrimitive.sampled("c", [[0.05, 0.0, 0.3]])], headings=[0.0], start_bins=[0], resolution=0.05
    )
    with pytest.raises(PrimitiveError, match=r"'c' ends at heading 17.1887 deg, none of the set's headings"):
        save_nav2_lattice(curved, tmp_path / "x.json")
    assert list(tmp_path.iterdir()) == []


# --- the resolution check and rescaling ----------------------------------------------------------


def test_check_resolution_names_the_file_and_both_resolutions():
    s = load_nav2_lattice(ACKERMANN)
    check_resolution(s, 0.05)
    check_resolution(s, 0.05 * (1 + 1e-9))
    with pytest.raises(PrimitiveError) as err:
        check_resolution(s, 0.025, source="ackermann_0.5m_5cm.json")
    assert str(err.value) == (
        "primitives ackermann_0.5m_5cm.json: lattice resolution 0.05 m does not match the map's "
        "0.025 m; pass --rescale-primitives to scale the set"
    )
    check_resolution(resolve_primitive_set("CAR1"), 0.025)  # not a lattice: nothing to check
    for bad in (0.0, -1.0, float("nan"), "x"):
        with pytest.raises(InvalidInputError, match="map resolution"):
            check_resolution(s, bad)


def test_rescaled_scales_positions_lengths_and_costs():
    s = load_sbpl_mprim(PR2)
    big = rescaled(s, 0.05)
    check_resolution(big, 0.05)
    assert big.names == s.names and big.start_bins.tolist() == s.start_bins.tolist()
    assert np.allclose(big.ends[:, :2], 2 * s.ends[:, :2], atol=1e-15)
    assert np.allclose(big.ends[:, 2], s.ends[:, 2], atol=0)
    assert np.allclose(big.lengths, 2 * s.lengths) and np.allclose(big.costs, 2 * s.costs)
    cells = placed_ends(big)[:, :2] / 0.05
    assert np.abs(cells - np.round(cells)).max() < 1e-9
    back = rescaled(big, 0.025)
    assert np.allclose(back.ends, s.ends, atol=1e-15) and np.allclose(back.costs, s.costs)
    # Analytic primitives stay analytic.
    arrows = PrimitiveSet(
        [MotionPrimitive.arc("l", 2.0, math.pi / 4), MotionPrimitive.turn_then_straight("t", 1.0, 0.5)],
        headings=[0.0],
        start_bins=[0, 0],
        resolution=0.5,
    )
    half = rescaled(arrows, 0.25)
    assert [p.kind for p in half] == ["arc", "turn_then_straight"]
    assert half[0].curvature == 4.0 and half[1].turn == 1.0
    assert np.allclose(half.ends[:, :2], arrows.ends[:, :2] / 2) and np.allclose(half.costs, arrows.costs / 2)
    with pytest.raises(PrimitiveError, match="has no resolution"):
        rescaled(resolve_primitive_set("CAR1"), 0.05)
    with pytest.raises(PrimitiveError, match="resolution must be from 1e-6 to 1e6"):
        rescaled(s, 0.0)


# --- bad input ----------------------------------------------------------------------------------


def _nav2(edit):
    doc = json.loads(ACKERMANN.read_text())
    edit(doc)
    return json.dumps(doc)


def _drop_heading_3(doc):
    doc["primitives"] = [p for p in doc["primitives"] if p["start_angle_index"] != 3]
    doc["lattice_metadata"]["number_of_trajectories"] = len(doc["primitives"])


def _set(path, value):
    def edit(doc):
        target = doc
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value

    return edit


def _delete(path):
    def edit(doc):
        target = doc
        for key in path[:-1]:
            target = target[key]
        del target[path[-1]]

    return edit


NAV2_BAD = [
    (_set(["lattice_metadata", "num_of_headings"], 15), r"num_of_headings is 15 but heading_angles lists 16"),
    (_set(["lattice_metadata", "number_of_trajectories"], 73), r"number_of_trajectories is 73 but the file lists 72"),
    (_set(["lattice_metadata", "number_of_trajectories"], 1e308), r"field 'number_of_trajectories' must be from 0 to 4294967295, got 1e\+308"),
    (_set(["lattice_metadata", "num_of_headings"], 16.5), r"field 'num_of_headings' must be an integer, got 16.5"),
    (_set(["primitives", 0, "start_angle_index"], 16), r"primitives\[0\] \(trajectory_id 0\): field 'start_angle_index' must be from 0 to 15, got 16"),
    (_set(["primitives", 5, "end_angle_index"], -1), r"primitives\[5\] \(trajectory_id 5\): field 'end_angle_index' must be from 0 to 15"),
    (_set(["primitives", 2, "poses", 2], [0.16, 0.0, 0.0]), r"primitives\[2\] \(trajectory_id 2\): the last pose \(0.16, 0\) is not on a cell of the 0.05 grid"),
    (_set(["primitives", 2, "poses", 2], [0.15, 0.0, 0.1]), r"primitives\[2\] .*the last pose's yaw 0.1 is not heading_angles\[0\] = 0"),
    (_set(["primitives", 2, "poses", 1, 0], 1e308), r"primitives\[2\] \(trajectory_id 2\): poses\[1\] x must be at least -1e\+09 and at most 1e\+09, got 1e\+308"),
    (_set(["primitives", 2, "poses"], []), r"primitives\[2\] \(trajectory_id 2\): field 'poses' is empty"),
    (_set(["primitives", 2, "poses", 1], [-0.02, 0.0, 0.0]), r"primitives\[2\] \(trajectory_id 2\): its poses drive forwards \(pose 0\) and backwards \(pose 1\)"),
    (_set(["primitives", 2, "poses"], [[0.0, 0.0, 0.0]]), r"primitives\[2\] \(trajectory_id 2\): field 'poses' never leaves the start pose"),
    (_set(["primitives", 2, "poses", 0], [0.05, 0.0]), r"primitives\[2\] \(trajectory_id 2\): poses\[0\] must be \[x, y, yaw\]"),
    (_set(["primitives", 2, "poses", 0], [0.05, True, 0.0]), r"poses\[0\] y must be a number, got True"),
    (_set(["primitives", 2, "left_turn"], "yes"), r"primitives\[2\] \(trajectory_id 2\): field 'left_turn' must be true or false"),
    (_set(["primitives", 2, "trajectory_id"], True), r"primitives\[2\]: field 'trajectory_id' must be an integer, got True"),
    (_set(["primitives", 2, "trajectory_length"], -1), r"field 'trajectory_length' must be at least 0"),
    (_set(["lattice_metadata", "grid_resolution"], 0), r"lattice_metadata: field 'grid_resolution' must be at least 1e-06"),
    (_set(["lattice_metadata", "heading_angles", 3], "north"), r"lattice_metadata: heading_angles\[3\] must be a number"),
    (_set(["lattice_metadata", "heading_angles", 3], 7.0), r"heading_angles\[3\] must be at least -6.28319 and at most 6.28319, got 7"),
    (_set(["lattice_metadata", "motion_model"], 3), r"field 'motion_model' must be a string"),
    (_delete(["lattice_metadata", "grid_resolution"]), r"lattice_metadata: missing field 'grid_resolution'"),
    (_delete(["primitives", 7, "poses"]), r"primitives\[7\]: missing field 'poses'"),
    (_delete(["lattice_metadata"]), r"field 'lattice_metadata' must be an object, got None"),
    (_set(["primitives"], []), r"field 'primitives' is empty"),
    (_set(["primitives"], {"a": 1}), r"field 'primitives' must be a list"),
    (_set(["primitives", 3], [1, 2]), r"primitives\[3\]: expected an object"),
    (_drop_heading_3, r"no primitive starts at heading 3 \(63.4349 deg\): every heading needs at least one"),
    (lambda d: d["primitives"].insert(0, d["primitives"].pop(10)), r"primitives\[1\]: start_angle_index 0 after 2: nav2 needs the primitives listed by start heading"),
    (lambda d: d["primitives"][1].update(trajectory_id=0), r"primitives\[1\]: trajectory_id and start_angle_index repeat those of primitives\[0\]"),
]  # fmt: skip


@pytest.mark.parametrize("edit, match", NAV2_BAD)
def test_bad_nav2_files_name_the_file_and_the_field(tmp_path, edit, match):
    path = tmp_path / "bad.json"
    path.write_text(_nav2(edit))
    with pytest.raises(
        PrimitiveError, match=r"^" + re.escape(str(path)) + r": (lattice_metadata: )?.*" + match
    ):
        load_nav2_lattice(path)


NAV2_BAD_TEXT = [
    (lambda t: t.replace("0.04981", "NaN", 1), r"not valid JSON \(NaN is not a JSON number\)"),
    (lambda t: t.replace("0.04981", "1e400", 1), r"not valid JSON \(number 1e400 is out of the float range\)"),
    (lambda t: t.replace("0.04981", "9" * 500, 1), r"not valid JSON \(integer 9999"),
    (lambda t: t[: len(t) // 2], r"not valid JSON \(.* at line \d+\)"),
    (lambda t: t.replace('"version": 1.0,', '"version": 1.0, "version": 2.0,', 1), r"not valid JSON \(duplicate key 'version'\)"),
    (lambda t: "[" * 100_000 + "]" * 100_000, r"nested deeper than 100 levels"),
    (lambda t: "[" * 150 + "]" * 150, r"nested deeper than 100 levels"),
    (lambda t: "[1, 2]", r"expected a JSON object with lattice_metadata and primitives"),
    (lambda t: "", r"not valid JSON"),
]  # fmt: skip


@pytest.mark.parametrize("edit, match", NAV2_BAD_TEXT)
def test_malformed_nav2_json(tmp_path, edit, match):
    path = tmp_path / "bad.json"
    path.write_text(edit(ACKERMANN.read_text()))
    with pytest.raises(PrimitiveError, match=r"^" + re.escape(str(path)) + ": " + match):
        load_nav2_lattice(path)


def _sbpl_drop_last_of_angle_0(t):
    # Remove primitive 6 of angle 0 (its 12 lines) and fix the total, so only the counts disagree.
    lines = t.split("\n")
    i = lines.index("primID: 6")
    n = int(lines[i + 4].split()[1])
    del lines[i : i + 5 + n]
    return "\n".join(lines).replace("totalnumberofprimitives: 112", "totalnumberofprimitives: 111")


SBPL_BAD = [
    (lambda t: t.replace("numberofangles: 16", "numberofangles: 8"), r"line 109: primitive 8 of 112 \(primID 0, startangle_c 1\): the first intermediate pose \(0, 0, 0.3927\) is not the start pose \(0, 0, 0.785398\)"),
    (lambda t: t.replace("numberofangles: 16", "numberofangles: 32"), r"line 49: primitive 4 of 112 \(primID 3, startangle_c 0\): the last intermediate pose \(0.2, 0.025, 0.3927\) is at cell 8 1 2, not endpose_c 8 1 1"),
    (lambda t: t.replace("numberofangles: 16", "numberofangles: 400"), r"line 2: numberofangles must be from 1 to 360, got 400"),
    (lambda t: t.replace("endpose_c: 8 0 0", "endpose_c: 9 0 0", 1), r"line 19: primitive 2 of 112 \(primID 1, startangle_c 0\): the last intermediate pose \(0.2, 0, 0\) is at cell 8 0 0, not endpose_c 9 0 0"),
    (lambda t: t.replace("endpose_c: 8 0 0", "endpose_c: 8 0 1", 1), r"line 19: .*is at cell 8 0 0, not endpose_c 8 0 1"),
    (_sbpl_drop_last_of_angle_0, r"startangle_c 1 has 7 primitives but startangle_c 0 has 6: SBPL needs the same number at every start angle"),
    (lambda t: t.replace("totalnumberofprimitives: 112", "totalnumberofprimitives: 111"), r"line \d+: 'primID:' after the last of the 111 primitives that totalnumberofprimitives declares"),
    (lambda t: t.replace("totalnumberofprimitives: 112", "totalnumberofprimitives: 113"), r"the file ends where 'primID:' was expected \(truncated\?\)"),
    (lambda t: t.replace("0.0056 0.0000 0.0000", "nan 0.0000 0.0000", 1), r"line 11: primitive 1 of 112 \(primID 0, startangle_c 0\): intermediate pose 2 x must be a finite number, got 'nan'"),
    (lambda t: t.replace("0.0056 0.0000 0.0000", "0.0056 inf 0.0000", 1), r"line 11: .* intermediate pose 2 y must be a finite number, got 'inf'"),
    (lambda t: t.replace("0.0056 0.0000 0.0000", "1e308 0.0000 0.0000", 1), r"line 11: primitive 1 of 112 .*: intermediate pose 2: x 1e\+308 is beyond \+-1e\+09"),
    (lambda t: t.replace("0.0056 0.0000 0.0000", "1e999 0.0000 0.0000", 1), r"line 11: .* intermediate pose 2 x must be a finite number, got '1e999'"),
    (lambda t: t.replace("additionalactioncostmult: 1\n", "", 1), r"line 7: expected 'additionalactioncostmult:', got 'intermediateposes:'"),
    (lambda t: t.replace("additionalactioncostmult: 1", "additionalactioncostmult: 0", 1), r"line 7: additionalactioncostmult must be from 1 to 1000000000, got 0"),
    (lambda t: t.replace("intermediateposes: 10", "intermediateposes: 999999999999", 1), r"line 8: intermediateposes must be from 1 to 100001, got 999999999999"),
    (lambda t: t.replace("intermediateposes: 10", "intermediateposes: 99999999999999999999999", 1), r"line 8: intermediateposes must be an integer, got '9999"),
    (lambda t: t.replace("intermediateposes: 10", "intermediateposes: 11", 1), r"line 19: primitive 1 of 112 .*intermediate pose 10 x must be a finite number, got 'primID:'"),
    (lambda t: t[: len(t) // 2], r"the file ends where .* was expected \(truncated\?\)"),
    (lambda t: t.replace("resolution_m: 0.025000", "resolution_m: 0", 1), r"line 1: resolution_m must be from 1e-6 to 1e6, got 0"),
    (lambda t: t.replace("resolution_m: 0.025000", "resolution_m: 0.05", 1), r"line 19: primitive 2 of 112 .*\(0.2, 0, 0\) is at cell 4 0 0, not endpose_c 8 0 0"),
    (lambda t: t.replace("resolution_m:", "resolution:", 1), r"line 1: expected 'resolution_m:', got 'resolution:'"),
    (lambda t: t.replace("startangle_c: 0\n", "startangle_c: 0.5\n", 1), r"line 5: startangle_c must be an integer, got '0.5'"),
    (lambda t: t.replace("primID: 1\n", "primID: 0\n", 1), r"line 19: primID 0 appears twice at startangle_c 0 \(first at line 4\)"),
    (lambda t: t.replace("0.0000 0.0000 0.0000\n0.0028", "0.0100 0.0000 0.0000\n0.0028", 1), r"line 4: primitive 1 of 112 .*: the first intermediate pose \(0.01, 0, 0\) is not the start pose \(0, 0, 0\) of startangle_c 0"),
    (lambda t: t.replace("0.0000 0.0000 0.3927\n0.0056", "0.0000 0.0000 0.7854\n0.0056", 1), r"line 109: .*: the first intermediate pose \(0, 0, 0.7854\) is not the start pose \(0, 0, 0.392699\) of startangle_c 1"),
    (lambda t: t + "junk\n", r"line 1684: 'junk' after the last of the 112 primitives"),
    (lambda t: t.replace("0.1111 0.0000 0.0000", "0.0300 0.0000 0.0000", 1), r"line 19: primitive 2 of 112 \(primID 1, startangle_c 0\): its poses drive forwards \(pose 0\) and backwards \(pose 4\)"),
    (lambda t: "", r"the file ends where 'resolution_m:' was expected"),
    (lambda t: t.replace("numberofangles: 16", "min_turning_radius_m: 1.0\nnumberofangles: 16"), r"line 4: expected 'angle:0', got 'totalnumberofprimitives:'"),
]  # fmt: skip


@pytest.mark.parametrize("edit, match", SBPL_BAD)
def test_bad_sbpl_files_name_the_file_line_and_field(tmp_path, edit, match):
    path = tmp_path / "bad.mprim"
    path.write_text(edit(PR2.read_text()))
    with pytest.raises(PrimitiveError, match=r"^" + re.escape(str(path)) + ": " + match):
        load_sbpl_mprim(path)


def test_listed_angles_must_ascend(tmp_path):
    text = "resolution_m: 0.1\nmin_turning_radius_m: 0.5\nnumberofangles: 2\nangle:0 1.0\nangle:1 0.5\n"
    (tmp_path / "a.mprim").write_text(text)
    with pytest.raises(
        PrimitiveError, match=r"line 5: angle:1 is 0.5: SBPL needs the angles ascending in \[0, 2 pi\)"
    ):
        load_sbpl_mprim(tmp_path / "a.mprim")


@pytest.mark.parametrize("suffix", [".json", ".mprim"])
def test_random_bytes_huge_files_and_missing_files(tmp_path, suffix):
    rng = np.random.default_rng(7)
    path = tmp_path / f"noise{suffix}"
    path.write_bytes(rng.integers(0, 256, 4000, dtype=np.uint8).tobytes())
    with pytest.raises(
        PrimitiveError, match=r"^" + re.escape(str(path)) + r": .* is not UTF-8 text \(byte 0x"
    ):
        load_primitive_set(path)
    path.write_bytes(b" " * (16 * 2**20 + 1))
    with pytest.raises(PrimitiveError, match="is larger than the limit of 16777216 bytes"):
        load_primitive_set(path)
    with pytest.raises(PrimitiveError, match=r"missing.* cannot read .* \(No such file or directory\)"):
        load_primitive_set(tmp_path / f"missing{suffix}")
    with pytest.raises(PrimitiveError, match="must be a file path"):
        (load_nav2_lattice if suffix == ".json" else load_sbpl_mprim)(3)


YAML_BAD = [
    ("headings: [0.0]\nprimitives:\n  - {name: a, kind: arc, curvature: 0, length: 1}\n", r"primitives\[0\]: missing field 'start_bin' \(the set has headings\)"),
    ("primitives:\n  - {name: a, kind: arc, curvature: 0, length: 1, start_bin: 0}\n", r"primitives\[0\]: field 'start_bin' needs the set's 'headings' list"),
    ("headings: [0.0]\nprimitives:\n  - {name: a, kind: arc, curvature: 0, length: 1, start_bin: 1}\n", r"primitives\[0\]: field 'start_bin' must be an index into headings, 0 to 0, got 1"),
    ("headings: [0.0]\nprimitives:\n  - {name: a, kind: arc, curvature: 0, length: 1, start_bin: true}\n", r"field 'start_bin' must be an index into headings, 0 to 0, got True"),
    ("headings: 0.0\nprimitives:\n  - {name: a, kind: arc, curvature: 0, length: 1, start_bin: 0}\n", r"field 'headings' must be a list of 1 to 360 angles"),
    ("headings: [.nan]\nprimitives:\n  - {name: a, kind: arc, curvature: 0, length: 1, start_bin: 0}\n", r"headings\[0\] must be finite"),
    ("headings: [0.0, 1.0]\nprimitives:\n  - {name: a, kind: arc, curvature: 0, length: 1, start_bin: 0}\n", r"heading bin 1 \(57.2958 deg\) has no primitives"),
    ("resolution: -1\nprimitives:\n  - {name: a, kind: arc, curvature: 0, length: 1}\n", r"resolution must be from 1e-6 to 1e6, got -1"),
    ("resolution: 1e308\nprimitives:\n  - {name: a, kind: arc, curvature: 0, length: 1}\n", r"resolution must be from 1e-6 to 1e6, got 1e\+308"),
]  # fmt: skip


@pytest.mark.parametrize("text, match", YAML_BAD)
def test_bad_lattice_yaml(tmp_path, text, match):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(PrimitiveError, match=r"^" + re.escape(str(path)) + ": .*" + match):
        load_primitive_set(path)
