"""The main job's cross-checks: every table row against its own estimate, the other route and
the reference limits, each a :class:`Check` with its tolerance and what it means."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .report_rows import SEED_FIG29, tol_for


@dataclass
class Check:
    name: str
    passed: bool
    value: float
    tolerance: float
    detail: str


def checks(rows, coated=(), unbounded=(), fronts=None, stab=None) -> list[Check]:
    from mor import solve

    out = []

    def add(name, value, tol, detail):
        out.append(Check(name, bool(value <= tol), float(value), float(tol), detail))

    for r in rows:
        a = r["alpha"]
        add(f"converged alpha={a:g}", r["error_estimate"], tol_for(a), "mor error estimate vs tol")
        add(f"estimate confirmed alpha={a:g}", r["actual_error"], max(r["error_estimate"], 1e-13),
            "change of K, D to a finer solve <= error estimate")
        if "mor_bie" in r:
            allow = max(1e-9 if a > 0.9 else 1e-10, 2 * (r["error_estimate"] + r["error_estimate_bie"]))
            add(f"mor = bie alpha={a:g}", r["mor_bie"], allow, "the two routes agree within their estimates")
        if a <= 0.4:
            add(f"Haberman-Sayre alpha={a:g}", abs(r["K"] / r["K_hs"] - 1), 3e-3, "within 0.3 % for alpha <= 0.4")
        if a <= 0.5:
            add(f"Bohlin alpha={a:g}", abs(r["K"] / r["K_bohlin"] - 1), 5e-3, "within 0.5 % for alpha <= 0.5")
        if a >= 0.95:
            eps = 1 - a
            add(f"lubrication alpha={a:g}", abs(r["K"] / r["K_lub"] - 1), 1.5 * 73 / 60 * eps,
                "K / leading lubrication term - 1 = O((73/60)(1 - alpha))")
        if "V_j1" in r:
            add(f"Murata j=1 alpha={a:g}", abs(r["V_j1"] - (1 - 2 * a**2 / 3)), 1e-12,
                "first reflection = unbounded Faxen velocity 1 - 2 alpha^2/3")
    near = [r for r in rows if r["alpha"] >= 0.95]
    if len(near) >= 2:
        # independent of the bound fitted to mor: the composite is exact in the lubrication limit, so
        # its difference from mor must vanish as alpha -> 1, faster than its O(eps^2) brackets
        eps = np.log([1 - r["alpha"] for r in near])
        err = np.log([max(abs(r["K"] / r["K_bb"] - 1), abs(r["D"] / r["D_bb"] - 1), 1e-300) for r in near])
        order = float(np.polyfit(eps, err, 1)[0])
        where = ", ".join(format(r["alpha"], "g") for r in near)
        add(f"Bungay-Brenner exact as alpha -> 1 (observed order {order:.2f})", 2.0 / max(order, 1e-300), 1.0,
            f"|K/K_BB - 1|, |D/D_BB - 1| ~ (1 - alpha)^p with p >= 2 over alpha = {where}")
    for r in rows:
        a = r["alpha"]
        bad = [k for k, v in {"K > 0": r["K"] > 0, "D > 0": r["D"] > 0, "0 <= V <= 1": 0 <= r["V"] <= 1}.items()
               if not v]
        add(f"physical bounds alpha={a:g}", len(bad), 0,
            "rigid sphere, f = 0: K > 0, D > 0, 0 <= V <= 1" + (f" (violated: {', '.join(bad)})" if bad else ""))
    for r in coated:
        tag = f"alpha1={r['alpha1']:g} alpha0={r['alpha0']:g} kappa={r['darcy']:.3g} gamma={r['slip']:g}"
        add(f"coated mor = bie {tag}", r["mor_bie"], 1e-9, "the two routes agree to 1e-9 over the Fig 4.2 grid")
        add(f"coated j=1 = unbounded {tag}", r["first_reflection"], 1e-11,
            "mor's first reflection is Chapter 3 in tube units (4.118)")
        unflagged = [m for m in ("mor", "bie", "unbounded") if not all(r[f"bounds_{m}"].values()) and r[f"valid_{m}"]]
        add(f"coated physical bounds {tag}", len(unflagged), 0,
            "K > 0, D > 0, 0 <= V <= 1 for mor, bie, unbounded, or flagged valid=false"
            + (f" (unflagged: {', '.join(unflagged)})" if unflagged else ""))
        add(f"coated deformation mor = bie {tag}",
            abs(r["u_r_cell_front"] - r["u_r_cell_front_bie"]) / max(abs(r["u_r_cell_front"]), 1e-300), 1e-8,
            "u_r(alpha0, 0) through the shared poroelastic solver")
    for r in unbounded:
        tag = f"alpha0={r['alpha0']:g} kappa={r['darcy']:g} gamma={r['slip']:g}"
        add(f"shear rotation (3.88) {tag}", abs(r["rotation_shear"] - r["rotation_shear_3_88"]), 1e-12,
            "Omega_y = -1/2 for every coating")
        add(f"Poiseuille V (3.111) {tag}", abs(r["V_poiseuille"] - r["V_3_111"]), 1e-12, "closed form")
        add(f"Poiseuille Omega (3.112) {tag}", abs(r["rotation_poiseuille"] - r["rotation_3_112"]), 1e-12,
            "closed form")
    for f, v in SEED_FIG29:
        add(f"seed Fig 2.9 f={f:g}", abs(solve(0.6, f, tol=1e-10).V - v), 5e-3,
            "seed's n <= 6 values, ~0.3 %")
    s = solve(0.6, -39.3, tol=1e-10)
    add("first order V1 = 0 (2.77)", abs(s.V1), 1e-10, "alpha = 0.6, f = -39.3")
    add("critical force vs seed -39.3", abs(s.critical_force() + 39.3) / 39.3, 5e-3,
        "seed Fig 2.9 green line at alpha = 0.6")
    if fronts:
        for scene, res in fronts.items():
            # below the reference's own precision (truncation estimate, eps x condition) an
            # achieved error is not resolved: compare above twice that floor
            floor = max(1e-12, 2 * res["_reference"][0]["error"])
            for method, pts in res.items():
                if method in ("mor", "bie"):
                    worst = max(p["error"] / max(p["error_estimate"], floor) for p in pts
                                if p["error_estimate"] <= 1e-3)
                    add(f"{method} estimate bounds its error ({scene})", worst, 1.0,
                        "achieved error / own estimate over the tolerance ladder")
    if stab:
        for method in ("mor", "bie", "unbounded"):
            add(f"extremes: no bugs ({method})", len(stab[method]["bugs"]), 0,
                "every failure is a clear TubeflowError naming the regime")
        add("extremes: finite results", len(stab["nonfinite"]), 0, "no NaN or inf returned")
        add("extremes: methods agree", len(stab["disagree"]), 0, "within max(1e-8, 2 x the estimates)")
        add("extremes: limits", len(stab["limits"]), 0,
            "small alpha, lubrication, first reflection, nu-independence of the fluid")
        add("extremes: unphysical results returned unflagged", len(stab["unflagged"]), 0,
            "K > 0, D > 0, 0 <= V <= 1 (force free) at every point; outside them a result must be flagged valid=false")
    return out
