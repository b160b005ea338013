"""Lookup tables: the imaged features of particles over a grid of size and Young's modulus.

For every blockage ``alpha`` of the grid the model is solved once; for a model linear in
``eps`` (``linear``, ``coated``) every modulus ``E`` of the grid is then the same displacement
scaled by ``eps = young_per_shear * mu_f V0 / (E R)`` (2.17).  Each imaged curve is measured
by :func:`harmonic.contour.features` (spectral quadrature: the deformation of a nearly round
cell is a difference of order ``eps^2``): the convex-hull area and deformation (RT-DC's
``area_um`` and ``deform``) and the volume of revolution.

Every point carries its small-strain indicators (2.34), (2.37) (and (3.102)), whether the
imaged curve is simple and clear of the wall, and the solver's error estimate; the table's
:meth:`Table.meta` records the channel conversion, the model and the conventions.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

from harmonic import contour, validate
from harmonic.exceptions import ParameterError
from harmonic.validity import THRESHOLD

from .channel import Channel
from .models import N_THETA, strain_indicators, surface_curves

DEFAULT_ALPHAS = (0.1, 0.9, 100)          # linspace(0.1, 0.9, 100)
DEFAULT_YOUNG = (300.0, 30e3, 100)        # geomspace(0.3 kPa, 30 kPa, 100)


def version() -> str:
    try:
        from importlib.metadata import version as v

        return v("tubeflow")
    except Exception:  # pragma: no cover - not installed
        return "unknown"


@dataclass
class Table:
    """Imaged features on the grid ``alpha (rows) x E (columns)``, SI units.

    Attributes
    ----------
    alpha : ndarray (na,)
        Blockage ``r_cell / R``.
    young : ndarray (nE,)
        Young's modulus ``E`` (Pa).
    eps : ndarray (na, nE)
        Strain parameter (2.17).
    area, deform, volume : ndarray (na, nE)
        Convex-hull area (m^2), convex-hull deformation, volume of revolution (m^3).
    area_raw, deform_raw : ndarray (na, nE)
        The same for the contour itself.
    reach : ndarray (na, nE)
        ``max rho / R`` of the imaged curve (>= 1: it would cross the wall).
    simple : ndarray of bool (na, nE)
        The imaged curve does not intersect itself.
    indicators : dict of ndarray (na, nE)
        Small-strain indicators (2.34), (2.37) (and (3.102) for a coating).
    error_estimate : ndarray (na,)
        Relative error estimate of each solve (the largest of the row's points for ``finite``).
    flags : list of str
        Warnings of the solves (e.g. coating breakdowns), points left out, with their alpha.
    point_estimate : ndarray (na, nE) or None
        Per-point estimates of a non-linear model (NaN where left out).
    eps_reached : ndarray (na,) or None
        The largest eps a non-linear model's solver reached per size (``inf``: the whole row).
    finite : dict or None
        A non-linear model's record of its solves (JSON-ready): how many, how many left out,
        the reach per size, the estimates, the time (and an interpolation bound once refined).
    """

    model: object
    channel: Channel
    alpha: np.ndarray
    young: np.ndarray
    eps: np.ndarray
    area: np.ndarray
    deform: np.ndarray
    volume: np.ndarray
    area_raw: np.ndarray
    deform_raw: np.ndarray
    reach: np.ndarray
    simple: np.ndarray
    indicators: dict[str, np.ndarray]
    error_estimate: np.ndarray
    tol: float
    elapsed_s: float
    flags: list[str] = field(default_factory=list)
    displacement: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)
    point_estimate: np.ndarray | None = None
    eps_reached: np.ndarray | None = None
    finite: dict | None = None

    @property
    def valid(self) -> np.ndarray:
        """Points whose imaged curve is simple and clear of the wall (physically meaningful)."""
        return self.simple & (self.reach < 1.0)

    @property
    def small_strain(self) -> np.ndarray:
        """Points where every small-strain indicator is at most :data:`THRESHOLD` (0.3)."""
        ok = np.ones(self.eps.shape, dtype=bool)
        for v in self.indicators.values():
            ok &= v <= THRESHOLD
        return ok

    @property
    def cell_radius(self) -> np.ndarray:
        """Undeformed cell radius ``alpha R`` (m) of each row."""
        return self.alpha * self.channel.radius

    def meta(self) -> dict:
        """Everything needed to reproduce and interpret the table (JSON-ready)."""
        valid, small = self.valid, self.small_strain
        out = {"model": self.model.params(), "tubeflow_version": version(), "tolerance": self.tol,
               "conversion": self.channel.record(),
               "young_per_shear_modulus": self.model.young_per_shear,
               "grid": {"alpha": [float(self.alpha[0]), float(self.alpha[-1]), int(self.alpha.size)],
                        "emodulus_kPa": [float(self.young[0] / 1e3), float(self.young[-1] / 1e3),
                                         int(self.young.size)],
                        "spacing": "alpha linear, emodulus geometric"},
               "features": {"area_um": "convex-hull area of the imaged section through the axis",
                            "deform": "1 - 2 sqrt(pi A) / P of the convex hull",
                            "volume": "volume of revolution of the imaged surface",
                            "quadrature": f"spectral, {N_THETA} polar angles pole to pole"},
               "validity": {"indicators": sorted(self.indicators),
                            "equations": "(2.34) eps delta^-5/2, (2.37) eps alpha, (3.102) thin coating",
                            "threshold": THRESHOLD,
                            "points": int(self.eps.size), "physical_points": int(valid.sum()),
                            "beyond_threshold": int((valid & ~small).sum()),
                            "max_indicator": {k: float(np.max(v[valid])) if valid.any() else None
                                              for k, v in self.indicators.items()}},
               "error_estimate_max": _nanmax(self.error_estimate),
               "flags": self.flags}
        if self.finite is not None:
            out["finite"] = self.finite
        return out


def _nanmax(x: np.ndarray) -> float | None:
    """The largest finite entry (None if none: a non-linear model that solved nothing)."""
    x = np.asarray(x, dtype=float)
    return float(np.max(x[np.isfinite(x)])) if np.isfinite(x).any() else None


def grid(spec, name: str, geometric: bool) -> np.ndarray:
    """A grid from ``(start, stop, num)`` or an explicit sequence (validated, increasing)."""
    if isinstance(spec, tuple) and len(spec) == 3 and isinstance(spec[2], (int, np.integer)):
        lo, hi = validate.real(f"{name} start", spec[0]), validate.real(f"{name} stop", spec[1])
        num = validate.integer(f"{name} points", spec[2], 2, 2000)
        if geometric and lo <= 0:
            raise ParameterError(f"{name} grid must be positive, got start {lo:g}")
        g = np.geomspace(lo, hi, num) if geometric else np.linspace(lo, hi, num)
    else:
        g = validate.reals(name, spec)
    if g.size < 2 or np.any(np.diff(g) <= 0):
        raise ParameterError(f"{name} grid must have >= 2 strictly increasing values")
    return g


def compute(model, channel: Channel, *, alpha=DEFAULT_ALPHAS, young=DEFAULT_YOUNG,
            tol: float | None = None, n: int = N_THETA) -> Table:
    """The table of ``model`` in ``channel`` on the grid ``alpha x young``.

    Parameters
    ----------
    model : cytometry.models model
        ``linear``, ``coated`` (one solve per ``alpha``) or ``finite`` (one fsi solve per
        point; points fsi does not reach or converge are NaN, not :attr:`Table.valid`, and
        named in ``flags``).
    channel : Channel
        Geometry, flow rate and viscosity (SI).
    alpha : (start, stop, num) or sequence
        Blockages ``r_cell / R`` in (0, 1) (linear spacing from a triple).
    young : (start, stop, num) or sequence
        Young's moduli (Pa; geometric spacing from a triple).
    tol : float, optional
        Tolerance of each solve (relative: on the surface tractions for the linear models, on
        V and the surface for ``finite``); default the model's ``default_tol`` (1e-8, 1e-4).
    """
    t0 = time.perf_counter()
    a = grid(alpha, "alpha", geometric=False)
    if a[0] <= 0 or a[-1] >= 1:
        raise ParameterError(f"alpha grid must lie in (0, 1), got [{a[0]:g}, {a[-1]:g}]")
    E = grid(young, "young", geometric=True)
    tol = validate.tolerance(model.default_tol if tol is None else tol)
    eps_row = channel.eps(E, model.young_per_shear)
    extra = {}
    if model.linear:
        # one solve per size; every modulus is the same displacement scaled by eps
        sol = [model.displacement(float(ai), tol, n) for ai in a]
        u = (np.array([s[0] for s in sol]), np.array([s[1] for s in sol]))
        est = np.array([s[2] for s in sol])
        flags = [f"alpha = {ai:.4g}: {f}" for ai, s in zip(a, sol) for f in s[3]]
        z, rho = surface_curves(a, *u, eps_row)
    else:
        # finite deformation: one non-linear solve per point (rows continued in eps)
        u, flags, zs, rs, est, pest, reached = None, [], [], [], [], [], []
        for ai in a:
            sh = model.shapes(float(ai), eps_row, tol=tol, n=n)
            zs.append(sh.z)
            rs.append(sh.rho)
            est.append(sh.error_estimate)
            pest.append(sh.estimates)
            reached.append(sh.eps_reached)
            flags += [f"alpha = {ai:.4g}: {f}" for f in sh.flags]
        z, rho, est = np.array(zs), np.array(rs), np.array(est)
        pest, reached = np.array(pest), np.array(reached)
        solved = np.isfinite(pest)
        record = {"solves": int(solved.sum()), "left_out": int((~solved).sum()),
                  "left_out_means": "beyond the continuation's reach or unconverged: not in the table, "
                                    "never extrapolated (the reasons are in flags)",
                  "eps_reached": {f"{ai:.6g}": (None if not np.isfinite(e) else float(e)) for ai, e in zip(a, reached)},
                  "solve_estimate_max": float(np.max(pest[solved])) if solved.any() else None,
                  "solve_estimate_median": float(np.median(pest[solved])) if solved.any() else None,
                  "elapsed_s": float(time.perf_counter() - t0),
                  "indicators": "validity.* are the linear theory's small-strain indicators, for reference: "
                                "not a limit of the finite model (its limit is the reach)"}
        extra = {"point_estimate": pest, "eps_reached": reached, "finite": record}
    m = _measure(z, rho, channel.radius)
    ind = _indicator_table(model, a, eps_row)
    return Table(model=model, channel=channel, alpha=a, young=E, eps=np.tile(eps_row, (a.size, 1)),
                 indicators=ind, error_estimate=est, tol=tol, elapsed_s=time.perf_counter() - t0,
                 flags=flags, displacement=u, **m, **extra)


def refine(table: Table, factor: int) -> Table:
    """The table on an ``alpha`` grid ``factor`` times denser, without new solves: the
    displacement is interpolated in ``alpha`` by a cubic spline (linear models only).

    The spline is checked against direct solves at the midpoints of a few intervals spread over
    the grid; the largest relative difference of the displacement (the interpolation error) is
    added to every row's error estimate.  dclab interpolates a table linearly on a Delaunay
    triangulation of its points: where the deformation is small, the lines of constant modulus
    lie closer together than the sizes of a 100-row grid, and a denser ``alpha`` grid keeps its
    triangles local (the round trip through dclab is then within 0.1 %).  Only convex shapes
    are measured on the new rows (no hulls: that is where the lines crowd); the new rows' other
    points are NaN and marked not :attr:`Table.valid`, so this table is for writing, not for
    :class:`cytometry.inverse.Inverse`.  A non-linear model's table (no displacements) is
    refined by :func:`refine_features` instead, in both directions.
    """
    factor = validate.integer("factor", factor, 1, 64)
    if factor == 1:
        return table
    if table.displacement is None:
        return refine_features(table, factor)
    a = table.alpha
    fine = np.concatenate([np.linspace(a[i], a[i + 1], factor + 1)[:-1] for i in range(a.size - 1)] + [a[-1:]])
    spline = CubicSpline(a, np.stack(table.displacement), axis=1)
    ur, ut = spline(fine)
    n = ur.shape[-1]
    probe = np.unique(np.linspace(0, a.size - 2, min(6, a.size - 1)).astype(int))
    worst = 0.0
    for i in probe:
        mid = 0.5 * (a[i] + a[i + 1])
        dr, dt, _, _ = table.model.displacement(float(mid), table.tol, n)
        sr, st = spline(mid)
        scale = max(np.abs(dr).max(), np.abs(dt).max())
        worst = max(worst, float(max(np.abs(sr - dr).max(), np.abs(st - dt).max()) / scale))
    eps_row = table.eps[0]
    m = _measure(*surface_curves(fine, ur, ut, eps_row), table.channel.radius, hull=False)
    # the new rows are needed where the lines of constant modulus crowd (small, convex
    # deformations); elsewhere (non-convex shapes: hull features NaN) the table's own rows are kept
    old = np.isin(fine, a)
    m["simple"] &= np.isfinite(m["area"]) | old[:, None]
    for k in ("area", "deform"):
        m[k][old] = getattr(table, k)
    est = np.interp(fine, a, table.error_estimate) + worst
    return Table(model=table.model, channel=table.channel, alpha=fine, young=table.young,
                 eps=np.tile(eps_row, (fine.size, 1)), indicators=_indicator_table(table.model, fine, eps_row),
                 error_estimate=est, tol=table.tol, elapsed_s=table.elapsed_s, flags=list(table.flags),
                 displacement=(ur, ut), **m)


def _between(x: np.ndarray, y: np.ndarray, ok: np.ndarray, xf: np.ndarray) -> np.ndarray:
    """``y(x)`` at ``xf`` by a cubic spline through the nodes ``ok`` (linear through two), NaN
    wherever ``xf`` is not between two neighbouring ``ok`` nodes: never extrapolated."""
    out = np.full(xf.shape, np.nan)
    if ok.sum() < 2:
        return out
    f = CubicSpline(x[ok], y[ok]) if ok.sum() >= 4 else (lambda t: np.interp(t, x[ok], y[ok]))
    k = np.clip(np.searchsorted(x, xf, side="right") - 1, 0, x.size - 2)
    inside = (ok[k] & ok[k + 1]) | np.isin(xf, x[ok])
    out[inside] = f(xf[inside])
    return out


def _halves(x: np.ndarray, y: np.ndarray, ok: np.ndarray) -> float:
    """Largest difference at the odd valid nodes between ``y`` and the spline through the even
    ones: the interpolation error at twice the spacing, a bound for the spline on all nodes."""
    idx = np.nonzero(ok)[0]
    if idx.size < 5:
        return 0.0 if idx.size < 3 else float(np.max(np.abs(np.diff(y[idx], 2))))
    even, odd = idx[::2], idx[1:-1:2]
    return float(np.max(np.abs(CubicSpline(x[even], y[even])(x[odd]) - y[odd])))


SMOOTH = ("area", "volume", "area_raw", "reach")        # interpolated as they are
LOGS = ("deform", "deform_raw")                          # interpolated in log


def refine_features(table: Table, factor: int) -> Table:
    """A non-linear model's table on a grid ``factor`` times denser in both ``alpha`` and ``ln E``,
    without new solves: the imaged features are interpolated, first along each row (in ``ln E``,
    ``ln deform``), then along each column (in ``alpha``), by cubic splines through the valid
    nodes only -- a new point between two valid nodes or NaN (never extrapolated beyond the
    solver's reach).  The spline through every other node, compared at the nodes it skips,
    bounds the interpolation error of ``deform`` (relative); it is added to the estimates."""
    factor = validate.integer("factor", factor, 1, 64)
    if factor == 1:
        return table

    def dense(g):
        return np.concatenate([np.linspace(g[i], g[i + 1], factor + 1)[:-1] for i in range(g.size - 1)] + [g[-1:]])

    a, s = table.alpha, np.log(table.young)
    af, sf = dense(a), dense(s)
    ga, gaf = -np.log1p(-a), -np.log1p(-af)       # the gap's log: deform grows like a power of 1 - alpha
    ok = table.valid
    vals = {k: getattr(table, k) for k in SMOOTH} | {k: np.log(np.where(ok, getattr(table, k), 1.0)) for k in LOGS}
    worst = 0.0
    rows = {}
    for k, v in vals.items():
        rows[k] = np.array([_between(s, v[i], ok[i], sf) for i in range(a.size)])
        if k == "deform":
            worst = max([worst] + [_halves(s, v[i], ok[i]) for i in range(a.size)])
    ok_rows = np.all([np.isfinite(r) for r in rows.values()], axis=0)
    out = {}
    for k, v in rows.items():
        out[k] = np.array([_between(ga, v[:, j], ok_rows[:, j], gaf) for j in range(sf.size)]).T
        if k == "deform":
            worst = max([worst] + [_halves(ga, v[:, j], ok_rows[:, j]) for j in range(sf.size)])
    good = np.all([np.isfinite(v) for v in out.values()], axis=0)
    for k in LOGS:
        out[k] = np.exp(out[k])
    E = np.exp(sf)
    eps_row = table.channel.eps(E, table.model.young_per_shear)
    est_rows = np.interp(af, a, table.error_estimate) + worst
    pe = None
    if table.point_estimate is not None:
        solved = np.isfinite(table.point_estimate)
        pe = np.where(good, np.max(table.point_estimate[solved], initial=0.0) + worst, np.nan)
    flags = list(table.flags) + [f"refined x{factor} in alpha and ln E by splines through the valid nodes; "
                                 f"interpolation bound on deform {worst:.2g} (relative)"]
    return Table(model=table.model, channel=table.channel, alpha=af, young=E, eps=np.tile(eps_row, (af.size, 1)),
                 indicators=_indicator_table(table.model, af, eps_row), error_estimate=est_rows, tol=table.tol,
                 elapsed_s=table.elapsed_s, flags=flags, displacement=None, simple=good, point_estimate=pe,
                 eps_reached=table.eps_reached, finite=dict(table.finite or {}, interpolation_bound=worst,
                                                           refined=factor), **out)


def _measure(z: np.ndarray, rho: np.ndarray, R: float, hull: bool = True) -> dict[str, np.ndarray]:
    """The features of the imaged curves (tube units in, SI out); a curve with NaN samples (a
    point the model left out) gives NaN features and is not simple."""
    ok = np.all(np.isfinite(z) & np.isfinite(rho), axis=-1)
    if not ok.all():
        out = {k: np.full(ok.shape, np.nan) for k in ("area", "deform", "volume", "area_raw", "deform_raw", "reach")}
        out["simple"] = np.zeros(ok.shape, dtype=bool)
        if ok.any():
            part = _measure(z[ok], rho[ok], R, hull)
            for k, v in part.items():
                out[k][ok] = v
        return out
    f = contour.features(z, rho, quadrature="spectral", check=False, hull=hull)
    return {"area": f.area_convex * R**2, "deform": f.deformation_convex, "volume": f.volume * R**3,
            "area_raw": f.area * R**2, "deform_raw": f.deformation, "reach": f.breadth / 2,
            "simple": contour.simple(z, rho)}


def _indicator_table(model, a: np.ndarray, eps: np.ndarray) -> dict[str, np.ndarray]:
    rows = [strain_indicators(float(ai), eps, model.core(float(ai))) for ai in a]
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


def isoelastics(table: Table, young) -> list[np.ndarray]:
    """Lines of constant modulus over the table's sizes, valid points only: for each ``E`` in
    ``young`` (Pa) an array of rows ``(area m^2, deform, volume m^3, alpha)``.

    For a model linear in ``eps`` any modulus in the table's range is measured exactly from the
    stored displacements (no new solve); otherwise the features are interpolated along each row
    in ``ln E`` through its valid points (as :func:`refine_features`), none beyond them."""
    E = validate.reals("young", young)
    lo, hi = table.young[0], table.young[-1]
    if np.any(E < lo * (1 - 1e-12)) or np.any(E > hi * (1 + 1e-12)):
        raise ParameterError(f"isoelastic moduli must lie in the table's range [{lo:g}, {hi:g}] Pa")
    if table.displacement is not None:
        eps = table.channel.eps(E, table.model.young_per_shear)
        m = _measure(*surface_curves(table.alpha, *table.displacement, eps), table.channel.radius)
    else:   # a non-linear model: the features along each row in ln E, through its valid nodes
        s, ok = np.log(table.young), table.valid
        m = {k: np.array([_between(s, getattr(table, k)[i], ok[i], np.log(E)) for i in range(table.alpha.size)])
             for k in ("area", "volume", "reach")}
        m["deform"] = np.exp([_between(s, np.log(np.where(ok[i], table.deform[i], 1.0)), ok[i], np.log(E))
                              for i in range(table.alpha.size)])
        m["simple"] = np.isfinite(m["area"]) & np.isfinite(m["deform"])
    ok = m["simple"] & (m["reach"] < 1.0)
    return [np.column_stack([m["area"][ok[:, j], j], m["deform"][ok[:, j], j], m["volume"][ok[:, j], j],
                             table.alpha[ok[:, j]]]) for j in range(E.size)]
