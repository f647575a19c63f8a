"""Pushes on a walk: which ones it survives, by force, direction and phase of the step.

    uv run python -m benchmarks.push_grid [--height 1.75] [--speed 1.3] [--at 9.0] [--along y|x]
                                          [--forces 100 150 200] [--route none|goal|curve|spot] [--radius 5]
                                          [--jobs 2]

Each walk gets one 0.2 s push on the torso, of 100, 150 or 200 N (``--forces``), at one of four times 0.15 s apart
starting at ``--at`` seconds (so at four phases of a step), and walks on for 6 s. ``--along y`` (the default):
sideways, from the right (+y, pushing to the left) or the left (-y); ``--along x``: from behind (+x, pushing the
walker forwards, along its walk) or from the front (-x). Prints a grid of survived (s) and fell (f), and the count.
24 walks; about 30 s on two cores.

``--route`` (the walk): ``none`` (the default), straight ahead with no goal, so nothing steers; ``goal``, straight
towards a goal 60 m ahead, so the navigator steers back towards its route after the push, as in every walk to a
goal; ``curve``, 5 m straight and then round a circle of ``--radius`` m to the left (waypoints every 20 deg), so the
push comes while turning; ``spot``, a goal 4 m behind, turned to on the spot from standing (the default walker turns
from about 1.0 to 3.9 s; ``--at`` is then 2 s unless given). With a route the push is in the walker's own frame at
its time (its heading then, read off the same walk unpushed).
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp
from typing import Any

import numpy as np

from benchmarks.walk_matrix import check_walker, walker_doc
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import simulate

FORCES = (100.0, 150.0, 200.0)
PHASES = 4
SPACING_S = 0.15


def route_doc(height: float, speed: float, route: str, radius: float, max_time_s: float) -> dict[str, Any]:
    """The scenario of the walk, unpushed: ``route`` "none", "goal", "curve" or "spot" (see the module's
    docstring)."""
    doc: dict[str, Any] = {"version": 1, "walker": walker_doc(height, speed), "max_time_s": max_time_s}
    if route == "goal":
        doc["goal"] = {"position": [60.0, 0.0]}
    elif route == "spot":
        doc["goal"] = {"position": [-4.0, 0.3], "tolerance_m": 0.4}
    elif route == "curve":
        pts = [
            [round(5.0 + radius * math.sin(a), 3), round(radius - radius * math.cos(a), 3)]
            for a in (math.radians(d) for d in range(20, 341, 20))
        ]
        doc["waypoints"] = pts[:-1]
        doc["goal"] = {"position": pts[-1], "tolerance_m": 0.4}
    return doc


def headings(height: float, speed: float, route: str, radius: float, times: list[float]) -> list[float]:
    """The walker's heading (rad; its torso's yaw) at each of ``times`` in the same walk unpushed."""
    res = simulate(parse_scenario(route_doc(height, speed, route, radius, max(times) + 0.1)))
    out = []
    for t in times:
        i = int(np.abs(res.frame_time - t).argmin())  # the frame nearest t
        w, x, y, z = (float(v) for v in res.qpos[i, 3:7])
        out.append(math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))
    return out


def run_push(case: tuple[float, float, float, str, float, str, float, float]) -> bool:
    """One pushed walk; True when it did not fall. ``side``: "+y", "-y", "+x" or "-x", in the frame turned by
    ``yaw`` (rad) from the world's."""
    height, speed, t, side, force, route, radius, yaw = case
    f = force if side[0] == "+" else -force
    c, s = math.cos(yaw), math.sin(yaw)
    ux, uy = (c, s) if side[1] == "x" else (-s, c)  # the push's direction in the world
    scenario = route_doc(height, speed, route, radius, t + 6.0)
    scenario["pushes"] = [{"time_s": t, "body": "torso", "force_n": [f * ux, f * uy, 0.0], "duration_s": 0.2}]
    return simulate(parse_scenario(scenario)).summary["status"] != "fell"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--height", type=float, default=1.75)
    ap.add_argument("--speed", type=float, default=1.3)
    ap.add_argument("--at", type=float, help="time of the first push (s; 9, or 2 with --route spot)")
    ap.add_argument(
        "--along", choices=("y", "x"), default="y", help="y: sideways; x: from behind and the front"
    )
    ap.add_argument("--forces", type=float, nargs="+", default=list(FORCES), metavar="N")
    ap.add_argument(
        "--route", choices=("none", "goal", "curve", "spot"), default="none",
        help="none: straight, nothing steers; goal: towards a goal 60 m ahead; curve: round a circle; "
        "spot: turning on the spot",
    )  # fmt: skip
    ap.add_argument("--radius", type=float, default=5.0, help="the curve's radius (m)")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    check_walker(ap, args.height, args.speed)
    if any(f <= 0.0 for f in args.forces):
        ap.error("--forces: each force must be above 0 N (the direction is --along's)")
    if not 2.0 <= args.radius <= 50.0:
        ap.error("--radius: the curve's radius must be 2-50 m")
    at = args.at if args.at is not None else (2.0 if args.route == "spot" else 9.0)
    if at < 0.0:
        ap.error("--at: the first push's time must be 0 s or later")
    times = [at + i * SPACING_S for i in range(PHASES)]
    sides = ("+y", "-y") if args.along == "y" else ("+x", "-x")
    forces = tuple(args.forces)
    route, radius = args.route, args.radius
    yaws = [0.0] * len(times) if route == "none" else headings(args.height, args.speed, route, radius, times)
    cases = [
        (args.height, args.speed, t, side, f, route, radius, yaw)
        for side in sides
        for f in forces
        for t, yaw in zip(times, yaws, strict=True)
    ]
    with mp.Pool(args.jobs) as pool:
        ok = pool.map(run_push, cases)
    where = {
        "none": "",
        "goal": "; towards a goal",
        "curve": f"; round a circle of {radius:g} m",
        "spot": "; turning on the spot",
    }[route]
    heads = ", ".join(f"{math.degrees(y):.0f}" for y in yaws)
    print(
        f"{args.height:.2f} m at {args.speed:.2f} m/s{where}; pushes of 0.2 s at "
        + ", ".join(f"{t:.2f}" for t in times)
        + " s"
        + ("" if route == "none" else f" (headings {heads} deg)")
    )
    for i, (side, f) in enumerate((s, f) for s in sides for f in forces):
        row = ok[i * PHASES : (i + 1) * PHASES]
        print(f"{side} {f:5.0f} N  " + " ".join("s" if x else "f" for x in row))
    print(f"survived {sum(ok)}/{len(ok)}")


if __name__ == "__main__":
    main()
