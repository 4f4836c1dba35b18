"""A sweep's OMPL benchmark logs (``DIR/ompl/*.log``), and a strict reader of the format.

OMPL's ``ompl_benchmark_statistics.py`` loads these logs into the SQLite database that Planner
Arena (plannerarena.org) plots. The format is the EBNF of OMPL's "How to Benchmark Planners"
page (``doc/markdown/benchmark.md``, "The benchmark logfile format"); where that grammar and
OMPL's own writer (``Benchmark::saveResultsToStream``) and loader (``readBenchmarkLog``) differ,
the logs follow what the loader reads:

- One log per experiment, a map and a primitive set (``spec.experiment``, ``"map/set"``). The
  experiment's name has no whitespace (the loader keeps only the line's last word).
- The version line names mprrt, not OMPL (``mprrt version 0.1.0``): the database's ``version``
  column then says ``mprrt 0.1.0``.
- Planners are named as OMPL names its own, ``<kind>_<name>``, and Planner Arena shows them
  without ``geometric_``/``control_``: OMPL planners run through mprrt are ``control_SST``,
  ``geometric_RRT`` (shown as OMPL's own logs show them), mprrt's own are ``mprrt_<label>``
  (shown so, never confused with OMPL's RRT or SST in one plot).
- Common properties are written ``name TYPE = value`` (OMPL writes them untyped, ``name = value``;
  the loader keeps them as the planner's settings text either way), so that they read back typed.
- Run properties (one line per run, ``value; `` each): ``solved BOOLEAN`` is *found and valid*
  (the independent validator accepted the path); ``status ENUM`` indexes the ``status`` enum of
  mprrt's statuses; ``time REAL`` is the planning seconds (``timing.time_s``), without the
  one-off collision index and heuristic, as OMPL's times exclude ``setup()``. Planner Arena
  needs ``time`` (its default attribute) and plots an enum only if it is ``status``; the loader's
  views need ``solved`` and ``time``. There is no ``memory`` (not measured) nor
  ``simplification time`` (paths are not simplified): the columns would be empty.
- Anytime planners have progress properties ``time REAL``, ``best cost REAL`` and
  ``iterations INTEGER``: one point per improvement of the path (the run's trace). The
  progress table's key is (run, time), so points at equal times are merged (the last kept).
- A missing value (no path: no cost) is an empty field, which the loader stores as NULL. NaN
  and infinity are never written.
- The time limit is the largest of the experiment's budgets, ``inf`` when every budget counts
  iterations only; the memory limit is ``inf`` (none).

:func:`read_ompl_log` reads this format (and OMPL's own logs) back, rejecting any line that the
grammar does not allow.

The writer is :mod:`~mprrt.bench.ompl_log_writer`, the reader :mod:`~mprrt.bench.ompl_log_reader`
and the format's names :mod:`~mprrt.bench.ompl_log_format`; this module gathers their public names.
"""

from __future__ import annotations

from .ompl_log_format import STATUSES
from .ompl_log_format import TYPES as TYPES
from .ompl_log_reader import OmplLog, OmplPlanner, OmplProperty, read_ompl_log
from .ompl_log_writer import _log_text as _log_text  # re-exported for the fuzz tests
from .ompl_log_writer import write_ompl_logs

__all__ = ["STATUSES", "OmplLog", "OmplPlanner", "OmplProperty", "read_ompl_log", "write_ompl_logs"]
