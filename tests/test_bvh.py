"""BVH reader: positions against hand arithmetic, rotation order, axes, malformed files.

Also the MotionClip helpers (bone lengths, resampling), on clips with known numbers.

Rotations by +90 degrees used below, on a vector (x, y, z):
    Rx: (x, y, z) -> (x, -z, y)    Ry: (x, y, z) -> (z, y, -x)    Rz: (x, y, z) -> (-y, x, z)
"""

from __future__ import annotations

import numpy as np
import pytest

from bodymap.errors import ConfigError, MotionFileError, UnknownNameError
from bodymap.motion import MotionClip, read_bvh
from bodymap.motion.bvh import load_bvh
from bodymap.motion.skeleton import Skeleton, axes_matrix, quat_multiply, quat_rotate

# hips (root, 6 channels) -> spine -> neck -> End Site (head top); hips -> leg -> End Site (foot)
HIERARCHY = """\
HIERARCHY
ROOT hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT spine
  {
    OFFSET 0 0 10
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT neck
    {
      OFFSET 0 0 20
      CHANNELS 3 {order}
      End Site
      {
        OFFSET 0 5 0
      }
    }
  }
  JOINT leg
  {
    OFFSET 0 -8 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 0 -40
    }
  }
}
"""
NAMES = ("hips", "spine", "neck", "neck_end", "leg", "leg_end")


def write_bvh(tmp_path, rows, order="Zrotation Xrotation Yrotation", frame_time=0.1, name="t.bvh"):
    text = HIERARCHY.replace("{order}", order)
    text += f"MOTION\nFrames: {len(rows)}\nFrame Time: {frame_time}\n"
    text += "".join(" ".join(str(v) for v in row) + "\n" for row in rows)
    path = tmp_path / name
    path.write_text(text)
    return path


def row(root_pos=(0, 0, 0), hips=(0, 0, 0), spine=(0, 0, 0), neck=(0, 0, 0), leg=(0, 0, 0)):
    return [*root_pos, *hips, *spine, *neck, *leg]


def test_rest_pose_is_sum_of_offsets(tmp_path):
    path = write_bvh(tmp_path, [row(root_pos=(1, 2, 100))])
    clip = read_bvh(path, up="z", forward="x")  # z-up file: no change of axes
    assert clip.joint_names == NAMES
    assert clip.parents == (-1, 0, 1, 2, 0, 4)
    expected = [
        [1, 2, 100],  # hips: the position channels
        [1, 2, 110],  # spine: + (0, 0, 10)
        [1, 2, 130],  # neck: + (0, 0, 20)
        [1, 7, 130],  # neck end: + (0, 5, 0)
        [1, -6, 100],  # leg: hips + (0, -8, 0)
        [1, -6, 60],  # leg end: + (0, 0, -40)
    ]
    assert clip.positions[0] == pytest.approx(np.array(expected, dtype=float))


def test_rotations_hand_computed(tmp_path):
    # frame 0: hips Zrotation 90; frame 1: spine Xrotation 90 and leg Yrotation 90
    rows = [row(hips=(90, 0, 0)), row(spine=(0, 90, 0), leg=(0, 0, 90))]
    clip = read_bvh(write_bvh(tmp_path, rows), up="z", forward="x")
    # frame 0: Rz90 turns every offset about the hips: (0,0,10) stays, (0,5,0) -> (-5,0,0),
    # (0,-8,0) -> (8,0,0), (0,0,-40) stays
    expected0 = [[0, 0, 0], [0, 0, 10], [0, 0, 30], [-5, 0, 30], [8, 0, 0], [8, 0, -40]]
    # frame 1: spine's Rx90 moves what hangs below it: neck offset (0,0,20) -> (0,-20,0),
    # neck end (0,5,0) -> (0,0,5); leg's Ry90 takes the foot (0,0,-40) -> (-40,0,0)
    expected1 = [[0, 0, 0], [0, 0, 10], [0, -20, 10], [0, -20, 15], [0, -8, 0], [-40, -8, 0]]
    assert clip.positions[0] == pytest.approx(np.array(expected0, dtype=float))
    assert clip.positions[1] == pytest.approx(np.array(expected1, dtype=float))


