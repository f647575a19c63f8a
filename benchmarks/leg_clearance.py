"""Do the legs pass through each other? The navigation suite's scenarios through the full simulation, measured.

    uv run python -m benchmarks.leg_clearance [--seed 0] [--n 54] [--jobs 2]

Body parts do not collide with each other in the simulation (only with the floor and the obstacles), so only the
controller keeps one leg out of the other (controller.KEEP_OUT, _keep_feet_apart). Each of the first ``--n`` feasible
scenarios of the suite of ``--seed`` is walked with frames at 100 fps, and at every frame ``mujoco.mj_geomDistance``
is taken between each geom of the left leg and each of the right (hip and knee spheres, thigh and shank cylinders,
ankle sphere, sole box; negative: overlapping). Printed: per pair of geom kinds, the deepest overlap over all walks;
below the knee (shank, ankle, sole), how many walks overlap by more than 1 cm and the worst five. Thighs and knees,
soft tissue, are not kept apart: a few cm there is skin pressing on skin.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
from typing import Any

import mujoco
import numpy as np

from walker_addon.core.planner.suite import make_suite
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import simulate

KINDS = ("hip", "thigh", "knee", "shank", "ankle", "sole")
BELOW_KNEE = frozenset(("shank", "ankle", "sole"))


def pair_minima(res, pairs: list[tuple[str, str, str]], first_frame: int = 0) -> dict[str, float]:
    """Per key of ``pairs`` ((key, geom name, geom name), keys may repeat), the smallest distance (m) between the two
    geoms over the result's frames from ``first_frame`` on (``mujoco.mj_geomDistance``; negative: overlapping)."""
    model = res.model()
    data = mujoco.MjData(model)
    ids = [(key, model.geom(a).id, model.geom(b).id) for key, a, b in pairs]
    best: dict[str, float] = {}
    ft = np.zeros(6)
    for q in res.qpos[first_frame:]:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for key, a, b in ids:
            d = mujoco.mj_geomDistance(model, data, a, b, 0.1, ft)
            if d < best.get(key, np.inf):
                best[key] = d
    return best


def closest(res) -> dict[str, float]:
    """Per pair of geom kinds (``"shank-sole"``: a shank of one leg and the sole of the other, either way), the
    smallest distance (m) between the two legs over the result's frames."""
    pairs = [("-".join(sorted((ka, kb))), f"{ka}_l", f"{kb}_r") for ka in KINDS for kb in KINDS]
    return pair_minima(res, pairs)


def is_below_knee(key: str) -> bool:
    """Whether a pair of geom kinds (a key of :func:`closest`) lies below the knee on both legs."""
    return set(key.split("-")) <= BELOW_KNEE


def deepest_below_knee(best: dict[str, float]) -> tuple[float, str]:
    """The smallest distance of :func:`closest`'s pairs below the knee, and its pair."""
    key = min((k for k in best if is_below_knee(k)), key=best.__getitem__)
    return best[key], key


def run_entry(entry: dict[str, Any]) -> dict[str, Any]:
    res = simulate(parse_scenario({**entry["scenario"], "fps": 100}))
    return {"name": entry["name"], "status": res.summary["status"], "closest": closest(res)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--n", type=int, default=54, help="how many of the suite's feasible scenarios")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    entries = [e for e in make_suite(args.seed) if e["feasible"]][: args.n]
    with mp.Pool(args.jobs) as pool:
        rows = pool.map(run_entry, entries)
    overall: dict[str, float] = {}
    for r in rows:
        for k, v in r["closest"].items():
            overall[k] = min(overall.get(k, np.inf), v)
    print(f"{len(rows)} scenarios of the navigation suite (seed {args.seed}), frames at 100 fps")
    print("closest the two legs come, per pair of geom kinds (cm; negative: overlapping):")
    for k, v in sorted(overall.items(), key=lambda kv: kv[1]):
        if v < 0.1:
            print(f"  {k:14s} {100.0 * v:+6.1f}{'   (below the knee)' if is_below_knee(k) else ''}")
    low = sorted((*deepest_below_knee(r["closest"]), r["name"], r["status"]) for r in rows)
    over = [x for x in low if x[0] < -0.01]
    print(f"below the knee, walks overlapping by more than 1 cm: {len(over)} of {len(rows)}")
    for d, key, name, status in low[:5]:
        print(f"  {name:16s} {status:8s} {100.0 * d:+5.1f} cm ({key})")


if __name__ == "__main__":
    main()
