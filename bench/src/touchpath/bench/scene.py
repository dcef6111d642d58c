"""``touchpath bench scene``: one correction job in-process on a scene, each attempt printed.

For scene and method work: the same job code as the planner service (``run_job`` through a
``LocalLink``), with the MuJoCo executor called directly (no Zenoh), so one run takes about a
second. Prints one line per attempt (attempt, outcome, distance in m, the contact pose and
wrench rounded, the reason), the final control points, the job summary (with the error of a
run that ended in one) and the wall seconds.

    touchpath bench scene SCENE [--seed N] [--method proposed|baseline] [--noise S]
                          [--max-attempts N]
"""

from __future__ import annotations

import argparse
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from touchpath.cli.main import non_negative_float, non_negative_int, positive_int
from touchpath.planner.job import JobContext, run_job
from touchpath.planner.local_link import LocalLink
from touchpath.planner.store import RunStore
from touchpath.protocol.messages import JobRequest
from touchpath.simulator.mujoco_executor import MujocoExecutor


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags: the scene, seed, method, contact noise and attempt budget."""
    parser.add_argument("scene", help="scene name (touchpath.scenes) or task folder")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="scene and noise seed")
    parser.add_argument("--method", choices=["proposed", "baseline"], default="proposed")
    parser.add_argument(
        "--noise",
        type=non_negative_float,
        default=0.0,
        help="wrench noise standard deviation, N and N m",
    )
    parser.add_argument("--max-attempts", type=positive_int, default=20, help="attempt budget")


def run(args: argparse.Namespace) -> int:
    """Run one job and print attempts, final control points and the summary; returns 0."""
    link = LocalLink(MujocoExecutor(args.scene, seed=args.seed, noise_sigma=args.noise))
    req = JobRequest(
        task=args.scene,
        seed=args.seed,
        noise_sigma=args.noise,
        method=args.method,
        max_attempts=args.max_attempts,
    )
    with tempfile.TemporaryDirectory() as tmp, RunStore(Path(tmp) / "s.sqlite3") as st:
        st.create_run(
            "r",
            cell="c",
            task=args.scene,
            method=args.method,
            seed=args.seed,
            noise_sigma=args.noise,
            max_attempts=args.max_attempts,
            job=req.model_dump(mode="json"),
        )
        t0 = time.time()
        summary = run_job(JobContext("r", req, st, link, lambda _e: None, threading.Event()))
        for r in st.results("r"):
            c = r.get("contact")
            pose = np.round(c["pose"], 3).tolist() if c else None
            wrench = np.round(c["wrench"], 1).tolist() if c else None
            print(r["attempt"], r["outcome"], round(r["distance_m"], 3), pose, wrench, r["reason"])
        last = st.latest_state("r")
        if last is not None:
            print("final X:", np.round(np.array(last["X"]), 3).tolist())
        skip = ("iteration_seconds", "distances_m")
        if summary is None:  # an error or a stop: the store has the run's end and why
            row = st.get_run("r")
            summary = {"status": row.status, **(row.summary or {})}
        print({k: v for k, v in summary.items() if k not in skip})
        print(f"{time.time() - t0:.2f} s")
    return 0
