"""The simulation loop: planner -> gait -> IK -> balance -> servo targets -> mj_step, per control tick.

:class:`Simulation` can be advanced one output frame at a time (Blender's modal operator does that) or run
to the end (:func:`simulate`). A simulation is a value: the same scenario gives the same result.
"""

from __future__ import annotations

import json
import math
import operator
import time
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from .. import __version__
from .anthropometry import body_dimensions
from .character import BODIES, TIMESTEP, build_model, servo_gains, standing_qpos
from .controller import Command, Measured, WalkController, wrap
from .navigation import make_navigator, start_overlap
from .result import Result, model_to_bytes
from .scenario import Scenario

STILL_SPEED_MPS = 0.05  # standing still: the centre of mass slower than this
STILL_FOR_S = 0.5  # for this long
CONTROL_DECIMATION = 6  # physics steps per control tick (2 ms steps -> 83 Hz control)
NAV_DECIMATION = 2  # control ticks per navigator command
# the body's drift: its horizontal velocity smoothed per control tick with this share (a time constant of 0.4 s), so
# that a step's sideways sway averages out; a turn on the spot waits for it (planner.reactive.TIP_BODY_SPEED)
DRIFT_K = CONTROL_DECIMATION * TIMESTEP / 0.4
SEED_ARM_RAD = math.radians(3.0)  # seeds other than 0: arm joints start up to this far off their pose
SEED_DRIFT_MPS = 0.03  # and the body with this much horizontal velocity (standard deviation)
FALL_HEIGHT_FRACTION = 0.55  # torso below this share of its standing height = fallen
# Many obstacles: the physics runs on a working model holding only the obstacles the walker can reach
# before the next rebuild (see _WorkingSet); the result records the full scene, which replays bit for bit.
WORKING_SET_MIN_GEOMS = 48  # more obstacle geoms than this: use a working set
WORKING_SET_WINDOW_M = 5.0  # obstacles within the walker's reach + this of its root go into the working model
WORKING_SET_SLACK_M = 0.5  # root travel allowed within one control tick (6 steps): 0.5 m = 40 m/s


@dataclass
class _Push:
    body_id: int
    first: int
    last: int
    force: tuple[float, float, float]
    torque: tuple[float, float, float]


def _obstacle_geoms(m: mujoco.MjModel) -> list[int]:
    return [
        i
        for i in range(m.ngeom)
        if (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, i) or "").startswith("obstacle_")
    ]


def walker_reach(m: mujoco.MjModel, root_body: int) -> float:
    """An upper bound (m) on the distance from the root body's origin to any point of any geom of its
    subtree, over every joint configuration (hinges rotate about their anchors; triangle inequality)."""
    reach_body = np.zeros(m.nbody)  # bound on |point - parent origin| contributed down the chain
    for b in range(1, m.nbody):  # parents come before children
        if b == root_body:
            continue
        hop = float(np.linalg.norm(m.body_pos[b]))
        for j in range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b]):
            if m.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE:
                raise ValueError("walker_reach handles hinge joints below the root only")
            hop += 2.0 * float(np.linalg.norm(m.jnt_pos[j]))
        parent = m.body_parentid[b]
        reach_body[b] = (reach_body[parent] if parent != root_body else 0.0) + hop
    best = 0.0
    for g in range(m.ngeom):
        b = m.geom_bodyid[g]
        if b == 0:
            continue
        r = reach_body[b] + float(np.linalg.norm(m.geom_pos[g])) + float(m.geom_rbound[g] + m.geom_margin[g])
        best = max(best, r)
    return best


