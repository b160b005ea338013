"""dclab's text formats for lookup tables and isoelastics, written and read by tubeflow.

dclab (the RT-DC analysis library) reads both with its ``load_mtext``: comment lines ``#``;
a JSON metadata block between ``# BEGIN METADATA`` and ``# END METADATA`` (each line behind
``# ``) with at least ``channel_width`` [um], ``flow_rate`` [uL/s], ``fluid_viscosity``
[mPa s] and their ``*_unit`` keys, ``identifier`` (tables) or ``lut identifier``
(isoelastics); the last comment line names the tab-separated columns with their units in
brackets (``area_um [um^2]``, ``deform``, ``volume [um^3]``, ``emodulus [kPa]``); then the
data, one point per line.  A table is loaded by
``dclab.features.emodulus.get_emodulus(..., lut_data=PATH)``, isoelastics by
``dclab.isoelastics.Isoelastics([PATH])``.  tubeflow adds its own keys: the model and its
parameters, the conversion of :meth:`cytometry.channel.Channel.record`, the conventions, the
validity summary, the tolerance and its version.
"""

from __future__ import annotations

import datetime
import json
from pathlib import Path

import numpy as np

from harmonic.exceptions import ParameterError

from .table import Table, _nanmax, isoelastics
from .table import refine as refine_table

COLUMNS = {"area_um": "area_um [um^2]", "volume": "volume [um^3]", "deform": "deform",
           "emodulus": "emodulus [kPa]"}
FEATURES = ("area_um", "volume")


def identifier(table: Table) -> str:
    """A short identifier: ``tubeflow-<model>-<channel>`` (dclab registers LUTs by it)."""
    ch = table.channel
    return f"tubeflow-{table.model.name}-{ch.shape}{ch.width * 1e6:g}um"


def metadata(table: Table, kind: str, feature: str) -> dict:
    """dclab's metadata keys plus tubeflow's record of the table."""
    ch = table.channel
    meta = {
        "channel_width": ch.width * 1e6, "channel_width_unit": "um",
        "flow_rate": ch.flow_rate * 1e9, "flow_rate_unit": "uL/s",
        "fluid_viscosity": ch.viscosity * 1e3, "fluid_viscosity_unit": "mPa s",
        "date": datetime.date.today().isoformat(),
        "dimensionality": "2Daxis",
        "identifier": identifier(table),
        "method": "numerical (boundary integrals + finite elements, fsi route B)" if table.model.name == "finite"
        else "analytical (semi-analytic: method of reflections + harmonic elasticity)",
        "model": {"linear": "linear elastic", "coated": "poroelastic coating (linear)",
                  "finite": "hyper-elastic (incompressible neo-Hookean), finite deformation"}.get(
            table.model.name, table.model.name),
        "software": "tubeflow",
        "summary": f"{kind} of the tubeflow '{table.model.name}' model, {feature} vs deform",
        "tubeflow": table.meta(),
    }
    if kind == "isoelastics":
        meta["lut identifier"] = meta["identifier"]
    return meta


def _header(meta: dict, columns: list[str], notes: list[str]) -> str:
    lines = [f"# {n}" for n in notes] + ["#", "# BEGIN METADATA"]
    text = json.dumps(meta, indent=2, sort_keys=True, allow_nan=False, default=float)
    lines += ["# " + ln for ln in text.splitlines()]
    lines += ["# END METADATA", "#", "# " + "\t".join(COLUMNS[c] for c in columns)]
    return "\n".join(lines) + "\n"


def _rows(data: np.ndarray) -> str:
    return "".join("\t".join(f"{v:.9e}" for v in row) + "\n" for row in data)


def _feature(feature: str) -> str:
    if feature not in FEATURES:
        raise ParameterError(f"feature must be one of {FEATURES}, got {feature!r}")
    return feature


