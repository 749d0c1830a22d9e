"""Retargeting real human motion onto robots: maps and their signs, files, errors, physics."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from bodymap.balance.options import BalanceOptions
from bodymap.bodies import humanoid
from bodymap.cli import main
from bodymap.correspondence import Correspondence
from bodymap.errors import CorrespondenceError, MotionFileError, RobotLoadError, UnknownNameError
from bodymap.metrics import InducedMetrics
from bodymap.motion import clip_to_demonstration, deepmimic_humanoid_map, read_deepmimic
from bodymap.retarget import (
    Retargeting,
    bvh_marker_map,
    load_map,
    map_names,
    read_motion,
    retarget,
)
from bodymap.retarget.summary import FALL_HEIGHT
from bodymap.robots import load_imitator
from bodymap.run.options import ControllerOptions, RunOptions, WorldOptions


def _motions() -> Path:
    import pybullet_data

    return Path(pybullet_data.getDataPath()) / "data" / "motions"


WALK = _motions() / "humanoid3d_walk.txt"


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("BODYMAP_CACHE", str(tmp_path_factory.getbasetemp() / "robot-cache"))


@pytest.fixture(scope="module")
def walk_states():
    clip = read_deepmimic(WALK)
    return clip_to_demonstration(clip, humanoid(), deepmimic_humanoid_map(), fk="rigid")


def _state(values: dict[str, float]) -> np.ndarray:
    h = humanoid()
    return h.state(values) if hasattr(h, "state") else _set(h, values)


def _set(h, values):
    s = h.rest_state()
    for n, v in values.items():
        s[h.dof_index(n)] = v
    return s


# --------------------------------------------------------------------------- offset
def test_offset_is_affine_and_round_trips(tmp_path):
    C = Correspondence.from_weights(["a", "b"], ["x", "y", "z"], {("a", "x"): 1.0, ("b", "y"): -2.0},
                                    name="t").with_offset({"x": 0.5, "z": -1.0})
    assert np.allclose(C.target_state([1.0, 1.0]), [1.5, -2.0, -1.0])
    assert np.allclose(C.target_action([1.0, 1.0]), [1.0, -2.0, 0.0])  # a constant cancels
    assert np.array_equal(C.eps, [1.0, 1.0, 0.0])  # an offset alone does not make a DOF mapped
    C.save(tmp_path / "c.toml")
    assert Correspondence.load(tmp_path / "c.toml") == C
    assert "[offset]" in (tmp_path / "c.toml").read_text()
    assert np.allclose(C.inverted(["x"]).target_state([1.0, 1.0])[0], -1.5)
    D = Correspondence.identity(["x", "y", "z"]).with_offset([1.0, 2.0, 3.0])
    S = np.array([0.3, -0.7])
    assert np.allclose(C.compose(D).target_state(S), D.target_state(C.target_state(S)))
    assert C.partial(drop_columns=["x"]).offset[0] == 0.0
    with pytest.raises(CorrespondenceError, match="offset"):
        Correspondence.from_dict({"rows": ["a"], "columns": ["x"], "offset": {"x": "no"}})


def test_offset_shifts_every_metric_by_the_standing_pose(walk_states):
    """Under the affine a1 map, the imitator at (S + b) scores as it would at S under the
    linear map: 0 on the relative metric at the reference poses (human at rest, a1 standing),
    and the absolute metric compares the offset's absolute image T b (its value at the
    references is the linear map's, the fixed angles' difference, as in the paper)."""
    h = humanoid()
    im = load_imitator("a1")
    C, _ = load_map("humanoid-a1", h, im.model)
    linear = C.with_offset(None)
    S_a = walk_states.demonstration.states[:5]
    S_b = np.random.default_rng(0).normal(0.0, 0.2, (5, im.model.n_dofs))
    got = InducedMetrics(C, h, im.model).series(S_a, S_b + C.offset)
    ref = InducedMetrics(linear, h, im.model).series(S_a, S_b)
    for k in got:
        assert np.allclose(got[k], ref[k]), k
    at_rest = InducedMetrics(C, h, im.model).series(np.tile(h.rest_state(), (2, 1)),
                                                    np.tile(im.standing, (2, 1)))
    assert np.allclose(at_rest["relative_state"], 0.0) and np.allclose(at_rest["action"], 0.0)


# --------------------------------------------------------------------------- maps
MAPS_FOR = {"humanoid-a1": "a1", "humanoid-quadruped": "quadruped", "humanoid-dual-arm": "dual-arm",
            "humanoid-dual-panda": "dual-panda", "humanoid-panda": "panda",
            "humanoid-identity": "humanoid", "humanoid-upper-torso": "upper-torso",
            "v-identity": "v", "v-humanoid": "humanoid", "humanoid-g1": "g1", "humanoid-go2": "go2"}


def test_every_ready_made_map_fits_its_bodies():
    from bodymap.bodies import get_body

    assert set(map_names()) == set(MAPS_FOR)
    for name, robot in MAPS_FOR.items():
        im = load_imitator(robot)
        raw = Correspondence.load(load_map(name)[1])
        demo = get_body(raw.demonstrator)
        C, _ = load_map(name, demo, im.model)
        assert C.rows == demo.dof_names and C.columns == im.dof_names, name
        assert C == raw, f"{name}: the file is not already in the bodies' DOF order"
        # the standing pose is where the demonstrator's rest lands
        assert np.allclose(C.target_state(demo.rest_state())[C.eps > 0],
                           im.standing[C.eps > 0]), name


@pytest.mark.parametrize("name", ["humanoid-a1", "humanoid-quadruped", "humanoid-dual-arm",
                                  "humanoid-dual-panda", "humanoid-panda"])
def test_walk_targets_stay_within_the_robot_limits(name, walk_states):
    im = load_imitator(MAPS_FOR[name])
    C, _ = load_map(name, humanoid(), im.model)
    targets = C.target_state(walk_states.demonstration.states)
    assert walk_states.info.clipped_frames == 0  # the rigid inversion reaches every frame
    assert np.all(targets >= im.lower) and np.all(targets <= im.upper), name


def _toes(robot, state):
    robot.update(state)
    return {leg: robot.frame_position(f"{leg}_toe") for leg in ("FR", "FL", "RR", "RL")}


@pytest.mark.parametrize("dof, value, leg", [("LS.theta", -0.3, "FL"), ("RS.theta", 0.3, "FR"),
                                             ("LH.theta", -0.3, "RL"), ("RH.theta", 0.3, "RR")])
def test_a1_human_forward_swing_is_a_forward_leg_swing(dof, value, leg):
    h = humanoid()
    im = load_imitator("a1")
    C, _ = load_map("humanoid-a1", h, im.model)
    before = _toes(im.model, C.target_state(h.rest_state()))
    after = _toes(im.model, C.target_state(_set(h, {dof: value})))
    moved = {k: after[k] - before[k] for k in before}
    assert moved[leg][0] > 0.05  # forward (+x) by several cm
    for other in set(moved) - {leg}:
        assert abs(moved[other][0]) < 1e-9


@pytest.mark.parametrize("dof, flex, legs", [("LK.theta", 1.2, ("RL", "FR")),
                                             ("RK.theta", -1.2, ("RR", "FL"))])
def test_a1_knee_flexion_bends_the_a1_knee_its_own_way_and_lifts_the_foot(dof, flex, legs):
    h = humanoid()
    im = load_imitator("a1")
    C, _ = load_map("humanoid-a1", h, im.model)
    rest, bent = C.target_state(h.rest_state()), C.target_state(_set(h, {dof: flex}))
    before, after = _toes(im.model, rest), _toes(im.model, bent)
    for leg in legs:
        j = im.model.dof_index(f"{leg}_lower_joint")
        assert bent[j] < rest[j]  # more negative = more flexed (limits -2.70..-0.92)
        assert im.model.lower[j] <= bent[j] <= im.model.upper[j]
        assert after[leg][2] > before[leg][2] + 0.02  # the foot lifts


def test_a1_walk_is_a_trot(walk_states):
    """Diagonal legs swing together, lateral pairs in anti-phase."""
    im = load_imitator("a1")
    C, _ = load_map("humanoid-a1", humanoid(), im.model)
    t = C.target_state(walk_states.demonstration.states)
    th = {leg: t[:, im.model.dof_index(f"{leg}_upper_joint")] for leg in ("FR", "FL", "RR", "RL")}
    corr = lambda a, b: float(np.corrcoef(th[a], th[b])[0, 1])
    assert corr("FL", "RR") > 0.8 and corr("FR", "RL") > 0.8
    assert corr("FL", "FR") < -0.5 and corr("RL", "RR") < -0.5


@pytest.mark.parametrize("dof, value, side", [("LS.theta", -0.3, "left"), ("RS.theta", 0.3, "right")])
def test_panda_forward_swing_moves_the_hand_forward(dof, value, side):
    h = humanoid()
    im = load_imitator("dual-panda")
    C, _ = load_map("humanoid-dual-panda", h, im.model)
    r = im.model
    r.update(C.target_state(h.rest_state()))
    before = r.frame_position(f"{side}_panda_hand")
    r.update(C.target_state(_set(h, {dof: value})))
    assert r.frame_position(f"{side}_panda_hand")[0] > before[0] + 0.03


def test_dual_panda_urdf_is_cached_and_prefixed(tmp_path):
    from bodymap.robots import dual_panda_urdf

    a = dual_panda_urdf(cache=tmp_path)
    assert dual_panda_urdf(cache=tmp_path) == a
    text = a.read_text()
    assert 'name="left_panda_joint1"' in text and 'name="right_panda_link7"' in text
    assert "package://" not in text
    im = load_imitator("dual-panda")
    assert len(im.dof_names) == 18 and not im.floating_base


# --------------------------------------------------------------------------- files
def _check_folder(out: Path, r: Retargeting, robot: str) -> None:
    im = load_imitator(robot)
    summary = json.loads((out / "summary.json").read_text())
    trace = np.load(out / "trace.npz")
    K = len(trace["t"])
    lines = (out / "joints.csv").read_text().splitlines()
    assert lines[0].split(",") == ["time", *im.joint_names]
    rows = np.loadtxt(out / "joints.csv", delimiter=",", skiprows=1, ndmin=2)
    assert rows.shape == (K, 1 + len(im.joint_names))
    assert np.allclose(rows[:, 0], trace["t"]) and np.allclose(rows[:, 1:], trace["imitator_state"])
    motion = json.loads((out / "motion.json").read_text())
    assert motion["JointNames"] == list(im.joint_names)
    assert motion["Loop"] in ("wrap", "none")
    frames = np.array(motion["Frames"])
    assert frames.shape == (K, 1 + 3 + 4 + len(im.joint_names))  # one frame per recorded step
    assert np.allclose(frames[:-1, 0], np.diff(trace["t"])) and frames[-1, 0] == 0.0
    assert np.allclose(np.linalg.norm(frames[:, 4:8], axis=1), 1.0)
    assert np.allclose(frames[:, 8:], trace["imitator_state"], atol=1e-8)
    s = summary["retarget"]
    assert s["finished_clip"] and s["joint_limits"]["held"] and s["joint_limits"]["violations"] == 0
    S = trace["imitator_state"]
    assert np.all(S >= im.lower) and np.all(S <= im.upper)
    assert summary["steps"] == K - 1


@pytest.mark.parametrize("robot", ["quadruped", "dual-arm", "dual-panda", "a1"])
def test_kinematic_retarget_writes_the_run_folder(robot, tmp_path):
    out = tmp_path / robot
    r = retarget(WALK, robot, out=out, figures=robot == "a1")
    _check_folder(out, r, robot)
    assert r.summary["retarget"]["tracking"]["final"] < 1e-3 * 10
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no partial folder
    if robot == "a1":
        assert (out / "traces.png").is_file() and (out / "metrics.png").is_file()
        assert not r.summary["retarget"]["balance"]["fell"]


def test_rewriting_an_existing_folder_replaces_its_files(tmp_path):
    out = tmp_path / "run"
    retarget(WALK, "quadruped", out=out, figures=False)
    (out / "keep.txt").write_text("mine")
    r = retarget(WALK, "quadruped", options=RunOptions(controller=ControllerOptions(gain=1.0)), out=out, figures=False)
    assert (out / "keep.txt").read_text() == "mine"
    assert json.loads((out / "summary.json").read_text())["controller"]["gain"] == 1.0
    _check_folder(out, r, "quadruped")


# --------------------------------------------------------------------------- errors
def _bad_clip(tmp_path, edit) -> Path:
    d = json.loads(WALK.read_text())
    edit(d)
    p = tmp_path / "bad.txt"
    p.write_text(json.dumps(d).replace("], [", "],\n["))
    return p


def test_truncated_motion_file_names_file_and_line(tmp_path):
    text = WALK.read_text()
    p = tmp_path / "cut.txt"
    p.write_text(text[: len(text) // 2])
    out = tmp_path / "out"
    with pytest.raises(MotionFileError, match=r"cut\.txt: line \d+, column \d+.*truncated"):
        retarget(p, "a1", out=out)
    assert not out.exists()


def test_nan_in_a_frame_names_frame_and_field(tmp_path):
    def nan(d):
        d["Frames"][7][18] = float("nan")  # right hip quaternion y

    p = _bad_clip(tmp_path, nan)
    out = tmp_path / "out"
    with pytest.raises(MotionFileError, match=r"bad\.txt: frame 7 \(line \d+\), index 18 "
                                              r"\(right_hip\.y\).*not finite"):
        retarget(p, "quadruped", out=out)
    assert not out.exists()


def test_short_frame_and_unknown_suffix(tmp_path):
    p = _bad_clip(tmp_path, lambda d: d["Frames"][3].pop())
    with pytest.raises(MotionFileError, match="frame 3.*43 numbers, expected 44"):
        read_motion(p)
    q = tmp_path / "walk.csv"
    q.write_text("1,2,3")
    with pytest.raises(MotionFileError, match=r"walk\.csv: unknown motion file type"):
        read_motion(q)
    with pytest.raises(MotionFileError, match="does not exist"):
        read_motion(tmp_path / "nope.txt")


def test_map_naming_joints_the_robot_lacks(tmp_path):
    m = tmp_path / "mine.toml"
    m.write_text('name = "mine"\ndemonstrator = "humanoid"\n[weights."LS.theta"]\n'
                 'FL_upper_joint = 1.0\nFL_elbow_joint = 0.5\n')
    out = tmp_path / "out"
    with pytest.raises(CorrespondenceError, match=r"mine\.toml: map 'mine' names imitator DOF "
                                                  r"'FL_elbow_joint'.*FR_hip_joint"):
        retarget(WALK, "a1", m, out=out)
    assert not out.exists()
    m.write_text('name = "mine"\n[weights."LX.theta"]\nFL_upper_joint = 1.0\n')
    with pytest.raises(CorrespondenceError, match="demonstrator DOF 'LX.theta'.*LS.theta"):
        retarget(WALK, "a1", m)


def test_hand_written_partial_map_is_conformed(tmp_path):
    m = tmp_path / "legs.toml"
    m.write_text('name = "legs"\n[weights."LH.theta"]\nRL_upper_joint = 1.0\n'
                 '[weights."RH.theta"]\nRR_upper_joint = -1.0\n'
                 '[offset]\nRL_upper_joint = 1.0\nRR_upper_joint = 1.0\n')
    r = retarget(WALK, "a1", m)
    C = r.run.correspondence
    im = load_imitator("a1")
    assert C.columns == im.dof_names and np.count_nonzero(C.eps) == 2
    s = r.run.arrays["imitator_state"]
    untouched = C.eps == 0
    assert np.allclose(s[:, untouched], im.standing[untouched])  # unmapped joints hold the pose


def test_unknown_robot_and_map_names_list_the_valid_ones(tmp_path):
    with pytest.raises(UnknownNameError, match="a1, panda, dual-panda"):
        retarget(WALK, "aibo")
    with pytest.raises(UnknownNameError, match="humanoid-a1"):
        retarget(WALK, "a1", "humanoid-to-aibo")
    with pytest.raises(RobotLoadError, match="does not exist"):
        retarget(WALK, tmp_path / "nope.urdf", "humanoid-a1")
    with pytest.raises(Exception, match="no ready-made map"):
        retarget(WALK, load_imitator("a1").urdf)


def test_failure_mid_run_leaves_no_folder(tmp_path, monkeypatch):
    from bodymap.sim import kinematic

    calls = {"n": 0}
    real = kinematic.KinematicWorld.apply

    def flaky(self, command):
        calls["n"] += 1
        if calls["n"] == 10:
            raise RuntimeError("motor on fire")
        return real(self, command)

    monkeypatch.setattr(kinematic.KinematicWorld, "apply", flaky)
    out = tmp_path / "out"
    with pytest.raises(RuntimeError, match="motor on fire"):
        retarget(WALK, "quadruped", out=out)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_failure_while_writing_leaves_no_folder(tmp_path, monkeypatch):
    def boom(self):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Retargeting, "motion_text", boom)
    out = tmp_path / "out"
    with pytest.raises(OSError, match="No space"):
        retarget(WALK, "quadruped", out=out, figures=False)
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- BVH
def _zxy_degrees(q: np.ndarray) -> np.ndarray:
    """(T, 4) quaternions wxyz -> (T, 3) Euler angles z, x, y [deg] with R = Rz Rx Ry."""
    w, x, y, z = q.T
    r01 = 2 * (x * y - w * z)
    r11 = 1 - 2 * (x * x + z * z)
    r21 = 2 * (y * z + w * x)
    r20 = 2 * (x * z - w * y)
    r22 = 1 - 2 * (x * x + y * y)
    b = np.arcsin(np.clip(r21, -1, 1))
    return np.degrees(np.stack([np.arctan2(-r01, r11), b, np.arctan2(-r20, r22)], axis=1))


CMU = {"root": "Hips", "chest": "Spine", "neck": "Neck", "head": "Head",
       **{f"{s}_{j}": f"{S}{b}" for s, S in (("left", "Left"), ("right", "Right"))
          for j, b in (("hip", "UpLeg"), ("knee", "Leg"), ("ankle", "Foot"), ("shoulder", "Arm"),
                       ("elbow", "ForeArm"), ("wrist", "Hand"))}}


def _walk_as_bvh(path: Path) -> None:
    """The DeepMimic walk written as a y-up BVH with CMU joint names (ZXY channels, metres)."""
    from bodymap.motion.deepmimic import (
        _humanoid_model,
        humanoid_skeleton,
        humanoid_urdf_path,
        load_deepmimic,
    )
    from bodymap.motion.skeleton import quat_from_axis_angle

    poses = load_deepmimic(WALK)
    sk = humanoid_skeleton()
    axes = _humanoid_model(humanoid_urdf_path(), 0.25).axes
    keep = [i for i, n in enumerate(sk.joint_names) if n in CMU]
    children = {i: [k for k in keep if sk.parents[k] == i] for i in keep}
    lines = ["HIERARCHY"]
    cols: list[np.ndarray] = []

    def rot(name):
        if name in poses.rotations:
            return poses.rotations[name]
        if name in axes:
            return quat_from_axis_angle(axes[name], poses.angles[name])
        return np.tile([1.0, 0, 0, 0], (poses.frames, 1))

    def emit(i, depth):
        name = sk.joint_names[i]
        pad = "  " * depth
        off = sk.offsets[i] if depth else np.zeros(3)
        lines.append(f"{pad}{'ROOT' if depth == 0 else 'JOINT'} {CMU[name]}")
        lines.append(pad + "{")
        lines.append(f"{pad}  OFFSET {off[0]:.6f} {off[1]:.6f} {off[2]:.6f}")
        if depth == 0:
            lines.append(f"{pad}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
                         "Yrotation")
            cols.append(poses.root_position)
            cols.append(_zxy_degrees(poses.rotations["root"]))
        else:
            lines.append(f"{pad}  CHANNELS 3 Zrotation Xrotation Yrotation")
            cols.append(_zxy_degrees(rot(name)))
        for k in children[i]:
            emit(k, depth + 1)
        if not children[i]:
            lines.extend([f"{pad}  End Site", pad + "  {", f"{pad}    OFFSET 0 0 0", pad + "  }"])
        lines.append(pad + "}")

    emit(0, 0)
    motion = np.concatenate(cols, axis=1)
    lines += ["MOTION", f"Frames: {poses.frames}", f"Frame Time: {poses.durations[0]:.6f}"]
    lines += [" ".join(f"{v:.6f}" for v in row) for row in motion]
    path.write_text("\n".join(lines) + "\n")


def test_bvh_walk_is_perceived_like_the_deepmimic_walk(tmp_path, walk_states):
    p = tmp_path / "walk.bvh"
    _walk_as_bvh(p)
    clip = read_motion(p, bvh_up="y", bvh_forward="x")
    mm = bvh_marker_map(clip, humanoid())
    assert mm.segments["LS"] == ("LeftArm", "LeftForeArm")
    assert mm.segments["RK"] == ("RightLeg", "RightFoot")
    seen = clip_to_demonstration(clip, humanoid(), mm, fk="rigid")
    h = humanoid()
    cols = [h.dof_index(f"{s}.{a}") for s in ("torso", "LS", "LE", "RS", "RE", "LH", "LK", "RH", "RK")
            for a in ("theta", "phi")]
    assert np.allclose(seen.demonstration.states[:, cols], walk_states.demonstration.states[:, cols],
                       atol=1e-5)
    r = retarget(p, "a1", out=tmp_path / "bvh-a1", bvh_forward="x", figures=False)
    assert r.summary["retarget"]["joint_limits"]["held"]


def test_bvh_without_the_needed_joints_lists_them(tmp_path):
    p = tmp_path / "arm.bvh"
    p.write_text("HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition "
                 "Zposition\n JOINT Spine\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Zrotation Xrotation "
                 "Yrotation\n  End Site\n  {\n   OFFSET 0 1 0\n  }\n }\n}\nMOTION\nFrames: 1\n"
                 "Frame Time: 0.1\n0 0 0 0 0 0\n")
    with pytest.raises(MotionFileError, match=r"arm\.bvh: no joint for the R hip .*Hips, Spine"):
        retarget(p, "a1")


# --------------------------------------------------------------------------- CLI
def test_cli_retarget(tmp_path, capsys):
    out = tmp_path / "cli"
    assert main(["retarget", str(WALK), "--robot", "quadruped", "--out", str(out),
                 "--no-figures", "--gain", "1"]) == 0
    assert "joint limits held" in capsys.readouterr().out
    assert (out / "motion.json").is_file()
    m = tmp_path / "bad.toml"
    m.write_text('[weights."LS.theta"]\nnot_a_joint = 1.0\n')
    assert main(["retarget", str(WALK), "--robot", "a1", "--map", str(m),
                 "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "not_a_joint" in err and not (tmp_path / "x").exists()


# --------------------------------------------------------------------------- physics
def _qp_available() -> bool:
    try:
        import bodymap.control.qp_controller  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.mark.skipif(not _qp_available(), reason="needs bodymap.control.qp_controller")
def test_a1_walks_the_clip_in_pybullet_with_qp_and_balance(tmp_path):
    opt = RunOptions(WorldOptions("pybullet", free_base=True), "qp", BalanceOptions(enabled=True))
    out = tmp_path / "a1"
    r = retarget(WALK, "a1", options=opt, out=out, figures=False)
    s = r.summary["retarget"]
    bal = s["balance"]
    assert s["finished_clip"]
    assert not bal["fell"] and bal["max_tilt_deg"] < 20.0
    assert s["joint_limits"]["held"] and s["joint_limits"]["violations"] == 0
    assert math.isfinite(s["tracking"]["rms_error_rad"]) and math.isfinite(s["tracking"]["final"])
    assert bal["com_margin_m"]["min"] is not None and bal["slack"]["max"] is not None
    summary = json.loads((out / "summary.json").read_text())
    for key in ("tracking", "balance", "joint_limits"):
        assert key in summary["retarget"]
    frames = json.loads((out / "motion.json").read_text())["Frames"]
    assert len(frames) == len(r.times)
    assert abs(frames[-1][3] - frames[0][3]) < 0.1  # still standing at its height


def test_maps_files_are_documented():
    for name in map_names():
        path = load_map(name)[1]
        assert Path(path).read_text().startswith("# "), name  # the sign reasoning comes first
        assert Correspondence.load(path).name == name


def test_see_clip_is_the_rigid_clip_perception():
    from bodymap.retarget import see_clip

    clip = read_deepmimic(WALK)
    ref = clip_to_demonstration(clip, humanoid(), deepmimic_humanoid_map(), fk="rigid")
    got = see_clip(clip, humanoid(), deepmimic_humanoid_map())
    assert np.array_equal(got.demonstration.states, ref.demonstration.states)
    assert got.info.fk == "rigid"


@pytest.mark.parametrize("controller", ["paper", "qp", "qp-balance"])
def test_retargeter_reuses_its_controller_with_the_same_results(controller):
    # the QP's layouts (and their daqp set-ups) are kept from run to run, their working sets
    # are not: a run must not depend on the one before
    from bodymap.retarget import Retargeter

    if controller != "paper" and not _qp_available():
        pytest.skip("needs bodymap.control.qp_controller")
    free = controller != "paper"
    balance = BalanceOptions(enabled=True) if controller == "qp-balance" else BalanceOptions()
    opt = RunOptions(WorldOptions(free_base=free or None), controller.split("-")[0], balance)
    rt = Retargeter("a1", options=opt)
    first = rt.run(WALK)
    again = rt.run(WALK)
    fresh = retarget(WALK, "a1", options=opt)
    for key in ("imitator_state", "command", "target_state"):
        assert np.array_equal(first.run.arrays[key], again.run.arrays[key]), key
        assert np.array_equal(first.run.arrays[key], fresh.run.arrays[key]), key
    assert np.array_equal(first.base, again.base)


@pytest.mark.skipif(not _qp_available(), reason="needs bodymap.control.qp_controller")
def test_settle_ends_once_the_final_pose_comes_no_closer(monkeypatch):
    # after the walk the last frame wants RL up: the a1 first shifts its weight away from
    # that pose; in the kinematic world the settle stops SETTLE_PATIENCE after its closest
    # approach instead of ending the motion 1 s later in the middle of the shift
    import bodymap.retarget.runner as rt

    opt = RunOptions(WorldOptions(free_base=True), "qp", BalanceOptions(enabled=True))
    r = retarget(WALK, "a1", options=opt)
    a, s = r.run.arrays, r.summary
    T, dt = s["demonstration_steps"], s["dt"]
    eps = r.run.correspondence.eps
    patience = math.ceil(rt.SETTLE_PATIENCE / dt - 1e-9)
    d = np.abs(a["subgoal_state"] - a["imitator_state"]) @ eps  # to the pursued subgoal
    after = d[T - 1:]  # from the clip's last frame on (the subgoal is the final pose)
    assert s["settled"] and "patience" in s["note"]
    assert len(a["t"]) - 1 < T - 1 + math.ceil(rt.DEFAULT_SETTLE / dt)  # before the cap
    assert len(after) > patience
    assert after[-patience:].min() >= after[:-patience].min() - 1e-6  # no progress at the end
    # with a patience longer than the settle, the run goes on to the 1 s cap and ends
    # further from the final pose
    monkeypatch.setattr(rt, "SETTLE_PATIENCE", 10.0)
    long = retarget(WALK, "a1", options=opt)
    assert len(long.run.arrays["t"]) - 1 == T - 1 + math.ceil(rt.DEFAULT_SETTLE / dt)
    assert long.summary["metrics"]["relative_state"]["final"] > 2 * s["metrics"][
        "relative_state"]["final"]
    # with physics the settle runs on (a robot tipping over after the clip is seen to fall)
    monkeypatch.setattr(rt, "SETTLE_PATIENCE", 0.2)
    pb = retarget(WALK, "a1", options=RunOptions(WorldOptions("pybullet", free_base=True), "qp",
                                                 BalanceOptions(enabled=True)))
    assert pb.summary["steps"] == T - 1 + math.ceil(rt.DEFAULT_SETTLE / pb.summary["dt"] - 1e-9)


@pytest.mark.skipif(not _qp_available(), reason="needs bodymap.control.qp_controller")
@pytest.mark.parametrize("world", ["kinematic", "pybullet"])
def test_a1_qp_with_balance_tracks_better_than_standing_still(world):
    # the mapped walk is a trot: diagonal feet are wanted up together, and the balance lets
    # them swing over the line between the other two (line_margin); without balance the
    # a1 follows more closely (RMS ratio ~0.2) but rolls ~25 degrees about that line
    opt = RunOptions(WorldOptions(world, free_base=True), "qp", BalanceOptions(enabled=True))
    r = retarget(WALK, "a1", options=opt)
    a = r.run.arrays
    eps = r.run.correspondence.eps > 0
    rows = slice(1, r.summary["demonstration_steps"])
    moved = (a["imitator_state"] - a["target_state"])[rows][:, eps]
    still = (r.imitator.standing - a["target_state"])[rows][:, eps]
    assert np.sqrt(np.mean(moved ** 2)) < 0.5 * np.sqrt(np.mean(still ** 2))
    bal = r.summary["retarget"]["balance"]
    assert not bal["fell"] and bal["max_tilt_deg"] < 15.0
    # every foot steps, and the diagonal pairs swing together
    phase = a["foot_phase"][1:]
    assert np.all((phase == 0).any(axis=0))
    feet = [f.split("+")[0][:2] for f in r.summary["controller"]["feet"]]
    k = {name: i for i, name in enumerate(feet)}
    for pair in (("FR", "RL"), ("FL", "RR")):
        both = (phase[:, k[pair[0]]] == 0) & (phase[:, k[pair[1]]] == 0)
        assert both.sum() >= 5, pair


def test_free_standing_qp_retargeting_caps_joint_speeds_for_the_balance():
    from bodymap.retarget import BALANCE_SPEED

    opt = RunOptions(WorldOptions(free_base=True), "qp")
    r = retarget(WALK, "a1", options=opt)
    speed = np.abs(np.diff(r.run.arrays["imitator_state"], axis=0)).max() / r.summary["dt"]
    assert BALANCE_SPEED * 0.9 < speed <= BALANCE_SPEED * (1 + 1e-9)  # reached, never passed
    fast = retarget(WALK, "a1", options=RunOptions(WorldOptions(free_base=True),
                                                   ControllerOptions("qp", rate_limit=math.inf)))
    assert np.abs(np.diff(fast.run.arrays["imitator_state"], axis=0)).max() / fast.summary["dt"] > 2 * BALANCE_SPEED


def test_a_crouch_in_the_kinematic_world_is_no_fall():
    # getup_facedown: the human lies on the ground and gets up; the a1 follows with its
    # root at under half its standing height while its feet stay held and its trunk level
    opt = RunOptions(WorldOptions(free_base=True), "qp")
    r = retarget(_motions() / "humanoid3d_getup_facedown.txt", "a1", options=opt)
    bal = r.summary["retarget"]["balance"]
    z = r.base[:, 2]
    assert z.min() < 0.5 * z[0] and bal["min_base_height_m"] == z.min()  # a deep crouch
    assert bal["max_tilt_deg"] < 30.0 and r.summary["retarget"]["joint_limits"]["held"]
    # the fall rule is the same in both worlds, measured from the standing height
    assert not bal["fell"] and bal["fall_time_s"] is None
    assert bal["standing_base_height_m"] == pytest.approx(z[0], abs=1e-12)
    assert z.min() > FALL_HEIGHT * bal["standing_base_height_m"]
    assert "0.4 of its standing height" in bal["fall_rule"]
    phases = r.run.arrays["foot_phase"][1:]
    assert (phases != 0).sum(axis=1).min() >= 2  # never fewer than two feet held


def test_free_standing_quadruped_rig_holds_its_limits_in_pybullet():
    # the balance parks unimitated lower-leg joints at their +-15 deg limits; landing loads
    # push a joint held exactly there ~0.02 rad past it, so the QP keeps a margin in physics
    from bodymap.retarget import PHYSICS_LIMIT_MARGIN

    opt = RunOptions(WorldOptions("pybullet", free_base=True), "qp")
    r = retarget(WALK, "quadruped", options=opt)
    lim = r.summary["retarget"]["joint_limits"]
    assert lim["held"] and lim["violations"] == 0
    a = r.run.arrays
    lo, hi = r.imitator.lower, r.imitator.upper
    margin = np.minimum(a["command"] - lo, hi - a["command"])[1:]
    assert margin.min() >= PHYSICS_LIMIT_MARGIN - 1e-9  # commands keep the margin
    assert margin.min() <= PHYSICS_LIMIT_MARGIN + 1e-6  # and use the range up to it
    assert not r.summary["retarget"]["balance"]["fell"]


def test_the_first_row_is_the_base_the_qp_started_from():
    # kinematic world, free base: row 0's root stands the a1 on the plane, i.e. the bottom of
    # its lowest toe sphere at z = 0 (from the URDF's own spheres), and row 1 follows on
    import pinocchio as pin

    from bodymap.balance.contacts import foot_contact_candidates

    opt = RunOptions(WorldOptions(free_base=True), "qp")
    r = retarget(WALK, "a1", options=opt)
    base = r.base[0]  # x y z, quaternion w x y z
    robot = r.imitator.model
    q = robot.to_q(r.joints[0], np.r_[base[:3], base[4:7], base[3]])
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    bottoms = []
    for leg in ("FR", "FL", "RR", "RL"):
        pts, reach = foot_contact_candidates(robot.path, f"{leg}_toe")
        M = data.oMf[robot.frame_id(f"{leg}_toe")]
        bottoms += [(M.act(p))[2] - rr for p, rr in zip(pts, reach)]
    assert min(bottoms) == pytest.approx(0.0, abs=1e-9)
    assert np.linalg.norm(r.base[1, :3] - r.base[0, :3]) < 0.02  # no jump into the run


def test_a_subgoal_memory_runs_until_it_is_done():
    from bodymap.subgoals import SubgoalMemory

    r = retarget(WALK, "dual-arm", subgoals=SubgoalMemory("keypoints"))
    assert r.summary["converged"] and r.summary["subgoals"]["subgoals_pending"] == 0
    assert r.summary["steps"] > r.summary["demonstration_steps"] + 30  # past the 1 s default
    short = retarget(WALK, "dual-arm", subgoals=SubgoalMemory("keypoints"), settle=0.1)
    assert short.summary["steps"] <= short.summary["demonstration_steps"] + 3
