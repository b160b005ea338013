"""The particle models behind a table: the imaged shape of a particle at ``(alpha, eps)``.

* ``linear`` -- the leading-order theory of Chapter 2: the rigid sphere in the tube by the
  method of reflections (mor, exact wall operator) drives the incompressible elastic sphere
  (2.70)-(2.76); the surface is ``alpha e_r + eps u^(0)(theta)`` (2.52) with both displacement
  components.  Linear in ``eps``: one solve per ``alpha`` serves every modulus.
  ``E = 3 mu_s``.
* ``coated`` -- a hydrogel-coated cell or bead (Chapter 4): impermeable core of radius
  ``alpha0 = core_fraction * alpha``, Darcy number ``darcy = kappa_0 / R^2`` (tube units),
  Beavers-Joseph slip ``gamma``, Poisson's ratio ``nu`` of the skeleton; the imaged surface is
  the outer one, (4.73)-(4.76).  Also linear in ``eps``; ``E = 2 (1 + nu) mu_s``.
* ``finite`` -- finite deformation (the fsi package, route B): the neo-Hookean sphere of
  Section 2.5 at each ``(alpha, eps)``, no scaling in ``eps``; :func:`finite_solver` is the
  single switch (``None``, and one clear error, without NGSolve).

A model's :meth:`shapes` returns the generating curves ``(z, rho)`` of the imaged surface for
a vector of ``eps`` (tube units, equispaced polar angle from the front pole), with the
small-strain indicators (2.34), (2.37) (and (3.102) for a coating) at every point.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from harmonic import validate, validity
from harmonic.exceptions import ModelBreakdownWarning, ParameterError
from harmonic.validity import ValidityWarning

N_THETA = 129          # samples pole to pole: spectral contour quadrature to ~1e-13 up to alpha 0.9


@dataclass(frozen=True)
class Shapes:
    """Imaged generating curves of one particle size over a vector of strain parameters.

    Attributes
    ----------
    z, rho : ndarray, shape (len(eps), n)
        Generating curves in tube units (front pole first).
    eps : ndarray
        Strain parameters (2.17) on the tube radius.
    indicators : dict of ndarray
        Small-strain indicators at each ``eps`` (2.34), (2.37), (3.102).
    error_estimate : float
        Relative error estimate of the displacement (the solver's traction estimate).
    flags : tuple of str
        Warnings raised by the solver (e.g. a model breakdown of the coating), points left out.
    estimates : ndarray or None
        Per-``eps`` estimates (non-linear models; NaN where a point is left out).
    eps_reached : float
        The largest ``eps`` the solver reached (``inf``: all of them).
    """

    z: np.ndarray
    rho: np.ndarray
    eps: np.ndarray
    indicators: dict[str, np.ndarray]
    error_estimate: float
    flags: tuple[str, ...] = ()
    estimates: np.ndarray | None = None      # per eps (non-linear models)
    eps_reached: float = math.inf            # the largest eps the solver reached


def _theta(n: int) -> np.ndarray:
    return np.linspace(0.0, np.pi, n)


def surface_curves(alpha, ur: np.ndarray, ut: np.ndarray, eps: np.ndarray,
                   paired: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Generating curves ``alpha e_r + eps (u_r e_r + u_theta e_theta)`` (2.52), ``(z, rho)``.

    ``alpha`` has the batch shape ``S`` (or is a float), ``ur, ut`` shape ``S + (n,)`` at
    equispaced polar angles from the front pole, ``eps`` shape ``(m,)``: the curves have shape
    ``S + (m, n)``.  With ``paired``, ``eps`` has the shape ``S`` (one per size) and the
    curves ``S + (n,)``.
    """
    th = _theta(ur.shape[-1])
    s, c = np.sin(th), np.cos(th)
    e = np.asarray(eps, dtype=float)[..., None]
    a = np.asarray(alpha, dtype=float)[..., None]
    if not paired:
        ur, ut, a = ur[..., None, :], ut[..., None, :], a[..., None]
    r = a + e * ur
    return r * c - e * ut * s, r * s + e * ut * c


def strain_indicators(alpha: float, eps: np.ndarray, alpha0: float | None = None) -> dict[str, np.ndarray]:
    """:func:`harmonic.validity.indicators` for a vector of ``eps`` (they are linear in eps)."""
    unit = validity.indicators(alpha, 1.0, alpha0)
    return {k: v * np.asarray(eps, dtype=float) for k, v in unit.items()}


@dataclass(frozen=True)
class LinearModel:
    """Chapter 2's leading-order elastic sphere (rigid-wall mor + :mod:`harmonic.elastic`)."""

    name: str = field(default="linear", init=False)
    young_per_shear: float = field(default=3.0, init=False)
    linear: bool = field(default=True, init=False)
    default_tol: float = field(default=1e-8, init=False)

    def params(self) -> dict:
        return {"model": "linear", "solid": "incompressible linear elastic sphere, E = 3 mu_s",
                "fluid": "rigid sphere on the tube axis, method of reflections (exact wall operator)",
                "surface": "alpha e_r + eps u^(0) (both components), (2.52)"}

    def displacement(self, alpha: float, tol: float, n: int = N_THETA) -> tuple[np.ndarray, np.ndarray, float, tuple]:
        """``(u_r, u_theta)`` of the surface at ``n`` polar angles, its error estimate, flags."""
        from mor import solve

        s = solve(alpha, tol=tol)
        ur, ut = s.deformation.surface_displacement(_theta(n))
        return ur, ut, max(s.error_estimate, s.traction_error_estimate), ()

    def core(self, alpha: float) -> float | None:
        return None

    def shapes(self, alpha: float, eps: np.ndarray, *, tol: float = 1e-8, n: int = N_THETA) -> Shapes:
        alpha = validate.interval("alpha", alpha, 0.0, 1.0)
        eps = validate.reals("eps", eps)
        ur, ut, est, flags = self.displacement(alpha, tol, n)
        z, rho = surface_curves(alpha, ur, ut, eps)
        return Shapes(z, rho, eps, strain_indicators(alpha, eps, self.core(alpha)), est, flags)


@dataclass(frozen=True)
class CoatedModel(LinearModel):
    """A hydrogel-coated cell (``core_fraction > 0``) or bead (``0``), Chapter 4.

    Parameters
    ----------
    core_fraction : float
        ``alpha0 / alpha`` in ``[0, 1)``: the cell's share of the imaged radius.
    darcy : float
        Darcy number ``kappa_0 / R^2 >= 0`` on the tube radius (4.10).
    slip : float
        Beavers-Joseph slip ``gamma`` (``inf``: no slip).
    poisson : float
        Poisson's ratio of the skeleton in ``[0, 1/2]``.
    """

    core_fraction: float = 0.5
    darcy: float = 1e-3
    slip: float = math.inf
    poisson: float = 0.25
    name: str = field(default="coated", init=False)

    def __post_init__(self) -> None:
        validate.interval("core_fraction", self.core_fraction, 0.0, 1.0, lo_open=False)
        validate.interval("darcy", self.darcy, 0.0, math.inf, lo_open=False)
        nu = validate.interval("poisson", self.poisson, 0.0, 0.5, lo_open=False, hi_open=False)
        if math.isnan(float(self.slip)) or float(self.slip) < 0:
            raise ParameterError(f"slip must lie in [0, inf], got {self.slip!r}")
        object.__setattr__(self, "young_per_shear", 2.0 * (1.0 + nu))

    def params(self) -> dict:
        return {"model": "coated", "core_fraction": self.core_fraction, "darcy": self.darcy,
                "slip": None if math.isinf(self.slip) else self.slip, "poisson": self.poisson,
                "solid": "poroelastic coating on an impermeable cell, E = 2 (1 + nu) mu_s of the skeleton",
                "fluid": "coated sphere on the tube axis, method of reflections (Chapter 4)",
                "surface": "outer (coating) surface, alpha e_r + eps u (both components)",
                "scaling": "darcy is kappa_0 / R^2: rescaling the table to another channel (as dclab does) "
                           "keeps it, i.e. assumes the permeability scales with the channel's area"}

    def core(self, alpha: float) -> float | None:
        return self.core_fraction * alpha

    def displacement(self, alpha, tol, n=N_THETA):
        from mor import solve

        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ModelBreakdownWarning)
            s = solve(alpha, alpha0=self.core(alpha), darcy=self.darcy, slip=self.slip,
                      poisson=self.poisson, tol=tol)
            th = _theta(n)
            ur, ut = s.deformation.displacement(np.full_like(th, alpha), th)
        flags = tuple(sorted({str(w.message).splitlines()[0] for w in caught
                              if issubclass(w.category, ModelBreakdownWarning)}))
        return ur, ut, max(s.error_estimate, s.traction_error_estimate), flags


