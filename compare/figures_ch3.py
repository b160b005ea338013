"""Chapter-3 figures from the unbounded coated-cell framework (harmonic.unbounded).

    python -m compare.figures_ch3 OUTDIR        # writes every figure into OUTDIR

* :func:`deformation_map` -- Fig 3.6 (shear) / Fig 3.17 (Poiseuille) style maps of the surface
  deformation magnitude ``L_1`` over the Darcy number ``kappa0`` and the slip ``gamma`` (log axes),
  one panel per Poisson ratio, with dashed lines of constant ``gamma_tilde = gamma / sqrt(kappa0)``
  (10^-1 ... 10^3).  ``L_1`` is read off the computed surface displacement: shear
  ``u_r(1) = (5/4) L_1^s sin 2th cos ph`` (3.89), Poiseuille (on axis)
  ``u_r(1) = R0^-2 (7/16) L_1^p (5 cos^3 th - 3 cos th)`` + degree 1 (3.113).
* :func:`deformed_shapes` -- Fig 3.3/3.4/3.15 style cross sections (``y = 0``): velocity
  magnitude outside, total internal flux ``|q|`` (3.12) in the coating, undeformed (black) and
  deformed (red, ``alpha_i e_r + eps u``) surfaces.

Every function takes the output path and uses matplotlib's Agg backend.  Parameter sets in the
Darcy-coating breakdown regime (only possible with a cell, alpha0 > 0) are masked in the maps.
"""

from __future__ import annotations

import math
import sys
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from harmonic import unbounded as ub  # noqa: E402
from harmonic.exceptions import ModelBreakdownError, ModelBreakdownWarning  # noqa: E402

_TH = np.array([0.3, 0.7, 1.1, 1.9, 2.5])


def l1_shear(darcy: float, slip: float, poisson: float, alpha0: float = 0.0, which: str = "outer") -> float:
    """``L_i^s`` (3.89) from the computed displacement (least squares on the stated shape)."""
    s = ub.solve(ub.shear(), alpha0=alpha0, darcy=darcy, slip=slip, poisson=poisson)
    ph = np.full_like(_TH, 0.4)
    shape = 1.25 * np.sin(2 * _TH) * np.cos(ph)
    ur = s.surface_displacement(_TH, ph, which)
    return float(np.dot(ur, shape) / np.dot(shape, shape))


def l1_poiseuille(darcy: float, slip: float, poisson: float, alpha0: float = 0.0, R0: float = 2.0,
                  which: str = "outer") -> float:
    """``L_i^p`` (3.113) (on axis) from the computed displacement (fit on ``cos th``, ``5 cos^3 th - 3 cos th``)."""
    s = ub.solve(ub.poiseuille(R0), alpha0=alpha0, darcy=darcy, slip=slip, poisson=poisson)
    t = np.cos(_TH)
    A = np.stack([t, 5 * t**3 - 3 * t], 1)
    c = np.linalg.lstsq(A, s.surface_displacement(_TH, 0 * _TH, which), rcond=None)[0]
    return float(c[1] * R0**2 * 16 / 7)


def deformation_map(path, flow: str = "shear", *, nus=(0.0, 0.25, 0.5), alpha0: float = 0.0,
                    kappa_range=(1e-4, 1.0), gamma_range=(1e-2, 1e3), n: int = 41) -> Path:
    """Fig 3.6 (``flow="shear"``) / Fig 3.17 (``flow="poiseuille"``): contour maps of ``L_1``."""
    if flow not in ("shear", "poiseuille"):
        raise ValueError(f"flow must be 'shear' or 'poiseuille', got {flow!r}")
    fn = l1_shear if flow == "shear" else l1_poiseuille
    K = np.logspace(math.log10(kappa_range[0]), math.log10(kappa_range[1]), n)
    G = np.logspace(math.log10(gamma_range[0]), math.log10(gamma_range[1]), n)
    fig, axes = plt.subplots(1, len(nus), figsize=(4.2 * len(nus), 3.8), constrained_layout=True)
    axes = np.atleast_1d(axes)
    for ax, nu in zip(axes, nus):
        L = np.full((n, n), np.nan)
        for i, g in enumerate(G):
            for j, k in enumerate(K):
                with warnings.catch_warnings():
                    warnings.simplefilter("error", ModelBreakdownWarning)
                    try:
                        L[i, j] = fn(k, g, nu, alpha0)
                    except (ModelBreakdownWarning, ModelBreakdownError):
                        pass
        cs = ax.contourf(K, G, L, levels=20, cmap="viridis")
        fig.colorbar(cs, ax=ax, label=r"$L_1$")
        for gt in 10.0 ** np.arange(-1, 4):
            ax.plot(K, gt * np.sqrt(K), "k--", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(K[0], K[-1])
        ax.set_ylim(G[0], G[-1])
        ax.set_xlabel(r"$\tilde\kappa_0$")
        ax.set_ylabel(r"$\gamma$")
        ax.set_title(rf"$\nu = {nu:g}$")
    fig.suptitle(("shear (Fig 3.6)" if flow == "shear" else "Poiseuille (Fig 3.17)")
                 + rf", $\alpha_0 = {alpha0:g}$; dashed: $\tilde\gamma = 10^{{-1}} \ldots 10^3$")
    path = Path(path)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)
    return path


