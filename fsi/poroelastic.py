"""The hydrogel coating at finite strain: a non-linear poroelastic skeleton (Appendix C, (4.82)-(4.84)).

Units of :mod:`fsi.solid`: stresses on the fluid scale ``mu_f V0 / rho0``, lengths on the tube
radius, the *scaled* skeleton displacement ``u`` (a material point ``X`` moves to
``x = X + eps u``), ``H = grad_X u``, ``F = I + eps H``, ``J = det F`` (hoop factor included,
:mod:`fsi.axisym`).

**Effective stress.**  Terzaghi's effective stress is the compressible neo-Hookean law (4.14),
in the fluid's stress unit (``mu_s = mu_f V0 / (eps rho0)``)::

    sigma' = [lam (J - 1) I + (B - I) / J] / eps,     lam = lambda / mu_s = 2 nu / (1 - 2 nu)

the Cauchy stress of the energy ``W = (I_1 - 3)/2 - ln J + lam (J - 1)^2 / 2`` (per ``mu_s``).
Appendix C prints (C.40) without the ``1/J``; that law has no such energy and is not the one of
(4.14) and (B.3), which agree with each other -- the ``1/J`` is kept.  Its nominal stress is
(B.3) with the scaled displacement::

    P' = J sigma' F^-T = H + H^T F^-T + lam [(J - 1)/eps] cof F

i.e. :func:`fsi.solid.first_piola` with the "pressure" ``pi = -lam (J - 1)/eps``, and the total
nominal stress of (4.84) adds the pore pressure: ``P = P' - p_p cof F = first_piola(H, p_p + pi)``.
``pi`` is an unknown of its own (a mixed form), tied to the strain by

    2 nu (J - 1)/eps + (1 - 2 nu) pi = 0,

regular for every ``nu`` in ``[0, 1/2]``; ``nu = 1/2`` is the incompressible skeleton, where the
residual is exactly :func:`fsi.solid.residual` with the pressure ``p_p + pi``.

**Darcy flow.**  The flux relative to the skeleton ``q = phi_f (v_p - v_s) = -kappa0 grad_x p_p``
(4.10) with the seed's permeability ``kappa(phi_f) = 1`` at any strain; pulled back, the nominal
flux is ``Q = J F^-1 q = -K grad_X p_p`` with ``K = kappa0 J C^-1`` (4.82), and ``div_X Q = 0``
(4.83): the skeleton's rigid translation ``J F^-1 v_s`` of (4.83) is divergence free by Piola's
identity, so it enters only through the interface flux (:mod:`fsi.coated_model`).
"""

from __future__ import annotations

import math

from . import axisym, solid
from .axisym import Tensor
from .ngs import require

ngs = require()


def lame(nu: float) -> float:
    """``lambda / mu_s = 2 nu / (1 - 2 nu)`` (inf for the incompressible skeleton, nu = 1/2)."""
    return math.inf if nu >= 0.5 else 2.0 * nu / (1.0 - 2.0 * nu)


def first_piola(H: Tensor, p_p, pi, eps) -> Tensor:
    """Total nominal stress ``P = J (sigma' - p_p I) F^-T`` (4.84), regular at ``eps = 0``."""
    return solid.first_piola(H, p_p + pi, eps)


def effective_stress(H: Tensor, pi, eps) -> Tensor:
    """Terzaghi's effective stress ``sigma'`` (4.14) in the current configuration."""
    return solid.cauchy(H, pi, eps)


def permeability(H: Tensor, eps, darcy: float):
    """``K = kappa0 J C^-1`` (4.82), the 2 x 2 meridional block (the flux has no hoop part)."""
    F = solid.deformation_gradient(H, eps)
    return ngs.Inv(F.m.trans * F.m) * (darcy * F.det())


def darcy_flux(H: Tensor, p_p, eps, darcy: float):
    """Current Darcy flux ``q = -kappa0 F^-T grad_X p_p`` (4.10), relative to the skeleton."""
    F = solid.deformation_gradient(H, eps)
    return -darcy * (ngs.Inv(F.m).trans * ngs.grad(p_p))


def residual(u, pi, p_p, d, q_pi, s, eps, nu: float, darcy: float):
    """Weak residual density of the skeleton and its Darcy flow on the reference coating.

    ``[P : grad d - q_pi (2 nu (J - 1)/eps + (1 - 2 nu) pi) + K grad p_p . grad s] rho``
    (4.84), (4.82)-(4.83), the mixed constraint of the module docstring; tested with ``d``,
    ``q_pi`` and ``s``.  Integrate over the coating with ``dx``; the interfaces add the fluid
    traction, the cell pressure and the Darcy inflow (:mod:`fsi.coated_model`).
    """
    H = axisym.grad(u)
    r = axisym.rho()
    out = solid.residual(u, p_p + pi, d, q_pi * (2.0 * nu), eps) - (1.0 - 2.0 * nu) * q_pi * pi * r
    return out + (permeability(H, eps, darcy) * ngs.grad(p_p)) * ngs.grad(s) * r
