"""Effects (paper Sec. III's third aspect): map pairs, targets, metric, contact labels."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bodymap.bodies import get_body
from bodymap.correspondence import Correspondence
from bodymap.effects import EffectPair, parse_effects, source_contacts
from bodymap.effects.metric import effect_distances, effect_metric, relative_positions
from bodymap.effects.positions import frame_positions
from bodymap.effects.targets import chain_scale, effect_targets
from bodymap.errors import ConfigError, CorrespondenceError, UnknownNameError
from bodymap.motion.perception.clips import ClipPlacement
from bodymap.motion.scripted import Demonstration
from bodymap.robot import Robot
from bodymap.sim.urdf_file import urdf_for


# ---------------------------------------------------------------------------- the metric
def test_the_metric_by_hand_on_two_points():
    # two pairs: (3, 4, 0) and (0, 0, 12) off their targets: distances 5 and 12
    x = np.array([[[3.0, 4.0, 0.0], [1.0, 1.0, 13.0]]])
    t = np.array([[[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]])
    w = np.array([2.0, 0.5])
    assert effect_distances(x, t)[0].tolist() == [5.0, 12.0]
    assert effect_metric(x, t, w)[0] == pytest.approx(2 * 5 + 0.5 * 12)  # L1, the paper's
    assert effect_metric(x, t, w, p=2)[0] == pytest.approx(math.sqrt(2 * 25 + 0.5 * 144))
    assert effect_metric(x, t, w, p=math.inf)[0] == pytest.approx(max(2 * 5, 0.5 * 12))
    # a pair of weight 0 counts zero (the eps rule's analogue)
    assert effect_metric(x, t, np.array([0.0, 1.0]))[0] == pytest.approx(12.0)


def test_relative_positions_are_invariant_to_the_root_heading():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(5, 4, 3))
    root = rng.normal(size=(5, 3))
    yaw = rng.uniform(-3, 3, size=5)
    a = relative_positions(x, root, yaw)
    # the same body turned by 0.7 rad about z around the origin and moved: same relative
    turn = 0.7
    c, s = math.cos(turn), math.sin(turn)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    shift = np.array([2.0, -1.0, 0.3])
    b = relative_positions(x @ R.T + shift, root @ R.T + shift, yaw + turn)
    np.testing.assert_allclose(a, b, atol=1e-12)


# ---------------------------------------------------------------------------- the file
def test_effect_pairs_round_trip_through_a_map_file(tmp_path):
    C = Correspondence.identity(get_body("humanoid"))
    pairs = parse_effects([{"point": "LK", "frame": "LAn_theta_link"},
                           {"point": "root", "frame": "waist", "weight": 2.0, "scale": 0.5},
                           {"point": "LE", "frame": "LW_theta_link", "contact": "RK"}])
    assert pairs[0] == EffectPair("LK", "LAn_theta_link", 1.0, None, "LK")  # a foot: itself
    assert pairs[1].contact is None and pairs[1].scale == 0.5
    C = Correspondence(C.matrix, C.rows, C.columns, C.demonstrator, C.imitator, "id",
                       C.offset, pairs)
    C.save(tmp_path / "m.toml")
    back = Correspondence.load(tmp_path / "m.toml")
    assert back == C and back.effects == pairs


@pytest.mark.parametrize("entry, match", [
    ({"point": "LK"}, "'frame' must be a non-empty name"),
    ({"point": "LK", "frame": "a", "weight": -1}, "weight = -1"),
    ({"point": "LK", "frame": "a", "scale": 0}, "scale = 0"),
    ({"point": "LK", "frame": "a", "size": 1}, "unknown key 'size'"),
])
def test_bad_effect_entries_name_what_is_wrong(entry, match):
    with pytest.raises(CorrespondenceError, match=match):
        parse_effects([entry])


def test_a_frame_follows_one_point():
    with pytest.raises(CorrespondenceError, match="already follows"):
        parse_effects([{"point": "LK", "frame": "a"}, {"point": "RK", "frame": "a"}])
    with pytest.raises(CorrespondenceError, match="array of tables"):
        parse_effects({"point": "LK"})


# ---------------------------------------------------------------------------- targets
@pytest.fixture(scope="module")
def humanoid_rig():
    body = get_body("humanoid")
    return body, Robot.from_urdf(urdf_for(body), dof_names=body.dof_names)


# each segment's tip is the origin of its child's joint link in the exported rig
_TIPS = {"LH": "LK_theta_link", "LK": "LAn_theta_link", "LS": "LE_theta_link",
         "LE": "LW_theta_link", "RH": "RK_theta_link", "RK": "RAn_theta_link",
         "torso": "head_theta_link", "root": "waist"}


def test_identity_map_of_a_body_onto_itself_has_zero_effect_error(humanoid_rig):
    body, robot = humanoid_rig
    pairs = tuple(EffectPair(p, f) for p, f in _TIPS.items())
    rng = np.random.default_rng(0)
    S = rng.uniform(body.lower, body.upper, size=(6, body.n_dofs))
    demo = Demonstration(body, S, 0.05)
    et = effect_targets(pairs, demo, robot, body.rest_state(), None)
    # (the URDF file holds its lengths to 1e-8 m)
    np.testing.assert_allclose(et.scales[:-1], 1.0, atol=1e-7)  # equal limbs
    # the rig in the demonstrator's states: its frames are where the targets are
    x, root, yaw = frame_positions(robot, S, None, et.frames)
    np.testing.assert_allclose(x, et.absolute, atol=1e-7)
    assert np.abs(effect_metric(relative_positions(x, root, yaw), et.relative,
                                et.weights)).max() < 1e-6


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_targets_follow_the_formula_by_hand(humanoid_rig):
    body, robot = humanoid_rig
    pairs = (EffectPair("LK", "LAn_theta_link", scale=0.5), EffectPair("root", "waist"))
    S = np.zeros((3, body.n_dofs))
    S[1, body.dof_index("LH.theta")] = -0.4  # the left thigh swung forward
    heading = np.array([0.0, 0.0, math.pi / 2])  # at frame 2 the human has turned left
    rest = body.tips_rigid(body.rest_state())[0]
    root = np.array([[0.0, 0, 0.0], [1.0, 0, 0.0], [2.0, 1.0, 0.0]]) - [0, 0, rest[:, 2].min()]
    fk = body.tips_rigid(S)
    # a clip of a human the paper body's size: its markers where the body's FK puts them
    tips = {seg: np.array([root[t] + _rz(heading[t]) @ fk[t, body.segment_index(seg)]
                           for t in range(3)]) for seg in ("LK", "RK", "LAn", "RAn")}
    et = effect_targets(pairs, Demonstration(body, S, 0.1), robot, body.rest_state(), None,
                        ClipPlacement(root, heading, tips))
    waist = robot.frame_position("waist")
    stand = robot.frame_position("LAn_theta_link") - waist  # (the rig's heading is 0)
    np.testing.assert_allclose(et.root, np.tile(waist, (3, 1)))  # mounted: it stays
    np.testing.assert_allclose(et.relative[0, 0], stand, atol=1e-12)  # rest -> standing
    np.testing.assert_allclose(et.absolute[0, 0], waist + stand, atol=1e-12)
    # frame 1: the ankle moved by d in the heading frame; the target by d / 2
    d = fk[1, body.segment_index("LK")] - fk[0, body.segment_index("LK")]
    np.testing.assert_allclose(et.relative[1, 0], stand + 0.5 * d, atol=1e-12)
    # frame 2: the human turned by 90 deg at rest: the relative target does not move, the
    # absolute one turns with the heading about the (fixed) root
    np.testing.assert_allclose(et.heading, heading)
    np.testing.assert_allclose(et.relative[2, 0], stand, atol=1e-12)
    np.testing.assert_allclose(et.absolute[2, 0], waist + _rz(math.pi / 2) @ stand, atol=1e-12)
    # the demonstrator's own points, recorded unscaled
    np.testing.assert_allclose(et.source[:, 0], tips["LK"], atol=1e-12)


def test_a_free_robot_travels_by_the_ratio_of_root_heights(humanoid_rig):
    body, _ = humanoid_rig
    robot = Robot.from_urdf(urdf_for(body), floating_base=True, dof_names=body.dof_names)
    S = np.zeros((2, body.n_dofs))
    root = np.array([[0.0, 0, 0.9], [1.0, 0.0, 0.9]])
    tips = {"LK": root - [0, -0.1, 0.85], "RK": root - [0, 0.1, 0.85]}
    base = np.array([0.0, 0, 0.45, 0, 0, 0, 1])  # the robot's root half as high
    tips["LK"][1, 2] += 0.2  # the left foot lifted at frame 1: no foot is a stance one twice
    et = effect_targets((EffectPair("root", "waist"),), Demonstration(body, S, 0.1), robot,
                        body.rest_state(), base, ClipPlacement(root, np.zeros(2), tips))
    # the clip's ground is its lowest foot (5 cm under the feet here): the root stands
    # 0.85 m above it; the robot's 0.45 m
    assert et.root_scale == pytest.approx(0.45 / 0.85)
    np.testing.assert_allclose(et.root[1] - et.root[0], [0.45 / 0.85, 0, 0], atol=1e-12)


def test_unknown_points_and_frames_are_refused(humanoid_rig):
    body, robot = humanoid_rig
    demo = Demonstration(body, np.zeros((2, body.n_dofs)), 0.1)
    with pytest.raises(UnknownNameError, match="effect point"):
        effect_targets((EffectPair("hand", "waist"),), demo, robot, body.rest_state(), None)
    with pytest.raises(UnknownNameError, match="link"):
        effect_targets((EffectPair("LK", "no_link"),), demo, robot, body.rest_state(), None)


def test_the_default_scale_is_the_ratio_of_the_limbs(humanoid_rig):
    body, robot = humanoid_rig
    # the rig's own limbs: 1; the thigh and shank 0.43 + 0.43 against the same
    assert chain_scale(body, "LK", robot, "LAn_theta_link") == pytest.approx(1.0)
    assert chain_scale(body, "root", robot, "waist") == 1.0


# ---------------------------------------------------------------------------- contacts
def test_contacts_follow_height_and_speed_with_hysteresis():
    dt = 0.1
    z = np.array([0.0, 0.0, 0.04, 0.08, 0.2, 0.05, 0.04, 0.02, 0.0, 0.0])
    x = np.zeros(10)
    p = np.stack([x, x, z], axis=1)[:, None, :]
    c = source_contacts(p, dt)[:, 0]
    # on the ground; 4 cm up is still a stance (under height_off); 8 cm lifts it; coming
    # down it lands only under 3 cm (5 and 4 cm do not)
    assert c.tolist() == [True, True, True, False, False, False, False, True, True, True]
    # a foot sliding fast on the ground is not a stance foot
    slide = np.stack([np.arange(10) * 0.1, x, x], axis=1)[:, None, :]  # 1 m/s
    assert not source_contacts(slide, dt).any()


def test_contact_options_are_checked():
    p = np.zeros((3, 1, 3))
    with pytest.raises(ConfigError, match="land <= lift"):
        source_contacts(p, 0.1, height=0.1, height_off=0.05)
    with pytest.raises(ConfigError, match="dt="):
        source_contacts(p, 0.0)


# ---------------------------------------------------------------------------- limbs
def test_limb_angles_by_hand():
    from bodymap.effects.limbs import limb_angles, limb_base

    body = get_body("humanoid")
    assert limb_base(body, "LK") == "LH" and limb_base(body, "LH") == "LPv"
    assert limb_base(body, "LS") == "LCl" and limb_base(body, "torso") == "root"
    names = ["LH->knee", "LK->ankle"]
    # the human's shank straight down; the robot's 30 deg forward, and the robot faces +y
    src = np.array([[[0.0, 0.0, 0.5], [0.0, 0.0, 0.0]]])
    s30 = math.sin(math.radians(30))
    c30 = math.cos(math.radians(30))
    pos = np.array([[[0.0, 0.0, 0.5], [0.0, 0.4 * s30, 0.5 - 0.4 * c30]]])  # forward = +y
    ang = limb_angles(body, names, src, np.zeros(1), pos, np.array([math.pi / 2]))
    assert set(ang) == {"left shank"}  # the thigh's base (LPv) is not paired
    assert ang["left shank"][0] == pytest.approx(30.0)
