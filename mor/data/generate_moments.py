"""Regenerate the tube-wall moment table ``moments.npy`` (docs/wall_operator.md).

The no-slip correction of the tube wall ``rho = 1`` to the Fourier form of a singular
axisymmetric Stokes mode is a regular field built from three fixed kernels of the
wavenumber ``k`` (Bessel functions at argument ``k``)::

    Delta(k) = 2 I0 I1 - k (I0**2 - I1**2)
    a1(k)    = [2 I1 K0 - k (I0 K0 + I1 K1)] / Delta     # K1-type input, potential part
    b1(k)    = 1 / Delta                                 # K1-type input, rho^2 I0 part
    a0(k)    = [-1 + 2 (I0 K0 + I1 K1) - 4 I1 K0 / k] / Delta   # K0-type input
    b0(k)    = -a1(k)

Re-expanding the corrections about the sphere centre turns the wall into matrices whose
entries are the moments ``M_X(p) = int_0^inf k**p X(k) dk``.  This script tabulates the
normalised moments ``mu_X(p) = 2**(p+1) M_X(p) / p!`` (they grow like ``pi p``) for
``X in (a1, b1, a0)`` and ``p = 0 .. P-1`` with mpmath to ~34 significant digits, and
stores each as the unevaluated sum of two float64 numbers ``hi + lo`` (``hi`` the rounded
value, ``lo`` the rounded remainder): float64 alone is not enough near contact, where the
wall operator amplifies a relative change of 1e-16 in the moments to 1e-10 in K at
alpha = 0.99 and 4e-8 at 0.999 (the extended-precision wall of :mod:`mor.wall` uses both).

Quadrature: graded Gauss-Legendre panels (24 nodes) geometric towards ``k = 0`` (down to
1e-40, where the omitted piece is below 1e-36) and unit panels up to ``K_MAX`` (the
integrand ``k**p exp(-2k)`` peaks at ``k = p/2`` with width ``sqrt(p)/2``; at ``K_MAX``
the largest order has fallen by more than 1e-40).  The working precision grows as
``k -> 0`` to absorb the cancellation in ``Delta ~ k**3/8``.  A node's term ``k**p X(k)``
is skipped where it is below ``1e-46`` of the moment (the moments are bounded below by
``10 p! / 2**(p+1)``), which leaves every stored digit unchanged and makes the run about
ten times faster.  Moments that diverge at ``k -> 0`` (a1: p < 2, b1: p < 3, a0: p < 1)
are stored as NaN; the wall operator never uses them.

Run ``python -m mor.data.generate_moments`` from the project root (a few minutes; ``--check``
recomputes a few orders only and compares them with the shipped table); it overwrites
``moments.npy`` and ``moments.sha256`` (the checksum test reads the latter).
"""

from __future__ import annotations

import argparse
import hashlib
import math
import sys
import time
from pathlib import Path

import mpmath as mp
import numpy as np
from mpmath.calculus.quadrature import GaussLegendre

P = 1300  # moments p = 0 .. P-1: enough for 323 even (or odd) modes, degrees up to 649
K_MIN = mp.mpf("1e-40")
K_MAX = 1100
DIGITS = 34
SKIP = 46  # skip terms below 10**-SKIP of the moment (DIGITS + 12)
MIN_ORDER = (2, 3, 1)  # first convergent moment of a1, b1, a0

HERE = Path(__file__).resolve().parent


def kernels(k: mp.mpf) -> tuple[mp.mpf, mp.mpf, mp.mpf]:
    """a1, b1, a0 at wavenumber k (at the current mpmath precision)."""
    i0, i1 = mp.besseli(0, k), mp.besseli(1, k)
    k0, k1 = mp.besselk(0, k), mp.besselk(1, k)
    delta = 2 * i0 * i1 - k * (i0 * i0 - i1 * i1)
    a1 = (2 * i1 * k0 - k * (i0 * k0 + i1 * k1)) / delta
    b1 = 1 / delta
    a0 = (-1 + 2 * (i0 * k0 + i1 * k1) - 4 * i1 * k0 / k) / delta
    return a1, b1, a0


