"""What the coated cell's ALE model reports from a converged :class:`~fsi.coated_model.CoatedModel`.

Pressures are shifted to the seed's gauge ``p_f = 0`` at ``(z, rho) = (10, 0)`` (Section 4.2.1
and its footnote to (4.117)): the tube is shorter than that, so the point is reached along the
downstream Poiseuille line ``p = -4 z - dP+/2`` of the computational gauge of
:func:`fsi.ale_post.end_pressures` (the disturbance has decayed like ``exp(-4.47 z)`` long
before), i.e. the gauge offset is ``40 + dP+/2``; the MoR's cell pressure (4.75) is the same
statement at leading order.
"""

from __future__ import annotations

import math

import numpy as np

from harmonic.contour import features

from . import axisym, poroelastic
from .ale_post import at_points, end_pressures
from .coated_model import CoatedModel, surface_geometry
from .ngs import require
from .result import Surface

ngs = require()


class BoundarySampler:
    """Points of a curved mesh boundary at given polar angles about the origin.

    A point search (``mesh(x, y)``) fails where a curved element lies inside the true circle
    (the cell's concave side); here each element's own map is inverted for the angle (Newton
    in the element coordinate), so every sample lies on the discrete boundary itself.
    """

    def __init__(self, mesh, region: str, theta: np.ndarray):
        theta = np.asarray(theta, float)
        self.size = theta.size
        self.groups: list[tuple[np.ndarray, object]] = []
        done = np.zeros(theta.size, bool)
        xi = np.linspace(0.0, 1.0, 17)
        for el in mesh.Elements(ngs.BND):
            if el.mat != region:
                continue
            trafo = mesh.GetTrafo(ngs.ElementId(el))
            ang = self._angles(trafo, xi)
            lo, hi = min(ang[0], ang[-1]), max(ang[0], ang[-1])
            sel = np.nonzero((theta >= lo - 1e-13) & (theta <= hi + 1e-13) & ~done)[0]
            if sel.size == 0:
                continue
            order = np.argsort(ang)
            s = np.interp(theta[sel], ang[order], xi[order])
            for _ in range(5):
                h = 1e-7
                a0, a1 = self._angles(trafo, s), self._angles(trafo, s + h)
                s = s - (a0 - theta[sel]) * h / (a1 - a0)
            done[sel] = True
            self.groups.append((sel, trafo(self._rule(s))))
        if not done.all():
            raise ValueError(f"angles {theta[~done]} not found on the boundary {region!r}")

    @staticmethod
    def _rule(s):
        return ngs.IntegrationRule([(float(t),) for t in s], [0.0] * len(s))

    def _angles(self, trafo, s):
        pts = trafo(self._rule(s))
        return np.arctan2(ngs.y(pts).ravel(), ngs.x(pts).ravel())

    def __call__(self, cf) -> np.ndarray:
        """Values of ``cf`` at the samples, shape ``(n, cf.dim)``."""
        out = np.zeros((self.size, cf.dim))
        for sel, pts in self.groups:
            out[sel] = np.asarray(cf(pts)).reshape(len(sel), cf.dim)
        return out


def _shear(model: CoatedModel, geo: dict):
    gf = model.gfu.components
    return model.shear(geo, gf[0], gf[4], gf[6], gf[7])


def gauge(model: CoatedModel) -> tuple[float, float]:
    """``(dP+, offset)``: the extra pressure drop (4.5) from the end sections (a check of
    :func:`extra_pressure_drop`) and the shift from the computational gauge to the seed's
    ``p_f(10, 0) = 0``."""
    drop, shift = end_pressures(model)
    return drop, shift + 40.0 + drop / 2


def extra_pressure_drop(model: CoatedModel) -> float:
    """dP+ (4.5) by the reciprocal theorem with the Poiseuille flow ``(v_P, sigma_P)``::

        dP+ Q = int_surface [ (sigma_f n) . v_P - (sigma_P n) . v ] dA,    Q = pi / 2

    (n out of the coating; the second term vanishes for a rigid particle, whose surface moves
    rigidly, and is the coating's inflow/slip here; both terms are gauge free).  Only the
    solution near the coating enters, which the truncated tube perturbs there and back
    (``exp(-2 LAMBDA1 (L - alpha))``), while the end sections see the disturbance once."""
    gf = model.gfu.components
    geo = surface_geometry(gf[2], model.eps)
    z, r = ngs.x + model.eps * gf[2][0], geo["rc"]                  # the current point
    vP = ngs.CF((1 - r * r, 0.0))
    n = geo["nds"]                                                 # n |F T|
    sPn = ngs.CF((4 * z * n[0] - 2 * r * n[1], -2 * r * n[0] + 4 * z * n[1]))
    dens = (model.traction(geo, gf[4], _shear(model, geo)) * vP - sPn * gf[0]) * r
    return float(4.0 * ngs.Integrate(dens, model.mesh, ngs.BND, definedon=model.mesh.Boundaries("gamma"),
                                     order=2 * model.res.order + 2))


def cell_pressure(model: CoatedModel) -> float:
    """p_c (4.85) in the seed's gauge (nan without a cell)."""
    return model.cell_pressure_raw + gauge(model)[1]


