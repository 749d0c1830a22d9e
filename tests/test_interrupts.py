"""SIGINT at several moments of a running ``run``, ``compare`` and ``retarget`` (PyBullet): the
command says so in one line and exits 130; the previous run folder is exactly as it was (or,
with none, there is none) and no staging folder is left behind."""

from __future__ import annotations

import os
import shutil
import signal
import time

import pytest
from test_outputs import WALK, cli, hashes, popen, staging_left

#: Commands that run for a few seconds and then write their folder (figures included).
COMMANDS = {
    "run": ("run", "fig4-identity", "--world", "pybullet", "--tol", "1e-300",
            "--max-steps", "400"),
    "compare": ("compare", "fig6-impersistence"),
    "retarget": ("retarget", WALK, "--robot", "a1", "--world", "pybullet"),
}


@pytest.fixture(scope="module")
def previous(tmp_path_factory):
    """A finished run folder with a file of the user's in it."""
    out = tmp_path_factory.mktemp("previous") / "out"
    r = cli("run", "fig4-identity", "--out", out)
    assert r.returncode == 0, r.stderr
    (out / "notes.txt").write_text("mine")
    return out


def _interrupt_while_writing(proc, parent, timeout=120.0) -> bool:
    """Send SIGINT as soon as the staging folder appears in ``parent``; True if it did."""
    t_end = time.monotonic() + timeout
    while proc.poll() is None and time.monotonic() < t_end:
        if any(".partial-" in p.name for p in parent.iterdir()):
            proc.send_signal(signal.SIGINT)
            return True
        time.sleep(0.002)
    return False


@pytest.mark.parametrize("command", list(COMMANDS))
@pytest.mark.parametrize("moment, over_previous", [(0.5, False), (1.5, True), ("write", True)])
def test_interrupt_leaves_the_previous_folder(tmp_path, previous, command, moment,
                                              over_previous):
    out = tmp_path / "out"
    if over_previous:
        shutil.copytree(previous, out)
        before = hashes(out)
    proc = popen(*COMMANDS[command], "--out", out)
    try:
        if moment == "write":
            assert _interrupt_while_writing(proc, tmp_path), "the run never started writing"
        else:
            time.sleep(moment)
            assert proc.poll() is None, "the run ended before the interrupt"
            proc.send_signal(signal.SIGINT)
        out_text, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    # 130, or ended by SIGINT itself (CPython does so at exit when the KeyboardInterrupt went
    # through code it ran nested, e.g. during an import); a shell reports both as 130
    assert proc.returncode in (130, -signal.SIGINT), (out_text, stderr)
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines()[-1] == "bodymap: interrupted"
    if over_previous:
        assert hashes(out) == before
    else:
        assert not out.exists()
    assert staging_left(tmp_path) == []


# --------------------------------------------------------------------------- the edges, exactly
def _interrupting(fn):
    """``fn`` that sends this process SIGINT before doing its work (for ``mkdtemp``: only
    when it makes the staging folder)."""
    def wrapped(*args, **kw):
        if ".partial-" in kw.get("prefix", ".partial-"):
            os.kill(os.getpid(), signal.SIGINT)
        return fn(*args, **kw)
    return wrapped


@pytest.mark.parametrize("where", ["mkdtemp", "_listing", "_exchange", "rmtree"])
def test_interrupt_at_each_step_of_the_write(tmp_path, monkeypatch, where):
    """SIGINT while the staging folder is made, when the manifest is listed (held: honoured
    before anything moves), while the folders are swapped and while the old one is removed
    (held: the new folder is complete, then the interrupt comes)."""
    from bodymap import fileio

    out = tmp_path / "out"
    out.mkdir()
    (out / "a.txt").write_text("old")
    with fileio.run_folder(out) as tmp:  # a previous run: a.txt is the run's
        (tmp / "a.txt").write_text("old")
    before = hashes(out)
    target = {"mkdtemp": fileio.tempfile, "rmtree": fileio.shutil}.get(where, fileio)
    monkeypatch.setattr(target, where, _interrupting(getattr(target, where)))
    with pytest.raises(KeyboardInterrupt), fileio.run_folder(out) as tmp:
        (tmp / "b.txt").write_text("new")
    monkeypatch.undo()
    if where in ("_exchange", "rmtree"):  # past the commit point: the new run, whole
        assert set(hashes(out)) == {"b.txt", "manifest.json"}
    else:
        assert hashes(out) == before
    assert staging_left(tmp_path) == []
