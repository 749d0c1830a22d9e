"""DeepMimic clips: physical facts of the data, agreement with PyBullet, malformed files."""

from __future__ import annotations

import itertools
import json
import math
import statistics
from pathlib import Path

import numpy as np
import pybullet
import pybullet_data
import pytest

from bodymap.errors import MotionFileError
from bodymap.motion.deepmimic import (
    DEEPMIMIC_SCALE,
    Y_UP_TO_Z_UP,
    humanoid_skeleton,
    humanoid_urdf_path,
    load_deepmimic,
    read_deepmimic,
)

MOTIONS = Path(pybullet_data.getDataPath()) / "data" / "motions"
WALK = MOTIONS / "humanoid3d_walk.txt"
CLIPS = sorted(MOTIONS.glob("humanoid3d_*.txt"))
SOLE_POINTS = ("right_heel", "right_toe", "left_heel", "left_toe")


@pytest.fixture(scope="module")
def walk():
    return read_deepmimic(WALK)


def z(clip, name):
    return clip.joint(name)[:, 2]


# ----------------------------------------------------------------------- physical facts


def test_walk_is_z_up(walk):
    for side in ("right", "left"):
        assert np.all(z(walk, "head") > z(walk, "chest"))
        assert np.all(z(walk, "chest") > z(walk, "root"))
        assert np.all(z(walk, "root") > z(walk, f"{side}_knee"))
        assert np.all(z(walk, f"{side}_knee") > z(walk, f"{side}_ankle"))


def test_walk_faces_plus_x_with_right_side_at_minus_y(walk):
    # the feet point the way the body walks: toes ahead of heels in every frame
    for side in ("right", "left"):
        assert np.all(walk.joint(f"{side}_toe")[:, 0] > walk.joint(f"{side}_heel")[:, 0])
    # DESIGN §4: a body faces +x and its right side is -y
    assert np.all(walk.joint("right_hip")[:, 1] < walk.joint("left_hip")[:, 1])
    assert np.all(walk.joint("right_shoulder")[:, 1] < walk.joint("left_shoulder")[:, 1])


def test_walk_pelvis_height_and_speed(walk):
    pelvis = walk.joint("root")
    assert 0.8 <= pelvis[:, 2].min() and pelvis[:, 2].max() <= 1.0
    travel = pelvis[-1] - pelvis[0]
    # DESIGN §5: the root moves 1.24 m; forward is +x, almost no sideways drift
    assert travel[0] == pytest.approx(1.24, abs=0.01)
    assert abs(travel[1]) < 0.02
    speed = travel[0] / walk.duration
    assert 0.8 < speed < 1.2  # human walking speed [m/s]


def test_walk_foot_touches_ground_every_frame(walk):
    soles = np.stack([z(walk, n) for n in SOLE_POINTS], axis=1)  # (T, 4)
    lowest = soles.min(axis=1)
    assert np.all(np.abs(lowest) < 0.03)  # within 3 cm of the ground in every frame
    # and a foot does leave the ground: the higher foot's lowest point rises during swing
    per_foot = np.stack([soles[:, :2].min(axis=1), soles[:, 2:].min(axis=1)], axis=1)
    assert per_foot.max(axis=1).max() > 0.05


def test_walk_human_stature(walk):
    # head centre about 1.5 m up, head top (neck sphere radius 0.41 * 0.25) about 1.6 m
    head_top = z(walk, "head") + 0.41 * DEEPMIMIC_SCALE
    assert 1.5 < head_top.max() < 1.8


def test_walk_bone_lengths_constant(walk):
    lengths = walk.bone_lengths()
    assert lengths.shape == (walk.frames, len(walk.joint_names) - 1)
    assert np.all(lengths > 0.0)
    spread = (lengths.max(axis=0) - lengths.min(axis=0)) / lengths.mean(axis=0)
    assert spread.max() < 1e-9


def test_walk_timing(walk):
    assert walk.frames == 39
    assert walk.frame_time == pytest.approx(1 / 30, rel=1e-3)
    assert walk.times[0] == 0.0 and np.all(np.diff(walk.times) > 0)
    assert walk.duration == pytest.approx(38 / 30, rel=1e-3)
    assert walk.loop is True


