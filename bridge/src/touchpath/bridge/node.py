"""ExecutorNode: serves any :class:`~touchpath.bridge.executor.Executor` over the touchpath
protocol.

Threads, and why:

* Zenoh callbacks only decode and enqueue into an :class:`~touchpath.protocol.node_loop.Inbox`.
* The *node thread* takes events: answers ``info``/``command`` queries, dedups trajectories by
  id, refuses work while busy, runs the planner-heartbeat watchdog.
* The *worker thread* runs ``execute``/``home``, which block for the length of a motion.
* The *state thread* publishes ``ExecutorState`` at ``state_period_s`` (latest-only).
* :class:`~touchpath.protocol.liveliness.Presence` keeps the token ``alive/executor`` and the
heartbeat.

Results are published only once the executor is still again (after homing), so the planner
may send the next trajectory as soon as it has the result. Faults (stop, watchdog, shutdown,
an executor error) are not cached: once the planner has sent ``home``, a resend of the same
id runs.

One executor per cell: :meth:`ExecutorNode.start` first asks the bus whether an
``alive/executor`` token already exists on the cell and refuses to serve
(:class:`CellTakenError`, naming the other executor) if one does.

The worker, check and state threads and the answer helpers are in
:mod:`touchpath.bridge.node_worker` (:class:`~touchpath.bridge.node_worker.NodeWorker`, a
mixin of :class:`ExecutorNode`).
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections import OrderedDict, deque

import zenoh

from touchpath.bridge.checks import check_reply
from touchpath.bridge.envelope import DEFAULT_ENVELOPE, Envelope
from touchpath.bridge.executor import Executor
from touchpath.bridge.node_worker import NodeWorker, _Job, _reply_err
from touchpath.protocol import keys
from touchpath.protocol.liveliness import SILENCE_TIMEOUT_S, PeerWatcher, Presence
from touchpath.protocol.messages import (
    Command,
    CommandReply,
    Result,
    Trajectory,
)
from touchpath.protocol.node_loop import (
    Event,
    Inbox,
    Outbox,
    Sequencer,
    describe_executors,
    reliable_publisher,
    stream_publisher,
)

log = logging.getLogger(__name__)

ROLE = "executor"
PLANNER_ROLE = "planner"
REASON_BUSY = "busy"
REASON_HEARTBEAT = "planner heartbeat lost"
REASON_NO_PLANNER = "no planner heartbeat"
REASON_STOPPED = "stopped by command"
REASON_SHUTDOWN = "executor shutting down"
CELL_CHECK_S = 0.1
"""How long a starting node looks for another executor's token before declaring its own, s
(Zenoh's open already waits for the links to the peers it was told of; this covers tokens
that are still on their way)."""


class CellTakenError(RuntimeError):
    """Another executor already serves this cell; the message names the cell and it."""


def other_executor(session: zenoh.Session, cell: str, wait_s: float = CELL_CHECK_S) -> str | None:
    """A description of the executor already present on ``cell`` (its liveliness token), or
    None when there is none. Call before declaring this node's own token."""
    token = keys.alive(cell, ROLE)
    deadline = time.monotonic() + wait_s
    while True:
        if list(session.liveliness().get(token, timeout=1.0)):
            break
        if time.monotonic() >= deadline:
            return None
        time.sleep(min(0.05, max(0.0, deadline - time.monotonic())))
    seen = describe_executors(session, cell)
    return "; ".join(seen) if seen else "an executor token without an info queryable"


def require_free_cell(session: zenoh.Session, cell: str) -> None:
    """Raise :class:`CellTakenError` when another executor is present on ``cell``."""
    other = other_executor(session, cell)
    if other is not None:
        raise CellTakenError(
            f"cell {cell!r} already has an executor: {other}; refusing to serve a second one "
            "(stop it, or use another --cell)"
        )


