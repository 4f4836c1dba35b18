"""OMPL benchmark logs of a sweep: written per experiment, read back by mprrt's own strict reader
(written from the grammar on OMPL's benchmark page), and loaded by OMPL's own loader when the
[ompl] extra is installed."""

from __future__ import annotations

import copy
import math
import sqlite3

import pytest

import mprrt
from mprrt.bench.config import config_from_dict
from mprrt.bench.ompl_log import STATUSES, read_ompl_log, write_ompl_logs
from mprrt.bench.store import RUNS_FILE, read_runs
from mprrt.bench.sweep import run_bench
from mprrt.errors import InvalidInputError

# On one xdist worker: its module fixture runs a sweep once, not once a worker.
pytestmark = pytest.mark.xdist_group("test_bench_ompl_log")

# --- records -----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> list[dict]:
    """The records of a tiny real sweep: one map, two sets, rrt and sst, two seeds."""
    out = tmp_path_factory.mktemp("sweep")
    config = config_from_dict({
        "seeds": 2, "budget": {"max_iterations": 1000}, "maps": ["maze_small"], "primitives": ["CAR1", "TURTLE1"],
        "planners": ["rrt", {"planner": "sst", "budget": {"max_iterations": 3000}}],
    })  # fmt: skip
    run_bench(config, out, jobs=1, report=False, progress=False)
    records = list(read_runs(out / RUNS_FILE).values())
    assert len(records) == 8
    return records


def record(experiment="maze/CAR1", problem="p0", label="rrt", name="rrt", seed=0, status="found",
           cost=10.5, length=9.25, time_s=0.25, iterations=100, trace=None, budget=None, options=None,
           valid=True, host="node1") -> dict:  # fmt: skip
    """A hand-built record with the fields the logs use; ``trace`` is ``[(time, cost, iteration)]``."""
    found = status == "found"
    map_label, set_label = experiment.split("/")
    return {
        "key": f"{experiment}|{problem}|{label}|{seed}",
        "spec": {
            "experiment": experiment, "problem": problem,
            "map": {"label": map_label, "source": map_label, "path": None, "sha256": None, "options": {}},
            "primitives": {"label": set_label, "name": set_label, "source": set_label, "path": None,
                           "sha256": None, "rescale": False},
            "start": [0.0, 0.0, 0.0], "goal": {"xy": [5.0, 5.0], "tolerance": 0.5, "yaw": None, "yaw_tolerance": None},
            "robot": {"shape": "disc", "radius": 0.5}, "costs": {"reverse_penalty": 1.0, "gear_change_penalty": 0.0},
            "planner": {"label": label, "name": name, "options": options or {}, "keep_going": False},
            "budget": budget or {"time_limit": 1.0, "max_iterations": None}, "seed": seed,
        },
        "status": status, "found": found, "valid": valid if found else None,
        "cost": cost if found else None, "length": length if found else None, "segments": 7 if found else None,
        "min_clearance": 0.75 if found else None, "iterations": iterations, "nodes": None if iterations is None else 40,
        "anytime": trace is not None,
        "trace": None if not trace else {"iteration": [p[2] for p in trace], "cost": [p[1] for p in trace]},
        "timing": {"time_s": time_s, "first_time_s": trace[0][0] if trace else None,
                   "trace_time_s": [p[0] for p in trace] if trace else None,
                   "wall_s": None if time_s is None else time_s + 0.5, "host": host,
                   "finished": "2026-03-04T05:06:07"},
    }  # fmt: skip


def edge_records() -> list[dict]:
    """Not-found, invalid, failed and crashed runs, OMPL planners, odd names, two problems."""
    sst_trace = [(0.1, 30.0, 10), (0.2, 25.0, 20), (0.2, 24.0, 21), (0.4, 20.0, 40)]
    sst = {
        "label": "sst", "name": "sst", "budget": {"time_limit": 2.5, "max_iterations": None},
        "options": {"delta_s": 0.1, "pruning": True, "selection": 5, "mode": "best"},
    }  # fmt: skip
    return [
        record(problem="p1", seed=3),
        record(problem="p1", seed=1, status="not_found"),
        record(problem="p0", seed=3, valid=False),  # a path the validator rejects: not solved
        record(problem="p0", seed=1, status="error", time_s=None, iterations=None),
        record(seed=0, trace=sst_trace, cost=20.0, **sst),
        record(seed=1, status="not_found", trace=[], **sst),
        record(
            label="oc.SST", name="oc.SST", seed=0, status="crashed", time_s=None, iterations=None, host=None
        ),
        record(label="dubins rrt", name="og.RRT", seed=0, status="timeout", host="node2"),
        record(experiment="my map/my set", label="rrt", seed=0, status="strange"),
    ]


