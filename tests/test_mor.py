"""Method of reflections: inputs, convergence, the reflection loop, the reciprocal theorem."""

import math

import numpy as np
import pytest

from harmonic.exceptions import ConvergenceError, ParameterError
from mor import solve
from mor.modal import solve_modes

# ------------------------------------------------------------------ bad input


@pytest.mark.parametrize("alpha", [0.0, 1.0, -0.1, 1.5, math.nan, math.inf, "x"])
def test_alpha_outside_unit_interval(alpha):
    with pytest.raises(ParameterError, match="alpha"):
        solve(alpha)


@pytest.mark.parametrize("tol", [0.0, -1e-3, 0.2, math.nan])
def test_tol_range(tol):
    with pytest.raises(ParameterError, match=r"tol.*\(0, 0\.1\]"):
        solve(0.5, tol=tol)


@pytest.mark.parametrize("kw", [{"force": math.nan}, {"force": math.inf}, {"velocity": math.nan},
                                {"modes": 0}, {"modes": 2.5}, {"strategy": "x"},
                                {"reflection_rule": "y"}, {"force": 1.0, "velocity": 1.0}])
def test_other_bad_inputs(kw):
    with pytest.raises(ParameterError):
        solve(0.5, **kw)


def test_unreachable_tolerance_raises_or_flags():
    with pytest.raises(ConvergenceError) as info:
        solve(0.999, tol=1e-14)
    assert info.value.estimate > 1e-14 and math.isfinite(info.value.estimate)
    s = solve(0.999, tol=1e-14, allow_unconverged=True)
    assert s.converged is False and s.error_estimate == info.value.estimate


# ------------------------------------------------------------------ accuracy and convergence


@pytest.mark.parametrize("alpha,tol", [(0.3, 1e-10), (0.6, 1e-10), (0.9, 1e-10), (0.99, 1e-8)])
def test_accuracy_target_confirmed_by_finer_solve(alpha, tol):
    s = solve(alpha, tol=tol)
    fine = solve_modes(alpha, min(160, s.modes + 30))
    actual = max(abs(s.K / fine.K - 1), abs(s.D / fine.D - 1))
    assert s.converged and s.error_estimate <= tol
    assert actual <= max(s.error_estimate, 1e-13)


@pytest.mark.parametrize("alpha", [0.6, 0.9, 0.99])
def test_exponential_convergence_in_modes(alpha):
    """Error of K, D against a converged reference falls geometrically in N, at least at
    0.8 x the rate exp(-5.3 N sqrt(1 - alpha)) of docs/wall_operator.md, and a straight line in
    log(error) vs N fits (exponential, not algebraic)."""
    ref = solve_modes(alpha, 150)
    Ns = np.arange(2, 140, 1 if alpha < 0.95 else 4)
    errs = []
    for N in Ns:
        m = solve_modes(alpha, int(N))
        errs.append(max(abs(m.K / ref.K - 1), abs(m.D / ref.D - 1)))
    errs = np.array(errs)
    floor = max(float(np.median(errs[-8:])), 1e-16)   # rounding floor of the comparison
    sel = (errs < 1e-3) & (errs > 30 * floor)
    assert sel.sum() >= 3
    slope, icpt = np.polyfit(Ns[sel], np.log(errs[sel]), 1)
    assert -slope > 0.8 * 5.3 * math.sqrt(1 - alpha)
    fit = slope * Ns[sel] + icpt
    assert np.abs(fit - np.log(errs[sel])).max() < 2.5  # within a factor ~12 of a pure exponential


@pytest.mark.parametrize("alpha", [0.3, 0.6])
def test_reflection_loop_converges_to_direct_solve(alpha):
    d = solve(alpha, tol=1e-10)
    r = solve(alpha, tol=1e-10, strategy="reflections")
    assert r.strategy == "reflections" and r.reflection_info.complete
    assert abs(r.K / d.K - 1) < 1e-9 and abs(r.D / d.D - 1) < 1e-9
    # the eigen-decomposition count agrees with the loop that actually ran
    assert abs(r.reflections - d.reflections) <= 4
    # row 0 is the unbounded solution; partial sums approach the limit geometrically
    c = r.contributions
    err = np.abs(np.cumsum(c[:, 1]) - d.K)
    q = np.median(err[11:-1] / err[10:-2])
    assert abs(q - d.reflection_rate) < 0.02


