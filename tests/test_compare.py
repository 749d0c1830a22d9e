"""Memory versus reactive: the Frechet distance by hand, post-hoc counts, and Fig. 6 right."""

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from bodymap.cli import build_parser, main, options_from_args
from bodymap.compare import (
    compare_scenario,
    discrete_frechet,
    path_fidelity,
    resample,
    subgoals_reached,
    tip_paths,
)
from bodymap.errors import ConfigError
from bodymap.report import run_scenario
from bodymap.run.factory import make_subgoals
from bodymap.run.options import ControllerOptions, RunOptions
from bodymap.subgoals import SubgoalMemory

SC = "fig6-impersistence"


def col(*xs):
    return np.array(xs, dtype=float)[:, None]


# ---------------------------------------------------------------------- Frechet by hand
def test_frechet_on_a_line_by_hand():
    # P = 0, 1, 2 and Q = 0, 2 on a line. d(i, j) = |P_i - Q_j|:
    #        Q0 Q1
    #   P0 [ 0  2 ]      c(0,0) = 0          c(0,1) = max(2, 0) = 2
    #   P1 [ 1  1 ]      c(1,0) = max(1, 0) = 1
    #   P2 [ 2  0 ]      c(1,1) = max(1, min(c(0,1), c(0,0), c(1,0))) = max(1, 0) = 1
    #                    c(2,0) = max(2, 1) = 2
    #                    c(2,1) = max(0, min(c(1,1), c(1,0), c(2,0))) = max(0, 1) = 1
    assert discrete_frechet(col(0, 1, 2), col(0, 2)) == 1.0
    assert discrete_frechet(col(0, 2), col(0, 1, 2)) == 1.0  # symmetric


def test_frechet_respects_order_unlike_hausdorff():
    # P = 0 -> 1, Q = 1 -> 0: same point sets (Hausdorff 0), opposite directions.
    # c(0,0) = |0 - 1| = 1, and every coupling starts there, so F >= 1; c(1,1) = max(1, 1) = 1.
    assert discrete_frechet(col(0, 1), col(1, 0)) == 1.0


def test_frechet_in_the_plane_by_hand():
    # P = (0,0), (1,0), (2,0); Q = (0,1), (2,1):
    #   d = [[1, sqrt5], [sqrt2, sqrt2], [sqrt5, 1]]
    #   c(0,0) = 1, c(1,0) = sqrt2, c(2,0) = sqrt5, c(0,1) = sqrt5,
    #   c(1,1) = max(sqrt2, min(sqrt5, 1, sqrt2)) = sqrt2,
    #   c(2,1) = max(1, min(c(1,1), c(1,0), c(2,0))) = max(1, sqrt2) = sqrt2
    P = np.array([[0, 0], [1, 0], [2, 0]], dtype=float)
    Q = np.array([[0, 1], [2, 1]], dtype=float)
    assert discrete_frechet(P, Q) == pytest.approx(math.sqrt(2), abs=1e-15)


def test_frechet_of_point_sets_uses_the_largest_point_distance():
    # two samples of two points each: P = {(0,0),(0,0)}, {(1,0),(5,0)};
    # Q = {(0,0),(0,0)}, {(1,0),(4,0)}. Ground distance = max over the two points:
    #   d(0,0) = 0, d(0,1) = max(1, 4) = 4, d(1,0) = max(1, 5) = 5, d(1,1) = max(0, 1) = 1
    #   c(1,1) = max(1, min(c(0,1) = 4, c(0,0) = 0, c(1,0) = 5)) = 1
    P = np.array([[[0, 0], [0, 0]], [[1, 0], [5, 0]]], dtype=float)
    Q = np.array([[[0, 0], [0, 0]], [[1, 0], [4, 0]]], dtype=float)
    assert discrete_frechet(P, Q) == 1.0
    # a point fixed in both paths adds a constant: here 3 apart -> F = max(3, 1) = 3
    P3 = np.concatenate([P, np.tile([[[0.0, 3.0]]], (2, 1, 1))], axis=1)
    Q3 = np.concatenate([Q, np.zeros((2, 1, 2))], axis=1)
    assert discrete_frechet(P3, Q3) == 3.0


def test_frechet_special_cases():
    # repeated samples do not matter; a one-sample path pairs with every sample of the other
    assert discrete_frechet(col(0, 0, 0, 1, 2, 2), col(0, 2)) == 1.0
    assert discrete_frechet(col(0), col(0, 1, 3)) == 3.0
    assert discrete_frechet(col(1, 2, 3), col(1, 2, 3)) == 0.0
    with pytest.raises(ConfigError):
        discrete_frechet(np.zeros((3, 2)), np.zeros((3, 3)))
    with pytest.raises(ConfigError):
        discrete_frechet(np.zeros((0, 2)), np.zeros((3, 2)))


