"""fsi.coupled_iteration: the interface iterations on maps with a known fixed point -- a
non-contracting linear map (eigenvalues below -1, as route B's partitioned map at moderate eps)
and a non-linear one -- and the Jacobian's diagnostics."""

from __future__ import annotations

import numpy as np
import pytest

from fsi.continuation import StepFailure
from fsi.coupled_iteration import Jacobian, iqn, newton


def linear_map(eigenvalues, seed=0):
    """``Phi(x) = A x + b`` with the given real eigenvalues and a random eigenbasis; returns the
    residual ``R = Phi(x) - x``, the exact fixed point and a counter of evaluations."""
    rng = np.random.default_rng(seed)
    n = len(eigenvalues)
    S = rng.normal(size=(n, n)) + 3 * np.eye(n)
    A = S @ np.diag(eigenvalues) @ np.linalg.inv(S)
    b = rng.normal(size=n)
    x_star = np.linalg.solve(np.eye(n) - A, b)
    calls = [0]

    def R(x):
        calls[0] += 1
        return A @ x + b - x

    return R, x_star, calls


def test_newton_converges_where_the_fixed_point_diverges():
    lam = [-6.0, -2.7, -1.5, 0.3, 0.0, 0.5]
    R, x_star, calls = linear_map(lam)
    x = np.zeros(6)
    for _ in range(20):                       # the plain fixed point x <- Phi(x) grows like 6^k
        x = x + R(x)
    assert np.linalg.norm(x - x_star) > 1e6
    jac = Jacobian()
    calls[0] = 0
    x = newton(R, np.zeros(6), 1e-12, 10, jac)
    assert np.allclose(x, x_star, atol=1e-9)
    assert jac.unstable == 3                  # the eigenvalues of Phi' below -1
    assert jac.sigma_min > 0.1
    assert calls[0] <= 6 + 4                  # one Jacobian (6 evaluations) and a couple of steps


def test_newton_on_a_nonlinear_map_and_the_kept_jacobian():
    def R(x):
        return np.array([-3 * x[0] + 0.2 * x[1] ** 2 - 1.0, np.sin(x[0]) - 2.5 * x[1] + 0.3])

    jac = Jacobian()
    x = newton(R, np.zeros(2), 1e-13, 30, jac)
    assert np.abs(R(x)).max() <= 1e-13
    before = jac.evaluations
    y = newton(R, x + 1e-3, 1e-13, 30, jac)   # kept (Broyden-updated) Jacobian: no new differences
    assert np.allclose(x, y, atol=1e-12) and jac.evaluations == before


def test_newton_reports_a_singular_interface_jacobian():
    """No solution: R(x) = x^2 + 1 (a fold has been passed); the failure names the Jacobian."""
    with pytest.raises(StepFailure) as info:
        newton(lambda x: x**2 + 1.0, np.array([0.5]), 1e-10, 20, Jacobian())
    assert info.value.cause == "newton" and "singular value" in str(info.value)


def test_iqn_converges_on_a_mildly_unstable_map_and_keeps_its_secants():
    R, x_star, _ = linear_map([-1.5, 0.2, 0.4, 0.0])
    secants: list = []
    x = iqn(R, np.zeros(4), 1e-12, 40, secants)
    assert np.allclose(x, x_star, atol=1e-9) and secants


def test_padded_jacobian_keeps_the_coupled_modes_and_decouples_the_new_ones():
    M, M2 = 2, 3
    j = Jacobian()
    j.matrix = np.arange(16.0).reshape(4, 4)
    J = j.padded(M, M2).matrix
    idx = [0, 1, 3, 4]                        # d_0, d_1 | e_1, e_2 in the layout of 2 * M2 unknowns
    assert np.array_equal(J[np.ix_(idx, idx)], j.matrix)
    assert J[2, 2] == -1.0 and J[5, 5] == -1.0 and J[2, [0, 1, 3, 4, 5]].tolist() == [0.0] * 5
