"""The simulation's use of the planner: unreachable goals are found before walking."""

import math
import time

import pytest

from walker_addon.core.controller import Foot, wrap
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import Simulation, simulate

RING = [
    {"shape": "box", "center": [6.0 + dx, dy], "size": [0.4 if dx else 3.0, 3.0 if dx else 0.4, 1.0]}
    for dx, dy in ((0.0, 1.5), (0.0, -1.5), (1.5, 0.0), (-1.5, 0.0))
]


@pytest.mark.parametrize(
    "doc, needle",
    [
        (
            {
                "goal": {"position": [5.0, 0.0]},
                "obstacles": [{"shape": "box", "center": [5, 0], "size": [2, 2, 1]}],
            },
            "inside",
        ),
        ({"goal": {"position": [6.0, 0.0]}, "obstacles": RING}, "enclosed"),
        (
            {
                "goal": {"position": [6.0, 0.0]},
                "obstacles": [{"shape": "cylinder", "center": [0, 0], "radius": 1.0}],
            },
            "start",
        ),
        # no goal, but the standing walker's body (half-width 0.25 m at 1.75 m) would stand in a cylinder
        (
            {"obstacles": [{"shape": "cylinder", "center": [0.45, 0.0], "radius": 0.25}]},
            "would overlap obstacles[0]",
        ),
        (
            {"obstacles": [{"shape": "cylinder", "center": [0.0, 0.0], "radius": 0.3}]},
            "start (0.00, 0.00) is inside",
        ),
    ],
)
def test_unreachable_reported_before_walking(doc, needle):
    sc = parse_scenario({"version": 1, **doc})
    t0 = time.perf_counter()
    sim = Simulation(sc)
    elapsed = time.perf_counter() - t0
    assert elapsed < 1.0
    res = simulate(sc)
    s = res.summary
    assert s["status"] == "unreachable" and not s["reached_goal"] and s["sim_steps"] == 0, s["message"]
    assert needle in s["message"], s["message"]
    assert sim.done and sim.status == "unreachable"


def test_a_start_just_clear_of_an_obstacle_walks():
    """The start check refuses only an overlapping body: 0.3 m of clear floor at the side is enough."""
    doc = {
        "version": 1,
        "max_time_s": 1.0,
        "obstacles": [{"shape": "box", "center": [0.0, 0.55], "size": [1, 0.5, 1]}],
    }
    s = simulate(parse_scenario(doc)).summary
    assert s["status"] == "timeout" and s["sim_steps"] > 0, s["message"]


def test_plan_goes_around_an_obstacle_on_the_line():
    sc = parse_scenario(
        {
            "version": 1,
            "goal": {"position": [8.0, 0.0]},
            "obstacles": [{"shape": "box", "center": [4, 0], "size": [1, 2, 1]}],
            "max_time_s": 0.1,
        }
    )
    sim = Simulation(sc)
    plan = sim.plan
    assert len(plan) > 2
    # every plan point keeps the walker's half-width from the box
    import numpy as np

    inside = (np.abs(plan[:, 0] - 4) < 0.5 + 0.2) & (np.abs(plan[:, 1]) < 1.0 + 0.2)
    assert not inside.any()


def _suite_scenario(name: str, seed: int) -> dict:
    """The navigation suite's scenario document ``name`` of ``seed``."""
    from walker_addon.core.planner.suite import make_suite

    return dict(next(e for e in make_suite(seed) if e["name"] == name)["scenario"])


def _suite_walk(name: str, seed: int, height: float, mass: float, sex: str) -> dict:
    """The navigation suite's scenario ``name`` of ``seed``, walked by another character: its summary."""
    doc = _suite_scenario(name, seed)
    doc["walker"] = {**doc["walker"], "height_m": height, "mass_kg": mass, "sex": sex}
    return simulate(parse_scenario(doc)).summary


@pytest.mark.parametrize("name", ["single_6", "single_4"])
def test_the_swing_foot_passes_the_stance_leg_not_through_it(name):
    """Round the suite's obstacles single_6 and single_4 (seed 0) steps come close to the stance foot. The swing path
    ran straight from lift-off to the footstep and took the swinging sole 5.4 and 2.8 cm into the stance shank (the
    ankles 5.1 cm into each other in single_6). The swing foot now moves out sideways round the stance sole and shank
    (controller.KEEP_OUT): below the knee the legs come no closer than 1.2 cm into each other (the real foot lags its
    path; 0.6 and 0.0 cm here). Frames at 100 fps; `benchmarks.leg_clearance` measures the whole suite."""
    from benchmarks.leg_clearance import closest, deepest_below_knee

    res = simulate(parse_scenario({**_suite_scenario(name, 0), "fps": 100}))
    assert res.summary["status"] == "reached", res.summary["message"]
    deepest, pair = deepest_below_knee(closest(res))
    assert deepest > -0.012, pair


