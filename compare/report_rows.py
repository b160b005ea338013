"""The main job's tables: the rigid sphere over alpha (mor, bie, references), coated cells over
the seed's Fig 4.2 grid, and Chapter 3's unbounded flows against their closed forms.

Solve times are warm: :func:`warm_up` makes the first calls (imports, the moment table,
numba's compiled kernels) before any clock starts, and reports how long they took.
"""

from __future__ import annotations

import math
import time

from . import references as ref

QUICK_ALPHAS = (0.1, 0.3, 0.6, 0.8, 0.9, 0.95, 0.99)
FULL_ALPHAS = (0.01, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65,
               0.7, 0.75, 0.8, 0.85, 0.9, 0.925, 0.95, 0.97, 0.98, 0.99)
SEED_FIG29 = ((-107.7, 0.0), (31.0, 1.0), (100.3, 1.5))   # alpha = 0.6: (f, V)


FIG42_DARCY_QUICK = (10**-3.5, 10**-2.5, 10**-1.5)
FIG42_DARCY = (10**-3.5, 10**-3.0, 10**-2.5, 10**-2.0, 10**-1.5)
FIG42_SLIP_QUICK = (1e-2, 1.0, 1e2)
FIG42_SLIP = (1e-2, 10**-1.0, 1.0, 10.0, 1e2)




def tol_for(alpha: float) -> float:
    """The main job's tolerance of mor at radius ``alpha`` (bie: ``max(tol_for(alpha), 1e-9)``)."""
    return 1e-10 if alpha <= 0.9 else 1e-8


def warm_up() -> float:
    """First calls of every route the tables time (rigid and coated, mor and bie): imports, the
    moment table and numba's kernels, compiled or loaded from the cache.  Returns their time."""
    import bie
    from mor import solve

    t0 = time.perf_counter()
    for a in (0.3, 0.95):
        _ = solve(a, 1.0, tol=tol_for(a)).reflection_info
        bie.solve(a, 1.0, tol=max(tol_for(a), 1e-9))
    solve(0.6, alpha0=0.4, darcy=1e-3, slip=1.0, tol=1e-10).surface_displacement([0.0], which="inner")
    bie.solve(0.6, alpha0=0.4, darcy=1e-3, slip=1.0, tol=1e-10).surface_displacement([0.0], which="inner")
    return time.perf_counter() - t0


