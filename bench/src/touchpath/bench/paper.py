"""`touchpath bench paper`: the paper's Tables 2 and 3 and Fig. 9, over the real two-process
system (simulator server + planner service, jobs through `touchpath run`).

* Table 2: each task, ``--trials`` seeds, noise-free.
* Table 3: each task at the paper's noise level (task file ``noise_sigma``: 0.1, 0.01, 0.1),
  ``--noise-trials`` seeds, giving up at 20 attempts (a failure counts 20 corrections).
* Fig. 9: proposed against the joint-space baseline on part extraction, ``--baseline-runs``
  runs, the baseline capped at 10 attempts; per attempt the distance travelled.

Prints one JSON object with ``--json`` (schema in docs/results.md), else tables; ``--out``
also gets the plots and the raw runs.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path
from typing import Any

from touchpath.cli.demo import PAPER_TASKS, wait_for_cell
from touchpath.cli.services import PEER_WAIT_S, start_cell, stop_all, touchpath_argv
from touchpath.protocol.session import free_loopback_port
from touchpath.scenes.task import load_task

GIVE_UP_CORRECTIONS = 20
"""Table 3 convention: a trial that found no path within 20 attempts counts 20 corrections."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath bench paper`."""
    parser.add_argument("--trials", type=int, default=5, help="noise-free trials per task")
    parser.add_argument("--noise-trials", type=int, default=10, help="noisy trials per task")
    parser.add_argument("--baseline-runs", type=int, default=3, help="Fig. 9 runs per method")
    parser.add_argument("--tasks", nargs="+", default=list(PAPER_TASKS))
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--out", type=Path, default=None, help="write plots and raw runs here")


def _run(task: str, seed: int, noise: float, method: str, attempts: int, port: int, cell: str):
    import subprocess

    argv = touchpath_argv(
        "run", task, "--json", "--seed", str(seed), "--noise", str(noise), "--method", method,
        "--max-attempts", str(attempts), "--cell", cell, "--port", str(port),
        "--wait", str(PEER_WAIT_S),
    )  # fmt: skip
    proc = subprocess.run(
        argv, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, timeout=1800
    )
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    summary: dict[str, Any] = (
        json.loads(lines[-1]) if lines else {"success": False, "error": f"exit {proc.returncode}"}
    )
    summary.update(task=task, seed=seed, noise=noise, method=method)
    print(
        f"  {task} {method} seed {seed} noise {noise}: "
        f"{'ok' if summary.get('success') else 'FAIL'} "
        f"corrections {summary.get('corrections', '-')}",
        file=sys.stderr,
        flush=True,
    )
    return summary


def _mean(xs: list[float]) -> float | None:
    return statistics.fmean(xs) if xs else None


def _sd(xs: list[float]) -> float | None:
    return statistics.stdev(xs) if len(xs) > 1 else (0.0 if xs else None)


