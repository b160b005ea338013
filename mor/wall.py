"""The tube wall as an exact linear operator on the spherical modes (docs/wall_operator.md).

A singular mode about the sphere centre has a Fourier form in ``z``; its no-slip correction
on the wall ``rho = 1`` is a regular field whose re-expansion about the centre has
coefficients given by moments of three fixed kernels (:mod:`mor.moments`).  With
``T = cos`` for even degrees and ``sin`` for odd degrees, and the sign
``s_n = (-1)**(n/2 - 1)`` (n even), ``(-1)**((n+1)/2)`` (n odd):

* ``r**(1-n) G_n = (2/pi) s_n / n! * int k**(n-1) rho K1(k rho) T(kz) dk``;
* ``Z_n = (-1)**n d_z**(n-2) (rho**2 / r) = (2/pi) s_n int k**(n-2) rho**2 K0(k rho) T(kz) dk``
  and ``r**(3-n) G_n = [(2n-3)/(n-2)! Z_n + (n-2)(n-3) r**(3-n) G_{n-2}] / (n(n-1))``
  (docs/wall_operator.md);
* the correction of ``F(rho) T(kz)`` is ``[a(k) rho I1(k rho) + b(k)(rho**2 I0 - 2 rho I1 / k)] T(kz)``
  with ``(a, b) = (a1, b1)`` for the K1 input and ``(a0, -a1)`` for the K0 input;
* about the centre, ``rho I1(k rho) T(kz) = sum_m s_m k**(m-1) r**m G_m / (m-2)!`` and
  ``(rho**2 I0 - 2 rho I1/k) T(kz) = sum_m s_m / (m-2)! [g_m k**(m-2) r**m + k**m r**(m+2)/(2m+1)] G_m``,
  ``g_m = (m-2)(m-3)/(2m-3)``, the sum over ``m`` of the parity of ``T``.

Collecting powers of ``k`` gives the matrix entries as moments; with
``beta(p, n) = binom(p, n) / 2**(p+1)`` and the scaled coefficients of
:class:`harmonic.modes.Modes` (radius ``alpha``), the map from singular ``(A, B)`` to
regular ``(C, D)`` is exact up to the float64 rounding of the table.  (The thesis instead
Fourier-transforms the wall velocity numerically, (A.15)-(A.30), and projects with
(A.9)-(A.10); :mod:`mor.fourier` keeps that route as a slow cross-check.)
"""

from __future__ import annotations

import functools

import numpy as np

from . import moments


def degrees(parity: int, N: int) -> np.ndarray:
    """The ``N`` lowest degrees of a parity: even ``2, 4, ..., 2N``; odd ``3, 5, ..., 2N+1``."""
    start = 2 if parity == 0 else 3
    return np.arange(start, start + 2 * N, 2)


@functools.cache
def max_degree() -> int:
    """Largest degree the moment table supports (A->D uses order ``2 n - 1``)."""
    return (moments.max_order() + 2) // 2 - 1


@functools.cache
def max_modes() -> int:
    """Largest ``N`` per parity the moment table supports (odd degrees reach ``2N + 1``)."""
    return (max_degree() - 1) // 2


