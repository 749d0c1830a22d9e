"""Marker perception (Sec. VI-A, footnote 8): FK inversion, hand-worked "V", real mocap."""

import math
from pathlib import Path

import numpy as np
import pybullet_data
import pytest

from bodymap.bodies import BUILTIN_BODIES, humanoid, v_body
from bodymap.body import direction, rot_y, rot_z
from bodymap.errors import ConfigError, ShapeError, UnknownNameError
from bodymap.motion import read_deepmimic
from bodymap.motion.perception import (
    MarkerMap,
    body_directions,
    clip_to_demonstration,
    deepmimic_humanoid_map,
    deepmimic_v_map,
    heading_yaw,
    marker_directions,
    perceive,
)
from bodymap.motion.perception.frames import _perceive_frames
from bodymap.motion.perception.inversion import _directions_array
from bodymap.motion.skeleton import MotionClip

MOTIONS = Path(pybullet_data.getDataPath()) / "data" / "motions"
FKS = ("paper", "rigid")
D = math.radians


def _max_gap(a: dict, b: dict) -> float:
    return max(
        float(np.abs(a[k] / np.linalg.norm(a[k], axis=1, keepdims=True) - b[k]).max()) for k in a
    )


# --------------------------------------------------------------------------- round trips


@pytest.mark.parametrize("fk", FKS)
@pytest.mark.parametrize("name", sorted(BUILTIN_BODIES))
def test_fk_then_perception_gives_back_the_directions(name, fk):
    body = BUILTIN_BODIES[name]()
    rng = np.random.default_rng(7)
    states = rng.uniform(body.lower, body.upper, size=(60, body.n_dofs))
    dirs = body_directions(body, states, fk)
    got, info = perceive(body, dirs, fk)
    assert body.within_limits(got)
    assert info.clipped_dof_frames == 0 and info.max_residual < 1e-9
    assert _max_gap(dirs, body_directions(body, got, fk)) < 1e-9


@pytest.mark.parametrize("fk", FKS)
@pytest.mark.parametrize("name", ["humanoid", "v"])
def test_perception_recovers_the_state_itself(name, fk):
    # Frame by frame, with the true state as "previous": among the angle pairs giving the same
    # directions the nearest is the original one, so the state comes back exactly.
    body = BUILTIN_BODIES[name]()
    rng = np.random.default_rng(11)
    states = rng.uniform(body.lower, body.upper, size=(30, body.n_dofs))
    dirs = body_directions(body, states, fk)
    for f in range(len(states)):
        got, _ = perceive(body, {k: v[f] for k, v in dirs.items()}, fk, initial=states[f])
        np.testing.assert_allclose(got[0], states[f], atol=1e-9)


@pytest.mark.parametrize("fk", FKS)
@pytest.mark.parametrize("name", ["humanoid", "v"])
def test_a_smooth_motion_from_rest_is_recovered_by_continuity(name, fk):
    # Each DOF goes rest -> random in-range goal -> rest at its own rate (in range: the
    # range holds both 0 and the goal). Perceived with no hint but the previous frame, the
    # state is the original wherever theta is defined (not at a Phi = +-90 pole).
    body = BUILTIN_BODIES[name]()
    rng = np.random.default_rng(3)
    goal = rng.uniform(body.lower, body.upper)
    omega = rng.uniform(0.5, 1.5, body.n_dofs)
    t = np.linspace(0.0, 2.0 * math.pi, 400)
    states = goal * 0.5 * (1.0 - np.cos(np.outer(t, omega)))
    dirs = body_directions(body, states, fk)
    got, info = perceive(body, dirs, fk)
    assert info.max_residual < 1e-9
    defined = ~info.held
    np.testing.assert_allclose(got[defined], states[defined], atol=1e-7)
    assert defined[1:].all()  # only frame 0 (rest) sits exactly at a pole


