"""The built-in methods of a scene, registered in :mod:`harmonic.methods`.

Each registration says what the method accepts and names its runner; the scene
(:class:`harmonic.scene.Scene`), the scene files, the sweeps and ``tubeflow solve --help``
read it from the registry.  A new method is one :func:`~harmonic.methods.register` call
here (or in its own package, see :mod:`harmonic.methods`) with a runner
``run(scene, allow_unconverged, t0) -> dict`` that returns the JSON object (the helpers of
:mod:`compare.run` give the shared keys); ``docs/methods.md`` walks through one.
"""

from __future__ import annotations

import functools

from harmonic.methods import Method, register
from harmonic.scene import OUTPUTS

from .run import _run_auto
from .run_fsi import run_fsi
from .run_limits import run_lubrication, run_unbounded
from .run_tube import run_bie, run_mor


def _prepare_mor() -> None:
    import mor.wall

    mor.wall.preload()   # the moment table and the wall's master entries: loaded once


def _prepare_bie() -> None:
    from bie.warmup import ensure_compiled

    ensure_compiled()    # bie's numba kernels, with a progress line when the cache is cold


#: what bie does not compute (the reflection diagnostics and the solid's first-order problem are mor's)
_NOT_BIE = ("residuals", "critical_force", "first_order")
_FSI = ("K", "D", "V", "dP_extra", "reflections", "deformation", "validity", "traction")

register(Method("mor", "method of reflections with the exact wall operator", run_mor,
                particles=("rigid", "coated"), prepare=_prepare_mor))
register(Method("bie", "boundary integrals with the tube Green's function (independent route)", run_bie,
                particles=("rigid", "coated"), shapes=("sphere", "prolate", "oblate", "curve"),
                variants=("green", "wall", "unbounded"),
                outputs=tuple(o for o in OUTPUTS if o not in _NOT_BIE), prepare=_prepare_bie))
register(Method("unbounded", "Chapter 3's framework without the tube wall (first reflection)", run_unbounded,
                particles=("rigid", "coated"), flows=("poiseuille", "shear"), driven=False, off_axis=True))
register(Method("lubrication", "Bungay-Brenner's composite (rigid, near contact)", run_lubrication))
register(Method("auto", "the cheapest of these that meets --tol (the JSON says which and why)", _run_auto,
                particles=("rigid", "coated"), shapes=("sphere", "prolate", "oblate"), prepare=_prepare_mor))
register(Method("coupled", "finite deformation (fsi route B): bie on the deformed shape + a neo-Hookean "
                "finite-element particle; needs --eps", functools.partial(run_fsi, route="coupled"),
                needs_eps=True, outputs=_FSI, default_tol=1e-6))
register(Method("ale", "finite deformation (fsi route A): the seed's ALE finite-element model of the elastic "
                "particle or (--darcy) the coated cell; needs --eps", functools.partial(run_fsi, route="ale"),
                particles=("rigid", "coated"), needs_eps=True, outputs=(*_FSI, "cell_pressure"), default_tol=1e-6))
