"""What a command may write: never one of its inputs, never a file the user did not name.

A command (``mprrt maps convert``, ``mprrt plan``, ...) runs inside :func:`command_outputs`,
which says which outputs the user named (``--out FILE``, or an ``--out DIR`` whose documented
files the command owns) and whether ``--force`` was given. Every input file the readers open in
the meantime is remembered by its identity (device and inode, so a symlink or a hard link to an
input *is* the input), and every writer asks :func:`check_output` before it writes. Without an
active command (a Python caller of the API) nothing is refused: the caller named every path.

The state is the process's, not a thread's: a writer on another thread (an encoder's) is
checked too. Commands nest (a test calling ``main`` in-process): the innermost one applies.
"""

from __future__ import annotations

import contextlib
import os
import stat
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path as FilePath

from .errors import InvalidInputError

__all__ = [
    "OutputRefused",
    "check_output",
    "command_outputs",
    "inputs",
    "name_output",
    "not_inputs",
    "note_input",
]


class OutputRefused(InvalidInputError):
    """An output would replace one of the command's inputs, or a file the user did not name."""


@dataclass
class _Command:
    named: set[FilePath]
    named_dirs: tuple[FilePath, ...]
    force: bool
    inputs: dict[tuple[int, int], FilePath] = field(default_factory=dict)
    reading_outputs: int = 0  # > 0 inside not_inputs()


_commands: list[_Command] = []  # the running commands, innermost last


def _current() -> _Command | None:
    return _commands[-1] if _commands else None


def _absolute(path: str | os.PathLike) -> FilePath:
    """``path`` made absolute with its folders' symlinks resolved, the last part kept as given."""
    p = FilePath(os.path.abspath(os.fspath(path)))
    try:
        return p.parent.resolve() / p.name
    except (OSError, RuntimeError):  # a symlink loop: compare as written
        return p


@contextlib.contextmanager
def command_outputs(
    named: Iterable[str | os.PathLike] = (),
    named_dirs: Iterable[str | os.PathLike] = (),
    *,
    force: bool = False,
) -> Iterator[None]:
    """Run a command's body with its inputs remembered and its outputs checked.

    Parameters
    ----------
    named : iterable of path-like
        The output files the user named: they may be replaced (unless they are inputs).
    named_dirs : iterable of path-like
        Output folders the user named: the files the command writes inside them may be replaced.
    force : bool
        ``--force``: replace any file, inputs included.
    """
    command = _Command({_absolute(p) for p in named}, tuple(_absolute(d) for d in named_dirs), bool(force))
    _commands.append(command)
    try:
        yield
    finally:
        _commands.remove(command)


def note_input(path: str | os.PathLike, st: os.stat_result) -> None:
    """Remember that the running command read the file ``path``, whose status is ``st``."""
    command = _current()
    if command is not None and not command.reading_outputs:
        command.inputs.setdefault((st.st_dev, st.st_ino), FilePath(path))


@contextlib.contextmanager
def not_inputs() -> Iterator[None]:
    """Read files in the body without counting them as inputs: an old output that the command
    looks at before replacing it."""
    command = _current()
    if command is None:
        yield
        return
    command.reading_outputs += 1
    try:
        yield
    finally:
        command.reading_outputs -= 1


def _identity(path: FilePath) -> tuple[int, int] | None:
    try:
        st = os.stat(path)  # follows symlinks: a symlink to an input is the input
    except (OSError, ValueError):
        return None
    return st.st_dev, st.st_ino


def _exists(path: FilePath) -> bool:
    try:
        os.lstat(path)
    except (OSError, ValueError):
        return False
    return True


def check_output(path: str | os.PathLike) -> None:
    """Refuse to write ``path`` if it is one of the running command's inputs, or if it exists and
    the user did not name it (nor a folder it is in); nothing is refused under ``--force`` or
    outside a command.

    Raises
    ------
    OutputRefused
        Naming the file, the input it is, and ``--force``.
    """
    command = _current()
    if command is None or command.force:
        return
    target = _absolute(path)
    identity = _identity(target)
    if identity is not None and identity in command.inputs:
        source = command.inputs[identity]
        same = "" if _absolute(source) == target else f" (the same file as the input {source})"
        raise OutputRefused(
            f"refusing to write {os.fspath(path)}: it is one of this command's inputs{same}; "
            "choose another output, or give --force to replace it"
        )
    if not _exists(target) or target in command.named:
        return
    if any(target.is_relative_to(folder) for folder in command.named_dirs):
        return
    kind = ""
    with contextlib.suppress(OSError):
        if not stat.S_ISREG(os.lstat(target).st_mode):
            kind = " (and is not a regular file)"
    raise OutputRefused(
        f"refusing to write {os.fspath(path)}: it exists{kind} and the command line does not name it; "
        "move it away, choose another output, or give --force to replace it"
    )


def name_output(path: str | os.PathLike) -> None:
    """Count ``path`` as named by the user for the rest of the running command: a file that
    belongs to a named output (the image of a map YAML that is being replaced)."""
    command = _current()
    if command is not None:
        command.named.add(_absolute(path))


def inputs() -> dict[tuple[int, int], FilePath]:
    """The inputs the running command has read so far, by identity (empty outside a command)."""
    command = _current()
    return {} if command is None else dict(command.inputs)
