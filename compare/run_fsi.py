"""Runner of the finite-deformation routes for a scene (``--method coupled``; ``ale`` when its
registration in :mod:`compare.methods` is enabled): an :class:`fsi.result.FsiSolution` as
the JSON object of ``tubeflow solve --json``.

Beside the standard keys (``K, D, V, dP_extra, converged, error_estimate, ...`` of the
deformed shape): ``eps``, ``route``, ``iterations`` (Newton or fixed-point iterations over
the continuation), ``residual`` (the last interface residual), ``surface_error`` and
``surface_tol`` (tube radii), ``deformation`` (contour features of the meridian section),
``prediction`` (the small-deformation answer at the same eps: ``V, K, D, dP_extra`` of
``alpha e_r + eps u^(0)`` and the departures ``dV = |V - V^(0)|``, ``dx`` = the largest
distance between the surfaces), ``checks`` (conservation identities), ``resolution`` and,
with ``--sample``, the surface at those reference angles (``z, rho, u_z, u_rho``, the
traction ``t_z, t_rho`` and the predicted ``z_prediction, rho_prediction``).  When the
continuation in eps stops, :func:`failure` gives the JSON of the error with the last
converged solution under ``last_converged``.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from harmonic.scene import Scene

from .run import add_validity, json_ready, physical_block


def run_fsi(scene: Scene, allow_unconverged: bool, t0: float, route: str = "coupled") -> dict[str, Any]:
    """Solve ``scene`` by the fsi ``route`` ("coupled": bie + FE; "ale": the monolithic ALE)."""
    import fsi

    drive = {"velocity": scene.velocity} if scene.velocity is not None else {}
    sol = fsi.solve(scene.alpha, scene.eps, scene.force, route=route, tol=scene.tol,
                    allow_unconverged=allow_unconverged, **drive)
    out = solution_json(sol, scene)
    if scene.physical:
        out["physical"] = physical_block(scene, out)
    out["elapsed_s"] = time.perf_counter() - t0
    return json_ready(out)


def solution_json(sol, scene: Scene | None = None) -> dict[str, Any]:
    """The JSON object of an :class:`fsi.result.FsiSolution` (samples at ``scene.samples``)."""
    p = sol.prediction
    dV, dx = sol.departure()
    out: dict[str, Any] = {
        "method": sol.route, "route": sol.route, "alpha": sol.alpha, "eps": sol.eps, "force": sol.force,
        "tol": sol.tol, "K": sol.K, "D": sol.D, "V": sol.V, "V_hat": sol.D / sol.K, "V_tilde": sol.V - sol.D / sol.K,
        "dP_extra": sol.dP_extra, "converged": bool(sol.converged), "error_estimate": sol.error_estimate,
        "reflections": None, "modes": None,
        "surface_error": sol.surface_error, "surface_tol": sol.surface_tol,
        "iterations": int(sol.iterations), "residual": sol.checks.get("interface_residual"),
        "deformation": {k: float(v) for k, v in sol.features.items()},
        "prediction": {"V": p.V, "K": p.K, "D": p.D, "dP_extra": p.dP_extra, "dV": dV, "dx": dx},
        "checks": {k: float(v) for k, v in sol.checks.items()},
        "resolution": {k: float(v) for k, v in sol.resolution.items()},
    }
    add_validity(out, V_bound=True, what=f"fsi.{sol.route}")
    if scene is not None and scene.eps is not None and scene.wants("validity"):
        from harmonic.validity import indicators

        # the small-strain indicators, for comparison; no warning: this is the finite-deformation answer
        out["validity"] = indicators(sol.alpha, sol.eps)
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
    return [{"theta": float(t), "z": float(z[i]), "rho": float(rho[i]), "u_z": float(z[i] - a * np.cos(t)),
             "u_rho": float(rho[i] - a * np.sin(t)), "t_z": float(tz[i]), "t_rho": float(tr[i]),
             "z_prediction": float(zp[i]), "rho_prediction": float(rp[i])} for i, t in enumerate(th)]


def failure(err, scene: Scene) -> dict[str, Any]:
    """The JSON of a :class:`harmonic.exceptions.ContinuationError`: the cause, the last eps
    reached and the converged solution there (``last_converged``, or null)."""
    last = err.last_converged
    return json_ready({"method": scene.method, "alpha": scene.alpha, "eps": scene.eps, "converged": False,
                       "error": str(err).splitlines()[0], "cause": err.cause, "eps_reached": err.eps_reached,
                       "last_converged": None if last is None else json_ready(solution_json(last))})
