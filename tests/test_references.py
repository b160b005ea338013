"""Published reference limits (compare.references) against the MoR solver.

These tests check the reference formulas and, at the same time, validate the solver's
physics: each reference is compared with ``mor.solve`` only inside its stated range, with
a tolerance derived from what the reference neglects.
"""

from __future__ import annotations

import functools
import inspect
import math
from itertools import pairwise

import numpy as np
import pytest
from scipy import integrate, special

from compare.references import (
    FAXEN_C1,
    FAXEN_C3,
    LUBRICATION_K0,
    REFERENCES,
    WallFactors,
    basset_slip_drag,
    bohlin_K,
    bungay_brenner,
    faxen_small_alpha,
    haberman_sayre_K,
    lubrication_leading,
    murata_velocity,
    validity,
)
from harmonic.exceptions import ParameterError
from mor import solve

TOL = 1e-10  # solver tolerance: far below every reference's own error


@functools.cache
def sol(alpha: float, force: float = 0.0):
    return solve(alpha, force=force, tol=TOL)


def rel(a: float, b: float) -> float:
    return a / b - 1.0


# =========================================================================== (a) small alpha
@pytest.mark.parametrize("alpha", [1e-4, 1e-3])
def test_faxen_linear_coefficient(alpha):
    # K = 1/(1 - x), x = c1 a - c3 a^3: (K - 1)/a = c1 + c1^2 a + (c1^3 - c3) a^2 + O(a^3).
    # After removing the O(a) and O(a^2) corrections the remainder is the O(a^3) term
    # (~ 11 a^3 <= 1.1e-8) plus the rounding of the quoted c1 (half a unit: 5e-8).
    K = sol(alpha).K
    c1, c3 = FAXEN_C1, FAXEN_C3
    series = c1 + c1**2 * alpha + (c1**3 - c3) * alpha**2
    assert abs((K - 1.0) / alpha - series) < 1e-7
    # the same coefficient read off 1/K directly: only the rounding of c1 remains
    c1_fit = (1.0 - 1.0 / K + c3 * alpha**3) / alpha
    assert abs(c1_fit - c1) < 5e-8


@pytest.mark.parametrize("alpha", [0.01, 0.02, 0.05])
def test_faxen_inverse_K(alpha):
    # 1/K = 1 - c1 a + c3 a^3 + c5 a^5 + ...; the neglected c5 a^5 has |c5| ~ 0.95
    # (Bohlin's -0.94813, and the solver's fit), bounded here by 2 a^5; plus the
    # rounding of c1 (5e-8 a).  At a = 0.01 that is ~1e-9, far inside the brief's 1e-7.
    inv_K = 1.0 / sol(alpha).K
    ref = 1.0 / faxen_small_alpha(alpha).K
    assert abs(ref / inv_K - 1.0) < 2 * alpha**5 + 5e-8 * alpha + 1e-12


def test_faxen_velocity_limit():
    # V -> 1 - 2 a^2/3; the wall first changes the free velocity at O(a^5) (next test):
    # V - (1 - 2a^2/3) = v5 a^5 + O(a^7), v5 = 0.159, so 0.2 a^5 bounds it for a <= 0.2.
    for alpha in (1e-3, 0.01, 0.05, 0.1, 0.2):
        assert abs(sol(alpha).V - faxen_small_alpha(alpha).V) < 0.2 * alpha**5 + 1e-14


def _wall_kernels(k):
    """a'(k) of the K1 and K0 inputs (docs/wall_operator.md), overflow-free."""
    i0, i1 = special.ive(0, k), special.ive(1, k)
    k0, k1 = special.kve(0, k), special.kve(1, k)  # ive * kve = I * K
    inv_delta = np.exp(-2 * k) / (2 * i0 * i1 - k * (i0**2 - i1**2))
    a_k1 = (2 * i1 * k0 - k * (i1 * k1 + i0 * k0)) * inv_delta
    a_k0 = (-1 + 2 * (i0 * k0 + i1 * k1) - 4 * i1 * k0 / k) * inv_delta
    return a_k1, a_k0


