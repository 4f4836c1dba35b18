"""The validity checker: whether the robot, at a pose or along a primitive, keeps clear of the world.

It owns the certified rule of the design. The planners test the body at a primitive's samples
only, so each sample must be clear by a margin that covers the motion between samples.
Clearance (the distance to the nearest obstacle) is 1-Lipschitz, so:

- a **disc** of radius ``r``, whose centre moves at most ``s`` between samples, is clear all
  along when its centre is clear by ``r + s/2`` at the samples (every point of the motion lies
  within ``s/2`` of a sample);
- a **polygon** footprint of reach ``R``, every point of which moves at most
  ``L = ds + R |dtheta|`` between samples, is clear all along when each of its boundary points
  (at most ``h`` apart) is clear by more than ``(L + h) / 2`` at the samples, and the start holds
  no obstacle inside the body (the proof is in :func:`mprrt._core.kernels.pose_clear`).

The planners, the cost-to-go bound and the problem's start and goal check all ask this object;
nothing else computes a margin.
"""

from __future__ import annotations

import math

import numpy as np

from ..primitives import PrimitiveSet
from ..robot import Robot
from ..world import World

__all__ = ["FOOTPRINT_PIECE", "FOOTPRINT_SPACING", "ValidityChecker"]

#: Largest gap between the boundary points of a polygon footprint that the collision test
#: checks, map units: the margin grows by half of it.
FOOTPRINT_SPACING = 0.05
#: Longest piece of a footprint's boundary that one test of its midpoint clears (with a margin
#: larger by half of it): in open space a rectangle costs one test per piece, not per point.
FOOTPRINT_PIECE = 0.3

# A footprint's boundary points must clear strictly more than (L + h) / 2, so that the boundary
# never touches an obstacle (see pose_clear): the margin is widened by this relative amount.
_STRICT = 1e-9


