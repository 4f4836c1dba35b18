"""A set of motion primitives with arrays precomputed for vectorised application."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from ..errors import PrimitiveError
from ..se2 import compose
from .primitive import MotionPrimitive

__all__ = ["MAX_SET_SAMPLES", "PrimitiveSet"]

#: Most rows of the padded sample array (primitives x the longest one's samples), 24 MB: the
#: planners apply every row at each node, and one long primitive pads all the others to its length.
MAX_SET_SAMPLES = 1_000_000


class PrimitiveSet(Sequence[MotionPrimitive]):
    """An ordered, immutable set of primitives plus the arrays the planners use.

    Parameters
    ----------
    primitives : iterable of MotionPrimitive
        At least one; names must be unique; the number of primitives times the longest one's
        sample count at most :data:`MAX_SET_SAMPLES`.
    name : str
        Label shown in figures and path files.

    Attributes
    ----------
    ends : numpy.ndarray, shape (P, 3)
        Local end poses.
    samples : numpy.ndarray, shape (P, S, 3)
        Local samples, each row padded to the longest by repeating its last sample, so that
        applying every primitive at a pose is one broadcast :func:`mprrt.se2.compose`.
    counts : numpy.ndarray of int, shape (P,)
        Number of real samples per primitive.
    costs, lengths : numpy.ndarray, shape (P,)
    directions : numpy.ndarray of int, shape (P,)
    max_step : float
        Longest stretch of motion between consecutive samples over the set (see
        :attr:`MotionPrimitive.step`); the collision checker's margin grows by half of it.
    reach : float
        Largest distance of any sample position from the origin.

    Notes
    -----
    A fixed set applies the same primitives at every node. State-dependent sets (lattice
    primitives per heading bin, primitives per speed) will select rows by a small discrete
    state index; a fixed set has exactly one state.

    Examples
    --------
    >>> from mprrt.primitives import car_set
    >>> s = car_set([(45.0, 1.0)], straight_length=0.785)
    >>> len(s), s.samples.shape[0]
    (3, 3)
    """

    def __init__(self, primitives: Iterable[MotionPrimitive], name: str = "custom") -> None:
        prims = tuple(primitives)
        if not prims:
            raise PrimitiveError(f"primitive set {name!r} is empty: give at least one primitive")
        for p in prims:
            if not isinstance(p, MotionPrimitive):
                raise PrimitiveError(f"primitive set {name!r} holds {p!r}, not a MotionPrimitive")
        names = [p.name for p in prims]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise PrimitiveError(f"primitive set {name!r} repeats primitive names {dupes}")
        self.name = str(name)
        self._primitives = prims
        n_max = max(len(p.samples) for p in prims)
        if len(prims) * n_max > MAX_SET_SAMPLES:
            longest = max(prims, key=lambda p: len(p.samples))
            raise PrimitiveError(
                f"primitive set {name!r}: {len(prims)} primitives padded to {n_max} samples (those of "
                f"{longest.name!r}) is more than the limit of {MAX_SET_SAMPLES} (MAX_SET_SAMPLES)"
            )
        samples = np.empty((len(prims), n_max, 3))
        for i, p in enumerate(prims):
            samples[i, : len(p.samples)] = p.samples
            samples[i, len(p.samples) :] = p.samples[-1]
        self.samples = samples
        self.counts = np.array([len(p.samples) for p in prims], dtype=np.int64)
        self.ends = np.array([p.end for p in prims])
        self.costs = np.array([p.cost for p in prims])
        self.lengths = np.array([p.length for p in prims])
        self.directions = np.array([p.direction for p in prims], dtype=np.int64)
        self.max_step = max(p.step for p in prims)
        self.reach = float(np.max(np.hypot(samples[..., 0], samples[..., 1])))
        for arr in (
            self.samples,
            self.counts,
            self.ends,
            self.costs,
            self.lengths,
            self.directions,
        ):
            arr.setflags(write=False)

    # Sequence protocol
    def __len__(self) -> int:
        return len(self._primitives)

    def __getitem__(self, index):  # type: ignore[override]
        return self._primitives[index]

    def __repr__(self) -> str:
        return f"PrimitiveSet({self.name!r}, {[p.name for p in self._primitives]})"

    @property
    def names(self) -> list[str]:
        """Primitive names, in order."""
        return [p.name for p in self._primitives]

    def apply(self, pose: np.ndarray) -> np.ndarray:
        """End poses of every primitive applied at ``pose``.

        Parameters
        ----------
        pose : array_like, shape (3,)

        Returns
        -------
        numpy.ndarray, shape (P, 3)
        """
        return compose(np.asarray(pose, dtype=np.float64), self.ends)

    def apply_samples(self, pose: np.ndarray) -> np.ndarray:
        """All samples of every primitive applied at ``pose``, shape (P, S, 3)."""
        return compose(np.asarray(pose, dtype=np.float64), self.samples)
