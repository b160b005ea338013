"""Boundary-integral solver for a rigid axisymmetric particle on the axis of a tube.

First-kind single layer (Nystrom on Gauss-Legendre panels of the generating curve): the
flow is ``u(x) = u_background(x) + int G(x, y) q(y) dS(y) / (8 pi)`` with ``q = -f`` the
force density on the fluid (``f`` the traction of the fluid on the particle) and ``G`` the
tube Green's function (variant ``"green"``: only the particle is discretised), the
free-space kernel with the tube wall ``|z| <= L`` and end caps discretised too
(``"wall"``), or the free-space kernel alone (``"unbounded"``).  For a rigid particle the
double layer drops out (the incident flow is regular inside the particle), so on the
particle ``int G q dS / (8 pi) = (particle velocity) - u_background``.  Two unit problems
(docs/bie.md, :mod:`harmonic.axial`):

* ``T``: particle translating at ``+1``, wall at rest, fluid at rest far away (lab frame):
  ``u = e_z`` on the particle, no background;  ``K = -F_T / (6 pi alpha)``;
* ``P``: particle held fixed in Poiseuille flow: ``u = -(1 - rho^2) e_z`` on the particle
  (the disturbance);  ``D = F_P / (6 pi alpha)``;

with ``F`` the axial force of the fluid on the particle and ``alpha`` the equatorial
radius.  Also the reciprocal-theorem route ``D / K = int (1 - rho^2) f_z dS / int f_z dS``
from the T traction alone, the velocity ``V = D/K + vol f/(6 pi alpha K)`` under the body
force ``f`` per unit volume (``= D/K + 2 alpha^2 f/(9K)`` for the sphere, (2.46)), and
``dP+ = (2/pi) int (1 - rho^2) f_z dS`` (4.5) for the flow ``P + V T``.

The resolution (panels, wavenumber grid) is chosen from ``tol``; every result is compared
with a solve on a finer resolution, and the difference (together with the discrepancy
between the direct and the reciprocal ``D``) is the error estimate.
"""

from __future__ import annotations

import time

from harmonic import faxen, validate
from harmonic.exceptions import ParameterError
from harmonic.particle import Body, CoatedCell, Particle, Sphere, describe
from harmonic.particle import Spheroid as SpheroidParticle
from harmonic.refine import Refinement, changes, refine

from .discrete import Discrete, Resolution, initial_resolution, next_resolution, rounding_floor, solve_once
from .geometry import Spheroid
from .result import BieSolution

VARIANTS = ("green", "wall", "unbounded")


