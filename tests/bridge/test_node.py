"""ExecutorNode serving the kinematic mock over a real Zenoh loopback session."""

from __future__ import annotations

import time
from collections.abc import Callable

import pytest

from touchpath.bridge.executor_client import ExecutorClient
from touchpath.bridge.mock import Box, KinematicMockExecutor
from touchpath.bridge.node import (
    REASON_BUSY,
    REASON_HEARTBEAT,
    REASON_NO_PLANNER,
    REASON_SHUTDOWN,
    REASON_STOPPED,
    CellTakenError,
    ExecutorNode,
    describe_executors,
)
from touchpath.protocol import CommandReply, ExecutorInfo, encode, keys
from touchpath.protocol.examples import straight_trajectory
from touchpath.protocol.liveliness import Presence
from touchpath.protocol.node_loop import query_one
from touchpath.protocol.session import make_config, open_session

WALL = Box(lower=(0.45, -0.5, 0.0), upper=(0.6, 0.5, 1.0))

Serve = Callable[..., tuple[ExecutorNode, ExecutorClient]]


def test_trajectory_in_result_out_with_matching_id(serve: Serve) -> None:
    """A trajectory yields exactly one result with the same trajectory, run and attempt."""
    _node, client = serve(KinematicMockExecutor(boxes=[WALL]))
    traj = straight_trajectory(trajectory_id="t-contact")
    result = client.run(traj)
    assert (result.trajectory_id, result.run_id, result.attempt) == ("t-contact", "run1", 1)
    assert result.outcome == "contact"
    assert result.sender == "executor"


def test_duplicate_trajectory_id_republishes_cached_result_without_moving(serve: Serve) -> None:
    """Resending a finished trajectory id gives the same result and no new motion."""
    mock = KinematicMockExecutor()
    _node, client = serve(mock)
    traj = straight_trajectory(trajectory_id="t-dup")
    first = client.run(traj)
    second = client.run(traj)
    assert mock.executions == 1
    body = {"msg_id", "seq", "stamp_ns"}
    assert first.model_dump(exclude=body) == second.model_dump(exclude=body)
    assert second.seq > first.seq


def test_trajectory_while_busy_is_rejected_with_reason_busy(serve: Serve) -> None:
    """A second trajectory during an execution is rejected 'busy'; the first completes."""
    mock = KinematicMockExecutor(time_scale=1.0)
    _node, client = serve(mock)
    slow = straight_trajectory(trajectory_id="t-slow", speed_m_s=0.1)  # 1 s
    client.send(slow)
    client.wait_state(lambda s: s.mode == "executing", 5.0)
    other = client.run(straight_trajectory(trajectory_id="t-other"), timeout_s=5.0)
    assert other.outcome == "rejected" and other.reason == REASON_BUSY
    assert client.wait_result("t-slow", 5.0).outcome == "reached"
    # Busy rejections are not cached: once idle the same id runs.
    assert client.run(straight_trajectory(trajectory_id="t-other")).outcome == "reached"


def test_watchdog_faults_when_planner_heartbeat_stops(serve: Serve) -> None:
    """Planner heartbeat silent (token kept, as a frozen process) -> stop, outcome fault."""
    mock = KinematicMockExecutor(time_scale=1.0)
    node, client = serve(mock, planner_timeout_s=0.3)
    traj = straight_trajectory(trajectory_id="t-watchdog", speed_m_s=0.05)  # 2 s
    client.send(traj)
    client.wait_state(lambda s: s.mode == "executing", 5.0)
    assert client.presence is not None
    client.presence.stop_heartbeat()
    result = client.wait_result("t-watchdog", 3.0)
    assert result.outcome == "fault" and result.reason == REASON_HEARTBEAT
    assert result.distance_m < 0.09  # stopped well before the 0.1 m goal
    assert node.planner.present  # the token stayed: the heartbeat alone caught it
    assert mock.state().mode == "stopped"
    assert node.published[-1].trajectory_id == "t-watchdog"


def test_watchdog_faults_at_once_when_planner_goes(serve: Serve) -> None:
    """Planner token withdrawn during execution -> fault without waiting for the timeout."""
    mock = KinematicMockExecutor(time_scale=1.0)
    _node, client = serve(mock, planner_timeout_s=5.0)
    client.send(straight_trajectory(trajectory_id="t-gone", speed_m_s=0.05))  # 2 s
    client.wait_state(lambda s: s.mode == "executing", 5.0)
    assert client.presence is not None
    client.presence.close()
    result = client.wait_result("t-gone", 1.5)
    assert result.outcome == "fault" and result.reason == REASON_HEARTBEAT


def test_trajectory_waits_briefly_for_a_planner_not_yet_heard(serve: Serve) -> None:
    """A trajectory that arrives just before the planner's first heartbeat still runs."""
    mock = KinematicMockExecutor()
    _node, client = serve(mock, heartbeat=False)
    client.send(straight_trajectory(trajectory_id="t-early"))
    with Presence(client.session, "test", "planner"):
        assert client.wait_result("t-early").outcome == "reached"


