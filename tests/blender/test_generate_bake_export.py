"""Generate -> bake -> export -> import back, against the simulation's own body positions."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from conftest import add_to_collection, new_collection

from walker_addon.blender import bake, operators
from walker_addon.blender import character_objects as co

FRAMES_TO_CHECK = (0, 10, 25, 45, 70, -1)


def _scene_state():
    return (
        sorted(o.name for o in bpy.data.objects),
        sorted(a.name for a in bpy.data.actions),
        {o.name: tuple(o.matrix_world.translation) for o in bpy.data.objects},
    )


@pytest.fixture
def generated(character, walker):
    assert bpy.ops.walker.generate() == {"FINISHED"}
    return operators.kept_run(bpy.context.scene).result


@pytest.fixture
def baked(generated, character):
    assert bpy.ops.walker.bake() == {"FINISHED"}
    return generated


def _frames(res):
    return [f if f >= 0 else res.n_frames + f for f in FRAMES_TO_CHECK if abs(f) < res.n_frames]


def test_generate_keeps_result_and_shows_plan(generated, walker, character):
    assert generated.n_frames > 10
    assert walker.run_index == 1 and walker.result_path
    roles = {o.get(co.TAG_ROLE) for o in bpy.data.objects}
    assert {"plan", "path", "tolerance", "sensor"} <= roles
    walker.show_plan = False
    walker.show_sensor = False
    assert all(o.hide_viewport for o in co.tagged("plan")) and all(
        o.hide_viewport for o in co.tagged("sensor")
    )
    assert not any(o.hide_viewport for o in co.tagged("path"))
    walker.show_plan = True
    assert not any(o.hide_viewport for o in co.tagged("plan"))
    # bake uses the kept result: the on-disk copy is enough too
    operators.clear_runs()
    assert operators.kept_run(bpy.context.scene) is not None


def test_bake_reproduces_the_simulation(baked, character, walker):
    res = baked
    arm = character
    action = arm.animation_data.action
    assert action.name == "Walker_run_0001"
    scene = bpy.context.scene
    for f in _frames(res):
        scene.frame_set(scene.frame_start + f)
        for bone in arm.pose.bones:
            k = res.body_index(co.BODY_FOR_BONE[bone.name])
            p = np.array(arm.matrix_world @ bone.head)
            assert np.linalg.norm(p - res.body_xpos[f, k]) < 1e-4, (bone.name, f)
    # one key per frame on every animated channel, at whole frames
    fcurves = bake.action_fcurves(action, arm)
    assert len(fcurves) == 4 * len(arm.pose.bones) + 3
    for fc in fcurves:
        co_ = np.empty(2 * len(fc.keyframe_points))
        fc.keyframe_points.foreach_get("co", co_)
        frames = co_[0::2]
        assert len(frames) == res.n_frames
        np.testing.assert_allclose(frames, scene.frame_start + np.arange(res.n_frames), atol=1e-4)
    paths = {fc.data_path for fc in fcurves}
    assert 'pose.bones["torso"].location' in paths  # root motion on the root bone
    assert 'pose.bones["foot.L"].location' not in paths


def test_bake_leaves_user_actions_and_nla_alone(generated, character):
    arm = character
    cube = bpy.data.objects.new("UserCube", None)
    bpy.context.scene.collection.objects.link(cube)
    cube.location = (0, 0, 0)
    cube.keyframe_insert("location", frame=1)
    cube.location = (1, 2, 3)
    cube.keyframe_insert("location", frame=10)
    user_action = cube.animation_data.action
    user_keys = [tuple(k.co) for fc in bake.action_fcurves(user_action, cube) for k in fc.keyframe_points]
    arm_action = bpy.data.actions.new("UserArmWave")
    ad = arm.animation_data_create()
    track = ad.nla_tracks.new()
    track.name = "UserTrack"
    track.strips.new("wave", 1, arm_action)
    assert bpy.ops.walker.bake() == {"FINISHED"}
    assert cube.animation_data.action == user_action
    assert [
        tuple(k.co) for fc in bake.action_fcurves(user_action, cube) for k in fc.keyframe_points
    ] == user_keys
    assert [t.name for t in arm.animation_data.nla_tracks] == ["UserTrack"]
    assert arm.animation_data.nla_tracks[0].strips[0].action == arm_action
    # a second run bakes into another new action; the first stays
    assert bpy.ops.walker.generate() == {"FINISHED"}
    assert bpy.ops.walker.bake() == {"FINISHED"}
    assert arm.animation_data.action.name == "Walker_run_0002"
    assert "Walker_run_0001" in bpy.data.actions


@pytest.mark.parametrize("legacy", [False, True])
def test_both_action_apis(generated, character, monkeypatch, legacy):
    if legacy:
        if not bake.has_legacy_fcurves():
            pytest.skip("this Blender has no legacy Action.fcurves")
        monkeypatch.setattr(bake, "uses_slotted_actions", lambda: False)
    elif not bake.uses_slotted_actions():
        pytest.skip("this Blender has no slotted actions")
    assert bpy.ops.walker.bake() == {"FINISHED"}
    res, arm, scene = generated, character, bpy.context.scene
    f = res.n_frames // 2
    scene.frame_set(scene.frame_start + f)
    p = np.array(arm.matrix_world @ arm.pose.bones["foot.R"].head)
    assert np.linalg.norm(p - res.body_xpos[f, res.body_index("foot_r")]) < 1e-4


def _import(fmt: str, path: str):
    before = set(bpy.data.objects)
    if fmt == "FBX":
        bpy.ops.import_scene.fbx(filepath=path, anim_offset=0.0)  # the importer's default shifts by 1 frame
    elif fmt == "GLB":
        bpy.ops.import_scene.gltf(filepath=path)
    else:  # our BVH is written in Blender's axes (z up)
        bpy.ops.import_anim.bvh(filepath=path, axis_forward="Y", axis_up="Z", update_scene_fps=False)
    new = [o for o in bpy.data.objects if o not in before]
    arms = [o for o in new if o.type == "ARMATURE"]
    assert len(arms) == 1, [o.name for o in new]
    shapes = {pb.custom_shape for pb in arms[0].pose.bones}  # the glTF importer's bone display shapes
    assert not [o for o in new if o.type == "MESH" and o not in shapes]  # the armature and its action only
    return arms[0]


@pytest.mark.parametrize("fmt", ["FBX", "GLB", "BVH"])
def test_export_and_import_back(baked, character, tmp_path, fmt):
    res, arm, scene = baked, character, bpy.context.scene
    arm_world = np.array(arm.matrix_world)
    user = bpy.data.objects.new("Selected", None)
    scene.collection.objects.link(user)
    user.select_set(True)
    bpy.context.view_layer.objects.active = user
    assert bpy.ops.walker.export(format=fmt, filepath=str(tmp_path / "walk")) == {"FINISHED"}
    assert user.select_get() and bpy.context.view_layer.objects.active == user and not arm.select_get()
    path = tmp_path / ("walk." + fmt.lower())
    assert path.stat().st_size > 1000
    start = scene.frame_start
    imported = _import(fmt, str(path))
    scene.frame_start = start
    # BVH has no object transform: its motion is in the armature's space
    to_world = arm_world if fmt == "BVH" else np.eye(4)
    for f in _frames(res):
        scene.frame_set(start + f)
        for side in "lr":
            pb = imported.pose.bones[f"foot.{side.upper()}"]
            p = to_world @ np.r_[np.array(imported.matrix_world @ pb.head), 1.0]
            err = np.linalg.norm(p[:3] - res.body_xpos[f, res.body_index(f"foot_{side}")])
            assert err < 0.01, (fmt, f, side, err)


def test_bad_inputs_are_reported_and_change_nothing(walker):
    state = _scene_state()
    for op in (
        bpy.ops.walker.generate,
        bpy.ops.walker.bake,
        lambda: bpy.ops.walker.export(format="GLB", filepath="/tmp/x"),
    ):
        with pytest.raises(RuntimeError, match="No character"):
            op()
    assert _scene_state() == state
    assert bpy.ops.walker.build_character() == {"FINISHED"}
    bpy.data.objects.remove(walker.target)
    walker.target = None
    state = _scene_state()
    with pytest.raises(RuntimeError, match="No target"):
        bpy.ops.walker.generate()
    with pytest.raises(RuntimeError, match="Nothing to bake"):
        bpy.ops.walker.bake()
    with pytest.raises(RuntimeError, match="no baked action"):
        bpy.ops.walker.export(format="FBX", filepath="/tmp/never.fbx")
    walker.height_m = 1.9
    target = bpy.data.objects.new("T", None)
    bpy.context.scene.collection.objects.link(target)
    walker.target = target
    state = _scene_state()
    with pytest.raises(RuntimeError, match="Build Character again"):
        bpy.ops.walker.generate()
    assert _scene_state() == state


def test_unreachable_target_is_reported(character, walker):
    coll = new_collection("Obstacles")
    tx, ty = walker.target.location.x, walker.target.location.y
    for i, (dx, dy, sx, sy) in enumerate(
        [(0, 1.5, 3.4, 0.4), (0, -1.5, 3.4, 0.4), (1.5, 0, 0.4, 3.4), (-1.5, 0, 0.4, 3.4)]
    ):
        bpy.ops.mesh.primitive_cube_add(size=1.0, location=(tx + dx, ty + dy, 0.5))
        wall = bpy.context.object
        wall.name = f"Wall{i}"
        wall.scale = (sx, sy, 1.0)
        add_to_collection(wall, coll)
    walker.obstacles = coll
    state = _scene_state()
    with pytest.raises(RuntimeError, match="(?i)unreachable"):
        bpy.ops.walker.generate()
    assert _scene_state() == state
    assert walker.run_index == 0


def test_live_preview_pose_matches_the_simulation(character, walker):
    """What the modal Generate shows per timer tick: the armature posed from Simulation.body_xpos_xquat()."""
    from walker_addon.blender import scene_reader
    from walker_addon.core.simulation import Simulation

    sim = Simulation(scene_reader.read_scenario(bpy.context, character))
    for _ in range(20):
        sim.step_frame()
    xpos, xquat = sim.body_xpos_xquat()
    names = [sim.model.body(i).name for i in range(sim.model.nbody)]
    bake.apply_pose(character, bake.bone_poses(character, names, xpos[None], xquat[None]), 0)
    bpy.context.view_layer.update()
    for bone in character.pose.bones:
        k = names.index(co.BODY_FOR_BONE[bone.name])
        assert np.linalg.norm(np.array(character.matrix_world @ bone.head) - xpos[k]) < 1e-4, bone.name


def test_bake_at_a_high_scene_frame_rate_keys_every_frame(character, walker):
    """At 120 fps (above the 83 Hz control rate) every frame of the run is simulated, baked and keyed."""
    scene = bpy.context.scene
    scene.render.fps = 120
    walker.max_time_s = 1.5
    assert bpy.ops.walker.generate() == {"FINISHED"}
    res = operators.kept_run(scene).result
    assert res.n_frames == int(1.5 * 120) + 1
    assert bpy.ops.walker.bake() == {"FINISHED"}
    fc = bake.action_fcurves(character.animation_data.action, character)[0]
    assert len(fc.keyframe_points) == res.n_frames
    scene.frame_set(scene.frame_start + res.n_frames - 1)
    bone = character.pose.bones["torso"]
    p = np.array(character.matrix_world @ bone.head)
    assert np.linalg.norm(p - res.body_xpos[-1, res.body_index(co.BODY_FOR_BONE[bone.name])]) < 1e-4
