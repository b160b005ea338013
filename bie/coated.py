"""The hydrogel-coated cell (and poroelastic particle) by boundary integrals (Chapter 4).

The exterior flow is represented by the single layer of :mod:`bie.solver` with the tube's
Green's function; the coating enters only through the shared per-degree closure of
:class:`harmonic.coating.CoatedSphere` (:meth:`~harmonic.coating.CoatedSphere.surface_closure`:
Darcy inflow ``v_r = kappa Lambda_l sigma_rr`` and Beavers-Joseph slip), so no part of the
coating physics is written twice.

Formulation (an exact alternative to the direct formulation with a double layer).  The
particle's surface velocity ``w`` (particle frame) is no longer a rigid motion.  Write it as
a Legendre series, ``w = sum_n [v_r,n P_{n-1} e_r + v_t,n sin(theta) Q_n e_theta]`` (even
``n``, fore-aft symmetry).  For each basis velocity the single layer with that velocity on
the sphere gives a density ``q`` whose jump is ``-q = (sigma_ext - sigma_int) . e_r``, where
the interior flow is the regular Stokes flow inside the sphere with the same surface velocity
-- known in closed form from the Sampson modes of :mod:`harmonic.modes`.  So the exterior
traction of each basis velocity is ``-q + sigma_int . e_r``, projected onto the series with
(A.9)-(A.10) by the panel quadrature.  With the rigid unit problems P and T of
:mod:`bie.solver` (whose densities are the total tractions), the traction is affine in the
unknown coefficients ``(v_r,n, v_t,n)``, and the closure of every degree is a square linear
system for them.  The truncation ``N`` (even degrees ``2 .. 2N``) and the panel resolution
are refined together until the wall factors change by less than ``tol``.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from harmonic import faxen, validate
from harmonic.axial import AxialProblem, Tractions, unit_pressure_drop
from harmonic.coating import CoatedSphere
from harmonic.coating_validity import assess_result
from harmonic.exceptions import ParameterError
from harmonic.legendre import mode_functions
from harmonic.modes import Modes
from harmonic.particle import CoatedCell, Solution, SurfaceTraction, describe, plain
from harmonic.poroelastic import CoatingDeformation, solve_coating
from harmonic.refine import Refinement, changes, modes_for_tol, refine
from harmonic.threads import single_thread

from . import operators as ops
from .discrete import REFINE_STEP, Resolution, initial_resolution, next_resolution, rounding_floor
from .geometry import Spheroid, particle_panels
from .wallmatrix import kgrid

VARIANTS = ("green", "unbounded")


def modes_for(alpha: float, tol: float) -> int:
    """Even degrees needed for ``tol``: the surface series converge like the modal solution's
    (:func:`harmonic.refine.modes_for_tol`)."""
    return modes_for_tol(alpha, tol, minimum=4, extra=2)


@dataclass(frozen=True)
class CoatedDiscrete:
    """One resolution: the unit problems' surface series and wall factors."""

    N: int
    refine: float
    nodes: int
    panels: int
    P: Tractions
    T: Tractions
    K: float
    D: float

    @functools.cached_property
    def pressure_drops(self) -> tuple[float, float]:
        a = self.P_alpha
        return unit_pressure_drop(self.P, a), unit_pressure_drop(self.T, a)

    P_alpha: float = 0.0
    D_parts: tuple[float, float] = (0.0, 0.0)   # (rigid, surface-velocity) parts of D
    K_parts: tuple[float, float] = (0.0, 0.0)


