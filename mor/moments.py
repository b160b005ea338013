"""The shipped table of normalised tube-wall moments (docs/wall_operator.md).

``mu[X, p] = 2**(p+1) / p! * int_0^inf k**p X(k) dk`` for the kernels
``X = a1, b1, a0`` defined in :mod:`mor.data.generate_moments` (which regenerates the
table with mpmath, ~34 digits).  ``b0 = -a1``.  Divergent moments are NaN.  Each moment is
stored as two float64 numbers ``hi + lo`` (``lo`` the rounding remainder of ``hi``):
:func:`table` is ``hi``, :func:`table_extended` their sum in ``numpy.longdouble``, for the
wall operator near contact (:mod:`mor.wall`).
"""

from __future__ import annotations

import functools
import hashlib
from importlib import resources

import numpy as np

A1, B1, A0 = 0, 1, 2


def _data_bytes() -> bytes:
    return resources.files("mor.data").joinpath("moments.npy").read_bytes()


@functools.cache
def _parts() -> np.ndarray:
    import io

    mu = np.load(io.BytesIO(_data_bytes()))
    mu.setflags(write=False)
    return mu


def table() -> np.ndarray:
    """The moment table (float64 ``hi``), shape ``(3, P)`` (read once per process)."""
    return _parts()[0]


def table_lo() -> np.ndarray:
    """The rounding remainders ``lo`` of :func:`table`, shape ``(3, P)``."""
    return _parts()[1]


@functools.cache
def table_extended() -> np.ndarray:
    """``hi + lo`` in ``numpy.longdouble`` (64-bit mantissa on x86; where longdouble is
    float64 this equals :func:`table`)."""
    hi, lo = _parts()
    mu = hi.astype(np.longdouble) + lo.astype(np.longdouble)
    mu.setflags(write=False)
    return mu


def checksum() -> str:
    """SHA-256 of the shipped table file."""
    return hashlib.sha256(_data_bytes()).hexdigest()


def expected_checksum() -> str:
    """The checksum recorded by the generator next to the table."""
    text = resources.files("mor.data").joinpath("moments.sha256").read_text()
    return text.split()[0]


def max_order() -> int:
    """Largest moment order ``p`` in the table."""
    return table().shape[1] - 1