def by_run(records) -> dict:
    return {(r["spec"]["experiment"], r["spec"]["planner"]["label"], r["spec"]["problem"], r["spec"]["seed"]): r
            for r in records}  # fmt: skip


def close(a, b) -> bool:
    return (a is None and b is None) or (
        a is not None and b is not None and math.isclose(a, b, rel_tol=1e-12)
    )


# --- writing and reading back ------------------------------------------------------------------


def test_real_sweep_round_trip(sweep, tmp_path):
    paths = write_ompl_logs(sweep, tmp_path / "ompl")
    assert [p.rsplit("/", 1)[1] for p in paths] == ["maze_small__CAR1.log", "maze_small__TURTLE1.log"]
    assert sorted(p.name for p in (tmp_path / "ompl").iterdir()) == [
        "maze_small__CAR1.log",
        "maze_small__TURTLE1.log",
    ]
    runs = by_run(sweep)
    statuses = {r["status"] for r in sweep}
    assert "found" in statuses and "not_found" in statuses  # (both kinds of run are checked)
    for path, experiment in zip(paths, ["maze_small/CAR1", "maze_small/TURTLE1"], strict=True):
        log = read_ompl_log(path)
        assert (log.library, log.version, log.experiment) == ("mprrt", mprrt.__version__, experiment)
        assert log.enums == {"status": list(STATUSES)}
        assert log.run_count == 2 and log.time_limit == math.inf and log.seed == 0
        assert [p.name for p in log.planners] == ["mprrt_rrt", "mprrt_sst"]
        for planner, label in zip(log.planners, ["rrt", "sst"], strict=True):
            assert planner.setting("primitive_set") == experiment.split("/")[1]
            assert planner.setting("max_iterations") == (1000 if label == "rrt" else 3000)
            assert planner.setting("time_limit") is None
            assert planner.values("seed") == [0, 1]  # ordered by problem, then seed
            for k, run in enumerate(planner.runs):
                rec = runs[(experiment, label, "maze_small", k)]
                assert run["solved"] == (rec["found"] and rec["valid"] is True)
                assert run["status"] == rec["status"]
                assert run["time"] == rec["timing"]["time_s"]
                assert run["first solution time"] == rec["timing"]["first_time_s"]
                assert (run["solution cost"], run["solution length"]) == (rec["cost"], rec["length"])
                assert (run["iterations"], run["nodes"], run["valid"]) == (
                    rec["iterations"],
                    rec["nodes"],
                    rec["valid"],
                )
                if not rec["found"]:
                    assert (
                        run["solution cost"] is None
                        and run["solution length"] is None
                        and run["valid"] is None
                    )
            if label == "rrt":
                assert planner.progress is None and planner.setting("anytime") is False
            else:
                assert [n for n, _ in planner.progress_properties] == ["time", "best cost", "iterations"]
                for k, series in enumerate(planner.progress):
                    rec = runs[(experiment, label, "maze_small", k)]
                    trace = rec["trace"] or {"cost": [], "iteration": []}
                    assert [p["time"] for p in series] == (rec["timing"]["trace_time_s"] or [])
                    assert [p["best cost"] for p in series] == trace["cost"]
                    assert [p["iterations"] for p in series] == trace["iteration"]
        assert sum(len(s) for p in log.planners if p.progress for s in p.progress) > 0


