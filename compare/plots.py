"""Thesis-style figures (Chapter 2 and the comparison report), written as PNG files."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from harmonic import validate  # noqa: E402
from harmonic.exceptions import ParameterError  # noqa: E402

SEED_FORCES = (-107.7, -39.3, 31.0)          # Figs 2.9-2.10 at alpha = 0.6
SEED_STREAM_FORCES = (-107.7, -39.3, 100.3)  # Fig 2.11


def _solve(alpha: float, force: float, tol: float):
    from mor import solve

    return solve(alpha, force, tol=tol)


def _save(fig, path: str) -> None:
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)


def num(x: float, digits: int = 3) -> str:
    """``x`` with ``digits`` decimals, never a negative zero ("V=-0.000")."""
    text = f"{x:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def deformation(path: str, alpha: float = 0.6, forces: Sequence[float] = (0.0,),
                eps: Sequence[float] = (0.08, 0.2, 0.4), tol: float = 1e-8) -> None:
    """Deformed surfaces ``alpha e_r + eps u^(0)`` (Fig 2.5 / 2.8 style), one panel per force."""
    forces = list(forces)
    fig, axes = plt.subplots(1, len(forces), figsize=(4.2 * len(forces), 4.2), squeeze=False)
    th = np.linspace(0, 2 * np.pi, 721)
    thp = np.abs(np.angle(np.exp(1j * th)))     # polar angle in [0, pi]
    side = np.where(np.sin(th) >= 0, 1.0, -1.0)
    for ax, f in zip(axes[0], forces):
        s = _solve(alpha, f, tol)
        ax.plot(alpha * np.cos(th), alpha * np.sin(th), "k-", lw=1.2, label="undeformed")
        for e in eps:
            rho, z = s.deformed_surface(thp, e, warn=False)
            ind = s.validity(e)
            ax.plot(z, side * rho, lw=1.4,
                    label=f"eps={e:g} (eps d^-5/2={ind['eps_delta_m52']:.2g})")
        ax.set_aspect("equal")
        ax.set_title(f"alpha={alpha:g}, f={f:g}, V={num(s.V)}")
        ax.set_xlabel("z")
        ax.set_ylabel("rho")
        ax.axhline(1, color="0.5", lw=2)
        ax.axhline(-1, color="0.5", lw=2)
        ax.set_ylim(-1.05, 1.05)
        ax.legend(fontsize=7, loc="lower right")
    _save(fig, path)


def streamlines(path: str, alpha: float = 0.6, forces: Sequence[float] = SEED_STREAM_FORCES,
                order: int = 0, frame: str = "lab", tol: float = 1e-8, nz: int = 241, nr: int = 81) -> None:
    """Streamlines (contours of the stream function) with the solid shear stress inside
    the particle (Fig 2.11 style), one panel per force, one colour scale for the stress."""
    forces = list(forces)
    fig, axes = plt.subplots(len(forces), 1, figsize=(8, 2.9 * len(forces)), squeeze=False, constrained_layout=True)
    z = np.linspace(-2.5, 2.5, nz)
    rho = np.linspace(0.0, 1.0, nr)
    R, Z = np.meshgrid(rho, z, indexing="ij")
    r_in = np.linspace(1e-3, alpha, 40)
    t_in = np.linspace(0, np.pi, 90)
    Rr, Tt = np.meshgrid(r_in, t_in)
    sols = [_solve(alpha, f, tol) for f in forces]
    stresses = [s.deformation.stress(Rr, Tt)["rt"] for s in sols]
    vmax = max(float(np.abs(st).max()) for st in stresses)
    for ax, f, s, st in zip(axes[:, 0], forces, sols, stresses):
        fl = s.fields(rho, z, frame=frame, order=order, grid=True)
        psi = fl["psi"]
        levels = np.linspace(np.nanmin(psi), np.nanmax(psi), 25)
        for sign in (1, -1):
            ax.contour(Z, sign * R, psi, levels=levels, colors="k", linewidths=0.7)
        for sign in (1, -1):    # sigma_rtheta is odd about the axis in the meridian plane
            m = ax.pcolormesh(Rr * np.cos(Tt), sign * Rr * np.sin(Tt), sign * st, cmap="RdBu_r",
                              vmin=-vmax, vmax=vmax, shading="gouraud")
        ax.set_aspect("equal")
        ax.set_title(f"f = {f:g}, V = {num(s.V)}", fontsize=9)
        ax.set_ylabel("rho")
        ax.axhline(1, color="0.5", lw=2)
        ax.axhline(-1, color="0.5", lw=2)
    axes[-1, 0].set_xlabel("z")
    fig.colorbar(m, ax=axes[:, 0], shrink=0.6, label="solid shear stress sigma_rtheta (mu V0/rho0)")
    fig.suptitle(f"streamlines ({'leading order' if order == 0 else 'first-order correction'}, {frame} frame), "
                 f"alpha = {alpha:g}", fontsize=10)
    _save(fig, path)


def phase(path: str, alphas: Sequence[float] | None = None, eps: float = 0.1, tol: float = 1e-8,
          insets: Sequence[tuple[float, float]] = ((0.6, -107.7), (0.6, -39.3), (0.6, 31.0))) -> None:
    """Deformation phase diagram f vs alpha (Fig 2.9): the critical force ``f*(alpha)`` with
    ``u_r(alpha, 0) = 0``; above it the particle is a rightward bullet."""
    alphas = np.linspace(0.25, 0.9, 27) if alphas is None else np.asarray(alphas, float)
    fstar = np.array([_solve(a, 0.0, tol).critical_force() for a in alphas])
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    lo, hi = 1.15 * min(fstar.min(), -120.0), 150.0
    ax.fill_between(alphas, fstar, hi, color="tab:red", alpha=0.12, label="u_r(alpha,0) > 0 (right bullet)")
    ax.fill_between(alphas, lo, fstar, color="tab:blue", alpha=0.12, label="u_r(alpha,0) < 0 (left bullet)")
    ax.plot(alphas, fstar, "g-", lw=2, label="f*(alpha)")
    th = np.linspace(0, np.pi, 181)
    ax.set_ylim(lo, hi)
    for i, (a, f) in enumerate(insets):
        s = _solve(a, f, tol)
        rho, z = s.deformed_surface(th, eps, warn=False)
        ax.plot(a, f, "ro", ms=4)
        # inset with equal aspect next to its point (Fig 2.9's bullet shapes)
        x0 = 0.03 + 0.3 * i
        sub = ax.inset_axes([x0, 0.66, 0.2, 0.25])
        sub.plot(z, rho, "k-", z, -rho, "k-", lw=1)
        sub.plot(a * np.cos(th), a * np.sin(th), "0.6", a * np.cos(th), -a * np.sin(th), "0.6", lw=0.6)
        sub.set_aspect("equal")
        sub.set_xticks([])
        sub.set_yticks([])
        sub.text(0.5, -0.04, f"f = {f:g}", transform=sub.transAxes, ha="center", va="top", fontsize=7)
        ax.annotate("", xy=(a, f), xytext=(x0 + 0.1, 0.66), textcoords="axes fraction",
                    arrowprops={"arrowstyle": "-", "color": "r", "lw": 0.5})
    ax.set_xlabel("alpha (sphere radius / tube radius)")
    ax.set_ylabel("body force f (mu V0/rho0^2)")
    ax.set_ylim(lo, hi)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(f"phase diagram of the critical force (Fig 2.9); insets: shapes at eps = {eps:g}", fontsize=10,
                 pad=8)
    _save(fig, path)


def stress(path: str, alpha: float = 0.6, forces: Sequence[float] = SEED_FORCES, tol: float = 1e-8) -> None:
    """Solid shear stress ``sigma_rtheta`` in the bulk (Fig 2.10): maps for each force and the
    min/max over the bulk against the particle velocity."""
    forces = list(forces)
    fig = plt.figure(figsize=(4 * (len(forces) + 1), 3.9), constrained_layout=True)
    r = np.linspace(1e-3, alpha, 50)
    t = np.linspace(0, np.pi, 120)
    Rr, Tt = np.meshgrid(r, t)
    for i, f in enumerate(forces):
        ax = fig.add_subplot(1, len(forces) + 1, i + 2)
        s = _solve(alpha, f, tol)
        st = s.deformation.stress(Rr, Tt)["rt"]
        vmax = np.abs(st).max()
        for sign in (1, -1):
            m = ax.pcolormesh(Rr * np.cos(Tt), sign * Rr * np.sin(Tt), sign * st, cmap="RdBu_r",
                              vmin=-vmax, vmax=vmax, shading="gouraud")
        fig.colorbar(m, ax=ax, shrink=0.8, label="sigma_rtheta (mu V0/rho0)")
        ax.set_aspect("equal")
        ax.set_xlabel("z")
        ax.set_ylabel("rho")
        ax.set_title(f"f = {f:g}, V = {num(s.V)}", fontsize=9)
    ax = fig.add_subplot(1, len(forces) + 1, 1)
    fs = np.linspace(min(forces) - 20, max(forces) + 20, 25)
    base = _solve(alpha, 0.0, tol)
    Vs, mins, maxs = [], [], []
    for f in fs:
        s = _solve(alpha, f, tol)
        st = s.deformation.stress(Rr, Tt)["rt"]
        Vs.append(s.V)
        mins.append(st.min())
        maxs.append(st.max())
    ax.fill_between(Vs, mins, maxs, color="0.8")
    ax.plot(Vs, maxs, "r-", label="largest")
    ax.plot(Vs, mins, "b-", label="smallest")
    ax.set_xlabel("V")
    ax.set_ylabel("sigma_rtheta in the upper half (mu V0/rho0)")
    ax.legend(fontsize=8)
    ax.set_title(f"alpha = {alpha:g}, D/K = {base.V_hat:.3f}; f from {fs[0]:g} to {fs[-1]:g}", fontsize=9)
    _save(fig, path)


def cli_plot(kind: str, path: str, *, alpha: float, forces, eps, order: int, frame: str, tol: float,
             alpha0: float = 0.4, darcy: float | None = None, slip: float | None = None) -> None:
    """Dispatch of ``tubeflow plot KIND -o FILE``.  The coated families (slip, pressure-drop,
    cell-deformation) sweep the slip and draw one curve per Darcy number (``darcy``: that one
    curve); ``slip`` fixes the slip of the single-cell figures (geometry, coated-shape)."""
    alpha = validate.interval("alpha", alpha, 0.0, 1.0)
    if not str(path).lower().endswith(".png"):
        raise ParameterError(f"output must be a .png file, got {path!r}")
    coated = {"slip": "slip_sweep", "pressure-drop": "pressure_drop", "cell-deformation": "cell_deformation",
              "geometry": "geometry", "coated-shape": "shapes"}
    if kind in coated:
        from harmonic.coating import CoatedSphere

        from . import plots_coated as pc

        one_darcy = 10**-2.5 if darcy is None else darcy
        one_slip = 1.0 if slip is None else slip
        CoatedSphere(alpha, alpha0, one_darcy, one_slip)          # validates the parameters
        if kind == "geometry":
            pc.geometry(path, darcy=one_darcy, slip=one_slip)
        elif kind == "coated-shape":
            pc.shapes(path, alpha, alpha0, one_darcy, one_slip, eps or (0.03, 0.06, 0.09))
        else:
            if slip is not None:
                raise ParameterError(f"slip: plot {kind} sweeps the slip gamma (its horizontal axis); "
                                     "give --darcy for one curve, or use plot geometry/coated-shape for one slip")
            family = pc.DARCY if darcy is None else (darcy,)
            getattr(pc, coated[kind])(path, alpha, alpha0, darcies=family)
        return
    for name, v in (("darcy", darcy), ("slip", slip)):
        if v is not None:
            raise ParameterError(f"{name}: plot {kind} is the rigid/elastic particle's (the coated figures: "
                                 "slip, pressure-drop, cell-deformation, geometry, coated-shape)")
    if kind == "deformation":
        deformation(path, alpha, forces or (0.0,), eps or (0.08, 0.2, 0.4), tol)
    elif kind == "streamlines":
        streamlines(path, alpha, forces or SEED_STREAM_FORCES, order, frame, tol)
    elif kind == "phase":
        phase(path, eps=(eps or [0.1])[0], tol=tol)
    elif kind == "stress":
        stress(path, alpha, forces or SEED_FORCES, tol)
    else:  # pragma: no cover - argparse restricts the choices
        raise ParameterError(f"unknown plot kind {kind!r}")