def test_a_pole_keeps_the_previous_theta():
    # Paper FK: the humanoid's left arm hangs at Phi = -90 at rest, where LS.theta is
    # undefined; straight down again after a swing, theta stays where the swing left it.
    body = humanoid()
    swing = body.state({"LS.theta": D(-40), "LS.phi": D(30)})
    down = body.state({"LS.theta": D(-40)})  # phi = 0: straight down, any theta
    dirs = body_directions(body, np.array([swing, body.rest_state()]), "paper", ["LS"])
    dirs = {"LS": np.concatenate([dirs["LS"], dirs["LS"][1:]])}  # swing, down, down
    got, info = perceive(body, dirs, "paper")
    j = body.dof_index("LS.theta")
    np.testing.assert_allclose(got[:, j], D(-40), atol=1e-12)
    np.testing.assert_allclose(got[1:], [down, down], atol=1e-12)
    assert info.held[:, j].tolist() == [False, True, True]


@pytest.mark.parametrize("fk", FKS)
def test_segment_lengths_varying_in_the_data_do_not_change_the_angles(fk):
    body = humanoid()
    rng = np.random.default_rng(5)
    states = rng.uniform(body.lower, body.upper, size=(40, body.n_dofs))
    dirs = body_directions(body, states, fk)
    scaled = {k: v * rng.uniform(0.2, 5.0, size=(len(v), 1)) for k, v in dirs.items()}
    a, _ = perceive(body, dirs, fk)
    b, _ = perceive(body, scaled, fk)
    np.testing.assert_allclose(a, b, atol=1e-12)


def test_segments_not_given_stay_at_rest():
    body = humanoid()
    st, info = perceive(body, {"LS": [1.0, 0.0, -1.0]}, "rigid")
    moved = {body.dof_index("LS.theta"), body.dof_index("LS.phi")}
    rest = body.rest_state()
    assert all(st[0, j] == rest[j] for j in range(body.n_dofs) if j not in moved)
    assert info.segments == ("LS",)
    # rigid: the left arm's mount turns x down and z to the left, so forward-down is
    # theta = -45 (negative is forward), phi = 0
    np.testing.assert_allclose(st[0, sorted(moved)], [D(-45), 0.0], atol=1e-12)


# --------------------------------------------------------------------------- hand-worked "V"


@pytest.mark.parametrize("fk", FKS)
def test_v_left_marker_45_degrees_up_to_the_left(fk):
    # The left hand marker at (0, 0.3, 0.3) m from the waist: 45 deg up, to the left.
    # bodies.v_body: the fixed mount LAm has (theta, phi) = (90, -40) deg from the waist.
    # paper: Theta = atan2(0.3, 0) = 90, Phi = atan2(0.3, hypot(0, 0.3)) = 45;
    #        relative to the mount: theta = 90 - 90 = 0, phi = 45 - (-40) = 85.
    # rigid: the mount's frame is Rz(90) Ry(40); in it the marker is
    #        Ry(-40) Rz(-90) (0, .3, .3) = Ry(-40) (.3, 0, .3)
    #        = .3 (cos40 - sin40, 0, sin40 + cos40) = .3 sqrt2 (cos85, 0, sin85):
    #        theta = atan2(0, .) = 0, phi = asin(sin85) = 85.
    body = v_body()
    mount = body.fixed_rotation("LAm")
    np.testing.assert_allclose(mount, rot_z(D(90)) @ rot_y(D(40)), atol=1e-12)
    st, info = perceive(body, {"LA": np.array([0.0, 0.3, 0.3])}, fk)
    assert math.degrees(st[0, body.dof_index("LA.theta")]) == pytest.approx(0.0, abs=1e-12)
    assert math.degrees(st[0, body.dof_index("LA.phi")]) == pytest.approx(85.0, abs=1e-12)
    assert info.clipped_dof_frames == 0 and info.max_residual < 1e-12


