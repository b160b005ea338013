"""The finite-deformation results wired into compare (issue 11 items 4-5, issue 12 item 3):
``tubeflow solve --method ale`` (elastic particle and coated cell), ``--method auto`` at finite
eps, warm-started sweeps over eps, the ``tubeflow plot fsi-*`` figures.

References: the other route (route A against route B, within their own estimates), the MoR at
eps -> 0 (the departure's observed order 2), and independent solves (a warm start must not
change the answer beyond the estimate)."""

import json
import math

import pytest
from clirun import cli

pytest.importorskip("ngsolve")

POINT = ("--alpha", "0.6", "--eps", "0.1")
SAMPLES = ("--sample", "0", "--sample", "0.5", "--sample", "1.5707963267948966", "--sample", "2.5")


def _json(capsys, *argv):
    rc, out, err = cli(capsys, "solve", *argv, "--json")
    assert rc == 0, err
    return json.loads(out)


@pytest.fixture(scope="module")
def routes():
    """One point (alpha 0.6, eps 0.1) by route A (--method ale) and route B (--method coupled)."""
    import contextlib
    import io

    from compare.cli import main

    res = []
    for argv in (("--method", "ale", "--tol", "1e-4"), ("--method", "coupled", "--tol", "1e-6")):
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
            assert main(["solve", *argv, *POINT, *SAMPLES, "--json"]) == 0
        res.append(json.loads(buf.getvalue()))
    return res


def test_method_ale_agrees_with_coupled(routes):
    """--method ale is route A, and it agrees with route B within the sum of their own estimates
    (V relative; the surface at the sample angles within their surface estimates)."""
    A, B = routes
    assert A["method"] == A["route"] == "ale" and B["route"] == "coupled"
    assert A["converged"] and B["converged"] and A["tol"] == 1e-4
    assert A["estimates"] == {"V": A["error_estimate"], "surface": A["surface_error"]}
    assert abs(A["V"] - B["V"]) / B["V"] <= A["error_estimate"] + B["error_estimate"]
    for ra, rb in zip(A["samples"], B["samples"]):
        assert ra["theta"] == rb["theta"]
        gap = math.hypot(ra["z"] - rb["z"], ra["rho"] - rb["rho"])
        assert gap <= A["surface_error"] + B["surface_error"], ra["theta"]
    # the finite-eps answer, not the leading order: V^(0) is off by far more than the estimates
    for r in (A, B):
        assert r["prediction"]["dV"] > 100 * (A["error_estimate"] + B["error_estimate"])


def test_auto_at_finite_eps_is_the_finite_answer(routes, capsys):
    """--method auto with eps never returns the leading-order V: it is route B's finite answer,
    with the leading order beside it (and refuses what has no finite-deformation model)."""
    import mor

    B = routes[1]
    r = _json(capsys, "--method", "auto", *POINT, "--tol", "1e-6")
    assert r["method"] == "auto" and r["choice"] == "coupled" and "finite deformation" in r["reason"]
    assert r["V"] == pytest.approx(B["V"], rel=1e-12)
    V0 = mor.solve(0.6, tol=1e-10).V
    assert r["prediction"]["V"] == pytest.approx(V0, rel=1e-12) and abs(r["V"] - V0) > 1e-4
    rc, _, err = cli(capsys, "solve", "--method", "auto", "--shape", "prolate", "--aspect", "1.2", *POINT)
    assert rc == 2 and err.startswith("tubeflow: error: eps:") and err.count("\n") == 1
    # the library's default tol (1e-10) is not certified at finite eps: said, not attempted
    rc, _, err = cli(capsys, "solve", "--method", "auto", *POINT)
    assert rc == 2 and err.startswith("tubeflow: error: tol: at finite eps") and err.count("\n") == 1
    # eps = 0 is the rigid answer, chosen as before
    assert _json(capsys, "--method", "auto", "--alpha", "0.6", "--eps", "0", "--tol", "1e-8")["choice"] == "mor"


def _spy_starts(monkeypatch):
    import fsi

    starts, real = [], fsi.solve

    def spy(*a, **k):
        starts.append(k.get("start"))
        return real(*a, **k)

    monkeypatch.setattr(fsi, "solve", spy)
    return starts, real


