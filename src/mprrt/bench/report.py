"""``REPORT.md`` and its figures: a sweep's results per experiment and planner, from its records alone.

An experiment is one map with one primitive set (``spec.experiment``, ``"map/set"``); its table
has a row per planner over every problem and seed of it, and an experiment with several
problems (a scenario file's) gets a second, compact table per problem. The numbers:

* a run **succeeds** when it found a path and the independent validator accepts it; a path the
  validator rejects is counted apart, loudly (it is a planner's bug, not bad luck);
* **failed** runs are errors, timeouts and crashed workers; the rest found no path;
* **time to first path**: the times by which a quarter, half and three quarters of *all* the
  runs had a valid path (quantiles of the inverted empirical distribution, a run without a
  valid path counting as never, ``+inf``): a planner that fails often cannot look fast, and
  the numbers are read off the success-against-time curve;
* **cost at t**: the best cost found by ``t`` seconds, quantiles over the runs that have a valid
  path by then (and how many those are). An anytime run's best cost comes from its trace of
  improvements; a one-shot run's path counts from the time it returned.

The default report times are 10 %, 50 % and 100 % of the largest time limit of the records;
when every budget is iterations, the 25 %, 50 % and 100 % quantiles of the runs' times.

Nothing here depends on anything but the records (no clock, no host), so the same records give
the same report, byte for byte.

The pieces: :mod:`~mprrt.bench.report_numbers` (one run's numbers, quantiles, the report's
times), :mod:`~mprrt.bench.report_summary` (the summaries), :mod:`~mprrt.bench.report_markdown`
(the text) and :mod:`~mprrt.bench.report_figures` (the figures); this module writes them.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path as FilePath
from typing import Any

from .._atomic import atomic_write_text
from .report_figures import FIGURE_DPI as FIGURE_DPI  # re-exported: the figures' size and resolution
from .report_figures import FIGURE_SIZE as FIGURE_SIZE
from .report_figures import (
    _file_names,
    _plot_cost,
    _plot_first_times,
    _plot_success,
    safe_name,
)
from .report_markdown import _markdown
from .report_numbers import _times_note, cost_at, default_times, first_path_time, outcome, quantile
from .report_summary import CostAt, ExperimentSummary, PlannerSummary, _experiment, _sorted_records, summarise

__all__ = [
    "REPORT_FILE",
    "CostAt",
    "ExperimentSummary",
    "PlannerSummary",
    "cost_at",
    "default_times",
    "first_path_time",
    "outcome",
    "quantile",
    "safe_name",
    "summarise",
    "write_report",
]

REPORT_FILE = "REPORT.md"
FIGURES_DIR = "figures"


# --- the report ---------------------------------------------------------------------------------


def write_report(
    out_dir: str | os.PathLike,
    records: Iterable[Mapping[str, Any]],
    *,
    times: Sequence[float] | None = None,
    malformed: int = 0,
) -> list[str]:
    """Write ``out_dir/REPORT.md`` and its figures in ``out_dir/figures/``, each atomically.

    Per experiment the figures are ``<name>-time_to_first_path.png`` (box plots of the
    successful runs' times), ``<name>-success.png`` (the fraction of runs with a valid path
    against time) and ``<name>-cost.png`` (the median best cost against time, with the
    interquartile band for anytime planners), ``<name>`` the experiment made a safe file name.

    Parameters
    ----------
    out_dir : path-like
        A sweep's folder.
    records : iterable of dict
        Its run records, in any order.
    times : sequence of float, optional
        Seconds at which to give costs; default :func:`default_times`.
    malformed : int
        Lines of ``runs.jsonl`` skipped as no valid run record: the report says how many.

    Returns
    -------
    list of str
        The files written, absolute: ``REPORT.md`` first, then the figures.

    Raises
    ------
    mprrt.errors.InvalidInputError
        For a time that is not a positive number of seconds.
    """
    out = FilePath(out_dir)
    records = _sorted_records(records)
    chosen, note = _times_note(records, times)
    exps = summarise(records, chosen)
    names = _file_names([e.experiment for e in exps])
    by_exp: dict[str, list] = {}
    for r in records:
        by_exp.setdefault(_experiment(r), []).append(r)
    figures: dict[str, dict[str, str]] = {}
    written: list[str] = []
    # The figures first: when REPORT.md appears, the files it links are there.
    for exp in exps:
        base = out / FIGURES_DIR
        files = {
            kind: base / f"{names[exp.experiment]}-{kind}.png"
            for kind in ("time_to_first_path", "success", "cost")
        }
        _plot_first_times(exp, files["time_to_first_path"])
        _plot_success(exp, files["success"])
        _plot_cost(exp, by_exp[exp.experiment], files["cost"])
        figures[exp.experiment] = {kind: f"{FIGURES_DIR}/{path.name}" for kind, path in files.items()}
        written += [str(path) for path in files.values()]
    report = out / REPORT_FILE
    atomic_write_text(report, _markdown(records, exps, figures, note, chosen, malformed))
    return [str(report), *written]
