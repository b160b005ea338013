"""The main job's deformability-cytometry section: tubeflow's linear table against dclab's.

Computed by :func:`section` for :mod:`compare.report` (its checks join the report's; its lines go
before the figures): the
100 x 100 (alpha, E) table of the standard RT-DC channel (20 um square, 0.04 uL/s, 15 mPa s)
and its cost, the inverse round trip, and -- when dclab is installed (the ``test`` extra) --
the agreement with Mietke's LE-2D-ana-18 under both velocity conventions, the round trip
through dclab's own interpolation of our table, and the map of where the linear theory
departs from the finite-element LE-2D-FEM-19 by more than 1 % in E beside tubeflow's
small-strain indicators (2.34), (2.37).  Figure ``cytometry.png``.
"""

from __future__ import annotations

import importlib.util
import json
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

FIGURE = "cytometry.png"


def _round_trip(table, model, n: int, seed: int = 5) -> dict:
    from cytometry.inverse import Inverse
    from harmonic import contour

    ch = table.channel
    rng = np.random.default_rng(seed)
    a = rng.uniform(table.alpha[0] + 0.02, table.alpha[-1] - 0.05, n)
    E = np.exp(rng.uniform(np.log(table.young[0]) + 0.1, np.log(table.young[-1]) - 0.1, n))
    pts = []
    for ai, Ei in zip(a, E):
        sh = model.shapes(float(ai), ch.eps(Ei), tol=1e-10)
        if not contour.simple(sh.z, sh.rho)[0] or sh.rho.max() >= 1:
            continue
        f = contour.features(sh.z, sh.rho, quadrature="spectral")
        pts.append((Ei, float(f.area_convex[0]) * ch.radius**2, float(f.deformation_convex[0]), bool(f.convex[0])))
    pts = np.array(pts)
    inv = Inverse(table)
    r = inv.many(pts[:, 1], pts[:, 2])
    err = np.abs(r["young"] / pts[:, 0] - 1)
    inv(pts[0, 1], pts[0, 2], warn=False)          # warm
    t0 = time.perf_counter()
    for k in range(20):
        inv(pts[k % len(pts), 1], pts[k % len(pts), 2], warn=False)
    query = (time.perf_counter() - t0) / 20
    convex = pts[:, 3] == 1
    return {"points": int(len(pts)), "max_error_convex": float(np.max(err[convex])),
            "max_error_nonconvex": float(np.max(err[~convex])) if (~convex).any() else None,
            "bound_holds": float(np.mean((err <= r["interpolation_error"]) | (err < 1e-6))),
            "query_s": query, "pts": pts}


def _dclab_part(table, pts) -> dict:
    from dclab.features.emodulus import get_emodulus

    from cytometry import dclabfmt, models, validation

    with tempfile.TemporaryDirectory() as tmp:
        path = dclabfmt.write_lut(table, Path(tmp) / "lut.txt")
        E = get_emodulus(area_um=pts[:, 1] * 1e12, deform=pts[:, 2], medium=15.0, channel_width=20.0,
                         flow_rate=0.04, px_um=0, temperature=None, visc_model=None, lut_data=str(path))
    rel = E * 1e3 / pts[:, 0] - 1
    coarse = {"alpha": (0.08, 0.92, 40), "young": (700.0, 16e3, 30)}
    return {"dclab_round_trip_max": float(np.nanmax(np.abs(rel))), "dclab_round_trip_nan": int(np.isnan(rel).sum()),
            "ana": validation.against_ana18(validation.reference_table("square-peak")),
            "ana_cyl": validation.against_ana18(validation.reference_table("cylinder-centreline", **coarse)),
            "fem": validation.against_fem19(validation.reference_table("cylinder-centreline",
                                                                       **validation.FEM19_GRID)),
            "finite": validation.finite_against_fem19(summary=True) if models.finite_solver() else None}


