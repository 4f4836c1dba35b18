"""A set of motion primitives with arrays precomputed for vectorised application."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from .._checks import finite_array, finite_float, no_bools
from ..errors import PrimitiveError
from ..se2 import compose, wrap_angle
from .primitive import MotionPrimitive

__all__ = ["MAX_BINS", "MAX_SET_SAMPLES", "PrimitiveSet"]

#: Most heading bins a set may have (one per degree).
MAX_BINS = 360

#: Most rows of the padded sample array (primitives x the longest one's samples), 24 MB: the
#: planners apply every row at each node, and one long primitive pads all the others to its length.
MAX_SET_SAMPLES = 1_000_000


class PrimitiveSet(Sequence[MotionPrimitive]):
    """An ordered, immutable set of primitives plus the arrays the planners use.

    A fixed set applies every primitive at every node. A heading-dependent set (a state
    lattice's, read from a nav2 or SBPL file or generated) has one group of primitives per
    start heading: a node uses the group of the heading nearest its own (its heading bin).

    Parameters
    ----------
    primitives : iterable of MotionPrimitive
        At least one; names must be unique; the number of primitives times the longest one's
        sample count at most :data:`MAX_SET_SAMPLES`. Each is in the robot's frame: it starts
        at the origin heading along +x, whatever its bin's heading.
    name : str
        Label shown in figures and path files.
    headings : sequence of float, optional
        The start heading of each bin, radians (any values, distinct after wrapping to
        [-pi, pi), in bin order; they need not be evenly spaced). None for a fixed set.
    start_bins : sequence of int, optional
        With ``headings``: the bin of each primitive (an index into ``headings``). Every bin
        must have at least one primitive. The primitives are kept in bin order (stably), so the
        rows of bin ``b`` are ``bin_starts[b]`` to ``bin_starts[b + 1]``.
    resolution : float, optional
        The lattice cell size the set was made for (map units), when it is a lattice's: every
        primitive then ends on a cell of that size, and maps of another resolution are refused
        unless the set is rescaled.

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
    bin_headings : numpy.ndarray, shape (B,)
        The bins' start headings, wrapped to [-pi, pi); ``[0.0]`` for a fixed set.
    bin_starts : numpy.ndarray of int, shape (B + 1,)
    start_bins : numpy.ndarray of int, shape (P,)
        Each primitive's bin.
    max_step : float
        Longest stretch of motion between consecutive samples over the set (see
        :attr:`MotionPrimitive.step`); the collision checker's margin grows by half of it.
    reach : float
        Largest distance of any sample position from the origin.

    Examples
    --------
    >>> from mprrt.primitives import car_set
    >>> s = car_set([(45.0, 1.0)], straight_length=0.785)
    >>> len(s), s.samples.shape[0], s.n_bins
    (3, 3, 1)

    A set with a primitive per heading of the four axes:

    >>> import math
    >>> arrows = [MotionPrimitive.arc(f"ahead{i}", 0.0, 1.0) for i in range(4)]
    >>> lattice = PrimitiveSet(arrows, headings=[0, math.pi / 2, math.pi, -math.pi / 2],
    ...                        start_bins=[0, 1, 2, 3], resolution=1.0)
    >>> lattice.bin_of(1.5), [p.name for p in lattice.primitives_at(3.1)]
    (1, ['ahead2'])
    """

    def __init__(
        self,
        primitives: Iterable[MotionPrimitive],
        name: str = "custom",
        *,
        headings: Sequence[float] | None = None,
        start_bins: Sequence[int] | None = None,
        resolution: float | None = None,
    ) -> None:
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
        bin_headings, bins = _bins(headings, start_bins, len(prims), self.name)
        order = np.argsort(bins, kind="stable")
        prims = tuple(prims[i] for i in order)
        bins = bins[order]
        self.heading_dependent = headings is not None
        self.bin_headings = bin_headings
        self.start_bins = bins
        self.bin_starts = np.searchsorted(bins, np.arange(len(bin_headings) + 1)).astype(np.int64)
        sizes = np.diff(self.bin_starts)
        if (sizes == 0).any():
            b = int(np.argmax(sizes == 0))
            raise PrimitiveError(
                f"primitive set {name!r}: heading bin {b} ({math.degrees(bin_headings[b]):g} deg) has "
                f"no primitives: every start heading needs at least one"
            )
        self.resolution = None if resolution is None else _resolution(resolution, self.name)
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
            self.bin_headings,
            self.bin_starts,
            self.start_bins,
        ):
            arr.setflags(write=False)

    @property
    def n_bins(self) -> int:
        """Number of heading bins (1 for a fixed set)."""
        return len(self.bin_headings)

    @property
    def max_bin_size(self) -> int:
        """Most primitives in one bin: how many a node can try."""
        return int(np.max(np.diff(self.bin_starts)))

    def bin_of(self, yaw: float) -> int:
        """The bin of heading ``yaw``: the one whose heading is nearest (the lowest on a tie)."""
        if len(self.bin_headings) == 1:
            return 0
        return int(np.argmin(np.abs(wrap_angle(float(yaw) - self.bin_headings))))

    def rows(self, yaw: float) -> range:
        """The rows (primitive indexes) that apply at heading ``yaw``."""
        b = self.bin_of(yaw)
        return range(int(self.bin_starts[b]), int(self.bin_starts[b + 1]))

    def primitives_at(self, yaw: float) -> list[MotionPrimitive]:
        """The primitives that apply at heading ``yaw``."""
        return [self._primitives[i] for i in self.rows(yaw)]

    def motion_bound(self, reach: float) -> float:
        """Longest way a body point within ``reach`` of the reference point moves between two
        consecutive samples of any primitive (:meth:`MotionPrimitive.motion_bound`)."""
        return max(p.motion_bound(reach) for p in self._primitives)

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
        """End poses of the primitives that apply at ``pose`` (those of its heading bin).

        Parameters
        ----------
        pose : array_like, shape (3,)

        Returns
        -------
        numpy.ndarray, shape (P_b, 3)
            Rows in the order of :meth:`rows`; all P for a fixed set.
        """
        pose = np.asarray(pose, dtype=np.float64)
        rows = self.rows(pose[2])
        return compose(pose, self.ends[rows.start : rows.stop])

    def apply_samples(self, pose: np.ndarray) -> np.ndarray:
        """All samples of the primitives that apply at ``pose``, shape (P_b, S, 3)."""
        pose = np.asarray(pose, dtype=np.float64)
        rows = self.rows(pose[2])
        return compose(pose, self.samples[rows.start : rows.stop])


def _bins(headings, start_bins, n: int, name: str) -> tuple[np.ndarray, np.ndarray]:
    """The bins' headings (B,) and each primitive's bin (n,), checked."""
    if headings is None:
        if start_bins is not None:
            raise PrimitiveError(f"primitive set {name!r}: start_bins needs headings")
        return np.zeros(1), np.zeros(n, dtype=np.int64)
    yaws = finite_array(headings, f"primitive set {name!r} headings", (None,), error=PrimitiveError)
    if not 1 <= len(yaws) <= MAX_BINS:
        raise PrimitiveError(f"primitive set {name!r}: 1 to {MAX_BINS} headings, got {len(yaws)}")
    yaws = wrap_angle(yaws)
    gaps = np.abs(wrap_angle(yaws[:, None] - yaws[None, :])) + np.eye(len(yaws))
    if (gaps < 1e-9).any():
        i, j = np.argwhere(gaps < 1e-9)[0]
        raise PrimitiveError(
            f"primitive set {name!r}: headings {i} and {j} are the same ({math.degrees(yaws[i]):g} deg)"
        )
    if start_bins is None:
        raise PrimitiveError(f"primitive set {name!r}: headings need start_bins, one per primitive")
    no_bools(start_bins, f"primitive set {name!r} start_bins", error=PrimitiveError)
    try:
        bins = np.asarray(start_bins)
        ok = bins.shape == (n,) and np.issubdtype(bins.dtype, np.integer)
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise PrimitiveError(f"primitive set {name!r}: start_bins must be {n} integers, one per primitive")
    bad = (bins < 0) | (bins >= len(yaws))
    if bad.any():
        raise PrimitiveError(
            f"primitive set {name!r}: start bin {int(bins[bad][0])} is not one of the {len(yaws)} headings"
        )
    return yaws, bins.astype(np.int64)


def _resolution(value: object, name: str) -> float:
    res = finite_float(value, f"primitive set {name!r} resolution", error=PrimitiveError)
    if not 1e-6 <= res <= 1e6:
        raise PrimitiveError(f"primitive set {name!r}: resolution must be from 1e-6 to 1e6, got {res:g}")
    return res
