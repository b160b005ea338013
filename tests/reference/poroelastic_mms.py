"""A manufactured finite deformation of the coating's poroelastic skeleton (seed Appendix B.1/C).

The seed validates the coated model by mesh refinement alone (B.2); here the skeleton and its
Darcy flow are driven through a prescribed, non-isochoric map of the half-annulus

    z = Z + d (Z^2 - R^2 / 2) / 2,   rho = R (1 + c Z)

with a prescribed Darcy pressure ``p_p``.  sympy writes the nominal stress from the textbook
compressible neo-Hookean law and Terzaghi's decomposition in the *physical* displacement --
``P = [lam (J - 1) J F^-T + F - F^-T] / eps - p_p J F^-T`` ((4.14), (B.3), (4.84)) -- and the
nominal Darcy flux ``Q = -kappa0 J C^-1 grad_X p_p`` (4.82), then differentiates them for the
body force ``b = -Div P`` and the fluid source ``g = Div Q`` that drive the map; the
finite-element skeleton (fsi.poroelastic, written with the scaled displacement and a mixed
pressure) must reproduce it.
"""

from __future__ import annotations

import sympy as sp

Z, R = sp.symbols("Z R", real=True)


def coating_map(d: float, c: float, eps: float, nu: float, darcy: float):
    """Scaled displacement, mixed pressure, Darcy pressure, body force, source and boundary data.

    Returns a dict of sympy expressions in (Z, R): ``u`` (2), ``pi``, ``p`` (Darcy pressure),
    ``b`` (2, per reference volume), ``g`` (per reference volume), ``P`` (dict: 2x2 block and
    hoop), ``Q`` (2).
    """
    x = sp.Matrix([Z + d * (Z**2 - R**2 / 2) / 2, R * (1 + c * Z)])
    F = x.jacobian([Z, R])
    Fh = x[1] / R
    J = F.det() * Fh
    lam = sp.nsimplify(2 * nu) / (1 - sp.nsimplify(2 * nu)) if nu < 0.5 else None
    p = sp.Rational(3, 10) + Z * R**2 / 2 + Z**3 / 3
    FiT = F.inv().T
    vol = (J - 1) / eps
    P = (F - FiT) / eps + (lam * vol * J - p * J) * FiT
    Ph = (Fh - 1 / Fh) / eps + (lam * vol * J - p * J) / Fh
    # axisymmetric divergence of a tensor with rows z, rho
    div_z = sp.diff(P[0, 0], Z) + sp.diff(P[0, 1], R) + P[0, 1] / R
    div_r = sp.diff(P[1, 0], Z) + sp.diff(P[1, 1], R) + (P[1, 1] - Ph) / R
    C = F.T * F
    gradp = sp.Matrix([sp.diff(p, Z), sp.diff(p, R)])
    Q = -darcy * J * C.inv() * gradp
    g = sp.diff(Q[0], Z) + sp.diff(R * Q[1], R) / R
    u = (x - sp.Matrix([Z, R])) / eps
    return {"u": [u[0], u[1]], "pi": -lam * vol, "p": p, "b": [-div_z, -div_r], "g": g,
            "P": {"zz": P[0, 0], "zr": P[0, 1], "rz": P[1, 0], "rr": P[1, 1], "hh": Ph}, "Q": [Q[0], Q[1]]}
