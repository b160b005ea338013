"""The result of :func:`bie.solve`: values, JSON summary, surface tractions and flow fields."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from harmonic import validate
from harmonic.exceptions import ParameterError
from harmonic.particle import Solution, SurfaceTraction, plain
from harmonic.refine import refine
from harmonic.threads import single_thread

from . import operators as ops
from .discrete import MAX_NODES, Discrete, Resolution, next_resolution, solve_once, traction_difference, unit_tractions
from .quadrature import lagrange_matrix
from .wallmatrix import kgrid


@dataclass(kw_only=True)
class BieFields(Solution):
    """The fields a rigid particle's bie result adds to :class:`harmonic.particle.Solution`
    (:class:`BieSolution`, :class:`bie.curve.CurveSolution`); ``discrete`` is the subclass's."""

    variant: str
    D_reciprocal: float
    dP_extra_error: float
    nodes: int
    panels: int
    allow_unconverged: bool = False
    method: str = "bie"

    @property
    def wall_nodes(self) -> int:
        return 0 if self.discrete.can is None else self.discrete.can.size

    @property
    def wavenumbers(self) -> int:
        return 0 if self.discrete.grid is None else self.discrete.grid.size


@dataclass
class BieSolution(BieFields):
    """Result of :func:`solve` (fields as in the JSON contract of ``tubeflow solve``).

    Attributes
    ----------
    alpha, aspect, shape, variant : float, float, str, str
        Equatorial radius (tube radius 1), axial/equatorial semi-axis ratio, shape, variant.
    force : float
        Axial body force per unit volume.
    K, D : float
        Wall factors ``F = 6 pi alpha (D - K V)`` (``alpha`` the equatorial radius).
    D_reciprocal : float
        ``D`` from the T traction alone (reciprocal theorem).
    V, V_hat, V_tilde : float
        Particle velocity ``V = V_hat + V_tilde``, ``V_hat = D/K``,
        ``V_tilde = vol f / (6 pi alpha K)``.
    dP_extra : float
        Extra pressure drop (4.5) of the particle moving at ``V``.
    dP_extra_error : float
        Its estimated absolute error: ``estimates["dP_extra"] (|dP_P| + |V dP_T|)``.  The two
        unit drops cancel strongly for small particles (by ~1e5 at alpha = 0.05), so the
        error relative to ``|dP_extra|`` itself can be much larger than ``tol``.
    converged, error_estimate : bool, float
        Whether the estimate (the largest of :attr:`estimates`) is ``<= tol``.
    estimates : dict
        Estimated error of each result as ``tol`` bounds it (:mod:`harmonic.refine`): ``K``,
        ``D`` relative, ``V`` over ``|V_hat| + |V_tilde|`` (or ``force`` over its two terms
        when the velocity is prescribed), ``dP_extra`` over ``|dP_P| + |V dP_T|``, and
        ``D_reciprocal``: the change of the reciprocal-theorem D and its distance to D.
    nodes, panels : int
        Quadrature nodes and panels on the particle's generating curve (full curve).
    elapsed_s : float
        Wall time of the solve (both resolutions).
    """

    # the fields of harmonic.particle.Solution and of BieFields, then:
    aspect: float
    shape: str
    discrete: Discrete = field(repr=False)
    coarse: Discrete = field(repr=False)
    particle: object = None  # the description solved (harmonic.particle.Sphere or Spheroid)

    @property
    def coated(self) -> bool:
        return False

    def to_dict(self) -> dict:
        """JSON-ready summary (plain Python floats, ints, bools and strings)."""
        keys = ("method", "alpha", "aspect", "shape", "variant", "force", "tol", "K", "D",
                "D_reciprocal", "V", "V_hat", "V_tilde", "dP_extra", "dP_extra_error", "converged",
                "error_estimate", "nodes", "panels", "elapsed_s")
        out = {k: getattr(self, k) for k in keys}
        out["estimates"] = {k: float(v) for k, v in self.estimates.items()}
        out.update(wall_nodes=self.wall_nodes, wavenumbers=self.wavenumbers,
                   refine=self.discrete.res.refine)
        return plain(out)

    # ------------------------------------------------------------------ traction
    @functools.cached_property
    def _field(self) -> tuple[Discrete, float]:
        """The resolution whose unit tractions change by less than ``tol`` (max-norm,
        relative) under a further refinement; tractions converge more slowly than K, D."""
        b = self.discrete
        known = {d.res: d for d in (self.coarse, b) if d is not None}  # the solve's own pair

        def finer(level: Resolution, d: Discrete) -> Resolution | None:
            return next_resolution(d.body, d.variant, level, d.panels.size)

        def solve(level: Resolution) -> Discrete:
            return known[level] if level in known else solve_once(b.body, b.variant, level)

        c = self.coarse
        start = c.res if c is not None and next_resolution(c.body, c.variant, c.res, c.panels.size) == b.res else b.res
        r = refine(solve, start, finer, traction_difference, self.tol)
        r.check(None, self.allow_unconverged, "bie (surface tractions)", f"alpha={self.alpha!r}",
                f"{r.solution.panels.size} nodes, cap {MAX_NODES}")
        return r.solution, r.estimate

    @property
    def field_discrete(self) -> Discrete:
        """The traction-accurate solve behind :meth:`traction` and :meth:`fields`."""
        return self._field[0]

    @property
    def traction_error_estimate(self) -> float:
        return self._field[1]

    def traction(self, theta, V: float | None = None) -> SurfaceTraction:
        """Traction of the fluid on the particle at curve parameters ``theta`` in ``[0, pi]``.

        ``theta`` is the spheroid parameter (``rho = b sin theta``, ``z = a cos theta``), the
        polar angle from the front for the sphere.  The flow is ``P + V T`` (default: the
        free particle's ``V``).  Returns ``f_z, f_rho`` and the normal and tangential
        components ``f_n = f . n``, ``f_t = f . t`` (``t`` along increasing ``theta``; for
        the sphere ``sigma_rr`` and ``sigma_r theta``) as a
        :class:`~harmonic.particle.SurfaceTraction` (unpacks as ``f_n, f_t``).  Resolved to
        ``tol`` in max-norm on its own (:attr:`traction_error_estimate`).
        """
        th = validate.reals("theta", theta)
        if np.any(th < 0) or np.any(th > math.pi):
            raise ParameterError(f"theta must lie in [0, pi], got {theta!r}")
        V = self.V if V is None else validate.real("V", V)
        d = self.field_discrete
        fz2, fr2 = unit_tractions(d, th)
        c = np.array([1.0, V])
        fz, fr = fz2 @ c, fr2 @ c
        nr, nz = d.body.normal(th)
        tr, tz = d.body.b * np.cos(th), -d.body.a * np.sin(th)
        h = np.hypot(tr, tz)
        tr, tz = tr / h, tz / h
        return SurfaceTraction(fr * nr + fz * nz, fr * tr + fz * tz, theta=th, f_z=fz, f_rho=fr)

    # ------------------------------------------------------------------ deformation
    @functools.cached_property
    def deformation(self):
        """Leading-order deformation of the elastic sphere driven by these tractions
        (:func:`bie.surface.deformation`, :mod:`harmonic.elastic`); sphere only."""
        from .surface import deformation

        return deformation(self)

    def surface_displacement(self, theta, which: str = "outer") -> np.ndarray:
        """``u_r^(0)(alpha, theta)`` of the elastic sphere (eps-free, (2.70))."""
        if which != "outer":
            raise ParameterError("which='inner' needs a coated particle")
        return self.deformation.surface_displacement(validate.reals("theta", theta))[0]

    # ------------------------------------------------------------------ fields
    def fields(self, rho, z) -> dict[str, np.ndarray]:
        """Lab-frame velocity ``(u_rho, u_z)`` and pressure ``p`` of the free particle.

        Lab frame: wall at rest, the particle moving at ``V``, Poiseuille ``(1 - rho^2)
        e_z`` far away; pressure gauge ``p = 0`` on ``z = 0`` (``p -> -4 z`` far away, plus
        ``-+ dP+/2``).  Points inside or on the particle get the rigid velocity and ``p = nan``
        (the surface pressure is in :meth:`traction`).
        Uses the traction-accurate resolution (:attr:`field_discrete`); accuracy degrades
        within a small fraction of a panel length of the surface.
        """
        r = validate.reals("rho", rho)
        zz = validate.reals("z", z)
        r, zz = np.broadcast_arrays(r, zz)
        shape = r.shape
        r, zz = r.ravel().astype(float), zz.ravel().astype(float)
        if np.any(r < 0) or (self.variant != "unbounded" and np.any(r > 1)):
            raise ParameterError("rho must lie in [0, 1] (tube radius 1)")
        d = self.field_discrete
        if d.can is not None:
            zmax = d.body.a + d.res.wall_margin - 1.0
            if np.any(np.abs(zz) > zmax):
                raise ParameterError(f"z must lie in [-{zmax:g}, {zmax:g}] (one tube radius inside the "
                                     "end caps of the discretised wall)")
        b = d.body
        inside = (r / b.b) ** 2 + (zz / b.a) ** 2 <= 1.0 + 1e-12  # on the surface: rigid, p = nan
        out = ~inside
        uz = np.full(r.size, self.V)
        ur = np.zeros(r.size)
        pr = np.full(r.size, np.nan)
        if out.any():
            ro, zo = r[out], zz[out]
            u, pd = _disturbance(d, ro, zo)
            c = np.array([1.0, self.V])
            no = ro.size
            uz[out] = (1.0 - ro**2) + u[:no] @ c
            ur[out] = u[no:] @ c
            pr[out] = -4.0 * zo + pd @ c
        if d.can is not None:
            # on the discretised wall the single-layer pressure jumps; the fluid-side value is
            # -n.sigma.n = n.q there (no slip: d u_n / d n = 0), from the wall density
            on = out & (r >= 1.0 - 1e-12)
            if on.any():
                pr[on] = -4.0 * zz[on] + _wall_normal_density(d, zz[on]) @ np.array([1.0, self.V])
        return {"u_rho": ur.reshape(shape), "u_z": uz.reshape(shape), "p": pr.reshape(shape)}


