"""Results of the fsi routes beyond one point (issue 11 item 4): the second-order velocity V^(2)(alpha),
where it changes sign, and how far in eps the model gets.

    python -m fsi.studies            # the tables (a few minutes on two cores)

- :func:`second_order_velocity` -- ``V^(2) = lim (V - V^(0))/eps^2`` by Richardson extrapolation
  over eps: ``d(eps) = (V(eps) - V(0))/eps^2`` at three eps on one mesh (the eps = 0 solve on
  the same mesh cancels the discretisation error of V^(0)), fitted by ``V2 + c1 eps + c2 eps^2``
  (V^(1) = 0, (2.77), so d is finite); the estimate is the larger of the change from one order
  lower and the change of the extrapolation when the largest eps is dropped (``V2 + c2 eps^2``).
- :func:`sign_change` -- the alpha at which V^(2) vanishes (the seed, Fig 2.4a: V falls with eps
  for alpha <= 0.6 and rises near contact).
- :func:`reach` -- continue in eps by either route until the solver stops; report the last
  eps, the cause, the particle's smallest principal stretch and its gap to the wall there (and
  route B's smallest singular value of the interface Jacobian: 0 at a fold).  Both routes stop
  once the stretch has fallen below the neo-Hookean surface instability, 0.544 (docs/fsi.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from harmonic import validate
from harmonic.exceptions import ContinuationError, ParameterError

from . import ale_post as post
from .ale_model import AleModel
from .continuation import Ramp, ramp
from .mesh import Resolution, resolution_for

EPS = (0.02, 0.04, 0.06)


@dataclass(frozen=True)
class SecondOrder:
    alpha: float
    V0: float
    V2: float
    estimate: float


def _d(alpha: float, res: Resolution, eps, **opts) -> tuple[float, np.ndarray]:
    m = AleModel(alpha, res, **opts)
    m.solve_linear()
    V0 = m.V
    d = []
    for e in eps:
        m.attempt(e)
        d.append((m.V - V0) / e**2)
    return V0, np.array(d)


def second_order_velocity(alpha: float, *, force: float = 0.0, poiseuille: bool = True,
                          order: int = 5, eps=EPS, h_particle: float | None = None) -> SecondOrder:
    """``V^(2)(alpha)`` by Richardson over eps (module docstring); estimate from order - 1
    (``h_particle``: a coarser or finer particle mesh than :func:`fsi.mesh.resolution_for`'s)."""
    alpha = validate.interval("alpha", alpha, 0.0, 1.0)
    base = resolution_for(1e-8, alpha)
    if h_particle is not None:
        base = Resolution(base.order, base.h, validate.interval("h_particle", h_particle, 0.0, 1.0),
                          base.half_length)
    eps = np.asarray(eps, float)
    out = []
    for k in (order - 1, order):
        V0, d = _d(alpha, Resolution(k, base.h, base.h_particle, base.half_length), eps,
                   force=force, poiseuille=poiseuille)
        out.append((V0, np.polyfit(eps, d, 2)[-1]))
    even = np.polyfit(eps[:2] ** 2, d[:2], 1)[-1]
    est = max(abs(out[1][1] - out[0][1]), abs(out[1][1] - even))
    return SecondOrder(alpha, out[1][0], float(out[1][1]), float(est))


def sign_change(lo: float = 0.6, hi: float = 0.8, *, force: float = 0.0, poiseuille: bool = True,
                order: int = 5, xtol: float = 2e-3) -> float:
    """The alpha in ``[lo, hi]`` where ``V^(2)`` changes sign (Brent's method)."""
    return float(brentq(lambda a: second_order_velocity(a, force=force, poiseuille=poiseuille, order=order).V2,
                        lo, hi, xtol=xtol))


@dataclass(frozen=True)
class Reach:
    """How far one route's continuation in eps got, and the state there."""

    alpha: float
    eps_reached: float
    cause: str
    min_stretch: float
    max_J_deviation: float
    route: str = "ale"
    gap: float = float("nan")           # 1 - max rho of the last converged shape
    sigma_min: float = float("nan")     # route B: smallest singular value of the interface Jacobian
    message: str = ""


def reach(alpha: float, *, route: str = "ale", eps_max: float = 2.0, force: float = 0.0,
          poiseuille: bool = True, res=None, control: Ramp | None = None) -> Reach:
    """Continue in eps towards ``eps_max`` by ``route`` ("ale" or "coupled") until the solver
    stops (route A: steps 0.1 down to 0.01 by default; route B: 0.1 down to 0.001); what
    stopped it and the particle's smallest principal stretch and gap there."""
    alpha = validate.interval("alpha", alpha, 0.0, 1.0)
    if route == "coupled":
        return _reach_coupled(alpha, eps_max, force, poiseuille, res, control)
    if route != "ale":
        raise ParameterError(f"route must be 'ale' or 'coupled', got {route!r}")
    res = res or resolution_for(1e-6, alpha, 1.0)
    control = control or Ramp(max_step=0.1, min_step=0.01)
    m = AleModel(alpha, res, force=force, poiseuille=poiseuille)
    m.solve_linear()
    msg = ""
    try:
        ramp(m.attempt, eps_max, start=0.0, start_state=m, control=control)
        cause, reached = "none (eps_max reached)", eps_max
    except ContinuationError as err:
        cause, reached, msg = err.cause, err.eps_reached, str(err)
    m.eps.Set(reached)
    stretch, jdev = post.strain_extremes(m)
    gap = 1.0 - float(np.max(post.surface(m, np.linspace(0.0, np.pi, 257)).rho))
    return Reach(alpha, reached, cause, stretch, jdev, "ale", gap, message=msg)


def _reach_coupled(alpha, eps_max, force, poiseuille, res, control) -> Reach:
    from .coupled import CoupledSolver, Resolution

    s = CoupledSolver(alpha, force, res=res or Resolution(), poiseuille=poiseuille)
    msg = ""
    try:
        s.continuation(eps_max, tol=1e-9, control=control or Ramp(max_step=0.1))
        cause, reached = "none (eps_max reached)", eps_max
    except ContinuationError as err:
        cause, reached, msg = err.cause, err.eps_reached, str(err)
    st = s.converged[-1]
    stretch, jdev, gap = s.diagnose(st)
    return Reach(alpha, reached, cause, stretch, jdev, "coupled", gap, s.jacobian.sigma_min, msg)


def main() -> None:  # pragma: no cover - the study itself, run by hand
    print("V2(alpha) = lim (V - V0)/eps^2, route A, Richardson over eps =", EPS)
    for f, pois, label in ((0.0, True, "f = 0, Poiseuille"), (10.0, False, "f = 10, no Poiseuille")):
        print(f"  {label}:")
        for a in (0.2, 0.4, 0.5, 0.6, 0.65, 0.7, 0.8):
            s = second_order_velocity(a, force=f, poiseuille=pois)
            print(f"    alpha {a:4.2f}  V0 {s.V0:.10f}  V2 {s.V2:+.6e}  (estimate {s.estimate:.1e})")
        try:
            print(f"    V2 = 0 at alpha = {sign_change(force=f, poiseuille=pois):.4f}")
        except ValueError:
            print("    V2 keeps its sign on [0.6, 0.8]")
    print("largest eps reached (route A: steps 0.1 down to 0.01; route B: 0.1 down to 0.001):")
    for route in ("ale", "coupled"):
        for f, pois in ((0.0, True), (10.0, True)):
            for a in (0.2, 0.4, 0.6, 0.8):
                r = reach(a, route=route, force=f, poiseuille=pois)
                print(f"  {route:7s} f {f:4.1f} alpha {a:.1f}: eps {r.eps_reached:.4f}  cause {r.cause}  "
                      f"min stretch {r.min_stretch:.3f}  max |J-1| {r.max_J_deviation:.1e}  gap {r.gap:.3f}  "
                      f"sigma_min {r.sigma_min:.1e}", flush=True)


if __name__ == "__main__":  # pragma: no cover
    main()
