"""bodymap.quality: the figures of hand-made motions with known answers, on real URDFs (the
a1 from pybullet_data, the G1 from example-robot-data), checked against values computed
another way (Pinocchio frame by frame, PyBullet's AABBs, closed formulas)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bodymap.errors import ConfigError, ShapeError, UnknownNameError
from bodymap.quality import MotionKinematics, QualityOptions, SourceContacts, motion_quality
from bodymap.quality.figures import rotation_increments
from bodymap.robots import load_imitator
from bodymap.standing import standing_base


@pytest.fixture(scope="module")
def a1():
    im = load_imitator("a1")
    return im, standing_base(im.model, im.standing)


@pytest.fixture(scope="module")
def g1():
    im = load_imitator("g1", free_base=True)
    return im, standing_base(im.model, im.standing)


def _still(im, base, T, dz=0.0):
    root = np.tile(base, (T, 1))
    root[:, 2] += dz
    return root, np.tile(im.standing, (T, 1))


def _all_in_contact(im, T):
    return SourceContacts(("LK", "RK"), np.ones((T, 2), dtype=bool),
                          {f: ("LK" if k % 2 else "RK") for k, f in enumerate(im.model.feet)})


@pytest.mark.parametrize("name", ["a1", "g1", "panda"])
def test_batched_kinematics_equals_pinocchio_frame_by_frame(name):
    im = load_imitator(name, free_base=name != "panda")
    r = im.model
    rng = np.random.default_rng(3)
    T = 7
    lo = np.where(np.isfinite(r.lower), r.lower, -3.0)
    hi = np.where(np.isfinite(r.upper), r.upper, 3.0)
    S = rng.uniform(lo, hi, (T, r.n_dofs))
    root = np.column_stack([rng.normal(size=(T, 3)), rng.normal(size=(T, 4))]) \
        if r.floating_base else None
    K = MotionKinematics(r)
    assert K.vectorised
    mp = K.poses(root, S)
    poses, com = mp.links, mp.com
    for t in range(T):
        r.update(S[t], None if root is None else root[t])
        np.testing.assert_allclose(poses.position[t], r.link_positions(), atol=1e-12)
        np.testing.assert_allclose(com[t], r.com(), atol=1e-12)
        for k, ln in enumerate(r.link_names):
            np.testing.assert_allclose(poses.rotation[t, k], r.frame_rotation(ln), atol=1e-12)
        for j in range(r.model.njoints):
            np.testing.assert_allclose(mp.joint_rotation[t, j], r.data.oMi[j].rotation,
                                       atol=1e-12)
            np.testing.assert_allclose(mp.joint_position[t, j], r.data.oMi[j].translation,
                                       atol=1e-12)


@pytest.mark.parametrize("robot", ["a1", "g1"])
def test_constant_speed_with_feet_in_contact_skates_at_that_speed(robot, request):
    im, base = request.getfixturevalue(robot)
    T, dt, v = 20, 0.02, np.array([0.3, -0.4, 0.0])  # 0.5 m/s
    root, S = _still(im, base, T)
    root[:, :3] += np.arange(T)[:, None] * dt * v
    q = motion_quality(im.model, root, S, dt, contacts=_all_in_contact(im, T))
    assert q.skating.contact == "source labels"
    assert q.skating.median_mps == pytest.approx(0.5, abs=1e-9)
    assert q.skating.max_mps == pytest.approx(0.5, abs=1e-9)
    assert q.skating.steps_in_contact == (T - 1) * len(im.model.feet)
    assert q.steps.root_path_m == pytest.approx(0.5 * dt * (T - 1), abs=1e-9)
    assert q.steps.root_displacement_m == pytest.approx(0.5 * dt * (T - 1), abs=1e-9)
    assert q.floating.frames_share == 0.0 and q.penetration.max_depth_m < 1e-9
    # standing still: no skating
    root, S = _still(im, base, T)
    assert motion_quality(im.model, root, S, dt).skating.max_mps == pytest.approx(0, abs=1e-12)


def test_without_labels_contact_is_near_the_ground_and_slow(a1):
    im, base = a1
    T, dt = 10, 0.02
    root, S = _still(im, base, T)
    root[:, 0] += np.arange(T) * dt * 0.5  # 0.5 m/s: slower than contact_speed
    q = motion_quality(im.model, root, S, dt)
    assert q.skating.contact == "geometry"
    assert q.skating.median_mps == pytest.approx(0.5, abs=1e-9)
    q = motion_quality(im.model, root, S, dt, options=QualityOptions(contact_speed=0.4))
    assert q.skating.steps_in_contact == 0 and q.skating.median_mps is None


def _pybullet_lowest(im, root, state):
    """Lowest AABB corner [m] of any link of the robot in PyBullet at one pose."""
    p, cid, body, links = _pybullet(im, root, state)
    try:
        return min(p.getAABB(body, k, physicsClientId=cid)[0][2] for k in links.values())
    finally:
        p.disconnect(cid)


@pytest.mark.parametrize("robot", ["a1", "g1"])
def test_lowered_by_3_cm_penetrates_3_cm_as_pybullet_sees_it(robot, request):
    im, base = request.getfixturevalue(robot)
    root, S = _still(im, base, 4, dz=-0.03)
    q = motion_quality(im.model, root, S, 0.02)
    depth = -_pybullet_lowest(im, root[0], S[0])
    assert depth == pytest.approx(0.03, abs=2e-3)  # PyBullet's own margin on shapes
    assert q.penetration.max_depth_m == pytest.approx(depth, abs=2e-3)
    assert q.penetration.max_depth_m == pytest.approx(0.03, abs=1e-9)  # spheres: exact
    assert q.penetration.frames_share == 1.0
    assert q.penetration.lowest_link in im.model.feet
    # 4 mm down: below the ground, not below the 5 mm that counts a frame
    root, S = _still(im, base, 4, dz=-0.004)
    q = motion_quality(im.model, root, S, 0.02)
    assert q.penetration.max_depth_m == pytest.approx(0.004, abs=1e-9)
    assert q.penetration.frames_share == 0.0


@pytest.mark.parametrize("robot", ["a1", "g1"])
def test_raised_by_5_cm_floats_in_every_frame(robot, request):
    im, base = request.getfixturevalue(robot)
    T = 6
    root, S = _still(im, base, T, dz=0.05)
    q = motion_quality(im.model, root, S, 0.02)
    assert q.floating.frames_share == 1.0 and q.floating.frames == T
    ground = motion_quality(im.model, *_still(im, base, T), 0.02).series.foot_bottom
    assert ground.min() == pytest.approx(0.0, abs=1e-12)  # the lowest foot stands on z = 0
    np.testing.assert_allclose(q.series.foot_bottom - ground, 0.05, atol=1e-12)
    # with labels: only the frames where the source has a foot down count
    labels = np.zeros((T, 2), dtype=bool)
    labels[:3, 0] = True
    c = SourceContacts(("LK", "RK"), labels, {f: "LK" for f in im.model.feet})
    q = motion_quality(im.model, root, S, 0.02, contacts=c)
    assert q.floating.frames_share == pytest.approx(0.5)
    # on the ground: no floating
    root, S = _still(im, base, T)
    assert motion_quality(im.model, root, S, 0.02).floating.frames_share == 0.0


def test_a_joint_past_its_limit_by_a_tenth_of_a_radian(g1):
    im, base = g1
    r = im.model
    T = 10
    root, S = _still(im, base, T)
    k = r.dof_index("left_knee_joint")
    S[5:, k] = r.upper[k] + 0.1
    q = motion_quality(r, root, S, 0.02)
    assert q.joint_limits.max_excess == pytest.approx(0.1, abs=1e-12)
    assert q.joint_limits.worst_joint == "left_knee_joint"
    assert q.joint_limits.frames_share == pytest.approx(0.5)
    bounded = np.isfinite(r.lower) & np.isfinite(r.upper)
    # saturation: that joint in 5 frames, plus any joint of the standing pose at a limit
    w = 0.01 * (r.upper - r.lower)
    at = ((im.standing <= r.lower + w) | (im.standing >= r.upper - w))[bounded]
    want = (5 + 10 * at.sum() - (5 if at[np.flatnonzero(bounded).tolist().index(k)] else 0)) \
        / (10 * bounded.sum())
    assert q.joint_limits.saturation_share == pytest.approx(want)


def test_jitter_of_a_sine_is_the_closed_form(a1):
    im, base = a1
    r = im.model
    T, dt, A, w = 60, 0.01, 0.2, 2 * math.pi * 1.5
    root, S = _still(im, base, T)
    t = np.arange(T) * dt
    k = r.dof_index("FR_hip_joint")
    S[:, k] = A * np.sin(w * t)
    q = motion_quality(r, root, S, dt)
    # second difference of A sin(w t): -4 sin^2(w dt / 2) A sin(w t), frames 1..T-2
    want = 4 * math.sin(w * dt / 2) ** 2 * np.abs(A * np.sin(w * t[1:-1])).mean() / r.n_dofs
    assert q.jitter.joints_rad == pytest.approx(want, rel=1e-9)
    assert q.jitter.root_position_m == pytest.approx(0.0, abs=1e-12)
    assert q.jitter.root_rotation_rad == pytest.approx(0.0, abs=1e-12)


def test_root_rotation_jitter_of_a_constant_and_a_changing_turn():
    def yaw(a):
        return np.column_stack([np.zeros((len(a), 2)), np.sin(a / 2), np.cos(a / 2)])

    a = np.arange(10) * 0.1
    np.testing.assert_allclose(rotation_increments(yaw(a)), [[0, 0, 0.1]] * 9, atol=1e-12)
    from bodymap.quality.figures import jitter

    j, _ = jitter(np.zeros((10, 1)), np.column_stack([np.zeros((10, 3)), yaw(a ** 2)]))
    # turn per step (2k+1) 0.01: its change 0.02 per step
    assert j.root_rotation_rad == pytest.approx(0.02, abs=1e-12)


def test_com_margin_of_the_a1_standing_is_its_distance_to_the_toes_rectangle(a1):
    im, base = a1
    r = im.model
    root, S = _still(im, base, 2)
    q = motion_quality(r, root, S, 0.02)
    r.update(im.standing, base)
    toes = np.array([r.frame_position(f)[:2] for f in r.feet])
    c = r.com()[:2]
    # the toes stand on a rectangle (the standing pose is symmetric): distance to its edges
    xmin, xmax = toes[:, 0].min(), toes[:, 0].max()
    ymin, ymax = toes[:, 1].min(), toes[:, 1].max()
    want = min(c[0] - xmin, xmax - c[0], c[1] - ymin, ymax - c[1])
    assert q.com_margin.min_m == pytest.approx(want, abs=1e-9)
    assert q.com_margin.median_m == pytest.approx(want, abs=1e-9)
    assert q.com_margin.frames_without_support == 0


def test_lift_offs_count_each_step_once(a1):
    im, base = a1
    r = im.model
    T = 40
    root, S = _still(im, base, T)
    k = r.dof_index("FR_upper_joint")
    lifted = np.zeros(T, dtype=bool)
    lifted[5:10] = lifted[20:30] = True
    S[lifted, k] -= 0.6  # the thigh swings forward: the toe rises several cm
    q = motion_quality(r, root, S, 0.02)
    assert q.series.foot_bottom[lifted, r.feet.index("FR_toe")].min() > 0.02
    assert q.steps.lift_offs == {"FR_toe": 2, "FL_toe": 0, "RR_toe": 0, "RL_toe": 0}
    labels = np.zeros((T, 2), dtype=bool)
    labels[:, 0] = ~lifted
    labels[:, 1] = True
    c = SourceContacts(("RK", "LK"), labels, {"FR_toe": "RK"})
    q = motion_quality(r, root, S, 0.02, contacts=c)
    assert q.steps.source_lift_offs == {"RK": 2, "LK": 0}
    assert any("without a source label" in n for n in q.notes)


def test_effect_error_is_the_mean_distance_to_the_targets(a1):
    from bodymap.quality import EffectData

    im, base = a1
    root, S = _still(im, base, 3)
    r = im.model
    r.update(im.standing, base)
    toe = r.frame_position("FR_toe")
    target = np.tile(toe + [0.03, 0.04, 0.0], (3, 1, 1))
    q = motion_quality(r, root, S, 0.02,
                       effects=EffectData(("RK->FR_toe",), target))
    assert q.effect_error.mean_m == pytest.approx(0.05, abs=1e-12)
    assert q.effect_error.per_pair == {"RK->FR_toe": pytest.approx(0.05, abs=1e-12)}


def test_bad_inputs_are_refused_with_what_was_expected(a1):
    im, base = a1
    root, S = _still(im, base, 3)
    with pytest.raises(ShapeError, match="expected"):
        motion_quality(im.model, root[:2], S, 0.02)
    with pytest.raises(ConfigError, match="frame step"):
        motion_quality(im.model, root, S, 0.0)
    with pytest.raises(UnknownNameError):
        motion_quality(im.model, root, S, 0.02, joint_names=["nope", *im.joint_names[1:]])
    with pytest.raises(ConfigError, match="not finite"):
        bad = root.copy()
        bad[1, 2] = np.nan
        motion_quality(im.model, bad, S, 0.02)
    # the columns in another order mean the same motion
    perm = np.random.default_rng(0).permutation(len(im.joint_names))
    q1 = motion_quality(im.model, root, S, 0.02)
    q2 = motion_quality(im.model, root, S[:, perm], 0.02,
                        joint_names=[im.joint_names[i] for i in perm])
    assert q1.to_dict() == q2.to_dict()


def _pybullet(im, root, state):
    """A PyBullet DIRECT client with the robot at one pose: ``(p, client, body, links)``,
    links by name (-1: the root)."""
    import pybullet as p

    from bodymap.native_output import quiet_native_output

    with quiet_native_output():
        cid = p.connect(p.DIRECT)
        p.setAdditionalSearchPath(str(im.urdf.parent), physicsClientId=cid)
        body = p.loadURDF(str(im.urdf), root[:3], root[3:], physicsClientId=cid)
    # PyBullet places a base by its inertial frame: the link frame at ``root`` puts it here
    local = p.getDynamicsInfo(body, -1, physicsClientId=cid)[3:5]
    pos, orn = p.multiplyTransforms(root[:3], root[3:], *local)
    p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=cid)
    links = {p.getBodyInfo(body, physicsClientId=cid)[0].decode(): -1}
    for j in range(p.getNumJoints(body, physicsClientId=cid)):
        info = p.getJointInfo(body, j, physicsClientId=cid)
        links[info[12].decode()] = j
        if info[2] != p.JOINT_FIXED:
            p.resetJointState(body, j, state[im.model.dof_index(info[1].decode())],
                              physicsClientId=cid)
    return p, cid, body, links


def test_the_g1_with_its_arms_through_its_torso_self_collides_in_every_frame(g1):
    im, base = g1
    r = im.model
    s = r.state({"left_shoulder_roll_joint": -1.2, "right_shoulder_roll_joint": 1.2},
                base=im.standing)
    T = 5
    q = motion_quality(r, np.tile(base, (T, 1)), np.tile(s, (T, 1)), 0.02,
                       standing=im.standing)
    sc = q.self_collision
    assert sc.frames_share == 1.0 and sc.frames == T
    assert sc.candidate_pairs > 100
    a, b = sc.worst_pair
    assert "torso_link" in (a, b) and any("shoulder" in n for n in (a, b))
    # PyBullet sees that pair interpenetrate too
    p, cid, body, links = _pybullet(im, base, s)
    try:
        pts = p.getClosestPoints(body, body, 0.0, links[a], links[b], physicsClientId=cid)
        assert pts and min(c[8] for c in pts) < -0.01
    finally:
        p.disconnect(cid)
    # standing: none
    q = motion_quality(r, np.tile(base, (T, 1)), np.tile(im.standing, (T, 1)), 0.02,
                       standing=im.standing)
    assert q.self_collision.frames == 0 and q.self_collision.max_depth_m < 1e-3
    np.testing.assert_array_equal(q.series.collision_depth < 1e-3, True)


def test_a_lying_g1_reaches_lowest_where_pybullet_finds_its_meshes(g1):
    import pybullet_data

    im, base = g1
    r = im.model
    root = base.copy()
    root[3:] = [0.0, math.sin(math.pi / 4), 0.0, math.cos(math.pi / 4)]  # on its face
    root[2] = 0.1
    pose = r.rest_state()  # arms down, legs straight: a hand's shell reaches lowest
    q = motion_quality(r, root[None], pose[None], 0.02, standing=im.standing)
    p, cid, body, links = _pybullet(im, root, pose)
    try:
        plane = p.loadURDF(str(Path(pybullet_data.getDataPath()) / "plane.urdf"),
                           physicsClientId=cid)
        # each link's signed distance to the ground plane (PyBullet: hulls of the meshes)
        ground = {}
        for c in p.getClosestPoints(body, plane, 1.0, physicsClientId=cid):
            ground[c[3]] = min(ground.get(c[3], math.inf), c[8])
    finally:
        p.disconnect(cid)
    name = {k: n for n, k in links.items()}
    lowest = min(ground, key=ground.get)
    assert name[lowest] not in r.feet  # a mesh link
    assert q.series.lowest[0] < -0.02
    # PyBullet keeps a 1 mm collision margin around a convex mesh
    assert q.series.lowest[0] == pytest.approx(ground[lowest], abs=1.5e-3)
    assert q.penetration.max_depth_m == pytest.approx(-q.series.lowest[0])