@pytest.mark.parametrize(("height", "mass"), [(2.1, 100.0), (2.0, 90.0)])
def test_tall_man_takes_a_sharp_waypoint_corner(height, mass):
    """The suite's waypoints_1 (seed 0): a sharp waypoint corner walked as a tight arc, slowing from 1.3 m/s. Tall
    men's swing foot scuffed the floor mid-swing there, the dragged foot spun them round and they fell; their swing
    clearance is now at least 0.076 leg lengths (controller.CLEARANCE_MIN_L)."""
    s = _suite_walk("waypoints_1", 0, height, mass, "male")
    assert s["status"] == "reached" and not s["collided"], s["message"]


@pytest.mark.parametrize(
    ("name", "height", "mass", "sex"),
    [
        ("waypoints_1", 1.62, 60.0, "female"),
        ("waypoints_1", 1.6, 55.0, "male"),
        ("waypoints_0", 1.5, 50.0, "female"),
        ("waypoints_0", 1.5, 60.0, "male"),
    ],
)
def test_shorter_character_takes_a_sharp_waypoint_corner(name, height, mass, sex):
    """Sharp waypoint corners (the suite's, seed 1) walked by characters under 1.7 m. Approaching the corner's tight
    arc they were steered on the arc's short lookahead along the straight before it: a few cm off the route swung
    them at the arc's yaw rate, first away from the turn, and they fell. The target now lies as far into the arc
    while it is still ahead (planner.reactive, Navigator.command); on the arc it lies 1.3 radii ahead (1.6 before, at
    which the 1.5 m woman fell: planner.reactive.ARC_LOOKAHEAD). The 1.5 m, 60 kg man still came to the arc at
    1.0 m/s and fell sideways in it (seeds 0-2); curves are now slowed for earlier (planner.reactive.CURVE_BRAKE)."""
    s = _suite_walk(name, 1, height, mass, sex)
    assert s["status"] == "reached" and not s["collided"], s["message"]


@pytest.mark.parametrize(("name", "seed"), [("u_trap_2", 1), ("wall_4", 0)])
def test_shortest_woman_follows_routes_at_her_own_top_speed(name, seed):
    """A 1.4 m woman's fastest speed set point is 1.17 m/s (controller.MAX_SPEED_STEP_S). Her routes were planned for
    the scenario's 1.3 m/s: the navigator ramped a command she clipped, and of the suite's 108 walks of seeds 0-1 she
    fell in 6 and brushed an obstacle in 1 (3 falls now). The route is now walked at her fastest
    (navigation.PlannedNavigator)."""
    s = _suite_walk(name, seed, 1.4, 45.0, "female")
    assert s["status"] == "reached" and not s["collided"], s["message"]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_turns_on_the_spot_once_the_body_has_slowed(seed):
    """A waypoint 1.7 m behind the start and the goal 10.5 m behind the waypoint: two turns on the spot, the second
    after walking at 1.15 m/s. That turn began when the gait's speed set point reached 0, with the body still moving
    at 0.4 m/s, and the 1.83 m, 89 kg man fell in seeds 0-2 (at 10.9-11.7 s). The walker now steps in place
    until the body's own speed is under planner.reactive.TIP_BODY_SPEED (found by the random scenarios of
    docs/planner.md, "Random scenarios")."""
    doc = {
        "version": 1,
        "seed": seed,
        "walker": {"height_m": 1.826, "mass_kg": 89.3, "speed_mps": 1.15},
        "start": {"position": [-4.89, 1.46], "heading_deg": 24.7},
        "waypoints": [[-5.33, -0.18]],
        "goal": {"position": [-3.34, 10.31], "tolerance_m": 0.92},
        "max_time_s": 30.0,
    }
    s = simulate(parse_scenario(doc)).summary
    assert s["status"] == "reached" and s["time_to_goal_s"] < 26.0, s["message"]


