"""``runs.jsonl``: a sweep's results, one JSON record a line, that survive interruption.

Only the sweep's own process writes the file, and each record goes in with one ``write`` of the
whole line on a file opened for appending, then ``fsync``: Ctrl-C lands between records, never
inside one. A line cut short by something harder (a killed machine, a full disk) is dropped when
the file is next read, and cut off before the next record is appended. A key recorded twice
(a run retried) counts its last record.

A line that is JSON but not a valid run record (:func:`mprrt.bench.records.record_problem`: a
record without a ``spec``, a field of the wrong type, a line longer than
:data:`MAX_RECORD_BYTES`) is skipped, with a :class:`MalformedRecordWarning` naming the file,
its line and what is wrong (the first ten such lines each get one, then one for the rest), and
is left in the file as it is; a sweep runs its run again, and the report counts such lines. A
line that is not JSON at all means the file is not one mprrt wrote: that is an error.

The file must be a regular file, for reading and for appending: a FIFO, a device or a folder
named ``runs.jsonl`` is refused, saying which, and never opened in a way that could block. A
sweep appends only to a file the command may write (:func:`mprrt._guard.check_output`): not one
of its inputs.
"""

from __future__ import annotations

import json
import math
import os
import stat
import warnings
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import BinaryIO

from .. import _guard
from .._inputs import file_kind, open_input
from .._jsonfile import _refuse_constant, _unique_keys
from .._yamlfile import MAX_DEPTH, check_depth
from ..errors import InvalidInputError
from .records import record_problem

__all__ = [
    "MAX_RECORD_BYTES",
    "RUNS_FILE",
    "MalformedRecord",
    "MalformedRecordWarning",
    "RunFile",
    "RunStore",
    "read_run_file",
    "read_runs",
]

RUNS_FILE = "runs.jsonl"
#: Longest line read as a record, in bytes; a longer one is skipped without being held in
#: memory. A record's size is mostly its trace: this is some 300,000 improvements.
MAX_RECORD_BYTES = 16 * 2**20
#: Malformed lines of one file that get a warning each; the rest share one.
_MAX_WARNINGS = 10


class MalformedRecordWarning(UserWarning):
    """A line of ``runs.jsonl`` that is not a valid run record, skipped (and left in the file)."""


@dataclass(frozen=True)
class MalformedRecord:
    """A line of ``runs.jsonl`` skipped as no valid run record: its number, and what is wrong."""

    line: int
    problem: str


@dataclass
class RunFile:
    """What :func:`read_run_file` found in a runs file.

    Attributes
    ----------
    path : Path
    records : dict
        The valid records by key (the last of each key), in first-recorded order.
    malformed : list of MalformedRecord
        The lines skipped, in file order.
    """

    path: FilePath
    records: dict[str, dict] = field(default_factory=dict)
    malformed: list[MalformedRecord] = field(default_factory=list)


def _lines(stream: BinaryIO) -> Iterator[tuple[bytes | None, int, bool]]:
    """``(line, bytes, whole)`` per line: ``line`` None for one longer than MAX_RECORD_BYTES (read
    through in pieces, never held whole), ``whole`` False for a last line without its newline."""
    while line := stream.readline(MAX_RECORD_BYTES + 1):
        if line.endswith(b"\n"):
            yield line, len(line), True
        elif len(line) <= MAX_RECORD_BYTES:  # the end of the file: a line cut short
            yield line, len(line), False
        else:
            size = len(line)
            whole = False
            while piece := stream.readline(1 << 20):
                size += len(piece)
                if piece.endswith(b"\n"):
                    whole = True
                    break
            yield None, size, whole


class _NotJson(Exception):
    pass


def _loads(line: bytes) -> object:
    """A line's JSON, strictly: no NaN or Infinity, no key twice, at most MAX_DEPTH levels.

    Lighter than :func:`mprrt._jsonfile.parse_json`, as a runs file may have a million lines: the
    numbers are left to the schema (which wants its own finite), and only a line with enough
    brackets to nest that deep is walked to measure its depth.
    """
    try:
        doc = json.loads(
            line.decode("utf-8"), parse_constant=_refuse_constant, object_pairs_hook=_unique_keys
        )
    except (UnicodeDecodeError, ValueError, RecursionError):  # (JSONDecodeError is a ValueError)
        raise _NotJson from None
    if line.count(b"[") + line.count(b"{") > MAX_DEPTH:
        check_depth(doc, "", _NotJson)
    return doc


def _parse(
    stream: BinaryIO, source: str, malformed: list[MalformedRecord]
) -> Iterator[tuple[int, dict | None]]:
    """``(end offset, record)`` for each whole line, the record None for a malformed one (added
    to ``malformed``, with a warning); a last line cut short is not a line (yet)."""
    offset = 0
    for number, (line, size, whole) in enumerate(_lines(stream), 1):
        if not whole:
            return
        offset += size
        if line is None:
            problem = f"longer than {MAX_RECORD_BYTES} bytes (MAX_RECORD_BYTES): not a record mprrt wrote"
        else:
            try:
                record = _loads(line)
            except _NotJson:
                raise InvalidInputError(
                    f"{source}: line {number} is not a JSON record; this is not a runs file mprrt wrote, "
                    "or it was edited"
                ) from None
            problem = record_problem(record)
        if problem is None:
            yield offset, record
            continue
        malformed.append(MalformedRecord(number, problem))
        _warn(source, malformed)
        yield offset, None


