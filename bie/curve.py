"""Boundary integrals on a general axisymmetric body: any generating curve, no fore-aft symmetry.

The body is a :class:`harmonic.curve.GeneratingCurve` (points, spline, sine/cosine or
Legendre series).  The formulation is that of :mod:`bie.solver` -- the first-kind single
layer ``int G q dS / (8 pi) = (particle velocity) - u_background`` on the particle, ``q = -f``
up to the null vector, with the tube Green's function (``"green"``), the discretised wall
and caps with the free-space kernel (``"wall"``), or no wall (``"unbounded"``) -- but with
every node an unknown (no mirror folding, :mod:`bie.operators` and :mod:`bie.wallmatrix`
unfolded) and the null vector removed by a bordered system instead of by parity.

Null vector.  On each closed surface the density ``q = n`` gives no velocity anywhere (a
uniform pressure inside).  So the discrete operator is nearly singular and its range is
orthogonal to ``n dS``.  The bordered system ::

    [ A    N ] [ q      ]   [ u ]
    [ N^T dS 0 ] [ lambda ] = [ 0 ]

(``N`` the normal of each closed surface at its nodes) fixes ``int n . q dS = 0`` on each
surface; ``lambda`` vanishes for every admissible right-hand side (rigid motions and the
Poiseuille disturbance have no net flux through the surface) and is part of the residual.

Traction.  The interior of the particle carries the regular flow ``-u_background`` with
pressure ``-p_background + P_in``; the jump of the single layer then gives the traction of
the fluid on the particle ``f = -q - P_in n``, with ``P_in = p_SL(x_in) + p_background(x_in)``
at any interior point ``x_in`` (the single-layer pressure there, evaluated at the point
deepest inside).  Forces and the reciprocal-theorem integrals do not see ``P_in``
(``int n dS = 0``, ``int (1 - rho^2) n_z dS = 0``).  For a fore-aft symmetric body
``P_in = 0`` in the odd gauge of :mod:`bie.solver` (``p = 0`` on ``z = 0``, background
``-4 z``), which this module keeps: the pressure is that of the user's frame.  With the
discretised wall (``"wall"``) the can's own null vector is a uniform pressure of the fluid
inside it, fixed by its border row (zero mean normal density on the can), so that variant's
traction can differ from ``"green"`` by a uniform pressure (its forces cannot).

The tube is translation invariant: the body is moved so that its axial extent is centred
on ``z = 0`` before the wall correction is assembled (fewer wavenumbers), and every result is
reported in the user's frame.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from harmonic import faxen, validate
from harmonic.curve import GeneratingCurve
from harmonic.exceptions import ParameterError
from harmonic.particle import plain
from harmonic.refine import changes
from harmonic.refine import refine as run_refinement
from harmonic.threads import single_thread

from . import operators as ops
from .discrete import REFINE_STEP, Resolution, initial_resolution, rounding_floor
from .geometry import Panels, can_panels, curve_edges, curve_panels
from .quadrature import lagrange_matrix
from .result import BieFields
from .wallmatrix import kgrid

VARIANTS = ("green", "wall", "unbounded")
MAX_NODES = 3200  # cap on the particle's quadrature nodes (the whole curve is discretised)


@dataclass
class CurveDiscrete:
    """One solve of both unit problems (columns P, T) at one resolution.

    ``q`` holds ``[q_z; q_rho]`` at every particle node, ``P_in`` the interior pressure
    constants, ``dz`` the axial shift applied to the body (panel heights are shifted).
    """

    curve: GeneratingCurve
    variant: str
    res: Resolution
    edges: np.ndarray
    dz: float
    alpha: float
    panels: Panels
    can: Panels | None
    grid: object
    q: np.ndarray
    q_wall: np.ndarray | None
    P_in: np.ndarray
    border: np.ndarray
    K: float
    D: float
    D_reciprocal: float
    dP_unit: tuple[float, float]

    def traction_at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(f_z, f_rho)`` of the fluid on the particle at curve parameters ``t``, each
        ``(len(t), 2)`` (P, T), Lagrange-interpolated on the panels."""
        p = self.panels
        n = p.size
        t = np.asarray(t, dtype=float)
        pan = np.clip(np.searchsorted(p.pb, t, side="left"), 0, p.npanels - 1)
        loc = (2 * t - p.pa[pan] - p.pb[pan]) / (p.pb[pan] - p.pa[pan])
        x = p.t[: p.order]
        fz = np.empty((t.size, 2))
        fr = np.empty((t.size, 2))
        nr, nz = self.curve.normal(t)
        for i, (k, s) in enumerate(zip(pan, loc)):
            ell = lagrange_matrix(x, np.array([s]))[0]
            sl = slice(p.start[k], p.start[k] + p.order)
            fz[i] = -ell @ self.q[:n][sl]
            fr[i] = -ell @ self.q[n:][sl]
        return fz - np.outer(nz, self.P_in), fr - np.outer(nr, self.P_in)


