"""The ``mprrt`` command line: a thin layer over the public API.

Exit codes: 0 path found, 1 no path within the budget, 2 bad input (one line on stderr), 141
stdout closed by its reader (as if killed by SIGPIPE; nothing printed), 130 interrupted by Ctrl-C
(one line on stderr; no output half written).
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import math
import os
import shlex
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path as FilePath

from . import __version__
from .errors import InvalidInputError, MprrtError

EXIT_FOUND, EXIT_NOT_FOUND, EXIT_BAD_INPUT = 0, 1, 2
EXIT_BROKEN_PIPE = 128 + 13  # as if killed by SIGPIPE (13), the shell's convention
EXIT_INTERRUPTED = 128 + 2  # Ctrl-C, as if killed by SIGINT (2)

# Options whose values may start with "-" (negative coordinates).
_VECTOR_OPTIONS = ("--start", "--goal", "--footprint")


class _ArgumentParser(argparse.ArgumentParser):
    """Reports usage errors as one line and exit code 2."""

    def error(self, message: str):  # type: ignore[override]
        raise _UsageError(f"{self.prog}: {message}")


class _UsageError(Exception):
    pass


def _floats(text: str, what: str, sizes: tuple[int, ...]) -> list[float]:
    """Parse ``"x,y[,yaw]"``; a trailing ``deg`` on the last value means degrees."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) not in sizes:
        want = " or ".join({2: "X,Y", 3: "X,Y,YAW"}[n] for n in sizes)
        raise InvalidInputError(f"{what} must be {want}, got {text!r}")
    values = []
    for i, part in enumerate(parts):
        degrees = i == 2 and part.lower().endswith("deg")
        try:
            v = float(part[:-3] if degrees else part)
        except ValueError:
            raise InvalidInputError(f"{what}: {part!r} is not a number (in {text!r})") from None
        if not math.isfinite(v):
            raise InvalidInputError(f"{what}: {part!r} must be finite (in {text!r})")
        values.append(math.radians(v) if degrees else v)
    return values


def _shown(value: object) -> str:
    """A default as a help text shows it."""
    if isinstance(value, bool):
        return "on" if value else "off"
    return repr(value) if isinstance(value, float) else str(value)


def _field_default(f: dataclasses.Field) -> object:
    return f.default_factory() if f.default is dataclasses.MISSING else f.default  # type: ignore[misc]


def _option_help(uses: list[tuple[str, dataclasses.Field]]) -> str:
    """One option's help: its text from the field's metadata and what it must be (its declared
    constraint, but for a bool), then the planners that take it with their defaults, e.g.
    ``...; a finite number in [0, 1) (rrt 0.1; sst, ao-rrt 0.05)`` or ``... (sst; default 1.0)``."""
    from .planning.options import Boolean, constraint_of, describe

    by_text: dict[str, dict[str, list[str]]] = {}
    for planner, f in uses:
        words = "" if isinstance(constraint_of(f), Boolean) else describe([f])  # a flag needs none
        text = by_text.setdefault(f.metadata["help"] + (f"; {words}" if words else ""), {})
        text.setdefault(_shown(_field_default(f)), []).append(planner)
    parts = []
    for text, by_default in by_text.items():
        if len(by_default) == 1:
            ((default, planners),) = by_default.items()
            where = f"{', '.join(planners)}; default {default}"
        else:
            where = "; ".join(f"{', '.join(planners)} {default}" for default, planners in by_default.items())
        parts.append(f"{text} ({where})")
    return "; ".join(parts).replace("%", "%%")  # argparse formats help with %


def _planner_options(parser: argparse.ArgumentParser) -> tuple[str, ...]:
    """Add a flag for every planner option, from the registry's planner classes: one flag per
    dataclass field (``goal_bias`` -> ``--goal-bias``, or the field's ``metadata["flag"]``), typed
    as the field, ``--X/--no-X`` for a bool. No flag has a default of its own: an option is
    passed only when given, so the planner's default applies. Returns the option names."""
    import functools
    import typing

    from .planning.options import parse_text
    from .planning.registry import REGISTRY

    uses: dict[str, list[tuple[str, dataclasses.Field]]] = {}
    kinds: dict[str, set[type]] = {}
    for entry in REGISTRY.values():
        hints = typing.get_type_hints(entry.cls)
        for f in entry.fields():
            uses.setdefault(f.name, []).append((entry.name, f))
            kinds.setdefault(f.name, set()).add(hints[f.name])
    group = parser.add_argument_group(
        "planner options", "each for the planners named; without the flag, the planner's default applies"
    )
    for name, taken in uses.items():
        flags = {f.metadata.get("flag", "--" + name.replace("_", "-")) for _, f in taken}
        if len(flags) != 1 or len(kinds[name]) != 1:
            raise TypeError(f"planner option {name!r} is declared differently by {[p for p, _ in taken]}")
        flag, kind = flags.pop(), kinds[name].pop()
        if kind is bool:
            action = argparse.BooleanOptionalAction
            group.add_argument(flag, dest=name, action=action, default=None, help=_option_help(taken))
        elif kind in (int, float):
            # Read by the field's constraint, which refuses nothing: the planner then says what
            # is wrong with the value, in the words the API and a bench config use.
            parse = functools.partial(parse_text, taken[0][1])
            group.add_argument(flag, dest=name, type=parse, help=_option_help(taken))
        else:
            raise TypeError(f"planner option {name!r}: the command line takes int, float or bool, not {kind}")
    return tuple(uses)


