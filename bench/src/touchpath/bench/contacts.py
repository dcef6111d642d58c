"""`touchpath bench contacts`: how one correction's time grows with the contact history, 1 to
100 contacts.

Starts from the stored 5-control-point case of ``bench/src/touchpath/bench/bench_data/`` (six
contacts at a slot's entrance) and grows its contact history by seeded copies of its contacts, in
one of two ways (``--history``, both by default):

* ``clustered``: each copy's position jittered by N(0, 2 cm) per axis, its wrench and
  rotation unchanged, so that 100 contacts lie within a few centimetres of six spots. A
  history no run collects (the loop records one contact per attempt and moves the path
  away from it; the 20-contact history recorded on the same slot, ``slot_n8_c20``, covers
  1.2 m by 0.9 m of the wall), and the worst case for skipping pairs in the compiled
  objective: near any pose, all the contacts near it matter alike.
* ``spread``: each copy moved across the obstacle's surface, N(0, 25 cm) in both
  directions perpendicular to its force and N(0, 2 cm) along it, about as ``slot_n8_c20``
  is spread (standard deviations 31 and 25 cm across the wall, 3 cm along the force): a
  longer history of the same obstacle, most of it away from any one pose.

For each size it reports, median of ``--repeats`` runs:

* ``seconds``, ``cpu_seconds``, ``nfev``, ``us_per_evaluation`` (= seconds / nfev): one
  whole correction (``touchpath.method.correction.correct`` with the default, compiled optimiser
  and the paper's budget, insertion test included; compilation excluded by a warm-up). The
  evaluations differ between sizes (the landscape does), so these are not per contact;
* ``eval_us``, ``eval_cpu_us``: the objective alone per evaluation, at the points the
  correction's optimisations evaluate (both starts, docs/method.md section 18; recorded once,
  in order) and from a fresh objective, evaluated in one compiled loop
  (:meth:`touchpath.method.cost_jit.JitCost.many`); the same points for every repeat, so
  this is the cost of an evaluation at that contact count.

and per history ``eval_ratio_100_10``, ``eval_us`` at 100 contacts over that at 10 (target
``TARGET_EVAL_RATIO``). ``--json`` prints ``{"case", "rows": [{"history", "n_contacts",
"seconds", "cpu_seconds", "nfev", "us_per_evaluation", "eval_us", "eval_cpu_us",
"eval_points"}], "eval_ratio_100_10": {history: ratio}, "target_eval_ratio"}``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from touchpath.bench.optimizer import BENCH_DATA
from touchpath.method import jit_target
from touchpath.method.contact import Contact, contacts_from_json
from touchpath.method.correction import correct
from touchpath.method.moment_start import moment_start, start_turn_rad
from touchpath.method.optimizer import ScipyNelderMead, initial_simplex
from touchpath.method.params import MethodParams, preset

if TYPE_CHECKING:
    from touchpath.method.cost_jit import JitCost

SIZES = (1, 2, 5, 10, 20, 50, 100)
HISTORIES = ("clustered", "spread")
#: Target of issue #13: an evaluation with 100 contacts at most this many times one with 10.
TARGET_EVAL_RATIO = 3.0
#: Standard deviations of the copies' offsets (m): across the obstacle (``spread``), and
#: along the force or per axis (``clustered``).
ACROSS_M, JITTER_M = 0.25, 0.02


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath bench contacts`."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs per size (median)")
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument(
        "--history",
        choices=HISTORIES,
        nargs="+",
        default=list(HISTORIES),
        help="how the history grows (module docstring): clustered copies, spread copies",
    )


def grown_history(base: list[Contact], n: int, seed: int = 0) -> list[Contact]:
    """``n`` contacts: the base history, then copies of it with positions jittered by
    N(0, JITTER_M) per axis (the ``clustered`` history)."""
    rng = np.random.default_rng(seed)
    out = list(base[:n])
    while len(out) < n:
        c = base[len(out) % len(base)]
        pose = c.pose.copy()
        pose[:3] += rng.normal(0.0, JITTER_M, 3)
        out.append(Contact(pose=pose, wrench=c.wrench, joint_positions=c.joint_positions))
    return out


def spread_history(base: list[Contact], n: int, seed: int = 0) -> list[Contact]:
    """``n`` contacts: the base history, then copies of it moved by N(0, ACROSS_M) in both
    directions perpendicular to the copied contact's force and N(0, JITTER_M) along it (the
    ``spread`` history; a contact without a force is moved by ACROSS_M per axis)."""
    rng = np.random.default_rng(seed)
    out = list(base[:n])
    while len(out) < n:
        c = base[len(out) % len(base)]
        pose = c.pose.copy()
        f = np.asarray(c.force, dtype=float)
        norm = float(np.linalg.norm(f))
        if norm > 0.0:
            f = f / norm
            a = np.cross(f, [0.0, 0.0, 1.0] if abs(f[2]) < 0.9 else [1.0, 0.0, 0.0])
            a /= np.linalg.norm(a)
            b = np.cross(f, a)
            across = rng.normal(0.0, ACROSS_M, 2)
            pose[:3] += across[0] * a + across[1] * b + rng.normal(0.0, JITTER_M) * f
        else:
            pose[:3] += rng.normal(0.0, ACROSS_M, 3)
        out.append(Contact(pose=pose, wrench=c.wrench, joint_positions=c.joint_positions))
    return out


def history(kind: str, base: list[Contact], n: int) -> list[Contact]:
    """The ``kind`` history (``clustered`` or ``spread``) of ``n`` contacts."""
    return grown_history(base, n) if kind == "clustered" else spread_history(base, n)


def evaluated_points(
    cost: JitCost, X: NDArray[np.float64], params: MethodParams, contacts: list[Contact]
) -> NDArray[np.float64]:
    """The points the correction's optimisations evaluate, in order (SciPy's Nelder-Mead,
    whose steps the compiled one takes, on the same objective): from X, then from the start
    turned about the newest contact's moment when the correction makes one (docs/method.md
    section 18)."""
    points: list[NDArray[np.float64]] = []

    def record(z: NDArray[np.float64]) -> float:
        points.append(np.array(z, dtype=float))
        return cost(z)

    starts = [X]
    if params.moment_start:
        turned = moment_start(X, contacts, start_turn_rad(params))
        if turned is not None:
            starts.append(turned)
    for X0 in starts:
        z0 = cost.pack(X0)
        ScipyNelderMead().minimize(
            record,
            initial_simplex(z0, params),
            maxfev=params.maxfev_per_dof * (z0.size // 6),
            fatol=params.fatol,
            xatol=params.xatol,
        )
    return np.array(points)


def time_size(case: dict[str, Any], kind: str, n: int, repeats: int) -> dict[str, Any]:
    """Median times of one correction and of one evaluation with the ``kind`` history of
    ``n`` contacts (module docstring)."""
    jit_target.configure()  # numba's CPU features, before the compiled modules are imported
    from touchpath.method.cost_jit import build_jit_cost

    params = preset(case["preset"], **case.get("overrides", {}))
    X_init = np.array(case["X_init"], dtype=float)
    X = np.array(case["X"], dtype=float)
    contacts = history(kind, contacts_from_json(case["contacts"]), n)
    correct(X, X_init, contacts[:1], params)  # compile (or load the cache) outside the timing
    runs = []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        rep = correct(X, X_init, contacts, params)
        runs.append((time.perf_counter() - t0, time.process_time() - c0, rep.nfev))
    Z = evaluated_points(build_jit_cost(X_init, contacts, params), X, params, contacts)
    build_jit_cost(X_init, contacts, params).many(Z[:2])  # compile or load, untimed
    evals = []
    for _ in range(repeats):
        cost = build_jit_cost(X_init, contacts, params)  # its bounds' work space fresh
        c0, t0 = time.process_time(), time.perf_counter()
        cost.many(Z)
        evals.append((time.perf_counter() - t0, time.process_time() - c0))
    seconds = statistics.median(r[0] for r in runs)
    nfev = runs[0][2]
    return {
        "history": kind,
        "n_contacts": n,
        "seconds": seconds,
        "cpu_seconds": statistics.median(r[1] for r in runs),
        "nfev": nfev,
        "us_per_evaluation": 1e6 * seconds / max(1, nfev),
        "eval_us": 1e6 * statistics.median(e[0] for e in evals) / len(Z),
        "eval_cpu_us": 1e6 * statistics.median(e[1] for e in evals) / len(Z),
        "eval_points": len(Z),
    }


def eval_ratios(rows: list[dict[str, Any]]) -> dict[str, float]:
    """Per history, eval_us at 100 contacts over eval_us at 10 (where both were run)."""
    out = {}
    for kind in HISTORIES:
        by_n = {r["n_contacts"]: r["eval_us"] for r in rows if r["history"] == kind}
        if 10 in by_n and 100 in by_n:
            out[kind] = by_n[100] / by_n[10]
    return out


def run(args: argparse.Namespace) -> int:
    """Time every history and size and print the table or JSON."""
    case = json.loads((BENCH_DATA / "slot_n5_c6.json").read_text())
    repeats = max(1, args.repeats)
    rows = [time_size(case, kind, n, repeats) for kind in args.history for n in args.sizes]
    ratios = eval_ratios(rows)
    if args.json:
        doc = {
            "case": case["name"],
            "rows": rows,
            "eval_ratio_100_10": ratios,
            "target_eval_ratio": TARGET_EVAL_RATIO,
        }
        print(json.dumps(doc))
        return 0
    head = f"{'history':<10}{'contacts':>9}{'seconds':>9}{'nfev':>6}{'us/eval':>9}"
    print(head + f"{'eval us':>9}{'eval cpu':>9}")
    for r in rows:
        print(
            f"{r['history']:<10}{r['n_contacts']:>9}{r['seconds']:>9.4f}{r['nfev']:>6}"
            f"{r['us_per_evaluation']:>9.1f}{r['eval_us']:>9.1f}{r['eval_cpu_us']:>9.1f}"
        )
    for kind, ratio in ratios.items():
        print(
            f"{kind}: an evaluation with 100 contacts takes {ratio:.2f} times one with 10 "
            f"(target <= {TARGET_EVAL_RATIO:g})"
        )
    return 0