class _WorkingSet:
    """The obstacles the walker can touch soon, as a small working model for the physics.

    Every obstacle geom's ground footprint lies within its bounding circle (centre ``geom_pos`` xy, radius
    ``geom_rbound``); every walker geom lies within ``reach`` of the root body's origin whatever the joint
    angles. A working model built around root position c holds each obstacle one of whose circles comes
    within ``reach + window`` of c. While the root stays within ``window - slack`` of c (checked before
    every control tick; ``slack`` is the root travel allowed during one tick), every obstacle left out is
    more than ``slack`` beyond the walker's reach, so no contact with it can be missed. The working model
    is the full scene's model with fewer world geoms, in the same order; MuJoCo's contacts and their order
    (sorted by geom id within a body pair) are then the same, so the physics is bit for bit the full
    scene's (tests/core/test_dense.py checks this against a replay of the full model).
    """

    def __init__(self, walker, obstacles, full: mujoco.MjModel, root_body: int) -> None:
        self.walker = walker
        self.obstacles = tuple(obstacles)
        gids = _obstacle_geoms(full)
        owner = np.array(
            [int(mujoco.mj_id2name(full, mujoco.mjtObj.mjOBJ_GEOM, g).split("_")[1]) for g in gids]
        )
        self.owner = owner
        self.xy = full.geom_pos[gids, :2].copy()
        self.r = full.geom_rbound[gids] + full.geom_margin[gids] + full.geom_gap[gids]
        self.reach = walker_reach(full, root_body)
        self.window = WORKING_SET_WINDOW_M
        self.slack = WORKING_SET_SLACK_M
        self.centre = np.array([np.inf, np.inf])
        self.n_builds = 0
        self.included = np.zeros(0, dtype=np.int64)

    def valid(self, x: float, y: float) -> bool:
        return math.hypot(x - self.centre[0], y - self.centre[1]) <= self.window - self.slack

    def build(self, x: float, y: float) -> mujoco.MjModel:
        gap = np.hypot(self.xy[:, 0] - x, self.xy[:, 1] - y) - self.r
        keep = np.unique(self.owner[gap <= self.reach + self.window])
        self.included = keep
        self.centre = np.array([x, y])
        self.n_builds += 1
        return build_model(self.walker, tuple(self.obstacles[i] for i in keep.tolist()))


