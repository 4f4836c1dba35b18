"""Opening input files: regular files only, never blocking, at most so many bytes.

Every reader of a user's file opens it here. A FIFO, a device (``/dev/zero``), a socket or a
directory is refused with a message that says what the path is, before anything is read, and
the open itself never blocks: a FIFO without a writer would otherwise hang the command for ever.
The file is also remembered as an input of the running command (:mod:`mprrt._guard`), so that
no output is written over it.
"""

from __future__ import annotations

import contextlib
import os
import stat
from pathlib import Path as FilePath
from typing import BinaryIO

from . import _guard

__all__ = ["MAX_FILE_BYTES", "file_kind", "is_regular_file", "open_input", "read_bytes"]

#: Largest input file read, in bytes: a bound on what any input can make a reader hold.
MAX_FILE_BYTES = 256 * 2**20

_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def file_kind(mode: int) -> str:
    """What a file of ``st_mode`` ``mode`` is, in words (``"a FIFO (named pipe)"``)."""
    for test, words in _KINDS:
        if test(mode):
            return words
    return "a regular file" if stat.S_ISREG(mode) else "not a regular file"


def is_regular_file(path: str | os.PathLike) -> bool:
    """Whether ``path`` is (a symlink to) a regular file; False when it cannot be looked at."""
    try:
        return stat.S_ISREG(os.stat(path).st_mode)
    except (OSError, ValueError):
        return False


def open_input(path: str | os.PathLike, kind: str, error: type[Exception]) -> BinaryIO:
    """Open ``path`` for reading in binary mode, if it is a regular file.

    Parameters
    ----------
    path : path-like
    kind : str
        What the file is, for messages (``"map file"``).
    error : type
        The exception raised, with a message naming the file.

    Returns
    -------
    file object
        Open for reading; the caller closes it.

    Raises
    ------
    error
        For a missing or unreadable file, or one that is not a regular file (a directory, a FIFO,
        a device, a socket): the message says which.
    """
    p = FilePath(path)
    try:
        # Looked at before opening, so that no device is opened at all (opening some has effects).
        mode = os.stat(p).st_mode
    except OSError as exc:
        raise error(f"{p}: cannot read {kind} ({exc.strerror or exc})") from None
    except ValueError as exc:  # a NUL in the name (callers refuse it first)
        raise error(f"{p}: cannot read {kind} ({exc})") from None
    if not stat.S_ISREG(mode):
        raise error(f"{p}: {kind} is {file_kind(mode)}, not a regular file")
    try:
        # O_NONBLOCK: should the path have become a FIFO since, the open still returns at once.
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise error(f"{p}: cannot read {kind} ({exc.strerror or exc})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise error(f"{p}: {kind} is {file_kind(st.st_mode)}, not a regular file")
        os.set_blocking(fd, True)
        stream = os.fdopen(fd, "rb")
    except BaseException:
        with contextlib.suppress(OSError):
            os.close(fd)
        raise
    _guard.note_input(p, st)
    return stream


def read_bytes(
    path: str | os.PathLike,
    kind: str,
    error: type[Exception],
    *,
    limit: int | None = None,
    limit_name: str = "MAX_FILE_BYTES",
) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` (default :data:`MAX_FILE_BYTES`);
    ``error`` names the file if it cannot be read, is not a regular file, or is larger."""
    p = FilePath(path)
    if limit is None:
        limit = MAX_FILE_BYTES
    chunks: list[bytes] = []
    size = 0
    with open_input(p, kind, error) as stream:
        try:
            # In chunks: read(limit) would reserve the whole limit for a small file.
            while chunk := stream.read(1 << 20):
                size += len(chunk)
                if size > limit:
                    raise error(f"{p}: {kind} is larger than the limit of {limit} bytes ({limit_name})")
                chunks.append(chunk)
        except OSError as exc:
            raise error(f"{p}: cannot read {kind} ({exc.strerror or exc})") from None
    return b"".join(chunks)
