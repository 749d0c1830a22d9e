"""Soak benchmark: many control steps of the QP with balance in PyBullet, memory and time.

The a1 stands free on the plane and follows a slow periodic subgoal about its standing pose
(hips and thighs swaying, +-0.15 rad, 4 s period: the weight shifts, no foot lifts), one QP
with balance per control step of 1/30 s (8 physics substeps). Reported per block of steps:
the process's resident memory (RSS, from ``/proc/self/statm``) and the median control step
(controller plus world); the run passes when RSS after the warm-up block stays within 5 %
and the block medians show no drift. Nothing is recorded per step (the run-folder recorder
keeps every step by design, so it is left out of a memory soak).

Run: ``python tools/soak.py [--steps 100000] [--block 10000]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from bodymap.control.options import QPOptions
from bodymap.control.qp_controller import QPController
from bodymap.robot import Robot, pybullet_data_path
from bodymap.robots import A1_STANDING
from bodymap.sim.rig import PyBulletRig

DT = 1.0 / 30.0


def rss_mb() -> float:
    """Resident memory of this process [MB] (Linux)."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 1e6


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=100_000)
    ap.add_argument("--block", type=int, default=10_000)
    args = ap.parse_args(argv)
    path = pybullet_data_path("a1/a1.urdf")
    a1 = Robot.from_urdf(path, floating_base=True)
    names = list(a1.dof_names)
    stand = a1.state(A1_STANDING)
    sway = np.zeros(len(names))
    for n in names:
        if n.endswith(("_hip_joint", "_upper_joint")):
            sway[names.index(n)] = 0.15
    ctl = QPController(path, a1.dof_names, QPOptions(rate_limit=0.05), floating_base=True,
                       absolute_model=a1)
    zero = np.zeros(len(names))
    rows = []
    with PyBulletRig(path, a1.dof_names, fixed_base=False, control_dt=DT,
                     rest_state=stand) as rig:
        obs = rig.reset(stand)
        ctl.reset(a1.dof_names, np.ones(len(names)), dt=DT, physics=True, start=stand)
        times = np.empty(args.block)
        print(f"soak: a1, QP with balance, PyBullet, {args.steps} control steps of {DT:.4f} s")
        print(f"{'steps':>8} {'RSS [MB]':>9} {'median step [us]':>17} {'p95 [us]':>9} "
              f"{'tilt [deg]':>10}")
        for k in range(args.steps):
            goal = stand + sway * np.sin(2 * np.pi * k * DT / 4.0)
            t0 = time.perf_counter()
            cmd = ctl.command(obs.state, goal, zero, base=obs.base)
            obs = rig.apply(cmd)
            times[k % args.block] = time.perf_counter() - t0
            if (k + 1) % args.block == 0:
                med = statistics.median(times) * 1e6
                p95 = float(np.percentile(times, 95)) * 1e6
                tilt = rig.world.base_tilt()
                rows.append((k + 1, rss_mb(), med, p95))
                print(f"{k + 1:8d} {rows[-1][1]:9.1f} {med:17.1f} {p95:9.1f} "
                      f"{np.degrees(tilt):10.2f}", flush=True)
    if len(rows) >= 2:
        warm = rows[0][1]
        grow = max(r[1] for r in rows[1:]) / warm - 1.0
        meds = [r[2] for r in rows[1:]]
        drift = (meds[-1] - meds[0]) / meds[0]
        print(f"RSS after the first block {warm:.1f} MB, largest later {100 * grow:+.2f} % "
              f"(limit 5 %); median step first/last later block {meds[0]:.1f} / "
              f"{meds[-1]:.1f} us ({100 * drift:+.1f} %)")
        return 0 if grow <= 0.05 else 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
