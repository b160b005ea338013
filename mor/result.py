"""The result of :func:`mor.solve`: values, reflection diagnostics, residuals, tractions,
deformation, fields -- the lazy parts computed when first asked for."""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field

import numpy as np

from harmonic import faxen, settings, validate
from harmonic.axial import AxialProblem, Tractions
from harmonic.coating import CoatedSphere
from harmonic.elastic import ElasticSphere, check_validity, critical_force, solve_elastic
from harmonic.exceptions import ParameterError
from harmonic.modes import Modes
from harmonic.particle import CoatedCell, Sphere, SurfaceTraction
from harmonic.poroelastic import CoatingDeformation, solve_coating
from harmonic.threads import solver_scope
from harmonic.validity import indicators as validity_indicators_full

from . import reflections as refl
from . import wall
from .modal import ModalSolution
from .truncation import converge, traction_diff


@dataclass(frozen=True)
class Reflections:
    """Diagnostics of the reflection series of a solve.

    Attributes
    ----------
    reflections : float
        Reflection number ``j`` at which the series meets ``tol`` (``inf`` if it diverges).
    rate : float
        Geometric rate of the odd reflections (spectral radius of ``S W``).
    contributions : ndarray, shape (J, 2)
        Contributions of the odd reflections ``j = 1, 3, ...`` to ``(D, K)``; row 0 is the
        unbounded (Murata) solution.  Recorded up to the stopping point or ``record``.
    complete : bool
        Whether ``contributions`` reaches the stopping point.
    rule : str
        The stopping rule used ("tail" or "seed").
    """

    reflections: float
    rate: float
    contributions: np.ndarray
    complete: bool
    rule: str


