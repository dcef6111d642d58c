"""The vector width numba compiles the objective for: 512-bit where the CPU has AVX-512,
256-bit on request, and the same cost either way."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from llvmlite import binding as llvm

from touchpath.bench.optimizer import load_cases
from touchpath.method import jit_target
from touchpath.method.contact import contacts_from_json
from touchpath.method.cost_jit import build_jit_cost
from touchpath.method.params import preset

_PROBE = """
import json, sys
import numpy as np
from touchpath.method import jit_target
jit_target.configure()
from touchpath.bench.optimizer import load_cases
from touchpath.method.contact import contacts_from_json
from touchpath.method.cost_jit import build_jit_cost
from touchpath.method.params import preset
out = {"wide": jit_target.wide_vectors(), "costs": []}
for case in load_cases():
    params = preset(case["preset"], **case.get("overrides", {}))
    jit = build_jit_cost(np.array(case["X_init"]), contacts_from_json(case["contacts"]), params)
    out["costs"].append(jit(jit.pack(np.array(case["X"]))))
print(json.dumps(out))
"""


def _costs_here() -> list[float]:
    costs = []
    for case in load_cases():
        params = preset(case["preset"], **case.get("overrides", {}))
        jit = build_jit_cost(np.array(case["X_init"]), contacts_from_json(case["contacts"]), params)
        costs.append(jit(jit.pack(np.array(case["X"]))))
    return costs


def test_wide_vectors_are_on_exactly_where_the_cpu_has_avx512() -> None:
    """In this process (no NUMBA_CPU_FEATURES, no opt-out) 512-bit vectors are asked for
    if and only if the host CPU reports AVX-512F."""
    if os.environ.get("NUMBA_CPU_FEATURES") or os.environ.get("TOUCHPATH_JIT_VECTOR_BITS"):
        pytest.skip("the environment chose the CPU features")
    has_avx512 = bool(llvm.get_host_cpu_features().get("avx512f", False))
    assert jit_target.wide_vectors() is has_avx512


@pytest.mark.timeout(240)
def test_256_bit_build_computes_the_same_cost(tmp_path: Path) -> None:
    """A process with TOUCHPATH_JIT_VECTOR_BITS=256 (its own numba cache, so it compiles)
    runs without wide vectors and gives every stored problem's cost as this one does."""
    env = dict(os.environ, TOUCHPATH_JIT_VECTOR_BITS="256", NUMBA_CACHE_DIR=str(tmp_path))
    env.pop("NUMBA_CPU_FEATURES", None)
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, timeout=220
    )
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    assert got["wide"] is False
    np.testing.assert_allclose(got["costs"], _costs_here(), rtol=1e-14, atol=0)
