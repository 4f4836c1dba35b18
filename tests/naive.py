"""Slow, obvious twins of the compiled kernels, for the tests to check them against."""

from __future__ import annotations

import functools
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
    # The roots: the start, or one per candidate heading of a free start heading; they tie in
    # (x, y), so the nearest scan's lowest-index rule picks among them as the quadtree does.
    poses = [tuple(float(v) for v in root) for root in problem.start_poses]
    k = len(poses)
    parents, prims, costs = [-1] * k, [-1] * k, [0.0] * k
    active = [True] * k
    free = {}
    used = set()
    seen = {pose_key(*pose) for pose in poses} if prune else None
    inside = goal.contains(np.array(poses))
    best = int(np.argmax(inside)) if inside.any() else -1

    def check(node):
        x, y, th = poses[node]
        c, s = math.cos(th), math.sin(th)
        free[node] = []
        for p in range(len(pset)):
            pts = [(x + c * lx - s * ly, y + s * lx + c * ly) for lx, ly in pset[p].samples[:, :2]]
            free[node].append(bool(np.all(world.clearance(np.array(pts)) >= margin)))

    if k > 1:  # several roots: those with no free primitive are never searched
        for root in range(k):
            check(root)
            active[root] = any(free[root])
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
        if near < k and k > 1:  # the roots tie: one of those still growing, drawn at random
            growing = [i for i in range(k) if active[i]]
            near = growing[min(int(rng.uniform() * len(growing)), len(growing) - 1)]
        x, y, th = poses[near]
        c, s = math.cos(th), math.sin(th)
        if near not in free:
            check(near)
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
    """Uniform-cost search over exact states (poses keyed to 1e-4, and the direction of the
    primitive that reached them, which the gear-change penalty makes part of the state): the
    cheapest chain of the problem's primitives into the goal, or inf. Only finite when the
    states are few, as on a lattice-aligned set.

    The primitives tried at a pose are those of its heading bin, found by a linear scan of the
    bins' headings; a disc's samples are checked with :meth:`World.is_clear` at the margin, a
    footprint's with the checker's interpreted test (the search, not the collision rule, is
    what this twin checks)."""
    import heapq

    from mprrt._core import kernels
    from mprrt.se2 import compose, wrap_angle

    world, pset, goal = problem.world, problem.primitives, problem.goal
    polygon = problem.robot.shape == "polygon"
    body = problem.checker.body if polygon else None
    costs, gear = problem.costs, problem.gear_change_penalty

    def rows(yaw):
        gaps = [abs(float(wrap_angle(yaw - h))) for h in pset.bin_headings]
        b = gaps.index(min(gaps))
        return range(int(pset.bin_starts[b]), int(pset.bin_starts[b + 1]))

    start = tuple(float(v) for v in problem.start)
    best = {(pose_key(*start), 0): 0.0}
    heap = [(0.0, start, 0)]
    done = set()
    while heap:
        cost, pose, direction = heapq.heappop(heap)
        key = (pose_key(*pose), direction)
        if key in done:
            continue
        done.add(key)
        if len(done) > max_states:
            raise RuntimeError("too many states for the naive search")
        if goal.contains(np.array([pose]))[0]:
            return cost
        samples = compose(np.array(pose), pset.samples)
        for p in rows(pose[2]):
            if polygon:
                placed = np.ascontiguousarray(samples[p, : pset.counts[p]])
                if not kernels.clear_poses.py_func(placed, body).all():
                    continue
            elif not world.is_clear(samples[p, : pset.counts[p], :2], problem.margin).all():
                continue
            end = compose(np.array(pose), pset.ends[p])
            nxt = (float(end[0]), float(end[1]), float(end[2]))
            d = int(pset.directions[p])
            k = (pose_key(*nxt), d)
            c = cost + float(costs[p]) + (gear if direction and d != direction else 0.0)
            if k not in done and c < best.get(k, math.inf) - 1e-12:
                best[k] = c
                heapq.heappush(heap, (c, nxt, d))
    return math.inf


