"""High-precision reference for the integrand of the tube-wall correction (mpmath, 40 digits).

Written from the definitions alone (docs/kernels.md): the free ring Stokeslet's
Fourier brackets evaluated on the wall ``rho = 1``, the 2 x 2 no-slip system for the
regular field ``[A k I0(k rho) + B (2 I0 + k rho I1)]`` per wavenumber solved by LU in
multiprecision (no determinant formula, no scaling, no series), and the regular field at
the target.  Returns ``(c_zz, c_zs, c_sz, c_ss)`` with the trigonometric factors of
``dz = z_target - z_source``.
"""

from __future__ import annotations

import mpmath as mp


def integrand(k, rho, dz, s):
    """Correction integrand at ``k`` (target radius ``rho``, ring radius ``s``), and the size
    of the largest single product ``A k I0`` ... that the field is the sum of."""
    with mp.workdps(40):
        return _integrand(k, rho, dz, s)


def _integrand(k, rho, dz, s):
    k, rho, dz, s = (mp.mpf(x) for x in (k, rho, dz, s))
    I, K = mp.besseli, mp.besselk
    ks = k * s
    pzz = 2 * I(0, ks) * K(0, k) + ks * I(1, ks) * K(0, k) - k * I(0, ks) * K(1, k)
    psz = k * I(0, ks) * K(0, k) - ks * I(1, ks) * K(1, k)
    pzs = -(ks * I(0, ks) * K(0, k) - k * I(1, ks) * K(1, k))
    pss = 2 * I(1, ks) * K(1, k) + k * I(1, ks) * K(0, k) - ks * I(0, ks) * K(1, k)
    M = mp.matrix([[k * I(0, k), 2 * I(0, k) + k * I(1, k)], [k * I(1, k), k * I(0, k)]])
    a, b = mp.lu_solve(M, mp.matrix([-pzz, -psz]))
    ar, br = mp.lu_solve(M, mp.matrix([-pzs, pss]))
    kr = k * rho
    tza, tzb = k * I(0, kr), 2 * I(0, kr) + kr * I(1, kr)
    tra, trb = k * I(1, kr), kr * I(0, kr)
    c, sn = mp.cos(k * dz), mp.sin(k * dz)
    terms = [a * tza, b * tzb, ar * tza, br * tzb, a * tra, b * trb, ar * tra, br * trb]
    scale = float(max(abs(t) for t in terms))
    return ([float((a * tza + b * tzb) * c), float((ar * tza + br * tzb) * sn),
             float((a * tra + b * trb) * sn), float(-(ar * tra + br * trb) * c)], scale)
