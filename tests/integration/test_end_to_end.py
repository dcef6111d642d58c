"""The planner service and the simulator server as real processes over tcp loopback."""

from __future__ import annotations

import os
import signal
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from touchpath.planner.store import RunStore

from .cell import Cell, make_cell

pytestmark = [pytest.mark.integration, pytest.mark.timeout(240)]

WALL = str(Path(__file__).parent / "data" / "wall" / "task.json")


@pytest.fixture
def cell(tmp_path: Path) -> Iterator[Cell]:
    """A simulator (paced to the wall clock, so an attempt lasts seconds) and a planner."""
    c = make_cell(tmp_path, WALL, sim_args=["--realtime"])
    try:
        c.start_sim()
        c.start_planner()
        c.wait_up()
        yield c
    finally:
        c.stop()


def _final_points(store: Path, run_id: str) -> np.ndarray:
    with RunStore(store) as s:
        state = s.latest_state(run_id)
    assert state is not None
    return np.asarray(state["X"])


def test_task_is_corrected_end_to_end(cell: Cell) -> None:
    """A job through the client ends collision-free after at least one correction."""
    client = cell.client(WALL, "--json")
    code, summary = client.finish(timeout_s=120)
    assert code == 0, f"{client.seen}\n{cell.log_tail()}"
    assert summary is not None and summary["success"] is True
    assert summary["corrections"] >= 1
    assert summary["attempts"] == summary["corrections"] + 1
    assert len(summary["iteration_seconds"]) == summary["corrections"]


def test_client_says_no_executor_within_2_s(tmp_path: Path) -> None:
    """With a planner but no executor on the cell, the client says so within 2 s."""
    c = make_cell(tmp_path, WALL)
    try:
        c.start_planner()
        c.wait_up(roles=("planner",))
        client = c.client(WALL)
        asked = client.wait_line("looking for", timeout_s=30)
        told = client.wait_line("no executor", timeout_s=5)
        code, _ = client.finish(timeout_s=30)
    finally:
        c.stop()
    assert code == 3
    assert told - asked < 2.0, told - asked


def test_executor_killed_mid_run_is_reported_and_the_run_continues(cell: Cell) -> None:
    """SIGKILL of the simulator mid-attempt is reported within 1 s; a new one finishes the run."""
    client = cell.client(WALL, "--json")
    try:
        client.wait_line("[contact]", timeout_s=60)
        client.wait_line("attempt 2", timeout_s=30)
        os.killpg(cell.services["simulator"].proc.pid, signal.SIGKILL)
        killed = time.monotonic()
        seen = client.wait_line("[waiting_executor]", timeout_s=5)
        assert seen - killed < 1.0, seen - killed
        cell.start_sim()
        code, summary = client.finish(timeout_s=120)
    finally:
        client.kill()
    assert code == 0, f"{client.seen}\n{cell.log_tail()}"
    assert summary is not None and summary["success"]
    # The contact of attempt 1 was kept: the run did not start over.
    assert summary["corrections"] >= 1
    assert summary["attempts"] >= 2


def test_executor_frozen_is_reported_silent_within_1_s(cell: Cell) -> None:
    """SIGSTOP of the simulator mid-run is reported by the heartbeat within 1 s."""
    client = cell.client(WALL, "--json")
    sim = cell.services["simulator"].proc
    try:
        client.wait_line("attempt 1", timeout_s=60)
        os.killpg(sim.pid, signal.SIGSTOP)
        stopped = time.monotonic()
        try:
            seen = client.wait_line("silent", timeout_s=5)
        finally:
            os.killpg(sim.pid, signal.SIGCONT)
        assert seen - stopped < 1.0, seen - stopped
        code, summary = client.finish(timeout_s=120)
    finally:
        client.kill()
    assert code == 0, f"{client.seen}\n{cell.log_tail()}"
    assert summary is not None and summary["success"]


def test_planner_killed_mid_run_resumes_to_the_same_path(cell: Cell, tmp_path: Path) -> None:
    """A planner killed mid-run and restarted resumes with --resume to the uninterrupted path."""
    reference = cell.client(WALL, "--json", "--seed", "4")
    code, ref = reference.finish(timeout_s=120)
    assert code == 0 and ref is not None

    client = cell.client(WALL, "--json", "--seed", "4")
    try:
        client.wait_line("[corrected]", timeout_s=60)
        os.killpg(cell.services["planner"].proc.pid, signal.SIGKILL)
        client.wait_line("planner gone", timeout_s=10)
        code, _ = client.finish(timeout_s=10)
    finally:
        client.kill()
    assert code == 4
    run_id = next(line.split()[1] for line in client.seen if line.endswith("accepted"))
    cell.start_planner()
    cell.wait_up()
    resumed = cell.client("--resume", run_id, "--json")
    code, summary = resumed.finish(timeout_s=120)
    assert code == 0, f"{resumed.seen}\n{cell.log_tail()}"
    assert summary is not None and summary["run_id"] == run_id and summary["success"]
    np.testing.assert_allclose(
        _final_points(cell.store, run_id), _final_points(cell.store, ref["run_id"]), atol=1e-9
    )


def test_malformed_messages_on_every_key_are_ignored(cell: Cell) -> None:
    """Garbage on every key during a run is logged and dropped; the run still succeeds."""
    import zenoh

    from touchpath.protocol import keys
    from touchpath.protocol.session import endpoint, make_config, open_session

    client = cell.client(WALL, "--json")
    garbage = [b"", b"\x00\xff garbage", b"\x81\xa4kind\xa6result", b"\xc1" * 64]
    topics = [
        keys.trajectory(cell.name),
        keys.result(cell.name),
        keys.state(cell.name),
        keys.heartbeat(cell.name, "planner"),
        keys.heartbeat(cell.name, "executor"),
        keys.planner_events(cell.name, "nobody"),
    ]
    queries = [keys.command(cell.name), keys.info(cell.name), keys.planner_job(cell.name)]
    config = make_config(hub=False, connect=[endpoint(cell.port)])
    try:
        client.wait_line("attempt 1", timeout_s=60)
        with open_session(config) as session:
            for payload in garbage:
                for key in topics:
                    session.put(key, payload)
                for key in queries:
                    for reply in session.get(key, payload=payload, timeout=2.0):
                        assert reply.ok is None or isinstance(reply.ok, zenoh.Sample)
        code, summary = client.finish(timeout_s=120)
    finally:
        client.kill()
    assert code == 0, f"{client.seen}\n{cell.log_tail()}"
    assert summary is not None and summary["success"]
    logs = cell.log_tail(200)
    assert "malformed" in logs or "dropping" in logs or "refusing" in logs, logs
