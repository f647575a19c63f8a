"""The paper's character as Blender objects: one mesh per physics geom, parented to an armature's bones.

Everything is read from the compiled ``MjModel`` (geom type, size, pos, quat, body) so the Blender character
matches the simulated one exactly.

Frames. The physics body frames are x forward, y left, z up. The armature's own frame follows Blender's
character convention: front is -Y, the character's left is +X. ``PHYS_TO_ARM`` maps physics vectors into
armature space (a -90 degree turn about z). Each bone's rest matrix is its body frame at the zero pose
(in armature space) times a constant bone orientation ``O_b`` (bone +Y along the segment).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import bmesh
import bpy
import mujoco
import numpy as np
from mathutils import Matrix

from ..core import character as core_character
from ..core.scenario import WalkerParams

PHYS_TO_ARM = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
"""Physics (x fwd, y left, z up) -> armature space (-Y front, +X left, Z up): armature = P @ physics."""

BONE_FOR_BODY = {
    "torso": "torso",
    "head": "head",
    "upper_arm_l": "upper_arm.L",
    "forearm_l": "forearm.L",
    "upper_arm_r": "upper_arm.R",
    "forearm_r": "forearm.R",
    "thigh_l": "thigh.L",
    "shank_l": "shin.L",
    "foot_l": "foot.L",
    "thigh_r": "thigh.R",
    "shank_r": "shin.R",
    "foot_r": "foot.R",
}
BODY_FOR_BONE = {v: k for k, v in BONE_FOR_BODY.items()}
ROOT_BONE = "torso"

TAG_ROLE = "walker_role"
TAG_CHARACTER = "walker_character"
DEFAULT_NAME = "Walker"

# Bone +Y (along the segment) and +Z directions in the body frame, per body.
_UP, _DOWN, _FWD = (0.0, 0.0, 1.0), (0.0, 0.0, -1.0), (1.0, 0.0, 0.0)
_BONE_AXES = {"torso": (_UP, _FWD), "head": (_UP, _FWD), "foot_l": (_FWD, _UP), "foot_r": (_FWD, _UP)}


def bone_orientation(body: str) -> np.ndarray:
    """O_b: columns are the bone's X, Y, Z axes in its body's frame."""
    y, z = _BONE_AXES.get(body, (_DOWN, _FWD))
    yv, zv = np.array(y), np.array(z)
    return np.column_stack([np.cross(yv, zv), yv, zv])


@dataclass(frozen=True)
class RigLayout:
    """Bones in parent-first order with their rest matrices (armature space, 4x4, metres)."""

    bodies: tuple[str, ...]
    bones: tuple[str, ...]
    parents: tuple[str | None, ...]  # bone names
    rest: np.ndarray  # (nb, 4, 4)
    lengths: np.ndarray  # (nb,)


def zero_pose_data(model: mujoco.MjModel) -> mujoco.MjData:
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return data


def _geom_reach_along(model: mujoco.MjModel, g: int, axis: np.ndarray) -> float:
    """How far geom ``g`` extends along ``axis`` (body frame) from the body origin."""
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.geom_quat[g])
    rot = rot.reshape(3, 3)
    size = model.geom_size[g]
    gt = model.geom_type[g]
    local_axis = rot.T @ axis
    if gt == mujoco.mjtGeom.mjGEOM_SPHERE:
        ext = size[0]
    elif gt == mujoco.mjtGeom.mjGEOM_CAPSULE:
        ext = abs(local_axis[2]) * size[1] + size[0]
    elif gt == mujoco.mjtGeom.mjGEOM_CYLINDER:
        ext = abs(local_axis[2]) * size[1] + math.hypot(local_axis[0], local_axis[1]) * size[0]
    else:
        ext = float(np.abs(local_axis) @ size[:3])
    return float(model.geom_pos[g] @ axis + ext)


def rig_layout(model: mujoco.MjModel) -> RigLayout:
    data = zero_pose_data(model)
    bodies, bones, parents, rests, lengths = [], [], [], [], []
    for b in range(1, model.nbody):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b)
        if name not in BONE_FOR_BODY:
            continue
        parent_body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, model.body_parentid[b])
        o = bone_orientation(name)
        m = np.eye(4)
        m[:3, :3] = PHYS_TO_ARM @ o
        m[:3, 3] = PHYS_TO_ARM @ data.xpos[b]
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == b]
        reach = max((_geom_reach_along(model, g, o[:, 1]) for g in geoms), default=0.1)
        bodies.append(name)
        bones.append(BONE_FOR_BODY[name])
        parents.append(BONE_FOR_BODY.get(parent_body))
        rests.append(m)
        lengths.append(max(0.05, reach))
    return RigLayout(tuple(bodies), tuple(bones), tuple(parents), np.array(rests), np.array(lengths))


# ----------------------------------------------------------------------------------------------------------
# Meshes


def _mesh_for_geom(model: mujoco.MjModel, g: int, name: str) -> bpy.types.Mesh:
    bm = bmesh.new()
    size = model.geom_size[g]
    gt = model.geom_type[g]
    smooth = True
    if gt == mujoco.mjtGeom.mjGEOM_SPHERE:
        bmesh.ops.create_uvsphere(bm, u_segments=24, v_segments=12, radius=float(size[0]))
    elif gt == mujoco.mjtGeom.mjGEOM_CAPSULE:
        # An odd number of rings leaves no vertex on the equator: push each hemisphere out by half the length.
        bmesh.ops.create_uvsphere(bm, u_segments=24, v_segments=13, radius=float(size[0]))
        for v in bm.verts:
            v.co.z += float(size[1]) if v.co.z > 0 else -float(size[1])
    elif gt == mujoco.mjtGeom.mjGEOM_CYLINDER:
        bmesh.ops.create_cone(
            bm,
            cap_ends=True,
            segments=24,
            radius1=float(size[0]),
            radius2=float(size[0]),
            depth=2 * float(size[1]),
        )
    elif gt == mujoco.mjtGeom.mjGEOM_BOX:
        bmesh.ops.create_cube(bm, size=1.0)
        for v in bm.verts:
            v.co.x *= 2 * float(size[0])
            v.co.y *= 2 * float(size[1])
            v.co.z *= 2 * float(size[2])
        smooth = False
    else:
        bm.free()
        raise ValueError(f"geom {name}: type {int(gt)} has no Blender shape")
    for f in bm.faces:
        f.smooth = smooth
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    if smooth and hasattr(mesh, "shade_smooth"):
        mesh.shade_smooth()
    return mesh


def _material(rgba: np.ndarray) -> bpy.types.Material:
    key = "Walker " + "".join(f"{int(round(255 * c)):02x}" for c in rgba[:3])
    mat = bpy.data.materials.get(key)
    if mat is not None and mat.get(TAG_ROLE) == "material":
        return mat
    mat = bpy.data.materials.new(key)
    mat[TAG_ROLE] = "material"
    mat.diffuse_color = tuple(float(c) for c in rgba)
    if mat.node_tree is None and hasattr(mat, "use_nodes"):
        mat.use_nodes = True
    if mat.node_tree is not None:
        for node in mat.node_tree.nodes:
            if node.type == "BSDF_PRINCIPLED":
                node.inputs["Base Color"].default_value = tuple(float(c) for c in rgba)
                node.inputs["Roughness"].default_value = 0.7
    return mat


# ----------------------------------------------------------------------------------------------------------
# The character


def tagged(role: str, character: str | None = None) -> list[bpy.types.Object]:
    return [
        o
        for o in bpy.data.objects
        if o.get(TAG_ROLE) == role and (character is None or o.get(TAG_CHARACTER) == character)
    ]


def character_collection(scene: bpy.types.Scene, name: str) -> bpy.types.Collection:
    coll = bpy.data.collections.get(name)
    if coll is None or coll.get(TAG_ROLE) != "collection":
        coll = bpy.data.collections.new(name)
        coll[TAG_ROLE] = "collection"
        coll[TAG_CHARACTER] = name
    if coll.name not in scene.collection.children and not _in_tree(scene.collection, coll):
        scene.collection.children.link(coll)
    return coll


def _in_tree(root: bpy.types.Collection, coll: bpy.types.Collection) -> bool:
    return any(c == coll or _in_tree(c, coll) for c in root.children)


def _remove_parts(arm_obj: bpy.types.Object) -> None:
    """Delete the mesh objects Build Character made for this armature (and their meshes)."""
    for obj in list(arm_obj.children):
        if obj.get(TAG_ROLE) != "part":
            continue
        mesh = obj.data
        bpy.data.objects.remove(obj)
        if mesh is not None and mesh.users == 0:
            bpy.data.meshes.remove(mesh)


def _fill_armature(arm_data: bpy.types.Armature, layout: RigLayout, view_layer, arm_obj) -> None:
    """Create the bones (needs edit mode on ``arm_obj``)."""
    prev_active = view_layer.objects.active
    prev_mode = arm_obj.mode
    view_layer.objects.active = arm_obj
    bpy.ops.object.mode_set(mode="EDIT")
    try:
        ebs = arm_data.edit_bones
        for eb in list(ebs):
            ebs.remove(eb)
        for bone, rest, length in zip(layout.bones, layout.rest, layout.lengths, strict=True):
            eb = ebs.new(bone)
            eb.head = (0.0, 0.0, 0.0)
            eb.tail = (0.0, float(length), 0.0)
            eb.matrix = Matrix(rest.tolist())
            eb.use_deform = False
        for bone, parent in zip(layout.bones, layout.parents, strict=True):
            if parent is not None:
                ebs[bone].parent = ebs[parent]
                ebs[bone].use_connect = False
    finally:
        bpy.ops.object.mode_set(mode=prev_mode if prev_mode in {"OBJECT", "POSE"} else "OBJECT")
        view_layer.objects.active = prev_active


def build_character(
    context: bpy.types.Context,
    params: WalkerParams,
    name: str = DEFAULT_NAME,
    arm_obj: bpy.types.Object | None = None,
) -> bpy.types.Object:
    """Build (or rebuild in place) the character; returns its armature object.

    Rebuilding keeps the armature object (its placement, actions and NLA) and replaces only its bones and
    the mesh objects tagged as its parts.
    """
    scene = context.scene
    model = core_character.build_model(params)
    layout = rig_layout(model)
    coll = character_collection(scene, name)

    if arm_obj is None:
        arm_data = bpy.data.armatures.new(name)
        arm_obj = bpy.data.objects.new(name, arm_data)
        arm_obj.location = scene.cursor.location
        arm_obj.location.z = 0.0
        coll.objects.link(arm_obj)
    else:
        _remove_parts(arm_obj)
        old = arm_obj.data
        arm_data = bpy.data.armatures.new(name)
        arm_obj.data = arm_data
        if old is not None and old.users == 0 and old.get(TAG_ROLE) == "armature":
            bpy.data.armatures.remove(old)
        if arm_obj.name not in coll.objects:
            coll.objects.link(arm_obj)
    arm_data[TAG_ROLE] = "armature"
    arm_data.display_type = "STICK"
    arm_obj[TAG_ROLE] = "armature"
    arm_obj[TAG_CHARACTER] = name
    arm_obj["walker_height_m"] = params.height_m
    arm_obj["walker_mass_kg"] = params.mass_kg
    arm_obj["walker_sex"] = params.sex
    arm_obj.show_in_front = True

    _fill_armature(arm_data, layout, context.view_layer, arm_obj)
    for pb in arm_obj.pose.bones:
        pb.rotation_mode = "QUATERNION"

    # One object per geom, parented to its body's bone; its rest placement is the geom's pose in armature space.
    rest_of = dict(zip(layout.bodies, layout.rest, strict=True))
    len_of = dict(zip(layout.bodies, layout.lengths, strict=True))
    for g in range(model.ngeom):
        body_id = int(model.geom_bodyid[g])
        body = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body_id)
        if body not in rest_of:
            continue
        gname = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom_{g}"
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, model.geom_quat[g])
        geom_in_body = np.eye(4)
        geom_in_body[:3, :3] = rot.reshape(3, 3)
        geom_in_body[:3, 3] = model.geom_pos[g]
        body_rest = rest_of[body].copy()
        body_rest[:3, :3] = PHYS_TO_ARM  # the body frame itself (not the bone's orientation)
        geom_arm = body_rest @ geom_in_body
        bone_tail = rest_of[body] @ _translation(0.0, float(len_of[body]), 0.0)

        mesh = _mesh_for_geom(model, g, f"{name}.{gname}")
        mesh.materials.append(_material(model.geom_rgba[g]))
        obj = bpy.data.objects.new(f"{name}.{gname}", mesh)
        obj[TAG_ROLE] = "part"
        obj[TAG_CHARACTER] = name
        obj["walker_geom"] = gname
        coll.objects.link(obj)
        obj.parent = arm_obj
        obj.parent_type = "BONE"
        obj.parent_bone = BONE_FOR_BODY[body]
        obj.matrix_parent_inverse = Matrix(np.linalg.inv(bone_tail).tolist())
        obj.matrix_basis = Matrix(geom_arm.tolist())
    return arm_obj


def _translation(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def find_character(scene: bpy.types.Scene) -> bpy.types.Object | None:
    """The scene's walker armature: the one in the settings, else the only tagged one in the scene."""
    s = scene.walker
    if s.character is not None and s.character.type == "ARMATURE" and s.character.name in scene.objects:
        return s.character
    found = [o for o in scene.objects if o.get(TAG_ROLE) == "armature" and o.type == "ARMATURE"]
    return found[0] if len(found) == 1 else None


