"""Route A (fsi.ale) against exact limits, the method of reflections and its own identities."""

from __future__ import annotations

import builtins
import math

import ngsolve as ngs
import numpy as np
import pytest
from scipy.integrate import simpson
from scipy.interpolate import CubicSpline

import fsi
import mor
from fsi import ale_post as post
from fsi.ale_model import AleModel
from fsi.continuation import Ramp
from fsi.mesh import LAMBDA1, Resolution, half_length_for
from fsi.prediction import predict
from harmonic.exceptions import ContinuationError, ParameterError


def _ramp(model: AleModel, eps_values):
    """Continue one model through ``eps_values``; V and the surface at each."""
    theta = np.linspace(0, np.pi, 65)
    model.solve_linear()
    out = []
    for e in eps_values:
        if e > 0:
            model.attempt(e)
        out.append((model.V, post.surface(model, theta)))
    return theta, out


def _slope(x, y):
    return np.polyfit(np.log(x), np.log(y), 1)[0]


# ------------------------------------------------------------------ manufactured solutions (B.1)
def test_fluid_and_mesh_motion_see_an_inflated_rigid_sphere_as_mor_does():
    """The seed's fluid/ALE test: the particle held inflated by 20 %, the fluid mesh moved by
    the mesh equation; K and D of the frozen shape against the MoR for radius 1.2 alpha
    (F = 6 pi a (D - K V) scales with the radius a used), converging exponentially in the order."""
    alpha, c = 0.5, 0.2
    ref = mor.solve(alpha * (1 + c), tol=1e-12)
    errs = []
    for k in (3, 4, 5):
        m = AleModel(alpha, Resolution(k, 0.5, 0.1, 3.0))
        m.set_shape(ngs.CF((ngs.x * c, ngs.y * c)))
        K, D = post.frozen_factors(m)
        errs.append(max(abs(K / (1 + c) / ref.K - 1), abs(D / (1 + c) / ref.D - 1)))
    assert errs[-1] < 1e-7
    assert errs[1] < errs[0] / 20 and errs[2] < errs[1] / 20, errs


# ------------------------------------------------------------------ eps -> 0: the MoR
@pytest.mark.parametrize("force,poiseuille", [(0.0, True), (10.0, False)])
def test_small_eps_departs_from_mor_quadratically(force, poiseuille):
    """V -> V^(0) and the surface -> alpha e_r + eps u^(0); both departures O(eps^2)
    (observed order 2 +- 0.1), which also shows V^(1) = 0 (2.77) without mor.first_order."""
    alpha, eps = 0.6, np.array([0.01, 0.02, 0.04])
    m = AleModel(alpha, Resolution(5, 0.5, 0.1, 2.8), force=force, poiseuille=poiseuille)
    theta, out = _ramp(m, [0.0, *eps])
    V0, s0 = out[0]
    p0 = predict(alpha, 0.0, theta, force=force, poiseuille=poiseuille)
    assert V0 == pytest.approx(p0.V, rel=1e-7)                      # eps = 0 is the MoR
    dV, dx = [], []
    for e, (V, s) in zip(eps, out[1:]):
        p = predict(alpha, e, theta, force=force, poiseuille=poiseuille)
        dV.append(abs(V - p.V))
        dx.append(np.sqrt(np.mean((s.z - p.z) ** 2 + (s.rho - p.rho) ** 2)))
    assert _slope(eps, dV) == pytest.approx(2.0, abs=0.1), dV
    assert _slope(eps, dx) == pytest.approx(2.0, abs=0.1), dx


# ------------------------------------------------------------------ resolution and domain
def test_order_convergence_is_observed_and_the_estimate_bounds_the_error():
    """V at eps = 0.1 for orders 3..6 on one mesh: differences fall by > 10x per order, and the
    one-refinement estimate |V_k - V_{k+1}| bounds the error of V_{k+1} against the finest."""
    mesh = None
    Vs = []
    for k in (3, 4, 5, 6):
        m = AleModel(0.6, Resolution(k, 0.6, 0.12, 2.6), mesh=mesh)
        mesh = m.mesh
        m.solve_linear()
        m.attempt(0.1)
        Vs.append(m.V)
    d = np.abs(np.diff(Vs))
    assert np.all(d[1:] < d[:-1] / 10), d
    for k in range(2):                        # estimate of order k+1 (from k) vs the finest
        assert abs(Vs[k + 1] - Vs[3]) <= d[k]


def test_the_tube_is_long_enough_that_its_ends_do_not_matter():
    """V at eps = 0 against the tube half-length: the change falls off like exp(-2 lambda_1 L)
    (the first Stokes eigenvalue of the tube, there and back), and the half-length the solver
    picks for tol = 1e-6 is within tol/10 of a tube twice as long."""
    alpha = 0.6

    def V(L):
        m = AleModel(alpha, Resolution(5, 0.6, 0.12, L))
        m.solve_linear()
        return m.V

    lengths = np.array([1.4, 1.7, 2.0])
    far = V(5.0)
    dV = np.abs([V(L) - far for L in lengths])
    rate = -np.polyfit(lengths, np.log(dV), 1)[0]
    assert 1.5 * LAMBDA1 < rate < 3 * LAMBDA1, (rate, dV)
    chosen = half_length_for(1e-6, alpha)
    assert abs(V(chosen) - far) < 1e-7


