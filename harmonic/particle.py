"""What sits on the tube axis: small explicit particle descriptions, accepted by every route.

>>> from harmonic.particle import CoatedCell, Sphere, Spheroid
>>> Sphere(0.6)
Sphere(alpha=0.6)
>>> CoatedCell(0.6, alpha0=0.4, darcy=1e-3).slip      # Beavers-Joseph slip: inf = no slip
inf
>>> Spheroid(0.5, aspect=2.0).shape
'prolate'

``mor.solve(Sphere(0.6), force=-39.3)`` and ``bie.solve(CoatedCell(0.6, 0.4, 1e-3))`` take
a description; the keyword calls of before (``mor.solve(0.6, alpha0=0.4, darcy=1e-3)``) are
the short form, turned into the same description by :func:`describe`.  Which route solves
which description:

=====================  ===================  ==============================================
description            ``mor``              ``bie``
=====================  ===================  ==============================================
:class:`Sphere`        yes                  yes (all variants)
:class:`CoatedCell`    yes                  yes (variants "green", "unbounded")
:class:`Spheroid`      aspect 1 only        yes
:class:`Body`          no                   yes, when :mod:`bie.curve` is installed
=====================  ===================  ==============================================

A route refuses a description it does not solve with one
:class:`~harmonic.exceptions.ParameterError` naming the route to use.

Every result has the interface of :class:`Solution` (the attributes both routes share).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import validate
from .exceptions import ParameterError

SHAPES = ("sphere", "prolate", "oblate", "curve")


def _alpha(value: object, what: str = "alpha") -> float:
    return validate.interval(what, value, 0.0, 1.0)


class _Round:
    """A sphere of radius ``alpha``: shape, aspect and volume of :class:`Sphere` and :class:`CoatedCell`."""

    alpha: float
    shape = "sphere"
    aspect = 1.0

    @property
    def volume(self) -> float:
        return 4.0 / 3.0 * math.pi * self.alpha**3


@dataclass(frozen=True)
class Sphere(_Round):
    """A rigid (at leading order: elastic) sphere of radius ``alpha`` (tube radius 1), Chapter 2."""

    alpha: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "alpha", _alpha(self.alpha))

    coated = False

    def response(self):
        """The particle's per-degree response (:class:`harmonic.response.RigidSphere`)."""
        from .response import RigidSphere

        return RigidSphere()


@dataclass(frozen=True)
class CoatedCell(_Round):
    """A hydrogel-coated cell (Chapter 4): outer radius ``alpha``, impermeable core ``alpha0``
    in ``[0, alpha)`` (0: the poroelastic particle), Darcy number ``darcy = kappa_0 / rho_0**2
    >= 0``, Beavers-Joseph slip ``slip = gamma`` in ``[0, inf]`` (inf, the default: no slip;
    ``None`` means the default) and the skeleton's Poisson ratio in ``[0, 1/2]`` (deformation
    only).  Force free in this model."""

    alpha: float
    alpha0: float = 0.0
    darcy: float = 0.0
    slip: float = math.inf
    poisson: float = 0.25

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        a = _alpha(self.alpha)
        set_(self, "alpha", a)
        set_(self, "alpha0", validate.interval("alpha0", 0.0 if self.alpha0 is None else self.alpha0, 0.0, a,
                                               lo_open=False))
        set_(self, "darcy", validate.interval("darcy", self.darcy, 0.0, math.inf, lo_open=False))
        g = math.inf if self.slip is None else self.slip
        try:
            g = float(g)
        except (TypeError, ValueError):
            raise ParameterError(f"slip must lie in [0, inf], got {self.slip!r}") from None
        if math.isnan(g) or g < 0:
            raise ParameterError(f"slip must lie in [0, inf], got {self.slip!r}")
        set_(self, "slip", g)
        nu = 0.25 if self.poisson is None else self.poisson
        set_(self, "poisson", validate.interval("poisson", nu, 0.0, 0.5, lo_open=False, hi_open=False))

    coated = True

    @property
    def gamma_tilde(self) -> float:
        """Effective slip ``gamma / sqrt(darcy)`` on the tube radius (3.31), (4.43)."""
        return self.response().gamma_tilde

    def response(self):
        """The coating's per-degree closure (:class:`harmonic.coating.CoatedSphere`)."""
        from .coating import CoatedSphere

        return CoatedSphere(self.alpha, self.alpha0, self.darcy, self.slip)


