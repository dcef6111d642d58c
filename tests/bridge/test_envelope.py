"""The executor's safety envelope (touchpath.bridge.envelope), alone and applied by ExecutorNode."""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from touchpath.bridge.envelope import Envelope, EnvelopeError, add_envelope_arguments
from touchpath.bridge.executor_client import ExecutorClient
from touchpath.bridge.mock import Box, KinematicMockExecutor
from touchpath.bridge.node import ExecutorNode
from touchpath.protocol.examples import straight_trajectory
from touchpath.protocol.messages import Trajectory

WALL = Box(lower=(0.45, -0.5, 0.0), upper=(0.6, 0.5, 1.0))

Serve = Callable[..., tuple[ExecutorNode, ExecutorClient]]


def _long(duration_s: float, tid: str = "t-long") -> Trajectory:
    """Two samples 1 cm apart lasting ``duration_s``: tiny on the wire, slow, huge to plan."""
    base = straight_trajectory(trajectory_id=tid, goal=(0.41, 0.0, 0.3), samples=2)
    return base.model_copy(update={"times": [0.0, duration_s]})


def test_violations_in_order_with_kinds() -> None:
    """Sample count and duration are 'invalid', a fast segment is 'speed'; inside passes."""
    env = Envelope(max_duration_s=10.0, max_samples=50, max_tcp_speed_m_s=0.2)
    assert env.violation(straight_trajectory(speed_m_s=0.1)) is None
    many = env.violation(straight_trajectory(samples=51))
    assert many is not None and many.kind == "invalid" and "51 samples" in many.reason
    long = env.violation(_long(10_000.0))
    assert long is not None and long.kind == "invalid" and "10000 s" in long.reason
    fast = env.violation(straight_trajectory(speed_m_s=0.3))
    assert fast is not None and fast.kind == "speed" and "0.300 m/s" in fast.reason


def test_apply_only_lowers_the_message_limits() -> None:
    """The force threshold and the speed limit become min(message, envelope)."""
    env = Envelope(max_contact_force_n=5.0, max_tcp_speed_m_s=0.2)
    high = straight_trajectory().model_copy(
        update={"contact_force_threshold_n": 1e9, "max_tcp_speed_m_s": 100.0}
    )
    applied = env.apply(high)
    assert applied.contact_force_threshold_n == 5.0 and applied.max_tcp_speed_m_s == 0.2
    low = straight_trajectory().model_copy(
        update={"contact_force_threshold_n": 1.0, "max_tcp_speed_m_s": 0.1}
    )
    assert env.apply(low) is low


def test_configuration_file_and_flags(tmp_path: Path) -> None:
    """A JSON file sets the limits, flags override it; bad values and names are refused."""
    path = tmp_path / "envelope.json"
    path.write_text(json.dumps({"max_contact_force_n": 10, "max_samples": 500}))
    parser = argparse.ArgumentParser()
    add_envelope_arguments(parser)
    env = Envelope.from_args(parser.parse_args(["--envelope", str(path), "--max-tcp-speed", "0.3"]))
    assert env == Envelope(max_contact_force_n=10.0, max_samples=500, max_tcp_speed_m_s=0.3)
    assert Envelope.from_args(parser.parse_args([])) == Envelope()
    with pytest.raises(EnvelopeError, match="max_duration_s"):
        Envelope.from_args(parser.parse_args(["--max-duration", "-1"]))
    path.write_text(json.dumps({"max_force": 10}))
    with pytest.raises(EnvelopeError, match="unknown"):
        Envelope.from_file(path)
    with pytest.raises(EnvelopeError, match="not JSON"):
        path.write_text("{")
        Envelope.from_file(path)


