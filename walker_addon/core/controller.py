"""The walking controller: footsteps -> capture-point plan -> leg IK and ankle torque -> joint servo targets.

One call of :meth:`WalkController.update` per control tick reads the measured state and returns the 20 servo
targets. Only the joint servos act on the body; balance comes from where the feet go and how hard the stance
ankle presses (SPEC.md: the paper had no balance feedback; this is what the product adds).

- Footsteps are laid a few steps ahead from the commanded speed and turning rate, either side of a walking
  line held along the heading set point; turning on the spot is the same with no forward advance. Step
  length and cadence follow :func:`walker_addon.core.gait.step_plan`, the human norms, lengthening over the
  first steps from a standstill.
- The divergent component of motion (capture point, xi = com + v / omega) of the linear inverted pendulum is
  planned backwards from the last footstep, with each sole's centre of pressure rolling from heel to ball
  (Englsberger et al. 2015). Each tick the centre of pressure that brings the *measured* capture point to the
  plan's end-of-step value is computed, clipped to the sole and produced by the stance ankle as a torque set
  point (ankle strategy); what the sole cannot do, the next footstep does (stepping strategy), and the rest
  of the plan moves with it. In steady straight walking the measured capture point is corrected for the whole
  body's angular momentum still to come before touch-down (the swing leg slowing down), which the pendulum
  leaves out (:meth:`WalkController._angmom_ahead`).
- The legs' joint angles are the paper's analytic IK (:mod:`walker_addon.core.ik`): the stance leg holds the
  pelvis at its height and upright attitude over the real position of the body (the trunk is kept upright
  through the stance hip, as in SIMBICON; it pushes but never pulls, and walking briskly it first yields under
  each landing), the swing leg carries the foot along its path through the swing's
  key positions (the 13 per cycle of :mod:`walker_addon.core.gait`) against the measured pelvis, so it lands
  where it was planned in the world. The trailing heel rises before toe-off (up to people's own pace the foot
  then rolls off its toes and the ankle plantarflexes: PUSH_VHAT), the pelvis dips in double support, the
  arms swing opposite to the legs by forward kinematics.
- Standing, and the start's weight shift onto the first stance foot, are position control of the whole pose
  over the pendulum's planned centre of mass (both feet down: a closed chain).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from .anthropometry import STRENGTH_MASS_KG, Body
from .gait import (
    MAX_STEP_TIME_S,
    MIN_STEP_TIME_S,
    StepPlan,
    interpolate_xy,
    min_jerk,
    speed_for_step_time,
    step_plan,
    swing_keys,
)
from .ik import Mat3, leg_ik_angles, matmul, matvec, rot_zy, transpose

G = 9.81
SHIFT_S = 0.7  # the start: weight shift onto the first stance foot before the first step (START_SHIFT_S)
# Setting off from standing into a walk (session 31): the weight shift takes START_SHIFT_S (turning on the spot
# first, SHIFT_S), and the first step is planned at START_FR sqrt(g x leg length) (1.06 m/s for 1.75 m; at most the
# speed asked for), the speed set point rising from there, instead of a first step in place from a set point of 0.
# With the angular-momentum correction and the steady push-off in once the walk has been steady for
# FF_STEADY_START_S after such a start (FF_STEADY_S otherwise), the 1.75 m walker at 1.3 m/s is 2.8 m on 4 s after
# the start instead of 1.34 m (benchmarks.start_bench; docs/method.md, "Setting off from standing").
START_FR = 0.35
START_SHIFT_S = 0.5
PREVIEW_STEPS = 4  # footsteps planned ahead
COP_FORWARD = 0.035  # m ahead of the ankle: the sole's centre of pressure standing
COP_HEEL = 0.016  # m from the ankle: centre of pressure at the start of stance (heel)
COP_TOE = 0.103  # and at its end (ball of the foot)
SOLE_MARGIN = 0.02  # m kept inside the sole's edges when moving the centre of pressure
# ... but sideways at most this share of the sole's half-width: on soles narrower than 98 mm (men under 1.74 m, women
# under 1.96 m: de Leva's female feet are narrower) 20 mm either side left little to balance with (the 1.4 m woman's 70
# mm sole: 15 mm either side of the ankle, now 21 mm). Measured with 60 s walks (seeds 0-7 unless said): women of
# 1.4-1.45 m at 80 / 100 / 120 kg at 0.8-1.1 m/s fell in 30 of 192 walks (the sideways sway grew over a few steps), now
# 5 (1 with the servo gains of character.STRENGTH_MASS_KG), and walked at a median 0.95 -> 0.986 of the command; women
# of 1.4-1.75 m at 45-62 kg at 0.6-1.3 m/s (seeds 0-5) 2 -> 0 of 96; men of 1.4-1.6 m at 100-120 kg at 0.8-1.2 m/s
# (seeds 0-5) 4 -> 2 of 72; men of 1.4-1.7 m at 0.6-1.5 m/s, 96 walks: no falls before or after, the same speeds; the
# 1.4 m man at 1.0-1.25 m/s, seeds 100-123: 0 -> 1 of 144 (at 1.25 m/s); goals 5 m away at 100-160 deg (seeds 0-1): the
# 1.45 m woman fell in 2 of 14, now none. Soles from 98 mm wide (the 1.75 m man's and wider) keep 20 mm: those walks are
# the same bit for bit.
SOLE_MARGIN_LAT_FR = 0.41
MAX_TURN_PER_STEP = math.radians(40.0)
# Turning on the spot (step turns, as people do them): the inner foot opens (toes out, a V with the other foot)
# by up to TURN_OPEN, the outer foot then closes by up to TURN_CLOSE (toes a little in); each foot so turns
# by their sum per own step, the trunk by half of it per step. Bounded in angle per step, not in rad/s, so
# that every body size turns 180 deg in the same number of steps. Both hips stay inside their yaw range
# (the pelvis faces between the feet: half the opening is external rotation of each hip).
TURN_OPEN = math.radians(60.0)
TURN_CLOSE = math.radians(28.0)
# on the spot: the heading set point runs at most this long a turn (at the commanded rate) ahead of the feet
# (no further than the navigator still wants to turn: its rate falls with the heading error)
TURN_LEAD_S = 0.4
# on the spot: steps this much slower than stepping in place (time to swing the trunk). 1.15 until session 15: small
# women fell after turning 120-160 deg towards a goal (5 m away at 7 bearings, 1.2 m/s): 1.45-1.5 m in 16 of 21
# walks (1.5 m seed 0, 1.45 m seeds 0 and 1), men of 1.4 m in 2 of 14; with 1.4, 2 of 21 and none of 14 (the 1.4 m
# woman none of 7), and 1.75 / 2.1 m men and 1.75 m women reach every such goal either way (42 walks). The
# navigation suite (7 seeds): 374 -> 373/378, other walks missed (wall_3@2 fell, random_6@3 no longer does).
TURN_STEP_TIME = 1.4
# Walking a turn, steps take at most gait.MAX_STEP_TIME_S x sqrt(leg length / TURN_T_LEG_M) (m: the 1.75 m man's leg;
# longer legs keep the gait's 0.65 s): for short legs the slowest steps are long for their pendulum, and slowing from
# 1.3 m/s into a waypoint corner's tight arc (0.85 rad/s at 0.32 m/s) the 1.4 m man's sideways sway grew until he fell
# in 3 of 12 walks (none with this; measured again with MAX_SPEED_STEP_S, at 0.32 m/s and 0.85 rad/s, seeds 0-11: 7 of
# 12 without this, 2 with it). The navigation suite's scenarios of seeds 0-1 walked by men of 1.4 / 1.6 m and women of
# 1.4 / 1.5 / 1.75 m: 521 -> 528 of 540 reached cleanly; the default walker (and every man from 1.75 m) the same bit for
# bit. At every speed and straight (a cap in the gait itself) small characters' double support at 0.6-0.7 m/s fell by
# 2-4 % of the cycle, so turns only.
TURN_T_LEG_M = 0.935
SOLE_GAP = 0.02  # m: the soles of a footstep and the stance foot are kept this far apart
STEP_GROWTH = 0.3  # leg lengths: how much longer each step may be than the last, starting
SWING_FORWARD_END = 0.934  # share of the swing by which the foot has come forwards
EARLY_CONTACT_U = 0.902  # a swing foot that touches down after this share of the swing ends the step
# The swing foot passes the stance leg, never through it (session 30). Body parts do not collide with each other in
# the simulation, and the swing path (a straight line in plan view from lift-off to the footstep) took the swinging
# sole through the stance ankle and shank wherever a step came close to the stance foot: in curves and round obstacles
# (`benchmarks.leg_clearance`, the navigation suite's 54 scenarios) the swing sole up to 5.4 cm inside the stance
# shank, the sole 5.1 cm into the stance ankle, the shanks 3 cm, the soles 2.9 cm (17 scenarios past 1 cm), and the
# baked animation showed a foot passing through the other ankle. Now each swing tick the foot's place is moved out
# sideways, towards its own side of the stance foot, until seen from above its sole keeps SOLE_GAP from the stance
# sole and the stance shank's radius plus KEEP_OUT_GAP from the stance shank's axis, leaning as the stance shin does
# up to KEEP_OUT_H above the ankle (the landing itself is kept clear of the stance sole by _keep_feet_apart). The 54
# scenarios: the deepest overlap below the knee 5.4 -> 1.1 cm, 1 scenario past 1 cm (the real foot lags its target;
# thighs and knees, soft tissue, are not kept apart). Not in a hurried step (a push: the step that catches the body
# keeps its line). Measured on fresh draws (not those the gait was tuned on): `benchmarks.stop_survey --n 800 --first
# 800` fell 1 -> 2 (a 1.42 m, 100 kg man), stood wider than 1.6 hip widths 7 -> 6; `benchmarks.random_scenarios
# --first 200 --n 400 --push-force 150` fell 7 -> 5; the navigation suite (7 seeds) 378/378, the turn survey no
# failure either way.
KEEP_OUT = True
KEEP_OUT_GAP = SOLE_GAP
KEEP_OUT_H = 0.15
STEP_MARGIN = 0.096  # m: footsteps land this much short of where the pendulum says
STEP_GAIN_FWD = 0.758  # share of the predicted capture-point error taken up by the next step
STEP_GAIN_LAT = 0.9
# The forward share is STOP_GAIN_FWD, not STEP_GAIN_FWD, once the speed set point is 0 (stopping, stepping in place; not
# turning on the spot) and the capture point is behind the plan's (session 32). After a stop that left the body drifting backwards, the walker
# stepped in place with each footstep taking up only 0.76 of the drift: the foot landed ahead of the capture point, so
# the drift went on (0.1-0.2 m/s) step after step, the feet 0.3-0.7 m apart, until the walker fell backwards 2-8 s
# after the stop (`benchmarks.start_bench --random 900` draws 527, 711; `benchmarks.stop_survey --first 800` 1590).
# 0.9: the random starts fell 2 -> 0, the stop survey 2 -> 2, its fresh draws 2 -> 2; 1.0: 1, 2, 1 but 7 fresh draws
# stood wider than 1.6 hip widths at rest against 2; 1.2: most of the backward falls came back.
STOP_GAIN_FWD = 0.9
PATH_GAIN = 0.3  # share of the sideways drift off the walking line corrected per step
K_SPEED = 0.141  # s: footstep shortening per m/s of missing speed
# m/s^2: the gait's speed set point rises at most ACCEL_HELD towards a commanded speed held constant for CMD_HELD_S
# (a straight walk asked for at once: people reach their walking speed within a few steps; at ACCEL it took 10 s),
# and at most ACCEL after a speed the navigator ramps itself (the navigation suite is tuned to that rate: at
# ACCEL_HELD everywhere its walks fell or touched obstacles more often, 360-363 of 378 reached against 375)
ACCEL = 0.290
ACCEL_HELD = 0.5
CMD_HELD_S = 0.5
# Hurried steps (pushed sideways): when the measured capture point leaves the stance sole on its
# outer side, where the swing foot cannot step (it never crosses the stance foot's line), the step's clock runs up to
# 1 + HURRY_RATE times faster, so the swing foot lands beside the stance foot and the stance foot can step out; when
# it runs towards the swing side more than HURRY_WIDE_M beyond a step's width, up to 1 + HURRY_WIDE_RATE (faster, the
# foot landed short of its wide target); fully HURRY_M beyond those bounds. (Until session 26 not while turning;
# see below.)
# Footsteps go out sideways up to LAT_MAX leg lengths (0.75 made navigation walks fall). Measured with 0.2 s
# sideways pushes of 100-200 N at four phases of a step: falls went from 13 to 6 of 24 at 1.3 m/s, 13 to 10 at
# 1.0 m/s, 17 to 14 at 0.6 m/s; pushes from the front or behind and straight walks as before, the navigation suite
# 376/378 (was 375).
# Walking straight (the yaw rate asked for under STRAIGHT_YAW_RPS) the wide step hurries up to 1 + HURRY_WIDE_RATE
# (then 0.5 in curves), and (under ADAPT_YAW_MAX) footsteps go out up to LAT_MAX leg lengths (then 0.6 in turns): a
# push towards the swing side had the wide step land too late and too close, its capture point beyond it, and the
# walker fell stepping after it (session 21). 0.2 s sideways pushes of 100-200 N at four phases, at 9, 13 and 21 s
# (`benchmarks.push_grid`): 1.75 m at 1.3 / 1.0 / 0.6 m/s, 1.5 m at 1.2, 1.9 m at 1.3: 54 / 41 / 34 / 24 / 61 of 72
# survived, now 66 / 56 / 45 / 44 / 71 (of the 100 N pushes 102 -> 116 of 120). In curves the faster wide hurry made
# the navigation suite's u_trap_1 fall in 7 of 7 seeds; the wider bound alone did not (with session 26's threshold
# in curves, HURRY_WIDE_M_TURN, and the gait as it is now, the suite is walked 378 / 378).
# Walking straight below brisk walking (mixed back to HURRY_WIDE_M by the brisk share), the wide step hurries from
# HURRY_WIDE_M_STRAIGHT beyond a step's width (session 24): at 0.6 m/s the wide step began to hurry too late, landed
# short of the capture point, and the walker fell stepping after it. `benchmarks.push_grid` (0.2 s sideways pushes of
# 100-200 N at four phases, at 9, 13 and 21 s) for the five walkers above: 300 -> 327 of 360 (1.75 m at 0.6 m/s 46 ->
# 61 of 72); 0.0 / 0.1 gave 328 / 326. Unmixed, brisk walks slowed (the 1.5 m woman at 1.5 m/s with 0.12 m steps,
# and 1 of 160 seeds of 1.5 m at 1.4 m/s: 0.84 of the command); the navigation suite 378/378 either way.
# Turning (session 26): until then no step hurried, and footsteps went out no further than 0.6 leg lengths, once
# the yaw rate asked for reached ADAPT_YAW_MAX. That is every curve, and every walk to a goal once the navigator
# steers back towards its route after a push, so pushed walks to a goal fell far more often than the straight walks
# above (which nothing steers). Now the steps hurry at every yaw rate, the wide step as fast as walking straight
# (HURRY_WIDE_RATE, was 0.5 in turns), from HURRY_WIDE_M_TURN beyond a step's width (unpushed curves come up to
# 0.12 m beyond it), and out to LAT_MAX (was 0.6 in turns). Turning on the spot the wide step hurries from
# HURRY_WIDE_M: from HURRY_WIDE_M_TURN a 1.97 m, 51 kg woman turning on the spot at 1.6 rad/s beside a cylinder
# (random_scenarios 165) hurried every step and fell. `benchmarks.push_grid --route goal` (1.75 m at 1.3 m/s at 9
# and 13 s, at 1.0 m/s, 1.5 m at 1.2 m/s): 35 -> 83 of 96 pushes of 100-200 N survived; `--route curve` (circles of
# 4-10 m, six walkers): 66 -> 125 of 144 (89 and 129 with the navigator's longer lookahead in the open,
# planner.reactive.LOOKAHEAD_*); `--route spot` (three walkers, 60-150 N each way): 79 -> 96 of 144.
HURRY_RATE = 1.0
HURRY_WIDE_M = 0.2
HURRY_WIDE_M_TURN = 0.1
HURRY_WIDE_RATE = 1.0
HURRY_WIDE_M_STRAIGHT = 0.05
# Pushed along the walk (session 25), walking on at the set point: the step also hurries, up to 1 + HURRY_FWD_RATE,
# once the capture point predicted at touch-down runs more than HURRY_FWD_L leg lengths ahead of where the step plan
# needs it (fully HURRY_FWD_RAMP_L beyond). The step that catches the body lands sooner, so nearer the stance foot
# and within reach; without it the footstep went out to its reach (MAX_REACH), the capture point ran on ahead of it,
# and the walker fell a step or two later. Pushed from the front, up to 1 + HURRY_BACK_RATE once the capture point
# is behind the stance heel (fully HURRY_M behind): the swing foot, behind, lands sooner and the next step goes back.
# Not slowing down or stopping, where the body runs ahead of the plan by design (in the stop survey it hurried the
# last steps before a stop, and the walker took 12 s to come to rest); ahead of the plan only at the set point (a
# 1.42 m woman speeding up with long strides and a 10 deg lean came 0.09 leg lengths ahead with no push near, and
# the hurry threw her: `benchmarks.random_scenarios --push-force 150`, scenario 26). 0.2 s pushes at four phases,
# at 9, 13 and 21 s, for the five walkers of `benchmarks.push_grid`: from behind (150-250 N) 116 -> 165 of 180
# survived (1.5 m at 1.2 m/s 6 -> 35 of 36; thresholds of 0.0-0.1 gave 162-171), from the front (200-300 N)
# 160 -> 177 (1.75 m at 0.6 m/s 22 -> 36). In 36 walks nobody pushes (1.4-2.05 m at 0.8-1.6 m/s, seeds 0-1, 40 s)
# the prediction was at most 0.036 leg lengths ahead; a stalled step of the shortest men at their fastest pace does
# put the capture point behind the heel (docs/method.md, "Pushed along the walk").
# Behind the stance heel, the step hurries slowing down, stopping and stepping in place too (session 32): slowing for
# a goal, a step that landed beyond the capture point stopped the body short of it, and the other foot came back in
# its own time, too late; falls backwards at the stop were most of those left in `benchmarks.stop_survey` and
# `benchmarks.start_bench --random` (docs/method.md, "The falls left in the start and stop surveys").
# Turning on the spot (session 26; the set point at rest, so neither of the above) the step hurries, at the same
# rates, once the capture point is more than HURRY_SPOT_BACK_M behind the stance heel (fully HURRY_M beyond; in 80
# unpushed turns of benchmarks.turn_survey it came within 1.1 cm of the heel) or ahead of the stance toes (it came
# within 7 cm of them). Pushed during the turn the body drifted off while the step turn opened the feet, and the
# footsteps that should catch it landed late, at the limits of where a footstep may go. `benchmarks.push_grid --route
# spot` (three walkers, 60-150 N each way, 144 pushes): 96 -> 113 survived (112 from the heel itself, 108 behind it
# alone).
HURRY_SPOT_BACK_M = 0.03
# Pushed while turning on the spot (session 28). The turn's slow steps (TURN_STEP_TIME) and the feet opening and
# closing by up to 60 / 28 deg a step left the catching steps late, and turned them: a sideways push became a fall
# backwards a step later, where footsteps reach least (0.4 leg lengths, against 0.65 sideways). So:
# - on the spot the step also hurries once the footstep the stepping strategy wants lies more than SPOT_REACH_M
#   beyond the sideways reach (LAT_MAX), fully HURRY_M beyond; measured in single support only (in double support the
#   prediction, from the stance foot alone, is far off: a turn resumed from stepping in place predicted 0.45 m);
# - a step that hurries by SPOT_HOLD_K or more holds the turn for SPOT_HOLD_S (from the last such tick): no turning
#   asked for, so the walker steps in place at the gait's own pace, its footsteps not turned, the steps hurrying as
#   on the spot; then the turn goes on where it was. The hold ends at once if the navigator asks for a forward speed
#   above SPOT_HOLD_CANCEL_MPS (walking on, the walk's own hurries catch the body). The rest of a turn held so is
#   stepped at the gait's pace too, not slowed by TURN_STEP_TIME: the slow step turns need the body calm, as it is from
#   standing; resumed from stepping in place, the swaying body's capture point ran out past the reach again and the
#   turn was held again (`benchmarks.random_scenarios --push-force 150` scenario 21 fell so, walking off at 8.1 s).
# `benchmarks.push_grid --route spot` (1.75, 1.5, 1.9 m; sideways, from behind and the front; 144 pushes of 60-150 N):
# 113 -> 134 survived (the reach alone 127, the hold alone 132); of 100-200 N 93 -> 122 (the hold alone 116). In the 240
# unpushed turns of `benchmarks.turn_survey` neither ever acts (the same walks bit for bit). docs/method.md, "Pushed
# while turning on the spot: the turn held".
SPOT_REACH_M = 0.0
SPOT_HOLD_K = 0.5
SPOT_HOLD_S = 1.0
SPOT_HOLD_CANCEL_MPS = 0.05
# Pushed sideways while steering (session 33). The contract's example scenario, pushed to the walker's left with 350 N
# at 3.0 s as it sets off towards its waypoint, fell at 5.02 s: the navigator steered back towards the route at 0.6
# rad/s while the body flew on to the left at 1.5 m/s, so each footstep turned further away from where the body went
# (the feet turned from 32 to -53 deg of yaw within 1.5 s) and the sideways fall became a fall backwards, where the
# footsteps reach least. Now a wide step hurried by STEER_HOLD_K or more (walking, not on the spot) holds the steering
# for STEER_HOLD_S (from the last such tick): the walker turns no further away from the way its centre of mass moves
# (a yaw rate towards it is still followed); not in a stop or a turn on the spot. Straight walks never steer and are
# the same bit for bit; of 458 unpushed walks (the navigation suite's seeds 0-1, every 4th stop draw, every 6th random
# start) the hold acted in 26. docs/method.md, "Pushed sideways while steering".
STEER_HOLD_K = 0.5
STEER_HOLD_S = 1.0
HURRY_FWD_L = 0.08
HURRY_FWD_RAMP_L = 0.05
HURRY_FWD_RATE = 1.0
HURRY_BACK_RATE = 1.0
STRAIGHT_YAW_RPS = 0.02
HURRY_M = 0.05
LAT_MAX = 0.65
# Pushed towards the stance foot in a slow walk (session 34), the step that must land beside the stance foot took half
# its planned time even fully hurried: 0.33 s of a 0.65 s step at 0.5-0.9 m/s, while the body flew on sideways at up
# to 1.1 m/s (traced on CONTRACT.md's example pushed at 2.6 s: the walker side-stepped at 1.1 m/s for 2 s, its wide
# steps at LAT_MAX, and fell). Fully hurried, that step now lasts HURRY_STEP_S when that is shorter: steps planned
# longer than 2 x HURRY_STEP_S (the default walker's are 0.65 s up to 0.9 m/s, 0.48 s in its 1.3 m/s walk). Quicker
# steps, and the other hurries (the wide step, along the walk), are as before. 0.2 s sideways pushes of 100-200 N in
# 21 grids of `benchmarks.push_grid` and `benchmarks.contract_pushes`: 429 -> 442 of 544 survived, no grid worse;
# 0.22-0.28 s saved more (9-18 of 352) but threw CONTRACT.md's example itself. docs/method.md, "Pushed towards the
# stance foot in a slow walk".
HURRY_STEP_S = 0.3
# Within HURRIED_LEVEL_S of a hurried step the swing foot's sole is carried level (no toes-down pitch through the
# swing): a quick wide step with its toes down scraped the floor with the toe edge and landed short (session 21).
# Sideways pushes of benchmarks.push_grid as above (360): 282 survived without it, 300 with it (299 with the toes
# down at most 10 deg).
HURRIED_LEVEL_S = 0.5
ADJUST_STOP_S = 0.08  # s before touch-down after which the swing target stays put
SPEED_LEAD = 1.333  # m/s: how far the gait's speed set point may lead the body's
MAX_REACH = 0.75  # leg lengths: the longest step ahead of the stance ankle
DECEL = 0.8  # m/s^2: and slows down at most this fast (people stop within two steps)
STAND_SPEED_MPS = 0.2  # the walker stands (stops stepping) once its centre of mass is this slow
# ... or, up to STAND_SPEED_MAX_MPS, once its capture point is STAND_XI_INSIDE_M inside the feet at a touch-down
# (session 27): the body then comes to rest over the feet without another step. Stepping in place until it was slow
# enough, a walker that arrived swaying sideways rocked from foot to foot: each step hurried wide and landed beyond the
# capture point, the body swung 0.25-0.4 m/s to the other side and never touched down slowly. `benchmarks.stop_survey
# --n 200`: from the goal to rest median 2.24 s both ways, longest 14.46 -> 3.74 s (three walks over 10 s); inside by
# 0.015 m the same, by 0.05 m walk 161 fell; with no speed bound the same, 0.4 m/s longest 4.14 s.
STAND_XI_INSIDE_M = 0.03
STAND_SPEED_MAX_MPS = 0.6
STAND_SETTLE_RATE = 2.0  # 1/s
# standing after a stop, the planned centre of mass is put beyond the reference against the measured one's offset
# from it (gain, 1) and its velocity (s), by at most STAND_FB_MAX_M
STAND_FB_KP = 1.0
STAND_FB_KD_S = 0.2
STAND_FB_MAX_M = 0.05
RECOVERY_MARGIN_M = 0.02  # a standing capture point this far outside the feet starts a step
# Standing (and shifting the weight before a first step), the pelvis stands lower than z_pelvis where the feet are
# wider apart or more staggered than in the starting stance: by as much as keeps each leg's reach (STAND_REACH of its
# length, as walking's double-support dip) what it is in the starting stance with the pelvis STAND_FB_MAX_M off its
# centre (session 28). At z_pelvis a straight leg reaches 0.19 m from below its hip (the 1.75 m man); standing with the
# feet 3 hip widths apart (after a wide catching step, or a swaying arrival) needs all of it, so the standing
# feedback's sideways shift of the pelvis put one leg out of reach. Its knee target then flipped between straight and
# 15 deg from tick to tick (torque spikes of 50-80 N*m at the knee and ankle), both feet tipped toes up, the body
# rolled back onto its heels and the walker stepped backwards and fell (the standing battery's 1.75 m man at 200 N,
# pushed random scenario 50). The starting stance and any narrower one are unchanged (the same walks bit for bit).
# The pelvis goes down at STAND_DROP_RATE at most: lowered at once (7 cm for a 1.41 m, 115 kg man standing with his
# feet 0.6 m apart, staggered), the heavy body sank into its bent knees and fell (pushed random scenario 67); 0.05 and
# 0.2 m/s give the same.
STAND_REACH = 0.97
STAND_DROP_RATE = 0.1  # m/s
# Stopped with the feet wide apart (session 28): a walker that arrived swaying, or caught a push with a wide step, stood
# with its feet up to 3.3 hip widths apart, and the walk's last pose held that. Once the body is slower than
# TIDY_SPEED_MPS with its capture point inside the feet and the feet more than TIDY_WIDTH_HW hip widths apart (across
# their mean heading), the walker closes them, once per stop: the weight shifts onto the foot nearer the centre of mass
# over SHIFT_S, as at the walk's start (the pelvis lowered until the other leg reaches from over that foot, STAND_REACH),
# and the other foot takes a stop's closing step beside it. `benchmarks.stop_survey --n 200`: the widest stance at rest
# 2.87 -> 2.13 hip widths, 5 -> 2 walks over 1.6 (walks 109, 135 and 161 from 2.05-2.87 to 1.25-1.57; 81 2.83 -> 1.75,
# 11 2.63 -> 2.13: the closing step lands where the stepping strategy puts it), nothing fell; the longest walk from the
# goal to rest 2.90 -> 7.02 s (the closing step comes once the body is nearly at rest).
# Session 29: that weight shift left the body moving at 0.3-0.4 m/s with its centre of mass 0.1 m short of the kept foot
# (a constant centre of pressure drives the capture point there, the centre of mass lags it), and the closing step's
# single support could not stop it: the body tipped out over the kept foot, the closing foot landed 0.4-0.7 hip widths
# from it and the walker caught itself with another wide step (walk 81 side-stepped for 7 s; stop draws 212, 251 and
# 530 fell). Now:
# - the closing step waits until the body has been slower than TIDY_SPEED_MPS on both feet for TIDY_SETTLE_S (a
#   walker rocking from foot to foot on a wide stance stood still for a tick at the top of each sway, and the shift
#   started from there); the walk does not end while it waits (`tidy_pending`);
# - the shift takes TIDY_SHIFT_S and moves the pattern's centre of mass along a minimum-jerk path, so that it arrives
#   at rest, TIDY_INSET_M short of the capture point the closing step starts from (towards the other foot); the
#   standing feedback (STAND_FB_*) follows the moving pattern meanwhile;
# - the pelvis goes down only half as far as the other leg's reach from over the kept foot would need, and no further
#   once the kept knee bends past TIDY_KNEE_MAX or its ankle past TIDY_ANKLE_MAX (near its 25 deg stop): squatting on
#   one leg, walks 251 and pushed random 67 rolled back off their heels;
# - a stance TIDY_MAX_HW hip widths or wider is left as it is (from 2.97-3.5 the shift fell: pushed random 50 and 67,
#   and the 1.9 m, 90 kg man pushed with 200 N while standing);
# - with the feet staggered by more than TIDY_STAGGER_M the weight goes onto the rear foot, not the nearer one: shifting
#   onto the front foot of a stance staggered by 0.25 m, the rear ankle was at its dorsiflexion stop and could not push
#   the body over it, and walk 251 rolled back and fell (the front leg pushing back plantarflexes, far from its stop).
TIDY_WIDTH_HW = 1.6
TIDY_MAX_HW = 2.9
TIDY_SPEED_MPS = 0.1
TIDY_SETTLE_S = 0.3
TIDY_STAGGER_M = 0.15
TIDY_SHIFT_S = 1.0
TIDY_SHIFT_FB = 2.0  # the pattern's own capture point led back to the path's
TIDY_INSET_M = 0.03
TIDY_KNEE_MAX = math.radians(40.0)
TIDY_ANKLE_MAX = math.radians(22.0)
DIP_SCALE = 0.614  # share of the reach-limited pelvis dip taken in double support (brisk walking: FAST_*)
# ... and below brisk walking (fading out as FAST_* fade in), a deeper dip: the legs more bent as the weight passes
# from one to the other. Measured against 0.614 there (60 s walks): the 1.4 m character at 1.0-1.25 m/s (seeds 0-23
# and 100-139) fell in 8 of 384 walks instead of 19, at 0.8-0.9 m/s in 3 of 64 instead of 4; navigation suite 374/378
# (375); benchmarks.push_grid at 1.0-1.3 m/s 143/216 (141); benchmark walk knee r 0.959 -> 0.948, double support
# 13.8 -> 10.3 %, landings 3.00 -> 2.84 body weights. 0.7: 5 of 384 fell, but a 100 N push at one phase of a step at
# 1.3 m/s felled the benchmark walker (a test); 0.72 / 0.75 / 0.8 likewise at another phase; 0.65: 4 of 40 of the
# 1.4 m character at 1.2 m/s fell (0.68: 2, 0.614: 5); at every speed, 1.5 m at 1.4 m/s made 0.876 of the command
# (a test asks for 0.9); 0.5: 22 of 40 fell.
DIP_SCALE_WALK = 0.68
HEEL_RISE_S = 0.18  # the trailing heel lifts this long before toe-off
HEEL_RISE_MAX = math.radians(27.4)
# Share of each step's double support spent after touch-down before the trailing foot lifts (the rest is
# planned before touch-down; a foot that lands early cuts that part short, so more after it keeps the double
# support near people's ~20 % of the cycle and the trailing leg loaded while the new stance leg takes weight).
DS_LIFT = 0.674
PUSH_OFF = 0.258  # share of the body weight the trailing toes push with in that double support
# Walking slowly, steadily and straight (the speed set point and the speed asked for up to SLOW_PUSH_VHAT[0]
# sqrt(g x leg length), 1.0 m/s for 1.75 m; fading out up to SLOW_PUSH_VHAT[1] and with ff_now), the trailing toes
# push harder: PUSH_OFF_SLOW x the body weight at PUSH_OFF_TOE, 1.1 N*m/kg (people's push-off peaks at 1.2-1.5).
# With PUSH_OFF's share the leg lifted the trailing foot off the ground within ~40 ms of the other foot's landing
# at 0.6 m/s: double support was 5-8 % of the cycle (people: ~25-30 % that slowly); now 16-18 %. Measured with
# 192 walks of 60 s (1.4-2.1 m x 0.6-1.2 m/s, 8 seeds each): double support median 7.4 -> 10.3 %, knee r 0.950
# -> 0.954, hip 0.957 -> 0.960, ankle 0.388 -> 0.417, falls 2 -> 1 (the 1.4 m character at 0.8 m/s, as before).
# 1.5 and 2.0 made that character fall more often (1-2 of 4 seeds); gated by the set point alone (not by the
# speed asked for and ff_now) it changed the start of every walk, and the navigation suite lost 3 of 378.
PUSH_OFF_SLOW = 1.25
SLOW_PUSH_VHAT = (0.33, 0.42)
PUSH_OFF_TOE = 0.09  # m ahead of the ankle: where that push acts
ARM_GAIN = 1.2  # shoulder swing per hip swing (counters the legs' twist of the trunk)
ARM_ROLL = math.radians(5.0)  # the arms a little out from the trunk
ELBOW_BEND = math.radians(15.0)  # and the elbows a little bent (more as the arm swings forward)
# swing shares at which the ankle leaves level, is square to the shin, begins and ends levelling again
SWING_ANKLE_U = (0.0, 0.2, 0.7, 0.92)
SWING_NEUTRAL_RAD = math.radians(2.0)
SWING_SOLE_GAP = 0.025  # m
# Push-off: set points from PUSH_VHAT[0] to PUSH_VHAT[3] sqrt(g x leg length), fully from [1] to [2] (1.75 m: from 0.3
# m/s, fully from 0.6 up to its fastest set point, 1.53; people's own pace is about 0.42). People roll onto their
# forefoot and plantarflex to -20 deg just after toe-off; the box foot (no toe joint) lifted flat and its ankle never
# went below +2 deg (ankle curve r 0.43). Now the trailing heel rises higher before toe-off (PUSH_HEEL_RISE instead of
# HEEL_RISE_MAX), and the swing starts from the foot rolled on its toe edge to TOE_OFF_PITCH and lifted TOE_OFF_LIFT
# (both mixed in with the push-off's share); once the foot is off the floor, over the first SWING_ANKLE_FAST_U of the
# swing, the swing ankle's servo is damped with SWING_ANKLE_TV instead of its 0.04 s, so that the ankle plantarflexes
# as the foot leaves the floor, not 30-60 ms after; the swing ankle then plantarflexes by up to SWING_PF more over the
# first SWING_PF_U of the swing (half a sine), the toes kept clear of the floor and the foot's pitch under
# SWING_PITCH_MAX both as planned and as measured, the measured foot moved on by SWING_LOOK_S at its present rates
# (bounded by the plan alone, the toes caught the floor: 6 of 8 walks of 1.5 m at 1.3 m/s fell). In brisk walking too
# since session 15 (see PUSH_BRISK_VHAT; before, the push-off faded out from 0.44 to 0.47 and brisk walks lifted the
# foot flat: ankle r 0.41). Until session 13 it began at 0.33 (1.0 m/s for 1.75 m, fully from 0.42): slower walks
# lifted the foot flat, ankle r 0.24-0.43 at 0.6-0.8 m/s and 0.39-0.72 at 1.0 m/s; from 0.1 (fully 0.2) they are
# 0.57-0.71 and 0.80-0.86, knee r 0.944 -> 0.956 (median of 1.4-2.1 m x 0.6 / 0.8 / 1.0 m/s), double support 11.8 ->
# 20.5 % (people: about 20-30 % that slowly); hip r 0.960 -> 0.912; the 1.4 m character at 0.8-0.9 m/s fell in none of
# 64 walks (3 before), at 1.0-1.1 m/s in none of 192 (2 before). The pitch bound is people's: their rear foot reaches
# ~72 deg toes down at 62-64 % of the cycle (the shank ~52 deg behind the vertical, knee less hip flexion, plus ~20
# deg of plantarflexion). Before (to 42f3e63) the plan rolled the foot over the first 6 % of the swing, lifting it
# 0.01 m, with the ankle's torque held to 1.2 N*m/kg: the ankle stayed at +24 deg until 30 ms after lift-off and
# reached -13 deg only at 68 % of the cycle (people: -14 at 60 %); a 4 % later curve costs r 0.1. Measured against
# that (60 s walks; medians; docs/method.md has the tables):
# - 1.75 m at 1.3 m/s: ankle r 0.71-0.76 (seeds 0-3, 6-8) -> 0.82-0.84 (seeds 0-9), hip 0.96 -> 0.93, knee 0.97 ->
#   0.96, landings (median peak) 2.91-2.96 body weights (seeds 0-3) -> 2.93-3.09 (seeds 0-9);
# - 1.4-2.1 m at 1.1-1.4 m/s, 4 seeds each (96 walks): ankle r 0.704 -> 0.771, falls 1 -> 1;
# - the 1.4 m character at 1.0-1.25 m/s (seeds 0-23 and 100-139): falls 22 -> 19 of 384; 1.5 m at 1.15-1.3 m/s
#   (seeds 24-71): none of 192 either way; sideways pushes (benchmarks.push_grid at 1.0 / 1.2 / 1.3 m/s, 9 / 12 /
#   15 s): 138 -> 141 of 216 survived; the navigation suite (7 seeds) 375/378 as before.
# Damped less while the toe still touches the floor (the roll pushed harder), the 1.4 m character at 1.2 m/s fell
# in 10 of 40 walks (3 before); lifted 0.01 m, in 4 of 40 and at 1.1 m/s in 7; lifted 0.02 m, 5 and 0 (3 and 2
# before); lifted 0.03 m, 2 and 2, but landing harder (the benchmark walk 2.9 -> 4.1 body weights) and over the
# 384 walks 23 falls. Without SLAP_* 18 of 40 fell; with the pitch bound at 80 deg (as before), 22 of 40.
PUSH_VHAT = (0.1, 0.2, 0.56, 0.59)
PUSH_HEEL_RISE = math.radians(35.0)
TOE_OFF_PITCH = math.radians(65.0)
TOE_OFF_LIFT = 0.02
SWING_ANKLE_TV = 0.02  # s: the swing ankle servo's damping time constant over the first SWING_ANKLE_FAST_U
SWING_ANKLE_FAST_U = 0.3
SWING_PF = math.radians(50.0)
SWING_PF_U = 0.3
SWING_PITCH_MAX = math.radians(75.0)
SWING_LOOK_S = 0.03
# with the push-off, for SLAP_S after touch-down while the new stance foot is still toes up, its ankle pushes the
# toes down with at most SLAP_TAU N*m/kg (the level-sole servo slapped the forefoot flat: 5-6 body weights for 2 ms)
SLAP_S = 0.08
SLAP_TAU = 0.15
# ... and in steady straight walking (as FF_STEADY_S says), fading in at PUSH_RATE per second and out at PUSH_DROP
# (in turns and round obstacles the navigation suite's walks touched obstacles and fell more often with it: 367/378
# reached cleanly against 375; walking straight without the wait, 354/378; with both, 375 as before), and not
# until PUSH_CALM_S after a hurried step (pushed sideways: 100 N pushes at 1.3 m/s fell at one phase of a step
# without this; 0.2 s pushes of 100-200 N, 3 x 24: 51/72 survived, as without the push-off)
PUSH_RATE = 2.0
PUSH_DROP = 20.0
PUSH_CALM_S = 2.0
SPEED_ADAPT = 0.2  # share of a step's relative speed shortfall added to the gait's speed scale
SPEED_SCALE_MAX = 1.6
SCALE_RATE = 0.3  # 1/s: how fast the scale in use may change
ADAPT_YAW_MAX = 0.1  # rad/s: walking straighter than this counts as straight
# the adapted plan never asks for more than the gait handles steadily (measured): this many sqrt(g * leg
# length), and this many m/s
PLAN_SPEED_CAP_FR = 0.5
PLAN_SPEED_CAP_MPS = 1.42
# The swing leg's angular momentum about the centre of mass (see _angmom_ahead): the share of what is still to come
# before touch-down fed into the capture point. It is used in steady straight walking (straight, at the speed set
# point, for FF_STEADY_S; fading in and out at FF_RATE per second) and fades in over walking speeds (in
# sqrt(g x leg length)) from FF_VHAT0 to FF_VHAT0 + 0.1 and out from FF_VHAT1 - FF_FADE_OUT to FF_VHAT1. Outside that
# envelope it cost more than it gave (measured: slower, it bent the knee at landing; in manoeuvres, the navigation
# suite fell more often). At 0.47-0.5 the smallest characters fell with it unless they step as FAST_* says; above
# 0.53 it is untested (faster than 1.4 m/s for 1.5 m) and fades out. Then the share of each touch-down's
# measurement learnt, and the forward speed (m/s) below which nothing is learnt.
ANGMOM_FF = 1.0
FF_STEADY_S = 2.0
FF_STEADY_START_S = 1.0  # setting off straight from standing (START_*)
FF_RATE = 1.0
FF_VHAT0 = 0.2
FF_VHAT1 = 0.55
FF_FADE_OUT = 0.02
ANGMOM_RATE = 0.3
ANGMOM_LEARN_MPS = 0.3
# with the correction in use, the plan may be this much faster (see PLAN_SPEED_CAP_*)
FF_PLAN_CAP_FR = 0.55
FF_PLAN_CAP_MPS = 1.7
PELVIS_DROP = 0.012  # body heights: the pelvis at mid-stance sits this far below the straight legs' reach
# Brisk walking: set points above FAST_VHAT0 sqrt(g x leg length) (fully from FAST_VHAT0 + FAST_RAMP; the 1.5 m
# character at 1.4 m/s is at 0.50, 1.55-1.65 m at 0.49-0.48) step with these instead of STEP_GAIN_FWD, STEP_MARGIN
# and K_SPEED, and the pelvis dip is bounded so that its vertical acceleration (top and bottom of the dip) stays
# under FAST_DIP_ACCEL g. There the angular-momentum correction stays on (FF_VHAT1): with the usual gains it made
# the steps alternate long and short and the walker fell (2-4 of 8 seeds, 1.5 m at 1.4 m/s), and without it that
# walk made 0.76 of the set point. Measured at 1.4 m/s, 1.5-1.65 m, 8-14 seeds each: a forward gain of 0.6-0.65
# damps the alternation (0.7, 0.758: falls); a margin of 0.12 m is the longest that never fell (0.13: 3 falls in
# 24); K_SPEED 0.1 (0.141: as fast, 0.06: 8 falls in 24); the body left the ground after each touch-down (flight
# 7-8 % of the time, falls) unless the dip is bounded (0.38 g: 2 falls in 24, 0.35 g: none in 56).
FAST_VHAT0 = 0.47
FAST_RAMP = 0.02
FAST_GAIN_FWD = 0.6
FAST_MARGIN = 0.12
FAST_K_SPEED = 0.1
FAST_DIP_ACCEL = 0.35
# ... but only once the body has walked at FAST_BODY_FR of a brisk set point since the set point was last below brisk
# walking (standing, turning on the spot, slowing down; session 32). The brisk settings are for a body already walking
# briskly; setting off, the set point reaches a brisk speed within the first step while the body still walks at
# 0.4-0.8 m/s, and with the brisk forward gain the second step landed long for the body's speed (0.72 m at 1.08 m/s):
# it braked the body to 0.5 m/s, and a 1.74 m, 93 kg woman asked for 1.46 m/s with long strides fell in her third
# step (`benchmarks.start_bench --random 900` draw 137), as did a 1.54 m man at 1.59 m/s slowing before his goal (draw
# 258). With 0.75 or 0.8 neither falls, the others the same; 0.7 let draw 137 fall (the body's speed touches it within
# the second step). Steady walks are the same (the gate opens within the first steps and stays open while the set
# point stays brisk).
FAST_BODY_FR = 0.75
# The stance leg never pulls its foot up towards a pelvis that is higher than planned (after a landing that threw
# the body up): its pelvis height target is at least the measured height less PZ_FOLLOW (m), up to the mid-stance
# height. A leg can push on the ground but not pull on it; a position-controlled leg that shortens to bring the
# pelvis down only lifts its own foot. Before, the new stance foot left the ground ~0.1 s after each touch-down
# and the body flew (1.3 m/s: 3.3 % of the time; 1.4 m/s: 4.9-5.7 %, up to 6.8 % for 1.65 m); now 1.2 %, 0.4-3.6 %.
PZ_FOLLOW = 0.0
# Brisk walking, the loading response: after each touch-down the stance leg's push back up towards the planned
# pelvis height grows from nothing to full over FAST_LOAD_S (s, min-jerk): its pelvis height target starts at the
# measured height (with PZ_FOLLOW: the leg neither pushes nor pulls) and reaches the plan's by FAST_LOAD_S, so the
# leg yields under the landing as people's knee does. Before, the servoed leg pushed the pelvis straight back up
# and the body rebounded off the ground. Measured with 60 s walks at 1.4 m/s (`python -m benchmarks.walk_seeds`):
# 1.5 m, 320 seeds: median 0.883 of the command -> 0.903 (all 0.895-0.91, 47 under 0.90; 0.77-0.89 before), flight
# median 3.5 % -> 2.2 %, no falls before or after; 1.55-1.65 m, 40 seeds each: 0.87-0.91 -> 0.90-0.91; faster walks
# (40 seeds) as fast or a little faster, with less flight (1.75 m at 1.6 m/s: 0.81 -> 0.82, flight 3.6 % -> 1.1 %).
# The growth time trades speed against falls and stalls: 0.10 s median 0.900; 0.13-0.15 s 0.905-0.906 but 1 of
# 160-320 walks fell or stalled (0.4-0.6 of the command). Tried: the target held at the measured height for
# 0.06-0.12 s, then the plan's at once: the push at the window's end threw the body up (3 falls in 40 seeds); the
# trailing leg in double support servoed against the measured pelvis, not the planned one (0.92 but 13 falls in
# 160); at all speeds: the 1.5 m walk at 1.0 m/s lost its knee curve (r 0.90 -> 0.77), so brisk walking only.
FAST_LOAD_S = 0.12
# ... and only after FAST_LOAD_STEADY_S (s) of steady straight walking at the set point: while the body still
# caught up with a set point reached at once, the yielding leg made 1.75 m at 1.6 m/s fall in 10 of 40 seeds and at
# 1.5 m/s in 2 of 40 (none without it, none with this wait; 1.5 m at 1.4 m/s: still none in 320, median 0.903)
FAST_LOAD_STEADY_S = 2.0
# Slower than that (fading out as brisk walking fades in) and straight, the jolt of a low landing: for LOAD_GAP_S (s)
# after each touch-down the stance leg lifts the pelvis at most LOAD_GAP leg lengths above its measured height. A
# foot that landed with the pelvis low (the body dropped into the step) had its leg servo the pelvis straight back
# up to the plan's height: the body was thrown up by 5-7 cm within 0.14 s, both feet left the ground, the next step
# came short (8-12 cm) and the walker fell a few steps later. That is how the 1.4 m character fell at 0.8-0.9 m/s.
# 60 s walks, 32 seeds each, 1.4 m at 0.7, 0.8, 0.9, 1.0, 1.1, 1.2 m/s: falls 1, 6, 7, 0, 1, 1 -> 1, 2, 0, 3, 2, 1
# (16 -> 9 of 192); 1.45-1.6 m at 0.8-1.1 m/s, 10 seeds: 1 of 120 -> 0. The cost: the knee stays bent longer after
# landing, and the small characters' knee curves follow people's less (1.4 m at 0.8-1.1 m/s r 0.83-0.94 -> 0.79-0.90;
# 1.45-1.6 m median 0.919 -> 0.900). Walks where it never binds are the same bit for bit (1.75 m at 1.3 m/s, 1.9 m
# at 1.4 m/s, 0.6 m/s). Tried: 0.025 (3 falls in 32 at 0.8-0.9), 0.01 (knee r 0.69), the bound growing by 0.02 over
# 0.1-0.15 s (10 of 48 fell), the brisk loading response at every speed (no falls in 32, knee r 0.73-0.84, 1.5 m at
# 1.0 m/s 0.93 -> 0.87-0.89), no push while the centre of mass rises faster than 0.08-0.11 sqrt(g x leg length)
# (5-7 falls in 32), only with the angular-momentum correction's steady share (9 of 96 fell at 0.8-1.0 m/s, against 5).
# In brisk walking FAST_LOAD_S does this (bound there too, 1 of 6 walks of 1.4 m at 1.4 m/s stalled); in turns it is
# off (round the waypoints of the navigation suite's waypoints_1 the walker fell in 7 of 7 seeds with it).
LOAD_GAP = 0.02
LOAD_GAP_S = 0.1
# The fastest speed set point walked (sqrt(g x leg length)): a faster command is walked as this one. Faster set
# points walked slower, not faster: above ~0.53 the angular-momentum correction fades out (FF_VHAT1) and the plan is
# capped lower, so 1.5 m asked for 1.6 m/s made 1.11 m/s where asked for 1.4 m/s it makes 1.26 m/s. Measured, 60 s
# walks: 1.5 m at 1.6 m/s 160 seeds 0.694 -> 0.792 of the command (1.27 m/s), no falls before or after; 1.6 m at 1.6
# m/s 0.692 -> 0.799; 1.75 m at 1.6 m/s 0.808 as before the loading response (0.818 with it, uncapped); 0.52: 1 fall
# in 160, 0.53: 1 in 40.
SPEED_MAX_FR = 0.505
# ... and at most the speed whose human step takes MAX_SPEED_STEP_S (s; gait.speed_for_step_time): for short legs
# 0.505 sqrt(g x leg length) asks for steps at the gait's quickest (gait.MIN_STEP_TIME_S, 0.45 s; 0.453 s for the 1.4
# m man), and there the smallest characters fell or stalled. This bounds the 1.4 m man at 1.27 m/s (1.37 before), the
# 1.45 m man at 1.34 (1.39); men from 1.51 m and women from 1.6 m (their legs are shorter) it does not bind. Measured
# with 60 s walks (seeds 0-11): men of 1.4-1.45 m asked for 1.3-1.5 m/s fell in 2 of 72 walks, none now (the 1.4 m
# man at 1.4 m/s walks 1.18 m/s, 1.21 before; the 1.45 m man 1.25, 1.23 before); the shipped "brisk" preset (1.5
# m/s) on a 1.4 m, 70 kg character fell in 4 of 8 seeds, none now. The cost: women of 1.4-1.5 m asked for 1.3-1.5 m/s
# (102 walks, seeds 0-7 / 0-5, no falls either way) walk 1-4 % slower (the 1.5 m woman at 1.4 m/s 0.876 -> 0.846 of
# the command). Commands up to a character's bound are walked the same bit for bit.
MAX_SPEED_STEP_S = 0.47
# Caution: a touch-down with the body moving sideways faster than CAUTION_VY sqrt(g x leg length) (about 0.3 m/s;
# steady walks stay under 0.2) slows the speed set point to CAUTION_SPEED of the command for CAUTION_S (s), as
# people slow down when they stagger. The smallest characters' falls in brisk walking began so: a hard landing turned
# the sideways speed round and the sway grew over the next 4-8 steps. Only in a walk asked for at a held speed
# (CMD_HELD_S; with it in navigated walks too, the suite lost wall_5@2) and not within PUSH_CALM_S of a hurried step
# (a push's recovery: slowing then cost 9 of the 91 of 144 sideways pushes survived). Measured, 60 s walks of the
# 1.4 m character at 1.0-1.25 m/s (seeds 0-23 and 100-139): falls 6 -> 1 of 384; at 0.6-0.9 m/s none of 96 before
# or after; at 1.0-1.2 m/s 13 of 27 walks slowed once or twice, for 2-4 % of their mean speed (none at 1.25 m/s,
# none of 27 walks of 1.5-1.9 m at 0.8-1.4 m/s). The tests' other walks never stagger so: the same bit for bit. Of
# the six walks that fell, 0.8 of the command saved 5 and a threshold of 0.13 saved 4.
CAUTION_VY = 0.11
CAUTION_S = 3.0
CAUTION_SPEED = 0.7
# A stride asked longer than the norm (the style's step_length_scale over 1): the speed scale's faster plan keeps the
# set point's stride and steps quicker. From about 1.0 m/s (1.75 m) up such a plan's step time is at its ceiling
# (gait.MAX_STEP_TIME_S), so a faster plan could only lengthen its steps, which the walker does not take: it walked
# slower, the scale rose to its cap and the plan's steps grew to 0.9-1 leg lengths (falls). Measured with 40 s walks
# of 1.4-2.1 m at 0.6-1.4 m/s, 1.1-1.3 x the norm, seeds 0-2 (docs/method.md, "Long strides"), with gait.STRIDE_MAX_L:
# falls 8 -> 0 of 225, and 1.3 x at 1.0 / 1.2 / 1.4 m/s from 0.805 / 0.765 / 0.676 of the command (medians) to 0.995 /
# 0.985 / 0.965; the bound alone made 0.978 / 0.984 / 0.939 (1.5-1.9 m). Every walk asked for the norm's stride or
# shorter is the same bit for bit.
STRIDE_HOLD = True
# The stance ankle is run as a torque set point (the centre-of-pressure law), so nothing held the sole flat: once it
# tipped onto an edge (its heel corner, the toes up after a late landing) it turned freely under the leg, up to 24-62
# deg, and the body fell sideways over it. Now a sole tipped sideways more than FOOT_FLAT_DEADBAND (rad) is turned
# back by the ankle with FOOT_FLAT_K body weights x leg length (of at most STRENGTH_MASS_KG, as the servos) per radian
# beyond it, as the evertors and invertors do; walking straight only (FOOT_FLAT_YAW_MAX, rad/s: at a sharp waypoint
# corner a 1.6 m man fell with it). Walks whose soles never tip that far are the same bit for bit. Measured with 60 s
# walks (docs/method.md, "A sole that tips onto its edge"): men of 1.4 and 1.45 m, 45 / 60 / 72 / 90 kg, at 1.1 / 1.2
# / 1.3 m/s, seeds 0-17 (432 walks): falls 24 -> 10; women of 1.4 and 1.45 m, 60 / 80 kg, at 0.9 / 1.0 / 1.1 m/s,
# seeds 0-23 (288): 10 -> 11. Tried: 0.6 over 3 deg (11 falls of 72 men against 6), 0.2 over 0.1 rad (9 of 288 against
# 16), 0.2 over 0.15 rad (14 of 288), 0.5 over 0.1 rad (as 0.3 for men, women 5 of 96 against 2). The walks are
# chaotic: the same gain written as a share of the ankle servo's stiffness (0.1253, the same to 3e-4) made other seeds
# of two tests fall.
FOOT_FLAT_K = 0.3
FOOT_FLAT_DEADBAND = 0.1
FOOT_FLAT_YAW_MAX = 0.03
# The stance sole rolling onto its toes in single support (its heel up more than TIPTOE_DEADBAND rad; steady walking's
# planned heel rise before the lift is at most 0.16 rad, and the soles of 20 s walks at 1.0-1.6 m/s come up 0.2 at
# most): the capture-point law still asks for the pressure at the toe edge, with a torque sized for the body's
# weight, and once the sole tips that torque rolls it further and lifts the body (session 35: stop draw 742, slowing
# from 1.27 m/s, rose 15 cm on a sole pitched 62 deg and fell). The ankle then dorsiflexes by TIPTOE_K x m g L per
# radian beyond, bringing the heel back down. 0.5 / 1 / 2: 274 / 274 / 276 of 352 pushes (13 push grids and the
# contract scan; 275 without), the surveys alike; a deadband of 0.35 rad, 275 (docs/method.md, session 35).
TIPTOE_K = 2.0
TIPTOE_DEADBAND = 0.25
# The swing hip's roll servo is fed SWING_ROLL_FF of its target's rate (times the servo's own kv / kp, so that at 1 its
# damping would act on the error's rate alone). The target is the leg's IK against the measured pelvis, so its rate
# carries the pelvis' sway: the servo's damping then holds the swinging leg half to the world rather than wholly to
# the pelvis, which it no longer drags sideways with it. 60 s walks (docs/method.md, "The swing hip's roll feed-forward"):
# men 1.4 / 1.45 m at 1.1-1.3 m/s (288): falls 6 -> 4, staggers (CAUTION_VY) 102 -> 28; women 1.4 / 1.45 m at 0.9-1.1
# m/s (192): falls 7 -> 0, staggers 259 -> 38. At 1 (the whole rate) 51 of the 288 men fell.
SWING_ROLL_FF = 0.5
# Brisk walking pushes off too (PUSH_VHAT up to 0.56, fading out by 0.59 sqrt(g x leg length); before, from 0.44 to
# 0.47), with two bounds: the trailing heel rises before toe-off only as high as without the push-off
# (HEEL_RISE_MAX, 27.4 deg) from PUSH_BRISK_VHAT[1] up, fading from PUSH_HEEL_RISE's 35 deg over PUSH_BRISK_VHAT (of the
# faster of the set point and the speed asked for); and, from there up too, the push-off fades out as the set point's
# own step time comes down to its floor (gait.MIN_STEP_TIME_S) over its last PUSH_T_FADE s (the 1.4-1.45 m characters
# near their fastest set point, whose steps are as quick as the gait takes them). Not below PUSH_BRISK_VHAT: at 1.3 m/s
# (1.75 m) short steps asked for (step_length_scale 0.7-0.8) are at the floor too, and without their push-off they
# fell in 4 of 16 walks (none with it). Measured with 60 s walks (seeds 0-15 of 1.4-2.1 m at 1.2-1.6 m/s, 41
# cases from 0.43 sqrt(g x leg length) up; see docs/method.md, session 15): falls 6 -> 3
# (of 656; 4 -> 1 distinct walks, the 1.4 m character at its fastest), speed medians +1-3 % (1.5 m at 1.4 m/s
# 0.905 -> 0.919, 1.75 m at 1.6 m/s 0.807 -> 0.829), ankle r 0.41 -> 0.65-0.84, knee r 0.92 -> 0.95-0.96, hip r 0.98
# -> 0.91-0.96. With the higher heel rise in brisk walking too, 25 of 328 walks fell (5 as it was); without the
# step-time fade, the 1.4 m character at 1.35-1.4 m/s fell in 5 of 32 and stalled in 3 (stepping in place).
PUSH_T_FADE = 0.01
PUSH_BRISK_VHAT = (0.44, 0.47)
# The swing foot's clearance (the walker's step_height_m, m) is at least CLEARANCE_MIN_M[0], and in brisk walking (the
# FAST_* share) CLEARANCE_MIN_M[1]: the real foot lags its plan by 2-3 cm on the way up, and lower the toes caught the
# floor. Measured with 60 s walks at 0.6 / 1.0 / 1.3 m/s (4-16 seeds each) before the bound: 1.75 m fell in 12 of 12
# walks at 0.03 m, 6 of 12 at 0.04, none of 24 at 0.045-0.05; 2.1 m in 11 of 12 at 0.05, none of 24 at 0.06; 1.4 m at
# 1.3 m/s (brisk for it) in 2 of 16 at 0.06, none at 0.07; the shipped "tired" preset (0.04 m, 0.8 m/s) in 8 of 8.
# With it, asked for 0.03 m: none of 48 (1.4 m), 24 (1.75 m), 24 (2.1 m) fell; "tired" none of 8. Walks asked for
# 0.08 m (the default) or more are the same bit for bit.
CLEARANCE_MIN_M = (0.07, 0.08)
# ... and at least CLEARANCE_MIN_L leg lengths (0.085 m for the 2.1 m man; every leg up to 1.05 m, men up to 1.97 m,
# asks for no more than 0.08 m: those walks are the same bit for bit). Tall men slowing from 1.3 m/s into a tight turn
# (a waypoint corner's arc, 0.8-0.9 rad/s at 0.3-0.45 m/s) scuffed the floor with the swing foot mid-swing, were
# spun round by it (the stance foot turned 35 deg in 0.3 s) and fell: 2.1 m in 5 of 12 such walks, none with this;
# the navigation suite's scenarios (seeds 0-1) walked by men of 2.0 / 2.1 m: 103 / 103 of 108 -> 105 / 105 (every
# waypoints_1 walk fell before); 2.0-2.1 m straight at 0.6-1.6 m/s (36 walks): no falls either way, 0-0.3 % faster.
CLEARANCE_MIN_L = 0.076
# ... and in brisk walking (the FAST_* share) at most FAST_CLEARANCE_MAX_L leg lengths, or the brisk floor
# (CLEARANCE_MIN_M[1]) if that is higher: short characters asked for a high step at a brisk pace, whose steps are
# quick, walked slower and fell. Measured with 60 s walks at 1.5 m/s, seeds 0-7 (docs/method.md, "High steps in brisk
# walking"): men of 1.4 / 1.5 m (BMI 23) and a 1.5 m woman (BMI 30) asked for 0.1 / 0.12 m fell in 10 of 48 walks, 3
# now; the shipped "brisk" preset (0.1 m) on 1.4-2.1 m men and women of BMI 18-36 (seeds 0-1, 30 s) in 2 of 96, none
# now. The 1.75 m man's walks lose nothing (0.878 / 0.867 -> 0.882 / 0.880 of the command). Walks asked for 0.08 m
# or less, and walks slower than brisk, are the same bit for bit.
FAST_CLEARANCE_MAX_L = 0.1
# ... and while manoeuvring (turning faster than ADAPT_YAW_MAX, on the spot or on a waypoint's tight arc; or with the
# speed set point under MANOEUVRE_SPEED: starting, stopping), at most MANOEUVRE_CLEARANCE_MAX_L leg lengths or the
# default step height (MANOEUVRE_CLEARANCE_MIN_M) if that is higher, fading in and out at MANOEUVRE_RATE per second:
# short, heavy characters asked for a high step (0.12-0.2 m) fell in tight arcs, turns on the spot and stops (the
# random turns of docs/method.md, "High steps in turns": 7 of 120 walks fell, all with steps of 0.118 m or more, and
# with the default step height none of those 7). Walks asked for the default step height or lower are the same bit
# for bit.
MANOEUVRE_CLEARANCE_MAX_L = 0.1
MANOEUVRE_CLEARANCE_MIN_M = 0.08
MANOEUVRE_SPEED = 0.3
MANOEUVRE_RATE = 2.0
# Walking fast with style settings: from BRISK_STYLE_VHAT[0] sqrt(g x leg length) (1.19 m/s for 1.75 m) to
# BRISK_STYLE_VHAT[1] (where brisk walking, FAST_*, begins: 1.4 m/s for 1.75 m) the stride asked for fades to the
# norm's (step_length_scale 1), the arm swing to at least the normal one and the trunk's lean into BRISK_LEAN_RAD.
# Brisk walks (1.35-1.6 m/s) of random characters with every style setting drawn over its range fell in 19 of 60
# walks of 30 s, and with the default style in none (docs/method.md, "Brisk walking with style settings"): short,
# quick strides, arms held still, a trunk leaning far forward or back. Over brisk walking's share alone the stride
# gave 13, the arms 10, the lean 12 and the three 4; the three from BRISK_STYLE_VHAT[0] 1 (and 1 of another 120).
# Slower walks, and walks asked for the default style (or for arms swinging more, a lean within the range) at any
# speed, are the same bit for bit.
BRISK_STYLE_VHAT = (0.40, 0.47)
BRISK_LEAN_RAD = (0.0, math.radians(6.0))


def mix(a: float, b: float, k: float) -> float:
    """``a`` blended towards ``b`` by the share ``k`` (0-1)."""
    return a + k * (b - a)


# each side's joints in leg-IK order, and (shoulder pitch, roll, yaw, elbow) of the left and the right arm
_LEG_JOINTS = {
    s: (f"hip_{s}_yaw", f"hip_{s}_roll", f"hip_{s}_pitch", f"knee_{s}", f"ankle_{s}_pitch", f"ankle_{s}_roll")
    for s in "lr"
}
_ARM_JOINTS = tuple(
    (f"shoulder_{s}_pitch", f"shoulder_{s}_roll", f"shoulder_{s}_yaw", f"elbow_{s}") for s in "lr"
)


def wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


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
    # the whole body's angular momentum about its centre of mass
    angmom: tuple[float, float, float] = (0.0, 0.0, 0.0)
    # each foot's pitch in the world (toes down positive)
    foot_pitch: dict[str, float] = field(default_factory=lambda: {"l": 0.0, "r": 0.0})
    # and its roll (its left edge up positive)
    foot_roll: dict[str, float] = field(default_factory=lambda: {"l": 0.0, "r": 0.0})


@dataclass
class Command:
    speed_mps: float = 0.0  # forward speed wanted now
    yaw_rate_rps: float = 0.0  # turning rate wanted now
    stop: bool = False  # come to a standstill with the feet together
    end_heading: float | None = None  # turning on the spot: the heading (rad) the turn ends at, when known


@dataclass
class Foot:
    """A planted or planned foot: ankle joint centre on the ground plane and yaw."""

    x: float
    y: float
    yaw: float
    roll: float = 1.0  # how much of the heel-to-toe roll this step has (0 standing, 1 walking briskly)

    def heel_toe(self, toe: float = COP_TOE) -> tuple[tuple[float, float], tuple[float, float]]:
        """Where the centre of pressure starts (heel) and ends (toe, at most ``toe`` m ahead of the ankle) in this
        foot's stance."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        k = self.roll
        h = COP_FORWARD + k * (COP_HEEL - COP_FORWARD)
        t = COP_FORWARD + k * (toe - COP_FORWARD)
        return (self.x + h * c, self.y + h * s), (self.x + t * c, self.y + t * s)

    def cop(self, fwd: float | None = None) -> tuple[float, float]:
        f = COP_FORWARD if fwd is None else fwd
        return self.x + f * math.cos(self.yaw), self.y + f * math.sin(self.yaw)


