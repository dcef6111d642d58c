"""``touchpath bench optimizer``: seconds per optimisation, fast kernel against a reference.

Replays the stored contact histories in ``bench/src/touchpath/bench/bench_data/`` (recorded on the
kinematic test executor; N = 3..8 control points, 1..20 contacts). For each it times one
correction's optimisation (Nelder-Mead with the paper's budget and tolerances, per-kind simplex),
median over ``--repeats`` runs, with

* the default optimiser: :class:`touchpath.method.optimizer_jit.JitNelderMead` on the compiled
  objective of :mod:`touchpath.method.cost_jit` (``seconds``, ``cpu_seconds``, ``nfev``, ``cost``;
  also as ``jit_*``);
* SciPy's Nelder-Mead and :class:`touchpath.method.optimizer.LeanNelderMead` on the NumPy kernel of
  :mod:`touchpath.method.cost_kernel` (``scipy_*``, ``lean_*``);
* SciPy's Nelder-Mead on the direct transcription :func:`touchpath.method.cost.reference_cost` (a
new
  SciPy CubicSpline per evaluation, a Python loop over contacts, SciPy Rotation objects;
  ``reference_*``).

The benchmark calls :func:`touchpath.method.jit_target.configure` before it imports the compiled
modules. numba compiles the compiled functions on their first call, or loads them from its cache
(``__pycache__``) when an earlier process compiled them. Before any timing, one warm-up
optimisation per case is run and not timed, so the timings exclude compilation; the first
warm-up's wall seconds are reported as ``jit_first_call_seconds`` (compilation or cache
load, plus one optimisation) with ``jit_compiled`` (False when it came from the cache), and
whether the compiled code was built for 512-bit vectors as ``wide_vectors`` (where the CPU
has AVX-512, see :mod:`touchpath.method.jit_target`).

Prints a table, or with ``--json`` the document
``{"cases": [{"name", "n_ctrl", "n_contacts", "nfev", "cost", "seconds", "cpu_seconds",
"reference_seconds", "speedup", ...}], "median_seconds", "median_speedup", ...}``.
"""

from __future__ import annotations

import os

# Measure single-thread cost: on two shared cores OpenBLAS worker threads (the reference's
# spline solves use them) only add contention. Effective when this module is imported before
# NumPy, as `touchpath bench optimizer` does.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import json
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from touchpath.method import jit_target
from touchpath.method.contact import contacts_from_json
from touchpath.method.cost import reference_cost
from touchpath.method.cost_kernel import build_cost
from touchpath.method.optimizer import (
    LeanNelderMead,
    Optimizer,
    ScipyNelderMead,
    initial_simplex,
)
from touchpath.method.params import preset

Array = NDArray[np.float64]

__all__ = ["BENCH_DATA", "add_arguments", "bench_case", "load_cases", "run"]

BENCH_DATA = Path(__file__).resolve().parent / "bench_data"

#: Targets of the planner-core issue, on the 2-core CI machine.
TARGET_MEDIAN_SECONDS = 0.02
TARGET_SPEEDUP = 10.0


def load_cases(directory: Path = BENCH_DATA) -> list[dict[str, Any]]:
    """The stored problems, sorted by name."""
    return [json.loads(p.read_text()) for p in sorted(directory.glob("*.json"))]


def _optimise(
    cost: Any, z0: Array, params: Any, optimizer: Optimizer
) -> tuple[float, int, float, float]:
    """(wall seconds, nfev, final cost, CPU seconds of this process) of one optimisation."""
    d = z0.size // 6
    c0, t0 = time.process_time(), time.perf_counter()
    res = optimizer.minimize(
        cost,
        initial_simplex(z0, params),
        maxfev=params.maxfev_per_dof * d,
        fatol=params.fatol,
        xatol=params.xatol,
    )
    return time.perf_counter() - t0, res.nfev, res.fun, time.process_time() - c0


