"""`touchpath bench contacts`: how one correction's optimisation time grows with the contact
history, 1 to 100 contacts.

Starts from the stored 5-control-point case of ``planner/bench_data/`` and grows its contact
history by seeded copies of its contacts, jittered a few centimetres along the path (a longer
history of the same obstacle, as a noisy run collects). For each size it times one whole
correction (``planner.correction.correct`` with the default, compiled optimiser and the
paper's budget, insertion test included; compilation excluded by a warm-up), median of
``--repeats`` runs, and prints ``{"rows": [{"n_contacts", "seconds", "nfev",
"us_per_evaluation"}]}`` with ``--json``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Any

import numpy as np

from planner.bench import BENCH_DATA
from planner.contact import Contact, contacts_from_json
from planner.correction import correct
from planner.params import preset

SIZES = (1, 2, 5, 10, 20, 50, 100)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath bench contacts`."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs per size (median)")
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))


def grown_history(base: list[Contact], n: int, seed: int = 0) -> list[Contact]:
    """``n`` contacts: the base history, then jittered copies of it (positions +-2 cm, m)."""
    rng = np.random.default_rng(seed)
    out = list(base[:n])
    while len(out) < n:
        c = base[len(out) % len(base)]
        pose = c.pose.copy()
        pose[:3] += rng.normal(0.0, 0.02, 3)
        out.append(Contact(pose=pose, wrench=c.wrench, joint_positions=c.joint_positions))
    return out


def time_size(case: dict[str, Any], n: int, repeats: int) -> dict[str, Any]:
    """Median optimisation time of one correction with ``n`` contacts."""
    params = preset(case["preset"], **case.get("overrides", {}))
    X_init = np.array(case["X_init"], dtype=float)
    X = np.array(case["X"], dtype=float)
    contacts = grown_history(contacts_from_json(case["contacts"]), n)
    correct(X, X_init, contacts[:1], params)  # compile (or load the cache) outside the timing
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        rep = correct(X, X_init, contacts, params)
        runs.append((time.perf_counter() - t0, rep.nfev))
    seconds = statistics.median(r[0] for r in runs)
    nfev = runs[0][1]
    return {
        "n_contacts": n,
        "seconds": seconds,
        "nfev": nfev,
        "us_per_evaluation": 1e6 * seconds / max(1, nfev),
    }


def run(args: argparse.Namespace) -> int:
    """Time every size and print the table or JSON."""
    case = json.loads((BENCH_DATA / "slot_n5_c6.json").read_text())
    rows = [time_size(case, n, args.repeats) for n in args.sizes]
    if args.json:
        print(json.dumps({"case": case["name"], "rows": rows}))
        return 0
    print(f"{'contacts':>8} {'seconds':>9} {'nfev':>6} {'us/eval':>8}")
    for r in rows:
        us = r["us_per_evaluation"]
        print(f"{r['n_contacts']:>8} {r['seconds']:>9.4f} {r['nfev']:>6} {us:>8.1f}")
    return 0
