"""The report every check returns, the constants the checks share, and message formatting."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InvalidInputError

#: The path-file format tag :func:`validate_document` accepts.
FORMAT = "mprrt-path/1"
#: Largest allowed gap between consecutive positions of samples and poses in a path file that
#: does not give its own ``primitive_set.spacing``.
SPACING = 0.05
#: Allowed values of a path file's ``termination``: why the planning run ended.
TERMINATIONS = ("goal", "time", "iterations", "exhausted", "converged")
#: Allowed values of a path file's ``start_heading``: ``free`` when the problem gave the start
#: without a heading (the file's ``start`` holds the one the planner chose); a file without the
#: field means ``given``.
START_HEADINGS = ("given", "free")
#: Largest ``primitive_set.spacing`` a path file may declare, and so the largest gap between
#: consecutive poses (and samples), map units: the poses are what a controller tracks.
MAX_SPACING = 0.1
#: Largest heading change between consecutive poses (and samples) of a path file, radians.
MAX_HEADING_STEP = 0.1
#: Tolerance of the path-file consistency checks (poses, samples, ends), map units and radians.
DOC_TOL = 1e-6
#: Slack on the clearance, goal and spacing comparisons, for rounding.
SLACK = 1e-9
#: Rounding allowed on top of :data:`DOC_TOL` and :data:`SLACK`, relative to the size of the
#: coordinates compared (16 ulps): near 1e9 a position is only known to about 1e-7, and a
#: difference of rounding is never a failure, while a real gap of 1e-5 or more always is.
ROUNDING = 16 * 2.0**-52


#: Coordinates beyond this size allow no more rounding: no world reaches them (its bounds stay
#: within 1e9), so a hostile 1e300 never buys a tolerance that lets anything through.
ROUNDING_SCALE_LIMIT = 1e10


def allowance(base: float, scale: float) -> float:
    """``base`` plus the rounding of coordinates as large as ``scale``.

    Examples
    --------
    >>> allowance(1e-6, 0.0), round(allowance(1e-6, 1e9) / 1e-6, 3)
    (1e-06, 4.553)
    """
    scale = abs(float(scale))
    if not scale <= ROUNDING_SCALE_LIMIT:  # NaN too: fails closed, at the largest allowance
        scale = ROUNDING_SCALE_LIMIT
    return base + ROUNDING * scale


#: Arcs turning by less than this (radians) are checked as their chord minus the sagitta.
NEAR_STRAIGHT = 1e-7
#: Heading tolerance assumed for a goal heading given without one (as :class:`mprrt.Goal`).
DEFAULT_HEADING_TOLERANCE = math.radians(15.0)


@dataclass(frozen=True)
class ValidationReport:
    """The outcome of :func:`validate` or :func:`validate_document`.

    Attributes
    ----------
    ok : bool
        True when no problem was found.
    problems : tuple of str
        Human-readable findings; each names the segment (or field) and what failed.
    min_clearance : float
        For a disc robot: certified lower bound of the distance from the robot centre's
        continuous motion to the nearest obstacle or bound, over the whole path (negative
        outside the bounds or inside a wall; ``-inf`` when some segment's motion could not be
        built). For a polygon robot: the least exact distance from the placed footprint to the
        nearest obstacle or bound at the poses the footprint check evaluated (0 where it meets
        a polygon or a cell), so at least the true least along the motions and close to it; the
        certificate itself is in :mod:`mprrt.validate.footprint`.
    reached_goal : bool or None
        Whether the final pose lies in the goal region; ``None`` when no goal was checked.
    """

    ok: bool
    problems: tuple[str, ...]
    min_clearance: float
    reached_goal: bool | None

    def raise_if_invalid(self) -> None:
        """Raise if the report holds any problem.

        Raises
        ------
        mprrt.errors.InvalidInputError
            With every problem in the message, separated by ``"; "``.
        """
        if not self.ok:
            raise InvalidInputError("invalid path: " + "; ".join(self.problems))

    def summary(self, limit: int = 5) -> str:
        """The first few problems on one line, and how many more there are.

        A path that misses everywhere can hold a problem per sample (100,000 and more), too many
        to print; the first ones name where it goes wrong, the count says how badly.

        Parameters
        ----------
        limit : int, default 5
            How many problems to spell out, at least 0.

        Returns
        -------
        str
            The first ``limit`` problems joined by ``"; "``, then ``"... and N more problems"``
            if there are more; ``"no problems"`` for a valid path.

        Raises
        ------
        mprrt.errors.InvalidInputError
            If ``limit`` is not an integer >= 0.

        Examples
        --------
        >>> report = ValidationReport(False, ("a", "b", "c"), 0.0, None)
        >>> report.summary(limit=2)
        'a; b; ... and 1 more problem'
        """
        if isinstance(limit, bool) or not isinstance(limit, int) or limit < 0:
            raise InvalidInputError(f"summary limit must be an integer >= 0, got {limit!r}")
        if not self.problems:
            return "no problems"
        shown = list(self.problems[:limit])
        rest = len(self.problems) - len(shown)
        if rest:
            shown.append(f"... and {rest} more problem{'s' if rest > 1 else ''}")
        return "; ".join(shown)


def _fmt(pose: np.ndarray) -> str:
    """A pose in a problem message: each number to 6 significant digits."""
    return "[" + ", ".join(f"{v:.6g}" for v in pose) + "]"


def _short(value: Any) -> str:
    """A value in a problem message, cut to 80 characters."""
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."
