"""Scenes as ``tubeflow solve`` command lines, and back.

The ``solve`` flags are built from the option table (:data:`compare.options.OPTIONS`) by
:func:`add_solve_arguments`; :func:`scene_to_argv` writes a scene (mapping or
:class:`harmonic.scene.Scene`) as flags, :func:`argv_to_scene` reads flags back, and
:func:`expand_scene_argv` is how ``tubeflow solve SCENE.toml [flags]`` works: the file
becomes flags, and flags given on the command line override the file's values (a flag of an
exclusive pair, such as ``--velocity``, also removes the file's ``force``).
"""

from __future__ import annotations

import argparse
import re
import shlex
from collections.abc import Mapping, Sequence
from typing import Any

from .options import (
    OPTIONS,
    SceneFileError,
    help_text,
    normalize_scene,
    parse_outputs,
    parse_sample,
    partners,
    scene_mapping,
)

_NEG_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-inf$|^-nan$")


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit status 2) and negative numbers in exponent form
    (``--force -1e2``) accepted as values."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEG_NUMBER

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _arg_type(parse):
    def convert(text: str):
        try:
            return parse(text)
        except ValueError as e:
            raise argparse.ArgumentTypeError(str(e)) from None
    convert.__name__ = parse.__name__
    return convert


_TYPES = {"float": float, "int": int, "str": str, "samples": _arg_type(parse_sample),
          "outputs": _arg_type(parse_outputs)}


def add_solve_arguments(p: argparse.ArgumentParser) -> None:
    """The ``solve`` flags, from the option table, in its order and groups."""
    p.add_argument("scene", nargs="?", default=None, metavar="SCENE.toml",
                   help="TOML scene file whose keys are this command's flags (e.g. alpha = 0.6, "
                        "outputs = [\"V\"]); flags given as well override it")
    groups: dict[str | None, Any] = {None: p}
    exclusive: dict[str, Any] = {}
    for opt in OPTIONS.values():
        if opt.group not in groups:
            groups[opt.group] = p.add_argument_group(opt.group)
        target = groups[opt.group]
        if opt.exclusive is not None:
            if opt.exclusive not in exclusive:
                exclusive[opt.exclusive] = target.add_mutually_exclusive_group()
            target = exclusive[opt.exclusive]
        kw: dict[str, Any] = {"dest": opt.key, "help": help_text(opt).replace("%", "%%")}
        if opt.kind == "flag":
            kw.update(action="store_true", default=False)
        elif opt.kind == "samples":
            kw.update(type=_TYPES["samples"], action="extend", nargs="+", default=[])
        else:
            kw.update(type=_TYPES[opt.kind], default=opt.default)
            if opt.allowed() is not None:
                kw["choices"] = list(opt.allowed())
        if opt.metavar is not None:
            kw["metavar"] = opt.metavar
        target.add_argument(opt.flag, **kw)


def solve_parser() -> argparse.ArgumentParser:
    """A parser of the ``solve`` flags alone (without the command name)."""
    p = Parser(prog="tubeflow solve")
    add_solve_arguments(p)
    return p


# --------------------------------------------------------------------------- scene -> argv
def _fmt(value: Any) -> str:
    return repr(value) if isinstance(value, float) else str(value)


def _sample_tokens(samples: Sequence[tuple[float, float]]) -> list[str]:
    toks = [repr(float(t)) if p == 0.0 else f"{float(t)!r}:{float(p)!r}" for t, p in samples]
    if all(not t.startswith("-") or _NEG_NUMBER.match(t) for t in toks):
        return ["--sample", *toks]
    return [f"--sample={t}" for t in toks]


def scene_to_argv(scene) -> list[str]:
    """The ``tubeflow solve`` flags equivalent to ``scene`` (a scene mapping or a
    :class:`harmonic.scene.Scene`), in the option table's order; ``--outputs`` is written when
    the scene names its outputs."""
    if not isinstance(scene, Mapping):
        scene = scene_mapping(scene)
    scene = normalize_scene(scene, "scene")
    argv: list[str] = []
    for opt in OPTIONS.values():
        if opt.scene_key not in scene:
            continue
        value = scene[opt.scene_key]
        if opt.kind == "flag":
            if bool(value) != bool(opt.default):
                argv.append(opt.flag)
        elif opt.kind == "samples":
            if value:
                argv.extend(_sample_tokens(value))
        elif opt.kind == "outputs":
            text = ",".join(value)
            argv.extend([opt.flag, text] if text else [f"{opt.flag}="])
        else:
            tok = _fmt(value)
            argv.extend([f"{opt.flag}={tok}"] if tok.startswith("-") and not _NEG_NUMBER.match(tok)
                        else [opt.flag, tok])
    return argv


def point_command(scene: Mapping[str, Any]) -> str:
    """The ``tubeflow solve`` flags of a scene as one shell-quoted string (a sweep point's identity)."""
    return shlex.join(scene_to_argv(scene))


# --------------------------------------------------------------------------- argv -> scene
def from_namespace(ns: argparse.Namespace) -> dict[str, Any]:
    """The scene mapping of parsed ``solve`` flags: every value that differs from the option's
    default (so ``scene_to_argv(from_namespace(ns))`` parses back to ``ns``)."""
    out: dict[str, Any] = {}
    for opt in OPTIONS.values():
        if not hasattr(ns, opt.key):
            continue
        value = getattr(ns, opt.key)
        if opt.kind == "samples":
            value = tuple((float(t), float(p)) for t, p in (value or ()))
            if value:
                out[opt.scene_key] = value
            continue
        if isinstance(value, list):
            value = tuple(value)
        if value is None or value == opt.default:
            continue
        out[opt.scene_key] = value
    return out


def argv_to_scene(argv: Sequence[str]) -> dict[str, Any]:
    """Parse ``solve`` flags (without the command name) into a scene mapping."""
    return from_namespace(solve_parser().parse_args(list(argv)))


def _given(argv: Sequence[str]) -> dict[str, Any]:
    """The options actually given on a ``solve`` command line (no defaults, none required)."""
    sp = solve_parser()
    for a in sp._actions:
        a.default = argparse.SUPPRESS
        a.required = False
    return vars(sp.parse_args(list(argv)))


def expand_scene_argv(parser: argparse.ArgumentParser, argv: Sequence[str]) -> list[str]:
    """``solve SCENE.toml [flags]`` -> ``solve <the file's flags> [flags]``; other command
    lines are returned unchanged.  Flags given on the command line override the file (the
    file's value of that key, and of its exclusive partners, is dropped).  A bad scene file
    prints one error line and exits with status 2."""
    from .scenefile import load_scene

    argv = [str(a) for a in argv]
    if not argv or argv[0] != "solve" or any(t in ("-h", "--help") for t in argv[1:]):
        return argv
    given = _given(argv[1:])
    path = given.pop("scene", None)
    if path is None:
        return argv
    try:
        scene = load_scene(path)
        drop = set(given)
        for key in given:
            drop |= partners(key)
        kept = {k: v for k, v in scene.items() if _key(k) not in drop}
        flags = scene_to_argv(kept)
    except (SceneFileError, ValueError, OSError) as e:
        parser.exit(2, f"tubeflow: error: {str(e).splitlines()[0]}\n")
    rest = list(argv[1:])
    rest.remove(path)
    return ["solve", *flags, *rest]


def _key(scene_key: str) -> str:
    from .options import ALIASES

    return ALIASES.get(scene_key, scene_key)
