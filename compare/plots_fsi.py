"""Figures of the finite-deformation model (``tubeflow plot fsi-*``), in the seed's style.

- :func:`velocity` -- ``fsi-velocity``: (a) V against alpha, the MoR's leading order (line),
  Murata's unbounded and Bungay-Brenner's near-contact values, and both fsi routes at several eps
  (markers; Figs 2.3a, 2.7a); (b) ``V - V^(0)`` against eps for several alpha (Fig 2.4a);
- :func:`departure` -- ``fsi-departure``: ``|V - V^(0)|`` and the largest surface departure from
  ``alpha e_r + eps u^(0)`` against eps, log-log with the fitted slopes and an eps^2 guide
  (Figs 2.3b, 2.6, 2.7b);
- :func:`shapes` -- ``fsi-shapes``: deformed shapes of both routes beside ``alpha e_r + eps
  u^(0)`` (Figs 2.4b, 2.5, 2.8);
- :func:`coated` -- ``fsi-coated-departure|shapes|mesh``: the coated cell's Figs 4.3a/b, 4.7, B.3
  through :mod:`fsi.coated_plots` and :mod:`fsi.coated_studies`.

The data come from the public :func:`fsi.solve`; every eps sequence is one warm-started chain
(:func:`eps_chain`: each point continues from the previous one).  A body force ``f`` given to
these figures means the seed's sedimentation set-up (f, no Poiseuille flow; Figs 2.7, 2.8).
Route B (``coupled``) draws the lines, route A (``ale``, the seed's model) the open markers.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402

from fsi.continuation import Ramp, StepFailure  # noqa: E402
from harmonic import validate  # noqa: E402
from harmonic.exceptions import ContinuationError, ConvergenceError, ParameterError  # noqa: E402

#: tolerances of the figure's solves: route B at its default, route A at the seed's plotting accuracy
TOL = {"coupled": 1e-6, "ale": 1e-4}
MARK = {"coupled": "s", "ale": "o"}
#: route A's continuation in the figures: give up at steps below 0.01 (the point where the model
#: stops is then found to 0.01 in eps instead of 1e-3, at a fraction of the failed Newton solves)
FIGURE_RAMP = Ramp(max_step=0.1, min_step=0.01)
ROUTE_LABEL = {"coupled": "fsi route B (bie + FE)", "ale": "fsi route A (ALE FEM)"}


@dataclass
class Chain:
    """One warm-started sweep in eps at fixed alpha and drive: the solutions reached, and why
    it stopped early ("" when every eps was reached)."""

    alpha: float
    route: str
    force: float
    poiseuille: bool
    solutions: list = field(default_factory=list)
    stopped: str = ""

    @property
    def eps(self) -> np.ndarray:
        return np.array([s.eps for s in self.solutions])

    @property
    def V(self) -> np.ndarray:
        return np.array([s.V for s in self.solutions])

    @property
    def dV(self) -> np.ndarray:
        """Signed ``V - V^(0)`` (the MoR's V at leading order, the same for every eps)."""
        return np.array([s.V - s.prediction.V for s in self.solutions])

    @property
    def dx(self) -> np.ndarray:
        """Largest distance of the surface from ``alpha e_r + eps u^(0)`` (tube radii)."""
        return np.array([s.departure()[1] for s in self.solutions])

    def slope(self, what: str = "dV") -> float:
        """Least-squares log-log slope of ``|what|`` against eps."""
        x, y = self.eps, np.abs(getattr(self, what))
        ok = (x > 0) & (y > 0)
        return float(np.polyfit(np.log(x[ok]), np.log(y[ok]), 1)[0]) if ok.sum() >= 2 else math.nan


def eps_chain(alpha: float, eps: Sequence[float], route: str = "coupled", *, force: float = 0.0,
              poiseuille: bool = True, tol: float | None = None, surface_tol: float = 1e-4) -> Chain:
    """Solve at each eps in increasing order, each warm-started from the previous solution
    (``fsi.solve(..., start=previous)``); a point that stops the continuation or misses its
    tolerance ends the chain (the reason in ``Chain.stopped``)."""
    import fsi

    c = Chain(alpha, route, force, poiseuille)
    prev = None
    for e in sorted(eps):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")        # the crease warning: the figure shows the shape
                prev = fsi.solve(alpha, e, force, route=route, poiseuille=poiseuille,
                                 tol=TOL[route] if tol is None else tol, surface_tol=surface_tol, start=prev,
                                 **({"control": FIGURE_RAMP} if route == "ale" else {}))
        except ContinuationError as err:
            c.stopped = f"{err.cause} after eps={err.eps_reached:.3g}"
            break
        except StepFailure as err:                   # route B's refined solve (after its continuation)
            c.stopped = f"{err.cause} at eps={e:g}"
            break
        except ConvergenceError as err:
            c.stopped = f"not converged at eps={e:g} ({str(err).splitlines()[0][:60]})"
            break
        c.solutions.append(prev)
    return c


def _drive(force: float) -> tuple[bool, str]:
    """(Poiseuille?, title text): a body force is the seed's sedimentation case."""
    return (True, "f = 0, Poiseuille flow") if force == 0.0 else (False, f"f = {force:g}, no Poiseuille flow")


def _save(fig, path: str) -> None:
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)


