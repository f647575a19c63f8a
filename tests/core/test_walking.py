"""Walking tests (issue 2, section 5): straight walks, sizes, turning, curves, start and stop.

Straight walks are asserted at 0.6/1.0/1.4 m/s for 1.5 and 1.9 m characters and two seeds (another seed starts
the body drifting and the arms off their pose): within 5 % of the commanded speed at 0.6 and 1.0 m/s and within
10 % at 1.4 m/s (today 0.92 for 1.5 m, walking at 0.5 sqrt(g x leg length) with the controller's brisk-walking
settings, and 0.95 for 1.9 m).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from walker_addon.core import controller
from walker_addon.core.metrics import speed_note
from walker_addon.core.navigation import NavCommand, StraightNavigator
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import Simulation


def _scenario(
    speed: float,
    height: float = 1.75,
    seconds: float = 60.0,
    seed: int = 0,
    mass: float | None = None,
    sex: str | None = None,
    stride: float | None = None,
    goal: tuple[float, float] | None = None,
):
    """A straight walk; the mass by default grows with the height squared (70 kg at 1.75 m); ``stride`` is the
    style's step_length_scale; ``goal`` (x, y), if given, is walked towards (the navigator steers)."""
    walker = {
        "speed_mps": speed,
        "height_m": height,
        "mass_kg": 70.0 * (height / 1.75) ** 2 if mass is None else mass,
    }
    if sex is not None:
        walker["sex"] = sex
    if stride is not None:
        walker["step_length_scale"] = stride
    doc = {"version": 1, "seed": seed, "walker": walker, "max_time_s": seconds}
    if goal is not None:
        doc["goal"] = {"position": list(goal)}
    return parse_scenario(doc)


def _walk(speed: float, height: float = 1.75, seconds: float = 60.0, seed: int = 0, **body):
    """:func:`_scenario` simulated (``body``: its ``mass`` and ``sex``)."""
    return Simulation(_scenario(speed, height, seconds, seed, **body)).run()


def _torso_yaw_deg(res) -> np.ndarray:
    q = res.body_xquat[:, 1]  # torso
    return np.degrees(
        np.arctan2(2 * (q[:, 0] * q[:, 3] + q[:, 1] * q[:, 2]), 1 - 2 * (q[:, 2] ** 2 + q[:, 3] ** 2))
    )


def _speed_between(res, t0: float, t1: float) -> float:
    i, j = np.searchsorted(res.frame_time, [t0, t1])
    return float(np.hypot(*(res.com[j, :2] - res.com[i, :2])) / (res.frame_time[j] - res.frame_time[i]))


@pytest.mark.parametrize("goal", [None, (12.0, 0.0)])
def test_gets_up_to_speed_within_a_few_steps(goal):
    """People set off within half a second and walk at their speed within two or three steps. From standing, the
    1.75 m walker asked for 1.3 m/s (straight ahead with no goal, or to a goal 12 m ahead) shifted its weight for
    0.7 s, took a first step in place (planned while its speed set point was still 0) and then sped up at 0.29-0.5
    m/s^2: 0.36-0.59 m/s between 2 and 4 s, 0.95-1.04 between 4 and 6 s, and 0.74-1.22 m on 4 s after the start. It
    now shifts for 0.5 s and plans its first step at controller.START_FR (the navigator setting off at it where the
    route runs straight on, planner.reactive.WalkerLimits.start_mps), and the angular-momentum correction and the
    steady push-off come in once it has walked steadily for 1 s instead of 2 s (controller.FF_STEADY_START_S):
    1.07-1.13 m/s, 1.24-1.30 m/s and 2.75-2.9 m (seeds 0-2)."""
    res = Simulation(_scenario(1.3, seconds=8.5, goal=goal)).run()
    assert res.summary["status"] == "timeout" and not res.summary["fell"], res.summary["message"]
    assert _speed_between(res, 2.0, 4.0) >= 0.75 * 1.3
    assert _speed_between(res, 4.0, 6.0) >= 0.9 * 1.3
    assert _speed_between(res, 6.0, 8.0) >= 0.93 * 1.3
    i = int(np.searchsorted(res.frame_time, 4.0))
    assert res.com[i, 0] - res.com[0, 0] > 2.3


@pytest.mark.parametrize("draw", [137, 258])
def test_brisk_walking_waits_for_the_body(draw):
    """`benchmarks.start_bench --random` draws 137 (a 1.74 m, 93 kg woman asked for 1.46 m/s with long strides and a
    14 deg lean) and 258 (a 1.54 m, 49 kg man asked for 1.59 m/s) fell: she in her third step, 2.8 s in, he slowing
    for his goal at 6.3 s. Setting off, the speed set point became brisk within the first step while the body walked
    at 0.4-0.8 m/s, and with the brisk settings her second step landed 0.72 m ahead at 1.08 m/s and braked the body
    to 0.5 m/s. The brisk settings now wait until the body walks at controller.FAST_BODY_FR of a brisk set point."""
    from benchmarks.start_bench import random_start

    sim = Simulation(parse_scenario(random_start(draw)))
    ctl = sim.controller
    # time, the body's speed over the set point's, brisk settings on
    gate: list[tuple[float, float, bool]] = []
    update = ctl.update

    def recorded(m, cmd, dt):
        q = update(m, cmd, dt)
        if ctl.speed > controller.FAST_VHAT0 * ctl.v_unit:
            gate.append((m.t, math.hypot(m.com_vel[0], m.com_vel[1]) / ctl.speed, ctl._fast > 0.0))
        return q

    ctl.update = recorded
    s = sim.run().summary
    assert s["status"] == "reached" and not s["fell"], s["message"]
    # the brisk settings came in only after the body had walked at FAST_BODY_FR of the set point
    first_on = next(i for i, g in enumerate(gate) if g[2])
    assert any(r >= controller.FAST_BODY_FR for _, r, _ in gate[: first_on + 1])
    assert gate[first_on][0] > gate[0][0]


@pytest.mark.parametrize("seed", [0, 3])
@pytest.mark.parametrize("height", [1.5, 1.9])
@pytest.mark.parametrize("speed", [0.6, 1.0, 1.4])
def test_straight_walk_60s(speed, height, seed):
    """60 s straight: no fall, holds its heading, walks at the commanded speed (within 10 % up to 1 m/s)."""
    res = _walk(speed, height, seed=seed)
    s = res.summary
    assert s["status"] == "timeout" and not s["fell"], s["message"]
    assert s["heading_deviation_deg"] < 5.0, s["heading_deviation_deg"]
    yaw = _torso_yaw_deg(res)[int(np.searchsorted(res.frame_time, 3.0)) :]
    # the trunk faces the way it walks: its yaw averaged over each 2 s (whole gait cycles; the pelvis turns
    # with every step) stays within 5 deg of the start heading
    n = len(yaw) // 60 * 60
    assert np.abs(yaw[:n].reshape(-1, 60).mean(axis=1)).max() < 5.0
    tol = 0.05 if speed <= 1.0 else 0.1
    assert abs(s["mean_speed_mps"] - speed) <= tol * speed, s["mean_speed_mps"]
    # walking, not hopping: a foot is almost always down (today at most 2.7 %; 4.9-5.7 % at 1.4 m/s while the stance
    # leg still pulled its foot up after a landing that threw the body up, see controller.PZ_FOLLOW, and 3.3-3.6 % for
    # 1.5 m while it pushed straight back up after each landing, see controller.FAST_LOAD_S)
    assert s["gait"]["flight_pct"] < 3.5, s["gait"]


@pytest.mark.parametrize("seed", [2, 9])
def test_small_character_is_not_thrown_up_by_its_landings(seed):
    """The 1.4 m character at 0.9 m/s: a low landing no longer makes the stance leg throw the body up off the
    ground (controller.LOAD_GAP). Both seeds fell before (4 of seeds 0-15 did; none of seeds 0-31 now)."""
    s = _walk(0.9, 1.4, seed=seed).summary
    assert s["status"] == "timeout" and not s["fell"], s["message"]
    assert abs(s["mean_speed_mps"] - 0.9) <= 0.05 * 0.9, s["mean_speed_mps"]


