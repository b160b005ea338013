"""Route A's discrete problem: the seed's monolithic ALE model (2.78)-(2.101) in NGSolve.

Unknowns on the reference configuration (:mod:`fsi.mesh`), all in the units of
:mod:`fsi.solid` (scaled displacements: a point moves by ``eps`` times the field):

- ``v``, ``p`` -- fluid velocity and pressure (Taylor-Hood, orders k and k - 1);
- ``u``, ``p_s`` -- particle displacement and pressure (orders k and k - 1);
- ``a`` -- the mesh displacement of the fluid (linear elasticity, (2.85)-(2.86));
- one number: the particle velocity V (force f given) or the force f (V given).

Coupling without the seed's Lagrange multipliers.  The fluid velocity is ``v + V E``
with ``v = 0`` on the particle and ``E`` a fixed field equal to ``e_z`` there (lab frame) or
``-e_z`` on the tube (particle frame, where the walls slide at ``-V``).  The particle's
displacement space ``u`` is kept only on the particle's own degrees of freedom (NGSolve's
``Compress``); its basis functions on the interface still reach one element into the fluid,
so testing the fluid momentum with them yields the fluid traction on the particle exactly
in the discrete sense (the variationally consistent traction, which is what the seed's
multiplier ``L_f`` of (2.92), (2.94) computes).  Continuity of displacement (2.98) holds
because the fluid mesh moves by ``u + a`` with ``a = 0`` on the interface; the mesh equation
is tested only with ``a``'s test functions, so it never loads the particle.  The axial
translation of ``u`` is fixed by zero mean axial displacement (2.100), the row of the number
unknown, and the particle's translation row is then the force balance (2.101)
``F_z + f vol = 0``.  One fluid pressure value is pinned; pressures are reported in the gauge
where the end sections' mean pressures are ``p_Pois(z) -/+ dP+/2`` (antisymmetric disturbance).

Checked against the seed's printed forms: (2.92) is right with P in place of sigma_s and the
physical displacement (fsi.solid); in (2.94) the hoop denominators are the *current* radius
``rho + eps a_rho`` of the mesh (the print has the velocity V_rho there); (2.96) omits the
hoop part ``lambda_a (div a) d_rho`` of the mesh stress; (2.95) is ``J tr(grad v F^-1)``
by the Piola identity.  Here every hoop term comes from :mod:`fsi.axisym`.

Limits (measured, see fsi.studies).  The first place to lose accuracy as eps grows is the
particle's surface at its equator, where the gap's shear is largest: the local strain there
is ~ eps delta^-5/2 (2.34), the smallest principal stretch falls towards the crease onset of a
neo-Hookean surface (~0.65), the weakly imposed incompressibility deviates pointwise by
per cent, and element-scale waves appear in the surface and its traction (1e-5 of the tube
radius at alpha = 0.6, eps = 0.2, while V is still good to 1e-9).  Newton then stops
converging: at alpha = 0.2, 0.4, 0.6, 0.8 near eps = 1.2, 0.53, 0.36, 0.15.
"""

from __future__ import annotations

import contextlib
import io
import math
import time

import numpy as np

from . import axisym, solid
from .continuation import Ramp, Step, StepFailure, ramp
from .mesh import Resolution, tube_mesh
from .ngs import require

ngs = require()

FRAMES = ("lab", "particle")
OUTER = "inlet|outlet|wall"


class _Abort(Exception):
    """Raised inside the Newton callback to stop a diverging iteration."""


# ---------------------------------------------------------------------- shared ALE forms
# (used by AleModel and by the coated cell's model, fsi.coated_model)

def flow(grad_v, p, ga, eps) -> dict:
    """ALE kinematics and stress of the fluid: the mesh map ``Fa = I + eps ga`` (2.79), the
    current velocity gradient ``grad_v Fa^-1`` and the Cauchy stress (2.20), (4.81).

    ``grad_v`` is the reference gradient of the velocity (an :class:`~fsi.axisym.Tensor`),
    ``ga`` that of the mesh displacement."""
    I = axisym.identity()
    Fa = I + ga * eps
    Fai = Fa.inv()
    Gv = grad_v * Fai
    sigma = Gv + Gv.T - I * p
    return dict(ga=ga, Fa=Fa, Fai=Fai, Ja=Fa.det(), Gv=Gv, sigma=sigma)


def momentum(fl: dict, grad_w):
    """Fluid momentum (2.82), (4.79) tested with a function of reference gradient ``grad_w``."""
    return fl["sigma"].inner(grad_w * fl["Fai"]) * fl["Ja"] * axisym.rho()


