"""Dense-scene benchmark: a walk through a field of 1000 obstacles, against the same walk with fewer.

    uv run python -m benchmarks.dense_bench [--obstacles 1000] [--distance 14] [--repeats 3] [--seed 0]

Builds a reproducible scenario (``scenario_doc``): boxes and cylinders scattered over a square of about
100 m x 100 m, a clear corridor along the straight line from the start (0, 0) to the goal (``--distance``, 0),
most obstacles far from it and a row of them beside it (1 to 2.5 m from the line), and simulates it with
:func:`walker_addon.core.simulation.simulate`. Then the same walk with only the obstacles within 3 m of the
planned route, and with none. Prints, as medians of the repeats (run interleaved, so machine noise hits all
three alike): planning + model build time, the simulation loop's real-time factor, the whole simulate() time
(incl. the result and its summary), the cost ratios to the obstacle-free walk, and each walk's status.
``--json`` also prints the figures as one JSON line.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time

import numpy as np

from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import Simulation

NEAR_ROUTE_M = 3.0


def _bound_radius(ob: dict) -> float:
    if ob["shape"] == "cylinder":
        return float(ob["radius"])
    return 0.5 * math.hypot(ob["size"][0], ob["size"][1])


def scenario_doc(n: int = 1000, distance: float = 14.0, seed: int = 0) -> dict:
    """The benchmark scenario as a JSON-able document (same arguments -> same document)."""
    rng = np.random.default_rng(seed)
    obs: list[dict] = []

    def add(x: float, y: float) -> None:
        if len(obs) % 2:
            obs.append({"shape": "cylinder", "center": [x, y], "radius": round(float(rng.uniform(0.2, 0.6)), 3),
                        "height": 1.0})  # fmt: skip
        else:
            obs.append({"shape": "box", "center": [x, y],
                        "size": [round(float(rng.uniform(0.3, 1.5)), 3), round(float(rng.uniform(0.3, 1.5)), 3), 1.0],
                        "yaw_deg": round(float(rng.uniform(0.0, 180.0)), 1)})  # fmt: skip

    # a row beside the route: one every 2 m, alternating sides, the nearest surface 1 to 2.5 m from the line
    n_row = min(n, int(distance // 2))
    for i in range(n_row):
        side = 1.0 if i % 2 else -1.0
        add(round(1.5 + 2.0 * i, 3), 0.0)
        r = _bound_radius(obs[-1])
        obs[-1]["center"][1] = round(side * (r + float(rng.uniform(1.0, 2.5))), 3)
    # the rest scattered over ~100 m x 100 m around the route, clear of a 1.6 m corridor along it
    half = 50.0 * math.sqrt(max(n, 1) / 1000.0)
    cx = 0.5 * distance
    while len(obs) < n:
        x = round(float(rng.uniform(cx - half, cx + half)), 3)
        y = round(float(rng.uniform(-half, half)), 3)
        add(x, y)
        r = _bound_radius(obs[-1])
        if -3.0 - r < x < distance + 3.0 + r and abs(y) - r < 1.6 + 1.0:
            obs.pop()
    return {
        "version": 1,
        "goal": {"position": [float(distance), 0.0], "tolerance_m": 0.5},
        "obstacles": obs,
        "max_time_s": max(30.0, 2.5 * distance),
        "fps": 30,
    }


def _route_distance(ob: dict, route: np.ndarray) -> float:
    """Distance from an obstacle's bounding circle to the route polyline (m)."""
    c = np.asarray(ob["center"], dtype=float)
    a, b = route[:-1], route[1:]
    ab = b - a
    t = np.clip(np.sum((c - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-12), 0.0, 1.0)
    q = a + t[:, None] * ab
    return float(np.min(np.hypot(*(q - c).T))) - _bound_radius(ob)


def run_once(doc: dict) -> dict:
    sc = parse_scenario(doc)
    t0 = time.perf_counter()
    sim = Simulation(sc)
    t1 = time.perf_counter()
    res = sim.run()
    t2 = time.perf_counter()
    s = res.summary
    return {
        "setup_s": t1 - t0,
        "loop_s": sim.wall_time,
        "simulate_s": t2 - t0,
        "sim_time_s": sim.step * sim.dt,
        "status": s["status"],
        "message": s["message"],
        "collided": s["collided"],
        "min_clearance_m": s["min_clearance_m"],
        "plan": res.plan,
        "qpos": res.qpos,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--obstacles", type=int, default=1000)
    ap.add_argument("--distance", type=float, default=14.0, help="start-goal distance (m)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true", help="also print the figures as one JSON line")
    args = ap.parse_args()

    full = scenario_doc(args.obstacles, args.distance, args.seed)
    first = run_once(full)
    route = np.asarray(first["plan"], dtype=float).reshape(-1, 2)
    if len(route) < 2:
        route = np.array([[0.0, 0.0], full["goal"]["position"]])
    near = [ob for ob in full["obstacles"] if _route_distance(ob, route) <= NEAR_ROUTE_M]
    docs = {"all": full, "near": dict(full, obstacles=near), "none": dict(full, obstacles=[])}
    runs: dict[str, list[dict]] = {k: [] for k in docs}
    runs["all"].append(first)
    for rep in range(args.repeats):
        for name, doc in docs.items():
            if name == "all" and rep == 0:
                continue
            runs[name].append(run_once(doc))
    same = all(np.array_equal(r["qpos"], runs["all"][0]["qpos"]) for r in runs["all"])

    med = {k: {f: statistics.median(r[f] for r in rs) for f in ("setup_s", "loop_s", "simulate_s")}
           for k, rs in runs.items()}  # fmt: skip
    print(f"dense scene: {len(full['obstacles'])} obstacles over ~{2 * 50.0 * math.sqrt(args.obstacles / 1000):.0f} m "
          f"square, walk {args.distance:g} m to the goal; {len(near)} obstacles within {NEAR_ROUTE_M:g} m of the "
          f"planned route (medians of {args.repeats})")  # fmt: skip
    print(f"{'obstacles':>10} {'status':>8} {'sim s':>6} {'plan+build ms':>14} {'loop RTF':>9} "
          f"{'simulate RTF':>13} {'loop cost / none':>17} {'min clear m':>12}")  # fmt: skip
    none_loop = med["none"]["loop_s"] / runs["none"][0]["sim_time_s"]
    out = {}
    for name in ("all", "near", "none"):
        r0 = runs[name][0]
        st = r0["sim_time_s"]
        m = med[name]
        rtf = st / m["loop_s"]
        ratio = (m["loop_s"] / st) / none_loop
        mc = r0["min_clearance_m"]
        n_obs = len(docs[name]["obstacles"])
        print(f"{n_obs:>10} {r0['status']:>8} {st:>6.1f} {1e3 * m['setup_s']:>14.1f} {rtf:>8.1f}x "
              f"{st / m['simulate_s']:>12.1f}x {ratio:>17.2f} {('-' if mc is None else f'{mc:.2f}'):>12}")  # fmt: skip
        out[name] = {"obstacles": n_obs, "status": r0["status"], "sim_time_s": st, "setup_ms": 1e3 * m["setup_s"],
                     "loop_rtf": rtf, "simulate_rtf": st / m["simulate_s"], "loop_cost_vs_none": ratio,
                     "collided": r0["collided"], "min_clearance_m": mc}  # fmt: skip
    print(f"all-obstacle runs identical to each other: {same}; goal: 1000 obstacles >= 20x real time")
    for name in ("all", "near", "none"):
        print(f"  {name}: {runs[name][0]['message']}")
    if args.json:
        print(json.dumps(out))


if __name__ == "__main__":
    main()
