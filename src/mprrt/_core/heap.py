"""A binary heap on (key, tie, value): least key first, then least tie, then least value.

The lattice search's open list (:class:`~mprrt._core.structs.Heap`): three arrays of one
length, so that entries compare without Python objects and ties break the same way on every
machine.
"""

from __future__ import annotations

from ._jit import njit


@njit(cache=True, inline="always")
def _hless(hk, ht, hv, a, b):
    if hk[a] != hk[b]:
        return hk[a] < hk[b]
    if ht[a] != ht[b]:
        return ht[a] < ht[b]
    return hv[a] < hv[b]


@njit(cache=True, inline="always")
def _hswap(hk, ht, hv, a, b):
    k = hk[a]
    hk[a] = hk[b]
    hk[b] = k
    t = ht[a]
    ht[a] = ht[b]
    ht[b] = t
    v = hv[a]
    hv[a] = hv[b]
    hv[b] = v


@njit(cache=True, inline="always")
def heap_push_arrays(hk, ht, hv, size, key, tie, value):
    """:func:`heap_push` on the heap's arrays (a kernel's hot loop passes arrays, not the
    struct, whose every call would count references to its arrays)."""
    i = size
    hk[i] = key
    ht[i] = tie
    hv[i] = value
    while i > 0:
        up = (i - 1) >> 1
        if not _hless(hk, ht, hv, i, up):
            break
        _hswap(hk, ht, hv, i, up)
        i = up
    return size + 1


@njit(cache=True, inline="always")
def heap_pop_arrays(hk, ht, hv, size):
    """:func:`heap_pop` on the heap's arrays."""
    key = hk[0]
    tie = ht[0]
    value = hv[0]
    size -= 1
    if size > 0:
        hk[0] = hk[size]
        ht[0] = ht[size]
        hv[0] = hv[size]
        i = 0
        while True:
            a = 2 * i + 1
            if a >= size:
                break
            b = a + 1
            if b < size and _hless(hk, ht, hv, b, a):
                a = b
            if not _hless(hk, ht, hv, a, i):
                break
            _hswap(hk, ht, hv, i, a)
            i = a
    return key, tie, value, size


@njit(cache=True)
def heap_push(heap, size, key, tie, value):
    """Push onto a heap of ``size`` entries; returns the new size."""
    return heap_push_arrays(heap.keys, heap.ties, heap.values, size, key, tie, value)


@njit(cache=True)
def heap_pop(heap, size):
    """Remove the least entry; returns (key, tie, value, new size). ``size`` must be > 0."""
    return heap_pop_arrays(heap.keys, heap.ties, heap.values, size)