def naive_corner_dijkstra(passes, sources, cell):
    """Dijkstra with heapq over the grid's corners by the 16 moves (8 neighbours, 8 knight's
    moves), the twin of ``kernels.ctg_advance``: written from the rule, not the kernel's tables.

    ``passes`` (ny, nx) says which cells a move may cross; ``sources`` lists corner indices
    ``j * (nx + 1) + i``. A move crosses the cells its open segment passes through, or, along
    a cell edge, both cells beside it; cells outside the grid pass. Returns the corners'
    distances, shape ((ny + 1) * (nx + 1),).
    """
    import heapq

    ny, nx = passes.shape

    @functools.cache
    def crossed_from_origin(dx, dy):
        if dy == 0:
            c = min(dx, 0)
            return [(c, 0), (c, -1)]
        if dx == 0:
            c = min(dy, 0)
            return [(0, c), (-1, c)]
        cells = set()
        for k in range(1, 200):  # sample the open segment; skip points on grid lines
            t = k / 200
            x, y = t * dx, t * dy
            if x != math.floor(x) and y != math.floor(y):
                cells.add((math.floor(x), math.floor(y)))
        return sorted(cells)

    def crossed(i, j, dx, dy):
        # From corner (i, j) a move crosses the cells it crosses from (0, 0), shifted by (i, j).
        return [(i + a, j + b) for a, b in crossed_from_origin(dx, dy)]

    def ok(ci, cj):
        return not (0 <= ci < nx and 0 <= cj < ny) or bool(passes[cj, ci])

    steps = [(dx, dy) for dx in range(-2, 3) for dy in range(-2, 3)
             if (dx, dy) != (0, 0) and max(abs(dx), abs(dy)) <= 2 and math.gcd(dx, dy) == 1
             and abs(dx) + abs(dy) <= 3]  # fmt: skip
    assert len(steps) == 16
    dist = np.full((ny + 1) * (nx + 1), np.inf)
    heap = [(0.0, int(v)) for v in sources]
    for v in sources:
        dist[v] = 0.0
    heapq.heapify(heap)
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        i, j = u % (nx + 1), u // (nx + 1)
        for dx, dy in steps:
            vi, vj = i + dx, j + dy
            if not (0 <= vi <= nx and 0 <= vj <= ny):
                continue
            if all(ok(ci, cj) for ci, cj in crossed(i, j, dx, dy)):
                nd = d + cell * math.hypot(dx, dy)
                v = vj * (nx + 1) + vi
                if nd < dist[v] - 1e-12:
                    dist[v] = nd
                    heapq.heappush(heap, (nd, v))
    return dist


def se2_metric(a, b, heading_weight, cost_a=0.0, cost_b=0.0, cost_weight=0.0):
    """``|dxy| + w |dθ| + cost_weight |dc|``, the anytime planners' distance."""
    return (
        math.hypot(a[0] - b[0], a[1] - b[1])
        + heading_weight * abs(wrap(a[2] - b[2]))
        + cost_weight * abs(cost_a - cost_b)
    )


# --- the anytime planners: SST and AO-RRT, node for node ------------------------------------------
#
# Both twins keep every node row in plain numpy arrays and find nodes by linear scans, where the
# compiled planners use a quadtree, an octree and a witness grid. What they share with the kernels
# is only the definition of each step: the random draws in the same order, the same floating-point
# expressions (so poses and costs agree bit for bit) and the same tie rules.


def _margin(problem):
    """The clearance every sample of a motion needs: the robot's reach plus half the sample step."""
    return problem.robot.reach + 0.5 * problem.primitives.max_step


def _wrap_all(a):
    """:func:`wrap` on an array, element by element the same float operations."""
    w = np.mod(a + math.pi, 2 * math.pi) - math.pi
    return np.where(w >= math.pi, w - 2 * math.pi, w)