def table2_row(task: str, runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Table 2 columns for one task from its noise-free runs."""
    ok = [r for r in runs if r.get("success")]
    corr = [float(r["corrections"]) for r in runs if "corrections" in r]
    per_iter = [s for r in runs for s in r.get("iteration_seconds", [])]
    return {
        "task": task,
        "trials": len(runs),
        "success": len(ok),
        "corrections_mean": _mean(corr),
        "corrections_sd": _sd(corr),
        "iteration_seconds_mean": _mean(per_iter),
        "total_seconds_mean": _mean([float(r["total_planning_seconds"]) for r in ok]),
        "path_length_mean": _mean([float(r["path_length_m"]) for r in ok]),
        "initial_path_length": next(
            (float(r["initial_path_length_m"]) for r in runs if "initial_path_length_m" in r), None
        ),
    }


def table3_row(task: str, noise: float, runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Table 3 columns: failures count 20 corrections, path length over successes only."""
    ok = [r for r in runs if r.get("success")]
    corr = [
        float(r["corrections"]) if r.get("success") else float(GIVE_UP_CORRECTIONS) for r in runs
    ]
    return {
        "task": task,
        "noise": noise,
        "trials": len(runs),
        "success": len(ok),
        "corrections_mean": _mean(corr),
        "corrections_sd": _sd(corr),
        "path_length_mean": _mean([float(r["path_length_m"]) for r in ok]),
    }


def run(args: argparse.Namespace) -> int:
    """Start a cell, run every trial, print the tables (and write plots with --out)."""
    port, cell = free_loopback_port(), "bench"
    logs = (args.out or Path("runs") / "bench_paper") / "logs"
    store = (args.out or Path("runs") / "bench_paper") / "touchpath.sqlite3"
    services = start_cell(scene=args.tasks[0], cell=cell, port=port, store=store, log_dir=logs)
    raw: dict[str, list[dict[str, Any]]] = {"table2": [], "table3": [], "fig9": []}
    try:
        missing = wait_for_cell(cell, port, timeout_s=60.0)
        if missing:
            print(f"bench paper: {', '.join(missing)} did not come up; see {logs}", file=sys.stderr)
            return 1
        for task in args.tasks:
            for seed in range(args.trials):
                raw["table2"].append(_run(task, seed, 0.0, "proposed", 20, port, cell))
        for task in args.tasks:
            noise = load_task(task).noise_sigma
            for seed in range(args.noise_trials):
                raw["table3"].append(_run(task, 100 + seed, noise, "proposed", 20, port, cell))
        if "part_extraction" in args.tasks:
            for seed in range(args.baseline_runs):
                for method, cap in (("proposed", 20), ("baseline", 10)):
                    raw["fig9"].append(_run("part_extraction", seed, 0.0, method, cap, port, cell))
    finally:
        stop_all(services)
    result = {
        "table2": [table2_row(t, [r for r in raw["table2"] if r["task"] == t]) for t in args.tasks],
        "table3": [
            table3_row(t, load_task(t).noise_sigma, [r for r in raw["table3"] if r["task"] == t])
            for t in args.tasks
        ],
        "baseline": [
            {
                "method": m,
                "task": "part_extraction",
                "runs": len(rs),
                "successes": sum(1 for r in rs if r.get("success")),
            }
            for m in ("proposed", "baseline")
            if (rs := [r for r in raw["fig9"] if r["method"] == m])
        ],
    }
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "paper.json").write_text(json.dumps(result, indent=2))
        (args.out / "raw_runs.json").write_text(json.dumps(raw, indent=2))
        from touchpath.bench.plots import write_plots

        for f in write_plots(result, raw, args.out):
            print(f, file=sys.stderr)
    print(json.dumps(result) if args.json else format_tables(result))
    return 0


def format_tables(result: dict[str, Any]) -> str:
    """Human tables of the bench result, the paper's figures beside ours."""

    def f(x: float | None, p: int = 2) -> str:
        return "-" if x is None else f"{x:.{p}f}"

    lines = [
        "Table 2 (noise-free)",
        "task                 ok   corrections   s/iter   total s   path m",
    ]
    for r in result["table2"]:
        lines.append(
            f"{r['task']:<20} {r['success']}/{r['trials']}  {f(r['corrections_mean'])} "
            f"({f(r['corrections_sd'])})  {f(r['iteration_seconds_mean'], 3):>7}  "
            f"{f(r['total_seconds_mean'], 3):>7}  "
            f"{f(r['path_length_mean'])}/{f(r['initial_path_length'])}"
        )
    lines += ["", "Table 3 (noise)", "task                 sigma  ok     corrections   path m"]
    for r in result["table3"]:
        lines.append(
            f"{r['task']:<20} {r['noise']:<6} {r['success']}/{r['trials']}  "
            f"{f(r['corrections_mean'])} ({f(r['corrections_sd'])})  {f(r['path_length_mean'])}"
        )
    lines += ["", "Fig. 9 (part extraction)"]
    for r in result["baseline"]:
        lines.append(f"{r['method']:<10} {r['successes']}/{r['runs']} runs collision-free")
    return "\n".join(lines)
