"""The tube-wall correction assembled as matrix products over a shared wavenumber grid.

For target points ``i`` and mirror-symmetric source rings ``j`` (ring ``j`` at ``z_j`` and
its mirror at ``-z_j``, densities ``q_z`` even and ``q_s`` odd under ``z -> -z``), the
correction of :mod:`bie.tube` is, with ``cos k (z_i - z_j) = c_i c_j + s_i s_j`` and
``sin k (z_i - z_j) = s_i c_j - c_i s_j`` (``c_i = cos k z_i`` ...), a sum over wavenumber
nodes of products of target and source factors.  Folding the mirror pair cancels half the
terms: per node ``k`` there are 2 columns (``k >= 2``: scaled Bessel factors,
``exp(-k (1 - rho_i))`` on the target side, ``exp(-k (1 - s_j))`` on the source side) or
4 (``k < 2``: the target functions relative to their wall values plus the two wall values,
see :mod:`bie.tube`).  ``C = T @ S.T`` is then one BLAS product.

The wavenumber grid is shared by all pairs: a graded rule on ``[0, 1/4]`` (``k = u^6/4``,
for the ``log k`` singularity at 0), panels on ``[1/4, 2]``, and above ``k = 2`` 16-point
Gauss-Legendre panels no wider than ``k`` (Bessel ratios vary on that scale), than
``w_osc / dz_max(k)`` (the largest ``|z_i| + |z_j|`` among pairs whose decay
``exp(-k (2 - rho_i - s_j))`` still exceeds ``exp(-decay)`` at ``k``; near contact only
points close to the gap survive at large ``k``, so the panels widen), and than
``w_dec / h_min``; the grid ends at ``decay / h_min``, ``h_min = min (2 - rho_i - s_j)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.special as sp
from numba import njit

from harmonic.legendre import gauss_nodes

from .bessel import _i_series, ive0, ive1
from .tube import K_SMALL, bessel_differences, delta_scaled, source_coefficients


@dataclass(frozen=True)
class KGrid:
    """Wavenumber nodes ``k`` and weights ``w`` (``k < 2`` first, then ``k >= 2``)."""

    k: np.ndarray
    w: np.ndarray
    n_small: int

    @property
    def size(self) -> int:
        return self.k.size


def _reach(one_minus_rho: np.ndarray, absz: np.ndarray):
    """``Z(tau) = max |z|`` over the points with ``1 - rho <= tau`` (step function)."""
    order = np.argsort(one_minus_rho)
    thr = one_minus_rho[order]
    zmax = np.maximum.accumulate(absz[order])

    def Z(tau: float) -> float:
        i = np.searchsorted(thr, tau, side="right")
        return float(zmax[i - 1]) if i > 0 else 0.0

    return Z, float(thr[0])


def kgrid(t_rho, t_z, s_rho, s_z, *, decay: float = 36.0, w_osc: float = 12.0,
          w_dec: float = 20.0, n_log: int = 40) -> KGrid:
    """The shared wavenumber grid for targets ``(t_rho, t_z)`` and sources ``(s_rho, +-s_z)``."""
    Zt, ht = _reach(1.0 - np.asarray(t_rho), np.abs(t_z))
    Zs, hs = _reach(1.0 - np.asarray(s_rho), np.abs(s_z))
    hmin = max(ht + hs, 1e-6)
    kmax = max(decay / hmin, 4.0)

    def dzmax(k: float) -> float:
        tau = decay / k
        return Zt(tau - hs) + Zs(tau - ht) + 1e-3

    xs, ws = gauss_nodes(16)
    xl, wl = gauss_nodes(n_log)
    k0 = 0.25
    u = 0.5 * (xl + 1.0)
    ks = [k0 * u**6]
    wk = [0.5 * wl * 6.0 * k0 * u**5]
    # [1/4, 2]: panels limited by the oscillation of the widest pairs
    a = k0
    while a < K_SMALL - 1e-12:
        b = min(K_SMALL, a + min(0.875, w_osc / dzmax(a)))
        ks.append(0.5 * (a + b) + 0.5 * (b - a) * xs)
        wk.append(0.5 * (b - a) * ws)
        a = b
    n_small = sum(x.size for x in ks)
    while a < kmax:
        width = min(a, w_osc / dzmax(a), w_dec / hmin)
        b = min(kmax, a + width)
        ks.append(0.5 * (a + b) + 0.5 * (b - a) * xs)
        wk.append(0.5 * (b - a) * ws)
        a = b
    return KGrid(np.concatenate(ks), np.concatenate(wk), n_small)


CUTOFF = 45.0  # factors with exp(-k (1 - r)) < exp(-CUTOFF) are dropped (set to 0)


@dataclass(frozen=True)
class BesselTable:
    """Scaled Bessel functions ``ive(0|1, k r)`` of points ``r`` on a wavenumber grid,
    evaluated only where ``k (1 - r) <= CUTOFF`` (elsewhere the factor they enter carries
    ``exp(-k (1 - r))`` and is dropped; they are left 0)."""

    i0: np.ndarray
    i1: np.ndarray

    @staticmethod
    def of(k: np.ndarray, r: np.ndarray) -> BesselTable:
        i0, i1 = _bessel_table(np.asarray(k, float), np.asarray(r, float))
        return BesselTable(i0, i1)


@njit(cache=True, error_model="numpy")
def _bessel_table(k: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``ive(0|1, k r)`` where ``k (1 - r) <= CUTOFF``, else 0 (:class:`BesselTable`)."""
    i0 = np.zeros((k.size, r.size))
    i1 = np.zeros((k.size, r.size))
    for q in range(k.size):
        for j in range(r.size):
            if k[q] * (1.0 - r[j]) <= CUTOFF:
                x = k[q] * r[j]
                i0[q, j] = ive0(x)
                i1[q, j] = ive1(x)
    return i0, i1