def continuity(fl: dict, q):
    """Fluid continuity (2.83), (4.80): ``-q J tr(grad v F^-1)`` (the Piola identity)."""
    return -q * fl["Gv"].trace() * fl["Ja"] * axisym.rho()


def mesh_motion(ga, grad_da, nu: float):
    """Linear elasticity of the mesh displacement (2.85)-(2.86), (4.94)-(4.95), Young's
    modulus 1, Poisson ratio ``nu``, hoop parts included (axisym)."""
    lame = nu / ((1 + nu) * (1 - 2 * nu))
    e = ga.sym()
    sa = e * (1 / (1 + nu)) + axisym.identity() * (lame * e.trace())
    return sa.inner(grad_da) * axisym.rho()


def layer_elements(mesh, vu):
    """``(layer, far)``: fluid elements touching the solid displacement space ``vu`` (where its
    interface functions live) and the rest of the fluid."""
    layer = ngs.BitArray(mesh.ne)
    layer.Clear()
    far = ngs.BitArray(mesh.ne)
    far.Clear()
    for el in mesh.Elements(ngs.VOL):
        if el.mat == "fluid":
            if any(dof >= 0 for dof in vu.GetDofNrs(el)):
                layer[el.nr] = True
            else:
                far[el.nr] = True
    return layer, far


def pinned_free_dofs(fes, spaces, half_length: float):
    """Free dofs of a condensed system whose first two spaces are the fluid velocity and
    pressure, with the pressure pinned at the outlet's axis corner."""
    free = fes.FreeDofs(True)
    mesh = fes.mesh
    vtx = min(mesh.vertices, key=lambda t: (t.point[0] - half_length) ** 2 + t.point[1] ** 2)
    offset = spaces[0].ndof
    for dof in spaces[1].GetDofNrs(vtx):
        free[offset + dof] = False
    return free


def solve_linearized(a, free, rhs):
    """``J^-1 rhs`` with ``a``'s current linearization, static condensation as in NGSolve's Newton."""
    inv = a.mat.Inverse(free, inverse="umfpack")
    r = rhs.CreateVector()
    r.data = rhs
    w = rhs.CreateVector()
    r.data += a.harmonic_extension_trans * r
    w.data = inv * r
    w.data += a.harmonic_extension * w
    w.data += a.inner_solve * r
    return w


