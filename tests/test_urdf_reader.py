"""bodymap.urdf_reader: real URDFs read with yourdfpy, checked against Pinocchio's and
PyBullet's own parsers of the same files (and the standard library's XML parser)."""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pybullet as p
import pytest

from bodymap.errors import BodymapError, RobotLoadError
from bodymap.robot import pybullet_data_path
from bodymap.urdf_reader import limit_or_default, read_urdf, read_urdf_tree

ERD = Path(pin.__file__).parents[4] / "share" / "example-robot-data" / "robots"
PYBULLET = ["a1/a1.urdf", "laikago/laikago.urdf", "aliengo/aliengo.urdf",
            "mini_cheetah/mini_cheetah.urdf", "franka_panda/panda.urdf"]
ERD_FILES = ["g1_description/urdf/g1_29dof_rev_1_0.urdf", "go2_description/urdf/go2.urdf",
             "talos_data/robots/talos_reduced.urdf",
             "quadruped_description/urdf/quadruped.urdf"]  # revolute <limit>s without lower/upper
FILES = [pybullet_data_path(r) for r in PYBULLET] + [ERD / r for r in ERD_FILES]
IDS = PYBULLET + ERD_FILES


def _xml(path: Path) -> ET.Element:
    return ET.fromstring(path.read_bytes().replace(b"\x00", b""))


@pytest.fixture(scope="module")
def bullet():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


# ---------------------------------------------------------------- against Pinocchio
@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_joints_and_limits_equal_pinocchios(path):
    robot = read_urdf(path)
    root = _xml(path)
    # file order, as the standard library's parser sees it
    assert [j.name for j in robot.joints] == [e.get("name") for e in root.findall("joint")]
    assert [ln.name for ln in robot.links] == [e.get("name") for e in root.findall("link")]
    assert robot.name == root.get("name")
    model = pin.buildModelFromUrdf(str(path))
    movable = [j for j in robot.joints if j.type not in ("fixed",)]
    assert sorted(j.name for j in movable) == sorted(model.names[1:])
    for j in movable:
        pj = model.joints[model.getJointId(j.name)]
        if j.type == "continuous":
            assert pj.nq == 2 and (j.lower, j.upper) == (-math.inf, math.inf)
        else:
            assert pj.nq == 1
            assert j.lower == model.lowerPositionLimit[pj.idx_q]
            assert j.upper == model.upperPositionLimit[pj.idx_q]
        # velocity and effort: the file's; where it gives none, 0 here and inf or a huge value
        # in Pinocchio: both are then replaced by the default
        for mine, theirs, default in ((j.velocity, model.velocityLimit[pj.idx_v], 10.0),
                                      (j.effort, model.effortLimit[pj.idx_v], 100.0)):
            (a,), (bad,) = limit_or_default(np.array([mine]), default)
            (b,), _ = limit_or_default(np.array([theirs]), default)
            assert a == b and (bad or mine == theirs), j.name
    # masses: Pinocchio lumps the links welded by fixed joints into their parent body
    total = sum(ln.mass for ln in robot.links)
    assert total == pytest.approx(sum(model.inertias[i].mass for i in range(model.njoints)), rel=1e-12)


@pytest.mark.parametrize("path", FILES, ids=IDS)
def test_origins_compose_to_pinocchios_link_poses(path):
    """Every link's pose at the zero configuration, by composing the joints' origins along the
    reader's tree, equals Pinocchio's forward kinematics of its body frame."""
    robot = read_urdf(path)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    pose = {robot.tree.root: np.eye(4)}
    for j in robot.tree.joints:
        pose[j.child] = pose[j.parent] @ j.origin
    for name in robot.tree.links:
        fid = model.getFrameId(name, pin.FrameType.BODY)
        np.testing.assert_allclose(pose[name], data.oMf[fid].homogeneous, atol=1e-9, err_msg=name)


# ---------------------------------------------------------------- against PyBullet
@pytest.mark.parametrize("path", FILES[:5] + [pybullet_data_path("humanoid/humanoid.urdf")],
                         ids=PYBULLET + ["humanoid/humanoid.urdf"])
