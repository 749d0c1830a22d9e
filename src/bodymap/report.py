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
def _claims(name: str, s: dict[str, Any]) -> list[tuple[str, str, bool]]:
    """(claim, measured, holds) rows for one scenario."""
    m = s["metrics"]
    tol = s["tol"]
    rows = [
        ("relative-state metric converges below tol",
         f"{m['relative_state']['final']:.2e} (tol {tol:g})",
         s["converged"] and m["relative_state"]["final"] <= tol),
        ("action metric ends at 0 (within tol)", f"{m['action']['final']:.2e}",
         m["action"]["final"] <= tol),
    ]
    claim = get_scenario(name).absolute_claim
    a = m["absolute_state"]["final"]
    if claim == "zero":
        # an error e on a DOF shows up in the absolute angle of every DOF below it, so the
        # absolute metric is bounded by (chain depth) x (relative metric): 10 tol is the bar.
        rows.append(("absolute-state metric converges to 0 (within 10 tol)", f"{a:.2e}",
                     a <= 10 * tol))
    else:
        rows.append(("absolute-state metric ends non-zero (not the minimised metric)",
                     f"{a:.3f} rad", a > 100 * tol))
    if name == "fig6-impersistence":
        r = s["subgoal_reached_during_demonstration"]
        rows.append(("subgoal not reached before it changes, most of the demonstration",
                     f"reached at {r['steps']} of {r['of']} steps", r["steps"] < r["of"] / 2))
        p = s.get("tip_path_length_m", {}).get("LW", {})
        if p:
            rows.append(("imitator's loop (left-hand tip path) shorter than the demonstrated one",
                         f"{p['imitator']:.2f} m vs {p['demonstrator']:.2f} m",
                         p["imitator"] < 0.8 * p["demonstrator"]))
    return rows


NONZERO_WHY = (
    "The imitator minimises the *relative*-state metric; the absolute-state metric compares "
    "absolute angles (sums along the path to the root, fixed offsets included), and these only "
    "coincide when both bodies share the same chain above each mapped DOF. fig4-identity and "
    "fig6-partial (same upper body) end at 0. fig4-mirror ends non-zero because, as in the "
    "paper's Fig. 4, only the limbs are mirrored: the torso keeps its 10 deg lateral bend, so "
    "the mirrored arms' absolute azimuths differ by twice that bend. fig5-* map human limbs "
    "onto dog legs that hang from other offsets (different fixed angles on the path), and "
    "fig7-* map one V segment onto whole chains (elbow 0.5, wrist 0.25): the wrist's absolute "
    "angle is then 1 + 0.5 + 0.25 = 1.75 times the V's, not 0.25 times."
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
             "| scenario | figures | claim | measured | holds |", "|---|---|---|---|---|"]
    sections = []
    for k, name in enumerate(names, 1):
        t0 = time.perf_counter()
        res = run_scenario(name, options)
        res.write_into(out / name)
        s = res.summary
        results[name] = s
        rows = _claims(name, s)
        s["claims"] = [{"claim": c, "measured": v, "holds": bool(h)} for c, v, h in rows]
        write_json(out / name / "summary.json", s)
        sc = get_scenario(name)
        for c, v, h in rows:
            lines.append(f"| {name} | {sc.figure} | {c} | {v} | {'yes' if h else '**no**'} |")
        sections += [f"## {name} ({sc.figure})", "", sc.description + ".", "",
                     (f"Steps: {s['steps']} ({s['demonstration_steps']} demonstrated), converged: "
                     f"{s['converged']}, rate cap {s['controller']['rate_limit']} rad/step."), "",
                     f"![traces]({name}/traces.png)", "", f"![metrics]({name}/metrics.png)", ""]
        held = sum(h for _, _, h in rows)
        log(f"[{k}/{len(names)}] {name}: {s['steps']} steps, converged={s['converged']}, "
            f"claims {held}/{len(rows)} hold ({time.perf_counter() - t0:.1f} s)")
    lines += ["", "### Why the absolute-state metric ends non-zero", "", NONZERO_WHY, "", *sections]
    write_text(out / "index.md", "\n".join(lines) + "\n")
    write_json(out / "report.json", results)
    return results


__all__ = ["RunOptions", "annotate", "demo_report", "run_scenario"]
