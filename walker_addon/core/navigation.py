"""Goal seeking: which way to walk and how fast, per control tick.

:func:`make_navigator` gives the simulation its navigator. With obstacles or a goal the planner package
(:mod:`walker_addon.core.planner`) plans a route and follows it; without a goal the walker walks straight
ahead.
"""

from __future__ import annotations

import math

import numpy as np

from .anthropometry import Body
from .planner.reactive import NavCommand  # the one command every navigator gives
from .scenario import Scenario


class StraightNavigator:
    """No goal: walk straight ahead at the commanded speed; with ``obstacles``, stop in front of the first one in
    the way (STOP_AHEAD_*) rather than walk into it."""

    def __init__(self, speed: float, obstacles=(), half_width_m: float = 0.25) -> None:
        self.speed = speed
        self.plan_xy = np.zeros((0, 2))
        self.unreachable = False
        self.message = ""
        self.omap = None  # the obstacles' map (for the stop in front of one, and the start's check), if any
        if obstacles:
            from .planner import ObstacleMap

            self.omap = ObstacleMap(obstacles)
        self._reach = half_width_m + STOP_AHEAD_CLEARANCE_M
        self.v_cmd = speed
        self.t_prev: float | None = None
        self.stopped_at: float | None = None  # when an obstacle ahead stopped the walk (s)

    def command(
        self, t: float, x: float, y: float, heading: float, speed_now: float, body_speed: float | None = None
    ) -> NavCommand:
        if self.omap is None:
            return NavCommand(self.speed, 0.0)
        dt = 0.0 if self.t_prev is None else max(0.0, t - self.t_prev)
        self.t_prev = t
        if self.stopped_at is None:
            # the way ahead: the walker's body (half-width and a margin) swept along its heading for the distance
            # it takes to stop from the gait's speed set point (the body trailing it by STOP_AHEAD_LAG_S), and
            # STOP_AHEAD_M more
            v = min(self.speed, max(0.0, speed_now))
            ahead = v * v / (2.0 * STOP_AHEAD_DECEL) + v * STOP_AHEAD_LAG_S + STOP_AHEAD_M
            s = np.arange(0.0, ahead + 1e-9, 0.1)
            pts = np.column_stack([x + s * math.cos(heading), y + s * math.sin(heading)])
            if float(self.omap.clearance(pts, self._reach + 0.1).min()) < self._reach:
                self.stopped_at, self.v_cmd = t, v
        if self.stopped_at is None:
            return NavCommand(self.speed, 0.0)
        self.v_cmd = max(0.0, self.v_cmd - STOP_AHEAD_DECEL * dt)
        return NavCommand(self.v_cmd, 0.0, "stop" if self.v_cmd <= 0.0 else "walk", False)


# A walk with no goal stops in front of an obstacle in its way: it slows at STOP_AHEAD_DECEL (m/s^2) once an obstacle
# comes within the distance that takes, and STOP_AHEAD_M (m) more, of the body (its half-width and
# STOP_AHEAD_CLEARANCE_M) swept straight ahead. Before, the walker walked into it: of 400 random scenarios
# (benchmarks.random_scenarios) 17 such walks touched an obstacle and 9 fell over it; now none falls and 2 touch one
# (docs/planner.md, "Random scenarios"). Walks without obstacles, or whose way stays clear, are the same bit for bit.
# Session 31 (the quicker start, controller.START_FR): reaching 1.3 m/s by 3 s, the body came to rest 2.25 m after the
# stop began, 0.56 m further than the set point's ramp (the body trails it), and its hand touched the wall of
# tests/core's stop test; STOP_AHEAD_LAG_S of the speed is looked ahead as well (0.2 / 0.3 / 0.5: 0.42 / 0.59 / 0.84 m
# clear).
STOP_AHEAD_DECEL = 0.5
STOP_AHEAD_LAG_S = 0.3
STOP_AHEAD_M = 0.6
STOP_AHEAD_CLEARANCE_M = 0.1


