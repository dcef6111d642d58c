"""Following a path on a remote executor: the planner's side of one attempt.

``RemoteFollower`` turns control points into a timed ``Trajectory``, records it in the run
store, sends it through an ``ExecutorLink`` and waits for its ``Result``, which it records
before handing the outcome to the correction loop. It never assumes the executor is the
simulator: everything goes through the link, which speaks only the protocol.

Faults are handled here, where the attempt's identity is known:

* the executor disappears (killed) or falls silent (frozen) while an attempt is pending: the
  run says so, waits for an executor to come back, reconfigures it, and re-sends the *same*
  trajectory id (results are idempotent by id, so an executor that already ran it answers from
  its cache, and a fresh one runs it anew);
* before any such resend, after a fault (stop, watchdog, shutdown, a hardware error) or an
  executor that went away, it sends ``home`` and waits for its reply (an executor answers it
  once the arm is back at the start pose and idle): a real arm refuses a first pose away from
  its TCP, and a fault leaves the arm where it stopped (docs/protocol.md section 6);
* a result already in the store (a resumed run) is replayed without moving the arm.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from touchpath.method.contact import Contact
from touchpath.method.errors import PlannerError
from touchpath.method.loop import FollowOutcome, Infeasible
from touchpath.method.spline import sample_for_execution
from touchpath.planner.store import RunStore
from touchpath.protocol.messages import (
    CheckReply,
    Command,
    CommandReply,
    ExecutorInfo,
    Result,
    Trajectory,
)

Array = NDArray[np.float64]


class ExecutorLink(Protocol):
    """What the planner needs of the bus to drive one cell's executor."""

    def send_trajectory(self, trajectory: Trajectory) -> None:
        """Publish a trajectory to the executor."""

    def wait_result(self, trajectory_id: str, timeout_s: float) -> Result | None:
        """The result for ``trajectory_id`` if it arrives within ``timeout_s``, else None."""

    def forget(self, trajectory_id: str) -> None:
        """Drop a received result, so that a re-sent trajectory's new answer is awaited."""

    def executor_status(self) -> str:
        """``present``, ``gone`` (no liveliness token) or ``silent`` (heartbeat stale)."""

    def command(self, command: Command, timeout_s: float) -> CommandReply | None:
        """Send a command and wait for its reply; None when nobody answered in time."""

    def info(self, timeout_s: float) -> ExecutorInfo | None:
        """The executor's info, or None when nobody answered in time."""

    def check(self, trajectory: Trajectory, timeout_s: float) -> CheckReply | None:
        """The executor's dry-run verdict, or None (no answer, or no dry run offered)."""


HOME_TIMEOUT_S = 300.0
"""Longest wait for the reply to ``home``, s: it comes when the arm is back at the start,
which may take as long as the motion it retraces."""
TRANSIENT_REJECTIONS = ("busy", "no planner heartbeat")
"""Rejection reasons that mean "not now" (docs/protocol.md): the executor did not cache them,
and the same trajectory id is re-sent once it can take it."""


class ExecutorRefusedError(PlannerError):
    """The executor rejected a trajectory or faulted in a way a retry cannot fix."""


class ExecutorConflictError(ExecutorRefusedError):
    """More than one executor serves the cell: the planner sends nothing (docs/protocol.md
    section 8, one executor per cell); the message names them."""


class RunStoppedError(PlannerError):
    """The planner is shutting down while a run waits; the run stays resumable."""


@dataclass(frozen=True)
class SceneSetup:
    """How to (re)configure a simulator for this run; ignored by executors without the feature."""

    scene: str
    seed: int
    noise_sigma: float


Notify = Callable[[str, str, int], None]
"""``notify(event, message, attempt)``: progress for the client (event is a JobEvent kind)."""


def trajectory_id(run_id: str, attempt: int) -> str:
    """Deterministic id of a run's attempt, so a resumed run re-asks for the same trajectory."""
    return f"{run_id}-a{attempt:03d}"


def result_to_report(result: Result, refused: Infeasible | None = None) -> FollowOutcome:
    """Map an executor result to the loop's outcome; a rejection becomes ``refused`` (the
    given one, or one without a known sample), and faults raise."""
    if result.outcome == "reached":
        return FollowOutcome(True, None, result.distance_m)
    if result.outcome == "contact":
        c = result.contact
        assert c is not None  # the protocol guarantees it for outcome "contact"
        contact = Contact(
            pose=np.array(c.pose),
            wrench=np.array(c.wrench),
            joint_positions=np.array(c.joint_positions),
        )
        return FollowOutcome(False, contact, result.distance_m)
    if result.outcome == "rejected" and refused is not None:
        return FollowOutcome(False, None, 0.0, refused)
    what = f"executor {result.outcome} attempt {result.attempt}"
    raise ExecutorRefusedError(f"{what}: {result.reason}")


def refusal(reply: CheckReply) -> Infeasible | None:
    """The loop's view of a failed dry run (None when it passed)."""
    if reply.ok or reply.pose is None or reply.sample_index is None:
        return None
    return Infeasible(np.asarray(reply.pose, dtype=float), reply.sample_index,
                      reply.reason_kind or "invalid", reply.reason)  # fmt: skip


