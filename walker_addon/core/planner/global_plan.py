"""Global layer: the shortest collision-free route on the inflated obstacle map, smoothed into curves.

Method: a visibility graph whose nodes sit on the (circumscribed) rounded offsets of every convex footprint
corner, searched lazily with A* (an edge is checked only when popped, first against a raster of the
inflated map, then exactly against the footprint edges near the segment via the spatial index). Only edges
tangent at both ends are generated. A forward and a backward search run interleaved, so an enclosed goal
(or start) is reported as soon as the smaller side is exhausted. Corners are then filleted with arcs of the
walker's comfortable turning radius, shrunk where the arc would leave the free space.
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..scenario import CylinderObstacle, Obstacle
from .geometry import CYLINDER_SIDES, ObstacleMap, offset_nodes_many

NODE_ARC_DEG = 45.0  # a corner's rounded offset is approximated with arcs of at most this angle


@dataclass
class PlanResult:
    """Result of :func:`plan_route`.

    ``path`` is ``(m, 2)`` world xy in metres, densely sampled (spacing <= ``spacing_m``), starting at the
    start and ending at (or within tolerance of) the goal; empty when not ok. ``corners`` is the unsmoothed
    shortest polyline ``(k, 2)``. ``target_index[i]`` is the index in ``path`` closest to waypoint i (the
    last entry is the goal). ``clearance_m`` is the inflation actually used (the preferred one or, in narrow
    places, the minimum one). With a hard clearance (``plan_route(hard_clearance_m=...)``) the route may
    come closer than ``clearance_m`` where that saves enough length, never closer than
    ``hard_clearance_m``. ``path_clearance[i]`` is the clearance of ``path[i]`` (capped a little above
    ``clearance_m``), so the follower can tell the tight stretches. ``arcs`` lists the waypoint arcs
    (``plan_route(waypoint_arc_radius_m=...)``) as ``(first, last, radius_m)``: path indices and radius.
    """

    ok: bool
    status: str  # "ok" | "unreachable"
    message: str
    path: np.ndarray
    length_m: float
    corners: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    target_index: list[int] = field(default_factory=list)
    clearance_m: float = 0.0
    plan_time_s: float = 0.0
    hard_clearance_m: float = 0.0
    path_clearance: np.ndarray = field(default_factory=lambda: np.zeros(0))
    arcs: list[tuple[int, int, float]] = field(default_factory=list)


@dataclass
class _Graph:
    P: np.ndarray  # (V, 2) node positions
    A: np.ndarray  # (V, 2) a point on the incoming boundary piece
    B: np.ndarray  # (V, 2) a point on the outgoing boundary piece
    N: np.ndarray  # (V, 2) outward unit normal (from the corner to the node)


def _coarse_cylinder(ob: CylinderObstacle, sides: int = 8) -> np.ndarray:
    rc = ob.radius / math.cos(math.pi / CYLINDER_SIDES) / math.cos(math.pi / sides)
    a = 2.0 * math.pi * (np.arange(sides) + 0.5) / sides
    return np.column_stack([ob.center[0] + rc * np.cos(a), ob.center[1] + rc * np.sin(a)])


def _graph(omap: ObstacleMap, r: float) -> _Graph:
    key = round(float(r), 6)
    g = omap._graph_cache.get(key)
    if g is not None:
        return g
    rn = r * (1.0 + 1e-3) + 1e-4
    if omap.n:
        # cylinders get their nodes from an octagon circumscribed about their (already circumscribed)
        # footprint: half the nodes, a detour of at most a few centimetres
        npolys = [_coarse_cylinder(ob) if isinstance(ob, CylinderObstacle) else p
                  for ob, p in zip(omap.obstacles, omap.polys, strict=True)]  # fmt: skip
        verts = np.concatenate(npolys)
        starts = np.concatenate([[0], np.cumsum([len(p) for p in npolys])])
        Pa, din, dout, Na, _ = offset_nodes_many(verts, starts, rn, NODE_ARC_DEG)
        # a node inside another obstacle's margin is useless (every edge to it fails the exact check);
        # dropping them costs a clearance query, worth it only for big maps
        ok = omap.clearance(Pa, max_r=r + 0.1) >= r if len(Pa) > 1500 else np.ones(len(Pa), dtype=bool)
        # node 0 is a sentinel far outside every obstacle: a search that reaches it is in the unbounded
        # part of the free space (so when it fails, the other end is the enclosed one)
        far = omap.bbox[:, 2:].max(axis=0) + 10.0 + r
        g = _Graph(
            np.vstack([far, Pa[ok]]),
            np.vstack([far, (Pa - din)[ok]]),
            np.vstack([far, (Pa + dout)[ok]]),
            np.vstack([[1.0, 0.0], Na[ok]]),
        )
    else:
        z = np.zeros((0, 2))
        g = _Graph(z, z, z, z)
    omap._graph_cache[key] = g
    return g


def _graph_two(omap: ObstacleMap, r: float, soft_r: float) -> _Graph:
    """The nodes of both clearances (one sentinel): a route may pass each corner tight or comfortably."""
    key = (round(float(r), 6), round(float(soft_r), 6))
    g = omap._graph_cache.get(key)
    if g is not None:
        return g
    a, b = _graph(omap, r), _graph(omap, soft_r)
    if len(a.P) == 0:
        g = a
    else:
        g = _Graph(*(np.vstack([x, y[1:]]) for x, y in ((a.P, b.P), (a.A, b.A), (a.B, b.B), (a.N, b.N))))
    omap._graph_cache[key] = g
    return g


TIGHT_SAMPLE_M = 0.05


def tight_length(omap: ObstacleMap, a: np.ndarray, b: np.ndarray, hard_r: float, soft_r: float) -> float:
    """Length (m) of segment a-b inside ``soft_r`` of a footprint, each bit weighted by its depth.

    A point at clearance c counts (soft_r - c) / (soft_r - hard_r), clipped to [0, 1]: 1 at the hard
    clearance, 0 at the comfortable one.
    """
    length = float(np.hypot(*(b - a)))
    n = max(1, int(math.ceil(length / TIGHT_SAMPLE_M)))
    t = (np.arange(n) + 0.5) / n
    pts = a[None, :] + t[:, None] * (b - a)[None, :]
    c = omap.clearance(pts, max_r=soft_r)
    depth = np.clip((soft_r - c) / max(soft_r - hard_r, 1e-6), 0.0, 1.0)
    return float(depth.sum()) * length / n


_MISS = object()


class _Search:
    """Lazy A* over the visibility graph plus two terminals (src = V, dst = V + 1)."""

    def __init__(
        self, omap, graph, r, src, dst, thr_src, thr_dst, raster_r, cache, swap, soft_r=0.0, weight=0.0,
        bound=math.inf,
    ):  # fmt: skip
        self.omap, self.gr, self.r, self.raster_r = omap, graph, r, min(r, raster_r)
        # clearance-aware cost: an edge that keeps r but not soft_r costs its length plus weight x the
        # length it spends inside soft_r, each bit weighted by how deep it goes (1 at r)
        self.soft_r, self.weight = (soft_r, weight) if soft_r > r and weight > 0 else (0.0, 0.0)
        self.cache = cache  # edge results shared by the forward and the backward search
        ck = (
            "edges",
            round(float(r), 6),
            round(float(self.raster_r), 6),
            self.soft_r,
            self.weight,
            len(graph.P),
        )
        self.map_cache = omap._graph_cache.setdefault(ck, {})
        self.swap = swap  # True for the backward search: its src is the forward search's dst
        V = len(graph.P)
        self.V = V
        self.P = np.vstack([graph.P, np.asarray(src, float)[None], np.asarray(dst, float)[None]])
        self.thr = {V: thr_src, V + 1: thr_dst}
        self.closed = np.zeros(V + 2, dtype=bool)
        self.g = np.full(V + 2, np.inf)
        self.parent = np.full(V + 2, -1, dtype=np.int64)
        self.dst = self.P[V + 1]
        self.h = np.hypot(self.P[:, 0] - self.dst[0], self.P[:, 1] - self.dst[1])
        self.heap: list = [(self.h[V], 0.0, V, -1, True)]
        # with an upper bound on the route's cost only the nodes inside the ellipse |src v| + |v dst| <= bound
        # can be on it: the candidate set of every expansion is that corridor
        self.bound = bound
        if math.isfinite(bound) and V:
            hs = np.hypot(graph.P[:, 0] - self.P[V, 0], graph.P[:, 1] - self.P[V, 1])
            self.idx = np.nonzero(hs + self.h[:V] <= bound)[0]
            self.cP, self.cA, self.cB = graph.P[self.idx], graph.A[self.idx], graph.B[self.idx]
        else:
            self.idx = None
            self.cP, self.cA, self.cB = graph.P, graph.A, graph.B
        self.done = False
        self.found = False
        self.n_checks = 0
        self.pre: dict = {}

    def _edge_cost(self, u: int, v: int) -> float | None:
        """Extra cost of edge u-v beyond its length (0 when it keeps the soft clearance), None if blocked."""
        V = self.V
        gu = u if u < V or not self.swap else 2 * V + 1 - u
        gv = v if v < V or not self.swap else 2 * V + 1 - v
        key = (gu, gv) if gu < gv else (gv, gu)
        # node-node edges depend only on the map: kept on it for later plans; terminal edges per plan
        cache = self.cache if gu >= V or gv >= V else self.map_cache
        c = cache.get(key, _MISS)
        if c is _MISS:
            c = cache[key] = self._edge_check(u, v)
        return c

    def _edge_check(self, u: int, v: int) -> float | None:
        thr = self.r
        reduced = False
        for w in (u, v):
            if w >= self.V and self.thr[w] < thr:
                thr = self.thr[w]
                reduced = True
        a, b = self.P[u], self.P[v]
        self.n_checks += 1
        omap = self.omap
        sr = self.soft_r
        # (u, v) in pre: the edge passed the raster at expansion; pre[(u, v)] is its soft-raster answer
        pre = self.pre.get((u, v))
        if sr > 0.0:
            soft_hit = pre if pre is not None else omap.segment_hits_raster(a, b, sr)
            if not soft_hit and omap.segment_min_distance(a, b, sr) >= sr - 1e-7:
                return 0.0
        if not reduced and pre is None and omap.segment_hits_raster(a, b, self.raster_r):
            return None
        if omap.segment_min_distance(a, b, thr) < thr - 1e-7:
            return None
        if sr <= 0.0:
            return 0.0
        return self.weight * tight_length(omap, a, b, thr, sr)

    def _expand(self, u: int) -> None:
        gr, V = self.gr, self.V
        pu = self.P[u]
        gu = self.g[u]
        if V:
            idx, cP, cA, cB = self.idx, self.cP, self.cA, self.cB
            w = pu[None, :] - cP  # direction node -> u
            c1 = w[:, 0] * (cA[:, 1] - cP[:, 1]) - w[:, 1] * (cA[:, 0] - cP[:, 0])
            c2 = w[:, 0] * (cB[:, 1] - cP[:, 1]) - w[:, 1] * (cB[:, 0] - cP[:, 0])
            ok = (c1 * c2 >= -1e-12) & ~(self.closed[:V] if idx is None else self.closed[idx])
            if u < V:
                wu = -w
                au, bu = gr.A[u] - pu, gr.B[u] - pu
                d1 = wu[:, 0] * au[1] - wu[:, 1] * au[0]
                d2 = wu[:, 0] * bu[1] - wu[:, 1] * bu[0]
                ok &= d1 * d2 >= -1e-12
                if idx is None:
                    ok[u] = False
                par = int(self.parent[u])
                if par >= 0:  # taut: the path bends around u's obstacle, never away from it
                    du = pu - self.P[par]
                    side = du[0] * (-gr.N[u, 1]) - du[1] * (-gr.N[u, 0])
                    turn = du[0] * wu[:, 1] - du[1] * wu[:, 0]
                    ok &= turn * side >= -1e-9
            cand = np.nonzero(ok)[0]
            if idx is not None:
                cand = idx[cand]
                if u < V:
                    cand = cand[cand != u]
            d = np.hypot(gr.P[cand, 0] - pu[0], gr.P[cand, 1] - pu[1])
            if math.isfinite(self.bound) and len(cand):
                keep = gu + d + self.h[cand] <= self.bound
                cand, d = cand[keep], d[keep]
            if len(cand) and (u < V or self.thr[u] >= self.r):
                # the raster rejection of every candidate edge at once (vectorised), instead of one by one
                # when popped; the survivors' soft-raster answer is kept for their exact check
                omap = self.omap
                free = ~omap.segments_hit_raster(pu, gr.P[cand], self.raster_r)
                cand, d = cand[free], d[free]
                keys = [(u, v) for v in cand.tolist()]
                if self.soft_r > 0.0 and len(cand):
                    soft_hit = omap.segments_hit_raster(pu, gr.P[cand], self.soft_r)
                    self.pre.update(zip(keys, soft_hit.tolist(), strict=True))
                else:
                    self.pre.update(dict.fromkeys(keys, False))
            gs = gu + d
            fs = gs + self.h[cand]
            for f, gg, v in zip(fs.tolist(), gs.tolist(), cand.tolist(), strict=True):
                heapq.heappush(self.heap, (f, gg, v, u, False))
        if not self.closed[V + 1]:
            tangent_ok = True
            if u < V:
                w2 = self.dst - pu
                au, bu = gr.A[u] - pu, gr.B[u] - pu
                tangent_ok = (w2[0] * au[1] - w2[1] * au[0]) * (w2[0] * bu[1] - w2[1] * bu[0]) >= -1e-12
            if tangent_ok:
                gg = gu + float(self.h[u])
                heapq.heappush(self.heap, (gg, gg, V + 1, u, False))

    def step(self) -> None:
        """Pop entries until one node is closed. Sets ``done`` (and ``found``) when the search ends."""
        while self.heap:
            f, gg, v, u, costed = heapq.heappop(self.heap)
            if self.closed[v]:
                continue
            if not costed:
                extra = self._edge_cost(u, v)
                if extra is None:
                    continue  # a blocked edge: keep popping until a node is closed
                if extra > 0.0:  # lazily costed: back into the queue with its full cost
                    heapq.heappush(self.heap, (f + extra, gg + extra, v, u, True))
                    continue
            self.closed[v] = True
            self.g[v] = gg
            self.parent[v] = u
            if v == self.V + 1:
                self.done = self.found = True
                return
            self._expand(v)
            return
        self.done = True

    def path(self) -> np.ndarray:
        out = []
        v = self.V + 1
        while v >= 0:
            out.append(self.P[v])
            v = int(self.parent[v])
        return np.array(out[::-1])


def _shortest(
    omap: ObstacleMap,
    r: float,
    src,
    dst,
    thr_src: float,
    thr_dst: float,
    max_steps: int,
    raster_r: float,
    soft_r: float = 0.0,
    weight: float = 0.0,
    bound: float = math.inf,
):
    """Returns (polyline or None, side) with side "start"/"target" naming the enclosed end on failure.

    With ``soft_r > r`` and ``weight > 0`` the route keeps ``r`` and minimises its length plus ``weight``
    times its depth-weighted length inside ``soft_r`` (:func:`tight_length`). ``bound``: an upper bound on
    the route's cost (a known route), which limits the search to the nodes that can beat it; if the search
    finds nothing within it, it is run again without.
    """
    soft = soft_r > r and weight > 0.0
    graph = _graph_two(omap, r, soft_r) if soft else _graph(omap, r)
    cache: dict = {}
    V = len(graph.P)
    sw = (soft_r, weight) if soft else (0.0, 0.0)
    if math.isfinite(bound):
        # a route within the bound is known to exist: no backward search to notice an enclosed end
        fwd = _Search(omap, graph, r, src, dst, thr_src, thr_dst, raster_r, cache, False, *sw, bound)
        poly, side = _run(fwd, None, V, max_steps)
        if poly is not None or side == "budget":
            return poly, side
    fwd = _Search(omap, graph, r, src, dst, thr_src, thr_dst, raster_r, cache, False, *sw)
    bwd = _Search(omap, graph, r, dst, src, thr_dst, thr_src, raster_r, cache, True, *sw)
    return _run(fwd, bwd, V, max_steps)


def _run(fwd: _Search, bwd: _Search | None, V: int, max_steps: int):
    # the backward search runs at a quarter of the rate: it is there to notice an enclosed target early
    for k in range(max_steps):
        fwd.step()
        if fwd.done:
            if fwd.found:
                return fwd.path(), ""
            return None, ("target" if V and fwd.closed[0] else "start")
        if bwd is not None and k % 4 == 0:
            bwd.step()
            if bwd.done:
                if bwd.found:
                    return bwd.path()[::-1].copy(), ""
                return None, ("start" if V and bwd.closed[0] else "target")
    return None, "budget"


def _approach_point(omap: ObstacleMap, target: np.ndarray, r: float, tol: float) -> np.ndarray | None:
    """The point within ``tol`` of ``target`` nearest to it that has clearance >= r (or None)."""
    rad = np.array([0.2, 0.35, 0.5, 0.65, 0.8, 0.9]) * tol
    ang = np.linspace(0.0, 2 * math.pi, 36, endpoint=False)
    rr, aa = np.meshgrid(rad, ang, indexing="ij")
    pts = target[None, :] + np.column_stack([(rr * np.cos(aa)).ravel(), (rr * np.sin(aa)).ravel()])
    c = omap.clearance(pts, max_r=r + 0.05)
    ok = np.nonzero(c >= r * 1.001)[0]
    if len(ok) == 0:
        return None
    return pts[ok[0]]


def _fmt(p) -> str:
    return f"({float(p[0]):.2f}, {float(p[1]):.2f})"


def _polyline_clearance(omap: ObstacleMap, pts: np.ndarray, cap: float) -> np.ndarray:
    return omap.clearance(pts, max_r=cap)


def _sample_segment(a: np.ndarray, b: np.ndarray, spacing: float) -> np.ndarray:
    n = max(1, int(math.ceil(float(np.hypot(*(b - a))) / spacing)))
    t = np.arange(n) / n
    return a[None, :] + t[:, None] * (b - a)[None, :]


def _fillet(p0, p1, p2, R: float, tmax_in: float, tmax_out: float):
    """Arc tangent to p0-p1 and p1-p2 of radius <= R. Returns (t_start, t_end, center, R_eff, a0, dtheta)."""
    u = p1 - p0
    v = p2 - p1
    lu, lv = float(np.hypot(*u)), float(np.hypot(*v))
    if lu < 1e-9 or lv < 1e-9:
        return None
    u, v = u / lu, v / lv
    cr = u[0] * v[1] - u[1] * v[0]
    theta = math.atan2(cr, float(np.dot(u, v)))  # turning angle, + = left
    if abs(theta) < 1e-3:
        return None
    th = abs(theta)
    if th > math.pi - 1e-3:
        return None
    t = R * math.tan(th / 2)
    t = min(t, tmax_in, tmax_out)
    Re = t / math.tan(th / 2)
    if Re < 1e-3:
        return None
    s = 1.0 if theta > 0 else -1.0
    ts = p1 - u * t
    te = p1 + v * t
    nrm = np.array([-u[1], u[0]]) * s  # towards the centre
    c = ts + nrm * Re
    a0 = math.atan2(ts[1] - c[1], ts[0] - c[0])
    return ts, te, c, Re, a0, s * th


def _arc_points(c, Re, a0, dth, spacing):
    n = max(2, int(math.ceil(abs(dth) * Re / spacing)) + 1)
    a = a0 + np.linspace(0.0, dth, n)
    return np.column_stack([c[0] + Re * np.cos(a), c[1] + Re * np.sin(a)])


def _segments_clearance(omap: ObstacleMap, pts: Sequence[np.ndarray], cap: float) -> tuple[float, np.ndarray]:
    """Smallest clearance (capped) along the polyline ``pts`` and the point where it occurs."""
    sample = np.vstack(
        [_sample_segment(a, b, TIGHT_SAMPLE_M) for a, b in zip(pts[:-1], pts[1:], strict=True)]
        + [pts[-1][None]]
    )
    c = omap.clearance(sample, max_r=cap)
    i = int(np.argmin(c))
    return float(c[i]), sample[i]


def center_tight_corners(
    omap: ObstacleMap,
    corners: np.ndarray,
    hard_r: float,
    soft_r: float,
    fixed: Sequence[int] = (),
    passes: int = 1,
) -> np.ndarray:
    """Move the corners of a route that passes closer than ``soft_r`` towards the middle of the gap.

    The shortest route hugs one side of a narrow gap at ``hard_r`` while the other side may be farther
    away. Each interior corner (except those in ``fixed``, the waypoints) whose two segments come closer
    than ``soft_r`` is moved away from the nearest obstacle along those segments, as far as that raises
    their smallest clearance (at most ``soft_r - hard_r`` plus a little); the route never gets closer than
    it was. Returns a new ``(k, 2)`` array.
    """
    C = np.array(corners, dtype=float)
    k = len(C)
    if k < 3 or soft_r <= hard_r:
        return C
    steps = np.linspace(0.1, 1.0, 10) * (soft_r - hard_r)
    fixed_set = set(fixed)
    for _ in range(passes):
        moved = False
        for i in range(1, k - 1):
            if i in fixed_set:
                continue
            c0, q = _segments_clearance(omap, C[i - 1 : i + 2], soft_r)
            if c0 >= soft_r - 1e-3:
                continue
            ids, dd, closest = omap.distances(q, soft_r + 0.05)
            if len(ids) == 0:
                continue
            away = q - closest[int(np.argmin(dd))]
            na = float(np.hypot(*away))
            if na < 1e-9:
                continue
            away /= na
            best, best_p = c0, None
            for d in steps.tolist():
                p = C[i] + d * away
                if omap.clearance(p[None], max_r=soft_r)[0] < hard_r:
                    break
                c1, _ = _segments_clearance(omap, [C[i - 1], p, C[i + 1]], soft_r)
                if c1 > best + 1e-3:
                    best, best_p = c1, p
            if best_p is not None:
                C[i] = best_p
                moved = True
        if not moved:
            break
    return C


def waypoint_arc_corner(p0, p1, p2, radius: float, reach: float):
    """Virtual corner for taking a sharp waypoint corner ``p1`` on an arc of ``radius`` that passes it.

    The arc's centre lies on the inner bisector of the corner, ``radius + reach`` from ``p1``, so the arc
    passes ``reach`` from the waypoint (inside its tolerance). The route then runs p0 -> tangent -> arc ->
    tangent -> p2; the two tangents meet at the returned corner ``q`` (None if the geometry does not fit:
    p0 or p2 inside the circle, or a turn that is not sharp). Filleting ``q`` with ``radius`` gives that arc.
    """
    p0, p1, p2 = (np.asarray(x, dtype=float) for x in (p0, p1, p2))
    u, v = p1 - p0, p2 - p1
    lu, lv = float(np.hypot(*u)), float(np.hypot(*v))
    if lu < 1e-6 or lv < 1e-6:
        return None
    u, v = u / lu, v / lv
    s = 1.0 if u[0] * v[1] - u[1] * v[0] > 0 else -1.0
    b = v - u  # inner bisector
    nb = float(np.hypot(*b))
    if nb < 1e-6:
        return None
    c = p1 + (radius + reach) * b / nb
    # tangent directions: from p0 onto the circle with it on the walker's turning side, and from the
    # circle to p2 (traced backwards from p2, the circle is on the other side)
    out = []
    for p, sg in ((p0, -s), (p2, s)):
        w = c - p
        D = float(np.hypot(*w))
        if D <= radius * 1.05:
            return None
        a = sg * math.asin(radius / D)
        ca, sa = math.cos(a), math.sin(a)
        out.append(np.array([w[0] * ca - w[1] * sa, w[0] * sa + w[1] * ca]) / D)
    d0, d2 = out
    # q = p0 + t0 d0 = p2 + t2 d2
    den = d0[0] * (-d2[1]) - d0[1] * (-d2[0])
    if abs(den) < 1e-9:
        return None
    r = p2 - p0
    t0 = (r[0] * (-d2[1]) - r[1] * (-d2[0])) / den
    t2 = (d0[0] * r[1] - d0[1] * r[0]) / den
    if t0 <= 0.0 or t2 <= 0.0:
        return None
    return p0 + t0 * d0


def smooth_polyline(
    omap: ObstacleMap,
    corners: np.ndarray,
    clearance_m: float,
    turn_radius_m: float,
    spacing_m: float,
    protect: Sequence[int] = (),
    protect_cut_m: float = 0.2,
    arc_radius_m: float = 0.0,
    arcs_out: list | None = None,
) -> np.ndarray:
    """Fillet the interior corners of ``corners`` ``(k, 2)`` with arcs of radius <= ``turn_radius_m``.

    Each fillet is checked against the map: its points must keep the clearance of the unsmoothed corner
    (at most ``clearance_m``); otherwise the radius is halved (down to no fillet). Corners listed in
    ``protect`` (waypoints) are cut by at most ``protect_cut_m``. Returns a dense ``(m, 2)`` polyline.

    With ``arc_radius_m > 0`` a waypoint corner too sharp for a fillet of ``turn_radius_m`` within
    ``protect_cut_m`` is a tight arc, walked slowly: the fillet within the cut if its radius is at least
    ``arc_radius_m`` (the walker's tightest slow arc), else an arc of ``arc_radius_m`` that passes
    ``protect_cut_m`` from the waypoint on the inside (:func:`waypoint_arc_corner`: the corner is moved
    to where the arc's tangents meet, if the new legs keep the clearance). Either is filleted with exactly
    that radius (not halved; if it does not fit, the corner is filleted the usual way). ``arcs_out`` (a
    list) receives ``(first, last, radius)`` path indices of each such arc.
    """
    k = len(corners)
    if k < 2:
        return corners.copy()
    corners = np.array(corners, dtype=float)
    # corner -> (waypoint, arc's tangent length, radius)
    forced: dict[int, tuple[np.ndarray, float, float]] = {}
    if arc_radius_m > 0.0:
        for i in protect:
            if not 0 < i < k - 1:
                continue
            p0, p1, p2 = corners[i - 1].copy(), corners[i].copy(), corners[i + 1].copy()
            u, v = p1 - p0, p2 - p1
            lu, lv = float(np.hypot(*u)), float(np.hypot(*v))
            if lu < 1e-6 or lv < 1e-6:
                continue
            th = abs(math.atan2(u[0] * v[1] - u[1] * v[0], float(np.dot(u, v))))
            if th < 1e-3:
                continue
            r_cut = protect_cut_m / max(1.0 / math.cos(min(th / 2, 1.55)) - 1.0, 1e-9)
            if r_cut >= turn_radius_m:
                continue  # a fillet of the comfortable turning radius fits within the cut: the usual way
            # the fillet within the cut (if not tighter than the arc radius), else the arc radius with the
            # corner moved so that the arc still passes within the cut
            rad = max(arc_radius_m, r_cut)
            q = p1 if r_cut >= arc_radius_m else waypoint_arc_corner(p0, p1, p2, rad, protect_cut_m)
            if q is None:
                continue
            need = min(
                clearance_m,
                float(_polyline_clearance(
                    omap, np.vstack([_sample_segment(p0, p1, spacing_m), _sample_segment(p1, p2, spacing_m)]),
                    clearance_m + 0.1,
                ).min()),
            ) - 1e-6  # fmt: skip
            if omap.segment_min_distance(p0, q, need) < need or omap.segment_min_distance(q, p2, need) < need:
                continue
            # the arc's tangent points must lie on the new legs (the virtual corner of a very sharp turn
            # lies far out): each leg gives the arc what it needs and the neighbouring corner the rest
            f = _fillet(p0, q, p2, rad, math.inf, math.inf)
            if f is None:
                continue
            t_need = float(np.hypot(*(q - f[0])))
            l_in, l_out = float(np.hypot(*(q - p0))), float(np.hypot(*(p2 - q)))
            if t_need > l_in - 0.05 or t_need > l_out - 0.05:
                continue
            corners[i] = q
            forced[i] = (p1, t_need, rad)
    seg_len = np.hypot(*(np.diff(corners, axis=0).T))
    avail_in = np.zeros(k)
    avail_out = np.zeros(k)
    for i in range(1, k - 1):
        avail_in[i] = seg_len[i - 1] * (1.0 if i - 1 == 0 else 0.5)
        avail_out[i] = seg_len[i] * (1.0 if i + 1 == k - 1 else 0.5)
    for i, (_, t_need, _) in forced.items():
        avail_in[i] = avail_out[i] = t_need + 1e-6
        if i - 1 > 0:
            avail_out[i - 1] = seg_len[i - 1] - t_need
        if i + 1 < k - 1:
            avail_in[i + 1] = seg_len[i] - t_need
    fillets: list = [None] * k
    for i in range(1, k - 1):
        p0, p1, p2 = corners[i - 1], corners[i], corners[i + 1]
        local = np.vstack(
            [_sample_segment(p0 + 0.5 * (p1 - p0), p1, spacing_m), _sample_segment(p1, p2, spacing_m)]
        )
        need = min(clearance_m, float(_polyline_clearance(omap, local, clearance_m + 0.1).min())) - 1e-6
        if i in forced:
            # the waypoint arc: exactly the arc radius, its apex within the cut of the waypoint, or no arc
            rad = forced[i][2]
            f = _fillet(p0, p1, p2, rad, avail_in[i], avail_out[i])
            ok = f is not None and abs(f[3] - rad) < 1e-6
            if ok:
                ts, te, c, Re, a0, dth = f
                arc = _arc_points(c, Re, a0, dth, 0.25 * spacing_m)
                wp = forced[i][0]
                ok = (
                    float(np.hypot(arc[:, 0] - wp[0], arc[:, 1] - wp[1]).min()) <= protect_cut_m + 0.01
                    and float(omap.clearance(arc, max_r=clearance_m + 0.1).min()) >= need
                )
            if ok:
                fillets[i] = f
                continue
            # does not fit: back to the waypoint corner itself, filleted the usual way
            corners[i] = forced.pop(i)[0]
            p1 = corners[i]
            seg_len = np.hypot(*(np.diff(corners, axis=0).T))
            avail_in[i] = seg_len[i - 1] * (1.0 if i - 1 == 0 else 0.5)
            avail_out[i] = seg_len[i] * (1.0 if i + 1 == k - 1 else 0.5)
        R = turn_radius_m
        for _ in range(6):
            f = _fillet(p0, p1, p2, R, avail_in[i], avail_out[i])
            if f is None:
                break
            ts, te, c, Re, a0, dth = f
            if i in protect:
                cut = Re * (1.0 / math.cos(abs(dth) / 2) - 1.0)
                if cut > protect_cut_m:
                    R = R * 0.5
                    continue
            arc = _arc_points(c, Re, a0, dth, 0.25 * spacing_m)
            sag = spacing_m**2 / (8.0 * Re)  # the output's chords cut inside the arc by this much
            if float(omap.clearance(arc, max_r=clearance_m + 0.1).min()) >= need + sag:
                fillets[i] = f
                break
            R *= 0.5
    out = []
    cur = corners[0]
    for i in range(1, k):
        f = fillets[i] if i < k - 1 else None
        end = f[0] if f is not None else corners[i]
        out.append(_sample_segment(cur, end, spacing_m))
        if f is not None:
            ts, te, c, Re, a0, dth = f
            arc = _arc_points(c, Re, a0, dth, spacing_m)
            if i in forced and arcs_out is not None:
                n0 = sum(len(o) for o in out)
                arcs_out.append((n0, n0 + len(arc) - 1, float(Re)))
            out.append(arc[:-1])
            cur = te
        else:
            cur = corners[i]
    out.append(corners[-1][None, :])
    return np.vstack(out)


def plan_route(
    start_xy: Sequence[float],
    start_heading_rad: float,
    goal_xy: Sequence[float],
    waypoints: Sequence[Sequence[float]],
    obstacles: Sequence[Obstacle] | ObstacleMap,
    clearance_m: float = 0.4,
    *,
    preferred_extra_m: float = 0.1,
    prefer_ratio: float = 1.04,
    turn_radius_m: float = 0.9,
    tolerance_m: float = 0.5,
    spacing_m: float = 0.15,
    body_radius_m: float = 0.25,
    max_steps: int = 200_000,
    hard_clearance_m: float | None = None,
    tight_weight: float = 0.5,
    waypoint_arc_radius_m: float = 0.0,
) -> PlanResult:
    """Plan start -> waypoints (in order) -> goal on the map inflated by ``clearance_m``.

    Args:
        start_xy, goal_xy: world xy (m). ``start_heading_rad`` is the walker's heading (CCW from +x); the
            route does not depend on it (the reactive layer turns on the spot where needed).
        waypoints: sequence of world xy (m) visited in order before the goal.
        obstacles: scenario obstacles or a prebuilt :class:`ObstacleMap` (reuse it to replan cheaply).
        clearance_m: inflation radius = walker half-width + margin (m); the route never comes closer.
        preferred_extra_m, prefer_ratio: a second route with ``clearance_m + preferred_extra_m`` (room for
            the fillets and for tracking errors) is used if it is at most ``prefer_ratio`` times longer.
        turn_radius_m: fillet radius (the walker's comfortable turning radius).
        tolerance_m: goal (and waypoint) tolerance: a target inside the margin is approached to the nearest
            point within tolerance that has full clearance.
        spacing_m: spacing of the returned dense path.
        body_radius_m: the walker's real half-width. A goal or waypoint with no point within its tolerance
            that keeps this much clearance is unreachable.
        hard_clearance_m, tight_weight: clearance-aware planning. With ``hard_clearance_m <
            clearance_m`` the route keeps ``hard_clearance_m`` (walker half-width + a small hard margin)
            and minimises its length plus ``tight_weight`` times the length it spends inside
            ``clearance_m`` (weighted by depth: 1 at the hard clearance, 0 at the comfortable one). So it
            squeezes through a gap narrower than the comfortable clearance only when the detour around
            it is longer than that penalty, and keeps the comfortable clearance everywhere else.
        waypoint_arc_radius_m: the tightest arc the walker takes slowly (0 = none). A waypoint corner too
            sharp for a fillet of that radius within 0.4 x tolerance of the waypoint is taken on an arc of
            exactly that radius passing 0.4 x tolerance inside the waypoint, instead of a sharp corner
            (which the walker would take by stopping and turning on the spot); see ``PlanResult.arcs``.

    A start inside the margin (but outside every footprint) is allowed: segments leaving it only need to
    keep the start's own clearance. Unreachable cases return ``ok=False``, ``status="unreachable"`` and a
    message naming the reason.
    """
    t0 = time.perf_counter()
    omap = obstacles if isinstance(obstacles, ObstacleMap) else ObstacleMap(obstacles)
    start = np.asarray(start_xy, dtype=float)
    targets = [np.asarray(w, dtype=float) for w in waypoints] + [np.asarray(goal_xy, dtype=float)]
    names = [f"waypoint {i} {_fmt(w)}" for i, w in enumerate(targets[:-1])] + [f"goal {_fmt(targets[-1])}"]

    def fail(msg: str) -> PlanResult:
        return PlanResult(
            False, "unreachable", msg, np.zeros((0, 2)), 0.0, plan_time_s=time.perf_counter() - t0
        )

    i_in = omap.containing(start)
    if i_in >= 0:
        return fail(f"start {_fmt(start)} is inside obstacles[{i_in}]")
    for name, tgt in zip(names, targets, strict=True):
        i_in = omap.containing(tgt)
        if i_in >= 0:
            return fail(f"{name} is inside obstacles[{i_in}]")

    def corners_for(r: float, soft_r: float = 0.0):
        r_ap = max(r, soft_r)
        corners = [start]
        marks: list[int] = []
        cur = start
        cur_thr = min(r, float(omap.clearance(start[None], max_r=r + 0.1)[0]))
        for name, tgt in zip(names, targets, strict=True):
            c_t = float(omap.clearance(tgt[None], max_r=r_ap + 0.1)[0])
            end, thr_t = tgt, r
            if c_t < r_ap:
                ap = _approach_point(omap, tgt, r_ap, tolerance_m)
                if ap is None and r_ap > r and c_t < r:
                    ap = _approach_point(omap, tgt, r, tolerance_m)
                if ap is None and c_t < body_radius_m:
                    ap = _approach_point(omap, tgt, body_radius_m, tolerance_m)
                    if ap is None:
                        ids, dd, _ = omap.distances(tgt, r + 0.1)
                        near = int(ids[int(np.argmin(dd))])
                        return (
                            None,
                            None,
                            (
                                f"{name} is too close to obstacles[{near}] ({c_t:.2f} m) to be reached within "
                                f"its tolerance ({tolerance_m:.2f} m) by a walker of half-width {body_radius_m:.2f} m"
                            ),
                        )
                    end, thr_t = ap, float(omap.clearance(ap[None], max_r=r + 0.1)[0])
                elif ap is not None:
                    end = ap
                else:
                    thr_t = min(r, c_t)
            if cur_thr <= 1e-4 or thr_t <= 1e-4:
                poly, side = None, ("start" if cur_thr <= 1e-4 else "target")
            else:
                # a leg between the same two points found by an earlier pass (with more clearance, so no
                # tight penalty) bounds this one's cost
                bound = math.inf
                for c0, e0, ln in legs:
                    if np.array_equal(c0, cur) and np.array_equal(e0, end):
                        bound = min(bound, ln * (1.0 + 1e-9) + 1e-9)
                poly, side = _shortest(
                    omap, r, cur, end, cur_thr, thr_t, max_steps, r_lo, soft_r, tight_weight, bound
                )
                if poly is not None and r >= clearance_m:
                    legs.append((cur.copy(), end.copy(), _length(poly)))
            if poly is None:
                if side == "budget":
                    return None, None, f"{name}: no route found within the search budget"
                if side == "start" and len(corners) == 1:
                    return None, None, f"start {_fmt(start)} is enclosed by obstacles"
                if name.startswith("goal"):
                    return None, None, f"{name} is enclosed by obstacles"
                return None, None, f"{name} unreachable (enclosed by obstacles)"
            corners.extend(list(poly[1:]))
            marks.append(len(corners) - 1)
            cur, cur_thr = end, thr_t
        C = np.array(corners)
        keep = np.ones(len(C), dtype=bool)
        keep[1:] = np.hypot(*(np.diff(C, axis=0).T)) > 1e-6
        idx_map = np.cumsum(keep) - 1
        return C[keep], [int(idx_map[m]) for m in marks], ""

    # First the route with the preferred clearance; if it is within prefer_ratio of the straight-line
    # length it is within prefer_ratio of the minimum-clearance route too, and that search is skipped.
    r2 = clearance_m + preferred_extra_m
    tight = hard_clearance_m is not None and 0.0 < hard_clearance_m < clearance_m and tight_weight > 0.0
    # every pass rejects edges on the one raster of this lowest clearance: a raster of each pass's own
    # clearance cost more to build than it saved (1000 obstacles: 160 ms more per simulate, replans alike)
    r_lo = float(hard_clearance_m) if tight else clearance_m
    legs: list = []  # (from, to, length) of each leg found with at least clearance_m
    C2 = None
    chosen = None
    if preferred_extra_m > 0:
        C2, marks2, _ = corners_for(r2)
        if C2 is not None and _length(C2) <= prefer_ratio * _length(np.vstack([start] + targets)):
            chosen = (C2, marks2, r2)
    if chosen is None:
        C, marks, err = corners_for(r_lo, clearance_m) if tight else corners_for(clearance_m)
        if C is None:
            return fail(err)
        chosen = (C, marks, clearance_m)
        if C2 is not None and _length(C2) <= prefer_ratio * _length(C):
            chosen = (C2, marks2, r2)
    C, marks, r = chosen
    if tight and r == clearance_m:
        C = center_tight_corners(omap, C, r_lo, clearance_m, fixed=marks)
    arcs: list[tuple[int, int, float]] = []
    path = smooth_polyline(
        omap, C, r, turn_radius_m, spacing_m, protect=marks[:-1], protect_cut_m=0.4 * tolerance_m,
        arc_radius_m=waypoint_arc_radius_m, arcs_out=arcs,
    )  # fmt: skip
    tidx = []
    lo = 0
    for t in targets:
        dd = np.hypot(path[lo:, 0] - t[0], path[lo:, 1] - t[1])
        lo = lo + int(np.argmin(dd))
        tidx.append(lo)
    tidx[-1] = len(path) - 1
    pc = omap.clearance(path, max_r=r + 0.05)
    return PlanResult(
        True, "ok", "ok", path, _length(path), C, tidx, r, time.perf_counter() - t0, r_lo, pc, arcs
    )  # fmt: skip


def _length(p: np.ndarray) -> float:
    """Length (m) of a polyline ``(k, 2)``."""
    return float(np.hypot(*(np.diff(p, axis=0).T)).sum()) if len(p) > 1 else 0.0
