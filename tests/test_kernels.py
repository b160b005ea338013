"""Float64 wall kernels against mpmath at 40 digits, across the small-k series switch."""

import mpmath as mp
import numpy as np
import pytest

from mor.kernels import bessel_g_scaled, kernels_scaled

KS = [1e-12, 1e-7, 1e-4, 3e-3, 0.05, 0.3, 0.7, 0.9999, 1.0, 1.0001, 2.5, 7.0, 30.0, 120.0]


def _ref(k):
    k = mp.mpf(k)
    i0, i1 = mp.besseli(0, k), mp.besseli(1, k)
    k0, k1 = mp.besselk(0, k), mp.besselk(1, k)
    d = 2 * i0 * i1 - k * (i0**2 - i1**2)
    e = mp.exp(2 * k)
    return (float((2 * i1 * k0 - k * (i0 * k0 + i1 * k1)) / d * e), float(e / d),
            float((-1 + 2 * (i0 * k0 + i1 * k1) - 4 * i1 * k0 / k) / d * e))


@pytest.mark.parametrize("k", KS)
def test_kernels_match_mpmath(k):
    mp.mp.dps = 40
    got = kernels_scaled(np.array([k]))
    for g, r in zip(got, _ref(k)):
        assert abs(g[0] / r - 1) < 1e-13 * max(1.0, k / 10)


def test_small_k_asymptotics():
    # Delta ~ k^3/8 so b1 ~ 8/k^3; a1 ~ -4/k^2 (docs/wall_operator.md); the kernels come scaled by exp(2k)
    k = np.array([1e-6])
    a1, b1, _ = (v * np.exp(-2 * k) for v in kernels_scaled(k))
    assert abs(b1[0] * k[0] ** 3 / 8 - 1) < 1e-10
    assert abs(a1[0] * k[0] ** 2 / -4 - 1) < 1e-10


@pytest.mark.parametrize("x", [1e-9, 1e-3, 0.4, 0.999999, 1.0, 4.0, 60.0])
def test_g_scaled(x):
    mp.mp.dps = 40
    X = mp.mpf(x)
    ref = float(mp.exp(-X) * (mp.besseli(0, X) - 2 * mp.besseli(1, X) / X))
    assert abs(bessel_g_scaled(np.array([x]))[0] / ref - 1) < 1e-14