@dataclass
class GaitTelemetry:
    phase: str = "stand"  # 'stand', 'shift', 'walk'
    stance: str = "r"
    step_index: int = 0
    step_time: float = 0.0
    plan: StepPlan | None = None


def other(side: str) -> str:
    return "l" if side == "r" else "r"


class WalkController:
    """Walking controller for one character. ``update`` returns the servo targets (radians, qpos sign
    convention) as a dict keyed by joint name."""

    def __init__(
        self,
        body: Body,
        style,
        start_heading: float,
        ankle_xy: dict[str, tuple[float, float]],
        ankle_kp: float = 0.0,
        ankle_kv: float = 0.0,
        hip_tv: float = 0.0,
    ) -> None:
        self.b = body
        self.ankle_kp, self.ankle_kv = ankle_kp, ankle_kv
        self.hip_tv = hip_tv  # s: the hip servos' kv / kp (SWING_ROLL_FF; 0: none)
        self.zmp_now = (0.0, 0.0)
        self.style = style
        self.L = body.leg_length
        self._mgl = min(body.mass, STRENGTH_MASS_KG) * G * body.leg_length  # as the servos' gains scale
        self.v_unit = math.sqrt(G * self.L)  # m/s: speeds in sqrt(g x leg length) are over this
        self.leg = body.thigh.length + body.shank.length
        self.z_pelvis = body.hip_height - PELVIS_DROP * body.height
        self.omega = math.sqrt(G / (0.55 * body.height))
        self.half_width = body.hip_half_width
        # each hip joint centre from the pelvis origin, in the pelvis frame
        self._hip_vec = {"l": (0.0, self.half_width, 0.0), "r": (0.0, -self.half_width, 0.0)}
        # a sole grown by half SOLE_GAP: behind and ahead of the ankle, to each side, and its circumscribed
        # circle's centre (ahead of the ankle) and radius
        back = body.heel_behind_ankle + 0.5 * SOLE_GAP
        front = body.toe_ahead_of_ankle + 0.5 * SOLE_GAP
        half = 0.5 * body.foot_width + 0.5 * SOLE_GAP
        self._sole_box = (back, front, half, 0.5 * (front - back), math.hypot(0.5 * (front + back), half))
        self._keep_r = body.shank.radius + KEEP_OUT_GAP  # KEEP_OUT: the stance ankle from the swing sole
        self._shank_lean = 0.0  # m: how far ahead of its ankle the stance shank is at the swing foot's height
        # where the centre of pressure may go in a sole's frame: behind, ahead of the ankle and to each side
        self._cop_box = (
            body.heel_behind_ankle - SOLE_MARGIN,
            body.toe_ahead_of_ankle - SOLE_MARGIN - 0.03,
            0.5 * body.foot_width - min(SOLE_MARGIN, SOLE_MARGIN_LAT_FR * 0.5 * body.foot_width),
        )
        # the planned roll ends at COP_TOE, or at the furthest the centre of pressure may go on a shorter sole (the
        # 1.4-1.5 m women's: de Leva's female feet are shorter): a plan beyond it was walked short of it, every step.
        # Measured with 60 s walks, 4 seeds each at 0.8 / 0.9 / 1.0 / 1.1 m/s: the 1.4 m woman (45 kg) fell in 4 of
        # 16 and walked at 0.88-0.96 of the command; now none, 0.90-0.98. 1.45 m (47 kg): 2 of 16, now none. Every
        # man's sole and the women's from about 1.52 m reach COP_TOE: the same walks bit for bit.
        self._cop_toe = min(COP_TOE, self._cop_box[1])
        self.clearance = style.step_height_m
        # the swing's clearance while manoeuvring (MANOEUVRE_*), and whether that bounds the step asked for at all
        self._manoeuvre_cap = max(MANOEUVRE_CLEARANCE_MIN_M, MANOEUVRE_CLEARANCE_MAX_L * self.L)
        self._manoeuvre_binds = self.clearance > self._manoeuvre_cap
        self._v_max = min(SPEED_MAX_FR * self.v_unit, speed_for_step_time(MAX_SPEED_STEP_S, self.L))
        self._turn_t_max = MAX_STEP_TIME_S * min(1.0, math.sqrt(self.L / TURN_T_LEG_M))  # s: steps in a turn
        self._foot_prev: dict[str, tuple[float, float, float, float]] = {}  # swing foot at the last tick
        self._tick_s = 0.0
        self._want_mps = 0.0  # the speed asked for now
        self.lean = math.radians(style.torso_lean_deg)
        self.arm_scale = style.arm_swing_scale
        self.length_scale = style.step_length_scale
        self._style = (self.lean, self.arm_scale, self.length_scale)  # as asked (BRISK_STYLE_*)
        # ... and whether walking fast bounds it at all (the default style it does not)
        lo, hi = BRISK_LEAN_RAD
        self._style_bounded = not lo <= self.lean <= hi or self.arm_scale < 1.0 or self.length_scale != 1.0
        # the last step plan and the speed it is for
        self._plan_v: tuple[float, ...] = (0.0, self.length_scale)
        self._plan = step_plan(0.0, self.L, self.length_scale)
        self.tel = GaitTelemetry()
        self.speed = 0.0
        self.cmd_speed = 0.0
        self.steps_taken = 0
        self.cautions = 0  # touch-downs that slowed the walk (CAUTION_VY)
        self.stopped_at: float | None = None
        self.heading_des = start_heading  # where the walk should point: the commanded turning, integrated
        mx = 0.5 * (ankle_xy["l"][0] + ankle_xy["r"][0])
        my = 0.5 * (ankle_xy["l"][1] + ankle_xy["r"][1])
        self.line_anchor = (mx, my)  # a point of the line being walked along heading_des
        self.feet = {s: Foot(ankle_xy[s][0], ankle_xy[s][1], start_heading, 0.0) for s in "lr"}
        c0 = self._feet_centre()
        self.x_r = [c0[0], c0[1]]  # reference centre of mass (horizontal)
        self.xi_r = [c0[0], c0[1]]  # reference capture point
        self.com_offset: tuple[float, float] | None = None  # measured COM - pelvis, filtered
        self.lift: dict[str, tuple[float, float, float, float, float]] = {}  # x, y, z, yaw, pitch at lift-off
        self.swing_target: Foot | None = None
        self.plan_steps: list[Foot] = []
        self._nominal_next = (0.0, 0.0)
        self._plan_shift = (0.0, 0.0)
        self._shift_s = SHIFT_S  # the weight shift's duration in use (_begin_shift)
        # set off from standing into a walk, and not yet walked steadily or turned since (FF_STEADY_START_S)
        self._fresh_start = False
        self._last_xi_T = None
        self._ahead = 0.0  # m: the predicted capture point at touch-down ahead of the plan's (_step_zmp)
        # m: how far the footstep the stepping strategy wants lies beyond the sideways reach, in single support
        # (_step_zmp; negative within it, or in double support)
        self._beyond_reach = -1.0
        self._hurry_out = 0.0  # 0-1: the step pushed towards the stance foot (_hurry; HURRY_STEP_S)
        self._spot_hold_until = -1.0  # s: until then a turn on the spot is held (SPOT_HOLD_*)
        self._steer_hold_until = -1.0  # s: until then steering is held (STEER_HOLD_*)
        # closing a wide stance (TIDY_*): from its weight shift to its closing step's landing
        self._tidy = False
        self._tidied_at: float | None = None  # the stop (stopped_at) whose stance was closed
        self.closing_steps = 0  # how many closing steps from a wide stance (TIDY_*) the walk has taken
        self._calm_since = 0.0  # s: standing, slow on both feet since then (TIDY_SETTLE_S)
        self._tidy_path = ((0.0, 0.0), (0.0, 0.0))  # the wide stance's weight shift: from, to (_tidy_zmp)
        # that shift: the kept leg is bent as far as it may be (TIDY_KNEE_MAX, TIDY_ANKLE_MAX)
        self._tidy_low = False
        self._drop_now = 0.0  # m: the pelvis this much lower, standing (STAND_REACH, STAND_DROP_RATE)
        self._spot_held = False  # this turn on the spot has been held (SPOT_HOLD_*): its steps are not slowed
        self.last_step_len = 0.0
        self._first_len = 0.0
        self.shift_zmp = (mx, my)
        self.stopping = False
        self.cmd = Command()
        self._kin = None
        self.speed_scale = 1.0
        self.scale_now = 1.0  # the scale in use: follows speed_scale on straight walks, 1 in turns
        self._td_com: tuple[float, float, float] | None = None
        self._xi_cache = None
        # learnt: the body's pitch angular momentum (about the sideways axis) just before touch-down, over mass x
        # forward speed x height (about 0.1 at every speed)
        self.l_end_norm = 0.0
        self.ff_now = 0.0  # the angular-momentum correction in use: 1 in steady straight walking, else 0
        self.push_now = 0.0  # the push-off in use (PUSH_VHAT): 1 in steady straight walking, else 0
        self._push_calm_s = 0.0  # how long the steps have not hurried
        # s: until then the speed set point is held to CAUTION_SPEED of the command
        self._caution_until = -1.0
        self._push = 0.0  # the push-off's share this tick (_push_share, once per tick)
        self._t_set = (-1.0, 0.0)  # a speed and its plan's step time (_push_share)
        self._fast = self._ff = 0.0  # and the brisk-walking and angular-momentum shares (likewise)
        self._manoeuvre = 1.0  # the manoeuvring share (MANOEUVRE_*): a walk starts from standing
        self.steady_s = 0.0
        self._last_cmd_speed = 0.0  # the previous tick's commanded speed
        self._cmd_held_s = 0.0
        self._l_pitch = 0.0
        self._v_fwd = 0.0
        # the body has walked at FAST_BODY_FR of a brisk set point since the set point became brisk
        self._fast_gate = False
        self._roll_prev: tuple[str, float, float] | None = None  # swing side, its hip roll from the IK, time

    # ------------------------------------------------------------------------------------------------
    def _feet_heading(self) -> float:
        """The planted feet's mean heading (rad): the frame of their support, their width and their stagger."""
        fl, fr = self.feet["l"], self.feet["r"]
        return fr.yaw + 0.5 * wrap(fl.yaw - fr.yaw)

    def _feet_spread(self) -> tuple[float, float]:
        """How far the left ankle is ahead of the right along the feet's mean heading (stagger, negative behind) and
        how far apart the two are across it (width), m."""
        fl, fr = self.feet["l"], self.feet["r"]
        yaw = self._feet_heading()
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = fl.x - fr.x, fl.y - fr.y
        return c * dx + s * dy, abs(-s * dx + c * dy)

    def _feet_centre(self) -> tuple[float, float]:
        a, b = self.feet["l"].cop(), self.feet["r"].cop()
        return 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])

    def _plan_footsteps(self, stance: str, plan: StepPlan) -> list[Foot]:
        """Footsteps after the current stance foot, alternating sides, along the commanded path."""
        st = self.feet[stance]
        # the path centre beside the stance foot
        side = 1.0 if stance == "l" else -1.0
        cx = st.x + side * self.half_width * math.sin(st.yaw)
        cy = st.y - side * self.half_width * math.cos(st.yaw)
        psi = st.yaw
        # hold the walking line: the path centre is pulled part of the way back onto the line through the
        # anchor point along the heading set point (the line is re-laid whenever the walker is turning)
        hx, hy = math.cos(self.heading_des), math.sin(self.heading_des)
        ax, ay = self.line_anchor
        lat = -(cx - ax) * hy + (cy - ay) * hx
        cx += PATH_GAIN * lat * hy
        cy -= PATH_GAIN * lat * hx
        out = []
        s = other(stance)
        if self.stopping:
            sg = 1.0 if s == "l" else -1.0
            return [
                Foot(
                    cx - sg * self.half_width * math.sin(psi),
                    cy + sg * self.half_width * math.cos(psi),
                    psi,
                    0.0,
                )
            ]
        length = self.last_step_len
        on_spot = self._on_spot()
        for j in range(PREVIEW_STEPS):
            # lengthen gradually from a standstill, as people do over their first two or three steps
            length = min(plan.step_length_m, length + STEP_GROWTH * self.L)
            # turn towards the heading set point (the commanded turning rate, integrated), a little each step
            want = self.heading_des + self.cmd.yaw_rate_rps * plan.step_time_s * (j + 1)
            if on_spot:
                want = self._not_past_end(want)  # no foot turns past where the turn ends
            turn = wrap(want - psi)
            lim = MAX_TURN_PER_STEP
            if on_spot:  # step turns: the inner foot opens wide, the outer foot closes a little
                lim = TURN_OPEN if (s == "l") == (turn > 0.0) else TURN_CLOSE
            turn = max(-lim, min(lim, turn))
            psi_new = psi + turn
            mid = psi + 0.5 * turn
            cx += length * math.cos(mid)
            cy += length * math.sin(mid)
            psi = psi_new
            sg = 1.0 if s == "l" else -1.0
            roll = min(1.0, length / plan.step_time_s)
            out.append(
                Foot(
                    cx - sg * self.half_width * math.sin(psi),
                    cy + sg * self.half_width * math.cos(psi),
                    psi,
                    roll,
                )
            )
            s = other(s)
        return out

    def _not_past_end(self, heading: float) -> float:
        """``heading``, or the heading the turn on the spot ends at (``Command.end_heading``, when the navigator
        gives it) if ``heading`` lies past it in the direction of the turn."""
        end = self.cmd.end_heading
        if end is not None and wrap(heading - end) * self.cmd.yaw_rate_rps > 0.0:
            return end
        return heading

    def _on_spot(self) -> bool:
        """Turning on the spot: no forward speed wanted, a turn commanded."""
        return self.speed < 0.02 and abs(self.cmd.yaw_rate_rps) > 0.05 and not self.cmd.stop

    def _advance_of(self, f: Foot, stance: str) -> float:
        """How far footstep ``f`` lies ahead of the stance foot along the stance foot's direction."""
        st = self.feet[stance]
        return max(0.0, (f.x - st.x) * math.cos(st.yaw) + (f.y - st.y) * math.sin(st.yaw))

    def _xi_end(self, steps: list[Foot], plan: StepPlan) -> tuple[float, float]:
        """Capture point at the end of the current step, found backwards from the last planned footstep
        (the same for every tick of a step: cached on the plan it depends on)."""
        key = (steps, plan, self.stopping, self.tel.stance, self.feet[self.tel.stance])
        c = self._xi_cache
        if c is not None:
            k = c[0]
            if k[0] is key[0] and k[1] is key[1] and k[2] is key[2] and k[3] is key[3] and k[4] is key[4]:
                return c[1]
        xi = self._xi_end_solve(steps, plan)
        self._xi_cache = (key, xi)
        return xi

    def _xi_end_solve(self, steps: list[Foot], plan: StepPlan) -> tuple[float, float]:
        if not steps:
            return self._feet_centre()
        if self.stopping:
            a, b = self.feet[self.tel.stance].cop(), steps[0].cop()
            return 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])
        T = plan.step_time_s
        w = self.omega
        e = math.exp(-w * T)
        xi = steps[-1].cop()
        for f in reversed(steps[:-1]):  # xi is the capture point at the end of the step on f
            h, t = f.heel_toe(self._cop_toe)
            rd = ((t[0] - h[0]) / T / w, (t[1] - h[1]) / T / w)  # centre-of-pressure rate / omega
            xi = tuple(h[i] + rd[i] + (xi[i] - t[i] - rd[i]) * e for i in (0, 1))
        return xi  # type: ignore[return-value]

    def _clip_to_sole(self, foot: Foot, p: tuple[float, float]) -> tuple[float, float]:
        c, s = math.cos(foot.yaw), math.sin(foot.yaw)
        dx, dy = p[0] - foot.x, p[1] - foot.y
        fx, fy = c * dx + s * dy, -s * dx + c * dy
        back, front, half = self._cop_box
        fx = -back if fx < -back else (front if fx > front else fx)
        fy = -half if fy < -half else (half if fy > half else fy)
        return foot.x + c * fx - s * fy, foot.y + s * fx + c * fy

    def _advance_pattern(self, zmp: tuple[float, float], dt: float) -> None:
        """Integrate the pendulum pattern one tick with the centre of pressure at ``zmp``."""
        w = self.omega
        ew = math.exp(w * dt)
        for i in (0, 1):
            xi0, x0, r = self.xi_r[i], self.x_r[i], zmp[i]
            xi1 = r + (xi0 - r) * ew
            # x' = w (xi - x) with xi = r + (xi0 - r) e^{w t}: exact solution
            a = xi0 - r
            x1 = r + a * 0.5 * (ew - 1.0 / ew) + (x0 - r) / ew  # exact: r + a sinh(w dt) + (x0 - r) e^-w dt
            self.xi_r[i], self.x_r[i] = xi1, x1

    # ------------------------------------------------------------------------------------------------
    @property
    def start_mps(self) -> float:
        """The speed set point of the first step from standing (START_FR)."""
        return START_FR * self.v_unit

    @property
    def max_speed_mps(self) -> float:
        """The fastest speed set point this character walks (SPEED_MAX_FR, MAX_SPEED_STEP_S); faster commands are walked
        as it."""
        return self._v_max

    def update(self, m: Measured, cmd: Command, dt: float) -> dict[str, float]:
        self._tick_s = dt
        if cmd.speed_mps > self.max_speed_mps:
            cmd = replace(cmd, speed_mps=self.max_speed_mps)
        if m.t < self._spot_hold_until and not cmd.stop:
            # pushed while turning on the spot: the turn is held while the steps catch the body (SPOT_HOLD_*)
            if cmd.speed_mps > SPOT_HOLD_CANCEL_MPS:
                self._spot_hold_until = -1.0
            else:
                cmd = replace(cmd, yaw_rate_rps=0.0, end_heading=None)
        if m.t < self._steer_hold_until and not cmd.stop and cmd.speed_mps > SPOT_HOLD_CANCEL_MPS:
            # pushed sideways while steering: no turning away from where the body goes (STEER_HOLD_*)
            away = wrap(math.atan2(m.com_vel[1], m.com_vel[0]) - self.heading_des) * cmd.yaw_rate_rps < 0.0
            if away:
                cmd = replace(cmd, yaw_rate_rps=0.0, end_heading=None)
        self.cmd = cmd
        tel = self.tel
        want = 0.0 if cmd.stop else max(0.0, cmd.speed_mps)
        if m.t < self._caution_until:
            want = min(want, CAUTION_SPEED * cmd.speed_mps)
        self._want_mps = want
        # a commanded speed held constant (a straight walk asked for at once) is reached at ACCEL_HELD; one the
        # navigator ramps itself is followed at ACCEL
        d_cmd = abs(cmd.speed_mps - self._last_cmd_speed)  # the commanded speed's change since the last tick
        held = d_cmd < 1e-9 and abs(cmd.yaw_rate_rps) < ADAPT_YAW_MAX
        self._cmd_held_s = self._cmd_held_s + dt if held else 0.0
        rate = ACCEL_HELD if self._cmd_held_s >= CMD_HELD_S else ACCEL
        acc = rate * dt if tel.phase == "walk" else 0.0
        dec = DECEL * dt if tel.phase == "walk" else 0.0
        self.speed += max(-dec, min(acc, want - self.speed))
        self.cmd_speed = self.speed
        # the set point never runs far ahead of the body: footsteps follow what the body can do
        v_body = math.hypot(m.com_vel[0], m.com_vel[1])
        if self.speed < FAST_VHAT0 * self.v_unit:
            self._fast_gate = False  # brisk walking again only once the body walks briskly (FAST_BODY_FR)
        elif v_body >= FAST_BODY_FR * self.speed:
            self._fast_gate = True
        self.speed = min(self.speed, v_body + SPEED_LEAD)
        if tel.phase == "stand":
            self.speed = 0.0
        turning = abs(cmd.yaw_rate_rps) > 0.05
        if tel.phase == "walk":
            self.heading_des = wrap(self.heading_des + cmd.yaw_rate_rps * dt)
            if self._on_spot():
                # the set point leads the feet by at most TURN_LEAD: the turn ends where it was asked to
                ys = self.feet[tel.stance].yaw
                ref = ys + 0.5 * wrap((self.swing_target or self.feet[other(tel.stance)]).yaw - ys)
                lead = TURN_LEAD_S * abs(cmd.yaw_rate_rps)
                self.heading_des = ref + max(-lead, min(lead, wrap(self.heading_des - ref)))
                # ... and never past where the turn ends (the feet lead the pelvis)
                self.heading_des = self._not_past_end(self.heading_des)
        if abs(cmd.yaw_rate_rps) > 0.02 or tel.phase != "walk":
            self.line_anchor = (m.com[0], m.com[1])
        # the learnt speed scale applies to straight walking only (turns are walked as planned), fading in and
        # out smoothly
        straight = abs(cmd.yaw_rate_rps) < ADAPT_YAW_MAX and tel.phase == "walk"
        k_want = self.speed_scale if straight else 1.0
        self.scale_now += max(-SCALE_RATE * dt, min(SCALE_RATE * dt, k_want - self.scale_now))
        steady = straight and abs(want - self.speed) < 0.05 and d_cmd < 0.01 * dt
        self._last_cmd_speed = cmd.speed_mps
        if (
            cmd.stop
            or (tel.phase == "walk" and not straight)
            or (not steady and self.steady_s >= FF_STEADY_START_S)
        ):
            self._fresh_start = False  # stopped, turned, or walked steadily after the start and no longer
        self.steady_s = self.steady_s + dt if steady else 0.0
        ff_want = 1.0 if self.steady_s >= (FF_STEADY_START_S if self._fresh_start else FF_STEADY_S) else 0.0
        self.ff_now += max(-FF_RATE * dt, min(FF_RATE * dt, ff_want - self.ff_now))
        # ... and not while the body has been thrown off its path (a push: the step hurries), at once
        self._hurry_out = 0.0
        hurry = self._hurry(m) if tel.phase == "walk" else 0.0  # used by the step's clock below too
        hurried = hurry > 0.0
        self._push_calm_s = 0.0 if hurried else self._push_calm_s + dt
        push_want = ff_want if self._push_calm_s >= PUSH_CALM_S else 0.0
        self.push_now += max(-PUSH_DROP * dt, min(PUSH_RATE * dt, push_want - self.push_now))
        self._push = self._push_share()
        # the brisk-walking and angular-momentum shares, read several times in the tick
        self._fast, self._ff = self._fast_share(), self._ff_share()
        # brisk walking with style settings (BRISK_STYLE_*): the norm's stride, arms swinging at least normally,
        # the lean within BRISK_LEAN_RAD; exactly the style asked for below BRISK_STYLE_VHAT[0]
        if self._style_bounded:
            lean, arm, length = self._style
            k = (self.speed / self.v_unit - BRISK_STYLE_VHAT[0]) / (BRISK_STYLE_VHAT[1] - BRISK_STYLE_VHAT[0])
            if k > 0.0:
                k = min(1.0, k)
                lean = mix(lean, min(BRISK_LEAN_RAD[1], max(BRISK_LEAN_RAD[0], lean)), k)
                arm = mix(arm, max(arm, 1.0), k)
                length = mix(length, 1.0, k)
            self.lean, self.arm_scale, self.length_scale = lean, arm, length
        if self._manoeuvre_binds:
            man_want = 1.0 if abs(cmd.yaw_rate_rps) >= ADAPT_YAW_MAX or self.speed < MANOEUVRE_SPEED else 0.0
            self._manoeuvre += max(-MANOEUVRE_RATE * dt, min(MANOEUVRE_RATE * dt, man_want - self._manoeuvre))
        v_plan = self.speed * self.scale_now
        # the same speed (steady walking): the same plan (a stride longer than the norm's depends on the set point too;
        # the stride in use changes with the speed in brisk walking, BRISK_STYLE_*)
        ls = self.length_scale
        key = (v_plan, ls) if ls <= 1.0 else (v_plan, self.speed, ls)
        if key != self._plan_v:
            self._plan_v, self._plan = key, self._adapted_plan(v_plan)
        plan = self._plan
        if m.t < self._spot_hold_until:
            self._spot_held = True
        elif not self._on_spot():
            self._spot_held = False
        if self._on_spot():
            # slow step turns, but not for the rest of a turn held after a push (SPOT_HOLD_*)
            k = 1.0 if self._spot_held else TURN_STEP_TIME
            plan = replace(plan, step_time_s=k * plan.step_time_s, double_support_s=k * plan.double_support_s)
        elif turning and plan.step_time_s > self._turn_t_max:
            k = self._turn_t_max / plan.step_time_s
            plan = replace(
                plan,
                step_length_m=k * plan.step_length_m,
                step_time_s=self._turn_t_max,
                double_support_s=k * plan.double_support_s,
            )
        if self.com_offset is None:
            self.com_offset = (m.com[0] - m.pelvis_pos[0], m.com[1] - m.pelvis_pos[1])
        else:
            k = min(1.0, dt / 0.3)
            ox = m.com[0] - m.pelvis_pos[0]
            oy = m.com[1] - m.pelvis_pos[1]
            self.com_offset = (
                self.com_offset[0] + k * (ox - self.com_offset[0]),
                self.com_offset[1] + k * (oy - self.com_offset[1]),
            )

        # ---- phase machine
        if tel.phase == "stand" and self.stopped_at is not None and self._capture_point_outside(m):
            # standing, but pushed or still moving so that the capture point leaves the feet: step to it
            self._resume_stepping(m, plan)
        if tel.phase == "stand":
            zmp = self._feet_centre()
            if not (want > 0.0 or turning) and self._tidy_due(m):
                # stopped with the feet wide apart: close them (TIDY_*)
                self._start_tidy(m, plan)
                zmp = self.shift_zmp
            elif (want > 0.0 or turning) and m.t > 0.3:
                if want > 0.0 and START_FR > 0.0:
                    self.speed = min(want, self.start_mps)
                    self._fresh_start = True
                    plan = self._adapted_plan(self.speed * self.scale_now)
                # the first step is the inner foot's when turning on the spot (it opens), else the left's
                self._begin_shift(
                    "l" if want == 0.0 and cmd.yaw_rate_rps < -0.05 else "r", plan, closing=False
                )
                zmp = self.shift_zmp
        elif tel.phase == "shift":
            tel.step_time += dt
            zmp = self._tidy_zmp(tel.step_time) if self._tidy else self.shift_zmp
            if tel.step_time >= (TIDY_SHIFT_S if self._tidy else self._shift_s):
                tel.phase = "walk"
                tel.step_time = 0.0
                tel.step_index = 0
                zmp = self.feet[tel.stance].cop()
        else:
            sp = tel.plan or plan
            T = sp.step_time_s
            if self._hurry_out > 0.0:
                # pushed towards the stance foot: fully hurried, the step lands within HURRY_STEP_S (HURRY_STEP_S)
                hurry = max(hurry, self._hurry_out * (T / HURRY_STEP_S - 1.0))
            tel.step_time += dt * (1.0 + hurry)
            t_sw = T - sp.double_support_s
            u_sw = (tel.step_time - DS_LIFT * sp.double_support_s) / t_sw
            if tel.step_time >= T or (u_sw > EARLY_CONTACT_U and m.contact[other(tel.stance)]):
                self._touch_down(m, plan)
                sp = tel.plan or plan
                T = sp.step_time_s
                if tel.phase == "stand":
                    zmp = self._feet_centre()
            if tel.phase == "walk":
                zmp = self._step_zmp(m, sp)

        if tel.phase == "stand":
            # standing: the centre of mass settles over the middle of the feet (a stable first-order approach;
            # the pendulum's own dynamics would diverge from wherever the last step left it)
            zmp = self._feet_centre()
            k = min(1.0, STAND_SETTLE_RATE * dt)
            for i in (0, 1):
                self.x_r[i] += k * (zmp[i] - self.x_r[i])
                self.xi_r[i] = self.x_r[i]
        else:
            self._advance_pattern(zmp, dt)
        self.zmp_now = zmp
        return self._joint_targets(m, plan)

    def standing_pose(self, m: Measured) -> tuple[tuple[float, float, float], dict[str, float]]:
        """Pelvis position and joint angles of the standing pose the controller holds (the initial state)."""
        self.com_offset = (m.com[0] - m.pelvis_pos[0], m.com[1] - m.pelvis_pos[1])
        q = self._joint_targets(m, step_plan(0.0, self.L, self.length_scale))
        pelvis = self._last_pelvis
        self.com_offset = None
        return pelvis, q

    def _xi_measured(self, m: Measured) -> tuple[float, float]:
        """The measured capture point: centre of mass + velocity / omega (horizontal)."""
        w = self.omega
        return m.com[0] + m.com_vel[0] / w, m.com[1] + m.com_vel[1] / w

    def _stand_correction(self, m: Measured) -> tuple[float, float]:
        """Where the planned centre of mass goes beyond the reference, standing: against the measured centre of
        mass's offset from it and its velocity, at most STAND_FB_MAX_M."""
        out = []
        for i in (0, 1):
            # against the velocity beyond the pattern's own (moving only in a wide stance's weight shift: TIDY_*)
            v_r = self.omega * (self.xi_r[i] - self.x_r[i]) if self._tidy else 0.0
            c = -STAND_FB_KP * (m.com[i] - self.x_r[i]) - STAND_FB_KD_S * (m.com_vel[i] - v_r)
            out.append(max(-STAND_FB_MAX_M, min(STAND_FB_MAX_M, c)))
        return out[0], out[1]

    def _capture_point_outside(self, m: Measured) -> bool:
        xi = self._xi_measured(m)
        c = self._clip_to_support(xi)
        return math.hypot(xi[0] - c[0], xi[1] - c[1]) > RECOVERY_MARGIN_M

    def _resume_stepping(self, m: Measured, plan: StepPlan) -> None:
        """From standing straight into single support on the foot nearer the capture point; the other foot
        steps (the plan is a closing step, moved by the stepping strategy to where the body needs it)."""
        tel = self.tel
        xi = self._xi_measured(m)
        tel.stance = self._resume_stance(xi)
        tel.phase = "walk"
        tel.plan = plan
        tel.step_time = DS_LIFT * plan.double_support_s  # lift the other foot at once
        self.stopping = True
        self.stopped_at = None
        self.x_r = [m.com[0], m.com[1]]
        self.xi_r = [xi[0], xi[1]]
        self.last_step_len = 0.0
        self._plan_shift = (0.0, 0.0)
        self.plan_steps = self._plan_footsteps(tel.stance, plan)
        self._first_len = 0.0
        f0 = self.plan_steps[0]
        self._nominal_next = (f0.x, f0.y)
        self.swing_target = Foot(f0.x, f0.y, f0.yaw, f0.roll)
        self.lift.pop(other(tel.stance), None)

    def _resume_stance(self, xi: tuple[float, float]) -> str:
        """The foot that stands when stepping from standing towards the capture point ``xi``: with ``xi`` beside
        both feet (beyond a foot's centre line, across the feet's mean heading), the other foot, so that the foot
        on that side steps out to it (the swing foot never crosses the stance foot's line: the nearer foot standing
        left only a step inwards); else the foot nearer ``xi``, and the other steps (forwards or back)."""
        fl, fr = self.feet["l"], self.feet["r"]
        yaw = self._feet_heading()
        s, c = math.sin(yaw), math.cos(yaw)
        lat_l, lat_r, lat_xi = (-s * p[0] + c * p[1] for p in ((fl.x, fl.y), (fr.x, fr.y), xi))
        if lat_l > lat_r:  # the left foot is on the left, as it should be
            if lat_xi > lat_l:
                return "r"
            if lat_xi < lat_r:
                return "l"
        dl = math.hypot(xi[0] - fl.x, xi[1] - fl.y)
        dr = math.hypot(xi[0] - fr.x, xi[1] - fr.y)
        return "l" if dl < dr else "r"

    def _xi_start(self, plan: StepPlan) -> tuple[float, float]:
        """Capture point needed at the start of a step with the current stance foot and plan."""
        xi_end = self._xi_end(self.plan_steps, plan)
        r = self.feet[self.tel.stance].cop()
        e = math.exp(-self.omega * plan.step_time_s)
        return r[0] + (xi_end[0] - r[0]) * e, r[1] + (xi_end[1] - r[1]) * e

    def _clip_to_support(self, p: tuple[float, float]) -> tuple[float, float]:
        """Clip to the support of both soles (their common bounding box in the walking frame)."""
        return self._support_box(p)[0]

    def _inside_support(self, p: tuple[float, float]) -> float:
        """How far ``p`` lies inside the support of both soles (m, from the nearest edge of their common bounding
        box in the walking frame; negative outside)."""
        return self._support_box(p)[1]

    def _support_box(self, p: tuple[float, float]) -> tuple[tuple[float, float], float]:
        """``p`` clipped to the support of both soles, and how far inside it ``p`` lies (negative: outside)."""
        fl, fr = self.feet["l"], self.feet["r"]
        yaw = self._feet_heading()
        c, s = math.cos(yaw), math.sin(yaw)
        ox, oy = 0.5 * (fl.x + fr.x), 0.5 * (fl.y + fr.y)
        back, front, half = self._cop_box
        lo_x, hi_x, lo_y, hi_y = math.inf, -math.inf, math.inf, -math.inf
        for f in (fl, fr):
            fx, fy = c * (f.x - ox) + s * (f.y - oy), -s * (f.x - ox) + c * (f.y - oy)
            lo_x = min(lo_x, fx - back)
            hi_x = max(hi_x, fx + front)
            lo_y = min(lo_y, fy - half)
            hi_y = max(hi_y, fy + half)
        px, py = c * (p[0] - ox) + s * (p[1] - oy), -s * (p[0] - ox) + c * (p[1] - oy)
        inside = min(px - lo_x, hi_x - px, py - lo_y, hi_y - py)
        px, py = max(lo_x, min(hi_x, px)), max(lo_y, min(hi_y, py))
        return (ox + c * px - s * py, oy + s * px + c * py), inside

    def _step_zmp(self, m: Measured, sp: StepPlan) -> tuple[float, float]:
        """Centre of pressure for this tick, and the swing target's adjustment (stepping strategy)."""
        tel = self.tel
        T = sp.step_time_s
        st = self.feet[tel.stance]
        if not self.plan_steps:
            return st.cop()
        xi_end_plan = self._xi_end(self.plan_steps, sp)
        xi_end = (xi_end_plan[0] + self._plan_shift[0], xi_end_plan[1] + self._plan_shift[1])
        rem = T - tel.step_time
        w = self.omega
        xi_m = self._angmom_ahead(m, st, self._xi_measured(m))
        xi_now = xi_m
        # the stance foot's centre of pressure rolls from heel to toe; the capture-point law shifts that roll
        h, t = st.heel_toe(self._cop_toe)
        u = min(1.0, max(0.0, tel.step_time / T))
        r_nom = (h[0] + (t[0] - h[0]) * u, h[1] + (t[1] - h[1]) * u)
        rd = ((t[0] - h[0]) / T / w, (t[1] - h[1]) / T / w)
        if rem < 0.03:
            zmp = self._clip_to_sole(st, r_nom)
        else:
            e = math.exp(self.omega * rem)
            shift = (
                (xi_end[0] - t[0] - rd[0] - (xi_now[0] - r_nom[0] - rd[0]) * e) / (1.0 - e),
                (xi_end[1] - t[1] - rd[1] - (xi_now[1] - r_nom[1] - rd[1]) * e) / (1.0 - e),
            )
            zmp = self._clip_to_sole(st, (r_nom[0] + shift[0], r_nom[1] + shift[1]))
        # what the clipped centre of pressure cannot do, the next footstep does
        if rem > 0.0 and tel.step_time < T - (1.0 - DS_LIFT) * sp.double_support_s - ADJUST_STOP_S:
            e = math.exp(self.omega * rem)
            # predicted capture point at touch-down with the centre of pressure rolling on from ``zmp``
            end = (zmp[0] + (t[0] - r_nom[0]), zmp[1] + (t[1] - r_nom[1]))
            end = self._clip_to_sole(st, end)
            xi_T = (
                end[0] + rd[0] + (xi_m[0] - zmp[0] - rd[0]) * e,
                end[1] + rd[1] + (xi_m[1] - zmp[1] - rd[1]) * e,
            )
            self._last_xi_T = xi_T
            nominal = self.swing_target
            base = self._nominal_next
            # the whole plan moves with the capture point: the next footstep lands where the body can use it
            ex, ey = xi_T[0] - xi_end_plan[0], xi_T[1] - xi_end_plan[1]
            # split into the walking direction and sideways; correct each partly (the prediction is a model)
            mc0, ms0 = math.cos(st.yaw), math.sin(st.yaw)
            ef, el = mc0 * ex + ms0 * ey, -ms0 * ex + mc0 * ey
            self._ahead = ef  # how far the body runs ahead of the plan: the step hurries (_hurry)
            fast = self._fast
            # stopped or stepping in place (not turning on the spot), the body behind the plan: more of it (STOP_GAIN_FWD)
            g_fwd = mix(STEP_GAIN_FWD, FAST_GAIN_FWD, fast)
            if self.speed <= 0.0 and ef < 0.0 and not self._on_spot():
                g_fwd = STOP_GAIN_FWD
            ef *= g_fwd
            el *= STEP_GAIN_LAT
            dx, dy = mc0 * ef - ms0 * el, ms0 * ef + mc0 * el
            # and a little short of it: the capture point must stay ahead of the next sole's heel whatever
            # the landing costs; speed feedback: a walker slower than wanted steps shorter (and so speeds up)
            vf = mc0 * m.com_vel[0] + ms0 * m.com_vel[1]
            margin = mix(STEP_MARGIN, FAST_MARGIN, fast)
            k_speed = mix(K_SPEED, FAST_K_SPEED, fast)
            mg = margin * min(1.0, max(0.0, vf) / 1.0) + k_speed * max(0.0, self.cmd_speed - vf)
            nominal.x, nominal.y = base[0] + dx - mg * mc0, base[1] + dy - mg * ms0
            self._plan_shift = (dx, dy)
            # in single support the prediction holds: how far the footstep wanted lies beyond reach (SPOT_REACH_M)
            if tel.step_time > DS_LIFT * sp.double_support_s:
                side = 1.0 if tel.stance == "r" else -1.0  # the swing side
                lat = side * (-ms0 * (nominal.x - st.x) + mc0 * (nominal.y - st.y))
                self._beyond_reach = lat - LAT_MAX * self.L
            self._keep_feet_apart(nominal, st, tel.stance)
        return zmp

    def _angmom_ahead(self, m: Measured, st: Foot, xi: tuple[float, float]) -> tuple[float, float]:
        """The capture point corrected for the angular momentum still to come before touch-down.

        About the centre of mass, the ground's horizontal force is F = m g (c - p) / z - dL/dt / z (pitch
        momentum L about the sideways axis; the pendulum model keeps only the first term). Late in each step the
        swing leg slows down ahead of its landing and L rises by some 25 N*m*s at 1.3 m/s, which the ground
        pays for with a braking force: the capture point then lands ~15 cm short of the pendulum's prediction.
        The change still to come, (L at touch-down) - (L now), moves the capture point by -(that) / (m z omega)
        along the walking direction. L at touch-down is learnt from the measured touch-downs (per mass x speed x
        height, so it follows speed changes at once)."""
        cy, sy = math.cos(st.yaw), math.sin(st.yaw)
        lp = -sy * m.angmom[0] + cy * m.angmom[1]
        v = max(0.0, cy * m.com_vel[0] + sy * m.com_vel[1])
        self._l_pitch, self._v_fwd = lp, v
        if ANGMOM_FF <= 0.0:
            return xi
        gain = ANGMOM_FF * self._ff
        l_end = self.l_end_norm * self.b.mass * v * self.b.height
        d = -gain * (l_end - lp) * self.omega / (self.b.mass * G)  # -(change) / (m z omega), z = g / omega^2
        return xi[0] + d * cy, xi[1] + d * sy

    def _hurry(self, m: Measured) -> float:
        """How much to hurry the step (0-1: the step's clock runs up to twice as fast) when pushed, walking straight
        or turning: the measured capture point has left the stance sole on its outer side (pushed towards the stance
        foot), where the swing foot cannot step (it does not cross the stance foot's line): it lands sooner, beside
        the stance foot, so that the stance foot can step out (in a slow walk within HURRY_STEP_S: ``_hurry_out``,
        read by ``update``); or it runs far beyond a step's width towards the
        swing side, ahead of the step plan, or behind the stance heel: the foot that catches it lands sooner. On the
        spot, also once the footstep that would catch it lies beyond the sideways reach; a hurry there of SPOT_HOLD_K or
        more holds the turn (sets ``_spot_hold_until``), and walking a wide step's hurry of STEER_HOLD_K or more holds
        the steering (``_steer_hold_until``)."""
        st = self.feet[self.tel.stance]
        xi = self._xi_measured(m)
        side = 1.0 if self.tel.stance == "r" else -1.0  # the swing side, in the stance foot's lateral axis
        cy, sy = math.cos(st.yaw), math.sin(st.yaw)
        lat = side * (-sy * (xi[0] - st.x) + cy * (xi[1] - st.y))
        out = -0.5 * self.b.foot_width - lat  # beyond the sole's outer edge
        # or falling towards the swing side much further than a step's width: the swing foot is needed there soon
        straight = abs(self.cmd.yaw_rate_rps) < STRAIGHT_YAW_RPS
        # walking straight below brisk walking, sooner (HURRY_WIDE_M_STRAIGHT); in curves and steering from
        # HURRY_WIDE_M_TURN (the capture point runs a little wide of the feet there by design); turning on the spot,
        # where the body sways wider, from HURRY_WIDE_M
        # (or a turn on the spot held after such a push: SPOT_HOLD_*)
        held = m.t < self._spot_hold_until
        spot = (abs(self.cmd.yaw_rate_rps) >= ADAPT_YAW_MAX and self._on_spot()) or held
        if spot:
            w_m = HURRY_WIDE_M
        else:
            w_m = mix(HURRY_WIDE_M_STRAIGHT if straight else HURRY_WIDE_M_TURN, HURRY_WIDE_M, self._fast)
        wide = lat - 2.0 * self.half_width - w_m
        k_out = min(1.0, max(0.0, out / HURRY_M))
        k_wide = min(1.0, max(0.0, wide / HURRY_M))
        k_side = HURRY_WIDE_RATE * k_wide
        # or thrown along the walk, walking on at the set point (not slowing down or stopping: there the body runs
        # ahead of the plan by design): the capture point ahead of the plan's (HURRY_FWD_*; the stepping strategy's
        # prediction, from the last tick), or behind the stance heel, where the swing foot steps back (HURRY_BACK_RATE)
        k_fwd = k_back = 0.0
        # how far the capture point is behind the stance heel (negative: ahead of it)
        back = cy * (st.x - xi[0]) + sy * (st.y - xi[1]) - self.b.heel_behind_ankle
        at_set_point = 0.0 < self.speed <= self._want_mps
        if at_set_point or not spot:
            # behind the heel, fully HURRY_M behind: walking on, and (session 32) slowing down, stopping or stepping
            # in place too
            k_back = min(1.0, max(0.0, back / HURRY_M))
            # ahead of the plan: only at the set point, not speeding up (it came 0.09 leg lengths ahead so)
            if at_set_point and self._want_mps - self.speed < 1e-9:
                k_fwd = min(1.0, max(0.0, (self._ahead - HURRY_FWD_L * self.L) / (HURRY_FWD_RAMP_L * self.L)))
        else:
            # turning on the spot: the capture point more than HURRY_SPOT_BACK_M behind the stance heel, or ahead of
            # its toes
            ahead = cy * (xi[0] - st.x) + sy * (xi[1] - st.y)
            k_back = min(1.0, max(0.0, (back - HURRY_SPOT_BACK_M) / HURRY_M))
            k_fwd = min(1.0, max(0.0, (ahead - self.b.toe_ahead_of_ankle) / HURRY_M))
            # or the footstep that would catch it beyond the sideways reach (SPOT_REACH_M)
            k_side = max(k_side, min(1.0, max(0.0, (self._beyond_reach - SPOT_REACH_M) / HURRY_M)))
        self._hurry_out = k_out  # (fully so, that step lands within HURRY_STEP_S: ``update``)
        k = max(HURRY_RATE * k_out, k_side, HURRY_FWD_RATE * k_fwd, HURRY_BACK_RATE * k_back)
        if spot and k >= SPOT_HOLD_K:
            self._spot_hold_until = m.t + SPOT_HOLD_S
        elif not spot and k_side >= STEER_HOLD_K:
            self._steer_hold_until = m.t + STEER_HOLD_S  # walking: the steering held (STEER_HOLD_*)
        return k

    def _heel_rise_max(self) -> float:
        """How far the trailing heel rises before toe-off (rad, at 1.2 m/s and faster)."""
        ps = self._push
        if ps <= 0.0:
            return HEEL_RISE_MAX
        return mix(HEEL_RISE_MAX, PUSH_HEEL_RISE, ps * self._below_brisk())

    def _below_brisk(self) -> float:
        """1 below PUSH_BRISK_VHAT (of the faster of the set point and the speed asked for), 0 above it, and a
        ramp over it: how much of the push-off is walked as at people's own pace, not as in brisk walking."""
        v0, v1 = PUSH_BRISK_VHAT
        return min(1.0, max(0.0, (v1 - max(self.speed, self._want_mps) / self.v_unit) / (v1 - v0)))

    def _heel_rise_pose(self, side: str, t_to_lift: float, Tds: float, flat):
        """The pose of a trailing foot ``t_to_lift`` s before it lifts: its heel rising about the toes over the
        last HEEL_RISE_S (at most the double support ``Tds``) once the walk is faster than 0.2 m/s, else ``flat``."""
        rise = min(HEEL_RISE_S, Tds)
        if t_to_lift < rise and self.speed > 0.2:
            th = self._heel_rise_max() * min(1.0, self.speed / 1.2) * (1.0 - t_to_lift / rise)
            return self._toe_pivot(self.feet[side], th)
        return flat

    def _push_share(self) -> float:
        """How much of the push-off (PUSH_VHAT, TOE_OFF_*, SWING_PF*) is in use (0-1), from the speed set
        point and the speed asked for, in steady straight walking."""
        v_hat = self.speed / self.v_unit
        v0, v1, v2, v3 = PUSH_VHAT
        up = min(1.0, max(0.0, (v_hat - v0) / (v1 - v0)))
        # fading out from the faster of the set point and the speed asked for (beyond every character's fastest set
        # point, SPEED_MAX_FR), and as that speed's own step time comes down to its floor (PUSH_T_FADE)
        v_want = max(self.speed, self._want_mps)
        down = min(1.0, max(0.0, (v3 - v_want / self.v_unit) / (v3 - v2)))
        share = up * down * self.push_now
        if share > 0.0 and PUSH_T_FADE > 0.0:
            if v_want != self._t_set[0]:  # steady walking: the same speed, the same step time
                self._t_set = (v_want, step_plan(v_want, self.L, self.length_scale).step_time_s)
            fade = min(1.0, max(0.0, (self._t_set[1] - MIN_STEP_TIME_S) / PUSH_T_FADE))
            # in brisk walking only: short steps asked for at people's own pace keep their push-off (and walk
            # exactly as before: the test on ``below`` skips mix(fade, 1, 1), which need not round to 1)
            if fade < 1.0 and (below := self._below_brisk()) < 1.0:
                share *= mix(fade, 1.0, below)
        return share

    def _slow_push_share(self) -> float:
        """How much of the slow walk's harder trailing push (PUSH_OFF_SLOW) is in use (0-1): in steady straight
        walking (ff_now), fading out over SLOW_PUSH_VHAT of the faster of the set point and the speed asked
        for."""
        v0, v1 = SLOW_PUSH_VHAT
        up = (max(self.speed, self._want_mps) / self.v_unit - v0) / (v1 - v0)
        return self.ff_now * (1.0 - min(1.0, max(0.0, up)))

    def _fast_share(self) -> float:
        """How much of the brisk-walking settings (FAST_*) are in use (0-1), from the speed set point; none until
        the body has caught up with it since it became brisk (FAST_BODY_FR)."""
        if not self._fast_gate:
            return 0.0
        v_hat = self.speed / self.v_unit
        return min(1.0, max(0.0, (v_hat - FAST_VHAT0) / FAST_RAMP))

    def _ff_share(self) -> float:
        """How much of the angular-momentum correction is in use now (0-1): steady straight walking, within
        the speeds where it helps."""
        v_hat = self.speed / self.v_unit
        return self.ff_now * min(
            1.0, max(0.0, (v_hat - FF_VHAT0) / 0.1), max(0.0, (FF_VHAT1 - v_hat) / FF_FADE_OUT)
        )

    def _keep_feet_apart(self, f: Foot, st: Foot, stance: str) -> None:  # noqa: D401
        """The swing foot may come close to the stance foot's line but never cross it."""
        c, s = math.cos(st.yaw), math.sin(st.yaw)
        dx, dy = f.x - st.x, f.y - st.y
        fx, fy = c * dx + s * dy, -s * dx + c * dy
        side = 1.0 if stance == "r" else -1.0  # the swing foot is to the left of a right stance foot
        lat = max(0.05, min(LAT_MAX * self.L, side * fy))
        fx = max(-0.4 * self.L, min(MAX_REACH * self.L, fx))
        # nor do the soles overlap (turned feet: a heel or toes reach across): the step goes out sideways
        # until they are SOLE_GAP apart
        rel = f.yaw - st.yaw
        if self._soles_overlap(fx, side * lat, rel):
            lo, hi = lat, lat + self.b.foot_length + self.b.foot_width
            for _ in range(10):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if self._soles_overlap(fx, side * mid, rel) else (lo, mid)
            lat = hi
        fy = side * lat
        f.x, f.y = st.x + c * fx - s * fy, st.y + s * fx + c * fy

    def _soles_overlap(self, fx: float, fy: float, rel_yaw: float) -> bool:
        """Whether a sole at (fx, fy), turned by ``rel_yaw``, in a stance sole's frame comes within SOLE_GAP
        of it (separating axes of the two rectangles)."""
        back, front, half, cx, r = self._sole_box
        # soles further apart than their circumscribed circles cannot overlap (the usual case: a quick answer)
        c, s = math.cos(rel_yaw), math.sin(rel_yaw)
        if math.hypot(fx + c * cx - cx, fy + s * cx) > 2.0 * r * (1.0 + 1e-9):
            return False
        base = ((-back, -half), (front, -half), (front, half), (-back, half))
        q = tuple((fx + c * x - s * y, fy + s * x + c * y) for x, y in base)
        for nx, ny in ((1.0, 0.0), (0.0, 1.0), (c, s), (-s, c)):
            a = [nx * x + ny * y for x, y in base]
            d = [nx * x + ny * y for x, y in q]
            if max(a) < min(d) or max(d) < min(a):
                return False
        return True

    def _touch_down(self, m: Measured, plan: StepPlan) -> None:
        tel = self.tel
        sw = other(tel.stance)
        a = m.ankle_pos[sw]
        tg = self.swing_target
        landed = Foot(a[0], a[1], m.foot_yaw[sw], tg.roll if tg else 0.0)  # where and how it really landed
        self.feet[sw] = landed
        # each step starts the pattern from where the body really is: errors do not pile up
        self.x_r = [m.com[0], m.com[1]]
        self.xi_r = list(self._xi_measured(m))
        self.lift.pop(sw, None)
        if tel.phase == "walk" and self._v_fwd > ANGMOM_LEARN_MPS:
            seen = self._l_pitch / (self.b.mass * self._v_fwd * self.b.height)
            self.l_end_norm += ANGMOM_RATE * (seen - self.l_end_norm)
        tel.stance = sw
        tel.step_time = 0.0
        self._ahead = 0.0
        self._beyond_reach = -1.0
        tel.step_index += 1
        self.steps_taken += 1
        tel.plan = plan
        self._adapt_speed(m)
        if tel.phase == "walk" and self._cmd_held_s >= CMD_HELD_S:
            # staggering sideways (CAUTION_VY): slow down for a while
            hd = self.heading_des
            v_side = -math.sin(hd) * m.com_vel[0] + math.cos(hd) * m.com_vel[1]
            if abs(v_side) > CAUTION_VY * self.v_unit and self._push_calm_s >= PUSH_CALM_S:
                self._caution_until = m.t + CAUTION_S
                self.cautions += 1
        body_speed = math.hypot(m.com_vel[0], m.com_vel[1])
        if self.stopping and (
            body_speed < STAND_SPEED_MPS
            or (
                body_speed < STAND_SPEED_MAX_MPS
                and self._inside_support(self._xi_measured(m)) > STAND_XI_INSIDE_M
            )
        ):
            # the closing step is down and the body has come to rest over the feet: stand
            tel.phase = "stand"
            self.stopped_at = m.t
            if self._tidy:
                self._tidy = False
                self._tidied_at = m.t  # once per stop: the stance it lands in is kept
            self.plan_steps = []
            return
        # stop with a closing step once slow; if the body still moves, step on (in place) until it does not
        self.stopping = self.cmd.stop and self.speed < 0.08 and abs(self.cmd.yaw_rate_rps) < 0.05
        # the step just taken (along the path): where the next steps grow from
        self.last_step_len = self._first_len
        self._plan_shift = (0.0, 0.0)
        self.plan_steps = self._plan_footsteps(sw, plan)
        self._first_len = self._advance_of(self.plan_steps[0], sw) if self.plan_steps else 0.0
        self._nominal_next = (self.plan_steps[0].x, self.plan_steps[0].y)
        f0 = self.plan_steps[0]
        self.swing_target = Foot(f0.x, f0.y, f0.yaw, f0.roll)

    def _adapted_plan(self, v_plan: float) -> StepPlan:
        """The step plan for ``v_plan``: the set point times the learnt speed scale. With a stride asked longer than
        the norm, a plan faster than the set point keeps the set point's stride and steps quicker (STRIDE_HOLD)."""
        plan = step_plan(v_plan, self.L, self.length_scale)
        if STRIDE_HOLD and self.length_scale > 1.0 and 0.0 < self.speed < v_plan:
            s = step_plan(self.speed, self.L, self.length_scale).step_length_m
            if plan.step_length_m > s:
                t = max(MIN_STEP_TIME_S, s / v_plan)
                plan = StepPlan(v_plan * t, t, plan.double_support_s * t / plan.step_time_s)
        return plan

    def _adapt_speed(self, m: Measured) -> None:
        prev, self._td_com = self._td_com, (m.com[0], m.com[1], m.t)
        if SPEED_ADAPT <= 0.0 or prev is None or self.stopping or self.cmd.stop:
            return
        dt = m.t - prev[2]
        want = self.speed
        if dt <= 0.2 or want < 0.3 or abs(self.cmd.speed_mps - want) > 0.05:
            return
        if abs(self.cmd.yaw_rate_rps) >= ADAPT_YAW_MAX:
            return
        v = math.hypot(m.com[0] - prev[0], m.com[1] - prev[1]) / dt
        err = (want - v) / want
        cap = max(1.0, self._plan_speed_cap() / want)
        self.speed_scale = max(1.0, min(SPEED_SCALE_MAX, cap, self.speed_scale + SPEED_ADAPT * err))

    def _plan_speed_cap(self) -> float:
        """The fastest plan the gait handles steadily (m/s): higher in steady straight walking with the
        angular-momentum correction on."""
        k = self._ff
        return min(
            mix(PLAN_SPEED_CAP_FR, FF_PLAN_CAP_FR, k) * self.v_unit,
            mix(PLAN_SPEED_CAP_MPS, FF_PLAN_CAP_MPS, k),
        )

    # ------------------------------------------------------------------------------------------------
    def _joint_targets(self, m: Measured, plan: StepPlan) -> dict[str, float]:
        tel = self.tel
        sp = tel.plan or plan
        T, Tds = sp.step_time_s, sp.double_support_s
        st = tel.stance
        sw = other(st)
        swing_u = None
        if tel.phase == "walk":
            t_sw = T - Tds
            swing_u = (tel.step_time - DS_LIFT * Tds) / t_sw
            if KEEP_OUT:
                # the stance shank's lean: how far ahead of its ankle it is KEEP_OUT_H up
                lean = m.joint_q[f"ankle_{st}_pitch"] + m.foot_pitch[st]
                self._shank_lean = KEEP_OUT_H * math.tan(max(-0.7, min(0.7, lean)))
        # foot poses: planted (flat, or heel rising before toe-off) and swinging
        poses: dict[str, tuple[float, float, float, float, float]] = {}
        for s in "lr":
            f = self.feet[s]
            poses[s] = (f.x, f.y, self.b.ankle_height, f.yaw, 0.0)
        if swing_u is not None:
            if swing_u < 0.0:
                # the trailing foot, still down: heel rises about the toes
                poses[sw] = self._heel_rise_pose(sw, -swing_u * (T - Tds), Tds, poses[sw])
                self.lift[sw] = poses[sw]
            elif swing_u <= 1.0:
                if sw not in self.lift:
                    self.lift[sw] = poses[sw]
                poses[sw] = self._swing_pose(sw, swing_u)
            else:
                poses[sw] = self._swing_pose(sw, 1.0) if sw in self.lift else poses[sw]
        # trailing heel rise before the step boundary too (the next step's swing foot is this stance foot)
        if tel.phase == "walk" and swing_u is not None and swing_u > 0.0:
            poses[st] = self._heel_rise_pose(st, (T - tel.step_time) + DS_LIFT * Tds, Tds, poses[st])

        if tel.phase == "walk":
            return self._walk_targets(m, sp, poses, swing_u)
        # pelvis: upright, yaw between the feet, dipping in double support, placed so that the whole body's
        # centre of mass (of the planned pose, not the measured one) is where the pattern wants it
        yl, yr = poses["l"][3], poses["r"][3]
        pelvis_yaw = yr + 0.5 * wrap(yl - yr)
        lean = self.lean * min(1.0, self.speed / 1.0)
        R = rot_zy(pelvis_yaw, lean)
        pz = self._pelvis_height(sp, poses)
        off = self.com_offset or (0.0, 0.0)
        tx, ty = self.x_r
        if (self.tel.phase == "stand" and self.stopped_at is not None) or self._tidy:
            # standing after a stop, or shifting onto one foot to close a wide stance (TIDY_*): the planned centre of
            # mass leads the measured one back to the reference (STAND_FB_*); without it a drift the last step left
            # went on until the walker stepped, and fell
            c0, c1 = self._stand_correction(m)
            tx, ty = tx + c0, ty + c1
        px, py = tx - off[0], ty - off[1]
        q = self._pose(px, py, pz, R, poses)
        if self._kin is not None:
            for _ in range(2):
                cx, cy = self._planned_com(px, py, pz, pelvis_yaw, lean, q)
                px += tx - cx
                py += ty - cy
                q = self._pose(px, py, pz, R, poses)
        self._last_pelvis = (px, py, pz)
        if self._tidy:
            st = self.tel.stance
            self._tidy_low = q[f"knee_{st}"] > TIDY_KNEE_MAX or q[f"ankle_{st}_pitch"] > TIDY_ANKLE_MAX
        return q

    def _walk_targets(self, m: Measured, sp: StepPlan, poses, swing_u: float | None) -> dict[str, float]:
        """Walking: the body where it really is, the trunk upright through the stance hip, the centre of
        pressure of the stance sole set by the ankle (torque set point), the swing foot steered in the world."""
        tel = self.tel
        st, sw = tel.stance, other(tel.stance)
        yl, yr = poses["l"][3], poses["r"][3]
        pelvis_yaw = yr + 0.5 * wrap(yl - yr)
        lean = self.lean * min(1.0, self.speed / 1.0)
        R_d = rot_zy(pelvis_yaw, lean)
        pz = self._pelvis_height(sp, poses)
        pz = max(pz, min(self.z_pelvis, m.pelvis_pos[2] - PZ_FOLLOW))  # push, never pull (PZ_FOLLOW)
        # brisk and steady (FAST_LOAD_STEADY_S): fading in over a second
        kf = self._fast * min(1.0, max(0.0, self.steady_s - FAST_LOAD_STEADY_S))
        if kf > 0.0 and tel.step_time < FAST_LOAD_S and pz > m.pelvis_pos[2]:
            # brisk walking, the loading response (FAST_LOAD_S): the leg's push back up grows from nothing
            stiff = mix(1.0, min_jerk(tel.step_time / FAST_LOAD_S), kf)
            pz = m.pelvis_pos[2] + stiff * (pz - m.pelvis_pos[2])
        if tel.step_time < LOAD_GAP_S and self._fast < 1.0 and abs(self.cmd.yaw_rate_rps) < ADAPT_YAW_MAX:
            # slower and straight, a landing's jolt (LOAD_GAP): the leg lifts the pelvis only so far
            pz = min(pz, m.pelvis_pos[2] + LOAD_GAP * self.L / (1.0 - self._fast))
        px, py = m.pelvis_pos[0], m.pelvis_pos[1]
        q = self._pose(px, py, pz, R_d, poses)
        single = swing_u is not None and 0.0 <= swing_u <= 1.0
        if single:
            # swing leg against the measured pelvis: the foot goes where it was planned in the world
            R = m.pelvis_rot
            a = self._leg_angles(sw, poses[sw], m.pelvis_pos, R, transpose(R))
            q.update(zip(_LEG_JOINTS[sw], a, strict=True))
            if SWING_ROLL_FF > 0.0:
                jr = f"hip_{sw}_roll"
                prev = self._roll_prev
                if prev is not None and prev[0] == sw and 0.0 < m.t - prev[2] <= 2.0 * self._tick_s:
                    rate = (a[1] - prev[1]) / (m.t - prev[2])
                    q[jr] = a[1] + SWING_ROLL_FF * self.hip_tv * rate
                self._roll_prev = (sw, a[1], m.t)
            ps = self._push
            j = f"ankle_{sw}_pitch"
            q[j] = self._swing_ankle(a[4], swing_u, poses[sw][2], m, sw)
            if ps > 0.0 and swing_u < SWING_ANKLE_FAST_U and not m.contact[sw]:
                # pushing off, the foot off the floor: the ankle's servo damped less, so that it plantarflexes
                # at once (not while the toe still pushes on the floor: that threw small characters)
                tv = mix(self.ankle_kv / self.ankle_kp, SWING_ANKLE_TV, ps)
                self._ankle_torque(q, m, j, self.ankle_kp * (q[j] - m.joint_q[j] - tv * m.joint_qd[j]))
            self._stance_ankle(q, m, st)
        if swing_u is not None and swing_u < 0.0:
            if self._push > 0.0 and tel.step_time < SLAP_S and m.foot_pitch[st] < 0.0:
                # the new stance foot lands toes up: its forefoot comes down under the heel's load, not the servo's
                j = f"ankle_{st}_pitch"
                serv = self.ankle_kp * (q[j] - m.joint_q[j]) - self.ankle_kv * m.joint_qd[j]
                self._ankle_torque(q, m, j, max(serv, -SLAP_TAU * self.b.mass))
            # double support, the trailing foot still down: its ankle pushes off (plantarflexion torque)
            push_off = mix(PUSH_OFF, PUSH_OFF_SLOW, self._slow_push_share())
            if push_off > 0.0:
                ramp = min(1.0, tel.step_time / max(1e-3, DS_LIFT * sp.double_support_s))
                self._ankle_torque(
                    q, m, f"ankle_{sw}_pitch", -push_off * ramp * self.b.mass * G * PUSH_OFF_TOE
                )
        self._last_pelvis = (px, py, pz)
        return q

    def _stance_ankle(self, q: dict[str, float], m: Measured, st: str) -> None:
        """Stance ankle as a torque set point: the centre of pressure where the capture-point law wants it,
        with the body's weight on this sole."""
        f = self.feet[st]
        c, s_ = math.cos(f.yaw), math.sin(f.yaw)
        a3 = m.ankle_pos[st]
        dx, dy = self.zmp_now[0] - a3[0], self.zmp_now[1] - a3[1]
        cop_f, cop_l = c * dx + s_ * dy, -s_ * dx + c * dy
        wgt = self.b.mass * G
        side = 1.0 if st == "l" else -1.0
        tau_pitch = -wgt * cop_f  # dorsiflexion: pressure to the heel
        tip = m.foot_pitch[st] - TIPTOE_DEADBAND
        if tip > 0.0 and TIPTOE_K > 0.0:
            # the sole rolling onto its toes: the heel back down (TIPTOE_*)
            tau_pitch += TIPTOE_K * self._mgl * tip
        self._ankle_torque(q, m, f"ankle_{st}_pitch", tau_pitch)
        tau_roll = -side * wgt * cop_l  # eversion: pressure inwards
        r = m.foot_roll[st]
        if (
            FOOT_FLAT_K > 0.0
            and abs(r) > FOOT_FLAT_DEADBAND
            and abs(self.cmd.yaw_rate_rps) < FOOT_FLAT_YAW_MAX
        ):
            # the sole tipping onto an edge: the ankle turns it back flat (FOOT_FLAT_*)
            tau_roll -= side * FOOT_FLAT_K * self._mgl * (r - math.copysign(FOOT_FLAT_DEADBAND, r))
        self._ankle_torque(q, m, f"ankle_{st}_roll", tau_roll)

    def _ankle_torque(self, q: dict[str, float], m: Measured, joint: str, tau: float) -> None:
        """Servo target for an ankle joint that makes its position servo produce torque ``tau`` (N*m) now."""
        q[joint] = m.joint_q[joint] + (tau + self.ankle_kv * m.joint_qd[joint]) / self.ankle_kp

    def _swing_ankle(self, a_level: float, u: float, z_ankle: float, m: Measured, sw: str) -> float:
        """Swing ankle angle (qpos, dorsiflexion positive): from the sole kept level at lift-off towards the
        foot square to the shin through mid-swing, as people carry it, and level again for the landing (with
        the push-off, plantarflexed further early in the swing: SWING_PF); never so far that the toes or the
        heel come within SWING_SOLE_GAP of the ground. ``a_level`` is the angle that keeps the sole level,
        ``z_ankle`` the planned ankle height."""
        u0, u1, u2, u3 = SWING_ANKLE_U
        if u <= u0 or u >= u3:
            return a_level
        if u < u1:
            k = min_jerk((u - u0) / (u1 - u0))
        elif u <= u2:
            k = 1.0
        else:
            k = 1.0 - min_jerk((u - u2) / (u3 - u2))
        want = a_level + (SWING_NEUTRAL_RAD - a_level) * k
        ps = self._push
        if u < SWING_PF_U:
            want -= SWING_PF * ps * math.sin(math.pi * u / SWING_PF_U)
        th = min(SWING_PITCH_MAX, a_level - want)  # the foot's pitch in the world, toes down positive
        if th > 0.0 and self._push_calm_s < HURRIED_LEVEL_S:
            # a hurried step (or the next, HURRIED_LEVEL_S): the sole is carried level, its toes never down
            th = 0.0
        h = self.b.ankle_height
        toe = self.b.toe_ahead_of_ankle
        heel = self.b.heel_behind_ankle
        room = z_ankle - SWING_SOLE_GAP
        # with the push-off, the real foot too (it lags the plan)
        meas = th > 0.0 and ps > 0.0
        z_real, p_real = self._swing_foot_ahead(m, sw)  # every tick: its rates need the last tick's foot
        if meas:
            room = min(room, z_real)
        # the lowest point of the sole (toe edge when toes down, heel edge when toes up) stays above the gap
        lim = th
        for _ in range(2):
            if lim > 0.0 and h * math.cos(lim) + toe * math.sin(lim) > room:
                lim = max(0.0, math.asin(max(-1.0, min(1.0, (room - h * math.cos(lim)) / toe))))
            elif lim < 0.0 and h * math.cos(lim) - heel * math.sin(lim) > room:
                lim = min(0.0, -math.asin(max(-1.0, min(1.0, (room - h * math.cos(lim)) / heel))))
        a = a_level - lim
        if meas:
            # the ankle angle that puts the real foot at that limit and under SWING_PITCH_MAX, the shin where it is
            ank = m.joint_q[f"ankle_{sw}_pitch"]
            if lim != th:
                a = max(a, ank + p_real - lim)
            a = max(a, ank + p_real - SWING_PITCH_MAX)
        return a

    def _swing_foot_ahead(self, m: Measured, sw: str) -> tuple[float, float]:
        """The swing foot's ankle height and pitch (toes down positive) now, moved on by SWING_LOOK_S at their
        rates since the last tick (the pitch by the shin's rotation, foot pitch + ankle angle; the height only
        when it falls)."""
        ank = m.joint_q[f"ankle_{sw}_pitch"]
        z, p = m.ankle_pos[sw][2], m.foot_pitch[sw]
        prev = self._foot_prev.get(sw)
        self._foot_prev[sw] = (m.t, z, p, ank)
        if prev is not None and 0.0 < m.t - prev[0] <= 2.0 * self._tick_s:
            dtp = m.t - prev[0]
            shank_rate = ((p + ank) - (prev[2] + prev[3])) / dtp
            z = min(z, z + (z - prev[1]) / dtp * SWING_LOOK_S)
            p = p + max(0.0, shank_rate) * SWING_LOOK_S
        return z, p

    def _leg_angles(self, side: str, pose, p, R: Mat3, rt: Mat3) -> tuple[float, ...]:
        """The leg's six joint angles (leg IK order) that put its ankle at ``pose`` (x, y, z, yaw, pitch in
        the world) from a pelvis at ``p`` turned by ``R`` (``rt`` its transpose)."""
        x, y, z, yaw, pitch = pose
        hip = matvec(R, self._hip_vec[side])
        a_rel = matvec(rt, (x - p[0] - hip[0], y - p[1] - hip[1], z - p[2] - hip[2]))
        foot_rot = matmul(rt, rot_zy(yaw, pitch))
        return leg_ik_angles(a_rel, foot_rot, self.b.thigh.length, self.b.shank.length, side)

    def _pose(self, px: float, py: float, pz: float, R: Mat3, poses) -> dict[str, float]:
        """Joint angles: legs by the analytic IK of the feet relative to the pelvis; arms by forward kinematics,
        opposite to the legs."""
        q: dict[str, float] = {}
        rt = transpose(R)
        p = (px, py, pz)
        for s in "lr":
            q.update(zip(_LEG_JOINTS[s], self._leg_angles(s, poses[s], p, R, rt), strict=True))
        amp = self.arm_scale
        hl, hr = q["hip_l_pitch"], q["hip_r_pitch"]
        for (sp, sr, sy, el), swing in zip(_ARM_JOINTS, (0.5 * (hr - hl), 0.5 * (hl - hr)), strict=True):
            q[sp] = amp * ARM_GAIN * swing
            q[sr] = ARM_ROLL
            q[sy] = 0.0
            q[el] = ELBOW_BEND + max(0.0, amp * 0.6 * swing)
        return q

    def attach_model(self, model) -> None:
        """Give the controller the character's MjModel so it can place the planned pose's centre of mass."""
        import mujoco

        self._mj = mujoco
        self._kin_model = model
        self._kin = mujoco.MjData(model)
        self._kin_adr = {
            mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j): int(model.jnt_qposadr[j])
            for j in range(model.njnt)
        }
        self._kin_items = [(a, n) for n, a in self._kin_adr.items() if n != "root"]
        self._torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "torso")

    def _planned_com(self, px, py, pz, yaw, pitch, q) -> tuple[float, float]:
        d = self._kin
        qp = d.qpos
        qp[0], qp[1], qp[2] = px, py, pz
        # quaternion of rot_z(yaw) * rot_y(pitch)
        cz, sz, cy, sy = (
            math.cos(0.5 * yaw),
            math.sin(0.5 * yaw),
            math.cos(0.5 * pitch),
            math.sin(0.5 * pitch),
        )
        qp[3], qp[4], qp[5], qp[6] = cz * cy, -sz * sy, cz * sy, sz * cy
        for a, n in self._kin_items:
            qp[a] = q[n]
        self._mj.mj_kinematics(self._kin_model, d)
        self._mj.mj_comPos(self._kin_model, d)
        c = d.subtree_com[self._torso]
        return float(c[0]), float(c[1])

    def _toe_pivot(self, f: Foot, th: float) -> tuple[float, float, float, float, float]:
        """Ankle pose of a foot rotated by ``th`` (heel up) about its toe edge on the ground."""
        toe = self.b.toe_ahead_of_ankle
        h = self.b.ankle_height
        # ankle relative to the toe edge: (-toe, h) in the foot's sagittal plane; rotate by th (heel up)
        ax = -toe * math.cos(th) + h * math.sin(th)
        az = toe * math.sin(th) + h * math.cos(th)
        dx = toe + ax
        return (f.x + dx * math.cos(f.yaw), f.y + dx * math.sin(f.yaw), az, f.yaw, th)

    def _swing_pose(self, sw: str, u: float) -> tuple[float, float, float, float, float]:
        lx, ly, lz, lyaw, lpitch = self.lift[sw]
        if self._push > 0.0:
            # push-off: the swing starts from the foot rolled on its toe edge (lifted a little); the ankle gets
            # there as fast as its servo goes (SWING_ANKLE_TV)
            th_to = max(lpitch, TOE_OFF_PITCH * min(1.0, self.speed / 1.2))
            lx, ly, lz, lyaw, lpitch = self._toe_pivot(self.feet[sw], mix(lpitch, th_to, self._push))
            lz += TOE_OFF_LIFT * self._push
        tgt = self.swing_target or self.feet[sw]
        floor = max(mix(CLEARANCE_MIN_M[0], CLEARANCE_MIN_M[1], self._fast), CLEARANCE_MIN_L * self.L)
        c = max(self.clearance, floor)
        if self._fast > 0.0 and c > floor:
            # brisk walking: a step higher than FAST_CLEARANCE_MAX_L leg lengths is walked that high (never lower
            # than the brisk floor, CLEARANCE_MIN_M[1])
            c = mix(c, min(c, max(CLEARANCE_MIN_M[1], FAST_CLEARANCE_MAX_L * self.L)), self._fast)
        if self._manoeuvre_binds and c > floor:
            # manoeuvring: likewise at most MANOEUVRE_CLEARANCE_MAX_L leg lengths (or the default step height)
            c = mix(c, min(c, self._manoeuvre_cap), self._manoeuvre)
        keys = swing_keys((lx, ly), (tgt.x, tgt.y), lz, self.b.ankle_height, c)
        # forwards by 85 % of the swing, then straight down: the foot never scuffs the floor moving
        x, y = interpolate_xy(keys, min(1.0, u / SWING_FORWARD_END))
        uc = min(1.0, u) ** 0.7
        z = lz + (self.b.ankle_height - lz) * min_jerk(u) + c * 4.0 * uc * (1.0 - uc)
        if u >= 1.0:
            z -= 0.005  # reach for the ground if it is late
        k = min_jerk(min(1.0, u / 0.8))
        yaw = lyaw + wrap(tgt.yaw - lyaw) * k
        pitch = lpitch * max(0.0, 1.0 - u / 0.45)
        if KEEP_OUT and self._push_calm_s > 0.0:  # not in a hurried step (its tick's _push_calm_s is 0)
            x, y = self._keep_out(sw, x, y, yaw)
        return (x, y, z, yaw, pitch)

    def _keep_out(self, sw: str, x: float, y: float, yaw: float) -> tuple[float, float]:
        """The swing foot's place moved out sideways (towards its own side of the stance foot) until, seen from
        above, its sole keeps clear of the stance sole (SOLE_GAP) and of the stance shank (its radius plus
        KEEP_OUT_GAP, along its lean up to the swing foot's height): the feet pass each other, never through."""
        st = self.feet[other(sw)]
        c, s = math.cos(st.yaw), math.sin(st.yaw)
        dx, dy = x - st.x, y - st.y
        fx, fy = c * dx + s * dy, -s * dx + c * dy
        lean = self._shank_lean
        reach = self._keep_r + 2.0 * self._sole_box[4] + abs(lean)
        if fx * fx + fy * fy > reach * reach:
            return x, y
        side = 1.0 if sw == "l" else -1.0  # a left swing foot keeps to the left of a right stance foot
        rel = yaw - st.yaw
        cr, sr = math.cos(rel), math.sin(rel)
        heel, toe, hw = self.b.heel_behind_ankle, self.b.toe_ahead_of_ankle, 0.5 * self.b.foot_width
        need = self._keep_r
        pts = (0.0, 0.5 * lean, lean)

        def clear(ly: float) -> bool:
            if self._soles_overlap(fx, ly, rel):
                return False
            for p in pts:
                # a point of the stance shank (seen from above) in the swing sole's frame, its ankle at (fx, ly)
                px, py = p - fx, -ly
                qx, qy = cr * px + sr * py, -sr * px + cr * py
                ex = max(-heel - qx, 0.0, qx - toe)
                ey = max(abs(qy) - hw, 0.0)
                if ex * ex + ey * ey < need * need:
                    return False
            return True

        if clear(fy):
            return x, y
        lo = fy if side * fy > 0.0 else 0.0
        hi = lo + side * (need + hw + toe + abs(lean))
        for _ in range(12):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if clear(mid) else (mid, hi)
        fy = hi
        return st.x + c * fx - s * fy, st.y + s * fx + c * fy

    @property
    def tidy_pending(self) -> bool:
        """Standing after a stop, not yet tidied, with the feet TIDY_WIDTH_HW to TIDY_MAX_HW hip widths apart: a
        closing step is still to come (TIDY_*)."""
        if self.tel.phase != "stand" or self.stopped_at is None or self._tidied_at == self.stopped_at:
            return False
        return TIDY_WIDTH_HW < self._feet_spread()[1] / (2.0 * self.half_width) < TIDY_MAX_HW

    def _tidy_due(self, m: Measured) -> bool:
        """A closing step to come (``tidy_pending``), the body slower than TIDY_SPEED_MPS on both feet for
        TIDY_SETTLE_S and its capture point inside the feet: time for it (TIDY_*)."""
        if math.hypot(m.com_vel[0], m.com_vel[1]) >= TIDY_SPEED_MPS or not (
            m.contact["l"] and m.contact["r"]
        ):
            self._calm_since = m.t  # still moving, or rocking from foot to foot
            return False
        if not self.tidy_pending or m.t - max(self._calm_since, self.stopped_at) < TIDY_SETTLE_S:
            return False
        return self._inside_support(self._xi_measured(m)) > STAND_XI_INSIDE_M

    def _start_tidy(self, m: Measured, plan: StepPlan) -> None:
        """The closing step from a wide stance (TIDY_*): the weight shifts onto the foot nearer the centre of mass, or
        onto the rear foot of feet staggered by more than TIDY_STAGGER_M (_tidy_zmp), and the other foot steps in
        beside it (a stop's closing step)."""
        self._tidied_at = self.stopped_at
        self.closing_steps += 1
        fl, fr = self.feet["l"], self.feet["r"]
        keep_l = math.hypot(m.com[0] - fl.x, m.com[1] - fl.y) < math.hypot(m.com[0] - fr.x, m.com[1] - fr.y)
        l_ahead = self._feet_spread()[0]
        if abs(l_ahead) > TIDY_STAGGER_M:
            keep_l = l_ahead < 0.0
        self._begin_shift("l" if keep_l else "r", plan, closing=True)

    def _begin_shift(self, stance: str, plan: StepPlan, closing: bool) -> None:
        """From standing into the weight shift onto ``stance`` before the other foot's first step: the walk's
        (``closing`` False; SHIFT_S or START_SHIFT_S, a constant centre of pressure) or a stop's closing step (True, closing a wide
        stance: TIDY_SHIFT_S, _tidy_zmp)."""
        tel = self.tel
        tel.phase = "shift"
        tel.step_time = 0.0
        tel.stance = stance
        tel.plan = plan
        self.stopping = self._tidy = closing
        self.last_step_len = 0.0
        self.plan_steps = self._plan_footsteps(stance, plan)
        f0 = self.plan_steps[0]
        self._first_len = 0.0 if closing else self._advance_of(f0, stance)
        self._nominal_next = (f0.x, f0.y)
        self.swing_target = Foot(f0.x, f0.y, f0.yaw, f0.roll)
        xi_req = self._xi_start(plan)  # the capture point step 0 needs
        if closing:
            # the pattern's centre of mass on a path (_tidy_zmp) to TIDY_INSET_M short of that, towards the other foot
            st, o = self.feet[stance], self.feet[other(stance)]
            d = max(1e-6, math.hypot(o.x - st.x, o.y - st.y))
            end = (xi_req[0] + TIDY_INSET_M * (o.x - st.x) / d, xi_req[1] + TIDY_INSET_M * (o.y - st.y) / d)
            self._tidy_path = ((self.x_r[0], self.x_r[1]), self._clip_to_support(end))
            self._tidy_low = False
            self.shift_zmp = self._tidy_zmp(0.0)
            return
        # constant centre of pressure that brings the capture point there
        self._shift_s = START_SHIFT_S if self.speed > 0.0 else SHIFT_S
        e = math.exp(self.omega * self._shift_s)
        zs = [(xi_req[i] - self.xi_r[i] * e) / (1.0 - e) for i in (0, 1)]
        self.shift_zmp = self._clip_to_support((zs[0], zs[1]))

    def _tidy_zmp(self, t: float) -> tuple[float, float]:
        """The pattern's centre of pressure ``t`` into a wide stance's weight shift (TIDY_*): its centre of mass goes
        along ``_tidy_path`` on a minimum-jerk curve over TIDY_SHIFT_S, arriving at rest."""
        (a, b), w = self._tidy_path, self.omega
        T = TIDY_SHIFT_S
        u = min(1.0, max(0.0, t / T))
        s = min_jerk(u)  # the share of the way, and its first and second derivatives in time
        sd = 30.0 * u * u * (1.0 - u) ** 2 / T
        sdd = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (T * T)
        out = []
        for i in (0, 1):
            d = b[i] - a[i]
            c, cd, cdd = a[i] + d * s, d * sd, d * sdd
            # the pendulum's centre of pressure for that path, plus feedback on the pattern's own capture point
            out.append(c - cdd / (w * w) + TIDY_SHIFT_FB * (self.xi_r[i] - (c + cd / w)))
        return self._clip_to_support((out[0], out[1]))

    def _stand_drop(self) -> float:
        """How much lower the pelvis stands than ``z_pelvis`` on the planted feet (STAND_REACH): enough that each
        leg keeps the reach it has in the starting stance, with the pelvis STAND_FB_MAX_M off its centre."""
        stagger, width = self._feet_spread()
        reach, m0 = STAND_REACH * self.leg, STAND_FB_MAX_M
        # each ankle from its hip, horizontally (the pelvis between the feet, moved by the standing feedback)
        d = math.hypot(0.5 * stagger, max(0.0, 0.5 * width - self.half_width) + m0)
        if self._tidy and self.tel.phase == "shift":
            # shifting onto one foot to close a wide stance (TIDY_*): half way to the other leg's reach from over
            # that foot (the shift's end, TIDY_INSET_M short of it)
            d = 0.5 * (d + math.hypot(stagger, max(0.0, width - 2.0 * self.half_width - TIDY_INSET_M) + m0))
        if d <= m0:
            return 0.0  # the starting stance, or narrower
        return math.sqrt(reach * reach - m0 * m0) - math.sqrt(max(0.0, reach * reach - d * d))

    def _pelvis_height(self, sp: StepPlan, poses) -> float:
        """Pelvis height: highest at mid-stance, dipping smoothly into each double support by as much as the
        step's length needs for the legs to reach both feet."""
        tel = self.tel
        top = self.z_pelvis
        if tel.phase != "walk":
            # lowered from where the walk left it at STAND_DROP_RATE at most
            step = STAND_DROP_RATE * self._tick_s
            want = self._stand_drop()
            if self._tidy and self._tidy_low:
                want = min(want, self._drop_now - step)  # the kept leg bent as far as it may be: up again
            self._drop_now += max(-step, min(step, want - self._drop_now))
            return top - self._drop_now
        self._drop_now = 0.0
        # the step really being taken: the stance foot to where the swing foot is going (and the one just
        # taken, early in the step)
        st = self.feet[tel.stance]
        tg = self.swing_target or st
        step = math.hypot(tg.x - st.x, tg.y - st.y)
        if tel.step_time < 0.5 * sp.step_time_s:
            step = max(step, self.last_step_len)
        half = 0.5 * min(sp.step_length_m, step)
        reach = 0.97 * self.leg
        z_ds = self.b.ankle_height + math.sqrt(max(0.0, reach * reach - half * half)) + 0.01 * self.speed
        dip = mix(DIP_SCALE_WALK, DIP_SCALE, self._fast) * max(0.0, top - z_ds)
        # brisk walking: the dip's vertical acceleration (0.5 dip (2 pi / T)^2 at its top and bottom) stays bounded
        wp = 2.0 * math.pi / sp.step_time_s
        dip -= self._fast * max(0.0, dip - 2.0 * FAST_DIP_ACCEL * G / (wp * wp))
        ph = 2.0 * math.pi * tel.step_time / sp.step_time_s
        return top - dip * 0.5 * (1.0 + math.cos(ph))
