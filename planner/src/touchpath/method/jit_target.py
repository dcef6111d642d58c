"""The machine code numba generates for the compiled objective: vector width.

On CPUs with AVX-512, LLVM's tuning for recent Intel server cores still prefers 256-bit
vectors ("prefer-256-bit"). The pair loops of :mod:`touchpath.method.cost_jit` are long,
branch-free arithmetic over the evaluation poses, and on the 2-core CI machine (an Intel
Xeon with AVX-512) 512-bit vectors make them about 1.5 times faster (see docs/method.md,
section 8). :func:`configure` therefore asks numba for the host's own CPU features with
that one tuning preference removed, before anything is compiled.

It changes nothing where the CPU has no AVX-512, where ``NUMBA_CPU_FEATURES`` is already
set (the user's choice wins) or where ``TOUCHPATH_JIT_VECTOR_BITS=256``. numba's cache
keys compiled code by the CPU features, so code cached under other settings is not reused.
"""

from __future__ import annotations

import os
from typing import Any

import numba
from llvmlite import binding as llvm

__all__ = ["configure", "wide_vectors"]

_ENV = "TOUCHPATH_JIT_VECTOR_BITS"
_config: Any = numba.config  # its attributes are made at run time, out of mypy's sight


def configure() -> bool:
    """Let numba emit 512-bit vector code on this CPU if it has AVX-512 (module docstring).

    Returns whether wide vectors are now in force. Must run before numba compiles or loads
    any function of this process; later calls change nothing.
    """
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
