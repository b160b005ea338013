"""The unbounded coated-cell framework (harmonic.unbounded): pointwise physics, classical limits.

Everything here is checked on the *fields* (Cartesian values and exact gradients from
harmonic.lamb, or finite differences where second derivatives are needed), never on the
per-degree coefficients the solver produced: the interfacial conditions (3.28)-(3.34) at
random points of both surfaces, the Stokes, Darcy and Navier-Lame equations at interior points,
force and torque by quadrature of the traction, the pinning constraints by volume quadrature,
and classical closed forms that do not come from the seed (Stokes, Basset, the slip-sphere
rotlet, Faxen, Jeffery's rotation, the homogeneous strain of an incompressible sphere).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from harmonic import unbounded as ub
from harmonic.coating_validity import CoatingValidityWarning
from harmonic.exceptions import ModelBreakdownError, ModelBreakdownWarning, ParameterError

RNG = np.random.default_rng(7)


def random_flow(lmax: int = 4, seed: int = 3) -> ub.LambFlow:
    """A polynomial Stokes flow with random Lamb coefficients up to degree lmax (incl. a gauge)."""
    rng = np.random.default_rng(seed)
    from harmonic.solid_harmonics import index

    keys = index(lmax, 1)
    return ub.LambFlow(phi={k: rng.normal() for k in keys}, pressure={**{k: rng.normal() for k in keys},
                                                                      (0, 0): 0.3},
                       psi={k: rng.normal() for k in keys})


FLOWS = {
    "shear": ub.shear(),
    "poiseuille": ub.poiseuille(3.0, 0.4, p0=-0.7),
    "random": random_flow(),
}
PARAMS = [  # alpha0, darcy, slip, poisson
    (0.0, 1e-2, 1.0, 0.25),
    (0.5, 1e-2, 1.0, 0.25),
    (0.7, 0.05, 3.0, 0.1),
    (0.3, 1e-3, math.inf, 0.5),     # no slip, incompressible skeleton
    (0.45, 0.02, 0.0, 0.0),         # perfect slip
    (0.0, 0.0, 2.0, 0.3),           # impermeable (gamma_tilde = inf)
]
CASES = [(f, p) for f in FLOWS for p in PARAMS]


def sphere_points(r: float, n: int, rng=RNG):
    X = rng.normal(size=(n, 3))
    X /= np.linalg.norm(X, axis=1)[:, None]
    er = X.copy()
    th = np.arccos(er[:, 2])
    ph = np.arctan2(er[:, 1], er[:, 0])
    et = np.stack([np.cos(th) * np.cos(ph), np.cos(th) * np.sin(ph), -np.sin(th)], -1)
    ep = np.stack([-np.sin(ph), np.cos(ph), 0 * ph], -1)
    return r * X, er, et, ep


def dot(a, b):
    return np.einsum("ni,ni->n", a, b)


def traction(S, n):
    return np.einsum("nij,nj->ni", S, n)


@pytest.fixture(scope="module")
def solutions():
    return {(f, p): ub.solve(FLOWS[f], alpha0=p[0], darcy=p[1], slip=p[2], poisson=p[3]) for f, p in CASES}


# ============================================================================ interfaces
@pytest.mark.parametrize("case", CASES, ids=[f"{f}-{p}" for f, p in CASES])
def test_interface_conditions_pointwise(solutions, case):
    """(3.28)-(3.34) at 25 random points of r = 1 and r = alpha0, to 1e-12 of the field scale."""
    s = solutions[case]
    a0 = s.alpha0
    g = s.gamma_tilde
    X, er, et, ep = sphere_points(1.0, 25)
    v = s.fluid_velocity(X)
    Sf = s.fluid_stress(X)
    tf = traction(Sf, er)
    pp = s.darcy_pressure(X)
    q = s.total_flux(X)
    Se = s.effective_stress(X)
    tp = traction(Se, er) - pp[:, None] * er
    scale_s = max(np.abs(tf).max(), np.abs(pp).max(), 1.0)
    scale_v = max(np.abs(v).max(), 1.0)
    tol = 1e-12
    assert np.abs(dot(v, er) - dot(q, er)).max() < tol * scale_v                     # (3.28)
    assert np.abs(tf - tp).max() < tol * scale_s                                     # (3.29)
    assert np.abs(dot(tf, er) + pp).max() < tol * scale_s                            # (3.30)
    for t in (et, ep):                                                               # (3.31)
        slip = dot(v - q, t)
        if math.isinf(g):
            assert np.abs(slip).max() < tol * scale_v
        else:
            assert np.abs(dot(tf, t) - g * slip).max() < tol * max(scale_s, g * scale_v)
    assert np.abs(dot(traction(Se, er), er)).max() < tol * scale_s                   # (3.32)
    if a0 > 0:
        X0, er0, _, _ = sphere_points(a0, 25)
        q0 = s.total_flux(X0)
        assert np.abs(dot(q0, er0)).max() < tol * scale_v                            # (3.33)
        tp0 = traction(s.effective_stress(X0), er0) - s.darcy_pressure(X0)[:, None] * er0
        assert np.abs(tp0 + s.cell_pressure * er0).max() < tol * scale_s             # (3.34)


# ============================================================================ field equations
def fd_gradient(f, X, h):
    """4th-order central differences of f (values (..., k)) along x, y, z: (..., k, 3)."""
    out = []
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        out.append((-f(X + 2 * e) + 8 * f(X + e) - 8 * f(X - e) + f(X - 2 * e)) / (12 * h))
    return np.stack(out, axis=-1)


@pytest.mark.parametrize("case", [("random", PARAMS[1]), ("poiseuille", PARAMS[2]), ("shear", PARAMS[0]),
                                  ("random", PARAMS[3])], ids=str)
def test_field_equations(solutions, case):
    """Stokes outside, Darcy and Navier-Lame (3.18) in the coating, at random interior points.

    First derivatives are exact (harmonic.lamb); the second derivatives are 4th-order finite
    differences of those exact first derivatives with h = 1e-3: truncation (h^4/30)|d^5 f|, for
    these fields (solid harmonics of degree <= 5 at radii >= 0.35) <= 1e-9 of the field scale,
    rounding eps |f| / h ~ 1e-13; hence the bound 1e-8.
    """
    s = solutions[case]
    a0 = s.alpha0
    h = 1e-3
    # fluid, 1 < r < 3
    X = sphere_points(1.0, 6)[0] * RNG.uniform(1.05, 3.0, 6)[:, None]
    v, J = s.fluid_velocity(X, gradient=True)
    assert np.abs(np.trace(J, axis1=1, axis2=2)).max() < 1e-13 * np.abs(J).max()    # div v = 0
    S = lambda Y: s.fluid_stress(Y).reshape(len(Y), 9)                             # noqa: E731
    divS = np.einsum("nijj->ni", fd_gradient(S, X, h).reshape(len(X), 3, 3, 3))
    assert np.abs(divS).max() < 1e-8 * np.abs(S(X)).max()                           # div sigma_f = 0
    # coating, max(alpha0, 0.35) < r < 1
    lo = max(a0, 0.35) + 0.02
    Xc = sphere_points(1.0, 6)[0] * RNG.uniform(lo, 0.98, 6)[:, None]
    p, gp = s.darcy_pressure(Xc, gradient=True)
    lap = np.einsum("nii->n", fd_gradient(lambda Y: s.darcy_pressure(Y, gradient=True)[1], Xc, h))
    assert np.abs(lap).max() < 1e-8 * np.abs(gp).max()                               # lap p_p = 0
    divq = np.einsum("nii->n", fd_gradient(s.total_flux, Xc, h))
    assert np.abs(divq).max() < 1e-8 * max(np.abs(s.total_flux(Xc)).max(), 1e-300)   # div q = 0
    Se = lambda Y: s.effective_stress(Y).reshape(len(Y), 9)                        # noqa: E731
    divSe = np.einsum("nijj->ni", fd_gradient(Se, Xc, h).reshape(len(Xc), 3, 3, 3))
    assert np.abs(divSe - gp).max() < 1e-8 * max(np.abs(Se(Xc)).max(), np.abs(gp).max())


# ============================================================================ integral constraints
def sphere_quadrature(nt=16, nphi=32):
    t, w = np.polynomial.legendre.leggauss(nt)
    phi = 2 * np.pi * np.arange(nphi) / nphi
    T, P = np.meshgrid(np.arccos(t), phi, indexing="ij")
    W = np.outer(w, np.full(nphi, 2 * np.pi / nphi)).ravel()
    n = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1).reshape(-1, 3)
    return n, W


@pytest.mark.parametrize("case", CASES[:6] + CASES[12:], ids=str)
def test_force_torque_pins_and_volume(solutions, case):
    """Quadrature (exact for these band-limited integrands): zero force and torque (3.6)-(3.8)
    on r = 1 and on r = 2 (a Stokes flow transmits the same force through every enclosing sphere),
    the pins int u dV = 0 and int x x u dV = 0 over the coating, and the cell volume (3.26)."""
    s = solutions[case]
    n, W = sphere_quadrature()
    for r in (1.0, 2.0):
        t = traction(s.fluid_stress(r * n), n)
        F = (W[:, None] * t).sum(0) * r**2
        T = (W[:, None] * np.cross(r * n, t)).sum(0) * r**2
        scale = np.abs(t).max()
        assert np.abs(F).max() < 1e-12 * scale and np.abs(T).max() < 1e-12 * scale
    a0 = s.alpha0
    x, w = np.polynomial.legendre.leggauss(12)
    rs = a0 + (1 - a0) * (x + 1) / 2
    wr = (1 - a0) / 2 * w
    U = np.zeros(3)
    L = np.zeros(3)
    umax = 0.0
    for r, wri in zip(rs, wr):
        u = s.displacement(r * n)
        umax = max(umax, np.abs(u).max())
        U += wri * r**2 * (W[:, None] * u).sum(0)
        L += wri * r**2 * (W[:, None] * np.cross(r * n, u)).sum(0)
    assert np.abs(U).max() < 1e-12 * umax and np.abs(L).max() < 1e-12 * umax
    if a0 > 0:
        ur = s.surface_displacement(np.arccos(n[:, 2]), np.arctan2(n[:, 1], n[:, 0]), "inner")
        assert abs((W * ur).sum()) < 1e-13 * max(np.abs(ur).max(), 1e-300)
    assert s.balance_residual < 1e-12 * max(umax, 1.0)


def test_surface_displacement_matches_field(solutions):
    """The fast surface evaluation equals the radial component of the 3-D displacement field."""
    s = solutions[("random", PARAMS[2])]
    for which, r in (("outer", 1.0), ("inner", s.alpha0)):
        X, er, et, ep = sphere_points(r, 20)
        th, ph = np.arccos(er[:, 2]), np.arctan2(er[:, 1], er[:, 0])
        u = s.displacement(X)
        ur, ut, up = s.surface_vector_displacement(th, ph, which)
        scale = np.abs(u).max()
        assert np.abs(ur - dot(u, er)).max() < 1e-13 * scale
        assert np.abs(s.surface_displacement(th, ph, which) - ur).max() < 1e-13 * scale
        assert np.abs(ut - dot(u, et)).max() < 1e-13 * scale
        assert np.abs(up - dot(u, ep)).max() < 1e-13 * scale
        pts = s.deformed_surface(th, ph, 0.1, which)
        assert np.abs(pts - (X + 0.1 * u)).max() < 1e-13


# ============================================================================ backgrounds
def test_backgrounds_are_the_cartesian_flows():
    """uniform, linear, shear (3.85) and off-axis Poiseuille (3.108) against their Cartesian forms."""
    X = RNG.normal(size=(20, 3)) * 2
    x, y, z = X.T
    U = np.array([0.3, -1.2, 0.7])
    assert np.abs(ub.uniform(U).velocity(X) - U).max() < 1e-14
    v = ub.shear(2.5).velocity(X)
    assert np.abs(v - np.stack([0 * x, 0 * x, 2.5 * x], -1)).max() < 1e-13
    G = RNG.normal(size=(3, 3))
    G -= np.trace(G) / 3 * np.eye(3)
    vl, Jl = ub.linear(G).velocity(X, gradient=True)
    assert np.abs(vl - X @ G.T).max() < 1e-13 * np.abs(X).max()
    assert np.abs(Jl - G).max() < 1e-13
    R0, beta = 2.5, 0.6
    f = ub.poiseuille(R0, beta, centre_speed=1.3, p0=0.4)
    vp, Jp = f.velocity(X, gradient=True)
    ref = 1.3 * (1 - ((x + beta) ** 2 + y**2) / R0**2)
    assert np.abs(vp - np.stack([0 * x, 0 * x, ref], -1)).max() < 1e-13
    assert np.abs(f.pressure_field(X) - (-4 * 1.3 / R0**2 * z + 0.4)).max() < 1e-13    # grad p = lap v
    with pytest.raises(ParameterError):
        ub.linear(np.eye(3))


# ============================================================================ classical limits
def test_stokes_and_basset_drag():
    """Prescribed translation in a quiescent fluid: F = -6 pi U (rigid, no slip) and Basset's slip
    sphere F = -6 pi U (1 + 2/g)/(1 + 3/g) (docs/conventions.md), the latter as kappa0 -> 0 at fixed
    gamma_tilde = g (the coating's Darcy flow is O(kappa0): 1e-15 here)."""
    U = np.array([0.2, -0.5, 1.1])
    s = ub.solve(ub.LambFlow(), darcy=0.0, slip=math.inf, velocity=U, rotation=[0, 0, 0])
    assert np.abs(s.force + 6 * np.pi * U).max() < 1e-13 * 6 * np.pi
    for g in (0.0, 0.3, 4.0, 70.0):
        k = 1e-15
        for a0 in (0.0, 0.6):
            s = ub.solve(ub.LambFlow(), alpha0=a0, darcy=k, slip=g * math.sqrt(k), velocity=U, rotation=[0, 0, 0])
            basset = 6 * np.pi * (g + 2) / (g + 3) if g > 0 else 4 * np.pi
            assert np.abs(s.force + basset * U).max() < 1e-12 * 6 * np.pi


def test_slip_sphere_torque():
    """A rotating sphere with Navier slip: T = -8 pi Omega / (1 + 3/g) for any coating (the Darcy
    flow carries no toroidal part); no slip: -8 pi Omega; perfect slip: 0."""
    Om = np.array([0.4, 1.0, -0.3])
    for a0, k, gam in ((0.0, 1e-2, 1.0), (0.6, 0.1, 0.5), (0.3, 0.0, 1.0), (0.2, 0.05, 0.0)):
        s = ub.solve(ub.LambFlow(), alpha0=a0, darcy=k, slip=gam, velocity=[0, 0, 0], rotation=Om)
        g = s.gamma_tilde
        fac = 1.0 if math.isinf(g) else g / (3 + g)
        assert np.abs(s.torque + 8 * np.pi * fac * Om).max() < 1e-13 * 8 * np.pi
        assert np.abs(s.force).max() < 1e-14


@pytest.mark.parametrize("p", PARAMS, ids=str)
def test_jeffery_rotation_in_linear_flows(p):
    """Any coating in any linear flow turns with half the vorticity and does not translate (3.88)."""
    G = RNG.normal(size=(3, 3))
    G -= np.trace(G) / 3 * np.eye(3)
    s = ub.solve(ub.linear(G), alpha0=p[0], darcy=p[1], slip=p[2], poisson=p[3])
    W = 0.5 * (G - G.T)
    omega = np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
    assert np.abs(s.rotation - omega / 2).max() < 1e-14
    assert np.abs(s.velocity).max() < 1e-14


def test_faxen_rigid_sphere_in_poiseuille():
    """Rigid no-slip sphere: Faxen's law V = v(0) + lap v(0)/6 = 1 - (beta^2 + 2/3)/R0^2, Omega = curl v(0)/2."""
    R0, beta = 4.0, 0.9
    s = ub.solve(ub.poiseuille(R0, beta), darcy=0.0, slip=math.inf)
    assert abs(s.velocity[2] - (1 - (beta**2 + 2 / 3) / R0**2)) < 1e-15
    assert np.abs(s.velocity[:2]).max() < 1e-15
    assert np.abs(s.rotation - [0, beta / R0**2, 0]).max() < 1e-15


def test_murata_limit_shear_homogeneous_strain():
    """kappa0 = 0, gamma = inf, nu = 1/2 (Murata's impermeable incompressible no-slip sphere) in the
    shear v = x e_z: the fluid traction on the co-rotating rigid sphere is 5 E.n (Batchelor), and the
    incompressible sphere deforms homogeneously, u = (5/2) E x (E = rate of strain): then
    div u = 0, sigma' = 5 E + lambda div u I with lambda div u = p_p = -5 x.E.x satisfies
    div sigma' = grad p_p, sigma'_rr(1) = 0 and sigma'_rt = 5 (E.n)_t.  Checked pointwise."""
    s = ub.solve(ub.shear(), darcy=0.0, slip=math.inf, poisson=0.5)
    E = np.zeros((3, 3))
    E[0, 2] = E[2, 0] = 0.5
    X = sphere_points(1.0, 15)[0] * RNG.uniform(0.05, 1.0, 15)[:, None]
    assert np.abs(s.displacement(X) - 2.5 * X @ E.T).max() < 1e-14
    assert np.abs(s.darcy_pressure(X) + 5 * np.einsum("ni,ij,nj->n", X, E, X)).max() < 1e-14
    Xs, er, _, _ = sphere_points(1.0, 15)
    assert np.abs(traction(s.fluid_stress(Xs), er) - 5 * er @ E.T).max() < 1e-13


# ============================================================================ structure
def test_rotational_equivariance():
    """Rotating a linear + uniform background rotates V, Omega and the displacement field: checks
    that every order m is treated alike and the real-harmonic conventions are consistent."""
    from scipy.spatial.transform import Rotation

    Q = Rotation.random(random_state=5).as_matrix()
    G = RNG.normal(size=(3, 3))
    G -= np.trace(G) / 3 * np.eye(3)
    U = RNG.normal(size=3)
    kw = dict(alpha0=0.55, darcy=0.03, slip=1.7, poisson=0.3)
    s1 = ub.solve(ub.linear(G) + ub.uniform(U), **kw)
    s2 = ub.solve(ub.linear(Q @ G @ Q.T) + ub.uniform(Q @ U), **kw)
    assert np.abs(s2.velocity - Q @ s1.velocity).max() < 1e-14
    assert np.abs(s2.rotation - Q @ s1.rotation).max() < 1e-14
    X = sphere_points(1.0, 10)[0] * RNG.uniform(0.6, 1.0, 10)[:, None]
    assert np.abs(s2.displacement(X @ Q.T) - s1.displacement(X) @ Q.T).max() < 1e-13
    assert np.abs(s2.darcy_pressure(X @ Q.T) - s1.darcy_pressure(X)).max() < 1e-13
    Xf = X / np.linalg.norm(X, axis=1)[:, None] * 1.5
    assert np.abs(s2.fluid_velocity(Xf @ Q.T) - s1.fluid_velocity(Xf) @ Q.T).max() < 1e-13


def test_linearity():
    kw = dict(alpha0=0.4, darcy=0.01, slip=2.0, poisson=0.2)
    f1, f2 = ub.poiseuille(2.0, 0.3), random_flow(3, seed=9)
    s1, s2, s12 = ub.solve(f1, **kw), ub.solve(f2, **kw), ub.solve(f1 + f2.scaled(-0.5), **kw)
    assert np.abs(s12.velocity - (s1.velocity - 0.5 * s2.velocity)).max() < 1e-14
    X = sphere_points(1.0, 8)[0] * 0.8
    assert np.abs(s12.displacement(X) - (s1.displacement(X) - 0.5 * s2.displacement(X))).max() < 1e-13


def test_axisymmetric_route_agrees():
    """m = 0 reduces to the tube solvers' axisymmetric route (CoatedSphere + Sampson modes +
    poroelastic.solve_coating) for the on-axis Poiseuille flow in particle units."""
    from harmonic.coating import CoatedSphere
    from harmonic.modes import Modes, background_poiseuille
    from harmonic.poroelastic import solve_coating

    a0, k, gam, nu, R0 = 0.45, 0.02, 1.5, 0.3, 2.0
    s = ub.solve(ub.poiseuille(R0), alpha0=a0, darcy=k, slip=gam, poisson=nu)
    sp = CoatedSphere(1.0, a0, k, gam)
    n = np.array([2, 4])
    # the background in particle units: psi scales as R0^-2 x^4 terms; build it by scaling r -> r/R0
    bg = background_poiseuille(n, 1.0 / R0)       # sphere radius 1/R0 in tube units
    bg = Modes(n, bg.A, bg.B, bg.C * R0**2, bg.D * R0**2, 1.0)   # psi on the particle length unit
    bg.C[0] -= s.velocity[2]                       # particle frame: -V r^2 G_2
    R = sp.matrix(n)
    AB = np.einsum("nij,nj->ni", R, np.stack([bg.C, bg.D], -1))
    fluid = Modes(n, AB[:, 0], AB[:, 1], bg.C, bg.D, 1.0)
    assert abs(fluid.force()) < 1e-13
    deform = solve_coating(sp, fluid, nu)
    th = np.linspace(0.1, 3.0, 9)
    for which in ("outer", "inner"):
        ref = deform.surface_radial(th, which)
        assert np.abs(s.surface_displacement(th, 0 * th + 0.7, which) - ref).max() < 1e-13


# ============================================================================ input and regimes
@pytest.mark.parametrize("kw,name", [
    (dict(alpha0=1.0), "alpha0"), (dict(alpha0=-0.1), "alpha0"), (dict(alpha0=float("nan")), "alpha0"),
    (dict(darcy=-1e-3), "darcy"), (dict(darcy=float("inf")), "darcy"), (dict(darcy=float("nan")), "darcy"),
    (dict(slip=-1.0), "slip"), (dict(slip=float("nan")), "slip"),
    (dict(poisson=0.51), "poisson"), (dict(poisson=-0.01), "poisson"), (dict(poisson=float("inf")), "poisson"),
])
def test_bad_input_names_parameter(kw, name):
    args = dict(alpha0=0.3, darcy=0.01, slip=1.0, poisson=0.25)
    args.update(kw)
    with pytest.raises(ParameterError, match=name):
        ub.solve(ub.shear(), **args)
    assert issubclass(ParameterError, ValueError)


def test_bad_flow_input():
    with pytest.raises(ParameterError, match="order m"):
        ub.LambFlow(phi={(2, 3): 1.0})
    with pytest.raises(ParameterError):
        ub.LambFlow(psi={(1, 0): float("nan")})
    with pytest.raises(ParameterError, match="R0"):
        ub.poiseuille(0.0)
    with pytest.raises(ParameterError):
        ub.solve({"phi": {}}, darcy=0.1, slip=1.0)


def _den_shear(a0, k, gt):    # the denominator of (3.92)-(3.93)
    return 3 * (5 + 48 * k + gt + 6 * k * gt) + 2 * a0**5 * (5 - 72 * k + gt - 24 * k * gt)


def test_breakdown_regime_warns_and_singular_raises():
    """Beyond the zero of the (3.92)-(3.93) denominator (large kappa0, gamma, alpha0 > (3/8)^(1/5))
    the solver warns (finite, unphysical branch); exactly on it (no slip: kappa0 = (3 + 2 a^5)/(48 a^5 - 18))
    it raises ModelBreakdownError; below it, no warning.  Never a silent inf/NaN."""
    a0 = 0.9
    kstar = (3 + 2 * a0**5) / (48 * a0**5 - 18)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModelBreakdownWarning)
        # no breakdown warning below the surface; the Darcy length (0.45) exceeds the coating (0.1):
        # the result is flagged out of the coating model's range (harmonic.coating_validity)
        with pytest.warns(CoatingValidityWarning, match="exceeds the coating thickness"):
            s = ub.solve(ub.shear(), alpha0=a0, darcy=0.5 * kstar, slip=math.inf)
        assert not s.model_validity.valid
        assert np.all(np.isfinite(s.surface_displacement(np.array([0.3]), np.array([0.2]))))
    assert _den_shear(a0, 2 * kstar, 1e300) < 0
    with pytest.warns(ModelBreakdownWarning, match="breakdown regime at degree l = 2"):
        s = ub.solve(ub.shear(), alpha0=a0, darcy=2 * kstar, slip=math.inf)
    assert np.all(np.isfinite(s.surface_displacement(np.array([0.3]), np.array([0.2]))))
    with pytest.raises(ModelBreakdownError, match="breakdown regime"):
        ub.solve(ub.shear(), alpha0=a0, darcy=kstar, slip=math.inf)
    with pytest.warns(ModelBreakdownWarning, match="close to the singular surface"):
        s = ub.solve(ub.shear(), alpha0=a0, darcy=kstar * (1 - 1e-10), slip=math.inf)
    assert np.all(np.isfinite(s.surface_displacement(np.array([0.3]), np.array([0.2]))))


