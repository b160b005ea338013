"""Chapter 4 figures: the coated cell in the tube by the method of reflections.

Solid lines: the confined solution (mor); dot-dashed: the unbounded solution (the first
reflection, i.e. Chapter 3 rescaled by (4.118), Section 4.4.4).
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DARCY = (10**-3.5, 10**-3.0, 10**-2.5, 10**-2.0, 10**-1.5)   # Fig 4.2 grid
SLIP = np.logspace(-2, 2, 33)


def _solve(alpha, alpha0, darcy, slip, tol=1e-10, poisson=0.25):
    from mor import solve

    return solve(alpha, alpha0=alpha0, darcy=darcy, slip=slip, tol=tol, poisson=poisson)


def _save(fig, path: str) -> None:
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)


def _styles(ax, loc: str = "best") -> None:
    """A second legend: which line style is which solution."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="k", ls="-", label="in the tube (mor)"),
               Line2D([], [], color="k", ls="-.", label="unbounded (first reflection)")]
    leg = ax.get_legend()
    ax.legend(handles=handles, fontsize=7, loc=loc)
    if leg is not None:
        ax.add_artist(leg)


def slip_sweep(path: str, alpha: float = 0.6, alpha0: float = 0.4, darcies: Sequence[float] = DARCY,
               slips: Sequence[float] = SLIP) -> dict:
    """D, K and V vs gamma for several Darcy numbers (Fig 4.2); returns the data."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.0), constrained_layout=True)
    data = {}
    for k, color in zip(darcies, plt.cm.viridis(np.linspace(0, 0.9, len(darcies)))):
        sol = [_solve(alpha, alpha0, k, g) for g in slips]
        D = [s.D for s in sol]
        K = [s.K for s in sol]
        V = [s.V for s in sol]
        U = [s.unbounded for s in sol]
        data[k] = {"D": D, "K": K, "V": V}
        lab = f"log10 kappa = {np.log10(k):.1f}"
        axes[0].loglog(slips, D, color=color, label=lab)
        axes[0].loglog(slips, [u.D for u in U], "-.", color=color)
        axes[1].loglog(slips, K, color=color)
        axes[1].loglog(slips, [u.K for u in U], "-.", color=color)
        axes[2].semilogx(slips, V, color=color)
        axes[2].semilogx(slips, [u.V for u in U], "-.", color=color)
    for ax, name in zip(axes, ("D (log scale)", "K (log scale)", "V")):
        ax.set_xlabel("gamma (Beavers-Joseph slip)")
        ax.set_ylabel(name)
    axes[0].legend(fontsize=7)
    _styles(axes[2])
    fig.suptitle(f"Fig 4.2: coated cell alpha1 = {alpha:g}, alpha0 = {alpha0:g}, nu = 0.25", fontsize=9)
    _save(fig, path)
    return data


def pressure_drop(path: str, alpha: float = 0.6, alpha0: float = 0.4, darcies: Sequence[float] = DARCY,
                  slips: Sequence[float] = SLIP) -> None:
    """Extra pressure drop dP+ (4.5) vs the effective slip gamma_tilde (Fig 4.5a)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for k, color in zip(darcies, plt.cm.viridis(np.linspace(0, 0.9, len(darcies)))):
        sol = [_solve(alpha, alpha0, k, g) for g in slips]
        ax.semilogx([s.particle.gamma_tilde for s in sol], [s.dP_extra for s in sol], color=color,
                    label=f"log10 kappa = {np.log10(k):.1f}")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xlabel("gamma_tilde = gamma / sqrt(kappa0) (effective slip per tube radius)")
    ax.set_ylabel("extra pressure drop dP+ (mu V0/rho0)")
    ax.legend(fontsize=7)
    ax.set_title(f"Fig 4.5a: coated cell alpha1 = {alpha:g}, alpha0 = {alpha0:g}; gamma from "
                 f"{min(slips):g} to {max(slips):g}", fontsize=9)
    _save(fig, path)