def _sign(n: np.ndarray) -> np.ndarray:
    n = np.asarray(n)
    even = (-1.0) ** (n // 2 - 1)
    odd = (-1.0) ** ((n + 1) // 2)
    return np.where(n % 2 == 0, even, odd)


@functools.cache
def _pascal(pmax: int, dtype: type = float) -> np.ndarray:
    """``beta[p, k] = binom(p, k) / 2**(p+1)`` for ``0 <= k <= p <= pmax`` (sums of positives)."""
    T = np.zeros((pmax + 1, pmax + 2), dtype=dtype)
    T[0, 0] = 0.5
    for p in range(pmax):
        T[p + 1, 0] = 0.5 * T[p, 0]
        T[p + 1, 1 : p + 2] = 0.5 * (T[p, 1 : p + 2] + T[p, 0 : p + 1])
    return T[:, : pmax + 1]


BLOCKS = {"AC": (0, 0, -1), "AD": (1, 0, 1), "BC": (0, 1, -3), "BD": (1, 1, -1)}
"""Block ``(row, column, power offset)``: ``W[row block, column block] = master * alpha**(m + n + offset)``."""


@functools.cache
def _terms(nmax: int) -> dict[str, list[tuple[np.ndarray, int, np.ndarray]]]:
    """Each block of the master as terms ``(coefficient[m, n], kernel, order[m, n])``:
    ``block = sum coefficient * mu[kernel, order]`` (degrees ``2 .. nmax``, same parity;
    coefficients alpha-free, in longdouble).  One structure gives the entries, the
    magnitudes that bound their rounding, and the sensitivity to each moment."""
    dt = np.longdouble
    deg = np.arange(nmax + 1)
    m = deg[:, None].astype(dt)
    n = deg[None, :].astype(dt)
    mi, ni = deg[:, None], deg[None, :]
    valid = (mi >= 2) & (ni >= 2) & ((mi - ni) % 2 == 0)
    k = np.where(valid, _sign(mi) * _sign(ni), 0.0).astype(dt) * (dt(2) / np.arccos(dt(-1)))
    gam = (m - 2) * (m - 3) / (2 * m - 3)
    beta = _pascal(2 * nmax + 2, dt)
    p = np.where(valid, mi + ni - 2, 0)
    q = np.where(valid, mi + ni - 3, 1)
    bp = np.where(valid, beta[p, np.clip(ni, 0, None)], 0.0)
    bq = np.where(valid, beta[q, np.clip(ni - 1, 0, None)], 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        g_p = np.where(valid & (gam != 0), 2 * gam / np.where(valid, p, 1), 0.0)
        g_q = np.where(valid & (gam != 0), 2 * gam / np.where(valid, q, 1), 0.0)
        cz = np.where(ni >= 2, (2 * n - 3) / np.where(ni > 0, n, 1), 0.0)
        ca = np.where(ni >= 4, (n - 2) * (n - 3) / np.where(ni > 1, n * (n - 1), 1), 0.0)
    # b0 = -a1 (numerics.md 3): the K0 input's b kernel
    A1, B1, A0 = moments.A1, moments.B1, moments.A0
    AC = [(k * bp, A1, p), (k * bp * g_p, B1, p - 1)]
    AD = [(k * bp * (p + 1) / (2 * (2 * m + 1)), B1, p + 1)]
    ZC = [(k * bq, A0, q), (-k * bq * g_q, A1, q - 1)]
    ZD = [(-k * bq * (q + 1) / (2 * (2 * m + 1)), A1, q + 1)]

    def shift(terms):  # column n takes the entry of column n - 2 (B column of (A.29)-type recursion)
        out = []
        for c, x, o in terms:
            cs, os_ = np.zeros_like(c), np.zeros_like(o)
            cs[:, 2:], os_[:, 2:] = c[:, :-2], o[:, :-2]
            out.append((ca * cs, x, os_))
        return out

    # B column: (2n-3)/n * Z + (n-2)(n-3)/(n(n-1)) * A_{n-2}
    BC = [(cz * c, x, o) for c, x, o in ZC] + shift(AC)
    BD = [(cz * c, x, o) for c, x, o in ZD] + shift(AD)
    out = {}
    for key, terms in (("AC", AC), ("AD", AD), ("BC", BC), ("BD", BD)):
        clean = []
        for c, x, o in terms:
            c = np.where(c != 0, c, 0.0).astype(dt)
            c.setflags(write=False)
            o = np.clip(np.where(c != 0, o, 0), 0, None)
            o.setflags(write=False)
            clean.append((c, x, o))
        out[key] = clean
    return out


@functools.cache
def _master(nmax: int, extended: bool = False) -> dict[str, np.ndarray]:
    """Alpha-independent entries for degrees ``2 .. nmax`` indexed ``[m, n]`` (same parity);
    ``extended``: in ``numpy.longdouble`` from the moments' ``hi + lo``.  Also the
    magnitudes of the terms behind each entry (keys with a trailing ``"abs"``), which bound
    its rounding: ``|delta entry| <~ eps * abs-entry``."""
    dt = np.longdouble if extended else float
    mu = moments.table_extended() if extended else moments.table()
    if 2 * nmax + 1 > mu.shape[1] - 1:
        raise RuntimeError("moment table too short for the requested degrees")
    out = {}
    for key, terms in _terms(nmax).items():
        vals = [c.astype(dt) * mu[x][o] for c, x, o in terms]
        vals = [np.where(c != 0, v, 0.0) for (c, _, _), v in zip(terms, vals)]
        M = sum(vals)
        if not np.all(np.isfinite(M)):
            raise RuntimeError("moment table corrupt for the requested degrees")
        out[key] = M
        out[key + "abs"] = sum(np.abs(v) for v in vals)
    for M in out.values():
        M.setflags(write=False)
    return out


def moment_sensitivity(alpha: float, ns: np.ndarray, G: np.ndarray) -> np.ndarray:
    """``s[X, p] = sum_ij G_ij dW_ij / d mu_X(p)`` for the wall on degrees ``ns`` (float64).

    With ``G = outer(S^T u, x)`` for a functional ``u . x`` of the solution of
    ``(I - S W) x = b``, ``s`` is that functional's first-order change per unit change of
    each tabulated moment; the table's rounding then moves it by at most
    ``sum |s mu| eps_table / 2``.
    """
    ns = np.asarray(ns, dtype=int)
    nmax = _nmax_for(int(ns.max()))
    L = ns.size
    P = moments.max_order() + 1
    e = ns[:, None] + ns[None, :]
    pw = float(alpha) ** np.arange(2 * int(ns.max()) + 2, dtype=float)
    ix = np.ix_(ns, ns)
    s = np.zeros((3, P))
    for key, (r, c, off) in BLOCKS.items():
        g = G[r * L : (r + 1) * L, c * L : (c + 1) * L] * pw[e + off]
        for coef, x, order in _terms(nmax)[key]:
            s[x] += np.bincount(order[ix].ravel(), weights=(coef[ix].astype(float) * g).ravel(), minlength=P)
    return s


def preload(nmax: int = 64) -> None:
    """Load the moment table and build the master entries for degrees up to ``nmax`` (done
    lazily by the first solve otherwise; the command line does it before its clock starts)."""
    _master(_nmax_for(nmax))


def wall_matrix(alpha: float, ns: np.ndarray, *, extended: bool = False, magnitude: bool = False) -> np.ndarray:
    """The wall operator on scaled coefficients about a sphere of radius ``alpha``.

    Parameters
    ----------
    alpha : float
        Sphere radius (tube radius 1).
    ns : array of int
        Degrees of one parity (see :func:`degrees`).
    extended : bool
        In ``numpy.longdouble`` from the moments' ``hi + lo`` (near contact the operator
        amplifies a relative change of 1e-16 in its entries to 1e-10 in K at alpha = 0.99).
    magnitude : bool
        Return the entries' rounding scale instead: the sum of the magnitudes of the terms
        behind each entry (``|rounding| <~ a few eps`` times it).

    Returns
    -------
    W : ndarray, shape (2L, 2L)
        ``(C, D) = W @ (A, B)`` for the correction that cancels the singular field
        ``(A, B)`` on ``rho = 1`` (blocks ordered ``[C; D]`` by ``[A, B]``).
    """
    ns = np.asarray(ns, dtype=int)
    nmax = _nmax_for(int(ns.max()))
    M = _master(nmax, extended)
    ix = np.ix_(ns, ns)
    dt = np.longdouble if extended else float
    e = (ns[:, None] + ns[None, :])
    a = dt(alpha)
    pw = a ** np.arange(2 * int(ns.max()) + 2, dtype=dt)   # alpha**k, k = 0 .. 2 nmax + 1
    L = ns.size
    sfx = "abs" if magnitude else ""
    W = np.empty((2 * L, 2 * L), dtype=dt)
    for key, (r, c, off) in BLOCKS.items():
        W[r * L : (r + 1) * L, c * L : (c + 1) * L] = M[key + sfx][ix] * pw[e + off]
    return W


def _nmax_for(n: int) -> int:
    """Round the master size up (few distinct caches); bounded by the moment table."""
    cap = max_degree()
    size = 64
    while size < n:
        size *= 2
    size = min(size, cap)
    if n > size:
        raise ValueError(f"degree {n} exceeds the moment table (max degree {cap})")
    return size
