"""Survey: every DeepMimic clip shipped in ``pybullet_data`` retargeted onto a robot, with the
QP controller, balance on and off, in one world; per clip the joint tracking against
standing still, the trunk's largest tilt and whether the robot fell.

Tracking ratio = RMS joint error over the clip's frames (mapped DOFs) / the same for a robot
that does not move from its standing pose (< 1: it imitates; 0: perfectly). "Fell": the
summary's fall rule (tilt > 60 deg, and with physics the root below half its starting
height; in the kinematic world a root that low is a crouch, the feet held).

Run: ``python tools/survey_clips.py [--robot a1] [--world pybullet] [--clips walk run ...]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pybullet_data

from bodymap.balance.options import BalanceOptions
from bodymap.retarget import retarget
from bodymap.run.options import RunOptions, WorldOptions

CLIPS = ("walk", "run", "jump", "kick", "punch", "dance_a", "dance_b", "spin", "crawl",
         "backflip", "cartwheel", "roll", "spinkick", "getup_facedown", "getup_faceup")


def survey(clip: str, robot: str, world: str, balance: bool) -> dict[str, float | bool]:
    path = f"{pybullet_data.getDataPath()}/data/motions/humanoid3d_{clip}.txt"
    opt = RunOptions(WorldOptions(world, free_base=True), "qp", BalanceOptions(enabled=balance))
    r = retarget(path, robot, options=opt)
    a = r.run.arrays
    eps = r.run.correspondence.eps > 0
    rows = slice(1, r.summary["demonstration_steps"])
    moved = (a["imitator_state"] - a["target_state"])[rows][:, eps]
    still = (r.imitator.standing - a["target_state"])[rows][:, eps]
    bal = r.summary["retarget"].get("balance", {})
    return {"ratio": float(np.sqrt(np.mean(moved ** 2)) / np.sqrt(np.mean(still ** 2))),
            "tilt": float(bal.get("max_tilt_deg", float("nan"))),
            "fell": bool(bal.get("fell", False))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", default="a1")
    ap.add_argument("--world", default="pybullet", choices=("pybullet", "kinematic"))
    ap.add_argument("--clips", nargs="+", default=list(CLIPS))
    args = ap.parse_args()
    print(f"{args.robot}, {args.world} world, QP controller: tracking ratio / max tilt [deg]")
    print(f"{'clip':16s} {'balance on':>22s} {'balance off':>22s}")
    falls = {True: 0, False: 0}
    t0 = time.perf_counter()
    for clip in args.clips:
        cells = []
        for balance in (True, False):
            s = survey(clip, args.robot, args.world, balance)
            falls[balance] += s["fell"]
            cells.append(f"{s['ratio']:5.2f} / {s['tilt']:5.1f}{' FELL' if s['fell'] else '     '}")
        print(f"{clip:16s} {cells[0]:>22s} {cells[1]:>22s}", flush=True)
    n = len(args.clips)
    print(f"fell: {falls[True]}/{n} with balance, {falls[False]}/{n} without "
          f"({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
