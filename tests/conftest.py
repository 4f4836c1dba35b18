"""Shared fixtures. Figures render on the Agg backend; nothing needs a display.

The compiled-code cache: every test session starts from an empty numba cache of its own, so that
no test depends on what an earlier run compiled, and compiles each kernel once into it. With
pytest-xdist the controller makes the folder and compiles every kernel group there before its
workers start (two processes at a time); the workers and every process a test starts use the same
folder. A test that damages or empties a cache does so in a private copy (``helpers.private_cache``).
"""

from __future__ import annotations

import atexit
import os
import shutil
import signal
import subprocess
import sys
import tempfile

os.environ.setdefault("MPLBACKEND", "Agg")

# The session's cache folder, named for the workers: an xdist worker inherits the controller's
# environment, so it finds the folder the controller made (and compiled into) here.
SESSION_CACHE = "MPRRT_TEST_NUMBA_CACHE"


def _session_cache() -> str:
    if os.environ.get("PYTEST_XDIST_WORKER") and os.environ.get(SESSION_CACHE):
        return os.environ[SESSION_CACHE]
    folder = tempfile.mkdtemp(prefix="mprrt-numba-test-")
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    os.environ[SESSION_CACHE] = folder
    return folder


# Set before numba is imported (mprrt does not import it), so numba reads it; subprocesses inherit it.
os.environ["NUMBA_CACHE_DIR"] = _session_cache()

import pytest  # noqa: E402  (after the environment is set)
from hypothesis import HealthCheck, settings  # noqa: E402

import mprrt  # noqa: E402

# Property tests draw the same examples on every run and machine: no deadline and no health check
# of speed (a busy machine is slow, not wrong), no example database (.hypothesis/ would replay an
# earlier run's examples). A test's own @settings changes only what it names.
settings.register_profile(
    "mprrt", derandomize=True, database=None, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile("mprrt")

# Compiles every kernel group given as arguments into NUMBA_CACHE_DIR; "ompl" compiles the two
# entry points OMPL's callbacks call (mprrt.bench.ompl_planners), when OMPL is installed, by a
# few iterations of a control planner and a geometric one.
_WARMUP = """
import sys
import mprrt
groups = [g for g in sys.argv[1:] if g != "ompl"]
if groups:
    mprrt.warmup(*groups)
if "ompl" in sys.argv[1:]:
    from mprrt.bench import ompl_planners
    if ompl_planners.OMPL_AVAILABLE:
        problem = mprrt.Problem(mprrt.World([0, 10, 0, 10]), mprrt.builtin_set("CAR1"), [2, 2, 0], [8, 8])
        for name in ("oc.RRT", "og.RRT"):
            run = {"planner": {"name": name, "options": {}}, "seed": 0,
                   "budget": {"time_limit": None, "max_iterations": 20}}
            ompl_planners.solve_ompl(problem, run, 600.0)
"""


def _compile_session_cache() -> None:
    """Compile every kernel into the session's cache, in two processes side by side."""
    from mprrt.planning.warmup import GROUPS

    # About equal shares of the compile time: rrt and ao-rrt (36 + 30 s of CPU), sst, the lattice
    # and OMPL's entry points (33 + 22 + 10 s).
    jobs = [list(GROUPS[0::2]), [*GROUPS[1::2], "ompl"]]
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", _WARMUP, *job], stdout=subprocess.PIPE, stderr=subprocess.STDOUT
        )
        for job in jobs
    ]
    for job, proc in zip(jobs, procs, strict=True):
        out, _ = proc.communicate()
        if proc.returncode != 0:
            raise pytest.UsageError(f"compiling the kernels ({', '.join(job)}) failed:\n{out.decode()}")


def pytest_configure(config: pytest.Config) -> None:
    # The xdist controller compiles before it starts its workers (at session start, after this);
    # a run without workers compiles each kernel when a test first needs it, once.
    is_worker = hasattr(config, "workerinput")
    workers = getattr(config.option, "numprocesses", None)
    if not is_worker and workers and getattr(config.option, "dist", "no") != "no":
        _compile_session_cache()


@pytest.fixture(scope="session")
def maze_small() -> mprrt.World:
    return mprrt.load_map("maze_small")


@pytest.fixture(scope="session")
def maze_large() -> mprrt.World:
    return mprrt.load_map("maze_large")


# Ctrl-C as a test found it: the handler, and whether the main thread blocks it.
def _sigint_state() -> tuple:
    return signal.getsignal(signal.SIGINT), frozenset(signal.pthread_sigmask(signal.SIG_BLOCK, []))


@pytest.fixture(autouse=True)
def _sigint_left_as_found():
    """Every test leaves Ctrl-C's handling as it found it: a test that left a handler of its own
    (or SIGINT blocked) made a later test's Ctrl-C go nowhere. A test that does fails here, named,
    and the state is put back."""
    before = _sigint_state()
    yield
    after = _sigint_state()
    if after != before:
        signal.signal(signal.SIGINT, before[0])
        signal.pthread_sigmask(signal.SIG_SETMASK, before[1])
        pytest.fail(f"the test left SIGINT's handling changed: {before} before, {after} after")