@pytest.mark.parametrize(("speed", "mass", "seed"), [(1.2, 45.0, 23), (1.2, 72.0, 4)])
def test_small_brisk_walker_slows_down_when_it_staggers(speed, mass, seed, monkeypatch):
    """The 1.4 m man near his fastest pace: a landing that throws the body sideways (over 0.11 sqrt(g x leg length),
    about 0.3 m/s) slows the set point for a while (controller.CAUTION_*), as people do when they stagger. Both walks
    stagger and slow down, and neither falls. Since the swing hip's roll feed-forward (controller.SWING_ROLL_FF)
    staggers are rare: the 1.4 / 1.45 m men at 1.1-1.3 m/s stagger 28 times in 288 walks (102 before), 12 since a
    hurried step carries its sole level (controller.HURRIED_LEVEL_S; the 60 kg man's seed 6, walked here before, no
    longer staggers), and at 1.15 m/s none of seeds 0-31 of the 44.8 kg man does (4, 8, 12, 21 and 27 did). (Before,
    seed 11 at 1.15 m/s fell without the cautions until his sole's sideways margin was narrowed,
    controller.SOLE_MARGIN_LAT_FR.)

    Since the wide step hurries sooner walking straight below brisk walking (controller.HURRY_WIDE_M_STRAIGHT,
    session 24), neither walk staggers at all, nor do the 1.4 m men of 45 and 72 kg at 1.2 or 1.3 m/s in seeds 0-31
    and 0-15: the cautions are walked here with the hurry as it was (monkeypatched; and, since session 30, with the
    swing foot's path as it was, controller.KEEP_OUT off; since session 31, with the start as it was: a first step in
    place after a 0.7 s weight shift, controller.START_*), and the walks as they are now must not stagger, fall or
    slow down either. (Until session 35 the seeds were 12 and 8; with the shoulders broadened with girth,
    anthropometry.body_dimensions, those walks no longer stagger with the hurry as it was.)"""

    now = (controller.START_FR, controller.START_SHIFT_S)
    for wide_m in (controller.HURRY_WIDE_M, controller.HURRY_WIDE_M_STRAIGHT):
        old = wide_m == controller.HURRY_WIDE_M
        monkeypatch.setattr(controller, "HURRY_WIDE_M_STRAIGHT", wide_m)
        monkeypatch.setattr(controller, "KEEP_OUT", not old)
        for name, value in zip(
            ("START_FR", "START_SHIFT_S"), (0.0, controller.SHIFT_S) if old else now, strict=True
        ):
            monkeypatch.setattr(controller, name, value)
        sim = Simulation(_scenario(speed, 1.4, seed=seed, mass=mass))
        s = sim.run().summary
        assert s["status"] == "timeout" and not s["fell"], (wide_m, s["message"])
        if wide_m == controller.HURRY_WIDE_M:
            assert sim.controller.cautions >= 1
        assert s["mean_speed_mps"] >= 0.93 * speed, (wide_m, s["mean_speed_mps"])


@pytest.mark.parametrize(
    ("speed", "height", "seed", "floor"), [(1.0, 1.75, 1, 0.95), (1.2, 1.75, 0, 0.95), (1.4, 1.5, 0, 0.83)]
)
def test_long_strides_keep_the_speed(speed, height, seed, floor):
    """Strides asked 1.3 x the norm's: the plan's steps are at most gait.STRIDE_MAX_L leg lengths, and the speed
    scale's faster plan steps quicker rather than longer (controller.STRIDE_HOLD). Before, the plan's step time sat
    at its ceiling, the scale lengthened the steps to 0.9-1 leg lengths, and these walks fell (1.0 m/s, 1.4 m/s) or
    made 0.75 of the command (1.2 m/s); the same character at the norm's stride makes 0.99 / 0.99 / 0.92."""
    s = _walk(speed, height, seconds=40.0, seed=seed, stride=1.3).summary
    assert s["status"] == "timeout" and not s["fell"], s["message"]
    assert s["mean_speed_mps"] >= floor * speed, s["mean_speed_mps"]


@pytest.mark.parametrize(("speed", "seed"), [(0.9, 2), (1.0, 0)])
def test_small_woman_walks_on_her_shorter_sole(speed, seed):
    """The 1.4 m woman (45 kg): de Leva's female foot is shorter, and the planned roll of the centre of pressure
    ended beyond where her sole lets it go (controller.COP_TOE); the plan is now held to her sole. Both walks fell
    before (1.4-1.45 m women fell in 6 of 32 walks at 0.8-1.1 m/s, none now)."""
    s = _walk(speed, 1.4, seed=seed, mass=45.0, sex="female").summary
    assert s["status"] == "timeout" and not s["fell"], s["message"]
    assert s["mean_speed_mps"] >= 0.85 * speed, s["mean_speed_mps"]


@pytest.mark.parametrize("seed", [2, 6])
def test_heavy_small_woman_keeps_her_sideways_balance(seed):
    """The 1.4 m woman at 80 kg, 1.0 m/s: her sole is 70 mm wide, and 20 mm kept inside each edge left the centre of
    pressure 15 mm either side of the ankle; the sideways sway grew over a few steps until she fell (4 of seeds 0-7 at
    this speed, seeds 1 and 2 among them). On soles narrower than 98 mm the margin is now 0.41 of the half-width
    (controller.SOLE_MARGIN_LAT_FR): 21 mm either side, and none of seeds 0-23 fell. Since the stance sole is kept from
    tipping (controller.FOOT_FLAT_*) 2 of seeds 0-23 fall again (1 at 45.7 s, and 18): see docs/method.md, "A sole
    that tips onto its edge"."""
    s = _walk(1.0, 1.4, seed=seed, mass=80.0, sex="female").summary
    assert s["status"] == "timeout" and not s["fell"], s["message"]
    assert s["mean_speed_mps"] >= 0.9, s["mean_speed_mps"]


def _stance_sole_roll_deg(res) -> float:
    """The largest sideways tilt (deg) of a sole touching the ground, over the recorded frames."""
    worst = 0.0
    for k, side in enumerate("lr"):
        q = res.body_xquat[:, res.body_index(f"foot_{side}")]
        w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
        roll = np.degrees(np.arcsin(np.clip(2.0 * (y * z + w * x), -1.0, 1.0)))  # the foot's y axis, world z
        down = res.foot_contact[:, k]
        if down.any():
            worst = max(worst, float(np.max(np.abs(roll[down]))))
    return worst


@pytest.mark.parametrize(("speed", "mass", "seed"), [(1.2, 72.0, 0), (1.2, 90.0, 1), (1.3, 90.0, 2)])
def test_stance_sole_does_not_tip_onto_its_edge(speed, mass, seed):
    """The 1.4 m man near his fastest pace: the stance ankle is run as a torque set point, and a sole that tipped
    onto its edge turned freely under the leg until he fell sideways over it (soles tipped 24-62 deg, falls at 42-56 s).
    The ankle now turns a sole tipped more than 0.1 rad back flat (controller.FOOT_FLAT_*). Without that, these walks'
    soles tip 23, 37 and 23 deg, and the last falls; with it 8.7, 9.4 and 10.3 deg. (Since the swing hip's roll
    feed-forward, controller.SWING_ROLL_FF, the walks that fell in session 19 no longer fall either way.)"""
    res = _walk(speed, 1.4, seed=seed, mass=mass)
    s = res.summary
    assert s["status"] == "timeout" and not s["fell"], s["message"]
    assert _stance_sole_roll_deg(res) < 15.0


@pytest.mark.parametrize("seed", [2, 7])
def test_heavy_short_man_walks_briskly(seed):
    """The 1.4 m man at 100 kg, 1.2 m/s (brisk for him): with servos as stiff as his whole weight asks but torque
    limits that stop growing at 90 kg, his hips and knees sat at their limits twice as often as a 45 kg walker's and
    he fell (3 of seeds 0-7, both of these, sideways and then backwards). The servo gains now stop growing at 90 kg
    too (character.STRENGTH_MASS_KG): none of seeds 0-7 falls."""
    s = _walk(1.2, 1.4, seed=seed, mass=100.0, sex="male").summary
    assert s["status"] == "timeout" and not s["fell"], s["message"]
    assert s["mean_speed_mps"] >= 0.9 * 1.2, s["mean_speed_mps"]


class _SlowIntoTightTurn(StraightNavigator):
    """The straight walk's navigator at 1.3 m/s, slowing at 0.5 m/s^2 from 8 s to ``v`` and, once nearly there,
    turning at ``w`` (a waypoint corner's tight arc, as the planner's arcs ask for)."""

    def __init__(self, v: float, w: float) -> None:
        super().__init__(1.3)
        self.v, self.w = v, w

    def command(self, t, x, y, heading, speed_now, body_speed=None):
        v = self.speed if t < 8.0 else max(self.v, self.speed - 0.5 * (t - 8.0))
        return NavCommand(v, self.w if t > 8.0 + 0.8 * (self.speed - self.v) / 0.5 else 0.0)


