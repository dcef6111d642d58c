"""`stop` preempts everything on the MuJoCo executor, planning included, and the envelope
refuses an absurd trajectory before any planning (docs/protocol.md section 6).

The executor is served by ExecutorNode in this process, the "planner" is an ExecutorClient on
a second Zenoh session over loopback, so latencies include the bus. No timing is asserted
(the machine is shared); the figures are printed (``pytest -s``).
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import ExitStack

import numpy as np
import pytest

from touchpath.bridge.envelope import DEFAULT_ENVELOPE
from touchpath.bridge.executor_client import ExecutorClient
from touchpath.bridge.node import REASON_STOPPED, ExecutorNode
from touchpath.protocol.messages import Trajectory
from touchpath.protocol.session import make_config, open_session
from touchpath.simulator.mujoco_executor import MujocoExecutor

CELL = "stoptest"


def _rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


@pytest.fixture
def served(port: int) -> Iterator[tuple[MujocoExecutor, ExecutorNode, ExecutorClient]]:
    """The bare-arm simulator (paced to the wall clock) behind a node, and a planner client."""
    executor = MujocoExecutor(None, realtime=True)
    with ExitStack() as stack:
        node_session = stack.enter_context(open_session(make_config(port=port)))
        client_session = stack.enter_context(open_session(make_config(port=port)))
        node = ExecutorNode(executor, CELL, node_session)
        stack.callback(node.close)
        node.start()
        client = ExecutorClient(client_session, CELL)
        stack.callback(client.close)
        assert client.wait_executor(10.0)
        assert node.planner.wait_alive(10.0)
        yield executor, node, client


def _largest_accepted(client: ExecutorClient, tid: str) -> Trajectory:
    """The largest trajectory the default envelope accepts: its sample count and duration,
    a gentle sway in y about the arm's current TCP pose (reachable all along)."""
    env = DEFAULT_ENVELOPE
    start = np.asarray(client.latest_state().tcp_pose)
    t = np.linspace(0.0, env.max_duration_s, env.max_samples)
    poses = np.repeat(start[None, :], len(t), axis=0)
    poses[:, 1] += 0.05 * np.sin(2 * np.pi * t / 8.0)  # peak 0.04 m/s
    return Trajectory(
        trajectory_id=tid,
        run_id="stop",
        attempt=1,
        reference_quat_xyzw=[0.0, 0.0, 0.0, 1.0],
        poses=poses,
        times=t,
        control_points=poses[[0, -1]],
        max_tcp_speed_m_s=0.1,
        contact_force_threshold_n=20.0,
    )


def _wait_busy(node: ExecutorNode, timeout_s: float = 5.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not node.busy:
        assert time.monotonic() < deadline, "the trajectory never reached the node"
        time.sleep(0.001)


def test_stop_during_planning_of_the_largest_trajectory_ends_it_at_once(
    served: tuple[MujocoExecutor, ExecutorNode, ExecutorClient],
) -> None:
    """Stop while the largest accepted trajectory is being planned: fault 'stopped by
    command', the follow loop never started, nothing moved."""
    executor, node, client = served
    traj = _largest_accepted(client, "stop-plan")
    t0 = time.perf_counter()
    assert client.check(traj, timeout_s=60.0).ok  # a dry run plans it all: how long stop saves
    plan_s = time.perf_counter() - t0
    q_before = np.asarray(client.latest_state().joint_positions)
    client.send(traj)
    _wait_busy(node)
    sent = time.perf_counter()
    reply = client.command("stop")
    replied = time.perf_counter()
    result = client.wait_result("stop-plan", 10.0)
    got = time.perf_counter()
    print(
        f"\nstop during planning of {len(traj.poses)} samples / {traj.times[-1]:.0f} s "
        f"(a full plan takes {plan_s:.3f} s): reply {1e3 * (replied - sent):.1f} ms, "
        f"Result {1e3 * (got - sent):.1f} ms"
    )
    assert reply.ok
    assert result.outcome == "fault" and result.reason == REASON_STOPPED
    assert result.distance_m == 0.0
    assert executor.last_timing == {}, "the follow loop ran"
    np.testing.assert_allclose(result.final_joint_positions, q_before, atol=1e-9)


def test_stop_during_motion_of_the_largest_trajectory(
    served: tuple[MujocoExecutor, ExecutorNode, ExecutorClient],
) -> None:
    """Stop while the largest accepted trajectory moves: fault at once, mode 'stopped'."""
    _executor, _node, client = served
    traj = _largest_accepted(client, "stop-motion")
    client.send(traj)
    client.wait_state(lambda s: s.mode == "executing" and s.progress > 0.001, 60.0)
    sent = time.perf_counter()
    reply = client.command("stop")
    replied = time.perf_counter()
    state = client.wait_state(lambda s: s.mode == "stopped", 10.0)
    stopped = time.perf_counter()
    result = client.wait_result("stop-motion", 10.0)
    got = time.perf_counter()
    print(
        f"\nstop during motion: reply {1e3 * (replied - sent):.1f} ms, state 'stopped' "
        f"{1e3 * (stopped - sent):.1f} ms, Result {1e3 * (got - sent):.1f} ms"
    )
    assert reply.ok and state.mode == "stopped"
    assert result.outcome == "fault" and result.reason == REASON_STOPPED


def test_a_10000_s_trajectory_is_rejected_before_planning(
    served: tuple[MujocoExecutor, ExecutorNode, ExecutorClient],
) -> None:
    """A 2-sample trajectory lasting 10,000 s (once +2 GB and 24 s of planning) is rejected by
    the envelope with its reason, without planning and without memory growth."""
    executor, _node, client = served
    start = client.latest_state().tcp_pose
    end = [start[0], start[1] + 0.01, *start[2:]]
    traj = Trajectory(
        trajectory_id="stop-long",
        run_id="stop",
        attempt=1,
        reference_quat_xyzw=[0.0, 0.0, 0.0, 1.0],
        poses=[start, end],
        times=[0.0, 10_000.0],
        control_points=[start, end],
        max_tcp_speed_m_s=0.1,
        contact_force_threshold_n=2.0,
    )
    rss0 = _rss_mb()
    t0 = time.perf_counter()
    result = client.run(traj, timeout_s=10.0)
    took = time.perf_counter() - t0
    check = client.check(traj)
    growth = _rss_mb() - rss0
    print(f"\n10,000 s trajectory: rejected in {1e3 * took:.1f} ms, RSS growth {growth:.1f} MB")
    assert result.outcome == "rejected" and "envelope" in result.reason, result.reason
    assert not check.ok and check.reason_kind == "invalid"
    assert executor.last_timing == {}, "the executor planned it"
    assert growth < 50.0
