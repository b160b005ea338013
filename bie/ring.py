"""The free-space axisymmetric ring Stokeslet (docs/kernels.md), as public numba kernels.

A ring of radius ``s`` at height ``z`` carries a force density ``f = (f_z, f_s)`` per unit
length (axial, and radial along the ring's outward normal ``e_s``).  Integrating the Oseen
tensor ``G_ij = delta_ij / r + x_i x_j / r^3`` over the ring gives, at a target ring
``(s0, z0)`` (``u`` axial and radial, ``mu`` the viscosity)::

    (u_z, u_s)(s0, z0) = M(s0, z0; s, z) . (f_z, f_s) / (8 pi mu)

with ``dz = z - z0``, ``a = dz^2 + s^2 + s0^2``, ``b = 2 s s0``, ``r_+^2 = dz^2 + (s + s0)^2``,
``r_-^2 = dz^2 + (s - s0)^2``, ``m = 2 b / r_+^2 = 4 s s0 / r_+^2`` and the complementary
parameter ``m1 = r_-^2 / r_+^2`` (computed so, never as ``1 - m``), and
``I_pq = int_0^{2 pi} cos^q(phi) / (a - b cos phi)^{p/2} dphi``::

    I10 = 4 K / r_+,   I30 = 4 E / (r_-^2 r_+),
    I11 = 4 (a K - r_+^2 E) / (b r_+) = 4 m R / r_+,
    I31 = 4 (-K + a E / r_-^2) / (b r_+) = 4 m S / (r_-^2 r_+),
    M_zz = s (I10 + dz^2 I30),         M_zs = s dz (s I30 - s0 I31),
    M_sz = s dz (s I31 - s0 I30),      M_ss = s (I11 - dz^2 I31),

where ``R = ((2 - m) K - 2 E) / m^2`` and ``S = ((1 + m1) E - 2 m1 K) / m^2`` are smooth,
positive functions of ``m`` (``R(0) = pi/16``, ``S(0) = 3 pi/16``).  The forms are
chosen to avoid cancellation: ``R`` and ``S`` (and ``D = (K - E)/m``) come from their
power series for ``m < 0.3`` (the direct formulas lose ``~1/m`` digits there, i.e. near
the axis and far from the ring); ``s I30 - s0 I31`` and ``s I31 - s0 I30`` are written as
``4 (s - s0) E / (r_-^2 r_+) +- 8 s0|s D / r_+^3``, both terms ``O(r_-)`` near the
target; ``M_ss`` uses ``I11 - dz^2 I31`` (the textbook form
``I11 + (s^2 + s0^2) I31 - s s0 (I30 + I32)`` cancels ``1/r_-^2`` terms).  Near the target
``M_zz`` and ``M_ss`` are logarithmically singular, ``M_zs`` and ``M_sz`` bounded.

Pressure: ``p(s0, z0) = P . f / (8 pi)`` with ``P_z = -2 s dz I30``,
``P_s = -2 s (s I30 - s0 I31)`` (the Stokeslet pressure ``2 x . F / r^3`` ring-integrated).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .elliptic import ellipke_m1


def _series_coefficients(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Power-series coefficients (times 2/pi) of ``D``, ``R`` and ``S`` in ``m``."""
    c = np.empty(n + 3)
    c[0] = 1.0
    for k in range(1, n + 3):
        c[k] = c[k - 1] * ((2 * k - 1) / (2 * k)) ** 2  # [(1/2)_k / k!]^2
    k = np.arange(1, n + 1)
    d = c[k] * 2 * k / (2 * k - 1)  # D = (K - E)/m = pi/2 sum d_k m^(k-1)
    k = np.arange(2, n + 2)
    r = 4 * k * c[k] / (2 * k - 1) - c[k - 1]  # R = pi/2 sum r_k m^(k-2)
    s = -4 * k * c[k] / (2 * k - 1) + c[k - 1] * (5 - 4 * k) / (3 - 2 * k)
    return d, r, s


_SD, _SR, _SS = _series_coefficients(40)
_M_SERIES = 0.3


@njit(cache=True, error_model="numpy")
def _horner_up(x: float, c: np.ndarray, n: int) -> float:
    """sum_{k < n} c[k] x^k (lowest degree first)."""
    s = 0.0
    for i in range(n - 1, -1, -1):
        s = s * x + c[i]
    return s


@njit(cache=True, error_model="numpy")
def elliptic_combinations(m: float, m1: float) -> tuple[float, float, float, float, float]:
    """``(K, E, D, R, S)`` at parameter ``m`` (``m1 = 1 - m`` given separately, accurately).

    ``D = (K - E)/m``, ``R = ((2 - m) K - 2 E)/m^2``, ``S = ((1 + m1) E - 2 m1 K)/m^2``.
    """
    K, E = ellipke_m1(m1)
    if m < _M_SERIES:
        # terms decay like m^k / k: enough for 1e-17 relative (33 at m = 0.3, 9 at m = 0.01)
        n = 40 if m <= 0.0 else min(40, max(4, int(-17.0 / math.log10(m)) + 2))
        h = 0.5 * math.pi
        return K, E, h * _horner_up(m, _SD, n), h * _horner_up(m, _SR, n), h * _horner_up(m, _SS, n)
    m2 = m * m
    return K, E, (K - E) / m, ((1.0 + m1) * K - 2.0 * E) / m2, ((1.0 + m1) * E - 2.0 * m1 * K) / m2


