"""The main job's ``report.md``: every table with its tolerance and its columns explained."""

from __future__ import annotations

import math
import os
import platform

MARKER = "tubeflow cross-check report"


def _fmt(x, spec=".3g"):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _e(x, spec: str = ".1e") -> str:
    """Scientific notation, or "-" where the value does not exist (one format per column)."""
    return _fmt(x, spec)


def markdown(rows, checks, figures, elapsed: float, quick: bool, coated=(), unbounded=(), fronts=None,
             stab=None, warm_s: float | None = None, sections: list[str] | None = None) -> str:
    """The text of ``report.md``: the verdict, one table per part with its tolerance and columns
    explained, the cross-checks, the figures; ``sections`` (markdown lines) before the figures."""
    from .report_rows import FIG42_DARCY, FIG42_SLIP

    ok = all(c.passed for c in checks)
    warm = (f" The first calls (imports, the moment table, numba's compiled kernels) took {warm_s:.1f} s "
            "before any clock started; every time below is a warm solve.") if warm_s is not None else ""
    lines = [
        f"# {MARKER}",
        "",
        f"{'PASS' if ok else 'FAIL'}: {sum(c.passed for c in checks)}/{len(checks)} cross-checks within "
        f"tolerance; {'quick' if quick else 'full'} run in {elapsed:.1f} s on {platform.machine()} "
        f"({os.cpu_count()} cores), Python {platform.python_version()}.{warm}",
        "",
        "Units: tube radius, centre-line speed V0 of the Poiseuille flow, mu = 1 (stresses and dP+ on "
        "mu V0/rho0, body force on mu V0/rho0^2). Methods: mor = method of reflections (exact modal wall "
        "operator), bie = boundary integrals (tube Green's function), unbounded = Chapter 3's framework "
        "in tube units; the references are compare/references.py's (docs/references.md).",
        "",
        "## Rigid sphere on the axis",
        "",
        "Tolerance: mor 1e-10 for alpha <= 0.9 and 1e-8 above; bie max(that, 1e-9). Columns: K, D the wall "
        "factors of F = 6 pi alpha (D - K V) (2.45); V the free sphere's velocity (f = 0); V f=10 the "
        "velocity under the body force f = 10 (2.46); dP+ the extra pressure drop (4.5); est. the route's "
        "own error estimate (relative); mor vs bie the largest relative difference of K, D, V between "
        "the routes; N mor's even modes; nodes bie's particle nodes; t the warm wall time of one solve; "
        "K/K_BB-1 the relative difference from the Bungay-Brenner composite; K/K_HS-1 from Haberman-Sayre "
        "(shown where that fit holds, alpha <= 0.5).",
        "",
        "| alpha | K (mor) | D (mor) | V (mor) | V f=10 | dP+ | est. mor | est. bie | mor vs bie | N | nodes "
        "| t mor (ms) | t bie (ms) | K/K_BB-1 | K/K_HS-1 |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['alpha']:g} | {r['K']:.10g} | {r['D']:.10g} | {r['V']:.8f} | {r['V_f10']:.8f} | "
            f"{r['dP_extra']:.6e} | {r['error_estimate']:.1e} | {_e(r.get('error_estimate_bie'))} | "
            f"{_e(r.get('mor_bie'))} | {r['modes']} | {r.get('nodes_bie', '-')} | "
            f"{1e3 * r['elapsed_s']:.2f} | {_fmt(1e3 * r['elapsed_s_bie'] if 'elapsed_s_bie' in r else None, '.2f')} | "
            f"{r['K'] / r['K_bb'] - 1:+.2e} | {_fmt(r['K'] / r['K_hs'] - 1 if r['alpha'] <= 0.5 else None, '+.2e')} |")
    if coated:
        lines += ["", "## Coated cells (Fig 4.2 grid, a poroelastic particle, other geometries)", "",
                  "Tolerance 1e-10 (mor and bie). The grid: alpha1 = 0.6, alpha0 = 0.4, kappa0 in "
                  + ", ".join(f"{k:.3g}" for k in FIG42_DARCY) + ", gamma in "
                  + ", ".join(f"{g:g}" for g in FIG42_SLIP) + (" (quick: a subset)" if quick else "")
                  + "; then a poroelastic particle (alpha0 = 0) and other radii. Columns: alpha1, alpha0 the "
                  "coating and cell radii; kappa0 the Darcy number; gamma the Beavers-Joseph slip; gamma~ = "
                  "gamma/sqrt(kappa0) the effective slip; K, D, V, dP+ as above (mor); p_c the cell pressure "
                  "(4.75); est. the routes' estimates; mor vs bie their largest relative difference; K, V "
                  "unbounded the first reflection alone (Chapter 3 in tube units, (4.118)); j=1 vs unbounded "
                  "the relative difference between mor's first reflection and that closed form (they must "
                  "agree); sqrt(kappa0)/min(h, gap) the Darcy length over the smaller of the coating "
                  "thickness and the gap to the wall (>= 1: outside the model, docs/coating_validity.md); "
                  "valid whether each route's result is inside the model's range.", "",
                  "| alpha1 | alpha0 | kappa0 | gamma | gamma~ | K | D | V | dP+ | p_c | est. mor | est. bie "
                  "| mor vs bie | K unbounded | V unbounded | j=1 vs unbounded | t mor (ms) | t bie (ms) "
                  "| sqrt(kappa0)/min(h, gap) | valid mor/bie/unb. |",
                  "|" + "---|" * 20]
        for r in coated:
            lines.append(
                f"| {r['alpha1']:g} | {r['alpha0']:g} | {r['darcy']:.3g} | {r['slip']:g} | {r['gamma_tilde']:.3g} | "
                f"{r['K']:.9g} | {r['D']:.9g} | {r['V']:.8f} | {r['dP_extra']:.5e} | {r['cell_pressure']:.6f} | "
                f"{r['error_estimate']:.1e} | {r['error_estimate_bie']:.1e} | {r['mor_bie']:.1e} | "
                f"{r['K_unbounded']:.6f} | {r['V_unbounded']:.6f} | {r['first_reflection']:.1e} | "
                f"{1e3 * r['elapsed_s']:.2f} | {1e3 * r['elapsed_s_bie']:.2f} | {r['darcy_ratio']:.2f} | "
                + "/".join("yes" if r[f"valid_{m}"] else "**no**" for m in ("mor", "bie", "unbounded")) + " |")
    if unbounded:
        lines += ["", "## Unbounded flows (Chapter 3, particle units)", "",
                  "The framework against its closed forms, to 1e-12 (absolute). Columns: alpha0 the cell "
                  "radius, kappa0 the Darcy number and gamma the slip on the particle radius; Omega_y shear "
                  "the rotation in the shear flow v = x e_z, and (3.88) its closed form -1/2; V and Omega_y in "
                  "the Poiseuille flow of a tube of radius R0 = 4 particle radii with the particle off the "
                  "axis by beta = 1, against their closed forms (3.111), (3.112).", "",
                  "| alpha0 | kappa0 | gamma | Omega_y shear | (3.88) | V Poiseuille | (3.111) | "
                  "Omega_y Poiseuille | (3.112) |", "|---|---|---|---|---|---|---|---|---|"]
        for r in unbounded:
            lines.append(f"| {r['alpha0']:g} | {r['darcy']:g} | {r['slip']:g} | {r['rotation_shear']:.15f} | "
                         f"{r['rotation_shear_3_88']:.15f} | {r['V_poiseuille']:.15f} | {r['V_3_111']:.15f} | "
                         f"{r['rotation_poiseuille']:.15f} | {r['rotation_3_112']:.15f} |")
    if fronts:
        lines += ["", "## Speed-accuracy trade", "",
                  "Each method over a ladder of tolerances (or resolutions): the achieved relative error of K "
                  "and D against mor at tol 1e-13 (cross-checked by bie), the method's own estimate, and the "
                  "warm wall time (median of repeats after a first call). On the front: no other run of any "
                  "method is both faster and more accurate.", ""]
        for scene, res in fronts.items():
            refp = next((p for m, p in res.items() if m.startswith("_")), None)
            prec = f" (the reference's own precision: {refp[0]['error']:.1e})" if refp else ""
            lines += [f"**{scene}**{prec}", "", "| method | setting | achieved error | own estimate | time (ms) "
                      "| on the front |", "|---|---|---|---|---|---|"]
            for method, pts in res.items():
                if method.startswith("_"):
                    continue
                for p in pts:
                    lines.append(f"| {method} | {p['setting']} | {p['error']:.1e} | {p['error_estimate']:.1e} | "
                                 f"{1e3 * p['time_s']:.4f} | {'yes' if p['pareto'] else ''} |")
            lines.append("")
    if stab:
        lines += ["## Stability at the extremes", "",
                  "Every method that applies, at tol 1e-8, over alpha in {1e-3, 1e-2, 0.9, 0.99, 0.995} and "
                  "f in {-1e3, 0, 1e3} (rigid); alpha0 in {0, 1e-3, alpha/2, 0.999 alpha}, kappa0 in {1e-10, "
                  "1e-6, 1e-3, 0.1}, gamma in {0, 1e-6, 1, 1e6, inf}, nu in {0, 0.25, 0.4999, 0.5} (coated)"
                  + (" (quick: a subset)" if quick else "") + ". Columns: runs and ok (a result within tol); "
                  "clear errors: the TubeflowErrors that name their regime, by kind; bugs: any other failure; "
                  "where it stops: the parameters at which the method gives up.", "",
                  "| method | runs | ok | clear errors (regime) | bugs | stops being usable at |",
                  "|---|---|---|---|---|---|"]
        for method in ("mor", "bie", "unbounded"):
            st = stab[method]
            errs = ", ".join(f"{k}: {v}" for k, v in st["clear_errors"].items()) or "none"
            lines.append(f"| {method} | {st['runs']} | {st['ok']} | {errs} | {len(st['bugs'])} | "
                         f"{'; '.join(st['where_it_stops']) or 'nowhere in these parameters'} |")
        phys = stab["physical"]
        lines += ["", f"Non-finite results: {len(stab['nonfinite'])}; disagreements beyond the estimates: "
                  f"{len(stab['disagree'])}; reference-limit failures (small alpha, lubrication, first reflection, "
                  f"nu-independence of the fluid): {len(stab['limits'])}.", "",
                  "Physical bounds (K > 0, D > 0, and 0 <= V <= 1 for a force-free particle) checked at every "
                  "point: " + "; ".join(f"{m} {p['violations']}/{p['checked']} violate ({p['flagged']} flagged "
                                       f"valid=false)" for m, p in phys.items())
                  + f"; returned unflagged: {len(stab['unflagged'])}. Coated points outside the Darcy range "
                  "(sqrt(kappa0) >= min(alpha1 - alpha0, 1 - alpha1), docs/coating_validity.md): "
                  + ", ".join(f"{m} {p['out_of_range']}" for m, p in phys.items() if p["checked"]) + "."]
    lines += ["", "## Cross-checks", "",
              "Each check passes when its value is at most its tolerance (relative differences unless the "
              "detail says otherwise; counts for the extremes).", "",
              "| check | value | tolerance | | detail |", "|---|---|---|---|---|"]
    for c in checks:
        verdict = "ok" if c.passed else "**FAIL**"
        lines.append(f"| {c.name} | {c.value:.2e} | {c.tolerance:.2e} | {verdict} | {c.detail} |")
    lines += sections or []
    lines += ["", "## Figures", ""] + [f"![{f}]({f})" for f in figures]
    return "\n".join(lines) + "\n"
