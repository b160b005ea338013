"""TOML scene files: a scene is a flat table of ``tubeflow solve`` options.

A scene file is a flat TOML table whose keys are the names of the ``tubeflow solve`` flags
(``alpha``, ``force``, ``velocity``, ``tol``, ``method``, ``alpha0``, ``darcy``, ``slip``,
``poisson``, ``eps``, ``traction``, ``critical_force``, ... -- hyphens or underscores) plus
``outputs = [...]`` (the flag ``--outputs``) and ``samples`` (the flag ``--sample``)::

    # scene.toml: a coated cell, velocity only
    alpha = 0.6
    alpha0 = 0.4
    darcy = 1e-3
    slip = inf          # TOML floats include inf
    outputs = ["V"]
    samples = [0.0, [1.5708, 0.5]]   # THETA or [THETA, PHI], radians

The valid keys and their types are the option table :data:`compare.options.OPTIONS` (the
command line is built from the same table, so every flag of ``solve`` is a scene key and
nothing here needs the command-line parser).  :func:`load_scene` validates a file (malformed
TOML, unknown keys -- with the nearest valid key suggested --, wrong value types),
:func:`parse_scene` its text, :func:`to_toml` writes a scene back.  Scenes as command lines:
:mod:`compare.argv`.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .options import SceneFileError, normalize_scene, scene_mapping

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["SceneFileError", "load_scene", "parse_scene", "to_toml"]


def parse_scene(text: str, where: str = "scene") -> dict[str, Any]:
    """Parse and validate the TOML text of a scene."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SceneFileError(f"{where}: malformed TOML: {e}") from None
    return normalize_scene(data, where)


def load_scene(path: str | Path) -> dict[str, Any]:
    """Read and validate a TOML scene file; returns ``{key: value}`` with canonical keys."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise SceneFileError(f"{path}: no such scene file") from None
    except IsADirectoryError:
        raise SceneFileError(f"{path}: is a directory, not a scene file") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise SceneFileError(f"{path}: malformed TOML: not UTF-8 text") from None
    return parse_scene(text, str(path))


# --------------------------------------------------------------------------- TOML text
def _toml_value(value: Any) -> str:
    import json

    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise SceneFileError(f"cannot write {value!r} to TOML")  # pragma: no cover


def to_toml(scene) -> str:
    """TOML text of a scene (mapping or :class:`~harmonic.scene.Scene`); :func:`parse_scene`
    reads it back to the same mapping."""
    if not isinstance(scene, Mapping):
        scene = scene_mapping(scene)
    scene = normalize_scene(scene, "scene")
    lines = []
    for key, value in scene.items():
        if key == "samples":
            value = [t if p == 0.0 else [t, p] for t, p in value]
        lines.append(f"{key} = {_toml_value(value)}")
    return "\n".join(lines) + "\n"
