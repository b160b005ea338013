"""Spectral quadrature of smooth axisymmetric contours (for :mod:`harmonic.contour`).

The mirrored curve is ``x(t) = z(t)`` even and ``y(t) = rho(t)`` odd in ``t``, so with
samples at ``t_k = k pi / N`` (``k = 0..N``) the interpolants are a cosine series (DCT-I of
``z``) and a sine series (DST-I of the interior ``rho``); every integrand is even (or, for
the volume, odd with its sine series integrated exactly), so the half-period trapezoid rule
is the full-period one: spectrally accurate.  The integrals of the body of revolution
(volume, its centroid, surface area) have odd integrands; their sine series is integrated term
by term.  :func:`revolution` is the one implementation of these integrals: the contour features
and :class:`harmonic.curve.GeneratingCurve` both call it.
"""

from __future__ import annotations

import functools

import numpy as np
import scipy.fft as sfft


def _cos_coeffs(z: np.ndarray) -> np.ndarray:
    """``A_j``, ``j = 0..N``, with ``z(t) = sum A_j cos(j t)`` interpolating the samples."""
    N = z.shape[-1] - 1
    A = sfft.dct(z, type=1, axis=-1) / N
    A[..., 0] /= 2
    A[..., -1] /= 2
    return A


def _sin_coeffs(rho: np.ndarray) -> np.ndarray:
    """``B_j``, ``j = 0..N`` (``B_0 = B_N = 0``), with ``rho(t) = sum B_j sin(j t)``."""
    N = rho.shape[-1] - 1
    B = np.zeros_like(rho)
    B[..., 1:-1] = sfft.dst(rho[..., 1:-1], type=1, axis=-1) / N
    return B


def _cos_eval(c: np.ndarray) -> np.ndarray:
    """``sum_j c_j cos(j t_k)`` at the samples (``c_0``, ``c_N`` included)."""
    e = c.copy()
    e[..., 1:-1] /= 2
    return sfft.dct(e, type=1, axis=-1)


def _sin_eval(c: np.ndarray) -> np.ndarray:
    """``sum_j c_j sin(j t_k)`` at the samples (zero at both ends)."""
    out = np.zeros_like(c)
    out[..., 1:-1] = sfft.dst(c[..., 1:-1], type=1, axis=-1) / 2
    return out


def _trapezoid(f: np.ndarray) -> np.ndarray:
    """``int_0^{2 pi} f dt`` of an even periodic integrand from its half-period samples."""
    N = f.shape[-1] - 1
    return 2 * np.pi / N * (f.sum(-1) - 0.5 * (f[..., 0] + f[..., -1]))


def _half_period(f: np.ndarray) -> np.ndarray:
    """``int_0^pi f dt`` of an odd periodic integrand from its samples: its sine series
    integrated term by term (``int_0^pi sin(j t) dt = 2/j`` for odd ``j``, 0 for even)."""
    N = f.shape[-1] - 1
    j = np.arange(N + 1)
    odd = (j % 2) == 1
    return (_sin_coeffs(f)[..., odd] * (2.0 / j[odd])).sum(-1)


def _derivatives(z: np.ndarray, rho: np.ndarray):
    """``(z', z'', rho', rho'')`` in ``t`` at the samples, from the trigonometric interpolants."""
    j = np.arange(z.shape[-1], dtype=float)
    A, B = _cos_coeffs(z), _sin_coeffs(rho)
    return _sin_eval(-j * A), _cos_eval(-(j**2) * A), _cos_eval(j * B), _sin_eval(-(j**2) * B)


def revolution(z: np.ndarray, rho: np.ndarray, derivatives=None) -> dict[str, np.ndarray]:
    """Integrals of smooth generating curves from samples at ``t_k = k pi / N`` (batch ``(..., N+1)``).

    Signed by the direction of travel (positive for a curve from the front pole, larger ``z``,
    to the back): ``volume = -pi int_0^pi rho^2 z' dt``, its axial ``centroid`` (volume
    moment over volume), ``surface`` area ``2 pi int rho |x'| dt``, the ``length`` of the
    generating curve; of the meridian section (the curve and its mirror image, the closed
    contour a camera sees): signed ``area`` ``1/2 oint (z rho' - rho z')``, the moments
    ``m10 = oint z^2 rho' / 2``, ``m20 = oint z^3 rho' / 3``, ``m02 = -oint rho^3 z' / 3``.
    """
    zp, _, rp, _ = _derivatives(z, rho) if derivatives is None else derivatives
    speed = np.hypot(zp, rp)
    volume = -np.pi * _half_period(rho**2 * zp)
    return {"volume": volume, "centroid": -np.pi * _half_period(rho**2 * z * zp) / volume,
            "surface": 2 * np.pi * _half_period(rho * speed), "length": 0.5 * _trapezoid(speed),
            "area": 0.5 * _trapezoid(z * rp - rho * zp), "m10": _trapezoid(0.5 * z**2 * rp),
            "m20": _trapezoid(z**3 / 3.0 * rp), "m02": -_trapezoid(rho**3 / 3.0 * zp)}


