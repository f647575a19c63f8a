"""Headless demo: a scene with the walker, a target and obstacles; generate, bake, save and export.

    uv run python scripts/demo_blend.py [--out out] [--max-time 25]

Writes ``out/demo.blend`` (character, target, an "Obstacles" collection of meshes, the plan and walked path,
the baked action) and ``out/demo.glb`` / ``out/demo.fbx`` (the armature and its walk).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

# isort: off
import bpy  # noqa: E402  (first: importing bpy sets up Blender's own modules such as bmesh)
import bmesh  # noqa: E402
# isort: on


def _link(obj, coll) -> None:
    for c in list(obj.users_collection):
        c.objects.unlink(obj)
    coll.objects.link(obj)


def _l_shape(name: str, outline, height: float):
    bm = bmesh.new()
    n = len(outline)
    vs = [bm.verts.new((x, y, 0.0)) for x, y in outline] + [bm.verts.new((x, y, height)) for x, y in outline]
    bm.faces.new(vs[:n][::-1])
    bm.faces.new(vs[n:])
    for i in range(n):
        j = (i + 1) % n
        bm.faces.new((vs[i], vs[j], vs[n + j], vs[n + i]))
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    return bpy.data.objects.new(name, mesh)


def build_scene(max_time_s: float) -> None:
    import walker_addon

    bpy.ops.wm.read_factory_settings(use_empty=True)
    walker_addon.register()
    scene = bpy.context.scene
    scene.render.fps = 30
    s = scene.walker
    s.max_time_s = max_time_s
    bpy.ops.walker.build_character()
    arm = s.character
    arm.location = (0.0, 0.0, 0.0)
    arm.rotation_euler = (0.0, 0.0, math.radians(90.0))  # front (-Y) turned to face +x
    s.target.location = (8.0, 1.5, 0.0)

    coll = bpy.data.collections.new("Obstacles")
    scene.collection.children.link(coll)
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(3.5, 0.3, 0.5))
    box = bpy.context.object
    box.name = "Crate"
    box.scale = (0.8, 1.2, 1.0)
    box.rotation_euler.z = math.radians(20.0)
    _link(box, coll)
    bpy.ops.mesh.primitive_cylinder_add(radius=0.35, depth=1.6, location=(5.8, 2.4, 0.8))
    bpy.context.object.name = "Pillar"
    _link(bpy.context.object, coll)
    wall = _l_shape("Corner Wall", [(0, 0), (1.6, 0), (1.6, 0.3), (0.3, 0.3), (0.3, 1.4), (0, 1.4)], 1.1)
    wall.location = (5.5, -1.8, 0.0)
    coll.objects.link(wall)
    s.obstacles = coll

    bpy.ops.mesh.primitive_plane_add(size=30.0, location=(4.0, 0.0, 0.0))
    bpy.context.object.name = "Ground"
    bpy.context.view_layer.update()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "out"))
    ap.add_argument("--max-time", type=float, default=25.0)
    args = ap.parse_args()
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    build_scene(args.max_time)
    s = bpy.context.scene.walker
    if bpy.ops.walker.generate() != {"FINISHED"}:
        return 1
    print(s.last_status)
    bpy.ops.walker.bake()
    bpy.ops.wm.save_as_mainfile(filepath=str(out / "demo.blend"))
    bpy.ops.walker.export(format="GLB", filepath=str(out / "demo.glb"))
    bpy.ops.walker.export(format="FBX", filepath=str(out / "demo.fbx"))
    for name in ("demo.blend", "demo.glb", "demo.fbx"):
        print(f"wrote {out / name} ({(out / name).stat().st_size / 1024:.0f} KiB)")
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # Some bpy builds hang or crash while tearing the interpreter down; everything is written by now.
    os._exit(code)