@pytest.mark.parametrize(
    ("walker", "goal", "waypoints", "seed"),
    [
        # a waypoint 3 m ahead, then back round it on a tight arc
        ((1.595, 100.0, "female", 0.64, 1.12, 0.195, 0.71, -2.9), (-0.78, -0.84), [[3.0, 0.0]], 580310),
        # a turn on the spot from standing
        ((1.447, 117.7, "female", 0.61, 1.17, 0.195, 0.11, 4.4), (-3.2, -0.01), [], 375832),
        # a turn on the spot after walking
        ((1.471, 41.0, "male", 0.96, 1.08, 0.118, 0.51, 12.0), (-1.97, 0.05), [[3.0, 0.0]], 363970),
    ],
)
def test_high_steps_are_walked_lower_in_turns(walker, goal, waypoints, seed):
    """Short, heavy (or very light) characters asked for a high step (0.12-0.2 m) fell in tight arcs and turns on the
    spot: 7 of 120 random turns fell, all with steps of 0.118 m or more, none of the 7 with the default step height.
    While manoeuvring the swing is now at most 0.1 leg lengths (or 0.08 m) high (controller.MANOEUVRE_*): 1 of 240
    fell, none with brisk walking's style bounds too (docs/method.md, "High steps in turns"). Each of these three
    falls without the bound."""
    keys = ("height_m", "mass_kg", "sex", "speed_mps", "step_length_scale", "step_height_m", "arm_swing_scale")  # fmt: skip
    w = {**dict(zip(keys, walker[:7], strict=True)), "torso_lean_deg": walker[7]}
    doc = {
        "version": 1,
        "seed": seed,
        "walker": w,
        "goal": {"position": list(goal), "tolerance_m": 0.4},
        "waypoints": waypoints,
        "max_time_s": 25.0,
    }
    s = simulate(parse_scenario(doc)).summary
    assert s["status"] == "reached" and not s["fell"], s["message"]


def test_a_walk_with_no_goal_stops_in_front_of_an_obstacle():
    """A walk with no goal walks straight ahead; a wall across its way 5 m on stops it, at its half-width and a margin
    short of it (navigation.STOP_AHEAD_*). Before, it walked into the wall: of 400 random scenarios 9 such walks fell."""
    doc = {
        "version": 1,
        "walker": {"speed_mps": 1.3},
        "obstacles": [{"shape": "box", "center": [5.0, 0.0], "size": [0.3, 4.0, 1.5]}],
        "max_time_s": 15.0,
    }
    res = simulate(parse_scenario(doc))
    s = res.summary
    assert s["status"] == "timeout" and not s["fell"] and not s["collided"], s["message"]
    assert "stopped in front of an obstacle" in s["message"]
    assert 4.85 - 0.25 - 0.8 < res.com[-1, 0] < 4.85 - 0.25, res.com[
        -1, 0
    ]  # stopped, within 0.8 m of the wall
    # and without obstacles the walk is the plain straight walk
    plain = simulate(parse_scenario({**doc, "obstacles": []})).summary
    assert plain["message"] == "walked for 15 s (no goal given)"


# dense random scenario 24 (benchmarks.random_scenarios --dense --first 24 --n 1)
_DENSE_24 = {
    "walker": {"height_m": 1.501, "mass_kg": 52.0, "sex": "female", "speed_mps": 1.33},
    "seed": 798506,
    "start": {"position": [0, 0], "heading_deg": -157.2},
    "goal": {"position": [6.83, 7.63], "tolerance_m": 0.7},
    "waypoints": [[1.66, 2.28]],
    "obstacles": [
        {"shape": "cylinder", "center": [1.91, 2.42], "radius": 0.26, "height": 0.23},
        {"shape": "cylinder", "center": [2.18, 2.14], "radius": 0.36, "height": 1.11},
        {
            "shape": "polygon",
            "height": 1.4,
            "points": [[1.486, 2.676], [1.061, 3.031], [0.743, 2.676], [1.061, 2.378]],
        },
        {"shape": "box", "center": [4.57, 4.71], "size": [1.14, 1.05, 1.9], "yaw_deg": -27.1},
        {"shape": "cylinder", "center": [3.86, 6.24], "radius": 0.29, "height": 0.69},
    ],
}


