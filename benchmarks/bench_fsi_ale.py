"""Route A (fsi.ale) timings, as ratios in one run.

    python benchmarks/bench_fsi_ale.py            # all
    python benchmarks/bench_fsi_ale.py --quick    # one repetition, no trade-off sweep

The point alpha = 0.6, eps = 0.2 to V within 1e-6 (issue 11's target: <= 20 s) is timed
against the run's own units of work on its finest system: one assembly of the Newton matrix
(NGSolve's automatic linearisation) and one sparse factorisation (UMFPACK).  The
speed-accuracy trade lists, per tolerance, the time and the actual error of V against an
order-7 solution on the same mesh (and against route B when fsi.coupled is installed).
"""

from __future__ import annotations

import argparse
import time

from timing import machine, newton_units, timeit  # benchmarks/timing.py


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    import ngsolve

    import fsi
    from fsi.ale_model import AleModel
    from fsi.mesh import resolution_for

    ngsolve.SetNumThreads(1)
    print(machine())
    repeat = 1 if args.quick else 3
    point = lambda: fsi.solve(0.6, 0.2, tol=1e-6)  # noqa: E731
    t = timeit(point, repeat, key="point", warmup=0 if args.quick else 1)
    s = point()
    res = resolution_for(1e-6, 0.6).refined()
    m = AleModel(0.6, res)
    m.solve_linear()
    m.attempt(0.2)
    t_lin, t_fac = newton_units(m)
    print(f"alpha=0.6 eps=0.2 tol=1e-6: {t:.2f} s (target <= 20 s) = {t / t_lin:.0f} Newton-matrix assemblies "
          f"= {t / t_fac:.0f} factorisations of the finest system ({m.fes.ndof} dofs, order {res.order}, "
          f"{m.mesh.ne} elements); V = {s.V:.12f}, estimate {s.error_estimate:.1e}, "
          f"{s.iterations} Newton iterations in {len(s.history)} steps")
    try:
        from fsi import coupled  # noqa: F401
        b = fsi.solve(0.6, 0.2, route="coupled", tol=1e-8, allow_unconverged=True)
        print(f"  route B: V = {b.V:.12f}, |V_A - V_B| = {abs(s.V - b.V):.1e}")
    except Exception as exc:  # route B absent or failing: say so, do not hide it
        print(f"  route B not available here ({type(exc).__name__})")
    if args.quick:
        return
    ref = AleModel(0.6, resolution_for(1e-6, 0.6).__class__(7, res.h, res.h_particle, res.half_length))
    ref.solve_linear()
    ref.attempt(0.2)
    print(f"speed-accuracy trade (error of V against order 7 on the same mesh, V_ref = {ref.V:.12f}):")
    for tol in (1e-3, 1e-4, 1e-6, 1e-8):
        t0 = time.perf_counter()
        r = fsi.solve(0.6, 0.2, tol=tol, allow_unconverged=True)
        dt = time.perf_counter() - t0
        print(f"  tol {tol:.0e}: {dt:6.2f} s  order {r.resolution['order']}  error {abs(r.V - ref.V):.1e}  "
              f"estimate {r.error_estimate:.1e}  surface estimate {r.surface_error:.1e}")


if __name__ == "__main__":
    main()
