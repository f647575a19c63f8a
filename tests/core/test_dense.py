"""Many obstacles: the working set of obstacles the physics runs on, and the navigator's spatial queries.

The simulation of a scene with many obstacles steps a working model holding only the obstacles within the
walker's reach (rebuilt as it walks). These tests check that this never changes the physics: a walker pushed
into an obstacle of a many-obstacle scene touches it exactly as in the full scene, and the recorded full
model replays the run bit for bit.
"""

import math

import mujoco
import numpy as np
import pytest

from walker_addon.core import simulation as simmod
from walker_addon.core.character import build_model
from walker_addon.core.planner.geometry import ObstacleMap, point_in_polygon
from walker_addon.core.result import replay
from walker_addon.core.scenario import CylinderObstacle, PolygonObstacle, parse_scenario
from walker_addon.core.simulation import Simulation, walker_reach


def _scene() -> dict:
    """Walk straight ahead (+x) beside a row of boxes 0.45 m to the left, pushed into them; 150 more
    obstacles scattered 4 to 20 m around."""
    rng = np.random.default_rng(7)
    obs = [{"shape": "box", "center": [0.6 * i, 0.45 + 0.15], "size": [0.5, 0.3, 1.0]} for i in range(12)]
    while len(obs) < 162:
        a, r = rng.uniform(0, 2 * math.pi), rng.uniform(4.0, 20.0)
        x, y = 3.0 + r * math.cos(a), r * math.sin(a)
        if abs(y) < 3.0 and -1.0 < x < 10.0:
            continue
        if len(obs) % 2:
            obs.append({"shape": "cylinder", "center": [x, y], "radius": float(rng.uniform(0.2, 0.5))})
        else:
            obs.append({"shape": "box", "center": [x, y], "size": [0.6, 0.4, 1.0], "yaw_deg": 30.0})
    return {
        "version": 1,
        "obstacles": obs,
        "pushes": [{"time_s": 3.0, "body": "torso", "force_n": [0.0, 250.0, 0.0], "duration_s": 0.3}],
        "max_time_s": 6.0,
    }


@pytest.fixture(scope="module")
def runs():
    sc = parse_scenario(_scene())
    mp = pytest.MonkeyPatch()
    try:
        mp.setattr(simmod, "WORKING_SET_WINDOW_M", 1.0)  # rebuild every 0.5 m of travel: many swaps
        ws = Simulation(sc)
        res_ws = ws.run()
        mp.setattr(simmod, "WORKING_SET_MIN_GEOMS", 10**9)  # the full scene stepped directly
        full = Simulation(sc)
        res_full = full.run()
    finally:
        mp.undo()
    return ws, res_ws, full, res_full


def test_working_set_used_and_rebuilt(runs):
    ws, _, full, _ = runs
    assert full.working_set is None
    assert ws.working_set is not None and ws.working_set.n_builds >= 3
    assert ws.sim_model.ngeom < ws.model.ngeom  # far obstacles left out
    assert ws.model.ngeom == full.model.ngeom  # the result records the full scene


def test_obstacle_contact_detected_as_in_the_full_scene(runs):
    ws, res_ws, full, res_full = runs
    assert res_full.summary["collided"], "the push should drive the walker into the boxes"
    assert res_ws.summary["collided"] == res_full.summary["collided"]
    for key in ("qpos", "qvel", "ctrl", "foot_contact", "body_xpos"):
        assert np.array_equal(getattr(res_ws, key), getattr(res_full, key)), key
    assert res_ws.summary["status"] == res_full.summary["status"]
    assert res_ws.summary["min_clearance_m"] == res_full.summary["min_clearance_m"]


def test_full_scene_replays_the_working_set_run_bit_for_bit(runs):
    _, res_ws, _, _ = runs
    rep = replay(res_ws)
    assert rep.identical, rep


def test_walker_reach_bounds_every_pose():
    m = build_model()
    torso = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")
    reach = walker_reach(m, torso)
    assert 0.8 < reach < 3.0
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(300):
        d.qpos[:] = m.qpos0
        d.qpos[7:] = rng.uniform(-math.pi, math.pi, m.nq - 7)  # any hinge angles, limits or not
        mujoco.mj_kinematics(m, d)
        g = np.nonzero(m.geom_bodyid > 0)[0]
        ext = np.linalg.norm(d.geom_xpos[g] - d.xpos[torso], axis=1) + m.geom_rbound[g]
        worst = max(worst, float(ext.max()))
    assert worst <= reach


def test_working_set_never_leaves_out_an_obstacle_within_reach():
    sc = parse_scenario(_scene())
    sim = Simulation(sc)
    ws = sim.working_set
    rng = np.random.default_rng(1)
    for _ in range(200):
        x, y = rng.uniform(-2.0, 12.0, 2)
        if not ws.valid(x, y):
            ws.build(x, y)
        # anywhere the root can get to during the next tick (slack), every obstacle left out is beyond reach
        a = rng.uniform(0, 2 * math.pi)
        px, py = x + ws.slack * math.cos(a), y + ws.slack * math.sin(a)
        left_out = ~np.isin(ws.owner, ws.included)
        gap = np.hypot(ws.xy[:, 0] - px, ws.xy[:, 1] - py) - ws.r
        assert np.all(gap[left_out] > ws.reach)


def _distances_reference(omap: ObstacleMap, xy, r: float):
    """ObstacleMap.distances as first written: grid cells, bbox filter, then obstacle by obstacle."""
    x, y = float(xy[0]), float(xy[1])
    ids = np.unique(omap._gather(omap._cells_box(x - r, y - r, x + r, y + r), *omap._obs_index()))
    b = omap.bbox[ids]
    dx = np.maximum(np.maximum(b[:, 0] - x, x - b[:, 2]), 0.0)
    dy = np.maximum(np.maximum(b[:, 1] - y, y - b[:, 3]), 0.0)
    ids = ids[dx * dx + dy * dy <= r * r]
    p = np.asarray(xy, dtype=float)
    d = np.empty(len(ids))
    cl = np.empty((len(ids), 2))
    for k, i in enumerate(ids):
        a, bb = omap.polys[i], np.roll(omap.polys[i], -1, axis=0)
        ab = bb - a
        t = np.clip(np.sum((p - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-300), 0, 1)
        q = a + t[:, None] * ab
        dd = np.hypot(q[:, 0] - p[0], q[:, 1] - p[1])
        j = int(np.argmin(dd))
        cl[k] = q[j]
        d[k] = -dd[j] if point_in_polygon(p[None], omap.polys[i])[0] else dd[j]
    return ids, d, cl


def test_spatial_queries_match_the_reference_exactly():
    sc = parse_scenario(_scene())
    obs = [
        *sc.obstacles,
        PolygonObstacle(((8, 8), (11, 8), (11, 11), (9.5, 9), (8, 11))),
        CylinderObstacle((0, 0), 1),
    ]
    omap = ObstacleMap(obs)
    rng = np.random.default_rng(2)
    pts = np.concatenate(
        [rng.uniform(-20, 25, (1500, 2)), rng.uniform(7.5, 11.5, (300, 2)), np.zeros((1, 2))]
    )
    found = inside = 0
    for xy in pts:
        r = float(rng.choice([0.0, 0.7, 2.5, 6.0]))
        got, ref = omap.distances(xy, r), _distances_reference(omap, xy, r)
        assert all(np.array_equal(u, v) for u, v in zip(got, ref, strict=True)), (xy, r)
        assert np.array_equal(omap.near(xy, r), ref[0])
        found += len(ref[0])
        inside += int(np.sum(ref[1] < 0))
    assert found > 500 and inside > 20
