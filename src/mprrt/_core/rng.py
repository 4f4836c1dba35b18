"""Random numbers: xoshiro128** (Blackman and Vigna) on 32-bit words.

The same stream compiled or interpreted (``NUMBA_DISABLE_JIT=1``), bit for bit: the 32-bit
words are held in uint64 and masked, so neither mode overflows, and a double takes 53 bits of
two outputs (``tests/test_core.py``). The state is a uint64[4] array; seeding is Python's
(:func:`mprrt.planning._common.rng_state`).
"""

from __future__ import annotations

import numpy as np

from ._jit import njit

_MASK32 = np.uint64(0xFFFFFFFF)
_U5 = np.uint64(5)
_U6 = np.uint64(6)
_U7 = np.uint64(7)
_U9 = np.uint64(9)
_U11 = np.uint64(11)
_U32 = np.uint64(32)


@njit(cache=True, inline="always")
def _rotl32(x, k):
    return ((x << k) | (x >> (_U32 - k))) & _MASK32


@njit(cache=True, inline="always")
def rng_next32(s):
    """Next 32-bit output of the xoshiro128** state ``s`` (uint64[4] holding 32-bit words)."""
    result = (_rotl32((s[1] * _U5) & _MASK32, _U7) * _U9) & _MASK32
    t = (s[1] << _U9) & _MASK32
    s[2] ^= s[0]
    s[3] ^= s[1]
    s[1] ^= s[2]
    s[0] ^= s[3]
    s[2] ^= t
    s[3] = _rotl32(s[3], _U11)
    return result


@njit(cache=True, inline="always")
def rng_uniform(s):
    """A double in [0, 1) with 53 random bits."""
    a = float(rng_next32(s) >> _U5)  # 27 bits
    b = float(rng_next32(s) >> _U6)  # 26 bits
    return (a * 67108864.0 + b) / 9007199254740992.0
