"""Gait and path figures of a simulated walk, and the run's summary."""

from __future__ import annotations

import csv
import math
from typing import Any

import numpy as np

from .anthropometry import DATA_DIR


def normative_curves() -> dict[str, np.ndarray]:
    """Schwartz 2008 mean sagittal curves: gait cycle % (51,), hip, knee, ankle (deg)."""
    with open(DATA_DIR / "normative_gait.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(ln for ln in f if not ln.startswith("#")))
    return {
        "pct": np.array([float(r["gait_cycle_pct"]) for r in rows]),
        "hip": np.array([float(r["hip_flexion_deg"]) for r in rows]),
        "knee": np.array([float(r["knee_flexion_deg"]) for r in rows]),
        "ankle": np.array([float(r["ankle_dorsiflexion_deg"]) for r in rows]),
    }


LIFT_MIN_S = 0.1  # a foot off the ground for less than this (a bounce at landing) has not taken a step


def debounce_contact(contact: np.ndarray, frame_dt: float) -> np.ndarray:
    """Foot contact flags (frames,) with short losses of contact filled in: a foot that bounces at touch-down
    is still in its stance phase (a gait event needs a real swing)."""
    c = contact.astype(bool).copy()
    gap = max(1, int(round(LIFT_MIN_S / frame_dt)))
    on = np.nonzero(c)[0]
    if len(on) < 2:
        return c
    jumps = np.nonzero(np.diff(on) > 1)[0]
    for j in jumps:
        a, b = on[j], on[j + 1]  # last frame on, next frame on
        if b - a - 1 < gap:
            c[a + 1 : b] = True
    return c


def flight_fraction(contact: np.ndarray) -> float:
    """Share of frames with neither foot on the ground (walking has none; running and bouncing do)."""
    c = contact.astype(bool)
    return float(np.mean(~c[:, 0] & ~c[:, 1])) if len(c) else 0.0


def _heel_strikes(contact: np.ndarray) -> np.ndarray:
    c = contact.astype(bool)
    return np.nonzero(c[1:] & ~c[:-1])[0] + 1


def gait_metrics(
    frame_time: np.ndarray,
    qpos: np.ndarray,
    foot_contact: np.ndarray,
    foot_pos: np.ndarray,
    joint_qadr: dict[str, int],
    skip_s: float = 3.0,
) -> dict[str, Any]:
    """Stance %, double support %, cadence, step length, peak swing knee flexion, foot slide per stance
    and the correlation of the hip/knee/ankle sagittal curves with the normative ones (left leg).
    Only the part after ``skip_s`` seconds (the start) and before the walker stops is used."""
    out: dict[str, Any] = {}
    keep = frame_time >= skip_s
    if keep.sum() < 30:
        return out
    ft = frame_time[keep]
    raw = foot_contact[keep]
    out["flight_pct"] = 100.0 * flight_fraction(raw)
    dt = float(np.median(np.diff(ft))) if len(ft) > 1 else 1.0 / 30.0
    fc = np.stack([debounce_contact(raw[:, 0], dt), debounce_contact(raw[:, 1], dt)], axis=1)
    q = qpos[keep]
    fp = foot_pos[keep]
    hs_l = _heel_strikes(fc[:, 0])
    hs_r = _heel_strikes(fc[:, 1])
    if len(hs_l) < 3:
        return out
    cycles = [(hs_l[i], hs_l[i + 1]) for i in range(len(hs_l) - 1)]
    cyc_t = np.array([ft[b] - ft[a] for a, b in cycles])
    ok = cyc_t < 2.5  # ignore pauses
    cycles = [c for c, k in zip(cycles, ok, strict=True) if k]
    if not cycles:
        return out
    stance = [fc[a:b, 0].mean() for a, b in cycles]
    double = [(fc[a:b, 0] & fc[a:b, 1]).mean() for a, b in cycles]
    cyc = np.array([ft[b] - ft[a] for a, b in cycles])
    out["stance_pct"] = float(100 * np.median(stance))
    out["double_support_pct"] = float(100 * np.median(double))
    out["cadence_spm"] = float(np.median(120.0 / cyc))
    # step length: distance between successive heel strikes of alternate feet
    ev = sorted([(i, 0) for i in hs_l] + [(i, 1) for i in hs_r])
    steps = []
    for (i0, s0), (i1, s1) in zip(ev, ev[1:], strict=False):
        if s0 != s1:
            steps.append(float(np.hypot(*(fp[i1, s1, :2] - fp[i0, s0, :2]))))
    out["step_length_m"] = float(np.median(steps)) if steps else None
    # foot slide: horizontal travel of the ankle while in contact, per stance phase
    slides = []
    for s in (0, 1):
        c = fc[:, s]
        start = None
        for i in range(len(c)):
            if c[i] and start is None:
                start = i
            if (not c[i] or i == len(c) - 1) and start is not None:
                end = i if not c[i] else i + 1
                if end - start >= 3:
                    seg = fp[start + 1 : end, s, :2]  # from the frame after touch-down
                    if len(seg) >= 2:
                        slides.append(float(np.sum(np.hypot(*np.diff(seg, axis=0).T))))
                start = None
    out["foot_slide_m_per_stance"] = float(np.median(slides)) if slides else None
    # sagittal curves, time-normalised per cycle, averaged
    norm = normative_curves()
    grid = norm["pct"] / 100.0
    curves = {"hip": [], "knee": [], "ankle": []}
    for a, b in cycles:
        u = (ft[a : b + 1] - ft[a]) / (ft[b] - ft[a])
        for key, jn in (("hip", "hip_l_pitch"), ("knee", "knee_l"), ("ankle", "ankle_l_pitch")):
            curves[key].append(np.interp(grid, u, np.degrees(q[a : b + 1, joint_qadr[jn]])))
    for key in curves:
        mean = np.mean(curves[key], axis=0)
        r = float(np.corrcoef(mean, norm[key])[0, 1])
        out[f"{key}_r"] = r
        if key == "knee":
            out["peak_swing_knee_flexion_deg"] = float(mean.max())
        out[f"{key}_curve_deg"] = [round(float(x), 2) for x in mean]
    return out


def summarize(sim, res) -> dict[str, Any]:
    """The summary JSON (CONTRACT.md) of a finished :class:`~walker_addon.core.simulation.Simulation`."""
    import mujoco

    m = sim.model
    com = res.com
    path = float(np.sum(np.hypot(*np.diff(com[:, :2], axis=0).T))) if len(com) > 1 else 0.0
    qadr = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j): int(m.jnt_qposadr[j]) for j in range(m.njnt)}
    gm = gait_metrics(res.frame_time, res.qpos, res.foot_contact, res.foot_pos, qadr)
    curves = {k: gm.pop(k) for k in list(gm) if k.endswith("_curve_deg")}
    # speed after the first steps, while walking: COM displacement over time between 3 s and the stop
    t = res.frame_time
    t_end = sim.reach_time if sim.reach_time is not None else t[-1]
    sel = (t >= 3.0) & (t <= t_end)
    speed = None
    heading_dev = None
    if sel.sum() > 30:
        d = com[sel][-1, :2] - com[sel][0, :2]
        speed = float(np.hypot(*d) / (t[sel][-1] - t[sel][0]))
        if sim.scenario.goal is None and np.hypot(*d) > 0.5:
            h0 = math.radians(sim.scenario.start.heading_deg)
            walked = math.atan2(d[1], d[0])
            heading_dev = abs(math.degrees((walked - h0 + math.pi) % (2 * math.pi) - math.pi))
    summary = {
        "status": sim.status,
        "message": sim.message,
        "reached_goal": sim.status == "reached",
        "time_to_goal_s": sim.reach_time if sim.status == "reached" else None,
        "fell": sim.status == "fell",
        "fall_time_s": sim.fall_time,
        "collided": bool(sim.collided),
        "min_clearance_m": _min_clearance(sim, res),
        "path_length_m": path,
        "sim_time_s": float(res.frame_time[-1]) if len(res.frame_time) else 0.0,
        "sim_steps": int(sim.step),
        "wall_time_s": float(sim.wall_time),
        "real_time_factor": float(sim.step * sim.dt / sim.wall_time) if sim.wall_time > 0 else None,
        "mean_speed_mps": speed,
        "heading_deviation_deg": heading_dev,
        "steps": int(sim.controller.steps_taken),
        "plan_length_m": float(np.sum(np.hypot(*np.diff(res.plan, axis=0).T))) if len(res.plan) > 1 else 0.0,
        "gait": gm,
        "gait_curves_deg": curves,
    }
    for k, v in list(summary.items()):
        if isinstance(v, float) and not math.isfinite(v):
            summary[k] = None
    return summary


