"""Problems, planners and their results."""

from .aorrt import AORRT
from .api import (
    ANYTIME_PLANNERS,
    DEFAULT_BUDGETS,
    DEFAULT_TIME_LIMIT,
    KEEP_GOING_ITERATIONS,
    PLANNERS,
    default_budget,
    make_planner,
    plan,
)
from .cost import CostModel
from .heuristic import DistanceHeuristic
from .lattice import HybridAStar
from .problem import FREE_START_HEADINGS, MAX_START_HEADINGS, Goal, Problem
from .registry import REGISTRY, PlannerEntry
from .result import CostTrace, Path, PlanResult, PlanStats, Status, Termination, Tree
from .rrt import MotionPrimitiveRRT
from .sst import StableSparseRRT

__all__ = [
    "ANYTIME_PLANNERS",
    "AORRT",
    "DEFAULT_BUDGETS",
    "DEFAULT_TIME_LIMIT",
    "FREE_START_HEADINGS",
    "KEEP_GOING_ITERATIONS",
    "MAX_START_HEADINGS",
    "PLANNERS",
    "REGISTRY",
    "CostModel",
    "CostTrace",
    "DistanceHeuristic",
    "Goal",
    "HybridAStar",
    "MotionPrimitiveRRT",
    "Path",
    "PlanResult",
    "PlanStats",
    "PlannerEntry",
    "Problem",
    "StableSparseRRT",
    "Status",
    "Termination",
    "Tree",
    "default_budget",
    "make_planner",
    "plan",
]
