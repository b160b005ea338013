"""The main job's figures (PNG): wall factors and velocity against alpha with the references,
reflection convergence (rigid and coated), the coated cell's Figs 4.2, 4.5a and 4.7, deformed
shapes, the phase diagram and the speed-accuracy fronts."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import references as ref
from .report_rows import FIG42_DARCY, FIG42_DARCY_QUICK


def figures(folder: Path, rows, quick: bool, coated=None, fronts=None) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mor import solve

    from . import plots, plots_coated, tradeoff

    names = []
    a = np.array([r["alpha"] for r in rows])
    aa = np.linspace(0.01, 0.995, 300)
    bb = ref.bungay_brenner(aa)
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(6.4, 7), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    ax.semilogy(a, [r["K"] for r in rows], "ko", label="K (mor)")
    ax.semilogy(a, [r["D"] for r in rows], "bs", label="D (mor)")
    if rows and "K_bie" in rows[0]:
        ax.semilogy(a, [r["K_bie"] for r in rows], "k+", ms=10, label="K (bie)")
        ax.semilogy(a, [r["D_bie"] for r in rows], "bx", ms=8, label="D (bie)")
    ax.semilogy(aa, bb.K, "k-", lw=0.8, label="K Bungay-Brenner")
    ax.semilogy(aa, bb.D, "b-", lw=0.8, label="D Bungay-Brenner")
    m = aa < 0.6
    ax.semilogy(aa[m], ref.haberman_sayre_K(aa[m]), "g--", label="K Haberman-Sayre")
    ax.semilogy(aa[aa < 0.6], ref.bohlin_K(aa[aa < 0.6]), "r:", label="K Bohlin")
    ax.set_ylabel("wall factors K, D")
    ax.set_title("rigid sphere on the axis, f = 0 (Fig 2.2): mor and bie against the references", fontsize=9)
    ax.legend(fontsize=7)
    bx.semilogy(a, [abs(r["K"] / r["K_bb"] - 1) for r in rows], "ko-", label="|K/K_BB - 1|")
    bx.semilogy(a, [abs(r["D"] / r["D_bb"] - 1) for r in rows], "bs-", label="|D/D_BB - 1|")
    if rows and "mor_bie" in rows[0]:
        bx.semilogy(a, [max(r["mor_bie"], 1e-16) for r in rows], "m^-", label="mor vs bie")
    bx.set_xlabel("alpha (sphere radius / tube radius)")
    bx.set_ylabel("relative difference")
    bx.legend(fontsize=7)
    fig.savefig(folder / "K_D_vs_alpha.png", dpi=120, bbox_inches="tight")
    plt.close(fig)
    names.append("K_D_vs_alpha.png")

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot(a, [r["V"] for r in rows], "ko-", label="V (mor, f = 0)")
    ax.plot(a, [r["V_f10"] for r in rows], "bs-", label="V (mor, f = 10)")
    ax.plot(aa, ref.murata_velocity(aa), "g--", label="Murata (unbounded, j = 1)")
    ax.plot(aa[aa > 0.5], bb.V[aa > 0.5], "r:", label="Bungay-Brenner")
    ax.set_xlabel("alpha (sphere radius / tube radius)")
    ax.set_ylabel("particle velocity V (V0)")
    ax.set_title("rigid sphere, free (f = 0) and under a body force f = 10 (Fig 2.3a)", fontsize=9)
    ax.legend(fontsize=8)
    fig.savefig(folder / "V_vs_alpha.png", dpi=120, bbox_inches="tight")
    plt.close(fig)
    names.append("V_vs_alpha.png")

    s = solve(0.6, 0.0, tol=1e-10)
    c = s.contributions
    j = 2 * np.arange(c.shape[0]) + 1
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    eK = np.abs(s.K - np.cumsum(c[:, 1])) / s.K
    eD = np.abs(s.D - np.cumsum(c[:, 0])) / s.D
    ax.semilogy(j, eK, "k-", lw=2.5, alpha=0.45, label="K")
    ax.semilogy(j, eD, "b--", lw=1, label="D")
    ax.semilogy(j[::40], eK[0] * s.reflection_rate ** ((j[::40] - 1) / 2) / 3, "r.", ms=5,
                label=f"measured rate {s.reflection_rate:.4f} per odd reflection (slope)")
    ax.set_xlabel("reflection j")
    ax.set_ylabel("|partial sum - limit| / limit")
    ax.set_title(f"Fig A.1: the reflections converge, rigid sphere alpha = 0.6, f = 0\n"
                 f"(K and D at the same rate: their curves lie on top of each other, max ratio "
                 f"{float(np.max(np.maximum(eK, eD)[:-1] / np.minimum(eK, eD)[:-1])):.2f})", fontsize=9)
    ax.legend(fontsize=8)
    fig.savefig(folder / "reflections.png", dpi=120, bbox_inches="tight")
    plt.close(fig)
    names.append("reflections.png")

    # Fig A.3: reflections needed for 1e-5 over (kappa0, gamma), alpha0 = 0.4, alpha1 = 0.6
    ks = np.logspace(-3.5, -1.5, 5 if quick else 9)
    gs = np.logspace(-2, 2, 5 if quick else 9)
    J = np.array([[solve(0.6, alpha0=0.4, darcy=k, slip=g, tol=1e-5).reflections for g in gs] for k in ks])
    fig, ax = plt.subplots(figsize=(6.0, 4.6))
    cs = ax.pcolormesh(gs, ks, J, shading="auto", cmap="viridis")
    fig.colorbar(cs, ax=ax, label="reflections j (tail rule)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("gamma (Beavers-Joseph slip)")
    ax.set_ylabel("kappa0 (Darcy number)")
    ax.set_title("Fig A.3: reflections needed for 1e-5, coated cell alpha1 = 0.6, alpha0 = 0.4", fontsize=9)
    fig.savefig(folder / "reflections_coated.png", dpi=120, bbox_inches="tight")
    plt.close(fig)
    names.append("reflections_coated.png")

    slips = np.logspace(-2, 2, 9 if quick else 25)
    plots_coated.slip_sweep(str(folder / "coated_D_K_V.png"), slips=slips,
                            darcies=FIG42_DARCY_QUICK if quick else FIG42_DARCY)
    names.append("coated_D_K_V.png")
    plots_coated.pressure_drop(str(folder / "coated_dP.png"), slips=slips,
                               darcies=FIG42_DARCY_QUICK if quick else FIG42_DARCY)
    names.append("coated_dP.png")
    plots_coated.shapes(str(folder / "coated_shapes.png"))
    names.append("coated_shapes.png")
    plots.deformation(str(folder / "deformation.png"), 0.6, (0.0, 10.0), (0.08, 0.2, 0.4))
    names.append("deformation.png")
    plots.phase(str(folder / "phase.png"), alphas=np.linspace(0.25, 0.9, 8 if quick else 27))
    names.append("phase.png")
    if fronts:
        tradeoff.figure(str(folder / "speed_accuracy.png"), fronts)
        names.append("speed_accuracy.png")
    return names
