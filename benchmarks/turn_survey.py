"""Turning round: random characters and walk styles, each sent to a goal behind it, through the full simulation.

    uv run python -m benchmarks.turn_survey [--n 240] [--first 0] [--jobs 2]

Walk i (its own seeded draw) is a character over the whole range (height 1.4-2.1 m, mass 40-120 kg, sex, speed
0.6-1.6 m/s; for half of them the style settings at any allowed value) and one of two errands, 25 s at most:
"rest", a goal 3-5 m behind it (150-180 deg either way), turned to on the spot from standing; or "walk", a waypoint
3 m ahead and then a goal 3-5 m behind the start, so that it turns round after walking (on a waypoint's tight arc or
on the spot). Printed: per errand, how many reached the goal, fell or ran out of time; then every walk that did not
reach, with its character.
"""

from __future__ import annotations

import math
import random
from typing import Any

from benchmarks.random_scenarios import random_style, random_walker, survey


def turn_scenario(i: int) -> tuple[dict[str, Any], str]:
    """Scenario document number ``i`` and its errand ("rest" or "walk"); always the same for the same ``i``."""
    r = random.Random(5000 + i)
    w = random_walker(r)
    if r.random() < 0.5:
        w.update(random_style(r))
    a = math.radians(r.choice([150, 165, 180, -150, -165, -180]) + r.uniform(-10, 10))
    d = r.uniform(3, 5)
    errand = r.choice(["rest", "walk"])
    doc: dict[str, Any] = {"version": 1, "walker": w, "seed": r.randrange(1, 10**6), "max_time_s": 25.0}
    x0 = 0.0 if errand == "rest" else 3.0
    if errand == "walk":
        doc["waypoints"] = [[3.0, 0.0]]
    doc["goal"] = {
        "position": [round(x0 + d * math.cos(a), 2), round(d * math.sin(a), 2)],
        "tolerance_m": 0.4,
    }
    return doc, errand


def _run(i: int) -> tuple[int, str, str, dict]:
    from walker_addon.core.scenario import parse_scenario
    from walker_addon.core.simulation import simulate

    doc, errand = turn_scenario(i)
    return i, errand, simulate(parse_scenario(doc)).summary["status"], doc["walker"]


def main() -> None:
    rows = survey(__doc__, _run, 240)
    for errand in ("rest", "walk"):
        rr = [r for r in rows if r[1] == errand]
        counts = ", ".join(f"{k} {sum(r[2] == k for r in rr)}" for k in ("reached", "fell", "timeout"))
        print(f"{errand}: {len(rr)} walks: {counts}")
    for i, errand, status, w in rows:
        if status != "reached":
            print(f"  {i} ({errand}): {status}, {w}")


if __name__ == "__main__":
    main()
