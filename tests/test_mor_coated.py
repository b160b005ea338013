"""The coated cell in the tube by the method of reflections (Chapter 4, (4.57)-(4.76))."""

import math

import numpy as np
import pytest

from harmonic.coating import CoatedSphere
from harmonic.exceptions import ParameterError
from mor import solve

RNG = np.random.default_rng(3)
GEOM = {"alpha0": 0.4}


def q_seed(k, gt, a0):
    """(3.111)'s Q(kappa0, gamma_tilde, alpha0), particle units."""
    if math.isinf(gt):
        return (2 + a0**3 * (1 - 12 * k) + 12 * k) / (2 + a0**3 * (1 - 12 * k))
    return (2 + a0**3 * (1 - 12 * k) + 12 * k) * gt / (2 * (2 + gt) + a0**3 * (2 + (1 - 12 * k) * gt))


@pytest.mark.parametrize("darcy,slip", [(10**-2.5, 1.0), (10**-1.5, 0.01), (1e-4, 100.0), (1e-3, 0.0)])
def test_first_reflection_is_the_unbounded_velocity_3111(darcy, slip):
    """j = 1 is the unbounded framework: V_1 = D_1/K_1 = 1 - alpha1^2 (2/3) Q in tube units,
    (3.111) rescaled by (4.118) (kappa0 -> kappa0/alpha1^2, alpha0 -> alpha0/alpha1, R0 -> 1/alpha1)."""
    a1, a0 = 0.6, 0.4
    s = solve(a1, alpha0=a0, darcy=darcy, slip=slip, tol=1e-8)
    d1, k1 = s.contributions[0]
    k = darcy / a1**2
    gt = math.inf if slip == math.inf else (0.0 if slip == 0 else slip / math.sqrt(k))
    expect = 1 - a1**2 * (2 / 3) * q_seed(k, gt, a0 / a1)
    assert d1 / k1 == pytest.approx(expect, rel=1e-13, abs=1e-14)


def test_rigid_limit():
    """kappa0 -> 0 with gamma -> inf reproduces the rigid sphere's K, D to 1e-10."""
    r = solve(0.7, tol=1e-12)
    c = solve(0.7, alpha0=0.3, darcy=1e-14, slip=1e14, tol=1e-12)
    assert abs(c.K / r.K - 1) < 1e-10 and abs(c.D / r.D - 1) < 1e-10
    # exactly impermeable and no-slip: the same closure as the rigid response
    e = solve(0.7, alpha0=0.3, darcy=0.0, slip=math.inf, tol=1e-12)
    assert abs(e.K / r.K - 1) < 1e-13 and abs(e.D / r.D - 1) < 1e-13


def test_basset_slip_limit_unbounded_and_confined():
    """kappa0 -> 0 at fixed gamma_tilde: the first reflection is Basset's slip sphere,
    K_1 = (1 + 2/(gt a)) / (1 + 3/(gt a)); the confined K lies between slip and no-slip."""
    a, gta = 0.5, 3.0          # gamma_tilde * alpha (tube units)
    k = 1e-14
    slip = gta / a * math.sqrt(k)
    s = solve(a, darcy=k, slip=slip, tol=1e-10)
    assert s.contributions[0, 1] == pytest.approx((1 + 2 / gta) / (1 + 3 / gta), rel=1e-6)
    rigid = solve(a, tol=1e-10)
    free = solve(a, darcy=k, slip=0.0, tol=1e-10)
    assert free.K < s.K < rigid.K


def test_perfect_slip_is_finite_and_monotone_in_gamma():
    out = [solve(0.6, alpha0=0.4, darcy=10**-2.5, slip=g, tol=1e-10) for g in (0.0, 1e-2, 1.0, 1e2)]
    for s in out:
        assert all(math.isfinite(x) for x in (s.K, s.D, s.V, s.dP_extra))
    K = [s.K for s in out]
    D = [s.D for s in out]
    V = [s.V for s in out]
    # seed Fig 4.2: D and K increase with gamma, V decreases
    assert np.all(np.diff(K) > 0) and np.all(np.diff(D) > 0) and np.all(np.diff(V) < 0)
    # seed Fig 4.5a: dP+ > 0 for little slip, < 0 for much slip
    assert out[-1].dP_extra > 0 > out[1].dP_extra


