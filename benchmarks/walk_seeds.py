"""One straight walk over many seeds: how often it falls or stalls, and how its speed spreads.

    uv run python -m benchmarks.walk_seeds [--height 1.5] [--speed 1.4] [--seeds 160] [--first 0] [--jobs 2]

Seeds other than 0 start the body drifting a few cm/s and the arms off their pose, so each seed is a slightly
different walk of the same character at the same command. Rare failures only show over many of them: a fall,
or a stall (the walk slows to stepping in place for a while and the mean speed drops under 0.8 of the command).
Prints the seeds that fell or stalled, how many walks are within 10 % of the command, the worst, 5th percentile
and median speed ratio (mean speed after 3 s over the command), the flight share (no foot down), and the
median double support and correlations of the joint curves with people's.
160 walks of 60 s take about 100 s on two cores.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import statistics

from benchmarks.walk_matrix import check_walker, run_case


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--height", type=float, default=1.5)
    ap.add_argument("--speed", type=float, default=1.4)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--seeds", type=int, default=160, help="how many seeds")
    ap.add_argument("--first", type=int, default=0, help="the first seed")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    check_walker(ap, args.height, args.speed)
    cases = [(args.speed, args.height, args.seconds, sd) for sd in range(args.first, args.first + args.seeds)]
    with mp.Pool(args.jobs) as pool:
        rows = pool.map(run_case, cases)
    fell = [r["seed"] for r in rows if r["status"] == "fell"]
    stalled = [r["seed"] for r in rows if r["status"] != "fell" and r["ratio"] < 0.8]
    ratios = sorted(r["ratio"] for r in rows)
    flight = [r["flight_pct"] for r in rows]
    within = sum(abs(x - 1.0) <= 0.1 for x in ratios)
    p5 = ratios[int(0.05 * (len(ratios) - 1))]
    print(
        f"{args.height:.2f} m at {args.speed:.2f} m/s, seeds {args.first}-{args.first + args.seeds - 1}, "
        f"{args.seconds:.0f} s each"
    )
    print(f"fell: {len(fell)} {fell}; stalled (under 0.8 of the command): {len(stalled)} {stalled}")
    print(
        f"speed within 10 %: {within}/{len(rows)}; v/v_cmd worst {ratios[0]:.3f}, 5th percentile {p5:.3f}, "
        f"median {statistics.median(ratios):.3f}; flight median {statistics.median(flight):.1f} %, "
        f"max {max(flight):.1f} %"
    )
    med = {
        k: statistics.median(r[k] for r in rows) for k in ("double_support_pct", "knee_r", "hip_r", "ankle_r")
    }
    print(
        f"medians: double support {med['double_support_pct']:.1f} % of the cycle; curve r knee "
        f"{med['knee_r']:.3f}, hip {med['hip_r']:.3f}, ankle {med['ankle_r']:.3f}"
    )


if __name__ == "__main__":
    main()
