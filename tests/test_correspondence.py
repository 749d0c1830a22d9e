"""Correspondence matrices: builders, eps, induced targets, the paper's mappings, file format."""

import math

import numpy as np
import pytest
from factories import chain3

from bodymap.bodies import humanoid, quadruped, upper_torso, v_body
from bodymap.correspondence import Correspondence
from bodymap.errors import CorrespondenceError, ShapeError, UnknownNameError
from bodymap.mappings import PAPER_MAPPINGS, get_mapping


def test_eps_eq6():
    C = Correspondence(np.array([[0.0, 1.0, 0.0], [0.0, -2.0, 0.0]]), ["a", "b"], ["u", "v", "w"])
    # column sums of squares: u 0, v 1 + 4 = 5, w 0
    np.testing.assert_array_equal(C.eps, [0.0, 1.0, 0.0])


def test_fig7_one_to_many_by_hand():
    C = get_mapping("fig7-v-arm")
    v, h = v_body(), humanoid()
    s = v.state({"LA.theta": -0.4, "LA.phi": 1.2})
    t = C.target_state(s)
    get = lambda n: t[h.dof_index(n)]
    # the paper's weights: LS 1, LE 0.5, LW 0.25 on both angles
    assert get("LS.theta") == pytest.approx(-0.4) and get("LS.phi") == pytest.approx(1.2)
    assert get("LE.theta") == pytest.approx(-0.2) and get("LE.phi") == pytest.approx(0.6)
    assert get("LW.theta") == pytest.approx(-0.1) and get("LW.phi") == pytest.approx(0.3)
    assert C.eps.sum() == 6
    C2 = get_mapping("fig7-v-arm-leg")
    t2 = C2.target_state(s)
    get2 = lambda n: t2[h.dof_index(n)]
    # extension: LH.theta 0.2 theta_LA = -0.08, LH.phi = phi_LA = 1.2, LK.theta = -theta_LA = 0.4,
    # LAn.theta = 0.05 * -0.4 = -0.02, LAn.phi = 0.05 * 1.2 = 0.06
    assert get2("LH.theta") == pytest.approx(-0.08)
    assert get2("LH.phi") == pytest.approx(1.2)
    assert get2("LK.theta") == pytest.approx(0.4)
    assert get2("LAn.theta") == pytest.approx(-0.02)
    assert get2("LAn.phi") == pytest.approx(0.06)
    assert C2.weight("LA.theta", "LK.theta") == -1.0


def test_mirror_twice_is_identity_and_reflects_geometry():
    h = humanoid()
    M = Correspondence.mirror(h)
    np.testing.assert_array_equal(M.compose(M).matrix, np.eye(h.n_dofs))
    # Reflection in the x-z plane: the mirrored state's FK is the original's with y negated.
    rng = np.random.default_rng(3)
    s = h.clip(rng.uniform(-0.8, 0.8, h.n_dofs))
    m = M.target_state(s)
    a = h.fk_rigid(s).tip
    b = h.fk_rigid(m).tip
    perm = [h.segment_index(n if n[0] not in "LR" else {"L": "R", "R": "L"}[n[0]] + n[1:])
            for n in h.segment_names]
    np.testing.assert_allclose(b[perm], a * [1, -1, 1], atol=1e-12)


def test_identity_partial_inversion_compose():
    b = chain3()
    I = Correspondence.identity(b)
    np.testing.assert_array_equal(I.matrix, np.eye(6))
    P = I.partial(drop_rows=["a.theta"], drop_columns=["c.phi"])
    assert P.matrix[0].sum() == 0 and P.matrix[:, 5].sum() == 0
    np.testing.assert_array_equal(P.eps, [0, 1, 1, 1, 1, 0])
    N = I.inverted(["b.phi"])
    assert N.weight("b.phi", "b.phi") == -1.0 and N.weight("a.phi", "a.phi") == 1.0
    # composition: (S C1) C2 = S (C1 C2)
    rng = np.random.default_rng(0)
    C1 = Correspondence(rng.normal(size=(6, 6)), b.dof_names, b.dof_names)
    C2 = Correspondence(rng.normal(size=(6, 6)), b.dof_names, b.dof_names)
    s = rng.normal(size=6)
    np.testing.assert_allclose(C1.compose(C2).target_state(s), C2.target_state(C1.target_state(s)))


