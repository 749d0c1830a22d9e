"""The named robots from example-robot-data (Unitree G1 and Go2): loading, standing, maps."""

from __future__ import annotations

import importlib.metadata
import math
import re
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from bodymap.balance.contacts import foot_contact_candidates
from bodymap.balance.options import BalanceOptions
from bodymap.bodies import get_body
from bodymap.correspondence import Correspondence
from bodymap.errors import RobotLoadError
from bodymap.retarget import load_map, read_motion, retarget, see_clip
from bodymap.robots import NAMED_ROBOTS, load_imitator
from bodymap.run.options import RunOptions
from bodymap.sim.pybullet_world import PyBulletWorld

pytest.importorskip("pinocchio")


def _walk() -> Path:
    import pybullet_data

    return Path(pybullet_data.getDataPath()) / "data" / "motions" / "humanoid3d_walk.txt"


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("BODYMAP_CACHE", str(tmp_path_factory.getbasetemp() / "robot-cache"))


@pytest.fixture(scope="module")
def walk_states():
    body = get_body("humanoid")
    clip = read_motion(_walk())
    from bodymap.retarget import marker_map_for

    return see_clip(clip, body, marker_map_for(clip, body)).demonstration.states


# ------------------------------------------------------------------------- loading
@pytest.mark.parametrize(("name", "dofs", "feet"), [
    ("g1", 29, ("left_ankle_roll_link", "right_ankle_roll_link")),
    ("go2", 12, ("FR_foot", "FL_foot", "RR_foot", "RL_foot")),
])
def test_loads_in_pinocchio_and_pybullet_with_meshes(name, dofs, feet):
    import pinocchio as pin

    im = load_imitator(name)
    assert im.kind == "named" and im.floating_base and im.default_map == f"humanoid-{name}"
    assert im.model.n_dofs == dofs and im.model.feet == feet
    text = im.urdf.read_text()
    assert "package://" not in text
    meshes = re.findall(r'<mesh\s+filename="([^"]+)"', text)
    assert meshes and all(Path(m).is_absolute() and Path(m).is_file() for m in meshes)
    # Pinocchio: kinematics (bodymap's Robot) and both geometry models, meshes loaded
    n_coll = len(re.findall(r"<collision>", re.sub(r"<!--.*?-->", "", text, flags=re.DOTALL)))
    coll = pin.buildGeomFromUrdf(im.model.model, str(im.urdf), pin.GeometryType.COLLISION)
    vis = pin.buildGeomFromUrdf(im.model.model, str(im.urdf), pin.GeometryType.VISUAL)
    assert coll.ngeoms == n_coll and vis.ngeoms > 0
    # PyBullet: the same joints in the same order, every mesh read, the same mass (no link
    # left at PyBullet's 1 kg default for a link without <inertial>)
    cid = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(im.urdf), physicsClientId=cid)
        n = p.getNumJoints(body, physicsClientId=cid)
        movable = [p.getJointInfo(body, k, physicsClientId=cid)[1].decode() for k in range(n)
                   if p.getJointInfo(body, k, physicsClientId=cid)[2] != p.JOINT_FIXED]
        assert tuple(movable) == im.joint_names
        # (PyBullet reports its own cylinders as meshes of an "unknown_file")
        files = {s[4].decode() for k in range(-1, n)
                 for s in p.getCollisionShapeData(body, k, physicsClientId=cid)
                 if s[2] == p.GEOM_MESH and s[4] != b"unknown_file"}
        assert files and all(Path(f).is_file() for f in files) and files <= set(meshes)
        mass = sum(p.getDynamicsInfo(body, k, physicsClientId=cid)[0] for k in range(-1, n))
    finally:
        p.disconnect(cid)
    assert mass == pytest.approx(im.model.total_mass, abs=0.01)


def test_a_missing_example_robot_data_says_what_to_install(monkeypatch):
    from bodymap import robots

    def missing(name):
        raise importlib.metadata.PackageNotFoundError(name)

    robots._example_robot_data_share.cache_clear()
    monkeypatch.setattr(importlib.metadata, "distribution", missing)
    try:
        with pytest.raises(RobotLoadError, match=r"example-robot-data.*pip install"):
            load_imitator("g1")
    finally:
        robots._example_robot_data_share.cache_clear()


# ------------------------------------------------------------------------- standing
def _contact_points_world(im) -> np.ndarray:
    """Bottom of every candidate contact shape of the feet, (k, 3) [m], at the model's pose."""
    out = []
    for foot in im.model.feet:
        pts, reach = foot_contact_candidates(im.urdf, foot)
        w = pts @ im.model.frame_rotation(foot).T + im.model.frame_position(foot)
        w[:, 2] -= reach
        out.append(w)
    return np.vstack(out)


