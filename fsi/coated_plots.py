"""Figures of the coated cell at finite deformation, from :mod:`fsi.coated_studies` data.

- :func:`velocity_departure` -- Fig 4.3a/b: ``V_FEM - V_MoR`` against gamma for several eps,
  and ``|V_FEM - V_MoR|`` against eps (log-log, slopes in the legend);
- :func:`mesh_convergence` -- Fig B.3: errors of V, p_c and A_r against the element count,
  per polynomial order;
- :func:`shapes` -- Fig 4.7: the deformed coating and cell beside the MoR's.

Each returns the matplotlib Figure and, given ``path``, writes a PNG.  (The CLI's
``tubeflow plot`` hook for these is left to the compare/ split.)
"""

from __future__ import annotations

import numpy as np

from .coated_studies import SEED_CELL, Curve, MeshStudy


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _cell_title(cell: dict) -> str:
    return (rf"$\alpha_1$={cell['alpha']:g}, $\alpha_0$={cell['alpha0']:g}, "
            rf"$\tilde\kappa_0$={cell['darcy']:.3g}, $\nu$={cell['poisson']:g}")


def _save(fig, path):
    if path is not None:
        fig.savefig(path, dpi=130, bbox_inches="tight")
    return fig


def velocity_departure(curves: list[Curve], cell: dict | None = None, path=None):
    """Fig 4.3: (a) ``V_FEM - V_MoR`` against gamma, one line per eps; (b) ``|V_FEM - V_MoR|``
    against eps, one line per gamma, with the fitted slopes."""
    plt = _plt()
    cell = SEED_CELL if cell is None else cell
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    eps_all = sorted({e for c in curves for e in c.values})
    for e in eps_all:
        g = [c.slip for c in curves if e in c.values]
        d = [c.departure()[c.values.index(e)] for c in curves if e in c.values]
        a.semilogx(g, d, "o-", label=rf"$\epsilon$={e:g}")
    a.set_xlabel(r"slip parameter $\gamma$")
    a.set_ylabel(r"$\mathcal{V}^{FEM} - \mathcal{V}^{MoR}$")
    a.set_title("(a) velocity change with deformation")
    a.legend(fontsize=8)
    for c in curves:
        b.loglog(c.values, np.abs(c.departure()), "o-", label=rf"$\gamma$={c.slip:.3g} (slope {c.slope():.2f})")
    b.set_xlabel(r"$\epsilon$")
    b.set_ylabel(r"$|\mathcal{V}^{FEM} - \mathcal{V}^{MoR}|$")
    b.set_title("(b) departure from the MoR")
    b.legend(fontsize=8)
    fig.suptitle("Coated cell, finite deformation vs MoR: " + _cell_title(cell))
    return _save(fig, path)


def mesh_convergence(studies: list[MeshStudy], cell: dict | None = None, path=None):
    """Fig B.3: |error| of V, p_c and A_r against the element count, per order and gamma (the
    reference the finest solve of each gamma), slopes in the legend."""
    plt = _plt()
    cell = SEED_CELL if cell is None else cell
    keys = (("V", r"$|\mathcal{V} - \mathcal{V}_{ref}|$"), ("cell_pressure", r"$|p_c - p_{c,ref}|$"),
            ("aspect_ratio", r"$|A_r - A_{r,ref}|$"))
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    markers = "osd^v"
    for ax, (key, label) in zip(axes, keys):
        for j, st in enumerate(studies):
            slopes = st.slopes(key)
            for k, (n, e) in st.errors(key).items():
                ok = e > 0
                ax.loglog(n[ok], e[ok], markers[j % len(markers)] + "-", color=f"C{k}",
                          label=rf"$\gamma$={st.slip:g}, P{k} ({slopes[k]:.1f})")
        ax.set_xlabel("number of elements")
        ax.set_ylabel(label)
        ax.legend(fontsize=7)
    eps = studies[0].eps if studies else float("nan")
    fig.suptitle(rf"Mesh and order convergence (B.3), $\epsilon$={eps:g}: " + _cell_title(cell))
    return _save(fig, path)


def shapes(curve: Curve, mor_shapes: dict, cell: dict | None = None, path=None):
    """Fig 4.7: the deformed coating (outer) and cell (inner) at each eps of ``curve`` (lines:
    FEM; dashed: MoR ``alpha_i e_r + eps u^(0)``; thin black: undeformed)."""
    plt = _plt()
    cell = SEED_CELL if cell is None else cell
    n = len(curve.values)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.4), squeeze=False)
    t = np.linspace(0, np.pi, 200)
    for ax, e, (outer, inner) in zip(axes[0], curve.values, curve.surfaces):
        for r in (cell["alpha"], cell["alpha0"]):
            ax.plot(r * np.cos(t), r * np.sin(t), "k-", lw=0.6)
        ax.plot(outer.z, outer.rho, "C0-", label="FEM coating")
        if inner is not None:
            ax.plot(inner.z, inner.rho, "C1-", label="FEM cell")
        (zo, ro), (zi, ri) = mor_shapes[e]
        ax.plot(zo, ro, "C0--", label="MoR coating")
        ax.plot(zi, ri, "C1--", label="MoR cell")
        ax.set_aspect("equal")
        ax.set_xlabel("z")
        ax.set_ylabel(r"$\rho$")
        ax.set_title(rf"$\epsilon$={e:g}")
    axes[0][0].legend(fontsize=7, loc="lower center")
    fig.suptitle(rf"Coated cell shapes, $\gamma$={curve.slip:g}: " + _cell_title(cell))
    return _save(fig, path)
