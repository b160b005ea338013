"""Generating curves of axisymmetric bodies on the tube axis: pure geometry.

A body of revolution about the ``z`` axis is given by its generating curve
``(rho(t), z(t))``, ``t in [0, pi]``, from one pole (``t = 0``, the front: the larger ``z``
for ordinary shapes) to the other, with ``rho > 0`` in between.  Lengths are in tube radii.
The curve need not be fore-aft symmetric.  Three representations, all smooth at the poles
(``rho`` extends to an odd, ``z`` to an even ``2 pi``-periodic function, so the surface of
revolution has no cone or cusp at the axis):

* :meth:`GeneratingCurve.from_series` -- a sine/cosine series in ``t``,
  ``rho = sum_k a_k sin(k t)``, ``z = sum_k b_k cos(k t)`` (exact for the sphere and the
  spheroids: ``rho = b sin t, z = a cos t``);
* :meth:`GeneratingCurve.from_legendre` -- a polar radius ``R(theta) = sum_n c_n
  P_n(cos theta)`` about a centre ``z0`` on the axis, ``rho = R sin theta``,
  ``z = z0 + R cos theta`` (star-shaped bodies: eggs, bullets, ``P_n`` deformation modes);
* :meth:`GeneratingCurve.from_points` -- points from pole to pole (both on the axis),
  interpolated by a periodic quintic spline of the curve mirrored in the axis (chord-length
  parameter), or fitted by a sine/cosine series; :meth:`GeneratingCurve.from_file` reads them.

Geometry: :meth:`~GeneratingCurve.evaluate` (point and derivatives), arclength, outward
normal, curvatures, volume, surface area, centroid, :attr:`~GeneratingCurve.alpha` (the
largest radius, which sets the gap to the wall).  Construction validates: closed on the axis,
smooth at the poles, ``rho > 0`` between the poles, simple (no self-intersection), positive
volume (a curve given from the back pole is reversed); :meth:`~GeneratingCurve.check_in_tube`
refuses a body that reaches the wall.  Every failure is one :class:`ParameterError` naming
``curve``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.polynomial import legendre as npleg

from . import validate
from .contour_series import revolution
from .exceptions import ParameterError
from .legendre import gauss_nodes

KINDS = ("series", "legendre", "spline")
_QUAD_PANELS = 128  # composite Gauss-Legendre in t for the arclength
_MIN_SAMPLES = 512  # equispaced samples of the integral quantities (a power of 2) ...
_SPLINE_SAMPLES = 8192  # ... and of a (C^4) spline, whose interpolant converges algebraically


@dataclass(frozen=True)
class GeneratingCurve:
    """Generating curve ``(rho(t), z(t))``, ``t in [0, pi]``, of an axisymmetric body.

    Build with :meth:`from_series`, :meth:`from_legendre`, :meth:`from_points`,
    :meth:`sphere` or :meth:`spheroid`; the constructor is not public.
    """

    kind: str
    data: tuple = field(repr=False)
    label: str = "curve"

    # ------------------------------------------------------------------ builders
    @classmethod
    def from_series(cls, sin: object, cos: object, *, label: str = "series",
                    check: bool = True) -> GeneratingCurve:
        """``rho = sum_{k>=1} sin[k-1] sin(k t)``, ``z = sum_{k>=0} cos[k] cos(k t)``.

        ``check=False`` skips the validation (for a caller that checks the shape itself, e.g.
        an iteration that tests for contact and inversion on its own)."""
        a = validate.reals("curve (sin coefficients)", sin)
        b = validate.reals("curve (cos coefficients)", cos)
        if a.size == 0 or b.size == 0:
            raise ParameterError("curve: sin and cos coefficient lists must not be empty")
        c = cls("series", (a, b), label)
        return c._validated() if check else c

    @classmethod
    def from_legendre(cls, coefficients: object, center: float = 0.0, *,
                      label: str = "legendre") -> GeneratingCurve:
        """Polar radius ``R(theta) = sum_n c_n P_n(cos theta)`` about ``(0, center)``."""
        c = validate.reals("curve (Legendre coefficients)", coefficients)
        if c.size == 0:
            raise ParameterError("curve: the Legendre coefficient list must not be empty")
        z0 = validate.reals("curve (center)", center)
        if z0.size != 1:
            raise ParameterError("curve: center must be one number")
        th = np.linspace(0.0, math.pi, 2001)
        if np.min(npleg.legval(np.cos(th), c)) <= 0.0:
            raise ParameterError("curve: the polar radius R(theta) of a Legendre series must be positive")
        return cls("legendre", (c, float(z0[0])), label)._validated()

    @classmethod
    def sphere(cls, radius: float, center: float = 0.0) -> GeneratingCurve:
        """The sphere ``rho = r sin t, z = center + r cos t``."""
        return cls.from_series([radius], [center, radius], label="sphere")

    @classmethod
    def spheroid(cls, b: float, a: float, center: float = 0.0) -> GeneratingCurve:
        """Spheroid with equatorial radius ``b`` and axial semi-axis ``a``."""
        return cls.from_series([b], [center, a], label="spheroid")

    @classmethod
    def from_points(cls, rho: object, z: object, *, fit: str = "spline", modes: int | None = None,
                    label: str = "points") -> GeneratingCurve:
        """Curve through points ``(rho_i, z_i)`` from one pole to the other.

        Parameters
        ----------
        rho, z : array_like
            At least 6 points; the first and last on the axis (``rho = 0``), ``rho > 0`` in
            between.  Either pole may come first.
        fit : {"spline", "series"}
            Periodic quintic spline through the points (of the curve mirrored in the axis,
            chord-length parameter; C^4, so the pole stays smooth), or a least-squares
            sine/cosine series with ``modes`` terms (default ``len(rho) // 3``, at most 64).
        """
        r = validate.reals("curve (rho)", rho)
        zz = validate.reals("curve (z)", z)
        if r.ndim != 1 or r.shape != zz.shape or r.size < 6:
            raise ParameterError("curve: rho and z must be 1-d arrays of the same length >= 6")
        scale = max(np.abs(r).max(), np.ptp(zz))
        if abs(r[0]) > 1e-9 * scale or abs(r[-1]) > 1e-9 * scale:
            raise ParameterError("curve: the first and last points must lie on the axis (rho = 0), "
                                 f"got rho = {r[0]:g} and {r[-1]:g}")
        if np.any(r[1:-1] <= 0.0):
            raise ParameterError("curve: rho must be positive between the two poles")
        r = r.copy()
        r[0] = r[-1] = 0.0
        if np.sum((r[1:] ** 2 + r[1:] * r[:-1] + r[:-1] ** 2) * np.diff(zz)) > 0:
            r, zz = r[::-1].copy(), zz[::-1].copy()  # start from the pole the curve leaves downward
        seg = np.hypot(np.diff(r), np.diff(zz))
        if np.any(seg <= 1e-12 * scale):
            raise ParameterError("curve: consecutive points must be distinct")
        t = math.pi * np.concatenate([[0.0], np.cumsum(seg)]) / seg.sum()
        if fit == "spline":
            from scipy.interpolate import make_interp_spline

            # the closed curve mirrored in the axis: (rho, z)(-t) = (-rho, z)(t)
            u = np.concatenate([t, 2 * math.pi - t[-2::-1]])
            pts = np.column_stack([np.concatenate([r, -r[-2::-1]]), np.concatenate([zz, zz[-2::-1]])])
            spl = make_interp_spline(u, pts, k=5, bc_type="periodic")
            return cls("spline", (spl,), label)._validated()
        if fit == "series":
            m = min(64, r.size // 3) if modes is None else int(modes)
            if not 1 <= m <= r.size // 2:
                raise ParameterError(f"curve: modes must lie in [1, {r.size // 2}] for {r.size} points, got {modes!r}")
            k = np.arange(m + 1)
            a = np.linalg.lstsq(np.sin(np.outer(t, k[1:])), r, rcond=None)[0]
            b = np.linalg.lstsq(np.cos(np.outer(t, k)), zz, rcond=None)[0]
            return cls("series", (a, b), label)._validated()
        raise ParameterError(f"curve: fit must be 'spline' or 'series', got {fit!r}")

    @classmethod
    def from_file(cls, path: str | Path, **kw) -> GeneratingCurve:
        """Points from a text file: two columns ``rho z`` (whitespace or comma separated,
        ``#`` comments), then :meth:`from_points`."""
        p = Path(path)
        try:
            text = p.read_text()
        except OSError as exc:
            raise ParameterError(f"curve: cannot read {str(p)!r} ({exc.strerror})") from None
        rows = []
        for line in text.splitlines():
            line = line.split("#", 1)[0].replace(",", " ").split()
            if line:
                try:
                    rows.append([float(v) for v in line])
                except ValueError:
                    raise ParameterError(f"curve: {str(p)!r} must hold two numeric columns rho z") from None
        if not rows or any(len(r) != 2 for r in rows):
            raise ParameterError(f"curve: {str(p)!r} must hold two numeric columns rho z")
        arr = np.array(rows)
        return cls.from_points(arr[:, 0], arr[:, 1], label=kw.pop("label", p.name), **kw)

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, t: object, der: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """``(rho, z)`` or their ``der``-th derivative (0, 1 or 2) in ``t`` at ``t``."""
        t = np.asarray(t, dtype=float)
        if self.kind == "series":
            a, b = self.data
            ka = np.arange(1, a.size + 1)
            kb = np.arange(b.size)
            ph = 0.5 * math.pi * der  # d^n/dt^n sin(kt) = k^n sin(kt + n pi/2)
            rho = np.sin(np.multiply.outer(t, ka) + ph) @ (a * ka**der)
            z = np.cos(np.multiply.outer(t, kb) + ph) @ (b * kb.astype(float) ** der)
            return rho, z
        if self.kind == "legendre":
            c, z0 = self.data
            x, s = np.cos(t), np.sin(t)
            R = npleg.legval(x, c)
            if der == 0:
                return R * s, z0 + R * x
            Rx = npleg.legval(x, npleg.legder(c))
            R1 = -s * Rx
            if der == 1:
                return R1 * s + R * x, R1 * x - R * s
            R2 = s * s * npleg.legval(x, npleg.legder(c, 2)) - x * Rx
            return R2 * s + 2 * R1 * x - R * s, R2 * x - 2 * R1 * s - R * x
        (spl,) = self.data
        v = spl(t, der)
        return v[..., 0], v[..., 1]

    def point(self, t: object) -> tuple[np.ndarray, np.ndarray]:
        return self.evaluate(t, 0)

    def speed(self, t: object) -> np.ndarray:
        """Arclength per unit ``t``."""
        r1, z1 = self.evaluate(t, 1)
        return np.hypot(r1, z1)

    def normal(self, t: object) -> tuple[np.ndarray, np.ndarray]:
        """Outward unit normal ``(n_rho, n_z)`` (into the fluid)."""
        r1, z1 = self.evaluate(t, 1)
        h = np.hypot(r1, z1)
        return -z1 / h, r1 / h

    def curvature(self, t: object) -> np.ndarray:
        """Meridional curvature, positive where the body is convex (``1/r`` on a sphere)."""
        r1, z1 = self.evaluate(t, 1)
        r2, z2 = self.evaluate(t, 2)
        return (r2 * z1 - z2 * r1) / np.hypot(r1, z1) ** 3

    # ------------------------------------------------------------------ integrals
    def _quadrature(self, a: float = 0.0, b: float = math.pi) -> tuple[np.ndarray, np.ndarray]:
        x, w = gauss_nodes(16)
        e = np.linspace(a, b, _QUAD_PANELS + 1)
        h = 0.5 * np.diff(e)
        t = (0.5 * (e[:-1] + e[1:]))[:, None] + h[:, None] * x
        return t.ravel(), (h[:, None] * w).ravel()

    @functools.cached_property
    def _integrals(self) -> dict[str, float]:
        """Volume, centroid, surface area and length by :func:`harmonic.contour_series.revolution`
        (the one implementation, shared with the contour features) on equispaced samples: exact
        for a series or Legendre curve sampled above its degree, spectral for a smooth one."""
        if self.kind == "series":
            n = 4 * (self.data[0].size + self.data[1].size)
        elif self.kind == "legendre":
            n = 8 * (self.data[0].size + 1)
        else:
            n = _SPLINE_SAMPLES
        n = max(_MIN_SAMPLES, 1 << max(n - 1, 1).bit_length())
        rho, z = self.point(np.linspace(0.0, math.pi, n + 1))
        rho[[0, -1]] = 0.0
        return {k: float(v) for k, v in revolution(z, rho).items()}

    @property
    def volume(self) -> float:
        """Enclosed volume ``-pi int rho^2 dz``."""
        return self._integrals["volume"]

    @property
    def centroid(self) -> float:
        """Axial position of the centre of volume."""
        return self._integrals["centroid"]

    @property
    def area(self) -> float:
        """Surface area ``2 pi int rho ds``."""
        return self._integrals["surface"]

    @property
    def length(self) -> float:
        """Arclength of the generating curve."""
        return self._integrals["length"]

    def arclength(self, t: object) -> np.ndarray:
        """Arclength from ``t = 0``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        tq, w = self._quadrature()
        cum = np.concatenate([[0.0], np.cumsum(w * self.speed(tq))])
        # exact at the panel edges, Gauss on the partial panel
        x, wx = gauss_nodes(16)
        out = np.empty(t.size)
        edges = np.linspace(0.0, math.pi, _QUAD_PANELS + 1)
        for i, ti in enumerate(t):
            p = min(int(np.searchsorted(edges, ti, side="right")) - 1, _QUAD_PANELS - 1)
            a = edges[p]
            h = 0.5 * (ti - a)
            out[i] = cum[16 * p] + h * np.sum(wx * self.speed(a + h * (x + 1)))
        return out

    @functools.cached_property
    def alpha(self) -> float:
        """Largest radius ``max rho`` (the equatorial radius of a spheroid)."""
        return float(self._extremum_cached[1])

    @functools.cached_property
    def alpha_at(self) -> float:
        """Curve parameter of the largest radius."""
        return float(self._extremum_cached[0])

    @functools.cached_property
    def _extremum_cached(self) -> tuple[float, float]:
        from scipy.optimize import minimize_scalar

        t = np.linspace(0.0, math.pi, 4001)
        r = self.point(t)[0]
        i = int(np.argmax(r))
        lo, hi = t[max(i - 1, 0)], t[min(i + 1, t.size - 1)]
        res = minimize_scalar(lambda s: -float(self.point(s)[0]), bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-13})
        return (res.x, -res.fun) if -res.fun >= r[i] else (t[i], r[i])

    @functools.cached_property
    def z_range(self) -> tuple[float, float]:
        """Smallest and largest ``z`` on the curve."""
        z = self.point(np.linspace(0.0, math.pi, 4001))[1]
        return float(z.min()), float(z.max())

    def sample(self, n: int = 201) -> tuple[np.ndarray, np.ndarray]:
        """``n`` points, equally spaced in ``t``."""
        return self.point(np.linspace(0.0, math.pi, n))

    def check_in_tube(self, gap_min: float = 0.0) -> float:
        """The gap ``1 - alpha``, or ParameterError if the body reaches the wall."""
        a = self.alpha
        if not a < 1.0 - gap_min:
            raise ParameterError(f"curve: the body must lie inside the tube (max rho < 1), "
                                 f"got max rho = {a:.6g}")
        return 1.0 - a

    def shifted(self, dz: float) -> GeneratingCurve:
        """The same body moved by ``dz`` along the axis."""
        if self.kind == "series":
            a, b = self.data
            b = b.copy()
            b[0] += dz
            return GeneratingCurve("series", (a, b), self.label)
        if self.kind == "legendre":
            c, z0 = self.data
            return GeneratingCurve("legendre", (c, z0 + dz), self.label)
        rho, z = self.sample(2001)
        return GeneratingCurve.from_points(rho, z + dz, label=self.label)

    # ------------------------------------------------------------------ validation
    def _reversed(self) -> GeneratingCurve:
        if self.kind == "series":
            a, b = self.data
            ka, kb = np.arange(1, a.size + 1), np.arange(b.size)
            return GeneratingCurve("series", (a * (-1.0) ** (ka + 1), b * (-1.0) ** kb), self.label)
        return self  # Legendre curves run from their top pole; point sets are ordered in from_points

    def _validated(self) -> GeneratingCurve:
        t = np.linspace(0.0, math.pi, 1025)
        rho, z = self.point(t)
        scale = max(np.abs(rho).max(), np.ptp(z), 1e-300)
        if not np.all(np.isfinite(rho)) or not np.all(np.isfinite(z)):
            raise ParameterError("curve: the curve must be finite")
        if np.any(rho[1:-1] <= 0.0):
            raise ParameterError("curve: rho must be positive between the poles (the curve touches "
                                 "or crosses the axis)")
        r1, _ = self.evaluate(np.array([0.0, math.pi]), 1)
        sp = self.speed(t)
        if not (r1[0] > 1e-6 * sp.max() and r1[1] < -1e-6 * sp.max()):
            raise ParameterError("curve: the curve must leave each pole perpendicular to the axis "
                                 "(a cusp or cone at the pole)")
        if np.min(sp) <= 1e-9 * sp.max():
            raise ParameterError("curve: the parametrisation is degenerate (zero speed)")
        rs, zs = self.point(np.linspace(0.0, math.pi, 257))
        if _self_intersects(rs, zs, 1e-12 * scale**2):
            raise ParameterError("curve: the curve must be simple (it intersects itself)")
        if self.volume < 0:
            return self._reversed()
        return self


def _self_intersects(x: np.ndarray, y: np.ndarray, tol: float) -> bool:
    """Whether the polyline ``(x, y)`` with its mirror image ``(-x, y)`` (the closed curve)
    has two non-adjacent segments that cross."""
    px = np.concatenate([x, -x[-2:0:-1]])
    py = np.concatenate([y, y[-2:0:-1]])
    ax, ay = px, py
    bx, by = np.roll(px, -1), np.roll(py, -1)
    n = px.size

    def orient(ox, oy, qx, qy, rx, ry):
        return (qx - ox) * (ry - oy) - (qy - oy) * (rx - ox)

    i, j = np.triu_indices(n, 2)
    keep = (j - i) % n != n - 1
    i, j = i[keep], j[keep]
    d1 = orient(ax[i], ay[i], bx[i], by[i], ax[j], ay[j])
    d2 = orient(ax[i], ay[i], bx[i], by[i], bx[j], by[j])
    d3 = orient(ax[j], ay[j], bx[j], by[j], ax[i], ay[i])
    d4 = orient(ax[j], ay[j], bx[j], by[j], bx[i], by[i])
    hit = (d1 * d2 < -tol) & (d3 * d4 < -tol)
    return bool(hit.any())
