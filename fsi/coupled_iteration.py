"""Iterations for route B's interface equation ``R(x) = Phi(x) - x = 0`` (pure algorithms).

``x`` is the interface displacement series, ``Phi`` one fluid solve on the current shape plus
one solid solve under its load (:class:`fsi.coupled.CoupledSolver`).  The plain fixed point
``x <- Phi(x)`` converges only while every eigenvalue of ``Phi'`` lies in the unit disc; the
partitioned map of a particle in a tube has real eigenvalues below -1 once eps is moderate
(alpha = 0.6: -2.7 at eps = 0.34, -6 at 0.4, ten below -1 at 0.42; alpha = 0.8: nine at 0.3), so:

* :func:`iqn` -- interface quasi-Newton with least-squares Jacobian (IQN-ILS: Anderson mixing
  of the outputs), secant columns kept from one continuation step to the next; cheap, and
  enough while the spectrum of ``Phi'`` stays moderate;
* :func:`newton` -- Newton on ``R`` with a finite-difference Jacobian (one map evaluation per
  unknown), updated by Broyden's rank-one formula between refreshes and kept across steps
  (:class:`Jacobian`); converges wherever the solution branch is regular, i.e. until ``R'``
  becomes singular (a fold: the steady solution is lost) -- its smallest singular value is
  kept to say so.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .continuation import StepFailure

Residual = Callable[[np.ndarray], np.ndarray]


def iqn(R: Residual, x: np.ndarray, tol: float, maxit: int, secants: list, keep: int = 60) -> np.ndarray:
    """IQN-ILS from ``x``; ``secants`` (pairs of residual and output differences) is kept and
    extended in place.  Returns the ``x`` whose evaluation had ``max |R(x)| <= tol``."""
    r = R(x)
    y = x + r
    prev = None
    for _ in range(maxit):
        if np.abs(r).max() <= tol:
            return x
        if prev is not None:
            secants.append((r - prev[0], y - prev[1]))
            del secants[:-keep]
        prev = (r, y)
        if secants:
            Vm = np.column_stack([v for v, _ in secants])
            Wm = np.column_stack([w for _, w in secants])
            c = np.linalg.lstsq(Vm, -r, rcond=1e-12)[0]
            x = y + Wm @ c
        else:
            x = x + 0.1 * r  # no curvature known yet: a small relaxed step
        r = R(x)
        y = x + r
    if np.abs(r).max() <= tol:
        return x
    secants.clear()
    raise StepFailure("newton", f"the interface quasi-Newton iteration did not converge "
                      f"(residual {np.abs(r).max():.2e})", maxit)


class Jacobian:
    """The Jacobian ``R'(x)`` of the interface residual, kept between Newton solves.

    ``matrix`` is None until the first finite-difference evaluation; ``fresh`` says whether it
    was evaluated (not updated) at the current iterate; ``sigma_min`` and ``unstable`` are the
    smallest singular value of the last fresh ``R'`` and the number of eigenvalues of
    ``Phi' = R' + I`` below -1 (why the fixed point fails)."""

    def __init__(self) -> None:
        self.matrix: np.ndarray | None = None
        self.fresh = False
        self.evaluations = 0
        self.sigma_min = np.nan
        self.unstable = 0

    def evaluate(self, R: Residual, x: np.ndarray, r: np.ndarray, h: float = 1e-6) -> None:
        """Forward differences, one map evaluation per unknown."""
        n = x.size
        J = np.empty((n, n))
        step = h * max(1.0, float(np.abs(x).max()))
        for j in range(n):
            xj = x.copy()
            xj[j] += step
            J[:, j] = (R(xj) - r) / step
        self.matrix, self.fresh = J, True
        self.evaluations += n
        self.sigma_min = float(np.linalg.svd(J, compute_uv=False)[-1])
        ev = np.linalg.eigvals(J + np.eye(n))
        self.unstable = int(np.sum((np.abs(ev.imag) < 1e-9) & (ev.real < -1.0)))

    def broyden(self, s: np.ndarray, dr: np.ndarray) -> None:
        """Rank-one update with the step ``s`` and the residual change ``dr``."""
        J = self.matrix
        self.matrix = J + np.outer(dr - J @ s, s) / float(s @ s)
        self.fresh = False

    def padded(self, M: int, M2: int) -> Jacobian:
        """This Jacobian for a series of ``M2 >= M`` terms per component (layout ``d_0..d_{M-1},
        e_1..e_M``): the new modes decoupled, ``R' = -I`` there (``Phi`` barely sees them)."""
        out = Jacobian()
        if self.matrix is not None:
            idx = np.concatenate([np.arange(M), M2 + np.arange(M)])
            J = -np.eye(2 * M2)
            J[np.ix_(idx, idx)] = self.matrix
            out.matrix = J
        return out


def newton(R: Residual, x: np.ndarray, tol: float, maxit: int, jac: Jacobian) -> np.ndarray:
    """Newton on ``R`` from ``x`` with the kept Jacobian ``jac`` (Broyden-updated; evaluated
    afresh at the start when absent and whenever a step fails to reduce ``|R|``, then halved
    up to four times).  Returns the ``x`` whose evaluation had ``max |R(x)| <= tol``."""
    r = R(x)
    if jac.matrix is None:
        jac.evaluate(R, x, r)
    for _ in range(maxit):
        norm = float(np.abs(r).max())
        if norm <= tol:
            return x
        s = -np.linalg.solve(jac.matrix, r)
        for half in range(5):
            x1 = x + s
            r1 = R(x1)
            if float(np.abs(r1).max()) < norm:
                break
            if not jac.fresh:
                jac.evaluate(R, x, r)
                s = -np.linalg.solve(jac.matrix, r)
            elif half < 4:
                s = 0.5 * s
        else:
            raise StepFailure("newton", _stuck(jac, norm), 0)
        jac.broyden(x1 - x, r1 - r)
        x, r = x1, r1
    if float(np.abs(r).max()) <= tol:
        return x
    raise StepFailure("newton", _stuck(jac, float(np.abs(r).max())), maxit)


def _stuck(jac: Jacobian, norm: float) -> str:
    return (f"the interface Newton iteration did not converge (residual {norm:.2e}; smallest singular "
            f"value of the interface Jacobian {jac.sigma_min:.2e}, {jac.unstable} eigenvalues of the "
            "fixed-point map below -1)")
