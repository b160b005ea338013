"""A coated cell (or poroelastic particle) in any unbounded Stokes flow -- the seed's Chapter 3.

Units and frame (Chapter 3): lengths on the particle (outer coating) radius ``a_1 = 1``,
velocities on the background scale ``V_0``, stresses and pressures on ``mu V_0 / a_1``,
displacements on ``eps a_1`` with ``eps = mu V_0 / (mu_s a_1)`` (3.2).  ``darcy`` is the Darcy
number on the particle radius ``kappa_0 = kappa / a_1^2``, ``slip`` the Beavers-Joseph
parameter ``gamma`` (``inf`` = no slip), ``gamma_tilde = gamma / sqrt(kappa_0)``; ``alpha0`` the
cell radius in ``[0, 1)`` (0: poroelastic particle).  Fields are in the frame translating with
the particle (far field ``v -> v_e - V_tr``), in which the skeleton turns rigidly with
``Omega`` (3.1), (3.11).

Background flows: :mod:`harmonic.lamb_flows` (:class:`LambFlow`, :func:`uniform`, :func:`linear`,
:func:`shear`, :func:`poiseuille`, re-exported here); the result: :mod:`harmonic.unbounded_result`
(:class:`UnboundedSolution`).

Method (one implementation of the physics)
------------------------------------------
The particle is spherically symmetric, so every ``(l, m)`` decouples and nothing depends on
``m``.  Poloidal part: a degree-``l`` Lamb pair maps onto a Sampson radial function
``f(r) = A r^-l + B r^(2-l) + C r^(l+1) + D r^(l+3)`` (``v_r = f Y / r^2``) by::

    C = l N Phi*,  D = l N P* / (2(2l+3)),  A = -(l+1) N Phi^I,  B = (l+1) N P^I / (2(2l-1))

(``N = N_l``; derived from (D.22) and the pressures, tested against the Cartesian fields), and
the singular ``(A, B)`` follow from :class:`harmonic.coating.CoatedSphere` (the shared
closure: Darcy pressure with impermeable core, normal stress, Beavers-Joseph).  Toroidal part:
:mod:`harmonic.toroidal` ((3.52) with the rotation).  Force and torque (3.55)-(3.56)
``F = -4 pi P^I_{1,m}``, ``T = -8 pi Psi^I_{1,m}`` (``m = 1, -1, 0`` <-> ``x, y, z``); a free
particle has ``F = T = 0`` (3.57), which fixes ``V_tr`` and ``Omega`` (``Omega = Psi*_1``, half
the background vorticity, for every coating; ``gamma = 0`` takes that limit).  The skeleton:
:func:`harmonic.poroelastic.solve_degree` per ``(l, m)`` with the fluid's tangential traction
and the Darcy amplitude, plus the toroidal solid of :mod:`harmonic.toroidal`.

Pinning: zero mean displacement of the coating, ``int u dV = 0`` ((4.76) for every component),
and zero mean rotation, ``int x x u dV = 0``.  Degree 0: the volume constraint (3.26) gives no
breathing, so the cell pressure is ``p_c = p_c^0`` = the constant part of the Darcy pressure
= ``pressure[(0, 0)]`` (the seed's reference pressure; for ``alpha0 = 0`` the Darcy pressure
at the centre of the particle).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from . import solid_harmonics as sh
from . import toroidal, validate
from .coating import CoatedSphere
from .coating_validity import CoatingValidityWarning, assess
from .exceptions import ModelBreakdownError, ModelBreakdownWarning, ParameterError
from .lamb_flows import LambFlow, linear, poiseuille, shear, uniform
from .modes import Modes
from .poroelastic import DegreeSolution, solve_degree
from .unbounded_result import UnboundedSolution, _norms

__all__ = ["LambFlow", "TubePoiseuille", "UnboundedSolution", "linear", "poiseuille", "shear", "solve",
           "tube_poiseuille", "uniform"]


# ============================================================================ the solve
def _regime(sphere: CoatedSphere, l: int) -> str:
    return (f"Darcy-coating breakdown regime at degree l = {l} (alpha0 = {sphere.core:g}, "
            f"kappa0 = {sphere.darcy:g}, gamma = {sphere.slip:g}, gamma_tilde = {sphere.g:g}): an "
            "inviscid Darcy flow squeezed between the surface and the impermeable cell (large kappa0, "
            "gamma and alpha0; the seed's discussion near (3.106))")


def _check_regime(sphere: CoatedSphere, l: int, det: float, sign0: float, scale: float, what: str,
                  reference=None) -> None:
    """Error on a singular closure; warning beyond it, i.e. when the sign of ``det`` differs from the
    sign it has at ``alpha0 = 0`` (``sign0``, confirmed by ``reference()`` before warning)."""
    if not np.isfinite(det) or abs(det) <= 1e-13 * scale:
        raise ModelBreakdownError(f"{what} is singular: {_regime(sphere, l)}")
    if np.sign(det) != sign0 and (reference is None or np.sign(det) != np.sign(reference())):
        warnings.warn(f"beyond the singular surface of {what}: {_regime(sphere, l)}; the results are finite "
                      "but belong to the unphysical branch", ModelBreakdownWarning, stacklevel=4)
    elif abs(det) <= 1e-8 * scale:
        warnings.warn(f"close to the singular surface of {what} (relative determinant {abs(det) / scale:.1e}): "
                      f"{_regime(sphere, l)}; the tractions and deformation are amplified accordingly",
                      ModelBreakdownWarning, stacklevel=4)


_CLOSURE_SIGN = -1.0       # sign of det of the closure rows (A, B) at alpha0 = 0, every kappa0, gamma
_TRANSLATION_SIGN = 1.0    # sign of det of the free-translation system at alpha0 = 0


def _reference_rows(sphere: CoatedSphere, ns: np.ndarray) -> np.ndarray:
    return CoatedSphere(1.0, 0.0, sphere.darcy, sphere.slip).rows(ns)[0]

def _balance_residual(d: DegreeSolution, sphere: CoatedSphere, tau: float, Pi: float) -> float:
    """Mismatch of the four stress conditions of a degree-1 skeleton solution (zero if force free)."""
    rr, rt = d.stress(np.array([1.0]))
    out = max(abs(float(rr[0])), abs(float(rt[0]) - tau))
    a0 = sphere.core
    if a0 > 0:
        b = float(sphere.beta(1))
        rr0, rt0 = d.stress(np.array([a0]))
        out = max(out, abs(float(rr0[0]) - Pi * (a0 + b / a0**2) / (1 + b)), abs(float(rt0[0])))
    return out


def _translation_matrix(M1: np.ndarray) -> np.ndarray:
    """Free translation at degree 1: unknowns ``(A, V)`` with ``B = 0`` (zero force).

    ``M1 [A, 0, C - N_1 V, D] = 0``  ->  ``[M1[:, 0], -N_1 M1[:, 2]] (A, V) = -(M1[:, 2] C + M1[:, 3] D)``;
    singular exactly when the particle has no drag.
    """
    return np.stack([M1[:, 0], -sh.norm(1) * M1[:, 2]], axis=1)


def solve(flow: LambFlow, *, alpha0: float = 0.0, darcy: float, slip: float, poisson: float = 0.25,
          velocity=None, rotation=None, samples=None) -> UnboundedSolution:
    """Solve the coated cell (or poroelastic particle, ``alpha0 = 0``) in the background ``flow``.

    Parameters
    ----------
    flow : LambFlow
        Background (lab-frame) Stokes flow.
    alpha0 : float
        Cell radius in ``[0, 1)``.
    darcy : float
        Darcy number ``kappa_0 >= 0`` on the particle radius (0: impermeable coating).
    slip : float
        Beavers-Joseph ``gamma`` in ``[0, inf]`` (``inf``: no slip; 0: perfect slip).
    poisson : float
        Poisson's ratio of the skeleton, ``[0, 1/2]``.
    velocity, rotation : 3-vectors or None
        Prescribe ``V_tr`` and/or ``Omega`` instead of the free-particle conditions (3.57); the
        skeleton is then not solved (it needs zero force and torque).
    samples : (theta, phi) or None
        Angles at which to sample the radial displacement of both surfaces into
        ``result.samples`` (see :meth:`UnboundedSolution.surface_samples`).

    Returns
    -------
    UnboundedSolution
        ``velocity`` [3], ``rotation`` [3], ``force``/``torque`` [3], ``cell_pressure``,
        ``samples``, and the fields (fluid velocity/pressure/stress outside, Darcy pressure,
        Darcy and total flux, displacement, porosity change and effective stress in the coating).

    Raises
    ------
    ParameterError
        Inputs out of range (names the parameter and the range).
    ModelBreakdownError
        The closure is singular (the Darcy-coating breakdown regime); a
        :class:`~harmonic.exceptions.ModelBreakdownWarning` is issued beyond that surface.
    """
    sphere, nu, Vp, Op = _inputs(flow, alpha0, darcy, slip, poisson, velocity, rotation)
    modes = _Modes.of(flow)
    closure = _closure(sphere, flow, modes, free_V=Vp is None)
    pol = _poloidal(flow, modes, closure, Vp)
    tor = _toroidal(flow, modes, sphere, Op)
    tr = _tractions(modes, pol, tor, sphere)
    free = Vp is None and Op is None
    solid, solid_t, resid = _skeleton(modes, sphere, nu, tr) if free else (None, np.zeros((len(modes.keys), 2)), 0.0)
    out = UnboundedSolution(
        sphere=sphere, poisson=nu, flow=flow, velocity=pol.V, rotation=tor.Om, force=pol.force, torque=tor.torque,
        cell_pressure=float(flow.pressure.get((0, 0), 0.0)), free=free, keys=modes.keys, A=pol.A, B=pol.B,
        C=pol.C, D=pol.D, Ht=tor.Ht, H=tor.H, darcy_c=tr.darcy_c, tau=tr.tau, tau_t=tr.tau_t, solid=solid,
        solid_t=solid_t, balance_residual=resid, model_validity=assess(sphere, what="unbounded"))
    if samples is not None:
        try:
            th, ph = samples
        except (TypeError, ValueError):
            raise ParameterError("samples must be a pair (theta, phi) of angle arrays") from None
        th, ph = validate.reals("theta", th), validate.reals("phi", ph)
        object.__setattr__(out, "samples", out.surface_samples(th, ph))
    return out


def _inputs(flow, alpha0, darcy, slip, poisson, velocity, rotation):
    """Step 1: validate; the coated sphere, Poisson's ratio and the prescribed motion (or None)."""
    if not isinstance(flow, LambFlow):
        raise ParameterError(f"flow must be a LambFlow, got {type(flow).__name__}")
    a0 = validate.interval("alpha0", alpha0, 0.0, 1.0, lo_open=False, hi_open=True)
    k = validate.interval("darcy", darcy, 0.0, math.inf, lo_open=False)
    g = validate.slip(slip)
    nu = validate.interval("poisson", poisson, 0.0, 0.5, lo_open=False, hi_open=False)
    Vp = None if velocity is None else validate.reals("velocity", velocity)
    Op = None if rotation is None else validate.reals("rotation", rotation)
    for name, v in (("velocity", Vp), ("rotation", Op)):
        if v is not None and v.shape != (3,):
            raise ParameterError(f"{name} must be a 3-vector")
    return CoatedSphere(1.0, a0, k, g), nu, Vp, Op


