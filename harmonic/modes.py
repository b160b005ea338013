"""Sampson's axisymmetric Stokes modes about a sphere of radius ``a``.

Convention (docs/conventions.md): stream function ``psi`` with
``u_z = rho**-1 d(psi)/d(rho)``, ``u_rho = -rho**-1 d(psi)/dz``; in spherical
coordinates ``v_r = (r**2 sin(theta))**-1 d(psi)/d(theta)``,
``v_theta = -(r sin(theta))**-1 d(psi)/dr``.  (The thesis' (A.5)-(A.6) use the
opposite sign; its coefficients ``A_n, B_n`` are the negatives of ours.)

Each degree ``n >= 2`` carries ``psi = f_n(r) G_n(cos(theta))`` with the general
solution of ``E^4 psi = 0`` (A.4), written with ``x = r / a``::

    f_n = A_n x**(1-n) + B_n x**(3-n) + C_n x**n + D_n x**(n+2)

(``A, B`` singular at the origin, ``C, D`` regular; all four have the units of psi).
Velocity (cf. (2.65)-(2.66)), with ``Q_n = P'_{n-1}/(n(n-1))``::

    v_r = f P_{n-1} / r**2,     v_theta = -f' sin(theta) Q_n / r

pressure (cf. (2.67); the potential modes carry none), with ``a**3 p`` per degree::

    2 (2n-3)/n B x**(-n) + 2 (2n+1)/(n-1) D x**(n-1)      (times P_{n-1})

stresses (mu = 1, cf. (2.68)-(2.69)), per degree::

    sigma_rr     = -p + 2 (f'/r**2 - 2 f/r**3) P_{n-1}
    sigma_rtheta = -[f''/r - 2 f'/r**2 + n(n-1) f/r**3] sin(theta) Q_n
    sigma_tt     = -p + 2 [f P/r**3 - f' (P - t Q)/r**2]
    sigma_pp     = -p + 2 [f P/r**3 - f' t Q / r**2]

The Stokeslet ``c r sin(theta)**2 = 2 c r G_2`` gives the force ``F_z = -8 pi c`` (fluid on
the sphere), so the axial force of a mode set is ``F_z = -4 pi B_2 / a`` -- the drag
(A.31)-(A.33): only the singular ``n = 2`` coefficient carries force.

The same modes describe the incompressible elastic solid (displacement in place of
velocity, regular coefficients only), see :mod:`harmonic.elastic`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .legendre import mode_functions


@dataclass(frozen=True)
class SurfaceSeries:
    """A field's components on the sphere ``r = a`` as series in the mode degrees ``n``.

    ``v_r, p, s_rr`` multiply ``P_{n-1}(t)``; ``v_t, s_rt`` multiply
    ``G_n(t)/sin(theta) = sin(theta) Q_n(t)``.
    """

    n: np.ndarray
    v_r: np.ndarray
    v_t: np.ndarray
    p: np.ndarray
    s_rr: np.ndarray
    s_rt: np.ndarray

    def evaluate(self, name: str, theta: np.ndarray) -> np.ndarray:
        """Sum the series ``name`` (one of the field names) at polar angles ``theta``."""
        theta = np.asarray(theta, dtype=float)
        t = np.cos(theta)
        P, Q = mode_functions(self.n, t)
        coef = getattr(self, name)
        c = coef.reshape((-1,) + (1,) * t.ndim)
        if name in ("v_t", "s_rt"):
            return np.sin(theta) * (c * Q).sum(axis=0)
        return (c * P).sum(axis=0)


@dataclass(frozen=True)
class Modes:
    """A set of axisymmetric Stokes modes about a sphere of radius ``radius``.

    Parameters
    ----------
    n : array of int
        Degrees (>= 2), any parity.
    A, B, C, D : arrays of float
        Coefficients of ``x**(1-n), x**(3-n), x**n, x**(n+2)`` (``x = r/radius``).
    radius : float
        The reference radius ``a``.
    """

    n: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    radius: float = 1.0

    @staticmethod
    def zeros(n: np.ndarray, radius: float = 1.0) -> Modes:
        n = np.asarray(n, dtype=int)
        z = np.zeros(n.shape)
        return Modes(n, z.copy(), z.copy(), z.copy(), z.copy(), radius)

    def __add__(self, other: Modes) -> Modes:
        if not (np.array_equal(self.n, other.n) and self.radius == other.radius):
            raise ValueError("can only add Modes on the same degrees and radius")
        return Modes(self.n, self.A + other.A, self.B + other.B, self.C + other.C,
                     self.D + other.D, self.radius)

    def scaled(self, s: float) -> Modes:
        return Modes(self.n, s * self.A, s * self.B, s * self.C, s * self.D, self.radius)

    # ----------------------------------------------------------------- radial parts
    def radial(self, r: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``f, a f', a**2 f''`` per degree at radii ``r`` (shape ``(len(n), *r.shape)``)."""
        r = np.asarray(r, dtype=float)
        x = r / self.radius
        sh = (-1,) + (1,) * x.ndim
        n = self.n.reshape(sh).astype(float)
        A, B, C, D = (c.reshape(sh) for c in (self.A, self.B, self.C, self.D))
        e = (1 - n, 3 - n, n, n + 2)
        terms = [(A, e[0]), (B, e[1]), (C, e[2]), (D, e[3])]
        f = sum(c * x ** k for c, k in terms)
        f1 = sum(c * k * x ** (k - 1) for c, k in terms)
        f2 = sum(c * k * (k - 1) * x ** (k - 2) for c, k in terms)
        return f, f1, f2

    def _pressure_radial(self, r: np.ndarray) -> np.ndarray:
        x = np.asarray(r, dtype=float) / self.radius
        sh = (-1,) + (1,) * x.ndim
        n = self.n.reshape(sh).astype(float)
        B, D = self.B.reshape(sh), self.D.reshape(sh)
        return (2 * (2 * n - 3) / n * B * x ** (-n)
                + 2 * (2 * n + 1) / (n - 1) * D * x ** (n - 1)) / self.radius**3

    # ----------------------------------------------------------------- fields
    def stream_function(self, r: np.ndarray, theta: np.ndarray) -> np.ndarray:
        r, theta = np.broadcast_arrays(np.asarray(r, float), np.asarray(theta, float))
        f, _, _ = self.radial(r)
        t = np.cos(theta)
        _, Q = mode_functions(self.n, t)
        return ((1 - t**2) * Q * f).sum(axis=0)

    def velocity(self, r: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Spherical components ``(v_r, v_theta)`` at ``(r, theta)`` (broadcast)."""
        r, theta = np.broadcast_arrays(np.asarray(r, float), np.asarray(theta, float))
        f, f1, _ = self.radial(r)
        t = np.cos(theta)
        P, Q = mode_functions(self.n, t)
        a = self.radius
        vr = (f * P).sum(axis=0) / r**2
        vt = -np.sin(theta) * (f1 * Q).sum(axis=0) / (a * r)
        return vr, vt

    def velocity_dtheta(self, r: np.ndarray, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(d v_r / d theta, d v_theta / d theta)`` at ``(r, theta)``.

        Uses ``d P_{n-1}/d theta = -sin(theta) n(n-1) Q_n`` and
        ``d [sin(theta) Q_n] / d theta = P_{n-1} - t Q_n``.
        """
        r, theta = np.broadcast_arrays(np.asarray(r, float), np.asarray(theta, float))
        f, f1, _ = self.radial(r)
        t = np.cos(theta)
        P, Q = mode_functions(self.n, t)
        n = self.n.reshape((-1,) + (1,) * r.ndim).astype(float)
        dvr = -np.sin(theta) * (f * n * (n - 1) * Q).sum(axis=0) / r**2
        dvt = -(f1 * (P - t * Q)).sum(axis=0) / (self.radius * r)
        return dvr, dvt

    def pressure(self, r: np.ndarray, theta: np.ndarray) -> np.ndarray:
        r, theta = np.broadcast_arrays(np.asarray(r, float), np.asarray(theta, float))
        P, _ = mode_functions(self.n, np.cos(theta))
        return (self._pressure_radial(r) * P).sum(axis=0)

    def stress(self, r: np.ndarray, theta: np.ndarray) -> dict[str, np.ndarray]:
        """Stress components ``rr, rt, tt, pp`` (mu = 1) and the pressure ``p``."""
        r, theta = np.broadcast_arrays(np.asarray(r, float), np.asarray(theta, float))
        f, f1, f2 = self.radial(r)
        a = self.radius
        f1, f2 = f1 / a, f2 / a**2
        t = np.cos(theta)
        s = np.sin(theta)
        P, Q = mode_functions(self.n, t)
        p = (self._pressure_radial(r) * P).sum(axis=0)
        n = self.n.reshape((-1,) + (1,) * r.ndim).astype(float)
        rr = -p + 2 * ((f1 / r**2 - 2 * f / r**3) * P).sum(axis=0)
        rt = -s * ((f2 / r - 2 * f1 / r**2 + n * (n - 1) * f / r**3) * Q).sum(axis=0)
        tt = -p + 2 * ((f / r**3) * P - (f1 / r**2) * (P - t * Q)).sum(axis=0)
        pp = -p + 2 * ((f / r**3) * P - (f1 / r**2) * t * Q).sum(axis=0)
        return {"p": p, "rr": rr, "rt": rt, "tt": tt, "pp": pp}

    # ----------------------------------------------------------------- on the sphere
    def on_sphere(self) -> SurfaceSeries:
        """Components on ``r = radius`` as series in ``P_{n-1}`` and ``sin(theta) Q_n``."""
        a = self.radius
        n = self.n.astype(float)
        A, B, C, D = self.A, self.B, self.C, self.D
        f = A + B + C + D
        f1 = (1 - n) * A + (3 - n) * B + n * C + (n + 2) * D            # a f'
        f2 = ((1 - n) * (-n) * A + (3 - n) * (2 - n) * B + n * (n - 1) * C
              + (n + 2) * (n + 1) * D)                                   # a^2 f''
        p = (2 * (2 * n - 3) / n * B + 2 * (2 * n + 1) / (n - 1) * D) / a**3
        return SurfaceSeries(
            n=self.n,
            v_r=f / a**2,
            v_t=-f1 / a**2,
            p=p,
            s_rr=-p + 2 * (f1 - 2 * f) / a**3,
            s_rt=-(f2 - 2 * f1 + n * (n - 1) * f) / a**3,
        )

    def force(self) -> float:
        """Axial force on the sphere from the fluid, ``-4 pi B_2 / a`` (A.31)-(A.33)."""
        i = np.nonzero(self.n == 2)[0]
        return float(-4 * np.pi * self.B[i].sum() / self.radius) if i.size else 0.0


def background_poiseuille(n: np.ndarray, radius: float) -> Modes:
    """Poiseuille flow ``(1 - rho**2) e_z`` (tube radius 1): regular modes about the origin.

    ``psi = rho**2/2 - rho**4/4 = r**2 G_2 - (2/5) r**4 G_2 + (2/5) r**4 G_4``;
    pressure ``-4 z``.  Needs ``2, 4`` in ``n``.
    """
    m = Modes.zeros(n, radius)
    a = radius
    i2, i4 = _index(n, 2), _index(n, 4)
    m.C[i2] = a**2
    m.D[i2] = -0.4 * a**4
    m.C[i4] = 0.4 * a**4
    return m


def background_uniform(n: np.ndarray, radius: float, U: float = 1.0) -> Modes:
    """Uniform flow ``U e_z``: ``psi = U r**2 G_2``.  Needs ``2`` in ``n``."""
    m = Modes.zeros(n, radius)
    m.C[_index(n, 2)] = U * radius**2
    return m


def _index(n: np.ndarray, k: int) -> int:
    idx = np.nonzero(np.asarray(n) == k)[0]
    if idx.size != 1:
        raise ValueError(f"degree {k} is required in the mode list")
    return int(idx[0])
