"""fsi.coated (the coated cell's ALE model) against manufactured solutions, the coated MoR, the
elastic particle of fsi.ale, and its own convergence and identities."""

from __future__ import annotations

import math
import warnings

import ngsolve as ngs
import numpy as np
import pytest
from ngsolve.solvers import Newton
from reference.poroelastic_mms import coating_map
from reference.solid_mms import to_ngsolve

import fsi
import mor
from fsi import ale_post, coated, poroelastic
from fsi import coated_post as post
from fsi.ale_model import AleModel
from fsi.coated_model import CoatedModel, surface_geometry
from fsi.coated_studies import mesh_study, sweep
from fsi.continuation import Ramp, ramp
from fsi.mesh import Resolution, tube_mesh
from harmonic.coating_validity import CoatingValidityWarning
from harmonic.exceptions import ContinuationError, ParameterError
from harmonic.validity import ValidityWarning

CELL = dict(alpha=0.6, alpha0=0.4, darcy=10**-2.5, slip=1.0, poisson=0.25)   # the seed's Fig 4.3/4.7 cell
ARGS = (CELL["alpha"], CELL["alpha0"], CELL["darcy"], CELL["slip"], CELL["poisson"])


def _slope(x, y):
    return np.polyfit(np.log(x), np.log(y), 1)[0]


# ------------------------------------------------------------------ manufactured solutions (B.1)
def test_skeleton_and_darcy_flow_reproduce_a_manufactured_finite_deformation():
    """The skeleton alone under the body force and fluid source of a non-isochoric map with
    stretches 0.75 .. 1.25 and a Darcy pressure (tests/reference/poroelastic_mms.py, textbook
    neo-Hookean and K = kappa0 J C^-1 in the physical displacement): displacement and Darcy
    pressure converge exponentially in the order."""
    a1, a0, eps, k0, nu = 0.6, 0.4, 0.5, 0.05, 0.25
    m = coating_map(d=0.5, c=0.4, eps=eps, nu=nu, darcy=k0)
    u_ex = ngs.CF(tuple(to_ngsolve(c) for c in m["u"]))
    p_ex, pi_ex = to_ngsolve(m["p"]), to_ngsolve(m["pi"])
    body, source = ngs.CF(tuple(to_ngsolve(c) for c in m["b"])), to_ngsolve(m["g"])
    P = {k: to_ngsolve(v) for k, v in m["P"].items()}
    Q = ngs.CF(tuple(to_ngsolve(c) for c in m["Q"]))
    N = ngs.CF((ngs.x, ngs.y)) / a1
    traction = ngs.CF((P["zz"] * N[0] + P["zr"] * N[1], P["rz"] * N[0] + P["rr"] * N[1]))
    errs = []
    for k in (2, 3, 4):
        mesh = tube_mesh(a1, Resolution(k, 0.5, 0.1, 1.0), core=a0)
        X = ngs.FESpace([ngs.VectorH1(mesh, order=k, definedon="solid", dirichlet="cell", dirichlety="axis|cell"),
                         ngs.H1(mesh, order=k - 1, definedon="solid"),
                         ngs.H1(mesh, order=k, definedon="solid", dirichlet="cell")])
        (u, pi, pp), (d, qpi, s) = X.TnT()
        y = ngs.y
        a = ngs.BilinearForm(X)
        a += (poroelastic.residual(u, pi, pp, d, qpi, s, ngs.Parameter(eps), nu, k0)
              - body * d * y - source * s * y) * ngs.dx("solid")
        a += (-traction * d + (Q * N) * s) * y * ngs.ds("gamma")
        gf = ngs.GridFunction(X)
        for comp, exact in zip(gf.components, (u_ex, pi_ex, p_ex)):     # Dirichlet data and first guess
            comp.Set(exact, definedon=mesh.Materials("solid"))
        status, _ = Newton(a, gf, freedofs=X.FreeDofs(), inverse="umfpack", printing=False, maxerr=1e-11, maxit=10)
        assert status == 0
        vol = ngs.Integrate(y, mesh, definedon=mesh.Materials("solid"))

        def rms(f, mesh=mesh, vol=vol):
            return math.sqrt(ngs.Integrate(ngs.InnerProduct(f, f) * ngs.y, mesh,
                                           definedon=mesh.Materials("solid")) / vol)

        errs.append((eps * rms(gf.components[0] - u_ex), rms(gf.components[2] - p_ex)))
    errs = np.array(errs)
    assert np.all(errs[1:] / errs[:-1] < 1 / 4), errs
    assert errs[-1, 0] < 1e-6 and errs[-1, 1] < 1e-7, errs


