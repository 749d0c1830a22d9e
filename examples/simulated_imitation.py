"""Simulated imitation: the same imitation, kinematic and under PyBullet physics.

Two imitators of a human demonstrator, each run twice, in the kinematic world (commands
applied exactly, within the joint ranges) and as a PyBullet rig (position motors with the
URDF's effort and velocity limits, gravity, contacts):

1. the paper's Fig. 5 left: the humanoid's arms and legs drive the AIBO-like quadruped's
   legs (``fig5-quadruped-legs``; the dog hangs on its tripod);
2. a real human walk (``pybullet_data/data/motions/humanoid3d_walk.txt``), perceived as the
   paper humanoid (rigid-chain FK), driving the same quadruped rig through the ready-made
   map ``humanoid-quadruped`` (LS->FL, RS->FR, LH->BL, RH->BR: a trot).

Run:  python examples/simulated_imitation.py [--out DIR] [--video run.gif]

It should show (paper controller, the paper's gain 0.5):
  fig5-quadruped-legs  kinematic 100 steps converged, relative metric ~1.5e-05 rad
                       pybullet  100 steps converged, relative metric ~4e-05 rad
  (the absolute metric ends at ~0.70 rad in both: the dog's legs hang from other fixed angles)
  walk -> quadruped    both worlds finish the clip's 39 frames (+ ~8 steps to settle) with
                       the joint limits held; tracking RMS ~0.06 rad kinematic, ~0.07 rad in
                       PyBullet (the half-error rule lags a 30 Hz clip by about a frame)
"""

from __future__ import annotations

import argparse
from pathlib import Path

from bodymap.report import run_scenario
from bodymap.retarget import retarget
from bodymap.run.options import RunOptions, WorldOptions


def walk_clip() -> Path:
    import pybullet_data

    return Path(pybullet_data.getDataPath()) / "data" / "motions" / "humanoid3d_walk.txt"


def main(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=None, help="also write the run folders here")
    p.add_argument("--video", default=None, help="a GIF (or MP4) of the PyBullet walk run")
    args = p.parse_args(argv)
    out: dict = {}

    for world in ("kinematic", "pybullet"):
        r = run_scenario("fig5-quadruped-legs", RunOptions(world=world))
        s = r.summary
        m = s["metrics"]
        print(f"fig5-quadruped-legs  {world:9s} {s['steps']} steps, converged={s['converged']}, "
              f"relative {m['relative_state']['final']:.1e} rad, absolute "
              f"{m['absolute_state']['final']:.2f} rad, action {m['action']['final']:.1e} rad")
        out[("fig5", world)] = s
        if args.out:
            r.write(Path(args.out) / f"fig5-{world}")

    for world in ("kinematic", "pybullet"):
        video = args.video if world == "pybullet" and args.video else None
        folder = Path(args.out) / f"walk-quadruped-{world}" if args.out else None
        r = retarget(walk_clip(), "quadruped", options=RunOptions(WorldOptions(world, video=video)),
                     out=folder)
        s = r.summary["retarget"]
        print(f"walk -> quadruped    {world:9s} {s['clip_frames']} frames + "
              f"{len(r.times) - s['clip_frames']} settling steps, joint limits "
              f"{'held' if s['joint_limits']['held'] else 'VIOLATED'}, tracking RMS "
              f"{s['tracking']['rms_error_rad']:.3f} rad, final relative metric "
              f"{s['tracking']['final']:.1e} rad")
        out[("walk", world)] = r.summary
        if folder:
            print(f"  written: {folder} (joints.csv, motion.json, summary.json, trace.npz, "
                  "figures)")
    return out


if __name__ == "__main__":
    main()
