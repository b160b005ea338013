"""Validity of the Darcy/Beavers-Joseph coating model (issue 10, item 1).

The four scenes of the issue come back flagged, every coated result of every route carries the
same indicators, the unbounded drag matches a first-principles derivation, the energy identity
behind docs/coating_validity.md holds for the computed fields, and the stability matrix and the
report check the physical bounds at every point.
"""

import json
import math
import warnings

import numpy as np
import pytest
from clirun import cli
from reference.coated_drag import drag_function

import bie
from harmonic import unbounded as ub
from harmonic.coating import CoatedSphere
from harmonic.coating_validity import CoatingValidityWarning, interface_dissipation
from mor import solve

ISSUE_CASES = [
    ("--alpha", "0.6", "--alpha0", "0.4", "--darcy", "0.3"),
    ("--alpha", "0.6", "--alpha0", "0", "--darcy", "1e10"),
    ("--alpha", "0.012423291758674014", "--alpha0", "0.010764691693618867", "--darcy", "6.783984445704861e-05"),
    ("--alpha", "0.962939287651594", "--alpha0", "0.9485322150158081", "--darcy", "0.03072037233796971",
     "--slip", "230.54285055032457", "--poisson", "0.4444"),
]
FIG42 = dict(alpha=0.6, alpha0=0.4, darcy=10**-2.5, slip=1.0)


@pytest.mark.parametrize("method", ["mor", "bie", "unbounded"])
@pytest.mark.parametrize("case", range(len(ISSUE_CASES)))
def test_issue_cases_are_flagged_or_refused(capsys, case, method):
    """Each of the issue's scenes ends in a flagged result (valid false, the reason, one warning
    line) or one clear error line (exit 2) -- never a plain converged number."""
    rc, out, err = cli(capsys, "solve", *ISSUE_CASES[case], "--method", method, "--tol", "1e-8", "--json")
    lines = [x for x in err.strip().splitlines() if x]
    if rc == 2:
        assert len(lines) == 1 and lines[0].startswith("tubeflow:"), err
        return
    assert rc == 0, err
    res = json.loads(out)
    assert res["valid"] is False and res["validity_reasons"], res
    assert res["coating_validity"]["darcy_ratio"] >= 1.0
    assert any("flagged valid=false" in x for x in lines), err


def test_unphysical_numbers_of_the_issue_are_exactly_the_flagged_ones():
    """The issue's case 1 (K = -0.311, D = -0.908, V = 2.92 from both tube routes) fails every bound."""
    kw = dict(alpha0=0.4, darcy=0.3, tol=1e-8)
    for s in (solve(0.6, **kw), bie.solve(0.6, **kw)):
        assert s.K == pytest.approx(-0.311, abs=1e-3) and s.V == pytest.approx(2.92, abs=1e-2)
        mv = s.model_validity
        assert not mv.valid
        assert mv.bounds == {"K > 0": False, "D > 0": False, "0 <= V <= 1": False}
        assert len(mv.reasons) == 4            # the Darcy range and the three bounds


