"""The common result of both fsi routes (:class:`FsiSolution`).

Conventions: tube radius 1, velocities on the Poiseuille centre-line speed, stresses on
``mu_f V0 / rho0`` (2.15)-(2.16); the particle's undeformed radius is ``alpha`` and its
material points are labelled by the reference polar angle ``theta`` (0 = the downstream
pole).  Displacements are physical (``x - X``, tube radii), i.e. ``eps u`` of (2.17).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .continuation import Step
from .features import contour_features


@dataclass(frozen=True)
class Surface:
    """The deformed particle boundary, sampled at reference angles ``theta``.

    Attributes
    ----------
    theta : reference polar angle of each material point, from 0 (front) to pi (back)
    z, rho : its current position (particle centre at z = 0 in the reference)
    u_z, u_rho : its displacement ``x - X``
    t_z, t_rho : fluid traction ``sigma_f n`` on the particle there (n the outward normal)
    """

    theta: np.ndarray
    z: np.ndarray
    rho: np.ndarray
    u_z: np.ndarray
    u_rho: np.ndarray
    t_z: np.ndarray
    t_rho: np.ndarray


@dataclass(frozen=True)
class Prediction:
    """The small-deformation answer beside the finite one: V^(0) and alpha e_r + eps u^(0)."""

    V: float
    z: np.ndarray
    rho: np.ndarray
    K: float
    D: float
    dP_extra: float


@dataclass
class FsiSolution:
    """A converged (or flagged) finite-deformation solution.

    Attributes
    ----------
    alpha, eps, force : inputs (force = body force per unit volume f; solved for when V given)
    V : particle velocity (lab frame)
    route : "ale" or "coupled"
    surface : :class:`Surface`
    K, D : wall-correction factors of the deformed shape, frozen, in the revised Faxen law
        ``F = 6 pi alpha (D - K V)`` (2.45) (alpha the undeformed = volume-equivalent radius)
    dP_extra : extra pressure drop (4.5)
    prediction : :class:`Prediction` (mor + harmonic.elastic at the same eps)
    history : continuation steps (eps, Newton iterations, residuals)
    error_estimate : estimated relative error of V, from one refinement
    surface_error : estimated error of the surface (max over the samples, tube radii)
    converged : ``error_estimate <= tol`` and ``surface_error <= surface_tol``
    checks : conservation identities of the discrete solution (relative volume change,
        force balance residual, ...)
    resolution : mesh and order used
    pressure, stress : callables ``(z, rho) -> values`` in the *reference* configuration
        of the particle: solid pressure p_s and Cauchy stress components
        ``{"zz", "zrho", "rhorho", "phiphi"}`` (current frame, (2.22)); None if unavailable
    state : the route's discrete solution (models, interface state), opaque: pass the result
        as ``start=`` of the next solve of a sweep in eps to continue from it
    """

    alpha: float
    eps: float
    force: float
    V: float
    route: str
    surface: Surface
    K: float
    D: float
    dP_extra: float
    prediction: Prediction
    history: list[Step]
    error_estimate: float
    converged: bool
    tol: float
    frame: str = "lab"
    surface_error: float = float("nan")
    surface_tol: float = float("nan")
    checks: dict[str, float] = field(default_factory=dict)
    resolution: dict[str, float] = field(default_factory=dict)
    elapsed_s: float = 0.0
    pressure: Callable | None = field(default=None, repr=False)
    stress: Callable | None = field(default=None, repr=False)
    #: the route's converged discrete state, for a warm start (``fsi.solve(..., start=this)``)
    state: object | None = field(default=None, repr=False, compare=False)

    @functools.cached_property
    def features(self) -> dict[str, float]:
        """Contour features of the meridian section: area, perimeter, circularity,
        deformation (1 - circularity), Taylor deformation (L - B)/(L + B) (computed once: the
        properties below read it)."""
        return contour_features(self.surface.z, self.surface.rho)

    @property
    def taylor_deformation(self) -> float:
        return self.features["taylor"]

    @property
    def area(self) -> float:
        return self.features["area"]

    @property
    def perimeter(self) -> float:
        return self.features["perimeter"]

    @property
    def circularity(self) -> float:
        return self.features["circularity"]

    @property
    def iterations(self) -> int:
        return sum(s.iterations for s in self.history)

    def departure(self) -> tuple[float, float]:
        """``(|V - V^(0)|, max |x - (alpha e_r + eps u^(0))|)`` over the sampled surface."""
        p = self.prediction
        d = np.hypot(self.surface.z - p.z, self.surface.rho - p.rho)
        return abs(self.V - p.V), float(np.max(d))
