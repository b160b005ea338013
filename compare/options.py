"""The options of a scene: one table that the scene files, the sweeps and the command line
all read.

Each :class:`Option` is a key of a scene file, a flag of ``tubeflow solve`` (``--key`` with
hyphens) and a value type; :data:`OPTIONS` lists them in the order the command line shows
them.  Nothing here needs :mod:`argparse` (the parser is built from this table in
:mod:`compare.argv`), so a scene file or a sweep point is read and checked without the CLI.
The method, variant, shape and flow choices are those the methods registered
(:mod:`harmonic.methods`, :mod:`compare.methods`).

:func:`normalize_value` checks one value, :func:`normalize_scene` a whole mapping (keys
canonical, the force/velocity pair exclusive), :func:`to_scene` turns a mapping into a
:class:`harmonic.scene.Scene`, :func:`scene_mapping` a Scene back into a mapping.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from harmonic import methods
from harmonic.exceptions import ParameterError

from . import methods as _builtin  # noqa: F401 - registers the built-in methods

#: scene key -> option key, for keys named unlike the option (``samples`` is ``--sample``)
ALIASES = {"samples": "sample"}
#: option key -> the key written in scene files
KEYS = {"sample": "samples"}


class SceneFileError(ParameterError):
    """A scene file or scene key that cannot be used (one line, names the file and the key)."""


@dataclass(frozen=True)
class Option:
    """One scene key / ``tubeflow solve`` flag.

    ``kind`` is ``"float"``, ``"int"``, ``"str"``, ``"flag"`` (a switch), ``"samples"``
    (``THETA[:PHI]``, repeatable) or ``"outputs"`` (a comma-separated list); ``choices`` a
    tuple or a function returning one (the registered methods); ``group`` the help section;
    ``exclusive`` the name of a set of options of which one at most is given.
    """

    key: str
    kind: str
    help: str
    default: Any = None
    choices: tuple[str, ...] | Callable[[], tuple[str, ...]] | None = None
    group: str | None = None
    metavar: str | None = None
    exclusive: str | None = None

    @property
    def flag(self) -> str:
        return "--" + self.key.replace("_", "-")

    @property
    def scene_key(self) -> str:
        return KEYS.get(self.key, self.key)

    def allowed(self) -> tuple[str, ...] | None:
        return self.choices() if callable(self.choices) else self.choices


# --------------------------------------------------------------------------- text values
def parse_sample(text: str) -> tuple[float, float]:
    """``THETA`` or ``THETA:PHI`` (radians) -> ``(theta, phi)``; ValueError otherwise."""
    parts = str(text).split(":")
    if len(parts) > 2:
        raise ValueError(f"sample must be THETA or THETA:PHI, got {text!r}")
    try:
        vals = [float(x) for x in parts]
    except ValueError:
        raise ValueError(f"sample must be numbers THETA[:PHI], got {text!r}") from None
    return (vals[0], vals[1] if len(vals) == 2 else 0.0)


def parse_outputs(text: str) -> tuple[str, ...]:
    """``K,D,V`` -> ``("K", "D", "V")`` (an empty string: no optional outputs; an empty name is
    an error)."""
    if not str(text).strip():
        return ()
    names = tuple(x.strip() for x in str(text).split(","))
    if not all(names):
        raise ValueError(f"empty name in {text!r}: write NAME,NAME,... (e.g. K,D,V)")
    return names


def _method_help() -> str:
    return "; ".join(f"{m} = {methods.get(m).summary}" for m in methods.names())


def _tol_help() -> str:
    from harmonic.settings import DEFAULTS

    special = ", ".join(f"{m} {methods.get(m).default_tol:g}" for m in methods.names()
                        if methods.get(m).default_tol is not None)
    return (f"relative tolerance on K, D, V and dP+, in (0, 0.1] (default {DEFAULTS.tol:g}"
            + (f"; {special}" if special else "") + ")")


def _choices(attribute: str) -> Callable[[], tuple[str, ...]]:
    return lambda: methods.union(attribute)


_OUTPUT_LIST = ("K, D, V, dP_extra, reflections, residuals, traction, deformation, critical_force, "
                "first_order, validity, cell_pressure")
_BIE = "particle shape and wall (--method bie; auto takes the shape too)"
_COATED = ("coated cell (Chapter 4): the particle is coated when --darcy is given; a coated cell "
           "is force free in this model (no --force or --velocity)")
_PHYS = "physical inputs (SI units; all four give eps and dimensional results)"
_OUT = "outputs"

OPTIONS: dict[str, Option] = {o.key: o for o in (
    Option("outputs", "outputs", metavar="NAME,...",
           help="compute exactly these outputs, comma-separated, from: " + _OUTPUT_LIST + ". Without "
                "--outputs: K, D, V, dP_extra and reflections, plus validity with --eps or the physical "
                "inputs; the output flags (--traction, --critical-force, --first-order, --residuals) add "
                "to either"),
    Option("method", "str", default="mor", choices=methods.names,
           help=lambda: "solver (default mor): " + _method_help()),
    Option("force_method", "flag", default=False,
           help="run --method even outside its intended range (lubrication far from contact)"),
    Option("flow", "str", default="poiseuille", choices=_choices("flows"),
           help="background flow (default poiseuille): poiseuille = (1 - rho^2) e_z in tube units; "
                "shear = v = x e_z (--method unbounded only; lengths and --darcy on the particle radius, "
                "--alpha not used)"),
    Option("beta", "float", default=0.0,
           help="off-axis distance of the particle centre in the Poiseuille flow, tube units, "
                "|beta| < 1 - alpha (default 0, on the axis; --method unbounded only)"),
    Option("variant", "str", choices=_choices("variants"), group=_BIE,
           help="wall treatment (default green): green = tube Green's function, only the particle "
                "discretised; wall = free-space kernel with the tube wall and end caps discretised; "
                "unbounded = no wall"),
    Option("shape", "str", default="sphere", choices=_choices("shapes"), group=_BIE,
           help="particle shape on the axis (default sphere): prolate/oblate spheroid (--aspect; --alpha "
                "is the equatorial radius) or curve (a body of revolution read from --curve; --alpha, "
                "if given, is the radius K and D refer to, default the curve's largest radius)"),
    Option("aspect", "float", default=1.0, group=_BIE,
           help="spheroid axial/equatorial semi-axis ratio: prolate in (1, 20], oblate in [0.05, 1) "
                "(default 1, the sphere)"),
    Option("curve", "str", metavar="FILE", group=_BIE,
           help="--shape curve: text file of the generating curve, two columns rho z (tube radii, "
                "whitespace or comma separated, # comments), from one pole to the other, first and "
                "last point on the axis"),
    Option("alpha", "float",
           help="particle radius / tube radius, in (0, 1) (required except for --flow shear and "
                "--shape curve)"),
    Option("force", "float", default=0.0, exclusive="drive",
           help="axial body force per unit volume f (units mu*V0/rho0^2), eq. (2.46) (default 0)"),
    Option("velocity", "float", exclusive="drive",
           help="inverse problem: prescribe the particle velocity V (units V0) and report the body "
                "force f that produces it"),
    Option("tol", "float", help=_tol_help),
    Option("alpha0", "float", group=_COATED,
           help="cell (core) radius / tube radius, in [0, alpha) (default 0 = poroelastic particle)"),
    Option("darcy", "float", group=_COATED,
           help="Darcy number kappa_0/rho_0^2 >= 0 of the coating (tube units)"),
    Option("slip", "float", group=_COATED,
           help="Beavers-Joseph slip gamma in [0, inf] (default inf = no slip; 0 = perfect slip); "
                "the effective slip is gamma/sqrt(darcy) per tube radius"),
    Option("poisson", "float", group=_COATED,
           help="Poisson's ratio of the coating skeleton, in [0, 0.5] (default 0.25)"),
    Option("sample", "samples", default=(), metavar="THETA[:PHI]", group=_OUT,
           help="a surface point: polar angle theta in [0, pi] (radians from the downstream axis, "
                "0 = front) and, optionally, the azimuth phi around the axis (radians, default 0; it "
                "matters for the non-axisymmetric flows of --method unbounded, and labels the rows of "
                "a coated cell); reports the surface displacement u_r^(0)(alpha, theta) (units "
                "eps*rho0; coated cells also u_r_inner on r = alpha0); repeatable"),
    Option("traction", "flag", default=False, group=_OUT,
           help="also report sigma_rr, sigma_rtheta at the sample angles (units mu*V0/rho0)"),
    Option("eps", "float", group=_OUT,
           help="strain parameter eps = mu*V0/(mu_s*rho0) >= 0: report the validity indicators "
                "eps*delta^-5/2 (2.34) and eps*alpha (2.37); required (> 0) by --method coupled"),
    Option("viscosity", "float", group=_PHYS, help="fluid viscosity mu_f (Pa s)"),
    Option("speed", "float", group=_PHYS, help="centre-line speed V0 of the tube flow (m/s)"),
    Option("shear_modulus", "float", group=_PHYS,
           help="shear modulus mu_s of the particle or coating skeleton (Pa)"),
    Option("tube_radius", "float", group=_PHYS, help="tube radius rho0 (m)"),
    Option("critical_force", "flag", default=False, group=_OUT,
           help="also report f* with u_r(alpha, 0) = 0 (Fig 2.9)"),
    Option("first_order", "flag", default=False, group=_OUT, help="also report V^(1) (2.77)"),
    Option("residuals", "flag", default=False, group=_OUT,
           help="also report the sphere and wall residuals (units V0)"),
    Option("no_reflections", "flag", default=False, group=_OUT,
           help="skip the reflection diagnostics (faster near contact)"),
    Option("allow_unconverged", "flag", default=False,
           help="print an unconverged result (converged=false) instead of failing"),
    Option("json", "flag", default=False, help="print one JSON object on stdout"),
)}

#: the output flags and the output each adds
OUTPUT_FLAGS = {"traction": "traction", "critical_force": "critical_force", "first_order": "first_order",
                "residuals": "residuals"}


def help_text(option: Option) -> str:
    return option.help() if callable(option.help) else option.help


def partners(key: str) -> set[str]:
    """The other option keys of ``key``'s exclusive set (force <-> velocity)."""
    group = OPTIONS[key].exclusive
    return set() if group is None else {k for k, o in OPTIONS.items() if o.exclusive == group and k != key}