@dataclass(frozen=True)
class Spheroid:
    """A rigid spheroid on the axis: equatorial radius ``alpha``, axial semi-axis
    ``alpha * aspect`` (``aspect`` in (1, 20] prolate, [0.05, 1) oblate, 1 the sphere)."""

    alpha: float
    aspect: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "alpha", _alpha(self.alpha))
        r = validate.interval("aspect", self.aspect, 0.05, 20.0, lo_open=False, hi_open=False)
        object.__setattr__(self, "aspect", r)

    coated = False

    @property
    def shape(self) -> str:
        return "sphere" if self.aspect == 1.0 else "prolate" if self.aspect > 1.0 else "oblate"

    @property
    def volume(self) -> float:
        return 4.0 / 3.0 * math.pi * self.alpha**3 * self.aspect


@dataclass(frozen=True)
class Body:
    """A rigid body of revolution on the axis given by its generating curve.

    ``curve`` is a :class:`harmonic.curve.GeneratingCurve` (or any object with its duck type:
    ``alpha``, the largest distance from the axis in tube radii, in (0, 1); ``volume``;
    ``evaluate(t)`` for ``t in [0, pi]`` from pole to pole).  The geometry lives in
    :mod:`harmonic.curve`; this description only carries it to a route.
    """

    curve: Any

    def __post_init__(self) -> None:
        for name in ("alpha", "volume", "evaluate"):
            if not hasattr(self.curve, name):
                raise ParameterError(f"curve must be a harmonic.curve.GeneratingCurve (it has no {name!r})")
        _alpha(self.curve.alpha, "curve (its largest radius alpha)")

    shape = "curve"
    coated = False
    aspect = math.nan

    @property
    def alpha(self) -> float:
        return float(self.curve.alpha)

    @property
    def volume(self) -> float:
        return float(self.curve.volume)


Particle = Sphere | CoatedCell | Spheroid | Body
DESCRIPTIONS = (Sphere, CoatedCell, Spheroid, Body)


def describe(alpha: object, *, alpha0: float | None = None, darcy: float | None = None,
             slip: float | None = None, poisson: float | None = None, shape: str = "sphere",
             aspect: float = 1.0, curve: object = None) -> Particle:
    """The description behind a route's keyword call (the short form).

    ``alpha`` may already be a description; then no other particle keyword may be given.
    Otherwise the particle is coated exactly when ``darcy`` is given, a spheroid for
    ``shape`` "prolate"/"oblate", a body of revolution for ``shape="curve"`` (with ``curve``).
    """
    keywords = {"alpha0": alpha0, "darcy": darcy, "poisson": poisson, "curve": curve}
    if isinstance(alpha, DESCRIPTIONS):
        given = [k for k, v in keywords.items() if v is not None]
        if slip is not None and slip != math.inf:
            given.append("slip")
        if shape != "sphere" and shape != alpha.shape:
            given.append("shape")
        if aspect != 1.0 and aspect != alpha.aspect:
            given.append("aspect")
        if given:
            raise ParameterError(f"{', '.join(given)}: give either a particle description or its keywords, "
                                 "not both")
        return alpha
    if shape not in SHAPES:
        raise ParameterError(f"shape must be one of {SHAPES}, got {shape!r}")
    if shape == "curve" or curve is not None:
        if shape != "curve" or darcy is not None or alpha0 is not None:
            raise ParameterError("curve: give shape='curve' with curve=GeneratingCurve (rigid, no coating)")
        if curve is None:
            raise ParameterError("curve: shape='curve' needs curve=GeneratingCurve")
        return Body(curve)
    if darcy is None:
        if alpha0 not in (None, 0, 0.0):
            raise ParameterError("alpha0 needs darcy: a coated particle is given by its Darcy number")
        if slip not in (None, math.inf):
            raise ParameterError("slip needs darcy: a coated particle is given by its Darcy number")
        if poisson is not None and poisson != 0.25:
            raise ParameterError("poisson needs darcy: the rigid particle's solid is incompressible (Chapter 2)")
        if shape == "sphere":
            if aspect != 1.0:
                raise ParameterError(f"aspect must be 1 for shape 'sphere', got {aspect!r}")
            return Sphere(alpha)
        sp = Spheroid(alpha, aspect)
        if sp.shape != shape:
            rng = "(1, 20]" if shape == "prolate" else "[0.05, 1)"
            raise ParameterError(f"aspect of a {shape} spheroid must lie in {rng}, got {aspect!r}")
        return sp
    if shape != "sphere":
        raise ParameterError("shape: a coated particle is a sphere")
    return CoatedCell(alpha, 0.0 if alpha0 is None else alpha0, darcy, slip, poisson)