def test_v_out_of_reach_is_clipped_to_the_nearest_direction_and_reported():
    # Paper FK: the left arm horizontal at azimuth -95 deg (to the right, slightly back):
    # theta = -95 - 90 = -185 = 175 deg, beyond LA's range (-170, 170); the other pair
    # (theta = -5, phi = 180 + 40) is beyond phi's. The nearest reachable direction keeps
    # Phi = 0 (phi = 40) and turns theta to 170: 5 deg off. Only LA.theta is clipped.
    body = v_body()
    st, info = perceive(body, {"LA": direction(D(-95), 0.0)}, "paper")
    assert math.degrees(st[0, body.dof_index("LA.theta")]) == pytest.approx(170.0)
    assert math.degrees(st[0, body.dof_index("LA.phi")]) == pytest.approx(40.0)
    assert info.clipped_dofs == {"LA.theta": 1}
    assert math.degrees(info.max_residual) == pytest.approx(5.0)
    assert "LA: out of reach in 1 frames" in info.summary()


@pytest.mark.parametrize("fk", FKS)
def test_clipping_finds_the_nearest_reachable_direction(fk):
    # For directions behind the V's left arm (outside its theta range), no in-range
    # (theta, phi) on a fine grid comes closer than the perceived one.
    body = v_body()
    rng = np.random.default_rng(2)
    grid_t = np.radians(np.linspace(-170, 170, 341))
    grid_p = np.radians(np.linspace(-50, 130, 181))
    gt, gp = (g.ravel() for g in np.meshgrid(grid_t, grid_p))
    j_t, j_p = body.dof_index("LA.theta"), body.dof_index("LA.phi")
    grid = np.tile(body.rest_state(), (len(gt), 1))
    grid[:, j_t], grid[:, j_p] = gt, gp
    grid_dirs = body_directions(body, grid, fk, ["LA"])["LA"]
    for _ in range(8):
        az, el = D(rng.uniform(-110, -70)), D(rng.uniform(-60, 60))
        d = direction(az, el)
        _, info = perceive(body, {"LA": d}, fk)
        best = float(np.arccos(np.clip(grid_dirs @ d, -1, 1)).min())
        assert info.residual[0, 0] <= best + 1e-9
        if info.residual[0, 0] > 1e-9:
            assert info.clipped[0, [j_t, j_p]].any()


# --------------------------------------------------------------------------- marker maps


def _translate_and_turn(clip: MotionClip, yaw: float, shift) -> MotionClip:
    rz = rot_z(yaw)
    return MotionClip(
        clip.joint_names,
        clip.parents,
        clip.positions @ rz.T + shift,
        clip.times,
        clip.frame_time,
        clip.source,
        clip.loop,
    )


@pytest.fixture(scope="module")
def walk():
    return read_deepmimic(MOTIONS / "humanoid3d_walk.txt")


def test_heading_yaw_of_a_body_facing_plus_x_is_zero():
    right, left = np.array([[0.0, -0.1, 1.0]]), np.array([[0.0, 0.1, 1.0]])
    assert heading_yaw(right, left)[0] == pytest.approx(0.0)
    assert abs(heading_yaw(left, right)[0]) == pytest.approx(math.pi)  # facing -x
    # facing +y: the left hip is at -x
    assert heading_yaw(np.array([[0.1, 0.0, 0.0]]), np.array([[-0.1, 0.0, 0.0]]))[
        0
    ] == pytest.approx(math.pi / 2)


def test_humanoid_marker_map_names(walk):
    m = deepmimic_humanoid_map()
    body = humanoid()
    assert set(m.segments) == {
        "torso",
        "head",
        "LS",
        "LE",
        "LH",
        "LK",
        "LAn",
        "RS",
        "RE",
        "RH",
        "RK",
        "RAn",
    }
    assert m.segments["torso"] == ("root", "neck")
    assert m.segments["LE"] == ("left_elbow", "left_wrist")
    assert set(m.joints()) <= set(walk.joint_names)
    # the ankle segment points at the sole under the ankle: heel 0.0435 m behind it and the
    # toe 0.1335 m ahead (URDF foot box, scale 0.25): weights 0.1335/0.177 and 0.0435/0.177
    w = m.segments["LAn"][1]
    assert w["left_heel"] == pytest.approx(0.1335 / 0.177, abs=1e-3)
    assert sum(w.values()) == pytest.approx(1.0)
    assert set(m.for_body(BUILTIN_BODIES["upper-torso"]()).segments) == {
        "torso",
        "head",
        "LS",
        "LE",
        "RS",
        "RE",
    }
    assert all(s in body.segment_names for s in m.segments)
    assert deepmimic_v_map().segments == {
        "LA": ("root", "left_wrist"),
        "RA": ("root", "right_wrist"),
    }


