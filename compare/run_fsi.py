"""Runner of the finite-deformation routes for a scene (``--method coupled`` and ``--method
ale``, the elastic particle and -- ``ale`` only -- the coated cell of Chapter 4), the ``auto``
rule at finite eps, and the warm-started eps chains of a sweep.

The JSON of an :class:`fsi.result.FsiSolution`, beside the standard keys (``K, D, V, dP_extra,
converged, error_estimate, ...`` of the deformed shape): ``eps``, ``route``, ``iterations``
(Newton or fixed-point iterations over the continuation), ``residual`` (the last interface
residual; route B), ``surface_error`` and ``surface_tol`` (tube radii), ``estimates`` (every
estimate of the last refinement: ``V`` relative, ``surface`` in tube radii; a coated cell adds
``cell_pressure, dP_extra, aspect_ratio``, absolute), ``deformation`` (contour features of the
meridian section), ``prediction`` (the small-deformation answer at the same eps: ``V, K, D,
dP_extra`` of ``alpha e_r + eps u^(0)`` and the departures ``dV = |V - V^(0)|``, ``dx`` = the
largest distance between the surfaces), ``checks`` (conservation identities), ``resolution``
and, with ``--sample``, the surface at those reference angles (``z, rho, u_z, u_rho``, the
traction ``t_z, t_rho`` and the predicted ``z_prediction, rho_prediction``; a coated cell adds
the cell's surface ``z_inner, rho_inner`` and its prediction).  A coated cell adds ``alpha0,
darcy, slip, poisson, gamma_tilde, cell_pressure, aspect_ratio, coating_validity`` and, in
``prediction``, the coated MoR's ``cell_pressure`` and the departures ``dx_inner``,
``dcell_pressure``.  When the continuation in eps stops, :func:`failure` gives the JSON of the
error with the last converged solution under ``last_converged``.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import math
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from harmonic.scene import Scene

from .run import add_validity, json_ready, physical_block

#: the tolerance below which route B's estimate is not certified (its measured floor: about
#: 1e-8 relative on V at alpha = 0.6, eps = 0.2); ``auto`` names it when tol asks for more
COUPLED_FLOOR = 1e-8


def solve_scene(scene: Scene, allow_unconverged: bool, route: str, start=None):
    """The :class:`fsi.result.FsiSolution` of ``scene`` by ``route`` (``start``: a warm start)."""
    from fsi.continuation import StepFailure
    from harmonic.exceptions import ContinuationError

    try:
        return _solve(scene, allow_unconverged, route, start)
    except StepFailure as e:      # a failed step outside the continuation (route B's refined solve)
        raise ContinuationError(f"fsi.{route}: {e} at eps={scene.eps!r} (alpha={scene.alpha!r}) after the "
                                "continuation reached it", e.cause, math.nan) from None


def _solve(scene: Scene, allow_unconverged: bool, route: str, start):
    import fsi

    if scene.coated:
        return fsi.solve(scene.alpha, scene.eps, route=route, alpha0=scene.alpha0, darcy=scene.darcy,
                         slip=scene.slip, poisson=scene.poisson, tol=scene.tol,
                         allow_unconverged=allow_unconverged, start=start)
    drive = {"velocity": scene.velocity} if scene.velocity is not None else {}
    return fsi.solve(scene.alpha, scene.eps, scene.force, route=route, tol=scene.tol,
                     allow_unconverged=allow_unconverged, start=start, **drive)


def run_fsi(scene: Scene, allow_unconverged: bool, t0: float, route: str = "coupled") -> dict[str, Any]:
    """Solve ``scene`` by the fsi ``route`` ("coupled": bie + FE; "ale": the monolithic ALE);
    inside :func:`warm_start`, from the previous point of its eps chain."""
    chain = _CHAIN.get()
    key = _chain_key(scene, route) if chain is not None else None
    try:
        sol = solve_scene(scene, allow_unconverged, route, None if chain is None else chain.get(key))
    except Exception:
        if chain is not None:
            chain.pop(key, None)
        raise
    if chain is not None:
        chain[key] = sol
    return scene_json(sol, scene, t0)


def scene_json(sol, scene: Scene, t0: float) -> dict[str, Any]:
    out = solution_json(sol, scene)
    if scene.physical:
        out["physical"] = physical_block(scene, out)
    out["elapsed_s"] = time.perf_counter() - t0
    return json_ready(out)


def solution_json(sol, scene: Scene | None = None) -> dict[str, Any]:
    """The JSON object of an :class:`fsi.result.FsiSolution` (samples at ``scene.samples``)."""
    p = sol.prediction
    dV, dx = sol.departure()
    coated = hasattr(sol, "cell_pressure")
    out: dict[str, Any] = {
        "method": sol.route, "route": sol.route, "alpha": sol.alpha, "eps": sol.eps, "force": sol.force,
        "tol": sol.tol, "K": sol.K, "D": sol.D, "V": sol.V, "V_hat": sol.D / sol.K, "V_tilde": sol.V - sol.D / sol.K,
        "dP_extra": sol.dP_extra, "converged": bool(sol.converged), "error_estimate": sol.error_estimate,
        "reflections": None, "modes": None,
        "surface_error": sol.surface_error, "surface_tol": sol.surface_tol,
        "estimates": {"V": sol.error_estimate, "surface": sol.surface_error, **getattr(sol, "estimates", {})},
        "iterations": int(sol.iterations), "residual": sol.checks.get("interface_residual"),
        "deformation": {k: float(v) for k, v in sol.features.items()},
        "prediction": {"V": p.V, "K": p.K, "D": p.D, "dP_extra": p.dP_extra, "dV": dV, "dx": dx},
        "checks": {k: float(v) for k, v in sol.checks.items()},
        "resolution": {k: float(v) for k, v in sol.resolution.items()},
    }
    if coated:
        dep = sol.departures()
        out.update({"alpha0": sol.alpha0, "darcy": sol.darcy, "slip": sol.slip, "poisson": sol.poisson,
                    "gamma_tilde": sol.slip / math.sqrt(sol.darcy), "cell_pressure": sol.cell_pressure,
                    "aspect_ratio": sol.aspect_ratio})
        out["prediction"].update({"cell_pressure": sol.prediction_cell_pressure,
                                  "dx_inner": dep.get("inner"), "dcell_pressure": dep.get("cell_pressure")})
        add_validity(out, sol.validity)
    else:
        add_validity(out, V_bound=True, what=f"fsi.{sol.route}")
    if scene is not None and scene.eps is not None and scene.wants("validity"):
        from harmonic.validity import indicators

        # the small-strain indicators, for comparison; no warning: this is the finite-deformation answer
        out["validity"] = indicators(sol.alpha, sol.eps, getattr(sol, "alpha0", None) or None)
    if scene is not None and scene.samples:
        out["samples"] = _surface_rows(sol, np.asarray(scene.samples, float))
    return out


def _surface_rows(sol, th: np.ndarray) -> list[dict[str, float]]:
    """The surface, its traction and the prediction at reference angles ``th``, from the
    solution's equally spaced samples by their cosine/sine series."""
    from fsi.features import interpolate

    s, p = sol.surface, sol.prediction
    z, rho = interpolate(s.z, s.rho, th)
    tz, tr = interpolate(s.t_z, s.t_rho, th)
    zp, rp = interpolate(p.z, p.rho, th)
    a = sol.alpha
    rows = [{"theta": float(t), "z": float(z[i]), "rho": float(rho[i]), "u_z": float(z[i] - a * np.cos(t)),
             "u_rho": float(rho[i] - a * np.sin(t)), "t_z": float(tz[i]), "t_rho": float(tr[i]),
             "z_prediction": float(zp[i]), "rho_prediction": float(rp[i])} for i, t in enumerate(th)]
    inner = getattr(sol, "inner", None)
    if inner is not None and sol.prediction_inner is not None:
        zi, ri = interpolate(inner.z, inner.rho, th)
        zip_, rip = interpolate(*sol.prediction_inner, th)
        for i, row in enumerate(rows):
            row.update({"z_inner": float(zi[i]), "rho_inner": float(ri[i]),
                        "z_inner_prediction": float(zip_[i]), "rho_inner_prediction": float(rip[i])})
    return rows


