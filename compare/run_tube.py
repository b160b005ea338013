"""Runners of the two tube routes for a scene: ``mor`` and ``bie`` (registered in
:mod:`compare.methods`)."""

from __future__ import annotations

import math
import time
from typing import Any

from harmonic.scene import Scene

from .run import add_validity, json_ready, physical_block, sample_rows


def run_mor(scene: Scene, allow_unconverged: bool, t0: float) -> dict[str, Any]:
    """``--method mor``: the method of reflections."""
    from mor import solve

    kw = {"tol": scene.tol, "allow_unconverged": allow_unconverged}
    if scene.coated:
        kw.update(alpha0=scene.alpha0, darcy=scene.darcy, slip=scene.slip, poisson=scene.poisson)
    if scene.velocity is None:
        s = solve(scene.alpha, scene.force, **kw)
    else:
        s = solve(scene.alpha, velocity=scene.velocity, **kw)
    out: dict[str, Any] = {
        "method": scene.method,
        "alpha": scene.alpha,
        "force": s.force,
        "tol": scene.tol,
        "K": s.K,
        "D": s.D,
        "V": s.V,
        "V_hat": s.V_hat,
        "V_tilde": s.V_tilde,
        "dP_extra": s.dP_extra,
        "converged": bool(s.converged),
        "error_estimate": s.error_estimate,
        "modes": int(s.modes),
        "reflections": None,
    }
    if scene.wants("reflections"):
        r = s.reflection_info
        out["reflections"] = int(r.reflections) if math.isfinite(r.reflections) else None
        out["reflection_rate"] = r.rate
        out["murata"] = {"D": float(r.contributions[0, 0]), "K": float(r.contributions[0, 1])}
    if scene.coated:
        out.update(alpha0=scene.alpha0, darcy=scene.darcy, slip=scene.slip, poisson=scene.poisson,
                   gamma_tilde=s.particle.gamma_tilde)
        out["cell_pressure"] = s.cell_pressure   # cheap: 40 + dP+/2 (4.75)
    add_validity(out, s.model_validity, V_bound=scene.velocity is None, what="mor")
    if scene.wants("residuals"):
        out["residual_sphere"] = s.residual_sphere
        out["residual_wall"] = s.residual_wall
    if scene.wants("critical_force"):
        out["critical_force"] = s.critical_force()
    if scene.wants("first_order"):
        out["V1"] = s.V1
    if scene.eps is not None and (scene.wants("validity") or scene.wants("deformation")):
        from harmonic.validity import check

        out["validity"] = check(s.validity(scene.eps))
    if scene.physical:
        out["physical"] = physical_block(scene, out)
    if scene.samples:
        out["samples"] = sample_rows(scene, s, s.traction)
    out["elapsed_s"] = time.perf_counter() - t0
    return json_ready(out)


def run_bie(scene: Scene, allow_unconverged: bool, t0: float) -> dict[str, Any]:
    """``--method bie``: the boundary-integral route (its own resolution fields); a general body
    of revolution (``--shape curve --curve FILE``) by :func:`bie.solve_curve`."""
    import bie

    if scene.shape == "curve":
        return _run_curve(scene, allow_unconverged, t0)
    kw = {"tol": scene.tol, "allow_unconverged": allow_unconverged, "variant": scene.variant,
          "shape": scene.shape, "aspect": scene.aspect}
    if scene.coated:
        kw.update(alpha0=scene.alpha0, darcy=scene.darcy, slip=scene.slip, poisson=scene.poisson)
    if scene.velocity is None:
        s = bie.solve(scene.alpha, scene.force, **kw)
    else:
        s = bie.solve(scene.alpha, velocity=scene.velocity, **kw)
    out: dict[str, Any] = s.to_dict()
    out.update(reflections=None, modes=None)
    if scene.coated:
        out["cell_pressure"] = s.cell_pressure
    add_validity(out, getattr(s, "model_validity", None), gap=None if scene.variant == "unbounded" else 1 - scene.alpha,
                 V_bound=scene.velocity is None, what="bie")
    if scene.samples:
        def traction(th):
            tr = s.traction(th)
            return tr["f_n"], tr["f_t"]

        out["samples"] = sample_rows(scene, s, traction)
    return _finish(scene, out, t0)


def _finish(scene: Scene, out: dict[str, Any], t0: float) -> dict[str, Any]:
    """bie's validity indicators, dimensional block and elapsed time."""
    if scene.eps is not None and scene.wants("validity"):
        from harmonic.validity import check, indicators

        out["validity"] = check(indicators(out["alpha"], scene.eps, scene.alpha0 if scene.coated else None))
    if scene.physical:
        out["physical"] = physical_block(scene, out)
    out["elapsed_s"] = time.perf_counter() - t0
    return json_ready(out)


def _run_curve(scene: Scene, allow_unconverged: bool, t0: float) -> dict[str, Any]:
    """A rigid body of revolution read from ``scene.curve`` (two columns rho z); ``alpha`` (if
    given) is the radius K and D refer to.  Samples are curve parameters ``t`` in [0, pi] (the
    polar angle for a sphere): the traction there and the point's position."""
    from bie import solve_curve
    from harmonic.curve import GeneratingCurve

    curve = GeneratingCurve.from_file(scene.curve)
    s = solve_curve(curve, scene.force if scene.velocity is None else 0.0, tol=scene.tol, variant=scene.variant,
                    velocity=scene.velocity, alpha=scene.alpha, allow_unconverged=allow_unconverged)
    out: dict[str, Any] = s.to_dict()
    out.update(reflections=None, modes=None, curve_file=scene.curve)
    gap = None if scene.variant == "unbounded" else curve.check_in_tube()
    add_validity(out, getattr(s, "model_validity", None), gap=gap, V_bound=scene.velocity is None, what="bie")
    if scene.samples:
        tr = s.traction(scene.samples)
        out["samples"] = [{"t": float(t), "rho": float(r), "z": float(z), "f_n": float(fn), "f_t": float(ft)}
                          for t, r, z, fn, ft in zip(tr["t"], tr["rho"], tr["z"], tr["f_n"], tr["f_t"])]
    return _finish(scene, out, t0)
