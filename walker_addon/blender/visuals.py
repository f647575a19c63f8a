"""What a run shows in the viewport: the plan and the walked path (poly-spline curves), the target's tolerance
circle and the walker's sensor range (a ring with its field of view, riding on the root bone).

Each is one object tagged ``walker_role`` = plan / path / tolerance / sensor in the character's collection;
a new run replaces them. The ``show_*`` settings hide or show them.
"""

from __future__ import annotations

import math

import bpy
import numpy as np
from mathutils import Matrix

from . import character_objects as co

GROUND_Z = 0.01
ROLES = {"plan": "show_plan", "path": "show_path", "tolerance": "show_tolerance", "sensor": "show_sensor"}
COLORS = {
    "plan": (0.1, 0.5, 1.0, 1.0),
    "path": (1.0, 0.45, 0.05, 1.0),
    "tolerance": (0.1, 0.9, 0.2, 1.0),
    "sensor": (0.9, 0.9, 0.1, 1.0),
}


def _curve_object(
    name: str, role: str, character: str, loops: list[tuple[np.ndarray, bool]]
) -> bpy.types.Object:
    """A curve object of poly splines; ``loops`` are (points (n, 3), closed)."""
    curve = bpy.data.curves.new(name, "CURVE")
    curve.dimensions = "3D"
    curve.bevel_depth = 0.015
    curve[co.TAG_ROLE] = role
    for pts, closed in loops:
        if len(pts) < 2:
            continue
        sp = curve.splines.new("POLY")
        sp.points.add(len(pts) - 1)
        w = np.ones((len(pts), 1))
        sp.points.foreach_set("co", np.hstack([pts, w]).astype(np.float32).ravel())
        sp.use_cyclic_u = closed
    mat = bpy.data.materials.get(f"Walker {role}")
    if mat is None:
        mat = bpy.data.materials.new(f"Walker {role}")
        mat[co.TAG_ROLE] = "material"
        mat.diffuse_color = COLORS[role]
    curve.materials.append(mat)
    obj = bpy.data.objects.new(name, curve)
    obj[co.TAG_ROLE] = role
    obj[co.TAG_CHARACTER] = character
    obj.color = COLORS[role]
    return obj


def _circle(center_xy, radius: float, n: int = 64) -> np.ndarray:
    a = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return np.c_[center_xy[0] + radius * np.cos(a), center_xy[1] + radius * np.sin(a), np.full(n, GROUND_Z)]


def remove_visuals(character: str) -> None:
    for role in ROLES:
        for obj in co.tagged(role, character):
            data = obj.data
            bpy.data.objects.remove(obj)
            if data is not None and data.users == 0:
                bpy.data.curves.remove(data)


def make_visuals(
    context: bpy.types.Context,
    arm_obj: bpy.types.Object,
    plan_xy: np.ndarray,
    com: np.ndarray,
    goal_xy: tuple[float, float] | None,
    tolerance_m: float,
    sensor_radius_m: float,
    fov_deg: float,
) -> list[bpy.types.Object]:
    """(Re)make the four display objects for this character."""
    name = str(arm_obj.get(co.TAG_CHARACTER, co.DEFAULT_NAME))
    remove_visuals(name)
    coll = co.character_collection(context.scene, name)
    made = []
    plan = np.asarray(plan_xy, dtype=float).reshape(-1, 2)
    made.append(
        _curve_object(f"{name} Plan", "plan", name, [(np.c_[plan, np.full(len(plan), GROUND_Z)], False)])
    )
    path = np.asarray(com, dtype=float).reshape(-1, 3)
    made.append(
        _curve_object(
            f"{name} Path", "path", name, [(np.c_[path[:, :2], np.full(len(path), GROUND_Z)], False)]
        )
    )
    if goal_xy is not None:
        made.append(
            _curve_object(f"{name} Tolerance", "tolerance", name, [(_circle(goal_xy, tolerance_m), True)])
        )
    # Sensor: a ring and the field-of-view wedge in the root bone's frame (bone Y up, bone Z forward), on the
    # ground below the hips; it rides on the root bone so it follows the walk.
    half = math.radians(fov_deg)
    ring = _circle((0.0, 0.0), sensor_radius_m)
    wedge = np.array(
        [
            [sensor_radius_m * math.sin(half), sensor_radius_m * math.cos(half), GROUND_Z],
            [0.0, 0.0, GROUND_Z],
            [-sensor_radius_m * math.sin(half), sensor_radius_m * math.cos(half), GROUND_Z],
        ]
    )
    sensor = _curve_object(f"{name} Sensor", "sensor", name, [(ring, True), (wedge, False)])
    made.append(sensor)
    for obj in made:
        coll.objects.link(obj)
    _ride_on_root(sensor, arm_obj)
    apply_visibility(context.scene)
    return made


def _ride_on_root(obj: bpy.types.Object, arm_obj: bpy.types.Object) -> None:
    """Parent ``obj`` (drawn in a ground frame: x right, y forward) to the root bone at ground level."""
    bone = arm_obj.data.bones.get(co.ROOT_BONE)
    if bone is None:
        return
    rest = np.array(bone.matrix_local)
    tail = rest @ _t(0.0, bone.length, 0.0)
    hip = rest[:3, 3]
    # ground frame in armature space: origin below the root, x = character's right (+... -X), y = forward (-Y)
    ground = np.array([[-1.0, 0, 0, hip[0]], [0, -1.0, 0, hip[1]], [0, 0, 1.0, 0.0], [0, 0, 0, 1.0]])
    obj.parent = arm_obj
    obj.parent_type = "BONE"
    obj.parent_bone = co.ROOT_BONE
    obj.matrix_parent_inverse = Matrix(np.linalg.inv(tail).tolist())
    obj.matrix_basis = Matrix(ground.tolist())


def _t(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def apply_visibility(scene: bpy.types.Scene) -> None:
    s = scene.walker
    for role, prop in ROLES.items():
        hide = not getattr(s, prop)
        for obj in co.tagged(role):
            if obj.hide_viewport != hide:
                obj.hide_viewport = hide
            if obj.hide_render != hide:
                obj.hide_render = hide
