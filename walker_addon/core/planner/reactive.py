"""Reactive layer: follow the global route the way the paper's character walks (section 6), at 10-30 Hz.

* Target = a lookahead point on the route (finally the goal). Inside the field of view: walk towards it on
  a gentle curve (yaw rate ~ bearing phi, pure-pursuit curvature, limited). Outside: turn gently towards
  the side given by sign(phi). Beside or behind (|phi| > ~75 deg, or inside the turning circle): stop and
  turn on the spot (step turns), then walk.
* Virtual sensor: for each obstacle near the walker (spatial index only) the bearing phi in the walker
  frame and the distance r to its surface. An obstacle in the walking corridor closer than a threshold is
  avoided on the easier side; the side is committed (hysteresis), and a replan is requested.
* Speed: accelerates/decelerates at most ``accel``; slows before tight curves and for the goal; yaw rate
  at speed v is at most min(yaw_rate_walk_max, v / turn_radius_m); turning in place commands speed 0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .geometry import (
    ObstacleMap,
    bearing_range,
    segment_segment_distance,
    signed_distance,
    world_to_walker,
    wrap_angle,
)
from .global_plan import PlanResult, plan_route

CORNER_SLACK_M = 0.05  # how far outside a bend of the route the walker may swing when taking it at speed
SHARP_CURVE_SPEED = 0.45  # m/s: a bend tighter than the gait's turning radius is walked this fast
# the walker slows for a curve ahead at this share of its acceleration limit, over the whole way that takes (0.8 over
# at most 3 m until session 23: short characters came to a waypoint's tight arc at 1.0 m/s, still slowing as it began
# to turn, and fell sideways; of 8 characters of 1.45-1.7 m at the suite's waypoints_0 and waypoints_1, seeds 0-2, the
# 1.5 m, 60 kg man fell at waypoints_0 in 3 of 3, none now; at 0.5 a 1.43 m, 116 kg woman of the turn survey fell)
CURVE_BRAKE = 0.6
# ... and one so sharp that it is turned on the spot (more than the navigator's tip_enter, not a waypoint's arc) is
# come to this slowly: from SHARP_CURVE_SPEED the walker overshot the corner by 0.2-0.4 m slowing down after the turn
# on the spot began
TIP_CORNER_SPEED = 0.15
TIGHT_SPEED = 0.6  # m/s: a stretch of the route closer to obstacles than the comfortable clearance
TIGHT_PAD_M = 0.5  # ... and this much of the route before and after it
# on a tight arc of the route the lookahead is this many times the arc's radius (< 2; 1.6 until session 17: the 1.5 m
# woman fell at waypoints_0's corners in both seeds 0-1, and the suite's walks by the default walker and eight other
# characters were otherwise the same)
ARC_LOOKAHEAD = 1.3
# Elsewhere the route is followed on a lookahead of 0.6 + 0.5 x the speed (m); walking in the open (no obstacle
# within LOOKAHEAD_CLEAR_M, the sensor's reach; not on a tight arc, not avoiding or turning) it is steered on
# LOOKAHEAD_M + LOOKAHEAD_S x the speed. Until session 26 the short lookahead was used everywhere: 1.25 m at
# 1.3 m/s, so short that on a straight route to a goal the steering and the body's sway from step to step fed each
# other, and the walker wove from side to side (0.07 m, yaw rates up to 0.17-0.27 rad/s, a quarter of the time over
# the gait's ADAPT_YAW_MAX). The gait then counted every such moment as turning, so its push-off and angular-momentum
# correction never came in: towards a goal 80 m ahead the 1.75 m man walked 1.06-1.11 m/s of his 1.3 (1.27 with no
# goal), his ankle curve at r 0.48-0.60 (0.82), and a 1.5 m man asked for 1.4 m/s fell. With 2.55 m at 1.3 m/s the
# yaw rates stay under 0.07 rad/s and those walks are as fast as with no goal. With the long lookahead everywhere a
# walker avoiding an unplanned cylinder cut 6 mm into its half-width; with no obstacle within 1.5 m (rather than
# 2.5 m) two random fields of the navigation suite (random_3 seed 4, random_7 seed 6) touched one.
LOOKAHEAD_M = 0.6
LOOKAHEAD_S = 1.5
LOOKAHEAD_CLEAR_M = 2.5
# ... and only while the route runs on straight to the far point: within LOOKAHEAD_BEND_RAD of its direction where the
# walker is (a curve of about 13 m radius or wider). Past a waypoint where the route turns back, the far point cut
# the corner: a 1.62 m, 109 kg man of benchmarks.turn_survey (76) missed the waypoint and turned about for 25 s.
LOOKAHEAD_BEND_RAD = 0.1
# ... and the target may be this much further aside before turning on the spot
ARC_TIP_EXTRA = math.radians(30.0)
# a turn on the spot begins once the body itself (not only the gait's speed set point) is this slow (m/s: the
# simulation's body_speed, along its heading and its sideways drift), or after stepping in place for TIP_SETTLE_MAX_S
TIP_BODY_SPEED = 0.15
TIP_SETTLE_MAX_S = 2.0
# setting off from standing (WalkerLimits.start_mps): the start speed is bound where, steered on its own lookahead,
# it would turn at this rate (rad/s) or more; nothing from there (session 31: set off at it into the curve round an
# obstacle 3 m ahead, two of the navigation suite's walks stumbled and fell)
START_YAW_RPS = 0.5


def _pursuit_curvature(phi: float, dist: float) -> float:
    """The curvature (1/m) of the arc that reaches a point at bearing ``phi`` (rad) and distance ``dist`` (m; taken
    as at least 0.3) from the walker heading straight on: pure pursuit."""
    return 2.0 * math.sin(phi) / max(dist, 0.3)


@dataclass(frozen=True)
class WalkerLimits:
    """What the gait can follow. Speeds m/s, accelerations m/s^2, yaw rates rad/s, lengths m."""

    v_max: float = 1.3
    accel: float = 0.5
    turn_radius_m: float = 1.0  # while walking: yaw rate <= v / turn_radius_m
    yaw_rate_walk_max: float = 0.8
    yaw_rate_turn_max: float = 1.6  # turning on the spot (the gait bounds it to 180 deg in 4 step turns)
    half_width_m: float = 0.25
    # a tight arc of the route (a sharp waypoint corner, PlanResult.arcs) is walked slowly with yaw rate up
    # to yaw_rate_arc_max and radius down to arc_radius_m, instead of stopping and turning on the spot
    arc_radius_m: float = 0.35
    yaw_rate_arc_max: float = 0.9
    # setting off from standing straight into a walk, the speed commanded at once (the gait's first step from
    # standing is walked at it: controller.START_FR); 0: ramped up from nothing at ``accel``
    start_mps: float = 0.0


@dataclass(frozen=True)
class NavCommand:
    """One control command: forward speed (m/s, >= 0), yaw rate (rad/s, + = left), mode, done flag.

    ``mode`` is one of "walk", "arc" (a tight arc of the route, walked slowly: a sharp waypoint corner),
    "turn" (target outside the field of view: gentle turn while walking), "settle" (stepping in place before a
    turn on the spot, until the body has slowed down), "turn_in_place", "avoid", "stop" (no route), "done".
    """

    speed_mps: float
    yaw_rate_rps: float
    mode: str = "walk"
    done: bool = False
    # turning on the spot: how far (rad, + = left) the heading still has to turn, from the heading given
    turn_rad: float | None = None


class Navigator:
    """Follows a :class:`PlanResult` to the goal, visiting ``waypoints`` in order.

    Per-call cost depends only on the obstacles near the walker (the spatial index of ``omap``) and on a
    fixed window of the route, never on the total number of obstacles. Replanning (rare: only when the way
    ahead is blocked or the walker is far off the route) calls :func:`plan_route` on the same map.
    """

    def __init__(
        self,
        plan: PlanResult,
        goal_xy: Sequence[float],
        tolerance_m: float,
        omap: ObstacleMap,
        limits: WalkerLimits | None = None,
        *,
        waypoints: Sequence[Sequence[float]] = (),
        clearance_m: float = 0.4,
        fov_deg: float = 30.0,
        tip_enter_deg: float = 75.0,
        tip_exit_deg: float = 10.0,
        sense_radius_m: float = 2.5,
        avoid_distance_m: float | None = None,
        off_path_m: float = 1.0,
        replan_interval_s: float = 1.0,
        replan: bool = True,
        heading_blend_rate: float = 1.5,
        hard_clearance_m: float | None = None,
        tight_speed_mps: float = TIGHT_SPEED,
        prefer_ratio: float = 1.04,
    ) -> None:
        self.lim = limits or WalkerLimits()
        self._from_rest = True  # no command given yet (_out: WalkerLimits.start_mps)
        self._start_v = 0.0  # the speed the walk sets off at, found with the first command
        self.goal = np.asarray(goal_xy, dtype=float)
        self.tol = float(tolerance_m)
        self.omap = omap
        self.waypoints = [np.asarray(w, dtype=float) for w in waypoints]
        self.next_wp = 0
        self.clearance = clearance_m
        self.hard_clearance = hard_clearance_m
        self.prefer_ratio = float(prefer_ratio)
        self.tight_speed = float(tight_speed_mps)
        self.fov = math.radians(fov_deg)
        self.tip_enter = math.radians(tip_enter_deg)
        self.tip_exit = math.radians(tip_exit_deg)
        self.sense_r = sense_radius_m
        self.avoid_r_fixed = avoid_distance_m
        self.ahead_m = 2.5
        self.off_path = off_path_m
        self.replan_interval = replan_interval_s
        self.allow_replan = replan
        self.t_prev: float | None = None
        self.v_cmd = 0.0
        self.tip = False
        self.tip_turning = False  # turning on the spot (not still slowing down for it)
        self.settle_since: float | None = None  # since when stepping in place, waiting for the body to slow
        self.avoid_side = 0  # +1 pass the obstacle on its left (turn left), -1 right, 0 none
        self.avoid_obstacle = -1
        self.avoid_until = -1.0
        self.last_replan = -1e9
        self.n_replans = 0
        self.done = False
        # heading used for steering: the commanded yaw rate integrated, pulled towards the measured heading
        # at heading_blend_rate (1/s); 0 = steer on the measured heading
        self.heading_blend = float(heading_blend_rate)
        self.heading_est: float | None = None
        self.w_cmd = 0.0
        self._r_turn = self.lim.turn_radius_m  # turning radius and yaw rate allowed now (tighter on an arc)
        self._w_max = self.lim.yaw_rate_walk_max
        self._set_plan(plan)

    # -- route bookkeeping ------------------------------------------------------------------------------
    def _set_plan(self, plan: PlanResult) -> None:
        self.plan = plan
        self.plan_wp_offset = getattr(self, "next_wp", 0)  # plan.target_index[0] is this waypoint
        self.path = plan.path if plan.ok and len(plan.path) else np.zeros((0, 2))
        self.idx = 0
        n = len(self.path)
        if n >= 2:
            seg = np.diff(self.path, axis=0)
            self.seg_len = np.hypot(seg[:, 0], seg[:, 1])
            self.s = np.concatenate([[0.0], np.cumsum(self.seg_len)])
            hd = np.arctan2(seg[:, 1], seg[:, 0])
            turn = np.abs((np.diff(hd) + math.pi) % (2 * math.pi) - math.pi)
            ds = 0.5 * (self.seg_len[:-1] + self.seg_len[1:])
            kappa = np.zeros(n)
            kappa[1:-1] = turn / np.maximum(ds, 1e-6)
            self.kappa = kappa
            on_arc = np.zeros(n, dtype=bool)
            for i0, i1, _ in plan.arcs:
                on_arc[i0 : i1 + 1] = True
            self.v_curve = self._corner_speeds(turn, ds, on_arc)
            self.tight = self._tight_mask(plan)
            self.v_curve[self.tight] = np.minimum(self.v_curve[self.tight], self.tight_speed)
            self.arc_r = np.zeros(n)
            for i0, i1, r in plan.arcs:
                self.arc_r[i0 : i1 + 1] = r
                self.v_curve[i0 : i1 + 1] = np.minimum(self.v_curve[i0 : i1 + 1], self._arc_speed(r))
        else:
            self.seg_len = np.zeros(0)
            self.s = np.zeros(max(n, 1))
            self.kappa = np.zeros(max(n, 1))
            self.v_curve = np.full(max(n, 1), self.lim.v_max)
            self.tight = np.zeros(max(n, 1), dtype=bool)
            self.arc_r = np.zeros(max(n, 1))
        self.spacing = float(np.median(self.seg_len)) if len(self.seg_len) else 0.15

    def _arc_speed(self, r: float) -> float:
        """Speed (m/s) at which a tight arc of radius ``r`` is walked: the arc yaw rate at that radius."""
        return min(SHARP_CURVE_SPEED, self.lim.yaw_rate_arc_max * max(r, self.lim.arc_radius_m))

    def _arc_ahead(self, dist: float) -> tuple[float, float]:
        """Radius (m) of a tight arc of the route within ``dist`` ahead of the walker, else 0; and how far ahead
        along the route it begins (m; 0 on the arc)."""
        hi = min(len(self.arc_r), self.idx + int(dist / max(self.spacing, 1e-3)) + 2)
        w = self.arc_r[self.idx : hi]
        if not len(w) or w.max() <= 0.0:
            return 0.0, 0.0
        j = self.idx + int(np.argmax(w > 0.0))
        return float(w.max()), float(self.s[min(j, len(self.s) - 1)] - self.s[self.idx])

    def _tight_mask(self, plan: PlanResult) -> np.ndarray:
        """Route samples on (or within ``TIGHT_PAD_M`` of) a stretch closer than the plan's clearance."""
        n = len(self.path)
        pc = plan.path_clearance
        if len(pc) != n or plan.hard_clearance_m >= plan.clearance_m:
            return np.zeros(n, dtype=bool)
        low = pc < plan.clearance_m - 0.01
        if not low.any():
            return low
        # dilate along the route by TIGHT_PAD_M of arc length
        s = self.s
        idx = np.nonzero(low)[0]
        lo = np.searchsorted(s, s[idx] - TIGHT_PAD_M, side="left")
        hi = np.searchsorted(s, s[idx] + TIGHT_PAD_M, side="right")
        mark = np.zeros(n + 1, dtype=np.int64)
        np.add.at(mark, lo, 1)
        np.add.at(mark, hi, -1)
        return np.cumsum(mark)[:n] > 0

    def _project(self, p: np.ndarray) -> float:
        """Advance the route index to the nearest point in a window ahead; returns the cross-track error."""
        n = len(self.path)
        lo = max(0, self.idx - 3)
        hi = min(n, self.idx + int(4.0 / max(self.spacing, 1e-3)) + 2)
        # not past the next waypoint still to visit: where the route doubles back from it (out to the waypoint
        # and back), the way back passes near the walker before it gets there, and the walker skipped it
        j = self.next_wp - self.plan_wp_offset
        ti = self.plan.target_index
        if self.next_wp < len(self.waypoints) and 0 <= j < len(ti):
            hi = max(lo + 1, min(hi, ti[j] + 1))
        w = self.path[lo:hi]
        d = np.hypot(w[:, 0] - p[0], w[:, 1] - p[1])
        k = int(np.argmin(d))
        self.idx = max(self.idx, lo + k)
        return float(d[k])

    def _lookahead_point(self, dist: float) -> tuple[np.ndarray, bool]:
        s_target = self.s[self.idx] + dist
        if s_target >= self.s[-1]:
            return self.path[-1], True
        j = int(np.searchsorted(self.s, s_target))
        j = min(max(j, 1), len(self.path) - 1)
        a, b = self.path[j - 1], self.path[j]
        f = (s_target - self.s[j - 1]) / max(self.s[j] - self.s[j - 1], 1e-9)
        return a + f * (b - a), False

    def _corner_speeds(
        self, turn: np.ndarray, ds: np.ndarray, on_arc: np.ndarray | None = None
    ) -> np.ndarray:
        """Speed (m/s) at which each route sample's curve can be walked, per bend of the route.

        A bend (a run of samples where the route turns) of total angle ``a`` over length ``l`` is walked at
        speed v on an arc of radius max(turn_radius, v / yaw_rate_walk_max) (what the gait can follow),
        which lies outside the route's own arc by at most ``CORNER_SLACK_M`` when its radius is at most
        l / a + CORNER_SLACK_M / (1 / cos(a / 2) - 1). So a slight bend (a fillet shrunk to a kink next to
        an obstacle) is walked at speed, and only a bend that needs a tighter arc than the gait's turning
        radius is walked at ``SHARP_CURVE_SPEED``.
        """
        lim = self.lim
        n = len(turn) + 2
        v = np.full(n, lim.v_max)
        bending = turn > 1e-6
        i = 0
        while i < len(turn):
            if not bending[i]:
                i += 1
                continue
            j = i
            while j + 1 < len(turn) and bending[j + 1]:
                j += 1
            a = float(turn[i : j + 1].sum())
            length = float(ds[i : j + 1].sum())
            sag = 1.0 / math.cos(min(0.5 * a, 1.5)) - 1.0
            r_ok = length / max(a, 1e-9) + CORNER_SLACK_M / max(sag, 1e-9)
            vc = (
                SHARP_CURVE_SPEED
                if r_ok < lim.turn_radius_m
                else min(lim.v_max, lim.yaw_rate_walk_max * r_ok)
            )
            # so sharp that it is turned on the spot (a waypoint's arc is walked instead): arrive slowly
            sharp = r_ok < lim.turn_radius_m and a > self.tip_enter
            if sharp and (on_arc is None or not on_arc[i + 1 : j + 2].any()):
                vc = TIP_CORNER_SPEED
            v[i + 1 : j + 2] = vc
            i = j + 1
        return v

    def _curve_speed(self) -> float:
        """Highest speed from which the walker can still slow for the curves of the next few metres."""
        lim = self.lim
        n = len(self.path)
        brake = CURVE_BRAKE * lim.accel
        window = max(3.0, lim.v_max**2 / (2.0 * brake) + 0.5)  # the whole way it takes to slow down
        hi = min(n, self.idx + int(window / max(self.spacing, 1e-3)) + 1)
        if hi <= self.idx + 1:
            return lim.v_max
        vc = self.v_curve[self.idx : hi]
        ahead = self.s[self.idx : hi] - self.s[self.idx]
        v_ok = np.sqrt(vc**2 + 2.0 * brake * ahead)
        return float(min(lim.v_max, v_ok.min()))

    def _replan(self, t: float, p: np.ndarray, heading: float) -> bool:
        if not self.allow_replan or t - self.last_replan < self.replan_interval:
            return False
        self.last_replan = t
        res = plan_route(
            p, heading, self.goal, self.waypoints[self.next_wp :], self.omap, self.clearance,
            tolerance_m=self.tol, turn_radius_m=self.lim.turn_radius_m, body_radius_m=self.lim.half_width_m,
            hard_clearance_m=self.hard_clearance, prefer_ratio=self.prefer_ratio,
            waypoint_arc_radius_m=self.lim.arc_radius_m,
        )  # fmt: skip
        if res.ok:
            self.n_replans += 1
            self._set_plan(res)
            return True
        return False

    def _path_ahead_blocked(self, ids: np.ndarray, cur_clear: float = math.inf) -> bool:
        """True if the next ``ahead_m`` of the route come within half-width + 0.05 m of obstacles ``ids``."""
        hi = min(len(self.path), self.idx + int(self.ahead_m / max(self.spacing, 1e-3)) + 1)
        seg = self.path[self.idx : hi]
        if len(seg) == 0:
            return False
        # (a walker already closer than that, e.g. starting next to a wall, only needs to not get closer)
        need = min(self.lim.half_width_m + 0.05, max(0.0, cur_clear - 0.02))
        for oid in ids.tolist():
            poly = self.omap.polys[oid]
            bb = self.omap.bbox[oid]
            m = (
                (seg[:, 0] > bb[0] - need)
                & (seg[:, 0] < bb[2] + need)
                & (seg[:, 1] > bb[1] - need)
                & (seg[:, 1] < bb[3] + need)
            )
            if m.any() and float(signed_distance(seg[m], poly).min()) < need:
                return True
        return False

    # -- the virtual sensor -----------------------------------------------------------------------------
    def sense(self, p: np.ndarray, heading: float):
        """Obstacles near the walker: ``(ids (k,), phi (k,) rad, r (k,) m to the surface)``."""
        ids, d, closest = self.omap.distances(p, self.sense_r)
        if len(ids) == 0:
            return ids, np.zeros(0), np.zeros(0)
        phi, _ = bearing_range(closest, p, heading)
        return ids, np.atleast_1d(phi), d

    def _edge_bearings(self, oid: int, p: np.ndarray, heading: float) -> tuple[float, float]:
        """Bearings (rad, walker frame) that pass obstacle ``oid`` on its left / right with room to spare."""
        q = world_to_walker(self.omap.polys[oid], p, heading)
        ang = np.arctan2(q[:, 1], q[:, 0])
        rng = np.maximum(np.hypot(q[:, 0], q[:, 1]), 1e-6)
        pad = np.arcsin(np.clip((self.lim.half_width_m + 0.15) / rng, 0.0, 1.0))
        return float(np.max(ang + pad)), float(np.min(ang - pad))

    def _easier_side(self, oid: int, p: np.ndarray, heading: float, phi_target: float) -> int:
        left, right = self._edge_bearings(oid, p, heading)
        return 1 if abs(left - phi_target) <= abs(right - phi_target) else -1

    def _line_clear(self, oid: int, p: np.ndarray, target: np.ndarray) -> bool:
        """True if the straight walk from p to target keeps half-width + 0.1 m from obstacle ``oid``."""
        poly = self.omap.polys[oid]
        d = segment_segment_distance(p, target, poly, np.roll(poly, -1, axis=0))
        return float(d.min()) >= self.lim.half_width_m + 0.1

    def _steering_heading(self, heading: float, dt: float) -> float:
        """The heading the walk is steered on: a complementary filter of command and measurement.

        The gait turns its footsteps towards the integral of the commanded yaw rate, and the trunk follows
        a step or two later, swaying with every step. Steering on that measurement closes the loop around
        half a second of delay: at walking speed the yaw commands then swing from side to side with growing
        amplitude and the sideways balance steps that follow can throw the walker over or into an obstacle.
        So the commanded yaw rate is integrated at once (the turn the gait has been asked for) and the
        estimate is pulled towards the measured heading at ``heading_blend_rate`` (drift, pushes,
        turns the gait could not follow). On the spot (and before, while slowing for it) the measurement is
        used as it is.
        """
        if self.heading_blend <= 0.0 or self.heading_est is None or self.tip:
            self.heading_est = float(heading)
        else:
            pred = self.heading_est + self.w_cmd * dt
            k = min(1.0, self.heading_blend * dt)
            self.heading_est = wrap_angle(pred + k * wrap_angle(heading - pred))
        return self.heading_est

    # -- the control step -------------------------------------------------------------------------------
    def command(
        self,
        t: float,
        x: float,
        y: float,
        heading_rad: float,
        speed_now: float,
        body_speed: float | None = None,
    ) -> NavCommand:
        """One control step. ``t`` in s, pose in world metres / rad (CCW from +x), ``speed_now`` (the gait's speed
        set point) in m/s; ``body_speed``, the body's measured speed (m/s; the simulation's is the larger of its speed
        along its heading and its sideways drift), when known: a turn on the spot waits, stepping in place (mode
        "settle"), until it is under TIP_BODY_SPEED."""
        lim = self.lim
        dt = 0.0 if self.t_prev is None else max(0.0, t - self.t_prev)
        if self.t_prev is None:
            self.v_cmd = max(0.0, float(speed_now))
        self.t_prev = t
        p = np.array([x, y], dtype=float)
        v_now = max(0.0, float(speed_now))
        heading_rad = self._steering_heading(heading_rad, dt)
        self._r_turn, self._w_max = lim.turn_radius_m, lim.yaw_rate_walk_max

        while (
            self.next_wp < len(self.waypoints) and np.hypot(*(self.waypoints[self.next_wp] - p)) <= self.tol
        ):
            self.next_wp += 1
        d_goal = float(np.hypot(*(self.goal - p)))
        if self.done or (self.next_wp >= len(self.waypoints) and d_goal <= self.tol):
            self.done = True
            return self._out(0.0, 0.0, "done", dt, v_now)
        if len(self.path) < 2:
            if not self._replan(t, p, heading_rad) or len(self.path) < 2:
                return self._out(0.0, 0.0, "stop", dt, v_now)

        # off the route, or walked past the next waypoint without getting within tolerance (e.g. after a push:
        # the route is followed no further than that waypoint, so the walker gets off it): replan, which routes
        # through the waypoint again
        e = self._project(p)
        if e > self.off_path:
            self._replan(t, p, heading_rad)
            self._project(p)

        look = 0.6 + 0.5 * v_now
        # a tight arc ahead (a sharp waypoint corner): steered on a short lookahead (ARC_LOOKAHEAD x the
        # arc's radius: the target then lies ~40 deg off the heading on the arc, pure pursuit's curvature is
        # the arc's) with the arc's yaw rate, at the arc's speed. While the arc still lies ahead the target is as
        # far into it, not that close to the walker: steered on the short lookahead along the straight before
        # it, a few cm off the route swung the walker at the arc's yaw rate (0.9 rad/s at 1 m/s, first away from
        # the turn), and characters under 1.7 m fell at the corner (the 1.4 m man, 1.6 m man and 1.62 m woman each
        # in 4 of their 8 walks of waypoints_0 / waypoints_1, seeds 0-3; none now)
        r_arc, d_arc = self._arc_ahead(look)
        if r_arc > 0.0:
            look = min(look, d_arc + ARC_LOOKAHEAD * r_arc)
        self._r_turn = r_arc if r_arc > 0.0 else lim.turn_radius_m
        self._w_max = lim.yaw_rate_arc_max if r_arc > 0.0 else lim.yaw_rate_walk_max
        target, at_end = self._lookahead_point(look)
        if self.next_wp >= len(self.waypoints):
            remaining = (
                self.s[-1]
                - self.s[self.idx]
                + float(np.hypot(*(self.path[min(self.idx, len(self.path) - 1)] - p)))
            )
        else:
            remaining = 1e9
        rel = world_to_walker(target, p, heading_rad)
        phi = math.atan2(rel[1], rel[0])
        dist_t = math.hypot(rel[0], rel[1])

        # ---- virtual sensor: the obstacles near the walker (spatial index only)
        ids, phis, rs = self.sense(p, heading_rad)
        cur_clear = float(rs.min()) if len(rs) else math.inf
        if len(ids) and self._path_ahead_blocked(ids, cur_clear):
            if self._replan(t, p, heading_rad):
                self._project(p)
                target, at_end = self._lookahead_point(look)
                rel = world_to_walker(target, p, heading_rad)
                phi = math.atan2(rel[1], rel[0])
                dist_t = math.hypot(rel[0], rel[1])
                self.avoid_side = 0
                self.avoid_obstacle = -1
        # the paper's avoidance: an obstacle in the walking corridor closer than avoid_r, while the route
        # ahead is blocked (no replan possible): pass it on the easier side, committed until clear
        blocking = -1
        best_r = math.inf
        # "found" distance: what it takes to slow down and bend around at the gait's turning radius
        avoid_r = (
            self.avoid_r_fixed if self.avoid_r_fixed is not None else lim.half_width_m + 0.5 + 1.2 * v_now
        )
        for oid, ph, r in zip(ids.tolist(), phis.tolist(), rs.tolist(), strict=True):
            lateral = abs(r * math.sin(ph))
            if r < avoid_r and abs(ph) < math.radians(60) and lateral < lim.half_width_m + 0.1 and r < best_r:
                if self._path_ahead_blocked(np.array([oid]), cur_clear):
                    blocking, best_r = oid, r
        if blocking >= 0 and self.avoid_side == 0:
            self.avoid_side = self._easier_side(blocking, p, heading_rad, phi)
            self.avoid_obstacle = blocking
        phi_avoid = phi
        if self.avoid_side != 0:
            # committed: steer along the obstacle's tangent on the chosen side until the line to the
            # target is clear of it (no switching sides meanwhile)
            if self._line_clear(self.avoid_obstacle, p, target):
                self.avoid_side = 0
                self.avoid_obstacle = -1
            else:
                left, right = self._edge_bearings(self.avoid_obstacle, p, heading_rad)
                phi_avoid = max(phi, left) if self.avoid_side > 0 else min(phi, right)

        # ---- turning on the spot (targets beside / behind; or an obstacle too close to walk around)
        R = self._r_turn
        avoiding = self.avoid_side != 0
        on_arc = r_arc > 0.0 and not avoiding
        phi_e = phi_avoid if avoiding else phi
        inside_circle = (
            rel[0] ** 2 + (abs(rel[1]) - R) ** 2 < R**2 and dist_t > 0.05 and not avoiding and not on_arc
        )
        tip_enter = self.tip_enter + (ARC_TIP_EXTRA if on_arc else 0.0)
        if not self.tip and (abs(phi_e) > tip_enter or (inside_circle and abs(phi_e) > self.fov)):
            self.tip = True
        if self.tip and abs(phi_e) < self.tip_exit:
            self.tip = False
        if not self.tip:
            self.tip_turning = False
            self.settle_since = None
        if self.tip:
            # first slow down (at the acceleration limit), turning
            if self.v_cmd > 0.0 or v_now > 0.05:
                w = math.copysign(min(self._w_max, v_now / R), phi_e)
                return self._out(0.0, w, "avoid" if avoiding else "turn", dt, v_now)
            # then step in place until the body itself has slowed down (the set point leads it: turned from
            # 0.4 m/s the step turns threw the walker over), for at most TIP_SETTLE_MAX_S
            if not self.tip_turning and body_speed is not None and body_speed >= TIP_BODY_SPEED:
                if self.settle_since is None:
                    self.settle_since = t
                if t - self.settle_since < TIP_SETTLE_MAX_S:
                    return self._out(0.0, 0.0, "settle", dt, v_now)
            self.tip_turning = True
            w = math.copysign(min(lim.yaw_rate_turn_max, 2.5 * abs(phi_e)), phi_e)
            return self._out(0.0, w, "turn_in_place", dt, v_now, turn=phi_e)

        # ---- speed
        v_des = lim.v_max
        v_des = min(v_des, self._curve_speed())
        if remaining < 1e8:
            stop_d = max(0.0, remaining - 0.5 * self.tol)
            v_des = min(v_des, max(0.15, math.sqrt(2.0 * 0.7 * lim.accel * stop_d)))
        mode = "arc" if on_arc else "walk"
        if abs(phi_e) > self.fov and not on_arc:
            mode = "turn"
            v_des = min(v_des, max(0.35, lim.v_max * math.cos(abs(phi_e))))
        if avoiding:
            mode = "avoid"
            v_des = min(v_des, 0.6)

        # ---- yaw rate
        w_lim = min(self._w_max, v_now / R)
        if mode == "avoid":
            w = max(-w_lim, min(w_lim, 2.0 * max(v_now, 0.1) * phi_avoid))
        elif mode == "turn":
            w = math.copysign(w_lim, phi)
        else:
            if mode == "walk" and cur_clear >= LOOKAHEAD_CLEAR_M:
                # in the open and where the route runs straight on, steered on the longer lookahead (LOOKAHEAD_*)
                far, _ = self._lookahead_point(LOOKAHEAD_M + LOOKAHEAD_S * v_now)
                i = min(self.idx, len(self.path) - 2)
                tx, ty = self.path[i + 1] - self.path[i]
                cx, cy = far - self.path[i]
                if abs(math.atan2(tx * cy - ty * cx, tx * cx + ty * cy)) < LOOKAHEAD_BEND_RAD:
                    rel = world_to_walker(far, p, heading_rad)
                    phi, dist_t = math.atan2(rel[1], rel[0]), math.hypot(rel[0], rel[1])
            kappa = _pursuit_curvature(phi, dist_t)
            w = max(-w_lim, min(w_lim, max(v_now, 0.1) * kappa))
            if self._from_rest:
                # setting off from standing at the gait's start speed (WalkerLimits.start_mps), less where the
                # route curves at once: nothing where that speed would turn at START_YAW_RPS or more (steered on
                # the lookahead of that speed)
                v0 = lim.start_mps
                rel0 = world_to_walker(self._lookahead_point(0.6 + 0.5 * v0)[0], p, heading_rad)
                k0 = _pursuit_curvature(math.atan2(rel0[1], rel0[0]), math.hypot(rel0[0], rel0[1]))
                self._start_v = v0 * max(0.0, 1.0 - v0 * abs(k0) / START_YAW_RPS)
        return self._out(v_des, w, mode, dt, v_now)

    def _out(
        self, v_des: float, w: float, mode: str, dt: float, v_now: float, turn: float | None = None
    ) -> NavCommand:
        lim = self.lim
        v_des = min(max(v_des, 0.0), lim.v_max)
        dv = lim.accel * dt
        base = self.v_cmd
        if self._from_rest:
            # the walk's first command: setting off from standing, the gait's first step is its own ramp
            self._from_rest = False
            if mode == "walk" and base <= 0.0:
                base = min(v_des, self._start_v)
        v = min(max(v_des, base - dv), base + dv) if dt > 0 else min(v_des, max(base, v_now))
        if mode == "turn_in_place":
            v = 0.0
        elif mode in ("done", "stop"):
            v = max(0.0, base - dv) if dt > 0 else 0.0
        self.v_cmd = v
        if mode != "turn_in_place":
            w_max = min(self._w_max, v_now / self._r_turn)
            w = max(-w_max, min(w_max, w))
        self.w_cmd = float(w)
        return NavCommand(float(v), float(w), mode, mode == "done", None if turn is None else float(turn))