_I1 = [1, 2, 0]        # positions of the keys (1, 1), (1, -1), (1, 0) (x, y, z) among sh.index(lmax, 1)


@dataclass(frozen=True)
class _Modes:
    """The modes ``l >= 1`` of a flow: keys, degrees, norms, the closure's degrees ``n = l + 1``."""

    keys: list
    ls: np.ndarray
    N: np.ndarray
    ns: np.ndarray

    @classmethod
    def of(cls, flow: LambFlow) -> _Modes:
        lmax = max(flow.lmax, 1)
        keys = sh.index(lmax, 1)
        ls = np.array([l for l, _ in keys])
        return cls(keys, ls, _norms(lmax)[ls], np.arange(2, lmax + 2))

    def coefficients(self, coeffs) -> np.ndarray:
        return np.array([coeffs.get(key, 0.0) for key in self.keys])


@dataclass(frozen=True)
class _Closure:
    M: np.ndarray       # interfacial rows per degree, columns (A, B, C, D)
    R: np.ndarray       # per mode: (A, B) = R (C, D)
    K1: np.ndarray      # free translation at degree 1 (_translation_matrix)
    forced_1: bool      # the flow forces degree 1


def _closure(sphere: CoatedSphere, flow: LambFlow, modes: _Modes, free_V: bool) -> _Closure:
    """Step 2: the interfacial closure per degree, ``(A, B) = R (C, D)``, with the regime checks."""
    M, _ = sphere.rows(modes.ns)
    MAB, MCD = M[:, :, :2], M[:, :, 2:]
    forced = [l for l, _ in list(flow.phi) + list(flow.pressure)]
    poloidal = sorted({l for l in forced if l >= 2} | (set() if free_V else {1}))
    R = np.zeros((len(modes.ns), 2, 2))
    if poloidal:
        j = np.array(poloidal) - 1
        det = np.linalg.det(MAB[j])
        scale = np.abs(MAB[j]).reshape(len(j), -1).max(axis=1) ** 2
        for jj, l, dd, sc in zip(j, poloidal, det, scale):
            _check_regime(sphere, l, dd, _CLOSURE_SIGN, sc, f"the interfacial closure of degree {l}",
                          lambda jj=jj: np.linalg.det(_reference_rows(sphere, modes.ns)[jj, :, :2]))
        R[j] = -np.linalg.solve(MAB[j], MCD[j])
    forced_1 = 1 in forced
    K1 = _translation_matrix(M[0])
    if free_V and forced_1:
        _check_regime(sphere, 1, np.linalg.det(K1), _TRANSLATION_SIGN, np.abs(K1).max() ** 2,
                      "the free-translation condition (the particle's drag)",
                      lambda: np.linalg.det(_translation_matrix(_reference_rows(sphere, modes.ns)[0])))
    return _Closure(M, R[modes.ls - 1], K1, forced_1)


