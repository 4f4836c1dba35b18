"""Planner options are declared once (:mod:`mprrt.planning.options`): one bad value reads the
same from the API, the command line and a bench config, which adds the file and the place."""

import dataclasses
import math

import pytest
import yaml

import mprrt
from mprrt.bench.config import ConfigError, config_from_dict
from mprrt.cli import main
from mprrt.planning import REGISTRY, make_planner
from mprrt.planning.options import (
    Boolean,
    Choice,
    Integer,
    Interval,
    NoneOr,
    OptionError,
    check_value,
    constraint_of,
    describe,
    parse_text,
)

# (planner, option, the API's value, the config's YAML, the command line's text or None, message)
ROWS = [
    ("sst", "delta_s", -1, "-1", "-1",
     "sst option delta_s (witness radius) must be a finite number greater than 0, got -1"),
    ("sst", "delta_s", math.nan, ".nan", "nan",
     "sst option delta_s (witness radius) must be a finite number greater than 0, got nan"),
    ("sst", "delta_bn", math.inf, ".inf", "inf",
     "sst option delta_bn (best-near radius) must be a finite number greater than 0, got inf"),
    ("sst", "delta_s", "fast", "fast", "fast",
     "sst option delta_s (witness radius) must be a finite number greater than 0, got 'fast'"),
    ("sst", "shrink", 1.0, "1.0", "1",
     "sst option shrink (shrink factor) must be a finite number in (0, 1), got 1"),
    ("rrt", "goal_bias", 1e308, "1.0e+308", "1e308",
     "rrt option goal_bias (goal bias) must be a finite number in [0, 1), got 1e+308"),
    ("rrt", "heading_weight", True, "true", None,
     "rrt option heading_weight (heading weight) must be a finite number of at least 0, got True"),
    ("ao-rrt", "cost_weight", -0.5, "-0.5", "-0.5",
     "ao-rrt option cost_weight (cost weight) must be a finite number of at least 0, got -0.5"),
    ("ao-rrt", "lattice_seed", "no", "'no'", None,
     "ao-rrt option lattice_seed (lattice seed) must be true or false, got 'no'"),
    ("rrt", "no_repeat", 1, "1", None, "rrt option no_repeat must be true or false, got 1"),
    ("lattice", "heading_bins", 2.5, "2.5", "2.5",
     "lattice option heading_bins (heading bins) must be an integer of at least 1, got 2.5"),
    ("lattice", "heading_bins", False, "false", None,
     "lattice option heading_bins (heading bins) must be an integer of at least 1, got False"),
    ("lattice", "heading_bins", 1e308, "1.0e+308", "1e308",
     "lattice option heading_bins (heading bins) must be an integer of at least 1, got 1e+308"),
    ("lattice", "epsilon", 0.5, "0.5", "0.5", "lattice option epsilon must be a finite number of at least 1, got 0.5"),
]  # fmt: skip


@pytest.mark.parametrize(("planner", "name", "value", "_yaml", "_text", "message"), ROWS)
def test_the_api_names_planner_option_and_expectation(planner, name, value, _yaml, _text, message):
    with pytest.raises(OptionError) as info:
        make_planner(planner, **{name: value})
    assert str(info.value) == message and info.value.option == name
    assert isinstance(info.value, mprrt.InvalidInputError)


@pytest.mark.parametrize(("planner", "name", "_value", "text", "_yaml", "message"),
                         [(p, n, v, t, y, m) for p, n, v, y, t, m in ROWS if t is not None])  # fmt: skip
def test_the_command_line_says_the_same_in_one_line(
    planner, name, _value, text, _yaml, message, tmp_path, capsys
):
    flag = "--" + name.replace("_", "-")
    out = tmp_path / "out"
    argv = ["plan", "--map", "maze_small", "--primitives", "CAR1", "--planner", planner, flag, text]
    assert main([*argv, "--out", str(out), "--no-figure"]) == 2
    assert capsys.readouterr().err == f"mprrt: error: {message}\n"
    assert not out.exists()


@pytest.mark.parametrize(("planner", "name", "_value", "value_yaml", "_text", "message"), ROWS)
def test_a_bench_config_says_the_same_with_its_file_and_place(
    planner, name, _value, value_yaml, _text, message
):
    doc = yaml.safe_load(
        f"maps: [maze_small]\nprimitives: [CAR1]\nbudget: {{max_iterations: 100}}\nseeds: [0]\n"
        f"planners: [{{planner: {planner}, options: {{{name}: {value_yaml}}}}}]\n"
    )
    with pytest.raises(ConfigError) as info:
        config_from_dict(doc, source="bench.yaml")
    assert str(info.value) == f"bench.yaml: planners[0].options.{name}: {message}"


