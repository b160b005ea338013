"""Compile the boundary-integral kernels once, visibly, outside any timed result.

The kernels are numba functions cached on disk (``cache=True``).  The first process after
installation compiles them -- about 25-35 s on a 2-core machine -- and every later process
loads them from the cache.  numba checks a cached kernel against its own source file only,
while kernels inline kernels of other modules: after an update the cache is purged when the
digest of all kernel sources differs from the one recorded beside it.
:func:`ensure_compiled` runs before each solve's clock starts: when the cache is cold it
prints one progress line on stderr and compiles by solving a small scene, so compilation is
never counted as solve time.  Fill the cache right after
installing with::

    python -m bie.warmup
"""

from __future__ import annotations

import importlib
import sys
import time

KERNEL_MODULES = ("bie.elliptic", "bie.bessel", "bie.ring", "bie.tube", "bie.wallmatrix", "bie.quadrature",
                  "bie.geometry", "bie.operators")

_done = False


def _dispatchers():
    from numba.core.registry import CPUDispatcher

    for name in KERNEL_MODULES:
        mod = importlib.import_module(name)
        for obj in vars(mod).values():
            if isinstance(obj, CPUDispatcher) and obj.__module__ == name:
                yield obj


MARKER = "tubeflow-kernels.sha256"


def _sources_digest() -> str:
    """SHA-256 of the kernel modules' sources: numba validates each cached kernel against its
    own file only, but kernels inline the kernels of other modules, so a change in one file
    can leave another's cache stale (observed: wrong K after an update of bie.operators)."""
    import hashlib
    from pathlib import Path

    h = hashlib.sha256()
    for name in KERNEL_MODULES:
        h.update(Path(importlib.import_module(name).__file__).read_bytes())
    return h.hexdigest()


def purge_stale() -> bool:
    """Delete the kernels' numba cache when the sources changed since it was filled (the
    marker next to it records their digest); return whether it did."""
    from pathlib import Path

    d = next(iter(_dispatchers()))
    folder = Path(d._cache._cache_path)
    marker = folder / MARKER
    digest = _sources_digest()
    if marker.exists() and marker.read_text().split()[:1] == [digest]:
        return False   # (no marker: a cache of unknown provenance, purged once)
    stems = tuple(name.rsplit(".", 1)[1] + "." for name in KERNEL_MODULES)
    removed = False
    for f in folder.glob("*.nb[ic]"):
        if f.name.startswith(stems):
            f.unlink(missing_ok=True)
            removed = True
    return removed


def _marker_path():
    from pathlib import Path

    d = next(iter(_dispatchers()))
    return Path(d._cache._cache_path) / MARKER


def _write_marker() -> None:
    """Record the sources' digest and the kernels the warm-up left cached."""
    try:
        cached = [f"{d.__module__}.{d.__name__}" for d in _dispatchers() if _has_index(d)]
        _marker_path().write_text("\n".join([_sources_digest(), *cached]) + "\n")
    except (OSError, StopIteration, AttributeError):
        pass


def _has_index(d) -> bool:
    return bool(d._cache._cache_file._load_index())


def cache_is_cold() -> bool:
    """Whether the warm-up's kernels are not all in numba's on-disk cache: no marker (never
    warmed up here), sources changed since (digest), or a kernel it cached has lost its
    entry (a missing or stale index)."""
    try:
        lines = _marker_path().read_text().split()
        if not lines or lines[0] != _sources_digest():
            return True
        want = set(lines[1:])
        have = {f"{d.__module__}.{d.__name__}" for d in _dispatchers() if f"{d.__module__}.{d.__name__}" in want
                and _has_index(d)}
        return have != want
    except Exception:  # noqa: BLE001 - no marker, or numba internals moved: assume cold
        return True


def ensure_compiled(progress: bool = True) -> float:
    """Make sure the kernels are compiled in this process; return the seconds it took (0 when
    already done).  With a cold cache and ``progress``, say so on stderr first."""
    global _done
    if _done:
        return 0.0
    t0 = time.perf_counter()
    try:
        purge_stale()
    except (OSError, AttributeError, StopIteration):
        pass
    cold = cache_is_cold()
    if cold and progress:
        print("tubeflow: compiling the boundary-integral kernels (once, about 25-35 s; cached for later runs) ...",
              file=sys.stderr, flush=True)
    from harmonic.particle import Sphere

    from .solver import _solve_rigid

    _done = True   # before the warm-up solve, which calls back here
    _solve_rigid(Sphere(0.5), 0.0, None, 1e-3, "green", None, None, True)
    _solve_rigid(Sphere(0.5), 0.0, None, 1e-3, "wall", None, None, True)
    _write_marker()
    dt = time.perf_counter() - t0
    if cold and progress:
        print(f"tubeflow: compiled in {dt:.1f} s", file=sys.stderr, flush=True)
    return dt


def main() -> None:
    dt = ensure_compiled(progress=True)
    print(f"boundary-integral kernels ready ({dt:.1f} s)")


if __name__ == "__main__":
    main()
