"""One discretisation of the unit problems: resolution parameters, assembly and solve.

See :mod:`bie.solver` for the formulation.  A :class:`Discrete` holds the force density
``q = -f`` on the fluid at the upper-half nodes (the lower half follows by the parity of
:mod:`bie.operators`), the wall factors and the unit pressure drops of one resolution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from harmonic.threads import single_thread

from . import operators as ops
from .geometry import Panels, Spheroid, can_panels, particle_panels
from .quadrature import lagrange_matrix
from .wallmatrix import KGrid, kgrid

REFINE_STEP = 1.4
MAX_NODES = 1600  # cap on the particle's quadrature nodes (full curve)


EPS = float(np.finfo(float).eps)


def rounding_floor(K: float) -> float:
    """The error of K and D that no refinement removes, ``16 eps (32 + K)``: measured against
    the method of reflections in extended precision, the single layer with the tube's Green's
    function loses 5-7.4 ``eps K`` in K and D near contact (alpha = 0.95 .. 0.9995: 4e-12 ..
    5e-7), where the gap's lubrication forces amplify rounding, and up to ~1.2e-13 for small
    spheres.  Every bie route's estimate carries it (rigid, coated, curve)."""
    return 16.0 * EPS * (32.0 + abs(K))


@dataclass(frozen=True)
class Resolution:
    """Discretisation parameters: panel refinement factor, wavenumber grid bounds, and (for
    the discretised wall) the margin ``L - a`` between the end caps and the particle's ends."""

    refine: float
    decay: float
    w_osc: float
    wall_margin: float = 6.0

    def finer(self) -> Resolution:
        return Resolution(self.refine * REFINE_STEP, min(self.decay + 4.0, 44.0), self.w_osc,
                          self.wall_margin + 1.0)


def initial_resolution(tol: float) -> Resolution:
    """Starting resolution for a tolerance.

    Calibrated on the sphere (tests/test_bie_convergence.py): with the tube Green's
    function the error in K falls roughly exponentially with the refinement factor, e.g.
    at alpha = 0.99 from 1e-6 (refine 0.1, 96 nodes) to 1e-10 (refine 0.27, 128 nodes);
    the refined comparison solve is at ``1.4 refine``.
    """
    digits = -math.log10(tol)
    refine = 0.12 if digits <= 6.5 else 0.18 if digits <= 8.5 else 0.27 if digits <= 10.5 else 0.36
    # truncating the k-integrals at exp(-decay) costs about exp(-1.3 decay) .. exp(-1.9 decay) in K
    # for small and moderate alpha (less near contact, where K is large):
    # tests/test_bie_convergence.py; the comparison solve uses decay + 4.
    decay = min(36.0, max(12.0, 1.7 * digits + 6.0))
    return Resolution(refine, decay, 12.0)


@dataclass
class Discrete:
    """One solve of both unit problems at one resolution.

    ``q`` holds the force density on the fluid at the upper-half particle nodes
    (rows ``q_z`` then ``q_rho``; columns P, T); ``q_wall`` the same on the can.
    """

    body: Spheroid
    variant: str
    res: Resolution
    panels: Panels
    can: Panels | None
    grid: KGrid | None
    q: np.ndarray
    q_wall: np.ndarray | None
    K: float
    D: float
    D_reciprocal: float
    dP_unit: tuple[float, float]

    @property
    def alpha(self) -> float:
        return self.body.b

    def full_density(self) -> tuple[np.ndarray, np.ndarray]:
        """``(q_z, q_rho)`` at all particle nodes, shape ``(n, 2)`` each (columns P, T)."""
        p = self.panels
        up = p.upper()
        nu = up.size
        qz = np.empty((p.size, 2))
        qr = np.empty((p.size, 2))
        qz[up], qr[up] = self.q[:nu], self.q[nu:]
        qz[p.mirror[up]], qr[p.mirror[up]] = self.q[:nu], -self.q[nu:]
        return qz, qr


