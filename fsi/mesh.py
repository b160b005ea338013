"""The reference geometry of route A: a half-disc particle in a finite tube (meridian plane).

Netgen's OCC kernel builds the tube section ``[-L, L] x [0, 1]`` with the undeformed particle
``z^2 + rho^2 < alpha^2`` cut out and glued back as a second face, so the interface is one
curve shared by both meshes; ``mesh.Curve(order)`` makes the elements follow the circle to the
order of the finite elements (curved high-order elements instead of fine straight ones).

Region names: materials ``fluid``, ``solid``; boundaries ``gamma`` (the particle surface),
``axis``, ``wall``, ``inlet`` (z = -L), ``outlet`` (z = +L).  With ``core > 0`` the solid is
the half-annulus ``core < r < alpha`` (a coating; the cell inside is not meshed) and its inner
boundary is ``cell``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .ngs import require

ngs = require()
from netgen.occ import Circle, Glue, OCCGeometry, Rectangle  # noqa: E402

# the slowest decaying Stokes eigenmode of the tube: disturbances fall off like
# exp(-LAMBDA1 |z|) (Re of the first eigenvalue, docs/kernels.md)
LAMBDA1 = 4.46630


@dataclass(frozen=True)
class Resolution:
    """Mesh and order of one route-A solve.

    order : polynomial order k of velocity and displacements (pressures k - 1)
    h : element size away from the particle
    h_particle : element size on the particle surface and in the gap
    half_length : the tube runs over ``-half_length <= z <= half_length``
    h_rear : element size on the rear half (z < 0) of the particle's boundaries, where a
        coated cell dimples (default ``h_particle``)
    """

    order: int
    h: float
    h_particle: float
    half_length: float
    h_rear: float | None = None

    def refined(self) -> Resolution:
        """The one refinement behind the error estimate: one order higher on the same mesh."""
        return replace(self, order=self.order + 1)


def half_length_for(tol: float, alpha: float) -> float:
    """Tube half-length at which truncating the ends changes V by less than ``tol / 100``.

    The error of imposing Poiseuille flow at ``|z| = L`` travels to the particle and back:
    ``~ exp(-2 LAMBDA1 (L - alpha))`` (measured in tests/test_fsi_ale.py).
    """
    return alpha + math.log(100.0 / tol) / (2 * LAMBDA1) + 0.5


def resolution_for(tol: float, alpha: float, eps: float = 0.0) -> Resolution:
    """Mesh and order expected to meet ``tol`` on V (checked afterwards by one refinement).

    At least order 4 once the gap's strain indicator ``eps delta^-5/2`` (2.34) exceeds 0.3:
    the particle's surface at the equator then carries strains of order one, which order 3
    on this mesh resolves too poorly for Newton (pointwise J - 1 of several per cent)."""
    order = 3 if tol >= 1e-4 else 4 if tol >= 1e-7 else 5 if tol >= 1e-9 else 6
    delta = (1.0 - alpha) / alpha
    if eps * delta**-2.5 > 0.3:
        order = max(order, 4)
    # 0.05 on the particle: at alpha = 0.6, eps = 0.2 coarser meshes (0.1) leave element-scale
    # waves of 1e-4 in the surface at the equator and V uncertain at 1e-6 on some meshes
    h_particle = min(0.05, 0.25 * (1.0 - alpha), 0.2 * alpha)
    return Resolution(order, 0.5, h_particle, half_length_for(tol, alpha))


def _half_disc(radius: float):
    return Circle((0, 0), radius).Face() * Rectangle(2 * radius, radius).Face().Move((-radius, 0, 0))


def tube_mesh(alpha: float, res: Resolution, core: float = 0.0):
    """Curved order-``res.order`` mesh of the tube section with the reference particle
    (with ``core > 0``: a coating of inner radius ``core``, its cavity left out)."""
    L = res.half_length
    rect = Rectangle(2 * L, 1.0).Face().Move((-L, 0, 0))
    half = _half_disc(alpha)
    fluid = rect - half
    if core > 0:
        half = half - _half_disc(core)
    fluid.faces.name = "fluid"
    half.faces.name = "solid"
    half.faces.maxh = res.h_particle
    for face in (fluid, half):
        for e in face.edges:
            c = e.center
            h_edge = res.h_particle if res.h_rear is None or c.x >= 0 else res.h_rear
            if core > 0 and all(abs(math.hypot(q.x, q.y) - core) < 1e-9 for q in (e.start, e.end)):
                e.name = "cell"
                e.maxh = h_edge
            elif abs(c.y) < 1e-12:
                e.name = "axis"
            elif abs(c.y - 1) < 1e-12:
                e.name = "wall"
            elif abs(c.x + L) < 1e-12:
                e.name = "inlet"
            elif abs(c.x - L) < 1e-12:
                e.name = "outlet"
            else:
                e.name = "gamma"
                e.maxh = h_edge
    geo = OCCGeometry(Glue([fluid, half]), dim=2)
    mesh = ngs.Mesh(geo.GenerateMesh(maxh=res.h, grading=0.3))
    mesh.Curve(res.order)
    return mesh