def test_breakdown_warning_coincides_with_seed_denominators():
    """The solver's regime test (sign of each closure determinant against alpha0 = 0) fires exactly
    where the seed's denominators of (3.92), (3.117) and (3.111) change sign."""
    rng = np.random.default_rng(11)
    for _ in range(200):
        a0, k, gam = rng.uniform(0.5, 0.99), 10 ** rng.uniform(-2, 0.5), 10 ** rng.uniform(-1, 3)
        gt = gam / math.sqrt(k)
        den_p = 4 * (7 + gt) + 57 * k * (10 + gt) + 3 * a0**7 * (7 + gt - 10 * k * (19 + 4 * gt))
        den_q = 2 * (2 + gt) + a0**3 * (2 + (1 - 12 * k) * gt)
        for flow, dens in ((ub.shear(), [_den_shear(a0, k, gt)]), (ub.poiseuille(3.0), [den_p, den_q])):
            if min(abs(d) for d in dens) < 1e-6 * max(abs(d) for d in dens):
                continue
            with warnings.catch_warnings(record=True) as rec:
                warnings.simplefilter("always")
                ub.solve(flow, alpha0=a0, darcy=k, slip=gam)
            warned = any(issubclass(w.category, ModelBreakdownWarning) for w in rec)
            assert warned == any(d < 0 for d in dens), (a0, k, gam)


