"""Where a TCP may go: :class:`Workspace`, a reach sphere about the shoulder above a floor.

One type for both sides: the simulator's executor checks trajectories against it (margin 0)
and publishes it as ``ExecutorInfo.workspace``; the method keeps corrected paths inside it,
shrunk by a margin (``touchpath.method.workspace``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Workspace"]


@dataclass(frozen=True)
class Workspace:
    """TCP positions allowed: within ``radius_m`` of ``center`` (the arm's reach about its
    shoulder), at or above ``z_min_m``; base frame, m.

    ``margin_m`` shrinks both by that much: a planner keeps its paths this far inside, for the
    tracking and sampling differences between its spline and the executor's samples; an
    executor checks with 0.
    """

    center: tuple[float, float, float]
    radius_m: float
    z_min_m: float = 0.0
    margin_m: float = 0.0

    def outside_m(self, positions: np.ndarray) -> np.ndarray:
        """Per position (M, 3) how far (m) it is outside the shrunk workspace, 0 inside."""
        dist = np.linalg.norm(positions - np.asarray(self.center), axis=1)  # (M,)
        out_reach = np.maximum(0.0, dist - (self.radius_m - self.margin_m))
        below = np.maximum(0.0, (self.z_min_m + self.margin_m) - positions[:, 2])
        out: np.ndarray = out_reach + below
        return out

    def first_outside(self, positions: np.ndarray) -> int:
        """Index of the first position (M, 3) outside the shrunk workspace, -1 if none."""
        dist = np.linalg.norm(positions - np.asarray(self.center), axis=1)  # (M,)
        radius, z_min = self.radius_m - self.margin_m, self.z_min_m + self.margin_m
        bad = np.flatnonzero((dist > radius) | (positions[:, 2] < z_min))
        return int(bad[0]) if len(bad) else -1

    def violation(self, positions: np.ndarray) -> str:
        """Reason string for the first position (M, 3) outside, else ``""``."""
        k = self.first_outside(positions)
        if k < 0:
            return ""
        dist = np.linalg.norm(positions - np.asarray(self.center), axis=1)  # (M,)
        p = np.round(positions[k], 4).tolist()
        return (
            f"outside workspace: sample {k} at {p} m is {dist[k]:.3f} m from the shoulder "
            f"(reach {self.radius_m - self.margin_m} m) or below z = "
            f"{self.z_min_m + self.margin_m} m"
        )
