"""Walking benchmark: speed of the simulation loop against bare physics, and the gait figures.

    uv run python -m benchmarks.walk_bench [--seconds 60] [--speed 1.3] [--repeats 3] [--seeds 5]

Prints, from one run on this machine: the real-time factor of ``simulate`` on a straight walk; the cost ratio
of the full loop (planner, gait, IK, balance, recording) to a bare ``mj_step`` loop of the same model and
number of steps (medians of the repeats, interleaved so machine noise hits both alike); and the gait figures
(stance %, double support %, cadence, step length, peak swing knee flexion, foot slide per stance, and the
correlation of the hip, knee and ankle curves with the normative ones), and how hard the feet land (the
recorded walk replayed: peak vertical ground force, the ankle's downward speed at contact). The timed walk is
seed 0's; seeds 1 .. --seeds - 1 are walked once each after it for their curve correlations and landings.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import mujoco
import numpy as np

from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import Simulation


def bare_loop(sim_model: mujoco.MjModel, qpos0, n_steps: int, ctrl) -> float:
    d = mujoco.MjData(sim_model)
    d.qpos[:] = qpos0
    t0 = time.perf_counter()
    for k in range(n_steps):
        d.ctrl[:] = ctrl[k]
        mujoco.mj_step(sim_model, d)
    return time.perf_counter() - t0


def landing_figures(sim_model: mujoco.MjModel, res, weight_n: float, after_s: float = 3.0) -> dict:
    """Replays the recorded walk ``res`` (its initial state and controls: bit for bit the walk, checked against
    its last recorded frame) and measures each foot's landings after ``after_s``: the peak vertical ground force
    over the first 0.1 s of contact (body weights; people's first peak is about 1.1-1.2 at this speed) and the
    ankle's downward speed over the 10 ms before contact (m/s)."""
    ctrl = res.ctrl
    d = mujoco.MjData(sim_model)
    d.qpos[:] = res.qpos0
    d.qvel[:] = res.qvel0  # seeds other than 0 start drifting
    dt = sim_model.opt.timestep
    soles = [mujoco.mj_name2id(sim_model, mujoco.mjtObj.mjOBJ_GEOM, f"sole_{s}") for s in "lr"]
    feet = [mujoco.mj_name2id(sim_model, mujoco.mjtObj.mjOBJ_BODY, f"foot_{s}") for s in "lr"]
    n_back, n_peak, n_gap = round(0.01 / dt), round(0.1 / dt), round(0.05 / dt)
    f6 = np.zeros(6)
    fz = np.zeros((len(ctrl), 2))
    z = np.zeros((len(ctrl), 2))
    last_frame_step = int(res.frame_step[-1])
    for k in range(len(ctrl)):
        d.ctrl[:] = ctrl[k]
        mujoco.mj_step(sim_model, d)
        for i in range(d.ncon):
            c = d.contact[i]
            for j, g in enumerate(soles):
                if g in (c.geom1, c.geom2):
                    mujoco.mj_contactForce(sim_model, d, i, f6)
                    fz[k, j] += abs(f6[0])
        z[k] = d.xpos[feet, 2]
        if k + 1 == last_frame_step and not np.array_equal(d.qpos, res.qpos[-1]):
            raise RuntimeError("the landing replay diverged from the recorded walk")
    on = fz > 0.02 * weight_n
    peaks, speeds = [], []
    first = round(after_s / dt)
    for j in range(2):
        for k in range(max(first, n_gap), len(ctrl) - n_peak):
            if on[k, j] and not on[k - n_gap : k, j].any():
                peaks.append(fz[k : k + n_peak, j].max() / weight_n)
                speeds.append((z[k - n_back - 1, j] - z[k - 1, j]) / (n_back * dt))
    return {
        "peak_vertical_grf_bw": statistics.median(peaks) if peaks else None,
        "touchdown_ankle_down_speed_mps": statistics.median(speeds) if speeds else None,
        "landings": len(peaks),
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--speed", type=float, default=1.3)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument(
        "--seeds",
        type=int,
        default=5,
        help="also walk seeds 1 .. N-1 once each for the gait and landing figures",
    )
    args = ap.parse_args()

    def scenario(seed: int):
        return parse_scenario(
            {
                "version": 1,
                "walker": {"speed_mps": args.speed},
                "max_time_s": args.seconds,
                "fps": 30,
                "seed": seed,
            }
        )

    scen = scenario(0)
    full, loop, bare, summaries = [], [], [], []
    for _ in range(args.repeats):
        sim = Simulation(scen)
        t0 = time.perf_counter()
        res = sim.run()
        full.append(time.perf_counter() - t0)
        loop.append(sim.wall_time)
        summaries.append(res.summary)
        n = res.ctrl.shape[0]
        bare.append(bare_loop(sim.model, res.qpos0, n, res.ctrl))
    s = summaries[0]
    sim_t = s["sim_time_s"]
    f_med, b_med, l_med = statistics.median(full), statistics.median(bare), statistics.median(loop)
    print(f"walk: {sim_t:.1f} s simulated at {args.speed} m/s, status {s['status']} ({s['message']})")
    print(
        f"simulate real-time factor (whole run incl. recording): {sim_t / f_med:.1f}x  (median of {args.repeats})"
    )
    print(f"bare mj_step loop real-time factor:                    {sim_t / b_med:.1f}x")
    print(f"simulation loop alone real-time factor:                {sim_t / l_med:.1f}x")
    print(f"simulation loop / bare physics cost ratio:             {l_med / b_med:.2f}  (goal <= 2)")
    print(f"whole simulate() / bare physics cost ratio:            {f_med / b_med:.2f}")
    g = s.get("gait", {})
    print("gait figures (left leg, after the first 3 s):")
    for k in (
        "stance_pct",
        "double_support_pct",
        "cadence_spm",
        "step_length_m",
        "peak_swing_knee_flexion_deg",
        "foot_slide_m_per_stance",
        "flat_foot_slide_m_per_stance",
        "flight_pct",
        "hip_r",
        "knee_r",
        "ankle_r",
    ):
        v = g.get(k)
        print(f"  {k:30s} {v:.3f}" if isinstance(v, float) else f"  {k:30s} {v}")
    print(f"  mean speed                     {s.get('mean_speed_mps')}")
    land = landing_figures(sim.model, res, sim.body.mass * 9.81)
    print(f"landings (replayed, {land['landings']} after the first 3 s; medians):")
    print(
        f"  peak vertical ground force     {land['peak_vertical_grf_bw']:.2f} body weights (people ~1.1-1.2)"
    )
    print(f"  ankle's downward speed at touch  {land['touchdown_ankle_down_speed_mps']:.2f} m/s")
    # the same walk from other seeds (the arms a little off, the body drifting at the start): one seed's
    # landings can settle into a harder pattern than the others'
    per_seed = []
    for seed in range(1, args.seeds):
        sim_s = Simulation(scenario(seed))
        res_s = sim_s.run()
        ls = landing_figures(sim_s.model, res_s, sim_s.body.mass * 9.81)
        gs = res_s.summary.get("gait", {})
        per_seed.append(
            {"seed": seed, "status": res_s.summary["status"], "ankle_r": gs.get("ankle_r"), "hip_r": gs.get("hip_r"),
             "knee_r": gs.get("knee_r"), "peak_vertical_grf_bw": ls["peak_vertical_grf_bw"]}
        )  # fmt: skip
    if per_seed:
        print(
            f"seeds 1-{args.seeds - 1} (one walk each): status, hip / knee / ankle r, landing median (body weights)"
        )
        for p in per_seed:
            print(
                f"  seed {p['seed']}: {p['status']}, {p['hip_r']:.3f} / {p['knee_r']:.3f} / {p['ankle_r']:.3f},"
                f" {p['peak_vertical_grf_bw']:.2f}"
            )
    print(
        json.dumps(
            {
                "rtf": sim_t / f_med,
                "loop_rtf": sim_t / l_med,
                "bare_rtf": sim_t / b_med,
                "loop_ratio": l_med / b_med,
                "ratio": f_med / b_med,
                "gait": g,
                "landings": land,
                "other_seeds": per_seed,
            }
        )
    )


if __name__ == "__main__":
    main()
