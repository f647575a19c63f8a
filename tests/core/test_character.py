import mujoco
import numpy as np
import pytest

from walker_addon.core.anthropometry import body_dimensions
from walker_addon.core.character import BODIES, HINGES, MAX_TORQUE_NM, build_model, joint_kind, standing_qpos
from walker_addon.core.scenario import WalkerParams, parse_scenario

CONTRACT_HINGES = [
    f"{j}_{s}_{a}" if a else f"{j}_{s}"
    for s in "lr"
    for j, a in [
        ("hip", "roll"),
        ("hip", "pitch"),
        ("hip", "yaw"),
        ("knee", ""),
        ("ankle", "roll"),
        ("ankle", "pitch"),
        ("shoulder", "roll"),
        ("shoulder", "pitch"),
        ("shoulder", "yaw"),
        ("elbow", ""),
    ]
]
CORNERS = [(h, m, s) for h in (1.4, 1.75, 2.1) for m in (40.0, 70.0, 120.0) for s in ("male", "female")]


def test_contract_names_exist_with_one_actuator_each():
    m = build_model()
    assert sorted(CONTRACT_HINGES) == sorted(HINGES)
    for n in CONTRACT_HINGES:
        j = m.joint(n)
        assert j.type[0] == mujoco.mjtJoint.mjJNT_HINGE
        acts = [i for i in range(m.nu) if m.actuator_trnid[i, 0] == j.id]
        assert len(acts) == 1 and m.actuator(acts[0]).name == n
    for b in BODIES:
        assert m.body(b).id > 0
    free = [i for i in range(m.njnt) if m.jnt_type[i] == mujoco.mjtJoint.mjJNT_FREE]
    assert len(free) == 1 and m.jnt_bodyid[free[0]] == m.body("torso").id
    assert m.neq == 0  # no welds or other equality constraints
    assert m.nu == 20


@pytest.mark.parametrize("h,mass,sex", CORNERS)
def test_every_character_in_range_is_honest_and_stands_1s_without_warnings(h, mass, sex):
    w = WalkerParams(height_m=h, mass_kg=mass, sex=sex)
    m = build_model(w)
    b = body_dimensions(h, mass, sex)
    assert float(np.sum(m.body_mass)) == pytest.approx(mass, rel=1e-9)
    # torque limits within human strength
    for i in range(m.nu):
        group = joint_kind(m.actuator(i).name).split("_")[0]
        assert m.actuator_forcerange[i, 1] <= MAX_TORQUE_NM[group] + 1e-9
        assert m.actuator_forcelimited[i]
    # friction and foot size from the data
    assert np.max(m.geom_friction[:, 0]) <= 1.2
    sole = m.geom("sole_l")
    assert 2 * m.geom_size[sole.id][0] == pytest.approx(b.foot_length)
    d = mujoco.MjData(m)
    d.qpos[:] = standing_qpos(m, b)
    mujoco.mj_forward(m, d)
    d.ctrl[:] = 0.0
    for _ in range(int(1.0 / m.opt.timestep)):
        mujoco.mj_step(m, d)
    assert all(w.number == 0 for w in d.warning), [w.number for w in d.warning]
    assert d.qpos[2] > 0.95 * b.hip_height  # still standing


def test_signs_follow_the_contract():
    """Positive hip pitch = thigh forward, knee = flexion, ankle pitch = toes up, shoulder pitch = arm forward."""
    m = build_model()
    d = mujoco.MjData(m)

    def pos(body, joint, angle):
        d.qpos[:] = m.qpos0
        d.qpos[m.jnt_qposadr[m.joint(joint).id]] = angle
        mujoco.mj_kinematics(m, d)
        return d.xpos[m.body(body).id].copy(), d.xmat[m.body(body).id].reshape(3, 3).copy()

    assert pos("shank_l", "hip_l_pitch", 0.5)[0][0] > 0.1
    assert pos("foot_r", "knee_r", 0.5)[0][0] < -0.1
    toes = pos("foot_l", "ankle_l_pitch", 0.3)[1] @ np.array([1.0, 0, 0])
    assert toes[2] > 0.2
    assert pos("forearm_l", "shoulder_l_pitch", 0.5)[0][0] > 0.1
    # mirrored roll: positive = away from the midline on both sides
    assert pos("shank_l", "hip_l_roll", 0.3)[0][1] > pos("shank_l", "hip_l_roll", 0.0)[0][1]
    assert pos("shank_r", "hip_r_roll", 0.3)[0][1] < pos("shank_r", "hip_r_roll", 0.0)[0][1]


@pytest.mark.parametrize("h,mass,sex", [*CORNERS, (1.6, 95.0, "female"), (1.75, 90.0, "male")])
def test_the_arms_hang_clear_of_the_trunk_and_hips_at_every_build(h, mass, sex):
    """The trunk's radius grows with girth; the shoulders broaden with it (anthropometry.body_dimensions), so the arms
    of heavy builds hang outside the trunk, as the default walker's do (before session 35 a 1.4 m, 100 kg man's upper
    arms were 5.5 cm inside it, a 1.6 m, 95 kg woman's 3 cm). Measured in the pose the walker stands in."""
    from walker_addon.core.simulation import Simulation

    doc = {"version": 1, "walker": {"height_m": h, "mass_kg": mass, "sex": sex}, "max_time_s": 1.0}
    sim = Simulation(parse_scenario(doc))
    m, d = sim.model, sim.data
    mujoco.mj_kinematics(m, d)
    frame = np.zeros(6)
    for s in "lr":
        for arm, other in (
            (f"upper_arm_{s}", "trunk"),
            (f"elbow_{s}", "trunk"),
            (f"forearm_{s}", f"hip_{s}"),
        ):
            gap = mujoco.mj_geomDistance(m, d, m.geom(arm).id, m.geom(other).id, 0.1, frame)
            assert gap > 0.005, (arm, other, gap)