def _build_parser() -> _ArgumentParser:
    from .planning.api import ANYTIME_PLANNERS, DEFAULT_BUDGETS, DEFAULT_TIME_LIMIT, KEEP_GOING_ITERATIONS
    from .planning.registry import REGISTRY

    parser = _ArgumentParser(
        prog="mprrt",
        description="Kinodynamically feasible path planning with motion primitives and RRT.",
    )
    parser.add_argument("--version", action="version", version=f"mprrt {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_ArgumentParser)

    p = sub.add_parser("plan", help="plan a path and write path.json and plan.png")
    p.add_argument("--map", required=True, help=_MAP_HELP)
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
    _map_options(p)
    p.add_argument(
        "--scenario",
        help="a MovingAI .scen file: plan its problem --index (start and goal; the start heading is "
        "left to the planner)",
    )
    p.add_argument("--index", type=int, help="which problem of --scenario, counting from 0")
    p.add_argument(
        "--planner",
        default="rrt",
        choices=list(REGISTRY),
        help=", ".join(f"{name} ({entry.summary})" for name, entry in REGISTRY.items()) + "; default rrt",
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
    p.add_argument("--out", default="results", help="output directory (default results)")
    p.add_argument("--no-figure", action="store_true", help="write path.json only")
    p.add_argument("--animate", action="store_true", help="also write robot.gif: the robot driving the path")
    p.add_argument("--show-tree", action="store_true", help="draw the tree, faint, behind the animation")
    p.add_argument("--show-growth", action="store_true", help="also write growth.gif: the tree growing")
    p.add_argument(
        "--mp4", action="store_true", help="write the animations as .mp4 (needs ffmpeg on the PATH)"
    )
    _force_option(p)
    p.set_defaults(planner_options=_planner_options(p))

    an = sub.add_parser("animate", help="animate the robot driving a path file")
    an.add_argument("path_file", metavar="PATH.json")
    an.add_argument("--out", required=True, help="output .gif (or .mp4, with ffmpeg on the PATH)")
    an.add_argument("--map", help="the map the path was planned on (default: the file's 'map')")
    _map_options(an)
    _animation_options(an)
    _force_option(an)

    prims = sub.add_parser("primitives", help="list, generate or draw primitive sets")
    psub = prims.add_subparsers(dest="action", required=True, parser_class=_ArgumentParser)
    psub.add_parser("list", help="list the built-in sets")
    show = psub.add_parser("show", help="draw a set to a PNG, one panel per start heading")
    show.add_argument(
        "spec", metavar="NAME|FILE", help="built-in set name or a .yaml, nav2 .json or SBPL .mprim file"
    )
    show.add_argument("--out", required=True, help="output PNG")
    _force_option(show)
    _generate_options(psub)

    maps = sub.add_parser("maps", help="list, export, draw or convert maps")
    msub = maps.add_subparsers(dest="action", required=True, parser_class=_ArgumentParser)
    msub.add_parser("list", help="list the built-in maps")
    mshow = msub.add_parser("show", help="draw any readable map to a PNG")
    mshow.add_argument("map", metavar="MAP", help=_MAP_HELP)
    mshow.add_argument("--out", required=True, help="output PNG")
    _map_options(mshow)
    _force_option(mshow)
    convert = msub.add_parser(
        "convert", help="write any readable map in mprrt's YAML format (a grid as a PNG beside it)"
    )
    convert.add_argument("map", metavar="MAP", help=_MAP_HELP)
    convert.add_argument("--out", required=True, help="output .yaml (a grid goes to a .png of the same name)")
    _map_options(convert)
    _force_option(convert)
    export = msub.add_parser("export", help="write a map to a file (a .txt vertex file or YAML)")
    export.add_argument("name", metavar="NAME", help="built-in map name (see maps list)")
    export.add_argument("--out", required=True, help="output file")
    export.add_argument(
        "--format",
        choices=["txt", "yaml"],
        help="txt: the paper's vertex list (one closed wall only); yaml: the full map "
        "(default: from the --out suffix, .txt, .yaml or .yml)",
    )
    _force_option(export)

    sub.add_parser("warmup", help="compile the planning core now (it is cached for later runs)")

    rep = sub.add_parser("reproduce", help="run the paper's experiment grid and write a report")
    rep.add_argument("--out", required=True, help="output directory")
    rep.add_argument(
        "--seeds", type=int, default=5, help="default-planner runs per configuration (default 5)"
    )
    rep.add_argument("--jobs", type=int, help="worker processes (default: every core; at most 4 per core)")
    rep.add_argument("--maps", help="comma-separated subset of maze_small,maze_large")
    rep.add_argument("--sets", help="comma-separated subset of the built-in sets")
    rep.add_argument("--no-animations", action="store_true", help="skip the animations")
    _force_option(rep)

    bench = sub.add_parser(
        "bench",
        help="run a benchmark sweep from a config (maps x sets x planners x seeds) and report it",
        description="mprrt bench CONFIG.yaml --out DIR runs a sweep (resuming what DIR/runs.jsonl "
        "lacks); mprrt bench report DIR rebuilds DIR's report from its runs.jsonl; mprrt bench "
        "reproduce --out DIR runs the paper's grid (as mprrt reproduce).",
    )
    bench.add_argument("config", metavar="CONFIG", help="a config file, 'reproduce', or 'report' (then DIR)")
    bench.add_argument("folder", metavar="DIR", nargs="?", help="with 'report': the sweep's folder")
    bench.add_argument("--out", help="output folder: runs.jsonl, REPORT.md, figures/, ompl/")
    where = bench.add_mutually_exclusive_group()
    where.add_argument(
        "--jobs", type=int, help="local worker processes (default: every core; at most 4 per core)"
    )
    where.add_argument(
        "--dask", metavar="ADDRESS", help="a Dask scheduler, e.g. tcp://host:8786 ([dask] extra)"
    )
    where.add_argument(
        "--dask-local", type=int, metavar="N", help="a local Dask cluster of N workers (at most 4 per core)"
    )
    bench.add_argument(
        "--retry-failed", action="store_true", help="run again the runs recorded as error, timeout or crashed"
    )
    bench.add_argument("--times", help="report: comma-separated seconds for the cost quantiles")
    bench.add_argument("--no-progress", action="store_true", help="no progress bar")
    _force_option(bench)

    val = sub.add_parser("validate", help="check a path file against a map, independently of the planner")
    val.add_argument("path_file", metavar="PATH.json")
    val.add_argument(
        "--map",
        required=True,
        help="the map the path was planned on (read with the options the file records, if it is the same)",
    )
    _map_options(val)
    return parser


def _generate_options(psub) -> None:
    from .primitives.lattice_generator import MAX_HEADINGS, MODELS

    gen = psub.add_parser(
        "generate", help="generate lattice primitives for a robot (every motion ends on a cell)"
    )
    gen.add_argument(
        "--model",
        required=True,
        choices=list(MODELS),
        help="ackermann: forward straights and arcs; diff: also turns in place; omni: also slides",
    )
    gen.add_argument("--turning-radius", required=True, type=float, help="smallest arc radius, map units")
    gen.add_argument("--resolution", required=True, type=float, help="lattice cell size (the costmap's)")
    gen.add_argument(
        "--headings",
        type=int,
        default=16,
        help=f"number of start headings, a multiple of 4 up to {MAX_HEADINGS} (default 16)",
    )
    gen.add_argument("--reverse", action="store_true", help="also drive every moving primitive in reverse")
    gen.add_argument(
        "--in-place",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="turns in place to the neighbouring headings (default: diff and omni yes, ackermann no)",
    )
    gen.add_argument(
        "--straight-length", type=float, help="least length of a straight (default: radius * 2 pi / headings)"
    )
    gen.add_argument("--name", help="the set's name (default from the model and its numbers)")
    gen.add_argument(
        "--out", required=True, help="output file: .json (nav2), .mprim (SBPL) or .yaml (mprrt's own)"
    )
    _force_option(gen)


def _force_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--force",
        action="store_true",
        help="write even over one of the command's inputs, or over an existing file the command "
        "line does not name (the image beside a map YAML); refused without it",
    )


def _named_outputs(args: argparse.Namespace) -> tuple[list[str], list[str]]:
    """The output files and the output folders the command line names: what a command may
    replace (see :mod:`mprrt._guard`)."""
    out = getattr(args, "out", None)
    if args.command in ("plan", "reproduce"):
        return [], [out]
    if args.command == "bench":
        folder = out if out is not None else args.folder
        return [], [] if folder is None else [folder]
    return ([] if out is None else [out]), []


def _animation_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--fps", type=float, default=25.0, help="frames per second (default 25)")
    parser.add_argument(
        "--speed", type=float, default=2.0, help="driving speed, map units a second (default 2)"
    )
    parser.add_argument(
        "--turn-speed", type=float, default=180.0, help="in-place turn speed, deg/s (default 180)"
    )
    parser.add_argument("--size", type=float, default=6.0, help="figure size in inches (default 6)")
    parser.add_argument("--dpi", type=float, default=100.0, help="dots per inch (default 100)")
    parser.add_argument("--max-frames", type=int, default=600, help="frame limit; playback speeds up to fit")


def _animation_kwargs(args: argparse.Namespace) -> dict:
    return {
        "fps": args.fps,
        "speed": args.speed,
        "turn_speed": math.radians(args.turn_speed),
        "size": (args.size, args.size),
        "dpi": args.dpi,
        "max_frames": args.max_frames,
        "progress": sys.stderr.isatty(),
    }


def _check_ffmpeg(wanted: bool) -> None:
    import shutil

    if wanted and shutil.which("ffmpeg") is None:
        raise InvalidInputError(
            "--mp4 needs ffmpeg, and ffmpeg is not on the PATH: leave out --mp4 to write GIFs"
        )


_MAP_HELP = (
    "built-in map name, a .yaml map (mprrt's own or a ROS map_server YAML), a MovingAI .map grid "
    "or a .txt vertex file"
)


def _map_options(parser: argparse.ArgumentParser) -> None:
    """The options that say how to read a map file, for every command that takes one."""
    parser.add_argument("--wall-half-width", type=float, help="wall half-width for .txt vertex maps")
    parser.add_argument("--resolution", type=float, help="metres a cell of a MovingAI .map grid (default 1)")
    parser.add_argument(
        "--unknown",
        choices=["occupied", "free"],
        help="what the unknown cells of a ROS map become (default occupied: obstacles)",
    )


def _given_map_options(args: argparse.Namespace) -> dict:
    """The command's map options, in :func:`mprrt.load_map`'s names (None where not given)."""
    return {"half_width": args.wall_half_width, "resolution": args.resolution, "unknown": args.unknown}


def _load_map(spec: str, args: argparse.Namespace, recorded: dict | None = None):
    """``load_map`` with the command's map options; those not given on the command line come
    from ``recorded``, the options a path file says its map was read with."""
    from .world import load_map

    options = {**(recorded or {}), **{k: v for k, v in _given_map_options(args).items() if v is not None}}
    return load_map(spec, **options)


def _path_file_map(args: argparse.Namespace, doc: dict):
    """The world a path file was planned on: ``--map``, else the file's ``map``, read with the
    file's ``map_options`` when it is the file's own map (unless the command line overrides)."""
    from .pathfile import recorded_map_options

    spec = args.map or doc.get("map")
    if not spec:
        raise InvalidInputError(f"{args.path_file}: no 'map' field: give --map")
    same = str(spec) == str(doc.get("map"))
    return _load_map(spec, args, recorded_map_options(doc, args.path_file) if same else None)


def _scenario(args: argparse.Namespace, world):
    """The problem ``--index`` of ``--scenario``, checked against ``world``; None without them."""
    if args.scenario is None:
        if args.index is not None:
            raise InvalidInputError("--index picks a problem of a --scenario file: give --scenario FILE")
        return None
    given = [flag for flag, value in (("--start", args.start), ("--goal", args.goal)) if value is not None]
    if given:
        raise InvalidInputError(f"--scenario gives the start and the goal: leave out {' and '.join(given)}")
    from .world import load_scenarios

    problems = load_scenarios(args.scenario)
    if not problems:
        raise InvalidInputError(f"--scenario {args.scenario}: the file holds no problems")
    choices = f"{args.scenario} has {len(problems)} problems, 0 to {len(problems) - 1}"
    if args.index is None:
        raise InvalidInputError(f"--scenario needs --index N, the problem to plan: {choices}")
    if not 0 <= args.index < len(problems):
        raise InvalidInputError(f"--index {args.index} is out of range: {choices}")
    scenario = problems[args.index]
    scenario.check(world)
    return scenario


def _join_vector_values(argv: list[str]) -> list[str]:
    """Let ``--start -8,-8,0`` through argparse, which would take ``-8,...`` for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in _VECTOR_OPTIONS and i + 1 < len(argv):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def _plan(args: argparse.Namespace) -> int:
    from . import Goal, Problem, plan, resolve_primitive_set, warmup
    from .pathfile import path_document, write_path_file
    from .planning import ANYTIME_PLANNERS, make_planner

    world = _load_map(args.map, args)
    # A MovingAI scenario gives the start (its heading left to the planner) and the goal.
    scenario = _scenario(args, world)
    default_start = world.start if scenario is None else scenario.start_point(world).tolist()
    default_goal = world.goal if scenario is None else scenario.goal_point(world).tolist()
    pset = resolve_primitive_set(args.primitives)
    # An empty --start or --goal is a mistake, not a request for the map's default.
    # X,Y (two numbers) leaves the start heading free: the Problem seeds a root per candidate.
    start = _floats(args.start, "--start", (3, 2)) if args.start is not None else default_start
    if start is None:
        raise InvalidInputError(f"map {args.map!r} has no default start: give --start X,Y,YAW or X,Y")
    goal_xy = _floats(args.goal, "--goal", (2, 3)) if args.goal is not None else default_goal
    if goal_xy is None:
        raise InvalidInputError(f"map {args.map!r} has no default goal: give --goal X,Y[,YAW]")
    heading_tol = None if args.heading_tolerance is None else math.radians(args.heading_tolerance)
    goal = Goal.from_array(goal_xy, tolerance=args.goal_tolerance, yaw_tolerance=heading_tol)
    pset = _lattice_on_map(pset, world, args)
    problem = Problem(world, pset, start, goal, robot=_robot(args), reverse_penalty=args.reverse_penalty,
                      gear_change_penalty=args.gear_change_penalty)  # fmt: skip
    options = {name: getattr(args, name) for name in args.planner_options if getattr(args, name) is not None}
    make_planner(args.planner, **options)  # a bad option fails here, before anything runs
    if args.plot_cost and args.planner not in ANYTIME_PLANNERS:
        raise InvalidInputError(
            f"--plot-cost draws how the cost improves over time, and {args.planner!r} returns one path: "
            f"use --planner {' or '.join(ANYTIME_PLANNERS)}"
        )
    _check_ffmpeg(args.mp4)  # before planning: a missing ffmpeg must not leave half the outputs
    from ._atomic import OutputSet

    # Every output is checked before planning and put in place only when all are drawn, the path
    # file last, so that a new path.json always has its own run's figures beside it (OutputSet).
    out = FilePath(args.out)
    suffix = ".mp4" if args.mp4 else ".gif"
    figure_file = None if args.no_figure else out / "plan.png"
    cost_file = out / "cost.png" if args.plot_cost else None
    robot_file = out / f"robot{suffix}" if args.animate else None
    growth_file = out / f"growth{suffix}" if args.show_growth else None
    path_file = out / "path.json"
    outputs = OutputSet(
        f for f in (figure_file, cost_file, robot_file, growth_file, path_file) if f is not None
    )
    compile_s = warmup(args.planner)  # timed apart: planning time never includes compiling
    result = plan(
        problem,
        args.planner,
        max_iterations=args.max_iterations,
        time_limit=args.time_limit,
        seed=args.seed,
        keep_going=args.keep_going,
        **options,
    )
    if result.status.value in ("invalid_start", "invalid_goal"):
        raise InvalidInputError(result.message)

    doc = path_document(result, map_label=str(args.map), map_options=_given_map_options(args))
    progress = sys.stderr.isatty()
    # The writers pick the format by suffix, which a staged temporary file keeps.
    with outputs:
        if figure_file is not None:
            from .viz import plot_plan

            with outputs.stage(figure_file) as tmp:
                plot_plan(result, tmp)
        if cost_file is not None:
            from .viz import plot_cost_traces

            label = f"{args.planner}, seed {result.stats.seed}"
            title = f"{FilePath(str(args.map)).stem} / {pset.name}: best cost over time"
            with outputs.stage(cost_file) as tmp:
                plot_cost_traces({label: result.trace}, tmp, title=title, end_time=result.stats.time_s)
        if robot_file is not None and result.path is not None:
            from .viz import animate_path

            tree = result.tree if args.show_tree else None
            with outputs.stage(robot_file) as tmp:
                animate_path(result, tmp, tree=tree, progress=progress)
        if growth_file is not None:
            from .viz import animate_growth

            with outputs.stage(growth_file) as tmp:
                animate_growth(result, tmp, progress=progress)
        with outputs.stage(path_file) as tmp:
            write_path_file(doc, tmp)
    written = [path_file, *(f for f in outputs.written if f != path_file)]  # the path file first
    # Loading the cached core takes a fraction of a second; only a real compile is worth a word.
    compiled = f" (compiled the planning core first: {compile_s:.1f} s)" if compile_s > 1.0 else ""
    optimum = (
        ""
        if scenario is None
        else f"; scenario {args.index} optimal grid length {scenario.optimal_length_on(world):.3f} (8-connected)"
    )
    print(f"{result.summary()}{optimum}{compiled} -> {', '.join(str(w) for w in written)}")
    return EXIT_FOUND if result.found else EXIT_NOT_FOUND


def _robot(args: argparse.Namespace):
    """The disc of ``--robot-radius`` (0.5 by default) or the polygon of ``--footprint``; a
    footprint warning (its reference point outside it) is one line on stderr."""
    import warnings

    from .footprint import footprint_robot
    from .robot import DEFAULT_ROBOT_RADIUS, Robot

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


def _lattice_on_map(pset, world, args: argparse.Namespace):
    """A lattice set (one with a resolution) checked against an occupancy grid's resolution, as
    its own planner would: refused when they differ, or rescaled with --rescale-primitives."""
    from .primitives import check_resolution, rescaled

    if pset.resolution is None or world.grid is None:
        return pset
    if args.rescale_primitives:
        return rescaled(pset, world.grid.resolution)
    check_resolution(pset, world.grid.resolution, source=str(args.primitives))
    return pset


def _primitives(args: argparse.Namespace) -> int:
    from .primitives import BUILTIN_SETS, resolve_primitive_set

    if args.action == "list":
        for name, (description, factory) in BUILTIN_SETS.items():
            print(f"{name:8s} {len(factory()):2d} primitives  {description}")
        return 0
    if args.action == "generate":
        return _generate(args)
    pset = resolve_primitive_set(args.spec)
    from .viz.primitives_figure import plot_primitives_by_heading

    written = plot_primitives_by_heading(pset, args.out)
    print(f"{pset.name}: {len(pset)} primitives, {_per_heading(pset)} -> {written}")
    return 0


def _per_heading(pset) -> str:
    """How many primitives each start heading has, in a few words."""
    if not pset.heading_dependent:
        return "a fixed set (all at every heading)"
    sizes = (pset.bin_starts[1:] - pset.bin_starts[:-1]).tolist()
    if len(set(sizes)) == 1:
        return f"{pset.n_bins} headings, {sizes[0]} each"
    return f"{pset.n_bins} headings, per heading {' '.join(str(n) for n in sizes)}"


_PRIMITIVE_SUFFIXES = {".json": "nav2 JSON", ".mprim": "SBPL .mprim", ".yaml": "YAML", ".yml": "YAML"}


def _generate(args: argparse.Namespace) -> int:
    from ._atomic import check_writable
    from .primitives import generate_lattice, save_primitive_set, turning_radii

    fmt = _PRIMITIVE_SUFFIXES.get(FilePath(args.out).suffix.lower())
    if fmt is None:
        raise InvalidInputError(
            f"--out {args.out!r}: cannot tell the format from the suffix: end the file in .json (nav2), "
            ".mprim (SBPL) or .yaml (mprrt's own)"
        )
    check_writable(args.out)  # before the work: a bad output fails at once
    pset = generate_lattice(
        args.model,
        args.turning_radius,
        args.resolution,
        args.headings,
        reverse=args.reverse,
        in_place=args.in_place,
        name=args.name,
        straight_length=args.straight_length,
    )
    save_primitive_set(pset, args.out)
    radii = turning_radii(pset)
    arcs = radii[(radii > 0) & (radii < float("inf"))]
    tightest = f"min radius {float(arcs.min()):.4g}" if len(arcs) else "no arcs"
    print(f"{pset.name}: {len(pset)} primitives, {_per_heading(pset)}, {tightest} ({fmt}) -> {args.out}")
    return 0


_MAP_SUFFIXES = {".txt": "txt", ".yaml": "yaml", ".yml": "yaml"}


def _describe_map(world) -> str:
    """What a map holds, in a few words: its grid, walls and polygons."""
    parts = []
    if world.grid is not None:
        ny, nx = world.grid.shape
        occupied = int(world.grid.occupied.sum())
        parts.append(f"grid {nx} x {ny} cells of {world.grid.resolution:g}, {occupied} occupied")
    if world.walls or world.grid is None:
        parts.append(f"{len(world.walls)} wall(s)")
    if world.polygons or world.grid is None:
        parts.append(f"{len(world.polygons)} polygon(s)")
    return ", ".join(parts)


def _maps(args: argparse.Namespace) -> int:
    from .world import BUILTIN_MAPS, load_map, save_map, save_vertex_file

    if args.action == "show":
        world = _load_map(args.map, args)
        from .viz import plot_map

        written = plot_map(world, args.out)
        print(f"{world.name}: {_describe_map(world)} -> {written}")
        return 0
    if args.action == "convert":
        if _MAP_SUFFIXES.get(FilePath(args.out).suffix.lower()) != "yaml":
            raise InvalidInputError(
                f"--out {args.out!r}: maps convert writes YAML: end the file in .yaml or .yml"
            )
        world = _load_map(args.map, args)
        if world.grid is not None:
            _claim_own_image(FilePath(args.out))
        written = save_map(world, args.out)
        image = f", {written.with_suffix('.png')}" if world.grid is not None else ""
        print(f"{world.name}: {_describe_map(world)} -> {written}{image}")
        return 0
    if args.action == "export":
        fmt = args.format or _MAP_SUFFIXES.get(FilePath(args.out).suffix.lower())
        if fmt is None:
            raise InvalidInputError(
                f"--out {args.out!r}: cannot tell the format from the suffix: "
                "give --format txt or --format yaml, or end the file in .txt, .yaml or .yml"
            )
        if args.name not in BUILTIN_MAPS:
            raise InvalidInputError(
                f"unknown map {args.name!r}: the built-in maps are {', '.join(BUILTIN_MAPS)}"
            )
        world = load_map(args.name)
        if fmt == "txt":
            written = save_vertex_file(world, args.out)
            # The vertex format has no half-width, so say which one gives back the same map.
            hw = world.walls[0].half_width
            n = len(world.walls[0].points) - 1
            print(
                f"{world.name}: 1 wall, {n} vertices -> {written} (plan on it with --wall-half-width {hw!r})"
            )
        else:
            save_map(world, args.out)
            print(f"{world.name}: {len(world.walls)} wall(s), {len(world.polygons)} polygon(s) -> {args.out}")
        return 0
    for name, description in BUILTIN_MAPS.items():
        w = load_map(name)
        print(
            f"{name:11s} bounds {w.bounds.tolist()}  start {w.start.round(3).tolist()}  goal "
            f"{w.goal.round(3).tolist()}  {description}"
        )
    return 0


def _claim_own_image(out: FilePath) -> None:
    """Let ``maps convert`` replace the image beside ``--out`` when it is the one the YAML being
    replaced names (a map converted there before); any other existing image is refused."""
    from ._guard import name_output
    from .world.maps import own_grid_image

    image = out.with_suffix(".png")
    own = own_grid_image(out)
    if own is not None and os.path.abspath(own) == os.path.abspath(image):
        name_output(image)


def _animate(args: argparse.Namespace) -> int:
    from .pathfile import path_from_document, read_path_file
    from .planning import Goal
    from .planning.problem import size_on_map
    from .viz import animate_path

    doc = read_path_file(args.path_file)
    world = _path_file_map(args, doc)
    path = path_from_document(doc, args.path_file)
    if path is None:
        raise InvalidInputError(
            f"{args.path_file}: holds no path (reached_goal is false): nothing to animate"
        )
    g = doc.get("goal") or {}
    try:
        goal = Goal(g["position"], g.get("tolerance", 0.5), g.get("yaw"), g.get("yaw_tolerance"))
    except (KeyError, TypeError) as exc:
        raise InvalidInputError(f"{args.path_file}: malformed field 'goal' ({exc})") from None
    # Checked as a Problem checks its own: a disc of 1e300 from a file would hang the drawing.
    if "robot" not in doc and "robot_radius" not in doc:  # no default: a wrong robot, drawn silently
        raise InvalidInputError(
            f"{args.path_file}: no 'robot' or 'robot_radius' field: the robot's size is needed"
        )
    if "robot_radius" in doc:
        radius = size_on_map(doc["robot_radius"], f"{args.path_file}: field 'robot_radius'", world)
    if "robot" in doc:
        from .robot import Robot

        robot = Robot.from_dict(doc["robot"], f"{args.path_file}: field 'robot'")
        size_on_map(robot.reach, f"{args.path_file}: field 'robot' (its reach)", world)
        if "robot_radius" in doc and abs(robot.reach - radius) > 1e-9 * max(1.0, radius):
            raise InvalidInputError(
                f"{args.path_file}: field 'robot_radius' {radius:g} is not the reach of field 'robot' "
                f"({robot.reach:g}): which robot is it?"
            )
        radius = robot
    size_on_map(goal.tolerance, f"{args.path_file}: field 'goal.tolerance'", world)
    written = animate_path(path, args.out, world=world, robot=radius, goal=goal, **_animation_kwargs(args))
    print(f"animated {len(path)} primitives -> {written}")
    return 0


def _validate(args: argparse.Namespace) -> int:
    from .pathfile import read_path_file
    from .validate import validate_document

    doc = read_path_file(args.path_file)
    world = _path_file_map(args, doc)
    report = validate_document(doc, world)
    if report.ok:
        print(f"valid: {args.path_file} reaches the goal, min clearance {report.min_clearance:.4f}")
        return 0
    # A path can fail at every sample: the first few problems locate it, the count does the rest.
    print(f"invalid: {args.path_file}: {report.summary(limit=5)}")
    return EXIT_NOT_FOUND


def _reproduce(args: argparse.Namespace) -> int:
    with _warnings_as_lines():
        return _reproduce_command(args)


def _reproduce_command(args: argparse.Namespace) -> int:
    from .bench import PAPER_MAPS, PAPER_SETS, reproduce

    def names(text: str | None, default: tuple[str, ...], option: str) -> tuple[str, ...]:
        if text is None:
            return default
        chosen = tuple(n.strip() for n in text.split(",") if n.strip())
        if not chosen:
            raise InvalidInputError(
                f"{option} {text!r} names nothing: give comma-separated names, e.g. {default[0]}"
            )
        return chosen

    command = "mprrt " + shlex.join(args.argv)
    report = reproduce(
        args.out,
        seeds=args.seeds,
        jobs=args.jobs,
        maps=names(args.maps, PAPER_MAPS, "--maps"),
        sets=names(args.sets, PAPER_SETS, "--sets"),
        animations=not args.no_animations,
        progress=sys.stderr.isatty(),
        command=command,
    )
    n_conf = len(report["configurations"])
    failed = sum(bool(c["paper"]["errors"] or c["default"]["errors"]) for c in report["configurations"])
    print(
        f"reproduced {n_conf} configurations in {report['wall_time_s']:.0f} s"
        f"{f', {failed} with errors' if failed else ''} -> {FilePath(args.out) / 'REPORT.md'}"
    )
    return 0


def _bench_times(text: str | None) -> list[float] | None:
    if text is None:
        return None
    values = []
    for part in text.split(","):
        try:
            v = float(part)
        except ValueError:
            raise InvalidInputError(f"--times: {part.strip()!r} is not a number (in {text!r})") from None
        if not (math.isfinite(v) and v > 0):
            raise InvalidInputError(f"--times: {part.strip()!r} must be a number of seconds above 0")
        values.append(v)
    return sorted(set(values))


@contextlib.contextmanager
def _warnings_as_lines() -> Iterator[None]:
    """Warnings in the body printed at once, one line each on stderr (``warning: ...``): a skipped
    record of runs.jsonl is said where it is met, not at the end of a sweep."""
    import warnings

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        print(f"warning: {' '.join(str(message).split())}", file=sys.stderr)

    from .bench.store import MalformedRecordWarning

    with warnings.catch_warnings():
        warnings.simplefilter("always", MalformedRecordWarning)  # each skipped line is its own
        warnings.showwarning = show
        yield


def _skipped_note(malformed: int) -> str:
    return (
        f", {malformed} malformed line{'' if malformed == 1 else 's'} of runs.jsonl skipped"
        if malformed
        else ""
    )


def _bench(args: argparse.Namespace) -> int:
    with _warnings_as_lines():
        return _bench_command(args)


def _bench_command(args: argparse.Namespace) -> int:
    from .bench.reporting import write_reports
    from .bench.store import RUNS_FILE, read_run_file

    times = _bench_times(args.times)
    if args.config == "report":
        if args.folder is None or args.out is not None:
            raise InvalidInputError("mprrt bench report DIR: give the sweep's folder, and no --out")
        found = read_run_file(FilePath(args.folder) / RUNS_FILE)
        written = write_reports(args.folder, records=found.records.values(), times=times,
                                malformed=len(found.malformed))  # fmt: skip
        print(f"rebuilt the report of {args.folder} -> {', '.join(str(FilePath(args.folder) / w) for w in written[:1])}"
              f" and {len(written) - 1} more files{_skipped_note(len(found.malformed))}")  # fmt: skip
        return 0
    if args.folder is not None:
        raise InvalidInputError(f"unexpected {args.folder!r}: give the output folder as --out DIR")
    if args.out is None:
        raise InvalidInputError("mprrt bench CONFIG: give the output folder, --out DIR")
    if args.config == "reproduce":
        from .bench import reproduce

        if args.dask is not None or args.dask_local is not None:
            raise InvalidInputError("mprrt bench reproduce runs on local processes: use --jobs, not --dask")
        report = reproduce(args.out, jobs=args.jobs, progress=not args.no_progress and sys.stderr.isatty(),
                           command="mprrt " + shlex.join(args.argv))  # fmt: skip
        print(
            f"reproduced {len(report['configurations'])} configurations -> {FilePath(args.out) / 'REPORT.md'}"
        )
        return 0
    from .bench.config import load_config
    from .bench.sweep import run_bench

    config = load_config(args.config)
    if times is not None:
        config.report_times = times
    summary = run_bench(config, args.out, jobs=args.jobs, dask=args.dask, dask_local=args.dask_local,
                        retry_failed=args.retry_failed, progress=False if args.no_progress else None)  # fmt: skip
    failed = f", {summary.failed} failed" if summary.failed else ""
    print(
        f"{summary.ran} runs in {summary.wall_s:.0f} s{failed} ({summary.skipped} already recorded"
        f"{_skipped_note(summary.malformed)}) -> {FilePath(args.out) / 'REPORT.md'}"
    )
    return 0


def _warmup(args: argparse.Namespace) -> int:
    from . import warmup

    seconds = warmup()
    print(f"planning core ready ({seconds:.1f} s to compile or load from the cache)")
    return 0


_COMMANDS = {
    "plan": _plan,
    "primitives": _primitives,
    "maps": _maps,
    "validate": _validate,
    "warmup": _warmup,
    "reproduce": _reproduce,
    "bench": _bench,
    "animate": _animate,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code.

    Exit codes are 0 (path found, or the command succeeded), 1 (no path within the budget, or
    an invalid path file), 2 (bad input), 130 on Ctrl-C (one line, nothing half written), and
    141 when whoever reads stdout closes it early (``mprrt primitives list | head -1``):
    128 + SIGPIPE, what a shell reports for a POSIX tool killed by the broken pipe; nothing is
    printed then.

    Examples
    --------
    >>> main(["maps", "list"])  # doctest: +ELLIPSIS
    maze_small  bounds [-10.0, 10.0, -10.0, 10.0]  start [-8.0, -8.0, 0.0]  goal [8.0, -8.0]  ...
    0
    """
    args_list = _join_vector_values(list(sys.argv[1:] if argv is None else argv))
    try:
        args = _build_parser().parse_args(args_list)
        args.argv = args_list
        from ._guard import command_outputs

        named, folders = _named_outputs(args)
        with command_outputs(named, folders, force=getattr(args, "force", False)):
            code = _COMMANDS[args.command](args)
        sys.stdout.flush()  # so a closed pipe shows up here, in the handlers below, not at exit
        return code
    except _UsageError as exc:
        print(str(exc), file=sys.stderr)
        return EXIT_BAD_INPUT
    except MprrtError as exc:
        one_line = " ".join(str(exc).split())  # the promise is one line, whatever the message
        print(f"mprrt: error: {one_line}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        # The reader went away (``mprrt ... | head``): stop quietly, as POSIX tools do. Pointing
        # stdout at /dev/null lets the interpreter's final flush succeed instead of complaining.
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (AttributeError, OSError, ValueError):  # no real file (main called in-process)
            pass
        return EXIT_BROKEN_PIPE
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        what = exc.strerror or " ".join(str(exc).split()) or type(exc).__name__
        print(f"mprrt: error: {where}{what}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        # Ctrl-C: the writers removed their temporary files on the way here (no output is half
        # written), so one line says it all, not a traceback.
        if argv is None:
            # Run as the program, which now only exits: a second Ctrl-C must not turn that into
            # a traceback from the interpreter's shutdown.
            import signal

            signal.signal(signal.SIGINT, signal.SIG_IGN)
        print("mprrt: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
