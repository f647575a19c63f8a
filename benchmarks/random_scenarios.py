"""Random scenarios through the full simulation: every field of the scenario drawn over its allowed range.

    uv run python -m benchmarks.random_scenarios [--n 100] [--first 0] [--seconds 20] [--jobs 2]
        [--push-force 80] [--push-duration 0.25] [--dense]

Scenario i is drawn from its own seeded generator (:func:`random_scenario`), so any line of the output can be
walked again alone (``--first i --n 1``). Each draws a character over the whole range (height, mass, sex, speed,
and for half of them the style settings at any allowed value), a start anywhere at any heading, a goal at
0.3-12 m (none for 30 %; waypoints for 30 % of the rest), up to 6 obstacles (boxes, cylinders, polygons) and for
40 % up to 3 pushes on any body (each force component up to ``--push-force`` N, for up to ``--push-duration`` s).
With ``--dense`` each is instead a goal 6-14 m away past 4-10 obstacles near the way (:func:`dense_scenario`).

Checked for every walk (:func:`check_scenario`), and reported as a problem: an exception; a MuJoCo warning; a
result whose arrays disagree in length or hold NaN; a replay of the result that is not bit for bit the
recording; a result that does not survive its file (save, load). Printed per walk: the outcome, and the
problems. At the end: the outcomes, the falls with and without pushes, the goal-less walks that walked into an
obstacle (a walk with no goal walks straight ahead, by the contract), and the problems. The exit status is 1
if there was any problem.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import os
import random
import sys
import tempfile
import traceback
from collections import Counter
from typing import Any

PUSH_BODIES = (
    "torso", "head", "upper_arm_l", "forearm_l", "thigh_l", "shank_l", "foot_l",
    "upper_arm_r", "forearm_r", "thigh_r", "shank_r", "foot_r",
)  # fmt: skip


def _r2(x: float) -> float:
    return round(x, 2)


def _obstacle(r: random.Random, sx: float, sy: float) -> dict[str, Any]:
    cx, cy = sx + r.uniform(-8, 8), sy + r.uniform(-8, 8)
    kind = r.choice(("box", "cylinder", "polygon"))
    h = _r2(r.uniform(0.05, 2.0))
    if kind == "box":
        size = [_r2(r.uniform(0.1, 3)), _r2(r.uniform(0.1, 3)), h]
        return {
            "shape": "box",
            "center": [_r2(cx), _r2(cy)],
            "size": size,
            "yaw_deg": round(r.uniform(-90, 90), 1),
        }
    if kind == "cylinder":
        return {
            "shape": "cylinder",
            "center": [_r2(cx), _r2(cy)],
            "radius": _r2(r.uniform(0.05, 1.5)),
            "height": h,
        }
    n, rad = r.randint(3, 7), r.uniform(0.3, 1.5)
    pts = []
    for j in range(n):
        a, k = 2 * math.pi * j / n, rad * r.uniform(0.5, 1.0)
        pts.append([round(cx + k * math.cos(a), 3), round(cy + k * math.sin(a), 3)])
    return {"shape": "polygon", "points": pts, "height": h}


def random_walker(
    r: random.Random, mass_kg: tuple[float, float] = (40.0, 120.0), speeds: tuple[float, float] = (0.6, 1.6)
) -> dict[str, Any]:
    """A character drawn from ``r``: height 1.4-2.1 m, mass and speed over the ranges given, either sex."""
    return {
        "height_m": round(r.uniform(1.4, 2.1), 3),
        "mass_kg": round(r.uniform(*mass_kg), 1),
        "sex": r.choice(("male", "female")),
        "speed_mps": _r2(r.uniform(*speeds)),
    }


def random_style(r: random.Random) -> dict[str, Any]:
    """Every style setting drawn from ``r`` over its allowed range."""
    return {
        "step_length_scale": _r2(r.uniform(0.7, 1.3)),
        "step_height_m": round(r.uniform(0.03, 0.2), 3),
        "arm_swing_scale": _r2(r.uniform(0, 2)),
        "torso_lean_deg": round(r.uniform(-5, 15), 1),
    }


def random_scenario(i: int, seconds: float = 20.0, push_force_n: float = 80.0, push_s: float = 0.25) -> dict:
    """Scenario document number ``i`` (always the same for the same arguments)."""
    r = random.Random(1000 + i)
    w = random_walker(r)
    if r.random() < 0.5:
        w.update(random_style(r))
    doc: dict[str, Any] = {
        "version": 1,
        "walker": w,
        "seed": r.randrange(0, 2**31 - 1) if r.random() < 0.7 else 0,
        "max_time_s": seconds,
        "fps": r.choice((1, 24, 25, 30, 60, 83, 120, 240)),
    }
    sx, sy = _r2(r.uniform(-5, 5)), _r2(r.uniform(-5, 5))
    doc["start"] = {"position": [sx, sy], "heading_deg": round(r.uniform(-180, 180), 1)}
    if r.random() < 0.7:
        d, a = r.uniform(0.3, 12), r.uniform(-math.pi, math.pi)
        doc["goal"] = {
            "position": [_r2(sx + d * math.cos(a)), _r2(sy + d * math.sin(a))],
            "tolerance_m": _r2(r.uniform(0.2, 1.0)),
        }
        if r.random() < 0.3:
            doc["waypoints"] = [
                [_r2(sx + r.uniform(-4, 4)), _r2(sy + r.uniform(-4, 4))] for _ in range(r.randint(1, 3))
            ]
    obstacles = [_obstacle(r, sx, sy) for _ in range(r.choice((0, 0, 1, 3, 6)))]
    if obstacles:
        doc["obstacles"] = obstacles
    if r.random() < 0.4:
        doc["pushes"] = [
            {
                "time_s": _r2(r.uniform(0, seconds)),
                "body": r.choice(PUSH_BODIES),
                "force_n": [round(r.uniform(-push_force_n, push_force_n), 1) for _ in range(3)],
                "torque_nm": [round(r.uniform(-20, 20), 1) for _ in range(3)]
                if r.random() < 0.3
                else [0, 0, 0],
                "duration_s": _r2(r.uniform(0.01, push_s)),
            }
            for _ in range(r.randint(1, 3))
        ]
    return doc


def dense_scenario(i: int, seconds: float = 45.0) -> dict:
    """Dense scenario number ``i`` (``--dense``): a character (1.4-2.1 m, 45-110 kg, 0.6-1.5 m/s, the default style)
    sent to a goal 6-14 m away past 4-10 random obstacles placed near the straight line to it (for 40 % through a
    waypoint beside the way); no pushes."""
    r = random.Random(3000 + i)
    w = random_walker(r, (45.0, 110.0), (0.6, 1.5))
    d, a = r.uniform(6, 14), r.uniform(-math.pi, math.pi)
    gx, gy = d * math.cos(a), d * math.sin(a)
    obstacles = []
    for _ in range(r.randint(4, 10)):
        f = r.uniform(0.2, 0.8)
        ox, oy = f * gx + r.uniform(-1.5, 1.5), f * gy + r.uniform(-1.5, 1.5)
        o = _obstacle(r, ox, oy)
        if "center" in o:
            o["center"] = [_r2(ox), _r2(oy)]
        else:  # the polygon moved so that its vertices' mean is there
            cx = sum(q[0] for q in o["points"]) / len(o["points"])
            cy = sum(q[1] for q in o["points"]) / len(o["points"])
            o["points"] = [[round(q[0] - cx + ox, 3), round(q[1] - cy + oy, 3)] for q in o["points"]]
        obstacles.append(o)
    doc: dict[str, Any] = {
        "version": 1,
        "walker": w,
        "seed": r.randrange(1, 10**6),
        "max_time_s": seconds,
        "start": {"position": [0, 0], "heading_deg": round(r.uniform(-180, 180), 1)},
        "goal": {"position": [_r2(gx), _r2(gy)], "tolerance_m": _r2(r.uniform(0.3, 0.8))},
        "obstacles": obstacles,
    }
    if r.random() < 0.4:
        doc["waypoints"] = [[_r2(gx * 0.5 + r.uniform(-3, 3)), _r2(gy * 0.5 + r.uniform(-3, 3))]]
    return doc


def result_problems(sim, res) -> list[str]:
    """What is wrong with the finished :class:`~walker_addon.core.simulation.Simulation` ``sim`` and its result
    ``res``: MuJoCo warnings, arrays that disagree in length or hold NaN, a replay that is not bit for bit the
    recording, a file that does not load back the same (empty: nothing)."""
    import mujoco
    import numpy as np

    from walker_addon.core.result import load_result, replay

    problems = []
    warn = {
        mujoco.mjtWarning(j).name: int(sim.data.warning[j].number)
        for j in range(int(mujoco.mjtWarning.mjNWARNING))
    }
    warn = {k: n for k, n in warn.items() if n}
    if warn:
        problems.append(f"MuJoCo warnings {warn}")
    n = len(res.frame_step)
    keys = ("qpos", "qvel", "body_xpos", "body_xquat", "foot_contact", "foot_pos", "com", "frame_time")
    for key in keys:
        if len(getattr(res, key)) != n:
            problems.append(f"{key} has {len(getattr(res, key))} frames, frame_step {n}")
    if not (np.all(np.isfinite(res.qpos)) and np.all(np.isfinite(res.ctrl))):
        problems.append("NaN or infinity in qpos or ctrl")
    rep = replay(res)
    if not rep.identical:
        problems.append(f"replay differs from frame {rep.first_mismatch_frame} ({rep.max_abs_diff:.3g})")
    with tempfile.TemporaryDirectory() as td:
        back = load_result(res.save(os.path.join(td, "result.npz")))
        if not (np.array_equal(back.qpos, res.qpos) and np.array_equal(back.ctrl, res.ctrl)):
            problems.append("the result file does not load back the same")
    return problems


def check_scenario(doc: dict) -> dict[str, Any]:
    """Walk ``doc`` and check its result: ``{"status", "message", "problems": [...], "pushed", "goal",
    "collided"}`` (``pushed``: the scenario has pushes, and for a fall one began before it); an invalid scenario
    gives status "invalid" (the generator never makes one)."""
    from walker_addon.core.scenario import ScenarioError, parse_scenario
    from walker_addon.core.simulation import Simulation

    out: dict[str, Any] = {"pushed": bool(doc.get("pushes")), "goal": "goal" in doc, "problems": []}
    try:
        sc = parse_scenario(doc)
    except ScenarioError as e:
        return {**out, "status": "invalid", "message": str(e), "collided": False}
    try:
        sim = Simulation(sc)
        res = sim.run()
        s = res.summary
        out.update(status=s["status"], message=s["message"], collided=bool(s["collided"]))
        if s["fell"]:  # pushed before the fall, that is
            out["pushed"] = any(p["time_s"] <= s["fall_time_s"] for p in doc.get("pushes", ()))
        out["problems"] = result_problems(sim, res)
    except Exception:  # reported, not raised: the survey goes on
        out.update(status="crash", message="", collided=False)
        out["problems"] = ["exception: " + traceback.format_exc(limit=3).strip().splitlines()[-1]]
    return out


def _run(args: tuple[int, float, float, float, bool]) -> tuple[int, dict]:
    i, seconds, force, dur, dense = args
    return i, check_scenario(dense_scenario(i, seconds) if dense else random_scenario(i, seconds, force, dur))


def survey(description: str, run, n: int) -> list:
    """The surveys' command line (``--n``, default ``n``; ``--first``; ``--jobs``): ``run(i)`` for each draw ``i``,
    in worker processes, its results in order."""
    ap = argparse.ArgumentParser(description=description.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=n, help="how many draws")
    ap.add_argument("--first", type=int, default=0, help="number of the first")
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    with mp.Pool(a.jobs) as pool:
        return pool.map(run, range(a.first, a.first + a.n), chunksize=1)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=100, help="how many scenarios")
    ap.add_argument("--first", type=int, default=0, help="number of the first")
    ap.add_argument("--seconds", type=float, default=20.0, help="max_time_s of each")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--push-force", type=float, default=80.0, help="largest push force component (N)")
    ap.add_argument("--push-duration", type=float, default=0.25, help="longest push (s)")
    ap.add_argument("--dense", action="store_true", help="goals past obstacles near the way (dense_scenario)")
    a = ap.parse_args()
    cases = [(i, a.seconds, a.push_force, a.push_duration, a.dense) for i in range(a.first, a.first + a.n)]
    rows: dict[int, dict] = {}
    with mp.Pool(a.jobs) as pool:
        for i, row in pool.imap_unordered(_run, cases):
            rows[i] = row
            flag = "!!" if row["problems"] else "  "
            extra = ("pushed; " if row["pushed"] else "") + ("; ".join(row["problems"]) or row["message"])
            print(f"{flag} {i:5d} {row['status']:12s} {extra}", flush=True)
    status = Counter(r["status"] for r in rows.values())
    falls = [r for r in rows.values() if r["status"] == "fell"]
    into = [i for i, r in rows.items() if not r["goal"] and r["collided"]]
    bad = sorted(i for i, r in rows.items() if r["problems"])
    print(
        f"\n{len(rows)} scenarios of {a.seconds:g} s: "
        + ", ".join(f"{k} {v}" for k, v in sorted(status.items()))
    )
    print(
        f"falls: {sum(r['pushed'] for r in falls)} pushed, {sum(not r['pushed'] for r in falls)} not pushed "
        f"({', '.join(str(i) for i, r in sorted(rows.items()) if r['status'] == 'fell' and not r['pushed']) or '-'})"
    )
    print(f"goal-less walks that walked into an obstacle: {len(into)} ({', '.join(map(str, into)) or '-'})")
    hit = [i for i, r in sorted(rows.items()) if r["goal"] and r["collided"]]
    print(f"walks to a goal that touched an obstacle: {len(hit)} ({', '.join(map(str, hit)) or '-'})")
    print(f"problems (exception, warning, replay, file): {len(bad)} ({', '.join(map(str, bad)) or '-'})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
