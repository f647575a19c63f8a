"""Gait and path figures of a simulated walk, and the run's summary."""

from __future__ import annotations

import csv
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .anthropometry import DATA_DIR

if TYPE_CHECKING:
    from .scenario import Scenario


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


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """The runs of True in a (frames,) mask, as (first frame, one past the last)."""
    m = np.concatenate(([False], mask.astype(bool), [False]))
    edges = np.nonzero(m[1:] != m[:-1])[0]
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


FLAT_DEG = 5.0  # a sole within this of level is flat on the ground


def flat_foot_slide(
    stance: np.ndarray, contact: np.ndarray, foot_pos: np.ndarray, foot_quat: np.ndarray
) -> float | None:
    """Median over stance phases of how far the ankle gets from where it was when the sole first lay flat, while
    the sole is flat on the ground (m).

    The foot slide figure of :func:`gait_metrics` is the ankle's whole path in contact: it counts the heel rocker
    and the heel rise (the ankle swinging about the heel, then the toes) as well as sliding, and it grows with the
    frame rate wherever the foot trembles. Flat on the ground (touching it, the sole within FLAT_DEG of level) the
    ankle moves only as far as the foot slides or rocks: this is the skating an animator sees. The largest
    distance from the first flat frame does not grow with the frame rate.
    ``stance`` and ``contact`` (frames, 2) bool: the stance phases (debounced) and the raw contact flags;
    ``foot_pos`` (frames, 2, 3); ``foot_quat`` (frames, 2, 4) w, x, y, z."""
    n = len(stance)
    if contact.shape != (n, 2) or foot_pos.shape != (n, 2, 3) or foot_quat.shape != (n, 2, 4):
        raise ValueError(
            f"stance {stance.shape}, contact {contact.shape}, foot_pos {foot_pos.shape}, foot_quat "
            f"{foot_quat.shape}: expected ({n}, 2), ({n}, 2), ({n}, 2, 3), ({n}, 2, 4)"
        )
    x, y = foot_quat[..., 1], foot_quat[..., 2]
    z_up = 1.0 - 2.0 * (x * x + y * y)  # the vertical component of the sole's normal
    flat = contact.astype(bool) & (z_up >= math.cos(math.radians(FLAT_DEG)))
    slides = []
    for s in (0, 1):
        for i, j in _runs(stance[:, s]):
            f = np.nonzero(flat[i:j, s])[0] + i
            if len(f) >= 2:
                d = foot_pos[f, s, :2] - foot_pos[f[0], s, :2]
                slides.append(float(np.max(np.hypot(d[:, 0], d[:, 1]))))
    return float(np.median(slides)) if slides else None


def gait_metrics(
    frame_time: np.ndarray,
    qpos: np.ndarray,
    foot_contact: np.ndarray,
    foot_pos: np.ndarray,
    joint_qadr: dict[str, int],
    skip_s: float = 3.0,
    foot_quat: np.ndarray | None = None,
) -> dict[str, Any]:
    """Stance %, double support %, cadence, step length, peak swing knee flexion, foot slide per stance
    and the correlation of the hip/knee/ankle sagittal curves with the normative ones (left leg).
    With ``foot_quat`` (frames, 2, 4: the left and right feet's w, x, y, z), also the flat-foot slide
    (:func:`flat_foot_slide`). Only the part after ``skip_s`` seconds (the start) and before the walker stops is
    used."""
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
        for start, end in _runs(fc[:, s]):
            if end - start >= 3:
                seg = fp[start + 1 : end, s, :2]  # from the frame after touch-down
                if len(seg) >= 2:
                    slides.append(float(np.sum(np.hypot(*np.diff(seg, axis=0).T))))
    out["foot_slide_m_per_stance"] = float(np.median(slides)) if slides else None
    if foot_quat is not None:
        out["flat_foot_slide_m_per_stance"] = flat_foot_slide(fc, raw, fp, foot_quat[keep])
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


SPEED_SHORT = 0.9  # a walk without a goal that makes less than this share of the speed asked says so


