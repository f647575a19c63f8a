"""The paper's 20-DOF humanoid as a ``mujoco.MjSpec``.

Shapes (paper, section 4): capsule head and trunk; cylinder neck, arms and legs; a sphere at every joint;
a box for each foot with no toe joint. The torso is the root and has the only free joint. Every hinge has
one position actuator (a joint servo: torque = kp (target - q) - kv qdot, clipped to a human torque limit).

Frames: at zero pose every body frame is parallel to the world's: x forward, y left, z up. Joint axes are
chosen so that the signs in CONTRACT.md hold (hip/knee/elbow flexion, ankle dorsiflexion and arm-forward
positive), and left/right axes mirror each other so that roll and yaw mean the same on both sides:

=====================  =====================================  ====================================
joint                  positive means                          axis (left / right)
=====================  =====================================  ====================================
hip_*_yaw              toes turned outwards (external rot.)   +z / -z
hip_*_roll             leg away from the midline (abduction)  +x / -x
hip_*_pitch            thigh forwards (flexion)               -y
knee_*                 flexion                                +y
ankle_*_pitch          toes up (dorsiflexion)                 -y
ankle_*_roll           sole turned outwards (eversion)        +x / -x
shoulder_*_pitch       arm forwards                           -y
shoulder_*_roll        arm away from the body (abduction)     +x / -x
shoulder_*_yaw         external rotation                      +z / -z
elbow_*                flexion                                -y
=====================  =====================================  ====================================

Joint order within a body (nearest the parent first): hip yaw, roll, pitch; ankle pitch, roll; shoulder
pitch, roll, yaw. This is the classic humanoid leg (intersecting hip axes, intersecting ankle axes), which
the analytic IK in :mod:`walker_addon.core.ik` solves exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from .anthropometry import STRENGTH_MASS_KG, Body, body_dimensions
from .scenario import BoxObstacle, CylinderObstacle, Obstacle, PolygonObstacle, WalkerParams

SIDES = ("l", "r")
LEG_JOINTS = ("hip_{s}_yaw", "hip_{s}_roll", "hip_{s}_pitch", "knee_{s}", "ankle_{s}_pitch", "ankle_{s}_roll")
ARM_JOINTS = ("shoulder_{s}_pitch", "shoulder_{s}_roll", "shoulder_{s}_yaw", "elbow_{s}")
HINGES = tuple(j.format(s=s) for s in SIDES for j in LEG_JOINTS) + tuple(
    j.format(s=s) for s in SIDES for j in ARM_JOINTS
)
BODIES = (
    "torso",
    "head",
    "upper_arm_l",
    "forearm_l",
    "upper_arm_r",
    "forearm_r",
    "thigh_l",
    "shank_l",
    "foot_l",
    "thigh_r",
    "shank_r",
    "foot_r",
)

# Human ranges of motion, degrees (AAOS / Kapandji, rounded), in the sign convention above.
RANGES_DEG = {
    "hip_yaw": (-40.0, 45.0),
    "hip_roll": (-25.0, 45.0),
    "hip_pitch": (-25.0, 120.0),
    "knee": (-2.0, 140.0),
    "ankle_pitch": (-45.0, 25.0),
    "ankle_roll": (-30.0, 20.0),
    "shoulder_pitch": (-50.0, 170.0),
    "shoulder_roll": (-10.0, 170.0),
    "shoulder_yaw": (-80.0, 80.0),
    "elbow": (0.0, 145.0),
}
# Peak torques (N*m) of a strong adult; the walker gets a share that grows with its mass up to STRENGTH_MASS_KG (see
# torque_limits).
MAX_TORQUE_NM = {
    "hip": 250.0,
    "knee": 250.0,
    "ankle": 180.0,
    "shoulder": 80.0,
    "elbow": 60.0,
}
FRICTION = 1.0  # rubber sole on a dry floor: 0.8-1.2
SOLE_CONDIM = 4
SOLE_TORSION_M = 0.047
TIMESTEP = 0.002
BODY_GROUP, WORLD_GROUP = 1, 2  # contype/conaffinity bits: body parts touch the world only


def joint_kind(name: str) -> str:
    """'hip_l_pitch' -> 'hip_pitch', 'knee_r' -> 'knee'."""
    parts = name.split("_")
    return "_".join(p for p in parts if p not in SIDES)


def _axis(name: str) -> tuple[float, float, float]:
    kind = joint_kind(name)
    right = "r" in name.split("_")[1:]
    m = -1.0 if right else 1.0
    table = {
        "hip_yaw": (0, 0, m),
        "hip_roll": (m, 0, 0),
        "hip_pitch": (0, -1, 0),
        "knee": (0, 1, 0),
        "ankle_pitch": (0, -1, 0),
        "ankle_roll": (m, 0, 0),
        "shoulder_pitch": (0, -1, 0),
        "shoulder_roll": (m, 0, 0),
        "shoulder_yaw": (0, 0, m),
        "elbow": (0, -1, 0),
    }
    return tuple(float(x) for x in table[kind])  # type: ignore[return-value]


def torque_limits(mass_kg: float) -> dict[str, float]:
    """Torque limit per joint group: the strong-adult figure times min(1, mass / STRENGTH_MASS_KG)."""
    share = min(1.0, mass_kg / STRENGTH_MASS_KG)
    return {k: v * share for k, v in MAX_TORQUE_NM.items()}


def _group(name: str) -> str:
    return joint_kind(name).split("_")[0]


@dataclass(frozen=True)
class ServoGains:
    kp: float  # N*m/rad
    kv: float  # N*m*s/rad
    tv: float  # s: the damping time constant, kv / kp


# Servo stiffness in units of the body's weight times leg length per radian. The stance ankle is driven as a
# torque set point by the controller (centre-of-pressure control), so its stiffness matters in double support
# and standing only.
HIP_KP = 4.782
KNEE_KP = 5.37
ANKLE_KP = 2.395
DAMPING_SCALE = 1.0  # servo damping time constants are tv * this (s)
HIP_YAW_KP = 2.915  # softer: a stiff yaw servo would twist the stance sole on the floor


def servo_gains(body: Body) -> dict[str, ServoGains]:
    """Joint servo gains scaled by the body's weight times leg length (so every size behaves alike), the weight of at
    most STRENGTH_MASS_KG: as stiff as the torque limits are strong (they stop growing there too).

    Scaled with the whole mass, heavier servos reached their limits twice as often as a 45 kg walker's and the
    heaviest short characters fell. Measured with 60 s walks: men of 1.4 m at 100 / 120 kg at 1.1-1.25 m/s fell in 8
    of 48 walks (seeds 0-7), now none, at 0.96 -> 0.99 of the command; women of 1.4-1.45 m at 100 / 120 kg at 0.8-1.1
    m/s 5 of 128 -> 1, 0.98 -> 1.00; men of 1.6-2.1 m at 110-120 kg at 0.6-1.5 m/s (96 walks) and women of 1.6-2.1 m
    at 110-120 kg at 0.6-1.3 m/s (54 walks) none either way, at 1.5 m/s faster (0.86-0.89 -> 0.88-0.91); navigated
    walks of heavy characters (27): 25 -> 26 reached. Bodies of up to 90 kg are the same bit for bit."""
    mgl = min(body.mass, STRENGTH_MASS_KG) * 9.81 * body.leg_length
    rel = {
        "hip": (HIP_KP, 0.06),
        "hip_yaw": (HIP_YAW_KP, 0.06),
        "knee": (KNEE_KP, 0.05),
        "ankle": (ANKLE_KP, 0.04),
        "shoulder": (0.08, 0.08),
        "elbow": (0.05, 0.08),
    }
    return {
        g: ServoGains(kp * mgl, kp * mgl * tv * DAMPING_SCALE, tv * DAMPING_SCALE)
        for g, (kp, tv) in rel.items()
    }


def _cyl_inertia(m: float, r: float, length: float) -> list[float]:
    ixx = m * (3 * r * r + length * length) / 12.0
    return [ixx, ixx, 0.5 * m * r * r]


def _box_inertia(m: float, sx: float, sy: float, sz: float) -> list[float]:
    return [m * (sy * sy + sz * sz) / 12.0, m * (sx * sx + sz * sz) / 12.0, m * (sx * sx + sy * sy) / 12.0]


def _geom(body, name: str, gtype, size, pos=(0, 0, 0), rgba=(0.8, 0.8, 0.8, 1.0), quat=None, friction=None):
    g = body.add_geom()
    g.name = name
    g.type = gtype
    g.size = list(size) + [0.0] * (3 - len(size))
    g.pos = list(pos)
    if quat is not None:
        g.quat = list(quat)
    g.rgba = list(rgba)
    g.contype, g.conaffinity = BODY_GROUP, WORLD_GROUP
    g.condim = 3
    if friction is not None:
        g.friction = [friction, 0.005, 0.0001]
    return g


def _inertial(body, mass: float, com, inertia) -> None:
    body.explicitinertial = True
    body.mass = float(mass)
    body.ipos = [float(c) for c in com]
    body.inertia = [float(i) for i in inertia]


SKIN = (0.85, 0.72, 0.6, 1.0)
CLOTH = (0.25, 0.35, 0.55, 1.0)
JOINT_RGBA = (0.9, 0.5, 0.2, 1.0)
FOOT_RGBA = (0.2, 0.2, 0.2, 1.0)


def add_obstacles(spec: mujoco.MjSpec, obstacles: tuple[Obstacle, ...]) -> None:
    """Static obstacle geoms named ``obstacle_<i>`` in the world body (polygons as convex hull prisms of
    their triangles would need meshes; a polygon becomes one box per edge-strip - see below)."""
    for i, ob in enumerate(obstacles):
        if isinstance(ob, BoxObstacle):
            g = spec.worldbody.add_geom()
            g.type = mujoco.mjtGeom.mjGEOM_BOX
            g.size = [ob.size[0] / 2, ob.size[1] / 2, ob.size[2] / 2]
            g.pos = [ob.center[0], ob.center[1], ob.size[2] / 2]
            yaw = math.radians(ob.yaw_deg)
            g.quat = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
            parts = [g]
        elif isinstance(ob, CylinderObstacle):
            g = spec.worldbody.add_geom()
            g.type = mujoco.mjtGeom.mjGEOM_CYLINDER
            g.size = [ob.radius, ob.height / 2, 0.0]
            g.pos = [ob.center[0], ob.center[1], ob.height / 2]
            parts = [g]
        elif isinstance(ob, PolygonObstacle):
            parts = _polygon_geoms(spec, ob)
        else:  # pragma: no cover - the scenario parser admits nothing else
            raise TypeError(f"unknown obstacle {ob!r}")
        for k, g in enumerate(parts):
            g.name = f"obstacle_{i}" if len(parts) == 1 else f"obstacle_{i}_{k}"
            g.rgba = [0.55, 0.55, 0.6, 1.0]
            g.contype, g.conaffinity = WORLD_GROUP, BODY_GROUP
            g.friction = [FRICTION, 0.005, 0.0001]


def _polygon_geoms(spec: mujoco.MjSpec, ob: PolygonObstacle) -> list:
    """A general footprint as thin boxes along its edges (walls of the prism) - enough for contact."""
    pts = np.asarray(ob.points, dtype=float)
    out = []
    n = len(pts)
    for k in range(n):
        a, b = pts[k], pts[(k + 1) % n]
        d = b - a
        length = float(np.hypot(*d))
        if length < 1e-6:
            continue
        g = spec.worldbody.add_geom()
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        g.size = [length / 2 + 0.02, 0.02, ob.height / 2]
        mid = (a + b) / 2
        g.pos = [float(mid[0]), float(mid[1]), ob.height / 2]
        yaw = math.atan2(d[1], d[0])
        g.quat = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
        out.append(g)
    return out


def build_spec(walker: WalkerParams | None = None, obstacles: tuple[Obstacle, ...] = ()) -> mujoco.MjSpec:
    """The character (and the scene's floor and obstacles) as an MjSpec, standing at the origin facing +x."""
    walker = walker or WalkerParams()
    b = body_dimensions(walker.height_m, walker.mass_kg, walker.sex)
    spec = mujoco.MjSpec()
    spec.modelname = "walker"
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
    spec.compiler.degree = False
    spec.compiler.autolimits = True

    floor = spec.worldbody.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [0.0, 0.0, 0.05]
    floor.rgba = [0.8, 0.85, 0.8, 1.0]
    floor.contype, floor.conaffinity = WORLD_GROUP, BODY_GROUP
    floor.friction = [FRICTION, 0.005, 0.0001]
    light = spec.worldbody.add_light()
    light.pos = [0, 0, 5]
    light.dir = [0, 0, -1]
    add_obstacles(spec, obstacles)

    # --- torso (root): frame at the mid point between the hip joint centres
    tr = b.trunk
    torso = spec.worldbody.add_body()
    torso.name = "torso"
    torso.pos = [0.0, 0.0, b.hip_height]
    fj = torso.add_freejoint()
    fj.name = "root"
    trunk_r = tr.radius
    _geom(
        torso,
        "trunk",
        mujoco.mjtGeom.mjGEOM_CAPSULE,
        [trunk_r, max(0.01, tr.length / 2 - trunk_r)],
        pos=(0, 0, tr.length / 2),
        rgba=CLOTH,
    )
    _inertial(torso, tr.mass, (0, 0, tr.length * (1 - tr.com)), _cyl_inertia(tr.mass, trunk_r, tr.length))

    # --- head (fixed on the trunk; the paper has no neck joint)
    hd = b.head
    head = torso.add_body()
    head.name = "head"
    head.pos = [0.0, 0.0, tr.length]
    neck_l = 0.3 * hd.length
    _geom(
        head,
        "neck",
        mujoco.mjtGeom.mjGEOM_CYLINDER,
        [0.45 * hd.radius, neck_l / 2],
        pos=(0, 0, neck_l / 2),
        rgba=SKIN,
    )
    skull = hd.length - neck_l
    head_r = min(hd.radius, 0.45 * skull)
    _geom(
        head,
        "skull",
        mujoco.mjtGeom.mjGEOM_CAPSULE,
        [head_r, max(0.005, skull / 2 - head_r)],
        pos=(0, 0, neck_l + skull / 2),
        rgba=SKIN,
    )
    _inertial(head, hd.mass, (0, 0, hd.length * (1 - hd.com)), _cyl_inertia(hd.mass, head_r, hd.length))

    lim = torque_limits(b.mass)
    gains = servo_gains(b)

    def add_hinges(body, names: tuple[str, ...], side: str) -> None:
        for j in names:
            name = j.format(s=side)
            jt = body.add_joint()
            jt.name = name
            jt.type = mujoco.mjtJoint.mjJNT_HINGE
            jt.axis = list(_axis(name))
            lo, hi = RANGES_DEG[joint_kind(name)]
            jt.range = [math.radians(lo), math.radians(hi)]
            jt.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            jt.armature = 0.01
            jt.damping = 0.5

    def limb(parent, name: str, pos, joints, sphere: str, sphere_r: float, seg, rgba, inertia_len=None):
        """A limb segment: a body at its proximal joint, a sphere on the joint, a cylinder hanging down it,
        and the segment's de Leva mass and centre of mass."""
        body = parent.add_body()
        body.name = name
        body.pos = list(pos)
        add_hinges(body, joints, side)
        _geom(body, f"{sphere}_{side}", mujoco.mjtGeom.mjGEOM_SPHERE, [sphere_r], rgba=JOINT_RGBA)
        _geom(
            body,
            name,
            mujoco.mjtGeom.mjGEOM_CYLINDER,
            [seg.radius, seg.length / 2],
            pos=(0, 0, -seg.length / 2),
            rgba=rgba,
        )
        il = seg.length if inertia_len is None else inertia_len
        _inertial(body, seg.mass, (0, 0, -seg.length * seg.com), _cyl_inertia(seg.mass, seg.radius, il))
        return body

    for side in SIDES:
        sgn = 1.0 if side == "l" else -1.0
        # --- arm
        ua, fa = b.upper_arm, b.forearm
        upper = limb(
            torso,
            f"upper_arm_{side}",
            (0.0, sgn * b.shoulder_half_width, tr.length - b.shoulder_below_neck),
            ARM_JOINTS[:3],
            "shoulder",
            ua.radius * 1.25,
            ua,
            SKIN,
        )
        fore = limb(
            upper,
            f"forearm_{side}",
            (0.0, 0.0, -ua.length),
            ARM_JOINTS[3:],
            "elbow",
            fa.radius * 1.2,
            fa,
            SKIN,
            inertia_len=fa.length + b.hand_length,
        )
        _geom(
            fore,
            f"hand_{side}",
            mujoco.mjtGeom.mjGEOM_SPHERE,
            [b.hand_length * 0.5],
            pos=(0, 0, -fa.length - b.hand_length * 0.4),
            rgba=SKIN,
        )
        # --- leg
        th, sh = b.thigh, b.shank
        thigh = limb(
            torso,
            f"thigh_{side}",
            (0.0, sgn * b.hip_half_width, 0.0),
            LEG_JOINTS[:3],
            "hip",
            th.radius * 1.1,
            th,
            CLOTH,
        )
        shank = limb(
            thigh,
            f"shank_{side}",
            (0.0, 0.0, -th.length),
            LEG_JOINTS[3:4],
            "knee",
            sh.radius * 1.2,
            sh,
            CLOTH,
        )
        foot = shank.add_body()
        foot.name = f"foot_{side}"
        foot.pos = [0.0, 0.0, -sh.length]
        add_hinges(foot, LEG_JOINTS[4:], side)
        _geom(foot, f"ankle_{side}", mujoco.mjtGeom.mjGEOM_SPHERE, [0.5 * b.ankle_height], rgba=JOINT_RGBA)
        fx = -b.heel_behind_ankle + b.foot_length / 2
        fz = -b.ankle_height + b.foot_height / 2
        sole = _geom(
            foot,
            f"sole_{side}",
            mujoco.mjtGeom.mjGEOM_BOX,
            [b.foot_length / 2, b.foot_width / 2, b.foot_height / 2],
            pos=(fx, 0, fz),
            rgba=FOOT_RGBA,
            friction=FRICTION,
        )
        # the sole is a contact patch, not a point: it resists twisting on the floor (torsional friction,
        # coefficient times normal force; about friction x the mean radius of a shoe's heel or ball)
        sole.condim = SOLE_CONDIM
        sole.friction = [FRICTION, SOLE_TORSION_M, 0.0001]
        com_x = -b.heel_behind_ankle + b.foot_com_from_heel * b.foot_length
        _inertial(
            foot,
            b.foot_mass,
            (com_x, 0, fz),
            _box_inertia(b.foot_mass, b.foot_length, b.foot_width, b.foot_height),
        )

    for name in HINGES:
        a = spec.add_actuator()
        a.name = name
        a.target = name
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        g = gains["hip_yaw" if joint_kind(name) == "hip_yaw" else _group(name)]
        a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        gp = np.zeros(10)
        gp[0] = g.kp
        a.gainprm = gp
        bp = np.zeros(10)
        bp[1], bp[2] = -g.kp, -g.kv
        a.biasprm = bp
        lo, hi = RANGES_DEG[joint_kind(name)]
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.ctrlrange = [math.radians(lo), math.radians(hi)]
        a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        t = lim[_group(name)]
        a.forcerange = [-t, t]
    return spec


def build_model(walker: WalkerParams | None = None, obstacles: tuple[Obstacle, ...] = ()) -> mujoco.MjModel:
    return build_spec(walker, obstacles).compile()


def standing_qpos(model: mujoco.MjModel, body: Body, xy=(0.0, 0.0), heading_rad: float = 0.0) -> np.ndarray:
    """qpos of the upright standing pose at ``xy`` facing ``heading_rad``, soles resting on the floor."""
    q = model.qpos0.copy()
    q[0:3] = [xy[0], xy[1], body.hip_height]
    q[3:7] = [math.cos(heading_rad / 2), 0.0, 0.0, math.sin(heading_rad / 2)]
    return q
