"""`touchpath demo` (what `make demo` runs): start both services, correct the three paper
tasks end to end through `touchpath run`, print a table, write plots under ``runs/``, stop.

Exit code 0 only if every task ended collision-free.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

from touchpath.cli.services import PEER_WAIT_S, start_cell, stop_all, touchpath_argv
from touchpath.protocol.liveliness import PeerWatcher
from touchpath.protocol.session import free_loopback_port, make_config, open_session

PAPER_TASKS = ("part_box_unloading", "yarn_cone_removal", "part_extraction")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath demo`."""
    parser.add_argument("--tasks", nargs="+", default=list(PAPER_TASKS), help="tasks to run")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--method", choices=["proposed", "baseline"], default="proposed")
    parser.add_argument("--out", type=Path, default=Path("runs"), help="store, logs and plots")
    parser.add_argument("--cell", default="demo")
    parser.add_argument("--port", type=int, default=0, help="hub port (0: a free one)")
    parser.add_argument("--no-report", action="store_true", help="skip the plots")
    parser.add_argument("--json", action="store_true", help="print the summaries as JSON")


def wait_for_cell(
    cell: str, port: int, timeout_s: float, roles: tuple[str, ...] = ("executor", "planner")
) -> list[str]:
    """Wait until every role in ``roles`` is alive; returns the roles still missing."""
    with open_session(make_config(hub=False, port=port)) as session:
        watchers = [PeerWatcher(session, cell, role) for role in roles]
        try:
            return [w.role for w in watchers if not w.wait_alive(timeout_s)]
        finally:
            for w in watchers:
                w.close()


def run_task(task: str, args: argparse.Namespace, port: int) -> dict[str, Any]:
    """Run one task through the real client; its summary (or an error record)."""
    argv = touchpath_argv(
        "run", task, "--json", "--seed", str(args.seed), "--method", args.method,
        "--cell", args.cell, "--port", str(port), "--wait", str(PEER_WAIT_S),
    )  # fmt: skip
    proc = subprocess.run(argv, stdout=subprocess.PIPE, text=True, timeout=1800)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    if not lines:
        return {"task": task, "success": False, "error": f"client exited {proc.returncode}"}
    summary: dict[str, Any] = json.loads(lines[-1])
    summary.setdefault("task", task)
    return summary


def table(rows: list[dict[str, Any]]) -> str:
    """The demo's result table (Table 2's columns, one run per task)."""
    head = (
        f"{'task':<20} {'success':<8} {'corrections':>11} {'s/iteration':>12} "
        f"{'planning s':>11} {'path m (final/initial)':>24}"
    )
    out = [head, "-" * len(head)]
    for r in rows:
        if "corrections" not in r:
            out.append(f"{r['task']:<20} {'no':<8} {r.get('error', '')}")
            continue
        per = r["iteration_seconds"]
        mean = sum(per) / len(per) if per else 0.0
        length = f"{r['path_length_m']:.2f} / {r['initial_path_length_m']:.2f}"
        out.append(
            f"{r['task']:<20} {'yes' if r['success'] else 'no':<8} {r['corrections']:>11d} "
            f"{mean:>12.3f} {r['total_planning_seconds']:>11.3f} {length:>24}"
        )
    return "\n".join(out)


def run(args: argparse.Namespace) -> int:
    """Start the cell, run the tasks, report, stop; 0 iff every task is collision-free."""
    args.out.mkdir(parents=True, exist_ok=True)
    store = args.out / "touchpath.sqlite3"
    port = args.port or free_loopback_port()
    services = start_cell(
        scene=args.tasks[0], cell=args.cell, port=port, store=store, log_dir=args.out / "logs"
    )
    rows: list[dict[str, Any]] = []
    try:
        missing = wait_for_cell(args.cell, port, timeout_s=60.0)
        if missing:
            print(f"demo: {', '.join(missing)} did not come up; see {args.out / 'logs'}")
            return 1
        for task in args.tasks:
            print(f"\n=== {task} ===", file=sys.stderr, flush=True)
            rows.append(run_task(task, args, port))
    finally:
        stop_all(services)
    if not args.no_report:
        _reports(rows, store)
    (args.out / "demo.json").write_text(json.dumps(rows, indent=2))
    print(json.dumps(rows) if args.json else "\n" + table(rows))
    print(f"\nplots and the run store are under {args.out}/", file=sys.stderr)
    return 0 if rows and all(r.get("success") for r in rows) else 1


def _reports(rows: list[dict[str, Any]], store: Path) -> None:
    from touchpath.planner.report import write_report
    from touchpath.planner.store import RunStore

    with RunStore(store) as db:
        for r in rows:
            if "run_id" in r:
                try:
                    files = write_report(db, r["run_id"], store.parent / r["run_id"])
                    print(f"{r['task']}: {', '.join(str(f) for f in files)}", file=sys.stderr)
                except Exception as exc:  # a plot must not hide the result table
                    print(f"{r['task']}: report failed: {exc}", file=sys.stderr)
