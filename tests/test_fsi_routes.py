"""The two fsi routes check each other (issue 11 item 4): route A (ALE) against route B
(boundary integrals + finite-element particle), where route A converges."""

from __future__ import annotations

import numpy as np
import pytest

coupled = pytest.importorskip("fsi.coupled")

from fsi import ale  # noqa: E402


@pytest.mark.slow
@pytest.mark.parametrize("alpha,eps,force", [(0.2, 0.05, 0.0), (0.2, 0.4, 10.0), (0.6, 0.05, 10.0), (0.8, 0.05, 0.0)])
def test_the_routes_agree_on_velocity_and_surface(alpha, eps, force):
    """V to 1e-6 relative and the surface to 1e-5 tube radii at the same material points, within
    the sum of the two routes' estimates, each route converged first (route A's surface only to
    1e-5: element-scale waves of a few 1e-6 at the equator do not go away with the order once
    the particle is squeezed to stretch ~0.7, see fsi.ale_model)."""
    a = ale.solve(alpha, eps, force, tol=1e-7, surface_tol=1e-5, samples=129)
    b = coupled.solve(alpha, eps, force, tol=1e-8, samples=129)
    assert a.converged and b.converged
    dV = abs(a.V - b.V) / abs(b.V)
    assert np.allclose(a.surface.theta, b.surface.theta)
    dx = np.max(np.hypot(a.surface.z - b.surface.z, a.surface.rho - b.surface.rho))
    assert dV <= 1e-6 and dx <= 1e-5
    # each route's estimate bounds its own error, so their sum bounds the difference
    assert dV <= a.error_estimate + b.error_estimate
    assert dx <= a.surface_error + b.surface_error
