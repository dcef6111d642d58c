"""Planner jobs in-process: the loop against a kinematic executor, persisted and resumable."""

from __future__ import annotations

import json
import threading
from pathlib import Path

import numpy as np
import pytest

from touchpath.bridge.mock import Box, KinematicMockExecutor
from touchpath.planner.job import JobContext, run_job
from touchpath.planner.local_link import LocalLink
from touchpath.planner.store import RunStore
from touchpath.protocol.messages import JobEvent, JobRequest

WALL_TASK = {
    "name": "wall_test",
    "description": "a wall across a straight path",
    "reference_quat_xyzw": [0, 0, 0, 1],
    "control_points": [
        [0.4, -0.3, 0.3, 0, 0, 0],
        [0.4, 0.0, 0.3, 0, 0, 0],
        [0.4, 0.3, 0.3, 0, 0, 0],
    ],
    "params": "part_box_unloading",
    "contact_force_threshold_n": 2.0,
    "tcp_speed_m_s": 0.3,
    "paper": {"initial_length_m": 0.6, "corrections_mean": 1.0},
    "held_object": [{"type": "sphere", "size": [0.01]}],
}


def _wall() -> Box:
    # A low wall across y = 0 that the path can clear by rising (force points up out of it).
    return Box(lower=np.array([0.2, -0.05, 0.0]), upper=np.array([0.6, 0.05, 0.35]))


def _job(tmp_path: Path, store: RunStore, link: LocalLink, events: list[JobEvent]) -> JobContext:
    task_file = tmp_path / "task.json"
    task_file.write_text(json.dumps(WALL_TASK))
    (tmp_path / "scene.xml").write_text("<mujoco/>")  # the mock executor does not read it
    request = JobRequest(task=str(task_file), seed=1, noise_sigma=0.0)
    if not any(r.run_id == "run1" for r in store.list_runs()):
        store.create_run(
            "run1",
            cell="c",
            task=str(task_file),
            method="proposed",
            seed=1,
            noise_sigma=0.0,
            max_attempts=20,
            job=request.model_dump(mode="json"),
        )
    return JobContext("run1", request, store, link, events.append, threading.Event())


def test_job_clears_a_wall_and_records_every_attempt(tmp_path: Path) -> None:
    """A job corrects a path through a wall and stores one trajectory and result per attempt."""
    executor = KinematicMockExecutor(boxes=[_wall()])
    link = LocalLink(executor)
    events: list[JobEvent] = []
    with RunStore(tmp_path / "s.sqlite3") as store:
        summary = run_job(_job(tmp_path, store, link, events))
        assert summary is not None and summary["success"] is True
        assert summary["corrections"] >= 1
        assert len(store.trajectories("run1")) == summary["attempts"]
        assert len(store.results("run1")) == summary["attempts"]
        assert store.get_run("run1").status == "reached"
    kinds = [e.event for e in events]
    assert kinds[0] == "accepted" and kinds[-1] == "reached"
    assert "contact" in kinds and "corrected" in kinds


def test_resumed_job_replays_stored_results_and_ends_on_the_same_path(tmp_path: Path) -> None:
    """A run resumed from its stored state ends with the same control points, re-moving nothing."""
    with RunStore(tmp_path / "a.sqlite3") as store:
        ref = run_job(_job(tmp_path, store, LocalLink(KinematicMockExecutor(boxes=[_wall()])), []))
        assert ref is not None
        X_ref = np.array(store.latest_state("run1")["X"])

    # Interrupt a second run after its first contact: keep only the first step's records.
    db = tmp_path / "b.sqlite3"
    with RunStore(db) as store:
        link = LocalLink(KinematicMockExecutor(boxes=[_wall()]))
        ctx = _job(tmp_path, store, link, [])
        stop_after_first = ctx.stop
        original = store.save_state

        def save_then_stop(run_id: str, step: int, state: dict) -> None:
            original(run_id, step, state)
            if step == 1:
                stop_after_first.set()
                raise KeyboardInterrupt  # the planner dies right after persisting step 1

        store.save_state = save_then_stop  # type: ignore[method-assign]
        with pytest.raises(KeyboardInterrupt):
            run_job(ctx)
    with RunStore(db) as store:
        state = store.latest_state("run1")
        assert state is not None and state["phase"] == "correct"
        link = LocalLink(KinematicMockExecutor(boxes=[_wall()]))
        summary = run_job(_job(tmp_path, store, link, []))
        assert summary is not None and summary["success"]
        assert "run1-a001" not in link.sent  # attempt 1 came from the store
        np.testing.assert_allclose(np.array(store.latest_state("run1")["X"]), X_ref, atol=1e-12)


def test_job_with_unknown_task_is_refused_with_the_valid_names(tmp_path: Path) -> None:
    """A job naming no known scene ends in an error event that lists the valid scenes."""
    from touchpath.planner.job import validate_request

    with pytest.raises(ValueError, match="valid scene names"):
        validate_request(JobRequest(task="no_such_scene"))


def test_report_plots_a_stored_run(tmp_path: Path) -> None:
    """`touchpath report` writes the path and cost plots of a finished run as PNG images."""
    import matplotlib.image as mpimg

    from touchpath.planner.report import write_report

    with RunStore(tmp_path / "s.sqlite3") as store:
        link = LocalLink(KinematicMockExecutor(boxes=[_wall()]))
        assert run_job(_job(tmp_path, store, link, [])) is not None
        files = write_report(store, "run1", tmp_path / "out", with_snapshot=False)
    names = {f.name for f in files}
    assert {"paths.png", "cost.png", "summary.json"} <= names
    img = mpimg.imread(tmp_path / "out" / "paths.png")
    assert img.shape[0] > 300 and img.shape[1] > 1000
    assert img[..., :3].std() > 0.05  # not a blank canvas


def test_refused_run_ends_with_a_summary_that_says_why(tmp_path: Path) -> None:
    """A run whose taught path the executor refuses (nothing moved, nothing to correct from)
    ends failed, with a full summary that says why."""
    executor = KinematicMockExecutor(boxes=[_wall()], workspace=((0, 0, 0), (0.1, 0.1, 0.1)))
    events: list[JobEvent] = []
    with RunStore(tmp_path / "s.sqlite3") as store:
        summary = run_job(_job(tmp_path, store, LocalLink(executor), events))
        assert store.get_run("run1").status == "failed"
    last = events[-1]
    assert last.event == "failed" and "outside" in last.message
    assert summary is not None and last.summary == summary
    assert summary["success"] is False and "outside" in summary["reason"]
    assert summary["refused"] == 1 and summary["attempts"] == 0
    assert {"corrections", "attempts", "path_length_m", "initial_path_length_m"} <= set(summary)
    assert executor.executions == 0  # refused before any motion
