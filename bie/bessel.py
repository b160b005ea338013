"""Exponentially scaled modified Bessel functions of orders 0 and 1, for numba.

``ive0(x) = e^{-x} I0(x)``, ``ive1``, ``kve0(x) = e^{x} K0(x)``, ``kve1`` for ``x >= 0``
(``x > 0`` for K), each to a few ulp, from three textbook representations (no
coefficient tables):

* power series (DLMF 10.25.2 for I; 10.31.1 for K with the digamma sums) for small
  ``x`` (all terms of the I series are positive, so the series is accurate as far as it is
  summed: used for ``x <= 20``, stopping when a term falls below 1e-17 of the sum,
  119 terms at most);
* the trapezoidal rule on ``e^{x} K_n(x) = int_0^inf exp(-x (cosh t - 1)) cosh(n t) dt``
  (DLMF 10.32.9), exponentially convergent in the step ``h``; used for ``2 < x <= 30``;
* the Hankel asymptotic expansions (DLMF 10.40.1, 10.40.2) for ``x > 30`` (I) and
  ``x > 30`` (K), whose smallest term there is below ``e^{-2x} < 1e-26``.

They are used inside the public numba kernels of :mod:`bie.tube`; the vectorised
assembly uses ``scipy.special.ive``/``kve`` (tests compare the two).
"""

from __future__ import annotations

import math

from numba import njit

_EULER = 0.57721566490153286061


@njit(cache=True, error_model="numpy")
def _i_series(x: float, n: int) -> float:
    """``I_n(x)`` (n = 0, 1) by its power series (positive terms)."""
    q = 0.25 * x * x
    term = 1.0 if n == 0 else 0.5 * x
    s = term
    for k in range(1, 120):
        term *= q / (k * (k + n))
        s += term
        if term < 1e-17 * s:
            break
    return s


@njit(cache=True, error_model="numpy")
def _asym(x: float, n: int, sign: float) -> float:
    """Hankel series sum_k sign^k a_k(n) / x^k, a_k = prod (4n^2 - (2j-1)^2) / (k! 8^k)."""
    mu = 4.0 * n * n
    term = 1.0
    s = 1.0
    for k in range(1, 40):
        term *= (mu - (2 * k - 1) ** 2) / (k * 8.0 * x) * sign
        s += term
        if abs(term) < 1e-17 * abs(s):
            break
    return s


@njit(cache=True, error_model="numpy")
def ive0(x: float) -> float:
    """``exp(-|x|) I0(x)``."""
    x = abs(x)
    if x <= 20.0:
        return math.exp(-x) * _i_series(x, 0)
    return _asym(x, 0, -1.0) / math.sqrt(2.0 * math.pi * x)


@njit(cache=True, error_model="numpy")
def ive1(x: float) -> float:
    """``exp(-|x|) I1(x)`` (odd in ``x``)."""
    ax = abs(x)
    if ax <= 20.0:
        v = math.exp(-ax) * _i_series(ax, 1)
    else:
        v = _asym(ax, 1, -1.0) / math.sqrt(2.0 * math.pi * ax)
    return v if x >= 0 else -v


@njit(cache=True, error_model="numpy")
def _k_trapezoid(x: float, n: int) -> float:
    """``e^x K_n(x)`` by the trapezoidal rule in ``t``, for ``x > 2``.

    The integrand is analytic in the strip ``|Im t| < pi/2`` but grows like
    ``exp(x (1 - cos y))`` at ``Im t = y``, so the error is about
    ``min_y exp(x (1 - cos y) - 2 pi y / h)``: at ``y = pi/2`` that is ``exp(x - pi^2/h)``,
    at small ``y`` ``exp(-2 pi^2 / (h^2 x))``.  ``h = min(pi^2/(41 + x), 0.7/sqrt(x))``
    keeps it below 1e-17.
    """
    h = min(math.pi**2 / (41.0 + x), 0.7 / math.sqrt(x))
    s = 0.5  # t = 0 term, cosh(0) = 1
    j = 1
    while True:
        t = j * h
        e = math.exp(-x * (math.cosh(t) - 1.0))
        v = e * math.cosh(n * t)
        s += v
        if e < 1e-18:
            break
        j += 1
    return s * h


@njit(cache=True, error_model="numpy")
def _k_series(x: float, n: int) -> float:
    """``K_n(x)`` (n = 0, 1) by DLMF 10.31.1 for small ``x``."""
    q = 0.25 * x * x
    lg = math.log(0.5 * x)
    if n == 0:
        # K0 = -(ln(x/2)) I0 + sum psi(k+1) q^k / (k!)^2, psi(k+1) = H_k - gamma
        term = 1.0
        h = 0.0
        s = -_EULER
        for k in range(1, 60):
            term *= q / (k * k)
            h += 1.0 / k
            s += (h - _EULER) * term
            if term < 1e-18:
                break
        return -lg * _i_series(x, 0) + s
    # K1 = 1/x + ln(x/2) I1 - (x/4) sum (psi(k+1) + psi(k+2)) q^k / (k! (k+1)!)
    term = 1.0
    h = 0.0  # H_k
    s = (-_EULER) + (1.0 - _EULER)
    for k in range(1, 60):
        term *= q / (k * (k + 1))
        h += 1.0 / k
        s += (2.0 * h + 1.0 / (k + 1) - 2.0 * _EULER) * term
        if term < 1e-18:
            break
    return 1.0 / x + lg * _i_series(x, 1) - 0.25 * x * s


@njit(cache=True, error_model="numpy")
def kve0(x: float) -> float:
    """``exp(x) K0(x)`` for ``x > 0``."""
    if x <= 2.0:
        return math.exp(x) * _k_series(x, 0)
    if x <= 30.0:
        return _k_trapezoid(x, 0)
    return math.sqrt(0.5 * math.pi / x) * _asym(x, 0, 1.0)


@njit(cache=True, error_model="numpy")
def kve1(x: float) -> float:
    """``exp(x) K1(x)`` for ``x > 0``."""
    if x <= 2.0:
        return math.exp(x) * _k_series(x, 1)
    if x <= 30.0:
        return _k_trapezoid(x, 1)
    return math.sqrt(0.5 * math.pi / x) * _asym(x, 1, 1.0)