def _leading(alphas: np.ndarray, force: float, poiseuille: bool):
    """The MoR's V^(0), Murata's unbounded V (j = 1) and Bungay-Brenner's along ``alphas``."""
    import mor

    from .references import bungay_brenner

    V0, Vm, Vbb = [], [], []
    for a in alphas:
        s = mor.solve(float(a), tol=1e-10)
        bb = bungay_brenner(float(a))
        if poiseuille:
            V0.append(s.D / s.K)
            Vm.append(1.0 - 2.0 * a**2 / 3.0)
            Vbb.append(bb.D / bb.K)
        else:                                        # (2.47): V = 2 alpha^2 f / (9 K)
            V0.append(2 * a**2 * force / (9 * s.K))
            Vm.append(2 * a**2 * force / 9)
            Vbb.append(2 * a**2 * force / (9 * bb.K))
    return np.array(V0), np.array(Vm), np.array(Vbb)


def velocity(path: str, *, force: float = 0.0, eps: Sequence[float] = (0.05, 0.1, 0.2),
             alphas: Sequence[float] = (0.2, 0.4, 0.6, 0.8), ale_alphas: Sequence[float] = (0.6,),
             chain_alphas: Sequence[float] = (0.2, 0.4, 0.6, 0.65, 0.7, 0.8),
             chain_eps: Sequence[float] = (0.025, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4)) -> dict:
    """Fig 2.3a / 2.7a beside Fig 2.4a (module docstring); returns the chains drawn."""
    poiseuille, drive = _drive(force)
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
    grid = np.linspace(0.05, 0.95, 46)
    V0, Vm, Vbb = _leading(grid, force, poiseuille)
    a.plot(grid, V0, "k-", lw=1.4, label=r"MoR $\mathcal{V}^{(0)}$ (leading order)")
    a.plot(grid, Vm, "k-.", lw=1, label="Murata (unbounded, j = 1)")
    near = grid >= 0.5
    a.plot(grid[near], Vbb[near], "--", color="0.5", lw=1.2, label="Bungay & Brenner (near contact)")
    chains: dict = {}
    for route, which in (("coupled", alphas), ("ale", ale_alphas)):
        for al in which:
            chains[(route, al)] = eps_chain(al, eps, route, force=force, poiseuille=poiseuille)
    for k, e in enumerate(sorted(eps)):
        for route in ("coupled", "ale"):
            pts = [(al, c.V[list(c.eps).index(e)]) for (r, al), c in chains.items() if r == route and e in c.eps]
            if pts:
                x, y = zip(*pts)
                a.plot(x, y, MARK[route], color=f"C{k}", mfc="none" if route == "ale" else f"C{k}", ms=7,
                       label=rf"{ROUTE_LABEL[route]}, $\epsilon$ = {e:g}")
    # inset (as the seed's): V against eps at the first route-A radius, where the markers overlap
    al = (list(ale_alphas) or list(alphas))[0]
    ins = a.inset_axes([0.47, 0.1, 0.36, 0.34])          # below the curves, beside the legend
    for route in ("coupled", "ale"):
        c = chains.get((route, al))
        if c is not None and c.solutions:
            ins.plot(c.eps, c.V, MARK[route] + ("-" if route == "coupled" else ""), color="k",
                     mfc="none" if route == "ale" else "k", ms=9 if route == "ale" else 4)
            ins.axhline(c.solutions[0].prediction.V, color="k", lw=1)
    ins.set_title(rf"$\alpha$ = {al:g}: $\mathcal{{V}}$ vs $\epsilon$ (B squares, A circles; line: MoR)",
                  fontsize=7)
    ins.tick_params(labelsize=6)
    a.set_xlabel(r"particle radius $\alpha$")
    a.set_ylabel(r"particle velocity $\mathcal{V}$")
    a.set_title(r"(a) $\mathcal{V}$ against $\alpha$")
    a.set_ylim(0.0, max(1.02, float(np.nanmax(V0)) * 1.05) if poiseuille else None)
    a.legend(fontsize=6, loc="lower left")
    for k, al in enumerate(chain_alphas):
        c = chains.get(("coupled", al)) if set(chain_eps) <= set(eps) else None
        c = c or eps_chain(al, chain_eps, "coupled", force=force, poiseuille=poiseuille)
        chains[("coupled-chain", al)] = c
        lab = rf"$\alpha$ = {al:g}" + (f" (stops: {c.stopped})" if c.stopped else "")
        b.plot(c.eps, c.dV, "s-", color=f"C{k}", ms=4, label=lab)
    for al in ale_alphas:
        c = chains[("ale", al)]
        k = list(chain_alphas).index(al) if al in chain_alphas else 9
        b.plot(c.eps, c.dV, "o", color=f"C{k}", mfc="none", ms=8, label=rf"route A, $\alpha$ = {al:g}")
    b.axhline(0.0, color="0.6", lw=0.8)
    b.set_xlabel(r"$\epsilon$")
    b.set_ylabel(r"$\mathcal{V} - \mathcal{V}^{(0)}$")
    b.set_title(r"(b) velocity change with deformation (route B lines, route A circles)")
    b.legend(fontsize=7)
    fig.suptitle(f"Elastic particle at finite deformation, {drive}: both fsi routes beside the MoR")
    _save(fig, path)
    return chains