def test_rotation_order_matters(tmp_path):
    # the same numbers "90 90 0" under two declared orders, acting on the neck's end (0, 5, 0):
    #   ZXY: R = Rz90 @ Rx90 @ Ry0: Rx90 (0,5,0) = (0,0,5); Rz90 (0,0,5) = (0,0,5)
    #   XZY: R = Rx90 @ Rz90 @ Ry0: Rz90 (0,5,0) = (-5,0,0); Rx90 (-5,0,0) = (-5,0,0)
    neck_at = np.array([0.0, 0.0, 30.0])
    rows = [row(neck=(90, 90, 0))]
    zxy = read_bvh(write_bvh(tmp_path, rows, "Zrotation Xrotation Yrotation", name="a.bvh"), up="z")
    xzy = read_bvh(write_bvh(tmp_path, rows, "Xrotation Zrotation Yrotation", name="b.bvh"), up="z")
    assert zxy.joint("neck_end")[0] == pytest.approx(neck_at + [0, 0, 5])
    assert xzy.joint("neck_end")[0] == pytest.approx(neck_at + [-5, 0, 0])
    # a reader that composed the channels in reverse (Ry @ Rx @ Rz for ZXY) would give
    # Rx90 (Rz90 (0,5,0)) = (-5,0,0) for the first file: the first assert catches it


def test_xyz_order_with_three_angles(tmp_path):
    # XYZ "90 90 90" on (0,5,0): Rz90 -> (-5,0,0); Ry90 -> (0,0,5); Rx90 -> (0,-5,0)
    clip = read_bvh(
        write_bvh(tmp_path, [row(neck=(90, 90, 90))], "Xrotation Yrotation Zrotation"), up="z"
    )
    assert clip.joint("neck_end")[0] == pytest.approx([0, -5, 30])


def test_unit_scale_and_y_up_conversion(tmp_path):
    # a y-up file facing +z (the default): file (x, y, z) -> bodymap (z, x, y)
    path = write_bvh(tmp_path, [row(root_pos=(3, 90, -1))])
    clip = read_bvh(path, scale=0.01)
    # hips at file (3, 90, -1) cm -> bodymap (-0.01, 0.03, 0.90) m
    assert clip.joint("hips")[0] == pytest.approx([-0.01, 0.03, 0.90])
    # the file's "up" offset (0, 5, 0) of the neck end becomes +z, its "forward" z becomes x
    assert clip.joint("neck_end")[0] - clip.joint("neck")[0] == pytest.approx([0, 0, 0.05])
    assert clip.joint("spine")[0] - clip.joint("hips")[0] == pytest.approx([0.10, 0, 0])
    # the file's +x (left of a y-up, +z-facing body) is bodymap's left, +y
    assert axes_matrix("y", "z") @ np.array([1.0, 0, 0]) == pytest.approx([0, 1, 0])


def test_axes_matrix_is_proper_rotation():
    for up, fwd in [("y", "x"), ("y", "z"), ("y", "-z"), ("z", "x"), ("-y", "x"), ("x", "y")]:
        r = axes_matrix(up, fwd)
        assert np.allclose(r @ r.T, np.eye(3)) and np.linalg.det(r) == pytest.approx(1.0)
        up_vec = np.eye(3)["xyz".index(up[-1])] * (-1 if up.startswith("-") else 1)
        assert r @ up_vec == pytest.approx([0, 0, 1])
    with pytest.raises(ConfigError, match="perpendicular"):
        axes_matrix("y", "-y")
    with pytest.raises(ConfigError, match="not one of"):
        axes_matrix("w", "x")


def test_non_root_position_channels_replace_offset(tmp_path):
    text = """HIERARCHY
ROOT a
{
  OFFSET 7 7 7
  CHANNELS 3 Xposition Yposition Zposition
  JOINT b
  {
    OFFSET 1 0 0
    CHANNELS 4 Yposition Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 2 0 0
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.5
0 0 0 3 90 0 0
"""
    path = tmp_path / "pos.bvh"
    path.write_text(text)
    clip = read_bvh(path, up="z")
    # a: channels replace the offset -> (0,0,0); b: offset (1,0,0) with y replaced by 3
    # -> (1,3,0); end: b + Rz90 (2,0,0) = (1,3,0) + (0,2,0)
    assert clip.positions[0] == pytest.approx(
        np.array([[0, 0, 0], [1, 3, 0], [1, 5, 0]], dtype=float)
    )
    assert clip.frame_time == 0.5


