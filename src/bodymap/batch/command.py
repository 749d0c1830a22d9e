"""``bodymap batch``: many clips onto one robot, one run folder each, an index, a progress
bar; exit 1 if any clip failed."""

from __future__ import annotations

import argparse
from typing import Any


def add_batch_parser(sub: Any, add_run_options: Any, add_memory_options: Any,
                     add_export_options: Any, types: dict[str, Any]) -> None:
    """The ``batch`` sub-command (cli.py passes its shared option groups, its argument types
and, as ``types["options"]`` and ``types["names"]``, how it turns arguments into options)."""
    b = sub.add_parser("batch", help="retarget many clips (files, folders, globs) onto one "
                       "robot: a run folder each and an index, on all cores or a Ray cluster")
    b.add_argument("motions", nargs="+", metavar="MOTIONS",
                   help="motion files (DeepMimic, BVH), folders (searched recursively) or "
                        "glob patterns")
    b.add_argument("--robot", required=True,
                   help="built-in rig, named robot (a1, panda, dual-panda, g1, go2) or a URDF")
    b.add_argument("--map", default=None, metavar="MAP",
                   help="correspondence file or ready-made map (default: the robot's own)")
    b.add_argument("--out", required=True, help="the batch's folder (run folders, index.csv)")
    b.add_argument("--workers", type=types["positive_int"], default=None, metavar="N",
                   help="worker processes or Ray actors (default: the CPUs available)")
    b.add_argument("--engine", choices=("local", "ray"), default="local",
                   help="local process pool (default) or Ray (pip install \"bodymap[ray]\")")
    b.add_argument("--address", default=None, metavar="ADDR",
                   help="--engine ray: a running cluster's address (auto, ray://HOST:10001); "
                        "default a local Ray")
    b.add_argument("--timeout", type=types["finite"], default=None, metavar="S",
                   help="per-clip limit [s]: a clip past it fails and its worker is replaced "
                        "(default none)")
    b.add_argument("--redo", action="store_true",
                   help="run every clip again (default: skip clips whose folder is complete "
                        "for the same inputs and options)")
    b.add_argument("--quiet", action="store_true",
                   help="no progress bar (for logs): failures and the summary line only")
    b.add_argument("--figures", action="store_true", help="write each run's PNG figures")
    b.add_argument("--bvh-up", type=types["axis"], default="y", metavar="AXIS",
                   help="BVH: the files' up axis (default y)")
    b.add_argument("--bvh-forward", type=types["axis"], default=None, metavar="AXIS",
                   help="BVH: the way the characters face (default z for y up)")
    b.add_argument("--settle", type=types["finite"], default=None, metavar="S",
                   help="go on at most this long after each clip's end [s] (default 1)")
    b.add_argument("--allow-limit-targets", action="store_true",
                   help="run clips whose map targets a joint outside its limits on more than "
                        "5%% of their frames (otherwise such a clip fails)")
    add_run_options(b)
    add_memory_options(b)
    add_export_options(b)
    b.set_defaults(func=lambda args: batch_command(args, types["options"], types["names"]))


def batch_command(args: argparse.Namespace, options_from_args: Any, names: Any) -> int:
    """``bodymap batch``: run, print one line; exit 0, or 1 if any clip failed."""
    import sys

    from bodymap.batch.runner import run_batch
    from bodymap.batch.worker import BatchSpec
    from bodymap.exports import parse_formats

    chosen = options_from_args(argparse.Namespace(**{**vars(args), "no_figures": True}))
    spec = BatchSpec(args.robot, args.map, chosen.run, chosen.subgoals, settle=args.settle,
                     bvh_up=args.bvh_up, bvh_forward=args.bvh_forward, figures=args.figures,
                     formats=parse_formats(args.format), links=names(args.links))
    res = run_batch(args.motions, spec, args.out, workers=args.workers, engine=args.engine,
                    timeout=args.timeout, address=args.address, quiet=args.quiet,
                    redo=args.redo)
    done = len(res.rows) - len(res.failed)
    frames = sum(int(r.get("frames") or 0) for r in res.rows if r["status"] == "done")
    again = f" ({res.skipped} complete before)" if res.skipped else ""
    print(f"{len(res.rows)} clips onto {args.robot}: {done} done{again}, {len(res.failed)} "
          f"failed; {frames} frames in {res.wall_s:.1f} s -> {res.index[0]}")
    if res.failed:
        print(f"bodymap: {len(res.failed)} of {len(res.rows)} clips failed (their errors in "
              f"{res.index[0]})", file=sys.stderr)
    return 1 if res.failed else 0


__all__ = ["add_batch_parser", "batch_command"]
