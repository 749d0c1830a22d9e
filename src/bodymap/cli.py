"""The ``bodymap`` command line."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from typing import Any, NamedTuple, NoReturn

from bodymap.errors import BodymapError, ConfigError


def _cmd_bodies(args: argparse.Namespace) -> int:
    from bodymap.bodies import BUILTIN_BODIES, get_body

    for name in BUILTIN_BODIES:
        print(get_body(name).describe() if args.verbose else repr(get_body(name)))
    return 0


def _progress(step: int, total: int) -> None:
    print(f"  step {step} (cap {total})", file=sys.stderr)


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from bodymap.scenarios import SCENARIOS

    for name, sc in SCENARIOS.items():
        print(f"{name:22s} {sc.figure:18s} {sc.description}")
    return 0


class _Chosen(NamedTuple):
    """What the command line asked for, as options (nothing downstream sees ``args``)."""

    run: Any  # RunOptions
    subgoals: Any  # SubgoalOptions
    output: Any  # OutputOptions


def options_from_args(args: argparse.Namespace) -> _Chosen:
    """The command line's arguments as typed options (each checked once, by its class)."""
    from bodymap.balance.options import BalanceOptions
    from bodymap.run.options import (
        ControllerOptions,
        OutputOptions,
        RunOptions,
        SubgoalOptions,
        WorldOptions,
    )

    def given(**kw: Any) -> dict[str, Any]:
        return {k: v for k, v in kw.items() if v is not None}

    balance = given(margin=getattr(args, "margin", None), enabled=getattr(args, "balance", None),
                    model=getattr(args, "balance_model", None))
    if getattr(args, "controller", "paper") != "qp":
        flags = {"margin": "--margin", "enabled": "--balance" if balance.get("enabled")
                 else "--no-balance", "model": "--balance-model"}
        odd = [f"{flags[k]}{'' if k == 'enabled' else ' ' + repr(v)}" for k, v in balance.items()]
        if odd:
            raise ConfigError(f"{' and '.join(odd)} applies to --controller qp only (the "
                              f"{getattr(args, 'controller', 'paper')} controller keeps no "
                              "balance)")
    try:
        balance_opt = BalanceOptions(**balance)
    except ConfigError as e:
        raise ConfigError(f"--margin {balance.get('margin')!r}: {e}") from None
    run = RunOptions(
        world=WorldOptions(getattr(args, "world", "kinematic"),
                           free_base=getattr(args, "free_base", None),
                           video=getattr(args, "video", None),
                           **given(video_size=getattr(args, "video_size", None),
                                   video_view=getattr(args, "video_view", None))),
        controller=ControllerOptions(getattr(args, "controller", "paper"), gain=args.gain,
                                     rate_limit=args.rate_limit,
                                     weights=getattr(args, "weights", None),
                                     norm=getattr(args, "norm", None),
                                     solver=getattr(args, "solver", None),
                                     self_collision=getattr(args, "self_collision", None),
                                     collision_margin=getattr(args, "collision_margin", None),
                                     ground=getattr(args, "ground", None)),
        balance=balance_opt, max_steps=args.max_steps, tol=args.tol, fk=args.fk,
        seed=args.seed, start_noise=args.start_noise,
        allow_limit_targets=bool(getattr(args, "allow_limit_targets", False)))
    subgoals = SubgoalOptions(getattr(args, "subgoals", "reactive"),
                              **given(granularity=getattr(args, "granularity", None),
                                      every=getattr(args, "every", None),
                                      threshold=getattr(args, "threshold", None),
                                      reach_tol=getattr(args, "reach_tol", None),
                                      memory_size=getattr(args, "memory_size", None),
                                      give_up=getattr(args, "give_up", None),
                                      deferred=getattr(args, "deferred", None)))
    output = OutputOptions(args.out, figures=not getattr(args, "no_figures", False))
    return _Chosen(run, subgoals, output)


