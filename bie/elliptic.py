"""Complete elliptic integrals K and E in the complementary parameter, for numba.

numba has no ``scipy.special``; these are ports of the Cephes polynomial approximations
(S. L. Moshier, *Methods and Programs for Mathematical Functions*, 1989; the same
approximations are behind ``scipy.special.ellipkm1`` and ``ellipe``).  With the
complementary parameter ``m1 = 1 - m`` (the argument is ``m1``, never ``m``, so the
logarithmic singularity of K at ``m = 1`` sits at ``m1 = 0`` and keeps full relative
accuracy there)::

    K(m) = P_K(m1) - ln(m1) Q_K(m1),        E(m) = P_E(m1) - ln(m1) m1 Q_E(m1),

with ``P_K``, ``Q_K`` of degree 10 and ``P_E`` of degree 10, ``Q_E`` of degree 9.  The
split into a smooth part and the coefficient of ``-ln(m1)`` is exposed
(:func:`ellipk_split`, :func:`ellipe_split`) for product quadrature of the logarithmic
singularity.  Quoted accuracy of the approximations: relative error below 2.5e-16 on
``[0, 1]`` (tested against scipy in ``tests/test_bie_kernels.py``).

Conventions: ``m`` is the parameter (``K(m) = int_0^{pi/2} (1 - m sin^2 t)^{-1/2} dt``),
the modulus is ``k = sqrt(m)``.  No fastmath.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Coefficients, highest degree first (Horner order), as published in Cephes ellpk.c/ellpe.c.
_PK = np.array([
    1.37982864606273237150e-4, 2.28025724005875567385e-3, 7.97404013220415179367e-3,
    9.85821379021226008714e-3, 6.87489687449949877925e-3, 6.18901033637687613229e-3,
    8.79078273952743772254e-3, 1.49380448916805252718e-2, 3.08851465246711995998e-2,
    9.65735902811690126535e-2, 1.38629436111989062502e0,
])
_QK = np.array([
    2.94078955048598507511e-5, 9.14184723865917226571e-4, 5.94058303753167793257e-3,
    1.54850516649762399335e-2, 2.39089602715924892727e-2, 3.01204715227604046988e-2,
    3.73774314173823228969e-2, 4.88280347570998239232e-2, 7.03124996963957469739e-2,
    1.24999999999870820058e-1, 4.99999999999999999821e-1,
])
_PE = np.array([
    1.53552577301013293365e-4, 2.50888492163602060990e-3, 8.68786816565889628429e-3,
    1.07350949056076193403e-2, 7.77395492516787092951e-3, 7.58395289413514708519e-3,
    1.15688436810574127319e-2, 2.18317996015557253103e-2, 5.68051945617860553470e-2,
    4.43147180560990850618e-1, 1.00000000000000000299e0,
])
_QE = np.array([
    3.27954898576485872656e-5, 1.00962792679356715133e-3, 6.50609489976927491433e-3,
    1.68862163993311317300e-2, 2.61769742454493659583e-2, 3.34833904888224918614e-2,
    4.27180926518931511717e-2, 5.85936634471101055642e-2, 9.37499997197644278445e-2,
    2.49999999999888314361e-1,
])
_LN4 = math.log(4.0)
_MACHEP = 1.11022302462515654042e-16


@njit(cache=True, error_model="numpy")
def _horner(x: float, c: np.ndarray) -> float:
    s = c[0]
    for i in range(1, c.size):
        s = s * x + c[i]
    return s


@njit(cache=True, error_model="numpy")
def ellipk_split(m1: float) -> tuple[float, float]:
    """``(P, Q)`` with ``K = P - ln(m1) Q`` for ``m1 = 1 - m`` in ``(0, 1]``.

    For ``m1 <= 1.1e-16`` the polynomials are replaced by their limits ``(ln 4, 1/2)``
    (as Cephes does), which is exact to rounding there.
    """
    if m1 <= _MACHEP:
        return _LN4, 0.5
    return _horner(m1, _PK), _horner(m1, _QK)


@njit(cache=True, error_model="numpy")
def ellipe_split(m1: float) -> tuple[float, float]:
    """``(P, Q)`` with ``E = P - ln(m1) m1 Q`` for ``m1 = 1 - m`` in ``[0, 1]``."""
    return _horner(m1, _PE), _horner(m1, _QE)


@njit(cache=True, error_model="numpy")
def ellipk_m1(m1: float) -> float:
    """Complete elliptic integral of the first kind ``K(1 - m1)``, ``0 < m1 <= 1``.

    Returns ``inf`` at ``m1 = 0`` and ``nan`` outside ``[0, 1]``.
    """
    if not (0.0 <= m1 <= 1.0):
        return np.nan
    if m1 == 0.0:
        return np.inf
    p, q = ellipk_split(m1)
    return p - math.log(m1) * q


@njit(cache=True, error_model="numpy")
def ellipe_m1(m1: float) -> float:
    """Complete elliptic integral of the second kind ``E(1 - m1)``, ``0 <= m1 <= 1``."""
    if not (0.0 <= m1 <= 1.0):
        return np.nan
    if m1 == 0.0:
        return 1.0
    p, q = ellipe_split(m1)
    return p - math.log(m1) * m1 * q


@njit(cache=True, error_model="numpy")
def ellipke_m1(m1: float) -> tuple[float, float]:
    """``(K, E)`` at ``m = 1 - m1`` sharing one logarithm (``0 < m1 <= 1``)."""
    if m1 <= _MACHEP:
        lg = math.log(m1) if m1 > 0.0 else -np.inf
        return _LN4 - 0.5 * lg, 1.0
    lg = math.log(m1)
    return (_horner(m1, _PK) - lg * _horner(m1, _QK),
            _horner(m1, _PE) - lg * m1 * _horner(m1, _QE))
