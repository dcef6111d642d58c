"""One cache stamp for the compiled objective's files (touchpath.method.jit_cache): numba's
cached code of any of them is stale once any of them changes, as when they were one file."""

from __future__ import annotations

import importlib

from numba.core.registry import CPUDispatcher

from touchpath.method import jit_cache


def test_every_cached_function_of_the_objective_has_the_shared_stamp() -> None:
    stamp = ("touchpath.method", jit_cache.stamp())
    seen = 0
    for name in jit_cache.MODULES:
        module = importlib.import_module("touchpath.method." + name.removesuffix(".py"))
        for value in vars(module).values():
            if not isinstance(value, CPUDispatcher) or value.__module__ != module.__name__:
                continue
            cache = value._cache
            assert getattr(cache._impl.locator, "_touchpath_shared", False), value
            assert cache._cache_file._source_stamp == stamp, value
            seen += 1
    assert seen >= 30


def test_install_is_idempotent() -> None:
    from numba.core import caching

    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    before = list(impl._locator_classes)
    jit_cache.install()
    assert list(impl._locator_classes) == before