@pytest.mark.parametrize("alpha0", [0.0, 0.3])
def test_interface_conditions_pointwise(alpha0):
    """(4.41)-(4.44) at random points: flux, normal stress, Beavers-Joseph slip, no flux at the core."""
    a = 0.6
    s = solve(a, alpha0=alpha0, darcy=1e-3, slip=2.0, tol=1e-12)
    cs = s.response
    m = s.modes_at()
    th = RNG.uniform(0.05, np.pi - 0.05, 15)
    ra = np.full_like(th, a)
    vr, vt = m.velocity(ra, th)
    st = m.stress(ra, th)
    pp = s.darcy_pressure(ra, th)
    qr, qt = s.darcy_flux(ra, th)
    scale = max(np.abs(st["rr"]).max(), 1.0)
    np.testing.assert_allclose(vr, qr, atol=1e-12 * scale)                          # (4.41)
    np.testing.assert_allclose(st["rr"], -pp, atol=1e-12 * scale)                   # (4.42)
    np.testing.assert_allclose(st["rt"], cs.gamma_tilde * (vt - qt), atol=1e-11 * scale)  # (4.43)
    if alpha0 > 0:
        qr0, _ = s.darcy_flux(np.full_like(th, alpha0), th)                         # (4.44)
        assert np.abs(qr0).max() < 1e-12 * np.abs(qr).max()


def test_darcy_pressure_is_harmonic():
    s = solve(0.6, alpha0=0.3, darcy=1e-2, slip=1.0)
    h = 1e-4   # truncation ~ h^2 l^4 p / 12 with degrees l up to ~50; rounding ~ 1e-16 p / h^2
    r0, t0 = 0.45, 1.1

    def p(dr, dt):
        return s.darcy_pressure(np.array([r0 + dr]), np.array([t0 + dt]))[0]

    prr = (p(h, 0) - 2 * p(0, 0) + p(-h, 0)) / h**2
    pr = (p(h, 0) - p(-h, 0)) / (2 * h)
    ptt = (p(0, h) - 2 * p(0, 0) + p(0, -h)) / h**2
    pt = (p(0, h) - p(0, -h)) / (2 * h)
    lap = prr + 2 * pr / r0 + (ptt + pt / math.tan(t0)) / r0**2
    assert abs(lap) < 1e-5 * abs(p(0, 0)) / r0**2


@pytest.mark.parametrize("alpha0,nu", [(0.3, 0.25), (0.0, 0.0), (0.3, 0.5)])
def test_coating_deformation_conditions(alpha0, nu):
    """(4.53)-(4.56) pointwise, the cell volume (4.52) and the axial pin (4.76)."""
    a = 0.6
    s = solve(a, alpha0=alpha0, darcy=10**-2.5, slip=1.0, poisson=nu, tol=1e-12)
    d = s.deformation
    th = RNG.uniform(0.05, np.pi - 0.05, 12)
    srr, srt = d.stress(np.full_like(th, a), th)
    fl = s.modes_at().stress(np.full_like(th, a), th)
    scale = np.abs(fl["rr"]).max()
    assert np.abs(srr).max() < 1e-12 * scale                           # (4.53)
    np.testing.assert_allclose(srt, fl["rt"], atol=1e-12 * scale)       # (4.54)
    x, w = np.polynomial.legendre.leggauss(64)
    if alpha0 > 0:
        r0 = np.full_like(th, alpha0)
        srr0, srt0 = d.stress(r0, th)
        pc = s.deformation.cell_pressure
        np.testing.assert_allclose(srr0 - s.darcy_pressure(r0, th), -pc, atol=1e-12 * scale)   # (4.55)
        assert np.abs(srt0).max() < 1e-12 * scale                       # (4.56)
        ur0 = s.surface_displacement(np.arccos(x), which="inner")
        assert abs((ur0 * w).sum()) < 1e-13 * np.abs(ur0).max()          # (4.52)
    # (4.76): int_coating u_z dV = 0
    rr = alpha0 + (a - alpha0) * (x + 1) / 2
    wr = (a - alpha0) / 2 * w
    R, T = np.meshgrid(rr, x, indexing="ij")
    ur, ut = d.displacement(R, np.arccos(T))
    uz = ur * T - ut * np.sqrt(1 - T**2)
    integral = 2 * np.pi * np.einsum("i,j,ij->", wr * rr**2, w, uz)
    assert abs(integral) < 1e-13 * np.abs(uz).max() * a**3
    assert d.balance_residual < 1e-12 * scale


