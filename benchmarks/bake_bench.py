"""Bake speed: the fast path (keyframe_points.add + foreach_set) against per-key keyframe_insert, same data.

    uv run python benchmarks/bake_bench.py [--seconds 20] [--fps 30]

Builds the character in a headless bpy, makes a body trajectory of the given length (the walker's joints
swinging, its root moving: the same arrays a Result holds), converts it to bone channels once, then times
writing those channels into a new action both ways and prints the ratio.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bpy  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from walker_addon.blender import bake, character_objects  # noqa: E402
from walker_addon.core import character  # noqa: E402
from walker_addon.core.scenario import WalkerParams  # noqa: E402


def trajectory(n: int, fps: int) -> tuple[list[str], np.ndarray, np.ndarray]:
    """(names, body_xpos (n, nbody, 3), body_xquat (n, nbody, 4)) of a swinging, advancing walker."""
    model = character.build_model(WalkerParams())
    data = mujoco.MjData(model)
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, i) or "world" for i in range(model.nbody)]
    xpos = np.zeros((n, model.nbody, 3))
    xquat = np.zeros((n, model.nbody, 4))
    phase = np.linspace(0.0, 1.0, model.nq - 7)
    for i in range(n):
        t = i / fps
        data.qpos[0] = 1.2 * t
        data.qpos[7:] = 0.4 * np.sin(2 * math.pi * (t + phase))
        mujoco.mj_kinematics(model, data)
        xpos[i], xquat[i] = data.xpos, data.xquat
    return names, xpos, xquat


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--fps", type=int, default=30)
    args = ap.parse_args()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    n = int(args.seconds * args.fps) + 1
    arm = character_objects.build_character(bpy.context, WalkerParams())
    names, xpos, xquat = trajectory(n, args.fps)
    poses = bake.bone_poses(arm, names, xpos, xquat)
    frames = 1 + np.arange(n, dtype=float)
    n_keys = n * (4 * len(poses.bones) + 3)

    t0 = time.perf_counter()
    bake.bake_action(arm, poses, frames, "fast")
    fast = time.perf_counter() - t0
    t0 = time.perf_counter()
    bake.bake_action_keyframe_insert(arm, poses, frames, "slow")
    slow = time.perf_counter() - t0

    api = "slotted actions" if bake.uses_slotted_actions() else "legacy Action.fcurves"
    print(f"Blender {bpy.app.version_string}, {api}")
    print(f"{n} frames x {len(poses.bones)} bones = {n_keys} keys")
    print(
        f"fast path (keyframe_points.add + foreach_set): {fast * 1000:8.1f} ms  ({n_keys / fast:,.0f} keys/s)"
    )
    print(
        f"per-key keyframe_insert:                       {slow * 1000:8.1f} ms  ({n_keys / slow:,.0f} keys/s)"
    )
    print(f"speed ratio: {slow / fast:.0f}x")


if __name__ == "__main__":
    main()
