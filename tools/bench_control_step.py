"""Time one whole control step of bodymap's QP controller, per solver, against Pink and PlaCo.

The problem (the same for every controller): a free-standing robot tracks a joint posture
(every DOF mapped, gain 0.5 towards the target, which jumps to a new random pose within
+-0.3 rad of the start every 200 steps) under its URDF joint limits and velocity bounds
(``v_max * dt``, dt = 10 ms), in the kinematic world (each controller integrates its own
configuration). With balance: the stance feet stay where they are and the CoM stays over
the support polygon (2 cm margin). Timed: the whole step (kinematics update, building,
solving, integration):

* ours: ``QPController.command`` with each solver: ``daqp`` (fast path), ``daqp-kkt``
  (the generic layer's kept-alive daqp with its KKT check), ``osqp`` (kept alive) and every
  ``qpsolvers:<backend>`` installed;
* Pink (``pin-pink``): ``PostureTask`` + ``ConfigurationLimit`` + ``VelocityLimit``,
  ``solve_ik(..., solver="daqp")`` and ``Configuration.integrate_inplace`` (no CoM polygon in
  Pink: balance rows only for PlaCo and ours);
* PlaCo: ``KinematicsSolver`` with joint and velocity limits, a soft joints task, and with
  balance hard frame tasks on the feet and ``add_com_polygon_constraint``;
  ``robot.update_kinematics()`` + ``solver.solve(True)``.

With ``--zmp`` the balanced rows add ours with the dynamic balance model (ZMP and capture
point rows, joint accelerations bounded: ``BalanceOptions(model="zmp")``) beside the
quasi-static step. Robots: the a1 (``pybullet_data``, 12 joints), bodymap's humanoid (28),
the G1 (29, ``--robots g1``) and Talos (44, from
``example-robot-data``'s data, when installed). Peers and Talos are optional (``pip install
bodymap[bench]``; they live in a separate venv here, since PlaCo pins an older Pinocchio).

Also printed: for ours with daqp, where the step's time goes (Pinocchio kinematics, the
balance bookkeeping, building the QP, daqp's update + solve, the rest), and the accuracy of
each solver: the largest deviation of its step from quadprog's (or a cold daqp's) on
snapshots of the problem along the run.

Each row is the quietest of ``--rounds`` runs (lowest median; the machine is shared), the
first 100 steps left out. Run: ``python tools/bench_control_step.py [--steps 3000]
[--robots a1 humanoid talos] [--rounds 3]``.
"""

from __future__ import annotations

import argparse
import gc
import glob
import os
import sys
import tempfile
import time
import warnings
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from bodymap.balance.options import BalanceOptions
from bodymap.control.options import QPOptions
from bodymap.control.qp_controller import QPController
from bodymap.control.solvers import available_solvers, make_solver

DT = 0.01  # [s]
A1_STAND = np.array([0.0, 0.8, -1.5] * 4)


# ---------------------------------------------------------------------------- robots
def _talos_urdf() -> str | None:
    pattern = os.path.join(sys.prefix, "lib", "python*", "site-packages", "cmeel.prefix", "share",
                           "example-robot-data", "robots", "talos_data", "robots",
                           "talos_full_v2_box.urdf")
    found = glob.glob(pattern)
    return found[0] if found else None


