"""Deformability-cytometry tables and the inverse query, with ratios measured in the same run.

    python benchmarks/bench_cytometry.py [--quick]

* the 100 x 100 (alpha, E) linear table of the RT-DC channel (20 um, 0.04 uL/s, 15 mPa s),
  against its own 100 solves (one per alpha) -- the rest is measuring 10^4 imaged curves;
* the warm inverse query (area, deform) -> E, against one evaluation of the bicubic spline it
  inverts (scipy) and against dclab's get_emodulus on the same table (one point per call).
* with ``--finite``: the ``finite`` model's default command-line table (alpha 0.3-0.8 x E
  1.5-15 kPa, 6 x 6, one fsi route-B solve per point), its time per solve against one linear
  solve per alpha, the points left out beyond fsi's reach.
Targets (issue 13): table <= 5 s on 2 cores, query <= 10 ms warm.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
import warnings

import numpy as np
from timing import MINIMA, machine, timeit  # benchmarks/timing.py

os.environ.setdefault("OMP_NUM_THREADS", "1")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--finite", action="store_true", help="also time the finite model's default table (minutes)")
    a = ap.parse_args()
    repeat = 2 if a.quick else 4
    warnings.simplefilter("ignore")
    from cytometry import dclabfmt
    from cytometry.channel import Channel
    from cytometry.inverse import Inverse
    from cytometry.models import LinearModel
    from cytometry.table import compute

    print(machine())
    ch = Channel.from_user_units(width_um=20, flow_rate_ul_s=0.04, viscosity_mpa_s=15)
    model = LinearModel()
    alphas = np.linspace(0.1, 0.9, 100)
    table = compute(model, ch)                                          # warm-up (numba, moment table)
    c0 = time.process_time()
    t_table = timeit(lambda: compute(model, ch), repeat, key="table")
    cpu = (time.process_time() - c0) / (repeat + 1)               # + the warm-up call
    t_solves = timeit(lambda: [model.displacement(float(x), 1e-8) for x in alphas], repeat)
    print(f"  table 100 x 100 (alpha 0.1-0.9, E 0.3-30 kPa): {t_table:.2f} s warm, median of {repeat} (fastest "
          f"{MINIMA['table']:.2f} s; {cpu:.2f} s of CPU per table, what a quiet core would take) (target <= 5 s); "
          f"{t_table / t_solves:.2f} x its own 100 solves ({t_solves:.2f} s), "
          f"{(t_table - t_solves) / 1e4 * 1e6:.0f} us per imaged curve; load now {os.getloadavg()[0]:.2f}")

    inv = Inverse(table)
    A, D = float(table.area[50, 40]) * 1.001, float(table.deform[50, 40]) * 0.999
    t_query = timeit(lambda: inv(A, D, warn=False), 20 * repeat)
    spline = inv.fine.area
    t_ev = timeit(lambda: spline.ev(0.5, 8.0), 200)
    from dclab.features.emodulus import get_emodulus

    with tempfile.TemporaryDirectory() as tmp:
        path = dclabfmt.write_lut(table, os.path.join(tmp, "lut.txt"))

        def dclab_query():
            get_emodulus(area_um=A * 1e12, deform=D, medium=15.0, channel_width=20.0, flow_rate=0.04,
                         px_um=0, temperature=None, visc_model=None, lut_data=path)

        t_dclab = timeit(dclab_query, repeat)
    t0 = time.perf_counter()
    many = inv.many(np.full(1000, A), np.full(1000, D))
    t_many = (time.perf_counter() - t0) / 1000
    assert np.all(many["status"] == 0)
    print(f"  inverse query: {t_query * 1e3:.2f} ms warm (target <= 10 ms) = {t_query / t_ev:.0f} x one "
          f"spline evaluation ({t_ev * 1e6:.0f} us), {t_dclab / t_query:.0f} x faster than dclab's "
          f"get_emodulus on the same table ({t_dclab * 1e3:.0f} ms); batched {t_many * 1e3:.3f} ms per cell")
    if a.finite:
        from cytometry.models import FiniteModel

        ft = compute(FiniteModel(), ch, alpha=(0.3, 0.8, 6), young=(1.5e3, 15e3, 6))
        f = ft.meta()["finite"]
        per = ft.elapsed_s / max(f["solves"], 1)
        print(f"  finite table 6 x 6 (alpha 0.3-0.8, E 1.5-15 kPa): {ft.elapsed_s:.0f} s, {f['solves']} fsi solves "
              f"({per:.1f} s per point = {per / (t_solves / 100):.0f} x one linear solve), "
              f"{f['left_out']} left out beyond the reach; estimates <= "
              f"{f['solve_estimate_max']:.1e}; {machine()}")


if __name__ == "__main__":
    main()
