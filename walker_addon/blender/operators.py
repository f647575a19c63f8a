"""The operators: gather the settings, call the core, report. No physics or planning lives here."""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

import bpy
import mujoco
import numpy as np
from bpy.props import EnumProperty, StringProperty

from ..core.metrics import speed_note
from ..core.scenario import ScenarioError
from . import bake, character_objects, export, scene_reader, visuals

DEFAULT_SENSOR_RADIUS_M = 2.5
DEFAULT_FOV_DEG = 30.0


# ----------------------------------------------------------------------------------------------------------
# Kept results (so Bake does not re-simulate): in memory for this session, and on disk (the path is stored in
# scene.walker.result_path, so a saved .blend can still bake after reopening while the file exists).


@dataclass
class Run:
    index: int
    character: str
    result: object  # walker_addon.core.result.Result


_RUNS: dict[str, Run] = {}


def kept_run(scene: bpy.types.Scene) -> Run | None:
    path = scene.walker.result_path
    if not path:
        return None
    run = _RUNS.get(path)
    if run is not None:
        return run
    if not os.path.exists(bpy.path.abspath(path)):
        return None
    from ..core.result import load_result

    res = load_result(bpy.path.abspath(path))
    run = Run(
        int(res.meta.get("blender_run", scene.walker.run_index)),
        str(res.meta.get("blender_character", "")),
        res,
    )
    _RUNS[path] = run
    return run


def _result_dir() -> Path:
    return Path(bpy.app.tempdir or os.path.join(os.path.expanduser("~"), ".cache")) / "walker_runs"


def _keep(scene: bpy.types.Scene, run: Run) -> None:
    path = _result_dir() / f"{bpy.path.clean_name(scene.name)}_{run.character}_run_{run.index:04d}.npz"
    run.result.meta["blender_run"] = run.index
    run.result.meta["blender_character"] = run.character
    run.result.save(path)
    _RUNS[str(path)] = run
    scene.walker.result_path = str(path)


def clear_runs() -> None:
    _RUNS.clear()


# ----------------------------------------------------------------------------------------------------------


def _sensor_of(sim) -> tuple[float, float]:
    """Sense radius and field of view of the simulation's navigator (where it has them)."""
    nav = getattr(sim, "navigator", None)
    for obj in (nav, *(getattr(nav, k, None) for k in ("steer", "reactive", "follower", "inner"))):
        if obj is None:
            continue
        r = getattr(obj, "sense_r", None)
        if r is not None:
            return float(r), math.degrees(float(getattr(obj, "fov", math.radians(DEFAULT_FOV_DEG))))
    return DEFAULT_SENSOR_RADIUS_M, DEFAULT_FOV_DEG


def _character_or_report(op: bpy.types.Operator, context: bpy.types.Context) -> bpy.types.Object | None:
    arm = character_objects.find_character(context.scene)
    if arm is None:
        op.report(
            {"ERROR"}, "No character: run Build Character first (or pick its armature in the Character panel)"
        )
    return arm


def _params_match(arm: bpy.types.Object, settings) -> bool:
    built = character_objects.walker_params_of(arm)
    if built is None:
        return False
    return character_objects.same_body(built, settings.height_m, settings.mass_kg, settings.sex)


class WALKER_OT_build_character(bpy.types.Operator):
    """Build the walker (capsule, cylinder, sphere and box parts on an armature) from the Character settings"""

    bl_idname = "walker.build_character"
    bl_label = "Build Character"
    bl_options = {"REGISTER", "UNDO"}

    name: StringProperty(  # type: ignore[valid-type]
        name="Name",
        description="Name of a new character (its armature, collection and baked actions are named after it)",
        default=character_objects.DEFAULT_NAME,
    )

    def execute(self, context: bpy.types.Context) -> set[str]:
        if context.object is not None and context.object.mode != "OBJECT":
            bpy.ops.object.mode_set(mode="OBJECT")
        s = context.scene.walker
        existing = character_objects.find_character(context.scene)
        name = str(existing.get(character_objects.TAG_CHARACTER, existing.name)) if existing else self.name
        params = scene_reader.walker_params(s)
        arm = character_objects.build_character(context, params, name=name, arm_obj=existing)
        s.character = arm
        made_target = False
        if s.target is None:
            s.target = character_objects.make_target_empty(context, arm)
            made_target = True
        what = "Rebuilt" if existing else "Built"
        extra = f"; made target {s.target.name!r}" if made_target else ""
        self.report({"INFO"}, f"{what} {arm.name!r}: {params.height_m:.2f} m, {params.mass_kg:.0f} kg{extra}")
        return {"FINISHED"}


