"""Pictures for docs/user_guide.md, made headless.

    uv run python scripts/make_docs_images.py [--out docs/images]

* ``result.png``: the demo scene (scripts/demo_blend.py) after Generate + Bake, rendered with Workbench from
  a camera above and behind, at the middle of the walk; if this machine cannot render (no GPU context), a
  matplotlib top view of the same result is drawn instead.
* ``panel.png``: the Walker sidebar panel. A true screenshot of Blender's UI is impossible without a window,
  so this is a diagram of the panel's sub-panels and properties drawn with matplotlib from the registered
  PropertyGroup (labels, defaults and units as Blender shows them).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

import bpy  # noqa: E402

PANELS = [
    ("Character", ["character", "height_m", "mass_kg", "sex"], "Build Character"),
    (
        "Gait  [Walk Styles v]",
        ["speed_mps", "step_length_scale", "step_height_m", "arm_swing_scale", "torso_lean_deg"],
        None,
    ),
    ("Target & Obstacles", ["target", "goal_tolerance_m", "obstacles"], None),
    (
        "Generate",
        [
            "max_time_s",
            "use_scene_fps",
            "fps",
            "seed",
            "show_plan",
            "show_path",
            "show_tolerance",
            "show_sensor",
        ],
        "Generate Walk",
    ),
    ("Bake & Export", [], "Bake Walk   |   FBX  GLB  BVH"),
]


def _value(s, p) -> str:
    v = getattr(s, p)
    rna = s.bl_rna.properties[p]
    if rna.type == "POINTER":
        return v.name if v is not None else "-"
    if rna.type == "BOOLEAN":
        return "[x]" if v else "[ ]"
    if rna.type == "ENUM":
        return rna.enum_items[v].name
    unit = {"LENGTH": " m", "MASS": " kg", "VELOCITY": " m/s", "TIME_ABSOLUTE": " s"}.get(rna.unit, "")
    return f"{v:.2f}{unit}" if rna.type == "FLOAT" else str(v)


def panel_png(path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = bpy.context.scene.walker
    rows = sum(len(p) + (2 if b else 1) for _, p, b in PANELS) + 1
    fig, ax = plt.subplots(figsize=(4.2, 0.27 * rows))
    ax.set_xlim(0, 1)
    ax.set_ylim(rows, 0)
    ax.axis("off")
    fig.patch.set_facecolor("#303030")
    y = 0.6
    ax.text(0.02, y, "Walker", color="white", weight="bold", fontsize=10, va="center")
    y += 1
    for title, props, button in PANELS:
        ax.add_patch(plt.Rectangle((0.0, y - 0.5), 1.0, 1.0, color="#3d3d3d"))
        ax.text(0.03, y, "v " + title, color="white", fontsize=8.5, va="center", weight="bold")
        y += 1
        for p in props:
            rna = s.bl_rna.properties[p]
            ax.text(0.45, y, rna.name, color="#bbbbbb", fontsize=7.5, va="center", ha="right")
            ax.add_patch(plt.Rectangle((0.48, y - 0.38), 0.5, 0.76, color="#545454"))
            ax.text(0.5, y, _value(s, p), color="white", fontsize=7.5, va="center")
            y += 1
        if button:
            ax.add_patch(plt.Rectangle((0.05, y - 0.4), 0.9, 0.8, color="#5a6f8f"))
            ax.text(0.5, y, button, color="white", fontsize=7.5, va="center", ha="center")
            y += 1
    fig.savefig(path, dpi=130, bbox_inches="tight", facecolor=fig.get_facecolor())
    plt.close(fig)


def result_png(path: Path, res) -> str:
    scene = bpy.context.scene
    scene.frame_set((scene.frame_start + scene.frame_end) // 2)
    cam_data = bpy.data.cameras.new("DocsCamera")
    cam = bpy.data.objects.new("DocsCamera", cam_data)
    scene.collection.objects.link(cam)
    cam.location = (-3.0, -7.0, 7.0)
    cam.rotation_euler = (math.radians(55), 0.0, math.radians(-25))
    cam_data.lens = 28
    scene.camera = cam
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.shading.color_type = "MATERIAL"
    scene.render.resolution_x, scene.render.resolution_y = 1280, 720
    scene.render.filepath = str(path)
    try:
        bpy.ops.render.render(write_still=True)
        if path.exists():
            return "Workbench render"
    except RuntimeError as e:
        print(f"render failed ({e}); drawing a top view instead")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    coll = bpy.data.collections["Obstacles"]
    from walker_addon.blender import scene_reader

    for ob in scene_reader.read_obstacles(coll, bpy.context.evaluated_depsgraph_get()):
        from walker_addon.core import scenario as sc

        if isinstance(ob, sc.CylinderObstacle):
            ax.add_patch(plt.Circle(ob.center, ob.radius, color="grey"))
        elif isinstance(ob, sc.BoxObstacle):
            c, (sx, sy, _), a = ob.center, ob.size, math.radians(ob.yaw_deg)
            pts = [
                (c[0] + x * math.cos(a) - y * math.sin(a), c[1] + x * math.sin(a) + y * math.cos(a))
                for x, y in ((-sx / 2, -sy / 2), (sx / 2, -sy / 2), (sx / 2, sy / 2), (-sx / 2, sy / 2))
            ]
            ax.add_patch(plt.Polygon(pts, color="grey"))
        else:
            ax.add_patch(plt.Polygon(ob.points, color="grey"))
    if len(res.plan):
        ax.plot(res.plan[:, 0], res.plan[:, 1], "--", color="tab:blue", label="plan")
    ax.plot(res.com[:, 0], res.com[:, 1], color="tab:orange", label="walked (centre of mass)")
    for side, col in (("l", "tab:green"), ("r", "tab:red")):
        k = res.body_index(f"foot_{side}")
        on = res.foot_contact[:, 0 if side == "l" else 1]
        ax.plot(
            res.body_xpos[on, k, 0],
            res.body_xpos[on, k, 1],
            ".",
            ms=2,
            color=col,
            label=f"foot {side} on ground",
        )
    ax.set_aspect("equal")
    ax.legend(loc="upper left", fontsize=7)
    ax.set_title("Demo scene, top view (x forward, metres)")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return "matplotlib top view"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "images"))
    ap.add_argument("--max-time", type=float, default=12.0)
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    import demo_blend

    from walker_addon.blender import operators

    demo_blend.build_scene(args.max_time)
    bpy.ops.walker.generate()
    bpy.ops.walker.bake()
    res = operators.kept_run(bpy.context.scene).result
    panel_png(out / "panel.png")
    how = result_png(out / "result.png", res)
    print(f"wrote {out / 'panel.png'} (diagram) and {out / 'result.png'} ({how})")
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    os._exit(code)