FINITE_MESSAGE = ("model 'finite' (finite deformation) needs tubeflow's fsi package with NGSolve "
                  "(pip install ngsolve); use --model linear or coated")
FINITE_TOL = 1e-4        # default tolerance of a finite table: route B's estimates sit at 1e-8 .. 1e-5


@dataclass(frozen=True)
class FiniteSweep:
    """One size at finite deformation over increasing strains (what :func:`finite_solver` returns).

    Attributes
    ----------
    z, rho : ndarray, shape (len(eps), n)
        Imaged generating curves at equispaced reference polar angles (front pole first); NaN
        rows where no converged solution exists.
    estimate : ndarray (len(eps),)
        Relative error estimate of the displacement, ``surface_error / max |x - X|`` (fsi's one
        refinement of every resolution), NaN where left out.
    velocity_estimate : ndarray (len(eps),)
        fsi's relative estimate of the particle velocity.
    eps_reached : float
        The largest strain the continuation reached (``inf``: the whole sweep).
    cause : str or None
        What stopped it (``ContinuationError.cause``: newton, contact, inversion, nonfinite).
    flags : tuple of str
        Points left out (beyond the reach, or unconverged) and warnings of the solves.
    """

    z: np.ndarray
    rho: np.ndarray
    estimate: np.ndarray
    velocity_estimate: np.ndarray
    eps_reached: float
    cause: str | None
    flags: tuple[str, ...] = ()


