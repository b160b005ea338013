"""The ``tubeflow`` command line and the ``python -m compare`` report job.

External scripts rely on the ``tubeflow solve --json`` contract exactly: one JSON object on
stdout, a fixed set of keys, and for every error one line on stderr, exit status 2 and an
empty stdout.  Numbers are never hard-coded: the CLI is compared with the Python API
(``mor.solve``) and with physical identities (the revised Faxen law (2.46), the inverse
problem, the symmetry and linearity of the leading-order deformation).

Most tests call :func:`compare.cli.main` in-process (fast); a few run the real console
script ``tubeflow`` and ``python -m compare`` in a subprocess.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from clirun import cli

import compare.report as report
from mor import solve

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
CONTRACT_KEYS = {"method", "alpha", "K", "D", "V", "dP_extra", "converged", "error_estimate",
                 "reflections", "modes", "elapsed_s"}
DEFAULT_TOL = 1e-10  # the documented default of ``tubeflow solve --tol``
REL = 1e-12          # CLI vs API: same deterministic computation, only float formatting between


def _tubeflow() -> str:
    exe = shutil.which("tubeflow")
    if exe is None:
        exe = str(Path(sys.executable).parent / "tubeflow")
    assert Path(exe).exists(), "console script tubeflow is not installed"
    return exe


def _no_constants(name: str):
    raise ValueError(f"non-standard JSON constant {name} in the output")


def strict_json(text: str):
    """Parse exactly one standard JSON document (no NaN/Infinity, no trailing data)."""
    return json.loads(text, parse_constant=_no_constants)




def solve_json(capsys, *args: str) -> dict:
    rc, out, err = cli(capsys, "solve", *args, "--json")
    assert rc == 0, err
    assert err == ""
    res = strict_json(out)
    assert isinstance(res, dict)
    return res


def close(a: float, b: float, rel: float = REL) -> bool:
    return math.isclose(a, b, rel_tol=rel, abs_tol=0.0)


def assert_one_line_error(rc: int, out: str, err: str) -> None:
    assert rc == 2
    assert out == ""
    assert err.endswith("\n") and err.count("\n") == 1, repr(err)
    assert err.strip()


# =========================================================================== solve --json
def test_json_contract_keys_and_types(capsys):
    res = solve_json(capsys, "--method", "mor", "--alpha", "0.6", "--force", "10")
    assert CONTRACT_KEYS <= res.keys()
    assert res["method"] == "mor"
    assert res["alpha"] == 0.6
    assert res["converged"] is True
    assert type(res["modes"]) is int and res["modes"] >= 1
    assert type(res["reflections"]) is int and res["reflections"] >= 1
    for k in ("K", "D", "V", "dP_extra", "error_estimate", "elapsed_s"):
        assert isinstance(res[k], float) and math.isfinite(res[k]), k
    assert 0 <= res["error_estimate"] <= DEFAULT_TOL
    assert res["elapsed_s"] >= 0
    assert "samples" not in res


def test_stdout_is_exactly_one_json_object(capsys):
    rc, out, err = cli(capsys, "solve", "--alpha", "0.4", "--sample", "0.5", "--json")
    assert rc == 0 and err == ""
    assert out.endswith("\n") and out.count("\n") == 1
    doc, end = json.JSONDecoder().raw_decode(out)
    assert isinstance(doc, dict)
    assert out[end:].strip() == ""


@pytest.mark.parametrize(("alpha", "force", "tol"), [(0.3, 0.0, None), (0.6, 10.0, None),
                                                     (0.8, -50.0, None), (0.5, 3.0, 1e-6)])
def test_json_matches_python_api(capsys, alpha, force, tol):
    args = ["--alpha", repr(alpha), f"--force={force!r}"] + ([] if tol is None else ["--tol", repr(tol)])
    res = solve_json(capsys, *args)
    s = solve(alpha, force, tol=DEFAULT_TOL if tol is None else tol)
    for k in ("K", "D", "V", "dP_extra"):
        assert close(res[k], getattr(s, k)), (k, res[k], getattr(s, k))
    assert res["modes"] == s.modes
    assert res["converged"] == s.converged
    assert res["error_estimate"] <= (DEFAULT_TOL if tol is None else tol)


@pytest.mark.parametrize("force", [10.0, -107.7])
def test_velocity_under_a_body_force_agrees_across_routes(capsys, force):
    """V under a body force from the CLI's two independent routes, within their estimates; the
    seed's Fig 2.9 point f = -107.7 has V = 0 (n <= 6 truncation, ~0.3 %)."""
    m = solve_json(capsys, "--alpha", "0.6", f"--force={force!r}")
    b = solve_json(capsys, "--alpha", "0.6", f"--force={force!r}", "--method", "bie")
    scale = abs(m["V_hat"]) + abs(m["V_tilde"])
    assert abs(m["V"] - b["V"]) <= 2 * (m["error_estimate"] + b["error_estimate"]) * scale + 1e-13
    # K and D do not depend on the force
    base = solve_json(capsys, "--alpha", "0.6")
    assert close(m["K"], base["K"]) and close(m["D"], base["D"])
    if force == -107.7:
        assert abs(m["V"]) < 5e-3


