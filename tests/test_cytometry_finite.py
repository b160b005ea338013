"""The ``finite`` model: fsi's route B behind the tables -- its small-strain limit (the linear
model), points beyond fsi's reach left out (never extrapolated), the interpolation of a
non-linear table, and the comparison with dclab's LE-2D-FEM-19 where the linear theory fails."""

from __future__ import annotations

import dataclasses
import json
import math
import types
import warnings

import numpy as np
import pytest
from clirun import cli

from cytometry import dclabfmt, models, validation
from cytometry.channel import Channel
from cytometry.inverse import Inverse
from cytometry.models import FiniteModel, LinearModel, get_model
from cytometry.table import compute, isoelastics, refine_features
from harmonic import contour
from harmonic.exceptions import ContinuationError, ParameterError

CHANNEL = Channel.from_user_units(width_um=20, flow_rate_ul_s=0.04, viscosity_mpa_s=15)


def test_finite_tends_to_the_linear_model_as_eps_vanishes():
    """The finite shape departs from alpha e_r + eps u^(0) by O(eps^2) (V^(1) = 0 and u^(1) the
    first correction): relative to the displacement the gap falls like eps (observed order)."""
    eps = np.array([0.01, 0.02, 0.04])
    f = FiniteModel().shapes(0.6, eps, tol=1e-5)
    lin = LinearModel().shapes(0.6, eps, tol=1e-10)
    th = np.linspace(0.0, np.pi, f.z.shape[-1])
    amp = np.hypot(lin.z - 0.6 * np.cos(th), lin.rho - 0.6 * np.sin(th)).max(-1)
    gap = np.hypot(f.z - lin.z, f.rho - lin.rho).max(-1) / amp
    order = np.polyfit(np.log(eps), np.log(gap), 1)[0]
    assert order == pytest.approx(1.0, abs=0.15)
    assert gap[0] < 0.02
    df = contour.features(f.z, f.rho, quadrature="spectral").deformation_convex
    dl = contour.features(lin.z, lin.rho, quadrature="spectral").deformation_convex
    assert np.all(np.abs(df / dl - 1) < 3 * gap)          # D = O(eps^2): the same relative order
    assert np.all(f.estimates < 1e-3) and math.isinf(f.eps_reached)


def _fake_sweep(reach: float):
    """A stand-in for fsi.coupled.sweep with the linear model's shapes, which stops at ``reach``."""

    def sweep(alpha, eps_values, force=0.0, *, tol, surface_tol, samples, allow_unconverged=True):
        out = []
        for e in eps_values:
            if e > reach:
                return out, ContinuationError("stopped", "newton", reach)
            sh = LinearModel().shapes(alpha, np.array([e]), n=samples)
            th = np.linspace(0, np.pi, samples)
            surf = types.SimpleNamespace(z=sh.z[0], rho=sh.rho[0], u_z=sh.z[0] - alpha * np.cos(th),
                                         u_rho=sh.rho[0] - alpha * np.sin(th))
            out.append(types.SimpleNamespace(surface=surf, converged=True, error_estimate=1e-9,
                                             surface_error=1e-7))
        return out, None

    return sweep


