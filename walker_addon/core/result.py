"""Result: what a simulation produced, saved as NPZ (CONTRACT.md "Result file"), loaded, and replayed."""

from __future__ import annotations

import io
import json
import os
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

ARRAY_KEYS = (
    "model_mjb",
    "qpos0",
    "qvel0",
    "ctrl",
    "pushes",
    "frame_time",
    "frame_step",
    "qpos",
    "qvel",
    "body_xpos",
    "body_xquat",
    "foot_contact",
    "foot_pos",
    "com",
    "plan",
)


@dataclass
class Result:
    """Arrays (shapes in CONTRACT.md), plus ``meta`` and ``summary`` dicts.

    ``frame_step`` (n_frames,) int64: the number of physics steps before each frame (an addition to the
    contract; ``frame_time == frame_step * timestep``). ``foot_pos`` (n_frames, 2, 3): left and right
    ankle joint centres. ``qvel`` (n_frames, nv): velocities at each frame.
    """

    model_mjb: np.ndarray
    qpos0: np.ndarray
    qvel0: np.ndarray
    ctrl: np.ndarray
    pushes: np.ndarray
    frame_time: np.ndarray
    frame_step: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    body_xpos: np.ndarray
    body_xquat: np.ndarray
    foot_contact: np.ndarray
    foot_pos: np.ndarray
    com: np.ndarray
    plan: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)
    summary: dict[str, Any] = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        return int(self.frame_time.shape[0])

    def model(self) -> mujoco.MjModel:
        return model_from_bytes(self.model_mjb)

    def body_index(self, name: str) -> int:
        return list(self.meta["body_names"]).index(name)

    def save(self, path: str | Path) -> Path:
        """Write atomically: a temporary file in the same folder, renamed over ``path`` when complete."""
        path = Path(path)
        arrays = {k: np.asarray(getattr(self, k)) for k in ARRAY_KEYS}
        arrays["meta_json"] = np.array(json.dumps(self.meta, sort_keys=True))
        stored = {k: v for k, v in self.summary.items() if k not in WALL_CLOCK_KEYS}
        arrays["summary_json"] = np.array(json.dumps(stored, sort_keys=True))
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".walker-", suffix=".npz", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as f:
                _write_npz(f, arrays)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return path


# Wall-clock figures differ from run to run; they are printed and written to --summary, but kept out of the
# result file so that the same scenario always gives the same file, byte for byte.
WALL_CLOCK_KEYS = ("wall_time_s", "real_time_factor")


def _write_npz(f, arrays: dict[str, np.ndarray]) -> None:
    """Like ``np.savez_compressed`` but reproducible: fixed timestamps and order in the zip."""
    with zipfile.ZipFile(f, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for name in sorted(arrays):
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.asanyarray(arrays[name]), allow_pickle=False)
            z.writestr(info, buf.getvalue())


def model_to_bytes(model: mujoco.MjModel) -> np.ndarray:
    raw = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, raw)
    return raw


def model_from_bytes(data: np.ndarray) -> mujoco.MjModel:
    with tempfile.NamedTemporaryFile(suffix=".mjb", delete=False) as f:
        f.write(np.asarray(data, dtype=np.uint8).tobytes())
        name = f.name
    try:
        return mujoco.MjModel.from_binary_path(name)
    finally:
        os.unlink(name)


class ResultFileError(ValueError):
    pass


def load_result(path: str | Path) -> Result:
    p = Path(path)
    if not p.is_file():
        raise ResultFileError(f"result file not found: {p}")
    try:
        with np.load(p, allow_pickle=False) as z:
            missing = [k for k in (*ARRAY_KEYS, "meta_json", "summary_json") if k not in z.files]
            if missing:
                raise ResultFileError(f"{p}: not a walker result (missing {', '.join(missing)})")
            kw = {k: z[k] for k in ARRAY_KEYS}
            meta = json.loads(str(z["meta_json"]))
            summary = json.loads(str(z["summary_json"]))
    except ResultFileError:
        raise
    except Exception as e:  # zipfile / format errors
        raise ResultFileError(f"{p}: cannot read as a result file ({e})") from None
    return Result(**kw, meta=meta, summary=summary)


@dataclass
class ReplayReport:
    identical: bool
    frames_compared: int
    max_abs_diff: float
    first_mismatch_frame: int | None


def replay(result: Result) -> ReplayReport:
    """Re-run the recorded model with the recorded controls and pushes from the recorded initial state and
    compare every frame's qpos with the recording, bit for bit."""
    model = result.model()
    data = mujoco.MjData(model)
    data.qpos[:] = result.qpos0
    data.qvel[:] = result.qvel0
    n_steps = result.ctrl.shape[0]
    pushes = np.asarray(result.pushes, dtype=float).reshape(-1, 9)
    frame_step = result.frame_step.astype(np.int64)
    fi = 0
    max_diff = 0.0
    first_bad: int | None = None
    compared = 0

    def compare(i_frame: int) -> None:
        nonlocal max_diff, first_bad, compared
        d = float(np.max(np.abs(data.qpos - result.qpos[i_frame]))) if model.nq else 0.0
        compared += 1
        if not np.array_equal(data.qpos, result.qpos[i_frame]):
            max_diff = max(max_diff, d)
            if first_bad is None:
                first_bad = i_frame

    while fi < len(frame_step) and frame_step[fi] == 0:
        compare(fi)
        fi += 1
    # change points: steps where the applied external forces change
    for k in range(n_steps):
        data.ctrl[:] = result.ctrl[k]
        data.xfrc_applied[:] = 0.0
        for row in pushes:
            if row[1] <= k <= row[2]:
                data.xfrc_applied[int(row[0]), :3] += row[3:6]
                data.xfrc_applied[int(row[0]), 3:] += row[6:9]
        mujoco.mj_step(model, data)
        while fi < len(frame_step) and frame_step[fi] == k + 1:
            compare(fi)
            fi += 1
    return ReplayReport(first_bad is None and compared == len(frame_step), compared, max_diff, first_bad)
