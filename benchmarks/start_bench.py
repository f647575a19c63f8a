"""Setting off from standing: how soon the walk is under way.

    uv run python -m benchmarks.start_bench [--jobs 2] [--seeds 0 1]

Six characters (1.42-1.9 m, 50-95 kg, both sexes, 0.6-1.4 m/s) each start from standing, seeds 0 and 1, in three
scenarios: walking straight ahead with no goal; to a goal 12 m straight ahead; and the contract's example scenario
(a waypoint 18 deg off the start heading, two obstacles) without its push. Printed per walk: when the first step
begins, how far the centre of mass has come along its path 2, 3 and 4 s after the start, when its speed over the
last 0.5 s first reaches 0.9 of the speed asked for (t90; '-' if never within 12 s: the contract's walks slow for
their curves first) and the outcome; then the medians. People set off within about half a second and are at their
walking speed within two or three steps, some 2 s in.

    uv run python -m benchmarks.start_bench --random 900 [--first 0]

instead sets random characters and styles (``benchmarks.random_scenarios``' draws) off straight towards a goal 5-8 m
ahead (within 5 deg of the start heading), 30 s at most: how many fell (and when), and the median time to the goal.
"""

from __future__ import annotations

import argparse
import copy
import multiprocessing as mp
import statistics
from typing import Any

WALKERS = [
    (1.75, 70.0, "male", 1.3),
    (1.5, 50.0, "female", 1.2),
    (1.9, 90.0, "male", 1.4),
    (1.6, 60.0, "female", 1.0),
    (1.75, 70.0, "male", 0.6),
    (1.42, 95.0, "male", 1.2),
]
KINDS = ("straight", "goal", "contract")
CONTRACT_EXAMPLE: dict[str, Any] = {  # CONTRACT.md's example scenario (tests/core/test_scenario.py parses it)
    "version": 1,
    "walker": {"height_m": 1.75, "mass_kg": 70.0, "sex": "male", "speed_mps": 1.3},
    "start": {"position": [0.0, 0.0], "heading_deg": 0.0},
    "goal": {"position": [10.0, 4.0], "tolerance_m": 0.5},
    "waypoints": [[3.0, 1.0]],
    "obstacles": [
        {"shape": "box", "center": [5.0, 2.0], "size": [1.0, 2.0, 1.0], "yaw_deg": 30.0},
        {"shape": "cylinder", "center": [2.0, -1.0], "radius": 0.4, "height": 1.2},
    ],
    "pushes": [{"time_s": 3.0, "body": "torso", "force_n": [0.0, 350.0, 0.0], "duration_s": 0.2}],
    "max_time_s": 60.0,
    "fps": 30,
    "seed": 0,
}


def start_scenario(kind: str, walker: tuple[float, float, str, float], seed: int) -> dict[str, Any]:
    h, m, sex, v = walker
    w = {"height_m": h, "mass_kg": m, "sex": sex, "speed_mps": v}
    if kind == "straight":
        return {"version": 1, "walker": w, "max_time_s": 8.0, "seed": seed}
    if kind == "goal":
        return {
            "version": 1,
            "walker": w,
            "goal": {"position": [12.0, 0.0]},
            "max_time_s": 25.0,
            "seed": seed,
        }
    d = copy.deepcopy(CONTRACT_EXAMPLE)
    d.update(walker=w, seed=seed, pushes=[])  # without its push
    return d


def _run(case: tuple[str, tuple[float, float, str, float], int]) -> dict[str, Any]:
    import numpy as np

    from walker_addon.core.scenario import parse_scenario
    from walker_addon.core.simulation import Simulation

    kind, walker, seed = case
    sim = Simulation(parse_scenario(start_scenario(kind, walker, seed)))
    ctl = sim.controller
    update = ctl.update
    rec: list[tuple[float, float, float]] = []
    first: list[float] = []

    def recorded(m, cmd, dt):
        q = update(m, cmd, dt)
        rec.append((m.t, m.com[0], m.com[1]))
        if not first and ctl.tel.phase == "walk":
            first.append(m.t)
        return q

    ctl.update = recorded
    s = sim.run().summary
    a = np.array(rec)
    path = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(a[:, 1]), np.diff(a[:, 2])))])

    def along(t: float) -> float:
        return float(path[min(int(np.searchsorted(a[:, 0], t)), len(path) - 1)])

    t90 = None
    for t in np.arange(0.5, min(float(a[-1, 0]), 12.0), 0.05):
        if (along(t) - along(t - 0.5)) / 0.5 >= 0.9 * walker[3]:
            t90 = float(t)
            break
    return {
        "case": case,
        "first": first[0] if first else None,
        "at": [along(t) for t in (2.0, 3.0, 4.0)],
        "t90": t90,
        "status": s["status"],
    }


def random_start(i: int) -> dict[str, Any]:
    """Random straight start ``i``: always the same for the same ``i``."""
    from benchmarks.stop_survey import goal_scenario

    return goal_scenario(77000 + i, (5.0, 8.0), 5.0, 30.0)


def _run_random(i: int) -> tuple[int, str, float | None, float | None]:
    from walker_addon.core.scenario import parse_scenario
    from walker_addon.core.simulation import Simulation

    s = Simulation(parse_scenario(random_start(i))).run().summary
    return i, s["status"], s["time_to_goal_s"], s["fall_time_s"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    ap.add_argument("--random", type=int, default=0, metavar="N", help="N random straight starts instead")
    ap.add_argument("--first", type=int, default=0, help="the first random start's number")
    a = ap.parse_args()
    if a.random:
        with mp.Pool(a.jobs) as pool:
            rows = pool.map(_run_random, range(a.first, a.first + a.random), chunksize=4)
        fell = [(i, t) for i, status, _, t in rows if status == "fell"]
        times = [t for _, _, t, _ in rows if t is not None]
        print(
            f"{len(rows)} random straight starts: fell {len(fell)} "
            f"({', '.join(f'{i} at {t:.1f} s' for i, t in fell) or '-'}); reached {len(times)}, time to the goal "
            f"median {statistics.median(times) if times else float('nan'):.2f} s"
        )
        return
    cases = [(k, w, sd) for k in KINDS for w in WALKERS for sd in a.seeds]
    with mp.Pool(a.jobs) as pool:
        rows = pool.map(_run, cases, chunksize=1)
    for r in rows:
        kind, (h, m, sex, v), seed = r["case"]
        first = "-" if r["first"] is None else f"{r['first']:.2f} s"
        t90 = "-" if r["t90"] is None else f"{r['t90']:.2f} s"
        p2, p3, p4 = r["at"]
        print(
            f"{kind:8s} {h:.2f} m {m:3.0f} kg {sex:6s} {v:.1f} m/s seed {seed}: first step {first}, "
            f"along 2/3/4 s {p2:.2f} / {p3:.2f} / {p4:.2f} m, t90 {t90}, {r['status']}"
        )
    for kind in KINDS:
        rk = [r for r in rows if r["case"][0] == kind]
        t90s = [r["t90"] for r in rk if r["t90"] is not None]
        print(
            f"{kind}: median along 4 s {statistics.median(r['at'][2] for r in rk):.2f} m; t90 median "
            f"{statistics.median(t90s) if t90s else float('nan'):.2f} s ({len(t90s)} of {len(rk)} reach it); "
            f"fell {sum(r['status'] == 'fell' for r in rk)}"
        )


if __name__ == "__main__":
    main()
