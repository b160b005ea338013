"""Route B's particle: the reference half-disc ``z^2 + rho^2 < alpha^2`` (Lagrangian frame) with
the incompressible neo-Hookean forms of :mod:`fsi.solid` (mixed ``u``-``p``, Taylor-Hood of order
``k``/``k - 1``, curved elements) under a dead surface load given as Chebyshev series in
``cos Theta`` (the fluid traction mapped by Nanson's formula (2.80)-(2.81)) and the axial body
force; the mean axial displacement pinned by a multiplier (2.100).  Newton with a kept
Jacobian; the interface displacement read back as its cosine/sine series in ``Theta``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from . import solid
from .continuation import StepFailure
from .ngs import require

if TYPE_CHECKING:
    from .coupled import Resolution


class Solid:
    """The reference half-disc, the mixed neo-Hookean residual with a parametrised load, Newton."""

    def __init__(self, alpha: float, res: Resolution):
        ngs = require()
        from netgen.geom2d import SplineGeometry

        self.ngs, self.alpha, self.res = ngs, alpha, res
        geo = SplineGeometry()
        a = alpha
        P = [geo.AppendPoint(*q) for q in [(a, 0), (a, a), (0, a), (-a, a), (-a, 0)]]
        geo.Append(["spline3", P[0], P[1], P[2]], bc="interface", leftdomain=1, rightdomain=0)
        geo.Append(["spline3", P[2], P[3], P[4]], bc="interface", leftdomain=1, rightdomain=0)
        geo.Append(["line", P[4], P[0]], bc="axis", leftdomain=1, rightdomain=0)
        self.mesh = mesh = ngs.Mesh(geo.GenerateMesh(maxh=res.h * a))
        mesh.Curve(res.order)
        V = ngs.VectorH1(mesh, order=res.order, dirichlety="axis")
        Q = ngs.H1(mesh, order=res.order - 1)
        self.X = X = V * Q * ngs.NumberSpace(mesh)
        (u, p, lam), (d, q, mu) = X.TnT()
        self.eps = ngs.Parameter(0.0)
        self.force = ngs.Parameter(0.0)
        M = res.modes
        r = ngs.sqrt(ngs.x**2 + ngs.y**2)
        c, s = ngs.x / r, ngs.y / r
        T = [ngs.CF(1.0), c]
        for _ in range(2, M):
            T.append(2 * c * T[-1] - T[-2])
        self.lz = [ngs.Parameter(0.0) for _ in range(M)]
        self.lr = [ngs.Parameter(0.0) for _ in range(M)]
        Lz = sum(pk * tk for pk, tk in zip(self.lz, T))
        Lr = s * sum(pk * tk for pk, tk in zip(self.lr, T))
        y = ngs.y
        self.a = ngs.BilinearForm(X)
        self.a += ((solid.residual(u, p, d, q, self.eps, self.force) + (lam * d[0] + mu * u[0]) * y)
                   .Compile() * ngs.dx)
        self.a += (-(Lz * d[0] + Lr * d[1]) * y).Compile() * ngs.ds("interface")
        self.gf = ngs.GridFunction(X)
        th = ngs.atan2(ngs.y, ngs.x)
        ug = self.gf.components[0]
        self._proj = ngs.CF(tuple(ngs.cos(k * th) * ug[0] / r for k in range(M))
                            + tuple(ngs.sin(k * th) * ug[1] / r for k in range(1, M + 1)))
        self._bnd = mesh.Boundaries("interface")
        self.newton_iterations = 0
        self.factorisations = 0
        self._inv = None
        self._free = np.array(list(self.X.FreeDofs()), dtype=bool)

    def set_load(self, gz: np.ndarray, gr: np.ndarray) -> None:
        for p, v in zip(self.lz, gz):
            p.Set(float(v))
        for p, v in zip(self.lr, gr):
            p.Set(float(v))

    def solve(self, tol: float = 1e-12, maxit: int = 30) -> None:
        """Newton on the solid with the Jacobian kept between calls while it contracts well
        (the load changes little from one interface iteration to the next); refactorised when
        a step reduces the correction by less than 4x; restarted from the initial state with a
        fresh Jacobian when a kept one diverges, and then damped (:meth:`_newton`)."""
        w = self.gf.vec
        w0 = w.CreateVector()
        w0.data = w
        passes = ([] if self._inv is None else [False]) + [False, True]  # kept, fresh, fresh + damped
        for i, damped in enumerate(passes):
            if i > 0:
                w.data = w0
                self._inv = None
            try:
                return self._newton(tol, maxit, damped=damped)
            except StepFailure:
                if i == len(passes) - 1:
                    w.data = w0
                    self._inv = None
                    raise

    def _residual_norm(self, w, r) -> float:
        self.a.Apply(w, r)
        return float(np.linalg.norm(r.FV().NumPy()[self._free]))

    def _newton(self, tol: float, maxit: int, damped: bool = False) -> None:
        """Newton steps; ``damped``: a fresh Jacobian every step and backtracking on the
        residual norm (halving the step up to 8 times) -- the retry after a diverged pass."""
        w = self.gf.vec
        r = w.CreateVector()
        du = w.CreateVector()
        w_old = w.CreateVector()
        last = math.inf
        for it in range(maxit):
            if self._inv is None or damped:
                self.a.AssembleLinearization(w)
                self._inv = self.a.mat.Inverse(self.X.FreeDofs(), inverse="umfpack")
                self.factorisations += 1
            if damped:
                r0 = self._residual_norm(w, r)
            else:
                self.a.Apply(w, r)
            du.data = self._inv * r
            w_old.data = w
            w.data -= du
            if damped:
                lam = 1.0
                while self._residual_norm(w, r) > (1 - 1e-4 * lam) * r0 and lam > 2**-8:
                    lam *= 0.5
                    w.data = w_old - lam * du
                du.data = lam * du
            step = du.Norm() / max(w.Norm(), 1e-300)
            if not math.isfinite(step):
                raise StepFailure("nonfinite", "the solid Newton iteration produced non-finite values", it + 1)
            if step < tol:
                self.newton_iterations += it + 1
                return
            if not damped and (step > 4.0 * last or (it > 3 and step > 0.9 * last)):
                raise StepFailure("newton", f"the solid Newton iteration diverged (step {step:.2e})", it + 1)
            if step > 0.25 * last:
                self._inv = None
            last = step
        raise StepFailure("newton", f"the solid Newton iteration did not converge (step {step:.2e})", maxit)

    def trace(self) -> tuple[np.ndarray, np.ndarray]:
        """Series ``(d, e)`` of the interface displacement (``dTheta = ds / r``)."""
        ngs = self.ngs
        v = np.array(ngs.Integrate(self._proj, self.mesh, ngs.BND, definedon=self._bnd,
                                   order=2 * self.res.order + 6))
        M = self.res.modes
        d, e = v[:M] * (2 / math.pi), v[M:] * (2 / math.pi)
        d[0] *= 0.5
        return d, e

    def multiplier(self) -> float:
        return float(self.gf.components[2].vec[0])

    def volume(self, eps: float) -> float:
        """Current volume ``2 pi int J rho dX``."""
        ngs = self.ngs
        from . import axisym

        H = axisym.grad(self.gf.components[0])
        J = solid.deformation_gradient(H, eps).det()
        return float(2 * math.pi * ngs.Integrate(J * ngs.y * ngs.dx, self.mesh))

    def stretch(self, eps: float) -> tuple[float, float]:
        """``(smallest principal stretch, largest |J - 1|)`` of the current state
        (:func:`fsi.solid.stretch_extremes`)."""
        return solid.stretch_extremes(self.mesh, self.gf.components[0], eps, self.res.order)