def _solve_once(sphere: CoatedSphere, variant: str, res: Resolution, N: int) -> CoatedDiscrete:
    a = sphere.radius
    body = Spheroid(a, a)
    p = particle_panels(body, res.refine, None if variant == "unbounded" else 1.0 - a)
    up = p.upper()
    m = up.size
    rho, z = p.rho[up], p.z[up]
    th = np.arctan2(rho, z)
    t, st = np.cos(th), np.sin(th)
    ns = np.arange(2, 2 * N + 1, 2)
    L = ns.size
    P, Q = mode_functions(ns, t)            # (L, m)
    sQ = st * Q                             # sin(theta) Q_n: polar basis function
    with single_thread():
        A = ops.self_matrix(p)
        if variant == "green":
            ups = ops.upsampling(p)
            grid = kgrid(rho, z, ups.rho, ups.z, decay=res.decay, w_osc=res.w_osc)
            A += ops.wall_matrix(grid, p, up=ups)
        # right-hand sides: rigid P, rigid T, then the unit surface velocities of every degree
        rhs = np.zeros((2 * m, 2 + 2 * L))
        rhs[:m, 0] = -(1.0 - rho**2)
        rhs[:m, 1] = 1.0
        rhs[:m, 2:2 + L] = (P * t).T                 # v_r P e_r: u_z = P cos, u_rho = P sin
        rhs[m:, 2:2 + L] = (P * st).T
        rhs[:m, 2 + L:] = (-sQ * st).T               # v_t sinQ e_theta: u_z = -s sin, u_rho = s cos
        rhs[m:, 2 + L:] = (sQ * t).T
        q = sla.lu_solve(sla.lu_factor(A), rhs)
    f_z, f_rho = -q[:m], -q[m:]
    f_r = f_z * t[:, None] + f_rho * st[:, None]
    f_t = -f_z * st[:, None] + f_rho * t[:, None]
    # projections (A.9)-(A.10) over the whole sphere = twice the upper half (both integrands even)
    dt = 2.0 * st * p.w[up] / a
    nn = ns.astype(float)
    proj_r = 0.5 * (2 * nn - 1)[:, None] * (P * dt)                               # (L, m)
    proj_t = 0.5 * (nn * (nn - 1) * (2 * nn - 1))[:, None] * (sQ * dt)
    S_rr = proj_r @ f_r                     # (L, 2 + 2L): traction series of every right-hand side
    S_rt = proj_t @ f_t
    # interior flow of each unit surface velocity: regular modes with f(a) = a^2 v_r, a f'(a) = -a^2 v_t
    eye = np.eye(L)
    for block, (vr, vt) in enumerate(((eye, 0 * eye), (0 * eye, eye))):
        Dc = (-(a**2) * vt - nn[:, None] * a**2 * vr) / 2.0
        Cc = a**2 * vr - Dc
        for j in range(L):
            inner = Modes(ns, np.zeros(L), np.zeros(L), Cc[:, j], Dc[:, j], a).on_sphere()
            col = 2 + block * L + j
            S_rr[:, col] += inner.s_rr
            S_rt[:, col] += inner.s_rt
    # closure per degree on (a^2 v_r, a^2 v_t, a^3 s_rr, a^3 s_rt): C_v u + C_s (s0 + N u) = 0
    C = sphere.surface_closure(ns)          # (L, 2, 4)
    G = np.zeros((2 * L, 2 * L))
    rhs2 = np.zeros((2 * L, 2))
    for i in range(L):
        for r in range(2):
            row = 2 * i + r
            c = C[i, r]
            G[row, i] += c[0] * a**2
            G[row, L + i] += c[1] * a**2
            G[row] += c[2] * a**3 * S_rr[i, 2:] + c[3] * a**3 * S_rt[i, 2:]
            rhs2[row] = -(c[2] * a**3 * S_rr[i, :2] + c[3] * a**3 * S_rt[i, :2])
    scale = 1.0 / np.abs(G).max(axis=1)
    u = np.linalg.solve(G * scale[:, None], rhs2 * scale[:, None])   # (2L, 2): P and T
    s_rr = S_rr[:, :2] + S_rr[:, 2:] @ u
    s_rt = S_rt[:, :2] + S_rt[:, 2:] @ u
    tr = [Tractions(ns, s_rr[:, k], s_rt[:, k], u[:L, k], u[L:, k]) for k in (0, 1)]
    six = 6.0 * math.pi * a
    FP = tr[0].axial_moments(a)[0]
    FT = tr[1].axial_moments(a)[0]
    # the two parts of each force: the rigid problems' and the surface velocity's
    parts = []
    for k in (0, 1):
        rigid = Tractions(ns, S_rr[:, k], S_rt[:, k]).axial_moments(a)[0]
        parts.append((rigid / six, (tr[k].axial_moments(a)[0] - rigid) / six))
    return CoatedDiscrete(N, res.refine, p.size, p.npanels, tr[0], tr[1], float(-FT / six), float(FP / six),
                          P_alpha=a, D_parts=parts[0], K_parts=(-parts[1][0], -parts[1][1]))


NODES_PER_DEGREE = 1.25   # upper-half nodes per highest Legendre degree projected on the panels


def _resolved(sphere: CoatedSphere, variant: str, res: Resolution, N: int) -> Resolution:
    """Refine the panels until they carry the surface series of degree ``2N``: measured, the
    panel projections lose accuracy below ~1.25 upper-half nodes per degree (e.g. alpha = 0.5,
    degree 22 on 16 nodes: 8e-11 error in K; on 32 nodes: 1e-14)."""
    a = sphere.radius
    body = Spheroid(a, a)
    gap = None if variant == "unbounded" else 1.0 - a
    while particle_panels(body, res.refine, gap).size / 2 < NODES_PER_DEGREE * 2 * N:
        res = Resolution(res.refine * REFINE_STEP, res.decay, res.w_osc, res.wall_margin)
    return res