def heading_error(a: float, b: float) -> float:
    """Signed smallest difference a - b of two headings (rad)."""
    return wrap_angle(a - b)


def half_width_for_height(height_m: float) -> float:
    """Half the walker's width (shoulders with arms hanging, m) for a body height: ~0.143 x height."""
    return 0.143 * float(height_m)


def make_navigator(
    scenario,
    *,
    margin_m: float = 0.15,
    limits: WalkerLimits | None = None,
    omap: ObstacleMap | None = None,
    hard_margin_m: float | None = None,
    prefer_ratio: float = 1.04,
) -> tuple[Navigator | None, PlanResult, ObstacleMap]:
    """Plan a scenario's route and build its Navigator: ``(navigator or None, plan, map)``.

    ``scenario`` is a :class:`walker_addon.core.scenario.Scenario` with a goal. The clearance is the
    walker's half-width (from its height) plus ``margin_m``; ``v_max`` is the walker's speed. With
    ``hard_margin_m`` (< ``margin_m``) the route may come down to half-width + ``hard_margin_m`` in gaps
    that would otherwise cost a long detour (see :func:`plan_route`), and is walked slowly there. When the
    plan is not ok (unreachable), the navigator is None and ``plan.message`` says why. ``prefer_ratio``
    is :func:`plan_route`'s (the preferred, wider route is taken if at most that much longer).
    """
    if scenario.goal is None:
        raise ValueError("make_navigator needs a scenario with a goal")
    hw = half_width_for_height(scenario.walker.height_m)
    lim = limits or WalkerLimits(v_max=scenario.walker.speed_mps, half_width_m=hw)
    omap = omap or ObstacleMap(scenario.obstacles)
    clearance = lim.half_width_m + margin_m
    hard = None if hard_margin_m is None else lim.half_width_m + hard_margin_m
    goal = scenario.goal.position
    plan = plan_route(
        scenario.start.position, math.radians(scenario.start.heading_deg), goal, scenario.waypoints, omap,
        clearance, tolerance_m=scenario.goal.tolerance_m, body_radius_m=lim.half_width_m,
        turn_radius_m=0.9 * lim.turn_radius_m, hard_clearance_m=hard, prefer_ratio=prefer_ratio,
        waypoint_arc_radius_m=lim.arc_radius_m,
    )  # fmt: skip
    if not plan.ok:
        return None, plan, omap
    nav = Navigator(
        plan, goal, scenario.goal.tolerance_m, omap, lim, waypoints=scenario.waypoints, clearance_m=clearance,
        hard_clearance_m=hard, prefer_ratio=prefer_ratio,
    )  # fmt: skip
    return nav, plan, omap