@dataclass(frozen=True)
class _Poloidal:
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    V: np.ndarray
    force: np.ndarray


def _poloidal(flow: LambFlow, modes: _Modes, cl: _Closure, Vp) -> _Poloidal:
    """Step 3: the Sampson coefficients of every mode and the translation ``V`` (free: zero force
    (3.57); prescribed: ``Vp``), in the particle frame (uniform flow ``-V``)."""
    ls, N, Rk = modes.ls, modes.N, cl.R
    C = ls * N * modes.coefficients(flow.phi)
    D = ls * N * modes.coefficients(flow.pressure) / (2 * (2 * ls + 3))
    N1 = sh.norm(1)
    A = Rk[:, 0, 0] * C + Rk[:, 0, 1] * D
    B = Rk[:, 1, 0] * C + Rk[:, 1, 1] * D
    if Vp is None:
        # zero force (3.57): B(l = 1) = 0 with the particle frame's uniform flow -V
        if cl.forced_1:
            rhs = -(np.outer(cl.M[0][:, 2], C[_I1]) + np.outer(cl.M[0][:, 3], D[_I1]))
            AV = np.linalg.solve(cl.K1, rhs)
        else:
            AV = np.zeros((2, 3))   # no degree-1 forcing: no translation, no degree-1 disturbance
        V = AV[1]
        C[_I1] -= N1 * V
        A[_I1] = AV[0]
        B[_I1] = 0.0
    else:
        V = Vp.copy()
        C[_I1] -= N1 * V
        A[_I1] = Rk[_I1, 0, 0] * C[_I1] + Rk[_I1, 0, 1] * D[_I1]
        B[_I1] = Rk[_I1, 1, 0] * C[_I1] + Rk[_I1, 1, 1] * D[_I1]
    return _Poloidal(A, B, C, D, V, -4 * np.pi * B[_I1] / N1)


