"""``bodymap inspect``: joints, mass, feet, the standing check and the warnings, against the
URDF files read another way (ElementTree), PyBullet and hand computations."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pybullet as pb
import pybullet_data
import pytest

from bodymap.cli import main
from bodymap.inspect_robot import inspect_robot
from bodymap.robot import Robot
from bodymap.standing import FOUND_SOURCE, find_standing

DATA = Path(pybullet_data.getDataPath())


def _strict(text: str) -> object:
    def refuse(name: str) -> object:
        raise ValueError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def _file_joints(path: Path) -> dict[str, ET.Element]:
    root = ET.fromstring(path.read_bytes().replace(b"\x00", b""))
    return {j.get("name"): j for j in root.findall("joint")}


def _file_mass(path: Path) -> float:
    root = ET.fromstring(path.read_bytes().replace(b"\x00", b""))
    return sum(float(m.get("value")) for m in root.iter("mass"))


def _pybullet_joints(path: Path) -> list[tuple]:
    cid = pb.connect(pb.DIRECT)
    try:
        rid = pb.loadURDF(str(path), physicsClientId=cid)
        info = [pb.getJointInfo(rid, k, physicsClientId=cid)
                for k in range(pb.getNumJoints(rid, physicsClientId=cid))]
    finally:
        pb.disconnect(cid)
    return [i for i in info if i[2] != pb.JOINT_FIXED]


def _check_joints(r, path: Path) -> None:
    """Order, types, axes and limits against PyBullet's joint info and the file's XML."""
    bullet = _pybullet_joints(path)
    assert [j.name for j in r.joints] == [i[1].decode() for i in bullet]
    xml = _file_joints(path)
    for j, i in zip(r.joints, bullet):
        el = xml[j.name]
        assert j.type == el.get("type")
        ax = el.find("axis")
        axis = [1.0, 0.0, 0.0] if ax is None else [float(v) for v in ax.get("xyz").split()]
        assert np.allclose(j.axis, axis)
        np.testing.assert_allclose(j.axis, np.asarray(i[13]) / np.linalg.norm(i[13]) *
                                   np.linalg.norm(axis), atol=1e-9)
        lim = el.find("limit")
        if j.type == "continuous":  # no limits: None (PyBullet reports 0 > -1)
            assert j.lower is None and j.upper is None and i[8] > i[9]
        else:
            assert j.lower == pytest.approx(float(lim.get("lower", 0)))
            assert j.upper == pytest.approx(float(lim.get("upper", 0)))
            assert j.lower == pytest.approx(i[8]) and j.upper == pytest.approx(i[9])
        assert j.velocity == pytest.approx(float(lim.get("velocity", 0)))
        assert j.effort == pytest.approx(float(lim.get("effort", 0)))


def _margin(points_xy: np.ndarray, c: np.ndarray) -> float:
    """Signed distance of c to the convex hull of four points around it (positive inside),
    the hull by angle sort."""
    centre = points_xy.mean(axis=0)
    order = np.argsort(np.arctan2(*(points_xy - centre).T[::-1]))
    v = points_xy[order]
    d = []
    for a, b in zip(v, np.roll(v, -1, axis=0)):
        e = b - a
        n = np.array([e[1], -e[0]]) / np.linalg.norm(e)  # outward for counter-clockwise
        d.append(-(c - a) @ n)
    return float(min(d))


def test_a1() -> None:
    r = inspect_robot("a1", seconds=1.0)
    path = DATA / "a1" / "a1.urdf"
    assert r.urdf == path and r.kind == "named" and r.floating_base
    _check_joints(r, path)
    assert len(r.joints) == 12 and r.n_fixed == len(_file_joints(path)) - 12
    assert r.mass == pytest.approx(_file_mass(path), rel=1e-9)
    assert r.standing["FR_lower_joint"] == -1.5 and r.standing["RR_upper_joint"] == 1.0
    assert [f.links for f in r.feet] == [("FR_toe",), ("FL_toe",), ("RR_toe",), ("RL_toe",)]
    assert r.feet_how.startswith("guessed")
    assert all(f.contact == "point" and f.shapes == ("sphere r=0.02",) for f in r.feet)
    heights = [f.height for f in r.feet]
    assert min(heights) == pytest.approx(0.0, abs=1e-12)  # set down on its lowest foot
    for f in r.feet:  # a sphere's centre is its radius above its lowest point
        assert f.points[0, 2] - 0.02 == pytest.approx(f.height, abs=1e-12)
    assert all(f.touching for f in r.feet)
    pts = np.array([f.points[0, :2] for f in r.feet])
    assert r.com_margin == pytest.approx(_margin(pts, r.com[:2]), abs=1e-9)
    pyb = r.pybullet
    assert pyb is not None and pyb.error is None and pyb.stands
    assert pyb.feet_touching == (True,) * 4 and pyb.max_tilt_deg < 2.0
    assert r.warnings == ()
    text = r.table()
    assert "FR_lower_joint" in text and "STANDS" in text and "warnings: none" in text


def test_g1_and_go2() -> None:
    g1 = inspect_robot("g1", seconds=0.5)
    assert len(g1.joints) == 29 and g1.feet_how.startswith("declared")
    assert [f.links for f in g1.feet] == [("left_ankle_roll_link",), ("right_ankle_roll_link",)]
    assert all(f.contact == "flat" and len(f.points) == 4 and f.touching for f in g1.feet)
    assert g1.mass == pytest.approx(_file_mass(g1.urdf), rel=1e-6)
    assert g1.com_margin is not None and g1.com_margin > 0.02
    assert g1.stands and g1.pybullet.feet_touching == (True, True)
    go2 = inspect_robot("go2", seconds=0.5)
    _check_joints(go2, go2.urdf)
    assert [f.links[0] for f in go2.feet] == ["FR_foot", "FL_foot", "RR_foot", "RL_foot"]
    assert all(f.touching for f in go2.feet) and go2.stands
    assert not [w for w in g1.warnings + go2.warnings if not w.startswith("PyBullet")]


def test_a_urdf_path_and_an_arm() -> None:
    path = DATA / "aliengo" / "aliengo.urdf"
    r = inspect_robot(path, seconds=0.5)
    assert r.kind == "urdf" and r.floating_base and "guessed" in r.base_how
    assert r.feet_how == "guessed: the leaf links lowest at the zero pose"
    assert r.file_name == "aliengo_description"
    _check_joints(r, path)
    # no pose declared: one found near the rest pose (0 clipped into the limits), said so
    assert r.standing_how.startswith(FOUND_SOURCE)
    robot = Robot.from_urdf(path, floating_base=True)
    found, report = find_standing(robot)
    assert report["converged"]
    np.testing.assert_array_equal(list(r.standing.values()), found)
    for v, j in zip(r.standing.values(), r.joints):  # within the file's limits
        assert (j.lower is None or j.lower <= v) and (j.upper is None or v <= j.upper)
    assert len(r.feet) == 4 and r.stands
    arm = inspect_robot(DATA / "franka_panda" / "panda.urdf")
    assert not arm.floating_base and arm.feet == () and arm.pybullet is None
    assert "fixed base" in arm.table()


def test_json_is_strict_and_complete(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["inspect", "a1", "--json", "--seconds", "0.5"]) == 0
    d = _strict(capsys.readouterr().out)
    assert d["robot"] == "a1" and d["base"]["floating"] is True
    assert [j["name"] for j in d["joints"]][:3] == ["FR_hip_joint", "FR_upper_joint",
                                                   "FR_lower_joint"]
    assert len(d["feet"]["list"]) == 4 and d["pybullet"]["stands"] is True
    assert d["standing"]["pose"]["FR_lower_joint"] == -1.5
    # a continuous joint has no limits: null, not Infinity
    assert main(["inspect", str(DATA / "r2d2.urdf"), "--json", "--no-pybullet",
                 "--fixed-base"]) == 0
    d = _strict(capsys.readouterr().out)
    cont = [j for j in d["joints"] if j["type"] == "continuous"]
    assert cont and all(j["lower"] is None and j["upper"] is None for j in cont)


# ---------------------------------------------------------------------------- bad files
def _leg_robot(tmp_path: Path, name: str, *, limit: str, mass: str = "0.5",
               axis: str = '<axis xyz="0 1 0"/>') -> Path:
    """A box on two legs (two revolute joints); the first joint gets ``limit`` and
    ``axis``, the first leg ``mass``."""
    good = '<limit lower="-1" upper="1" effort="10" velocity="2"/>'
    legs = []
    for k, (y, lim, ax, m) in enumerate(((0.1, limit, axis, mass),
                                         (-0.1, good, '<axis xyz="0 1 0"/>', "0.5"))):
        legs.append(f"""
  <link name="leg{k}"><inertial><origin xyz="0 0 -0.1"/><mass value="{m}"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision><origin xyz="0 0 -0.1"/><geometry><box size="0.05 0.05 0.2"/></geometry>
    </collision></link>
  <joint name="hip{k}" type="revolute"><parent link="base"/><child link="leg{k}"/>
    <origin xyz="0 {y} -0.05"/>{ax}{lim}</joint>""")
    path = tmp_path / f"{name}.urdf"
    path.write_text(f"""<?xml version="1.0"?>
