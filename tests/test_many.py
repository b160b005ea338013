"""The rigid fast path (mor.rigid) and the batched API (mor.solve_many) against the general
truncation solve and mor.solve."""

import math

import numpy as np
import pytest

import mor
from harmonic.exceptions import ConvergenceError
from mor import rigid
from mor.modal import solve_modes


@pytest.mark.parametrize("alpha", [1e-15, 0.05, 0.3, 0.6, 0.9, 0.95])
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


@pytest.mark.parametrize("alpha", [0.2, 0.6, 0.9])
def test_reciprocity_makes_JM_symmetric_and_gives_the_adjoint(alpha):
    """The fast path's adjoint ``w = M^-T e_L`` (its rounding bound) comes from the fine solve
    through ``J`` (the reciprocal theorem: ``J M`` symmetric); checked against a transposed
    solve of the general truncation's own ``M``."""
    N = 7
    g = solve_modes(alpha, N, precision="double")
    M = np.eye(2 * N) - g.S @ g.W
    J, _ = rigid._reciprocity(N)
    JM = J @ M
    assert np.abs(JM - JM.T).max() <= 1e-13 * np.abs(JM).max()
    _, X, _, _, _ = rigid._kernel(np.array([alpha]), None, N)
    w = J @ X[0, 0, : 2 * N, 2]
    e = np.zeros(2 * N)
    e[N] = 1.0
    ref = np.linalg.solve(M.T, e)
    assert np.abs(w - ref).max() <= 1e-12 * np.abs(ref).max()


def test_fast_path_gives_the_general_drivers_numbers_and_verdict(monkeypatch):
    """mor.solve of a rigid sphere through the fast kernel (both truncations at once) and
    through the general truncation solve, both under harmonic.refine: the same truncation, the
    same K, D, V, dP+ to rounding, the same converged flag and the same estimates (up to the two
    paths' own rounding bounds, which differ)."""
    from types import SimpleNamespace

    import mor.solver
    from harmonic.settings import using
    from mor import truncation

    cases = [(a, t, 160) for a in (0.05, 0.6, 0.9) for t in (1e-4, 1e-10)] + [(0.97, 1e-12, 160), (0.9, 1e-10, 12)]

    def run(a, tol, cap):
        with using(max_modes=cap):             # 0.9 needs 18 modes for 1e-10: a cap of 12 leaves it unconverged
            return mor.solve(a, 3.0, tol=tol, allow_unconverged=True)

    fast = {c: run(*c) for c in cases}
    monkeypatch.setattr(mor.solver, "_rigid_pair", lambda *a: {})
    monkeypatch.setattr(truncation.rigid, "levels", lambda a, nc, nf: {nf: SimpleNamespace(rounding=math.inf)})
    for (a, tol, cap), f in fast.items():
        g = run(a, tol, cap)
        assert (g.modes, g.converged) == (f.modes, f.converged), (a, tol)
        rnd = f.modal.rounding + g.modal.rounding
        for q in ("K", "D"):
            assert abs(getattr(f, q) / getattr(g, q) - 1) <= max(rnd, 4e-16)
        assert abs(f.V - g.V) <= max(rnd, 4e-16) * (abs(g.V_hat) + abs(g.V_tilde))
        assert set(f.estimates) == set(g.estimates)
        for k, e in g.estimates.items():
            assert abs(f.estimates[k] - e) <= 0.05 * e + 4 * rnd, (a, tol, k)
    assert not fast[(0.9, 1e-10, 12)].converged and fast[(0.9, 1e-10, 160)].converged