def speed_note(summary: dict[str, Any], scenario: Scenario) -> str:
    """A clause for the outcome's message about the speed: when the walk was held to the character's fastest
    set point (the summary's ``max_speed_mps``) because the scenario's ``walker.speed_mps`` was faster, and, for
    a walk with no goal that did not fall, when it made less than SPEED_SHORT of that speed (brisk walking beyond
    what this character's gait reaches, docs/method.md; or pushes); empty otherwise."""
    asked_mps = scenario.walker.speed_mps
    v_max = float(summary.get("max_speed_mps") or 0.0)
    out = ""
    if 0.0 < v_max < asked_mps:
        out = (
            f"; speed set point held to {v_max:.2f} m/s, the fastest this character is asked for "
            f"(asked for {asked_mps:.2f})"
        )
    v = summary.get("mean_speed_mps")
    short = v is not None and asked_mps > 0.0 and v < SPEED_SHORT * asked_mps
    if scenario.goal is None and not summary.get("fell") and short:
        out += f"; it walked at {v:.2f} m/s, {v / asked_mps:.2f} of the speed asked"
    return out


def summarize(sim, res) -> dict[str, Any]:
    """The summary JSON (CONTRACT.md) of a finished :class:`~walker_addon.core.simulation.Simulation`."""
    import mujoco

    m = sim.model
    com = res.com
    path = float(np.sum(np.hypot(*np.diff(com[:, :2], axis=0).T))) if len(com) > 1 else 0.0
    qadr = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j): int(m.jnt_qposadr[j]) for j in range(m.njnt)}
    feet = [sim.foot_ids["l"], sim.foot_ids["r"]]
    gm = gait_metrics(
        res.frame_time, res.qpos, res.foot_contact, res.foot_pos, qadr, foot_quat=res.body_xquat[:, feet]
    )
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
        "max_speed_mps": float(sim.controller.max_speed_mps),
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


# --- clearance: exact distances between the walker's geoms and the obstacles -------------------------------
#
# mujoco.mj_geomDistance is not trustworthy on its own here: with MuJoCo 3.3.7 its native GJK (the path it
# takes for box-box and the cylinder pairs without a primitive collider) sometimes answers exactly 0.0, with
# meaningless points, for geoms decimetres apart, whatever distmax is (a sole box 0.1 m from a kerb, the
# walker standing square to it, is one such case; cf. google-deepmind/mujoco#3383, the same for convex
# meshes since 3.3.5); and the legacy path (nativeccd disabled) runs the pair's contact function with
# margin = distmax, which for box-box is far off at large margins. So every answer is checked against a
# certificate (its two points lie on the two geoms, and the geoms' support planes along the segment between
# them are as far apart as the answer says), and one that fails is replaced by a GJK of our own on the
# geoms' support functions. (On that path MuJoCo also leaves the points in its own type order: box-cylinder
# gives them cylinder first.)

_SPHERE, _CAPSULE, _CYLINDER, _BOX = 2, 3, 5, 6  # mujoco.mjtGeom (mujoco is imported lazily here)
_CONVEX = (_SPHERE, _CAPSULE, _CYLINDER, _BOX)  # the types whose support function and distance we know
_CERT_TOL = 1e-4  # m: how far MuJoCo's answer may sit above the certified lower bound (and off the geoms)
_GJK_TOL = 1e-7  # m: our GJK stops when its upper and lower bounds are this close
_GJK_ITERS = 100
_DISTMAX = 1e3  # m: the answer is always a witnessed distance, never the cutoff