def test_turning_and_moving_the_whole_clip_changes_nothing(walk):
    body, m = humanoid(), deepmimic_humanoid_map()
    a = clip_to_demonstration(walk, body, m, "rigid").demonstration.states
    turned = _translate_and_turn(walk, D(130), [3.0, -2.0, 0.0])
    b = clip_to_demonstration(turned, body, m, "rigid").demonstration.states
    np.testing.assert_allclose(a, b, atol=1e-9)
    world = MarkerMap("no heading", m.segments, heading=None)
    c = clip_to_demonstration(turned, body, world, "rigid").demonstration.states
    assert np.abs(c - a).max() > 0.5  # without the heading frame the turn reads as a twist


@pytest.mark.parametrize("fk", FKS)
def test_walk_perceived_as_the_humanoid(walk, fk):
    body = humanoid()
    res = clip_to_demonstration(walk, body, deepmimic_humanoid_map(), fk)
    demo, info = res.demonstration, res.info
    assert demo.states.shape == (walk.frames, body.n_dofs)
    assert demo.dt == pytest.approx(walk.frame_time)
    assert body.within_limits(demo.states)
    # never silently wrong: a segment that misses its direction has a DOF at a limit
    fk_dirs = body_directions(body, demo.states, fk, info.segments)
    for k, seg in enumerate(info.segments):
        cols = [body.dof_index(f"{seg}.{a}") for a in ("theta", "phi")]
        ok = ~info.clipped[:, cols].any(axis=1)
        d = res.directions[seg] / np.linalg.norm(res.directions[seg], axis=1, keepdims=True)
        assert np.abs(fk_dirs[seg][ok] - d[ok]).max(initial=0.0) < 1e-6
        assert (info.residual[~ok, k] > 0).all()
    S = np.degrees(demo.states)

    def dof(n):
        return S[:, body.dof_index(n)]

    if fk == "rigid":
        # nothing out of reach; knees flex (left positive, right mirrored) within a walk's
        # range, hips swing (left: negative is forward) and alternate
        assert info.clipped_frames == 0
        for lk in (dof("LK.theta"), -dof("RK.theta")):
            assert lk.min() > 0.0 and 50.0 < lk.max() < 90.0
        for fwd in (-dof("LH.theta"), dof("RH.theta")):
            assert fwd.max() > 20.0 and fwd.min() < -10.0
        assert np.corrcoef(-dof("LH.theta"), dof("RH.theta"))[0, 1] < -0.8
    else:
        # paper FK: the thighs hang at the Phi = -90 pole, so the fore/aft swing is in
        # phi (Theta = 0 forward, 180 backward seen from the other side of the pole), and
        # the two legs alternate there; knee flexion in the sagittal plane needs knee phi
        # beyond its +-15 deg or knee theta = 180, so the knees are out of reach (reported)
        assert np.corrcoef(dof("LH.phi"), dof("RH.phi"))[0, 1] < -0.8
        assert info.clipped_segments.get("LK", 0) > walk.frames // 2
        assert info.clipped_segments.get("RK", 0) > walk.frames // 2
        assert "torso" not in info.clipped_segments