def test_an_unknown_option_is_placed_at_its_key():
    doc = {"maps": ["maze_small"], "primitives": ["CAR1"], "budget": {"max_iterations": 100}, "seeds": [0],
           "planners": [{"planner": "lattice", "options": {"delta_s": 0.1}}]}  # fmt: skip
    with pytest.raises(
        ConfigError, match=r"^cfg: planners\[0\]\.options\.delta_s: planner 'lattice' has no option"
    ):
        config_from_dict(doc, source="cfg")


def test_every_planner_option_declares_a_constraint():
    for entry in REGISTRY.values():
        for f in entry.fields():
            assert constraint_of(f) is not None, (entry.name, f.name)
            assert f.metadata["help"]
            entry.make(**{f.name: getattr(entry.cls(), f.name)})  # its default passes its own check


@pytest.mark.parametrize(
    ("constraint", "good", "bad", "words"),
    [
        (Interval(0, 1, closed="both"), [0, 1, 0.5], [-0.1, 1.1, math.nan, True, "0.5", None], "a finite number in [0, 1]"),
        (Interval(0, 1, closed="left"), [0, 0.999], [1, 1.0, -1e-300], "a finite number in [0, 1)"),
        (Interval(0, 1, closed="right"), [1, 1e-300], [0, 0.0], "a finite number in (0, 1]"),
        (Interval(0, 1, closed="neither"), [0.5], [0, 1], "a finite number in (0, 1)"),
        (Interval.positive(), [1e-300, 1e308, 3], [0, -1, math.inf, 10**400], "a finite number greater than 0"),
        (Interval.at_least(1), [1, 2.5], [0.999, -math.inf], "a finite number of at least 1"),
        (Interval(high=2, closed="neither"), [-5, 1.9], [2, math.nan], "a finite number less than 2"),
        (Interval(), [0, -1e308], [math.inf, "1", False], "a finite number"),
        (Integer(1), [1, 10**400], [0, 2.0, 2.5, True, "3"], "an integer of at least 1"),
        (Integer(), [-3, 0], [0.0, False], "an integer"),
        (Boolean(), [True, False], [0, 1, "no", None], "true or false"),
        (Choice(("a", 2)), ["a", 2, 2.0], ["b", 3, True], "one of 'a', 2"),
        (NoneOr(Interval.positive()), [None, 1.0], [0, "None"], "None or a finite number greater than 0"),
    ],
)  # fmt: skip
def test_constraints_accept_and_describe(constraint, good, bad, words):
    assert all(constraint.accepts(v) for v in good), good
    assert not any(constraint.accepts(v) for v in bad), bad
    assert constraint.describe() == words
    for value in bad:
        with pytest.raises(OptionError, match=r"^p option x \(what\) must be ") as info:
            check_value("p", "x", value, constraint, label="what")
        assert info.value.option == "x"


def test_command_line_text_is_read_by_the_fields_constraint():
    lattice = {f.name: f for f in dataclasses.fields(mprrt.planning.HybridAStar)}
    assert (
        parse_text(lattice["heading_bins"], "36") == 36
        and type(parse_text(lattice["heading_bins"], "36")) is int
    )
    assert parse_text(lattice["heading_bins"], "1.5") == 1.5
    assert parse_text(lattice["epsilon"], "2") == 2.0 and type(parse_text(lattice["epsilon"], "2")) is float
    assert parse_text(lattice["epsilon"], "fast") == "fast"
    assert math.isinf(parse_text(lattice["epsilon"], "1e309"))
    assert NoneOr(Integer()).parse("None") is None and NoneOr(Integer()).parse("4") == 4
    assert Choice(("a", 2)).parse("2") == 2 and Choice(("a", 2)).parse("c") == "c"


def test_help_describes_each_option_once():
    sst = {f.name: f for f in dataclasses.fields(mprrt.planning.StableSparseRRT)}
    rrt = {f.name: f for f in dataclasses.fields(mprrt.planning.MotionPrimitiveRRT)}
    assert describe([sst["goal_bias"], rrt["goal_bias"]]) == "a finite number in [0, 1)"
    assert (
        describe([sst["delta_s"], sst["shrink"]])
        == "a finite number greater than 0; a finite number in (0, 1)"
    )
