"""2-D geometry of the obstacle map: footprints, inflation, distances, frames and a spatial index.

Everything is in the ground plane (world x, y, metres). Arrays of points have shape ``(n, 2)``.
numpy only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..scenario import BoxObstacle, CylinderObstacle, Obstacle, PolygonObstacle

CYLINDER_SIDES = 16


# ----------------------------------------------------------------------------------------------------------
# Frames


def _rot(heading_rad: float) -> np.ndarray:
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    return np.array([[c, -s], [s, c]])


def world_to_walker(points_xy: np.ndarray, walker_xy: Sequence[float], heading_rad: float) -> np.ndarray:
    """World points ``(n, 2)`` (or one ``(2,)``) into the walker frame: +x ahead, +y to the walker's left."""
    p = np.asarray(points_xy, dtype=float)
    return (p - np.asarray(walker_xy, dtype=float)) @ _rot(heading_rad)


def walker_to_world(points_xy: np.ndarray, walker_xy: Sequence[float], heading_rad: float) -> np.ndarray:
    """Inverse of :func:`world_to_walker`."""
    p = np.asarray(points_xy, dtype=float)
    return p @ _rot(heading_rad).T + np.asarray(walker_xy, dtype=float)


def bearing_range(points_xy: np.ndarray, walker_xy: Sequence[float], heading_rad: float):
    """The paper's virtual sensor for points: ``(phi, r)``, phi in rad (+ = left, in (-pi, pi]), r in m."""
    q = world_to_walker(points_xy, walker_xy, heading_rad)
    return np.arctan2(q[..., 1], q[..., 0]), np.hypot(q[..., 0], q[..., 1])


def wrap_angle(a: float) -> float:
    """An angle in rad wrapped to (-pi, pi]."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


# ----------------------------------------------------------------------------------------------------------
# Footprints


def polygon_area(poly: np.ndarray) -> float:
    """Signed area of a polygon ``(n, 2)`` (positive = counter-clockwise)."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def footprint(ob: Obstacle, cylinder_sides: int = CYLINDER_SIDES) -> np.ndarray:
    """The obstacle's ground footprint as a counter-clockwise polygon ``(n, 2)``.

    A cylinder becomes the regular polygon circumscribed about its circle (it contains the circle, so it is
    conservative). A box is its x/y rectangle rotated by ``yaw_deg``. A polygon keeps its points (made CCW,
    consecutive duplicates removed).
    """
    if isinstance(ob, BoxObstacle):
        hx, hy = ob.size[0] / 2.0, ob.size[1] / 2.0
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        return walker_to_world(local, ob.center, math.radians(ob.yaw_deg))
    if isinstance(ob, CylinderObstacle):
        n = cylinder_sides
        rc = ob.radius / math.cos(math.pi / n)
        a = 2.0 * math.pi * np.arange(n) / n
        return np.column_stack([ob.center[0] + rc * np.cos(a), ob.center[1] + rc * np.sin(a)])
    if isinstance(ob, PolygonObstacle):
        p = np.asarray(ob.points, dtype=float)
        keep = np.linalg.norm(p - np.roll(p, -1, axis=0), axis=1) > 1e-9
        p = p[keep]
        return p if polygon_area(p) > 0 else p[::-1].copy()
    raise TypeError(f"not an obstacle: {ob!r}")


def is_convex(poly: np.ndarray, eps: float = 1e-12) -> bool:
    """True if the CCW polygon ``(n, 2)`` has no reflex vertex."""
    e = np.roll(poly, -1, axis=0) - poly
    cr = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    return bool(np.all(cr >= -eps))


