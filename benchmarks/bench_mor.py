"""The method of reflections' cost against its truncation, the batched API, start-up, and
the honesty of the estimates near contact -- ratios measured in one run.

    python benchmarks/bench_mor.py            # about two minutes
    python benchmarks/bench_mor.py --quick    # fewer repeats, no contact bie runs

Timings are warm (each measured call follows a call with the same inputs), one BLAS thread,
interleaved with the reference they are divided by (the run's own final linear solve: LAPACK
LU and solve of the accepted truncation's system), and the minimum over the repeats (the
machine is shared; the load is printed).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy.linalg as sla  # noqa: E402
from timing import machine  # noqa: E402  (benchmarks/timing.py)


def _interleaved(fns: dict, repeat: int, cpu: bool = False) -> dict:
    """Minimum wall time of each callable over ``repeat`` interleaved rounds (after a warm call);
    ``cpu=True``: also the minimum thread CPU time (``{key: (wall, cpu)}``), which a shared,
    loaded machine inflates less than the wall time."""
    for f in fns.values():
        f()
    best = dict.fromkeys(fns, np.inf)
    best_cpu = dict.fromkeys(fns, np.inf)
    for _ in range(repeat):
        for k, f in fns.items():
            c0 = time.thread_time()
            t0 = time.perf_counter()
            f()
            t1 = time.perf_counter()
            best[k] = min(best[k], t1 - t0)
            best_cpu[k] = min(best_cpu[k], time.thread_time() - c0)
    return {k: (best[k], best_cpu[k]) for k in fns} if cpu else best


def final_solve(s):
    """The accepted truncation's system and a LAPACK LU + solve of it."""
    ms = s.modal
    M = np.eye(ms.S.shape[0]) - ms.S @ ms.W
    rhs = ms.S @ ms.y0
    return lambda: sla.lu_solve(sla.lu_factor(M, check_finite=False), rhs, check_finite=False)


def bench_tolerances(repeat: int) -> None:
    from mor import solve

    print("mor.solve at alpha = 0.6, warm, one core (targets: <= 50 us at 1e-4, <= 150 us at 1e-10, "
          "<= 5 x the final linear solve); wall and thread CPU time, minima of interleaved rounds")
    print(f"  {'tol':>7} {'N':>3} {'us/solve':>9} {'final LU us':>11} {'ratio':>6}   "
          f"{'cpu us':>7} {'cpu LU':>7} {'ratio':>6}")
    for tol in (1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12):
        s = solve(0.6, tol=tol)
        t = _interleaved({"solve": lambda tol=tol: solve(0.6, tol=tol), "lu": final_solve(s)}, repeat, cpu=True)
        (w, c), (wl, cl) = t["solve"], t["lu"]
        print(f"  {tol:7.0e} {s.modes:3d} {w * 1e6:9.1f} {wl * 1e6:11.1f} {w / wl:6.1f}   "
              f"{c * 1e6:7.1f} {cl * 1e6:7.1f} {c / cl:6.1f}")


def bench_alphas(repeat: int) -> None:
    from mor import solve

    alphas = (0.01, 0.1, 0.3, 0.6, 0.8, 0.85, 0.9)
    for tol in (1e-4, 1e-10):
        print(f"mor.solve at tol = {tol:g} across alpha (target: none in (0, 0.9] slower than alpha = 0.6); "
              "wall, thread CPU")
        t = _interleaved({a: (lambda a=a, tol=tol: solve(a, tol=tol)) for a in alphas}, repeat, cpu=True)
        for a, (w, c) in t.items():
            print(f"  alpha={a:<5g} N={solve(a, tol=tol).modes:3d} {w * 1e6:8.1f} us {w / t[0.6][0]:5.2f} x "
                  f"alpha=0.6   cpu {c * 1e6:7.1f} us {c / t[0.6][1]:5.2f} x")