def test_tree_is_pybullets_link_order(bullet, path):
    body = p.loadURDF(str(path), useFixedBase=True, physicsClientId=bullet)
    info = [p.getJointInfo(body, k, physicsClientId=bullet)
            for k in range(p.getNumJoints(body, physicsClientId=bullet))]
    tree = read_urdf_tree(path)
    assert [j.name for j in tree.joints] == [i[1].decode() for i in info]
    assert list(tree.links[1:]) == [i[12].decode() for i in info]
    p.removeBody(body, physicsClientId=bullet)


def _pose(xyz, quat) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
    T[:3, 3] = xyz
    return T


_BULLET_KIND = {p.GEOM_SPHERE: "sphere", p.GEOM_BOX: "box", p.GEOM_CYLINDER: "cylinder",
                p.GEOM_CAPSULE: "capsule", p.GEOM_MESH: "mesh"}


@pytest.mark.parametrize("rel, links", [
    ("a1/a1.urdf", ["FR_toe", "trunk", "FR_lower", "FR_hip"]),
    ("humanoid/humanoid.urdf", ["chest", "right_hip", "right_ankle", "left_shoulder"]),
])
def test_collision_shapes_equal_pybullets(bullet, rel, links):
    path = pybullet_data_path(rel)
    robot = read_urdf(path)
    body = p.loadURDF(str(path), flags=p.URDF_USE_INERTIA_FROM_FILE | p.URDF_USE_IMPLICIT_CYLINDER,
                      physicsClientId=bullet)
    index = {p.getJointInfo(body, k, physicsClientId=bullet)[12].decode(): k
             for k in range(p.getNumJoints(body, physicsClientId=bullet))}
    for name in links:
        link = robot.link(name)
        shapes = p.getCollisionShapeData(body, index.get(name, -1), physicsClientId=bullet)
        assert len(shapes) == len(link.collisions) >= 1, name
        dyn = p.getDynamicsInfo(body, index.get(name, -1), physicsClientId=bullet)
        inertial = _pose(dyn[3], dyn[4])
        np.testing.assert_allclose(link.inertial_origin[:3, 3], dyn[3], atol=1e-9, err_msg=name)
        for mine, theirs in zip(link.collisions, shapes):
            assert mine.kind == _BULLET_KIND[theirs[2]], name
            dims = theirs[3]
            if mine.kind == "sphere":
                assert mine.size[0] == pytest.approx(dims[0])
            elif mine.kind == "box":
                np.testing.assert_allclose(mine.size, dims, rtol=1e-6)
            else:  # PyBullet: (length, radius)
                assert mine.size == pytest.approx((dims[1], dims[0]))
            # PyBullet gives the shape's pose in the link's inertial frame (principal axes)
            frame = inertial @ _pose(theirs[5], theirs[6])
            np.testing.assert_allclose(mine.xyz, frame[:3, 3], atol=1e-6, err_msg=name)
            if mine.kind in ("cylinder", "capsule"):  # symmetric about z
                np.testing.assert_allclose(mine.rotation[:, 2], frame[:3, 2], atol=1e-6,
                                           err_msg=name)
            else:
                np.testing.assert_allclose(mine.rotation, frame[:3, :3], atol=1e-6, err_msg=name)
        assert link.mass == pytest.approx(dyn[0])
        np.testing.assert_allclose(np.linalg.eigvalsh(link.inertia), sorted(dyn[2]), rtol=1e-5)
    p.removeBody(body, physicsClientId=bullet)


def test_pybullet_humanoid_extensions():
    """humanoid.urdf: a trailing NUL byte, PyBullet's spherical joints and capsules."""
    path = pybullet_data_path("humanoid/humanoid.urdf")
    assert path.read_bytes().endswith(b"\x00")
    robot = read_urdf(path)
    kinds = {j.name: j.type for j in robot.joints}
    assert kinds["chest"] == "spherical" and kinds["right_knee"] == "revolute"
    assert [e.get("type") for e in _xml(path).findall("joint")] == [j.type for j in robot.joints]
    hip = robot.link("right_hip").collisions[0]
    el = _xml(path).find("link[@name='right_hip']/collision/geometry/capsule")
    assert hip.kind == "capsule"
    assert hip.size == (float(el.get("radius")), float(el.get("length")))


