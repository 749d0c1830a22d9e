"""``bodymap map propose|search|compare``: finding the correspondence for a robot.

* ``propose ROBOT -o FILE``: a first map from the URDF alone, commented
  (:mod:`bodymap.mapping.propose`);
* ``search ROBOT --motions CLIPS... [--start FILE] -o FILE``: CMA-ES over its weights and
  offsets, scored by short kinematic retargets (:mod:`bodymap.mapping.search`);
* ``compare ROBOT MAP... --motions CLIPS...``: every metric of each map on the same clips, a
  table and a figure (:mod:`bodymap.mapping.evaluate`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

__all__ = ["add_map_parser"]


def _say(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _options(args: argparse.Namespace) -> Any:
    from bodymap.mapping.evaluate import default_options

    return default_options(args.world, args.free_base)


def _cmd_propose(args: argparse.Namespace) -> int:
    from bodymap.fileio import check_file_target, write_text
    from bodymap.mapping.propose import propose_map
    from bodymap.mapping.writer import effects_supported, proposal_toml

    out = check_file_target(args.output, "-o")
    p = propose_map(args.robot, args.demonstrator, name=args.name, free_base=args.free_base)
    table = effects_supported() if args.effects is None else args.effects
    cmd = "bodymap map propose " + " ".join(sys.argv[3:]) if sys.argv[1:3] == ["map", "propose"] \
        else f"bodymap map propose {args.robot} -o {args.output}"
    text = proposal_toml(p, cmd, effects_table=table)
    write_text(out, text)
    from bodymap.retarget import load_map

    load_map(out)  # what was written loads
    n = len({j.column for j in p.joints})
    print(f"{args.robot}: {len(p.chains)} chains paired, {n} joints mapped, "
          f"{len(p.unmapped)} left unmapped -> {out}")
    for cp in p.chains:
        print(f"  {p.robot_chains[cp.robot].name} -> {p.demo_chains[cp.demo].name}")
    if p.effects and not table:
        _say("bodymap: note: the [[effects]] table is written commented out (this bodymap's "
             "map loader does not read it yet)")
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from bodymap.fileio import check_output_folder, make_folder, write_json
    from bodymap.mapping.evaluate import compare_maps, metrics_figure, metrics_table

    if args.out:
        check_output_folder(args.out)
    results = compare_maps(args.robot, args.maps, args.motions, _options(args),
                           seconds=args.seconds, effects_from=args.effects_from, progress=_say)
    print(metrics_table(results))
    if args.out:
        folder = make_folder(args.out)
        write_json(folder / "compare.json", {"robot": args.robot, "maps": [
            {"label": r.label, "file": r.source, "runs": r.runs, "mean": r.mean()}
            for r in results]})
        (folder / "compare.txt").write_text(metrics_table(results) + "\n")
        fig = metrics_figure(results, folder / "compare.png")
        print(f"-> {folder / 'compare.json'}, {fig}")
    return 0


def _cmd_search(args: argparse.Namespace) -> int:
    from bodymap.fileio import check_file_target, write_text
    from bodymap.mapping.search import search_map

    out = check_file_target(args.output, "-o")
    start = args.start
    if start is None:
        import tempfile

        from bodymap.mapping.propose import propose_map
        from bodymap.mapping.writer import proposal_toml

        p = propose_map(args.robot)
        start = str(Path(tempfile.mkdtemp(prefix="bodymap-search-")) / "proposed.toml")
        write_text(start, proposal_toml(p, f"bodymap map propose {args.robot}"))
        _say(f"bodymap: no --start: starting from the proposed map ({start})")
    r = search_map(args.robot, start, args.motions, seconds=args.seconds, budget=args.budget,
                   popsize=args.popsize, sigma=args.sigma, seed=args.seed, jobs=args.jobs,
                   options=_options(args), progress=_say)
    head = (f"# Searched by `bodymap map search` (CMA-ES, seed {args.seed}, {r.evaluations} "
            f"candidates, {r.seconds:.0f} s) from {start}\n"
            f"# on {', '.join(Path(m).name for m in args.motions)} (first {args.seconds:g} s "
            f"each): score {r.start_score:.4f} -> {r.best_score:.4f} (lower is better)\n"
            f"#   start: {_terms(r.start_terms)}\n#   best:  {_terms(r.best_terms)}\n")
    write_text(out, head + r.best.to_toml())
    print(f"{args.robot}: score {r.start_score:.4f} -> {r.best_score:.4f} in {r.evaluations} "
          f"candidates, {r.seconds:.0f} s -> {out}")
    return 0


def _terms(t: dict[str, float]) -> str:
    return ", ".join(f"{k} {v:.4g}" for k, v in t.items())


def _positive(text: str) -> float:
    import math

    v = float(text)
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a number > 0")
    return v


def add_map_parser(sub: Any) -> None:
    """Register ``bodymap map`` and its three sub-commands on ``sub``."""
    m = sub.add_parser("map", help="find the correspondence for a robot: propose, search, "
                       "compare maps")
    msub = m.add_subparsers(dest="map_command", required=True)

    pr = msub.add_parser("propose", help="a first map from the robot's URDF alone, commented")
    pr.add_argument("robot", help="named robot (a1, go2, g1, panda, dual-panda) or a URDF path")
    pr.add_argument("-o", "--output", required=True, help="map file to write (TOML)")
    pr.add_argument("--demonstrator", default="humanoid", help="demonstrator body (default "
                    "humanoid)")
    pr.add_argument("--name", default=None, help="the map's name (default DEMONSTRATOR-ROBOT)")
    pbase = pr.add_mutually_exclusive_group()
    pbase.add_argument("--free-base", dest="free_base", action="store_true", default=None,
                       help="stand it free (default: a named robot's own; a URDF path free if "
                            "its lowest links hang below its root)")
    pbase.add_argument("--fixed-base", dest="free_base", action="store_false",
                       help="fix its root (an arm)")
    pr.add_argument("--effects-table", dest="effects", action=argparse.BooleanOptionalAction,
                    default=None, help="write [[effects]] as a table (default: if the map "
                    "loader reads it; else commented out)")
    pr.set_defaults(func=_cmd_propose)

    def common(p: argparse.ArgumentParser, seconds: float | None) -> None:
        p.add_argument("--motions", nargs="+", required=True, metavar="CLIP",
                       help="motion files, or names of clips shipped with pybullet_data")
        p.add_argument("--world", choices=("kinematic", "pybullet"), default="kinematic",
                       help="where the maps are retargeted (default kinematic)")
        base = p.add_mutually_exclusive_group()
        base.add_argument("--free-base", dest="free_base", action="store_true", default=None,
                          help="stand the robot free on its feet (a URDF path: fixed unless "
                               "given; a named robot: its own)")
        base.add_argument("--fixed-base", dest="free_base", action="store_false",
                          help="fix its root")
        p.add_argument("--seconds", type=_positive, default=seconds, metavar="S",
                       help="use the first S seconds of each clip" + (
                           f" (default {seconds:g})" if seconds else " (default: whole)"))

    se = msub.add_parser("search", help="improve a map by CMA-ES on short calibration clips")
    se.add_argument("robot", help="named robot or URDF path")
    se.add_argument("--start", default=None, metavar="MAP",
                    help="start map (default: the proposed one)")
    se.add_argument("-o", "--output", required=True, help="map file to write (TOML)")
    common(se, 1.0)
    se.add_argument("--budget", type=int, default=64, help="candidates to score (default 64)")
    se.add_argument("--popsize", type=int, default=None, help="CMA-ES population")
    se.add_argument("--sigma", type=_positive, default=0.3, help="CMA-ES initial step (0.3)")
    se.add_argument("--seed", type=int, default=1, help="CMA-ES seed >= 1 (default 1)")
    se.add_argument("--jobs", type=int, default=None, help="worker processes (default: cores)")
    se.set_defaults(func=_cmd_search)

    co = msub.add_parser("compare", help="every metric of each map on the same clips")
    co.add_argument("robot", help="named robot or URDF path")
    co.add_argument("maps", nargs="+", metavar="MAP", help="map files or ready-made map names")
    common(co, None)
    co.add_argument("--out", default=None, help="folder for compare.json, .txt and .png")
    co.add_argument("--effects-from", default=None, metavar="MAP",
                    help="measure every map without an [[effects]] table with this map's "
                         "(default: the first map that has one; '' for none)")
    co.set_defaults(func=_cmd_compare)
