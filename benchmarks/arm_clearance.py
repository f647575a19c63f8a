"""Do the arms hang clear of the trunk? Straight walks of builds across the range, measured.

    uv run python -m benchmarks.arm_clearance [--seconds 20] [--jobs 2]

Body parts do not collide with each other in the simulation, so nothing but the build keeps the arms out of the
trunk: the trunk's radius grows with girth, and so do the shoulders' widths above the default walker's body-mass index
(anthropometry.body_dimensions). Each build walks straight ahead for ``--seconds`` at a speed it walks easily, with
frames at 100 fps, and from 3 s on ``mujoco.mj_geomDistance`` is taken between each arm's geoms (upper arm, elbow,
forearm, hand) and the trunk, that side's hip sphere and thigh. Printed per build: the least gap (cm; negative:
overlapping) and its pair.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp

from benchmarks.leg_clearance import pair_minima
from walker_addon.core.scenario import parse_scenario
from walker_addon.core.simulation import simulate

# (height m, mass kg, sex, speed m/s)
BUILDS = (
    (1.75, 70.0, "male", 1.3),  # the default walker
    # heavier than the default's body-mass index: their shoulders broadened
    (1.75, 90.0, "male", 1.3),
    (1.75, 120.0, "male", 1.2),
    (1.65, 75.0, "female", 1.2),
    (1.6, 95.0, "female", 1.1),
    # and at the range's corners
    (1.4, 100.0, "male", 1.0),
    (1.4, 120.0, "female", 1.0),
    (2.1, 120.0, "male", 1.4),
    # lighter: as they were
    (1.9, 60.0, "female", 1.3),
    (1.4, 40.0, "male", 1.0),
)
ARM = ("upper_arm", "elbow", "forearm", "hand")


Build = tuple[float, float, str, float]


def run_build(task: tuple[Build, float]) -> tuple[Build, str, float, str]:
    """One build's walk of ``task[1]`` seconds: its outcome, the least gap (m) and that gap's pair of geom kinds."""
    build, seconds = task
    h, mass, sex, speed = build
    doc = {
        "version": 1,
        "walker": {"height_m": h, "mass_kg": mass, "sex": sex, "speed_mps": speed},
        "max_time_s": seconds,
        "fps": 100,
    }
    res = simulate(parse_scenario(doc))
    pairs = [
        (f"{a}-{o}", f"{a}_{s}", o if o == "trunk" else f"{o}_{s}")
        for s in "lr"
        for a in ARM
        for o in ("trunk", "hip", "thigh")
    ]
    best = pair_minima(res, pairs, first_frame=300)
    key = min(best, key=best.__getitem__)
    return build, res.summary["status"], best[key], key


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    seconds = max(4.0, args.seconds)
    with mp.Pool(args.jobs) as pool:
        rows = pool.map(run_build, [(b, seconds) for b in BUILDS])
    print(f"straight walks of {seconds:g} s, frames at 100 fps from 3 s on")
    print("least gap of the arms to the trunk, hips and thighs (cm; negative: overlapping):")
    for (h, mass, sex, speed), status, gap, key in rows:
        bmi = mass / h**2
        print(
            f"  {h:.2f} m {mass:5.1f} kg {sex:6s} (BMI {bmi:4.1f}) at {speed:.1f} m/s  {status:8s} {100 * gap:+5.1f}  {key}"
        )


if __name__ == "__main__":
    main()