class WALKER_OT_generate(bpy.types.Operator):
    """Simulate the walk to the target (Esc cancels); the character walks in the viewport while it runs"""

    bl_idname = "walker.generate"
    bl_label = "Generate Walk"
    bl_options = {"REGISTER", "UNDO"}

    _timer = None
    _sim = None
    _arm_name = ""
    _saved_pose: list = []
    _body_names: list = []
    _t_start = 0.0

    # --- shared
    def _prepare(self, context: bpy.types.Context):
        arm = _character_or_report(self, context)
        if arm is None:
            return None
        s = context.scene.walker
        if not _params_match(arm, s):
            self.report(
                {"ERROR"}, f"{arm.name!r} was built for other height/mass/sex: run Build Character again"
            )
            return None
        if s.target is None:
            self.report({"ERROR"}, "No target: pick the object to walk to in the Target & Obstacles panel")
            return None
        try:
            scenario = scene_reader.read_scenario(context, arm)
            from ..core.simulation import Simulation

            sim = Simulation(scenario)
        except ScenarioError as e:
            self.report({"ERROR"}, f"Invalid settings: {e}")
            return None
        if sim.done and sim.status == "unreachable":
            self.report({"ERROR"}, f"Target unreachable: {sim.message}")
            return None
        self._arm_name = arm.name
        self._body_names = [
            mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_BODY, i) or "world"
            for i in range(sim.model.nbody)
        ]
        return sim

    def _finish(self, context: bpy.types.Context, sim) -> set[str]:
        result = sim.result()
        s = context.scene.walker
        arm = bpy.data.objects[self._arm_name]
        if result.summary.get("status") == "unreachable":
            self.report({"ERROR"}, f"Target unreachable: {result.summary.get('message', '')}")
            return {"CANCELLED"}
        s.run_index += 1
        name = str(arm.get(character_objects.TAG_CHARACTER, arm.name))
        _keep(context.scene, Run(s.run_index, name, result))
        radius, fov = _sensor_of(sim)
        goal = sim.scenario.goal
        visuals.make_visuals(
            context,
            arm,
            result.plan,
            result.com,
            tuple(goal.position) if goal else None,
            goal.tolerance_m if goal else 0.0,
            radius,
            fov,
        )
        status = str(result.summary.get("status", "?"))
        s.last_status = f"Run {s.run_index}: {status} - {result.summary.get('message', '')}"
        level = "WARNING" if status == "fell" else "INFO"
        note = speed_note(result.summary, sim.scenario)
        self.report({level}, f"{s.last_status} ({result.n_frames} frames{note}); Bake to keyframe it")
        return {"FINISHED"}

    # --- synchronous (scripts, background)
    def execute(self, context: bpy.types.Context) -> set[str]:
        sim = self._prepare(context)
        if sim is None:
            return {"CANCELLED"}
        while not sim.step_frame():
            pass
        return self._finish(context, sim)

    # --- interactive
    def invoke(self, context: bpy.types.Context, event) -> set[str]:
        if bpy.app.background or context.window_manager is None or context.window is None:
            return self.execute(context)
        sim = self._prepare(context)
        if sim is None:
            return {"CANCELLED"}
        arm = bpy.data.objects[self._arm_name]
        self._saved_pose = [
            (
                pb.name,
                pb.rotation_mode,
                tuple(pb.location),
                tuple(pb.rotation_quaternion),
                tuple(pb.rotation_euler),
            )
            for pb in arm.pose.bones
        ]
        self._sim = sim
        self._t_start = time.perf_counter()
        wm = context.window_manager
        wm.progress_begin(0, 100)
        self._timer = wm.event_timer_add(1 / 60, window=context.window)
        wm.modal_handler_add(self)
        self._status(context, "Walker: simulating... (Esc to cancel)")
        return {"RUNNING_MODAL"}

    def modal(self, context: bpy.types.Context, event) -> set[str]:
        if event.type in {"ESC", "RIGHTMOUSE"} and event.value == "PRESS":
            self._cleanup(context)
            self.report({"INFO"}, "Generate cancelled; nothing was changed")
            return {"CANCELLED"}
        if event.type != "TIMER" or self._sim is None:
            return {"PASS_THROUGH"}
        sim = self._sim
        t0 = time.perf_counter()
        done = sim.done
        while not done and time.perf_counter() - t0 < 0.04:  # a few frames per tick, the UI stays responsive
            done = sim.step_frame()
        arm = bpy.data.objects.get(self._arm_name)
        if arm is None:
            self._cleanup(context)
            self.report({"ERROR"}, "The character was deleted while generating")
            return {"CANCELLED"}
        xpos, xquat = sim.body_xpos_xquat()
        poses = bake.bone_poses(arm, self._body_names, xpos[None], xquat[None])
        bake.apply_pose(arm, poses, 0)
        pct = 100.0 * sim.progress
        context.window_manager.progress_update(pct)
        self._status(
            context, f"Walker: simulating {pct:.0f}%  t = {sim.step * sim.dt:.1f} s  (Esc to cancel)"
        )
        if done:
            self._cleanup(context)
            return self._finish(context, sim)
        return {"RUNNING_MODAL"}

    def cancel(self, context: bpy.types.Context) -> None:
        self._cleanup(context)

    def _status(self, context: bpy.types.Context, text: str | None) -> None:
        if context.area is not None:
            context.area.header_text_set(text)
        if context.workspace is not None:
            context.workspace.status_text_set(text)

    def _cleanup(self, context: bpy.types.Context) -> None:
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
            wm.progress_end()
        self._status(context, None)
        arm = bpy.data.objects.get(self._arm_name)
        if arm is not None:
            for name, mode, loc, quat, eul in self._saved_pose:
                pb = arm.pose.bones.get(name)
                if pb is not None:
                    pb.rotation_mode = mode
                    pb.location, pb.rotation_quaternion, pb.rotation_euler = loc, quat, eul
            if arm.animation_data is not None and arm.animation_data.action is not None:
                context.scene.frame_set(context.scene.frame_current)
        self._sim = None


