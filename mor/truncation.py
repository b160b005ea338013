"""Truncation control of the method of reflections: the predicted number of modes, the
sequence ``N -> N + N/4``, and what is compared between two truncations -- all under the one
refinement driver :func:`harmonic.refine.refine`.
"""

from __future__ import annotations

import numpy as np

from harmonic import faxen
from harmonic.refine import Refinement, changes, modes_for_tol, refine
from harmonic.response import RigidSphere

from . import rigid
from .modal import ModalSolution, solve_modes

EPS = np.finfo(float).eps


def predicted_modes(alpha: float, tol: float) -> int:
    """Even modes for K, D to ``tol`` (:func:`harmonic.refine.modes_for_tol`), for the
    tolerance over the truncation error's prefactor ``C = max(1, 0.3 (1 - alpha)**-1.5)``.

    The error of K at ``N`` modes is about ``C exp(-5.3 N sqrt(1 - alpha))`` with a
    prefactor that grows as the gap closes (measured: at most 0.3 for alpha <= 0.6, 3-5 at
    0.8, 8 at 0.85, 15 at 0.9, 40 at 0.95); the plain rate left the first pair short of
    ``tol`` for alpha >= 0.9, and a third truncation was solved.  With ``C`` none is needed
    for alpha <= 0.98 at tol 1e-2 .. 1e-12, and ``N`` is unchanged for alpha <= 0.6."""
    return modes_for_tol(alpha, tol / max(1.0, 0.3 * (1.0 - alpha) ** -1.5))


def difference(force: float, velocity: float | None):
    """The change of every bounded result between two truncations, each as ``tol`` bounds it
    (:func:`harmonic.faxen.observables`, :func:`harmonic.refine.changes`)."""

    def observe(m: ModalSolution) -> dict[str, tuple[float, ...]]:
        return faxen.observables(m.D, m.K, m.alpha, force, velocity, m.pressure_drops)

    return lambda a, b: changes(observe(a), observe(b))


def traction_diff(a: ModalSolution, b: ModalSolution) -> float:
    """Max-norm change of the surface tractions, relative to their max-norm."""
    m = 2 * int(b.modes_P.n.max()) + 16
    theta = np.linspace(0.0, np.pi, m)
    worst = 8 * EPS
    for ta, tb in zip(a.tractions, b.tractions):
        pa, pb = ta.evaluate(theta), tb.evaluate(theta)
        # one scale for both components: a shear traction that vanishes (perfect slip)
        # must not be measured relative to its own rounding noise
        scale = max(max(np.abs(c).max() for c in pb), 1e-300)
        for ca, cb in zip(pa, pb):
            worst = max(worst, float(np.abs(ca - cb).max() / scale))
    return worst


def finer(n: int, cap: int) -> int:
    return min(cap, n + max(2, n // 4))


def converge(alpha: float, n: int, tol: float, cap: int, difference, fixed: bool,
             response=None, best_effort: bool = True, known: dict | None = None) -> Refinement:
    """Truncations ``n, n + n/4, ...`` up to ``cap`` under :func:`harmonic.refine.refine`;
    ``known`` holds truncations already solved (the fast rigid pair, :mod:`mor.rigid`)."""

    def step(m: int, _s: ModalSolution) -> int | None:
        f = finer(m, cap)
        return f if f > m else None

    def coarser(m: int) -> int | None:
        return max(1, m - max(2, m // 5)) if m > 1 else None

    known = known or {}
    rigid_sphere = response is None or isinstance(response, RigidSphere)

    def solve(m: int):
        if m in known:
            return known[m]
        if rigid_sphere and m >= 2:  # the fast single truncation, when its rounding bound allows tol
            fine = rigid.levels(alpha, None, m)[m]
            if fine.rounding <= tol / 8:
                return fine
        return solve_modes(alpha, m, response, need=tol)

    return refine(solve, n, step, difference, tol,
                  coarser=coarser, fixed=fixed, floor=lambda ms: ms.rounding, best_effort=best_effort)
