"""Timing and machine description shared by the benchmark scripts (run them as
``python benchmarks/<script>.py``: this folder is then first on ``sys.path``)."""

from __future__ import annotations

import os
import platform
import statistics
import time

import numpy as np

#: the least-disturbed run of each keyed :func:`timeit` (the machine is shared)
MINIMA: dict[str, float] = {}


def timeit(fn, repeat: int, key: str | None = None, warmup: int = 1) -> float:
    """Median wall time of ``fn()`` over ``repeat`` calls, after ``warmup`` calls; with
    ``key``, the minimum is kept in ``MINIMA[key]``."""
    for _ in range(warmup):
        fn()
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    if key:
        MINIMA[key] = min(ts)
    return statistics.median(ts)


def machine() -> str:
    """CPU model, cores, Python and numpy versions, and the load average now."""
    try:
        with open("/proc/cpuinfo") as f:
            model = next(line.split(":", 1)[1].strip() for line in f if "model name" in line)
    except (OSError, StopIteration):
        model = platform.processor() or "unknown CPU"
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    return (f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}, "
            f"load average {load:.2f} at start")


def newton_units(model, repeat: int = 3) -> tuple[float, float]:
    """Median times of the two units of work of one Newton step of an fsi finite-element model
    (``model.a`` its nonlinear form at the state ``model.gfu``): the Newton-matrix assembly
    (NGSolve's automatic linearisation) and the UMFPACK factorisation."""
    t_lin = timeit(lambda: model.a.AssembleLinearization(model.gfu.vec), repeat, warmup=0)
    t_fac = timeit(lambda: model.a.mat.Inverse(model.free, inverse="umfpack"), repeat, warmup=0)
    return t_lin, t_fac
