"""Brisk walks with style settings: random characters at 1.35-1.6 m/s, each walked with every style setting drawn
over its range and with the default style, straight, through the full simulation.

    uv run python -m benchmarks.style_survey [--n 60] [--first 0] [--seconds 30] [--jobs 2] [--styled-only]
        [--speeds 1.35 1.6]

Walk i (its own seeded draw): height 1.4-2.1 m, mass 40-120 kg, sex, speed from --speeds, a start seed; and a style:
step_length_scale 0.7-1.3, step_height_m 0.03-0.2, arm_swing_scale 0-2, torso_lean_deg -5 to 15. Printed: for the
styled and the default walks, how many fell and the median of the speed walked over the speed set point (the speed
asked for, or the character's fastest if that is slower); then each styled walk that fell, with its style.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import random
import statistics
from typing import Any

from benchmarks.random_scenarios import random_style, random_walker


def style_walk(
    i: int, speeds: tuple[float, float] = (1.35, 1.6)
) -> tuple[dict[str, Any], dict[str, Any], int]:
    """Walk number ``i``: (character and speed, style settings, seed); always the same for the same ``i``."""
    r = random.Random(9000 + i)
    w = random_walker(r, speeds=speeds)
    style = random_style(r)
    return w, style, r.randrange(1, 10**6)


def _run(case: tuple[int, bool, float, tuple[float, float]]) -> tuple[int, bool, bool, float]:
    from walker_addon.core.scenario import parse_scenario
    from walker_addon.core.simulation import simulate

    i, styled, seconds, speeds = case
    w, style, seed = style_walk(i, speeds)
    walker = {**w, **style} if styled else w
    s = simulate(
        parse_scenario({"version": 1, "seed": seed, "walker": walker, "max_time_s": seconds})
    ).summary
    return i, styled, bool(s["fell"]), (s["mean_speed_mps"] or 0.0) / min(w["speed_mps"], s["max_speed_mps"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=60)
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--styled-only", action="store_true", help="skip the walks with the default style")
    ap.add_argument(
        "--speeds", type=float, nargs=2, default=(1.35, 1.6), help="the range speeds are drawn from"
    )
    a = ap.parse_args()
    kinds = (True,) if a.styled_only else (True, False)
    speeds = (a.speeds[0], a.speeds[1])
    cases = [(i, styled, a.seconds, speeds) for i in range(a.first, a.first + a.n) for styled in kinds]
    with mp.Pool(a.jobs) as pool:
        rows = pool.map(_run, cases, chunksize=1)
    for styled in kinds:
        rr = [r for r in rows if r[1] == styled]
        ratios = [r[3] for r in rr if not r[2]]
        med = f"{statistics.median(ratios):.3f}" if ratios else "-"
        print(
            f"{'styled' if styled else 'default style'}: {len(rr)} walks, {sum(r[2] for r in rr)} fell, median {med}"
        )
    for i, styled, fell, _ in rows:
        if styled and fell:
            w, style, _ = style_walk(i, speeds)
            print(f"  {i}: {w} {style}")


if __name__ == "__main__":
    main()
