"""Example bridge: a vendor-controlled arm (touchpath.bridge.fake_vendor) on the kit's Executor.

    python -m touchpath.bridge.example_bridge --cell cell1
    touchpath conformance --cell cell1          # in a second shell

docs/bridge.md walks through it. The node (touchpath.bridge.node) does the protocol; this class maps
trajectories to the vendor's move/stop/read calls and converts its conventions to ours.
"""

from __future__ import annotations

import argparse
import functools
import itertools
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import touchpath.protocol.messages as pm
from touchpath.bridge.checks import first_failure
from touchpath.bridge.executor import Executor
from touchpath.bridge.fake_vendor import FakeVendorArm
from touchpath.bridge.serve import add_executor_arguments, serve_executor, setup_logging
from touchpath.protocol.rotations import absolute_rotation, quat_xyzw_to_matrix

POLL_S = 0.004  # read the sensor at the controller's 250 Hz
WORKSPACE = ([-1.0, -1.0, 0.02], [1.0, 1.0, 1.2])  # TCP box, base frame, m: keep it tight
MAX_SPEED = 0.25  # m/s, this cell's limit (not the arm's maximum)
HOME_SPEED = 0.05  # m/s, retracing


def relative_rotvec(R: np.ndarray, R_ref: np.ndarray) -> list[float]:
    """Rotation vector r with R = Rot(r) R_ref (docs/protocol.md section 4)."""
    D = R @ R_ref.T
    angle = float(np.arccos(np.clip((np.trace(D) - 1) / 2, -1, 1)))
    if angle > np.pi - 1e-6:  # a half turn: the axis is a column of D + I
        k = (D + np.eye(3))[:, int(np.argmax(np.diag(D)))]
    else:
        k = np.array([D[2, 1] - D[1, 2], D[0, 2] - D[2, 0], D[1, 0] - D[0, 1]])
    n = float(np.linalg.norm(k))
    return [0.0, 0.0, 0.0] if angle < 1e-9 or n < 1e-12 else (angle * k / n).tolist()


class ExampleBridge(Executor):
    """The arm behind ``FakeVendorArm``'s API as a touchpath executor."""

    _mode: pm.Mode = "idle"
    _traj_id: str | None = None
    _progress = 0.0

    def __init__(self, arm: FakeVendorArm) -> None:
        self.arm = arm
        self._lock = threading.Lock()
        self._ref = np.eye(3)  # R_ref of the current trajectory (identity before the first)
        self._executed: list[tuple[np.ndarray, np.ndarray]] = []  # poses passed, for homing

    def info(self) -> pm.ExecutorInfo:  # no DH table shared, no dry run offered
        limits = self.arm.joint_limits
        return pm.ExecutorInfo(robot=self.arm.model, dof=6, joint_limits=limits,
                               max_tcp_speed_m_s=MAX_SPEED)  # fmt: skip

    def configure(self, cmd: pm.Command) -> pm.CommandReply:
        return pm.CommandReply(command_id=cmd.command_id, ok=False, reason="not supported")

    def wrench(self) -> np.ndarray:
        """The sensor's reading in the protocol's convention: on the object, in base, about
        the TCP. The sensor gives what the tool exerts (negate) in the tool frame (rotate)."""
        f_tool, m_tool = self.arm.read_ft()
        R = self.arm.read_pose()[1]
        return np.concatenate([-(R @ f_tool), -(R @ m_tool)])  # origin at the TCP: no shift

    def pose(self) -> list[float]:
        p, R = self.arm.read_pose()
        return [*p.tolist(), *relative_rotvec(R, self._ref)]

    def _end(self, traj: pm.Trajectory, outcome: str, reason: str = "", **kw: Any) -> pm.Result:
        joints, kw = self.arm.read_joints(), {"homing": "none", **kw}
        return pm.Result.ending(traj, outcome, reason=reason, final_joint_positions=joints, **kw)

    def execute(self, traj: pm.Trajectory, should_stop: Callable[[], bool]) -> pm.Result:
        end = functools.partial(self._end, traj)
        R_ref = quat_xyzw_to_matrix(traj.reference_quat_xyzw)
        ref = traj.reference_quat_xyzw
        targets = [(np.array(q[:3]), absolute_rotation(q[3:], ref)) for q in traj.poses]
        p0, R0 = self.arm.read_pose()
        away = np.linalg.norm(targets[0][0] - p0) > 0.005
        if away or np.linalg.norm(relative_rotvec(targets[0][1], R0)) > 0.01:
            return end("rejected", "first pose away from the TCP: home first")  # never jump
        failure = first_failure(traj, *WORKSPACE, MAX_SPEED)
        if failure is not None:
            return end("rejected", failure.reason)
        with self._lock:
            self._mode, self._ref, self._traj_id = "executing", R_ref, traj.trajectory_id
            self._executed = [(p0, R0)]
        self.arm.move_path(targets, traj.times)  # the vendor's controller plays it
        t0, distance = time.monotonic(), 0.0
        while self.arm.is_moving():
            elapsed = time.monotonic() - t0
            i = max(0, int(np.searchsorted(traj.times, elapsed, side="right")) - 1)
            w, (p, R) = self.wrench(), self.arm.read_pose()
            distance += float(np.linalg.norm(p - self._executed[-1][0]))
            with self._lock:
                self._executed.append((p, R))
                self._progress = i / (len(traj.poses) - 1)  # last sample reached / (M - 1)
            if should_stop():  # stop command, planner watchdog, shutdown: hold where it is
                self.arm.stop()
                self._mode = "stopped"
                return end("fault", "stopped", distance_m=distance)
            if np.linalg.norm(w[:3]) > traj.contact_force_threshold_n:
                self.arm.stop()
                contact = pm.ContactReport(pose=self.pose(), wrench=w.tolist(), sample_index=i,
                                     joint_positions=self.arm.read_joints(),
                                     progress=self._progress, time_s=elapsed)  # fmt: skip
                self.home()  # back along the path, the only motion known to be free
                return end("contact", contact=contact, homing="retrace", distance_m=distance)
            time.sleep(POLL_S)
        self._mode = "idle"
        return end("reached", distance_m=distance)

    def home(self) -> None:
        """Retrace the executed part of the last trajectory back to its start, slowly."""
        with self._lock:
            self._mode, back = "homing", list(reversed(self._executed))
        if len(back) > 1:
            steps = [np.linalg.norm(a[0] - b[0]) for a, b in itertools.pairwise(back)]
            times = np.concatenate([[0.0], np.cumsum(np.maximum(steps, 1e-4)) / HOME_SPEED])
            self.arm.move_path(back, times.tolist())
            while self.arm.is_moving():
                time.sleep(POLL_S)
        with self._lock:
            self._mode, self._progress, self._executed = "idle", 0.0, back[-1:]

    def stop(self) -> None:
        self.arm.stop()

    def state(self) -> pm.ExecutorState:
        return pm.ExecutorState(mode=self._mode, joint_positions=self.arm.read_joints(),
                                tcp_pose=self.pose(), wrench=self.wrench().tolist(),
                                trajectory_id=self._traj_id, progress=self._progress)  # fmt: skip


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m touchpath.bridge.example_bridge")
    add_executor_arguments(parser)  # watchdog, safety envelope, Zenoh session flags
    args = parser.parse_args(argv)
    setup_logging(args)
    arm = FakeVendorArm(boxes=[((0.55, -0.5, 0.0), (0.7, 0.5, 0.4))])  # a block to touch
    return serve_executor(lambda: ExampleBridge(arm), args, "example-bridge")


if __name__ == "__main__":
    sys.exit(main())
