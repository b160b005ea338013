"""Tables, the inverse query and dclab's loaders: round trips E -> (area, deform) -> E."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from cytometry import dclabfmt
from cytometry.channel import Channel
from cytometry.inverse import Inverse
from cytometry.models import CoatedModel, LinearModel, get_model
from cytometry.table import compute, isoelastics
from harmonic import contour
from harmonic.exceptions import ParameterError
from harmonic.validity import ValidityWarning

CHANNEL = Channel.from_user_units(width_um=20, flow_rate_ul_s=0.04, viscosity_mpa_s=15)


@pytest.fixture(scope="module")
def table():
    return compute(LinearModel(), CHANNEL, alpha=(0.15, 0.85, 36), young=(1e3, 10e3, 51))


def forward(model, alpha, young):
    """The imaged (area m^2, deform) of one cell straight from the model (no table)."""
    sh = model.shapes(alpha, CHANNEL.eps(young, model.young_per_shear), tol=1e-10)
    f = contour.features(sh.z, sh.rho, quadrature="spectral")
    return float(f.area_convex[0]) * CHANNEL.radius**2, float(f.deformation_convex[0]), bool(f.convex[0])


@pytest.fixture(scope="module")
def cells():
    rng = np.random.default_rng(3)
    out = []
    for a, E in zip(rng.uniform(0.2, 0.8, 40), np.exp(rng.uniform(np.log(1.2e3), np.log(8.5e3), 40))):
        A, D, convex = forward(LinearModel(), a, E)
        out.append((a, E, A, D, convex))
    return np.array(out)


def test_deformation_is_second_order_in_eps(table):
    """deform ~ eps^2 at small strain (the circle minimises 1 - circularity): D E^2 tends to a
    constant as E grows (the correction decays at least like eps ~ 1/E)."""
    c = table.deform[10] * table.young**2
    step = np.abs(np.diff(c)) / c[-1]          # Cauchy increments on the geometric E grid
    assert np.polyfit(np.log(table.young[-30:]), np.log(step[-30:]), 1)[0] < -0.9
    assert step[-1] < 1e-4


def test_inverse_round_trip_and_error_estimate(table, cells):
    inv = Inverse(table)
    for a, E, A, D, convex in cells:
        r = inv(A, D, warn=False)
        err = abs(r.young / E - 1)
        assert err < 1e-4 if convex else err < 1e-3
        assert r.alpha == pytest.approx(a, abs=1e-4)
        if err > 1e-6:
            assert err <= r.interpolation_error           # the coarse-grid bound holds
    many = inv.many(cells[:, 2], cells[:, 3])
    assert np.all(many["status"] == 0)
    assert np.allclose(many["young"], cells[:, 1], rtol=1e-3)


def test_inverse_refuses_and_flags(table):
    inv = Inverse(table)
    with pytest.raises(ParameterError, match="outside the table"):
        inv(400e-12, 0.02)                       # bigger than the channel's largest cell
    with pytest.raises(ParameterError, match="outside the table"):
        inv(100e-12, 1e-5)                       # stiffer than the table's stiffest
    with pytest.raises(ParameterError, match="deform"):
        inv(100e-12, 1.5)
    A, D, _ = forward(LinearModel(), 0.75, 1.5e3)
    with pytest.warns(ValidityWarning, match="eps_delta_m52"):
        r = inv(A, D)
    assert not r.small_strain and r.indicators["eps_delta_m52"] > 0.3


def test_dclab_round_trip_lut(table, cells, tmp_path):
    from dclab.features.emodulus import get_emodulus, load_lut

    path = dclabfmt.write_lut(table, tmp_path / "lut.txt")
    lut, meta = load_lut(str(path))
    assert meta["tubeflow"]["conversion"]["velocity_convention"] == "square-peak"
    assert meta["tubeflow"]["model"]["model"] == "linear" and meta["channel_width"] == pytest.approx(20.0)
    E = get_emodulus(area_um=cells[:, 2] * 1e12, deform=cells[:, 3], medium=15.0, channel_width=20.0,
                     flow_rate=0.04, px_um=0, temperature=None, visc_model=None, lut_data=str(path))
    rel = E * 1e3 / cells[:, 1] - 1
    assert np.all(np.isfinite(rel)) and np.max(np.abs(rel)) < 5e-3
    # dclab's own scaling (E ~ Q mu / W^3) is exact for the linear theory: another channel
    other = Channel.from_user_units(width_um=30, flow_rate_ul_s=0.12, viscosity_mpa_s=5)
    t2 = compute(LinearModel(), other, alpha=(0.3, 0.5, 8), young=(2e3, 3e3, 8))
    E2 = get_emodulus(area_um=t2.area[3, 2] * 1e12, deform=t2.deform[3, 2], medium=5.0, channel_width=30.0,
                      flow_rate=0.12, px_um=0, temperature=None, visc_model=None, lut_data=str(path))
    assert E2 * 1e3 == pytest.approx(t2.young[2], rel=5e-3)


def test_dclab_loads_isoelastics(table, tmp_path):
    from dclab.isoelastics import Isoelastics

    lines_E = [1.5e3, 3e3, 6e3]
    path = dclabfmt.write_isoelastics(table, tmp_path / "iso.txt", lines_E)
    iso = Isoelastics([str(path)])
    got = iso.get(col1="area_um", col2="deform", channel_width=20.0, flow_rate=0.04, viscosity=15.0,
                  lut_identifier=dclabfmt.identifier(table))
    assert len(got) == 3
    ours = isoelastics(table, lines_E)
    for line, mine, E in zip(got, ours, lines_E):
        assert np.allclose(line[:, 2], E / 1e3)
        assert np.allclose(line[:, 1], mine[:, 1], rtol=1e-8)
    # a line measured exactly equals a direct forward solve at a table size
    A, D, _ = forward(LinearModel(), float(table.alpha[7]), 3e3)
    assert ours[1][7, 1] == pytest.approx(D, rel=1e-9) and ours[1][7, 0] == pytest.approx(A, rel=1e-12)
    data, meta, cols = dclabfmt.read(path)
    assert cols == ["area_um", "deform", "emodulus"] and meta["lut identifier"] == dclabfmt.identifier(table)


def test_coated_tends_to_linear_as_darcy_vanishes():
    """A poroelastic particle (no core) with an incompressible skeleton and a vanishing Darcy
    number is the elastic sphere of Chapter 2: a different code path (harmonic.poroelastic vs
    harmonic.elastic, the coated mor closure vs the rigid one), converging linearly in kappa_0."""
    ur, ut, _, _ = LinearModel().displacement(0.6, 1e-10)
    gaps = []
    for k in (1e-5, 1e-6, 1e-7):
        cr, ct, _, _ = CoatedModel(core_fraction=0.0, darcy=k, poisson=0.5).displacement(0.6, 1e-10)
        gaps.append(max(np.abs(cr - ur).max() / np.abs(ur).max(), np.abs(ct - ut).max() / np.abs(ut).max()))
    assert np.polyfit(np.log([1e-5, 1e-6, 1e-7]), np.log(gaps), 1)[0] == pytest.approx(1.0, abs=0.05)
    assert gaps[-1] < 1e-5
    c = CoatedModel(core_fraction=0.5, darcy=1e-3, poisson=0.25)
    assert c.young_per_shear == pytest.approx(2.5)
    t = compute(c, CHANNEL, alpha=(0.3, 0.6, 4), young=(2e3, 8e3, 4))
    assert "eps_thin_coating" in t.indicators and t.meta()["model"]["core_fraction"] == 0.5


def test_models_bad_input():
    with pytest.raises(ParameterError, match="model must be"):
        get_model("neo-hookean")
    with pytest.raises(ParameterError, match="takes no parameters"):
        get_model("linear", darcy=1.0)
    with pytest.raises(ParameterError, match="core_fraction"):
        CoatedModel(core_fraction=1.2)
    with pytest.raises(ParameterError, match="alpha grid"):
        compute(LinearModel(), CHANNEL, alpha=(0.5, 1.2, 5), young=(1e3, 2e3, 3))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ParameterError, match="Young's modulus"):
            compute(LinearModel(), CHANNEL, alpha=(0.3, 0.5, 3), young=(1.0, 2.0, 3))   # kPa as Pa


def test_features_of_a_solver_result_equal_the_table(table):
    """``imaged`` measures mor's own deformed surface (harmonic.elastic.deformed_surface): the
    same numbers as the table's batch path (models.surface_curves) at a table node."""
    from cytometry.models import imaged
    from mor import solve

    i, j = 12, 30
    f = imaged(solve(float(table.alpha[i]), tol=1e-8), float(table.eps[i, j]))
    assert f.area_convex * CHANNEL.radius**2 == pytest.approx(table.area[i, j], rel=1e-12)
    assert f.deformation_convex == pytest.approx(table.deform[i, j], rel=1e-10)
    assert f.volume * CHANNEL.radius**3 == pytest.approx(table.volume[i, j], rel=1e-12)


def test_volume_lut_loads_in_dclab(table, tmp_path):
    from dclab.features.emodulus import get_emodulus

    path = dclabfmt.write_lut(table, tmp_path / "vol.txt", feature="volume", refine=1)
    i, j = 15, 20
    E = get_emodulus(volume=table.volume[i, j] * 1e18, deform=table.deform[i, j], medium=15.0,
                     channel_width=20.0, flow_rate=0.04, px_um=0, temperature=None, visc_model=None,
                     lut_data=str(path))
    assert E * 1e3 == pytest.approx(table.young[j], rel=1e-9)      # a node of the table