def test_end_sites_can_be_dropped(tmp_path):
    clip = read_bvh(write_bvh(tmp_path, [row()]), up="z", end_sites=False)
    assert clip.joint_names == ("hips", "spine", "neck", "leg")
    assert clip.parents == (-1, 0, 1, 0)


def test_times(tmp_path):
    clip = read_bvh(write_bvh(tmp_path, [row()] * 4, frame_time=0.25), up="z")
    assert clip.frames == 4
    assert clip.times == pytest.approx([0, 0.25, 0.5, 0.75])
    assert clip.duration == pytest.approx(0.75)


# ----------------------------------------------------------------------- MotionClip helpers


def test_bone_lengths(tmp_path):
    rows = [row(), row(hips=(30, 40, 50), spine=(10, 20, 30), neck=(5, 6, 7), leg=(80, 0, 10))]
    clip = read_bvh(write_bvh(tmp_path, rows), up="z", scale=0.01)
    lengths = clip.bone_lengths()
    assert clip.bone_names == (
        "hips->spine",
        "spine->neck",
        "neck->neck_end",
        "hips->leg",
        "leg->leg_end",
    )
    assert lengths == pytest.approx(np.array([[0.10, 0.20, 0.05, 0.08, 0.40]] * 2))


def _line_clip():
    # one joint moving 1 m/s along x, a child 1 m above it; frames at 0, 0.5, 1.0 s
    pos = np.array(
        [[[0, 0, 0], [0, 0, 1]], [[0.5, 0, 0], [0.5, 0, 1]], [[1, 0, 0], [1, 0, 1]]], dtype=float
    )
    return MotionClip(("a", "b"), (-1, 0), pos, np.array([0.0, 0.5, 1.0]), 0.5)


def test_resample():
    clip = _line_clip()
    fine = clip.resample(0.1)
    assert fine.frames == 11 and fine.frame_time == 0.1
    assert fine.times == pytest.approx(np.linspace(0, 1, 11))
    assert fine.joint("a")[:, 0] == pytest.approx(np.linspace(0, 1, 11))
    assert fine.joint("b")[:, 2] == pytest.approx(np.ones(11))
    coarse = clip.resample(0.4)  # 0, 0.4, 0.8: the last frame is not reached
    assert coarse.joint("a")[:, 0] == pytest.approx([0, 0.4, 0.8])
    assert clip.resample(0.5).isclose(clip)


def test_resample_rejects_bad_dt():
    with pytest.raises(ConfigError):
        _line_clip().resample(0.0)


def test_unknown_joint_lists_names():
    with pytest.raises(UnknownNameError, match="valid joints: a, b"):
        _line_clip().joint("c")


# ----------------------------------------------------------------------- malformed files


def _broken(tmp_path, old, new, rows=None):
    path = write_bvh(tmp_path, rows or [row(), row()])
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    return path


def test_missing_brace(tmp_path):
    path = _broken(tmp_path, "JOINT spine\n  {\n", "JOINT spine\n")
    with pytest.raises(
        MotionFileError, match=r"t\.bvh: line 7: expected '\{' after joint 'spine', found 'OFFSET'"
    ):
        load_bvh(path)


def test_unknown_channel(tmp_path):
    old = "CHANNELS 3 Zrotation Xrotation Yrotation\n    JOINT neck"
    path = _broken(tmp_path, old, old.replace("Xrotation", "Wrotation"))
    with pytest.raises(MotionFileError, match=r"line 9: unknown channel 'Wrotation' of 'spine'"):
        load_bvh(path)


def test_bad_offset(tmp_path):
    path = _broken(tmp_path, "OFFSET 0 -8 0", "OFFSET 0 x 0")
    with pytest.raises(MotionFileError, match=r"line 22: OFFSET of 'leg'.*'x' is not a number"):
        load_bvh(path)


