"""Body -> URDF export, checked with the real loaders (yourdfpy, Pinocchio, PyBullet)."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pybullet as p
import pytest
import yourdfpy

from bodymap.bodies import BUILTIN_BODIES, get_body
from bodymap.body import Body, Segment
from bodymap.errors import BodyError
from bodymap.urdf import (
    EFFORT_FLOOR,
    GRAVITY,
    SAFETY_FACTOR,
    VELOCITY_RANGE,
    export_urdf,
    joint_limits,
    rpy_from_matrix,
    urdf_joint_name,
    urdf_joint_names,
)

ROOT = Path(__file__).resolve().parents[1]
URDF_DIR = ROOT / "urdf"
FK_TOL = 1e-6  # [m]
FULL = (-math.pi, math.pi)
HALF = (-math.pi / 2, math.pi / 2)


# ---------------------------------------------------------------------------- bodies
def custom_chain() -> Body:
    """A user-defined body: every kind of segment the exporter knows.

    a: both angles free; b: theta only (phi fixed at 0.4 rad: a tilted joint axis);
    c: phi only (theta fixed at 0.3 rad); d: fully fixed; e: both free again.
    """
    return Body("custom", [
        Segment("base", 0.0, None),
        Segment("a", 0.4, "base", FULL, HALF, 0.05),
        Segment("b", 0.3, "a", (-1.0, 1.5), (0.4, 0.4), 0.04),
        Segment("c", 0.25, "b", (0.3, 0.3), (-1.2, 0.8), 0.03),
        Segment.fixed("d", 0.1, "c", 0.2, -0.5, 0.03),
        Segment("e", 0.15, "d", (-0.5, 0.5), (-0.5, 0.5), 0.02),
    ], mass=3.0)


def plain_chain() -> Body:
    """No fixed segments: the paper's FK equals the rigid chain's whenever ancestors' phi = 0."""
    return Body("plain", [
        Segment("root", 0.0, None),
        Segment("a", 1.0, "root", FULL, HALF),
        Segment("b", 0.8, "a", FULL, HALF),
        Segment("c", 0.5, "b", FULL, HALF),
    ], mass=2.0)


def unsorted_siblings() -> Body:
    """Siblings whose joint names sort against body order (Pinocchio sorts by joint name)."""
    return Body("unsorted", [
        Segment("trunk", 0.0, None),
        Segment("tail", 0.2, "trunk", FULL, HALF, 0.01),
        Segment("neck", 0.2, "trunk", FULL, HALF, 0.02),
        Segment.fixed("Arm0", 0.1, "trunk", 1.0, 0.0, 0.02),  # fixed, with DOFs beyond
        Segment("Arm", 0.3, "Arm0", FULL, (0.0, 0.0), 0.02),
        Segment.fixed("Zero", 0.0, "trunk", 0.0, 0.0),         # fixed leaf: order irrelevant
    ], mass=1.0)


def not_depth_first() -> Body:
    """Segments listed breadth first: the URDF's joint order is depth first instead."""
    return Body("bfs", [
        Segment("root", 0.0, None),
        Segment("a", 0.5, "root", FULL, HALF),
        Segment("b", 0.5, "root", (0.5, 0.5), HALF),
        Segment("c", 0.5, "a", FULL, HALF),
    ], mass=1.0)


CUSTOM = {"custom": custom_chain, "plain": plain_chain, "unsorted": unsorted_siblings}


@pytest.fixture(scope="module")
def custom_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("urdf")
    out = {}
    for name, make in CUSTOM.items():
        out[name] = d / f"{name}.urdf"
        export_urdf(make(), out[name])
    return out


ALL = [*BUILTIN_BODIES, *CUSTOM]


@pytest.fixture(scope="module")
def case(custom_files: dict[str, Path]):
    """``case(name) -> (body, urdf path)``: committed files for built-ins, fresh for the rest."""
    def get(name: str) -> tuple[Body, Path]:
        if name in BUILTIN_BODIES:
            return get_body(name), URDF_DIR / f"{name}.urdf"
        return CUSTOM[name](), custom_files[name]
    return get


@pytest.fixture(scope="module")
def bullet():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


