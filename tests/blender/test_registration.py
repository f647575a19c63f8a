"""Register / unregister leave nothing behind; settings, panels and presets are what the product promises."""

from __future__ import annotations

from pathlib import Path

import bpy
import pytest

from walker_addon.core import scenario as sc


def _walker_types() -> set[str]:
    return {n for n in dir(bpy.types) if n.startswith(("WALKER_", "WalkerSettings"))}


def test_register_unregister_cleanly(factory_scene):
    import walker_addon
    from walker_addon.blender import registration

    before = _walker_types()
    assert not hasattr(bpy.types.Scene, "walker")
    for _ in range(2):  # twice: unregister really undoes register
        walker_addon.register()
        assert hasattr(bpy.types.Scene, "walker")
        assert all(c.is_registered for c in registration.CLASSES)
        for op in ("build_character", "generate", "bake", "export"):
            getattr(bpy.ops.walker, op).get_rna_type()
        walker_addon.unregister()
        assert not hasattr(bpy.types.Scene, "walker")
        assert _walker_types() == before
        assert not any(c.is_registered for c in registration.CLASSES)
        for op in ("build_character", "generate", "bake", "export"):
            with pytest.raises(KeyError):
                getattr(bpy.ops.walker, op).get_rna_type()


def test_register_does_not_swallow_errors(factory_scene, monkeypatch):
    from walker_addon.blender import registration

    class Broken(bpy.types.Operator):
        bl_idname = "not a valid idname"
        bl_label = "Broken"

    monkeypatch.setattr(registration, "CLASSES", (Broken,))
    with pytest.raises((ValueError, RuntimeError)):
        registration.register()


def test_settings_tooltips_limits_units(walker):
    props = type(walker).bl_rna.properties
    for p in props:
        if p.identifier in {"rna_type", "name"}:
            continue
        assert p.description, f"{p.identifier} has no tooltip"
    assert (props["height_m"].hard_min, props["height_m"].hard_max) == pytest.approx(sc.HEIGHT_RANGE_M)
    assert (props["mass_kg"].hard_min, props["mass_kg"].hard_max) == pytest.approx(sc.MASS_RANGE_KG)
    assert (props["speed_mps"].hard_min, props["speed_mps"].hard_max) == pytest.approx(sc.SPEED_RANGE_MPS)
    assert props["height_m"].unit == "LENGTH"
    assert props["mass_kg"].unit == "MASS"
    assert props["speed_mps"].unit == "VELOCITY"
    assert props["target"].fixed_type.identifier == "Object"
    assert props["obstacles"].fixed_type.identifier == "Collection"
    assert set(props["sex"].enum_items.keys()) == set(sc.SEXES)
    for name in ("show_plan", "show_path", "show_tolerance", "show_sensor", "seed", "max_time_s", "fps"):
        assert name in props


def test_every_operator_is_undoable(walker):
    from walker_addon.blender import operators, presets

    for cls in (*operators.CLASSES, *presets.CLASSES):
        if issubclass(cls, bpy.types.Operator):
            assert {"REGISTER", "UNDO"} <= set(cls.bl_options), cls.__name__


def test_panels_in_walker_tab(walker):
    from walker_addon.blender import panel

    labels = {c.bl_label for c in panel.CLASSES}
    assert {"Character", "Gait", "Target & Obstacles", "Generate", "Bake & Export"} <= labels
    assert all(c.bl_category == "Walker" and c.bl_space_type == "VIEW_3D" for c in panel.CLASSES)
    assert hasattr(panel.WALKER_PT_gait, "draw_header_preset")


def test_shipped_presets_apply(walker):
    from walker_addon.blender import presets

    shipped = presets.shipped_presets_dir()
    names = {p.stem for p in shipped.glob("*.py")}
    assert {"casual", "brisk", "slow", "tired", "child"} <= names
    assert str(shipped) in presets.preset_dirs()
    bpy.ops.script.execute_preset(filepath=str(shipped / "brisk.py"), menu_idname="WALKER_MT_presets")
    assert walker.speed_mps == pytest.approx(1.5)
    bpy.ops.script.execute_preset(filepath=str(shipped / "child.py"), menu_idname="WALKER_MT_presets")
    assert walker.height_m == pytest.approx(1.4)


def test_user_can_save_a_preset(walker):
    from conftest import USER_DIR

    from walker_addon.blender import presets

    walker.speed_mps = 0.95
    walker.arm_swing_scale = 0.4
    assert bpy.ops.walker.preset_add(name="My Stroll") == {"FINISHED"}
    saved = [p for d in presets.preset_dirs() for p in Path(d).glob("*.py") if p.stem.lower() == "my_stroll"]
    assert saved and str(saved[0]).startswith(USER_DIR)  # into the (isolated) user presets folder
    walker.speed_mps = 1.3
    bpy.ops.script.execute_preset(filepath=str(saved[0]), menu_idname="WALKER_MT_presets")
    assert walker.speed_mps == pytest.approx(0.95)
    assert walker.arm_swing_scale == pytest.approx(0.4)