def test_free_velocity_alpha5_coefficient():
    # Independent of the solver's moment tables.  A force-free sphere in Poiseuille flow,
    # psi = (1 - V) r^2 G2 - (2/5) r^4 G2 + (2/5) r^4 G4 in its frame, has no Stokeslet
    # (V = 1 - 2a^2/3) and, from no-slip mode by mode, the disturbance
    #   -(4/15) a^5 r^-1 G2 - (7/5) a^5 r^-1 G4 + O(a^7)
    #   = -(1/2) a^5 r^-1 G2 - (7/24) a^5 d_z^2(rho^2/r)   [r^-1 G4 = (5/24) d_z^2(rho^2/r) + r^-1 G2 / 6].
    # Fourier forms: r^-1 G2 = (1/pi) int k rho K1(k rho) cos kz dk,
    # d_z^2(rho^2/r) = -(2/pi) int k^2 rho^2 K0(k rho) cos kz dk; the wall correction of
    # each k-mode is a'(k) rho I1(k rho) + b(k)(...), whose axial velocity at the centre is
    # k a'(k) (the b part vanishes there).  The free sphere picks up that velocity:
    #   V = 1 - 2a^2/3 + v5 a^5,  v5 = [-(1/2) J1 + (7/12) J0] / pi,
    #   J1 = int k^2 a'_K1 dk,  J0 = int k^3 a'_K0 dk.
    J1 = integrate.quad(lambda k: k**2 * _wall_kernels(k)[0], 0.0, 60.0, limit=200)[0]
    J0 = integrate.quad(lambda k: k**3 * _wall_kernels(k)[1], 0.0, 60.0, limit=200)[0]
    v5 = (-0.5 * J1 + 7.0 / 12.0 * J0) / math.pi
    assert v5 == pytest.approx(0.159256, abs=1e-6)
    # the solver: (V - 1 + 2a^2/3)/a^5 = v5 + v7 a^2 (v7 ~ 0.4; 1.6e-4 at a = 0.02)
    alpha = 0.02
    measured = (sol(alpha).V - 1.0 + 2.0 * alpha**2 / 3.0) / alpha**5
    assert measured == pytest.approx(v5, abs=1e-3)
    assert (sol(0.01).V - 1.0 + 2.0 * 0.01**2 / 3.0) / 0.01**5 == pytest.approx(v5, abs=1e-4)


def test_faxen_coefficients_from_the_wall_kernels():
    """FAXEN_C1 and FAXEN_C3 from the wall kernels alone (the source of the tabulated constants,
    docs/references.md), independent of the solver and its moment table.  The translating
    sphere, psi = U [(3a/4) rho^2/r - (a^3/2) r^-1 G2]: its wall correction at the centre and
    Faxen's a^2/6 Laplacian there give 1/K = 1 + [w_z(0) + (a^2/6) lap w_z(0)]/U with
    w_z(0) = U [(3a/2pi) int k a'_K0 dk - (a^3/2pi) int k^2 a'_K1 dk] and
    lap w_z(0) = U (3a/pi) int k^2 b_K0 dk, b_K0 = -a'_K1, so
    c1 = -(3/2pi) int k a'_K0 dk and c3 = -(1/pi) int k^2 a'_K1 dk."""
    J1 = integrate.quad(lambda k: k**2 * _wall_kernels(k)[0], 0.0, 60.0, limit=200)[0]
    J0 = integrate.quad(lambda k: k * _wall_kernels(k)[1], 0.0, 60.0, limit=200)[0]
    assert -1.5 * J0 / math.pi == pytest.approx(FAXEN_C1, abs=5e-8)    # 2.10444309...
    assert -J1 / math.pi == pytest.approx(FAXEN_C3, abs=5e-8)          # 2.08669458...


@pytest.mark.parametrize("alpha", [0.05, 0.3, 0.5, 0.7, 0.9])
def test_first_reflection_is_murata(alpha):
    # Row 0 of s.contributions is the j = 1 reflection: the sphere alone in the unbounded
    # background, before any wall reflection.  For the translation problem that is
    # Stokes' drag 6 pi alpha, so K_1 = 1.  For the held sphere in the quadratic flow
    # u = (1 - rho^2) e_z, Faxen's first law F = 6 pi alpha [u(0) + alpha^2 lap u(0)/6]
    # is exact (u is a Stokes flow; higher derivatives vanish), with u(0) = 1 and
    # lap u = -4, so D_1 = 1 - 2 alpha^2/3 and V_1 = D_1/K_1 = 1 - 2 alpha^2/3 exactly,
    # at every alpha (this is Murata's unbounded solution).  Rounding only: 1e-13.
    D1, K1 = sol(alpha).contributions[0]
    assert abs(K1 - 1.0) < 1e-13
    assert abs(D1 / K1 - (1.0 - 2.0 * alpha**2 / 3.0)) < 1e-13
    for f in (-50.0, 0.0, 10.0):
        v1 = D1 / K1 + 2 * alpha**2 * f / (9 * K1)  # (2.46) with the j = 1 factors
        assert abs(v1 - murata_velocity(alpha, f)) < 1e-12