def robot_case(name: str) -> dict[str, Any] | None:
    """URDF path, DOF names, start state and feet of one benchmark robot (None if absent)."""
    from bodymap.robot import Robot, pybullet_data_path

    if name == "a1":
        path = str(pybullet_data_path("a1/a1.urdf"))
        r = Robot.from_urdf(path, floating_base=True)
        return {"path": path, "dofs": r.dof_names, "start": A1_STAND.copy(), "robot": r,
                "model": None}
    if name == "humanoid":
        from bodymap.bodies import get_body
        from bodymap.sim.urdf_file import urdf_for

        b = get_body("humanoid")
        path = str(urdf_for(b))
        r = Robot.from_urdf(path, floating_base=True, dof_names=b.dof_names)
        return {"path": path, "dofs": b.dof_names, "start": b.rest_state(), "robot": r,
                "model": b}
    if name == "g1":
        from bodymap.robots import load_imitator

        im = load_imitator("g1")
        r = Robot.from_urdf(im.urdf, floating_base=True, feet=im.model.feet)
        return {"path": str(im.urdf), "dofs": r.dof_names, "start": im.standing.copy(),
                "robot": r, "model": im.model}
    if name == "talos":
        path = _talos_urdf()
        if path is None:
            return None
        r = Robot.from_urdf(path, floating_base=True)
        start = r.rest_state()
        # half-sitting-like knees so that the legs are not singular
        for side in ("left", "right"):
            for j, v in ((3, -0.4), (4, 0.8), (5, -0.4)):
                start[r.dof_index(f"leg_{side}_{j}_joint")] = v
        return {"path": path, "dofs": r.dof_names, "start": start, "robot": r, "model": None}
    raise SystemExit(f"unknown robot {name!r}; choose from a1, humanoid, g1, talos")


def targets(case: dict[str, Any], steps: int, seed: int = 0) -> np.ndarray:
    """(steps, m) posture targets: a new random pose every 200 steps."""
    r = case["robot"]
    rng = np.random.default_rng(seed)
    out = np.empty((steps, len(case["dofs"])))
    goal = case["start"]
    for k in range(steps):
        if k % 200 == 0:
            goal = np.clip(case["start"] + rng.uniform(-0.3, 0.3, len(goal)), r.lower, r.upper)
        out[k] = goal
    return out


# ---------------------------------------------------------------------------- ours
def make_ours(case: dict[str, Any], balance: bool, solver: str, model: str = "static"
              ) -> QPController:
    ctl = QPController(case["path"], case["dofs"],
                       QPOptions(gain=0.5, rate_limit=np.inf, solver=solver),
                       BalanceOptions(enabled=balance, lift_feet=False, model=model),
                       floating_base=True, absolute_model=case["model"])
    ctl.reset(case["dofs"], np.ones(len(case["dofs"])), dt=DT, start=case["start"])
    return ctl


def best_of(fn: Any, rounds: int) -> Any:
    """Run ``fn()`` (-> (times, ...)) ``rounds`` times; keep the run with the lowest median.

    The machine is shared: a round disturbed by another process shows up as a higher
    median, and the quietest round is the closest to what the code itself costs."""
    best = None
    for _ in range(rounds):
        out = fn()
        if out is None:
            return None
        t = out[0] if isinstance(out, tuple) else out
        if best is None or np.median(t[100:]) < np.median((best[0] if isinstance(best, tuple)
                                                          else best)[100:]):
            best = out
    return best


def run_ours(case: dict[str, Any], balance: bool, solver: str, goals: np.ndarray,
             model: str = "static") -> tuple[np.ndarray, dict[str, int]]:
    ctl = make_ours(case, balance, solver, model)
    s = case["start"].copy()
    zero = np.zeros(len(s))
    times = np.empty(len(goals))
    statuses: dict[str, int] = {}
    gc.disable()
    try:
        for k, g in enumerate(goals):
            t0 = time.perf_counter()
            s = ctl.command(s, g, zero)
            times[k] = time.perf_counter() - t0
            st = ctl.last.status
            statuses[st] = statuses.get(st, 0) + 1
    finally:
        gc.enable()
    return times, statuses


