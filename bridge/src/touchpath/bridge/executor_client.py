"""ExecutorClient: the planner's side of the executor keys, for tests, tools and conformance.

Sends trajectories, waits for results by trajectory id, queries ``info`` and ``command``,
keeps the latest ``ExecutorState``. With ``heartbeat=True`` it also announces itself as the
``planner`` role (token + heartbeat), which an ExecutorNode requires before it moves.
"""

from __future__ import annotations

import threading
import time
from typing import Any

import zenoh

from touchpath.protocol import keys
from touchpath.protocol.codec import decode
from touchpath.protocol.errors import ProtocolError
from touchpath.protocol.liveliness import PeerWatcher, Presence
from touchpath.protocol.messages import (
    CheckReply,
    Command,
    CommandReply,
    ExecutorInfo,
    ExecutorState,
    Result,
    Trajectory,
)
from touchpath.protocol.node_loop import Inbox, Outbox, Sequencer, query_one, reliable_publisher

EXECUTOR_ROLE = "executor"
PLANNER_ROLE = "planner"


class ExecutorClient:
    """Talk to the executor of ``cell`` over ``session`` (see module docstring)."""

    def __init__(
        self,
        session: zenoh.Session,
        cell: str,
        *,
        sender: str = "client",
        heartbeat: bool = True,
        role: str = PLANNER_ROLE,
    ) -> None:
        self.session = session
        self.cell = keys.validate_name(cell)
        self._sequencer = Sequencer(sender)
        self._results = Inbox()
        self._received: dict[str, list[Result]] = {}
        self._state: ExecutorState | None = None
        self.states_received = 0
        self._state_lock = threading.Lock()
        self._state_cv = threading.Condition(self._state_lock)
        self._result_sub = session.declare_subscriber(
            keys.result(cell), self._results.subscriber("result", Result)
        )
        self._state_sub = session.declare_subscriber(keys.state(cell), self._on_state)
        self._publisher = reliable_publisher(session, keys.trajectory(cell))
        self._matched = threading.Event()
        self._matching = self._publisher.declare_matching_listener(self._on_matching)
        if self._publisher.matching_status:
            self._matched.set()
        self._trajectories = Outbox(self._publisher, self._sequencer)
        self.executor = PeerWatcher(session, cell, EXECUTOR_ROLE)
        self.presence = Presence(session, cell, role, sender=sender) if heartbeat else None

    # --- callbacks: store only ---

    def _on_matching(self, status: zenoh.MatchingStatus) -> None:
        if status.matching:
            self._matched.set()
        else:
            self._matched.clear()

    def _on_state(self, sample: zenoh.Sample) -> None:
        try:
            state = decode(sample.payload.to_bytes(), ExecutorState)
        except ProtocolError:
            return
        with self._state_cv:
            self._state = state
            self.states_received += 1
            self._state_cv.notify_all()

    # --- API ---

    def wait_executor(self, timeout_s: float = 10.0) -> bool:
        """Wait until the executor's token and heartbeat are seen and it subscribes to
        trajectories; False on timeout."""
        deadline = time.monotonic() + timeout_s
        if not self.executor.wait_alive(timeout_s):
            return False
        return self._matched.wait(max(0.0, deadline - time.monotonic()))

    def info(self, timeout_s: float = 2.0) -> ExecutorInfo:
        """Query the executor's info."""
        msg = query_one(self.session, keys.info(self.cell), None, ExecutorInfo, timeout_s)
        assert isinstance(msg, ExecutorInfo)
        return msg

    def command(self, action: str, timeout_s: float = 10.0, **options: Any) -> CommandReply:
        """Send a Command (``home``, ``stop``, ``reset_scene``) and wait for its reply."""
        cmd = Command.model_validate({"action": action, **options})
        reply = query_one(
            self.session,
            keys.command(self.cell),
            self._sequencer.stamp(cmd),
            CommandReply,
            timeout_s,
        )
        assert isinstance(reply, CommandReply)
        return reply

    def check(self, traj: Trajectory, timeout_s: float = 10.0) -> CheckReply:
        """Ask the executor's ``check`` queryable whether ``traj`` would be accepted (dry run)."""
        reply = query_one(
            self.session, keys.check(self.cell), self._sequencer.stamp(traj), CheckReply, timeout_s
        )
        assert isinstance(reply, CheckReply)
        return reply

    def send(self, traj: Trajectory) -> Trajectory:
        """Publish a trajectory (stamped with this client's sender and seq)."""
        sent = self._trajectories.put(traj)
        assert isinstance(sent, Trajectory)
        return sent

    def send_raw(self, payload: bytes) -> None:
        """Publish arbitrary bytes on the trajectory key (robustness tests)."""
        self._publisher.put(payload)

    def wait_result(self, trajectory_id: str, timeout_s: float = 10.0) -> Result:
        """The next not yet returned Result for ``trajectory_id``; TimeoutError otherwise."""
        deadline = time.monotonic() + timeout_s
        while True:
            pending = self._received.get(trajectory_id)
            if pending:
                return pending.pop(0)
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"no result for {trajectory_id} within {timeout_s} s")
            event = self._results.get(timeout=min(left, 0.05))
            if event is not None and isinstance(event.msg, Result):
                self._received.setdefault(event.msg.trajectory_id, []).append(event.msg)

    def run(self, traj: Trajectory, timeout_s: float = 10.0) -> Result:
        """Send ``traj`` and wait for its result."""
        self.send(traj)
        return self.wait_result(traj.trajectory_id, timeout_s)

    def latest_state(self, timeout_s: float = 2.0) -> ExecutorState:
        """The most recent ExecutorState, waiting up to ``timeout_s`` for a first one."""
        with self._state_cv:
            if self._state is None:
                self._state_cv.wait_for(lambda: self._state is not None, timeout_s)
            if self._state is None:
                raise TimeoutError(f"no executor state within {timeout_s} s")
            return self._state

    def wait_state(self, predicate: Any, timeout_s: float = 5.0) -> ExecutorState:
        """Wait for a state satisfying ``predicate(state)``; TimeoutError otherwise."""
        with self._state_cv:
            ok = self._state_cv.wait_for(
                lambda: self._state is not None and predicate(self._state), timeout_s
            )
            if not ok or self._state is None:
                raise TimeoutError("no executor state matching the condition")
            return self._state

    def close(self) -> None:
        """Withdraw presence and undeclare everything."""
        if self.presence is not None:
            self.presence.close()
        self.executor.close()
        self._matching.undeclare()
        self._trajectories.close()
        self._state_sub.undeclare()
        self._result_sub.undeclare()

    def __enter__(self) -> ExecutorClient:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()