def test_edge_records_round_trip(tmp_path):
    records = edge_records()
    folder = tmp_path / "ompl"
    folder.mkdir()
    (folder / "stale.log").write_text("mprrt version 0.0.1\nExperiment old\n")  # an earlier sweep's
    (folder / "mine.log").write_text("OMPL version 1.6.0\n")  # not mprrt's: kept
    paths = write_ompl_logs(records, folder)
    names = [p.rsplit("/", 1)[1] for p in paths]
    assert names[0] == "maze__CAR1.log"
    # a name that had to be changed (spaces) carries a hash of the experiment: no two clash
    assert names[1].startswith("my_map__my_set-") and names[1].endswith(".log") and len(paths) == 2
    assert sorted(p.name for p in folder.iterdir()) == sorted([*names, "mine.log"])
    runs = by_run(records)

    log = read_ompl_log(paths[0])
    assert log.time_limit == 2.5 and log.memory_limit == math.inf and log.run_count is None
    assert log.hostname == "node1,node2" and log.date == "2026-03-04 05:06:06"
    assert log.seed == 0 and log.total_time == pytest.approx(6 * 0.75)  # (wall times)
    assert "problem 0: p0" in log.setup and "problem 1: p1" in log.setup and log.cpuinfo is None
    # (in the order of the labels: dubins rrt, oc.SST, rrt, sst)
    assert [p.name for p in log.planners] == ["geometric_dubins rrt", "control_SST", "mprrt_rrt", "mprrt_sst"]
    rrt = log.planner("mprrt_rrt")
    assert [(r["problem"], r["seed"]) for r in rrt.runs] == [(0, 1), (0, 3), (1, 1), (1, 3)]
    assert rrt.values("status") == ["error", "found", "not_found", "found"]
    assert rrt.values("solved") == [False, False, False, True]  # found but invalid is not solved
    assert rrt.values("valid") == [None, False, None, True]
    assert rrt.values("time") == [None, 0.25, 0.25, 0.25]
    assert rrt.values("iterations") == [None, 100, 100, 100]
    assert rrt.values("solution cost") == [None, 10.5, None, 10.5]
    assert rrt.values("solution segments") == [None, 7, None, 7]
    crashed = log.planner("control_SST").runs[0]
    assert crashed["status"] == "crashed" and crashed["time"] is None and crashed["solved"] is False
    assert log.planner("geometric_dubins rrt").setting("planner") == "og.RRT"

    sst = log.planner("mprrt_sst")
    assert {p.name: (p.type, p.value) for p in sst.common if p.name.startswith("options.")} == {
        "options.delta_s": ("REAL", 0.1), "options.pruning": ("BOOLEAN", True),
        "options.selection": ("INTEGER", 5), "options.mode": ("STRING", "best"),
    }  # fmt: skip
    assert sst.setting("time_limit") == 2.5 and sst.setting("max_iterations") is None
    # points at one time are one row of OMPL's progress table: the later (better) one is kept
    assert sst.progress[0] == [
        {"time": 0.1, "best cost": 30.0, "iterations": 10},
        {"time": 0.2, "best cost": 24.0, "iterations": 21},
        {"time": 0.4, "best cost": 20.0, "iterations": 40},
    ]
    assert sst.progress[1] == []
    assert runs[("maze/CAR1", "sst", "p0", 0)]["cost"] == sst.runs[0]["solution cost"]

    odd = read_ompl_log(paths[1])
    assert odd.experiment == "my_map/my_set"  # OMPL's loader keeps a name's last word only
    assert odd.enums["status"] == log.enums["status"] == [*STATUSES, "strange"]  # (one enum in all logs)
    assert odd.planners[0].runs[0]["status"] == "strange"


def test_no_records_no_logs(tmp_path):
    assert write_ompl_logs([], tmp_path / "ompl") == []
    assert not (tmp_path / "ompl").exists()


def test_planners_sharing_a_label_get_their_own_names(tmp_path):
    old = record(seed=0, budget={"time_limit": 1.0, "max_iterations": None})
    new = record(seed=1, budget={"time_limit": 2.0, "max_iterations": None})
    log = read_ompl_log(write_ompl_logs([old, new], tmp_path)[0])
    names = [p.name for p in log.planners]
    assert len(names) == 2 and len(set(names)) == 2 and all(n.startswith("mprrt_rrt#") for n in names)
    assert sorted(p.setting("time_limit") for p in log.planners) == [1.0, 2.0]


# --- the reader: OMPL's own logs, and malformed ones -------------------------------------------