def lut_points(table: Table, feature: str = "area_um", small_strain_only: bool = False) -> np.ndarray:
    """``(x, deform, emodulus kPa)`` of the table's physical points (``x`` in um^2 or um^3)."""
    _feature(feature)
    keep = table.valid & (table.small_strain if small_strain_only else True)
    x = table.area * 1e12 if feature == "area_um" else table.volume * 1e18
    E = np.broadcast_to(table.young[None, :] / 1e3, x.shape)
    return np.column_stack([x[keep], table.deform[keep], E[keep]])


def write_lut(table: Table, path: str | Path, feature: str = "area_um",
              small_strain_only: bool = False, refine: int = 4) -> Path:
    """Write the table in dclab's LUT format (only points whose imaged curve is simple and
    clear of the wall; with ``small_strain_only`` also only those within the indicators).

    ``refine``: write the rows of an ``alpha`` grid this many times denser
    (:func:`cytometry.table.refine`), for dclab's linear interpolation; a non-linear model's
    table is refined in ``alpha`` and ``E`` alike (:func:`cytometry.table.refine_features`)."""
    path = Path(path)
    table = refine_table(table, refine)
    data = lut_points(table, feature, small_strain_only)
    if data.shape[0] < 3:
        raise ParameterError("the table has fewer than 3 physical points: nothing to interpolate")
    meta = metadata(table, "lookup table", feature)
    meta["tubeflow"]["lut_points"] = {"written": int(data.shape[0]), "small_strain_only": small_strain_only,
                                      "alpha_refinement": refine,
                                      "error_estimate_with_refinement": _nanmax(table.error_estimate)}
    notes = [f"Lookup table written by tubeflow {meta['tubeflow']['tubeflow_version']} (model "
             f"'{table.model.name}').",
             "Points: the (alpha, E) grid; a curve crossing the wall or itself is left out."]
    if table.point_estimate is not None:
        notes += ["Finite deformation: one fsi solve per grid point; points fsi does not reach (or",
                  "converge) are left out, never extrapolated (metadata: tubeflow.finite, flags)."]
    notes += [
             "Small-strain indicators (2.34), (2.37) beyond 0.3 are counted in the metadata."]
    path.write_text(_header(meta, [feature, "deform", "emodulus"], notes) + _rows(data))
    return path


def write_isoelastics(table: Table, path: str | Path, young, feature: str = "area_um") -> Path:
    """Write isoelastics (lines of constant modulus ``young``, Pa) in dclab's format."""
    path = Path(path)
    _feature(feature)
    lines = isoelastics(table, young)
    rows = []
    for E, line in zip(np.atleast_1d(np.asarray(young, dtype=float)), lines):
        x = line[:, 0] * 1e12 if feature == "area_um" else line[:, 2] * 1e18
        rows.append(np.column_stack([x, line[:, 1], np.full(x.size, E / 1e3)]))
    data = np.vstack(rows)
    meta = metadata(table, "isoelastics", feature)
    notes = [f"Isoelastics written by tubeflow {meta['tubeflow']['tubeflow_version']} (model "
             f"'{table.model.name}'), one line per modulus over the table's sizes."]
    path.write_text(_header(meta, [feature, "deform", "emodulus"], notes) + _rows(data))
    return path


def read(path: str | Path) -> tuple[np.ndarray, dict, list[str]]:
    """Data, metadata and column names of a file in dclab's format (no dclab needed)."""
    text = Path(path).read_text().splitlines()
    meta_lines, header, injson, data_start = [], None, False, None
    for i, line in enumerate(text):
        if not line.strip():
            continue
        if not line.startswith("#"):
            data_start = i
            break
        if line.startswith("# BEGIN METADATA"):
            injson = True
            continue
        if line.startswith("# END METADATA"):
            injson = False
            continue
        if injson:
            meta_lines.append(line[1:].strip())
        else:
            header = line
    if data_start is None or header is None or not meta_lines:
        raise ParameterError(f"{path}: not a lookup-table/isoelastics file (metadata, header or data missing)")
    cols = [c.split(" ")[0] for c in header.lstrip("# ").split("\t")]
    data = np.loadtxt(text[data_start:], ndmin=2)
    return data, json.loads("\n".join(meta_lines)), cols
