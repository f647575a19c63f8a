"""Straight walks over speeds and body sizes: speed tracking, heading, gait figures and joint-curve shapes.

    uv run python -m benchmarks.walk_matrix [--seconds 60] [--seeds 0 3] [--jobs 2]
        [--speeds 0.6 1.0 1.4] [--heights 1.5 1.75 1.9] [--step-length-scale 1.0] [--goal]

For each of 0.6 / 1.0 / 1.4 m/s x 1.5 / 1.75 / 1.9 m (mass 70 kg x (height / 1.75 m)^2) and each seed it
walks straight ahead and prints: outcome, mean speed after 3 s over the commanded speed, heading deviation of
the walked line, stance and double-support %, flight % (no foot down), cadence, step length and the correlation
of the knee, hip and ankle curves with the normative ones (Schwartz 2008). The last line gives the falls, the
worst speed ratio and the medians. ``--step-length-scale`` walks every case with that stride style (docs/method.md,
"Long strides", is ``--seconds 40 --seeds 0 1 2 --speeds 0.6 0.8 1.0 1.2 1.4 --heights 1.4 1.5 1.75 1.9 2.1`` at
1.1, 1.2 and 1.3). ``--goal`` walks every case towards a goal 100 m straight ahead instead, so that the navigator
steers it as it steers every walk to a goal (with no goal nothing steers).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import statistics

from walker_addon.core.scenario import ScenarioError, parse_scenario
from walker_addon.core.simulation import Simulation

SPEEDS = (0.6, 1.0, 1.4)
HEIGHTS = (1.5, 1.75, 1.9)
GAIT_KEYS = (
    "stance_pct",
    "double_support_pct",
    "flight_pct",
    "cadence_spm",
    "step_length_m",
    "knee_r",
    "hip_r",
    "ankle_r",
)


def walker_doc(height: float, speed: float, stride: float = 1.0) -> dict:
    """The scenario's walker of this height (mass 70 kg x (height / 1.75 m)^2) at this speed (and ``stride``: the
    style's step_length_scale, if not 1)."""
    doc = {"speed_mps": speed, "height_m": height, "mass_kg": 70.0 * (height / 1.75) ** 2}
    if stride != 1.0:
        doc["step_length_scale"] = stride
    return doc


def check_walker(ap: argparse.ArgumentParser, height: float, speed: float, stride: float = 1.0) -> None:
    """Refuse a walker the scenario format refuses, in one line and before any worker starts (exit 2)."""
    try:
        parse_scenario({"version": 1, "walker": walker_doc(height, speed, stride)})
    except ScenarioError as e:
        ap.error(str(e))


def run_case(case: tuple[float, ...]) -> dict:
    """One walk: (speed, height, seconds, seed[, stride[, goal]]); ``goal`` true: towards a goal 100 m ahead."""
    speed, height, seconds, seed, *more = case
    stride = more[0] if more else 1.0
    doc = {
        "version": 1,
        "seed": int(seed),
        "walker": walker_doc(height, speed, stride),
        "max_time_s": seconds,
    }
    if len(more) > 1 and more[1]:
        doc["goal"] = {"position": [100.0, 0.0]}
    scenario = parse_scenario(doc)
    s = Simulation(scenario).run().summary
    g = s["gait"]
    return {
        "speed": speed,
        "height": height,
        "seed": seed,
        "status": s["status"],
        "ratio": (s["mean_speed_mps"] or 0.0) / speed,
        "heading": s["heading_deviation_deg"] or 0.0,
        **{k: g.get(k) or 0.0 for k in GAIT_KEYS},
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--speeds", type=float, nargs="+", default=list(SPEEDS))
    ap.add_argument("--heights", type=float, nargs="+", default=list(HEIGHTS))
    ap.add_argument("--step-length-scale", type=float, default=1.0, help="the style's stride (0.7-1.3)")
    ap.add_argument("--goal", action="store_true", help="towards a goal 100 m ahead (the navigator steers)")
    args = ap.parse_args()
    for v in args.speeds:
        for h in args.heights:
            check_walker(ap, h, v, args.step_length_scale)
    k = args.step_length_scale
    cases = [
        (v, h, args.seconds, sd, k, args.goal) for sd in args.seeds for v in args.speeds for h in args.heights
    ]
    with mp.Pool(args.jobs) as pool:
        rows = pool.map(run_case, cases)
    print("speed height seed status   v/v_cmd head_deg stance ds flight cadence step  knee_r hip_r ankle_r")
    for r in rows:
        print(
            f"{r['speed']:5.1f} {r['height']:6.2f} {r['seed']:4d} {r['status']:8s} {r['ratio']:7.2f} "
            f"{r['heading']:8.2f} {r['stance_pct']:6.1f} {r['double_support_pct']:4.1f} {r['flight_pct']:6.1f} "
            f"{r['cadence_spm']:7.1f} {r['step_length_m']:5.2f} {r['knee_r']:7.2f} {r['hip_r']:5.2f} "
            f"{r['ankle_r']:7.2f}"
        )
    falls = sum(r["status"] == "fell" for r in rows)
    within = sum(abs(r["ratio"] - 1.0) <= 0.1 for r in rows)
    med = {
        k: statistics.median(r[k] for r in rows) for k in ("knee_r", "hip_r", "ankle_r", "double_support_pct")
    }
    print(
        f"falls {falls}/{len(rows)}; speed within 10 %: {within}/{len(rows)}; worst v/v_cmd "
        f"{min(r['ratio'] for r in rows):.2f}; median knee r {med['knee_r']:.2f}, hip r {med['hip_r']:.2f}, "
        f"ankle r {med['ankle_r']:.2f}, double support {med['double_support_pct']:.1f} %"
    )


if __name__ == "__main__":
    main()
