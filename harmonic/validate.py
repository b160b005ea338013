"""Input checks: every public entry point validates before it computes."""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from .exceptions import ParameterError


def real(name: str, value: object) -> float:
    """A finite real number, or ParameterError naming ``name``."""
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a finite real number, got {value!r}") from None
    if not math.isfinite(x):
        raise ParameterError(f"{name} must be a finite real number, got {value!r}")
    return x


def interval(
    name: str,
    value: object,
    lo: float,
    hi: float,
    *,
    lo_open: bool = True,
    hi_open: bool = True,
) -> float:
    """A finite real number in the interval (lo, hi) (ends open or closed as asked)."""
    try:
        x = real(name, value)
    except ParameterError:
        raise ParameterError(f"{_where(name, lo, hi, lo_open, hi_open)}, got {value!r}") from None
    ok_lo = x > lo if lo_open else x >= lo
    ok_hi = x < hi if hi_open else x <= hi
    if not (ok_lo and ok_hi):
        raise ParameterError(f"{_where(name, lo, hi, lo_open, hi_open)}, got {x!r}")
    return x


def _where(name: str, lo: float, hi: float, lo_open: bool, hi_open: bool) -> str:
    left = "(" if lo_open else "["
    right = ")" if hi_open else "]"
    return f"{name} must lie in {left}{lo:g}, {hi:g}{right}"


def integer(name: str, value: object, lo: int, hi: int | None = None) -> int:
    """An integer lo <= value (<= hi)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise ParameterError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if v < lo or (hi is not None and v > hi):
        rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise ParameterError(f"{name} must be an integer {rng}, got {v}")
    return v


def tolerance(value: object, name: str = "tol") -> float:
    """A tolerance in (0, 0.1]."""
    return interval(name, value, 0.0, 0.1, lo_open=True, hi_open=False)


def slip(value: object) -> float:
    """The Beavers-Joseph slip ``gamma`` in ``[0, inf]``; None (not given, or JSON's null for
    ``inf``) is ``inf``, no slip."""
    if value is None:
        return math.inf
    try:
        g = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(f"slip must lie in [0, inf], got {value!r}") from None
    if math.isnan(g) or g < 0:
        raise ParameterError(f"slip must lie in [0, inf], got {value!r}")
    return g


def reals(name: str, values: Iterable[object] | object) -> np.ndarray:
    """A float array of finite numbers (scalars become 1-element arrays)."""
    try:
        arr = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be finite real numbers, got {values!r}") from None
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite real numbers, got {values!r}")
    return arr