def _interior_point(p: Panels) -> tuple[float, float]:
    """The point of a coarse grid inside the body farthest from its nodes."""
    from matplotlib.path import Path

    poly = np.column_stack([np.concatenate([p.rho, -p.rho[::-1]]), np.concatenate([p.z, p.z[::-1]])])
    r = np.linspace(0.0, p.rho.max(), 41)[1:-1]
    z = np.linspace(p.z.min(), p.z.max(), 81)[1:-1]
    R, Z = (a.ravel() for a in np.meshgrid(r, z))
    inside = Path(poly).contains_points(np.column_stack([R, Z]))
    R, Z = R[inside], Z[inside]
    if R.size == 0:
        i = int(np.argmax(p.rho))
        return 0.5 * p.rho[i], p.z[i]
    d = np.hypot(R[:, None] - p.rho[None, :], Z[:, None] - p.z[None, :]).min(axis=1)
    i = int(np.argmax(d))
    return float(R[i]), float(Z[i])


def solve_curve_once(curve: GeneratingCurve, variant: str, res: Resolution, *,
                     edges: np.ndarray | None = None, alpha: float | None = None,
                     order: int = 16, interior_pressure: bool = True) -> CurveDiscrete:
    """Assemble and solve both unit problems on ``curve`` at one resolution.

    ``edges`` fixes the panel layout (curve parameters; default :func:`bie.geometry.curve_edges`
    at ``res.refine``); ``alpha`` is the radius the wall factors refer to (default the
    largest radius of the curve).  ``interior_pressure=False`` skips the gauge constant
    ``P_in`` (left 0: the traction is then known up to a uniform pressure).
    """
    gap = None if variant == "unbounded" else curve.check_in_tube()
    zlo, zhi = curve.z_range
    dz = -0.5 * (zlo + zhi)
    if edges is None:
        edges = curve_edges(curve, res.refine, gap)
    p = curve_panels(curve, edges, order, dz=dz)
    alpha = curve.alpha if alpha is None else alpha
    can = None
    if variant == "wall":
        t_eq = curve.alpha_at
        rc = 1.0 / max(abs(float(curve.curvature(t_eq))), 1e-12)
        can = can_panels(0.5 * (zhi - zlo) + res.wall_margin, 0.5 * math.sqrt(min(rc, 1.0) * gap),
                         res.refine, order=order)
        can = dataclasses.replace(can, mirror=np.full(can.size, -1, dtype=np.int64))  # unfolded
    allp = p if can is None else p + can
    m = allp.size
    n = p.size
    grid = None
    ds = 2.0 * math.pi * allp.rho * allp.w
    bodies = [np.arange(n)] + ([] if can is None else [np.arange(n, m)])
    with single_thread():
        A = ops.self_matrix(allp)
        if variant == "green":
            ups = ops.upsampling(p)
            grid = kgrid(p.rho, p.z, ups.rho, ups.z, decay=res.decay, w_osc=res.w_osc)
            A += ops.wall_matrix(grid, p, up=ups)
        nb = len(bodies)
        B = np.zeros((2 * m, nb))
        C = np.zeros((nb, 2 * m))
        for b, idx in enumerate(bodies):
            B[idx, b], B[m + idx, b] = allp.n_z[idx], allp.n_rho[idx]
            C[b, idx], C[b, m + idx] = allp.n_z[idx] * ds[idx], allp.n_rho[idx] * ds[idx]
        M = np.block([[A, B], [C, np.zeros((nb, nb))]])
        rhs = np.zeros((2 * m + nb, 2))
        rhs[:n, 0] = -(1.0 - p.rho**2)
        rhs[:n, 1] = 1.0
        sol = sla.lu_solve(sla.lu_factor(M), rhs)
        q = np.vstack([sol[:n], sol[m:m + n]])
        q_wall = None if can is None else np.vstack([sol[n:m], sol[m + n:2 * m]])
        # interior pressure constant of each unit problem
        ri, zi = _interior_point(p) if interior_pressure else (0.0, 0.0)
        one = (np.array([ri]), np.array([zi]), np.array([-1]), np.zeros(1))
        p_sl = ops.free_matrix(p, *one, pressure=True) @ q if interior_pressure else np.zeros((1, 2))
        if can is not None and interior_pressure:
            p_sl += ops.free_matrix(can, *one, pressure=True) @ q_wall
        if variant == "green" and interior_pressure:
            g1 = kgrid(one[0], one[1], ups.rho, ups.z, decay=res.decay, w_osc=res.w_osc)
            p_sl += ops.wall_matrix(g1, p, one[0], one[1], pressure=True, up=ups) @ q
    P_in = p_sl[0] + np.array([-4.0 * (zi - dz), 0.0]) if interior_pressure else np.zeros(2)
    dsp = ds[:n]
    six = 6.0 * math.pi * alpha
    wt = 1.0 - p.rho**2
    Fz = dsp @ q[:n]
    Wz = (dsp * wt) @ q[:n]
    return CurveDiscrete(curve, variant, res, np.asarray(edges), dz, alpha, p, can, grid, q, q_wall,
                         P_in, sol[2 * m:], float(Fz[1] / six), float(-Fz[0] / six), float(Wz[1] / six),
                         (float(-2.0 / math.pi * Wz[0]), float(-2.0 / math.pi * Wz[1])))