# ---------------------------------------------------------------- cache
def test_parsed_once_per_file_version(tmp_path):
    src = pybullet_data_path("a1/a1.urdf")
    path = tmp_path / "a1.urdf"
    path.write_bytes(src.read_bytes())
    first = read_urdf(path)
    assert read_urdf(path) is first
    assert read_urdf(tmp_path / "." / "a1.urdf") is first  # keyed by the resolved path
    with pytest.raises(ValueError):
        first.joints[1].origin[0, 3] = 1.0  # shared: read-only
    path.write_bytes(src.read_bytes().replace(b'name="a1_description"', b'name="other"'))
    os.utime(path, ns=(1, 1))
    again = read_urdf(path)
    assert again is not first and again.name == "other"


# ---------------------------------------------------------------- defaults and errors
MINI = """<robot name="mini">
  <link name="base"><inertial><mass value="2"/><inertia ixx="1" iyy="2" izz="3"/></inertial>
    <collision><geometry/></collision>
    <collision><origin xyz="0 0 -0.1" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.05" length="0.2"/></geometry></collision></link>
  <link name="a"/><link name="b"/>
  <joint name="wheel" type="continuous"><parent link="base"/><child link="a"/>
    <limit lower="-1" upper="1" effort="5" velocity="2"/></joint>
  <joint name="knee" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
    <limit effort="3" velocity="4"/></joint>
</robot>
"""


def test_defaults_as_urdfdom_reads_them(tmp_path):
    path = tmp_path / "mini.urdf"
    path.write_text(MINI.replace('<robot name="mini">', "<robot>"))
    robot = read_urdf(path)
    assert robot.name == "mini"  # no name: the file's stem
    wheel, knee = robot.joints
    assert (wheel.lower, wheel.upper, wheel.effort, wheel.velocity) == (-math.inf, math.inf, 5, 2)
    assert (knee.lower, knee.upper) == (0.0, 0.0)  # a <limit> without them: 0
    np.testing.assert_array_equal(wheel.axis, [1, 0, 0])
    np.testing.assert_array_equal(wheel.origin, np.eye(4))
    base = robot.link("base")
    assert base.mass == 2 and np.array_equal(np.diag(base.inertia), [1, 2, 3])
    assert [s.kind for s in base.collisions] == ["cylinder"]  # the empty <geometry> dropped
    assert robot.link("a").mass == 0 and robot.link("a").collisions == ()


def test_errors_name_the_file_and_the_reason(tmp_path):
    with pytest.raises(RobotLoadError, match="cannot read URDF .*nope.urdf"):
        read_urdf(tmp_path / "nope.urdf")
    cases = {
        "garbage": (b"\x00\x01 this is not <xml", "garbage.urdf is not well-formed XML"),
        "truncated": (MINI[:-20].encode(), "not well-formed XML"),
        "html": (b"<html><body/></html>", r"root element is <html>, expected <robot>"),
        "parent": (MINI.replace('<parent link="a"/>', '<parent link="x"/>').encode(),
                   "joint 'knee' refers to unknown link 'x'"),
        "child": (MINI.replace('<child link="b"/>', "").encode(), "joint 'knee' lacks <parent>"),
        "roots": (MINI.replace('<child link="b"/>', '<child link="a"/>').encode(),
                  r"expected one root link, found \['base', 'b'\]"),
        "box": (MINI.replace('<cylinder radius="0.05" length="0.2"/>', '<box size="1 2"/>').encode(),
                "link 'base' has a box of size"),
        "shape": (MINI.replace("cylinder", "cone").encode(), "yourdfpy cannot read it.*cone"),
        "nolinkname": (MINI.replace('<link name="b"/>', "<link/>").encode(), "link number 3 has no name"),
    }
    for name, (text, reason) in cases.items():
        path = tmp_path / f"{name}.urdf"
        path.write_bytes(text)
        with pytest.raises(RobotLoadError, match=reason) as info:
            read_urdf(path)
        assert f"{name}.urdf" in str(info.value), name
        assert isinstance(info.value, BodymapError)
    path = tmp_path / "mini.urdf"
    path.write_text(MINI)
    with pytest.raises(RobotLoadError, match=r"mini.urdf has no link 'foot'"):
        read_urdf(path).link("foot")