def test_comes_slowly_to_a_corner_it_turns_on_the_spot_at():
    """Dense random scenario 24: the route turns sharply at a waypoint beside obstacles. The woman came to the corner
    at 0.69 m/s, began to slow down only once the turn on the spot was due, overshot the corner by 0.2-0.3 m and her
    hand brushed an obstacle at 11.2 s. Such a corner is now come to at planner.reactive.TIP_CORNER_SPEED: she
    reaches the goal without touching anything."""
    s = simulate(parse_scenario({"version": 1, "max_time_s": 40.0, **_DENSE_24})).summary
    assert s["status"] == "reached" and not s["collided"], s["message"]


def test_the_navigator_is_told_of_a_sideways_drift():
    """A turn on the spot waits until the body is slow (planner.reactive.TIP_BODY_SPEED). The speed the simulation
    reports was the body's along its heading only; a turn so began with the body drifting sideways at 0.34 m/s (dense
    random scenario 25: the 1.44 m, 101 kg man fell against an obstacle). It is now the larger of that and the
    sideways drift (the velocity smoothed over about 0.4 s, simulation.DRIFT_K, so that the sway of stepping in place
    averages out). Here a standing walker is pushed sideways: the speed reported rises above TIP_BODY_SPEED, its
    component along the heading stays small."""
    from walker_addon.core.navigation import NavCommand
    from walker_addon.core.planner.reactive import TIP_BODY_SPEED

    doc = {
        "version": 1,
        "max_time_s": 2.5,
        "pushes": [{"time_s": 1.0, "body": "torso", "force_n": [0.0, 200.0, 0.0], "duration_s": 0.2}],
    }
    sim = Simulation(parse_scenario(doc))
    seen = []

    class Standing:  # stands still, and notes what it is told
        def command(self, t, x, y, heading, speed_now, body_speed=None):
            v = sim._com_vel
            seen.append((t, body_speed, abs(v[0] * math.cos(heading) + v[1] * math.sin(heading))))
            return NavCommand(0.0, 0.0, "stop", False)

    sim.navigator = Standing()
    sim.run()
    before = [b for t, b, _ in seen if t < 1.0]
    after = [(b, a) for t, b, a in seen if 1.2 <= t <= 1.8]
    assert max(before) < 0.05
    assert max(b for b, _ in after) > TIP_BODY_SPEED and max(a for _, a in after) < 0.1


@pytest.mark.parametrize("height", [1.75, 2.0])
def test_sets_off_towards_the_goal_after_a_turn_on_the_spot(height):
    """From standing, a goal 5 m away 100 deg to the left. The step turns' footsteps are planned ahead at the
    commanded rate; the last inner step opened to 60 deg past the stance foot however little of the turn was left,
    so the walker set off 38-41 deg past the goal's bearing (for 1.43-2.0 m characters). The feet, and the heading
    set point, now turn no further than the navigator's heading to the turn's end: 7-7.5 deg."""
    a = math.radians(100.0)
    goal = (5.0 * math.cos(a), 5.0 * math.sin(a))
    doc = {"version": 1, "walker": {"height_m": height}, "max_time_s": 9.0, "goal": {"position": list(goal)}}
    sim = Simulation(parse_scenario(doc))
    turned_at, worst = None, 0.0
    while not sim.step_frame():
        t, d = sim.step * sim.dt, sim.data
        if sim._nav_cmd.mode == "turn_in_place":
            turned_at = t
        elif turned_at is not None and t - turned_at < 2.5:
            com = d.subtree_com[sim.torso_id]
            bearing = math.atan2(goal[1] - com[1], goal[0] - com[0])
            heading = math.atan2(d.xmat[sim.torso_id][3], d.xmat[sim.torso_id][0])
            worst = max(worst, math.degrees(wrap(heading - bearing)))
    assert turned_at is not None and worst < 15.0


def test_stands_still_after_stopping_at_the_goal():
    """The 1.4 m, 45 kg man turns round on the spot and walks to a goal 6 m behind him. His last step left his body
    drifting sideways at 0.06-0.09 m/s; standing held the pose planned for the reference centre of mass and nothing
    pulled the measured one back, so the drift went on until he stepped, and fell at 17.3 s (without
    controller.STAND_FB_*, checked). Standing after a stop now leads the planned centre of mass back against the
    measured one's offset and velocity: he comes to rest (the walk ends half a second after he is still)."""
    doc = {
        "version": 1,
        "walker": {"height_m": 1.4, "mass_kg": 45.0, "speed_mps": 1.3},
        "goal": {"position": [-6.0, 0.0], "tolerance_m": 0.5},
        "max_time_s": 25.0,
    }
    s = simulate(parse_scenario(doc)).summary
    assert s["status"] == "reached" and s["message"].endswith("and stopped"), s["message"]
    assert s["sim_time_s"] < 16.0


