"""bodymap batch: the 15 clips shipped with pybullet_data plus a malformed one onto the a1
(15 done, 1 failed row, exit 1), resume after a kill, fault isolation (a crashing and a
hanging clip), the index's figures as a single run computes them, local against Ray."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from bodymap.batch import BatchSpec, read_index, run_batch
from bodymap.batch.index import index_text
from bodymap.batch.inputs import find_clips, run_names
from bodymap.batch.worker import RECORD, ClipTask, Worker, columns, summary_row
from bodymap.cli import main
from bodymap.errors import ConfigError
from bodymap.retarget import Retargeter
from bodymap.retarget.motion import shipped_clips
from bodymap.run.options import RunOptions

SRC = Path(__file__).resolve().parents[1] / "src"
CLIPS = sorted(p for n, p in shipped_clips().items() if n.startswith("humanoid3d_"))
#: The batch of the tests: kinematic world, the paper controller (the fast path), 2 workers.
ARGS = ["--robot", "a1", "--workers", "2", "--allow-limit-targets", "--quiet"]
SPEC = BatchSpec("a1", options=RunOptions(allow_limit_targets=True))


def _figures(rows):
    """The rows without their wall times (the rest must be equal to the bit)."""
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


@pytest.fixture(scope="module")
def motions(tmp_path_factory):
    d = tmp_path_factory.mktemp("clips")
    bad = d / "humanoid3d_broken.txt"
    bad.write_text('{"Loop": "wrap", "Frames": [[0.03, 0, 0.9\n')  # cut off mid-frame
    return [str(c) for c in CLIPS] + [str(bad)]


@pytest.fixture(scope="module")
def full_batch(motions, tmp_path_factory):
    """The whole batch through the command line, once."""
    out = tmp_path_factory.mktemp("batch") / "a1"
    code = main(["batch", *motions, "--out", str(out), *ARGS])
    return code, out


def test_there_are_15_shipped_humanoid_clips():
    assert len(CLIPS) == 15


@pytest.mark.slow
def test_full_batch_15_done_1_failed_exit_1(full_batch, motions):
    code, out = full_batch
    assert code == 1
    rows = read_index(out / "index.csv")
    assert [r["clip"] for r in rows] == motions  # the clips' order, whatever order they ran in
    assert [r["status"] for r in rows] == ["done"] * 15 + ["failed"]
    bad = rows[-1]
    assert "humanoid3d_broken.txt" in bad["error"] and "\n" not in bad["error"]
    assert bad["frames"] == "" and not (out / bad["run"]).exists()
    for r in rows[:15]:
        record = json.loads((out / r["run"] / RECORD).read_text())
        assert record["clip"] == r["clip"]
        assert int(r["frames"]) > 1 and r["fell"] == "false"
        assert float(r["tracking.rms_error_rad"]) > 0


@pytest.mark.slow
def test_index_figures_are_the_single_run_figures(full_batch):
    """Each row as a bare Retargeter.run of its clip computes it, to the bit."""
    _, out = full_batch
    rows = {r["run"]: r for r in read_index(out / "index.csv")}
    R = Retargeter("a1", options=SPEC.options)
    for clip in (CLIPS[0], CLIPS[-1]):  # backflip, walk
        s = R.run(clip).summary
        row = rows[clip.stem]
        assert row["frames"] == str(s["retarget"]["clip_frames"])
        assert row["steps"] == str(s["steps"])
        for k in ("rms_error_rad", "max_error_rad", "final"):
            assert float(row[f"tracking.{k}"]) == s["retarget"]["tracking"][k]
        assert float(row["metrics.relative_state.max"]) == s["metrics"]["relative_state"]["max"]
        assert float(row["balance.max_tilt_deg"]) == s["retarget"]["balance"]["max_tilt_deg"]
        q = s["retarget"]["quality"]
        assert float(row["quality.jitter.joints_rad"]) == q["jitter"]["joints_rad"]
        assert float(row["quality.skating.median_mps"]) == q["skating"]["median_mps"]
        # and the folder holds the run: its joints are the bare run's
        trace = np.load(out / clip.stem / "trace.npz")
        assert np.array_equal(trace["imitator_state"], R.run(clip).joints)


@pytest.mark.slow
def test_parquet_index_holds_the_csv_rows(full_batch):
    pq = pytest.importorskip("pyarrow.parquet")
    _, out = full_batch
    table = pq.read_table(out / "index.parquet").to_pylist()
    rows = read_index(out / "index.csv")
    assert [r["run"] for r in table] == [r["run"] for r in rows]
    assert list(table[0]) == list(rows[0])
    walk = next(r for r in table if r["run"] == "humanoid3d_walk")
    assert walk["tracking.rms_error_rad"] == float(
        next(r for r in rows if r["run"] == "humanoid3d_walk")["tracking.rms_error_rad"])
    assert walk["fell"] is False and isinstance(walk["frames"], int)


def _complete(out: Path) -> dict[str, int]:
    """Run folder -> its record's modification time, for the folders written whole."""
    return {p.parent.name: p.stat().st_mtime_ns for p in out.glob(f"*/{RECORD}")
            if not p.parent.name.startswith(".")}  # not a staging folder