# --------------------------------------------------------------------------- keys and values
def canonical_key(name: str, where: str = "scene") -> str:
    """The option key of a scene key ``name`` (hyphens as underscores, aliases resolved);
    unknown names raise :class:`SceneFileError` with the nearest valid key."""
    key = str(name).strip().replace("-", "_")
    key = ALIASES.get(key, key)
    if key in OPTIONS:
        return key
    valid = sorted(o.scene_key for o in OPTIONS.values())
    near = difflib.get_close_matches(KEYS.get(key, key), valid, n=1, cutoff=0.6)
    hint = f"did you mean {near[0]!r}?" if near else "valid keys: " + ", ".join(valid)
    raise SceneFileError(f"{where}: unknown key {name!r} ({hint})")


def _number(key: str, value: Any, where: str, kind: str) -> float | int:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SceneFileError(f"{where}: {key} must be a number, got {value!r}")
    if kind == "int":
        if isinstance(value, float) and not value.is_integer():
            raise SceneFileError(f"{where}: {key} must be an integer, got {value!r}")
        return int(value)
    return float(value)


def _sample_value(value: Any, where: str) -> tuple[float, float]:
    if isinstance(value, str):
        try:
            return parse_sample(value)
        except ValueError as e:
            raise SceneFileError(f"{where}: samples: {e}") from None
    if isinstance(value, list | tuple):
        if len(value) not in (1, 2):
            raise SceneFileError(f"{where}: samples: each sample is THETA or [THETA, PHI], got {value!r}")
        t = _number("samples", value[0], where, "float")
        p = _number("samples", value[1], where, "float") if len(value) == 2 else 0.0
        return (t, p)
    return (_number("samples", value, where, "float"), 0.0)


