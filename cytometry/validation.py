"""tubeflow's tables against dclab's shipped references (needs dclab, the ``test`` extra).

* :func:`against_ana18` -- dclab's isoelastics LE-2D-ana-18 (Mietke et al. 2015: the rigid
  sphere in the equivalent cylinder by a truncated reflection series, then a linear elastic
  sphere; square channel 20 um, 0.04 uL/s, 15 mPa s).  Each of its points ``(area, E)`` is
  located on our table (the size whose imaged convex area is ``area`` at that ``E``) and the
  deformations are compared.  With the ``square-peak`` velocity convention they agree to
  ~0.1 %; the equivalent cylinder's centre-line speed gives a systematic +3.0 %, which is
  exactly the definition: ``D ~ eps^2 ~ V0^2`` and ``(u_max,square / (2 Q / pi R^2))^2 = 0.9703``.
* :func:`against_fem19` -- dclab's LE-2D-FEM-19 lookup table (finite-element, finite
  deformation; Mokbel et al. 2017): our linear modulus at each of its points, the departure
  ``E_linear / E_FEM - 1``, and tubeflow's small-strain indicators (2.34), (2.37) there.
  Its simulated points follow the equivalent cylinder's centre-line convention (the departure
  tends to 0 at small deformation with it, to -1.5 % with ``square-peak``); below deformation
  0.005 the table holds Mietke's analytical points instead (dclab's own note), which follow
  ``square-peak`` -- the map therefore uses ``D >= 0.005``.
"""

from __future__ import annotations

import numpy as np

from harmonic.exceptions import ParameterError
from harmonic.validity import THRESHOLD

from .channel import Channel
from .inverse import Inverse
from .models import LinearModel
from .table import Table, compute

RTDC = {"width_um": 20.0, "flow_rate_ul_s": 0.04, "viscosity_mpa_s": 15.0}   # both references' channel
FEM_ANALYTIC_BELOW = 0.005      # LE-2D-FEM-19 holds Mietke's analytical points below this deformation


def _dclab():
    try:
        import dclab  # noqa: F401
        from dclab.features.emodulus import load_lut, load_mtext
    except ImportError:  # pragma: no cover - dclab is in the test extra
        raise ParameterError("the comparison with dclab's tables needs dclab (pip install 'tubeflow[test]')") from None
    return load_lut, load_mtext


ANA18_GRID = {"alpha": (0.08, 0.92, 90), "young": (700.0, 16e3, 70)}     # covers LE-2D-ana-18
FEM19_GRID = {"alpha": (0.25, 0.93, 100), "young": (500.0, 40e3, 100)}   # covers LE-2D-FEM-19


def reference_table(convention: str = "square-peak", alpha=ANA18_GRID["alpha"],
                    young=ANA18_GRID["young"], tol: float = 1e-8) -> Table:
    """The linear table in the references' channel (20 um square, 0.04 uL/s, 15 mPa s)."""
    ch = Channel.from_user_units(**RTDC, convention=convention)
    return compute(LinearModel(), ch, alpha=alpha, young=young, tol=tol)


