"""Benchmark the self-collision and ground constraints: kinematic retargeting onto the G1
(QP with balance, reading and perception included) with and without ``--self-collision``
and ``--ground``, and what one control step and one CollisionModel query cost.

For each clip and each combination of the two options: end-to-end clip frames per second
(median of ``--repeat`` runs, the robot, map and controller built once, garbage collection
off during a run; and "cold", everything built in every run), the controller's time per
control step (the run's own ``controller_s / steps``) and the smallest pair distance and
lowest link point over the run (checked with a separate CollisionModel). Then the cost of
CollisionModel's queries on the G1 standing on the ground.

Run: ``python tools/bench_collision.py [--clips walk punch] [--repeat 7] [--robot g1]``.
"""

from __future__ import annotations

import argparse
import gc
import statistics
import time

import numpy as np

from bodymap.balance.options import BalanceOptions
from bodymap.collision import CollisionModel
from bodymap.retarget import Retargeter, read_motion, retarget
from bodymap.retarget.motion import shipped_clips
from bodymap.robots import load_imitator
from bodymap.run.options import ControllerOptions, RunOptions, WorldOptions

COMBOS = ((False, False), (True, False), (False, True), (True, True))


def _timed(fn):  # type: ignore[no-untyped-def]
    gc.collect()
    gc.disable()
    try:
        t0 = time.perf_counter()
        out = fn()
        return out, time.perf_counter() - t0
    finally:
        gc.enable()


def _options(self_collision: bool, ground: bool) -> RunOptions:
    qp = {k: True for k, on in (("self_collision", self_collision), ("ground", ground)) if on}
    return RunOptions(WorldOptions(free_base=True), ControllerOptions("qp", **qp),
                      BalanceOptions(enabled=True), allow_limit_targets=True)


def _query_costs(robot: str) -> None:
    im = load_imitator(robot)
    cm = CollisionModel(im.model, im.standing)
    q = im.model.to_q(im.standing)
    cm.update(q)
    z = cm.lowest_points().z.min()
    base = np.array([0.0, 0.0, -z, 0.0, 0.0, 0.0, 1.0])
    q = im.model.to_q(im.standing, base)
    cm.update(q)
    cases = {
        "place (from a Data's placements)": lambda: cm.place(cm.data),
        "distances, every pair": lambda: cm.distances(),
        "distances, bound 0.085 m": lambda: cm.distances(bound=0.085),
        "nearest 16 within 0.085 m": lambda: cm.nearest(16, 0.085),
        "lowest_points, every link": lambda: cm.lowest_points(),
        "lowest_points, below 0.08 m": lambda: cm.lowest_points(below=0.08),
        "ground_points 24 below 0.08 m": lambda: cm.ground_points(24, 0.08),
    }
    print(f"\nCollisionModel queries, {robot} standing on the ground ({len(cm.pairs)} "
          f"candidate pairs), median of 200 calls:")
    for name, fn in cases.items():
        fn()
        ts = []
        for _ in range(200):
            t0 = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t0)
        print(f"  {name:34s} {1e6 * statistics.median(ts):8.1f} us")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clips", nargs="+", default=["walk", "punch"])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--robot", default="g1")
    args = ap.parse_args()
    im = load_imitator(args.robot)
    check = CollisionModel(im.model, im.standing)
    print(f"kinematic world, {args.robot}, QP + balance, reading and perception included "
          f"(median of {args.repeat} runs)")
    print(f"  {'clip':10s} {'options':24s} {'frames/s':>9s} {'cold f/s':>9s} "
          f"{'us/step':>8s} {'min pair [mm]':>13s} {'lowest [mm]':>11s}")
    for clip_name in args.clips:
        clip = shipped_clips()[f"humanoid3d_{clip_name}.txt"]
        frames = read_motion(clip).frames
        for sc, gr in COMBOS:
            opt = _options(sc, gr)
            rt = Retargeter(args.robot, options=opt)
            r = rt.run(clip)  # warm-up
            warm, cold, step = [], [], []
            for _ in range(args.repeat):
                r, t = _timed(lambda rt=rt, clip=clip: rt.run(clip))
                warm.append(t)
                tm = r.summary["retarget"]["timing"]
                step.append(tm["controller_s"] / tm["steps"])
                _, t = _timed(lambda opt=opt, clip=clip: retarget(clip, args.robot, options=opt))
                cold.append(t)
            base = r.base[:, [0, 1, 2, 4, 5, 6, 3]]
            qs = [im.model.to_q(s, b) for s, b in zip(r.joints, base)]
            pair = min(check.distances(q).closest()[1] for q in qs)
            low = min(check.lowest_points(q).z.min() for q in qs)
            what = " ".join(n for n, on in (("--self-collision", sc), ("--ground", gr)) if on)
            print(f"  {clip_name:10s} {what or '(neither)':24s} "
                  f"{frames / statistics.median(warm):9.0f} "
                  f"{frames / statistics.median(cold):9.0f} "
                  f"{1e6 * statistics.median(step):8.0f} {1e3 * pair:13.1f} {1e3 * low:11.1f}",
                  flush=True)
    _query_costs(args.robot)


if __name__ == "__main__":
    main()
