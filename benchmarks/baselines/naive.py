"""A deliberately naive, pure-Python Motion-Primitives-RRT: the paper's Algorithm 1, written the
way the paper's public code is.

Same algorithm and same collision rule as :class:`mprrt.planning.MotionPrimitiveRRT` in its
``rrt-faithful`` configuration, with none of its engineering:

- the tree is Python lists; the nearest node is a linear scan in pure Python over every node;
- every primitive is applied at the node with ``math.cos`` / ``math.sin``, sample by sample;
- collision checks are per-call shapely: each sample point becomes a ``shapely.Point`` and is
  measured against every obstacle with one ``distance`` call per obstacle (no vectorisation, no
  spatial culling, no caching of a node's free primitives between iterations). As in the
  paper's code, every wall *segment* is an obstacle of its own (``per_segment=True``); with
  ``per_segment=False`` each wall polyline is one shapely geometry, a faster naive variant;
- no repeat prevention, no retiring of nodes, no duplicate pruning, no goal bias by default.

The rule is mprrt's: a primitive is free when every one of its samples has a clearance of at
least ``margin = robot_radius + max_step / 2`` to every wall (distance to the wall's polyline
minus its half-width), every polygon and the bounds. It is correct, just slow: that is the point.
"""

from __future__ import annotations

import math
import random
import time

import shapely

__all__ = ["naive_rrt"]

_TWO_PI = 2.0 * math.pi


def _wrap(angle: float) -> float:
    """Wrap to [-pi, pi)."""
    return (angle + math.pi) % _TWO_PI - math.pi


class _Obstacles:
    """The world's obstacles as shapely geometry, built once."""

    def __init__(self, world, per_segment: bool = True) -> None:
        xmin, xmax, ymin, ymax = (float(v) for v in world.bounds)
        self.bounds = (xmin, xmax, ymin, ymax)
        if per_segment:
            self.walls = [
                (
                    shapely.LineString([(float(a[0]), float(a[1])), (float(b[0]), float(b[1]))]),
                    float(wall.half_width),
                )
                for wall in world.walls
                for a, b in zip(wall.points[:-1], wall.points[1:], strict=True)
            ]
        else:
            self.walls = [
                (shapely.LineString([(float(x), float(y)) for x, y in wall.points]), float(wall.half_width))
                for wall in world.walls
            ]
        self.polygons = [shapely.Polygon([(float(x), float(y)) for x, y in poly]) for poly in world.polygons]

    def point_is_clear(self, x: float, y: float, margin: float) -> bool:
        xmin, xmax, ymin, ymax = self.bounds
        if x - xmin < margin or xmax - x < margin or y - ymin < margin or ymax - y < margin:
            return False
        point = shapely.Point(x, y)
        for line, half_width in self.walls:
            if point.distance(line) - half_width < margin:
                return False
        # Inside a polygon the distance is 0, which is below any positive margin.
        return all(point.distance(polygon) >= margin for polygon in self.polygons)


