"""``bodymap retarget``: one clip onto a robot, written, summed up in one line."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from bodymap.retarget.runner import retarget
from bodymap.run.options import OutputOptions, RunOptions
from bodymap.subgoals import SubgoalSource

#: A perception residual above this [deg] is printed on the run's line (per segment).
PRINTED_RESIDUAL_DEG = 5.0


def retarget_command(motion: str, robot: str, mapping: str | None, options: RunOptions,
                     subgoals: SubgoalSource | None, output: OutputOptions, *,
                     settle: float | None = None, bvh_up: str = "y",
                     bvh_forward: str | None = None,
                     progress: Callable[[int, int], None] | None = None,
                     formats: Sequence[str] = (), links: Sequence[str] = ()) -> int:
    """``bodymap retarget``: run, write, print one line; exit 0, or 1 if the robot fell, left
    its joint limits or did not finish the clip (``--max-steps``), the reason on stderr."""
    from bodymap.fileio import check_file_target, check_output_folder

    check_output_folder(output.out)
    if options.world.video:
        check_file_target(options.world.video, "--video")
    r = retarget(motion, robot, mapping, options, subgoals, out=output.out,
                 figures=output.figures, settle=settle, bvh_up=bvh_up, bvh_forward=bvh_forward,
                 progress=progress, formats=formats, links=links)
    s = r.summary["retarget"]
    tr = s["tracking"]
    bal = s.get("balance", {})
    rms = tr["rms_error_rad"]
    parts = [(f"{Path(motion).name} -> {s['robot']['name']} ({r.summary['world']}, "
             f"{r.summary['controller']['controller']}): {len(r.times)} frames"),
             f"tracking rms {rms:.3g} rad" if rms is not None else
             f"tracking rms none ({tr.get('error_note', 'not measured')})",
             f"joint limits {'held' if s['joint_limits']['held'] else 'VIOLATED'}"]
    if "max_tilt_deg" in bal:
        parts.append(f"max tilt {bal['max_tilt_deg']:.1f} deg{' (FELL)' if bal['fell'] else ''}")
    if bal.get("com_margin_m", {}).get("min") is not None:
        parts.append(f"min CoM margin {bal['com_margin_m']['min'] * 1000:.1f} mm")
    per = s["perception"]
    if per["max_residual_deg"] > PRINTED_RESIDUAL_DEG:  # the clip outran the humanoid's ranges
        worst = sorted(per["max_residual_deg_by_segment"].items(), key=lambda kv: -kv[1])[:3]
        parts.append(f"perception clipped {per['clipped_frames']} of {s['clip_frames']} "
                     f"frames, residual up to " + ", ".join(f"{k} {v:.0f}" for k, v in worst
                                                           if v > PRINTED_RESIDUAL_DEG)
                     + " deg" + (" (the effect targets follow the clip's markers)"
                                 if "effect" in r.summary["metrics"] else ""))
    print(", ".join(parts) + f" -> {output.out}")
    outside = {k: v for k, v in s["map"]["targets_outside_limits"]["per_dof"].items() if v}
    if outside:
        frames = s["map"]["targets_outside_limits"]["frames"]
        print("bodymap: targets outside the joint limits (frames of " + str(frames) + "): "
              + ", ".join(f"{k} {v}" for k, v in sorted(outside.items())), file=sys.stderr)
    for warning in dict.fromkeys([*s.get("warnings", ()), *s["start"].get("warnings", ())]):
        print(f"bodymap: warning: {warning}", file=sys.stderr)
    why = []
    if bal.get("fell"):
        why.append("the retargeted motion fell")
    elif not s["joint_limits"]["held"]:
        why.append("the retargeted motion left the joint limits")
    if not s["finished_clip"]:
        of = s["demonstration_steps"] - 1
        cap = (f" at --max-steps {options.max_steps}" if options.max_steps < of else "")
        why.append(f"the run stopped{cap} before the clip's end ({r.summary['steps']} of "
                   f"{of} steps)")
    if why:
        print("bodymap: " + "; ".join(why) + "; see summary.json", file=sys.stderr)
    return 1 if why else 0


__all__ = ["retarget_command"]
