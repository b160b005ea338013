"""Sweep grids: ``KEY=lin:START:STOP:NUM | log:START:STOP:NUM | list:A,B,... | VALUE`` and their
Cartesian product, computed point by point on demand (no grid is held in memory).

Any numeric or choice option of a scene (:data:`compare.options.OPTIONS`) can be swept; the
last grid varies fastest.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from harmonic.exceptions import ParameterError

from ..options import OPTIONS, SceneFileError, canonical_key, normalize_value

GRID_FORMS = "lin:START:STOP:NUM, log:START:STOP:NUM, list:A,B,... (or A,B,...) or one value"


class SweepError(ParameterError):
    """Bad sweep input (grid, output file, scheduler): one line, exit status 2."""


# =========================================================================== one grid
class GridValues(Sequence):
    """The values of a ``lin``/``log`` grid, computed on demand (a grid of 10^8 points costs
    nothing until its points are run): ``np.linspace``'s ``START + i STEP`` (STOP exactly at the
    end), or the geometric ``START (STOP/START)^(i/(NUM-1))`` with both ends exact."""

    def __init__(self, kind: str, start: float, stop: float, num: int, normalize):
        self.kind, self.start, self.stop, self.num, self._normalize = kind, start, stop, num, normalize

    def __len__(self) -> int:
        return self.num

    def _raw(self, i: int) -> float:
        if i == self.num - 1:
            return self.stop
        if i == 0:
            return self.start
        t = i / (self.num - 1)
        if self.kind == "lin":
            return i * ((self.stop - self.start) / (self.num - 1)) + self.start
        return 10.0 ** (math.log10(self.start) + t * (math.log10(self.stop) - math.log10(self.start)))

    def __getitem__(self, i):
        if isinstance(i, slice):
            return tuple(self[j] for j in range(*i.indices(self.num)))
        if i < 0:
            i += self.num
        if not 0 <= i < self.num:
            raise IndexError(i)
        return self._normalize(self._raw(i))

    def __eq__(self, other) -> bool:
        if isinstance(other, GridValues | tuple | list):
            return len(self) == len(other) and all(a == b for a, b in zip(self, other))
        return NotImplemented

    def __repr__(self) -> str:
        return f"{self.kind}:{self.start!r}:{self.stop!r}:{self.num}"


@dataclass(frozen=True)
class Grid:
    """One swept scene key and its values (a tuple, or :class:`GridValues` for lin/log ranges)."""

    key: str
    values: Sequence


def _float(text: str, what: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise SweepError(f"{what}: {text!r} is not a number") from None


def parse_grid(text: str) -> Grid:
    """``KEY=lin:START:STOP:NUM | log:START:STOP:NUM | list:A,B,... | A,B,... | VALUE``."""
    if "=" not in text:
        raise SweepError(f"grid {text!r}: write KEY=SPEC with SPEC one of {GRID_FORMS}")
    name, spec = (s.strip() for s in text.split("=", 1))
    try:
        opt = OPTIONS[canonical_key(name, where=f"grid {text!r}")]
    except SceneFileError as e:
        raise SweepError(str(e)) from None
    choice = opt.allowed() is not None
    numeric = opt.kind in ("float", "int") and not choice
    if not (numeric or choice):
        raise SweepError(f"grid {text!r}: {opt.scene_key} cannot be swept (only numbers and choices can)")
    key = opt.scene_key
    where = f"grid {text!r}"
    if not spec:
        raise SweepError(f"{where}: empty grid (write one of {GRID_FORMS})")
    head, _, rest = spec.partition(":")
    kind = head.strip().lower()
    if kind in ("lin", "log") and rest:
        if not numeric:
            raise SweepError(f"{where}: {key} takes a list of values, not a {kind} range")
        parts = rest.split(":")
        if len(parts) != 3:
            raise SweepError(f"{where}: write {kind}:START:STOP:NUM")
        a, b = _float(parts[0], where), _float(parts[1], where)
        try:
            num = int(parts[2])
        except ValueError:
            raise SweepError(f"{where}: NUM must be a whole number, got {parts[2]!r}") from None
        if num < 1:
            raise SweepError(f"{where}: empty grid (NUM = {num}); NUM must be >= 1")
        if not (math.isfinite(a) and math.isfinite(b)):
            raise SweepError(f"{where}: START and STOP must be finite")
        if num == 1 and a != b:
            raise SweepError(f"{where}: one point (NUM = 1) needs START = STOP")
        if kind == "log" and (a <= 0 or b <= 0):
            raise SweepError(f"{where}: log grids need START, STOP > 0")
        try:
            for v in (a, b):
                normalize_value(opt.key, v, where)
        except SceneFileError as e:
            raise SweepError(str(e)) from None
        values = GridValues(kind, a, b, num, lambda v: normalize_value(opt.key, v, where))
        if num > 1 and (values[0] == values[1] or values[num - 2] == values[num - 1]):
            raise SweepError(f"{where}: repeated values")
        return Grid(key, values)
    else:
        body = rest if kind == "list" else spec
        items = [s.strip() for s in body.split(",")]
        if not any(items):
            raise SweepError(f"{where}: empty grid (write one of {GRID_FORMS})")
        if any(not s for s in items):
            raise SweepError(f"{where}: empty value in the list")
        raw = [_float(s, where) if numeric else s for s in items]
    try:
        values = tuple(normalize_value(opt.key, v, where) for v in raw)
    except SceneFileError as e:
        raise SweepError(str(e)) from None
    if len(set(values)) != len(values):
        raise SweepError(f"{where}: repeated values")
    return Grid(key, values)


class GridPoints(Sequence):
    """The Cartesian product of grids (the last varies fastest) as override mappings, point ``i``
    computed on demand (mixed radix), so that no sweep holds its whole grid in memory."""

    def __init__(self, grids: Sequence[Grid]):
        self.grids = tuple(grids)
        self.shape = tuple(len(g.values) for g in self.grids)
        self.size = math.prod(self.shape)

    def __len__(self) -> int:
        return self.size

    def __getitem__(self, i: int) -> dict[str, Any]:
        if i < 0:
            i += self.size
        if not 0 <= i < self.size:
            raise IndexError(i)
        out = {}
        for g, n in zip(reversed(self.grids), reversed(self.shape)):
            i, j = divmod(i, n)
            out[g.key] = g.values[j]
        return dict(reversed(list(out.items())))

    def __eq__(self, other) -> bool:
        if isinstance(other, GridPoints | list | tuple):
            return len(self) == len(other) and all(a == b for a, b in zip(self, other))
        return NotImplemented


def grid_points(grids: Sequence[Grid]) -> GridPoints:
    """Cartesian product of the grids (the last varies fastest) as override mappings (lazy)."""
    keys = [g.key for g in grids]
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        raise SweepError(f"grid {dup!r} given twice")
    return GridPoints(grids)
