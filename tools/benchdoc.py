"""Regenerate the measured sections of ``docs/benchmarks.md`` from the benchmarks in ``tools/``.

Each benchmark runs as its own process; its printed report replaces the section between
``<!-- bench:NAME -->`` and ``<!-- /bench:NAME -->`` (the prose around the sections is
written by hand), headed by the command, the date, the commit and the machine. The file is
rewritten atomically, once, after every benchmark has finished.

Run: ``python tools/benchdoc.py [NAME ...]`` (default: every benchmark below; the whole set
takes several minutes on a 2-core machine).
"""

from __future__ import annotations

import datetime
import os
import platform
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "benchmarks.md"

BENCHMARKS: dict[str, list[str]] = {
    "control-step": ["tools/bench_control_step.py", "--steps", "2000"],
    "qp-solvers": ["tools/bench_qp_solvers.py"],
    "retarget": ["tools/bench_retarget.py", "--repeat", "9"],
    "effects": ["tools/bench_effects.py", "--repeat", "5"],
}


def _commit() -> str:
    done = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                          text=True, check=False)
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           capture_output=True, text=True, check=False).stdout.strip()
    return (done.stdout.strip() or "unknown") + (" (with uncommitted changes)" if dirty else "")


def _machine() -> str:
    return (f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"{platform.system()} {platform.release()}")


def run(name: str) -> str:
    """Run one benchmark; its section of the document (markdown)."""
    cmd = BENCHMARKS[name]
    print(f"benchdoc: running {' '.join(cmd)}", file=sys.stderr)
    done = subprocess.run([sys.executable, *cmd], cwd=ROOT, capture_output=True, text=True,
                          check=False)
    if done.returncode != 0:
        raise SystemExit(f"benchdoc: {' '.join(cmd)} failed (exit {done.returncode}):\n"
                         f"{done.stderr[-2000:]}")
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return (f"`python {' '.join(cmd)}` — {when}, commit {_commit()}, {_machine()}\n\n"
            f"```text\n{done.stdout.rstrip()}\n```\n")


def replace_section(text: str, name: str, body: str) -> str:
    """``text`` with the section ``name`` replaced by ``body`` (appended if absent)."""
    begin, end = f"<!-- bench:{name} -->", f"<!-- /bench:{name} -->"
    block = f"{begin}\n{body}{end}"
    pattern = re.compile(re.escape(begin) + r".*?" + re.escape(end), re.DOTALL)
    if pattern.search(text):
        return pattern.sub(lambda _: block, text, count=1)
    return text.rstrip("\n") + f"\n\n{block}\n"


def main(argv: list[str]) -> int:
    names = argv or list(BENCHMARKS)
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        raise SystemExit(f"benchdoc: unknown benchmark {unknown[0]!r}; expected one of "
                         f"{', '.join(BENCHMARKS)}")
    sections = {n: run(n) for n in names}
    text = DOC.read_text() if DOC.exists() else "# Benchmarks\n"
    for n, body in sections.items():
        text = replace_section(text, n, body)
    fd, tmp = tempfile.mkstemp(dir=DOC.parent, prefix=".benchmarks-", suffix=".md")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, DOC)
    print(f"benchdoc: {DOC.relative_to(ROOT)} updated ({', '.join(names)})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