def _observe(x: CoatedDiscrete, variant: str) -> dict[str, tuple[float, ...]]:
    """K, D, V and dP+ of one resolution (force free; no extra pressure drop without a tube)."""
    dP = None if variant == "unbounded" else x.pressure_drops
    return faxen.observables(x.D, x.K, x.P_alpha, 0.0, None, dP)


def _difference(a: CoatedDiscrete, b: CoatedDiscrete, variant: str) -> dict[str, float]:
    """The change of every bounded result (:func:`harmonic.refine.changes`); K and D also by
    their parts: a nearly transparent particle's K is a small difference of the rigid and
    the surface-velocity forces, whose own changes it can hide (then ``|dK| / K`` is up to
    ``(|d K_rigid| + |d K_surface|) / K``, which is the honest estimate)."""
    out = changes(_observe(a, variant), _observe(b, variant))
    for q, pa, pb, v in (("K", a.K_parts, b.K_parts, b.K), ("D", a.D_parts, b.D_parts, b.D)):
        parts = (abs(pa[0] - pb[0]) + abs(pa[1] - pb[1])) / abs(v)
        out[q] = max(out[q], parts)
        for k in ("V", "dP_extra"):  # derived from K and D
            if k in out:
                out[k] = max(out[k], parts)
    return out


def _rounding_floor(x: CoatedDiscrete) -> float:
    """Rounding of the single layer (:func:`bie.discrete.rounding_floor`), amplified by the
    cancellation of the parts of K and D."""
    amp = max((abs(x.K_parts[0]) + abs(x.K_parts[1])) / abs(x.K), (abs(x.D_parts[0]) + abs(x.D_parts[1])) / abs(x.D))
    return rounding_floor(x.K) * amp


@dataclass
class CoatedBieSolution(Solution):
    """Coated cell on the tube axis by boundary integrals; the same fields as the MoR's result.

    ``K, D, V`` (4.46)-(4.47), ``dP_extra`` (4.5), ``cell_pressure`` (4.75), the traction and
    surface-velocity series (:meth:`tractions`), the coating deformation (:attr:`deformation`,
    :mod:`harmonic.poroelastic`), the Darcy pressure and flux in the coating.
    """

    # the fields of harmonic.particle.Solution (force 0: force free), then:
    response: CoatedSphere
    poisson: float
    variant: str
    modes: int
    nodes: int
    panels: int
    discrete: CoatedDiscrete = field(repr=False)
    method: str = field(default="bie", kw_only=True)
    shape: str = "sphere"
    particle: CoatedCell | None = None  # the description solved
    #: range and physical bounds (:mod:`harmonic.coating_validity`)
    model_validity: object = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.particle is None:
            r = self.response
            self.particle = CoatedCell(r.radius, r.core, r.darcy, r.slip, self.poisson)

    @property
    def coated(self) -> bool:
        return True

    @functools.cached_property
    def problem(self) -> AxialProblem:
        return AxialProblem(self.alpha, self.D, self.K, self.discrete.P, self.discrete.T)

    def tractions(self, V: float | None = None) -> Tractions:
        """Traction and surface-velocity series on ``r = alpha`` (flow ``P + V T``)."""
        return self.problem.tractions(self.V if V is None else V)

    def traction(self, theta) -> SurfaceTraction:
        """``f_n = sigma_rr`` and ``f_t = sigma_rtheta`` of the fluid at polar angles ``theta``
        (:class:`~harmonic.particle.SurfaceTraction`)."""
        th = validate.reals("theta", theta)
        rr, rt = self.tractions().evaluate(th)
        return SurfaceTraction(rr, rt, theta=th)

    @property
    def cell_pressure(self) -> float:
        """(4.75): ``40 + dP+/2`` (reference ``p_f = 0`` at ``(z, rho) = (10, 0)``)."""
        return 40.0 + self.dP_extra / 2

    @functools.cached_property
    def deformation(self) -> CoatingDeformation:
        return solve_coating(self.response, self.tractions(), self.poisson)

    def surface_displacement(self, theta, which: str = "outer") -> np.ndarray:
        return self.deformation.surface_radial(validate.reals("theta", theta), which)

    def darcy_pressure(self, r, theta) -> np.ndarray:
        """Darcy pressure in the coating (4.69) from the traction series (gauge ``p = 0`` on ``z = 0``)."""
        return self.response.darcy_pressure(self.tractions(), validate.reals("r", r), validate.reals("theta", theta))

    def darcy_flux(self, r, theta) -> tuple[np.ndarray, np.ndarray]:
        """Darcy flux ``q = -kappa_0 grad p_p`` (4.70)-(4.71)."""
        return self.response.darcy_flux(self.tractions(), validate.reals("r", r), validate.reals("theta", theta))

    def to_dict(self) -> dict:
        keys = ("method", "alpha", "variant", "shape", "tol", "K", "D", "V", "dP_extra", "converged",
                "error_estimate", "nodes", "panels", "elapsed_s", "cell_pressure")
        out = {k: getattr(self, k) for k in keys}
        out.update(force=0.0, V_hat=self.V, V_tilde=0.0, surface_modes=self.modes,
                   alpha0=self.response.core, darcy=self.response.darcy, slip=self.response.slip,
                   poisson=self.poisson, gamma_tilde=self.response.gamma_tilde,
                   estimates={k: float(v) for k, v in self.estimates.items()})
        return plain(out)


