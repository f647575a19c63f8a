"""The navigation scenario suite through the full physics simulation (issue: navigation).

    uv run python -m benchmarks.nav_suite [--seed 0] [--seeds N] [--jobs 2] [--only CATEGORY]
        [--height M] [--mass KG] [--sex male|female]

``--seeds N`` runs the suites of seeds 0..N-1 (other random fields and goals, other start perturbations)
and prints the totals over all of them. ``--height`` / ``--mass`` / ``--sex`` walk every scenario with another
character (the suite's is the default 1.75 m, 70 kg man): with ``--seeds 2`` each row of docs/method.md's table of
other characters of session 17 is what it prints (session 16's table was measured the same way by a script outside
the repository).

For each category of :func:`walker_addon.core.planner.suite.make_suite` (goals at bearings 0-180 deg both
sides, one obstacle on the line, walls, obstacles near start or goal, random fields, U-traps, unreachable
goals) it prints: scenarios, reached (no fall, no obstacle contact), falls, collisions, timeouts, unreachable
reported, and the walked centre-of-mass path over the shortest collision-free path (median, max).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import statistics
import time
from collections import defaultdict

from walker_addon.core.planner.suite import make_suite, shortest_length
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import simulate


def run_entry(entry: dict) -> dict:
    sc = parse_scenario(entry["scenario"])
    t0 = time.perf_counter()
    res = simulate(sc)
    s = res.summary
    out = {
        "name": entry["name"],
        "suite_seed": entry.get("suite_seed", 0),
        "category": entry["category"],
        "feasible": entry["feasible"],
        "status": s["status"],
        "collided": s["collided"],
        "wall_s": time.perf_counter() - t0,
        "sim_s": s["sim_time_s"],
        "ratio": None,
    }
    if s["status"] == "reached" and entry["feasible"]:
        from walker_addon.core.planner import half_width_for_height

        best = shortest_length(
            sc.start.position,
            sc.goal.position,
            sc.waypoints,
            sc.obstacles,
            half_width_for_height(sc.walker.height_m),
        )
        if best == best and best > 0:
            out["ratio"] = s["path_length_m"] / best
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", default=None)
    ap.add_argument("--seeds", type=int, default=None, help="run the suites of seeds 0..N-1 together")
    ap.add_argument(
        "--height", type=float, default=None, help="walk every scenario with a character this tall (m)"
    )
    ap.add_argument("--mass", type=float, default=None, help="... of this mass (kg)")
    ap.add_argument("--sex", choices=("male", "female"), default=None, help="... of this sex")
    args = ap.parse_args()
    walker = {
        k: v
        for k, v in (("height_m", args.height), ("mass_kg", args.mass), ("sex", args.sex))
        if v is not None
    }
    seeds = list(range(args.seeds)) if args.seeds else [args.seed]
    suite = []
    for sd in seeds:
        for e in make_suite(sd):
            if args.only is None or e["category"] == args.only:
                name = e["name"] if len(seeds) == 1 else f"{e['name']}@{sd}"
                scn = e["scenario"]
                if walker:
                    scn = {**scn, "walker": {**scn.get("walker", {}), **walker}}
                suite.append({**e, "scenario": scn, "name": name, "suite_seed": sd})
    with mp.Pool(args.jobs) as pool:
        rows = pool.map(run_entry, suite)
    by = defaultdict(list)
    for r in rows:
        by[r["category"]].append(r)
    print(
        f"{'category':28s} {'n':>3s} {'reached':>8s} {'fell':>5s} {'hit':>4s} {'timeout':>7s} {'unreach':>7s} {'ratio med/max':>14s}"
    )
    tot_ok = tot_feas = 0
    for cat, rs in by.items():
        feas = [r for r in rs if r["feasible"]]
        ok = [r for r in feas if r["status"] == "reached" and not r["collided"]]
        ratios = [r["ratio"] for r in ok if r["ratio"] is not None]
        unre = sum(r["status"] == "unreachable" for r in rs if not r["feasible"])
        tot_ok += len(ok)
        tot_feas += len(feas)
        rr = f"{statistics.median(ratios):.2f}/{max(ratios):.2f}" if ratios else "-"
        print(
            f"{cat:28s} {len(rs):3d} {len(ok):4d}/{len(feas):<3d} {sum(r['status'] == 'fell' for r in rs):5d} "
            f"{sum(r['collided'] for r in rs):4d} {sum(r['status'] == 'timeout' for r in rs):7d} "
            f"{unre:3d}/{len(rs) - len(feas):<3d} {rr:>14s}"
        )
    misses = [
        f"{r['name']} ({r['status']}{', obstacle contact' if r['collided'] else ''})"
        for r in rows
        if r["feasible"] and (r["status"] != "reached" or r["collided"])
    ]
    print("missed: " + (", ".join(misses) if misses else "none"))
    long = sorted(
        (r for r in rows if r["ratio"] is not None and r["ratio"] > 1.15 and not r["collided"]),
        key=lambda r: -r["ratio"],
    )
    print("walked > 1.15 x shortest: " + (", ".join(f"{r['name']} {r['ratio']:.2f}" for r in long) or "none"))
    if len(seeds) > 1:
        per = []
        for sd in seeds:
            rs = [r for r in rows if r["suite_seed"] == sd and r["feasible"]]
            per.append(f"{sd}: {sum(r['status'] == 'reached' and not r['collided'] for r in rs)}/{len(rs)}")
        print("per seed: " + ", ".join(per))
    wall = sum(r["wall_s"] for r in rows)
    sim = sum(r["sim_s"] for r in rows)
    print(
        f"feasible reached without fall or contact: {tot_ok}/{tot_feas}; {sim:.0f} s simulated in {wall:.0f} s"
    )


if __name__ == "__main__":
    main()