def _per_point_sweep(alpha: float, eps_values, force: float = 0.0, *, tol: float, surface_tol: float,
                     samples: int, allow_unconverged: bool = True):
    """The contract of ``fsi.coupled.sweep`` by public calls: one :func:`fsi.solve` (route B)
    per strain in increasing order -- continued from the previous point where ``fsi.coupled.solve``
    takes ``start=`` (a previous FsiSolution), else from eps = 0 -- stopping at the first strain
    the continuation cannot reach.  Returns ``(solutions, ContinuationError or None)``; a point
    whose refined solve fails after the ramp reached it (fsi.continuation.StepFailure, which
    fsi.solve lets through there) is that exception in the list."""
    import inspect

    import fsi
    from fsi import coupled
    from fsi.continuation import StepFailure

    warm = "start" in inspect.signature(coupled.solve).parameters    # fsi.solve(..., start=previous)
    out, prev = [], None
    for e in eps_values:
        kw = {"start": prev} if warm and prev is not None else {}
        try:
            prev = fsi.solve(alpha, float(e), force, route="coupled", tol=tol, surface_tol=surface_tol,
                             samples=samples, allow_unconverged=allow_unconverged, **kw)
            out.append(prev)
        except fsi.ContinuationError as err:
            return out, err
        except StepFailure as fail:      # the refined solve's iteration failed after the ramp reached e
            out.append(fail)
    return out, None


def _fsi_sweep(alpha: float, eps: np.ndarray, tol: float, n: int = N_THETA) -> FiniteSweep:
    """Route B of :mod:`fsi` (bie on the deformed shape + a neo-Hookean finite-element sphere)
    at the strains ``eps`` (any order; solved in increasing order, each point continued from
    the previous one where fsi offers it -- ``fsi.coupled.sweep``, or ``start=`` on
    ``fsi.coupled.solve`` -- else from eps = 0).

    ``tol`` is the relative tolerance of V and, times ``alpha``, of the surface (tube radii).
    A point fsi does not reach or does not converge is NaN and named in ``flags``: nothing is
    extrapolated."""
    from fsi import coupled

    sweep = getattr(coupled, "sweep", _per_point_sweep)
    eps = np.asarray(eps, dtype=float)
    order = np.argsort(eps)
    m = eps.size
    z, rho = np.full((m, n), np.nan), np.full((m, n), np.nan)
    est, vest = np.full(m, np.nan), np.full(m, np.nan)
    flags = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sols, err = sweep(alpha, eps[order], 0.0, tol=tol, surface_tol=tol * alpha, samples=n,
                          allow_unconverged=True)
    for k, s in zip(order, sols):
        if isinstance(s, Exception):
            flags.append(f"eps = {eps[k]:.4g} left out: fsi's refined solve failed ({s})")
            continue
        if not s.converged:
            flags.append(f"eps = {eps[k]:.4g} left out: unconverged (V estimate {s.error_estimate:.2g}, "
                         f"surface {s.surface_error:.2g} > {tol * alpha:.2g})")
            continue
        sf = s.surface
        z[k], rho[k] = sf.z, sf.rho
        est[k] = s.surface_error / max(float(np.max(np.hypot(sf.u_z, sf.u_rho))), 1e-300)
        vest[k] = s.error_estimate
    reached = math.inf if err is None else float(err.eps_reached)
    if err is not None:
        beyond = eps[order[len(sols):]]
        flags.append(f"eps >= {beyond.min():.4g} left out ({beyond.size} points): fsi's continuation stopped "
                     f"at eps = {reached:.4g} ({err.cause})")
    flags += sorted({f"{w.category.__name__}: {str(w.message).splitlines()[0]}" for w in caught
                     if issubclass(w.category, (ModelBreakdownWarning, ValidityWarning))})
    return FiniteSweep(z, rho, est, vest, reached, None if err is None else err.cause, tuple(flags))


