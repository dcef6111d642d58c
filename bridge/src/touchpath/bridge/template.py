"""Template of a hardware executor: copy this file, fill in the ``NotImplementedError`` parts.

What you get for free by serving your class with :class:`touchpath.bridge.node.ExecutorNode`: the
protocol (keys, codec, validation of every message), one-at-a-time execution with ``busy``
rejection, idempotent results, the state stream, presence and heartbeat, and the watchdog that
calls :meth:`stop` when the planner's heartbeat goes silent. What stays yours: talking to the
controller, the kinematics, and the safety checks below. Keep every check; a real arm is at
the other end of this bus.

Serve it with the kit's serve loop, which gives your process the flags of every executor
server: the safety envelope (``--envelope FILE``, ``--max-force``, ``--max-duration``,
``--max-samples``, ``--max-tcp-speed``: limits of the cell that no message can widen, checked
before your ``validate`` runs) and ``--secure DIR`` (mutual TLS and access control with the
cell's ``executor`` certificate from ``touchpath certs``)::

    import argparse
    from touchpath.bridge.serve import add_executor_arguments, serve_executor, setup_logging

    parser = argparse.ArgumentParser()
    add_executor_arguments(parser)
    args = parser.parse_args()  # e.g. --cell cell1 --secure certs --max-force 30
    setup_logging(args)
    raise SystemExit(serve_executor(MyArmExecutor(...), args, "my-arm"))

then run ``touchpath conformance --cell cell1`` (``--secure certs``: it drives the arm
as the planner) with the workspace clear.

Conventions (docs/protocol.md): SI units; poses ``[x, y, z, rx, ry, rz]`` in ``base``, the
rotation vector relative to the trajectory's reference, ``R_abs = Rot(r) @ R_ref``; wrench
``[fx, fy, fz, nx, ny, nz]`` in ``base``, exerted by the environment on the held object,
moment about the TCP (pushing into a wall gives a force pointing out of the wall).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import numpy as np

from touchpath.bridge.checks import Failure, check_reply, first_failure
from touchpath.bridge.executor import Executor
from touchpath.protocol.messages import (
    CheckReply,
    Command,
    CommandReply,
    ContactReport,
    ExecutorInfo,
    ExecutorState,
    Mode,
    Result,
    Trajectory,
)
from touchpath.protocol.rotations import absolute_rotation

CONTROL_PERIOD_S = 0.004
"""Period of the streaming loop; match your controller (e.g. 250 Hz)."""


class HardwareExecutorTemplate(Executor):
    """Skeleton of a real-arm executor. Methods marked HARDWARE need your driver."""

    def __init__(
        self,
        robot: str,
        joint_limits: list[tuple[float, float]],
        workspace: tuple[list[float], list[float]],
        max_tcp_speed_m_s: float,
    ) -> None:
        self.robot = robot
        self.joint_limits = np.asarray(joint_limits)  # (dof, 2), rad
        self.workspace = workspace  # (lower, upper) TCP box in base, m: keep it tight
        self.max_tcp_speed_m_s = max_tcp_speed_m_s  # the cell's limit, not the arm's maximum
        self._halt = threading.Event()
        self._lock = threading.Lock()
        self._mode: Mode = "idle"
        self._traj_id: str | None = None
        self._progress = 0.0
        self._executed: list[np.ndarray] = []  # joint configurations passed, for retracing
        self._ref = np.array([0.0, 0.0, 0.0, 1.0])

    # --- HARDWARE: fill these in -------------------------------------------------------------

    def read_joints(self) -> np.ndarray:
        """HARDWARE: measured joint positions, rad (dof,)."""
        raise NotImplementedError("read the joint encoders from your controller")

    def read_wrench(self) -> np.ndarray:
        """HARDWARE: external wrench at the TCP in base, on the held object (6,).

        From a wrist F/T sensor: rotate into base, move the moment to the TCP, subtract the
        tool's gravity, and flip the sign if the sensor reports the force the tool exerts.
        From joint torques: ``tau_ext = tau_measured - tau_model``; ``F = pinv(J^T) tau_ext``.
        """
        raise NotImplementedError("read your F/T sensor or joint torques")

    def forward_kinematics(self, q: np.ndarray) -> np.ndarray:
        """HARDWARE: TCP pose ``[x, y, z, rx, ry, rz]`` for joints ``q``, rotation relative to
        the current reference orientation (use ``self._ref``)."""
        raise NotImplementedError("your arm's forward kinematics")

    def inverse_kinematics(self, pose: np.ndarray, seed: np.ndarray) -> np.ndarray | None:
        """HARDWARE: joints reaching ``pose`` near ``seed``; None when unreachable.

        The absolute target orientation is ``absolute_rotation(pose[3:], self._ref)``.
        """
        raise NotImplementedError("your IK (or the controller's)")

    def command_joints(self, q: np.ndarray) -> None:
        """HARDWARE: send one joint-position setpoint; must return within CONTROL_PERIOD_S."""
        raise NotImplementedError("stream a setpoint to your controller")

    def brake(self) -> None:
        """HARDWARE: controlled stop now (category 1/2 stop), callable from any thread."""
        raise NotImplementedError("your controller's stop call")

    # --- Executor interface: keep the structure, adapt details -----------------------------

    def info(self) -> ExecutorInfo:
        """Share limits; leave ``dh`` empty unless the planner may use your kinematics."""
        return ExecutorInfo(
            robot=self.robot,
            dof=len(self.joint_limits),
            joint_limits=self.joint_limits.tolist(),
            max_tcp_speed_m_s=self.max_tcp_speed_m_s,
            features=["check"],  # a real cell cannot reset_scene
        )

    def configure(self, cmd: Command) -> CommandReply:
        """A real cell supports no scene reset: refuse with the reason."""
        return CommandReply(
            command_id=cmd.command_id, ok=False, reason=f"{cmd.action!r} not supported by hardware"
        )

    def validate(
        self, traj: Trajectory, should_stop: Callable[[], bool] | None = None
    ) -> tuple[Failure | None, list[np.ndarray]]:
        """All checks before any motion; returns (first failure or None, joint path).

        SAFETY: keep every check. Add your cell's: tool orientation cones, keep-out zones,
        self-collision, singularity distance. The node has already applied the executor's
        safety envelope (touchpath.bridge.envelope: duration, sample count, speed; the force
        threshold lowered to its maximum). ``should_stop()`` is polled along the IK, so a stop
        ends planning at once (failure kind ``stopped``).
        """
        failure = first_failure(traj, *self.workspace, self.max_tcp_speed_m_s)
        if failure is not None:
            return failure, []
        self._ref = np.asarray(traj.reference_quat_xyzw)
        q = self.read_joints()
        start = self.forward_kinematics(q)
        offset = float(np.linalg.norm(np.asarray(traj.poses[0][:3]) - start[:3]))
        if offset > 0.005:
            # SAFETY: never jump to the first sample; the planner must start where we are.
            why = f"first pose is {offset:.3f} m from the current TCP (max 0.005 m)"
            return Failure(0, "invalid", why), []
        path = []
        lo, hi = self.joint_limits[:, 0], self.joint_limits[:, 1]
        for i, pose in enumerate(traj.poses):
            if should_stop is not None and should_stop():
                return Failure(i, "stopped", "stopped during planning"), []
            q_i = self.inverse_kinematics(np.asarray(pose), q)
            if q_i is None:
                return Failure(i, "ik", f"pose {i} is unreachable"), []
            if np.any(q_i < lo) or np.any(q_i > hi):
                return Failure(i, "joint_limit", f"pose {i} violates joint limits"), []
            path.append(q_i)
            q = q_i
        return None, path

    def check(self, traj: Trajectory) -> CheckReply:
        """Dry run: :meth:`validate` without moving (it reads the joints, commands nothing)."""
        failure, _ = self.validate(traj)
        return check_reply(traj, failure)

    def execute(self, traj: Trajectory, should_stop: Callable[[], bool]) -> Result:
        """Validate, stream setpoints at the trajectory's times, stop and retrace on contact."""
        failure, path = self.validate(traj, should_stop)
        if failure is not None:
            outcome = "fault" if failure.kind == "stopped" else "rejected"
            return self._result(traj, outcome, failure.reason, None, 0.0, "none")
        self._halt.clear()
        with self._lock:
            self._mode, self._traj_id, self._progress = "executing", traj.trajectory_id, 0.0
            self._executed = [self.read_joints()]
        t0 = time.monotonic()
        distance, last = 0.0, np.asarray(traj.poses[0][:3])
        for i, (q_i, t_i) in enumerate(zip(path, traj.times, strict=True)):
            # Wait for the sample's time while watching stop requests and contact.
            while time.monotonic() - t0 < t_i:
                if should_stop() or self._halt.is_set():
                    self.brake()
                    with self._lock:
                        self._mode = "stopped"
                    return self._result(traj, "fault", "stopped", None, distance, "none")
                wrench = self.read_wrench()
                if np.linalg.norm(wrench[:3]) > traj.contact_force_threshold_n:
                    self.brake()
                    q = self.read_joints()
                    pose = self.forward_kinematics(q)
                    contact = ContactReport(
                        pose=pose.tolist(),
                        wrench=wrench.tolist(),
                        joint_positions=q.tolist(),
                        progress=max(i - 1, 0) / (len(path) - 1),
                        sample_index=max(i - 1, 0),
                        time_s=time.monotonic() - t0,
                    )
                    self._retrace(should_stop)
                    return self._result(traj, "contact", "", contact, distance, "retrace")
                time.sleep(CONTROL_PERIOD_S)
            self.command_joints(q_i)
            distance += float(np.linalg.norm(np.asarray(traj.poses[i][:3]) - last))
            last = np.asarray(traj.poses[i][:3])
            with self._lock:
                self._executed.append(q_i)
                self._progress = i / (len(path) - 1)
        with self._lock:
            self._mode = "idle"
        return self._result(traj, "reached", "", None, distance, "none")

    def _retrace(self, should_stop: Callable[[], bool]) -> None:
        """SAFETY: the executed path is the only motion known to be free: go back along it,
        slowly, with the same stop checks."""
        with self._lock:
            self._mode = "homing"
            back = list(reversed(self._executed))
        for q in back:
            if should_stop() or self._halt.is_set():
                self.brake()
                with self._lock:
                    self._mode = "stopped"
                return
            self.command_joints(q)
            time.sleep(CONTROL_PERIOD_S)
        with self._lock:
            self._mode = "idle"
            self._executed = self._executed[:1]

    def home(self) -> None:
        """Retrace what is left of the last execution back to its start."""
        self._halt.clear()
        self._retrace(lambda: False)

    def stop(self) -> None:
        """Thread-safe: flag the loops and brake at once (do not wait for the next tick)."""
        self._halt.set()
        self.brake()

    def state(self) -> ExecutorState:
        """Called at 50 Hz from another thread: read, do not command."""
        q = self.read_joints()
        with self._lock:
            mode, traj_id, progress = self._mode, self._traj_id, self._progress
        return ExecutorState(
            mode=mode,
            joint_positions=q.tolist(),
            tcp_pose=self.forward_kinematics(q).tolist(),
            wrench=self.read_wrench().tolist(),
            trajectory_id=traj_id,
            progress=progress,
        )

    def _result(
        self,
        traj: Trajectory,
        outcome: str,
        reason: str,
        contact: ContactReport | None,
        distance: float,
        homing: str,
    ) -> Result:
        return Result.ending(
            traj,
            outcome,
            reason=reason,
            contact=contact,
            distance_m=distance,
            final_joint_positions=self.read_joints().tolist(),
            homing=homing,
        )


# The import is for authors: the orientation of a target pose is formed like this.
__all__ = ["CONTROL_PERIOD_S", "HardwareExecutorTemplate", "absolute_rotation"]