OMPL_STYLE = """\
OMPL version 1.6.0
Experiment cubicles
2 experiment properties
num_dofs INTEGER = 6
clutter REAL = 0.25
Running on lab-3
Starting at 2024-Jan-05 12:34:56.123456
<<<|
Properties of the state space 'SE3'
  - name: SE3
|>>>
<<<|
Intel(R) Xeon(R) 2.6 GHz
|>>>
42 is the random seed
10 seconds per run
4096 MB per run
2 runs per planner
12.5 seconds spent to collect the data
1 enum type
status|Unknown status|Invalid start|Invalid goal|Unrecognized goal type|Timeout|Approximate solution|Exact solution|Crash|Abort|Infeasible
1 planners
geometric_RRTstar
2 common properties
goal_bias = 0.05
range = 0
4 properties for each run
memory REAL
solved BOOLEAN
status ENUM
time REAL
2 runs
1.5; 1; 6; 0.75;_
2; 0; 4; inf;_
3 progress properties for each run
best cost REAL
iterations INTEGER
time REAL
2 runs
inf,10,0.1,;55.5,20,0.2,;
nan,5,0.1,;
.
""".replace(";_\n", "; \n")  # (a run's line ends with '; ', trailing space and all)


def test_reader_reads_ompl_style_logs(tmp_path):
    path = tmp_path / "ompl.log"
    path.write_text(OMPL_STYLE)
    log = read_ompl_log(path)
    assert (log.library, log.version, log.experiment, log.hostname) == ("OMPL", "1.6.0", "cubicles", "lab-3")
    assert [(p.name, p.type, p.value) for p in log.experiment_properties] == [
        ("num_dofs", "INTEGER", 6), ("clutter", "REAL", 0.25)]  # fmt: skip
    assert log.date == "2024-Jan-05 12:34:56.123456" and log.setup.startswith("Properties of the state space")
    assert log.cpuinfo == "Intel(R) Xeon(R) 2.6 GHz\n"
    assert (log.seed, log.time_limit, log.memory_limit, log.run_count, log.total_time) == (
        42,
        10,
        4096,
        2,
        12.5,
    )
    planner = log.planner("geometric_RRTstar")
    assert [(p.name, p.type, p.value) for p in planner.common] == [
        ("goal_bias", None, "0.05"),
        ("range", None, "0"),
    ]
    assert planner.runs == [
        {"memory": 1.5, "solved": True, "status": "Exact solution", "time": 0.75},
        {"memory": 2.0, "solved": False, "status": "Timeout", "time": None},  # inf is NULL to OMPL
    ]
    assert planner.progress == [
        [
            {"best cost": None, "iterations": 10, "time": 0.1},
            {"best cost": 55.5, "iterations": 20, "time": 0.2},
        ],
        [{"best cost": None, "iterations": 5, "time": 0.1}],
    ]


def _malformed(text: str, old: str, new: str, nth: int = 1) -> str:
    """``text`` with its ``nth`` occurrence of ``old`` replaced by ``new``."""
    at = -1
    for _ in range(nth):
        at = text.index(old, at + 1)
    return text[:at] + new + text[at + len(old) :]


def _line_of(text: str, fragment: str, nth: int = 1) -> int:
    at = -1
    for _ in range(nth):
        at = text.index(fragment, at + 1)
    return text.count("\n", 0, at) + 1


@pytest.fixture
def good_log(tmp_path) -> str:
    return open(write_ompl_logs(edge_records()[:6], tmp_path / "good")[0]).read()


