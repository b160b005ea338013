"""The coated cell's discrete problem: the seed's Chapter 4 ALE model (4.77)-(4.117) in NGSolve.

Unknowns on the reference configuration (:func:`fsi.mesh.tube_mesh` with ``core = alpha0``:
fluid, coating; the cell is not meshed), units and scaled displacements of :mod:`fsi.solid`,
lab frame (walls at rest, the skeleton translating at ``V e_z``):

- ``v``, ``p`` -- fluid velocity and pressure (orders k, k - 1), Poiseuille on the ends, no
  slip on the wall;
- ``u``, ``pi``, ``p_p`` -- skeleton displacement, its mixed pressure and the Darcy pressure
  (orders k, k - 1, k; :mod:`fsi.poroelastic`);
- ``a`` -- the fluid mesh displacement (the shared form :func:`fsi.ale_model.mesh_motion`);
- numbers: V, and the cell pressure p_c when ``alpha0 > 0``;
- ``tau`` -- the tangential traction on the outer surface (order k - 1, see below).

**Interfaces.**  On the outer surface the three conditions (4.23)-(4.25) give the fluid
traction in terms of the coating's unknowns, ``sigma_f n = -p_p n + tau t``, with the
Beavers-Joseph tangential traction ``tau = gamma~ s`` and the slip ``s = (v - V e_z - q) . t``
(the sign fixed by Basset's slip sphere: (4.25)'s minus sign is a misprint, (4.43) is right); it
enters the fluid momentum as a natural boundary term and the skeleton's as the load, so the total
stress balance (4.87) holds by construction.  ``tau`` is an unknown on the surface (order
k - 1), tied to the slip by ``s - tau / gamma~ = 0`` (``gamma~ s - tau = 0`` when gamma~ <= 1):
the seed's B.2.1 found its solver failing for large gamma at finite eps, where (4.89) multiplies
a small, geometry-dependent slip by a large gamma~ (a penalty on a curved constraint, whose
Newton basin shrinks like 1/gamma~: measured here, gamma = 1e4 fails at eps = 0.03 in that
form); written this way the coefficients stay O(1) and gamma = inf (no slip) is the same
equation with ``1/gamma~ = 0``.  The normal flux (4.86) ``q . n = (v - V e_z) . n`` closes the
Darcy problem as its natural boundary term (it pairs with the ``-p_p n . w`` of the fluid).  On
the cell surface (4.90) is natural and (4.91) is the load ``p_c n0``.  All surface terms are
written from the *tangential* derivative of the traces only (``F T = T + eps dU/dS``,
``n da = (F T)^perp rho_c dS`` -- Nanson's formula (4.78) for a curve), so nothing depends on
which side of an interface a volume gradient is taken from; the tangential Darcy flux is
``-kappa0 dp_p/dS / |F T|`` and the slip is only the tangential part of the velocity jump (the
print's (4.89) multiplies the whole jump, equal only where (4.86) holds exactly).

**Cell.**  The cell's incompressibility (4.85) is one number: its volume, written on its
boundary as ``(1/3) int x . n da`` and divided by eps exactly (regular at eps = 0, where it is
(4.52)), is held at ``4 pi alpha0^3 / 3`` by ``p_c``.  No mesh inside the cell, so none of
(4.93), (4.96), (4.112), (4.116) is needed.

**Mesh motion.**  As route A (:mod:`fsi.ale_model`): the fluid mesh moves by ``u + a`` with
``a = 0`` on the coating, the coating's displacement functions reaching one element into the
fluid; only the outer surface moves the fluid mesh.  The rigid translation of ``u`` is fixed
by zero mean axial displacement (4.113), the row of V, and the skeleton's translation row is
then the force balance (4.28), (4.114).  One fluid pressure value is pinned (the constant shift
of p, p_p, p_c is the only null space); pressures are reported in the seed's gauge
``p_f(10, 0) = 0`` (:mod:`fsi.coated_post`).
"""

