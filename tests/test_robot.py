"""bodymap.robot: URDF robots through Pinocchio, checked against PyBullet and yourdfpy."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pybullet as p
import pytest
import yourdfpy

from bodymap.errors import BodymapError, ConfigError, RobotLoadError, ShapeError, UnknownNameError
from bodymap.robot import DEFAULT_EFFORT_LIMIT, DEFAULT_VELOCITY_LIMIT, Robot, pybullet_data_path

FILES = ["a1/a1.urdf", "laikago/laikago_toes.urdf", "laikago/laikago.urdf",
         "franka_panda/panda.urdf", "kuka_iiwa/model.urdf"]

# A tree whose joints are declared out of tree order, with siblings whose names do not sort
# in file order, a continuous joint, a fixed joint and a prismatic joint with no limits given.
TREE_URDF = """<robot name="tree">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/>
  <joint name="z_bc" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 1 0"/>
    <origin xyz="0 0 -0.1"/><limit lower="-1" upper="1" effort="5" velocity="2"/></joint>
  <joint name="m_base_a" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/>
    <origin xyz="0.1 0 0"/><limit lower="-1" upper="1" effort="5" velocity="2"/></joint>
  <joint name="y_base_b" type="continuous"><parent link="base"/><child link="b"/><axis xyz="0 1 0"/>
    <origin xyz="-0.1 0 0"/></joint>
  <joint name="a_ad" type="fixed"><parent link="a"/><child link="d"/><origin xyz="0 0 -0.1"/></joint>
  <joint name="b_be" type="prismatic"><parent link="b"/><child link="e"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.1" effort="0" velocity="0"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def bullet():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


def bullet_joints(cid: int, path, fixed: bool = True) -> tuple[int, list[tuple]]:
    body = p.loadURDF(str(path), useFixedBase=fixed, physicsClientId=cid)
    info = [p.getJointInfo(body, j, physicsClientId=cid) for j in range(p.getNumJoints(body, physicsClientId=cid))]
    return body, info


@pytest.fixture(scope="module")
def a1() -> Robot:
    return Robot.from_urdf(pybullet_data_path("a1/a1.urdf"))


@pytest.fixture(scope="module")
def panda() -> Robot:
    return Robot.from_urdf(pybullet_data_path("franka_panda/panda.urdf"))


