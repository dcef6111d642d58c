"""The worker, check and state threads of :class:`~touchpath.bridge.node.ExecutorNode`, and
how its answers (Results, query replies) go out.

:class:`NodeWorker` is a mixin of ExecutorNode, split from touchpath.bridge.node to keep that
file short; it holds no state of its own (ExecutorNode's ``__init__`` and ``start`` create
every attribute declared here) and logs under ExecutorNode's logger.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections import OrderedDict, deque
from dataclasses import dataclass

import zenoh

from touchpath.bridge.executor import Executor
from touchpath.protocol.codec import encode
from touchpath.protocol.messages import Command, CommandReply, Message, Result, Trajectory
from touchpath.protocol.node_loop import Outbox, Sequencer
from touchpath.protocol.node_loop import reply as answer_query

log = logging.getLogger("touchpath.bridge.node")


@dataclass
class _Job:
    """Work for the worker thread: a trajectory to run or a home command to answer."""

    traj: Trajectory | None = None
    command: Command | None = None
    query: zenoh.Query | None = None
    stop_reason: str | None = None
    watched: bool = True
    """The planner watchdog applies (a planner heartbeat was required or present at start)."""
    waiting_until: float | None = None
    """Monotonic deadline while the trajectory waits for a first planner heartbeat, s."""
    finished: bool = False
    """Its answer (Result or CommandReply) is decided; the node no longer counts it busy."""


class NodeWorker:
    """The job-running half of :class:`~touchpath.bridge.node.ExecutorNode` (a mixin)."""

    executor: Executor
    state_period_s: float
    published: deque[Result]
    _cache_size: int
    _results: OrderedDict[str, Result]
    _sequencer: Sequencer
    _jobs: queue.Queue[_Job | None]
    _checks: queue.Queue[tuple[Trajectory, zenoh.Query]]
    _current: _Job | None
    _lock: threading.Lock
    _stop: threading.Event
    _result_out: Outbox
    _state_pub: zenoh.Publisher
    _last_joints: list[float]

    # --- worker thread ---

    def _worker_loop(self) -> None:
        while True:
            job = self._jobs.get()
            if job is None:
                return
            try:
                if job.traj is not None:
                    self._run_trajectory(job, job.traj)
                elif job.command is not None and job.query is not None:
                    self._run_command(job, job.command, job.query)
            except Exception:
                log.exception("executor worker failed")
                if job.traj is not None and not job.finished:
                    # Must not raise: a dead worker leaves the node present but deaf.
                    try:
                        fault = self._fault(job.traj, "executor error (see executor log)")
                        self._finish(job, fault)
                    except Exception:
                        log.exception("could not publish the fault of %s", job.traj.trajectory_id)
            finally:
                self._release(job)

    def _release(self, job: _Job) -> None:
        """The node is free again (before the answer goes out: a planner that has it may send
        the next trajectory or command at once without being told ``busy``)."""
        with self._lock:
            job.finished = True
            if self._current is job:
                self._current = None

    def _run_trajectory(self, job: _Job, traj: Trajectory) -> None:
        result = self.executor.execute(
            traj, lambda: job.stop_reason is not None or self._stop.is_set()
        )
        if job.stop_reason is not None and result.outcome != "rejected":
            # Whatever the backend said, a stop we caused is a fault with our reason.
            result = result.model_copy(
                update={"outcome": "fault", "reason": job.stop_reason, "contact": None}
            )
        if (result.trajectory_id, result.run_id, result.attempt) != (
            traj.trajectory_id,
            traj.run_id,
            traj.attempt,
        ):
            log.error("executor returned a result for another trajectory; fixing ids")
            result = result.model_copy(
                update={
                    "trajectory_id": traj.trajectory_id,
                    "run_id": traj.run_id,
                    "attempt": traj.attempt,
                }
            )
        self._finish(job, result)

    def _finish(self, job: _Job, result: Result) -> None:
        # Cache before publishing: a resend racing with this result then finds the cache
        # (the job still counts as current until the worker clears it). A fault is not
        # cached: its cause (stop, watchdog, shutdown, an error) is not the trajectory's, and
        # the planner resends the same id once it has homed the arm.
        if result.outcome != "fault":
            with self._lock:
                self._results[result.trajectory_id] = result
                while len(self._results) > self._cache_size:
                    self._results.popitem(last=False)
        self._release(job)
        self._publish(result)

    def _run_command(self, job: _Job, cmd: Command, query: zenoh.Query) -> None:
        try:
            if cmd.action == "home":
                self.executor.home()
                # A stop during homing leaves the arm where it halted: not home, so not ok.
                # One that came as homing ended (the arm idle at home) changed nothing.
                cut = job.stop_reason is not None and self._mode() != "idle"
                reply = CommandReply(
                    command_id=cmd.command_id,
                    ok=not cut,
                    reason=f"home interrupted: {job.stop_reason}" if cut else "",
                )
            else:
                reply = self.executor.configure(cmd)
        except Exception as exc:
            log.exception("executor %s failed", cmd.action)
            reason = f"{cmd.action} failed: {type(exc).__name__}: {exc}"
            reply = CommandReply(command_id=cmd.command_id, ok=False, reason=reason)
        self._release(job)
        self._reply(query, reply)

    # --- check thread: dry runs may take a while (IK along the path), off the node thread ---

    def _check_loop(self) -> None:
        while not self._stop.is_set():
            try:
                traj, query = self._checks.get(timeout=0.1)
            except queue.Empty:
                continue
            try:
                reply = self.executor.check(traj)
            except Exception as exc:
                log.exception("executor check failed")
                _reply_err(query, f"executor error in check: {type(exc).__name__}: {exc}")
                continue
            if reply is None:
                _reply_err(query, "check not supported by this executor")
            else:
                self._reply(query, reply)

    # --- state thread ---

    def _state_loop(self) -> None:
        next_t = time.monotonic()
        while not self._stop.is_set():
            try:
                state = self.executor.state()
                self._last_joints = list(state.joint_positions)
                self._state_pub.put(encode(self._sequencer.stamp(state)))
            except Exception:
                log.exception("state publish failed")
            next_t = max(next_t + self.state_period_s, time.monotonic())  # no burst after a stall
            self._stop.wait(max(0.0, next_t - time.monotonic()))

    # --- helpers ---

    def _publish(self, result: Result) -> Result:
        stamped = self._result_out.put(result, before_send=self._record)
        assert isinstance(stamped, Result)
        return stamped

    def _record(self, msg: Message) -> None:
        assert isinstance(msg, Result)
        self.published.append(msg)

    def _reply(self, query: zenoh.Query, msg: Message) -> None:
        answer_query(query, msg, self._sequencer)

    def _mode(self) -> str:
        try:
            return str(self.executor.state().mode)
        except Exception:
            log.exception("executor state unreadable")
            return "unknown"

    def _joints(self) -> list[float]:
        # A backend whose state() fails (a vendor read error, a non-finite reading) still
        # gets its Result out: with the joints of the last state that could be read.
        try:
            self._last_joints = list(self.executor.state().joint_positions)
        except Exception:
            log.exception("executor state unreadable: the Result carries the last joints read")
        return self._last_joints

    def _reject(self, traj: Trajectory, reason: str) -> Result:
        return self._ended(traj, "rejected", reason)

    def _fault(self, traj: Trajectory, reason: str) -> Result:
        return self._ended(traj, "fault", reason)

    def _ended(self, traj: Trajectory, outcome: str, reason: str) -> Result:
        return Result.ending(
            traj, outcome, reason=reason, final_joint_positions=self._joints(), homing="none"
        )


def _reply_err(query: zenoh.Query, reason: str) -> None:
    """Answer a query with a reply error carrying ``reason``, and finish it."""
    try:
        query.reply_err(reason.encode())
        query.drop()
    except Exception:
        log.exception("reply_err failed")
