"""Where the simulated arm's TCP may go: :class:`Workspace`, a reach sphere above a floor.

Re-exported by :mod:`touchpath.simulator.executor` (``Workspace``, ``DEFAULT_WORKSPACE``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["DEFAULT_WORKSPACE", "Workspace"]


class Workspace(NamedTuple):
    """Where the TCP may go: a sphere (the arm's reach about the shoulder) above a floor.

    ``center`` (3,) m and ``radius`` m, base frame; ``z_min`` m the lowest TCP height.
    """

    center: tuple[float, float, float] = (0.0, 0.0, 0.106)
    radius: float = 0.95
    z_min: float = 0.0

    def violation(self, positions: np.ndarray) -> str:
        """Reason string for the first position (M, 3) outside, else ``""``."""
        dist = np.linalg.norm(positions - np.asarray(self.center), axis=1)  # (M,)
        out = np.flatnonzero((dist > self.radius) | (positions[:, 2] < self.z_min))
        if len(out) == 0:
            return ""
        k = int(out[0])
        p = np.round(positions[k], 4).tolist()
        return (
            f"outside workspace: sample {k} at {p} m is {dist[k]:.3f} m from the shoulder "
            f"(reach {self.radius} m) or below z = {self.z_min} m"
        )


DEFAULT_WORKSPACE = Workspace()