def bench_many(n: int) -> None:
    from mor import solve, solve_many

    alpha = np.linspace(0.9 / n, 0.9, n)
    solve_many(alpha[:256], tol=1e-10)
    best = best_cpu = np.inf
    for _ in range(3):
        c0 = time.thread_time()
        t0 = time.perf_counter()
        m = solve_many(alpha, tol=1e-10)
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.thread_time() - c0)
    one, one_cpu = _interleaved({"solve": lambda: solve(0.6, tol=1e-10)}, 50, cpu=True)["solve"]
    print(f"mor.solve_many: {n} rigid spheres, alpha in (0, 0.9], tol 1e-10: {n / best:,.0f} solves/s wall, "
          f"{n / best_cpu:,.0f} per CPU second (target >= 20,000 per core), {best_cpu / n * 1e6:.1f} us CPU each = "
          f"{best_cpu / n / one_cpu:.2f} x one mor.solve; all converged: {bool(m.converged.all())}")


def bench_startup() -> None:
    exe = os.path.join(os.path.dirname(sys.executable), "tubeflow")
    cmd = [exe, "solve", "--method", "mor", "--alpha", "0.6", "--json"]
    base = [sys.executable, "-c", "import numpy"]

    def wall(c):
        best = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            subprocess.run(c, capture_output=True, check=True)
            best = min(best, time.perf_counter() - t0)
        return best

    import json

    tw, tb = wall(cmd), wall(base)
    d = json.loads(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
    print(f"start-up: tubeflow solve --method mor --alpha 0.6 --json: {tw:.2f} s wall in a fresh process "
          f"(target <= 0.5 s; {tw / tb:.1f} x a process importing numpy, {tb:.2f} s); "
          f"its startup_s {d['startup_s']:.2f} s, elapsed_s {d['elapsed_s'] * 1e3:.1f} ms")


def bench_contact(with_bie: bool) -> None:
    import bie
    from compare import references as ref
    from mor import solve

    print("contact: estimate against actual error of K, D (reference: mor at the tightest certified tol; "
          "bie and Bungay-Brenner checked against it)")
    tight = {0.99: 1e-12, 0.995: 1e-11, 0.998: 1e-10, 0.999: 1e-9, 0.9995: 3e-9}
    print(f"  {'alpha':>7} {'route, tol':>18} {'estimate':>9} {'actual':>9} {'ok':>3} {'time s':>7}")
    for a, tt in tight.items():
        r = solve(a, tol=tt)
        rows = []
        for tol in (1e-6, 1e-8):
            t0 = time.perf_counter()
            s = solve(a, tol=tol)
            rows.append((f"mor {tol:g}", s, time.perf_counter() - t0))
        if with_bie and a <= 0.998:
            t0 = time.perf_counter()
            b = bie.solve(a, tol=1e-6, allow_unconverged=True)
            rows.append(("bie 1e-6", b, time.perf_counter() - t0))
        bb = ref.bungay_brenner(a)
        for name, s, dt in rows:
            act = max(abs(s.K / r.K - 1), abs(s.D / r.D - 1))
            ok = "yes" if act <= s.error_estimate else "NO"
            print(f"  {a:7g} {name:>18} {s.error_estimate:9.1e} {act:9.1e} {ok:>3} {dt:7.2f}")
        act = max(abs(bb.K / r.K - 1), abs(bb.D / r.D - 1))
        bound = float(ref.bungay_brenner_error_bound(a))
        print(f"  {a:7g} {'Bungay-Brenner':>18} {bound:9.1e} {act:9.1e} {'yes' if act <= bound else 'NO':>3}")
        print(f"  {a:7g} {'mor reference':>18} {r.error_estimate:9.1e} {'':>9} {'':>3}  N={r.modes}, "
              f"extended={r.modal.extended}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    rep = 30 if args.quick else 200
    print(f"tubeflow mor benchmarks on {machine()}")
    bench_tolerances(rep)
    bench_alphas(rep)
    bench_many(4000 if args.quick else 20000)
    bench_startup()
    bench_contact(with_bie=not args.quick)


if __name__ == "__main__":
    main()