@pytest.mark.parametrize("fk", FKS)
def test_walk_perceived_as_the_v(walk, fk):
    body = v_body()
    res = clip_to_demonstration(walk, body, deepmimic_v_map(), fk, dt=0.02)
    assert res.demonstration.dt == 0.02
    assert res.demonstration.n_steps == int(walk.duration / 0.02 + 1e-9) + 1
    assert res.info.clipped_frames == 0 and res.info.max_residual < 1e-9
    # the wrists stay near the hips (within 75 deg of the V's rest, 40 deg below the
    # horizontal to the side) and the arms swing fore and aft in antiphase
    S = np.degrees(res.demonstration.states)
    la_t, ra_t = S[:, body.dof_index("LA.theta")], S[:, body.dof_index("RA.theta")]
    assert np.abs(S).max() < 75.0
    assert np.corrcoef(-la_t, ra_t)[0, 1] < -0.5


def test_marker_directions_are_in_the_heading_frame(walk):
    d = marker_directions(walk, deepmimic_v_map())
    yaw = heading_yaw(walk.joint("right_hip"), walk.joint("left_hip"))
    world = walk.joint("left_wrist") - walk.joint("root")
    back = np.einsum("tij,tj->ti", np.array([rot_z(y) for y in yaw]), d["LA"])
    np.testing.assert_allclose(back, world, atol=1e-12)


# --------------------------------------------------------------------------- errors


def test_errors_name_what_is_valid(walk):
    body = humanoid()
    with pytest.raises(UnknownNameError, match="LS"):
        perceive(body, {"LX": [1.0, 0.0, 0.0]})
    with pytest.raises(ConfigError, match="no DOF"):
        perceive(body, {"LCl": [1.0, 0.0, 0.0]})
    with pytest.raises(ShapeError, match="frames"):
        perceive(body, {"LS": np.ones((3, 3)), "LE": np.ones((2, 3))})
    with pytest.raises(ShapeError, match=r"\(T, 3\)"):
        perceive(body, {"LS": np.ones((3, 2))})
    with pytest.raises(ConfigError, match="non-finite"):
        perceive(body, {"LS": [np.nan, 0.0, 0.0]})
    with pytest.raises(UnknownNameError, match="rigid"):
        perceive(body, {"LS": [1.0, 0.0, 0.0]}, "urdf")
    bad = MarkerMap("bad", {"LS": ("left_shoulder", "left_hand")})
    with pytest.raises(UnknownNameError, match="left_wrist"):
        clip_to_demonstration(walk, body, bad)
    with pytest.raises(UnknownNameError, match="torso.*valid.*LA"):
        clip_to_demonstration(walk, v_body(), deepmimic_humanoid_map())


def test_a_zero_length_direction_holds_the_previous_angles():
    body = v_body()
    dirs = np.array([[0.0, 0.3, 0.3], [0.0, 0.0, 0.0]])
    st, info = perceive(body, {"LA": dirs}, "paper")
    np.testing.assert_allclose(st[1], st[0])
    assert info.held[1, [body.dof_index("LA.theta"), body.dof_index("LA.phi")]].all()
    assert info.residual[1, 0] == 0.0


# --------------------------------------------------------------------------- vectorised rigid


def _per_frame(body, dirs, initial=None):
    """The frame-by-frame rigid inversion, without :func:`perceive`'s vectorised path."""
    perceived, unit = _directions_array(body, dirs)
    prev = body.rest_state() if initial is None else np.asarray(initial, dtype=float).copy()
    return _perceive_frames(body, perceived, unit, "rigid", prev)


def _assert_same(got, ref):
    assert np.allclose(got.states, ref.states, rtol=0, atol=1e-12)
    assert got.info.segments == ref.info.segments
    assert np.array_equal(got.info.clipped, ref.info.clipped)
    assert np.array_equal(got.info.held, ref.info.held)
    assert np.allclose(got.info.residual, ref.info.residual, rtol=0, atol=1e-12)


@pytest.mark.parametrize("clip_name", sorted(p.name for p in MOTIONS.glob("humanoid3d_*.txt")))
def test_vectorised_rigid_perception_equals_the_per_frame_one(clip_name):
    clip = read_deepmimic(MOTIONS / clip_name)
    for body, mm in ((humanoid(), deepmimic_humanoid_map()), (v_body(), deepmimic_v_map())):
        dirs = marker_directions(clip, mm)
        _assert_same(perceive(body, dirs, "rigid"), _per_frame(body, dirs))