# ============================================================================ more structure
def test_force_torque_laws_355_356():
    """A held particle in a random flow: the quadrature of the traction equals (3.55)-(3.56),
    F = -4 pi P^I_{1,m}, T = -8 pi Psi^I_{1,m} (m = 1, -1, 0 <-> x, y, z), and solve()'s force/torque."""
    s = ub.solve(random_flow(), alpha0=0.4, darcy=0.02, slip=1.3, velocity=[0.1, 0.2, -0.3], rotation=[0.5, 0, 1])
    n, W = sphere_quadrature()
    t = traction(s.fluid_stress(n), n)
    F = (W[:, None] * t).sum(0)
    T = (W[:, None] * np.cross(n, t)).sum(0)
    d = s.lamb_disturbance()
    F_lamb = -4 * np.pi * np.array([d.pressure[(1, 1)], d.pressure[(1, -1)], d.pressure[(1, 0)]])
    T_lamb = -8 * np.pi * np.array([d.psi[(1, 1)], d.psi[(1, -1)], d.psi[(1, 0)]])
    scale = np.abs(t).max()
    assert np.abs(F - F_lamb).max() < 1e-12 * scale and np.abs(F - s.force).max() < 1e-12 * scale
    assert np.abs(T - T_lamb).max() < 1e-12 * scale and np.abs(T - s.torque).max() < 1e-12 * scale
    with pytest.raises(ParameterError, match="free particle"):
        s.displacement(np.zeros((1, 3)))