@pytest.mark.parametrize("name", ["g1", "go2"])
def test_standing_pose_has_level_feet_and_the_com_over_them(name):
    from bodymap.balance.geometry import SupportPolygon

    im = load_imitator(name)
    r = im.model
    assert r.within_limits(im.standing)
    r.update(im.standing)
    if name == "g1":  # flat soles: every contact sphere at one height, the soles level
        z = _contact_points_world(im)[:, 2]
        assert np.ptp(z) < 1e-3
        for foot in r.feet:
            assert r.frame_rotation(foot)[:, 2] @ [0, 0, 1] > math.cos(math.radians(0.5))
    else:  # point feet: the four foot centres level
        assert np.ptp(r.foot_positions()[:, 2]) < 1e-3
    xy = (_contact_points_world(im) if name == "g1" else r.foot_positions())[:, :2]
    margin = SupportPolygon(xy).signed_distance(r.com()[:2])
    assert margin > 0.05  # [m]: inside, well clear of every edge
    # fore-aft: the CoM within the middle half of the feet's extent
    lo, hi = xy[:, 0].min(), xy[:, 0].max()
    assert lo + 0.25 * (hi - lo) < r.com()[0] < hi - 0.25 * (hi - lo)


@pytest.mark.parametrize("name", ["g1", "go2"])
def test_stands_for_5_s_in_pybullet_at_its_standing_pose(name):
    im = load_imitator(name)
    with PyBulletWorld(im.model, fixed_base=False, initial_state=im.standing) as w:
        cid, rid = w.client_id, w.robot_id
        # put the lowest point of the collision shapes (PyBullet's own geometry: meshes as
        # their convex hulls, not their bounding boxes) on the plane
        gap = min(c[8] for c in p.getClosestPoints(rid, w.plane_id, 0.2, physicsClientId=cid))
        pos, orn = w.base_pose()
        w.reset(im.standing, (pos[0], pos[1], pos[2] - gap), orn)
        start = [len(p.getClosestPoints(rid, w.plane_id, 1e-3, linkIndexA=w.link_index(f),
                                        physicsClientId=cid)) for f in im.model.feet]
        tilt = 0.0
        for _ in range(int(5.0 / w.dt)):
            w.step()
            tilt = max(tilt, w.base_tilt())
        end = [len(w.contact_points(f)) for f in im.model.feet]
        held = np.abs(w.read().positions - im.standing).max()
        others = {c[3] for c in w.contact_points()} - {w.link_index(f) for f in im.model.feet}
    assert all(start), start  # every foot within 1 mm of the plane at the start
    assert math.degrees(tilt) < 2.0
    assert all(end), end  # and after 5 s
    assert not others  # nothing but the feet on the ground
    assert held < 0.02


# ------------------------------------------------------------------------- maps
def _segment_tip(body, state, segment):
    names = [s.name for s in body.segments]
    return body.fk_rigid(state).tip[names.index(segment)]


#: For a humanoid segment: the humanoid point its DOFs move, and the G1 link and point (in the
#: link frame [m]) that stand for it: the ankle for hip and knee, the toe for the ankle, the
#: hand for the arm, the head for the torso.
_G1_POINTS = {
    "torso": ("head", "torso_link", (0.0, 0.0, 0.45)),
    **{f"{s}{seg}": (f"{s}W", f"{side}_rubber_hand", (0.05, 0.0, 0.0))
       for s, side in (("L", "left"), ("R", "right")) for seg in ("S", "E", "W")},
    **{f"{s}{seg}": (f"{s}K", f"{side}_ankle_pitch_link", (0.0, 0.0, 0.0))
       for s, side in (("L", "left"), ("R", "right")) for seg in ("H", "K")},
    **{f"{s}An": (f"{s}Ft", f"{side}_ankle_roll_link", (0.12, 0.0, -0.03))
       for s, side in (("L", "left"), ("R", "right"))},
}


def test_g1_map_signs_move_the_g1_limb_the_humanoid_s_way():
    body = get_body("humanoid")
    im = load_imitator("g1")
    r = im.model
    C, _ = load_map("humanoid-g1", body, r)
    delta = 1e-3
    checked = 0
    for i, dof in enumerate(C.rows):
        for j in np.flatnonzero(C.matrix[i]):
            w = float(C.matrix[i, j])
            h_point, link, offset = _G1_POINTS[dof.split(".")[0]]
            s = body.rest_state()
            a = _segment_tip(body, s, h_point)
            s[body.dof_index(dof)] += delta
            u_h = _segment_tip(body, s, h_point) - a

            def point(state, link=link, offset=offset):
                r.update(state)
                return r.frame_rotation(link) @ np.array(offset) + r.frame_position(link)

            q = im.standing.copy()
            b = point(q)
            q[r.dof_index(C.columns[j])] += w * delta
            u_r = point(q) - b
            cos = u_h @ u_r / (np.linalg.norm(u_h) * np.linalg.norm(u_r))
            assert cos > 0.5, (dof, C.columns[j], w, u_h, u_r)
            checked += 1
    assert checked == 26  # legs 12, waist 2, arms 12


