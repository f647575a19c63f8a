"""min_clearance_m: the closest approach of the walker's geoms to the obstacles, against exact references.

With MuJoCo 3.3.5+ mj_geomDistance sometimes answers 0.0 for a box decimetres away from the sole box (its
native GJK; google-deepmind/mujoco#3383), which made the summary's figure 0.0 for walks that never came
near an obstacle. The references here are computed independently of MuJoCo's colliders and of the code
under test: box-box from the boxes' corners and edges, a vertical cylinder from the sole's footprint.
"""

from __future__ import annotations

import itertools
import math

import mujoco
import numpy as np
import pytest

from walker_addon.core import metrics
from walker_addon.core.anthropometry import body_dimensions
from walker_addon.core.character import build_model, standing_qpos
from walker_addon.core.scenario import BoxObstacle, CylinderObstacle, WalkerParams

TOL = 2e-3  # m
WALKER = WalkerParams()
BODY = body_dimensions(WALKER.height_m, WALKER.mass_kg, WALKER.sex)
SIGNS = np.array(list(itertools.product((-1.0, 1.0), repeat=3)))


# --- independent references ------------------------------------------------------------------------------


def _corners(size, pos, mat) -> np.ndarray:
    return pos + (SIGNS * size) @ np.asarray(mat).reshape(3, 3).T


def _point_box(p: np.ndarray, size, pos, mat) -> np.ndarray:
    q = (p - pos) @ np.asarray(mat).reshape(3, 3)
    return np.linalg.norm(np.maximum(np.abs(q) - size, 0.0), axis=-1)


def _seg_seg(p1, q1, p2, q2) -> float:
    """Distance between segments p1-q1 and p2-q2 (Ericson, Real-Time Collision Detection 5.1.9)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    c, b = d1 @ r, d1 @ d2
    den = a * e - b * b
    s = float(np.clip((b * f - c * e) / den, 0.0, 1.0)) if den > 1e-14 else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        t, s = 0.0, float(np.clip(-c / a, 0.0, 1.0))
    elif t > 1.0:
        t, s = 1.0, float(np.clip((b - c) / a, 0.0, 1.0))
    return float(np.linalg.norm(p1 + s * d1 - p2 - t * d2))


def _edges(corners: np.ndarray):
    for i, j in itertools.combinations(range(8), 2):
        if np.abs(SIGNS[i] - SIGNS[j]).sum() == 2:  # differ in one coordinate
            yield corners[i], corners[j]


def _sat_separated(a, b) -> bool:
    """Two boxes (size, pos, mat) are disjoint: some face normal or edge-edge cross product separates them."""
    ra, rb = np.asarray(a[2]).reshape(3, 3), np.asarray(b[2]).reshape(3, 3)
    t = b[1] - a[1]
    axes = [ra[:, i] for i in range(3)] + [rb[:, i] for i in range(3)]
    axes += [np.cross(ra[:, i], rb[:, j]) for i in range(3) for j in range(3)]
    for ax in axes:
        n = np.linalg.norm(ax)
        if n < 1e-9:
            continue
        ax = ax / n
        if abs(t @ ax) > np.abs(ra.T @ ax) @ a[0] + np.abs(rb.T @ ax) @ b[0]:
            return True
    return False


def box_box_distance(a, b) -> float:
    """Exact distance between two disjoint boxes (size, pos, mat): the closest pair of points is a corner
    against the other box or a pair of edges."""
    assert _sat_separated(a, b)
    ca, cb = _corners(*a), _corners(*b)
    best = min(_point_box(ca, *b).min(), _point_box(cb, *a).min())
    for ea in _edges(ca):
        for eb in _edges(cb):
            best = min(best, _seg_seg(*ea, *eb))
    return float(best)


def _point_seg_2d(p, a, b) -> float:
    ab = b - a
    t = float(np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0)) if ab @ ab > 0 else 0.0
    return float(np.hypot(*(p - a - t * ab)))


def box_vertical_cylinder_distance(box, centre_xy, radius) -> float:
    """Distance from a box to a vertical cylinder spanning the box's heights: its footprint (the hull of the
    corners' projections) against the disc. Every segment between two corners lies in the hull, and the
    hull's edges are among them, so the closest of them is as near as the hull (for a centre outside it)."""
    pts = _corners(*box)[:, :2]
    c = np.asarray(centre_xy, dtype=float)
    return min(_point_seg_2d(c, pts[i], pts[j]) for i, j in itertools.combinations(range(8), 2)) - radius


# --- the walker beside an obstacle ----------------------------------------------------------------------


def _scene(obstacle, heading=0.0, xy=(0.0, 0.0)):
    km = build_model(WALKER)
    m = build_model(WALKER, (obstacle,))
    ob = np.array([g for g in range(m.ngeom) if (m.geom(g).name or "").startswith("obstacle_")])
    q = standing_qpos(km, BODY, xy, heading)
    return m, km, ob, q