@pytest.mark.parametrize(
    "old, new, nth, at, message",
    [
        ("4 runs\n", "5 runs\n", 1, "\n.\n", "expected run 5 of 5"),  # a count the lines do not match
        ("2 planners\n", "3 planners\n", 1, None, "the file ends where the name of planner 3 of 3"),
        ("2 planners\n", "1 planners\n", 1, "mprrt_sst\n", "expected the end of the file after 1 planners"),
        (
            "13 properties for each run\n",
            "12 properties for each run\n",
            1,
            "problem INTEGER",
            "'<count> runs'",
        ),
        (
            "; 0.25; ",
            "; 0.25x; ",
            1,
            "; 0.25x; ",
            "'time' is REAL: expected a number, got '0.25x'",
        ),  # bad number
        ("time REAL\n", "time FLOAT\n", 1, "time FLOAT", "TYPE one of BOOLEAN, INTEGER, REAL"),  # bad type
        ("\n1; 0; ", "\n2; 0; ", 1, "\n2; 0; ", "'solved' is BOOLEAN: expected 0 or 1"),
        ("\n1; 0; ", "\n1; 9; ", 1, "\n1; 9; ", "'status' is ENUM: expected an index from 0 to 6"),
        (
            "; 1; 1; \n",
            "; 1; 1;\n",
            1,
            "; 1; 1;\n",
            "13 values, each followed by '; '",
        ),  # OMPL would lose a value
        ("0.4,20.0,40,;", "0.4,20.0,;", 1, "0.4,20.0,;", "time point 3"),
        ("0.4,20.0,40,;", "0.4,20.0,40,", 1, "0.4,20.0,40,\n", "each followed by ';'"),
        ("2 runs\n0.1,", "3 runs\n0.1,", 1, "3 runs\n0.1,", "has 2 runs but progress data for 3"),
        ("|>>>\n", "|>>\n", 1, None, "the setup block opened at line 6 is not closed"),
        ("2.5 seconds per run", "1.0.0 seconds per run", 1, "1.0.0", "for the time limit"),
        ("Running on", "Runing on", 1, "Runing", "expected 'Running on <host>'"),
        ("status|found|", "status||", 1, "status||", "expected an enum type"),
        ("\n.\n", "\nend\n", 2, "\nend\n", "expected '.' (the end of planner mprrt_sst)"),
    ],
)
def test_reader_rejects_malformed_logs(tmp_path, good_log, old, new, nth, at, message):
    bad = _malformed(good_log, old, new, nth)
    path = tmp_path / "bad.log"
    path.write_text(bad)
    with pytest.raises(InvalidInputError, match="^" + str(path)) as info:
        read_ompl_log(path)
    # (a fragment that starts with a line break points at the line after it)
    line = bad.count("\n") + 1 if at is None else _line_of(bad, at) + at.startswith("\n")
    assert f": line {line}: " in str(info.value) and message in str(info.value)


def test_reader_rejects_every_cut_short_log(tmp_path, good_log):
    lines = good_log.splitlines(keepends=True)
    path = tmp_path / "cut.log"
    for n in range(len(lines)):  # every proper prefix, the empty file too
        path.write_text("".join(lines[:n]))
        with pytest.raises(InvalidInputError, match=f"^{path}: line {n + 1}: ") as info:
            read_ompl_log(path)
        assert "is not closed" in str(info.value) or "the file ends where" in str(info.value)
    # cut inside a line: a run's values
    cut = good_log[: good_log.index("; 0.25; ") + 4]
    path.write_text(cut)
    with pytest.raises(InvalidInputError, match=f": line {cut.count(chr(10)) + 1}: expected run 2 of 4"):
        read_ompl_log(path)


def test_reader_rejects_what_is_no_log(tmp_path):
    with pytest.raises(InvalidInputError, match=r"missing\.log: cannot read"):
        read_ompl_log(tmp_path / "missing.log")
    binary = tmp_path / "binary.log"
    binary.write_bytes(b"\xff\xfe\x00OMPL")
    with pytest.raises(InvalidInputError, match=r"binary\.log: not an OMPL benchmark log"):
        read_ompl_log(binary)
    text = tmp_path / "notes.log"
    text.write_text("hello\n")
    with pytest.raises(InvalidInputError, match=r"notes\.log: line 1: expected 'Experiment <name>'"):
        read_ompl_log(text)


# --- OMPL's own loader -------------------------------------------------------------------------


def _load_with_ompl(paths, db) -> sqlite3.Connection:
    pytest.importorskip("ompl")
    try:
        from ompl.tools import computeViews, readBenchmarkLog
    except ImportError:
        from ompl._benchmark_statistics import computeViews, readBenchmarkLog
    readBenchmarkLog(str(db), [str(p) for p in paths], False)
    computeViews(str(db), False)  # (its views need solved and time)
    conn = sqlite3.connect(db)
    conn.row_factory = sqlite3.Row
    return conn


