"""Write output files whole or not at all: write a temporary file beside, then rename.

:func:`atomic_path` does it for one file; :class:`OutputSet` for several that belong together
(``mprrt plan``'s path file and figures), which appear together or not at all.

Errors never name a temporary file: the user asked for ``out/plan.png`` and never heard of
``out/.plan.png.1ofe169c.png``, so every error raised while writing names the file asked for.
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
import signal
import threading
from collections.abc import Iterable, Iterator
from pathlib import Path as FilePath

from ._guard import check_output
from .errors import InvalidInputError, MprrtError

# Temporary files this process has made and not yet renamed or removed, with the pid that made
# them (a forked child inherits the dict, not the files): what remove_temporaries() removes.
_live: dict[FilePath, int] = {}


def _temporary_beside(target: FilePath) -> FilePath:
    """Create an empty temporary file beside ``target`` (same directory, so renaming is atomic).

    Its name is ``.<name>.<random><suffix>``: hidden, and with the suffix writers choose their
    format by; its permissions are a new file's. It is listed in ``_live`` before it exists, so
    that a signal handler calling :func:`remove_temporaries` never misses it.
    """
    while True:
        tmp = target.parent / f".{target.name}.{secrets.token_hex(4)}{target.suffix}"
        _live[tmp] = os.getpid()
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            return tmp
        except FileExistsError:
            del _live[tmp]  # a name taken already (one chance in 4 billion): draw another
        except BaseException:  # a failed open, or Ctrl-C just after it
            with contextlib.suppress(OSError):
                tmp.unlink(missing_ok=True)
            _live.pop(tmp, None)
            raise


def _remove_temporary(tmp: FilePath) -> None:
    tmp.unlink(missing_ok=True)
    _live.pop(tmp, None)


def _rename(tmp: FilePath, target: FilePath) -> None:
    os.replace(tmp, target)
    _live.pop(tmp, None)


def remove_temporaries() -> None:
    """Remove every temporary file this process has made and not yet put in place.

    For a signal handler that must end the process at once (``os._exit``), which skips the
    ``finally`` blocks that would remove them.
    """
    me = os.getpid()
    for tmp, pid in list(_live.items()):
        if pid == me:
            with contextlib.suppress(OSError):
                tmp.unlink(missing_ok=True)
            _live.pop(tmp, None)


def _blame(exc: BaseException, target: FilePath) -> None:
    """Make ``exc`` name ``target`` instead of a temporary file of it (in place).

    A temporary file of ``target`` has ``.<name>.`` in its name: the one made here, and the one a
    writer makes beside a staged temporary file (``..<name>.<random><suffix>.<random><suffix>``).
    An OSError with an errno that names no file (a full disk, on ``write``) gets ``target`` too.
    """
    marker = f".{target.name}."
    if isinstance(exc, OSError):
        for attr in ("filename", "filename2"):
            name = getattr(exc, attr)
            base = None if name is None else FilePath(os.fsdecode(name)).name
            if base is not None and base.startswith(".") and marker in base:
                setattr(exc, attr, str(target))
        if exc.filename is None and exc.errno is not None:  # (else str(exc) would lose its message)
            exc.filename = str(target)
    elif isinstance(exc, MprrtError) and len(exc.args) == 1 and isinstance(exc.args[0], str):
        # e.g. ffmpeg's last line of output, which names the file it was writing
        name, suffix = re.escape(target.name), re.escape(target.suffix)
        token = re.compile(rf"(?:[^\s'\"]*/)?\.?\.{name}\.\w+{suffix}(?:\.\w+{suffix})?")
        exc.args = (token.sub(lambda _: str(target), exc.args[0]),)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[FilePath]:
    """Yield a temporary path beside ``path``; on success it replaces ``path`` in one rename.

    If the body raises (KeyboardInterrupt included), the temporary file is removed and ``path``
    is left untouched. Errors name ``path``, not the temporary file. Within a command, ``path``
    is checked first as :func:`check_writable` does (never an input, never a file not named).
    """
    target = FilePath(path)
    check_output(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp_path: FilePath | None = None
    try:
        tmp_path = _temporary_beside(target)
        yield tmp_path
        _rename(tmp_path, target)
        tmp_path = None
    except (OSError, MprrtError) as exc:
        _blame(exc, target)
        raise
    finally:
        if tmp_path is not None:
            _remove_temporary(tmp_path)


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def check_writable(path: str | os.PathLike) -> FilePath:
    """Check that a file could be written at ``path`` now, without writing anything.

    ``path`` must not be a directory; its nearest existing ancestor must be a directory this
    process may create files (and directories) in. Within a command (:mod:`mprrt._guard`),
    ``path`` must not be one of its inputs, nor an existing file the user did not name.

    Raises
    ------
    InvalidInputError
        Naming ``path``, and the ancestor at fault if that is the problem.
    """
    target = FilePath(path)
    check_output(target)
    if target.is_dir():
        raise InvalidInputError(f"cannot write {str(target)!r}: it is a directory")
    parent = target.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise InvalidInputError(f"cannot write {str(target)!r}: {str(parent)!r} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InvalidInputError(f"cannot write {str(target)!r}: no permission to write in {str(parent)!r}")
    return target


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Hold Ctrl-C back for the body (a few renames), then deliver it.

    Only the main thread can set signal handlers; elsewhere the body runs as it is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: received.append(signum))
    try:
        yield
    finally:
        # (None: a handler set outside Python, which cannot be put back; the default then)
        handler = signal.default_int_handler if previous is None else previous
        signal.signal(signal.SIGINT, handler)
        if received:
            _deliver_sigint(handler)


def _deliver_sigint(handler) -> None:
    """Do now what ``handler`` would have done with a Ctrl-C.

    Not by raising the signal again: Python runs a signal's handler at the next check its loop
    makes, which can fall inside a finaliser or a weakref callback, where the KeyboardInterrupt
    is printed and dropped (the test suite saw a deferred Ctrl-C end a run with status 0).
    """
    if handler is signal.default_int_handler:
        raise KeyboardInterrupt
    if callable(handler):
        handler(signal.SIGINT, None)
    elif handler == signal.SIG_DFL:
        signal.raise_signal(signal.SIGINT)  # the process ends, as Ctrl-C would have ended it
    # SIG_IGN: Ctrl-C was ignored before the renames, and is now


class OutputSet:
    """Output files that belong together, written all or none, and never mixed with older ones.

    Parameters
    ----------
    targets : iterable of path-like
        The files that may be written, in the order they are put in place: give the one that
        describes the others (the path file) last. They are checked at once with
        :func:`check_writable`, so a bad output fails before the long work that fills it.

    Notes
    -----
    Writing happens in two phases. :meth:`stage` gives a temporary file beside a target to render
    into; when every output is rendered, :meth:`commit` renames them into place, in the order of
    ``targets``. No rename happens before everything is rendered, so a failure or Ctrl-C while
    rendering removes the temporary files and leaves every previous output as it was.

    POSIX cannot rename several files at once; the commit is a few renames in the same directory
    (microseconds), with Ctrl-C held back until they are done, so an interrupt leaves either the
    whole old set or the whole new one. Putting the describing file last means that whoever reads
    a new path file finds the figures of the same run beside it; a reader in the microseconds of
    the commit may see new figures with the old path file, never the reverse. Only a rename that
    fails half-way (the directory changed under us, since every target was checked) can leave a
    mix, and then the error names the file.

    Targets not staged (``robot.gif`` when no path was found) are not touched.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp())
    >>> with OutputSet([out / "a.txt", out / "b.txt"]) as outputs:
    ...     for name in ("a.txt", "b.txt"):
    ...         with outputs.stage(out / name) as tmp:
    ...             _ = tmp.write_text(name)
    >>> sorted(p.name for p in out.iterdir())
    ['a.txt', 'b.txt']
    """

    def __init__(self, targets: Iterable[str | os.PathLike]) -> None:
        self._targets = [FilePath(t) for t in targets]
        if len(set(self._targets)) != len(self._targets):
            raise ValueError(f"an output is listed twice: {[str(t) for t in self._targets]}")
        for target in self._targets:
            check_writable(target)
        self._staged: dict[FilePath, FilePath] = {}
        self._made_dirs: list[FilePath] = []
        self.written: list[FilePath] = []  # what commit put in place, in order

    def __enter__(self) -> OutputSet:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.discard()

    @contextlib.contextmanager
    def stage(self, target: str | os.PathLike) -> Iterator[FilePath]:
        """Yield a temporary file beside ``target`` for the body to write ``target``'s content to.

        It has ``target``'s suffix, so writers that choose the format by suffix can take it as
        their output. If the body raises, the temporary file is removed; errors name ``target``.
        """
        target = FilePath(target)
        if target not in self._targets:
            raise ValueError(f"{str(target)!r} is not one of this set's outputs")
        if target in self._staged:
            raise ValueError(f"{str(target)!r} is staged already")
        tmp: FilePath | None = None
        try:
            self._make_parents(target)
            tmp = _temporary_beside(target)
            yield tmp
        except BaseException as exc:
            if tmp is not None:
                _remove_temporary(tmp)
            if isinstance(exc, (OSError, MprrtError)):
                _blame(exc, target)
            raise
        self._staged[target] = tmp

    def commit(self) -> list[FilePath]:
        """Put every staged file in place, in the order of ``targets``; return their targets."""
        done = self.written
        try:
            with _sigint_deferred():
                for target in self._targets:
                    tmp = self._staged.get(target)
                    if tmp is None:
                        continue
                    try:
                        _rename(tmp, target)
                    except OSError as exc:
                        _blame(exc, target)
                        raise
                    del self._staged[target]
                    done.append(target)
            self._made_dirs.clear()  # they hold the outputs now
        finally:
            self.discard()  # after a failed rename: the rest stay temporary, so remove them
        return done

    def discard(self) -> None:
        """Remove every staged temporary file (and the directories staging made, when empty)."""
        for tmp in self._staged.values():
            _remove_temporary(tmp)
        self._staged.clear()
        for folder in reversed(self._made_dirs):
            with contextlib.suppress(OSError):
                folder.rmdir()
        self._made_dirs.clear()

    def _make_parents(self, target: FilePath) -> None:
        missing = []
        parent = target.parent
        while not parent.exists() and parent != parent.parent:
            missing.append(parent)
            parent = parent.parent
        for folder in reversed(missing):
            folder.mkdir(exist_ok=True)
            self._made_dirs.append(folder)
