"""The step schedule (docs/method.md section 12) on a real cell: into_shelf's carton must enter a
bay 3 cm wider than it on each side, which the full widths' first step overshoots."""

from __future__ import annotations

import threading
from pathlib import Path

import pytest

from touchpath.planner import job
from touchpath.planner.job import JobContext, run_job
from touchpath.planner.local_link import LocalLink
from touchpath.planner.store import RunStore
from touchpath.protocol.messages import JobRequest
from touchpath.simulator.mujoco_executor import MujocoExecutor


def _run(tmp_path: Path, max_attempts: int) -> dict:
    request = JobRequest(task="into_shelf", seed=0, noise_sigma=0.0, max_attempts=max_attempts)
    with RunStore(tmp_path / "store.sqlite3") as store:
        store.create_run(
            "r", cell="c", task="into_shelf", method="proposed", seed=0, noise_sigma=0.0,
            max_attempts=max_attempts, job=request.model_dump(mode="json"),
        )  # fmt: skip
        link = LocalLink(MujocoExecutor("into_shelf", seed=0, noise_sigma=0.0))
        summary = run_job(JobContext("r", request, store, link, lambda _e: None, threading.Event()))
    assert summary is not None
    return summary


def test_a_short_first_step_puts_the_carton_into_the_bay_where_the_full_step_overshoots(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With the schedule the carton is in the bay after one correction; with the full widths
    from the first correction (the schedule switched off) three attempts do not get it in."""
    short = _run(tmp_path / "short", max_attempts=3)
    assert short["success"] and short["corrections"] == 1
    monkeypatch.setattr(job, "step_scale", lambda _contacts: 1.0)
    full = _run(tmp_path / "full", max_attempts=3)
    assert not full["success"] and full["corrections"] == 3