def _point_dist(gtype: int, size: np.ndarray, pos: np.ndarray, mat: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Distance (m, 0 inside) from points ``p`` (..., 3) to a geom of a known convex type, or a lower bound
    (distance to its bounding sphere of radius ``size``) for any other type."""
    if gtype not in _CONVEX:
        return np.maximum(np.linalg.norm(p - pos, axis=-1) - size, 0.0)
    q = (p - pos) @ mat.reshape(3, 3)  # geom frame
    if gtype == _BOX:
        return np.linalg.norm(np.maximum(np.abs(q) - size, 0.0), axis=-1)
    if gtype == _SPHERE:
        return np.maximum(np.linalg.norm(q, axis=-1) - size[0], 0.0)
    if gtype == _CAPSULE:
        z = np.clip(q[..., 2], -size[1], size[1])
        return np.maximum(np.sqrt(q[..., 0] ** 2 + q[..., 1] ** 2 + (q[..., 2] - z) ** 2) - size[0], 0.0)
    radial = np.maximum(np.hypot(q[..., 0], q[..., 1]) - size[0], 0.0)  # cylinder
    return np.hypot(radial, np.maximum(np.abs(q[..., 2]) - size[1], 0.0))


def _support(gtype: int, size: np.ndarray, pos: np.ndarray, mat: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The point of a convex geom farthest along direction ``v`` (world)."""
    r = mat.reshape(3, 3)
    u = v @ r  # direction in the geom frame
    if gtype == _BOX:
        s = np.where(u >= 0.0, size, -size)
    elif gtype == _SPHERE:
        n = np.linalg.norm(u)
        s = u * (size[0] / n) if n > 0.0 else np.zeros(3)
    elif gtype == _CAPSULE:
        n = np.linalg.norm(u)
        s = u * (size[0] / n) if n > 0.0 else np.zeros(3)
        s[2] += size[1] if u[2] >= 0 else -size[1]
    else:  # cylinder
        n = math.hypot(u[0], u[1])
        s = np.array([u[0] * size[0] / n, u[1] * size[0] / n, 0.0]) if n > 0.0 else np.zeros(3)
        s[2] = size[1] if u[2] >= 0 else -size[1]
    return pos + r @ s


def _closest_on_simplex(w: list[np.ndarray]) -> tuple[np.ndarray, list[np.ndarray]]:
    """The point of the convex hull of 1-4 points nearest the origin, and the points of the face it lies on
    (brute force over the faces: each face's affine projection of the origin, kept if inside the face)."""
    n = len(w)
    best, best_face = w[0], [w[0]]
    best_n2 = float(w[0] @ w[0])
    for mask in range(1, 1 << n):
        face = [w[i] for i in range(n) if mask >> i & 1]
        if len(face) == 1:
            x = face[0]
            lam = np.ones(1)
        else:
            p0 = face[0]
            e = np.array([f - p0 for f in face[1:]])  # (k-1, 3)
            g = e @ e.T
            if abs(np.linalg.det(g)) < 1e-20 * max(1.0, float(np.trace(g))) ** len(e):
                continue  # degenerate face: its points are covered by its sub-faces
            mu = np.linalg.solve(g, -(e @ p0))
            lam = np.concatenate(([1.0 - mu.sum()], mu))
            if lam.min() < -1e-12:
                continue
            x = p0 + mu @ e
        n2 = float(x @ x)
        if n2 < best_n2:
            best, best_n2 = x, n2
            best_face = [f for f, lm in zip(face, lam, strict=True) if lm > 1e-12] or face[:1]
    return best, best_face


def _gjk_distance(sa, sb, x0: np.ndarray) -> float:
    """Distance between two convex sets given by their support functions ``sa``, ``sb`` (0 if they overlap):
    GJK on the Minkowski difference, from the direction ``x0``."""
    v = sa(x0) - sb(-x0)
    simplex = [v]
    for _ in range(_GJK_ITERS):
        vn = float(np.linalg.norm(v))
        if vn < 1e-12:
            return 0.0
        w = sa(-v) - sb(v)
        if vn - float(v @ w) / vn <= _GJK_TOL:  # the upper bound |v| within tolerance of the lower bound
            return vn
        if any(float(np.sum((w - s) ** 2)) < 1e-24 for s in simplex):
            return vn  # no progress
        v, simplex = _closest_on_simplex(simplex + [w])
        if len(simplex) == 4:
            return 0.0  # the origin is inside the tetrahedron
    return float(np.linalg.norm(v))


def _geom_distance(m, d, g1: int, g2: int) -> float:
    """Signed distance (m) between two geoms: MuJoCo's if certified, else our GJK's (0 when they overlap;
    MuJoCo's penetration depth, if it gives one, when our GJK confirms the overlap)."""
    import mujoco

    fromto = np.zeros(6)
    dist = float(mujoco.mj_geomDistance(m, d, g1, g2, _DISTMAX, fromto))
    t1, t2 = int(m.geom_type[g1]), int(m.geom_type[g2])
    if t1 not in _CONVEX or t2 not in _CONVEX:
        return dist  # no certificate for other shapes
    a = (t1, m.geom_size[g1], d.geom_xpos[g1], d.geom_xmat[g1])
    b = (t2, m.geom_size[g2], d.geom_xpos[g2], d.geom_xmat[g2])
    p1, p2 = fromto[:3], fromto[3:]
    if float(_point_dist(*a, p1)) > float(_point_dist(*a, p2)):
        p1, p2 = p2, p1  # MuJoCo puts the pair in its type order, and its GJK path leaves the points so
    seg = p2 - p1
    length = float(np.linalg.norm(seg))
    if dist > _CERT_TOL and abs(length - dist) < _CERT_TOL:
        n = seg / length
        gap = float(n @ _support(*b, -n) - n @ _support(*a, n))  # separation of the support planes along n
        if (
            gap >= dist - _CERT_TOL
            and float(_point_dist(*a, p1)) < _CERT_TOL
            and float(_point_dist(*b, p2)) < _CERT_TOL
        ):
            return dist
    x0 = d.geom_xpos[g1] - d.geom_xpos[g2]
    if not np.any(x0):
        x0 = np.array([1.0, 0.0, 0.0])
    own = _gjk_distance(lambda v: _support(*a, v), lambda v: _support(*b, v), x0)
    return min(dist, 0.0) if own == 0.0 else own


def _min_clearance(sim, res) -> float | None:
    """Closest approach (m) of any body geom of the walker to any obstacle geom over the recorded frames."""
    return min_clearance(sim.model, getattr(sim, "kin_model", sim.model), sim.obstacle_gids, res.qpos)


def min_clearance(model, kin_model, obstacle_gids, qpos: np.ndarray, max_frames: int = 600) -> float | None:
    """Closest approach (m) of any body geom of the walker to any obstacle geom over the frames ``qpos``
    (of ``kin_model``, the walker alone, whose geoms are ``model``'s body geoms in the same order; at most
    about ``max_frames`` of them, evenly spaced); negative if a geom went into an obstacle, None without
    obstacles.

    Exact, and cheap: branch and bound on lower bounds. Per frame, the walker lies in a ball around its
    geoms' centroid, and each of its geoms in its bounding sphere; the distance from a ball's centre to an
    obstacle's shape, less the ball's radius, bounds the distance from below (and, for all obstacles at
    once, the distance from an obstacle's bounding sphere to the box around the balls' centres, less the
    largest radius). Obstacles, then frames and geoms, are taken in order of their bound, and a
    geom-obstacle distance is computed only where the bound is below the closest approach found so far."""
    import mujoco

    m = model
    ob = np.asarray(obstacle_gids, dtype=np.int64)
    if ob.size == 0 or len(qpos) == 0:
        return None
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)  # the obstacles' (static) geom poses
    body_g = np.nonzero(m.geom_bodyid > 0)[0]
    # the walker's geom poses per frame from the walker-only model (the same geoms, in the same order)
    km = kin_model
    kd = mujoco.MjData(km)
    kin_g = np.nonzero(km.geom_bodyid > 0)[0]
    stride = max(1, len(qpos) // max_frames)
    frames = np.arange(0, len(qpos), stride)
    xpos = np.empty((len(frames), len(kin_g), 3))
    xmat = np.empty((len(frames), len(kin_g), 9))
    for k, i in enumerate(frames):
        kd.qpos[:] = qpos[i]
        mujoco.mj_kinematics(km, kd)
        xpos[k] = kd.geom_xpos[kin_g]
        xmat[k] = kd.geom_xmat[kin_g]
    rb = km.geom_rbound[kin_g]
    centre = xpos.mean(axis=1)  # (F, 3)
    radius = np.max(np.linalg.norm(xpos - centre[:, None], axis=2) + rb, axis=1)  # (F,)

    def shape(g: int):
        t = int(m.geom_type[g])
        size = m.geom_size[g] if t in _CONVEX else m.geom_rbound[g]
        return t, size, d.geom_xpos[g], d.geom_xmat[g]

    # a first bound per obstacle, for all at once: its bounding sphere against the box around the balls'
    # centres over the frames; then per frame, the walker's ball against its shape; then per geom
    lo, hi = centre.min(axis=0), centre.max(axis=0)
    ob_pos = d.geom_xpos[ob]
    coarse = np.linalg.norm(np.maximum(np.maximum(lo - ob_pos, ob_pos - hi), 0.0), axis=1)
    coarse -= m.geom_rbound[ob] + radius.max()
    best = math.inf
    for j in np.argsort(coarse, kind="stable"):
        if coarse[j] >= max(best, 0.0):  # (every overlap is looked at: the deepest counts)
            break
        og = int(ob[j])
        fs = np.nonzero(_point_dist(*shape(og), centre) - radius < max(best, 0.0))[0]
        lb = _point_dist(*shape(og), xpos[fs]) - rb  # (F', G): each geom's bounding sphere
        for flat in np.argsort(lb, axis=None, kind="stable"):
            if lb.flat[flat] >= max(best, 0.0):
                break
            k, gi = divmod(int(flat), lb.shape[1])
            bg = int(body_g[gi])
            d.geom_xpos[bg] = xpos[fs[k], gi]
            d.geom_xmat[bg] = xmat[fs[k], gi]
            best = min(best, _geom_distance(m, d, bg, og))
    return float(best)
