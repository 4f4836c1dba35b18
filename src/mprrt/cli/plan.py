"""``mprrt plan``: plan a path and write path.json, with its figures and animations beside it."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path as FilePath

from ..errors import InvalidInputError
from .args import (
    MAP_HELP,
    add_force_option,
    add_map_options,
    error_line,
    floats,
    given_map_options,
    load_given_map,
)
from .planner_options import _planner_options

EXIT_FOUND, EXIT_NOT_FOUND, EXIT_BAD_INPUT = 0, 1, 2


def add_parser(sub) -> None:
    p = sub.add_parser("plan", help="plan a path and write path.json and plan.png")
    _problem_options(p)
    add_map_options(p)
    _scenario_options(p)
    _budget_options(p)
    _output_options(p)
    add_force_option(p)
    p.set_defaults(planner_options=_planner_options(p))


def _problem_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--map", required=True, help=MAP_HELP)
    p.add_argument("--primitives", required=True, help="built-in set name or a .yaml primitive file")
    p.add_argument(
        "--start",
        help="X,Y,YAW (radians, or e.g. 90deg), or X,Y for a free start heading (the planner picks "
        "it); default: the map's start",
    )
    p.add_argument("--goal", help="X,Y or X,Y,YAW; default: the map's goal")
    p.add_argument("--goal-tolerance", type=float, default=0.5, help="goal radius (default 0.5)")
    p.add_argument("--heading-tolerance", type=float, help="goal heading tolerance in degrees (default 15)")
    p.add_argument("--robot-radius", type=float, help="robot disc radius (default 0.5)")
    p.add_argument(
        "--footprint",
        help="a polygon robot instead of a disc: 'x1,y1;x2,y2;...' in metres (x forward, y left), or a "
        "YAML/JSON file holding the vertices (nav2's footprint parameter style too)",
    )
    p.add_argument(
        "--reverse-penalty", type=float, default=1.0, help="cost multiplier of reverse primitives (default 1)"
    )
    p.add_argument(
        "--gear-change-penalty",
        type=float,
        default=0.0,
        help="cost added at each change between forward and reverse (default 0)",
    )
    p.add_argument(
        "--rescale-primitives",
        action="store_true",
        help="scale a lattice primitive file (nav2, SBPL) to the map's resolution instead of refusing it",
    )


def _scenario_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--scenario",
        help="a MovingAI .scen file: plan its problem --index (start and goal; the start heading is "
        "left to the planner)",
    )
    p.add_argument("--index", type=int, help="which problem of --scenario, counting from 0")


def _budget_options(p: argparse.ArgumentParser) -> None:
    from ..planning import (
        ANYTIME_PLANNERS,
        DEFAULT_BUDGETS,
        DEFAULT_TIME_LIMIT,
        KEEP_GOING_ITERATIONS,
        PLANNERS,
    )

    p.add_argument(
        "--planner",
        default="rrt",
        choices=list(PLANNERS),
        help=", ".join(f"{name} ({entry.summary})" for name, entry in PLANNERS.items()) + "; default rrt",
    )
    capped = ", ".join(f"{k} {n:,}" for k, (n, _) in DEFAULT_BUDGETS.items() if n is not None)
    timed = " and ".join(k for k, (n, _) in DEFAULT_BUDGETS.items() if n is None)
    p.add_argument(
        "--max-iterations",
        type=int,
        help=f"iteration budget; lattice: expansions (without either budget: {capped}, "
        f"rrt --keep-going {KEEP_GOING_ITERATIONS:,}; {timed} have no cap)",
    )
    p.add_argument(
        "--time-limit",
        type=float,
        help="wall-clock budget in seconds; alone, only the clock binds "
        f"(without either budget: {timed} {DEFAULT_TIME_LIMIT:g} s, the others none)",
    )
    p.add_argument(
        "--plot-cost",
        action="store_true",
        help=f"also write cost.png: the best cost over time ({', '.join(ANYTIME_PLANNERS)})",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--keep-going", action="store_true", help="use the whole budget, return the cheapest path")


def _output_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="results", help="output directory (default results)")
    p.add_argument("--no-figure", action="store_true", help="write path.json only")
    p.add_argument("--animate", action="store_true", help="also write robot.gif: the robot driving the path")
    p.add_argument("--show-tree", action="store_true", help="draw the tree, faint, behind the animation")
    p.add_argument("--show-growth", action="store_true", help="also write growth.gif: the tree growing")
    p.add_argument(
        "--mp4", action="store_true", help="write the animations as .mp4 (needs ffmpeg on the PATH)"
    )


def run(args: argparse.Namespace) -> int:
    from .. import plan
    from ..outputs import OutputSet
    from ..planning import ANYTIME_PLANNERS, Status, make_planner

    problem, scenario = _problem(args)
    options = {name: getattr(args, name) for name in args.planner_options if getattr(args, name) is not None}
    planner = make_planner(args.planner, **options)  # a bad option fails here, before anything runs
    if args.plot_cost and args.planner not in ANYTIME_PLANNERS:
        raise InvalidInputError(
            f"--plot-cost draws how the cost improves over time, and {args.planner!r} returns one path: "
            f"use --planner {' or '.join(ANYTIME_PLANNERS)}"
        )
    _check_ffmpeg(args.mp4)  # before planning: a missing ffmpeg must not leave half the outputs
    # Every output is checked before planning and put in place only when all are drawn, the path
    # file last, so that a new path.json always has its own run's figures beside it (OutputSet).
    files = _output_files(args)
    outputs = OutputSet(f for f in files.values() if f is not None)
    result = plan(problem, planner, max_iterations=args.max_iterations, time_limit=args.time_limit,
                  seed=args.seed, keep_going=args.keep_going)  # fmt: skip
    if result.status in (Status.INVALID_START, Status.INVALID_GOAL):
        print(error_line(result.message), file=sys.stderr)  # bad input: nothing is written
        return EXIT_BAD_INPUT
    _write_outputs(args, result, files, outputs)
    written = [files["path"], *(f for f in outputs.written if f != files["path"])]  # the path file first
    # Loading the cached core takes a fraction of a second; only a real compile is worth a word.
    compiled = (
        f" (compiled the planning core first: {result.compile_s:.1f} s)" if result.compile_s > 1.0 else ""
    )
    optimum = (
        ""
        if scenario is None
        else f"; scenario {args.index} optimal grid length {scenario.optimal_length_on(problem.world):.3f} (8-connected)"
    )
    print(f"{result.summary()}{optimum}{compiled} -> {', '.join(str(w) for w in written)}")
    return EXIT_FOUND if result.found else EXIT_NOT_FOUND


def _problem(args: argparse.Namespace):
    """The problem the command line describes, and the scenario it came from (or None)."""
    from .. import Goal, Problem, fit_to_map, resolve_primitive_set

    world = load_given_map(args.map, args)
    # A MovingAI scenario gives the start (its heading left to the planner) and the goal.
    scenario = _scenario(args, world)
    default_start = world.start if scenario is None else scenario.start_point(world).tolist()
    default_goal = world.goal if scenario is None else scenario.goal_point(world).tolist()
    pset = resolve_primitive_set(args.primitives)
    # An empty --start or --goal is a mistake, not a request for the map's default.
    # X,Y (two numbers) leaves the start heading free: the Problem seeds a root per candidate.
    start = floats(args.start, "--start", (3, 2)) if args.start is not None else default_start
    if start is None:
        raise InvalidInputError(f"map {args.map!r} has no default start: give --start X,Y,YAW or X,Y")
    goal_xy = floats(args.goal, "--goal", (2, 3)) if args.goal is not None else default_goal
    if goal_xy is None:
        raise InvalidInputError(f"map {args.map!r} has no default goal: give --goal X,Y[,YAW]")
    heading_tol = None if args.heading_tolerance is None else math.radians(args.heading_tolerance)
    goal = Goal.from_array(goal_xy, tolerance=args.goal_tolerance, yaw_tolerance=heading_tol)
    pset = fit_to_map(pset, world, rescale=args.rescale_primitives, source=str(args.primitives))
    problem = Problem(world, pset, start, goal, robot=_robot(args), reverse_penalty=args.reverse_penalty,
                      gear_change_penalty=args.gear_change_penalty)  # fmt: skip
    return problem, scenario


def _scenario(args: argparse.Namespace, world):
    """The problem ``--index`` of ``--scenario``, checked against ``world``; None without them."""
    from .. import pick_scenario

    if args.scenario is None:
        if args.index is not None:
            raise InvalidInputError("--index picks a problem of a --scenario file: give --scenario FILE")
        return None
    given = [flag for flag, value in (("--start", args.start), ("--goal", args.goal)) if value is not None]
    if given:
        raise InvalidInputError(f"--scenario gives the start and the goal: leave out {' and '.join(given)}")
    return pick_scenario(args.scenario, args.index, world, names=("--scenario", "--index"))


def _robot(args: argparse.Namespace):
    """The disc of ``--robot-radius`` (0.5 by default) or the polygon of ``--footprint``; a
    footprint warning (its reference point outside it) is one line on stderr."""
    import warnings

    from .. import Robot
    from ..footprint import footprint_robot
    from ..robot import DEFAULT_ROBOT_RADIUS

    if args.footprint is None:
        return Robot.disc(DEFAULT_ROBOT_RADIUS if args.robot_radius is None else args.robot_radius)
    if args.robot_radius is not None:
        raise InvalidInputError("give --robot-radius (a disc) or --footprint (a polygon), not both")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = footprint_robot(args.footprint)
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    return robot


def _check_ffmpeg(wanted: bool) -> None:
    import shutil

    if wanted and shutil.which("ffmpeg") is None:
        raise InvalidInputError(
            "--mp4 needs ffmpeg, and ffmpeg is not on the PATH: leave out --mp4 to write GIFs"
        )


def _output_files(args: argparse.Namespace) -> dict[str, FilePath | None]:
    """The files the command writes (None: not asked for), by what they hold."""
    out = FilePath(args.out)
    suffix = ".mp4" if args.mp4 else ".gif"
    return {
        "figure": None if args.no_figure else out / "plan.png",
        "cost": out / "cost.png" if args.plot_cost else None,
        "robot": out / f"robot{suffix}" if args.animate else None,
        "growth": out / f"growth{suffix}" if args.show_growth else None,
        "path": out / "path.json",
    }


def _write_outputs(args: argparse.Namespace, result, files: dict, outputs) -> None:
    """Draw every output into its staged file, the path file last; all appear together."""
    from .. import save_plan

    progress = sys.stderr.isatty()
    # The writers pick the format by suffix, which a staged temporary file keeps.
    with outputs:
        if files["figure"] is not None:
            from ..viz import plot_plan

            with outputs.stage(files["figure"]) as tmp:
                plot_plan(result, tmp)
        if files["cost"] is not None:
            from ..viz import plot_cost_traces

            label = f"{args.planner}, seed {result.stats.seed}"
            title = f"{FilePath(str(args.map)).stem} / {result.primitives.name}: best cost over time"
            with outputs.stage(files["cost"]) as tmp:
                plot_cost_traces({label: result.trace}, tmp, title=title, end_time=result.stats.time_s)
        if files["robot"] is not None and result.path is not None:
            from ..viz import animate_path

            with outputs.stage(files["robot"]) as tmp:
                animate_path(result, tmp, show_tree=args.show_tree, progress=progress)
        if files["growth"] is not None:
            from ..viz import animate_growth

            with outputs.stage(files["growth"]) as tmp:
                animate_growth(result, tmp, progress=progress)
        with outputs.stage(files["path"]) as tmp:
            save_plan(result, tmp, map_label=str(args.map), map_options=given_map_options(args))