@pytest.mark.parametrize("nu", [0.0, 0.2, 0.49, 0.5])
def test_lambda_div_and_porosity(nu):
    """lambda div u kept in closed form equals lambda tr(grad u) for nu < 1/2; at nu = 1/2 the
    skeleton is incompressible (porosity change (3.9) zero) with a finite elastic pressure."""
    s = ub.solve(random_flow(3, seed=4), alpha0=0.3, darcy=0.01, slip=2.0, poisson=nu)
    X = sphere_points(1.0, 10)[0] * RNG.uniform(0.35, 1.0, 10)[:, None]
    div = s.porosity_change(X)
    lam_div = s.lambda_div(X)
    if nu < 0.5:
        assert np.abs(lam_div - 2 * nu / (1 - 2 * nu) * div).max() < 1e-12 * max(np.abs(lam_div).max(), 1.0)
    else:
        assert np.abs(div).max() < 1e-13 and np.abs(lam_div).max() > 1e-3


def test_closure_sign_at_alpha0_zero_is_fixed():
    """The regime test compares each determinant's sign with its sign at alpha0 = 0 (constants in
    harmonic.unbounded); that sign is the same for every kappa0 >= 0, gamma in [0, inf], degree."""
    from harmonic.coating import CoatedSphere

    ns = np.arange(2, 12)
    for k in (0.0, 1e-9, 1e-4, 1e-2, 1 / 6, 1.0, 30.0, 1e4):
        for gam in (0.0, 1e-6, 0.1, 1.0, 1.0 + 1e-12, 10.0, 1e5, math.inf):
            M = CoatedSphere(1.0, 0.0, k, gam).rows(ns)[0]
            assert np.all(np.sign(np.linalg.det(M[:, :, :2])) == ub._CLOSURE_SIGN)
            assert np.sign(np.linalg.det(ub._translation_matrix(M[0]))) == ub._TRANSLATION_SIGN


