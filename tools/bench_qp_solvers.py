"""Benchmark the QP solvers of bodymap.control on a control-like problem.

Per size n: a joint-space tracking task ``0.5 sum_j w_j ((J x)_j - t_j)^2`` with a slightly
coupled J, a box on every variable (2n bounds: joint limits intersected with a rate cap,
often active) and 8 hard coupling rows ``G x <= h`` (a support-polygon-like constraint).
The target follows a slowly moving reference; the state is integrated with daqp's step so
that every solver sees the same sequence of problems.

The sequence is recorded once with daqp; then each solver replays it alone (garbage
collection off), so kept-alive solvers see consecutive steps as in a control loop and no
solver's timing is polluted by another's. Reported per solver: median and p95 wall time of
``solver.solve(problem)`` (backend call plus bodymap's KKT check of the answer), median of
the backend call alone, mean iterations, the largest deviation from daqp's step among the
steps called "solved" and among those called "solved_inaccurate", and the steps that were
not "solved". Two raw rows call the packages directly, without bodymap:
``daqp.solve`` (a fresh set-up every call) and ``qpsolvers.solve_qp(..., solver="osqp")``
(OSQP set up every call).

Run: ``python tools/bench_qp_solvers.py [--steps 2000] [--sizes 12 18 44]``.
"""

from __future__ import annotations

import argparse
import gc
import math
import time
import warnings
from collections import Counter

import numpy as np

from bodymap.control import (
    LinearInequality,
    LinearTask,
    QPProblem,
    VariableBounds,
    available_solvers,
    make_solver,
)
from bodymap.control.solvers import _QuietStdout