def panels(k_max: int = K_MAX) -> list[tuple[mp.mpf, mp.mpf]]:
    edges = []
    k = mp.mpf(1)
    while k > K_MIN:
        edges.append(k)
        k /= 2
    edges.append(K_MIN)
    out = [(edges[i + 1], edges[i]) for i in range(len(edges) - 1)][::-1]
    out += [(mp.mpf(j), mp.mpf(j + 1)) for j in range(1, k_max)]
    return out


def _log_floor(orders: int) -> np.ndarray:
    """Natural log of ``10**-SKIP`` times the lower bound ``10 p! / 2**(p+1)`` of the moments."""
    p = np.arange(orders, dtype=float)
    lg = np.array([math.lgamma(x + 1.0) for x in p])
    return math.log(10.0) + lg - (p + 1) * math.log(2.0) - SKIP * math.log(10.0)


def moments(orders: int = P, k_max: int = K_MAX, only: list[int] | None = None, progress: bool = True) -> list:
    """The normalised moments ``[[mu_X(p) for p] for X]`` as mpmath numbers (NaN where divergent)."""
    mp.mp.dps = DIGITS + 10
    gl = GaussLegendre(mp.mp)
    sums = [[mp.mpf(0)] * orders for _ in range(3)]
    floor = _log_floor(orders)
    wanted = np.zeros(orders, dtype=bool)
    wanted[only if only is not None else slice(None)] = True
    pr = np.arange(orders, dtype=float)
    t0 = time.time()
    plist = panels(k_max)
    for ip, (lo, hi) in enumerate(plist):
        extra = max(0, int(-3 * mp.log10(hi))) + 10
        with mp.workdps(DIGITS + extra):
            nodes = gl.calc_nodes(4, mp.mp.prec)  # 24 nodes on [-1, 1]
            half, mid = (hi - lo) / 2, (hi + lo) / 2
            for x, w in nodes:
                k = mid + half * x
                wk = w * half
                vals = [wk * v for v in kernels(k)]
                lk = float(mp.log(k))
                for i in range(3):
                    if vals[i] == 0:
                        continue
                    keep = wanted & (float(mp.log(abs(vals[i]))) + pr * lk >= floor)
                    keep[: MIN_ORDER[i]] = False
                    idx = np.nonzero(keep)[0]
                    if idx.size == 0:
                        continue
                    first, last = int(idx[0]), int(idx[-1])
                    term = vals[i] * k ** first
                    row = sums[i]
                    for p in range(first, last + 1):
                        if keep[p]:
                            row[p] += term
                        term *= k
        if progress and ip % 100 == 0:
            print(f"panel {ip}/{len(plist)}  {time.time() - t0:.0f} s", file=sys.stderr)
    mp.mp.dps = DIGITS + 10
    out = []
    for i in range(3):
        out.append([mp.nan if p < MIN_ORDER[i] else sums[i][p] * mp.mpf(2) ** (p + 1) / mp.factorial(p)
                    for p in range(orders)])
    return out


def split(values: list) -> np.ndarray:
    """``(2, 3, P)``: float64 ``hi`` and ``lo`` with ``hi + lo`` the mpmath value to ~32 digits."""
    n = len(values[0])
    out = np.full((2, 3, n), np.nan)
    for i, row in enumerate(values):
        for p, v in enumerate(row):
            if mp.isnan(v):
                continue
            hi = float(v)
            out[0, i, p] = hi
            out[1, i, p] = float(v - mp.mpf(hi))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="recompute a few orders and compare with the shipped table")
    args = ap.parse_args()
    if args.check:
        from mor import moments as shipped

        sample = [3, 10, 100, 647, P - 1]
        vals = split(moments(only=sample))
        hi, lo = shipped.table(), shipped.table_lo()
        for p in sample:
            err = np.abs((vals[0, :, p] - hi[:, p]) + (vals[1, :, p] - lo[:, p])) / np.abs(hi[:, p])
            print(f"p={p}: relative difference {np.nanmax(err):.1e}")
        return
    table = split(moments())
    out = HERE / "moments.npy"
    np.save(out, table)
    digest = hashlib.sha256(out.read_bytes()).hexdigest()
    (HERE / "moments.sha256").write_text(digest + "  moments.npy\n")
    print(digest)


if __name__ == "__main__":
    main()
