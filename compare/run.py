"""Run a scene with its method and collect exactly the requested outputs (JSON-ready).

:func:`run` looks the scene's method up in the registry (:mod:`harmonic.methods`; the
built-in methods are registered by :mod:`compare.methods`) and calls its runner.  The
pieces every runner shares live here: strict-JSON values (:func:`json_ready`), the validity
block (:func:`add_validity`), the sample rows (:func:`sample_rows`), the dimensional block
(:func:`physical_block`) and the unconverged error (:func:`unconverged`).  The ``auto`` rule
is here too.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from harmonic import methods
from harmonic.scene import Scene


def run(scene: Scene, *, allow_unconverged: bool = False, startup: bool = False) -> dict[str, Any]:
    """Solve ``scene`` and return a dict with the JSON contract of ``tubeflow solve --json``.

    ``elapsed_s`` is the solve and its requested outputs alone (the method's ``prepare`` --
    imports, tables, bie's kernels -- runs before its clock starts); ``startup=True`` adds
    ``startup_s``, the time from the process start to the solve (interpreter, imports, tables,
    kernels).

    Always present: ``method, alpha, force, K, D, V, dP_extra, converged, error_estimate,
    reflections, modes, elapsed_s`` (``reflections`` is null when not requested).  With
    ``samples``: ``samples = [{"theta", "u_r"}, ...]`` (leading-order, eps-free ``u_r^(0)``).
    The keys of each method are listed in the README (tests/test_readme.py keeps them in step).
    """
    method = methods.get(scene.method)
    if method.prepare is not None:
        method.prepare()
    age = _process_age() if startup else None
    out = _run(scene, allow_unconverged)
    if startup:
        out["startup_s"] = age
    return out


def _run(scene: Scene, allow_unconverged: bool) -> dict[str, Any]:
    """The method's runner, timed from here."""
    t0 = time.perf_counter()
    return methods.get(scene.method).run(scene, allow_unconverged, t0)


def _process_age() -> float | None:
    """Seconds since this process started (Linux: /proc; elsewhere None)."""
    import os

    try:
        with open("/proc/self/stat") as f:
            ticks = int(f.read().rsplit(")", 1)[1].split()[19])
        with open("/proc/uptime") as f:
            up = float(f.read().split()[0])
        return max(0.0, up - ticks / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError, AttributeError):
        return None


def _num(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def json_ready(out: dict[str, Any]) -> dict[str, Any]:
    """Strict-JSON values: non-finite floats (also in nested blocks) become null."""
    def clean(v):
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        return _num(v) if isinstance(v, float) else v
    return clean(out)


def add_validity(out: dict[str, Any], mv=None, sphere=None, *, gap: float | None = None, V_bound: bool = True,
              what: str = "result") -> None:
    """Add ``valid``, ``validity_reasons``, ``bounds`` (and ``coating_validity`` for a coated
    particle) to ``out``: the solver's own :class:`~harmonic.coating_validity.ModelValidity`
    ``mv``, or one assessed here from ``out`` (one place: :mod:`harmonic.coating_validity`)."""
    from harmonic.coating_validity import assess

    if mv is None:
        force_free = V_bound and out.get("force") == 0.0
        mv = assess(sphere, K=out.get("K"), D=out.get("D"), V=out.get("V") if V_bound else None,
                    force_free=force_free, gap=gap, estimate=out.get("error_estimate") or 0.0, what=what)
    out["valid"] = mv.valid
    out["validity_reasons"] = list(mv.reasons)
    out["bounds"] = dict(mv.bounds)
    if mv.coating is not None:
        out["coating_validity"] = dict(mv.coating)


def sample_rows(scene: Scene, s, traction) -> list[dict[str, float]]:
    """The JSON ``samples``: ``theta`` (and ``phi`` for a coated cell), ``u_r`` (and ``u_r_inner``),
    ``sigma_rr, sigma_rtheta`` when "traction" is requested (``traction(theta) -> (rr, rt)``)."""
    th = np.asarray(scene.samples)
    rows = [{"theta": float(t)} for t in th]
    if scene.coated:
        for row, ph in zip(rows, scene.sample_phi):
            row["phi"] = float(ph)
    for row, u in zip(rows, s.surface_displacement(th)):
        row["u_r"] = float(u)
    if scene.coated:
        for row, u in zip(rows, s.surface_displacement(th, which="inner")):
            row["u_r_inner"] = float(u)
    if scene.wants("traction"):
        rr, rt = traction(th)
        for row, a, b in zip(rows, rr, rt):
            row["sigma_rr"], row["sigma_rtheta"] = float(a), float(b)
    return rows


def unconverged(method: str, scene: Scene, estimate: float, why: str, out: dict[str, Any]):
    from harmonic.exceptions import ConvergenceError

    return ConvergenceError(f"{method}: tol={scene.tol:g} not reached at alpha={scene.alpha!r}: {why}; "
                            "pass allow_unconverged=True to get the result", estimate, scene.tol, out)


def _run_auto(scene: Scene, allow_unconverged: bool, t0: float) -> dict[str, Any]:
    """``--method auto``: the cheapest method whose error (bound) meets ``tol`` for the scene.

    Order of cost: the small-alpha series (:func:`compare.references.small_alpha_series`, every
    result with a bound) when its bound meets tol; the lubrication composite when its checked
    bound does; the method of reflections; the boundary integrals when the MoR cannot reach tol
    within its mode cap (very close contact) or the shape is not a sphere.
    """
    import dataclasses

    from harmonic.exceptions import ConvergenceError

    from . import references as ref

    if scene.eps:            # finite deformation: never the leading-order answer (compare/run_fsi.py)
        from .run_fsi import run_auto_fsi

        return run_auto_fsi(scene, allow_unconverged, t0)
    a, tol = scene.alpha, scene.tol
    rigid = not scene.coated and scene.shape == "sphere" and scene.flow == "poiseuille"
    wants_fields = any(scene.wants(o) for o in ("traction", "deformation", "critical_force", "first_order",
                                                "residuals", "cell_pressure")) or bool(scene.samples)
    series_bound = ref.small_alpha_error_bound(a)
    lub_bound = float(ref.bungay_brenner_error_bound(a))
    if scene.shape != "sphere":
        choice, reason = "bie", "spheroids are solved by the boundary integrals only"
    elif scene.flow == "shear" or scene.beta != 0.0:
        choice, reason = "unbounded", "shear and off-axis flows are solved by the unbounded framework only"
    elif rigid and not wants_fields and a <= ref.SMALL_ALPHA_MAX and series_bound <= tol:
        choice, reason = "small-alpha", f"the small-alpha series' error bound {series_bound:.1e} <= tol"
    elif rigid and not wants_fields and a <= ref.LUBRICATION_VERIFIED_ALPHA and lub_bound <= tol:
        choice, reason = "lubrication", f"Bungay-Brenner's error bound {lub_bound:.1e} <= tol"
    else:
        choice, reason = "mor", "the method of reflections meets tol at the lowest cost"
    if choice == "small-alpha":
        out = _small_alpha(scene, t0)
    else:
        sc = dataclasses.replace(scene, method=choice, force_method=False,
                                 variant=("green" if choice == "bie" else None))
        try:
            out = _run(sc, False)
        except ConvergenceError as e:
            if choice != "mor":
                raise
            choice = "bie"
            reason = f"the method of reflections cannot reach tol ({str(e).splitlines()[0][:80]}...)"
            out = _run(dataclasses.replace(sc, method="bie", variant="green"), allow_unconverged)
    out["choice"] = choice
    out["reason"] = reason
    out["method"] = "auto"
    return out


def _small_alpha(scene: Scene, t0: float) -> dict[str, Any]:
    """The rigid sphere from the small-alpha series (:func:`compare.references.small_alpha_series`):
    every result with the series' error bound (body force or prescribed velocity included)."""
    from . import references as ref

    a = scene.alpha
    s0 = ref.small_alpha_series(a, 0.0)
    f = scene.force if scene.velocity is None else 9.0 * s0.K * (scene.velocity - s0.V_hat) / (2.0 * a**2)
    s = ref.small_alpha_series(a, f)
    out: dict[str, Any] = {
        "method": "small-alpha", "alpha": a, "force": f, "tol": scene.tol,
        "K": s.K, "D": s.D, "V": s.V, "V_hat": s.V_hat, "V_tilde": s.V_tilde, "dP_extra": s.dP_extra,
        "converged": bool(s.error_bound <= scene.tol), "error_estimate": s.error_bound,
        "reflections": None, "modes": None,
        "source": "small-alpha series: Faxen's coefficients, dP+ by the reciprocal theorem",
    }
    add_validity(out, V_bound=scene.velocity is None, what="small-alpha series")
    out["elapsed_s"] = time.perf_counter() - t0
    return json_ready(out)


def physical_block(scene: Scene, out: dict[str, Any]) -> dict[str, Any]:
    """Dimensional results (SI) from the scene's physical inputs: the scales are ``V0``
    (velocities), ``mu V0 / rho0`` (stresses, pressures), ``eps rho0`` (displacements)."""
    mu, V0, rho0 = scene.viscosity, scene.speed, scene.tube_radius
    stress = mu * V0 / rho0
    block: dict[str, Any] = {"eps": scene.eps, "stress_scale_Pa": stress, "velocity_scale_m_per_s": V0,
                             "displacement_scale_m": scene.eps * rho0}
    if out.get("V") is not None:
        block["V_m_per_s"] = out["V"] * V0
    if out.get("dP_extra") is not None:
        block["dP_extra_Pa"] = out["dP_extra"] * stress
    if out.get("cell_pressure") is not None:
        block["cell_pressure_Pa"] = out["cell_pressure"] * stress
    if out.get("force") is not None:
        block["body_force_N_per_m3"] = out["force"] * mu * V0 / rho0**2
    return block
