"""The main job's finite-deformation section (:mod:`fsi`: both routes, the coated cell).

Computed by :func:`section` for :mod:`compare.report` (its checks join the report's; its lines
go before the figures; ``fsi.json``, ``fsi_departure.png`` and ``fsi_speed_accuracy.png`` in the
report folder):

- one point (alpha = 0.6, eps = 0.1, Poiseuille, f = 0) by route A (``ale``, the seed's ALE
  model) and route B (``coupled``, bie + FE): V and the surface, their agreement against the
  sum of their own estimates;
- the O(eps^2) departure from the MoR: route B along eps = 0.0125 ... 0.1 (one warm-started
  chain), ``|V - V^(0)|`` and the surface's distance from ``alpha e_r + eps u^(0)``, the
  observed order between successive eps (2 when V^(1) = 0 and the MoR's u^(0) are right);
- the second-order velocity ``V^(2) ~ lim (V - V^(0))/eps^2`` (Richardson over eps = 0.05, 0.1,
  route B) at alpha = 0.5, 0.6, 0.7, and where it changes sign (the seed, Fig 2.4a: V falls
  with eps for alpha <= 0.6 and rises near contact);
- the coated cell (alpha1 = 0.6, alpha0 = 0.4, kappa0 = 10^-5/2, gamma = 1) at eps = 0.0125 ... 0.05
  by route A beside the coated MoR: V, p_c, both surfaces, the observed order of V's departure;
- the speed-accuracy trade of both routes at the first point: each route over a short ladder of
  resolutions, its error against the *other* route's finest answer and its warm wall time.

Nothing is cached: every number is solved in the run (measured: 33 s at a load average of 4 on
the two cores, 95 s at 8; the report states the section's own time).
"""

from __future__ import annotations

import json
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

FIGURE = "fsi_departure.png"
TRADE_FIGURE = "fsi_speed_accuracy.png"
POINT = dict(alpha=0.6, eps=0.1)
DEPARTURE_EPS = (0.0125, 0.025, 0.05, 0.1)
V2_ALPHAS = (0.5, 0.6, 0.7)
COATED = dict(alpha=0.6, alpha0=0.4, darcy=10**-2.5, slip=1.0)
COATED_EPS = (0.0125, 0.025, 0.05)


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def _orders(eps, d) -> list[float]:
    """Observed orders ``log(d_i+1 / d_i) / log(eps_i+1 / eps_i)`` between successive eps."""
    eps, d = np.asarray(eps, float), np.abs(np.asarray(d, float))
    return [float(np.log(d[i + 1] / d[i]) / np.log(eps[i + 1] / eps[i])) for i in range(len(eps) - 1)]


def _surface_gap(a, b) -> float:
    """Largest distance between two routes' surfaces at the same reference angles (by their
    cosine/sine series at route A's angles)."""
    from fsi.features import interpolate

    z, rho = interpolate(b.surface.z, b.surface.rho, a.surface.theta)
    return float(np.max(np.hypot(a.surface.z - z, a.surface.rho - rho)))


