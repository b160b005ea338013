"""A disk cache of tables (platformdirs' user cache), so that repeated command-line queries on
the same channel and model do not re-solve.  Keyed by everything that defines a table: the
model's parameters, the channel conversion, the grid, the tolerance and tubeflow's version."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from .table import Table, compute, version

FIELDS = ("alpha", "young", "eps", "area", "deform", "volume", "area_raw", "deform_raw", "reach",
          "simple", "error_estimate")
OPTIONAL = ("point_estimate", "eps_reached")        # non-linear models


def folder() -> Path:
    from platformdirs import user_cache_dir

    return Path(os.environ.get("TUBEFLOW_CACHE", user_cache_dir("tubeflow"))) / "cytometry"


def key(model, channel, alpha, young, tol) -> str:
    text = json.dumps({"model": model.params(), "channel": channel.record(), "alpha": list(map(float, alpha)),
                       "young": list(map(float, young)), "tol": tol, "version": version()},
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def cached_table(model, channel, *, alpha, young, tol: float | None = None, use_cache: bool = True) -> Table:
    """:func:`cytometry.table.compute`, through the cache (a damaged entry is recomputed); ``tol``
    defaults to the model's own (``default_tol``)."""
    tol = model.default_tol if tol is None else tol
    path = folder() / f"{key(model, channel, alpha, young, tol)}.npz"
    if use_cache and path.is_file():
        try:
            with np.load(path) as d:
                ur, ut = d["u_r"], d["u_t"]
                fields = {k: d[k] for k in FIELDS}
                fields.update({k: d[k] for k in OPTIONAL if k in d.files})
                ind = {k[4:]: d[k] for k in d.files if k.startswith("ind_")}
                flags = [str(f) for f in d["flags"]] if "flags" in d.files else []
                if "finite" in d.files:
                    fields["finite"] = json.loads(str(d["finite"]))
                elapsed = float(d["elapsed_s"]) if "elapsed_s" in d.files else 0.0
            from .table import _indicator_table

            if set(ind) == set(_indicator_table(model, fields["alpha"][:1], fields["eps"][0, :1])):
                return Table(model=model, channel=channel, indicators=ind, tol=tol, elapsed_s=elapsed,
                             flags=flags, displacement=(ur, ut) if ur.size else None, **fields)
        except (OSError, KeyError, ValueError):
            pass
    t = compute(model, channel, alpha=alpha, young=young, tol=tol)
    if use_cache:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            u = t.displacement or (np.zeros(0), np.zeros(0))
            tmp = path.with_suffix(".tmp.npz")
            opt = {k: getattr(t, k) for k in OPTIONAL if getattr(t, k) is not None}
            if t.finite is not None:
                opt["finite"] = np.array(json.dumps(t.finite))
            np.savez(tmp, u_r=u[0], u_t=u[1], **{k: getattr(t, k) for k in FIELDS}, **opt,
                     flags=np.array(t.flags, dtype=str), elapsed_s=t.elapsed_s,
                     **{f"ind_{k}": v for k, v in t.indicators.items()})
            os.replace(tmp, path)
        except OSError:
            pass
    return t
