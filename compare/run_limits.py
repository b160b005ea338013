"""Runners of the limits for a scene: ``unbounded`` (Chapter 3's framework, no tube wall)
and ``lubrication`` (the Bungay-Brenner composite), registered in :mod:`compare.methods`."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from harmonic.scene import Scene

from .run import add_validity, json_ready, unconverged

LUBRICATION_MIN_ALPHA = 0.5    # below: refused without force_method
LUBRICATION_WARN_ALPHA = 0.9   # below: a warning (the composite's bound is then > 3.6e-4)



def run_unbounded(scene: Scene, allow_unconverged: bool, t0: float) -> dict[str, Any]:
    """``--method unbounded``: Chapter 3's framework (no tube wall).

    Poiseuille flow in tube units (4.118) -- the first reflection of the tube solvers, with
    ``beta`` the off-axis distance; shear flow ``v = x e_z`` on the particle radius.  The
    coating parameters are those of the scene's length unit; a rigid particle is the
    impermeable no-slip limit.
    """
    import warnings

    from harmonic import unbounded as ub
    from harmonic.coating import CoatedSphere
    from harmonic.coating_validity import CoatingValidityWarning

    darcy = 0.0 if scene.darcy is None else scene.darcy
    slip = math.inf if scene.slip is None else scene.slip
    a0 = 0.0 if scene.alpha0 is None else scene.alpha0
    nu = 0.25 if scene.poisson is None else scene.poisson
    a = scene.alpha
    th = np.asarray(scene.samples, float)
    ph = np.asarray(scene.sample_phi, float)
    if scene.flow == "shear":
        flow = ub.shear(1.0)
        scale_len = 1.0
    else:
        flow = ub.poiseuille(1.0 / a, scene.beta / a)
        scale_len = a                    # particle units -> tube units
    with warnings.catch_warnings():   # assessed once below, in the scene's units and with the wall's gap
        warnings.simplefilter("ignore", CoatingValidityWarning)
        sol = ub.solve(flow, alpha0=a0 / scale_len, darcy=darcy / scale_len**2, slip=slip, poisson=nu,
                       samples=(th, ph) if th.size else None)
    out: dict[str, Any] = {
        "method": "unbounded", "flow": scene.flow, "alpha": None if scene.flow == "shear" else a,
        "beta": scene.beta, "force": 0.0, "tol": scene.tol,
        "K": None, "D": None, "V": float(sol.velocity[2]), "V_hat": float(sol.velocity[2]), "V_tilde": 0.0,
        "dP_extra": 0.0,                 # the unbounded disturbance pressure decays (seed, Fig 4.5a)
        "converged": True, "error_estimate": 0.0, "reflections": 1, "modes": None,
        "velocity": [float(v) for v in sol.velocity],
        "rotation": [float(w) / scale_len for w in sol.rotation],
    }
    if scene.flow == "poiseuille" and scene.beta == 0.0:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", CoatingValidityWarning)
            tp = ub.tube_poiseuille(a, alpha0=a0, darcy=darcy, slip=slip, poisson=nu)
        out["K"], out["D"] = tp.K, tp.D
    if scene.coated:
        out.update(alpha0=a0, darcy=darcy, slip=slip, poisson=nu,
                   gamma_tilde=(math.inf if darcy == 0 else slip / math.sqrt(darcy)))
        # tube flows: the (4.75) gauge of the tube solvers (p = 0 at z = 10 on the axis): 40 + 0
        out["cell_pressure"] = (40.0 + sol.cell_pressure / a) if scene.flow == "poiseuille" else sol.cell_pressure
    if th.size:
        smp = sol.samples
        rows = []
        for i in range(th.size):
            row = {"theta": float(th[i]), "phi": float(ph[i]), "u_r": float(smp["u_r"][i])}
            if scene.coated:
                row["u_r_inner"] = float(smp["u_r_inner"][i])
            rows.append(row)
        out["samples"] = rows
    sphere = CoatedSphere(a if scene.flow == "poiseuille" else 1.0, a0, darcy, slip) if scene.coated else None
    add_validity(out, sphere=sphere, gap=(1 - a - abs(scene.beta)) if scene.flow == "poiseuille" else None,
              V_bound=scene.flow == "poiseuille", what="unbounded")
    out["elapsed_s"] = time.perf_counter() - t0
    return json_ready(out)


def run_lubrication(scene: Scene, allow_unconverged: bool, t0: float) -> dict[str, Any]:
    """``--method lubrication``: Bungay-Brenner's composite and its leading terms (rigid sphere).

    Converged when its error bound meets ``tol`` where the bound is checked against the other
    routes (``alpha <= LUBRICATION_VERIFIED_ALPHA``); otherwise a ConvergenceError, or the result
    flagged ``converged = False`` with ``allow_unconverged``."""
    import warnings

    from . import references as ref

    a = scene.alpha
    if a < LUBRICATION_MIN_ALPHA and not scene.force_method:
        raise ValueError(f"method lubrication: alpha = {a!r} is far from contact (the lubrication limit is "
                         f"alpha -> 1; use alpha >= {LUBRICATION_MIN_ALPHA:g}, another method, or --force-method)")
    bound = float(ref.bungay_brenner_error_bound(a))
    if a < LUBRICATION_WARN_ALPHA:
        warnings.warn(f"lubrication away from alpha -> 1 (alpha = {a!r}): relative error up to {bound:.1e}",
                      UserWarning, stacklevel=2)
    bb = ref.bungay_brenner(a)
    lead = ref.lubrication_leading(a)
    K, D = float(bb.K), float(bb.D)
    f = scene.force
    if scene.velocity is not None:
        f = 9.0 * (K * scene.velocity - D) / (2.0 * a**2)
    V = D / K + 2 * a**2 * f / (9 * K)
    verified = a <= ref.LUBRICATION_VERIFIED_ALPHA
    converged = bool(bound <= scene.tol and verified)
    out: dict[str, Any] = {
        "method": "lubrication", "alpha": a, "force": f, "tol": scene.tol, "K": K, "D": D, "V": V,
        "V_hat": D / K, "V_tilde": V - D / K, "dP_extra": None, "converged": converged,
        "error_estimate": bound, "reflections": None, "modes": None,
        "K_leading": float(lead.K), "D_leading": float(lead.D), "error_bound": bound,
        "source": "Bungay & Brenner (1973) composite, Dechadilok & Deen (2006) form",
    }
    add_validity(out, V_bound=scene.velocity is None, what="lubrication")
    out["elapsed_s"] = time.perf_counter() - t0
    out = json_ready(out)
    if not converged and not allow_unconverged:
        why = (f"the composite's error bound {bound:.2e} exceeds tol" if verified else
               f"its error bound is checked against mor and bie up to alpha = {ref.LUBRICATION_VERIFIED_ALPHA:g} only")
        raise unconverged("lubrication", scene, bound, why, out)
    return out


