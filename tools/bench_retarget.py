"""Benchmark retargeting a DeepMimic clip onto the a1 (the numbers of the retargeting issue).

Two measurements, medians over ``--repeat`` runs (garbage collection off during a run):

1. **Kinematic world**, QP controller with balance (free-standing a1, the QP moves its
   free-flyer base), everything included: reading the clip, perception (rigid-FK inversion),
   loading the robot and the controller, the imitation loop until the clip's last frame is
   reached and the final pose settled. Reported as clip frames per second, end to end
   ("cold": the robot, map and controller built in every run, from files the process has
   parsed before: URDF and map files are parsed once per file version) and with them built
   once ("warm", as when one robot retargets many clips), with the time of each stage. The
   first run in a new process takes about 0.55 s against 20 ms for a second one (numba's
   start and loading the cached step kernels 0.3 s, first calls, lazy imports, file
   parsing; the very first run after an install also compiles the kernels, 10-15 s, once).
   For reference, GMR
   (general motion retargeting) reports 35-70 fps for its own task-space problem.
2. **PyBullet physics**, the a1 standing free, QP with balance (and the paper controller for
   comparison): per control step, the time of the physics substeps (the world's loop of
   ``pybullet.stepSimulation`` calls, timed as a whole inside ``PyBulletWorld.apply``)
   against the rest of the loop (controller, subgoals, the rig's motor and state calls,
   recording): the framework's overhead in percent of PyBullet's stepping.

Run: ``python tools/bench_retarget.py [--clip humanoid3d_walk.txt] [--repeat 15]``.
"""

from __future__ import annotations

import argparse
import gc
import statistics
import time
from pathlib import Path

import pybullet_data

import bodymap.retarget.runner as rt
from bodymap.balance.options import BalanceOptions
from bodymap.retarget import (
    Retargeter,
    marker_map_for,
    read_motion,
    retarget,
    run_prepared,
    see_clip,
)
from bodymap.run.options import RunOptions, WorldOptions


def _median(xs: list[float]) -> float:
    return statistics.median(xs)


def _timed(fn):  # type: ignore[no-untyped-def]
    gc.collect()
    gc.disable()
    try:
        t0 = time.perf_counter()
        out = fn()
        return out, time.perf_counter() - t0
    finally:
        gc.enable()


def kinematic(clip: Path, repeat: int, controller: str = "qp") -> dict[str, float]:
    balance = BalanceOptions(enabled=True) if controller == "qp" else BalanceOptions()
    opt = RunOptions(WorldOptions(free_base=True), controller, balance)
    warm_rt = Retargeter("a1", options=opt)
    warm_rt.run(clip)  # warm-up (imports, caches)
    cold, warm, read, seen, setup, loop, steps = [], [], [], [], [], [], []
    for _ in range(repeat):
        r, t = _timed(lambda: retarget(clip, "a1", options=opt))
        cold.append(t)
        r, t = _timed(lambda: warm_rt.run(clip))
        warm.append(t)
        steps.append(r.summary["steps"])
        loop.append(r.summary["retarget"]["timing"]["loop_s"])
        c, t = _timed(lambda: read_motion(clip))
        read.append(t)
        body = warm_rt.demonstrator
        _, t = _timed(lambda c=c, body=body: see_clip(c, body, marker_map_for(c, body)))
        seen.append(t)
        _, t = _timed(lambda dt=r.summary["dt"]: Retargeter("a1", options=opt).controller(dt))
        setup.append(t)
    frames = read_motion(clip).frames
    return {"frames": frames, "steps": _median(steps), "cold_s": _median(cold),
            "warm_s": _median(warm), "read_s": _median(read), "perceive_s": _median(seen),
            "setup_s": _median(setup), "loop_s": _median(loop),
            "fps_cold": frames / _median(cold), "fps_warm": frames / _median(warm)}


class _PhysicsClock:
    """Reads the time the run's PyBullet world spent stepping physics during the control loop
    (``PyBulletWorld.physics_time``: the substep loop of each ``apply``, timed as a whole;
    the rig's set-down before the loop is left out). Keeps the world each run builds
    (``bodymap.retarget.runner._world``) to read it after the run."""

    def __init__(self) -> None:
        self.real = rt._world
        self.worlds: list = []

    @property
    def total(self) -> float:
        return sum(rig.world.physics_time for rig in self.worlds)

    def _world(self, job, dt):  # type: ignore[no-untyped-def]
        world = self.real(job, dt)
        self.worlds.append(world)
        return world

    def __enter__(self):  # type: ignore[no-untyped-def]
        rt._world = self._world
        return self

    def __exit__(self, *exc: object) -> None:
        rt._world = self.real