class ValidityChecker:
    """Clearance checks for ``robot`` in ``world``, along the motions of ``motions``.

    Parameters
    ----------
    world : World
    robot : Robot
    motions : PrimitiveSet or float
        The primitives the robot drives: the checker reads the longest gap between consecutive
        samples (:attr:`PrimitiveSet.max_step`) and, for a polygon, the longest way a body point
        moves between samples (:meth:`PrimitiveSet.motion_bound`). A number gives both.

    Examples
    --------
    >>> from mprrt.world import World
    >>> checker = ValidityChecker(World([0, 10, 0, 10]), Robot.disc(0.5), 0.05)
    >>> round(checker.margin, 3)
    0.525
    >>> checker.poses_clear(np.array([[5.0, 5.0], [0.2, 5.0]])).tolist()
    [True, False]

    A 0.6 x 1.2 m rectangle: its corners' reach plus the motion margin, by the reference point.

    >>> box = Robot.polygon([[-0.6, -0.3], [0.6, -0.3], [0.6, 0.3], [-0.6, 0.3]])
    >>> rect = ValidityChecker(World([0, 10, 0, 10]), box, 0.05)
    >>> round(rect.edge_margin, 4), round(rect.margin, 4)
    (0.05, 0.7208)
    """

    def __init__(self, world: World, robot: Robot, motions: PrimitiveSet | float) -> None:
        self.world = world
        self.robot = robot
        if isinstance(motions, PrimitiveSet):
            self.spacing = float(motions.max_step)
            self.motion = (
                float(motions.motion_bound(robot.reach)) if robot.shape == "polygon" else self.spacing
            )
        else:
            self.spacing = self.motion = float(motions)
        self._body = None

    @property
    def edge_margin(self) -> float:
        """For a polygon: the clearance each boundary point needs at every sample, just over
        ``(L + h) / 2`` (``L`` the motion bound, ``h`` :data:`FOOTPRINT_SPACING`); 0 for a disc."""
        if self.robot.shape != "polygon":
            return 0.0
        return _strict(0.5 * (self.motion + FOOTPRINT_SPACING))

    @property
    def piece_margin(self) -> float:
        """For a polygon: the clearance a boundary piece's midpoint needs to clear the whole
        piece, just over ``(L + H) / 2`` (``H`` :data:`FOOTPRINT_PIECE`); 0 for a disc."""
        if self.robot.shape != "polygon":
            return 0.0
        return _strict(0.5 * (self.motion + FOOTPRINT_PIECE))

    @property
    def margin(self) -> float:
        """Clearance of the reference point that clears the body at a sample: ``r + s / 2`` for a
        disc; the reach plus :attr:`edge_margin` for a polygon (its circumscribed disc)."""
        if self.robot.shape == "polygon":
            return self.robot.reach + self.edge_margin
        return self.robot.reach + 0.5 * self.spacing

    @property
    def index(self):
        """The world's compiled collision index at :attr:`margin` (built once per world and margin).

        Returns
        -------
        mprrt.world.index.CollisionIndex
        """
        return self.world.collision_index(self.margin)

    @property
    def body(self):
        """The body as the kernels take it (:class:`mprrt._core.structs.Body`): the collision
        indexes at :attr:`margin`, at the inscribed radius, for the covering discs, at
        :attr:`piece_margin` and at :attr:`edge_margin`, and the footprint's covering discs and
        boundary pieces (none for a disc)."""
        if self._body is None:
            from .._core.structs import Body

            outer = self.index.struct
            none = np.zeros((0, 2))
            if self.robot.shape != "polygon":
                self._body = Body(outer, outer, outer, none, outer, outer, none, np.zeros(1, dtype=np.int64),
                                  none, False)  # fmt: skip
            else:
                verts = self.robot.vertex_array
                inscribed = self.robot.inscribed_radius
                inner = self.world.collision_index(inscribed).struct if inscribed > 0 else outer
                discs, radius = covering_discs(verts)
                if len(discs) > 1:  # one disc would test what the circumscribed one does, or worse
                    cover = self.world.collision_index(_strict(0.5 * self.motion + radius)).struct
                else:
                    discs, cover = none, outer
                coarse = self.world.collision_index(self.piece_margin).struct
                edge = self.world.collision_index(self.edge_margin).struct
                centres, starts, points = boundary_pieces(verts, FOOTPRINT_PIECE, FOOTPRINT_SPACING)
                self._body = Body(outer, inner, cover, np.ascontiguousarray(discs), coarse, edge, centres, starts,
                                  points, inscribed > 0)  # fmt: skip
        return self._body

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Distance from each of ``points`` (M, 2) to the nearest obstacle (negative inside one,
        ``-inf`` where it cannot be computed), shape (M,)."""
        return self.world.clearance(points)

    def poses_clear(self, points: np.ndarray) -> np.ndarray:
        """True where the robot might be clear with its reference point at each position of
        ``points`` (M, 2): the position keeps the inscribed radius of clearance (a necessary
        condition only, for a goal region), shape (M,).

        Fails closed: a clearance that is NaN is a collision.
        """
        return self.clearance(points) >= self.robot.inscribed_radius

    def start_clear(self, poses: np.ndarray) -> np.ndarray:
        """True for each of ``poses`` (M, 3) from which a path may start: the body there clear by
        the margin that certifies the first motion (the test of every sample), and, for a
        polygon, no obstacle inside the body. Shape (M,)."""
        from .._core import kernels

        poses = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 3))
        clear = np.asarray(kernels.clear_poses(poses, self.body), dtype=np.bool_)
        if self.robot.shape == "polygon":
            for i in np.flatnonzero(clear):
                clear[i] = not self._holds_obstacle(poses[i])
        return clear

    def _holds_obstacle(self, pose: np.ndarray) -> bool:
        """True when some obstacle lies wholly inside the footprint at ``pose``.

        An obstacle the boundary does not touch is either outside or wholly inside, and then
        every point of it is: a wall's end points, a polygon's vertices, an occupied cell's
        centre. So testing those anchors is exact once the boundary is known to be clear.
        """
        world = self.world
        anchors = [w.points for w in world.walls] + list(world.polygons)
        x, y, yaw = (float(v) for v in pose)
        placed = self.robot.outline(pose)
        lo, hi = placed.min(axis=0), placed.max(axis=0)
        grid = world.grid
        if grid is not None:
            x0, _x1, y0, _y1 = grid.extent
            res = grid.resolution
            ny, nx = grid.shape
            c0, c1 = max(0, math.floor((lo[0] - x0) / res)), min(nx, math.ceil((hi[0] - x0) / res))
            r0, r1 = max(0, math.floor((lo[1] - y0) / res)), min(ny, math.ceil((hi[1] - y0) / res))
            if c0 < c1 and r0 < r1:
                rows, cols = np.nonzero(grid.occupied[r0:r1, c0:c1])
                anchors.append(np.column_stack([x0 + (cols + c0 + 0.5) * res, y0 + (rows + r0 + 0.5) * res]))
        if not anchors:
            return False
        pts = np.vstack(anchors)
        near = np.all((pts >= lo) & (pts <= hi), axis=1)
        if not near.any():
            return False
        c, s = math.cos(yaw), math.sin(yaw)
        d = pts[near] - [x, y]
        local = np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])
        return bool(self.robot.contains(local).any())

    def inscribed_index(self, slack: float, min_cell: float = 0.0):
        """For the cost-to-go bound: the compiled index answering "is this point clear by the
        robot's inscribed radius less ``slack``?" (every position of the robot is clear by the
        inscribed radius), of cells at least ``min_cell`` wide; None when that margin is not
        positive, so that every point would pass.

        Returns
        -------
        mprrt.world.index.CollisionIndex or None
        """
        need = self.robot.inscribed_radius - float(slack)
        return self.world.collision_index(need, min_cell) if need > 0 else None


def _strict(margin: float) -> float:
    """``margin`` widened a little, so that meeting it means exceeding the bound it stands for."""
    return margin * (1.0 + _STRICT) + 1e-12


def covering_discs(vertices: np.ndarray, most: int = 4) -> tuple[np.ndarray, float]:
    """Discs that together cover a polygon: ``(centres (D, 2), radius)``, all of that radius.

    The polygon is cut into ``D`` equal slabs across its longer side (about one per its width,
    at most ``most``); each slab's part is covered by the disc around the centre of its bounding
    box reaching its farthest vertex (a polygon's farthest point from any centre is a vertex),
    and ``radius`` is the largest of them. A 0.6 x 1.2 m rectangle gets two discs of 0.42 m,
    where its circumscribed disc has 0.67 m.
    """
    import shapely

    poly = shapely.Polygon(vertices)
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    size = hi - lo
    axis = int(np.argmax(size))
    count = int(min(most, max(1, round(size[axis] / max(size[1 - axis], 1e-12)))))
    centres, radius = [], 0.0
    for k in range(count):
        box = [lo[0], lo[1], hi[0], hi[1]]
        box[axis] = lo[axis] + size[axis] * k / count
        box[axis + 2] = lo[axis] + size[axis] * (k + 1) / count
        pts = shapely.get_coordinates(poly.intersection(shapely.box(*box)))
        if len(pts) == 0:
            continue
        centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        centres.append(centre)
        radius = max(radius, float(np.hypot(*(pts - centre).T).max()))
    return np.array(centres, dtype=np.float64).reshape(-1, 2), radius


def boundary_pieces(vertices: np.ndarray, piece: float, spacing: float):
    """A polygon's boundary cut into pieces of length at most ``piece``, each with points at
    most ``spacing`` apart (its two ends included).

    Returns
    -------
    centres : numpy.ndarray, shape (G, 2)
        Each piece's midpoint: every point of the piece lies within ``piece / 2`` of it.
    starts : numpy.ndarray of int, shape (G + 1,)
        Piece ``g``'s points are ``points[starts[g]:starts[g + 1]]``.
    points : numpy.ndarray, shape (K, 2)
        Every point of piece ``g`` lies within ``spacing / 2`` of one of its points.
    """
    centres, starts, points = [], [0], []
    for a, b in zip(vertices, np.roll(vertices, -1, axis=0), strict=True):
        length = float(np.hypot(*(b - a)))
        n = max(1, math.ceil(length / piece - 1e-9))
        for i in range(n):
            p0, p1 = a + (b - a) * (i / n), a + (b - a) * ((i + 1) / n)
            centres.append(0.5 * (p0 + p1))
            m = max(1, math.ceil(length / n / spacing - 1e-9))
            points.extend(p0 + (p1 - p0) * (j / m) for j in range(m + 1))
            starts.append(len(points))
    return (np.ascontiguousarray(centres, dtype=np.float64), np.array(starts, dtype=np.int64),
            np.ascontiguousarray(points, dtype=np.float64))  # fmt: skip