def _check_outputs(chosen: _Chosen) -> None:
    """Before a run: its folder (``--out``) and video (``--video``) can be written."""
    from bodymap.fileio import check_file_target, check_output_folder

    check_output_folder(chosen.output.out)
    if chosen.run.world.video:
        check_file_target(chosen.run.world.video, "--video")


def _subgoals(chosen: _Chosen) -> Any:
    from bodymap.run.factory import make_subgoals

    return make_subgoals(chosen.subgoals)


def _cmd_run(args: argparse.Namespace) -> int:
    from bodymap.report import run_scenario

    chosen = options_from_args(args)
    _check_outputs(chosen)
    res = run_scenario(args.scenario, chosen.run, subgoals=_subgoals(chosen), progress=_progress)
    out = res.write(chosen.output.out)
    s = res.summary
    m = s["metrics"]
    print(f"{args.scenario}: {s['steps']} steps, converged={s['converged']}, final metrics "
          f"relative {m['relative_state']['final']:.3g}, absolute "
          f"{m['absolute_state']['final']:.3g}, action {m['action']['final']:.3g} -> {out}")
    if not s["converged"]:
        print(f"bodymap: {s['note']}", file=sys.stderr)
    return 0 if s["converged"] else 1


def _cmd_compare(args: argparse.Namespace) -> int:
    from bodymap.scenarios import SCENARIOS

    grains = args.granularity
    if args.scenario not in SCENARIOS or args.robot is not None:
        from bodymap.compare_command import compare_motion_command

        args.granularity = grains[0]
        chosen = options_from_args(args)
        _check_outputs(chosen)
        return compare_motion_command(args.scenario, args.robot, args.map, chosen, grains,
                                      settle=args.settle, progress=_progress)
    from bodymap.compare import compare_scenario

    if len(grains) > 1 or args.map is not None:
        raise ConfigError(f"compare {args.scenario}: a scenario compares one memory "
                          f"(--granularity {','.join(grains)!r} names {len(grains)}) and has "
                          "its own map (--map); several granularities and --map are for a "
                          "motion clip with --robot")
    args.granularity = grains[0]
    chosen = options_from_args(args)
    _check_outputs(chosen)
    cmp = compare_scenario(args.scenario, chosen.run, _subgoals(chosen), progress=_progress)
    out = cmp.write(chosen.output.out, figures=chosen.output.figures)
    print(cmp.headline() + f" -> {out}")
    return 0 if cmp.converged else 1


def _cmd_demo(args: argparse.Namespace) -> int:
    from bodymap.report import demo_report

    chosen = options_from_args(args)
    results = demo_report(chosen.output.out, options=chosen.run)
    bad = [n for n, s in results.items() for c in s["claims"] if not c["holds"]]
    print(f"{len(results)} scenarios written to {chosen.output.out}/index.md; "
          f"{'all claims hold' if not bad else 'claims failing in: ' + ', '.join(sorted(set(bad)))}")
    return 0 if not bad else 1


def _cmd_retarget(args: argparse.Namespace) -> int:
    from bodymap.exports import parse_formats
    from bodymap.retarget import retarget_command

    chosen = options_from_args(args)
    return retarget_command(args.motion, args.robot, args.map, chosen.run, _subgoals(chosen),
                            chosen.output, settle=args.settle, bvh_up=args.bvh_up,
                            bvh_forward=args.bvh_forward, progress=_progress,
                            formats=parse_formats(args.format), links=_names(args.links))


def _cmd_export_urdf(args: argparse.Namespace) -> int:
    from bodymap.bodies import get_body
    from bodymap.fileio import check_file_target
    from bodymap.urdf import export_urdf

    body = get_body(args.body)
    check_file_target(args.output, "-o")
    try:
        export_urdf(body, args.output)
    except OSError as e:
        raise ConfigError(f"cannot write {args.output!r}: {e.strerror}") from None
    print(f"{body} -> {args.output}")
    return 0


def _cmd_inspect(args: argparse.Namespace) -> int:
    import json

    from bodymap.inspect_robot import inspect_robot

    report = inspect_robot(args.robot, free_base=args.free_base, seconds=args.seconds,
                           pybullet=not args.no_pybullet)
    if args.json:
        print(json.dumps(report.to_dict(), indent=1, allow_nan=False))
    else:
        print(report.table())
    return 0