def _frechet_reference(P, Q):
    """The recurrence cell by cell, as written in Eiter and Mannila (1994)."""
    n, m = len(P), len(Q)

    def d(i, j):
        return np.linalg.norm(P[i] - Q[j], axis=-1).max()

    c = np.full((n, m), np.inf)
    for i in range(n):
        for j in range(m):
            prev = min(c[i - 1, j] if i else np.inf, c[i, j - 1] if j else np.inf,
                       c[i - 1, j - 1] if i and j else np.inf)
            c[i, j] = d(0, 0) if i == j == 0 else max(d(i, j), prev)
    return c[-1, -1]


def test_frechet_matches_the_cell_by_cell_recurrence():
    rng = np.random.default_rng(7)
    for trial in range(60):
        n, m = rng.integers(1, 10, 2)
        shape = (3,) if trial % 2 else (2, 3)
        P, Q = rng.normal(size=(n, *shape)), rng.normal(size=(m, *shape))
        assert discrete_frechet(P, Q) == pytest.approx(_frechet_reference(P, Q), abs=1e-12)


def test_resample_by_hand():
    # 0 -> 1 with spacing 0.25: 4 sub-intervals; 1 -> 1.1: one; the samples are kept
    np.testing.assert_allclose(resample(col(0, 1, 1, 1.1), 0.25)[:, 0],
                               [0, 0.25, 0.5, 0.75, 1, 1.1])
    # resampling refines the discrete distance towards the continuous one: P runs 0 -> 2 in
    # one step, Q = 0, 1, 2. Discrete: c(1,1) pairs P1 = 2 with Q1 = 1 or P0 = 0 with Q1 -> 1.
    # Resampled to 0.5 both are 0, 0.5, ..., 2 and the distance is 0.
    assert discrete_frechet(col(0, 2), col(0, 1, 2)) == 1.0
    assert discrete_frechet(resample(col(0, 2), 0.5), resample(col(0, 1, 2), 0.5)) == 0.0


def test_subgoals_reached_counts_only_after_demonstration():
    S = col(0.0, 0.5, 1.0, 1.0, 2.0)  # imitator rows 0..4 (one DOF)
    eps = np.ones(1)
    # subgoal at 0.5 shown at step 0: reached at row 1. Subgoal at 0 shown at step 2: the
    # imitator was there at row 0, before it was shown: not reached. Subgoal 2.0 at step 3:
    # reached at row 4. Subgoal 1.05 at step 1 within 0.1: row 2.
    first = subgoals_reached(S, np.array([0, 2, 3, 1]), col(0.5, 0.0, 2.0, 1.05), eps, 0.1)
    assert first.tolist() == [1, -1, 4, 2]


# ---------------------------------------------------------------------- Fig. 6 right
@pytest.fixture(scope="module")
def severe():
    return compare_scenario(SC, RunOptions(), SubgoalMemory("every"), log=None)


def test_memory_reaches_every_subgoal_and_traces_the_loop(severe):
    m = severe.summary["memory"]
    assert m["converged"]
    assert m["subgoals"]["reached"] == m["subgoals"]["of"] == 101  # post hoc
    own = m["memory_own_count"]
    assert own["reached"] == own["of"] == 101 and own["dropped"] == 0
    lw = m["tip_path_length_m"]["LW"]
    assert lw["imitator"] == pytest.approx(lw["demonstrator"], rel=0.1)  # the whole loop
    assert m["path_fidelity_m"] < 0.05  # [m]; measured 0.020


def test_reactive_cuts_the_loop_short(severe):
    r = severe.summary["reactive"]
    assert r["converged"]
    lw = r["tip_path_length_m"]["LW"]
    assert lw["imitator"] < 0.6 * lw["demonstrator"]  # measured 1.09 m of 3.22 m
    assert r["subgoals"]["reached"] < r["subgoals"]["of"] / 2  # measured 8 of 101


def test_memory_fidelity_at_most_half_the_reactive_and_the_cost(severe):
    s = severe.summary
    r, m = s["reactive"], s["memory"]
    assert m["path_fidelity_m"] <= 0.5 * r["path_fidelity_m"]  # measured 0.020 vs 0.390 m
    assert s["path_fidelity_ratio_memory_over_reactive"] == pytest.approx(
        m["path_fidelity_m"] / r["path_fidelity_m"])
    x = s["memory_minus_reactive"]
    assert x["steps"] == m["steps"] - r["steps"] > 0  # measured 863 - 282 = 581
    assert x["time_s"] == pytest.approx(x["steps"] * s["dt"])
    for e in (r, m):
        assert e["final_metrics"]["relative_state"] <= 1e-3
    json.dumps(s)  # all of it serialisable as written