@dataclass
class CurveSolution(BieFields):
    """Result of :func:`solve_curve` (the keys of :class:`bie.solver.BieSolution` where they
    apply; ``shape = "curve"``).

    Attributes
    ----------
    alpha : float
        The radius the wall factors refer to, ``F = 6 pi alpha (D - K V)`` (default the
        largest radius of the curve, as for spheroids).
    K, D, D_reciprocal, V, V_hat, V_tilde, dP_extra, dP_extra_error : float
        As in :class:`bie.solver.BieSolution`; ``V_tilde = vol f / (6 pi alpha K)``.
    volume, centroid : float
        Of the body (``centroid`` in the user's frame).
    converged, error_estimate, estimates : bool, float, dict
        The estimate of :func:`harmonic.refine.refine` (the one driver) over K, D, V,
        dP_extra (each measured as ``tol`` bounds it) and ``D_reciprocal`` (the change of the
        reciprocal-theorem D and ``|D - D_reciprocal|/D``), panels refined by 1.4 (and the
        wavenumber grid widened) at each level.
    """

    curve: GeneratingCurve = field(repr=False)   # and the fields of bie.result.BieFields
    volume: float
    centroid: float
    discrete: CurveDiscrete = field(repr=False)
    coarse: CurveDiscrete = field(repr=False)
    shape: str = "curve"

    @property
    def particle(self):
        """The description solved (:class:`harmonic.particle.Body`)."""
        from harmonic.particle import Body

        return Body(self.curve)

    def to_dict(self) -> dict:
        """JSON-ready summary."""
        keys = ("method", "shape", "alpha", "variant", "force", "tol", "K", "D", "D_reciprocal", "V",
                "V_hat", "V_tilde", "dP_extra", "dP_extra_error", "converged", "error_estimate", "nodes",
                "panels", "elapsed_s", "volume", "centroid", "wall_nodes", "wavenumbers")
        out = {k: getattr(self, k) for k in keys}
        out["curve"] = self.curve.label
        return plain(out)

    def traction(self, t, V: float | None = None) -> dict[str, np.ndarray]:
        """Traction of the fluid on the particle at curve parameters ``t`` in ``[0, pi]`` for
        the flow ``P + V T`` (default the free particle's ``V``): ``f_z, f_rho``, normal
        ``f_n = f . n`` and tangential ``f_t = f . t`` (``t`` along increasing parameter), the
        positions ``rho, z``, and ``error`` (max-norm change to the coarser solve, relative to
        the largest traction)."""
        th = validate.reals("t", t)
        if np.any(th < 0) or np.any(th > math.pi):
            raise ParameterError(f"t must lie in [0, pi], got {t!r}")
        V = self.V if V is None else validate.real("V", V)
        c = np.array([1.0, V])
        fz2, fr2 = self.discrete.traction_at(th)
        gz2, gr2 = self.coarse.traction_at(th)
        fz, fr = fz2 @ c, fr2 @ c
        nr, nz = self.curve.normal(th)
        r1, z1 = self.curve.evaluate(th, 1)
        h = np.hypot(r1, z1)
        rho, z = self.curve.point(th)
        scale = max(np.abs(fz).max(), np.abs(fr).max(), 1e-300)
        err = max(np.abs(fz - gz2 @ c).max(), np.abs(fr - gr2 @ c).max()) / scale
        return {"t": th, "rho": rho, "z": z, "f_z": fz, "f_rho": fr, "f_n": fr * nr + fz * nz,
                "f_t": (fr * r1 + fz * z1) / h, "error": float(err)}


