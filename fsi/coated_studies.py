"""The coated cell's results beyond one point (issue 12 item 3): the data behind the seed's
Fig 4.3a/b (V_FEM - V_MoR against eps for several gamma), Fig B.3 (mesh and order convergence of
V, p_c and A_r), Fig 4.7 (shapes beside the MoR's), the large-gamma convergence of Appendix B.2.1,
and sweeps over eps, gamma and kappa0.  Plots: :mod:`fsi.coated_plots`.

    python -m fsi.coated_studies            # the tables (several minutes on two cores)

Every study continues one :class:`~fsi.coated_model.CoatedModel` per curve (the previous
converged state is the next initial guess); the resolution is fixed per study (the accuracy
of a curve is that of its finest point, checked once by one order more).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

import mor
from harmonic.exceptions import ContinuationError

from . import coated_post as post
from .coated import resolution_for
from .coated_model import CoatedModel
from .continuation import Ramp, StepFailure, ramp
from .mesh import Resolution

#: the seed's Fig 4.3 / 4.7 / B.3 cell
SEED_CELL = dict(alpha=0.6, alpha0=0.4, darcy=10**-2.5, poisson=0.25)


def _args(cell: dict, slip: float) -> tuple:
    return cell["alpha"], cell["alpha0"], cell["darcy"], slip, cell["poisson"]


def _mor(cell: dict, slip: float):
    return mor.solve(cell["alpha"], alpha0=cell["alpha0"], darcy=cell["darcy"], slip=slip,
                     poisson=cell["poisson"], tol=1e-10)


def _observe(m: CoatedModel, theta: np.ndarray) -> dict:
    outer, inner = post.surfaces(m, theta)
    jmin, _, stretch = post.skeleton_extremes(m)
    return {"V": m.V, "cell_pressure": post.cell_pressure(m), "dP_extra": post.extra_pressure_drop(m),
            "aspect_ratio": post.aspect_ratio(outer), "outer": outer, "inner": inner, "min_J": jmin,
            "min_stretch": stretch}


@dataclass
class Curve:
    """One parameter curve: the values along ``eps`` (or the swept parameter) and the MoR's.

    Attributes
    ----------
    parameter, values : name and values of the swept parameter (those reached)
    slip : gamma of the curve
    V, cell_pressure, dP_extra, aspect_ratio, min_stretch : along the curve
    mor : the coated MoR's (V, p_c, dP+) at eps = 0 (None for sweeps over gamma or kappa0)
    surfaces : (outer, inner) Surface per value
    stopped : why the curve ended early ("" when it reached its last value)
    seconds : wall time
    """

    parameter: str
    slip: float
    values: list[float] = field(default_factory=list)
    V: list[float] = field(default_factory=list)
    cell_pressure: list[float] = field(default_factory=list)
    dP_extra: list[float] = field(default_factory=list)
    aspect_ratio: list[float] = field(default_factory=list)
    min_stretch: list[float] = field(default_factory=list)
    surfaces: list[tuple] = field(default_factory=list, repr=False)
    mor: tuple[float, float, float] | None = None
    stopped: str = ""
    seconds: float = 0.0

    def add(self, value: float, obs: dict) -> None:
        self.values.append(float(value))
        for key in ("V", "cell_pressure", "dP_extra", "aspect_ratio", "min_stretch"):
            getattr(self, key).append(float(obs[key]))
        self.surfaces.append((obs["outer"], obs["inner"]))

    def departure(self, key: str = "V") -> np.ndarray:
        """``value - MoR value`` along the curve (V, cell_pressure or dP_extra)."""
        ref = dict(zip(("V", "cell_pressure", "dP_extra"), self.mor))[key]
        return np.asarray(getattr(self, key)) - ref

    def slope(self, key: str = "V") -> float:
        """Log-log slope of ``|departure|`` against the parameter (the seed's Fig 4.3b)."""
        x, y = np.asarray(self.values), np.abs(self.departure(key))
        ok = (x > 0) & (y > 0)
        return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0]) if ok.sum() >= 2 else math.nan


