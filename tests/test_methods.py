"""The method registry (harmonic.methods): a scene is checked against what its method
registered, a new method registers and runs, and the CLI hooks of bie on general bodies and of
fsi route B answer as their APIs do."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from clirun import cli

import compare  # noqa: F401 - registers the built-in methods
from compare.run import run
from harmonic import methods
from harmonic.exceptions import ParameterError
from harmonic.scene import Scene


@pytest.mark.parametrize("kwargs, needle", [
    ({"alpha": 0.5, "method": "bem"}, "mor, bie, unbounded, lubrication, auto, coupled"),
    ({"alpha": 0.5, "variant": "wall"}, "variant needs method 'bie'"),
    ({"alpha": 0.5, "method": "bie", "variant": "fem"}, "variant must be one of green, wall, unbounded"),
    ({"alpha": 0.5, "shape": "prolate", "aspect": 2.0}, "shape 'prolate' needs method 'bie' or 'auto'"),
    ({"alpha": 0.5, "method": "bie", "aspect": 2.0}, "aspect is the spheroids'"),
    ({"alpha": 0.5, "beta": 0.1}, "beta (off-axis position) needs method 'unbounded'"),
    ({"flow": "shear"}, "flow 'shear' needs method 'unbounded'"),
    ({"alpha": 0.5, "method": "unbounded", "force": 1.0}, "solves the free particle"),
    ({"alpha": 0.5, "method": "lubrication", "darcy": 1e-3}, "darcy: method 'lubrication' has no coated particle"),
    ({"alpha": 0.5, "method": "bie", "outputs": ("K", "first_order")}, "'first_order' is not available"),
    ({"alpha": 0.5, "method": "coupled"}, "eps: method 'coupled' needs the strain parameter eps > 0"),
    ({"alpha": 0.5, "method": "coupled", "eps": 0.0}, "eps > 0"),
    ({"alpha": 0.5, "method": "bie", "shape": "curve"}, "shape 'curve' needs the file"),
    ({"alpha": 0.5, "method": "bie", "curve": "x.txt"}, "curve (a generating-curve file) needs shape 'curve'"),
    ({"alpha": 0.5, "method": "bie", "shape": "prolate", "aspect": 2.0, "darcy": 1e-3},
     "a coated particle is a sphere"),
])
def test_scenes_are_checked_against_their_method(kwargs, needle):
    with pytest.raises(ParameterError) as info:
        Scene(**kwargs)
    assert needle in str(info.value)


def test_a_new_method_registers_and_runs():
    """What a method registers is what a scene may ask of it; run() dispatches to its runner."""
    seen = []

    def runner(scene, allow_unconverged, t0):
        seen.append(scene)
        return {"method": scene.method, "V": 1.0 - scene.eps}

    methods.register(methods.Method("toy", "a test method", runner, needs_eps=True, driven=False,
                                    outputs=("K", "D", "V", "dP_extra", "reflections", "validity"), default_tol=1e-4))
    try:
        assert "toy" in methods.names()
        with pytest.raises(ParameterError, match="solves the free particle"):
            Scene(alpha=0.5, method="toy", eps=0.1, force=2.0)
        with pytest.raises(ParameterError, match="eps > 0"):
            Scene(alpha=0.5, method="toy")
        assert run(Scene(alpha=0.5, method="toy", eps=0.25)) == {"method": "toy", "V": 0.75}
        from compare.options import to_scene

        assert to_scene({"alpha": 0.5, "method": "toy", "eps": 0.1}).tol == 1e-4   # the method's default
        with pytest.raises(ParameterError, match="already registered"):
            methods.register(methods.Method("toy", "another", runner))
    finally:
        methods.unregister("toy")
    with pytest.raises(ParameterError, match="method must be one of"):
        Scene(alpha=0.5, method="toy")


def _sphere_file(path, a: float, n: int = 15) -> str:
    t = np.linspace(0.0, math.pi, n)
    np.savetxt(path, np.c_[a * np.sin(t), a * np.cos(t)], header="rho z: a sphere as a generating curve")
    return str(path)


def test_shape_curve_from_a_file_is_the_independent_route(tmp_path, capsys):
    """A sphere read as a generating curve (points, periodic spline; unfolded operators and the
    bordered null vector) against the method of reflections (exact wall operator)."""
    import mor

    f = _sphere_file(tmp_path / "sphere.txt", 0.5)
    rc, out, err = cli(capsys, "solve", "--method", "bie", "--shape", "curve", "--curve", f, "--tol", "1e-8",
                       "--force", "3", "--json")
    assert rc == 0, err
    res = json.loads(out)
    m = mor.solve(0.5, 3.0, tol=1e-12)
    assert res["shape"] == "curve" and res["converged"] and res["alpha"] == pytest.approx(0.5, abs=1e-12)
    for key in ("K", "D", "V"):
        assert res[key] == pytest.approx(getattr(m, key), rel=2e-7), key
    rc, _, err = cli(capsys, "solve", "--method", "bie", "--shape", "curve", "--curve", str(tmp_path / "none.txt"))
    assert rc == 2 and "curve: cannot read" in err and err.count("\n") == 1


@pytest.fixture(scope="module")
def coupled(tmp_path_factory):
    """tubeflow solve --method coupled at alpha = 0.6, eps = 0.2 (one run for the tests below)."""
    import contextlib
    import io

    from compare.cli import main

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        assert main(["solve", "--method", "coupled", "--alpha", "0.6", "--eps", "0.2", "--sample", "0",
                     "--sample", str(math.pi / 3), "--sample", str(math.pi / 2), "--json"]) == 0
    return json.loads(buf.getvalue())


def test_coupled_json(coupled):
    """The finite-deformation JSON (issue 11 item 5): the result beside its eps u0 prediction, the
    departure O(eps^2) (about 1e-3 in V at eps = 0.2), the surface at the sample angles."""
    r = coupled
    assert r["method"] == "coupled" and r["converged"] and r["eps"] == 0.2 and r["tol"] == 1e-6
    assert r["error_estimate"] <= 1e-6 and r["surface_error"] <= r["surface_tol"]
    p = r["prediction"]
    assert abs(r["V"] - p["V"]) == pytest.approx(p["dV"], rel=1e-12)
    assert 1e-5 < p["dV"] < 0.2**2 and 1e-4 < p["dx"] < 0.2**2
    assert r["iterations"] > 0 and r["residual"] < 1e-8 and abs(r["checks"]["volume_change"]) < 1e-8
    front, third, side = r["samples"]
    assert front["rho"] == 0.0 and front["u_rho"] == 0.0 and front["t_rho"] == 0.0
    for row in (front, third, side):        # the displacement is x - X of the material point X(theta)
        th = row["theta"]
        assert row["u_z"] == pytest.approx(row["z"] - 0.6 * math.cos(th), abs=1e-15)
        assert row["u_rho"] == pytest.approx(row["rho"] - 0.6 * math.sin(th), abs=1e-15)
        # the surface and its prediction differ by O(eps^2), within the largest distance dx
        assert math.hypot(row["z"] - row["z_prediction"], row["rho"] - row["rho_prediction"]) <= p["dx"] * (1 + 1e-9)


def test_coupled_failure_prints_the_last_converged_solution(coupled, capsys, monkeypatch):
    """A continuation that stops: one error line naming the cause, and with --json the error,
    the last eps reached and the converged solution there (issue 11)."""
    import fsi
    from harmonic.exceptions import ContinuationError

    last = fsi.solve(0.6, 0.05, route="coupled", tol=1e-6)

    def stops(*a, **k):
        raise ContinuationError("fsi.coupled: the ramp in eps stopped at eps = 0.05 (newton)", "newton", 0.05, last)

    monkeypatch.setattr(fsi, "solve", stops)
    rc, out, err = cli(capsys, "solve", "--method", "coupled", "--alpha", "0.6", "--eps", "0.9", "--json")
    assert rc == 2 and err.startswith("tubeflow: error: fsi.coupled: the ramp") and err.count("\n") == 1
    res = json.loads(out)
    assert res["cause"] == "newton" and res["eps_reached"] == 0.05 and res["converged"] is False
    assert res["last_converged"]["eps"] == 0.05 and res["last_converged"]["V"] == pytest.approx(last.V, rel=1e-15)