def _figure(path: Path, table, extra: dict | None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cytometry.table import isoelastics

    fig, ax = plt.subplots(1, 2, figsize=(13, 5.4))
    ana_E = np.unique(extra["ana"]["emodulus_kPa"])[::2] * 1e3 if extra else np.array([1.0, 2.0, 3.0, 5.0, 12.0]) * 1e3
    for E, line in zip(ana_E, isoelastics(table, ana_E)):
        ax[0].plot(line[:, 0] * 1e12, line[:, 1], "-", lw=1.2, label=f"tubeflow $E$ = {E / 1e3:.3g} kPa")
    if extra:
        ana = extra["ana"]
        for E in ana_E:
            s = np.isclose(ana["emodulus_kPa"], E / 1e3)
            ax[0].plot(ana["area_um"][s], ana["deform_ana"][s], "k.", ms=2.5)
        ax[0].plot([], [], "k.", label=f"LE-2D-ana-18 (max diff {100 * ana['max_abs']:.2f} %)")
    ax[0].set(xlabel=r"convex area $A$ ($\mu$m$^2$)", ylabel=r"deformation $1 - 2\sqrt{\pi A}/P$",
              xlim=(0, 300), ylim=(0, 0.035),
              title="Isoelastics: 20 $\\mu$m square, Q = 0.04 $\\mu$L/s, $\\eta$ = 15 mPa s, square-peak $V_0$")
    ax[0].legend(fontsize=7, loc="upper left")
    from matplotlib.lines import Line2D

    handles = []
    if extra:
        fem = extra["fem"]
        s = fem["fem"]
        big = np.abs(fem["departure"]) > 0.01
        ax[1].scatter(fem["area_um"][s & ~big], fem["deform"][s & ~big], s=2, c="tab:blue")
        ax[1].scatter(fem["area_um"][s & big], fem["deform"][s & big], s=2, c="tab:orange")
        handles += [Line2D([], [], ls="", marker="o", color="tab:blue", label="linear-theory $E$ within 1 % of FEM"),
                    Line2D([], [], ls="", marker="o", color="tab:orange", label="departs by more than 1 %")]
        title = "Linear theory vs LE-2D-FEM-19\n" + r"(cylinder-centreline $V_0$, deformation $\geq$ 0.005)"
    else:
        ax[1].text(0.5, 0.5, "dclab not installed: no LE-2D-FEM-19 map", ha="center", transform=ax[1].transAxes)
        title = "Small-strain indicators of the table"
    A, D = table.area * 1e12, table.deform
    ind = np.maximum(*table.indicators.values())
    shades = {0.3: "k", 1.0: "0.35", 3.0: "0.65"}
    ax[1].contour(A, D, ind, levels=list(shades), colors=list(shades.values()), linewidths=1.5)
    handles += [Line2D([], [], color=c, lw=1.5, label=f"small-strain indicator = {v:g}") for v, c in shades.items()]
    ax[1].set(xlabel=r"convex area $A$ ($\mu$m$^2$)", ylabel=r"deformation $1 - 2\sqrt{\pi A}/P$", xlim=(0, 300),
              ylim=(0, 0.2),
              title=title + "\nindicator: max((2.34) $\\epsilon\\delta^{-5/2}$, (2.37) $\\epsilon\\alpha$)")
    ax[1].legend(handles=handles, fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def section(folder: Path, quick: bool = False, progress: bool = True) -> tuple[list, list[str]]:
    """Compute the section, write its figure and ``cytometry.json`` into ``folder``; return its
    cross-checks (:class:`compare.report_checks.Check`) and its markdown lines."""
    import sys

    from cytometry.channel import Channel
    from cytometry.models import LinearModel
    from cytometry.table import compute

    from .report import _sanitize
    from .report_checks import Check

    if progress:
        print("tubeflow compare: cytometry tables ...", file=sys.stderr)
    folder = Path(folder)
    ch = Channel.from_user_units(width_um=20, flow_rate_ul_s=0.04, viscosity_mpa_s=15)
    model = LinearModel()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        n = 24 if quick else 100
        table = compute(model, ch, alpha=(0.1, 0.9, n), young=(300.0, 30e3, n))   # 100 x 100 (full)
        rt = _round_trip(table, model, 12 if quick else 150)
        have = importlib.util.find_spec("dclab") is not None
        extra = _dclab_part(table, rt["pts"]) if have and not quick else None
    _figure(folder / FIGURE, table, extra)
    meta = table.meta()
    tol_rt = 1e-2 if quick else 1e-4           # the quick run's 24 x 24 table interpolates coarsely
    checks = [Check("cytometry: inverse round trip (convex shapes)", rt["max_error_convex"] <= tol_rt,
                    rt["max_error_convex"], tol_rt, f"{rt['points']} random cells, spline inverse, {n} x {n} table")]
    lines = ["", "## Deformability cytometry (linear theory, dclab's formats)", "",
             f"Table {n} x {n} (alpha 0.1-0.9, E 0.3-30 kPa) of the 20 um square channel at 0.04 uL/s, "
             f"15 mPa s (equivalent radius {ch.radius * 1e6:.4f} um, V0 = {ch.speed:.5f} m/s, square-peak): "
             f"{table.elapsed_s:.2f} s; {meta['validity']['physical_points']} physical points, "
             f"{meta['validity']['beyond_threshold']} beyond the small-strain indicators.",
             f"Inverse (warm) {1e3 * rt['query_s']:.2f} ms per query; round trip E -> (A, D) -> E over "
             f"{rt['points']} random cells: max error {rt['max_error_convex']:.1e} (convex shapes), "
             f"{(rt['max_error_nonconvex'] or 0):.1e} (non-convex); the interpolation bound holds for "
             f"{100 * rt['bound_holds']:.0f} %."]
    payload = {"table": meta, "elapsed_s": table.elapsed_s,
               "round_trip": {k: v for k, v in rt.items() if k != "pts"}}
    if extra:
        more_checks, more_lines, more_payload = _comparisons(extra, ch)
        checks += more_checks
        lines += more_lines
        payload.update(more_payload)
    elif quick:
        lines.append("Quick run: the comparisons with dclab's LE-2D-ana-18 and LE-2D-FEM-19 run in the full job.")
    else:
        lines.append("dclab is not installed (pip install 'tubeflow[test]'): the comparisons with "
                     "LE-2D-ana-18 and LE-2D-FEM-19 are skipped.")
    lines += ["", f"![{FIGURE}]({FIGURE})", ""]
    (folder / "cytometry.json").write_text(json.dumps(_sanitize(payload), indent=1, allow_nan=False))
    return checks, lines


def _comparisons(extra: dict, ch) -> tuple[list, list[str], dict]:
    """The checks, report lines and JSON of the comparisons with dclab's LE-2D-ana-18 and
    LE-2D-FEM-19 (and dclab's own interpolation of our table)."""
    from .report_checks import Check

    checks: list = []
    lines: list[str] = []
    payload: dict = {}
    ana, cyl, fem = extra["ana"], extra["ana_cyl"], extra["fem"]
    checks += [Check("cytometry: LE-2D-ana-18 deformation (square-peak V0)", ana["max_abs"] <= 5e-3,
                     ana["max_abs"], 5e-3, f"{ana['points']} points, median {ana['median']:+.1e}"),
               Check("cytometry: round trip through dclab's interpolation", extra["dclab_round_trip_max"] <= 5e-3,
                     extra["dclab_round_trip_max"], 5e-3, "get_emodulus(lut_data=our table)")]
    c = fem["confusion"]
    lines += [f"LE-2D-ana-18 (Mietke): deformation at the same (area, E) agrees within "
              f"{100 * ana['max_abs']:.2f} % (median {100 * ana['median']:+.3f} %) with the square duct's "
              f"peak speed as V0; with the equivalent cylinder's 2Q/(pi R^2) it is "
              f"{100 * cyl['median']:+.2f} % higher everywhere -- the definition: D ~ V0^2 and "
              f"(u_max / (2Q/pi R^2))^2 = {ch.record()['peak_ratio'] ** 2:.4f}.",
              f"dclab's get_emodulus on our table reproduces E within {100 * extra['dclab_round_trip_max']:.2f} %.",
              f"LE-2D-FEM-19 (finite elements; its simulated points follow the cylinder-centreline V0, "
              f"D >= 0.005): the linear E departs by more than 1 % at {fem['beyond_1pc']} of "
              f"{fem['fem_points']} points; flagged by an indicator > 0.3: {c['departs_flagged']} of those, "
              f"not flagged {c['departs_not_flagged']}; within 1 % but flagged {c['agrees_flagged']}.", "",
              "| indicator max((2.34), (2.37)) | points | median abs departure | beyond 1 % |",
              "|---|---|---|---|"]
    lines += [f"| {b['indicator'][0]:g} - {b['indicator'][1]:g} | {b['points']} | "
              f"{100 * b['median_abs_departure']:.2f} % | {100 * b['fraction_beyond_1pc']:.0f} % |"
              for b in fem["bands"]]
    payload["ana18"] = {k: v for k, v in ana.items() if not isinstance(v, np.ndarray)}
    payload["ana18_cylinder"] = {k: v for k, v in cyl.items() if not isinstance(v, np.ndarray)}
    payload["fem19"] = {k: v for k, v in fem.items() if not isinstance(v, np.ndarray)}
    if extra["finite"]:                     # the finite model (cytometry-finite's hook)
        lines.insert(-(len(fem["bands"]) + 3), extra["finite"]["summary"])
        payload["fem19_finite"] = {k: v.tolist() if isinstance(v, np.ndarray) else v
                                   for k, v in extra["finite"].items()}
    payload["dclab_round_trip_max"] = extra["dclab_round_trip_max"]
    return checks, lines, payload
