"""Run the correction loop in-process on a scene (MuJoCo executor, no Zenoh) and print each attempt.

Usage: python tools/scene_run.py SCENE [SEED] [METHOD]
"""

import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, ".")
from planner.job import JobContext, run_job
from planner.store import RunStore
from protocol.messages import JobRequest
from simulator.executor import MujocoExecutor
from tests.service.fake_link import InProcessLink

task = sys.argv[1]
seed = int(sys.argv[2]) if len(sys.argv) > 2 else 0
method = sys.argv[3] if len(sys.argv) > 3 else "proposed"
ex = MujocoExecutor(task, seed=seed, noise_sigma=0.0)
link = InProcessLink(ex)
d = Path(tempfile.mkdtemp())
req = JobRequest(task=task, seed=seed, noise_sigma=0.0, method=method)
ev = []
with RunStore(d / "s.sqlite3") as st:
    st.create_run(
        "r",
        cell="c",
        task=task,
        method=method,
        seed=seed,
        noise_sigma=0.0,
        max_attempts=20,
        job=req.model_dump(mode="json"),
    )
    t = time.time()
    s = run_job(JobContext("r", req, st, link, ev.append, threading.Event()))
    for r, stt in zip(st.results("r"), st.states("r")[1::2] + [None] * 30):
        c = r.get("contact")
        print(
            r["attempt"],
            r["outcome"],
            round(r["distance_m"], 3),
            c and np.round(c["pose"], 3).tolist(),
            c and np.round(c["wrench"], 1).tolist(),
            r["reason"][:100],
        )
    for stt in st.states("r")[-1:]:
        print(np.round(np.array(stt["X"]), 3).tolist())
    print(
        {k: v for k, v in (s or {}).items() if k not in ("iteration_seconds", "distances_m")},
        round(time.time() - t, 2),
    )
