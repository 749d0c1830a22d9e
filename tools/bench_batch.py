"""Batch throughput: clips per second at 1 and 2 workers (local engine), the batch's
overhead per clip over a bare ``Retargeter.run`` loop, and Ray's beside it.

    python tools/bench_batch.py [--repeat 4] [--rounds 3] [--controller paper|qp]
                                [--world kinematic|pybullet] [--ray]

The clips are the 15 humanoid clips shipped with pybullet_data, ``--repeat`` times over
(copies under other names), onto the a1 with ``--allow-limit-targets``. Each round times,
in this process after a warm-up:

* bare: one ``Retargeter`` built, then ``run(clip, out=...)`` per clip (each run folder
  written, as a batch writes it);
* ``run_batch`` with 1 and 2 local workers (everything a batch does: finding the clips,
  the master's set-up and keys, the workers, the index), ``redo=True``;
* with ``--ray``: the same on a local Ray with 1 and 2 actors (Ray started before the
  round; its start is reported apart).

It prints the medians over the rounds: seconds, clips/s, the speed-up from 1 to 2 workers,
and the overhead per clip, ``(T_batch - T_bare) / clips``, also as a share of the bare
per-clip time.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
sys.path.insert(0, str(SRC))

from bodymap.batch import BatchSpec, run_batch
from bodymap.retarget.motion import shipped_clips
from bodymap.run.options import ControllerOptions, RunOptions, WorldOptions


def _clips(folder: Path, repeat: int) -> list[Path]:
    src = sorted(p for n, p in shipped_clips().items() if n.startswith("humanoid3d_"))
    out = []
    for k in range(repeat):
        for p in src:
            q = folder / f"{p.stem}-{k}.txt"
            shutil.copyfile(p, q)
            out.append(q)
    return out


def _bare(spec: BatchSpec, clips: list[Path], out: Path) -> float:
    t0 = time.perf_counter()
    R = spec.retargeter()
    for c in clips:
        try:
            R.run(c, out=out / c.stem, figures=False)
        except Exception as e:  # noqa: BLE001 - as the batch: a bad clip is skipped
            print(f"bare: {c.name}: {e}", file=sys.stderr)
    return time.perf_counter() - t0


def _batch(spec: BatchSpec, clips: list[Path], out: Path, workers: int, engine: str) -> float:
    t0 = time.perf_counter()
    res = run_batch(clips, spec, out, workers=workers, engine=engine, redo=True)
    wall = time.perf_counter() - t0
    if res.failed:
        print(f"{engine} x{workers}: {len(res.failed)} failed: {res.failed[0]['error']}",
              file=sys.stderr)
    return wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=4, help="copies of the 15 clips (default 4)")
    ap.add_argument("--rounds", type=int, default=3, help="rounds, medians reported (default 3)")
    ap.add_argument("--controller", choices=("paper", "qp"), default="paper")
    ap.add_argument("--world", choices=("kinematic", "pybullet"), default="kinematic")
    ap.add_argument("--ray", action="store_true", help="also the Ray engine (local Ray)")
    a = ap.parse_args()
    opt = RunOptions(world=WorldOptions(a.world), controller=ControllerOptions(a.controller),
                     allow_limit_targets=True)
    spec = BatchSpec("a1", options=opt)
    tmp = Path(tempfile.mkdtemp(prefix="bench-batch-"))
    try:
        clips = _clips(tmp, a.repeat)
        n = len(clips)
        _bare(spec, clips[:2], tmp / "warm")  # imports, numba caches, URDF parse
        ray_start = None
        if a.ray:
            import ray

            t0 = time.perf_counter()
            ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
            ray_start = time.perf_counter() - t0
        cases = [("bare", None, 1), ("local", "local", 1), ("local", "local", 2)]
        if a.ray:
            cases += [("ray", "ray", 1), ("ray", "ray", 2)]
        times: dict[tuple[str, int], list[float]] = {(c, w): [] for c, _, w in cases}
        for r in range(a.rounds):
            for case, engine, w in cases:
                out = tmp / f"out-{case}-{w}"
                shutil.rmtree(out, ignore_errors=True)
                t = _bare(spec, clips, out) if engine is None else _batch(spec, clips, out, w,
                                                                            engine)
                times[(case, w)].append(t)
                print(f"round {r + 1}: {case} x{w}: {t:.2f} s", file=sys.stderr)
        med = {k: statistics.median(v) for k, v in times.items()}
        bare = med[("bare", 1)]
        print(f"{n} clips ({a.world}, {a.controller}) onto the a1, medians of {a.rounds} rounds")
        print(f"{'case':10s} {'workers':>7s} {'wall s':>8s} {'clips/s':>8s} "
              f"{'overhead/clip ms':>17s} {'of bare clip':>12s}")
        for (case, w), t in med.items():
            over = (t - bare) / n
            share = over / (bare / n)
            extra = "" if case == "bare" else f"{over * 1e3:17.1f} {share:12.1%}"
            print(f"{case:10s} {w:7d} {t:8.2f} {n / t:8.2f} {extra}")
        print(f"speed-up 1 -> 2 workers (local): {med[('local', 1)] / med[('local', 2)]:.2f}x")
        if a.ray:
            print(f"speed-up 1 -> 2 workers (ray): {med[('ray', 1)] / med[('ray', 2)]:.2f}x; "
                  f"Ray's own start {ray_start:.1f} s (not in the times above)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