def test_murata_velocity_against_the_unbounded_framework():
    """The Faxen velocity under a body force against the Lamb solution of Chapter 3: the force
    on the sphere moving at V in unbounded Poiseuille flow (tube units: alpha times the
    particle-unit force), balanced against the body force (4/3) pi alpha^3 f."""
    from harmonic import unbounded as ub

    for alpha in (0.01, 0.2, 0.6):
        F = [alpha * ub.solve(ub.poiseuille(1 / alpha), darcy=0.0, slip=math.inf, velocity=[0, 0, v],
                              rotation=[0, 0, 0]).force[2] for v in (0.0, 1.0)]
        for f in (-107.7, 0.0, 3.0, 100.0):
            V = (F[0] + 4 / 3 * math.pi * alpha**3 * f) / (F[0] - F[1])   # F(V) = F0 + V (F1 - F0) = -body
            assert murata_velocity(alpha, f) == pytest.approx(V, rel=1e-12, abs=1e-12)


def test_murata_velocity_is_the_small_alpha_limit_with_force():
    # The tube solution differs by the wall factor of the body-force part:
    # V - V_murata = [D/K - (1 - 2a^2/3)] + (2 a^2 f / 9)(1/K - 1), the first bracket
    # O(a^5) and 1/K - 1 = -c1 a + O(a^2).
    alpha, f = 1e-3, 10.0
    diff = sol(alpha, f).V - murata_velocity(alpha, f)
    scale = 2 * alpha**2 * f / 9
    assert abs(diff / scale + FAXEN_C1 * alpha) < 10 * alpha**2


def test_stokes_law_limit():
    # K -> 1 (Stokes' law) as alpha -> 0, linearly with Faxen's slope.
    K = sol(1e-6).K
    assert abs(K - 1.0 - FAXEN_C1 * 1e-6) < 1e-11


# =========================================================================== (b) HS, Bohlin
# Tolerances.  At small alpha both fits differ from the exact series only through their
# rounded leading coefficients (verified below): Haberman-Sayre's 2.1050 vs 2.1044431
# gives a relative error ~ 5.6e-4 alpha K (<= 1.9e-4 at alpha = 0.2); Bohlin's 2.10443 and
# 2.08877 give -(1.3e-5 alpha + 2.08e-3 alpha^3) K (<= 3.5e-5 at 0.2).  Between 0.2 and
# 0.4 the fitted/truncated alpha^5... terms take over and the errors grow roughly like
# alpha^7 to 2.7e-3 (HS) and 8.3e-4 (Bohlin) at alpha = 0.4: hence 3e-3 and 1e-3 there.
HS_TOL = {0.05: 2e-4, 0.1: 2e-4, 0.2: 2e-4, 0.3: 3e-3, 0.4: 3e-3}
BOHLIN_TOL = {0.05: 5e-5, 0.1: 5e-5, 0.2: 5e-5, 0.3: 1e-3, 0.4: 1e-3, 0.5: 5e-3}


@pytest.mark.parametrize("alpha", sorted(HS_TOL))
def test_haberman_sayre_within_validity(alpha):
    assert abs(rel(haberman_sayre_K(alpha), sol(alpha).K)) < HS_TOL[alpha]


@pytest.mark.parametrize("alpha", sorted(BOHLIN_TOL))
def test_bohlin_within_validity(alpha):
    assert abs(rel(bohlin_K(alpha), sol(alpha).K)) < BOHLIN_TOL[alpha]


@pytest.mark.parametrize("alpha", [0.01, 0.05, 0.1])
def test_small_alpha_errors_are_the_rounded_coefficients(alpha):
    # rel. error of K ~ -K * (1/K_ref - 1/K): the coefficient differences of 1/K
    K = sol(alpha).K
    hs_model = (2.1050 - FAXEN_C1) * alpha * K
    bo_model = -((FAXEN_C1 - 2.10443) * alpha + (2.08877 - FAXEN_C3) * alpha**3) * K
    assert rel(haberman_sayre_K(alpha), K) == pytest.approx(hs_model, rel=0.05)
    assert rel(bohlin_K(alpha), K) == pytest.approx(bo_model, rel=0.05)