def _inflated(k: int, c: float, eps: float = 1e-8) -> CoatedModel:
    """The seed's fluid/ALE check (B.2) for the coated cell: the coating and the cell held inflated
    by 1 + c by the traction (B.2)-(B.3) of the uniform stretch on both surfaces and the cell's
    volume target, so stiff (eps = 1e-8) that the fluid load does not move them."""
    lam = poroelastic.lame(CELL["poisson"])
    tau = lam * ((1 + c) ** 3 - 1) * (1 + c) ** 2 + (1 + c) - 1 / (1 + c)       # eps P of the stretch (B.2)
    m = CoatedModel(*ARGS, Resolution(k, 0.5, 0.1, coated.half_length(1e-6, CELL["alpha"] * (1 + c))))
    trial, test = m.fes.TnT()
    d, mc = test[2], test[8]
    N = surface_geometry(trial[2], m.eps)["N"]
    m.a += -(tau / eps) * N * d * ngs.y * ngs.ds("gamma")
    m.a += (tau / eps) * N * d * ngs.y * ngs.ds("cell")
    # volume row: (V - V0)/(2 pi eps) = ((1 + c)^3 - 1) V0 / (2 pi eps), V0 the mesh's own cell volume,
    # spread over the cell's length
    cell = m.mesh.Boundaries("cell")
    V0 = ngs.Integrate(ngs.CF((ngs.x, ngs.y)) * N * ngs.y / 3, m.mesh, ngs.BND, definedon=cell)
    length = ngs.Integrate(1.0, m.mesh, ngs.BND, definedon=cell)
    m.a += -mc * (((1 + c) ** 3 - 1) * V0 / eps / length) * ngs.ds("cell")
    m.solve_linear()
    m.newton(eps, maxit=15, tol=1e-7)
    return m


def test_fluid_darcy_flow_and_mesh_motion_see_an_inflated_coated_cell_as_the_mor_does():
    """(B.2) with the cell: V and dP+ of the coating and cell inflated by 10 %, moved there by the
    mesh equation, against the coated MoR of radii 1.1 alpha_1, 1.1 alpha_0 (same Darcy number and
    slip: K = kappa0 J C^-1 keeps the physical permeability); the shape itself is exact."""
    c = 0.1
    ref = mor.solve(CELL["alpha"] * (1 + c), alpha0=CELL["alpha0"] * (1 + c), darcy=CELL["darcy"],
                    slip=CELL["slip"], tol=1e-12)
    theta = np.linspace(0.0, np.pi, 9)
    errs = []
    for k in (3, 5):
        m = _inflated(k, c)
        outer, inner = post.surfaces(m, theta)
        for surf in (outer, inner):          # x = (1 + c) X on the (curved) reference boundary, up to
            X = (surf.z - surf.u_z, surf.rho - surf.u_rho)      # eps times the fluid's load (p ~ 4 L)
            assert np.hypot(surf.u_z - c * X[0], surf.u_rho - c * X[1]).max() < 1e-6
        errs.append((abs(m.V - ref.V), abs(post.extra_pressure_drop(m) - ref.dP_extra)))
    errs = np.array(errs)
    assert errs[-1, 0] < 1e-8 and errs[-1, 1] < 1e-6, errs
    assert np.all(errs[1:] < errs[:-1] / 30), errs


# ------------------------------------------------------------------ eps -> 0: the coated MoR
@pytest.fixture(scope="module")
def small_eps():
    """One continuation of the Fig 4.3 cell through eps = 0, 0.005, 0.01, 0.02, and -0.01 from 0."""
    res = Resolution(3, 0.5, 0.1, coated.half_length(1e-6, CELL["alpha"]))
    m = CoatedModel(*ARGS, res)
    theta = np.linspace(0.0, np.pi, 65)
    m.solve_linear()
    out = {}
    for e in (0.0, 0.005, 0.01, 0.02):
        if e > 0:
            m.attempt(e)
        out[e] = (m.V, post.cell_pressure(m), post.extra_pressure_drop(m), *post.surfaces(m, theta))
    neg = CoatedModel(*ARGS, res, mesh=m.mesh)
    neg.solve_linear()
    neg.attempt(-0.01)                          # the formal problem at negative stiffness
    out[-0.01] = (neg.V, post.cell_pressure(neg), post.extra_pressure_drop(neg), *post.surfaces(neg, theta))
    return m, theta, out


