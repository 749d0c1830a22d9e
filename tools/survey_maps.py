"""Survey of `bodymap map propose` then `map search` on robots without a hand-written map.

For each robot: propose a map from its URDF, search it (CMA-ES, short calibration clips,
kinematic world), then retarget the whole walk in PyBullet with the QP and balance with the
searched map, and print one row: search time, candidates, the effect error (mean of the
relative effect metric over the run, metres), the skating figure when the run records a
quality section, fell or not, max tilt. The a1's hand-written map is measured with the
proposal's effect pairs as the reference row.

    python tools/survey_maps.py [--budget 48] [--jobs 2] [--seconds 1.0] [ROBOT...]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import pybullet_data

from bodymap.mapping.evaluate import compare_maps, default_options
from bodymap.mapping.propose import propose_map
from bodymap.mapping.search import search_map
from bodymap.mapping.writer import proposal_toml

DATA = Path(pybullet_data.getDataPath())


def _erd(rel: str) -> str:
    from bodymap.robots import _example_robot_data_share

    return str(_example_robot_data_share() / "example-robot-data" / "robots" / rel)


ROBOTS = {
    "a1": "a1",
    "aliengo": str(DATA / "aliengo/aliengo.urdf"),
    "laikago": str(DATA / "laikago/laikago_toes_zup.urdf"),
    "mini_cheetah": str(DATA / "mini_cheetah/mini_cheetah.urdf"),
    "solo12": _erd("solo_description/robots/solo12.urdf"),
    "anymal": _erd("anymal_b_simple_description/robots/anymal.urdf"),
    "talos": _erd("talos_data/robots/talos_reduced.urdf"),
    "go2": "go2",
    "g1": "g1",
}
CALIBRATION = ["humanoid3d_walk.txt", "humanoid3d_run.txt"]


def _row(name: str, m: dict[str, float], search_s: float | None, evals: int | None,
         note: str = "") -> str:
    eff = m.get("metric.effect.mean")
    skate = next((v for k, v in m.items() if k.startswith("quality.") and "skat" in k), None)
    return (f"| {name} | {'-' if search_s is None else f'{search_s:.0f}'} | "
            f"{'-' if evals is None else evals} | {'-' if eff is None else f'{eff:.3f}'} | "
            f"{'n/a' if skate is None else f'{skate:.3g}'} | "
            f"{'yes' if m.get('balance.fell') else 'no'} | "
            f"{m.get('balance.max_tilt_deg', float('nan')):.1f} | "
            f"{m.get('tracking.rms_error_rad', float('nan')):.3f} | {note} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("robots", nargs="*", default=list(ROBOTS))
    ap.add_argument("--budget", type=int, default=48)
    ap.add_argument("--popsize", type=int, default=8)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=1.3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--world", default="pybullet", help="where candidates are scored")
    args = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix="bodymap-survey-"))
    print("| robot | search s | candidates | effect error [m] | skating | fell | max tilt "
          "[deg] | tracking rms [rad] | note |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in args.robots:
        spec = ROBOTS.get(name, name)
        try:
            prop = tmp / f"{name}-proposed.toml"
            prop.write_text(proposal_toml(propose_map(spec)))
            t0 = time.perf_counter()
            r = search_map(spec, str(prop), CALIBRATION, seconds=args.seconds,
                           budget=args.budget, popsize=args.popsize, seed=args.seed,
                           jobs=args.jobs, options=default_options(args.world, True))
            took = time.perf_counter() - t0
            best = tmp / f"{name}-searched.toml"
            r.best.save(best)
            maps = [str(best)] + (["humanoid-a1"] if name == "a1" else [])
            res = compare_maps(spec, maps, ["humanoid3d_walk.txt"],
                               default_options("pybullet", True),
                               effects_from=str(prop))
            m = res[0].runs["humanoid3d_walk.txt"]
            print(_row(name, m, took, r.evaluations,
                       f"score {r.start_score:.3f} -> {r.best_score:.3f}"), flush=True)
            if name == "a1":
                print(_row("a1 hand-written", res[1].runs["humanoid3d_walk.txt"], None, None,
                           "reference, the proposal's effect pairs"), flush=True)
        except Exception as e:  # noqa: BLE001 (a survey row, not a crash)
            print(f"| {name} | - | - | - | - | - | - | - | error: {type(e).__name__}: "
                  f"{str(e)[:160]} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
