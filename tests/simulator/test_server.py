"""Integration test of touchpath.simulator.server: `touchpath sim` answers a trajectory over
Zenoh."""

from __future__ import annotations

import contextlib
import os
import queue
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from touchpath.bridge.conformance import run_checks
from touchpath.bridge.node import REASON_NO_PLANNER
from touchpath.protocol import keys
from touchpath.protocol.codec import decode, encode
from touchpath.protocol.liveliness import PeerWatcher, Presence
from touchpath.protocol.messages import ExecutorInfo, ExecutorState, Result, Trajectory
from touchpath.protocol.node_loop import query_one, reliable_publisher
from touchpath.protocol.session import free_loopback_port, make_config, open_session
from touchpath.scenes.task import load_task
from touchpath.simulator.scene_dynamics import spline_poses

REPO = Path(__file__).resolve().parents[2]
CELL = "simtest"


def _task_trajectory(name: str) -> Trajectory:
    task = load_task(name)
    poses = spline_poses(task.control_points, 101)  # (101, 6)
    steps = np.linalg.norm(np.diff(poses[:, :3], axis=0), axis=1)
    times = np.concatenate([[0.0], np.cumsum(steps)]) / task.tcp_speed_m_s
    return Trajectory(
        trajectory_id="it-1",
        run_id="it",
        attempt=1,
        reference_quat_xyzw=task.reference_quat_xyzw,
        poses=poses,
        times=times,
        control_points=task.control_points,
        max_tcp_speed_m_s=task.tcp_speed_m_s,
        contact_force_threshold_n=task.contact_force_threshold_n,
    )


@contextlib.contextmanager
def _sim_server(port: int, *flags: str) -> Iterator[subprocess.Popen[str]]:
    """`python -m touchpath.cli sim FLAGS` in its own process group, killed at the end."""
    env = {**os.environ, "PYTHONPATH": str(REPO), "PYTHONUNBUFFERED": "1"}
    env.pop("ZENOH_CONFIG", None)
    cmd = [sys.executable, "-m", "touchpath.cli", "sim", *flags, "--port", str(port)]
    proc = subprocess.Popen(
        [*cmd, "--cell", CELL],
        cwd=REPO,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        yield proc
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=10)
        proc.communicate(timeout=10)


@pytest.mark.integration
def test_sim_server_answers_a_trajectory_from_another_process():
    """`touchpath sim` in its own process answers info and returns a contact Result."""
    port = free_loopback_port()
    flags = ["--scene", "part_extraction", "--seed", "2", "--noise", "0.1"]
    with _sim_server(port, *flags) as proc:
        config = make_config(hub=False, port=port)
        with open_session(config) as session:
            results: queue.Queue[Result] = queue.Queue()
            sub = session.declare_subscriber(
                keys.result(CELL), lambda s: results.put(decode(s.payload.to_bytes(), Result))
            )
            planner = Presence(session, CELL, "planner")
            watcher = PeerWatcher(session, CELL, "executor")
            try:
                assert watcher.wait_alive(60.0), "simulator never came alive"
                info = query_one(session, keys.info(CELL), None, ExecutorInfo, timeout_s=10.0)
                assert isinstance(info, ExecutorInfo)
                assert info.dof == 6 and info.scene == "part_extraction"
                pub = reliable_publisher(session, keys.trajectory(CELL))
                traj = _task_trajectory("part_extraction")
                result = None
                deadline = time.monotonic() + 60.0
                # Resending is safe (results are idempotent by id) and covers a first
                # publication racing the route set-up, or the executor not having heard our
                # heartbeat yet (it rejects without caching, so the same id may come again).
                while result is None and time.monotonic() < deadline:
                    pub.put(encode(traj))
                    with contextlib.suppress(queue.Empty):
                        result = results.get(timeout=5.0)
                    if result is not None and result.reason == REASON_NO_PLANNER:
                        result = None
                        time.sleep(0.1)  # a heartbeat period: nothing to wait on but time
                pub.undeclare()
            finally:
                watcher.close()
                planner.close()
                sub.undeclare()
        assert proc.poll() is None, "simulator exited early"
    assert result is not None, "no result from the simulator"
    assert result.trajectory_id == "it-1"
    assert result.outcome == "contact", result.reason
    assert result.contact is not None and result.homing == "reset"
    assert np.linalg.norm(result.contact.wrench[:3]) > 2.0
    assert proc.returncode == 0, "the server did not shut down cleanly on SIGTERM"


