"""Route A's results (issue 11 item 4): the sign of V^(2)(alpha) and where the model stops."""

from __future__ import annotations

import pytest

from fsi.continuation import Ramp
from fsi.mesh import Resolution
from fsi.studies import reach, second_order_velocity


@pytest.mark.slow
@pytest.mark.parametrize("force,poiseuille,below,above", [(0.0, True, 0.6, 0.7), (10.0, False, 0.6, 0.75)])
def test_second_order_velocity_changes_sign_between_small_and_large_particles(force, poiseuille, below, above):
    """The seed (Fig 2.4a, 2.7): V falls with eps for alpha <= 0.6 and rises near contact.
    V^(2) = lim (V - V^(0))/eps^2 by Richardson over eps; its estimate is far below |V^(2)|."""
    lo = second_order_velocity(below, force=force, poiseuille=poiseuille, order=4, h_particle=0.1)
    hi = second_order_velocity(above, force=force, poiseuille=poiseuille, order=4, h_particle=0.1)
    assert lo.V2 < -10 * lo.estimate
    assert hi.V2 > 10 * hi.estimate


@pytest.mark.slow
def test_a_large_particle_stops_where_its_surface_is_squeezed():
    """Near contact (alpha = 0.8) the continuation stops at small eps, with the cause named and
    the particle squeezed below the crease onset of a neo-Hookean surface (stretch ~0.65) or
    the weak incompressibility visibly violated pointwise -- not a silent number."""
    r = reach(0.8, eps_max=0.6, res=Resolution(4, 0.5, 0.06, 2.4), control=Ramp(max_step=0.1, min_step=0.05))
    assert r.cause in ("newton", "inversion", "contact")
    assert 0.05 < r.eps_reached < 0.4
    assert r.min_stretch < 0.75 or r.max_J_deviation > 0.02
