"""Coming to rest: random characters and walk styles, each sent to a goal 3-8 m away, through the full simulation.

    uv run python -m benchmarks.stop_survey [--n 100] [--first 0] [--jobs 2]

Walk i (its own seeded draw) is a character over the whole range (height 1.4-2.1 m, mass 40-120 kg, sex, speed
0.6-1.6 m/s; for half of them the style settings at any allowed value) sent to a goal 3-8 m away at a bearing of
up to 170 deg either way (so most turn first), 40 s at most. A walk that reaches its goal ends half a second after
the walker stands still there (``simulation.STILL_*``), so the time from reaching the goal to the end of the walk is
how long it takes to come to rest. Printed: how many fell, how many came to rest, and the median and longest time
from reaching the goal to rest; how far apart the feet stand at rest, in hip widths (the walk's step width is 1), and
the walks standing wider than 1.6; the walks that closed a wide stance with a step (controller.TIDY_*); then every walk
that did not come to rest, with its character.
"""

from __future__ import annotations

import math
import random
import statistics
from typing import Any

from benchmarks.random_scenarios import random_style, random_walker, survey

WIDE_STANCE = 1.6  # hip widths: the walks standing wider than this at rest are listed


def goal_scenario(
    seed: int, dist_m: tuple[float, float], bearing_deg: float, max_time_s: float
) -> dict[str, Any]:
    """A random character (for half of the draws with random style settings) sent to a goal ``dist_m`` away at a
    bearing within ``bearing_deg`` either way of its start heading; always the same for the same arguments."""
    r = random.Random(seed)
    w = random_walker(r)
    if r.random() < 0.5:
        w.update(random_style(r))
    d, a = r.uniform(*dist_m), math.radians(r.uniform(-bearing_deg, bearing_deg))
    return {
        "version": 1,
        "seed": r.randrange(1, 10**6),
        "walker": w,
        "max_time_s": max_time_s,
        "goal": {"position": [d * math.cos(a), d * math.sin(a)]},
    }


def stop_scenario(i: int) -> dict[str, Any]:
    """Scenario document number ``i``; always the same for the same ``i``."""
    return goal_scenario(9000 + i, (3.0, 8.0), 170.0, 40.0)


def stance_width(controller: Any) -> float:
    """How far apart the feet stand across their mean heading, in hip widths (the walk's step width: 1)."""
    fl, fr = controller.feet["l"], controller.feet["r"]
    yaw = fr.yaw + 0.5 * math.remainder(fl.yaw - fr.yaw, 2.0 * math.pi)
    across = -math.sin(yaw) * (fl.x - fr.x) + math.cos(yaw) * (fl.y - fr.y)
    return across / (2.0 * controller.half_width)


def _run(i: int) -> tuple[int, str, float | None, float, dict, int]:
    from walker_addon.core.scenario import parse_scenario
    from walker_addon.core.simulation import Simulation

    doc = stop_scenario(i)
    sim = Simulation(parse_scenario(doc))
    s = sim.run().summary
    rested = s["status"] == "reached" and s["message"].endswith("and stopped")
    rest = s["sim_time_s"] - s["time_to_goal_s"] if rested else None
    return i, s["status"], rest, stance_width(sim.controller), doc["walker"], sim.controller.closing_steps


def main() -> None:
    rows = survey(__doc__, _run, 100)
    rests = [r for _, _, r, _, _, _ in rows if r is not None]
    fell = sum(1 for _, status, _, _, _, _ in rows if status == "fell")
    line = f"{len(rows)} walks: fell {fell}, came to rest at the goal {len(rests)}"
    if rests:
        line += f"; from reaching the goal to rest: median {statistics.median(rests):.2f} s, longest {max(rests):.2f} s"
    print(line)
    widths = [wd for _, _, r, wd, _, _ in rows if r is not None]
    if widths:
        wide = [i for i, _, r, wd, _, _ in rows if r is not None and wd > WIDE_STANCE]
        print(
            f"feet apart at rest (hip widths): median {statistics.median(widths):.2f}, widest {max(widths):.2f}; "
            f"over {WIDE_STANCE:g}: {len(wide)} ({', '.join(map(str, wide)) or '-'})"
        )
    closed = [(i, status) for i, status, _, _, _, n in rows if n]
    print(
        f"closed a wide stance with a step: {len(closed)} walks, of which fell {sum(s == 'fell' for _, s in closed)} "
        f"({', '.join(str(i) for i, _ in closed) or '-'})"
    )
    for i, status, rest, _, w, _ in rows:
        if rest is None:
            print(f"  {i}: {status}, {w}")


if __name__ == "__main__":
    main()
