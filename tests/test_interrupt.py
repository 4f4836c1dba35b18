"""Ctrl-C on a real ``mprrt`` process: one line, exit 130, nothing half written, no workers left.

The timeouts are hang guards, not speed assertions.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="reads /proc to find worker processes")

MPRRT = str(Path(sys.executable).with_name("mprrt"))
HANG_GUARD_S = 60


@pytest.fixture(scope="module", autouse=True)
def warm_cache():
    """Compile the kernels used below once, into this session's cache, which the processes share."""
    warm = "import mprrt; mprrt.warmup('rrt', 'sst')"
    subprocess.run([sys.executable, "-c", warm], check=True, capture_output=True, timeout=600)


def _children(pid: int) -> set[int]:
    """Every live process descended from ``pid``."""
    parents = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue  # ended meanwhile
        if fields[0] != "Z":
            parents[int(stat.parent.name)] = int(fields[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, ppid in parents.items() if ppid in frontier} - found
        found |= frontier
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def _has_loaded(proc: subprocess.Popen, library: str) -> bool:
    """Whether the running ``proc`` has ``library`` mapped (from /proc/PID/maps)."""
    assert proc.poll() is None, proc.communicate()
    try:
        return library in Path(f"/proc/{proc.pid}/maps").read_text()
    except OSError:
        return False


def _wait_for(condition, what: str, timeout: float = HANG_GUARD_S) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def _start(*argv: str) -> subprocess.Popen:
    # SIGINT at its default, in case whoever started the tests ignores it (a background job):
    # the process must see the Ctrl-C this test sends.
    return subprocess.Popen(
        [MPRRT, *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def _interrupt(proc: subprocess.Popen, times: int = 1) -> tuple[str, str]:
    for k in range(times):
        if k:
            time.sleep(0.3)
        proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=HANG_GUARD_S)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise AssertionError("mprrt did not stop after Ctrl-C") from None
    return out, err


def _temporaries(folder: Path) -> list[Path]:
    return [p for p in folder.rglob(".*") if p.is_file()]


def test_plan_interrupted_while_planning(tmp_path):
    out = tmp_path / "out"
    proc = _start("plan", "--map", "maze_large", "--primitives", "CAR1", "--planner", "sst",
                  "--time-limit", "30", "--out", str(out))  # fmt: skip
    # Inside the command once numba is loaded (the CLI loads it to plan, after the import of its
    # own modules, where a Ctrl-C would be Python's traceback); planning by a second later on any
    # machine but the busiest, and a Ctrl-C anywhere in the command has the same outcome.
    _wait_for(lambda: _has_loaded(proc, "libllvmlite"), "mprrt to load numba")
    time.sleep(1.0)
    assert proc.poll() is None, proc.communicate()
    _, err = _interrupt(proc)
    assert proc.returncode == 130, err
    assert err == "mprrt: interrupted\n"
    assert not out.exists() or list(out.iterdir()) == []


@pytest.mark.parametrize("times", [1, 2])
def test_reproduce_interrupted_stops_its_workers(tmp_path, times):
    out = tmp_path / "out"
    proc = _start("reproduce", "--out", str(out), "--maps", "maze_small", "--sets", "CAR1,CAR2",
                  "--seeds", "3", "--jobs", "2")  # fmt: skip
    workers: set[int] = set()

    def planning() -> bool:
        assert proc.poll() is None, proc.communicate()
        workers.update(_children(proc.pid))
        return len(workers) >= 2 and any(out.rglob("path.json"))

    _wait_for(planning, "the workers to start planning")
    _, err = _interrupt(proc, times)
    assert proc.returncode == 130, err
    assert err == "mprrt: interrupted\n"
    assert [pid for pid in workers if _alive(pid)] == []  # gone by the time reproduce exits
    assert _temporaries(out) == []
    assert not (out / "report.json").exists()