def breakdown(case: dict[str, Any], balance: bool, goals: np.ndarray) -> dict[str, float]:
    """Median [us] of each part of our daqp step, timed by wrapping the controller's parts."""
    from bodymap.control.layouts import Layout

    ctl = make_ours(case, balance, "daqp")
    parts: dict[str, list[float]] = {"kinematics": [], "balance bookkeeping": [],
                                     "targets + refill": [], "daqp update + solve": [],
                                     "whole step": []}
    feet = ctl.balance_step
    kin, wt, refill = ctl._kin.compute, Layout.write_targets, Layout.refill
    acc = {"t": 0.0}

    def timed(fn: Any, key: str) -> Any:
        def wrapper(*a: Any, **kw: Any) -> Any:
            t0 = time.perf_counter()
            out = fn(*a, **kw)
            parts[key].append(time.perf_counter() - t0)
            return out
        return wrapper

    def timed_acc(fn: Any) -> Any:
        def wrapper(*a: Any, **kw: Any) -> Any:
            t0 = time.perf_counter()
            out = fn(*a, **kw)
            acc["t"] += time.perf_counter() - t0
            return out
        return wrapper

    ctl._kin.compute = timed(kin, "kinematics")
    if feet is not None:
        feet.step = timed(feet.step, "balance bookkeeping")
    Layout.write_targets = timed_acc(wt)
    Layout.refill = timed_acc(refill)
    try:
        s = case["start"].copy()
        zero = np.zeros(len(s))
        for g in goals:
            acc["t"] = 0.0
            t0 = time.perf_counter()
            s = ctl.command(s, g, zero)
            parts["whole step"].append(time.perf_counter() - t0)
            parts["targets + refill"].append(acc["t"])
            parts["daqp update + solve"].append(ctl.info["qp_solve_time"])
    finally:
        Layout.write_targets = wt
        Layout.refill = refill
    out = {k: float(np.median(v)) * 1e6 for k, v in parts.items() if v}
    out["python, checks, integration, record"] = out["whole step"] - sum(
        v for k, v in out.items() if k != "whole step")
    return out


def accuracy(case: dict[str, Any], balance: bool, goals: np.ndarray, solvers: list[str],
             every: int = 25) -> dict[str, float]:
    """Largest |x - x_ref| over snapshots of our problem along a daqp run, per solver.

    The reference is daqp from a cold start (a fresh set-up, no warm active set): quadprog,
    which factors the equality rows, fails or stops short on the nearly dependent stance
    rows of straight legs (see tests/test_qp_controller.py), so it is one of the compared."""
    ref_name = "daqp-cold"
    ctl = make_ours(case, balance, "daqp")
    s = case["start"].copy()
    zero = np.zeros(len(s))
    worst = {name: 0.0 for name in solvers}
    failed: dict[str, int] = {}
    for k, g in enumerate(goals):
        s_next = ctl.command(s, g, zero)
        if k % every == 0:
            p = ctl.problem
            x_ref = _cold(p) if ref_name == "daqp-cold" else make_solver(ref_name).solve(p).x
            for name in solvers:
                if name == "daqp":
                    x = ctl.last.x
                else:
                    layer = "daqp" if name == "daqp-kkt" else name
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        sol = make_solver(layer).solve(p)
                    x = sol.x if sol.ok else np.full_like(x_ref, np.nan)
                d = float(np.max(np.abs(x - x_ref)))
                worst[name] = max(worst[name], d) if np.isfinite(d) else np.inf
                if not np.isfinite(d):
                    failed[name] = failed.get(name, 0) + 1
        s = s_next
    worst["(reference)"] = ref_name  # type: ignore[assignment]
    worst["(failed)"] = failed  # type: ignore[assignment]
    return worst


def _cold(p: Any) -> np.ndarray:
    import daqp

    N = p.n_var
    sense = np.zeros(N + p.m, dtype=np.intc)
    sense[N:][p.equality] = 5
    x, _, _, _ = daqp.solve(p.P, p.q, p.A, p.hi, p.lo, sense)
    return np.asarray(x)[: p.n]


