"""Numerical stability at the extremes (issue: compare harness, item 4).

The parameter matrix of the issue -- alpha in {1e-3, 1e-2, 0.9, 0.99, 0.995}, alpha0 in
{0, 1e-3, alpha/2, 0.999 alpha}, kappa0 in {1e-10, 1e-6, 1e-3, 0.1}, gamma in
{0, 1e-6, 1, 1e6, inf}, nu in {0, 0.25, 0.4999, 0.5}, f in {-1e3, 0, 1e3} -- is run through
every method that applies.  Each combination must give finite results that agree across
methods within their error estimates and approach the right limits, or a clear error
(:class:`~harmonic.exceptions.TubeflowError` naming the regime).  Every result is also checked
against the physical bounds (:func:`harmonic.coating_validity.physical_bounds`: ``K > 0``,
``D > 0``, ``0 <= V <= 1`` for a force-free particle); a result outside them must come flagged
``valid = False`` by its solver (``bounds_<method>``, ``valid_<method>`` in the records).
:func:`run_matrix` returns the records and :func:`summary` the per-method verdicts (where each
method stops being usable, the bound violations and whether all of them were flagged).
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections import Counter

ALPHAS = (1e-3, 1e-2, 0.9, 0.99, 0.995)
ALPHA0 = (0.0, 1e-3, 0.5, 0.999)           # the last two: fractions of alpha1
DARCY = (1e-10, 1e-6, 1e-3, 0.1)
SLIP = (0.0, 1e-6, 1.0, 1e6, math.inf)
POISSON = (0.0, 0.25, 0.4999, 0.5)
FORCES = (-1e3, 0.0, 1e3)
TOL = 1e-8

QUICK = {"ALPHAS": (1e-2, 0.9, 0.99), "ALPHA0": (0.0, 0.5), "DARCY": (1e-10, 1e-3), "SLIP": (0.0, 1.0, math.inf),
         "POISSON": (0.25, 0.5), "FORCES": (-1e3, 0.0)}


def _finite(*xs) -> bool:
    return all(x is not None and math.isfinite(x) for x in xs)


def _try(fn):
    from harmonic.exceptions import TubeflowError

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return fn(), None
        except TubeflowError as e:
            return None, f"{type(e).__name__}: {str(e).splitlines()[0]}"
        except Exception as e:  # noqa: BLE001 - anything else is a bug and is reported as such
            return None, f"BUG {type(e).__name__}: {e}"


def _check_bounds(rec: dict, method: str, s, force_free: bool = True) -> None:
    """Record the physical bounds of result ``s`` (checked here) and the solver's own flag."""
    from harmonic.coating_validity import ROUNDING, physical_bounds

    rec[f"bounds_{method}"] = physical_bounds(s.K, s.D, s.V, force_free=force_free,
                                              slack=ROUNDING + abs(getattr(s, "error_estimate", 0.0)))
    mv = getattr(s, "model_validity", None)
    rec[f"valid_{method}"] = True if mv is None else bool(mv.valid)
    if mv is not None and mv.coating is not None:
        rec[f"in_range_{method}"] = mv.coating["darcy_ratio"] < 1.0


def _agree(a, b, ea: float, eb: float) -> float:
    """Relative disagreement of K, D, V over the allowance ``max(TOL, 2 (ea + eb))`` (<= 1 passes)."""
    d = max(abs(a.K / b.K - 1), abs(a.D / b.D - 1), abs(a.V / b.V - 1) if b.V != 0 else abs(a.V - b.V))
    return d / max(TOL, 2 * (ea + eb))


def rigid_records(alphas, forces) -> list[dict]:
    import bie
    from mor import solve

    from . import references as ref

    out = []
    for a, f in itertools.product(alphas, forces):
        m, em = _try(lambda a=a, f=f: solve(a, f, tol=TOL))
        b, eb = _try(lambda a=a, f=f: bie.solve(a, f, tol=TOL))
        rec = {"kind": "rigid", "alpha": a, "force": f, "mor": em or "ok", "bie": eb or "ok"}
        if m is not None:
            rec["finite_mor"] = _finite(m.K, m.D, m.V, m.dP_extra)
            rec["K"] = m.K
            _check_bounds(rec, "mor", m, force_free=f == 0.0)
        if b is not None:
            rec["finite_bie"] = _finite(b.K, b.D, b.V, b.dP_extra)
            _check_bounds(rec, "bie", b, force_free=f == 0.0)
        if m is not None and b is not None:
            rec["agreement"] = _agree(m, b, m.error_estimate, b.error_estimate)
        if m is not None and a <= 1e-2:
            # the small-alpha limit (docs/references.md): 1/K = 1 - 2.1044431 alpha + 2.0866946 alpha^3
            lim = ref.faxen_small_alpha(a)
            # allowance: the alpha^5 term and the 8-digit coefficient 2.1044431 (5e-8 alpha)
            rec["limit"] = abs(m.K / lim.K - 1) / (5 * a**5 + 1e-7 * a)
        if m is not None and a >= 0.99:
            # the published leading lubrication term, K (1 - alpha)^(5/2) -> 3 sqrt(2) pi / 8, with its
            # next term -(73/60)(1 - alpha) (Bungay & Brenner) as the allowance (not a fit to mor)
            lead = ref.lubrication_leading(a)
            rec["limit"] = abs(m.K / lead.K - 1) / (1.5 * 73 / 60 * (1 - a))
        out.append(rec)
    return out


