"""Experiment suites: the paper's grid of mazes and primitive sets, and its reproduction."""

from .paper import PAPER_MAPS, PAPER_SEED, PAPER_SETS, paper_figure_number
from .reproduce import reproduce

__all__ = ["PAPER_MAPS", "PAPER_SEED", "PAPER_SETS", "paper_figure_number", "reproduce"]
