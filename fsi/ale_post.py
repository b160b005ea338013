"""What route A reports from a converged :class:`~fsi.ale_model.AleModel`.

Everything that integrates the fluid stress against the particle uses the fluid momentum
residual tested with a function whose trace on the particle is the weight (the consistent,
superconvergent way of integrating a Dirichlet boundary's reaction):

    int_particle t . g dS = -2 pi Mom(g_ext),   Mom(w) = int_fluid sigma : grad_x w  dx / (2 pi)

with ``t = sigma_f n`` the traction on the particle.  So the axial force is
``F_z = -2 pi Mom(e_z)``, and the extra pressure drop (4.5) follows from the reciprocal
theorem with the Poiseuille flow ``v_P = (1 - rho^2) e_z``: ``dP+ Q = int t . v_P dS`` (lab
frame; ``int sigma_P n dS = 0`` over the particle, ``Q = pi/2``), i.e. ``dP+ = -4 Mom(v_P)``.
"""

from __future__ import annotations

import math

import numpy as np

from . import axisym, solid
from .ale_model import AleModel, pinned_free_dofs, solve_linearized
from .ngs import require
from .result import Surface

ngs = require()


def _mom(model: AleModel, fields: dict, g) -> float:
    """``Mom(g)`` for a velocity-space function ``g`` (nonzero only next to the particle)."""
    r = axisym.rho()
    dens = fields["sigma"].inner(axisym.grad(g) * fields["Fai"]) * fields["Ja"] * r
    return float(ngs.Integrate(dens, model.mesh, definedon=model.mesh.Materials("fluid")))


def _interface_function(model: AleModel, cf):
    """The velocity-space function with trace ``cf`` on the particle and zero elsewhere."""
    g = ngs.GridFunction(model.spaces[0])
    g.Set(cf, definedon=model.mesh.Boundaries("gamma"))
    return g


def axial_force(model: AleModel, fields: dict | None = None) -> float:
    """``F_z`` of the fluid on the particle (2.14)."""
    fields = model.state() if fields is None else fields
    return -2 * math.pi * _mom(model, fields, _interface_function(model, ngs.CF((1.0, 0.0))))


def current_radius(model: AleModel):
    """``rho + eps u_rho`` as a coefficient function (on the particle and inside it)."""
    return ngs.y + model.eps * model.gfu.components[2][1]


def pressure_drops(model: AleModel) -> tuple[float, float, float]:
    """``(dP+ by the reciprocal theorem, dP+ from the end sections, gauge shift)``.

    The end values are the flux-weighted mean pressures ``int p v_P rho / int v_P rho`` at
    ``z = -/+ L``; the shift ``c`` makes their mean zero (the reported gauge).
    """
    st = model.state()
    rc = current_radius(model)
    recip = -4.0 * _mom(model, st, _interface_function(model, ngs.CF((1 - rc * rc, 0.0))))
    drop, shift = end_pressures(model, model.poiseuille)
    return float(recip), drop, shift


def end_pressures(model, poiseuille: bool = True) -> tuple[float, float]:
    """``(dP+ from the end sections, gauge shift)`` of any model whose ``gfu.components[1]`` is
    the fluid pressure (the flux-weighted means at ``z = -/+ L``; the shift makes their mean 0)."""
    p = model.gfu.components[1]
    w = (1 - ngs.y * ngs.y) * ngs.y
    ends = []
    for name in ("inlet", "outlet"):
        b = model.mesh.Boundaries(name)
        ends.append(ngs.Integrate(p * w * ngs.ds(definedon=b), model.mesh) /
                    ngs.Integrate(w * ngs.ds(definedon=b), model.mesh))
    L = model.res.half_length
    drop = ends[0] - ends[1] - (8 * L if poiseuille else 0.0)
    return float(drop), float(-(ends[0] + ends[1]) / 2)


def frozen_factors(model: AleModel) -> tuple[float, float]:
    """``(K, D)`` of the deformed shape, held rigid: two Stokes solves on the current mesh.

    ``F = 6 pi alpha (D - K V)`` (2.45): D from the Poiseuille flow past the particle at rest,
    K from the particle translating at V = 1 through fluid at rest (lab frame).
    """
    vv, qf = model.spaces[0], model.spaces[1]
    fes = ngs.FESpace([vv, qf])
    (v, p), (w, q) = fes.TnT()
    gf = model.gfu.components
    I = axisym.identity()
    Fa = I + (axisym.grad(gf[2]) + axisym.grad(gf[4])) * model.eps
    Fai, Ja = Fa.inv(), Fa.det()
    G = axisym.grad(v) * Fai
    sigma = G + G.T - I * p
    r = axisym.rho()
    a = ngs.BilinearForm(fes, condense=True)
    a += (sigma.inner(axisym.grad(w) * Fai) - q * G.trace()) * Ja * r * ngs.dx("fluid")
    free = pinned_free_dofs(fes, (vv, qf), model.res.half_length)
    out = ngs.GridFunction(fes)
    ez = _interface_function(model, ngs.CF((1.0, 0.0)))
    forces = []
    for case in ("poiseuille", "translation"):
        out.vec[:] = 0.0
        if case == "poiseuille":
            out.components[0].Set(ngs.CF((1 - ngs.y * ngs.y, 0.0)), definedon=model.mesh.Boundaries("inlet|outlet"))
        else:
            out.components[0].vec.data = ez.vec
        a.AssembleLinearization(out.vec)
        res = out.vec.CreateVector()
        a.Apply(out.vec, res)
        out.vec.data -= solve_linearized(a, free, res)
        Gs = axisym.grad(out.components[0]) * Fai
        st = {"sigma": Gs + Gs.T - I * out.components[1], "Fai": Fai, "Ja": Ja}
        forces.append(-2 * math.pi * _mom(model, st, ez))
    c = 6 * math.pi * model.alpha
    D = forces[0] / c
    K = -forces[1] / c
    return K, D


