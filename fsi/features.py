"""Contour features of the deformed particle's meridian section: the call site of
:func:`harmonic.contour.features` (shared with cytometry), spectral quadrature on the
equispaced reference-angle samples of :class:`fsi.result.Surface`."""

from __future__ import annotations

import numpy as np

from harmonic import contour, contour_series


def contour_features(z: np.ndarray, rho: np.ndarray) -> dict[str, float]:
    """Area, perimeter, circularity, deformation, Taylor deformation and volume of revolution.

    ``z, rho``: the generating curve from the front pole to the back at equally spaced
    reference angles (``rho = 0`` at both ends), as an fsi surface is sampled.
    """
    f = contour.features(z, rho, quadrature="spectral", wall=1.0)
    return {"area": float(f.area), "perimeter": float(f.perimeter), "circularity": float(f.circularity),
            "deformation": float(f.deformation), "taylor": float(f.taylor_deformation),
            "volume": float(f.volume)}


def interpolate(z: np.ndarray, rho: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(z, rho)`` of the contour at reference angles ``t`` in [0, pi]: the cosine/sine series
    of the equally spaced samples (exact for a series of fewer terms than samples)."""
    return contour_series.at(np.asarray(z, float), np.asarray(rho, float), np.asarray(t, float))
