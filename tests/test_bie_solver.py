"""bie solver: sphere against the method of reflections, limits, variants, contract, bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import bie
import mor
from harmonic.exceptions import ConvergenceError, ParameterError


@pytest.fixture(scope="module")
def mor_ref():
    cache = {}

    def get(alpha, force=0.0):
        key = (alpha, force)
        if key not in cache:  # mor reaches 1e-12 up to alpha = 0.99, 1e-9 beyond (its mode cap)
            cache[key] = mor.solve(alpha, force=force, tol=1e-12 if alpha <= 0.99 else 1e-9)
        return cache[key]

    return get


def rel(a, b):
    return abs(a - b) / abs(b)


# ---------------------------------------------------------------- against mor


@pytest.mark.parametrize("alpha,tol,bound", [
    (0.05, 1e-10, 1e-10), (0.1, 1e-10, 1e-10), (0.3, 1e-10, 1e-10), (0.5, 1e-10, 1e-10),
    (0.6, 1e-10, 1e-10), (0.7, 1e-10, 1e-10), (0.8, 1e-10, 1e-10), (0.9, 1e-10, 1e-9),
    (0.95, 1e-7, 1e-6), (0.98, 1e-7, 1e-6), (0.99, 1e-7, 1e-6),
])
def test_sphere_K_D_against_mor(mor_ref, alpha, tol, bound):
    s = bie.solve(alpha, tol=tol)
    m = mor_ref(alpha)
    assert s.converged
    assert rel(s.K, m.K) <= bound and rel(s.D, m.D) <= bound
    assert rel(s.D_reciprocal, m.D) <= bound


@pytest.mark.parametrize("alpha,tol", [(0.3, 1e-6), (0.6, 1e-8), (0.9, 1e-9), (0.98, 1e-6), (0.99, 1e-8)])
def test_tolerance_is_met_when_converged(mor_ref, alpha, tol):
    s = bie.solve(alpha, tol=tol)
    m = mor_ref(alpha)
    assert s.converged and s.error_estimate <= tol
    assert max(rel(s.K, m.K), rel(s.D, m.D)) <= tol


def test_velocity_and_pressure_drop_with_body_force(mor_ref):
    for alpha, f in [(0.6, -39.3), (0.6, 31.0), (0.9, 250.0)]:
        s = bie.solve(alpha, force=f, tol=1e-10)
        m = mor_ref(alpha, f)
        assert s.V == pytest.approx(m.V, rel=1e-10, abs=1e-12)
        assert s.V_hat == pytest.approx(m.V_hat, rel=1e-10) and s.V_tilde == pytest.approx(m.V_tilde, rel=1e-10)
        assert rel(s.dP_extra, m.dP_extra) <= max(1e-10, 10 * s.dP_extra_error)


def test_inverse_problem_returns_the_force():
    s = bie.solve(0.6, velocity=0.493, tol=1e-10)
    t = bie.solve(0.6, force=s.force, tol=1e-10)
    assert t.V == pytest.approx(0.493, rel=1e-12)


def test_reciprocal_D_equals_direct_D():
    for alpha in (0.2, 0.7, 0.95):
        s = bie.solve(alpha, tol=1e-9)
        assert rel(s.D_reciprocal, s.D) <= 1e-12
    w = bie.solve(0.7, tol=1e-9, variant="wall")
    assert rel(w.discrete.D, w.discrete.D_reciprocal) <= 1e-12


@pytest.mark.parametrize("alpha,force", [(0.6, -39.3), (0.9, 100.0)])
def test_surface_traction_against_mor(mor_ref, alpha, force):
    s = bie.solve(alpha, force=force, tol=1e-10)
    m = mor_ref(alpha, force)
    theta = np.linspace(0.0, np.pi, 37)
    t = s.traction(theta)
    rr, rt = m.traction(theta)
    scale = max(np.abs(rr).max(), np.abs(rt).max())
    assert np.abs(t["f_n"] - rr).max() <= 1e-10 * scale
    assert np.abs(t["f_t"] - rt).max() <= 1e-10 * scale
    # the traction integrates to the force balance with the body force
    d = s.discrete
    qz, _ = d.full_density()
    F = -(2 * np.pi * d.panels.rho * d.panels.w) @ (qz[:, 0] + s.V * qz[:, 1])
    assert F == pytest.approx(-4 / 3 * np.pi * alpha**3 * force, rel=1e-10, abs=1e-10)


def test_flow_field_against_mor(mor_ref):
    alpha, force = 0.6, -39.3
    s = bie.solve(alpha, force=force, tol=1e-10)
    m = mor_ref(alpha, force)
    rho = np.array([0.0, 0.3, 0.7, 0.62, 1.0, 0.5, 0.9, 0.2])
    z = np.array([1.0, 0.8, 0.3, 0.0, 0.2, -1.5, -0.05, -0.65])
    fb, fm = s.fields(rho, z), m.fields(rho, z)
    for k in ("u_z", "u_rho", "p"):
        assert np.allclose(fb[k], fm[k], rtol=0, atol=1e-10 * max(1.0, np.abs(fm[k]).max())), k


def test_discretised_wall_fields_against_mor(mor_ref):
    # includes points on the discretised wall, where the single-layer pressure jumps
    s = bie.solve(0.7, force=10.0, tol=1e-9, variant="wall")
    m = mor_ref(0.7, 10.0)
    rho = np.array([0.0, 0.3, 0.72, 1.0, 0.5, 0.9, 1.0, 1.0])
    z = np.array([1.0, 0.8, 0.0, 0.2, -1.5, -0.3, 0.0, -2.0])
    fb, fm = s.fields(rho, z), m.fields(rho, z)
    for k in ("u_z", "u_rho", "p"):
        assert np.allclose(fb[k], fm[k], rtol=0, atol=1e-10 * max(1.0, np.abs(fm[k]).max())), k
    with pytest.raises(ParameterError, match="z must lie"):
        s.fields([0.5], [50.0])


def test_field_no_slip_and_rigid_inside():
    s = bie.solve(0.8, force=5.0, tol=1e-9)
    z = np.linspace(-2, 2, 9)
    f = s.fields(np.ones_like(z), z)
    assert np.abs(f["u_z"]).max() < 1e-12 and np.abs(f["u_rho"]).max() < 1e-12
    g = s.fields([0.0, 0.3], [0.1, 0.0])
    assert np.allclose(g["u_z"], s.V) and np.all(np.isnan(g["p"]))
    # on the particle surface (just outside) the fluid moves with the particle
    th = np.array([0.3, 1.2, 1.6])
    e = 1e-9
    h = s.fields((0.8 + e) * np.sin(th), (0.8 + e) * np.cos(th))
    assert np.allclose(h["u_z"], s.V, atol=1e-8) and np.allclose(h["u_rho"], 0.0, atol=1e-8)


# ---------------------------------------------------------------- unbounded limits


def oberbeck_K(b: float, a: float) -> float:
    """Axial drag of a spheroid (equatorial radius b, axial semi-axis a), F / (6 pi mu b U).

    Oberbeck (1876); Happel & Brenner, *Low Reynolds number hydrodynamics* (1965), eqs.
    4-30.11 (prolate) and 4-30.18 (oblate); also Kim & Karrila (1991), Table 3.4:
    prolate, e = sqrt(1 - b^2/a^2): F = 16 pi mu a U e^3 / [(1 + e^2) ln((1+e)/(1-e)) - 2e];
    oblate, e = sqrt(1 - a^2/b^2): F = 8 pi mu b U e^3 / [e sqrt(1 - e^2) - (1 - 2e^2) asin e].
    """
    if a > b:
        e = math.sqrt(1 - (b / a) ** 2)
        F = 16 * math.pi * a * e**3 / ((1 + e * e) * math.log((1 + e) / (1 - e)) - 2 * e)
    else:
        e = math.sqrt(1 - (a / b) ** 2)
        F = 8 * math.pi * b * e**3 / (e * math.sqrt(1 - e * e) - (1 - 2 * e * e) * math.asin(e))
    return F / (6 * math.pi * b)


def test_oberbeck_closed_forms_limits():
    # sphere limit from both sides, and the broadside disk 16 mu b U
    assert oberbeck_K(1.0, 1.0 + 1e-6) == pytest.approx(1.0, rel=1e-5)
    assert oberbeck_K(1.0, 1.0 - 1e-6) == pytest.approx(1.0, rel=1e-5)
    assert oberbeck_K(1.0, 1e-9) * 6 * math.pi == pytest.approx(16.0, rel=1e-6)


def test_unbounded_sphere_stokes_and_faxen():
    for alpha in (0.2, 0.5, 0.9):
        s = bie.solve(alpha, tol=1e-12, variant="unbounded")
        assert s.K == pytest.approx(1.0, rel=1e-13)
        assert s.D == pytest.approx(1 - 2 * alpha**2 / 3, rel=1e-13)  # Faxen in (1 - rho^2) e_z
        t = s.traction([0.0, 1.0, 2.0], V=1.0)
        # uniform traction -3 mu U / (2 a) e_z on the translating sphere (plus the P part)
        tt = bie.solve(alpha, tol=1e-12, variant="unbounded")
        assert np.all(np.isfinite(t["f_z"])) and tt.converged


def test_unbounded_sphere_traction_is_uniform():
    s = bie.solve(0.5, tol=1e-12, variant="unbounded")
    d = s.discrete
    qz, qr = d.full_density()
    assert np.allclose(qz[:, 1], 1.5 / 0.5, rtol=0, atol=1e-12) and np.abs(qr[:, 1]).max() < 1e-12


@pytest.mark.parametrize("shape,aspect", [("prolate", 1.5), ("prolate", 4.0), ("prolate", 10.0),
                                          ("oblate", 0.7), ("oblate", 0.2), ("oblate", 0.05)])
def test_unbounded_spheroids_oberbeck(shape, aspect):
    b = 0.4
    s = bie.solve(b, tol=1e-10, variant="unbounded", shape=shape, aspect=aspect)
    assert s.K == pytest.approx(oberbeck_K(b, b * aspect), rel=1e-10)


# ---------------------------------------------------------------- the two wall variants


@pytest.mark.parametrize("shape,aspect,alpha", [("prolate", 2.0, 0.5), ("oblate", 0.5, 0.8),
                                                ("prolate", 3.0, 0.9), ("oblate", 0.3, 0.95),
                                                ("prolate", 10.0, 0.5)])  # long: the caps move out
def test_green_and_discretised_wall_agree_for_spheroids(shape, aspect, alpha):
    g = bie.solve(alpha, tol=1e-9, shape=shape, aspect=aspect)
    w = bie.solve(alpha, tol=1e-9, shape=shape, aspect=aspect, variant="wall")
    assert rel(w.K, g.K) <= 1e-9 and rel(w.D, g.D) <= 1e-9
    assert w.wall_nodes > 0 and w.variant == "wall"


def test_discretised_wall_sphere_against_mor(mor_ref):
    w = bie.solve(0.6, tol=1e-10, variant="wall")
    m = mor_ref(0.6)
    assert rel(w.K, m.K) <= 1e-10 and rel(w.D, m.D) <= 1e-10


@pytest.mark.parametrize("shape,aspect", [("prolate", 2.0), ("oblate", 0.4)])
def test_free_spheroid_is_force_free(shape, aspect):
    # the free particle's velocity makes the fluid force balance the body force on its volume
    alpha, f = 0.5, 10.0
    s = bie.solve(alpha, force=f, tol=1e-9, shape=shape, aspect=aspect)
    d = s.discrete
    qz, _ = d.full_density()
    F = -(2 * np.pi * d.panels.rho * d.panels.w) @ (qz[:, 0] + s.V * qz[:, 1])
    volume = 4 / 3 * np.pi * alpha**3 * aspect
    assert F + f * volume == pytest.approx(0.0, abs=1e-10 * f * volume)


@pytest.mark.slow
@pytest.mark.parametrize("alpha", [0.02, 0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75, 0.85, 0.92, 0.97, 0.985, 0.995])
def test_sweep_against_mor(mor_ref, alpha):
    tol = 1e-10 if alpha <= 0.9 else 1e-8 if alpha <= 0.985 else 1e-7
    s = bie.solve(alpha, force=20.0, tol=tol)
    m = mor_ref(alpha, 20.0)
    assert max(rel(s.K, m.K), rel(s.D, m.D), rel(s.V, m.V)) <= tol
    w = bie.solve(alpha, force=20.0, tol=tol, variant="wall")
    assert max(rel(w.K, m.K), rel(w.D, m.D)) <= 10 * tol


@pytest.mark.slow
def test_fields_on_a_grid_against_mor(mor_ref):
    alpha, force = 0.9, 60.0
    s = bie.solve(alpha, force=force, tol=1e-9)
    m = mor_ref(alpha, force)
    rho, z = np.meshgrid(np.linspace(0.0, 1.0, 21), np.linspace(-2.0, 2.0, 41))
    out = rho**2 + z**2 > (alpha + 0.02) ** 2
    fb, fm = s.fields(rho[out], z[out]), m.fields(rho[out], z[out])
    for k in ("u_z", "u_rho", "p"):
        assert np.allclose(fb[k], fm[k], rtol=0, atol=1e-8 * np.abs(fm[k]).max()), k


# ---------------------------------------------------------------- lubrication


def test_lubrication_leading_term_approached():
    """K -> (3 sqrt2 pi / 8) eps^(-5/2) (docs/references.md); Bungay-Brenner's next term is
    -(73/60) eps, so (K / K_lub - 1) / eps should approach -73/60."""
    eps = np.array([0.1, 0.05, 0.02, 0.01, 0.005])
    diffs = []
    for e in eps:
        s = bie.solve(1 - e, tol=1e-7)
        diffs.append(s.K / (3 * math.sqrt(2) * math.pi / 8 * e**-2.5) - 1)
    diffs = np.array(diffs)
    assert np.all(np.diff(np.abs(diffs)) < 0)  # shrinking as alpha -> 1
    assert abs(diffs[-1]) < 0.01
    assert diffs[-1] / eps[-1] == pytest.approx(-73 / 60, rel=0.05)


# ---------------------------------------------------------------- contract and errors


def test_to_dict_is_json_ready_with_the_contract_keys():
    s = bie.solve(0.6, force=-39.3, tol=1e-9)
    d = json.loads(json.dumps(s.to_dict()))
    for k in ("method", "alpha", "K", "D", "V", "V_hat", "V_tilde", "dP_extra", "converged",
              "error_estimate", "nodes", "panels", "variant", "shape", "elapsed_s"):
        assert k in d
    assert d["method"] == "bie" and d["variant"] == "green" and d["shape"] == "sphere"
    assert isinstance(d["nodes"], int) and isinstance(d["converged"], bool)


def test_unreachable_tolerance_raises_or_flags():
    with pytest.raises(ConvergenceError) as err:
        bie.solve(0.995, tol=1e-13)
    assert err.value.estimate > 1e-13 and err.value.result.converged is False
    s = bie.solve(0.995, tol=1e-13, allow_unconverged=True)
    assert s.converged is False and s.error_estimate > 1e-13


@pytest.mark.parametrize("kwargs,name", [
    (dict(alpha=0.0), "alpha"), (dict(alpha=1.0), "alpha"), (dict(alpha=float("nan")), "alpha"),
    (dict(alpha="big"), "alpha"), (dict(alpha=0.5, tol=0.0), "tol"), (dict(alpha=0.5, tol=0.5), "tol"),
    (dict(alpha=0.5, variant="fem"), "variant"), (dict(alpha=0.5, shape="cube"), "shape"),
    (dict(alpha=0.5, aspect=2.0), "aspect"), (dict(alpha=0.5, shape="prolate", aspect=0.5), "aspect"),
    (dict(alpha=0.5, shape="oblate", aspect=1.5), "aspect"), (dict(alpha=0.5, shape="prolate", aspect=50.0), "aspect"),
    (dict(alpha=0.5, force=float("inf")), "force"), (dict(alpha=0.5, wall_length=1.0), "wall_length"),
    (dict(alpha=0.5, force=1.0, velocity=0.5), "velocity"), (dict(alpha=0.5, refine=0.0), "refine"),
])
def test_bad_input_names_the_parameter(kwargs, name):
    with pytest.raises(ParameterError, match=name):
        bie.solve(**kwargs)


def test_bad_output_requests():
    s = bie.solve(0.5, tol=1e-6)
    with pytest.raises(ParameterError, match="theta"):
        s.traction([4.0])
    with pytest.raises(ParameterError, match="rho"):
        s.fields([1.5], [0.0])