def _point(quick: bool) -> tuple[dict, dict]:
    """The first point by both routes, and the speed-accuracy ladders."""
    import fsi
    from fsi.coupled import Resolution as CoupledResolution
    from fsi.mesh import resolution_for
    from harmonic.exceptions import TubeflowError

    a, e = POINT["alpha"], POINT["eps"]
    B, tB = _timed(lambda: fsi.solve(a, e, route="coupled", tol=1e-6))
    A, tA = _timed(lambda: fsi.solve(a, e, route="ale", tol=1e-4))
    point = {"alpha": a, "eps": e, "V_ale": A.V, "V_coupled": B.V, "V0": B.prediction.V,
             "estimate_ale": A.error_estimate, "estimate_coupled": B.error_estimate,
             "surface_error_ale": A.surface_error, "surface_error_coupled": B.surface_error,
             "dV": abs(A.V - B.V) / abs(B.V), "dx": _surface_gap(A, B), "time_ale_s": tA, "time_coupled_s": tB,
             "order_ale": A.resolution["order"], "elements_ale": A.resolution["elements"]}
    trade: dict[str, list[dict]] = {"ale": [], "coupled": []}
    if not quick:
        base = resolution_for(1e-4, a, e)
        s3, t3 = _timed(lambda: fsi.solve(a, e, route="ale", resolution=base, estimate=False, allow_unconverged=True))
        trade["ale"].append({"setting": f"order {base.order}, no estimate", "V": s3.V, "error_estimate": math.nan,
                             "time_s": t3})
    trade["ale"].append({"setting": f"tol 1e-4 (order {A.resolution['order']:.0f}, estimate from one order less)",
                         "V": A.V, "error_estimate": A.error_estimate, "time_s": tA})
    ladder = [] if quick else [CoupledResolution(3, 0.8, 16, 0.2, 20.0), CoupledResolution(4, 0.6, 20, 0.25, 24.0)]
    for res in ladder:
        try:
            s, t = _timed(lambda res=res: fsi.solve(a, e, route="coupled", res=res, tol=1e-6, allow_unconverged=True))
        except TubeflowError as err:   # a coarse level that does not converge: said, not hidden
            trade["coupled"].append({"setting": f"order {res.order + 1}: {str(err).splitlines()[0][:60]}",
                                     "V": math.nan, "error_estimate": math.nan, "time_s": math.nan})
            continue
        trade["coupled"].append({"setting": f"order {res.order + 1}, {res.modes + 8} modes (checked one level "
                                 "coarser)", "V": s.V, "error_estimate": s.error_estimate, "time_s": t})
    r = B.resolution
    trade["coupled"].append({"setting": f"default (order {r['order']:.0f}, {r['modes']:.0f} modes)", "V": B.V,
                             "error_estimate": B.error_estimate, "time_s": tB})
    for route, other in (("ale", B), ("coupled", A)):
        for p in trade[route]:
            p["error"] = abs(p["V"] - other.V) / abs(other.V)
            p["reference_estimate"] = other.error_estimate
    return point, trade


def _departure(eps) -> dict:
    from .plots_fsi import eps_chain

    c = eps_chain(POINT["alpha"], eps, "coupled", tol=1e-6)
    return {"chain": c, "alpha": c.alpha, "eps": c.eps.tolist(), "dV": c.dV.tolist(), "dx": c.dx.tolist(),
            "estimates": [s.error_estimate for s in c.solutions], "order_V": _orders(c.eps, c.dV),
            "order_surface": _orders(c.eps, c.dx), "stopped": c.stopped}


def _second_order(alphas, known) -> dict:
    """V^(2)(alpha) by Richardson over eps = 0.05, 0.1 (d = (V - V0)/eps^2 = V2 + V3 eps + ...);
    ``known``: a chain already solved (the departure's), whose eps = 0.05, 0.1 points are reused."""
    from .plots_fsi import Chain, eps_chain

    rows = []
    for a in alphas:
        if a == known.alpha and {0.05, 0.1} <= set(known.eps):
            c = Chain(a, "coupled", 0.0, True, [s for s in known.solutions if s.eps in (0.05, 0.1)])
        else:
            c = eps_chain(a, (0.05, 0.1), "coupled", tol=1e-6)
        if len(c.solutions) < 2:
            rows.append({"alpha": a, "V2": math.nan, "stopped": c.stopped})
            continue
        d = c.dV / c.eps**2
        rows.append({"alpha": a, "V2": float(2 * d[0] - d[1]), "d_0.05": float(d[0]), "d_0.1": float(d[1])})
    v2 = [r["V2"] for r in rows]
    zero = math.nan
    for (a0, y0), (a1, y1) in zip(zip(alphas, v2), zip(alphas[1:], v2[1:])):
        if y0 * y1 < 0:
            zero = a0 - y0 * (a1 - a0) / (y1 - y0)
    return {"rows": rows, "sign_change_alpha": zero}