def _min_clearance(sim, res) -> float | None:
    """Closest approach of any body geom to any obstacle geom over the recorded frames (metres)."""
    import mujoco

    m = sim.model
    if sim.obstacle_gids.size == 0:
        return None
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)  # the obstacles' (static) geom poses
    body_g = np.nonzero(m.geom_bodyid > 0)[0]
    # the walker's geom poses per frame from the walker-only model (the same geoms, in the same order)
    km = getattr(sim, "kin_model", m)
    kd = mujoco.MjData(km)
    kin_g = np.nonzero(km.geom_bodyid > 0)[0]
    best = math.inf
    fromto = np.zeros(6)
    # coarse filter per frame: obstacles whose bounding radius is near the COM (first the ones that can
    # pass it for any frame: within reach of the box around the whole COM path)
    ob = sim.obstacle_gids
    ob_xy = m.geom_pos[ob, :2]
    ob_r = m.geom_rbound[ob]
    stride = max(1, len(res.qpos) // 600)
    frames = range(0, len(res.qpos), stride)
    c_all = res.com[list(frames), :2]
    lo, hi = c_all.min(axis=0), c_all.max(axis=0)
    gap_box = np.hypot(*(np.maximum(np.maximum(lo - ob_xy, ob_xy - hi), 0.0)).T) - ob_r
    cand = np.nonzero(gap_box < 1.5 + 1e-9)[0]
    ob_c, ob_xy_c, ob_r_c = ob[cand], ob_xy[cand], ob_r[cand]
    for i in frames:
        c = res.com[i, :2]
        near = ob_c[np.hypot(*(ob_xy_c - c).T) - ob_r_c < 1.5]
        if near.size == 0:
            continue
        kd.qpos[:] = res.qpos[i]
        mujoco.mj_kinematics(km, kd)
        d.geom_xpos[body_g] = kd.geom_xpos[kin_g]
        d.geom_xmat[body_g] = kd.geom_xmat[kin_g]
        for og in near:
            for bg in body_g:
                dist = mujoco.mj_geomDistance(m, d, int(bg), int(og), 2.0, fromto)
                best = min(best, dist)
    if math.isfinite(best):
        return float(best)
    # never within the 1.5 m window: the closest approach of the centre of mass to an obstacle's bounding
    # circle, a lower bound on the true clearance
    gaps = [np.min(np.hypot(*(res.com[:, :2] - xy).T)) - r for xy, r in zip(ob_xy, ob_r, strict=True)]
    return float(min(gaps))