@pytest.mark.parametrize("seed", [0, 2])
def test_small_man_slows_into_a_tight_turn(seed):
    """The 1.4 m man slowing from 1.3 m/s into a turn of 0.85 rad/s at 0.32 m/s: his slow steps took the gait's
    longest step time (0.65 s, long for his short legs) and the sideways sway grew until he fell (both seeds; 7 of
    seeds 0-11). Walking a turn, the step time is now at most 0.65 s x sqrt(leg length / 0.935 m)
    (controller.TURN_T_LEG_M): 2 of seeds 0-11 fall (5 and 7)."""
    doc = {
        "version": 1,
        "seed": seed,
        "walker": {"speed_mps": 1.3, "height_m": 1.4, "mass_kg": 45.0, "sex": "male"},
        "max_time_s": 24.0,
    }
    sim = Simulation(parse_scenario(doc))
    sim.navigator = _SlowIntoTightTurn(0.32, 0.85)
    s = sim.run().summary
    assert s["status"] == "timeout" and not s["fell"], s["message"]
    assert s["path_length_m"] > 10.0, s["path_length_m"]  # it walked on round the turn (about 12 m)


def test_faster_command_never_walks_slower():
    """A command beyond what the gait walks is walked at the gait's fastest (controller.SPEED_MAX_FR): the 1.5 m
    character asked for 1.6 m/s walks as fast as asked for 1.4 m/s (30 s walks: 1.25 m/s at 1.4; at 1.6 it made 1.10
    m/s when the faster set point was walked as such)."""
    v14 = _walk(1.4, 1.5, seconds=30.0).summary["mean_speed_mps"]
    s16 = _walk(1.6, 1.5, seconds=30.0).summary
    assert s16["mean_speed_mps"] >= 0.97 * v14, (v14, s16["mean_speed_mps"])
    # the summary says how fast this character walks at most: 0.505 sqrt(g x leg length) and no faster than a 0.47 s
    # step (controller.MAX_SPEED_STEP_S), 1.41 m/s for 1.5 m
    assert 1.4 < s16["max_speed_mps"] < 1.45, s16["max_speed_mps"]
    # and the outcome's message says both: the set point held, and the speed really walked (short of the asked)
    note = speed_note(s16, parse_scenario({"version": 1, "walker": {"speed_mps": 1.6}}))
    assert "set point held to 1.4" in note and f"it walked at {s16['mean_speed_mps']:.2f} m/s" in note, note


def test_speed_note_speaks_only_of_a_short_straight_walk():
    """The clause about the speed walked: only for a walk with no goal (a navigated walk slows for its turns and
    its goal) that did not fall and made less than 0.9 of the speed asked."""
    s = {"max_speed_mps": 1.5, "mean_speed_mps": 1.2, "fell": False}
    straight = parse_scenario({"version": 1, "walker": {"speed_mps": 1.4}})
    to_goal = parse_scenario({"version": 1, "walker": {"speed_mps": 1.4}, "goal": {"position": [8.0, 0.0]}})
    assert "it walked at 1.20 m/s, 0.86 of the speed asked" in speed_note(s, straight)
    assert speed_note(s, to_goal) == ""
    assert speed_note({**s, "fell": True}, straight) == ""
    assert speed_note({**s, "mean_speed_mps": 1.27}, straight) == ""
    assert speed_note({**s, "mean_speed_mps": None}, straight) == ""


def test_walks_60s_at_1mps_without_falling():
    res = _walk(1.0)
    assert res.summary["status"] != "fell", res.summary["message"]
    yaw = _torso_yaw_deg(res)[int(np.searchsorted(res.frame_time, 3.0)) :]
    # the trunk twists with each stride (today up to ~11-13 deg at brisk plan speeds, more than a person's;
    # see the walking issue's notes), never further
    assert np.abs(yaw).max() < 14.0


def test_walk_is_human_in_its_timing_and_joint_curves():
    """The walk's gait figures: stance share, hip/knee curve shapes and swing knee flexion like a person's
    (the floors are today's figures, below the issue's goals; see the closing notes)."""
    res = _walk(1.0, seconds=30.0)
    g = res.summary["gait"]
    assert 50.0 <= g["stance_pct"] <= 68.0, g
    # ankle r: 0.41 while the push-off began at 1.0 m/s (PUSH_VHAT), 0.83 now
    assert g["hip_r"] >= 0.9 and g["knee_r"] >= 0.88 and g["ankle_r"] >= 0.75, g
    assert g["peak_swing_knee_flexion_deg"] >= 45.0, g
    assert 80.0 <= g["cadence_spm"] <= 130.0, g
    # feet do not skate: flat on the ground, the ankle stays within 2.5 cm of where the sole first lay flat
    # (1.5 cm today at 30 fps; the foot rocks a few degrees on its soft contact)
    assert g["flat_foot_slide_m_per_stance"] <= 0.025, g


def _foot_pitch_deg(res, side: str) -> np.ndarray:
    """The foot's pitch in the world (toes down positive) per frame, from its recorded orientation."""
    q = res.body_xquat[:, res.body_index(f"foot_{side}")]
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    fwd_z = 2.0 * (x * z - w * y)  # the foot's x axis, world z component
    return np.degrees(np.arcsin(np.clip(-fwd_z, -1.0, 1.0)))


@pytest.mark.parametrize("height", [1.5, 1.9])
def test_slow_walk_keeps_both_feet_down_as_people_do(height):
    """At 0.6 m/s people spend about a quarter of the cycle with both feet down. The trailing toes push off
    (PUSH_OFF_SLOW) and stay on the ground while the other foot takes the weight, then roll off the toes
    (PUSH_VHAT): double support at least 17 % of the cycle (21 % today; 5-6 % when the trailing leg lifted its
    foot within ~40 ms of the other's landing, 16 % while the foot lifted flat), and stance near people's 60 %."""
    doc = {"version": 1, "walker": {"speed_mps": 0.6, "height_m": height}, "max_time_s": 30.0}
    s = Simulation(parse_scenario(doc)).run().summary
    assert s["status"] == "timeout" and not s["fell"], s["message"]
    g = s["gait"]
    assert g["double_support_pct"] >= 17.0, g
    assert 55.0 <= g["stance_pct"] <= 65.0, g


@pytest.mark.parametrize("speed", [0.6, 0.8])
def test_slow_walk_rolls_off_its_toes(speed):
    """Slower than people's own pace the trailing foot rolls off its toes too (controller.PUSH_VHAT from 0.1
    sqrt(g x leg length)): the ankle plantarflexes after toe-off (people: -20 deg; today -17 to -19 deg) and its
    curve follows people's (r 0.62-0.71 today; 0.29-0.36 when the foot lifted flat below 1.0 m/s)."""
    res = _walk(speed, seconds=30.0)
    g = res.summary["gait"]
    assert res.summary["status"] == "timeout", res.summary["message"]
    assert g["ankle_r"] >= 0.55 and g["knee_r"] >= 0.9 and g["hip_r"] >= 0.75, g
    ankle = res.summary["gait_curves_deg"]["ankle_curve_deg"]
    assert min(ankle[28:41]) <= -12.0, ankle  # 56-80 % of the cycle (it stayed above +2 deg before)


def test_pushes_off_at_its_own_pace():
    """Near people's own pace the trailing foot rolls off its toes and the ankle plantarflexes at toe-off
    (controller.PUSH_VHAT): the ankle curve follows people's (r 0.43 with the foot lifted flat, 0.68 with the
    swinging foot's pitch bounded at 70 deg, 0.75 with the toe roll planned over 6 % of the swing, 0.83 now that the
    swing starts from the rolled foot and the ankle servo gets there at once: SWING_ANKLE_TV), the ankle
    plantarflexes to about -14 deg just after toe-off (people: -20), and the swinging foot is never pitched much
    beyond a person's (people's rear foot reaches ~72 deg toes down; here ~75 deg at most, SWING_PITCH_MAX)."""
    res = _walk(1.3, seconds=30.0)
    g = res.summary["gait"]
    assert res.summary["status"] == "timeout", res.summary["message"]
    assert g["ankle_r"] >= 0.8 and g["knee_r"] >= 0.9 and g["hip_r"] >= 0.9, g
    ankle = res.summary["gait_curves_deg"]["ankle_curve_deg"]  # 0, 2, ..., 100 % of the cycle
    assert min(ankle[28:41]) <= -10.0, ankle  # 56-80 %: toe-off and early swing (people: -20 deg)
    keep = res.frame_time >= 3.0
    for side in "lr":
        assert _foot_pitch_deg(res, side)[keep].max() < 78.0