@njit(cache=True, error_model="numpy")
def ring_kernel_offset(s0: float, ds: float, dz: float) -> tuple[float, float, float, float]:
    """:func:`ring_kernel` with the source given by its offset ``(ds, dz)`` from the target
    (``s = s0 + ds``, ``z = z0 + dz``): accurate however small the offset."""
    return _ring(s0, s0 + ds, ds, dz)


@njit(cache=True, error_model="numpy")
def _ring(s0: float, s: float, ds: float, dz: float) -> tuple[float, float, float, float]:
    """Ring kernel from the target radius, source radius and the offset ``(ds, dz)``."""
    dz2 = dz * dz
    rp2 = dz2 + (s + s0) ** 2
    rm2 = dz2 + ds * ds
    rp = math.sqrt(rp2)
    m1 = rm2 / rp2
    m = 4.0 * s * s0 / rp2
    K, E, D, R, S = elliptic_combinations(m, m1)
    i10 = 4.0 * K / rp
    i30 = 4.0 * E / (rm2 * rp)
    i11 = 4.0 * m * R / rp
    i31 = 4.0 * m * S / (rm2 * rp)
    common = ds * i30
    a_zs = common + 8.0 * s0 * D / (rp2 * rp)  # s I30 - s0 I31
    a_sz = common - 8.0 * s * D / (rp2 * rp)  # s I31 - s0 I30
    return s * (i10 + dz2 * i30), s * dz * a_zs, s * dz * a_sz, s * (i11 - dz2 * i31)


@njit(cache=True, error_model="numpy")
def ring_kernel(s0: float, z0: float, s: float, z: float) -> tuple[float, float, float, float]:
    """Ring Stokeslet ``(M_zz, M_zs, M_sz, M_ss)``: velocity at ring ``(s0, z0)`` of a ring
    force at ``(s, z)``, ``u = M . f / (8 pi mu)`` (first index: velocity component).

    Parameters
    ----------
    s0, z0 : float
        Target ring radius (>= 0) and height.
    s, z : float
        Source ring radius (>= 0) and height; ``(s, z) != (s0, z0)``.

    Returns
    -------
    tuple of float
        ``M_zz, M_zs, M_sz, M_ss`` (``z``: axial, ``s``: radial components).
    """
    return _ring(s0, s, s - s0, z - z0)


@njit(cache=True, error_model="numpy")
def ring_pressure(s0: float, z0: float, s: float, z: float) -> tuple[float, float]:
    """Ring Stokeslet pressure ``(P_z, P_s)``: ``p(s0, z0) = P . f / (8 pi)``."""
    dz = z - z0
    dz2 = dz * dz
    rp2 = dz2 + (s + s0) ** 2
    rm2 = dz2 + (s - s0) ** 2
    rp = math.sqrt(rp2)
    m1 = rm2 / rp2
    m = 4.0 * s * s0 / rp2
    K, E, D, R, S = elliptic_combinations(m, m1)
    i30 = 4.0 * E / (rm2 * rp)
    a_zs = (s - s0) * i30 + 8.0 * s0 * D / (rp2 * rp)
    return -2.0 * s * dz * i30, -2.0 * s * a_zs


@njit(cache=True, parallel=False)
def ring_matrix(s0: np.ndarray, z0: np.ndarray, s: np.ndarray, z: np.ndarray,
                w: np.ndarray) -> np.ndarray:
    """Dense ``(2 n0, 2 n)`` block ``[[M_zz, M_zs], [M_sz, M_ss]] * w / (8 pi)`` between
    target rings ``(s0, z0)`` and source rings ``(s, z)`` with quadrature weights ``w``.

    Row ``i`` is ``u_z`` at target ``i``, row ``n0 + i`` is ``u_s``; column ``j`` is ``f_z``
    at source ``j``, column ``n + j`` is ``f_s``.  Coincident pairs must not occur.
    """
    n0 = s0.size
    n = s.size
    out = np.empty((2 * n0, 2 * n))
    c = 1.0 / (8.0 * math.pi)
    for i in prange(n0):
        for j in range(n):
            mzz, mzs, msz, mss = ring_kernel(s0[i], z0[i], s[j], z[j])
            f = w[j] * c
            out[i, j] = mzz * f
            out[i, n + j] = mzs * f
            out[n0 + i, j] = msz * f
            out[n0 + i, n + j] = mss * f
    return out
