"""Top-down map of a result (PNG): obstacles, inflated margins, plan, walked centre-of-mass path, footprints,
goal. Uses matplotlib (a command-line extra; the Blender extension never imports this module)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def _footprint(ob: dict) -> np.ndarray:
    if ob["shape"] == "box":
        sx, sy = ob["size"][0] / 2, ob["size"][1] / 2
        yaw = math.radians(ob.get("yaw_deg", 0.0))
        c, s = math.cos(yaw), math.sin(yaw)
        pts = np.array([[-sx, -sy], [sx, -sy], [sx, sy], [-sx, sy]])
        return pts @ np.array([[c, s], [-s, c]]) + np.asarray(ob["center"])
    if ob["shape"] == "cylinder":
        a = np.linspace(0, 2 * math.pi, 48, endpoint=False)
        return np.asarray(ob["center"]) + ob["radius"] * np.c_[np.cos(a), np.sin(a)]
    return np.asarray(ob["points"], dtype=float)


def plot_result(result, path: str | Path, inflate_m: float | None = None) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    sc = result.meta["scenario"]
    fig, ax = plt.subplots(figsize=(8, 6), dpi=110)
    infl = inflate_m if inflate_m is not None else result.meta.get("plan_clearance_m", 0.35)
    for ob in sc.get("obstacles", []):
        pts = _footprint(ob)
        if ob["shape"] == "cylinder":
            c = np.asarray(ob["center"])
            ax.add_patch(plt.Circle(c, ob["radius"] + infl, color="tab:orange", alpha=0.15, lw=0))
        else:
            ax.add_patch(
                Polygon(
                    pts, closed=True, fc="none", ec="tab:orange", lw=infl * 40, alpha=0.15, joinstyle="round"
                )
            )
        ax.add_patch(Polygon(pts, closed=True, fc="0.45", ec="0.2", lw=1))
    plan = np.asarray(result.plan)
    if len(plan) > 1:
        ax.plot(plan[:, 0], plan[:, 1], "--", color="tab:blue", lw=1.5, label="plan")
    com = result.com
    ax.plot(com[:, 0], com[:, 1], "-", color="tab:green", lw=2, label="centre of mass")
    # footprints: where each foot was planted (the frame of each touch-down)
    fc = result.foot_contact
    fp = result.foot_pos
    for s, col in ((0, "tab:red"), (1, "tab:purple")):
        td = np.nonzero(fc[1:, s] & ~fc[:-1, s])[0] + 1
        if len(td):
            ax.plot(
                fp[td, s, 0],
                fp[td, s, 1],
                "s",
                ms=3,
                color=col,
                label="left foot" if s == 0 else "right foot",
            )
    st = sc["start"]["position"]
    ax.plot(*st, "k^", ms=8, label="start")
    if sc.get("goal"):
        g = sc["goal"]
        ax.add_patch(plt.Circle(g["position"], g["tolerance_m"], color="gold", alpha=0.4))
        ax.plot(*g["position"], "*", color="goldenrod", ms=14, label="goal")
    for w in sc.get("waypoints", []):
        ax.plot(*w, "o", color="goldenrod", ms=6)
    s = result.summary
    ax.set_title(f"{s.get('status')}: {s.get('message')}", fontsize=9)
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="best", fontsize=7)
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp.png")
    fig.savefig(tmp)
    plt.close(fig)
    tmp.replace(path)
    return path
