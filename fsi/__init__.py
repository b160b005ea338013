"""Finite deformation of an elastic particle on the axis of a tube (the seed's Section 2.5).

Two independent routes that check each other:

- ``route="ale"`` -- :mod:`fsi.ale`, the seed's monolithic arbitrary Lagrangian-Eulerian
  finite-element model (fluid, particle and mesh motion in one Newton iteration);
- ``route="coupled"`` -- :mod:`fsi.coupled`, boundary integrals for the fluid on the current
  shape coupled to a finite-element particle.

Shared pieces: :mod:`fsi.solid` (the neo-Hookean particle), :mod:`fsi.continuation`
(ramp-and-retry in eps), :class:`fsi.result.FsiSolution` (the common result).  The finite
elements are NGSolve's (``pip install ngsolve``); importing :mod:`fsi` alone does not need it.
"""

from __future__ import annotations

from harmonic.exceptions import ContinuationError, ParameterError

from .result import FsiSolution, Prediction, Surface

ROUTES = ("ale", "coupled")


def solve(alpha: float, eps: float, force: float = 0.0, *, route: str = "ale", **options) -> FsiSolution:
    """Solve the finite-deformation problem by one route.

    Parameters
    ----------
    alpha, eps, force :
        Undeformed radius (tube radius 1), strain scale eps > 0, axial body force f.  A
        coated cell (``darcy=...`` given, or a :class:`harmonic.particle.CoatedCell`) goes to
        :func:`fsi.coated.solve` (route "ale" only).
    route : {"ale", "coupled"}
        Which model (see the module docstring).
    **options :
        Passed to the route's ``solve`` (``velocity``, ``poiseuille``, ``tol``, ...; every route
        takes ``start=``, a previous result of the same scene at another eps: the warm start of
        a sweep in eps, see :attr:`fsi.result.FsiSolution.state`).
    """
    if route == "ale" and (options.get("darcy") is not None or getattr(alpha, "coated", False)):
        from . import coated  # the hydrogel-coated cell (Chapter 4): fsi.coated

        if force != 0.0:
            raise ParameterError("force: a coated cell is force free in this model (Chapter 4); use force = 0")
        return coated.solve(alpha, eps, **options)
    if route == "ale":
        from . import ale

        return ale.solve(alpha, eps, force, **options)
    if route == "coupled":
        try:
            from . import coupled
        except ImportError as exc:
            if "fsi.coupled" in str(exc) or "coupled" in str(exc):
                raise ParameterError("route='coupled' (fsi.coupled) is not available in this version") from None
            raise
        return coupled.solve(alpha, eps, force, **options)
    raise ParameterError(f"route must be one of {ROUTES}, got {route!r}")


__all__ = ["ContinuationError", "FsiSolution", "Prediction", "ROUTES", "Surface", "solve"]