def solve_curve(curve: GeneratingCurve, force: float | None = 0.0, *, tol: float = 1e-9,
                variant: str = "green", velocity: float | None = None, refine: float | None = None,
                alpha: float | None = None, allow_unconverged: bool = False) -> CurveSolution:
    """Rigid body of revolution with generating curve ``curve`` on the tube axis.

    Parameters
    ----------
    curve : GeneratingCurve
        The body (:mod:`harmonic.curve`); lengths in tube radii; it must lie inside the tube.
    force : float
        Axial body force per unit volume (the free particle's ``V`` follows from the force
        balance); or ``velocity`` prescribed (the force is then ``result.force``).
    tol : float
        Relative tolerance on K, D and the unit pressure drops, in (0, 0.1].
    variant : {"green", "wall", "unbounded"}
        As in :func:`bie.solve`.
    refine : float, optional
        Fix the panel refinement factor (the estimate then compares with 1.4 times it).
    alpha : float, optional
        The radius K and D refer to (default ``curve.alpha``, the largest radius).

    Raises
    ------
    ParameterError
        For inputs out of range (a body that reaches the wall, a bad variant ...).
    ConvergenceError
        When ``tol`` is not reached within 3200 nodes or the estimate stalls at rounding,
        unless ``allow_unconverged``.
    """
    t0 = time.perf_counter()
    if not isinstance(curve, GeneratingCurve):
        raise ParameterError(f"curve must be a harmonic.curve.GeneratingCurve, got {type(curve).__name__}")
    if variant not in VARIANTS:
        raise ParameterError(f"variant must be one of {VARIANTS}, got {variant!r}")
    if variant != "unbounded":
        curve.check_in_tube()
    if velocity is not None and force not in (0.0, None):
        raise ParameterError("give either force or velocity, not both")
    force = 0.0 if force is None else validate.real("force", force)
    velocity = None if velocity is None else validate.real("velocity", velocity)
    tol = validate.tolerance(tol)
    alpha = curve.alpha if alpha is None else validate.interval("alpha", alpha, 0.0, 1e3)
    vol = curve.volume
    res = initial_resolution(tol)
    fixed = refine is not None
    if fixed:
        res = Resolution(validate.interval("refine", refine, 0.1, 20.0, lo_open=False, hi_open=False),
                         res.decay, res.w_osc, res.wall_margin)

    def observe(d: CurveDiscrete) -> dict[str, tuple[float, ...]]:
        D = d.D_reciprocal if variant == "wall" else d.D
        dP = None if variant == "unbounded" else d.dP_unit
        return faxen.observables(D, d.K, alpha, force, velocity, dP, vol)

    def difference(a: CurveDiscrete, b: CurveDiscrete) -> dict[str, float]:
        out = changes(observe(a), observe(b))
        out["D_reciprocal"] = max(abs(a.D_reciprocal - b.D_reciprocal), abs(b.D - b.D_reciprocal)) / abs(b.D)
        return out

    def finer(level: Resolution, d: CurveDiscrete) -> Resolution | None:
        return None if d.panels.size * REFINE_STEP > MAX_NODES else level.finer()

    r = run_refinement(lambda level: solve_curve_once(curve, variant, level, alpha=alpha), res, finer, difference,
                       tol, fixed=fixed, floor=lambda d: rounding_floor(d.K))
    d: CurveDiscrete = r.solution
    obs = observe(d)
    K, D = obs["K"][0], obs["D"][0]
    if velocity is not None:
        force = obs["force"][0]
    V, v_hat, v_tilde = faxen.velocity(D, K, alpha, force, vol)
    dP = obs.get("dP_extra", (0.0, 0.0, 0.0))
    dp_err = r.estimates.get("dP_extra", 0.0) * (abs(dP[1]) + abs(dP[2]))   # absolute, as BieSolution's
    result = CurveSolution(
        curve=curve, alpha=alpha, variant=variant, force=force, tol=tol, K=K, D=D, D_reciprocal=d.D_reciprocal,
        V=V, V_hat=v_hat, V_tilde=v_tilde, dP_extra=dP[0], dP_extra_error=float(dp_err), converged=r.converged,
        error_estimate=float(r.estimate), nodes=d.panels.size, panels=d.panels.npanels,
        elapsed_s=time.perf_counter() - t0, volume=vol, centroid=curve.centroid, discrete=d, coarse=r.partner,
        allow_unconverged=allow_unconverged, estimates=dict(r.estimates))
    return r.check(result, allow_unconverged, "bie", f"the curve {curve.label!r} ({variant})",
                   f"{d.panels.size} nodes")