def test_a_1e9_newton_threshold_stops_at_the_envelope_threshold(serve: Serve) -> None:
    """A trajectory asking for a 1e9 N threshold still stops on contact at the envelope's."""
    mock = KinematicMockExecutor(boxes=[WALL])
    _node, client = serve(mock, envelope=Envelope(max_contact_force_n=5.0))
    traj = straight_trajectory(trajectory_id="t-force").model_copy(
        update={"contact_force_threshold_n": 1e9}
    )
    result = client.run(traj)
    assert result.outcome == "contact", result
    assert result.contact is not None
    force = float(np.linalg.norm(result.contact.wrench[:3]))
    print(f"contact at |f| = {force:.2f} N (envelope 5 N, message 1e9 N)")
    # The mock checks every 1 mm against a 2000 N/m spring: at most one step (2 N) over.
    assert 5.0 < force <= 7.5
    assert client.info().max_tcp_speed_m_s <= Envelope().max_tcp_speed_m_s


def test_out_of_envelope_is_rejected_before_the_backend_and_cached(serve: Serve) -> None:
    """A 10,000 s trajectory is rejected with the reason, never reaches the backend (not even
    its dry run), and its resend gets the same cached answer."""
    mock = KinematicMockExecutor()
    seen: list[str] = []
    original_check = mock.check

    def spy(traj: Trajectory):  # type: ignore[no-untyped-def]
        seen.append(traj.trajectory_id)
        return original_check(traj)

    mock.check = spy  # type: ignore[method-assign]
    _node, client = serve(mock)
    traj = _long(10_000.0)
    reply = client.check(traj)
    assert not reply.ok and reply.reason_kind == "invalid" and "envelope" in reply.reason
    result = client.run(traj)
    assert result.outcome == "rejected" and "envelope" in result.reason
    assert client.run(traj).reason == result.reason
    assert mock.executions == 0 and seen == []
    fast = straight_trajectory(trajectory_id="t-fast", speed_m_s=2.0).model_copy(
        update={"max_tcp_speed_m_s": 5.0}
    )
    speed = client.check(fast)
    assert not speed.ok and speed.reason_kind == "speed"
    assert client.run(fast).outcome == "rejected"
    assert mock.executions == 0
    # Inside the envelope, all goes on as before.
    assert client.run(straight_trajectory(trajectory_id="t-ok")).outcome == "reached"


def test_a_trajectory_in_another_frame_is_rejected_before_the_backend(serve: Serve) -> None:
    """frame 'tool' decodes (any string does) but is rejected 'invalid' naming the frame,
    by check and by execute, and the backend never moves on it."""
    assert Envelope().violation(straight_trajectory()) is None
    mock = KinematicMockExecutor()
    _node, client = serve(mock)
    tool = straight_trajectory(trajectory_id="t-tool").model_copy(update={"frame": "tool"})
    reply = client.check(tool)
    assert not reply.ok and reply.reason_kind == "invalid" and "'tool'" in reply.reason
    result = client.run(tool)
    assert result.outcome == "rejected" and "frame must be 'base'" in result.reason
    assert mock.executions == 0


def test_a_fast_tool_turn_is_rejected_before_the_backend(serve: Serve) -> None:
    """A path that turns the tool 3 rad about z in 0.1 s (30 rad/s) without moving is outside
    the default 2 rad/s envelope: 'speed', naming the rate, by check and execute, and the
    backend never moves; the same turn over 3 s passes."""
    base = straight_trajectory(trajectory_id="t-turn", goal=(0.4, 0.0, 0.3), samples=2)
    p = base.poses[0][:3]
    fast = base.model_copy(update={"poses": [[*p, 0, 0, 0], [*p, 0, 0, 3.0]], "times": [0, 0.1]})
    turn = Envelope().violation(fast)
    assert turn is not None and turn.kind == "speed" and "30.000 rad/s" in turn.reason, turn
    slow = fast.model_copy(update={"trajectory_id": "t-slow-turn", "times": [0, 3.0]})
    assert Envelope().violation(slow) is None
    mock = KinematicMockExecutor()
    _node, client = serve(mock)
    reply = client.check(fast)
    assert not reply.ok and reply.reason_kind == "speed" and "turns the tool" in reply.reason
    assert client.run(fast).outcome == "rejected" and mock.executions == 0
