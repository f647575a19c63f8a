"""The 3D Viewport sidebar tab "Walker": Character, Gait, Target & Obstacles, Generate, Bake & Export."""

from __future__ import annotations

import bpy

from . import character_objects


class _WalkerPanel:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Walker"


class WALKER_PT_main(_WalkerPanel, bpy.types.Panel):
    bl_label = "Walker"
    bl_idname = "WALKER_PT_main"

    def draw(self, context: bpy.types.Context) -> None:
        s = context.scene.walker
        col = self.layout.column(align=True)
        col.label(text="Build, generate, bake, export", icon="ARMATURE_DATA")
        if s.last_status:
            col.label(text=s.last_status, icon="INFO")


class WALKER_PT_character(_WalkerPanel, bpy.types.Panel):
    bl_label = "Character"
    bl_parent_id = "WALKER_PT_main"

    def draw(self, context: bpy.types.Context) -> None:
        s = context.scene.walker
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(s, "character")
        layout.prop(s, "height_m")
        layout.prop(s, "mass_kg")
        layout.prop(s, "sex")
        arm = character_objects.find_character(context.scene)
        built = character_objects.walker_params_of(arm) if arm is not None else None
        label = "Rebuild Character" if arm is not None else "Build Character"
        layout.operator("walker.build_character", text=label, icon="OUTLINER_OB_ARMATURE")
        if built is not None and not character_objects.same_body(built, s.height_m, s.mass_kg, s.sex):
            layout.label(text="Body settings changed: rebuild", icon="ERROR")


class WALKER_PT_gait(_WalkerPanel, bpy.types.Panel):
    bl_label = "Gait"
    bl_parent_id = "WALKER_PT_main"

    def draw_header_preset(self, context: bpy.types.Context) -> None:
        from .presets import WALKER_MT_presets

        WALKER_MT_presets.draw_panel_header(self.layout)

    def draw(self, context: bpy.types.Context) -> None:
        s = context.scene.walker
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        for p in ("speed_mps", "step_length_scale", "step_height_m", "arm_swing_scale", "torso_lean_deg"):
            layout.prop(s, p)


class WALKER_PT_target(_WalkerPanel, bpy.types.Panel):
    bl_label = "Target & Obstacles"
    bl_parent_id = "WALKER_PT_main"

    def draw(self, context: bpy.types.Context) -> None:
        s = context.scene.walker
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(s, "target")
        layout.prop(s, "goal_tolerance_m")
        layout.prop(s, "obstacles")
        if s.obstacles is not None:
            n = sum(1 for o in s.obstacles.all_objects if o.type == "MESH")
            layout.label(text=f"{n} mesh obstacle{'s' if n != 1 else ''}", icon="MESH_CUBE")


class WALKER_PT_generate(_WalkerPanel, bpy.types.Panel):
    bl_label = "Generate"
    bl_parent_id = "WALKER_PT_main"

    def draw(self, context: bpy.types.Context) -> None:
        s = context.scene.walker
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        layout.prop(s, "max_time_s")
        layout.prop(s, "use_scene_fps")
        row = layout.row()
        row.enabled = not s.use_scene_fps
        row.prop(s, "fps")
        layout.prop(s, "seed")
        layout.operator("walker.generate", icon="PLAY")
        col = layout.column(heading="Show", align=True)
        col.prop(s, "show_plan")
        col.prop(s, "show_path")
        col.prop(s, "show_tolerance")
        col.prop(s, "show_sensor")


class WALKER_PT_bake(_WalkerPanel, bpy.types.Panel):
    bl_label = "Bake & Export"
    bl_parent_id = "WALKER_PT_main"

    def draw(self, context: bpy.types.Context) -> None:
        layout = self.layout
        layout.operator("walker.bake", icon="KEYINGSET")
        row = layout.row(align=True)
        for fmt, label in (("FBX", "FBX"), ("GLB", "GLB"), ("BVH", "BVH")):
            row.operator("walker.export", text=label, icon="EXPORT").format = fmt


CLASSES = (
    WALKER_PT_main,
    WALKER_PT_character,
    WALKER_PT_gait,
    WALKER_PT_target,
    WALKER_PT_generate,
    WALKER_PT_bake,
)
