"""The hydrogel-coated cell at finite deformation (the seed's Chapter 4 ALE model, Section 4.4.2).

:func:`solve` continues the discrete problem :class:`fsi.coated_model.CoatedModel` in eps from
the linear eps = 0 problem (the leading-order one, i.e. the coated cell of the method of
reflections on the same mesh) with :mod:`fsi.continuation`'s ramp-and-retry, then raises the
polynomial order on the same mesh under :func:`harmonic.refine.refine` (the one refinement
driver: estimate, stall rule, ConvergenceError) until V and the surfaces meet their
tolerances.  The result is a :class:`CoatedSolution` (an :class:`fsi.result.FsiSolution` with
the cell's pressure and surface, the coating's Darcy fields and the aspect ratio) with the
coated MoR at the same eps beside it.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

import mor
from harmonic import validate
from harmonic.coating_validity import ModelValidity, assess
from harmonic.exceptions import ParameterError
from harmonic.particle import CoatedCell
from harmonic.refine import refine
from harmonic.validity import ValidityWarning
from harmonic.validity import indicators as validity_indicators

from . import coated_post as post
from .ale import CREASE_STRETCH
from .coated_model import CoatedModel
from .continuation import Ramp, Step
from .mesh import LAMBDA1, Resolution
from .result import FsiSolution, Prediction, Surface


@dataclass
class CoatedSolution(FsiSolution):
    """A finite-deformation coated cell (:class:`~fsi.result.FsiSolution` plus the coating).

    ``surface`` is the outer (coating) surface, ``inner`` the cell's; ``K``, ``D`` are not
    computed here (nan: the frozen factors of a permeable deformed coating are not a route-A
    output).  Extra attributes:

    alpha0, darcy, slip, poisson : the coating's inputs (``alpha`` is ``alpha_1``)
    cell_pressure : p_c (4.85), gauge ``p_f(10, 0) = 0`` as the seed's footnote
    aspect_ratio : ``A_r`` = largest width / axial length of the coated cell (Appendix B.2)
    estimates : per-quantity estimates of the last refinement (V relative; surface, p_c, dP+,
        A_r absolute)
    prediction_inner : ``(z, rho)`` of the cell surface ``alpha0 e_r + eps u^(0)`` (MoR)
    prediction_cell_pressure : the MoR's p_c (4.75)
    darcy_pressure, darcy_flux : callables at reference points of the coating (seed gauge;
        current flux relative to the skeleton)
    validity : :class:`harmonic.coating_validity.ModelValidity` -- the Darcy/Beavers-Joseph
        model's range (Darcy length against the thickness and the deformed gap) and V's bounds
    """

    alpha0: float = 0.0
    darcy: float = 0.0
    slip: float = math.inf
    poisson: float = 0.25
    cell_pressure: float = math.nan
    inner: Surface | None = None
    aspect_ratio: float = math.nan
    estimates: dict[str, float] = field(default_factory=dict)
    prediction_inner: tuple[np.ndarray, np.ndarray] | None = None
    prediction_cell_pressure: float = math.nan
    darcy_pressure: Callable | None = field(default=None, repr=False)
    darcy_flux: Callable | None = field(default=None, repr=False)
    validity: ModelValidity | None = None

    def departures(self) -> dict[str, float]:
        """Departures from the coated MoR at the same eps: V, p_c, and the two surfaces (max
        distance over the samples, tube radii)."""
        out = {"V": abs(self.V - self.prediction.V),
               "outer": float(np.max(np.hypot(self.surface.z - self.prediction.z,
                                              self.surface.rho - self.prediction.rho)))}
        if self.inner is not None and self.prediction_inner is not None:
            z, rho = self.prediction_inner
            out["inner"] = float(np.max(np.hypot(self.inner.z - z, self.inner.rho - rho)))
            out["cell_pressure"] = abs(self.cell_pressure - self.prediction_cell_pressure)
        return out


def resolution_for(tol: float, alpha: float, alpha0: float, eps: float) -> Resolution:
    """Mesh and order expected to meet ``tol`` on V (then checked by raising the order).

    The coating gets at least two and a half elements across its thickness; its rear half,
    where the fluid load dimples it (the seed's Fig 4.7c), is refined with the thin-coating
    strain indicator ``chi = eps / alpha / (1 - alpha0/alpha)^2`` (3.102): ``h_rear =
    h_particle / (1 + 0.7 chi)`` (at alpha = 0.6, alpha0 = 0.4, eps = 0.1: chi = 1.5 and V to
    1e-7 with orders 4-5 instead of 3e-6 on the uniform mesh)."""
    order = 3 if tol >= 1e-4 else 4 if tol >= 1e-7 else 5
    h_particle = min(0.1, 0.25 * (1.0 - alpha), 0.2 * alpha, 0.4 * (alpha - alpha0))
    chi = validity_indicators(alpha, eps, alpha0)["eps_thin_coating"]
    return Resolution(order, 0.5, h_particle, half_length(tol, alpha), h_rear=h_particle / (1.0 + 0.7 * chi))


def half_length(tol: float, alpha: float) -> float:
    """Tube half-length for the coated cell: the cell pressure and dP+ are read from the end
    sections' pressures, where the disturbance has decayed only once, ``~ exp(-LAMBDA1 (L -
    alpha))`` (V sees it there and back, :func:`fsi.mesh.half_length_for`); measured at
    alpha = 0.6, order 5: p_c off the MoR by 3e-6 at L = 2.6, 1e-7 at 3.5, 2e-9 at 4.5."""
    return alpha + math.log(1.0 / tol) / LAMBDA1 + 0.5


def _predict(cell: CoatedCell, eps: float, theta: np.ndarray) -> tuple[Prediction, tuple, float]:
    """The coated MoR at the same eps: V^(0), both surfaces ``alpha_i e_r + eps u^(0)``, p_c (4.75)."""
    s = mor.solve(cell, tol=1e-10)
    rho, z = s.deformed_surface(theta, eps, warn=False)
    pred = Prediction(V=float(s.V), z=z, rho=rho, K=float(s.K), D=float(s.D), dP_extra=float(s.dP_extra))
    inner = None
    if cell.alpha0 > 0:
        rho_i, z_i = s.deformed_surface(theta, eps, warn=False, which="inner")
        inner = (z_i, rho_i)
    return pred, inner, float(s.cell_pressure)


def _result(model: CoatedModel, cell: CoatedCell, *, history: list[Step], tol: float, surface_tol: float,
            theta: np.ndarray, t0: float, estimates: dict[str, float] | None = None,
            warn: bool = False) -> CoatedSolution:
    """Collect the outputs of a converged model."""
    eps = model.eps.Get()
    outer, inner = post.surfaces(model, theta)
    dP, dP_ends = post.extra_pressure_drop(model), post.gauge(model)[0]
    pressure, flux = post.darcy_fields(model)
    pred, pred_inner, pc0 = _predict(cell, eps, theta)
    est = dict(estimates or {})
    e_V, e_s = est.get("V", math.nan), est.get("surface", math.nan)
    sol = CoatedSolution(
        alpha=model.alpha, eps=eps, force=0.0, V=model.V, route="ale", surface=outer, K=math.nan, D=math.nan,
        dP_extra=dP, prediction=pred, history=history, error_estimate=e_V,
        converged=bool(e_V <= tol and e_s <= surface_tol), tol=tol, frame="lab", surface_error=e_s,
        surface_tol=surface_tol, elapsed_s=time.perf_counter() - t0,
        resolution={"order": model.res.order, "h": model.res.h, "h_particle": model.res.h_particle,
                    "h_rear": model.res.h_rear, "half_length": model.res.half_length,
                    "elements": model.mesh.ne, "dofs": model.fes.ndof},
        alpha0=cell.alpha0, darcy=cell.darcy, slip=cell.slip, poisson=cell.poisson,
        cell_pressure=post.cell_pressure(model), inner=inner, aspect_ratio=post.aspect_ratio(outer),
        estimates=est, prediction_inner=pred_inner, prediction_cell_pressure=pc0,
        darcy_pressure=pressure, darcy_flux=flux)
    sol.validity = assess(cell.response(), V=sol.V, gap=1.0 - float(np.max(outer.rho)),
                          estimate=0.0 if math.isnan(e_V) else e_V, warn=warn, what="fsi.coated")
    jmin, jmax, stretch = post.skeleton_extremes(model)
    sol.checks = {
        "force_balance": post.axial_force(model) / (6 * math.pi * model.alpha),
        "mean_axial_displacement": post.mean_axial_displacement(model),
        "min_J": jmin, "max_J": jmax, "min_stretch": stretch,
        "dP_ends": dP_ends - dP,
    }
    if inner is not None:
        sol.checks["cell_volume"] = post.cell_volume(model) / post.cell_volume(model, 0.0) - 1.0
    return sol


def _quantities(model: CoatedModel, theta: np.ndarray) -> dict[str, object]:
    outer, inner = post.surfaces(model, theta)
    pts = [np.stack([outer.z, outer.rho])] + ([np.stack([inner.z, inner.rho])] if inner is not None else [])
    return {"V": model.V, "points": np.concatenate(pts, axis=1), "cell_pressure": post.cell_pressure(model),
            "dP_extra": post.extra_pressure_drop(model), "aspect_ratio": post.aspect_ratio(outer)}


def solve(alpha: float | CoatedCell, eps: float, *, alpha0: float | None = None, darcy: float | None = None,
          slip: float | None = None, poisson: float | None = None, tol: float = 1e-6, surface_tol: float = 1e-4,
          resolution: Resolution | None = None, max_order: int | None = None, control: Ramp | None = None,
          samples: int = 129, allow_unconverged: bool = False,
          start: CoatedSolution | None = None) -> CoatedSolution:
    """A hydrogel-coated cell at finite deformation on the tube axis (Chapter 4's ALE model).

    Parameters
    ----------
    alpha : float or harmonic.particle.CoatedCell
        Coating (outer) radius ``alpha_1`` over the tube radius, in (0, 1), or the description.
    eps : float
        Strain scale ``mu_f V0 / (mu_s rho0)`` (4.1) of the coating's skeleton, > 0.
    alpha0, darcy, slip, poisson : float
        As :func:`mor.solve`'s coated short form: cell radius in ``[0, alpha)`` (0: a poroelastic
        particle), Darcy number ``kappa0 / rho0^2 > 0``, Beavers-Joseph slip ``gamma`` in
        ``[0, inf]`` (default inf, no slip; effective slip ``gamma / sqrt(darcy)``), Poisson
        ratio in ``[0, 1/2]`` (default 0.25).
    tol : float
        Target relative accuracy of V, in (0, 0.1].
    surface_tol : float
        Target accuracy of both surfaces (max over the samples, tube radii), in (0, 0.1].
    resolution : Resolution, optional
        Mesh and starting order (default :func:`resolution_for`).
    max_order : int, optional
        Highest order the refinement may reach (default start + 3).
    control : fsi.continuation.Ramp, optional
        Step control of the continuation in eps.
    samples : int
        Number of reference angles at which the surfaces are reported.
    allow_unconverged : bool
        Return a flagged result instead of raising ConvergenceError.
    start : CoatedSolution, optional
        Warm start (a sweep in eps): a result for the same cell and tolerance; the first order
        keeps its mesh (the rear refinement chosen for its eps) and continues from its converged
        state at its eps (:meth:`~fsi.ale_model.NewtonModel.continue_from`) instead of from
        eps = 0; the order refinement checks the answer as usual.  Ignored when it does not match.

    Raises
    ------
    ParameterError
        Bad input (named).
    ContinuationError
        The continuation stopped before ``eps`` (cause: newton, inversion -- the fluid mesh, or
        the coating crushed against the cell --, contact with the wall); the last converged
        solution is ``err.last_converged``.
    ConvergenceError
        The estimate exceeds ``tol`` or ``surface_tol`` at ``max_order`` (solution on ``err.result``).
    """
    t0 = time.perf_counter()
    cell = alpha if isinstance(alpha, CoatedCell) else CoatedCell(alpha, alpha0, 0.0 if darcy is None else darcy,
                                                                   slip, poisson)
    if not cell.darcy > 0:
        raise ParameterError(f"darcy must be > 0 for the coated cell's ALE model, got {cell.darcy!r} "
                             "(an impermeable particle is fsi.ale's)")
    eps = validate.interval("eps", eps, 0.0, np.inf)
    tol = validate.tolerance(tol)
    surface_tol = validate.tolerance(surface_tol, "surface_tol")
    samples = validate.integer("samples", samples, 9, 4097)
    res = resolution or resolution_for(tol, cell.alpha, cell.alpha0, eps)
    same = (cell.alpha, cell.alpha0, cell.darcy, cell.slip, cell.poisson)      # the cell a warm start needs
    state = getattr(start, "state", None)
    old = state["models"].get(res.order) if isinstance(state, dict) and state.get("route") == "coated" and \
        state.get("key") == same else None
    if old is not None and resolution is None and \
            (old.res.h, old.res.h_particle, old.res.half_length) == (res.h, res.h_particle, res.half_length):
        res = old.res                                 # warm start: the previous point's mesh
    else:
        old = None
    top = validate.integer("max_order", res.order + 3 if max_order is None else max_order, res.order, 10)
    control = control or Ramp()
    theta = np.linspace(0.0, np.pi, samples)
    args = (cell.alpha, cell.alpha0, cell.darcy, cell.slip, cell.poisson)
    history: list[Step] = []

    def finish(model, e):
        model.eps.Set(e)
        return _result(model, cell, history=list(history), tol=tol, surface_tol=surface_tol, theta=theta, t0=t0)

    def continued(model: CoatedModel) -> list[Step]:
        return model.continue_to(eps, control, finish)

    models: dict[int, CoatedModel] = {}

    def solve_order(k: int) -> dict[str, object]:
        if not models and old is not None:
            model = CoatedModel(*args, res, mesh=old.mesh)
            history.extend(model.continue_from(old, eps, control, finish))
        elif not models:
            model = CoatedModel(*args, res)
            history.extend(continued(model))
        else:
            below = models[max(models)]
            model = CoatedModel(*args, Resolution(k, res.h, res.h_particle, res.half_length, res.h_rear),
                                mesh=below.mesh)
            history.extend(model.start_from(below, eps, continued))
        models[k] = model
        return {"order": k, **_quantities(model, theta)}

    scale = surface_tol / tol

    def difference(a, b):
        return {"V": abs(a["V"] - b["V"]) / max(abs(b["V"]), 1e-3),
                "surface": float(np.max(np.hypot(*(a["points"] - b["points"])))) / scale}

    r = refine(solve_order, res.order, lambda k, _s: k + 1 if k < top else None, difference, tol)
    last, partner = r.solution, r.partner
    est = {"V": r.estimates.get("V", math.nan), "surface": r.estimates.get("surface", math.nan) * scale}
    if partner is not None:
        for key in ("cell_pressure", "dP_extra", "aspect_ratio"):
            est[key] = abs(last[key] - partner[key])
    model = models[last["order"]]
    out = _result(model, cell, history=history, tol=tol, surface_tol=surface_tol, theta=theta, t0=t0, estimates=est,
                  warn=True)
    out.resolution["estimate_from_order"] = partner["order"] if partner is not None else math.nan
    out.state = {"route": "coated", "key": same, "models": models}
    if out.checks["min_stretch"] < CREASE_STRETCH:
        warnings.warn(f"fsi.coated: the coating is squeezed to a principal stretch {out.checks['min_stretch']:.3f} "
                      f"< {CREASE_STRETCH} (alpha={cell.alpha!r}, alpha0={cell.alpha0!r}, eps={eps!r}): an "
                      "incompressible neo-Hookean surface creases near 0.65 (a compressible skeleton later), "
                      "so this steady, crease-free answer may not be the physical one",
                      ValidityWarning, stacklevel=2)
    return r.check(out, allow_unconverged, "fsi.coated", f"alpha={cell.alpha!r}, alpha0={cell.alpha0!r}, eps={eps!r}",
                   f"orders {res.order}..{last['order']}, surface estimate {est['surface']:.3g} "
                   f"(surface_tol={surface_tol:g})")


__all__ = ["CoatedSolution", "resolution_for", "solve"]
