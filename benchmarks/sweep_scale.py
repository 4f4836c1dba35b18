"""A sweep of the largest size a config may have: how long until its first run, in how much memory.

Writes a 1,000,000-run config (two built-in mazes, five sets, ``rrt`` with 200 iterations,
100,000 seeds; ``--seeds N`` makes it 10 N runs, for a comparison), starts ``mprrt bench
CONFIG --out DIR --jobs J`` on it, and waits for the first record in ``DIR/runs.jsonl``; then
stops the sweep with Ctrl-C (SIGINT to its process group) and prints the seconds to that first
record and the peak resident memory: ``ru_maxrss`` as ``wait4`` reports it for the ``mprrt
bench`` process, the largest of its own and of the workers it reaped (a maximum, not a sum). The
numba cache is warmed first, so that compiling is not in the time.

    python benchmarks/sweep_scale.py [--jobs 1] [--seeds 100000] [--limit 300] [--src DIR]

``--src`` runs the ``mprrt`` package found in ``DIR`` (say, an older commit's ``src``
unpacked with ``git archive``) instead of the installed one, for a before-and-after.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CONFIG = """\
name: million
seeds: {seeds}
budget: {{max_iterations: 200}}
maps: [maze_small, maze_large]
primitives: [CAR1, CAR2, CAR3, CAR4, TURTLE1]
planners: [rrt]
"""
RUNS_PER_SEED = 2 * 5

_MAIN = "import sys; from mprrt.cli import main; sys.exit(main())"


def _env(src: str | None) -> dict[str, str]:
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(Path(src).resolve()), env.get("PYTHONPATH")]))
    return env


def measure(jobs: int, seeds: int, limit: float, src: str | None) -> dict:
    env = _env(src)
    where = subprocess.run(
        [sys.executable, "-c", "import mprrt; print(mprrt.__file__); mprrt.warmup('rrt')"],
        env=env, check=True, capture_output=True, text=True,
    ).stdout.strip()  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="mprrt-sweep-scale-") as tmp:
        config = Path(tmp) / "million.yaml"
        config.write_text(CONFIG.format(seeds=seeds))
        out = Path(tmp) / "out"
        runs = out / "runs.jsonl"
        t0 = time.monotonic()
        proc = subprocess.Popen(
            [sys.executable, "-c", _MAIN, "bench", str(config), "--out", str(out), "--jobs", str(jobs),
             "--no-progress"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        )  # fmt: skip
        first = None
        status = rusage = None  # the sweep's, from wait4 (Popen.poll would reap it without them)

        def reap(flags: int) -> bool:
            nonlocal status, rusage
            pid, code, usage = os.wait4(proc.pid, flags)
            if pid == 0:
                return False
            status, rusage = code, usage
            return True

        while time.monotonic() - t0 < limit and not reap(os.WNOHANG):
            try:
                if b"\n" in runs.read_bytes()[:65536]:
                    first = time.monotonic() - t0
                    break
            except OSError:
                pass
            time.sleep(0.01)
        if status is None:
            os.killpg(proc.pid, signal.SIGINT)
            deadline = time.monotonic() + 60
            while not reap(os.WNOHANG):
                if time.monotonic() > deadline:
                    os.killpg(proc.pid, signal.SIGKILL)
                    reap(0)
                    break
                time.sleep(0.05)
        proc.returncode = os.waitstatus_to_exitcode(status)
        err = proc.stderr.read()
        proc.stdout.close()
        proc.stderr.close()
        recorded = runs.read_bytes().count(b"\n") if runs.exists() else 0
    return {
        "package": where.splitlines()[0],
        "jobs": jobs,
        "first_record_s": first,
        "peak_rss_mib": rusage.ru_maxrss / 1024,  # KiB on Linux
        "records": recorded,
        "exit": proc.returncode,
        "stderr": err.decode(errors="replace").strip().splitlines()[-1:] if err else [],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=1, help="worker processes of the sweep (default 1)")
    parser.add_argument(
        "--seeds", type=int, default=100_000, help="seeds: the config has 10 times as many runs"
    )
    parser.add_argument("--limit", type=float, default=300.0, help="give up after this many seconds")
    parser.add_argument(
        "--src", help="a folder holding the mprrt package to run instead of the installed one"
    )
    args = parser.parse_args()
    result = measure(args.jobs, args.seeds, args.limit, args.src)
    first = result["first_record_s"]
    print(f"{RUNS_PER_SEED * args.seeds:,}-run config, --jobs {result['jobs']}, {result['package']}")
    print(
        f"first record after {'-' if first is None else f'{first:.1f}'} s"
        f"{'' if first is not None else f' (none within {args.limit:g} s)'}; "
        f"peak RSS of the sweep process {result['peak_rss_mib']:.0f} MiB; "
        f"{result['records']} records when stopped (exit {result['exit']})"
    )


if __name__ == "__main__":
    main()