def _outputs_value(value: Any, where: str) -> tuple[str, ...]:
    items = [value] if isinstance(value, str) else value
    if not isinstance(items, list | tuple) or not all(isinstance(x, str) for x in items):
        raise SceneFileError(f"{where}: outputs must be a list of names, e.g. [\"K\", \"V\"], got {value!r}")
    out: list[str] = []
    for x in items:
        try:
            out.extend(parse_outputs(x))
        except ValueError:
            raise SceneFileError(f"{where}: outputs: empty name in {x!r}") from None
    return tuple(out)


def normalize_value(key: str, value: Any, where: str = "scene") -> Any:
    """Check a value of option ``key`` and return it normalised: floats, ints, bools, strings;
    ``samples`` a tuple of ``(theta, phi)``; ``outputs`` a tuple of names."""
    opt = OPTIONS[key]
    name = opt.scene_key
    if opt.kind == "flag":
        if not isinstance(value, bool):
            raise SceneFileError(f"{where}: {name} is a flag: write {name} = true or false, got {value!r}")
        return value
    if opt.kind == "samples":
        # a list of samples, each THETA, "THETA:PHI" or [THETA, PHI]; a bare value is one sample
        items = value if isinstance(value, list | tuple) else [value]
        return tuple(_sample_value(v, where) for v in items)
    if opt.kind == "outputs":
        return _outputs_value(value, where)
    allowed = opt.allowed()
    if allowed is not None:
        if value not in allowed:
            near = difflib.get_close_matches(str(value), [str(c) for c in allowed], n=1, cutoff=0.6)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise SceneFileError(f"{where}: {name} must be one of {', '.join(allowed)}, got {value!r}{hint}")
        return value
    if opt.kind in ("float", "int"):
        if isinstance(value, str) and opt.kind == "float" and value.strip().lower() in (
                "inf", "+inf", "-inf", "infinity", "-infinity"):
            return float(value)
        return _number(name, value, where, opt.kind)
    if not isinstance(value, str):
        raise SceneFileError(f"{where}: {name} must be a string, got {value!r}")
    return value