def test_brisk_walk_pushes_off():
    """Brisk walking pushes off too (controller.PUSH_VHAT up to 0.56 sqrt(g x leg length), the heel rising as high
    as without the push-off: PUSH_BRISK_VHAT): 1.75 m asked for 1.5 m/s rolls off its toes, its ankle curve follows
    people's (r 0.71-0.79 today; 0.41 when the foot lifted flat above 0.47 sqrt(g x leg length)), and it walks
    faster than it did (0.880 of the command over 60 s; 0.859 then)."""
    res = _walk(1.5)
    s = res.summary
    g = s["gait"]
    assert s["status"] == "timeout" and not s["fell"], s["message"]
    assert g["ankle_r"] >= 0.65 and g["knee_r"] >= 0.93, g
    assert s["mean_speed_mps"] >= 0.87 * 1.5, s["mean_speed_mps"]
    ankle = s["gait_curves_deg"]["ankle_curve_deg"]
    assert min(ankle[28:41]) <= -10.0, ankle  # 56-80 % of the cycle: plantarflexed after toe-off


def test_walk_result_replays_bit_for_bit():
    from walker_addon.core.result import replay

    res = _walk(1.0, seconds=8.0)
    assert replay(res).identical


class _Commanded:
    """A navigator that sends fixed commands, then asks the walker to stop for the last seconds."""

    plan_xy = np.zeros((0, 2))
    unreachable = False
    message = ""

    def __init__(self, speed: float, yaw_rate: float, stop_at: float) -> None:
        self.speed, self.yaw_rate, self.stop_at = speed, yaw_rate, stop_at

    def command(self, t, x, y, heading, speed_now, body_speed=None):
        from walker_addon.core.navigation import NavCommand

        if t >= self.stop_at:
            return NavCommand(0.0, 0.0, "stop", True)
        return NavCommand(self.speed, self.yaw_rate, "walk", False)


def _commanded(speed: float, yaw_rate: float, stop_at: float, seconds: float):
    sim = Simulation(parse_scenario({"version": 1, "max_time_s": seconds}))
    sim.navigator = _Commanded(speed, yaw_rate, stop_at)
    return sim, sim.run()


def _yaw_turned_deg(res) -> float:
    yaw = np.unwrap(np.radians(_torso_yaw_deg(res)))
    return float(np.degrees(yaw[-1] - yaw[0]))


@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_turns_on_the_spot_and_stops(direction):
    sim, res = _commanded(0.0, direction * 1.2, stop_at=4.0, seconds=7.0)
    assert res.summary["status"] != "fell", res.summary["message"]
    turned = _yaw_turned_deg(res)
    assert direction * turned >= 160.0, turned
    # on the spot: the centre of mass stays within half a metre of where it started
    assert np.hypot(*(res.com[-1, :2] - res.com[0, :2])) < 0.5
    assert sim.controller.tel.phase == "stand"


@pytest.mark.parametrize("direction", [1.0, -1.0])
@pytest.mark.parametrize("height", [1.5, 1.9])
def test_step_turn_180_in_4_steps(height, direction):
    """Turning on the spot at the navigator's rate for it: the trunk has turned 180 deg by the 4th touch-down
    (before the 5th) for a small and a tall character, without falling or wandering off."""
    from walker_addon.core.planner.reactive import WalkerLimits

    rate = direction * WalkerLimits().yaw_rate_turn_max
    sc = parse_scenario(
        {
            "version": 1,
            "max_time_s": 6.0,
            "walker": {"height_m": height, "mass_kg": 70.0 * (height / 1.75) ** 2},
        }
    )
    sim = Simulation(sc)
    sim.navigator = _Commanded(0.0, rate, stop_at=4.5)
    ctl = sim.controller
    touch_downs: list[float] = []
    orig = ctl._touch_down

    def touch_down(m, plan):
        orig(m, plan)
        touch_downs.append(m.t)

    ctl._touch_down = touch_down
    res = sim.run()
    assert res.summary["status"] != "fell", res.summary["message"]
    yaw = np.unwrap(np.radians(_torso_yaw_deg(res)))
    turned = direction * (yaw - yaw[0])
    assert turned.max() >= np.pi, np.degrees(turned.max())
    t180 = float(res.frame_time[int(np.argmax(turned >= np.pi))])
    assert sum(t <= t180 for t in touch_downs) <= 4, (t180, touch_downs)
    assert np.hypot(*(res.com[-1, :2] - res.com[0, :2])) < 0.5


@pytest.mark.parametrize(("height", "speed"), [(1.75, 1.3), (1.5, 1.4)])
def test_straight_walk_to_a_goal_walks_as_well_as_with_no_goal(height, speed):
    """40 s towards a goal 80 m straight ahead: as fast, and with as human an ankle curve, as the same walk with no
    goal (which nothing steers). Until session 26 the navigator's short lookahead and the body's sway fed each other
    and the walker wove from side to side, a quarter of the time faster than the gait counts as straight, so its
    push-off and angular-momentum correction never came in: 1.75 m at 1.3 m/s made 1.06 m/s against 1.27 (ankle
    r 0.48 against 0.82), and 1.5 m at 1.4 m/s fell (planner.reactive.LOOKAHEAD_S)."""
    out = {}
    for goal in (None, (80.0, 0.0)):
        s = Simulation(_scenario(speed, height, 40.0, goal=goal)).run().summary
        assert s["status"] == "timeout" and not s["fell"], (goal, s["message"])
        out[goal is not None] = (s["mean_speed_mps"], s["gait"]["ankle_r"])
    assert out[True][0] >= 0.97 * out[False][0], out
    assert out[True][1] >= out[False][1] - 0.05, out


def test_walks_a_curve():
    sim, res = _commanded(0.8, 0.4, stop_at=20.0, seconds=12.0)
    assert res.summary["status"] != "fell", res.summary["message"]
    assert _yaw_turned_deg(res) >= 120.0


def test_starts_from_standing_and_stops():
    sim, res = _commanded(1.0, 0.0, stop_at=6.0, seconds=10.0)
    s = res.summary
    assert s["status"] != "fell", s["message"]
    assert sim.controller.tel.phase == "stand" and sim.controller.stopped_at is not None
    assert np.hypot(*res.com[-1, :2]) > 1.5  # it walked
    # standing still at the end: the centre of mass hardly moves over the last half second
    assert np.hypot(*(res.com[-1, :2] - res.com[-16, :2])) < 0.03


def test_angular_momentum_correction_keeps_the_walk_at_speed(monkeypatch):
    """The capture point corrected for the swing leg's angular momentum (steady straight walking) is what keeps
    a 1 m/s walk at its speed: without it the same walk falls short; with it the learnt momentum at touch-down
    is the measured ~0.1 x mass x speed x height, and the correction is fully in use."""
    import walker_addon.core.controller as ctl_mod

    # the push-off (controller.PUSH_VHAT) is on at 1 m/s and speeds the walk up by itself: left out here
    monkeypatch.setattr(ctl_mod, "PUSH_VHAT", (9.0, 9.1, 9.2, 9.3))

    def walk(ff: float):
        monkeypatch.setattr(ctl_mod, "ANGMOM_FF", ff)
        sc = parse_scenario({"version": 1, "walker": {"speed_mps": 1.0}, "max_time_s": 30.0})
        sim = Simulation(sc)
        res = sim.run()
        return res.summary["mean_speed_mps"], sim.controller

    v_off, _ = walk(0.0)
    v_on, ctl = walk(1.0)
    assert v_on >= 0.95 and v_on - v_off >= 0.03, (v_on, v_off)  # today 0.965 vs 0.920 over 3-30 s
    assert 0.05 <= ctl.l_end_norm <= 0.2, ctl.l_end_norm
    assert ctl.ff_now == pytest.approx(1.0)