def test_g1_map_covers_legs_waist_and_arms_and_no_head():
    body = get_body("humanoid")
    C, _ = load_map("humanoid-g1", body, load_imitator("g1").model)
    mapped = {c for c, e in zip(C.columns, C.eps) if e}
    for side in ("left", "right"):
        for j in ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll",
                  "shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "wrist_pitch",
                  "wrist_yaw"):
            assert f"{side}_{j}_joint" in mapped
    assert {"waist_roll_joint", "waist_pitch_joint"} <= mapped
    for row in ("head.theta", "head.phi"):
        assert not C.matrix[C.rows.index(row)].any()
    # the offset is a pose the G1 stands on: within its limits, both soles flat on the
    # ground (every contact corner of each foot within 1 mm of the lowest)
    g1 = load_imitator("g1").model
    assert g1.within_limits(C.offset)
    from bodymap.standing import foot_report, standing_base

    report = foot_report(g1, C.offset, standing_base(g1, C.offset), 1e-3)
    assert [f["contact"] for f in report.values()] == ["flat", "flat"]
    assert max(abs(f["height_m"]) for f in report.values()) < 1e-3


def test_go2_map_is_the_a1_map_on_the_go2_s_joints():
    body = get_body("humanoid")
    go2 = load_imitator("go2")
    C, _ = load_map("humanoid-go2", body, go2.model)
    A, _ = load_map("humanoid-a1", body, load_imitator("a1").model)
    for i, row in enumerate(A.rows):
        for j, col in enumerate(A.columns):
            name = col.replace("_upper_", "_thigh_").replace("_lower_", "_calf_")
            assert C.matrix[C.rows.index(row), C.columns.index(name)] == A.matrix[i, j], (row, col)
    assert np.allclose(C.offset, go2.standing)


@pytest.mark.parametrize("name", ["g1", "go2"])
def test_walk_targets_stay_within_the_limits(name, walk_states):
    im = load_imitator(name)
    C, _ = load_map(f"humanoid-{name}", get_body("humanoid"), im.model)
    t = C.target_state(walk_states)
    assert np.all(t >= im.lower) and np.all(t <= im.upper)


def test_map_files_name_the_robot():
    for name in ("g1", "go2"):
        C = Correspondence.load(load_map(f"humanoid-{name}")[1])
        assert C.imitator == name and NAMED_ROBOTS[name].default_map == C.name


# ------------------------------------------------------------------------- retargeting
def _lowest_foot_at_start(r, im) -> float:
    """Lowest bottom [m] of the feet's contact shapes and meshes at the run's first row."""
    import coal
    import pinocchio as pin

    base = r.base[0]  # xyz, then quaternion w, x, y, z
    im.model.update(r.joints[0], np.r_[base[:3], base[4:7], base[3]])
    lowest = float(_contact_points_world(im)[:, 2].min())
    # mesh feet (the Go2's): the lowest vertex, read here from the geometry model Pinocchio
    # builds (coal) rather than through bodymap
    model = pin.buildModelFromUrdf(str(im.urdf), pin.JointModelFreeFlyer())
    geom = pin.buildGeomFromUrdf(model, str(im.urdf), pin.COLLISION)
    q = pin.neutral(model)
    q[:7] = np.r_[base[:3], base[4:7], base[3]]
    for name, v in zip(im.model.joint_names, r.joints[0]):
        q[model.joints[model.getJointId(name)].idx_q] = v
    data, gdata = model.createData(), geom.createData()
    pin.updateGeometryPlacements(model, data, geom, gdata, q)
    for k, g in enumerate(geom.geometryObjects):
        link = model.frames[g.parentFrame].name
        if link in im.model.feet and isinstance(g.geometry, coal.BVHModelBase):
            M = gdata.oMg[k]
            lowest = min(lowest, float((np.asarray(g.geometry.vertices()) @ M.rotation[2]).min()
                                       + M.translation[2]))
    return lowest


@pytest.mark.parametrize("name", ["g1", "go2"])
def test_walk_onto_the_robot_in_the_kinematic_world(name):
    im = load_imitator(name)
    r = retarget(_walk(), name, options=RunOptions(controller="qp", balance=BalanceOptions(enabled=True)))
    s = r.summary["retarget"]
    assert s["finished_clip"]
    assert s["joint_limits"]["held"] and s["joint_limits"]["violations"] == 0
    assert np.all(r.joints >= im.lower - 1e-9) and np.all(r.joints <= im.upper + 1e-9)
    assert abs(_lowest_foot_at_start(r, im)) < 0.01
    assert not s["balance"]["fell"]
    assert s["tracking"]["rms_error_rad"] < 0.2


def test_go2_walks_the_clip_in_pybullet_with_qp_and_balance():
    opt = RunOptions(world="pybullet", controller="qp", balance=BalanceOptions(enabled=True))
    r = retarget(_walk(), "go2", options=opt)
    s = r.summary["retarget"]
    bal = s["balance"]
    assert s["finished_clip"]
    assert not bal["fell"] and bal["max_tilt_deg"] < 20.0
    assert s["joint_limits"]["held"]
    assert s["tracking"]["rms_error_rad"] < 0.2
