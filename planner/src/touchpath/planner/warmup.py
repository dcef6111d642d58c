"""Compile or load the compiled optimiser before anyone waits for it (no cold start).

numba compiles :mod:`touchpath.method.cost_jit` on the first call of each function in a process, or
loads the machine code from its cache when an earlier process compiled it. Either costs far
more than a correction (measured on the 2-core development machine: about 7.5 s to compile,
0.4 s to load from the cache, against 0.01-0.02 s per correction), and without a warm-up the
first correction of the first run pays it. :func:`warm_up` runs one whole correction on a
tiny problem through the same path as a job (the jit Nelder-Mead behind the workspace guard,
the cost at the start point, the insertion test), so every compiled function is ready.

The planner service calls it before it declares its liveliness token and job queryable, so a
planner that is seen is a planner that corrects at full speed. The Docker image runs it at
build time (``python -m touchpath.planner.warmup``) with ``NUMBA_CACHE_DIR`` inside the image, so a
container loads the code from the cache instead of compiling it (the cache is keyed by CPU:
on a host whose CPU differs from the build host's, the service compiles at start-up, still
before it says it is ready).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict, dataclass

import numpy as np

from touchpath.method import jit_target
from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.optimizer import make_optimizer
from touchpath.method.params import preset
from touchpath.method.workspace import PLANNING_MARGIN_M, Workspace, WorkspaceGuard

__all__ = ["WarmUp", "warm_up"]


@dataclass(frozen=True)
class WarmUp:
    """What the warm-up did: wall seconds of the first and of a second (warm) correction,
    how many compiled signatures were compiled or loaded from the cache, and whether the code
    uses 512-bit vectors."""

    seconds: float
    warm_seconds: float
    compiled: int
    loaded: int
    wide_vectors: bool


def _tiny_problem() -> tuple[np.ndarray, list[Contact]]:
    """Three control points along x and one contact pushing back at the middle one."""
    X = np.array(
        [
            [0.40, 0.0, 0.30, 0.0, 0.0, 0.0],
            [0.45, 0.0, 0.30, 0.0, 0.0, 0.0],
            [0.50, 0.0, 0.30, 0.0, 0.0, 0.0],
        ]
    )
    contact = Contact(
        pose=np.array([0.45, 0.0, 0.30, 0.0, 0.0, 0.0]),
        wrench=np.array([0.0, 0.0, 3.0, 0.0, 0.0, 0.0]),
        joint_positions=np.zeros(6),
    )
    return X, [contact]


def warm_up(preset_name: str = "part_extraction") -> WarmUp:
    """Run one correction on a tiny problem (compiling or loading the compiled optimiser),
    then a second one to show it is warm; see the module docstring."""
    jit_target.configure()  # the vector width must be chosen before anything compiles
    from touchpath.method.optimizer_jit import jit_compile_stats  # a compiled module

    params = preset(preset_name)
    X, contacts = _tiny_problem()
    ws = Workspace((0.0, 0.0, 0.3), 1.0, 0.0, margin_m=PLANNING_MARGIN_M)
    guard = WorkspaceGuard(ws, inner=make_optimizer(params))
    t0 = time.perf_counter()
    correct(X, X, contacts, params, optimizer=guard)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    correct(X, X, contacts, params, optimizer=guard)
    warm = time.perf_counter() - t0
    stats = jit_compile_stats()
    return WarmUp(
        seconds=first,
        warm_seconds=warm,
        compiled=stats["compiled"],
        loaded=stats["loaded"],
        wide_vectors=jit_target.wide_vectors(),
    )


def main() -> int:
    """``python -m touchpath.planner.warmup``: warm numba's cache (the Docker build runs this)."""
    parser = argparse.ArgumentParser(prog="python -m touchpath.planner.warmup", description=__doc__)
    parser.add_argument("--preset", default="part_extraction", help="Table 1 preset")
    args = parser.parse_args()
    print(json.dumps(asdict(warm_up(args.preset))), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