def normalize_scene(scene: Mapping[str, Any], where: str = "scene") -> dict[str, Any]:
    """Validate the keys and values of a scene mapping; return it with canonical (scene-file) keys."""
    out: dict[str, Any] = {}
    for name, value in scene.items():
        if isinstance(value, dict):
            inner = next(iter(value), "alpha")
            raise SceneFileError(f"{where}: [{name}] tables are not scene keys; write the keys at the "
                                 f"top level (e.g. {inner} = ...)")
        key = canonical_key(name, where)
        skey = OPTIONS[key].scene_key
        if skey in out:
            raise SceneFileError(f"{where}: key {skey!r} given twice (as {name!r})")
        out[skey] = normalize_value(key, value, where)
    for skey in out:
        key = ALIASES.get(skey, skey)
        for other in partners(key):
            if OPTIONS[other].scene_key in out and key < other:
                raise SceneFileError(f"{where}: give either {skey} or {OPTIONS[other].scene_key}, not both")
    return out


def merge(base: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``overrides`` applied; an override of one option of an exclusive pair drops
    the other from ``base`` (a swept ``velocity`` replaces the file's ``force``)."""
    out = dict(base)
    for skey in overrides:
        for other in partners(ALIASES.get(skey, skey)):
            out.pop(OPTIONS[other].scene_key, None)
    out.update(overrides)
    return out


def value(scene: Mapping[str, Any], key: str) -> Any:
    """The value of option ``key`` in a scene mapping (scene-file keys, or the option keys of
    parsed flags), or the option's default."""
    opt = OPTIONS[key]
    return scene.get(opt.scene_key, scene.get(key, opt.default))


# --------------------------------------------------------------------------- mapping <-> Scene
def outputs_of(scene: Mapping[str, Any]) -> tuple[str, ...]:
    """The outputs a scene mapping asks for: ``outputs`` (or the defaults, less ``reflections``
    with ``no_reflections``, plus ``validity`` with eps or the physical inputs), then the
    output flags."""
    from harmonic.scene import DEFAULT_OUTPUTS

    chosen = value(scene, "outputs")
    outs = [o for o in (DEFAULT_OUTPUTS if chosen is None else chosen)
            if not (o == "reflections" and value(scene, "no_reflections"))]
    for flag, name in OUTPUT_FLAGS.items():
        if value(scene, flag) and name not in outs:
            outs.append(name)
    if chosen is None and (value(scene, "eps") is not None or value(scene, "viscosity") is not None):
        outs.append("validity")
    return tuple(outs)


_SCENE_FIELDS = ("alpha", "force", "velocity", "method", "alpha0", "darcy", "slip", "poisson", "variant",
                 "shape", "aspect", "curve", "flow", "beta", "force_method", "viscosity", "speed",
                 "shear_modulus", "tube_radius", "eps")


def to_scene(scene: Mapping[str, Any]):
    """The :class:`~harmonic.scene.Scene` of a scene mapping (scene-file keys, or the keys of
    parsed ``tubeflow solve`` flags).  ``outputs`` replaces the default outputs (and then
    ``eps`` adds no ``validity``); the output flags add to either.  Without ``tol`` the
    method's default tolerance (:class:`harmonic.methods.Method`) applies."""
    from harmonic.scene import Scene

    kw = {k: value(scene, k) for k in _SCENE_FIELDS}
    tol = value(scene, "tol")
    if tol is None:
        tol = methods.get(kw["method"]).default_tol
    if tol is not None:
        kw["tol"] = tol
    samples = value(scene, "sample") or ()
    return Scene(outputs=outputs_of(scene), samples=tuple(t for t, _ in samples),
                 sample_phi=tuple(p for _, p in samples), **kw)


def scene_mapping(scene) -> dict[str, Any]:
    """A :class:`harmonic.scene.Scene` as a scene mapping (every field that has an option;
    defaults left out, ``outputs`` always written)."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(scene):
        val = getattr(scene, f.name)
        if f.name == "sample_phi":
            continue
        if f.name == "samples":
            if val:
                out["samples"] = tuple(zip(val, scene.sample_phi))
            continue
        if val is None:
            continue
        # without outputs the flags add to the defaults: a Scene's outputs are always written
        if f.name != "outputs" and f.default is not dataclasses.MISSING and val == f.default:
            continue
        key = ALIASES.get(f.name, f.name)
        if key not in OPTIONS:
            raise SceneFileError(f"scene field {f.name}={val!r} has no tubeflow solve flag")
        if isinstance(val, float) and math.isnan(val):  # pragma: no cover - Scene refuses NaN
            continue
        out[OPTIONS[key].scene_key] = tuple(val) if isinstance(val, tuple) else val
    return out
