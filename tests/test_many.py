"""The rigid fast path (mor.rigid) and the batched API (mor.solve_many) against the general
truncation solve and mor.solve."""

import math

import numpy as np
import pytest

import mor
from harmonic.exceptions import ConvergenceError
from mor import rigid
from mor.modal import solve_modes


@pytest.mark.parametrize("alpha", [0.05, 0.3, 0.6, 0.9, 0.95])
def test_pair_equals_the_general_solve_of_each_truncation(alpha):
    """One wall matrix for both truncations (the coarse is its sub-block), batched and single:
    the same K, D and unit pressure drops as solving each truncation on its own, to rounding
    (within the pair's own rounding bound)."""
    Nc, Nf = 10, 13
    for p in (rigid.pair(np.array([alpha, 0.5]), Nc, Nf), rigid.pair(alpha, Nc, Nf)):
        for k, N in ((0, Nc), (1, Nf)):
            g = solve_modes(alpha, N, precision="double")
            tol = max(4e-16, p.rounding[0])
            assert abs(p.K[0, k] / g.K - 1) <= tol and abs(p.D[0, k] / g.D - 1) <= tol
            pp, pt = g.pressure_drops
            assert abs(p.dP_P[0, k] - pp) <= tol * (abs(pp) + abs(pt))
            assert abs(p.dP_T[0, k] - pt) <= tol * (abs(pp) + abs(pt))
        assert p.rounding[0] <= solve_modes(alpha, Nf, precision="double").rounding * 1.5


def test_solve_many_agrees_with_solve_point_by_point():
    rng = np.random.default_rng(7)
    alpha = rng.uniform(0.02, 0.95, 40)
    force = rng.uniform(-50, 50, 40)
    m = mor.solve_many(alpha, force, tol=1e-10)
    assert m.shape == (40,) and m.converged.all()
    for i in range(40):
        s = mor.solve(alpha[i], force[i], tol=1e-10)
        assert m.modes[i] == s.modes
        for q in ("K", "D"):
            assert getattr(m, q)[i] == pytest.approx(getattr(s, q), rel=1e-13)
        assert abs(m.V[i] - s.V) <= 1e-13 * (abs(s.V_hat) + abs(s.V_tilde))
        assert m.error_estimate[i] == pytest.approx(s.error_estimate, rel=0.05)
        assert set(k for k, v in m.estimates.items() if math.isfinite(v[i])) == set(s.estimates)


def test_solve_many_broadcasts_flags_and_reports_errors():
    m = mor.solve_many(0.6, force=np.linspace(-100, 100, 6)[:, None] * np.ones(3), tol=1e-8)
    assert m.shape == (6, 3) and np.allclose(m.V[:, 0], m.V[:, 2])
    inv = mor.solve_many([0.5, 1.5, np.nan, 0.3], velocity=[0.5, 0.5, 0.5, np.nan], tol=1e-8)
    assert inv.error[0] == inv.error[3] == "" and "alpha" in inv.error[1] and "alpha" in inv.error[2]
    assert inv.force[0] == pytest.approx(mor.solve(0.5, velocity=0.5, tol=1e-8).force, rel=1e-12)
    assert math.isnan(inv.K[1])
    mixed = mor.solve_many([0.6, 0.6], alpha0=[0.4, np.nan], darcy=[1e-3, np.nan], slip=[1.0, np.nan], tol=1e-9)
    assert mixed.K[0] == pytest.approx(mor.solve(0.6, alpha0=0.4, darcy=1e-3, slip=1.0, tol=1e-9).K, rel=1e-14)
    assert mixed.K[1] == pytest.approx(mor.solve(0.6, tol=1e-9).K, rel=1e-13)
    rows = mixed.rows()
    assert rows[0]["darcy"] == 1e-3 and rows[0]["poisson"] == 0.25 and "darcy" not in rows[1] or \
        math.isnan(rows[1]["darcy"])
    assert {"method", "alpha", "K", "D", "V", "dP_extra", "converged", "error_estimate", "modes", "estimates",
            "error"} <= set(rows[0])
    from harmonic.settings import using

    with using(max_modes=20):                  # 0.97 needs more than 20 modes for 1e-12
        near = mor.solve_many([0.6, 0.97], tol=1e-12)
        assert near.converged[0] and not near.converged[1] and near.error[1] == ""
        with pytest.raises(ConvergenceError):
            mor.solve_many([0.6, 0.97], tol=1e-12, allow_unconverged=False)