def test_vectorised_perception_falls_back_at_poles_and_zero_directions():
    h = humanoid()
    rng = np.random.default_rng(3)
    dirs = {s: rng.normal(size=(12, 3)) + [0.0, 0.0, -2.0] for s in ("LH", "LK", "LS", "LE")}
    dirs["LK"][4] = 0.0  # nothing seen
    dirs["LH"][7] = [0.0, 0.0, -1.0]  # straight down: a pole of the thigh's parent frame?
    dirs["LS"][2:5] = [0.0, 0.0, 1.0]  # arm straight up, out of reach
    _assert_same(perceive(h, dirs, "rigid"), _per_frame(h, dirs))
    initial = h.rest_state() + 0.1
    _assert_same(perceive(h, dirs, "rigid", initial), _per_frame(h, dirs, initial))


@pytest.mark.parametrize("name", sorted(BUILTIN_BODIES))
def test_vectorised_rigid_perception_equals_the_per_frame_one_on_every_body(name):
    # segments of every depth, both angle pairs in reach, poles, zero directions, clipping
    body = BUILTIN_BODIES[name]()
    rng = np.random.default_rng(11)
    segs = [
        s.name
        for i, s in enumerate(body.segments)
        if body.parent_index[i] >= 0 and (s.is_movable("theta") or s.is_movable("phi"))
    ]
    for trial in range(3):
        dirs = {s: rng.normal(size=(25, 3)) + [0.0, 0.0, -1.0] for s in segs if rng.random() < 0.8}
        if not dirs:
            continue
        first = next(iter(dirs))
        dirs[first][3] = 0.0
        dirs[first][5] = [0.0, 0.0, 1.0]
        _assert_same(perceive(body, dirs, "rigid"), _per_frame(body, dirs))


# --------------------------------------------------------------------------- clip path


def _heading_yaw_frame_by_frame(right, left):
    out, last = [], 0.0
    for r, l in zip(right, left):
        fx, fy = l[1] - r[1], -(l[0] - r[0])
        last = math.atan2(fy, fx) if math.hypot(fx, fy) >= 1e-9 else last
        out.append(last)
    return np.array(out)


def test_heading_yaw_holds_the_last_yaw_where_the_line_is_vertical():
    rng = np.random.default_rng(5)
    right = rng.normal(size=(12, 3))
    left = right + rng.normal(size=(12, 3))
    for f in (0, 1, 5, 6, 11):  # at the start, twice in a row, at the end
        left[f] = right[f] + [0.0, 0.0, 0.3]
    np.testing.assert_allclose(
        heading_yaw(right, left), _heading_yaw_frame_by_frame(right, left), rtol=0, atol=1e-12
    )
    assert heading_yaw(right[:2], left[:2]).tolist() == [0.0, 0.0]


def _marker_directions_segment_by_segment(clip, marker_map):
    def point(m):
        return clip.joint(m) if isinstance(m, str) else sum(w * clip.joint(j) for j, w in m.items())

    yaw = _heading_yaw_frame_by_frame(*(point(m) for m in marker_map.heading))
    out = {}
    for seg, (a, b) in marker_map.segments.items():
        d = point(b) - point(a)
        out[seg] = np.array(
            [
                [c * x + s * y, -s * x + c * y, z]
                for (x, y, z), c, s in zip(d, np.cos(yaw), np.sin(yaw))
            ]
        )
    return out


def test_marker_directions_equal_the_segment_by_segment_ones(walk):
    for mm in (deepmimic_humanoid_map(), deepmimic_v_map()):
        got = marker_directions(walk, mm)
        ref = _marker_directions_segment_by_segment(walk, mm)
        assert list(got) == list(ref)
        for seg in ref:
            np.testing.assert_allclose(got[seg], ref[seg], rtol=0, atol=1e-12)