def _spectral(z: np.ndarray, rho: np.ndarray):
    """Integrals, extents and convexity of smooth generating curves (equispaced samples)."""
    N = z.shape[-1] - 1
    j = np.arange(N + 1, dtype=float)
    A, B = _cos_coeffs(z), _sin_coeffs(rho)
    der = _derivatives(z, rho)
    zp, zpp, rp, rpp = der
    with np.errstate(invalid="ignore", divide="ignore"):  # the volume centroid of a flat curve
        ints = revolution(z, rho, der)
    s = np.sign(ints["area"])
    area = np.abs(ints["area"])
    m10, m20, m02 = s * ints["m10"], s * ints["m20"], s * ints["m02"]
    cx = m10 / area
    with np.errstate(invalid="ignore"):  # NaN for curves off the axis (check=False)
        inertia = np.sqrt((m20 - m10 * cx) / m02)
    raw = {"area": area, "perimeter": 2.0 * ints["length"], "cx": cx, "inertia": inertia}
    volume = np.abs(ints["volume"])
    curv = zp * rpp - rp * zpp
    tol = 1e-10 * np.abs(curv).max(axis=-1, keepdims=True)
    convex = np.all(curv >= -tol, axis=-1) | np.all(curv <= tol, axis=-1)
    zppp, rppp = _sin_eval(j**3 * A), _cos_eval(-(j**3) * B)
    length = _extremum(z, zp, zpp, zppp, +1) - _extremum(z, zp, zpp, zppp, -1)
    breadth = 2.0 * _extremum(rho, rp, rpp, rppp, +1)
    return raw, volume, length, breadth, convex


def _series_at(coef: np.ndarray, t: np.ndarray, kind: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A cosine (``kind="cos"``) or sine series and its first two derivatives at one ``t`` per
    curve (rows of ``coef``)."""
    j = np.arange(coef.shape[-1], dtype=float)
    e = np.ones(t.shape + (coef.shape[-1],), dtype=complex)
    e[..., 1:] = np.exp(1j * t)[..., None]
    e = np.cumprod(e, axis=-1)                 # exp(i j t) by powers: one exponential per point
    c, sn = e.real, e.imag
    if kind == "cos":
        return (coef * c).sum(-1), -(j * coef * sn).sum(-1), -(j * j * coef * c).sum(-1)
    return (coef * sn).sum(-1), (j * coef * c).sum(-1), -(j * j * coef * sn).sum(-1)


def at(z: np.ndarray, rho: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(z(t), rho(t))`` of one smooth generating curve sampled at ``t_k = k pi / N``: its
    cosine and sine interpolants evaluated at the angles ``t`` (any shape)."""
    t = np.asarray(t, float)
    return _series_at(_cos_coeffs(z), t, "cos")[0], _series_at(_sin_coeffs(rho), t, "sin")[0]


def _extremum(f, fp, fpp, fppp, sign: int) -> np.ndarray:
    """Max (``sign`` +1) or min (-1) of a smooth periodic function from its samples and
    spectral derivatives: the best sample, then the stationary point of the cubic Taylor
    polynomial there (an error of order h^4 times the fourth derivative)."""
    k = np.argmax(sign * f, axis=-1)[..., None]
    f0, d1, d2, d3 = (np.take_along_axis(g, k, -1)[..., 0] for g in (f, fp, fpp, fppp))
    h = np.pi / (f.shape[-1] - 1)
    ok = sign * d2 < 0
    d2s = np.where(ok, d2, -sign * 1.0)
    delta = -d1 / d2s
    for _ in range(3):                     # f1 + f2 d + f3 d^2 / 2 = 0 near the Newton step
        delta = -(d1 + 0.5 * d3 * delta**2) / d2s
    delta = np.where(ok, np.clip(delta, -h, h), 0.0)
    val = f0 + d1 * delta + 0.5 * d2 * delta**2 + d3 * delta**3 / 6
    return sign * np.maximum(sign * val, sign * f0)


@functools.lru_cache(maxsize=8)
def _resampling(N: int, factor: int) -> tuple[np.ndarray, np.ndarray]:
    t = np.linspace(0.0, np.pi, factor * N + 1)
    jt = np.arange(N + 1)[:, None] * t[None, :]
    return np.cos(jt), np.sin(jt)


def _resample(z: np.ndarray, rho: np.ndarray, factor: int) -> tuple[np.ndarray, np.ndarray]:
    """The interpolants on ``factor`` times as many equispaced parameter values (batch)."""
    c, s = _resampling(z.shape[-1] - 1, factor)
    return _cos_coeffs(z) @ c, _sin_coeffs(rho) @ s