def test_a_foot_sunk_to_its_ankle_is_not_a_fall():
    """A fall is a body other than the feet on the floor. `benchmarks.stop_survey` draw 350, a 1.42 m, 119 kg man
    asked for 1.39 m/s, lands his second step hard enough to sink the sole 2.9 cm into the floor's soft contact, as
    deep as the underside of his ankle's joint sphere (a geom of the foot): that counted as a fall. He walks on to his
    goal; a foot's geoms are told apart from the rest."""
    import mujoco

    from benchmarks.stop_survey import stop_scenario

    sim = Simulation(parse_scenario(stop_scenario(350)))
    m = sim.model
    name = {g: mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in sim._foot_set}
    assert sorted(name.values()) == ["ankle_l", "ankle_r"]
    ankle_on_floor: list[float] = []
    scan = sim._scan_contacts

    def recorded():
        c = scan()
        d = sim.data
        for g1, g2 in d.contact.geom[: d.ncon].tolist():
            if sim.floor_gid in (g1, g2) and (g1 in name or g2 in name):
                ankle_on_floor.append(sim.step * sim.dt)
        return c

    sim._scan_contacts = recorded
    s = sim.run().summary
    assert s["status"] == "reached" and not s["fell"], s["message"]
    assert ankle_on_floor and ankle_on_floor[0] < 2.0  # it happened, in the second step


@pytest.mark.parametrize("draw", [638, 684])
def test_a_stop_that_falls_back_steps_back_in_time(draw):
    """`benchmarks.stop_survey` draws 638 (a 1.52 m, 70 kg woman) and 684 (a 1.47 m, 100 kg man) fell backwards at their
    goals: slowing down, a step landed beyond the capture point (638: 0.07 m beyond it at touch-down), the body stopped
    short of it and fell back, and the other foot came back in its own time, 0.5 s, too late. Behind the stance heel
    the step now hurries while slowing down and stepping in place too (controller._hurry, HURRY_BACK_RATE)."""
    from benchmarks.stop_survey import stop_scenario

    s = Simulation(parse_scenario(stop_scenario(draw))).run().summary
    assert s["status"] == "reached" and s["message"].endswith("and stopped"), s["message"]


@pytest.mark.parametrize("draw", [527, 711])
def test_stepping_in_place_after_a_stop_takes_up_a_backward_drift(draw):
    """`benchmarks.start_bench --random` draws 527 (a 1.78 m, 46.5 kg man) and 711 (a 1.92 m, 100.5 kg woman) stopped at
    their goals drifting backwards and stepped in place, each footstep taking up only STEP_GAIN_FWD (0.76) of the
    drift: the foot landed ahead of the capture point and the drift went on at 0.1-0.2 m/s, step after step, until they
    fell backwards at 15.8 and 14.0 s. With the speed set point at 0 the footstep now takes up STOP_GAIN_FWD of it."""
    from benchmarks.start_bench import random_start

    s = Simulation(parse_scenario(random_start(draw))).run().summary
    assert s["status"] == "reached" and s["message"].endswith("and stopped"), s["message"]
    assert s["sim_time_s"] - s["time_to_goal_s"] < 6.0


@pytest.mark.parametrize("draw", [11, 161])
def test_stands_as_soon_as_the_capture_point_is_inside_the_feet(draw):
    """`benchmarks.stop_survey` draws 11 (a 1.77 m, 97.5 kg woman) and 161 (a 1.62 m, 105 kg man) arrive at their goals
    swaying sideways. The walker stood only at a touch-down with its centre of mass slower than 0.2 m/s, so it stepped
    in place: each step hurried wide and landed beyond the capture point, the body swung 0.25-0.4 m/s to the other side,
    and the walker rocked from foot to foot for 11.7 and 14.5 s before it came to rest. It now stands at the first
    touch-down with the capture point inside the feet (controller.STAND_XI_INSIDE_M): 2.4 and 2.9 s after reaching the
    goal. (Standing wide, it then closes its feet, controller.TIDY_*: at rest 5.3 and 3.9 s after the goal.)"""
    from benchmarks.stop_survey import stop_scenario

    sim = Simulation(parse_scenario(stop_scenario(draw)))
    ctl = sim.controller
    stood: list[float] = []
    touch_down = ctl._touch_down

    def recorded(m, plan):
        touch_down(m, plan)
        if ctl.tel.phase == "stand" and not stood:
            stood.append(m.t)

    ctl._touch_down = recorded
    s = sim.run().summary
    assert s["status"] == "reached" and s["message"].endswith("and stopped"), s["message"]
    assert stood and stood[0] - s["time_to_goal_s"] < 5.0
    assert s["sim_time_s"] - s["time_to_goal_s"] < 8.0


