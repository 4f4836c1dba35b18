"""Options more than one planner has, declared once (:mod:`mprrt.planning.options`): each
function returns a fresh dataclass field, so every planner that has the option names, checks
and describes it in the same words."""

from __future__ import annotations

from typing import Any

from .heuristic import DEFAULT_HEURISTIC_CELL
from .options import Boolean, Interval, option

__all__ = ["goal_bias", "heuristic_cell", "lattice_seed", "state_heading_weight"]


def goal_bias(default: float) -> Any:
    """The probability, in [0, 1), of sampling the goal (``rrt``, ``sst``, ``ao-rrt``)."""
    return option(
        default, Interval(0.0, 1.0, closed="left"), "probability of sampling the goal", label="goal bias"
    )


def state_heading_weight() -> Any:
    """Metres per radian in the state distance ``|dxy| + w |dθ|`` (``sst``, ``ao-rrt``)."""
    return option(
        0.2,
        Interval.at_least(0.0),
        "metres per radian of heading difference in the state distance |dxy| + w |dtheta|",
        label="heading weight",
    )


def heuristic_cell() -> Any:
    """The largest cell of the cost-to-go lower bound (``sst``, ``ao-rrt``, ``lattice``)."""
    return option(
        DEFAULT_HEURISTIC_CELL,
        Interval.positive(),
        "largest cell of the obstacle-aware cost-to-go lower bound (smaller: a quarter of the "
        "robot's inscribed radius)",
        label="heuristic cell",
    )


def lattice_seed() -> Any:
    """Whether to start from the anytime lattice's first path (``sst``, ``ao-rrt``)."""
    return option(
        False,
        Boolean(),
        "start from the anytime lattice's first path (epsilon 3), so that pruning bites at once: "
        "for large maps",
        label="lattice seed",
    )