def _coated() -> dict:
    import fsi

    sols, times = [], []
    prev = None
    for e in COATED_EPS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            prev, t = _timed(lambda e=e, prev=prev: fsi.solve(COATED["alpha"], e, alpha0=COATED["alpha0"],
                                                              darcy=COATED["darcy"], slip=COATED["slip"], tol=1e-4,
                                                              start=prev))
        sols.append(prev)
        times.append(t)
    rows = [{"eps": s.eps, "V": s.V, "V_mor": s.prediction.V, "cell_pressure": s.cell_pressure,
             "cell_pressure_mor": s.prediction_cell_pressure, "estimate_V": s.error_estimate,
             "estimate_cell_pressure": s.estimates.get("cell_pressure", math.nan),
             **{f"departure_{k}": v for k, v in s.departures().items()},
             "aspect_ratio": s.aspect_ratio, "time_s": t} for s, t in zip(sols, times)]
    return {"cell": COATED, "rows": rows, "order_V": _orders(COATED_EPS, [r["V"] - r["V_mor"] for r in rows]),
            "order_cell_pressure": _orders(COATED_EPS, [r["cell_pressure"] - r["cell_pressure_mor"] for r in rows])}


def _departure_checks(dep: dict) -> list:
    from .report_checks import Check

    oV, oX = dep["order_V"][-1], dep["order_surface"][0]
    return [Check("fsi: V departs from the MoR like eps^2", abs(oV - 2) <= 0.1, abs(oV - 2), 0.1,
                  f"|observed order - 2|, order {oV:.3f} (eps {dep['eps'][-2]:g} -> {dep['eps'][-1]:g}, route B): "
                  "V^(1) = 0 independently of mor.first_order"),
            Check("fsi: surface departs from alpha + eps u0 like eps^2", abs(oX - 2) <= 0.1, abs(oX - 2), 0.1,
                  f"|observed order - 2|, order {oX:.3f} (eps {dep['eps'][0]:g} -> {dep['eps'][1]:g}, route B): "
                  "the MoR's u^(0) is the O(eps) shape")]


def _departure_lines(dep: dict) -> list[str]:
    lines = [f"**O(eps^2) departure from the MoR** (route B, alpha = {dep['alpha']:g}, f = 0, one warm-started "
             "chain in eps):", "",
             "| eps | V - V^(0) | surface departure | observed order V | observed order surface |",
             "|---|---|---|---|---|"]
    for i, e in enumerate(dep["eps"]):
        oV = f"{dep['order_V'][i - 1]:.3f}" if i else "-"
        oX = f"{dep['order_surface'][i - 1]:.3f}" if i else "-"
        lines.append(f"| {e:g} | {dep['dV'][i]:+.4e} | {dep['dx'][i]:.4e} | {oV} | {oX} |")
    return lines


