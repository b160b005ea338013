"""The inverse query: Young's modulus from a measured (projected area, deformation).

The table gives ``area(alpha, E)`` and ``deform(alpha, E)`` on a regular grid in
``(alpha, s = ln E)``.  Both are smooth there (the shape is ``alpha e_r + eps u``), so bicubic
splines of ``area / R^2`` and ``ln deform`` interpolate them to ``O(h^4)``; the measured pair
is then inverted by Newton's method on the two splines (started from the nearest grid node,
found with a k-d tree).  The same inversion on the splines of the even and of the odd nodes
gives an upper bound of the interpolation error (a coarse error is ~16 times the fine one).

The answer carries the model's small-strain indicators at that point ((2.34), (2.37),
(3.102)), evaluated exactly at the recovered ``(alpha, eps)``.  A point outside the table, or
where the imaged curve would cross the wall or itself, is refused (:class:`ParameterError`):
the inverse never extrapolates.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline, RectBivariateSpline
from scipy.spatial import cKDTree

from harmonic import contour, validate
from harmonic.exceptions import ParameterError
from harmonic.validity import THRESHOLD, ValidityWarning

from .models import strain_indicators, surface_curves
from .table import Table


@dataclass(frozen=True)
class Modulus:
    """Young's modulus of one measured cell, with where it sits in the model."""

    young: float                 # Pa
    alpha: float                 # r_cell / R
    cell_radius: float           # m
    eps: float                   # strain parameter (2.17)
    area: float                  # m^2 (the measured input)
    deform: float
    interpolation_error: float   # relative bound on young from the table's interpolation
    indicators: dict[str, float] = field(default_factory=dict)
    small_strain: bool = True    # every indicator <= THRESHOLD

    def as_dict(self) -> dict:
        return {"emodulus_kPa": self.young / 1e3, "emodulus_Pa": self.young, "alpha": self.alpha,
                "cell_radius_um": self.cell_radius * 1e6, "eps": self.eps,
                "area_um": self.area * 1e12, "deform": self.deform,
                "interpolation_error": self.interpolation_error, "indicators": dict(self.indicators),
                "small_strain": self.small_strain, "indicator_threshold": THRESHOLD}


class _Splines:
    def __init__(self, a: np.ndarray, s: np.ndarray, area: np.ndarray, logd: np.ndarray):
        self.a, self.s = a, s
        self.area = RectBivariateSpline(a, s, area, kx=3, ky=3)
        self.logd = RectBivariateSpline(a, s, logd, kx=3, ky=3)

    def solve(self, a0, s0, A, L, iters: int = 40):
        """Newton on ``(area(a, s) - A, logd(a, s) - L)`` from ``(a0, s0)`` (arrays)."""
        a, s = a0.copy(), s0.copy()
        lo_a, hi_a, lo_s, hi_s = self.a[0], self.a[-1], self.s[0], self.s[-1]
        for _ in range(iters):
            f1 = self.area.ev(a, s) - A
            f2 = self.logd.ev(a, s) - L
            j11, j12 = self.area.ev(a, s, dx=1), self.area.ev(a, s, dy=1)
            j21, j22 = self.logd.ev(a, s, dx=1), self.logd.ev(a, s, dy=1)
            det = j11 * j22 - j12 * j21
            da = (j22 * f1 - j12 * f2) / det
            ds = (j11 * f2 - j21 * f1) / det
            a = np.clip(a - da, lo_a, hi_a)
            s = np.clip(s - ds, lo_s, hi_s)
            if np.all(np.abs(da) < 1e-13) and np.all(np.abs(ds) < 1e-12):
                break
        resid = np.maximum(np.abs(self.area.ev(a, s) - A) / np.abs(A), np.abs(self.logd.ev(a, s) - L))
        return a, s, resid


