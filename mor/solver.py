"""Method of reflections for a rigid sphere on the axis of a tube (Chapter 2, Appendix A).

>>> from mor import solve
>>> s = solve(alpha=0.6, force=0.0, tol=1e-10)
>>> round(s.V, 6)
0.776513

The leading-order fluid problem (2.38)-(2.42) is the rigid sphere in Poiseuille flow with
sliding walls; by linearity it splits into the unit problems P (Poiseuille past the fixed
sphere, background (2.60) with V = 0) and T (the sphere translating at +1: background and
wall at -e_z).  Each is solved on the even Sampson modes ``n = 2, 4, ..., 2N`` with the
exact wall operator.  ``N`` is chosen from ``tol`` and ``alpha`` and checked by a finer
solve; surface tractions converge about half as fast in ``N`` as K and D, so the traction
and everything built on it (deformation, stresses, first-order problem) use their own,
larger truncation, computed when first asked for.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from harmonic import faxen, settings, validate
from harmonic.coating_validity import assess_result
from harmonic.exceptions import ParameterError
from harmonic.particle import CoatedCell, Sphere, Spheroid, describe
from harmonic.refine import Refinement

from . import reflections as refl
from . import rigid, wall
from .result import MorSolution, Reflections, _b2_functional, _b2_scale
from .truncation import EPS, converge, difference, finer, predicted_modes


def solve(
    alpha: float | Sphere | CoatedCell,
    force: float | None = None,
    *,
    velocity: float | None = None,
    tol: float | None = None,
    modes: int | None = None,
    alpha0: float | None = None,
    darcy: float | None = None,
    slip: float | None = None,
    poisson: float | None = None,
    strategy: str = "direct",
    reflection_rule: str = "tail",
    max_reflections: int | None = None,
    allow_unconverged: bool = False,
) -> MorSolution:
    """Leading-order solution for a sphere of radius ``alpha`` on the tube axis.

    The particle is a description of :mod:`harmonic.particle` -- :class:`~harmonic.particle.Sphere`
    (rigid; an elastic particle is rigid at leading order, Chapter 2) or
    :class:`~harmonic.particle.CoatedCell` (a hydrogel-coated cell with an impermeable core,
    Chapter 4 (4.57)-(4.76)) -- or, in the short form, its radius and keywords: coated
    exactly when ``darcy`` is given.

    Parameters
    ----------
    alpha : float or Sphere or CoatedCell
        Sphere radius over tube radius, in (0, 1), or the particle's description.
    force : float, optional
        Axial body force per unit volume, in units of ``mu V0 / rho0**2`` (2.16); default 0.
    velocity : float, optional
        The inverse problem: prescribe the particle velocity ``V`` instead of ``force``; the
        body force that produces it is then ``result.force`` (from (2.46)).
    tol : float, optional
        Tolerance in (0, 0.1] (default ``harmonic.settings``): bounds K, D relative, V and
        dP+ against the magnitudes of their parts (:func:`harmonic.refine.normalised`).
    modes : int, optional
        Fix the number of even modes ``N >= 1`` instead of choosing it from ``tol``.
    strategy : {"direct", "reflections"}
        "direct": the j -> infinity limit by one dense solve (default).  "reflections":
        sum the reflection loop (2.59)-(2.64) until ``reflection_rule`` is met; K and D
        are then the truncated sums (slow near contact, where the rate tends to 1).
    reflection_rule : {"tail", "seed"}
        Stopping rule of the loop: "seed" is A.4's (latest contribution below ``tol``
        times the total); "tail" bounds the geometric remainder instead.
    max_reflections : int, optional
        Cap on the loop under ``strategy="reflections"`` (default from ``harmonic.settings``).
    allow_unconverged : bool
        Return a result flagged ``converged=False`` instead of raising
        :class:`~harmonic.exceptions.ConvergenceError`.
    alpha0, darcy, slip, poisson : float, optional
        Short form of :class:`~harmonic.particle.CoatedCell`: core radius in ``[0, alpha)``
        (default 0), Darcy number ``kappa_0 / rho_0**2 >= 0`` (4.10), Beavers-Joseph slip
        ``gamma`` (default inf = no slip; the effective slip is ``gamma / sqrt(darcy)`` on
        the tube radius), Poisson's ratio of the skeleton in ``[0, 1/2]`` (default 0.25,
        deformation only).

    Raises
    ------
    ParameterError
        For ``alpha`` outside (0, 1), non-finite numbers, ``tol`` outside (0, 0.1], ``modes < 1``,
        coating parameters outside their ranges, a body force on a coated particle, or a
        description mor does not solve (spheroids and general bodies: use :func:`bie.solve`).
    ConvergenceError
        When ``tol`` is not reached within the mode (or reflection) cap.
    """
    t0 = time.perf_counter()
    particle = _particle(alpha, alpha0, darcy, slip, poisson)
    force, velocity, tol, strategy, reflection_rule = _check_inputs(particle, force, velocity, tol, strategy,
                                                                    reflection_rule)
    if particle.alpha < faxen.SMALL_ALPHA:
        return _small_alpha(particle, force, velocity, tol, strategy, reflection_rule, t0)
    cap_modes, modes, cap_refl = _caps(modes, max_reflections)
    r = _truncations(particle, force, velocity, tol, modes, cap_modes, strategy, allow_unconverged)
    loop = None
    if strategy == "reflections":
        r, K, D, loop = _reflection_sums(r, tol, cap_refl, reflection_rule)
    else:
        K, D = r.solution.K, r.solution.D
    result = _result(particle, r, K, D, force, velocity, tol, strategy, reflection_rule, cap_refl,
                     allow_unconverged, loop, t0)
    if not r.converged:
        r.check(result, allow_unconverged, "mor", f"alpha={particle.alpha!r}", f"{r.solution.N} modes, cap {cap_modes}")
    if particle.coated:
        result.model_validity = assess_result(result, gap=1.0 - particle.alpha, what="mor")
    return result


def _caps(modes: int | None, max_reflections: int | None) -> tuple[int, int | None, int]:
    """The mode cap (settings, and the moment table's reach), a fixed ``modes`` within it,
    and the reflection cap."""
    opts = settings.current()
    cap_modes = min(opts.max_modes, wall.max_modes())
    if modes is not None:
        modes = validate.integer("modes", modes, 1, cap_modes)
    cap_refl = validate.integer(
        "max_reflections", opts.max_reflections if max_reflections is None else max_reflections, 1)
    return cap_modes, modes, cap_refl


def _truncations(particle, force, velocity, tol, modes, cap_modes, strategy, allow_unconverged) -> Refinement:
    """The truncations ``N, N + N/4, ...`` under the refinement driver, the first pair of a
    rigid sphere from the fast path (:mod:`mor.rigid`)."""
    alpha = particle.alpha
    n0 = modes if modes is not None else min(predicted_modes(alpha, tol), cap_modes)
    known = _rigid_pair(particle, n0, cap_modes, tol) if modes is None and strategy == "direct" else {}
    response = particle.response() if particle.coated else None   # None: the rigid sphere
    return converge(alpha, n0, tol, cap_modes, difference(force, velocity), modes is not None,
                    response, best_effort=allow_unconverged, known=known)


def _result(particle, r: Refinement, K, D, force, velocity, tol, strategy, rule, cap_refl, allow_unconverged,
            loop, t0) -> MorSolution:
    """V (2.46), the inverse problem's body force and dP+ (4.5) from K, D and the unit drops."""
    ms, alpha = r.solution, particle.alpha
    if velocity is not None:
        force = faxen.body_force(D, K, alpha, velocity)
    V, v_hat, v_tilde = faxen.velocity(D, K, alpha, force)
    pp, pt = ms.pressure_drops
    return MorSolution(
        alpha=alpha, force=force, tol=tol, K=K, D=D, V=V, V_hat=v_hat, V_tilde=v_tilde,
        dP_extra=pp + V * pt, converged=r.converged, error_estimate=float(r.estimate), modes=ms.N,
        strategy=strategy, elapsed_s=time.perf_counter() - t0,
        modal=ms, reflection_rule=rule, max_reflections=cap_refl,
        allow_unconverged=allow_unconverged, _loop=loop, poisson=getattr(particle, "poisson", 0.25),
        estimates=dict(r.estimates), description=particle,
    )


def _rigid_pair(particle, n0: int, cap: int, tol: float) -> dict:
    """The first two truncations of a rigid sphere at once (:func:`mor.rigid.pair`: one wall
    matrix, no Python-level overhead per mode), when their rounding bound allows ``tol``."""
    if particle.coated:
        return {}
    nf = finer(n0, cap)
    if nf <= n0:
        return {}
    levels = rigid.levels(particle.alpha, n0, nf)
    return levels if levels[nf].rounding <= tol / 8 else {}


def _small_alpha(particle, force, velocity, tol, strategy, rule, t0) -> MorSolution:
    """The point-particle limit below ``harmonic.faxen.SMALL_ALPHA`` (exact to rounding; the
    modal algebra would underflow there: ``alpha**3`` scales the stresses)."""
    a = particle.alpha
    if particle.coated:
        raise ParameterError(f"alpha must be >= {faxen.SMALL_ALPHA:g} for a coated cell, got {a!r}")
    lim = faxen.small_alpha_limit(a, force, velocity)
    if not all(math.isfinite(v) for v in lim.values()):
        raise ParameterError(f"velocity: the body force that moves a sphere of radius {a:g} at V = {velocity!r} "
                             "overflows (it scales like 1 / alpha^2)")
    est = max(8 * EPS, 2.2 * a)  # the neglected wall term 2.1044 alpha
    keys = ("K", "D", "dP_extra") + (("force",) if velocity is not None else ("V",))
    return MorSolution(
        alpha=a, force=lim["force"], tol=tol, K=lim["K"], D=lim["D"], V=lim["V"], V_hat=lim["V_hat"],
        V_tilde=lim["V_tilde"], dP_extra=lim["dP_extra"], converged=est <= tol, error_estimate=est, modes=0,
        strategy="small-alpha limit" if strategy == "direct" else strategy,
        elapsed_s=time.perf_counter() - t0, modal=None, reflection_rule=rule, estimates=dict.fromkeys(keys, est),
        description=particle)


def _particle(alpha, alpha0, darcy, slip, poisson) -> Sphere | CoatedCell:
    """The description (:func:`harmonic.particle.describe`); mor solves spheres only."""
    if type(alpha) is float and alpha0 is None and darcy is None and slip is None and poisson is None:
        return Sphere(alpha)                                          # describe's plain-radius case
    p = describe(alpha, alpha0=alpha0, darcy=darcy, slip=slip, poisson=poisson)
    if isinstance(p, Spheroid) and p.aspect == 1.0:
        p = Sphere(p.alpha)
    if not isinstance(p, (Sphere, CoatedCell)):
        raise ParameterError(f"particle: mor solves spheres (rigid or coated), got {p!r}; use bie.solve")
    return p


def _check_inputs(particle, force, velocity, tol, strategy, rule):
    """Validated ``force, velocity, tol, strategy, reflection_rule``."""
    if force is not None and velocity is not None:
        raise ParameterError("give either force or velocity, not both")
    force = 0.0 if force is None else validate.real("force", force)
    velocity = None if velocity is None else validate.real("velocity", velocity)
    tol = validate.tolerance(settings.current().tol if tol is None else tol)
    if strategy not in ("direct", "reflections"):
        raise ParameterError(f"strategy must be 'direct' or 'reflections', got {strategy!r}")
    if rule not in ("tail", "seed"):
        raise ParameterError(f"reflection_rule must be 'tail' or 'seed', got {rule!r}")
    if particle.coated and (force != 0.0 or velocity is not None):
        raise ParameterError("force/velocity: a coated particle is force free in this model "
                             "(Chapter 4); use force = 0")
    return force, velocity, tol, strategy, rule


def _reflection_sums(r: Refinement, tol: float, cap: int, rule: str):
    """K, D as the truncated sums of the reflection loop (``strategy="reflections"``); the
    loop's geometric tail joins the estimate, and a loop cut at ``cap`` is not converged."""
    ms = r.solution
    budget = max(tol - max(r.estimates.get("K", 0.0), r.estimates.get("D", 0.0)), 0.5 * tol)
    series = refl.reflect(ms.S, ms.W, ms.y0, _b2_functional(ms.N), budget, cap, rule)
    contrib = series.contributions * _b2_scale(ms.alpha)
    D, K = contrib.sum(axis=0)
    loop = Reflections(series.reflections if series.converged else np.inf, series.rate,
                       contrib, series.converged, rule)
    tail = np.abs(series.tail * _b2_scale(ms.alpha)) / np.abs([D, K])
    est = dict(r.estimates)
    est["D"] = est.get("D", 0.0) + (float(tail[0]) if series.converged else np.inf)
    est["K"] = est.get("K", 0.0) + (float(tail[1]) if series.converged else np.inf)
    e = max(est.values())
    reason = r.reason if series.converged else f"the loop reached {cap} reflections"
    r = dataclasses.replace(r, estimate=e, estimates=est, converged=bool(e <= tol), reason=reason)
    return r, float(K), float(D), loop


def critical_forces(alphas, *, tol: float | None = None, theta: float = 0.0) -> np.ndarray:
    """``f*(alpha)`` with ``u_r^(0)(alpha, theta) = 0`` for each radius (Fig 2.9's green line).

    Above the line (``f > f*``) the particle is a bullet pointing downstream
    (``u_r(alpha, 0) > 0``), below it a bullet pointing upstream.
    """
    alphas = validate.reals("alphas", alphas)
    return np.array([solve(float(a), tol=tol).critical_force(theta) for a in alphas])
