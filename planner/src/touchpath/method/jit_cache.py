"""One freshness stamp for numba's cache of all the compiled objective's modules.

numba's cache (``cache=True``) stamps a function's cached machine code with a hash of the
file that defines it, and a cached function carries the compiled code of every function it
calls. With the objective split over several files (:data:`MODULES`), a change to one of
them, say :mod:`touchpath.method.fastmath`, would leave the cached code of its callers in the
other files running the old maths. :func:`install` therefore makes numba stamp every function
of these files with one hash of all of them: a change to any invalidates the cache of all,
as when they were one file. numba's own locators still decide where the cache lives
(``NUMBA_CACHE_DIR``, ``__pycache__`` or the user-wide directory); functions of other files
are untouched, and so is a user's ``NUMBA_CACHE_LOCATOR_CLASSES``.
"""

from __future__ import annotations

import functools
import hashlib
import os
import sys
from typing import Any

from numba.core import caching

__all__ = ["MODULES", "install", "stamp"]

#: The files (in this package) whose compiled functions, and the constants they freeze in,
#: make up the compiled objective and its Nelder-Mead.
MODULES = (
    "fastmath.py",
    "jit_layout.py",
    "pairs_jit.py",
    "bounds_jit.py",
    "skip_jit.py",
    "objective_jit.py",
    "nelder_mead_jit.py",
)
_HERE = os.path.dirname(os.path.realpath(__file__))
_PATHS = tuple(os.path.join(_HERE, name) for name in MODULES)
_impl: Any = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)


@functools.cache
def _hash(key: tuple[tuple[str, float, int], ...]) -> bytes:
    h = hashlib.sha256()
    for path, _, _ in key:
        with open(path, "rb") as f:
            h.update(f.read())
    return h.digest()


def stamp() -> bytes:
    """The sha256 of the files of :data:`MODULES` (re-read when one changes on disk)."""
    key = []
    for path in _PATHS:
        st = os.stat(path)
        key.append((path, st.st_mtime, st.st_size))
    return _hash(tuple(key))


def _shared(base: Any) -> Any:
    """A locator like ``base`` that stamps the files of MODULES with :func:`stamp`."""

    def from_function(cls: Any, py_func: Any, py_file: str) -> Any:
        if os.path.realpath(py_file) not in _PATHS:
            return None
        return super(cls, cls).from_function(py_func, py_file)

    def get_source_stamp(self: Any) -> Any:
        if getattr(sys, "frozen", False):
            return base.get_source_stamp(self)
        return ("touchpath.method", stamp())

    return type(
        "Shared" + base.__name__,
        (base,),
        {
            "from_function": classmethod(from_function),
            "get_source_stamp": get_source_stamp,
            "_touchpath_shared": True,
        },
    )


def install() -> None:
    """Put the shared-stamp locators first in numba's list (once; before any function of
    MODULES is decorated)."""
    classes = _impl._locator_classes
    if any(getattr(c, "_touchpath_shared", False) for c in classes):
        return
    mixin = caching._SourceFileBackedLocatorMixin
    shared = [_shared(c) for c in classes if issubclass(c, mixin)]
    classes[:0] = shared