@pytest.mark.parametrize("path", CLIPS, ids=lambda p: p.stem)
def test_every_shipped_clip_reads_with_rigid_bones(path):
    clip = read_deepmimic(path)
    lengths = clip.bone_lengths()
    spread = (lengths.max(axis=0) - lengths.min(axis=0)) / lengths.mean(axis=0)
    assert spread.max() < 1e-9



@pytest.mark.parametrize("path", CLIPS, ids=lambda p: p.stem)
def test_every_shipped_clip_times_are_its_frame_durations(path):
    clip = read_deepmimic(path)
    durations = [frame[0] for frame in json.loads(path.read_text())["Frames"]]
    assert clip.times.tolist() == list(itertools.accumulate(durations[:-1], initial=0.0))
    assert clip.frame_time == statistics.median(d for d in durations[:-1] if d > 0)
    assert clip.loop == (json.loads(path.read_text()).get("Loop") == "wrap")

def test_skeleton_tree():
    sk = humanoid_skeleton()
    parent = {
        n: (sk.joint_names[p] if p >= 0 else None) for n, p in zip(sk.joint_names, sk.parents)
    }
    assert parent["root"] is None
    assert parent["head"] == "neck" and parent["neck"] == "chest" and parent["chest"] == "root"
    for side in ("right", "left"):
        chain = [f"{side}_toe", f"{side}_ankle", f"{side}_knee", f"{side}_hip", "root"]
        assert all(parent[a] == b for a, b in itertools.pairwise(chain))
        chain = [f"{side}_wrist", f"{side}_elbow", f"{side}_shoulder", "chest"]
        assert all(parent[a] == b for a, b in itertools.pairwise(chain))
    # URDF: knee at 1.686184 below the hip, scaled by 0.25
    assert sk.offsets[sk.joint_names.index("right_knee")] == pytest.approx([0, -0.421546, 0])


# ----------------------------------------------------------------------- PyBullet agreement


def _xyzw(q):
    return [q[1], q[2], q[3], q[0]]


@pytest.mark.parametrize("name", ["walk", "punch", "kick", "backflip"])
def test_fk_matches_pybullet(name):
    path = MOTIONS / f"humanoid3d_{name}.txt"
    poses = load_deepmimic(path)
    clip = read_deepmimic(path)
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(
            str(humanoid_urdf_path()),
            globalScaling=DEEPMIMIC_SCALE,
            useFixedBase=True,
            physicsClientId=cid,
        )
        joint_index = {
            pybullet.getJointInfo(body, i, physicsClientId=cid)[12].decode(): i
            for i in range(pybullet.getNumJoints(body, physicsClientId=cid))
        }
        # PyBullet's own y-up -> z-up pre-rotation (+90 deg about x), as in its DeepMimic demo
        y2z = pybullet.getQuaternionFromEuler([math.pi / 2, 0, 0])
        # extra points in their link frames, from the URDF's collision geometry (* 0.25)
        extra = {
            "head": ("neck", np.array([0.0, 0.7, 0.0]) * DEEPMIMIC_SCALE),
            "right_heel": (
                "right_ankle",
                np.array([0.18 - 0.354, -0.09 - 0.11, 0.0]) * DEEPMIMIC_SCALE,
            ),
            "right_toe": (
                "right_ankle",
                np.array([0.18 + 0.354, -0.09 - 0.11, 0.0]) * DEEPMIMIC_SCALE,
            ),
            "left_heel": (
                "left_ankle",
                np.array([0.18 - 0.354, -0.09 - 0.11, 0.0]) * DEEPMIMIC_SCALE,
            ),
            "left_toe": (
                "left_ankle",
                np.array([0.18 + 0.354, -0.09 - 0.11, 0.0]) * DEEPMIMIC_SCALE,
            ),
        }
        assert set(joint_index) | set(extra) == set(clip.joint_names)
        worst = 0.0
        for k in np.linspace(0, poses.frames - 1, 6).astype(int):
            base_pos, base_orn = pybullet.multiplyTransforms(
                [0, 0, 0], y2z, poses.root_position[k], _xyzw(poses.rotations["root"][k])
            )
            pybullet.resetBasePositionAndOrientation(body, base_pos, base_orn, physicsClientId=cid)
            for joint, q in poses.rotations.items():
                if joint != "root":
                    pybullet.resetJointStateMultiDof(
                        body, joint_index[joint], _xyzw(q[k]), physicsClientId=cid
                    )
            for joint, angle in poses.angles.items():
                pybullet.resetJointState(body, joint_index[joint], angle[k], physicsClientId=cid)
            frames = {
                n: pybullet.getLinkState(
                    body, i, computeForwardKinematics=True, physicsClientId=cid
                )[4:6]
                for n, i in joint_index.items()
            }
            for n in clip.joint_names:
                if n in frames:
                    expected = np.array(frames[n][0])
                else:
                    link, local = extra[n]
                    expected = np.array(
                        pybullet.multiplyTransforms(*frames[link], local, [0, 0, 0, 1])[0]
                    )
                worst = max(worst, float(np.abs(clip.joint(n)[k] - expected).max()))
        assert worst < 1e-6
    finally:
        pybullet.disconnect(cid)