def random_states(body: Body, n: int, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(body.lower, body.upper, size=(n, body.n_dofs))


# ---------------------------------------------------------------------------- loaders
class Pin:
    """Segment tips from Pinocchio: link frame origin + R @ [l, 0, 0]."""

    def __init__(self, body: Body, path: Path) -> None:
        self.body = body
        self.model = pin.buildModelFromUrdf(str(path))
        self.data = self.model.createData()
        self.names = [n for n in list(self.model.names)[1:]]
        self.frames = [self.model.getFrameId(s.name, pin.BODY) for s in body.segments]

    def tips(self, state: np.ndarray) -> np.ndarray:
        q = np.zeros(self.model.nq)
        for k, dof in enumerate(self.body.dof_names):
            jid = self.model.getJointId(urdf_joint_name(dof))
            q[self.model.joints[jid].idx_q] = state[k]
        pin.framesForwardKinematics(self.model, self.data, q)
        out = []
        for s, fid in zip(self.body.segments, self.frames):
            M = self.data.oMf[fid]
            out.append(M.translation + M.rotation @ np.array([s.length, 0.0, 0.0]))
        return np.array(out)


class Bullet:
    """Segment tips from PyBullet's URDF link frames (worldLinkFramePosition/Orientation)."""

    def __init__(self, body: Body, path: Path, cid: int) -> None:
        self.body, self.cid = body, cid
        self.uid = p.loadURDF(str(path), useFixedBase=True, physicsClientId=cid)
        self.link = {}
        self.joint = {}
        self.names = []
        for j in range(p.getNumJoints(self.uid, physicsClientId=cid)):
            info = p.getJointInfo(self.uid, j, physicsClientId=cid)
            self.link[info[12].decode()] = j
            if info[2] != p.JOINT_FIXED:
                self.names.append(info[1].decode())
                self.joint[info[1].decode()] = j

    def tips(self, state: np.ndarray) -> np.ndarray:
        for k, dof in enumerate(self.body.dof_names):
            p.resetJointState(self.uid, self.joint[urdf_joint_name(dof)], state[k],
                              physicsClientId=self.cid)
        out = []
        for s in self.body.segments:
            if s.parent is None:
                pos, quat = p.getBasePositionAndOrientation(self.uid, physicsClientId=self.cid)
            else:
                ls = p.getLinkState(self.uid, self.link[s.name], computeForwardKinematics=True,
                                    physicsClientId=self.cid)
                pos, quat = ls[4], ls[5]
            R = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
            out.append(np.array(pos) + R @ np.array([s.length, 0.0, 0.0]))
        return np.array(out)

    def link_masses(self) -> dict[str, float]:
        """Masses [kg] of the non-root links (a fixed base reports mass 0 in PyBullet)."""
        return {n: p.getDynamicsInfo(self.uid, j, physicsClientId=self.cid)[0]
                for n, j in self.link.items()}


# ---------------------------------------------------------------------------- files
@pytest.mark.parametrize("name", list(BUILTIN_BODIES))
def test_committed_urdf_is_current(name: str) -> None:
    committed = URDF_DIR / f"{name}.urdf"
    assert committed.is_file(), f"{committed} missing: run tools/generate_urdfs.py"
    assert export_urdf(get_body(name)) == committed.read_text(), (
        f"{committed} differs from export_urdf(); run tools/generate_urdfs.py")


def test_generator_check_mode(tmp_path: Path) -> None:
    tool = [sys.executable, str(ROOT / "tools" / "generate_urdfs.py"), "--out", str(tmp_path)]
    assert subprocess.run(tool, check=False, capture_output=True).returncode == 0
    assert subprocess.run([*tool, "--check"], check=False, capture_output=True).returncode == 0
    (tmp_path / "v.urdf").write_text("stale")
    r = subprocess.run([*tool, "--check"], check=False, capture_output=True, text=True)
    assert r.returncode == 1 and "v.urdf" in r.stderr and "humanoid" not in r.stderr


def test_export_writes_file_and_is_deterministic(tmp_path: Path) -> None:
    b = custom_chain()
    text = export_urdf(b, tmp_path / "c.urdf")
    assert (tmp_path / "c.urdf").read_text() == text == export_urdf(custom_chain())
    assert list(tmp_path.iterdir()) == [tmp_path / "c.urdf"]  # no temporary left behind


def test_joint_name() -> None:
    assert urdf_joint_name("LS.theta") == "LS_theta"
    assert urdf_joint_name("FL1.phi") == "FL1_phi"
    with pytest.raises(BodyError):
        urdf_joint_name("LS_theta")


# ---------------------------------------------------------------------------- loading
@pytest.mark.parametrize("name", ALL)
def test_loads_and_joint_order(name: str, case, bullet) -> None:
    body, path = case(name)
    expected = [urdf_joint_name(d) for d in body.dof_names]
    assert list(urdf_joint_names(body)) == expected

    robot = yourdfpy.URDF.load(str(path), build_scene_graph=True, load_meshes=False)
    assert robot.validate()
    assert list(robot.actuated_joint_names) == expected
    assert Pin(body, path).names == expected
    assert Bullet(body, path, bullet).names == expected


def test_unsorted_siblings_get_a_mount() -> None:
    text = export_urdf(unsorted_siblings())
    assert '<link name="neck_mount">' in text  # "neck_theta" sorts before "tail_theta"
    assert '<link name="tail_mount">' not in text


def test_breadth_first_body_is_exported_depth_first(tmp_path: Path, bullet) -> None:
    body = not_depth_first()
    path = tmp_path / "bfs.urdf"
    export_urdf(body, path)
    order = ["a_theta", "a_phi", "c_theta", "c_phi", "b_phi"]
    assert list(urdf_joint_names(body)) == order
    assert Pin(body, path).names == order
    assert Bullet(body, path, bullet).names == order
    lim = joint_limits(body)
    assert lim.names == tuple(urdf_joint_name(d) for d in body.dof_names)


# ---------------------------------------------------------------------------- kinematics
@pytest.mark.parametrize("name", ALL)
def test_fk_agrees_with_rigid_chain(name: str, case, bullet) -> None:
    body, path = case(name)
    pm, bm = Pin(body, path), Bullet(body, path, bullet)
    states = np.vstack([body.rest_state(), body.lower, body.upper, random_states(body, 20)])
    worst = 0.0
    for s in states:
        ref = body.fk_rigid(s).tip
        worst = max(worst, np.abs(pm.tips(s) - ref).max(), np.abs(bm.tips(s) - ref).max())
    assert worst < FK_TOL, f"{name}: max tip disagreement {worst:.3g} m"


@pytest.mark.parametrize("name", [*BUILTIN_BODIES, "plain"])
def test_fk_agrees_with_paper_at_rest(name: str, case) -> None:
    body, path = case(name)
    rest = body.rest_state()
    assert np.abs(Pin(body, path).tips(rest) - body.fk_paper(rest).tip).max() < FK_TOL


def test_fk_agrees_with_paper_when_ancestors_are_level(case) -> None:
    # Plain chain: every segment whose ancestors have phi = 0 (here: all phi but c's are 0).
    body, path = case("plain")
    pm = Pin(body, path)
    phis = [body.dof_index(f"{s}.phi") for s in ("a", "b")]
    for s in random_states(body, 20):
        s[phis] = 0.0
        assert np.abs(pm.tips(s) - body.fk_paper(s).tip).max() < FK_TOL
    # "V": the mounts tilt the arms 40 degrees down, so the two FKs agree only while the arm
    # stays in its vertical plane (theta = 0); a non-zero theta makes them differ.
    body, path = case("v")
    pm = Pin(body, path)
    thetas = [body.dof_index(d) for d in ("LA.theta", "RA.theta")]
    for s in random_states(body, 20):
        assert np.abs(body.fk_paper(s).tip - body.fk_rigid(s).tip).max() > 1e-3
        s[thetas] = 0.0
        assert np.abs(pm.tips(s) - body.fk_paper(s).tip).max() < FK_TOL


def test_rpy_round_trip() -> None:
    rng = np.random.default_rng(3)
    from bodymap.body import rot_y, rot_z

    def rx(a: float) -> np.ndarray:
        c, s = math.cos(a), math.sin(a)
        return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])
    for r, pt, y in [*rng.uniform(-3, 3, size=(20, 3)), (0.3, math.pi / 2, 1.0),
                     (0.3, -math.pi / 2, -2.0)]:
        R = rot_z(y) @ rot_y(pt) @ rx(r)
        r2, p2, y2 = rpy_from_matrix(R)
        assert np.allclose(rot_z(y2) @ rot_y(p2) @ rx(r2), R, atol=1e-12)