@pytest.mark.parametrize(("alpha", "force"), [(0.6, 31.0), (0.3, -20.0), (0.9, 5.0)])
def test_inverse_problem_reproduces_force(capsys, alpha, force):
    """--velocity V(f) gives back f, and the same K, D and pressure drop."""
    fwd = solve_json(capsys, "--alpha", str(alpha), f"--force={force!r}")
    inv = solve_json(capsys, "--alpha", str(alpha), f"--velocity={fwd['V']!r}")
    assert close(inv["V"], fwd["V"])
    assert math.isclose(inv["force"], force, rel_tol=1e-9, abs_tol=1e-9)
    for k in ("K", "D", "dP_extra"):
        assert math.isclose(inv[k], fwd[k], rel_tol=1e-9, abs_tol=1e-12), k


def test_velocity_then_force_round_trip(capsys):
    inv = solve_json(capsys, "--alpha", "0.5", "--velocity", "0.25")
    assert close(inv["V"], 0.25)
    # the reported body force satisfies the force balance (2.43)-(2.46)
    assert close(inv["force"], 9 * (inv["K"] * 0.25 - inv["D"]) / (2 * 0.5**2), 1e-10)
    fwd = solve_json(capsys, "--alpha", "0.5", f"--force={inv['force']!r}")
    assert math.isclose(fwd["V"], 0.25, rel_tol=1e-10)


def test_murata_first_reflection_is_unbounded_faxen(capsys):
    """The first reflection is the unbounded sphere: K = 1, D = 1 - 2 alpha^2 / 3."""
    for alpha in (0.2, 0.7):
        res = solve_json(capsys, "--alpha", str(alpha))
        assert math.isclose(res["murata"]["K"], 1.0, rel_tol=1e-12)
        assert math.isclose(res["murata"]["D"], 1 - 2 * alpha**2 / 3, rel_tol=1e-12)
        assert 0 < res["reflection_rate"] < 1


def test_no_reflections_flag(capsys):
    res = solve_json(capsys, "--alpha", "0.6", "--no-reflections")
    assert res["reflections"] is None
    assert "reflection_rate" not in res and "murata" not in res
    full = solve_json(capsys, "--alpha", "0.6")
    assert close(res["K"], full["K"]) and close(res["V"], full["V"])


# =========================================================================== --sample
def test_samples_in_given_order_match_api(capsys):
    alpha, force = 0.6, 10.0
    res = solve_json(capsys, "--alpha", str(alpha), "--force", str(force),
                     "--sample", "2.0", "0.5", "--sample", "1.0", "--sample", "0.5", "3.0")
    thetas = [2.0, 0.5, 1.0, 0.5, 3.0]
    assert [row["theta"] for row in res["samples"]] == thetas
    expected = solve(alpha, force, tol=DEFAULT_TOL).surface_displacement(np.array(thetas))
    got = np.array([row["u_r"] for row in res["samples"]])
    scale = np.abs(expected).max()
    assert scale > 0
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12 * scale)
    assert set(res["samples"][0]) == {"theta", "u_r"}


