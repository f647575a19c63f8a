"""Gait: human timing, step length and cadence, the 13 key foot positions per cycle, and the phase clock.

Timing (Chen & Li 2003; Perry): stance about 60 % of the gait cycle, swing about 40 %, double support
about 10 % at each end (so each *step*, half a cycle, is 20 % double support then 80 % single support).
Step length grows with speed and leg length like a human's (Schwartz 2008: 0.76 leg lengths at the
self-selected Froude number 0.18), scaled by the dimensionless speed to the power 1/2; cadence follows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

G = 9.81
N_KEYS = 13  # representative foot positions per gait cycle (the paper's 13)
STANCE_FRACTION = 0.6
DOUBLE_SUPPORT_FRACTION = 0.1  # of the cycle, at each end of stance
FROUDE_PREFERRED = 0.18
STEP_LEN_PREFERRED = 0.76  # leg lengths, at the preferred Froude number
MIN_STEP_TIME_S = 0.45
MAX_STEP_TIME_S = 0.65  # slow walks step more often (long steps let the sideways sway grow)
# A stride asked longer than the norm (length_scale > 1) is at most this many leg lengths (and never shorter than the
# norm): the walker's real steps stay under ~0.72 leg lengths whatever it is asked for, and plans of 0.85-1.04 leg
# lengths (1.3 x the norm at 1.3-1.5 m/s) left it 15-35 % slower than asked and falling (docs/method.md, "Long
# strides").
STRIDE_MAX_L = 0.8
HORIZONTAL_END = 0.8  # swing fraction by which the foot has come forward (it then sets down)


@dataclass(frozen=True)
class StepPlan:
    step_length_m: float  # heel-to-heel distance between successive feet, along the walk
    step_time_s: float  # half a gait cycle
    double_support_s: float  # at the start of each step

    @property
    def cadence_spm(self) -> float:
        return 60.0 / self.step_time_s


def step_plan(speed_mps: float, leg_length_m: float, length_scale: float = 1.0) -> StepPlan:
    """Human step length and timing for a walking speed (0 = stepping in place)."""
    v = max(0.0, speed_mps)
    v_hat = v / math.sqrt(G * leg_length_m)
    v_pref = math.sqrt(FROUDE_PREFERRED)
    s_norm = STEP_LEN_PREFERRED * leg_length_m * math.sqrt(max(v_hat, 1e-9) / v_pref)
    s = s_norm * length_scale
    if length_scale > 1.0:
        s = max(s_norm, min(s, STRIDE_MAX_L * leg_length_m))
    if v > 1e-6:
        t = min(MAX_STEP_TIME_S, max(MIN_STEP_TIME_S, s / v))
    else:
        t = 0.55 * math.sqrt(leg_length_m / 0.93)
    s = v * t
    # double support shrinks a little as speed rises (Perry): 12 % of the cycle slow, 8 % fast
    ds_frac = min(0.12, max(0.08, 0.1 - 0.04 * (v_hat - v_pref)))
    return StepPlan(step_length_m=s, step_time_s=t, double_support_s=2.0 * t * ds_frac)


def speed_for_step_time(step_time_s: float, leg_length_m: float) -> float:
    """The walking speed (m/s) whose human step (:func:`step_plan`, at the norm's step length) takes ``step_time_s``:
    faster walks step quicker."""
    # v = s / t with the norm's s = STEP_LEN_PREFERRED L sqrt(v / (v_unit v_pref)): v = k sqrt(v / (v_unit v_pref))
    k = STEP_LEN_PREFERRED * leg_length_m / step_time_s
    return k * k / (math.sqrt(G * leg_length_m) * math.sqrt(FROUDE_PREFERRED))


def min_jerk(u: float) -> float:
    u = min(1.0, max(0.0, u))
    return u * u * u * (10.0 + u * (-15.0 + 6.0 * u))


def swing_keys(lift_xy, land_xy, lift_z: float, land_z: float, clearance: float):
    """The swing part of the 13 key positions: 5 of them (lift-off, rise, top, descent, touch-down) at
    swing fractions 0, 1/4, 1/2, 3/4, 1. The other 8 keys of the cycle are the planted stance foot.
    Returns a list of (u, x, y, z)."""
    out = []
    for u, s, h in _SWING_KEY_SHAPE:
        x = lift_xy[0] + (land_xy[0] - lift_xy[0]) * s
        y = lift_xy[1] + (land_xy[1] - lift_xy[1]) * s
        z = lift_z + (land_z - lift_z) * s + clearance * h
        out.append((u, x, y, z))
    return out


# the swing keys' shares of the swing (u), of the way forward (s) and of the clearance (h)
_SWING_KEY_SHAPE = tuple(
    (k / 4.0, min_jerk(k / 4.0 / HORIZONTAL_END), h)
    for k, h in ((0, 0.0), (1, 0.75), (2, 1.0), (3, 0.6), (4, 0.0))
)


def _catmull(p0: float, p1: float, p2: float, p3: float, t: float) -> float:
    t2 = t * t
    return 0.5 * (
        2 * p1 + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 + (-p0 + 3 * p1 - 3 * p2 + p3) * t2 * t
    )


def interpolate_xy(keys, u: float) -> tuple[float, float]:
    """Smooth (Catmull-Rom) interpolation of the swing keys' horizontal positions at swing fraction ``u`` in
    [0, 1]; the end keys are repeated."""
    u = min(1.0, max(0.0, u))
    n = len(keys) - 1
    i = min(n - 1, int(u * n))
    t = u * n - i
    p0, p1, p2, p3 = keys[max(0, i - 1)], keys[i], keys[i + 1], keys[min(n, i + 2)]
    return _catmull(p0[1], p1[1], p2[1], p3[1], t), _catmull(p0[2], p1[2], p2[2], p3[2], t)