def solve(alpha: float | Particle, force: float | None = 0.0, *, tol: float = 1e-9, variant: str = "green",
          shape: str = "sphere", aspect: float = 1.0, allow_unconverged: bool = False,
          velocity: float | None = None, refine: float | None = None,
          wall_length: float | None = None, alpha0: float | None = None, darcy: float | None = None,
          slip: float | None = None, poisson: float | None = None, curve=None):
    """A particle on the tube axis by boundary integrals.

    The particle is a description of :mod:`harmonic.particle` (:class:`~harmonic.particle.Sphere`,
    :class:`~harmonic.particle.Spheroid`, :class:`~harmonic.particle.CoatedCell`,
    :class:`~harmonic.particle.Body`) or, in the short form, ``alpha`` with the keywords
    ``shape, aspect`` (spheroid), ``alpha0, darcy, slip, poisson`` (coated, when ``darcy`` is
    given) or ``shape="curve", curve=`` (general body).

    Parameters
    ----------
    alpha : float or description
        Equatorial radius of the particle over the tube radius, in (0, 1), or the description.
    force : float
        Axial body force per unit volume, in ``mu V0 / rho0^2`` (2.16).
    tol : float
        Tolerance in (0, 0.1] on K, D (relative), V and dP+ (against the magnitudes of their
        parts, :func:`harmonic.refine.normalised`).
    variant : {"green", "wall", "unbounded"}
        Tube Green's function (only the particle discretised; default), discretised wall
        ``|z| <= wall_length`` with end caps and the free-space kernel, or no wall.
    shape : {"sphere", "prolate", "oblate", "curve"}
        Spheroid on the axis; ``aspect`` = axial / equatorial semi-axis (1 for the
        sphere, in (1, 20] prolate, in [0.05, 1) oblate).  ``"curve"``: the body of revolution
        of ``curve`` (a :class:`harmonic.curve.GeneratingCurve`), solved by :mod:`bie.curve`.
    allow_unconverged : bool
        Return a result flagged ``converged=False`` instead of raising ConvergenceError.
    velocity : float, optional
        Prescribe the particle velocity instead of the force (inverse problem); the body
        force that produces it is then ``result.force``.
    refine : float, optional
        Fix the panel refinement factor; the estimate compares with ``1.4 refine``
        (:func:`harmonic.refine.refine`, ``fixed``).
    alpha0, darcy, slip, poisson : optional
        A hydrogel-coated cell (core ``alpha0``, Darcy number on the tube radius, Beavers-Joseph
        ``slip``, Poisson's ratio) when ``darcy`` is given: :func:`bie.coated.solve_coated`
        (sphere; variants "green" and "unbounded"; force free).
    wall_length : float, optional
        Half-length ``L`` of the discretised wall (variant "wall"); default ``a + 6`` with
        ``a`` the particle's axial semi-axis (the disturbance decays like
        ``exp(-4.4663 |z|)``); at least ``a + 3``.  The comparison solve uses ``L + 1``.

    Raises
    ------
    ParameterError
        For inputs out of range (the message names the parameter and its range).
    ConvergenceError
        When ``tol`` is not reached within the resolution cap (1600 particle nodes), or the
        estimate stalls at the rounding level (about ``1e-15 K``, i.e. 1e-10 at alpha = 0.99),
        unless ``allow_unconverged``.
    """
    particle = describe(alpha, alpha0=alpha0, darcy=darcy, slip=slip, poisson=poisson, shape=shape,
                        aspect=aspect, curve=curve)
    from .warmup import ensure_compiled

    ensure_compiled()   # numba kernels: compiled (visibly) before any solve's clock starts
    if particle.alpha < faxen.SMALL_ALPHA:
        # the ring kernels underflow (squared lengths below 1e-300) long before the wall matters
        raise ParameterError(f"alpha must be >= {faxen.SMALL_ALPHA:g} for bie, got {particle.alpha!r}: below it "
                             "the wall changes K, D by less than rounding; mor returns the small-alpha limit")
    if isinstance(particle, CoatedCell):
        return _solve_coated(particle, force, velocity, tol, variant, allow_unconverged)
    if isinstance(particle, Body):
        return _solve_body(particle, force, velocity, tol, variant, refine, allow_unconverged)
    return _solve_rigid(particle, force, velocity, tol, variant, refine, wall_length, allow_unconverged)


def _solve_coated(particle: CoatedCell, force, velocity, tol, variant, allow_unconverged):
    from .coated import solve_coated

    if force not in (0.0, None) or velocity is not None:
        raise ParameterError("force/velocity: a coated particle is force free in this model (Chapter 4)")
    return solve_coated(particle, tol=tol, variant=variant, allow_unconverged=allow_unconverged)


def _solve_body(particle: Body, force, velocity, tol, variant, refine, allow_unconverged):
    try:
        from .curve import solve_curve
    except ImportError:
        raise ParameterError("curve: general bodies of revolution need bie.curve (not installed)") from None
    return solve_curve(particle.curve, force, tol=tol, variant=variant, velocity=velocity, refine=refine,
                       alpha=particle.alpha, allow_unconverged=allow_unconverged)


def _solve_rigid(particle: Sphere | SpheroidParticle, force, velocity, tol, variant, refine, wall_length,
                 allow_unconverged) -> BieSolution:
    """A rigid sphere or spheroid: validate, refine (:func:`_refine`), collect the result."""
    t0 = time.perf_counter()
    alpha = particle.alpha
    if velocity is not None and force not in (0.0, None):
        raise ParameterError("give either force or velocity, not both")
    force = 0.0 if force is None else validate.real("force", force)
    velocity = None if velocity is None else validate.real("velocity", velocity)
    tol = validate.tolerance(tol)
    if variant not in VARIANTS:
        raise ParameterError(f"variant must be one of {VARIANTS}, got {variant!r}")
    body = Spheroid(alpha, alpha * particle.aspect)
    res = _start(tol, body, wall_length, refine)
    r = _refine(body, variant, res, tol, force, velocity, fixed=refine is not None, best_effort=allow_unconverged)
    result = _result(r, particle, variant, force, velocity, tol, allow_unconverged, t0)
    return r.check(result, allow_unconverged, "bie", f"alpha={alpha!r} ({particle.shape}, {variant})",
                   f"{result.nodes} nodes")