def solve_coated(alpha: float | CoatedCell, *, alpha0: float | None = None, darcy: float | None = None,
                 slip: float | None = None, poisson: float | None = None, tol: float = 1e-9,
                 variant: str = "green", allow_unconverged: bool = False) -> CoatedBieSolution:
    """Coated cell of radius ``alpha`` (core ``alpha0``) on the tube axis by boundary integrals.

    ``alpha`` is a :class:`~harmonic.particle.CoatedCell` or, in the short form, the outer
    radius with the keywords of :func:`mor.solve` for the coated cell (Darcy number on the
    tube radius, Beavers-Joseph ``slip``); ``variant`` "green" (tube) or "unbounded" (no
    wall: Chapter 3).
    """
    t0 = time.perf_counter()
    particle = describe(alpha, alpha0=alpha0, darcy=darcy, slip=slip, poisson=poisson)
    if not isinstance(particle, CoatedCell):
        raise ParameterError("darcy: a coated cell is given by its Darcy number (or a CoatedCell)")
    alpha, poisson = particle.alpha, particle.poisson
    tol = validate.tolerance(tol)
    if variant not in VARIANTS:
        raise ParameterError(f"variant must be one of {VARIANTS} for a coated particle, got {variant!r}")
    sphere = particle.response()
    r = _refine(sphere, variant, tol, allow_unconverged)
    d = r.solution
    V = d.D / d.K
    pp, pt = d.pressure_drops
    dP = 0.0 if variant == "unbounded" else pp + V * pt    # no tube: no extra pressure drop
    out = CoatedBieSolution(response=sphere, poisson=poisson, variant=variant, modes=d.N, nodes=d.nodes,
                            panels=d.panels, discrete=d, alpha=alpha, force=0.0, tol=tol,
                            K=d.K, D=d.D, V=V, V_hat=V, V_tilde=0.0, dP_extra=dP, converged=r.converged,
                            error_estimate=float(r.estimate), elapsed_s=time.perf_counter() - t0,
                            estimates=dict(r.estimates), particle=particle)
    regime = ""
    if d.K < 1e-3:
        regime = (f" -- a nearly transparent particle (kappa0/alpha^2 = {sphere.k:.3g}, K = {d.K:.2g}): "
                  "the traction is a small difference of the rigid and surface-velocity parts; use mor")
    r.check(out, allow_unconverged, "bie (coated)", f"alpha={alpha!r}",
            f"{d.nodes} nodes and {d.N} surface modes{regime}")
    out.model_validity = assess_result(out, gap=None if variant == "unbounded" else 1.0 - alpha, what="bie")
    return out


def _refine(sphere: CoatedSphere, variant: str, tol: float, best_effort: bool = True) -> Refinement:
    """Surface modes ``N -> N + N/4`` and panels refined together (the panels always carry
    the degree ``2N``, :func:`_resolved`) under :func:`harmonic.refine.refine`."""
    N = modes_for(sphere.radius, tol)
    start = (_resolved(sphere, variant, initial_resolution(tol), N), N)

    body = Spheroid(sphere.radius, sphere.radius)

    def finer(level: tuple[Resolution, int], d: CoatedDiscrete) -> tuple[Resolution, int] | None:
        res, n = level
        nxt = next_resolution(body, variant, res, d.nodes)
        if nxt is None:
            return None
        n_f = n + max(2, n // 4)
        return _resolved(sphere, variant, nxt, n_f), n_f

    return refine(lambda level: _solve_once(sphere, variant, *level), start, finer,
                  lambda a, b: _difference(a, b, variant), tol, floor=_rounding_floor, best_effort=best_effort)
