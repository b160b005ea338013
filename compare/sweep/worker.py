"""What runs in a sweep worker: one batch of points (:func:`run_batch`), each a ``tubeflow
solve`` of the scene with the point's values (:func:`run_point`), and the worker's start-up
(:func:`prepare_worker`: the moment table, the wall operator, the compiled kernels, one BLAS
thread; in a pool worker also death with the parent process)."""

from __future__ import annotations

import functools
import json
import math
import os
import sys
from collections.abc import Mapping, Sequence
from typing import Any

from ..options import merge, normalize_scene, to_scene, value


def flatten(res: Mapping[str, Any]) -> dict[str, Any]:
    """A JSON result as one row: nested blocks ``block_key``, sample rows ``key[i]``, vectors
    ``key[i]``."""
    out: dict[str, Any] = {}
    for k, v in res.items():
        if isinstance(v, dict):
            for kk, vv in v.items():
                out[f"{k}_{kk}"] = vv
        elif isinstance(v, list):
            for i, item in enumerate(v):
                if isinstance(item, dict):      # samples: u_r[0], sigma_rr[0], ...
                    for kk, vv in item.items():
                        if kk not in ("theta", "phi"):
                            out[f"{kk}[{i}]"] = vv
                else:                           # vectors: velocity[0], velocity[1], ...
                    out[f"{k}[{i}]"] = item
        else:
            out[k] = v
    return out


@functools.lru_cache(maxsize=8)
def _base(base_json: str) -> dict[str, Any]:
    return normalize_scene(json.loads(base_json), "scene")


def error_text(e: BaseException) -> str:
    """``Type: first line`` of an exception (a row's ``error``)."""
    msg = str(e).splitlines()[0] if str(e) else ""
    return f"{type(e).__name__}: {msg}" if msg else type(e).__name__


def run_point(scene: Mapping[str, Any]) -> dict[str, Any]:
    """Solve one point (a normalised scene mapping); raise on failure."""
    from ..run import run

    return flatten(run(to_scene(scene), allow_unconverged=bool(value(scene, "allow_unconverged"))))


def run_batch(base_json: str, batch: Sequence[tuple[int, dict[str, Any], str]]) -> list[dict[str, Any]]:
    """Worker entry point: solve each ``(index, overrides, command)`` of a batch; a point that
    fails gets its error in ``error`` instead of results (the batch goes on).  The batch's rigid
    mor points that ask only for K, D, V, dP_extra are solved together (:func:`batched`)."""
    from ..run_fsi import warm_start

    base = _base(base_json)
    scenes = [merge(base, overrides) for _, overrides, _ in batch]
    done = batched(scenes)
    with warm_start():     # fsi points along eps continue from one another (compare/run_fsi.py)
        return _rows(batch, scenes, done)


def _rows(batch, scenes, done) -> list[dict[str, Any]]:
    import warnings

    rows = []
    for (index, overrides, command), scene in zip(batch, scenes):
        row: dict[str, Any] = {"index": index, **overrides}
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                res = done[id(scene)] if id(scene) in done else run_point(scene)
                for k, v in res.items():
                    row.setdefault(k, v)
                row["error"] = None
            except Exception as e:  # noqa: BLE001 - every failure is recorded, the sweep goes on
                row["error"] = error_text(e)
        # e.g. ModelBreakdownWarning, ValidityWarning: kept with the point (empty when none)
        texts = dict.fromkeys(f"{w.category.__name__}: {str(w.message).splitlines()[0]}" for w in caught)
        row["warning"] = "; ".join(texts) or None
        row["scene"] = command
        rows.append(row)
    return rows


#: the outputs :func:`mor.solve_many` computes for a rigid sphere
MANY_OUTPUTS = frozenset({"K", "D", "V", "dP_extra"})


def _many_scene(scene: Mapping[str, Any]):
    """The Scene of a point that :func:`mor.solve_many` can answer, or None."""
    try:
        sc = to_scene(scene)
    except Exception:  # noqa: BLE001 - the point's own run reports it
        return None
    if sc.method != "mor" or sc.coated or not set(sc.outputs) <= MANY_OUTPUTS or sc.samples or sc.physical \
            or sc.eps is not None:
        return None
    return sc