def point_in_polygon(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd test: bool ``(n,)`` for points ``(n, 2)`` strictly inside ``poly`` ``(m, 2)``."""
    p = np.atleast_2d(np.asarray(points, dtype=float))
    a = poly
    b = np.roll(poly, -1, axis=0)
    px, py = p[:, 0:1], p[:, 1:2]
    cond = (a[None, :, 1] > py) != (b[None, :, 1] > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        xint = a[None, :, 0] + (py - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / (
            b[None, :, 1] - a[None, :, 1]
        )
    cross = cond & (px < xint)
    return (np.count_nonzero(cross, axis=1) % 2) == 1


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points ``p`` to segments ``a``-``b`` (all broadcastable ``(..., 2)``)."""
    ab = b - a
    ap = p - a
    den = np.maximum(np.sum(ab * ab, axis=-1), 1e-300)
    t = np.clip(np.sum(ap * ab, axis=-1) / den, 0.0, 1.0)
    d = ap - t[..., None] * ab
    return np.sqrt(np.sum(d * d, axis=-1))


def segment_segment_distance(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Distance between segments p0-p1 and q0-q1 (broadcastable ``(..., 2)``); 0 where they cross."""

    def cross(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]

    r = p1 - p0
    s = q1 - q0
    d1 = cross(r, q0 - p0)
    d2 = cross(r, q1 - p0)
    d3 = cross(s, p0 - q0)
    d4 = cross(s, p1 - q0)
    inter = (d1 * d2 < 0) & (d3 * d4 < 0)
    d = np.minimum(
        np.minimum(point_segment_distance(p0, q0, q1), point_segment_distance(p1, q0, q1)),
        np.minimum(point_segment_distance(q0, p0, p1), point_segment_distance(q1, p0, p1)),
    )
    return np.where(inter, 0.0, d)


def _seg_edges_min_distance(a: np.ndarray, b: np.ndarray, ea: np.ndarray, eb: np.ndarray) -> float:
    """min distance between one segment a-b and many segments ea-eb ``(k, 2)`` (fast path)."""
    ax, ay = float(a[0]), float(a[1])
    rx, ry = float(b[0]) - ax, float(b[1]) - ay
    px, py = ea[:, 0], ea[:, 1]
    sx, sy = eb[:, 0] - px, eb[:, 1] - py
    # do they cross?
    d1 = rx * (py - ay) - ry * (px - ax)
    d2 = rx * (py + sy - ay) - ry * (px + sx - ax)
    d3 = sx * (ay - py) - sy * (ax - px)
    d4 = sx * (ay + ry - py) - sy * (ax + rx - px)
    if np.any((d1 * d2 < 0) & (d3 * d4 < 0)):
        return 0.0
    rr = max(rx * rx + ry * ry, 1e-300)
    best = np.inf
    # the edges' endpoints against a-b
    for qx, qy in ((px, py), (px + sx, py + sy)):
        t = np.clip(((qx - ax) * rx + (qy - ay) * ry) / rr, 0.0, 1.0)
        dx, dy = qx - ax - t * rx, qy - ay - t * ry
        best = min(best, float(np.min(dx * dx + dy * dy)))
    # a and b against the edges
    ss = np.maximum(sx * sx + sy * sy, 1e-300)
    for qx, qy in ((ax, ay), (ax + rx, ay + ry)):
        t = np.clip(((qx - px) * sx + (qy - py) * sy) / ss, 0.0, 1.0)
        dx, dy = qx - px - t * sx, qy - py - t * sy
        best = min(best, float(np.min(dx * dx + dy * dy)))
    return math.sqrt(best)


def signed_distance(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Signed distance ``(n,)`` (m) from points ``(n, 2)`` to the boundary of ``poly``; negative inside."""
    p = np.atleast_2d(np.asarray(points, dtype=float))
    a = poly[None, :, :]
    b = np.roll(poly, -1, axis=0)[None, :, :]
    d = point_segment_distance(p[:, None, :], a, b).min(axis=1)
    return np.where(point_in_polygon(p, poly), -d, d)


def inflate_convex(poly: np.ndarray, radius: float, max_arc_deg: float = 30.0) -> np.ndarray:
    """Conservative Minkowski sum of a convex CCW polygon and a disk: a polygon ``(k, 2)`` containing it.

    Each corner's arc is replaced by the polygon circumscribed about it (segments of at most ``max_arc_deg``).
    """
    return _offset_nodes(poly, radius, max_arc_deg)[0]


def triangulate(poly: np.ndarray) -> list[np.ndarray]:
    """Ear-clipping triangulation of a simple CCW polygon: list of ``(3, 2)`` triangles."""
    idx = list(range(len(poly)))
    tris: list[np.ndarray] = []
    guard = 0
    while len(idx) > 3 and guard < 10 * len(poly) ** 2:
        guard += 1
        n = len(idx)
        found = False
        for k in range(n):
            i0, i1, i2 = idx[(k - 1) % n], idx[k], idx[(k + 1) % n]
            a, b, c = poly[i0], poly[i1], poly[i2]
            cr = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
            if cr <= 1e-14:
                continue
            tri = np.array([a, b, c])
            others = [j for j in idx if j not in (i0, i1, i2)]
            if others and np.any(_in_triangle(poly[others], tri)):
                continue
            tris.append(tri)
            idx.pop(k)
            found = True
            break
        if not found:  # degenerate (collinear) remainder: drop a vertex
            idx.pop(0)
    if len(idx) == 3:
        tris.append(poly[idx].copy())
    return tris


def _in_triangle(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    a, b, c = tri

    def side(u, v):
        return (v[0] - u[0]) * (p[:, 1] - u[1]) - (v[1] - u[1]) * (p[:, 0] - u[0])

    return (side(a, b) >= 0) & (side(b, c) >= 0) & (side(c, a) >= 0)


def inflated_parts(poly: np.ndarray, radius: float, max_arc_deg: float = 30.0) -> list[np.ndarray]:
    """The footprint inflated by ``radius`` as a union of convex polygons (exact for concave footprints too:
    the union of the inflated triangles of a triangulation is the inflated polygon). For drawing."""
    if is_convex(poly):
        return [inflate_convex(poly, radius, max_arc_deg)]
    return [inflate_convex(t, radius, max_arc_deg) for t in triangulate(poly)]


def _offset_nodes(poly: np.ndarray, radius: float, max_arc_deg: float):
    """Vertices of the polygon circumscribed about the rounded offset at each convex corner of ``poly``.

    Returns arrays (nodes, d_in, d_out, normal), each ``(k, 2)``: node positions, the unit directions of the
    two boundary pieces meeting at each node (incoming, outgoing, CCW travel) and the outward bisector.
    """
    return offset_nodes_many(poly, np.array([0, len(poly)]), radius, max_arc_deg)[:4]


def offset_nodes_many(verts: np.ndarray, starts: np.ndarray, radius: float, max_arc_deg: float):
    """:func:`_offset_nodes` for many CCW polygons stored back to back (polygon k is
    ``verts[starts[k]:starts[k+1]]``). Also returns the owner polygon of each node."""
    npoly = len(starts) - 1
    counts = np.diff(starts)
    owner = np.repeat(np.arange(npoly), counts)
    idx = np.arange(len(verts))
    first = starts[owner]
    prev = np.where(idx == first, first + counts[owner] - 1, idx - 1)
    nxt = np.where(idx == first + counts[owner] - 1, first, idx + 1)
    e_in = verts - verts[prev]
    e_out = verts[nxt] - verts
    e_in = e_in / np.linalg.norm(e_in, axis=1, keepdims=True)
    e_out = e_out / np.linalg.norm(e_out, axis=1, keepdims=True)
    cr = e_in[:, 0] * e_out[:, 1] - e_in[:, 1] * e_out[:, 0]
    theta = np.arctan2(cr, np.sum(e_in * e_out, axis=1))
    convex = theta > 1e-9
    max_arc = math.radians(max_arc_deg)
    k = np.where(convex, np.maximum(1, np.ceil(theta / max_arc - 1e-9)), 0).astype(np.int64)
    vi = np.repeat(idx, k)
    kk = k[vi]
    j = np.arange(len(vi)) - np.repeat(np.cumsum(k) - k, k)
    th = theta[vi]
    a0 = np.arctan2(-e_in[vi, 0], e_in[vi, 1])
    rr = radius / np.cos(th / (2 * kk))
    a = a0 + (j + 0.5) * th / kk
    aj = a0 + j * th / kk
    aj1 = a0 + (j + 1) * th / kk
    nrm = np.column_stack([np.cos(a), np.sin(a)])
    nodes = verts[vi] + rr[:, None] * nrm
    din = np.column_stack([-np.sin(aj), np.cos(aj)])
    dout = np.column_stack([-np.sin(aj1), np.cos(aj1)])
    return nodes, din, dout, nrm, owner[vi]


# ----------------------------------------------------------------------------------------------------------
# The obstacle map with its spatial index


class ObstacleMap:
    """Obstacle footprints plus a uniform-grid spatial index over their edges and bounding boxes.

    Queries ("what is within r of this point", "is this segment at least r from every footprint") touch only
    the grid cells involved, so their cost does not grow with the total number of obstacles.

    Attributes: ``polys`` (list of CCW ``(n_i, 2)`` footprints, same order as the input obstacles),
    ``bbox`` ``(N, 4)`` (xmin, ymin, xmax, ymax), ``edge_a``/``edge_b`` ``(E, 2)`` all footprint edges,
    ``edge_owner`` ``(E,)`` obstacle index of each edge, ``cell`` (grid cell size, m).
    """

    def __init__(self, obstacles: Sequence[Obstacle | np.ndarray], cell_size: float | None = None) -> None:
        polys = [np.asarray(o, dtype=float) if isinstance(o, np.ndarray) else footprint(o) for o in obstacles]
        self.obstacles = tuple(obstacles)
        self.polys: list[np.ndarray] = polys
        self.n = len(polys)
        self._graph_cache: dict = {}
        self._raster_cache: dict = {}
        self._blocks: dict = {}
        self._near_cache: dict = {}
        self._group_cache: dict = {}
        self._cell_obs_start_py: list[int] | None = None
        if self.n == 0:
            self.bbox = np.zeros((0, 4))
            self.edge_a = self.edge_b = np.zeros((0, 2))
            self.edge_owner = np.zeros(0, dtype=np.int64)
            self.x0 = self.y0 = 0.0
            self.cell = 1.0
            self.nx = self.ny = 1
            self._cell_edges_start = np.zeros(2, dtype=np.int64)
            self._cell_edges = np.zeros(0, dtype=np.int64)
            self._cell_obs_start = np.zeros(2, dtype=np.int64)
            self._cell_obs = np.zeros(0, dtype=np.int64)
            return
        self.bbox = np.array([[p[:, 0].min(), p[:, 1].min(), p[:, 0].max(), p[:, 1].max()] for p in polys])
        self.edge_a = np.concatenate(polys)
        self.edge_b = np.concatenate([np.roll(p, -1, axis=0) for p in polys])
        self.edge_owner = np.concatenate([np.full(len(p), i) for i, p in enumerate(polys)])
        self._edge_start = np.concatenate([[0], np.cumsum([len(p) for p in polys])]).astype(np.int64)
        lo = self.bbox[:, :2].min(axis=0)
        hi = self.bbox[:, 2:].max(axis=0)
        ext = float(max(hi[0] - lo[0], hi[1] - lo[1]))
        cs = cell_size if cell_size is not None else 1.0
        cs = max(cs, ext / 400.0)  # at most ~400 x 400 cells
        self.cell = cs
        self.x0, self.y0 = float(lo[0]) - cs, float(lo[1]) - cs
        self.nx = int(math.ceil((hi[0] - self.x0) / cs)) + 2
        self.ny = int(math.ceil((hi[1] - self.y0) / cs)) + 2
        ebox = np.column_stack(
            [
                np.minimum(self.edge_a, self.edge_b),
                np.maximum(self.edge_a, self.edge_b),
            ]
        )
        self._cell_edges_start, self._cell_edges = self._bucket(ebox)
        self._cell_obs_start, self._cell_obs = self._bucket(self.bbox)

    # -- index construction / lookup ------------------------------------------------------------------
    def _cell_range(self, xmin, ymin, xmax, ymax):
        i0 = np.clip(np.floor((xmin - self.x0) / self.cell).astype(np.int64), 0, self.nx - 1)
        i1 = np.clip(np.floor((xmax - self.x0) / self.cell).astype(np.int64), 0, self.nx - 1)
        j0 = np.clip(np.floor((ymin - self.y0) / self.cell).astype(np.int64), 0, self.ny - 1)
        j1 = np.clip(np.floor((ymax - self.y0) / self.cell).astype(np.int64), 0, self.ny - 1)
        return i0, j0, i1, j1

    def _bucket(self, boxes: np.ndarray):
        """CSR lists: for each grid cell, the indices of the boxes ``(k, 4)`` overlapping it."""
        i0, j0, i1, j1 = self._cell_range(boxes[:, 0], boxes[:, 1], boxes[:, 2], boxes[:, 3])
        wi, wj = i1 - i0 + 1, j1 - j0 + 1
        cnt = wi * wj
        item = np.repeat(np.arange(len(boxes)), cnt)
        loc = np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        cells = (i0[item] + loc // wj[item]) * self.ny + (j0[item] + loc % wj[item])
        order = np.argsort(cells, kind="stable")
        counts = np.bincount(cells, minlength=self.nx * self.ny)
        start = np.concatenate([[0], np.cumsum(counts)])
        return start, item[order]

    def _gather(self, cells: np.ndarray, start: np.ndarray, items: np.ndarray) -> np.ndarray:
        s = start[cells]
        e = start[cells + 1]
        cnt = e - s
        tot = int(cnt.sum())
        if tot == 0:
            return np.zeros(0, dtype=np.int64)
        offs = np.repeat(s - np.concatenate([[0], np.cumsum(cnt)[:-1]]), cnt)
        return items[np.arange(tot) + offs]

    def _cells_box(self, xmin, ymin, xmax, ymax) -> np.ndarray:
        i0, j0, i1, j1 = self._cell_range(xmin, ymin, xmax, ymax)
        ii, jj = np.meshgrid(np.arange(i0, i1 + 1), np.arange(j0, j1 + 1), indexing="ij")
        return (ii * self.ny + jj).ravel()

    # -- queries --------------------------------------------------------------------------------------
    def near(self, xy: Sequence[float], r: float) -> np.ndarray:
        """Indices of obstacles whose bounding box comes within ``r`` of point ``xy`` (sorted, unique)."""
        if self.n == 0:
            return np.zeros(0, dtype=np.int64)
        x, y = float(xy[0]), float(xy[1])
        ids, b = self._cell_candidates(x - r, y - r, x + r, y + r)
        if len(ids) == 0:
            return ids
        dx = np.maximum(np.maximum(b[:, 0] - x, x - b[:, 2]), 0.0)
        dy = np.maximum(np.maximum(b[:, 1] - y, y - b[:, 3]), 0.0)
        return ids[dx * dx + dy * dy <= r * r]

    def _cell_candidates(self, xmin: float, ymin: float, xmax: float, ymax: float):
        """(sorted unique ids, their bboxes) of the obstacles listed in the grid cells of a box. Cached per
        cell range: a walker querying around itself every tick stays in the same cells for many ticks."""
        cs, x0, y0, nx1, ny1 = self.cell, self.x0, self.y0, self.nx - 1, self.ny - 1
        # as _cell_range, for one box
        i0 = min(max(math.floor((xmin - x0) / cs), 0), nx1)
        i1 = min(max(math.floor((xmax - x0) / cs), 0), nx1)
        j0 = min(max(math.floor((ymin - y0) / cs), 0), ny1)
        j1 = min(max(math.floor((ymax - y0) / cs), 0), ny1)
        key = (i0, i1, j0, j1)
        hit = self._near_cache.get(key)
        if hit is not None:
            return hit
        if self._cell_obs_start_py is None:
            self._cell_obs_start_py = self._cell_obs_start.tolist()
        start, items, ny = self._cell_obs_start_py, self._cell_obs, self.ny
        # a row of cells i, j0..j1 is one contiguous run of the CSR list
        runs = [items[start[i * ny + j0] : start[i * ny + j1 + 1]] for i in range(i0, i1 + 1)]
        ids = np.unique(np.concatenate(runs)).astype(np.int64)
        if len(self._near_cache) > 256:
            self._near_cache.clear()
        hit = self._near_cache[key] = (ids, self.bbox[ids])
        return hit

    def _edge_group(self, ids: np.ndarray):
        """The edges of obstacles ``ids`` back to back, with what distances() needs of them (cached)."""
        key = ids.tobytes()
        g = self._group_cache.get(key)
        if g is not None:
            return g
        es = self._edge_start
        first, last = es[ids], es[ids + 1]
        cnt = last - first
        offs = np.concatenate([[0], np.cumsum(cnt)[:-1]]).astype(np.int64)
        eidx = np.arange(int(cnt.sum())) + np.repeat(first - offs, cnt)
        a, b = self.edge_a[eidx], self.edge_b[eidx]
        ab = b - a
        den = np.maximum((ab * ab).sum(axis=1), 1e-300)
        ay, by = a[:, 1].copy(), b[:, 1].copy()
        bay = by - ay
        bay[bay == 0.0] = 1.0  # horizontal edges never cross a scan line (their xint is not used)
        runs = list(zip(offs.tolist(), (offs + cnt).tolist(), strict=True))
        if len(self._group_cache) > 256:
            self._group_cache.clear()
        g = self._group_cache[key] = (a, ab, den, offs, runs, a[:, 0].copy(), ay, by, b[:, 0] - a[:, 0], bay)
        return g

    def _obs_index(self):
        return self._cell_obs_start, self._cell_obs

    def distances(self, xy: Sequence[float], r: float):
        """Signed surface distance to each obstacle near ``xy``: ``(ids (k,), d (k,), closest (k, 2))``.

        Only obstacles within ``r`` (by bounding box) are returned; ``closest`` is the nearest point of each
        footprint's boundary (the virtual sensor: phi and r come from it).
        """
        ids = self.near(xy, r)
        if len(ids) == 0:
            return ids, np.empty(0), np.empty((0, 2))
        p = np.asarray(xy, dtype=float)
        px, py = float(p[0]), float(p[1])
        a, ab, den, offs, runs, ax, ay, by, bax, bay = self._edge_group(ids)
        t = np.clip(((p - a) * ab).sum(axis=1) / den, 0, 1)
        q = a + t[:, None] * ab
        dd = np.hypot(q[:, 0] - px, q[:, 1] - py)
        # nearest edge of each obstacle (the first on ties, as argmin); even-odd inside test as
        # point_in_polygon
        m = [lo + int(dd[lo:hi].argmin()) for lo, hi in runs]
        cl = q[m]
        dmin = dd[m]
        cross = ((ay > py) != (by > py)) & (px < ax + (py - ay) * bax / bay)
        inside = np.add.reduceat(cross, offs, dtype=np.int64) % 2 == 1
        d = np.where(inside, -dmin, dmin)
        return ids, d, cl

    def clearance(self, points: np.ndarray, max_r: float = 2.0) -> np.ndarray:
        """Signed distance ``(n,)`` from each point ``(n, 2)`` to the nearest footprint, capped at ``max_r``.

        Negative inside an obstacle. Uses the grid, so cost ~ n x (edges near each point).
        """
        p = np.atleast_2d(np.asarray(points, dtype=float))
        n = len(p)
        out = np.full(n, float(max_r))
        if self.n == 0 or n == 0:
            return out
        k = int(math.ceil(max_r / self.cell))
        ci = np.clip(np.floor((p[:, 0] - self.x0) / self.cell).astype(np.int64), 0, self.nx - 1)
        cj = np.clip(np.floor((p[:, 1] - self.y0) / self.cell).astype(np.int64), 0, self.ny - 1)
        offs = np.arange(-k, k + 1)
        oi, oj = np.meshgrid(offs, offs, indexing="ij")
        ii = np.clip(ci[:, None] + oi.ravel()[None, :], 0, self.nx - 1)
        jj = np.clip(cj[:, None] + oj.ravel()[None, :], 0, self.ny - 1)
        cells = (ii * self.ny + jj).ravel()
        owner_pt = np.repeat(np.arange(n), ii.shape[1])
        s = self._cell_edges_start[cells]
        cnt = self._cell_edges_start[cells + 1] - s
        tot = int(cnt.sum())
        if tot:
            offs2 = np.repeat(s - np.concatenate([[0], np.cumsum(cnt)[:-1]]), cnt)
            eids = self._cell_edges[np.arange(tot) + offs2]
            pts = np.repeat(owner_pt, cnt)
            key = np.unique(pts * len(self.edge_a) + eids)
            pts, eids = key // len(self.edge_a), key % len(self.edge_a)
            dd = point_segment_distance(p[pts], self.edge_a[eids], self.edge_b[eids])
            np.minimum.at(out, pts, dd)
        # inside test: obstacles whose bbox contains the point
        s = self._cell_obs_start[ci * self.ny + cj]
        cnt = self._cell_obs_start[ci * self.ny + cj + 1] - s
        tot = int(cnt.sum())
        if tot:
            offs2 = np.repeat(s - np.concatenate([[0], np.cumsum(cnt)[:-1]]), cnt)
            oids = self._cell_obs[np.arange(tot) + offs2]
            pts = np.repeat(np.arange(n), cnt)
            b = self.bbox[oids]
            inb = (
                (p[pts, 0] >= b[:, 0])
                & (p[pts, 0] <= b[:, 2])
                & (p[pts, 1] >= b[:, 1])
                & (p[pts, 1] <= b[:, 3])
            )
            pts, oids = pts[inb], oids[inb]
            inside = np.zeros(n, dtype=bool)
            for o in np.unique(oids):
                sel = pts[oids == o]
                inside[sel[point_in_polygon(p[sel], self.polys[o])]] = True
            out = np.where(inside, -np.abs(out), out)
            # a point inside but far from all edges keeps -max_r, which is the right sign
        return out

    def containing(self, xy: Sequence[float]) -> int:
        """Index of an obstacle whose footprint contains ``xy``, or -1."""
        p = np.asarray(xy, dtype=float)
        for i in self.near(p, 0.0):
            if point_in_polygon(p[None], self.polys[i])[0]:
                return int(i)
        return -1

    def segment_clear(self, a: Sequence[float], b: Sequence[float], r: float) -> bool:
        """True if segment a-b stays at least ``r`` from every footprint edge (exact, via the grid).

        (With both ends outside every footprint this means the segment is at least r from every obstacle.)
        """
        if self.n == 0:
            return True
        return self.segment_min_distance(a, b, r) >= r

    def _block(self, k: int):
        blk = self._blocks.get(k)
        if blk is None:
            offs = np.arange(-k, k + 1)
            oi, oj = np.meshgrid(offs, offs, indexing="ij")
            blk = self._blocks[k] = (oi.ravel(), oj.ravel())
        return blk

    def segment_min_distance(self, a: Sequence[float], b: Sequence[float], r: float) -> float:
        """min(r_cap, distance from segment a-b to the nearest footprint edge), r_cap slightly above ``r``."""
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        cap = r + self.cell
        if self.n == 0:
            return cap
        length = float(np.hypot(*(b - a)))
        # samples every cell; a point within r of the segment is within r + cell/2 of a sample, so the
        # blocks of k cells around the samples' cells hold every edge that can come within r
        m = max(2, int(math.ceil(length / self.cell)) + 1)
        t = np.linspace(0.0, 1.0, m)
        k = int(math.ceil((r + 0.5 * self.cell) / self.cell))
        ci = np.floor((a[0] - self.x0 + t * (b[0] - a[0])) / self.cell).astype(np.int64)
        cj = np.floor((a[1] - self.y0 + t * (b[1] - a[1])) / self.cell).astype(np.int64)
        oi, oj = self._block(k)
        ci2 = np.clip(ci[:, None] + oi[None, :], 0, self.nx - 1)
        cj2 = np.clip(cj[:, None] + oj[None, :], 0, self.ny - 1)
        cells = np.unique((ci2 * self.ny + cj2).ravel())
        eids = self._gather(cells, self._cell_edges_start, self._cell_edges)
        if len(eids) == 0:
            return cap
        return float(min(cap, _seg_edges_min_distance(a, b, self.edge_a[eids], self.edge_b[eids])))

    # -- raster of the inflated map (fast, exact rejection of blocked segments) -------------------------
    def raster(self, r: float):
        """Bool grid of cells lying entirely inside the map inflated by ``r`` (cached per r).

        Returns ``(h, x0, y0, grid (nx, ny))``; cell (i, j) covers [x0 + i h, x0 + (i+1) h) x [...].
        """
        key = round(float(r), 6)
        if key in self._raster_cache:
            return self._raster_cache[key]
        if self.n == 0:
            res = (1.0, 0.0, 0.0, np.zeros((1, 1), dtype=bool))
            self._raster_cache[key] = res
            return res
        lo = self.bbox[:, :2].min(axis=0) - r - 0.5
        hi = self.bbox[:, 2:].max(axis=0) + r + 0.5
        ext = float(max(hi - lo))
        h = max(0.2, ext / 1000.0)
        nx = int(math.ceil((hi[0] - lo[0]) / h)) + 1
        ny = int(math.ceil((hi[1] - lo[1]) / h)) + 1
        grid = np.zeros((nx, ny), dtype=bool)
        thr = r - 0.7072 * h
        if thr > 0:
            bb = self.bbox
            i0 = np.maximum(0, ((bb[:, 0] - thr - lo[0]) / h).astype(np.int64))
            i1 = np.minimum(nx - 1, ((bb[:, 2] + thr - lo[0]) / h).astype(np.int64) + 1)
            j0 = np.maximum(0, ((bb[:, 1] - thr - lo[1]) / h).astype(np.int64))
            j1 = np.minimum(ny - 1, ((bb[:, 3] + thr - lo[1]) / h).astype(np.int64) + 1)
            wi, wj = i1 - i0 + 1, j1 - j0 + 1
            npts = wi * wj
            own = np.repeat(np.arange(self.n), npts)
            loc = np.arange(int(npts.sum())) - np.repeat(np.cumsum(npts) - npts, npts)
            ci = i0[own] + loc // wj[own]
            cj = j0[own] + loc % wj[own]
            px = lo[0] + (ci + 0.5) * h
            py = lo[1] + (cj + 0.5) * h
            ne = np.array([len(p) for p in self.polys])
            es = np.concatenate([[0], np.cumsum(ne)[:-1]])
            m = ne[own]
            pi = np.repeat(np.arange(len(own)), m)
            ei = es[own][pi] + (np.arange(int(m.sum())) - np.repeat(np.cumsum(m) - m, m))
            ax, ay = self.edge_a[ei, 0], self.edge_a[ei, 1]
            bx, by = self.edge_b[ei, 0], self.edge_b[ei, 1]
            qx, qy = px[pi], py[pi]
            abx, aby = bx - ax, by - ay
            t = np.clip(((qx - ax) * abx + (qy - ay) * aby) / np.maximum(abx * abx + aby * aby, 1e-300), 0, 1)
            dx, dy = qx - ax - t * abx, qy - ay - t * aby
            near = np.zeros(len(own), dtype=bool)
            near[pi[dx * dx + dy * dy < thr * thr]] = True
            cond = (ay > qy) != (by > qy)
            with np.errstate(divide="ignore", invalid="ignore"):
                xint = ax + (qy - ay) * abx / aby
            crossing = cond & (qx < xint)
            par = np.bincount(pi[crossing], minlength=len(own)) % 2 == 1
            hit = near | par
            grid[ci[hit], cj[hit]] = True
        res = (h, float(lo[0]), float(lo[1]), grid)
        self._raster_cache[key] = res
        return res

    def segment_hits_raster(self, a: np.ndarray, b: np.ndarray, r: float) -> bool:
        """True if segment a-b certainly passes within ``r`` of a footprint (a cheap, exact rejection)."""
        h, x0, y0, grid = self.raster(r)
        dx, dy = b[0] - a[0], b[1] - a[1]
        m = int(math.hypot(dx, dy) / h) + 2
        t = np.arange(m) * (1.0 / (m - 1))
        i = ((a[0] - x0 + t * dx) * (1.0 / h)).astype(np.int64)
        j = ((a[1] - y0 + t * dy) * (1.0 / h)).astype(np.int64)
        nx, ny = grid.shape
        if i.min() < 0 or j.min() < 0 or i.max() >= nx or j.max() >= ny:
            ok = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
            i, j = i[ok], j[ok]
        return bool(grid[i, j].any())

    def segments_hit_raster(self, a: np.ndarray, bs: np.ndarray, r: float, chunk: int = 16) -> np.ndarray:
        """:meth:`segment_hits_raster` for the segments from ``a`` to each of ``bs`` ``(k, 2)`` at once.

        Returns bool ``(k,)``, the same answers (the same samples). The samples are visited from ``a`` on in
        chunks (each twice the last), a segment dropped at its first hit: a blocked one costs about its free stretch.
        """
        k = len(bs)
        hit = np.zeros(k, dtype=bool)
        if k == 0:
            return hit
        h, x0, y0, grid = self.raster(r)
        nx, ny = grid.shape
        inv = 1.0 / h
        dx = bs[:, 0] - a[0]
        dy = bs[:, 1] - a[1]
        m = (np.hypot(dx, dy) / h).astype(np.int64) + 2
        step = 1.0 / (m - 1)
        ax, ay = a[0] - x0, a[1] - y0
        alive = np.arange(k)
        s = 0
        while len(alive):
            ma = m[alive]
            chunk = min(chunk, int(ma.max()) - s)
            idx = np.minimum(s + np.arange(chunk)[None, :], ma[:, None] - 1)
            t = idx * step[alive, None]
            i = ((ax + t * dx[alive, None]) * inv).astype(np.int64)
            j = ((ay + t * dy[alive, None]) * inv).astype(np.int64)
            ok = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
            hh = (grid[np.where(ok, i, 0), np.where(ok, j, 0)] & ok).any(axis=1)
            hit[alive[hh]] = True
            s += chunk
            alive = alive[~hh & (ma > s)]
            chunk *= 2
        return hit
