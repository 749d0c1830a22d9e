"""What the commands write, through the installed ``bodymap`` command: run folders written as a
whole (a re-run replaces the previous run's files as a set, the user's files are left alone),
one-line errors naming the user's path and option (never a temporary one), ``export-urdf``
writing only regular files, strict JSON, and a run cut short exiting non-zero."""

from __future__ import annotations

import hashlib
import json
import math
import os
import stat
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pybullet_data
import pytest

import bodymap

SRC = Path(bodymap.__file__).resolve().parents[1]
WALK = Path(pybullet_data.getDataPath()) / "data" / "motions" / "humanoid3d_walk.txt"

#: A folder's entries that only a staged write makes (they must never be left behind).
STAGING = (".partial-", ".old-", ".bodymap-probe-")


def cli(*args: str | os.PathLike[str], cwd: str | os.PathLike[str] | None = None,
        timeout: float = 300) -> subprocess.CompletedProcess[str]:
    """Run the installed ``bodymap`` command (this tree's package first on the path)."""
    env = dict(os.environ, PYTHONPATH=str(SRC))
    return subprocess.run([sys.executable, "-m", "bodymap", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout, check=False)


def popen(*args: str | os.PathLike[str], cwd: str | os.PathLike[str] | None = None
          ) -> subprocess.Popen[str]:
    env = dict(os.environ, PYTHONPATH=str(SRC))
    return subprocess.Popen([sys.executable, "-m", "bodymap", *map(str, args)], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def hashes(folder: Path) -> dict[str, str]:
    """Every file below ``folder``: its relative path -> SHA-256 of its bytes."""
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def staging_left(parent: Path) -> list[str]:
    return [p.name for p in parent.iterdir() if any(s in p.name for s in STAGING)]


def one_error_line(r: subprocess.CompletedProcess[str], *named: str) -> str:
    """Assert a one-line error (exit 2, no traceback) naming each of ``named``; return it."""
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    for n in named:
        assert n in lines[0], (n, lines[0])
    return lines[0]


def strict_load(path: Path) -> object:
    """JSON as a strict parser reads it: ``NaN``, ``Infinity`` are errors."""
    def refuse(name: str) -> object:
        raise ValueError(f"{path.name}: {name} is not JSON")

    return json.loads(path.read_text(), parse_constant=refuse)


def manifest(folder: Path) -> set[str]:
    """The files ``folder``'s manifest lists (all the run wrote but the manifest itself)."""
    d = strict_load(folder / "manifest.json")
    assert d["format"] == "bodymap-run-folder/1"
    return set(d["files"])


@pytest.fixture
def unwritable(tmp_path) -> Iterator[Path]:
    """A folder nothing can be created in (for root too: /sys refuses new entries)."""
    if os.geteuid() == 0:
        probe = Path("/sys/bodymap-probe")
        try:
            probe.mkdir()
        except OSError:
            yield Path("/sys")
            return
        probe.rmdir()
        pytest.skip("no folder refuses root here")
    d = tmp_path / "locked"
    d.mkdir()
    d.chmod(0o555)
    yield d
    d.chmod(0o755)


# --------------------------------------------------------------------------- run folders
@pytest.mark.parametrize("command", [
    ("run", "fig4-identity"), ("compare", "fig4-identity"), ("demo",),
    ("retarget", WALK, "--robot", "quadruped")])
def test_empty_out_is_an_error(tmp_path, command):
    r = cli(*command, "--out", "", cwd=tmp_path)
    one_error_line(r, "--out ''")
    assert list(tmp_path.iterdir()) == []


def test_rerun_without_figures_leaves_no_old_figures(tmp_path):
    out = tmp_path / "walk"
    assert cli("retarget", WALK, "--robot", "quadruped", "--out", out).returncode == 0
    assert (out / "traces.png").is_file() and (out / "metrics.png").is_file()
    (out / "notes.txt").write_text("mine")
    r = cli("retarget", WALK, "--robot", "quadruped", "--out", out, "--no-figures")
    assert r.returncode == 0, r.stderr
    assert not (out / "traces.png").exists() and not (out / "metrics.png").exists()
    assert (out / "notes.txt").read_text() == "mine"
    files = {p.name for p in out.iterdir()}
    assert manifest(out) == files - {"notes.txt", "manifest.json"}
    assert files == {"correspondence.toml", "joints.csv", "manifest.json", "motion.json",
                     "notes.txt", "summary.json", "trace.npz"}
    assert staging_left(tmp_path) == []


def test_run_into_a_retarget_folder_replaces_its_files(tmp_path):
    out = tmp_path / "walk"
    assert cli("retarget", WALK, "--robot", "quadruped", "--out", out,
               "--no-figures").returncode == 0
    (out / "notes.txt").write_text("mine")
    (out / "mine").mkdir()
    (out / "mine" / "data.csv").write_text("1,2")
    before = hashes(out)
    r = cli("run", "fig4-identity", "--out", out)
    assert r.returncode == 0, r.stderr
    assert not (out / "joints.csv").exists() and not (out / "motion.json").exists()
    after = hashes(out)
    assert after["notes.txt"] == before["notes.txt"]
    assert after["mine/data.csv"] == before["mine/data.csv"]
    assert manifest(out) == set(after) - {"notes.txt", "mine/data.csv", "manifest.json"}
    assert strict_load(out / "summary.json")["scenario"] == "fig4-identity"
    assert staging_left(tmp_path) == []


def test_compare_over_a_run_folder_replaces_it_whole(tmp_path):
    out = tmp_path / "cmp"
    assert cli("run", "fig4-identity", "--out", out).returncode == 0
    inode = out.stat().st_ino
    r = cli("compare", "fig4-identity", "--out", out)
    assert r.returncode in (0, 1), r.stderr
    files = set(hashes(out))
    assert "trace.npz" not in files  # the run's files went with it
    assert {"summary.json", "compare.png", "reactive/trace.npz", "memory/trace.npz",
            "reactive/summary.json", "memory/metrics.png"} <= files
    assert manifest(out) == files - {"manifest.json"}
    assert out.stat().st_ino != inode  # only the run's files: swapped for the new folder whole
    assert staging_left(tmp_path) == []


def test_out_below_a_file_says_so(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    r = cli("run", "fig4-identity", "--out", tmp_path / "notes.txt" / "run")
    line = one_error_line(r, "--out", str(tmp_path / "notes.txt"), "is a file, not a folder")
    assert "File exists" not in line and "Not a directory" not in line
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_out_that_is_a_file_says_so(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    r = cli("retarget", WALK, "--robot", "quadruped", "--out", tmp_path / "notes.txt")
    one_error_line(r, "--out", str(tmp_path / "notes.txt"), "is a file, not a folder")
    assert (tmp_path / "notes.txt").read_text() == "mine"


@pytest.mark.parametrize("command", [("run", "fig4-identity"),
                                     ("retarget", WALK, "--robot", "quadruped")])
def test_unwritable_out_names_the_users_path(unwritable, command):
    out = unwritable / "bodymap-run"
    line = one_error_line(cli(*command, "--out", out), f"--out {str(out)!r}")
    assert ".partial" not in line and ".bodymap-probe" not in line
    assert not out.exists()


def test_unwritable_video_names_the_users_path(tmp_path, unwritable):
    video = unwritable / "run.gif"
    r = cli("run", "fig4-identity", "--world", "pybullet", "--out", tmp_path / "run",
            "--video", video)
    line = one_error_line(r, f"--video {str(video)!r}")
    assert ".run.gif." not in line and ".tmp" not in line
    assert not (tmp_path / "run").exists()  # refused before the run


# --------------------------------------------------------------------------- export-urdf
def _fifo(p: Path) -> None:
    os.mkfifo(p)


def _symlink(p: Path) -> None:
    (p.parent / "target.urdf").write_text("mine")
    p.symlink_to(p.parent / "target.urdf")


def _folder(p: Path) -> None:
    p.mkdir()


def _device(p: Path) -> None:
    try:  # a copy of /dev/null's node, made here (never touch /dev itself)
        os.mknod(p, stat.S_IFCHR | 0o666, os.makedev(1, 3))
    except (PermissionError, OSError):
        pytest.skip("cannot make a device node here")


@pytest.mark.parametrize("make, kind", [(_fifo, "a FIFO"), (_symlink, "a symbolic link"),
                                        (_folder, "a folder"), (_device, "a character device")])
def test_export_urdf_writes_only_regular_files(tmp_path, make, kind):
    path = tmp_path / "v.urdf"
    make(path)
    mode = os.lstat(path).st_mode
    line = one_error_line(cli("export-urdf", "v", "-o", path), "-o", str(path), kind)
    assert "regular file" in line
    assert os.lstat(path).st_mode == mode  # still what it was
    if kind == "a symbolic link":
        assert (tmp_path / "target.urdf").read_text() == "mine"


def test_export_urdf_replaces_a_regular_file(tmp_path):
    path = tmp_path / "v.urdf"
    path.write_text("old")
    r = cli("export-urdf", "v", "-o", path)
    assert r.returncode == 0, r.stderr
    assert path.read_text().startswith("<?xml") and stat.S_ISREG(os.lstat(path).st_mode)
    assert [p.name for p in tmp_path.iterdir()] == ["v.urdf"]


def test_export_urdf_into_a_missing_folder_names_it(tmp_path):
    path = tmp_path / "nowhere" / "v.urdf"
    line = one_error_line(cli("export-urdf", "v", "-o", path), "-o", str(path))
    assert ".v.urdf." not in line


# --------------------------------------------------------------------------- strict JSON
def test_strict_json_writes_null_and_says_why():
    from bodymap.fileio import strict_json

    text = strict_json({"a": {"b": [1.0, math.nan]}, "c": math.inf, "d": 2})
    d = json.loads(text, parse_constant=lambda name: pytest.fail(f"{name} in {text}"))
    assert d["a"]["b"] == [1.0, None] and d["c"] is None and d["d"] == 2
    assert set(d["null_values"]) == {"a.b[1]", "c"}
    assert "nan" in d["null_values"]["a.b[1]"] and "inf" in d["null_values"]["c"]


def test_one_frame_clip_reports_null_tracking_with_the_reason(tmp_path):
    clip = json.loads(WALK.read_text())
    clip["Frames"] = clip["Frames"][:1]
    path = tmp_path / "one.txt"
    path.write_text(json.dumps(clip))
    out = tmp_path / "run"
    r = cli("retarget", path, "--robot", "quadruped", "--out", out, "--no-figures")
    assert r.returncode == 0, r.stderr
    assert "Warning" not in r.stderr and "nan" not in r.stdout.lower()
    assert "tracking rms none" in r.stdout
    tr = strict_load(out / "summary.json")["retarget"]["tracking"]
    assert tr["rms_error_rad"] is None and tr["max_error_rad"] is None
    assert "one-frame clip" in tr["error_note"]
    strict_load(out / "motion.json")
    strict_load(out / "manifest.json")


def test_pybullet_retarget_writes_strict_json(tmp_path):
    out = tmp_path / "run"
    r = cli("retarget", WALK, "--robot", "a1", "--world", "pybullet", "--controller", "qp",
            "--out", out, "--no-figures", "--max-steps", "20")
    assert r.returncode == 1  # cut short: see below
    for p in out.glob("*.json"):
        strict_load(p)
    s = strict_load(out / "summary.json")
    assert s["retarget"]["balance"]["com_margin_m"]["min"] is not None


def test_retarget_cut_short_by_max_steps_exits_nonzero(tmp_path):
    out = tmp_path / "run"
    r = cli("retarget", WALK, "--robot", "quadruped", "--out", out, "--no-figures",
            "--max-steps", "10")
    assert r.returncode == 1
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "--max-steps 10" in lines[0] and "clip" in lines[0], r.stderr
    s = strict_load(out / "summary.json")
    assert s["steps"] == 10 and s["retarget"]["finished_clip"] is False


def test_out_dot_writes_into_the_current_folder_and_keeps_it(tmp_path):
    here = tmp_path / "here"
    here.mkdir()
    inode = here.stat().st_ino
    for mine in (False, False, True):  # into the empty folder, over the run, beside a file
        if mine:
            (here / "notes.txt").write_text("mine")
        r = cli("run", "fig4-identity", "--out", ".", cwd=here)
        assert r.returncode == 0, r.stderr
        assert here.stat().st_ino == inode  # the folder we are in is never swapped away
    assert (here / "notes.txt").read_text() == "mine"
    assert manifest(here) == set(hashes(here)) - {"notes.txt", "manifest.json"}
    assert staging_left(tmp_path) == [] and staging_left(here) == []


def test_an_interrupt_inside_a_file_write_comes_after_the_file():
    """A SIGINT that lands inside a writer (numpy's zip writer, once, left a ValueError in
    place of the interrupt) is held until the file is written whole, then raised."""
    import signal
    import tempfile

    import numpy as np

    from bodymap.fileio import write_with

    with tempfile.TemporaryDirectory() as d:
        target = Path(d) / "trace.npz"

        def writer(fh):
            os.kill(os.getpid(), signal.SIGINT)  # arrives before the first byte is written
            np.savez(fh, x=np.arange(10))

        with pytest.raises(KeyboardInterrupt):
            write_with(target, writer)
        with np.load(target) as f:
            assert f["x"].tolist() == list(range(10))
        assert [p.name for p in Path(d).iterdir()] == ["trace.npz"]  # no temporary left
