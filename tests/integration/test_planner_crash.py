"""A planner crash during motion loses nothing (issue #11 item 2), with real processes.

`touchpath sim --realtime` (an attempt lasts seconds) and `touchpath planner` on loopback. Five
times, a run of the same seed is started and the planner is killed with SIGKILL while the arm
is moving, at a random moment (a random attempt of the run, a random fraction of its path),
known from the executor's state stream (mode ``executing``, the attempt's trajectory id, its
progress), not from a sleep. The executor's watchdog stops the arm (fault "planner heartbeat
lost", not cached as final); a new planner is started and `touchpath run --resume RUN_ID` sends
``home`` and the same trajectory id again. Every resumed run must finish, with final control
points equal to an uninterrupted run of the same seed.
"""

from __future__ import annotations

import os
import queue
import random
import signal
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import zenoh

from touchpath.planner.store import RunStore
from touchpath.protocol import keys
from touchpath.protocol.codec import decode
from touchpath.protocol.messages import ExecutorState
from touchpath.protocol.session import endpoint, make_config, open_session

from .cell import Cell, make_cell

pytestmark = [pytest.mark.integration, pytest.mark.timeout(900)]

WALL = str(Path(__file__).parent / "data" / "wall" / "task.json")
SEED = "4"
KILLS = 5


@pytest.fixture
def cell(tmp_path: Path) -> Iterator[Cell]:
    """The simulator first (it owns the hub port), then the planner."""
    c = make_cell(tmp_path, WALL, sim_args=["--realtime"])
    try:
        c.start_sim()
        c.wait_up(roles=("executor",))
        c.start_planner()
        c.wait_up()
        yield c
    finally:
        c.stop()


class States:
    """The executor's state stream, seen from a session that never owns the hub port."""

    def __init__(self, session: zenoh.Session, cell: str) -> None:
        self.latest: queue.Queue[ExecutorState] = queue.Queue(maxsize=1000)
        self._lock = threading.Lock()

        def on_state(sample: zenoh.Sample) -> None:
            state = decode(sample.payload.to_bytes(), ExecutorState)
            with self._lock:
                if self.latest.full():
                    self.latest.get_nowait()
                self.latest.put_nowait(state)

        self._sub = session.declare_subscriber(keys.state(cell), on_state)

    def wait_moving(self, trajectory_id: str, progress: float, timeout_s: float) -> ExecutorState:
        """The first state executing ``trajectory_id`` at or past ``progress``."""
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError(f"{trajectory_id} never reached progress {progress:.2f}")
            try:
                st = self.latest.get(timeout=left)
            except queue.Empty:
                continue
            moving = st.mode == "executing" and st.trajectory_id == trajectory_id
            if moving and st.progress >= progress:
                return st

    def close(self) -> None:
        self._sub.undeclare()


def _final_points(store: Path, run_id: str) -> np.ndarray:
    with RunStore(store) as s:
        state = s.latest_state(run_id)
    assert state is not None
    return np.asarray(state["X"])


def _ends(store: Path, run_id: str) -> dict[int, float]:
    """Per attempt of a run, the share of its trajectory's time the arm moved before it
    stopped (the contact's time over the trajectory's duration; 1.0 for the goal)."""
    with RunStore(store) as s:
        duration = {t["attempt"]: float(t["times"][-1]) for t in s.trajectories(run_id)}
        results = s.results(run_id)
    ends = {}
    for r in results:
        contact = r.get("contact")
        ends[r["attempt"]] = 1.0 if not contact else contact["time_s"] / duration[r["attempt"]]
    return ends


def _run_id(seen: list[str]) -> str:
    return next(line.split()[1] for line in seen if line.endswith("accepted"))


def test_planner_killed_during_motion_resumes_to_the_same_path(cell: Cell) -> None:
    """Five SIGKILLs of the planner during motion at random moments, each followed by a new
    planner and --resume: 5/5 finish with the control points of the uninterrupted run."""
    reference = cell.client(WALL, "--json", "--seed", SEED)
    code, ref = reference.finish(timeout_s=180)
    assert code == 0 and ref is not None, f"{reference.seen}\n{cell.log_tail()}"
    X_ref = _final_points(cell.store, ref["run_id"])
    attempts = int(ref["attempts"])
    ends = _ends(cell.store, ref["run_id"])
    rng = random.Random(11)
    finished = 0
    moments = []
    config = make_config(connect=[endpoint(cell.port)], listen=["tcp/127.0.0.1:0"])
    with open_session(config) as session:
        states = States(session, cell.name)
        try:
            for trial in range(KILLS):
                attempt = rng.randint(1, attempts)
                # Within the stretch the attempt moves before its contact (a random share of
                # it), since an attempt that stops at a contact never gets further.
                progress = rng.uniform(0.05, 0.9) * ends[attempt]
                client = cell.client(WALL, "--json", "--seed", SEED)
                try:
                    client.wait_line("accepted", timeout_s=60)
                    run_id = _run_id(client.seen)
                    tid = f"{run_id}-a{attempt:03d}"
                    st = states.wait_moving(tid, progress, timeout_s=120)
                    os.killpg(cell.services["planner"].proc.pid, signal.SIGKILL)
                    cell.services["planner"].proc.wait(10)
                    moments.append((trial, attempt, round(st.progress, 3)))
                    client.wait_line("planner gone", timeout_s=10)
                    code, _ = client.finish(timeout_s=10)
                    assert code == 4, client.seen
                finally:
                    client.kill()
                cell.start_planner()
                cell.wait_up()
                resumed = cell.client("--resume", run_id, "--json")
                try:
                    code, summary = resumed.finish(timeout_s=240)
                finally:
                    resumed.kill()
                assert code == 0, f"trial {trial}: {resumed.seen}\n{cell.log_tail()}"
                assert summary is not None and summary["run_id"] == run_id
                assert summary["success"], summary
                np.testing.assert_allclose(_final_points(cell.store, run_id), X_ref, atol=1e-9)
                finished += 1
        finally:
            states.close()
            print(
                f"\nplanner SIGKILL during motion (trial, attempt, progress): {moments}; "
                f"resumed to the reference path: {finished}/{KILLS}"
            )
    assert finished == KILLS
