"""`touchpath runs`: list the runs in the run store, newest first."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from touchpath.cli.main import positive_int
from touchpath.planner.store import RunStore, StoreError, default_store_path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath runs`."""
    parser.add_argument("--store", type=Path, default=None, help="run store file")
    parser.add_argument(
        "--limit", type=positive_int, default=30, help="show at most this many runs"
    )
    parser.add_argument("--json", action="store_true", help="one JSON object per line")


def run(args: argparse.Namespace) -> int:
    """Print the runs. A store that does not exist or cannot be read raises ``StoreError``
    (`touchpath` prints it on one line and exits 2)."""
    path = Path(args.store or default_store_path())
    if not path.exists():
        raise StoreError(f"no run store at {path} (run a job first)")
    with RunStore(path, readonly=True) as store:
        rows = store.list_runs(args.limit)
    if args.json:
        for r in rows:
            print(json.dumps({"run_id": r.run_id, "status": r.status, "summary": r.summary}))
        return 0
    head = f"{'run':<30} {'started':<19} {'method':<9} {'seed':>4} {'noise':>5} {'status':<11}"
    print(head + f" {'corr':>4} {'att':>3} {'path m':>13}")
    for r in rows:
        started = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(r.created_ns / 1e9))
        s = r.summary or {}
        path_m = (
            f"{s['path_length_m']:.2f}/{s['initial_path_length_m']:.2f}"
            if "path_length_m" in s
            else "-"
        )
        line = f"{r.run_id:<30} {started:<19} {r.method:<9} {r.seed:>4} {r.noise_sigma:>5.2f}"
        line += f" {r.status:<11} {s.get('corrections', '-'):>4} {s.get('attempts', '-'):>3}"
        print(line + f" {path_m:>13}")
    return 0