def batched(scenes: Sequence[Mapping[str, Any]]) -> dict[int, dict[str, Any]]:
    """Rows of the rigid mor points of a batch by one :func:`mor.solve_many` call per tolerance
    (the same estimate and acceptance rule as :func:`mor.solve`, so the same numbers to rounding),
    keyed by ``id`` of the scene mapping; the points it does not settle (unconverged, refused)
    are left to their own :func:`run_point`, which gives their result or their error as usual."""
    from ..run import add_validity, json_ready

    eligible = [(m, sc) for m in scenes if (sc := _many_scene(m)) is not None]
    if len(eligible) < 2:
        return {}
    from mor import solve_many

    out: dict[int, dict[str, Any]] = {}
    for tol in sorted({sc.tol for _, sc in eligible}):
        group = [(m, sc) for m, sc in eligible if sc.tol == tol]
        vel = [math.nan if sc.velocity is None else sc.velocity for _, sc in group]
        res = solve_many([sc.alpha for _, sc in group], force=[sc.force for _, sc in group], velocity=vel, tol=tol)
        each = res.elapsed_s / len(group)
        for (m, sc), row in zip(group, res.rows()):
            if row["error"] or not row["converged"]:
                continue
            keys = ("method", "alpha", "force", "tol", "K", "D", "V", "V_hat", "V_tilde", "dP_extra", "converged",
                    "error_estimate", "modes")
            r = {k: row[k] for k in keys}
            r["reflections"] = None
            add_validity(r, V_bound=sc.velocity is None, what="mor")
            r["elapsed_s"] = each
            out[id(m)] = flatten(json_ready(r))
    return out


_LIMITS = None
_PARENT: int | None = None


def _die_with_parent() -> None:
    """In a pool worker (Linux): be killed when the sweep process dies (``PR_SET_PDEATHSIG``),
    so that a killed sweep leaves no orphan workers behind."""
    global _PARENT
    import multiprocessing as mp

    parent = mp.parent_process()
    if parent is None or sys.platform != "linux" or _PARENT is not None:
        return
    import ctypes
    import signal

    _PARENT = parent.pid
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)    # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover
        return
    if os.getppid() != _PARENT:  # pragma: no cover - the parent died before the call
        os._exit(1)


def pool_worker_init(base_json: str, warm, method: str) -> None:
    """Initializer of the local process pool's workers: forked ones inherit the prepared tables,
    kernels and the one-thread BLAS of the sweep process (see :func:`sweep`); others prepare."""
    _die_with_parent()
    if method != "fork":
        prepare_worker(base_json, warm, limit_threads=True)


def prepare_worker(base_json: str | None = None, warm: Sequence | None = None, limit_threads: bool = False) -> None:
    """Once per worker: load the moment table and the wall operator's master matrices, and run
    one point so that every compiled kernel the scene needs is loaded from numba's cache
    (``limit_threads``: one BLAS thread from now on -- in workers of our own pool or cluster,
    where the workers are the parallelism)."""
    global _LIMITS
    if limit_threads and _LIMITS is None:
        from threadpoolctl import threadpool_limits

        _LIMITS = threadpool_limits(limits=1)
    from mor import moments, wall

    moments.table()
    wall._master(64)
    if base_json is not None and warm:
        run_batch(base_json, [tuple(warm)])


def plugin_class():
    from distributed.diagnostics.plugin import WorkerPlugin

    class Prepare(WorkerPlugin):
        """dask worker plugin: :func:`prepare_worker` when a worker starts (or joins)."""

        name = "tubeflow-prepare"

        def __init__(self, base_json: str, warm, limit_threads: bool):
            self.base_json, self.warm, self.limit_threads = base_json, warm, limit_threads

        def setup(self, worker):
            prepare_worker(self.base_json, self.warm, self.limit_threads)

    return Prepare
