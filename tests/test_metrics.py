"""Metrics: eqs. (1), (2), (5), (7) by hand, and their properties."""

import math

import numpy as np
import pytest
from factories import chain3
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from bodymap.bodies import humanoid
from bodymap.correspondence import Correspondence
from bodymap.errors import ConfigError, ShapeError
from bodymap.metrics import (
    InducedMetrics,
    action_metric,
    actions,
    induced_action_metric,
    induced_state_metric,
    lp_norm,
    state_metric,
    weighted_metric,
)


def test_state_metric_eq1_by_hand():
    # |1-0.5| + |2-2| + |-1-1| = 0.5 + 0 + 2 = 2.5
    assert state_metric([1.0, 2.0, -1.0], [0.5, 2.0, 1.0]) == pytest.approx(2.5)
    # L2: sqrt(0.25 + 0 + 4) ; L-inf: 2
    assert state_metric([1.0, 2.0, -1.0], [0.5, 2.0, 1.0], p=2) == pytest.approx(math.sqrt(4.25))
    assert state_metric([1.0, 2.0, -1.0], [0.5, 2.0, 1.0], p=math.inf) == pytest.approx(2.0)


def test_action_metric_eq2_by_hand():
    # A^a = S'-S = (0.2, -0.1); A^b = (0.0, 0.1): |0.2| + |-0.2| = 0.4
    a_a = np.array([1.2, 0.9]) - np.array([1.0, 1.0])
    a_b = np.array([0.0, 0.1])
    assert action_metric(a_a, a_b) == pytest.approx(0.4)


def test_induced_state_metric_eq5_with_eps_by_hand():
    # 2 demonstrator DOFs, 3 imitator DOFs; column 2 all zero -> eps = (1, 1, 0).
    C = Correspondence(np.array([[1.0, 0.5, 0.0], [0.0, 2.0, 0.0]]), ["x", "y"], ["u", "v", "w"])
    np.testing.assert_array_equal(C.eps, [1, 1, 0])
    s_a = np.array([0.4, -0.1])
    # target = (0.4*1, 0.4*0.5 + -0.1*2, 0) = (0.4, 0.0, 0.0)
    np.testing.assert_allclose(C.target_state(s_a), [0.4, 0.0, 0.0])
    s_b = np.array([0.1, 0.3, 9.0])  # w's 9.0 is ignored (eps_w = 0)
    # |0.4-0.1| + |0.0-0.3| = 0.6
    assert induced_state_metric(C, s_a, s_b) == pytest.approx(0.6)


def test_induced_action_metric_eq7_by_hand():
    C = Correspondence(np.array([[-1.0, 0.0], [0.0, 0.0]]), ["x", "y"], ["u", "v"])
    # eps = (1, 0); A_target = (-0.2, 0); |(-0.2) - 0.1| = 0.3 ; v ignored
    assert induced_action_metric(C, [0.2, 5.0], [0.1, 7.0]) == pytest.approx(0.3)


def test_absolute_induced_metric_uses_absolute_states():
    b = chain3()
    C = Correspondence.identity(b)
    m = InducedMetrics(C, b, b)
    s_a = np.array([0.1, 0, 0.2, 0, 0.3, 0])
    s_b = np.array([0.1, 0, 0.0, 0, 0.3, 0])
    # relative: only b.theta differs by 0.2.  absolute: Theta_b and Theta_c both differ by 0.2.
    assert m.relative_state(s_a, s_b) == pytest.approx(0.2)
    assert m.absolute_state(s_a, s_b) == pytest.approx(0.4)


def test_series_and_weighted_combination():
    b = chain3()
    m = InducedMetrics(Correspondence.identity(b), b, b)
    sa = np.zeros((3, 6))
    sb = np.zeros((3, 6))
    sb[1, 0] = 0.5  # imitator moves a.theta by 0.5 at t=1, back at t=2
    out = m.series(sa, sb)
    np.testing.assert_allclose(out["relative_state"], [0, 0.5, 0])
    np.testing.assert_allclose(out["absolute_state"], [0, 1.5, 0])  # a, b, c thetas all +0.5
    np.testing.assert_allclose(out["action"], [0, 0.5, 0.5])
    # the absolute targets, when the caller has them, give the same series
    given = m.series(sa, sb, absolute_targets=m.absolute_target(sa))
    assert all(np.array_equal(given[k], out[k]) for k in out)
    np.testing.assert_allclose(actions(sb)[:, 0], [0, 0.5, -0.5])
    combo = weighted_metric(out, {"relative_state": 1.0, "action": 2.0})
    np.testing.assert_allclose(combo, [0, 1.5, 1.0])
    with pytest.raises(ConfigError, match="unknown metrics"):
        weighted_metric(out, {"effect": 1.0})


vec = arrays(np.float64, 28, elements=st.floats(-3, 3))


@settings(max_examples=40, deadline=None)
@given(vec, vec, st.sampled_from([1.0, 1.5, 2.0, math.inf]))
def test_metric_properties(s_a, s_b, p):
    h = humanoid()
    C = Correspondence.identity(h)
    d = induced_state_metric(C, s_a, s_b, p)
    assert d >= 0
    assert induced_state_metric(C, s_a, s_a, p) == 0  # identity on identical states gives 0
    assert d == pytest.approx(induced_state_metric(C, s_b, s_a, p))  # symmetric for identity
    assert d == pytest.approx(state_metric(s_a, s_b, p))  # identity reduces eq. 5 to eq. 1


def test_zero_column_is_ignored():
    h = humanoid()
    C = Correspondence.identity(h).partial(drop_columns=["LS.theta"])
    s = h.rest_state()
    moved = h.state({"LS.theta": -1.0})
    assert induced_state_metric(C, s, moved) == 0.0


def test_bad_norm_and_shapes():
    with pytest.raises(ConfigError, match="p=0.5"):
        lp_norm(np.ones(3), 0.5)
    with pytest.raises(ShapeError, match=r"\(3,\) and \(2,\)"):
        state_metric(np.ones(3), np.ones(2))