# ---------------------------------------------------------------------------- mass, limits
@pytest.mark.parametrize("name", ALL)
def test_inertia_valid_and_mass_total(name: str, case, bullet) -> None:
    body, path = case(name)
    robot = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    total, masses = 0.0, {}
    for link in robot.robot.links:
        assert link.inertial is not None, f"{link.name}: no <inertial> (PyBullet would use 1 kg)"
        m, inertia = link.inertial.mass, np.asarray(link.inertial.inertia)
        assert m > 0, link.name
        assert np.allclose(inertia, inertia.T)
        ev = np.linalg.eigvalsh(inertia)
        assert ev.min() > 0, f"{link.name}: inertia not positive definite {ev}"
        a, b, c = ev
        assert a + b >= c * (1 - 1e-9), f"{link.name}: triangle inequality fails {ev}"
        total += m
        masses[link.name] = m
    assert total == pytest.approx(body.mass, rel=1e-7)
    # PyBullet reads the same masses (no 1 kg default for a link without <inertial>).
    del masses[body.segments[body.root].name]
    assert Bullet(body, path, bullet).link_masses() == pytest.approx(masses, rel=1e-9)
    # Pinocchio with a free-flyer base keeps every link, the root's included.
    floating = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    assert pin.computeTotalMass(floating) == pytest.approx(body.mass, rel=1e-7)