def test_without_a_rate_cap_both_sources_agree():
    cmp = compare_scenario(SC, RunOptions(controller=ControllerOptions(rate_limit=math.inf)), SubgoalMemory("every"), log=None)
    r, m = cmp.reactive, cmp.memory
    assert r.summary["converged"] and m.summary["converged"]
    eps = r.correspondence.eps
    gap = float(np.abs(r.arrays["imitator_state"][-1] - m.arrays["imitator_state"][-1]) @ eps)
    assert gap <= 2e-3  # both within tol = 1e-3 of the same final target
    # the two imitators' tip paths: Frechet distance (5 mm resampling), measured 3.3 mm
    tr, tm = tip_paths(r)[0], tip_paths(m)[0]
    assert discrete_frechet(resample(tr, 0.005), resample(tm, 0.005)) < 0.01
    for e in (cmp.summary["reactive"], cmp.summary["memory"]):
        assert e["path_fidelity_m"] < 0.02  # measured 0.012 and 0.010 m


def test_granularity_orders_path_fidelity():
    fid, mems = {}, {}
    for g in ("every", "keypoints", "end"):
        mems[g] = SubgoalMemory(g)
        fid[g] = path_fidelity(run_scenario(SC, subgoals=mems[g]))["all"]
    assert fid["every"] <= fid["keypoints"] <= fid["end"]  # measured 0.020, 0.021, 0.390 m
    end = mems["end"].stats
    assert end.stored_steps == end.reached_steps == [100]  # the final subgoal, nothing else
    assert mems["keypoints"].stats.stored < mems["every"].stats.stored == 101


def test_deferred_memory_starts_after_the_demonstration():
    mem = SubgoalMemory("every", deferred=True)
    res = run_scenario(SC, subgoals=mem)
    S = res.arrays["imitator_state"]
    assert res.summary["converged"] and mem.stats.reached == 101
    # row k is the state after step k; the demonstration's last step is 100, when it starts
    np.testing.assert_array_equal(S[99], S[0])
    assert np.any(S[100] != S[0])


# ---------------------------------------------------------------------- command line
def test_run_memory_options_reach_the_memory():
    args = build_parser().parse_args(["run", SC, "--out", "x", "--subgoals", "memory",
                                      "--granularity", "keypoints", "--threshold", "0.2",
                                      "--reach-tol", "0.03", "--memory-size", "7", "--deferred"])
    m = make_subgoals(options_from_args(args).subgoals)
    assert isinstance(m, SubgoalMemory)
    assert (m.granularity, m.threshold, m.reach_tol, m.max_size, m.deferred) == (
        "keypoints", 0.2, 0.03, 7, True)
    reactive = options_from_args(build_parser().parse_args(["run", SC, "--out", "x"]))
    assert make_subgoals(reactive.subgoals) is None


def test_compare_command_writes_one_folder(tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", SC, "--out", str(out), "--granularity", "every", "--every", "2",
                 "--memory-size", "64"]) == 0
    for f in ("summary.json", "compare.png", "reactive/summary.json", "reactive/trace.npz",
              "reactive/traces.png", "memory/summary.json", "memory/trace.npz"):
        assert (out / f).is_file(), f
    assert (out / "compare.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    s = json.loads((out / "summary.json").read_text())
    assert s["memory_settings"]["every"] == 2 and s["memory_settings"]["max_size"] == 64
    assert s["memory"]["path_fidelity_m"] <= 0.5 * s["reactive"]["path_fidelity_m"]
    assert "Frechet" in s["definitions"]["path_fidelity_m"]
    assert json.loads((out / "memory" / "summary.json").read_text())["subgoals"]["every"] == 2
    captured = capsys.readouterr()
    assert "path fidelity" in captured.out and "[2/2]" in captured.err  # progress on stderr


def test_example_prints_the_numbers(capsys):
    path = Path(__file__).parents[1] / "examples" / "memory_vs_reactive.py"
    spec = importlib.util.spec_from_file_location("memory_vs_reactive", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    s = mod.main([])
    out = capsys.readouterr().out
    assert "path fidelity" in out and "holds" in out
    assert s["memory"]["subgoals"]["reached"] == 101
