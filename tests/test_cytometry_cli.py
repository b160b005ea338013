"""``tubeflow cytometry lut|isoelastics|emodulus``: files dclab loads, the inverse query, units."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from clirun import cli

CH = ["--channel-width", "20", "--flow-rate", "0.04", "--viscosity", "15"]
GRID = ["--alpha", "0.2:0.8:24", "--emodulus", "1:10:24"]


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("TUBEFLOW_CACHE", str(tmp_path / "cache"))


def test_lut_and_isoelastics_load_in_dclab(capsys, tmp_path):
    from dclab.features.emodulus import load_lut
    from dclab.isoelastics import Isoelastics

    rc, out, err = cli(capsys, "cytometry", "lut", *CH, *GRID, "-o", str(tmp_path / "lut.txt"))
    assert rc == 0, err
    lut, meta = load_lut(out.strip())
    assert lut.shape[1] == 3 and meta["tubeflow"]["conversion"]["flow_rate_m3_s"] == pytest.approx(4e-11)
    rc, out, err = cli(capsys, "cytometry", "isoelastics", *CH, *GRID, "--lines", "2,4",
                       "-o", str(tmp_path / "iso.txt"))
    assert rc == 0, err
    iso = Isoelastics([out.strip()])
    assert len(iso.get(col1="area_um", col2="deform", channel_width=20.0,
                       lut_identifier=meta["identifier"])) == 2


def test_emodulus_query_and_warning(capsys):
    from cytometry.channel import Channel
    from cytometry.models import LinearModel
    from harmonic import contour

    ch = Channel.from_user_units(width_um=20, flow_rate_ul_s=0.04, viscosity_mpa_s=15)
    sh = LinearModel().shapes(0.6, ch.eps(2e3), tol=1e-10)
    f = contour.features(sh.z, sh.rho, quadrature="spectral")
    A, D = float(f.area_convex[0]) * ch.radius**2 * 1e12, float(f.deformation_convex[0])
    rc, out, err = cli(capsys, "cytometry", "emodulus", "--area-um", repr(A), "--deform", repr(D), *CH,
                       *GRID, "--json")
    assert rc == 0, err
    r = json.loads(out)
    assert r["emodulus_kPa"] == pytest.approx(2.0, rel=1e-4)
    assert r["conversion"]["velocity_convention"] == "square-peak" and not r["small_strain"]
    assert "outside its range" in err and "eps_delta_m52" in err          # flagged, one line
    rc2, out2, _ = cli(capsys, "cytometry", "emodulus", "--area-um", repr(A), "--deform", repr(D), *CH, *GRID)
    assert rc2 == 0 and "kPa" in out2 and "indicator" in out2             # cached table: same answer
    assert np.isclose(float(out2.split()[1]), r["emodulus_kPa"], rtol=1e-6)


@pytest.mark.parametrize(
    "args, match",
    [
        (["--flow-rate", "4e-11"], "flow rate = .* implausible"),          # m^3/s given to a uL/s flag
        (["--channel-width", "2e-5"], "channel width"),
        (["--viscosity", "0.015"], "viscosity"),
        (["--area-um", "5000"], "outside the table"),
        (["--deform", "1.2"], "--deform"),
        (["--model", "finite", "--core-fraction", "0.5"], "--core-fraction applies to --model coated"),
        (["--darcy", "0.1"], "--darcy applies to --model coated"),
    ],
)
def test_bad_input_one_line(capsys, args, match):
    base = {"--area-um": "100", "--deform": "0.02", "--channel-width": "20", "--flow-rate": "0.04",
            "--viscosity": "15"}
    base.update(dict(zip(args[::2], args[1::2])))
    argv = ["cytometry", "emodulus", *[x for kv in base.items() for x in kv], *GRID]
    rc, out, err = cli(capsys, *argv)
    assert rc == 2
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("tubeflow: error:")
    assert re.search(match, lines[0]), lines[0]
