"""mprrt: kinodynamically feasible paths from motion primitives and a Rapidly-exploring Random Tree.

The public API is re-exported here; importing :mod:`mprrt` loads neither numba nor matplotlib
(planning loads numba; figures load matplotlib).

Examples
--------
>>> import mprrt
>>> world = mprrt.load_map("maze_small")
>>> problem = mprrt.Problem(world, mprrt.builtin_set("CAR1"), world.start, world.goal)
>>> mprrt.plan(problem, seed=0).found
True
"""

from .errors import InvalidInputError, MapFormatError, MprrtError, PrimitiveError
from .pathfile import load_plan, save_plan
from .planning import (
    CostModel,
    CostTrace,
    Goal,
    Path,
    PlanResult,
    PlanStats,
    Problem,
    Status,
    Termination,
    Tree,
    plan,
)
from .planning.inputs import fit_to_map, pick_scenario
from .primitives import (
    BUILTIN_SETS,
    MotionPrimitive,
    PrimitiveSet,
    builtin_set,
    car_set,
    load_primitive_set,
    resolve_primitive_set,
    save_primitive_set,
    turtle_set,
)
from .robot import Robot
from .validate import ValidationReport, validate, validate_document, validate_path
from .world import BUILTIN_MAPS, OccupancyGrid, Scenario, Wall, World, load_map, load_scenarios, save_map


def warmup(*planners: str) -> float:
    """Compile the planning core ahead of time (or load it from the cache); returns seconds.

    With planner names (``"rrt"``, ``"rrt-faithful"``, ``"sst"``, ``"ao-rrt"``, ``"lattice"``)
    only their kernels, otherwise every planner's. Planning calls this itself before starting
    its clock, so it is only needed to move the one-off compile out of the first plan. It loads
    numba, which ``import mprrt`` does not. A damaged cache file has its kernel's files deleted
    and that kernel compiled afresh (all of the cache, if it fails again), with a
    :class:`mprrt.planning.warmup.CacheWarning`.
    """
    from .planning.warmup import warmup as _warmup

    return _warmup(*planners)


__version__ = "0.1.0"

__all__ = [
    "BUILTIN_MAPS",
    "BUILTIN_SETS",
    "CostModel",
    "CostTrace",
    "Goal",
    "InvalidInputError",
    "MapFormatError",
    "MotionPrimitive",
    "MprrtError",
    "OccupancyGrid",
    "Path",
    "PlanResult",
    "PlanStats",
    "PrimitiveError",
    "PrimitiveSet",
    "Problem",
    "Robot",
    "Scenario",
    "Status",
    "Termination",
    "Tree",
    "ValidationReport",
    "Wall",
    "World",
    "__version__",
    "builtin_set",
    "car_set",
    "fit_to_map",
    "load_map",
    "load_plan",
    "load_primitive_set",
    "load_scenarios",
    "pick_scenario",
    "plan",
    "resolve_primitive_set",
    "save_map",
    "save_plan",
    "save_primitive_set",
    "turtle_set",
    "validate",
    "validate_document",
    "validate_path",
    "warmup",
]