def failure(err, scene: Scene) -> dict[str, Any]:
    """The JSON of a :class:`harmonic.exceptions.ContinuationError`: the cause, the last eps
    reached and the converged solution there (``last_converged``, or null)."""
    last = err.last_converged
    return json_ready({"method": scene.method, "alpha": scene.alpha, "eps": scene.eps, "converged": False,
                       "error": str(err).splitlines()[0], "cause": err.cause, "eps_reached": err.eps_reached,
                       "last_converged": None if last is None else json_ready(solution_json(last))})


# ----------------------------------------------------------------------------- auto at finite eps
def auto_choice(scene: Scene) -> tuple[str, str]:
    """``--method auto`` with ``eps > 0``: which finite-deformation route, and why.

    The leading-order methods (mor, bie, the series) answer the eps -> 0 problem; their V is
    O(eps^2) off (V^(1) = 0) with a coefficient no cheap indicator bounds, so at finite eps
    ``auto`` never returns them: the elastic sphere goes to route B (``coupled``, the fastest,
    V to about 1e-8), the coated cell to route A (``ale``, the only finite-deformation model of
    it).  Spheroids, curves, shear and off-axis flows have no finite-deformation model: refused
    (drop ``eps`` for their rigid answer)."""
    from harmonic.exceptions import ParameterError

    if scene.shape != "sphere" or scene.flow != "poiseuille" or scene.beta != 0.0:
        raise ParameterError("eps: --method auto at finite eps needs a sphere on the axis in Poiseuille flow "
                             "(the finite-deformation models, fsi); drop --eps for the rigid answer")
    if scene.coated:
        return "ale", ("eps > 0: the coated cell at finite deformation (fsi route A); the coated MoR's V^(0) "
                       "is beside it under 'prediction' with its departure dV")
    return "coupled", ("eps > 0: the elastic particle at finite deformation (fsi route B, the faster route); the "
                       "leading-order V^(0) (mor) is beside it under 'prediction' with its departure dV")


