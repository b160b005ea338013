"""The result of the unbounded framework (:func:`harmonic.unbounded.solve`): fluid, Darcy and
skeleton fields of the coated cell in an unbounded Stokes flow (units and frame of
:mod:`harmonic.unbounded`)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from . import lamb, validate
from . import solid_harmonics as sh
from .coating import CoatedSphere
from .exceptions import ParameterError
from .lamb_flows import LambFlow, uniform
from .poroelastic import DegreeSolution


@dataclass(frozen=True)
class UnboundedSolution:
    """The coated cell in an unbounded flow: fluid, Darcy and skeleton fields.

    Attributes
    ----------
    velocity : ndarray (3,)
        ``V_tr``, the particle's translational velocity in the lab frame.
    rotation : ndarray (3,)
        ``Omega``, its angular velocity.
    force, torque : ndarray (3,)
        Force and torque of the fluid on the particle (zero for a free particle).
    cell_pressure : float
        ``p_c`` (the constant part of the Darcy pressure; no breathing at leading order).
    keys : list of (l, m)
        The modes, ``l >= 1``, in the order of the per-mode arrays.
    """

    sphere: CoatedSphere
    poisson: float
    flow: LambFlow
    velocity: np.ndarray
    rotation: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    cell_pressure: float
    free: bool
    keys: list
    # per mode (Y-normalised Sampson / toroidal coefficients, particle frame)
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    Ht: np.ndarray          # toroidal background (regular) w = Ht r^l
    H: np.ndarray           # toroidal disturbance (irregular) w = H r^(-l-1)
    darcy_c: np.ndarray     # p_p = c (r^l + beta_l r^(-l-1)) Y
    tau: np.ndarray         # spheroidal fluid traction on r = 1: tau grad_s Y
    tau_t: np.ndarray       # toroidal fluid traction on r = 1: tau_t grad_s Y x e_r
    solid: tuple            # DegreeSolution per mode (None if not free)
    solid_t: np.ndarray     # (a, b) of the toroidal skeleton w = a r^l + b r^(-l-1), per mode
    balance_residual: float
    samples: dict | None = None   # {"theta", "phi", "u_r", "u_r_inner"} if asked for in solve()
    model_validity: object = None  # the coating's range (harmonic.coating_validity), no wall

    # ------------------------------------------------------------------ helpers
    @property
    def alpha0(self) -> float:
        return self.sphere.core

    @property
    def gamma_tilde(self) -> float:
        return self.sphere.g

    def _require_solid(self) -> None:
        if self.solid is None:
            raise ParameterError("the skeleton is solved for a free particle only (force and torque zero); "
                                 "this solution has a prescribed motion")

    def _norms(self) -> np.ndarray:
        return np.array([sh.norm(l) for l, _ in self.keys])

    def lamb_disturbance(self) -> LambFlow:
        """The disturbance as irregular Lamb coefficients ``Phi^I, P^I, Psi^I`` (same key form)."""
        phi, pres, psi = {}, {}, {}
        for i, (l, m) in enumerate(self.keys):
            N = sh.norm(l)
            phi[(l, m)] = -self.A[i] / ((l + 1) * N)
            pres[(l, m)] = 2 * (2 * l - 1) * self.B[i] / ((l + 1) * N)
            psi[(l, m)] = self.H[i] / N
        return LambFlow(phi, pres, psi)

    def background(self, frame: str = "particle") -> LambFlow:
        """The background flow, in the particle frame (``v_e - V_tr``) or the lab frame."""
        if frame == "lab":
            return self.flow
        if frame != "particle":
            raise ParameterError(f"frame must be 'particle' or 'lab', got {frame!r}")
        return self.flow + uniform(-self.velocity)

    # ------------------------------------------------------------------ fluid (r >= 1)
    def _fluid_terms(self, frame: str):
        bg_v, bg_s = self.background(frame)._terms()
        d = self.lamb_disturbance()
        dv, ds = lamb.lamb_terms(d.phi, d.pressure, d.psi, irregular=True)
        return bg_v + dv, bg_s + ds

    def fluid_velocity(self, X, *, frame: str = "particle", gradient: bool = False):
        """Velocity outside the particle (``|X| >= 1``); with ``gradient`` also ``dv_i/dx_j``."""
        vt, _ = self._fluid_terms(frame)
        return lamb.vector(X, vt, gradient=gradient)

    def fluid_pressure(self, X) -> np.ndarray:
        """Stokes pressure outside the particle (gauge: ``pressure[(0, 0)]`` of the flow)."""
        _, st = self._fluid_terms("particle")
        return lamb.scalar(X, st)[0]

    def fluid_stress(self, X) -> np.ndarray:
        """Newtonian stress tensor (3.5) outside the particle, ``(..., 3, 3)``."""
        vt, st = self._fluid_terms("particle")
        _, J = lamb.vector(X, vt)
        p, _ = lamb.scalar(X, st)
        return lamb.stress(J, p)

    # ------------------------------------------------------------------ Darcy (alpha0 <= r <= 1)
    def _darcy_terms(self):
        p0 = self.flow.pressure.get((0, 0), 0.0)
        terms = [(0, 0, False, p0)]
        for i, (l, m) in enumerate(self.keys):
            N = sh.norm(l)
            c = self.darcy_c[i] / N
            terms.append((l, m, False, c))
            b = float(self.sphere.beta(l))
            if b != 0.0:
                terms.append((l, m, True, c * b))
        return terms

    def darcy_pressure(self, X, *, gradient: bool = False):
        """Darcy (pore) pressure ``p_p`` in the coating (3.43), (3.53)."""
        p, g = lamb.scalar(X, self._darcy_terms())
        return (p, g) if gradient else p

    def darcy_flux(self, X) -> np.ndarray:
        """Darcy flux ``phi_f0 (v_p - v_s) = -kappa_0 grad p_p`` (3.10)."""
        _, g = lamb.scalar(X, self._darcy_terms())
        return -self.sphere.darcy * g

    def total_flux(self, X) -> np.ndarray:
        """Total internal flux ``q = -kappa_0 grad p_p + Omega x x`` (3.12), particle frame."""
        X = np.asarray(X, float)
        return self.darcy_flux(X) + np.cross(self.rotation, X)

    # ------------------------------------------------------------------ skeleton (alpha0 <= r <= 1)
    def _solid_terms(self):
        """Vector terms of ``u`` and scalar terms of ``lambda div u`` (kept in closed form, so the
        incompressible skeleton ``nu = 1/2`` has its finite elastic pressure)."""
        self._require_solid()
        terms, lam = [], []
        for i, (l, m) in enumerate(self.keys):
            N = sh.norm(l)
            sol: DegreeSolution | None = self.solid[i]
            for (Uc, Wc, p, lam_div, Rn), c in (() if sol is None else zip(sol.terms, sol.coef)):
                if c == 0.0:
                    continue
                c = c / N * Rn ** (-p)       # poroelastic terms are (r / Rn)^p
                if p == l - 1:
                    terms.append((l, m, False, "grad", c * Wc))
                elif p == -l - 2:
                    terms.append((l, m, True, "grad", c * Wc))
                elif p == l + 1:
                    terms.append((l, m, False, "r2grad", c * Wc))
                    terms.append((l, m, False, "xh", c * (Uc - l * Wc)))
                    lam.append((l, m, False, c * lam_div))
                elif p == -l:
                    terms.append((l, m, True, "r2grad", c * Wc))
                    terms.append((l, m, True, "xh", c * (Uc + (l + 1) * Wc)))
                    lam.append((l, m, True, c * lam_div))
                else:  # pragma: no cover - the basis of poroelastic has only these powers
                    raise RuntimeError(f"unexpected power {p} in degree {l}")
            a, b = self.solid_t[i]
            if a != 0.0:
                terms.append((l, m, False, "curl", a / N))
            if b != 0.0:
                terms.append((l, m, True, "curl", b / N))
        return terms, lam

    def displacement(self, X, *, gradient: bool = False):
        """Skeleton displacement ``u`` (on ``eps a_1``) in the coating; with ``gradient`` also ``du_i/dx_j``."""
        return lamb.vector(X, self._solid_terms()[0], gradient=gradient)

    def porosity_change(self, X) -> np.ndarray:
        """``div u``: ``(phi_f - phi_f0) / (1 - phi_f0) = eps div u`` (3.9)."""
        _, J = self.displacement(X, gradient=True)
        return np.trace(J, axis1=-2, axis2=-1)

    def lambda_div(self, X) -> np.ndarray:
        """``lambda div u`` with ``lambda = 2 nu/(1 - 2 nu)``, from its closed form (finite at ``nu = 1/2``,
        where it is the elastic pressure of the incompressible skeleton, (C.79))."""
        return lamb.scalar(X, self._solid_terms()[1])[0]

    def effective_stress(self, X) -> np.ndarray:
        """Terzaghi effective stress (3.16) ``lambda (div u) I + 2 e(u)`` (on ``mu_s eps``)."""
        vt, st = self._solid_terms()
        _, J = lamb.vector(X, vt)
        lam_div = lamb.scalar(X, st)[0]
        return lam_div[..., None, None] * np.eye(3) + J + np.swapaxes(J, -1, -2)

    # ------------------------------------------------------------------ on the surfaces (fast)
    def _surface_UW(self, r: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per mode ``U(r)``, ``W(r)`` (spheroidal) and ``w(r)`` (toroidal) of the skeleton."""
        U = np.zeros(len(self.keys))
        W = np.zeros(len(self.keys))
        rr = np.array(r, float)
        for i, d in enumerate(self.solid):
            if d is not None:
                u, v, _ = d.UW(rr)
                U[i], W[i] = float(u), float(v)
        ls = np.array([l for l, _ in self.keys], float)
        a, b = self.solid_t[:, 0], self.solid_t[:, 1]
        w = a * r**ls + (b * r ** (-ls - 1) if r > 0 else 0.0)
        return U, W, w

    def surface_displacement(self, theta, phi, which: str = "outer") -> np.ndarray:
        """``u_r`` on ``r = 1`` ("outer") or ``r = alpha0`` ("inner"): ``|r_i| = alpha_i + eps u_r`` (3.24)."""
        self._require_solid()
        r = _surface_radius(self, which)
        theta, phi = np.broadcast_arrays(np.asarray(theta, float), np.asarray(phi, float))
        if r == 0.0:
            return np.zeros(theta.shape)
        U, _, _ = self._surface_UW(r)
        Y = sh.table(self.keys[-1][0], theta, phi)[1:]
        return np.tensordot(U, Y, axes=1)

    def surface_samples(self, theta, phi) -> dict[str, np.ndarray]:
        """``{"theta", "phi", "u_r", "u_r_inner"}``: the radial displacement on both surfaces (one
        evaluation of the harmonics; ``u_r_inner`` is zero when ``alpha0 = 0``)."""
        self._require_solid()
        theta, phi = np.broadcast_arrays(np.asarray(theta, float), np.asarray(phi, float))
        Y = sh.table(self.keys[-1][0], theta, phi)[1:]
        out = {"theta": theta, "phi": phi, "u_r": np.tensordot(self._surface_UW(1.0)[0], Y, axes=1)}
        a0 = self.sphere.core
        out["u_r_inner"] = np.tensordot(self._surface_UW(a0)[0], Y, axes=1) if a0 > 0 else np.zeros(theta.shape)
        return out

    def surface_vector_displacement(self, theta, phi, which: str = "outer") -> tuple[np.ndarray, ...]:
        """``(u_r, u_theta, u_phi)`` on a surface (spherical components)."""
        self._require_solid()
        r = _surface_radius(self, which)
        theta, phi = np.broadcast_arrays(np.asarray(theta, float), np.asarray(phi, float))
        ur = np.zeros(theta.shape)
        ut = np.zeros(theta.shape)
        up = np.zeros(theta.shape)
        if r == 0.0:
            return ur, ut, up
        U, W, w = self._surface_UW(r)
        for i, (l, m) in enumerate(self.keys):
            if U[i] == 0.0 and W[i] == 0.0 and w[i] == 0.0:
                continue
            Y, Yt, Yps = sh.surface(l, m, theta, phi)
            ur += U[i] * Y
            # grad_s Y = Yt e_th + Yps e_ph;  grad_s Y x e_r = Yps e_th - Yt e_ph
            ut += W[i] * Yt + w[i] * Yps
            up += W[i] * Yps - w[i] * Yt
        return ur, ut, up

    def deformed_surface(self, theta, phi, eps: float, which: str = "outer") -> np.ndarray:
        """Points ``alpha_i e_r + eps u(alpha_i)`` (3.23), shape ``(..., 3)``."""
        eps = validate.real("eps", eps)
        r = _surface_radius(self, which)
        theta, phi = np.broadcast_arrays(np.asarray(theta, float), np.asarray(phi, float))
        ur, ut, up = self.surface_vector_displacement(theta, phi, which)
        st, ct, sp, cp = np.sin(theta), np.cos(theta), np.sin(phi), np.cos(phi)
        er = np.stack([st * cp, st * sp, ct], -1)
        et = np.stack([ct * cp, ct * sp, -st], -1)
        ep = np.stack([-sp, cp, 0 * st], -1)
        return (r + eps * ur)[..., None] * er + eps * (ut[..., None] * et + up[..., None] * ep)

    def mode(self, l: int, m: int) -> int:
        """Index of ``(l, m)`` in the per-mode arrays (``ParameterError`` if absent)."""
        try:
            return self.keys.index((l, m))
        except ValueError:
            raise ParameterError(f"mode (l, m) = ({l}, {m}) is not in this solution") from None


def _surface_radius(sol: UnboundedSolution, which: str) -> float:
    if which == "outer":
        return 1.0
    if which == "inner":
        return sol.sphere.core
    raise ParameterError(f"which must be 'outer' or 'inner', got {which!r}")


@lru_cache(maxsize=64)
def _norms(lmax: int) -> np.ndarray:
    return np.array([sh.norm(l) for l in range(lmax + 1)])