def test_y_up_to_z_up_is_a_rotation():
    assert np.allclose(Y_UP_TO_Z_UP @ Y_UP_TO_Z_UP.T, np.eye(3))
    assert np.linalg.det(Y_UP_TO_Z_UP) == pytest.approx(1.0)
    assert Y_UP_TO_Z_UP @ np.array([0, 1, 0]) == pytest.approx([0, 0, 1])  # clip up -> z
    assert Y_UP_TO_Z_UP @ np.array([1, 0, 0]) == pytest.approx([1, 0, 0])  # forward stays x


# ----------------------------------------------------------------------- malformed files


def _write_frames(tmp_path, frames, name="clip.txt", loop="wrap"):
    path = tmp_path / name
    lines = ",\n".join(json.dumps(f) for f in frames)
    path.write_text(f'{{\n"Loop": "{loop}",\n"Frames":\n[\n{lines}\n]\n}}\n')
    return path


@pytest.fixture
def walk_frames():
    return json.loads(WALK.read_text())["Frames"]


def test_truncated_file(tmp_path):
    path = tmp_path / "truncated.txt"
    text = WALK.read_text()
    path.write_text(text[: len(text) // 2])
    with pytest.raises(MotionFileError, match=r"truncated\.txt: line \d+, column \d+"):
        load_deepmimic(path)


def test_wrong_frame_length(tmp_path, walk_frames):
    walk_frames[5] = walk_frames[5][:-1]
    path = _write_frames(tmp_path, walk_frames)
    with pytest.raises(
        MotionFileError, match=r"clip\.txt: frame 5 \(line 10\): has 43 numbers, expected 44"
    ):
        load_deepmimic(path)


def test_nan_value(tmp_path, walk_frames):
    path = _write_frames(tmp_path, walk_frames)
    lines = path.read_text().splitlines()
    values = lines[4 + 3].split(",")
    values[10] = " NaN"  # frame 3, index 10 = chest quaternion y
    lines[4 + 3] = ",".join(values)
    path.write_text("\n".join(lines))
    with pytest.raises(
        MotionFileError, match=r"clip\.txt: frame 3 \(line 8\), index 10 \(chest\.y\).*not finite"
    ):
        load_deepmimic(path)


def test_infinite_value(tmp_path, walk_frames):
    walk_frames[2][20] = math.inf  # json writes Infinity
    with pytest.raises(MotionFileError, match=r"frame 2 .*index 20 \(right_knee\)"):
        load_deepmimic(_write_frames(tmp_path, walk_frames))


def test_zero_quaternion(tmp_path, walk_frames):
    walk_frames[7][16:20] = [0, 0, 0, 0]
    with pytest.raises(MotionFileError, match=r"frame 7 .*right_hip quaternion.*norm 0 is zero"):
        load_deepmimic(_write_frames(tmp_path, walk_frames))


def test_far_from_unit_quaternion(tmp_path, walk_frames):
    walk_frames[1][4:8] = [3.0, 0, 0, 0]
    with pytest.raises(MotionFileError, match=r"frame 1 .*root quaternion.*norm 3"):
        load_deepmimic(_write_frames(tmp_path, walk_frames))


def test_slightly_non_unit_quaternion_is_normalised(tmp_path, walk_frames, walk):
    walk_frames[4][25:29] = [v * 1.01 for v in walk_frames[4][25:29]]
    clip = read_deepmimic(_write_frames(tmp_path, walk_frames))
    assert np.allclose(clip.positions, walk.positions, atol=1e-12)


def test_not_a_number(tmp_path, walk_frames):
    walk_frames[0][2] = "0.85"
    with pytest.raises(
        MotionFileError, match=r"frame 0 .*index 2 \(root_position\.y\).*not a number"
    ):
        load_deepmimic(_write_frames(tmp_path, walk_frames))


def test_negative_duration(tmp_path, walk_frames):
    walk_frames[3][0] = -0.03
    with pytest.raises(MotionFileError, match=r"frame 3 .*duration"):
        load_deepmimic(_write_frames(tmp_path, walk_frames))


def test_missing_frames_and_bad_loop(tmp_path, walk_frames):
    path = tmp_path / "noframes.txt"
    path.write_text('{"Loop": "wrap"}')
    with pytest.raises(MotionFileError, match=r"noframes\.txt.*Frames"):
        load_deepmimic(path)
    with pytest.raises(MotionFileError, match=r"Loop.*'sometimes'"):
        load_deepmimic(_write_frames(tmp_path, walk_frames, loop="sometimes"))


def test_missing_file(tmp_path):
    with pytest.raises(MotionFileError, match=r"nothere\.txt"):
        load_deepmimic(tmp_path / "nothere.txt")


@pytest.mark.parametrize("value", [True, None, [1.0], {"w": 1.0}])
def test_booleans_nulls_and_containers_are_not_numbers(tmp_path, walk_frames, value):
    walk_frames[3][10] = value
    with pytest.raises(
        MotionFileError, match=r"frame 3 \(line 8\), index 10 \(chest\.y\): .* is not a number"
    ):
        load_deepmimic(_write_frames(tmp_path, walk_frames))


def test_a_boolean_with_no_other_t_or_f_in_the_file(tmp_path, walk_frames):
    # "false" is the only "f" in the file (and "Loop": "wrap" has no "t")
    walk_frames[6][0] = False
    with pytest.raises(MotionFileError, match=r"frame 6 .*index 0 \(duration\): False"):
        load_deepmimic(_write_frames(tmp_path, walk_frames))


def test_integers_and_extra_fields_read_like_the_plain_clip(tmp_path, walk_frames, walk):
    walk_frames[0][1] = 0  # root x, an integer
    plain = read_deepmimic(_write_frames(tmp_path, walk_frames))
    assert np.array_equal(plain.positions, walk.positions)
    # extra fields (as in the shipped cartwheel clip) put a "t" in the text
    path = tmp_path / "extra.txt"
    path.write_text(
        json.dumps({"Loop": "wrap", "RightJoints": [3, 4], "Frames": walk_frames}, indent=1)
    )
    extra = read_deepmimic(path)
    assert np.array_equal(extra.positions, walk.positions)
    assert np.array_equal(extra.times, walk.times) and extra.frame_time == walk.frame_time


def test_the_first_bad_quaternion_in_field_order_is_reported(tmp_path, walk_frames):
    walk_frames[2][8:12] = [0, 0, 0, 0]  # chest, frame 2
    walk_frames[5][4:8] = [3.0, 0, 0, 0]  # root, frame 5: the root comes first in a frame
    with pytest.raises(MotionFileError, match=r"frame 5 .*indices 4-7 \(root quaternion"):
        load_deepmimic(_write_frames(tmp_path, walk_frames))


def test_windows_and_old_mac_line_ends_read_like_unix_ones(tmp_path, walk):
    unix = WALK.read_text()
    for end in ("\r\n", "\r"):
        path = tmp_path / "ends.txt"
        path.write_bytes(unix.replace("\n", end).encode())
        assert np.array_equal(read_deepmimic(path).positions, walk.positions)
        # and a truncated one is reported on the same line and column
        path.write_bytes(unix[: len(unix) // 2].replace("\n", end).encode())
        with pytest.raises(MotionFileError) as crlf:
            load_deepmimic(path)
        path.write_text(unix[: len(unix) // 2])
        with pytest.raises(MotionFileError) as lf:
            load_deepmimic(path)
        assert str(crlf.value) == str(lf.value)


def test_unreadable_files(tmp_path):
    with pytest.raises(MotionFileError, match=r"cannot read DeepMimic clip: .*Is a directory"):
        load_deepmimic(tmp_path)
    bad = tmp_path / "latin1.txt"
    bad.write_bytes('{"Loop": "wrap", "Frames": [] } \xe9'.encode("latin-1"))
    with pytest.raises(MotionFileError, match=r"latin1\.txt: cannot read .*utf-8"):
        load_deepmimic(bad)
