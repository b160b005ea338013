"""bie on general bodies of revolution (bie.curve): unfolded operators, bordered system.

References: the folded spheroid solver (an independent assembly: mirror pairs, parity instead
of the border) and Oberbeck's closed form; the mirror image of a non-symmetric body (same K, D);
the discretised wall with the free-space kernel against the tube Green's function; the
reciprocal theorem; translation invariance of the tube; observed h-convergence.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_bie_solver import oberbeck_K

import bie
import mor
from bie import operators as ops
from bie.curve import solve_curve, solve_curve_once
from bie.discrete import Resolution
from bie.geometry import curve_edges, curve_panels
from bie.wallmatrix import kgrid
from harmonic.curve import GeneratingCurve as G
from harmonic.exceptions import ParameterError

EGG = G.from_legendre([0.55, 0.07, 0.02], center=0.1)  # no fore-aft symmetry


def rel(a, b):
    return abs(a / b - 1)


@pytest.mark.parametrize("alpha", [0.6, 0.9])
def test_sphere_as_series_offset_and_points_reproduce_the_folded_solver(alpha):
    ref = bie.solve(alpha, tol=1e-11)
    for c, bound in ((G.sphere(alpha), 1e-11), (G.sphere(alpha, 0.37), 1e-11),
                     (G.from_points(*G.sphere(alpha).sample(60)), 1e-10)):
        s = solve_curve(c, tol=1e-10)
        assert rel(s.K, ref.K) < bound and rel(s.D, ref.D) < bound and rel(s.D_reciprocal, ref.D) < bound
        assert np.abs(s.discrete.border).max() < 1e-12  # the multiplier of the null vector vanishes


def test_spheroids_reproduce_the_folded_solver_and_oberbeck():
    ref = bie.solve(0.5, tol=1e-11, shape="prolate", aspect=2.0)
    s = bie.solve(0.5, tol=1e-10, shape="curve", curve=G.spheroid(0.5, 1.0))
    assert rel(s.K, ref.K) < 1e-10 and rel(s.D, ref.D) < 1e-10 and s.shape == "curve"
    for a in (0.2, 1.2):  # oblate and prolate, no wall
        u = solve_curve(G.spheroid(0.4, a), tol=1e-10, variant="unbounded")
        assert rel(u.K, oberbeck_K(0.4, a)) < 1e-10


def test_non_symmetric_body_mirror_image_wall_variant_and_reciprocal_theorem():
    g = solve_curve(EGG, tol=1e-10)
    mirror = G.from_legendre([0.55, -0.07, 0.02], center=-0.1)  # z -> -z
    m = solve_curve(mirror, tol=1e-10)
    w = solve_curve(EGG, tol=1e-10, variant="wall")
    assert rel(m.K, g.K) < 1e-11 and rel(m.D, g.D) < 1e-11
    assert rel(w.K, g.K) < 1e-10 and rel(w.D, g.D) < 1e-10
    assert rel(g.D_reciprocal, g.D) < 1e-11
    assert g.converged and g.error_estimate <= 1e-10


def test_wall_operator_is_translation_invariant_without_symmetry():
    e = curve_edges(EGG, 0.4, 1 - EGG.alpha)
    mats = []
    for dz in (0.0, 0.45):
        p = curve_panels(EGG, e, dz=dz)
        ups = ops.upsampling(p)
        g = kgrid(p.rho, p.z, ups.rho, ups.z, decay=30.0, w_osc=12.0)
        mats.append((ops.self_matrix(p), ops.wall_matrix(g, p, up=ups)))
    (a0, w0), (a1, w1) = mats
    assert np.abs(a1 - a0).max() < 1e-12 * np.abs(a0).max()
    assert np.abs(w1 - w0).max() < 1e-12 * np.abs(w0).max()


def test_traction_of_an_offset_sphere_in_the_users_frame():
    alpha, z0 = 0.7, 0.3
    ref = bie.solve(alpha, tol=1e-10)
    s = solve_curve(G.sphere(alpha, z0), tol=1e-10)
    th = np.linspace(0.0, math.pi, 9)
    a, b = ref.traction(th), s.traction(th)
    # the Poiseuille pressure -4 z is 4 z0 lower at the moved particle: f gains +4 z0 n
    n_rho, n_z = np.sin(th), np.cos(th)
    scale = np.abs(a["f_z"]).max()
    assert np.abs(b["f_z"] - (a["f_z"] + 4 * z0 * n_z)).max() < 1e-8 * scale
    assert np.abs(b["f_rho"] - (a["f_rho"] + 4 * z0 * n_rho)).max() < 1e-8 * scale
    assert b["error"] < 1e-7


def test_free_body_force_balance_and_inverse_problem():
    s = solve_curve(EGG, force=-20.0, tol=1e-10)
    d = s.discrete
    t = np.linspace(0, math.pi, 400)
    # the total force of the flow P + V T on the body balances the body force: integrate f_z dS
    x, w = np.polynomial.legendre.leggauss(64)
    e = np.linspace(0, math.pi, 33)
    tq = (0.5 * (e[:-1] + e[1:]))[:, None] + 0.5 * np.diff(e)[:, None] * x
    fz = d.traction_at(tq.ravel())[0] @ np.array([1.0, s.V])
    dS = 2 * math.pi * EGG.point(tq.ravel())[0] * EGG.speed(tq.ravel()) * (0.5 * np.diff(e)[:, None] * w).ravel()
    assert np.sum(fz * dS) == pytest.approx(20.0 * EGG.volume, rel=1e-8)
    inv = solve_curve(EGG, velocity=s.V, tol=1e-10)
    assert inv.force == pytest.approx(-20.0, rel=1e-9)
    assert t.size and s.to_dict()["shape"] == "curve"


def test_uniform_h_refinement_order():
    egg = G.from_legendre([0.93, 0.05, 0.02])  # alpha = 0.92: a coarse layout is far from converged
    res = Resolution(1.0, 30.0, 12.0)
    base = curve_edges(egg, 0.05, 1 - egg.alpha)

    def split(m):
        return np.concatenate([np.linspace(a, b, m + 1)[:-1] for a, b in zip(base[:-1], base[1:])] + [[math.pi]])

    ref = solve_curve_once(egg, "green", res, edges=split(6))
    ms = np.array([1, 2, 3])
    err = np.array([rel(solve_curve_once(egg, "green", res, edges=split(m)).K, ref.K) for m in ms])
    order = -np.polyfit(np.log(ms), np.log(err), 1)[0]
    assert np.all(np.diff(err) < 0) and order > 8 and err[0] > 1e-9, (err, order)


def test_bad_curve_input():
    with pytest.raises(ParameterError, match="inside the tube"):
        solve_curve(G.sphere(1.02))
    with pytest.raises(ParameterError, match="GeneratingCurve"):
        solve_curve([0.1, 0.2])
    with pytest.raises(ParameterError, match="variant"):
        solve_curve(EGG, variant="free")
    with pytest.raises(ParameterError, match="curve"):
        bie.solve(0.5, shape="curve", curve=EGG, darcy=1e-3)


@pytest.mark.parametrize("alpha, force", [(0.3, 5.0), (0.6, 0.0), (0.9, 0.0)])
@pytest.mark.parametrize("tol", [1e-8, 1e-10])
def test_curve_estimates_bound_the_error_of_a_sphere(alpha, force, tol):
    """A sphere given as a curve against mor to 1e-13: the estimates of K and D (relative,
    including the rounding floor the folded solver measured) and dP_extra_error (absolute, as
    BieSolution's) bound the actual errors -- before the floor, D's estimate at alpha = 0.6
    was 8e-15 for an error of 8.5e-14, and dP_extra_error a relative number."""
    s = solve_curve(G.sphere(alpha), force, tol=tol)
    m = mor.solve(alpha, force, tol=1e-13)
    assert s.converged
    assert abs(s.K / m.K - 1) <= s.estimates["K"] <= tol
    assert abs(s.D / m.D - 1) <= s.estimates["D"] <= tol
    assert abs(s.dP_extra - m.dP_extra) <= s.dP_extra_error