@pytest.mark.parametrize("draw", [109, 496, 1494])
def test_a_wide_stance_at_the_goal_is_closed(draw):
    """`benchmarks.stop_survey` draws 109 (a 1.56 m, 90 kg woman), 496 and 1494 arrive at their goals swaying,
    catch the sway with a wide closing step and would stand wider than 1.6 hip widths apart at rest: the walk's last
    pose. Standing still with the feet that wide, the walker shifts its weight onto one foot and steps the other in
    beside it (controller.TIDY_*): all three stand 1.1-1.3 hip widths apart, 5.4-5.8 s after reaching the goal. (Until
    session 30 the draws were 135, 161, 11, 81 and 530; since the swing foot keeps out of the stance leg,
    controller.KEEP_OUT, 161, 81 and 530 come to rest 0.9-1.4 hip widths apart with no closing step, and 135 stands 3.4
    apart, beyond TIDY_MAX_HW. Draw 278 sets off straight towards its goal, and since the quicker start,
    controller.START_*, it arrives without a wide stance; since session 32, with the step hurried back while slowing
    down, so does 744, and with the footstep taking up more of a drift after the stop, controller.STOP_GAIN_FWD, draw 11
    stands 3.1 apart; since session 33, with the steering held after a wide hurried step, controller.STEER_HOLD_*, draw
    570 comes to rest 0.9 apart with no closing step. Until session 35 the draws were 1097, 536, 301 and 605: heavy
    builds, whose walks went another way when their shoulders broadened with girth, anthropometry.body_dimensions, and
    who now come to rest 0.8-1.0 hip widths apart with no closing step.)"""
    from benchmarks.stop_survey import stance_width, stop_scenario

    sim = Simulation(parse_scenario(stop_scenario(draw)))
    s = sim.run().summary
    assert s["status"] == "reached" and s["message"].endswith("and stopped"), s["message"]
    assert stance_width(sim.controller) < 1.6
    assert sim.controller.closing_steps == 1
    assert s["sim_time_s"] - s["time_to_goal_s"] < 6.5


def test_a_wide_stance_shifts_its_weight_to_rest_over_the_kept_foot():
    """Stop draw 109 (a 1.56 m, 90 kg woman) comes to rest with her feet wide apart (until session 32 the test walked
    draw 11, a 1.77 m, 97.5 kg woman standing 2.6 apart, who now stands wider than a closing step is taken from; in
    session 32 draw 570, who since session 33 comes to rest without a closing step; in session 33 draw 1173, who since
    session 34 does too; in session 34 draw 1264, who since the shoulders broadened with girth in session 35 does too).
    The weight shift before the closing step used to drive the capture point onto the kept foot with a constant centre
    of pressure: draw 11's body left it at 0.28 m/s and tipped out over that foot. The shift now moves the centre of
    mass along a minimum-jerk path that arrives at rest (controller.TIDY_SHIFT_S), and starts only once the body has
    been still on both feet (TIDY_SETTLE_S); the kept knee bends no further than TIDY_KNEE_MAX meanwhile."""
    from benchmarks.stop_survey import stop_scenario
    from walker_addon.core import controller as ctl_mod

    sim = Simulation(parse_scenario(stop_scenario(109)))
    ctl = sim.controller
    update = ctl.update
    seen: dict[str, list[float]] = {"start": [], "end": [], "knee": []}

    def recorded(m, cmd, dt):
        before = (ctl.tel.phase, ctl._tidy)
        q = update(m, cmd, dt)
        speed = math.hypot(m.com_vel[0], m.com_vel[1])
        if before[0] == "stand" and ctl.tel.phase == "shift" and ctl._tidy:
            seen["start"].append(speed)
        if before == ("shift", True):
            seen["knee"].append(q[f"knee_{ctl.tel.stance}"])
            if ctl.tel.phase == "walk":
                seen["end"].append(speed)
        return q

    ctl.update = recorded
    s = sim.run().summary
    assert s["status"] == "reached", s["message"]
    assert len(seen["start"]) == 1 and len(seen["end"]) == 1
    assert seen["start"][0] < ctl_mod.TIDY_SPEED_MPS
    assert seen["end"][0] < 0.1
    assert max(seen["knee"]) < ctl_mod.TIDY_KNEE_MAX + math.radians(3.0)


