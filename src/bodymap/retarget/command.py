"""``bodymap retarget``: one clip onto a robot, written, summed up in one line."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

from bodymap.retarget.runner import retarget
from bodymap.run.options import OutputOptions, RunOptions
from bodymap.subgoals import SubgoalSource


def retarget_command(motion: str, robot: str, mapping: str | None, options: RunOptions,
                     subgoals: SubgoalSource | None, output: OutputOptions, *,
                     settle: float | None = None, bvh_up: str = "y",
                     bvh_forward: str | None = None,
                     progress: Callable[[int, int], None] | None = None) -> int:
    """``bodymap retarget``: run, write, print one line; exit 0, or 1 if the robot fell or
    left its joint limits."""
    r = retarget(motion, robot, mapping, options, subgoals, out=output.out,
                 figures=output.figures, settle=settle, bvh_up=bvh_up, bvh_forward=bvh_forward,
                 progress=progress)
    s = r.summary["retarget"]
    tr = s["tracking"]
    bal = s.get("balance", {})
    parts = [(f"{Path(motion).name} -> {s['robot']['name']} ({r.summary['world']}, "
             f"{r.summary['controller']['controller']}): {len(r.times)} frames"),
             f"tracking rms {tr['rms_error_rad']:.3g} rad",
             f"joint limits {'held' if s['joint_limits']['held'] else 'VIOLATED'}"]
    if "max_tilt_deg" in bal:
        parts.append(f"max tilt {bal['max_tilt_deg']:.1f} deg{' (FELL)' if bal['fell'] else ''}")
    if bal.get("com_margin_m", {}).get("min") is not None:
        parts.append(f"min CoM margin {bal['com_margin_m']['min'] * 1000:.1f} mm")
    print(", ".join(parts) + f" -> {output.out}")
    bad = not s["joint_limits"]["held"] or bal.get("fell", False)
    if bad:
        print("bodymap: the retargeted motion " + ("fell" if bal.get("fell") else
              "left the joint limits") + "; see summary.json", file=sys.stderr)
    return 1 if bad else 0



__all__ = ["retarget_command"]
