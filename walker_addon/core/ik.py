"""The paper's analytic leg IK (SPEC.md, "Walking") and arm forward kinematics.

The leg is hip yaw (z) -> hip roll (x) -> hip pitch (y) -> knee pitch (y) -> ankle pitch (y) -> ankle
roll (x), with the three hip axes meeting at the hip joint centre and the two ankle axes at the ankle
joint centre. For that chain the paper's closed form (its theta1..theta6) generalises to any foot
orientation (Kajita et al., "Introduction to Humanoid Robotics", 2.5): the knee from the triangle
hip-knee-ankle (the paper's beta), ankle pitch and roll from the hip seen from the foot (its alpha, phi),
and the hip's three angles from what remains of the foot's rotation (its theta1, theta2, theta5). With the
foot's rotation flat and pointing along ``a`` this is exactly the paper's construction: the ankle reaches
P3, the foot points along ``a`` and the sole is parallel to the ground.

Angles returned are in the model's qpos convention (see :mod:`walker_addon.core.character`). The solver
never raises on an unreachable target: it returns the nearest pose with ``reachable=False``.

Everything is plain ``math`` on 3-tuples: this runs twice per control tick, where numpy's per-call
overhead would dominate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]  # row-major

# internal (Kajita) angle -> qpos sign, per side, in LEG_JOINTS order: yaw, roll, pitch, knee, ankle p, r
_SIGN = {"l": (1.0, 1.0, -1.0, 1.0, -1.0, 1.0), "r": (-1.0, -1.0, -1.0, 1.0, -1.0, -1.0)}


def rot_x(a: float) -> Mat3:
    c, s = math.cos(a), math.sin(a)
    return ((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c))


def rot_y(a: float) -> Mat3:
    c, s = math.cos(a), math.sin(a)
    return ((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c))


def rot_z(a: float) -> Mat3:
    c, s = math.cos(a), math.sin(a)
    return ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))


def rot_zy(yaw: float, pitch: float) -> Mat3:
    """``matmul(rot_z(yaw), rot_y(pitch))`` with the same arithmetic (bit for bit), without the calls (the
    control loop builds a few per tick)."""
    cz, sz = math.cos(yaw), math.sin(yaw)
    cy, sy = math.cos(pitch), math.sin(pitch)
    nz, ny = -sz, -sy
    return (
        (cz * cy + nz * 0.0 + 0.0 * ny, cz * 0.0 + nz * 1.0 + 0.0 * 0.0, cz * sy + nz * 0.0 + 0.0 * cy),
        (sz * cy + cz * 0.0 + 0.0 * ny, sz * 0.0 + cz * 1.0 + 0.0 * 0.0, sz * sy + cz * 0.0 + 0.0 * cy),
        (0.0 * cy + 0.0 * 0.0 + 1.0 * ny, 0.0 * 0.0 + 0.0 * 1.0 + 1.0 * 0.0, 0.0 * sy + 0.0 * 0.0 + 1.0 * cy),
    )


def matmul(a: Mat3, b: Mat3) -> Mat3:
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = a
    (b00, b01, b02), (b10, b11, b12), (b20, b21, b22) = b
    return (
        (
            a00 * b00 + a01 * b10 + a02 * b20,
            a00 * b01 + a01 * b11 + a02 * b21,
            a00 * b02 + a01 * b12 + a02 * b22,
        ),
        (
            a10 * b00 + a11 * b10 + a12 * b20,
            a10 * b01 + a11 * b11 + a12 * b21,
            a10 * b02 + a11 * b12 + a12 * b22,
        ),
        (
            a20 * b00 + a21 * b10 + a22 * b20,
            a20 * b01 + a21 * b11 + a22 * b21,
            a20 * b02 + a21 * b12 + a22 * b22,
        ),
    )


def transpose(a: Mat3) -> Mat3:
    return ((a[0][0], a[1][0], a[2][0]), (a[0][1], a[1][1], a[2][1]), (a[0][2], a[1][2], a[2][2]))


def matvec(a: Mat3, v: Vec3) -> Vec3:
    return (
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    )


@dataclass(frozen=True)
class LegIKResult:
    """``angles``: (6,) radians in qpos convention, order hip yaw, hip roll, hip pitch, knee, ankle pitch,
    ankle roll. ``reachable``: the ankle target was within the leg's reach (otherwise the leg points at it,
    as far as it goes). ``reach_error_m``: how far the returned pose's ankle is from the target."""

    angles: tuple[float, float, float, float, float, float]
    reachable: bool
    reach_error_m: float


def leg_ik(ankle: Vec3, foot_rot: Mat3, thigh: float, shank: float, side: str) -> LegIKResult:
    """Joint angles that put the ankle joint centre at ``ankle`` (metres, in the hip frame: origin at the
    hip joint centre, axes of the pelvis; z up, x forward) with the foot rotated by ``foot_rot`` (3x3,
    foot frame -> hip frame; identity = sole parallel to the pelvis's xy plane, toes along +x)."""
    if side not in _SIGN:
        raise ValueError(f"side must be 'l' or 'r', got {side!r}")
    angles, C, Cc = _solve(ankle, foot_rot, thigh, shank, _SIGN[side])
    reachable = abs(thigh - shank) <= C <= thigh + shank
    err = 0.0 if reachable else abs(C - Cc)
    return LegIKResult(angles, reachable, err)


def leg_ik_angles(
    ankle: Vec3, foot_rot: Mat3, thigh: float, shank: float, side: str
) -> tuple[float, float, float, float, float, float]:
    """:func:`leg_ik`'s angles alone (the control loop's fast path: no result object)."""
    return _solve(ankle, foot_rot, thigh, shank, _SIGN[side])[0]


