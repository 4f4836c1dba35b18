"""A single motion primitive: a short motion in the robot's frame, starting at the origin."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._checks import finite_array, finite_float
from ..errors import PrimitiveError
from ..se2 import wrap_angle

__all__ = [
    "DEFAULT_SPACING",
    "MAX_COST",
    "MAX_CURVATURE",
    "MAX_HEADING_STEP",
    "MAX_LENGTH",
    "MAX_SAMPLES_PER_PRIMITIVE",
    "MAX_SPACING",
    "MAX_TURN",
    "MotionPrimitive",
]

#: Largest distance between consecutive samples' positions, in map units.
DEFAULT_SPACING = 0.05
#: Largest heading change between consecutive samples of an in-place turn, in radians.
DEFAULT_TURN_SPACING = math.radians(5.0)
#: Largest sample spacing a primitive may have, map units (metres), and largest heading change
#: between consecutive samples, radians. The samples are the poses of a path file, which a
#: controller tracks and an animation draws, so they must be dense whatever a file asks for; and
#: the certified margin grows with the spacing (half a step), so a coarser one buys nothing.
MAX_SPACING = 0.1
MAX_HEADING_STEP = 0.1

# Limits, checked before any sample array is allocated, so that a hostile file fails at once with
# a message instead of asking for terabytes (length 1e12, spacing 1e-12) or hanging.
#: Most samples one primitive may have (its length over the spacing, plus its turn over 5 deg).
MAX_SAMPLES_PER_PRIMITIVE = 100_000
#: Largest |curvature| of an arc: a radius under 1e-6 map units is below the path file's
#: tolerance (1e-6), so such an arc cannot be told from a turn in place (use turn_then_straight).
MAX_CURVATURE = 1e6
#: Largest heading change of one primitive, radians (|curvature| * length, or |turn|): what
#: MAX_SAMPLES_PER_PRIMITIVE samples cover at MAX_HEADING_STEP each (far inside where the
#: heading k s would lose digits: an ulp of 1e4 is 2e-12 rad, against the 1e-6 tolerance).
MAX_TURN = 1e4
#: Longest primitive, and largest cost, accepted: sums over millions of them, and the margin of
#: half a step, stay far inside the float range (costs of 1e308 overflowed to inf).
MAX_LENGTH = 1e9
MAX_COST = 1e12

KINDS = ("arc", "turn_then_straight", "sampled")


def arc_poses(curvature: float, s: np.ndarray) -> np.ndarray:
    """Poses at signed arc lengths ``s`` along a motion of constant ``curvature`` from the origin.

    ``x = sin(k s) / k``, ``y = (1 - cos(k s)) / k``, ``yaw = k s``; a straight line when k = 0.
    """
    s = np.asarray(s, dtype=np.float64)
    if curvature == 0.0:
        return np.stack([s, np.zeros_like(s), np.zeros_like(s)], axis=-1)
    k = curvature
    return np.stack([np.sin(k * s) / k, (1.0 - np.cos(k * s)) / k, wrap_angle(k * s)], axis=-1)


@dataclass(frozen=True, eq=False)
class MotionPrimitive:
    """A precomputed motion that starts at the origin of the robot's frame.

    Build one with :meth:`arc`, :meth:`turn_then_straight` or :meth:`sampled` rather than
    directly.

    Attributes
    ----------
    name : str
        Label, unique within its set.
    kind : {"arc", "turn_then_straight", "sampled"}
        The analytic description, or ``"sampled"`` when there is only the samples.
    samples : numpy.ndarray, shape (S, 3)
        Local poses after the origin, ending at :attr:`end`, positions at most ``spacing`` apart.
    cost : float
        Cost of driving the primitive, > 0.
    length : float
        Distance travelled by the robot's centre (in-place turns add nothing).
    direction : int
        ``+1`` forward, ``-1`` reverse.
    step : float
        Longest stretch of motion between consecutive samples (the origin included), measured
        along the motion, not as a chord: the collision margin is built on it.
    curvature : float or None
        Signed curvature of an ``"arc"`` (0 for a straight).
    turn : float or None
        In-place turn of a ``"turn_then_straight"``, radians, not wrapped (``pi`` is a left turn).
    """

    name: str
    kind: str
    samples: np.ndarray = field(repr=False)
    cost: float
    length: float
    step: float
    direction: int = 1
    curvature: float | None = None
    turn: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise PrimitiveError(f"primitive {self.name!r}: kind must be one of {KINDS}, got {self.kind!r}")
        samples = finite_array(
            self.samples, f"primitive {self.name!r} samples", (None, 3), error=PrimitiveError
        )
        if len(samples) == 0:
            raise PrimitiveError(f"primitive {self.name!r} has no samples")
        samples[:, 2] = wrap_angle(samples[:, 2])
        samples.setflags(write=False)
        object.__setattr__(self, "samples", samples)
        end = samples[-1]
        if np.hypot(end[0], end[1]) < 1e-9 and abs(end[2]) < 1e-9:
            raise PrimitiveError(f"primitive {self.name!r} does not move: its end pose is the origin")
        cost = finite_float(self.cost, f"primitive {self.name!r} cost", error=PrimitiveError)
        if cost <= 0.0:
            raise PrimitiveError(f"primitive {self.name!r} cost must be greater than 0, got {self.cost!r}")
        if cost > MAX_COST:
            raise PrimitiveError(
                f"primitive {self.name!r} cost {cost:g} is more than the limit of {MAX_COST:g}"
            )
        object.__setattr__(self, "cost", cost)
        if not (0.0 <= self.step < np.inf):
            raise PrimitiveError(f"primitive {self.name!r} step must be a finite length >= 0")
        _check_dense(self.name, samples, self.step)
        object.__setattr__(self, "direction", _direction(self.direction, self.name))

    # --- constructors -------------------------------------------------------------------------

    @classmethod
    def arc(
        cls,
        name: str,
        curvature: float,
        length: float,
        *,
        direction: int = 1,
        cost: float | None = None,
        spacing: float = DEFAULT_SPACING,
    ) -> MotionPrimitive:
        """A constant-curvature motion of ``length`` (a straight when ``curvature`` is 0).

        Parameters
        ----------
        name : str
        curvature : float
            Signed curvature 1/radius; positive turns left when driving forward. At most
            :data:`MAX_CURVATURE` in size, and ``|curvature| * length`` at most :data:`MAX_TURN`.
        length : float
            Arc length driven, > 0; at most :data:`MAX_SAMPLES_PER_PRIMITIVE` ``* spacing``.
        direction : {1, -1}
            Forward or reverse.
        cost : float, optional
            Defaults to ``length``.
        spacing : float
            Largest distance between consecutive samples.

        Examples
        --------
        >>> p = MotionPrimitive.arc("left", 1.0, np.pi / 2)
        >>> p.end.round(6).tolist()
        [1.0, 1.0, 1.570796]
        """
        k = finite_float(curvature, f"primitive {name!r} curvature", error=PrimitiveError)
        length = _length(_positive(length, f"primitive {name!r} length"), name)
        spacing = _spacing(spacing)
        direction = _direction(direction, name)
        if abs(k) > MAX_CURVATURE:
            raise PrimitiveError(
                f"primitive {name!r}: curvature {k:g} is beyond +-{MAX_CURVATURE:g} (a radius under "
                f"{1 / MAX_CURVATURE:g} map units): turn in place with kind turn_then_straight instead"
            )
        if abs(k) * length > MAX_TURN:
            raise PrimitiveError(
                f"primitive {name!r}: turns by {abs(k) * length:g} rad (|curvature| * length), more "
                f"than the limit of {MAX_TURN:g} rad"
            )
        # Dense in heading too: a tight arc turns by MAX_HEADING_STEP at most from sample to sample.
        count = max(length / spacing, abs(k) * length / MAX_HEADING_STEP)
        n = _sample_count(count, name, f"length {length:g} at spacing {spacing:g}")
        s = direction * length * np.arange(1, n + 1) / n
        return cls(
            name=name,
            kind="arc",
            samples=arc_poses(k, s),
            cost=length if cost is None else cost,
            length=length,
            step=length / n,
            direction=direction,
            curvature=k,
        )

    @classmethod
    def turn_then_straight(
        cls,
        name: str,
        turn: float,
        length: float,
        *,
        direction: int = 1,
        cost: float | None = None,
        spacing: float = DEFAULT_SPACING,
        turn_spacing: float = DEFAULT_TURN_SPACING,
    ) -> MotionPrimitive:
        """Turn in place by ``turn`` radians, then drive ``length`` along the new heading.

        Parameters
        ----------
        name : str
        turn : float
            Signed in-place rotation, radians; positive is counter-clockwise; at most
            :data:`MAX_TURN` in size.
        length : float
            Straight distance after the turn, >= 0 (0 gives a pure in-place turn). The turn's
            and the straight's samples together are at most :data:`MAX_SAMPLES_PER_PRIMITIVE`.
        direction : {1, -1}
            Drive the straight forward or in reverse.
        cost : float, optional
            Defaults to ``length + |turn| / pi``, the paper's turtlebot cost.
        spacing, turn_spacing : float
            Largest position step along the straight, largest heading step along the turn.

        Examples
        --------
        >>> p = MotionPrimitive.turn_then_straight("left90", np.pi / 2, 1.0)
        >>> p.end.round(6).tolist(), p.cost
        ([0.0, 1.0, 1.570796], 1.5)
        """
        turn = finite_float(turn, f"primitive {name!r} turn", error=PrimitiveError)
        length = finite_float(length, f"primitive {name!r} length", error=PrimitiveError)
        if length < 0:
            raise PrimitiveError(f"primitive {name!r} length must be >= 0, got {length!r}")
        _length(length, name)
        spacing = _spacing(spacing)
        turn_spacing = _positive(turn_spacing, "turn sample spacing")
        if turn_spacing > MAX_HEADING_STEP:
            raise PrimitiveError(
                f"turn sample spacing must be at most {MAX_HEADING_STEP:g} rad (MAX_HEADING_STEP), got "
                f"{turn_spacing!r}: the samples are the poses a controller follows"
            )
        direction = _direction(direction, name)
        if abs(turn) > MAX_TURN:
            raise PrimitiveError(f"primitive {name!r}: turn {turn:g} rad is beyond +-{MAX_TURN:g} rad")
        _sample_count(
            abs(turn) / turn_spacing + length / spacing,
            name,
            f"turn {turn:g} rad at {math.degrees(turn_spacing):g} deg a sample and length {length:g} "
            f"at spacing {spacing:g}",
        )
        parts = []
        step = 0.0  # turning in place moves the centre nowhere
        if turn != 0.0:
            m = max(1, math.ceil(abs(turn) / turn_spacing - 1e-9))
            yaw = turn * np.arange(1, m + 1) / m
            parts.append(np.stack([np.zeros(m), np.zeros(m), yaw], axis=-1))
        if length > 0.0:
            n = max(1, math.ceil(length / spacing - 1e-9))
            d = direction * length * np.arange(1, n + 1) / n
            step = length / n
            parts.append(np.stack([d * math.cos(turn), d * math.sin(turn), np.full(n, turn)], axis=-1))
        samples = np.concatenate(parts) if parts else np.zeros((1, 3))
        return cls(
            name=name,
            kind="turn_then_straight",
            samples=samples,
            cost=length + abs(turn) / math.pi if cost is None else cost,
            length=length,
            step=step,
            direction=direction,
            turn=turn,
        )

    @classmethod
    def sampled(
        cls,
        name: str,
        samples: np.ndarray,
        *,
        cost: float | None = None,
        direction: int = 1,
        spacing: float = DEFAULT_SPACING,
    ) -> MotionPrimitive:
        """A motion known only by its samples: the robot moves straight between them.

        Parameters
        ----------
        name : str
        samples : array_like, shape (S, 3)
            Local poses after the origin (the origin itself must not be included); with the
            gaps filled in, at most :data:`MAX_SAMPLES_PER_PRIMITIVE`.
        cost : float, optional
            Defaults to the translation length.
        direction : {1, -1}
        spacing : float
            Gaps wider than this, or turning by more than 5 degrees, are filled by linear
            interpolation of the position and of the heading (the shorter way round): the
            motion between two samples is a straight move while turning at a constant rate.
        """
        pts = finite_array(samples, f"primitive {name!r} samples", (None, 3), error=PrimitiveError)
        if len(pts) == 0:
            raise PrimitiveError(f"primitive {name!r} has no samples")
        direction = _direction(direction, name)
        if np.abs(pts[:, 2]).max() > MAX_TURN:
            raise PrimitiveError(f"primitive {name!r}: sample headings must be within +-{MAX_TURN:g} rad")
        pts = _densify(pts, _spacing(spacing), name)
        steps = np.diff(np.vstack([np.zeros((1, 3)), pts])[:, :2], axis=0)
        gaps = np.hypot(steps[:, 0], steps[:, 1])  # straight between samples: chord = motion
        with np.errstate(over="ignore"):  # gaps of 1e308 at a spacing as wide: inf, refused
            length = _length(float(gaps.sum()), name)
        return cls(
            name=name,
            kind="sampled",
            samples=pts,
            cost=length if cost is None else cost,
            length=length,
            step=float(gaps.max()),
            direction=direction,
        )

    # --- derived ------------------------------------------------------------------------------

    @property
    def end(self) -> np.ndarray:
        """Local end pose, shape (3,)."""
        return self.samples[-1]

    def motion_bound(self, reach: float) -> float:
        """Longest way any point of a body within ``reach`` of the reference point travels
        between consecutive samples (the origin included): ``max (ds + reach * |dtheta|)``.

        Between two samples the reference point travels ``ds`` (an arc length along an arc, the
        chord elsewhere: the motion is straight between samples) while the heading turns by
        ``|dtheta|`` at most; a body point at distance ``rho <= reach`` from the reference point
        moves with it plus ``rho`` times the rotation, so its path is at most
        ``ds + reach * |dtheta|`` long. With ``reach = 0`` this is :attr:`step`.
        """
        reach = float(reach)
        if self.kind == "arc":
            return self.step * (1.0 + reach * abs(float(self.curvature)))
        full = np.vstack([np.zeros((1, 3)), self.samples])
        gaps = np.diff(full, axis=0)
        moves = np.hypot(gaps[:, 0], gaps[:, 1]) + reach * np.abs(wrap_angle(gaps[:, 2]))
        return float(moves.max())

    def describe(self) -> dict:
        """The primitive as a plain dict, in the path-file and primitive-file field names."""
        out: dict = {"name": self.name, "kind": self.kind}
        if self.kind == "arc":
            out["curvature"] = self.curvature
            out["length"] = self.length
        elif self.kind == "turn_then_straight":
            out["turn"] = self.turn
            out["length"] = self.length
        out["direction"] = self.direction
        out["cost"] = self.cost
        return out


def _positive(value: object, what: str) -> float:
    number = finite_float(value, what, error=PrimitiveError)
    if number <= 0.0:
        raise PrimitiveError(f"{what} must be greater than 0, got {value!r}")
    return number


def _check_dense(name: str, samples: np.ndarray, step: float) -> None:
    """Refuse samples (the origin first) farther apart than :data:`MAX_SPACING` or turning by more
    than :data:`MAX_HEADING_STEP`, whoever built them: they become a path file's poses."""
    full = np.vstack([np.zeros((1, 3)), samples])
    with np.errstate(over="ignore", invalid="ignore"):
        gaps = np.hypot(*np.diff(full[:, :2], axis=0).T)
        turns = np.abs(wrap_angle(np.diff(full[:, 2])))
    # (A hair of slack: a constructor's gap of exactly MAX_SPACING comes out an ulp either side.)
    if not (step <= MAX_SPACING * (1 + 1e-9) and gaps.max() <= MAX_SPACING * (1 + 1e-9)):
        raise PrimitiveError(
            f"primitive {name!r}: samples {max(step, float(gaps.max())):.6g} apart, more than "
            f"{MAX_SPACING:g} (MAX_SPACING): the samples are the poses a controller follows"
        )
    if not turns.max() <= MAX_HEADING_STEP * (1 + 1e-9):
        raise PrimitiveError(
            f"primitive {name!r}: samples turning {float(turns.max()):.6g} rad from one to the next, more "
            f"than {MAX_HEADING_STEP:g} (MAX_HEADING_STEP): the samples are the poses a controller follows"
        )


