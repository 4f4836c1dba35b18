"""Cost-versus-time plots of anytime planning runs."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path as FilePath

import numpy as np

from ..errors import InvalidInputError
from ..planning.result import CostTrace
from .figures import _new_figure, _save_png

__all__ = ["plot_cost_traces", "render_cost_traces"]

_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive")


def render_cost_traces(
    traces: Mapping[str, CostTrace],
    *,
    references: Mapping[str, float] | None = None,
    end_time: float | None = None,
    title: str | None = None,
    ax=None,
    size: tuple[float, float] = (6.4, 4.0),
    dpi: float = 120,
):
    """Draw each trace as a step curve of the best cost against time (log scale).

    Parameters
    ----------
    traces : mapping of str to CostTrace
        Label to trace; an empty trace (no path found) is listed in the legend as such.
    references : mapping of str to float, optional
        Label to a cost drawn as a dashed horizontal line (e.g. the lattice search's cost).
    end_time : float, optional
        Where the curves end on the right; defaults to the last improvement of any trace.
    title : str, optional
    ax : matplotlib.axes.Axes, optional
        Draw into these axes instead of a new figure.
    size, dpi
        Size of a new figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if not traces and not references:
        raise InvalidInputError("nothing to plot: give at least one cost trace or reference cost")
    fig = None
    if ax is None:
        fig = _new_figure(size, dpi)
        ax = fig.add_subplot(1, 1, 1)
    last = max([float(t.times[-1]) for t in traces.values() if len(t)] or [1.0])
    end = max(last * 1.05, float(end_time or 0.0))
    first = min([float(t.times[0]) for t in traces.values() if len(t)] or [end / 100])
    for k, (label, trace) in enumerate(traces.items()):
        color = _COLORS[k % len(_COLORS)]
        if not len(trace):
            ax.plot([], [], color=color, label=f"{label} (no path)")
            continue
        x = np.append(trace.times, end)
        y = np.append(trace.costs, trace.costs[-1])
        ax.step(x, y, where="post", color=color, lw=1.8, label=f"{label}: {trace.costs[-1]:.2f}")
        ax.plot(trace.times[:1], trace.costs[:1], "o", color=color, ms=4)
    for k, (label, cost) in enumerate((references or {}).items()):
        ls = ("--", ":", "-.")[k % 3]  # told apart by their dashes
        ax.axhline(cost, color="0.3", ls=ls, lw=1.2, label=f"{label}: {cost:.2f}")
    ax.set_xscale("log")
    ax.set_xlim(max(first * 0.8, 1e-5), end)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("best path cost")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    if title:
        ax.set_title(title, fontsize=10)
    return fig if fig is not None else ax.figure


def plot_cost_traces(
    traces: Mapping[str, CostTrace], out: str | os.PathLike, *, dpi: float = 120, **kwargs
) -> FilePath:
    """Draw :func:`render_cost_traces` and write it as a PNG, atomically; returns ``out``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> t = CostTrace(np.array([0.01, 0.2]), np.array([5, 900]), np.array([40.0, 31.0]))
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "cost.png"
    >>> plot_cost_traces({"sst": t}, out, references={"lattice": 30.6}).exists()
    True
    """
    fig = render_cost_traces(traces, dpi=dpi, **kwargs)
    return _save_png(fig, out, dpi)