def _wall_normal_density(d: Discrete, z: np.ndarray) -> np.ndarray:
    """``n . q`` on the discretised tube wall at heights ``z`` (``(len(z), 2)``, P and T),
    interpolated on the wall panels; ``n = -e_rho`` points into the fluid."""
    c = d.can
    up = c.upper()
    nu = up.size
    qr = np.zeros((c.size, 2))
    qr[up], qr[c.mirror[up]] = d.q_wall[nu:], -d.q_wall[nu:]
    wall = np.nonzero(c.piece == 1)[0]  # the wall segment (caps are pieces 0 and 2)
    L = -c.prm[wall[0], 1]
    u = (z + L) / (2 * L)  # segment parameter
    k = wall[np.clip(np.searchsorted(c.pb[wall], u, side="left"), 0, wall.size - 1)]
    out = np.empty((z.size, 2))
    x = c.t[: c.order]
    for i, (kk, uu) in enumerate(zip(k, u)):
        t = (2 * uu - c.pa[kk] - c.pb[kk]) / (c.pb[kk] - c.pa[kk])
        sl = slice(c.start[kk], c.start[kk] + c.order)
        out[i] = -(lagrange_matrix(x, np.array([t]))[0] @ qr[sl])
    return out


def _disturbance(d: Discrete, rho: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Disturbance velocity ``(2 nt, 2)`` and pressure ``(nt, 2)`` of the unit problems."""
    neg = -np.ones(rho.size, dtype=np.int64)
    zero = np.zeros(rho.size)
    with single_thread():
        Au = ops.free_matrix(d.panels, rho, z, neg, zero)
        Ap = ops.free_matrix(d.panels, rho, z, neg, zero, pressure=True)
        u = Au @ d.q
        pd = Ap @ d.q
        if d.can is not None:
            u += ops.free_matrix(d.can, rho, z, neg, zero) @ d.q_wall
            pd += ops.free_matrix(d.can, rho, z, neg, zero, pressure=True) @ d.q_wall
        if d.variant == "green":
            p = d.panels
            ups = ops.upsampling(p)
            g = kgrid(rho, z, ups.rho, ups.z, decay=d.res.decay, w_osc=d.res.w_osc)
            u += ops.wall_matrix(g, p, rho, z, up=ups) @ d.q
            pd += ops.wall_matrix(g, p, rho, z, pressure=True, up=ups) @ d.q
    return u, pd


