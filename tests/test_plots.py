"""The run's figures: one scale across the 3-D panels, a robot in the world frame, falls and
contact changes marked."""

from __future__ import annotations

import numpy as np

from bodymap import plots
from bodymap.report import run_scenario
from bodymap.robots import load_imitator
from bodymap.run.options import RunOptions


def _capture(monkeypatch) -> list:
    figs: list = []

    def keep(fig, path, dpi=110):
        figs.append(fig)

    monkeypatch.setattr(plots, "_save", keep)
    return figs


def test_traces_panels_share_one_scale(monkeypatch, tmp_path):
    figs = _capture(monkeypatch)
    res = run_scenario("fig5-quadruped-legs", RunOptions(max_steps=20))
    plots.write_traces_png(res, tmp_path / "t.png")
    ax_demo, ax_im = figs[0].axes[:2]
    spans = [np.ptp(lim) for ax in (ax_demo, ax_im)
             for lim in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())]
    np.testing.assert_allclose(spans, spans[0], rtol=1e-9)
    # the humanoid (~1.6 m) sets the scale: the quadruped panel is not zoomed in on it
    assert spans[0] > 1.2
    # the humanoid seen from the front, the quadruped from its side
    assert (ax_demo.azim, ax_im.azim) == (25, -60)


def test_robot_links_in_the_world_frame():
    im = load_imitator("a1").model
    s = np.tile(load_imitator("a1").standing, (2, 1))
    base = np.array([[1.0, -2.0, 0.3, 0, 0, 0, 1], [0.0, 0.0, 0.3, 0, 0, np.sin(0.5), np.cos(0.5)]])
    _b0, t0 = plots.segment_points(im, s)
    _b1, t1 = plots.segment_points(im, s, base=base)
    np.testing.assert_allclose(t1[0], t0[0] + base[0, :3], atol=1e-12)  # a translation
    c, sn = np.cos(1.0), np.sin(1.0)  # quaternion angle 2 x 0.5 about z
    R = np.array([[c, -sn, 0], [sn, c, 0], [0, 0, 1]])
    np.testing.assert_allclose(t1[1], t0[1] @ R.T + base[1, :3], atol=1e-12)


class _Result:
    def __init__(self, arrays, summary):
        self.arrays, self.summary = arrays, summary


def test_fall_and_contact_changes_are_found_and_drawn(monkeypatch, tmp_path):
    t = np.arange(10) * 0.1
    fallen = _Result({"t": t}, {"retarget": {"balance": {"fell": True, "fall_time_s": 0.4}}})
    assert plots.fall_step(fallen) == 4
    assert plots.fall_step(_Result({"t": t}, {"retarget": {"balance": {"fell": False}}})) is None
    src = np.zeros((10, 2), bool)
    src[3:7, 0] = True
    src[:5, 1] = True
    changes = plots.contact_changes({"contact_names": np.array(["LK", "RK"]),
                                     "contact_source": src})
    assert [(n, d.tolist(), u.tolist()) for n, d, u in changes] == [
        ("LK", [3], [7]), ("RK", [], [5])]
    # drawn: the fall as a red line at its step, the changes as ticks
    figs = _capture(monkeypatch)
    res = run_scenario("fig4-identity", RunOptions(max_steps=9))
    res.arrays.update(contact_names=np.array(["LK", "RK"]), contact_source=src)
    res.summary["retarget"] = {"balance": {"fell": True, "fall_time_s": 0.2}}
    plots.write_metrics_png(res, tmp_path / "m.png")
    ax = figs[0].axes[0]
    red = [ln for ln in ax.lines if ln.get_color() == "#c0392b"]
    assert red and red[0].get_xdata()[0] == 4  # 0.2 s at dt 0.05
    ticks = [ln for ln in ax.lines if ln.get_marker() in ("v", "^")]
    assert sorted(float(x) for ln in ticks for x in ln.get_xdata()) == [3, 5, 7]
    assert "fallen" in ax.get_title() and "contact changes" in ax.get_title()
