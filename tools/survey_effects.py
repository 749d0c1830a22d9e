"""Survey: every shipped DeepMimic clip and the BVH capture onto a robot, kinematic world,
the QP with the effect term (``--weights 1,0,0,10``), the contact-following feet and, with
``--collision``, the self-collision and ground constraints. One markdown row per clip:

* floating %: frames where the human has a foot on the ground and no robot foot frame is
  within 1 cm of the ground (the lowest foot frame's height at the start);
* stance speed: median horizontal speed [m/s] of the robot's foot frames while within 1 cm;
* lowest foot: the lowest foot contact point over the run [m] (``foot_lift``, below 0:
  through the ground);
* travel ratio: the robot root's horizontal travel over the clip against its target's (the
  human's scaled by the root heights), for clips that travel more than 0.2 m;
* limb median max: the worst limb's median angle to the human's [deg]
  (:func:`bodymap.effects.limbs.limb_angles`);
* lifts: lift-offs per robot foot against the human's feet it follows;
* relaxed: steps solved on the relaxed layout (feet and polygon soft).

Run: ``python tools/survey_effects.py [--robot g1] [--collision]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from bodymap.effects.limbs import limb_angles
from bodymap.retarget import Retargeter
from bodymap.retarget.motion import shipped_clips
from bodymap.run.options import ControllerOptions, RunOptions

BVH = Path(__file__).resolve().parents[1] / "tests" / "data" / "bvh" / "cmu_131_01_walk.bvh"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--robot", default="g1")
    p.add_argument("--collision", action="store_true")
    a = p.parse_args()
    extra = {"self_collision": True, "ground": True} if a.collision else {}
    rt = Retargeter(a.robot, None, RunOptions(controller=ControllerOptions(
        "qp", weights=(1.0, 0.0, 0.0, 10.0), **extra)))
    clips = [c for c in shipped_clips() if c.startswith("humanoid3d")] + [str(BVH)]
    print("| clip | floating % | stance speed m/s | lowest foot m | travel ratio | "
          "limb median max deg | lifts robot/human | relaxed |")
    print("|---|---:|---:|---:|---:|---:|---|---:|")
    for c in clips:
        r = rt.run(c)
        arr, T, S = r.run.arrays, r.run.summary["demonstration_steps"], r.run.summary
        x = arr["effect_position"][:T]
        links = [f.split("+") for f in S["controller"]["feet"]]
        feet = [k for k, n in enumerate(arr["effect_names"])
                if any(str(n).split("->")[1] in ls for ls in links)]
        h = x[:, feet, 2] - x[0, feet, 2].min()
        src = arr["contact_source"][:T]
        floating = (src.any(1) & ~(h <= 0.01).any(1)).mean()
        v = np.linalg.norm(np.diff(x[:, feet, :2], axis=0), axis=2) / S["dt"]
        on = (h[1:] <= 0.01) & (h[:-1] <= 0.01)
        speed = float(np.median(v[on])) if on.any() else float("nan")
        tg = arr["effect_root_target"]
        want = np.linalg.norm(tg[T - 1, :2] - tg[0, :2])
        got = np.linalg.norm(x[T - 1, 0, :2] - x[0, 0, :2])
        ang = limb_angles(rt.demonstrator, arr["effect_names"], arr["effect_source"],
                          arr["effect_source_heading"], arr["effect_position"],
                          arr["effect_heading"])
        worst = max((float(np.median(s[:T])) for s in ang.values()), default=float("nan"))
        ph = arr["foot_phase"]
        lifts = (np.diff((ph == 0).astype(int), axis=0) == 1).sum(0)
        src_lifts = (np.diff(arr["contact_source"].astype(int), axis=0) == -1).sum(0)
        print(f"| {Path(c).name} | {100 * floating:.0f} | {speed:.3f} | "
              f"{np.nanmin(arr['foot_lift']):.3f} | "
              f"{got / want if want > 0.2 else float('nan'):.2f} | {worst:.1f} | "
              f"{lifts.tolist()}/{src_lifts.tolist()} | {int((arr['qp_status'] == 2).sum())} |",
              flush=True)


if __name__ == "__main__":
    main()
