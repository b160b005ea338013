"""Contracts at the edges (issue 10, item 7): every input ends in a result or one clear error
line, warnings are the model's and not numpy's or matplotlib's, and files are checked before
anything is computed."""

import json
import math
import warnings

import pytest
from clirun import cli

import bie
from compare import report
from compare import sweep as sw
from compare.run import run
from harmonic import unbounded as ub
from harmonic.coating_validity import CoatingValidityWarning
from harmonic.scene import Scene
from mor import solve


def one_error_line(rc, err, *words):
    lines = [x for x in err.strip().splitlines() if x]
    assert rc == 2 and len(lines) == 1 and lines[0].startswith("tubeflow"), err
    for w in words:
        assert w in lines[0], (w, lines[0])


# ----------------------------------------------------------------------------- slip = None
def test_slip_none_is_no_slip_in_every_api():
    """JSON writes slip = inf as null; null fed back (None) means the default, no slip."""
    kw = dict(alpha0=0.4, darcy=1e-3)
    assert solve(0.6, slip=None, **kw).K == solve(0.6, **kw).K
    assert bie.solve(0.6, slip=None, tol=1e-8, **kw).K == bie.solve(0.6, tol=1e-8, **kw).K
    assert ub.tube_poiseuille(0.6, slip=None, **kw).K == ub.tube_poiseuille(0.6, **kw).K
    assert ub.solve(ub.shear(), alpha0=0.4, darcy=1e-3, slip=None).velocity[2] == pytest.approx(0.0, abs=1e-15)
    assert solve(0.6, slip=None).K == solve(0.6).K          # rigid: slip not given
    assert bie.solve(0.6, slip=None, tol=1e-8).K == bie.solve(0.6, tol=1e-8).K


def test_json_fed_back_reproduces_the_result(capsys):
    rc, out, _ = cli(capsys, "solve", "--alpha", "0.6", "--alpha0", "0.4", "--darcy", "1e-3", "--json")
    res = json.loads(out)
    assert rc == 0 and res["slip"] is None
    again = solve(res["alpha"], alpha0=res["alpha0"], darcy=res["darcy"], slip=res["slip"], poisson=res["poisson"],
                  tol=res["tol"])
    assert again.K == res["K"] and again.V == res["V"]


# ----------------------------------------------------------------------------- flags
@pytest.mark.parametrize("value", ["7", "-1", "3.1416"])
def test_sample_angle_outside_zero_pi_is_refused(capsys, value):
    rc, _, err = cli(capsys, "solve", "--alpha", "0.6", f"--sample={value}", "--json")
    one_error_line(rc, err, "theta", "[0, pi]")


def test_sample_at_the_ends_is_accepted(capsys):
    rc, out, err = cli(capsys, "solve", "--alpha", "0.6", "--sample", "0", repr(math.pi), "--json")
    assert rc == 0, err and len(json.loads(out)["samples"]) == 2


@pytest.mark.parametrize("value", [",", "K,,V", "K,"])
def test_outputs_with_an_empty_name_are_refused(capsys, value):
    rc, _, err = cli(capsys, "solve", "--alpha", "0.6", "--outputs", value)
    one_error_line(rc, err, "empty name")


def test_unconverged_error_names_the_flag(capsys):
    rc, _, err = cli(capsys, "solve", "--alpha", "0.9999999", "--tol", "1e-10")
    one_error_line(rc, err, "--allow-unconverged", "alpha=0.9999999")
    assert "allow_unconverged=True" not in err


# ----------------------------------------------------------------------------- warnings
def test_no_numpy_warning_from_a_divergent_reflection_series():
    """kappa0 = 10 with a big core: the reflection series diverges (rate > 1); the result says so
    (reflections null) without an overflow RuntimeWarning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        warnings.simplefilter("ignore", CoatingValidityWarning)      # out of range, flagged on purpose
        out = run(Scene(alpha=0.6, alpha0=0.3, darcy=10.0, slip=1000.0, tol=1e-6))
    assert out["reflections"] is None and out["reflection_rate"] > 1 and out["valid"] is False


def test_sweep_warning_column_holds_the_model_warnings_only(tmp_path):
    res = sw.sweep({"alpha": 0.6, "alpha0": 0.3, "slip": 1000.0, "tol": 1e-6},
                   [sw.parse_grid("darcy=list:1e-3,10")], tmp_path / "w.csv", workers=1, progress=False)
    ok, bad = res.rows
    assert not ok.get("warning")
    assert "CoatingValidityWarning" in bad["warning"] and "RuntimeWarning" not in bad["warning"]


def test_stress_plot_draws_without_matplotlib_warnings(tmp_path):
    from compare import plots

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        plots.stress(str(tmp_path / "s.png"), 0.6, forces=(-39.3,), tol=1e-6)
        plots.streamlines(str(tmp_path / "l.png"), 0.6, forces=(-39.3,), tol=1e-6, nz=41, nr=21)


# ----------------------------------------------------------------------------- files
def test_sweep_that_fails_leaves_no_empty_journal(tmp_path, monkeypatch):
    """A sweep that fails before its first point (here: its executor cannot start, as with an
    unreachable --scheduler) leaves no empty journal behind."""
    def no_executor(*a, **k):
        raise sw.SweepError("--scheduler tcp://127.0.0.1:9: cannot connect")

    monkeypatch.setattr(sw.driver, "_executor", no_executor)
    monkeypatch.setattr(sw, "prepare_worker", lambda *a, **k: None)
    out = tmp_path / "r.csv"
    with pytest.raises(sw.SweepError, match="cannot connect"):
        sw.sweep({"alpha": 0.5, "outputs": ("K",)}, [sw.parse_grid("alpha=list:0.3,0.4")], out, workers=2,
                 progress=False)
    assert list(tmp_path.iterdir()) == []


def test_netcdf_without_xarray_fails_before_any_point(tmp_path, monkeypatch):
    import sys

    computed = []
    monkeypatch.setitem(sys.modules, "xarray", None)           # import xarray -> ImportError
    monkeypatch.setattr(sw, "run_batch", lambda *a: computed.append(a) or [])
    with pytest.raises(sw.SweepError, match="xarray"):
        sw.sweep({"alpha": 0.5, "outputs": ("K",)}, [sw.parse_grid("alpha=list:0.3,0.4")], tmp_path / "r.nc",
                 workers=1, progress=False)
    assert computed == [] and list(tmp_path.iterdir()) == []


def test_plot_into_a_missing_folder_fails_before_drawing(capsys, tmp_path, monkeypatch):
    from compare import plots

    drawn = []
    monkeypatch.setattr(plots, "cli_plot", lambda *a, **k: drawn.append(a))
    rc, _, err = cli(capsys, "plot", "deformation", "-o", str(tmp_path / "nowhere" / "f.png"))
    one_error_line(rc, err, "does not exist")
    assert drawn == []


def test_compare_into_an_existing_empty_folder(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(report, "QUICK_ALPHAS", (0.3,))
    monkeypatch.setattr(report, "draw", lambda folder, rows, quick, coated=None, fronts=None: [])
    monkeypatch.setattr(report, "_extras", lambda quick, progress: ((), (), None, []))
    target = tmp_path / "empty"
    target.mkdir()
    rc, out, err = cli(capsys, "compare", "--quick", "--no-progress", "--out", str(target))
    assert rc in (0, 1), err
    assert (target / "report.md").is_file()
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "notes.txt").write_text("mine")
    rc, _, err = cli(capsys, "compare", "--quick", "--no-progress", "--out", str(tmp_path / "full"))
    one_error_line(rc, err, "not a tubeflow report")