@dataclass(frozen=True)
class _Toroidal:
    Om: np.ndarray
    Ht: np.ndarray
    H: np.ndarray
    torque: np.ndarray


def _toroidal(flow: LambFlow, modes: _Modes, sphere: CoatedSphere, Op) -> _Toroidal:
    """Step 4: ``Psi^I = rho Psi* + sigma Omega`` (l = 1); torque-free ``Omega = Psi*_1`` (also the
    ``g -> 0`` limit) unless prescribed."""
    ls, N1 = modes.ls, sh.norm(1)
    psi = modes.coefficients(flow.psi)
    Om = psi[_I1].copy() if Op is None else Op.copy()
    Ht = modes.N * psi
    rho_l = np.array([toroidal.fluid_response(l, sphere.g)[0] for l in range(int(ls.max()) + 1)])
    H = rho_l[ls] * Ht
    H[_I1] += toroidal.fluid_response(1, sphere.g)[1] * N1 * Om
    return _Toroidal(Om, Ht, H, -8 * np.pi * H[_I1] / N1)


@dataclass(frozen=True)
class _Tractions:
    Pi: np.ndarray       # normal traction per mode on r = 1
    darcy_c: np.ndarray  # Darcy pressure coefficients
    tau: np.ndarray      # poloidal shear traction
    tau_t: np.ndarray    # toroidal shear traction