@dataclass(kw_only=True)
class Factors:
    """What every result on the axis gives (keyword-only fields): the wall factors ``K, D`` (2.45),
    the velocity ``V`` and its parts ``V_hat = D/K``, ``V_tilde`` (2.46)-(2.47) and the extra
    pressure drop ``dP_extra`` (4.5); the base of :class:`Solution` and of the references'
    records (``compare.references.SmallAlpha``)."""

    K: float
    D: float
    V: float
    V_hat: float
    V_tilde: float
    dP_extra: float


@dataclass(kw_only=True)
class Solution(Factors):
    """The interface every route's result has (``mor``, ``bie``; rigid, coated, any shape): the
    base of every route's result class, which declares the shared fields once (keyword-only).

    Attributes
    ----------
    method : str
        "mor" or "bie".
    particle : Sphere | CoatedCell | Spheroid | Body
        The description that was solved.
    alpha, force, tol : float
        Equatorial radius, body force per unit volume (the solved one for a prescribed
        velocity), tolerance.
    K, D, V, V_hat, V_tilde, dP_extra : float
        Wall factors (2.45), velocity and its parts (2.46)-(2.47), extra pressure drop (4.5).
    converged : bool
        ``error_estimate <= tol`` (:mod:`harmonic.refine`).
    error_estimate : float
        The largest of ``estimates``.
    estimates : dict
        Estimated error of each bounded result, measured as ``tol`` bounds it: ``K``, ``D``
        relative; ``V`` over ``|V_hat| + |V_tilde|`` (``force`` over its two terms when the
        velocity is prescribed); ``dP_extra`` over ``|dP_P| + |V dP_T|``.
    elapsed_s : float
        Wall time of the solve alone (import and compilation excluded).

    Methods
    -------
    traction(theta)
        ``(f_n, f_t)`` of the fluid on the particle (``sigma_rr, sigma_rtheta`` on a sphere).
    surface_displacement(theta, which="outer")
        Leading-order, eps-free radial displacement of the surface.
    to_dict()
        JSON-ready summary.
    """

    method: str
    alpha: float
    force: float
    tol: float
    converged: bool
    error_estimate: float
    elapsed_s: float
    estimates: dict[str, float] = field(default_factory=dict)


def plain(values: dict) -> dict:
    """``values`` JSON-ready: numpy (and Python) floats as ``float``, integers as ``int``, the rest
    (bools, strings, None, dicts) as they are -- every route's ``to_dict``."""
    return {k: (float(v) if isinstance(v, (float, np.floating)) else
                int(v) if isinstance(v, (int, np.integer)) and not isinstance(v, bool) else v)
            for k, v in values.items()}


class SurfaceTraction(tuple):
    """Traction of the fluid on the particle at curve parameters ``theta``: unpacks as
    ``(f_n, f_t)`` -- normal and tangential (``sigma_rr, sigma_rtheta`` on a sphere) -- and
    gives every component by name (``t["f_n"]``, ``t.f_z`` where the route has it)."""

    def __new__(cls, f_n: Any, f_t: Any, **components: Any) -> SurfaceTraction:
        obj = super().__new__(cls, (f_n, f_t))
        obj._components = {"f_n": f_n, "f_t": f_t, **components}
        return obj

    def __getitem__(self, key):  # type: ignore[override]
        if isinstance(key, str):
            return self._components[key]
        return tuple.__getitem__(self, key)

    def __getattr__(self, name: str) -> Any:
        try:
            return self.__dict__["_components"][name]
        except KeyError:
            raise AttributeError(name) from None

    def keys(self):
        return self._components.keys()
