"""The machine code numba generates for the compiled objective: vector width.

On CPUs with AVX-512, LLVM's tuning for recent Intel server cores still prefers 256-bit
vectors ("prefer-256-bit"). The pair loops of :mod:`touchpath.method.cost_jit` are long,
branch-free arithmetic over the evaluation poses, and on the 2-core CI machine (an Intel
Xeon with AVX-512) 512-bit vectors make them about 1.5 times faster (see docs/method.md,
section 8). :func:`configure` therefore asks numba for the host's own CPU features with
that one tuning preference removed, before anything is compiled.

numba fixes the CPU features when its first function is decorated, so :func:`configure` is
called explicitly before any compiled module is imported: by the planner's warm-up (service
start), the benchmarks, the tests' conftest, and by :func:`touchpath.method.correction.correct`
and :func:`touchpath.method.optimizer.make_optimizer` when they choose the compiled backend.
Importing a compiled module first is an error (:func:`require_configured`), not a silently
different build.

It changes nothing where the CPU has no AVX-512, where ``NUMBA_CPU_FEATURES`` is already
set (the user's choice wins) or where ``TOUCHPATH_JIT_VECTOR_BITS=256``. numba's cache
keys compiled code by the CPU features, so code cached under other settings is not reused.
"""

from __future__ import annotations

import os
from typing import Any

import numba
from llvmlite import binding as llvm

__all__ = ["configure", "require_configured", "wide_vectors"]

_ENV = "TOUCHPATH_JIT_VECTOR_BITS"
_config: Any = numba.config  # its attributes are made at run time, out of mypy's sight
_configured = False


def configure() -> bool:
    """Let numba emit 512-bit vector code on this CPU if it has AVX-512 (module docstring).

    Returns whether wide vectors are now in force. Must run before numba compiles or loads
    any function of this process; later calls change nothing.
    """
    global _configured
    _configured = True
    if _config.CPU_FEATURES is not None or os.environ.get("NUMBA_CPU_FEATURES"):
        return wide_vectors()
    if os.environ.get(_ENV, "512").strip() == "256":
        return False
    features = llvm.get_host_cpu_features()
    if not features.get("avx512f", False):
        return False
    _config.CPU_FEATURES = features.flatten() + ",-prefer-256-bit"
    return True


def wide_vectors() -> bool:
    """Whether numba's CPU features in force ask for 512-bit vectors."""
    feats = _config.CPU_FEATURES or os.environ.get("NUMBA_CPU_FEATURES") or ""
    return "-prefer-256-bit" in feats and "+avx512f" in feats


def require_configured() -> None:
    """Raise unless :func:`configure` has run in this process (each compiled module calls
    this before defining its functions: numba would otherwise fix other CPU features)."""
    if not _configured:
        raise RuntimeError(
            "numba is not configured: call touchpath.method.jit_target.configure() before "
            "importing the compiled objective (touchpath.method.cost_jit, optimizer_jit)"
        )
