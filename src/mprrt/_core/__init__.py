"""The compiled planning core (numba), a leaf: nothing here imports the rest of mprrt but
:mod:`mprrt.errors`. This package and :mod:`~mprrt._core.layout` load no numba, so that code
that only fills the kernels' arrays (the collision index) does not pay for it; each kernel
module takes ``njit`` from :mod:`mprrt._core._jit`, which sets numba's cache up first.

The kernels live in modules by concept (listed in :mod:`mprrt._core.kernels`, which re-exports
them all), the numbers' places in the shared flat arrays in :mod:`mprrt._core.layout`.

Compiled code is cached on disk (``@njit(cache=True)``). Numba's own rules pick the folder: the
folder ``NUMBA_CACHE_DIR`` names when it is set, otherwise the ``__pycache__`` folder beside
the kernels. When that folder cannot be written (a read-only install) and the user chose no
folder, importing a kernel module points numba at ``~/.cache/mprrt/numba`` (or a temporary folder)
through ``numba.config.CACHE_DIR``, before any kernel is defined; the environment is left
alone. Numba checks a cached kernel against its own source file only, and the kernels inline
one another across modules; so each kernel here is stamped with all of the package's sources
instead (:func:`sources_stamp`): editing any module compiles every kernel afresh, never mixing
old and new code. :func:`mprrt.warmup` (in :mod:`mprrt.planning.warmup`) compiles the kernels ahead of
time and uses :func:`is_cache_error`, :func:`damaged_files` and :func:`clear_cache` to recover
from a damaged cache.
"""

from __future__ import annotations

import glob
import hashlib
import os
import pickle
import tempfile
import traceback
from collections.abc import Iterable
from pathlib import Path as FilePath

__all__ = [
    "CACHE_ERRORS",
    "cache_folders",
    "choose_cache_dir",
    "clear_cache",
    "damaged_files",
    "is_cache_error",
    "sources_stamp",
]

_HERE = FilePath(__file__).resolve().parent


def _writable(folder: FilePath) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / f".mprrt-probe-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
        return True
    except OSError:
        return False


def _user_folders() -> list[FilePath]:
    folders = []
    try:
        folders.append(FilePath.home() / ".cache" / "mprrt" / "numba")
    except RuntimeError:  # no home folder to be found
        pass
    folders.append(FilePath(tempfile.gettempdir()) / "mprrt-numba")
    return folders


def choose_cache_dir(configured: str, package_cache: FilePath, fallbacks: Iterable[FilePath]) -> str | None:
    """The cache folder to give numba, or ``None`` to leave numba's choice alone.

    Parameters
    ----------
    configured : str
        ``numba.config.CACHE_DIR`` as numba read it (``NUMBA_CACHE_DIR`` or numba's config
        file); the user's choice wins, even one numba then cannot write (numba falls back to
        its own defaults then).
    package_cache : pathlib.Path
        The ``__pycache__`` folder beside the kernels, numba's default.
    fallbacks : iterable of pathlib.Path
        Folders to try, in order, when the default cannot be written.

    Examples
    --------
    >>> choose_cache_dir("/my/cache", FilePath("/nowhere"), []) is None
    True
    """
    if configured:
        return None
    if _writable(package_cache):
        return None
    for folder in fallbacks:
        if _writable(folder):
            return str(folder)
    return None  # nowhere to write: numba's own fallbacks decide


def _configure_cache() -> None:
    from numba import config

    chosen = choose_cache_dir(config.CACHE_DIR, FilePath(__file__).parent / "__pycache__", _user_folders())
    if chosen is not None:
        # Read when each @njit(cache=True) function is defined, so before the kernels load;
        # numba keeps a value set here across its config reloads unless NUMBA_* variables change.
        config.CACHE_DIR = chosen


def sources_stamp() -> str:
    """A digest of the source of every module of this package: what numba checks a kernel's
    cache against, in place of the kernel's own file.

    A kernel's compiled code holds the code of the kernels it calls, from other modules too,
    and numba would recompile it only when its own file changes; with this stamp a change to
    any module recompiles them all (about a minute, once). Computed when first asked for, once
    a process: the kernels are defined once.
    """
    if not _STAMP:
        digest = hashlib.sha256()
        for path in sorted(_HERE.glob("*.py")):
            digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
        _STAMP.append(digest.hexdigest())
    return _STAMP[0]


_STAMP: list[str] = []