def _warn(source: str, malformed: list[MalformedRecord]) -> None:
    last = malformed[-1]
    if len(malformed) <= _MAX_WARNINGS:
        message = f"{source}: line {last.line} is not a valid run record ({last.problem}); skipped, and left in the file"
    elif len(malformed) == _MAX_WARNINGS + 1:
        message = (
            f"{source}: more lines that are not valid run records, from line {last.line} on, are skipped "
            "without a warning each (the report counts them)"
        )
    else:
        return
    warnings.warn(message, MalformedRecordWarning, stacklevel=2)


def _finite(value):
    """JSON has no NaN or infinity: such a number is recorded as null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def read_run_file(path: str | os.PathLike) -> RunFile:
    """The valid records of a runs file, and the lines skipped as malformed.

    Parameters
    ----------
    path : path-like
        A ``runs.jsonl``: a regular file.

    Returns
    -------
    RunFile
        Its records by key (the last of each key), in first-recorded order, and the lines that
        are not valid run records (each with a :class:`MalformedRecordWarning`).

    Raises
    ------
    mprrt.errors.InvalidInputError
        For a missing file, one that is not a regular file (a FIFO, a device, a folder: the
        message says which), or a line other than the last that is not JSON.
    """
    p = FilePath(path)
    if not os.path.lexists(p):
        raise InvalidInputError(f"{p}: no such runs file (a sweep writes DIR/{RUNS_FILE})")
    found = RunFile(p)
    with open_input(p, "runs file", InvalidInputError) as f:  # a FIFO or a device is refused, unopened
        for _, record in _parse(f, str(p), found.malformed):
            if record is not None:
                found.records[record["key"]] = record
    return found


def read_runs(path: str | os.PathLike) -> dict[str, dict]:
    """The records of a runs file by key (the last of each key), in first-recorded order.

    Lines that are not valid run records are skipped, each with a :class:`MalformedRecordWarning`
    (:func:`read_run_file` lists them too).

    Raises
    ------
    mprrt.errors.InvalidInputError
        For a missing file, one that is not a regular file, or a line other than the last that
        is not JSON.
    """
    return read_run_file(path).records


def _open_for_append(path: FilePath) -> int:
    """A descriptor appending to ``path``, created if missing; refused unless a regular file.

    As :func:`mprrt._inputs.open_input` does for reading: the path is looked at before it is
    opened (so that no device is opened at all), the open does not block (a FIFO without a
    reader), and what was opened is looked at again.
    """

    def refuse(mode: int) -> InvalidInputError:
        return InvalidInputError(f"{path}: runs file is {file_kind(mode)}, not a regular file")

    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise InvalidInputError(f"{path}: cannot write runs file ({exc.strerror or exc})") from None
    if mode is not None and not stat.S_ISREG(mode):
        raise refuse(mode)
    flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags, 0o644)
    except OSError as exc:
        raise InvalidInputError(f"{path}: cannot write runs file ({exc.strerror or exc})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise refuse(st.st_mode)
        os.set_blocking(fd, True)
    except BaseException:
        os.close(fd)
        raise
    return fd


class RunStore:
    """The runs file of one output folder: what is done, and appending what gets done.

    Parameters
    ----------
    folder : path-like
        Created if missing; the file is ``folder/runs.jsonl``.
    """

    def __init__(self, folder: str | os.PathLike) -> None:
        self.folder = FilePath(folder)
        self.path = self.folder / RUNS_FILE
        self.records: dict[str, dict] = {}
        #: The lines skipped as no valid run record (they stay in the file).
        self.malformed: list[MalformedRecord] = []
        self._fd: int | None = None
        if os.path.lexists(self.path):  # (a dangling symlink too: reading it says so)
            # The sweep's own output, read before appending to it: not one of the command's inputs.
            with _guard.not_inputs(), open_input(self.path, "runs file", InvalidInputError) as f:
                good_end = 0
                for end, record in _parse(f, str(self.path), self.malformed):
                    good_end = end
                    if record is not None:
                        self.records[record["key"]] = record
                size = os.fstat(f.fileno()).st_size
            if good_end != size:
                self._open()
                os.ftruncate(self._fd, good_end)  # drop the line an interruption cut short

    def __contains__(self, key: str) -> bool:
        return key in self.records

    def append(self, record: dict) -> None:
        """Write ``record`` as one whole line, and make it durable before returning."""
        # Kept as written: a sweep that reports from ``records`` sees what a reread would.
        record = _finite(record)
        line = (json.dumps(record, allow_nan=False, separators=(",", ":")) + "\n").encode()
        self._open()
        written = os.write(self._fd, line)
        while written < len(line):  # a short write (a full pipe, a signal): finish the line
            written += os.write(self._fd, line[written:])
        os.fsync(self._fd)
        self.records[record["key"]] = record

    def _open(self) -> None:
        """Open the file for appending (made if missing), once: a regular file only."""
        if self._fd is not None:
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        _guard.check_output(self.path)
        self._fd = _open_for_append(self.path)

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> RunStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