# ---------------------------------------------------------------------------- peers
def _feet_polygon(case: dict[str, Any]) -> tuple[list[str], list[np.ndarray]]:
    """Our controller's feet (frame names) and stance polygon at the start (world xy)."""
    ctl = make_ours(case, True, "daqp")
    ctl.command(case["start"], case["start"], np.zeros(len(case["start"])))
    # PlaCo gets the same contacts: a point foot's contact point (its link frame, or the
    # parent link of the contact frame), a flat foot's link frame
    model = ctl._kin.model
    feet = []
    for f in ctl.balance_step.feet:
        frame = model.frames[f.hold_frame]
        if f.rows == 3:
            link = model.frames[frame.parentFrame]
            offset = (link.placement.inverse() * frame.placement).translation
            feet.append((link.name, "position", np.array(offset)))
        else:
            feet.append((f.links[0], "frame", None))
    return feet, [v.copy() for v in ctl.balance_step.polygon.vertices], ctl


def run_pink(case: dict[str, Any], goals: np.ndarray) -> np.ndarray | None:
    try:
        import pink
        import pinocchio as pin
        from pink.limits import ConfigurationLimit, VelocityLimit
    except ImportError:
        return None
    r = case["robot"]
    model = r.model
    conf = pink.Configuration(model, model.createData(), r.to_q(case["start"]))
    task = pink.PostureTask(cost=1.0)
    limits = [ConfigurationLimit(model), VelocityLimit(model)]
    times = np.empty(len(goals))
    last = None
    gc.disable()
    try:
        for k, g in enumerate(goals):
            if last is None or not np.array_equal(g, last):
                task.set_target(r.to_q(g))
                last = g
            t0 = time.perf_counter()
            v = pink.solve_ik(conf, [task], DT, solver="daqp", limits=limits)
            conf.integrate_inplace(v, DT)
            times[k] = time.perf_counter() - t0
    finally:
        gc.enable()
    del pin
    return times


def run_placo(case: dict[str, Any], balance: bool, goals: np.ndarray) -> np.ndarray | None:
    try:
        import placo
    except ImportError:
        return None
    r = case["robot"]
    path = case["path"]
    text = Path(path).read_text()
    if "package://" in text:  # example-robot-data's meshes: PlaCo wants them found
        share = path.split("example-robot-data")[0]
        text = text.replace("package:///example-robot-data/", f"{share}example-robot-data/")
        text = text.replace("package://example-robot-data/", f"{share}example-robot-data/")
        tmp = Path(tempfile.mkdtemp(prefix="bench-placo-")) / Path(path).name
        tmp.write_text(text)
        path = str(tmp)
    robot = placo.RobotWrapper(path, placo.Flags.ignore_collisions)
    names = list(robot.joint_names())
    q0 = dict(zip(r.joint_names, case["start"]))
    for n in names:
        robot.set_joint(n, float(q0.get(n, 0.0)))
    ours = None
    if balance:
        feet, poly, ours = _feet_polygon(case)
        # stand the robot where ours stands it (its feet on the ground)
        T = np.eye(4)
        T[:3, 3] = ours.base_pose[:3]
        robot.set_T_world_fbase(T)
    robot.update_kinematics()
    solver = placo.KinematicsSolver(robot)
    solver.enable_joint_limits(True)
    solver.enable_velocity_limits(True)
    solver.dt = DT
    joints = solver.add_joints_task()
    joints.configure("posture", "soft", 1.0)
    if balance:
        for f, kind, offset in feet:
            T = robot.get_T_world_frame(f)
            if kind == "position":
                if np.linalg.norm(offset) > 1e-9:
                    raise SystemExit(f"PlaCo: contact point of {f} is not its frame origin")
                task = solver.add_position_task(f, T[:3, 3])
                task.configure(f, "hard", 1.0)
            else:
                task = solver.add_frame_task(f, T)
                task.configure(f, "hard", 1.0, 1.0)
        solver.add_com_polygon_constraint(poly, 0.02)
    times = np.empty(len(goals))
    last = None
    dofs = r.joint_names
    gc.disable()
    try:
        for k, g in enumerate(goals):
            if last is None or not np.array_equal(g, last):
                joints.set_joints({n: float(v) for n, v in zip(dofs, g)})
                last = g
            t0 = time.perf_counter()
            robot.update_kinematics()
            solver.solve(True)
            times[k] = time.perf_counter() - t0
    finally:
        gc.enable()
    return times