def test_haberman_sayre_and_bohlin_fail_above_validity():
    # Documents the growth: HS is low by > 1 % from alpha = 0.5 and its error grows
    # monotonically (-1.3 % at 0.5, -4.5 % at 0.6, -13 % at 0.7, -34 % at 0.8, -74 % at 0.9);
    # Bohlin's error is 0.4 % at 0.5, changes sign near 0.61, is +48 % at 0.7, and its
    # series for 1/K vanishes at 0.7347 (negative K beyond).
    alphas = [0.4, 0.5, 0.6, 0.7, 0.8, 0.9]
    hs = [rel(haberman_sayre_K(a), sol(a).K) for a in alphas]
    assert all(e < 0 for e in hs)
    assert all(abs(b) > abs(a) for a, b in pairwise(hs))
    assert abs(hs[1]) > 0.01 and abs(hs[2]) > 0.04 and abs(hs[4]) > 0.3
    assert abs(rel(bohlin_K(0.5), sol(0.5).K)) > 3e-3
    assert rel(bohlin_K(0.7), sol(0.7).K) > 0.3
    assert bohlin_K(0.75) < 0


# =========================================================================== (c) Bungay-Brenner
BB_ALPHAS = [0.6, 0.8, 0.9, 0.95, 0.99]


def test_bungay_brenner_at_0p6():
    # the literature: ~0.2 % from exact at 0.6 (measured 0.16 % in K, 0.14 % in D)
    bb, s = bungay_brenner(0.6), sol(0.6)
    assert abs(rel(bb.K, s.K)) < 5e-3
    assert abs(rel(bb.D, s.D)) < 5e-3
    assert abs(rel(bb.V, s.V)) < 5e-3


def test_bungay_brenner_tends_to_exact():
    # K: 1.6e-3, 1.0e-3, 3.2e-4, 7.8e-5, 2.0e-6; D: 1.4e-3, 1.2e-3, 3.6e-4, 8.2e-5, 1.8e-6
    # (not monotone between 0.6 and 0.7, where the D error peaks at 1.65e-3)
    for q in ("K", "D", "V"):
        errs = [abs(rel(getattr(bungay_brenner(a), q), getattr(sol(a), q))) for a in BB_ALPHAS]
        assert all(b < a for a, b in pairwise(errs)), (q, errs)
    assert abs(rel(bungay_brenner(0.99).K, sol(0.99).K)) < 1e-5


def test_bungay_brenner_uniform():
    # Finding: the polynomial terms make the composite uniformly accurate, <= 0.17 % for
    # every alpha (max 0.167 % near 0.68), though built for alpha -> 1.
    for a in np.arange(0.05, 0.96, 0.05):
        bb, s = bungay_brenner(float(a)), sol(float(a))
        assert abs(rel(bb.K, s.K)) < 2e-3 and abs(rel(bb.D, s.D)) < 2e-3


# =========================================================================== (d) lubrication
def test_lubrication_leading_coefficient_from_composite():
    # the composite's leading term (9/4) pi^2 sqrt2 eps^-5/2 over 6 pi is 3 sqrt2 pi / 8
    assert LUBRICATION_K0 == pytest.approx(9 / 4 * math.pi**2 * math.sqrt(2) / (6 * math.pi), rel=1e-15)
    assert LUBRICATION_K0 == pytest.approx(1.666081, abs=5e-7)
    eps = 1e-6
    bb, lub = bungay_brenner(1 - eps), lubrication_leading(1 - eps)
    assert rel(bb.K, lub.K) == pytest.approx(-73 / 60 * eps, rel=1e-3)
    assert rel(bb.D, lub.D) == pytest.approx(7 / 60 * eps, rel=1e-3)
    assert lub.V == 0.5 and lub.D == lub.K / 2