class NewtonModel:
    """Newton in eps on one monolithic NGSolve residual, shared by the fsi finite-element models.

    A subclass sets ``a`` (the condensed nonlinear BilinearForm), ``gfu``, ``free``, ``eps``
    (an ngsolve.Parameter), ``regions`` (per component of ``gfu``: the material or boundary
    it lives on, or None for a number), ``mesh_components`` (the indices of the solid and the
    fluid mesh displacement) and ``history``, and defines ``_check_geometry(eps, errs)``
    (raising StepFailure "inversion" or "contact").
    """

    regions: tuple = ()
    mesh_components: tuple[int, int] = (2, 4)     # (solid displacement u, fluid mesh displacement a)

    # ------------------------------------------------------------------ solving
    def _linear_solve(self, rhs):
        return solve_linearized(self.a, self.free, rhs)

    def solve_linear(self) -> None:
        """The eps = 0 problem (linear: the leading-order one on the undeformed shape) and the
        tangent ``d state / d eps`` there, for the first predictor."""
        self.eps.Set(0.0)
        vec = self.gfu.vec
        self.a.AssembleLinearization(vec)
        r = vec.CreateVector()
        self.a.Apply(vec, r)
        vec.data -= self._linear_solve(r)
        # tangent: J t = -dR/deps, central difference in eps
        delta = 1e-4
        rp, rm = vec.CreateVector(), vec.CreateVector()
        self.eps.Set(delta)
        self.a.Apply(vec, rp)
        self.eps.Set(-delta)
        self.a.Apply(vec, rm)
        self.eps.Set(0.0)
        rp.data -= rm
        rp.data *= -0.5 / delta
        self.a.AssembleLinearization(vec)
        self.tangent = self._linear_solve(rp)
        self.history = [(0.0, vec.CreateVector())]
        self.history[0][1].data = vec

    def predict(self, eps: float) -> None:
        """Initial guess at ``eps`` from the converged history (tangent, secant or quadratic)."""
        vec = self.gfu.vec
        pts = self.history[-3:]
        e0, x0 = pts[-1]
        if len(self.history) == 1:
            vec.data = x0
            if getattr(self, "tangent", None) is not None:
                vec.data += (eps - e0) * self.tangent
            return
        # Lagrange extrapolation through the last two or three converged points
        es = [e for e, _ in pts]
        vec[:] = 0.0
        for i, (ei, xi) in enumerate(pts):
            li = 1.0
            for j, ej in enumerate(es):
                if j != i:
                    li *= (eps - ej) / (ei - ej)
            vec.data += li * xi

    def newton(self, eps: float, maxit: int = 12, tol: float = 1e-11) -> tuple[int, list[float]]:
        """Newton (ngsolve.solvers.Newton) at ``eps`` from the current state.

        Raises StepFailure("newton" | "nonfinite" | "inversion" | "contact").
        """
        from ngsolve.solvers import Newton

        self.eps.Set(eps)
        errs: list[float] = []

        def watch(it, err):
            errs.append(float(err))
            if not math.isfinite(err):
                raise _Abort("nonfinite")
            if len(errs) > 2 and err > 1e3 * min(errs[:-1]) and err > 1e-6:
                raise _Abort("newton")

        try:
            with contextlib.redirect_stdout(io.StringIO()):
                status, its = Newton(self.a, self.gfu, freedofs=self.free, inverse="umfpack", maxit=maxit,
                                     maxerr=tol, printing=False, callback=watch)
        except _Abort as stop:
            raise StepFailure(str(stop), f"Newton residual {errs[-1]:.3g}", len(errs), errs) from None
        if status != 0:
            raise StepFailure("newton", f"no convergence in {maxit} iterations (residual {errs[-1]:.3g})",
                              len(errs), errs)
        if not np.all(np.isfinite(self.gfu.vec.FV().NumPy())):
            raise StepFailure("nonfinite", "non-finite state", len(errs), errs)
        self._check_geometry(eps, errs)
        return its, errs

    def attempt(self, eps: float):
        """One continuation step (for fsi.continuation.ramp): predict, Newton, keep or restore."""
        backup = self.gfu.vec.CreateVector()
        backup.data = self.history[-1][1]
        self.predict(eps)
        try:
            its, errs = self.newton(eps)
        except StepFailure:
            self.gfu.vec.data = backup
            self.eps.Set(self.history[-1][0])
            raise
        keep = self.gfu.vec.CreateVector()
        keep.data = self.gfu.vec
        self.history.append((eps, keep))
        return self, its, errs

    def continue_to(self, eps: float, control: Ramp | None = None, finish=None) -> list[Step]:
        """The linear eps = 0 problem, then ramp-and-retry to ``eps`` (:func:`fsi.continuation.ramp`;
        ``finish`` makes the result carried by its ContinuationError).  Returns the steps."""
        t = time.perf_counter()
        self.solve_linear()
        first = Step(0.0, True, 1, [], time.perf_counter() - t)
        _, steps = ramp(self.attempt, eps, start=0.0, start_state=self, control=control or Ramp(), finish=finish)
        return [first, *steps]

    def continue_from(self, other: NewtonModel, eps: float, control: Ramp | None = None,
                      finish=None) -> list[Step]:
        """Warm start: ``other``'s converged state and its last continuation points (same mesh
        and order; ``other`` is left untouched), then ramp-and-retry from its eps to ``eps`` --
        a sweep in eps continues its previous point instead of starting again from eps = 0."""
        self.gfu.vec.data = other.gfu.vec
        self.history = []
        for e, v in other.history[-3:] or [(other.eps.Get(), other.gfu.vec)]:   # (a model started by Newton)
            keep = v.CreateVector()
            keep.data = v
            self.history.append((e, keep))
        self.tangent = getattr(other, "tangent", None)
        start = self.history[-1][0]
        self.eps.Set(start)
        _, steps = ramp(self.attempt, eps, start=start, start_state=self, control=control or Ramp(), finish=finish)
        return steps

    def start_from(self, lower: NewtonModel, eps: float, restart) -> list[Step]:
        """Solve at ``eps`` from a lower-order model on the same mesh: its state interpolated
        (:meth:`load`), then Newton; ``restart(self)`` (a continuation from eps = 0, returning
        its steps) when that fails.  Returns the steps taken."""
        self.load(lower)
        t = time.perf_counter()
        try:
            its, errs = self.newton(eps)
        except StepFailure:
            return restart(self)
        return [Step(eps, True, its, errs, time.perf_counter() - t)]

    def load(self, other: NewtonModel) -> None:
        """Interpolate another model's state (same mesh, lower order) as the initial guess.

        The fluid mesh moves by ``u + a`` and ``u`` reaches into the first fluid layer with a
        shape that depends on the order, so ``a`` (component ``mesh_components[1]``) is set to
        keep the *total* mesh displacement, not copied."""
        mesh = self.mesh
        for mine, theirs, region in zip(self.gfu.components, other.gfu.components, self.regions):
            if region is None:
                mine.vec[0] = theirs.vec[0]
            else:
                # (the Dirichlet data, Poiseuille and zero, are polynomials both orders hold)
                where = mesh.Materials(region) if region in mesh.GetMaterials() else mesh.Boundaries(region)
                mine.Set(theirs, definedon=where)
        iu, ia = self.mesh_components
        mine, theirs = self.gfu.components, other.gfu.components
        mine[ia].Set(theirs[iu] + theirs[ia] - mine[iu], definedon=mesh.Materials("fluid"))
        self.eps.Set(other.eps.Get())


