"""Every report of a sweep folder, rebuilt from ``runs.jsonl`` alone: ``REPORT.md`` and its
figures (:mod:`mprrt.bench.report`) and OMPL's benchmark logs (:mod:`mprrt.bench.ompl_log`)."""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path as FilePath

from .store import RUNS_FILE, read_run_file

__all__ = ["write_reports"]


def write_reports(
    out: str | os.PathLike,
    *,
    records: Iterable[dict] | None = None,
    times: Sequence[float] | None = None,
    malformed: int | None = None,
) -> list[str]:
    """Write ``REPORT.md``, ``figures/*.png`` and ``ompl/*.log`` into ``out``.

    Parameters
    ----------
    out : path-like
        A sweep's folder.
    records : iterable of dict, optional
        The run records; default every valid record of ``out/runs.jsonl``.
    times : sequence of float, optional
        Seconds at which the report gives cost quantiles; default fractions of the budgets.
    malformed : int, optional
        Lines of the runs file skipped as no valid run record, which ``REPORT.md`` counts;
        default those of ``out/runs.jsonl`` when it is read here, else 0.

    Returns
    -------
    list of str
        The files written, relative to ``out``.
    """
    from .ompl_log import write_ompl_logs
    from .report import write_report

    out_dir = FilePath(out)
    if records is None:
        found = read_run_file(out_dir / RUNS_FILE)
        records = found.records.values()
        if malformed is None:
            malformed = len(found.malformed)
    records = sorted(records, key=lambda r: r["key"])
    written = write_report(out_dir, records, times=times, malformed=malformed or 0)
    written += write_ompl_logs(records, out_dir / "ompl")
    root = out_dir.resolve()

    def relative(path: str) -> str:
        p = FilePath(path)
        # A path that is not absolute is relative to the working folder, as ``out`` may be.
        return str(p.resolve().relative_to(root)) if p.resolve().is_relative_to(root) else str(p)

    return [relative(w) for w in written]