def _distances(poses, q, heading_weight):
    """``sqrt(dx^2 + dy^2) + w |dθ|`` from each of ``poses`` (N, 3) to ``q``, node minus query."""
    dx = poses[:, 0] - q[0]
    dy = poses[:, 1] - q[1]
    return np.sqrt(dx * dx + dy * dy) + heading_weight * np.abs(_wrap_all(poses[:, 2] - q[2]))


def _in_goal(pose, goal):
    dx, dy = pose[0] - float(goal.position[0]), pose[1] - float(goal.position[1])
    if dx * dx + dy * dy > goal.tolerance * goal.tolerance:
        return False
    return goal.yaw is None or abs(wrap(pose[2] - goal.yaw)) <= goal.yaw_tolerance


def _first_in_goal(roots, goal):
    """The first root inside the goal region, -1 for none."""
    inside = [_in_goal(tuple(float(v) for v in root), goal) for root in roots]
    return inside.index(True) if any(inside) else -1


def _sample_state(rng, goal, goal_bias, bounds):
    """A uniform state over the bounds, or with probability ``goal_bias`` one at the goal (with a
    uniform heading when the goal has none)."""
    if goal_bias > 0 and rng.uniform() < goal_bias:
        yaw = 2 * math.pi * rng.uniform() - math.pi if goal.yaw is None else goal.yaw
        return float(goal.position[0]), float(goal.position[1]), yaw
    xmin, xmax, ymin, ymax = bounds
    x = xmin + (xmax - xmin) * rng.uniform()
    y = ymin + (ymax - ymin) * rng.uniform()
    return x, y, 2 * math.pi * rng.uniform() - math.pi


def _pick_untried(tried, rng):
    """A uniformly chosen index where ``tried`` (a row of bools) is False, marked True; -1 if none."""
    left = [p for p in range(len(tried)) if not tried[p]]
    if not left:
        return -1
    p = left[int(rng.uniform() * len(left))]
    tried[p] = True
    return p


def _bound_at(heuristic, x, y):
    """The cost-to-go bound of the heuristic's cell holding (x, y), clamped to the grid (the
    bound has a twin of its own: ``test_cost_to_go_search_matches_heapq``)."""
    return float(heuristic.at(np.array([[x, y]]))[0])


def _apply(pose, p, pset):
    """The end pose of primitive ``p`` from ``pose``."""
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    ex, ey, et = (float(v) for v in pset.ends[p])
    return x + c * ex - s * ey, y + s * ex + c * ey, wrap(th + et)


def _motion_free(problem, pose, p, margin):
    """Is every sample of primitive ``p`` from ``pose`` clear by ``margin`` (exact clearance)?"""
    pset = problem.primitives
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    local = pset.samples[p, : pset.counts[p]]
    lx, ly = local[:, 0], local[:, 1]
    pts = np.column_stack([x + c * lx - s * ly, y + s * lx + c * ly])
    return bool(np.all(problem.world.clearance(pts) >= margin))


class NaiveTree:
    """A twin's final node rows: ``poses`` (N, 3), ``parents``, ``prims``, ``costs``, ``alive``
    (False for a free row), ``best`` (the best goal node's row, -1 for none), ``iterations`` run,
    ``trace`` [(iteration, cost)] at each improvement, and ``details``: what the run did (SST:
    ``freed`` and ``reused`` rows, ``witness_ties``, ``bound_pruned`` selections, ``epochs``,
    ``witnesses``; AO-RRT: ``bound_pruned``, ``cut`` nodes left out at improvements; both:
    ``exhausted``)."""

    def __init__(self, poses, parents, prims, costs, alive, best, iterations, trace, details):
        self.poses, self.parents, self.prims, self.costs, self.alive = poses, parents, prims, costs, alive
        self.best, self.iterations, self.trace, self.details = best, iterations, trace, details

    def live(self):
        """The live rows in row order, parents renumbered: ``(poses, parents, prims, costs, best)``."""
        keep = np.flatnonzero(self.alive)
        renumber = np.full(len(self.alive), -1, dtype=np.int64)
        renumber[keep] = np.arange(len(keep))
        parents = np.array([renumber[q] if q >= 0 else -1 for q in self.parents[keep]], dtype=np.int64)
        best = int(renumber[self.best]) if self.best >= 0 else -1
        return self.poses[keep], parents, self.prims[keep], self.costs[keep], best

    def branch(self, node=None):
        """Rows from the root to ``node`` (the best goal node by default)."""
        node = self.best if node is None else node
        chain = []
        while node >= 0:
            chain.append(int(node))
            node = int(self.parents[node])
        return chain[::-1]