def test_lubrication_leading_term():
    # K eps^(5/2) -> 3 sqrt2 pi/8: -0.33, -0.20, -0.11, -0.058, -0.012 on BB_ALPHAS
    errs = [abs(rel(lubrication_leading(a).K, sol(a).K)) for a in BB_ALPHAS]
    assert all(b < a for a, b in pairwise(errs)), errs
    for a in (0.9, 0.95, 0.99):
        eps = 1 - a
        s = sol(a)
        x = s.K * eps**2.5 / LUBRICATION_K0 - 1.0
        # first correction -(73/60) eps; next ~ (77293/50400) eps^2 < 2 eps^2
        assert abs(x / eps + 73 / 60) < 2 * eps
        # V = 1/2 [1 + (4/3) eps + O(eps^2, eps^(5/2))]; D/K - 1/2 -> 0
        assert abs((s.V - 0.5) / eps - 2 / 3) < eps
    assert abs(rel(lubrication_leading(0.99).D, sol(0.99).D)) < 2e-3


# =========================================================================== (e) seed Fig 2.9
SEED_FIG_2_9 = [(-107.7, 0.0), (-39.3, 0.493), (31.0, 1.0), (100.3, 1.5)]


@pytest.mark.parametrize("f, v_seed", SEED_FIG_2_9)
def test_seed_fig_2_9(f, v_seed):
    # The seed's MoR keeps n <= 6 and carries ~0.1-0.3 % error on K and D (A.4): allow
    # 0.3 % of each part of V = V_hat + V_tilde, plus the rounding of the printed f
    # (+-0.05, times dV/df = 2 alpha^2/(9K)) and of the printed V (3 decimals).
    alpha = 0.6
    s = sol(alpha, f)
    tol = 3e-3 * (abs(s.V_hat) + abs(s.V_tilde)) + 0.05 * 2 * alpha**2 / (9 * s.K) + 5e-4
    assert abs(s.V - v_seed) < tol


# =========================================================================== (f) Basset
def test_basset_limits():
    assert basset_slip_drag(1.0, math.inf) == 1.0  # no slip: Stokes' law
    assert basset_slip_drag(0.3, 1e15) == pytest.approx(1.0, abs=1e-14)
    assert basset_slip_drag(0.3, 0.0) == pytest.approx(2 / 3, abs=1e-15)  # perfect slip
    assert basset_slip_drag(0.3, 1e-15) == pytest.approx(2 / 3, abs=1e-14)
    assert basset_slip_drag(1.0, 1.0) == pytest.approx(0.75, abs=1e-15)
    # depends on gamma_tilde * a only, increasing from 2/3 to 1
    assert basset_slip_drag(2.0, 3.0) == pytest.approx(basset_slip_drag(6.0, 1.0), abs=1e-15)
    g = np.logspace(-6, 6, 49)
    d = basset_slip_drag(1.0, g)
    assert isinstance(d, np.ndarray) and np.all(np.diff(d) > 0)
    assert np.all((d > 2 / 3) & (d < 1))
    # the printed form (1 + 2/x)/(1 + 3/x)
    x = 0.37
    assert basset_slip_drag(1.0, x) == pytest.approx((1 + 2 / x) / (1 + 3 / x), rel=1e-15)


# =========================================================================== API and inputs
ALPHA_FUNCS = [bungay_brenner, lubrication_leading, haberman_sayre_K, bohlin_K, faxen_small_alpha,
               murata_velocity]


@pytest.mark.parametrize("func", ALPHA_FUNCS)
@pytest.mark.parametrize("bad", [0.0, 1.0, -0.5, 1.5, math.nan, math.inf, "abc", None, [0.5, 1.2]])
def test_alpha_validation(func, bad):
    with pytest.raises(ParameterError, match=r"alpha.*\(0, 1\)") as info:
        func(bad)
    assert isinstance(info.value, ValueError)


def test_other_validation():
    with pytest.raises(ParameterError, match="force"):
        murata_velocity(0.5, math.nan)
    for a in (0.0, -1.0, math.nan, math.inf, "x"):
        with pytest.raises(ParameterError, match=r"\ba\b"):
            basset_slip_drag(a, 1.0)
    for g in (-1.0, math.nan):
        with pytest.raises(ParameterError, match="gamma_tilde"):
            basset_slip_drag(1.0, g)
    with pytest.raises(ParameterError, match="name"):
        validity("no_such_reference", 0.5)
    with pytest.raises(ParameterError, match="alpha"):
        validity("bohlin_K", 1.0)