def test_seed_stopping_rule_stops_early_near_contact():
    """A.4's rule (latest contribution < tol x total) ignores the geometric tail: at
    alpha = 0.8 it stops while the partial sum is still far from the limit."""
    d = solve(0.8, tol=1e-5)
    seed = solve(0.8, tol=1e-5, strategy="reflections", reflection_rule="seed", allow_unconverged=True)
    tail = solve(0.8, tol=1e-5, strategy="reflections")
    assert abs(seed.K / d.K - 1) > 1e-4
    assert abs(tail.K / d.K - 1) < 1e-5
    assert seed.reflections < tail.reflections


def test_reflection_cap_raises():
    with pytest.raises(ConvergenceError, match="reflections"):
        solve(0.9, tol=1e-10, strategy="reflections", max_reflections=50)


# ------------------------------------------------------------------ physics identities


@pytest.mark.parametrize("alpha", [0.2, 0.6, 0.9])
def test_reciprocal_theorem_D_over_K(alpha):
    """docs/bie.md: D/K = int (1 - rho^2) f_z dS / int f_z dS with f the traction of the
    translation problem -- an identity between the two unit problems."""
    s = solve(alpha, tol=1e-12)
    force, weighted = s.problem.T.axial_moments(alpha)
    assert abs(weighted / force - s.D / s.K) < 1e-10 * s.D / s.K


@pytest.mark.parametrize("alpha", [0.3, 0.6])
def test_extra_pressure_drop_from_far_field_pressure(alpha):
    """(4.5) directly: p(-Z) - p(Z) - 8Z of the full flow far up- and downstream (the
    disturbance decays like exp(-4.47 |z|)), against the reciprocal-theorem value."""
    s = solve(alpha, force=12.0, tol=1e-12)
    Z = 7.0
    f = s.fields(np.array([0.0, 0.5, 0.9]), np.array([-Z, Z]), grid=True)
    drop = f["p"][:, 0] - f["p"][:, 1] - 8 * Z
    assert np.abs(drop - s.dP_extra).max() < 1e-9 * max(1.0, abs(s.dP_extra))


def test_velocity_with_body_force_against_bie_and_the_inverse_problem():
    """V under a body force against the independent route (bie), within both estimates; the
    inverse problem returns the force."""
    import bie

    s = solve(0.7, force=-25.0, tol=1e-10)
    b = bie.solve(0.7, force=-25.0, tol=1e-10)
    scale = abs(s.V_hat) + abs(s.V_tilde)
    assert abs(s.V - b.V) <= 2 * (s.error_estimate + b.error_estimate) * scale + 1e-13
    inv = solve(0.7, velocity=s.V, tol=1e-10)
    assert inv.force == pytest.approx(-25.0, rel=1e-10)


@pytest.mark.parametrize("alpha,coat", [(0.05, None), (0.8, None), (0.9, None), (0.95, None),
                                        (0.6, (0.4, 10**-2.5, 1.0)), (0.8, (0.5, 1e-3, 10.0))])
def test_reflection_tail_rule_bounds_the_truncation_across_the_range(alpha, coat):
    """The loop's stopping rule (the geometric tail) bounds the error of the truncated sums
    against the direct solve, from small spheres to near contact (rate 0.999) and coated cells."""
    kw = {} if coat is None else dict(alpha0=coat[0], darcy=coat[1], slip=coat[2])
    d = solve(alpha, tol=1e-12, **kw)
    r = solve(alpha, tol=1e-8, strategy="reflections", **kw)
    err = max(abs(r.K / d.K - 1), abs(r.D / d.D - 1))
    assert r.converged and r.error_estimate <= 1e-8
    assert err <= r.error_estimate * (1 + 1e-6) + 2 * d.error_estimate


def test_free_particle_traction_balances_body_force():
    s = solve(0.5, force=40.0)
    Fz, _ = s.tractions().axial_moments(0.5)
    assert Fz == pytest.approx(-4 / 3 * math.pi * 0.5**3 * 40.0, rel=1e-10)


@pytest.mark.parametrize("alpha", [0.5, 0.9])
def test_residuals(alpha):
    s = solve(alpha, tol=1e-10)
    assert s.residual_sphere < 1e-10
    assert s.residual_wall < 1e-9


def test_pressure_gauge_and_fore_aft_symmetry():
    """p = 0 on z = 0 (the seed's gauge, p(z=0, rho=1) = 0), p odd and u_z even in z."""
    s = solve(0.6, force=-39.3)
    rho = np.array([0.7, 0.85, 1.0])
    z = np.array([-1.3, -0.4, 0.0, 0.4, 1.3])
    f = s.fields(rho, z, grid=True)
    assert np.abs(f["p"][:, 2]).max() < 1e-12
    np.testing.assert_allclose(f["p"], -f["p"][:, ::-1], atol=1e-11)
    np.testing.assert_allclose(f["u_z"], f["u_z"][:, ::-1], atol=1e-12)
    np.testing.assert_allclose(f["u_rho"], -f["u_rho"][:, ::-1], atol=1e-12)