def _solve(ankle: Vec3, F: Mat3, A: float, B: float, sg) -> tuple:
    # the hip seen from the ankle, in the foot's frame: r = F^T (-ankle)
    v0, v1, v2 = -ankle[0], -ankle[1], -ankle[2]
    (f00, f01, f02), (f10, f11, f12), (f20, f21, f22) = F
    r0 = f00 * v0 + f10 * v1 + f20 * v2
    r1 = f01 * v0 + f11 * v1 + f21 * v2
    r2 = f02 * v0 + f12 * v1 + f22 * v2
    C = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    # clamps written out (the same values as min/max, cheaper in the control loop)
    lo, hi = abs(A - B) + 1e-12, A + B
    Cc = lo if C < lo else (hi if C > hi else C)
    c_knee = (Cc * Cc - A * A - B * B) / (2.0 * A * B)
    q_knee = math.acos(-1.0 if c_knee < -1.0 else (1.0 if c_knee > 1.0 else c_knee))
    s_a = A * math.sin(math.pi - q_knee) / Cc
    alpha = math.asin(-1.0 if s_a < -1.0 else (1.0 if s_a > 1.0 else s_a))
    q_ap = -math.atan2(r0, math.copysign(math.sqrt(r1 * r1 + r2 * r2), r2)) - alpha
    q_ar = math.atan2(r1, r2)
    if q_ar > math.pi / 2:
        q_ar -= math.pi
    elif q_ar < -math.pi / 2:
        q_ar += math.pi
    # R = F rot_x(-q_ar) rot_y(-q_knee - q_ap); only the entries the hip angles need (same arithmetic as matmul)
    cx, sx = math.cos(-q_ar), math.sin(-q_ar)
    m00 = f00 * 1.0 + f01 * 0.0 + f02 * 0.0
    m01 = f00 * 0.0 + f01 * cx + f02 * sx
    m02 = f00 * 0.0 + f01 * -sx + f02 * cx
    m10 = f10 * 1.0 + f11 * 0.0 + f12 * 0.0
    m11 = f10 * 0.0 + f11 * cx + f12 * sx
    m20 = f20 * 1.0 + f21 * 0.0 + f22 * 0.0
    m21 = f20 * 0.0 + f21 * cx + f22 * sx
    m22 = f20 * 0.0 + f21 * -sx + f22 * cx
    cy, sy = math.cos(-q_knee - q_ap), math.sin(-q_knee - q_ap)
    R01 = m00 * 0.0 + m01 * 1.0 + m02 * 0.0
    m12 = f10 * 0.0 + f11 * -sx + f12 * cx
    R11 = m10 * 0.0 + m11 * 1.0 + m12 * 0.0
    R20 = m20 * cy + m21 * 0.0 + m22 * -sy
    R21 = m20 * 0.0 + m21 * 1.0 + m22 * 0.0
    R22 = m20 * sy + m21 * 0.0 + m22 * cy
    q_yaw = math.atan2(-R01, R11)
    q_roll = math.atan2(R21, -R01 * math.sin(q_yaw) + R11 * math.cos(q_yaw))
    q_hp = math.atan2(-R20, R22)
    angles = (
        sg[0] * q_yaw,
        sg[1] * q_roll,
        sg[2] * q_hp,
        sg[3] * q_knee,
        sg[4] * q_ap,
        sg[5] * q_ar,
    )
    return angles, C, Cc


def leg_fk(angles, thigh: float, shank: float, side: str) -> tuple[Vec3, Mat3]:
    """Ankle position and foot rotation in the hip frame for qpos-convention leg ``angles`` (6,)."""
    sg = _SIGN[side]
    q = [s * a for s, a in zip(sg, angles, strict=True)]
    r_hip = matmul(matmul(rot_z(q[0]), rot_x(q[1])), rot_y(q[2]))
    knee = matvec(r_hip, (0.0, 0.0, -thigh))
    r_knee = matmul(r_hip, rot_y(q[3]))
    s = matvec(r_knee, (0.0, 0.0, -shank))
    ankle = (knee[0] + s[0], knee[1] + s[1], knee[2] + s[2])
    foot = matmul(matmul(r_knee, rot_y(q[4])), rot_x(q[5]))
    return ankle, foot


def leg_ik_paper(p3: Vec3, a: tuple[float, float], thigh: float, shank: float, side: str) -> LegIKResult:
    """The paper's form: ankle target ``p3`` in the hip frame and a horizontal direction ``a`` the foot
    should point along; the sole is kept parallel to the ground (the hip frame's xy plane)."""
    yaw = math.atan2(a[1], a[0])
    return leg_ik(p3, rot_z(yaw), thigh, shank, side)


def arm_fk(shoulder_pitch: float, shoulder_roll: float, elbow: float, upper: float, fore: float, side: str):
    """Elbow and wrist positions (shoulder frame, metres) for the arm's joint angles (qpos convention).
    The arms are driven by forward kinematics: the gait sets these angles directly."""
    m = 1.0 if side == "l" else -1.0
    r_sh = matmul(rot_y(-shoulder_pitch), rot_x(m * shoulder_roll))
    e = matvec(r_sh, (0.0, 0.0, -upper))
    r_el = matmul(r_sh, rot_y(-elbow))
    w = matvec(r_el, (0.0, 0.0, -fore))
    return np.array(e), np.array([e[0] + w[0], e[1] + w[1], e[2] + w[2]])
