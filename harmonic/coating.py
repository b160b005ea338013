"""The harmonic coating solver: a Darcy coating with Beavers-Joseph slip on an impermeable core.

One implementation of the per-degree interfacial closure, shared by every route (the
unbounded 3-D framework of Chapter 3, the method of reflections and the boundary-integral
solver of Chapter 4).  The particle is spherically symmetric, so the closure of a poloidal
field of degree ``l`` does not depend on the order ``m``; it is written here for the
Sampson modes of :mod:`harmonic.modes` (degree ``n = l + 1``), whose angular parts
``P_{n-1}`` and ``sin(theta) Q_n`` stand for ``Y_lm`` and its surface gradient.

Geometry and material, in the scene's length unit: outer radius ``a`` (the thesis'
``alpha_1``), core radius ``a0 = alpha_0`` in ``[0, a)``, Darcy number ``darcy = kappa_0``
(permeability over the length unit squared), Beavers-Joseph slip ``gamma >= 0``
(``inf`` = no slip).  The effective slip is ``gamma_tilde = gamma / sqrt(kappa_0)`` in the
same unit (docs/conventions.md).  Only the dimensionless combinations on the particle radius
enter: ``k = kappa_0 / a**2`` (the Darcy number of Chapter 3), ``g = gamma_tilde a =
gamma / sqrt(k)``, and ``rho = a0 / a``.

Darcy pressure in the coating (3.42)-(3.43), (3.48), (4.69)::

    p_p = c_l (r^l + beta_l r^(-l-1)) Y_lm,   beta_l = l a0^(2l+1) / (l + 1)   (dp_p/dr = 0 at a0)

with the Dirichlet-to-Neumann factor on ``r = a`` (docs/coating_closure.md)::

    a Lambda_l = l [1 - rho^(2l+1)] / [1 + (l/(l+1)) rho^(2l+1)].

Interfacial conditions on ``r = a`` (3.28)-(3.31), (4.41)-(4.44): ``v_r = -kappa_0 dp_p/dr``,
``sigma_rr = -p_p``, ``sigma_rtheta = gamma_tilde (v_theta - q_theta)`` with the Darcy flux
``q = -kappa_0 grad p_p`` (particle frame, no rotation; the sign is fixed by Basset's slip
sphere, docs/seed_errata.md).  Eliminating ``c_l`` gives, per mode with the total radial function
``f`` of the fluid (``N2 = n(n-1)``, ``p`` the pressure coefficient)::

    k [-a^3 p + 2 (a f' - 2 f)] - f / (a Lambda) = 0
    -a^2 f''/N2 + (2 + g) a f'/N2 - (1 + g/(a Lambda)) f = 0

The limits: ``k -> 0`` gives Basset's slip sphere (``f = 0``), and with ``g -> inf`` the
rigid no-slip sphere (``f = f' = 0``); ``g = 0`` is perfect slip.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import validate
from .exceptions import ParameterError
from .modes import Modes


@dataclass(frozen=True)
class CoatedSphere:
    """A coated cell (``a0 > 0``) or poroelastic particle (``a0 = 0``) at rest.

    Parameters
    ----------
    radius : float
        Outer (coating) radius ``a > 0``.
    core : float
        Impermeable core radius ``a0`` in ``[0, a)``.
    darcy : float
        Darcy number ``kappa_0 >= 0`` in the same length unit (0 = impermeable).
    slip : float
        Beavers-Joseph slip parameter ``gamma >= 0`` (``inf`` = no slip, 0 = perfect slip).
    """

    radius: float
    core: float = 0.0
    darcy: float = 0.0
    slip: float = math.inf

    def __post_init__(self) -> None:
        a = validate.interval("radius", self.radius, 0.0, math.inf)
        object.__setattr__(self, "radius", a)
        a0 = validate.interval("alpha0", self.core, 0.0, a, lo_open=False, hi_open=True)
        object.__setattr__(self, "core", a0)
        k = validate.interval("darcy", self.darcy, 0.0, math.inf, lo_open=False)
        object.__setattr__(self, "darcy", k)
        object.__setattr__(self, "slip", validate.slip(self.slip))

    name = "coated"

    # ------------------------------------------------------------ dimensionless groups
    @property
    def k(self) -> float:
        """Darcy number on the particle radius, ``kappa_0 / a^2``."""
        return self.darcy / self.radius**2

    @property
    def g(self) -> float:
        """Effective slip on the particle radius, ``gamma / sqrt(k)`` (inf: no slip)."""
        if self.slip == 0.0:
            return 0.0
        if self.darcy == 0.0 or math.isinf(self.slip):
            return math.inf
        return self.slip / math.sqrt(self.k)

    @property
    def gamma_tilde(self) -> float:
        """Effective slip ``gamma / sqrt(kappa_0)`` in the scene's length unit."""
        return self.g / self.radius

    def dtn(self, ell: np.ndarray) -> np.ndarray:
        """``a Lambda_l``: Dirichlet-to-Neumann factor of the coating for degrees ``l``."""
        ell = np.asarray(ell, dtype=float)
        rho = self.core / self.radius
        e = rho ** (2 * ell + 1)
        return ell * (1 - e) / (1 + ell / (ell + 1) * e)

    def darcy_profile(self, ell) -> tuple[np.ndarray, np.ndarray]:
        """``(b, norm)`` of the normalised Darcy pressure of degree ``l`` (3.43), (3.48)::

            p_p(r) = Pi [(r/a)^l + b (a0/r)^(l+1)] / norm,   b = l rho^l / (l+1),  norm = 1 + b rho^(l+1)

        with ``Pi`` its value on ``r = a`` and ``rho = a0/a`` (``dp_p/dr = 0`` at ``a0``); the
        form of :meth:`beta` rescaled so that nothing overflows for tiny cores or high degrees.
        """
        ell = np.asarray(ell, dtype=float)
        rho = self.core / self.radius
        b = ell * rho**ell / (ell + 1)
        return b, 1 + b * rho ** (ell + 1)

    def beta(self, ell: np.ndarray) -> np.ndarray:
        """``beta_l = l a0^(2l+1) / (l + 1)`` of the Darcy pressure (3.53)."""
        ell = np.asarray(ell, dtype=float)
        return ell * self.core ** (2 * ell + 1) / (ell + 1)

    # ------------------------------------------------------------ the closure
    def surface_closure(self, n: np.ndarray) -> np.ndarray:
        """The interfacial conditions of degree ``n`` on the surface quantities -- the closure.

        With the scaled surface series ``a^2 v_r, a^2 v_t`` (velocity on ``P_{n-1}``,
        ``sin(theta) Q_n``; particle frame) and ``a^3 s_rr, a^3 s_rt`` (fluid traction), the
        conditions (4.41)-(4.44) / (3.28)-(3.33) read, per degree (``l = n - 1``,
        ``N2 = n(n-1)``, ``Lambda`` = :meth:`dtn`, ``k``, ``g`` the groups above)::

            row 0:  a^2 v_r - k Lambda a^3 s_rr = 0              (Darcy inflow  v_r = kappa Lambda_l s_rr)
            row 1:  a^3 s_rt - g (a^2 v_t + k N2 a^3 s_rr) = 0   (Beavers-Joseph with q_t = -kappa N2 s_rr / a)

        Row 1 is divided by ``g`` when ``g > 1`` (exactly ``-(a^2 v_t + k N2 a^3 s_rr)`` for no
        slip).  Returns shape ``(len(n), 2, 4)`` on ``(a^2 v_r, a^2 v_t, a^3 s_rr, a^3 s_rt)``.
        Every route applies the coating through this one function (the MoR via :meth:`rows`,
        the boundary integrals directly on the projected surface series).
        """
        n = np.asarray(n, dtype=float)
        N2 = n * (n - 1)
        lam = self.dtn(n - 1)
        k, g = self.k, self.g
        M = np.zeros((n.size, 2, 4))
        M[:, 0, 0] = 1.0
        M[:, 0, 2] = -k * lam
        if math.isinf(g):
            M[:, 1, 1] = -1.0
            M[:, 1, 2] = -k * N2
        elif g > 1.0:
            M[:, 1, 3] = 1.0 / g
            M[:, 1, 1] = -1.0
            M[:, 1, 2] = -k * N2
        else:
            M[:, 1, 3] = 1.0
            M[:, 1, 1] = -g
            M[:, 1, 2] = -g * k * N2
        return M

    @staticmethod
    def surface_map(n: np.ndarray) -> np.ndarray:
        """``(a^2 v_r, a^2 v_t, a^3 s_rr, a^3 s_rt)`` of the scaled mode coefficients ``(A, B, C, D)``
        on ``r = a`` (the formulas of :meth:`harmonic.modes.Modes.on_sphere`); ``(len(n), 4, 4)``."""
        n = np.asarray(n, dtype=float)
        f = np.stack([np.ones_like(n)] * 4, axis=-1)
        f1 = np.stack([1 - n, 3 - n, n, n + 2], axis=-1)
        f2 = np.stack([(1 - n) * (-n), (3 - n) * (2 - n), n * (n - 1), (n + 2) * (n + 1)], axis=-1)
        p = np.stack([0 * n, 2 * (2 * n - 3) / n, 0 * n, 2 * (2 * n + 1) / (n - 1)], axis=-1)
        N2 = (n * (n - 1))[:, None]
        return np.stack([f, -f1, -p + 2 * (f1 - 2 * f), -(f2 - 2 * f1 + N2 * f)], axis=1)

    def rows(self, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The two interfacial rows per degree on the scaled coefficients ``(A, B, C, D)``:
        :meth:`surface_closure` composed with :meth:`surface_map`.

        Returns ``(M, lam)``: ``M`` of shape ``(len(n), 2, 4)``, and the DtN factors ``a Lambda_l``.
        """
        n = np.asarray(n, dtype=float)
        lam = self.dtn(n - 1)
        # recombine the rows as k (normal stress) - f / Lambda and the slip row over N2 (plus
        # g or 1 times row 0): the scaling behind the breakdown diagnostics of harmonic.unbounded
        T = np.zeros((n.size, 2, 2))
        T[:, 0, 0] = -1.0 / lam
        T[:, 1, 0] = -(self.g if self.g <= 1.0 else 1.0) / lam
        T[:, 1, 1] = 1.0 / (n * (n - 1))
        return T @ self.surface_closure(n) @ self.surface_map(n), lam

    def matrix(self, n: np.ndarray) -> np.ndarray:
        """Response matrices ``R[i]`` with ``(A, B)_i = R[i] @ (C, D)_i`` (scaled coefficients)."""
        M, _ = self.rows(n)
        MAB = M[:, :, :2]
        MCD = M[:, :, 2:]
        return -np.linalg.solve(MAB, MCD)

    def prescribed_velocity(self, n, radius, v_r, v_t):  # pragma: no cover - not a rigid surface
        raise ParameterError("a prescribed surface velocity is defined for rigid particles only")

    # ------------------------------------------------------------ the coating's fields
    def darcy_surface_pressure(self, fluid: Modes) -> np.ndarray:
        """Darcy pressure coefficients ``Pi_n`` on ``r = a`` (``p_p = sum Pi_n P_{n-1}``).

        By (3.30) the Darcy pressure equals minus the fluid normal stress on ``r = a``.
        ``fluid``: the fluid modes, or directly a traction series (``n, s_rr``).
        """
        ser = fluid.on_sphere() if isinstance(fluid, Modes) else fluid
        return -np.asarray(ser.s_rr, float)

    def darcy_pressure(self, fluid: Modes, r: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """Darcy pressure ``p_p`` in the coating ``a0 <= r <= a`` (3.43), (4.69)."""
        r, theta = np.broadcast_arrays(np.asarray(r, float), np.asarray(theta, float))
        from .legendre import mode_functions

        P, _ = mode_functions(fluid.n, np.cos(theta))
        coef = self._radial_pressure(fluid, r)
        return (coef * P).sum(axis=0)

    def _radial_pressure(self, fluid: Modes, r: np.ndarray, derivative: bool = False) -> np.ndarray:
        """``p_p`` (or ``dp_p/dr``) radial factors per degree, normalised so nothing overflows:
        ``Pi [(r/a)^l + b (a0/r)^(l+1)] / [1 + b rho^(l+1)]``, ``b = l rho^l/(l+1)``."""
        ell = (fluid.n - 1).astype(float).reshape((-1,) + (1,) * np.ndim(r))
        a, a0 = self.radius, self.core
        b, norm = self.darcy_profile(ell)
        Pi = self.darcy_surface_pressure(fluid).reshape(ell.shape)
        x = np.asarray(r, float) / a
        with np.errstate(divide="ignore", invalid="ignore"):
            y = np.where(a0 > 0, a0 / np.asarray(r, float), 0.0)
        if not derivative:
            return Pi * (x**ell + b * y ** (ell + 1)) / norm
        return Pi * (ell * x ** (ell - 1) / a - b * (ell + 1) * y ** (ell + 2) / np.where(a0 > 0, a0, 1.0)) / norm

    def darcy_flux(self, fluid: Modes, r: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Darcy flux ``q = -kappa_0 grad p_p`` (3.10), (4.70)-(4.71): ``(q_r, q_theta)``.

        In the particle frame with no rotation this is also the total flux ``q`` (3.12).
        """
        from .legendre import mode_functions

        r, theta = np.broadcast_arrays(np.asarray(r, float), np.asarray(theta, float))
        P, Q = mode_functions(fluid.n, np.cos(theta))
        dr = self._radial_pressure(fluid, r, derivative=True)
        val = self._radial_pressure(fluid, r)
        # d/dtheta P_l = -sin(theta) P_l' = -sin(theta) n(n-1) Q_n
        nn = (fluid.n * (fluid.n - 1)).astype(float).reshape((-1,) + (1,) * r.ndim)
        q_r = -self.darcy * (dr * P).sum(axis=0)
        q_t = self.darcy * (val * nn * Q).sum(axis=0) * np.sin(theta) / r
        return q_r, q_t