@njit(cache=True, error_model="numpy")
def _deltas(k: np.ndarray, i0: np.ndarray, i1: np.ndarray) -> np.ndarray:
    out = np.empty(k.size)
    for q in range(k.size):
        out[q] = delta_scaled(k[q], i0[q], i1[q])
    return out


def k_table(k: np.ndarray) -> np.ndarray:
    """``(ive0(k), ive1(k), kve0(k), kve1(k), Delta(k) e^{-2k})`` as rows."""
    i0, i1 = sp.ive(0, k), sp.ive(1, k)
    return np.vstack([i0, i1, sp.kve(0, k), sp.kve(1, k), _deltas(k, i0, i1)])


@njit(cache=True, error_model="numpy")
def _phase(x: float, shift: bool) -> tuple[float, float]:
    """``(cos x, sin x)``, or with ``shift`` ``(cos, sin)(x - pi/2) = (sin x, -cos x)``."""
    if shift:
        return math.sin(x), -math.cos(x)
    return math.cos(x), math.sin(x)


@njit(cache=True, error_model="numpy")
def source_factors(k: np.ndarray, wk: np.ndarray, n_small: int, s: np.ndarray, z: np.ndarray,
                   w: np.ndarray, kt: np.ndarray, i0s: np.ndarray, i1s: np.ndarray,
                   shift: bool = False, exact_ss: bool = False) -> np.ndarray:
    """Folded source factors ``S`` (rows: ``q_z`` of sources, then ``q_s``); with ``shift`` at
    the phase ``k z - pi/2`` (``cos -> sin``, ``sin -> -cos``: see :func:`correction_matrix`);
    ``exact_ss`` for single (unfolded) rings (:func:`bie.tube.source_coefficients`)."""
    nk = k.size
    ns = s.size
    ncol = 4 * n_small + 2 * (nk - n_small)
    S = np.zeros((2 * ns, ncol))
    for j in range(ns):
        pref = 2.0 * s[j] * w[j] / (2.0 * math.pi)  # fold factor 2, ring factor s/2pi
        col = 0
        for q in range(nk):
            kk = k[q]
            if q >= n_small and kk * (1.0 - s[j]) > CUTOFF:
                col += 2
                continue
            a, b, ar, br, pzz, psz, pzs, pss = source_coefficients(
                kk, s[j], i0s[q, j], i1s[q, j], kt[0, q], kt[1, q], kt[2, q], kt[3, q], kt[4, q], exact_ss)
            es = math.exp(-kk * (1.0 - s[j]))
            f = pref * wk[q] * es
            c, sn = _phase(kk * z[j], shift)
            if q < n_small:
                ea = math.exp(-kk)
                S[j, col] = f * ea * a * c
                S[j, col + 1] = f * ea * b * c
                S[j, col + 2] = -f * pzz * c
                S[j, col + 3] = -f * psz * c
                S[ns + j, col] = -f * ea * ar * sn
                S[ns + j, col + 1] = -f * ea * br * sn
                S[ns + j, col + 2] = f * pzs * sn
                S[ns + j, col + 3] = -f * pss * sn
                col += 4
            else:
                S[j, col] = f * a * c
                S[j, col + 1] = f * b * c
                S[ns + j, col] = -f * ar * sn
                S[ns + j, col + 1] = -f * br * sn
                col += 2
    return S


