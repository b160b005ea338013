"""The seed's closed forms of Section 3.4 reproduced by the general unbounded solver.

Every solver quantity is read off the *fields* at sample points (Darcy pressure, fluid
traction, surface displacement), after checking that the field has the angular shape the seed
states; the closed forms are typed in from the seed and compared to <= 1e-12 (relative).

Where the seed and the solver disagree, the docstring of the test says what the seed prints,
what is right and how that was established.  The solver itself is verified independently in
tests/test_unbounded.py (every interface condition pointwise, the field equations, classical
limits) and by the symbolic derivation of the closure in tests/test_unbounded_seed.py.

Findings (seed = the thesis as transcribed):
  (3.90), (3.98)  Darcy pressure amplitude is -(5/2) M^s sin 2th cos ph, not -5 M^s ((3.98) also
                  lacks the angular factor).
  (3.93)          T^s numerator is (3 + alpha0^5 (2 - 80 kappa0)) gamma_t, not (2 - 48 kappa0).
  (3.114)-(3.116) the shear parts carry 5 beta / R0^2, not 5 beta / (2 R0^2); the degree-3 shear
                  traction enters (3.115) with a minus sign.
  (3.117)         M^p = (4 r^7 + 3 alpha0^7)(10 + gamma_t) / (r^4 den), not 7 (8 r^7 + 75 alpha0^7) ... / (20 ...).
  (3.120)         Q_hat = gamma_t (1 + 6 kappa0)/(2 + gamma_t) ((3.111) at alpha0 = 0),
                  not gamma_t (1 + 6 kappa0)/(2 + gamma_t + 4 kappa0 gamma_t).
  (3.125)         has the opposite overall sign; the right form equals (3.126).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from harmonic import unbounded as ub

RNG = np.random.default_rng(2024)
# kappa0, gamma, nu: moderate, small-kappa, large-kappa, perfect-ish slip, no slip
MATERIALS = [(1e-2, 1.0, 0.25), (1e-4, 30.0, 0.4), (0.08, 0.4, 0.1), (3e-3, 0.02, 0.0), (5e-3, math.inf, 0.5)]
CORES = [0.0, 0.3, 0.6, 0.8]
TOL = 1e-12


def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def angles(n=12):
    th = RNG.uniform(0.15, math.pi - 0.15, n)
    ph = RNG.uniform(0.0, 2 * math.pi, n)
    return th, ph


def cart(r, th, ph):
    return r * np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1)


def tractions(s, th, ph):
    """Fluid traction on r = 1: (tau_r, tau_theta, tau_phi)."""
    X = cart(1.0, th, ph)
    er = X
    et = np.stack([np.cos(th) * np.cos(ph), np.cos(th) * np.sin(ph), -np.sin(th)], -1)
    ep = np.stack([-np.sin(ph), np.cos(ph), 0 * th], -1)
    t = np.einsum("nij,nj->ni", s.fluid_stress(X), er)
    return (t * er).sum(1), (t * et).sum(1), (t * ep).sum(1)


def amplitude(values, shape, scale=None):
    """Coefficient of ``values = a * shape``; asserts the shape (no other angular content) to 1e-12
    of ``scale`` (default: the values themselves; pass the field's scale when ``a`` may vanish)."""
    a = float(np.dot(values, shape) / np.dot(shape, shape))
    scale = np.abs(values).max() if scale is None else scale
    assert np.abs(values - a * shape).max() <= 1e-12 * max(scale, 1e-300)
    return a


def fit(values, columns):
    """Least-squares coefficients of ``values`` on the columns; asserts an exact fit."""
    A = np.stack(columns, 1)
    c, *_ = np.linalg.lstsq(A, values, rcond=None)
    assert np.abs(A @ c - values).max() <= 1e-12 * max(np.abs(values).max(), 1e-300)
    return c


def gt_of(k, g):
    return ub.CoatedSphere(1.0, 0.0, k, g).g


# ============================================================================ shear (3.85)-(3.106)
def shear_quantities(a0, k, g, nu):
    """L_1^s, L_0^s (3.89), M^s at r = 1, (1+a0)/2, a0 (3.90), T^s (3.91) from the fields."""
    s = ub.solve(ub.shear(), alpha0=a0, darcy=k, slip=g, poisson=nu)
    th, ph = angles()
    Y = np.sin(2 * th) * np.cos(ph)
    L1 = amplitude(s.surface_displacement(th, ph), 1.25 * Y)
    L0 = amplitude(s.surface_displacement(th, ph, "inner"), 1.25 * Y) if a0 > 0 else 0.0
    M = {}
    for r in (1.0, 0.5 * (1 + a0), a0):
        if r > 0:
            M[r] = amplitude(s.darcy_pressure(cart(r, th, ph)) - s.cell_pressure, -2.5 * Y)
    tr, tt, tp = tractions(s, th, ph)
    scale = np.abs(tr).max()                     # T^s vanishes at kappa0* (3.106)
    T = amplitude(tt, 2.5 * np.cos(2 * th) * np.cos(ph), scale)
    assert abs(amplitude(tp, -2.5 * np.cos(th) * np.sin(ph), scale) - T) < TOL * scale
    return s, L1, L0, M, T


def seed_den_s(a0, k, gt):
    return 3 * (5 + 48 * k + gt + 6 * k * gt) + 2 * a0**5 * (5 - 72 * k + gt - 24 * k * gt)


@pytest.mark.parametrize("a0", CORES)
@pytest.mark.parametrize("mat", MATERIALS, ids=str)
def test_shear_rotation_translation_388(a0, mat):
    """(3.88): Omega = -e_y/2 and V_tr = 0 for every coating (also gamma = 0, its limit)."""
    for g in (mat[1], 0.0):
        s = ub.solve(ub.shear(), alpha0=a0, darcy=mat[0], slip=g, poisson=mat[2])
        assert np.abs(s.rotation - [0, -0.5, 0]).max() < 1e-15
        assert np.abs(s.velocity).max() < 1e-15


@pytest.mark.parametrize("a0", CORES)
@pytest.mark.parametrize("mat", MATERIALS, ids=str)
def test_shear_darcy_pressure_and_traction_392_393(a0, mat):
    """M^s (3.92) as printed, with (3.90)'s prefactor corrected to 5/2; T^s (3.93) corrected.

    Seed (3.90) prints p_p = p_c^0 - 5 M^s sin 2th cos ph; the fields give -(5/2) M^s: in the
    rigid limit (kappa0 -> 0, gamma -> inf, M -> 1) the traction on a co-rotating sphere in the
    strain E (E_xz = 1/2) is 5 E.n (Batchelor), so -p_p = n.sigma.n = (5/2) sin 2th cos ph.  With
    5/2 the decomposition (3.100) and (3.95) hold (test below), so the prefactor, not M^s, is wrong.

    Seed (3.93) prints T^s = (3 + alpha0^5 (2 - 48 kappa0)) gamma_t / den; right is (2 - 80 kappa0):
    the symbolic derivation (test_unbounded_seed) gives it, and it is the form the seed's own
    (3.104) (thin limit 5 (1 - 16 kappa0)) and (3.106) (T^s = 0 at kappa0 = (3 + 2 a^5)/(80 a^5)) need.
    """
    k, g, nu = mat
    s, L1, L0, M, T = shear_quantities(a0, k, g, nu)
    gt = s.gamma_tilde
    if math.isinf(gt):
        den_g, num_M = 3 * (1 + 6 * k) + 2 * a0**5 * (1 - 24 * k), 3.0
        T_seed = (3 + a0**5 * (2 - 80 * k)) / den_g
    else:
        den_g, num_M = seed_den_s(a0, k, gt), 3 * (8 + gt)
        T_seed = (3 + a0**5 * (2 - 80 * k)) * gt / den_g
    for r, val in M.items():
        assert rel(val, (3 * r**5 + 2 * a0**5) / (3 * r**3) * num_M / den_g) < TOL
    assert rel(T, T_seed) < TOL
    if a0 > 0 and not math.isinf(gt):
        T_printed = (3 + a0**5 * (2 - 48 * k)) * gt / den_g
        assert rel(T, T_printed) > 1e-8          # the printed (3.93) is not what the physics gives


@pytest.mark.parametrize("mat", MATERIALS, ids=str)
def test_poroelastic_particle_shear_395_3100(mat):
    """alpha0 = 0: L_1^s (3.95), M_1^s (3.96), T^s (3.97), L_0^s = 0, and the decomposition (3.100)
    with M and T measured from the fields."""
    k, g, nu = mat
    s, L1, L0, M, T = shear_quantities(0.0, k, g, nu)
    gt = s.gamma_tilde
    if math.isinf(gt):
        L_seed = (4 + 11 * nu) / ((1 + 6 * k) * (7 + 5 * nu))
        M_seed, T_seed = 1 / (1 + 6 * k), 1 / (1 + 6 * k)
    else:
        den = 5 + 48 * k + gt + 6 * k * gt
        L_seed = (16 * (2 + nu) + gt * (4 + 11 * nu)) / (den * (7 + 5 * nu))
        M_seed, T_seed = (8 + gt) / den, gt / den
    assert rel(L1, L_seed) < TOL
    assert rel(M[1.0], M_seed) < TOL and rel(T, T_seed) < TOL
    assert rel(L1, 2 * (2 + nu) / (7 + 5 * nu) * M[1.0] + 9 * nu / (7 + 5 * nu) * T) < TOL
    assert rel(M[0.5], 0.25 * M[1.0]) < TOL                       # (3.98): p_p ~ r^2


@pytest.mark.parametrize("a0", [0.2, 0.5, 0.75, 0.9])
def test_critical_darcy_number_3106(a0):
    """(3.106): at kappa0* = (3 + 2 alpha0^5)/(80 alpha0^5) the shear traction vanishes and the whole
    solution (deformation of both surfaces, Darcy pressure) is independent of gamma."""
    k = (3 + 2 * a0**5) / (80 * a0**5)
    if seed_den_s(a0, k, 1e300) < 0:
        pytest.skip("kappa0* lies in the breakdown regime for this alpha0 (no slip branch)")
    ref = None
    for g in (0.05, 1.0, 40.0):
        s, L1, L0, M, T = shear_quantities(a0, k, g, 0.3)
        assert abs(T) < 1e-13
        vals = np.array([L1, L0, M[1.0], M[a0]])
        if ref is None:
            ref = vals
        assert np.abs(vals - ref).max() < 1e-12 * np.abs(ref).max()


def thin_limit(fn, ds=(2e-4, 4e-4, 6e-4, 8e-4, 1e-3, 1.2e-3), power=1):
    """Limit of delta^power * fn(alpha0 = 1 - delta) as delta -> 0 by a degree-5 polynomial fit.

    The expansion in delta has coefficients growing with kappa0 (the coating's Darcy number on
    its thickness is kappa0/delta^2); for kappa0 <= 0.08 and delta <= 1.2e-3 the fit remainder is
    measured at <= 3e-11 (halving the range changes the limit by less than that), the solves'
    rounding ~ eps/delta ~ 1e-12; the bound used is 1e-9.
    """
    ds = np.asarray(ds)
    vals = [d**power * fn(1 - d) for d in ds]
    return np.polyfit(ds, vals, 5)[-1]


@pytest.mark.parametrize("mat", MATERIALS[:4], ids=str)
def test_thin_coating_shear_3101_3105(mat):
    """(3.101) and its decomposition (3.105) with (3.103)-(3.104), by an asymptotic fit in
    delta = 1 - alpha0; M^s and T^s themselves are fitted at delta -> 0 as well (no 1/delta)."""
    k, g, nu = mat
    gt = gt_of(k, g)
    out = {}
    for key, idx in (("L1", 1), ("L0", 2)):
        out[key] = thin_limit(lambda a, idx=idx: shear_quantities(a, k, g, nu)[idx])
    M1 = thin_limit(lambda a: shear_quantities(a, k, g, nu)[3][1.0], power=0)
    T = thin_limit(lambda a: shear_quantities(a, k, g, nu)[4], power=0)
    D = 5 + gt - 6 * k * gt
    assert rel(M1, (8 + gt) / D) < 1e-9                          # (3.103)
    assert rel(T, gt * (1 - 16 * k) / D) < 1e-9                  # (3.104)
    L101 = (12 * k * gt * (1 + nu) - gt * (2 + nu) - 2 * (5 + nu)) / (((6 * k - 1) * gt - 5) * (1 + nu))
    L105 = (5 + nu) / (4 * (1 + nu)) * (8 + gt) / D + 0.75 * gt * (1 - 16 * k) / D
    for key in ("L1", "L0"):
        assert rel(out[key], L101) < 1e-9
        assert rel(out[key], L105) < 1e-9


# ============================================================================ Poiseuille (3.108)-(3.128)
def poiseuille_quantities(a0, k, g, nu, R0=2.5, beta=0.0):
    s = ub.solve(ub.poiseuille(R0, beta), alpha0=a0, darcy=k, slip=g, poisson=nu)
    th, ph = angles(16)
    c = np.cos(th)
    P3 = 5 * c**3 - 3 * c
    out = {"s": s}
    if beta == 0.0:
        # (3.113): u_r = eps R0^-2 (7/16) L^p (5c^3 - 3c) (+ a degree-1 part set by the pin (4.76))
        for key, which in (("L1", "outer"), ("L0", "inner")):
            if which == "inner" and a0 == 0:
                out[key] = 0.0
                continue
            c1, c3 = fit(s.surface_displacement(th, ph, which), [c, P3])
            out[key] = c3 * R0**2 * 16 / 7
        for r in (1.0, 0.5 * (1 + a0), a0):
            if r > 0:
                q1, q3 = fit(s.darcy_pressure(cart(r, th, ph)) - s.cell_pressure, [c, P3])
                out[("M", r)] = q3 * R0**2 / (-7 / 4)
                out[("p1", r)] = q1
        _, tt, tp = tractions(s, th, ph)
        t1, t3 = fit(tt, [np.sin(th), np.sin(th) * (5 * c**2 - 1)])
        out["T3"], out["t1"] = t3, t1
        assert np.abs(tp).max() < 1e-14
    return out


def den_p(a0, k, gt):
    return 4 * (7 + gt) + 57 * k * (10 + gt) + 3 * a0**7 * (7 + gt - 10 * k * (19 + 4 * gt))


@pytest.mark.parametrize("a0", CORES)
@pytest.mark.parametrize("mat", MATERIALS, ids=str)
def test_poiseuille_velocity_rotation_3111_3112(a0, mat):
    """(3.111) V and (3.112) Omega, off axis (beta = 0.7, R0 = 3.1)."""
    k, g, nu = mat
    R0, beta = 3.1, 0.7
    s = ub.solve(ub.poiseuille(R0, beta), alpha0=a0, darcy=k, slip=g, poisson=nu)
    gt = s.gamma_tilde
    if math.isinf(gt):
        Q = (2 + a0**3 * (1 - 12 * k) + 12 * k) / (2 + a0**3 * (1 - 12 * k))
    else:
        Q = (2 + a0**3 * (1 - 12 * k) + 12 * k) * gt / (2 * (2 + gt) + a0**3 * (2 + (1 - 12 * k) * gt))
    assert rel(s.velocity[2], 1 - (beta**2 + 2 / 3 * Q) / R0**2) < TOL
    assert np.abs(s.velocity[:2]).max() < 1e-15
    assert np.abs(s.rotation - [0, beta / R0**2, 0]).max() < 1e-16


@pytest.mark.parametrize("mat", MATERIALS, ids=str)
def test_poroelastic_particle_velocity_3120(mat):
    """(3.120) as printed, Q_hat = gamma_t (1 + 6 kappa0)/(2 + gamma_t + 4 kappa0 gamma_t), contradicts the
    seed's own (3.111) at alpha0 = 0, gamma_t (1 + 6 kappa0)/(2 + gamma_t).  The solver (verified
    pointwise) gives the latter; so does the symbolic derivation of the degree-1 closure
    (test_unbounded_seed); docs/seed_errata.md records (3.111) as right in the tube limit too."""
    k, g, nu = mat
    R0 = 2.0
    s = ub.solve(ub.poiseuille(R0), alpha0=0.0, darcy=k, slip=g, poisson=nu)
    gt = s.gamma_tilde
    Q = (1 + 6 * k) if math.isinf(gt) else gt * (1 + 6 * k) / (2 + gt)
    assert rel(s.velocity[2], 1 - 2 / 3 * Q / R0**2) < TOL
    if not math.isinf(gt):
        Q_printed = gt * (1 + 6 * k) / (2 + gt + 4 * k * gt)
        assert rel(s.velocity[2], 1 - 2 / 3 * Q_printed / R0**2) > 1e-8


@pytest.mark.parametrize("a0", CORES)
@pytest.mark.parametrize("mat", MATERIALS, ids=str)
def test_poiseuille_pressure_traction_3114_3118(a0, mat):
    """(3.114)-(3.118), axisymmetric part (beta = 0).

    T^p (3.118) and the degree-1 terms of (3.114)-(3.115) are right as printed.  M^p (3.117) is
    printed as 7 (8 r^7 + 75 alpha0^7)(10 + gamma_t) / (20 r^4 den); right is
    (4 r^7 + 3 alpha0^7)(10 + gamma_t) / (r^4 den): the radial form must be r^3 + beta_3 r^-4 with
    beta_3 = 3 alpha0^7 / 4 (no flux through the cell, (3.53)), it reduces to the seed's own
    (3.122) at alpha0 = 0 (the printed one gives 7/10 of it) and to (3.127) at alpha0 -> 1.
    The degree-3 traction enters (3.115) with a minus sign: tau_th = -(7/(4 R0^2)) T^p sin th (5 cos^2 th - 1)
    (+ the degree-1 term); cross-checked for the rigid sphere by the independent axisymmetric
    Sampson route in test_rigid_traction_sign_3115.
    """
    k, g, nu = mat
    R0 = 2.5
    out = poiseuille_quantities(a0, k, g, nu, R0)
    gt = out["s"].gamma_tilde
    if math.isinf(gt):
        dp = 4 + 57 * k + 3 * a0**7 * (1 - 40 * k)
        Mp = lambda r: (4 * r**7 + 3 * a0**7) / (r**4 * dp)            # noqa: E731
        Tp = (4 + 3 * a0**7 * (1 - 70 * k)) / dp
        d1 = -(2 + a0**3) + 12 * a0**3 * k
        p1 = lambda r: (2 * r**3 + a0**3) / r**2 * 4 / d1 / R0**2     # noqa: E731
        t1 = -2 * (2 + a0**3) / d1 / R0**2
    else:
        dp = den_p(a0, k, gt)
        Mp = lambda r: (4 * r**7 + 3 * a0**7) * (10 + gt) / (r**4 * dp)   # noqa: E731
        Tp = (4 + 3 * a0**7 * (1 - 70 * k)) * gt / dp
        d1 = -2 * (2 + a0**3) - (2 + a0**3) * gt + 12 * a0**3 * k * gt
        p1 = lambda r: (2 * r**3 + a0**3) / r**2 * 4 * gt / d1 / R0**2    # noqa: E731
        t1 = -2 * (2 + a0**3) * gt / d1 / R0**2
    for r in (1.0, 0.5 * (1 + a0), a0):
        if r > 0:
            assert rel(out[("M", r)], Mp(r)) < TOL
            assert rel(out[("p1", r)], p1(r)) < TOL
            if not math.isinf(gt) and (a0 > 0 or r == 1.0):
                printed = 7 * (8 * r**7 + 75 * a0**7) * (10 + gt) / (20 * r**4 * dp)
                assert rel(out[("M", r)], printed) > 1e-8
    assert rel(out["T3"], -7 / (4 * R0**2) * Tp) < TOL
    assert rel(out["t1"], t1) < TOL


def test_rigid_traction_sign_3115():
    """Independent route for the sign of the degree-3 traction: the rigid no-slip sphere of
    harmonic.response (Sampson modes, tube-solver code) free in the on-axis Poiseuille flow."""
    from harmonic.modes import Modes, background_poiseuille
    from harmonic.response import RigidSphere

    R0 = 2.5
    n = np.array([2, 4])
    bg = background_poiseuille(n, 1.0 / R0)
    bg = Modes(n, bg.A, bg.B, bg.C * R0**2, bg.D * R0**2, 1.0)
    AB = np.einsum("nij,nj->ni", RigidSphere().matrix(n), np.stack([bg.C, bg.D], -1))
    # free particle: add the translation -V (r^2 G_2) with zero net force
    unit = RigidSphere().matrix(n)[0] @ np.array([1.0, 0.0])
    V = AB[0, 1] / unit[1]
    C = bg.C.copy()
    C[0] -= V
    AB = np.einsum("nij,nj->ni", RigidSphere().matrix(n), np.stack([C, bg.D], -1))
    fluid = Modes(n, AB[:, 0], AB[:, 1], C, bg.D, 1.0)
    th = np.linspace(0.2, 2.9, 11)
    tt = fluid.stress(np.ones_like(th), th)["rt"]
    _, t3 = fit(tt, [np.sin(th), np.sin(th) * (5 * np.cos(th) ** 2 - 1)])
    assert rel(t3, -7 / (4 * R0**2) * 1.0) < TOL                # T^p = 1 for the rigid sphere
    out = poiseuille_quantities(0.0, 0.0, math.inf, 0.3, R0)
    assert rel(out["T3"], t3) < TOL


def test_offaxis_shear_parts_3113_3116():
    """Off axis, the shear part of (3.113)-(3.116) is the shear solution times b = -2 beta/R0^2.
    (3.113) is right; (3.114)-(3.116) print 5 beta/(2 R0^2) where linearity with (3.90)-(3.91)
    (prefactors 5/2 and 5/2) gives 5 beta / R0^2 -- the fields agree with the latter."""
    a0, k, g, nu, R0, beta = 0.45, 0.01, 2.0, 0.3, 3.0, 0.6
    on = poiseuille_quantities(a0, k, g, nu, R0)["s"]
    off = poiseuille_quantities(a0, k, g, nu, R0, beta)["s"]
    s, L1, L0, M, T = shear_quantities(a0, k, g, nu)
    th, ph = angles()
    Y = np.sin(2 * th) * np.cos(ph)
    du = off.surface_displacement(th, ph) - on.surface_displacement(th, ph)
    assert rel(amplitude(du, Y), -2.5 * beta / R0**2 * L1) < TOL                  # (3.113)
    X = cart(0.5 * (1 + a0), th, ph)
    dp = off.darcy_pressure(X) - on.darcy_pressure(X)
    assert rel(amplitude(dp, Y), 5 * beta / R0**2 * M[0.5 * (1 + a0)]) < TOL       # (3.114), corrected
    _, t_off, p_off = tractions(off, th, ph)
    _, t_on, p_on = tractions(on, th, ph)
    assert rel(amplitude(t_off - t_on, np.cos(2 * th) * np.cos(ph)), -5 * beta / R0**2 * T) < TOL   # (3.115)
    assert rel(amplitude(p_off - p_on, np.cos(th) * np.sin(ph)), 5 * beta / R0**2 * T) < TOL       # (3.116)


@pytest.mark.parametrize("mat", MATERIALS, ids=str)
def test_poroelastic_particle_poiseuille_3121_3124(mat):
    """alpha0 = 0: L_1^p (3.121), M_1^p (3.122), T^p (3.123), decomposition (3.124) from the fields."""
    k, g, nu = mat
    out = poiseuille_quantities(0.0, k, g, nu)
    gt = out["s"].gamma_tilde
    if math.isinf(gt):
        den = 4 + 57 * k
        L = 4 * (5 + 23 * nu) / (den * (13 + 7 * nu))
        M, T = 4 / den, 4 / den
    else:
        den = 4 * (7 + gt) + 57 * k * (10 + gt)
        L = 4 * (30 * (3 + nu) + gt * (5 + 23 * nu)) / (den * (13 + 7 * nu))
        M, T = 4 * (10 + gt) / den, 4 * gt / den
    M_f, T_f = out[("M", 1.0)], -out["T3"] * 4 * 2.5**2 / 7
    assert rel(out["L1"], L) < TOL and rel(M_f, M) < TOL and rel(T_f, T) < TOL
    assert rel(out["L1"], 3 * (3 + nu) / (13 + 7 * nu) * M_f + 4 * (5 * nu - 1) / (13 + 7 * nu) * T_f) < TOL


@pytest.mark.parametrize("mat", MATERIALS[:4], ids=str)
def test_thin_coating_poiseuille_3125_3128(mat):
    """(3.126)-(3.128) by the asymptotic fit in delta = 1 - alpha0.  (3.125) as printed is the negative
    of (3.126) (numerator 24 k g (1+nu) - g (3+nu) - 2 (11+nu) over the positive (7 + g - 9 k g)(1+nu));
    the fields give (3.126), i.e. [2 (11+nu) + g (3+nu) - 24 k g (1+nu)] / ((7 + g - 9 k g)(1+nu) delta)."""
    k, g, nu = mat
    gt = gt_of(k, g)
    D = 7 + gt - 9 * k * gt
    Mt, Tt = (10 + gt) / D, gt * (1 - 30 * k) / D
    L126 = (11 + nu) / (5 * (1 + nu)) * Mt + 0.8 * Tt
    L125_printed = (24 * k * gt * (1 + nu) - gt * (3 + nu) - 2 * (11 + nu)) / (D * (1 + nu))
    for key in ("L1", "L0"):
        lim = thin_limit(lambda a, key=key: poiseuille_quantities(a, k, g, nu)[key])
        assert rel(lim, L126) < 1e-9
        assert rel(lim, -L125_printed) < 1e-9
    M1 = thin_limit(lambda a: poiseuille_quantities(a, k, g, nu)[("M", 1.0)], power=0)
    T = thin_limit(lambda a: -poiseuille_quantities(a, k, g, nu)["T3"] * 4 * 2.5**2 / 7, power=0)
    assert rel(M1, Mt) < 1e-9 and rel(T, Tt) < 1e-9                      # (3.127), (3.128)


# ============================================================================ Murata's limit
def test_murata_limits():
    """kappa0 -> 0, gamma -> inf, nu -> 1/2 at alpha0 = 0: L^s, L^p, Q, M, T -> 1 -- at the limit point
    itself and along a sequence approaching it (error shrinking like kappa0 + 1/gamma_t + (1/2 - nu))."""
    s, L1, _, M, T = shear_quantities(0.0, 0.0, math.inf, 0.5)
    assert rel(L1, 1.0) < TOL and rel(M[1.0], 1.0) < TOL and rel(T, 1.0) < TOL
    out = poiseuille_quantities(0.0, 0.0, math.inf, 0.5)
    assert rel(out["L1"], 1.0) < TOL and rel(out[("M", 1.0)], 1.0) < TOL
    assert rel(out["s"].velocity[2], 1 - 2 / 3 / 2.5**2) < TOL      # Q = 1
    prev = None
    for e in (1e-2, 1e-3, 1e-4, 1e-5):
        k, g, nu = e, 1 / e, 0.5 - e
        err = max(abs(shear_quantities(0.0, k, g, nu)[1] - 1), abs(poiseuille_quantities(0.0, k, g, nu)["L1"] - 1))
        assert err < 60 * e
        if prev is not None:
            assert err < prev
        prev = err
