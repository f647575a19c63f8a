"""Tests of the navigation layer (walker_addon.core.planner): geometry, global planner, reactive layer."""

from __future__ import annotations

import heapq
import math
import time

import numpy as np
import pytest

from walker_addon.core.planner import (
    Navigator,
    ObstacleMap,
    WalkerLimits,
    bearing_range,
    footprint,
    inflate_convex,
    inflated_parts,
    plan_route,
    point_in_polygon,
    signed_distance,
    walker_to_world,
    world_to_walker,
)
from walker_addon.core.planner.geometry import segment_segment_distance
from walker_addon.core.planner.suite import make_suite, run_suite
from walker_addon.core.scenario import BoxObstacle, CylinderObstacle, PolygonObstacle, parse_scenario

RNG = np.random.default_rng(1234)


def brute_clearance(points: np.ndarray, polys: list[np.ndarray]) -> np.ndarray:
    """Signed distance to the nearest footprint, by brute force over every polygon."""
    if not polys:
        return np.full(len(points), np.inf)
    return np.min([signed_distance(points, p) for p in polys], axis=0)


def dense(path: np.ndarray, step: float = 0.02) -> np.ndarray:
    out = [path[0:1]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(1, int(math.ceil(np.hypot(*(b - a)) / step)))
        t = (np.arange(1, n + 1) / n)[:, None]
        out.append(a + t * (b - a))
    return np.vstack(out)


def length(p: np.ndarray) -> float:
    return float(np.hypot(*(np.diff(p, axis=0).T)).sum())


# ---------------------------------------------------------------------------------------------------------
# frames


def test_frames_round_trip_and_convention():
    pts = RNG.uniform(-10, 10, (50, 2))
    for _ in range(10):
        w = RNG.uniform(-5, 5, 2)
        h = RNG.uniform(-7, 7)
        np.testing.assert_allclose(world_to_walker(walker_to_world(pts, w, h), w, h), pts, atol=1e-12)
        np.testing.assert_allclose(walker_to_world(world_to_walker(pts, w, h), w, h), pts, atol=1e-12)
    # walker at (1, 2) facing +y: (1, 3) is straight ahead, (0, 2) is on its left, (2, 2) on its right
    q = world_to_walker(np.array([[1.0, 3.0], [0.0, 2.0], [2.0, 2.0]]), (1.0, 2.0), math.pi / 2)
    np.testing.assert_allclose(q, [[1, 0], [0, 1], [0, -1]], atol=1e-12)
    phi, r = bearing_range(np.array([[0.0, 2.0], [1.0, 0.0]]), (1.0, 2.0), math.pi / 2)
    np.testing.assert_allclose(np.abs(phi), [math.pi / 2, math.pi], atol=1e-12)
    np.testing.assert_allclose(r, [1.0, 2.0])


# ---------------------------------------------------------------------------------------------------------
# footprints, distances, inflation


def test_box_and_cylinder_footprints():
    box = footprint(BoxObstacle((1.0, 2.0), (4.0, 2.0, 1.0), 90.0))
    np.testing.assert_allclose(box.min(axis=0), [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(box.max(axis=0), [2.0, 4.0], atol=1e-12)
    cyl = footprint(CylinderObstacle((0.0, 0.0), 0.5))
    ang = np.linspace(0, 2 * math.pi, 400)
    circle = 0.4999 * np.column_stack([np.cos(ang), np.sin(ang)])
    assert point_in_polygon(circle, cyl).all()  # circumscribed: conservative
    assert np.hypot(*cyl.T).max() < 0.5 / math.cos(math.pi / 16) + 1e-12
    concave = footprint(PolygonObstacle(((0, 0), (0, 2), (2, 2), (2, 0), (1, 1))))  # clockwise input
    assert concave.shape == (5, 2)
    assert point_in_polygon(np.array([[1.0, 1.5]]), concave)[0]
    assert not point_in_polygon(np.array([[1.0, 0.5]]), concave)[0]  # in the notch


def test_signed_distance_to_surfaces():
    sq = footprint(BoxObstacle((0.0, 0.0), (2.0, 2.0, 1.0)))
    d = signed_distance(np.array([[3.0, 0.0], [0.0, 0.0], [2.0, 2.0], [0.5, 0.0], [1.0, 0.3]]), sq)
    np.testing.assert_allclose(d, [2.0, -1.0, math.sqrt(2.0), -0.5, 0.0], atol=1e-12)
    # a cylinder's distance is measured to its surface, not its centre
    omap = ObstacleMap([CylinderObstacle((5.0, 0.0), 1.0)])
    ids, dist, closest = omap.distances((2.0, 0.0), 3.0)
    assert list(ids) == [0]
    assert abs(dist[0] - 2.0) < 0.025
    assert abs(closest[0][0] - 4.0) < 0.025


def test_map_clearance_matches_brute_force_and_index_is_complete():
    obs = [
        BoxObstacle(
            tuple(RNG.uniform(-8, 8, 2)), (RNG.uniform(0.2, 5), RNG.uniform(0.2, 2), 1), RNG.uniform(0, 180)
        )
        for _ in range(25)
    ] + [CylinderObstacle(tuple(RNG.uniform(-8, 8, 2)), RNG.uniform(0.2, 1.0)) for _ in range(15)]
    obs.append(PolygonObstacle(((0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3))))  # a U
    omap = ObstacleMap(obs, cell_size=1.0)
    pts = RNG.uniform(-10, 10, (3000, 2))
    ref = brute_clearance(pts, omap.polys)
    got = omap.clearance(pts, max_r=1.0)
    outside = ref > 0
    np.testing.assert_allclose(got[outside], np.minimum(ref[outside], 1.0), atol=1e-9)
    assert (got[~outside] <= 0).all()  # inside (overlapping obstacles: the depth is not defined)
    for p in pts[:200]:
        near = set(omap.near(p, 1.5).tolist())
        truly = {i for i, poly in enumerate(omap.polys) if signed_distance(p[None], poly)[0] <= 1.5}
        assert truly <= near
    # segment queries agree with brute force
    for _ in range(300):
        a, b = RNG.uniform(-10, 10, (2, 2))
        r = 0.4
        brute = min(
            float(segment_segment_distance(a, b, poly, np.roll(poly, -1, axis=0)).min())
            for poly in omap.polys
        )
        assert omap.segment_clear(a, b, r) == (brute >= r)


def test_inflation_convex_and_concave():
    r = 0.4
    box = footprint(BoxObstacle((0.0, 0.0), (2.0, 1.0, 1.0), 30.0))
    inf = inflate_convex(box, r)
    pts = RNG.uniform(-3, 3, (4000, 2))
    sd = signed_distance(pts, box)
    inside = point_in_polygon(pts, inf)
    assert inside[sd < r - 1e-9].all()  # contains the Minkowski sum
    assert not inside[sd > r / math.cos(math.radians(15)) + 1e-9].any()  # and is tight
    u = footprint(PolygonObstacle(((0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3))))
    parts = inflated_parts(u, r)
    pts = RNG.uniform(-1, 4, (4000, 2))
    sd = signed_distance(pts, u)
    covered = np.zeros(len(pts), dtype=bool)
    for part in parts:
        covered |= point_in_polygon(pts, part)
    assert covered[sd < r - 1e-9].all()
    assert not covered[sd > r * 1.04].any()


# ---------------------------------------------------------------------------------------------------------
# the global planner


def _reference_shortest(start, goal, polys, r) -> float:
    """Independent brute force: full visibility graph over nodes every 5 deg on the r-offset of every
    vertex, exact segment-edge distances, Dijkstra."""
    nodes = [np.asarray(start, float), np.asarray(goal, float)]
    step = 11.25
    rr = r * 1.0005 / math.cos(math.radians(step / 2))
    for poly in polys:
        for i, v in enumerate(poly):
            e_in, e_out = v - poly[i - 1], poly[(i + 1) % len(poly)] - v
            a0 = math.degrees(math.atan2(-e_in[0], e_in[1]))  # outward normal of the incoming edge
            turn = math.degrees(
                math.atan2(e_in[0] * e_out[1] - e_in[1] * e_out[0], float(np.dot(e_in, e_out)))
            )
            if turn <= 0:
                continue  # reflex vertex: shortest paths never bend there
            for a in np.radians(a0 + np.arange(0.0, turn + step, step)):
                nodes.append(v + rr * np.array([math.cos(a), math.sin(a)]))
    P = np.array(nodes)
    P = P[(brute_clearance(P, polys) >= r) | (np.arange(len(P)) < 2)]
    ea = np.concatenate(polys)
    eb = np.concatenate([np.roll(p, -1, axis=0) for p in polys])
    n = len(P)
    iu, ju = np.triu_indices(n, 1)
    vis = np.ones(len(iu), dtype=bool)
    for k in range(0, len(iu), 20000):
        sl = slice(k, k + 20000)
        d = segment_segment_distance(
            P[iu[sl], None, :], P[ju[sl], None, :], ea[None, :, :], eb[None, :, :]
        ).min(axis=1)
        vis[sl] = d >= r - 1e-9
    adj: list[list[tuple[int, float]]] = [[] for _ in range(n)]
    for i, j in zip(iu[vis].tolist(), ju[vis].tolist(), strict=True):
        w = float(np.hypot(*(P[i] - P[j])))
        adj[i].append((j, w))
        adj[j].append((i, w))
    dist = [math.inf] * n
    dist[0] = 0.0
    heap = [(0.0, 0)]
    while heap:
        d0, u = heapq.heappop(heap)
        if u == 1:
            return d0
        if d0 > dist[u]:
            continue
        for v, w in adj[u]:
            if d0 + w < dist[v]:
                dist[v] = d0 + w
                heapq.heappush(heap, (d0 + w, v))
    return math.inf


def _random_scene(rng, n):
    obs = []
    while len(obs) < n:
        c = (float(rng.uniform(1.5, 8.5)), float(rng.uniform(-3, 3)))
        if rng.random() < 0.5:
            obs.append(CylinderObstacle(c, float(rng.uniform(0.2, 0.6))))
        else:
            obs.append(BoxObstacle(c, (float(rng.uniform(0.3, 1.5)), float(rng.uniform(0.3, 1.5)), 1.0),
                                   float(rng.uniform(0, 180))))  # fmt: skip
    return obs


@pytest.mark.parametrize("seed", range(4))
def test_planned_path_is_collision_free_and_near_shortest(seed):
    rng = np.random.default_rng(seed)
    obs = _random_scene(rng, int(rng.integers(6, 12)))
    omap = ObstacleMap(obs)
    start, goal = (0.0, 0.0), (10.0, float(rng.uniform(-2, 2)))
    if brute_clearance(np.array([start, goal]), omap.polys).min() < 0.45:
        pytest.skip("start or goal inside the margin for this seed")
    r = 0.4
    res = plan_route(start, 0.0, goal, [], omap, r)
    ref = _reference_shortest(start, goal, omap.polys, r)
    if not math.isfinite(ref):
        assert not res.ok
        return
    assert res.ok, res.message
    np.testing.assert_allclose(res.path[0], start)
    assert np.hypot(*(res.path[-1] - np.array(goal))) < 1e-9
    assert np.hypot(*np.diff(res.path, axis=0).T).max() <= 0.15 + 1e-9
    cl = brute_clearance(dense(res.path), omap.polys)
    assert cl.min() >= r - 1e-6  # the smoothed path stays off the inflated map
    assert res.length_m <= 1.15 * ref
    assert length(res.corners) >= ref * 0.995  # not shorter than the true shortest: nothing was cut


def test_walls_u_trap_and_close_obstacles():
    r = 0.4
    cases = [
        ([BoxObstacle((4.0, 0.3), (0.3, 6.0, 1.0))], (8.0, 0.0)),  # a 6 m wall
        (  # a U open towards the walker, goal behind it
            [
                BoxObstacle((4.5, 0.0), (0.25, 3.25, 1.0)),
                BoxObstacle((3.5, 1.5), (2.0, 0.25, 1.0)),
                BoxObstacle((3.5, -1.5), (2.0, 0.25, 1.0)),
            ],
            (8.0, 0.0),
        ),
        (
            [
                PolygonObstacle(
                    ((2, -2), (5, -2), (5, 2), (2, 2), (2, 1.6), (4.6, 1.6), (4.6, -1.6), (2, -1.6))
                )
            ],
            (8.0, 0.0),
        ),  # fmt: skip
        ([CylinderObstacle((0.9, 0.0), 0.4)], (6.0, 0.0)),  # 0.5 m from the start (inside the margin+extra)
        ([CylinderObstacle((6.9, 0.0), 0.4)], (6.0, 0.0)),  # 0.5 m from the goal
    ]
    for obs, goal in cases:
        omap = ObstacleMap(obs)
        res = plan_route((0.0, 0.0), 0.0, goal, [], omap, r)
        assert res.ok, res.message
        cl = brute_clearance(dense(res.path), omap.polys)
        c_start = brute_clearance(np.zeros((1, 2)), omap.polys)[0]
        assert cl.min() >= min(r, c_start) - 1e-6
        assert np.hypot(*(res.path[-1] - np.array(goal))) <= 0.5
        ref = _reference_shortest((0.0, 0.0), goal, omap.polys, min(r, c_start) - 1e-3)
        assert res.length_m <= 1.15 * ref


@pytest.mark.parametrize("gap,through", [(1.0, True), (0.7, False)])
def test_gaps_narrower_than_the_inflated_walker_are_closed(gap, through):
    """Two 4 m boxes with a gap on the line: 1.0 m > 2 x 0.4 m is passable, 0.7 m is not."""
    obs = [
        BoxObstacle((4.0, 2.0 + gap / 2), (0.4, 4.0, 1.0)),
        BoxObstacle((4.0, -2.0 - gap / 2), (0.4, 4.0, 1.0)),
    ]
    res = plan_route((0.0, 0.0), 0.0, (8.0, 0.0), [], obs, 0.4)
    assert res.ok
    at_wall = res.path[np.argmin(np.abs(res.path[:, 0] - 4.0))]
    assert (abs(at_wall[1]) < gap / 2) == through
    assert brute_clearance(dense(res.path), ObstacleMap(obs).polys).min() >= 0.4 - 1e-6


def test_start_inside_margin_still_plans():
    omap = ObstacleMap([BoxObstacle((0.0, 0.45), (4.0, 0.5, 1.0))])  # surface 0.2 m from the start
    res = plan_route((0.0, 0.0), 0.0, (0.0, -5.0), [], omap, 0.4)
    assert res.ok, res.message
    cl = brute_clearance(dense(res.path), omap.polys)
    assert cl.min() >= 0.2 - 1e-6
    assert cl[-1] >= 0.4  # it leaves the margin


def test_waypoints_visited_in_order():
    omap = ObstacleMap([BoxObstacle((3.0, 3.0), (1.0, 1.0, 1.0))])
    wps = [(5.0, 0.0), (5.0, 5.0), (0.0, 5.0)]
    res = plan_route((0.0, 0.0), 0.0, (2.0, 2.0) if False else (0.0, 8.0), wps, omap, 0.4, tolerance_m=0.5)
    assert res.ok
    assert res.target_index == sorted(res.target_index)
    for w, i in zip(wps, res.target_index, strict=False):
        assert np.hypot(*(res.path[i] - np.array(w))) < 0.25
    # nearest approach to each waypoint happens in the given order
    d = [np.hypot(*(res.path - np.array(w)).T) for w in wps]
    firsts = [int(np.nonzero(x < 0.3)[0][0]) for x in d]
    assert firsts == sorted(firsts)


def _ring(center, radius, n, size):
    return [
        BoxObstacle((center[0] + radius * math.cos(a), center[1] + radius * math.sin(a)), (size, size, 1.0),
                    math.degrees(a))
        for a in np.linspace(0, 2 * math.pi, n, endpoint=False)
    ]  # fmt: skip


@pytest.mark.parametrize(
    "obs,start,goal,wps,expect",
    [
        (
            [BoxObstacle((6.0, 0.0), (2.0, 2.0, 1.0))],
            (0, 0),
            (6.0, 0.0),
            [],
            "goal (6.00, 0.00) is inside obstacles[0]",
        ),
        (_ring((8.0, 0.0), 2.0, 12, 1.0), (0, 0), (8.0, 0.0), [], "goal (8.00, 0.00) is enclosed"),
        (
            [CylinderObstacle((0.0, 0.1), 0.5)],
            (0, 0),
            (8.0, 0.0),
            [],
            "start (0.00, 0.00) is inside obstacles[0]",
        ),
        (_ring((0.0, 0.0), 1.5, 10, 0.9), (0, 0), (8.0, 0.0), [], "start (0.00, 0.00) is enclosed"),
        (
            _ring((4.0, 4.0), 2.0, 12, 1.0),
            (0, 0),
            (8.0, 0.0),
            [(4.0, 4.0)],
            "waypoint 0 (4.00, 4.00) unreachable",
        ),
        (
            [CylinderObstacle((4.0, 2.0), 0.6)],
            (0, 0),
            (8.0, 0.0),
            [(4.0, 2.0)],
            "waypoint 0 (4.00, 2.00) is inside",
        ),
    ],
)
def test_unreachable_detected_fast(obs, start, goal, wps, expect):
    obs = list(obs) + _random_scene(np.random.default_rng(5), 0)
    t0 = time.perf_counter()
    res = plan_route(start, 0.0, goal, wps, obs, 0.4)
    dt = time.perf_counter() - t0
    assert not res.ok and res.status == "unreachable"
    assert expect in res.message
    assert dt < 1.0
    assert len(res.path) == 0


def test_goal_too_close_to_a_wall_for_its_tolerance():
    wall = [BoxObstacle((5.6, 0.0), (1.0, 4.0, 1.0))]  # face at x = 5.1, the goal 0.1 m from it
    res = plan_route((0, 0), 0.0, (5.0, 0.0), [], wall, 0.4, tolerance_m=0.1)
    assert not res.ok and "too close to obstacles[0]" in res.message
    res = plan_route((0, 0), 0.0, (5.0, 0.0), [], wall, 0.4, tolerance_m=0.5)  # reachable within 0.5 m
    assert res.ok and np.hypot(*(res.path[-1] - [5.0, 0.0])) <= 0.5
    assert brute_clearance(dense(res.path), ObstacleMap(wall).polys).min() >= 0.4 - 1e-6


def test_enclosed_goal_among_many_obstacles_is_fast():
    rng = np.random.default_rng(3)
    obs = [
        CylinderObstacle((float(rng.uniform(-30, 30)), float(rng.uniform(-30, 30))), 0.3) for _ in range(300)
    ]
    obs = [o for o in obs if np.hypot(o.center[0] - 10, o.center[1] - 10) > 3.5 and np.hypot(*o.center) > 1.5]
    obs += _ring((10.0, 10.0), 2.0, 12, 1.0)
    t0 = time.perf_counter()
    res = plan_route((0, 0), 0.0, (10.0, 10.0), [], obs, 0.4)
    assert not res.ok and "enclosed" in res.message
    assert time.perf_counter() - t0 < 1.0


# ---------------------------------------------------------------------------------------------------------
# the reactive layer


def _unicycle_run(
    nav: Navigator, omap: ObstacleMap, pose, lim: WalkerLimits, t_max=40.0, dt=0.05, lag=0.25, arcs=False
):
    x, y, th = pose
    v = w = 0.0
    log = []
    t = 0.0
    while t < t_max:
        cmd = nav.command(t, x, y, th, v)
        log.append((t, v, cmd))
        if cmd.done and v < 1e-3:
            break
        a = max(-lim.accel * 1.1, min(lim.accel * 1.1, (cmd.speed_mps - v) / lag))
        v = min(lim.v_max, max(0.0, v + a * dt))
        w += (cmd.yaw_rate_rps - w) * min(1.0, dt / lag)
        wm = lim.yaw_rate_turn_max if v < 0.05 else min(lim.yaw_rate_walk_max, v / lim.turn_radius_m) * 1.05
        if arcs and v >= 0.05:  # the gait also walks tight arcs slowly
            wm = max(wm, min(lim.yaw_rate_arc_max, v / lim.arc_radius_m) * 1.05)
        w = max(-wm, min(wm, w))
        x += v * math.cos(th) * dt
        y += v * math.sin(th) * dt
        th += w * dt
        t += dt
        if omap.n:
            assert omap.clearance(np.array([[x, y]]), 1.0)[0] >= lim.half_width_m, "collision"
    return log, (x, y, th)


def test_navigator_limits_and_turn_in_place_for_a_goal_behind():
    lim = WalkerLimits()
    omap = ObstacleMap([])
    goal = (-5.0, 0.5)
    res = plan_route((0, 0), 0.0, goal, [], omap, 0.4)
    nav = Navigator(res, goal, 0.5, omap, lim)
    first = nav.command(0.0, 0.0, 0.0, 0.0, 0.0)
    assert (
        first.mode == "turn_in_place"
        and first.speed_mps == 0.0
        and 0 < abs(first.yaw_rate_rps) <= lim.yaw_rate_turn_max
    )
    log, end = _unicycle_run(Navigator(res, goal, 0.5, omap, lim), omap, (0.0, 0.0, 0.0), lim)
    assert log[-1][2].done
    assert np.hypot(end[0] - goal[0], end[1] - goal[1]) <= 0.5
    prev = 0.0
    for k, (_t, v_now, cmd) in enumerate(log):
        assert 0.0 <= cmd.speed_mps <= lim.v_max
        if k:
            assert abs(cmd.speed_mps - prev) <= lim.accel * 0.05 + 1e-9
        prev = cmd.speed_mps
        if cmd.mode == "turn_in_place":
            assert cmd.speed_mps == 0.0 and abs(cmd.yaw_rate_rps) <= lim.yaw_rate_turn_max + 1e-12
        else:
            assert abs(cmd.yaw_rate_rps) <= min(lim.yaw_rate_walk_max, v_now / lim.turn_radius_m) + 1e-9
    # the 180 deg turn took place on the spot (no big arc): the walked path is about the straight distance
    assert sum(1 for _, _, c in log if c.mode == "turn_in_place") > 10


def test_avoidance_commits_to_one_side_and_replans():
    """The plan ignores an obstacle (as if it had just appeared): the sensor finds it, the walker avoids it
    on one side without switching, replans, and reaches the goal without touching it."""
    lim = WalkerLimits()
    empty = ObstacleMap([])
    res = plan_route((0, 0), 0.0, (8.0, 0.0), [], empty, 0.4)
    omap = ObstacleMap([CylinderObstacle((3.5, 0.05), 0.5)])
    nav = Navigator(res, (8.0, 0.0), 0.5, omap, lim, replan_interval_s=0.5)
    log, end = _unicycle_run(nav, omap, (0.0, 0.0, 0.0), lim)
    assert log[-1][2].done
    sides = [c.yaw_rate_rps for _, _, c in log if c.mode == "avoid" and abs(c.yaw_rate_rps) > 1e-6]
    assert nav.n_replans >= 1
    if sides:
        assert all(s > 0 for s in sides) or all(s < 0 for s in sides)


@pytest.mark.parametrize("y_obs", [-0.3, 0.0, 0.05, 0.3])
def test_reactive_avoidance_alone_commits_to_a_side(y_obs):
    """The paper's reactive layer on its own (no replanning): an unplanned obstacle on the line is avoided
    on the easier side, the committed side never flips, and the walker reaches the goal without touching
    it (the collision check is inside the unicycle loop)."""
    lim = WalkerLimits()
    res = plan_route((0, 0), 0.0, (8.0, 0.0), [], ObstacleMap([]), 0.4)
    omap = ObstacleMap([CylinderObstacle((3.5, y_obs), 0.4)])

    class Recording(Navigator):
        def command(self, *a, **k):
            out = super().command(*a, **k)
            sides.append(self.avoid_side)
            poses.append(a[1:3])
            return out

    sides: list[int] = []
    poses: list[tuple[float, float]] = []
    nav = Recording(res, (8.0, 0.0), 0.5, omap, lim, replan=False)
    log, _ = _unicycle_run(nav, omap, (0.0, 0.0, 0.0), lim)
    assert log[-1][2].done
    committed = {s for s in sides if s != 0}
    assert len(committed) == 1, "the obstacle was never sensed, or the side flipped"
    flips = sum(1 for a, b in zip(sides[:-1], sides[1:], strict=True) if a != b)
    assert flips <= 2  # engaged once, released once
    side = committed.pop()
    y_pass = next(p[1] for p in poses if p[0] >= 3.5)
    assert np.sign(y_pass - y_obs) == side  # passed on the committed side
    if abs(y_obs) > 0.1:  # the easier side is away from the obstacle's offset
        assert side == -np.sign(y_obs)


def test_replans_when_off_the_route_or_past_a_missed_waypoint():
    omap = ObstacleMap([BoxObstacle((4.0, 0.0), (0.3, 3.0, 1.0))])
    res = plan_route((0, 0), 0.0, (8.0, 0.0), [], omap, 0.4)
    nav = Navigator(res, (8.0, 0.0), 0.5, omap)
    nav.command(0.0, 0.0, 0.0, 0.0, 0.0)
    nav.command(2.0, 1.0, -3.5, 0.0, 0.5)  # pushed 2 m off the route
    assert nav.n_replans == 1
    assert np.hypot(*(nav.path[0] - [1.0, -3.5])) < 1e-9
    # a waypoint the walker was carried past: the route is re-planned through it
    wp = [(3.0, 2.0)]
    res = plan_route((0, 0), 0.0, (0.0, 4.0), wp, ObstacleMap([]), 0.4)
    nav = Navigator(res, (0.0, 4.0), 0.3, ObstacleMap([]), waypoints=wp)
    i_wp = res.target_index[0]
    k = min(len(res.path) - 1, i_wp + 12)
    far_from_wp = res.path[k]
    for n, q in enumerate(res.path[: k + 1 : 4]):  # walk along the route, missing the waypoint
        if np.hypot(*(q - np.array(wp[0]))) > 0.3:
            nav.command(0.05 * n, float(q[0]), float(q[1]), 0.0, 0.5)
    nav.command(5.0, float(far_from_wp[0]), float(far_from_wp[1]), 0.0, 0.5)
    assert nav.next_wp == 0 and nav.n_replans >= 1
    assert np.min(np.hypot(*(nav.path - np.array(wp[0])).T)) < 0.15  # the new route goes back through it


def test_navigator_cost_uses_only_the_local_index():
    """The per-step work touches only nearby obstacles: a map with 2000 far obstacles gives the same
    commands as the map with only the near ones."""
    near = [CylinderObstacle((3.0, 1.0), 0.5)]
    far = [CylinderObstacle((100.0 + 3 * (i % 40), 100.0 + 3 * (i // 40)), 0.5) for i in range(2000)]
    lim = WalkerLimits()
    cmds = []
    for obs in (near, near + far):
        omap = ObstacleMap(obs)
        res = plan_route((0, 0), 0.0, (7.0, 0.0), [], omap, 0.4)
        nav = Navigator(res, (7.0, 0.0), 0.5, omap, lim)
        log, _ = _unicycle_run(nav, omap, (0.0, 0.0, 0.0), lim, t_max=5.0)
        cmds.append([(c.speed_mps, c.yaw_rate_rps) for _, _, c in log])
    np.testing.assert_allclose(cmds[0], cmds[1], atol=1e-9)


# ---------------------------------------------------------------------------------------------------------
# the closed-loop suite


def _swaying_delayed_walk(
    blend: float, delay_s: float, sway_deg: float = 4.0, t_max: float = 16.0, kick_deg: float = 0.0
):
    """Walk a straight route like the gait does: the heading turns ``delay_s`` after the yaw command and the
    measured (trunk) heading sways with every step; at 4 s the walker may be turned by ``kick_deg`` (a
    push). Returns (max |yaw command|, max |cross-track|) over the second half, once the start transient
    is over."""
    lim = WalkerLimits(v_max=1.3, turn_radius_m=1.5, yaw_rate_walk_max=0.6)
    omap = ObstacleMap([])
    res = plan_route((0, 0), 0.0, (24.0, 0.0), [], omap, 0.45)
    nav = Navigator(res, (24.0, 0.0), 0.5, omap, lim, heading_blend_rate=blend)
    dt = 1.0 / 30.0
    x, y, th, v = 0.0, 0.3, 0.0, 1.3
    nav.v_cmd = v
    queue = [0.0] * int(round(delay_s / dt))
    ws, ys = [], []
    t = 0.0
    while t < t_max:
        if kick_deg and abs(t - 4.0) < 0.5 * dt:
            th += math.radians(kick_deg)
        c = nav.command(t, x, y, th + math.radians(sway_deg) * math.sin(2 * math.pi * 0.9 * t), v)
        queue.append(c.yaw_rate_rps)
        th += queue.pop(0) * dt
        x += v * math.cos(th) * dt
        y += v * math.sin(th) * dt
        t += dt
        ws.append(c.yaw_rate_rps)
        ys.append(y)
    n = len(ws) // 2
    return float(np.abs(ws[n:]).max()), float(np.abs(ys[n:]).max())


def test_steering_heading_filters_the_trunk_sway_and_the_gait_delay():
    """Steering on the commanded heading blended with the measured one: the yaw commands do not follow the
    step-by-step sway of the trunk, and with the gait's half-second delay they do not swing up."""
    w_raw, _ = _swaying_delayed_walk(0.0, 0.0)
    w_blend, y_blend = _swaying_delayed_walk(1.5, 0.0)
    assert w_blend < 0.5 * w_raw and y_blend < 0.02
    w_raw, _ = _swaying_delayed_walk(0.0, 0.45)
    w_blend, y_blend = _swaying_delayed_walk(1.5, 0.45)
    assert w_blend < 0.6 * w_raw and y_blend < 0.15
    # a heading change the navigator did not command (a push turning the walker by 25 deg at 4 s) is still
    # seen through the measurement and corrected: near the route again by the second half (within 0.14 m since the
    # open walk is steered on the longer lookahead, reactive.LOOKAHEAD_*, session 26: a gentler return; 0.03 m on
    # the short one, whose yaw commands in the delayed walk above swung up to 0.25 rad/s against 0.02 now)
    _, y_kick = _swaying_delayed_walk(1.5, 0.3, kick_deg=25.0, t_max=20.0)
    assert y_kick < 0.2


def test_slight_bends_are_walked_at_speed_sharp_ones_slowly():
    """The curve speed is set per bend of the route: a kink of a few degrees (a fillet shrunk next to an
    obstacle) does not slow the walker; a right-angle bend tighter than the turning radius does."""
    lim = WalkerLimits(v_max=1.3, turn_radius_m=1.5, yaw_rate_walk_max=0.6)
    omap = ObstacleMap([])
    kink = np.array([[0.0, 0.0], [5.0, -1.0], [10.0, -1.0]])
    res = plan_route((0, 0), 0.0, (10.0, -1.0), [], omap, 0.45)
    res.path = np.vstack(
        [np.linspace(kink[0], kink[1], 35, endpoint=False), np.linspace(kink[1], kink[2], 35)]
    )
    nav = Navigator(res, (10.0, -1.0), 0.5, omap, lim)
    assert nav.v_curve.min() == lim.v_max and nav._curve_speed() == lim.v_max
    corner = np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]])
    res.path = np.vstack(
        [np.linspace(corner[0], corner[1], 35, endpoint=False), np.linspace(corner[1], corner[2], 35)]
    )
    nav = Navigator(res, (5.0, 5.0), 0.5, omap, lim)
    assert nav.v_curve.min() < 0.5
    nav.idx = 30
    assert nav._curve_speed() < 0.9


def test_make_navigator_from_a_scenario():
    from walker_addon.core.planner import make_navigator

    scn = parse_scenario(make_suite()[0]["scenario"])
    nav, plan, omap = make_navigator(scn)
    assert nav is not None and plan.ok and omap.n == 0
    assert abs(nav.lim.half_width_m - 0.25) < 0.01 and nav.lim.v_max == scn.walker.speed_mps
    bad = parse_scenario(next(e for e in make_suite() if e["name"] == "unreachable_goal_in_box")["scenario"])
    nav, plan, _ = make_navigator(bad)
    assert nav is None and plan.status == "unreachable" and "inside obstacles[0]" in plan.message


def test_suite_entries_are_valid_scenarios():
    suite = make_suite()
    cats = {e["category"] for e in suite}
    assert {
        "bearing",
        "single_obstacle",
        "wall",
        "near_start",
        "near_goal",
        "random",
        "u_trap",
        "unreachable",
    } <= cats
    for e in suite:
        parse_scenario(e["scenario"])  # the contract's format, accepted by the scenario parser
    bearings = sorted(
        round(
            math.degrees(
                math.atan2(e["scenario"]["goal"]["position"][1], e["scenario"]["goal"]["position"][0])
            )
        )
        for e in suite
        if e["category"] == "bearing"
    )
    assert bearings[0] <= -150 and bearings[-1] == 180 and 0 in bearings


def test_closed_loop_unicycle_suite():
    res = run_suite()
    feas = [r for r in res if r["feasible"]]
    infeas = [r for r in res if not r["feasible"]]
    reached = [r for r in feas if r["reached"] and not r["collided"]]
    assert len(reached) >= 0.98 * len(feas), [r["name"] for r in feas if r not in reached]
    assert not any(r["collided"] for r in feas)
    for r in reached:
        assert r["ratio"] <= 1.15, (r["name"], r["ratio"])
        assert r.get("waypoints_in_order", True)
    for r in infeas:
        assert not r["plan_ok"] and r["plan_time_s"] < 1.0, r["name"]


# ---------------------------------------------------------------------------------------------------------
# clearance-aware planning: the comfortable clearance where it is cheap, the hard one only in a narrow gap


def _wall_with_gap(gap: float, half_len: float = 6.0) -> list:
    """A wall across the line at x = 4 with a gap of ``gap`` m (surface to surface) centred on y = 0."""
    return [
        BoxObstacle((4.0, gap / 2 + half_len / 2), (0.3, half_len, 1.0)),
        BoxObstacle((4.0, -gap / 2 - half_len / 2), (0.3, half_len, 1.0)),
    ]


def test_a_gap_narrower_than_the_comfortable_clearance_is_taken_with_the_hard_margin():
    """A 0.8 m gap in a 12 m wall: closed at 0.45 m (needs 0.9 m), open at the hard 0.35 m. With the hard
    clearance the route goes through it (no 6 m detour) and keeps >= 0.35 m everywhere; the tight stretch
    is marked and walked slowly."""
    obs = _wall_with_gap(0.8)
    omap = ObstacleMap(obs)
    comfy = plan_route((0.0, 0.0), 0.0, (8.0, 0.0), [], omap, 0.45)
    assert comfy.ok and comfy.length_m > 12.0  # around the wall
    res = plan_route((0.0, 0.0), 0.0, (8.0, 0.0), [], omap, 0.45, hard_clearance_m=0.35)
    assert res.ok, res.message
    assert res.length_m < 8.2
    cl = brute_clearance(dense(res.path), omap.polys)
    assert cl.min() >= 0.35 - 1e-6
    assert cl.min() >= 0.4 - 0.02  # in the middle of the gap, not hugging one side
    assert res.hard_clearance_m == 0.35 and res.clearance_m == 0.45
    assert len(res.path_clearance) == len(res.path) and res.path_clearance.min() < 0.45
    lim = WalkerLimits(v_max=1.3, turn_radius_m=1.5, yaw_rate_walk_max=0.6)
    nav = Navigator(res, (8.0, 0.0), 0.5, omap, lim, clearance_m=0.45, hard_clearance_m=0.35)
    at_gap = np.abs(res.path[:, 0] - 4.0) < 0.2
    assert nav.tight[at_gap].all() and not nav.tight[0]
    assert nav.v_curve[at_gap].max() <= 0.6 + 1e-9


def test_a_wide_gap_and_a_lone_obstacle_keep_the_comfortable_clearance():
    """With a hard clearance allowed, a 1.2 m gap (wide enough for 2 x 0.45 m) and a lone box on the line
    are still passed at the comfortable clearance: hugging them would save less than it costs."""
    for obs in (_wall_with_gap(1.2), [BoxObstacle((4.0, 0.1), (1.0, 1.0, 1.0))]):
        omap = ObstacleMap(obs)
        res = plan_route((0.0, 0.0), 0.0, (8.0, 0.0), [], omap, 0.45, hard_clearance_m=0.35)
        assert res.ok, res.message
        assert brute_clearance(dense(res.path), omap.polys).min() >= 0.45 - 1e-6
        nav = Navigator(res, (8.0, 0.0), 0.5, omap, clearance_m=0.45, hard_clearance_m=0.35)
        assert not nav.tight.any()


def test_the_tight_weight_trades_length_against_clearance():
    """Two 0.6 m boxes 0.8 m apart on the line: the gap is open only at the hard clearance, walking around
    one box at the comfortable clearance costs ~0.5 m more. At the default weight squeezing through is
    worth it; at a heavy weight (tight length counts 5x) the route goes around at >= 0.45 m."""
    obs = [BoxObstacle((4.0, 0.7), (0.6, 0.6, 1.0)), BoxObstacle((4.0, -0.7), (0.6, 0.6, 1.0))]
    omap = ObstacleMap(obs)
    res = plan_route((0.0, 0.0), 0.0, (8.0, 0.0), [], omap, 0.45, hard_clearance_m=0.35)
    heavy = plan_route((0.0, 0.0), 0.0, (8.0, 0.0), [], omap, 0.45, hard_clearance_m=0.35, tight_weight=5.0)
    assert res.ok and heavy.ok
    assert res.length_m < 8.05 and heavy.length_m > res.length_m + 0.2
    assert 0.35 - 1e-6 <= brute_clearance(dense(res.path), omap.polys).min() < 0.45
    assert brute_clearance(dense(heavy.path), omap.polys).min() >= 0.45 - 1e-6


def test_centering_moves_a_corner_away_from_the_side_it_hugs():
    from walker_addon.core.planner.global_plan import center_tight_corners

    omap = ObstacleMap([BoxObstacle((0.0, -0.5), (1.0, 1.0, 1.0)), BoxObstacle((0.0, 1.3), (1.0, 1.0, 1.0))])
    # the gap is y in [0, 0.8]; a route bending at y = 0.35 hugs the lower box
    C = np.array([[-3.0, 0.2], [0.0, 0.35], [3.0, 0.2]])
    before = brute_clearance(dense(C), omap.polys).min()
    C2 = center_tight_corners(omap, C, 0.35, 0.45)
    after = brute_clearance(dense(C2), omap.polys).min()
    assert after > before + 0.02
    assert np.allclose(C2[[0, 2]], C[[0, 2]])  # the ends stay
    assert np.allclose(center_tight_corners(omap, C, 0.35, 0.45, fixed=[1]), C)


def test_sharp_waypoint_corners_are_taken_on_tight_arcs_without_turning_on_the_spot():
    """A 135-160 deg bend at a waypoint: the route rounds it on a tight arc inside the tolerance, and the
    walker follows that arc slowly instead of stopping and turning on the spot (the nav suite's
    waypoints_1: start (0, 0), goal (6, 0), a cylinder at (3, 0), waypoints (3, 3) then (3, -3))."""
    from walker_addon.core.planner.suite import shortest_length

    lim = WalkerLimits(turn_radius_m=1.5, yaw_rate_walk_max=0.6)
    omap = ObstacleMap([CylinderObstacle((3.0, 0.0), 0.5, 1.0)])
    wps, goal, tol = [(3.0, 3.0), (3.0, -3.0)], (6.0, 0.0), 0.5
    res = plan_route((0, 0), 0.0, goal, wps, omap, 0.45, tolerance_m=tol, turn_radius_m=1.35,
                     waypoint_arc_radius_m=lim.arc_radius_m)  # fmt: skip
    assert res.ok and len(res.arcs) == 2
    for (i0, i1, r), w in zip(res.arcs, wps, strict=True):
        assert lim.arc_radius_m - 1e-6 <= r < lim.turn_radius_m
        arc = res.path[i0 : i1 + 1]
        # the arc passes the waypoint inside its tolerance (0.4 x tolerance, on the inside of the bend)
        assert np.hypot(*(arc - np.array(w)).T).min() <= 0.4 * tol + 0.02
    assert omap.clearance(res.path, 1.0).min() >= 0.45 - 1e-6
    nav = Navigator(res, goal, tol, omap, lim, waypoints=wps, clearance_m=0.45)
    log, end = _unicycle_run(nav, omap, (0.0, 0.0, math.pi / 4), lim, t_max=60.0, arcs=True)
    assert log[-1][2].done and nav.next_wp == 2
    assert not any(c.mode == "turn_in_place" for _, _, c in log)
    assert sum(1 for _, _, c in log if c.mode == "arc") > 20
    # the arcs are walked slowly, at the arc's yaw rate at most
    for _, v_now, c in log:
        if c.mode == "arc":
            assert abs(c.yaw_rate_rps) <= min(lim.yaw_rate_arc_max, v_now / lim.arc_radius_m) + 1e-9
    # and the whole walk stays short: the route it follows is about the shortest through the waypoints
    best = shortest_length((0, 0), goal, wps, omap, lim.half_width_m)
    assert res.length_m <= 1.0 * best


def test_a_waypoint_the_route_doubles_back_from_is_visited_not_skipped():
    """Out to a waypoint and back: the way back from the second waypoint passes the first, 0.7 m before the
    second. Followed from there, the route was projected onto its way back (the nearest point ahead), the second
    waypoint was skipped and the walker went round again (a random scenario of the fuzz in docs/planner.md:
    timed out after 30 s). The route is now followed no further than the next waypoint still to visit."""
    from walker_addon.core.planner.suite import shortest_length

    lim = WalkerLimits(turn_radius_m=1.5, yaw_rate_walk_max=0.6)
    omap = ObstacleMap([])
    start, heading = (0.08, 2.9), math.radians(-64.3)
    wps, goal, tol = [(1.96, 1.32), (2.41, 1.9)], (-3.85, -4.04), 0.22
    res = plan_route(start, heading, goal, wps, omap, 0.45, tolerance_m=tol, turn_radius_m=1.35,
                     waypoint_arc_radius_m=lim.arc_radius_m)  # fmt: skip
    assert res.ok
    nav = Navigator(res, goal, tol, omap, lim, waypoints=wps, clearance_m=0.45)
    log, _ = _unicycle_run(nav, omap, (*start, heading), lim, t_max=40.0, arcs=True)
    assert log[-1][2].done and nav.next_wp == 2 and nav.n_replans == 0
    walked = sum(v * 0.05 for _, v, _ in log)
    assert walked <= 1.15 * shortest_length(start, goal, wps, omap, lim.half_width_m)


def test_a_turn_on_the_spot_waits_for_the_body_to_slow_down():
    """The gait's speed set point falls to 0 before the body stops (at 1.15 m/s it still moved at 0.4 m/s):
    turned on the spot from there, the 1.83 m walker fell in 3 of 3 seeds. The walker now steps in place ("settle")
    until the body's speed along its heading is under TIP_BODY_SPEED, or for TIP_SETTLE_MAX_S at most; once the turn
    has begun, the sway of the step turns does not stop it."""
    from walker_addon.core.planner.reactive import TIP_BODY_SPEED, TIP_SETTLE_MAX_S

    lim = WalkerLimits()
    omap = ObstacleMap([])
    goal = (-5.0, 0.5)
    res = plan_route((0, 0), 0.0, goal, [], omap, 0.4)
    nav = Navigator(res, goal, 0.5, omap, lim)
    moving = nav.command(0.0, 0.0, 0.0, 0.0, 0.0, body_speed=TIP_BODY_SPEED + 0.25)
    assert moving.mode == "settle" and moving.speed_mps == 0.0 and moving.yaw_rate_rps == 0.0
    still = nav.command(0.1, 0.0, 0.0, 0.0, 0.0, body_speed=TIP_BODY_SPEED - 0.05)
    assert still.mode == "turn_in_place" and abs(still.yaw_rate_rps) > 0.0
    swaying = nav.command(0.2, 0.0, 0.0, 0.1, 0.0, body_speed=TIP_BODY_SPEED + 0.1)
    assert swaying.mode == "turn_in_place"
    # a body that does not slow down: the turn begins after TIP_SETTLE_MAX_S of stepping in place
    nav = Navigator(res, goal, 0.5, omap, lim)
    modes = [nav.command(0.05 * k, 0.0, 0.0, 0.0, 0.0, body_speed=0.3).mode for k in range(100)]
    n_settle = modes.index("turn_in_place")
    assert set(modes[:n_settle]) == {"settle"} and abs(n_settle * 0.05 - TIP_SETTLE_MAX_S) <= 0.051
    # without the body's speed (the kinematic followers) it turns as soon as the set point is 0
    assert Navigator(res, goal, 0.5, omap, lim).command(0.0, 0.0, 0.0, 0.0, 0.0).mode == "turn_in_place"


def test_a_corner_turned_on_the_spot_is_come_to_slowly():
    """A bend sharper than the navigator's tip_enter (here 120 deg) is turned on the spot. From SHARP_CURVE_SPEED
    (0.45 m/s) at the corner the walker slowed down only after the turn on the spot began, and overshot the corner
    by 0.2-0.4 m towards the obstacles beside it (dense random scenarios, docs/planner.md): such a corner is now
    come to at TIP_CORNER_SPEED. A gentler sharp bend (60 deg) is walked at SHARP_CURVE_SPEED as before."""
    from walker_addon.core.planner.reactive import SHARP_CURVE_SPEED, TIP_CORNER_SPEED

    lim = WalkerLimits(turn_radius_m=1.5, yaw_rate_walk_max=0.6)
    omap = ObstacleMap([])
    for bend_deg, want in ((120.0, TIP_CORNER_SPEED), (60.0, SHARP_CURVE_SPEED)):
        b = math.radians(bend_deg)  # the route turns by this much at the corner
        corner, goal = (3.0, 0.0), (3.0 + 3.0 * math.cos(b), 3.0 * math.sin(b))
        res = plan_route((0.0, 0.0), 0.0, goal, [corner], omap, 0.4)  # a waypoint without an arc: a kink
        nav = Navigator(res, goal, 0.3, omap, lim, waypoints=[corner])
        k = res.target_index[0]
        assert nav.v_curve[k] == pytest.approx(want), bend_deg
        assert nav.v_curve[: max(0, k - 5)].min() > want  # only at the corner itself


def test_a_turn_on_the_spot_says_how_far_it_still_turns():
    """While turning on the spot the command carries the heading change still wanted (``turn_rad``), so that the
    gait places no foot past where the turn ends (controller ``Command.end_heading``); other modes carry None."""
    lim = WalkerLimits()
    omap = ObstacleMap([])
    goal = (0.0, 5.0)  # 90 deg to the left
    res = plan_route((0, 0), 0.0, goal, [], omap, 0.4)
    nav = Navigator(res, goal, 0.5, omap, lim)
    c = nav.command(0.0, 0.0, 0.0, 0.0, 0.0, body_speed=0.0)
    assert c.mode == "turn_in_place" and c.turn_rad == pytest.approx(math.pi / 2, abs=0.15)
    c = nav.command(0.1, 0.0, 0.0, math.radians(80.0), 0.0, body_speed=0.0)
    assert c.mode == "turn_in_place" and c.turn_rad == pytest.approx(math.radians(10.0), abs=0.15)
    ahead = Navigator(plan_route((0, 0), 0.0, (5.0, 0.0), [], omap, 0.4), (5.0, 0.0), 0.5, omap, lim)
    assert ahead.command(0.0, 0.0, 0.0, 0.0, 0.0).turn_rad is None