def coated_records(alphas, alpha0s, darcies, slips, poissons, with_bie: bool = True) -> list[dict]:
    import bie
    from harmonic import unbounded as ub
    from mor import solve

    out = []
    for a, a0f, k, g in itertools.product(alphas, alpha0s, darcies, slips):
        a0 = a0f * a if a0f in (0.5, 0.999) else a0f
        if a0 >= a:   # alpha0 = 1e-3 with alpha = 1e-3: not a coated cell (rejected, see test_bad_coating_input)
            continue
        b, eb = (_try(lambda a=a, a0=a0, k=k, g=g: bie.solve(a, alpha0=a0, darcy=k, slip=g, tol=TOL))
                 if with_bie else (None, "skipped"))
        u, eu = _try(lambda a=a, a0=a0, k=k, g=g: ub.tube_poiseuille(a, alpha0=a0, darcy=k, slip=g))
        Ks, first = [], None
        for nu in poissons:
            m, em = _try(lambda a=a, a0=a0, k=k, g=g, nu=nu: solve(a, alpha0=a0, darcy=k, slip=g, poisson=nu, tol=TOL))
            # the skeleton's nu does not enter the fluid: each nu's solve is checked (K, bounds), but the
            # traction-accurate truncation and the reflections come from the first (MorSolution.with_poisson)
            s = first.with_poisson(nu) if first is not None and m is not None else m
            first = first or m
            rec = {"kind": "coated", "alpha": a, "alpha0": a0, "darcy": k, "slip": g, "poisson": nu,
                   "mor": em or "ok", "bie": eb or "ok", "unbounded": eu or "ok"}
            if b is not None:
                _check_bounds(rec, "bie", b)
            if u is not None:
                _check_bounds(rec, "unbounded", u)
            if m is not None:
                ur, eur = _try(lambda s=s: float(s.surface_displacement([0.0])[0]))
                rec["finite_mor"] = _finite(m.K, m.D, m.V, m.dP_extra) and (ur is None or math.isfinite(ur))
                rec["solid"] = eur or "ok"
                _check_bounds(rec, "mor", m)
                Ks.append(m.K)
                if b is not None:
                    rec["agreement"] = _agree(m, b, m.error_estimate, b.error_estimate)
                if u is not None:
                    d1, k1 = s.contributions[0] if a <= 0.9 else (u.D, u.K)
                    rec["first_reflection"] = max(abs(u.K / k1 - 1), abs(u.D / d1 - 1)) / 1e-9
            out.append(rec)
        if len(Ks) > 1:
            # the fluid problem does not depend on the skeleton's Poisson ratio
            for r in out[-len(poissons):]:
                r["nu_independent"] = max(abs(x / Ks[0] - 1) for x in Ks) < 1e-14
    return out


def run_matrix(quick: bool = False, progress: bool = False) -> list[dict]:
    g = QUICK if quick else {"ALPHAS": ALPHAS, "ALPHA0": ALPHA0, "DARCY": DARCY, "SLIP": SLIP,
                             "POISSON": POISSON, "FORCES": FORCES}
    recs = rigid_records(g["ALPHAS"], g["FORCES"])
    recs += coated_records(g["ALPHAS"], g["ALPHA0"], g["DARCY"], g["SLIP"], g["POISSON"])
    return recs


def summary(recs: list[dict]) -> dict:
    """Per method: runs, successes, clear errors (by message), bugs, non-finite results,
    disagreements beyond the estimates, limit violations."""
    out = {}
    for method in ("mor", "bie", "unbounded"):
        status = [r[method] for r in recs if method in r and r[method] != "skipped"]
        errs = Counter(s.split(":")[0] for s in status if s != "ok")
        out[method] = {
            "runs": len(status), "ok": sum(s == "ok" for s in status),
            "clear_errors": {k: v for k, v in errs.items() if not k.startswith("BUG")},
            "bugs": [s for s in status if s.startswith("BUG")],
            "where_it_stops": sorted({_where(r, r[method]) for r in recs
                                      if r.get(method, "ok") not in ("ok", "skipped")
                                      and not r[method].startswith("ParameterError")}),
        }
    out["nonfinite"] = [r for r in recs if r.get("finite_mor") is False or r.get("finite_bie") is False]
    out["disagree"] = [r for r in recs if r.get("agreement", 0) > 1]
    out["limits"] = [r for r in recs if r.get("limit", 0) > 1 or r.get("first_reflection", 0) > 1
                     or r.get("nu_independent") is False]
    out["solid_errors"] = sorted({r["solid"] for r in recs if r.get("solid", "ok") != "ok"})
    out["physical"] = {}
    for method in ("mor", "bie", "unbounded"):
        checked = [r for r in recs if f"bounds_{method}" in r]
        bad = [r for r in checked if not all(r[f"bounds_{method}"].values())]
        out["physical"][method] = {
            "checked": len(checked), "violations": len(bad),
            "flagged": sum(1 for r in bad if r[f"valid_{method}"] is False),
            "out_of_range": sum(1 for r in checked if r.get(f"in_range_{method}") is False),
            "violations_in_range": sum(1 for r in bad if r.get(f"in_range_{method}") is True),
        }
    out["unflagged"] = [r for r in recs for method in ("mor", "bie", "unbounded")
                        if f"bounds_{method}" in r and not all(r[f"bounds_{method}"].values())
                        and r[f"valid_{method}"] is not False]
    return out


def _where(r: dict, message: str) -> str:
    kind = message.split(":")[0]
    if r["kind"] == "rigid":
        return f"{kind} rigid alpha={r['alpha']:g}"
    k = r["darcy"] / r["alpha"] ** 2
    return f"{kind} coated alpha={r['alpha']:g} kappa0/alpha^2={k:.0e} gamma={r['slip']:g}"
