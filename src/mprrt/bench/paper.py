"""The paper's experiment grid (``shared/paper/FACTS.md``): two mazes, eight primitive sets."""

from __future__ import annotations

PAPER_MAPS = ("maze_small", "maze_large")
PAPER_SETS = ("FIG1", "CAR1", "CAR2", "CAR3", "CAR4", "TURTLE1", "TURTLE2", "TURTLE3")
#: The paper's public code: 6000 iterations, seed 42.
PAPER_ITERATIONS = 6000
PAPER_SEED = 42

# Fig. 1 shows FIG1; Figs. 3 to 9 show CAR1..CAR4 and TURTLE1..TURTLE3, in both mazes.
_FIGURES = {"FIG1": 1, "CAR1": 3, "CAR2": 4, "CAR3": 5, "CAR4": 6, "TURTLE1": 7, "TURTLE2": 8, "TURTLE3": 9}


def paper_figure_number(set_name: str) -> int | None:
    """The paper's figure that shows paths planned with ``set_name`` (None for other sets)."""
    return _FIGURES.get(set_name)
