"""The golden-trace cases: runs whose trace arrays are pinned in ``tests/golden/*.npz``.

Each case is a function returning a run's arrays (``name -> ndarray``). Regenerate the files
only in a commit that says why the numbers change::

    python tests/golden_cases.py            # every case
    python tests/golden_cases.py walk-a1    # the cases whose names start so
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

GOLDEN = Path(__file__).parent / "golden"
WALK = "humanoid3d_walk.txt"
PHYSICS_TOL = 0.05

# wall-clock readings: they differ from run to run, so they are not pinned
UNPINNED = ("qp_solve_time", "solve_time", "step_time", "controller_time", "wall_time")
# series recorded since the golden files were written: a run has them beside the pinned
# ones (test_golden compares the pinned keys and allows these, and only these, as extra)
ADDED = ("velocity_saturated", "subgoal_lead")


def _paper(name: str, world: str, controller: str) -> Callable[[], dict[str, np.ndarray]]:
    def run() -> dict[str, np.ndarray]:
        from bodymap.report import run_scenario
        from bodymap.run.options import RunOptions

        tol = PHYSICS_TOL if world == "pybullet" else 1e-3
        return run_scenario(name, RunOptions(world=world, controller=controller,
                                             tol=tol)).arrays
    return run


def _memory(name: str) -> Callable[[], dict[str, np.ndarray]]:
    def run() -> dict[str, np.ndarray]:
        from bodymap.report import run_scenario
        from bodymap.run.options import RunOptions
        from bodymap.subgoals import SubgoalMemory

        return run_scenario(name, RunOptions(), subgoals=SubgoalMemory("keypoints")).arrays
    return run


def _walk(world: str, balance: bool) -> Callable[[], dict[str, np.ndarray]]:
    def run() -> dict[str, np.ndarray]:
        from bodymap.balance.options import BalanceOptions
        from bodymap.retarget import retarget
        from bodymap.robot import pybullet_data_path
        from bodymap.run.options import RunOptions

        opt = RunOptions(world=world, controller="qp", balance=BalanceOptions(enabled=balance))
        r = retarget(pybullet_data_path(f"data/motions/{WALK}"), "a1", options=opt)
        return {**r.run.arrays, "base": r.base, "joints": r.joints}
    return run


def _balance(name: str, world: str) -> Callable[[], dict[str, np.ndarray]]:
    def run() -> dict[str, np.ndarray]:
        from bodymap.balance_scenarios import run_balance

        return run_balance(name, world=world).arrays
    return run


SCENARIOS = ("fig4-identity", "fig4-mirror", "fig5-quadruped-legs", "fig5-puppeteer",
             "fig6-partial", "fig6-impersistence", "fig7-v-arm", "fig7-v-arm-leg")
BALANCE = ("quadruped-arm-leg", "a1-arm-leg", "humanoid-leg-lift")

CASES: dict[str, Callable[[], dict[str, np.ndarray]]] = {}
for _s in SCENARIOS:
    CASES[f"paper-{_s}-kinematic"] = _paper(_s, "kinematic", "paper")
    CASES[f"paper-{_s}-kinematic-qp"] = _paper(_s, "kinematic", "qp")
    CASES[f"paper-{_s}-pybullet"] = _paper(_s, "pybullet", "paper")
CASES["memory-fig6-impersistence-kinematic"] = _memory("fig6-impersistence")
for _w in ("kinematic", "pybullet"):
    for _b in (True, False):
        CASES[f"walk-a1-{_w}-balance-{'on' if _b else 'off'}"] = _walk(_w, _b)
    for _s in BALANCE:
        CASES[f"balance-{_s}-{_w}"] = _balance(_s, _w)


def pinned(arrays: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The arrays of a run that are pinned: numeric, and no wall-clock readings."""
    out = {}
    for k, v in arrays.items():
        a = np.asarray(v)
        if any(u in k for u in UNPINNED) or a.dtype.kind not in "biuf":
            continue
        out[k] = a
    return out


def main(prefixes: list[str]) -> None:
    GOLDEN.mkdir(exist_ok=True)
    for name, case in CASES.items():
        if prefixes and not any(name.startswith(p) for p in prefixes):
            continue
        arrays = pinned(case())
        np.savez_compressed(GOLDEN / f"{name}.npz", **arrays)
        print(f"{name}: {len(arrays)} arrays, {len(arrays['t'])} rows", file=sys.stderr)


if __name__ == "__main__":
    main(sys.argv[1:])
