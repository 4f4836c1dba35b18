"""``runs.jsonl``: a sweep's results, one JSON record a line, that survive interruption.

Only the sweep's own process writes the file, and each record goes in with one ``write`` of the
whole line on a file opened for appending, then ``fsync``: Ctrl-C lands between records, never
inside one. A line cut short by something harder (a killed machine, a full disk) is dropped when
the file is next read, and cut off before the next record is appended. A key recorded twice
(a run retried) counts its last record.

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
from collections.abc import Iterable, Iterator
from pathlib import Path as FilePath

from .. import _guard
from .._inputs import file_kind, open_input
from ..errors import InvalidInputError

__all__ = ["RUNS_FILE", "RunStore", "read_runs"]

RUNS_FILE = "runs.jsonl"


def _parse(lines: Iterable[bytes], source: str) -> Iterator[tuple[int, dict | None]]:
    """``(end offset, record or None)`` for each line; None for a line that is not a record."""
    offset = 0
    for number, line in enumerate(lines, 1):
        offset += len(line)
        if not line.endswith(b"\n"):  # cut short: not a record (yet)
            yield offset - len(line), None
            return
        try:
            record = json.loads(line)
        except (UnicodeDecodeError, ValueError):
            raise InvalidInputError(
                f"{source}: line {number} is not a JSON record; this is not a runs file mprrt wrote, "
                "or it was edited"
            ) from None
        if not isinstance(record, dict) or not isinstance(record.get("key"), str):
            raise InvalidInputError(f"{source}: line {number} is not a run record (it has no 'key')")
        yield offset, record


def _finite(value):
    """JSON has no NaN or infinity: such a number is recorded as null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def read_runs(path: str | os.PathLike) -> dict[str, dict]:
    """The records of a runs file by key (the last of each key), in first-recorded order.

    Raises
    ------
    mprrt.errors.InvalidInputError
        For a missing file, or a line other than the last that is not a run record.
    """
    p = FilePath(path)
    if not os.path.lexists(p):
        raise InvalidInputError(f"{p}: no such runs file (a sweep writes DIR/{RUNS_FILE})")
    records: dict[str, dict] = {}
    with open_input(p, "runs file", InvalidInputError) as f:  # a FIFO or a device is refused, unopened
        for _, record in _parse(f, str(p)):
            if record is not None:
                records[record["key"]] = record
    return records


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
        self._fd: int | None = None
        if os.path.lexists(self.path):  # (a dangling symlink too: reading it says so)
            # The sweep's own output, read before appending to it: not one of the command's inputs.
            with _guard.not_inputs(), open_input(self.path, "runs file", InvalidInputError) as f:
                good_end = 0
                for end, record in _parse(f, str(self.path)):
                    if record is None:
                        break
                    good_end = end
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