def _tractions(modes: _Modes, pol: _Poloidal, tor: _Toroidal, sphere: CoatedSphere) -> _Tractions:
    """Step 5: tractions on ``r = 1`` (Sampson series of the total field)."""
    ls = modes.ls
    ser = Modes(ls + 1, pol.A, pol.B, pol.C, pol.D, 1.0).on_sphere()
    nn = ((ls + 1) * ls).astype(float)
    Pi = -ser.s_rr
    return _Tractions(Pi, Pi / (1 + sphere.beta(ls)), -ser.s_rt / nn, (ls - 1) * tor.Ht - (ls + 2) * tor.H)


def _skeleton(modes: _Modes, sphere: CoatedSphere, nu: float, tr: _Tractions):
    """Step 6 (free particle): the skeleton of every loaded mode, poloidal (:func:`solve_degree`)
    and toroidal; returns the per-mode solutions and the largest balance residual."""
    ls, tau, Pi, tau_t = modes.ls, tr.tau, tr.Pi, tr.tau_t
    resid = 0.0
    solid: list = [None] * len(modes.keys)
    groups: dict[int, list[int]] = {}
    for i, l in enumerate(ls):
        if tau[i] != 0.0 or Pi[i] != 0.0:
            groups.setdefault(int(l), []).append(i)
    for l, idx in groups.items():
        if len(idx) <= 2:
            for i in idx:
                d = solve_degree(l, sphere, nu, float(tau[i]), float(Pi[i]))
                resid = max(resid, d.residual)
                solid[i] = d
        else:   # the degree's solution is linear in (tau, Pi): two solves serve every order
            st, sc = solve_degree(l, sphere, nu, 1.0, 0.0), solve_degree(l, sphere, nu, 0.0, 1.0)
            for i in idx:
                d = DegreeSolution(l, st.terms, tau[i] * st.coef + Pi[i] * sc.coef, 0.0)
                if l == 1:
                    resid = max(resid, _balance_residual(d, sphere, float(tau[i]), float(Pi[i])))
                solid[i] = d
    solid_t = np.zeros((len(modes.keys), 2))
    for i, l in enumerate(ls):
        if tau_t[i] != 0.0:
            a, b, rr = toroidal.solid_degree(int(l), sphere.core, float(tau_t[i]))
            solid_t[i] = (a, b)
            resid = max(resid, rr)
    return tuple(solid), solid_t, resid


# ============================================================================ tube units (Section 4.4.4)
@dataclass(frozen=True)
class TubePoiseuille:
    """The unbounded solution for a coated cell on the axis of a tube, in TUBE units (4.118).

    This is the first reflection (``j = 1``) of the method of reflections: the tube's Poiseuille
    flow ``(1 - rho^2) e_z`` about a particle of radius ``alpha`` (tube radius 1), without the
    wall's reflections.  Lengths on the tube radius ``rho_0``, velocities on the centre-line speed,
    stresses on ``mu V_0 / rho_0``; displacements on ``eps rho_0`` with ``eps = mu V_0 /(mu_s rho_0)``
    (numerically the same as Chapter 3's ``eps a_1`` scale, ``mu V_0 / mu_s``).  The coating's
    mean axial displacement is zero (4.76) (the pin of :func:`solve`).  Pressure gauge: ``p = 0``
    on the plane ``z = 0`` through the particle centre (the background pressure is ``-4 z``), so
    ``cell_pressure = 0`` (no breathing at leading order; the MoR's (4.75) uses ``p = 0`` at
    ``z = 10`` instead, i.e. adds ``40 + dP+/2``).

    Attributes
    ----------
    V : float
        Free particle velocity (lab frame, wall at rest).
    K, D : float
        Unbounded wall factors of ``F_z = 6 pi alpha (D - K V)`` (force of the fluid on the
        particle; ``V = D/K``).
    solution : UnboundedSolution
        The Chapter-3 solution in particle units (``kappa0 / alpha^2``, ``alpha0 / alpha``, ``R0 = 1/alpha``).
    """

    alpha: float
    alpha0: float
    darcy: float
    slip: float
    poisson: float
    V: float
    K: float
    D: float
    cell_pressure: float
    solution: UnboundedSolution
    model_validity: object = None   # range (with the gap 1 - alpha) and bounds, harmonic.coating_validity

    def _points(self, rho, z, phi=0.0) -> np.ndarray:
        rho, z, phi = np.broadcast_arrays(np.asarray(rho, float), np.asarray(z, float), np.asarray(phi, float))
        return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], -1) / self.alpha

    def surface_displacement(self, theta, which: str = "outer") -> np.ndarray:
        """``u_r`` on ``r = alpha`` ("outer") or ``r = alpha0`` ("inner") at polar angles ``theta``
        (on ``eps rho_0``; axisymmetric)."""
        theta = validate.reals("theta", theta)
        return self.solution.surface_displacement(theta, np.zeros_like(theta), which)

    def displacement(self, rho, z) -> tuple[np.ndarray, np.ndarray]:
        """``(u_rho, u_z)`` in the coating at tube coordinates (on ``eps rho_0``)."""
        u = self.solution.displacement(self._points(rho, z))
        return u[..., 0], u[..., 2]

    def darcy_pressure(self, rho, z) -> np.ndarray:
        """Darcy pressure in the coating (tube stress units, gauge ``p(z = 0) = 0``)."""
        return self.solution.darcy_pressure(self._points(rho, z)) / self.alpha

    def darcy_flux(self, rho, z) -> tuple[np.ndarray, np.ndarray]:
        """Darcy flux ``(q_rho, q_z)`` (velocity units; the particle does not rotate on the axis)."""
        q = self.solution.darcy_flux(self._points(rho, z))
        return q[..., 0], q[..., 2]

    def fluid_velocity(self, rho, z, frame: str = "lab") -> tuple[np.ndarray, np.ndarray]:
        """``(u_rho, u_z)`` outside the particle (``"lab"``: wall at rest; ``"particle"``: wall at ``-V``)."""
        v = self.solution.fluid_velocity(self._points(rho, z), frame=frame)
        return v[..., 0], v[..., 2]

    def fluid_pressure(self, rho, z) -> np.ndarray:
        """Stokes pressure outside the particle (tube units, gauge ``p(z = 0) = 0``)."""
        return self.solution.fluid_pressure(self._points(rho, z)) / self.alpha


