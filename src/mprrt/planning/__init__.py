"""Problems, planners and their results."""

from .aorrt import AORRT
from .api import ANYTIME_PLANNERS, DEFAULT_ITERATIONS, PLANNERS, make_planner, plan
from .heuristic import DistanceHeuristic
from .lattice import HybridAStar
from .problem import Goal, Problem
from .result import CostTrace, Path, PlanResult, PlanStats, Status, Tree
from .rrt import MotionPrimitiveRRT
from .sst import StableSparseRRT

__all__ = [
    "ANYTIME_PLANNERS",
    "AORRT",
    "DEFAULT_ITERATIONS",
    "PLANNERS",
    "CostTrace",
    "DistanceHeuristic",
    "Goal",
    "HybridAStar",
    "MotionPrimitiveRRT",
    "Path",
    "PlanResult",
    "PlanStats",
    "Problem",
    "StableSparseRRT",
    "Status",
    "Tree",
    "make_planner",
    "plan",
]
