"""The incompressible neo-Hookean particle, written once for both fsi routes.

Units are the seed's (2.15)-(2.17): stresses on the fluid scale ``mu_f V0 / rho0``, lengths on
the tube radius, and the displacement on ``eps rho0`` -- the unknown ``u`` is the *scaled*
displacement, the material point ``X`` moves to ``x = X + eps u``.  With ``H = grad_X u``,
``F = I + eps H`` and ``J = det F`` the Cauchy stress is (2.22)

    sigma_s = -p_s I + (F F^T - I) / (eps J)      (J = 1 by (2.23))

and the first Piola-Kirchhoff stress of (2.78), ``P = J sigma_s F^-T``, is

    P = (F - F^-T) / eps - p_s cof F = H + H^T F^-T - p_s cof F,

the derivative of the strain energy ``W = (|F|^2 - 3) / (2 eps) - ln(J) / eps`` plus the
constraint ``-p_s (J - 1)``.  (The seed prints the first term of (2.92) with sigma_s where P
is meant, and uses the physical displacement, so its 1/eps multiplies F - F^-T; here the
1/eps is cancelled analytically.)  Written this way every term is regular at eps = 0, where
the problem is the leading-order one of (2.48)-(2.51): ``P -> grad u + grad u^T - p_s I``,
``(J - 1)/eps -> div u``.  The hoop terms of (2.92) come from :mod:`fsi.axisym`.
"""

from __future__ import annotations

from . import axisym
from .axisym import Tensor


def deformation_gradient(H: Tensor, eps) -> Tensor:
    """``F = I + eps H`` (the seed's (2.78) with the scaled displacement)."""
    return axisym.identity() + H * eps


def first_piola(H: Tensor, p, eps) -> Tensor:
    """``P = H + H^T F^-T - p cof F`` (2.78), regular at ``eps = 0``."""
    F = deformation_gradient(H, eps)
    FiT = F.inv().T
    return H + H.T * FiT - F.cof() * p


def volume_change(H: Tensor, eps):
    """``(J - 1) / eps`` expanded exactly: ``tr H + eps I_2(H) + eps^2 det H`` (2.23), (2.89)."""
    return H.trace() + H.minors() * eps + H.det() * (eps * eps)


def cauchy(H: Tensor, p, eps) -> Tensor:
    """``sigma_s = -p I + (H + H^T + eps H H^T) / J`` (2.22) in the current configuration."""
    F = deformation_gradient(H, eps)
    return (H + H.T + H * H.T * eps) * (1 / F.det()) - axisym.identity() * p


def residual(u, p, d, q, eps, force=0.0):
    """Weak residual density of the particle in the reference configuration.

    ``[P : grad d - J f d_z - q (J - 1)/eps] rho`` (2.92)-(2.93): integrate over the
    reference particle with ``dx``; the fluid traction enters through the boundary terms the
    route adds.  ``force`` is the body force per unit current volume (``f``, (2.21)), a number
    or a coefficient function (e.g. an unknown of a NumberSpace).
    """
    H = axisym.grad(u)
    J = deformation_gradient(H, eps).det()
    P = first_piola(H, p, eps)
    return (P.inner(axisym.grad(d)) - J * force * d[0] - q * volume_change(H, eps)) * axisym.rho()


def stretch_extremes(mesh, u, eps: float, order: int, region=None) -> tuple[float, float]:
    """``(smallest principal stretch, largest |J - 1|)`` of the displacement ``u`` (a
    GridFunction) over the quadrature points of ``region`` (default the whole mesh).

    The first says how far the particle is squeezed locally (a neo-Hookean surface creases
    near 0.65 and is linearly unstable below 0.544); the second how well the weakly imposed
    incompressibility (2.23) holds pointwise."""
    import ngsolve as ngs
    import numpy as np

    pts = mesh.MapToAllElements(ngs.IntegrationRule(ngs.TRIG, 2 * order),
                                region if region is not None else mesh.Materials(".*"))
    F = deformation_gradient(axisym.grad(u), eps)
    m = F.m(pts).reshape(-1, 2, 2)
    hoop = F.h(pts)[:, 0]
    stretch = min(np.linalg.svd(m, compute_uv=False).min(), hoop.min())
    J = np.linalg.det(m) * hoop
    return float(stretch), float(np.abs(J - 1).max())
