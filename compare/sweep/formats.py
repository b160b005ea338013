"""Sweep results files: ``.csv``, ``.json`` and ``.nc`` (netCDF through xarray, the optional
extra ``netcdf``; the swept parameters are the coordinates), written atomically and read
back typed (numbers, bools, None)."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from .grid import Grid, SweepError

FORMATS = {".csv": "csv", ".json": "json", ".nc": "netcdf", ".nc4": "netcdf", ".netcdf": "netcdf"}


def output_format(path: str | Path) -> str:
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise SweepError(f"output {str(path)!r}: unknown format {ext or '(no extension)'}; "
                         f"use .csv, .json or .nc")
    return FORMATS[ext]


def _cell(text: str) -> Any:
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _jsonable(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return repr(v)      # "inf", "-inf", "nan": strict JSON, read back by float()
    return v


def _unjson(v: Any) -> Any:
    if v in ("inf", "-inf", "nan"):
        return float(v)
    return v


def read_rows(path: str | Path) -> list[dict[str, Any]]:
    """The rows of a sweep output (CSV, JSON or netCDF), typed (numbers, bools, None)."""
    import csv

    fmt = output_format(path)
    p = Path(path)
    if fmt == "csv":
        with p.open(newline="") as f:
            return [{k: _cell(v) for k, v in row.items()} for row in csv.DictReader(f)]
    if fmt == "json":
        data = json.loads(p.read_text())
        return [{k: _unjson(v) for k, v in row.items()} for row in data["rows"]]
    return _read_netcdf(p)


def _columns(rows: Iterable[Mapping[str, Any]], first: Sequence[str]) -> list[str]:
    cols = list(first)
    seen = set(cols)
    for r in rows:
        for k in r:
            if k not in seen:
                seen.add(k)
                cols.append(k)
    tail = [c for c in ("error", "warning", "scene") if c in seen]
    return [c for c in cols if c not in tail] + tail


def _csv_text(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _atomic_write(path: Path, write) -> None:
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_rows(path: str | Path, rows: Sequence[Mapping[str, Any]], grids: Sequence[Grid],
               base: Mapping[str, Any]) -> None:
    """Write the rows (sorted by index) atomically in the format of ``path``'s extension."""
    import csv

    p = Path(path)
    fmt = output_format(p)
    cols = _columns(rows, ["index", *(g.key for g in grids)])

    def csv_write(tmp: Path) -> None:
        with tmp.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(cols)
            for r in rows:
                w.writerow([_csv_text(r.get(c)) for c in cols])

    def json_write(tmp: Path) -> None:
        doc = {"tubeflow": "sweep", "scene": {k: _jsonable(v) for k, v in base.items()},
               "grid": {g.key: [_jsonable(v) for v in g.values] for g in grids},
               "columns": cols,
               "rows": [{c: _jsonable(r.get(c)) for c in cols} for r in rows]}
        tmp.write_text(json.dumps(doc, allow_nan=False, indent=1) + "\n")

    if fmt == "csv":
        _atomic_write(p, csv_write)
    elif fmt == "json":
        _atomic_write(p, json_write)
    else:
        _atomic_write(p, lambda tmp: _write_netcdf(tmp, rows, cols, grids, base))


def require_xarray():
    try:
        import xarray
    except ImportError:
        raise SweepError("netCDF output needs xarray: pip install 'tubeflow[netcdf]'") from None
    return xarray


def _write_netcdf(tmp: Path, rows, cols, grids: Sequence[Grid], base) -> None:
    import numpy as np

    xr = require_xarray()
    shape = tuple(len(g.values) for g in grids)
    coords = {g.key: np.asarray(g.values) for g in grids}
    pos = {}
    for r in rows:
        pos[r["index"]] = r
    data_vars = {}
    skip = {g.key for g in grids} | {"index"}
    for c in cols:
        if c in skip:
            continue
        vals = [pos.get(i, {}).get(c) for i in range(int(np.prod(shape)))]
        present = [v for v in vals if v is not None]
        if present and all(isinstance(v, bool) for v in present):
            arr = np.array([-1 if v is None else int(v) for v in vals], dtype=np.int8)
            attrs = {"flag": "1 true, 0 false, -1 missing"}
        elif all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
            arr = np.array([np.nan if v is None else float(v) for v in vals])
            attrs = {}
        else:
            arr = np.array(["" if v is None else str(v) for v in vals], dtype=object)
            attrs = {}
        name = c.replace("[", "_").replace("]", "")
        if name != c:
            attrs["column"] = c
        data_vars[name] = (tuple(g.key for g in grids), arr.reshape(shape), attrs)
    ds = xr.Dataset(data_vars, coords=coords,
                    attrs={"tubeflow": "sweep", "scene": json.dumps({k: _jsonable(v) for k, v in base.items()})})
    ds.to_netcdf(tmp)


def _read_netcdf(p: Path) -> list[dict[str, Any]]:
    import numpy as np

    xr = require_xarray()
    with xr.open_dataset(p) as ds:
        ds = ds.load()
    dims = list(ds.sizes)
    keys = [d for d in dims]
    grids = [ds[d].values for d in keys]
    rows = []
    for i, idx in enumerate(np.ndindex(*(len(g) for g in grids))):
        row: dict[str, Any] = {"index": i}
        for k, g, j in zip(keys, grids, idx):
            v = g[j]
            row[k] = v.item() if hasattr(v, "item") else v
        for name, var in ds.data_vars.items():
            col = var.attrs.get("column", name)
            v = var.values[idx]
            v = v.item() if hasattr(v, "item") else v
            if "flag" in var.attrs:
                v = None if v == -1 else bool(v)
            elif isinstance(v, float) and math.isnan(v):
                v = None
            elif isinstance(v, bytes):
                v = v.decode()
            row[col] = v
        if row.get("scene"):
            rows.append(row)
    return rows