from __future__ import annotations

import math

import numpy as np

from harmonic.exceptions import ParameterError

from . import axisym, poroelastic
from .ale_model import OUTER, NewtonModel, continuity, flow, layer_elements, mesh_motion, momentum, pinned_free_dofs
from .continuation import StepFailure
from .mesh import Resolution, tube_mesh
from .ngs import require

ngs = require()


def _perp(v, T, N):
    """``v`` turned by the right angle that takes the mesh tangent ``T`` to the outward normal
    (``N . X > 0``: away from the particle's centre), for any orientation of the mesh's own."""
    X = ngs.CF((ngs.x, ngs.y))
    outward = ngs.IfPos(N * X, 1.0, -1.0)
    turn = ngs.IfPos(N[0] * T[1] - N[1] * T[0], 1.0, -1.0)    # N = turn (T_rho, -T_z)
    return ngs.CF((v[1], -v[0])) * (outward * turn)


def surface_geometry(u, eps):
    """Current geometry of a boundary moved by ``eps u`` (``u`` a trace), per reference length:
    ``dict(FT, stretch, nds, rc, g, T, N)`` -- the stretched tangent ``F T`` and its length,
    ``n ds = (F T)^perp``,
    the current radius ``rho + eps u_rho``, the tangential derivative ``g = dU/dS``, and the
    reference tangent and outward normal."""
    T = ngs.specialcf.tangential(2)
    N0 = ngs.specialcf.normal(2)
    g = ngs.grad(u).Trace() * T
    FT = T + g * eps
    return dict(FT=FT, stretch=ngs.sqrt(FT * FT), nds=_perp(FT, T, N0), rc=axisym.rho() + eps * u[1], g=g, T=T,
                N=_perp(T, T, N0))


