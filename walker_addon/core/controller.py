"""The walking controller: phase clock -> foot targets -> leg IK -> joint servo targets, with balance.

One call of :meth:`WalkController.update` per control tick reads the measured state (torso pose, centre
of mass and its velocity, feet, contacts) and returns the 20 servo targets. The physics is honest: only
the joint servos act; balance comes from where the feet are put and how the joints are driven.

Balance (the paper had none; SPEC.md "What the paper could not do"):
- Foot placement on the divergent component of motion (the inverted pendulum's capture point,
  xi = com + v / omega): the swing foot is placed where the predicted capture point at touch-down, less
  the offset of a steady gait of the commanded speed and width, says it must go (Englsberger 2015; the
  idea behind Coros 2010's inverted-pendulum placement and SIMBICON's c_d, c_v feedback).
- Torso kept upright through the stance hip (SIMBICON): the stance leg's IK is solved for the pelvis at
  its desired attitude and height, so stance hip servos rotate the trunk back to upright.
- Swing leg in the world frame: its IK is solved against the measured pelvis, so the foot goes where
  it was planned whatever the trunk does.
- Velocity and weight-shift feedback on the pelvis through the stance legs (virtual force, Coros 2010),
  limited to a few centimetres of target offset.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .anthropometry import Body
from .character import servo_gains
from .gait import StepPlan, interpolate_keys, min_jerk, step_plan, swing_keys
from .ik import Mat3, leg_ik, matmul, matvec, rot_y, rot_z, transpose

G = 9.81
START_SHIFT_S = 0.6  # the first double support: weight shift onto the first stance foot
START_SHIFT_FRACTION = 0.6  # capture point at this share of the way to the first stance foot
LATERAL_MARGIN = 0.3  # leg lengths: capture-point offset of the lateral foot placement
COP_FORWARD = 0.03  # m ahead of the ankle: nominal centre of pressure in single support
PUSH_OFF = 0.08  # m: trailing foot's centre of pressure ahead of its ankle in double support
MIN_STEP_WIDTH = 0.03  # m between the ankle lines: feet may come close (a balance step), never cross


PLACEMENT = 1  # 0: capture point, 1: Raibert
K_HALF = 0.5
K_V = 0.15
LAT_W = 1.0
K_LAT = 0.3
SWING_FF = 1.0
YAW_KD = 0.3
TRAIL_STIFF = 1.0
MEASURED_FOOT_YAW = 1  # share of the swing leg's velocity feed-forward
TORSO_DAMPING = 0.9  # damping ratio of the trunk's attitude servo through the stance hip


def rotvec(wx: float, wy: float, wz: float) -> Mat3:
    """Rotation matrix of a rotation vector (Rodrigues)."""
    th = math.sqrt(wx * wx + wy * wy + wz * wz)
    if th < 1e-12:
        return ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    x, y, z = wx / th, wy / th, wz / th
    c, s = math.cos(th), math.sin(th)
    C = 1.0 - c
    return (
        (c + x * x * C, x * y * C - z * s, x * z * C + y * s),
        (y * x * C + z * s, c + y * y * C, y * z * C - x * s),
        (z * x * C - y * s, z * y * C + x * s, c + z * z * C),
    )


def wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def yaw_of(R: Mat3) -> float:
    return math.atan2(R[1][0], R[0][0])


@dataclass
class Measured:
    """State read from the simulation at a control tick (world frame, metres, radians, seconds)."""

    t: float
    pelvis_pos: tuple[float, float, float]
    pelvis_rot: Mat3
    com: tuple[float, float, float]
    com_vel: tuple[float, float, float]
    ankle_pos: dict[str, tuple[float, float, float]]  # 'l' / 'r' ankle joint centres
    foot_yaw: dict[str, float]
    contact: dict[str, bool]
    joint_q: dict[str, float]  # ankle joint angles (qpos convention) by joint name
    joint_qd: dict[str, float]
    torso_angvel: tuple[float, float, float] = (0.0, 0.0, 0.0)  # world frame, rad/s


@dataclass
class Command:
    speed_mps: float = 0.0  # forward speed wanted now
    yaw_rate_rps: float = 0.0  # turning rate wanted now
    stop: bool = False  # come to a standstill with the feet together


@dataclass
class FootState:
    planted_xy: tuple[float, float]
    planted_yaw: float
    lift_xy: tuple[float, float] = (0.0, 0.0)
    lift_z: float = 0.0
    lift_yaw: float = 0.0
    target_xy: tuple[float, float] = (0.0, 0.0)
    target_yaw: float = 0.0


@dataclass
class GaitTelemetry:
    phase: str = "stand"  # 'stand', 'double', 'single'
    stance: str = "r"
    step_index: int = 0
    step_time: float = 0.0
    plan: StepPlan | None = None


class WalkController:
    """Walking controller for one character. ``update`` returns the servo targets (radians, qpos sign
    convention) as a dict keyed by joint name."""

    def __init__(
        self,
        body: Body,
        style,
        start_heading: float,
        ankle_xy: dict[str, tuple[float, float]],
        ankle_kp: float,
        ankle_kv: float,
    ):
        self.b = body
        g = servo_gains(body)["hip"]
        self.hip_kp, self.hip_kv = g.kp, g.kv
        gk = servo_gains(body)["knee"]
        self.knee_kp, self.knee_kv = gk.kp, gk.kv
        ga = servo_gains(body)["ankle"]
        self.sw_kp = (g.kp, g.kp, g.kp, gk.kp, ga.kp, ga.kp)
        self.sw_kv = (g.kv, g.kv, g.kv, gk.kv, ga.kv, ga.kv)
        th, sh = body.thigh, body.shank
        i_knee = sh.mass * (sh.com * sh.length) ** 2 + body.foot_mass * sh.length**2
        i_hip = th.mass * (th.com * th.length) ** 2 + (sh.mass + body.foot_mass) * (th.length + 0.5 * sh.length) ** 2
        self.sw_inertia = (0.2 * i_hip, i_hip, i_hip, i_knee, 0.0, 0.0)
        upper = body.mass * 0.6
        i_trunk = upper * (0.3 * body.height / 1.75) ** 2
        # attitude damping through the stance hip: a target tilt against the trunk's angular velocity
        self.torso_kd = 2.0 * TORSO_DAMPING * math.sqrt(g.kp * i_trunk) / g.kp
        self.ankle_kp, self.ankle_kv = ankle_kp, ankle_kv
        self.start_xy = (0.5 * (ankle_xy["l"][0] + ankle_xy["r"][0]), 0.5 * (ankle_xy["l"][1] + ankle_xy["r"][1]))
        self.style = style
        self.L = body.leg_length
        self.z_pelvis = body.hip_height - 0.008 * body.height  # slightly flexed stance knee
        self.z_com0 = 0.56 * body.height
        self.omega = math.sqrt(G / self.z_com0)
        self.width = 2.0 * body.hip_half_width  # nominal step width (ankle to ankle)
        self.heading = start_heading
        self.feet = {s: FootState(planted_xy=ankle_xy[s], planted_yaw=start_heading) for s in "lr"}
        self.tel = GaitTelemetry()
        self.speed = 0.0  # the gait's current speed set point (ramped)
        self.stand_time = 0.0
        self.walking = False
        self.clearance = style.step_height_m
        self.lean = math.radians(style.torso_lean_deg)
        self.arm_scale = style.arm_swing_scale
        self.length_scale = style.step_length_scale
        self.steps_taken = 0
        self.stopped_at: float | None = None

    # ------------------------------------------------------------------------------------------------
    def _heading_frame(self, yaw: float):
        return math.cos(yaw), math.sin(yaw)

    def _place_swing(self, m, sw, st, t_left, plan):
        if PLACEMENT == 1:
            return self._place_raibert(m, sw, st, t_left, plan)
        return self._place_dcm(m, sw, st, t_left, plan)

    def _place_raibert(self, m: Measured, sw: str, st: str, t_left: float, plan: StepPlan) -> tuple[float, float]:
        """Raibert-style placement: the centre of mass at touch-down, plus half the next stance's travel,
        plus velocity-error feedback; laterally the half step width plus sway-velocity feedback."""
        yaw = self.heading + 0.5 * self.cmd.yaw_rate_rps * plan.step_time_s
        c, s = math.cos(yaw), math.sin(yaw)
        vx, vy = m.com_vel[0], m.com_vel[1]
        vf, vl = c * vx + s * vy, -s * vx + c * vy
        tl = max(0.0, t_left)
        cx, cy = m.com[0] + vx * tl, m.com[1] + vy * tl
        side = 1.0 if sw == "l" else -1.0
        fx = K_HALF * vf * plan.step_time_s + K_V * (vf - self.speed)
        w0 = 0.5 * LAT_W * self.width
        vy0 = w0 * self.omega * math.tanh(0.5 * self.omega * plan.step_time_s)  # sway speed of a steady gait
        fy = side * w0 + K_LAT * (vl - side * vy0)
        tx, ty = cx + c * fx - s * fy, cy + s * fx + c * fy
        p = self.feet[st].planted_xy
        dx, dy = tx - p[0], ty - p[1]
        fx, fy = c * dx + s * dy, -s * dx + c * dy
        fx = min(0.9 * self.L, max(-0.5 * self.L, fx))
        lat = min(0.5 * self.L, max(MIN_STEP_WIDTH, side * fy))
        fy = side * lat
        return p[0] + c * fx - s * fy, p[1] + s * fx + c * fy

    def _place_dcm(self, m: Measured, sw: str, st: str, t_left: float, plan: StepPlan) -> tuple[float, float]:
        """Where the swing foot must land: predicted capture point at touch-down less the steady offset."""
        w = self.omega
        cx, cy = m.com[0], m.com[1]
        vx, vy = m.com_vel[0], m.com_vel[1]
        xi = (cx + vx / w, cy + vy / w)
        p0 = self.feet[st].planted_xy
        cy0 = self.feet[st].planted_yaw
        p = (p0[0] + COP_FORWARD * math.cos(cy0), p0[1] + COP_FORWARD * math.sin(cy0))  # centre of pressure
        e = math.exp(w * max(0.0, t_left))
        xi_t = (p[0] + (xi[0] - p[0]) * e, p[1] + (xi[1] - p[1]) * e)
        T = plan.step_time_s
        eT = math.exp(w * T)
        yaw = self.heading + 0.5 * self.cmd.yaw_rate_rps * T
        c, s = self._heading_frame(yaw)
        side = 1.0 if sw == "l" else -1.0
        bx = plan.step_length_m / (eT - 1.0)
        by = -side * LATERAL_MARGIN * self.L / (eT + 1.0)
        tx = xi_t[0] - (c * bx - s * by)
        ty = xi_t[1] - (s * bx + c * by)
        # keep the step human: limit its length and keep the feet from crossing
        p = p0
        dx, dy = tx - p[0], ty - p[1]
        fx, fy = c * dx + s * dy, -s * dx + c * dy
        max_len = 0.9 * self.L
        fx = min(max_len, max(-0.5 * self.L, fx))
        lat = side * fy
        lat = min(0.5 * self.L, max(MIN_STEP_WIDTH, lat))
        fy = side * lat
        return p[0] + c * fx - s * fy, p[1] + s * fx + c * fy

    def _stance_angles(self, m: Measured, side: str, pelvis_target, R_d: Mat3):
        """Leg angles that would hold the pelvis at ``pelvis_target`` with attitude ``R_d`` over the
        planted foot."""
        hip_off = (0.0, (1.0 if side == "l" else -1.0) * self.b.hip_half_width, 0.0)
        ho = matvec(R_d, hip_off)
        hip_w = (pelvis_target[0] + ho[0], pelvis_target[1] + ho[1], pelvis_target[2] + ho[2])
        a = m.ankle_pos[side]
        rt = transpose(R_d)
        a_rel = matvec(rt, (a[0] - hip_w[0], a[1] - hip_w[1], a[2] - hip_w[2]))
        foot_rot = matmul(rt, rot_z(m.foot_yaw[side] if MEASURED_FOOT_YAW else self.feet[side].planted_yaw))
        return leg_ik(a_rel, foot_rot, self.b.thigh.length, self.b.shank.length, side).angles

    def _swing_angles(self, m: Measured, side: str, target, yaw: float, shift=(0.0, 0.0)):
        R = m.pelvis_rot
        hip_off = (0.0, (1.0 if side == "l" else -1.0) * self.b.hip_half_width, 0.0)
        ho = matvec(R, hip_off)
        p = m.pelvis_pos
        hip_w = (p[0] + ho[0] + shift[0], p[1] + ho[1] + shift[1], p[2] + ho[2])
        rt = transpose(R)
        a_rel = matvec(rt, (target[0] - hip_w[0], target[1] - hip_w[1], target[2] - hip_w[2]))
        foot_rot = matmul(rt, rot_z(yaw))
        return leg_ik(a_rel, foot_rot, self.b.thigh.length, self.b.shank.length, side).angles

    # ------------------------------------------------------------------------------------------------
    def update(self, m: Measured, cmd: Command, dt: float) -> dict[str, float]:
        self.cmd = cmd
        tel = self.tel
        # speed set point ramps like a person's (about 0.5 m/s^2)
        want = 0.0 if cmd.stop else max(0.0, cmd.speed_mps)
        acc = 0.6 * dt
        self.speed += max(-acc, min(acc, want - self.speed))
        moving = self.speed > 0.02 or abs(cmd.yaw_rate_rps) > 0.05 or not cmd.stop
        plan = step_plan(self.speed, self.L, self.length_scale)
        ankle_h = self.b.ankle_height

        # ---- phase clock
        if tel.phase == "stand":
            if moving and m.t > 0.3:
                tel.phase = "double"
                tel.step_time = 0.0
                tel.stance = "r"  # first weight shift onto the right foot, the left steps first
                tel.plan = plan
            stand = True
        else:
            stand = False
            tel.step_time += dt
        if not stand:
            sp = tel.plan or plan
            if tel.phase == "double" and self._lift_off_ready(m, sp):
                tel.phase = "single"
                sw = "l" if tel.stance == "r" else "r"
                f = self.feet[sw]
                a = m.ankle_pos[sw]
                f.lift_xy, f.lift_z, f.lift_yaw = (a[0], a[1]), a[2], f.planted_yaw
            elif tel.phase == "single":
                t_swing = sp.step_time_s - sp.double_support_s
                t_in = tel.step_time - self._ds_time(sp)
                sw = "l" if tel.stance == "r" else "r"
                if t_in >= t_swing or (t_in > 0.7 * t_swing and m.contact[sw]):
                    # touch-down: the swing foot becomes the stance foot
                    f = self.feet[sw]
                    a = m.ankle_pos[sw]
                    f.planted_xy = (a[0], a[1])
                    f.planted_yaw = f.target_yaw
                    tel.stance = sw
                    tel.phase = "double"
                    tel.step_time = 0.0
                    tel.step_index += 1
                    self.steps_taken += 1
                    tel.plan = plan
                    # standstill: stopped, slow, feet side by side
                    if cmd.stop and self.speed < 0.05 and abs(cmd.yaw_rate_rps) < 0.05:
                        vx, vy = m.com_vel[0], m.com_vel[1]
                        if math.hypot(vx, vy) < 0.25 and self._feet_together():
                            tel.phase = "stand"
                            self.stopped_at = m.t

        # ---- heading set point and pelvis attitude
        yaw_rate = cmd.yaw_rate_rps if tel.phase != "stand" else 0.0
        self.heading = wrap(self.heading + yaw_rate * dt)
        st = tel.stance
        sw = "l" if st == "r" else "r"
        # keep the pelvis within the hips' yaw range of the planted feet
        ref_yaw = self.feet[st].planted_yaw
        lim = math.radians(30.0)
        d = wrap(self.heading - ref_yaw)
        pelvis_yaw = ref_yaw + max(-lim, min(lim, d)) if tel.phase != "stand" else self.heading
        lean = self.lean * min(1.0, self.speed / 1.0)
        R_d = matmul(rot_z(pelvis_yaw), rot_y(lean))

        # ---- pelvis target and legs
        px, py, _ = m.pelvis_pos
        c, s = math.cos(pelvis_yaw), math.sin(pelvis_yaw)
        legs: dict[str, tuple] = {}
        if tel.phase == "stand" or (tel.phase == "double" and tel.step_index == 0):
            # position control of the pelvis over a closed chain (both feet planted): standing still,
            # and the start's weight shift towards the first stance foot (anticipatory adjustment)
            fl, fr = self.feet["l"].planted_xy, self.feet["r"].planted_xy
            mx, my = 0.5 * (fl[0] + fr[0]), 0.5 * (fl[1] + fr[1])
            fx = 0.25 * self.b.foot_length - self.b.heel_behind_ankle  # over the middle of the feet
            tx, ty = mx + c * fx, my + s * fx
            if tel.phase == "double":
                sp = tel.plan or plan
                u = min_jerk(tel.step_time / (0.85 * self._ds_time(sp)))
                p_st = self.feet[st].planted_xy
                k_lat = 0.75
                tx += u * (k_lat * (p_st[0] - mx) + c * 0.04)
                ty += u * (k_lat * (p_st[1] - my) + s * 0.04)
            # the pelvis is ahead of the centre of mass by the trunk's own offset: servo the COM
            ox, oy = m.com[0] - px, m.com[1] - py
            pelvis_t = (tx - ox, ty - oy, self.z_pelvis)
            for side in "lr":
                legs[side] = self._stance_angles(m, side, pelvis_t, R_d)
        else:
            pelvis_t = (px, py, self.z_pelvis)
            if tel.phase == "double":
                # the pelvis as high as both planted legs reach (no stiff-legged strut at heel strike)
                z = self.z_pelvis
                for side in "lr":
                    a = m.ankle_pos[side]
                    h2 = (a[0] - px) ** 2 + (a[1] - py) ** 2
                    reach = 0.985 * (self.b.thigh.length + self.b.shank.length)
                    z = min(z, a[2] + math.sqrt(max(0.0, reach * reach - h2)))
                pelvis_t = (px, py, z)
                for side in "lr":
                    legs[side] = self._stance_angles(m, side, pelvis_t, R_d)
                # push-off: the trailing foot (the next to swing) rolls onto its toes
                vf = c * m.com_vel[0] + s * m.com_vel[1]
                push = self.b.mass * G * max(0.0, min(0.15, PUSH_OFF + 0.1 * (self.speed - vf)))
                push *= min(1.0, self.speed / 0.5)
                a_tr = list(legs[sw])
                # the trailing leg yields: it is unloading, and a stretched strut would push the body on
                for i, jn in ((0, f"hip_{sw}_yaw"), (1, f"hip_{sw}_roll"), (2, f"hip_{sw}_pitch"), (3, f"knee_{sw}")):
                    a_tr[i] = m.joint_q[jn] + TRAIL_STIFF * (a_tr[i] - m.joint_q[jn])
                jp = f"ankle_{sw}_pitch"
                a_tr[4] = m.joint_q[jp] + (-push + self.ankle_kv * m.joint_qd[jp]) / self.ankle_kp
                legs[sw] = tuple(a_tr)
            else:
                sp = tel.plan or plan
                t_swing = sp.step_time_s - sp.double_support_s
                t_in = tel.step_time - self._ds_time(sp)
                u = min(1.0, max(0.0, t_in / t_swing))
                f = self.feet[sw]
                if u < 0.85:
                    f.target_xy = self._place_swing(m, sw, st, t_swing - t_in, sp)
                    turn = wrap(self.heading + yaw_rate * (t_swing - t_in) - self.feet[st].planted_yaw)
                    turn = max(-math.radians(40), min(math.radians(40), turn))
                    f.target_yaw = self.feet[st].planted_yaw + turn
                keys = swing_keys(f.lift_xy, f.target_xy, f.lift_z, ankle_h, self.clearance)
                x, y, z = interpolate_keys(keys, u)
                if u >= 1.0:
                    z -= 0.01  # reach for the ground if it is late
                yaw = f.lift_yaw + wrap(f.target_yaw - f.lift_yaw) * min(1.0, u * 1.3)
                w = m.torso_angvel
                kd = self.torso_kd
                R_t = matmul(rotvec(-kd * w[0], -kd * w[1], -YAW_KD * kd * w[2]), R_d)
                a_st = list(self._stance_angles(m, st, pelvis_t, R_t))
                # the trunk's damping replaces the stance hip's joint damping
                r = self.hip_kv / self.hip_kp
                a_st[0] += YAW_KD * r * m.joint_qd[f"hip_{st}_yaw"]
                a_st[1] += r * m.joint_qd[f"hip_{st}_roll"]
                a_st[2] += r * m.joint_qd[f"hip_{st}_pitch"]
                # stance ankle: centre-of-pressure control (ankle strategy), as a torque set point
                vf = c * m.com_vel[0] + s * m.com_vel[1]
                vl = -s * m.com_vel[0] + c * m.com_vel[1]
                cop_f = COP_FORWARD + 0.12 * (vf - self.speed)
                cop_f = max(-0.8 * self.b.heel_behind_ankle, min(0.6 * (self.b.foot_length - self.b.heel_behind_ankle), cop_f))
                side_sgn = 1.0 if st == "l" else -1.0
                cop_l = max(-0.35 * self.b.foot_width, min(0.35 * self.b.foot_width, 0.15 * vl))
                wgt = self.b.mass * G
                tau_pitch = -wgt * cop_f  # dorsiflexion torque moves the centre of pressure back
                tau_roll = -side_sgn * wgt * cop_l  # eversion lifts the outer edge: the pressure moves inwards
                kp, kv = self.ankle_kp, self.ankle_kv
                jp, jr = f"ankle_{st}_pitch", f"ankle_{st}_roll"
                a_st[4] = m.joint_q[jp] + (tau_pitch + kv * m.joint_qd[jp]) / kp
                a_st[5] = m.joint_q[jr] + (tau_roll + kv * m.joint_qd[jr]) / kp
                legs[st] = tuple(a_st)
                a_sw = self._swing_angles(m, sw, (x, y, z), yaw)
                # feed-forward through the position servo: target + (kv qd_des + I qdd_des) / kp, the
                # desired joint velocity and acceleration from the trajectory a tick either side (the
                # hip moving on with the centre of mass)
                h = dt
                du = h / t_swing
                v = m.com_vel
                if 0.0 < u < 1.0:
                    xp, yp, zp = interpolate_keys(keys, u + du)
                    xm, ym, zm = interpolate_keys(keys, u - du)
                    ap = self._swing_angles(m, sw, (xp, yp, zp), yaw, (v[0] * h, v[1] * h))
                    am = self._swing_angles(m, sw, (xm, ym, zm), yaw, (-v[0] * h, -v[1] * h))
                    out = []
                    for i in range(6):
                        qd = (ap[i] - am[i]) / (2.0 * h)
                        qdd = (ap[i] - 2.0 * a_sw[i] + am[i]) / (h * h)
                        out.append(a_sw[i] + SWING_FF * (self.sw_kv[i] * qd + self.sw_inertia[i] * qdd) / self.sw_kp[i])
                    legs[sw] = tuple(out)
                else:
                    legs[sw] = a_sw

        q: dict[str, float] = {}
        for side in "lr":
            a = legs[side]
            q[f"hip_{side}_yaw"], q[f"hip_{side}_roll"], q[f"hip_{side}_pitch"] = a[0], a[1], a[2]
            q[f"knee_{side}"], q[f"ankle_{side}_pitch"], q[f"ankle_{side}_roll"] = a[3], a[4], a[5]

        # ---- arms by forward kinematics: opposite to the legs, elbows slightly bent
        amp = self.arm_scale
        for side, other in (("l", "r"), ("r", "l")):
            swing = 0.5 * (q[f"hip_{other}_pitch"] - q[f"hip_{side}_pitch"])
            q[f"shoulder_{side}_pitch"] = amp * 0.9 * swing
            q[f"shoulder_{side}_roll"] = math.radians(4.0)
            q[f"shoulder_{side}_yaw"] = 0.0
            q[f"elbow_{side}"] = math.radians(12.0) + max(0.0, amp * 0.6 * swing)
        return q

    def _lift_off_ready(self, m: Measured, sp: StepPlan) -> bool:
        """End of double support. The first lift-off waits for the weight shift: the capture point well
        towards the stance foot (or a time limit)."""
        if self.tel.step_index > 0:
            return self.tel.step_time >= sp.double_support_s
        fl, fr = self.feet["l"].planted_xy, self.feet["r"].planted_xy
        p = self.feet[self.tel.stance].planted_xy
        mx, my = 0.5 * (fl[0] + fr[0]), 0.5 * (fl[1] + fr[1])
        ax, ay = p[0] - mx, p[1] - my
        n = math.hypot(ax, ay)
        xi = (m.com[0] + m.com_vel[0] / self.omega - mx, m.com[1] + m.com_vel[1] / self.omega - my)
        shift = (xi[0] * ax + xi[1] * ay) / n
        return shift >= START_SHIFT_FRACTION * n or self.tel.step_time >= 1.5 * START_SHIFT_S

    def _ds_time(self, sp: StepPlan) -> float:
        """Double support before this step's swing: longer for the first step (the weight shift)."""
        return START_SHIFT_S if self.tel.step_index == 0 else sp.double_support_s

    def _feet_together(self) -> bool:
        fl, fr = self.feet["l"].planted_xy, self.feet["r"].planted_xy
        c, s = math.cos(self.heading), math.sin(self.heading)
        dx, dy = fl[0] - fr[0], fl[1] - fr[1]
        return abs(c * dx + s * dy) < 0.12 * self.L
