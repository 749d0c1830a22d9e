"""Write ``urdf/<name>.urdf`` for every built-in body, or check that the files are current.

Usage::

    python tools/generate_urdfs.py            # (re)write urdf/*.urdf
    python tools/generate_urdfs.py --check    # exit 1, listing the files that differ
    python tools/generate_urdfs.py --out DIR  # write (or check) elsewhere
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bodymap.bodies import BUILTIN_BODIES
from bodymap.urdf import export_urdf

URDF_DIR = Path(__file__).resolve().parents[1] / "urdf"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="write nothing; exit 1 if a file is missing or differs")
    ap.add_argument("--out", type=Path, default=URDF_DIR, help=f"folder (default {URDF_DIR})")
    args = ap.parse_args(argv)
    stale = []
    for name, make in BUILTIN_BODIES.items():
        path = args.out / f"{name}.urdf"
        text = export_urdf(make())
        if args.check:
            if not path.is_file() or path.read_text() != text:
                stale.append(path)
        else:
            args.out.mkdir(parents=True, exist_ok=True)
            export_urdf(make(), path)
            print(f"wrote {path}")
    if stale:
        print("out of date (run tools/generate_urdfs.py):", file=sys.stderr)
        for path in stale:
            print(f"  {path}", file=sys.stderr)
        return 1
    if args.check:
        print(f"{len(BUILTIN_BODIES)} URDF files up to date in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
