"""The planner's link to a cell's executor over Zenoh (implements ``ExecutorLink``).

Results arrive on Zenoh's threads; the callback only decodes and files them by trajectory id
under a condition variable, and ``wait_result`` runs on the planner's worker thread. Malformed
results are logged with the reason and dropped; the run goes on.

Memory is bounded whatever arrives on the result key: a result is kept only for a trajectory
id this link sent (the last ``MAX_EXPECTED`` ids), at most ``MAX_RESULTS`` of them (the oldest
go first); a result for any other id (forged, or for another planner) is counted and dropped.

One executor per cell: two executors on one cell would both run every trajectory. Their
liveliness tokens share one key (Zenoh reports a key, not how many tokens hold it), so before
each trajectory the link asks ``executor/info`` of *every* queryable on the cell (replies not
merged) and refuses to send, naming each executor, when more than one answers
(:class:`~touchpath.planner.remote.ExecutorConflictError`).
"""

from __future__ import annotations

import logging
import threading
import time
from collections import OrderedDict

import zenoh

from touchpath.planner.remote import ExecutorConflictError
from touchpath.protocol import keys
from touchpath.protocol.codec import decode
from touchpath.protocol.errors import ProtocolError
from touchpath.protocol.liveliness import PeerWatcher
from touchpath.protocol.messages import (
    CheckReply,
    Command,
    CommandReply,
    ExecutorInfo,
    Result,
    Trajectory,
)
from touchpath.protocol.node_loop import (
    Outbox,
    Sequencer,
    describe_executors,
    query_one,
    reliable_publisher,
)

log = logging.getLogger(__name__)

MAX_RESULTS = 64
"""Results kept at most (one run waits on one at a time; the rest is recent history)."""
MAX_EXPECTED = 256
"""Trajectory ids sent whose result is still accepted (a run has at most a few dozen)."""
CENSUS_TIMEOUT_S = 0.25
"""Longest wait for the executors' info replies before a trajectory is sent, s (the query ends
as soon as every executor on the cell has answered: about a millisecond on loopback). Short,
because a frozen executor never answers and the wait delays noticing its silence; an executor
slower than this to answer is not counted for that send (each executor also refuses a cell
that already has one when it starts)."""


def executor_census(
    session: zenoh.Session, cell: str, timeout_s: float = CENSUS_TIMEOUT_S
) -> list[str]:
    """One line per executor answering ``executor/info`` on ``cell``
    (:func:`touchpath.protocol.node_loop.describe_executors`): more than one means the
    planner must not send."""
    return describe_executors(session, cell, timeout_s)


class ZenohExecutorLink:
    """Trajectories out, results in, presence and queries, for one cell."""

    def __init__(self, session: zenoh.Session, cell: str, sender: str = "planner") -> None:
        self.session = session
        self.cell = cell
        sequencer = Sequencer(sender)
        self._out = Outbox(reliable_publisher(session, keys.trajectory(cell)), sequencer)
        self._results: OrderedDict[str, Result] = OrderedDict()
        self._expected: OrderedDict[str, None] = OrderedDict()
        self._cond = threading.Condition()
        self.malformed = 0
        """Result payloads dropped because they did not decode."""
        self.unexpected = 0
        """Results dropped because their trajectory id was not sent by this link."""
        self.watcher = PeerWatcher(session, cell, "executor")
        self._sub = session.declare_subscriber(keys.result(cell), self._on_result)

    def _on_result(self, sample: zenoh.Sample) -> None:
        try:
            result = decode(sample.payload.to_bytes(), Result)
        except ProtocolError as exc:
            self.malformed += 1
            log.warning("ignoring malformed result on %s: %s", sample.key_expr, exc)
            return
        self.file_result(result)

    def file_result(self, result: Result) -> bool:
        """Keep ``result`` for its waiter if its trajectory was sent here; False if dropped."""
        tid = result.trajectory_id
        with self._cond:
            if tid not in self._expected:
                self.unexpected += 1
                if self.unexpected in (1, 10, 100) or self.unexpected % 1000 == 0:
                    log.warning(
                        "dropping result for %s: no trajectory with that id was sent "
                        "(%d such results so far)",
                        tid,
                        self.unexpected,
                    )
                return False
            # First result per id wins: results are idempotent by trajectory id.
            if tid not in self._results:
                self._results[tid] = result
                while len(self._results) > MAX_RESULTS:
                    self._results.popitem(last=False)
            self._cond.notify_all()
            return True

    def send_trajectory(self, trajectory: Trajectory) -> None:
        """Publish ``trajectory`` (reliable, blocking under congestion); expect its result.

        Raises :class:`~touchpath.planner.remote.ExecutorConflictError`, sending nothing, when more
        than one executor answers on the cell.
        """
        self._refuse_a_shared_cell(f"send {trajectory.trajectory_id} (each would run it)")
        with self._cond:
            self._expected[trajectory.trajectory_id] = None
            self._expected.move_to_end(trajectory.trajectory_id)
            while len(self._expected) > MAX_EXPECTED:
                self._expected.popitem(last=False)
        self._out.put(trajectory)

    @property
    def cached_results(self) -> int:
        """How many results are held (at most ``MAX_RESULTS``)."""
        with self._cond:
            return len(self._results)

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

    def _refuse_a_shared_cell(self, what: str) -> None:
        """Raise ExecutorConflictError when more than one executor answers on the cell."""
        seen = executor_census(self.session, self.cell)
        if len(seen) > 1:
            raise ExecutorConflictError(
                f"cell {self.cell!r} has {len(seen)} executors: {'; '.join(seen)}; refusing to "
                f"{what}: stop all but one"
            )

    def command(self, command: Command, timeout_s: float) -> CommandReply | None:
        """Send ``command`` to the executor's command queryable; None without an answer.

        Raises ExecutorConflictError, sending nothing, when more than one executor answers on
        the cell (each would act on it, and the first reply would speak for all). A ``stop``
        is always sent: stopping every executor on the cell is what its sender wants.
        """
        if command.action != "stop":
            self._refuse_a_shared_cell(f"send the command {command.action!r} (each would act)")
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

    def check(self, trajectory: Trajectory, timeout_s: float) -> CheckReply | None:
        """The executor's dry-run verdict on ``trajectory`` (protocol ``check``), or None when
        it did not answer in time or answered with an error (no dry run offered)."""
        try:
            reply = query_one(
                self.session, keys.check(self.cell), trajectory, CheckReply, timeout_s
            )
        except TimeoutError as exc:
            log.warning("check of %s: %s", trajectory.trajectory_id, exc)
            return None
        assert isinstance(reply, CheckReply)
        return reply

    def close(self) -> None:
        """Undeclare the subscriber, the publisher and the watcher."""
        self._sub.undeclare()
        self._out.close()
        self.watcher.close()