def naive_sst(problem, seed, max_iterations, **options):
    """Stable Sparse RRT with linear scans: the twin of ``StableSparseRRT(**options)``.

    Each iteration: sample a state; select the cheapest selectable node within ``delta_bn`` of it
    (lowest row on ties), or else the nearest (lowest row on ties); drop it from selection when
    its cost plus the cost-to-go bound cannot beat the best path, or when every primitive was
    tried; otherwise apply a random untried primitive. The new node needs free samples, a bound
    below the best path, and to be cheaper than its witness's representative (a witness farther
    than ``delta_s`` is created first); it takes the most recently freed row, if any. The
    displaced representative turns inactive, and inactive childless nodes that are not the best
    goal node are freed up the branch. When nothing is selectable, both radii shrink and every
    live node may grow again (a new epoch), until the witness radius would pass ``min_delta_s``.
    """
    from mprrt.planning import DistanceHeuristic, StableSparseRRT
    from mprrt.planning._common import rng_state

    opts = StableSparseRRT(**options)  # the planner's defaults and checks
    pset, goal, world = problem.primitives, problem.goal, problem.world
    margin = _margin(problem)
    heuristic = DistanceHeuristic.of(problem, opts.heuristic_cell)
    bounds = tuple(float(v) for v in world.bounds)
    rng = Xoshiro128(rng_state(seed))
    n_prims, cap = len(pset), max_iterations + len(problem.start_poses)
    poses = np.zeros((cap, 3))
    parents = np.full(cap, -1, dtype=np.int64)
    prims = np.full(cap, -1, dtype=np.int64)
    costs = np.zeros(cap)
    children = np.zeros(cap, dtype=np.int64)
    alive = np.zeros(cap, dtype=np.int8)  # 0 a free row, 1 active, 2 inactive (kept for its children)
    pinned = np.zeros(cap, dtype=bool)  # the best goal node is never freed
    tried = np.zeros((cap, n_prims), dtype=bool)
    selectable = np.zeros(cap, dtype=bool)
    wpos, wrep = np.zeros((cap, 3)), np.full(cap, -1, dtype=np.int64)
    # The roots (the start, or one per candidate heading): active, each its own witness.
    roots = problem.start_poses
    k = len(roots)
    poses[:k] = roots
    alive[:k] = 1
    selectable[:k] = True
    wpos[:k], wrep[:k] = roots, np.arange(k)
    rows, n_witnesses, free_rows = k, k, []
    best = _first_in_goal(roots, goal)
    delta_bn, delta_s = float(opts.delta_bn), float(opts.delta_s)
    epochs, iterations, trace = 1, 0, []
    details = {"freed": 0, "reused": 0, "witness_ties": 0, "bound_pruned": 0, "exhausted": False}
    while iterations < max_iterations:
        iterations += 1
        best_cost = math.inf if best < 0 else float(costs[best])
        q = _sample_state(rng, goal, opts.goal_bias, bounds)
        # BestNear: the cheapest selectable node within delta_bn, else the nearest one.
        cands = np.flatnonzero(selectable[:rows])
        if len(cands) == 0:  # nothing left to try at these radii: a finer epoch, or the end
            if delta_s * opts.shrink < opts.min_delta_s:
                details["exhausted"] = True
                break
            delta_bn *= opts.shrink
            delta_s *= opts.shrink
            epochs += 1
            tried[:rows][alive[:rows] != 0] = False
            selectable[:rows] = alive[:rows] == 1
            continue
        d = _distances(poses[cands], q, opts.heading_weight)
        near = cands[d <= delta_bn]
        sel = int(near[np.argmin(costs[near])]) if len(near) else int(cands[np.argmin(d)])
        pose = tuple(float(v) for v in poses[sel])
        if costs[sel] + _bound_at(heuristic, pose[0], pose[1]) >= best_cost:
            selectable[sel] = False  # cannot beat the best path
            details["bound_pruned"] += 1
            continue
        p = _pick_untried(tried[sel], rng)
        if p < 0:
            selectable[sel] = False
            continue
        if not _motion_free(problem, pose, p, margin):
            continue
        new = _apply(pose, p, pset)
        new_cost = float(costs[sel]) + float(pset.costs[p])
        if new_cost + _bound_at(heuristic, new[0], new[1]) >= best_cost:
            continue
        # IsNodeLocallyTheBest: the nearest witness, or a new one when none is within delta_s.
        wd = _distances(wpos[:n_witnesses], new, opts.heading_weight)
        w = int(np.argmin(wd))
        if wd[w] > delta_s:
            w = n_witnesses
            n_witnesses += 1
            wpos[w], wrep[w] = new, -1
        else:
            w = _witness_of_ties(np.flatnonzero(wd == wd[w]), wpos, bounds, delta_s, details)
        peer = int(wrep[w])
        if peer >= 0 and new_cost >= costs[peer]:
            continue
        # Add the node, in the most recently freed row if there is one.
        if free_rows:
            n = free_rows.pop()
            details["reused"] += 1
        else:
            n, rows = rows, rows + 1
        poses[n], parents[n], prims[n], costs[n] = new, sel, p, new_cost
        children[n], alive[n], pinned[n], tried[n], selectable[n] = 0, 1, False, False, True
        children[sel] += 1
        if _in_goal(new, goal) and new_cost < best_cost:
            if best >= 0:
                pinned[best] = False
            pinned[n] = True
            best = n
            trace.append((iterations, new_cost))
        # PruneDominatedNodes: the old representative turns inactive; inactive leaves go.
        wrep[w] = n
        if peer >= 0:
            alive[peer] = 2
            selectable[peer] = False
            while peer >= 0 and alive[peer] == 2 and children[peer] == 0 and not pinned[peer]:
                alive[peer] = 0
                free_rows.append(peer)
                details["freed"] += 1
                children[parents[peer]] -= 1
                peer = int(parents[peer])
    details["epochs"] = epochs
    details["witnesses"] = n_witnesses
    return NaiveTree(poses[:rows].copy(), parents[:rows].copy(), prims[:rows].copy(), costs[:rows].copy(),
                     alive[:rows] != 0, best, iterations, trace, details)  # fmt: skip