def test_angular_momentum_correction_moves_the_capture_point_back_by_what_is_to_come():
    """d = -(L at touch-down - L now) / (m z omega) along the stance foot's direction, z = g / omega^2; none
    while the correction is not in use (turning, changing speed, standing)."""
    import dataclasses
    import math

    from walker_addon.core.controller import ANGMOM_FF, G

    sim = Simulation(parse_scenario({"version": 1, "walker": {"speed_mps": 1.0}, "max_time_s": 1.0}))
    ctl = sim.controller
    m = sim._measure()
    st = ctl.feet["r"]
    st.yaw = math.radians(30.0)
    c, s = math.cos(st.yaw), math.sin(st.yaw)
    m = dataclasses.replace(
        m, com_vel=(1.0 * c, 1.0 * s, 0.0), angmom=(3.0 * s, -3.0 * c, 5.0)
    )  # L_pitch = -3
    ctl.speed, ctl.l_end_norm = 1.0, 0.1
    ctl.ff_now = 0.0
    ctl._ff = ctl._ff_share()  # the share in use, as each control tick computes it
    assert ctl._ff == 0.0
    assert ctl._angmom_ahead(m, st, (0.0, 0.0)) == (0.0, 0.0)
    ctl.ff_now = 1.0
    ctl._ff = ctl._ff_share()
    assert ctl._ff == 1.0
    x, y = ctl._angmom_ahead(m, st, (0.0, 0.0))
    l_end = 0.1 * ctl.b.mass * 1.0 * ctl.b.height
    d = -ANGMOM_FF * (l_end + 3.0) * ctl.omega / (ctl.b.mass * G)
    assert d < 0.0
    assert (x, y) == pytest.approx((d * c, d * s), abs=1e-12)


@pytest.mark.parametrize("force_y", [100.0, -100.0])
def test_recovers_from_sideways_pushes_in_every_phase(force_y):
    """A 100 N sideways push for 0.2 s (20 N*s) at 1.3 m/s, at four phases of a step: the walker steps and keeps
    walking. Pushed towards its stance foot it hurries the step so that the stance foot can step out (without
    that it fell at two of eight such pushes). Of the 24 such pushes of ``benchmarks.push_grid`` at 9, 13 and 21 s it
    survives all 24 since the straight walk's wide step hurries more and may go wider (controller.
    HURRY_WIDE_RATE, LAT_MAX; 22 before; of all its 72 pushes of 100-200 N, 66 against 54, and 68
    since a hurried step carries its sole level, HURRIED_LEVEL_S). These are the pushes at 13 s."""
    _survives_sideways_pushes_at_13_s({"speed_mps": 1.3}, force_y, after_s=5.0)


@pytest.mark.parametrize("force_y", [100.0, -100.0])
def test_slow_walk_catches_sideways_pushes_in_every_phase(force_y):
    """At 0.6 m/s, a 100 N sideways push for 0.2 s at four phases of a step. The slow walk's steps are long in time,
    and the wide step that catches the body began to hurry only once the capture point ran 0.2 m beyond a step's
    width: it landed late and short, and the walker fell at +y 13.15 s and -y 13.0 s (and at +y 9.15 and 9.45 s).
    Walking straight below brisk walking it now hurries from 0.05 m beyond (controller.HURRY_WIDE_M_STRAIGHT): the
    72 pushes of 100-200 N at 9, 13 and 21 s of ``benchmarks.push_grid --speed 0.6`` are survived 61 times (46)."""
    _survives_sideways_pushes_at_13_s({"speed_mps": 0.6}, force_y, after_s=6.0)


def _survives_sideways_pushes_at_13_s(walker: dict, force_y: float, after_s: float) -> None:
    """0.2 s torso pushes of ``force_y`` N at four phases of a step from 13 s: each walk, ``after_s`` past the push,
    has not fallen."""
    _survives_pushes_at_13_s(walker, [0.0, force_y, 0.0], after_s)


def _survives_pushes_at_13_s(walker: dict, force_n: list[float], after_s: float) -> None:
    """0.2 s torso pushes of ``force_n`` (x, y, z; N) at four phases of a step from 13 s: each walk, ``after_s``
    past the push, has not fallen."""
    for t in (13.0, 13.15, 13.3, 13.45):
        doc = {
            "version": 1,
            "walker": walker,
            "max_time_s": t + after_s,
            "pushes": [{"time_s": t, "body": "torso", "force_n": force_n, "duration_s": 0.2}],
        }
        s = Simulation(parse_scenario(doc)).run().summary
        assert s["status"] == "timeout" and not s["fell"], (t, s["message"])


@pytest.mark.parametrize("force_y", [100.0, -100.0])
def test_short_walker_steps_out_wide_and_soon_after_a_sideways_push(force_y):
    """The 1.5 m, 51 kg walker at 1.2 m/s pushed sideways with 100 N for 0.2 s at four phases of a step: pushed
    towards its swing side, the wide step that catches the body hurries (controller.HURRY_WIDE_RATE) and may
    go out to 0.65 leg lengths (LAT_MAX). Before, that step landed late and short of the capture point, and
    the walker fell stepping after it: 3 of these 8 pushes threw it (+y at 13.0 and 13.15 s, -y at 13.45 s); over the
    72 pushes of 100-200 N at 9, 13 and 21 s it survives 44 against 24 (53 since a hurried step carries its sole
    level, controller.HURRIED_LEVEL_S)."""
    walker = {"height_m": 1.5, "mass_kg": 70.0 * (1.5 / 1.75) ** 2, "speed_mps": 1.2}
    _survives_sideways_pushes_at_13_s(walker, force_y, after_s=6.0)


@pytest.mark.parametrize(
    ("route", "at", "side"),
    [("goal", 9.0, "+y"), ("goal", 9.0, "-y"), ("curve", 12.0, "+y"), ("curve", 12.0, "-y")],
)
def test_pushed_sideways_walking_to_a_goal_or_round_a_curve_steps_out(route, at, side):
    """The default walker (1.75 m at 1.3 m/s) pushed sideways with 150 N for 0.2 s at four phases of a step, in its
    own frame, walking towards a goal 60 m ahead (the navigator steers back towards its route after the push) or round
    a circle of 5 m (``benchmarks.push_grid --route goal|curve``). Until session 26 no step hurried, and footsteps went
    out no further than 0.6 leg lengths, once the yaw rate asked for reached 0.1 rad/s: in a curve, and in every walk
    to a goal as soon as the navigator steered back after the push. These walks fell 4 times of 8 towards the goal
    (at 9 s; at 13 s, -y, the first phase still falls now) and 4 times of 8 in the curve; of ``push_grid``'s
    100-200 N pushes towards a goal (four walkers, 96) 35 were survived, round curves (six, 144) 66; now 83 and 125
    (89 and 129 with the navigator's longer lookahead in the open, planner.reactive.LOOKAHEAD_*)."""
    _survives_pushes_on_route(1.75, 1.3, route, at, side, 150.0)


@pytest.mark.parametrize("side", ["+y", "-x"])
def test_pushed_turning_on_the_spot_steps_out(side):
    """The 1.5 m, 51 kg walker turning on the spot from standing towards a goal 4 m behind it (``benchmarks.push_grid
    --route spot``), pushed with 100 N for 0.2 s at four phases of the turn: to its left, or from the front. Turning
    on the spot the steps now hurry too (session 26): the wide step from controller.HURRY_WIDE_M beyond a step's
    width, and the step once the capture point is HURRY_SPOT_BACK_M behind the stance heel or ahead of its toes.
    Before, 2 of each 4 walks fell (from the front still 2 with the wide step's hurry alone); of push_grid's 144
    pushes of 60-150 N during the turn (three walkers, either way along and across) 79 were survived, now 113."""
    _survives_pushes_on_route(1.5, 1.2, "spot", 2.0, side, 100.0)


@pytest.mark.parametrize("side", ["+y", "-y"])
def test_pushed_sideways_turning_on_the_spot_holds_the_turn(side):
    """The default walker (1.75 m) turning on the spot from standing towards a goal 4 m behind it, pushed sideways
    with 100 N for 0.2 s at four phases of the turn (``benchmarks.push_grid --route spot``). The turn's slow steps
    and its opening feet left the catching steps late and turned them, so that the push became a fall backwards:
    before session 28 two of each four walks fell, either way. Now a footstep wanted beyond the sideways reach hurries
    the step (controller.SPOT_REACH_M), and a step hurried that much holds the turn (SPOT_HOLD_*): the walker steps
    in place at the gait's pace, its feet not turned, and turns on afterwards. Of push_grid's 144 pushes of 60-150 N
    during the turn (three walkers, either way along and across) 113 were survived, now 134."""
    _survives_pushes_on_route(1.75, 1.3, "spot", 2.0, side, 100.0)


