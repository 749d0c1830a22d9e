"""Constrained retargeting: a human walk onto real robot models, under their limits.

A DeepMimic clip (``humanoid3d_walk.txt``, 39 frames at 30 Hz) is perceived as the paper
humanoid (rigid-chain FK, the FK of URDF robots) and mapped onto:

1. the Unitree a1 through the ready-made map ``humanoid-a1`` (arms -> front legs, legs ->
   rear legs: a trot), an *affine* map ``S_target = S_human C + b`` whose offset ``b`` is the
   a1's standing pose (its calves cannot reach 0), in the kinematic world with the QP
   controller, balance off and on (the QP moves the free-flyer base and keeps the CoM over
   the stance feet), then standing free in PyBullet with the QP and balance;
2. two Franka Pandas side by side (``dual-panda``, a URDF generated at run time), one arm
   each, around Franka's "ready" pose, with the paper's controller;
3. the a1 again through a hand-written map (rear legs only, written here as TOML text).

Run:  python examples/constrained_retargeting.py [--out DIR] [--video a1.gif]

It should show (numbers of one machine):
  the map's offset: the human at rest lands on the a1 standing (thighs 0.8/1.0, calves -1.5)
  a1 kinematic QP, balance off: tracking RMS ~0.04 rad; balance on: ~0.08 rad (the diagonal
      pairs swing in turn over the line between the other two feet, the weight shifted
      first; standing still would be 0.22 rad), joint limits held in both
  a1 PyBullet QP + balance: the clip finishes standing (tracking ~0.08 rad, max tilt ~6
      degrees against ~29 without balance; joints capped at 2.5 rad/s for the balance), the CoM margin (negative by a few cm while a
      diagonal pair is up: two feet span a line) and the QP slack in the summary
  dual-panda: joints.csv columns = the 18 joint names (left_panda_joint1, ...), limits held
  hand-written map: 2 mapped joints, the other 10 hold the standing pose
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from bodymap.balance.options import BalanceOptions
from bodymap.bodies import humanoid
from bodymap.retarget import Retargeter, load_map, retarget
from bodymap.robots import load_imitator
from bodymap.run.options import RunOptions, WorldOptions


def walk_clip() -> Path:
    import pybullet_data

    return Path(pybullet_data.getDataPath()) / "data" / "motions" / "humanoid3d_walk.txt"


def _line(name: str, r) -> str:  # type: ignore[no-untyped-def]
    s = r.summary["retarget"]
    bal = s.get("balance", {})
    parts = [f"{name:34s} tracking RMS {s['tracking']['rms_error_rad']:.3f} rad",
             f"limits {'held' if s['joint_limits']['held'] else 'VIOLATED'}"]
    if "max_tilt_deg" in bal:
        parts.append(f"max tilt {bal['max_tilt_deg']:.1f} deg{' FELL' if bal['fell'] else ''}")
    if bal.get("com_margin_m", {}).get("min") is not None:
        parts.append(f"CoM margin min {1e3 * bal['com_margin_m']['min']:+.0f} mm")
    if bal.get("slack", {}).get("max") is not None:
        parts.append(f"slack max {bal['slack']['max']:.1e}")
    return ", ".join(parts)


def main(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=None, help="also write the run folders here")
    p.add_argument("--video", default=None, help="a GIF (or MP4) of the a1 in PyBullet")
    args = p.parse_args(argv)
    walk = walk_clip()
    out = Path(args.out) if args.out else None
    results: dict = {}

    # 1. the affine map: where the human's rest pose lands
    a1 = load_imitator("a1")
    C, path = load_map("humanoid-a1", humanoid(), a1.model)
    at_rest = C.target_state(humanoid().rest_state())
    print(f"map {C.name} ({path}): {int(C.eps.sum())} mapped joints, offset b = "
          f"the a1 standing pose: "
          + ", ".join(f"{n} {v:.2f}" for n, v in zip(a1.joint_names[:3], at_rest[:3])) + ", ...")
    assert np.allclose(at_rest[C.eps > 0], a1.standing[C.eps > 0])

    for balance in (False, True):
        opt = RunOptions(WorldOptions(free_base=True), "qp", BalanceOptions(enabled=balance))
        r = retarget(walk, a1, options=opt,
                     out=out / f"a1-kinematic-balance-{balance}" if out else None)
        results[("a1", "kinematic", balance)] = r.summary
        print(_line(f"a1 kinematic, QP, balance {'on' if balance else 'off'}", r))

    world = WorldOptions("pybullet", free_base=True, video=args.video or None)
    r = retarget(walk, a1, options=RunOptions(world, "qp", BalanceOptions(enabled=True)),
                 out=out / "a1-pybullet" if out else None)
    results[("a1", "pybullet")] = r.summary
    print(_line("a1 PyBullet standing free, QP", r))

    # 2. two Pandas, one arm each; the trajectory as CSV columns named by joint
    panda = Retargeter("dual-panda")
    r = panda.run(walk, out=out / "dual-panda" if out else None)
    results[("dual-panda",)] = r.summary
    header = r.csv_text().splitlines()[0].split(",")
    print(_line("dual-panda kinematic, paper rule", r))
    print(f"  joints.csv: {len(r.times)} rows x {header[:3]} ... {header[-1]} "
          f"({len(header) - 1} joints)")

    # 3. a hand-written map: only the rear legs, about their standing angles
    text = """name = "rear-legs"
demonstrator = "humanoid"
imitator = "a1"
[weights."LH.theta"]
RL_upper_joint = 1.0
[weights."RH.theta"]
RR_upper_joint = -1.0
[offset]
RL_upper_joint = 1.0
RR_upper_joint = 1.0
"""
    with tempfile.TemporaryDirectory() as tmp:
        m = Path(tmp) / "rear-legs.toml"
        m.write_text(text)
        r = retarget(walk, a1, m)
    C = r.run.correspondence
    still = r.joints[:, C.eps == 0]
    print(_line("a1 kinematic, hand-written map", r))
    print(f"  {int(C.eps.sum())} mapped joints; the other {int((C.eps == 0).sum())} hold the "
          f"standing pose: {np.allclose(still, a1.standing[C.eps == 0])}")
    if out:
        print(f"written: {out}/(a1-kinematic-balance-*, a1-pybullet, dual-panda)")
    return results


if __name__ == "__main__":
    main()