def test_navier_lame_in_the_coating():
    """div sigma' = grad p_p at interior points (central differences of the fields)."""
    s = solve(0.6, alpha0=0.3, darcy=1e-2, slip=1.0, poisson=0.3)
    d = s.deformation
    lam = 2 * 0.3 / (1 - 0.6)
    h = 1e-4
    for r0, t0 in ((0.45, 0.8), (0.55, 2.2)):
        def u(dr, dt, r0=r0, t0=t0):
            return d.displacement(np.array([r0 + dr]), np.array([t0 + dt]))

        # strains and stress in spherical coordinates by differences of u (second-order accurate)
        def sig(dr, dt, r0=r0, t0=t0, u=u):
            ur, ut = u(dr, dt)
            r, t = r0 + dr, t0 + dt
            dur_r = (u(dr + h, dt)[0] - u(dr - h, dt)[0]) / (2 * h)
            dut_r = (u(dr + h, dt)[1] - u(dr - h, dt)[1]) / (2 * h)
            dur_t = (u(dr, dt + h)[0] - u(dr, dt - h)[0]) / (2 * h)
            dut_t = (u(dr, dt + h)[1] - u(dr, dt - h)[1]) / (2 * h)
            err, ett = dur_r, dut_t / r + ur / r
            epp = ur / r + ut / (r * math.tan(t))
            ert = 0.5 * (dut_r - ut / r + dur_t / r)
            div = err + ett + epp
            return {"rr": lam * div + 2 * err, "tt": lam * div + 2 * ett, "pp": lam * div + 2 * epp, "rt": 2 * ert}

        H = 1e-3
        c = sig(0, 0)
        d_r = {k: (sig(H, 0)[k] - sig(-H, 0)[k]) / (2 * H) for k in ("rr", "rt")}
        d_t = {k: (sig(0, H)[k] - sig(0, -H)[k]) / (2 * H) for k in ("rt", "tt")}
        cot = 1 / math.tan(t0)
        div_r = d_r["rr"] + d_t["rt"] / r0 + (2 * c["rr"] - c["tt"] - c["pp"] + c["rt"] * cot) / r0
        div_t = d_r["rt"] + d_t["tt"] / r0 + ((c["tt"] - c["pp"]) * cot + 3 * c["rt"]) / r0

        def pp(dr, dt, r0=r0, t0=t0):
            return s.darcy_pressure(np.array([r0 + dr]), np.array([t0 + dt]))[0]

        gp_r = (pp(H, 0) - pp(-H, 0)) / (2 * H)
        gp_t = (pp(0, H) - pp(0, -H)) / (2 * H) / r0
        scale = abs(gp_r) + abs(gp_t) + abs(c["rr"][0]) / r0
        assert abs(div_r[0] - gp_r) < 1e-5 * scale
        assert abs(div_t[0] - gp_t) < 1e-5 * scale


def test_porosity_change_is_the_divergence_of_the_displacement_39():
    """``divergence`` (the porosity change of (3.9)) against central differences of ``u``."""
    s = solve(0.6, alpha0=0.3, darcy=1e-2, slip=1.0, poisson=0.3)
    d = s.deformation
    h = 1e-5
    r0 = np.array([0.35, 0.45, 0.58])
    t0 = np.array([0.4, 1.7, 2.9])
    ur, ut = d.displacement(r0, t0)
    d_r = (d.displacement(r0 + h, t0)[0] * (r0 + h) ** 2 - d.displacement(r0 - h, t0)[0] * (r0 - h) ** 2) / (2 * h)
    d_t = (d.displacement(r0, t0 + h)[1] * np.sin(t0 + h) - d.displacement(r0, t0 - h)[1] * np.sin(t0 - h)) / (2 * h)
    div = d_r / r0**2 + d_t / (r0 * np.sin(t0))
    scale = (np.abs(ur).max() + np.abs(ut).max()) / 0.3
    np.testing.assert_allclose(d.divergence(r0, t0), div, atol=1e-7 * scale)
    assert np.abs(div).max() > 1e-3 * scale          # a compressible skeleton: the check has content


def test_incompressible_skeleton_limit_is_continuous():
    s5 = solve(0.6, alpha0=0.4, darcy=10**-2.5, slip=1.0, poisson=0.5)
    s4 = solve(0.6, alpha0=0.4, darcy=10**-2.5, slip=1.0, poisson=0.5 - 1e-7)
    th = np.linspace(0, np.pi, 9)
    np.testing.assert_allclose(s4.surface_displacement(th), s5.surface_displacement(th), atol=1e-5)