class PlannedNavigator:
    """The planner's global route followed by its reactive layer (:mod:`walker_addon.core.planner`)."""

    def __init__(
        self, scenario: Scenario, body: Body, max_speed_mps: float | None = None, start_mps: float = 0.0
    ) -> None:
        from .planner import WalkerLimits, half_width_for_height
        from .planner import make_navigator as plan_and_follow

        self.half_width = half_width_for_height(scenario.walker.height_m)
        self.clearance = self.half_width + PLAN_MARGIN_M
        # the route is walked at the scenario's speed, or at the walker's fastest if that is slower (the
        # shortest characters': WalkController.max_speed_mps), so that its speed profile is one the walker walks
        v_max = (
            scenario.walker.speed_mps
            if max_speed_mps is None
            else min(scenario.walker.speed_mps, max_speed_mps)
        )
        limits = WalkerLimits(
            v_max=v_max,
            half_width_m=self.half_width,
            turn_radius_m=TURN_RADIUS_M,
            yaw_rate_walk_max=YAW_RATE_WALK_MAX,
            start_mps=start_mps,
        )
        self.nav, self.plan, self.omap = plan_and_follow(
            scenario, margin_m=PLAN_MARGIN_M, limits=limits, hard_margin_m=HARD_MARGIN_M,
            prefer_ratio=PREFER_RATIO,
        )  # fmt: skip
        self.unreachable = not self.plan.ok
        self.message = self.plan.message if self.unreachable else ""
        path = self.plan.path if self.plan.ok else np.zeros((0, 2))
        self.plan_xy = np.asarray(path, dtype=float).reshape(-1, 2)

    def command(
        self, t: float, x: float, y: float, heading: float, speed_now: float, body_speed: float | None = None
    ) -> NavCommand:
        if self.nav is None:
            return NavCommand(0.0, 0.0, "stop", False)
        return self.nav.command(t, x, y, heading, speed_now, body_speed)


PLAN_MARGIN_M = 0.2  # clearance kept beyond the walker's half-width (swinging arms, sway, tracking)
# ... except in a gap that would otherwise cost a long detour: walked slowly with at least this margin
HARD_MARGIN_M = 0.1
PREFER_RATIO = 1.02  # the route with 0.1 m more margin is taken if at most this much longer
# what the gait follows comfortably: turns of at least this radius while walking, and this fast at most
TURN_RADIUS_M = 1.5
YAW_RATE_WALK_MAX = 0.6


def start_overlap(scenario: Scenario, omap=None) -> str:
    """Why the walker cannot start where the scenario puts it (its standing body would stand in an obstacle:
    within its half-width, shoulders and hanging arms, of the start), or "" when the start is clear.
    ``omap``: the scenario's :class:`~walker_addon.core.planner.ObstacleMap` if the planner built one."""
    if not scenario.obstacles:
        return ""
    from .planner import ObstacleMap, half_width_for_height

    need = half_width_for_height(scenario.walker.height_m)
    x, y = scenario.start.position
    omap = omap if omap is not None else ObstacleMap(scenario.obstacles)
    ids, dist, _ = omap.distances((x, y), need)  # signed: negative inside
    for i, d in sorted(zip(ids.tolist(), dist.tolist(), strict=True)):
        if d < 0.0:
            return f"start ({x:.2f}, {y:.2f}) is inside obstacles[{i}]"
        if d < need:
            return (
                f"the walker standing at the start ({x:.2f}, {y:.2f}) would overlap obstacles[{i}] ({d:.2f} m "
                f"from it; its body needs {need:.2f} m)"
            )
    return ""


def make_navigator(
    scenario: Scenario, body: Body, max_speed_mps: float | None = None, start_mps: float = 0.0
):
    """No goal: walk straight ahead. A goal: plan around the obstacles and follow the plan, no faster than
    ``max_speed_mps`` (the walker's fastest speed set point) when given, setting off from standing at
    ``start_mps`` (the gait's first step, WalkController.start_mps) rather than ramping up from nothing."""
    if scenario.goal is None:
        from .planner import half_width_for_height

        return StraightNavigator(
            scenario.walker.speed_mps, scenario.obstacles, half_width_for_height(scenario.walker.height_m)
        )
    return PlannedNavigator(scenario, body, max_speed_mps, start_mps)