@pytest.mark.parametrize(("alpha", "force"), [(0.6, 0.0), (0.6, 25.0), (0.35, -40.0)])
def test_displacement_is_odd_about_equator(capsys, alpha, force):
    t = [0.0, 0.2, 0.7, 1.1, 1.5]
    mirror = [math.pi - x for x in t]
    res = solve_json(capsys, "--alpha", str(alpha), f"--force={force!r}",
                     "--sample", *map(repr, t), "--sample", *map(repr, mirror), repr(math.pi / 2))
    u = np.array([row["u_r"] for row in res["samples"]])
    front, back, equator = u[:5], u[5:10], u[10]
    scale = np.abs(u).max()
    assert scale > 1e-6  # non-trivial deformation
    np.testing.assert_allclose(back, -front, rtol=0, atol=1e-10 * scale)
    assert abs(equator) <= 1e-10 * scale


def test_displacement_is_affine_in_force(capsys):
    """Stokes flow and linear elasticity: u_r(f) = u_0 + f u_1."""
    thetas = ["0", "0.4", "1.2"]

    def u(f):
        res = solve_json(capsys, "--alpha", "0.5", f"--force={f!r}", "--sample", *thetas)
        return np.array([row["u_r"] for row in res["samples"]])

    u0, u10, u30 = u(0.0), u(10.0), u(30.0)
    assert np.abs(u10 - u0).max() > 1e-8
    np.testing.assert_allclose(u30 - u0, 3 * (u10 - u0), rtol=0, atol=1e-10 * np.abs(u30).max())


def test_critical_force_zeroes_front_displacement(capsys):
    res = solve_json(capsys, "--alpha", "0.6", "--critical-force")
    fstar = res["critical_force"]
    assert math.isfinite(fstar)
    ref = solve_json(capsys, "--alpha", "0.6", "--sample", "0")["samples"][0]["u_r"]
    at = solve_json(capsys, "--alpha", "0.6", f"--force={fstar!r}", "--sample", "0")["samples"][0]["u_r"]
    assert abs(ref) > 1e-6
    assert abs(at) <= 1e-8 * abs(ref)