def test_a_staggered_wide_stance_shifts_onto_the_rear_foot():
    """Stop draw 1494 (a 1.52 m, 85 kg woman) stands wide with her feet staggered by 0.23 m. (Until session 35 the
    test walked draw 251, a 1.49 m, 53 kg woman standing 2.7 hip widths apart with her feet staggered by 0.25 m, who
    since then comes to rest without a closing step.) Shifting her weight onto the nearer, front foot to close the
    stance, draw 251's rear ankle reached its dorsiflexion stop and could not push her over the front foot: she rolled
    back and fell. With the feet staggered by more than controller.TIDY_STAGGER_M the weight now goes onto the rear
    foot, and the front foot steps back beside it."""
    from benchmarks.stop_survey import stop_scenario

    sim = Simulation(parse_scenario(stop_scenario(1494)))
    ctl = sim.controller
    begin = ctl._begin_shift
    kept: list[float] = []

    def recorded(stance, plan, closing):
        if closing:
            l_ahead = ctl._feet_spread()[0]
            kept.append(l_ahead if stance == "l" else -l_ahead)  # the kept foot ahead of the other by
        begin(stance, plan, closing)

    ctl._begin_shift = recorded
    s = sim.run().summary
    assert s["status"] == "reached" and s["message"].endswith("and stopped"), s["message"]
    assert kept and kept[0] < -0.15  # the kept foot is the rear one
    assert ctl.closing_steps == 1


@pytest.mark.parametrize("height", [1.4, 2.1])
def test_only_a_stance_in_the_closing_steps_range_waits_for_it(height):
    """The walk at its goal ends half a second after the walker stands still, but not while a closing step is still to
    come (controller.WalkController.tidy_pending): standing after a stop with the feet 1.6-2.9 hip widths apart
    (controller.TIDY_WIDTH_HW, TIDY_MAX_HW), not yet closed in this stop."""
    doc = {"version": 1, "walker": {"height_m": height}, "start": {"heading_deg": 40.0}, "max_time_s": 1.0}
    c = Simulation(parse_scenario(doc)).controller
    assert not c.tidy_pending  # standing at the start: no stop yet
    c.stopped_at = 5.0
    assert not c.tidy_pending  # the starting stance
    fl = c.feet["l"]
    w = 2.0 * c.half_width
    for extra, pending in ((0.5, False), (1.2, True), (1.8, True), (2.2, False)):
        c.feet["l"] = Foot(
            fl.x - extra * w * math.sin(fl.yaw), fl.y + extra * w * math.cos(fl.yaw), fl.yaw, fl.roll
        )
        assert c.tidy_pending is pending, extra
    c.feet["l"] = Foot(fl.x - 1.2 * w * math.sin(fl.yaw), fl.y + 1.2 * w * math.cos(fl.yaw), fl.yaw, fl.roll)
    c._tidied_at = c.stopped_at
    assert not c.tidy_pending  # closed once in this stop


@pytest.mark.parametrize("height", [1.4, 2.1])
def test_stop_survey_measures_the_stance_in_hip_widths(height):
    """The stop survey's stance at rest (benchmarks.stop_survey.stance_width): the starting stance, feet at the hips'
    width, is 1; a foot moved out by a hip width makes it 2, whichever way the walker faces."""
    from benchmarks.stop_survey import stance_width

    doc = {"version": 1, "walker": {"height_m": height}, "start": {"heading_deg": 130.0}, "max_time_s": 1.0}
    c = Simulation(parse_scenario(doc)).controller
    assert stance_width(c) == pytest.approx(1.0, abs=1e-9)
    fl = c.feet["l"]
    w = 2.0 * c.half_width
    c.feet["l"] = Foot(fl.x - w * math.sin(fl.yaw), fl.y + w * math.cos(fl.yaw), fl.yaw, fl.roll)
    assert stance_width(c) == pytest.approx(2.0, abs=1e-9)
