"""The run replay page (bodymap.view): its scene data, the file, the command, and the page in
headless Chromium (skipped where Debian's ``chromium`` is not installed)."""

from __future__ import annotations

import base64
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from bodymap.cli import main
from bodymap.report import run_scenario
from bodymap.robots import load_imitator
from bodymap.run.options import RunOptions
from bodymap.view import REPORT_FILE, view_folder
from bodymap.view.meshes import cluster_vertices, visual_meshes
from bodymap.view.page import THREE_VERSION, scene_json
from bodymap.view.scene import build_scene


def _scene_data(html: str) -> dict:
    m = re.search(r'<script id="scene-data" type="application/json">(.*?)</script>', html, re.DOTALL)
    assert m, "no scene data in the page"
    return json.loads(m.group(1).replace("<\\/", "</"))


def _f32(text: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(text), dtype="<f4")


# ----------------------------------------------------------------------------- meshes
def test_cluster_vertices_simplifies_a_sphere_and_keeps_its_size():
    import trimesh

    s = trimesh.creation.icosphere(subdivisions=4, radius=0.1)  # 5120 faces
    v, f = cluster_vertices(s.vertices, s.faces, cells=10)
    assert 100 < len(f) < len(s.faces) / 4
    assert f.max() < len(v) and f.dtype == np.uint32
    r = np.linalg.norm(v, axis=1)
    assert np.all(r < 0.1 + 1e-6) and r.min() > 0.08  # cluster means lie just inside
    # no collapsed nor repeated triangle
    assert np.all((f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2]))
    assert len({tuple(np.roll(t, -int(np.argmin(t)))) for t in f}) == len(f)


def test_a1_visual_meshes_every_link_with_a_visual():
    im = load_imitator("a1")
    vm = visual_meshes(im.urdf)
    assert not vm.skipped
    assert {"trunk", "FR_lower", "RL_upper"} <= {m.link for m in vm.links}
    trunk = next(m for m in vm.links if m.link == "trunk")
    ext = np.ptp(trunk.vertices, axis=0)
    assert 0.25 < ext[0] < 0.45 and ext[0] > ext[1]  # the a1's body: ~0.37 m long, x forward
    assert vm.n_faces < 40000


