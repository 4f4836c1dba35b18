"""numba's ``njit`` for the core's kernels, with numba's cache set up first.

Every kernel module imports ``njit`` from here rather than from numba, so that before the first
kernel is defined numba's cache folder is chosen (:func:`mprrt._core._configure_cache`) and the
kernels' cache entries are stamped with the whole core's sources
(:func:`mprrt._core._stamp_kernels_with_the_package`); both are read when a function is
decorated. The package itself loads no numba, so that :mod:`mprrt._core.layout` is free to import.
"""

from __future__ import annotations

from . import _configure_cache, _stamp_kernels_with_the_package

_configure_cache()
_stamp_kernels_with_the_package()

from numba import njit  # noqa: E402  (after the set-up above, on purpose)

__all__ = ["njit"]