def rigid_rows(alphas, progress: bool):
    from tqdm import tqdm

    import bie
    from mor import solve

    rows = []
    for a in tqdm(alphas, desc="rigid sphere: mor, bie", disable=not progress, leave=False):
        t0 = time.perf_counter()
        s = solve(a, 0.0, tol=tol_for(a))
        wall_time = time.perf_counter() - t0
        fine = solve(a, 0.0, modes=min(160, s.modes + max(4, s.modes // 2)), allow_unconverged=True)
        bb = ref.bungay_brenner(a)
        t1 = time.perf_counter()
        b = bie.solve(a, 0.0, tol=max(tol_for(a), 1e-9))
        bie_time = time.perf_counter() - t1
        row = {
            "alpha": a, "K": s.K, "D": s.D, "V": s.V, "dP_extra": s.dP_extra,
            "V_f10": solve(a, 10.0, tol=tol_for(a)).V,
            "error_estimate": s.error_estimate, "modes": s.modes, "elapsed_s": wall_time,
            "actual_error": max(abs(s.K / fine.K - 1), abs(s.D / fine.D - 1)),
            "K_bb": bb.K, "D_bb": bb.D, "V_bb": bb.V,
            "K_hs": float(ref.haberman_sayre_K(a)),
            "K_bohlin": float(ref.bohlin_K(a)) if a < 0.7 else math.nan,
            "K_lub": ref.lubrication_leading(a).K,
            "V_murata": float(ref.murata_velocity(a)),
            "K_bie": b.K, "D_bie": b.D, "V_bie": b.V, "dP_extra_bie": b.dP_extra,
            "V_f10_bie": b.V + 2 * a**2 * 10.0 / (9 * b.K),
            "error_estimate_bie": b.error_estimate, "elapsed_s_bie": bie_time, "nodes_bie": b.nodes,
            "mor_bie": max(abs(s.K / b.K - 1), abs(s.D / b.D - 1), abs(s.V / b.V - 1)),
        }
        if a <= 0.9:
            info = s.reflection_info
            row["reflections"] = info.reflections
            row["reflection_rate"] = info.rate
            d1, k1 = info.contributions[0]
            row["V_j1"] = d1 / k1
        rows.append(row)
    return rows


def coated_rows(quick: bool, progress: bool) -> list[dict]:
    """Coated cells over the Fig 4.2 grid (alpha1 = 0.6, alpha0 = 0.4) and a poroelastic particle:
    mor, bie, the unbounded framework (Chapter 3 in tube units) and mor's first reflection."""
    from tqdm import tqdm

    import bie
    from harmonic import unbounded as ub
    from mor import solve

    grid = [(0.6, 0.4, k, g) for k in (FIG42_DARCY_QUICK if quick else FIG42_DARCY)
            for g in (FIG42_SLIP_QUICK if quick else FIG42_SLIP)]
    grid += [(0.6, 0.0, 1e-3, 1.0), (0.8, 0.5, 10**-2.5, 1.0)]
    if not quick:
        grid += [(0.9, 0.5, 10**-2.5, 1.0), (0.7, 0.3, 10**-2.5, 1e-2)]
    rows = []
    for a, a0, k, g in tqdm(grid, desc="coated: mor, bie, unbounded", disable=not progress, leave=False):
        t0 = time.perf_counter()
        m = solve(a, alpha0=a0, darcy=k, slip=g, tol=1e-10)
        tm = time.perf_counter() - t0
        t0 = time.perf_counter()
        b = bie.solve(a, alpha0=a0, darcy=k, slip=g, tol=1e-10)
        tb = time.perf_counter() - t0
        u = ub.tube_poiseuille(a, alpha0=a0, darcy=k, slip=g)
        routes = (("mor", m), ("bie", b), ("unbounded", u))
        d1, k1 = m.contributions[0]
        rows.append({
            "alpha1": a, "alpha0": a0, "darcy": k, "slip": g, "gamma_tilde": m.particle.gamma_tilde,
            "K": m.K, "D": m.D, "V": m.V, "dP_extra": m.dP_extra, "cell_pressure": m.cell_pressure,
            "error_estimate": m.error_estimate, "elapsed_s": tm,
            "K_bie": b.K, "D_bie": b.D, "V_bie": b.V, "dP_extra_bie": b.dP_extra,
            "error_estimate_bie": b.error_estimate, "elapsed_s_bie": tb,
            "mor_bie": max(abs(m.K / b.K - 1), abs(m.D / b.D - 1), abs(m.V / b.V - 1)),
            "K_unbounded": u.K, "D_unbounded": u.D, "V_unbounded": u.V,
            "first_reflection": max(abs(u.K / k1 - 1), abs(u.D / d1 - 1)),
            "u_r_cell_front": float(m.surface_displacement([0.0], which="inner")[0]),
            "u_r_cell_front_bie": float(b.surface_displacement([0.0], which="inner")[0]),
            "darcy_ratio": m.model_validity.coating["darcy_ratio"],
            **{f"valid_{name}": x.model_validity.valid for name, x in routes},
            **{f"bounds_{name}": dict(x.model_validity.bounds) for name, x in routes},
        })
    return rows


def unbounded_rows() -> list[dict]:
    """Chapter 3's framework against its closed forms: rotation (3.88) in shear, V (3.111) and
    Omega (3.112) in off-axis Poiseuille flow (particle units, R0 = 4, beta = 1)."""
    import warnings

    from harmonic import unbounded as ub
    from harmonic.coating_validity import CoatingValidityWarning

    rows = []
    for a0, k, g in ((0.0, 1e-2, 1.0), (0.5, 1e-3, 10.0), (0.8, 0.1, 0.1)):
        with warnings.catch_warnings():   # closed-form identities, checked also outside the Darcy range
            warnings.simplefilter("ignore", CoatingValidityWarning)
            sh = ub.solve(ub.shear(1.0), alpha0=a0, darcy=k, slip=g)
            R0, beta = 4.0, 1.0
            po = ub.solve(ub.poiseuille(R0, beta), alpha0=a0, darcy=k, slip=g)
        gt = g / math.sqrt(k)
        Q = (2 + a0**3 * (1 - 12 * k) + 12 * k) * gt / (2 * (2 + gt) + a0**3 * (2 + (1 - 12 * k) * gt))
        rows.append({
            "alpha0": a0, "darcy": k, "slip": g,
            "rotation_shear": float(sh.rotation[1]), "rotation_shear_3_88": -0.5,
            "V_poiseuille": float(po.velocity[2]), "V_3_111": 1 - (beta**2 + 2 * Q / 3) / R0**2,
            "rotation_poiseuille": float(po.rotation[1]), "rotation_3_112": beta / R0**2,
        })
    return rows