def _walker(heading=0.0):
    km = build_model(WALKER)
    return km, standing_qpos(km, BODY, (0.0, 0.0), heading)


def _soles(km, q):
    """The soles as (size, pos, mat) in the pose q."""
    d = mujoco.MjData(km)
    d.qpos[:] = q
    mujoco.mj_kinematics(km, d)
    out = []
    for side in "lr":
        g = km.geom(f"sole_{side}").id
        out.append((km.geom_size[g].copy(), d.geom_xpos[g].copy(), d.geom_xmat[g].copy()))
    return out


def _toe(km, q, heading) -> float:
    u = np.array([math.cos(heading), math.sin(heading), 0.0])
    return max(float((_corners(*s) @ u).max()) for s in _soles(km, q))


def _box_ahead(km, q, heading, gap, yaw_deg=0.0, length=0.8, width=1.2, height=0.12) -> BoxObstacle:
    """A low box (a kerb) across the walker's path, its near face ``gap`` ahead of the toes (before yaw)."""
    c = (_toe(km, q, heading) + gap + length / 2) * np.array([math.cos(heading), math.sin(heading)])
    return BoxObstacle(
        center=(float(c[0]), float(c[1])),
        size=(length, width, height),
        yaw_deg=math.degrees(heading) + yaw_deg,
    )


def _obstacle_box(m, ob):
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    g = int(ob[0])
    return m.geom_size[g].copy(), d.geom_xpos[g].copy(), d.geom_xmat[g].copy()


def _old_min_clearance(m, km, ob, qpos) -> float:
    """What the summary computed before: every body geom against the obstacle, mj_geomDistance alone."""
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    kd = mujoco.MjData(km)
    body_g = np.nonzero(m.geom_bodyid > 0)[0]
    kin_g = np.nonzero(km.geom_bodyid > 0)[0]
    best = math.inf
    for q in qpos:
        kd.qpos[:] = q
        mujoco.mj_kinematics(km, kd)
        d.geom_xpos[body_g] = kd.geom_xpos[kin_g]
        d.geom_xmat[body_g] = kd.geom_xmat[kin_g]
        for og in ob:
            for bg in body_g:
                best = min(best, mujoco.mj_geomDistance(m, d, int(bg), int(og), 2.0, np.zeros(6)))
    return best


@pytest.mark.parametrize("gap", [0.03, 0.1, 0.4, 0.8, 1.2])
def test_box_ahead_of_the_toes_at_a_known_gap(gap):
    km, q = _walker()
    m, km, ob, q = _scene(_box_ahead(km, q, 0.0, gap))
    got = metrics.min_clearance(m, km, ob, q[None])
    assert got == pytest.approx(gap, abs=TOL)
    if gap in (0.1, 0.4) and mujoco.__version__ == "3.3.7":
        # mj_geomDistance alone answers 0.0 for the soles here: the summary's old figure
        assert _old_min_clearance(m, km, ob, q[None]) == 0.0


@pytest.mark.parametrize(
    ("heading_deg", "yaw_deg", "gap"),
    [(0, 0, 0.4), (15, 20, 0.4), (30, 0, 0.8), (45, 0, 0.8), (60, 45, 0.4), (75, 20, 0.1), (130, 10, 0.25)],
)
def test_turned_walker_and_box_against_the_exact_box_box_distance(heading_deg, yaw_deg, gap):
    h = math.radians(heading_deg)
    km, q = _walker(h)
    m, km, ob, q = _scene(_box_ahead(km, q, h, gap, yaw_deg), heading=h)
    box = _obstacle_box(m, ob)
    truth = min(box_box_distance(s, box) for s in _soles(km, q))  # the kerb is low: the soles are nearest
    assert truth > 0.02
    assert metrics.min_clearance(m, km, ob, q[None]) == pytest.approx(truth, abs=TOL)


@pytest.mark.parametrize(("gap", "radius"), [(0.05, 0.2), (0.3, 0.4), (0.9, 0.3)])
def test_cylinder_ahead_of_a_toe(gap, radius):
    km, q = _walker()
    sole_l = _soles(km, q)[0]
    centre = (_toe(km, q, 0.0) + gap + radius, float(sole_l[1][1]))  # straight ahead of the left toe
    m, km, ob, q = _scene(CylinderObstacle(center=centre, radius=radius, height=0.12))
    truth = min(box_vertical_cylinder_distance(s, centre, radius) for s in _soles(km, q))
    assert truth == pytest.approx(gap, abs=1e-9)
    assert metrics.min_clearance(m, km, ob, q[None]) == pytest.approx(truth, abs=TOL)