RUNS_QUERY = """
    SELECT experiments.name AS experiment, plannerConfigs.name AS planner, enums.description AS status_name,
           runs.* FROM runs
    JOIN experiments ON experiments.id = runs.experimentid
    JOIN plannerConfigs ON plannerConfigs.id = runs.plannerid
    JOIN enums ON enums.name = 'status' AND enums.value = runs.status
    ORDER BY runs.id"""


def test_ompl_loads_the_logs(sweep, tmp_path, capsys):
    paths = write_ompl_logs(sweep, tmp_path / "ompl")
    conn = _load_with_ompl(paths, tmp_path / "benchmark.db")
    experiments = conn.execute(
        "SELECT name, runcount, version, timelimit FROM experiments ORDER BY id"
    ).fetchall()
    assert [tuple(e) for e in experiments] == [
        ("maze_small/CAR1", 2, f"mprrt {mprrt.__version__}", math.inf),
        ("maze_small/TURTLE1", 2, f"mprrt {mprrt.__version__}", math.inf),
    ]
    rows = conn.execute(RUNS_QUERY).fetchall()
    assert len(rows) == len(sweep) == 8
    runs = by_run(sweep)
    progress_rows = 0
    for row in rows:
        assert row["planner"].startswith("mprrt_")
        rec = runs[(row["experiment"], row["planner"][len("mprrt_") :], "maze_small", row["seed"])]
        assert row["solved"] == int(rec["found"] and rec["valid"] is True)
        assert row["status_name"] == rec["status"]
        assert close(row["time"], rec["timing"]["time_s"])
        assert close(row["solution_cost"], rec["cost"]) and close(row["solution_length"], rec["length"])
        assert row["iterations"] == rec["iterations"] and row["nodes"] == rec["nodes"]
        points = conn.execute("SELECT time, best_cost, iterations FROM progress WHERE runid = ? ORDER BY time",
                              (row["id"],)).fetchall()  # fmt: skip
        if rec["anytime"] and rec["trace"]:
            expected = zip(
                rec["timing"]["trace_time_s"], rec["trace"]["cost"], rec["trace"]["iteration"], strict=True
            )
            assert len(points) == len(rec["trace"]["cost"])
            for point, (t, c, i) in zip(points, expected, strict=True):
                assert close(point["time"], t) and close(point["best_cost"], c) and point["iterations"] == i
        else:
            assert points == []
        progress_rows += len(points)
    assert progress_rows == sum(len(r["trace"]["cost"]) for r in sweep if r["trace"]) > 0
    assert {r["plannerid"] for r in conn.execute("SELECT plannerid FROM bestPlannerConfigs")}


def test_ompl_loads_edge_logs(tmp_path, capsys):
    records = edge_records()
    paths = write_ompl_logs(records, tmp_path / "ompl")
    conn = _load_with_ompl(paths, tmp_path / "benchmark.db")
    assert [e[0] for e in conn.execute("SELECT name FROM experiments ORDER BY id")] == [
        "maze/CAR1",
        "my_map/my_set",
    ]
    rows = {(r["planner"], r["problem"], r["seed"]): r for r in conn.execute(RUNS_QUERY).fetchall()}
    assert len(rows) == len(records)
    error = rows[("mprrt_rrt", 0, 1)]
    assert (error["status_name"], error["solved"], error["time"], error["iterations"]) == (
        "error",
        0,
        None,
        None,
    )
    invalid = rows[("mprrt_rrt", 0, 3)]
    assert (invalid["status_name"], invalid["solved"], invalid["valid"], invalid["solution_cost"]) == (
        "found",
        0,
        0,
        10.5,
    )
    assert rows[("mprrt_rrt", 1, 1)]["solution_cost"] is None  # missing values are NULL
    assert rows[("control_SST", 0, 0)]["status_name"] == "crashed"
    sst = rows[("mprrt_sst", 0, 0)]
    points = conn.execute("SELECT time, best_cost FROM progress WHERE runid = ? ORDER BY time", (sst["id"],))
    assert [tuple(p) for p in points] == [(0.1, 30.0), (0.2, 24.0), (0.4, 20.0)]
    assert rows[("mprrt_rrt", 0, 0)]["status_name"] == "strange"
    # the logs depend on the records, not on their order
    again = write_ompl_logs(list(reversed(copy.deepcopy(records))), tmp_path / "again")
    assert [open(a).read() for a in again] == [open(p).read() for p in paths]
