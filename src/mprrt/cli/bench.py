"""``mprrt bench``: run a benchmark sweep from a config, rebuild a sweep's report, or run the
paper's grid."""

from __future__ import annotations

import argparse
import math
import shlex
import sys
from pathlib import Path as FilePath

from ..errors import InvalidInputError
from .args import add_force_option, warnings_as_lines


def add_parser(sub) -> None:
    bench = sub.add_parser(
        "bench",
        help="run a benchmark sweep from a config (maps x sets x planners x seeds) and report it",
        description="mprrt bench CONFIG.yaml --out DIR runs a sweep (resuming what DIR/runs.jsonl "
        "lacks); mprrt bench report DIR rebuilds DIR's report from its runs.jsonl; mprrt bench "
        "reproduce --out DIR runs the paper's grid (as mprrt reproduce).",
    )
    bench.add_argument("config", metavar="CONFIG", help="a config file, 'reproduce', or 'report' (then DIR)")
    bench.add_argument("folder", metavar="DIR", nargs="?", help="with 'report': the sweep's folder")
    bench.add_argument("--out", help="output folder: runs.jsonl, REPORT.md, figures/, ompl/")
    where = bench.add_mutually_exclusive_group()
    where.add_argument(
        "--jobs", type=int, help="local worker processes (default: every core; at most 4 per core)"
    )
    where.add_argument(
        "--dask", metavar="ADDRESS", help="a Dask scheduler, e.g. tcp://host:8786 ([dask] extra)"
    )
    where.add_argument(
        "--dask-local", type=int, metavar="N", help="a local Dask cluster of N workers (at most 4 per core)"
    )
    bench.add_argument(
        "--retry-failed", action="store_true", help="run again the runs recorded as error, timeout or crashed"
    )
    bench.add_argument("--times", help="report: comma-separated seconds for the cost quantiles")
    bench.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_force_option(bench)


def run(args: argparse.Namespace) -> int:
    with warnings_as_lines():
        times = _times(args.times)
        if args.config == "report":
            return _report(args, times)
        if args.folder is not None:
            raise InvalidInputError(f"unexpected {args.folder!r}: give the output folder as --out DIR")
        if args.out is None:
            raise InvalidInputError("mprrt bench CONFIG: give the output folder, --out DIR")
        if args.config == "reproduce":
            return _reproduce(args)
        return _sweep(args, times)


def _times(text: str | None) -> list[float] | None:
    if text is None:
        return None
    values = []
    for part in text.split(","):
        try:
            v = float(part)
        except ValueError:
            raise InvalidInputError(f"--times: {part.strip()!r} is not a number (in {text!r})") from None
        if not (math.isfinite(v) and v > 0):
            raise InvalidInputError(f"--times: {part.strip()!r} must be a number of seconds above 0")
        values.append(v)
    return sorted(set(values))


def _skipped_note(malformed: int) -> str:
    return (
        f", {malformed} malformed line{'' if malformed == 1 else 's'} of runs.jsonl skipped"
        if malformed
        else ""
    )


def _report(args: argparse.Namespace, times: list[float] | None) -> int:
    from ..bench.reporting import write_reports
    from ..bench.store import RUNS_FILE, read_run_file

    if args.folder is None or args.out is not None:
        raise InvalidInputError("mprrt bench report DIR: give the sweep's folder, and no --out")
    found = read_run_file(FilePath(args.folder) / RUNS_FILE)
    written = write_reports(args.folder, records=found.records.values(), times=times,
                            malformed=len(found.malformed))  # fmt: skip
    print(f"rebuilt the report of {args.folder} -> {', '.join(str(FilePath(args.folder) / w) for w in written[:1])}"
          f" and {len(written) - 1} more files{_skipped_note(len(found.malformed))}")  # fmt: skip
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from ..bench import reproduce

    if args.dask is not None or args.dask_local is not None:
        raise InvalidInputError("mprrt bench reproduce runs on local processes: use --jobs, not --dask")
    report = reproduce(args.out, jobs=args.jobs, progress=not args.no_progress and sys.stderr.isatty(),
                       command="mprrt " + shlex.join(args.argv))  # fmt: skip
    print(f"reproduced {len(report['configurations'])} configurations -> {FilePath(args.out) / 'REPORT.md'}")
    return 0


def _sweep(args: argparse.Namespace, times: list[float] | None) -> int:
    from ..bench.config import load_config
    from ..bench.sweep import run_bench

    config = load_config(args.config)
    if times is not None:
        config.report_times = times
    summary = run_bench(config, args.out, jobs=args.jobs, dask=args.dask, dask_local=args.dask_local,
                        retry_failed=args.retry_failed, progress=False if args.no_progress else None)  # fmt: skip
    failed = f", {summary.failed} failed" if summary.failed else ""
    print(
        f"{summary.ran} runs in {summary.wall_s:.0f} s{failed} ({summary.skipped} already recorded"
        f"{_skipped_note(summary.malformed)}) -> {FilePath(args.out) / 'REPORT.md'}"
    )
    return 0