def nominal_traction(model: AleModel):
    """The fluid traction per reference area on the particle (``P N``), as the trace of a
    particle-space function: the L2 projection of the consistent traction residual."""
    vu = model.spaces[2]
    st = model.state()
    d = vu.TestFunction()
    r = axisym.rho()
    res = ngs.LinearForm(vu)
    res += st["sigma"].inner(axisym.grad(d) * st["Fai"]) * st["Ja"] * r * ngs.dx("fluid")
    res.Assemble()
    u = vu.TrialFunction()
    mass = ngs.BilinearForm(vu)
    mass += ngs.InnerProduct(u, d) * r * ngs.ds("gamma")
    mass.Assemble()
    free = vu.GetDofs(model.mesh.Boundaries("gamma"))
    t = ngs.GridFunction(vu)
    t.vec.data = mass.mat.Inverse(free, inverse="umfpack") * res.vec
    t.vec.data *= -1.0
    return t


def surface(model: AleModel, theta: np.ndarray) -> Surface:
    """The deformed surface, displacement and fluid traction at reference angles ``theta``.

    The traction per current area follows from the nominal one by Nanson's formula (2.80),
    ``da = J |F^-T N| dA`` with the particle's F (hoop included), evaluated just inside it."""
    a, eps = model.alpha, model.eps.Get()
    c, s = np.cos(theta), np.sin(theta)
    pts = model.mesh(a * c, a * s, ngs.BND)
    u = model.gfu.components[2]
    disp = eps * u(pts)
    tn = nominal_traction(model)(pts)
    F = solid.deformation_gradient(axisym.grad(u), model.eps)
    J, FiT = F.det(), F.inv().T
    N = ngs.CF((ngs.x, ngs.y)) / ngs.Norm(ngs.CF((ngs.x, ngs.y)))
    ratio = J * ngs.Norm(FiT.m * N)
    in_particle = model.mesh.MaterialCF({"solid": 1.0}, default=0.0)
    area = np.full(theta.shape, np.nan)
    t_in = np.clip(theta, 1e-6, np.pi - 1e-6)     # off the axis, where u_rho/rho is 0/0
    for depth in (1e-7, 1e-6, 1e-5, 1e-4, 1e-3):  # just inside the curved element's boundary
        miss = ~np.isfinite(area)
        if not miss.any():
            break
        r = a * (1 - depth)
        pts_in = model.mesh(r * np.cos(t_in[miss]), r * np.sin(t_in[miss]))
        vals = ratio(pts_in)[:, 0]
        vals[in_particle(pts_in)[:, 0] < 0.5] = np.nan          # landed in the fluid: deeper
        area[miss] = vals
    return Surface(theta=np.asarray(theta, float), z=a * c + disp[:, 0], rho=a * s + disp[:, 1],
                   u_z=disp[:, 0], u_rho=disp[:, 1], t_z=tn[:, 0] / area, t_rho=tn[:, 1] / area)


def bulk(model: AleModel, shift: float):
    """Callables ``pressure(z, rho)`` and ``stress(z, rho)`` at reference points in the particle."""
    gf = model.gfu.components
    H = axisym.grad(gf[2])
    sig = solid.cauchy(H, gf[3], model.eps)
    comps = ngs.CF((sig.m[0, 0], sig.m[0, 1], sig.m[1, 1], sig.h))
    mesh = model.mesh

    def pressure(z, rho):
        return at_points(mesh, gf[3], z, rho)[..., 0] + shift

    def stress(z, rho):
        vals = at_points(mesh, comps, z, rho) - shift * np.array([1.0, 0.0, 1.0, 1.0])
        return {k: vals[..., i] for i, k in enumerate(("zz", "zrho", "rhorho", "phiphi"))}

    return pressure, stress


def at_points(mesh, cf, z, rho) -> np.ndarray:
    """Values of ``cf`` at reference points ``(z, rho)`` (broadcast together), shape ``(..., cf.dim)``."""
    z, rho = np.broadcast_arrays(np.asarray(z, float), np.asarray(rho, float))
    vals = np.asarray(cf(mesh(z.ravel(), rho.ravel())))
    return vals.reshape(z.shape + (cf.dim,))


def strain_extremes(model: AleModel) -> tuple[float, float]:
    """``(smallest principal stretch, largest |J - 1|)`` over the particle's quadrature points.

    The first says how far the particle is squeezed locally (a neo-Hookean surface creases
    near 0.65 and is linearly unstable below 0.544); the second how well the weakly imposed
    incompressibility (2.23) holds pointwise -- both deteriorate first at the equator, where
    the gap's shear is largest."""
    return solid.stretch_extremes(model.mesh, model.gfu.components[2], model.eps, model.res.order,
                                  model.mesh.Materials("solid"))


def volume_change(model: AleModel) -> float:
    """Relative change of the particle volume, ``int (J - 1) dX / int dX`` (2.23)."""
    H = axisym.grad(model.gfu.components[2])
    J = solid.deformation_gradient(H, model.eps).det()
    r = axisym.rho()
    num = ngs.Integrate((J - 1) * r, model.mesh, definedon=model.mesh.Materials("solid"))
    return float(num / (2 * model.alpha**3 / 3))