def test_a_step_hurried_on_the_spot_holds_the_turn():
    """controller.WalkController on the spot: the step hurries from the footstep the stepping strategy wants beyond
    the sideways reach (``_beyond_reach``): none up to SPOT_REACH_M, fully HURRY_M beyond. A hurry of SPOT_HOLD_K or
    more holds the turn for SPOT_HOLD_S: the next ticks ask for no turning (no footstep turned, no slow turn step),
    until the navigator asks for a forward speed above SPOT_HOLD_CANCEL_MPS; the rest of that turn is stepped at the
    gait's pace."""
    from walker_addon.core.controller import (
        HURRY_M,
        SPOT_HOLD_CANCEL_MPS,
        SPOT_HOLD_K,
        SPOT_HOLD_S,
        SPOT_REACH_M,
        Command,
    )

    ctl, m = _controller_standing()
    turn = Command(speed_mps=0.0, yaw_rate_rps=1.2)
    ctl.cmd = turn
    assert ctl._on_spot()
    # the capture point over the stance sole: no other hurry
    _stance_foot_beside_capture_point(ctl, m, 0.0)
    k_low = 0.8 * SPOT_HOLD_K
    for beyond, want in ((-0.2, 0.0), (SPOT_REACH_M, 0.0), (SPOT_REACH_M + k_low * HURRY_M, k_low)):
        ctl._beyond_reach = beyond
        assert ctl._hurry(m) == pytest.approx(want, abs=1e-9), beyond
        assert ctl._spot_hold_until < m.t  # under SPOT_HOLD_K: the turn goes on
    ctl._beyond_reach = SPOT_REACH_M + HURRY_M
    assert ctl._hurry(m) == pytest.approx(1.0)
    assert ctl._spot_hold_until == pytest.approx(m.t + SPOT_HOLD_S)
    # held: the tick asks for no turning, whatever the navigator asks
    ctl._beyond_reach = -1.0
    ctl.update(m, turn, 0.012)
    assert ctl.cmd.yaw_rate_rps == 0.0 and not ctl._on_spot()
    assert ctl._spot_held  # and the rest of this turn is not slowed (TURN_STEP_TIME)
    # walking on ends the hold at once
    ctl.update(m, Command(speed_mps=SPOT_HOLD_CANCEL_MPS + 0.05, yaw_rate_rps=1.2), 0.012)
    assert ctl.cmd.yaw_rate_rps == 1.2 and ctl._spot_hold_until < m.t


def test_the_contract_example_survives_its_push():
    """CONTRACT.md's example scenario as written: the 1.75 m walker sets off towards its waypoint and is pushed to
    its left with 350 N for 0.2 s at 3.0 s (70 N*s on 70 kg). The navigator steers back towards the route at up to
    0.6 rad/s while the body flies on to the left; before session 33 the footsteps turned away from where the body
    went (feet from 32 to -53 deg of yaw in 1.5 s), the sideways fall became a backward one and the walker fell at
    5.02 s. Now a wide step's hurry holds the steering away from the body's motion (controller.STEER_HOLD_*), and it
    reaches its goal and stops."""
    import copy

    from benchmarks.start_bench import CONTRACT_EXAMPLE

    s = Simulation(parse_scenario(copy.deepcopy(CONTRACT_EXAMPLE))).run().summary
    assert s["status"] == "reached", s["message"]


def test_a_wide_step_hurried_while_steering_holds_the_steering_away_from_the_body():
    """controller.WalkController walking and steering: a wide step's hurry of STEER_HOLD_K or more holds the steering
    for STEER_HOLD_S. Held, a yaw rate that would turn the walker away from the way its centre of mass moves is not
    followed; one towards it is; a turn on the spot is not held so (SPOT_HOLD_* instead)."""
    import dataclasses

    from walker_addon.core.controller import HURRY_M, HURRY_WIDE_M_TURN, STEER_HOLD_K, STEER_HOLD_S, Command

    ctl, m = _controller_standing()
    ctl.tel.phase = "walk"
    ctl.speed = 0.8
    ctl.cmd = Command(speed_mps=0.8, yaw_rate_rps=-0.3)

    def capture_point_out(by: float) -> None:
        # the capture point ``by`` beyond a step's width towards the swing side
        _stance_foot_beside_capture_point(ctl, m, 2.0 * ctl.half_width + HURRY_WIDE_M_TURN + by)

    capture_point_out(0.8 * STEER_HOLD_K * HURRY_M)
    assert ctl._hurry(m) == pytest.approx(0.8 * STEER_HOLD_K, abs=1e-9)
    assert ctl._steer_hold_until < m.t  # under STEER_HOLD_K: steering goes on
    capture_point_out(HURRY_M)
    assert ctl._hurry(m) == pytest.approx(1.0)
    assert ctl._steer_hold_until == pytest.approx(m.t + STEER_HOLD_S)
    # the body moving to the walker's left: turning right (away) is held, turning left (towards it) is not
    h = ctl.heading_des
    m2 = dataclasses.replace(m, com_vel=(0.8 * math.cos(h + 0.5), 0.8 * math.sin(h + 0.5), 0.0))
    ctl.update(m2, Command(speed_mps=0.8, yaw_rate_rps=-0.3), 0.012)
    assert ctl.cmd.yaw_rate_rps == 0.0
    ctl.update(m2, Command(speed_mps=0.8, yaw_rate_rps=0.3), 0.012)
    assert ctl.cmd.yaw_rate_rps == 0.3
    # a turn on the spot is not held so
    ctl.update(m2, Command(speed_mps=0.0, yaw_rate_rps=-1.2), 0.012)
    assert ctl.cmd.yaw_rate_rps == -1.2


def test_a_step_pushed_towards_the_stance_foot_lands_within_hurry_step_s():
    """controller.WalkController walking: the capture point beyond the stance sole's outer edge (pushed towards the
    stance foot, where the swing foot cannot step) hurries the step, fully HURRY_M beyond. The step's clock then runs
    twice as fast, or, in a step planned longer than 2 x HURRY_STEP_S (a slow walk), T / HURRY_STEP_S times as fast:
    fully hurried from its start, the step lands within HURRY_STEP_S (session 34; before, half its planned time,
    0.33 s of a 0.65 s step)."""
    import dataclasses

    from walker_addon.core.controller import HURRY_M, HURRY_STEP_S, Command

    ctl, m = _controller_standing()
    ctl.tel.phase = "walk"
    ctl.speed = 0.6
    cmd = Command(speed_mps=0.6, yaw_rate_rps=0.0)
    ctl.cmd = cmd
    st = ctl.tel.stance
    # the capture point HURRY_M beyond the stance sole's outer edge
    _stance_foot_beside_capture_point(ctl, m, -(0.5 * ctl.b.foot_width + HURRY_M))
    assert ctl._hurry(m) == pytest.approx(1.0)
    assert ctl._hurry_out == pytest.approx(1.0)
    dt = 0.012
    plan = ctl._adapted_plan(0.6)
    for T, rate in ((0.65, 0.65 / HURRY_STEP_S), (0.5, max(2.0, 0.5 / HURRY_STEP_S)), (0.4, 2.0)):
        ctl.tel.plan = dataclasses.replace(plan, step_time_s=T, double_support_s=0.2 * T)
        ctl.tel.step_time = 0.05
        ctl.update(m, cmd, dt)
        assert ctl.tel.phase == "walk" and ctl.tel.stance == st  # no touch-down yet
        assert ctl.tel.step_time - 0.05 == pytest.approx(rate * dt), T
    # the capture point back over the sole: no hurry, the clock at its own pace
    _stance_foot_beside_capture_point(ctl, m, 0.0)
    ctl.tel.step_time = 0.05
    ctl.update(m, cmd, dt)
    assert ctl._hurry_out == 0.0 and ctl.tel.step_time - 0.05 == pytest.approx(dt)


@pytest.mark.parametrize(("t", "side", "force"), [(9.45, "+y", 100.0), (9.45, "-y", 150.0)])
def test_slow_short_walker_pushed_towards_its_stance_foot_steps_in_time(t, side, force):
    """The 1.5 m, 51 kg walker at 0.8 m/s (its steps planned 0.65 s long) pushed sideways for 0.2 s: the step that had
    to land beside the stance foot, so that the stance foot could step out, hurried at twice its pace (0.33 s) and the
    walker fell after each of these pushes. Fully hurried, that step now lands within 0.3 s (controller.HURRY_STEP_S):
    ``benchmarks.push_grid --height 1.5 --speed 0.8 --at 9`` 14 -> 15 of 24 (this grid's push at 9.0 s of 100 N to the
    walker's right is now one it falls after; docs/method.md)."""
    from benchmarks.push_grid import run_push

    assert run_push((1.5, 0.8, t, side, force, "none", 5.0, 0.0)), f"fell after the push at {t:.2f} s"