def test_without_require_planner_unwatched_trajectories_run(serve: Serve) -> None:
    """require_planner=False and no planner at all: trajectories run, no watchdog fault."""
    mock = KinematicMockExecutor()
    _node, client = serve(mock, heartbeat=False, require_planner=False)
    assert client.run(straight_trajectory(trajectory_id="t-manual")).outcome == "reached"


def test_no_planner_heartbeat_means_no_motion(serve: Serve) -> None:
    """Without any planner heartbeat the node rejects trajectories and nothing moves."""
    mock = KinematicMockExecutor()
    _node, client = serve(mock, heartbeat=False)
    result = client.run(straight_trajectory(trajectory_id="t-orphan"))
    assert result.outcome == "rejected" and result.reason == REASON_NO_PLANNER
    assert mock.executions == 0


@pytest.mark.parametrize(
    "payload",
    [
        b"",
        b"\xff\x00garbage",
        encode(ExecutorInfo(robot="x", dof=1, joint_limits=[[0, 1]], max_tcp_speed_m_s=1.0)),
    ],
)
def test_malformed_trajectory_payload_is_ignored_and_node_keeps_serving(
    serve: Serve, payload: bytes
) -> None:
    """Junk or a wrong message kind on the trajectory key is dropped; service continues."""
    mock = KinematicMockExecutor()
    node, client = serve(mock)
    client.send_raw(payload)
    result = client.run(straight_trajectory(trajectory_id="t-after-junk"))
    assert result.outcome == "reached"
    assert mock.executions == 1
    assert [r.trajectory_id for r in node.published] == ["t-after-junk"]


def test_info_and_commands_are_answered(serve: Serve) -> None:
    """info answers the executor's description; reset_scene, home and stop reply ok."""
    _node, client = serve(KinematicMockExecutor(scene="box"))
    info = client.info()
    assert info.robot == "kinematic-mock" and info.dof == 6 and info.scene == "box"
    reply = client.command("reset_scene", command_id="c-1", scene="wall", seed=4)
    assert reply.ok and reply.command_id == "c-1"
    assert client.info().scene == "wall"
    assert client.command("home").ok
    assert client.command("stop").ok


def test_stop_command_ends_execution_with_fault(serve: Serve) -> None:
    """A stop command during motion ends it with outcome fault, reason naming the stop."""
    _node, client = serve(KinematicMockExecutor(time_scale=1.0))
    client.send(straight_trajectory(trajectory_id="t-stop", speed_m_s=0.05))
    client.wait_state(lambda s: s.mode == "executing", 5.0)
    assert client.command("stop").ok
    result = client.wait_result("t-stop", 3.0)
    assert result.outcome == "fault" and "stop" in result.reason


def test_state_streams_at_about_50_hz(serve: Serve) -> None:
    """The node publishes ExecutorState continuously (tens per second)."""
    _node, client = serve(KinematicMockExecutor())
    first = client.latest_state().seq
    client.wait_state(lambda s: s.seq >= first + 10, 2.0)


def test_malformed_command_query_gets_an_error_reply_naming_the_problem(serve: Serve) -> None:
    """A command query with junk or no payload is answered with a reply error, not silence."""
    _node, client = serve(KinematicMockExecutor())
    with pytest.raises(TimeoutError, match="Command payload"):
        query_one(client.session, keys.command("test"), None, CommandReply, 2.0)
    replies = list(client.session.get(keys.command("test"), payload=b"\xc1junk", timeout=2.0))
    assert len(replies) == 1 and replies[0].err is not None
    assert b"msgpack" in replies[0].err.payload.to_bytes()
    assert client.info().robot == "kinematic-mock"


def test_close_during_execution_ends_it_with_fault_and_returns(serve: Serve) -> None:
    """Closing the node mid-trajectory halts it, publishes a fault result, and returns."""
    mock = KinematicMockExecutor(time_scale=1.0)
    node, client = serve(mock)
    client.send(straight_trajectory(trajectory_id="t-shutdown", speed_m_s=0.05))  # 2 s
    client.wait_state(lambda s: s.mode == "executing", 5.0)
    t0 = time.monotonic()
    node.close()
    assert time.monotonic() - t0 < 2.0
    assert node.published[-1].outcome == "fault"
    assert node.published[-1].reason == REASON_SHUTDOWN


def test_a_fault_is_not_cached_and_the_same_id_runs_after_home(serve: Serve) -> None:
    """Stop (and watchdog) faults are not remembered: after `home`, the resend runs."""
    mock = KinematicMockExecutor(time_scale=1.0)
    node, client = serve(mock, planner_timeout_s=0.3)
    traj = straight_trajectory(trajectory_id="t-fault", speed_m_s=0.05)  # 2 s
    client.send(traj)
    client.wait_state(lambda s: s.mode == "executing", 5.0)
    assert client.command("stop").ok
    assert client.wait_result("t-fault", 3.0).outcome == "fault"
    assert mock.state().mode == "stopped"
    assert client.command("home").ok
    assert mock.state().mode == "idle"
    mock.time_scale = 0.0
    again = client.run(traj, timeout_s=5.0)
    assert again.outcome == "reached", again.reason
    assert mock.executions == 2
    # A watchdog fault is not cached either.
    mock.time_scale = 1.0
    watched = straight_trajectory(trajectory_id="t-watched", speed_m_s=0.05)
    client.send(watched)
    client.wait_state(lambda s: s.mode == "executing", 5.0)
    assert client.presence is not None
    client.presence.stop_heartbeat()
    assert client.wait_result("t-watched", 3.0).reason == REASON_HEARTBEAT
    client.presence = Presence(client.session, "test", "planner")
    assert node.planner.wait_alive(5.0)
    assert client.command("home").ok
    mock.time_scale = 0.0
    assert client.run(watched, timeout_s=5.0).outcome == "reached"
    assert mock.executions == 4
    # A result that did end the trajectory is still cached: no third motion.
    assert client.run(watched, timeout_s=5.0).outcome == "reached"
    assert mock.executions == 4