def test_eps_zero_is_the_coated_mor():
    """eps = 0 is the leading-order problem: V, dP+, p_c (4.75) and the displacement u^(0) of both
    surfaces (4.73)-(4.76) (the scaled unknown itself at eps = 0) against the coated MoR."""
    m = CoatedModel(*ARGS, Resolution(5, 0.5, 0.06, coated.half_length(1e-7, CELL["alpha"])))
    m.solve_linear()
    s = mor.solve(CELL["alpha"], alpha0=CELL["alpha0"], darcy=CELL["darcy"], slip=CELL["slip"], tol=1e-12)
    assert m.V == pytest.approx(s.V, abs=1e-8)
    assert post.extra_pressure_drop(m) == pytest.approx(s.dP_extra, abs=1e-6)
    assert post.cell_pressure(m) == pytest.approx(s.cell_pressure, abs=1e-6)
    theta = np.linspace(0.0, np.pi, 33)
    for region, radius in (("gamma", CELL["alpha"]), ("cell", CELL["alpha0"])):
        u = post.BoundarySampler(m.mesh, region, theta)(m.gfu.components[2])
        ur, ut = s.deformation.displacement(np.full_like(theta, radius), theta)
        uz_ref, urho_ref = ur * np.cos(theta) - ut * np.sin(theta), ur * np.sin(theta) + ut * np.cos(theta)
        assert np.abs(u[:, 0] - uz_ref).max() < 1e-5 and np.abs(u[:, 1] - urho_ref).max() < 1e-5, region


def test_departure_from_the_mor_is_quadratic_for_V_and_both_surfaces_linear_for_p_c(small_eps):
    """V - V^(0) and the surfaces' departures from alpha_i e_r + eps u^(0) are O(eps^2) (observed
    order 2 +- 0.1, the seed's Fig 4.3b/4.8 slopes ~2).  The cell pressure is not: its first-order
    correction is O(eps) (slope 1 +- 0.1) -- the symmetry z -> -z with eps -> -eps maps the problem
    onto itself, so V(-eps) = V(eps) (no O(eps) term: V^(1) = 0) while p_c - (40 + dP+/2) is odd in
    eps; both identities are checked at eps = +-0.01."""
    m, theta, out = small_eps
    s = mor.solve(CELL["alpha"], alpha0=CELL["alpha0"], darcy=CELL["darcy"], slip=CELL["slip"], tol=1e-12)
    V0, pc0 = out[0.0][0], out[0.0][1]
    eps = np.array([0.005, 0.01, 0.02])
    dV, dpc, dout, din = [], [], [], []
    for e in eps:
        V, pc, _, o, i = out[e]
        dV.append(abs(V - V0))                                # eps = 0 on the same mesh: the MoR there
        dpc.append(abs(pc - pc0))
        ro, zo = s.deformed_surface(theta, e, warn=False)
        ri, zi = s.deformed_surface(theta, e, warn=False, which="inner")
        dout.append(np.sqrt(np.mean((o.z - zo) ** 2 + (o.rho - ro) ** 2)))
        din.append(np.sqrt(np.mean((i.z - zi) ** 2 + (i.rho - ri) ** 2)))
    assert _slope(eps, dV) == pytest.approx(2.0, abs=0.1), dV
    assert _slope(eps, dout) == pytest.approx(2.0, abs=0.1), dout
    assert _slope(eps, din) == pytest.approx(2.0, abs=0.1), din
    assert _slope(eps, dpc) == pytest.approx(1.0, abs=0.1), dpc
    # the symmetry: V even in eps, p_c - 40 - dP+/2 odd
    Vp, pcp, dPp = out[0.01][:3]
    Vm, pcm, dPm = out[-0.01][:3]
    assert abs(Vp - Vm) < 1e-3 * abs(Vp - V0)
    odd_p, odd_m = pcp - 40 - dPp / 2, pcm - 40 - dPm / 2
    assert abs(odd_p + odd_m) < 1e-3 * abs(odd_p)


