"""Body model: validation, DOFs, absolute state, both forward kinematics (Sec. II, Appendix)."""

import math

import numpy as np
import pytest
from factories import FULL, HALF, chain3, fork

from bodymap.bodies import BUILTIN_BODIES, get_body, humanoid
from bodymap.body import Body, Segment
from bodymap.errors import BodyError, BodymapError, ShapeError, UnknownNameError


def test_dof_names_and_order_follow_the_paper():
    b = chain3()
    assert b.dof_names == ("a.theta", "a.phi", "b.theta", "b.phi", "c.theta", "c.phi")
    f = fork()  # b.theta is fixed, so it is not a DOF
    assert f.dof_names == ("a.theta", "a.phi", "b.phi", "c.theta", "c.phi")


def test_absolute_matrix_on_a_three_level_chain():
    # Theta_a = th_a; Theta_b = th_a + th_b; Theta_c = th_a + th_b + th_c (same for phi), so
    # with S = [th_a ph_a th_b ph_b th_c ph_c] the matrix T is lower-triangular in each angle.
    T = np.array([
        [1, 0, 0, 0, 0, 0],
        [0, 1, 0, 0, 0, 0],
        [1, 0, 1, 0, 0, 0],
        [0, 1, 0, 1, 0, 0],
        [1, 0, 1, 0, 1, 0],
        [0, 1, 0, 1, 0, 1],
    ])
    b = chain3()
    np.testing.assert_array_equal(b.absolute_matrix, T)
    s = np.array([0.1, 0.2, 0.3, -0.1, 0.5, 0.05])
    # by hand: Theta = 0.1, 0.4, 0.9; Phi = 0.2, 0.1, 0.15
    np.testing.assert_allclose(b.absolute(s), [0.1, 0.2, 0.4, 0.1, 0.9, 0.15])


def test_absolute_state_adds_fixed_angles_on_the_path():
    f = fork()
    s = np.array([0.1, 0.2, 0.3, 0.4, 0.5])  # a.theta a.phi b.phi c.theta c.phi
    # b.theta is the constant 0.5; Theta_c = a.theta + c.theta; Phi_c = a.phi + c.phi
    np.testing.assert_allclose(f.absolute(s), [0.1, 0.2, 0.3, 0.1 + 0.4, 0.2 + 0.5])


def test_action_is_difference_of_relative_states():
    np.testing.assert_allclose(Body.action([1.0, 2.0], [1.5, 1.0]), [0.5, -1.0])