def test_a_stance_sole_rolling_onto_its_toes_is_turned_back_down():
    """controller.WalkController._stance_ankle in single support: the capture-point law's torque for the centre of
    pressure asked for; with the stance sole pitched toes down more than TIPTOE_DEADBAND (its heel up), the ankle
    dorsiflexes more by TIPTOE_K x m g L per radian beyond, and not at all within the deadband."""
    import dataclasses

    from walker_addon.core.controller import TIPTOE_DEADBAND, TIPTOE_K

    ctl, m = _controller_standing()
    a = m.ankle_pos["l"]
    yaw = ctl.feet["l"].yaw
    ctl.zmp_now = (a[0] + 0.15 * math.cos(yaw), a[1] + 0.15 * math.sin(yaw))  # near the toe edge

    def target(pitch: float) -> float:
        q: dict[str, float] = {}
        ctl._stance_ankle(q, dataclasses.replace(m, foot_pitch={"l": pitch, "r": 0.0}), "l")
        return q["ankle_l_pitch"]

    flat = target(0.0)
    assert flat < m.joint_q["ankle_l_pitch"]  # plantarflexion: the pressure towards the toes
    assert target(TIPTOE_DEADBAND - 0.01) == flat
    for beyond in (0.1, 0.4):
        extra = (target(TIPTOE_DEADBAND + beyond) - flat) * ctl.ankle_kp  # more dorsiflexion torque, N*m
        assert extra == pytest.approx(TIPTOE_K * ctl._mgl * beyond, rel=1e-9)


def test_a_walker_slowing_hard_stays_on_its_soles():
    """`benchmarks.stop_survey` draw 742 (a 1.62 m, 82 kg man with long strides and an 11.5 deg lean) slows from
    1.27 m/s towards his goal. His stance ankle asked for the pressure at the toe edge to brake, the sole tipped onto its
    toes and rolled on to 62 deg within 0.4 s, the body rose 15 cm and he fell at 15.2 s. Now a sole pitched beyond
    controller.TIPTOE_DEADBAND is turned back down (TIPTOE_K): his soles pitch at most 0.5 rad in single support, and
    he reaches his goal and stops."""
    from benchmarks.stop_survey import stop_scenario

    sim = Simulation(parse_scenario(stop_scenario(742)))
    ctl = sim.controller
    stance_ankle = ctl._stance_ankle
    pitch: list[float] = []

    def recorded(q, m, st):
        pitch.append(m.foot_pitch[st])
        stance_ankle(q, m, st)

    ctl._stance_ankle = recorded
    s = sim.run().summary
    assert s["status"] == "reached" and s["message"].endswith("and stopped"), s["message"]
    assert 0.3 < max(pitch) < 0.5  # tipped, and turned back


def _stance_foot_beside_capture_point(ctl, m, lat: float) -> None:
    """Moves the stance foot of controller ``ctl`` so that the capture point measured in ``m`` lies ``lat`` m from it
    sideways, towards the swing side (negative: beyond its outer side)."""
    import dataclasses

    st = ctl.tel.stance
    side = 1.0 if st == "r" else -1.0  # the swing side
    xi = ctl._xi_measured(m)
    yaw = ctl.feet[st].yaw
    ny = (-math.sin(yaw), math.cos(yaw))  # the stance foot's left
    ctl.feet[st] = dataclasses.replace(
        ctl.feet[st], x=xi[0] - side * lat * ny[0], y=xi[1] - side * lat * ny[1]
    )


def _controller_standing():
    """The default walker's controller and its measured state, standing at the start (for calling its parts)."""
    sim = Simulation(parse_scenario({"version": 1, "walker": {"speed_mps": 1.0}, "max_time_s": 0.1}))
    return sim.controller, sim._measure()


def _survives_pushes_on_route(
    height: float, speed: float, route: str, at: float, side: str, force: float
) -> None:
    """``benchmarks.push_grid``'s pushes on a route (of 5 m radius if a curve): 0.2 s of ``force`` N at four phases
    from ``at`` s, in the walker's frame (``side`` "+y": to its left, "-x": from the front, ...): none falls."""
    from benchmarks.push_grid import headings, run_push

    times = [at + 0.15 * i for i in range(4)]
    for t, yaw in zip(times, headings(height, speed, route, 5.0, times), strict=True):
        assert run_push((height, speed, t, side, force, route, 5.0, yaw)), f"fell after the push at {t:.2f} s"


@pytest.mark.parametrize("height, speed", [(1.5, 1.2), (1.75, 1.0)])
def test_pushed_from_behind_hurries_its_steps(height, speed):
    """Pushed from behind with 200 N for 0.2 s (40 N*s on 70 kg) at four phases of a step: the capture point runs
    ahead of the step plan, and the step hurries (controller.HURRY_FWD_*), so that the foot that catches the body
    lands sooner and within reach. Before, that footstep went out to its reach, the capture point ran on ahead of it
    and the walker fell a step or two later: the 1.5 m, 51 kg walker at 1.2 m/s in 4 of these 4 walks, the 1.75 m man
    at 1.0 m/s in 2 (of the 36 pushes of 150-250 N from behind at 9, 13 and 21 s, 6 -> 35 and 24 -> 35 survived)."""
    walker = {"height_m": height, "mass_kg": 70.0 * (height / 1.75) ** 2, "speed_mps": speed}
    _survives_pushes_at_13_s(walker, [200.0, 0.0, 0.0], after_s=6.0)


def test_slow_walk_pushed_from_the_front_steps_back_soon():
    """At 0.6 m/s, pushed from the front with 250 N for 0.2 s (50 N*s on 70 kg: the body goes backwards) at four
    phases of a step: once the capture point is behind the stance heel the step hurries (controller.HURRY_BACK_RATE),
    the swing foot, behind, lands sooner and the next steps go back. Before, the walker fell in 2 of these 4 walks (of
    the 36 pushes of 200-300 N from the front at 9, 13 and 21 s, 22 -> 36 survived)."""
    _survives_pushes_at_13_s({"speed_mps": 0.6}, [-250.0, 0.0, 0.0], after_s=6.0)


def test_steps_hurry_when_the_body_runs_ahead_of_the_plan_or_behind_the_heel_walking_on():
    """controller.WalkController._hurry along the walk. From the forward error the stepping strategy last predicted
    (``_ahead``): none up to HURRY_FWD_L leg lengths, all of HURRY_FWD_RATE from HURRY_FWD_RAMP_L beyond. From the
    capture point behind the stance heel: all of HURRY_BACK_RATE from HURRY_M behind it, whatever the set point does
    (since session 32 slowing down and stopped too: slowing for a goal the walker fell backwards). Ahead of the plan
    neither while slowing down or stopping (the body runs ahead of the plan by design) nor standing; only at the set
    point, not speeding up."""
    import dataclasses

    from walker_addon.core.controller import (
        HURRY_BACK_RATE,
        HURRY_FWD_L,
        HURRY_FWD_RAMP_L,
        HURRY_FWD_RATE,
        HURRY_M,
        Command,
    )

    ctl, m = _controller_standing()
    ctl.cmd = Command(speed_mps=1.0)
    ctl.speed = ctl._want_mps = 1.0
    xi = ctl._xi_measured(m)
    st = ctl.tel.stance
    yaw = 0.4
    c, s = math.cos(yaw), math.sin(yaw)
    # the capture point over the stance sole: no sideways hurry
    ctl.feet[st] = dataclasses.replace(ctl.feet[st], x=xi[0], y=xi[1], yaw=yaw)
    L = ctl.L
    for ahead, want in (
        (0.0, 0.0),
        (HURRY_FWD_L * L, 0.0),
        ((HURRY_FWD_L + HURRY_FWD_RAMP_L) * L, HURRY_FWD_RATE),
    ):
        ctl._ahead = ahead
        assert ctl._hurry(m) == pytest.approx(want, abs=1e-12), ahead
    ctl._ahead = (HURRY_FWD_L + 0.5 * HURRY_FWD_RAMP_L) * L
    assert 0.0 < ctl._hurry(m) < HURRY_FWD_RATE
    ctl.speed = 1.1  # slowing down
    assert ctl._hurry(m) == 0.0
    ctl.speed = 0.9  # speeding up: not from being ahead of the plan
    assert ctl._hurry(m) == 0.0
    ctl.speed = ctl._want_mps = 0.0  # stopped
    assert ctl._hurry(m) == 0.0
    # the capture point behind the stance heel
    ctl.speed = ctl._want_mps = 1.0
    ctl._ahead = 0.0
    heel = ctl.b.heel_behind_ankle
    for behind, want in ((heel, 0.0), (heel + HURRY_M, HURRY_BACK_RATE)):
        ctl.feet[st] = dataclasses.replace(ctl.feet[st], x=xi[0] + behind * c, y=xi[1] + behind * s)
        assert ctl._hurry(m) == pytest.approx(want, abs=1e-9), behind
    ctl.speed = 0.9  # speeding up: behind the heel all the same
    assert ctl._hurry(m) == pytest.approx(HURRY_BACK_RATE, abs=1e-9)
    ctl.speed, ctl._want_mps = 1.0, 0.5  # slowing down: behind the heel all the same
    assert ctl._hurry(m) == pytest.approx(HURRY_BACK_RATE, abs=1e-9)
    ctl.speed = ctl._want_mps = 0.0  # stopped, stepping: the same
    assert ctl._hurry(m) == pytest.approx(HURRY_BACK_RATE, abs=1e-9)
    ctl.feet[st] = dataclasses.replace(ctl.feet[st], x=xi[0] + heel * c, y=xi[1] + heel * s)
    assert ctl._hurry(m) == 0.0  # up to the heel, no hurry


