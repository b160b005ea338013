"""The shared fsi core without finite elements: the continuation in eps."""

from __future__ import annotations

import numpy as np
import pytest

from fsi.continuation import Ramp, StepFailure, ramp
from harmonic.exceptions import ContinuationError


def _solver(limit: float, max_jump: float):
    """A toy solver: converges at eps <= limit when the step from its last point is small."""
    state = {"eps": 0.0}

    def attempt(eps):
        if eps > limit:
            raise StepFailure("newton", f"eps={eps} beyond {limit}", 7, [1.0, 2.0])
        if abs(eps - state["eps"]) > max_jump:
            raise StepFailure("newton", "step too large", 9)
        state["eps"] = eps
        return dict(state), 3, [1e-3, 1e-9]

    return attempt


def test_ramp_reaches_the_target_retrying_smaller_steps():
    state, history = ramp(_solver(1.0, 0.1), 0.6, control=Ramp(max_step=0.5))
    assert state["eps"] == pytest.approx(0.6)
    assert any(not s.accepted for s in history)            # it had to retry
    accepted = [s.eps for s in history if s.accepted]
    assert np.all(np.diff(accepted) > 0) and max(np.diff([0.0] + accepted)) <= 0.1 + 1e-12


def test_ramp_error_carries_the_last_converged_point():
    with pytest.raises(ContinuationError) as err:
        ramp(_solver(0.33, 0.2), 0.6, control=Ramp(max_step=0.2, min_step=1e-3),
             finish=lambda s, e: ("result", s["eps"], e))
    e = err.value
    assert e.cause == "newton"
    assert 0.33 - 1e-3 <= e.eps_reached <= 0.33
    assert e.last_converged == ("result", e.eps_reached, e.eps_reached)
    assert "eps=" in str(e) and f"{e.eps_reached:.6g}" in str(e)
