"""The tube-wall correction as a Fourier-Bessel field, evaluated at arbitrary points.

The modal wall operator (:mod:`mor.wall`) gives the correction's regular coefficients about
the sphere centre, which converge only within ``r < 2``.  Anywhere else in the tube the
correction is evaluated from its Fourier form (docs/wall_operator.md, docs/kernels.md)::

    psi_c = int_0^inf [a(k) rho I1(k rho) + b(k) (rho^2 I0(k rho) - 2 rho I1(k rho) / k)] T(kz) dk

with ``T = cos`` (even degrees) or ``sin`` (odd degrees).  For the stream function
``F(rho) cos kz`` the velocity is ``u_z = F'/rho cos kz``, ``u_rho = k F/rho sin kz``, and the
pressure of the second bracket is ``2 k I0(k rho) sin kz`` (``sin -> -cos``, ``cos -> sin``
for the odd parity); the potential bracket carries none.  ``a, b`` collect the singular
coefficients through the Fourier forms listed in :mod:`mor.wall`.

This module also keeps the thesis' own route as a slow cross-check of the moment table:
Fourier-transform the wall velocity of the singular field numerically, solve for the
correction wavenumber by wavenumber ((A.21)-(A.30) in stream-function form), and project
the correction's surface velocity with (A.9)-(A.10) (:func:`seed_route_regular`).
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import special as sp

from harmonic.legendre import gauss_nodes, project_legendre, project_polar
from harmonic.modes import Modes

from .kernels import bessel_g_scaled, kernels_scaled
from .wall import _sign


@functools.cache
def _gl(m: int) -> tuple[np.ndarray, np.ndarray]:
    return gauss_nodes(m)


def k_grid(k_max: float, h: float, small: float = 1e-14, nodes: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre nodes on ``(0, k_max)``: geometric panels below 1, width ``h`` above."""
    x, w = _gl(nodes)
    edges = [1.0]
    while edges[-1] > small:
        edges.append(edges[-1] / 2)
    edges = edges[::-1]
    n_up = max(1, int(np.ceil((k_max - 1.0) / h)))
    edges = np.concatenate([edges, np.linspace(1.0, max(k_max, 1.0 + h), n_up + 1)[1:]])
    lo, hi = edges[:-1], edges[1:]
    half, mid = (hi - lo) / 2, (hi + lo) / 2
    k = (mid[:, None] + half[:, None] * x[None, :]).ravel()
    wk = (half[:, None] * w[None, :]).ravel()
    return k, wk


def _spectral(modes: Modes, k: np.ndarray) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """``exp(-k) * (a(k), b(k))`` of the wall correction, per parity present in ``modes``.

    Computed in the log domain so nothing overflows: the amplitudes grow at most like
    ``exp(alpha k)`` and the kernels decay like ``exp(-2 k)``.
    """
    alpha = modes.radius
    n = modes.n
    A = dict(zip(n.tolist(), modes.A))
    B = dict(zip(n.tolist(), modes.B))
    a1, b1, a0 = kernels_scaled(k)        # times exp(2k)
    logk = np.log(alpha * k)
    out = {}
    for parity in (0, 1):
        degs = sorted(d for d in n.tolist() if d % 2 == parity)
        if not degs:
            continue
        p1 = np.zeros_like(k)
        p0 = np.zeros_like(k)
        for d in degs:
            s = float(_sign(np.array(d)))
            # K1-type: A_d plus the G_{d}-part of B_{d+2}; weight (2/pi) s_d (alpha k)^(d-1)/d!
            c1 = A.get(d, 0.0) + B.get(d + 2, 0.0) * d * (d - 1) / ((d + 2) * (d + 1))
            if c1 != 0.0:
                p1 += c1 * s * np.exp((d - 1) * logk - sp.gammaln(d + 1) - k)
            # K0-type: the Z_d = (-1)^d d_z^(d-2)(rho^2/r) part of B_d, weight (2/pi) s_d k^(d-2)
            bd = B.get(d, 0.0)
            if bd != 0.0:
                c0 = bd * s * (2 * d - 3) / (d * (d - 1)) / alpha
                p0 += c0 * np.exp((d - 2) * logk - sp.gammaln(d - 1) - k)
        p1 *= 2 / np.pi
        p0 *= 2 / np.pi
        out[parity] = (a1 * p1 + a0 * p0, b1 * p1 - a1 * p0)
    return out