def _stamp_kernels_with_the_package() -> None:
    """Put a cache locator first in numba's list that wraps, for a function defined in this
    package, the locator numba would have chosen (same folder, same file names), with
    :func:`sources_stamp` as its source stamp. Numba's locator classes are a documented
    extension point (``NUMBA_CACHE_LOCATOR_CLASSES`` names them too), their list is not: if it
    is missing, the kernels keep numba's per-file stamp."""
    from numba.core import caching

    impl = getattr(caching, "CacheImpl", None)
    base = getattr(caching, "_CacheLocator", None)
    classes = getattr(impl, "_locator_classes", None)
    if base is None or not isinstance(classes, list):  # pragma: no cover - another numba
        return
    if any(getattr(cls, "_mprrt_core", False) for cls in classes):
        return  # the package imported twice (a reload): one locator is enough

    class PackageStampLocator(base):
        _mprrt_core = True

        def __init__(self, inner) -> None:
            self._inner = inner

        def ensure_cache_path(self) -> None:
            self._inner.ensure_cache_path()

        def get_cache_path(self) -> str:
            return self._inner.get_cache_path()

        def get_source_stamp(self) -> str:
            return sources_stamp()

        def get_disambiguator(self) -> str:
            return self._inner.get_disambiguator()

        @classmethod
        def from_function(cls, py_func, py_file):
            try:
                if FilePath(py_file).resolve().parent != _HERE:
                    return None
            except (OSError, TypeError, ValueError):
                return None
            for other in classes:
                if other is not cls:
                    inner = other.from_function(py_func, py_file)
                    if inner is not None:
                        return cls(inner)
            return None

    classes.insert(0, PackageStampLocator)


#: What numba raises when it reads a damaged cache file. Its index (``.nbi``) and data (``.nbc``)
#: files are pickles (``numba/core/caching.py``, ``IndexDataCacheFile._load_index`` and
#: ``_load_data``), and unpickling garbage raises any of these: ``UnpicklingError`` (a bad or
#: truncated stream), ``EOFError`` (an empty file), ``ValueError`` (text that reads as a
#: malformed opcode), ``TypeError`` (a pickle of the wrong thing, as numba rebuilds it),
#: ``AttributeError`` / ``ImportError`` (a class or module that is gone), ``IndexError`` /
#: ``KeyError`` (a bad memo); ``OSError``: a file it cannot read. An index left by another numba
#: version is not an error: numba checks the version first and recompiles.
CACHE_ERRORS: tuple[type[BaseException], ...] = (
    pickle.UnpicklingError,
    EOFError,
    ValueError,
    TypeError,
    AttributeError,
    ImportError,
    IndexError,
    KeyError,
    OSError,
)


def is_cache_error(exc: BaseException) -> bool:
    """Whether ``exc`` was raised while numba read its compiled-code cache.

    Both must hold: the exception is one of :data:`CACHE_ERRORS`, and it was raised inside
    numba's cache module (its traceback passes through ``numba/core/caching.py``), so that the
    same exception raised by a planner or a kernel is never taken for a damaged cache.
    """
    if not isinstance(exc, CACHE_ERRORS):
        return False
    from numba.core import caching

    cache_module = os.path.normcase(os.path.abspath(caching.__file__))
    return any(
        os.path.normcase(os.path.abspath(frame.f_code.co_filename)) == cache_module
        for frame, _ in traceback.walk_tb(exc.__traceback__)
    )


def damaged_files(exc: BaseException) -> list[FilePath] | None:
    """The cache files of the one kernel whose cache numba was reading when it raised ``exc``
    (its index, ``<module>.<name>-<line>.pyXY.nbi``, and its data files, ``...<n>.nbc``), or
    ``None`` when the traceback does not tell which (then only :func:`clear_cache` will do).

    Numba reads both through one ``IndexDataCacheFile`` object, whose frames are in the traceback
    of a cache error (:func:`is_cache_error`); its index path is a private attribute, so any
    change there gives ``None``, never a wrong file.
    """
    from numba.core import caching

    for frame, _ in traceback.walk_tb(exc.__traceback__):
        owner = frame.f_locals.get("self")
        index = getattr(owner, "_index_path", None)
        if (
            isinstance(owner, caching.IndexDataCacheFile)
            and isinstance(index, str)
            and index.endswith(".nbi")
        ):
            index_path = FilePath(index)
            base = glob.escape(index_path.name[: -len(".nbi")])
            data = sorted(index_path.parent.glob(f"{base}.*.nbc"))
            return [index_path, *data]
    return None


def _kernel_modules() -> list[str]:
    """The names of the package's modules, which are the first word of their cache files'."""
    return sorted(path.stem for path in _HERE.glob("*.py") if path.stem != "__init__")


def cache_folders() -> list[FilePath]:
    """The folders numba keeps the kernels' compiled code in (empty when nothing is cached, as
    with ``NUMBA_DISABLE_JIT=1``)."""
    import importlib

    from numba.extending import is_jitted

    folders = set()
    for name in _kernel_modules():
        module = importlib.import_module(f"{__name__}.{name}")
        folders.update(
            obj.stats.cache_path for obj in vars(module).values() if is_jitted(obj) and obj.stats.cache_path
        )
    return sorted(FilePath(f) for f in folders)


def clear_cache() -> list[FilePath]:
    """Delete the kernels' cache files (``<module>.*.nbi``, ``<module>.*.nbc`` for each module of
    the package), numba's documented way to clear a cache; the kernels are compiled and saved
    again when next needed. Returns the files deleted."""
    removed = []
    for folder in cache_folders():
        for name in _kernel_modules():
            for path in sorted(folder.glob(f"{glob.escape(name)}.*.nb[ic]")):
                path.unlink(missing_ok=True)
                removed.append(path)
    return removed