def _figure(path: Path, dep: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    e = np.asarray(dep["eps"])
    fig, ax = plt.subplots(figsize=(5.2, 4.0), constrained_layout=True)
    ax.loglog(e, np.abs(dep["dV"]), "s-", label=r"$|\mathcal{V} - \mathcal{V}^{(0)}|$")
    ax.loglog(e, dep["dx"], "o-", label=r"$\max_\theta|\mathbf{x} - (\alpha\mathbf{e}_r + \epsilon\mathbf{u}^{(0)})|$")
    ref = np.abs(dep["dV"])[0] * (e / e[0]) ** 2
    ax.loglog(e, 0.5 * ref, "k:", label=r"slope 2 ($\epsilon^2$)")
    ax.set_xlabel(r"$\epsilon$")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xticks(e, [f"{x:g}" for x in e])
    ax.set_ylabel("departure from the leading order")
    ax.legend(fontsize=8)
    ax.set_title(rf"fsi route B vs the MoR, $\alpha$ = {dep['alpha']:g}, f = 0, Poiseuille", fontsize=9)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _trade_figure(path: Path, trade: dict, point: dict) -> None:
    """Error against the other route's finest answer vs warm time, both routes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.2, 4.0), constrained_layout=True)
    for route, mark in (("ale", "o-"), ("coupled", "s-")):
        pts = [p for p in trade[route] if math.isfinite(p["time_s"])]
        name = "route A (ale)" if route == "ale" else "route B (coupled)"
        ax.loglog([p["time_s"] for p in pts], [p["error"] for p in pts], mark,
                  label=f"{name}: error vs the other route's finest")
        est = [(p["time_s"], p["error_estimate"]) for p in pts if math.isfinite(p["error_estimate"])]
        if est:
            ax.loglog(*zip(*est), mark[0], mfc="none", ms=10, color=ax.lines[-1].get_color(), label="its own estimate")
    ax.set_xlabel("warm wall time (s)")
    ax.set_ylabel(r"relative error of $\mathcal{V}$")
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.2)
    ax.set_title(rf"Speed-accuracy, finite deformation: $\alpha$ = {point['alpha']:g}, $\epsilon$ = {point['eps']:g}, "
                 "f = 0", fontsize=9)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def section(folder: Path, quick: bool = False, progress: bool = True) -> tuple[list, list[str], list[str]]:
    """Compute the section, write ``fsi.json`` and its figure into ``folder``; return its
    cross-checks (:class:`compare.report_checks.Check`), its markdown lines and its figures."""
    from .report import _sanitize
    from .report_checks import Check

    if progress:
        print("tubeflow compare: finite deformation (fsi) ...", file=sys.stderr)
    t0 = time.perf_counter()
    folder = Path(folder)
    dep = _departure(DEPARTURE_EPS[1:] if quick else DEPARTURE_EPS)
    if quick:       # the smoke run: route B's departure alone (a few seconds)
        dep.pop("chain")
        elapsed = time.perf_counter() - t0
        _figure(folder / FIGURE, dep)
        return _departure_checks(dep), ["", "## Finite deformation (fsi)", "",
                                        f"Quick run ({elapsed:.1f} s): route B's departure from the MoR only.", ""] + \
            _departure_lines(dep), [FIGURE]
    point, trade = _point(quick)
    v2 = _second_order(V2_ALPHAS, dep.pop("chain"))
    coated = _coated()
    elapsed = time.perf_counter() - t0
    _figure(folder / FIGURE, dep)
    _trade_figure(folder / TRADE_FIGURE, trade, point)
    (folder / "fsi.json").write_text(json.dumps(_sanitize({"point": point, "speed_accuracy": trade, "departure": dep,
                                                           "second_order": v2, "coated": coated,
                                                           "elapsed_s": elapsed}), indent=1, allow_nan=False))
    allow = max(point["estimate_ale"] + point["estimate_coupled"], 1e-12)
    checks = [
        Check("fsi: route A = route B (V)", point["dV"] <= min(allow, 1e-6), point["dV"], min(allow, 1e-6),
              "alpha 0.6, eps 0.1: relative difference within the sum of the routes' estimates (and 1e-6)"),
        Check("fsi: route A = route B (surface)", point["dx"] <= 1e-5, point["dx"], 1e-5,
              "largest distance between the two routes' surfaces, tube radii"),
        *_departure_checks(dep),
        Check("fsi: V^(2) changes sign between alpha 0.5 and 0.7", math.isfinite(v2["sign_change_alpha"]),
              0.0 if math.isfinite(v2["sign_change_alpha"]) else 1.0, 0.0,
              f"V^(2) = 0 near alpha {v2['sign_change_alpha']:.3f} (fsi.studies, route A: 0.631; the seed: "
              "between 0.6 and 0.7)"),
        Check("fsi: coated V departs from the coated MoR like eps^2", abs(coated["order_V"][0] - 2) <= 0.15,
              abs(coated["order_V"][0] - 2), 0.15, f"|observed order - 2|, order {coated['order_V'][0]:.3f} (eps "
              f"{COATED_EPS[0]:g} -> {COATED_EPS[1]:g}, route A; {coated['order_V'][1]:.3f} from "
              f"{COATED_EPS[1]:g} to {COATED_EPS[2]:g}: the eps^3 term)"),
    ]
    lines = ["", "## Finite deformation (fsi: both routes, the coated cell)", "",
             f"Section time {elapsed:.1f} s (every solve in this run; route B = bie on the deformed shape + a "
             "neo-Hookean finite-element particle, route A = the seed's ALE finite-element model). Units as above; "
             "eps = mu V0/(mu_s rho0).", "",
             f"**One point, both routes** (alpha = {point['alpha']:g}, eps = {point['eps']:g}, f = 0):", "",
             "| route | V | own estimate (V, relative) | surface estimate | time (s) |", "|---|---|---|---|---|",
             f"| A (ale, tol 1e-4, order {point['order_ale']:.0f}, {point['elements_ale']:.0f} elements) | "
             f"{point['V_ale']:.10f} | {point['estimate_ale']:.1e} | {point['surface_error_ale']:.1e} | "
             f"{point['time_ale_s']:.1f} |",
             f"| B (coupled, tol 1e-6) | {point['V_coupled']:.10f} | {point['estimate_coupled']:.1e} | "
             f"{point['surface_error_coupled']:.1e} | {point['time_coupled_s']:.1f} |",
             f"| MoR V^(0) (leading order) | {point['V0']:.10f} | | | |", "",
             f"Agreement: V {point['dV']:.1e} (relative), surface {point['dx']:.1e} tube radii; the leading order "
             f"is {abs(point['V0'] - point['V_coupled']) / point['V_coupled']:.1e} off.", "",
             *_departure_lines(dep)]
    lines += ["", "**Second-order velocity** V^(2) = lim (V - V^(0))/eps^2 (route B, Richardson over eps = 0.05, "
              "0.1):", "", "| alpha | V^(2) |", "|---|---|"]
    lines += [f"| {r['alpha']:g} | {r['V2']:+.4e} |" for r in v2["rows"]]
    lines += ["", f"V^(2) changes sign near alpha = {v2['sign_change_alpha']:.3f} (linear interpolation; route A's "
              "fsi.studies: 0.631): V falls with eps below it and rises above, as the seed's Fig 2.4a.", "",
              "**Coated cell** (alpha1 = 0.6, alpha0 = 0.4, kappa0 = 10^-5/2, gamma = 1, route A, warm-started in "
              "eps) beside the coated MoR:", "",
              "| eps | V | V (MoR) | p_c | p_c (MoR) | outer surface dep. | cell surface dep. | est. V | time (s) |",
              "|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['eps']:g} | {r['V']:.8f} | {r['V_mor']:.8f} | {r['cell_pressure']:.6f} | "
              f"{r['cell_pressure_mor']:.6f} | {r['departure_outer']:.2e} | {r.get('departure_inner', math.nan):.2e} | "
              f"{r['estimate_V']:.1e} | {r['time_s']:.1f} |" for r in coated["rows"]]
    lines += ["", "Observed orders of V's departure " + ", ".join(f"{o:.2f}" for o in coated["order_V"])
              + "; of p_c's " + ", ".join(f"{o:.2f}" for o in coated["order_cell_pressure"])
              + " (p_c's departure is not O(eps^2): its first-order correction is not zero).", "",
              "**Speed-accuracy trade, finite deformation** (alpha 0.6, eps 0.1): each route's V against the *other* "
              "route's finest answer (whose own estimate is the floor of the measured error), warm wall time "
              "(NGSolve and the compiled kernels already loaded).", "",
              "| route | setting | error vs other route | own estimate | other route's estimate | time (s) |",
              "|---|---|---|---|---|---|"]
    for route, pts in trade.items():
        for p in pts:
            est = "-" if not math.isfinite(p["error_estimate"]) else f"{p['error_estimate']:.1e}"
            lines.append(f"| {route} | {p['setting']} | {p['error']:.1e} | {est} | {p['reference_estimate']:.1e} | "
                         f"{p['time_s']:.2f} |")
    return checks, lines, [FIGURE, TRADE_FIGURE]
