import math
import random

import mujoco
import numpy as np
import pytest

from walker_addon.core.anthropometry import body_dimensions
from walker_addon.core.character import LEG_JOINTS, build_model
from walker_addon.core.ik import leg_fk, leg_ik, leg_ik_paper, matmul, matvec, rot_x, rot_y, rot_z, transpose
from walker_addon.core.scenario import WalkerParams

A, B = 0.42, 0.44


def _random_reachable(rng: random.Random):
    return (
        rng.uniform(-0.6, 0.6),
        rng.uniform(-0.35, 0.6),
        rng.uniform(-0.4, 1.6),
        rng.uniform(0.02, 2.2),
        rng.uniform(-0.7, 0.4),
        rng.uniform(-0.5, 0.3),
    )


@pytest.mark.parametrize("side", ["l", "r"])
def test_fk_of_ik_is_identity_over_the_workspace(side):
    rng = random.Random(1)
    worst = 0.0
    for _ in range(3000):
        p, R = leg_fk(_random_reachable(rng), A, B, side)
        r = leg_ik(p, R, A, B, side)
        assert r.reachable
        p2, R2 = leg_fk(r.angles, A, B, side)
        worst = max(
            worst, float(np.max(np.abs(np.subtract(p, p2)))), float(np.max(np.abs(np.subtract(R, R2))))
        )
    assert worst < 1e-6


@pytest.mark.parametrize("side", ["l", "r"])
def test_paper_form_keeps_sole_flat_and_points_the_foot(side):
    rng = random.Random(2)
    for _ in range(500):
        p3 = (rng.uniform(-0.3, 0.4), rng.uniform(-0.2, 0.2), -rng.uniform(0.55, 0.84))
        if math.dist(p3, (0, 0, 0)) > 0.99 * (A + B):
            continue
        yaw = rng.uniform(-0.6, 0.6)
        r = leg_ik_paper(p3, (math.cos(yaw), math.sin(yaw)), A, B, side)
        assert r.reachable
        p, R = leg_fk(r.angles, A, B, side)
        assert np.allclose(p, p3, atol=1e-6)
        assert abs(R[2][2] - 1.0) < 1e-9  # sole parallel to the ground
        assert abs(math.atan2(R[1][0], R[0][0]) - yaw) < 1e-6  # toes along a


def test_unreachable_target_gives_flag_not_exception():
    r = leg_ik((0.0, 0.0, -2.0), rot_z(0.0), A, B, "l")
    assert not r.reachable and r.reach_error_m == pytest.approx(2.0 - (A + B), abs=1e-9)
    assert abs(r.angles[3]) < 1e-6  # straight knee, pointing at the target
    with pytest.raises(ValueError, match="side"):
        leg_ik((0.0, 0.0, -0.8), rot_z(0.0), A, B, "x")


@pytest.mark.parametrize("side", ["l", "r"])
def test_ik_agrees_with_mujoco_model(side):
    """The IK's chain is the model's chain: place the torso anywhere, solve, check the MuJoCo foot."""
    b = body_dimensions(1.75, 70, "male")
    m = build_model(WalkerParams())
    d = mujoco.MjData(m)
    R = matmul(rot_z(0.3), matmul(rot_y(0.1), rot_x(-0.05)))
    pel = (0.2, 0.1, 0.9)
    sg = 1 if side == "l" else -1
    target = (0.45, 0.1 + sg * 0.15, 0.12)
    ho = matvec(R, (0, sg * b.hip_half_width, 0))
    hip = [pel[i] + ho[i] for i in range(3)]
    rel = matvec(transpose(R), tuple(target[i] - hip[i] for i in range(3)))
    r = leg_ik(rel, matmul(transpose(R), rot_z(0.5)), b.thigh.length, b.shank.length, side)
    q = m.qpos0.copy()
    q[:3] = pel
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.array(R).flatten())
    q[3:7] = quat
    for jn, a in zip(LEG_JOINTS, r.angles, strict=True):
        q[m.jnt_qposadr[m.joint(jn.format(s=side)).id]] = a
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    fid = m.body(f"foot_{side}").id
    assert np.allclose(d.xpos[fid], target, atol=1e-6)
    fm = d.xmat[fid].reshape(3, 3)
    assert abs(fm[2, 2] - 1.0) < 1e-9 and abs(math.atan2(fm[1, 0], fm[0, 0]) - 0.5) < 1e-6