def naive_rrt(
    world,
    pset,
    start,
    goal_xy,
    *,
    goal_tolerance: float = 0.5,
    robot_radius: float = 0.5,
    max_iterations: int = 6000,
    seed: int = 0,
    stop_at_goal: bool = True,
    goal_bias: float = 0.0,
    per_segment: bool = True,
) -> dict:
    """Grow a motion-primitive tree from ``start`` with the paper's Algorithm 1, naively.

    Parameters
    ----------
    world : mprrt.World
    pset : mprrt.PrimitiveSet
    start : sequence of 3 floats
        Start pose ``[x, y, yaw]``.
    goal_xy : sequence of 2 floats
        Centre of the goal disc (heading ignored).
    goal_tolerance : float
        Radius of the goal disc.
    robot_radius : float
        Radius of the robot's disc; the clearance required at every sample is
        ``robot_radius + pset.max_step / 2``.
    max_iterations : int
        Samples drawn.
    seed : int
        Seed of ``random.Random``.
    stop_at_goal : bool
        Stop at the first node inside the goal disc; otherwise use the whole budget and return
        the cheapest goal node's path.
    goal_bias : float
        Probability of sampling the goal position instead of a uniform point (0: the paper).
    per_segment : bool
        One shapely obstacle per wall segment, as the paper's code has it (default), or one per
        wall polyline.

    Returns
    -------
    dict
        ``found`` (bool), ``iterations`` (samples drawn), ``nodes`` (tree size, root included),
        ``time_s`` (wall time, obstacle construction included), ``path_nodes`` (list of
        ``[x, y, yaw]`` from the start to the goal node, or None), ``indices`` (primitive
        indices along that path, or None), ``cost`` (sum of the primitives' costs, or None),
        ``collision_checks`` (primitive checks made).
    """
    t0 = time.perf_counter()
    rng = random.Random(seed)
    obstacles = _Obstacles(world, per_segment)
    margin = float(robot_radius) + float(pset.max_step) / 2.0
    xmin, xmax, ymin, ymax = obstacles.bounds
    gx, gy = float(goal_xy[0]), float(goal_xy[1])
    tol2 = float(goal_tolerance) ** 2

    # The primitives as plain Python tuples: the real samples of each, its end pose and cost.
    n_prims = len(pset)
    samples = [
        [(float(s[0]), float(s[1]), float(s[2])) for s in pset.samples[i, : int(pset.counts[i])]]
        for i in range(n_prims)
    ]
    ends = [(float(e[0]), float(e[1]), float(e[2])) for e in pset.ends]
    costs = [float(c) for c in pset.costs]

    # The tree as Python lists.
    sx, sy, syaw = (float(v) for v in start)
    node_x, node_y, node_yaw = [sx], [sy], [_wrap(syaw)]
    parents, prims, node_cost = [-1], [-1], [0.0]

    def in_goal(x: float, y: float) -> bool:
        return (x - gx) ** 2 + (y - gy) ** 2 <= tol2

    def motion_is_free(x: float, y: float, yaw: float, motion: list) -> bool:
        c, s = math.cos(yaw), math.sin(yaw)
        for lx, ly, _ in motion:
            if not obstacles.point_is_clear(x + c * lx - s * ly, y + s * lx + c * ly, margin):
                return False
        return True

    best = 0 if in_goal(sx, sy) else -1
    collision_checks = 0
    iteration = 0
    while iteration < max_iterations and not (stop_at_goal and best >= 0):
        iteration += 1
        # q_rand <- RandomPoint(C)
        if goal_bias > 0.0 and rng.random() < goal_bias:
            qx, qy = gx, gy
        else:
            qx, qy = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
        # q_near <- NearestNode(q_rand, G): linear scan over every node.
        near, near_d = 0, math.inf
        for k in range(len(node_x)):
            d = (node_x[k] - qx) ** 2 + (node_y[k] - qy) ** 2
            if d < near_d:
                near, near_d = k, d
        x, y, yaw = node_x[near], node_y[near], node_yaw[near]
        # feasible_prim <- CollisionCheck(q_near, prim, obs), again at every visit.
        free = []
        for p in range(n_prims):
            collision_checks += 1
            if motion_is_free(x, y, yaw, samples[p]):
                free.append(p)
        if not free:
            continue
        # poses <- Transform(q_near, feasible_prim); q_new <- ClosestPose(poses, q_rand).
        c, s = math.cos(yaw), math.sin(yaw)
        chosen, chosen_d, chosen_pose = -1, math.inf, None
        for p in free:
            ex, ey, eyaw = ends[p]
            px, py = x + c * ex - s * ey, y + s * ex + c * ey
            d = (px - qx) ** 2 + (py - qy) ** 2
            if d < chosen_d:
                chosen, chosen_d, chosen_pose = p, d, (px, py, _wrap(yaw + eyaw))
        # Extend(G, q_near, q_new)
        px, py, pyaw = chosen_pose
        node_x.append(px)
        node_y.append(py)
        node_yaw.append(pyaw)
        parents.append(near)
        prims.append(chosen)
        node_cost.append(node_cost[near] + costs[chosen])
        new = len(node_x) - 1
        if in_goal(px, py) and (best < 0 or node_cost[new] < node_cost[best]):
            best = new

    path_nodes = indices = cost = None
    if best >= 0:
        chain = []
        k = best
        while k >= 0:
            chain.append(k)
            k = parents[k]
        chain.reverse()
        path_nodes = [[node_x[k], node_y[k], node_yaw[k]] for k in chain]
        indices = [prims[k] for k in chain[1:]]
        cost = node_cost[best]
    return {
        "found": best >= 0,
        "iterations": iteration,
        "nodes": len(node_x),
        "time_s": time.perf_counter() - t0,
        "path_nodes": path_nodes,
        "indices": indices,
        "cost": cost,
        "collision_checks": collision_checks,
    }