@pytest.mark.integration
def test_sim_server_passes_the_bridge_conformance_suite():
    """Every check of touchpath.bridge.conformance passes against `touchpath sim --realtime`
    (bare arm), the stop-during-motion rule tested, not skipped."""
    port = free_loopback_port()
    with (
        _sim_server(port, "--realtime"),
        open_session(make_config(hub=False, port=port)) as session,
    ):
        checks = run_checks(session, CELL, timeout_s=30.0)
    failed = [c for c in checks if not c.passed]
    assert not failed, failed
    assert len(checks) == 15
    fault = next(c for c in checks if c.name.startswith("a fault is not cached"))
    assert fault.detail.startswith("fault ("), fault.detail
    assert not [c for c in checks if "not tested" in c.detail], checks


@pytest.mark.integration
def test_sim_server_stops_motion_when_the_planner_heartbeat_stops():
    """A realtime motion is halted as a fault once the planner's heartbeat goes silent."""
    port = free_loopback_port()
    with (
        _sim_server(port, "--realtime", "--planner-timeout", "0.5"),
        open_session(make_config(hub=False, port=port)) as session,
    ):
        results: queue.Queue[Result] = queue.Queue()
        sub = session.declare_subscriber(
            keys.result(CELL), lambda s: results.put(decode(s.payload.to_bytes(), Result))
        )
        states: queue.Queue[ExecutorState] = queue.Queue()
        state_sub = session.declare_subscriber(
            keys.state(CELL), lambda s: states.put(decode(s.payload.to_bytes(), ExecutorState))
        )
        planner = Presence(session, CELL, "planner")
        watcher = PeerWatcher(session, CELL, "executor")
        try:
            assert watcher.wait_alive(60.0), "simulator never came alive"
            # A 4 s path (0.2 m at 0.05 m/s) from the current TCP pose.
            start = states.get(timeout=10.0).tcp_pose
            poses = np.repeat([start], 41, axis=0)
            poses[:, 1] -= np.linspace(0.0, 0.2, 41)
            traj = Trajectory(
                trajectory_id="hb-1",
                run_id="hb",
                attempt=1,
                reference_quat_xyzw=[0.0, 0.0, 0.0, 1.0],
                poses=poses,
                times=np.linspace(0.0, 4.0, 41),
                control_points=poses[[0, -1]],
                max_tcp_speed_m_s=0.1,
                contact_force_threshold_n=20.0,
            )
            pub = reliable_publisher(session, keys.trajectory(CELL))
            deadline = time.monotonic() + 30.0
            executing = False
            while not executing and time.monotonic() < deadline:
                # Sent again until it runs: it is refused (uncached) until the executor has
                # heard our heartbeat.
                pub.put(encode(traj))
                look_until = time.monotonic() + 1.0
                while not executing and time.monotonic() < look_until:
                    with contextlib.suppress(queue.Empty):
                        executing = states.get(timeout=0.5).mode == "executing"
                with contextlib.suppress(queue.Empty):
                    refused = results.get_nowait()
                    assert refused.outcome == "rejected", refused
            assert executing, "the trajectory never started"
            planner.close()  # the planner goes silent mid-motion
            result = results.get(timeout=10.0)
            while result.outcome == "rejected":  # refusals from before the heartbeat was heard
                result = results.get(timeout=10.0)
            pub.undeclare()
        finally:
            watcher.close()
            planner.close()
            state_sub.undeclare()
            sub.undeclare()
    assert result.outcome == "fault" and result.homing == "none"
    assert "heartbeat" in result.reason
    assert result.distance_m < 0.19