def test_scalar_and_array_outputs():
    r = bungay_brenner(0.5)
    assert isinstance(r, WallFactors) and all(isinstance(v, float) for v in r)
    a = np.array([0.1, 0.5, 0.9])
    r = bungay_brenner(a)
    assert all(isinstance(v, np.ndarray) and v.shape == (3,) for v in r)
    assert r.K[1] == bungay_brenner(0.5).K
    assert isinstance(haberman_sayre_K(0.2), float)
    assert np.allclose(murata_velocity(0.3, np.array([0.0, 9.0])), [1 - 0.06, 1 - 0.06 + 0.18])


def test_registry():
    for name, ref in REFERENCES.items():
        func, valid_text, source = ref[:3]
        assert func.__name__ == name and valid_text and source
        assert tuple(inspect.signature(func).parameters) == ref.arguments
        doc = inspect.getdoc(func)
        assert "Source" in doc and "Validity" in doc and "Returns" in doc
    assert validity("haberman_sayre_K", 0.4) and not validity("haberman_sayre_K", 0.41)
    assert validity("lubrication_leading", 0.97) and not validity("lubrication_leading", 0.9)
    assert validity("bungay_brenner", 0.01) and validity("bungay_brenner", 0.999)
    assert not validity("basset_slip_drag", 0.01)


# stated accuracy of each tube reference inside its registry range, relative in K
# (and D, V where returned; V absolute for murata_velocity at f = 0)
STATED = {
    "bungay_brenner": {"K": 2e-3, "D": 2e-3, "V": 2e-3},
    "lubrication_leading": {"K": 0.065, "D": 0.01, "V": 0.07},
    "haberman_sayre_K": {"K": 3e-3},
    "bohlin_K": {"K": 5e-3},
    "faxen_small_alpha": {"K": 1e-3, "D": 1e-3, "V": 1e-4},
}


@pytest.mark.parametrize("name", sorted(STATED) + ["murata_velocity"])
def test_registry_ranges_are_truthful(name):
    ref = REFERENCES[name]
    lo, hi = max(ref.alpha_min, 0.02), min(ref.alpha_max, 0.99)
    for a in np.linspace(lo, hi, 6):
        a = float(a)
        assert validity(name, a)
        s = sol(a)
        if name == "murata_velocity":
            assert abs(murata_velocity(a) - s.V) < 6e-5
            continue
        out = ref.function(a)
        if not isinstance(out, WallFactors):
            out = WallFactors(out, math.nan, math.nan)
        for q, tol in STATED[name].items():
            assert abs(rel(getattr(out, q), getattr(s, q))) < tol, (name, a, q)


@pytest.mark.parametrize("alpha", [0.2, 0.45, 0.65, 0.75, 0.88, 0.92, 0.96, 0.985, 0.993])
def test_bungay_brenner_error_bound_holds(alpha):
    """The stated bound covers the composite's actual error (against the MoR) at radii between
    those it was fitted on."""
    from compare.references import bungay_brenner, bungay_brenner_error_bound

    s = solve(alpha, tol=1e-10)
    b = bungay_brenner(alpha)
    err = max(abs(s.K / b.K - 1), abs(s.D / b.D - 1), abs(s.V / b.V - 1))
    assert err <= bungay_brenner_error_bound(alpha)


def test_tube_stokes_eigenvalues_are_the_zeros_of_delta():
    """The decay exp(-Re(lambda) |z|) of a disturbance along the tube (docs/kernels.md): k = i lambda
    a zero of Delta(k) = 2 I0 I1 - k (I0^2 - I1^2), i.e. lambda (J0^2 + J1^2) = 2 J0 J1; the domain
    lengths of the discretised wall and of the finite-element routes use Re(lambda_1) = 4.46630."""
    import mpmath as mp

    from fsi.mesh import LAMBDA1

    def delta(k):
        return 2 * mp.besseli(0, k) * mp.besseli(1, k) - k * (mp.besseli(0, k) ** 2 - mp.besseli(1, k) ** 2)

    roots = [complex(mp.findroot(lambda lam: delta(1j * lam), mp.mpc(g))) for g in (4.5 + 1.5j, 7.7 + 1.7j)]
    assert abs(roots[0] - (4.46630 + 1.46747j)) < 1e-5 and abs(roots[1] - (7.69410 + 1.72697j)) < 1e-5
    assert LAMBDA1 == pytest.approx(roots[0].real, abs=5e-6)