def walker_params_of(arm_obj: bpy.types.Object) -> tuple[float, float, str] | None:
    """The (height, mass, sex) the armature was built for."""
    try:
        return float(arm_obj["walker_height_m"]), float(arm_obj["walker_mass_kg"]), str(arm_obj["walker_sex"])
    except KeyError:
        return None


def same_body(built: tuple[float, float, str], height_m: float, mass_kg: float, sex: str) -> bool:
    """Whether an armature built for ``built`` (see :func:`walker_params_of`) has this height, mass and sex."""
    return abs(built[0] - height_m) <= 1e-6 and abs(built[1] - mass_kg) <= 1e-6 and built[2] == sex


def heading_deg_of(obj: bpy.types.Object) -> float:
    """CONTRACT heading (CCW from +x) of an object whose front is its -Y axis."""
    m = obj.matrix_world
    fwd_x, fwd_y = -m[0][1], -m[1][1]
    if math.hypot(fwd_x, fwd_y) < 1e-9:
        return 0.0
    return math.degrees(math.atan2(fwd_y, fwd_x))


def make_target_empty(
    context: bpy.types.Context, arm_obj: bpy.types.Object, distance_m: float = 5.0
) -> bpy.types.Object:
    """An empty ``distance_m`` in front of the character, in the character's collection."""
    name = arm_obj.get(TAG_CHARACTER, DEFAULT_NAME)
    h = math.radians(heading_deg_of(arm_obj))
    loc = arm_obj.matrix_world.translation
    empty = bpy.data.objects.new(f"{name} Target", None)
    empty.empty_display_type = "SINGLE_ARROW"
    empty.empty_display_size = 0.5
    empty.location = (loc.x + distance_m * math.cos(h), loc.y + distance_m * math.sin(h), 0.0)
    empty[TAG_ROLE] = "target"
    empty[TAG_CHARACTER] = name
    character_collection(context.scene, name).objects.link(empty)
    return empty
