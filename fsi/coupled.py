"""Route B: an elastic particle at finite deformation by boundary integrals + finite elements.

No fluid mesh.  The fluid is solved by :mod:`bie.curve` on the *current* shape (a rigid body
of revolution translating at ``V``: the solid is at rest in the particle frame, so the
surface velocity is ``V e_z``), the solid by NGSolve on the reference half-disc
``z^2 + rho^2 < alpha^2`` in the Lagrangian frame (the incompressible neo-Hookean forms of
:mod:`fsi.solid`, mixed ``u``-``p``, Taylor-Hood of order ``k``/``k - 1``, curved elements), and
the two meet at the interface.

Unknown: the interface displacement, as the series ``u_z(Theta) = sum_k d_k cos(k Theta)``,
``u_rho(Theta) = sum_k e_k sin(k Theta)`` in the reference polar angle ``Theta`` (the material
label; scaled displacement ``u``, the point ``X`` moves to ``X + eps u``, (2.17)).  Then the
current generating curve is itself a sine/cosine series in ``Theta``,
``rho = alpha sin Theta + eps sum e_k sin k Theta``, ``z = alpha cos Theta + eps sum d_k cos k Theta``
(:meth:`harmonic.curve.GeneratingCurve.from_series`), and one evaluation of the interface map
``Phi`` is:

1. bie on the current curve: both unit problems, ``K, D`` of the deformed shape (referred to
   the undeformed radius ``alpha``), ``V = D/K + vol f/(6 pi alpha K)`` from the force balance
   (2.14), (2.45) -- or the force from a prescribed ``V`` -- and the traction ``f = f_P + V f_T``;
2. Nanson's formula (2.80)-(2.81): the load per reference area is ``P N = f dS/dS_X`` with
   ``dS/dS_X = rho |x_Theta| / (alpha^2 sin Theta)`` (surfaces of revolution), expanded in
   Chebyshev polynomials of ``cos Theta`` (``sin Theta`` times them for the radial part);
3. the solid: Newton on the residual of (2.92)-(2.93) with this dead load and the axial body
   force, the mean axial displacement pinned by a multiplier (2.100) -- which measures the
   residual of the force balance;
4. the new interface series from the trace (orthogonal projection on the boundary).

The fixed point ``Phi(x) = x`` is found by Anderson mixing (:func:`scipy.optimize.anderson`)
and continued in ``eps`` by the shared ramp-and-retry (:func:`fsi.continuation.ramp`).
The estimate is one refinement of every resolution at once (order + 1, smaller elements,
more series terms, finer bie panels), started from the converged state.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from numpy.polynomial import chebyshev as C

from bie.curve import solve_curve_once
from bie.discrete import Resolution as BieResolution
from bie.geometry import curve_edges
from harmonic import validate
from harmonic.curve import GeneratingCurve
from harmonic.exceptions import ConvergenceError, ParameterError

from . import solid
from .continuation import Ramp, StepFailure, ramp
from .ngs import require

CONTACT_GAP = 2e-3  # a current shape closer to the wall than this stops the iteration ("contact")


@dataclass(frozen=True)
class Resolution:
    """One resolution of route B: finite-element order and element size (on ``alpha``),
    series terms of the interface, bie panel refinement and wavenumber decay."""

    order: int = 5
    h: float = 0.5
    modes: int = 28
    bie_refine: float = 0.35
    decay: float = 30.0

    def finer(self) -> Resolution:
        return Resolution(self.order + 1, self.h * 0.75, self.modes + 8, self.bie_refine * 1.4, self.decay + 4.0)


class _Solid:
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


@dataclass
class CoupledState:
    """A converged (or current) state of route B at one ``eps``."""

    eps: float
    x: np.ndarray  # interface series (d_0..d_{M-1}, e_1..e_M) of the scaled displacement
    V: float
    force: float
    K: float
    D: float
    dP_extra: float
    curve: GeneratingCurve
    iterations: int
    residuals: list = field(default_factory=list)
    multiplier: float = 0.0
    volume: float = 0.0


class CoupledSolver:
    """Route B at one resolution: the interface map, its fixed point, continuation in eps.

    Parameters
    ----------
    alpha : float
        Undeformed radius over the tube radius, in (0, 1).
    force, velocity : float
        Body force per unit volume (V from the force balance), or V prescribed (the force
        from it).
    res : Resolution
    """

    def __init__(self, alpha: float, force: float = 0.0, velocity: float | None = None,
                 res: Resolution = Resolution(), poiseuille: bool = True):
        self.alpha, self.force0, self.velocity, self.res = alpha, force, velocity, res
        self.poiseuille = poiseuille  # False: no Poiseuille flow, the particle driven by the force alone
        self.solid = _Solid(alpha, res)
        M = res.modes
        self.M = M
        self.bres = BieResolution(res.bie_refine, res.decay, 12.0)
        self.edges = curve_edges(GeneratingCurve.sphere(alpha), res.bie_refine, 1.0 - alpha)
        k = np.arange(M)
        self.xq = np.cos(math.pi * (k + 0.5) / M)  # Chebyshev points in cos(Theta)
        self.thq = np.arccos(self.xq)
        self.evaluations = 0
        self.interior_pressure = False  # a uniform pressure does not deform the incompressible solid
        self.converged: list[CoupledState] = []  # the last two converged states (secant predictor)
        # "anderson" (scipy; fewest evaluations for one point from the eps -> 0 state), "iqn"
        # (secant columns kept across calls: the continuation's choice) or "krylov" (scipy)
        self.method = "anderson"
        self.secants: list[tuple[np.ndarray, np.ndarray]] = []  # IQN-ILS columns kept across calls

    def curve(self, x: np.ndarray, eps: float) -> GeneratingCurve:
        M, a = self.M, self.alpha
        sin = eps * x[M:].copy()
        cos = eps * x[:M].copy()
        sin[0] += a
        cos[1] += a
        return GeneratingCurve.from_series(sin, cos, label="deformed", check=False)

    def fluid(self, curve: GeneratingCurve):
        rho, _ = curve.point(np.linspace(0, math.pi, 257))
        if np.any(rho[1:-1] <= 0) or not curve.point(np.array([0.0]))[1][0] > curve.point(np.array([math.pi]))[1][0]:
            raise StepFailure("inversion", "the interface turned inside out")
        if curve.alpha > 1.0 - CONTACT_GAP:
            raise StepFailure("contact", f"the particle reaches the wall (max rho = {curve.alpha:.6g})")
        d = solve_curve_once(curve, "green", self.bres, edges=self.edges, alpha=self.alpha,
                             interior_pressure=self.interior_pressure)
        vol = curve.volume
        D = d.D if self.poiseuille else 0.0
        if self.velocity is None:
            force = self.force0
            V = D / d.K + vol * force / (6 * math.pi * self.alpha * d.K)
        else:
            V = self.velocity
            force = (d.K * V - D) * 6 * math.pi * self.alpha / vol
        return d, V, force

    def load(self, V: float) -> np.ndarray:
        """Weights of the unit problems (P, T) in the flow: ``P + V T``, or ``V T`` without
        Poiseuille flow."""
        return np.array([1.0 if self.poiseuille else 0.0, V])

    def state(self, eps, x, info, residuals, evaluations) -> CoupledState:
        d, V, force, curve = info
        dpp, dpt = d.dP_unit
        dp = (dpp if self.poiseuille else 0.0) + V * dpt
        return CoupledState(eps, x, V, force, d.K, d.D, dp, curve, evaluations, residuals,
                            self.solid.multiplier(), self.solid.volume(eps))

    def phi(self, x: np.ndarray, eps: float) -> tuple[np.ndarray, tuple]:
        """One evaluation of the interface map."""
        self.evaluations += 1
        curve = self.curve(x, eps)
        d, V, force = self.fluid(curve)
        fz2, fr2 = d.traction_at(self.thq)
        c = self.load(V)
        fz, fr = fz2 @ c, fr2 @ c
        r1, z1 = curve.evaluate(self.thq, 1)
        rho = curve.point(self.thq)[0]
        s = np.sin(self.thq)
        nanson = rho * np.hypot(r1, z1) / (self.alpha**2 * s)  # dS / dS_X (2.80)
        gz = C.chebfit(self.xq, fz * nanson, self.M - 1)
        gr = C.chebfit(self.xq, fr * nanson / s, self.M - 1)
        sd = self.solid
        sd.eps.Set(eps)
        sd.force.Set(force)
        sd.set_load(gz, gr)
        sd.solve()
        dd, ee = sd.trace()
        return np.concatenate([dd, ee]), (d, V, force, curve)

    def fixed_point(self, eps: float, x0: np.ndarray, tol: float = 1e-10, maxit: int = 40) -> CoupledState:
        """Anderson-accelerated fixed point of the interface map at ``eps`` (``tol`` on the
        max-norm of ``Phi(x) - x``, scaled displacement)."""
        from scipy.optimize import NoConvergence, anderson, newton_krylov

        residuals = []
        start = self.evaluations
        last = {}

        def R(x):
            y, info = self.phi(x, eps)
            last["x"], last["info"] = x.copy(), info
            r = y - x
            residuals.append(float(np.abs(r).max()))
            if not np.all(np.isfinite(r)):
                raise StepFailure("nonfinite", "non-finite interface residual", len(residuals), residuals)
            return r

        if self.method == "iqn":
            x = self._iqn(R, x0, tol, maxit)
            return self.state(eps, x, last["info"], residuals, self.evaluations - start)
        try:
            if self.method == "krylov":
                x = newton_krylov(R, x0, f_tol=tol, maxiter=maxit, method="lgmres", inner_maxiter=20)
            else:
                x = anderson(R, x0, alpha=1.0, M=5, f_tol=tol, maxiter=maxit)
        except NoConvergence as exc:
            raise StepFailure("newton", f"the interface iteration did not converge (residual "
                              f"{residuals[-1]:.2e})", len(residuals), residuals) from exc
        if not np.array_equal(last["x"], x):
            R(x)
        return self.state(eps, x, last["info"], residuals, self.evaluations - start)

    def _iqn(self, R, x: np.ndarray, tol: float, maxit: int, keep: int = 60) -> np.ndarray:
        """Interface quasi-Newton with least-squares Jacobian (IQN-ILS, i.e. Anderson mixing of
        the outputs ``Phi(x)``), whose secant columns are kept from one call to the next: the
        continuation in eps then starts each step with the previous steps' curvature.  Needed
        because the partitioned map has several eigenvalues below -1 from eps ~ 0.3 on
        (alpha = 0.6: -2.7 at 0.34, -6 at 0.4), where the plain fixed point diverges.
        Returns the x whose last evaluation had ``max |Phi(x) - x| <= tol``."""
        r = R(x)
        y = x + r
        prev = None
        for _ in range(maxit):
            if np.abs(r).max() <= tol:
                return x
            if prev is not None:
                self.secants.append((r - prev[0], y - prev[1]))
                self.secants = self.secants[-keep:]
            prev = (r, y)
            if self.secants:
                Vm = np.column_stack([v for v, _ in self.secants])
                Wm = np.column_stack([w for _, w in self.secants])
                c = np.linalg.lstsq(Vm, -r, rcond=1e-12)[0]
                x = y + Wm @ c
            else:
                x = x + 0.1 * r  # no curvature known yet: a small relaxed step
            r = R(x)
            y = x + r
        if np.abs(r).max() <= tol:
            return x
        self.secants.clear()
        raise StepFailure("newton", f"the interface iteration did not converge (residual {np.abs(r).max():.2e})",
                          maxit, [])

    def continuation(self, eps: float, start: CoupledState | None = None, tol: float = 1e-10,
                     control: Ramp | None = None) -> tuple[CoupledState, list]:
        """Ramp from ``start`` (default the undeformed particle, eps = 0) to ``eps``; the initial
        guess of each step is the secant through the last two converged states (kept on the
        solver, so that a sweep of calls continues the same branch)."""
        state = start
        if state is None:
            state = self.fixed_point(0.0, np.zeros(2 * self.M), tol)
        prev = [st for st in self.converged if st.eps != state.eps][-1:] + [state]

        def attempt(e):
            if len(prev) >= 2 and prev[-1].eps != prev[-2].eps:
                a, b = prev[-2], prev[-1]
                guess = b.x + (b.x - a.x) * (e - b.eps) / (b.eps - a.eps)
            else:
                guess = prev[-1].x
            self.method = "iqn" if prev[-1].eps > 0 else "anderson"
            st = self.fixed_point(e, guess, tol)
            prev.append(st)
            self.converged = [prev[-2], st]
            return st, st.iterations, st.residuals

        if eps == state.eps:
            return state, []
        return ramp(attempt, eps, start=state.eps, start_state=state, control=control or Ramp(max_step=0.2))


def _padded(x: np.ndarray, M: int, M2: int) -> np.ndarray:
    out = np.zeros(2 * M2)
    out[:M], out[M2:M2 + M] = x[:M], x[M:]
    return out


def surface_of(solver: CoupledSolver, state: CoupledState, theta: np.ndarray):
    """The deformed surface at reference angles ``theta``: current ``(z, rho)``, the
    displacement ``x - X`` and the fluid traction (with its interior-pressure gauge)."""
    from .result import Surface

    c = state.curve
    rho, z = c.point(theta)
    a = solver.alpha
    d = solve_curve_once(c, "green", solver.bres, edges=solver.edges, alpha=a)
    fz, fr = d.traction_at(theta)
    v = solver.load(state.V)
    return Surface(theta, z, rho, z - a * np.cos(theta), rho - a * np.sin(theta), fz @ v, fr @ v)


def solve(alpha: float, eps: float, force: float = 0.0, *, velocity: float | None = None,
          poiseuille: bool = True, tol: float = 1e-6, surface_tol: float = 1e-4, res: Resolution = Resolution(),
          allow_unconverged: bool = False, samples: int = 201, start=None):
    """Finite-deformation elastic particle on the tube axis by route B (bie + FE, no fluid mesh).

    Parameters
    ----------
    alpha : float
        Undeformed radius over the tube radius, in (0, 1).
    eps : float
        The strain parameter ``mu_f V0 / (mu_s rho0)`` (2.17), > 0.
    force, velocity : float
        Axial body force per unit volume (V from the force balance), or V prescribed.
    poiseuille : bool
        With the Poiseuille flow (default) or without (the particle driven by ``force``).
    tol, surface_tol : float
        Tolerances on V (relative) and on the surface (tube radii), in (0, 0.1].
    res : Resolution
        The coarser of the two resolutions (the result is the finer one's).
    start : FsiSolution, optional
        Warm start (a sweep in eps): a route-B result of the same particle, drive and ``res``;
        the coarse continuation starts from its interface state instead of from eps = 0.

    Returns
    -------
    fsi.result.FsiSolution
        ``route="coupled"``; ``error_estimate`` (V, relative) and ``surface_error`` (tube
        radii) are the changes under one refinement of every resolution at once (finite
        elements, series, bie), ``converged`` both within their tolerances.

    Raises
    ------
    ParameterError
        alpha outside (0, 1), eps <= 0 or not finite, bad tol.
    harmonic.exceptions.ContinuationError
        The ramp in eps stopped (cause ``newton``, ``contact``, ``inversion``, ``nonfinite``;
        ``eps_reached`` and ``last_converged`` on the error).
    ConvergenceError
        An estimate above its tolerance (unless ``allow_unconverged``).
    """
    from .prediction import predict
    from .result import FsiSolution

    t0 = time.perf_counter()
    alpha = validate.interval("alpha", alpha, 0.0, 1.0)
    eps = validate.interval("eps", eps, 0.0, math.inf)
    tol = validate.tolerance(tol)
    surface_tol = validate.tolerance(surface_tol, "surface_tol")
    force = validate.real("force", force)
    if velocity is not None:
        velocity = validate.real("velocity", velocity)
        if force != 0.0:
            raise ParameterError("give either force or velocity, not both")
    if not poiseuille and velocity is None and force == 0.0:
        raise ParameterError("force: without Poiseuille flow a force (or a velocity) must drive the particle")
    coarse = CoupledSolver(alpha, force, velocity, res, poiseuille)
    # the coarse state only needs its own discretisation accuracy; the refined solve polishes
    key = (alpha, force, velocity, poiseuille, res)
    warm = start.state if isinstance(getattr(start, "state", None), dict) and start.state.get("key") == key and \
        start.state.get("route") == "coupled" else {}
    state, history = coarse.continuation(eps, start=warm.get("coarse"), tol=1e-9)
    fine = CoupledSolver(alpha, force, velocity, res.finer(), poiseuille)
    fstate = fine.fixed_point(eps, _padded(state.x, coarse.M, fine.M))
    th = np.linspace(0.0, math.pi, samples)
    surf = surface_of(fine, fstate, th)
    cr, cz = state.curve.point(th)
    surface_error = float(np.max(np.hypot(surf.z - cz, surf.rho - cr)))
    est = abs(fstate.V - state.V) / max(abs(fstate.V), 1e-300)
    pred = predict(alpha, eps, th, force=force, velocity=velocity, poiseuille=poiseuille)
    checks = {"volume_change": fine.solid.volume(eps) / fine.solid.volume(0.0) - 1.0,
              "force_balance": fstate.multiplier, "interface_residual": fstate.residuals[-1],
              "volume_bie_vs_reference": fstate.curve.volume / (4.0 / 3.0 * math.pi * alpha**3) - 1.0}
    r2 = fine.res
    out = FsiSolution(alpha=alpha, eps=eps, force=fstate.force, V=fstate.V, route="coupled", surface=surf,
                      K=fstate.K, D=fstate.D, dP_extra=fstate.dP_extra, prediction=pred, history=history,
                      error_estimate=float(est), converged=bool(est <= tol and surface_error <= surface_tol),
                      tol=tol, checks=checks, surface_error=surface_error, surface_tol=surface_tol,
                      resolution={"order": r2.order, "h": r2.h, "modes": r2.modes, "bie_refine": r2.bie_refine,
                                  "dofs": fine.solid.X.ndof},
                      elapsed_s=time.perf_counter() - t0)
    out.state = {"route": "coupled", "key": key, "coarse": state}
    if not out.converged and not allow_unconverged:
        raise ConvergenceError(f"fsi.coupled: tol={tol:g}/surface_tol={surface_tol:g} not reached at "
                               f"alpha={alpha:g}, eps={eps:g} (V estimate {est:.3g}, surface {surface_error:.3g}); "
                               "pass allow_unconverged=True", float(max(est, surface_error)), tol, out)
    return out
