"""The navigation scenario suite and a kinematic (unicycle) closed-loop check of the planner.

:func:`make_suite` returns entries ``{"name", "category", "feasible", "scenario"}`` where ``scenario`` is
a scenario document in the contract's JSON format (``parse_scenario`` accepts it), so the same suite can be
run through the full physics simulation. :func:`simulate_unicycle` drives a unicycle model of the walker
(speed and yaw-rate limits, first-order lag) with the :class:`Navigator`.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from ..scenario import Obstacle, scenario_from_dict
from .geometry import ObstacleMap
from .global_plan import plan_route
from .reactive import Navigator, WalkerLimits

CATEGORIES = (
    "bearing",
    "single_obstacle",
    "wall",
    "near_start",
    "near_goal",
    "random",
    "u_trap",
    "waypoints",
    "unreachable",
)


def _box(c, sx, sy, yaw=0.0) -> dict[str, Any]:
    return {"shape": "box", "center": [float(c[0]), float(c[1])], "size": [float(sx), float(sy), 1.0],
            "yaw_deg": float(yaw)}  # fmt: skip


def _cyl(c, r) -> dict[str, Any]:
    return {"shape": "cylinder", "center": [float(c[0]), float(c[1])], "radius": float(r), "height": 1.0}


def _scn(goal, obstacles, heading=0.0, waypoints=(), tol=0.5, seed=0, max_time=60.0) -> dict[str, Any]:
    d: dict[str, Any] = {
        "version": 1,
        "walker": {"height_m": 1.75, "mass_kg": 70.0, "sex": "male", "speed_mps": 1.3},
        "start": {"position": [0.0, 0.0], "heading_deg": float(heading)},
        "goal": {"position": [float(goal[0]), float(goal[1])], "tolerance_m": float(tol)},
        "obstacles": list(obstacles),
        "max_time_s": float(max_time),
        "seed": int(seed),
    }
    if waypoints:
        d["waypoints"] = [[float(w[0]), float(w[1])] for w in waypoints]
    return d


def _u_trap(center_x: float, width: float, depth: float, t: float = 0.25) -> list[dict[str, Any]]:
    """A U open towards -x (towards a walker at the origin): back wall at center_x, arms reaching back."""
    return [
        _box((center_x, 0.0), t, width + t),
        _box((center_x - depth / 2, width / 2), depth, t),
        _box((center_x - depth / 2, -width / 2), depth, t),
    ]


def make_suite(seed: int = 0) -> list[dict[str, Any]]:
    """The navigation suite (deterministic for a seed). See the module docstring for the entry format."""
    rng = np.random.default_rng(seed)
    out: list[dict[str, Any]] = []

    def add(name, cat, scn, feasible=True):
        out.append({"name": name, "category": cat, "feasible": feasible, "scenario": scn})

    # goals at bearings 0..180 deg, both sides
    for b in (0, 30, 60, 90, 120, 150, 180, -30, -60, -90, -120, -150):
        d = 6.0
        add(
            f"bearing_{b:+d}",
            "bearing",
            _scn((d * math.cos(math.radians(b)), d * math.sin(math.radians(b))), []),
        )
    # one obstacle 0.3-1.5 m on the line
    for k, size in enumerate(np.linspace(0.3, 1.5, 8)):
        x = float(rng.uniform(2.5, 4.0))
        y = float(rng.uniform(-0.1, 0.1))
        ob = _cyl((x, y), size / 2) if k % 2 else _box((x, y), size, size, float(rng.uniform(0, 90)))
        add(f"single_{k}", "single_obstacle", _scn((8.0, 0.0), [ob]))
    # walls 3-6 m wide
    for k, width in enumerate(np.linspace(3.0, 6.0, 6)):
        off = float(rng.uniform(-1.0, 1.0))
        yaw = float(rng.uniform(-20, 20))
        add(f"wall_{k}", "wall", _scn((8.0, 0.0), [_box((4.0, off), 0.3, width, yaw)]))
    # obstacles 0.5-0.9 m (surface) from the start
    for k, gap in enumerate(np.linspace(0.5, 0.9, 5)):
        ang = [0.0, 25.0, -25.0, 60.0, -10.0][k]
        r = 0.4
        c = (gap + r) * np.array([math.cos(math.radians(ang)), math.sin(math.radians(ang))])
        ob = _cyl(c, r) if k % 2 else _box(c + np.array([0.25 - r, 0.0]), 0.5, 1.2, ang)
        add(f"near_start_{k}", "near_start", _scn((7.0, 0.5), [ob]))
    # obstacles 0.5-0.9 m from the goal
    for k, gap in enumerate(np.linspace(0.5, 0.9, 5)):
        goal = np.array([7.0, 0.0])
        ang = [0.0, 180.0, 90.0, 135.0, -45.0][k]
        r = 0.5
        c = goal + (gap + r) * np.array([math.cos(math.radians(ang)), math.sin(math.radians(ang))])
        ob = _cyl(c, r) if k % 2 == 0 else _box(c, 2 * r, 2 * r, 0.0)
        add(f"near_goal_{k}", "near_goal", _scn(goal, [ob]))
    # 6-15 random obstacles (feasible ones only; the start and goal kept 0.6 m clear)
    k = 0
    tries = 0
    while k < 12 and tries < 500:
        tries += 1
        n = int(rng.integers(6, 16))
        goal = np.array([float(rng.uniform(8.0, 11.0)), float(rng.uniform(-3.0, 3.0))])
        obs = []
        for _ in range(n):
            c = np.array([rng.uniform(1.0, goal[0] - 0.5), rng.uniform(-4.0, 4.0)])
            if rng.random() < 0.5:
                obs.append(_cyl(c, float(rng.uniform(0.2, 0.6))))
            else:
                obs.append(
                    _box(
                        c,
                        float(rng.uniform(0.3, 1.6)),
                        float(rng.uniform(0.3, 1.6)),
                        float(rng.uniform(0, 180)),
                    )
                )
        omap = ObstacleMap(scenario_from_dict(_scn(goal, obs)).obstacles)
        cl = omap.clearance(np.array([[0.0, 0.0], goal]), max_r=2.0)
        if cl.min() < 0.6:
            continue
        if not plan_route((0, 0), 0.0, goal, [], omap, 0.4).ok:
            continue
        heading = float(rng.uniform(-180.0, 180.0)) if k % 2 else 0.0  # half of them start facing anywhere
        add(f"random_{k}", "random", _scn(goal, obs, heading=heading, seed=k))
        k += 1
    # U-traps open towards the walker, goal behind
    for k, (w, dep) in enumerate([(2.0, 1.5), (3.0, 2.0), (4.0, 2.5), (2.5, 3.0)]):
        add(f"u_trap_{k}", "u_trap", _scn((8.0, 0.0), _u_trap(4.5, w, dep)))
    # waypoints in order
    add(
        "waypoints_0",
        "waypoints",
        _scn((0.0, 6.0), [_box((3.0, 3.0), 1.0, 1.0)], waypoints=[(5.0, 0.0), (5.0, 5.0)]),
    )
    add(
        "waypoints_1",
        "waypoints",
        _scn((6.0, 0.0), [_cyl((3.0, 0.0), 0.5)], waypoints=[(3.0, 3.0), (3.0, -3.0)]),
    )
    # unreachable
    ring = [_box((8.0 + 2.0 * math.cos(a), 2.0 * math.sin(a)), 1.0, 1.0, math.degrees(a))
            for a in np.linspace(0, 2 * math.pi, 12, endpoint=False)]  # fmt: skip
    add("unreachable_goal_in_box", "unreachable", _scn((6.0, 0.0), [_box((6.0, 0.0), 2.0, 2.0)]), False)
    add("unreachable_goal_enclosed", "unreachable", _scn((8.0, 0.0), ring), False)
    start_ring = [_box((1.5 * math.cos(a), 1.5 * math.sin(a)), 0.9, 0.9, math.degrees(a))
                  for a in np.linspace(0, 2 * math.pi, 10, endpoint=False)]  # fmt: skip
    add("unreachable_start_enclosed", "unreachable", _scn((8.0, 0.0), start_ring), False)
    add("unreachable_start_in_obstacle", "unreachable", _scn((8.0, 0.0), [_cyl((0.1, 0.0), 0.5)]), False)
    add("unreachable_waypoint_in_obstacle", "unreachable",
        _scn((8.0, 0.0), [_cyl((4.0, 2.0), 0.6)], waypoints=[(4.0, 2.0)]), False)  # fmt: skip
    return out


def shortest_length(
    start, goal, waypoints, obstacles: ObstacleMap | list[Obstacle], half_width: float
) -> float:
    """Length (m) of the shortest route keeping ``half_width`` from every footprint (unsmoothed polyline)."""
    res = plan_route(
        start, 0.0, goal, waypoints, obstacles, half_width, preferred_extra_m=0.0, tolerance_m=1e-3
    )
    if not res.ok:
        return float("nan")
    c = res.corners
    return float(np.hypot(*(np.diff(c, axis=0).T)).sum())


def simulate_unicycle(
    entry: dict[str, Any],
    limits: WalkerLimits | None = None,
    *,
    dt: float = 0.05,
    lag_s: float = 0.25,
    clearance_m: float = 0.4,
    max_time_s: float | None = None,
) -> dict[str, Any]:
    """Drive a unicycle walker with the Navigator through one suite entry.

    The model: speed and yaw rate follow the commands through a first-order lag ``lag_s``, with the speed
    change limited to ``limits.accel`` and the yaw rate to min(yaw_rate_walk_max, v / turn_radius_m) while
    moving (yaw_rate_turn_max when v < 0.05 m/s). Collision = the disk of radius ``half_width_m`` around
    the walker overlapping a real footprint. Returns a dict of figures (see the keys).
    """
    lim = limits or WalkerLimits()
    scn = scenario_from_dict(entry["scenario"])
    omap = ObstacleMap(scn.obstacles)
    start = np.array(scn.start.position, dtype=float)
    heading = math.radians(scn.start.heading_deg)
    goal = np.array(scn.goal.position, dtype=float)
    tol = scn.goal.tolerance_m
    t0 = time.perf_counter()
    plan = plan_route(
        start, heading, goal, scn.waypoints, omap, clearance_m, turn_radius_m=0.9, tolerance_m=tol
    )
    plan_time = time.perf_counter() - t0
    out: dict[str, Any] = {
        "name": entry["name"], "category": entry["category"], "feasible": entry["feasible"],
        "plan_ok": plan.ok, "message": plan.message, "plan_time_s": plan_time,
        "reached": False, "collided": False, "min_clearance_m": float("inf"), "walked_m": 0.0,
        "shortest_m": float("nan"), "ratio": float("nan"), "time_s": 0.0, "replans": 0, "time_to_goal_s": None,
    }  # fmt: skip
    if not plan.ok:
        return out
    nav = Navigator(plan, goal, tol, omap, lim, waypoints=scn.waypoints, clearance_m=clearance_m)
    x, y, th = float(start[0]), float(start[1]), heading
    v = w = 0.0
    t = 0.0
    walked = 0.0
    tmax = max_time_s if max_time_s is not None else scn.max_time_s
    min_cl = float("inf")
    visited = []
    while t < tmax:
        cmd = nav.command(t, x, y, th, v)
        if cmd.done:
            if not out["reached"]:
                out["reached"] = True
                out["time_to_goal_s"] = t
            if v < 1e-3:
                break  # keep simulating until the walker has come to rest
        a = (cmd.speed_mps - v) / lag_s
        a = max(-lim.accel * 1.1, min(lim.accel * 1.1, a))
        v = min(lim.v_max, max(0.0, v + a * dt))
        w += (cmd.yaw_rate_rps - w) * min(1.0, dt / lag_s)
        w_max = (
            lim.yaw_rate_turn_max if v < 0.05 else min(lim.yaw_rate_walk_max, v / lim.turn_radius_m) * 1.05
        )
        w = max(-w_max, min(w_max, w))
        nx = x + v * math.cos(th) * dt
        ny = y + v * math.sin(th) * dt
        walked += math.hypot(nx - x, ny - y)
        x, y = nx, ny
        th += w * dt
        t += dt
        if omap.n:
            cl = float(omap.clearance(np.array([[x, y]]), max_r=1.0)[0])
            min_cl = min(min_cl, cl)
            if cl < lim.half_width_m:
                out["collided"] = True
        visited.append(nav.next_wp)
    out["min_clearance_m"] = min_cl
    out["walked_m"] = walked
    out["time_s"] = t
    out["replans"] = nav.n_replans
    out["waypoints_in_order"] = nav.next_wp == len(scn.waypoints)
    # the reference: the shortest route on the map inflated by the planning clearance (what the walker is
    # allowed to use); the shortest route for the bare half-width is reported too
    ref = shortest_length(start, goal, scn.waypoints, omap, clearance_m)
    ref_body = shortest_length(start, goal, scn.waypoints, omap, lim.half_width_m)
    out["shortest_m"] = ref
    out["shortest_body_m"] = ref_body
    out["ratio"] = walked / ref if ref > 1e-6 else float("nan")
    out["ratio_body"] = walked / ref_body if ref_body > 1e-6 else float("nan")
    return out


def run_suite(seed: int = 0, **kw: Any) -> list[dict[str, Any]]:
    """:func:`simulate_unicycle` over :func:`make_suite`."""
    return [simulate_unicycle(e, **kw) for e in make_suite(seed)]
