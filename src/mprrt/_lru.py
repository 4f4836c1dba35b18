"""A small least-recently-used cache, for what is costly to build and reused across runs.

Objects such as a world keep one of these as an explicit attribute (its collision indexes, its
cost-to-go bounds), so that a caller can see and empty it, and a long sweep over many robots or
goals on one map cannot grow it without bound.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

__all__ = ["LRUCache"]

V = TypeVar("V")


class LRUCache(Generic[V]):
    """At most ``size`` values by key; the least recently used goes first.

    Examples
    --------
    >>> cache = LRUCache(2)
    >>> [cache.get_or_build(k, lambda: k * 10) for k in (1, 2, 1, 3)]
    [10, 20, 10, 30]
    >>> sorted(cache.keys())  # 2 was the least recently used
    [1, 3]
    """

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self._items: OrderedDict[Hashable, V] = OrderedDict()

    def get_or_build(self, key: Hashable, build: Callable[[], V]) -> V:
        """The value for ``key``, built with ``build()`` (and kept) when it is not cached."""
        if key in self._items:
            self._items.move_to_end(key)
            return self._items[key]
        value = build()
        self._items[key] = value
        while len(self._items) > self.size:
            self._items.popitem(last=False)
        return value

    def __contains__(self, key: Hashable) -> bool:
        return key in self._items

    def __len__(self) -> int:
        return len(self._items)

    def keys(self) -> list[Hashable]:
        return list(self._items)

    def clear(self) -> None:
        """Forget every value."""
        self._items.clear()