def test_a_second_executor_on_a_cell_refuses_to_start_and_names_the_first(
    serve: Serve, port: int
) -> None:
    """ExecutorNode.start raises CellTakenError naming the cell and the executor already
    there, before declaring anything; the first one keeps serving alone."""
    _node, client = serve(KinematicMockExecutor(scene="first"))
    with open_session(make_config(port=port)) as session:
        second = ExecutorNode(KinematicMockExecutor(scene="second"), "test", session)
        t0 = time.monotonic()
        with pytest.raises(CellTakenError, match="cell 'test' already has an executor") as err:
            second.start()
        took = time.monotonic() - t0
        second.close()  # nothing to close: it never started
    assert "robot kinematic-mock" in str(err.value) and "scene first" in str(err.value)
    assert took < 1.0, took
    replies = describe_executors(client.session, "test")
    assert len(replies) == 1 and "scene first" in replies[0]
    assert client.run(straight_trajectory(trajectory_id="t-alone")).outcome == "reached"


class _SlowHome(KinematicMockExecutor):
    """A backend whose ``home`` takes up to 5 s and halts, like the mock's retrace, on stop."""

    def home(self) -> None:
        self._halt.clear()
        with self._lock:
            self._mode = "homing"
        halted = self._halt.wait(5.0)
        with self._lock:
            self._mode = "stopped" if halted else "idle"


def test_home_interrupted_by_stop_is_answered_not_ok(serve: Serve) -> None:
    """A stop during homing leaves the arm short of home: the home reply is ok false with
    the reason, the stop's own reply is ok, and the next home (uninterrupted) is ok."""
    import threading

    _node, client = serve(_SlowHome())
    replies: list[CommandReply] = []
    homing = threading.Thread(target=lambda: replies.append(client.command("home", 10.0)))
    homing.start()
    client.wait_state(lambda s: s.mode == "homing", 5.0)
    assert client.command("stop", 5.0).ok
    homing.join(10.0)
    assert replies and not replies[0].ok, replies
    assert replies[0].reason == f"home interrupted: {REASON_STOPPED}"
    assert client.wait_state(lambda s: s.mode == "stopped", 5.0).mode == "stopped"
    again = client.command("home", 10.0)
    assert again.ok and again.reason == "", again


class _Brittle(KinematicMockExecutor):
    """A backend that, while ``broken``, fails in execute and in state() alike."""

    broken = False

    def execute(self, traj, should_stop):  # type: ignore[no-untyped-def]
        if self.broken:
            raise RuntimeError("vendor API lost")
        return super().execute(traj, should_stop)

    def state(self):  # type: ignore[no-untyped-def]
        if self.broken:
            raise ValueError("non-finite reading")
        return super().state()


def test_a_backend_failing_in_execute_and_state_gets_a_fault_and_the_node_serves_on(
    serve: Serve,
) -> None:
    """The worker survives a backend whose execute and state() both raise: a fault Result
    with the last joints read goes out, and once the backend recovers the next runs."""
    mock = _Brittle()
    _node, client = serve(mock)
    before = client.latest_state().joint_positions
    mock.broken = True
    failed = client.run(straight_trajectory(trajectory_id="t-brittle"), timeout_s=5.0)
    assert failed.outcome == "fault" and "executor error" in failed.reason, failed
    assert failed.final_joint_positions == before
    mock.broken = False
    again = client.run(straight_trajectory(trajectory_id="t-after"), timeout_s=5.0)
    assert again.outcome == "reached", again


class _StoppedAsHomeEnds(KinematicMockExecutor):
    """A backend whose home completes (idle, at home) just as a stop is recorded."""

    node: ExecutorNode | None = None

    def home(self) -> None:
        super().home()
        assert self.node is not None and self.node._current is not None
        self.node._current.stop_reason = REASON_STOPPED  # what the stop command sets


def test_a_stop_that_lands_as_homing_ends_leaves_home_ok(serve: Serve) -> None:
    """The arm reached home and is idle when the stop is recorded: the home reply is ok
    (the stop changed nothing), not 'interrupted'."""
    mock = _StoppedAsHomeEnds()
    node, client = serve(mock)
    mock.node = node
    reply = client.command("home", 5.0)
    assert reply.ok and reply.reason == "", reply
    assert client.latest_state().mode == "idle"
