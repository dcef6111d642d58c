"""One planner job in-process against the MuJoCo executor of a catalogue scene, with its
store in a temporary folder: the summary and the live events."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

from touchpath.planner.job import JobContext, run_job
from touchpath.planner.local_link import LocalLink
from touchpath.planner.store import RunStore
from touchpath.protocol.messages import JobEvent, JobRequest
from touchpath.simulator.mujoco_executor import MujocoExecutor


def run_scene_job(
    tmp_path: Path, task: str, seed: int, max_attempts: int, **executor_options: Any
) -> tuple[dict, list[JobEvent]]:
    """Run the proposed method on ``task`` (noise-free, ``seed``) for up to ``max_attempts``
    attempts against a MujocoExecutor (``executor_options``: its keyword arguments);
    returns the job's summary and every event it emitted."""
    request = JobRequest(task=task, seed=seed, noise_sigma=0.0, max_attempts=max_attempts)
    events: list[JobEvent] = []
    with RunStore(tmp_path / "store.sqlite3") as store:
        store.create_run(
            "r", cell="c", task=task, method="proposed", seed=seed, noise_sigma=0.0,
            max_attempts=max_attempts, job=request.model_dump(mode="json"),
        )  # fmt: skip
        executor = MujocoExecutor(task, seed=seed, noise_sigma=0.0, **executor_options)
        link = LocalLink(executor)
        summary = run_job(JobContext("r", request, store, link, events.append, threading.Event()))
    assert summary is not None
    return summary, events
