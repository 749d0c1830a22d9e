"""Subgoal sources: reactive, and the bounded memory (granularity, pursuit, drops, deferred)."""

import math

import numpy as np
import pytest

from bodymap.bodies import get_body
from bodymap.control.paper import PaperController
from bodymap.errors import ConfigError
from bodymap.mappings import get_mapping
from bodymap.motion.scripted import function_demonstration
from bodymap.run.session import run_imitation
from bodymap.sim.kinematic import KinematicWorld
from bodymap.subgoals import ReactiveSubgoals, SubgoalMemory, chord_deviation

EPS2 = np.ones(2)


def feed(source, points, end=True):
    """Reset ``source`` on 2 DOFs and observe ``points`` as demonstration steps 0, 1, ..."""
    source.reset(EPS2, 1e-3)
    for k, p in enumerate(points):
        source.observe(k, np.asarray(p, dtype=float))
    if end:
        source.end_demonstration()
    return source


def line(n, step=0.01):
    return [(step * k, 0.0) for k in range(n)]


def test_reactive_is_the_latest_target():
    r = feed(ReactiveSubgoals(), [(0, 0), (1, 2)], end=False)
    np.testing.assert_array_equal(r.current(np.zeros(2)), [1, 2])
    assert not r.finished(np.array([1.0, 2.0]))  # the demonstration is not over
    r.end_demonstration()
    assert r.finished(np.array([1.0, 2.0005]))  # 0.0005 <= tol 1e-3
    assert not r.finished(np.array([1.0, 2.002]))


def test_every_k_steps_plus_the_final_target():
    m = feed(SubgoalMemory("every", every=3), line(8))
    assert m.stats.stored_steps == [0, 3, 6, 7]  # step 7, the last, is always stored
    m = feed(SubgoalMemory("every", every=1), line(4))
    assert m.stats.stored_steps == [0, 1, 2, 3]  # the last already stored: not twice


def test_keypoints_at_a_turn():
    # right along x for 5 steps of 0.01, then up along y: the corner (0.05, 0) is step 5
    pts = line(6) + [(0.05, 0.01 * k) for k in range(1, 6)]
    m = feed(SubgoalMemory("keypoints", threshold=1.0), pts)
    assert m.stats.stored_steps == [0, 5, 10]


def test_keypoints_by_distance():
    # a straight line with steps of 0.01: the target at step k-1 is stored once it is more
    # than 0.035 from the last stored one, i.e. 4 steps (0.04) on: steps 0, 4, 8, then the end
    m = feed(SubgoalMemory("keypoints", threshold=0.035), line(11))
    assert m.stats.stored_steps == [0, 4, 8, 10]


def test_end_only_holds_still_until_the_end():
    m = feed(SubgoalMemory("end"), line(5), end=False)
    here = np.array([0.3, 0.3])
    np.testing.assert_array_equal(m.current(here), here)  # nothing stored: hold still
    m.end_demonstration()
    assert m.stats.stored_steps == [4]
    np.testing.assert_allclose(m.current(here), [0.04, 0.0])


def test_deferred_holds_still_until_the_end():
    m = feed(SubgoalMemory("every", deferred=True), line(5), end=False)
    here = np.array([0.3, 0.3])
    np.testing.assert_array_equal(m.current(here), here)
    m.end_demonstration()
    np.testing.assert_allclose(m.current(here), [0.0, 0.0])  # now the oldest


def test_pursuit_pops_reached_subgoals_in_order():
    m = feed(SubgoalMemory("every", reach_tol=0.007), line(5))  # subgoals at x = 0 .. 0.04
    # at x = 0.005: subgoals 0 and 1 are 0.005 away (reached), subgoal 2 is 0.015 away
    np.testing.assert_allclose(m.current(np.array([0.005, 0.0])), [0.02, 0.0])
    assert m.stats.reached_steps == [0, 1]
    np.testing.assert_allclose(m.current(np.array([0.02, 0.0])), [0.03, 0.0])
    # at x = 0.035 subgoal 3 is reached (0.005); the final one (0.04) needs the run's tol
    np.testing.assert_allclose(m.current(np.array([0.035, 0.0])), [0.04, 0.0])
    assert m.stats.reached_steps == [0, 1, 2, 3]
    assert not m.finished(np.array([0.035, 0.0]))  # 0.005 > tol 1e-3
    assert m.finished(np.array([0.0395, 0.0]))  # 0.0005 <= 1e-3
    assert m.stats.reached_steps == [0, 1, 2, 3, 4]
    assert m.pending == 0


