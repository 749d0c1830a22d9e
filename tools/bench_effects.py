"""Benchmark kinematic retargeting onto the G1 with the effect term (the effects issue).

For each clip, one :class:`bodymap.retarget.Retargeter` per configuration, built once and
warmed by a first run; then the median wall time of ``--repeat`` runs of ``run(clip)``,
everything of a clip included (reading the file, perception, the effect targets, the loop,
the effect positions and metrics; no files written). Reported as recorded rows per second
(the clip's frames plus the settle), side by side:

* ``joint``: the QP on the paper's joint-space metric alone (``--weights 1,0,0,0``);
* ``effects``: the joint-space metric plus the effect term and the contact-following feet
  (``--weights 1,0,0,10``);
* ``effects+collision``: the same with the self-collision and ground constraints, where
  this build has them (``QPOptions.self_collision``, ``QPOptions.ground``).

Run: ``python tools/bench_effects.py [--robot g1] [--repeat 5] [--clips walk run ...]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import statistics
import time
from pathlib import Path

from bodymap.control.options import QPOptions
from bodymap.retarget import Retargeter
from bodymap.run.options import ControllerOptions, RunOptions

CLIPS = ("humanoid3d_walk.txt", "humanoid3d_run.txt", "humanoid3d_punch.txt",
         "humanoid3d_dance_a.txt", "humanoid3d_backflip.txt")
BVH = Path(__file__).resolve().parents[1] / "tests" / "data" / "bvh" / "cmu_131_01_walk.bvh"


def configurations() -> dict[str, RunOptions]:
    out = {
        "joint": RunOptions(controller=ControllerOptions("qp", weights=(1.0, 0.0, 0.0, 0.0)),
                            allow_limit_targets=True),
        "effects": RunOptions(controller=ControllerOptions("qp",
                                                           weights=(1.0, 0.0, 0.0, 10.0))),
    }
    fields = {f.name for f in dataclasses.fields(QPOptions)}
    if {"self_collision", "ground"} <= fields and hasattr(ControllerOptions, "self_collision"):
        out["effects+collision"] = RunOptions(controller=ControllerOptions(
            "qp", weights=(1.0, 0.0, 0.0, 10.0), self_collision=True, ground=True))  # type: ignore[call-arg]
    return out


def bench(robot: str, clip: str, options: RunOptions, repeat: int) -> tuple[int, float]:
    """(rows, median wall time [s]) of ``repeat`` warm runs of one clip."""
    rt = Retargeter(robot, None, options)
    r = rt.run(clip)
    times = []
    for _ in range(repeat):
        gc.disable()
        t0 = time.perf_counter()
        r = rt.run(clip)
        times.append(time.perf_counter() - t0)
        gc.enable()
    return len(r.times), statistics.median(times)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--robot", default="g1")
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--clips", nargs="*", default=None)
    a = p.parse_args()
    clips = [c if c.endswith((".txt", ".bvh")) else f"humanoid3d_{c}.txt"
             for c in (a.clips or [])] or [*CLIPS, str(BVH)]
    configs = configurations()
    print("| clip | rows | " + " | ".join(f"{k} (frames/s)" for k in configs) + " |")
    print("|---|---:|" + "---:|" * len(configs))
    for clip in clips:
        cells, rows = [], 0
        for options in configs.values():
            rows, wall = bench(a.robot, clip, options, a.repeat)
            cells.append(f"{rows / wall:,.0f}")
        print(f"| {Path(clip).name} | {rows} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
