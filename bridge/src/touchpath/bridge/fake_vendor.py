"""A stand-in for a robot vendor's controller API, for ``touchpath.bridge.example_bridge``.

It behaves as arms with their own controller usually do, in their own conventions, which is
what a bridge has to translate: a path is handed over as a list of absolute TCP targets
(position in m and a rotation matrix, base frame) with their times, and the controller plays
it in real time at 250 Hz on its own thread; ``stop`` halts at once; the pose, the joints and
a wrist force/torque sensor can be read at any time. The F/T sensor reports, as most do,
the force and moment **the tool exerts on its surroundings**, in the **tool frame**, about
the sensor origin (here at the TCP): the opposite sign and another frame than the touchpath
protocol's (docs/protocol.md section 4).

The cell holds obstacle boxes; the tool is a probe whose tip sits ``tip_m`` along the tool's
z axis, pressed back by a spring (``stiffness_n_m``) when inside a box. Joints: the arm is a
Cartesian gantry with a wrist (x, y, z in m, then the wrist's rotation vector in rad).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from typing import ClassVar

import numpy as np

PERIOD_S = 0.004


class FakeVendorArm:
    """The vendor's arm object: ``move_path``, ``is_moving``, ``stop``, ``read_*``."""

    model = "acme-gantry-6"
    joint_limits: ClassVar[list[list[float]]] = (
        [[-1.5, 1.5]] * 2 + [[0.0, 1.5]] + [[-np.pi, np.pi]] * 3
    )

    def __init__(
        self,
        boxes: Sequence[tuple[Sequence[float], Sequence[float]]] = (),
        tip_m: float = 0.05,
        stiffness_n_m: float = 2000.0,
        start: Sequence[float] = (0.4, 0.0, 0.3),
    ) -> None:
        self.boxes = [(np.asarray(lo, float), np.asarray(hi, float)) for lo, hi in boxes]
        self.tip = np.array([0.0, 0.0, tip_m])
        self.k = stiffness_n_m
        self._lock = threading.Lock()
        self._p = np.asarray(start, dtype=float)
        self._R = np.diag([1.0, -1.0, -1.0])  # tool pointing down
        self._halt = threading.Event()
        self._thread: threading.Thread | None = None

    def move_path(
        self, targets: Sequence[tuple[np.ndarray, np.ndarray]], times: Sequence[float]
    ) -> None:
        """Start playing ``targets`` [(p (3,), R (3, 3))] at ``times`` (s from now)."""
        self.stop()
        self._halt.clear()
        self._thread = threading.Thread(
            target=self._play, args=(list(targets), list(times)), daemon=True
        )
        self._thread.start()

    def _play(self, targets: list[tuple[np.ndarray, np.ndarray]], times: list[float]) -> None:
        t0 = time.monotonic()
        i = 0
        while not self._halt.is_set() and i < len(targets) - 1:
            t = time.monotonic() - t0
            while i < len(targets) - 1 and times[i + 1] <= t:
                i += 1
            if i >= len(targets) - 1:
                break
            u = (t - times[i]) / (times[i + 1] - times[i])
            p = targets[i][0] + u * (targets[i + 1][0] - targets[i][0])
            with self._lock:
                self._p, self._R = p, targets[i if u < 0.5 else i + 1][1]
            time.sleep(PERIOD_S)
        if not self._halt.is_set():
            with self._lock:
                self._p, self._R = targets[-1]

    def is_moving(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def stop(self) -> None:
        """Halt now (thread-safe); returns once the controller stands still."""
        self._halt.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join()

    def read_pose(self) -> tuple[np.ndarray, np.ndarray]:
        with self._lock:
            return self._p.copy(), self._R.copy()

    def read_joints(self) -> list[float]:
        p, R = self.read_pose()
        angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
        axis = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
        n = np.linalg.norm(axis)
        wrist = axis / n * angle if n > 1e-9 else np.zeros(3)
        return [*p.tolist(), *wrist.tolist()]

    def read_ft(self) -> tuple[np.ndarray, np.ndarray]:
        """Force (N) and moment (N m) the tool exerts, tool frame, about the TCP."""
        p, R = self.read_pose()
        tip = p + R @ self.tip
        f_on_tool = np.zeros(3)
        for lo, hi in self.boxes:
            if np.all(tip > lo) and np.all(tip < hi):
                depth = np.concatenate([tip - lo, hi - tip])
                face = int(np.argmin(depth))
                f_on_tool[face % 3] += self.k * depth[face] * (-1.0 if face < 3 else 1.0)
        m_on_tool = np.cross(tip - p, f_on_tool)
        return -(R.T @ f_on_tool), -(R.T @ m_on_tool)


__all__ = ["PERIOD_S", "FakeVendorArm"]