class WALKER_OT_bake(bpy.types.Operator):
    """Keyframe the generated walk (every bone, every frame) into a new action on the character"""

    bl_idname = "walker.bake"
    bl_label = "Bake Walk"
    bl_options = {"REGISTER", "UNDO"}

    set_frame_range: bpy.props.BoolProperty(  # type: ignore[valid-type]
        name="Set Frame Range",
        description="Set the scene's start and end frame to the baked walk",
        default=True,
    )

    def execute(self, context: bpy.types.Context) -> set[str]:
        arm = _character_or_report(self, context)
        if arm is None:
            return {"CANCELLED"}
        run = kept_run(context.scene)
        if run is None:
            self.report({"ERROR"}, "Nothing to bake: run Generate first")
            return {"CANCELLED"}
        res = run.result
        walker = res.meta.get("scenario", {}).get("walker", {})
        built = character_objects.walker_params_of(arm)
        if (
            built is not None
            and walker
            and not character_objects.same_body(
                built,
                walker.get("height_m", built[0]),
                walker.get("mass_kg", built[1]),
                walker.get("sex", built[2]),
            )
        ):
            self.report(
                {"ERROR"}, f"The generated walk is for another body than {arm.name!r}: generate again"
            )
            return {"CANCELLED"}
        t0 = time.perf_counter()
        scene = context.scene
        fps = scene.render.fps / scene.render.fps_base
        res_fps = float(res.meta.get("fps", fps))
        # frame i of the result is at i / res_fps seconds (its physics time is that, rounded to a step)
        index = np.rint(np.asarray(res.frame_time) * res_fps)
        frames = scene.frame_start + index * (fps / res_fps)
        poses = bake.bone_poses(arm, res.meta["body_names"], res.body_xpos, res.body_xquat)
        name = f"{run.character or arm.name}_run_{run.index:04d}"
        action = bake.bake_action(arm, poses, frames, name)
        if self.set_frame_range:
            scene.frame_start = int(math.floor(frames[0]))
            scene.frame_end = int(math.ceil(frames[-1]))
        scene.frame_set(scene.frame_current)
        n_keys = len(frames) * sum(4 + (3 if b == character_objects.ROOT_BONE else 0) for b in poses.bones)
        dt = time.perf_counter() - t0
        self.report({"INFO"}, f"Baked {action.name!r}: {len(frames)} frames, {n_keys} keys in {dt:.2f} s")
        return {"FINISHED"}


class WALKER_OT_export(bpy.types.Operator):
    """Export the character's armature and its baked walk (FBX, GLB or BVH)"""

    bl_idname = "walker.export"
    bl_label = "Export Walk"
    bl_options = {"REGISTER", "UNDO"}

    format: EnumProperty(  # type: ignore[valid-type]
        name="Format",
        description="File format of the export",
        items=[
            ("FBX", "FBX", "Autodesk FBX: armature and animation, for game engines and DCC tools"),
            ("GLB", "glTF Binary", "glTF 2.0 binary (.glb): armature and animation, for the web and engines"),
            ("BVH", "BVH", "Biovision motion capture: the skeleton's hierarchy and motion"),
        ],
        default="GLB",
    )
    filepath: StringProperty(  # type: ignore[valid-type]
        name="File Path",
        description="Where to write the export (the extension is set from the format)",
        default="",
        subtype="FILE_PATH",
    )
    check_existing: bpy.props.BoolProperty(default=True, options={"HIDDEN"})  # type: ignore[valid-type]

    def invoke(self, context: bpy.types.Context, event) -> set[str]:
        if self.filepath or bpy.app.background:
            return self.execute(context)
        arm = character_objects.find_character(context.scene)
        stem = arm.name if arm is not None else "walker"
        base = Path(bpy.path.abspath("//")) if bpy.data.filepath else Path.home()
        self.filepath = str(base / (stem + export.FORMATS[self.format]))
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context: bpy.types.Context) -> set[str]:
        arm = _character_or_report(self, context)
        if arm is None:
            return {"CANCELLED"}
        if not self.filepath:
            self.report({"ERROR"}, "No file path given for the export")
            return {"CANCELLED"}
        try:
            path = export.export_armature(context, arm, self.format, self.filepath)
        except export.ExportError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, f"Exported {arm.name!r} to {path}")
        return {"FINISHED"}


CLASSES = (WALKER_OT_build_character, WALKER_OT_generate, WALKER_OT_bake, WALKER_OT_export)
