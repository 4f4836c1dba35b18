"""What the subcommands share: the parser that reports a usage error as one line, vectors and
map options on the command line, the animation options, ``--force``, and warnings as lines."""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
from collections.abc import Iterator

from ..errors import InvalidInputError

# Options whose values may start with "-" (negative coordinates).
VECTOR_OPTIONS = ("--start", "--goal", "--footprint")

MAP_HELP = (
    "built-in map name, a .yaml map (mprrt's own or a ROS map_server YAML), a MovingAI .map grid "
    "or a .txt vertex file"
)


class UsageError(Exception):
    """A command line argparse refuses: reported as one line, exit code 2."""


class ArgumentParser(argparse.ArgumentParser):
    """Reports usage errors as one line and exit code 2."""

    def error(self, message: str):  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message}")


def join_vector_values(argv: list[str]) -> list[str]:
    """Let ``--start -8,-8,0`` through argparse, which would take ``-8,...`` for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] in VECTOR_OPTIONS and i + 1 < len(argv):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def floats(text: str, what: str, sizes: tuple[int, ...]) -> list[float]:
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


def add_force_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--force",
        action="store_true",
        help="write even over one of the command's inputs, or over an existing file the command "
        "line does not name (the image beside a map YAML); refused without it",
    )


def add_map_options(parser: argparse.ArgumentParser) -> None:
    """The options that say how to read a map file, for every command that takes one."""
    parser.add_argument("--wall-half-width", type=float, help="wall half-width for .txt vertex maps")
    parser.add_argument("--resolution", type=float, help="metres a cell of a MovingAI .map grid (default 1)")
    parser.add_argument(
        "--unknown",
        choices=["occupied", "free"],
        help="what the unknown cells of a ROS map become (default occupied: obstacles)",
    )


def given_map_options(args: argparse.Namespace) -> dict:
    """The command's map options, in :func:`mprrt.load_map`'s names (None where not given)."""
    return {"half_width": args.wall_half_width, "resolution": args.resolution, "unknown": args.unknown}


def load_given_map(spec: str, args: argparse.Namespace):
    """:func:`mprrt.load_map` with the map options the command line gave."""
    from .. import load_map

    return load_map(spec, **{k: v for k, v in given_map_options(args).items() if v is not None})


def add_animation_options(parser: argparse.ArgumentParser) -> None:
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


def animation_kwargs(args: argparse.Namespace) -> dict:
    """The animation options in :func:`mprrt.viz.animate_path`'s names."""
    return {
        "fps": args.fps,
        "speed": args.speed,
        "turn_speed": math.radians(args.turn_speed),
        "size": (args.size, args.size),
        "dpi": args.dpi,
        "max_frames": args.max_frames,
        "progress": sys.stderr.isatty(),
    }


def error_line(message: object) -> str:
    """An error as the command line reports it: one line, whatever the message."""
    return "mprrt: error: " + " ".join(str(message).split())


@contextlib.contextmanager
def warnings_as_lines() -> Iterator[None]:
    """Warnings in the body printed at once, one line each on stderr (``warning: ...``): a skipped
    record of runs.jsonl is said where it is met, not at the end of a sweep."""
    import warnings

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        print(f"warning: {' '.join(str(message).split())}", file=sys.stderr)

    from ..bench.store import MalformedRecordWarning

    with warnings.catch_warnings():
        warnings.simplefilter("always", MalformedRecordWarning)  # each skipped line is its own
        warnings.showwarning = show
        yield
