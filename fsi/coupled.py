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

The interface equation ``Phi(x) = x`` is solved by Anderson mixing, interface quasi-Newton
or -- once the fixed point has lost its contraction (eigenvalues of ``Phi'`` below -1) --
Newton with a finite-difference Jacobian (:mod:`fsi.coupled_iteration`), and continued in
``eps`` by the shared ramp-and-retry (:func:`fsi.continuation.ramp`).  The particle is
:class:`fsi.coupled_solid.Solid`.  The estimate comes from the one refinement driver
(:func:`harmonic.refine.refine`): every resolution refined at once (order + 1, smaller
elements, more series terms, finer bie panels), each level started from the previous one's
state; ``converged`` means V and the surface within their tolerances, as in route A.  Where
the ramp stops, and why (the particle's surface squeezed past the neo-Hookean surface
instability), is in ``docs/fsi.md``.
"""

from __future__ import annotations

import contextlib
import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np
from numpy.polynomial import chebyshev as C

from bie.curve import solve_curve_once
from bie.discrete import Resolution as BieResolution
from bie.geometry import curve_edges
from harmonic import validate
from harmonic.curve import GeneratingCurve
from harmonic.exceptions import ContinuationError, ParameterError
from harmonic.refine import normalised, refine
from harmonic.validity import ValidityWarning

from . import coupled_iteration as iteration
from .ale import CREASE_STRETCH
from .continuation import Ramp, StepFailure, ramp
from .coupled_solid import Solid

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
        self.solid = Solid(alpha, res)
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
        # (secant columns kept across calls: the continuation's choice) or "newton" (the
        # finite-difference Jacobian kept across calls: where the fixed point diverges)
        self.method = "anderson"
        self.secants: list[tuple[np.ndarray, np.ndarray]] = []  # IQN-ILS columns kept across calls
        self.jacobian = iteration.Jacobian()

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
        """The interface equation ``Phi(x) = x`` at ``eps`` (``tol`` on the max-norm of
        ``Phi(x) - x``, scaled displacement) by :attr:`method` -- "anderson" (scipy), "iqn"
        or "newton" (:mod:`fsi.coupled_iteration`) -- and by Newton when the other fails (then
        Newton is kept for the steps that follow: the fixed point has lost its contraction)."""
        from scipy.optimize import NoConvergence, anderson

        residuals: list[float] = []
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

        x = None
        if self.method != "newton":
            try:
                if self.method == "iqn":
                    x = iteration.iqn(R, x0, tol, maxit, self.secants)
                else:
                    x = anderson(R, x0, alpha=1.0, M=5, f_tol=tol, maxiter=maxit)
            except (StepFailure, NoConvergence, np.linalg.LinAlgError) as exc:
                if getattr(exc, "cause", "newton") == "newton":
                    self.method = "newton"  # sticky: the fixed point has lost its contraction
        if x is None:
            try:
                x = iteration.newton(R, x0, tol, maxit, self.jacobian)
            except StepFailure as fail:
                fail.iterations, fail.residuals = len(residuals), residuals
                raise
        if not np.array_equal(last["x"], x):
            R(x)
        return self.state(eps, x, last["info"], residuals, self.evaluations - start)

    def continuation(self, eps: float, start: CoupledState | None = None, tol: float = 1e-10,
                     control: Ramp | None = None, finish=None) -> tuple[CoupledState, list]:
        """Ramp from ``start`` (default the undeformed particle, eps = 0) to ``eps``; the initial
        guess of each step is the secant through the last two converged states (kept on the
        solver, so that a sweep of calls continues the same branch).  ``finish(state, eps)``
        makes the ``last_converged`` of a ContinuationError (:func:`fsi.continuation.ramp`)."""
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
            if self.method != "newton":
                self.method = "iqn" if prev[-1].eps > 0 else "anderson"
            st = self.fixed_point(e, guess, tol)
            prev.append(st)
            self.converged = [prev[-2], st]
            return st, st.iterations, st.residuals

        if eps == state.eps:
            return state, []
        try:
            return ramp(attempt, eps, start=state.eps, start_state=state, control=control or Ramp(max_step=0.2),
                        finish=finish)
        except ContinuationError as err:
            raise ContinuationError(f"fsi.coupled: {err}; {self.diagnosis(prev[-1])}", err.cause, err.eps_reached,
                                    err.last_converged, err.history) from None

    def diagnose(self, state: CoupledState) -> tuple[float, float, float]:
        """``(smallest principal stretch, largest |J - 1|, gap to the wall)`` of a converged
        state (one map evaluation puts the solid back into it; nan if that fails)."""
        try:
            self.phi(state.x, state.eps)
        except StepFailure:
            return math.nan, math.nan, 1.0 - state.curve.alpha
        return (*self.solid.stretch(state.eps), 1.0 - state.curve.alpha)

    def diagnosis(self, state: CoupledState) -> str:
        """Where the last converged state stands: squeezed towards the neo-Hookean surface
        instability, near the wall, near a fold of the solution branch."""
        stretch, jdev, gap = self.diagnose(state)
        out = (f"at eps={state.eps:.6g} the particle's smallest principal stretch is {stretch:.3f} (a neo-Hookean "
               f"surface creases near 0.65 and is linearly unstable below 0.544), |J - 1| up to {jdev:.1e}, "
               f"the gap to the wall {gap:.3g}")
        j = self.jacobian
        if j.matrix is not None:
            out += (f"; the interface Jacobian's smallest singular value {j.sigma_min:.1e} (1 at eps = 0, 0 at a "
                    f"fold, where the steady solution is lost)")
        return out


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


@dataclass(frozen=True)
class _Level:
    """One resolution's converged state for the refinement driver (its solver kept: the next
    level starts from its state and its interface Jacobian)."""

    solver: CoupledSolver
    state: CoupledState

    @property
    def number(self) -> float:
        """The number unknown: V, or the force when V is prescribed."""
        return self.state.V if self.solver.velocity is None else self.state.force


def _solution(level: _Level, theta: np.ndarray, history: list, t0: float, restore: bool = False, **est):
    """The :class:`fsi.result.FsiSolution` of one level's state (``est``: error_estimate,
    surface_error, converged, tol, surface_tol; ``restore``: the solid is elsewhere, put it back
    into the state first -- after a failed continuation step)."""
    from .prediction import predict
    from .result import FsiSolution

    sv, st = level.solver, level.state
    a, r = sv.alpha, sv.res
    pred = predict(a, st.eps, theta, force=sv.force0, velocity=sv.velocity, poiseuille=sv.poiseuille)
    stretch, jdev, _ = sv.diagnose(st) if restore else (*sv.solid.stretch(st.eps), None)
    checks = {"volume_change": st.volume / sv.solid.volume(0.0) - 1.0, "force_balance": st.multiplier,
              "interface_residual": st.residuals[-1] if st.residuals else float("nan"),
              "volume_bie_vs_reference": st.curve.volume / (4.0 / 3.0 * math.pi * a**3) - 1.0,
              "min_stretch": stretch, "max_pointwise_J_deviation": jdev}
    return FsiSolution(alpha=a, eps=st.eps, force=st.force, V=st.V, route="coupled",
                       surface=surface_of(sv, st, theta), K=st.K, D=st.D, dP_extra=st.dP_extra,
                       prediction=pred, history=list(history), checks=checks,
                       resolution={"order": r.order, "h": r.h, "modes": r.modes, "bie_refine": r.bie_refine,
                                   "dofs": sv.solid.X.ndof},
                       elapsed_s=time.perf_counter() - t0, **est)


def solve(alpha: float, eps: float, force: float = 0.0, *, velocity: float | None = None,
          poiseuille: bool = True, tol: float = 1e-6, surface_tol: float = 1e-4, res: Resolution = Resolution(),
          refinements: int = 2, control: Ramp | None = None, allow_unconverged: bool = False,
          samples: int = 201, start=None):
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
        The first resolution: continued in eps from the undeformed particle (or from ``start``).
    refinements : int
        At most this many refinements of every resolution at once (:meth:`Resolution.finer`:
        order + 1, smaller elements, more series terms, finer bie panels), each started from
        the previous level's state, by the one refinement driver :func:`harmonic.refine.refine`.
    control : fsi.continuation.Ramp, optional
        Step control of the continuation in eps (default steps up to 0.2).
    start : FsiSolution, optional
        Warm start (a sweep in eps): a route-B result of the same particle, drive and ``res``;
        the first level's continuation starts from its interface state instead of from eps = 0.

    Returns
    -------
    fsi.result.FsiSolution
        ``route="coupled"``, the finest level's; ``error_estimate`` (V, relative, or the force
        when V is prescribed) and ``surface_error`` (tube radii) are the refinement driver's
        estimates, ``converged`` both within their tolerances -- the same rule as route A's.

    Raises
    ------
    ParameterError
        alpha outside (0, 1), eps <= 0 or not finite, bad tol.
    harmonic.exceptions.ContinuationError
        The ramp in eps stopped (cause ``newton``, ``contact``, ``inversion``, ``nonfinite``);
        ``eps_reached`` and ``last_converged`` (an unconverged :class:`FsiSolution` at the
        first resolution, estimates nan) on the error.
    ConvergenceError
        An estimate above its tolerance (unless ``allow_unconverged``).
    """
    t0 = time.perf_counter()
    alpha = validate.interval("alpha", alpha, 0.0, 1.0)
    eps = validate.interval("eps", eps, 0.0, math.inf)
    tol = validate.tolerance(tol)
    surface_tol = validate.tolerance(surface_tol, "surface_tol")
    force = validate.real("force", force)
    refinements = validate.integer("refinements", refinements, 1, 4)
    samples = validate.integer("samples", samples, 9, 4097)
    if velocity is not None:
        velocity = validate.real("velocity", velocity)
        if force != 0.0:
            raise ParameterError("give either force or velocity, not both")
    if not poiseuille and velocity is None and force == 0.0:
        raise ParameterError("force: without Poiseuille flow a force (or a velocity) must drive the particle")
    theta = np.linspace(0.0, math.pi, samples)
    history: list = []
    levels: list[_Level] = []
    nan = float("nan")
    unconverged = dict(error_estimate=nan, surface_error=nan, converged=False, tol=tol, surface_tol=surface_tol)

    key = (alpha, force, velocity, poiseuille, res)
    warm = start.state if isinstance(getattr(start, "state", None), dict) and start.state.get("key") == key and \
        start.state.get("route") == "coupled" else {}

    def ramped(r: Resolution, begin: CoupledState | None = None) -> tuple[CoupledSolver, CoupledState]:
        """Level ``r`` continued in eps from the undeformed particle or from ``begin`` (the
        ramp's steps up to a failure are on the ContinuationError: err.history)."""
        sv = CoupledSolver(alpha, force, velocity, r, poiseuille)
        state, steps = sv.continuation(eps, start=begin, tol=1e-9, control=control, finish=lambda st, e: _solution(
            _Level(sv, st), theta, [], t0, restore=True, **unconverged))
        history.extend(steps)
        return sv, state

    def solve_level(r: Resolution) -> _Level:
        if not levels:
            # the first level only needs its own discretisation accuracy; the finer ones polish
            sv, state = ramped(r, warm.get("coarse"))
        else:
            prev = levels[-1]
            sv = CoupledSolver(alpha, force, velocity, r, poiseuille)
            if prev.solver.method == "newton":
                sv.method, sv.jacobian = "newton", prev.solver.jacobian.padded(prev.solver.M, sv.M)
            try:
                state = sv.fixed_point(eps, _padded(prev.state.x, prev.solver.M, sv.M))
            except StepFailure:
                # the finer particle cannot take the whole load at once: its own ramp, polished
                sv, state = ramped(r)
                with contextlib.suppress(StepFailure):  # else the ramp's state (residual 1e-9) stands
                    state = sv.fixed_point(eps, state.x)
        levels.append(_Level(sv, state))
        return levels[-1]

    def difference(a: _Level, b: _Level) -> dict[str, float]:
        ra, za = a.state.curve.point(theta)
        rb, zb = b.state.curve.point(theta)
        dx = float(np.max(np.hypot(za - zb, ra - rb)))
        # as route A's: V (or f) relative; the surface in units of its own tolerance
        return {"V": normalised(a.number - b.number, b.number, 1e-12), "surface": dx * tol / surface_tol}

    n = [0]

    def finer(r: Resolution, _) -> Resolution | None:
        n[0] += 1
        return r.finer() if n[0] <= refinements else None

    ref = refine(solve_level, res, finer, difference, tol)
    out = _solution(ref.solution, theta, history, t0, error_estimate=ref.estimates["V"],
                    surface_error=ref.estimates["surface"] * surface_tol / tol, converged=ref.converged,
                    tol=tol, surface_tol=surface_tol)
    out.state = {"route": "coupled", "key": key, "coarse": levels[0].state}  # the next warm start
    if out.checks["min_stretch"] < CREASE_STRETCH:  # the same rule as route A's
        warnings.warn(f"fsi.coupled: the particle is squeezed to a principal stretch {out.checks['min_stretch']:.3f} "
                      f"< {CREASE_STRETCH} (alpha={alpha!r}, eps={eps!r}): a neo-Hookean surface creases near 0.65 "
                      "and is unstable below 0.544, so this steady, crease-free answer may not be the physical one",
                      ValidityWarning, stacklevel=2)
    return ref.check(out, allow_unconverged, "fsi.coupled", f"alpha={alpha!r}, eps={eps!r}",
                     f"order {ref.solution.solver.res.order}, {ref.solution.solver.M} interface modes")