def cell_deformation(path: str, alpha: float = 0.6, alpha0: float = 0.4, darcies: Sequence[float] = DARCY,
                     slips: Sequence[float] = SLIP, poisson: float = 0.25) -> None:
    """Deformation magnitude u_r(alpha0, 0) vs gamma (Fig 4.9a)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for k, color in zip(darcies, plt.cm.viridis(np.linspace(0, 0.9, len(darcies)))):
        sol = [_solve(alpha, alpha0, k, g, poisson=poisson) for g in slips]
        ax.semilogx(slips, [s.surface_displacement([0.0], which="inner")[0] for s in sol], color=color,
                    label=f"log10 kappa = {np.log10(k):.1f}")
        ax.semilogx(slips, [s.unbounded.surface_displacement([0.0], which="inner")[0] for s in sol], "-.",
                    color=color)
    ax.set_xlabel("gamma (Beavers-Joseph slip)")
    ax.set_ylabel("cell front displacement u_r(alpha0, 0) (eps rho0)")
    ax.legend(fontsize=7, loc="lower right")
    _styles(ax, "upper left")
    ax.set_title(f"Fig 4.9a: coated cell alpha1 = {alpha:g}, alpha0 = {alpha0:g}, nu = {poisson:g}", fontsize=9)
    _save(fig, path)


def geometry(path: str, alpha0s: Sequence[float] = (0.3, 0.4, 0.5), darcy: float = 10**-2.5,
             slip: float = 1.0) -> None:
    """D, K, V (Fig 4.10), dP+ (Fig 4.12) and u_r(alpha0, 0) (Fig 4.14) vs the coating size."""
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.0), constrained_layout=True)
    for a0, color in zip(alpha0s, ("tab:blue", "tab:orange", "tab:green", "tab:red")):
        a1 = np.linspace(a0 + 0.02, 0.9, 25)
        sol = [_solve(a, a0, darcy, slip) for a in a1]
        axes[0].semilogy(a1, [s.D for s in sol], color=color, label=f"alpha0 = {a0:g}: D")
        axes[0].semilogy(a1, [s.K for s in sol], "--", color=color, label=f"alpha0 = {a0:g}: K")
        axes[1].plot(a1, [s.V for s in sol], color=color)
        axes[1].plot(a1, [s.unbounded.V for s in sol], "-.", color=color)
        axes[2].plot(a1, [s.dP_extra for s in sol], color=color)
        axes[3].plot(a1 - a0, [s.surface_displacement([0.0], which="inner")[0] for s in sol], color=color)
    axes[0].legend(fontsize=7)
    _styles(axes[1])
    for ax, (x, y) in zip(axes, (("alpha1 (coated cell radius)", "D (solid), K (dashed)"), ("alpha1", "V"),
                                 ("alpha1", "dP+ (mu V0/rho0)"),
                                 ("alpha1 - alpha0 (coating thickness)", "u_r(alpha0, 0) (eps rho0)"))):
        ax.set_xlabel(x)
        ax.set_ylabel(y)
    fig.suptitle(f"Figs 4.10, 4.12, 4.14: coated cells, log10 kappa0 = {np.log10(darcy):.1f}, gamma = {slip:g}, "
                 "nu = 0.25", fontsize=9)
    _save(fig, path)


def shapes(path: str, alpha: float = 0.6, alpha0: float = 0.4, darcy: float = 10**-2.5, slip: float = 1.0,
           eps: Sequence[float] = (0.03, 0.06, 0.09), poisson: float = 0.25) -> None:
    """Deformed coating and cell boundaries (Fig 4.7), confined and unbounded."""
    from matplotlib.lines import Line2D

    s = _solve(alpha, alpha0, darcy, slip, poisson=poisson)
    th = np.linspace(0, np.pi, 181)
    fig, axes = plt.subplots(1, len(eps), figsize=(4 * len(eps), 4.4), squeeze=False, constrained_layout=True)
    for ax, e in zip(axes[0], eps):
        for r in (alpha, alpha0):
            ax.plot(r * np.cos(th), r * np.sin(th), "k-", lw=1)
            ax.plot(r * np.cos(th), -r * np.sin(th), "k-", lw=1)
        for which in ("outer", "inner"):
            rho, z = s.deformed_surface(th, e, warn=False, which=which)
            ax.plot(z, rho, "r-", z, -rho, "r-", lw=1.2)
            d = s.unbounded.deformation
            rho_u, z_u = d.deformed_surface(th, e, which)
            ax.plot(z_u, rho_u, "b-.", z_u, -rho_u, "b-.", lw=1)
        ax.set_aspect("equal")
        ax.set_title(f"eps = {e:g}", fontsize=9)
        ax.set_xlabel("z (flow to the right)")
        ax.set_ylabel("rho")
        ax.axhline(1, color="0.5", lw=2)
        ax.axhline(-1, color="0.5", lw=2)
    axes[0, 0].legend(handles=[Line2D([], [], color="k", label="undeformed"),
                               Line2D([], [], color="r", label="in the tube (mor)"),
                               Line2D([], [], color="b", ls="-.", label="unbounded (first reflection)"),
                               Line2D([], [], color="0.5", lw=2, label="tube wall")],
                      fontsize=7, loc="lower left")
    fig.suptitle(f"Fig 4.7: coating (outer) and cell (inner) surfaces, alpha1 = {alpha:g}, alpha0 = {alpha0:g}, "
                 f"kappa0 = {darcy:.3g}, gamma = {slip:g}, nu = {poisson:g}", fontsize=9)
    _save(fig, path)