def run_auto_fsi(scene: Scene, allow_unconverged: bool, t0: float) -> dict[str, Any]:
    """The ``auto`` runner at finite eps (:func:`auto_choice`)."""
    from harmonic import methods
    from harmonic.exceptions import ParameterError

    choice, reason = auto_choice(scene)
    if scene.tol < COUPLED_FLOOR and not allow_unconverged:
        raise ParameterError(f"tol: at finite eps no route certifies tol={scene.tol:g} at a cost auto would pick "
                             f"(route B reaches about {COUPLED_FLOOR:g} on V); give --tol >= {COUPLED_FLOOR:g}, or "
                             "--method ale with --allow-unconverged")
    sc = dataclasses.replace(scene, method=choice)
    out = methods.get(choice).run(sc, allow_unconverged, t0)
    out.update(choice=choice, reason=reason, method="auto")
    return out


# ----------------------------------------------------------------------------- warm-started sweeps
#: the previous solution of each eps chain while :func:`warm_start` is active (one sweep batch)
_CHAIN: contextvars.ContextVar[dict | None] = contextvars.ContextVar("tubeflow_fsi_chain", default=None)


@contextlib.contextmanager
def warm_start():
    """Within this block, fsi points that differ only in eps continue from one another: each
    ``ale``/``coupled`` solve starts from the previous converged solution of its chain
    (``fsi.solve(..., start=...)``: the same discrete problem continued in eps from there instead
    of from eps = 0, so the same answer as an independent solve to the Newton tolerance).  A
    point that fails breaks its chain (the next one starts afresh).  The sweep worker runs each
    batch inside it, so a sweep over eps (eps the last, fastest grid) is warm-started."""
    token = _CHAIN.set({})
    try:
        yield
    finally:
        _CHAIN.reset(token)


def _chain_key(scene: Scene, route: str) -> tuple:
    """Scenes with the same key differ only in eps (and are solved by the same route)."""
    d = dataclasses.asdict(scene)
    d.pop("eps")
    d.pop("samples")
    d.pop("sample_phi")
    return (route, *sorted((k, repr(v)) for k, v in d.items()))


def chain_batch(base: Mapping[str, Any], grids) -> int | None:
    """The batch size of a sweep that keeps each eps chain together: the number of eps values
    when the scene's method is ``ale``/``coupled`` (or ``auto``) and eps is the last (fastest)
    grid; None otherwise (the sweep's default)."""
    from .options import value

    methods_ = {value(base, "method")} | {v for g in grids if g.key == "method" for v in g.values}
    if not grids or grids[-1].key != "eps" or not methods_ & {"ale", "coupled", "auto"}:
        return None
    return len(grids[-1].values)