def physics(clip: Path, repeat: int, controller: str) -> dict[str, float]:
    balance = BalanceOptions(enabled=True) if controller == "qp" else BalanceOptions()
    opt = RunOptions(WorldOptions("pybullet", free_base=True), controller, balance)
    rt_ = Retargeter("a1", options=opt)
    job = rt_.prepare(clip)
    ctrl = rt_.controller(job.seen.demonstration.dt)
    run_prepared(job, controller=ctrl)  # warm-up
    rows: list[dict[str, float]] = []
    for _ in range(repeat):
        with _PhysicsClock() as clock:
            r, _ = _timed(lambda: run_prepared(job, controller=ctrl))
        s = r.summary["retarget"]
        tm = s["timing"]
        n = tm["steps"]
        bal = s["balance"]
        rows.append({
            "physics": clock.total / n,
            "rig": (tm["world_s"] - clock.total) / n,
            "controller": tm["controller_s"] / n,
            "rest": (tm["loop_s"] - tm["world_s"] - tm["controller_s"]) / n,
            "framework": (tm["loop_s"] - clock.total) / n,
            "overhead": 100.0 * (tm["loop_s"] - clock.total) / clock.total,
            "tilt": bal["max_tilt_deg"],
            "margin": bal.get("com_margin_m", {}).get("min") or float("nan"),
            "viol": s["joint_limits"]["violations"],
        })
    med = {k: _median([row[k] for row in rows]) for k in rows[0]}
    med["tilt"] = max(row["tilt"] for row in rows)
    med["margin"] = min(row["margin"] for row in rows)
    med["viol"] = max(row["viol"] for row in rows)
    return med


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clip", default="humanoid3d_walk.txt",
                    help="a clip in pybullet_data/data/motions, or a path")
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args()
    clip = Path(args.clip)
    if not clip.is_file():
        clip = Path(pybullet_data.getDataPath()) / "data" / "motions" / args.clip
    k = kinematic(clip, args.repeat)
    print(f"clip {clip.name}: {k['frames']} frames, {k['steps']:.0f} control steps "
          f"(median of {args.repeat} runs)\n")
    for c in ("qp", "paper"):
        k = k if c == "qp" else kinematic(clip, args.repeat, c)
        what = "QP + balance" if c == "qp" else "paper controller (for comparison)"
        print(f"kinematic world, a1, {what}, reading and perception included")
        print(f"  end to end, robot/map/controller each run {1e3 * k['cold_s']:7.2f} ms  "
              f"{k['fps_cold']:8.0f} frames/s")
        print(f"  end to end, robot/map/controller once    {1e3 * k['warm_s']:8.2f} ms  "
              f"{k['fps_warm']:8.0f} frames/s")
        print(f"    read clip {1e3 * k['read_s']:.2f} ms, perceive {1e3 * k['perceive_s']:.2f} "
              f"ms, robot+map+controller set-up {1e3 * k['setup_s']:.2f} ms, loop "
              f"{1e3 * k['loop_s']:.2f} ms ({1e6 * k['loop_s'] / k['steps']:.0f} us/step, "
              f"{k['steps']:.0f} steps)")
    print("  (target: >= 5000 frames/s; GMR reports 35-70 fps for its task-space problem)\n")
    print("PyBullet, a1 standing free, per control step "
          f"({k['frames']} frames + settle; physics 240 Hz, 8 substeps per 1/30 s step)")
    print(f"  {'controller':10s} {'physics':>8s} {'framework':>10s} {'overhead':>9s}   "
          f"{'(controller':>11s} {'rig calls':>9s} {'session)':>9s}   {'max tilt':>8s} "
          f"{'min CoM margin':>14s} {'limit viol.':>11s}")
    for c in ("qp", "paper"):
        p = physics(clip, max(3, args.repeat // 3), c)
        us = {key: 1e6 * p[key] for key in ("physics", "framework", "controller", "rig", "rest")}
        print(f"  {c:10s} {us['physics']:6.0f}us {us['framework']:8.0f}us {p['overhead']:8.1f}%   "
              f"{us['controller']:9.0f}us {us['rig']:7.0f}us {us['rest']:7.0f}us   "
              f"{p['tilt']:7.1f}d {1e3 * p['margin']:12.1f}mm {p['viol']:11.0f}")
    print("  (target: framework <= 10% on top of PyBullet's stepping)")


if __name__ == "__main__":
    main()
