"""The ``mprrt`` command line: a thin layer over the public API, one module per subcommand.

Exit codes: 0 path found, 1 no path within the budget, 2 bad input (one line on stderr), 141
stdout closed by its reader (as if killed by SIGPIPE; nothing printed), 130 interrupted by Ctrl-C
(one line on stderr; no output half written).

Modules
-------
``args``
    What the subcommands share: the one-line usage errors, vectors, map and animation options.
``planner_options``
    ``mprrt plan``'s planner flags, from the planners' dataclass fields.
``plan``, ``animate``, ``validate``, ``primitives``, ``maps``, ``reproduce``, ``bench``, ``warmup``
    Each subcommand: ``add_parser(subparsers)`` and ``run(args) -> exit code``.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from .. import __version__
from ..errors import MprrtError
from . import animate, bench, maps, plan, primitives, reproduce, validate, warmup
from .args import ArgumentParser, UsageError, error_line, join_vector_values

__all__ = ["main"]

EXIT_FOUND, EXIT_NOT_FOUND, EXIT_BAD_INPUT = 0, 1, 2
EXIT_BROKEN_PIPE = 128 + 13  # as if killed by SIGPIPE (13), the shell's convention
EXIT_INTERRUPTED = 128 + 2  # Ctrl-C, as if killed by SIGINT (2)

# In the order of the help's list of commands.
_COMMANDS = {
    "plan": plan,
    "animate": animate,
    "primitives": primitives,
    "maps": maps,
    "warmup": warmup,
    "reproduce": reproduce,
    "bench": bench,
    "validate": validate,
}


def _build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="mprrt",
        description="Kinodynamically feasible path planning with motion primitives and RRT.",
    )
    parser.add_argument("--version", action="version", version=f"mprrt {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=ArgumentParser)
    for command in _COMMANDS.values():
        command.add_parser(sub)
    return parser


def _named_outputs(args: argparse.Namespace) -> tuple[list[str], list[str]]:
    """The output files and the output folders the command line names: what a command may
    replace (see :mod:`mprrt.outputs`)."""
    out = getattr(args, "out", None)
    if args.command in ("plan", "reproduce"):
        return [], [out]
    if args.command == "bench":
        folder = out if out is not None else args.folder
        return [], [] if folder is None else [folder]
    return ([] if out is None else [out]), []


def _run(args_list: list[str]) -> int:
    from ..outputs import command_outputs

    args = _build_parser().parse_args(args_list)
    args.argv = args_list
    named, folders = _named_outputs(args)
    with command_outputs(named, folders, force=getattr(args, "force", False)):
        code = _COMMANDS[args.command].run(args)
    sys.stdout.flush()  # so a closed pipe shows up here, in main's handlers, not at exit
    return code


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
    try:
        return _run(join_vector_values(list(sys.argv[1:] if argv is None else argv)))
    except UsageError as exc:
        print(str(exc), file=sys.stderr)
        return EXIT_BAD_INPUT
    except MprrtError as exc:
        print(error_line(exc), file=sys.stderr)  # the promise is one line, whatever the message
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
