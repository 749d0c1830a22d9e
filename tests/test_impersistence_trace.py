"""Where impersistence happens, in the trace: ``velocity_saturated`` and ``subgoal_lead``."""

from __future__ import annotations

import numpy as np

from bodymap.report import run_scenario
from bodymap.run.options import RunOptions
from bodymap.subgoals import SubgoalMemory


def test_saturation_is_where_the_paper_rule_hits_its_cap():
    res = run_scenario("fig6-impersistence", RunOptions())
    a = res.arrays
    eps = res.correspondence.eps
    cap = res.summary["controller"]["rate_limit"]
    gain = res.summary["controller"]["gain"]
    # the paper rule's uncapped change, from the recorded subgoals and the states before
    want = np.abs(gain * eps * (a["subgoal_state"][1:] - a["imitator_state"][:-1])) >= cap
    sat = a["velocity_saturated"]
    assert sat.shape == a["imitator_state"].shape and sat.dtype == bool
    assert not sat[0].any()
    np.testing.assert_array_equal(sat[1:], want)
    assert sat[1:, eps > 0].any()  # the fast demonstration outruns the cap
    np.testing.assert_array_equal(a["subgoal_lead"], 0.0)  # reactive: the target is pursued


def test_the_memory_lags_behind_the_demonstration():
    res = run_scenario("fig6-impersistence", RunOptions(), subgoals=SubgoalMemory())
    a = res.arrays
    eps = res.correspondence.eps
    lead = a["subgoal_lead"]
    np.testing.assert_allclose(lead, np.abs(a["target_state"] - a["subgoal_state"]) @ eps,
                               rtol=0, atol=1e-15)
    assert lead.max() > 0.1  # it ran far behind while the demonstration went on
    assert lead[-1] == 0.0  # and pursued the final target at the end


def test_a_qp_run_saturates_at_its_velocity_bound():
    res = run_scenario("fig6-impersistence", RunOptions(controller="qp"))
    a = res.arrays
    cap = res.summary["controller"]["rate_limit"]  # below every v_max dt of the scenario
    sat = a["velocity_saturated"]
    moved = np.abs(a["command"][1:] - a["imitator_state"][:-1])
    assert sat[1:].any()
    np.testing.assert_allclose(moved[sat[1:]], cap, rtol=1e-6)  # at the bound, not past it
    assert np.all(moved[~sat[1:]] < cap * (1 - 1e-6))