class CoatedModel(NewtonModel):
    """The ALE problem for one coated cell at one resolution.

    Parameters
    ----------
    alpha, alpha0 : float
        Coating (outer) and cell radius, tube radius 1 (``alpha0 = 0``: a poroelastic particle).
    darcy : float
        Darcy number ``kappa0 / rho0^2 > 0``.
    slip : float
        Beavers-Joseph slip ``gamma`` in ``[0, inf]`` (inf: no slip); effective slip
        ``gamma / sqrt(darcy)``.
    poisson : float
        Poisson's ratio of the skeleton in ``[0, 1/2]``.
    res : Resolution
        Mesh and order.
    mesh : optional
        Reuse a mesh (curved to ``res.order`` here).
    mesh_poisson : float
        Poisson ratio of the mesh-motion elasticity (the seed's nu_a = 0.1).
    beavers_joseph : {"mixed", "penalty"}
        "mixed" (default): the tangential traction is an unknown (see the module docstring);
        "penalty": the seed's (4.89), ``gamma~ s`` substituted into the traction (kept to show
        Appendix B.2.1's failure at large gamma; no slip = inf).
    """

    def __init__(self, alpha: float, alpha0: float, darcy: float, slip: float, poisson: float, res: Resolution,
                 *, mesh=None, mesh_poisson: float = 0.1, beavers_joseph: str = "mixed"):
        if beavers_joseph not in ("mixed", "penalty"):
            raise ParameterError(f"beavers_joseph must be 'mixed' or 'penalty', got {beavers_joseph!r}")
        if beavers_joseph == "penalty" and not math.isfinite(slip):
            raise ParameterError("slip = inf (no slip) needs beavers_joseph='mixed'")
        self.alpha, self.alpha0, self.darcy, self.slip, self.poisson = alpha, alpha0, darcy, slip, poisson
        self.res, self.mesh_poisson, self.beavers_joseph = res, mesh_poisson, beavers_joseph
        self.gamma_tilde = slip / math.sqrt(darcy)                 # inf for no slip
        self.cell = alpha0 > 0
        if mesh is None:
            mesh = tube_mesh(alpha, res, core=alpha0)
        else:
            mesh.Curve(res.order)
        self.mesh = mesh
        k = res.order
        vv = ngs.VectorH1(mesh, order=k, definedon="fluid", dirichletx=OUTER, dirichlety=OUTER + "|axis")
        qf = ngs.H1(mesh, order=k - 1, definedon="fluid")
        full_u = ngs.VectorH1(mesh, order=k, dirichlety="axis")
        vu = ngs.Compress(full_u, active_dofs=full_u.GetDofs(mesh.Materials("solid")) & full_u.FreeDofs())
        qpi = ngs.H1(mesh, order=k - 1, definedon="solid")
        qp = ngs.H1(mesh, order=k, definedon="solid")
        full_a = ngs.VectorH1(mesh, order=k, definedon="fluid", dirichletx=OUTER + "|gamma",
                              dirichlety=OUTER + "|gamma|axis")
        va = ngs.Compress(full_a, active_dofs=full_a.FreeDofs())
        tau = ngs.H1(mesh, order=k - 1, definedon=mesh.Boundaries("gamma"))
        spaces = [vv, qf, vu, qpi, qp, va, ngs.NumberSpace(mesh), tau]
        self.regions = ("fluid", "fluid", "solid", "solid", "solid", "fluid", None, "gamma")
        self.mesh_components = (2, 5)
        if self.cell:
            spaces.append(ngs.NumberSpace(mesh))
            self.regions += (None,)
        self.spaces = tuple(spaces)
        self.fes = fes = ngs.FESpace(spaces)
        self.eps = ngs.Parameter(0.0)
        self.gfu = ngs.GridFunction(fes)
        self.gfu.components[0].Set(ngs.CF((1 - ngs.y * ngs.y, 0.0)), definedon=mesh.Boundaries("inlet|outlet"))
        self.a = ngs.BilinearForm(fes, condense=True)
        self._assemble_forms(*fes.TnT())
        self.free = pinned_free_dofs(fes, self.spaces, res.half_length)
        self.history: list[tuple[float, object]] = []

    # ------------------------------------------------------------------ forms
    def _assemble_forms(self, trial, test) -> None:
        v, p, u, pi, pp, a, V, tau = trial[:8]
        w, q, d, qpi, s, da, mV, mtau = test[:8]
        eps, r = self.eps, axisym.rho()
        layer, far = layer_elements(self.mesh, self.spaces[2])
        for elements, uu in ((layer, u), (far, None)):
            dx = ngs.dx(definedonelements=elements)
            ga = axisym.grad(a) if uu is None else axisym.grad(a) + axisym.grad(uu)
            fl = flow(axisym.grad(v), p, ga, eps)
            self.a += momentum(fl, axisym.grad(w)) * dx                       # (4.79)
            self.a += continuity(fl, q) * dx                                  # (4.80)
            self.a += mesh_motion(ga, axisym.grad(da), self.mesh_poisson) * dx  # (4.94)-(4.95)
        # skeleton and Darcy flow (4.82)-(4.84); zero mean axial displacement (4.113)
        self.a += (poroelastic.residual(u, pi, pp, d, qpi, s, eps, self.poisson, self.darcy)
                   + mV * u[0] * r) * ngs.dx("solid")
        # outer surface: traction sigma_f n da, the Darcy inflow and Beavers-Joseph (4.86)-(4.89)
        geo = surface_geometry(u, eps)
        g = self.gamma_tilde
        slip, stretch = self.slip_velocity(geo, v, pp, V) * geo["stretch"], geo["stretch"]   # s |F T|
        if self.beavers_joseph == "mixed":
            bj = slip - tau * stretch * (1.0 / g) if g > 1.0 else slip * g - tau * stretch
        else:                     # tau = gamma~ s substituted (shear()); tau itself then left at zero
            bj = tau * stretch
        load = self.traction(geo, pp, self.shear(geo, v, pp, V, tau))
        self.a += (load * (w - d) + (v - V * ngs.CF((1.0, 0.0))) * geo["nds"] * s + bj * mtau) \
            * geo["rc"] * ngs.ds("gamma")
        if self.cell:
            pc, mc = trial[8], test[8]
            X = ngs.CF((ngs.x, ngs.y))
            # (x . n da - X . N dA) / (3 eps), expanded exactly (x = X + eps u, n ds = N + eps g^perp)
            vol = (u * geo["nds"] * geo["rc"] + X * _perp(geo["g"], geo["T"], ngs.specialcf.normal(2)) * geo["rc"]
                   + X * geo["N"] * u[1]) * (1.0 / 3.0)
            self.a += (-pc * geo["nds"] * d * geo["rc"] + mc * vol) * ngs.ds("cell")   # (4.91), (4.85)

    def slip_velocity(self, geo: dict, v, pp, V):
        """Tangential slip ``s = (v - V e_z - q) . t`` on the outer surface (4.25), with the Darcy
        flux's tangential part ``q . t = -kappa0 dp_p/dS / |F T|``."""
        dpdS = ngs.grad(pp).Trace() * geo["T"]
        return ((v - V * ngs.CF((1.0, 0.0))) * geo["FT"] + self.darcy * dpdS) / geo["stretch"]

    def shear(self, geo: dict, v, pp, V, tau):
        """The tangential traction ``sigma_f n . t``: the unknown ``tau`` (mixed form) or
        ``gamma~ s`` (penalty form)."""
        return tau if self.beavers_joseph == "mixed" else self.slip_velocity(geo, v, pp, V) * self.gamma_tilde

    def traction(self, geo: dict, pp, tau):
        """Fluid traction on the coating per reference length, ``sigma_f n |F T|`` (4.24)-(4.25):
        ``-p_p n + tau t`` (``t |F T| = F T``)."""
        return -pp * geo["nds"] + geo["FT"] * tau

    # ------------------------------------------------------------------ state
    @property
    def V(self) -> float:
        return float(self.gfu.components[6].vec[0])

    @property
    def cell_pressure_raw(self) -> float:
        """p_c in the computational gauge (one pinned pressure value)."""
        return float(self.gfu.components[8].vec[0]) if self.cell else math.nan

    def strain(self) -> tuple[object, object]:
        """``(H, J)`` of the skeleton as coefficient functions."""
        H = axisym.grad(self.gfu.components[2])
        return H, (axisym.identity() + H * self.eps).det()

    def _check_geometry(self, eps: float, errs: list[float]) -> None:
        """Mesh inversion (J_a <= 0 in the fluid), a coating crushed (J <= 0: pressed against the
        cell or folded) and contact with the wall."""
        k, mesh, gf = self.res.order, self.mesh, self.gfu.components
        rule = ngs.IntegrationRule(ngs.TRIG, 2 * k)
        pts = mesh.MapToAllElements(rule, mesh.Materials("fluid"))
        layer = axisym.grad(gf[5]) + axisym.grad(gf[2])
        ja = (axisym.identity() + layer * self.eps).det()(pts)
        if not np.all(np.isfinite(ja)) or ja.min() <= 0:
            raise StepFailure("inversion", f"fluid mesh inverted (min J_a = {np.nanmin(ja):.3g})", len(errs), errs)
        J = self.strain()[1](mesh.MapToAllElements(rule, mesh.Materials("solid")))
        if not np.all(np.isfinite(J)) or J.min() <= 0:
            raise StepFailure("inversion", f"the coating is crushed (min J = {np.nanmin(J):.3g})", len(errs), errs)
        pts = mesh.MapToAllElements(ngs.IntegrationRule(ngs.SEGM, 2 * k), mesh.Boundaries("gamma"))
        rho = ngs.y(pts)[:, 0] + eps * gf[2](pts)[:, 1]
        if rho.max() >= 1.0:
            raise StepFailure("contact", f"the coating reaches the wall (max rho = {rho.max():.4f})", len(errs), errs)