def bench_case(
    case: dict[str, Any], repeats: int = 5, reference_repeats: int = 5
) -> dict[str, Any]:
    """Time one stored optimisation; see the module docstring for the fields."""
    jit_target.configure()  # numba's CPU features, before the compiled modules are imported
    from touchpath.method.cost_jit import build_jit_cost
    from touchpath.method.optimizer_jit import JitNelderMead

    params = preset(case["preset"], **case.get("overrides", {}))
    X_init = np.array(case["X_init"], dtype=float)
    X = np.array(case["X"], dtype=float)
    contacts = contacts_from_json(case["contacts"])
    cost = build_cost(X_init, contacts, params)
    jit = build_jit_cost(X_init, contacts, params)
    z0 = cost.pack(X)

    _optimise(jit, z0, params, JitNelderMead())  # warm-up: compile or load, untimed
    fast = [_optimise(jit, z0, params, JitNelderMead()) for _ in range(repeats)]
    runs = [_optimise(cost, z0, params, ScipyNelderMead()) for _ in range(repeats)]
    lean = [_optimise(cost, z0, params, LeanNelderMead()) for _ in range(repeats)]

    def reference(z: Array) -> float:
        return reference_cost(cost.unpack(z), X_init, contacts, params)

    ref = [_optimise(reference, z0, params, ScipyNelderMead()) for _ in range(reference_repeats)]

    def med(rows: list[tuple[float, int, float, float]], i: int) -> float:
        return statistics.median(r[i] for r in rows)

    seconds, cpu = med(fast, 0), med(fast, 3)
    ref_seconds, ref_cpu = med(ref, 0), med(ref, 3)
    return {
        "name": case["name"],
        "n_ctrl": int(X.shape[0]),
        "n_contacts": len(contacts),
        # the default optimiser: compiled Nelder-Mead on the compiled objective
        "nfev": fast[0][1],
        "cost": fast[0][2],
        "seconds": seconds,
        "cpu_seconds": cpu,
        "reference_seconds": ref_seconds,
        "speedup": ref_seconds / seconds,
        # CPU time of this process: on a shared machine the wall time also counts waiting.
        "cpu_speedup": ref_cpu / cpu,
        "us_per_evaluation": 1e6 * seconds / fast[0][1],
        "jit_seconds": seconds,
        "jit_cpu_seconds": cpu,
        "jit_nfev": fast[0][1],
        "scipy_seconds": med(runs, 0),
        "scipy_cpu_seconds": med(runs, 3),
        "scipy_nfev": runs[0][1],
        "scipy_cost": runs[0][2],
        "lean_seconds": med(lean, 0),
        "lean_cpu_seconds": med(lean, 3),
        "lean_nfev": lean[0][1],
        "reference_nfev": ref[0][1],
        "reference_cost": ref[0][2],
        "reference_cpu_seconds": ref_cpu,
    }


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """CLI options of ``touchpath bench optimizer``."""
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per case (median)")
    parser.add_argument(
        "--reference-repeats",
        type=int,
        default=5,
        help="timed reference runs per case (median; 1 for a quick look)",
    )
    parser.add_argument("--case", action="append", help="only these case names (repeatable)")
    parser.add_argument(
        "--data", type=Path, default=BENCH_DATA, help="directory of case files (*.json)"
    )


def run(args: argparse.Namespace) -> int:
    """Run the benchmark; exit code 0 (the targets are reported, not enforced)."""
    jit_target.configure()  # numba's CPU features, before the compiled modules are imported
    from touchpath.method.cost_jit import build_jit_cost
    from touchpath.method.optimizer_jit import JitNelderMead, jit_compile_stats

    cases = load_cases(args.data)
    if args.case:
        cases = [c for c in cases if c["name"] in set(args.case)]
    first_call = float("nan")
    stats_before = jit_compile_stats()
    if cases:  # the first compiled call: numba compiles or loads its cache (timed alone)
        params = preset(cases[0]["preset"], **cases[0].get("overrides", {}))
        jit = build_jit_cost(np.array(cases[0]["X_init"], dtype=float), [], params)
        t0 = time.perf_counter()
        _optimise(jit, jit.pack(np.array(cases[0]["X_init"], dtype=float)), params, JitNelderMead())
        first_call = time.perf_counter() - t0
    stats_after = jit_compile_stats()
    rows = [bench_case(c, max(1, args.repeats), max(1, args.reference_repeats)) for c in cases]

    def median(key: str) -> float:
        return statistics.median(r[key] for r in rows) if rows else float("nan")

    median_seconds = median("seconds")
    doc = {
        "cases": rows,
        "median_seconds": median_seconds,
        "median_cpu_seconds": median("cpu_seconds"),
        "median_speedup": median("speedup"),
        "median_cpu_speedup": median("cpu_speedup"),
        "median_scipy_seconds": median("scipy_seconds"),
        "median_scipy_cpu_seconds": median("scipy_cpu_seconds"),
        "median_lean_seconds": median("lean_seconds"),
        "median_lean_cpu_seconds": median("lean_cpu_seconds"),
        "jit_first_call_seconds": first_call,
        "jit_compiled": stats_after["compiled"] > stats_before["compiled"],
        "wide_vectors": jit_target.wide_vectors(),
        "target_median_seconds": TARGET_MEDIAN_SECONDS,
        "target_speedup": TARGET_SPEEDUP,
    }
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    head = f"{'case':<14}{'N':>3}{'C':>4}{'nfev':>7}{'cost':>10}{'s/opt':>9}{'cpu s':>9}"
    print(head + f"{'scipy s':>9}{'ref s':>9}{'speedup':>9}{'us/eval':>9}")
    for r in rows:
        print(
            f"{r['name']:<14}{r['n_ctrl']:>3}{r['n_contacts']:>4}{r['nfev']:>7}{r['cost']:>10.3f}"
            f"{r['seconds']:>9.4f}{r['cpu_seconds']:>9.4f}{r['scipy_seconds']:>9.4f}"
            f"{r['reference_seconds']:>9.3f}{r['speedup']:>9.1f}{r['us_per_evaluation']:>9.1f}"
        )
    origin = "compiled" if doc["jit_compiled"] else "loaded from the numba cache"
    width = "512-bit vectors" if doc["wide_vectors"] else "the CPU's default vector width"
    print(f"first compiled call {first_call:.2f} s ({origin}; not timed above), {width}")
    print(
        f"median CPU seconds per optimisation {doc['median_cpu_seconds']:.4f} "
        f"(SciPy Nelder-Mead on the NumPy kernel {doc['median_scipy_cpu_seconds']:.4f})"
    )
    print(
        f"median seconds per optimisation {median_seconds:.4f} "
        f"(target <= {TARGET_MEDIAN_SECONDS}), median speed-up {doc['median_speedup']:.1f} "
        f"(target >= {TARGET_SPEEDUP})"
    )
    return 0
