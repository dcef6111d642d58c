"""Run the correction loop in-process on a scene (MuJoCo executor, no Zenoh), print each attempt.

For scene and method work: the same job code as the planner service, with the executor called
directly, so one run takes about a second.

Usage: python tools/scene_run.py SCENE [--seed N] [--method proposed|baseline] [--noise S]
"""

from __future__ import annotations

import argparse
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from touchpath.planner.job import JobContext, run_job
from touchpath.planner.local_link import LocalLink
from touchpath.planner.store import RunStore
from touchpath.protocol.messages import JobRequest
from touchpath.simulator.executor import MujocoExecutor


def main() -> None:
    """Run one job and print attempts, final control points and the summary."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--method", default="proposed")
    ap.add_argument("--noise", type=float, default=0.0)
    ap.add_argument("--max-attempts", type=int, default=20)
    a = ap.parse_args()
    link = LocalLink(MujocoExecutor(a.scene, seed=a.seed, noise_sigma=a.noise))
    req = JobRequest(
        task=a.scene, seed=a.seed, noise_sigma=a.noise, method=a.method, max_attempts=a.max_attempts
    )
    with RunStore(Path(tempfile.mkdtemp()) / "s.sqlite3") as st:
        st.create_run(
            "r",
            cell="c",
            task=a.scene,
            method=a.method,
            seed=a.seed,
            noise_sigma=a.noise,
            max_attempts=a.max_attempts,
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
        print({k: v for k, v in (summary or {}).items() if k not in skip})
        print(f"{time.time() - t0:.2f} s")


if __name__ == "__main__":
    main()
