"""``report.html`` of a folder of runs (``bodymap demo``, ``bodymap compare``): one page that
links each run's replay page and says in a line what each run gave."""

from __future__ import annotations

import html
import os
from pathlib import Path

from bodymap.fileio import write_text
from bodymap.view.folder import REPORT_FILE

__all__ = ["write_index"]


def write_index(folder: str | os.PathLike[str], title: str,
                entries: list[tuple[str, str, str]], note: str = "") -> Path:
    """Write ``folder/report.html``: a table of ``(name, run folder relative to folder, one
    line)`` rows, each name linked to that run's own ``report.html``; returns its path."""
    rows = "\n".join(
        f"<tr><td><a href='{html.escape(rel)}/{REPORT_FILE}'>{html.escape(name)}</a></td>"
        f"<td>{html.escape(line)}</td></tr>" for name, rel, line in entries)
    page = f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font:14px/1.4 system-ui,sans-serif;margin:14px;color:#222}}
table{{border-collapse:collapse}}td{{border-bottom:1px solid #eee;padding:3px 12px 3px 0}}
</style></head><body>
<h1 style="font-size:18px">{html.escape(title)}</h1>
<p>{html.escape(note)}</p>
<table>{rows}</table>
</body></html>
"""
    out = Path(folder) / REPORT_FILE
    write_text(out, page)
    return out
