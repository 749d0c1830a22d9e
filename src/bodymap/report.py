"""Running scenarios from their names, and the demo report (every figure, claims vs measured)."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bodymap.bodies import get_body
from bodymap.fileio import check_output_folder, run_folder, write_json, write_text
from bodymap.mappings import get_mapping
from bodymap.plots import path_length, segment_points
from bodymap.run.factory import make_controller, make_world, start_state
from bodymap.run.options import RunOptions
from bodymap.run.recorder import RunResult
from bodymap.run.session import run_imitation
from bodymap.scenarios import SCENARIOS, get_scenario
from bodymap.subgoals import SubgoalSource


def run_scenario(name: str, options: RunOptions | None = None,
                 subgoals: SubgoalSource | None = None,
                 progress: Callable[[int, int], None] | None = None) -> RunResult:
    """Run a paper scenario by name with the given options; returns the result (not written).

    The world and the controller come from :mod:`bodymap.run.factory` (the paper's
    reproduction: the paper's controller in the kinematic world, at the scenario's rate cap).
    """
    opt = options or RunOptions()
    sc = get_scenario(name)
    C = get_mapping(sc.mapping)
    demo = sc.demonstration()
    imitator = get_body(C.imitator or "")
    start = start_state(imitator, opt.start_noise, opt.seed)
    free = bool(opt.world.free_base)
    world = make_world(opt.world, imitator, demo.dt, free_base=free, demonstrator=demo.body)
    try:
        controller = make_controller(opt.controller, opt.balance, imitator,
                                     rate=sc.rate_limit, floating_base=free)
        fk = opt.fk or ("rigid" if opt.world.kind == "pybullet" else "paper")
        result = run_imitation(demo, C, imitator, controller, world, subgoals, tol=opt.tol,
                               max_steps=opt.max_steps, start=start, name=name, fk=fk,
                               progress=progress, on_step=getattr(world, "on_step", None))
        finish = getattr(world, "finish", None)
        if finish is not None:
            result.extras.update(finish() or {})
    finally:
        world.close()
    if opt.world.kind != "kinematic" or opt.controller.kind != "paper":
        result.summary["world_options"] = opt.summary()
    annotate(result, sc.tracked)
    return result


def annotate(result: RunResult, tracked: tuple[str, ...]) -> None:
    """Add tip-path lengths of the tracked segments (both agents) to the summary."""
    paths: dict[str, Any] = {}
    for role, model, key in (("demonstrator", result.demonstrator, "demonstrator_state"),
                             ("imitator", result.imitator, "imitator_state")):
        if not hasattr(model, "segment_names"):
            continue
        _, tips = segment_points(model, result.arrays[key], result.fk)
        for seg in tracked:
            if seg in model.segment_names:
                paths.setdefault(seg, {})[role] = path_length(tips[:, model.segment_index(seg)])
    if paths:
        result.summary["tip_path_length_m"] = paths


# ---------------------------------------------------------------------- the demo report
#: The paper's own statements the report checks, verbatim (section, text).
PAPER_QUOTES: dict[str, tuple[str, str]] = {
    "metrics": ("Sec. VI-B", ("As the imitator tries to minimize the relative-state errors, the "
                "value of the metric used by the system (here, in all cases, the relative-state "
                "metric, middle plot) in all figures is shown to converge to zero. Depending on "
                "the embodiment and the correspondence mapping, the value of the absolute-state "
                "metric (top plot) also converges to a value that may (e.g., see Fig. 8) or may "
                "not (e.g., see Fig. 9) be zero. The value of the action metric (bottom plot) "
                "trivially converges to zero (since toward the end of each simulation, both the "
                "demonstrator and the imitator stop performing any actions).")),
    "impersistence": ("Sec. VII", ("in Fig. 6 (right), the demonstrator is moving its left arm "
                      "in a loop trajectory, but since the imitator is continuously reacting "
                      "but with a limited rate of movement, the imitator is unable to reach the "
                      "current subgoal before it changes (until finally the demonstrator "
                      "completes the entire demonstration).")),
}

#: Where a claim comes from: the paper (quoted above) or bodymap's own expectation.
PAPER, OURS = "paper, Sec. VI-B", "bodymap"

#: The absolute-state expectations the paper states itself (Figs. 8 and 9); the others
#: (Figs. 10-15) are bodymap's.
PAPER_ABSOLUTE = {"fig4-identity": "paper, Sec. VI-B (Fig. 8)",
                  "fig4-mirror": "paper, Sec. VI-B (Fig. 9)"}


def uncapped_options(options: RunOptions | None) -> RunOptions:
    """The same run options without a rate cap (the impersistence contrast)."""
    import dataclasses
    import math

    opt = options or RunOptions()
    return dataclasses.replace(opt, controller=dataclasses.replace(opt.controller,
                                                                   rate_limit=math.inf))


def contrast(name: str, options: RunOptions | None = None) -> dict[str, Any]:
    """The scenario run again without its rate cap: what the claims of impersistence compare
    against (subgoals reached during the demonstration, tip paths)."""
    s = run_scenario(name, uncapped_options(options)).summary
    return {"rate_limit": "inf", "steps": s["steps"],
            "subgoal_reached_during_demonstration": s["subgoal_reached_during_demonstration"],
            "tip_path_length_m": s.get("tip_path_length_m", {})}


def _claims(name: str, s: dict[str, Any]) -> list[tuple[str, str, str, bool]]:
    """(claim, source, measured, holds) rows for one scenario; ``s`` its summary (with
    ``uncapped``, :func:`contrast`, for a scenario whose claim is impersistence)."""
    m = s["metrics"]
    tol = s["tol"]
    rows = [
        ("relative-state metric converges below tol", PAPER,
         f"{m['relative_state']['final']:.2e} (tol {tol:g})",
         s["converged"] and m["relative_state"]["final"] <= tol),
        ("action metric ends at 0 (within tol)", PAPER, f"{m['action']['final']:.2e}",
         m["action"]["final"] <= tol),
    ]
    sc = get_scenario(name)
    source = PAPER_ABSOLUTE.get(name, OURS)
    a = m["absolute_state"]["final"]
    if sc.absolute_claim == "zero":
        # an error e on a DOF shows up in the absolute angle of every DOF below it, so the
        # absolute metric is bounded by (chain depth) x (relative metric): 10 tol is the bar.
        rows.append(("absolute-state metric converges to 0 (within 10 tol)", source,
                     f"{a:.2e}", a <= 10 * tol))
    else:
        rows.append(("absolute-state metric ends non-zero (not the minimised metric)", source,
                     f"{a:.3f} rad", a > 100 * tol))
    free = s.get("uncapped")
    if sc.impersistence and free:
        r, rf = s["subgoal_reached_during_demonstration"], free[
            "subgoal_reached_during_demonstration"]
        rows.append((("without the rate cap, the same demonstration's subgoals are reached "
                     "(the contrast)"), OURS, f"reached at {rf['steps']} of {rf['of']} steps",
                     rf["steps"] >= rf["of"] / 2))
        rows.append(((f"with the cap ({s['controller']['rate_limit']:g} rad/step) the subgoal is "
                     "not reached before it changes: impersistence"), "paper, Sec. VII",
                     f"reached at {r['steps']} of {r['of']} steps (uncapped {rf['steps']})",
                     r["steps"] <= rf["steps"] / 4))
        p = s.get("tip_path_length_m", {}).get(sc.tracked[0], {})
        pf = free["tip_path_length_m"].get(sc.tracked[0], {})
        if p and pf:
            rows.append(((f"the capped imitator's loop ({sc.tracked[0]} tip path) is cut short, "
                         "the uncapped one's is not"), OURS,
                         (f"{p['imitator']:.2f} m (uncapped {pf['imitator']:.2f} m) vs "
                         f"{p['demonstrator']:.2f} m demonstrated"),
                         p["imitator"] < 0.8 * p["demonstrator"] <= pf["imitator"]))
    return rows


NONZERO_WHY = (
    "The imitator minimises the *relative*-state metric; the absolute-state metric compares "
    "absolute angles (sums along the path to the root, fixed offsets included), and these only "
    "coincide when both bodies share the same chain above each mapped DOF. fig4-identity and "
    "fig6-partial (same upper body) end at 0. fig4-mirror ends non-zero because, as in the "
    "paper's Fig. 4, only the limbs are mirrored: the torso keeps its 10 deg lateral bend, so "
    "the mirrored arms' absolute azimuths differ by twice that bend. fig5-quadruped-legs ends "
    "at 0.698 rad = 4 x 10 deg: the demonstration ends with the torso bent 10 deg "
    "(torso.theta), which the human's arms inherit in their absolute azimuths but the dog's "
    "front legs (FL1, FL2, FR1, FR2, mapped from the arms' first two segments) do not: each of "
    "those four DOFs is 10 deg off. fig7-* map one V segment onto whole chains, and the metric "
    "is non-zero before anything moves: 5.45 rad at rest for fig7-v-arm (13.75 for "
    "fig7-v-arm-leg), because the two bodies' rest offsets differ: the V's segment rests 40 deg "
    "below the horizontal, the human's arm hangs at 90 deg, and the elbow and wrist rows "
    "(weights 0.5, 0.25) ask for a half and a quarter of the V's absolute angles where the "
    "human's are the whole chain's. As the V moves, the wrist's absolute angle changes by 1 + "
    "0.5 + 0.25 = 1.75 times the V's, not 0.25 times, so the metric stays non-zero (2.27 rad "
    "at the end of fig7-v-arm)."
)


def demo_report(out: str | Path, names: list[str] | None = None, options: RunOptions | None = None,
                log: Callable[[str], None] = lambda s: print(s, file=sys.stderr)) -> dict[str, Any]:
    """Run scenarios into ``out/NAME/`` and write ``out/index.md`` and ``out/report.json``; the
    report folder is written as a whole (:func:`bodymap.fileio.run_folder`)."""
    out = check_output_folder(out)
    t_all = time.perf_counter()
    with run_folder(out) as tmp:
        results = _demo_into(tmp, names, options, log)
    log(f"report: {out / 'index.md'} ({time.perf_counter() - t_all:.1f} s)")
    return results


def _demo_into(out: Path, names: list[str] | None, options: RunOptions | None,
               log: Callable[[str], None]) -> dict[str, Any]:
    names = names or list(SCENARIOS)
    results: dict[str, Any] = {}
    lines = ["# bodymap: the paper's examples reproduced", "",
             ("Alissandrakis, Nehaniv and Dautenhahn (2007), Figs. 4-15. Each run: the paper's "
             "controller (half the componentwise error per step, rate-capped), immediate "
             "imitation, kinematic world. Regenerate with `bodymap demo`."), "",
             ("The paper's own statements, quoted; the claims marked *bodymap* are this "
              "reproduction's expectations, not the paper's (its text states the absolute-state "
              "outcome for Figs. 8 and 9 only)."), "",
             *[f"> {text} ({sec})\n" for sec, text in PAPER_QUOTES.values()],
             "| scenario | figures | claim | source | measured | holds |",
             "|---|---|---|---|---|---|"]
    sections = []
    for k, name in enumerate(names, 1):
        t0 = time.perf_counter()
        res = run_scenario(name, options)
        sc = get_scenario(name)
        if sc.impersistence:
            res.summary["uncapped"] = contrast(name, options)
        res.write_into(out / name)
        s = res.summary
        results[name] = s
        rows = _claims(name, s)
        s["claims"] = [{"claim": c, "source": src, "measured": v, "holds": bool(h)}
                       for c, src, v, h in rows]
        write_json(out / name / "summary.json", s)
        for c, src, v, h in rows:
            src = f"*{src}*" if src == OURS else src
            lines.append(f"| {name} | {sc.figure} | {c} | {src} | {v} | "
                         f"{'yes' if h else '**no**'} |")
        sections += [f"## {name} ({sc.figure})", "", sc.description + ".", "",
                     (f"Steps: {s['steps']} ({s['demonstration_steps']} demonstrated), converged: "
                     f"{s['converged']}, rate cap {s['controller']['rate_limit']} rad/step."), "",
                     f"![traces]({name}/traces.png)", "", f"![metrics]({name}/metrics.png)", "",
                     f"3-D replay: [{name}/report.html]({name}/report.html)", ""]
        held = sum(h for *_, h in rows)
        log(f"[{k}/{len(names)}] {name}: {s['steps']} steps, converged={s['converged']}, "
            f"claims {held}/{len(rows)} hold ({time.perf_counter() - t0:.1f} s)")
    lines += ["", "### Why the absolute-state metric ends non-zero", "", NONZERO_WHY, "", *sections]
    write_text(out / "index.md", "\n".join(lines) + "\n")
    write_json(out / "report.json", results)
    if all((out / n / "report.html").exists() for n in results):
        from bodymap.view.index import write_index

        write_index(out, "bodymap: the paper's examples reproduced", [
            (n, n, (f"{get_scenario(n).figure}: {s['steps']} steps, claims "
                   f"{sum(c['holds'] for c in s['claims'])}/{len(s['claims'])} hold"))
            for n, s in results.items()], "Each name opens that run's 3-D replay; index.md "
                                          "has the claims and the figures.")
    return results


__all__ = ["PAPER_QUOTES", "RunOptions", "annotate", "contrast", "demo_report", "run_scenario"]
