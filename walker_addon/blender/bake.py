"""Result -> pose: bone transforms from the simulated body frames, and the fast keyframe bake.

For bone b on body k: its armature-space pose is ``A^-1 @ W_k(t) @ O_b`` (``A`` the armature's world matrix,
``W_k`` the body's world frame from ``body_xpos``/``body_xquat``, ``O_b`` the constant bone orientation, read
back from the bone's rest matrix). Blender's ``matrix_basis`` then follows from the rest matrices:
root ``rest^-1 @ pose``; child ``(rest_p^-1 @ rest)^-1 @ pose_p^-1 @ pose``.

Two action APIs are supported, detected by feature: slotted actions (Blender 4.4+; ``Action.slots``,
layers, strips and channelbags, the only API from 5.0 on) and legacy ``Action.fcurves`` (4.2, 4.3).
"""

from __future__ import annotations

from dataclasses import dataclass

import bpy
import numpy as np

from .character_objects import BODY_FOR_BONE, PHYS_TO_ARM, ROOT_BONE

# ----------------------------------------------------------------------------------------------------------
# Quaternion helpers (w, x, y, z), batched


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    """(..., 4) unit quaternions (w, x, y, z) -> (..., 3, 3) rotation matrices."""
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    m = np.empty(q.shape[:-1] + (3, 3))
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 0, 1] = 2 * (x * y - w * z)
    m[..., 0, 2] = 2 * (x * z + w * y)
    m[..., 1, 0] = 2 * (x * y + w * z)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 1, 2] = 2 * (y * z - w * x)
    m[..., 2, 0] = 2 * (x * z - w * y)
    m[..., 2, 1] = 2 * (y * z + w * x)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def mat_to_quat(m: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions (w, x, y, z), w >= 0 where possible."""
    m = np.asarray(m, dtype=float)
    shape = m.shape[:-2]
    m = m.reshape(-1, 3, 3)
    t = np.einsum("nii->n", m)
    # Candidate quaternions from each of the four largest-component branches; pick the best conditioned.
    k = np.empty((m.shape[0], 4, 4))
    k[:, 0] = np.stack([1 + t, m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]], -1)
    k[:, 1] = np.stack(
        [m[:, 2, 1] - m[:, 1, 2], 1 + 2 * m[:, 0, 0] - t, m[:, 0, 1] + m[:, 1, 0], m[:, 0, 2] + m[:, 2, 0]],
        -1,
    )
    k[:, 2] = np.stack(
        [m[:, 0, 2] - m[:, 2, 0], m[:, 0, 1] + m[:, 1, 0], 1 + 2 * m[:, 1, 1] - t, m[:, 1, 2] + m[:, 2, 1]],
        -1,
    )
    k[:, 3] = np.stack(
        [m[:, 1, 0] - m[:, 0, 1], m[:, 0, 2] + m[:, 2, 0], m[:, 1, 2] + m[:, 2, 1], 1 + 2 * m[:, 2, 2] - t],
        -1,
    )
    diag = np.stack([t, m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], -1)
    best = np.argmax(diag, axis=1)
    q = k[np.arange(m.shape[0]), best]
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q *= np.where(q[:, :1] < 0, -1.0, 1.0)
    return q.reshape(shape + (4,))


def make_continuous(q: np.ndarray) -> np.ndarray:
    """Flip signs along axis 0 so consecutive quaternions are on the same hemisphere (smooth curves)."""
    q = q.copy()
    for i in range(1, len(q)):
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
    return q


# ----------------------------------------------------------------------------------------------------------
# Body frames -> bone basis


@dataclass
class BonePoses:
    """Per-bone ``matrix_basis`` channels for n frames."""

    bones: tuple[str, ...]
    location: np.ndarray  # (nb, n, 3) metres, bone-local
    rotation: np.ndarray  # (nb, n, 4) quaternion (w, x, y, z)


def _world_frames(xpos: np.ndarray, xquat: np.ndarray) -> np.ndarray:
    """(n, 3), (n, 4) -> (n, 4, 4)."""
    w = np.zeros(xpos.shape[:-1] + (4, 4))
    w[..., :3, :3] = quat_to_mat(xquat)
    w[..., :3, 3] = xpos
    w[..., 3, 3] = 1.0
    return w


def bone_poses(
    arm_obj: bpy.types.Object,
    body_names: list[str] | tuple[str, ...],
    body_xpos: np.ndarray,
    body_xquat: np.ndarray,
    arm_world: np.ndarray | None = None,
) -> BonePoses:
    """Bone channels reproducing the body frames ``body_xpos`` (n, nbody, 3) / ``body_xquat`` (n, nbody, 4).

    ``arm_world`` is the armature's world matrix (defaults to its current one).
    """
    body_xpos = np.asarray(body_xpos, dtype=float)
    body_xquat = np.asarray(body_xquat, dtype=float)
    a = np.array(arm_obj.matrix_world) if arm_world is None else np.asarray(arm_world, dtype=float)
    a_inv = np.linalg.inv(a)
    index = {n: i for i, n in enumerate(body_names)}
    bones = arm_obj.data.bones
    pose_arm: dict[str, np.ndarray] = {}
    rest: dict[str, np.ndarray] = {}
    names = []
    for bone in bones:  # parents come before children
        body = BODY_FOR_BONE.get(bone.name)
        if body is None or body not in index:
            continue
        r = np.array(bone.matrix_local)
        rest[bone.name] = r
        orient = np.eye(4)
        orient[:3, :3] = PHYS_TO_ARM.T @ r[:3, :3]  # O_b, constant
        k = index[body]
        pose_arm[bone.name] = a_inv @ _world_frames(body_xpos[:, k], body_xquat[:, k]) @ orient
        names.append(bone.name)
    locs, rots = [], []
    for name in names:
        bone = bones[name]
        parent = bone.parent.name if bone.parent is not None and bone.parent.name in pose_arm else None
        if parent is None:
            basis = np.linalg.inv(rest[name]) @ pose_arm[name]
        else:
            rel_rest = np.linalg.inv(rest[parent]) @ rest[name]
            basis = np.linalg.inv(rel_rest) @ np.linalg.inv(pose_arm[parent]) @ pose_arm[name]
        locs.append(basis[:, :3, 3])
        rots.append(make_continuous(mat_to_quat(basis[:, :3, :3])))
    return BonePoses(tuple(names), np.array(locs), np.array(rots))


def apply_pose(arm_obj: bpy.types.Object, poses: BonePoses, frame: int = 0) -> None:
    """Set the pose bones to frame ``frame`` of ``poses`` (live preview while generating)."""
    for i, name in enumerate(poses.bones):
        pb = arm_obj.pose.bones[name]
        pb.rotation_mode = "QUATERNION"
        pb.rotation_quaternion = poses.rotation[i, frame]
        pb.location = poses.location[i, frame] if name == ROOT_BONE else (0.0, 0.0, 0.0)


# ----------------------------------------------------------------------------------------------------------
# Actions (both APIs) and the fast keyframe path


def uses_slotted_actions() -> bool:
    """Blender 4.4+ (slots, layers, channel bags). RNA properties are not class attributes, so look them up
    in the type's RNA description rather than with hasattr (which is False on every version)."""
    props = bpy.types.Action.bl_rna.properties
    return "slots" in props and "layers" in props


def has_legacy_fcurves() -> bool:
    return "fcurves" in bpy.types.Action.bl_rna.properties


class ChannelWriter:
    """Creates F-curves in a new action for one ID, whichever action API this Blender has."""

    def __init__(self, action: bpy.types.Action, id_owner: bpy.types.ID) -> None:
        self.action = action
        self.slot = None
        if uses_slotted_actions():
            slot = action.slots.new(id_type="OBJECT", name=id_owner.name)
            self.slot = slot
            channelbag = None
            try:
                from bpy_extras import anim_utils

                ensure = getattr(anim_utils, "action_ensure_channelbag_for_slot", None)
            except ImportError:  # pragma: no cover
                ensure = None
            if ensure is not None:
                channelbag = ensure(action, slot)
            else:
                layer = action.layers[0] if len(action.layers) else action.layers.new("Layer")
                strip = layer.strips[0] if len(layer.strips) else layer.strips.new(type="KEYFRAME")
                channelbag = strip.channelbag(slot, ensure=True)
            self.channelbag = channelbag
            self._fcurves = channelbag.fcurves
            self._groups = channelbag.groups
        else:
            self.channelbag = None
            self._fcurves = action.fcurves
            self._groups = action.groups

    def fcurve(self, data_path: str, index: int, group: str) -> bpy.types.FCurve:
        if self.channelbag is not None:
            fc = self._fcurves.new(data_path, index=index)
            grp = self._groups.get(group) or self._groups.new(group)
            fc.group = grp
            return fc
        return self._fcurves.new(data_path, index=index, action_group=group)

    def assign(self, id_owner: bpy.types.ID) -> None:
        ad = id_owner.animation_data or id_owner.animation_data_create()
        ad.action = self.action
        if self.slot is not None and getattr(ad, "action_slot", None) != self.slot:
            ad.action_slot = self.slot


def action_fcurves(action: bpy.types.Action, id_owner: bpy.types.ID | None = None) -> list[bpy.types.FCurve]:
    """All F-curves of ``action`` (for the slot ``id_owner`` uses, when it has slots)."""
    if uses_slotted_actions() and len(action.slots):
        slot = None
        if id_owner is not None and id_owner.animation_data is not None:
            slot = getattr(id_owner.animation_data, "action_slot", None)
        slot = slot or action.slots[0]
        out: list[bpy.types.FCurve] = []
        for layer in action.layers:
            for strip in layer.strips:
                cb = strip.channelbag(slot)
                if cb is not None:
                    out.extend(cb.fcurves)
        return out
    return list(action.fcurves)


_LINEAR = bpy.types.Keyframe.bl_rna.properties["interpolation"].enum_items["LINEAR"].value


def write_keys(fc: bpy.types.FCurve, frames: np.ndarray, values: np.ndarray) -> None:
    """The fast path: all keys at once, linear interpolation (one key per frame)."""
    n = len(frames)
    kp = fc.keyframe_points
    kp.add(n)
    co = np.empty(2 * n, dtype=np.float32)
    co[0::2] = frames
    co[1::2] = values
    kp.foreach_set("co", co)
    kp.foreach_set("interpolation", np.full(n, _LINEAR, dtype=np.int32))
    fc.update()


def bake_action(
    arm_obj: bpy.types.Object,
    poses: BonePoses,
    frames: np.ndarray,
    action_name: str,
) -> bpy.types.Action:
    """Write ``poses`` into a NEW action and make it the armature's active action.

    Every bone gets rotation_quaternion keys; the root bone also location (root motion). The action the
    armature had before is kept (given a fake user so it is not lost on save) and NLA is not touched.
    """
    previous = arm_obj.animation_data.action if arm_obj.animation_data is not None else None
    if previous is not None and previous.users <= 1 and not previous.use_fake_user:
        previous.use_fake_user = True
    action = bpy.data.actions.new(action_name)
    action["walker_role"] = "bake"
    writer = ChannelWriter(action, arm_obj)
    frames = np.asarray(frames, dtype=np.float64)
    for i, name in enumerate(poses.bones):
        base = f'pose.bones["{name}"]'
        for c in range(4):
            write_keys(writer.fcurve(f"{base}.rotation_quaternion", c, name), frames, poses.rotation[i, :, c])
        if name == ROOT_BONE:
            for c in range(3):
                write_keys(writer.fcurve(f"{base}.location", c, name), frames, poses.location[i, :, c])
    writer.assign(arm_obj)
    for pb in arm_obj.pose.bones:
        pb.rotation_mode = "QUATERNION"
    return action


def bake_action_keyframe_insert(
    arm_obj: bpy.types.Object, poses: BonePoses, frames: np.ndarray, action_name: str
) -> bpy.types.Action:
    """The slow reference: per-key ``keyframe_insert`` (for the benchmark only)."""
    ad = arm_obj.animation_data or arm_obj.animation_data_create()
    action = bpy.data.actions.new(action_name)
    ad.action = action
    for f_i, frame in enumerate(frames):
        for i, name in enumerate(poses.bones):
            pb = arm_obj.pose.bones[name]
            pb.rotation_quaternion = poses.rotation[i, f_i]
            pb.keyframe_insert("rotation_quaternion", frame=float(frame), group=name)
            if name == ROOT_BONE:
                pb.location = poses.location[i, f_i]
                pb.keyframe_insert("location", frame=float(frame), group=name)
    return action