class ExecutorNode(NodeWorker):
    """Serve ``executor`` on ``touchpath/<cell>/executor/*`` over an open ``session``.

    ``planner_timeout_s``: watchdog, the longest planner-heartbeat silence tolerated while
    executing, s. ``require_planner``: refuse trajectories when no planner heartbeat is fresh
    (True for hardware; tests of the node alone may turn it off). ``result_cache``: how many
    past results are kept for idempotent re-publication. ``exclusive``: refuse to start when
    another executor's token is on the cell (:class:`CellTakenError`); only tests that need
    two executors on one cell turn it off. ``envelope``: the executor's safety limits
    (:mod:`touchpath.bridge.envelope`, default
    :data:`~touchpath.bridge.envelope.DEFAULT_ENVELOPE`), checked on
    every trajectory and dry run before the backend sees it, and never widened by a message.
    """

    def __init__(
        self,
        executor: Executor,
        cell: str,
        session: zenoh.Session,
        *,
        planner_timeout_s: float = SILENCE_TIMEOUT_S,
        state_period_s: float = 0.02,
        require_planner: bool = True,
        result_cache: int = 256,
        sender: str = ROLE,
        exclusive: bool = True,
        envelope: Envelope | None = None,
    ) -> None:
        self.executor = executor
        self.cell = keys.validate_name(cell)
        self.session = session
        self.planner_timeout_s = planner_timeout_s
        self.state_period_s = state_period_s
        self.require_planner = require_planner
        self._cache_size = result_cache
        self.exclusive = exclusive
        self.envelope = envelope if envelope is not None else DEFAULT_ENVELOPE
        """The safety envelope applied to every trajectory before the backend sees it."""
        self._results: OrderedDict[str, Result] = OrderedDict()
        self._last_joints: list[float] = []
        self._sequencer = Sequencer(sender)
        self._inbox = Inbox()
        self._jobs: queue.Queue[_Job | None] = queue.Queue()
        self._checks: queue.Queue[tuple[Trajectory, zenoh.Query]] = queue.Queue(maxsize=8)
        self._current: _Job | None = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self._entities: list[object] = []
        self._started = False
        self.published: deque[Result] = deque(maxlen=1024)
        """The last Results this node published, in order (for tests and logs)."""

    # --- lifecycle ---

    def start(self) -> ExecutorNode:
        """Declare publishers, subscribers, queryables and presence; start the threads.

        Raises :class:`CellTakenError` (having declared nothing) when ``exclusive`` and
        another executor is already on the cell.
        """
        if self._started:
            return self
        s, cell = self.session, self.cell
        if self.exclusive:
            require_free_cell(s, cell)
        self._started = True
        self._result_out = Outbox(reliable_publisher(s, keys.result(cell)), self._sequencer)
        self._state_pub = stream_publisher(s, keys.state(cell))
        self._watcher = PeerWatcher(s, cell, PLANNER_ROLE, timeout_s=self.planner_timeout_s)
        self._entities = [
            s.declare_subscriber(
                keys.trajectory(cell), self._inbox.subscriber("trajectory", Trajectory)
            ),
            s.declare_queryable(keys.info(cell), self._inbox.queryable("info")),
            s.declare_queryable(keys.command(cell), self._inbox.queryable("command", Command)),
            s.declare_queryable(keys.check(cell), self._inbox.queryable("check", Trajectory)),
        ]
        for name, target in (
            ("node", self._node_loop),
            ("worker", self._worker_loop),
            ("check", self._check_loop),
            ("state", self._state_loop),
        ):
            thread = threading.Thread(target=target, name=f"executor-{name}", daemon=True)
            thread.start()
            self._threads.append(thread)
        # Presence last: a peer that sees the token can rely on every key being served.
        self._presence = Presence(s, cell, ROLE)
        log.info("executor node serving cell %r", cell)
        return self

    def serve(self, stop: threading.Event) -> None:
        """Start, block until ``stop`` is set (e.g. by a signal handler), then close."""
        self.start()
        try:
            while not stop.wait(0.1):
                pass
        finally:
            self.close()

    def close(self) -> None:
        """Stop motion, withdraw presence, undeclare everything, join the threads."""
        if not self._started or self._stop.is_set():
            return
        with self._lock:
            if self._current is not None:
                self._current.stop_reason = REASON_SHUTDOWN
        self.executor.stop()
        self._presence.close()
        self._stop.set()
        self._jobs.put(None)
        for thread in self._threads:
            thread.join(timeout=5.0)
        self._check_waiting()  # a trajectory still waiting for the planner gets its refusal
        for entity in self._entities:
            entity.undeclare()  # type: ignore[attr-defined]
        self._watcher.close()
        self._state_pub.undeclare()
        self._result_out.close()

    def __enter__(self) -> ExecutorNode:
        return self.start()

    def __exit__(self, *_exc: object) -> None:
        self.close()

    @property
    def planner(self) -> PeerWatcher:
        """The watcher of the planner's token and heartbeat (after :meth:`start`)."""
        return self._watcher

    @property
    def busy(self) -> bool:
        """A trajectory or home command is running on the worker."""
        with self._lock:
            return self._current is not None

    # --- node thread ---

    def _node_loop(self) -> None:
        while not self._stop.is_set():
            event = self._inbox.get(timeout=0.01)
            try:
                if event is not None:
                    self._handle(event)
                self._check_waiting()
                self._watchdog()
            except Exception as exc:  # keep serving whatever one message did
                log.exception("executor node: error handling %s", event.source if event else "tick")
                if event is not None and event.query is not None:
                    # Tell the querier instead of letting it time out.
                    _reply_err(event.query, f"executor error: {type(exc).__name__}: {exc}")

    def _handle(self, event: Event) -> None:
        if event.source == "trajectory" and isinstance(event.msg, Trajectory):
            self._on_trajectory(event.msg)
        elif event.source == "info" and event.query is not None:
            info = self.executor.info()
            speed = min(info.max_tcp_speed_m_s, self.envelope.max_tcp_speed_m_s)
            self._reply(event.query, info.model_copy(update={"max_tcp_speed_m_s": speed}))
        elif event.source == "check" and event.query is not None:
            if not isinstance(event.msg, Trajectory):
                _reply_err(event.query, "check query needs a Trajectory payload")
                return
            failure = self.envelope.violation(event.msg)
            if failure is not None:  # answered here: the backend never plans it
                self._reply(event.query, check_reply(event.msg, failure))
                return
            try:
                self._checks.put_nowait((self.envelope.apply(event.msg), event.query))
            except queue.Full:
                _reply_err(event.query, "check refused: too many checks pending")
        elif event.source == "command" and event.query is not None:
            if isinstance(event.msg, Command):
                self._on_command(event.msg, event.query)
            else:
                _reply_err(event.query, "command query needs a Command payload")

    def _on_trajectory(self, traj: Trajectory) -> None:
        tid = traj.trajectory_id
        with self._lock:
            cached = self._results.get(tid)
        if cached is not None:
            log.info("trajectory %s already done: re-publishing its result", tid)
            self._publish(cached)
            return
        failure = self.envelope.violation(traj)
        if failure is not None:
            # Before any planning, busy or not; the envelope does not change, so it is cached.
            log.warning("rejecting trajectory %s: %s", tid, failure.reason)
            self._finish(_Job(traj=traj), self._reject(traj, failure.reason))
            return
        traj = self.envelope.apply(traj)  # the backend sees the envelope's limits only
        with self._lock:
            current = self._current
            if current is not None:
                if current.traj is not None and current.traj.trajectory_id == tid:
                    log.info("trajectory %s is running: ignoring the resend", tid)
                    return
                reason: str | None = REASON_BUSY
            else:
                reason = None
                # Without require_planner, a trajectory sent while no planner beats (manual
                # driving) is not watched; one sent while a planner beats always is.
                alive = self._watcher.alive
                job = _Job(traj=traj, watched=self.require_planner or alive)
                self._current = job
                if self.require_planner and not alive:
                    # A planner that has just come up may not have been heard yet: give it
                    # one heartbeat timeout before refusing (see _check_waiting).
                    job.waiting_until = time.monotonic() + self.planner_timeout_s
                else:
                    self._jobs.put(job)
        if reason is not None:
            # Not cached: the same id may be resent once the executor is free / planner back.
            log.warning("rejecting trajectory %s: %s", tid, reason)
            self._publish(self._reject(traj, reason))

    def _check_waiting(self) -> None:
        """Start the trajectory waiting for the planner once it is heard, or refuse it."""
        with self._lock:
            job = self._current
            if job is None or job.waiting_until is None or job.traj is None:
                return
            if job.stop_reason is None and self._watcher.alive:
                job.waiting_until = None
                self._jobs.put(job)
                return
            if job.stop_reason is None and time.monotonic() < job.waiting_until:
                return
            self._current = None
            reason = job.stop_reason or REASON_NO_PLANNER
        log.warning("rejecting trajectory %s: %s", job.traj.trajectory_id, reason)
        self._publish(self._reject(job.traj, reason))

    def _on_command(self, cmd: Command, query: zenoh.Query) -> None:
        if cmd.action == "stop":
            with self._lock:
                if self._current is not None:
                    self._current.stop_reason = REASON_STOPPED
            self.executor.stop()
            self._reply(query, CommandReply(command_id=cmd.command_id, ok=True))
            return
        with self._lock:
            busy = self._current is not None
            if not busy:
                self._current = _Job(command=cmd, query=query)
                self._jobs.put(self._current)
        if busy:
            self._reply(
                query, CommandReply(command_id=cmd.command_id, ok=False, reason=REASON_BUSY)
            )

    def _watchdog(self) -> None:
        with self._lock:
            job = self._current
        if job is None or job.traj is None or job.stop_reason is not None or not job.watched:
            return
        if job.waiting_until is not None:
            return  # not moving yet
        # Token gone (planner exited or killed) or heartbeat silent (planner frozen).
        if not (self._watcher.present and self._watcher.beating):
            log.error("planner gone or silent > %.2f s: stopping the arm", self.planner_timeout_s)
            job.stop_reason = REASON_HEARTBEAT
            self.executor.stop()