def test_many_to_one_and_many_to_many():
    C = Correspondence.from_weights(["a", "b"], ["u", "v"],
                                    {("a", "u"): 0.5, ("b", "u"): 0.5, ("a", "v"): 1.0,
                                     ("b", "v"): -1.0})
    # u = 0.5 a + 0.5 b = 0.5*2 + 0.5*4 = 3 ; v = a - b = -2
    np.testing.assert_allclose(C.target_state([2.0, 4.0]), [3.0, -2.0])


def test_paper_mappings_fit_their_bodies():
    bodies = {"humanoid": humanoid(), "quadruped": quadruped(), "upper-torso": upper_torso(),
              "v": v_body()}
    for name in PAPER_MAPPINGS:
        C = get_mapping(name)
        C.check_bodies(bodies[C.demonstrator], bodies[C.imitator])
    legs = get_mapping("fig5-quadruped-legs")
    assert legs.weight("RS.theta", "FR1.theta") == 1 and legs.weight("LK.phi", "BL2.phi") == 1
    assert legs.matrix[humanoid().dof_index("LW.theta")].sum() == 0  # third segment unmapped
    pup = get_mapping("fig5-puppeteer")
    assert pup.weight("RE.phi", "head.phi") == 1 and pup.weight("LS.theta", "tail.theta") == 1
    partial = get_mapping("fig6-partial")
    assert partial.matrix[humanoid().dof_index("LH.phi")].sum() == 0  # zero row: leg ignored


def test_file_round_trip_is_exact(tmp_path):
    for name in PAPER_MAPPINGS:
        C = get_mapping(name)
        path = tmp_path / f"{name}.toml"
        C.save(path)
        assert Correspondence.load(path) == C
    rng = np.random.default_rng(1)
    R = Correspondence(rng.normal(size=(3, 4)) / 3.0, ["a", "b", "c"], ["u", "v", "w", "x"],
                       name="random")
    R.save(tmp_path / "r.toml")
    assert np.array_equal(Correspondence.load(tmp_path / "r.toml").matrix, R.matrix)


def test_bad_inputs_have_clear_errors(tmp_path):
    with pytest.raises(ShapeError, match=r"shape \(2, 2\); expected \(2, 3\)"):
        Correspondence(np.eye(2), ["a", "b"], ["u", "v", "w"])
    with pytest.raises(CorrespondenceError, match=r"weight \[a, u\] is nan"):
        Correspondence(np.array([[math.nan]]), ["a"], ["u"])
    with pytest.raises(CorrespondenceError, match="must be finite"):
        Correspondence.from_weights(["a"], ["u"], {("a", "u"): math.inf})
    with pytest.raises(UnknownNameError, match="'LS.psi'.*LS.phi"):
        Correspondence.from_weights(humanoid(), humanoid(), {("LS.psi", "LS.phi"): 1.0})
    with pytest.raises(CorrespondenceError, match="is for imitator 'humanoid', not 'quadruped'"):
        get_mapping("fig4-identity").check_bodies(humanoid(), quadruped())
    C = get_mapping("fig7-v-arm")
    with pytest.raises(CorrespondenceError, match="is for demonstrator 'v', not 'humanoid'"):
        C.check_bodies(humanoid(), humanoid())
    with pytest.raises(ShapeError, match=r"expected \(\.\.\., 4\)"):
        C.target_state(np.zeros(5))
    bad = tmp_path / "bad.toml"
    bad.write_text('rows = ["a"]\ncolumns = ["u"]\n[weights.a]\nzz = 1.0\n')
    with pytest.raises(CorrespondenceError, match=r"bad.toml: unknown imitator DOF.*'zz'.*u"):
        Correspondence.load(bad)
    bad.write_text('rows = ["a"]\ncolumns = ["u"]\n[weights.a]\nu = "one"\n')
    with pytest.raises(CorrespondenceError, match=r"bad.toml: weight \[a, u\] = 'one'"):
        Correspondence.load(bad)
    bad.write_text('rows = ["a"]\ncolumns = ["u"]\n[weights.a]\nu = nan\n')
    with pytest.raises(CorrespondenceError, match="bad.toml: weight.*must be finite"):
        Correspondence.load(bad)
    bad.write_text("rows = [\n")
    with pytest.raises(CorrespondenceError, match="not valid TOML"):
        Correspondence.load(bad)
    with pytest.raises(CorrespondenceError, match="missing key 'columns'"):
        Correspondence.from_dict({"rows": []})
    with pytest.raises(CorrespondenceError, match="cannot read"):
        Correspondence.load(tmp_path / "missing.toml")