def test_samples_in_solve():
    th = np.array([0.0, 0.4, 1.5, np.pi])
    ph = np.array([0.0, 1.0, 2.0, 3.0])
    s = ub.solve(ub.poiseuille(2.0, 0.3), alpha0=0.5, darcy=0.01, slip=1.0, samples=(th, ph))
    assert set(s.samples) == {"theta", "phi", "u_r", "u_r_inner"}
    assert np.abs(s.samples["u_r"] - s.surface_displacement(th, ph)).max() < 1e-15
    assert np.abs(s.samples["u_r_inner"] - s.surface_displacement(th, ph, "inner")).max() < 1e-15
    s0 = ub.solve(ub.shear(), darcy=0.01, slip=1.0, samples=(th, ph))
    assert np.all(s0.samples["u_r_inner"] == 0.0)


# ============================================================================ tube units (4.118)
@pytest.mark.parametrize("a,a0,k,gam,nu", [(0.4, 0.2, 1e-3, 1.0, 0.25), (0.6, 0.0, 1e-2, 3.0, 0.3),
                                           (0.3, 0.25, 1e-4, math.inf, 0.5), (0.5, 0.3, 3e-3, 0.0, 0.1)])
def test_tube_units_helper(a, a0, k, gam, nu):
    """The tube-unit helper: V = D/K, V equals (3.111) rescaled by (4.118), the pin (4.76) holds in
    tube coordinates, and the first reflection of the method of reflections (mor, its own code path
    through the Sampson modes) agrees: V, K, D and u_r on both surfaces."""
    from mor.solver import solve as mor_solve

    t = ub.tube_poiseuille(a, alpha0=a0, darcy=k, slip=gam, poisson=nu)
    assert abs(t.V - t.D / t.K) < 1e-14
    kp, ap = k / a**2, a0 / a
    gt = t.solution.gamma_tilde
    if math.isinf(gt):
        Q = (2 + ap**3 * (1 - 12 * kp) + 12 * kp) / (2 + ap**3 * (1 - 12 * kp))
    else:
        Q = (2 + ap**3 * (1 - 12 * kp) + 12 * kp) * gt / (2 * (2 + gt) + ap**3 * (2 + (1 - 12 * kp) * gt))
    assert abs(t.V - (1 - a**2 * 2 / 3 * Q)) < 1e-14
    # (4.76): int u_z dV over the coating = 0 (Gauss-Legendre in r and cos(theta))
    x, w = np.polynomial.legendre.leggauss(16)
    rs = a0 + (a - a0) * (x + 1) / 2
    R, Tt = np.meshgrid(rs, x, indexing="ij")
    _, uz = t.displacement(R * np.sqrt(1 - Tt**2), R * Tt)
    integ = np.einsum("i,j,ij->", (a - a0) / 2 * w, w, uz * R**2)
    assert abs(integ) < 1e-14 * np.abs(uz).max()
    m = mor_solve(a, alpha0=a0, darcy=k, slip=gam, poisson=nu, tol=1e-10).unbounded
    assert abs(m.V - t.V) < 1e-13 and abs(m.K - t.K) < 1e-13 and abs(m.D - t.D) < 1e-13
    th = np.linspace(0.05, 3.1, 9)
    for which in ("outer", "inner") if a0 > 0 else ("outer",):
        ref = m.surface_displacement(th, which)
        assert np.abs(t.surface_displacement(th, which) - ref).max() < 1e-12 * np.abs(ref).max()
    assert t.cell_pressure == 0.0
    # the background pressure gauge: p = -4 z far from the particle
    assert abs(t.fluid_pressure(0.9, 5.0) + 20.0) < 1e-3
