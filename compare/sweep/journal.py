"""The journal of a sweep: every finished batch appended (one JSON line per point, flushed)
to ``OUTPUT.partial.jsonl``, locked against a second sweep writing the same output; a re-run
reads it back and skips the points already done."""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .grid import SweepError


def journal_path(path: str | Path) -> Path:
    p = Path(path)
    return p.with_name(p.name + ".partial.jsonl")


def read_journal(path: Path) -> list[dict[str, Any]]:
    """Complete lines of a journal (a line cut by a kill is ignored)."""
    if not path.exists():
        return []
    rows = []
    with path.open("rb") as f:
        data = f.read()
    for line in data.split(b"\n"):
        if not line.strip():
            continue
        try:
            rows.append(json.loads(line))
        except ValueError:
            continue        # the partial last line of a killed sweep
    return rows


class Journal:
    """Append-only JSON Lines journal, one flushed write per batch, locked against a second
    sweep writing the same output."""

    def __init__(self, path: Path):
        self.path = path
        self.f = path.open("a+b")
        try:
            import fcntl

            # a POSIX record lock belongs to this process only: forked workers do not inherit it,
            # so it goes when this process dies, even if a worker outlived it (do not open and
            # close the journal elsewhere in this process while it is held: that drops the lock)
            fcntl.lockf(self.f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except ImportError:  # pragma: no cover - not POSIX
            pass
        except OSError:
            self.f.close()
            raise SweepError(f"{path}: another sweep is writing this output") from None
        # a kill may have cut the last line: start on a fresh line
        size = os.fstat(self.f.fileno()).st_size
        if size > 0 and os.pread(self.f.fileno(), 1, size - 1) != b"\n":
            self.f.write(b"\n")
            self.f.flush()

    def append(self, rows: Sequence[Mapping[str, Any]]) -> None:
        if rows:
            self.f.write(b"".join(json.dumps(r).encode() + b"\n" for r in rows))
            self.f.flush()

    def close(self, remove: bool = False) -> None:
        """Close; remove the journal when asked, or when it holds no point (a sweep that failed or
        was stopped before its first point leaves nothing behind)."""
        if not self.f.closed:
            self.f.close()
        if self.path.exists() and (remove or self.path.stat().st_size == 0):
            self.path.unlink()