<robot name="{name}">
  <link name="base"><inertial><mass value="2"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
    <collision><geometry><box size="0.2 0.3 0.1"/></geometry></collision></link>{''.join(legs)}
</robot>
""")
    return path


def _run(capsys: pytest.CaptureFixture[str], path: Path) -> tuple[int, str, str]:
    code = main(["inspect", str(path), "--seconds", "0.5"])
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out, err


def _warned_or_refused(code: int, out: str, err: str, *words: str) -> None:
    """A warning line (exit 0) or a one-line error (exit 2), naming ``words``."""
    if code == 0:
        lines = [ln for ln in out.splitlines() if ln.startswith("  - ")]
        assert any(all(w in ln for w in words) for ln in lines), out
    else:
        assert code == 2 and err.count("\n") == 1 and err.startswith("bodymap: error: "), err
        assert all(w in err for w in words), err


def test_no_limits(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # no <limit> at all: urdfdom (Pinocchio's parser) refuses a revolute joint without one
    code, out, err = _run(capsys, _leg_robot(tmp_path, "nolimit", limit=""))
    _warned_or_refused(code, out, err, "hip0", "limit")
    # a <limit> without lower and upper: 0..0, the joint cannot move; velocity 0: none
    code, out, err = _run(capsys, _leg_robot(tmp_path, "nolower",
                                             limit='<limit effort="5" velocity="0"/>'))
    assert code == 0
    _warned_or_refused(code, out, err, "hip0", "no range")
    _warned_or_refused(code, out, err, "no velocity limit", "hip0", "10 rad/s")


def test_zero_axis(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = '<limit lower="-1" upper="1" effort="10" velocity="2"/>'
    code, out, err = _run(capsys, _leg_robot(tmp_path, "zeroaxis", limit=good,
                                             axis='<axis xyz="0 0 0"/>'))
    _warned_or_refused(code, out, err, "hip0", "axis", "zero")


def test_negative_mass(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    good = '<limit lower="-1" upper="1" effort="10" velocity="2"/>'
    code, out, err = _run(capsys, _leg_robot(tmp_path, "negmass", limit=good, mass="-0.5"))
    _warned_or_refused(code, out, err, "leg0", "mass", "-0.5")


def test_bad_inertia_and_pybullets_word(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = _run(capsys, DATA / "mini_cheetah" / "mini_cheetah.urdf")
    assert code == 0 and err == ""
    lines = [ln for ln in out.splitlines() if ln.startswith("  - ")]
    # the thighs' inertias break the triangle inequality; PyBullet zeroes them (and says so)
    for leg in ("fr", "fl", "hr", "hl"):
        assert any(f"'thigh_{leg}'" in ln and "triangle inequality" in ln for ln in lines)
        assert sum(f"Bad inertia tensor properties, setting inertia to zero for link: "
                   f"thigh_{leg}" in ln for ln in lines) == 1  # once, not once per load
    assert any("no effort limit on 12 joint(s)" in ln for ln in lines)


def test_unloadable(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    code, out, err = _run(capsys, bad)
    assert code == 2 and out == "" and err.count("\n") == 1 and "bad.urdf" in err
    code, out, err = _run(capsys, tmp_path / "missing.urdf")
    assert code == 2 and err.count("\n") == 1 and "missing.urdf" in err


def test_one_joint_arm(tmp_path: Path) -> None:
    """One DOF: Pinocchio's Jacobian comes back 1-D; the robot still loads."""
    path = tmp_path / "one.urdf"
    path.write_text("""<robot name="one">
  <link name="base"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0 0 0.2"/><mass value="0.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>""")
    r = inspect_robot(path)
    assert not r.floating_base and [j.name for j in r.joints] == ["j"]
    assert r.mass == pytest.approx(1.5)
    np.testing.assert_allclose(r.com, [0.0, 0.0, 0.5 * 0.2 / 1.5], atol=1e-12)
    assert math.isfinite(r.com[2])


def test_a_rig_on_its_mount_and_free() -> None:
    mounted = inspect_robot("humanoid")
    assert mounted.kind == "rig" and not mounted.floating_base and mounted.pybullet is None
    assert len(mounted.joints) == 28 and mounted.mass == pytest.approx(70.0)
    free = inspect_robot("humanoid", free_base=True, seconds=0.5)
    assert free.feet_how == "declared (by the built-in body 'humanoid')"
    assert [f.links for f in free.feet] == [("LFt", "LHl"), ("RFt", "RHl")]
    assert all(f.contact == "flat" and f.touching for f in free.feet)
    assert free.stands
