"""Symbolic (sympy) reference fields of one axisymmetric Stokes mode ``psi = r**k G_n(cos th)``.

Independent of the library's formulas:

* ``G_n(t) = int_t^1 P_{n-1}(u) du`` (the Gegenbauer function of degree -1/2 is the
  antiderivative of ``-P_{n-1}`` that vanishes at the north pole), ``P`` from sympy.
* velocity from the stream-function convention of docs/conventions.md:
  ``v_r = (r**2 sin th)**-1 d psi/d th``, ``v_th = -(r sin th)**-1 d psi/dr``.
* the vector Laplacian is formed from the cylindrical components
  (``(lap u)_z = lap u_z``, ``(lap u)_rho = lap u_rho - u_rho/rho**2``, scalar Laplacian
  written in spherical coordinates) and rotated back to ``(r, th)``.
* the pressure is obtained from ``grad p = lap u`` itself: ``lap u`` of a mode is
  homogeneous of degree ``k - 4`` in ``r``, so a pressure without additive constant is
  homogeneous of degree ``k - 3`` and Euler's relation gives ``p = r (lap u)_r / (k - 3)``.
  The tests then *check* both components of ``grad p = lap u`` for this ``p`` (``dp_r``
  against ``lap_r`` and ``dp_t`` against ``lap_t``), so nothing is assumed.
* stresses from the textbook spherical strain rates, ``sigma = -p I + 2 e`` (mu = 1):
  ``e_rr = du_r/dr``, ``e_tt = (1/r) du_t/dth + u_r/r``, ``e_pp = u_r/r + u_t cot(th)/r``,
  ``e_rt = (r/2) d(u_t/r)/dr + (1/(2r)) du_r/dth``.

The expressions are rational in ``r``, ``t = cos th`` and ``s = sin th``, kept as two
independent symbols; ``d/dth = -s d/dt + t d/ds`` is the exact chain rule.  They are
evaluated with mpmath at 30 digits, so the reference carries no round-off at the 1e-12
level of the tests.  Nothing here imports :mod:`harmonic`.
"""

from __future__ import annotations

from functools import cache

import mpmath
import numpy as np
import sympy as sp

r, t, s, u = sp.symbols("r t s u")

FIELDS = ("psi", "E4psi", "div", "vr", "vt", "lap_r", "lap_t", "p", "dp_r", "dp_t",
          "rr", "rt", "tt", "pp")


def gegenbauer_expr(n: int, var: sp.Symbol = t) -> sp.Expr:
    """``G_n(var) = int_var^1 P_{n-1}(u) du`` as an expanded polynomial."""
    return sp.expand(sp.integrate(sp.legendre(n - 1, u), (u, var, 1)))


def d_th(f: sp.Expr) -> sp.Expr:
    """``d f / d th`` of ``f(r, t, s)`` with ``t = cos th``, ``s = sin th``."""
    return sp.expand(-s * sp.diff(f, t) + t * sp.diff(f, s))


def laplacian(f: sp.Expr) -> sp.Expr:
    """Scalar Laplacian ``r**-2 d_r(r**2 f_r) + (r**2 sin th)**-1 d_th(sin th f_th)``."""
    return sp.expand(sp.diff(r**2 * sp.diff(f, r), r) / r**2 + d_th(s * d_th(f)) / (r**2 * s))


def e2(psi: sp.Expr) -> sp.Expr:
    """Stokes operator ``E^2 psi = psi_rr + (sin th / r**2) d_th(psi_th / sin th)``."""
    return sp.expand(sp.diff(psi, r, 2) + s / r**2 * d_th(d_th(psi) / s))


def radial_power(n: int, which: str) -> int:
    """Power of ``x = r/a`` carried by coefficient ``which`` of degree ``n``."""
    return {"A": 1 - n, "B": 3 - n, "C": n, "D": n + 2}[which]


@cache
def mode(n: int, which: str) -> dict[str, sp.Expr]:
    """Symbolic fields of ``psi = r**k G_n(cos th)`` (``k = radial_power(n, which)``)."""
    k = radial_power(n, which)
    psi = sp.expand(r**k * gegenbauer_expr(n))
    vr = sp.expand(d_th(psi) / (r**2 * s))
    vt = sp.expand(-sp.diff(psi, r) / (r * s))
    uz = sp.expand(vr * t - vt * s)
    urho = sp.expand(vr * s + vt * t)
    lz = laplacian(uz)
    lrho = laplacian(urho) - urho / (r * s) ** 2
    lr = sp.expand(lz * t + lrho * s)
    lt = sp.expand(-lz * s + lrho * t)
    # k == 3 happens only for the potential mode C_3, whose Laplacian vanishes (tested).
    p = sp.Integer(0) if k == 3 else sp.expand(r * lr / (k - 3))
    e_rr = sp.diff(vr, r)
    e_tt = d_th(vt) / r + vr / r
    e_pp = vr / r + vt * t / (r * s)
    e_rt = r / 2 * sp.diff(vt / r, r) + d_th(vr) / (2 * r)
    return {
        "psi": psi,
        "E4psi": e2(e2(psi)),
        "div": sp.diff(r**2 * vr, r) / r**2 + d_th(s * vt) / (r * s),
        "vr": vr,
        "vt": vt,
        "lap_r": lr,
        "lap_t": lt,
        "p": p,
        "dp_r": sp.diff(p, r),
        "dp_t": d_th(p) / r,
        "rr": -p + 2 * e_rr,
        "rt": 2 * e_rt,
        "tt": -p + 2 * e_tt,
        "pp": -p + 2 * e_pp,
    }


@cache
def _compiled(n: int, which: str, fields: tuple[str, ...]):
    exprs = mode(n, which)
    return sp.lambdify((r, t, s), [exprs[f] for f in fields], modules="mpmath")


def evaluate_all(n: int, which: str, rr, tt, radius: float, fields: tuple[str, ...] = FIELDS,
                 dps: int = 30) -> dict[str, np.ndarray]:
    """Reference ``fields`` of ``psi = (r/radius)**k G_n`` at the points ``(rr[i], tt[i])``.

    By linearity the fields of ``(r/a)**k G_n`` are ``a**-k`` times those of ``r**k G_n``.
    """
    k = radial_power(n, which)
    fun = _compiled(n, which, tuple(fields))
    out = np.empty((len(fields), len(rr)))
    with mpmath.workdps(dps):
        scale = mpmath.mpf(radius) ** (-k)
        for i, (ri, ti) in enumerate(zip(rr, tt, strict=True)):
            th_ = mpmath.mpf(float(ti))
            vals = fun(mpmath.mpf(float(ri)), mpmath.cos(th_), mpmath.sin(th_))
            out[:, i] = [float(v * scale) for v in vals]
    return dict(zip(fields, out, strict=True))


def evaluate(n: int, which: str, field: str, rr, tt, radius: float, dps: int = 30) -> np.ndarray:
    """One reference field (see :func:`evaluate_all`)."""
    return evaluate_all(n, which, rr, tt, radius, (field,), dps)[field]