def test_points_beyond_the_reach_are_left_out_and_recorded(monkeypatch, tmp_path):
    from fsi import coupled

    monkeypatch.setattr(coupled, "sweep", _fake_sweep(0.2), raising=False)
    young = CHANNEL.young(np.array([0.4, 0.3, 0.15, 0.1, 0.05]))
    t = compute(FiniteModel(), CHANNEL, alpha=(0.3, 0.7, 5), young=young)
    lin = compute(LinearModel(), CHANNEL, alpha=(0.3, 0.7, 5), young=young)
    beyond = t.eps > 0.2
    assert np.all(np.isnan(t.deform[beyond])) and not t.valid[beyond].any()
    assert np.allclose(t.deform[~beyond], lin.deform[~beyond], rtol=1e-12)   # the solved points as solved
    meta = t.meta()["finite"]
    assert meta["left_out"] == beyond.sum() and meta["solves"] == (~beyond).sum()
    assert set(meta["eps_reached"].values()) == {0.2}
    assert any("left out" in f and "stopped at eps = 0.2" in f for f in t.flags)
    assert t.meta()["model"]["continuation"].startswith("fsi.coupled.sweep")
    path = dclabfmt.write_lut(t, tmp_path / "lut.txt", refine=2)
    data, m, _ = dclabfmt.read(path)
    assert data[:, 2].min() >= young[2] / 1e3 * (1 - 1e-12)      # nothing written beyond the reach
    assert m["model"].startswith("hyper-elastic") and m["tubeflow"]["finite"]["left_out"] == beyond.sum()
    assert m["tubeflow"]["finite"]["refined"] == 2
    E = [float(np.sqrt(young[2] * young[3])), float(young[1])]     # between solved nodes; beyond the reach
    iso, exact = isoelastics(t, E), isoelastics(lin, E)
    assert len(iso[1]) == 0 and len(iso[0]) == len(exact[0]) == 5
    assert np.allclose(iso[0][:, :2], exact[0][:, :2], rtol=1e-3)   # area, deform in ln E: 4e-4, 1.5e-4
    inv = Inverse(t)
    A, D = float(lin.area[2, 1]), float(lin.deform[2, 1])           # a cell fsi did not reach
    with pytest.raises(ParameterError, match="outside the table|cross the wall"):
        inv(A, D, warn=False)
    A, D = float(lin.area[2, 3]), float(lin.deform[2, 3])           # one it did
    r = inv(A, D, warn=False)
    assert r.young == pytest.approx(young[3], rel=max(r.interpolation_error, 1e-3))


def test_each_point_starts_from_the_previous_one_where_fsi_allows(monkeypatch):
    """Without fsi.coupled.sweep, fsi.solve per point: with ``start=`` (a previous FsiSolution)
    when fsi.coupled.solve takes it, in increasing eps; a ContinuationError stops the row."""
    from fsi import coupled

    calls = []

    def solve(alpha, eps, force=0.0, *, start=None, **kw):
        calls.append((eps, start))
        if eps > 0.25:
            raise ContinuationError("stopped", "newton", 0.25)
        return types.SimpleNamespace(eps=eps)

    monkeypatch.setattr(coupled, "solve", solve)
    sols, err = models._per_point_sweep(0.5, [0.1, 0.2, 0.3, 0.4], tol=1e-4, surface_tol=5e-5, samples=9)
    assert [c[0] for c in calls] == [0.1, 0.2, 0.3] and calls[0][1] is None
    assert calls[1][1] is sols[0] and calls[2][1] is sols[1] and err.eps_reached == 0.25
    assert "start=" in models._continuation(coupled)


def test_refined_features_match_the_model_between_the_nodes():
    """refine_features on a linear table (its displacements dropped, as a non-linear model's)
    against the linear model's exact values at the new points: within the bound it reports."""
    coarse = compute(LinearModel(), CHANNEL, alpha=(0.3, 0.8, 8), young=(1.5e3, 15e3, 8))
    r = refine_features(dataclasses.replace(coarse, displacement=None), 4)
    exact = compute(LinearModel(), CHANNEL, alpha=r.alpha, young=r.young)
    ok = r.valid & exact.valid
    err = np.abs(r.deform[ok] / exact.deform[ok] - 1)
    bound = float(r.flags[-1].split("deform ")[1].split(" ")[0])
    assert ok.sum() > 0.95 * ok.size and err.max() <= bound        # measured 0.020 <= 0.05
    assert np.median(err) < 2e-3 and np.abs(r.area[ok] / exact.area[ok] - 1).max() < 1e-2


