"""The speed-accuracy trade of each method, measured: what a digit costs.

For a scene, each method is run over a ladder of tolerances (or resolutions); every run's
achieved error is measured against a converged reference (the method of reflections at
``tol = 1e-13``, cross-checked by the boundary integrals), and its warm wall time is the
median of a few repeats after a first call (never compilation or imports).  The batched
mor API is timed per point of a 256-scene batch; the closed forms (Bungay-Brenner, the
small-alpha series) are timed like the rest.  The non-dominated points form the Pareto front: for each error level, the
cheapest way to reach it.
"""

from __future__ import annotations

import math
import statistics
import time
import warnings
from collections.abc import Callable

import numpy as np

SCENES = {
    "rigid alpha=0.6": {"alpha": 0.6},
    "rigid alpha=0.95": {"alpha": 0.95},
    "coated alpha1=0.6": {"alpha": 0.6, "alpha0": 0.4, "darcy": 10**-2.5, "slip": 1.0},
}


def _timed(fn: Callable, repeat: int) -> tuple[object, float]:
    out = fn()
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return out, statistics.median(ts)


def _err(x, ref) -> float:
    return max(abs(x.K / ref.K - 1), abs(x.D / ref.D - 1))


def pareto(points: list[dict]) -> list[dict]:
    """Mark the non-dominated points (no other point is both faster and at least as accurate)."""
    for p in points:
        p["pareto"] = not any(q is not p and q["time_s"] <= p["time_s"] and q["error"] <= p["error"]
                              and (q["time_s"] < p["time_s"] or q["error"] < p["error"]) for q in points)
    return points


