"""Straight walks over a grid of characters: how often each falls, and how fast it walks.

    uv run python -m benchmarks.walk_survey [--heights 1.4 1.45] [--masses 45 60 72 90] [--speeds 1.1 1.2 1.3]
        [--sex male] [--seeds 12] [--first 6] [--seconds 60] [--jobs 2]

Every height x mass x speed x sex is walked straight ahead for ``--seconds`` over seeds ``--first`` ..
``--first + --seeds - 1`` (other seeds start the body drifting and the arms off their pose). Prints one line per
character and speed (falls with their seeds, median and worst speed over the command, and the staggers: landings
that threw the body sideways and slowed the walk, controller.CAUTION_VY) and the total. The defaults are
docs/method.md's "A sole that tips onto its edge" (session 19) and "The swing hip's roll feed-forward" (session 20):
the shortest men near their fastest pace, seeds 6-17 (288 walks, about 5 min on two cores); the women's rows there
are ``--sex female --masses 60 80 --speeds 0.9 1.0 1.1 --seeds 16 --first 8``.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import statistics

from walker_addon.core.scenario import ScenarioError, parse_scenario
from walker_addon.core.simulation import Simulation


def _doc(h: float, mass: float, v: float, sex: str, seed: int, seconds: float) -> dict:
    walker = {"height_m": h, "mass_kg": mass, "speed_mps": v, "sex": sex}
    return {"version": 1, "seed": seed, "walker": walker, "max_time_s": seconds}


def run_case(case: tuple) -> dict:
    """One walk: (height, mass, speed, sex, seed, seconds)."""
    h, mass, v, sex, seed, seconds = case
    sim = Simulation(parse_scenario(_doc(h, mass, v, sex, seed, seconds)))
    s = sim.run().summary
    return {
        "key": (h, mass, v, sex),
        "seed": seed,
        "fell": s["fell"],
        "ratio": (s["mean_speed_mps"] or 0.0) / v,
        "staggers": sim.controller.cautions,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--heights", type=float, nargs="+", default=[1.4, 1.45])
    ap.add_argument("--masses", type=float, nargs="+", default=[45.0, 60.0, 72.0, 90.0])
    ap.add_argument("--speeds", type=float, nargs="+", default=[1.1, 1.2, 1.3])
    ap.add_argument("--sex", nargs="+", default=["male"])
    ap.add_argument("--seeds", type=int, default=12, help="how many seeds")
    ap.add_argument("--first", type=int, default=6, help="the first seed")
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    keys = [(h, m, v, sx) for h in a.heights for m in a.masses for v in a.speeds for sx in a.sex]
    for k in keys:
        try:  # every character is checked before any worker starts: exit 2 with one line
            parse_scenario(_doc(*k, 0, a.seconds))
        except ScenarioError as e:
            ap.error(str(e))
    seeds = range(a.first, a.first + a.seeds)
    cases = [(*k, sd, a.seconds) for k in keys for sd in seeds]
    with mp.Pool(a.jobs) as pool:
        rows = pool.map(run_case, cases, chunksize=1)
    falls = 0
    for k in keys:
        g = [r for r in rows if r["key"] == k]
        fell = [r["seed"] for r in g if r["fell"]]
        falls += len(fell)
        ratios = [r["ratio"] for r in g]
        print(
            f"{k[0]:.2f} m {k[1]:5.1f} kg {k[3]:6s} at {k[2]:.2f} m/s: fell {len(fell)}/{len(g)} {fell}; "
            f"v/v_cmd median {statistics.median(ratios):.3f}, worst {min(ratios):.3f}; "
            f"staggers {sum(r['staggers'] for r in g)}"
        )
    print(
        f"falls {falls}/{len(rows)} (seeds {a.first}-{a.first + a.seeds - 1}, {a.seconds:.0f} s); "
        f"v/v_cmd median {statistics.median(r['ratio'] for r in rows):.3f}; "
        f"staggers {sum(r['staggers'] for r in rows)} in {sum(r['staggers'] > 0 for r in rows)} walks"
    )


if __name__ == "__main__":
    main()