def _spacing(value: object) -> float:
    """A sample spacing: greater than 0 and at most :data:`MAX_SPACING`."""
    spacing = _positive(value, "sample spacing")
    if spacing > MAX_SPACING:
        raise PrimitiveError(
            f"sample spacing must be at most {MAX_SPACING:g} map units (MAX_SPACING), got {value!r}: the "
            "samples are the poses a path file gives a controller to follow"
        )
    return spacing


def _direction(direction: object, name: str) -> int:
    # A bool is an int in Python (True == 1): refuse it, as a file's "direction: true" is a mistake.
    if isinstance(direction, (bool, np.bool_)) or not isinstance(direction, (int, np.integer)):
        raise PrimitiveError(f"primitive {name!r} direction must be the integer 1 or -1, got {direction!r}")
    if direction not in (1, -1):
        raise PrimitiveError(f"primitive {name!r} direction must be 1 or -1, got {direction!r}")
    return int(direction)


def _length(length: float, name: str) -> float:
    if length > MAX_LENGTH:
        raise PrimitiveError(f"primitive {name!r} length {length:g} is more than the limit of {MAX_LENGTH:g}")
    return length


def _sample_count(count: float, name: str, what: str) -> int:
    """``ceil(count)`` samples (at least 1), refused beyond :data:`MAX_SAMPLES_PER_PRIMITIVE`."""
    if not count <= MAX_SAMPLES_PER_PRIMITIVE:  # also catches an overflow to inf
        raise PrimitiveError(
            f"primitive {name!r}: {what} needs {count:.3g} samples, more than the limit of "
            f"{MAX_SAMPLES_PER_PRIMITIVE} (MAX_SAMPLES_PER_PRIMITIVE): shorten it or raise the spacing"
        )
    return max(1, math.ceil(count - 1e-9))


