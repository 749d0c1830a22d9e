"""``bodymap view RUN_DIR``: the run folder's replay page, written if absent; its path printed
(and opened in a browser with ``--open``)."""

from __future__ import annotations

import argparse
import sys

__all__ = ["add_view_parser"]


def _cmd_view(args: argparse.Namespace) -> int:
    from bodymap.view.folder import view_folder

    path = view_folder(args.run_dir, rebuild=args.rebuild).resolve()
    print(path)
    if args.open:
        import webbrowser

        if not webbrowser.open(path.as_uri()):
            print(f"no browser found: open {path.as_uri()} yourself", file=sys.stderr)
    return 0


def add_view_parser(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Register ``bodymap view`` on the command line's sub-parsers."""
    v = sub.add_parser("view", help="a run folder's 3-D replay page (report.html): print its "
                                    "path, write it if absent")
    v.add_argument("run_dir", metavar="RUN_DIR", help="a folder `bodymap run` or `bodymap "
                                                      "retarget` wrote")
    v.add_argument("--rebuild", action="store_true",
                   help="write report.html again from the folder's files")
    v.add_argument("--open", action="store_true", help="open it in the default browser")
    v.set_defaults(func=_cmd_view)
