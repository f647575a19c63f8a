"""``bpy.types.Scene.walker``: the settings the panel shows and the operators read.

Limits match the core's valid ranges (:mod:`walker_addon.core.scenario`), so whatever the panel lets a user
type is a valid scenario.
"""

from __future__ import annotations

import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)

from ..core import scenario as sc

_W = sc.WalkerParams()


def _update_visibility(self: WalkerSettings, context: bpy.types.Context) -> None:
    from . import visuals

    visuals.apply_visibility(context.scene)


def _poll_character(self: WalkerSettings, obj: bpy.types.Object) -> bool:
    return obj.type == "ARMATURE"


class WalkerSettings(bpy.types.PropertyGroup):
    """Everything needed to make one walk: who walks, how, where to and around what."""

    # --- who
    character: PointerProperty(  # type: ignore[valid-type]
        name="Character",
        type=bpy.types.Object,
        poll=_poll_character,
        description="The walker's armature (made by Build Character). Its location and facing (-Y) are the start",
    )
    height_m: FloatProperty(  # type: ignore[valid-type]
        name="Height",
        description="Standing height of the walker; every segment is scaled from it (de Leva 1996)",
        default=_W.height_m,
        min=sc.HEIGHT_RANGE_M[0],
        max=sc.HEIGHT_RANGE_M[1],
        subtype="DISTANCE",
        unit="LENGTH",
        precision=3,
    )
    mass_kg: FloatProperty(  # type: ignore[valid-type]
        name="Mass",
        description="Body mass of the walker; segment masses and joint strength follow it",
        default=_W.mass_kg,
        min=sc.MASS_RANGE_KG[0],
        max=sc.MASS_RANGE_KG[1],
        unit="MASS",
    )
    sex: EnumProperty(  # type: ignore[valid-type]
        name="Sex",
        description="Which anthropometric table proportions the body",
        items=[
            ("male", "Male", "Male segment proportions (de Leva 1996)"),
            ("female", "Female", "Female segment proportions (de Leva 1996)"),
        ],
        default=_W.sex,
    )
    # --- how
    speed_mps: FloatProperty(  # type: ignore[valid-type]
        name="Speed",
        description="Walking speed the gait aims for",
        default=_W.speed_mps,
        min=sc.SPEED_RANGE_MPS[0],
        max=sc.SPEED_RANGE_MPS[1],
        unit="VELOCITY",
    )
    step_length_scale: FloatProperty(  # type: ignore[valid-type]
        name="Step Length",
        description=(
            "Stride length relative to the human normal for this speed and leg length (1 = normal). Shorter strides "
            "step quicker; above 1 the balance keeps the real steps close to the normal length. Walking fast it "
            "fades to 1"
        ),
        default=_W.step_length_scale,
        min=0.7,
        max=1.3,
        subtype="FACTOR",
    )
    step_height_m: FloatProperty(  # type: ignore[valid-type]
        name="Step Height",
        description=(
            "How high the swinging foot clears the ground (at least 7 cm are walked, 8 cm in brisk walking, more for "
            "the tallest; in brisk walking, turns, starts and stops at most about a tenth of the leg's length)"
        ),
        default=_W.step_height_m,
        min=0.03,
        max=0.2,
        subtype="DISTANCE",
        unit="LENGTH",
        precision=3,
    )
    arm_swing_scale: FloatProperty(  # type: ignore[valid-type]
        name="Arm Swing",
        description="Arm swing relative to normal (0 = arms still, 1 = normal, 2 = exaggerated; at least 1 walking fast)",
        default=_W.arm_swing_scale,
        min=0.0,
        max=2.0,
        subtype="FACTOR",
    )
    torso_lean_deg: FloatProperty(  # type: ignore[valid-type]
        name="Torso Lean",
        description="Forward lean of the trunk while walking, in degrees (negative leans back; 0-6 walking fast)",
        default=_W.torso_lean_deg,
        min=-5.0,
        max=15.0,
    )
    # --- where to
    target: PointerProperty(  # type: ignore[valid-type]
        name="Target",
        type=bpy.types.Object,
        description="The object to walk to (its world location on the ground); an empty is made if none",
    )
    goal_tolerance_m: FloatProperty(  # type: ignore[valid-type]
        name="Tolerance",
        description="The walk has reached the target when the body is within this distance of it",
        default=0.5,
        min=0.05,
        max=100.0,
        soft_max=5.0,
        subtype="DISTANCE",
        unit="LENGTH",
    )
    obstacles: PointerProperty(  # type: ignore[valid-type]
        name="Obstacles",
        type=bpy.types.Collection,
        description="Every mesh in this collection (and its children) is an obstacle to walk around",
    )
    # --- the run
    max_time_s: FloatProperty(  # type: ignore[valid-type]
        name="Max Time",
        description="Stop the simulation after this long even if the target was not reached",
        default=30.0,
        min=0.1,
        max=sc.MAX_TIME_S,
        soft_max=300.0,
        subtype="TIME_ABSOLUTE",
        unit="TIME_ABSOLUTE",
    )
    use_scene_fps: BoolProperty(  # type: ignore[valid-type]
        name="Scene Frame Rate",
        description="Record one frame per scene frame (Output Properties > Frame Rate)",
        default=True,
    )
    fps: IntProperty(  # type: ignore[valid-type]
        name="FPS",
        description="Frames recorded per second of simulated time when not using the scene's frame rate",
        default=30,
        min=1,
        max=240,
    )
    seed: IntProperty(  # type: ignore[valid-type]
        name="Seed",
        description="Random seed of the simulation; the same settings and seed give the same walk",
        default=0,
        min=0,
    )
    # --- display
    show_plan: BoolProperty(  # type: ignore[valid-type]
        name="Plan",
        description="Show the planned path (a curve on the ground)",
        default=True,
        update=_update_visibility,
    )
    show_path: BoolProperty(  # type: ignore[valid-type]
        name="Walked Path",
        description="Show the path the body's centre of mass actually walked",
        default=True,
        update=_update_visibility,
    )
    show_tolerance: BoolProperty(  # type: ignore[valid-type]
        name="Tolerance",
        description="Show the circle around the target inside which it counts as reached",
        default=True,
        update=_update_visibility,
    )
    show_sensor: BoolProperty(  # type: ignore[valid-type]
        name="Sensor Range",
        description="Show how far ahead the walker senses obstacles (follows the character)",
        default=True,
        update=_update_visibility,
    )
    # --- bookkeeping (written by the operators)
    run_index: IntProperty(  # type: ignore[valid-type]
        name="Run",
        description="Number of the last generated run (names the baked action)",
        default=0,
        min=0,
        options={"HIDDEN"},
    )
    result_path: StringProperty(  # type: ignore[valid-type]
        name="Result File",
        description="Where the last generated result was saved (re-used by Bake, so it does not re-simulate)",
        default="",
        subtype="FILE_PATH",
        options={"HIDDEN"},
    )
    last_status: StringProperty(  # type: ignore[valid-type]
        name="Last Status",
        description="Outcome of the last generated run",
        default="",
        options={"HIDDEN"},
    )

    def effective_fps(self, scene: bpy.types.Scene) -> int:
        """The frame rate a run records at: the scene's (rounded to whole frames) or the fps setting."""
        if self.use_scene_fps:
            return max(1, min(240, round(scene.render.fps / scene.render.fps_base)))
        return int(self.fps)


PRESET_PROPERTIES = (
    "speed_mps",
    "step_length_scale",
    "step_height_m",
    "arm_swing_scale",
    "torso_lean_deg",
    "height_m",
    "mass_kg",
    "sex",
)
"""What a walk-style preset stores (Gait panel header menu)."""

CLASSES = (WalkerSettings,)


def register_props() -> None:
    bpy.types.Scene.walker = PointerProperty(
        type=WalkerSettings, name="Walker", description="Walker settings"
    )


def unregister_props() -> None:
    del bpy.types.Scene.walker
