"""Background flows of the unbounded framework (Chapter 3) as Lamb's solution.

A regular Stokes flow given by Lamb's solution (3.36)-(3.37),
``Phi*_n = sum_m phi[(n, m)] R_{n,m}``, ``P*_n = sum_m pressure[(n, m)] R_{n,m}``,
``Psi*_n = sum_m psi[(n, m)] R_{n,m}``, with the real solid harmonics ``R_{n,m}`` of
:mod:`harmonic.solid_harmonics` (Racah normalisation (D.3), ``R_{n,0} = r^n P_n(cos th)``,
``m > 0`` ~ ``cos m phi``, ``m < 0`` ~ ``sin |m| phi``; ``R_{1,0}, R_{1,1}, R_{1,-1} = z, x, y``).
Any polynomial Stokes flow is a finite such sum.  ``pressure[(0, 0)]`` is the pressure gauge
(a constant); ``phi`` and ``psi`` of degree 0 carry no velocity and are ignored.  Builders:
:func:`uniform`, :func:`linear` (any traceless velocity gradient), :func:`shear` ((3.85)-(3.87)),
:func:`poiseuille` ((3.108)-(3.110)); :meth:`LambFlow.velocity` evaluates the field.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from . import lamb, validate
from . import solid_harmonics as sh
from .exceptions import ParameterError


def _check_coeffs(name: str, d: Mapping | None) -> dict[tuple[int, int], float]:
    out: dict[tuple[int, int], float] = {}
    for key, val in (d or {}).items():
        try:
            l, m = key
        except (TypeError, ValueError):
            raise ParameterError(f"{name}: keys must be (l, m) pairs, got {key!r}") from None
        l = validate.integer(f"{name} degree l", l, 0)
        m = validate.integer(f"{name} order m (|m| <= l = {l})", m, -l, l)
        v = validate.real(f"{name}[{l}, {m}]", val)
        if v != 0.0:
            out[(l, m)] = out.get((l, m), 0.0) + v
    return out


@dataclass(frozen=True)
class LambFlow:
    """A regular Stokes flow as Lamb coefficients (see the module docstring for the form).

    Parameters
    ----------
    phi, pressure, psi : mappings ``{(l, m): coefficient}``
        Coefficients of ``R_{l,m}`` in ``Phi*``, ``P*`` and ``Psi*`` (3.36)-(3.38).
    """

    phi: Mapping = field(default_factory=dict)
    pressure: Mapping = field(default_factory=dict)
    psi: Mapping = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "phi", _check_coeffs("phi", self.phi))
        object.__setattr__(self, "pressure", _check_coeffs("pressure", self.pressure))
        object.__setattr__(self, "psi", _check_coeffs("psi", self.psi))

    @property
    def lmax(self) -> int:
        keys = list(self.phi) + list(self.pressure) + list(self.psi)
        return max((l for l, _ in keys), default=0)

    def __add__(self, other: LambFlow) -> LambFlow:
        def merge(a, b):
            out = dict(a)
            for k, v in b.items():
                out[k] = out.get(k, 0.0) + v
            return out
        return LambFlow(merge(self.phi, other.phi), merge(self.pressure, other.pressure),
                        merge(self.psi, other.psi))

    def scaled(self, s: float) -> LambFlow:
        s = validate.real("scale", s)
        return LambFlow({k: s * v for k, v in self.phi.items()}, {k: s * v for k, v in self.pressure.items()},
                        {k: s * v for k, v in self.psi.items()})

    def _terms(self):
        phi = {k: v for k, v in self.phi.items() if k[0] >= 1}
        psi = {k: v for k, v in self.psi.items() if k[0] >= 1}
        return lamb.lamb_terms(phi, self.pressure, psi, irregular=False)

    def velocity(self, X, *, gradient: bool = False):
        """Velocity at Cartesian points ``X`` (``(..., 3)``); with ``gradient`` also ``dv_i/dx_j``."""
        vt, _ = self._terms()
        return lamb.vector(X, vt, gradient=gradient)

    def pressure_field(self, X) -> np.ndarray:
        """Pressure at Cartesian points ``X``."""
        _, st = self._terms()
        return lamb.scalar(X, st)[0]


def uniform(U) -> LambFlow:
    """Uniform flow ``U`` (3-vector): ``Phi*_1 = U . x``."""
    U = validate.reals("U", U)
    if U.shape != (3,):
        raise ParameterError(f"U must be a 3-vector, got shape {U.shape}")
    return LambFlow(phi={(1, 1): U[0], (1, -1): U[1], (1, 0): U[2]})


def linear(G) -> LambFlow:
    """The linear flow ``v = G x`` for a traceless 3x3 velocity gradient ``G_ij = dv_i/dx_j``.

    ``Phi*_2 = x . E x / 2`` (``E`` the rate of strain) and ``Psi*_1 = (omega / 2) . x``
    (``omega`` the vorticity), decomposed onto ``R_{2,m}``, ``R_{1,m}``.
    """
    G = np.asarray(G, dtype=float)
    if G.shape != (3, 3) or not np.all(np.isfinite(G)):
        raise ParameterError("G must be a finite 3x3 matrix")
    if abs(np.trace(G)) > 1e-12 * max(1.0, np.abs(G).max()):
        raise ParameterError(f"G must be traceless (an incompressible flow), trace = {np.trace(G):.3g}")
    E = 0.5 * (G + G.T)
    W = 0.5 * (G - G.T)
    omega = np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
    quad = np.zeros((3, 3, 3))
    for i in range(3):
        for j in range(3):
            e = [0, 0, 0]
            e[i] += 1
            e[j] += 1
            quad[tuple(e)] += 0.5 * E[i, j]
    phi = {(2, m): v for m, v in sh.decompose(quad).items()}
    psi = {(1, 1): omega[0] / 2, (1, -1): omega[1] / 2, (1, 0): omega[2] / 2}
    return LambFlow(phi=phi, psi=psi)


def shear(rate: float = 1.0) -> LambFlow:
    """Simple shear (3.85) ``v = rate * x e_z``: ``Psi*_1 = -rate y/2``, ``Phi*_2 = rate x z/2`` (3.86)-(3.87)."""
    rate = validate.real("rate", rate)
    G = np.zeros((3, 3))
    G[2, 0] = rate
    return linear(G)


def poiseuille(R0: float, beta: float = 0.0, *, centre_speed: float = 1.0, p0: float = 0.0) -> LambFlow:
    """Poiseuille flow of tube radius ``R0`` whose axis is at ``x = -beta`` (3.108)-(3.110).

    ``v_z = centre_speed (1 - ((x + beta)^2 + y^2) / R0^2) = a + b x + c (x^2 + y^2)`` with
    ``a = 1 - beta^2/R0^2``, ``b = -2 beta/R0^2``, ``c = -1/R0^2`` (times ``centre_speed``), lab
    frame (the particle's velocity is subtracted by :func:`solve`), pressure ``4 c z + p0``::

        Phi*_1 = a z,  Phi*_2 = (b/2) x z,  Phi*_3 = -(c/15)(5 z^3 - 3 r^2 z),  P*_1 = 4 c z,
        Psi*_1 = -(b/2) y.
    """
    R0 = validate.interval("R0", R0, 0.0, math.inf)
    beta = validate.real("beta", beta)
    U = validate.real("centre_speed", centre_speed)
    p0 = validate.real("p0", p0)
    a = U * (1 - beta**2 / R0**2)
    b = -2 * U * beta / R0**2
    c = -U / R0**2
    # x z = R_{2,1}/sqrt(3);  5 z^3 - 3 r^2 z = 2 R_{3,0}
    return LambFlow(phi={(1, 0): a, (2, 1): b / (2 * math.sqrt(3)), (3, 0): -2 * c / 15},
                    pressure={(1, 0): 4 * c, (0, 0): p0}, psi={(1, -1): -b / 2})