def departure(path: str, *, force: float = 0.0, alphas: Sequence[float] = (0.2, 0.4, 0.6),
              eps: Sequence[float] = (0.0125, 0.025, 0.05, 0.1, 0.2, 0.4), ale_alphas: Sequence[float] = (0.6,),
              ale_eps: Sequence[float] = (0.05, 0.1, 0.2)) -> dict:
    """Figs 2.3b / 2.6 / 2.7b: departures from the leading order against eps, log-log, slopes in
    the legend, with an eps^2 guide; returns the chains drawn."""
    poiseuille, drive = _drive(force)
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.6), constrained_layout=True)
    chains = {}
    for k, al in enumerate(alphas):
        c = eps_chain(al, eps, "coupled", force=force, poiseuille=poiseuille)
        chains[("coupled", al)] = c
        stop = f", stops: {c.stopped}" if c.stopped else ""
        a.loglog(c.eps, np.abs(c.dV), "s-", color=f"C{k}", ms=4,
                 label=rf"route B, $\alpha$ = {al:g} (slope {c.slope('dV'):.2f}{stop})")
        b.loglog(c.eps, c.dx, "s-", color=f"C{k}", ms=4,
                 label=rf"route B, $\alpha$ = {al:g} (slope {c.slope('dx'):.2f})")
    for al in ale_alphas:
        c = eps_chain(al, ale_eps, "ale", force=force, poiseuille=poiseuille)
        chains[("ale", al)] = c
        k = list(alphas).index(al) if al in alphas else 9
        a.loglog(c.eps, np.abs(c.dV), "o", color=f"C{k}", mfc="none", ms=9,
                 label=rf"route A, $\alpha$ = {al:g} (slope {c.slope('dV'):.2f})")
        b.loglog(c.eps, c.dx, "o", color=f"C{k}", mfc="none", ms=9, label=rf"route A, $\alpha$ = {al:g}")
    e = np.array([min(eps), max(eps)])
    for ax, what in ((a, "dV"), (b, "dx")):
        ys = [np.abs(getattr(c, what))[0] for c in chains.values() if c.solutions]
        if ys:
            y0 = float(np.exp(np.mean(np.log(ys)))) * 0.3
            ax.loglog(e, y0 * (e / e[0]) ** 2, "k:", lw=1, label=r"slope 2 ($\epsilon^2$)")
        ax.set_xlabel(r"$\epsilon$")
        ax.xaxis.set_minor_formatter(NullFormatter())     # no crowded minor labels on the eps axis
        ax.set_xticks(sorted(eps), [f"{x:g}" for x in sorted(eps)])
        ax.legend(fontsize=7)
    a.set_ylabel(r"$|\mathcal{V} - \mathcal{V}^{(0)}|$")
    a.set_title(r"(a) velocity: departure from the MoR")
    b.set_ylabel(r"$\max_\theta |\mathbf{x} - (\alpha\mathbf{e}_r + \epsilon\mathbf{u}^{(0)})|$")
    b.set_title(r"(b) surface: departure from $\alpha\mathbf{e}_r + \epsilon\mathbf{u}^{(0)}$")
    fig.suptitle(f"O($\\epsilon^2$) departure of the finite-deformation answer from the leading order, {drive}")
    _save(fig, path)
    return chains