def test_cylinder_beside_a_turned_walker():
    h = math.radians(35.0)
    km, q = _walker(h)
    toe = _toe(km, q, h)
    u, v = np.array([math.cos(h), math.sin(h)]), np.array([-math.sin(h), math.cos(h)])
    centre = tuple(float(c) for c in (toe + 0.3) * u + 0.25 * v)
    m, km, ob, q = _scene(CylinderObstacle(center=centre, radius=0.25, height=0.12), heading=h)
    truth = min(box_vertical_cylinder_distance(s, centre, 0.25) for s in _soles(km, q))
    assert 0.05 < truth < 0.4
    assert metrics.min_clearance(m, km, ob, q[None]) == pytest.approx(truth, abs=TOL)


def test_the_closest_frame_counts():
    """Frames walking the standing pose towards the kerb and back: the minimum is the nearest frame's gap."""
    km, q = _walker()
    m, km, ob, q = _scene(_box_ahead(km, q, 0.0, 1.0))
    shifts = [0.0, 0.3, 0.55, 0.7, 0.62, 0.2]
    qpos = np.array([q + np.r_[s, np.zeros(len(q) - 1)] for s in shifts])
    assert metrics.min_clearance(m, km, ob, qpos) == pytest.approx(1.0 - 0.7, abs=TOL)
    assert metrics.min_clearance(m, km, ob, qpos[:0]) is None
    assert metrics.min_clearance(m, km, ob[:0], qpos) is None


def test_overlap_is_not_positive():
    km, q = _walker()
    m, km, ob, q = _scene(_box_ahead(km, q, 0.0, -0.05))  # the kerb over the toes
    assert metrics.min_clearance(m, km, ob, q[None]) <= 0.0


# --- the pair distance on its own: random poses of walker-like shapes against obstacles ------------------

PAIRS_XML = """<mujoco><worldbody>
<geom name="box_ob" type="box" size="0.3 0.4 0.5" pos="0 0 0.5" quat="0.95 0 0 0.31"/>
<geom name="cyl_ob" type="cylinder" size="0.3 0.5" pos="3 0 0.5"/>
<body><freejoint/><geom name="sole" type="box" size="0.12 0.05 0.02"/></body>
<body><freejoint/><geom name="limb" type="capsule" size="0.06 0.2"/></body>
</worldbody></mujoco>"""


def test_pair_distance_on_random_poses_against_exact_references():
    m = mujoco.MjModel.from_xml_string(PAIRS_XML)
    d = mujoco.MjData(m)
    box_ob, cyl_ob, sole, limb = (m.geom(n).id for n in ("box_ob", "cyl_ob", "sole", "limb"))
    rng = np.random.default_rng(3)
    checked = raw_wrong = 0
    for _ in range(150):
        for adr in (0, 7):
            d.qpos[adr : adr + 3] = [rng.uniform(-1.0, 4.0), rng.uniform(-1.2, 1.2), rng.uniform(0.0, 1.1)]
            quat = rng.normal(size=4)
            d.qpos[adr + 3 : adr + 7] = quat / np.linalg.norm(quat)
        mujoco.mj_kinematics(m, d)
        sb = (m.geom_size[sole], d.geom_xpos[sole], d.geom_xmat[sole])
        ob = (m.geom_size[box_ob], d.geom_xpos[box_ob], d.geom_xmat[box_ob])
        if _sat_separated(sb, ob):
            truth = box_box_distance(sb, ob)
            got = metrics._geom_distance(m, d, sole, box_ob)
            assert got == pytest.approx(truth, abs=1e-4)
            raw = mujoco.mj_geomDistance(m, d, sole, box_ob, 2.0, np.zeros(6))
            raw_wrong += abs(raw - min(truth, 2.0)) > TOL
            checked += 1
        # the capsule's axis against the cylinder (vertical): sample the axis densely, exact point distances
        r, hl = m.geom_size[limb][:2]
        axis = d.geom_xpos[limb] + np.outer(np.linspace(-hl, hl, 4001), d.geom_xmat[limb].reshape(3, 3)[:, 2])
        cq = axis - d.geom_xpos[cyl_ob]
        cr, ch = m.geom_size[cyl_ob][:2]
        pd = np.hypot(
            np.maximum(np.hypot(cq[:, 0], cq[:, 1]) - cr, 0.0), np.maximum(np.abs(cq[:, 2]) - ch, 0.0)
        )
        truth = pd.min() - r
        got = metrics._geom_distance(m, d, limb, cyl_ob)
        if truth > 1e-3:
            assert got == pytest.approx(truth, abs=5e-4)
        else:
            assert got < 2e-3
    assert checked > 100
    print(f"mj_geomDistance alone wrong on {raw_wrong}/{checked} separated box-box pairs")