def test_newest_subgoal_is_held_while_the_demonstration_goes_on():
    m = feed(SubgoalMemory("every"), [(0, 0), (0.1, 0)], end=False)
    np.testing.assert_allclose(m.current(np.zeros(2)), [0.1, 0.0])  # subgoal 0 reached
    np.testing.assert_allclose(m.current(np.array([0.1, 0.0])), [0.1, 0.0])  # held, not popped
    assert m.pending == 1 and m.stats.reached_steps == [0]


def test_chord_deviation_by_hand():
    # b = (1, 1) between a = (0, 0) and c = (2, 0): |ab| = |bc| = 2 (L1), w = 1/2, chord point
    # (1, 0), deviation |1 - 1| + |1 - 0| = 1
    assert chord_deviation(EPS2, np.zeros(2), np.array([1.0, 1]), np.array([2.0, 0])) == 1.0
    # eps masks a DOF out: only x counts, and b is on the chord in x
    assert chord_deviation(np.array([1.0, 0]), np.zeros(2), np.array([1.0, 1]),
                           np.array([2.0, 0])) == 0.0


def test_full_memory_drops_the_subgoal_that_changes_the_path_least():
    # A (0,0), B (1,1), C (2,0), D (3,0) with room for 3. When D arrives:
    #   B: chord A-C, w = 2/(2+2) = 1/2 -> (1, 0); deviation 0 + 1 = 1
    #   C: chord B-D, |BC| = 2, |CD| = 1, w = 2/3 -> (1 + 2/3 * 2, 1 - 2/3) = (7/3, 1/3);
    #      deviation |2 - 7/3| + |0 - 1/3| = 2/3   -> C (step 2) is dropped
    m = feed(SubgoalMemory("every", max_size=3, deferred=True), [(0, 0), (1, 1), (2, 0), (3, 0)],
             end=False)
    assert m.stats.dropped_steps == [2]
    assert m.stats.dropped_deviation == [pytest.approx(2 / 3)]
    assert m.pending_steps().tolist() == [0, 1, 3]
    s = m.summary()
    assert s["subgoals_dropped"] == 1 and s["dropped_at_steps"] == [2]
    assert "drop" in s["drop_policy"]


def test_drop_bounds_accumulate_over_earlier_drops():
    # as above, then E (4,0) arrives with A, B, D pending and the stretch B-D bounded by 2/3:
    #   B: chord A-D, |AB| = 2, |BD| = 2 + 1 = 3, w = 2/5 -> (1.2, 0); deviation 0.2 + 1 = 1.2;
    #      bound 1.2 + max(0, 2/3) = 1.8667
    #   D: chord B-E, |BD| = 3, |DE| = 1, w = 3/4 -> (1 + 3/4 * 3, 1 - 3/4) = (3.25, 0.25);
    #      deviation 0.25 + 0.25 = 0.5; bound 0.5 + max(2/3, 0) = 7/6   -> D is dropped
    m = feed(SubgoalMemory("every", max_size=3, deferred=True),
             [(0, 0), (1, 1), (2, 0), (3, 0), (4, 0)], end=False)
    assert m.stats.dropped_steps == [2, 3]
    assert m.stats.dropped_deviation == [pytest.approx(2 / 3), pytest.approx(7 / 6)]
    assert m.pending_steps().tolist() == [0, 1, 4]
    assert m.summary()["dropped_max_error_bound_rad"] == pytest.approx(7 / 6)