def correction_field(modes: Modes, rho: np.ndarray, z: np.ndarray, *,
                     k_max: float | None = None, chunk: int = 256) -> dict[str, np.ndarray]:
    """Velocity ``(u_rho, u_z)``, pressure ``p`` and stream function ``psi`` of the wall
    correction of ``modes``' singular part.

    Parameters
    ----------
    modes : Modes
        Only ``A, B`` (the singular coefficients, scaled about ``modes.radius``) are used.
    rho, z : array
        Points in the tube, ``0 <= rho <= 1`` (broadcast together).
    k_max : float, optional
        Upper wavenumber; default from the decay ``k^nmax exp(-k (2 - max rho))``.
    """
    rho, z = np.broadcast_arrays(np.asarray(rho, float), np.asarray(z, float))
    shape = rho.shape
    rho, z = rho.ravel(), z.ravel()
    k, wk = _grid_for(modes, rho, z, k_max)
    spec = _spectral(modes, k)
    out = {name: np.zeros(rho.size) for name in ("u_rho", "u_z", "p", "psi")}
    for s in range(0, rho.size, chunk):
        r = rho[s : s + chunk][:, None]
        zz = z[s : s + chunk][:, None]
        kr = k[None, :] * r
        damp = np.exp(-k[None, :] * (1.0 - r))          # with exp(-k) in a, b: exp(k rho) overall
        i0 = sp.ive(0, kr) * damp
        i1 = sp.ive(1, kr) * damp
        g = bessel_g_scaled(kr) * damp                    # I0 - 2 I1/(k rho), scaled likewise
        kk = k[None, :]
        for parity, (a, b) in spec.items():
            a_ = a[None, :] * wk[None, :]
            b_ = b[None, :] * wk[None, :]
            c, sn = np.cos(kk * zz), np.sin(kk * zz)
            uz_k = a_ * kk * i0 + b_ * kk * r * i1
            ur_k = a_ * kk * i1 + b_ * kr * g
            p_k = b_ * 2 * kk * i0
            psi_k = a_ * r * i1 + b_ * r * r * g
            T, Tp = (c, sn) if parity == 0 else (sn, -c)
            out["u_z"][s : s + chunk] += (uz_k * T).sum(1)
            out["u_rho"][s : s + chunk] += (ur_k * Tp).sum(1)
            out["p"][s : s + chunk] += (p_k * Tp).sum(1)
            out["psi"][s : s + chunk] += (psi_k * T).sum(1)
    return {key: v.reshape(shape) for key, v in out.items()}


def correction_grid(modes: Modes, rho: np.ndarray, z: np.ndarray, *,
                    k_max: float | None = None) -> dict[str, np.ndarray]:
    """:func:`correction_field` on the tensor grid ``rho[i], z[j]`` (arrays shaped ``(len(rho), len(z))``).

    The integrand factorises into a function of ``rho`` times ``cos kz`` or ``sin kz``, so
    the quadrature is two matrix products (Bessel functions evaluated once per ``rho``).
    """
    rho = np.asarray(rho, float).ravel()
    z = np.asarray(z, float).ravel()
    k, wk = _grid_for(modes, rho, z, k_max)
    spec = _spectral(modes, k)
    kr = np.outer(rho, k)
    damp = np.exp(-np.outer(1.0 - rho, k))
    i0 = sp.ive(0, kr) * damp
    i1 = sp.ive(1, kr) * damp
    g = bessel_g_scaled(kr) * damp
    r = rho[:, None]
    kz = np.outer(k, z)
    c, sn = np.cos(kz), np.sin(kz)
    out = {name: np.zeros((rho.size, z.size)) for name in ("u_rho", "u_z", "p", "psi")}
    for parity, (a, b) in spec.items():
        a_, b_ = (a * wk)[None, :], (b * wk)[None, :]
        T, Tp = (c, sn) if parity == 0 else (sn, -c)
        out["u_z"] += (a_ * k * i0 + b_ * k * r * i1) @ T
        out["u_rho"] += (a_ * k * i1 + b_ * kr * g) @ Tp
        out["p"] += (b_ * 2 * k * i0) @ Tp
        out["psi"] += (a_ * r * i1 + b_ * r * r * g) @ T
    return out


