"""Route B (fsi.coupled) timings, as ratios in one run: a converged point at alpha = 0.6,
eps = 0.2 (the refinement levels, the estimate), an eps ramp 0.02 .. 0.4, each against
the run's own unit of work -- one bie solve on the deformed shape and one solid factorisation."""

from __future__ import annotations

import os
import time

import numpy as np
from timing import timeit

from bie.curve import solve_curve_once
from fsi.continuation import Ramp
from fsi.coupled import CoupledSolver, Resolution, solve


def main() -> None:
    solve(0.6, 0.2, allow_unconverged=True)  # warm caches
    t_point = timeit(lambda: solve(0.6, 0.2, allow_unconverged=True), repeat=3, key="point")
    r = solve(0.6, 0.2, allow_unconverged=True)
    s = CoupledSolver(0.6, res=Resolution())
    st, _ = s.continuation(0.2)
    t_bie = timeit(lambda: solve_curve_once(st.curve, "green", s.bres, edges=s.edges, alpha=0.6,
                                            interior_pressure=False), repeat=5)

    def factor():
        s.solid.a.AssembleLinearization(s.solid.gf.vec)
        s.solid.a.mat.Inverse(s.solid.X.FreeDofs(), inverse="umfpack")

    t_fe = timeit(factor, repeat=5)

    def sweep():
        c = CoupledSolver(0.6, res=Resolution())
        state, hist = c.continuation(0.02)
        out = [state.V]
        for e in np.linspace(0.04, 0.4, 19):
            state, h = c.continuation(float(e), start=state, control=Ramp(max_step=0.05))
            out.append(state.V)
        return out

    t0 = time.perf_counter()
    Vs = sweep()
    t_ramp = time.perf_counter() - t0
    print(f"load {os.getloadavg()[0]:.2f}")
    print(f"point alpha=0.6 eps=0.2 (refined levels + estimate): {t_point:.2f} s = {t_point / t_bie:.0f} bie "
          f"solves = {t_point / t_fe:.0f} FE factorisations; V = {r.V:.12f}, estimate {r.error_estimate:.2e}")
    print(f"one bie solve on the deformed shape {1e3 * t_bie:.1f} ms, one FE factorisation {1e3 * t_fe:.1f} ms")
    print(f"eps ramp 0.02..0.4 (20 points, coarse resolution): {t_ramp:.2f} s = {t_ramp / t_bie:.0f} bie solves; "
          f"V(0.4) = {Vs[-1]:.10f}")


if __name__ == "__main__":
    main()
