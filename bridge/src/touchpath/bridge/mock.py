"""KinematicMockExecutor: follows trajectories exactly, senses axis-aligned box obstacles.

No physics and no arm: the "joints" are the six pose components (a Cartesian robot), motion
is a perfect tracking of the samples, and contact is geometric. The held object is a set of
points fixed in the TCP frame; a point inside an obstacle box is pushed out along the nearest
face with a linear spring, which gives a wrench with the protocol's sign convention (force on
the object, pointing out of the obstacle; moment about the TCP). Fast integration tests run
the whole planner <-> executor loop against it.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence

import numpy as np

from touchpath.bridge.checks import check_reply, first_failure
from touchpath.bridge.executor import Executor
from touchpath.geometry.box import Box
from touchpath.protocol.messages import (
    CheckReply,
    Command,
    CommandReply,
    ContactReport,
    ExecutorInfo,
    ExecutorState,
    Homing,
    Mode,
    Result,
    Trajectory,
)
from touchpath.protocol.rotations import absolute_rotation

SUBSTEP_M = 0.001
"""Longest TCP step between contact checks, m, so contact is found within 1 mm of the surface."""


def wrench_from_boxes(
    tcp: np.ndarray, points_base: np.ndarray, boxes: Sequence[Box], stiffness_n_m: float
) -> np.ndarray:
    """(6,) wrench on the object: sum of spring forces ``k * penetration`` (N, out of each box)
    at the penetrating points, moments ``(p - tcp) x f`` about the TCP (N·m), base frame."""
    f_total = np.zeros(3)
    n_total = np.zeros(3)
    for p in points_base:
        for box in boxes:
            push = box.push_out(p)
            if push is not None:
                f = stiffness_n_m * push
                f_total += f
                n_total += np.cross(p - tcp, f)
    return np.concatenate([f_total, n_total])


class KinematicMockExecutor(Executor):
    """A perfect-tracking Cartesian executor with box obstacles (see module docstring).

    ``points_tcp`` (K, 3): the held object's points in the TCP frame, m. ``time_scale``: 1.0
    paces motion in real time, 0.0 runs as fast as possible. ``workspace``: (lower, upper)
    corners of the allowed TCP box, m. Homing retraces the executed samples backwards
    (instantly, whatever ``time_scale``, so tests wait only for the forward motion).
    """

    def __init__(
        self,
        boxes: Sequence[Box] = (),
        points_tcp: Sequence[Sequence[float]] = ((0.0, 0.0, 0.0),),
        stiffness_n_m: float = 2000.0,
        time_scale: float = 0.0,
        max_tcp_speed_m_s: float = 0.5,
        workspace: tuple[Sequence[float], Sequence[float]] = ((-1.5, -1.5, -0.5), (1.5, 1.5, 2.0)),
        scene: str | None = None,
    ) -> None:
        self.boxes = list(boxes)
        self.points_tcp = np.asarray(points_tcp, dtype=float).reshape(-1, 3)  # (K, 3)
        self.stiffness_n_m = stiffness_n_m
        self.time_scale = time_scale
        self.max_tcp_speed_m_s = max_tcp_speed_m_s
        self.workspace = (np.asarray(workspace[0], float), np.asarray(workspace[1], float))
        self.scene = scene
        self.seed: int | None = None
        self.noise_sigma = 0.0
        self._rng = np.random.default_rng(0)
        self._lock = threading.Lock()
        self._halt = threading.Event()
        self._mode: Mode = "idle"
        self._pose = np.zeros(6)
        self._wrench = np.zeros(6)
        self._ref = np.array([0.0, 0.0, 0.0, 1.0])
        self._traj_id: str | None = None
        self._progress = 0.0
        self._executed: list[np.ndarray] = []  # poses passed in the last execution
        self.executions = 0
        """Trajectories actually moved (not rejected); tests use it to prove 'no motion'."""

    # --- Executor interface ---

    def info(self) -> ExecutorInfo:
        """Six prismatic/rotary pseudo-joints equal to the pose components."""
        lo, hi = self.workspace
        limits = [[float(a), float(b)] for a, b in zip(lo, hi, strict=True)] + [[-np.pi, np.pi]] * 3
        return ExecutorInfo(
            robot="kinematic-mock",
            dof=6,
            joint_limits=limits,
            max_tcp_speed_m_s=self.max_tcp_speed_m_s,
            features=["reset_scene", "noise", "check"],
            scene=self.scene,
        )

    def configure(self, cmd: Command) -> CommandReply:
        """``reset_scene``: keep the boxes, set scene name, seed and noise sigma; go idle."""
        if cmd.action != "reset_scene":
            return CommandReply(
                command_id=cmd.command_id,
                ok=False,
                reason=f"configure does not handle {cmd.action!r}",
            )
        with self._lock:
            if self._mode in ("executing", "homing"):
                return CommandReply(command_id=cmd.command_id, ok=False, reason="busy")
            if cmd.scene is not None:
                self.scene = cmd.scene
            if cmd.seed is not None:
                self.seed = cmd.seed
                self._rng = np.random.default_rng(cmd.seed)
            if cmd.noise_sigma is not None:
                self.noise_sigma = cmd.noise_sigma
            self._mode = "idle"
            self._executed = []
        return CommandReply(command_id=cmd.command_id, ok=True)

    def execute(self, traj: Trajectory, should_stop: Callable[[], bool]) -> Result:
        """Validate, then follow the samples in 1 mm substeps checking contact at each."""
        failure = first_failure(traj, *self.workspace, self.max_tcp_speed_m_s)
        if failure is not None:
            return self._result(traj, "rejected", failure.reason, None, 0.0, "none")
        poses = np.asarray(traj.poses)  # (M, 6)
        times = np.asarray(traj.times)  # (M,)
        self._halt.clear()
        with self._lock:
            self._mode = "executing"
            self._ref = np.asarray(traj.reference_quat_xyzw)
            self._traj_id = traj.trajectory_id
            self._progress = 0.0
            self._pose = poses[0].copy()
            self._executed = [poses[0].copy()]
        self.executions += 1
        distance = 0.0
        for i in range(1, len(poses)):
            a, b = poses[i - 1], poses[i]
            step = float(np.linalg.norm(b[:3] - a[:3]))
            n_sub = max(1, int(np.ceil(step / SUBSTEP_M)))
            dt = (times[i] - times[i - 1]) / n_sub
            for k in range(1, n_sub + 1):
                if should_stop() or self._halt.is_set():
                    with self._lock:
                        self._mode = "stopped"
                    return self._result(traj, "fault", "stopped", None, distance, "none")
                if self.time_scale > 0:
                    self._halt.wait(dt * self.time_scale)
                pose = a + (b - a) * (k / n_sub)
                distance += step / n_sub
                wrench = self._sense(pose)
                with self._lock:
                    self._pose, self._wrench = pose, wrench
                if np.linalg.norm(wrench[:3]) > traj.contact_force_threshold_n:
                    contact = ContactReport(
                        pose=pose.tolist(),
                        wrench=wrench.tolist(),
                        joint_positions=pose.tolist(),
                        progress=(i - 1) / (len(poses) - 1),
                        sample_index=i - 1,
                        time_s=float(times[i - 1] + dt * k),
                    )
                    self._retrace(should_stop)
                    return self._result(traj, "contact", "", contact, distance, "retrace")
            with self._lock:
                self._progress = i / (len(poses) - 1)
                self._executed.append(b.copy())
        with self._lock:
            self._mode = "idle"
        return self._result(traj, "reached", "", None, distance, "none")

    def check(self, traj: Trajectory) -> CheckReply:
        """Dry run of :meth:`execute`'s checks (workspace box, speed, rotation); no motion."""
        return check_reply(traj, first_failure(traj, *self.workspace, self.max_tcp_speed_m_s))

    def home(self) -> None:
        """Retrace the last execution back to its first pose; mode idle afterwards."""
        self._halt.clear()
        self._retrace(lambda: False)

    def stop(self) -> None:
        """Halt at the next substep (thread-safe)."""
        self._halt.set()

    def state(self) -> ExecutorState:
        """Snapshot of mode, pose (= joints) and the last sensed wrench."""
        with self._lock:
            return ExecutorState(
                mode=self._mode,
                joint_positions=self._pose.tolist(),
                tcp_pose=self._pose.tolist(),
                wrench=self._wrench.tolist(),
                trajectory_id=self._traj_id,
                progress=self._progress,
            )

    # --- internals ---

    def _sense(self, pose: np.ndarray) -> np.ndarray:
        R = absolute_rotation(pose[3:], self._ref)
        points = pose[:3] + self.points_tcp @ R.T  # (K, 3) in base
        wrench = wrench_from_boxes(pose[:3], points, self.boxes, self.stiffness_n_m)
        if self.noise_sigma > 0:
            wrench = wrench + self._rng.normal(0.0, self.noise_sigma, 6)
        return wrench

    def _retrace(self, should_stop: Callable[[], bool]) -> None:
        with self._lock:
            self._mode = "homing"
            path = list(reversed(self._executed))
        for pose in path:
            if should_stop() or self._halt.is_set():
                with self._lock:
                    self._mode = "stopped"
                return
            with self._lock:
                self._pose, self._wrench = pose.copy(), np.zeros(6)
        with self._lock:
            self._mode = "idle"
            self._executed = self._executed[:1]
            self._progress = 0.0

    def _result(
        self,
        traj: Trajectory,
        outcome: str,
        reason: str,
        contact: ContactReport | None,
        distance: float,
        homing: Homing,
    ) -> Result:
        with self._lock:
            joints = self._pose.tolist()
        return Result.ending(
            traj,
            outcome,
            reason=reason,
            contact=contact,
            distance_m=distance,
            final_joint_positions=joints,
            homing=homing,
        )
