"""``bodymap compare MOTION --robot ROBOT``: the clip retargeted reactively and with a memory
per granularity, written, summed up in one line per run."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from typing import Any


def compare_motion_command(motion: str, robot: str | None, mapping: str | None, chosen: Any,
                           granularities: Sequence[str], *, settle: float | None = None,
                           progress: Callable[[int, int], None] | None = None) -> int:
    """Run, write ``--out``, print the headline; exit 0, or 1 if a run fell or did not
    finish the clip (the reason on stderr)."""
    from bodymap.compare_motion import compare_motion
    from bodymap.errors import ConfigError

    if robot is None:
        from bodymap.scenarios import SCENARIOS

        raise ConfigError(f"compare {motion!r}: not a scenario ({', '.join(SCENARIOS)}); a "
                          "motion clip needs --robot ROBOT")
    cmp = compare_motion(motion, robot, mapping, chosen.run, chosen.subgoals, granularities,
                         settle=settle, progress=progress)
    out = cmp.write(chosen.output.out, figures=chosen.output.figures)
    print(cmp.headline() + f" -> {out}")
    for name, e in cmp.summary["variants"].items():
        if e.get("path_fidelity_note"):
            print(f"bodymap: {name}: no path fidelity: {e['path_fidelity_note']}",
                  file=sys.stderr)
    bad = [f"{name} {'fell' if e['fell'] else 'did not finish the clip'}"
           for name, e in cmp.summary["variants"].items()
           if e["fell"] or not e["finished_clip"]]
    if bad:
        print("bodymap: " + "; ".join(bad) + "; see compare.json", file=sys.stderr)
    return 1 if bad else 0


__all__ = ["compare_motion_command"]