def test_identities_along_the_continuation(small_eps):
    """Force balance (4.28), the cell's volume (4.18) (integrated another way than its constraint
    is written) and zero mean axial displacement (4.113) hold to rounding/quadrature at eps =
    0.02; the sampled cell surface encloses the sphere's volume to the contour's resolution."""
    m, theta, out = small_eps
    assert m.eps.Get() == pytest.approx(0.02)
    assert abs(post.axial_force(m)) / (6 * math.pi * CELL["alpha"]) < 1e-9
    assert post.cell_volume(m) == pytest.approx(post.cell_volume(m, 0.0), rel=1e-12)
    # (the order-3 curved mesh's own cell is the sphere to its geometric error)
    assert post.cell_volume(m, 0.0) == pytest.approx(4 / 3 * math.pi * CELL["alpha0"] ** 3, rel=1e-4)
    assert post.contour(out[0.02][4]).volume == pytest.approx(4 / 3 * math.pi * CELL["alpha0"] ** 3, rel=1e-4)
    assert abs(post.mean_axial_displacement(m)) < 1e-12


# ------------------------------------------------------------------ resolution
def test_order_convergence_of_V_p_c_and_A_r_and_the_estimate_bounds_the_error():
    """V, p_c and A_r at eps = 0.06 for orders 3..6 on one mesh: exponential in the order (the
    seed's Fig B.3 has slopes ~ -1 in element count with P2), and the refinement estimate of
    order k+1 from order k bounds its error against order 6."""
    res = Resolution(3, 0.5, 0.12, coated.half_length(1e-6, CELL["alpha"]), h_rear=0.08)
    theta = np.linspace(0.0, np.pi, 65)
    vals, prev = [], None
    for k in (3, 4, 5, 6):
        m = CoatedModel(*ARGS, Resolution(k, res.h, res.h_particle, res.half_length, res.h_rear),
                        mesh=None if prev is None else prev.mesh)
        if prev is None:
            m.solve_linear()
            m.attempt(0.06)
        else:
            m.load(prev)
            m.newton(0.06)
        prev = m
        vals.append((m.V, post.cell_pressure(m), post.aspect_ratio(post.surfaces(m, theta)[0])))
    vals = np.array(vals)
    d = np.abs(np.diff(vals, axis=0))
    assert d[-1, 0] < 1e-8 and d[-1, 1] < 1e-6 and d[-1, 2] < 1e-6, d
    # exponential in the order, at rates measured: V falls >= 10x per order; A_r (set by the
    # poles, where the axis's elements converge slowest) >= 4x per order; p_c (read through the far
    # field's pressure level, where the coarse tube mesh carries the decayed disturbance) >= 10x
    # over the two orders
    assert np.all(d[1:, 0] < d[:-1, 0] / 10) and np.all(d[1:, 2] < d[:-1, 2] / 4) and d[2, 1] < d[0, 1] / 10, d
    for k in range(2):                                        # the estimate of order k+1 bounds its error
        assert np.all(np.abs(vals[k + 1] - vals[3]) <= d[k]), (k, d)


# ------------------------------------------------------------------ the elastic particle as a limit
def test_impermeable_incompressible_coating_without_a_cell_is_the_elastic_particle():
    """kappa0 -> 0 with nu = 1/2 and alpha0 = 0: the poroelastic particle with no-slip-like
    Beavers-Joseph (gamma~ = gamma/sqrt(kappa0) -> inf) tends to the elastic particle of both
    fsi routes at the same eps, V and surface departing like sqrt(kappa0) (the slip length)."""
    eps, res = 0.05, Resolution(3, 0.5, 0.1, 3.0)
    theta = np.linspace(0.0, np.pi, 33)
    el = AleModel(0.6, res)
    el.solve_linear()
    el.attempt(eps)
    se = ale_post.surface(el, theta)
    darcy = np.array([1e-4, 1e-6, 1e-8])
    dV, dx = [], []
    for k0 in darcy:
        m = CoatedModel(0.6, 0.0, k0, 1.0, 0.5, res, mesh=el.mesh)
        m.solve_linear()
        m.attempt(eps)
        o, inner = post.surfaces(m, theta)
        assert inner is None
        dV.append(m.V - el.V)
        dx.append(np.max(np.hypot(o.z - se.z, o.rho - se.rho)))
    dV, dx = np.array(dV), np.array(dx)
    assert _slope(darcy, np.abs(dV)) == pytest.approx(0.5, abs=0.03), dV
    assert _slope(darcy, dx) == pytest.approx(0.5, abs=0.03), dx
    # the limit itself: extrapolating out the sqrt(kappa0) term leaves the discretisation level
    # (order 3: the two discrete models differ by a few 1e-6) ...
    limit = el.V + dV[-1] - (dV[-2] - dV[-1]) / (10 - 1)
    assert abs(limit - el.V) < 1e-5
    # ... and route B (no fluid mesh, bie + FE), when installed, is the same particle
    try:
        from fsi import coupled  # noqa: F401
    except ImportError:
        return
    assert abs(limit - fsi.solve(0.6, eps, route="coupled", tol=1e-7).V) < 1e-5