def test_wrong_row_length(tmp_path):
    path = write_bvh(tmp_path, [row(), row()[:-1]])
    with pytest.raises(
        MotionFileError, match=r"t\.bvh: line 34: frame 1 has 14 values, expected 15"
    ):
        load_bvh(path)


def test_non_number_and_nan_in_motion(tmp_path):
    bad = row()
    bad[4] = "abc"
    with pytest.raises(
        MotionFileError, match=r"line 33: frame 0, value 5 \(hips\.Xrotation\): 'abc'"
    ):
        load_bvh(write_bvh(tmp_path, [bad]))
    bad[4] = "nan"
    with pytest.raises(MotionFileError, match=r"line 33: frame 0, value 5 .*not finite"):
        load_bvh(write_bvh(tmp_path, [bad]))


def test_truncated_motion(tmp_path):
    path = write_bvh(tmp_path, [row()] * 3)
    path.write_text(path.read_text().replace("Frames: 3", "Frames: 5"))
    with pytest.raises(MotionFileError, match=r"line 35: file ends after 3 of 5 frames"):
        load_bvh(path)


def test_extra_rows(tmp_path):
    path = write_bvh(tmp_path, [row()] * 3)
    path.write_text(path.read_text().replace("Frames: 3", "Frames: 2"))
    with pytest.raises(MotionFileError, match=r"line 35: more motion rows than 'Frames: 2'"):
        load_bvh(path)


def test_truncated_hierarchy(tmp_path):
    path = tmp_path / "cut.bvh"
    text = HIERARCHY.replace("{order}", "Zrotation Xrotation Yrotation")
    path.write_text(text[: text.index("JOINT leg")])
    with pytest.raises(
        MotionFileError, match=r"cut\.bvh: line \d+: file ends inside the HIERARCHY"
    ):
        load_bvh(path)


def test_bad_motion_header(tmp_path):
    with pytest.raises(MotionFileError, match=r"line 32: Frame Time: -0.1 s is out of range; expected 0.0001..1 s"):
        load_bvh(write_bvh(tmp_path, [row()], frame_time=-0.1))
    path = _broken(tmp_path, "Frames: 2", "Frames: two")
    with pytest.raises(MotionFileError, match=r"line 31: Frames: 'two' is not an integer"):
        load_bvh(path)


def test_second_root_rejected(tmp_path):
    path = _broken(tmp_path, "MOTION", "ROOT other\n{\n OFFSET 0 0 0\n}\nMOTION")
    with pytest.raises(MotionFileError, match=r"line 30: a second ROOT"):
        load_bvh(path)


# --------------------------------------------------------------------------- skeleton FK


def _forward_joint_by_joint(skeleton, root_position, rotations, translations=None):
    """Skeleton.forward's definition, one joint after the other with the quaternion helpers."""
    n = len(skeleton.joint_names)
    pos = np.empty((len(root_position), n, 3))
    world = np.empty((len(root_position), n, 4))
    pos[:, 0], world[:, 0] = root_position, rotations[:, 0]
    for j in range(1, n):
        p = skeleton.parents[j]
        local = skeleton.offsets[j] if translations is None else translations[:, j]
        pos[:, j] = pos[:, p] + quat_rotate(world[:, p], local)
        world[:, j] = quat_multiply(world[:, p], rotations[:, j])
    return pos


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_forward_gives_the_numbers_of_joint_by_joint_fk(seed):
    # all joints of a tree depth at once: the same arithmetic, so exactly the same numbers
    rng = np.random.default_rng(seed)
    n, t = 17, 23
    parents = (-1,) + tuple(int(rng.integers(0, j)) for j in range(1, n))
    skeleton = Skeleton(tuple(f"j{j}" for j in range(n)), parents, rng.normal(size=(n, 3)))
    q = rng.normal(size=(t, n, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    root = rng.normal(size=(t, 3))
    moved = rng.normal(size=(t, n, 3))
    assert np.array_equal(skeleton.forward(root, q), _forward_joint_by_joint(skeleton, root, q))
    assert np.array_equal(
        skeleton.forward(root, q, moved), _forward_joint_by_joint(skeleton, root, q, moved)
    )
    single = Skeleton(("only",), (-1,), np.zeros((1, 3)))
    assert np.array_equal(single.forward(root, q[:, :1]), root[:, None])