def deform_at_area(inv: Inverse, area: np.ndarray, young: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Deformation and blockage of the cell whose imaged convex area is ``area`` (m^2) at
    modulus ``young`` (Pa), on the table's splines (Newton in alpha at fixed ln E)."""
    R2 = inv.table.channel.radius ** 2
    A = np.asarray(area, float) / R2
    s = np.log(np.asarray(young, float))
    a = np.clip(np.sqrt(A / np.pi), inv.table.alpha[0], inv.table.alpha[-1])
    for _ in range(30):
        f = inv.fine.area.ev(a, s) - A
        step = f / inv.fine.area.ev(a, s, dx=1)
        a = np.clip(a - step, inv.table.alpha[0], inv.table.alpha[-1])
        if np.all(np.abs(step) < 1e-14):
            break
    inside = np.abs(inv.fine.area.ev(a, s) - A) < 1e-10 * A
    return np.where(inside, np.exp(inv.fine.logd.ev(a, s)), np.nan), a


def against_ana18(table: Table | None = None) -> dict:
    """Deformation of LE-2D-ana-18's points on our table: per point and summary."""
    import dclab

    _, load_mtext = _dclab()
    from pathlib import Path

    path = Path(dclab.__file__).parent / "isoelastics" / "iso_LE-2D-ana-18-area_um-deform.txt"
    data, meta = load_mtext(path)
    table = table or reference_table("square-peak")
    inv = Inverse(table)
    D, a = deform_at_area(inv, data[:, 0] * 1e-12, data[:, 2] * 1e3)
    rel = D / data[:, 1] - 1
    ok = np.isfinite(rel)
    return {"area_um": data[:, 0], "deform_ana": data[:, 1], "emodulus_kPa": data[:, 2], "alpha": a,
            "deform": D, "relative": rel, "points": int(ok.sum()), "outside": int((~ok).sum()),
            "max_abs": float(np.max(np.abs(rel[ok]))), "median": float(np.median(rel[ok])),
            "convention": table.channel.convention, "reference": meta.get("lut identifier", "LE-2D-ana-18")}


def against_fem19(table: Table | None = None, stride: int = 1) -> dict:
    """The linear theory's modulus at each point of LE-2D-FEM-19 (every ``stride``-th), and the
    indicators there."""
    load_lut, _ = _dclab()
    lut, meta = load_lut("LE-2D-FEM-19")
    lut = lut[::stride]
    table = table or reference_table("cylinder-centreline", **FEM19_GRID)
    inv = Inverse(table)
    n = lut.shape[0]
    r = inv.many(lut[:, 0] * 1e-12, lut[:, 1])
    dep = r["young"] / (lut[:, 2] * 1e3) - 1
    ind = np.max([r[k] for k in r["indicator_names"]], axis=0)
    alpha = np.where(r["status"] == 0, r["alpha"], np.nan)
    fem = np.isfinite(dep) & (lut[:, 1] >= FEM_ANALYTIC_BELOW)
    big, flagged = np.abs(dep) > 0.01, ind > THRESHOLD
    bands = []
    for lo, hi in ((0, 0.1), (0.1, THRESHOLD), (THRESHOLD, 1), (1, 3), (3, 10), (10, np.inf)):
        s = fem & (ind >= lo) & (ind < hi)
        if s.any():
            bands.append({"indicator": [lo, hi], "points": int(s.sum()),
                          "median_abs_departure": float(np.median(np.abs(dep[s]))),
                          "fraction_beyond_1pc": float(big[s].mean())})
    return {"area_um": lut[:, 0], "deform": lut[:, 1], "emodulus_kPa": lut[:, 2], "departure": dep,
            "indicator": ind, "alpha": alpha, "fem": fem, "convention": table.channel.convention,
            "points": int(n), "inverted": int(np.isfinite(dep).sum()), "fem_points": int(fem.sum()),
            "beyond_1pc": int((fem & big).sum()),
            "confusion": {"departs_flagged": int((fem & big & flagged).sum()),
                          "departs_not_flagged": int((fem & big & ~flagged).sum()),
                          "agrees_flagged": int((fem & ~big & flagged).sum()),
                          "agrees_not_flagged": int((fem & ~big & ~flagged).sum())},
            "bands": bands, "reference": meta.get("identifier", "LE-2D-FEM-19")}


FINITE_POINTS = {"alpha": (0.5, 0.7, 0.8), "eps": (0.12, 0.18)}    # route B converges there (reach >= 0.25)


def fem19_modulus(area_um: np.ndarray, deform: np.ndarray) -> np.ndarray:
    """LE-2D-FEM-19's modulus (kPa) at measured ``(area um^2, deform)``, by dclab's own
    interpolation of its table (:func:`dclab.features.emodulus.get_emodulus` in the table's
    channel: 20 um, 0.04 uL/s, 15 mPa s, no pixelation correction); NaN outside its hull."""
    _dclab()
    from dclab.features.emodulus import get_emodulus

    return np.asarray(get_emodulus(area_um=np.asarray(area_um, float), deform=np.asarray(deform, float),
                                   medium=RTDC["viscosity_mpa_s"], channel_width=RTDC["width_um"],
                                   flow_rate=RTDC["flow_rate_ul_s"], px_um=0, temperature=None,
                                   visc_model=None, lut_data="LE-2D-FEM-19"), float)


def finite_against_fem19(finite: Table | None = None, linear: Table | None = None, summary: bool = False) -> dict:
    """The finite model beside the linear one against LE-2D-FEM-19, at the finite table's points.

    Each converged point ``(alpha, E)`` of ``finite`` (default: :data:`FINITE_POINTS` in the
    references' channel, ``cylinder-centreline`` as LE-2D-FEM-19's simulations) is imaged,
    ``(area, deform)``, as a measured cell would be; LE-2D-FEM-19 gives its modulus there
    (:func:`fem19_modulus`) and so does the linear theory (:class:`Inverse` on ``linear``, by
    default the :func:`against_fem19` table).  Departures ``E_model / E_FEM - 1`` of both, at
    the same measured cells; only points with ``deform >= 0.005`` (FEM-simulated, not
    analytical) count.  LE-2D-FEM-19 is a 2D-axisymmetric simulation in the equivalent
    cylinder (its header: the factor 1.094) with a linear elastic material at finite
    deformation; the finite model is neo-Hookean, so the two agree to first order in the strain
    beyond the linear theory's geometry, not exactly.  ``summary``: add the markdown line of
    :func:`finite_summary` (key ``summary``).
    """
    from .models import FiniteModel

    ch = Channel.from_user_units(**RTDC, convention="cylinder-centreline")
    if finite is None:
        young = np.sort(ch.young(np.array(FINITE_POINTS["eps"]), 3.0))
        finite = compute(FiniteModel(), ch, alpha=FINITE_POINTS["alpha"], young=young)
    linear = linear or reference_table("cylinder-centreline", **FEM19_GRID)
    ok = finite.valid & (finite.deform >= FEM_ANALYTIC_BELOW)
    A, D = finite.area[ok], finite.deform[ok]
    E = np.broadcast_to(finite.young[None, :], finite.area.shape)[ok]
    fem = fem19_modulus(A * 1e12, D) * 1e3
    lin = Inverse(linear).many(A, D)["young"]
    d_fin, d_lin = E / fem - 1, lin / fem - 1
    ia, _ = np.nonzero(ok)
    out = {"alpha": finite.alpha[ia], "emodulus_kPa": E / 1e3, "eps": finite.eps[ok], "area_um": A * 1e12,
            "deform": D, "emodulus_fem_kPa": fem / 1e3, "emodulus_linear_kPa": lin / 1e3,
            "departure_finite": d_fin, "departure_linear": d_lin,
            "indicator": np.max([v[ok] for v in finite.indicators.values()], axis=0),
            "estimate": finite.point_estimate[ok], "points": int(ok.sum()),
            "left_out": int((~finite.valid).sum()), "flags": list(finite.flags),
            "elapsed_s": finite.elapsed_s, "reference": "LE-2D-FEM-19"}
    if summary:
        out["summary"] = finite_summary(out)
    return out


def finite_summary(r: dict) -> str:
    """One markdown line of :func:`finite_against_fem19` for the main job's report."""
    fin, lin = np.abs(r["departure_finite"]), np.abs(r["departure_linear"])
    pts = "; ".join(f"alpha {a:.2f}, eps {e:.2f}: {100 * f:+.1f} % vs {100 * g:+.1f} %" for a, e, f, g in
                    zip(r["alpha"], r["eps"], r["departure_finite"], r["departure_linear"]))
    return (f"Finite model (fsi route B, neo-Hookean; {r['points']} points, {r['left_out']} left out, "
            f"{r['elapsed_s']:.0f} s) against LE-2D-FEM-19 at the same measured cells, E_model / E_FEM - 1, "
            f"finite vs linear: {pts}. Closer at {int((fin < lin).sum())} of {r['points']}; where the "
            f"indicator exceeds 1 the median |departure| falls from {100 * np.median(lin[r['indicator'] > 1]):.1f} % "
            f"to {100 * np.median(fin[r['indicator'] > 1]):.1f} %; the rest (opposite sign, growing like eps) "
            f"is consistent with the material laws differing (neo-Hookean here, linear elastic in FEM-19; "
            f"not isolated).") if (r["indicator"] > 1).any() else ""
