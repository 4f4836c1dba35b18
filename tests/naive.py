"""Slow, obvious twins of the compiled kernels, for the tests to check them against."""

from __future__ import annotations

import math

import numpy as np

MASK = 0xFFFFFFFF


class Xoshiro128:
    """xoshiro128** on Python ints, from its published definition."""

    def __init__(self, words):
        self.s = [int(w) & MASK for w in words]

    @staticmethod
    def _rotl(x, k):
        return ((x << k) | (x >> (32 - k))) & MASK

    def next32(self):
        s = self.s
        result = (self._rotl((s[1] * 5) & MASK, 7) * 9) & MASK
        t = (s[1] << 9) & MASK
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = self._rotl(s[3], 11)
        return result

    def uniform(self):
        a = self.next32() >> 5
        b = self.next32() >> 6
        return (a * 67108864.0 + b) / 9007199254740992.0


def wrap(a):
    w = (a + math.pi) % (2 * math.pi) - math.pi
    return w - 2 * math.pi if w >= math.pi else w


def pose_key(x, y, yaw):
    q = 1e-4
    kt = math.floor(yaw / q + 0.5)
    half = math.floor(math.pi / q + 0.5)
    return math.floor(x / q + 0.5), math.floor(y / q + 0.5), -half if kt == half else kt


def naive_rrt(problem, rng_words, max_iterations, *, goal_bias, no_repeat, retire, prune, heading_weight=0.5):
    """Motion-Primitives-RRT with a linear nearest scan and World.clearance checks."""
    world, pset, goal = problem.world, problem.primitives, problem.goal
    margin = problem.margin
    rng = Xoshiro128(rng_words)
    xmin, xmax, ymin, ymax = (float(v) for v in world.bounds)
    poses = [tuple(float(v) for v in problem.start)]
    parents, prims, costs = [-1], [-1], [0.0]
    active = [True]
    free = {}
    used = set()
    seen = {pose_key(*poses[0])} if prune else None
    best = -1
    for _ in range(max_iterations):
        if best >= 0:
            break
        to_goal = goal_bias > 0 and rng.uniform() < goal_bias
        if to_goal:
            qx, qy = (float(v) for v in goal.position)
        else:
            qx = xmin + (xmax - xmin) * rng.uniform()
            qy = ymin + (ymax - ymin) * rng.uniform()
        cands = [(((p[0] - qx) ** 2 + (p[1] - qy) ** 2), i) for i, p in enumerate(poses) if active[i]]
        if not cands:
            break
        near = min(cands)[1]
        x, y, th = poses[near]
        c, s = math.cos(th), math.sin(th)
        if near not in free:
            free[near] = []
            for p in range(len(pset)):
                pts = [(x + c * lx - s * ly, y + s * lx + c * ly) for lx, ly in pset[p].samples[:, :2]]
                free[near].append(bool(np.all(world.clearance(np.array(pts)) >= margin)))
        options = []
        for p in range(len(pset)):
            if free[near][p] and not (no_repeat and (near, p) in used):
                e = pset.ends[p]
                ex, ey, et = x + c * e[0] - s * e[1], y + s * e[0] + c * e[1], wrap(th + e[2])
                d = math.sqrt((ex - qx) * (ex - qx) + (ey - qy) * (ey - qy))
                if to_goal and goal.yaw is not None and heading_weight > 0:
                    d += heading_weight * abs(wrap(et - goal.yaw))
                options.append((d, p, (ex, ey, et)))
        if not options:
            if retire:
                active[near] = False
            continue
        new = -1
        for _d, p, pose in sorted(options, key=lambda o: (o[0], o[1])):
            if no_repeat:
                used.add((near, p))
            if seen is not None:
                key = pose_key(*pose)
                if key in seen:
                    continue
                seen.add(key)
            poses.append(pose)
            parents.append(near)
            prims.append(p)
            costs.append(costs[near] + float(pset.costs[p]))
            active.append(True)
            new = len(poses) - 1
            break
        if retire and no_repeat and all(not f or (near, p) in used for p, f in enumerate(free[near])):
            active[near] = False
        if new >= 0 and goal.contains(np.array([poses[new]]))[0]:
            best = new
    return np.array(poses), np.array(parents), np.array(prims), best


def naive_cheapest_chain(problem, max_states=200_000):
    """Uniform-cost search over exact states (poses keyed to 1e-4): the cheapest chain of the
    problem's primitives into the goal, or inf. Only finite when the states are few, as on a
    lattice-aligned set."""
    import heapq

    from mprrt.se2 import compose

    world, pset, goal = problem.world, problem.primitives, problem.goal
    start = tuple(float(v) for v in problem.start)
    best = {pose_key(*start): 0.0}
    heap = [(0.0, start)]
    done = set()
    while heap:
        cost, pose = heapq.heappop(heap)
        key = pose_key(*pose)
        if key in done:
            continue
        done.add(key)
        if len(done) > max_states:
            raise RuntimeError("too many states for the naive search")
        if goal.contains(np.array([pose]))[0]:
            return cost
        samples = compose(np.array(pose), pset.samples)
        for p in range(len(pset)):
            pts = samples[p, : pset.counts[p], :2]
            if not world.is_clear(pts, problem.margin).all():
                continue
            end = compose(np.array(pose), pset.ends[p])
            nxt = (float(end[0]), float(end[1]), float(end[2]))
            k = pose_key(*nxt)
            c = cost + float(pset.costs[p])
            if k not in done and c < best.get(k, math.inf) - 1e-12:
                best[k] = c
                heapq.heappush(heap, (c, nxt))
    return math.inf


def naive_grid_dijkstra(free, sources, cell):
    """8-connected Dijkstra with heapq, the twin of ``kernels.grid_dijkstra``."""
    import heapq

    ny, nx = free.shape
    dist = np.full((ny, nx), np.inf)
    heap = []
    for iy, ix in zip(*np.nonzero(sources & free), strict=True):
        dist[iy, ix] = 0.0
        heap.append((0.0, int(iy), int(ix)))
    heapq.heapify(heap)
    while heap:
        d, iy, ix = heapq.heappop(heap)
        if d > dist[iy, ix]:
            continue
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                jy, jx = iy + dy, ix + dx
                if (dx or dy) and 0 <= jy < ny and 0 <= jx < nx and free[jy, jx]:
                    nd = d + (cell if dx == 0 or dy == 0 else cell * math.sqrt(2.0))
                    if nd < dist[jy, jx]:
                        dist[jy, jx] = nd
                        heapq.heappush(heap, (nd, jy, jx))
    return dist


def se2_metric(a, b, heading_weight, cost_a=0.0, cost_b=0.0, cost_weight=0.0):
    """``|dxy| + w |dθ| + cost_weight |dc|``, the anytime planners' distance."""
    return (
        math.hypot(a[0] - b[0], a[1] - b[1])
        + heading_weight * abs(wrap(a[2] - b[2]))
        + cost_weight * abs(cost_a - cost_b)
    )