def _densify(samples: np.ndarray, spacing: float, name: str) -> np.ndarray:
    """Insert linearly interpolated poses wherever consecutive positions are too far apart."""
    full = np.vstack([np.zeros((1, 3)), samples])
    a, b = full[:-1], full[1:]
    dyaw = wrap_angle(b[:, 2] - a[:, 2])
    with np.errstate(over="ignore"):  # positions 1e308 apart: an infinite gap, refused below
        gaps = np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])
        # A heading step wider than 5 degrees is filled too: a footprint's corners sweep
        # reach * |dtheta| between samples, and the collision margin grows with it.
        per_gap = np.maximum(gaps / spacing, np.abs(dyaw) / DEFAULT_TURN_SPACING)
        per_gap = np.where(per_gap <= MAX_SAMPLES_PER_PRIMITIVE, per_gap, np.inf)  # no ceil of 1e300
        n = np.maximum(1.0, np.ceil(per_gap - 1e-9))
        count = float(n.sum()) if np.isfinite(n.sum()) else float(gaps.sum() / spacing)
        _sample_count(count, name, f"samples {gaps.sum():.3g} apart in all at spacing {spacing:g}")
    n = n.astype(np.int64)
    seg = np.repeat(np.arange(len(a)), n)  # the gap each output pose fills
    t = (np.arange(len(seg)) - np.repeat(np.cumsum(n) - n, n) + 1) / n[seg]
    a, b = a[seg], b[seg]
    return np.stack(
        [a[:, 0] + t * (b[:, 0] - a[:, 0]), a[:, 1] + t * (b[:, 1] - a[:, 1]), a[:, 2] + t * dyaw[seg]],
        axis=-1,
    )