def test_missing_ngsolve_is_one_clear_error(monkeypatch, capsys):
    monkeypatch.setattr(models, "finite_solver", lambda: None)
    with pytest.raises(ParameterError, match="NGSolve"):
        get_model("finite")
    rc, _, err = cli(capsys, "cytometry", "emodulus", "--area-um", "100", "--deform", "0.02",
                     "--channel-width", "20", "--flow-rate", "0.04", "--viscosity", "15", "--model", "finite")
    assert rc == 2 and err.count("\n") == 1 and "ngsolve" in err
    with pytest.raises(ParameterError, match="eps must be > 0"):
        monkeypatch.undo()
        FiniteModel().shapes(0.5, np.array([0.0, 0.1]))


@pytest.mark.slow
def test_cli_lut_and_emodulus_with_the_finite_model(capsys, tmp_path, monkeypatch):
    from dclab.features.emodulus import get_emodulus, load_lut

    monkeypatch.setenv("TUBEFLOW_CACHE", str(tmp_path / "cache"))
    args = ["--channel-width", "20", "--flow-rate", "0.04", "--viscosity", "15", "--model", "finite",
            "--alpha", "0.5:0.6:3", "--emodulus", "4:8:3"]
    rc, out, err = cli(capsys, "cytometry", "lut", *args, "-o", str(tmp_path / "lut.txt"))
    assert rc == 0, err
    assert "9 fsi solves" in err and "0 grid points left out" in err
    lut, meta = load_lut(out.strip())
    f = meta["tubeflow"]["finite"]
    assert meta["method"].startswith("numerical") and f["solve_estimate_max"] < 1e-3 and f["solves"] == 9
    assert f["interpolation_bound"] < 0.05                     # the x4 refinement between the solves
    node = lut[np.isclose(lut[:, 2], 4 * 2**0.5) & (lut[:, 0] > np.median(lut[:, 0]))][0]   # a solved node
    E = get_emodulus(area_um=node[0], deform=node[1], medium=15.0, channel_width=20.0, flow_rate=0.04,
                     px_um=0, temperature=None, visc_model=None, lut_data=out.strip())
    assert float(E) == pytest.approx(node[2], rel=1e-6)
    rc, out, err = cli(capsys, "cytometry", "emodulus", "--area-um", repr(float(node[0])),
                       "--deform", repr(float(node[1])),
                       *args, "--json")                                  # the cached table
    assert rc == 0, err
    r = json.loads(out)
    assert r["emodulus_kPa"] == pytest.approx(node[2], rel=max(r["interpolation_error"], 1e-3))
    assert r["model"]["model"] == "finite"


@pytest.mark.slow
def test_finite_is_closer_to_fem19_where_the_linear_theory_departs():
    """LE-2D-FEM-19 (finite deformation, linear elastic material, the equivalent cylinder):
    where the indicator (2.34) is large the linear E departs by 1.4-27 %; the finite model, at
    the same measured cells (area, deform), departs less at every point, by 2-3x near the wall.
    (Its residual, of the opposite sign and growing like eps, is consistent with the material
    laws differing -- neo-Hookean here -- which this comparison cannot isolate.)"""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ch = Channel.from_user_units(**validation.RTDC, convention="cylinder-centreline")
        young = np.sort(ch.young(np.array([0.12, 0.18]), 3.0))
        finite = compute(FiniteModel(), ch, alpha=(0.7, 0.8), young=young)
        r = validation.finite_against_fem19(finite)
    assert r["points"] == 4 and r["left_out"] == 0
    fin, lin = np.abs(r["departure_finite"]), np.abs(r["departure_linear"])
    assert np.all(lin > 0.01) and np.all(fin < lin)
    near = r["alpha"] > 0.75
    assert np.all(fin[near] < 0.4 * lin[near])                     # measured 0.34, 0.34
    assert np.all(r["indicator"] > 0.95) and np.all(r["estimate"] < 1e-3)    # (2.34): 1.0 .. 5.8
