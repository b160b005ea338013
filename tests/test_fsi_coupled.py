"""fsi.coupled (route B, bie + NGSolve): the eps -> 0 limit against the method of reflections
(V -> V^(0), surface -> alpha e_r + eps u^(0), departures O(eps^2)), incompressibility, force
balance, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("ngsolve")

import fsi.coupled as fc  # noqa: E402
import mor  # noqa: E402
from fsi.continuation import Ramp  # noqa: E402
from fsi.coupled import CoupledSolver, Resolution, solve  # noqa: E402
from fsi.result import FsiSolution  # noqa: E402
from harmonic.exceptions import ContinuationError, ParameterError  # noqa: E402

ALPHA = 0.6


@pytest.fixture(scope="module")
def ramp():
    s = CoupledSolver(ALPHA, res=Resolution())
    x0 = s.fixed_point(0.0, np.zeros(2 * s.M)).x
    states = {e: s.fixed_point(e, x0) for e in (0.0125, 0.025, 0.05)}
    return s, x0, states


def test_eps_zero_is_the_method_of_reflections(ramp):
    s, x0, _ = ramp
    st = s.fixed_point(0.0, x0)
    m = mor.solve(ALPHA, tol=1e-12)
    assert st.V == pytest.approx(m.V, rel=1e-10)
    th = np.linspace(0.1, 3.0, 7)
    ur, ut = m.deformation.surface_displacement(th)
    dd, ee = x0[: s.M], x0[s.M:]
    k = np.arange(s.M)
    uz = np.cos(np.outer(th, k)) @ dd
    urho = np.sin(np.outer(th, k + 1)) @ ee
    # the leading-order displacement of (2.70): pinned at zero mean axial displacement (2.100)
    assert np.allclose(uz, ur * np.cos(th) - ut * np.sin(th), atol=1e-6)
    assert np.allclose(urho, ur * np.sin(th) + ut * np.cos(th), atol=1e-6)


def test_departures_from_the_mor_are_second_order(ramp):
    s, _, states = ramp
    m = mor.solve(ALPHA, tol=1e-12)
    th = np.linspace(0.0, math.pi, 101)
    ur, ut = m.deformation.surface_displacement(th)
    eps = np.array(sorted(states))
    dV, dx = [], []
    for e in eps:
        st = states[e]
        rho, z = st.curve.point(th)
        zm = ALPHA * np.cos(th) + e * (ur * np.cos(th) - ut * np.sin(th))
        rm = ALPHA * np.sin(th) + e * (ur * np.sin(th) + ut * np.cos(th))
        dV.append(abs(st.V - m.V))
        dx.append(np.max(np.hypot(z - zm, rho - rm)))
    for dep in (dV, dx):
        order = np.polyfit(np.log(eps), np.log(dep), 1)[0]
        assert abs(order - 2.0) < 0.1, (dep, order)
    assert states[eps[-1]].V < m.V  # the seed: V falls with eps at alpha <= 0.6 (Fig 2.4a)


def test_incompressibility_and_force_balance(ramp):
    s, _, states = ramp
    st = states[0.05]
    assert abs(st.volume / s.solid.volume(0.0) - 1) < 1e-9
    assert abs(st.curve.volume / (4 / 3 * math.pi * ALPHA**3) - 1) < 1e-8
    # the multiplier of the pinned mean displacement is the net axial load per volume
    assert abs(st.multiplier) < 1e-6
    d = st.curve
    assert d.alpha > ALPHA  # bulges toward the wall at alpha = 0.6 (Fig 2.4b)


def test_solve_converged_point_and_bad_input():
    r = solve(ALPHA, 0.1, tol=1e-8, surface_tol=1e-5)
    # converged as in route A: V and the surface each within their tolerance (harmonic.refine)
    assert r.converged and r.route == "coupled" and r.error_estimate <= 1e-8 and r.surface_error <= 1e-5
    assert r.resolution["order"] > Resolution().order  # the refined level is returned
    assert abs(r.checks["volume_change"]) < 1e-9
    dv, dx = r.departure()
    assert dv < 1e-3 and dx < 5e-3
    with pytest.raises(ParameterError, match="eps"):
        solve(ALPHA, 0.0)
    with pytest.raises(ParameterError, match="alpha"):
        solve(1.2, 0.1)


def test_the_two_routes_agree():
    """Route A (the monolithic ALE model, a fluid mesh) against route B (no fluid mesh)."""
    import fsi

    a = fsi.solve(ALPHA, 0.2, route="ale")
    b = fsi.solve(ALPHA, 0.2, route="coupled", tol=1e-7, surface_tol=1e-5, samples=a.surface.theta.size)
    assert np.allclose(a.surface.theta, b.surface.theta, rtol=0, atol=1e-15)  # the same material points
    dV = abs(a.V / b.V - 1)
    dx = np.max(np.hypot(a.surface.z - b.surface.z, a.surface.rho - b.surface.rho))
    assert a.converged and b.converged and dV < 1e-6 and dx < 1e-5
    # each route's estimate bounds its own error, so their sum bounds the difference
    assert dV <= a.error_estimate + b.error_estimate and dx <= a.surface_error + b.surface_error


def test_continuation_failure_carries_the_last_converged_solution(monkeypatch):
    """A shape that reaches the wall stops the ramp with one ContinuationError naming the cause
    and the last eps reached, carrying the FsiSolution there.  The contact threshold is moved in
    to rho = 1.005 alpha so that the particle, which bulges towards the wall at alpha = 0.6
    (Fig 2.4b), reaches it at a small eps."""
    monkeypatch.setattr(fc, "CONTACT_GAP", 1.0 - 1.005 * ALPHA)
    with pytest.raises(ContinuationError) as info:
        solve(ALPHA, 0.3, control=Ramp(max_step=0.05, min_step=0.005))
    err, last = info.value, info.value.last_converged
    assert err.cause == "contact" and 0.0 < err.eps_reached < 0.3
    assert f"stopped at eps={err.eps_reached:.6g}" in str(err) and "reaches the wall" in str(err)
    assert isinstance(last, FsiSolution) and last.route == "coupled" and not last.converged
    assert last.eps == err.eps_reached and ALPHA < last.surface.rho.max() < 1.005 * ALPHA
    assert last.checks["interface_residual"] <= 1e-9 and 0.5 < last.checks["min_stretch"] < 1.0


@pytest.mark.slow
def test_the_ramp_stops_only_past_the_surface_instability():
    """At alpha = 0.6 route B continues until the particle's surface is compressed beyond the
    linear instability of a neo-Hookean surface (principal stretch 0.544, Biot), where the
    interface Jacobian becomes singular: the steady, smooth solution is lost (a fold), named in
    the error, with the last converged FsiSolution."""
    with pytest.raises(ContinuationError) as info:
        solve(ALPHA, 0.8, control=Ramp(max_step=0.2, min_step=0.005))
    err, last = info.value, info.value.last_converged
    assert err.cause == "newton" and "smallest principal stretch" in str(err)
    assert isinstance(last, FsiSolution) and last.eps == err.eps_reached
    assert last.checks["min_stretch"] < 0.544