def random_states(robot: Robot, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    return rng.uniform(lo, hi, size=(n, robot.n_dofs))


# ---------------------------------------------------------------- loading, names, order
@pytest.mark.parametrize("rel", FILES)
def test_dof_order_is_pybullets(rel, bullet):
    robot = Robot.from_urdf(pybullet_data_path(rel))
    _, info = bullet_joints(bullet, robot.path)
    assert robot.joint_names == tuple(j[1].decode() for j in info if j[2] != p.JOINT_FIXED)
    assert robot.dof_names == robot.joint_names
    # the links too: the root, then PyBullet's link i at position i + 1
    assert robot.link_names[1:] == tuple(j[12].decode() for j in info)


def test_pinocchio_order_differs_for_a1_and_is_mapped(a1):
    model_order = [a1.model.names[i] for i in range(1, a1.model.njoints)]
    assert model_order[:3] == ["FL_hip_joint", "FL_upper_joint", "FL_lower_joint"]
    assert a1.dof_names[:3] == ("FR_hip_joint", "FR_upper_joint", "FR_lower_joint")
    s = np.arange(12) * 0.01
    q = a1.to_q(s)
    for k, name in enumerate(a1.joint_names):
        assert q[a1.model.joints[a1.model.getJointId(name)].idx_q] == pytest.approx(s[k])


def test_out_of_order_tree_matches_pybullet(tmp_path, bullet):
    path = tmp_path / "tree.urdf"
    path.write_text(TREE_URDF)
    robot = Robot.from_urdf(path)
    _, info = bullet_joints(bullet, path)
    assert robot.joint_names == tuple(j[1].decode() for j in info if j[2] != p.JOINT_FIXED)
    assert robot.joint_names == ("m_base_a", "y_base_b", "z_bc", "b_be")
    assert robot.link_names == ("base", "a", "d", "b", "c", "e")
    # continuous: no position limits; prismatic with 0 velocity / effort: the defaults
    assert robot.lower[1] == -np.inf and robot.upper[1] == np.inf
    assert robot.velocity_limit[1] == DEFAULT_VELOCITY_LIMIT  # continuous without <limit>
    assert robot.velocity_limit[3] == DEFAULT_VELOCITY_LIMIT and robot.effort_limit[3] == DEFAULT_EFFORT_LIMIT
    assert list(robot.defaulted_velocity) == [False, True, False, True]
    assert robot.velocity_limit[0] == 2.0 and robot.effort_limit[0] == 5.0


@pytest.mark.parametrize("rel", FILES)
def test_limits_equal_the_file(rel):
    robot = Robot.from_urdf(pybullet_data_path(rel))
    urdf = yourdfpy.URDF.load(str(robot.path), load_meshes=False, build_scene_graph=False,
                              load_collision_meshes=False, build_collision_scene_graph=False)
    for k, name in enumerate(robot.joint_names):
        joint = urdf.joint_map[name]
        assert joint.type == robot.joint_types[k]
        lim = joint.limit
        if joint.type == "continuous":
            assert robot.lower[k] == -np.inf and robot.upper[k] == np.inf
        else:
            assert robot.lower[k] == pytest.approx(lim.lower, abs=1e-12)
            assert robot.upper[k] == pytest.approx(lim.upper, abs=1e-12)
        vel = lim.velocity if lim is not None and lim.velocity else DEFAULT_VELOCITY_LIMIT
        eff = lim.effort if lim is not None and lim.effort else DEFAULT_EFFORT_LIMIT
        assert robot.velocity_limit[k] == pytest.approx(vel)
        assert robot.effort_limit[k] == pytest.approx(eff)


def test_dof_renaming(tmp_path):
    path = tmp_path / "tree.urdf"
    path.write_text(TREE_URDF)
    names = ["A.theta", "B.theta", "C.theta", "E.x"]
    robot = Robot.from_urdf(path, dof_names=names, name="t")
    assert robot.dof_names == tuple(names) and robot.name == "t"
    assert robot.joint_names[2] == "z_bc"
    assert robot.dof_index("C.theta") == 2 == robot.dof_index("z_bc")
    with pytest.raises(UnknownNameError, match="A.theta"):
        robot.dof_index("nope")
    with pytest.raises(ConfigError, match="4 movable joints"):
        Robot.from_urdf(path, dof_names=names[:3])


# ---------------------------------------------------------------- errors
def test_humanoid_is_rejected_with_pinocchios_reason():
    path = pybullet_data_path("humanoid/humanoid.urdf")
    with pytest.raises(RobotLoadError) as info:
        Robot.from_urdf(path)
    msg = str(info.value)
    assert str(path) in msg
    assert "spherical" in msg and "chest" in msg  # urdfdom: Joint [chest] has no known type [spherical]
    assert isinstance(info.value, BodymapError)


def test_missing_and_garbage_files(tmp_path):
    with pytest.raises(RobotLoadError, match="does not exist"):
        Robot.from_urdf(tmp_path / "nope.urdf")
    garbage = tmp_path / "garbage.urdf"
    garbage.write_bytes(b"\x00\x01 this is not <xml")
    with pytest.raises(RobotLoadError, match="garbage.urdf"):
        Robot.from_urdf(garbage)
    bad_limit = tmp_path / "bad.urdf"
    bad_limit.write_text(TREE_URDF.replace('effort="0" velocity="0"', 'effort="0"'))
    with pytest.raises(RobotLoadError, match="limit has no velocity") as info:
        Robot.from_urdf(bad_limit)
    assert "bad.urdf" in str(info.value)
    with pytest.raises(RobotLoadError, match="not in pybullet_data"):
        pybullet_data_path("no/such.urdf")


def test_shape_errors(a1):
    with pytest.raises(ShapeError, match=r"\(12,\)"):
        a1.update(np.zeros(11))
    with pytest.raises(ConfigError, match="fixed base"):
        a1.update(np.zeros(12), base=np.array([0, 0, 0, 0, 0, 0, 1.0]))


# ---------------------------------------------------------------- kinematics vs PyBullet
@pytest.mark.parametrize("rel", ["a1/a1.urdf", "franka_panda/panda.urdf"])
def test_link_positions_match_pybullet(rel, bullet):
    robot = Robot.from_urdf(pybullet_data_path(rel))
    body, info = bullet_joints(bullet, robot.path)
    moving = [j[0] for j in info if j[2] != p.JOINT_FIXED]
    for s in random_states(robot, 10):
        for jid, v in zip(moving, s):
            p.resetJointState(body, jid, v, physicsClientId=bullet)
        robot.update(s)
        ours = robot.link_positions()
        theirs = [p.getLinkState(body, k, computeForwardKinematics=True, physicsClientId=bullet)[4]
                  for k in range(len(info))]
        base = p.getBasePositionAndOrientation(body, physicsClientId=bullet)[0]
        local = p.getDynamicsInfo(body, -1, physicsClientId=bullet)[3]
        np.testing.assert_allclose(ours[1:], np.array(theirs), atol=1e-6)
        np.testing.assert_allclose(ours[0], np.array(base) - np.array(local), atol=1e-6)


def test_continuous_joints_round_trip():
    robot = Robot.from_urdf(pybullet_data_path("laikago/laikago_toes.urdf"), floating_base=True,
                            up=(0, 1, 0))
    assert robot.continuous.all() and robot.model.nq == 7 + 24
    s = np.linspace(-3.0, 3.0, 12)
    base = np.array([0.1, 0.2, 0.5, 0.0, 0.0, np.sin(0.2), np.cos(0.2)])
    q = robot.to_q(s, base)
    s2, base2 = robot.from_q(q)
    np.testing.assert_allclose(s2, s, atol=1e-12)
    np.testing.assert_allclose(base2, base, atol=1e-12)


# ---------------------------------------------------------------- Jacobians
def fd_check(robot: Robot, s: np.ndarray, base: np.ndarray | None, frame: str, eps: float = 1e-6) -> None:
    robot.update(s, base)
    Jc, J = robot.com_jacobian(), robot.frame_jacobian(frame)
    assert Jc.shape == (3, robot.nv) and J.shape == (6, robot.nv)
    q0 = robot.to_q(s, base)
    nb = robot.nv - robot.n_dofs
    for k in range(robot.nv):
        dv = np.zeros(robot.nv)
        dv[k] = eps
        if k >= nb:  # a DOF: column k is d/d state[k - nb]
            v_pin = np.zeros(robot.model.nv)
            v_pin[robot.idx_v[k - nb]] = eps
        else:  # a base velocity: Pinocchio's own free-flyer coordinate k
            v_pin = dv
        out = []
        for sign in (1.0, -1.0):
            st, bt = robot.from_q(pin.integrate(robot.model, q0, sign * v_pin))
            robot.update(st, bt)
            out.append((robot.com(), robot.frame_position(frame)))
        np.testing.assert_allclose((out[0][0] - out[1][0]) / (2 * eps), Jc[:, k], atol=1e-6)
        np.testing.assert_allclose((out[0][1] - out[1][1]) / (2 * eps), J[:3, k], atol=1e-6)


def test_jacobians_by_finite_differences_fixed_base(panda, a1):
    fd_check(panda, random_states(panda, 1, seed=3)[0], None, "panda_hand")
    fd_check(a1, random_states(a1, 1, seed=4)[0], None, "RL_toe")


def test_jacobians_by_finite_differences_floating_base():
    robot = Robot.from_urdf(pybullet_data_path("a1/a1.urdf"), floating_base=True)
    assert robot.nv == 18
    quat = np.array([0.1, -0.2, 0.3, 0.9])
    base = np.concatenate([[0.3, -0.1, 0.35], quat / np.linalg.norm(quat)])
    fd_check(robot, random_states(robot, 1, seed=5)[0], base, "FR_toe")


def test_com_of_a_fixed_base_includes_the_root_link(bullet):
    fixed = Robot.from_urdf(pybullet_data_path("a1/a1.urdf"))
    free = Robot.from_urdf(pybullet_data_path("a1/a1.urdf"), floating_base=True)
    s = random_states(fixed, 1, seed=7)[0]
    fixed.update(s)
    free.update(s)  # identity base: the same pose
    np.testing.assert_allclose(fixed.com(), free.com(), atol=1e-12)
    np.testing.assert_allclose(fixed.com_jacobian(), free.com_jacobian()[:, 6:], atol=1e-12)
    body, info = bullet_joints(bullet, fixed.path, fixed=False)  # a fixed PyBullet base reports mass 0
    masses = [p.getDynamicsInfo(body, k, physicsClientId=bullet)[0] for k in range(-1, len(info))]
    assert fixed.total_mass == pytest.approx(sum(masses))
    assert free.total_mass == pytest.approx(sum(masses))


def test_results_are_not_views_into_pinocchio_data(panda):
    panda.update(panda.neutral_state())
    x, Jc, c = panda.frame_position("panda_hand"), panda.com_jacobian(), panda.com()
    panda.update(panda.rest_state() + 0.3)
    assert not np.allclose(x, panda.frame_position("panda_hand"))
    assert not np.allclose(Jc, panda.com_jacobian())
    assert not np.allclose(c, panda.com())


# ---------------------------------------------------------------- absolute matrix
def test_absolute_matrix_a1(a1):
    # per leg (hip about x; thigh and calf about y, calf below thigh): calf = thigh + calf
    T = a1.absolute_matrix
    leg = np.array([[1, 0, 0], [0, 1, 0], [0, 1, 1]])
    np.testing.assert_array_equal(T, np.kron(np.eye(4), leg))
    s = np.array([0.1, 0.8, -1.5] * 4)
    np.testing.assert_allclose(a1.absolute_state(s)[:3], [0.1, 0.8, -0.7])


def test_absolute_matrix_panda(panda):
    # zero pose: the arm points straight up. Joints 1, 3, 5 turn about +z, 7 about -z;
    # 2 about +y, 4 and 6 about -y; the fingers are prismatic (their own value).
    expected = np.array([
        [1, 0, 0, 0, 0, 0, 0],
        [0, 1, 0, 0, 0, 0, 0],
        [1, 0, 1, 0, 0, 0, 0],
        [0, -1, 0, 1, 0, 0, 0],
        [1, 0, 1, 0, 1, 0, 0],
        [0, -1, 0, 1, 0, 1, 0],
        [-1, 0, -1, 0, -1, 0, 1],
    ])
    T = panda.absolute_matrix
    np.testing.assert_array_equal(T[:7, :7], expected)
    np.testing.assert_array_equal(T[7:], np.eye(9)[7:])
    np.testing.assert_array_equal(T[:, 7:], np.eye(9)[:, 7:])


def test_absolute_state_is_invariant_to_axis_sign(tmp_path):
    # the same two-joint chain written with the second axis flipped (and limits negated):
    # its relative angle flips sign, its absolute angle is the same rotation.
    def chain(axis2: str, lo: str, hi: str) -> str:
        return f"""<robot name="c"><link name="l0"/><link name="l1"/><link name="l2"/>
          <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/><axis xyz="0 1 0"/>
            <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
          <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="{axis2}"/>
            <origin xyz="0 0 0.3"/><limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/></joint>
        </robot>"""
    (tmp_path / "a.urdf").write_text(chain("0 1 0", "-1", "2"))
    (tmp_path / "b.urdf").write_text(chain("0 -1 0", "-2", "1"))
    a, b = Robot.from_urdf(tmp_path / "a.urdf"), Robot.from_urdf(tmp_path / "b.urdf")
    np.testing.assert_array_equal(a.absolute_matrix, [[1, 0], [1, 1]])
    np.testing.assert_array_equal(b.absolute_matrix, [[1, 0], [-1, 1]])
    sa, sb = np.array([0.4, 0.7]), np.array([0.4, -0.7])
    assert a.absolute_state(sa)[1] == pytest.approx(-b.absolute_state(sb)[1])


# ---------------------------------------------------------------- feet, limits helpers
def test_feet():
    a1f = Robot.from_urdf(pybullet_data_path("a1/a1.urdf"), floating_base=True)
    assert a1f.feet == ("FR_toe", "FL_toe", "RR_toe", "RL_toe")
    a1f.update(a1f.neutral_state())
    np.testing.assert_allclose(a1f.foot_positions()[:, 2], -0.4, atol=1e-9)
    # laikago's file is y-up (legs along -y, body along z): with z up only the rear toes
    # are "lowest"; told that y is up, the four toes are found.
    lz = Robot.from_urdf(pybullet_data_path("laikago/laikago_toes.urdf"), floating_base=True)
    assert lz.feet == ("toeRR", "toeRL")
    ly = Robot.from_urdf(pybullet_data_path("laikago/laikago_toes.urdf"), floating_base=True, up=(0, 1, 0))
    assert ly.feet == ("toeFR", "toeFL", "toeRR", "toeRL")
    lleg = Robot.from_urdf(pybullet_data_path("laikago/laikago.urdf"), floating_base=True, up=(0, 1, 0))
    assert lleg.feet == ("FR_lower_leg", "FL_lower_leg", "RR_lower_leg", "RL_lower_leg")
    chosen = Robot.from_urdf(pybullet_data_path("a1/a1.urdf"), feet=["FR_toe", "RL_toe"])
    assert chosen.feet == ("FR_toe", "RL_toe")
    assert Robot.from_urdf(pybullet_data_path("franka_panda/panda.urdf")).feet == ()
    with pytest.raises(UnknownNameError, match="FR_toe") as info:
        Robot.from_urdf(pybullet_data_path("a1/a1.urdf"), feet=["FR_foot"])
    assert "FR_foot" in str(info.value)


def test_clip_neutral_and_queries(a1):
    assert np.array_equal(a1.neutral_state(), np.zeros(12))
    assert not a1.within_limits(a1.neutral_state())  # a1's calves cannot be straight
    rest = a1.rest_state()
    assert a1.within_limits(rest) and rest[2] == pytest.approx(-0.916297857297)
    big = np.full(12, 10.0)
    np.testing.assert_allclose(a1.clip(big), a1.upper)
    a1.update(rest)
    assert a1.frame_position("FR_toe").shape == (3,)
    assert a1.frame_rotation("FR_toe").shape == (3, 3)
    assert a1.link_positions().shape == (len(a1.link_names), 3)
    with pytest.raises(UnknownNameError, match="trunk"):
        a1.frame_position("no_such_link")
        assert "FR_hip_joint" in a1.describe()
