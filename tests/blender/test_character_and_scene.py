"""Build Character (parts from the MjModel geoms on a .L/.R armature) and reading the scene into a Scenario."""

from __future__ import annotations

import math

import bmesh
import bpy
import mujoco
import numpy as np
import pytest
from conftest import add_to_collection, new_collection

from walker_addon.blender import character_objects as co
from walker_addon.blender import scene_reader
from walker_addon.core import character as core_character
from walker_addon.core import scenario as sc

EXPECTED_BONES = {
    "torso",
    "head",
    "upper_arm.L",
    "upper_arm.R",
    "forearm.L",
    "forearm.R",
    "thigh.L",
    "thigh.R",
    "shin.L",
    "shin.R",
    "foot.L",
    "foot.R",
}


def test_build_character_matches_the_physics_model(character, walker):
    arm = character
    assert {b.name for b in arm.data.bones} == EXPECTED_BONES
    assert arm.data.bones["torso"].parent is None
    assert arm.data.bones["shin.L"].parent.name == "thigh.L"
    coll = bpy.data.collections["Walker"]
    assert arm.name in coll.objects
    model = core_character.build_model(scene_reader.walker_params(walker))
    body_geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] > 0]
    parts = [o for o in arm.children if o.get(co.TAG_ROLE) == "part"]
    assert len(parts) == len(body_geoms)
    assert all(o.parent_type == "BONE" and o.parent_bone in EXPECTED_BONES for o in parts)
    assert all(o.name in coll.objects for o in parts)
    # Each part sits where its geom is when the simulation starts from this armature (same place, facing).
    data = mujoco.MjData(model)
    h = math.radians(co.heading_deg_of(arm))
    data.qpos[0:2] = arm.location.x, arm.location.y
    data.qpos[3:7] = [math.cos(h / 2), 0.0, 0.0, math.sin(h / 2)]
    mujoco.mj_forward(model, data)
    for g in body_geoms:
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g)
        obj = bpy.data.objects[f"Walker.{name}"]
        np.testing.assert_allclose(np.array(obj.matrix_world.translation), data.geom_xpos[g], atol=1e-5)
        rot = np.array(obj.matrix_world.to_3x3())
        np.testing.assert_allclose(rot, data.geom_xmat[g].reshape(3, 3), atol=1e-5)
    # sizes: the sole box and a limb cylinder
    g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "sole_l")
    np.testing.assert_allclose(
        sorted(bpy.data.objects["Walker.sole_l"].dimensions), sorted(2 * model.geom_size[g]), rtol=1e-5
    )
    g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "thigh_l")
    dims = bpy.data.objects["Walker.thigh_l"].dimensions
    assert dims.z == pytest.approx(2 * model.geom_size[g][1], rel=1e-5)
    assert dims.x == pytest.approx(2 * model.geom_size[g][0], rel=1e-2)


def test_start_and_heading_from_the_armature(character, walker):
    arm = character
    assert co.heading_deg_of(arm) == pytest.approx(30.0 - 90.0)
    scen = scene_reader.read_scenario(bpy.context, arm)
    assert scen.start.position == pytest.approx((1.0, 2.0))
    assert scen.start.heading_deg == pytest.approx(-60.0)
    assert scen.goal.position == pytest.approx(tuple(walker.target.location)[:2])
    assert scen.walker.height_m == walker.height_m


def test_rebuild_replaces_only_what_it_made(character, walker):
    arm = character
    user_obj = bpy.data.objects.new("UserEmpty", None)
    bpy.data.collections["Walker"].objects.link(user_obj)
    user_child = bpy.data.objects.new("UserHat", None)
    bpy.context.scene.collection.objects.link(user_child)
    user_child.parent = arm
    parts_before = sorted(o.name for o in arm.children if o.get(co.TAG_ROLE) == "part")
    walker.height_m = 1.6
    assert bpy.ops.walker.build_character() == {"FINISHED"}
    assert walker.character == arm  # same object: its placement, actions and NLA are kept
    assert arm.location.x == pytest.approx(1.0)
    assert "UserEmpty" in bpy.data.objects and "UserHat" in bpy.data.objects
    assert bpy.data.objects["UserHat"].parent == arm
    parts_after = sorted(o.name for o in arm.children if o.get(co.TAG_ROLE) == "part")
    assert parts_after == parts_before
    assert co.walker_params_of(arm)[0] == pytest.approx(1.6)
    assert len([o for o in bpy.data.objects if o.get(co.TAG_ROLE) == "target"]) == 1


def _mesh_object(name: str, verts, faces, coll):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    obj = bpy.data.objects.new(name, mesh)
    coll.objects.link(obj)
    return obj