def _grid_for(modes: Modes, rho: np.ndarray, z: np.ndarray, k_max: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Wavenumber nodes: up to where ``k^nmax exp(-k (2 - rho_max))`` is negligible, panels
    short enough for ``cos(k z_max)`` (16 Gauss points per panel)."""
    nmax = int(modes.n.max())
    rmax = float(rho.max()) if rho.size else 0.0
    if k_max is None:
        k_max = (nmax + 60.0) / max(2.0 - rmax - 0.5 * modes.radius, 0.25) + 20.0
    zmax = float(np.abs(z).max()) if z.size else 0.0
    h = min(2.0, 6.0 / (1.0 + zmax))
    return k_grid(k_max, h)


def singular_field(modes: Modes, rho: np.ndarray, z: np.ndarray) -> dict[str, np.ndarray]:
    """Velocity, pressure and stream function of the singular part of ``modes`` (closed form),
    cylindrical components."""
    rho, z = np.broadcast_arrays(np.asarray(rho, float), np.asarray(z, float))
    sing = Modes(modes.n, modes.A, modes.B, np.zeros_like(modes.C), np.zeros_like(modes.D), modes.radius)
    r = np.hypot(rho, z)
    th = np.arctan2(rho, z)
    with np.errstate(divide="ignore", invalid="ignore"):  # r = 0 (inside the particle) -> inf/nan
        vr, vt = sing.velocity(r, th)
        p = sing.pressure(r, th)
        psi = sing.stream_function(r, th)
    s, c = np.sin(th), np.cos(th)
    return {"u_rho": vr * s + vt * c, "u_z": vr * c - vt * s, "p": p, "psi": psi}


def seed_route_regular(modes: Modes, degrees: np.ndarray, *, z_max: float = 40.0,
                       nz: int = 1601, k_max: float = 30.0, nodes: int = 96) -> tuple[np.ndarray, np.ndarray]:
    """Regular coefficients of the wall correction by the thesis' numerical route (slow).

    1. Wall velocity ``V_rho(z), V_z(z)`` of the singular field on ``rho = 1`` (closed form);
    2. its Fourier transforms by the trapezoidal rule on ``|z| <= z_max`` (A.23)-(A.26);
    3. per wavenumber, the correction ``F = a rho I1 + b (rho^2 I0 - 2 rho I1/k)`` with
       ``-u`` on the wall, i.e. the 2x2 solve behind (A.27)-(A.30);
    4. the correction's velocity on ``r = alpha`` by quadrature in ``k``, projected with
       (A.9)-(A.10) onto ``P_{n-1}`` and ``G_n / sin(theta)``, then converted to ``(C, D)``.

    Accurate to ~1e-8 for moderate ``alpha`` and degrees; a cross-check of :mod:`mor.wall`,
    not a solver path.
    """
    alpha = modes.radius
    zs = np.linspace(-z_max, z_max, nz)
    dz = zs[1] - zs[0]
    wall = singular_field(modes, np.ones_like(zs), zs)
    k, wk = k_grid(k_max, 0.25)
    # Fourier transforms of the wall data by the trapezoidal rule (the data vanish at the ends)
    ft = {key: np.empty_like(k) for key in ("z_c", "z_s", "r_c", "r_s")}
    for s0 in range(0, k.size, 128):
        kz = np.outer(k[s0 : s0 + 128], zs)
        c, s = np.cos(kz), np.sin(kz)
        ft["z_c"][s0 : s0 + 128] = c @ wall["u_z"] * dz
        ft["z_s"][s0 : s0 + 128] = s @ wall["u_z"] * dz
        ft["r_c"][s0 : s0 + 128] = c @ wall["u_rho"] * dz
        ft["r_s"][s0 : s0 + 128] = s @ wall["u_rho"] * dz
    i0, i1 = sp.iv(0, k), sp.iv(1, k)
    # rows: u_z(1) = k (a I0 + b I1) T ;  u_rho(1) = k (a I1 + b (I0 - 2 I1/k)) T'
    m11, m12 = k * i0, k * i1
    m21, m22 = k * i1, k * i0 - 2 * i1
    det = m11 * m22 - m12 * m21
    t, w = gauss_nodes(nodes)
    th = np.arccos(t)
    rho_s, z_s = alpha * np.sin(th), alpha * np.cos(th)
    vr = np.zeros_like(t)
    vt = np.zeros_like(t)
    for parity, (zk, rk, sgn) in {0: ("z_c", "r_s", 1.0), 1: ("z_s", "r_c", -1.0)}.items():
        # wall data -> per-k amplitudes; inverse transform (1/pi) int_0^inf
        gz = -ft[zk] / np.pi
        gr = -ft[rk] / np.pi * sgn
        a = (gz * m22 - m12 * gr) / det
        b = (m11 * gr - m21 * gz) / det
        kr = np.outer(rho_s, k)
        I0, I1 = sp.iv(0, kr), sp.iv(1, kr)
        kz = np.outer(z_s, k)
        T, Tp = (np.cos(kz), np.sin(kz)) if parity == 0 else (np.sin(kz), -np.cos(kz))
        uz = ((a * k * I0 + b * k * rho_s[:, None] * I1) * T * wk).sum(1)
        with np.errstate(invalid="ignore", divide="ignore"):
            ur = ((a * k * I1 + b * (k * rho_s[:, None] * I0 - 2 * I1)) * Tp * wk).sum(1)
        vr += uz * np.cos(th) + ur * np.sin(th)
        vt += -uz * np.sin(th) + ur * np.cos(th)
    degrees = np.asarray(degrees, dtype=int)
    bv = project_legendre(vr, degrees, t, w)        # v_r = sum b_n P_{n-1}
    av = project_polar(vt, degrees, t, w)           # v_t = sum a_n sin(theta) Q_n
    # regular mode on r = alpha: v_r = (C + D)/a^2, v_t = -(n C + (n+2) D)/a^2
    n = degrees.astype(float)
    f = bv * alpha**2
    af1 = -av * alpha**2
    D = (af1 - n * f) / 2.0
    C = f - D
    return C, D