@njit(cache=True, error_model="numpy")
def target_factors(k: np.ndarray, n_small: int, rho: np.ndarray, z: np.ndarray,
                   i0t: np.ndarray, i1t: np.ndarray, shift: bool = False) -> np.ndarray:
    """Target factors ``T`` (rows: ``u_z`` at the targets, then ``u_rho``)."""
    nk = k.size
    nt = rho.size
    ncol = 4 * n_small + 2 * (nk - n_small)
    T = np.zeros((2 * nt, ncol))
    for i in range(nt):
        col = 0
        r = rho[i]
        for q in range(nk):
            kk = k[q]
            c, sn = _phase(kk * z[i], shift)
            if q < n_small:
                d0, d1, e1 = bessel_differences(kk, r)
                T[i, col] = kk * d0 * c
                T[i, col + 1] = (2.0 * d0 + kk * e1) * c
                T[i, col + 2] = c
                T[nt + i, col] = kk * d1 * sn
                T[nt + i, col + 1] = kk * r * d0 * sn
                T[nt + i, col + 3] = r * sn
                col += 4
            elif kk * (1.0 - r) > CUTOFF:
                col += 2
            else:
                et = math.exp(-kk * (1.0 - r))
                i0 = i0t[q, i]
                i1 = i1t[q, i]
                T[i, col] = kk * i0 * et * c
                T[i, col + 1] = (2.0 * i0 + kk * r * i1) * et * c
                T[nt + i, col] = kk * i1 * et * sn
                T[nt + i, col + 1] = kk * r * i0 * et * sn
                col += 2
    return T


@njit(cache=True, error_model="numpy")
def pressure_factors(k: np.ndarray, n_small: int, rho: np.ndarray, z: np.ndarray,
                     i0t: np.ndarray, shift: bool = False) -> np.ndarray:
    """Target factors of the correction pressure ``p = 2 B k I0(k rho) sin`` (rows: targets)."""
    nk = k.size
    nt = rho.size
    ncol = 4 * n_small + 2 * (nk - n_small)
    T = np.zeros((nt, ncol))
    for i in range(nt):
        col = 0
        for q in range(nk):
            kk = k[q]
            sn = _phase(kk * z[i], shift)[1]
            if q < n_small:
                T[i, col + 1] = 2.0 * kk * _i_series(kk * rho[i], 0) * sn
                col += 4
            else:
                if kk * (1.0 - rho[i]) <= CUTOFF:
                    T[i, col + 1] = 2.0 * kk * i0t[q, i] * math.exp(-kk * (1.0 - rho[i])) * sn
                col += 2
    return T


