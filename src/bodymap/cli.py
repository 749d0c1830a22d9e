"""The ``bodymap`` command line."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

from bodymap.errors import BodymapError


def _cmd_bodies(args: argparse.Namespace) -> int:
    from bodymap.bodies import BUILTIN_BODIES, get_body

    for name in BUILTIN_BODIES:
        print(get_body(name).describe() if args.verbose else repr(get_body(name)))
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from bodymap.bodies import get_body
    from bodymap.mappings import get_mapping
    from bodymap.metrics import InducedMetrics

    for name in ("humanoid", "upper-torso", "quadruped", "dual-arm", "v"):
        print(get_body(name))
    C = get_mapping("fig7-v-arm")
    v, h = get_body("v"), get_body("humanoid")
    m = InducedMetrics(C, v, h)
    s_a = v.state({"LA.phi": np.radians(60)})
    s_b = h.rest_state()
    print(f"{C}: V left arm raised 60 deg, humanoid at rest: induced relative-state metric "
          f"{float(m.relative_state(s_a, s_b)):.4f} rad")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="bodymap", description=__doc__)
    sub = p.add_subparsers(dest="command")
    b = sub.add_parser("bodies", help="list the built-in bodies")
    b.add_argument("-v", "--verbose", action="store_true", help="print segments and ranges")
    b.set_defaults(func=_cmd_bodies)
    d = sub.add_parser("demo", help="run the main job with built-in defaults")
    d.set_defaults(func=_cmd_demo)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return int(args.func(args) or 0)
    except BodymapError as e:
        print(f"bodymap: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("bodymap: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
