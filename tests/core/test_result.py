import hashlib

import numpy as np
import pytest

from walker_addon.core.result import load_result, replay
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import simulate

SCEN = {
    "version": 1,
    "walker": {"speed_mps": 1.0},
    "max_time_s": 3.0,
    "fps": 30,
    "pushes": [{"time_s": 1.0, "body": "torso", "force_n": [20.0, 0.0, 0.0], "duration_s": 0.1}],
}


@pytest.fixture(scope="module")
def result():
    return simulate(parse_scenario(SCEN))


def test_result_has_every_contract_array_with_shapes(result):
    m = result.model()
    n = result.n_frames
    assert result.model_mjb.dtype == np.uint8
    assert result.qpos0.shape == (m.nq,) and result.qvel0.shape == (m.nv,)
    assert result.ctrl.shape[1] == m.nu and result.ctrl.shape[0] == result.frame_step[-1]
    assert result.pushes.shape == (1, 9) and result.pushes[0, 0] == m.body("torso").id
    assert result.qpos.shape == (n, m.nq)
    assert result.body_xpos.shape == (n, m.nbody, 3) and result.body_xquat.shape == (n, m.nbody, 4)
    assert result.foot_contact.shape == (n, 2) and result.foot_contact.dtype == bool
    assert result.com.shape == (n, 3) and result.plan.shape[1] == 2
    # frame i is the state after frame_time[i] / timestep steps; frame 0 is the initial state
    assert np.allclose(result.frame_time, result.frame_step * result.meta["timestep"])
    assert np.array_equal(result.qpos[0], result.qpos0)
    assert np.allclose(np.diff(result.frame_time), 1 / 30, atol=result.meta["timestep"])
    for k in (
        "status",
        "message",
        "reached_goal",
        "time_to_goal_s",
        "fell",
        "fall_time_s",
        "collided",
        "min_clearance_m",
        "path_length_m",
        "sim_time_s",
        "wall_time_s",
    ):
        assert k in result.summary
    for k in (
        "scenario",
        "product_version",
        "mujoco_version",
        "timestep",
        "control_rate_hz",
        "fps",
        "joint_names",
        "body_names",
    ):
        assert k in result.meta


def test_saved_result_replays_bit_for_bit(result, tmp_path):
    p = result.save(tmp_path / "r.npz")
    loaded = load_result(p)
    rep = replay(loaded)
    assert rep.identical and rep.frames_compared == result.n_frames


def test_tampered_controls_are_detected(result, tmp_path):
    loaded = load_result(result.save(tmp_path / "r.npz"))
    loaded.ctrl = loaded.ctrl.copy()
    loaded.ctrl[len(loaded.ctrl) // 2, :] += 1e-7  # (a target at its joint limit is clipped: nudge them all)
    rep = replay(loaded)
    assert not rep.identical and rep.first_mismatch_frame is not None


def test_same_scenario_gives_identical_files(result, tmp_path):
    again = simulate(parse_scenario(SCEN))
    a = result.save(tmp_path / "a.npz").read_bytes()
    b = again.save(tmp_path / "b.npz").read_bytes()
    assert hashlib.sha256(a).hexdigest() == hashlib.sha256(b).hexdigest()


def test_gait_events_ignore_a_landing_bounce():
    """A foot that bounces off the ground for a frame or two at touch-down is still in stance: the bounce
    neither starts a gait cycle nor shortens the stance, and it shows as flight (no foot down)."""
    import numpy as np

    from walker_addon.core.metrics import _heel_strikes, debounce_contact, flight_fraction

    dt = 1.0 / 30.0
    cycle = np.array([1] * 18 + [0] * 12, dtype=bool)  # 60 % stance, 1 s cycle
    bouncy = np.tile(cycle, 4)
    bouncy[31] = bouncy[32] = False  # lifts for 2 frames just after the second heel strike
    assert len(_heel_strikes(bouncy)) == 4  # the raw flags see an extra heel strike
    clean = debounce_contact(bouncy, dt)
    assert np.array_equal(clean, np.tile(cycle, 4))
    assert len(_heel_strikes(clean)) == 3
    other = ~np.tile(cycle, 4)  # the other foot down exactly while this one is up
    assert flight_fraction(np.stack([bouncy, other], axis=1)) == 2 / len(bouncy)
    assert flight_fraction(np.stack([np.tile(cycle, 4), np.tile(~cycle, 4)], axis=1)) == 0.0


@pytest.mark.parametrize("fps", [120, 240])
def test_high_frame_rates_record_every_frame_and_replay(fps):
    """Above the control rate (83 Hz) a control tick spans several frames: every one is still recorded, at
    1 / fps spacing, and the result replays bit for bit."""
    res = simulate(parse_scenario({**SCEN, "max_time_s": 1.5, "fps": fps, "pushes": []}))
    assert res.n_frames == int(1.5 * fps) + 1
    assert np.allclose(np.diff(res.frame_time), 1 / fps, atol=res.meta["timestep"])
    assert replay(res).identical


def _pitch_quat(deg: float) -> list[float]:
    """w, x, y, z of a rotation by ``deg`` about y (a foot pitching)."""
    import math

    h = math.radians(deg) / 2.0
    return [math.cos(h), 0.0, math.sin(h), 0.0]


def test_flat_foot_slide_counts_skating_not_the_heel_and_toe_rolls():
    """A stance that rolls over the heel and off the toes without sliding has no flat-foot slide, although its
    ankle travels; a flat foot that slides 3 cm has 3 cm; arrays of the wrong shape are refused with their
    shapes named."""
    import numpy as np

    from walker_addon.core.metrics import flat_foot_slide

    n = 20
    stance = np.zeros((n, 2), dtype=bool)
    stance[2:18, 0] = True
    pitch = np.zeros(n)
    pitch[2:5] = [-15.0, -10.0, -6.0]  # heel strike: toes up, rolling down
    pitch[14:18] = [6.0, 12.0, 20.0, 30.0]  # heel rise
    pos = np.zeros((n, 2, 3))
    pos[:, 0, 0] = np.where(pitch < -4.0, 0.01 * pitch / 15.0, np.where(pitch > 4.0, 0.004 * pitch, 0.0))
    quat = np.array([[_pitch_quat(p), _pitch_quat(0.0)] for p in pitch])
    still = flat_foot_slide(stance, stance, pos, quat)
    assert still == 0.0
    slid = pos.copy()
    slid[5:14, 0, 0] = np.linspace(0.0, 0.03, 9)  # the flat foot slides 3 cm
    assert abs(flat_foot_slide(stance, stance, slid, quat) - 0.03) < 1e-9
    with pytest.raises(ValueError, match=r"foot_quat \(20, 2\).*\(20, 2, 4\)"):
        flat_foot_slide(stance, stance, pos, quat[:, :, 0])