class AleModel(NewtonModel):
    """The ALE problem for one particle at one resolution.

    Parameters
    ----------
    alpha : float
        Undeformed particle radius (tube radius 1).
    res : Resolution
        Mesh and order.
    force : float
        Body force per unit volume f (ignored when ``velocity`` is given: then f is solved for).
    velocity : float, optional
        Prescribe the particle velocity V (lab frame) instead of the force.
    poiseuille : bool
        Drive with Poiseuille flow ``(1 - rho^2) e_z`` (lab frame); False: quiescent fluid.
    frame : {"lab", "particle"}
        Frame of the boundary conditions (the discrete solutions differ by ``V e_z`` exactly).
    mesh : optional
        Reuse a mesh (curved to ``res.order`` here).
    mesh_poisson : float
        Poisson ratio of the mesh-motion elasticity (the seed: 0.1).
    """

    regions = ("fluid", "fluid", "solid", "solid", "fluid", None)

    def __init__(self, alpha: float, res: Resolution, *, force: float = 0.0, velocity: float | None = None,
                 poiseuille: bool = True, frame: str = "lab", mesh=None, mesh_poisson: float = 0.1):
        self.alpha, self.res, self.frame, self.mesh_poisson = alpha, res, frame, mesh_poisson
        self.force_given, self.velocity_given, self.poiseuille = force, velocity, poiseuille
        if mesh is None:
            mesh = tube_mesh(alpha, res)
        else:
            mesh.Curve(res.order)
        self.mesh = mesh
        k = res.order
        vv = ngs.VectorH1(mesh, order=k, definedon="fluid", dirichletx=OUTER + "|gamma",
                          dirichlety=OUTER + "|gamma|axis")
        qf = ngs.H1(mesh, order=k - 1, definedon="fluid")
        full_u = ngs.VectorH1(mesh, order=k, dirichlety="axis")
        # the particle's own dofs, minus the (zero) Dirichlet ones: Compress drops those too
        vu = ngs.Compress(full_u, active_dofs=full_u.GetDofs(mesh.Materials("solid")) & full_u.FreeDofs())
        qs = ngs.H1(mesh, order=k - 1, definedon="solid")
        full_a = ngs.VectorH1(mesh, order=k, definedon="fluid", dirichletx=OUTER + "|gamma",
                              dirichlety=OUTER + "|gamma|axis")
        va = ngs.Compress(full_a, active_dofs=full_a.FreeDofs())
        self.spaces = (vv, qf, vu, qs, va, ngs.NumberSpace(mesh))
        self.fes = fes = ngs.FESpace(list(self.spaces))
        self.eps = ngs.Parameter(0.0)
        self.gfu = ngs.GridFunction(fes)

        # E: the unit rigid motion of the particle in the chosen frame; Poiseuille data on the ends
        self.E = ngs.GridFunction(vv)
        if frame == "lab":
            self.E.Set(ngs.CF((1.0, 0.0)), definedon=mesh.Boundaries("gamma"))
        else:
            self.E.Set(ngs.CF((-1.0, 0.0)), definedon=mesh.Boundaries(OUTER))
        if poiseuille:
            self.gfu.components[0].Set(ngs.CF((1 - ngs.y * ngs.y, 0.0)), definedon=mesh.Boundaries("inlet|outlet"))

        trial, test = fes.TnT()
        self.a = ngs.BilinearForm(fes, condense=True)
        self._assemble_forms(trial, test, mesh_poisson)
        self.free = self._free_dofs()
        self.history: list[tuple[float, object]] = []   # converged (eps, state vector)

    # ------------------------------------------------------------------ forms
    def _numbers(self, lam):
        """(V, f) as coefficient functions, one of them the number unknown ``lam``."""
        if self.velocity_given is None:
            return lam, self.force_given
        return self.velocity_given, lam

    def fields(self, v, p, u, ps, a, lam):
        """Kinematics and stresses of a state (trial functions or GridFunction components).

        ``u = None`` away from the particle, where its displacement functions vanish."""
        V, f = self._numbers(lam)
        ga = axisym.grad(a) if u is None else axisym.grad(u) + axisym.grad(a)
        return dict(V=V, f=f, **flow(axisym.grad(v) + axisym.grad(self.E) * V, p, ga, self.eps))

    def _assemble_forms(self, trial, test, nu):
        """Residual of the whole problem, split into integrators with few unknowns each
        (NGSolve linearises each integrator by automatic differentiation: smaller is faster)."""
        v, p, u, ps, a, lam = trial
        w, q, d, qs, da, mu = test
        r = axisym.rho()
        layer, far = layer_elements(self.mesh, self.spaces[2])
        for elements, uu, dd in ((layer, u, d), (far, None, None)):
            dx = ngs.dx(definedonelements=elements)
            fl = self.fields(v, p, uu, ps, a, lam)
            # fluid momentum (2.82) tested with w and, next to the particle, with its interface
            # functions d (the consistent traction of the coupling (2.81)); continuity (2.83)
            gw = axisym.grad(w) if dd is None else axisym.grad(w) + axisym.grad(dd)
            self.a += momentum(fl, gw) * dx
            self.a += continuity(fl, q) * dx
            # mesh motion: linear elasticity of the mesh displacement, tested with a's functions
            self.a += mesh_motion(fl["ga"], axisym.grad(da), nu) * dx
        # particle (2.92)-(2.93) and zero mean axial displacement (2.100)
        V, f = self._numbers(lam)
        self.a += (solid.residual(u, ps, d, qs, self.eps, f) + mu * u[0] * r) * ngs.dx("solid")

    def _free_dofs(self):
        return pinned_free_dofs(self.fes, self.spaces, self.res.half_length)

    # ------------------------------------------------------------------ state
    @property
    def number(self) -> float:
        """The number unknown: V (force given) or f (velocity given)."""
        return float(self.gfu.components[5].vec[0])

    @property
    def V(self) -> float:
        return self.number if self.velocity_given is None else float(self.velocity_given)

    @property
    def force(self) -> float:
        return float(self.force_given) if self.velocity_given is None else self.number

    def state(self) -> dict:
        """Coefficient functions of the current discrete state."""
        return self.fields(*self.gfu.components)

    def _check_geometry(self, eps: float, errs: list[float]) -> None:
        """Mesh inversion (J_a <= 0 or J <= 0 anywhere) and contact with the wall."""
        st = self.state()
        k = self.res.order
        mips_f = self.mesh.MapToAllElements(ngs.IntegrationRule(ngs.TRIG, 2 * k), self.mesh.Materials("fluid"))
        ja = st["Ja"](mips_f)
        if not np.all(np.isfinite(ja)) or ja.min() <= 0:
            raise StepFailure("inversion", f"fluid mesh inverted (min J_a = {np.nanmin(ja):.3g})", len(errs), errs)
        mips_g = self.mesh.MapToAllElements(ngs.IntegrationRule(ngs.SEGM, 2 * k), self.mesh.Boundaries("gamma"))
        rho = ngs.y(mips_g)[:, 0] + eps * self.gfu.components[2](mips_g)[:, 1]
        if rho.max() >= 1.0:
            raise StepFailure("contact", f"the particle reaches the wall (max rho = {rho.max():.4f})", len(errs), errs)

    def set_shape(self, u, eps: float = 1.0) -> None:
        """Hold the particle in the shape ``X + eps u`` (``u`` a coefficient function on the
        particle) and move the fluid mesh with it (the mesh equation alone; linear).  With
        :func:`fsi.ale_post.frozen_factors` this gives K and D of any prescribed shape."""
        self.eps.Set(eps)
        gu = self.gfu.components[2]
        gu.Set(u, definedon=self.mesh.Materials("solid"))
        va = self.spaces[4]
        a, da = va.TnT()
        form = ngs.BilinearForm(va)
        form += mesh_motion(axisym.grad(gu) + axisym.grad(a), axisym.grad(da), self.mesh_poisson) * ngs.dx("fluid")
        ga = self.gfu.components[4]
        ga.vec[:] = 0.0
        form.AssembleLinearization(ga.vec)
        r = ga.vec.CreateVector()
        form.Apply(ga.vec, r)
        ga.vec.data -= form.mat.Inverse(va.FreeDofs(), inverse="umfpack") * r
