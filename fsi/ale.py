"""Route A: the seed's monolithic ALE finite-element model, :func:`solve`.

An incompressible neo-Hookean particle (:mod:`fsi.solid`) on the axis of a tube, steady and
axisymmetric, driven by Poiseuille flow and/or an axial body force; V from the force balance
or prescribed (then the force is found).  The discrete problem is :class:`fsi.ale_model.AleModel`;
here it is continued in eps from the linear eps = 0 problem (:mod:`fsi.continuation`), then
checked by the one refinement driver (:func:`harmonic.refine.refine`) over the polynomial
order on the same mesh: the change is the error estimate, the finer solution is returned.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np

from harmonic import validate
from harmonic.exceptions import ContinuationError, ParameterError
from harmonic.refine import normalised, refine
from harmonic.validity import ValidityWarning

from . import ale_post as post
from .ale_model import FRAMES, AleModel
from .continuation import Ramp, Step
from .mesh import Resolution, resolution_for
from .prediction import predict
from .result import FsiSolution, Surface

#: the highest order the refinement may reach
MAX_ORDER = 8

#: warn below this principal stretch (creasing of a neo-Hookean surface sets in near 0.65;
#: Hong, Zhao & Suo 2009; Biot's linear surface instability at 0.544)
CREASE_STRETCH = 0.7


def _result(model: AleModel, *, history: list[Step], estimate: float, tol: float, theta: np.ndarray,
            t0: float, coarse: Resolution | None = None, surface_error: float = np.nan,
            surface_tol: float = np.nan) -> FsiSolution:
    """Collect the outputs of a converged model into an :class:`FsiSolution`."""
    eps = model.eps.Get()
    surf = post.surface(model, theta)
    K, D = post.frozen_factors(model)
    recip, ends, shift = post.pressure_drops(model)
    pressure, stress = post.bulk(model, shift)
    F = post.axial_force(model)
    vol = 4 / 3 * np.pi * model.alpha**3
    pred = predict(model.alpha, eps, theta, force=model.force_given, velocity=model.velocity_given,
                   poiseuille=model.poiseuille)
    sol = FsiSolution(
        alpha=model.alpha, eps=eps, force=model.force, V=model.V, route="ale", surface=surf, K=K, D=D,
        dP_extra=recip, prediction=pred, history=history, error_estimate=estimate,
        converged=bool(estimate <= tol and surface_error <= surface_tol), tol=tol, frame=model.frame,
        surface_error=surface_error, surface_tol=surface_tol, elapsed_s=time.perf_counter() - t0,
        pressure=pressure, stress=stress,
        resolution={"order": model.res.order, "h": model.res.h, "h_particle": model.res.h_particle,
                    "half_length": model.res.half_length, "elements": model.mesh.ne,
                    "dofs": model.fes.ndof, "estimate_from_order": coarse.order if coarse else np.nan},
    )
    stretch, jdev = post.strain_extremes(model)
    sol.checks = {
        "min_stretch": stretch,
        "max_pointwise_J_deviation": jdev,
        "volume_change": post.volume_change(model),
        "contour_volume": sol.features["volume"] / vol - 1.0,
        "force_balance": (F + model.force * vol) / (6 * np.pi * model.alpha),
        "faxen": model.V - (D / K + 2 * model.alpha**2 * model.force / (9 * K)) if model.poiseuille
        else model.V - 2 * model.alpha**2 * model.force / (9 * K),
        "dP_ends": ends - recip,
    }
    return sol


def solve(alpha: float, eps: float, force: float = 0.0, *, velocity: float | None = None,
          poiseuille: bool = True, tol: float = 1e-6, surface_tol: float = 1e-4, frame: str = "lab",
          resolution: Resolution | None = None,
          control: Ramp | None = None, samples: int = 129, estimate: bool = True,
          allow_unconverged: bool = False, start: FsiSolution | None = None) -> FsiSolution:
    """Finite deformation of an elastic particle on the tube axis by the ALE model (route A).

    Parameters
    ----------
    alpha : float
        Undeformed particle radius over tube radius, in (0, 1).
    eps : float
        Elastic strain scale ``mu_f V0 / (mu_s rho0)`` (the seed's epsilon), > 0.
    force : float
        Axial body force per unit volume f (2.16); ignored if ``velocity`` is given.
    velocity : float, optional
        Prescribe V (lab frame): the body force that holds it is then solved for.
    poiseuille : bool
        Background Poiseuille flow (True) or fluid at rest far away (False, e.g. sedimentation).
    tol : float
        Target relative accuracy of V, in (0, 0.1].
    surface_tol : float
        Target accuracy of the surface (max over the samples, tube radii), in (0, 0.1].  The
        surface near the particle's equator is the first quantity to lose accuracy as eps
        grows (grid-scale interface waves, docs in fsi.ale_model), hence its own tolerance.
    frame : {"lab", "particle"}
        Frame of the boundary conditions (same answer; the particle frame has sliding walls).
    resolution : Resolution, optional
        Mesh and order; default from ``tol`` (:func:`fsi.mesh.resolution_for`).
    control : fsi.continuation.Ramp, optional
        Step control of the continuation in eps.
    samples : int
        Number of reference angles at which the surface is reported.
    estimate : bool
        Check the answer with the refinement driver :func:`harmonic.refine.refine` over the
        polynomial order on the same mesh (one order higher, more while the estimate exceeds
        the tolerances, at most three); the finest solution is returned, or -- when
        ``resolution`` is given -- that one with the estimate ``2 d``.  False: one solve,
        estimate nan, converged False.
    allow_unconverged : bool
        Return a result with ``converged=False`` instead of raising ConvergenceError.
    start : FsiSolution, optional
        Warm start (a sweep in eps): a route-A result of the same particle, drive and mesh; the
        first order continues from its converged state at its eps (:meth:`~fsi.ale_model.
        NewtonModel.continue_from`) instead of from eps = 0 -- the same discrete problem, so
        the same answer to the Newton tolerance.  Ignored when it does not match.

    Raises
    ------
    ParameterError
        Bad input (named).
    ContinuationError
        The continuation stopped before ``eps`` (cause: newton, inversion, contact); the last
        converged solution is ``err.last_converged``.
    ConvergenceError
        The error estimate exceeds ``tol`` (the solution is ``err.result``).
    """
    t0 = time.perf_counter()
    alpha = validate.interval("alpha", alpha, 0.0, 1.0)
    eps = validate.interval("eps", eps, 0.0, np.inf)
    tol = validate.tolerance(tol)
    surface_tol = validate.tolerance(surface_tol, "surface_tol")
    if velocity is not None:
        velocity = validate.real("velocity", velocity)
    force = validate.real("force", force)
    if frame not in FRAMES:
        raise ParameterError(f"frame must be one of {FRAMES}, got {frame!r}")
    samples = validate.integer("samples", samples, 9, 4097)
    if not poiseuille and velocity is None and force == 0.0:
        raise ParameterError("force: without Poiseuille flow a force-free particle does not move; give force != 0")
    control = control or Ramp()
    res = resolution or resolution_for(tol, alpha, eps)
    theta = np.linspace(0.0, np.pi, samples)
    opts = dict(force=force, velocity=velocity, poiseuille=poiseuille, frame=frame)

    models: list[AleModel] = []
    history: list[Step] = []
    key = (alpha, force, velocity, poiseuille, frame)
    warm = start.state.get("models", {}) if isinstance(getattr(start, "state", None), dict) and \
        start.state.get("route") == "ale" and start.state.get("key") == key else {}

    def finish(model, e):
        model.eps.Set(e)
        return _result(model, history=list(history), estimate=np.nan, tol=tol, theta=theta, t0=t0)

    def solve_order(k: int) -> _Level:
        """Route A at order k on the shared mesh: continued from eps = 0 (or from ``start``) at
        the first order, started from the previous order's solution (one Newton solve) after that."""
        prev = models[-1] if models else None
        rk = Resolution(k, res.h, res.h_particle, res.half_length)
        old = warm.get(k)
        old = old if prev is None and old is not None and old.res == rk else None
        model = AleModel(alpha, rk, mesh=prev.mesh if prev else old.mesh if old else None, **opts)
        if old is not None:          # warm start: continue the previous point's solution in eps
            history.extend(model.continue_from(old, eps, control, finish))
        elif prev is None:
            history.extend(model.continue_to(eps, control, finish))
        else:
            history.extend(model.start_from(prev, eps, lambda m: m.continue_to(eps, control, finish)))
        models.append(model)
        return _Level(model, model.number, post.surface(model, theta))

    def difference(a: _Level, b: _Level) -> dict[str, float]:
        dx = float(np.max(np.hypot(a.surface.z - b.surface.z, a.surface.rho - b.surface.rho)))
        # V (or f when V is prescribed) relative; the surface in units of its own tolerance
        return {"V": normalised(a.number - b.number, b.number, 1e-12), "surface": dx * tol / surface_tol}

    if not estimate:
        level = solve_order(res.order)
        out = _result(level.model, history=history, estimate=np.nan, tol=tol, theta=theta, t0=t0)
        out.state = {"route": "ale", "key": key, "models": {m.res.order: m for m in models}}
        return out
    r = refine(solve_order, res.order, lambda k, _: k + 1 if k < min(res.order + 3, MAX_ORDER) else None,
               difference, tol, fixed=resolution is not None)
    model = r.solution.model
    model.mesh.Curve(model.res.order)                    # the finer order may have re-curved it
    out = _result(model, history=history, estimate=r.estimates["V"], tol=tol, theta=theta, t0=t0,
                  coarse=r.partner.model.res if r.partner is not None else None,
                  surface_error=r.estimates["surface"] * surface_tol / tol, surface_tol=surface_tol)
    out.state = {"route": "ale", "key": key, "models": {m.res.order: m for m in models}}
    if out.checks["min_stretch"] < CREASE_STRETCH:
        warnings.warn(f"fsi.ale: the particle is squeezed to a principal stretch {out.checks['min_stretch']:.3f} "
                      f"< {CREASE_STRETCH} (alpha={alpha:g}, eps={eps:g}): a neo-Hookean surface creases near "
                      f"0.65, so this steady, crease-free answer may not be the physical one", ValidityWarning,
                      stacklevel=2)
    return r.check(out, allow_unconverged, "fsi.ale", f"alpha={alpha:g}, eps={eps:g}",
                   f"order {model.res.order} on {model.mesh.ne} elements")


@dataclass(frozen=True)
class _Level:
    """One order's solution for the refinement driver: the model, its number unknown (V, or f
    when V is prescribed) and its sampled surface."""

    model: AleModel
    number: float
    surface: Surface


__all__ = ["solve", "ContinuationError"]