@pytest.mark.parametrize("fk", FKS)
def test_clip_perception_is_perception_of_the_marker_directions(walk, fk):
    for body, mm in ((humanoid(), deepmimic_humanoid_map()), (v_body(), deepmimic_v_map())):
        got = clip_to_demonstration(walk, body, mm, fk)
        ref = perceive(body, marker_directions(walk, mm), fk)
        assert np.array_equal(got.demonstration.states, ref.states)
        assert got.info.segments == ref.info.segments
        assert np.array_equal(got.info.residual, ref.info.residual)
        assert np.array_equal(got.info.clipped, ref.info.clipped)
        assert np.array_equal(got.info.held, ref.info.held)


def test_clip_perception_checks_the_map_like_perceive(walk):
    body = humanoid()
    fixed = MarkerMap(
        "fixed", {"LS": ("left_shoulder", "left_elbow"), "LCl": ("neck", "left_shoulder")}
    )
    with pytest.raises(ConfigError, match="'LCl'.*no DOF"):
        clip_to_demonstration(walk, body, fixed)
    weights = MarkerMap(
        "weights", {"LS": ("left_shoulder", {"left_elbow": 0.5, "left_wrist": 0.4})}
    )
    with pytest.raises(ConfigError, match="must sum to 1"):
        clip_to_demonstration(walk, body, weights)
    with pytest.raises(ConfigError, match="at least one segment"):
        clip_to_demonstration(walk, body, MarkerMap("empty", {}))


@pytest.mark.parametrize("clip_name", sorted(p.name for p in MOTIONS.glob("humanoid3d_*.txt")))
def test_every_clip_reposed_through_the_fk_points_along_its_markers(clip_name):
    # the perceived states, posed through the body's rigid chain, point each segment along
    # its marker direction; where they cannot (a DOF at a limit), the residual is the angle
    # between the two
    clip = read_deepmimic(MOTIONS / clip_name)
    for body, mm in ((humanoid(), deepmimic_humanoid_map()), (v_body(), deepmimic_v_map())):
        seen = clip_to_demonstration(clip, body, mm, "rigid")
        info = seen.info
        posed = body_directions(body, seen.demonstration.states, "rigid", info.segments)
        for k, seg in enumerate(info.segments):
            want = seen.directions[seg] / np.linalg.norm(seen.directions[seg], axis=1)[:, None]
            angle = np.arccos(np.clip(np.einsum("ti,ti->t", posed[seg], want), -1.0, 1.0))
            np.testing.assert_allclose(info.residual[:, k], angle, rtol=0, atol=1e-6)
            cols = [body.dof_index(f"{seg}.{a}") for a in ("theta", "phi")]
            free = ~info.clipped[:, cols].any(axis=1)
            assert np.abs(posed[seg][free] - want[free]).max(initial=0.0) < 1e-9


def test_clip_perception_of_part_of_a_map_or_a_swapped_marker(walk):
    body = humanoid()
    full = deepmimic_humanoid_map()
    first = clip_to_demonstration(walk, body, full, fk="rigid")
    arms = full.only(["LS", "LE", "RS", "RE"])
    part = clip_to_demonstration(walk, body, arms, fk="rigid")
    assert list(part.directions) == ["LS", "LE", "RS", "RE"]
    for s in part.directions:
        assert np.array_equal(part.directions[s], first.directions[s])
    arm_dofs = [body.dof_index(f"{s}.{a}") for s in part.directions for a in ("theta", "phi")]
    others = [j for j in range(body.n_dofs) if j not in arm_dofs]  # at rest, the torso too
    assert (part.demonstration.states[:, others] == body.rest_state()[others]).all()
    swapped = MarkerMap("swapped", {"LS": ("left_elbow", "left_shoulder")}, full.heading)
    flipped = clip_to_demonstration(walk, body, swapped, fk="rigid")
    assert np.array_equal(flipped.directions["LS"], -first.directions["LS"])