# ----------------------------------------------------------------------------- scene
def test_link_poses_match_pybullet_forward_kinematics():
    """The scene's link poses (Pinocchio FK of the trace) equal PyBullet's for the same
    state and base pose."""
    im = load_imitator("a1")
    rng = np.random.default_rng(3)
    K = 4
    states = np.clip(im.standing + rng.normal(0, 0.3, (K, im.model.n_dofs)), im.lower, im.upper)
    q = rng.normal(size=(K, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    base = np.column_stack([rng.normal(0, 0.5, (K, 3)), q])
    arrays = {"imitator_state": states, "t": np.arange(K) * 0.1,
              "base_position": base[:, :3], "base_orientation": base[:, 3:]}
    sc = build_scene(arrays, {"dt": 0.1}, None, im.model)
    cid = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(im.urdf), physicsClientId=cid)
        movable = [j for j in range(p.getNumJoints(body, physicsClientId=cid))
                   if p.getJointInfo(body, j, physicsClientId=cid)[2] != p.JOINT_FIXED]
        link_index = {p.getJointInfo(body, j, physicsClientId=cid)[12].decode(): j
                      for j in range(p.getNumJoints(body, physicsClientId=cid))}
        # PyBullet places a body by its base's inertial frame; the trace gives the link frame
        lip, lio = p.getDynamicsInfo(body, -1, physicsClientId=cid)[3:5]
        for k in range(K):
            com = p.multiplyTransforms(base[k, :3], base[k, 3:], lip, lio)
            p.resetBasePositionAndOrientation(body, *com, physicsClientId=cid)
            for j, v in zip(movable, states[k]):
                p.resetJointState(body, j, float(v), physicsClientId=cid)
            for name in ("FR_lower", "RL_toe", "trunk"):
                i = sc.link_names.index(name)
                if name in link_index:
                    ls = p.getLinkState(body, link_index[name], computeForwardKinematics=True,
                                        physicsClientId=cid)
                    pos, orn = np.array(ls[4]), np.array(ls[5])
                else:  # the root link: its inertial frame back to its link frame
                    c = p.getBasePositionAndOrientation(body, physicsClientId=cid)
                    pos, orn = (np.array(x) for x in p.multiplyTransforms(
                        *c, *p.invertTransform(lip, lio)))
                np.testing.assert_allclose(sc.link_poses[k, i, :3], pos, atol=1e-5)
                # a quaternion and its negative are one rotation
                assert abs(abs(float(np.dot(sc.link_poses[k, i, 3:], orn))) - 1) < 1e-5
    finally:
        p.disconnect(cid)


def test_contacts_and_effects_drawn_when_the_trace_has_them():
    res = run_scenario("fig4-identity", RunOptions(max_steps=20))
    a = dict(res.arrays)
    K = len(a["t"])
    sc0 = scene_json(build_scene(a, res.summary, res.demonstrator, res.imitator, res.fk), a["t"])
    assert sc0["contacts"] is None and sc0["effects"] is None
    T = K - 3  # labels of the demonstration's steps only: the last one held after it
    src = np.zeros((T, 2), bool)
    src[::2, 0] = True
    src[1::2, 1] = True
    a.update(contact_names=np.array(["LK", "RK"]), contact_source=src,
             effect_names=np.array(["LK->LK"]), effect_target=np.full((K, 1, 3), 0.25),
             effect_position=np.full((K, 1, 3), 0.5))
    d = scene_json(build_scene(a, res.summary, res.demonstrator, res.imitator, res.fk), a["t"])
    flags = np.frombuffer(base64.b64decode(d["contacts"]["flags"]), np.uint8).reshape(K, 2)
    np.testing.assert_array_equal(flags[:T], src)
    np.testing.assert_array_equal(flags[T:], np.tile(src[-1], (K - T, 1)))
    names = d["demonstrator"]["names"]
    assert [names[i] for i in d["contacts"]["segments"]] == ["LK", "RK"]
    np.testing.assert_array_equal(_f32(d["effects"]["target"]), 0.25)
    np.testing.assert_array_equal(_f32(d["effects"]["position"]), 0.5)


def test_effect_positions_checked_against_the_replayed_frames():
    im = load_imitator("a1")
    K = 3
    states = np.tile(im.standing, (K, 1))
    base = np.tile([0.0, 0.0, 0.3, 0, 0, 0, 1], (K, 1))
    arrays = {"imitator_state": states, "t": np.arange(K) * 0.1,
              "base_position": base[:, :3], "base_orientation": base[:, 3:]}
    robot = im.model
    robot.update(states[0], base[0])
    toe = robot.frame_position("FR_toe")
    good = dict(arrays, effect_names=np.array(["RE->FR_toe"]),
                effect_target=np.tile(toe, (K, 1, 1)), effect_position=np.tile(toe, (K, 1, 1)))
    assert not build_scene(good, {"dt": 0.1}, None, robot).notes
    low = dict(good, effect_position=good["effect_position"] - [0, 0, 0.3])  # identity base
    notes = build_scene(low, {"dt": 0.1}, None, robot).notes
    assert len(notes) == 1 and "0.300 m" in notes[0] and "FR_toe" in notes[0]


def test_side_by_side_on_the_ground_on_one_scale():
    res = run_scenario("fig5-quadruped-legs", RunOptions(max_steps=10))
    d = scene_json(build_scene(res.arrays, res.summary, res.demonstrator, res.imitator,
                               res.fk), res.arrays["t"])
    K = d["frames"]
    demo = np.concatenate([_f32(d["demonstrator"]["base"]), _f32(d["demonstrator"]["tip"])])
    im = np.concatenate([_f32(d["imitator"]["base"]), _f32(d["imitator"]["tip"])])
    demo, im = demo.reshape(2, K, -1, 3), im.reshape(2, K, -1, 3)
    assert abs(demo[:, 0, :, 2].min()) < 1e-6 and abs(im[:, 0, :, 2].min()) < 1e-6
    assert demo[..., 1].min() > im[..., 1].max()  # the demonstrator beside the imitator
    # the same metres as the bodies' own FK: segment lengths kept
    L = np.linalg.norm(demo[1, 0] - demo[0, 0], axis=1)
    np.testing.assert_allclose(L, res.demonstrator._lengths, atol=1e-6)


# ----------------------------------------------------------------------------- files
def test_run_folder_has_a_deterministic_self_contained_page(tmp_path):
    res = run_scenario("fig6-impersistence", RunOptions(max_steps=30))
    res.write(tmp_path / "a")
    res.write(tmp_path / "b")
    page = (tmp_path / "a" / REPORT_FILE).read_text()
    assert page == (tmp_path / "b" / REPORT_FILE).read_text()
    # nothing is fetched: no http(s) address outside the inlined code's comments and data
    body = re.sub(r"data:text/javascript;base64,[A-Za-z0-9+/=]+", "", page)
    assert not re.search(r"""(src|href)=["']?https?:""", body)
    assert f"three.js {THREE_VERSION}" in page
    # rebuilt from the folder's files alone: the same page
    view_folder(tmp_path / "b", rebuild=True)
    assert (tmp_path / "b" / REPORT_FILE).read_text() == page
    d = _scene_data(page)
    assert d["frames"] == len(res.arrays["t"])
    assert [s["label"].split(" ")[0] for s in d["series"]] == ["relative-state",
                                                              "absolute-state", "action"]


def test_the_same_run_twice_gives_the_same_page(tmp_path):
    for k in (1, 2):  # wall-clock times differ between the two runs' summaries
        assert main(["run", "fig4-identity", "--max-steps", "15", "--out",
                     str(tmp_path / f"r{k}")]) == 1  # cut short: not converged
    a, b = ((tmp_path / f"r{k}" / REPORT_FILE).read_bytes() for k in (1, 2))
    assert a == b


def test_view_command_prints_the_path_and_rebuilds(tmp_path, capsys):
    res = run_scenario("fig4-identity", RunOptions(max_steps=10))
    res.write(tmp_path / "run", figures=False)
    assert not (tmp_path / "run" / REPORT_FILE).exists()
    assert main(["view", str(tmp_path / "run")]) == 0
    out = capsys.readouterr().out.strip()
    assert Path(out) == (tmp_path / "run" / REPORT_FILE).resolve() and Path(out).stat().st_size
    assert main(["view", str(tmp_path)]) == 2
    assert "not a run folder" in capsys.readouterr().err


def test_compare_folder_links_both_runs(tmp_path, capsys):
    from bodymap.compare import compare_scenario

    cmp = compare_scenario("fig4-identity", RunOptions(max_steps=30))
    cmp.write(tmp_path / "cmp")
    for role in ("reactive", "memory"):
        assert (tmp_path / "cmp" / role / REPORT_FILE).is_file()
    page = (tmp_path / "cmp" / REPORT_FILE).read_text()
    assert "href='reactive/report.html'" in page and "href='memory/report.html'" in page
    assert main(["view", str(tmp_path / "cmp")]) == 0  # the index page's path
    assert capsys.readouterr().out.strip() == str((tmp_path / "cmp" / REPORT_FILE).resolve())


# ----------------------------------------------------------------------------- the browser
def _chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("headless Chromium not installed (Debian: apt-get install chromium)")
    return exe


def _browse(exe: str, page: Path, frame: int, tmp: Path, what: str) -> tuple[str, list[str]]:
    """Run headless Chromium on ``page#frame=N``: ``what`` is ``"dom"`` (returns the DOM) or a
    screenshot path; also returns the console lines (no network: every host unresolvable)."""
    args = [exe, "--headless", "--no-sandbox", "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader", "--enable-logging=stderr", "--v=0",
            "--host-resolver-rules=MAP * ~NOTFOUND", "--no-first-run",
            f"--user-data-dir={tmp / 'profile'}", "--window-size=900,700",
            "--virtual-time-budget=4000"]
    args += ["--dump-dom"] if what == "dom" else [f"--screenshot={what}"]
    r = subprocess.run([*args, f"{page.resolve().as_uri()}#frame={frame}"],
                       check=False, capture_output=True, text=True, timeout=120)
    console = [ln for ln in r.stderr.splitlines() if ":CONSOLE" in ln
               and "GL Driver Message" not in ln]  # SwiftShader's performance notes
    return r.stdout, console


@pytest.fixture(scope="module")
def a1_page(tmp_path_factory):
    from bodymap.retarget import retarget

    out = tmp_path_factory.mktemp("view") / "a1"
    r = retarget("humanoid3d_walk.txt", "a1", out=out, figures=False)
    r.run.write_view(out, r.base[:, [0, 1, 2, 4, 5, 6, 3]])
    return out / REPORT_FILE, r


def test_page_renders_in_headless_chromium(a1_page, tmp_path):
    from PIL import Image

    exe = _chromium()
    page, r = a1_page
    K = len(r.times)
    shots = []
    for frame in (0, K // 2):
        png = tmp_path / f"f{frame}.png"
        _, console = _browse(exe, page, frame, tmp_path, str(png))
        assert console == [], console
        img = np.asarray(Image.open(png).convert("RGB"), dtype=float)
        shots.append(img)
    view = shots[0][60:420]  # the 3-D view under the header
    background = np.array([0xF4, 0xF5, 0xF7], float)
    drawn = np.abs(view - background).sum(axis=2) > 30
    assert drawn.mean() > 0.02, "the 3-D view is blank"
    orange = (np.abs(view - [0xD9, 0x82, 0x2B]).sum(axis=2) < 90).mean()  # the demonstrator
    grey = ((view.std(axis=2) < 8) & (view.mean(axis=2) < 215) & (view.mean(axis=2) > 60)).mean()
    assert orange > 0.003 and grey > 0.003, (orange, grey)  # ... and the robot's meshes
    assert np.abs(shots[0][60:420] - shots[1][60:420]).sum(axis=2).astype(bool).mean() > 0.002

    states = []
    for frame in (0, K // 2):
        dom, console = _browse(exe, page, frame, tmp_path, "dom")
        assert console == [], console
        m = re.search(r'<pre id="view-state">(.*?)</pre>', dom, re.DOTALL)
        assert m and m.group(1), "the page did not report its state"
        states.append(json.loads(m.group(1)))
    robot = r.imitator.model
    for frame, st in zip((0, K // 2), states):
        assert st["frame"] == frame and st["errors"] == 0
        # the slider moved the robot to the frame's pose: its links where Pinocchio puts them
        robot.update(r.joints[frame], r.base[frame, [0, 1, 2, 4, 5, 6, 3]])
        np.testing.assert_allclose(np.reshape(st["links"], (-1, 3)), robot.link_positions(),
                                   atol=1e-5)
    assert np.abs(np.subtract(states[0]["links"], states[1]["links"])).max() > 0.01


def test_simplified_meshes_are_cached_by_file_version(tmp_path, monkeypatch):
    import os

    import pybullet_data

    from bodymap.view import meshes

    monkeypatch.setenv("BODYMAP_CACHE", str(tmp_path / "cache"))
    src = Path(pybullet_data.getDataPath()) / "a1"
    shutil.copytree(src, tmp_path / "a1")
    urdf = (tmp_path / "a1" / "a1.urdf").resolve()
    fresh = meshes._read_meshes(urdf, 12)
    files = list((tmp_path / "cache" / "view-meshes").iterdir())
    assert len(files) == 1
    again = meshes._read_meshes(urdf, 12)  # from the cache file
    assert [m.link for m in again.links] == [m.link for m in fresh.links]
    for a, b in zip(fresh.links, again.links):
        np.testing.assert_array_equal(a.vertices, b.vertices)
        np.testing.assert_array_equal(a.faces, b.faces)
        assert a.rgba == b.rgba
    mesh = next((tmp_path / "a1" / "meshes").glob("*.obj"))
    st = mesh.stat()
    os.utime(mesh, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))  # a mesh file changed
    meshes._read_meshes(urdf, 12)
    assert len(list((tmp_path / "cache" / "view-meshes").iterdir())) == 2