class Simulation:
    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        w = scenario.walker
        self.body = body_dimensions(w.height_m, w.mass_kg, w.sex)
        self.model = build_model(w, scenario.obstacles)  # the full scene: what the result records
        m = self.model
        ob_g = _obstacle_geoms(m)
        self.obstacle_gids = np.array(ob_g, dtype=np.int64)
        # the walker alone (the controller's kinematics), and the working set of obstacles, if worth it
        self.kin_model = build_model(w) if ob_g else m
        self.torso_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")
        self.working_set = (
            _WorkingSet(w, scenario.obstacles, m, self.torso_id)
            if len(ob_g) > WORKING_SET_MIN_GEOMS
            else None
        )
        self.dt = float(m.opt.timestep)
        heading = math.radians(scenario.start.heading_deg)
        q_start = standing_qpos(self.kin_model, self.body, scenario.start.position, heading)
        self._use_model(
            self.working_set.build(float(q_start[0]), float(q_start[1])) if self.working_set else m, None
        )
        d = self.data
        d.qpos[:] = q_start
        d.qvel[:] = 0.0
        mujoco.mj_forward(self.sim_model, d)

        self.ids = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n) for n in BODIES}
        self.foot_ids = {"l": self.ids["foot_l"], "r": self.ids["foot_r"]}
        self._contact_step = -1
        self._contact_cache = (False, False, False, False)
        self.act_qadr = np.array([m.jnt_qposadr[m.actuator_trnid[i, 0]] for i in range(m.nu)])
        self.act_index = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i): i for i in range(m.nu)}
        # the servo targets in ctrl order from the controller's joint-name dict, and their ranges
        self._act_targets = operator.itemgetter(
            *(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(m.nu))
        )
        self._act_lo = m.actuator_ctrlrange[:, 0].copy()
        self._act_hi = m.actuator_ctrlrange[:, 1].copy()

        ankle_xy = {s: (float(d.xpos[self.foot_ids[s], 0]), float(d.xpos[self.foot_ids[s], 1])) for s in "lr"}
        gains = servo_gains(self.body)
        g = gains["ankle"]
        self.controller = WalkController(self.body, w, heading, ankle_xy, g.kp, g.kv, gains["hip"].tv)
        self.ankle_joints = [f"ankle_{s}_{a}" for s in "lr" for a in ("pitch", "roll")]  # read per tick
        self.ankle_adr = {
            n: (int(m.jnt_qposadr[m.joint(n).id]), int(m.jnt_dofadr[m.joint(n).id]))
            for n in self.ankle_joints
        }
        self._ankle_qadr = np.array([self.ankle_adr[n][0] for n in self.ankle_joints])
        self._ankle_dofadr = np.array([self.ankle_adr[n][1] for n in self.ankle_joints])
        # start in the controller's own standing pose (knees as it holds them), soles on the floor
        self.step = 0
        self._ticks = 0
        self._nav_cmd = None
        self._cmd = Command()  # the controller's command, rebuilt with each route reading
        self._last_com = d.subtree_com[self.torso_id].tolist()
        self._com_vel = (0.0, 0.0, 0.0)
        self.controller.attach_model(self.kin_model)
        pelvis, q0 = self.controller.standing_pose(self._measure())
        d.qpos[0:3] = pelvis
        for name, i in self.act_index.items():
            d.qpos[self.act_qadr[i]] = q0[name]
        if scenario.seed != 0:
            # another seed, another start: the arms a little off their pose and the body already drifting a
            # few cm/s, so that runs with different seeds test the balance rather than repeat one motion
            rng = np.random.default_rng(scenario.seed)
            for name, i in self.act_index.items():
                if name.startswith(("shoulder", "elbow")):
                    d.qpos[self.act_qadr[i]] += rng.uniform(-SEED_ARM_RAD, SEED_ARM_RAD)
            d.qvel[0:2] = rng.normal(0.0, SEED_DRIFT_MPS, size=2)
        mujoco.mj_forward(self.sim_model, d)
        self.qpos0 = d.qpos.copy()
        self.qvel0 = d.qvel.copy()
        self.standing_height = float(d.xpos[self.torso_id, 2])
        self.navigator = make_navigator(
            scenario, self.body, self.controller.max_speed_mps, self.controller.start_mps
        )
        self.plan = self.navigator.plan_xy

        self.max_steps = int(round(scenario.max_time_s / self.dt))
        self.fps = scenario.fps
        n_frames = int(math.floor(scenario.max_time_s * self.fps + 1e-9)) + 1
        self.frame_steps = np.array(
            [int(round(i / self.fps / self.dt)) for i in range(n_frames)], dtype=np.int64
        )
        self._frame_steps = self.frame_steps.tolist()  # read every tick: as Python ints
        self.pushes = self._compile_pushes()

        self.step = 0
        self.ctrl_log = np.zeros((self.max_steps, m.nu))
        self.frames_qpos = [d.qpos.copy()]
        self.frames_qvel = [d.qvel.copy()]
        self.frames_contact = [self._foot_contacts()]
        self.frame_index = 0
        self.status: str | None = None
        self.message = ""
        self.fall_time: float | None = None
        self.reach_time: float | None = None
        self.collided = False
        self._still_since: float | None = None
        self.wall_time = 0.0
        self.done = False
        self._last_com = d.subtree_com[self.torso_id].tolist()
        self._com_vel = (0.0, 0.0, 0.0)
        self._drift = (0.0, 0.0)  # the body's velocity over the last half second or so (DRIFT_K)
        if self.navigator.unreachable:
            self._finish("unreachable", self.navigator.message)
        elif blocked := start_overlap(scenario, self.navigator.omap):  # the planner's map, if it built one
            self._finish("unreachable", blocked)

    # ------------------------------------------------------------------------------------------------
    def _use_model(self, sim_model: mujoco.MjModel, state: np.ndarray | None) -> None:
        """Simulate on ``sim_model`` from now on (the full model or a working model), with ``state``
        (mjSTATE_INTEGRATION of the previous one) if given."""
        m = sim_model
        self.sim_model = m
        self.data = mujoco.MjData(m)
        if state is not None:
            mujoco.mj_setState(m, self.data, state, mujoco.mjtState.mjSTATE_INTEGRATION)
        d = self.data
        # the arrays read every control tick, as views of this data's memory (each attribute access of
        # MjData builds a new array object)
        self._views = (d.xpos, d.xmat, d.subtree_com, d.subtree_angmom, d.qpos, d.qvel, d.ctrl)
        self.sole_gids = {s: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"sole_{s}") for s in "lr"}
        self.floor_gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        # the feet's other geoms (the ankles' joint spheres): on the floor they are the foot on the floor, not a fall
        # (a heavy character's hard landing sinks the sole into the soft contact as deep as the sphere's underside)
        feet = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"foot_{s}") for s in "lr"}
        self._foot_set = frozenset(
            g for g in range(m.ngeom) if int(m.geom_bodyid[g]) in feet and g not in self.sole_gids.values()
        )
        self._obstacle_set = frozenset(_obstacle_geoms(m))

    def _refresh_working_set(self) -> None:
        """Before a tick's steps: rebuild the working model if the root may leave its window this tick."""
        ws = self.working_set
        q = self.data.qpos
        x, y = float(q[0]), float(q[1])
        if ws.valid(x, y):
            return
        size = mujoco.mj_stateSize(self.sim_model, mujoco.mjtState.mjSTATE_INTEGRATION)
        state = np.empty(size)
        mujoco.mj_getState(self.sim_model, self.data, state, mujoco.mjtState.mjSTATE_INTEGRATION)
        self._use_model(ws.build(x, y), state)

    def _compile_pushes(self) -> list[_Push]:
        out = []
        k = CONTROL_DECIMATION
        for p in self.scenario.pushes:
            first = int(round(p.time_s / self.dt / k)) * k
            n = max(k, int(round(p.duration_s / self.dt / k)) * k)
            out.append(_Push(self.ids[p.body], first, first + n - 1, tuple(p.force_n), tuple(p.torque_nm)))
        return out

    def _scan_contacts(self) -> tuple[bool, bool, bool, bool]:
        """(left sole down, right sole down, a body part other than the soles on the floor, a body part on an
        obstacle) for the current state; cached per physics step (read several times per control tick)."""
        if self._contact_step == self.step:
            return self._contact_cache
        d = self.data
        n = d.ncon
        left = right = fell = hit = False
        if n:
            sl, sr, floor, obst = self.sole_gids["l"], self.sole_gids["r"], self.floor_gid, self._obstacle_set
            foot = self._foot_set
            for g1, g2 in d.contact.geom[:n].tolist():
                if g1 == sl or g2 == sl:
                    left = True
                elif g1 == sr or g2 == sr:
                    right = True
                elif (g1 == floor or g2 == floor) and not (g1 in foot or g2 in foot):
                    fell = True
                if obst and (g1 in obst or g2 in obst):
                    hit = True
        self._contact_step = self.step
        self._contact_cache = (left, right, fell, hit)
        return self._contact_cache

    def _foot_contacts(self) -> np.ndarray:
        c = self._scan_contacts()
        return np.array([c[0], c[1]])

    def _check_contacts(self) -> bool:
        """True if a body part other than the feet touches the floor (a fall); notes obstacle contact."""
        _, _, fell, hit = self._scan_contacts()
        if hit:
            self.collided = True
        return fell

    def _measure(self) -> Measured:
        xp, xm, scom, sam, qp, qv, _ = self._views
        tid = self.torso_id
        fl, fr = self.foot_ids["l"], self.foot_ids["r"]
        com = scom[tid].tolist()
        c0, c1, c2 = com
        tick = CONTROL_DECIMATION * self.dt
        l0, l1, l2 = self._last_com
        v0, v1, v2 = (c0 - l0) / tick, (c1 - l1) / tick, (c2 - l2) / tick
        self._last_com = com
        if self.step > 0:
            cv = self._com_vel
            self._com_vel = (0.5 * cv[0] + 0.5 * v0, 0.5 * cv[1] + 0.5 * v1, 0.5 * cv[2] + 0.5 * v2)
        else:
            self._com_vel = (v0 * 0.0, v1 * 0.0, v2 * 0.0)
        contact = self._scan_contacts()
        mujoco.mj_subtreeVel(self.sim_model, self.data)
        R = xm[tid].tolist()
        ml, mr = xm[fl].tolist(), xm[fr].tolist()
        names = self.ankle_joints
        return Measured(
            t=self.step * self.dt,
            pelvis_pos=tuple(xp[tid].tolist()),
            pelvis_rot=(tuple(R[0:3]), tuple(R[3:6]), tuple(R[6:9])),
            com=(c0, c1, c2),
            com_vel=self._com_vel,
            ankle_pos={"l": tuple(xp[fl].tolist()), "r": tuple(xp[fr].tolist())},
            foot_yaw={"l": math.atan2(ml[3], ml[0]), "r": math.atan2(mr[3], mr[0])},
            contact={"l": contact[0], "r": contact[1]},
            joint_q=dict(zip(names, qp[self._ankle_qadr].tolist(), strict=True)),
            joint_qd=dict(zip(names, qv[self._ankle_dofadr].tolist(), strict=True)),
            angmom=tuple(sam[tid].tolist()),
            foot_pitch={
                "l": math.atan2(-ml[6], math.hypot(ml[0], ml[3])),
                "r": math.atan2(-mr[6], math.hypot(mr[0], mr[3])),
            },
            foot_roll={
                "l": math.asin(max(-1.0, min(1.0, ml[7]))),
                "r": math.asin(max(-1.0, min(1.0, mr[7]))),
            },
        )

    # ------------------------------------------------------------------------------------------------
    @property
    def progress(self) -> float:
        if self.done:
            return 1.0
        return min(1.0, self.step / max(1, self.max_steps))

    def _tick(self) -> None:
        m, d = self.sim_model, self.data
        k = min(CONTROL_DECIMATION, self.max_steps - self.step)
        meas = self._measure()
        heading = math.atan2(meas.pelvis_rot[1][0], meas.pelvis_rot[0][0])
        vx, vy = meas.com_vel[0], meas.com_vel[1]
        dx, dy = self._drift
        dx, dy = dx + DRIFT_K * (vx - dx), dy + DRIFT_K * (vy - dy)
        self._drift = (dx, dy)
        if self._nav_cmd is None or self._ticks % NAV_DECIMATION == 0:
            # the route is re-read at half the control rate (~40 Hz: far quicker than the gait can follow)
            ch, sh = math.cos(heading), math.sin(heading)
            nav = self._nav_cmd = self.navigator.command(
                meas.t, meas.com[0], meas.com[1], heading, self.controller.speed,
                # along the heading as it is; sideways as it drifts (the sway of stepping in place averages out)
                body_speed=max(abs(vx * ch + vy * sh), abs(dy * ch - dx * sh)),
            )  # fmt: skip
            self._cmd = Command(
                speed_mps=nav.speed_mps,
                yaw_rate_rps=nav.yaw_rate_rps,
                # no route or the goal reached, but not while stepping in place before a turn on the spot
                stop=nav.done
                or (nav.speed_mps <= 0.0 and abs(nav.yaw_rate_rps) < 1e-3 and nav.mode != "settle"),
                end_heading=None if nav.turn_rad is None else heading + nav.turn_rad,
            )
        self._ticks += 1
        if self._nav_cmd.done and self.reach_time is None:
            self.reach_time = meas.t
        cmd = self._cmd
        q = self.controller.update(meas, cmd, CONTROL_DECIMATION * self.dt)
        ctrl = self._views[6]
        ctrl[:] = self._act_targets(q)
        np.minimum(np.maximum(ctrl, self._act_lo, out=ctrl), self._act_hi, out=ctrl)  # the servos' ranges
        if self.pushes:
            d.xfrc_applied[:] = 0.0
            for p in self.pushes:
                if p.first <= self.step <= p.last:
                    d.xfrc_applied[p.body_id, :3] += p.force
                    d.xfrc_applied[p.body_id, 3:] += p.torque
        self.ctrl_log[self.step : self.step + k] = ctrl
        if self.working_set is not None:
            self._refresh_working_set()  # carries ctrl and the applied forces over
            m, d = self.sim_model, self.data
        # never step past a frame boundary within a tick: frames are recorded exactly (above ~83 fps a tick
        # holds several of them)
        fs, n_frames = self._frame_steps, len(self._frame_steps)
        while k > 0:
            nxt = fs[self.frame_index + 1] if self.frame_index + 1 < n_frames else None
            k1 = int(nxt - self.step) if nxt is not None and self.step < nxt < self.step + k else k
            mujoco.mj_step(m, d, nstep=k1)
            self.step += k1
            self._record_frames()
            k -= k1

    def _record_frames(self) -> None:
        qpos, qvel = self._views[4], self._views[5]
        while (
            self.frame_index + 1 < len(self._frame_steps)
            and self._frame_steps[self.frame_index + 1] == self.step
        ):
            self.frame_index += 1
            self.frames_qpos.append(qpos.copy())
            self.frames_qvel.append(qvel.copy())
            self.frames_contact.append(self._foot_contacts())

    def _check_outcome(self) -> None:
        z = float(self._views[4][2])
        if z < FALL_HEIGHT_FRACTION * self.standing_height or self._check_contacts():
            self.fall_time = self.step * self.dt
            self._finish("fell", f"fell at t = {self.fall_time:.2f} s")
            return
        t = self.step * self.dt
        still = (
            self.controller.tel.phase == "stand"
            and not self.controller.tidy_pending
            and math.hypot(self._com_vel[0], self._com_vel[1]) < STILL_SPEED_MPS
        )
        if not still:
            self._still_since = None
        elif self._still_since is None:
            self._still_since = t
        if (
            self.reach_time is not None
            and self._still_since is not None
            and t - self._still_since >= STILL_FOR_S
        ):
            self._finish("reached", f"reached the goal at t = {self.reach_time:.2f} s and stopped")
            return
        if self.step >= self.max_steps:
            if self.scenario.goal is None:
                msg = f"walked for {self.scenario.max_time_s:g} s (no goal given)"
                stopped = getattr(self.navigator, "stopped_at", None)
                if stopped is not None:
                    msg += f"; stopped in front of an obstacle in the way at t = {stopped:.2f} s"
                self._finish("timeout", msg)
            elif self.reach_time is not None:
                self._finish("reached", f"reached the goal at t = {self.reach_time:.2f} s")
            else:
                self._finish("timeout", f"did not reach the goal within {self.scenario.max_time_s:g} s")

    def _finish(self, status: str, message: str) -> None:
        self.status = status
        self.message = message
        self.done = True

    def step_frame(self) -> bool:
        """Advance the simulation by one output frame; returns True when it has finished."""
        if self.done:
            return True
        t0 = time.perf_counter()
        target = self.frame_index + 1
        while not self.done and self.frame_index < target and self.step < self.max_steps:
            self._tick()
            self._check_outcome()
        if self.step >= self.max_steps and not self.done:
            self._check_outcome()
        self.wall_time += time.perf_counter() - t0
        return self.done

    def run(
        self, progress: Callable[[float], None] | None = None, should_cancel: Callable[[], bool] | None = None
    ) -> Result | None:
        last = -1.0
        while not self.step_frame():
            if should_cancel is not None and should_cancel():
                return None
            if progress is not None and self.progress - last >= 0.005:
                last = self.progress
                progress(last)
        if progress is not None:
            progress(1.0)
        return self.result()

    def body_xpos_xquat(self) -> tuple[np.ndarray, np.ndarray]:
        return self.data.xpos.copy(), self.data.xquat.copy()

    # ------------------------------------------------------------------------------------------------
    def result(self) -> Result:
        from .metrics import summarize

        m = self.model
        n = self.frame_index + 1
        qpos = np.array(self.frames_qpos[:n])
        qvel = np.array(self.frames_qvel[:n])
        # body poses and centre of mass per frame, from the recorded states (exact, not one step stale; the
        # walker-only model gives the same body poses without the obstacles' geoms)
        km = self.kin_model
        kd = mujoco.MjData(km)
        xpos = np.zeros((n, m.nbody, 3))
        xquat = np.zeros((n, m.nbody, 4))
        com = np.zeros((n, 3))
        for i in range(n):
            kd.qpos[:] = qpos[i]
            mujoco.mj_kinematics(km, kd)
            mujoco.mj_comPos(km, kd)
            xpos[i] = kd.xpos
            xquat[i] = kd.xquat
            com[i] = kd.subtree_com[self.torso_id]
        feet = xpos[:, [self.foot_ids["l"], self.foot_ids["r"]], :]
        pushes = np.array(
            [[p.body_id, p.first, p.last, *p.force, *p.torque] for p in self.pushes if p.first < self.step],
            dtype=float,
        ).reshape(-1, 9)
        for row in pushes:
            row[2] = min(row[2], self.step - 1)
        sc = self.scenario
        meta = {
            "scenario": sc.to_dict(),
            "product_version": __version__,
            "mujoco_version": mujoco.__version__,
            "timestep": self.dt,
            "control_rate_hz": 1.0 / (CONTROL_DECIMATION * self.dt),
            "fps": sc.fps,
            "joint_names": [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(m.njnt)],
            "actuator_names": [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(m.nu)],
            "body_names": [
                mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, i) or "world" for i in range(m.nbody)
            ],
            "plan_clearance_m": getattr(self.navigator, "clearance", None),
            "walker_half_width_m": getattr(self.navigator, "half_width", None),
        }
        frame_step = self.frame_steps[:n].copy()
        res = Result(
            model_mjb=model_to_bytes(m),
            qpos0=self.qpos0.copy(),
            qvel0=self.qvel0.copy(),
            ctrl=self.ctrl_log[: self.step].copy(),
            pushes=pushes,
            frame_time=frame_step * self.dt,
            frame_step=frame_step,
            qpos=qpos,
            qvel=qvel,
            body_xpos=xpos,
            body_xquat=xquat,
            foot_contact=np.array(self.frames_contact[:n], dtype=bool),
            foot_pos=feet,
            com=com,
            plan=np.asarray(self.plan, dtype=float).reshape(-1, 2),
            meta=meta,
        )
        res.summary = summarize(self, res)
        json.dumps(res.summary)  # must be plain JSON
        return res


def simulate(
    scenario: Scenario,
    progress: Callable[[float], None] | None = None,
    should_cancel: Callable[[], bool] | None = None,
) -> Result | None:
    """Run a scenario to its outcome. Returns None only if ``should_cancel`` asked to stop."""
    return Simulation(scenario).run(progress, should_cancel)


__all__ = ["Simulation", "simulate", "wrap", "CONTROL_DECIMATION"]
