"""The planner's link to a cell's executor over Zenoh (implements ``ExecutorLink``).

Results arrive on Zenoh's threads; the callback only decodes and files them by trajectory id
under a condition variable, and ``wait_result`` runs on the planner's worker thread. Malformed
results are logged with the reason and dropped; the run goes on.
"""

from __future__ import annotations

import logging
import threading
import time

import zenoh

from protocol import keys
from protocol.codec import decode
from protocol.errors import ProtocolError
from protocol.liveliness import PeerWatcher
from protocol.messages import Command, CommandReply, ExecutorInfo, Result, Trajectory
from protocol.node import Outbox, Sequencer, query_one, reliable_publisher

log = logging.getLogger(__name__)


class ZenohExecutorLink:
    """Trajectories out, results in, presence and queries, for one cell."""

    def __init__(self, session: zenoh.Session, cell: str, sender: str = "planner") -> None:
        self.session = session
        self.cell = cell
        sequencer = Sequencer(sender)
        self._out = Outbox(reliable_publisher(session, keys.trajectory(cell)), sequencer)
        self._results: dict[str, Result] = {}
        self._cond = threading.Condition()
        self.malformed = 0
        """Result payloads dropped because they did not decode."""
        self.watcher = PeerWatcher(session, cell, "executor")
        self._sub = session.declare_subscriber(keys.result(cell), self._on_result)

    def _on_result(self, sample: zenoh.Sample) -> None:
        try:
            result = decode(sample.payload.to_bytes(), Result)
        except ProtocolError as exc:
            self.malformed += 1
            log.warning("ignoring malformed result on %s: %s", sample.key_expr, exc)
            return
        with self._cond:
            # First result per id wins: results are idempotent by trajectory id.
            self._results.setdefault(result.trajectory_id, result)
            self._cond.notify_all()

    def send_trajectory(self, trajectory: Trajectory) -> None:
        """Publish ``trajectory`` (reliable, blocking under congestion)."""
        self._out.put(trajectory)

    def wait_result(self, trajectory_id: str, timeout_s: float) -> Result | None:
        """The result for ``trajectory_id`` if it arrives within ``timeout_s`` s, else None."""
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while trajectory_id not in self._results:
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self._cond.wait(left)
            return self._results[trajectory_id]

    def forget(self, trajectory_id: str) -> None:
        """Drop the result received for ``trajectory_id`` (before re-sending it)."""
        with self._cond:
            self._results.pop(trajectory_id, None)

    def executor_status(self) -> str:
        """``present``, ``gone`` (no liveliness token) or ``silent`` (no recent heartbeat)."""
        if not self.watcher.present:
            return "gone"
        return "present" if self.watcher.beating else "silent"

    def command(self, command: Command, timeout_s: float) -> CommandReply | None:
        """Send ``command`` to the executor's command queryable; None without an answer."""
        try:
            reply = query_one(
                self.session, keys.command(self.cell), command, CommandReply, timeout_s
            )
        except TimeoutError:
            return None
        assert isinstance(reply, CommandReply)
        return reply

    def info(self, timeout_s: float) -> ExecutorInfo | None:
        """The executor's ExecutorInfo, or None without an answer within ``timeout_s``."""
        try:
            info = query_one(self.session, keys.info(self.cell), None, ExecutorInfo, timeout_s)
        except TimeoutError:
            return None
        assert isinstance(info, ExecutorInfo)
        return info

    def close(self) -> None:
        """Undeclare the subscriber, the publisher and the watcher."""
        self._sub.undeclare()
        self._out.close()
        self.watcher.close()