def tube_poiseuille(alpha: float, *, alpha0: float = 0.0, darcy: float, slip: float | None = math.inf,
                    poisson: float = 0.25) -> TubePoiseuille:
    """The unbounded (first-reflection) solution in tube units, (4.118) with (4.76).

    Parameters
    ----------
    alpha : float
        Particle (coating) radius over the tube radius, in ``(0, 1)``.
    alpha0 : float
        Cell radius over the tube radius, in ``[0, alpha)``.
    darcy : float
        Darcy number on the TUBE radius, ``kappa_0 / rho_0^2 >= 0`` (Chapter 4's ``kappa_0``).
    slip, poisson : float
        Beavers-Joseph ``gamma`` (unit-free, ``inf`` or None = no slip, the default) and Poisson's ratio.
    """
    a = validate.interval("alpha", alpha, 0.0, 1.0)
    a0 = validate.interval("alpha0", alpha0, 0.0, a, lo_open=False, hi_open=True)
    k = validate.interval("darcy", darcy, 0.0, math.inf, lo_open=False)
    kw = dict(alpha0=a0 / a, darcy=k / a**2, slip=slip, poisson=poisson)
    with warnings.catch_warnings():   # the range is assessed once below, with the gap to the wall
        warnings.simplefilter("ignore", CoatingValidityWarning)
        s = solve(poiseuille(1.0 / a), **kw)
        # K, D from the held particle: translation in still fluid, and the fixed particle in the flow
        tr = solve(LambFlow(), velocity=[0.0, 0.0, 1.0], rotation=[0.0, 0.0, 0.0], **kw)
        held = solve(poiseuille(1.0 / a), velocity=[0.0, 0.0, 0.0], rotation=[0.0, 0.0, 0.0], **kw)
    # tube force = alpha * particle-unit force (stress scale mu V0/rho0 vs mu V0/a1, area a^2)
    K = float(-tr.force[2] / (6 * math.pi))
    D = float(held.force[2] / (6 * math.pi))
    V = float(s.velocity[2])
    mv = assess(CoatedSphere(a, a0, k, s.sphere.slip), K=K, D=D, V=V, gap=1.0 - a, what="unbounded")
    return TubePoiseuille(alpha=a, alpha0=a0, darcy=k, slip=s.sphere.slip, poisson=s.poisson,
                          V=V, K=K, D=D, cell_pressure=s.cell_pressure / a, solution=s, model_validity=mv)