def _standing_pushed(walker: dict, force_y: float, t: float) -> dict:
    """Walks up to a wall 5 m ahead (no goal: it stops in front of it and stands from about 7 s), and is pushed
    sideways at ``t`` with ``force_y`` N for 0.2 s; the summary 4-5 s later."""
    doc = {
        "version": 1,
        "walker": walker,
        "obstacles": [{"shape": "box", "center": [5.0, 0.0], "size": [0.3, 4.0, 1.5]}],
        "max_time_s": 14.0,
        "pushes": [{"time_s": t, "body": "torso", "force_n": [0.0, force_y, 0.0], "duration_s": 0.2}],
    }
    return Simulation(parse_scenario(doc)).run().summary


@pytest.mark.parametrize(
    "walker, force_y, t",
    [
        ({"height_m": 1.5, "mass_kg": 50.0, "sex": "female", "speed_mps": 1.0}, -150.0, 9.0),
        ({"height_m": 1.5, "mass_kg": 50.0, "sex": "female", "speed_mps": 1.0}, -150.0, 9.4),
        ({"height_m": 1.75, "mass_kg": 70.0, "speed_mps": 1.0}, -200.0, 9.0),
    ],
)
def test_pushed_sideways_while_standing_steps_out_to_that_side(walker, force_y, t):
    """Standing after a stop, pushed sideways (30-40 N*s): the capture point leaves the feet on the side it is pushed
    to, and the walker steps. The foot that stood used to be the one nearer the capture point, so the other foot
    stepped: inwards, since it never crosses the stance foot's line, and the walker fell (dense random scenario 67,
    a drift after a stop, fell so at 30.5 s). Now the foot on that side steps out
    (controller.WalkController._resume_stance).
    With these pushes at 8.6-10 s (every 0.2 s), the 1.5 m, 50 kg woman fell in 8 of 8 before and 2 of 8 now; the
    1.75 m man 1 of 8 (at 9.0 s) and none now."""
    s = _standing_pushed(walker, force_y, t)
    assert s["status"] == "timeout" and not s["fell"], s["message"]
    assert "stopped in front of an obstacle" in s["message"]


@pytest.mark.parametrize(
    "walker, force_y",
    [
        ({"height_m": 1.75, "mass_kg": 70.0, "speed_mps": 1.0}, 200.0),
        ({"height_m": 1.5, "mass_kg": 50.0, "sex": "female", "speed_mps": 1.0}, 200.0),
    ],
)
def test_standing_wide_after_a_catching_step_keeps_its_legs_in_reach(walker, force_y):
    """Standing after a stop, pushed sideways with 200 N for 0.2 s at 9 s: the walker catches itself with a wide step
    and stands with its feet about 3 hip widths apart. At the walk's pelvis height the legs were then at their reach,
    and the standing feedback's sideways shift of the pelvis put one out of it: its knee target flipped between
    straight and bent from tick to tick, the feet tipped toes up, the body rolled back onto the heels, and both
    walkers fell 1-4 s later, stepping backwards. Now the pelvis stands lower by what the wider stance needs
    (controller.STAND_REACH, ``_stand_drop``), going down at STAND_DROP_RATE at most. (The 1.5 m woman was pushed with
    -200 N until session 31. Pushed so at 11 times from 8.5 to 11 s, she fell at 9 of them before the quicker start,
    controller.START_*, at all 11 since, when she comes to the wall sooner; with +200 N she stands at 4 and 10 of them.
    The 1.75 m man stands at all 22 either way.)"""
    s = _standing_pushed(walker, force_y, 9.0)
    assert s["status"] == "timeout" and not s["fell"], s["message"]


def test_the_pelvis_stands_lower_only_as_far_as_a_wider_stance_needs():
    """controller.WalkController._stand_drop: nothing in the starting stance or a narrower one; in a wider or
    staggered one, the drop that keeps each leg's reach what it is in the starting stance."""
    import dataclasses

    from walker_addon.core.controller import STAND_FB_MAX_M, STAND_REACH

    sim = Simulation(parse_scenario({"version": 1, "max_time_s": 0.1}))
    ctl = sim.controller
    fl, fr = ctl.feet["l"], ctl.feet["r"]
    assert ctl._stand_drop() == 0.0
    yaw = 0.7
    c, s = math.cos(yaw), math.sin(yaw)
    reach, hw, m0 = STAND_REACH * ctl.leg, ctl.half_width, STAND_FB_MAX_M
    top = math.sqrt(reach * reach - m0 * m0)  # the leg's height below the hip in the starting stance
    for stagger, width, d in (
        (0.0, 1.5 * hw, None),  # narrower: nothing
        (0.0, 2.0 * hw + 0.2, 0.1 + m0),  # 0.2 m wider: each leg 0.1 m further out
        (0.3, 2.0 * hw, math.hypot(0.15, m0)),  # staggered 0.3 m: each ankle 0.15 m ahead or behind its hip
    ):
        ctl.feet["l"] = dataclasses.replace(fl, x=c * stagger - s * width, y=s * stagger + c * width, yaw=yaw)
        ctl.feet["r"] = dataclasses.replace(fr, x=0.0, y=0.0, yaw=yaw)
        want = 0.0 if d is None else top - math.sqrt(reach * reach - d * d)
        assert ctl._stand_drop() == pytest.approx(want, abs=1e-12), (stagger, width)
    assert want > 0.0


def test_a_standing_capture_point_beside_the_feet_is_stepped_to_by_the_foot_on_its_side():
    """Which foot stands when a standing walker steps (controller.WalkController._resume_stance): beside the feet
    the other foot than the one on the capture point's side, wherever along the feet it lies; in front of or behind
    them the foot nearer it."""
    from walker_addon.core.controller import Foot

    sim = Simulation(parse_scenario({"version": 1, "max_time_s": 0.1}))
    ctl = sim.controller
    for yaw in (0.0, 1.0, -2.5):
        c, s = math.cos(yaw), math.sin(yaw)

        def world(fwd, left, c=c, s=s):
            return (c * fwd - s * left, s * fwd + c * left)

        # the right foot 0.12 m ahead of the left (a stop's last step), 0.15 m apart
        ctl.feet = {"l": Foot(*world(-0.06, 0.075), yaw, 0.0), "r": Foot(*world(0.06, -0.075), yaw, 0.0)}
        assert ctl._resume_stance(world(0.0, -0.1)) == "l"  # beside the right foot: the right steps out
        assert ctl._resume_stance(world(-0.1, -0.09)) == "l"  # ... even level with the left foot
        assert ctl._resume_stance(world(0.1, 0.1)) == "r"  # beside the left foot: the left steps out
        assert ctl._resume_stance(world(0.3, 0.0)) == "r"  # ahead, nearer the right foot: the left steps
        assert ctl._resume_stance(world(-0.3, 0.0)) == "l"  # behind, nearer the left foot: the right steps


@pytest.mark.parametrize("leg", [0.7, 0.935, 1.12])
@pytest.mark.parametrize("step_time", [0.46, 0.47, 0.55, 0.64])
def test_speed_for_step_time_inverts_the_step_plan(leg, step_time):
    """gait.speed_for_step_time is the speed whose human step (gait.step_plan) takes that long, and a faster walk
    steps quicker (above the gait's quickest step, 0.45 s)."""
    from walker_addon.core.gait import speed_for_step_time, step_plan

    v = speed_for_step_time(step_time, leg)
    assert step_plan(v, leg).step_time_s == pytest.approx(step_time, abs=1e-9)
    assert step_plan(1.05 * v, leg).step_time_s < step_time
