"""The registry of scene methods: what each solver accepts, so that a scene is checked
without this layer knowing the solvers above it.

A *method* is a way to solve a :class:`harmonic.scene.Scene` (``mor``, ``bie``,
``unbounded``, ``lubrication``, ``auto``, ``coupled``, ...).  The layer that runs scenes
registers each method once with a :class:`Method`: its name, a one-line summary (the
``--method`` help), what it accepts (particles, shapes, wall variants, flows, a body force,
an off-axis position, the strain parameter), which outputs it computes, a default
tolerance, and the runner ``run(scene, allow_unconverged) -> dict`` that produces the
``tubeflow solve --json`` object.  :class:`~harmonic.scene.Scene` validates every scene
against the method it names; the command line takes its choices (``--method``,
``--variant``, ``--shape``, ``--flow``) from here.

Registering a new method (``docs/methods.md`` has a worked example)::

    from harmonic.methods import Method, register

    register(Method("mymethod", "one line for --help", run=my_runner,
                    particles=("rigid",), needs_eps=True, default_tol=1e-6))

The built-in methods are registered by :mod:`compare.methods` (imported with any
:mod:`compare` module).  A package outside tubeflow registers on import and declares
itself under the entry-point group ``tubeflow.methods`` (the module to import), which
:func:`get` loads the first time it meets a name it does not know.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .exceptions import ParameterError

PARTICLES = ("rigid", "coated")
ENTRY_POINTS = "tubeflow.methods"


@dataclass(frozen=True)
class Method:
    """What one method accepts and how it runs.

    Attributes
    ----------
    name : str
        The ``method`` of a scene (``--method NAME``).
    summary : str
        One line: what the method is (shown by ``tubeflow solve --help``).
    run : callable
        ``run(scene, allow_unconverged) -> dict``: the JSON object of ``tubeflow solve --json``.
    particles : tuple of str
        ``"rigid"`` (no coating; also the elastic particle of the deformation outputs) and/or
        ``"coated"`` (the Chapter 4 cell, given by ``darcy``).
    shapes : tuple of str
        Particle shapes on the axis (``"sphere"`` first).
    variants : tuple of str
        Wall treatments; the first is the default; empty: the method has none.
    flows : tuple of str
        Background flows (``"poiseuille"``, ``"shear"``).
    driven : bool
        Whether a body force or a prescribed velocity is accepted (else the particle is free).
    off_axis : bool
        Whether the particle may sit off the axis (``beta``).
    needs_eps : bool
        Finite deformation: the strain parameter ``eps > 0`` is required.
    outputs : tuple of str or None
        The outputs it can compute (None: all of :data:`harmonic.scene.OUTPUTS`).
    default_tol : float or None
        The tolerance when a scene file or command line gives none (None: the library default,
        :mod:`harmonic.settings`).
    prepare : callable or None
        Called before the clock of a timed solve starts (imports, tables, compiled kernels).
    """

    name: str
    summary: str
    run: Callable[..., dict[str, Any]]
    particles: tuple[str, ...] = ("rigid",)
    shapes: tuple[str, ...] = ("sphere",)
    variants: tuple[str, ...] = ()
    flows: tuple[str, ...] = ("poiseuille",)
    driven: bool = True
    off_axis: bool = False
    needs_eps: bool = False
    outputs: tuple[str, ...] | None = None
    default_tol: float | None = None
    prepare: Callable[[], None] | None = None

    def __post_init__(self) -> None:
        if not self.name or not self.name.replace("-", "").replace("_", "").isalnum():
            raise ParameterError(f"method name must be a word, got {self.name!r}")
        bad = [p for p in self.particles if p not in PARTICLES]
        if bad or not self.particles:
            raise ParameterError(f"method {self.name!r}: particles must be among {PARTICLES}, got {self.particles!r}")
        if not self.shapes or self.shapes[0] != "sphere":
            raise ParameterError(f"method {self.name!r}: shapes must start with 'sphere', got {self.shapes!r}")
        if not self.flows:
            raise ParameterError(f"method {self.name!r}: flows must not be empty")

    def computes(self, output: str) -> bool:
        """Whether the method can compute ``output``."""
        return self.outputs is None or output in self.outputs


_REGISTRY: dict[str, Method] = {}
_loaded_entry_points = False


def register(method: Method, *, replace: bool = False) -> Method:
    """Add ``method`` to the registry (``replace=True`` to redefine a name)."""
    if method.name in _REGISTRY and not replace and _REGISTRY[method.name] != method:
        raise ParameterError(f"method {method.name!r} is already registered (pass replace=True to redefine it)")
    _REGISTRY[method.name] = method
    return method


def unregister(name: str) -> None:
    """Remove a method (tests, or a plugin that withdraws one)."""
    _REGISTRY.pop(name, None)


def _load_entry_points() -> None:
    global _loaded_entry_points
    if _loaded_entry_points:
        return
    _loaded_entry_points = True
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINTS):
        ep.load()   # the module registers its methods on import


def names() -> tuple[str, ...]:
    """The registered method names, in registration order."""
    if not _REGISTRY:
        _load_entry_points()
    return tuple(_REGISTRY)


def get(name: str) -> Method:
    """The method called ``name``; ParameterError listing the registered ones otherwise."""
    if name not in _REGISTRY:
        _load_entry_points()
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        known = ", ".join(_REGISTRY) or "none registered (import compare, which registers the built-in methods)"
        raise ParameterError(f"method must be one of {known}; got {name!r}") from None


def offering(attribute: str, value: object) -> tuple[str, ...]:
    """Names of the methods whose ``attribute`` (a tuple such as ``shapes``, or a flag such as
    ``off_axis``) contains or is ``value``."""
    out = []
    for m in _REGISTRY.values():
        have = getattr(m, attribute)
        if (value in have) if isinstance(have, tuple) else bool(have) == bool(value):
            out.append(m.name)
    return tuple(out)


def union(attribute: str) -> tuple[str, ...]:
    """Every value of a tuple attribute over the registered methods (first-seen order):
    the command line's choices of ``--shape``, ``--variant``, ``--flow``."""
    seen: dict[str, None] = {}
    for m in _REGISTRY.values():
        seen.update(dict.fromkeys(getattr(m, attribute)))
    return tuple(seen)


def either(names_: tuple[str, ...]) -> str:
    """``'a'``, ``'a' or 'b'``, ``'a', 'b' or 'c'`` (for messages)."""
    q = [repr(n) for n in names_]
    if not q:
        return "none"
    return q[0] if len(q) == 1 else ", ".join(q[:-1]) + " or " + q[-1]
