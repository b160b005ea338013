"""Limits of a small sphere and of the unbounded fluid: Faxen's small-alpha wall factors, the
small-alpha series of every result with its bound, Murata's unbounded velocity and Basset's
slip sphere (the rest of the reference limits: :mod:`compare.references`).

Units, arguments and errors as in :mod:`compare.references`; sources and the independent
checks of the tabulated constants: ``docs/references.md``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from harmonic.exceptions import ParameterError

#: Small-alpha coefficients: ``1/K = 1 - FAXEN_C1 alpha + FAXEN_C3 alpha**3 - ...``.
FAXEN_C1 = 2.1044431
FAXEN_C3 = 2.0866946
#: Largest radius at which :func:`small_alpha_series` and its error bound are used (checked
#: against mor over [1e-3, 0.1] in tests/test_references.py).
SMALL_ALPHA_MAX = 0.1


class WallFactors(NamedTuple):
    """Wall-correction factors ``K``, ``D`` of (2.45) and the free velocity ``V = D / K``."""

    K: float | np.ndarray
    D: float | np.ndarray
    V: float | np.ndarray


# --------------------------------------------------------------------------- input checks
def _finite(name: str, value: object, range_text: str) -> tuple[np.ndarray, bool]:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a real number in {range_text}, got {value!r}") from None
    if arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be a finite real number in {range_text}, got {value!r}")
    return arr, arr.ndim == 0


def _alpha(alpha: object) -> tuple[np.ndarray, bool]:
    """``alpha`` as a float array, checked to lie in (0, 1); and whether it was a scalar."""
    arr, scalar = _finite("alpha", alpha, "(0, 1)")
    if np.any(arr <= 0.0) or np.any(arr >= 1.0):
        raise ParameterError(f"alpha must lie in (0, 1), got {alpha!r}")
    return arr, scalar


def _out(x: np.ndarray, scalar: bool) -> float | np.ndarray:
    return float(x) if scalar else x


def faxen_small_alpha(alpha: float | np.ndarray) -> WallFactors:
    r"""Small-sphere expansion of the wall factors (Faxen's tube coefficients).

    .. math::

        1/K = 1 - 2.1044431\,\alpha + 2.0866946\,\alpha^3 + O(\alpha^5), \qquad
        V = 1 - \tfrac23\alpha^2 + \dots, \qquad D = K V.

    ``V`` is the velocity of the free sphere in the unbounded Poiseuille flow (Faxen's
    first law, see :func:`murata_velocity` with ``force = 0``).  The tube wall changes it
    first at O(alpha**5): the force-free sphere has no Stokeslet, its disturbance starts
    at O(alpha**5) (a source dipole and an n = 4 mode), and their wall reflection moves
    the sphere by ``v5 alpha**5`` with ``v5 = 0.159256`` (quadrature of the wall kernels
    of docs/wall_operator.md, in ``tests/test_references.py``; the solver gives the same).
    Measured: ``V - (1 - 2 alpha**2/3) = 1.6e-6`` at alpha = 0.1, ``5.6e-5`` at 0.2.

    Returns
    -------
    WallFactors
        ``(K, D, V)`` to O(alpha**5) in 1/K.

    Notes
    -----
    Source: the linear coefficient is Faxen's (H. Faxen, 1922; see J. Happel and
    H. Brenner (1965), Low Reynolds Number Hydrodynamics, Ch. 7); the alpha**3 coefficient
    2.0866946 is -(1/pi) int k^2 a1(k) dk, from the wall kernels (docs/references.md;
    tests/test_references.py), which corrects Bohlin's 2.08877.  The MoR
    solver reproduces both: fitted c1 = 2.10444309, c3 ~ 2.0867, with the next term
    ~ -0.9 alpha**5 (Bohlin's -0.94813).

    Validity: alpha <= 0.2: K within 0.07 % (relative error -3.5e-7 at 0.05, -1.4e-5 at
    0.1, -6.4e-4 at 0.2; -0.7 % at 0.3, useless above 0.4), D within 0.1 %, V within 6e-5.
    """
    a, scalar = _alpha(alpha)
    K = 1.0 / (1.0 - FAXEN_C1 * a + FAXEN_C3 * a**3)
    V = 1.0 - 2.0 * a**2 / 3.0
    return WallFactors(_out(K, scalar), _out(K * V, scalar), _out(V, scalar))


class SmallAlpha(NamedTuple):
    """The small-alpha series of a rigid sphere (:func:`small_alpha_series`)."""

    K: float
    D: float
    V: float
    V_hat: float
    V_tilde: float
    dP_extra: float
    error_bound: float


def small_alpha_series(alpha: float, force: float = 0.0) -> SmallAlpha:
    r"""Every result of a small rigid sphere on the axis from its small-alpha series, with a bound.

    .. math::

        1/K = 1 - c_1\alpha + c_3\alpha^3, \quad D = K\,(1 - \tfrac23\alpha^2), \quad
        V = \frac{D}{K} + \frac{2\alpha^2 f}{9K}, \quad
        \Delta P^+ = 8\alpha^5 - \tfrac83\alpha^3 f\,(1 - \tfrac23\alpha^2).

    ``K`` and ``D/K`` are :func:`faxen_small_alpha`'s.  ``dP+`` follows from the reciprocal
    theorem with the Poiseuille flow (flux ``pi/2``): ``dP+ = (2/pi) int_S u_P . sigma n dS``
    with the unbounded (first-reflection) traction of the free sphere; the body force
    ``(4/3) pi alpha^3 f`` it passes to the fluid is weighted by Faxen's surface mean
    ``1 - 2 alpha^2/3`` of ``u_P``, and the force-free traction gives ``8 alpha^5`` (evaluated with
    :mod:`harmonic.unbounded`, tests/test_references.py).

    ``error_bound = 3 alpha^5 + 1e-7 alpha`` bounds the relative error of ``K`` and ``D``, of ``V``
    over ``|V_hat| + |V_tilde|``, and of ``dP+`` over ``8 alpha^5 + (8/3) alpha^3 |f| (1 -
    2 alpha^2/3)`` (the next terms are ``O(alpha^5)``; ``1e-7 alpha`` covers the 8 digits of
    ``c_1``).  Checked against mor for ``alpha`` in ``[1e-3, 0.1]`` and ``|f| <= 1e3``.

    Raises
    ------
    ParameterError
        For ``alpha`` outside ``(0, SMALL_ALPHA_MAX]`` or a non-finite force.
    """
    a, scalar = _alpha(alpha)
    if not scalar or float(a) > SMALL_ALPHA_MAX:
        raise ParameterError(f"alpha must be one number in (0, {SMALL_ALPHA_MAX:g}] for the small-alpha series, "
                             f"got {alpha!r}")
    a = float(a)
    f = float(_finite("force", force, "(-inf, inf)")[0])
    K = 1.0 / (1.0 - FAXEN_C1 * a + FAXEN_C3 * a**3)
    mean = 1.0 - 2.0 * a**2 / 3.0
    D = K * mean
    v_tilde = 2.0 * a**2 * f / (9.0 * K)
    dP = 8.0 * a**5 - 8.0 / 3.0 * a**3 * f * mean
    return SmallAlpha(K, D, mean + v_tilde, mean, v_tilde, dP, small_alpha_error_bound(a))


def small_alpha_error_bound(alpha: float) -> float:
    """``3 alpha^5 + 1e-7 alpha``: the error bound of :func:`small_alpha_series` (see there)."""
    return 3.0 * float(alpha) ** 5 + 1e-7 * float(alpha)


def murata_velocity(alpha: float | np.ndarray, force: float | np.ndarray = 0.0) -> float | np.ndarray:
    r"""Velocity of a free sphere in unbounded Poiseuille flow plus an axial body force.

    .. math:: V = 1 - \tfrac23\alpha^2 + \tfrac29\alpha^2 f.

    Derivation (tube units, ``mu = 1``).  Faxen's first law for a sphere of radius
    ``alpha`` translating at ``V`` in an unbounded ambient Stokes flow ``u``:
    :math:`F = 6\pi\alpha\,[u(0) + \tfrac{\alpha^2}{6}\nabla^2 u(0) - V]`, exact for any
    ambient Stokes flow.  For ``u = (1 - rho**2) e_z``, ``u(0) = 1`` and
    ``lap u = -4``, so :math:`F = 6\pi\alpha\,[(1 - \tfrac23\alpha^2) - V]`, i.e. (2.45)
    with ``K = 1`` and ``D = 1 - 2 alpha**2/3``.  The body-force balance (2.43),
    :math:`\tfrac43\pi\alpha^3 f + F = 0`, then gives ``V`` above ((2.46) with ``K = 1``).

    Parameters
    ----------
    alpha : float or array_like
        Sphere radius on the tube radius, in (0, 1).
    force : float or array_like
        Axial body force per unit volume in units of ``mu V0 / rho0**2`` (2.16), finite.

    Returns
    -------
    float or ndarray
        ``V``.

    Notes
    -----
    Source: T. Murata (seed refs [3], [70]; [3] is "Deformation of an elastic particle
    suspended in an arbitrary flow field", J. Phys. Soc. Jpn. 48 (1980) 1419); the seed
    notes (Section 2.6.1) that Murata's solution is the method of reflections with
    reflection number j = 1, which is what ``mor.solve(...).contributions[0]`` holds.

    Validity: alpha -> 0 (no tube wall).  At ``f = 0`` within 6e-5 of the tube value for
    alpha <= 0.2 (1.7e-2 at 0.6).  The body-force part misses the factor 1/K of (2.46):
    its relative error is 1 - 1/K ~ 2.1 alpha, so with |f| >> 1 only much smaller alpha
    qualify.
    """
    a, a_scalar = _alpha(alpha)
    f, f_scalar = _finite("force", force, "(-inf, inf)")
    V = 1.0 - 2.0 * a**2 / 3.0 + 2.0 * a**2 * f / 9.0
    return _out(V, a_scalar and f_scalar)


# --------------------------------------------------------------------------- slip sphere
def basset_slip_drag(a: float | np.ndarray, gamma_tilde: float | np.ndarray) -> float | np.ndarray:
    r"""Drag of a sphere translating with Navier slip in an unbounded fluid, on Stokes' drag.

    .. math::

        \frac{F}{6\pi\mu a U} = \frac{1 + 2/(\tilde\gamma a)}{1 + 3/(\tilde\gamma a)}
                              = \frac{\tilde\gamma a + 2}{\tilde\gamma a + 3}.

    The slip condition is :math:`\sigma_{r\theta} = \tilde\gamma\,\mu\,(v_\theta - q_\theta)`
    on ``r = a`` (Beavers--Joseph form, docs/conventions.md; the sign is fixed by this
    limit).  ``gamma_tilde = inf`` (no slip) gives Stokes' law, 1; ``gamma_tilde = 0``
    (perfect slip) gives 2/3, the drag of an inviscid bubble (Hadamard--Rybczynski with
    zero interior viscosity).

    Parameters
    ----------
    a : float or array_like
        Sphere radius (any length unit), > 0.
    gamma_tilde : float or array_like
        Slip coefficient in the inverse of that length unit, in [0, inf] (``inf`` allowed).

    Returns
    -------
    float or ndarray
        ``F / (6 pi mu a U)``, in [2/3, 1].

    Notes
    -----
    Source: A. B. Basset (1888), A Treatise on Hydrodynamics, vol. 2, Deighton Bell;
    docs/references.md.  It is the impermeable (Darcy number -> 0) limit of the
    coated-sphere conditions (3.31), (4.43) of the seed.

    Validity: exact for an unbounded sphere; in the tube it is the alpha -> 0 limit, so
    :func:`validity` returns False for it at every tube radius.
    """
    try:
        a_arr = np.asarray(a, dtype=float)
        g_arr = np.asarray(gamma_tilde, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"a must be a real number in (0, inf) and gamma_tilde in [0, inf], got a={a!r}, "
            f"gamma_tilde={gamma_tilde!r}") from None
    if a_arr.size == 0 or not np.all(np.isfinite(a_arr)) or np.any(a_arr <= 0.0):
        raise ParameterError(f"a must be a finite real number in (0, inf), got {a!r}")
    if g_arr.size == 0 or np.any(np.isnan(g_arr)) or np.any(g_arr < 0.0):
        raise ParameterError(f"gamma_tilde must be a real number in [0, inf], got {gamma_tilde!r}")
    x = g_arr * a_arr
    with np.errstate(invalid="ignore"):
        ratio = np.where(np.isinf(x), 1.0, (x + 2.0) / (x + 3.0))
    return _out(ratio, a_arr.ndim == 0 and g_arr.ndim == 0)
