"""The planner's Zenoh link keeps bounded memory whatever arrives on the result key."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import zenoh

from touchpath.planner.zlink import MAX_EXPECTED, MAX_RESULTS, ZenohExecutorLink
from touchpath.protocol import keys
from touchpath.protocol.codec import encode
from touchpath.protocol.messages import Result, Trajectory
from touchpath.protocol.node_loop import reliable_publisher
from touchpath.protocol.session import free_loopback_port, make_config, open_session

pytestmark = pytest.mark.timeout(60)


def _trajectory(tid: str) -> Trajectory:
    return Trajectory(
        trajectory_id=tid,
        run_id="run",
        attempt=1,
        reference_quat_xyzw=[0.0, 0.0, 0.0, 1.0],
        poses=[[0.4, 0.0, 0.3, 0.0, 0.0, 0.0], [0.41, 0.0, 0.3, 0.0, 0.0, 0.0]],
        times=[0.0, 1.0],
        control_points=[[0.4, 0.0, 0.3, 0.0, 0.0, 0.0], [0.41, 0.0, 0.3, 0.0, 0.0, 0.0]],
        max_tcp_speed_m_s=0.1,
        contact_force_threshold_n=2.0,
    )


def _result(tid: str, distance_m: float = 0.01) -> Result:
    return Result(
        trajectory_id=tid,
        run_id="run",
        attempt=1,
        outcome="reached",
        distance_m=distance_m,
        final_joint_positions=[0.0] * 6,
        homing="none",
    )


@pytest.fixture
def session() -> Iterator[zenoh.Session]:
    """A loopback session of its own (what it publishes reaches its own subscribers)."""
    with open_session(make_config(port=free_loopback_port())) as s:
        yield s


def test_forged_results_are_dropped_without_being_kept(session: zenoh.Session) -> None:
    """100 results for trajectory ids the link never sent are counted and dropped; the one
    it waits for, published after them on the same key, still arrives."""
    cell = f"zl{free_loopback_port()}"
    link = ZenohExecutorLink(session, cell)
    publisher = reliable_publisher(session, keys.result(cell))
    try:
        link.send_trajectory(_trajectory("run-a001"))
        for k in range(100):
            publisher.put(encode(_result(f"forged-{k:03d}")))
        publisher.put(encode(_result("run-a001")))  # same publisher: delivered after them
        got = link.wait_result("run-a001", timeout_s=10.0)
        assert got is not None and got.trajectory_id == "run-a001"
        assert link.unexpected == 100
        assert link.cached_results == 1
    finally:
        publisher.undeclare()
        link.close()


def test_results_kept_are_bounded_and_the_first_per_id_wins(session: zenoh.Session) -> None:
    """Of 100 answered trajectories only the newest MAX_RESULTS results are held; a second
    result for an id does not replace the first."""
    link = ZenohExecutorLink(session, f"zl{free_loopback_port()}")
    try:
        ids = [f"run-a{k:03d}" for k in range(100)]
        for tid in ids:
            link.send_trajectory(_trajectory(tid))
            assert link.file_result(_result(tid))
        assert link.cached_results == MAX_RESULTS
        assert link.wait_result(ids[0], timeout_s=0.0) is None  # the oldest went first
        newest = link.wait_result(ids[-1], timeout_s=0.0)
        assert newest is not None and newest.distance_m == 0.01
        link.file_result(_result(ids[-1], distance_m=5.0))  # a resend of the same id
        again = link.wait_result(ids[-1], timeout_s=0.0)
        assert again is not None and again.distance_m == 0.01
        assert link.cached_results == MAX_RESULTS
    finally:
        link.close()


def test_expected_ids_are_bounded(session: zenoh.Session) -> None:
    """The link accepts results only for its last MAX_EXPECTED trajectory ids."""
    link = ZenohExecutorLink(session, f"zl{free_loopback_port()}")
    try:
        ids = [f"run-a{k:04d}" for k in range(MAX_EXPECTED + 50)]
        for tid in ids:
            link.send_trajectory(_trajectory(tid))
        assert not link.file_result(_result(ids[0]))  # long forgotten
        assert link.file_result(_result(ids[-MAX_EXPECTED]))  # the oldest still expected
        assert link.unexpected == 1
    finally:
        link.close()