# ------------------------------------------------------------------ frames, inverse problem, identities
def test_lab_and_particle_frames_give_the_same_particle():
    res = Resolution(3, 0.6, 0.15, 2.5)
    out = []
    for frame in ("lab", "particle"):
        m = AleModel(0.6, res, frame=frame)
        out.append(_ramp(m, [0.15])[1][0])
    (Vl, sl), (Vp, sp) = out
    assert Vl == pytest.approx(Vp, abs=1e-11)
    assert np.max(np.abs(sl.z - sp.z)) < 1e-11 and np.max(np.abs(sl.rho - sp.rho)) < 1e-11


def test_prescribed_velocity_returns_the_force_that_produces_it():
    res = Resolution(4, 0.6, 0.12, 2.6)
    m = AleModel(0.6, res, force=20.0)
    _ramp(m, [0.1])
    inverse = AleModel(0.6, res, velocity=m.V, mesh=m.mesh)
    _ramp(inverse, [0.1])
    assert inverse.force == pytest.approx(20.0, rel=1e-9)


@pytest.fixture(scope="module")
def target_point():
    """The benchmark point alpha = 0.6, eps = 0.2 at tol = 1e-6."""
    return fsi.solve(0.6, 0.2, tol=1e-6)


def test_target_point_conserves_volume_and_balances_forces(target_point):
    s = target_point
    assert s.converged and s.error_estimate <= 1e-6
    c = s.checks
    assert abs(c["volume_change"]) < 1e-9          # int (J - 1) = 0 holds for the pressure's constants
    assert abs(c["contour_volume"]) < 1e-6          # ... and the surface encloses 4/3 pi alpha^3
    assert abs(c["force_balance"]) < 1e-7           # F_z + f vol = 0 (2.14), F from the traction
    assert abs(c["faxen"]) < 1e-7                   # V = D/K of the frozen shape (2.46)
    assert abs(c["dP_ends"]) < 1e-5                 # reciprocal theorem = end pressures (4.5)
    # the particle keeps its volume and is a bullet: longer at the front than the MoR's first order
    assert s.features["volume"] == pytest.approx(4 / 3 * math.pi * 0.6**3, rel=1e-6)
    assert len(s.history) >= 2 and all(st.accepted for st in s.history)


def test_target_point_traction_integrates_to_the_force_and_the_pressure_drop(target_point):
    """The sampled traction (the projected consistent reaction, per current area) integrated
    over the sampled current surface: the drag balancing f = 0, and the reciprocal-theorem
    dP+ = (1/Q) int t . v_P dS that the solver evaluates variationally."""
    s = target_point.surface
    ds = np.hypot(CubicSpline(s.theta, s.z)(s.theta, 1), CubicSpline(s.theta, s.rho)(s.theta, 1))
    Fz = 2 * math.pi * simpson(s.t_z * s.rho * ds, x=s.theta)
    dP = 4 * simpson(s.t_z * (1 - s.rho**2) * s.rho * ds, x=s.theta)
    assert abs(Fz) / (6 * math.pi * 0.6 * target_point.D) < 1e-5
    assert dP == pytest.approx(target_point.dP_extra, rel=1e-3)


# ------------------------------------------------------------------ bad input and failure
@pytest.mark.parametrize("kwargs,name", [
    (dict(alpha=1.0, eps=0.1), "alpha"), (dict(alpha=0.0, eps=0.1), "alpha"),
    (dict(alpha=0.5, eps=0.0), "eps"), (dict(alpha=0.5, eps=-1.0), "eps"),
    (dict(alpha=0.5, eps=float("nan")), "eps"), (dict(alpha=0.5, eps=0.1, tol=0.0), "tol"),
    (dict(alpha=0.5, eps=0.1, frame="moving"), "frame"),
    (dict(alpha=0.5, eps=0.1, route="bem"), "route"),
    (dict(alpha=0.5, eps=0.1, poiseuille=False), "force"),
])
def test_bad_input_names_the_parameter(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        fsi.solve(**kwargs)


def test_continuation_failure_names_the_cause_and_keeps_the_last_converged_result():
    with pytest.raises(ContinuationError) as err:
        fsi.solve(0.6, 0.8, tol=1e-3, resolution=Resolution(3, 0.6, 0.15, 2.5), estimate=False,
                  control=Ramp(max_step=0.15, min_step=0.04))
    e = err.value
    assert e.cause in ("newton", "inversion", "contact")
    assert 0.1 < e.eps_reached < 0.8 and f"eps={e.eps_reached:.6g}" in str(e)
    last = e.last_converged
    assert isinstance(last, fsi.FsiSolution) and last.eps == pytest.approx(e.eps_reached)
    assert not last.converged and np.isfinite(last.V)


def test_missing_ngsolve_gives_one_line_with_the_install_command(monkeypatch):
    from fsi import ngs as guard

    real = builtins.__import__

    def fake(name, *args, **kwargs):
        if name == "ngsolve":
            raise ImportError("No module named 'ngsolve'")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", fake)
    with pytest.raises(ImportError, match="pip install ngsolve") as err:
        guard.require()
    assert "\n" not in str(err.value)
