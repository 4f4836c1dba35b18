"""The report's figures, per experiment: time to first path, success and best cost against time."""

from __future__ import annotations

import hashlib
import re
from collections.abc import Mapping, Sequence
from pathlib import Path as FilePath
from typing import Any

from .report_numbers import _steps
from .report_summary import ExperimentSummary, _by_planner

#: Figure size (inches) and resolution: 768 x 480 pixels.
FIGURE_SIZE = (6.4, 4.0)
FIGURE_DPI = 120
#: Most time points a cost-against-time curve is evaluated at (all its steps, up to this many).
_MAX_CURVE_POINTS = 600


# --- figures ------------------------------------------------------------------------------------


def safe_name(text: str) -> str:
    """A file name made of ``text``: letters, digits, ``.``, ``_`` and ``-`` only.

    >>> safe_name("maze512-32-9/nav2 ackermann")
    'maze512-32-9-nav2-ackermann'
    """
    name = re.sub(r"[^A-Za-z0-9._-]+", "-", text).strip("-.")[:80]
    return name or "experiment"


def _file_names(experiments: Sequence[str]) -> dict[str, str]:
    """A distinct safe name per experiment (two may clean up alike: ``a/b`` and ``a-b``)."""
    names: dict[str, str] = {}
    taken: set[str] = set()
    for exp in experiments:
        name = safe_name(exp)
        if name in taken:
            name = f"{name}-{hashlib.sha256(exp.encode()).hexdigest()[:8]}"
        taken.add(name)
        names[exp] = name
    return names


def _colors(n: int) -> list[str]:
    from ..viz.cost import _COLORS

    return [_COLORS[k % len(_COLORS)] for k in range(n)]


def _empty_note(ax, text: str) -> None:
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="0.4")


def _plot_first_times(exp: ExperimentSummary, out: FilePath) -> FilePath:
    from ..viz.figures import _new_figure, _save_png

    fig = _new_figure(FIGURE_SIZE, FIGURE_DPI)
    ax = fig.add_subplot(1, 1, 1)
    planners = exp.planners
    colors = _colors(len(planners))
    filled = [(k, p) for k, p in enumerate(planners) if p.success_times]
    # Few runs: each drawn as a dot (no separate outlier markers); many: the box's own outliers.
    dots = max([len(p.success_times) for _, p in filled] or [0]) <= 50
    if filled:
        boxes = ax.boxplot(
            [list(p.success_times) for _, p in filled], positions=[k + 1 for k, _ in filled],
            widths=0.6, patch_artist=True, showfliers=not dots,
        )  # fmt: skip
        for box, (k, _) in zip(boxes["boxes"], filled, strict=True):
            box.set_facecolor(colors[k])
            box.set_alpha(0.6)
        for median in boxes["medians"]:
            median.set_color("black")
        for k, p in filled if dots else ():  # the runs themselves: a box of two runs says little alone
            ax.plot([k + 1] * len(p.success_times), p.success_times, "o", color="0.2", ms=3, alpha=0.7)
        every = [t for _, p in filled for t in p.success_times]
        low, high = min(every), max(every)
        if low > 0 and high / low > 30:  # a wide spread: seconds on a log scale
            ax.set_yscale("log")
    else:
        _empty_note(ax, "no valid path in any run")
    ax.set_xticks(range(1, len(planners) + 1))
    ax.set_xticklabels([f"{p.label}\n{p.successes}/{p.runs}" for p in planners], fontsize=8)
    ax.set_xlim(0.4, len(planners) + 0.6)
    ax.set_ylabel("time to first valid path (s)")
    ax.grid(True, axis="y", which="both", alpha=0.3)
    ax.set_title(f"{exp.experiment}: time to first path (successful runs)", fontsize=10)
    fig.tight_layout()
    return _save_png(fig, out, FIGURE_DPI)


def _plot_success(exp: ExperimentSummary, out: FilePath) -> FilePath:
    from ..viz.figures import _new_figure, _save_png

    fig = _new_figure(FIGURE_SIZE, FIGURE_DPI)
    ax = fig.add_subplot(1, 1, 1)
    end = max([exp.horizon] + [t for p in exp.planners for t in p.success_times])
    for p, color in zip(exp.planners, _colors(len(exp.planners)), strict=True):
        x = [0.0, *p.success_times, end]
        y = [0.0, *[(k + 1) / p.runs for k in range(len(p.success_times))]]
        y.append(y[-1])
        ax.step(x, y, where="post", color=color, lw=1.8, label=f"{p.label}: {p.successes}/{p.runs}")
    ax.set_xlim(0.0, end)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("fraction of runs with a valid path")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(f"{exp.experiment}: success against time", fontsize=10)
    fig.tight_layout()
    return _save_png(fig, out, FIGURE_DPI)