# ------------------------------------------------------------------ the solver
def test_solve_returns_the_coated_outputs_and_checks(monkeypatch):
    s = coated.solve(0.6, 0.03, alpha0=0.4, darcy=10**-2.5, slip=1.0, tol=1e-4, samples=33)
    assert s.converged and s.error_estimate <= 1e-4 and s.surface_error <= 1e-4
    assert s.resolution["order"] == s.resolution["estimate_from_order"] + 1
    assert s.inner is not None and s.inner.z.shape == (33,)
    assert s.cell_pressure == pytest.approx(s.prediction_cell_pressure, abs=0.1)
    assert s.aspect_ratio > 1.0                      # wider than long: the rear flattens (Fig 4.7)
    assert abs(s.checks["force_balance"]) < 1e-7 and abs(s.checks["cell_volume"]) < 1e-9
    assert s.validity.valid and s.validity.coating["darcy_ratio"] < 1          # Darcy length 0.056 < 0.2
    p = s.darcy_pressure(np.array([0.5, -0.5]), np.array([0.01, 0.01]))
    assert p[0] < p[1]                               # the Darcy pressure falls downstream
    dep = s.departures()
    assert dep["V"] < 1e-3 and set(dep) == {"V", "outer", "inner", "cell_pressure"}
    # fsi.solve hands a coated cell to fsi.coated
    monkeypatch.setattr(coated, "solve", lambda *a, **k: ("coated", a, k))
    assert fsi.solve(0.6, 0.03, alpha0=0.4, darcy=1e-3)[0] == "coated"
    with pytest.raises(ParameterError, match="force"):
        fsi.solve(0.6, 0.03, 1.0, alpha0=0.4, darcy=1e-3)


