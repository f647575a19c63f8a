"""Blender scene -> core :class:`~walker_addon.core.scenario.Scenario`.

Start: the character armature's location and facing (-Y). Goal: the target object's world location.
Obstacles: every object with geometry in the obstacles collection (and its child collections), from its
depsgraph-evaluated mesh in world space, classified as

* a box rotated about z only (8 distinct vertices forming a rectangular prism) -> ``BoxObstacle``;
* a cylinder standing upright (all vertices on one circle in xy, two levels) -> ``CylinderObstacle``;
* anything else -> ``PolygonObstacle`` of its ground footprint: the convex hull when the shape is convex,
  else the outline of the union of its projected triangles (rasterised and traced), so L and U shapes
  keep their notches. Each separate piece of footprint becomes its own polygon.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import bpy
import numpy as np

from ..core import scenario as sc
from . import character_objects as co

GEOMETRY_TYPES = {"MESH", "CURVE", "SURFACE", "META", "FONT"}
MERGE_TOL_M = 1e-4
CIRCLE_TOL = 0.01  # relative radius spread still counted as a circle
FOOTPRINT_CELLS = 160  # raster resolution across the longest side of a footprint


def walker_params(settings) -> sc.WalkerParams:
    return sc.WalkerParams(
        height_m=float(settings.height_m),
        mass_kg=float(settings.mass_kg),
        sex=str(settings.sex),
        speed_mps=float(settings.speed_mps),
        step_length_scale=float(settings.step_length_scale),
        step_height_m=float(settings.step_height_m),
        arm_swing_scale=float(settings.arm_swing_scale),
        torso_lean_deg=float(settings.torso_lean_deg),
    )


def read_scenario(context: bpy.types.Context, arm_obj: bpy.types.Object) -> sc.Scenario:
    """The scenario the scene describes. Raises ``ScenarioError`` (one line) if something is invalid."""
    scene = context.scene
    s = scene.walker
    if s.target is None:
        raise sc.ScenarioError("target", "no target object set (Target & Obstacles panel)")
    loc = arm_obj.matrix_world.translation
    tgt = s.target.matrix_world.translation
    depsgraph = context.evaluated_depsgraph_get()
    obstacles = tuple(read_obstacles(s.obstacles, depsgraph)) if s.obstacles is not None else ()
    doc = {
        "version": sc.SCENARIO_VERSION,
        "walker": _walker_doc(walker_params(s)),
        "start": {"position": [float(loc.x), float(loc.y)], "heading_deg": co.heading_deg_of(arm_obj)},
        "goal": {"position": [float(tgt.x), float(tgt.y)], "tolerance_m": float(s.goal_tolerance_m)},
        "obstacles": [_obstacle_doc(o) for o in obstacles],
        "max_time_s": float(s.max_time_s),
        "fps": int(s.effective_fps(scene)),
        "seed": int(s.seed),
    }
    return sc.parse_scenario(doc)  # the core's validation, so the panel and the CLI agree on what is valid


def _walker_doc(w: sc.WalkerParams) -> dict:
    return {k: getattr(w, k) for k in w.__dataclass_fields__}


def _obstacle_doc(o: sc.Obstacle) -> dict:
    if isinstance(o, sc.BoxObstacle):
        return {"shape": "box", "center": list(o.center), "size": list(o.size), "yaw_deg": o.yaw_deg}
    if isinstance(o, sc.CylinderObstacle):
        return {"shape": "cylinder", "center": list(o.center), "radius": o.radius, "height": o.height}
    return {"shape": "polygon", "points": [list(p) for p in o.points], "height": o.height}


def read_obstacles(collection: bpy.types.Collection, depsgraph) -> Iterable[sc.Obstacle]:
    for obj in sorted(collection.all_objects, key=lambda o: o.name):
        if obj.type not in GEOMETRY_TYPES or obj.get(co.TAG_ROLE) is not None:
            continue
        verts, tris = evaluated_geometry(obj, depsgraph)
        if len(verts) == 0:
            continue
        yield from classify(verts, tris, name=obj.name)


def evaluated_geometry(obj: bpy.types.Object, depsgraph) -> tuple[np.ndarray, np.ndarray]:
    """World-space vertices (n, 3) and triangles (m, 3) of the object after modifiers."""
    ev = obj.evaluated_get(depsgraph)
    mesh = ev.to_mesh()
    try:
        n = len(mesh.vertices)
        co_ = np.empty(n * 3, dtype=np.float64)
        mesh.vertices.foreach_get("co", co_)
        co_ = co_.reshape(n, 3)
        mesh.calc_loop_triangles()
        nt = len(mesh.loop_triangles)
        tris = np.empty(nt * 3, dtype=np.int64)
        mesh.loop_triangles.foreach_get("vertices", tris)
        tris = tris.reshape(nt, 3)
        m = np.array(ev.matrix_world)
    finally:
        ev.to_mesh_clear()
    world = co_ @ m[:3, :3].T + m[:3, 3]
    return world, tris


def classify(verts: np.ndarray, tris: np.ndarray, name: str = "") -> list[sc.Obstacle]:
    """Box, cylinder or footprint polygon(s) for world-space geometry; nothing if it is below the ground."""
    top = float(verts[:, 2].max())
    if top <= 1e-4:
        return []
    uniq = _unique_rows(verts)
    box = _as_box(uniq, top)
    if box is not None:
        return [box]
    cyl = _as_cylinder(uniq, top)
    if cyl is not None:
        return [cyl]
    return [sc.PolygonObstacle(points=tuple(map(tuple, p)), height=top) for p in footprint(verts, tris)]


def _unique_rows(v: np.ndarray) -> np.ndarray:
    key = np.round(v / MERGE_TOL_M).astype(np.int64)
    _, idx = np.unique(key, axis=0, return_index=True)
    return v[np.sort(idx)]


def _levels(z: np.ndarray) -> np.ndarray:
    return np.unique(np.round(z / MERGE_TOL_M))


def _as_box(v: np.ndarray, top: float) -> sc.BoxObstacle | None:
    if len(v) != 8 or len(_levels(v[:, 2])) != 2:
        return None
    lo = v[v[:, 2] < v[:, 2].mean()]
    hi = v[v[:, 2] >= v[:, 2].mean()]
    if len(lo) != 4 or len(hi) != 4:
        return None
    xy = lo[:, :2]
    both = np.r_[np.c_[xy, np.zeros(4)], np.c_[hi[:, :2], np.zeros(4)]]
    if len(_unique_rows(both)) != 4:
        return None  # top and bottom must share the same four corners (no tilt, no taper)
    c = xy.mean(axis=0)
    d = np.linalg.norm(xy - c, axis=1)
    if np.ptp(d) > 1e-3 * max(1.0, d.max()):
        return None  # not a rectangle
    ang = np.arctan2(xy[:, 1] - c[1], xy[:, 0] - c[0])
    ring = xy[np.argsort(ang)]
    e1, e2 = ring[1] - ring[0], ring[2] - ring[1]
    if abs(np.dot(e1, e2)) > 1e-3 * np.linalg.norm(e1) * np.linalg.norm(e2):
        return None
    yaw = math.degrees(math.atan2(e1[1], e1[0]))
    return sc.BoxObstacle(
        center=(float(c[0]), float(c[1])),
        size=(float(np.linalg.norm(e1)), float(np.linalg.norm(e2)), top),
        yaw_deg=yaw,
    )


def _as_cylinder(v: np.ndarray, top: float) -> sc.CylinderObstacle | None:
    xy = _unique_rows(np.c_[v[:, :2], np.zeros(len(v))])[:, :2]
    if len(xy) < 8:
        return None
    # Caps may have a centre vertex (triangle fans): drop points at the centre.
    c = (xy.min(axis=0) + xy.max(axis=0)) / 2
    r = np.linalg.norm(xy - c, axis=1)
    rim = r > 1e-6 + 0.05 * r.max()
    if rim.sum() < 8 or (~rim).sum() > 1:
        return None
    rr = r[rim]
    if np.ptp(rr) > CIRCLE_TOL * rr.max():
        return None
    ang = np.sort(np.arctan2(xy[rim, 1] - c[1], xy[rim, 0] - c[0]))
    gaps = np.diff(np.r_[ang, ang[0] + 2 * math.pi])
    if gaps.max() > math.radians(60):
        return None  # points on an arc, not around a circle
    return sc.CylinderObstacle(center=(float(c[0]), float(c[1])), radius=float(rr.max()), height=top)


# ----------------------------------------------------------------------------------------------------------
# Footprints


def convex_hull(p: np.ndarray) -> np.ndarray:
    """Counter-clockwise hull of (n, 2) points (monotone chain)."""
    pts = sorted(set(map(tuple, np.round(p, 9))))
    if len(pts) < 3:
        return np.array(pts)

    def cross(o, a, b) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for q in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], q) <= 0:
            lower.pop()
        lower.append(q)
    upper: list = []
    for q in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], q) <= 0:
            upper.pop()
        upper.append(q)
    return np.array(lower[:-1] + upper[:-1])


def polygon_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def footprint(verts: np.ndarray, tris: np.ndarray) -> list[np.ndarray]:
    """Ground footprint polygons (each (k, 2), counter-clockwise) of world-space geometry."""
    xy = verts[:, :2]
    hull = convex_hull(xy)
    if len(hull) < 3 or abs(polygon_area(hull)) < 1e-8:
        return []
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    cell = float(max(hi - lo)) / FOOTPRINT_CELLS
    grid = _rasterise(xy, tris, lo - cell, cell, int(np.ceil((hi - lo).max() / cell)) + 3)
    filled = float(grid.sum()) * cell * cell
    if len(tris) == 0 or filled >= 0.97 * abs(polygon_area(hull)):
        return [hull]
    outlines = _trace(grid)
    out = []
    for loop in outlines:
        pts = lo - cell + loop * cell
        pts = _simplify(pts, 0.75 * cell)
        if len(pts) >= 3 and abs(polygon_area(pts)) > 4 * cell * cell:
            out.append(pts)
    return out or [hull]


def _rasterise(xy: np.ndarray, tris: np.ndarray, origin: np.ndarray, cell: float, n: int) -> np.ndarray:
    """Cells (n, n) bool whose centres lie in any projected triangle (or on its edges)."""
    grid = np.zeros((n, n), dtype=bool)
    for t in tris:
        a, b, c = xy[t[0]], xy[t[1]], xy[t[2]]
        den = (b[1] - c[1]) * (a[0] - c[0]) + (c[0] - b[0]) * (a[1] - c[1])
        if abs(den) < 1e-12:
            continue  # vertical face: no area seen from above
        tmin = np.floor((np.minimum(np.minimum(a, b), c) - origin) / cell).astype(int)
        tmax = np.ceil((np.maximum(np.maximum(a, b), c) - origin) / cell).astype(int)
        tmin, tmax = np.clip(tmin, 0, n - 1), np.clip(tmax, 0, n - 1)
        ix = np.arange(tmin[0], tmax[0] + 1)
        iy = np.arange(tmin[1], tmax[1] + 1)
        px = origin[0] + (ix[:, None] + 0.5) * cell
        py = origin[1] + (iy[None, :] + 0.5) * cell
        l1 = ((b[1] - c[1]) * (px - c[0]) + (c[0] - b[0]) * (py - c[1])) / den
        l2 = ((c[1] - a[1]) * (px - c[0]) + (a[0] - c[0]) * (py - c[1])) / den
        l3 = 1 - l1 - l2
        eps = -1e-9
        inside = (l1 >= eps) & (l2 >= eps) & (l3 >= eps)
        grid[tmin[0] : tmax[0] + 1, tmin[1] : tmax[1] + 1] |= inside
    return grid


def _trace(grid: np.ndarray) -> list[np.ndarray]:
    """Outer boundaries (counter-clockwise, grid-corner coordinates) of the filled regions; holes dropped."""
    n0, n1 = grid.shape
    g = np.zeros((n0 + 2, n1 + 2), dtype=bool)
    g[1:-1, 1:-1] = grid
    edges: dict[tuple[int, int], list[tuple[int, int]]] = {}

    def add(a: tuple[int, int], b: tuple[int, int]) -> None:
        edges.setdefault(a, []).append(b)

    for i, j in zip(*np.nonzero(g), strict=True):
        x, y = i - 1, j - 1  # corner coordinates of the cell in the original grid
        if not g[i, j - 1]:
            add((x, y), (x + 1, y))  # bottom edge, left to right (CCW around the cell)
        if not g[i + 1, j]:
            add((x + 1, y), (x + 1, y + 1))
        if not g[i, j + 1]:
            add((x + 1, y + 1), (x, y + 1))
        if not g[i - 1, j]:
            add((x, y + 1), (x, y))
    loops = []
    while edges:
        start = next(iter(edges))
        loop = [start]
        cur, prev_dir = start, None
        while True:
            outs = edges[cur]
            if len(outs) > 1 and prev_dir is not None:
                # at a pinch (two cells touching at a corner) turn left, keeping regions apart
                outs.sort(key=lambda q: -_turn(prev_dir, (q[0] - cur[0], q[1] - cur[1])))
            nxt = outs.pop(0)
            if not outs:
                del edges[cur]
            prev_dir = (nxt[0] - cur[0], nxt[1] - cur[1])
            cur = nxt
            if cur == start:
                break
            loop.append(cur)
        pts = np.array(loop, dtype=float)
        if polygon_area(pts) > 0:  # counter-clockwise = outer boundary; clockwise loops are holes
            loops.append(pts)
    return loops


def _turn(d1: tuple[int, int], d2: tuple[int, int]) -> int:
    return d1[0] * d2[1] - d1[1] * d2[0]


def _simplify(p: np.ndarray, tol: float) -> np.ndarray:
    """Douglas-Peucker on a closed polygon."""
    if len(p) < 4:
        return p
    # split at the two farthest-apart points and simplify each chain
    i0 = 0
    i1 = int(np.argmax(np.linalg.norm(p - p[0], axis=1)))
    a = _dp(np.r_[p[i0 : i1 + 1]], tol)
    b = _dp(np.r_[p[i1:], p[:1]], tol)
    return np.r_[a[:-1], b[:-1]]


def _dp(p: np.ndarray, tol: float) -> np.ndarray:
    if len(p) < 3:
        return p
    a, b = p[0], p[-1]
    d = b - a
    L = float(np.hypot(*d))
    if L < 1e-12:
        dist = np.linalg.norm(p - a, axis=1)
    else:
        dist = np.abs(d[0] * (p[:, 1] - a[1]) - d[1] * (p[:, 0] - a[0])) / L
    k = int(np.argmax(dist))
    if dist[k] <= tol:
        return np.array([a, b])
    return np.r_[_dp(p[: k + 1], tol)[:-1], _dp(p[k:], tol)]
