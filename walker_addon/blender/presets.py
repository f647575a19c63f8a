"""Walk-style presets: Blender's preset menu (Gait panel header) over the presets shipped in ``presets/walker``
and the user's own (saved by the + button into Blender's user presets folder, ``presets/walker``)."""

from __future__ import annotations

from pathlib import Path

import bpy
from bl_operators.presets import AddPresetBase

from .properties import PRESET_PROPERTIES

PRESET_SUBDIR = "walker"


def shipped_presets_dir() -> Path:
    """``presets/walker`` next to the package (the extension's root holds both)."""
    return Path(__file__).resolve().parents[2] / "presets" / PRESET_SUBDIR


def preset_dirs() -> list[str]:
    dirs = [str(shipped_presets_dir())] if shipped_presets_dir().is_dir() else []
    return dirs + [d for d in bpy.utils.preset_paths(PRESET_SUBDIR) if d not in dirs]


class WALKER_MT_presets(bpy.types.Menu):
    """Walk styles: apply one, or save the current gait settings as a new style"""

    bl_label = "Walk Styles"
    preset_subdir = PRESET_SUBDIR
    preset_operator = "script.execute_preset"
    preset_add_operator = "walker.preset_add"

    def draw(self, context: bpy.types.Context) -> None:
        self.path_menu(
            preset_dirs(),
            self.preset_operator,
            props_default={"menu_idname": self.bl_idname},
            add_operator=self.preset_add_operator,
            filter_ext=lambda ext: ext.lower() == ".py",
        )


class WALKER_OT_preset_add(AddPresetBase, bpy.types.Operator):
    """Save the current gait settings as a walk style (or remove the chosen one)"""

    bl_idname = "walker.preset_add"
    bl_label = "Add Walk Style"
    bl_options = {"REGISTER", "UNDO"}
    preset_menu = "WALKER_MT_presets"
    preset_subdir = PRESET_SUBDIR
    preset_defines = ["walker = bpy.context.scene.walker"]
    preset_values = [f"walker.{p}" for p in PRESET_PROPERTIES]


CLASSES = (WALKER_MT_presets, WALKER_OT_preset_add)