def _cost_curves(runs_by_planner, end: float):
    """Per planner: (grid, p25, median, p75, n) of best costs over all its runs at each time.

    A run without a valid path by then counts as an infinite cost, so each quantile is the cost
    that share of the runs had reached by then (infinite until enough runs have a path), and it
    never rises: a run finding its first, costly path cannot lift the median as it would over
    only the runs with a path.
    """
    import numpy as np

    steps = {label: [_steps(r) for r in runs] for label, runs in runs_by_planner}
    points = sorted({t for s in steps.values() for ts, _ in s for t in ts if t > 0} | {end})
    if len(points) > _MAX_CURVE_POINTS:
        points = sorted(set(np.geomspace(points[0], points[-1], _MAX_CURVE_POINTS).tolist()) | {end})
    grid = np.asarray(points, dtype=float)
    curves = {}
    for label, runs in steps.items():
        rows = []
        for ts, cs in runs:
            if not ts:
                rows.append(np.full(grid.size, np.inf))
                continue
            idx = np.searchsorted(np.asarray(ts), grid, side="right") - 1
            values = np.where(idx >= 0, np.asarray(cs)[np.maximum(idx, 0)], np.inf)
            rows.append(values)
        m = np.vstack(rows) if rows else np.full((0, grid.size), np.inf)
        n = np.isfinite(m).sum(axis=0)
        if not n.any():
            curves[label] = None
            continue
        # Order statistics, not interpolation: infinities take part without giving NaN.
        q = np.quantile(m, [0.25, 0.5, 0.75], axis=0, method="inverted_cdf")
        curves[label] = (grid, q[0], q[1], q[2], n)
    return curves


def _plot_cost(exp: ExperimentSummary, runs: Sequence[Mapping[str, Any]], out: FilePath) -> FilePath:
    import numpy as np

    from ..viz.figures import _new_figure, _save_png

    fig = _new_figure(FIGURE_SIZE, FIGURE_DPI)
    ax = fig.add_subplot(1, 1, 1)
    groups = {label: rs for label, _, rs in _by_planner(runs)}
    end = max([exp.horizon] + [t for r in runs for t in _steps(r)[0]])
    curves = _cost_curves([(p.label, groups[p.label]) for p in exp.planners], end)
    drawn = False
    first = end
    top = 0.0
    bands = []
    for p, color in zip(exp.planners, _colors(len(exp.planners)), strict=True):
        curve = curves.get(p.label)
        if curve is None:
            ax.plot([], [], color=color, label=f"{p.label} (no valid path)")
            continue
        grid, lo, mid, hi, _ = curve
        ok = np.isfinite(mid)
        if not ok.any():  # fewer than half of its runs ever had a path
            ax.plot([], [], color=color, label=f"{p.label} (most runs: no valid path)")
            continue
        first = min(first, float(grid[ok][0]))
        top = max(top, float(np.max(np.where(np.isfinite(hi), hi, mid)[ok])))
        if p.anytime:
            ax.step(grid[ok], mid[ok], where="post", color=color, lw=1.8, label=p.label)
            bands.append((grid[ok], lo[ok], hi[ok], color))
        else:
            ax.step(
                grid[ok], mid[ok], where="post", color=color, lw=1.4, ls="--", label=f"{p.label} (one-shot)"
            )
        drawn = True
    for grid_ok, lo, hi, color in bands:
        # Until three runs in four have a path the band's top is infinite: it reaches the frame.
        hi = np.where(np.isfinite(hi), hi, top * 1.05)
        ax.fill_between(grid_ok, lo, hi, step="post", color=color, alpha=0.2, lw=0)
    if drawn:
        ax.set_ylim(top=top * 1.05)
        ax.set_xscale("log")
        ax.set_xlim(max(first * 0.8, 1e-6), end * 1.05)
        ax.legend(fontsize=8, loc="upper right")
    else:
        _empty_note(ax, "no valid path in any run")
        ax.set_xlim(0.0, end)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("best path cost: median and p25 to p75")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title(f"{exp.experiment}: best cost against time, over all runs (none yet: infinite)", fontsize=10)
    fig.tight_layout()
    return _save_png(fig, out, FIGURE_DPI)
