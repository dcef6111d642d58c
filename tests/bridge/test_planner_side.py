"""The planner's side of the executor contract, against a real ExecutorNode over Zenoh:
it homes the arm before resending after a fault, and it refuses to send to a cell with two
executors (docs/protocol.md sections 6-8)."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from contextlib import ExitStack
from pathlib import Path

import numpy as np
import pytest

from touchpath.bridge.executor_client import ExecutorClient
from touchpath.bridge.mock import KinematicMockExecutor
from touchpath.bridge.node import ExecutorNode
from touchpath.planner.remote import ExecutorConflictError, RemoteFollower
from touchpath.planner.store import RunStore
from touchpath.planner.zlink import ZenohExecutorLink, executor_census
from touchpath.protocol.messages import Result, Trajectory
from touchpath.protocol.session import make_config, open_session

CELL = "side"
StartCell = Callable[..., tuple[ExecutorNode, ZenohExecutorLink]]


class RealArmMock(KinematicMockExecutor):
    """The kinematic mock as a real arm behaves: it never jumps, so a trajectory whose first
    pose is away from the current TCP is rejected (docs/protocol.md section 6)."""

    def __init__(self, **kw: object) -> None:
        super().__init__(**kw)  # type: ignore[arg-type]
        self.homes = 0
        self.moved_first = False

    def execute(self, traj: Trajectory, should_stop: Callable[[], bool]) -> Result:
        here = np.asarray(self.state().tcp_pose[:3])
        away = float(np.linalg.norm(np.asarray(traj.poses[0][:3]) - here))
        if self.moved_first and away > 0.005:
            reason = f"first pose is {away:.3f} m from the current TCP"
            return Result.ending(
                traj, "rejected", reason=reason, final_joint_positions=[0.0] * 6, homing="none"
            )
        self.moved_first = True
        return super().execute(traj, should_stop)

    def home(self) -> None:
        self.homes += 1
        super().home()


@pytest.fixture
def cell(port: int) -> Iterator[StartCell]:
    """``cell(executor, **node_options)``: an ExecutorNode and the planner's Zenoh link with a
    planner presence, on the test port; everything closed at the end."""
    with ExitStack() as stack:

        def start(
            executor: KinematicMockExecutor, **options: object
        ) -> tuple[ExecutorNode, ZenohExecutorLink]:
            node_session = stack.enter_context(open_session(make_config(port=port)))
            planner_session = stack.enter_context(open_session(make_config(port=port)))
            node = ExecutorNode(executor, CELL, node_session, **options)  # type: ignore[arg-type]
            node.start()
            stack.callback(node.close)
            link = ZenohExecutorLink(planner_session, CELL)
            stack.callback(link.close)
            client = ExecutorClient(planner_session, CELL, sender="planner")  # presence
            stack.callback(client.close)
            assert client.wait_executor(10.0)
            assert node.planner.wait_alive(10.0)
            return node, link

        yield start


def _follower(link: ZenohExecutorLink, store: RunStore, events: list[str]) -> RemoteFollower:
    return RemoteFollower(
        link=link,
        store=store,
        run_id="run1",
        reference_quat_xyzw=[0.0, 0.0, 0.0, 1.0],
        tcp_speed_m_s=0.05,
        contact_force_threshold_n=2.0,
        scene=None,
        notify=lambda kind, message, attempt: events.append(f"{kind}: {message}"),
        stop=threading.Event(),
    )


def _store(tmp_path: Path) -> RunStore:
    store = RunStore(f"{tmp_path}/store.sqlite3")
    store.create_run(
        "run1",
        cell=CELL,
        task="t",
        method="proposed",
        seed=0,
        noise_sigma=0.0,
        max_attempts=5,
        job={},
    )
    return store


X_STRAIGHT = np.array(
    [[0.4, 0.0, 0.3, 0, 0, 0], [0.45, 0.0, 0.3, 0, 0, 0], [0.5, 0.0, 0.3, 0, 0, 0]]
)


def test_after_a_fault_the_planner_homes_then_resends_the_same_id(
    cell: StartCell, tmp_path: Path
) -> None:
    """A stop mid-path faults the attempt; the follower sends `home`, waits for its reply and
    resends the same trajectory id, which the executor runs (a real arm would refuse a resend
    from where it stopped)."""
    arm = RealArmMock(time_scale=1.0)
    node, link = cell(arm)
    store = _store(tmp_path)
    events: list[str] = []
    follower = _follower(link, store, events)

    def stop_mid_path() -> None:
        deadline = time.monotonic() + 10
        while arm.state().mode != "executing" and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(0.3)
        arm.stop()

    threading.Thread(target=stop_mid_path, daemon=True).start()
    outcome = follower.follow(X_STRAIGHT, 1)
    assert outcome.reached, events
    assert arm.homes == 1, events
    assert arm.executions == 2
    outcomes = [r.outcome for r in node.published]
    assert outcomes == ["fault", "reached"], outcomes
    assert {r.trajectory_id for r in node.published} == {"run1-a001"}
    assert any("homing the arm before resending (fault" in e for e in events), events
    store.close()


def test_the_planner_refuses_to_send_to_a_cell_with_two_executors(
    cell: StartCell, port: int
) -> None:
    """Two executors on a cell (the second started with the check turned off): the link
    sends nothing and its error names both."""
    first = KinematicMockExecutor(scene="first")
    _node, link = cell(first)
    with open_session(make_config(port=port)) as session:
        second = KinematicMockExecutor(scene="second")
        with ExecutorNode(second, CELL, session, exclusive=False, require_planner=False):
            deadline = time.monotonic() + 5
            while len(executor_census(link.session, CELL)) < 2 and time.monotonic() < deadline:
                time.sleep(0.05)
            traj = Trajectory.model_validate(
                {
                    "trajectory_id": "t-two",
                    "run_id": "r",
                    "attempt": 1,
                    "reference_quat_xyzw": [0, 0, 0, 1],
                    "poses": X_STRAIGHT.tolist(),
                    "times": [0.0, 1.0, 2.0],
                    "control_points": X_STRAIGHT.tolist(),
                    "max_tcp_speed_m_s": 0.1,
                    "contact_force_threshold_n": 2.0,
                }
            )
            t0 = time.monotonic()
            with pytest.raises(ExecutorConflictError, match="has 2 executors") as err:
                link.send_trajectory(traj)
            took = time.monotonic() - t0
            time.sleep(0.2)
    text = str(err.value)
    assert "scene first" in text and "scene second" in text, text
    assert first.executions == 0 and second.executions == 0
    assert took < 1.0, took
