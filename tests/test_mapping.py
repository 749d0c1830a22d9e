"""bodymap.mapping: proposing a map from a URDF, comparing maps, searching (issue 18)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet_data
import pytest

from bodymap.bodies import get_body
from bodymap.correspondence import Correspondence
from bodymap.mapping import agreement, proposal_toml, propose_map
from bodymap.mapping.writer import effects_supported
from bodymap.retarget import load_map
from bodymap.robots import load_imitator

pytest.importorskip("pinocchio")

DATA = Path(pybullet_data.getDataPath())
QUADRUPEDS = ["a1/a1.urdf", "aliengo/aliengo.urdf", "laikago/laikago_toes_zup.urdf",
              "mini_cheetah/mini_cheetah.urdf"]


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("BODYMAP_CACHE", str(tmp_path_factory.getbasetemp() / "robot-cache"))


def _erd(rel: str) -> Path:
    from bodymap.robots import _example_robot_data_share

    return _example_robot_data_share() / "example-robot-data" / "robots" / rel


def _hand_written(name: str) -> Correspondence:
    return load_map(f"humanoid-{name}", get_body("humanoid"), load_imitator(name).model)[0]


# ------------------------------------------------------------------------- agreement
@pytest.mark.parametrize("name", ["a1", "go2", "g1"])
def test_proposed_map_agrees_with_the_hand_written_one(name):
    P = propose_map(name)
    H = _hand_written(name)
    # every joint either map drives, compared row set and signs: computed here, not trusted
    cols = [c for c in H.columns if H.matrix[:, H.columns.index(c)].any()
            or P.correspondence.matrix[:, P.correspondence.columns.index(c)].any()]
    same = []
    for c in cols:
        h = {H.rows[i]: np.sign(H.matrix[i, H.columns.index(c)])
             for i in np.flatnonzero(H.matrix[:, H.columns.index(c)])}
        pc = P.correspondence
        p = {pc.rows[i]: np.sign(pc.matrix[i, pc.columns.index(c)])
             for i in np.flatnonzero(pc.matrix[:, pc.columns.index(c)])}
        if h == p:
            same.append(c)
        else:
            print(f"{name}: {c}: proposed {p}, hand-written {h}")
    share = len(same) / len(cols)
    print(f"{name}: {len(same)}/{len(cols)} joints agree ({share:.0%})")
    assert share >= 0.9
    A = agreement(P.correspondence, H)
    assert A.share == pytest.approx(share) and set(A.agree) == set(same)
    # the offset is the standing pose
    assert np.allclose(P.correspondence.offset, load_imitator(name).standing)


@pytest.mark.parametrize("name", ["panda", "dual-panda"])
def test_proposed_rig_map_has_the_hand_written_pairings_and_signs(name):
    P = propose_map(name)
    H = _hand_written(name)
    C = P.correspondence
    hw = [(r, c, w) for r, c, w in H.nonzero()]
    ok = [(r, c) for r, c, w in hw if np.sign(C.weight(r, c)) == np.sign(w)]
    for r, c, w in hw:
        if (r, c) not in ok:
            print(f"{name}: {r} -> {c}: hand-written {w:+g}, proposed {C.weight(r, c):+g}")
    print(f"{name}: {len(ok)}/{len(hw)} hand-written weights proposed alike; over every "
          f"joint either drives: {agreement(C, H).share:.0%} (the proposal also drives the "
          "wrists and the upper-arm roll, which the hand-written map leaves at the ready pose)")
    assert len(ok) / len(hw) >= 0.9


def _tip(body, state, segment):
    return body.fk_rigid(state).tip[body.segment_index(segment)]


def test_g1_proposed_signs_move_the_limb_the_humanoid_s_way():
    """The check of tests/test_named_robots.py, on the proposal: each humanoid DOF moved by
    +delta moves its limb's next point as the G1 joint moved by weight * delta moves the G1's
    (cosine > 0.5), with the points taken from the test there, not from the proposer."""
    from test_named_robots import _G1_POINTS

    body = get_body("humanoid")
    im = load_imitator("g1")
    r = im.model
    P = propose_map("g1")
    delta = 1e-3
    for row, col, w in P.correspondence.nonzero():
        h_point, link, offset = _G1_POINTS[row.split(".")[0]]
        s = body.rest_state()
        a = _tip(body, s, h_point)
        s[body.dof_index(row)] += delta
        u_h = _tip(body, s, h_point) - a

        def point(q, link=link, offset=offset):
            r.update(q)
            return r.frame_rotation(link) @ np.array(offset) + r.frame_position(link)

        q = im.standing.copy()
        b = point(q)
        q[r.dof_index(col)] += w * delta
        u_r = point(q) - b
        cos = u_h @ u_r / (np.linalg.norm(u_h) * np.linalg.norm(u_r))
        assert cos > 0.5, (row, col, w, u_h, u_r)


def test_a1_knees_fold_when_the_human_knees_fold():
    """Flexion maps to flexion (the a1's knees bend backwards, the human's forwards): the
    human knee bent by +delta from the reference pose brings the ankle nearer the hip; the
    a1 calf moved by weight * delta brings its toe nearer its hip (computed here)."""
    body = get_body("humanoid")
    im = load_imitator("a1")
    r = im.model
    P = propose_map("a1")
    from bodymap.mapping.chains import reference_state

    for row, col, w in P.correspondence.nonzero():
        if not col.endswith("_lower_joint"):
            continue
        leg = row[0]  # L or R
        s = reference_state(body)
        hip = body.fk_rigid(s).base[body.segment_index(f"{leg}H")]
        d0 = np.linalg.norm(_tip(body, s, f"{leg}K") - hip)
        s[body.dof_index(row)] += 1e-3
        d1 = np.linalg.norm(_tip(body, s, f"{leg}K") - hip)
        q = im.standing.copy()
        r.update(q)
        leg_r = col.split("_")[0]
        h0 = np.linalg.norm(r.frame_position(f"{leg_r}_toe") - r.frame_position(f"{leg_r}_hip"))
        q[r.dof_index(col)] += w * 1e-3
        r.update(q)
        h1 = np.linalg.norm(r.frame_position(f"{leg_r}_toe") - r.frame_position(f"{leg_r}_hip"))
        assert np.sign(d1 - d0) == np.sign(h1 - h0) != 0, (row, col, w)


def test_a1_knee_weight_lifts_the_foot_15_percent_of_the_leg():
    """The quadruped knee weight (bodymap.mapping.crouch.knee_weight) is the hand-written
    map's 0.3 on the a1; the lift it gives, computed here: the walk's knee flexion (1.36 rad)
    times the weight brings the toe 15 % of the thigh + calf length nearer the hip."""
    P = propose_map("a1")
    im = load_imitator("a1")
    r = im.model
    for row, col, w in P.correspondence.nonzero():
        if not col.endswith("_lower_joint"):
            continue
        assert abs(w) == pytest.approx(0.3, abs=0.02)
        leg = col.split("_")[0]
        q = im.standing.copy()

        def reach(q, leg=leg):
            r.update(q)
            return np.linalg.norm(r.frame_position(f"{leg}_toe")
                                  - r.frame_position(f"{leg}_upper_joint"))

        before = reach(q)
        flex = 1.36 if row.startswith("L") else -1.36  # LK.theta > 0, RK.theta < 0 flex
        q[r.dof_index(col)] += w * flex
        lift = before - reach(q)
        assert lift == pytest.approx(0.15 * 0.4, abs=0.01)  # a1: thigh and calf 0.2 m


def test_a_straight_legged_quadruped_stands_on_bent_legs():
    from bodymap.balance.geometry import SupportPolygon
    from bodymap.standing import foot_bottoms

    P = propose_map(DATA / "aliengo/aliengo.urdf")
    assert "bent legs" in P.standing_source
    im = load_imitator(DATA / "aliengo/aliengo.urdf", free_base=True)
    r = im.model
    pose = P.correspondence.offset
    for leg in ("FR", "FL", "RR", "RL"):
        assert pose[r.dof_index(f"{leg}_lower_joint")] < -1.2  # the knee bent
    assert r.within_limits(pose)
    z = foot_bottoms(r, pose)
    assert np.ptp(z) < 1e-3  # level feet
    r.update(pose)
    xy = r.foot_positions()[:, :2]
    assert SupportPolygon(xy).signed_distance(r.com()[:2]) > 0.02


# ------------------------------------------------------------------------- other robots
def _sides_ok(P) -> None:
    for cp in P.chains:
        rc, dc = P.robot_chains[cp.robot], P.demo_chains[cp.demo]
        assert rc.side == dc.side, (rc.name, dc.name)


@pytest.mark.parametrize("rel", QUADRUPEDS)
def test_propose_on_every_pybullet_data_quadruped(rel, tmp_path):
    P = propose_map(DATA / rel)
    assert len(P.chains) == 4
    _sides_ok(P)
    demo = {P.demo_chains[cp.demo].name for cp in P.chains}
    assert demo == {"LS-LE-LW", "RS-RE-RW", "LH-LK-LAn", "RH-RK-RAn"}
    for cp in P.chains:  # the front legs from the arms, the rear ones from the legs
        rc, dc = P.robot_chains[cp.robot], P.demo_chains[cp.demo]
        assert (rc.base[0] > 0) == (dc.name[1] == "S"), (rc.name, dc.name)
    mapped = {j.column for j in P.joints}
    assert len(mapped) >= 10  # thighs, calves, rear hips
    assert all(j.check > 0 for j in P.joints)
    out = tmp_path / "map.toml"
    out.write_text(proposal_toml(P))
    im = load_imitator(DATA / rel, free_base=True)
    C, _ = load_map(out, get_body("humanoid"), im.model)
    assert C == P.correspondence


@pytest.mark.parametrize(("rel", "chains"), [
    ("talos_data/robots/talos_reduced.urdf", {"torso", "head", "LS-LE-LW", "RS-RE-RW",
                                               "LH-LK-LAn", "RH-RK-RAn"}),
    ("solo_description/robots/solo12.urdf", {"LS-LE-LW", "RS-RE-RW", "LH-LK-LAn",
                                             "RH-RK-RAn"}),
    ("anymal_b_simple_description/robots/anymal.urdf", {"LS-LE-LW", "RS-RE-RW", "LH-LK-LAn",
                                                        "RH-RK-RAn"}),
])
def test_propose_on_example_robot_data_robots_without_a_map(rel, chains):
    P = propose_map(_erd(rel))
    assert {P.demo_chains[cp.demo].name for cp in P.chains} == chains
    _sides_ok(P)
    assert all(j.check > 0 for j in P.joints)
    n_foot = sum(P.robot_chains[cp.robot].foot for cp in P.chains)
    assert n_foot == (2 if "talos" in rel else 4)


# ------------------------------------------------------------------------- the file
def test_written_file_is_commented_and_loads_as_the_proposal(tmp_path):
    P = propose_map("a1")
    text = proposal_toml(P, "bodymap map propose a1 -o map.toml")
    assert "# Chains (robot -> demonstrator)" in text and "Left unmapped" in text
    assert "FR_hip_joint: gait rule" in text
    out = tmp_path / "a1.toml"
    out.write_text(text)
    C = Correspondence.load(out)
    assert C == Correspondence.load(out) and C.imitator == "a1"
    body = get_body("humanoid")
    D, _ = load_map(out, body, load_imitator("a1").model)
    assert D == P.correspondence
    # the effects table pairs each foot with a demonstrator point, the front feet following
    # the diagonal leg's contacts (a trot)
    fronts = {e.frame: e.contact for e in P.effects if e.contact}
    assert fronts == {"FL_toe": "RK", "FR_toe": "LK"}
    assert effects_supported()  # the map loader reads [[effects]]: the table is written
    assert D.effects == P.correspondence.effects and len(D.effects) == 4
    assert {e.frame: e.point for e in D.effects} == {"FL_toe": "LE", "FR_toe": "RE",
                                                     "RL_toe": "LK", "RR_toe": "RK"}
    commented = tmp_path / "commented.toml"
    commented.write_text(proposal_toml(P, effects_table=False))
    assert "# [[effects]]" in commented.read_text()
    assert load_map(commented, body, load_imitator("a1").model)[0].effects == ()


def test_cli_propose_writes_a_map_that_retargets(tmp_path, capsys):
    from bodymap.cli import main
    from bodymap.retarget import Retargeter

    out = tmp_path / "go2.toml"
    assert main(["map", "propose", "go2", "-o", str(out)]) == 0
    assert "4 chains paired" in capsys.readouterr().out
    rt = Retargeter("go2", out)
    assert np.allclose(rt.start.pose, load_imitator("go2").standing)


# ------------------------------------------------------------------------- compare
def test_run_metrics_reads_any_metric_and_quality_section():
    from bodymap.mapping import run_metrics

    s = {"metrics": {"relative_state": {"final": 0.1, "max": 1.0},
                     "effect": {"final": 0.02, "max": 0.3}},
         "quality": {"skating": {"share": 0.25}, "floating_mm": 3.0, "note": "text"},
         "retarget": {"tracking": {"rms_error_rad": 0.05}, "joint_limits": {"violations": 2},
                      "balance": {"max_tilt_deg": 4.0, "fell": True}, "finished_clip": False}}
    m = run_metrics(s)
    assert m == {"metric.relative_state.final": 0.1, "metric.relative_state.max": 1.0,
                 "metric.effect.final": 0.02, "metric.effect.max": 0.3,
                 "quality.skating.share": 0.25, "quality.floating_mm": 3.0,
                 "tracking.rms_error_rad": 0.05, "limits.violations": 2.0,
                 "balance.max_tilt_deg": 4.0, "balance.fell": 1.0, "finished": 0.0}


def test_compare_maps_on_the_same_clip(tmp_path):
    from bodymap.mapping.evaluate import compare_maps, metrics_figure, metrics_table

    prop = tmp_path / "proposed.toml"
    prop.write_text(proposal_toml(propose_map("a1")))
    res = compare_maps("a1", ["humanoid-a1", str(prop)], ["humanoid3d_walk.txt"], seconds=0.4)
    assert [r.label for r in res] == ["humanoid-a1", "proposed"]
    for r in res:
        m = r.runs["humanoid3d_walk.txt"]
        assert m["finished"] == 1.0 and m["balance.fell"] == 0.0
        # the hand-written map has no [[effects]]: it is measured with the proposal's pairs
        assert {"metric.relative_state.final", "metric.action.max", "metric.effect.final",
                "metric.effect.mean", "tracking.rms_error_rad"} <= set(m)
    none = compare_maps("a1", ["humanoid-a1"], ["humanoid3d_walk.txt"], seconds=0.4,
                        effects_from="")
    # the same map, run alone and without lent effect pairs, gives the same joint numbers
    # (the QP's effect weight is 0: the pairs measure, they do not move the robot)
    assert none[0].runs["humanoid3d_walk.txt"]["metric.relative_state.final"] == \
        res[0].runs["humanoid3d_walk.txt"]["metric.relative_state.final"]
    table = metrics_table(res)
    assert table.splitlines()[0].split() == ["metric", "humanoid-a1", "proposed"]
    assert "metric.relative_state.final" in table
    png = metrics_figure(res, tmp_path / "c.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ------------------------------------------------------------------------- search
def test_search_is_deterministic_with_a_seed(tmp_path):
    from bodymap.mapping.search import search_map

    start = tmp_path / "a1.toml"
    start.write_text(proposal_toml(propose_map("a1")))
    kw = {"seconds": 0.3, "budget": 8, "popsize": 4, "seed": 5}
    a = search_map("a1", str(start), ["humanoid3d_walk.txt"], jobs=1, **kw)
    b = search_map("a1", str(start), ["humanoid3d_walk.txt"], jobs=2, **kw)
    assert a.evaluations == b.evaluations == 8
    assert a.best_score == b.best_score and a.best_score <= a.start_score
    assert a.best == b.best
    assert np.array_equal(a.best.offset, b.best.offset)
    # the result is a loadable map of the same robot
    out = tmp_path / "best.toml"
    a.best.save(out)
    assert Correspondence.load(out).shape == a.best.shape
    assert math.isfinite(a.seconds) and a.history[-1][1] == a.best_score


def test_cli_search_from_the_proposal(tmp_path, capsys):
    from bodymap.cli import main

    out = tmp_path / "searched.toml"
    assert main(["map", "search", "a1", "--motions", "humanoid3d_walk.txt", "--seconds",
                 "0.2", "--budget", "2", "--popsize", "2", "--jobs", "1", "-o", str(out)]) == 0
    assert "2 candidates" in capsys.readouterr().out
    text = out.read_text()
    assert text.startswith("# Searched by `bodymap map search` (CMA-ES, seed 1")
    C, _ = load_map(out, get_body("humanoid"), load_imitator("a1").model)
    assert len(C.effects) == 4 and C.has_offset


def test_agreement_of_a_map_with_itself_and_a_flipped_sign():
    H = _hand_written("a1")
    assert agreement(H, H).share == 1.0
    F = H.inverted(["FL_upper_joint"])
    A = agreement(F, H)
    assert A.differ.keys() == {"FL_upper_joint"} and A.share == pytest.approx(9 / 10)