def test_extra_pressure_drop_and_cell_pressure():
    """(4.5) from the far-field pressure vs the reciprocal theorem with the porous-surface
    term; (4.75): p_c = 40 + dP+/2 (reference p = 0 at (z, rho) = (10, 0))."""
    s = solve(0.6, alpha0=0.4, darcy=10**-2.5, slip=1.0, tol=1e-12)
    Z = 7.0
    f = s.fields(np.array([0.0, 0.8]), np.array([-Z, Z]), grid=True)
    drop = f["p"][:, 0] - f["p"][:, 1] - 8 * Z
    np.testing.assert_allclose(drop, s.dP_extra, rtol=1e-9, atol=1e-10)
    ref = s.fields(np.array([0.0]), np.array([10.0]))["p"][0]
    # on the plane z = 0 the pressure (gauge 0) equals the cell pressure p_c (mean Darcy pressure)
    assert s.cell_pressure == pytest.approx(0.0 - ref, rel=1e-9)


def test_error_estimate_confirmed_and_speed_path():
    s = solve(0.8, alpha0=0.5, darcy=1e-3, slip=1.0, tol=1e-10)
    f = solve(0.8, alpha0=0.5, darcy=1e-3, slip=1.0, modes=s.modes + 20)
    assert max(abs(s.K / f.K - 1), abs(s.D / f.D - 1)) <= max(s.error_estimate, 1e-13)


@pytest.mark.parametrize("kw,name", [({"alpha0": 0.6, "darcy": 1e-3}, "alpha0"),
                                     ({"alpha0": -0.1, "darcy": 1e-3}, "alpha0"),
                                     ({"darcy": -1e-3}, "darcy"),
                                     ({"darcy": 1e-3, "slip": -1.0}, "slip"),
                                     ({"darcy": 1e-3, "poisson": 0.6}, "poisson"),
                                     ({"darcy": math.nan}, "darcy"),
                                     ({"alpha0": 0.2}, "alpha0"),
                                     ({"darcy": 1e-3, "force": 2.0}, "force")])
def test_bad_coating_input(kw, name):
    with pytest.raises(ParameterError, match=name):
        solve(0.6, **kw)


def test_coated_sphere_dimensionless_groups():
    cs = CoatedSphere(0.6, 0.3, 0.0036, 2.0)
    assert cs.k == pytest.approx(0.01)
    assert cs.g == pytest.approx(20.0)
    assert cs.gamma_tilde == pytest.approx(2.0 / 0.06)


def test_vanishing_cell_is_the_poroelastic_particle():
    """alpha0 -> 0: the coated cell tends to the poroelastic particle (alpha0 = 0), the fluid
    quantities like alpha0^3 (the core's dipole) and the deformation continuously."""
    base = solve(0.6, alpha0=0.0, darcy=1e-2, slip=1.0, tol=1e-12)
    th = np.linspace(0.0, np.pi, 7)
    prev = None
    for a0 in (1e-1, 3e-2, 1e-2):
        s = solve(0.6, alpha0=a0, darcy=1e-2, slip=1.0, tol=1e-12)
        dK = abs(s.K / base.K - 1)
        du = np.abs(s.surface_displacement(th) - base.surface_displacement(th)).max()
        assert dK < 10 * a0**3 and du < 10 * a0**3 * np.abs(base.surface_displacement(th)).max() / 0.6**3
        if prev is not None:
            assert dK < prev
        prev = dK


def test_with_poisson_shares_the_fluid_and_solves_the_skeleton_again():
    """A Poisson-ratio sweep re-solves only the skeleton: the copy's displacement equals a fresh
    solve's at that ratio (and differs from the original's), with the same fluid truncation."""
    m = solve(0.8, alpha0=0.4, darcy=1e-3, slip=1.0, poisson=0.25, tol=1e-8)
    u = m.surface_displacement([0.0, 1.0])
    for nu in (0.0, 0.5):
        c = m.with_poisson(nu)
        fresh = solve(0.8, alpha0=0.4, darcy=1e-3, slip=1.0, poisson=nu, tol=1e-8)
        assert c.field_modal is m.field_modal and c.poisson == c.description.poisson == nu
        assert np.array_equal(c.surface_displacement([0.0, 1.0]), fresh.surface_displacement([0.0, 1.0]))
        assert not np.allclose(c.surface_displacement([0.0, 1.0]), u)
    with pytest.raises(ParameterError, match="poisson"):
        m.with_poisson(0.7)
    with pytest.raises(ParameterError, match="Poisson"):
        solve(0.5, tol=1e-8).with_poisson(0.3)
