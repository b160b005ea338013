"""Published reference limits for a rigid sphere on the axis of a circular tube.

Units (docs/conventions.md): lengths on the tube radius, velocities on the centre-line
speed of the Poiseuille flow ``1 - rho**2``, ``mu = 1``; the sphere radius is
``alpha in (0, 1)``.  The wall-correction factors are those of the revised Faxen law
(2.45) of the seed thesis,

    F = 6 pi alpha (D - K V)            (force of the fluid on the sphere),
    V = D / K + 2 alpha**2 f / (9 K)    (free sphere under body force f, (2.46)-(2.47)),

so ``K`` is the drag of a sphere translating through a quiescent fluid in the tube, on
Stokes' drag ``6 pi alpha``, and ``D`` the force on a held sphere in the Poiseuille flow,
on the same scale.  Each reference is a small function; :data:`REFERENCES` lists them with
their validity and source for reports, and :func:`validity` tells whether a radius is in
the stated range.  The accuracies quoted in the docstrings were measured against the
method-of-reflections solver (``mor.solve``, ``tol = 1e-10``); ``tests/test_references.py``
re-checks them.

All functions accept a scalar (returning floats) or an array (returning arrays) and raise
:class:`harmonic.exceptions.ParameterError` (a ``ValueError``) for inputs out of range.  The
tube functions take ``alpha``, the sphere radius on the tube radius in (0, 1), and return
:class:`WallFactors` ``(K, D, V)`` or, for the drag fits, ``K`` (on Stokes' drag
``6 pi alpha``).  Sources, ranges and the independent checks of the tabulated constants:
``docs/references.md``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from harmonic.exceptions import ParameterError

from .references_small import (
    FAXEN_C1,
    FAXEN_C3,
    SMALL_ALPHA_MAX,
    WallFactors,
    _alpha,
    _out,
    basset_slip_drag,
    faxen_small_alpha,
    murata_velocity,
    small_alpha_error_bound,
    small_alpha_series,
)

__all__ = [
    "bungay_brenner_error_bound",
    "LUBRICATION_K0",
    "FAXEN_C1",
    "FAXEN_C3",
    "REFERENCES",
    "Reference",
    "WallFactors",
    "basset_slip_drag",
    "bohlin_K",
    "bungay_brenner",
    "faxen_small_alpha",
    "small_alpha_series",
    "small_alpha_error_bound",
    "SMALL_ALPHA_MAX",
    "LUBRICATION_VERIFIED_ALPHA",
    "haberman_sayre_K",
    "lubrication_leading",
    "murata_velocity",
    "validity",
]

#: Leading lubrication coefficient of K: ``K ~ LUBRICATION_K0 * (1 - alpha)**(-5/2)``.
LUBRICATION_K0 = 3.0 * math.sqrt(2.0) * math.pi / 8.0  # = 1.6660811...
#: Largest radius at which :func:`bungay_brenner_error_bound` is checked against the other
#: routes (mor, whose mode cap reaches 1e-10 there; tests/test_auto_lubrication.py); beyond it
#: the bound is an extrapolation that no route checks (at 0.999 mor's mode cap stops at 6e-9 and
#: bie's estimate does not bound its error) and ``--method lubrication`` flags the result unconverged.
LUBRICATION_VERIFIED_ALPHA = 0.998



# --------------------------------------------------------------------------- lubrication
def bungay_brenner(alpha: float | np.ndarray) -> WallFactors:
    r"""Bungay--Brenner composite wall factors (Dechadilok--Deen form).

    With :math:`\varepsilon = 1 - \alpha` and :math:`c = \tfrac94 \pi^2 \sqrt2\,\varepsilon^{-5/2}`,

    .. math::

        K_t &= c\,[1 - \tfrac{73}{60}\varepsilon + \tfrac{77293}{50400}\varepsilon^2]
               - 22.5083 - 5.6117\alpha - 0.3363\alpha^2 - 1.216\alpha^3 + 1.647\alpha^4,\\
        K_s &= c\,[1 + \tfrac{7}{60}\varepsilon - \tfrac{2227}{50400}\varepsilon^2]
               + 4.0180 - 3.9788\alpha - 1.9215\alpha^2 + 4.392\alpha^3 + 5.006\alpha^4,

    defined by :math:`F = \mu a (K_s \bar U - K_t U)` with :math:`\bar U` the mean speed of
    the Poiseuille flow (half the centre-line speed).  Matching :math:`F = 6\pi\alpha(D - KV)`
    (2.45) in centre-line units gives

    .. math:: K = K_t / (6\pi), \qquad D = K_s / (12\pi), \qquad V = D / K.

    Returns
    -------
    WallFactors
        The composite ``(K, D, V)``, exact as alpha -> 1.

    Notes
    -----
    Source: P. M. Bungay and H. Brenner (1973), "The motion of a closely-fitting sphere in a
    fluid-filled tube", Int. J. Multiphase Flow 1, 25-56 (lubrication terms and the
    polynomial corrections); in the form quoted by P. Dechadilok and W. M. Deen (2006),
    "Hindrance factors for diffusion and convection in pores", Ind. Eng. Chem. Res. 45,
    6953-6959 (docs/references.md).  The seed compares with it in Figs 2.2, 2.3, 2.7
    and states its pressure scaling in (2.34)-(2.35).

    Validity: built as a lubrication composite, exact as alpha -> 1; the polynomial terms
    make it usable over the whole range.  Measured against the MoR solver: relative
    error <= 0.17 % in K and D for every alpha in (0, 1) (largest, ~0.16 %, near
    alpha = 0.6-0.7), 3e-4 at 0.9, 2e-6 at 0.99.
    """
    a, scalar = _alpha(alpha)
    eps = 1.0 - a
    c = 2.25 * math.pi**2 * math.sqrt(2.0) * eps**-2.5
    k_t = (c * (1.0 - 73.0 / 60.0 * eps + 77293.0 / 50400.0 * eps**2)
           - 22.5083 - 5.6117 * a - 0.3363 * a**2 - 1.216 * a**3 + 1.647 * a**4)
    k_s = (c * (1.0 + 7.0 / 60.0 * eps - 2227.0 / 50400.0 * eps**2)
           + 4.0180 - 3.9788 * a - 1.9215 * a**2 + 4.392 * a**3 + 5.006 * a**4)
    K = k_t / (6.0 * math.pi)
    D = k_s / (12.0 * math.pi)
    return WallFactors(_out(K, scalar), _out(D, scalar), _out(D / K, scalar))


def bungay_brenner_error_bound(alpha: float | np.ndarray) -> float | np.ndarray:
    r"""Bound on the relative error of :func:`bungay_brenner` in K, D and V.

    .. math:: \min(2\times10^{-3},\; 0.062\,\varepsilon^{2.2}), \qquad \varepsilon = 1 - \alpha.

    Empirical: fitted above the errors measured against the method of reflections
    (``mor.solve``, tol 1e-9) at alpha = 0.3 .. 0.998 -- 1.65e-3 at 0.7 (the largest),
    3.6e-4 at 0.9, 8.2e-5 at 0.95, 2.0e-6 at 0.99, 3.5e-8 at 0.998 (the power law's
    coefficient peaks at 0.060 near alpha = 0.93-0.95).  A bound only where it is checked:
    against mor up to :data:`LUBRICATION_VERIFIED_ALPHA` = 0.998; beyond, ``--method
    lubrication`` and ``--method auto`` do not call the composite converged.
    """
    a, scalar = _alpha(alpha)
    eps = 1.0 - a
    return _out(np.minimum(2e-3, 0.062 * eps**2.2), scalar)


def lubrication_leading(alpha: float | np.ndarray) -> WallFactors:
    r"""Leading lubrication terms of the wall factors as the gap closes.

    .. math::

        K \simeq \frac{3\sqrt2\,\pi}{8}\,\varepsilon^{-5/2} = 1.666081\,\varepsilon^{-5/2},
        \qquad D \simeq K/2, \qquad V \to 1/2, \qquad \varepsilon = 1 - \alpha.

    Relation to the composite (:func:`bungay_brenner`): its leading term is
    :math:`K_t \simeq K_s \simeq \tfrac94\pi^2\sqrt2\,\varepsilon^{-5/2}`, so
    :math:`K = K_t/(6\pi) \simeq \tfrac{9\pi\sqrt2}{24}\varepsilon^{-5/2}
    = \tfrac{3\sqrt2\pi}{8}\varepsilon^{-5/2}` and :math:`D = K_s/(12\pi) \simeq K/2`.
    The composite's next terms give the size of the error of this leading form:

    .. math::

        K\varepsilon^{5/2}/(3\sqrt2\pi/8) = 1 - \tfrac{73}{60}\varepsilon + O(\varepsilon^2),
        \qquad V = D/K = \tfrac12\,[1 + \tfrac43\varepsilon + O(\varepsilon^2)].

    (V -> 1/2: a sphere that nearly plugs the tube carries the tube's flux pi/2 itself.)

    Returns
    -------
    WallFactors
        The leading terms ``(K, K/2, 1/2)``.

    Notes
    -----
    Source: Bungay and Brenner (1973), Int. J. Multiphase Flow 1, 25-56; docs/references.md.
    The seed writes the same scaling with ``delta = (1 - alpha)/alpha``,
    ``K ~ delta**(-5/2)`` (Section 2.6.2 and (2.34)); ``delta`` and ``eps`` agree to leading
    order (``delta**(-5/2) = eps**(-5/2) alpha**(5/2)``) but not at O(eps).

    Validity: alpha -> 1.  The leading K is high by ~ (73/60) eps (+6.1 % at
    alpha = 0.95, +1.2 % at 0.99); the leading D is low by only ~ (7/60) eps (-0.6 % at
    0.95; the brackets of K_s and K_t differ); the exact V exceeds 1/2 by ~ 2 eps / 3
    (0.034 at 0.95).
    """
    a, scalar = _alpha(alpha)
    K = LUBRICATION_K0 * (1.0 - a) ** -2.5
    half = np.full_like(K, 0.5)
    return WallFactors(_out(K, scalar), _out(0.5 * K, scalar), _out(half, scalar))


# --------------------------------------------------------------------------- small alpha
def haberman_sayre_K(alpha: float | np.ndarray) -> float | np.ndarray:
    r"""Haberman--Sayre drag factor of a sphere translating on the tube axis.

    .. math::

        K = \frac{1 - 0.75857\,\alpha^5}
                 {1 - 2.1050\,\alpha + 2.0865\,\alpha^3 - 1.7068\,\alpha^5 + 0.72603\,\alpha^6}.

    Returns
    -------
    float or ndarray
        Haberman and Sayre's fit of ``K``.

    Notes
    -----
    Source: W. L. Haberman and R. M. Sayre (1958), "Motion of rigid and fluid spheres in
    stationary and moving liquids inside cylindrical tubes", David Taylor Model Basin
    Report 1143; docs/references.md.

    Validity: alpha <= 0.4, within 0.3 % (measured: 7e-5 at 0.1, 1.4e-4 at 0.2, -2.7e-3 at
    0.4).  At small alpha the error is that of its linear coefficient, 2.1050 against
    2.1044431 (relative error ~ 5.6e-4 alpha K).  Above 0.4 it is increasingly low:
    -1.3 % at 0.5, -4.5 % at 0.6, -34 % at 0.8, and it tends to a finite value as
    alpha -> 1 where the true K diverges.
    """
    a, scalar = _alpha(alpha)
    K = (1.0 - 0.75857 * a**5) / (1.0 - 2.1050 * a + 2.0865 * a**3 - 1.7068 * a**5 + 0.72603 * a**6)
    return _out(K, scalar)


def bohlin_K(alpha: float | np.ndarray) -> float | np.ndarray:
    r"""Bohlin's series for the drag factor of a sphere translating on the tube axis.

    .. math::

        1/K = 1 - 2.10443\,\alpha + 2.08877\,\alpha^3 - 0.94813\,\alpha^5 - 1.372\,\alpha^6
              + 3.87\,\alpha^8 - 4.19\,\alpha^{10}.

    Returns
    -------
    float or ndarray
        ``K`` from Bohlin's series for ``1/K``.

    Notes
    -----
    Source: T. Bohlin (1960), "On the drag on a rigid sphere moving in a viscous liquid
    inside cylindrical tubes", Trans. R. Inst. Technol. Stockholm 155; docs/references.md
    (its alpha**3 coefficient 2.08877 is slightly off the 2.0866946 of
    :func:`faxen_small_alpha`).

    Validity: alpha <= 0.5, within 0.5 % (measured: -4e-6 at 0.1, -3.3e-5 at 0.2,
    -8.3e-4 at 0.4, -4.1e-3 at 0.5; at small alpha the error is
    -(1.3e-5 alpha + 2.08e-3 alpha**3) K, from its first two coefficients).  It fails
    above alpha ~ 0.6: the error passes through zero near 0.61, is +5 % at 0.65 and
    +48 % at 0.7, and the series for 1/K vanishes at alpha = 0.7347 (K < 0 beyond).
    """
    a, scalar = _alpha(alpha)
    inv = (1.0 - 2.10443 * a + 2.08877 * a**3 - 0.94813 * a**5 - 1.372 * a**6
           + 3.87 * a**8 - 4.19 * a**10)
    return _out(1.0 / inv, scalar)

# --------------------------------------------------------------------------- registry
class Reference(NamedTuple):
    """One reference limit: ``(function, validity, source)`` plus its range and signature.

    Attributes
    ----------
    function : callable
        The reference function.
    validity : str
        Where it holds and how accurately (measured against the MoR solver).
    source : str
        Author, year, journal; the thesis equations it relates to.
    alpha_min, alpha_max : float or None
        Closed range of tube radii where it meets the accuracy in ``validity``; ``None``
        for a reference that is not a tube result (:func:`basset_slip_drag`).
    arguments : tuple of str
        Argument names of ``function``.
    quantities : tuple of str
        What it returns.
    """

    function: Callable[..., object]
    validity: str
    source: str
    alpha_min: float | None
    alpha_max: float | None
    arguments: tuple[str, ...]
    quantities: tuple[str, ...]


REFERENCES: dict[str, Reference] = {
    "bungay_brenner": Reference(
        bungay_brenner,
        "composite exact as alpha -> 1 and usable for all alpha in (0, 1): K, D within 0.17 % "
        "(largest near alpha = 0.6-0.7), 3e-4 at 0.9, 2e-6 at 0.99",
        "Bungay & Brenner (1973), Int. J. Multiphase Flow 1, 25-56; Dechadilok & Deen (2006), "
        "Ind. Eng. Chem. Res. 45, 6953-6959; seed Figs 2.2, 2.3, 2.7, (2.34)-(2.35)",
        0.0, 1.0, ("alpha",), ("K", "D", "V")),
    "lubrication_leading": Reference(
        lubrication_leading,
        "alpha -> 1: K high by ~ (73/60)(1 - alpha), within 6.2 % for alpha >= 0.95; "
        "D low by ~ (7/60)(1 - alpha); exact V - 1/2 ~ 2(1 - alpha)/3",
        "Bungay & Brenner (1973), Int. J. Multiphase Flow 1, 25-56; seed (2.34)",
        0.95, 1.0, ("alpha",), ("K", "D", "V")),
    "haberman_sayre_K": Reference(
        haberman_sayre_K,
        "alpha <= 0.4 within 0.3 % (1.3 % low at 0.5, 4.5 % at 0.6, 34 % at 0.8)",
        "Haberman & Sayre (1958), David Taylor Model Basin Report 1143",
        0.0, 0.4, ("alpha",), ("K",)),
    "bohlin_K": Reference(
        bohlin_K,
        "alpha <= 0.5 within 0.5 %; fails above 0.6 (+48 % at 0.7, 1/K = 0 at 0.7347)",
        "Bohlin (1960), Trans. R. Inst. Technol. Stockholm 155",
        0.0, 0.5, ("alpha",), ("K",)),
    "faxen_small_alpha": Reference(
        faxen_small_alpha,
        "alpha <= 0.2: K within 0.07 % (1.4e-5 at 0.1), D within 0.1 %, V within 6e-5",
        "Faxen (1922), via Happel & Brenner (1965) Ch. 7; alpha**3 coefficient from the wall kernels "
        "(docs/references.md); "
        "seed (2.45)-(2.46)",
        0.0, 0.2, ("alpha",), ("K", "D", "V")),
    "murata_velocity": Reference(
        murata_velocity,
        "unbounded (j = 1) velocity: alpha <= 0.2 within 6e-5 at f = 0; the body-force part is "
        "off by the factor 1/K ~ 1 - 2.1 alpha",
        "Murata (1980), J. Phys. Soc. Jpn. 48, 1419 (seed refs [3], [70]); Faxen's first law; "
        "seed (2.43)-(2.46), Section 2.6.1",
        0.0, 0.2, ("alpha", "force"), ("V",)),
    "basset_slip_drag": Reference(
        basset_slip_drag,
        "exact for an unbounded sphere with Navier slip (any a > 0, gamma_tilde in [0, inf]); "
        "not a tube result",
        "Basset (1888), A Treatise on Hydrodynamics, vol. 2; docs/conventions.md; "
        "seed (3.31), (4.43)",
        None, None, ("a", "gamma_tilde"), ("F/(6 pi mu a U)",)),
}


def validity(name: str, alpha: float) -> bool:
    """Whether the tube radius ``alpha`` lies in the stated range of reference ``name``.

    Parameters
    ----------
    name : str
        A key of :data:`REFERENCES`.
    alpha : float
        Sphere radius on the tube radius, in (0, 1).

    Returns
    -------
    bool
        ``alpha_min <= alpha <= alpha_max``; always False for a reference that is not a
        tube result (``alpha_min is None``).

    Raises
    ------
    ParameterError
        For an unknown ``name`` or ``alpha`` outside (0, 1).
    """
    if name not in REFERENCES:
        raise ParameterError(f"name must be one of {sorted(REFERENCES)}, got {name!r}")
    a, scalar = _alpha(alpha)
    if not scalar:
        raise ParameterError(f"alpha must be a single number in (0, 1), got {alpha!r}")
    ref = REFERENCES[name]
    if ref.alpha_min is None or ref.alpha_max is None:
        return False
    return bool(ref.alpha_min <= float(a) <= ref.alpha_max)
