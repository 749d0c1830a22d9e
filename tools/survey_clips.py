"""Survey: every DeepMimic clip shipped in ``pybullet_data`` retargeted onto robots, with the
QP controller, balance on and off, in one world; per run whether the robot fell (and when),
the trunk's largest tilt, the smallest CoM (and, where the trace has it, ZMP) margin, the
joint tracking against standing still, the joint-limit excess and the effort ratio.

Robots (``tools/survey_robots.py``): g1, go2, a1, aliengo, laikago, mini_cheetah, talos.

Tracking ratio = RMS joint error over the clip's frames (mapped DOFs) / the same for a robot
that does not move from its standing pose (< 1: it imitates; 0: perfectly). "Fell": the
summary's fall rule (tilt > 60 deg, and with physics the root below 0.4 of its standing
height; in the kinematic world a root that low is a crouch, the feet held).

Run: ``python tools/survey_clips.py [--robots a1 talos] [--world pybullet] [--clips walk ...]
[--balance on off] [--jsonl out.jsonl]``; ``--table out.jsonl ...`` prints the table of
earlier runs (several files: one table) without running anything.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import pybullet_data

sys.path.insert(0, str(Path(__file__).parent))

from survey_robots import ROBOTS, survey_robot

from bodymap.balance.options import BalanceOptions
from bodymap.bodies import get_body
from bodymap.retarget import retarget
from bodymap.run.options import RunOptions, WorldOptions

CLIPS = ("walk", "run", "jump", "kick", "punch", "dance_a", "dance_b", "spin", "crawl",
         "backflip", "cartwheel", "roll", "spinkick", "getup_facedown", "getup_faceup")


def _nanmin(a: np.ndarray | None) -> float:
    if a is None:
        return float("nan")
    a = np.asarray(a, dtype=float)
    a = a[np.isfinite(a)]
    return float(a.min()) if a.size else float("nan")


def survey(clip: str, robot: str, world: str, balance: bool,
           model: str | None = None) -> dict[str, object]:
    """One run: the survey's row (a JSON-able dict)."""
    path = f"{pybullet_data.getDataPath()}/data/motions/humanoid3d_{clip}.txt"
    bal = BalanceOptions(enabled=balance) if model is None else BalanceOptions(
        enabled=balance, model=model)
    opt = RunOptions(WorldOptions(world, free_base=True), "qp", bal, allow_limit_targets=True)
    spec = survey_robot(robot)
    mapping = None if spec.mapping is None else spec.mapping(get_body("humanoid"))
    t0 = time.perf_counter()
    r = retarget(path, spec.robot, mapping, options=opt, figures=False)
    a = r.run.arrays
    eps = r.run.correspondence.eps > 0
    rows = slice(1, r.summary["demonstration_steps"])
    moved = (a["imitator_state"] - a["target_state"])[rows][:, eps]
    still = (r.imitator.standing - a["target_state"])[rows][:, eps]
    s = r.summary["retarget"]
    b = s.get("balance", {})
    return {"robot": robot, "clip": clip, "world": world, "balance": balance,
            "model": model or "default",
            "fell": bool(b.get("fell", False)), "fall_time_s": b.get("fall_time_s"),
            "max_tilt_deg": float(b.get("max_tilt_deg", float("nan"))),
            "min_com_margin_m": _nanmin(a.get("com_margin")),
            "min_zmp_margin_m": _nanmin(a.get("zmp_margin")),
            "ratio": float(np.sqrt(np.mean(moved ** 2)) / np.sqrt(np.mean(still ** 2))),
            "rms_error_rad": s["tracking"]["rms_error_rad"],
            "limit_excess_rad": s["joint_limits"]["max_excess_rad"],
            "max_effort_ratio": float(np.nanmax(a["effort_ratio"]))
            if "effort_ratio" in a else float("nan"),
            "would_stand": (s.get("prediction") or {}).get("would_stand"),
            "run_s": time.perf_counter() - t0}


def _f(v: object, fmt: str) -> str:
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "-"
    return format(v, fmt)


def table(rows: list[dict]) -> str:
    """The survey's table (markdown), one line per run, then the falls per robot."""
    head = ("| robot | clip | balance | fell (s) | max tilt [deg] | min CoM margin [mm] | "
            "min ZMP margin [mm] | tracking ratio | limit excess [rad] | max effort ratio |")
    out = [head, "|" + "---|" * 10]
    for r in rows:
        fell = f"FELL {_f(r['fall_time_s'], '.2f')}" if r["fell"] else "no"
        bal = ("on" if r["balance"] else "off") + ("" if r["model"] == "default"
                                                   else f" ({r['model']})")
        out.append(f"| {r['robot']} | {r['clip']} | {bal} | {fell} | "
                   f"{_f(r['max_tilt_deg'], '.1f')} | {_f(r['min_com_margin_m'] * 1e3, '.0f')} | "
                   f"{_f(r['min_zmp_margin_m'] * 1e3, '.0f')} | {_f(r['ratio'], '.2f')} | "
                   f"{_f(r['limit_excess_rad'], '.3f')} | {_f(r['max_effort_ratio'], '.2f')} |")
    out.append("")
    groups: dict[tuple, list[bool]] = {}
    for r in rows:
        groups.setdefault((r["robot"], r["world"], r["balance"], r["model"]), []).append(
            r["fell"])
    for (robot, world, balance, model), fell in groups.items():
        out.append(f"- {robot}, {world}, balance {'on' if balance else 'off'} ({model}): fell "
                   f"on {sum(fell)}/{len(fell)} clips")
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", nargs="+", default=["a1"], choices=ROBOTS)
    ap.add_argument("--world", default="pybullet", choices=("pybullet", "kinematic"))
    ap.add_argument("--clips", nargs="+", default=list(CLIPS))
    ap.add_argument("--balance", nargs="+", default=["on", "off"], choices=("on", "off"))
    ap.add_argument("--model", default=None, help="BalanceOptions.model (default: its default)")
    ap.add_argument("--jsonl", type=Path, help="append each run's row to this file")
    ap.add_argument("--table", type=Path, nargs="+", help="print the table of these files")
    args = ap.parse_args()
    if args.table:
        rows = [json.loads(line) for p in args.table for line in p.read_text().splitlines()
                if line.strip()]
        print(table(rows))
        return
    rows = []
    for robot in args.robots:
        for clip in args.clips:
            for balance in args.balance:
                try:
                    row = survey(clip, robot, args.world, balance == "on", args.model)
                except Exception as e:  # noqa: BLE001  (a run that cannot start: reported)
                    print(f"{robot} {clip} balance {balance}: {type(e).__name__}: {e}",
                          flush=True)
                    continue
                rows.append(row)
                print(f"{robot:12s} {clip:15s} balance {balance:3s} "
                      f"{'FELL' if row['fell'] else 'ok  '} tilt {row['max_tilt_deg']:5.1f} "
                      f"ratio {row['ratio']:5.2f} ({row['run_s']:.0f} s)", flush=True)
                if args.jsonl:
                    with args.jsonl.open("a") as f:
                        f.write(json.dumps(row) + "\n")
    print(table(rows))


if __name__ == "__main__":
    main()
