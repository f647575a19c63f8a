"""CONTRACT.md's example scenario with its push varied: which pushes the walk to the goal survives.

    uv run python -m benchmarks.contract_pushes [--forces 200 350] [--times 2.6 2.8 3.0 ...] [--seed 0] [--jobs 2]

The example (the default walker setting off towards a waypoint 18 deg to its left, then round a box to its goal 10.8
m away) keeps its 0.2 s push on the torso, but the push comes at each of ``--times`` (s; the default, ten times from
2.6 to 5 s, is while the walker sets off and steers towards the waypoint), of each of ``--forces`` (N), to the
walker's left (+y, as in the example) and to its right (-y). Prints, per force and direction, reached (r) or fell /
timed out (f) per push time, and the count. The example itself is the push at 3.0 s of 350 N to +y. 40 walks by
default; about 15-30 s on two cores.
"""

from __future__ import annotations

import argparse
import copy
import multiprocessing as mp
import statistics
from typing import Any

from benchmarks.start_bench import CONTRACT_EXAMPLE
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import Simulation

TIMES = (2.6, 2.8, 3.0, 3.1, 3.2, 3.3, 3.4, 3.6, 4.0, 5.0)
FORCES = (200.0, 350.0)


def pushed_example(time_s: float, force_y: float, seed: int = 0) -> dict[str, Any]:
    """The contract's example scenario with its push at ``time_s`` of ``force_y`` N along world y."""
    d = copy.deepcopy(CONTRACT_EXAMPLE)
    d["seed"] = seed
    d["pushes"][0]["time_s"] = time_s
    d["pushes"][0]["force_n"] = [0.0, force_y, 0.0]
    return d


def _run(case: tuple[float, float, int]) -> tuple[tuple[float, float, int], str, float | None]:
    t, f, seed = case
    s = Simulation(parse_scenario(pushed_example(t, f, seed))).run().summary
    return case, s["status"], s["time_to_goal_s"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--forces", type=float, nargs="+", default=list(FORCES), metavar="N")
    ap.add_argument("--times", type=float, nargs="+", default=list(TIMES), metavar="S")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    cases = [(t, d * f, a.seed) for f in a.forces for d in (1.0, -1.0) for t in a.times]
    with mp.Pool(a.jobs) as pool:
        rows = {case: (status, ttg) for case, status, ttg in pool.map(_run, cases)}
    print("push times (s): " + " ".join(f"{t:g}" for t in a.times))
    for f in a.forces:
        for d, name in ((1.0, "+y"), (-1.0, "-y")):
            marks = " ".join("r" if rows[(t, d * f, a.seed)][0] == "reached" else "f" for t in a.times)
            print(f"{name} {f:5.0f} N  {marks}")
    reached = [ttg for status, ttg in rows.values() if status == "reached"]
    line = f"reached {len(reached)}/{len(rows)}"
    if reached:
        line += f"; time to the goal median {statistics.median(reached):.2f} s"
    print(line)


if __name__ == "__main__":
    main()