def _prism(outline, height: float):
    n = len(outline)
    verts = [(x, y, 0.0) for x, y in outline] + [(x, y, height) for x, y in outline]
    bm = bmesh.new()
    vs = [bm.verts.new(v) for v in verts]
    bm.faces.new(vs[:n][::-1])
    bm.faces.new(vs[n:])
    for i in range(n):
        j = (i + 1) % n
        bm.faces.new((vs[i], vs[j], vs[n + j], vs[n + i]))
    return bm


def _prism_object(name, outline, height, coll):
    bm = _prism(outline, height)
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    obj = bpy.data.objects.new(name, mesh)
    coll.objects.link(obj)
    return obj


def _inside(poly: np.ndarray, p) -> bool:
    x, y = p
    inside = False
    for i in range(len(poly)):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % len(poly)]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside


def test_obstacles_from_evaluated_geometry(walker):
    coll = new_collection("Obstacles")
    sub = bpy.data.collections.new("More")
    coll.children.link(sub)
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(3.0, 1.0, 0.6))
    box = bpy.context.object
    box.scale = (2.0, 1.0, 1.2)
    box.rotation_euler.z = math.radians(30.0)
    add_to_collection(box, coll)
    bpy.ops.mesh.primitive_cylinder_add(vertices=32, radius=0.4, depth=1.5, location=(-2.0, 0.5, 0.75))
    add_to_collection(bpy.context.object, sub)
    l_shape = _prism_object("L", [(0, 0), (2, 0), (2, 0.5), (0.5, 0.5), (0.5, 2), (0, 2)], 1.0, coll)
    l_shape.location = (10.0, 0.0, 0.0)
    u_shape = _prism_object(
        "U", [(0, 0), (3, 0), (3, 3), (2.5, 3), (2.5, 0.5), (0.5, 0.5), (0.5, 3), (0, 3)], 0.8, coll
    )
    u_shape.location = (20.0, 0.0, 0.0)
    bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.0, 10.0, 0.5))
    arrayed = bpy.context.object
    mod = arrayed.modifiers.new("Array", "ARRAY")
    mod.count = 3
    add_to_collection(arrayed, coll)
    bpy.context.view_layer.update()

    obs = list(scene_reader.read_obstacles(coll, bpy.context.evaluated_depsgraph_get()))
    boxes = [o for o in obs if isinstance(o, sc.BoxObstacle)]
    cyls = [o for o in obs if isinstance(o, sc.CylinderObstacle)]
    polys = [o for o in obs if isinstance(o, sc.PolygonObstacle)]
    assert len(boxes) == 1 and len(cyls) == 1
    b = boxes[0]
    assert b.center == pytest.approx((3.0, 1.0), abs=1e-5)
    assert b.size[2] == pytest.approx(1.2, abs=1e-5)
    sx, sy, yaw = round(b.size[0], 4), round(b.size[1], 4), b.yaw_deg % 180
    if sx < sy:  # the same box described from its other side
        sx, sy, yaw = sy, sx, (yaw + 90) % 180
    assert (sx, sy) == (2.0, 1.0) and yaw == pytest.approx(30.0, abs=1e-3)
    c = cyls[0]
    assert c.center == pytest.approx((-2.0, 0.5), abs=1e-4)
    assert c.radius == pytest.approx(0.4, abs=1e-4) and c.height == pytest.approx(1.5, abs=1e-4)
    # the L and U keep their notches (not convex hulls); the arrayed cube is the modifier's result: 3 m long
    assert len(polys) == 3
    l_poly = next(p for p in polys if 9 < np.mean([q[0] for q in p.points]) < 12)
    lp = np.array(l_poly.points)
    assert abs(scene_reader.polygon_area(lp)) == pytest.approx(1.75, rel=0.04)
    assert not _inside(lp, (11.2, 1.2)) and _inside(lp, (10.25, 1.5)) and _inside(lp, (11.5, 0.25))
    u_poly = next(p for p in polys if np.mean([q[0] for q in p.points]) > 19)
    up = np.array(u_poly.points)
    assert abs(scene_reader.polygon_area(up)) == pytest.approx(4.0, rel=0.04)
    assert not _inside(up, (21.5, 2.0)) and _inside(up, (20.25, 2.5))
    assert u_poly.height == pytest.approx(0.8)
    arr = next(p for p in polys if abs(np.mean([q[1] for q in p.points]) - 10.0) < 1.0)
    xs = np.array(arr.points)[:, 0]
    assert xs.min() == pytest.approx(-0.5, abs=0.03) and xs.max() == pytest.approx(2.5, abs=0.03)


def test_generated_objects_are_not_obstacles(character, walker):
    walker.obstacles = bpy.data.collections["Walker"]  # a careless choice: the character's own collection
    scen = scene_reader.read_scenario(bpy.context, character)
    assert scen.obstacles == ()