def test_warm_started_sweep_equals_independent_solves(tmp_path, monkeypatch):
    """A sweep over eps by route B continues each point from the previous one (spied), and each
    point equals an independent solve within its estimate; the departure from the MoR along it
    is O(eps^2) (observed order 2 +- 0.1: V^(1) = 0)."""
    from compare.sweep import parse_grid, read_rows, sweep

    starts, real = _spy_starts(monkeypatch)
    out = tmp_path / "eps.csv"
    res = sweep({"method": "coupled", "alpha": 0.6, "tol": 1e-6}, [parse_grid("eps=list:0.025,0.05")], out,
                workers=1, progress=False)
    assert res.failed == 0
    rows = sorted(read_rows(out), key=lambda r: r["eps"])
    # the prepared first point and the chain: the last solve started from the previous point
    assert starts[-2] is None and starts[-1] is not None and starts[-1].eps == 0.025
    for r in rows:
        ind = real(0.6, r["eps"], route="coupled", tol=1e-6)
        assert abs(r["V"] - ind.V) <= max(r["error_estimate"], ind.error_estimate) * abs(ind.V)
        assert r["prediction_V"] == pytest.approx(ind.prediction.V, rel=1e-14)
    order = math.log(rows[1]["prediction_dV"] / rows[0]["prediction_dV"]) / math.log(2.0)
    assert abs(order - 2.0) <= 0.1, order


@pytest.mark.slow
def test_warm_started_ale_and_coated(routes):
    """Route A warm-started from eps = 0.05 gives the independent eps = 0.1 answer within its
    estimate (the continuation starts at 0.05, not 0); the coated cell likewise, and its V
    departs from the coated MoR like eps^2 (issue 12)."""
    import fsi

    A = routes[0]
    first = fsi.solve(0.6, 0.05, route="ale", tol=1e-4)
    warm = fsi.solve(0.6, 0.1, route="ale", tol=1e-4, start=first)
    assert warm.history[0].eps > 0.05 and first.history[0].eps == 0.0
    assert abs(warm.V - A["V"]) / A["V"] <= A["error_estimate"]
    cell = dict(alpha0=0.4, darcy=10**-2.5, slip=1.0, tol=1e-4)
    c1 = fsi.solve(0.6, 0.025, **cell)
    c2 = fsi.solve(0.6, 0.05, start=c1, **cell)
    ind = fsi.solve(0.6, 0.05, **cell)
    assert c2.history[0].eps > 0.025
    assert abs(c2.V - ind.V) / ind.V <= max(c2.error_estimate, ind.error_estimate)
    assert abs(c2.cell_pressure - ind.cell_pressure) <= max(c2.estimates["cell_pressure"],
                                                             ind.estimates["cell_pressure"])
    order = math.log(c2.departures()["V"] / c1.departures()["V"]) / math.log(2.0)
    assert abs(order - 2.0) <= 0.25, order


def test_method_ale_coated_cell_json(capsys):
    """--method ale takes the coated scene (fsi.coated): the coated MoR beside it, the cell's
    surface in the samples, the coating's validity; at small eps within O(eps^2) of the MoR."""
    import mor

    r = _json(capsys, "--method", "ale", "--alpha", "0.6", "--alpha0", "0.4", "--darcy", "0.0031622776601683794",
              "--slip", "1", "--eps", "0.02", "--tol", "1e-4", "--sample", "0.5")
    assert r["route"] == "ale" and r["converged"] and r["alpha0"] == 0.4 and r["slip"] == 1.0
    assert r["K"] is None and r["coating_validity"]["thickness"] == pytest.approx(0.2)
    assert set(r["estimates"]) == {"V", "surface", "cell_pressure", "dP_extra", "aspect_ratio"}
    p = r["prediction"]
    # V^(0) is the coated MoR's (the order of the departure: test_warm_started_ale_and_coated)
    assert p["V"] == pytest.approx(mor.solve(0.6, alpha0=0.4, darcy=10**-2.5, slip=1.0, tol=1e-10).V, rel=1e-12)
    assert 1e-6 < p["dV"] < 0.02**2 and 0 < p["dx_inner"] and 0 < p["dx"]
    row = r["samples"][0]
    assert math.hypot(row["z_inner"] - row["z_inner_prediction"], row["rho_inner"] - row["rho_inner_prediction"]) \
        <= p["dx_inner"] * (1 + 1e-9)


def test_fsi_plots_refuse_bad_input(tmp_path, capsys):
    bad = ((("fsi-velocity", "--darcy", "1e-3"), "darcy"), (("fsi-coated-shapes", "--force", "10"), "force"),
           (("fsi-shapes", "--eps", "-0.1"), "eps"), (("fsi-departure", "--force", "1", "2"), "force"))
    for argv, word in bad:
        rc, _, err = cli(capsys, "plot", *argv, "-o", str(tmp_path / "x.png"))
        assert rc == 2 and err.startswith(f"tubeflow: error: {word}") and err.count("\n") == 1, (argv, err)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_fsi_shapes_figure(tmp_path, capsys):
    """plot fsi-shapes draws both routes beside the MoR (one eps: two solves)."""
    import matplotlib.image as mpimg

    path = tmp_path / "shapes.png"
    rc, out, err = cli(capsys, "plot", "fsi-shapes", "--eps", "0.05", "-o", str(path))
    assert rc == 0, err
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100
