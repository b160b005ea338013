"""The scene: what is in the tube and what the user wants computed, validated on construction.

A scene is solver-independent.  Its field names are the ``tubeflow solve`` flags, so a
scene is also a command line.  Only the requested ``outputs`` are computed ("model only what
a scene requires").  What each method accepts (particles, shapes, wall variants, flows, a
body force, eps) is not written here: the methods register it in :mod:`harmonic.methods`,
and a scene is checked against the method it names.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import methods, validate
from .exceptions import ParameterError
from .settings import settings

OUTPUTS = (
    "K", "D", "V", "dP_extra",          # wall factors, velocity (2.45)-(2.47), pressure drop (4.5)
    "reflections",                      # reflection count and rate (A.4)
    "residuals",                        # sphere and wall residuals
    "traction",                         # sigma_rr, sigma_rtheta on r = alpha at `samples`
    "deformation",                      # u_r^(0)(alpha, theta) at `samples` (2.70), (4.73)
    "critical_force",                   # f* with u_r(alpha, 0) = 0 (Fig 2.9); rigid/elastic only
    "first_order",                      # V^(1) (2.77); rigid/elastic only
    "validity",                         # eps delta^-5/2 (2.34), eps alpha (2.37), (3.102); needs eps
    "cell_pressure",                    # p_c (4.75); coated only
)
DEFAULT_OUTPUTS = ("K", "D", "V", "dP_extra", "reflections")


@dataclass(frozen=True)
class Scene:
    """A sphere on the axis of a tube of radius 1 in Poiseuille flow (centre-line speed 1).

    Parameters
    ----------
    alpha : float or None
        Particle (outer) radius over tube radius, in (0, 1); not used (None) for the
        unbounded shear flow, whose lengths are on the particle radius (Chapter 3); for a
        general body (``shape="curve"``) the radius K and D refer to (default: the curve's
        largest radius).
    force : float
        Axial body force per unit volume, units ``mu V0 / rho0**2`` (2.16); any finite value;
        rigid/elastic particles only.
    velocity : float or None
        Prescribe the particle velocity instead (inverse problem); then ``force`` must be 0.
    alpha0, darcy, slip, poisson : float or None
        The coated cell of Chapter 4: the particle is coated exactly when ``darcy`` is given
        (``alpha0 = 0``, the default, is the poroelastic particle).  ``alpha0`` in [0, alpha),
        ``darcy`` = kappa_0/rho_0^2 >= 0, ``slip`` = Beavers-Joseph gamma in [0, inf]
        (default inf, no slip), ``poisson`` in [0, 1/2] (default 0.25).  A coated cell is
        force free in this model (Chapter 4): no ``force`` or ``velocity``.
    flow : str
        Background flow: ``"poiseuille"`` or ``"shear"`` (``v = x e_z``, Chapter 3), as the
        method accepts (:mod:`harmonic.methods`).
    beta : float
        Off-axis displacement of the particle in the Poiseuille flow (tube units), for the
        methods that accept it (the tube solvers put the particle on the axis).
    method : str
        A registered method (:func:`harmonic.methods.names`): ``mor``, ``bie``, ``unbounded``,
        ``lubrication``, ``auto``, ``coupled``, ...
    force_method : bool
        Run ``method`` even where it is not meant to be used (lubrication far from contact).
    variant, shape, aspect, curve : str, str, float, str
        Wall treatment (default: the method's first, e.g. bie's ``"green"``) and the particle
        shape (``"sphere"``, a ``"prolate"``/``"oblate"`` spheroid of axial/equatorial
        ``aspect`` with ``alpha`` the equatorial radius, or ``"curve"``: the body of
        revolution whose generating curve is in the file ``curve``, two columns ``rho z``),
        as the method accepts.
    tol : float
        Relative tolerance, in (0, 0.1] (default :mod:`harmonic.settings`).
    outputs : tuple of str
        Requested results, from :data:`OUTPUTS`.
    samples : tuple of float
        Polar angles (radians) for surface outputs; ``sample_phi`` the azimuths (default 0).
    eps : float or None
        Strain parameter ``mu V0 / (mu_s rho0)`` (2.17), >= 0, for deformed shapes and validity;
        required (> 0) by the finite-deformation methods.
    viscosity, speed, shear_modulus, tube_radius : float or None
        Physical inputs (SI: Pa s, m/s, Pa, m), all four or none: they give ``eps``
        (:func:`harmonic.validity.strain_parameter`) and dimensional results.
    """

    alpha: float | None = None
    force: float = 0.0
    velocity: float | None = None
    alpha0: float | None = None
    darcy: float | None = None
    slip: float | None = None
    poisson: float | None = None
    flow: str = "poiseuille"
    beta: float = 0.0
    method: str = "mor"
    force_method: bool = False
    variant: str | None = None
    shape: str = "sphere"
    aspect: float = 1.0
    curve: str | None = None
    tol: float = field(default_factory=lambda: settings.tol)
    outputs: tuple[str, ...] = DEFAULT_OUTPUTS
    samples: tuple[float, ...] = ()
    sample_phi: tuple[float, ...] = ()
    eps: float | None = None
    viscosity: float | None = None
    speed: float | None = None
    shear_modulus: float | None = None
    tube_radius: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        method = methods.get(self.method)
        shear = self.flow == "shear"
        if shear:
            if self.alpha not in (None, 1.0):
                raise ParameterError("alpha is not used with flow 'shear' (lengths on the particle radius)")
            set_(self, "alpha", 1.0)          # Chapter 3: lengths on the particle radius
        elif self.alpha is None:
            if self.shape != "curve":
                raise ParameterError("alpha (particle radius / tube radius, in (0, 1)) is required")
        else:
            set_(self, "alpha", validate.interval("alpha", self.alpha, 0.0, 1.0))
        set_(self, "force", validate.real("force", self.force))
        set_(self, "beta", validate.real("beta", self.beta))
        if self.velocity is not None:
            set_(self, "velocity", validate.real("velocity", self.velocity))
            if self.force != 0.0:
                raise ParameterError("give either force or velocity, not both")
        set_(self, "tol", validate.tolerance(self.tol))
        self._validate_flow(method)
        self._validate_particle(method)
        self._validate_shape(method)
        outs = tuple(self.outputs)
        bad = [o for o in outs if o not in OUTPUTS]
        if bad:
            raise ParameterError(f"outputs: unknown {', '.join(map(repr, bad))}; valid: {', '.join(OUTPUTS)}")
        set_(self, "outputs", outs)
        samples = () if self.samples is None else self.samples
        samples = validate.reals("samples", samples) if np.size(samples) else np.array([])
        if samples.ndim != 1:
            raise ParameterError(f"samples must be a list of polar angles, got shape {samples.shape}")
        bad = samples[(samples < 0) | (samples > np.pi)]
        if bad.size:
            raise ParameterError(f"samples: the polar angle theta must lie in [0, pi] (radians), got {float(bad[0])!r}")
        set_(self, "samples", tuple(float(x) for x in samples))
        phis = () if self.sample_phi is None else self.sample_phi
        phis = validate.reals("sample_phi", phis) if np.size(phis) else np.zeros(len(self.samples))
        if phis.ndim != 1:
            raise ParameterError(f"sample_phi must be a list of azimuths, got shape {phis.shape}")
        if phis.size != len(self.samples):
            raise ParameterError("sample_phi must have one azimuth per sample angle")
        set_(self, "sample_phi", tuple(float(x) for x in phis))
        phys = ("viscosity", "speed", "shear_modulus", "tube_radius")
        given = [k for k in phys if getattr(self, k) is not None]
        if given:
            if len(given) != len(phys):
                missing = [k for k in phys if k not in given]
                raise ParameterError(f"physical inputs need all of {', '.join(phys)}; missing {', '.join(missing)}")
            from .validity import strain_parameter

            eps = strain_parameter(self.viscosity, self.speed, self.shear_modulus, self.tube_radius)
            if self.eps is not None and abs(self.eps - eps) > 1e-12 * eps:
                raise ParameterError(f"eps = {self.eps:g} contradicts the physical inputs (which give {eps:g})")
            for k in phys:
                set_(self, k, float(getattr(self, k)))
            set_(self, "eps", eps)
        if self.eps is not None:
            set_(self, "eps", validate.interval("eps", self.eps, 0.0, np.inf, lo_open=False))
        self._validate_outputs(method)

    def _validate_flow(self, method: methods.Method) -> None:
        """The background flow and the particle's position, as ``method`` accepts them."""
        flows = methods.union("flows")
        if self.flow not in flows:
            raise ParameterError(f"flow must be one of {', '.join(flows)}; got {self.flow!r}")
        if self.flow not in method.flows:
            who = methods.either(methods.offering("flows", self.flow))
            raise ParameterError(f"flow {self.flow!r} needs method {who} "
                                 f"(method {method.name!r} has {', '.join(method.flows)} flow)")
        if self.beta != 0.0:
            if not method.off_axis:
                raise ParameterError(f"beta (off-axis position) needs method "
                                     f"{methods.either(methods.offering('off_axis', True))}; method "
                                     f"{method.name!r} puts the particle on the axis")
            if self.flow != "poiseuille":
                raise ParameterError("beta applies to the Poiseuille flow only")
            if abs(self.beta) + self.alpha >= 1.0:
                raise ParameterError(f"beta: the particle must lie inside the tube, |beta| < 1 - alpha = "
                                     f"{1 - self.alpha:g}")
        if not method.driven and (self.force != 0.0 or self.velocity is not None):
            raise ParameterError(f"force/velocity: method {method.name!r} solves the free particle ({method.summary})")

    def _validate_shape(self, method: methods.Method) -> None:
        """Shape, aspect, curve file and wall variant, as ``method`` accepts them."""
        set_ = object.__setattr__
        shapes = methods.union("shapes")
        if self.shape not in shapes:
            raise ParameterError(f"shape must be one of {', '.join(shapes)}; got {self.shape!r}")
        set_(self, "aspect", validate.interval("aspect", self.aspect, 0.0, np.inf))
        if self.shape not in method.shapes:
            raise ParameterError(f"shape {self.shape!r} needs method "
                                 f"{methods.either(methods.offering('shapes', self.shape))}")
        if self.shape in ("sphere", "curve") and self.aspect != 1.0:
            raise ParameterError(f"aspect is the spheroids' (prolate, oblate); not used with shape {self.shape!r}")
        if self.shape == "curve":
            if not isinstance(self.curve, str) or not self.curve.strip():
                raise ParameterError("curve: shape 'curve' needs the file of its generating curve "
                                     "(two columns rho z, first and last point on the axis)")
        elif self.curve is not None:
            raise ParameterError("curve (a generating-curve file) needs shape 'curve'")
        if self.shape != "sphere" and self.coated:
            raise ParameterError("shape: a coated particle is a sphere")
        if not method.variants:
            if self.variant is not None:
                known = methods.union("variants")
                if self.variant not in known:
                    raise ParameterError(f"variant must be one of {', '.join(known)}; got {self.variant!r}")
                who = methods.either(methods.offering("variants", self.variant))
                raise ParameterError(f"variant needs method {who}")
            return
        variant = method.variants[0] if self.variant is None else self.variant
        if variant not in method.variants:
            raise ParameterError(f"variant must be one of {', '.join(method.variants)}; got {variant!r}")
        set_(self, "variant", variant)

    def _validate_particle(self, method: methods.Method) -> None:
        set_ = object.__setattr__
        if self.darcy is None:
            for name in ("alpha0", "slip", "poisson"):
                if getattr(self, name) is not None:
                    raise ParameterError(f"{name} needs darcy: a coated particle is given by its Darcy number")
            return
        if self.shape != "sphere":
            raise ParameterError("shape: a coated particle is a sphere")
        if "coated" not in method.particles:
            raise ParameterError(f"darcy: method {method.name!r} has no coated particle ({method.summary}); "
                                 f"coated cells: method {methods.either(methods.offering('particles', 'coated'))}")
        set_(self, "darcy", validate.interval("darcy", self.darcy, 0.0, np.inf, lo_open=False))
        a0 = 0.0 if self.alpha0 is None else self.alpha0
        set_(self, "alpha0", validate.interval("alpha0", a0, 0.0, self.alpha, lo_open=False))
        set_(self, "slip", validate.slip(self.slip))
        nu = 0.25 if self.poisson is None else self.poisson
        set_(self, "poisson", validate.interval("poisson", nu, 0.0, 0.5, lo_open=False, hi_open=False))
        if self.force != 0.0 or self.velocity is not None:
            raise ParameterError("force/velocity: a coated particle is force free in this model (Chapter 4)")

    def _validate_outputs(self, method: methods.Method) -> None:
        outs = self.outputs
        if "validity" in outs and self.eps is None:
            raise ParameterError("outputs 'validity' needs eps (>= 0)")
        if method.needs_eps and not (self.eps is not None and self.eps > 0.0):
            raise ParameterError(f"eps: method {method.name!r} needs the strain parameter eps > 0 "
                                 f"(mu V0 / (mu_s rho0), (2.17)), got {self.eps!r}")
        if self.coated:
            for o in ("critical_force", "first_order"):
                if o in outs:
                    raise ParameterError(f"outputs {o!r} is defined for rigid/elastic particles only (no darcy)")
        elif "cell_pressure" in outs:
            raise ParameterError("outputs 'cell_pressure' needs a coated particle (give darcy)")
        for o in outs:
            if not method.computes(o):
                raise ParameterError(f"outputs {o!r} is not available with method {method.name!r}")

    @property
    def coated(self) -> bool:
        return self.darcy is not None

    @property
    def particle(self) -> str:
        return "coated" if self.coated else "rigid"

    @property
    def physical(self) -> bool:
        return self.viscosity is not None

    def wants(self, name: str) -> bool:
        return name in self.outputs
