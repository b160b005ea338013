"""The coated cell at finite deformation (fsi.coated) -- timings as ratios in one run.

    python benchmarks/bench_fsi_coated.py            # all (a few minutes)
    python benchmarks/bench_fsi_coated.py --quick    # the target point only

Issue 12's target: alpha_1 = 0.6, alpha_0 = 0.4, kappa0 = 10^-5/2, gamma = 1, eps = 0.1, V within
1e-6 in <= 60 s.  The point is timed against the run's own units of work on its finest system
(one Newton-matrix assembly, one UMFPACK factorisation) and against the coated MoR (the eps -> 0
limit) and the elastic particle's route A at the same eps (fsi.ale, and route B when
fsi.coupled is installed).  The speed-accuracy trade lists, per tolerance (surface_tol = max(tol, 1e-4)), the time and
the actual error of V against an order-8 solution on a mesh 0.6 times finer.
"""

from __future__ import annotations

import argparse
import time
import warnings

from timing import machine, newton_units, timeit  # benchmarks/timing.py

POINT = dict(alpha0=0.4, darcy=10**-2.5, slip=1.0, poisson=0.25)


def reference():
    """V at order 8 on the default mesh scaled by 0.6 (continued at order 4, then raised)."""
    from fsi import coated
    from fsi.coated_model import CoatedModel
    from fsi.mesh import Resolution

    base = coated.resolution_for(1e-6, 0.6, 0.4, 0.1)
    res = Resolution(4, base.h, 0.6 * base.h_particle, base.half_length, 0.6 * base.h_rear)
    args = (0.6, POINT["alpha0"], POINT["darcy"], POINT["slip"], POINT["poisson"])
    m = CoatedModel(*args, res)
    m.solve_linear()
    m.attempt(0.1)
    Vs = [m.V]
    for k in range(5, 9):
        n = CoatedModel(*args, Resolution(k, res.h, res.h_particle, res.half_length, res.h_rear), mesh=m.mesh)
        n.load(m)
        n.newton(0.1)
        m = n
        Vs.append(m.V)
    return m.V, abs(Vs[-1] - Vs[-2])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    import ngsolve

    import fsi
    import mor
    from fsi import coated
    from fsi.coated_model import CoatedModel
    from harmonic.validity import ValidityWarning

    warnings.simplefilter("ignore", ValidityWarning)      # the point is past the crease onset: said below
    ngsolve.SetNumThreads(1)
    print(machine())
    repeat = 1 if args.quick else 3
    point = lambda: coated.solve(0.6, 0.1, tol=1e-6, **POINT)  # noqa: E731
    t = timeit(point, repeat, key="point", warmup=0 if args.quick else 1)
    s = point()
    res = coated.resolution_for(1e-6, 0.6, 0.4, 0.1)
    m = CoatedModel(0.6, POINT["alpha0"], POINT["darcy"], POINT["slip"], POINT["poisson"],
                    res.__class__(s.resolution["order"], res.h, res.h_particle, res.half_length, res.h_rear))
    m.solve_linear()
    m.attempt(0.1)
    t_lin, t_fac = newton_units(m)
    print(f"coated cell eps=0.1 tol=1e-6: {t:.2f} s (target <= 60 s) = {t / t_lin:.0f} Newton-matrix assemblies "
          f"= {t / t_fac:.0f} factorisations of the finest system ({m.fes.ndof} dofs, order {s.resolution['order']}, "
          f"{m.mesh.ne} elements); V = {s.V:.10f}, estimate {s.error_estimate:.1e}, {s.iterations} Newton "
          f"iterations in {len(s.history)} steps; p_c = {s.cell_pressure:.6f}, dP+ = {s.dP_extra:.7f}, "
          f"A_r = {s.aspect_ratio:.7f}; smallest principal stretch {s.checks['min_stretch']:.3f}")
    t_mor = timeit(lambda: mor.solve(0.6, tol=1e-10, **POINT), 5)
    print(f"  the coated MoR (eps -> 0 limit): {t_mor * 1e3:.1f} ms = 1/{t / t_mor:.0f} of the point; "
          f"V_MoR = {s.prediction.V:.10f}, V - V_MoR = {s.V - s.prediction.V:+.3e}, p_c - p_c^MoR = "
          f"{s.cell_pressure - s.prediction_cell_pressure:+.3e}")
    t_ale = timeit(lambda: fsi.solve(0.6, 0.1, tol=1e-6), 1, warmup=0)
    print(f"  the elastic particle (fsi.ale) at the same alpha, eps, tol: {t_ale:.2f} s "
          f"(the coated cell costs {t / t_ale:.1f}x)")
    try:
        from fsi import coupled  # noqa: F401
        t_b = timeit(lambda: fsi.solve(0.6, 0.1, route="coupled", tol=1e-6), 1, warmup=0)
        print(f"  the elastic particle by route B (fsi.coupled): {t_b:.2f} s")
    except Exception as exc:  # route B absent: say so, do not hide it
        print(f"  route B not available here ({type(exc).__name__})")
    if args.quick:
        return
    t0 = time.perf_counter()
    V_ref, spread = reference()
    print(f"reference: V = {V_ref:.12f} (order 8 on a 0.6x mesh, last order's change {spread:.1e}; "
          f"{time.perf_counter() - t0:.0f} s); the point's actual error {abs(s.V - V_ref):.1e}")
    print("speed-accuracy trade (error of V against the reference):")
    for tol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7):
        t0 = time.perf_counter()
        r = coated.solve(0.6, 0.1, tol=tol, surface_tol=max(tol, 1e-4), allow_unconverged=True, **POINT)
        dt = time.perf_counter() - t0
        print(f"  tol {tol:.0e}: {dt:6.2f} s  order {r.resolution['order']}  error {abs(r.V - V_ref):.1e}  "
              f"estimate {r.error_estimate * abs(r.V):.1e}  converged {r.converged}")
    print(f"  MoR: {t_mor * 1e3:.1f} ms  error {abs(s.prediction.V - V_ref):.1e} (the O(eps^2) departure)")


if __name__ == "__main__":
    main()