def test_traction_samples(capsys):
    thetas = [0.0, 0.8, 2.0, math.pi]
    res = solve_json(capsys, "--alpha", "0.6", "--force", "5", "--sample", *map(repr, thetas), "--traction")
    rows = res["samples"]
    assert set(rows[0]) == {"theta", "u_r", "sigma_rr", "sigma_rtheta"}
    rr, rt = solve(0.6, 5.0, tol=DEFAULT_TOL).traction(np.array(thetas))
    scale = max(np.abs(rr).max(), np.abs(rt).max())
    np.testing.assert_allclose([r["sigma_rr"] for r in rows], rr, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose([r["sigma_rtheta"] for r in rows], rt, rtol=0, atol=1e-12 * scale)
    # axisymmetry: no shear traction at the poles
    assert abs(rows[0]["sigma_rtheta"]) <= 1e-8 * scale
    assert abs(rows[-1]["sigma_rtheta"]) <= 1e-8 * scale
    assert abs(rows[1]["sigma_rtheta"]) > 1e-6 * scale


def test_eps_validity_indicators(capsys):
    alpha, eps = 0.7, 0.02   # indicators below the warning threshold (0.3)
    res = solve_json(capsys, "--alpha", str(alpha), "--eps", str(eps))
    delta = (1 - alpha) / alpha
    assert math.isclose(res["validity"]["eps_alpha"], eps * alpha, rel_tol=1e-12)
    assert math.isclose(res["validity"]["eps_delta_m52"], eps * delta**-2.5, rel_tol=1e-12)


def test_first_order_and_residuals(capsys):
    res = solve_json(capsys, "--alpha", "0.4", "--first-order", "--residuals")
    for k in ("V1", "residual_sphere", "residual_wall"):
        assert isinstance(res[k], float) and math.isfinite(res[k]), k
    assert 0 <= res["residual_wall"] < 1e-6


def test_text_output(capsys):
    rc, out, err = cli(capsys, "solve", "--alpha", "0.6", "--force", "10", "--sample", "0", "1")
    assert rc == 0 and err == ""
    values = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 2:
            values[parts[0]] = parts[1]
    s = solve(0.6, 10.0, tol=DEFAULT_TOL)
    for k in ("K", "D", "V", "dP_extra"):
        assert math.isclose(float(values[k]), getattr(s, k), rel_tol=1e-11), k
    assert "samples:" in out and "u_r" in out


# =========================================================================== errors
@pytest.mark.parametrize(("args", "names"), [
    (["--alpha", "0"], "alpha"),
    (["--alpha", "1"], "alpha"),
    (["--alpha=-0.5"], "alpha"),
    (["--alpha", "1.5"], "alpha"),
    (["--alpha", "nan"], "alpha"),
    (["--alpha", "inf"], "alpha"),
    (["--alpha=-inf"], "alpha"),
    (["--alpha", "abc"], "alpha"),
    (["--alpha", "0.5", "--force", "nan"], "force"),
    (["--alpha", "0.5", "--force", "inf"], "force"),
    (["--alpha", "0.5", "--force=-inf"], "force"),
    (["--alpha", "0.5", "--velocity", "nan"], "velocity"),
    (["--alpha", "0.5", "--velocity", "inf"], "velocity"),
    (["--alpha", "0.5", "--tol", "0"], "tol"),
    (["--alpha", "0.5", "--tol=-1e-3"], "tol"),
    (["--alpha", "0.5", "--tol", "0.2"], "tol"),
    (["--alpha", "0.5", "--tol", "0.10001"], "tol"),
    (["--alpha", "0.5", "--tol", "nan"], "tol"),
    (["--alpha", "0.5", "--tol", "inf"], "tol"),
    (["--alpha", "0.5", "--sample", "0.1", "nan"], "sample"),
    (["--alpha", "0.5", "--sample", "inf"], "sample"),
    (["--alpha", "0.5", "--eps=-0.1"], "eps"),
    (["--alpha", "0.5", "--eps", "nan"], "eps"),
    (["--alpha", "0.5", "--bogus"], "bogus"),
    (["--alpha", "0.5", "--Force", "1"], "Force"),
    (["--alpha", "0.5", "extra"], "extra"),
    (["--alpha", "0.5", "--method", "bem"], "method"),
    (["--alpha", "0.5", "--force", "1", "--velocity", "0.5"], "velocity"),
    (["--alpha", "0.5", "--velocity", "0.5", "--force", "1"], "force"),
    (["--alpha", "0.5", "--force", "0", "--velocity", "0.5"], "velocity"),
    ([], "alpha"),
    (["--alpha", "0.999", "--tol", "1e-14"], "tol"),
])
def test_solve_errors_one_line_exit_2(capsys, args, names):
    rc, out, err = cli(capsys, "solve", *args, "--json")
    assert_one_line_error(rc, out, err)
    assert names.lower() in err.lower()


def test_unreachable_tolerance_mentions_convergence(capsys):
    rc, out, err = cli(capsys, "solve", "--alpha", "0.999", "--tol", "1e-14", "--json")
    assert_one_line_error(rc, out, err)
    assert "converge" in err


@pytest.mark.parametrize("args", [["frobnicate"], [], ["--bogus"], ["plot", "contour", "-o", "x.png"]])
def test_top_level_errors(capsys, args):
    assert_one_line_error(*cli(capsys, *args))


def test_allow_unconverged(capsys):
    res = solve_json(capsys, "--alpha", "0.999", "--tol", "1e-14", "--allow-unconverged")
    assert CONTRACT_KEYS <= res.keys()
    assert res["converged"] is False
    est = res["error_estimate"]
    assert isinstance(est, float) and math.isfinite(est) and est > 1e-14
    for k in ("K", "D", "V"):
        assert isinstance(res[k], float) and math.isfinite(res[k]), k
    # an unconverged result is still the law V = D/K at f = 0
    assert close(res["V"], res["D"] / res["K"])


def test_negative_numbers_in_exponent_notation(capsys):
    plain = solve_json(capsys, "--alpha", "0.5", "--force=-100", "--sample", "0.1")
    expo = solve_json(capsys, "--alpha", "0.5", "--force", "-1e2", "--sample", "1e-1")
    assert close(expo["V"], plain["V"])
    # the same angle written in exponent notation
    assert close(expo["samples"][0]["u_r"], plain["samples"][0]["u_r"], 1e-10)


# =========================================================================== help
@pytest.mark.parametrize("args", [["--help"], ["solve", "--help"], ["plot", "--help"]])
def test_help_mentions_units(capsys, args):
    rc, out, err = cli(capsys, *args)
    assert rc == 0
    text = " ".join(out.split()).lower()
    assert "units" in text
    assert "tube radius" in text
    if args[0] == "solve":
        for flag in ("--alpha", "--force", "--velocity", "--tol", "--sample", "--json"):
            assert flag in out


# =========================================================================== console script
def test_console_script_solve_json():
    exe = _tubeflow()
    p = subprocess.run([exe, "solve", "--method", "mor", "--alpha", "0.6", "--force", "10",
                        "--sample", "0", "2.5", "--sample", "1", "--json"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    res = strict_json(p.stdout)
    assert CONTRACT_KEYS <= res.keys()
    s = solve(0.6, 10.0, tol=DEFAULT_TOL)
    for k in ("K", "D", "V", "dP_extra"):
        assert close(res[k], getattr(s, k)), k
    assert [r["theta"] for r in res["samples"]] == [0.0, 2.5, 1.0]
    np.testing.assert_allclose([r["u_r"] for r in res["samples"]],
                               s.surface_displacement(np.array([0.0, 2.5, 1.0])), rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("args", [["solve", "--alpha", "1.5", "--json"],
                                  ["solve", "--alpha", "0.5", "--force", "nan", "--json"],
                                  ["solve", "--alpha", "0.5", "--nope", "--json"],
                                  ["solve", "--alpha", "0.5", "--force", "1", "--velocity", "1", "--json"]])
def test_console_script_errors(args):
    p = subprocess.run([_tubeflow(), *args], capture_output=True, text=True, timeout=120)
    assert_one_line_error(p.returncode, p.stdout, p.stderr)


def test_console_script_help():
    p = subprocess.run([_tubeflow(), "--help"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and "units" in p.stdout.lower()


# =========================================================================== plot
def assert_png(path: Path) -> None:
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    import matplotlib.image as mpimg

    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 50 and img.shape[1] > 50


@pytest.mark.filterwarnings("ignore::RuntimeWarning", "ignore::UserWarning")
@pytest.mark.parametrize("args", [
    ["deformation"],
    ["deformation", "--alpha", "0.4", "--force", "0", "20", "--eps", "0.1"],
    ["stress", "--force", "-39.3", "31"],
    ["phase"],
    ["streamlines", "--force", "0"],
    ["streamlines", "--alpha", "0.5", "--force", "10", "--order", "1", "--frame", "particle"],
])
def test_plot_writes_png(capsys, tmp_path, args):
    out = tmp_path / "fig.png"
    rc, stdout, err = cli(capsys, "plot", *args, "-o", str(out))
    assert rc == 0, err
    assert_png(out)
    assert str(out) in stdout


@pytest.mark.filterwarnings("ignore::RuntimeWarning", "ignore::UserWarning")
@pytest.mark.parametrize("kind", ["streamlines", "stress"])
def test_plot_defaults_png(capsys, tmp_path, kind):
    out = tmp_path / f"{kind}.png"
    rc, _, err = cli(capsys, "plot", kind, "-o", str(out))
    assert rc == 0, err
    assert_png(out)


@pytest.mark.parametrize("args", [
    ["deformation", "-o", "{tmp}/fig.txt"],
    ["deformation", "--alpha", "1.5", "-o", "{tmp}/fig.png"],
    ["deformation", "--alpha", "nan", "-o", "{tmp}/fig.png"],
    ["deformation", "-o", "{tmp}/missing/fig.png"],
    ["deformation"],
    ["phase", "--order", "2", "-o", "{tmp}/fig.png"],
])
def test_plot_errors(capsys, tmp_path, args):
    argv = [a.format(tmp=tmp_path) for a in args]
    assert_one_line_error(*cli(capsys, "plot", *argv))
    assert list(tmp_path.iterdir()) == []


# =========================================================================== python -m compare
def leftovers(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir()
                  if p.name.startswith((".tubeflow-report-", ".tubeflow-old-")))


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    parent = tmp_path_factory.mktemp("compare")
    target = parent / "report"
    p = subprocess.run([sys.executable, "-m", "compare", "--quick", "--out", str(target), "--no-progress"],
                       capture_output=True, text=True, cwd=parent, timeout=600)
    return p, target


def test_compare_quick_exit_and_files(quick_report):
    p, target = quick_report
    results = json.loads((target / "results.json").read_text())
    checks = results["checks"]
    assert checks and all(c["passed"] for c in checks)
    assert p.returncode == 0, p.stdout + p.stderr
    md = (target / "report.md").read_text()
    assert "PASS" in md and "FAIL" not in md
    figures = [line[line.index("(") + 1:-1] for line in md.splitlines() if line.startswith("![")]
    assert figures
    for name in figures:
        assert_png(target / name)
    assert sorted(p.name for p in target.glob("*.png")) == sorted(figures)
    assert leftovers(target.parent) == []
    assert sorted(x.name for x in target.parent.iterdir()) == ["report"]


def test_compare_results_agree_with_solver(quick_report):
    _, target = quick_report
    rows = json.loads((target / "results.json").read_text())["rows"]
    assert len(rows) >= 3
    for r in rows:
        a = r["alpha"]
        s = solve(a, 0.0, tol=DEFAULT_TOL)
        rel = 10 * max(r["error_estimate"], s.error_estimate) + 1e-12
        for k in ("K", "D", "V", "dP_extra"):
            assert math.isclose(r[k], getattr(s, k), rel_tol=rel), (a, k)
        # V at f = 10 from the two routes of the report (each from its own K, D), within their estimates
        scale = abs(r["V"]) + 2 * a**2 * 10 / (9 * r["K"])
        assert abs(r["V_f10"] - r["V_f10_bie"]) <= 2 * (r["error_estimate"] + r["error_estimate_bie"]) * scale + 1e-12
        assert r["error_estimate"] <= 1e-8


def test_compare_results_json_is_standard_json(quick_report):
    _, target = quick_report
    strict_json((target / "results.json").read_text())


def test_compare_rerun_replaces_report(capsys, quick_report, tmp_path):
    _, first = quick_report
    target = tmp_path / "report"
    shutil.copytree(first, target)
    (target / "stale.txt").write_text("from an old run")
    (target / "report.md").write_text("# tubeflow cross-check report\nsentinel: the old report\n")
    rc, out, err = cli(capsys, "compare", "--quick", "--out", str(target), "--no-progress")
    assert rc == 0, err
    assert not (target / "stale.txt").exists()
    text = (target / "report.md").read_text()
    assert text.startswith("# tubeflow cross-check report") and "sentinel" not in text
    assert json.loads((target / "results.json").read_text())["rows"]
    assert leftovers(tmp_path) == []
    assert sorted(x.name for x in tmp_path.iterdir()) == ["report"]


def _unwritable_dir(tmp_path: Path) -> Path:
    d = tmp_path / "locked"
    d.mkdir()
    d.chmod(0o500)
    candidates = [d, Path("/proc"), Path("/sys")]
    for c in candidates:
        try:
            probe = c / ".tubeflow-probe"
            probe.mkdir()
        except OSError:
            return c
        probe.rmdir()
    pytest.skip("no unwritable folder available")


def _listing(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir())


def test_compare_unwritable_parent(capsys, tmp_path):
    parent = _unwritable_dir(tmp_path)
    try:
        rc, out, err = cli(capsys, "compare", "--quick", "--out", str(parent / "report"), "--no-progress")
        assert_one_line_error(rc, out, err)
        assert leftovers(parent) == []
        assert not (parent / "report").exists()
        if parent == tmp_path / "locked":
            assert _listing(parent) == []
    finally:
        (tmp_path / "locked").chmod(0o700)


@pytest.mark.parametrize("make", ["missing", "file"])
def test_compare_missing_parent(capsys, tmp_path, make):
    if make == "file":
        (tmp_path / "notadir").write_text("x")
        out_dir = tmp_path / "notadir" / "report"
    else:
        out_dir = tmp_path / "missing" / "report"
    rc, out, err = cli(capsys, "compare", "--quick", "--out", str(out_dir), "--no-progress")
    assert_one_line_error(rc, out, err)
    assert _listing(tmp_path) == (["notadir"] if make == "file" else [])


@pytest.fixture
def fast_report(monkeypatch):
    """The report job on one radius with stub figures (the file handling is what is tested)."""
    monkeypatch.setattr(report, "QUICK_ALPHAS", (0.3,))

    def figures(folder, rows, quick, **extras):
        (folder / "stub.png").write_bytes(PNG_SIGNATURE)
        return ["stub.png"]

    monkeypatch.setattr(report, "draw", figures)
    monkeypatch.setattr(report, "_extras", lambda quick, progress: ((), (), None, []))


def test_compare_failure_midway_leaves_nothing(capsys, tmp_path, monkeypatch, fast_report):
    def broken(folder, rows, quick, **extras):
        (folder / "half.png").write_bytes(b"partial")
        raise OSError("No space left on device")

    monkeypatch.setattr(report, "draw", broken)
    rc, out, err = cli(capsys, "compare", "--quick", "--out", str(tmp_path / "report"), "--no-progress")
    assert_one_line_error(rc, out, err)
    assert _listing(tmp_path) == []


def test_compare_failure_midway_keeps_old_report(capsys, tmp_path, monkeypatch, fast_report):
    target = tmp_path / "report"
    assert cli(capsys, "compare", "--quick", "--out", str(target), "--no-progress")[0] == 0
    before = {p.name: p.read_bytes() for p in target.iterdir()}

    def broken(folder, rows, quick, **extras):
        raise OSError("No space left on device")

    monkeypatch.setattr(report, "draw", broken)
    assert_one_line_error(*cli(capsys, "compare", "--quick", "--out", str(target), "--no-progress"))
    assert {p.name: p.read_bytes() for p in target.iterdir()} == before
    assert _listing(tmp_path) == ["report"]


def test_compare_failed_swap_restores_old_report(capsys, tmp_path, monkeypatch, fast_report):
    target = tmp_path / "report"
    assert cli(capsys, "compare", "--quick", "--out", str(target), "--no-progress")[0] == 0
    before = {p.name: p.read_bytes() for p in target.iterdir()}
    real_replace = os.replace

    def replace(src, dst, *a, **k):
        if Path(src).name.startswith(".tubeflow-report-"):
            raise OSError("simulated failure of the final rename")
        return real_replace(src, dst, *a, **k)

    monkeypatch.setattr(os, "replace", replace)
    rc, out, err = cli(capsys, "compare", "--quick", "--out", str(target), "--no-progress")
    monkeypatch.setattr(os, "replace", real_replace)
    assert rc == 2
    assert leftovers(tmp_path) == []
    assert target.is_dir() and {p.name: p.read_bytes() for p in target.iterdir()} == before


def test_compare_does_not_delete_unrelated_folder(capsys, tmp_path, fast_report):
    target = tmp_path / "thesis"
    target.mkdir()
    (target / "chapter2.tex").write_text("months of work")
    cli(capsys, "compare", "--quick", "--out", str(target), "--no-progress")
    assert (target / "chapter2.tex").read_text() == "months of work"


def test_compare_folder_permissions_follow_umask(capsys, tmp_path, fast_report):
    old = os.umask(0o022)
    try:
        target = tmp_path / "report"
        assert cli(capsys, "compare", "--quick", "--out", str(target), "--no-progress")[0] == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(target.stat().st_mode) == 0o755
