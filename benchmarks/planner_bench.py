"""Benchmark of the navigation layer: `uv run python benchmarks/planner_bench.py [--quick]`.

Prints: planning time for 10 / 100 / 1000 obstacles (median of repeats), the cost of one Navigator.command()
with 10 vs 1000 obstacles, and the kinematic (unicycle) suite figures per category.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from walker_addon.core.navigation import HARD_MARGIN_M, PLAN_MARGIN_M, PREFER_RATIO  # noqa: E402
from walker_addon.core.planner import (  # noqa: E402
    Navigator,
    ObstacleMap,
    WalkerLimits,
    half_width_for_height,
    plan_route,
)
from walker_addon.core.planner.suite import CATEGORIES, run_suite  # noqa: E402
from walker_addon.core.scenario import BoxObstacle, CylinderObstacle  # noqa: E402


def random_field(n: int, seed: int = 0, density_side: float = 3.0, keep_clear=()):
    """n obstacles (half boxes, half cylinders) uniformly in a square of side ~ sqrt(n) * density_side,
    none within 2.5 m of the points in ``keep_clear``."""
    rng = np.random.default_rng(seed)
    side = math.sqrt(n) * density_side + 6.0
    obs = []
    while len(obs) < n:
        c = (float(rng.uniform(2.0, side - 2.0)), float(rng.uniform(2.0, side - 2.0)))
        if any(math.hypot(c[0] - p[0], c[1] - p[1]) < 2.5 for p in keep_clear):
            continue
        if len(obs) % 2:
            obs.append(CylinderObstacle(c, float(rng.uniform(0.2, 0.6))))
        else:
            obs.append(BoxObstacle(c, (float(rng.uniform(0.3, 1.5)), float(rng.uniform(0.3, 1.5)), 1.0),
                                   float(rng.uniform(0, 180))))  # fmt: skip
    return obs, side


# planned as the simulation plans a 1.75 m walker (walker_addon.core.navigation): half-width 0.25 m + 0.2 m,
# down to + 0.1 m in gaps that would cost a long detour
_HW = half_width_for_height(1.75)
SIM_PLANNING = {
    "clearance_m": _HW + PLAN_MARGIN_M,
    "hard_clearance_m": _HW + HARD_MARGIN_M,
    "prefer_ratio": PREFER_RATIO,
    "body_radius_m": _HW,
}


def bench_planning(repeats: int) -> None:
    print("== planning as the simulation plans (clearance 0.45 m, hard 0.35 m; start and goal at opposite")
    print("   corners of a random field; median of repeats)")
    print(f"{'obstacles':>10} {'map build ms':>13} {'first plan ms':>14} {'total ms':>9} {'replan ms':>10} "
          f"{'route m':>8} {'straight m':>11}")  # fmt: skip
    for n in (10, 100, 1000):
        obs, side = random_field(n)
        builds, plans, totals, replans = [], [], [], []
        reps = repeats if n < 1000 else max(1, repeats // 3)
        res = None
        for _ in range(reps):
            t0 = time.perf_counter()
            omap = ObstacleMap(obs)
            t1 = time.perf_counter()
            res = plan_route((0.0, 0.0), 0.0, (side, side), [], omap, **SIM_PLANNING)
            t2 = time.perf_counter()
            plan_route(
                (0.0, side), 0.0, (side, 0.0), [], omap, **SIM_PLANNING
            )  # replan on the same (cached) map
            t3 = time.perf_counter()
            builds.append(t1 - t0)
            plans.append(t2 - t1)
            totals.append(t2 - t0)
            replans.append(t3 - t2)
        assert res is not None and res.ok, res.message if res else ""
        print(f"{n:>10} {1e3 * statistics.median(builds):>13.1f} {1e3 * statistics.median(plans):>14.1f} "
              f"{1e3 * statistics.median(totals):>9.1f} {1e3 * statistics.median(replans):>10.1f} "
              f"{res.length_m:>8.1f} {math.hypot(side, side):>11.1f}")  # fmt: skip


def _drive(nav: Navigator, omap: ObstacleMap, steps: int, dt: float = 0.05) -> list[float]:
    lim = nav.lim
    x = y = th = v = w = 0.0
    times = []
    for k in range(steps):
        t0 = time.perf_counter()
        cmd = nav.command(k * dt, x, y, th, v)
        times.append(time.perf_counter() - t0)
        if cmd.done:
            break
        v += max(-lim.accel * dt, min(lim.accel * dt, cmd.speed_mps - v))
        w = cmd.yaw_rate_rps
        x += v * math.cos(th) * dt
        y += v * math.sin(th) * dt
        th += w * dt
    return times


def bench_command() -> None:
    print("== Navigator.command() cost (20 Hz, 30 s of walking or until the goal)")
    lim = WalkerLimits()
    # (a) the same scene near the walker, plus far obstacles up to the total
    near, _ = random_field(10, seed=1, keep_clear=[(0.0, 0.0), (16.0, 16.0)])
    rows = []
    for label, obs in (
        ("10 (local scene)", near),
        (
            "1000 (same + 990 far)",
            near
            + [CylinderObstacle((200.0 + 2.0 * (i % 33), 200.0 + 2.0 * (i // 33)), 0.4) for i in range(990)],
        ),  # fmt: skip
    ):
        omap = ObstacleMap(obs)
        goal = (16.0, 16.0)
        res = plan_route((0, 0), 0.0, goal, [], omap, 0.4)
        assert res.ok, res.message
        nav = Navigator(res, goal, 0.5, omap, lim)
        ts = _drive(nav, omap, 600)
        rows.append((label, ts))
    # (b) the same obstacle density everywhere, 10 vs 1000 obstacles
    for n in (10, 1000):
        goal = (12.0, 12.0)
        obs, side = random_field(n, seed=2, keep_clear=[(0.0, 0.0), goal])
        omap = ObstacleMap(obs)
        res = plan_route((0, 0), 0.0, goal, [], omap, 0.4)
        assert res.ok, res.message
        nav = Navigator(res, goal, 0.5, omap, lim)
        rows.append((f"{n} (same density)", _drive(nav, omap, 600)))
    print(f"{'obstacles':>24} {'calls':>6} {'median us':>10} {'p95 us':>8}")
    for label, ts in rows:
        ts_sorted = sorted(ts)
        p95 = ts_sorted[int(0.95 * (len(ts_sorted) - 1))]
        print(f"{label:>24} {len(ts):>6} {1e6 * statistics.median(ts):>10.0f} {1e6 * p95:>8.0f}")


def bench_suite() -> None:
    print("== kinematic (unicycle) closed-loop suite, per category")
    t0 = time.perf_counter()
    res = run_suite()
    wall = time.perf_counter() - t0
    print(f"{'category':>16} {'n':>3} {'reached %':>10} {'collisions':>10} {'ratio med':>10} {'ratio max':>10} "
          f"{'body max':>9} {'min clear m':>11} {'plan ms max':>11} {'unreachable ok':>14}")  # fmt: skip
    for cat in CATEGORIES:
        rs = [r for r in res if r["category"] == cat]
        if not rs:
            continue
        feas = [r for r in rs if r["feasible"]]
        infeas = [r for r in rs if not r["feasible"]]
        reached = [r for r in feas if r["reached"] and not r["collided"]]
        ratios = [r["ratio"] for r in reached]
        body = [r["ratio_body"] for r in reached]
        cl = [r["min_clearance_m"] for r in feas if math.isfinite(r["min_clearance_m"])]
        unreach = f"{sum(not r['plan_ok'] for r in infeas)}/{len(infeas)}" if infeas else "-"
        pct = f"{100.0 * len(reached) / len(feas):.0f}" if feas else "-"
        print(f"{cat:>16} {len(rs):>3} {pct:>10} {sum(r['collided'] for r in rs):>10} "
              f"{(statistics.median(ratios) if ratios else float('nan')):>10.3f} "
              f"{(max(ratios) if ratios else float('nan')):>10.3f} {(max(body) if body else float('nan')):>9.3f} "
              f"{(min(cl) if cl else float('nan')):>11.2f} "
              f"{1e3 * max(r['plan_time_s'] for r in rs):>11.1f} {unreach:>14}")  # fmt: skip
    feas = [r for r in res if r["feasible"]]
    ok = [r for r in feas if r["reached"] and not r["collided"]]
    print(f"total: {len(ok)}/{len(feas)} feasible reached without collision "
          f"({100.0 * len(ok) / len(feas):.1f} %), "
          f"{sum(not r['plan_ok'] for r in res if not r['feasible'])}/{sum(not r['feasible'] for r in res)} "
          f"unreachable reported; suite wall time {wall:.1f} s")  # fmt: skip
    print("ratio = walked length / shortest route on the map inflated by the planning clearance (0.4 m);")
    print("body = walked length / shortest route keeping only the half-width (0.25 m) from every surface;")
    print("collision = the walker disk (half-width 0.25 m) overlapping a real footprint.")
    for r in res:
        if r["feasible"] and not (r["reached"] and not r["collided"]):
            print(f"  FAILED {r['name']}: reached={r['reached']} collided={r['collided']} {r['message']}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    args = ap.parse_args()
    bench_planning(3 if args.quick else 9)
    bench_command()
    bench_suite()


if __name__ == "__main__":
    main()