def _displacement_at(model: CoatedModel, sampler: BoundarySampler):
    return model.eps.Get() * sampler(model.gfu.components[2])


def surfaces(model: CoatedModel, theta: np.ndarray) -> tuple[Surface, Surface | None]:
    """The deformed outer (coating) and inner (cell) surfaces at reference angles ``theta``.

    Tractions are the fluid's ``sigma_f n`` on the coating (the interface conditions
    (4.24)-(4.25) evaluated on the solution) and the cell's ``-p_c n0`` on the cell surface
    (seed gauge); ``n`` the current outward normals."""
    theta = np.asarray(theta, float)
    gf, eps = model.gfu.components, model.eps
    offset = gauge(model)[1]
    out = []
    for region in ("gamma", "cell"):
        if region == "cell" and not model.cell:
            out.append(None)
            continue
        smp = BoundarySampler(model.mesh, region, theta)
        xy = smp(ngs.CF((ngs.x, ngs.y)))
        disp = _displacement_at(model, smp)
        geo = surface_geometry(gf[2], eps)
        if region == "gamma":
            # the traction in the seed's gauge: -(p_p + offset) n + tau t
            t = smp((model.traction(geo, gf[4], _shear(model, geo)) - geo["nds"] * offset) / geo["stretch"])
        else:
            t = smp(geo["nds"] * (-(model.cell_pressure_raw + offset)) / geo["stretch"])
        out.append(Surface(theta=theta, z=xy[:, 0] + disp[:, 0], rho=xy[:, 1] + disp[:, 1], u_z=disp[:, 0],
                           u_rho=disp[:, 1], t_z=t[:, 0], t_rho=t[:, 1]))
    return out[0], out[1]


def contour(surface: Surface):
    """:func:`harmonic.contour.features` of a sampled surface (equispaced reference angles: the
    spectral quadrature, extremes by Newton on the series)."""
    return features(surface.z, surface.rho, quadrature="spectral")


def aspect_ratio(surface: Surface) -> float:
    """``A_r`` = largest width / axial length of the coated cell (Appendix B.2)."""
    return float(1.0 / contour(surface).aspect)


def axial_force(model: CoatedModel) -> float:
    """``F_z`` of the fluid on the coating (4.28) (zero at a converged state: the force balance)."""
    gf = model.gfu.components
    geo = surface_geometry(gf[2], model.eps)
    tr = model.traction(geo, gf[4], _shear(model, geo))
    return float(2 * math.pi * ngs.Integrate(tr[0] * geo["rc"], model.mesh, ngs.BND,
                                             definedon=model.mesh.Boundaries("gamma"), order=2 * model.res.order + 2))


def darcy_fields(model: CoatedModel):
    """Callables ``pressure(z, rho)`` (seed gauge) and ``flux(z, rho) -> (q_z, q_rho)`` (current
    Darcy flux relative to the skeleton, (4.10)) at *reference* points of the coating."""
    gf, eps = model.gfu.components, model.eps
    offset = gauge(model)[1]
    H = axisym.grad(gf[2])
    q = poroelastic.darcy_flux(H, gf[4], eps, model.darcy)
    mesh = model.mesh

    def pressure(z, rho):
        return at_points(mesh, gf[4], z, rho)[..., 0] + offset

    def flux(z, rho):
        vals = at_points(mesh, q, z, rho)
        return vals[..., 0], vals[..., 1]

    return pressure, flux


def skeleton_extremes(model: CoatedModel) -> tuple[float, float, float]:
    """``(min J, max J, smallest principal stretch)`` over the coating's quadrature points."""
    mesh, k = model.mesh, model.res.order
    pts = mesh.MapToAllElements(ngs.IntegrationRule(ngs.TRIG, 2 * k), mesh.Materials("solid"))
    H = axisym.grad(model.gfu.components[2])
    F = axisym.identity() + H * model.eps
    m = F.m(pts).reshape(-1, 2, 2)
    hoop = F.h(pts)[:, 0]
    J = np.linalg.det(m) * hoop
    stretch = min(np.linalg.svd(m, compute_uv=False).min(), hoop.min())
    return float(J.min()), float(J.max()), float(stretch)


def cell_volume(model: CoatedModel, eps: float | None = None) -> float:
    """Volume enclosed by the (discrete) cell surface at ``eps`` (default the model's), as
    ``pi int rho^2 n_rho ds`` -- not the ``x . n / 3`` form the cell's constraint is written in."""
    gf = model.gfu.components
    e = model.eps.Get() if eps is None else eps
    geo = surface_geometry(gf[2], e)
    dens = geo["rc"] * geo["rc"] * geo["nds"][1]
    return float(math.pi * ngs.Integrate(dens, model.mesh, ngs.BND, definedon=model.mesh.Boundaries("cell"),
                                         order=3 * model.res.order + 2))


def mean_axial_displacement(model: CoatedModel) -> float:
    """``int u_z dX / int dX`` over the coating (4.113), physical units."""
    r = axisym.rho()
    mesh = model.mesh
    num = ngs.Integrate(model.gfu.components[2][0] * r, mesh, definedon=mesh.Materials("solid"))
    den = ngs.Integrate(r, mesh, definedon=mesh.Materials("solid"))
    return float(model.eps.Get() * num / den)
