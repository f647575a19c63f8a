"""The one list of classes Blender registers, and register() / unregister().

Exceptions are not swallowed: if registering fails, Blender shows why.
"""

from __future__ import annotations

import bpy

from . import operators, panel, presets, properties

CLASSES: tuple[type, ...] = (
    *properties.CLASSES,
    *operators.CLASSES,
    *presets.CLASSES,
    *panel.CLASSES,
)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    properties.register_props()


def unregister() -> None:
    properties.unregister_props()
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
    operators.clear_runs()
