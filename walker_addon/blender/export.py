"""Export the character's armature and its baked action with Blender's own exporters (FBX, glTF binary, BVH).

Only the armature is selected for the export; the selection, the active object and the current frame are
restored afterwards.
"""

from __future__ import annotations

from pathlib import Path

import bpy

FORMATS = {"FBX": ".fbx", "GLB": ".glb", "BVH": ".bvh"}
_ADDON_FOR = {"FBX": "io_scene_fbx", "GLB": "io_scene_gltf2", "BVH": "io_anim_bvh"}


class ExportError(RuntimeError):
    pass


def _ensure_exporter(fmt: str) -> None:
    """The exporters are add-ons bundled with Blender, enabled by default; enable one if it was turned off."""
    ops = {
        "FBX": (bpy.ops.export_scene, "fbx"),
        "GLB": (bpy.ops.export_scene, "gltf"),
        "BVH": (bpy.ops.export_anim, "bvh"),
    }
    mod, name = ops[fmt]
    if hasattr(mod, name):
        try:
            getattr(mod, name).get_rna_type()
            return
        except KeyError:
            pass
    import addon_utils

    addon_utils.enable(_ADDON_FOR[fmt], default_set=True)


def frame_range(action: bpy.types.Action) -> tuple[int, int]:
    start, end = action.frame_range
    return int(round(start)), int(round(end))


def export_armature(context: bpy.types.Context, arm_obj: bpy.types.Object, fmt: str, filepath: str) -> Path:
    """Write ``arm_obj`` with its active action to ``filepath`` in ``fmt``; returns the path written."""
    if fmt not in FORMATS:
        raise ExportError(f"unknown format {fmt!r} (one of {', '.join(FORMATS)})")
    ad = arm_obj.animation_data
    action = ad.action if ad is not None else None
    if action is None:
        raise ExportError(f"{arm_obj.name} has no baked action to export (run Bake first)")
    path = Path(bpy.path.abspath(filepath))
    if path.suffix.lower() != FORMATS[fmt]:
        path = path.with_suffix(FORMATS[fmt])
    path.parent.mkdir(parents=True, exist_ok=True)
    _ensure_exporter(fmt)

    view_layer = context.view_layer
    scene = context.scene
    selected = [o for o in view_layer.objects if o.select_get()]
    active = view_layer.objects.active
    frame = scene.frame_current
    mode = arm_obj.mode
    start, end = frame_range(action)
    try:
        if context.object is not None and context.object.mode != "OBJECT":
            bpy.ops.object.mode_set(mode="OBJECT")
        for o in selected:
            o.select_set(False)
        arm_obj.hide_set(False)
        arm_obj.select_set(True)
        view_layer.objects.active = arm_obj
        if fmt == "FBX":
            bpy.ops.export_scene.fbx(
                filepath=str(path),
                use_selection=True,
                object_types={"ARMATURE"},
                add_leaf_bones=False,
                bake_anim=True,
                bake_anim_use_all_actions=False,
                bake_anim_use_nla_strips=False,
                bake_anim_force_startend_keying=True,
                bake_anim_simplify_factor=0.0,
                bake_anim_step=1.0,
                apply_unit_scale=True,
            )
        elif fmt == "GLB":
            kw = {
                "filepath": str(path),
                "export_format": "GLB",
                "use_selection": True,
                "export_animations": True,
                "export_force_sampling": True,
                "export_optimize_animation_size": False,
                "export_frame_range": False,
            }
            props = bpy.ops.export_scene.gltf.get_rna_type().properties
            if "export_animation_mode" in props:
                kw["export_animation_mode"] = "ACTIVE_ACTIONS"
            if "export_def_bones" in props:
                kw["export_def_bones"] = False
            bpy.ops.export_scene.gltf(**kw)
        else:
            bpy.ops.export_anim.bvh(
                filepath=str(path),
                frame_start=start,
                frame_end=end,
                global_scale=1.0,
                rotate_mode="NATIVE",
                root_transform_only=False,
            )
    finally:
        arm_obj.select_set(False)
        for o in selected:
            if o.name in view_layer.objects:
                o.select_set(True)
        view_layer.objects.active = active
        if scene.frame_current != frame:
            scene.frame_set(frame)
        if mode != "OBJECT" and active == arm_obj:
            bpy.ops.object.mode_set(mode=mode)
    if not path.exists():
        raise ExportError(f"the {fmt} exporter wrote nothing to {path}")
    return path