@dataclass(frozen=True)
class Upsampling:
    """Finer source nodes for the wall correction and their map back to the panel nodes.

    Near contact the correction varies on the scale of the distance ``2 (1 - rho)`` to the
    image of a source in the wall, shorter than the panels there; each panel is split into
    ``n_sub`` equal subpanels (same order), so that subpanels are no longer than twice that
    distance, the density is interpolated from the panel's nodes, and the factors summed
    back (``S_panel = sum_sub L_sub^T S_sub``).
    """

    rho: np.ndarray
    z: np.ndarray
    w: np.ndarray
    coarse: np.ndarray  # (n_fine,) index (among the coarse sources) of the panel's first node
    lag: np.ndarray  # (n_sub_total, order, order) Lagrange matrices fine <- panel nodes
    order: int

    @property
    def size(self) -> int:
        return self.rho.size


@njit(cache=True, error_model="numpy")
def _fold_back(Sf: np.ndarray, first: np.ndarray, lag: np.ndarray, order: int, nc: int) -> np.ndarray:
    nf = Sf.shape[0] // 2
    ncol = Sf.shape[1]
    S = np.zeros((2 * nc, ncol))
    nsub = lag.shape[0]
    for b in range(nsub):
        f0 = b * order
        c0 = first[f0]
        for m in range(order):  # coarse node c0 + m
            for q in range(order):  # fine node f0 + q
                lv = lag[b, q, m]
                if lv == 0.0:
                    continue
                for col in range(ncol):
                    S[c0 + m, col] += lv * Sf[f0 + q, col]
                    S[nc + c0 + m, col] += lv * Sf[nf + f0 + q, col]
    return S


def correction_matrix(grid: KGrid, t_rho, t_z, s_rho, s_z, s_w, *, pressure: bool = False,
                      upsampling: Upsampling | None = None, folded: bool = True) -> np.ndarray:
    """Folded wall-correction block ``(2 nt, 2 ns)``: ``u = C . [q_z; q_s]`` (1/(8 pi) included).

    With ``pressure`` the ``(nt, 2 ns)`` block of the correction pressure.  With
    ``upsampling`` the source integrals use its finer nodes (``s_rho``, ``s_z``, ``s_w``
    are then only used for the count of coarse sources).

    With ``folded=False`` the sources are single rings (no mirror image; a body without
    fore-aft symmetry).  Every term of the correction depends on the heights only through
    ``cos k (z_i - z_j)`` or ``sin k (z_i - z_j)``, and ``cos(a - b) = cos a cos b +
    cos(a - pi/2) cos(b - pi/2)``, ``sin(a - b) = sin a cos b + sin(a - pi/2) cos(b - pi/2)``:
    so the unfolded block is the folded one (which pairs ``cos k z_i`` with ``cos k z_j``)
    plus the same at the phase ``k z - pi/2`` on both sides, halved (the fold factor 2).
    """
    kt = k_table(grid.k)
    t_rho = np.asarray(t_rho, float)
    t_z = np.asarray(t_z, float)
    if upsampling is None:
        src = (np.asarray(s_rho, float), np.asarray(s_z, float), np.asarray(s_w, float))
    else:
        src = (upsampling.rho, upsampling.z, upsampling.w)
    bs = BesselTable.of(grid.k, src[0])
    bt = BesselTable.of(grid.k, t_rho)
    shifts = (False,) if folded else (False, True)
    Ts, Ss = [], []
    for sh in shifts:
        S = source_factors(grid.k, grid.w, grid.n_small, *src, kt, bs.i0, bs.i1, sh, not folded)
        if upsampling is not None:
            u = upsampling
            S = _fold_back(S, u.coarse, u.lag, u.order, np.asarray(s_rho).size)
        if pressure:
            T = pressure_factors(grid.k, grid.n_small, t_rho, t_z, bt.i0, sh)
        else:
            T = target_factors(grid.k, grid.n_small, t_rho, t_z, bt.i0, bt.i1, sh)
        Ts.append(T)
        Ss.append(S if folded else 0.5 * S)
    return np.hstack(Ts) @ np.hstack(Ss).T