@pytest.mark.slow
def test_killed_half_way_then_rerun_gives_the_same_index(full_batch, motions, tmp_path):
    _, ref = full_batch
    out = tmp_path / "a1"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(SRC), os.environ.get(
        "PYTHONPATH", "")])}
    args = [a if a != "2" else "1" for a in ARGS]  # one worker: a longer window to kill in
    proc = subprocess.Popen([sys.executable, "-m", "bodymap", "batch", *motions, "--out",
                             str(out), *args], env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while len(_complete(out)) < 3 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    before = _complete(out)
    assert 3 <= len(before) < 15, "the batch was not stopped half-way"
    res = run_batch(motions, SPEC, out, workers=2)
    assert res.skipped == len(before)
    after = _complete(out)
    assert all(after[k] == t for k, t in before.items())  # finished clips were not redone
    assert len(after) == 15
    assert not list(out.glob(".*.partial-*"))  # the killed run's staging folder removed
    assert _figures(read_index(out / "index.csv")) == _figures(read_index(ref / "index.csv"))


@pytest.mark.slow
def test_ray_engine_gives_the_same_index_figures(full_batch, motions, tmp_path):
    pytest.importorskip("ray")
    _, ref = full_batch
    out = tmp_path / "ray"
    code = main(["batch", *motions, "--out", str(out), *ARGS, "--engine", "ray"])
    assert code == 1
    assert _figures(read_index(out / "index.csv")) == _figures(read_index(ref / "index.csv"))


def test_a_changed_option_or_clip_is_redone_an_unchanged_one_skipped(tmp_path):
    clip = tmp_path / "walk.txt"
    clip.write_bytes(CLIPS[-1].read_bytes())
    first = run_batch([clip], SPEC, tmp_path / "o", workers=1)
    assert first.skipped == 0 and first.rows[0]["status"] == "done"
    again = run_batch([clip], SPEC, tmp_path / "o", workers=1)
    assert again.skipped == 1 and again.rows == first.rows
    # another export format changes the folder: redone, and the export is there
    spec = BatchSpec("a1", options=SPEC.options, formats=("npz",))
    other = run_batch([clip], spec, tmp_path / "o", workers=1)
    assert other.skipped == 0 and (tmp_path / "o" / "walk" / "robot_motion.npz").is_file()
    # another clip file at the same path: redone
    clip.write_bytes(CLIPS[0].read_bytes())
    third = run_batch([clip], spec, tmp_path / "o", workers=1)
    assert third.skipped == 0 and third.rows[0]["frames"] != first.rows[0]["frames"]
    assert run_batch([clip], spec, tmp_path / "o", workers=1).skipped == 1
    t_before = _complete(tmp_path / "o")["walk"]
    # --redo runs it again all the same
    assert main(["batch", str(clip), "--out", str(tmp_path / "o"), *ARGS, "--format", "npz",
                 "--redo"]) == 0
    assert _complete(tmp_path / "o")["walk"] != t_before
    # a folder whose record was removed is not complete
    (tmp_path / "o" / "walk" / RECORD).unlink()
    assert run_batch([clip], spec, tmp_path / "o", workers=1).skipped == 0


def test_a_crashing_and_a_hanging_clip_are_failed_rows_and_workers_replaced(tmp_path,
                                                                          monkeypatch):
    """Forked workers inherit the patched worker: one clip kills its process, one hangs."""
    real = Worker._run

    def run(self, task, t0):
        if task.run == "crash":
            os._exit(3)
        if task.run == "hang":
            time.sleep(600)
        return real(self, task, t0)

    monkeypatch.setattr(Worker, "_run", run)
    clips = []
    for name in ("crash", "hang", "walk", "jump"):
        clips.append(tmp_path / f"{name}.txt")
        clips[-1].write_bytes(shipped_clips()[f"humanoid3d_{'jump' if name == 'jump' else 'walk'}"
                                              ".txt"].read_bytes())
    t0 = time.monotonic()
    res = run_batch(clips, SPEC, tmp_path / "o", workers=2, timeout=3.0)
    assert time.monotonic() - t0 < 60
    by = {r["run"]: r for r in res.rows}
    assert "worker process died (exit status 3)" in by["crash"]["error"]
    assert "timed out after 3 s" in by["hang"]["error"]
    assert by["hang"]["wall_s"] >= 3.0
    assert by["walk"]["status"] == by["jump"]["status"] == "done"
    assert res.replaced == 2 and len(res.failed) == 2


def test_clips_from_files_folders_and_globs(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "sub").mkdir()
    for p in ("a/x.txt", "a/sub/y.bvh", "a/notes.md", "a/sub/x.txt", "a/.hidden.txt"):
        (tmp_path / p).write_text("")
    found = find_clips([tmp_path / "a", str(tmp_path / "a" / "*.txt"), "humanoid3d_walk.txt"])
    rel = [p.relative_to(tmp_path).as_posix() if tmp_path in p.parents else p.name
           for p in found]
    assert rel == ["a/sub/x.txt", "a/sub/y.bvh", "a/x.txt", "humanoid3d_walk.txt"]
    assert run_names(found) == ["x.txt", "y", "x.txt-2", "humanoid3d_walk"]
    with pytest.raises(ConfigError, match=r"pattern .*\*\.npz' matches no file"):
        find_clips([str(tmp_path / "*.npz")])
    (tmp_path / "empty").mkdir()
    with pytest.raises(ConfigError, match="holds no motion file"):
        find_clips([tmp_path / "empty"])
    with pytest.raises(Exception, match="humanoid3d_walk.txt"):  # lists the shipped clips
        find_clips(["no_such_clip.txt"])


def test_index_takes_every_numeric_figure_of_the_quality_section():
    task = ClipTask(0, "c.txt", "/x/c", "c", "k")
    s = {"steps": 9, "metrics": {"relative_state": {"final": 0.5, "max": float("nan")}},
         "retarget": {"clip_frames": 8, "finished_clip": True,
                      "tracking": {"metric": "text", "rms_error_rad": 0.25},
                      "balance": {"fell": False, "max_tilt_deg": 3.0},
                      "quality": {"foot_skate_m": 0.01, "note": "words",
                                  "contacts": {"match": 0.9, "names": ["LK"]}}},
         "quality": {"self_collisions": 2}}
    row = summary_row(task, s, 1.5)
    assert row["fell"] is False and row["frames"] == 8 and row["steps"] == 9
    assert row["metrics.relative_state.max"] is None  # not finite: not measured
    assert row["quality.foot_skate_m"] == 0.01 and row["quality.contacts.match"] == 0.9
    assert row["quality.self_collisions"] == 2
    assert not any(k in row for k in ("quality.note", "quality.contacts.names",
                                      "tracking.metric", "balance.fell"))
    cols = columns([row, {**row, "quality.extra": 1}])
    assert cols[:9] == ["clip", "run", "status", "error", "frames", "steps", "wall_s",
                        "finished_clip", "fell"]
    assert cols[-1] == "quality.extra"
    text = index_text([row])
    assert "0.01" in text.splitlines()[1] and ",true," in text


def test_bad_batch_options_are_refused_before_anything_runs(tmp_path, capsys, monkeypatch):
    out = tmp_path / "o"
    assert main(["batch", "humanoid3d_walk.txt", "--robot", "a1", "--out", str(out),
                 "--address", "auto"]) == 2
    assert "--address 'auto' applies to --engine ray only" in capsys.readouterr().err
    assert main(["batch", "humanoid3d_walk.txt", "--robot", "aibo", "--out", str(out)]) == 2
    assert "aibo" in capsys.readouterr().err
    assert not out.exists()
    monkeypatch.setitem(sys.modules, "ray", None)  # as if Ray were not installed
    assert main(["batch", "humanoid3d_walk.txt", "--robot", "a1", "--out", str(out),
                 "--engine", "ray"]) == 2
    assert 'pip install "bodymap[ray]"' in capsys.readouterr().err
    with pytest.raises(ConfigError, match="--timeout"):
        run_batch(["humanoid3d_walk.txt"], SPEC, out, timeout=0)