def test_the_pursued_and_newest_are_never_dropped():
    m = feed(SubgoalMemory("every", max_size=2, deferred=True), line(50))
    assert m.pending_steps().tolist() == [0, 49]
    assert m.stats.dropped_steps == list(range(1, 49))


@pytest.mark.parametrize("kwargs", [{"granularity": "coarse"}, {"every": 0}, {"max_size": 1},
                                    {"reach_tol": 0}, {"threshold": -1}, {"turn_deg": 180},
                                    {"reach_tol": math.inf}, {"patience": 0},
                                    {"patience": True}])
def test_bad_settings_are_refused(kwargs):
    with pytest.raises(ConfigError):
        SubgoalMemory(**kwargs)


def test_a_subgoal_out_of_reach_is_given_up_after_patience_steps():
    # subgoals at x = 0, 1, 2, 3; the imitator stuck at x = -1 (1 away from the first)
    m = feed(SubgoalMemory("every", reach_tol=0.1, patience=3), [(x, 0) for x in range(4)])
    stuck = np.array([-1.0, 0.0])
    goals = [m.current(stuck)[0] for _ in range(9)]
    # 1 step to start watching, 3 without progress: given up on the 4th call, then the next
    assert goals == [0, 0, 0, 1, 1, 1, 2, 2, 2]
    assert m.stats.given_up_steps == [0, 1] and m.stats.reached_steps == []
    # the final subgoal is never given up
    assert [m.current(stuck)[0] for _ in range(10)] == [3] * 10
    assert m.stats.given_up_steps == [0, 1, 2]
    s = m.summary()
    assert s["patience"] == 3 and s["subgoals_given_up"] == 3 and s["subgoals_reached"] == 0


def test_a_subgoal_being_approached_is_not_given_up():
    m = feed(SubgoalMemory("every", reach_tol=0.1, patience=2), [(0, 0), (5, 0), (9, 0)])
    # 0.05 closer each step: more than reach_tol / 10, progress every time
    x = -2.0
    for _ in range(30):
        assert m.current(np.array([x, 0.0]))[0] == 0
        x += 0.05
    assert m.stats.given_up_steps == []
    # without patience (the default) nothing is ever given up
    m = feed(SubgoalMemory("every", reach_tol=0.1), [(0, 0), (5, 0), (9, 0)])
    assert all(m.current(np.array([-1.0, 0.0]))[0] == 0 for _ in range(100))


def long_loops(loops=10):
    """The Fig. 6 left-arm loop drawn ``loops`` times (4 s each, 20 steps/s)."""
    h = get_body("humanoid")
    d = math.radians
    return function_demonstration(h, 4.0 * loops, 0.05, {
        "LS.theta": lambda t: d(-40) + d(30) * np.sin(2 * np.pi * t / 4),
        "LS.phi": lambda t: d(20) + d(30) * np.cos(2 * np.pi * t / 4),
    }, name="loops")


def test_memory_at_its_bound_keeps_working_and_says_what_it_dropped():
    demo = long_loops(10)  # 801 steps, each one a subgoal
    C = get_mapping("fig6-partial")
    b = get_body(C.imitator)
    mem = SubgoalMemory("every", max_size=16)
    res = run_imitation(demo, C, b, PaperController(0.5, 0.005),
                        KinematicWorld(b.lower, b.upper, demo.dt), mem, max_steps=20_000)
    s = res.summary["subgoals"]
    assert res.summary["converged"]
    assert s["peak_pending"] == 16  # it did fill up, and never held more
    assert s["subgoals_stored"] == demo.n_steps
    assert s["subgoals_dropped"] > 0
    assert s["subgoals_reached"] + s["subgoals_dropped"] == s["subgoals_stored"]
    dropped = mem.stats.dropped_steps
    assert s["dropped_at_steps"] == dropped[:1000]
    assert len(set(dropped)) == len(dropped) and demo.n_steps - 1 not in dropped
    assert mem.subgoal_steps() == mem.stats.reached_steps  # the kept ones, all reached in order
    assert 0 < s["dropped_max_error_bound_rad"] < math.inf