def eps_curves(slips=(1e-2, 10**-0.5, 1.0, 10**0.5, 10.0), eps_values=(0.01, 0.02, 0.03, 0.05, 0.07, 0.09),
               cell: dict | None = None, res: Resolution | None = None, samples: int = 65) -> list[Curve]:
    """Fig 4.3a/b (and 4.5b, 4.6b): continue in eps for each gamma; V, p_c, dP+ beside the MoR.

    The seed's Fig 4.3 uses kappa0 = 10^-5/2 and gamma from 10^-2 to 10^1/2 (its FEM lost
    convergence for larger gamma, Appendix B.2.1; see :func:`large_gamma`)."""
    cell = dict(SEED_CELL if cell is None else cell)
    theta = np.linspace(0.0, np.pi, samples)
    res = res or resolution_for(1e-6, cell["alpha"], cell["alpha0"], max(eps_values))
    out, mesh = [], None
    for g in slips:
        t0 = time.perf_counter()
        s = _mor(cell, g)
        c = Curve("eps", g, mor=(float(s.V), float(s.cell_pressure), float(s.dP_extra)))
        m = CoatedModel(*_args(cell, g), res, mesh=mesh)
        mesh = m.mesh
        m.solve_linear()
        try:
            for e in eps_values:
                ramp(m.attempt, e, start=m.history[-1][0], start_state=m, control=Ramp(max_step=0.05, min_step=1e-3))
                c.add(e, _observe(m, theta))
        except ContinuationError as err:
            c.stopped = f"{err.cause} after eps={err.eps_reached:.4g}"
        c.seconds = time.perf_counter() - t0
        out.append(c)
    return out


@dataclass
class MeshStudy:
    """Appendix B.3: V, p_c, A_r per (order, mesh scale); errors against the finest of all."""

    slip: float
    eps: float
    rows: list[dict] = field(default_factory=list)

    def errors(self, key: str) -> dict[int, tuple[np.ndarray, np.ndarray]]:
        """Per order: (element counts, |value - reference|), the reference the last row (the
        finest mesh at the highest order)."""
        ref = self.rows[-1][key]
        out: dict[int, tuple[list, list]] = {}
        for r in self.rows[:-1]:
            n, e = out.setdefault(r["order"], ([], []))
            n.append(r["elements"])
            e.append(abs(r[key] - ref))
        return {k: (np.array(n), np.array(e)) for k, (n, e) in out.items()}

    def slopes(self, key: str) -> dict[int, float]:
        """Log-log slope of the error against the element count, per order (seed: about -1 at P2)."""
        out = {}
        for k, (n, e) in self.errors(key).items():
            ok = e > 0
            out[k] = float(np.polyfit(np.log(n[ok]), np.log(e[ok]), 1)[0]) if ok.sum() >= 2 else math.nan
        return out


def mesh_study(slips=(0.1, 1.0, 10.0), eps: float = 0.09, orders=(2, 3, 4), scales=(1.6, 1.0, 0.6),
               reference: tuple[int, float] = (6, 0.6), cell: dict | None = None, samples: int = 65) -> list[MeshStudy]:
    """Fig B.3: at eps = 0.09 (Fig 4.7c), V, p_c and A_r against the number of elements for
    orders ``orders`` on meshes ``scales`` times the default size (the seed: P2 only, slopes
    about -1 in the element count, its 'true' solution at 1.5e5 elements)."""
    cell = dict(SEED_CELL if cell is None else cell)
    theta = np.linspace(0.0, np.pi, samples)
    base = resolution_for(1e-6, cell["alpha"], cell["alpha0"], eps)
    out = []
    for g in slips:
        st = MeshStudy(g, eps)
        plan = [(k, sc) for sc in scales for k in orders] + [reference]
        meshes: dict[float, tuple] = {}
        for k, sc in plan:
            res = Resolution(k, base.h, base.h_particle * sc, base.half_length, base.h_rear * sc)
            prev = meshes.get(sc)
            m = CoatedModel(*_args(cell, g), res, mesh=prev.mesh if prev is not None else None)
            t0 = time.perf_counter()
            if prev is not None and prev.res.order < k:
                m.load(prev)
                try:
                    m.newton(eps)
                except StepFailure:
                    m.solve_linear()
                    ramp(m.attempt, eps, start=0.0, start_state=m)
            else:
                m.solve_linear()
                ramp(m.attempt, eps, start=0.0, start_state=m)
            meshes[sc] = m
            obs = _observe(m, theta)
            st.rows.append({"order": k, "scale": sc, "elements": m.mesh.ne, "dofs": m.fes.ndof,
                            "seconds": time.perf_counter() - t0,
                            **{key: obs[key] for key in ("V", "cell_pressure", "aspect_ratio")}})
        out.append(st)
    return out


@dataclass
class GammaReach:
    """Appendix B.2.1: how far in eps each Beavers-Joseph form continues at large gamma."""

    slip: float
    form: str
    eps_reached: float
    cause: str
    iterations: int
    V: float