def test_paper_fk_tips_match_hand_computed_points():
    b = chain3()
    s = np.array([math.pi / 2, 0.0, -math.pi / 2, 0.0, 0.0, math.pi / 2])
    base, tip = b.fk_paper(s)
    # a: Theta=90, Phi=0 -> tip (0, 1, 0). b: Theta=0, Phi=0 -> + 2 x -> (2, 1, 0).
    # c: Theta=0, Phi=90 -> + 3 z -> (2, 1, 3).
    np.testing.assert_allclose(tip[1], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(tip[2], [2, 1, 0], atol=1e-12)
    np.testing.assert_allclose(tip[3], [2, 1, 3], atol=1e-12)
    np.testing.assert_allclose(base[3], tip[2])


def test_paper_fk_with_elevation_on_an_ancestor():
    b = chain3()
    # a points up-forward at 30 deg elevation; b adds 30 deg: Phi_b = 60 deg (paper, additive)
    s = np.array([0, math.radians(30), 0, math.radians(30), 0, 0])
    _, tip = b.fk_paper(s)
    a_tip = np.array([math.cos(math.radians(30)), 0, math.sin(math.radians(30))])
    b_tip = a_tip + 2 * np.array([math.cos(math.radians(60)), 0, math.sin(math.radians(60))])
    np.testing.assert_allclose(tip[2], b_tip, atol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_both_fks_agree_when_every_ancestor_phi_is_zero(seed):
    rng = np.random.default_rng(seed)
    b = chain3()
    s = rng.uniform(-1.0, 1.0, b.n_dofs)
    s[[1, 3]] = 0.0  # ancestors a and b have phi = 0; the leaf c may have any phi
    p = b.fk_paper(s)
    r = b.fk_rigid(s)
    np.testing.assert_allclose(p.tip, r.tip, atol=1e-12)


def test_fks_differ_when_an_ancestor_is_tilted():
    b = chain3()
    # a tilted up by 90 deg (pointing up), b turned by 90 deg in azimuth.
    s = np.array([0, math.pi / 2, math.pi / 2, 0, 0, 0])
    p, r = b.fk_paper(s).tip, b.fk_rigid(s).tip
    # paper: Phi_b = 90 deg -> b points up as well: tip (0, 0, 1 + 2).
    np.testing.assert_allclose(p[2], [0, 0, 3], atol=1e-12)
    # rigid: a's frame has x up, y left; Rz(90) turns b along a's y -> world +y: (0, 2, 1).
    np.testing.assert_allclose(r[2], [0, 2, 1], atol=1e-12)


@pytest.mark.parametrize("name", list(BUILTIN_BODIES))
def test_builtin_bodies_look_the_same_in_both_fks_at_rest(name):
    b = get_body(name)
    s = b.rest_state()
    np.testing.assert_allclose(b.fk_paper(s).tip, b.fk_rigid(s).tip, atol=1e-12)
    assert b.within_limits(s)


def test_humanoid_proportions():
    h = humanoid()
    _, tip = h.fk_rigid(h.rest_state(), origin=(0, 0, 0.93))
    z = {n: tip[h.segment_index(n)][2] for n in ("head", "LFt", "RFt", "LW", "RW")}
    assert 1.70 <= z["head"] <= 1.80  # a 1.75 m human, head top
    assert abs(z["LFt"]) < 1e-9 and abs(z["RFt"]) < 1e-9  # feet on the ground
    assert 0.6 < z["LW"] < 0.75 and z["LW"] == pytest.approx(z["RW"])  # fingertips at thigh
    # body faces +x; left is +y
    assert tip[h.segment_index("LW")][1] > 0 > tip[h.segment_index("RW")][1]
    assert tip[h.segment_index("LFt")][0] > 0.15


def test_rigid_semantics_of_limb_angles():
    h = humanoid()
    tip = lambda s, seg: h.fk_rigid(s).tip[h.segment_index(seg)]
    rest = tip(h.rest_state(), "LS")
    fwd = tip(h.state({"LS.theta": -math.pi / 2}), "LS")  # left arm raised forward
    np.testing.assert_allclose(fwd - rest, [0.3, 0, 0.3], atol=1e-12)
    side = tip(h.state({"RS.phi": math.pi / 2}), "RS")  # right arm raised sideways
    np.testing.assert_allclose(side - tip(h.rest_state(), "RS"), [0, -0.3, 0.3], atol=1e-12)
    knee = tip(h.state({"LK.theta": math.pi / 2}), "LK")  # shank swings backwards
    assert knee[0] == pytest.approx(-0.43)


def test_state_helpers_and_shape_errors():
    b = chain3()
    s = b.state({"b.phi": 0.3})
    assert s[b.dof_index("b.phi")] == 0.3
    with pytest.raises(ShapeError, match=r"expected \(\.\.\., 6\)"):
        b.fk_paper(np.zeros(5))
    with pytest.raises(UnknownNameError, match="valid DOF") as e:
        b.dof_index("b.psi")
    assert "b.phi" in str(e.value)


def seg(name, parent, length=1.0):
    return Segment(name, length, parent, FULL, HALF)


@pytest.mark.parametrize("segments, message", [
    ([Segment("r", 0, None), seg("a", "r"), seg("a", "r")], "duplicate segment name 'a'"),
    ([Segment("r", 0, None), seg("a", "zz")], "unknown parent 'zz'"),
    ([Segment("r", 0, None), seg("a", "b"), seg("b", "a")], "cycle in segment tree: a -> b -> a"),
    ([Segment("r", 0, None), seg("a", "r", -0.5)], "length -0.5"),
    ([Segment("r", 0, None), seg("a", "r", math.nan)], "length nan"),
    ([seg("a", "r")], "exactly one root"),
    ([Segment("r", 1.0, None)], "root 'r' must have length 0"),
    ([Segment("r", 0, None), Segment("a", 1.0, "r", (1.0, 0.0))], r"theta range \(1.0, 0.0\)"),
])
def test_invalid_bodies_are_rejected_with_a_clear_message(segments, message):
    with pytest.raises(BodyError, match=message):
        Body("bad", segments)


def test_errors_share_one_root():
    assert issubclass(BodyError, BodymapError) and issubclass(UnknownNameError, BodymapError)
    with pytest.raises(UnknownNameError, match="humanoid"):
        get_body("octopus")