# ---------------------------------------------------------------------------- main
def _row(label: str, t: np.ndarray, ref: float | None) -> str:
    t = t[min(100, len(t) // 10):] * 1e6  # without the first steps (set-up, warm-up)
    med, p95 = float(np.median(t)), float(np.percentile(t, 95))
    ratio = "" if ref is None else f"{med / ref:6.2f}x"
    return f"  {label:34s} {med:8.1f} {p95:8.1f}   {ratio}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--robots", nargs="+", default=["a1", "humanoid", "talos"])
    ap.add_argument("--solvers", nargs="+", default=None,
                    help="ours: daqp, daqp-kkt, osqp, qpsolvers:NAME (default all installed)")
    ap.add_argument("--rounds", type=int, default=3,
                    help="runs per row; the one with the lowest median is shown (default 3)")
    ap.add_argument("--no-peers", action="store_true")
    ap.add_argument("--no-accuracy", action="store_true")
    ap.add_argument("--zmp", action="store_true",
                    help="with balance: also ours (daqp) with the dynamic balance model "
                         "(BalanceOptions.model='zmp'), its ratio to the quasi-static step")
    args = ap.parse_args(argv)
    solvers = args.solvers or (["daqp", "daqp-kkt", "osqp"]
                               + [s for s in available_solvers() if s.startswith("qpsolvers:")])
    import pinocchio

    print(f"bodymap control step, dt = {DT * 1e3:g} ms, {args.steps} steps; Pinocchio "
          f"{pinocchio.__version__}; ratios are median / ours (daqp)")
    for name in args.robots:
        case = robot_case(name)
        if case is None:
            print(f"\n{name}: not installed (example-robot-data), skipped")
            continue
        goals = targets(case, args.steps)
        for balance in (False, True):
            print(f"\n{name} ({len(case['dofs'])} joints, free base), balance "
                  f"{'on' if balance else 'off'}:   median [us]  p95 [us]   ratio")
            ref = None
            for sname in solvers:
                t, st = best_of(partial(run_ours, case, balance, sname, goals), args.rounds)
                if ref is None:
                    ref = float(np.median(t[100:])) * 1e6
                bad = {k: v for k, v in st.items() if k != "solved"}
                print(_row(f"bodymap {sname}", t, ref) + (f"   not solved: {bad}" if bad else ""))
            if balance and args.zmp:
                t, st = best_of(partial(run_ours, case, balance, "daqp", goals, "zmp"),
                                args.rounds)
                bad = {k: v for k, v in st.items() if k != "solved"}
                print(_row("bodymap daqp, balance model zmp", t, ref)
                      + (f"   not solved: {bad}" if bad else ""))
            if not args.no_peers:
                if not balance:
                    t = best_of(partial(run_pink, case, goals), args.rounds)
                    if t is not None:
                        print(_row("Pink (solve_ik, daqp)", t, ref))
                t = best_of(partial(run_placo, case, balance, goals), args.rounds)
                if t is not None:
                    print(_row("PlaCo", t, ref))
            parts = breakdown(case, balance, goals)
            print("  where ours (daqp) spends a step [us]: " + ", ".join(
                f"{k} {v:.1f}" for k, v in parts.items()))
            if not args.no_accuracy:
                acc = accuracy(case, balance, goals[: min(len(goals), 1000)], solvers)
                ref_name = acc.pop("(reference)")
                failed = acc.pop("(failed)")
                print(f"  largest |step - {ref_name}'s| [rad or m]: " + ", ".join(
                    f"{k} {v:.1e}" + (f" ({failed[k]} failed)" if k in failed else "")
                    for k, v in acc.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