def _witness_of_ties(tied, wpos, bounds, delta_s, details):
    """Of the witnesses ``tied`` at the least distance, the one the compiled witness grid finds
    first: it scans the cells (as wide as ``delta_s``, fewer than 2^22) row by row, and each
    cell's list newest first. With one witness this is just that witness."""
    if len(tied) == 1:
        return int(tied[0])
    details["witness_ties"] += 1
    xmin, xmax, ymin, ymax = bounds
    cell = max(delta_s, math.sqrt((xmax - xmin) * (ymax - ymin) / (1 << 22)))
    nx, ny = max(1, math.ceil((xmax - xmin) / cell)), max(1, math.ceil((ymax - ymin) / cell))

    def order(w):
        ix = min(max(int((wpos[w, 0] - xmin) / cell), 0), nx - 1)
        iy = min(max(int((wpos[w, 1] - ymin) / cell), 0), ny - 1)
        return iy, ix, -w

    return int(min(tied, key=order))


def naive_aorrt(problem, seed, max_iterations, **options):
    """AO-RRT with linear scans: the twin of ``AORRT(**options)``.

    Each iteration: sample a state, and once a path is known a cost below its cost; take the
    nearest selectable node, in ``|dxy| + w |dθ|`` before a path and with ``cost_weight |dc|``
    added after (lowest row on ties); drop it from selection when its cost plus the cost-to-go
    bound cannot beat the best path or every primitive was tried; otherwise apply a random
    untried primitive, and keep the new node when its samples are free and its bound beats the
    best path. At each better path the selectable set becomes every node whose cost plus bound
    beats it. No node is ever removed.
    """
    from mprrt.planning import AORRT, DistanceHeuristic
    from mprrt.planning._common import rng_state

    opts = AORRT(**options)
    pset, goal, world = problem.primitives, problem.goal, problem.world
    margin = _margin(problem)
    heuristic = DistanceHeuristic.of(problem, opts.heuristic_cell)
    bounds = tuple(float(v) for v in world.bounds)
    rng = Xoshiro128(rng_state(seed))
    n_prims, cap = len(pset), max_iterations + len(problem.start_poses)
    poses = np.zeros((cap, 3))
    parents = np.full(cap, -1, dtype=np.int64)
    prims = np.full(cap, -1, dtype=np.int64)
    costs = np.zeros(cap)
    tried = np.zeros((cap, n_prims), dtype=bool)
    roots = problem.start_poses  # the start, or one per candidate heading
    rows = len(roots)
    poses[:rows] = roots
    best = _first_in_goal(roots, goal)
    # Before a path: the nodes not yet given up. After one: those that may still beat it, as
    # chosen at the last improvement (none when the start is in the goal), plus newer ones.
    selectable = np.zeros(cap, dtype=bool)
    selectable[:rows] = best < 0
    iterations, trace = 0, []
    details = {"bound_pruned": 0, "cut": 0, "exhausted": False}
    while iterations < max_iterations:
        iterations += 1
        solved = best >= 0
        best_cost = float(costs[best]) if solved else math.inf
        q = _sample_state(rng, goal, opts.goal_bias, bounds)
        cands = np.flatnonzero(selectable[:rows])
        if solved:
            qc = best_cost * rng.uniform()
        if len(cands) == 0:
            details["exhausted"] = True
            break
        d = _distances(poses[cands], q, opts.heading_weight)
        if solved:
            d = d + opts.cost_weight * np.abs(costs[cands] - qc)
        near = int(cands[np.argmin(d)])
        pose = tuple(float(v) for v in poses[near])
        hopeful = costs[near] + _bound_at(heuristic, pose[0], pose[1]) < best_cost
        p = _pick_untried(tried[near], rng) if hopeful else -1
        if p < 0:  # it cannot beat the best path, or it has tried every primitive
            selectable[near] = False
            details["bound_pruned"] += not hopeful
            continue
        if not _motion_free(problem, pose, p, margin):
            continue
        new = _apply(pose, p, pset)
        new_cost = float(costs[near]) + float(pset.costs[p])
        if new_cost + _bound_at(heuristic, new[0], new[1]) >= best_cost:
            continue
        n, rows = rows, rows + 1
        poses[n], parents[n], prims[n], costs[n] = new, near, p, new_cost
        selectable[n] = True
        if _in_goal(new, goal):
            best = n
            trace.append((iterations, new_cost))
            for m in range(rows):  # a cheaper path bounds the cost axis anew
                hopeful = costs[m] + _bound_at(heuristic, poses[m, 0], poses[m, 1]) < new_cost
                details["cut"] += bool(selectable[m] and not hopeful)
                selectable[m] = hopeful
    return NaiveTree(poses[:rows].copy(), parents[:rows].copy(), prims[:rows].copy(), costs[:rows].copy(),
                     np.ones(rows, dtype=bool), best, iterations, trace, details)  # fmt: skip
