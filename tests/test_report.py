"""The demo report's claims: the paper's quoted, bodymap's marked, impersistence by contrast,
and the numbers its explanations give."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from bodymap.report import (
    NONZERO_WHY,
    OURS,
    PAPER_QUOTES,
    _claims,
    contrast,
    demo_report,
    run_scenario,
)
from bodymap.scenarios import SCENARIOS

ROOT = Path(__file__).resolve().parents[1]
PAPER_CANDIDATES = [Path("/work/shared/paper"), ROOT.parent / "shared" / "paper",
                    ROOT / "shared" / "paper"]


def _words(text: str) -> str:
    return re.sub(r"\s+", " ", text).strip()


def test_quotes_are_the_papers_words():
    folder = next((p for p in PAPER_CANDIDATES if p.is_dir()), None)
    if folder is None:
        pytest.skip("the paper's text (shared/paper/) is not beside this checkout")
    paper = _words(" ".join(p.read_text() for p in folder.glob("*.md")))
    for sec, text in PAPER_QUOTES.values():
        assert _words(text) in paper, sec


def _with_contrast(name: str, as_name: str) -> dict:
    s = run_scenario(name).summary
    s["uncapped"] = contrast(name)
    return _claims(as_name, s)


def test_impersistence_holds_by_contrast_and_the_identity_example_fails_it():
    rows = {c: (src, h) for c, src, _, h in _with_contrast("fig6-impersistence",
                                                          "fig6-impersistence")}
    assert all(h for _, h in rows.values()), rows
    imp = next(c for c in rows if "impersistence" in c)
    assert rows[imp][0] == "paper, Sec. VII"
    # fig4-identity reaches its subgoals as often capped as uncapped (43 vs 44 of 100): the
    # old threshold ("on fewer than half the steps") passed it, the contrast does not
    ident = [h for c, _, _, h in _with_contrast("fig4-identity", "fig6-impersistence")
             if "impersistence" in c]
    assert ident == [False]


def test_absolute_expectations_are_the_papers_only_for_figs_8_and_9():
    for name in SCENARIOS:
        s = run_scenario(name).summary if name in ("fig4-identity", "fig5-puppeteer") else None
        if s is None:
            continue
        src = next(src for c, src, _, _ in _claims(name, s) if c.startswith("absolute"))
        assert src == ("paper, Sec. VI-B (Fig. 8)" if name == "fig4-identity" else OURS)


def test_the_explanations_numbers():
    # fig5-quadruped-legs: 4 x the demonstration's final 10 deg torso bend
    r = run_scenario("fig5-quadruped-legs")
    torso = r.demonstrator.dof_names.index("torso.theta")
    assert math.degrees(r.arrays["demonstrator_state"][-1, torso]) == pytest.approx(10)
    a = float(r.arrays["metric_absolute_state"][-1])
    assert a == pytest.approx(4 * math.radians(10), abs=1e-4)
    assert f"{a:.3f} rad = 4 x 10 deg" in NONZERO_WHY
    # fig7: non-zero at rest, before anything moves
    for name in ("fig7-v-arm", "fig7-v-arm-leg"):
        r = run_scenario(name)
        a0 = float(r.arrays["metric_absolute_state"][0])
        assert float(r.arrays["metric_action"][0]) == 0.0  # nothing has moved yet
        assert f"{a0:.2f}" in NONZERO_WHY, (name, a0)
        if name == "fig7-v-arm":
            end = float(r.arrays["metric_absolute_state"][-1])
            assert f"{end:.2f} rad at the end of fig7-v-arm" in NONZERO_WHY


def test_demo_index_marks_the_sources(tmp_path):
    demo_report(tmp_path / "demo", names=["fig4-mirror", "fig7-v-arm"], log=lambda s: None)
    text = (tmp_path / "demo" / "index.md").read_text()
    assert "| source |" in text
    assert "| paper, Sec. VI-B (Fig. 9) |" in text and "| *bodymap* |" in text
    for sec, quote in PAPER_QUOTES.values():
        assert f"> {quote} ({sec})" in text
    assert (tmp_path / "demo" / "fig7-v-arm" / "report.html").is_file()
    index = (tmp_path / "demo" / "report.html").read_text()  # the demo's own page links them
    assert "href='fig4-mirror/report.html'" in index and "href='fig7-v-arm/report.html'" in index