class RemoteFollower:
    """Follows control points on the executor behind ``link``; one instance per run."""

    def __init__(
        self,
        *,
        link: ExecutorLink,
        store: RunStore,
        run_id: str,
        reference_quat_xyzw: list[float],
        tcp_speed_m_s: float,
        contact_force_threshold_n: float,
        scene: SceneSetup | None,
        notify: Notify,
        stop: threading.Event,
        result_timeout_s: float = 300.0,
        sample_step_m: float = 0.005,
        sender: str = "planner",
    ) -> None:
        self.link = link
        self.store = store
        self.run_id = run_id
        self.reference_quat_xyzw = list(reference_quat_xyzw)
        self.tcp_speed_m_s = tcp_speed_m_s
        self.threshold_n = contact_force_threshold_n
        self.scene = scene
        self.notify = notify
        self.stop = stop
        self.result_timeout_s = result_timeout_s
        self.sample_step_m = sample_step_m
        self.sender = sender
        self._configured = False
        self._seq = 0
        self._attempt = 0
        self._can_check: bool | None = None
        self._must_home: str | None = None
        self._resuming = True  # the first follow looks for an attempt interrupted earlier
        """Why the arm must be homed before the next send (a fault, an executor that went)."""

    def _say(self, event: str, message: str) -> None:
        self.notify(event, message, self._attempt)

    # -- executor availability -----------------------------------------------------------

    def wait_for_executor(self) -> None:
        """Block until an executor is present, telling the client once while it waits."""
        status = self.link.executor_status()
        if status == "present":
            if not self._configured:
                self.configure()
            return
        self._say("waiting_executor", f"executor {status}; waiting for one to come back")
        while self.link.executor_status() != "present":
            if self.stop.wait(0.05):
                raise RunStoppedError("planner stopping while waiting for an executor")
        self._say("info", "executor present again")
        self.configure()

    def configure(self) -> None:
        """Load this run's scene, seed and noise on a simulator; a real arm needs nothing."""
        self._configured = True
        info = self.link.info(timeout_s=2.0)
        self._can_check = info is not None and "check" in info.features
        if self.scene is None:
            return
        if info is None or "reset_scene" not in info.features:
            return
        reply = self.link.command(
            Command(
                sender=self.sender,
                action="reset_scene",
                scene=self.scene.scene,
                seed=self.scene.seed,
                noise_sigma=self.scene.noise_sigma,
            ),
            timeout_s=30.0,
        )
        if reply is None:
            self._configured = False
            raise ExecutorRefusedError("executor did not answer reset_scene within 30 s")
        if not reply.ok:
            raise ExecutorRefusedError(f"executor refused reset_scene: {reply.reason}")

    def mark_unconfigured(self) -> None:
        """Force a reconfiguration before the next trajectory (e.g. a new executor process)."""
        self._configured = False

    def home(self, why: str, timeout_s: float = HOME_TIMEOUT_S) -> None:
        """Send ``home`` and wait for its reply: the arm is back at the start pose, idle.

        ``busy`` (the executor still finishing) is retried until ``timeout_s``; any other
        refusal, or no reply, ends the attempt (:class:`ExecutorRefusedError`): the arm is not
        known to be where the next trajectory starts.
        """
        self._say("info", f"homing the arm before resending ({why})")
        deadline = time.monotonic() + timeout_s
        while True:
            left = max(1.0, deadline - time.monotonic())
            reply = self.link.command(Command(sender=self.sender, action="home"), timeout_s=left)
            if reply is not None and reply.ok:
                self._must_home = None
                return
            if reply is None:
                if self.link.executor_status() == "gone":
                    return  # a new executor will be homed when it comes (still _must_home)
                raise ExecutorRefusedError(f"executor did not answer home within {left:.0f} s")
            if reply.reason != "busy" and not reply.reason.startswith("busy"):
                raise ExecutorRefusedError(f"executor could not home ({why}): {reply.reason}")
            if time.monotonic() > deadline:
                raise ExecutorRefusedError(f"executor stayed busy; home refused ({why})")
            if self.stop.wait(0.1):
                raise RunStoppedError("planner stopping while homing the arm")

    # -- one attempt ---------------------------------------------------------------------

    def build_trajectory(self, X: Array, attempt: int) -> Trajectory:
        """Sample the spline through ``X`` (N, 6) into a timed trajectory for ``attempt``."""
        poses, times = sample_for_execution(X, self.sample_step_m, self.tcp_speed_m_s)
        self._seq += 1
        return Trajectory(
            sender=self.sender,
            seq=self._seq,
            trajectory_id=trajectory_id(self.run_id, attempt),
            run_id=self.run_id,
            attempt=attempt,
            reference_quat_xyzw=self.reference_quat_xyzw,
            poses=poses.tolist(),
            times=times.tolist(),
            control_points=np.asarray(X, dtype=float).tolist(),
            max_tcp_speed_m_s=self.tcp_speed_m_s * 1.05,
            contact_force_threshold_n=self.threshold_n,
        )

    def check(self, X: Array, attempt: int) -> Infeasible | None:
        """Dry run of attempt ``attempt``'s trajectory on the executor (protocol ``check``):
        why it would refuse it, or None (it would accept it, or offers no dry run)."""
        if self._can_check is None:
            self.wait_for_executor()
        if not self._can_check:
            return None
        traj = self.build_trajectory(X, attempt)
        reply = self.link.check(traj, timeout_s=30.0)
        if reply is None:
            self._say("info", "executor did not answer the dry run; sending unchecked")
            return None
        bad = refusal(reply)
        if bad is not None:
            self._say("info", f"dry run of attempt {attempt} refused ({bad.kind}): {bad.reason}")
        return bad

    def _refusal_of(self, traj: Trajectory, result: Result) -> Infeasible | None:
        """What the loop learns from a rejected trajectory: the dry run's failing sample when
        the executor offers one, else the middle sample (the refusal names no place)."""
        if result.outcome != "rejected":
            return None
        if self._can_check:
            reply = self.link.check(traj, timeout_s=30.0)
            if reply is not None and not reply.ok:
                return refusal(reply)
        mid = len(traj.poses) // 2
        return Infeasible(np.asarray(traj.poses[mid], dtype=float), mid, "invalid", result.reason)

    def follow(self, X: Array, attempt: int) -> FollowOutcome:
        """Run attempt ``attempt`` along the spline through ``X``; record everything first."""
        tid = trajectory_id(self.run_id, attempt)
        self._attempt = attempt
        self._say("attempt_started", f"attempt {attempt}")
        stored = self.store.get_result(tid)
        if stored is not None:
            self._say("info", f"attempt {attempt}: result replayed from the run store")
            replayed = Result.model_validate(stored)
            if replayed.outcome != "rejected":
                return result_to_report(replayed)
            # Only a refusal needs the trajectory again: the dry run names its failing pose.
            traj = self.build_trajectory(X, attempt)
            return result_to_report(replayed, self._refusal_of(traj, replayed))
        traj = self.build_trajectory(X, attempt)
        if self._resuming:
            self._resuming = False
            # A resumed run whose attempt was sent but never answered: the executor faulted it
            # (the watchdog stops the arm when the planner goes) and the arm is where it
            # stopped, or it finished it; either way homing first is safe.
            if any(t.get("trajectory_id") == tid for t in self.store.trajectories(self.run_id)):
                self._must_home = f"attempt {attempt} was interrupted before its result"
        self.store.record_trajectory(self.run_id, attempt, tid, traj.model_dump(mode="json"))
        result = self._send_until_answered(traj)
        self.store.record_result(
            self.run_id, attempt, tid, result.outcome, result.model_dump(mode="json")
        )
        if result.outcome == "rejected":
            self._say("info", f"executor refused attempt {attempt} before moving: {result.reason}")
        return result_to_report(result, self._refusal_of(traj, result))

    def _send_until_answered(self, traj: Trajectory) -> Result:
        faults = 0
        deadline = time.monotonic() + self.result_timeout_s
        while True:
            self.wait_for_executor()
            if self._must_home is not None:
                self.home(self._must_home)
                if self._must_home is not None:  # the executor went while asked: wait again
                    continue
            self.link.send_trajectory(traj)
            result = self._await(traj.trajectory_id, deadline)
            if result is None:
                # The executor went away mid-attempt: a new one needs the scene again, and its
                # arm is wherever the old one left it.
                self.mark_unconfigured()
                self._must_home = "executor went away during the attempt"
                continue
            if result.outcome == "rejected" and result.reason in TRANSIENT_REJECTIONS:
                self.link.forget(traj.trajectory_id)
                if time.monotonic() > deadline:
                    raise ExecutorRefusedError(f"executor kept answering {result.reason!r}")
                if self.stop.wait(0.2):
                    raise RunStoppedError("planner stopping while the executor is not ready")
                continue
            if result.outcome == "fault" and faults < 2:
                faults += 1
                self._say("info", f"executor fault, retrying the attempt: {result.reason}")
                self.link.forget(traj.trajectory_id)
                self.mark_unconfigured()
                self._must_home = f"fault: {result.reason}"
                continue
            return result

    def _await(self, tid: str, deadline: float) -> Result | None:
        """Wait for the result; None if the executor is gone (it must be re-sent)."""
        silent = False
        while True:
            if self.stop.is_set():
                raise RunStoppedError("planner stopping while an attempt is pending")
            result = self.link.wait_result(tid, timeout_s=0.05)
            if result is not None:
                return result
            status = self.link.executor_status()
            if status == "gone":
                self._say("waiting_executor", "executor gone during the attempt")
                return None
            if status == "silent" and not silent:
                # A frozen executor may still finish this attempt when it thaws: keep waiting
                # for its result rather than re-sending into a busy executor.
                silent = True
                self._say("waiting_executor", "executor silent (no heartbeat) during attempt")
            elif status == "present" and silent:
                silent = False
                self._say("info", "executor heartbeat back")
            if time.monotonic() > deadline and not silent:
                waited = f"{self.result_timeout_s:.0f} s"
                raise ExecutorRefusedError(f"no result for {tid} within {waited}")