def _continuation(coupled) -> str:
    import inspect

    if hasattr(coupled, "sweep"):
        return "fsi.coupled.sweep (warm-started in eps)"
    if "start" in inspect.signature(coupled.solve).parameters:
        return "fsi.solve per point, each started from the previous eps of its size (start=)"
    return "fsi.solve per point, each continued from eps = 0"


def finite_solver():
    """The switch for ``finite``: the fsi entry point, ``None`` where fsi cannot run (no NGSolve).

    Returns a callable ``(alpha, eps, tol, n) -> FiniteSweep``: the imaged generating curves
    (front pole first, ``n`` equispaced reference polar angles) of the particle at the finite
    strains ``eps``, with their error estimates and the strains fsi did not reach.
    """
    try:
        from fsi.ngs import require

        require()
        import fsi.coupled  # noqa: F401
    except ImportError:
        return None
    return _fsi_sweep


@dataclass(frozen=True)
class FiniteModel:
    """Finite deformation through :mod:`fsi` (see :func:`finite_solver`): one non-linear solve
    per ``(alpha, eps)``, no scaling in ``eps``.

    The particle is the incompressible neo-Hookean sphere of Section 2.5 (``E = 3 mu_s``),
    force free in the Poiseuille flow; the fluid is route B of fsi (bie on the current shape,
    curved high-order finite elements for the solid), the imaged surface its deformed interface
    (both displacement components).  Not linear in ``eps``: a table costs one fsi solve per
    grid point, and points beyond fsi's reach (route B: eps ~ 1.27, 0.41, 0.25 at alpha = 0.2,
    0.6, 0.8) are left out and recorded.
    """

    name: str = field(default="finite", init=False)
    young_per_shear: float = field(default=3.0, init=False)
    linear: bool = field(default=False, init=False)
    default_tol: float = field(default=FINITE_TOL, init=False)

    def __post_init__(self) -> None:
        if finite_solver() is None:
            raise ParameterError(FINITE_MESSAGE)

    def params(self) -> dict:
        from fsi import coupled

        return {"model": "finite", "solid": "incompressible neo-Hookean sphere (2.5), E = 3 mu_s",
                "fluid": "fsi route B: boundary integrals on the deformed shape + finite-element solid "
                         "(NGSolve), force free in the Poiseuille flow",
                "surface": "deformed interface at equispaced reference polar angles (both components)",
                "continuation": _continuation(coupled),
                "tolerance": "relative on V; times alpha on the surface (tube radii)",
                "estimate": "surface_error / max |displacement| per point (one refinement of every "
                            "resolution of route B)"}

    def core(self, alpha: float) -> float | None:
        return None

    def shapes(self, alpha: float, eps: np.ndarray, *, tol: float = FINITE_TOL, n: int = N_THETA) -> Shapes:
        """Imaged curves at the strains ``eps``: NaN rows where fsi does not reach or converge
        (named in ``flags``); ``error_estimate`` the largest of the points' estimates, each in
        ``estimates``."""
        alpha = validate.interval("alpha", alpha, 0.0, 1.0)
        eps = validate.reals("eps", eps)
        if np.any(eps <= 0):
            raise ParameterError("eps must be > 0 for the finite model")
        sw = finite_solver()(alpha, eps, validate.tolerance(tol), n)
        ok = np.isfinite(sw.estimate)
        worst = float(np.max(sw.estimate[ok])) if ok.any() else math.nan     # nan: nothing solved
        return Shapes(sw.z, sw.rho, eps, strain_indicators(alpha, eps), worst, sw.flags, sw.estimate, sw.eps_reached)


MODELS = {"linear": LinearModel, "coated": CoatedModel, "finite": FiniteModel}


def get_model(name: str, **params) -> LinearModel | CoatedModel | FiniteModel:
    """The model ``name`` (``linear``, ``coated``, ``finite``) with its parameters."""
    if name not in MODELS:
        raise ParameterError(f"model must be one of {tuple(MODELS)}, got {name!r}")
    if name != "coated" and params:
        raise ParameterError(f"model {name!r} takes no parameters, got {sorted(params)}")
    return MODELS[name](**params)


def imaged(solution, eps: float, *, n: int = N_THETA, which: str = "outer"):
    """Contour features of any tubeflow result with a deformed surface (``mor.solve``'s, elastic
    or coated) at strain ``eps``: the imaged section through the axis, both displacement
    components, measured spectrally (:func:`harmonic.contour.features`, tube units); a shape
    reaching the wall is refused."""
    from harmonic import contour

    th = _theta(n)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")      # the indicators are the caller's (solution.validity)
        rho, z = solution.deformed_surface(th, eps, which=which)
    return contour.features(z, rho, quadrature="spectral", wall=1.0)