def build(n: int, m: int = 8, seed: int = 0, soft: bool = False, norm: str = "l2"):
    rng = np.random.default_rng(seed)
    J = np.eye(n)
    for _ in range(n // 3):  # a few one-to-many couplings, like a correspondence matrix
        i, j = rng.integers(0, n, 2)
        J[i, j] += rng.uniform(-0.5, 0.5)
    w = rng.uniform(0.5, 2.0, n)
    task = LinearTask(J, np.zeros(n), w, norm=norm)
    box = VariableBounds(np.full(n, -0.02), np.full(n, 0.02))
    G = rng.normal(size=(m, n)) / np.sqrt(n)
    coupling = LinearInequality(G, np.full(m, 0.01), soft=soft, name="coupling")
    problem = QPProblem(n, [task], [box, coupling])
    reference = {
        "amp": rng.uniform(0.2, 0.6, n),
        "freq": rng.uniform(0.2, 0.8, n),  # [Hz]
        "phase": rng.uniform(0, 2 * np.pi, n),
        "lower": np.full(n, -0.5),
        "upper": np.full(n, 0.5),
    }
    return problem, task, box, coupling, reference


# label -> (solver name, settings); a label absent from available_solvers() is skipped
VARIANTS: dict[str, tuple[str, dict]] = {
    "osqp eps 1e-3, no polish": ("osqp", {"eps_abs": 1e-3, "eps_rel": 1e-3, "polishing": False}),
    "osqp eps 1e-5 + polish": ("osqp", {"eps_abs": 1e-5, "eps_rel": 1e-5}),
    "qpsolvers:proxqp eps 1e-3 (its default)": ("qpsolvers:proxqp", {"eps_abs": 1e-3}),
}


def _set_step(k, q, task, box, ref, dt):
    q_ref = ref["amp"] * np.sin(2 * np.pi * ref["freq"] * k * dt + ref["phase"])
    task.set(t=q_ref - q)
    box.set(lb=np.maximum(-0.02, ref["lower"] - q), ub=np.minimum(0.02, ref["upper"] - q))


def run(n: int, steps: int, labels: dict[str, tuple[str, dict]], soft=False, norm="l2"):
    """Record the problem sequence with daqp, then replay it for each solver alone."""
    import daqp
    import qpsolvers

    problem, task, box, _, ref = build(n, soft=soft, norm=norm)
    dt = 0.01
    q = np.zeros(n)
    reference = make_solver("daqp")
    seq, x_ref, t_update = [], [], []
    for k in range(steps):
        _set_step(k, q, task, box, ref, dt)
        seq.append((task.t.copy(), box.lb.copy(), box.ub.copy()))
        t0 = time.perf_counter()
        problem.update()
        t_update.append(time.perf_counter() - t0)
        sol = reference.solve(problem)
        x_ref.append(sol.x)
        q = q + sol.x

    def replay(call):
        times, errs = [], []
        gc.disable()
        try:
            for k, (t, lb, ub) in enumerate(seq):
                task.set(t=t)
                box.set(lb=lb, ub=ub)
                problem.update()
                t0 = time.perf_counter()
                out = call()
                times.append(time.perf_counter() - t0)
                errs.append(out)
        finally:
            gc.enable()
        return times, errs

    results = {}
    for label, (name, settings) in labels.items():
        solver = make_solver(name, **settings)
        sols = []

        def call(solver=solver, sols=sols):
            sol = solver.solve(problem)
            sols.append(sol)
            return sol

        times, _ = replay(call)

        def worst(status, sols=sols):
            errs = [np.abs(s.x - x_ref[k]).max() for k, s in enumerate(sols) if s.status == status]
            return float(max(errs, default=np.nan))

        results[label] = {
            "wall": times,
            "backend": [s.solve_time for s in sols],
            "iters": [s.iterations for s in sols if s.iterations is not None],
            "err": worst("solved"),
            "err_inaccurate": worst("solved_inaccurate"),
            "bad": Counter(s.status for s in sols if s.status != "solved"),
        }

    # the packages called directly, without bodymap's layer and checks
    quiet = _QuietStdout()  # OSQP 1.1 prints on polished solves without active rows

    def raw_daqp():
        x, _, flag, _ = daqp.solve(problem.P, problem.q, problem.A, problem.hi, problem.lo)
        return x[:n] if flag > 0 else None

    def raw_qpsolvers_osqp():
        finite_u, finite_l = np.isfinite(problem.u), np.isfinite(problem.l)
        G = np.vstack([problem.A[finite_u], -problem.A[finite_l]])
        h = np.concatenate([problem.u[finite_u], -problem.l[finite_l]])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            x = quiet.call(
                lambda: qpsolvers.solve_qp(
                    problem.P,
                    problem.q,
                    G,
                    h,
                    lb=problem.lb,
                    ub=problem.ub,
                    solver="osqp",
                    eps_abs=1e-6,
                    eps_rel=1e-6,
                    polishing=True,
                )
            )
        return None if x is None else x[:n]

    raws = {"raw daqp.solve": raw_daqp, "raw qpsolvers.solve_qp(osqp)": raw_qpsolvers_osqp}
    for label, fn in raws.items():
        times, xs = replay(fn)
        errs = [float(np.abs(x - x_ref[k]).max()) for k, x in enumerate(xs) if x is not None]
        results[label] = {
            "wall": times,
            "backend": None,
            "iters": [],
            "err": max(errs, default=np.nan),
            "err_inaccurate": np.nan,
            "bad": Counter(failed=n_failed)
            if (n_failed := sum(x is None for x in xs))
            else Counter(),
        }
    return {"problem": problem, "results": results, "update": t_update}


def us(values) -> tuple[float, float]:
    a = np.asarray(values) * 1e6
    return float(np.median(a)), float(np.percentile(a, 95))


def report(n: int, res: dict, title: str) -> None:
    p = res["problem"]
    print(
        f"\n## {title}: n = {n} (N = {p.n_var} variables with slacks, {2 * n} bounds, "
        f"{p.m} rows); problem.update median {us(res['update'])[0]:.1f} us"
    )
    print(
        f"| {'solver':40s} | {'median us':>9s} | {'p95 us':>8s} | {'backend us':>10s} | "
        f"{'iters':>6s} | {'err solved':>10s} | {'err inacc.':>10s} | not solved |"
    )
    print("|" + "|".join("-" * w for w in (42, 11, 10, 12, 8, 12, 12, 12)) + "|")
    for label, r in res["results"].items():
        med, p95 = us(r["wall"])
        bmed = f"{us(r['backend'])[0]:10.1f}" if r["backend"] is not None else f"{'-':>10s}"
        it = f"{np.mean(r['iters']):6.1f}" if r["iters"] else f"{'-':>6s}"
        e = "reference" if label == "daqp" else _fmt(r["err"])
        ei = _fmt(r["err_inaccurate"])
        bad = ", ".join(f"{k} {v}" for k, v in r["bad"].items()) or "-"
        print(
            f"| {label:40s} | {med:9.1f} | {p95:8.1f} | {bmed} | {it} | {e:>10s} | "
            f"{ei:>10s} | {bad} |"
        )


def _fmt(v: float) -> str:
    return "-" if math.isnan(v) else f"{v:.1e}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--sizes", type=int, nargs="+", default=[12, 18, 44])
    parser.add_argument("--solvers", nargs="+", default=None)
    parser.add_argument("--variants", action="store_true", help="also soft rows and L1 at n=18")
    args = parser.parse_args()
    available = available_solvers()
    names = [s for s in (args.solvers or available) if s in available]
    labels = {name: (name, {}) for name in ["daqp"] + [s for s in names if s != "daqp"]}
    if args.solvers is None:
        labels.update({k: v for k, v in VARIANTS.items() if v[0] in available})
    print(f"{args.steps} steps per size, each solver replaying the same problem sequence")
    for n in args.sizes:
        report(n, run(n, args.steps, labels), "hard box + 8 coupling rows, L2 tracking")
    if args.variants:
        report(18, run(18, args.steps, labels, soft=True), "soft coupling rows (penalty 1e3)")
        report(18, run(18, args.steps, labels, norm="l1"), "L1 tracking (slacks)")


if __name__ == "__main__":
    main()