def _names(text: str | None) -> tuple[str, ...]:
    """``"a,b"`` as names (none for None or an empty string)."""
    return tuple(s.strip() for s in (text or "").split(",") if s.strip())


def add_export_options(p: argparse.ArgumentParser) -> None:
    """``--format`` and ``--links``: the export files a run folder gets (bodymap.exports)."""
    g = p.add_argument_group("exports")
    g.add_argument("--format", default="bodymap", metavar="FMT[,FMT]",
                   help="files for training beside the run folder's own: bodymap (the run "
                        "folder only, default), csv, npz, pkl (GMR's layout); comma-separated")
    g.add_argument("--links", default=None, metavar="LINK[,LINK]",
                   help="npz and pkl exports: also the positions of these links")


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"{v} must be >= 1")
    return v


def _finite(text: str) -> float:
    """A finite number (``nan`` and ``inf`` are refused; each option checks its range)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a finite number")
    return v


def _finite_or_inf(text: str) -> float:
    """A number or ``inf`` (no cap); ``nan`` is refused."""
    if text.strip().lower().lstrip("+") in ("inf", "infinity"):
        return math.inf
    return _finite(text)


def _margin(text: str) -> float:
    from bodymap.limits import MAX_MARGIN

    v = _finite(text)
    if not 0 <= v <= MAX_MARGIN:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a length in 0..{MAX_MARGIN:g} [m]")
    return v


def _axis(text: str) -> str:
    """A signed axis name: x, y, z, -x, -y, -z (a + sign is allowed)."""
    letter = text.strip().lower()
    if letter[:1] in "+-":
        letter = letter[1:]
    if letter not in ("x", "y", "z"):
        raise argparse.ArgumentTypeError(f"{text!r}: expected one of x, y, z, -x, -y, -z")
    return text.strip()


def _weights(text: str) -> tuple[float, ...]:
    from bodymap.limits import MAX_METRIC_WEIGHT

    try:
        w = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected REL,ABS,ACT[,EFF] numbers"
                                         ) from None
    if (len(w) not in (3, 4) or any(not (0 <= v <= MAX_METRIC_WEIGHT) for v in w)
            or not any(v > 0 for v in w)):
        raise argparse.ArgumentTypeError(f"{text!r}: expected three or four weights "
                                         f"(REL,ABS,ACT[,EFF]) in 0..{MAX_METRIC_WEIGHT:g}, "
                                         "not all 0")
    return w


def _add_run_options(p: argparse.ArgumentParser) -> None:
    from bodymap.run.options import ControllerOptions, RunOptions

    run, ctl = RunOptions(), ControllerOptions()
    from bodymap.balance.options import BalanceOptions

    g = p.add_argument_group("imitation")
    g.add_argument("--gain", type=_finite, default=ctl.gain,
                   help=f"fraction of the error removed per step (default {ctl.gain:g}, the "
                        "paper's)")
    g.add_argument("--rate-limit", type=_finite_or_inf, default=None,
                   help="cap on each DOF's change per step [rad/step] (default: the scenario's; "
                        "retarget: the URDF's velocity limits, and 2.5 rad/s for a free robot "
                        "with the QP and balance)")
    g.add_argument("--max-steps", type=_positive_int, default=run.max_steps,
                   help=f"step cap (default {run.max_steps})")
    g.add_argument("--tol", type=_finite, default=run.tol,
                   help=f"final tolerance on the relative-state metric [rad] (default {run.tol:g})")
    g.add_argument("--fk", choices=("paper", "rigid"), default=None,
                   help="forward kinematics of pictures and paths (default: paper in the "
                        "kinematic world, rigid in PyBullet)")
    g.add_argument("--seed", type=int, default=run.seed,
                   help=f"seed of --start-noise (default {run.seed})")
    g.add_argument("--start-noise", type=_finite, default=run.start_noise,
                   help="random perturbation of the imitator's start [rad] (default 0)")
    w = p.add_argument_group("world")
    w.add_argument("--world", choices=("kinematic", "pybullet"), default="kinematic",
                   help="kinematic integration (default) or PyBullet physics (a rig on its "
                        "mount, the demonstrator replayed beside it)")
    w.add_argument("--free-base", action="store_true", default=None,
                   help="PyBullet: the rig stands free on its feet instead of on its mount")
    c = p.add_argument_group("controller")
    c.add_argument("--controller", choices=("paper", "qp"), default="paper",
                   help="the paper's rule (default) or one QP per step (induced metrics under "
                        "joint limits, velocity bounds and balance)")
    c.add_argument("--weights", type=_weights, default=None, metavar="REL,ABS,ACT[,EFF]",
                   help="qp: weights of the induced relative-state, absolute-state and action "
                        "metrics (default 1,0,0)")
    c.add_argument("--norm", choices=("l2", "l1"), default=None,
                   help="qp: squared L2 (smooth, default) or L1 (the paper's metric, exactly)")
    c.add_argument("--margin", type=_margin, default=None, metavar="M",
                   help="qp: the support polygon is shrunk by this much [m] (default "
                        f"{BalanceOptions.margin})")
    c.add_argument("--solver", default=None, metavar="NAME",
                   help="qp: daqp (default), osqp, or qpsolvers:BACKEND")
    c.add_argument("--balance", action=argparse.BooleanOptionalAction, default=None,
                   help="qp: keep the CoM over the support polygon (default: on for a free base)")
    c.add_argument("--self-collision", action="store_true", default=None,
                   help="qp: keep the robot's links --collision-margin apart (its URDF's "
                        "collision shapes)")
    c.add_argument("--collision-margin", type=_finite, default=None, metavar="M",
                   help="qp: distance kept between links with --self-collision [m] (default "
                        "0.005)")
    c.add_argument("--ground", action="store_true", default=None,
                   help="qp: keep every link of a free-standing robot above the ground")
    c.add_argument("--balance-model", choices=("static", "zmp"), default=None,
                   help="qp: static (the CoM over the polygon, default) or zmp (also the "
                        "inverted pendulum's ZMP of each step, the CoM's vertical acceleration)")


def _granularities(text: str) -> list[str]:
    from bodymap.run.options import GRANULARITIES

    grains = [g.strip() for g in text.split(",")]
    if not grains or any(g not in GRANULARITIES for g in grains):
        raise argparse.ArgumentTypeError(f"{text!r}: expected one or more of "
                                         f"{', '.join(GRANULARITIES)}, comma-separated")
    return list(dict.fromkeys(grains))


def _add_memory_options(p: argparse.ArgumentParser, source: bool = True,
                        many: bool = False) -> None:
    from bodymap.run.options import GRANULARITIES, SubgoalOptions

    sub = SubgoalOptions()
    g = p.add_argument_group("subgoal memory")
    if source:
        g.add_argument("--subgoals", choices=("reactive", "memory"), default="reactive",
                       help="reactive (the paper's, default) or a memory of subgoals")
    if many:
        g.add_argument("--granularity", type=_granularities, default=[sub.granularity],
                       metavar="G[,G...]",
                       help=f"how the demonstration is cut into subgoals: "
                            f"{', '.join(GRANULARITIES)}; a motion clip: one memory run per "
                            f"granularity, comma-separated (default {sub.granularity})")
    else:
        g.add_argument("--granularity", choices=GRANULARITIES, default=sub.granularity,
                       help=f"how the demonstration is cut into subgoals (default "
                            f"{sub.granularity})")
    g.add_argument("--every", type=_positive_int, default=sub.every,
                   help=f"with --granularity every: one subgoal per this many steps "
                        f"(default {sub.every})")
    g.add_argument("--threshold", type=_finite, default=sub.threshold,
                   help="with --granularity keypoints: a key point once the target has moved "
                        f"this far on the induced L1 metric [rad] (default {sub.threshold:g})")
    g.add_argument("--reach-tol", type=_finite, default=sub.reach_tol,
                   help="a subgoal is reached within this induced L1 distance [rad] "
                        f"(default {sub.reach_tol:g})")
    g.add_argument("--memory-size", type=_positive_int, default=sub.memory_size,
                   help="most subgoals held at once; when full the one whose removal strays "
                        f"least from the demonstrated path is dropped (default {sub.memory_size})")
    g.add_argument("--deferred", action="store_true",
                   help="deferred imitation: start once the demonstration is over")
    g.add_argument("--give-up", type=_positive_int, default=None, metavar="STEPS",
                   help="give a subgoal up after this many steps without coming closer to it "
                        "(default: never; e.g. physics with balance, where some are out of "
                        "reach)")


def _video_size(text: str) -> tuple[int, int]:
    from bodymap.errors import ConfigError as _Bad
    from bodymap.sim.video import parse_video_size

    try:
        return parse_video_size(text)
    except _Bad as e:
        raise argparse.ArgumentTypeError(str(e).removeprefix(f"--video-size {text!r}: ")
                                         ) from None


def _add_video_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("video")
    g.add_argument("--video", default=None, metavar="PATH",
                   help="write an offscreen video of the run (.gif, or .mp4 with "
                        "bodymap[video]); the kinematic world's poses are replayed in PyBullet")
    g.add_argument("--video-size", type=_video_size, default=None, metavar="WxH",
                   help="the video's size in pixels (default 480x360)")
    g.add_argument("--video-view", choices=("front", "side", "iso", "back", "top"),
                   default=None, help="the camera's angle (default front); it follows a "
                                      "free-standing robot")


class _Parser(argparse.ArgumentParser):
    """argparse's parser, its errors on one line (the usage is one ``--help`` away)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="bodymap",
        description="Robot imitation across dissimilar bodies: correspondence matrices, induced "
                    "metrics, the paper's examples, PyBullet rigs, QP control, subgoal memory, "
                    "retargeting. Start with `bodymap demo`.")
    sub = p.add_subparsers(dest="command")
    b = sub.add_parser("bodies", help="list the built-in bodies")
    b.add_argument("-v", "--verbose", action="store_true", help="print segments and ranges")
    b.set_defaults(func=_cmd_bodies)
    sc = sub.add_parser("scenarios", help="list the paper's scenarios")
    sc.set_defaults(func=_cmd_scenarios)
    r = sub.add_parser("run", help="run one scenario into a folder")
    r.add_argument("scenario", help="scenario name (see `bodymap scenarios`)")
    r.add_argument("--out", required=True, help="output folder")
    _add_run_options(r)
    _add_video_options(r)
    _add_memory_options(r)
    cm = sub.add_parser("compare", help="reactive versus memory imitation of one scenario, "
                        "or of a motion clip on a robot")
    cm.add_argument("scenario", metavar="SCENARIO|MOTION",
                    help="scenario name (see `bodymap scenarios`), or a motion file or "
                         "shipped clip name with --robot")
    cm.add_argument("--out", required=True, help="output folder")
    cm.add_argument("--robot", default=None,
                    help="motion: the robot (as for retarget: a rig, a named robot, a URDF)")
    cm.add_argument("--map", default=None, metavar="MAP",
                    help="motion: correspondence file or ready-made map (default the robot's)")
    cm.add_argument("--settle", type=_finite, default=None, metavar="S",
                    help="motion: as for retarget (default 1 s reactive, until done with "
                         "a memory)")
    cm.add_argument("--allow-limit-targets", action="store_true",
                    help="motion: run even if the map targets a joint outside its limits "
                         "on more than 5%% of the clip's frames")
    cm.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    _add_run_options(cm)
    cm.add_argument("--video", default=None, metavar="PATH",
                    help="with --world pybullet: one video per run (PATH's stem + -VARIANT)")
    _add_memory_options(cm, source=False, many=True)
    cm.set_defaults(func=_cmd_compare, subgoals="memory")
    d = sub.add_parser("demo", help="run all eight paper scenarios into one report folder")
    d.add_argument("--out", default="bodymap-report", help="report folder (default bodymap-report)")
    _add_run_options(d)
    d.set_defaults(func=_cmd_demo)
    r.set_defaults(func=_cmd_run)
    rt = sub.add_parser("retarget", help="retarget a motion clip (DeepMimic, BVH) onto a rig, "
                        "a named robot or any URDF")
    rt.add_argument("motion", help="motion file: DeepMimic clip (.txt, .json) or BVH (.bvh), or "
                    "the name of a clip shipped with pybullet_data (humanoid3d_walk.txt)")
    rt.add_argument("--robot", required=True,
                    help="built-in rig (humanoid, upper-torso, quadruped, dual-arm, v), named "
                         "robot (a1, dual-panda, panda) or the path of a URDF file")
    rt.add_argument("--map", default=None, metavar="MAP",
                    help="correspondence file (TOML) or the name of a ready-made one (default: "
                         "the robot's own ready-made map)")
    rt.add_argument("--out", required=True, help="output folder")
    rt.add_argument("--bvh-up", type=_axis, default="y", metavar="AXIS",
                    help="BVH: the file's up axis (default y)")
    rt.add_argument("--bvh-forward", type=_axis, default=None, metavar="AXIS",
                    help="BVH: the way the file's character faces (default z for y up)")
    rt.add_argument("--settle", type=_finite, default=None, metavar="S",
                    help="go on at most this long after the clip's last frame to reach its "
                         "final pose [s] (default 1; with --subgoals memory: until done)")
    rt.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    rt.add_argument("--allow-limit-targets", action="store_true",
                    help="run even if the map targets a joint outside its limits on more "
                    "than 5%% of the clip's frames (counts in summary.json)")
    _add_run_options(rt)
    _add_video_options(rt)
    _add_memory_options(rt)
    add_export_options(rt)
    rt.set_defaults(func=_cmd_retarget)
    from bodymap.batch.command import add_batch_parser

    add_batch_parser(sub, _add_run_options, _add_memory_options, add_export_options,
                     {"positive_int": _positive_int, "finite": _finite, "axis": _axis,
                      "options": options_from_args, "names": _names})
    ins = sub.add_parser("inspect", help="a robot's joints, limits, mass, feet and standing "
                         "pose, checked (on the ground and in PyBullet)")
    ins.add_argument("robot", help="built-in rig, named robot (a1, panda, dual-panda, g1, go2) "
                     "or the path of a URDF file")
    base = ins.add_mutually_exclusive_group()
    base.add_argument("--free-base", dest="free_base", action="store_true", default=None,
                      help="stand it free on its feet (default: a named robot's own; a URDF "
                           "free if its leaf links hang below its root)")
    base.add_argument("--fixed-base", dest="free_base", action="store_false",
                      help="fix its root (an arm)")
    ins.add_argument("--seconds", type=float, default=2.0, metavar="S",
                     help="how long the PyBullet check holds the standing pose [s] (default 2)")
    ins.add_argument("--no-pybullet", action="store_true", help="skip the PyBullet check")
    ins.add_argument("--json", action="store_true", help="the report as JSON")
    ins.set_defaults(func=_cmd_inspect)
    from bodymap.evaluate import add_evaluate_parser
    from bodymap.map_command import add_map_parser

    add_map_parser(sub)
    add_evaluate_parser(sub)
    e = sub.add_parser("export-urdf", help="write a built-in body as URDF")
    e.add_argument("body", help="body name (see `bodymap bodies`)")
    e.add_argument("-o", "--output", required=True, help="URDF file to write")
    e.set_defaults(func=_cmd_export_urdf)
    from bodymap.view.command import add_view_parser

    add_view_parser(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    import numpy as np

    np.seterr(all="ignore")
    try:
        return int(args.func(args) or 0)
    except BodymapError as e:
        print(f"bodymap: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        where = f" {e.filename!r}" if e.filename else ""
        print(f"bodymap: error: cannot access{where}: {e.strerror or e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("bodymap: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
