"""The faster forms of reading and perceiving a clip give exactly the numbers of the plain ones.

``read_deepmimic`` builds the humanoid's local rotations straight from the parsed frames
(not through :class:`DeepMimicPoses`' dicts), and ``clip_to_demonstration`` reads the marker
directions in body order through a plan cached per body, marker map contents and joint tree:
both must equal, bit for bit, what the public step-by-step functions give.
"""

from pathlib import Path

import numpy as np
import pybullet_data
import pytest

from bodymap.bodies import humanoid, v_body
from bodymap.errors import ConfigError
from bodymap.motion.deepmimic import (
    Y_UP_TO_Z_UP,
    deepmimic_positions,
    load_deepmimic,
    read_deepmimic,
)
from bodymap.motion.perception import (
    MarkerMap,
    clip_to_demonstration,
    deepmimic_humanoid_map,
    deepmimic_v_map,
    marker_directions,
)

MOTIONS = Path(pybullet_data.getDataPath()) / "data" / "motions"
CLIPS = ("humanoid3d_walk.txt", "humanoid3d_backflip.txt", "humanoid3d_spinkick.txt")


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal bit for bit (signed zeros included)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("name", CLIPS)
def test_read_deepmimic_equals_load_then_forward_kinematics(name):
    clip = read_deepmimic(MOTIONS / name)
    poses = load_deepmimic(MOTIONS / name)
    assert _same(clip.positions, deepmimic_positions(poses) @ Y_UP_TO_Z_UP.T)
    assert _same(clip.times, poses.times)
    assert clip.loop == poses.loop


@pytest.mark.parametrize("name", CLIPS)
def test_perceived_directions_equal_marker_directions(name):
    clip = read_deepmimic(MOTIONS / name)
    for body, mm in ((humanoid(), deepmimic_humanoid_map()), (v_body(), deepmimic_v_map())):
        for _ in range(2):  # the second time through the cached plan
            seen = clip_to_demonstration(clip, body, mm, fk="rigid")
            ref = marker_directions(clip, mm)
            assert list(seen.directions) == list(ref)
            for s in ref:
                assert _same(seen.directions[s], ref[s])


def test_see_plan_follows_the_map_contents():
    clip = read_deepmimic(MOTIONS / CLIPS[0])
    body = humanoid()
    full = deepmimic_humanoid_map()
    first = clip_to_demonstration(clip, body, full, fk="rigid")
    # a new map object with other contents: not the cached plan of the first
    arms = full.only(["LS", "LE", "RS", "RE"])
    part = clip_to_demonstration(clip, body, arms, fk="rigid")
    assert list(part.directions) == ["LS", "LE", "RS", "RE"]
    for s in part.directions:
        assert _same(part.directions[s], first.directions[s])
    swapped = MarkerMap("swapped", {"LS": ("left_elbow", "left_shoulder")}, full.heading)
    flipped = clip_to_demonstration(clip, body, swapped, fk="rigid")
    assert np.array_equal(flipped.directions["LS"], -first.directions["LS"])
    bad = MarkerMap("bad", {"LS": ("left_shoulder", {"left_elbow": 0.5, "left_wrist": 0.4})})
    for _ in range(2):
        with pytest.raises(ConfigError, match="must sum to 1"):
            clip_to_demonstration(clip, body, bad, fk="rigid")