@dataclass
class MorSolution:
    """Leading-order solution of a rigid sphere on the tube axis by the method of reflections.

    Attributes
    ----------
    alpha, force : float
        Sphere radius (tube radius 1) and axial body force per unit volume (2.16).
    K, D : float
        Wall-correction factors of the revised Faxen law (2.45).
    V, V_hat, V_tilde : float
        Particle velocity (2.46) and its parts (2.47).
    dP_extra : float
        Extra pressure drop (4.5) of the sphere moving at ``V``.
    converged : bool
        Whether ``error_estimate <= tol``.
    error_estimate : float
        Estimated error, the largest of :attr:`estimates` (:mod:`harmonic.refine`).
    estimates : dict
        Estimated error of each result as ``tol`` bounds it: ``K``, ``D`` relative, ``V``
        over ``|V_hat| + |V_tilde|``, ``dP_extra`` over ``|dP_P| + |V dP_T|`` (and ``force``
        over its two terms when the velocity is prescribed).
    modes : int
        Number of even modes ``N`` (degrees ``2 .. 2N``) behind K, D.
    condition : float
        Condition number of the equilibrated direct system (computed on request).
    strategy : str
        "direct" (the j -> infinity limit), "reflections" (the truncated loop) or, for
        ``alpha < harmonic.faxen.SMALL_ALPHA``, "small-alpha limit"
        (:func:`harmonic.faxen.small_alpha_limit`, exact to rounding; no modal solution, so
        only K, D, V and dP+).
    elapsed_s : float
        Wall time of the solve (lazy diagnostics not included).

    Computed when first accessed: :attr:`reflection_info` (and its shortcuts
    :attr:`reflections`, :attr:`reflection_rate`, :attr:`contributions`),
    :attr:`residual_sphere`, :attr:`field_modal` (the traction-accurate truncation) with
    :attr:`traction_error_estimate`, :meth:`tractions`, :meth:`traction`.
    """

    alpha: float
    force: float
    tol: float
    K: float
    D: float
    V: float
    V_hat: float
    V_tilde: float
    dP_extra: float
    converged: bool
    error_estimate: float
    modes: int
    strategy: str
    elapsed_s: float
    modal: ModalSolution | None = field(repr=False)
    reflection_rule: str = "tail"
    max_reflections: int = 200_000
    allow_unconverged: bool = False
    method: str = "mor"
    _loop: Reflections | None = field(default=None, repr=False)
    poisson: float = 0.25
    estimates: dict[str, float] = field(default_factory=dict)
    description: Sphere | CoatedCell | None = field(default=None, repr=False)
    #: coated particles: range and physical bounds (:mod:`harmonic.coating_validity`)
    model_validity: object = field(default=None, repr=False)

    @property
    def particle(self) -> Sphere | CoatedCell:
        """The description that was solved (:mod:`harmonic.particle`)."""
        return self.description if self.description is not None else Sphere(self.alpha)

    @property
    def response(self):
        """The per-degree response model (:class:`~harmonic.response.RigidSphere` or
        :class:`~harmonic.coating.CoatedSphere`)."""
        return self.particle.response() if self.modal is None else self.modal.response

    @property
    def coated(self) -> bool:
        return self.particle.coated

    @property
    def condition(self) -> float:
        return 1.0 if self.modal is None else self.modal.condition

    def to_dict(self) -> dict:
        """JSON-ready summary of the values (the diagnostics are computed on request)."""
        out = {k: getattr(self, k) for k in ("method", "alpha", "force", "tol", "K", "D", "V", "V_hat",
                                             "V_tilde", "dP_extra", "converged", "error_estimate", "modes",
                                             "condition", "strategy", "elapsed_s")}
        out["estimates"] = {k: float(v) for k, v in self.estimates.items()}
        if self.coated:
            p = self.particle
            out.update(alpha0=p.alpha0, darcy=p.darcy, slip=p.slip, poisson=p.poisson,
                       gamma_tilde=p.gamma_tilde, cell_pressure=self.cell_pressure)
        return {k: (float(v) if isinstance(v, (float, np.floating)) else
                    int(v) if isinstance(v, (int, np.integer)) and not isinstance(v, bool) else v)
                for k, v in out.items()}

    # ------------------------------------------------------------ reflections
    @functools.cached_property
    def reflection_info(self) -> Reflections:
        if self._loop is not None:
            return self._loop
        if self.modal is None:  # the small-alpha limit: the first reflection is the answer
            return Reflections(1.0, 0.0, np.array([[self.D, self.K]]), True, self.reflection_rule)
        ms = self.modal
        g = _b2_functional(ms.N)
        with solver_scope(ms.S.shape[0]):
            count = refl.spectral_count(ms.S, ms.W, ms.y0, g, self.tol, self.reflection_rule)
        record = int(min(count.reflections // 2 + 1, 10_000)) if count.finite else 10_000
        with np.errstate(over="ignore", invalid="ignore"):   # a divergent series (rate > 1) overflows
            contrib = refl.contributions(ms.S, ms.W, ms.y0, g, record) * _b2_scale(self.alpha)
        complete = count.finite and contrib.shape[0] >= count.reflections // 2 + 1
        return Reflections(count.reflections, count.rate, contrib, bool(complete),
                           self.reflection_rule)

    @property
    def reflections(self) -> float:
        """Reflection number ``j`` at which the reflection series meets ``tol``."""
        return self.reflection_info.reflections

    @property
    def reflection_rate(self) -> float:
        return self.reflection_info.rate

    @property
    def contributions(self) -> np.ndarray:
        return self.reflection_info.contributions

    @functools.cached_property
    def unbounded(self) -> FirstReflection:
        """The first reflection (j = 1): the unbounded (Murata / Chapter 3) solution in tube
        units, free (force-free, no body force) particle."""
        ms = self.field_modal
        x1 = ms.S @ ms.y0
        L = ms.N
        mP = Modes(ms.modes_P.n, x1[:L, 0], x1[L:, 0], ms.y0[:L, 0], ms.y0[L:, 0], self.alpha)
        mT = Modes(ms.modes_T.n, x1[:L, 1], x1[L:, 1], ms.y0[:L, 1], ms.y0[L:, 1], self.alpha)
        D1 = mP.force() / (6 * math.pi * self.alpha)
        K1 = -mT.force() / (6 * math.pi * self.alpha)
        V1 = D1 / K1
        return FirstReflection(self.alpha, K1, D1, V1, mP + mT.scaled(V1), ms.response, self.poisson)

    # ------------------------------------------------------------ residuals
    @functools.cached_property
    def residual_sphere(self) -> float:
        """Bound on the surface velocity of the regular modes the truncation of the
        traction-accurate solution drops (degrees ``2N+2 .. 4N``), on the unit speed."""
        return _sphere_residual(self.field_modal)

    # ------------------------------------------------------------ tractions
    @functools.cached_property
    def _field(self) -> tuple[ModalSolution, float]:
        if self.modal is None:
            raise ParameterError(f"alpha={self.alpha!r} < {faxen.SMALL_ALPHA:g}: the small-alpha limit gives K, D, V "
                                 "and dP+ only; surface tractions, deformations and fields need a larger alpha")
        cap = min(settings.current().max_modes, wall.max_modes())
        n0 = min(cap, 2 * self.modal.N)
        r = converge(self.alpha, n0, self.tol, cap, traction_diff, False, self.modal.response)
        r.check(None, self.allow_unconverged, "mor (surface tractions)", f"alpha={self.alpha!r}",
                f"{r.level} modes, cap {cap}")
        return r.solution, r.estimate

    @property
    def field_modal(self) -> ModalSolution:
        """The truncation whose surface tractions meet ``tol`` (max-norm, relative)."""
        return self._field[0]

    @property
    def traction_error_estimate(self) -> float:
        return self._field[1]

    @functools.cached_property
    def problem(self) -> AxialProblem:
        """The two unit problems with traction-accurate surface tractions."""
        tp, tt = self.field_modal.tractions
        return AxialProblem(self.alpha, self.D, self.K, tp, tt)

    def modes_at(self, V: float | None = None) -> Modes:
        """Modal coefficients of the flow (particle frame) for the sphere moving at ``V``."""
        V = self.V if V is None else V
        fm = self.field_modal
        return fm.modes_P + fm.modes_T.scaled(V)

    def tractions(self, V: float | None = None) -> Tractions:
        """Fluid traction series on ``r = alpha`` (particle moving at ``V``; default free)."""
        return self.problem.tractions(self.V if V is None else V)

    def traction(self, theta: np.ndarray) -> SurfaceTraction:
        """``(sigma_rr, sigma_rtheta)`` of the fluid on ``r = alpha`` at angles ``theta``
        (:class:`~harmonic.particle.SurfaceTraction`: also ``t["f_n"]``, ``t["f_t"]``)."""
        th = validate.reals("theta", theta)
        rr, rt = self.tractions().evaluate(th)
        return SurfaceTraction(rr, rt, theta=th)


    # ------------------------------------------------------------ solid and beyond
    @functools.cached_property
    def deformation(self) -> ElasticSphere | CoatingDeformation:
        """Leading-order deformation: of the incompressible elastic sphere (2.70)-(2.76), or
        of the coating (4.73)-(4.76) with the cell volume constraint (4.52)."""
        if self.coated:
            return solve_coating(self.response, self.modes_at(), self.poisson)
        return solve_elastic(self.alpha, self.tractions(), self.force)

    #: lazy parts of the fluid problem alone, which the skeleton's Poisson ratio does not enter
    _FLUID_CACHED = ("_field", "reflection_info", "residual_sphere", "problem", "residual_wall")

    def with_poisson(self, poisson: float) -> MorSolution:
        """The same coated cell with the skeleton's Poisson ratio ``poisson`` in ``[0, 1/2]``.

        The fluid problem (K, D, V, dP+, the tractions) does not involve the skeleton (Chapter 4:
        the coating's closure has no Poisson ratio), so the copy shares every fluid result
        already computed -- the traction-accurate truncation, the reflection series -- and only
        its deformation is solved again (the cost of a Poisson-ratio sweep is the solid's)."""
        if not self.coated:
            raise ParameterError("poisson: the rigid (elastic, incompressible) sphere has no Poisson ratio to change")
        desc = dataclasses.replace(self.description, poisson=poisson)   # validates poisson
        out = dataclasses.replace(self, poisson=desc.poisson, description=desc)
        for name in self._FLUID_CACHED:
            if name in self.__dict__:
                out.__dict__[name] = self.__dict__[name]
        return out

    def surface_displacement(self, theta: np.ndarray, which: str = "outer") -> np.ndarray:
        """``u_r^(0)(alpha, theta)``: leading-order, eps-free radial surface displacement
        (``which="inner"``: on the cell surface ``r = alpha0`` of a coated particle)."""
        theta = validate.reals("theta", theta)
        if self.coated:
            return self.deformation.surface_radial(theta, which)
        if which != "outer":
            raise ParameterError("which='inner' needs a coated particle")
        return self.deformation.surface_displacement(theta)[0]

    @property
    def cell_pressure(self) -> float:
        """Leading-order cell pressure (4.75) with the seed's reference ``p_f = 0`` at
        ``(z, rho) = (10, 0)``: ``40 + dP+/2`` (``p_c`` equals the mean Darcy pressure, which
        is the pressure on the plane ``z = 0``; the Poiseuille drop over 10 tube radii is 40)."""
        if not self.coated:
            raise ParameterError("cell_pressure needs a coated particle (darcy given)")
        # axisymmetric tube flows have no l = 0 Darcy component, so the volume constraint
        # gives p_c = the pressure of the plane z = 0, which is 0 in our gauge
        return 40.0 + self.dP_extra / 2

    def darcy_pressure(self, r: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """Darcy pressure ``p_p`` in the coating (4.69), gauge ``p = 0`` on ``z = 0``."""
        if not self.coated:
            raise ParameterError("darcy_pressure needs a coated particle (darcy given)")
        return self.response.darcy_pressure(self.modes_at(), validate.reals("r", r), validate.reals("theta", theta))

    def darcy_flux(self, r: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Darcy flux ``q = -kappa_0 grad p_p`` (4.70)-(4.71), ``(q_r, q_theta)``."""
        if not self.coated:
            raise ParameterError("darcy_flux needs a coated particle (darcy given)")
        return self.response.darcy_flux(self.modes_at(), validate.reals("r", r), validate.reals("theta", theta))

    def deformed_surface(self, theta: np.ndarray, eps: float, warn: bool = True,
                         which: str = "outer") -> tuple[np.ndarray, np.ndarray]:
        """Points ``(rho, z)`` of the surface ``alpha e_r + eps u^(0)`` (2.52), (3.23); warns
        (:class:`~harmonic.validity.ValidityWarning`) when (2.34), (2.37) (or (3.102) for a
        coating) is not small."""
        eps = validate.interval("eps", eps, 0.0, np.inf, lo_open=False)
        theta = validate.reals("theta", theta)
        if self.coated:
            check_validity(self.validity(eps), warn)
            return self.deformation.deformed_surface(theta, eps, which)
        self.deformation.check_validity(self.alpha, eps, warn=warn)
        return self.deformation.deformed_surface(theta, eps)

    def validity(self, eps: float) -> dict[str, float]:
        """Small-strain indicators ``eps delta^-5/2`` (2.34), ``eps alpha`` (2.37) and, for a
        coating, ``eps / (1 - alpha0/alpha)^2`` (3.102)."""
        eps = validate.interval("eps", eps, 0.0, np.inf, lo_open=False)
        return validity_indicators_full(self.alpha, eps, self.response.core if self.coated else None)

    def critical_force(self, theta: float = 0.0) -> float:
        """Body force with ``u_r^(0)(alpha, theta) = 0`` (Fig 2.9's green line at theta = 0)."""
        self._rigid_only("critical_force")
        return critical_force(self.problem, validate.real("theta", theta))

    @functools.cached_property
    def first_order(self):
        """The first-order fluid problem (2.53)-(2.57) and ``V^(1)`` (2.77)."""
        self._rigid_only("first_order")
        from .first_order import solve_first_order  # lazy: the mor path imports no scipy.special

        return solve_first_order(self.modes_at(), self.deformation, self.K)

    def _rigid_only(self, what: str) -> None:
        if self.coated:
            raise ParameterError(f"{what} is defined for the elastic particle of Chapter 2 only")

    @property
    def V1(self) -> float:
        return self.first_order.V1

    def fields(self, rho: np.ndarray, z: np.ndarray, *, frame: str = "lab", order: int = 0,
               grid: bool = False) -> dict[str, np.ndarray]:
        """Velocity ``(u_rho, u_z)``, pressure ``p`` and stream function ``psi`` at points
        (or on the tensor grid of 1-D ``rho``, ``z`` with ``grid=True``); ``order`` 0 or 1
        (the O(eps) correction ``v^(1)``, no background since ``V^(1) = 0``).  See
        :func:`mor.fields.flow`."""
        from . import fields as mor_fields  # lazy (scipy.special)

        if order == 0:
            return mor_fields.flow(self.modes_at(), self.V, rho, z, frame=frame, grid=grid)
        if order == 1:
            return mor_fields.flow(self.first_order.modes, 0.0, rho, z, frame=frame,
                                   poiseuille=0.0, grid=grid)
        raise ParameterError(f"order must be 0 or 1, got {order!r}")

    @functools.cached_property
    def residual_wall(self) -> float:
        """Max |disturbance velocity| on the wall (should be 0) over ``|z| <= 3``, both unit problems."""
        z = np.linspace(-3.0, 3.0, 25)
        rho = np.ones_like(z)
        worst = 0.0
        for m in (self.field_modal.modes_P, self.field_modal.modes_T):
            from . import fields as mor_fields

            d = mor_fields.disturbance(m, rho, z)
            worst = max(worst, float(np.abs(d["u_z"]).max()), float(np.abs(d["u_rho"]).max()))
        return worst


@dataclass(frozen=True)
class FirstReflection:
    """The reflection ``j = 1``: the particle in unbounded Poiseuille flow, in tube units.

    This is the unbounded framework of Chapter 3 rescaled by (4.118) (Section 4.4.4); the
    deformation applies the same constraints as the confined solution ((2.75)/(4.76)).
    """

    alpha: float
    K: float
    D: float
    V: float
    modes: Modes = field(repr=False)
    response: object = field(repr=False)
    poisson: float = 0.25

    @functools.cached_property
    def deformation(self):
        if isinstance(self.response, CoatedSphere):
            return solve_coating(self.response, self.modes, self.poisson)
        t = Tractions.of(self.modes.on_sphere())
        return solve_elastic(self.alpha, t, 0.0)

    def surface_displacement(self, theta: np.ndarray, which: str = "outer") -> np.ndarray:
        theta = validate.reals("theta", theta)
        if isinstance(self.response, CoatedSphere):
            return self.deformation.surface_radial(theta, which)
        return self.deformation.surface_displacement(theta)[0]


def _b2_functional(N: int) -> np.ndarray:
    g = np.zeros(2 * N)
    g[N] = 1.0  # B_2 (scaled), first entry of the B block
    return g


def _b2_scale(alpha: float) -> np.ndarray:
    """B_2 -> (D, K) contributions of the unit problems P, T (2.45), (A.31)-(A.33)."""
    f = 4 * math.pi / alpha / (6 * math.pi * alpha)
    return np.array([-f, f])


def _sphere_residual(ms: ModalSolution) -> float:
    """Max over the sphere of the surface velocity of the regular modes the truncation drops.

    The ``N`` singular modes reflect off the wall into regular modes of every degree; the
    solve keeps degrees ``2 .. 2N`` and drops the rest, whose velocity on ``r = alpha``
    (both unit problems, on the unit speed) is the residual of the sphere's boundary
    condition.  Evaluated for degrees ``2N + 2 .. 4N`` on a grid fine enough for the top
    degree; where the moment table ends before ``4N``, the remaining degrees are bounded by
    the geometric tail of the per-degree amplitudes (``inf`` if they do not decay, ``nan``
    when nothing beyond the truncation is available).
    """
    N = ms.N
    top = min(2 * N, wall.max_modes())
    if top <= N + 2:
        return math.nan
    ns_all = wall.degrees(0, top)
    W = wall.wall_matrix(ms.alpha, ns_all)
    L = ns_all.size
    x = np.zeros((2 * L, 2))
    x[:N] = ms.x[:N]
    x[L : L + N] = ms.x[N:]
    y = W @ x
    ns = ns_all[N:]
    theta = np.linspace(0.0, np.pi, 4 * int(ns.max()) + 1)
    worst = 0.0
    for col in range(2):
        sph = Modes(ns, 0 * ns, 0 * ns, y[N:L, col], y[L + N :, col], ms.alpha).on_sphere()
        speed = np.hypot(sph.evaluate("v_r", theta), sph.evaluate("v_t", theta))
        amp = np.abs(sph.v_r) + np.abs(sph.v_t)        # bounds each degree's contribution
        tail = 0.0
        if top < 2 * N:
            q = amp[-1] / amp[-2] if amp[-2] > 0 else 0.0
            tail = amp[-1] * q / (1 - q) if q < 1 else math.inf
        worst = max(worst, float(speed.max()) + tail)
    return worst