def deformed_shapes(path, flow: str = "shear", *, cases=((1e-3, 100.0), (1e-3, 0.01), (1e-1, 100.0), (1e-1, 0.01)),
                    alpha0: float = 0.0, poisson: float = 0.25, eps: float = 0.1, R0: float = 2.0,
                    beta: float = 0.0, n: int = 121) -> Path:
    """Cross sections ``y = 0`` for several ``(kappa0, gamma)``: ``|v|`` outside, ``|q|`` in the coating,
    undeformed (black) and deformed (red) surfaces with amplitude ``eps`` (Figs 3.3, 3.4, 3.7, 3.15)."""
    bg = ub.shear() if flow == "shear" else ub.poiseuille(R0, beta)
    half = 2.0
    x = np.linspace(-half, half, n)
    Xg, Zg = np.meshgrid(x, x)
    P = np.stack([Xg, 0 * Xg, Zg], -1).reshape(-1, 3)
    r = np.linalg.norm(P, axis=1)
    fig, axes = plt.subplots(1, len(cases), figsize=(3.6 * len(cases), 3.6), constrained_layout=True)
    axes = np.atleast_1d(axes)
    th = np.linspace(0, 2 * np.pi, 361)
    for ax, (k, g) in zip(axes, cases):
        s = ub.solve(bg, alpha0=alpha0, darcy=k, slip=g, poisson=poisson)
        mag = np.full(len(P), np.nan)
        out = r >= 1.0
        mag[out] = np.linalg.norm(s.fluid_velocity(P[out]), axis=1)
        coat = (r < 1.0) & (r >= alpha0)
        mag[coat] = np.linalg.norm(s.total_flux(P[coat]), axis=1)
        cs = ax.contourf(Xg, Zg, mag.reshape(Xg.shape), levels=24, cmap="magma")
        # the x-z plane: theta in [0, pi] on phi = 0 (x > 0) and phi = pi (x < 0)
        thp = np.abs(np.where(th <= np.pi, th, 2 * np.pi - th))
        php = np.where(th <= np.pi, 0.0, np.pi)
        for which, a in (("outer", 1.0), ("inner", alpha0)):
            if a == 0.0:
                continue
            ax.plot(a * np.sin(th), a * np.cos(th), "k-", lw=0.8)
            pts = s.deformed_surface(thp, php, eps, which)
            ax.plot(pts[:, 0], pts[:, 2], "r-", lw=1.2)
        ax.set_aspect("equal")
        ax.set_xlabel("x")
        ax.set_ylabel("z")
        title = rf"$\tilde\kappa_0={k:g}$, $\gamma={g:g}$"
        if flow == "shear":
            title += "\n" + rf"$\Omega_y={s.rotation[1]:.3f}$"
        else:
            title += "\n" + rf"$V={s.velocity[2]:.3f}$"
        ax.set_title(title, fontsize=9)
        fig.colorbar(cs, ax=ax, shrink=0.8, label=r"$|v|$ outside, $|q|$ in the coating")
    fig.suptitle(("shear flow v = x e_z" if flow == "shear" else f"Poiseuille flow, R0 = {R0:g}, beta = {beta:g}")
                 + rf" (particle units): $\alpha_0 = {alpha0:g}$, $\nu = {poisson:g}$; undeformed (black), "
                 rf"deformed with $\varepsilon = {eps:g}$ (red)", fontsize=10)
    path = Path(path)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)
    return path


def main(outdir) -> list[Path]:
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    return [
        deformation_map(out / "fig3_6_L1_shear.png", "shear"),
        deformation_map(out / "fig3_17_L1_poiseuille.png", "poiseuille"),
        deformed_shapes(out / "fig3_4_shapes_shear.png", "shear"),
        deformed_shapes(out / "fig3_7_shapes_shear_cell.png", "shear", alpha0=0.5, eps=0.025),
        deformed_shapes(out / "fig3_15_shapes_poiseuille.png", "poiseuille", eps=0.2 * 4),
    ]


if __name__ == "__main__":  # pragma: no cover
    for p in main(sys.argv[1] if len(sys.argv) > 1 else "figures_ch3"):
        print(p)