def _start(tol: float, body: Spheroid, wall_length: float | None, refine: float | None) -> Resolution:
    """The first resolution: from ``tol`` (:func:`bie.discrete.initial_resolution`), with the
    caller's wall length and fixed refinement factor."""
    res = initial_resolution(tol)
    if wall_length is not None:
        lo = body.a + 3.0
        L = validate.interval(f"wall_length (particle half-length {body.a:g})", wall_length, lo, lo + 27.0,
                              lo_open=False, hi_open=False)
        res = Resolution(res.refine, res.decay, res.w_osc, L - body.a)
    if refine is not None:
        res = Resolution(validate.interval("refine", refine, 0.1, 20.0, lo_open=False, hi_open=False),
                         res.decay, res.w_osc, res.wall_margin)
    return res


def _observe(d: Discrete, force: float, velocity: float | None) -> dict[str, tuple[float, ...]]:
    """The bounded results of one resolution (:func:`harmonic.faxen.observables`); with the
    discretised wall D comes from the reciprocal theorem (no Poiseuille on the caps), without
    a tube there is no extra pressure drop."""
    D = d.D_reciprocal if d.variant == "wall" else d.D
    dP = None if d.variant == "unbounded" else d.dP_unit
    return faxen.observables(D, d.K, d.body.b, force, velocity, dP, d.body.volume)


def _refine(body: Spheroid, variant: str, res: Resolution, tol: float, force: float,
            velocity: float | None, fixed: bool, best_effort: bool = True) -> Refinement:
    """Panels refined by 1.4 (and the wavenumber grid widened) until the results change by
    less than ``tol``; the direct and reciprocal D must agree as well."""

    def difference(a: Discrete, b: Discrete) -> dict[str, float]:
        out = changes(_observe(a, force, velocity), _observe(b, force, velocity))
        out["D_reciprocal"] = max(abs(a.D_reciprocal - b.D_reciprocal), abs(b.D - b.D_reciprocal)) / abs(b.D)
        return out

    def finer(level: Resolution, d: Discrete) -> Resolution | None:
        return next_resolution(body, variant, level, d.panels.size)

    return refine(lambda level: solve_once(body, variant, level), res, finer, difference, tol, fixed=fixed,
                  floor=lambda d: rounding_floor(d.K), best_effort=best_effort)


def _result(r: Refinement, particle: Sphere | SpheroidParticle, variant: str, force: float, velocity: float | None,
            tol: float, allow_unconverged: bool, t0: float) -> BieSolution:
    d: Discrete = r.solution
    body = d.body
    obs = _observe(d, force, velocity)
    K, D = obs["K"][0], obs["D"][0]
    if velocity is not None:
        force = obs["force"][0]
    V, v_hat, v_tilde = faxen.velocity(D, K, body.b, force, body.volume)
    dP = obs.get("dP_extra", (0.0, 0.0, 0.0))
    dP_error = r.estimates.get("dP_extra", 0.0) * (abs(dP[1]) + abs(dP[2]))
    return BieSolution(
        alpha=body.b, aspect=body.a / body.b, shape=particle.shape, variant=variant, force=force, tol=tol,
        K=K, D=D, D_reciprocal=d.D_reciprocal, V=V, V_hat=v_hat, V_tilde=v_tilde,
        dP_extra=dP[0], dP_extra_error=float(dP_error), converged=r.converged,
        error_estimate=float(r.estimate), nodes=d.panels.size, panels=d.panels.npanels,
        elapsed_s=time.perf_counter() - t0, discrete=d, coarse=r.partner, allow_unconverged=allow_unconverged,
        estimates=dict(r.estimates), particle=particle)
