"""The kernels' cache guard (bie.warmup): numba validates a cached kernel against its own
source file only, so a change in a callee's module must purge every kernel module's cache.
Checked on a stand-in cache folder and stand-in kernel modules (the real cache is untouched)."""

from __future__ import annotations

import sys
from types import SimpleNamespace

import pytest

from bie import warmup

MODULES = ("kpkg", "kpkg.kcallee", "kpkg.kcaller")


@pytest.fixture
def kernels(tmp_path, monkeypatch):
    """Two stand-in kernel modules on sys.path and a cache folder holding their entries."""
    root = tmp_path / "src"
    src = root / "kpkg"
    src.mkdir(parents=True)
    (src / "__init__.py").write_text("")
    (src / "kcallee.py").write_text("def f(x):\n    return x + 1\n")
    (src / "kcaller.py").write_text("from .kcallee import f\ndef g(x):\n    return f(x)\n")
    monkeypatch.syspath_prepend(str(root))
    for name in MODULES:
        sys.modules.pop(name, None)
    cache = tmp_path / "cache"
    cache.mkdir()
    fake = SimpleNamespace(_cache=SimpleNamespace(_cache_path=str(cache)))
    monkeypatch.setattr(warmup, "KERNEL_MODULES", MODULES[1:])
    monkeypatch.setattr(warmup, "_dispatchers", lambda: iter([fake]))
    yield src, cache
    for name in MODULES:
        sys.modules.pop(name, None)


def _fill(cache):
    names = ["kcallee.f-1.py311.nbi", "kcallee.f-1.py311.1.nbc", "kcaller.g-2.py311.nbi", "other.h-1.py311.nbi"]
    for n in names:
        (cache / n).write_text("x")
    return names


def test_a_changed_callee_source_purges_the_callers_cache(kernels):
    src, cache = kernels
    _fill(cache)
    (cache / warmup.MARKER).write_text(warmup._sources_digest() + "\n")
    assert warmup.purge_stale() is False                      # same sources: the cache is kept
    assert len(list(cache.glob("*.nb[ic]"))) == 4
    before = warmup._sources_digest()
    (src / "kcallee.py").write_text("def f(x):\n    return x + 2\n")   # the callee changes
    assert warmup._sources_digest() != before
    assert warmup.purge_stale() is True
    left = sorted(p.name for p in cache.glob("*.nb[ic]"))
    assert left == ["other.h-1.py311.nbi"]                    # both kernel modules purged, not others


def test_a_cache_without_marker_is_purged_once(kernels):
    _, cache = kernels
    _fill(cache)
    assert warmup.purge_stale() is True                       # unknown provenance
    assert sorted(p.name for p in cache.glob("*.nb[ic]")) == ["other.h-1.py311.nbi"]