def measure(quick: bool = False) -> dict[str, dict[str, list[dict]]]:
    """``{scene: {method: [{"setting", "error", "error_estimate", "time_s", "pareto"}]}}``; the entry
    ``"_reference"`` gives the reference's own precision (errors below it are not resolved)."""
    import bie
    from mor import solve

    from . import references as refs

    out: dict[str, dict[str, list[dict]]] = {}
    rep = 2 if quick else 5
    scenes = dict(list(SCENES.items())[:2]) if quick else SCENES
    for name, kw in scenes.items():
        a = kw["alpha"]
        ref = solve(tol=1e-13, allow_unconverged=True, **kw)
        # the reference's own precision: its truncation estimate and its rounding (eps x condition)
        floor = max(ref.error_estimate, 2.2e-16 * ref.condition, 1e-15)
        res: dict[str, list[dict]] = {"_reference": [{"setting": f"mor tol=1e-13 (N={ref.modes})", "error": floor,
                                                      "error_estimate": floor, "time_s": 0.0, "pareto": False}]}
        pts = []
        for tol in (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-8, 1e-10, 1e-12):
            s, t = _timed(lambda tol=tol, kw=kw: solve(tol=tol, allow_unconverged=True, **kw), rep)
            pts.append({"setting": f"tol={tol:g} (N={s.modes})", "error": max(_err(s, ref), 1e-16),
                        "error_estimate": s.error_estimate, "time_s": t})
        res["mor"] = pareto(pts)
        if "darcy" not in kw:
            # the batched API: the time per point of one call on a batch of 256 identical scenes
            from mor import solve_many

            pts = []
            batch = np.full(256, a)
            for tol in (1e-4, 1e-8, 1e-10, 1e-12):
                m, t = _timed(lambda tol=tol, batch=batch: solve_many(batch, tol=tol), max(1, rep // 2))
                pts.append({"setting": f"solve_many tol={tol:g} (N={int(m.modes[0])})",
                            "error": max(abs(float(m.K[0]) / ref.K - 1), abs(float(m.D[0]) / ref.D - 1), 1e-16),
                            "error_estimate": float(m.error_estimate[0]), "time_s": t / batch.size})
            res["mor (batched, per point)"] = pareto(pts)
        pts = []
        bie_tols = (1e-4, 1e-6, 1e-8) if quick else (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
        for tol in bie_tols:
            s, t = _timed(lambda tol=tol, kw=kw: bie.solve(tol=tol, allow_unconverged=True, **kw), max(1, rep // 2))
            pts.append({"setting": f"tol={tol:g} ({s.nodes} nodes)", "error": max(_err(s, ref), 1e-16),
                        "error_estimate": s.error_estimate, "time_s": t})
        res["bie"] = pareto(pts)
        if "darcy" not in kw:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                bb, t = _timed(lambda a=a: refs.bungay_brenner(a), rep)
            res["lubrication"] = pareto([{"setting": "Bungay-Brenner composite", "error": _err(bb, ref),
                                          "error_estimate": float(refs.bungay_brenner_error_bound(a)),
                                          "time_s": t}])
            if a > refs.SMALL_ALPHA_MAX:   # the series is not meant for these radii
                out[name] = res
                continue
            sa, t = _timed(lambda a=a: refs.small_alpha_series(a, 0.0), rep)
            res["small-alpha series"] = pareto([{"setting": "Faxen-Bohlin series with its bound",
                                                 "error": max(abs(sa.K / ref.K - 1), abs(sa.D / ref.D - 1)),
                                                 "error_estimate": float(refs.small_alpha_error_bound(a)),
                                                 "time_s": t}])
        out[name] = res
    return out


def cheapest(front: dict[str, list[dict]], tol: float) -> tuple[str, dict] | None:
    """The cheapest measured (method, point) whose error is at most ``tol``."""
    best = None
    for method, pts in front.items():
        if method.startswith("_"):
            continue
        for p in pts:
            if p["error"] <= tol and (best is None or p["time_s"] < best[1]["time_s"]):
                best = (method, p)
    return best


def figure(path: str, data: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(data)
    fig, axes = plt.subplots(1, n, figsize=(5.2 * n, 4.4), squeeze=False, constrained_layout=True)
    marks = {"mor": "o-", "bie": "s-", "lubrication": "^", "small-alpha series": "v", "mor (batched, per point)": "d--"}
    for ax, (scene, res) in zip(axes[0], data.items()):
        for method, pts in res.items():
            if method.startswith("_"):
                ax.axhline(pts[0]["error"], color="0.6", lw=0.8, ls=":", label="reference precision")
                continue
            e = [p["error"] for p in pts]
            t = [p["time_s"] for p in pts]
            ax.loglog(t, e, marks.get(method, "x-"), label=method, ms=5)
            pe = [p for p in pts if p["pareto"]]
            ax.loglog([p["time_s"] for p in pe], [p["error"] for p in pe], "k.", ms=3,
                      label="on the front" if method == "mor" else None)
        ax.set_xlabel("warm wall time per solve (s, median)")
        ax.set_ylabel(r"achieved error max $|K/K_{ref} - 1|$, $|D/D_{ref} - 1|$")
        ax.set_title(_title(scene), fontsize=9)
        ax.grid(True, which="both", alpha=0.2)
        ax.legend(fontsize=7)
    fig.suptitle("speed-accuracy trade: each point one tolerance (mor 1e-2 .. 1e-12, bie 1e-3 .. 1e-10); "
                 "the reference is mor at tol = 1e-13", fontsize=9)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    _ = math


def _title(scene: str) -> str:
    """A scene's name with its parameters as symbols ("rigid alpha=0.6" -> rigid sphere, alpha = 0.6)."""
    kw = SCENES.get(scene)
    if kw is None:
        return scene
    if "darcy" not in kw:
        return rf"rigid sphere, $\alpha = {kw['alpha']:g}$, $f = 0$"
    return (rf"coated cell, $\alpha_1 = {kw['alpha']:g}$, $\alpha_0 = {kw['alpha0']:g}$, "
            rf"$\kappa_0 = 10^{{{math.log10(kw['darcy']):.1f}}}$, $\gamma = {kw['slip']:g}$")