def test_every_coated_route_reports_the_same_indicators():
    """mor, bie and the unbounded framework attach one ModelValidity computed in harmonic."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", CoatingValidityWarning)   # the seed's Fig 4.2 point is in range
        m = solve(0.6, alpha0=0.4, darcy=FIG42["darcy"], slip=1.0, tol=1e-10)
        b = bie.solve(0.6, alpha0=0.4, darcy=FIG42["darcy"], slip=1.0, tol=1e-10)
        u = ub.tube_poiseuille(0.6, alpha0=0.4, darcy=FIG42["darcy"], slip=1.0)
    for s in (m, b, u):
        assert s.model_validity.valid and s.model_validity.reasons == ()
        assert set(s.model_validity.bounds) == {"K > 0", "D > 0", "0 <= V <= 1"}
    assert m.model_validity.coating == b.model_validity.coating == u.model_validity.coating
    ind = m.model_validity.coating
    # sqrt(10^-2.5) = 0.0562 against the thickness 0.2 and the gap 0.4
    assert ind["darcy_ratio"] == pytest.approx(10**-1.25 / 0.2)
    assert ind["in_seed_range"] is False       # kappa0/alpha1^2 = 8.8e-3 > 1e-3 (3.2.5)
    # Chapter 3's framework on its own (particle units, no wall): the coating indicators only
    sh = ub.solve(ub.shear(1.0), alpha0=0.5, darcy=1e-3, slip=1.0)
    assert sh.model_validity.valid and "gap" not in sh.model_validity.coating


@pytest.mark.parametrize("method", ["mor", "bie", "unbounded"])
def test_json_of_every_method_carries_validity(capsys, method):
    rc, out, err = cli(capsys, "solve", "--alpha", "0.6", "--alpha0", "0.4", "--darcy", "1e-3", "--slip", "1",
                       "--method", method, "--tol", "1e-8", "--json")
    assert rc == 0, err
    res = json.loads(out)
    assert res["valid"] is True and res["validity_reasons"] == []
    assert res["coating_validity"]["darcy_over_thickness"] == pytest.approx(math.sqrt(1e-3) / 0.2)
    assert "warning" not in err


def test_rigid_results_carry_the_bounds(capsys):
    rc, out, _ = cli(capsys, "solve", "--alpha", "0.6", "--force", "-39.3", "--json")
    res = json.loads(out)
    assert rc == 0 and res["valid"] is True and "coating_validity" not in res


# ----------------------------------------------------------------------------- the derivation
def test_unbounded_drag_matches_a_first_principles_derivation():
    """The unbounded framework's K (tube units, (4.118)) against the closed form derived with
    sympy from the Stokes stream function, the Darcy pressure and Beavers-Joseph
    (tests/reference/coated_drag.py)."""
    K_ref = drag_function()
    rng = np.random.default_rng(7)
    for _ in range(40):
        a = rng.uniform(0.05, 0.9)
        a0 = a * rng.uniform(0.0, 0.95)
        darcy = (a * 10 ** rng.uniform(-4, 0.3)) ** 2
        slip = [0.0, math.inf, 10 ** rng.uniform(-2, 3)][rng.integers(3)]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            u = ub.tube_poiseuille(a, alpha0=a0, darcy=darcy, slip=slip)
        k = darcy / a**2
        g = CoatedSphere(a, a0, darcy, slip).g
        assert u.K == pytest.approx(K_ref(k, g, a0 / a), rel=1e-11, abs=1e-13)


def test_interface_dissipation_guarantees_the_unbounded_drag():
    """Gamma_1 <= 1 (the interfacial dissipation beats the Beavers-Joseph cross term at l = 1)
    implies K > 0 in an unbounded flow; the bound is sharp (tangent at rho^3 = 0.4, g -> 0)."""
    K_ref = drag_function()
    rng = np.random.default_rng(11)
    hits = 0
    for _ in range(4000):
        rho = rng.uniform(0.0, 0.999)
        k = 10 ** rng.uniform(-6, 4)
        gamma = 10 ** rng.uniform(-4, 3)
        s = CoatedSphere(1.0, rho, k, gamma)
        if interface_dissipation(s) <= 1.0:
            hits += 1
            assert K_ref(k, s.g, rho) > 0, (k, gamma, rho)
    assert hits > 500
    # sharpness: on Gamma_1 = 1 with g -> 0 the numerator of K vanishes at rho^3 = 2/5
    rho = 0.4 ** (1 / 3)
    gk = 4 * (1 - rho**3) / (2 + rho**3)          # Gamma_1 = 1  <=>  g k = 4 (1 - rho^3)/(2 + rho^3)
    g = 1e-9
    assert K_ref(gk / g, g, rho) == pytest.approx(0.0, abs=1e-6)


def _energy_terms(a0, k, gamma):
    """The power balance of the translating coated sphere (particle radius 1, unit speed) from
    the computed fields: 6 pi K, and Phi_fluid, Phi_Darcy, Phi_slip and the cross term X."""
    s = ub.solve(ub.LambFlow(), alpha0=a0, darcy=k, slip=gamma, velocity=[0, 0, 1.0], rotation=[0, 0, 0])
    K = -s.force[2] / (6 * math.pi)
    x, w = np.polynomial.legendre.leggauss(80)
    th = np.arccos(x)
    er = np.stack([np.sin(th), 0 * th, np.cos(th)], -1)
    et = np.stack([np.cos(th), 0 * th, -np.sin(th)], -1)
    X1 = er * 1.0
    t = np.einsum("nij,nj->ni", s.fluid_stress(X1), er)
    v_lab = s.fluid_velocity(X1, frame="lab")
    ds = 2 * math.pi * w                                 # dS on r = 1 (d cos th d phi)
    phi_fluid = -np.sum(np.einsum("ni,ni->n", v_lab, t) * ds)
    t_th = np.einsum("ni,ni->n", t, et)
    _, grad = s.darcy_pressure(X1, gradient=True)
    cross = k * np.sum(t_th * np.einsum("ni,ni->n", grad, et) * ds)
    g = s.sphere.g
    phi_slip = 0.0 if math.isinf(g) else np.sum(t_th**2 * ds) / g
    xr, wr = np.polynomial.legendre.leggauss(40)
    r = a0 + (1 - a0) * (xr + 1) / 2
    R, T = np.meshgrid(r, th, indexing="ij")
    P = np.stack([R * np.sin(T), 0 * R, R * np.cos(T)], -1)
    _, gp = s.darcy_pressure(P, gradient=True)
    vol = (1 - a0) / 2 * np.outer(wr * r**2, 2 * math.pi * w)
    phi_darcy = k * np.sum(np.einsum("...i,...i->...", gp, gp) * vol)
    return K, phi_fluid, phi_darcy, phi_slip, cross


@pytest.mark.filterwarnings("ignore::harmonic.coating_validity.CoatingValidityWarning")
@pytest.mark.parametrize("a0,k,gamma", [(0.0, 1e-2, 1.0), (0.5, 0.05, 3.0), (0.8, 0.3, 30.0), (0.6, 0.2, math.inf)])
def test_energy_identity_of_the_translating_coating(a0, k, gamma):
    """6 pi K = Phi_fluid + Phi_Darcy + Phi_slip - X: the identity of docs/coating_validity.md,
    with the Beavers-Joseph cross term X = kappa int sigma_rt d_t p_p dS."""
    K, phi_fluid, phi_darcy, phi_slip, cross = _energy_terms(a0, k, gamma)
    assert phi_fluid > 0 and phi_darcy > 0 and phi_slip >= 0
    total = phi_fluid + phi_darcy + phi_slip - cross
    assert 6 * math.pi * K == pytest.approx(total, rel=1e-9)


@pytest.mark.filterwarnings("ignore::harmonic.coating_validity.CoatingValidityWarning")
def test_negative_drag_is_the_cross_term():
    """Where the unbounded K < 0 (large Darcy number, big core), the cross term exceeds all three
    dissipations -- the mechanism the validity range excludes."""
    K, phi_fluid, phi_darcy, phi_slip, cross = _energy_terms(0.8, 0.6, math.inf)
    assert K < 0 and cross > phi_fluid + phi_darcy + phi_slip


# ----------------------------------------------------------------------------- matrix and report
def _bad_records():
    from compare import stability

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return stability.coated_records((0.6,), (0.0, 0.5), (1e-3, 0.3), (math.inf,), (0.25,))


def test_stability_matrix_checks_physical_bounds_at_every_point():
    from compare import stability

    recs = _bad_records()
    s = stability.summary(recs)
    phys = s["physical"]
    for method in ("mor", "bie", "unbounded"):
        assert phys[method]["checked"] == sum(1 for r in recs if f"bounds_{method}" in r) > 0
    # kappa0 = 0.3 gives K, D < 0 or V > 1 (the issue's case 1); all of them are flagged
    assert phys["mor"]["violations"] >= 1 and phys["bie"]["violations"] >= 1
    assert s["unflagged"] == []
    for r in recs:
        for method in ("mor", "bie", "unbounded"):
            if f"bounds_{method}" in r and not all(r[f"bounds_{method}"].values()):
                assert r[f"valid_{method}"] is False


def test_report_claims_only_what_it_checked():
    from compare import report_checks, report_markdown, stability

    recs = _bad_records()
    stab = stability.summary(recs)
    checks = report_checks.checks([], stab=stab)
    names = {c.name: c for c in checks}
    assert names["extremes: unphysical results returned unflagged"].passed
    md = report_markdown.markdown([], checks, [], 1.0, True, stab=stab)
    n = stab["physical"]["mor"]["violations"]
    assert f"mor {n}/{stab['physical']['mor']['checked']}" in md
    assert "limit violations: 0" not in md
    assert "reaches 1e-8 up to alpha ~ 0.998" not in md     # a claim this run does not check
