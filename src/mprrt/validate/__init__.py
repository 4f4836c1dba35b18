"""Independent feasibility check of a planning result, a bare path or a path file.

Why independent
---------------
The planner certifies a path by testing the clearance at its *samples* against an inflated
margin, with its own vectorised point-to-segment distances (:mod:`mprrt.world.geometry`,
:meth:`mprrt.world.World.clearance`). A bug there would let the planner approve its own
mistakes, so this package shares none of that code: it rebuilds every segment's motion from the
primitive's *analytic description* (arc formula, turn-then-straight, or the polyline through the
samples of a sampled primitive), composes poses with its own SE(2) arithmetic, and measures
distances with shapely (GEOS) for straight pieces and with closed-form arc geometry for arcs.
Nothing is read from the planner's samples except where the samples *are* the description
(``"sampled"`` primitives), and :func:`validate_document` uses nothing of mprrt but the world.

What is certified
-----------------
For every segment, the distance from the robot centre's **continuous** motion to

* every wall: distance to the wall's centre polyline minus its half-width (exact round caps
  and joints, no buffered polygon),
* every polygon: 0 if the motion touches or enters it,
* every occupied cell of an occupancy grid, a closed square: exact Euclidean distance from the
  lines and arcs, 0 if the motion touches or enters one (measured in a window of cells around
  each piece of the motion, grown until no cell outside it can be nearer),
* the bounds: ``x - xmin``, ``xmax - x``, ``y - ymin``, ``ymax - y`` along the motion,

is computed exactly (up to floating-point rounding, about 1e-12 for map-sized coordinates):
straight pieces and polylines by GEOS distances, arcs by enumerating every candidate for the
closest pair (arc endpoints, edge endpoints, the arc points whose radius is normal to the edge,
and arc-edge intersections), which contains the true minimum. Arcs turning by less than
``1e-7`` rad are checked as their chord with the sagitta (at most ``length * angle / 8``)
subtracted, which is again a lower bound. The reported ``min_clearance`` is the least of these
over the whole path; the path is feasible when it is at least the robot's radius minus ``1e-9``.
An in-place turn does not move the centre, so it is checked as a point.

A polygon robot is checked by :mod:`mprrt.validate.footprint` instead: the footprint's exact
distance to the obstacles at poses along each motion, with intervals certified by the bound
``d(a) + d(b) >= ds + R |dtheta|`` and halved until they are (or found in collision, or not
certified: a failure). Its ``min_clearance`` is the least footprint distance found at those poses.

Besides the geometry: in a heading-dependent set each segment must use a primitive of the bin
of its start heading, and a result's (or a path file's) cost must follow the cost model
(``reverse_penalty``, ``gear_change_penalty``).

Modules
-------
``geometry``
    SE(2) arithmetic and exact point, segment and arc distances.
``motions``
    Primitive descriptions (from objects and path-file entries) and the motions they make;
    heading bins and the cost model.
``footprint``
    The certified sweep of a polygon footprint.
``clearance``
    The world's obstacles and the certified clearance of motions.
``path_check``
    :func:`validate` (a planning result) and :func:`validate_path` (a path without a problem).
``document``
    :func:`validate_document`.
``report``
    :class:`ValidationReport` and the constants the checks share.
"""

from .document import validate_document

# Private, re-exported for the tests that pin their overflow behaviour.
from .geometry import _arc_segment as _arc_segment
from .geometry import _point_segment as _point_segment
from .path_check import validate, validate_path
from .report import (
    DEFAULT_HEADING_TOLERANCE,
    DOC_TOL,
    FORMAT,
    NEAR_STRAIGHT,
    SLACK,
    SPACING,
    START_HEADINGS,
    TERMINATIONS,
    ValidationReport,
)

__all__ = [
    "DEFAULT_HEADING_TOLERANCE",
    "DOC_TOL",
    "FORMAT",
    "NEAR_STRAIGHT",
    "SLACK",
    "SPACING",
    "START_HEADINGS",
    "TERMINATIONS",
    "ValidationReport",
    "validate",
    "validate_document",
    "validate_path",
]