@pytest.mark.parametrize("name", ALL)
def test_limits_in_file(name: str, case) -> None:
    body, path = case(name)
    robot = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    lim = joint_limits(body)
    joints = {j.name: j for j in robot.robot.joints}
    for k, jn in enumerate(lim.names):
        lm = joints[jn].limit
        assert lm.lower == pytest.approx(body.lower[k], abs=1e-8)
        assert lm.upper == pytest.approx(body.upper[k], abs=1e-8)
        assert lm.velocity == pytest.approx(lim.velocity[k], rel=1e-8)
        assert lm.effort == pytest.approx(lim.effort[k], rel=1e-8)
        assert VELOCITY_RANGE[0] <= lm.velocity <= VELOCITY_RANGE[1]
        hold = SAFETY_FACTOR * lim.mass_beyond[k] * GRAVITY * lim.reach[k]
        assert lm.effort >= hold * (1 - 1e-8) and lm.effort >= EFFORT_FLOOR


def test_limits_recomputed_by_hand() -> None:
    # The humanoid's left shoulder: everything from the upper arm out, at the arm's length.
    body = get_body("humanoid")
    lim = joint_limits(body)
    robot = yourdfpy.URDF.load(str(URDF_DIR / "humanoid.urdf"), build_scene_graph=False,
                               load_meshes=False)
    mass = {lk.name: lk.inertial.mass for lk in robot.robot.links}
    k = body.dof_index("LS.theta")
    beyond = mass["LS_theta_link"] + mass["LS"] + mass["LE_theta_link"] + mass["LE"] \
        + mass["LW_theta_link"] + mass["LW"]
    assert lim.reach[k] == pytest.approx(0.30 + 0.26 + 0.19)
    assert lim.effort[k] == pytest.approx(3 * beyond * 9.81 * 0.75, rel=1e-6)
    assert lim.velocity[k] == pytest.approx(math.sqrt(9.81 / 0.75))
    # The dog is faster than the human everywhere; the human's hip is at the slow end.
    dog = joint_limits(get_body("quadruped"))
    assert dog.velocity.min() > lim.velocity.min()
    assert lim.velocity[body.dof_index("LH.theta")] == VELOCITY_RANGE[0]


def test_radius_required_for_geometry() -> None:
    b = Body("thin", [Segment("r", 0.0, None), Segment("a", 1.0, "r", FULL, HALF, 0.0)])
    with pytest.raises(BodyError, match="radius"):
        export_urdf(b)


def test_soles_collide_as_boxes_other_segments_as_cylinders(tmp_path):
    # The humanoid's toe and heel lie flat at rest: boxes 0.45 x the longest sole (0.2 m) wide
    # and one diameter (0.08 m) high, so one foot spans an area; the dog's feet (vertical
    # lower legs) and every other segment stay cylinders.
    for name, soles in (("humanoid", {"LFt": 0.2, "LHl": 0.06, "RFt": 0.2, "RHl": 0.06}),
                        ("quadruped", {})):
        body = get_body(name)
        path = tmp_path / f"{name}.urdf"
        export_urdf(body, path)
        robot = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
        for seg in body.segments:
            if seg.length == 0:
                continue
            geom = robot.link_map[seg.name].collisions[0].geometry
            if seg.name in soles:
                np.testing.assert_allclose(geom.box.size, [soles[seg.name], 0.45 * 0.2, 0.08])
            else:
                assert geom.cylinder is not None and geom.box is None, seg.name