def large_gamma(slips=(1.0, 1e2, 1e3, 1e4, 1e6), eps: float = 0.09, forms=("penalty", "mixed"),
                cell: dict | None = None, res: Resolution | None = None) -> list[GammaReach]:
    """B.2.1's convergence problem, both ways: the seed's form (4.89) (``gamma~ s`` as a penalty
    on a curved constraint) and the mixed form of :mod:`fsi.coated_model` (the tangential
    traction an unknown), continued in eps from 0 with the same ramp."""
    cell = dict(SEED_CELL if cell is None else cell)
    res = res or resolution_for(1e-6, cell["alpha"], cell["alpha0"], eps)
    out = []
    for form in forms:
        for g in slips:
            m = CoatedModel(*_args(cell, g), res, beavers_joseph=form)
            m.solve_linear()
            try:
                _, steps = ramp(m.attempt, eps, start=0.0, start_state=m, control=Ramp(max_step=0.03, min_step=2e-3))
                out.append(GammaReach(g, form, eps, "", sum(s.iterations for s in steps), m.V))
            except ContinuationError as err:
                out.append(GammaReach(g, form, err.eps_reached, err.cause,
                                      sum(s.iterations for s in err.history), math.nan))
    return out


def shapes(eps_values=(0.03, 0.06, 0.09), slip: float = 1.0, cell: dict | None = None,
           samples: int = 129) -> tuple[Curve, dict]:
    """Fig 4.7: the deformed coating and cell at each eps beside the MoR's ``alpha_i e_r + eps
    u^(0)``; returns the curve and ``{eps: ((z, rho) outer, (z, rho) inner)}`` of the MoR."""
    cell = dict(SEED_CELL if cell is None else cell)
    curve = eps_curves((slip,), eps_values, cell, samples=samples)[0]
    s = _mor(cell, slip)
    theta = np.linspace(0.0, np.pi, samples)
    ref = {}
    for e in curve.values:
        ro, zo = s.deformed_surface(theta, e, warn=False)
        ri, zi = s.deformed_surface(theta, e, warn=False, which="inner")
        ref[e] = ((zo, ro), (zi, ri))
    return curve, ref


def sweep(parameter: str, values, *, eps: float = 0.05, slip: float = 1.0, cell: dict | None = None,
          res: Resolution | None = None, samples: int = 65) -> Curve:
    """Sweep eps, gamma ("slip") or kappa0 ("darcy") at fixed other inputs; each point starts from
    the previous converged one (same mesh), falling back to a continuation from eps = 0."""
    if parameter not in ("eps", "slip", "darcy"):
        raise ValueError(f"parameter must be 'eps', 'slip' or 'darcy', got {parameter!r}")
    cell = dict(SEED_CELL if cell is None else cell)
    if parameter == "eps":
        return eps_curves((slip,), tuple(values), cell, res, samples)[0]
    theta = np.linspace(0.0, np.pi, samples)
    res = res or resolution_for(1e-6, cell["alpha"], cell["alpha0"], eps)
    curve, prev = Curve(parameter, slip), None
    t0 = time.perf_counter()
    for x in values:
        c = dict(cell, darcy=x) if parameter == "darcy" else cell
        m = CoatedModel(*_args(c, x if parameter == "slip" else slip), res,
                        mesh=prev.mesh if prev is not None else None)
        try:
            if prev is None:
                raise StepFailure("newton", "first point")
            m.load(prev)
            m.newton(eps)
        except StepFailure:
            m.solve_linear()
            try:
                ramp(m.attempt, eps, start=0.0, start_state=m)
            except ContinuationError as err:
                curve.stopped = f"{err.cause} at {parameter}={x:g} after eps={err.eps_reached:.4g}"
                break
        curve.add(x, _observe(m, theta))
        prev = m
    curve.seconds = time.perf_counter() - t0
    return curve


def main() -> None:  # pragma: no cover - the studies themselves, run by hand
    print("Fig 4.3: V_FEM - V_MoR (kappa0 = 10^-5/2, alpha = 0.6, 0.4)")
    for c in eps_curves():
        dep = ", ".join(f"{e:.2f}: {d:+.3e}" for e, d in zip(c.values, c.departure()))
        print(f"  gamma {c.slip:8.3g}: slope {c.slope():.2f}  {dep}  {c.stopped} ({c.seconds:.0f} s)")
    print("B.2.1: large gamma, eps = 0.09")
    for r in large_gamma():
        print(f"  {r.form:8s} gamma {r.slip:8.0e}: reached {r.eps_reached:.3f} {r.cause} ({r.iterations} its)")
    print("B.3: slopes in the element count (V, p_c, A_r)")
    for st in mesh_study():
        print(f"  gamma {st.slip:g}: " + "; ".join(
            f"{key} " + ", ".join(f"P{k} {s:.2f}" for k, s in st.slopes(key).items())
            for key in ("V", "cell_pressure", "aspect_ratio")))


if __name__ == "__main__":  # pragma: no cover
    main()
