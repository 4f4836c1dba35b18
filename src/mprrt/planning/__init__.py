"""Problems, planners and their results."""

from .api import DEFAULT_ITERATIONS, PLANNERS, make_planner, plan
from .problem import Goal, Problem
from .result import Path, PlanResult, PlanStats, Status, Tree
from .rrt import MotionPrimitiveRRT

__all__ = [
    "DEFAULT_ITERATIONS",
    "PLANNERS",
    "Goal",
    "MotionPrimitiveRRT",
    "Path",
    "PlanResult",
    "PlanStats",
    "Problem",
    "Status",
    "Tree",
    "make_planner",
    "plan",
]
