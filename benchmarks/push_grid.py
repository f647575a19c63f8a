"""Pushes on a straight walk: which ones it survives, by force, direction and phase of the step.

    uv run python -m benchmarks.push_grid [--height 1.75] [--speed 1.3] [--at 9.0] [--along y|x]
                                          [--forces 100 150 200] [--jobs 2]

Each walk gets one 0.2 s push on the torso, of 100, 150 or 200 N (``--forces``), at one of four times 0.15 s apart
starting at ``--at`` seconds (so at four phases of a step), and walks on for 6 s. ``--along y`` (the default):
sideways, from the right (+y, pushing to the left) or the left (-y); ``--along x``: from behind (+x, pushing the
walker forwards, along its walk) or from the front (-x). Prints a grid of survived (s) and fell (f), and the count.
24 walks; about 30 s on two cores.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp

from benchmarks.walk_matrix import check_walker, walker_doc
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import simulate

FORCES = (100.0, 150.0, 200.0)
PHASES = 4
SPACING_S = 0.15


def run_push(case: tuple[float, float, float, str, float]) -> bool:
    """One pushed walk; True when it did not fall. ``side``: "+y", "-y", "+x" or "-x"."""
    height, speed, t, side, force = case
    sign = 1.0 if side[0] == "+" else -1.0
    f = [sign * force, 0.0, 0.0] if side[1] == "x" else [0.0, sign * force, 0.0]
    scenario = parse_scenario(
        {
            "version": 1,
            "walker": walker_doc(height, speed),
            "max_time_s": t + 6.0,
            "pushes": [{"time_s": t, "body": "torso", "force_n": f, "duration_s": 0.2}],
        }
    )
    return simulate(scenario).summary["status"] != "fell"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--height", type=float, default=1.75)
    ap.add_argument("--speed", type=float, default=1.3)
    ap.add_argument("--at", type=float, default=9.0, help="time of the first push (s)")
    ap.add_argument(
        "--along", choices=("y", "x"), default="y", help="y: sideways; x: from behind and the front"
    )
    ap.add_argument("--forces", type=float, nargs="+", default=list(FORCES), metavar="N")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    check_walker(ap, args.height, args.speed)
    if any(f <= 0.0 for f in args.forces):
        ap.error("--forces: each force must be above 0 N (the direction is --along's)")
    times = [args.at + i * SPACING_S for i in range(PHASES)]
    sides = ("+y", "-y") if args.along == "y" else ("+x", "-x")
    forces = tuple(args.forces)
    cases = [(args.height, args.speed, t, side, f) for side in sides for f in forces for t in times]
    with mp.Pool(args.jobs) as pool:
        ok = pool.map(run_push, cases)
    print(
        f"{args.height:.2f} m at {args.speed:.2f} m/s; pushes of 0.2 s at "
        + ", ".join(f"{t:.2f}" for t in times)
        + " s"
    )
    for i, (side, f) in enumerate((s, f) for s in sides for f in forces):
        row = ok[i * PHASES : (i + 1) * PHASES]
        print(f"{side} {f:5.0f} N  " + " ".join("s" if x else "f" for x in row))
    print(f"survived {sum(ok)}/{len(ok)}")


if __name__ == "__main__":
    main()