def test_fields_frames_and_boundary_values():
    s = solve(0.6, force=10.0)
    z = np.linspace(-2, 2, 9)
    lab = s.fields(np.ones_like(z), z)
    part = s.fields(np.ones_like(z), z, frame="particle")
    assert np.abs(lab["u_z"]).max() < 1e-10 and np.abs(lab["u_rho"]).max() < 1e-10
    np.testing.assert_allclose(part["u_z"], -s.V, atol=1e-10)
    # on the sphere (just outside) the particle-frame velocity vanishes
    th = np.linspace(0.1, 3.0, 7)
    r = 0.6 * (1 + 1e-9)
    near = s.fields(r * np.sin(th), r * np.cos(th), frame="particle")
    assert np.abs(near["u_z"]).max() < 1e-7 and np.abs(near["u_rho"]).max() < 1e-7
    # far away the flow is Poiseuille (the disturbance decays like exp(-4.47 |z|))
    far = s.fields(np.array([0.0, 0.5]), np.array([6.0, -6.0]), grid=True)
    np.testing.assert_allclose(far["u_z"], [[1.0, 1.0], [0.75, 0.75]], atol=1e-9)
    with pytest.raises(ParameterError):
        s.fields(np.array([1.2]), np.array([0.0]))


def test_stokes_equations_hold_in_the_fluid():
    """Finite differences of the evaluated field: div u = 0 and grad p = lap u."""
    s = solve(0.5, force=5.0)
    h = 1e-3
    rho0, z0 = 0.75, 0.3
    off = np.array([-2, -1, 0, 1, 2]) * h
    f = s.fields(rho0 + off, z0 + off, grid=True)  # f[i, j] at (rho0 + off_i, z0 + off_j)
    w1 = np.array([1, -8, 0, 8, -1]) / (12 * h)
    w2 = np.array([-1, 16, -30, 16, -1]) / (12 * h * h)

    def d(arr, axis, w):
        return (np.tensordot(w, arr, axes=(0, axis)))

    ur, uz, p = f["u_rho"], f["u_z"], f["p"]
    div = d(ur[:, 2], 0, w1) + ur[2, 2] / rho0 + d(uz[2, :], 0, w1)
    assert abs(div) < 1e-7
    lap = lambda u: d(u[:, 2], 0, w2) + d(u[:, 2], 0, w1) / rho0 + d(u[2, :], 0, w2)  # noqa: E731
    assert abs(d(p[2, :], 0, w1) - lap(uz)) < 1e-5
    assert abs(d(p[:, 2], 0, w1) - (lap(ur) - ur[2, 2] / rho0**2)) < 1e-5


def test_stream_function_consistent_with_velocity():
    s = solve(0.6, force=-39.3)
    h = 1e-5
    rho, z = np.array([0.7 - h, 0.7 + h]), np.array([0.5 - h, 0.5 + h])
    f = s.fields(rho, z, grid=True)
    c = s.fields(np.array([0.7]), np.array([0.5]))
    dpsi_drho = (f["psi"][1, 0] + f["psi"][1, 1] - f["psi"][0, 0] - f["psi"][0, 1]) / (4 * h)
    dpsi_dz = (f["psi"][0, 1] + f["psi"][1, 1] - f["psi"][0, 0] - f["psi"][1, 0]) / (4 * h)
    assert dpsi_drho / 0.7 == pytest.approx(c["u_z"][0], abs=1e-8)
    assert -dpsi_dz / 0.7 == pytest.approx(c["u_rho"][0], abs=1e-8)


def test_grid_path_equals_pointwise_path():
    s = solve(0.4)
    rho = np.array([0.0, 0.45, 0.9])
    z = np.array([-1.0, 0.2, 3.0])
    g = s.fields(rho, z, grid=True)
    R, Z = np.meshgrid(rho, z, indexing="ij")
    p = s.fields(R, Z)
    for key in g:
        np.testing.assert_allclose(g[key], p[key], rtol=1e-12, atol=1e-13)


def test_timing_fields_in_result():
    s = solve(0.6)
    assert s.elapsed_s > 0 and s.modes >= 3 and s.condition >= 1