@pytest.mark.parametrize("kwargs,name", [
    (dict(alpha=1.0, eps=0.1, alpha0=0.4, darcy=1e-3), "alpha"),
    (dict(alpha=0.6, eps=0.1, alpha0=0.6, darcy=1e-3), "alpha0"),
    (dict(alpha=0.6, eps=0.0, alpha0=0.4, darcy=1e-3), "eps"),
    (dict(alpha=0.6, eps=float("inf"), alpha0=0.4, darcy=1e-3), "eps"),
    (dict(alpha=0.6, eps=0.1, alpha0=0.4, darcy=0.0), "darcy"),
    (dict(alpha=0.6, eps=0.1, alpha0=0.4, darcy=1e-3, slip=-1.0), "slip"),
    (dict(alpha=0.6, eps=0.1, alpha0=0.4, darcy=1e-3, poisson=0.6), "poisson"),
    (dict(alpha=0.6, eps=0.1, alpha0=0.4, darcy=1e-3, tol=0.5), "tol"),
])
def test_bad_input_names_the_parameter(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        coated.solve(**kwargs)


def test_continuation_failure_names_the_cause_and_keeps_the_last_converged_result():
    """Far past the rear's collapse (the seed's Fig 4.7c dimple) the continuation stops; the
    error names the cause and carries the last converged coated cell."""
    with pytest.raises(ContinuationError) as err, warnings.catch_warnings():
        warnings.simplefilter("ignore", ValidityWarning)
        coated.solve(0.6, 0.5, alpha0=0.4, darcy=10**-2.5, slip=1.0, tol=1e-3,
                     resolution=Resolution(3, 0.6, 0.12, 3.0), control=Ramp(max_step=0.1, min_step=0.03))
    e = err.value
    assert e.cause in ("newton", "inversion", "contact", "nonfinite")
    assert 0.05 < e.eps_reached < 0.5 and f"eps={e.eps_reached:.6g}" in str(e)
    last = e.last_converged
    assert isinstance(last, coated.CoatedSolution) and last.eps == pytest.approx(e.eps_reached)
    assert not last.converged and np.isfinite(last.V) and np.isfinite(last.cell_pressure)


# ------------------------------------------------------------------ bounded studies
@pytest.mark.slow
def test_large_gamma_the_mixed_form_continues_where_the_seeds_form_stops():
    """Appendix B.2.1: with the seed's (4.89) -- gamma~ times the slip substituted into the
    traction -- the continuation stops early once gamma is large (measured: gamma = 1e4 at eps
    0.06, 1e6 at 0.0075); with the tangential traction as an unknown it reaches eps = 0.09 at
    every gamma in about the iterations gamma = 1 takes, and gamma -> inf tends to slip = inf."""
    res = Resolution(3, 0.5, 0.1, coated.half_length(1e-5, CELL["alpha"]), h_rear=0.06)
    args = (CELL["alpha"], CELL["alpha0"], CELL["darcy"])
    penalty = CoatedModel(*args, 1e6, CELL["poisson"], res, beavers_joseph="penalty")
    penalty.solve_linear()
    with pytest.raises(ContinuationError):
        ramp(penalty.attempt, 0.03, start_state=penalty, control=Ramp(max_step=0.03, min_step=0.005))
    V, its = {}, {}
    for slip in (1.0, 1e6, math.inf):
        m = CoatedModel(*args, slip, CELL["poisson"], res, mesh=penalty.mesh)
        m.solve_linear()
        _, steps = ramp(m.attempt, 0.09, start_state=m, control=Ramp(max_step=0.03, min_step=0.005))
        V[slip], its[slip] = m.V, sum(s.iterations for s in steps)
        assert all(s.accepted for s in steps)
    assert its[1e6] <= 1.5 * its[1.0] and its[math.inf] <= 1.5 * its[1.0], its
    # no slip is the limit: gamma~ = 1.8e7 leaves a slip length 1/gamma~
    assert abs(V[1e6] - V[math.inf]) < 1e-5 * abs(V[1.0] - V[math.inf])


@pytest.mark.slow
def test_high_order_converges_far_faster_in_the_element_count_than_the_seeds_p2():
    """Fig B.3 (the seed: P2, slopes about -1 in the element count): at eps = 0.05, P2 and P4
    on three meshes against an order-6 solve on the finest; P2's slope is near the seed's and
    P4's at least twice as steep, with errors 100x smaller on the same mesh."""
    st = mesh_study(slips=(1.0,), eps=0.05, orders=(2, 4), scales=(1.6, 1.0, 0.6), reference=(6, 0.6))[0]
    for key in ("V", "aspect_ratio"):
        slopes = st.slopes(key)
        errs = st.errors(key)
        assert -2.5 < slopes[2] < -0.7, (key, slopes)
        assert slopes[4] < 2 * slopes[2], (key, slopes)
        assert np.all(errs[4][1] < errs[2][1] / 100), (key, errs)


def test_a_coating_thinner_than_its_darcy_length_is_flagged():
    """issue 10's range of the Darcy/Beavers-Joseph model (harmonic.coating_validity): sqrt(darcy)
    = 0.245 against a coating 0.2 thick -> valid = False with the reason, and a warning."""
    with pytest.warns(CoatingValidityWarning, match="Darcy length"):
        s = coated.solve(0.6, 0.01, alpha0=0.4, darcy=0.06, slip=1.0, tol=1e-3, samples=17)
    assert not s.validity.valid and "thickness" in s.validity.reasons[0]
    assert np.isfinite(s.V)


def test_a_sweep_over_gamma_restarts_from_its_previous_point_and_finds_the_same_cells():
    """coated_studies.sweep: each gamma starts from the last converged cell (same mesh); the
    last point equals an independent continuation from eps = 0, and V falls with gamma
    (less slip, more drag: the seed's Fig 4.2c)."""
    res = Resolution(3, 0.5, 0.12, 3.0)
    c = sweep("slip", [0.3, 1.0, 3.0], eps=0.03, res=res, samples=17)
    assert c.values == [0.3, 1.0, 3.0] and not c.stopped
    assert np.all(np.diff(c.V) < 0)
    m = CoatedModel(CELL["alpha"], CELL["alpha0"], CELL["darcy"], 3.0, CELL["poisson"], res)
    m.continue_to(0.03)
    assert m.V == pytest.approx(c.V[-1], abs=1e-10)