def _mirror(z: np.ndarray, rho: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The meridian section (theta from 0 to pi) and its mirror image: the whole cross-section."""
    return np.r_[z, z[::-1]], np.r_[rho, -rho[::-1]]


def shapes(path: str, *, alpha: float = 0.6, force: float = 0.0, eps: Sequence[float] | None = None) -> dict:
    """Figs 2.5 / 2.8 (and 2.4b): one panel per eps -- the undeformed particle (black), the
    MoR's ``alpha e_r + eps u^(0)`` (coloured line), route B (dashed) and route A (circles)."""
    poiseuille, drive = _drive(force)
    # the seed's Fig 2.5 has eps = 0.4: beyond where both routes stop here (route A ~0.36 at alpha 0.6)
    eps = sorted(eps or ((0.08, 0.2, 0.3) if poiseuille else (0.1, 0.4, 0.7)))
    chains = {r: eps_chain(alpha, eps, r, force=force, poiseuille=poiseuille) for r in ("coupled", "ale")}
    fig, axes = plt.subplots(1, len(eps), figsize=(4.3 * len(eps), 3.4), squeeze=False, constrained_layout=True)
    t = np.linspace(0.0, 2 * np.pi, 361)
    for k, (ax, e) in enumerate(zip(axes[0], eps)):
        ax.plot(alpha * np.cos(t), alpha * np.sin(t), "k-", lw=0.8, label="undeformed")
        ax.axhline(1.0, color="0.5", lw=2)
        ax.axhline(-1.0, color="0.5", lw=2)
        notes = []
        for route, c in chains.items():
            sol = next((s for s in c.solutions if s.eps == e), None)
            if sol is None:
                notes.append(f"route {'B' if route == 'coupled' else 'A'} stops: {c.stopped or 'n/a'}")
                continue
            if not any(line.get_label().startswith("MoR") for line in ax.lines):
                ax.plot(*_mirror(sol.prediction.z, sol.prediction.rho), "-", color=f"C{k}", lw=1.6,
                        label=r"MoR $\alpha\mathbf{e}_r + \epsilon\mathbf{u}^{(0)}$")
            z, rho = _mirror(sol.surface.z, sol.surface.rho)
            if route == "coupled":
                ax.plot(z, rho, "--", color="k", lw=1.0, label=ROUTE_LABEL[route])
            else:
                step = max(1, len(z) // 48)
                ax.plot(z[::step], rho[::step], "o", color=f"C{k}", mfc="none", ms=4, label=ROUTE_LABEL[route])
        ax.set_aspect("equal")
        ax.set_ylim(-1.08, 1.08)
        ax.set_xlim(-1.0, 1.0)
        ax.set_xlabel("z")
        ax.set_ylabel(r"$\rho$")
        ax.set_title(rf"$\epsilon$ = {e:g}" + ("\n" + "; ".join(notes) if notes else ""), fontsize=9)
    handles, labels = max((ax.get_legend_handles_labels() for ax in axes[0]), key=lambda hl: len(hl[0]))
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=8)
    fig.suptitle(rf"Deformed particle, $\alpha$ = {alpha:g}, {drive}: both fsi routes beside the MoR")
    _save(fig, path)
    return chains


COATED_KINDS = ("fsi-coated-departure", "fsi-coated-shapes", "fsi-coated-mesh")
KINDS = ("fsi-velocity", "fsi-shapes", "fsi-departure", *COATED_KINDS)


def coated(kind: str, path: str, *, alpha: float = 0.6, alpha0: float = 0.4, darcy: float | None = None,
           slip: float | None = None, eps: Sequence[float] | None = None) -> None:
    """The coated cell's figures through :mod:`fsi.coated_plots` (Fig 4.3a/b, 4.7, B.3); one slip
    given draws that gamma alone, else the seed's family."""
    from fsi import coated_plots, coated_studies

    cell = dict(coated_studies.SEED_CELL, alpha=alpha, alpha0=alpha0,
                **({} if darcy is None else {"darcy": darcy}))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")                  # crease warnings: the figure shows the shapes
        if kind == "fsi-coated-departure":
            slips = (slip,) if slip is not None else (1e-2, 10**-0.5, 1.0, 10**0.5)
            curves = coated_studies.eps_curves(slips, tuple(eps or (0.01, 0.02, 0.03, 0.05, 0.07, 0.09)), cell)
            fig = coated_plots.velocity_departure(curves, cell, path)
        elif kind == "fsi-coated-shapes":
            fig = coated_plots.shapes(*coated_studies.shapes(tuple(eps or (0.03, 0.06, 0.09)),
                                                             1.0 if slip is None else slip, cell), cell, path)
        else:
            studies = coated_studies.mesh_study((slip,) if slip is not None else (0.1, 1.0, 10.0),
                                                (eps or [0.09])[0], cell=cell)
            fig = coated_plots.mesh_convergence(studies, cell, path)
    plt.close(fig)


def cli_plot(kind: str, path: str, *, alpha: float = 0.6, forces=None, eps=None, alpha0: float = 0.4,
             darcy: float | None = None, slip: float | None = None) -> None:
    """Dispatch of ``tubeflow plot fsi-* -o FILE`` (``forces``: one body force, the seed's
    sedimentation case; ``eps``: the strain parameters of the figure)."""
    alpha = validate.interval("alpha", alpha, 0.0, 1.0)
    if not str(path).lower().endswith(".png"):
        raise ParameterError(f"output must be a .png file, got {path!r}")
    if forces is not None and len(forces) != 1:
        raise ParameterError("force: the fsi figures take one body force (the seed's f, no Poiseuille flow)")
    force = validate.real("force", forces[0]) if forces else 0.0
    if eps is not None:
        eps = [validate.interval("eps", e, 0.0, math.inf) for e in eps]
    if darcy is not None and kind in ("fsi-departure", "fsi-shapes"):     # the coated cell's versions
        kind = kind.replace("fsi-", "fsi-coated-")
    if kind in COATED_KINDS:
        if force != 0.0:
            raise ParameterError("force: a coated cell is force free in this model (Chapter 4)")
        coated(kind, path, alpha=alpha, alpha0=alpha0, darcy=darcy, slip=slip, eps=eps)
        return
    for name, v in (("darcy", darcy), ("slip", slip)):
        if v is not None:
            raise ParameterError(f"{name}: plot {kind} is the elastic particle's (the coated cell: "
                                 + ", ".join(COATED_KINDS) + "; fsi-departure and fsi-shapes with --darcy)")
    if kind == "fsi-velocity":
        velocity(path, force=force, **({"eps": eps} if eps else {}))
    elif kind == "fsi-departure":
        departure(path, force=force, **({"eps": eps} if eps else {}))
    elif kind == "fsi-shapes":
        shapes(path, alpha=alpha, force=force, eps=eps)
    else:
        raise ParameterError(f"plot kind must be one of {KINDS}, got {kind!r}")