class Inverse:
    """Young's modulus from ``(area, deform)`` through a table (SI units).

    Parameters
    ----------
    table : Table
        A :func:`cytometry.table.compute` table (at least 8 x 8 nodes).
    """

    def __init__(self, table: Table):
        if table.displacement is None:           # a non-linear model: scattered inverse
            self._scattered(table)
            return
        self._points = None
        if table.alpha.size < 8 or table.young.size < 8:
            raise ParameterError("the inverse needs a table of at least 8 x 8 nodes")
        self.table = table
        R2 = table.channel.radius ** 2
        a, s = table.alpha, np.log(table.young)
        area = table.area / R2
        logd = np.log(np.maximum(table.deform, 1e-300))
        self.fine = _Splines(a, s, area, logd)
        self.coarse = []
        for start in (0, 1):   # the even and the odd nodes (with the table's corners)
            ia = np.unique(np.r_[0, np.arange(start, a.size, 2), a.size - 1])
            js = np.unique(np.r_[0, np.arange(start, s.size, 2), s.size - 1])
            self.coarse.append(_Splines(a[ia], s[js], area[np.ix_(ia, js)], logd[np.ix_(ia, js)]))
        self.reach = RectBivariateSpline(a, s, table.reach, kx=3, ky=3)
        self._scale = (np.ptp(area), np.ptp(logd))
        self._tree = cKDTree(np.column_stack([area.ravel() / self._scale[0], logd.ravel() / self._scale[1]]))
        self._nodes = np.stack(np.meshgrid(a, s, indexing="ij"), axis=-1).reshape(-1, 2)
        self._valid = table.valid
        self._u = None if table.displacement is None else CubicSpline(a, np.stack(table.displacement), axis=1)

    def _scattered(self, table: Table) -> None:
        """A table with left-out points (a non-linear model beyond its solver's reach): refined
        (:func:`cytometry.table.refine_features`, x4) and inverted by scattered interpolation of
        ``(alpha, ln E)`` over its valid points in ``(area / R^2, ln deform)`` -- Clough-Tocher
        (C1 cubic), with its difference from the piecewise-linear interpolant (plus the
        refinement's bound) as the estimate; outside the valid points' triangulation, or in a
        grid cell with a left-out corner, nothing is returned."""
        from scipy.interpolate import CloughTocher2DInterpolator, LinearNDInterpolator

        from .table import refine_features

        if table.valid.sum() < 9:
            raise ParameterError("the inverse needs a table with at least 9 valid points")
        self.table = table
        dense = refine_features(table, 4) if table.alpha.size * table.young.size < 2500 else table
        self._dense = dense
        ok = dense.valid
        R2 = table.channel.radius ** 2
        x = np.column_stack([dense.area[ok] / R2, np.log(dense.deform[ok])])
        self._scale = (np.ptp(x[:, 0]), np.ptp(x[:, 1]))
        xs = x / self._scale
        y = np.column_stack([np.broadcast_to(dense.alpha[:, None], ok.shape)[ok],
                             np.broadcast_to(np.log(dense.young)[None, :], ok.shape)[ok]])
        self._points = (CloughTocher2DInterpolator(xs, y), LinearNDInterpolator(xs, y))
        self._bound = float(np.nanmax(dense.error_estimate)) if dense is not table else 0.0
        self._u = None
        self._valid = dense.valid

    def _many_scattered(self, Ad: np.ndarray, L: np.ndarray):
        ct, lin = self._points
        q = np.column_stack([Ad / self._scale[0], L / self._scale[1]])
        y, y1 = ct(q), lin(q)
        a, s = y[:, 0], y[:, 1]
        est = np.abs(np.expm1(y1[:, 1] - s)) + self._bound
        resid = np.where(np.isfinite(s), 0.0, np.inf)
        a, s = np.nan_to_num(a, nan=self.table.alpha[0]), np.nan_to_num(s, nan=np.log(self.table.young[0]))
        return a, s, resid, est

    def _physical(self, a: np.ndarray, s: np.ndarray, eps: np.ndarray) -> np.ndarray:
        """Whether the imaged curves at ``(alpha, eps)`` are simple and clear of the wall:
        measured on the displacement interpolated in alpha (linear models), else on the
        table's nodes around the point."""
        if self._u is not None:
            ur, ut = self._u(a)
            z, rho = surface_curves(a, ur, ut, eps, paired=True)
            return contour.simple(z, rho) & (rho.max(-1) < 1.0)
        if self._points is None:
            return self._cells(self.table, a, s) & (self.reach.ev(a, s) < 1.0)
        return self._cells(self._dense, a, s)

    def _cells(self, t: Table, a: np.ndarray, s: np.ndarray) -> np.ndarray:
        ls = np.log(t.young)
        out = np.zeros(a.shape, dtype=bool)
        for k in range(a.size):       # every corner of the grid cell around the point is valid
            i = min(int(np.searchsorted(t.alpha, a[k])), t.alpha.size - 1)
            j = min(int(np.searchsorted(ls, s[k])), t.young.size - 1)
            out[k] = self._valid[max(i - 1, 0):i + 1, max(j - 1, 0):j + 1].all()
        return out

    def many(self, area, deform) -> dict[str, np.ndarray]:
        """Invert many measured cells at once (arrays; area in m^2).

        Returns arrays ``young`` (Pa; NaN where refused), ``alpha``, ``eps``,
        ``interpolation_error``, ``small_strain``, one array per indicator, and ``status``:
        0 inverted, 1 outside the table, 2 the imaged shape would cross the wall or itself.
        """
        A = validate.reals("area", area)
        D = validate.reals("deform", deform)
        if A.shape != D.shape:
            raise ParameterError("area and deform must have the same shape")
        if np.any(A <= 0):
            raise ParameterError("area must be > 0 (m^2)")
        if np.any((D <= 0) | (D >= 1)):
            raise ParameterError("deform must lie in (0, 1)")
        t = self.table
        Ad, L = A / t.channel.radius**2, np.log(D)
        if self._points is not None:
            a, s, resid, est = self._many_scattered(Ad, L)
        else:
            _, idx = self._tree.query(np.column_stack([Ad / self._scale[0], L / self._scale[1]]))
            a, s, resid = self.fine.solve(self._nodes[idx, 0], self._nodes[idx, 1], Ad, L)
            est = np.zeros_like(s)
            for coarse in self.coarse:
                est = np.maximum(est, np.abs(np.expm1(coarse.solve(a, s, Ad, L)[1] - s)))
        E = np.exp(s)
        eps = t.channel.eps(E, t.model.young_per_shear)
        status = np.where(resid > 1e-9, 1, 0)
        inside = status == 0
        status[inside] = np.where(self._physical(a[inside], s[inside], eps[inside]), 0, 2)
        ind = [strain_indicators(float(ak), np.array([ek]), t.model.core(float(ak))) for ak, ek in zip(a, eps)]
        names = sorted(ind[0]) if ind else []
        out = {k: np.array([d[k][0] for d in ind]) for k in names}
        small = np.ones(A.shape, dtype=bool)
        for k in names:
            small &= out[k] <= THRESHOLD
        ok = status == 0
        out.update({"young": np.where(ok, E, np.nan), "alpha": a, "eps": eps, "status": status,
                    "interpolation_error": est, "small_strain": small,
                    "indicator_names": names})
        return out

    def __call__(self, area: float, deform: float, *, warn: bool = True) -> Modulus:
        """Invert one measured cell: area in m^2, deformation; refused (ParameterError) outside
        the table or where the imaged shape would cross the wall or itself."""
        r = self.many(area, deform)
        if r["young"].size != 1:
            raise ParameterError("call the inverse with one area and deformation (use many() for arrays)")
        t = self.table
        A, D = float(validate.reals("area", area)[0]), float(validate.reals("deform", deform)[0])
        where = f"area {A * 1e12:.5g} um^2, deform {D:.5g}"
        if r["status"][0] == 1:
            lo, hi = t.young[0] / 1e3, t.young[-1] / 1e3
            raise ParameterError(
                f"{where} is outside the table (cell radius {t.cell_radius[0] * 1e6:.3g} .. "
                f"{t.cell_radius[-1] * 1e6:.3g} um, E {lo:.3g} .. {hi:.3g} kPa): no extrapolated modulus")
        if r["status"][0] == 2:
            raise ParameterError(f"{where}: the model's imaged shape there would cross the wall or itself "
                                 f"(no physical modulus)")
        E, a = float(r["young"][0]), float(r["alpha"][0])
        ind = {k: float(r[k][0]) for k in r["indicator_names"]}
        small = bool(r["small_strain"][0])
        if warn and not small and t.model.linear:      # the finite model has no small-strain limit
            bad = ", ".join(f"{k} = {v:.3g}" for k, v in ind.items() if v > THRESHOLD)
            warnings.warn(f"{where}: E = {E / 1e3:.4g} kPa from the {t.model.name} theory outside its "
                          f"range: {bad} (should be << 1; (2.34), (2.37))", ValidityWarning, stacklevel=2)
        return Modulus(young=E, alpha=a, cell_radius=a * t.channel.radius, eps=float(r["eps"][0]), area=A,
                       deform=D, interpolation_error=float(r["interpolation_error"][0]), indicators=ind,
                       small_strain=small)