def unit_tractions(d: Discrete, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tractions ``(f_z, f_rho)`` of the fluid on the particle, each ``(len(theta), 2)``
    (columns: unit problems P, T), interpolated on the panels at curve parameters ``theta``."""
    p = d.panels
    qz, qr = d.full_density()
    x = p.t[: p.order]
    pan = np.clip(np.searchsorted(p.pb, theta, side="left"), 0, p.npanels - 1)
    loc = (2 * theta - p.pa[pan] - p.pb[pan]) / (p.pb[pan] - p.pa[pan])
    fz = np.empty((theta.size, 2))
    fr = np.empty((theta.size, 2))
    for i, (k, t) in enumerate(zip(pan, loc)):
        ell = lagrange_matrix(x, np.array([t]))[0]
        sl = slice(p.start[k], p.start[k] + p.order)
        fz[i] = -ell @ qz[sl]
        fr[i] = -ell @ qr[sl]
    return fz, fr


def traction_difference(a: Discrete, b: Discrete) -> float:
    """Max-norm change of the unit tractions (relative to their max-norm) on a fine grid."""
    th = np.linspace(0.0, math.pi, 4 * b.panels.size // b.panels.order + 33)
    za, ra = unit_tractions(a, th)
    zb, rb = unit_tractions(b, th)
    scale = np.maximum(np.abs(zb).max(axis=0), np.abs(rb).max(axis=0))  # per unit problem
    diff = np.maximum(np.abs(za - zb).max(axis=0), np.abs(ra - rb).max(axis=0))
    return max(float((diff / scale).max()), 4 * np.finfo(float).eps)


def _discretise(body: Spheroid, variant: str, res: Resolution):
    gap = None if variant == "unbounded" else 1.0 - body.b
    p = particle_panels(body, res.refine, gap)
    can = None
    if variant == "wall":
        first = 0.5 * math.sqrt(body.a**2 / body.b * (1.0 - body.b))
        can = can_panels(body.a + res.wall_margin, first, res.refine)
    return p, can


def next_resolution(body: Spheroid, variant: str, res: Resolution, nodes: int) -> Resolution | None:
    """The next finer resolution (:meth:`Resolution.finer`) whose particle panels carry more
    than ``nodes`` nodes -- the panel layout is rounded, so a finer factor can give the same
    panels, and comparing a layout with itself would bound nothing of its error (it did: at
    alpha = 0.6, tol = 1e-8 the traction estimate said 2e-11 for an error of 7e-8) -- or None
    beyond :data:`MAX_NODES`."""
    r = res.finer()
    for _ in range(40):
        n = _discretise(body, variant, r)[0].size
        if n > nodes:
            return r if n <= MAX_NODES else None
        r = Resolution(r.refine * REFINE_STEP, r.decay, r.w_osc, r.wall_margin)
    return None


def solve_once(body: Spheroid, variant: str, res: Resolution, panels: Panels | None = None) -> Discrete:
    """Assemble and solve both unit problems at one resolution (``panels``: use these
    particle panels instead of the graded layout of ``res.refine``)."""
    p, can = _discretise(body, variant, res)
    if panels is not None:
        p = panels
    up = p.upper()
    nu = up.size
    grid = None
    with single_thread():
        if variant == "wall":
            allp = p + can
            A = ops.self_matrix(allp)
            pu = allp.upper()
            on_particle = allp.body[pu] == 0
        else:
            A = ops.self_matrix(p)
            pu = up
            on_particle = np.ones(nu, dtype=bool)
            if variant == "green":
                ups = ops.upsampling(p)
                grid = kgrid(p.rho[up], p.z[up], ups.rho, ups.z, decay=res.decay, w_osc=res.w_osc)
                A += ops.wall_matrix(grid, p, up=ups)
        m = pu.size
        rhs = np.zeros((2 * m, 2))
        rho_t = (p + can).rho[pu] if can is not None else p.rho[pu]
        rhs[:m, 0] = np.where(on_particle, -(1.0 - rho_t**2), 0.0)
        rhs[:m, 1] = np.where(on_particle, 1.0, 0.0)
        sol = sla.lu_solve(sla.lu_factor(A), rhs)
    # particle unknowns come first in the node order of (p + can)
    sel = np.concatenate([np.nonzero(on_particle)[0], m + np.nonzero(on_particle)[0]])
    q = sol[sel]
    q_wall = None
    if can is not None:
        off = np.nonzero(~on_particle)[0]
        q_wall = sol[np.concatenate([off, m + off])]
    ds = 4.0 * math.pi * p.rho[up] * p.w[up]  # dS of a mirror pair
    six = 6.0 * math.pi * body.b
    wt = 1.0 - p.rho[up] ** 2
    Fz = ds @ q[:nu]  # int q_z dS for P, T
    Wz = (ds * wt) @ q[:nu]  # int (1 - rho^2) q_z dS
    K = Fz[1] / six
    D = -Fz[0] / six
    D_rec = Wz[1] / six
    dP = (-2.0 / math.pi * Wz[0], -2.0 / math.pi * Wz[1])
    return Discrete(body, variant, res, p, can, grid, q, q_wall, float(K), float(D), float(D_rec),
                    (float(dP[0]), float(dP[1])))


def difference(a: Discrete, b: Discrete) -> float:
    """Relative change of K, D, D_rec and the unit pressure drops between two solves."""
    d = [abs(a.K - b.K) / abs(b.K), abs(a.D - b.D) / abs(b.D), abs(a.D_reciprocal - b.D_reciprocal) / abs(b.D)]
    for x, y in zip(a.dP_unit, b.dP_unit):
        if y != 0.0:
            d.append(abs(x - y) / abs(y))
    return max(max(d), 4 * np.finfo(float).eps)


